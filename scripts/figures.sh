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
# Rigs of other cable counts (docs/rigs.md): the shipped 3- and 8-cable rigs,
# and the redundancy study of the Table 1 site with 4, 6 and 8 cables.
./target/release/cablespace run --config assets/rigs/indoor-3-cable.toml --quiet --out "$tmp/indoor"
for f in view3d coverage transversal_median; do
  cp "$tmp/indoor/$f.png" "docs/figures/indoor_3_cable_$f.png"
done
./target/release/cablespace run --config assets/rigs/heavy-lift-8-cable.toml --quiet --out "$tmp/heavy"
for f in view3d coverage transversal_median; do
  cp "$tmp/heavy/$f.png" "docs/figures/heavy_lift_8_cable_$f.png"
done
./target/release/cablespace batch assets/studies/redundancy.toml --quiet --out "$tmp/redundancy"
cp "$tmp/redundancy/study.png" docs/figures/redundancy_study.png
./target/release/cablespace compare assets/table1.toml assets/rigs/table1-8-cables.toml --names "4 cables,8 cables" --quiet --out "$tmp/redundancy-compare"
cp "$tmp/redundancy-compare/difference_layers.png" docs/figures/redundancy_difference_layers.png
cp "$tmp/redundancy-compare/difference_section.png" docs/figures/redundancy_difference_section.png
cp "$tmp/redundancy-compare/compare.json" docs/figures/redundancy_compare.json
echo "wrote docs/figures/"
