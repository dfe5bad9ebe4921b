#!/usr/bin/env python3
"""Writes caustics.obj: the Cornell box with a glass sphere and a mirror on its red wall.

    cd scenes/caustics && python3 make_caustics.py

Standard library only. The room (floor, ceiling, back and side walls), the tall block and the area
light are copied from ../cornell/cornell.obj, group by group. The short block is left out and a
glass sphere takes its place. A mirror panel hangs on the red (left) wall, MIRROR_GAP in front of
it: the camera sees the wall at a slant, so the mirror shows the other side of the room, the
sphere included, and it throws a reflected image of the light onto the floor and the green wall
(a second caustic, made by a mirror instead of a lens).

The sphere is an icosphere: an icosahedron whose triangles are split into four, SUBDIVISIONS
times, each new vertex pushed out onto the sphere. Its triangles are nearly equal in size, with
no crowded poles as on a latitude-longitude sphere. 20 * 4^SUBDIVISIONS triangles.

The renderer takes a triangle's normal from its winding, (p1 - p0) x (p2 - p0), and a dielectric
needs it to tell a ray entering the glass from a ray leaving it: every sphere triangle is wound
so that its normal points out of the sphere, and the script checks that, and that the mesh is
closed (every edge shared by exactly two triangles, in opposite directions), before it writes.
"""

import math
import os
import sys

# Where the short block stood: the centre of its footprint on the floor is (185.5, 169).
CENTRE = (185.0, 85.0, 169.0)
RADIUS = 85.0  # mm: the sphere rests on the floor (y = 0) at its lowest point
SUBDIVISIONS = 5  # 20480 triangles, 10242 vertices

# The mirror panel on the red wall: its extent in y (height) and z (depth), in mm, and how far
# in front of the wall it stands. The Cornell box's red wall is not quite flat (its four corners
# are not in one plane), so each corner of the panel is placed on the wall's own triangles and
# moved MIRROR_GAP into the room.
MIRROR_Y = (60.0, 420.0)
MIRROR_Z = (80.0, 480.0)
MIRROR_GAP = 1.0

HERE = os.path.dirname(os.path.abspath(__file__))
CORNELL = os.path.join(HERE, "..", "cornell", "cornell.obj")
OUTPUT = os.path.join(HERE, "caustics.obj")


def read_groups(path):
    """The groups of an OBJ file like cornell.obj, in order: (name, material, vertices, faces).

    Each face is a list of 0-based indices into the group's own vertex list, so a group can be
    copied on its own. Handles only what cornell.obj uses: v, f with absolute vertex indices
    (no slashes), g, usemtl, mtllib and comments.
    """
    vertices = []
    groups = []
    material = None
    current = None
    with open(path, encoding="utf-8") as f:
        for line in f:
            tokens = line.split("#", 1)[0].split()
            if not tokens:
                continue
            keyword, args = tokens[0], tokens[1:]
            if keyword == "v":
                vertices.append(tuple(float(a) for a in args[:3]))
            elif keyword == "usemtl":
                material = args[0]
                current = None
            elif keyword == "g":
                current = {"name": args[0], "material": material, "faces": []}
                groups.append(current)
            elif keyword == "f":
                if current is None:
                    sys.exit(f"{path}: a face outside any group")
                current["faces"].append([int(a.split("/")[0]) - 1 for a in args])
    result = []
    for g in groups:
        used = sorted({i for face in g["faces"] for i in face})
        local = {i: k for k, i in enumerate(used)}
        faces = [[local[i] for i in face] for face in g["faces"]]
        result.append((g["name"], g["material"], [vertices[i] for i in used], faces))
    return result


def sub(a, b):
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2])


def cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def normalise(a):
    n = math.sqrt(dot(a, a))
    return (a[0] / n, a[1] / n, a[2] / n)


def wall_x(wall, y, z):
    """The x of the wall surface at (y, z): wall is a (vertices, faces) group facing along x."""
    vertices, faces = wall
    for face in faces:
        for k in range(1, len(face) - 1):  # the loader's fan: (a, b, c), (a, c, d), ...
            p, q, r = (vertices[face[0]], vertices[face[k]], vertices[face[k + 1]])
            det = (q[1] - p[1]) * (r[2] - p[2]) - (r[1] - p[1]) * (q[2] - p[2])
            u = ((y - p[1]) * (r[2] - p[2]) - (r[1] - p[1]) * (z - p[2])) / det
            v = ((q[1] - p[1]) * (z - p[2]) - (y - p[1]) * (q[2] - p[2])) / det
            if u >= -1e-9 and v >= -1e-9 and u + v <= 1 + 1e-9:
                return p[0] + u * (q[0] - p[0]) + v * (r[0] - p[0])
    sys.exit(f"({y}, {z}) is not on the wall")


def mirror_panel(wall):
    """The mirror's four corners, wound so that its normal points into the room (-x)."""
    (y0, y1), (z0, z1) = MIRROR_Y, MIRROR_Z
    corners = [(y0, z0), (y0, z1), (y1, z1), (y1, z0)]  # the wall's own order
    panel = [(float(fmt(wall_x(wall, y, z) - MIRROR_GAP)), y, z) for y, z in corners]
    if cross(sub(panel[1], panel[0]), sub(panel[2], panel[0]))[0] >= 0:
        sys.exit("the mirror faces the wall")
    # every point of the panel's two triangles (a, b, c), (a, c, d) stays in front of the wall
    for i in range(11):
        for j in range(11):
            s, t = i / 10, j / 10
            y, z = y0 + s * (y1 - y0), z0 + t * (z1 - z0)
            # the panel's x at (y, z), on the triangle of the fan that (s, t) falls in
            a, b, c, d = (p[0] for p in panel)
            x = a + t * (b - a) + s * (c - b) if t >= s else a + s * (d - a) + t * (c - d)
            gap = wall_x(wall, y, z) - x
            if not 0.25 * MIRROR_GAP < gap < 4 * MIRROR_GAP:
                sys.exit(f"the mirror is {gap} mm from the wall at y {y}, z {z}")
    return panel


def icosphere(subdivisions):
    """Unit icosphere: (vertices, triangles), every triangle wound with its normal outward."""
    t = (1.0 + math.sqrt(5.0)) / 2.0
    vertices = [
        normalise(v)
        for v in [
            (-1, t, 0), (1, t, 0), (-1, -t, 0), (1, -t, 0),
            (0, -1, t), (0, 1, t), (0, -1, -t), (0, 1, -t),
            (t, 0, -1), (t, 0, 1), (-t, 0, -1), (-t, 0, 1),
        ]
    ]  # fmt: skip
    triangles = [
        (0, 11, 5), (0, 5, 1), (0, 1, 7), (0, 7, 10), (0, 10, 11),
        (1, 5, 9), (5, 11, 4), (11, 10, 2), (10, 7, 6), (7, 1, 8),
        (3, 9, 4), (3, 4, 2), (3, 2, 6), (3, 6, 8), (3, 8, 9),
        (4, 9, 5), (2, 4, 11), (6, 2, 10), (8, 6, 7), (9, 8, 1),
    ]  # fmt: skip
    for _ in range(subdivisions):
        midpoints = {}

        def midpoint(i, j):
            key = (min(i, j), max(i, j))
            if key not in midpoints:
                a, b = vertices[i], vertices[j]
                vertices.append(normalise(((a[0] + b[0]) / 2, (a[1] + b[1]) / 2, (a[2] + b[2]) / 2)))
                midpoints[key] = len(vertices) - 1
            return midpoints[key]

        # each triangle a b c becomes four, wound the same way: the three corners and the middle
        finer = []
        for a, b, c in triangles:
            ab, bc, ca = midpoint(a, b), midpoint(b, c), midpoint(c, a)
            finer += [(a, ab, ca), (b, bc, ab), (c, ca, bc), (ab, bc, ca)]
        triangles = finer
    # outward winding: the geometric normal points the same way as the position (from the centre)
    def outward(tri):
        p0, p1, p2 = (vertices[i] for i in tri)
        return dot(cross(sub(p1, p0), sub(p2, p0)), p0) > 0

    triangles = [tri if outward(tri) else (tri[0], tri[2], tri[1]) for tri in triangles]
    return vertices, triangles


def check_sphere(vertices, triangles, centre):
    """Exits unless every triangle faces outward and every edge joins two triangles oppositely."""
    edges = {}
    for tri in triangles:
        p = [vertices[i] for i in tri]
        n = cross(sub(p[1], p[0]), sub(p[2], p[0]))
        middle = tuple((p[0][k] + p[1][k] + p[2][k]) / 3 - centre[k] for k in range(3))
        if dot(n, middle) <= 0:
            sys.exit(f"triangle {tri} faces inward")
        for a, b in [(tri[0], tri[1]), (tri[1], tri[2]), (tri[2], tri[0])]:
            edges[(a, b)] = edges.get((a, b), 0) + 1
    for (a, b), count in edges.items():
        if count != 1 or edges.get((b, a)) != 1:
            sys.exit(f"edge {a}-{b} is not shared by exactly two oppositely wound triangles")


def check_clear(centre, radius, block):
    """Exits unless the sphere stays inside the room and out of the tall block (in plan view)."""
    x, y, z = centre
    if not (radius < x < 549.6 - radius and radius < z < 559.2 - radius and y - radius >= 0 and y + radius < 548.8):
        sys.exit("the sphere pokes through a wall")
    corners = [(v[0], v[2]) for v in block]  # the block's top face, seen from above
    for (ax, az), (bx, bz) in zip(corners, corners[1:] + corners[:1]):
        ex, ez = bx - ax, bz - az
        t = max(0.0, min(1.0, ((x - ax) * ex + (z - az) * ez) / (ex * ex + ez * ez)))
        if math.hypot(x - ax - t * ex, z - az - t * ez) <= radius:
            sys.exit("the sphere touches the tall block")


def fmt(x):
    """A coordinate in mm, to 1 µm, without trailing zeros."""
    s = f"{x:.4f}".rstrip("0").rstrip(".")
    return "0" if s == "-0" else s


def main():
    groups = read_groups(CORNELL)
    kept = [g for g in groups if not g[0].startswith("short_block")]
    walls = [g for g in groups if g[0] == "red_left_wall"]
    if len(kept) != len(groups) - 5 or len(walls) != 1:
        sys.exit(f"{CORNELL}: expected the short block as five groups, and a red_left_wall")
    panel = mirror_panel(walls[0][2:])
    top = [g for g in groups if g[0] == "tall_block_top"]
    check_clear(CENTRE, RADIUS, top[0][2])
    # the sphere's mesh, placed at CENTRE with radius RADIUS, rounded as it will be written
    unit, triangles = icosphere(SUBDIVISIONS)
    sphere = [tuple(float(fmt(CENTRE[k] + RADIUS * v[k])) for k in range(3)) for v in unit]
    check_sphere(sphere, triangles, CENTRE)

    centre = " ".join(fmt(c) for c in CENTRE)
    (y0, y1), (z0, z1) = ((fmt(a), fmt(b)) for a, b in (MIRROR_Y, MIRROR_Z))
    width, height = fmt(MIRROR_Z[1] - MIRROR_Z[0]), fmt(MIRROR_Y[1] - MIRROR_Y[0])
    out = []
    out.append(f"""\
# Cornell box with a glass sphere and a mirror: caustics for pure path tracing.
# Written by make_caustics.py (do not edit by hand: change the script and run it again).
#
# Units: millimetres, +y up, the open side of the box faces -z, as in ../cornell/cornell.obj,
# whose room (floor, ceiling, back and side walls), tall block and area light are copied here
# unchanged.
#   glass_sphere: icosphere of {len(triangles)} triangles, centre {centre}, radius {fmt(RADIUS)},
#     resting on the floor where the short block stood; normals point out of the sphere.
#   mirror: a {width} mm wide, {height} mm tall panel on the red wall, {fmt(MIRROR_GAP)} mm in front of it,
#     from z {z0} to {z1} and y {y0} to {y1}; normal into the room.
#   the tall block stays as in the Cornell box, white.
# Normal of a face (a, b, c, ...) = (b - a) x (c - a). Quads are split into (a, b, c), (a, c, d).
#
# Materials are in caustics.mtl: white, red, green, light, glass, mirror.
mtllib caustics.mtl""")
    count = 0
    material = None

    def group(name, mat, vertices, faces):
        nonlocal count, material
        if mat != material:
            out.append(f"\nusemtl {mat}")
            material = mat
        out.append(f"g {name}")
        for v in vertices:
            out.append("v " + " ".join(fmt(c) for c in v))
        for face in faces:
            out.append("f " + " ".join(str(count + 1 + i) for i in face))
        count += len(vertices)

    for name, mat, vertices, faces in kept:
        group(name, mat, vertices, faces)
    group("mirror", "mirror", panel, [[0, 1, 2, 3]])
    group("glass_sphere", "glass", sphere, triangles)
    # simtrax's loader reads a file's last line twice: a face there would be loaded twice.
    out.append(f"\n# End of {os.path.basename(OUTPUT)}.")

    with open(OUTPUT, "w", encoding="utf-8", newline="\n") as f:
        f.write("\n".join(out) + "\n")
    quads = sum(len(g[3]) for g in kept) + 1
    print(f"wrote {OUTPUT}: {quads} quads and {len(triangles)} sphere triangles, {count} vertices")


if __name__ == "__main__":
    main()
