#!/usr/bin/env python3
"""Peer renderers for `keylight bench --only peers` (bench/peers.cpp runs this script).

Renders the volume keylight renders, with its transfer function, camera and image size, by
  cpu          VTK's fixed-point CPU ray caster (vtkFixedPointVolumeRayCastMapper, Phong shading,
               no shadows): ParaView's "Ray Cast Only" volume mapper, on every core;
  cpu_1thread  the same mapper on one thread: what pvbatch gives (it caps VTK's threads at 1,
               one per MPI rank);
  gpu_shadows  VTK's GPU ray caster (vtkGPUVolumeRayCastMapper) with volumetric shadows
               (SetVolumetricScatteringBlending / SetGlobalIlluminationReach, VTK >= 9.2, e.g.
               ParaView 5.11's pvbatch), on whatever OpenGL there is (Mesa llvmpipe here);
and times each as the median wall time of the frames after the warm-ups: Render() plus reading
the image back to the host, as keylight's frame includes its read-back.

Runs under pvbatch or a Python with VTK (`vtkmodules`), in an X display (xvfb-run -a) with an
offscreen render window. Prints one JSON object as the last line of stdout; progress goes to
stderr. A peer the installed VTK cannot do is reported as unsupported, with why.

`bench_peers.py --probe` prints only the VTK version and whether volumetric shadows are there.

Inputs (all from bench/peers.cpp): the normalized volume as raw little-endian float32, x fastest,
its dims and spacing (the box is centred at the origin, as in docs/model.md); the transfer function
as a ParaView colour-map preset in the normalized domain (keylight's writeParaViewTransferFunction);
and the camera of docs/model.md "Camera", rebuilt here with VTK's camera.
"""

import argparse
import json
import math
import os
import statistics
import sys
import time


def fail(message):
    print("bench_peers.py: error: " + message, file=sys.stderr)
    sys.exit(2)


def parse_args():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--volume", required=True, help="raw float32 LE, x fastest")
    ap.add_argument("--dims", nargs=3, type=int, required=True)
    ap.add_argument("--spacing", nargs=3, type=float, required=True)
    ap.add_argument("--tf", required=True, help="ParaView preset JSON, x = normalized f")
    ap.add_argument("--size", nargs=2, type=int, required=True, help="width height")
    ap.add_argument("--azimuths", nargs="+", type=float, required=True,
                    help="one per frame, degrees; the first --warmups are warm-ups")
    ap.add_argument("--warmups", type=int, default=1)
    ap.add_argument("--elevation", type=float, required=True, help="degrees")
    ap.add_argument("--distance", type=float, required=True, help="in bounding-sphere radii")
    ap.add_argument("--fov", type=float, required=True, help="vertical, degrees")
    ap.add_argument("--up", default="+z", choices=["+x", "-x", "+y", "-y", "+z", "-z"])
    ap.add_argument("--step", type=float, required=True, help="ray step, world units")
    ap.add_argument("--unit-distance", type=float, required=True,
                    help="path length the opacities are given for (keylight's Delta0)")
    ap.add_argument("--key-light", nargs=3, type=float, required=True,
                    help="direction the key light travels (keylight's keyLight.direction)")
    ap.add_argument("--fill", nargs=4, type=float, required=True,
                    metavar=("KA", "KD", "KS", "N"), help="Phong ambient, diffuse, specular, power")
    ap.add_argument("--background", nargs=3, type=float, default=[1.0, 1.0, 1.0])
    ap.add_argument("--peers", default="cpu,gpu_shadows")
    ap.add_argument("--scattering-blending", type=float, default=2.0,
                    help="VTK VolumetricScatteringBlending: 0 gradient only .. 2 volumetric only")
    ap.add_argument("--gi-reach", type=float, default=1.0,
                    help="VTK GlobalIlluminationReach: 0 local shadows .. 1 all shadows")
    ap.add_argument("--anisotropy", type=float, default=0.0, help="Henyey-Greenstein g")
    ap.add_argument("--image-prefix", help="writes PREFIX<peer>.png of the first timed frame")
    a = ap.parse_args()
    if any(d < 1 for d in a.dims) or any(not s > 0 for s in a.spacing):
        fail("--dims must be >= 1 and --spacing > 0")
    if a.size[0] < 1 or a.size[1] < 1:
        fail("--size must be >= 1")
    if not 0 <= a.warmups < len(a.azimuths):
        fail("--warmups must leave at least one timed frame of the --azimuths")
    return a


def camera_frame(a, azimuth_deg):
    """docs/model.md "Camera": eye e and up' (the view up) for one azimuth."""
    ext = [n * s for n, s in zip(a.dims, a.spacing)]
    radius = 0.5 * math.sqrt(sum(e * e for e in ext))
    dist = a.distance * radius
    axes = {"z": ([0, 0, 1], [1, 0, 0], [0, 1, 0]),
            "x": ([1, 0, 0], [0, 1, 0], [0, 0, 1]),
            "y": ([0, 1, 0], [0, 0, 1], [1, 0, 0])}
    U, A, B = axes[a.up[1]]
    if a.up[0] == "-":
        U = [-u for u in U]
        B = [-b for b in B]
    el, az = math.radians(a.elevation), math.radians(azimuth_deg)
    eye = [dist * (math.cos(el) * math.cos(az) * A[i] + math.cos(el) * math.sin(az) * B[i] +
                   math.sin(el) * U[i]) for i in range(3)]
    n = math.sqrt(sum(e * e for e in eye))
    F = [-e / n for e in eye]

    def cross(p, q):
        return [p[1] * q[2] - p[2] * q[1], p[2] * q[0] - p[0] * q[2], p[0] * q[1] - p[1] * q[0]]

    R = cross(F, U)
    rn = math.sqrt(sum(r * r for r in R))
    R = A if rn < 1e-9 else [r / rn for r in R]
    return eye, cross(R, F)


def read_tf(path):
    with open(path) as f:
        doc = json.load(f)
    preset = doc[0] if isinstance(doc, list) else doc
    rgb, pts = preset["RGBPoints"], preset["Points"]
    return ([rgb[i:i + 4] for i in range(0, len(rgb), 4)],
            [pts[i:i + 4] for i in range(0, len(pts), 4)])


def probe():
    """--probe: which VTK this interpreter has and whether it can do volumetric shadows."""
    from vtkmodules.vtkCommonCore import vtkVersion
    from vtkmodules.vtkRenderingVolume import vtkGPUVolumeRayCastMapper
    print(json.dumps({"interpreter": sys.executable, "vtk_version": vtkVersion.GetVTKVersion(),
                      "volumetric_shadows": hasattr(vtkGPUVolumeRayCastMapper,
                                                    "SetVolumetricScatteringBlending")}))


def main():
    if sys.argv[1:] == ["--probe"]:
        probe()
        return
    a = parse_args()
    peers = [p for p in a.peers.split(",") if p]
    for p in peers:
        if p not in ("cpu", "cpu_1thread", "gpu_shadows"):
            fail("--peers: unknown peer '%s'; expected cpu, cpu_1thread, gpu_shadows" % p)

    from vtkmodules.vtkCommonCore import vtkMultiThreader, vtkVersion
    from vtkmodules.vtkCommonDataModel import vtkPiecewiseFunction
    from vtkmodules.vtkIOImage import vtkImageReader2, vtkPNGWriter
    from vtkmodules.vtkRenderingCore import (vtkColorTransferFunction, vtkLight, vtkRenderer,
                                             vtkRenderWindow, vtkVolume, vtkVolumeProperty,
                                             vtkWindowToImageFilter)
    from vtkmodules.vtkRenderingVolume import (vtkFixedPointVolumeRayCastMapper,
                                               vtkGPUVolumeRayCastMapper)
    import vtkmodules.vtkRenderingOpenGL2  # noqa: F401  (the OpenGL render window)
    import vtkmodules.vtkRenderingVolumeOpenGL2  # noqa: F401  (the OpenGL GPU mapper)

    # pvbatch caps VTK's threads at 1 (one per MPI rank); ParaView's GUI and a plain VTK use
    # every core, so lift the cap: the CPU ray caster runs on all cores, as keylight does.
    vtkMultiThreader.SetGlobalMaximumNumberOfThreads(0)
    threads = os.cpu_count() or 1
    version = vtkVersion.GetVTKVersion()

    # The volume: voxel centres at (i + 0.5) s - h, the box [-h, h] of docs/model.md. File order
    # is memory order (x fastest, y up the file): FileLowerLeft keeps VTK from flipping y.
    reader = vtkImageReader2()
    reader.SetFileName(a.volume)
    reader.SetFileDimensionality(3)
    reader.SetDataScalarTypeToFloat()
    reader.SetDataByteOrderToLittleEndian()
    reader.SetNumberOfScalarComponents(1)
    reader.SetFileLowerLeft(True)
    reader.SetDataExtent(0, a.dims[0] - 1, 0, a.dims[1] - 1, 0, a.dims[2] - 1)
    reader.SetDataSpacing(*a.spacing)
    reader.SetDataOrigin(*[-0.5 * n * s + 0.5 * s for n, s in zip(a.dims, a.spacing)])
    reader.Update()
    lo, hi = reader.GetOutput().GetScalarRange()
    if not (math.isfinite(lo) and math.isfinite(hi)):
        fail("%s: the volume has non-finite values" % a.volume)

    colors, opacities = read_tf(a.tf)
    ctf = vtkColorTransferFunction()
    ctf.SetColorSpaceToRGB()
    for x, r, g, b in colors:
        ctf.AddRGBPoint(x, r, g, b)
    otf = vtkPiecewiseFunction()
    for x, alpha, mid, sharp in opacities:
        otf.AddPoint(x, alpha, mid, sharp)

    prop = vtkVolumeProperty()
    prop.SetColor(ctf)
    prop.SetScalarOpacity(otf)
    prop.SetScalarOpacityUnitDistance(a.unit_distance)
    prop.SetInterpolationTypeToLinear()
    prop.ShadeOn()
    prop.SetAmbient(a.fill[0])
    prop.SetDiffuse(a.fill[1])
    prop.SetSpecular(a.fill[2])
    prop.SetSpecularPower(a.fill[3])

    result = {"interpreter": sys.executable, "vtk_version": version, "peers": {}}
    width, height = a.size

    for peer in peers:
        entry = {"supported": True}
        result["peers"][peer] = entry
        if peer in ("cpu", "cpu_1thread"):
            mapper = vtkFixedPointVolumeRayCastMapper()
            mapper.SetNumberOfThreads(threads if peer == "cpu" else 1)
            entry["mapper"] = "vtkFixedPointVolumeRayCastMapper"
            entry["settings"] = "Phong (ka kd ks n = %g %g %g %g) with a headlight, no shadows" % \
                tuple(a.fill)
        else:
            mapper = vtkGPUVolumeRayCastMapper()
            entry["mapper"] = "vtkGPUVolumeRayCastMapper"
            if not hasattr(mapper, "SetVolumetricScatteringBlending"):
                entry["supported"] = False
                entry["reason"] = ("VTK %s has no vtkGPUVolumeRayCastMapper::"
                                   "SetVolumetricScatteringBlending (volumetric shadows need "
                                   "VTK >= 9.2, e.g. ParaView 5.11's pvbatch)" % version)
                continue
            mapper.SetVolumetricScatteringBlending(a.scattering_blending)
            mapper.SetGlobalIlluminationReach(a.gi_reach)
            mapper.SetUseJittering(False)
            prop.SetScatteringAnisotropy(a.anisotropy)
            entry["settings"] = ("volumetric shadows from the key light: "
                                 "VolumetricScatteringBlending %g, GlobalIlluminationReach %g, "
                                 "anisotropy %g" % (a.scattering_blending, a.gi_reach,
                                                    a.anisotropy))
        mapper.SetInputConnection(reader.GetOutputPort())
        mapper.SetAutoAdjustSampleDistances(False)
        mapper.SetSampleDistance(a.step)
        if hasattr(mapper, "SetLockSampleDistanceToInputSpacing"):
            mapper.SetLockSampleDistanceToInputSpacing(False)

        volume = vtkVolume()
        volume.SetMapper(mapper)
        volume.SetProperty(prop)
        ren = vtkRenderer()
        ren.SetBackground(*a.background)
        ren.AddVolume(volume)
        ren.AutomaticLightCreationOff()
        light = vtkLight()
        if peer != "gpu_shadows":  # keylight's fill light sits at the eye
            light.SetLightTypeToHeadlight()
        else:  # the key light, directional: it travels along --key-light
            d = a.key_light
            n = math.sqrt(sum(c * c for c in d))
            light.SetLightTypeToSceneLight()
            light.SetPositional(False)
            light.SetPosition(*[-c / n for c in d])
            light.SetFocalPoint(0.0, 0.0, 0.0)
        light.SetIntensity(1.0)
        ren.AddLight(light)

        win = vtkRenderWindow()
        win.SetOffScreenRendering(True)
        win.SetMultiSamples(0)
        win.SetSize(width, height)
        win.AddRenderer(ren)
        cam = ren.GetActiveCamera()
        cam.SetFocalPoint(0.0, 0.0, 0.0)
        cam.SetViewAngle(a.fov)
        grab = vtkWindowToImageFilter()
        grab.SetInput(win)
        grab.SetInputBufferTypeToRGB()
        grab.ReadFrontBufferOff()
        grab.ShouldRerenderOff()

        times = []
        for i, az in enumerate(a.azimuths):
            eye, up = camera_frame(a, az)
            cam.SetPosition(*eye)
            cam.SetViewUp(*up)
            ren.ResetCameraClippingRange()
            t0 = time.perf_counter()
            win.Render()
            grab.Modified()
            grab.Update()  # the image on the host, as keylight's frame
            times.append(1000.0 * (time.perf_counter() - t0))
            print("bench_peers.py: %s frame %d/%d (azimuth %g): %.1f ms%s" %
                  (peer, i + 1, len(a.azimuths), az, times[-1],
                   " (warm-up)" if i < a.warmups else ""), file=sys.stderr, flush=True)
            if i == a.warmups:
                img = grab.GetOutput()
                if a.image_prefix:
                    png = a.image_prefix + peer + ".png"
                    w = vtkPNGWriter()
                    w.SetFileName(png)
                    w.SetInputData(img)
                    w.Write()
                    entry["image"] = png
                    entry["image_azimuth_deg"] = az
        caps = win.ReportCapabilities() or ""
        for line in caps.splitlines():
            if "renderer string" in line.lower():
                entry["gl_renderer"] = line.split(":", 1)[-1].strip()
        timed = times[a.warmups:]
        entry["warmup_ms"] = times[:a.warmups]
        entry["frames_ms"] = timed
        entry["median_ms"] = statistics.median(timed)
        entry["fps"] = 1000.0 / entry["median_ms"]
        entry["threads"] = (mapper.GetNumberOfThreads()
                            if hasattr(mapper, "GetNumberOfThreads") else None)
        win.Finalize()
        del grab, win, ren, volume, mapper

    print(json.dumps(result))


if __name__ == "__main__":
    main()
