#!/usr/bin/env python3
"""Read a run's 3-D models with independent readers (trimesh for .glb and
.stl, numpy-stl for .stl) and the bitmask with numpy, and print what they
measure as JSON: tests/models.rs holds the numbers to their meaning.

Usage: check_models.py DIR [FILE.stl|FILE.glb ...]
With files, only those are measured (the analytic surfaces of the tests).
"""
import json
import sys
import warnings
from pathlib import Path

import numpy as np
import trimesh
from stl import mesh as stl_mesh

warnings.filterwarnings("ignore")


def bodies(m):
    """Pieces of the mesh joined through shared vertices (union-find; no
    scipy needed)."""
    parent = list(range(len(m.vertices)))

    def find(a):
        while parent[a] != a:
            parent[a] = parent[parent[a]]
            a = parent[a]
        return a

    for a, b, c in m.faces.tolist():
        for x, y in ((a, b), (b, c)):
            rx, ry = find(x), find(y)
            if rx != ry:
                parent[max(rx, ry)] = min(rx, ry)
    return len({find(v) for v in np.unique(m.faces).tolist()})


def measure(m):
    """What trimesh sees of one mesh."""
    return {
        "triangles": int(len(m.faces)),
        "vertices": int(len(m.vertices)),
        "watertight": bool(m.is_watertight),
        "winding_consistent": bool(m.is_winding_consistent),
        "volume": float(m.volume),
        "area": float(m.area),
        "bounds": m.bounds.tolist(),
        "bodies": bodies(m),
    }


def numpy_stl(path):
    m = stl_mesh.Mesh.from_file(str(path))
    volume, _, _ = m.get_mass_properties()
    return {"triangles": int(len(m.vectors)), "volume": float(volume), "min": m.min_.tolist(), "max": m.max_.tolist()}


def glb(path):
    scene = trimesh.load(str(path), force="scene")
    out = {"geometries": {}, "nodes": {}}
    for name, g in scene.geometry.items():
        out["geometries"][name] = measure(g)
    for node in scene.graph.nodes_geometry:
        transform, geometry = scene.graph[node]
        # Where the node's transform takes the rig's up axis (z).
        out["nodes"][node] = {"geometry": geometry, "up": (np.asarray(transform)[:3, :3] @ [0.0, 0.0, 1.0]).tolist()}
    return out


def main():
    d = Path(sys.argv[1])
    if len(sys.argv) > 2:
        files = {}
        for f in sys.argv[2:]:
            p = d / f
            if p.suffix == ".stl":
                files[f] = {"trimesh": measure(trimesh.load(str(p))), "numpy_stl": numpy_stl(p)}
            else:
                files[f] = glb(p)
        print(json.dumps(files))
        return
    summary = json.loads((d / "summary.json").read_text())
    grid = summary["grid"]
    origin, s = np.array(grid["origin_m"]), grid["spacing_m"]
    v = np.load(d / "workspace.npy")  # (nz, ny, nx)
    sets = {"static": (v & 1) == 1, "dynamic": (v & 0x7F) == 0x7F, "isotropic": (v & 0x80) != 0}
    grid_max = origin + (np.array(v.shape[::-1]) - 1) * s
    out = {"spacing": s, "grid_min": origin.tolist(), "grid_max": grid_max.tolist(), "workspaces": {}}
    for name, inside in sets.items():
        if not (d / f"{name}.glb").exists():
            continue
        kji = np.argwhere(inside)
        xyz = origin + kji[:, ::-1] * s
        out["workspaces"][name] = {
            "nodes": int(inside.sum()),
            "node_min": xyz.min(axis=0).tolist(),
            "node_max": xyz.max(axis=0).tolist(),
            "glb": glb(d / f"{name}.glb"),
            "stl": {"trimesh": measure(trimesh.load(str(d / f"{name}.stl"))), "numpy_stl": numpy_stl(d / f"{name}.stl")},
        }
    print(json.dumps(out))


if __name__ == "__main__":
    main()
