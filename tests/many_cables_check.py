"""Independent checks for tests/many_cables.rs (m-cable rigs).

Reads a JSON list of cases {u: m×3 unit vectors, lo, hi, f, t (Rust's
minimum-norm tensions or null)} from argv[1] and writes, per case, to argv[2]:
  lp:  whether J t = f, lo ≤ t ≤ hi has a solution, by SciPy's HiGHS LP
       (scaled by max |limit| so its 1e-7 tolerances are relative);
  qp:  the minimum 2-norm tensions by enumerating the KKT cells: each cable at
       its lower limit, upper limit or free (t_F = J_Fᵀ y), the linear system
       of the cell solved with numpy, and the cell kept whose solution meets
       every KKT sign and bound condition (t = clamp(Jᵀy, lo, hi));
  kkt: the largest violation (relative to the scale) of the KKT conditions by
       Rust's t, with y from a least-squares solve over its free cables.
Nothing here shares code or method with src/physics/many_cables.rs (which
solves a least-distance problem by NNLS).
"""
import itertools
import json
import sys

import numpy as np
from scipy.optimize import linprog

_patterns = {}


def patterns(m):
    if m not in _patterns:
        _patterns[m] = np.array(list(itertools.product((0, 1, 2), repeat=m)), dtype=np.int8)
    return _patterns[m]


def lp_feasible(J, f, lo, hi, s):
    res = linprog(np.zeros(len(lo)), A_eq=J / 1.0, b_eq=f / s, bounds=list(zip(lo / s, hi / s)), method="highs")
    if res.status == 0:
        return True
    if res.status == 2:
        return False
    return None


def qp_by_cells(J, f, lo, hi, s):
    m = len(lo)
    P = patterns(m)
    L, F, U = (P == 0), (P == 1), (P == 2)
    keep = F.sum(axis=1) >= 3
    L, F, U = L[keep], F[keep], U[keep]
    uu = np.einsum("ik,jk->kij", J, J)  # u_k u_kᵀ
    A = np.einsum("pk,kij->pij", F.astype(float), uu)
    fixed = L * lo + U * hi  # tensions of the bound cables
    rhs = f[None, :] - fixed @ J.T
    det = np.linalg.det(A)
    ok = np.abs(det) > 1e-12
    A, rhs, L, F, U, fixed = A[ok], rhs[ok], L[ok], F[ok], U[ok], fixed[ok]
    y = np.linalg.solve(A, rhs[..., None])[..., 0]
    uy = y @ J  # u_k·y per pattern
    t = np.where(F, uy, fixed)
    tol = 1e-9 * s
    viol = np.zeros(len(t))
    viol = np.maximum(viol, np.where(F, np.maximum(lo - uy, uy - hi), 0).max(axis=1))
    viol = np.maximum(viol, np.where(L, uy - lo, -np.inf).max(axis=1))
    viol = np.maximum(viol, np.where(U, hi - uy, -np.inf).max(axis=1))
    good = np.nonzero(viol <= tol)[0]
    if len(good) == 0:
        return None
    best = good[np.argmin(viol[good])]
    return t[best]


def kkt_violation(J, f, lo, hi, t, s):
    tol = 1e-9 * s
    at_lo = np.abs(t - lo) <= tol
    at_hi = np.abs(t - hi) <= tol
    free = ~(at_lo | at_hi)
    v = np.linalg.norm(J @ t - f)
    v = max(v, (lo - t).max(), (t - hi).max())
    if free.any():
        y, *_ = np.linalg.lstsq(J[:, free].T, t[free], rcond=None)
    else:
        y = np.zeros(3)
    uy = y @ J
    v = max(v, np.abs(uy[free] - t[free]).max(initial=0.0))
    # Multipliers lo − u·y ≥ 0 at the lower limit, u·y − hi ≥ 0 at the upper.
    v = max(v, (uy[at_lo] - lo[at_lo]).max(initial=0.0), (hi[at_hi] - uy[at_hi]).max(initial=0.0))
    return v / s


def main():
    cases = json.load(open(sys.argv[1]))
    out = []
    for c in cases:
        J = np.array(c["u"], dtype=float).T  # 3×m
        lo, hi, f = (np.array(c[k], dtype=float) for k in ("lo", "hi", "f"))
        s = max(np.abs(lo).max(), np.abs(hi).max())
        r = {"lp": lp_feasible(J, f, lo, hi, s)}
        if c.get("qp"):
            q = qp_by_cells(J, f, lo, hi, s)
            r["qp"] = None if q is None else q.tolist()
        if c.get("t") is not None:
            r["kkt"] = kkt_violation(J, f, lo, hi, np.array(c["t"], dtype=float), s)
        out.append(r)
    json.dump(out, open(sys.argv[2], "w"))


if __name__ == "__main__":
    main()
