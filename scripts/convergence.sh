#!/usr/bin/env bash
# Convergence of the Table 1 workspace figures with grid spacing.
# Usage: scripts/convergence.sh [SPACING ...]   (default: 1 0.5 0.25 0.125 0.0625)
# BACKEND=gpu to run on the GPU backend (default: the f64 CPU reference).
# Prints a Markdown table (the one in README.md) from each run's summary.json.
set -euo pipefail
cd "$(dirname "$0")/.."
spacings=("$@")
[ ${#spacings[@]} -gt 0 ] || spacings=(1 0.5 0.25 0.125 0.0625)
cargo build --release --quiet
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
echo "| spacing (m) | nodes | static nodes | dynamic nodes | static volume (m³) | dynamic volume (m³) | dynamic / static | time (s) |"
echo "|---|---|---|---|---|---|---|---|"
for s in "${spacings[@]}"; do
  ./target/release/cablespace volume --quiet --backend "${BACKEND:-cpu}" --set "grid.spacing=$s" ${EXTRA_ARGS:-} --out "$tmp/$s"
  python3 - "$tmp/$s/summary.json" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
g, c, v = s["grid"], s["counts"], s["volume_m3"]
print(f"| {g['spacing_m']} | {g['nx']*g['ny']*g['nz']:,} | {c['static']:,} | {c['dynamic']:,} | "
      f"{v['static']:,.1f} | {v['dynamic']:,.1f} | {100*s['dynamic_static_ratio']:.2f} % | {s['elapsed_s']:.2f} |")
PY
done
