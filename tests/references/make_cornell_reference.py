#!/usr/bin/env python3
"""An independent reference image of the Cornell box, rendered by Mitsuba 3.

Builds, from our own scene files, the scene `trax render --light-file
scenes/cornell/area-only.light --background 0 0 0` renders, and renders it with Mitsuba's
`path` integrator in the `scalar_rgb` variant (CPU, RGB):

- the triangles of `scenes/cornell/cornell.obj` (each face `f a b c d ...` split into the fan
  (a, b, c), (a, c, d), ... as our loader splits it), one Mitsuba mesh per material, with face
  normals (p1 - p0) x (p2 - p0);
- each material's `Kd` (cornell.mtl) as a two-sided `diffuse` BSDF's RGB reflectance (our
  kernels shade a Lambertian surface alike from both sides);
- the material with `Ke` as an `area` emitter of that RGB radiance, which Mitsuba makes
  one-sided: it shines toward the face normal, as our emitters do (the script checks that the
  light's normal as Mitsuba sees it points the way ours does, down);
- no point light (`area-only.light` must give intensity 0 0 0), no environment: a ray that
  leaves the box brings back black;
- the pinhole camera of `cornell.view`: our camera ray through image-plane point (x, y) in
  [-1, 1]^2 (x to the right, y up) is norm(gaze + x u / d + y v / d), with u = norm(up x -gaze)
  = norm(gaze x up), v = -gaze x u and d the image plane's distance (trax-sim's camera.rs and
  make_ray), so for a square image the field of view is 2 atan(1 / d) across and up (the
  window's numbers set only the aspect ratio). Mitsuba's `perspective` with `look_at(eye,
  eye + gaze, up)` and that field of view along x has the same pinhole and the same direction,
  gaze x up, on the image's right. Mitsuba's film row 0 is the top of the image, ours the
  bottom (step 01: row i counts from the bottom), so the table counts rows from the bottom;
- a box pixel filter of one pixel (Mitsuba's `box`, radius 1/2: each sample counts in its own
  pixel only, samples uniform in the pixel), Mitsuba's `independent` sampler;
- `max_depth` = 8 path segments (Mitsuba counts as our `--ray-depth`: 1 shows only what
  emits, 2 is direct light; the script checks the first), Russian roulette off
  (`rr_depth` beyond `max_depth`).

It renders `--renders` independent images (seeds 0, 1, ...) of `--spp` samples a pixel each,
averages them, and writes, for every block of `--block` x `--block` pixels, the block's mean
and the standard error of that mean, per channel: the error from the per-pixel variance over
the renders, pooled over the block's pixels (n (K - 1) degrees of freedom for n pixels and K
renders). Run it from the repository's root; the README beside this script says how the
committed table was made. CI does not run it.
"""

import argparse
import math
import os
import sys
import tempfile
import time

import numpy as np

import mitsuba as mi

mi.set_variant("scalar_rgb")
from mitsuba import ScalarTransform4f as T  # noqa: E402


class SceneFileError(Exception):
    pass


def numbers(path):
    """The numbers of a `.view` or `.light` file, `#` comments dropped (as our reader does)."""
    out = []
    with open(path) as f:
        for lineno, line in enumerate(f, 1):
            for word in line.split("#", 1)[0].split():
                try:
                    out.append(float(word))
                except ValueError:
                    raise SceneFileError(f"{path}:{lineno}: not a number: {word!r}")
    return out


def read_mtl(path):
    """Kd and Ke of each material of an MTL file."""
    materials, current = {}, None
    with open(path) as f:
        for lineno, line in enumerate(f, 1):
            words = line.split("#", 1)[0].split()
            if not words:
                continue
            if words[0] == "newmtl":
                current = words[1]
                materials[current] = {"Kd": (0.0, 0.0, 0.0), "Ke": (0.0, 0.0, 0.0)}
            elif words[0] in ("Kd", "Ke"):
                if current is None or len(words) != 4:
                    raise SceneFileError(f"{path}:{lineno}: {words[0]} needs a material and 3 numbers")
                materials[current][words[0]] = tuple(float(w) for w in words[1:])
    return materials


def read_obj(path):
    """The triangles of an OBJ file, grouped by material: {material: [(p0, p1, p2), ...]}."""
    vertices, triangles, material, mtllib = [], {}, None, None
    with open(path) as f:
        for lineno, line in enumerate(f, 1):
            words = line.split("#", 1)[0].split()
            if not words:
                continue
            if words[0] == "mtllib":
                mtllib = os.path.join(os.path.dirname(path), words[1])
            elif words[0] == "usemtl":
                material = words[1]
            elif words[0] == "v":
                vertices.append(tuple(float(w) for w in words[1:4]))
            elif words[0] == "f":
                if material is None:
                    raise SceneFileError(f"{path}:{lineno}: a face before any usemtl")
                ids = []
                for w in words[1:]:
                    k = int(w.split("/")[0])
                    ids.append(k - 1 if k > 0 else len(vertices) + k)
                for a in range(1, len(ids) - 1):
                    triangles.setdefault(material, []).append(
                        tuple(vertices[ids[k]] for k in (0, a, a + 1))
                    )
    return triangles, mtllib


def write_triangles_obj(path, tris):
    with open(path, "w") as f:
        for t in tris:
            for p in t:
                f.write("v %.9g %.9g %.9g\n" % p)
        for k in range(len(tris)):
            f.write("f %d %d %d\n" % (3 * k + 1, 3 * k + 2, 3 * k + 3))


def face_normal(t):
    p0, p1, p2 = (np.array(p) for p in t)
    n = np.cross(p1 - p0, p2 - p0)
    return n / np.linalg.norm(n)


def build_scene(scene_dir, size, max_depth, tmp):
    obj = os.path.join(scene_dir, "cornell.obj")
    view = numbers(os.path.join(scene_dir, "cornell.view"))
    light = numbers(os.path.join(scene_dir, "area-only.light"))
    if len(view) != 15:
        raise SceneFileError(f"cornell.view: 15 numbers expected, found {len(view)}")
    if light[3:6] != [0.0, 0.0, 0.0]:
        raise SceneFileError(f"area-only.light: the point light must be off, found {light[3:6]}")
    triangles, mtllib = read_obj(obj)
    materials = read_mtl(mtllib)

    eye, gaze, up = view[0:3], view[3:6], view[6:9]
    aperture, (left, right, bottom, top), distance = view[9], view[10:14], view[14]
    if aperture != 0.0:
        raise SceneFileError("cornell.view: a pinhole camera (aperture 0) expected")
    if (right - left) != (top - bottom):
        raise SceneFileError("cornell.view: a square window expected")
    # our ray: norm(gaze + x U + y V), |U| = 1 / d, x in [-1, 1]: tan(fov / 2) = 1 / d
    fov = math.degrees(2.0 * math.atan(1.0 / distance))
    target = [e + g for e, g in zip(eye, gaze)]

    shapes, emitter_normals = {}, []
    for name, tris in triangles.items():
        m = materials[name]
        path = os.path.join(tmp, f"{name}.obj")
        write_triangles_obj(path, tris)
        shape = {
            "type": "obj",
            "filename": path,
            "face_normals": True,
            "bsdf": {"type": "twosided", "bsdf": {"type": "diffuse", "reflectance": {"type": "rgb", "value": list(m["Kd"])}}},
        }
        if any(m["Ke"]):
            shape["emitter"] = {"type": "area", "radiance": {"type": "rgb", "value": list(m["Ke"])}}
            emitter_normals += [(name, face_normal(t), t) for t in tris]
        shapes[name] = shape

    scene = {
        "type": "scene",
        "integrator": {"type": "path", "max_depth": max_depth, "rr_depth": max_depth + 100, "hide_emitters": False, "block_size": 16},
        "sensor": {
            "type": "perspective",
            "fov": fov,
            "fov_axis": "x",
            "near_clip": 1.0,
            "far_clip": 1e5,
            "to_world": T().look_at(origin=eye, target=target, up=up),
            "film": {
                "type": "hdrfilm",
                "width": size,
                "height": size,
                "rfilter": {"type": "box"},
                "pixel_format": "rgb",
                "component_format": "float32",
            },
            "sampler": {"type": "independent", "sample_count": 1},
        },
        **shapes,
    }
    return mi.load_dict(scene), emitter_normals, fov


def check_emitter_orientation(scene, emitter_normals):
    """Mitsuba's normal of each emitting triangle is ours, (p1 - p0) x (p2 - p0)."""
    for name, n, t in emitter_normals:
        centre = np.mean(np.array(t), axis=0)
        origin = centre + 10.0 * n
        ray = mi.Ray3f(mi.ScalarPoint3f(*origin), mi.ScalarVector3f(*(-n)))
        si = scene.ray_intersect(ray)
        if not si.is_valid():
            raise SystemExit(f"the probe ray missed the emitter {name}")
        got = np.array([si.n[0], si.n[1], si.n[2]])
        if np.dot(got, n) < 0.999:
            raise SystemExit(f"{name}: Mitsuba's normal {got} is not ours {n}: the emitter would face the other way")
        le = si.emitter(scene).eval(si)
        if not le[0] > 0.0:
            raise SystemExit(f"{name}: seen from the side its normal points to, the emitter shows {le}")


def render(scene, spp, seed):
    image = np.array(mi.render(scene, spp=spp, seed=seed), dtype=np.float64)
    # Mitsuba's row 0 is the top of the image; ours is the bottom
    return image[::-1, :, :3]


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--scene-dir", default="scenes/cornell")
    ap.add_argument("--size", type=int, default=32)
    ap.add_argument("--block", type=int, default=8)
    ap.add_argument("--spp", type=int, default=16384, help="samples a pixel of each render")
    ap.add_argument("--renders", type=int, default=8, help="independent renders (seeds 0, 1, ...)")
    ap.add_argument("--max-depth", type=int, default=8)
    ap.add_argument("--output", default="tests/references/cornell-area-only-32.txt")
    ap.add_argument("--exr", help="also write the mean image to this EXR (row 0 at the top, as files are)")
    args = ap.parse_args()
    if args.size % args.block:
        raise SystemExit("--size must be a multiple of --block")

    with tempfile.TemporaryDirectory() as tmp:
        scene, emitter_normals, fov = build_scene(args.scene_dir, args.size, args.max_depth, tmp)
        check_emitter_orientation(scene, emitter_normals)

        # --ray-depth 1 shows only what emits: with max_depth 1, only the pixels that see the
        # light may be non-zero, and they show its radiance
        emitters_only, _, _ = build_scene(args.scene_dir, args.size, 1, tmp)
        first = render(emitters_only, 64, 0)
        lit = first.max(axis=2) > 0
        if not lit.any() or lit.mean() > 0.05:
            raise SystemExit(f"max_depth 1 lights {lit.mean():.1%} of the pixels: not the light alone")

        start = time.time()
        renders = []
        for seed in range(args.renders):
            renders.append(render(scene, args.spp, seed))
            print(f"render {seed + 1} of {args.renders} done, {time.time() - start:.0f} s", file=sys.stderr)
        seconds = time.time() - start

    stack = np.stack(renders)  # K, rows (from the bottom), columns, channels
    k = stack.shape[0]
    mean = stack.mean(axis=0)
    # the variance of a pixel's mean over the K renders, per pixel
    var_of_mean = stack.var(axis=0, ddof=1) / k
    b, nb = args.block, args.size // args.block
    rows = []
    for bi in range(nb):
        for bj in range(nb):
            sl = (slice(bi * b, (bi + 1) * b), slice(bj * b, (bj + 1) * b))
            m = mean[sl].reshape(-1, 3).mean(axis=0)
            se = np.sqrt(var_of_mean[sl].reshape(-1, 3).sum(axis=0)) / (b * b)
            # the same error from the spread of the K renders' block means (K - 1 degrees of freedom)
            block_means = stack[(slice(None),) + sl].reshape(k, -1, 3).mean(axis=1)
            se_k = block_means.std(axis=0, ddof=1) / math.sqrt(k)
            rows.append((bi, bj, m, se, se_k))

    if mean[args.size // 2 :, :, :].max() <= 0.0:
        raise SystemExit("the upper half of the image is black: the light faces the wrong way")

    rel = np.array([r[3] / r[2] for r in rows])
    ratio = np.array([r[3] / r[4] for r in rows])
    with open(args.output, "w") as f:
        f.write("# The Cornell box (scenes/cornell, area-only.light, black background) rendered by Mitsuba %s\n" % mi.__version__)
        f.write("# (scalar_rgb, path integrator, max_depth %d, no roulette, box filter, independent sampler,\n" % args.max_depth)
        f.write("# perspective fov %.6f deg along x), %dx%d pixels, %d renders x %d samples a pixel (seeds 0..%d):\n"
                % (fov, args.size, args.size, k, args.spp, k - 1))
        f.write("# tests/references/make_cornell_reference.py; see README.md beside this file.\n")
        f.write("# One line a block of %dx%d pixels; block_row counts from the bottom of the image, block_col from the left.\n" % (b, b))
        f.write("# mean_*: the block's mean radiance; se_*: its standard error, of degrees_of_freedom degrees of freedom.\n")
        f.write("size %d block %d degrees_of_freedom %d\n" % (args.size, b, b * b * (k - 1)))
        f.write("block_row block_col mean_r mean_g mean_b se_r se_g se_b\n")
        for bi, bj, m, se, _ in rows:
            f.write("%d %d %.7g %.7g %.7g %.4g %.4g %.4g\n" % (bi, bj, *m, *se))
    if args.exr:
        mi.Bitmap(np.ascontiguousarray(mean[::-1].astype(np.float32))).write(args.exr)

    print(f"{k} renders of {args.spp} samples a pixel in {seconds:.0f} s; wrote {args.output}")
    print(f"image mean {mean.reshape(-1, 3).mean(axis=0)}")
    print(f"relative standard error of a block mean: median {np.median(rel):.2e}, largest {rel.max():.2e}")
    print(f"pooled-pixel error / error from the renders' block means: {ratio.min():.2f} .. {ratio.max():.2f}")


if __name__ == "__main__":
    main()
