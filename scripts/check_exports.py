#!/usr/bin/env python3
"""Read cablespace's exported volumes with independent readers (numpy, VTK,
pynrrd) and check them against each other and against summary.json: same
voxels, same origin, same spacing, counts that match the summary.

Usage: check_exports.py DIR   (DIR from `cablespace volume --format npy,vti,nrrd [--margin]
                                [--isotropic --capability --winch] [--set motion.acceleration_box=...]`)
Prints one line per check; exits 1 on the first mismatch.
"""
import json
import sys
from pathlib import Path

import nrrd
import numpy as np
import vtk
from vtk.util.numpy_support import vtk_to_numpy


def fail(msg):
    print(f"FAIL: {msg}")
    sys.exit(1)


def main(out: Path):
    summary = json.loads((out / "summary.json").read_text())
    g = summary["grid"]
    shape = (g["nz"], g["ny"], g["nx"])
    origin = np.array(g["origin_m"], dtype=float)
    spacing = float(g["spacing_m"])
    maps = [("workspace", np.uint8), ("margin", np.float32), ("capability", np.float32), ("limit", np.uint8), ("set", np.uint8), ("winch", np.float32)]
    for name, dtype in maps:
        if not (out / f"{name}.npy").exists():
            continue
        ref = np.load(out / f"{name}.npy")
        if ref.shape != shape or ref.dtype != dtype:
            fail(f"{name}.npy is {ref.shape} {ref.dtype}, expected {shape} {np.dtype(dtype)}")
        reader = vtk.vtkXMLImageDataReader()
        reader.SetFileName(str(out / f"{name}.vti"))
        reader.Update()
        image = reader.GetOutput()
        if tuple(image.GetDimensions()) != shape[::-1]:
            fail(f"{name}.vti dimensions {image.GetDimensions()} != {shape[::-1]}")
        if not np.allclose(image.GetOrigin(), origin, rtol=0, atol=1e-12):
            fail(f"{name}.vti origin {image.GetOrigin()} != {origin}")
        if not np.allclose(image.GetSpacing(), [spacing] * 3, rtol=0, atol=1e-12):
            fail(f"{name}.vti spacing {image.GetSpacing()} != {spacing}")
        array = image.GetPointData().GetScalars()
        vti = vtk_to_numpy(array).reshape(shape)
        if vti.dtype != dtype or not np.array_equal(vti, ref, equal_nan=True):
            fail(f"{name}.vti voxels differ from {name}.npy")
        data, header = nrrd.read(str(out / f"{name}.nrrd"))
        # pynrrd returns the fastest axis first: (nx, ny, nz).
        data = data.transpose(2, 1, 0)
        if data.dtype != dtype or not np.array_equal(data, ref, equal_nan=True):
            fail(f"{name}.nrrd voxels differ from {name}.npy")
        if not np.allclose(header["space origin"], origin, rtol=0, atol=1e-12):
            fail(f"{name}.nrrd origin {header['space origin']} != {origin}")
        if not np.allclose(header["space directions"], np.eye(3) * spacing, rtol=0, atol=1e-12):
            fail(f"{name}.nrrd space directions {header['space directions'].tolist()}")
        print(f"ok: {name} npy = vti = nrrd, {ref.size} voxels, origin {origin.tolist()}, spacing {spacing}")
        if name == "workspace":
            counts = summary["counts"]
            static = int(((ref & 1) == 1).sum())
            dynamic = int(((ref & 0x7E) == 0x7E).sum())
            if (static, dynamic) != (counts["static"], counts["dynamic"]):
                fail(f"counts {static}, {dynamic} != summary {counts['static']}, {counts['dynamic']}")
            print(f"ok: counts match summary.json (static {static}, dynamic {dynamic})")
            # What ParaView's Threshold (workspace 127 to 255, "All Scalars"
            # on, its default) keeps: the voxel cells whose eight corner
            # nodes are all in the dynamic workspace (VTK's own filter,
            # against numpy's count of such cells).
            threshold = vtk.vtkThreshold()
            threshold.SetInputConnection(reader.GetOutputPort())
            threshold.SetInputArrayToProcess(0, 0, 0, vtk.vtkDataObject.FIELD_ASSOCIATION_POINTS, "workspace")
            threshold.SetLowerThreshold(127)
            threshold.SetUpperThreshold(255)
            threshold.SetThresholdFunction(vtk.vtkThreshold.THRESHOLD_BETWEEN)
            threshold.Update()
            cells = threshold.GetOutput().GetNumberOfCells()
            d = (ref & 0x7E) == 0x7E
            corners = d[:-1, :-1, :-1] & d[1:, :-1, :-1] & d[:-1, 1:, :-1] & d[:-1, :-1, 1:] & d[1:, 1:, :-1] & d[1:, :-1, 1:] & d[:-1, 1:, 1:] & d[1:, 1:, 1:]
            if cells != int(corners.sum()):
                fail(f"VTK's threshold 127-255 keeps {cells} cells, numpy counts {int(corners.sum())} cells with all corners dynamic")
            print(f"ok: threshold 127-255 keeps the {cells} voxel cells whose corners are all dynamic")
            if "isotropic" in counts:
                iso = (ref & 0x80) != 0
                if int(iso.sum()) != counts["isotropic"] or np.any(iso & ((ref & 0x7E) != 0x7E)):
                    fail("bit 7 does not match counts.isotropic, or lies outside the six-axis workspace")
                print(f"ok: bit 7 matches counts.isotropic ({counts['isotropic']}) and lies inside the six-axis workspace")
            continue
        bits = np.load(out / "workspace.npy")
        dynamic = (bits & 0x7E) == 0x7E
        static = (bits & 1) == 1
        if name == "margin":
            if not np.array_equal(ref >= 0, dynamic):
                fail("margin >= 0 is not the dynamic workspace")
            print("ok: margin >= 0 is exactly the dynamic workspace")
        elif name == "capability":
            if not np.array_equal(ref >= 0, static):
                fail("capability >= 0 is not the static workspace")
            print("ok: capability >= 0 is exactly the static workspace")
        elif name == "limit":
            twos = np.unpackbits(ref[static][:, None], axis=1).sum(axis=1)
            if not np.all(twos == 2) or np.any(ref[~static] != 0):
                fail("limit codes: not two cables per hovering node, or codes where the platform cannot hover")
            print("ok: two cables at a limit at every hovering node, none elsewhere")
        elif name == "set":
            if int(ref.sum()) != summary["counts"]["set"]:
                fail("set volume does not match counts.set")
            print(f"ok: set volume matches counts.set ({summary['counts']['set']})")
        elif name == "winch":
            finite = np.isfinite(ref)
            if int(finite.sum()) != summary["winch"]["nodes"] or np.any(finite & ~dynamic):
                fail("winch: finite nodes do not match summary.winch.nodes or lie outside the dynamic workspace")
            print(f"ok: winch finite on {summary['winch']['nodes']} nodes, all in the dynamic workspace")


if __name__ == "__main__":
    if len(sys.argv) != 2:
        print(__doc__)
        sys.exit(2)
    main(Path(sys.argv[1]))
