"""The Python module `keylight` against the `keylight` command and the reference renderer.

Run by ctest (label python) with PYTHONPATH=build/python and KEYLIGHT_BINARY=build/app/keylight.
"""
import os
import re
import subprocess
import threading
import time

import numpy as np
import pytest

import keylight

BINARY = os.environ.get("KEYLIGHT_BINARY", "")


def read_pfm(path):
    """A PFM file as an (h, w, 3) float32 array, row 0 the top (read here, not by keylight)."""
    with open(path, "rb") as f:
        assert f.readline().strip() == b"PF"
        w, h = (int(v) for v in f.readline().split())
        scale = float(f.readline())
        data = np.frombuffer(f.read(), dtype="<f4" if scale < 0 else ">f4")
    return data.reshape(h, w, 3)[::-1].astype(np.float32)  # PFM stores the bottom row first


def write_pfm(path, image):
    h, w, _ = image.shape
    with open(path, "wb") as f:
        f.write(b"PF\n%d %d\n-1.0\n" % (w, h))
        f.write(np.ascontiguousarray(image[::-1], dtype="<f4").tobytes())


def cli(*args):
    assert BINARY, "KEYLIGHT_BINARY names the keylight command (ctest sets it)"
    done = subprocess.run([BINARY, *args], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    return done


def blob(shape=(14, 18, 22)):
    """A smooth blob with a hole, in [0, 1], indexed [z, y, x]."""
    z, y, x = np.meshgrid(*(np.linspace(-1, 1, n) for n in shape), indexing="ij")
    r = np.sqrt(x * x + 1.3 * y * y + 0.8 * z * z)
    return np.clip(1.2 - r, 0, 1) * (1 - np.exp(-8 * (x - 0.2) ** 2 - 8 * y**2))


def as_dtype(unit, dtype):
    if dtype == np.float32:
        return (unit * 3.0 - 1.0).astype(np.float32)
    if dtype == np.int16:
        return (unit * 3000 - 1000).astype(np.int16)
    if dtype == np.uint16:
        return (unit * 4000).astype(np.uint16)
    return (unit * 255).astype(np.uint8)


TYPE_NAMES = {np.uint8: "uint8", np.uint16: "uint16", np.int16: "int16", np.float32: "float32"}

# Keyword sets and the flags that say the same; floats in full so both read the same doubles.
PARAMETER_SETS = [
    ({"size": (40, 32), "camera": (25, 15, 3), "light": (1, -0.5, -1)},
     ["--size", "40x32", "--camera", "25,15,3", "--light", "1,-0.5,-1"]),
    ({"mode": "GI+O", "size": (36, 30), "up": "-y", "c": 0.125, "fov": 40, "light_scale": 1.0,
      "softness": 0.5, "chroma": 0.25, "phase_g": 0.3, "background": (0, 0.1, 0.2),
      "light_intensity": (2, 1.5, 1), "axis_blend": False, "shape_storage": "8bit",
      "light_storage": "half", "step": 0.75},
     ["--mode", "GI+O", "--size", "36x30", "--up", "-y", "--c", "0.125", "--fov", "40",
      "--light-scale", "1", "--softness", "0.5", "--chroma", "0.25", "--phase-g", "0.3",
      "--background", "0,0.1,0.2", "--light-intensity", "2,1.5,1", "--axis-blend", "off",
      "--shape-storage", "8bit", "--light-storage", "half", "--step", "0.75"]),
    ({"mode": "GI+L", "size": (30, 30), "ortho": True, "ka": 0.2, "kd": 0.7, "ks": 0.5,
      "shininess": 12, "fill_pos": (40, -30, 20), "early_termination": 0.01, "no_skip": True,
      "no_lanes": True},
     ["--mode", "GI+L", "--size", "30x30", "--ortho", "--ka", "0.2", "--kd", "0.7", "--ks",
      "0.5", "--shininess", "12", "--fill-pos", "40,-30,20", "--early-termination", "0.01",
      "--no-skip", "--no-lanes"]),
    ({"mode": "RDRS10", "size": (32, 24), "beta": 0.25, "light": (0.3, 1, -0.2)},
     ["--mode", "RDRS10", "--size", "32x24", "--beta", "0.25", "--light", "0.3,1,-0.2"]),
]


@pytest.mark.parametrize("dtype", [np.uint8, np.uint16, np.int16, np.float32])
def test_same_numbers_as_cli_pfm(tmp_path, dtype):
    volume = as_dtype(blob(), dtype)
    raw = tmp_path / "volume.raw"
    volume.tofile(raw)
    nz, ny, nx = volume.shape
    renderer = keylight.Renderer(volume, spacing=(1, 1.25, 1.5), tf="ct-bone")
    sets = PARAMETER_SETS if dtype == np.uint16 else PARAMETER_SETS[:1]
    for i, (keywords, flags) in enumerate(sets):
        pfm = tmp_path / f"cli{i}.pfm"
        cli("render", str(raw), "--dims", f"{nx},{ny},{nz}", "--type", TYPE_NAMES[dtype],
            "--spacing", "1,1.25,1.5", "--tf", "ct-bone", "--float", str(pfm), *flags)
        image = renderer.render(**keywords)
        expected = read_pfm(pfm)
        assert image.dtype == np.float32 and image.shape == expected.shape
        assert np.array_equal(image, expected), (
            f"{keywords}: max abs {np.abs(image - expected).max()} from the CLI's PFM")


def test_builtin_scene_and_window_as_cli(tmp_path):
    volume, spacing = keylight.scene(24)
    assert volume.shape == (24, 24, 24) and volume.dtype == np.float32 and spacing == (1, 1, 1)
    image = keylight.Renderer(volume, spacing, tf="scene", window=(0, 1)).render(size=(32, 32))
    pfm = tmp_path / "scene.pfm"
    cli("render", "--scene-size", "24", "--size", "32x32", "--float", str(pfm))
    assert np.array_equal(image, read_pfm(pfm))


def test_row_zero_is_the_top():
    # Material only in the upper half of the volume (z up): only the upper image rows show it.
    volume = np.zeros((32, 16, 16), np.uint8)
    volume[20:28, 4:12, 4:12] = 255
    image = keylight.Renderer(volume, tf="grey").render(size=(32, 32), camera=(0, 0, 3))
    covered = np.abs(image - 1.0).max(axis=(1, 2)) > 0.05  # rows that differ from the background
    assert covered[:16].any() and not covered[16:].any()


def test_against_the_reference_renderer():
    volume = as_dtype(blob(), np.uint16)
    keywords = {"size": (32, 28), "camera": (40, 25, 3), "light": (-1, 0.5, -1)}
    image = keylight.Renderer(volume, spacing=(1, 1.25, 1.5)).render(**keywords)
    truth = keylight.Renderer(volume, spacing=(1, 1.25, 1.5), backend="reference").render(**keywords)
    assert np.abs(image - truth).max() < 5e-4  # README: OpenCL agrees with the reference to 5e-4
    assert np.abs(image - 1.0).max() > 0.2  # and the frame is not blank


def kernel_counts(renderer):
    kernels = renderer.stats()["kernels"]
    names = ("shape_filter", "light_entry", "light_transmit", "raycast")
    counts = {n: kernels.get(n, {"enqueues": 0})["enqueues"] for n in names}
    # A slice is light_transmit + light_gather, or one light_step where the lanes fuse them.
    counts["light_transmit"] += kernels.get("light_step", {"enqueues": 0})["enqueues"]
    return counts


def test_only_what_changed_is_recomputed():
    renderer = keylight.Renderer(as_dtype(blob((12, 16, 20)), np.uint8), tf="ct-bone")
    renderer.reset_stats()
    frame = {"size": (16, 16), "light": (1, 0.2, 0.1), "light_scale": 1.0}

    def delta(**changes):
        before = kernel_counts(renderer)
        frame.update(changes)
        renderer.render(**frame)
        after = kernel_counts(renderer)
        return {n: after[n] - before[n] for n in after}

    slices = 20 - 1  # the light sweeps along x: one entry slice, then 19
    assert delta() == {"shape_filter": 1, "light_entry": 1, "light_transmit": slices, "raycast": 1}
    assert delta(camera=(60, 10, 2.5)) == {"shape_filter": 0, "light_entry": 0,
                                           "light_transmit": 0, "raycast": 1}
    assert delta(c=0.1, size=(20, 12), mode="GI+L") == {"shape_filter": 0, "light_entry": 0,
                                                        "light_transmit": 0, "raycast": 1}
    assert delta(light=(1, -0.3, 0.2)) == {"shape_filter": 0, "light_entry": 1,
                                           "light_transmit": slices, "raycast": 1}
    renderer.set_transfer_function("grey")
    assert delta() == {"shape_filter": 0, "light_entry": 1, "light_transmit": slices, "raycast": 1}
    assert renderer.stats()["uploads"] > 0


def test_gil_is_released_while_rendering():
    renderer = keylight.Renderer(as_dtype(blob((48, 48, 48)), np.uint8))
    frame = {"size": (320, 320), "step": 0.25, "no_skip": True}
    renderer.render(**frame)  # programs built, light and g volumes made
    span = {}

    def work():
        start = time.perf_counter()
        renderer.render(camera=(10, 5, 3), **frame)
        span["render"] = time.perf_counter() - start

    worker = threading.Thread(target=work)
    ticks = [time.perf_counter()]
    worker.start()
    while worker.is_alive():
        ticks.append(time.perf_counter())
    worker.join()
    ticks.append(time.perf_counter())  # the span until the render ended counts too
    gap = max(np.diff(ticks))
    # Holding the GIL, the render would stop this loop for its whole duration.
    assert span["render"] > 0.05, "the frame is too quick to tell"
    assert gap < span["render"] / 2, \
        f"the main thread stood still {1e3 * gap:.0f} ms of a {1e3 * span['render']:.0f} ms render"


def test_one_renderer_from_several_threads():
    renderer = keylight.Renderer(as_dtype(blob(), np.uint8))
    azimuths = [0, 90, 180, 270] * 2
    expected = {a: renderer.render(size=(24, 24), camera=(a, 20, 3)) for a in azimuths}
    results = [None] * len(azimuths)

    def work(i):
        results[i] = renderer.render(size=(24, 24), camera=(azimuths[i], 20, 3))
        renderer.stats()

    threads = [threading.Thread(target=work, args=(i,)) for i in range(len(azimuths))]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for a, image in zip(azimuths, results):
        assert np.array_equal(image, expected[a])


def test_non_contiguous_and_byte_swapped_arrays_are_copied():
    volume = as_dtype(blob(), np.uint16)
    keywords = {"size": (24, 20), "camera": (30, 20, 3)}
    expected = keylight.Renderer(volume).render(**keywords)
    strided = np.zeros(volume.shape + (2,), np.uint16)
    strided[..., 0] = volume
    assert not strided[..., 0].flags.c_contiguous
    assert np.array_equal(keylight.Renderer(strided[..., 0]).render(**keywords), expected)
    fortran = np.asfortranarray(volume)
    assert np.array_equal(keylight.Renderer(fortran).render(**keywords), expected)
    swapped = volume.astype(">u2")
    assert np.array_equal(keylight.Renderer(swapped).render(**keywords), expected)


@pytest.mark.parametrize("volume, error, words", [
    (np.zeros((8, 8), np.uint8), ValueError, "3-D"),
    (np.zeros((2, 8, 8, 8), np.uint8), ValueError, "3-D"),
    (np.zeros((0, 8, 8), np.uint8), ValueError, "voxels per axis"),
    (np.zeros((8, 8, 8), np.float64), TypeError, "float64"),
    (np.zeros((8, 8, 8), np.int32), TypeError, "int32"),
    (np.zeros((8, 8, 8), bool), TypeError, "bool"),
    (np.zeros((8, 8, 8), np.complex64), TypeError, "complex64"),
    ([[[0, 1], [2, 3]]], TypeError, "numpy array"),
    ("volume.nrrd", TypeError, "numpy array"),
])
def test_bad_arrays(volume, error, words):
    with pytest.raises(error, match=words):
        keylight.Renderer(volume)


@pytest.mark.parametrize("value, name", [(np.nan, "NaN"), (np.inf, "infinite"),
                                         (-np.inf, "infinite")])
def test_non_finite_floats(value, name):
    volume = np.zeros((6, 7, 8), np.float32)
    volume[2, 3, 4] = value
    with pytest.raises(ValueError, match=rf"voxel \(x 4, y 3, z 2\) is {name}"):
        keylight.Renderer(volume)


@pytest.mark.parametrize("keywords, error, words", [
    ({"spacing": (0, 1, 1)}, ValueError, "spacing"),
    ({"spacing": (1, 1)}, ValueError, "spacing"),
    ({"spacing": "a"}, ValueError, "spacing"),
    ({"spacing": 3}, TypeError, "spacing"),
    ({"window": (2, 1)}, ValueError, "window"),
    ({"window": (0, np.nan)}, ValueError, "window"),
    ({"tf": "no-such-preset"}, ValueError, "unknown transfer function"),
    ({"tf": "missing.json"}, ValueError, "missing.json"),
    ({"tf": ([(0, 1, 1, 1), (100, 0.5, 0.5, 2)], [(0, 0), (100, 1)])}, ValueError, "blue"),
    ({"tf": ([(0, 1, 1)], [(0, 0)])}, ValueError, "expected 4"),
    ({"tf": 5}, TypeError, "tf"),
    ({"device": "no-such-device"}, ValueError, r"Renderer\(\): device .no-such-device. matches no"),
    ({"backend": "vulkan"}, ValueError, "backend"),
    ({"sampling": "texture"}, ValueError, "sampling"),
    ({"colour": "red"}, TypeError, "colour"),
])
def test_bad_constructor_arguments(keywords, error, words):
    with pytest.raises(error, match=words):
        keylight.Renderer(np.zeros((4, 4, 4), np.uint8), **keywords)


def test_transfer_function_from_points():
    volume = as_dtype(blob(), np.int16)
    points = ([(-1000, 0, 0, 0), (2000, 1, 0.8, 0.6)], [(-1000, 0), (0, 0), (2000, 0.9)])
    image = keylight.Renderer(volume, tf=points).render(size=(24, 24))
    assert np.isfinite(image).all() and np.abs(image - 1.0).max() > 0.2


@pytest.fixture(scope="module")
def small():
    return keylight.Renderer(np.full((4, 5, 6), 200, np.uint8))


@pytest.mark.parametrize("keywords, error, words", [
    ({"colour": "red"}, TypeError, "unexpected keyword argument 'colour'"),
    ({"light_scales": 0.5}, TypeError, "light_scales"),
    ({"mode": "GI+X"}, ValueError, r"mode 'GI\+X': expected GI, GI\+L"),
    ({"mode": 3}, TypeError, "mode"),
    ({"camera": (1, 2)}, ValueError, "camera '1,2': expected three"),
    ({"camera": (0, 95, 3)}, ValueError, "camera elevation"),
    ({"camera": "a,b,c"}, ValueError, "camera"),
    ({"camera": 5}, TypeError, "camera"),
    ({"light": (0, 0, 0)}, ValueError, "light '0,0,0': the direction must not be zero"),
    ({"light": (np.nan, 1, 1)}, ValueError, "finite"),
    ({"size": (0, 10)}, ValueError, "size"),
    ({"size": (10.5, 10)}, ValueError, "size"),
    ({"size": (100000, 10)}, ValueError, "size"),
    ({"c": "0.3"}, TypeError, r"render\(c=\.\.\.\): expected a number, got str"),
    ({"c": float("nan")}, ValueError, "c nan"),
    ({"c": 1000}, ValueError, r"c 1000: expected a number in \[-100, 100\]"),
    ({"light_scale": 2}, ValueError, "light_scale"),
    ({"ortho": "yes"}, TypeError, "ortho"),
    ({"no_skip": 1}, TypeError, "no_skip"),
    ({"up": "+w"}, ValueError, "up '\\+w'"),
    ({"axis_blend": "maybe"}, ValueError, "axis_blend"),
    ({"light_storage": "double"}, ValueError, "light_storage"),
    ({"light_storage": "half", "light_intensity": (1e5, 1, 1)}, ValueError, "65504"),
    ({"fill_pos": (1, 2)}, ValueError, "fill_pos"),
    ({"background": (1, 1, -1)}, ValueError, "background"),
])
def test_bad_keywords(small, keywords, error, words):
    with pytest.raises(error, match=words):
        small.render(**keywords)
    assert small.render(size=(4, 4)).shape == (4, 4, 3)  # still usable


def test_positional_arguments_are_refused(small):
    with pytest.raises(TypeError):
        small.render((8, 8))


def test_every_render_flag_is_a_keyword():
    """`keylight render --help` against keylight.RENDER_KEYWORDS: a new flag must be mapped."""
    help_text = cli("render", "--help").stdout
    flags = set(re.findall(r"--([a-z][a-z-]*)", help_text))
    constructor = {"tf", "tf-name", "window", "spacing", "device", "sampling", "backend",
                   "threads"}
    # What an in-memory call has no use for: files and batches (a loop in Python), the volume's
    # on-disk layout (the array has it; read_volume takes dims, type, big_endian), --profile
    # (Renderer.stats()), --scene-size (keylight.scene(n)), --view (not offered), --help, --quiet
    # (progress lines on stderr), --distributed and --split (MPI ranks of the command), --storage
    # and --memory-limit (the command's memory plan: a Python renderer allocates what the call
    # asks for).
    not_applicable = {"output", "float", "force", "dims", "type", "big-endian", "scene-size",
                      "turntable", "lights", "view", "profile", "help", "quiet", "distributed",
                      "split", "storage", "memory-limit"}
    keywords = {k.replace("_", "-") for k in keylight.RENDER_KEYWORDS}
    assert flags - constructor - not_applicable == keywords


def test_read_volume(tmp_path):
    volume = as_dtype(blob(), np.int16)
    raw = tmp_path / "scan.raw"
    volume.tofile(raw)
    nz, ny, nx = volume.shape
    header = tmp_path / "scan.nhdr"
    header.write_text(f"NRRD0004\ntype: short\ndimension: 3\nsizes: {nx} {ny} {nz}\n"
                      "spacings: 0.5 0.75 2\nencoding: raw\nendian: little\n"
                      "data file: scan.raw\n")
    array, spacing = keylight.read_volume(str(header))
    assert array.dtype == np.int16 and np.array_equal(array, volume)
    assert spacing == (0.5, 0.75, 2.0)
    array, spacing = keylight.read_volume(raw, dims=(nx, ny, nz), type="int16", spacing=(1, 2, 3))
    assert np.array_equal(array, volume) and spacing == (1, 2, 3)
    with pytest.raises(ValueError, match="dims"):
        keylight.read_volume(raw, dims=(nx, ny), type="int16")
    with pytest.raises(ValueError, match="type needs dims"):
        keylight.read_volume(raw, type="int16")
    with pytest.raises(ValueError, match="missing.nrrd"):
        keylight.read_volume(tmp_path / "missing.nrrd")


def test_diff_is_keylight_diff(tmp_path):
    a = keylight.Renderer(as_dtype(blob(), np.uint8)).render(size=(24, 20))
    b = a.copy()
    b[3:9, 4:12] += 0.02
    write_pfm(tmp_path / "a.pfm", a)
    write_pfm(tmp_path / "b.pfm", b)
    metrics = keylight.diff(a, b)
    import json
    assert metrics == json.loads(cli("diff", str(tmp_path / "a.pfm"),
                                     str(tmp_path / "b.pfm")).stdout)
    assert metrics == keylight.diff(str(tmp_path / "a.pfm"), tmp_path / "b.pfm")
    assert abs(metrics["max_abs"] - 0.02) < 1e-6 and metrics["width"] == 24
    assert keylight.diff(a, a)["max_abs"] == 0
    with pytest.raises(ValueError, match="size"):
        keylight.diff(a, a[:10])
    with pytest.raises(ValueError, match="non-finite"):
        keylight.diff(a, np.full_like(a, np.nan))
    with pytest.raises(TypeError, match="uint8"):
        keylight.diff(a, (a * 255).astype(np.uint8))


def test_devices_and_info():
    devices = keylight.devices()
    assert devices and sum(d["chosen"] for d in devices) == 1
    renderer = keylight.Renderer(np.zeros((3, 4, 5), np.uint16) + 7)
    assert renderer.shape == (3, 4, 5) and renderer.window == (7, 8)  # constant: widened by 1
    assert renderer.device["name"] == next(d["name"] for d in devices if d["chosen"])
