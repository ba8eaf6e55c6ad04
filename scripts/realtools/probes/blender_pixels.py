# blender -b --factory-startup -P blender_pixels.py -- CHECK PNG SCENE.GLB [ARGS...]
# Pixel checks of a render made through open.py, with the camera and sun read from scene.glb
# (glTF axes, y up for the tutorial). Prints one line "PIXELS_JSON: {...}". Checks:
#   sphere MOTION FRAME_TIME   the tutorial's ball: its pixels (warm: red above blue) against the
#                              pinhole projection of the ball at motion_data.txt's position;
#   shadow MOTION FRAME_TIME   the floor (y = 0) pixels whose ray towards the sun passes through the
#                              ball's inner 80 % (the shadow's core, not hidden by the ball) against
#                              the floor pixels 2.5 to 5 radii from the shadow's centre, out of it;
#   colours                    the fraction of pixels, left of the colour bar, with the saturated
#                              blue or red of the Cool-to-Warm map's ends (coloured particles seen),
#                              and the same two kinds of pixels in the right quarter (the colour bar);
#   green                      pixels whose green exceeds red and blue by 0.15 (a green texture).
import csv
import json
import math
import os
import struct
import sys

import bpy
import numpy as np

argv = sys.argv[sys.argv.index("--") + 1:]
check, png, glb = argv[0], argv[1], argv[2]
b = open(glb, "rb").read()
g = json.loads(b[20:20 + struct.unpack_from("<I", b, 12)[0]])
img = bpy.data.images.load(png)
W, H = img.size
# Rows bottom-up; the PNG's sRGB values as written (Blender keeps byte images' values).
pix = np.array(img.pixels[:], dtype=np.float64).reshape(H, W, 4)[:, :, :3]


def quat_rotate(q, v):
    x, y, z, w = q
    u = np.array([x, y, z])
    t = 2.0 * np.cross(u, v)
    return v + w * t + np.cross(u, t)


cam_node = next(n for n in g["nodes"] if "camera" in n)
cam = g["cameras"][cam_node["camera"]]["perspective"]
eye = np.array(cam_node["translation"])
q = cam_node.get("rotation", [0, 0, 0, 1])
right, up, fwd = (quat_rotate(q, np.array(v, float)) for v in ([1, 0, 0], [0, 1, 0], [0, 0, -1]))
f = (H / 2) / math.tan(cam["yfov"] / 2)
xs, ys = np.meshgrid(np.arange(W) + 0.5, np.arange(H) + 0.5)
rays = fwd[None, None, :] + ((xs - W / 2) / f)[:, :, None] * right + ((ys - H / 2) / f)[:, :, None] * up
rays /= np.linalg.norm(rays, axis=2)[:, :, None]
sun_node = next(n for n in g["nodes"] if n.get("name") == "sun")
sun = quat_rotate(sun_node["rotation"], np.array([0.0, 0.0, -1.0]))   # the way the light travels


def ball(motion, t):
    rows = list(csv.DictReader(open(motion)))
    r = min(rows, key=lambda r: abs(float(r["time"]) - t))
    return np.array([float(r["x"]), float(r["y"]), float(r["z"])]), float(r["radius"])


def hits_sphere(origin, dirs, c, rad):
    oc = origin - c
    bq = np.einsum("...k,k->...", dirs, oc) if oc.ndim == 1 else np.einsum("...k,...k->...", dirs, oc)
    cq = (np.einsum("...k,...k->...", oc, oc) if oc.ndim > 1 else oc @ oc) - rad * rad
    return bq * bq - cq >= 0.0, bq, cq


out = {"check": check, "size": [W, H]}
if check in ("sphere", "shadow"):
    c, rad = ball(argv[3], float(argv[4]))
    lum = pix @ np.array([0.2126, 0.7152, 0.0722])
    hit, bq, cq = hits_sphere(eye, rays, c, rad)
    t_ball = np.where(hit, -bq - np.sqrt(np.maximum(bq * bq - cq, 0.0)), np.inf)
    if check == "sphere":
        warm = (pix[:, :, 0] - pix[:, :, 2]) > 3.5 / 255
        out["n_sphere_px"] = int(warm.sum())
        out["want_area_px"] = int(hit.sum())
        yy, xx = np.nonzero(warm)
        wy, wx = np.nonzero(hit)
        if len(xx):
            out["centre"] = [float(xx.mean() + 0.5), float(yy.mean() + 0.5)]
        out["want_centre"] = [float(wx.mean() + 0.5), float(wy.mean() + 0.5)]
    else:
        t_floor = np.where(rays[:, :, 1] < 0, -eye[1] / np.where(rays[:, :, 1] < 0, rays[:, :, 1], -1), np.inf)
        p = eye[None, None, :] + t_floor[:, :, None] * rays
        floor = np.isfinite(t_floor) & (t_floor < t_ball)
        # The floor face's extent, from its mesh's POSITION min/max.
        wnode = next(n for n in g["nodes"] if n.get("name") == "wall_0")
        acc = g["accessors"][g["meshes"][wnode["mesh"]]["primitives"][0]["attributes"]["POSITION"]]
        lo, hi = np.array(acc["min"]), np.array(acc["max"])
        floor &= (p[:, :, 0] > lo[0] + 1e-4) & (p[:, :, 0] < hi[0] - 1e-4) & (p[:, :, 2] > lo[2] + 1e-4) & (p[:, :, 2] < hi[2] - 1e-4)
        # Towards the sun from each floor point: how close it passes to the ball's centre.
        towards = -sun
        oc = c[None, None, :] - p
        along = oc @ towards
        miss = np.linalg.norm(oc - along[:, :, None] * towards[None, None, :], axis=2)
        core = floor & (along > 0) & (miss < 0.8 * rad)
        shadow_c = c - sun * (c[1] / -sun[1])
        dist = np.linalg.norm((p - shadow_c[None, None, :])[:, :, [0, 2]], axis=2)
        beside = floor & ~((along > 0) & (miss < 1.3 * rad)) & (dist > 2.5 * rad) & (dist < 5.0 * rad)
        out.update({"n_core_px": int(core.sum()), "n_beside_px": int(beside.sum()),
                    "core_lum": float(lum[core].mean()) if core.any() else None,
                    "beside_lum": float(lum[beside].mean()) if beside.any() else None})
elif check == "colours":
    # Left of the colour bar (the right quarter of the image holds it).
    left = pix[:, : int(0.72 * W)]
    r, gg, bb = left[:, :, 0], left[:, :, 1], left[:, :, 2]
    blue = (bb - r > 0.25) & (bb - gg > 0.2)
    red = (r - gg > 0.3) & (r - bb > 0.2)
    out.update({"blue_fraction": float(blue.mean()), "red_fraction": float(red.mean())})
    # The colour bar (right quarter): pixels of the map's blue and red ends.
    bar = pix[:, int(0.72 * W):]
    r, gg, bb = bar[:, :, 0], bar[:, :, 1], bar[:, :, 2]
    out.update({"bar_low_px": int(((bb - r > 0.25) & (bb - gg > 0.2)).sum()),
                "bar_high_px": int(((r - gg > 0.3) & (r - bb > 0.2)).sum())})
elif check == "green":
    r, gg, bb = pix[:, :, 0], pix[:, :, 1], pix[:, :, 2]
    out["green_px"] = int(((gg - r > 0.15) & (gg - bb > 0.15)).sum())
print("PIXELS_JSON: " + json.dumps(out))
sys.stdout.flush()
os._exit(0)
