#!/usr/bin/env python3
"""Writes hole_block.stl: the peg-in-hole fixture of nominal.toml as one solid.

A block 100 x 100 x 50 mm with a square hole 31 mm across and 30 mm deep in
its top, chamfered 4 mm at 45 degrees (39 mm across at the top face): the
hole_base, the four walls, the four rims and the four chamfer boxes of
nominal.toml in one closed surface. The frame is the block's: origin on the
hole's axis in the bottom face, z up; nominal.toml's hole is at
(0.55, 0.133) on a table whose top is z = 0, so the block stands at
position = [0.55, 0.133, 0].

ASCII STL in metres, so the diff shows the numbers; every coordinate is a
whole or half millimetre and written with 4 decimals, so each vertex shared
by several triangles is written identically and the surface is watertight.
Triangles are counter-clockwise seen from outside (outward normals); the
script checks that every edge is shared by two triangles running it in
opposite directions and that the enclosed volume is the drawing's.

Standard library only: python3 make_hole_block.py (writes beside itself).
"""

import os

MM = 0.001
HALF_OUTER = 50.0  # block half-width, mm
HEIGHT = 50.0  # block height, mm
HALF_HOLE = 15.5  # hole half-width, mm (31 mm: 0.5 mm clearance around a 30 mm peg)
DEPTH = 30.0  # from the top face to the hole's bottom, mm
CHAMFER = 4.0  # 45 degree chamfer, mm (the hole is 39 mm across at the top)

Z_BOTTOM = HEIGHT - DEPTH  # 20: the hole's bottom
Z_CHAMFER = HEIGHT - CHAMFER  # 46: where the chamfer meets the walls
HALF_TOP = HALF_HOLE + CHAMFER  # 19.5


def square(h, z):
    """Corners of a square of half-width h at height z, counter-clockwise seen from +z."""
    return [(-h, -h, z), (h, -h, z), (h, h, z), (-h, h, z)]


def sub(a, b):
    return tuple(x - y for x, y in zip(a, b))


def cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def dot(a, b):
    return sum(x * y for x, y in zip(a, b))


triangles = []


def quad(a, b, c, d, outward):
    """Two triangles of the planar quad a b c d (in order round it), wound so that their
    normal points along `outward`."""
    n = cross(sub(b, a), sub(c, a))
    if dot(n, outward) < 0:
        a, b, c, d = d, c, b, a
    triangles.append((a, b, c))
    triangles.append((a, c, d))


outer_bottom = square(HALF_OUTER, 0.0)
outer_top = square(HALF_OUTER, HEIGHT)
rim = square(HALF_TOP, HEIGHT)
lip = square(HALF_HOLE, Z_CHAMFER)
floor = square(HALF_HOLE, Z_BOTTOM)

# Outward directions of the four sides, in the order of square()'s edges (-y, +x, +y, -x).
sides = [(0, -1, 0), (1, 0, 0), (0, 1, 0), (-1, 0, 0)]

quad(*outer_bottom, outward=(0, 0, -1))
for i, out in enumerate(sides):
    j = (i + 1) % 4
    # the block's outer walls
    quad(outer_bottom[i], outer_bottom[j], outer_top[j], outer_top[i], out)
    # the top face: a ring between the outer edge and the chamfer's top edge
    quad(outer_top[i], outer_top[j], rim[j], rim[i], (0, 0, 1))
    # the chamfer, facing up and into the hole
    inward = tuple(-x for x in out)
    quad(rim[i], rim[j], lip[j], lip[i], (inward[0], inward[1], 1))
    # the hole's walls, facing into the hole
    quad(lip[i], lip[j], floor[j], floor[i], inward)
quad(*floor, outward=(0, 0, 1))


def fmt(v):
    return " ".join(f"{x * MM:.4f}" for x in v)


def check():
    edges = {}
    for t in triangles:
        for e in [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])]:
            assert e not in edges, f"edge {e} run twice the same way"
            edges[e] = True
    for a, b in edges:
        assert (b, a) in edges, f"edge {a} -> {b} borders one triangle only"
    volume = sum(dot(a, cross(b, c)) for a, b, c in triangles) / 6.0
    frustum = CHAMFER / 3.0 * ((2 * HALF_HOLE) ** 2 + (2 * HALF_TOP) ** 2 + (2 * HALF_HOLE) * (2 * HALF_TOP))
    expected = (2 * HALF_OUTER) ** 2 * HEIGHT - (2 * HALF_HOLE) ** 2 * (Z_CHAMFER - Z_BOTTOM) - frustum
    assert abs(volume - expected) < 1e-6, (volume, expected)
    return volume


def main():
    volume_mm3 = check()
    path = os.path.join(os.path.dirname(os.path.abspath(__file__)), "hole_block.stl")
    lines = ["solid hole_block"]
    for a, b, c in triangles:
        n = cross(sub(b, a), sub(c, a))
        length = dot(n, n) ** 0.5
        lines.append("  facet normal " + " ".join(f"{x / length:.6f}" for x in n))
        lines.append("    outer loop")
        for v in (a, b, c):
            lines.append("      vertex " + fmt(v))
        lines.append("    endloop")
        lines.append("  endfacet")
    lines.append("endsolid hole_block")
    with open(path, "w", newline="\n") as f:
        f.write("\n".join(lines) + "\n")
    print(f"{os.path.basename(path)}: {len(triangles)} triangles, {volume_mm3:.1f} mm^3")


if __name__ == "__main__":
    main()
