"""Independent checks for tests/many_cable_rigs.rs: whole m-cable runs of
the cablespace command line against linear programs.

argv[1]: a JSON list of rigs {pulleys (m×3), lo, hi (per cable, N), mass,
gravity, acceleration, grid {nx, ny, nz, spacing, origin}, workspace (the
path of the run's workspace.npy)}. For every node of the grid and each of
the seven load cases (static, ±x, ±y, ±z at the acceleration) it solves,
with SciPy's HiGHS, max δ subject to J t = f and lo + δ ≤ t ≤ hi − δ: the
case is feasible iff δ* ≥ 0, and |δ*| is how far the verdict is from
turning (N). The cable directions and the required force are computed here
from the pulleys and the node, not read from cablespace.

Writes argv[2]: per rig {nodes, cases, agree, band, disagreements, disagree:
[the first ten {node, case, bit, delta}]}, band being |δ*| ≤ 1e-9 × the largest limit.
Also per rig `tensions`: for the listed poses, the minimum-norm tensions by
the KKT-cell enumeration of many_cables_check.py (a method unrelated to
cablespace's NNLS), to compare with `cablespace tensions --json`.
"""
import json
import os
import sys

import numpy as np
from scipy.optimize import linprog

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from many_cables_check import qp_by_cells  # noqa: E402

DIRECTIONS = [(0, 0, 0), (1, 0, 0), (-1, 0, 0), (0, 1, 0), (0, -1, 0), (0, 0, 1), (0, 0, -1)]


def unit_vectors(pulleys, x):
    L = pulleys - x
    n = np.linalg.norm(L, axis=1)
    if np.any(n == 0):
        return None
    return (L / n[:, None]).T  # 3×m


def slack(J, f, lo, hi, s):
    """max δ: J t = f, lo + δ ≤ t ≤ hi − δ (scaled by s)."""
    m = len(lo)
    c = np.zeros(m + 1)
    c[-1] = -1.0
    A_eq = np.hstack([J, np.zeros((3, 1))])
    # t − δ ≥ lo  →  −t + δ ≤ −lo;   t + δ ≤ hi
    eye = np.eye(m)
    A_ub = np.vstack([np.hstack([-eye, np.ones((m, 1))]), np.hstack([eye, np.ones((m, 1))])])
    b_ub = np.concatenate([-lo, hi]) / s
    bounds = [(None, None)] * m + [(-100.0, float((hi - lo).min()) / (2 * s))]
    res = linprog(c, A_ub=A_ub, b_ub=b_ub, A_eq=A_eq, b_eq=f / s, bounds=bounds, method="highs")
    if res.status != 0:
        return None
    return -res.fun * s


def check_rig(r):
    pulleys = np.array(r["pulleys"], dtype=float)
    lo, hi = np.array(r["lo"], dtype=float), np.array(r["hi"], dtype=float)
    s = max(np.abs(lo).max(), np.abs(hi).max())
    g = r["grid"]
    masks = np.load(r["workspace"])
    assert masks.shape == (g["nz"], g["ny"], g["nx"]), masks.shape
    mass, gravity, a = r["mass"], r["gravity"], r["acceleration"]
    out = {"nodes": 0, "cases": 0, "agree": 0, "band": 0, "feasible": 0, "disagreements": 0, "disagree": []}
    origin = np.array(g["origin"], dtype=float)
    for k in range(g["nz"]):
        for j in range(g["ny"]):
            for i in range(g["nx"]):
                x = origin + np.array([i, j, k], dtype=float) * g["spacing"]
                J = unit_vectors(pulleys, x)
                out["nodes"] += 1
                for case, d in enumerate(DIRECTIONS):
                    bit = bool(masks[k, j, i] >> case & 1)
                    out["cases"] += 1
                    f = mass * a * np.array(d, dtype=float) + np.array([0.0, 0.0, mass * gravity])
                    delta = None if J is None or np.linalg.matrix_rank(J) < 3 else slack(J, f, lo, hi, s)
                    ours = delta is not None and delta >= 0
                    out["feasible"] += int(bit)
                    if delta is not None and abs(delta) <= 1e-9 * s:
                        out["band"] += 1
                    elif ours == bit:
                        out["agree"] += 1
                    else:
                        out["disagreements"] += 1
                        if len(out["disagree"]) < 10:
                            out["disagree"].append({"node": [i, j, k], "case": case, "bit": bit, "delta": delta})
    tensions = []
    for p in r.get("poses", []):
        x = np.array(p["x"], dtype=float)
        J = unit_vectors(pulleys, x)
        f = mass * a * np.array(DIRECTIONS[p["case"]], dtype=float) + np.array([0.0, 0.0, mass * gravity])
        q = qp_by_cells(J, f, lo, hi, s)
        tensions.append(None if q is None else q.tolist())
    out["tensions"] = tensions
    # A camera move's samples (check-path): its verdict and tensions at each
    # sample's position and acceleration.
    path = {"samples": 0, "agree": 0, "band": 0, "disagree": [], "tension_error": 0.0}
    for p in r.get("path", []):
        x, acc = np.array(p["x"], dtype=float), np.array(p["a"], dtype=float)
        J = unit_vectors(pulleys, x)
        f = mass * acc + np.array([0.0, 0.0, mass * gravity])
        delta = None if J is None or np.linalg.matrix_rank(J) < 3 else slack(J, f, lo, hi, s)
        path["samples"] += 1
        if delta is not None and abs(delta) <= 1e-9 * s:
            path["band"] += 1
        elif (delta is not None and delta >= 0) == p["feasible"]:
            path["agree"] += 1
        else:
            path["disagree"].append({"x": p["x"], "feasible": p["feasible"], "delta": delta})
        if p["feasible"] and p.get("t") is not None:
            q = qp_by_cells(J, f, lo, hi, s)
            if q is not None:
                path["tension_error"] = max(path["tension_error"], float(np.abs(np.array(p["t"]) - q).max()) / s)
    out["path"] = path
    return out


def main():
    rigs = json.load(open(sys.argv[1]))
    json.dump([check_rig(r) for r in rigs], open(sys.argv[2], "w"))


if __name__ == "__main__":
    main()
