#!/usr/bin/env bash
# Regenerate the figures shown in README.md (docs/figures/) from the main job.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release --quiet
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
./target/release/cablespace run --quiet --out "$tmp"
mkdir -p docs/figures
for f in view3d top_surface_dynamic top_surface_static top_surface_difference transversal_median transversal_diagonal footprints footprint_vs_height; do
  cp "$tmp/$f.png" "docs/figures/$f.png"
done
cp "$tmp/sections.json" docs/figures/sections.json
echo "wrote docs/figures/"
