#!/usr/bin/env python3
"""Write examples/orifice_plate.stl: a square plate (side 40 mm, in the plane z = 0, centred on the
origin) with a round central hole (radius 8 mm), as an ASCII STL in millimetres (scene: scale = 0.001).

Triangulation: N points on the hole circle and, at the same angles, N points on the square's edge
(the ray from the centre at that angle meets the square there); N is a multiple of 8 so the four
corners (at 45° + k·90°) are among them. Each quad between the two rings is two triangles.
Usage: python3 gen_orifice_plate.py [N] (default 48)."""
import math
import sys

n = int(sys.argv[1]) if len(sys.argv) > 1 else 48
assert n % 8 == 0, "N must be a multiple of 8"
half, hole = 20.0, 8.0  # mm
inner, outer = [], []
for i in range(n):
    t = 2 * math.pi * i / n
    c, s = math.cos(t), math.sin(t)
    inner.append((hole * c, hole * s))
    r = half / max(abs(c), abs(s))
    outer.append((r * c, r * s))

def facet(a, b, c):
    return ("  facet normal 0 0 1\n    outer loop\n"
            + "".join(f"      vertex {p[0]:.6f} {p[1]:.6f} 0\n" for p in (a, b, c))
            + "    endloop\n  endfacet\n")

out = ["solid orifice_plate\n"]
for i in range(n):
    j = (i + 1) % n
    # counter-clockwise seen from +z, so the normal is +z
    out.append(facet(inner[i], outer[i], outer[j]))
    out.append(facet(inner[i], outer[j], inner[j]))
out.append("endsolid orifice_plate\n")
path = __file__.rsplit("/", 1)[0] + "/orifice_plate.stl" if "/" in __file__ else "orifice_plate.stl"
with open(path, "w") as f:
    f.write("".join(out))
print(f"{path}: {2 * n} triangles")
