//! The direct light against closed forms: the irradiance a triangle light gives a point of a
//! floor (Lambert's formula for polygons), and what each maximum depth shows.

mod common;

use std::f64::consts::PI;

use common::{Summary, render};
use glam::{DVec3, Vec3};
use step01_pixel_sampling::{direct_light, pixel_centre};
use step05_kajiya_path_tracing::{KAJIYA, Kajiya, KajiyaSettings, radiance};
use trax_sim::prelude::*;
use trax_sim::scene::{Material, PointLight, Scene, SceneTriangle, View};

const FLOOR_KD: Vec3 = Vec3::new(0.8, 0.5, 0.2);
const KE: Vec3 = Vec3::new(10.0, 6.0, 3.0);
/// The floor point every camera ray of the irradiance tests lands on.
const P: Vec3 = Vec3::new(0.2, 0.0, 0.1);
/// How far the kernel lifts a shading point off the floor: `--epsilon` times the size of the
/// coordinates, here 1 (step 01's `offset_point`).
const OFFSET: f64 = 1e-4;

/// A tilted triangle light above the floor, wound so that its normal `(p1 - p0) x (p2 - p0)`
/// points down, to the floor.
fn light_triangle() -> [Vec3; 3] {
    let t = [Vec3::new(-0.5, 1.0, -0.3), Vec3::new(0.8, 1.2, 0.1), Vec3::new(0.1, 0.9, 0.9)];
    let n = (t[1] - t[0]).cross(t[2] - t[0]);
    if n.y < 0.0 { t } else { [t[0], t[2], t[1]] }
}

/// A 20 x 20 floor at y = 0 (material 0) with the triangle light (material 1) over it, a point
/// light of intensity `point`, and a camera at `eye` looking along `gaze` through an image plane
/// 1e5 away: a field of view of 2e-5 radians, so every pixel sees the same point.
fn scene(point: PointLight, eye: Vec3, gaze: Vec3) -> Scene {
    let mut triangles = SceneTriangle::floor(Vec3::new(0.0, 0.0, 0.0), 10.0, 0).to_vec();
    triangles.push(SceneTriangle::new(light_triangle(), 1));
    let floor = Material { kd: FLOOR_KD, ..Material::default_grey() };
    let light = Material { kd: Vec3::ZERO, emission: KE, name: "light".into(), ..Material::default_grey() };
    let up = if gaze.y.abs() > 0.5 { Vec3::Z } else { Vec3::Y };
    Scene::in_memory(triangles, vec![floor, light], View::pinhole(eye, gaze, up, 1e5), point)
}

const NO_POINT_LIGHT: PointLight = PointLight { position: Vec3::new(0.0, 5.0, 0.0), intensity: Vec3::ZERO };

/// A camera just above `P`, looking straight down at it.
fn looking_at_p(point: PointLight) -> Scene {
    scene(point, P + Vec3::new(0.0, 0.5, 0.0), Vec3::NEG_Y)
}

/// Lambert's formula: the irradiance at `p` (unit normal `n`) from a polygon of constant
/// radiance `radiance` whose front faces `p`, vertices `q_i` in their own winding (so they run
/// counter-clockwise as seen from `p`).
///
/// With `v_i` the unit directions from `p` to the vertices, each edge spans the angle
/// `Θ_i = acos(v_i · v_{i+1})` on the unit sphere and lies in a plane through `p` with unit
/// normal `Γ_i`. Then `E = (radiance / 2) Σ Θ_i (n · Γ_i)` when `Γ_i` is taken to point into the
/// polygon's side of its edge's plane. For edges running clockwise as seen from `p` that normal
/// is `v_i x v_{i+1}` (check: a small circle of angular radius α around `n`, run clockwise from
/// `p`, gives `Σ Θ_i = 2π sin α` and `n · Γ_i = sin α`, so `E = π sin² α · radiance`, the
/// known irradiance of a disc light); counter-clockwise, as here, it is `v_{i+1} x v_i`.
fn polygon_irradiance(p: DVec3, n: DVec3, q: &[DVec3], radiance: f64) -> f64 {
    let v: Vec<DVec3> = q.iter().map(|q| (*q - p).normalize()).collect();
    let mut sum = 0.0;
    for i in 0..v.len() {
        let (a, b) = (v[i], v[(i + 1) % v.len()]);
        sum += a.dot(b).clamp(-1.0, 1.0).acos() * n.dot(b.cross(a).normalize());
    }
    radiance / 2.0 * sum
}

#[test]
fn lamberts_formula_agrees_with_a_small_far_light() {
    // A triangle of area 0.005 at distance 10 subtends so little that E = L · A cos θ cos θ_l / d².
    let p = DVec3::ZERO;
    let c = DVec3::new(3.0, 9.0, 4.0);
    let mut q = [c + DVec3::new(0.1, 0.0, 0.0), c + DVec3::new(0.0, 0.0, 0.1), c];
    let normal = |q: &[DVec3; 3]| (q[1] - q[0]).cross(q[2] - q[0]);
    if normal(&q).dot(p - c) < 0.0 {
        q.swap(1, 2);
    }
    let centroid = (q[0] + q[1] + q[2]) / 3.0;
    let (d, area) = ((centroid - p).length(), normal(&q).length() / 2.0);
    let w = (centroid - p) / d;
    let small = area * w.y * (-w).dot(normal(&q).normalize()) / (d * d);
    let e = polygon_irradiance(p, DVec3::Y, &q, 1.0);
    assert!((e - small).abs() < 1e-3 * small, "Lambert {e}, small-light approximation {small}");
}

/// Renders `scene` at depth 2 (direct light only) and returns the per-pixel means of the red
/// channel, after checking that every pixel's colour is proportional to `FLOOR_KD · KE`, as it
/// must be when the point light is white and as bright in each channel as the area light.
fn direct_estimates(scene: &Scene, samples: u32, seed: u64) -> Summary {
    let (fb, _) = render(scene, 64, samples, 2, &KAJIYA, seed);
    let ratio = FLOOR_KD * KE / (FLOOR_KD.x * KE.x);
    for c in &fb {
        assert!((*c / c.x - ratio).abs().max_element() < 1e-5, "{c} is not proportional to kd · Ke");
    }
    Summary::of(fb.iter().map(|c| c.x as f64))
}

#[test]
fn a_triangle_light_gives_the_irradiance_of_lamberts_formula() {
    // 64 x 64 pixels, 16 samples each: 4,096 per-pixel means of 16 estimates each.
    let s = direct_estimates(&looking_at_p(NO_POINT_LIGHT), 16, 1);
    let lifted = P.as_dvec3() + DVec3::Y * OFFSET;
    let q = light_triangle().map(|v| v.as_dvec3());
    let e = polygon_irradiance(lifted, DVec3::Y, &q, KE.x as f64);
    let expected = FLOOR_KD.x as f64 / PI * e;
    let m = s.margin();
    println!(
        "triangle light: E = {e:.5} (Lambert), kd/π·E = {expected:.5}; kernel {:.5} ± {m:.5} (t margin at alpha = {}), sd of a pixel {:.4}",
        s.mean,
        common::ALPHA,
        s.variance.sqrt()
    );
    assert!((s.mean - expected).abs() < m, "kernel {} against Lambert's {expected} ± {m}", s.mean);
}

#[test]
fn with_a_point_light_too_the_direct_light_is_the_sum_of_both() {
    // Each estimate asks one of the two lights, with probability 1/2, and doubles its answer.
    let point = PointLight { position: Vec3::new(1.5, 1.5, -1.0), intensity: Vec3::new(4.0, 2.4, 1.2) };
    // 64 samples a pixel: the two-light estimates vary more.
    let s = direct_estimates(&looking_at_p(point), 64, 2);
    let lifted = P.as_dvec3() + DVec3::Y * OFFSET;
    let q = light_triangle().map(|v| v.as_dvec3());
    let e_area = polygon_irradiance(lifted, DVec3::Y, &q, KE.x as f64);
    let to_light = point.position.as_dvec3() - lifted;
    let e_point = point.intensity.x as f64 * to_light.normalize().y / to_light.length_squared();
    let expected = FLOOR_KD.x as f64 / PI * (e_area + e_point);
    let m = s.margin();
    println!(
        "triangle and point light: kd/π·(E_area + E_point) = {:.5} + {:.5} = {expected:.5}; kernel {:.5} ± {m:.5}",
        FLOOR_KD.x as f64 / PI * e_area,
        FLOOR_KD.x as f64 / PI * e_point,
        s.mean
    );
    assert!((s.mean - expected).abs() < m, "kernel {} against {expected} ± {m}", s.mean);
}

#[test]
fn depth_one_shows_only_the_lights_seen_directly() {
    let point = PointLight { position: Vec3::new(1.5, 1.5, -1.0), intensity: Vec3::splat(4.0) };
    // The floor under the lights is black: no direct light at depth 1 ...
    let (fb, _) = render(&looking_at_p(point), 8, 4, 1, &KAJIYA, 3);
    assert!(fb.iter().all(|c| *c == Vec3::ZERO), "the floor is lit at depth 1");
    // ... and lit at depth 2.
    let (fb, _) = render(&looking_at_p(point), 8, 4, 2, &KAJIYA, 3);
    assert!(fb.iter().all(|c| c.min_element() > 0.0), "the floor is dark at depth 2");

    // Looking up from the floor at the light's front: its Ke, exactly, at every depth.
    let centroid = light_triangle().iter().sum::<Vec3>() / 3.0;
    let up = scene(point, P + Vec3::new(0.0, 0.01, 0.0), (centroid - P).normalize());
    for depth in [1, 2, 5] {
        let (fb, _) = render(&up, 8, 4, depth, &KAJIYA, 4);
        assert!(fb.iter().all(|c| *c == KE), "depth {depth}: the light's front is {:?}, not Ke", fb[0]);
    }
    // From above, the light's back: black, as it emits from its front only (and reflects nothing).
    let above = scene(point, centroid + Vec3::new(0.0, 2.0, 0.0), Vec3::NEG_Y);
    for depth in [1, 2, 5] {
        let (fb, _) = render(&above, 8, 4, depth, &KAJIYA, 5);
        assert!(fb.iter().all(|c| *c == Vec3::ZERO), "depth {depth}: the light's back is {:?}", fb[0]);
    }
}

#[test]
fn depth_two_is_step_01s_direct_light() {
    // A point light over a floor with a small blocker in between (step 01's shading test), no
    // area light: at depth 2, through the pixel centres, the path tracer gives exactly step 01's
    // direct light, shadow included. Settings must not matter: nothing bounces.
    let mut triangles = SceneTriangle::floor(Vec3::new(0.0, 0.0, 0.0), 10.0, 0).to_vec();
    triangles.extend(SceneTriangle::floor(Vec3::new(0.0, 0.5, 0.0), 0.3, 0));
    let scene = Scene::in_memory(
        triangles,
        vec![Material { kd: FLOOR_KD, ..Material::default_grey() }],
        View::pinhole(Vec3::new(0.0, 3.0, 0.0), Vec3::NEG_Y, Vec3::Z, 1.0),
        PointLight { position: Vec3::new(0.0, 1.0, 0.0), intensity: Vec3::splat(2.0) },
    );
    const SIZE: u32 = 33;
    let centre_ray = |ctx: &mut ThreadContext, px: Pixel| {
        let (x, y) = pixel_centre(px.i, px.j, SIZE, SIZE);
        ctx.camera().make_ray(x, y)
    };
    let step01 = move |ctx: &mut ThreadContext, px: Pixel| {
        let ray = centre_ray(ctx, px);
        let c = match ctx.bvh().intersect(&ray) {
            Some(hit) => direct_light(ctx, &ray, &hit),
            None => ctx.background(),
        };
        ctx.image().set(px.i, px.j, c);
    };
    let (expected, _) = render(&scene, SIZE, 1, 2, &step01, 6);
    assert!(expected.contains(&Vec3::ZERO), "no pixel in the shadow");
    for settings in
        [KajiyaSettings::DEFAULT, KajiyaSettings { min_attenuation: Some(0.5), roulette_from: Some(0), gi_rays: 4 }]
    {
        let kajiya = move |ctx: &mut ThreadContext, px: Pixel| {
            let ray = centre_ray(ctx, px);
            let c = radiance(ctx, &ray, &settings);
            ctx.image().set(px.i, px.j, c);
        };
        let (fb, _) = render(&scene, SIZE, 1, 2, &kajiya, 6);
        assert_eq!(fb, expected, "{settings:?}");
    }
    // The kernel itself, box filter and all, traces no bounce at depth 2.
    let (_, stats) = render(&scene, SIZE, 4, 2, &Kajiya { settings: KajiyaSettings::DEFAULT }, 7);
    assert_eq!(stats.rays.secondary, 0);
}
