#!/usr/bin/env python3
"""Writes robots/meshes/fr3/*.obj: the FR3-class arm's collision meshes, written for the project,
and benchmarks/fr3_primitives.urdf, the same arm with the cylinders instead of the meshes.

Each link is the union of a few closed cylinders (joint housings and the tubes between them) in
the link's URDF frame (fr3.urdf: Craig's modified DH frames, z = the link's joint axis), with the
published FR3 link offsets (0.333, 0.316, 0.0825, 0.384, 0.088, 0.107 m). They are not the
manufacturer's meshes, which are not redistributed here: they have the same layout (housings
perpendicular to the tubes, L-shaped links), so they exercise the capsule cover the way a real
description does. Deterministic: rerunning rewrites the same files.
"""
import math
import os
import sys

SEGMENTS = 20

# link -> [(p0, p1, radius)] in the link frame, metres.
LINKS = {
    "link0": [((0, 0, 0.0), (0, 0, 0.2), 0.09), ((-0.13, 0, 0.05), (-0.05, 0, 0.05), 0.045)],
    "link1": [((0, 0, -0.19), (0, 0, -0.03), 0.06), ((0, -0.07, 0), (0, 0.07, 0), 0.06)],
    "link2": [((0, 0, -0.07), (0, 0, 0.07), 0.06), ((0, 0, 0), (0, -0.2, 0), 0.06)],
    "link3": [((0, 0, -0.12), (0, 0, 0.0), 0.06), ((0, 0, 0), (0.0825, 0, 0), 0.055),
              ((0.0825, -0.06, 0), (0.0825, 0.06, 0), 0.055)],
    "link4": [((0, 0, -0.06), (0, 0, 0.06), 0.055), ((0, 0, 0), (-0.0825, 0, 0), 0.055),
              ((-0.0825, 0, 0), (-0.0825, 0.1, 0), 0.055)],
    "link5": [((0, 0, -0.28), (0, 0, -0.05), 0.05), ((0, -0.06, 0), (0, 0.06, 0), 0.055)],
    "link6": [((0, 0, -0.06), (0, 0, 0.06), 0.05), ((0, 0, 0), (0.088, 0, 0), 0.045)],
    "link7": [((0, 0, -0.04), (0, 0, 0.1), 0.045)],
}


def sub(a, b):
    return tuple(x - y for x, y in zip(a, b))


def cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def unit(a):
    n = math.sqrt(sum(x * x for x in a))
    return tuple(x / n for x in a)


def cylinder(p0, p1, r, offset):
    """Vertices and 1-based faces of a closed cylinder from p0 to p1."""
    axis = unit(sub(p1, p0))
    helper = (1, 0, 0) if abs(axis[0]) < 0.9 else (0, 1, 0)
    u = unit(cross(axis, helper))
    v = cross(axis, u)
    verts, faces = [], []
    for end in (p0, p1):
        for k in range(SEGMENTS):
            a = 2 * math.pi * k / SEGMENTS
            verts.append(tuple(end[i] + r * (math.cos(a) * u[i] + math.sin(a) * v[i]) for i in range(3)))
    verts += [p0, p1]
    c0, c1 = offset + 2 * SEGMENTS + 1, offset + 2 * SEGMENTS + 2
    for k in range(SEGMENTS):
        a0, a1 = offset + 1 + k, offset + 1 + (k + 1) % SEGMENTS
        b0, b1 = a0 + SEGMENTS, a1 + SEGMENTS
        faces += [(a0, a1, b1), (a0, b1, b0), (c0, a1, a0), (c1, b0, b1)]
    return verts, faces


def rpy_for(axis):
    """URDF rpy turning a cylinder's z onto the given coordinate axis."""
    if abs(axis[0]) > 0.5:
        return "0 1.5707963267948966 0"
    if abs(axis[1]) > 0.5:
        return "1.5707963267948966 0 0"
    return "0 0 0"


def primitives_urdf(fr3_urdf):
    """fr3.urdf with every mesh replaced by the cylinders it was made of (URDF cylinders are
    capsules in nbv::robot, so this arm is slightly larger than the meshes): the primitive twin
    that bench_planning times the capsule cover against."""
    import re
    text = open(fr3_urdf).read()

    def repl(m):
        link = m.group(1)
        out = []
        for p0, p1, r in LINKS[link]:
            c = tuple(0.5 * (a + b) for a, b in zip(p0, p1))
            d = sub(p1, p0)
            length = math.sqrt(sum(x * x for x in d))
            out.append('<collision><origin xyz="%g %g %g" rpy="%s"/><geometry><cylinder radius="%g" length="%g"/>'
                       '</geometry></collision>' % (c + (rpy_for(unit(d)), r, length)))
        return "\n    ".join(out)

    text = re.sub(r'<collision><origin xyz="0 0 0" rpy="0 0 0"/><geometry><mesh filename="meshes/fr3/(link\d)\.obj"/>'
                  r'</geometry></collision>', repl, text)
    return text.replace('<robot name="fr3">', '<!-- written by scripts/make_fr3_meshes.py: fr3.urdf with primitives -->\n<robot name="fr3_primitives">')


def main():
    out_dir = sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__), "..", "robots", "meshes", "fr3")
    os.makedirs(out_dir, exist_ok=True)
    for link, parts in LINKS.items():
        verts, faces = [], []
        for p0, p1, r in parts:
            v, f = cylinder(p0, p1, r, len(verts))
            verts += v
            faces += f
        with open(os.path.join(out_dir, link + ".obj"), "w") as out:
            out.write("# FR3-class %s collision mesh, written by scripts/make_fr3_meshes.py (link frame, metres)\n" % link)
            for x in verts:
                out.write("v %.6f %.6f %.6f\n" % x)
            for f in faces:
                out.write("f %d %d %d\n" % f)
    root = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")
    with open(os.path.join(root, "benchmarks", "fr3_primitives.urdf"), "w") as out:
        out.write(primitives_urdf(os.path.join(root, "robots", "fr3.urdf")))


if __name__ == "__main__":
    main()
