//! The code this step provides, tested on its own: the pre-global-illumination shading against
//! answers worked out by hand (a point light above a floor), and `keep_in_pixel`. These tests
//! use none of the functions you write, so they pass before you start; they are here so that a
//! failure elsewhere can be told from a broken library.

use glam::Vec3;
use step01_pixel_sampling::{AMBIENT, keep_in_pixel, shade};
use trax_sim::prelude::*;
use trax_sim::scene::{Material, PointLight, Scene, SceneTriangle, View};
use trax_testkit::{RenderSpec, render};

const KD: f32 = 0.5;

/// Pixel `c` of `n` spans `[2c/n - 1, 2(c+1)/n - 1)` on the image plane.
fn bounds(c: u32, n: u32) -> (f64, f64) {
    (2.0 * c as f64 / n as f64 - 1.0, 2.0 * (c + 1) as f64 / n as f64 - 1.0)
}

/// One ray through the middle of each pixel's footprint, shaded with the provided [`shade`].
fn centre_kernel(ctx: &mut ThreadContext, px: Pixel) {
    let (w, h) = (ctx.width() as u32, ctx.height() as u32);
    let ((x0, x1), (y0, y1)) = (bounds(px.j, w), bounds(px.i, h));
    let ray = ctx.camera().make_ray(((x0 + x1) / 2.0) as f32, ((y0 + y1) / 2.0) as f32);
    let hit = ctx.bvh().intersect(&ray);
    let color = shade(ctx, &ray, hit);
    ctx.image().set(px.i, px.j, color);
}

/// A 20x20 floor at y = 0 (material 0), optionally a small blocker at y = 0.5 over the
/// origin, a light of intensity 2 at (0, 1, 0), and a camera at (0, 3, 0) looking down.
fn scene(blocker: bool) -> Scene {
    let mut triangles = SceneTriangle::floor(Vec3::new(0.0, 0.0, 0.0), 10.0, 0).to_vec();
    if blocker {
        // a small square right under the light, seen from below
        triangles.extend(SceneTriangle::floor(Vec3::new(0.0, 0.5, 0.0), 0.3, 0));
    }
    let material = Material { kd: Vec3::splat(KD), ka: Vec3::ZERO, ks: Vec3::ZERO, ..Material::default_grey() };
    Scene::in_memory(
        triangles,
        vec![material],
        View::pinhole(Vec3::new(0.0, 3.0, 0.0), Vec3::NEG_Y, Vec3::Z, 1.0),
        PointLight { position: Vec3::new(0.0, 1.0, 0.0), intensity: Vec3::splat(2.0) },
    )
}

/// The light a point of the floor `r` away from the light's foot receives from a light `height`
/// above it: `kd / π · I cos θ / d²` with `d² = r² + height²`, `cos θ = height / d`; plus ambient.
fn lambert(r: f64, height: f64) -> f64 {
    let d2 = r * r + height * height;
    KD as f64 / std::f64::consts::PI * 2.0 * (height / d2.sqrt()) / d2 + (AMBIENT * KD) as f64
}

/// The shading point is lifted off the surface by `--epsilon` (1e-4) times the largest
/// coordinate of the camera ray's origin and the hit (`offset_point`): 3, the camera's height.
const LIFT: f64 = 1e-4 * 3.0;

#[test]
fn shade_is_lambert_with_inverse_square_falloff() {
    // 201x201, the camera sees x, z in [-3, 3]; pixels are 0.03 wide on the floor
    let size = 201;
    let (fb, _) = render(&scene(false), &RenderSpec::square(size), &centre_kernel);
    let at = |i: u32, j: u32| fb[(i * size + j) as usize];
    // the centre pixel sees the floor right under the light, 1 below it; pixel (100, 150)'s
    // centre sees the floor at r = 3 x (image-plane x) off the light's foot
    let (x0, x1) = bounds(150, size);
    for (i, j, r) in [(100, 100, 0.0), (100, 150, 3.0 * (x0 + x1) / 2.0)] {
        let expected = lambert(r, 1.0 - LIFT);
        let c = at(i, j);
        assert!(
            (c.x as f64 - expected).abs() < 1e-5 * expected,
            "shade at pixel ({i}, {j}), on the floor {r} from the light's foot: {c}, expected {expected}"
        );
        // grey material: all channels alike
        assert_eq!(c.x, c.z, "a grey floor shades all channels alike: {c}");
    }
}

#[test]
fn shade_casts_a_hard_shadow() {
    let size = 101;
    let (fb, _) = render(&scene(true), &RenderSpec::square(size), &centre_kernel);
    let at = |i: u32, j: u32| fb[(i * size + j) as usize];
    // the camera, above the blocker, sees its top under the centre pixel: lit from 0.5 away
    let top = lambert(0.0, 0.5 - LIFT);
    let c = at(50, 50).x as f64;
    assert!((c - top).abs() < 1e-5 * top, "shade on top of the blocker: {c}, expected {top}");
    // just outside the blocker's image, the floor is in its shadow: ambient only.
    // The blocker spans |x| < 0.3 at height 0.5; its shadow on the floor from a light at
    // height 1 spans |x| < 0.6; the camera at height 3 sees floor |x| = 0.45 at image x = 0.15
    let j = (size as f32 * (0.15 + 1.0) / 2.0) as u32;
    assert_eq!(at(50, j).x, AMBIENT * KD, "shade in the blocker's shadow, pixel (50, {j}): ambient only");
}

#[test]
fn keep_in_pixel_keeps_points_in_their_half_open_pixel() {
    // for every pixel of sizes where 2c/n - 1 is inexact in f32: the f32 values next to both
    // edges. The lower edge belongs to the pixel, the upper one to the next.
    for n in [3u32, 7, 640, 1001] {
        for c in 0..n {
            let (lo, hi) = bounds(c, n);
            let (lo32, hi32) = (lo as f32, hi as f32);
            for v in [lo32.next_down(), lo32, lo32.next_up(), hi32.next_down(), hi32, hi32.next_up()] {
                let kept = keep_in_pixel(v, c, n);
                assert!(
                    (lo..hi).contains(&(kept as f64)),
                    "keep_in_pixel({v}, {c}, {n}) = {kept}; expected a point of [{lo}, {hi})"
                );
                if (lo..hi).contains(&(v as f64)) {
                    assert_eq!(kept, v, "keep_in_pixel({v}, {c}, {n}) moved a point already inside [{lo}, {hi})");
                }
            }
        }
    }
}

#[test]
fn keep_in_pixel_is_needed() {
    // a centre plus an offset just short of the far edge, in plain f32 arithmetic, lands on the
    // edge for some pixel of a 1001-wide image: the guard is not dead code
    let n = 1001u32;
    let inv = 1.0 / n as f32;
    let on_edge = (0..n)
        .filter(|&c| {
            let (lo, hi) = bounds(c, n);
            let centre = ((lo + hi) / 2.0) as f32;
            let near_edge = centre + (1.0 - f32::EPSILON / 2.0) * inv;
            near_edge as f64 >= hi
        })
        .count();
    assert!(on_edge > 0, "no pixel's far edge was reached without keep_in_pixel");
}
