#!/usr/bin/env python3
"""A turntable of a volume to PNGs and a cue ablation (the four modes side by side), with the
keylight Python module and matplotlib.

    PYTHONPATH=build/python python3 docs/examples/turntable.py [VOLUME] [--out DIR] [--frames N]

Without VOLUME it renders the built-in scene. One Renderer serves every frame: the turntable
only moves the camera, so the light volume is built once and each frame is a ray cast (the
printed kernel counts show it). Existing files are not replaced without --force.
"""
import argparse
import os
import sys

import matplotlib

matplotlib.use("Agg")  # files only, no display
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import keylight  # noqa: E402


def save_png(path, image, force):
    if os.path.exists(path) and not force:
        sys.exit(f"turntable.py: {path} exists; pass --force to overwrite it")
    # Linear RGB clamped to [0, 1], 8 bits, no gamma: as `keylight render -o x.png` writes it.
    plt.imsave(path, np.clip(image, 0.0, 1.0))


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("volume", nargs="?", help=".nrrd/.nhdr/.mhd/.mha (default: built-in scene)")
    parser.add_argument("--out", default="turntable", help="output folder (default: turntable)")
    parser.add_argument("--frames", type=int, default=24, help="turntable frames (default: 24)")
    parser.add_argument("--size", type=int, nargs=2, default=(256, 256), metavar=("W", "H"))
    parser.add_argument("--tf", help="transfer function (default: scene or ct-bone)")
    parser.add_argument("--up", default="+z", help="world axis that points up (default: +z)")
    parser.add_argument("--elevation", type=float, default=20.0)
    parser.add_argument("--force", action="store_true", help="overwrite existing PNGs")
    args = parser.parse_args()
    if args.frames < 1:
        parser.error("--frames: expected at least 1")

    if args.volume:
        volume, spacing = keylight.read_volume(args.volume)
        renderer = keylight.Renderer(volume, spacing, tf=args.tf or "ct-bone")
        name = os.path.splitext(os.path.basename(args.volume))[0]
    else:
        volume, spacing = keylight.scene(128)
        renderer = keylight.Renderer(volume, spacing, tf=args.tf or "scene", window=(0, 1))
        name = "scene"
    print(f"{name}: {volume.shape[::-1]} voxels (x, y, z), spacing {spacing}, "
          f"device {renderer.device.get('name', renderer.device['backend'])}")
    os.makedirs(args.out, exist_ok=True)
    view = {"size": tuple(args.size), "up": args.up, "light": (-1, -1, -1)}

    # Turntable: the camera orbits, the key light stays fixed in the volume's frame.
    renderer.reset_stats()
    for i in range(args.frames):
        azimuth = 30.0 + 360.0 * i / args.frames
        image = renderer.render(camera=(azimuth, args.elevation, 3.2), **view)
        save_png(os.path.join(args.out, f"{name}_{i:03d}.png"), image, args.force)
    kernels = renderer.stats()["kernels"]
    count = lambda k: kernels.get(k, {"enqueues": 0})["enqueues"]  # noqa: E731
    print(f"turntable: {args.frames} frames in {args.out}/, {count('raycast')} ray casts, "
          f"{count('light_volume')} light volume(s), {count('shape_filter')} g volume(s)")

    # Cue ablation (the paper's Fig. 3 layout): key light only, + fill light, + object-space
    # cue, both. Only the ray cast differs between them.
    modes = ["GI", "GI+L", "GI+O", "GI+L+O"]
    images = [renderer.render(mode=m, camera=(30.0, args.elevation, 3.2), **view) for m in modes]
    figure, axes = plt.subplots(1, len(modes), figsize=(3.2 * len(modes), 3.6))
    for axis, mode, image in zip(axes, modes, images):
        axis.imshow(np.clip(image, 0.0, 1.0))
        axis.set_title(mode)
        axis.axis("off")
    figure.tight_layout()
    ablation = os.path.join(args.out, f"{name}_ablation.png")
    if os.path.exists(ablation) and not args.force:
        sys.exit(f"turntable.py: {ablation} exists; pass --force to overwrite it")
    figure.savefig(ablation, dpi=100)
    print(f"cue ablation: {ablation}")


if __name__ == "__main__":
    main()
