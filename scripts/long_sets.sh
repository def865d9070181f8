#!/usr/bin/env bash
# Long acceleration sets: reproduces README "Beyond the paper" (hull
# reduction timings) and "The GPU backend" (sets beyond 4,096 points).
#
# Writes three camera moves sampled at 1 kHz (full double precision, so the
# finite-difference accelerations carry no rounding noise) to a temporary
# directory, then
#  1. times the set workspace of Table 1 at 0.5 m on the CPU backend for each
#     (a diagonal min-jerk dolly: collinear accelerations; an orbit and a
#     rising helix: every sample on the hull);
#  2. compares the set volume of 12,000- and 13,000-sample orbit arcs at 1 m
#     between --backend gpu and --backend cpu.
# CABLESPACE=path/to/binary runs another build, e.g. one built at commit
# 48cd3e7 (before the hull reduction, and with long sets tested in the
# shader): README's "before" figures.
set -euo pipefail
cd "$(dirname "$0")/.."
bin=${CABLESPACE:-target/release/cablespace}
[ -n "${CABLESPACE:-}" ] || cargo build --release -q
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT

python3 - "$dir" <<'EOF'
import math, sys
out = sys.argv[1]
def mj(t): return 10 * t**3 - 15 * t**4 + 6 * t**5
def write(name, rows):
    with open(f"{out}/{name}", "w") as f:
        f.write("t,x,y,z\n")
        for r in rows:
            f.write(",".join(repr(v) for v in r) + "\n")
dt, w = 0.001, 2 * math.pi / 20
orbit = [(i * dt, 10 * math.cos(w * i * dt), 10 * math.sin(w * i * dt), 6.0) for i in range(20001)]
write("orbit.csv", orbit)
write("orbit_12000.csv", orbit[:12000])
write("orbit_13000.csv", orbit[:13000])
write("dolly.csv", [(i * dt, -10 + 20 * mj(i * dt / 8), -10 + 20 * mj(i * dt / 8), 3 + 5 * mj(i * dt / 8)) for i in range(8001)])
write("helix.csv", [(i * dt, 8 * math.cos(4 * math.pi * i * dt / 20), 8 * math.sin(4 * math.pi * i * dt / 20), 2 + 8 * mj(i * dt / 20)) for i in range(20001)])
EOF

set_nodes() { python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['counts']['set'])" "$1/summary.json"; }

echo "1. Table 1 at 0.5 m, CPU backend:"
for move in dolly orbit helix; do
    "$bin" volume --backend cpu --path-accelerations "$dir/$move.csv" --out "$dir/out_$move" | grep -E "acceleration set|evaluated" | sed "s/^/   $move: /"
done
echo "2. orbit arcs at 1 m, set nodes (gpu vs cpu):"
for n in 12000 13000; do
    for backend in gpu cpu; do
        "$bin" volume -q --backend $backend --set grid.spacing=1 --path-accelerations "$dir/orbit_$n.csv" --out "$dir/arc_${n}_$backend"
    done
    echo "   $n samples: gpu $(set_nodes "$dir/arc_${n}_gpu"), cpu $(set_nodes "$dir/arc_${n}_cpu")"
done
