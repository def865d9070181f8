#!/usr/bin/env python3
"""Writes the example camera moves of assets/paths/ (committed; rerun to regenerate).

crane_up.csv: hover 0.5 s at (10, 5, 1.5) m, a minimum-jerk rise of 10 m in
2.4 s (peak acceleration 5.77*10/2.4^2 = 10.0 m/s^2, up then braking down),
hover 0.5 s; 20 ms samples. Braking at nearly g asks the cables to push: the
Table 1 rig cannot fly it (in 2.6 s it can).

orbit.csv: one lap of a circle of radius 10 m at z = 6 m in 20 s
(|a| = R w^2 = 0.99 m/s^2), sampled every 50 ms. Feasible everywhere.
"""
import math, pathlib

out = pathlib.Path(__file__).resolve().parent.parent / "assets" / "paths"

def min_jerk(tau):
    return 10 * tau**3 - 15 * tau**4 + 6 * tau**5

def crane_up():
    rows, dt, T = [], 0.02, 2.4
    for i in range(int(round((T + 1.0) / dt)) + 1):
        t = i * dt
        tau = min(max((t - 0.5) / T, 0.0), 1.0)
        rows.append((t, 10.0, 5.0, 1.5 + 10.0 * min_jerk(tau)))
    return rows

def orbit():
    rows, dt, w = [], 0.05, 2 * math.pi / 20.0
    for i in range(int(round(20.0 / dt)) + 1):
        t = i * dt
        rows.append((t, 10 * math.cos(w * t), 10 * math.sin(w * t), 6.0))
    return rows

for name, rows, comment in [
    ("crane_up.csv", crane_up(), "hover at (10,5,1.5) m, minimum-jerk rise of 10 m in 2.4 s, hover; 20 ms samples"),
    ("orbit.csv", orbit(), "circle of radius 10 m at z = 6 m, one lap in 20 s; 50 ms samples"),
]:
    with open(out / name, "w") as f:
        f.write(f"# {comment} (scripts/make_paths.py)\nt,x,y,z\n")
        for r in rows:
            f.write(",".join(f"{v:.6f}".rstrip("0").rstrip(".") for v in r) + "\n")
