//! The direct light against closed forms: the irradiance triangle lights give a point of a floor
//! (Lambert's formula for polygons), the sum of a point light and an area light, and what each
//! maximum depth shows.
//!
//! The irradiance checks look at one floor point `P` through a camera whose image plane lies
//! 1e5 away (a field of view of 2e-5 radians: every pixel sees `P`) and render at depth 2, the
//! direct light alone: 64 x 64 pixels, 16 samples each (64 with two lights), 4,096 per-pixel
//! means, independent estimates of `kd / π · E(P)`. At [`super::level`] the t-tests detect a
//! shift of the mean of 0.4 % (one triangle), 1.5 % (three triangles) and 0.9 % (a point and a
//! triangle light) with probability 0.99 (printed with each render); the mistakes they exist for
//! shift it by far more.

use std::f64::consts::PI;

use glam::{DVec3, Vec3};
use step01_pixel_sampling::{direct_light, pixel_centre};
use step05_kajiya_path_tracing::KajiyaSettings;
use trax_sim::prelude::*;
use trax_sim::scene::{Material, PointLight, Scene, SceneTriangle, View};
use trax_testkit::Summary;

use super::{MakeKernel, Radiance, assert_mean_within, render};

const FLOOR_KD: Vec3 = Vec3::new(0.8, 0.5, 0.2);
const KE: Vec3 = Vec3::new(10.0, 6.0, 3.0);
/// The floor point every camera ray of the irradiance checks lands on.
const P: Vec3 = Vec3::new(0.2, 0.0, 0.1);
/// How far the kernel lifts a shading point off the floor: `--epsilon` times the size of the
/// coordinates, here 1 (step 01's `offset_point`).
const OFFSET: f64 = 1e-4;
const SIZE: u32 = 64;

/// `t` wound so that its normal `(p1 - p0) x (p2 - p0)` points to `toward` (front) or away
/// from it (back).
fn wound(t: [Vec3; 3], toward: Vec3, front: bool) -> [Vec3; 3] {
    let n = (t[1] - t[0]).cross(t[2] - t[0]);
    let centre = (t[0] + t[1] + t[2]) / 3.0;
    if (n.dot(toward - centre) > 0.0) == front { t } else { [t[0], t[2], t[1]] }
}

/// A tilted triangle light above the floor, its front facing down, to the floor.
fn light_triangle() -> [Vec3; 3] {
    wound([Vec3::new(-0.5, 1.0, -0.3), Vec3::new(0.8, 1.2, 0.1), Vec3::new(0.1, 0.9, 0.9)], P, true)
}

/// Three triangle lights of unequal area (0.08, 1.00, 0.40) around `P`, in directions far apart
/// as seen from `P` (so that none hides another): a small one and a large one facing `P`, and
/// one showing `P` its back, which must light nothing.
fn unequal_triangles() -> [[Vec3; 3]; 3] {
    [
        wound([Vec3::new(0.9, 1.0, -0.2), Vec3::new(1.3, 1.1, 0.0), Vec3::new(1.0, 0.9, 0.2)], P, true),
        wound([Vec3::new(-1.5, 1.2, -0.8), Vec3::new(-0.3, 1.6, -0.6), Vec3::new(-0.8, 1.4, 0.9)], P, true),
        wound([Vec3::new(-0.3, 0.6, 0.9), Vec3::new(0.7, 0.7, 1.0), Vec3::new(0.2, 1.3, 1.4)], P, false),
    ]
}

/// A 20 x 20 floor at y = 0 (material 0) with the triangle lights (material 1) over it, a point
/// light, and a camera at `eye` looking along `gaze` through an image plane 1e5 away.
fn scene(lights: &[[Vec3; 3]], point: PointLight, eye: Vec3, gaze: Vec3) -> Scene {
    let mut triangles = SceneTriangle::floor(Vec3::new(0.0, 0.0, 0.0), 10.0, 0).to_vec();
    triangles.extend(lights.iter().map(|t| SceneTriangle::new(*t, 1)));
    let floor = Material { kd: FLOOR_KD, ..Material::default_grey() };
    let light = Material { kd: Vec3::ZERO, emission: KE, name: "light".into(), ..Material::default_grey() };
    let up = if gaze.y.abs() > 0.5 { Vec3::Z } else { Vec3::Y };
    Scene::in_memory(triangles, vec![floor, light], View::pinhole(eye, gaze, up, 1e5), point)
}

const NO_POINT_LIGHT: PointLight = PointLight { position: Vec3::new(0.0, 5.0, 0.0), intensity: Vec3::ZERO };

/// A camera just above `P`, looking straight down at it.
fn looking_at_p(lights: &[[Vec3; 3]], point: PointLight) -> Scene {
    scene(lights, point, P + Vec3::new(0.0, 0.5, 0.0), Vec3::NEG_Y)
}

/// Lambert's formula: the irradiance at `p` (unit normal `n`) from a polygon of constant
/// radiance `radiance` whose front faces `p`, vertices `q_i` in their own winding (so they run
/// counter-clockwise as seen from `p`), all above `p`'s horizon.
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

/// The oracle checked against a light so small and far that `E = L · A cos θ cos θ_l / d²`: a
/// broken oracle fails here, not in the kernel's checks.
fn lamberts_formula_agrees_with_a_small_far_light() {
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
    assert!(
        (e - small).abs() < 1e-3 * small,
        "the test's oracle: Lambert gives {e}, the small-light approximation {small}"
    );
}

/// `kd / π` times the irradiance at the lifted `P` from the lights that face it (red channel).
fn expected_direct(lights: &[[Vec3; 3]]) -> f64 {
    let lifted = P.as_dvec3() + DVec3::Y * OFFSET;
    let e: f64 = lights
        .iter()
        .map(|t| t.map(|v| v.as_dvec3()))
        .filter(|q| (q[1] - q[0]).cross(q[2] - q[0]).dot(lifted - q[0]) > 0.0)
        .map(|q| polygon_irradiance(lifted, DVec3::Y, &q, KE.x as f64))
        .sum();
    FLOOR_KD.x as f64 / PI * e
}

/// Renders `scene` at depth 2 (direct light only) and returns the per-pixel means of the red
/// channel, after checking that every pixel's colour is proportional to `FLOOR_KD · KE`, as it
/// must be when the point light is as bright in each channel as the area light.
fn direct_estimates(what: &str, scene: &Scene, make: MakeKernel, samples: u32, seed: u64) -> Summary {
    let (fb, _) = render(scene, SIZE, samples, 2, seed, &*make(KajiyaSettings::DEFAULT));
    let ratio = FLOOR_KD * KE / (FLOOR_KD.x * KE.x);
    let proportional = |c: &Vec3| (*c / c.x - ratio).abs().max_element() < 1e-5;
    if let Some(c) = fb.iter().find(|c| !proportional(c)) {
        panic!("{what}: expected every pixel's colour proportional to kd · Ke = {}, got {c}", FLOOR_KD * KE);
    }
    Summary::of(fb.iter().map(|c| c.x as f64))
}

/// One tilted triangle light over a floor: the mean direct light at `P` is `kd / π` times
/// Lambert's irradiance. Catches: a missing `kd / π` or an extra π, either cosine left out, the
/// distance not squared, a point on the triangle that is not uniform, a shadow ray that stops at
/// the light itself.
pub fn one_triangle_gives_lamberts_irradiance(make: MakeKernel) {
    lamberts_formula_agrees_with_a_small_far_light();
    let lights = [light_triangle()];
    let what = format!(
        "the kernel at depth 2 (direct_light_one, area_light_estimate): the floor point {P} under one triangle light {:?} of Ke {KE}, kd {FLOOR_KD}, {SIZE}x{SIZE} pixels, 16 samples, red channel",
        lights[0]
    );
    let s = direct_estimates(&what, &looking_at_p(&lights, NO_POINT_LIGHT), make, 16, 1);
    let expected = expected_direct(&lights);
    assert_mean_within(&what, &s, expected, expected);
}

/// Three triangle lights of unequal area, one of them showing the floor its back: the mean
/// direct light at `P` is `kd / π` times the sum of the two front triangles' Lambert
/// irradiances. Catches: a light sample weighted by the picked triangle's area instead of the
/// total area (the pick's probability forgotten: the mean becomes `Σ (A_k / A) E_k`), a triangle
/// picked with a probability other than its share of the area, a light that shines from its
/// back too.
pub fn unequal_triangles_give_the_sum_of_their_irradiances(make: MakeKernel) {
    let lights = unequal_triangles();
    let areas = lights.map(|t| step05_kajiya_path_tracing::triangle_area(t[0], t[1], t[2]));
    let what = format!(
        "the kernel at depth 2 (direct_light_one, area_light_estimate, pick_emitter): the floor point {P} under three triangle lights of areas {areas:?} (the third showing P its back), Ke {KE}, kd {FLOOR_KD}, {SIZE}x{SIZE} pixels, 16 samples, red channel"
    );
    let s = direct_estimates(&what, &looking_at_p(&lights, NO_POINT_LIGHT), make, 16, 21);
    let expected = expected_direct(&lights);
    assert_mean_within(&what, &s, expected, expected);
}

/// A point light and a triangle light: each estimate asks one of them, and the mean is the sum
/// of both direct lights, `kd / π (E_area + I cos θ / d²)`. Catches: a light chosen at random
/// whose estimate is not divided by the probability of the choice (the mean halves), the point
/// light or the area lights never chosen.
pub fn a_point_and_an_area_light_add_up(make: MakeKernel) {
    let point = PointLight { position: Vec3::new(1.5, 1.5, -1.0), intensity: Vec3::new(4.0, 2.4, 1.2) };
    let lights = [light_triangle()];
    let what = format!(
        "the kernel at depth 2 (direct_light_one, choose_light): the floor point {P} under a triangle light of Ke {KE} and a point light {point:?}, kd {FLOOR_KD}, {SIZE}x{SIZE} pixels, 64 samples, red channel"
    );
    let s = direct_estimates(&what, &looking_at_p(&lights, point), make, 64, 2);
    let lifted = P.as_dvec3() + DVec3::Y * OFFSET;
    let to_light = point.position.as_dvec3() - lifted;
    let e_point = point.intensity.x as f64 * to_light.normalize().y / to_light.length_squared();
    let expected = expected_direct(&lights) + FLOOR_KD.x as f64 / PI * e_point;
    assert_mean_within(&what, &s, expected, expected);
}

/// The floor of [`one_triangle_gives_lamberts_irradiance`] turned over: its triangles wound so
/// that the mesh's normal points down, away from the camera and the light, and the camera sees
/// its back. A Lambertian surface reflects alike on both sides, so the mean direct light at `P`
/// is the same `kd / π` times Lambert's irradiance, with the normal turned toward the ray (up,
/// the light's side) in the cosine and in the lift of the shading point. Same render: 64 x 64
/// pixels, 16 samples, 4,096 per-pixel means, one t-test at [`super::level`] that detects a
/// shift of about 0.4 % with probability 0.99 (printed). Catches: the light's cosine taken with
/// the mesh's normal as it is (`Hit::normal` is not turned toward the ray), which makes the
/// floor black, and a shading point lifted to the floor's far side, whose shadow ray the floor
/// itself blocks.
pub fn a_floor_seen_from_behind_is_lit_as_from_the_front(make: MakeKernel) {
    let lights = [light_triangle()];
    let mut scene = looking_at_p(&lights, NO_POINT_LIGHT);
    // the floor is the scene's first two triangles
    for floor in &mut scene.triangles[..2] {
        floor.p.swap(1, 2);
        assert!(floor.geometric_normal().y < -0.99, "the test's scene: the floor does not face down");
    }
    let what = format!(
        "the kernel at depth 2 (direct_light_one, area_light_estimate): the floor point {P} seen from behind (the floor's normal points down, away from the camera and the light) under one triangle light {:?} of Ke {KE}, kd {FLOOR_KD}, {SIZE}x{SIZE} pixels, 16 samples, red channel",
        lights[0]
    );
    let s = direct_estimates(&what, &scene, make, 16, 31);
    let expected = expected_direct(&lights);
    assert_mean_within(&what, &s, expected, expected);
}

/// At depth 1 the floor under the lights is black and at depth 2 lit; looking up at a light's
/// front shows its `Ke` at every depth, looking down at its back shows black. Catches: direct
/// light added at depth 1, emission seen from behind (two-sided `emitted`), a light that
/// reflects light (its `Kd` is 0).
pub fn depth_one_shows_only_the_lights_seen_directly(make: MakeKernel) {
    let kernel = make(KajiyaSettings::DEFAULT);
    let point = PointLight { position: Vec3::new(1.5, 1.5, -1.0), intensity: Vec3::splat(4.0) };
    let lights = [light_triangle()];
    let what = |view: &str, depth: u32| {
        format!(
            "the kernel (radiance) on a floor under a triangle light of Ke {KE} and a point light, {view}, depth {depth}"
        )
    };
    let (fb, _) = render(&looking_at_p(&lights, point), 8, 4, 1, 3, &*kernel);
    if let Some(c) = fb.iter().find(|c| **c != Vec3::ZERO) {
        panic!("{}: expected black (no direct light at depth 1), got {c}", what("looking down at the floor", 1));
    }
    let (fb, _) = render(&looking_at_p(&lights, point), 8, 4, 2, 3, &*kernel);
    let lit = |c: &Vec3| c.min_element() > 0.0;
    if let Some(c) = fb.iter().find(|c| !lit(c)) {
        panic!("{}: expected the floor lit in every channel, got {c}", what("looking down at the floor", 2));
    }
    let centroid = lights[0].iter().sum::<Vec3>() / 3.0;
    let up = scene(&lights, point, P + Vec3::new(0.0, 0.01, 0.0), (centroid - P).normalize());
    let above = scene(&lights, point, centroid + Vec3::new(0.0, 2.0, 0.0), Vec3::NEG_Y);
    for depth in [1, 2, 5] {
        let (fb, _) = render(&up, 8, 4, depth, 4, &*kernel);
        if let Some(c) = fb.iter().find(|c| **c != KE) {
            panic!(
                "{}: expected the light's Ke {KE}, exactly, got {c}",
                what("looking up at the light's front", depth)
            );
        }
        let (fb, _) = render(&above, 8, 4, depth, 5, &*kernel);
        if let Some(c) = fb.iter().find(|c| **c != Vec3::ZERO) {
            panic!(
                "{}: expected black (a light emits from its front only, and reflects nothing), got {c}",
                what("looking down at the light's back", depth)
            );
        }
    }
}

/// A point light over a floor with a small blocker in between (step 01's shading test), no
/// area light: at depth 2, through the pixel centres, `radiance` gives exactly step 01's direct
/// light, shadow included, whatever the termination settings (nothing bounces); and the kernel
/// traces no bounce at depth 2. Catches: a bounce traced when its light cannot fit in the
/// maximum depth, the point light divided by a probability when it is the only light, emission
/// or ambient light added to a surface that does not emit.
pub fn depth_two_is_step_01s_direct_light(radiance: Radiance, make: MakeKernel) {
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
    let (expected, _) = render(&scene, SIZE, 1, 2, 6, &step01);
    assert!(expected.contains(&Vec3::ZERO), "the test's scene: no pixel in the shadow");
    for settings in
        [KajiyaSettings::DEFAULT, KajiyaSettings { min_attenuation: Some(0.5), roulette_from: Some(0), gi_rays: 4 }]
    {
        let kajiya = move |ctx: &mut ThreadContext, px: Pixel| {
            let ray = centre_ray(ctx, px);
            let c = radiance(ctx, &ray, &settings);
            ctx.image().set(px.i, px.j, c);
        };
        let (fb, _) = render(&scene, SIZE, 1, 2, 6, &kajiya);
        if let Some(k) = (0..fb.len()).find(|&k| fb[k] != expected[k]) {
            panic!(
                "radiance at depth 2, {settings:?}, through the centre of pixel {k} of {SIZE}x{SIZE}, a floor under a point light and a blocker: expected step 01's direct light {}, got {}",
                expected[k], fb[k]
            );
        }
    }
    let (_, stats) = render(&scene, SIZE, 4, 2, 7, &*make(KajiyaSettings::DEFAULT));
    assert_eq!(
        stats.rays.secondary, 0,
        "the kernel at depth 2 on a floor under a point light: expected no bounce rays, got {}",
        stats.rays.secondary
    );
}
