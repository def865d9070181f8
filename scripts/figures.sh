#!/usr/bin/env bash
# Regenerate the figures shown in README.md (docs/figures/) from the main job.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release --quiet
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
./target/release/cablespace run --quiet --out "$tmp"
mkdir -p docs/figures
for f in view3d top_surface_dynamic top_surface_static top_surface_difference transversal_median transversal_diagonal footprints footprint_vs_height \
  isotropic_difference isotropic_difference_top isotropic_volume_vs_a capability limits winch coverage; do
  cp "$tmp/$f.png" "docs/figures/$f.png"
done
cp "$tmp/sections.json" docs/figures/sections.json
cp "$tmp/beyond.json" docs/figures/beyond.json
# The camera-move check of the shipped example (exit 1: it is infeasible).
./target/release/cablespace check-path assets/paths/crane_up.csv --quiet --out "$tmp/path" || test $? -eq 1
cp "$tmp/path/path_check.png" docs/figures/path_check.png
cp "$tmp/path/path_plan.png" docs/figures/path_plan.png
# The shipped stadium rig: coverage of its pitch, its top surface and footprints.
./target/release/cablespace run --config assets/rigs/stadium-130x90.toml --quiet --out "$tmp/stadium"
for f in coverage top_surface_dynamic footprints capability; do
  cp "$tmp/stadium/$f.png" "docs/figures/stadium_$f.png"
done
# The stadium rig sized for its pitch in a 15 m/s wind (docs/capability.md).
./target/release/cablespace coverage --config assets/rigs/stadium-130x90.toml --set robot.mass=124 --set robot.tension_max=10000 \
  --set robot.safety_factor=2 --set wind.speed=15 --set wind.drag_area=0.6 --quiet --out "$tmp/sized"
cp "$tmp/sized/coverage.png" docs/figures/stadium_sized_coverage.png
# What sagging cables (0 to 0.1 kg/m) do to Table 1 (docs/sag.md).
./target/release/cablespace sag --quiet --out "$tmp/sag"
for f in sag_top_surface sag_footprint sag_volume; do
  cp "$tmp/sag/$f.png" "docs/figures/$f.png"
done
cp "$tmp/sag/sag.json" docs/figures/sag.json
echo "wrote docs/figures/"
