#!/usr/bin/env python3
"""Render an MJCF file with MuJoCo offscreen to a PNG: the robot at its keyframe
'standing' (or the model's initial pose when it has none), seen from the front left.

Needs an offscreen OpenGL: `MUJOCO_GL=egl` (or `osmesa`). The figure of
docs/guide/export.md was made with
    hexabot export --robot --format mjcf --out robot.xml
    MUJOCO_GL=egl python3 scripts/render_mjcf.py robot.xml docs/figures/robot-mjcf-standing.png
usage: scripts/render_mjcf.py MODEL.xml OUT.png [WIDTH HEIGHT]
"""
import struct
import sys
import zlib

import mujoco


def write_png(path, rgb):
    """An 8-bit RGB PNG, written with zlib alone (no imaging library needed)."""
    h, w, _ = rgb.shape
    raw = b"".join(b"\x00" + rgb[i].tobytes() for i in range(h))

    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF)

    with open(path, "wb") as f:
        f.write(b"\x89PNG\r\n\x1a\n")
        f.write(chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0)))
        f.write(chunk(b"IDAT", zlib.compress(raw, 9)))
        f.write(chunk(b"IEND", b""))


if len(sys.argv) < 3:
    sys.exit(__doc__)
width, height = (int(sys.argv[3]), int(sys.argv[4])) if len(sys.argv) > 4 else (640, 480)
model = mujoco.MjModel.from_xml_path(sys.argv[1])
data = mujoco.MjData(model)
if model.nkey > 0:
    mujoco.mj_resetDataKeyframe(model, data, 0)
mujoco.mj_forward(model, data)
renderer = mujoco.Renderer(model, height, width)
camera = mujoco.MjvCamera()
camera.lookat[:] = [0.0, 0.0, 0.08]  # m: about the body's height
camera.distance = 0.9
camera.azimuth = 135.0
camera.elevation = -25.0
renderer.update_scene(data, camera)
write_png(sys.argv[2], renderer.render())
print(f"wrote {sys.argv[2]} ({width} x {height})")
