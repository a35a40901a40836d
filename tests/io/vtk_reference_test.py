#!/usr/bin/env python3
"""keylight's transfer-function tables against VTK's own evaluation (Debian python3-vtk9).

Colours: every continuous ParaView 5.11 preset (data/paraview_presets.json), set up as ParaView
sets up its lookup table (AllowDuplicateScalars on, HSVWrap off unless the preset says so),
sampled with vtkColorTransferFunction.GetTable over the preset's range. Opacity and the colour
spaces ParaView's presets leave out (HSV with HSVWrap, repeated x, windows wider than the points):
random functions sampled with vtkPiecewiseFunction / vtkColorTransferFunction.GetTable. Every
channel of every entry must agree within 1/255.

usage: vtk_reference_test.py PRESETS_JSON TF_TABLE_DUMP WORK_DIR [reference]
(exit 77: VTK is not installed). With "reference" the tables are the reference renderer's own
evaluation (reference/transfer_function.cpp) instead of common/'s shared table.
"""
import json
import os
import random
import subprocess
import sys

try:
    import numpy as np
    from vtkmodules.vtkCommonDataModel import vtkPiecewiseFunction
    from vtkmodules.vtkRenderingCore import vtkColorTransferFunction
except ImportError as e:
    print(f"SKIP: VTK's Python module is not installed ({e}); apt-get install python3-vtk9")
    sys.exit(77)

ENTRIES = 1024
TOLERANCE = 1.0 / 255.0
OWN_TOLERANCE = 1e-9  # the reference's double evaluation: VTK's own double arithmetic, reordered
SPACES = {"RGB": "SetColorSpaceToRGB", "HSV": "SetColorSpaceToHSV", "Lab": "SetColorSpaceToLab",
          "CIELAB": "SetColorSpaceToLab", "Diverging": "SetColorSpaceToDiverging",
          "Step": "SetColorSpaceToStep"}


def vtk_colors(preset, lo, hi):
    ctf = vtkColorTransferFunction()
    ctf.AllowDuplicateScalarsOn()  # ParaView's lookup tables allow repeated x
    getattr(ctf, SPACES[preset.get("ColorSpace", "RGB")])()
    ctf.SetHSVWrap(int(preset.get("HSVWrap", 0)))
    p = preset["RGBPoints"]
    for i in range(0, len(p), 4):
        ctf.AddRGBPoint(p[i], p[i + 1], p[i + 2], p[i + 3])
    table = np.zeros(ENTRIES * 3)
    ctf.GetTable(lo, hi, ENTRIES, table)
    return table.reshape(ENTRIES, 3)


def vtk_opacity(preset, lo, hi):
    pwf = vtkPiecewiseFunction()
    pwf.AllowDuplicateScalarsOn()
    p = preset["Points"]
    for i in range(0, len(p), 4):
        pwf.AddPoint(p[i], p[i + 1], p[i + 2], p[i + 3])
    table = np.zeros(ENTRIES)
    pwf.GetTable(lo, hi, ENTRIES, table)
    return table


def synthetic(rng):
    """Random functions in every colour space, with steps, extreme midpoints and sharpness."""
    out = []
    for n in range(60):
        space = ["RGB", "HSV", "Lab", "Diverging", "Step"][n % 5]
        count = rng.randint(2, 9)
        xs = sorted(round(rng.uniform(-50.0, 80.0), 3) for _ in range(count))
        if count > 3 and n % 3 == 0:
            xs[2] = xs[1]  # a step: two colours at one x
        rgb = []
        for x in xs:
            rgb += [x, rng.random(), rng.random(), rng.random()]
        pts = []
        oxs = sorted(round(rng.uniform(-50.0, 80.0), 3) for _ in range(rng.randint(2, 7)))
        for i, x in enumerate(oxs):
            mid = rng.choice([0.5, 0.0, 1.0, rng.random()])
            sharp = rng.choice([0.0, 1.0, 0.995, 0.005, rng.random()])
            pts += [x, rng.random(), mid, sharp]
        lo = min(xs[0], oxs[0]) - rng.uniform(0.0, 20.0)
        hi = max(xs[-1], oxs[-1]) + rng.uniform(0.0, 20.0)
        preset = {"Name": f"random {n} ({space})", "ColorSpace": space, "RGBPoints": rgb,
                  "Points": pts, "keylight.TestWindow": [lo, hi]}
        if space == "HSV" and n % 2 == 1:
            preset["HSVWrap"] = 1
        out.append(preset)
    return out


def keylight_tables(dump, path):
    run = subprocess.run([dump, path, str(ENTRIES)] + MODE, capture_output=True, text=True)
    if run.returncode != 0:
        print(run.stderr)
        sys.exit(f"FAIL: {dump} {path} exited with {run.returncode}")
    return json.loads(run.stdout)


def compare(presets, ours, check_alpha):
    worst, failures = 0.0, []
    for preset in presets:
        name = preset["Name"]
        if name not in ours:
            failures.append(f"{name}: keylight has no table")
            continue
        p = preset["RGBPoints"]
        lo, hi = preset.get("keylight.TestWindow", [p[0], p[-4]])
        mine = np.array(ours[name])
        diff = np.abs(mine[:, :3] - vtk_colors(preset, lo, hi))
        if check_alpha:
            diff = np.column_stack([diff, np.abs(mine[:, 3] - vtk_opacity(preset, lo, hi))])
        d = float(diff.max())
        worst = max(worst, d)
        if d > (OWN_TOLERANCE if MODE else TOLERANCE):
            i, c = np.unravel_index(int(diff.argmax()), diff.shape)
            failures.append(f"{name} ({preset.get('ColorSpace', 'RGB')}): entry {i} channel "
                            f"{'rgba'[c]} differs by {d:.6f} = {d * 255:.2f}/255 "
                            f"(keylight {mine[i, c]:.6f})")
    return worst, failures


MODE = []


def main():
    presets_path, dump, work = sys.argv[1:4]
    MODE[:] = sys.argv[4:5]
    os.makedirs(work, exist_ok=True)
    with open(presets_path) as f:
        presets = [p for p in json.load(f) if "RGBPoints" in p]
    worst, failures = compare(presets, keylight_tables(dump, presets_path), False)
    print(f"{len(presets)} ParaView presets: max difference {worst:.3g} = {worst * 255:.4f}/255")

    rng = random.Random(16)
    randoms = synthetic(rng)
    random_path = os.path.join(work, "random_functions.json")
    with open(random_path, "w") as f:
        json.dump(randoms, f)
    worst_r, failures_r = compare(randoms, keylight_tables(dump, random_path), True)
    print(f"{len(randoms)} random functions (colour and opacity): max difference {worst_r:.3g} = "
          f"{worst_r * 255:.4f}/255")
    failures += failures_r
    for line in failures:
        print("FAIL:", line)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
