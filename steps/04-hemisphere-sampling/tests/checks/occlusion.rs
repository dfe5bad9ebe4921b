//! Checks of ambient occlusion: the estimate of `A = (1/π) ∫ V(ω) cos θ dω` against answers
//! worked out by hand (an open floor, a floor next to a wall), and the Cornell box shaded with
//! it.
//!
//! The estimator under test has the signature of `ambient_visibility` ([`Visibility`]); the
//! renders here shade with the step's provided `shade_occluded`, so that a mistake in the
//! estimate is the only thing that can differ.

use glam::Vec3;
use step04_hemisphere_sampling::{AO_RANGE, AO_RAYS, AoSettings, HemisphereSampler, shade_occluded};
use trax_sim::prelude::*;
use trax_sim::scene::{Material, PointLight, Scene, SceneTriangle, View};
use trax_testkit::{RenderSpec, Summary, render, t_quantile};

use super::{level, workspace_file};

/// An estimator of the ambient visibility under test: `ambient_visibility`'s signature.
pub type Visibility<'a> =
    &'a (dyn Fn(&mut ThreadContext<'_>, HemisphereSampler, Vec3, Vec3, &AoSettings) -> f32 + Sync);

/// Image side of every render here (1024 pixels: 1024 independent estimates of the floor checks).
pub const SIZE: u32 = 32;

const SAMPLERS: [HemisphereSampler; 2] = [HemisphereSampler::Cosine, HemisphereSampler::Uniform];

fn spec(samples: u32, seed: u64) -> RenderSpec {
    RenderSpec::square(SIZE).samples(samples).seed(seed)
}

// ---- A floor, and a wall next to it ----------------------------------------------------------

/// A 2000 x 2000 floor at y = 0 and, if `wall` is given, a wall in the plane x = wall, 1000 high
/// and 2000 wide. The camera and the light are never used.
pub fn floor_scene(wall: Option<f32>) -> Scene {
    let mut triangles = SceneTriangle::floor(Vec3::ZERO, 1000.0, 0).to_vec();
    if let Some(x) = wall {
        triangles.extend(SceneTriangle::quad(
            Vec3::new(x, 0.0, -1000.0),
            Vec3::new(x, 1000.0, -1000.0),
            Vec3::new(x, 1000.0, 1000.0),
            Vec3::new(x, 0.0, 1000.0),
            0,
        ));
    }
    Scene::in_memory(
        triangles,
        vec![Material::default_grey()],
        View::pinhole(Vec3::new(0.0, 500.0, 0.0), Vec3::NEG_Y, Vec3::Z, 1.0),
        PointLight { position: Vec3::new(0.0, 500.0, 0.0), intensity: Vec3::ONE },
    )
}

/// One estimate a pixel of `A` at the origin of the floor (normal +y), with `rays` rays reaching
/// `distance`: 1024 independent estimates.
fn floor_estimates(
    visibility: Visibility,
    scene: &Scene,
    sampler: HemisphereSampler,
    rays: u32,
    distance: f32,
    seed: u64,
) -> Vec<f64> {
    let ao = AoSettings { rays, distance, offset: 0.01 };
    let kernel = move |ctx: &mut ThreadContext, px: Pixel| {
        let a = visibility(ctx, sampler, Vec3::ZERO, Vec3::Y, &ao);
        ctx.image().set(px.i, px.j, Vec3::splat(a));
    };
    render(scene, &spec(1, seed), &kernel).0.iter().map(|c| c.x as f64).collect()
}

/// The exact ambient visibility at distance `d` from an (effectively) infinite wall standing on
/// the floor, with occlusion distance `r`. A cosine-weighted direction is a uniform disc point
/// lifted up, so its horizontal component toward the wall is that of a uniform disc point; the
/// ray reaches the wall within `r` when that component exceeds `c = d / r`, which cuts off the
/// circular segment beyond `c`, a share `(acos c - c √(1 - c²)) / π` of the disc.
pub fn visibility_near_wall(d: f64, r: f64) -> f64 {
    let c = (d / r).min(1.0);
    1.0 - (c.acos() - c * (1.0 - c * c).sqrt()) / std::f64::consts::PI
}

fn describe(sampler: HemisphereSampler, rays: u32, distance: f32) -> String {
    format!(
        "ambient_visibility with the {} sampler at p = (0, 0, 0), n = (0, 1, 0), {rays} rays reaching {distance}",
        sampler.name()
    )
}

/// Asserts that the mean of `estimates` is `expected` (one-sample t-test at the Šidák level).
fn assert_mean(what: &str, estimates: &[f64], expected: f64) {
    let s = Summary::of(estimates.iter().copied());
    let (t, critical) = (s.t_against(expected), t_quantile(s.n - 1.0, level()));
    assert!(
        t.abs() < critical,
        "{what}: the estimates average {:.5} ± {:.5} (standard error, {} estimates), expected {expected:.5}: {t:.1} \
         standard errors off, more than the {critical:.2} a correct estimator exceeds with probability {:.1e}",
        s.mean,
        s.se(),
        s.n,
        level()
    );
    println!("{what}: {s}, expected {expected:.5}, {t:.2} standard errors off");
}

/// On an open floor nothing blocks a ray, so `A = 1`. With the cosine sampler every ray that gets
/// through scores `cos θ / (π · cos θ/π) = 1`: every one of 1024 estimates is 1 (to 1e-5). With
/// the uniform sampler a ray scores `2 cos θ`, `cos θ` uniform on [0, 1]: the estimates average 1
/// (t-test, Šidák level) and an 8-ray estimate has variance `(1/3) / 8 = 1/24` (within 20 %, about
/// 4.7 standard deviations of the sample variance of 1024 estimates).
///
/// Catches: a score of `cos θ` alone (no division by the pdf: `A = 2/3` or `1/2`), a pdf without
/// its `1/π`, the uniform pdf `1/(4π)` or `1/π` (`A = 2` or `1/2`), a sum not divided by the number
/// of rays, rays left in the local frame (around +z: half of them go into the floor).
pub fn an_open_floor_sees_everything(visibility: Visibility) {
    let scene = floor_scene(None);
    let what = describe(HemisphereSampler::Cosine, 8, 1e4);
    for (k, a) in floor_estimates(visibility, &scene, HemisphereSampler::Cosine, 8, 1e4, 1).into_iter().enumerate() {
        assert!(
            (a - 1.0).abs() < 1e-5,
            "{what}, on an open floor (estimate {k}): {a}, expected exactly 1: every ray gets through, and with \
             cosine-weighted directions each scores cos θ / (π pdf) = 1"
        );
    }
    let what = describe(HemisphereSampler::Uniform, 8, 1e4);
    let estimates = floor_estimates(visibility, &scene, HemisphereSampler::Uniform, 8, 1e4, 1);
    assert_mean(&format!("{what}, on an open floor (A = 1)"), &estimates, 1.0);
    let s = Summary::of(estimates);
    assert!(
        (s.variance - 1.0 / 24.0).abs() < 0.2 / 24.0,
        "{what}, on an open floor: the estimates vary with variance {:.5}, expected 1/24 = {:.5} (within 20 %): a \
         free ray scores 2 cos θ with cos θ uniform on [0, 1], variance 1/3, over 8 rays 1/24",
        s.variance,
        1.0 / 24.0
    );
}

/// Next to a wall at distance 50, rays reaching 100: both samplers' estimates average the exact
/// `A` ([`visibility_near_wall`], 0.8045; t-tests at the Šidák level), the cosine estimates vary
/// less than the uniform ones, and with rays reaching only 45 the wall is out of reach: every
/// cosine estimate is 1.
///
/// Catches: cosine directions without the projection's square root (`A` = 0.776), a pdf that
/// does not match the sampler, rays that look farther than the occlusion distance, a
/// frame that ignores the normal.
pub fn next_to_a_wall_the_estimate_is_the_exact_visibility(visibility: Visibility) {
    let (d, r) = (50.0, 100.0);
    let scene = floor_scene(Some(d as f32));
    let exact = visibility_near_wall(d, r);
    let mut variances = Vec::new();
    for sampler in SAMPLERS {
        let estimates = floor_estimates(visibility, &scene, sampler, 8, r as f32, 2);
        let what = describe(sampler, 8, r as f32);
        assert_mean(&format!("{what}, with a wall at x = {d} (A = {exact:.4})"), &estimates, exact);
        variances.push(Summary::of(estimates).variance);
    }
    assert!(
        variances[0] < variances[1],
        "ambient_visibility next to a wall at x = {d}, 8 rays reaching {r}: the cosine sampler's estimates have \
         variance {:.5}, not below the uniform sampler's {:.5}: cosine weighting must pay",
        variances[0],
        variances[1]
    );
    let reach = 0.9 * d as f32;
    for (k, a) in floor_estimates(visibility, &scene, HemisphereSampler::Cosine, 8, reach, 3).into_iter().enumerate() {
        assert!(
            (a - 1.0).abs() < 1e-5,
            "{}, with a wall at x = {d} out of reach (estimate {k}): {a}, expected 1: geometry beyond the \
             occlusion distance must not darken the point",
            describe(HemisphereSampler::Cosine, 8, reach)
        );
    }
}

// ---- The Cornell box -------------------------------------------------------------------------

pub fn cornell() -> Scene {
    let model = workspace_file("scenes/cornell/cornell.obj");
    load_scene(&ScenePaths { model, ..Default::default() }).unwrap_or_else(|e| panic!("{e}"))
}

/// `samples` camera rays through each pixel's centre (`x = (2j + 1)/W - 1`, likewise `y`), shaded
/// with `shade_occluded` and `visibility` with `sampler`, averaged: the kernel without the jitter
/// of its box filter, so that the only noise left is that of the ambient-occlusion estimate.
fn render_centres(
    scene: &Scene,
    visibility: Visibility,
    sampler: HemisphereSampler,
    samples: u32,
    seed: u64,
) -> Vec<Vec3> {
    let kernel = move |ctx: &mut ThreadContext, px: Pixel| {
        let ao = AoSettings::for_scene(ctx);
        let (w, h) = (ctx.width() as f32, ctx.height() as f32);
        let (x, y) = ((2 * px.j + 1) as f32 / w - 1.0, (2 * px.i + 1) as f32 / h - 1.0);
        let mut sum = Vec3::ZERO;
        for _ in 0..samples {
            let centre_ray = ctx.camera().make_ray(x, y);
            sum += shade_occluded(ctx, &centre_ray, |ctx, p, n| visibility(ctx, sampler, p, n, &ao));
        }
        ctx.image().set(px.i, px.j, sum / samples as f32);
    };
    render(scene, &spec(samples, seed), &kernel).0
}

/// Independent renders of the Cornell box at the pixel centres, 4 samples a pixel each.
const RENDERS: u64 = 8;

/// Per pixel, the mean and the variance over [`RENDERS`] independent 4-sample renders.
fn repeated(scene: &Scene, visibility: Visibility, sampler: HemisphereSampler, seed: u64) -> (Vec<Vec3>, Vec<f64>) {
    let images: Vec<Vec<Vec3>> =
        (0..RENDERS).map(|k| render_centres(scene, visibility, sampler, 4, seed + k)).collect();
    let pixels = images[0].len();
    let mut means = Vec::with_capacity(pixels);
    let mut variances = Vec::with_capacity(pixels);
    for p in 0..pixels {
        let mean = images.iter().map(|im| im[p]).sum::<Vec3>() / RENDERS as f32;
        let var =
            images.iter().map(|im| (im[p] - mean).as_dvec3().length_squared()).sum::<f64>() / (RENDERS - 1) as f64;
        means.push(mean);
        variances.push(var);
    }
    (means, variances)
}

/// The Cornell box, 32 x 32 at the pixel centres, 8 independent renders of 4 samples a pixel
/// with each sampler: the uniform and the cosine images agree on average in every channel
/// (t-tests of the per-pixel differences of the 32-sample means, Šidák level), since both
/// estimate the same `A`; and the cosine renders are less noisy (their per-pixel variance,
/// averaged over the image, is below the uniform renders').
///
/// Catches: any mistake that biases one sampler's estimate and not the other's (a pdf missing
/// its `1/π`, a uniform pdf of `1/(4π)`, a sampler that does not match its pdf), cosine
/// weighting that does not pay.
pub fn both_samplers_shade_the_cornell_box_alike(visibility: Visibility) {
    let scene = cornell();
    let (cosine, cosine_var) = repeated(&scene, visibility, HemisphereSampler::Cosine, 100);
    let (uniform, uniform_var) = repeated(&scene, visibility, HemisphereSampler::Uniform, 200);
    for (channel, name) in [(0, "red"), (1, "green"), (2, "blue")] {
        let d = Summary::of(uniform.iter().zip(&cosine).map(|(u, c)| (u[channel] - c[channel]) as f64));
        let (t, critical) = (d.t_against(0.0), t_quantile(d.n - 1.0, level()));
        assert!(
            t.abs() < critical,
            "ambient_visibility: the Cornell box shaded with the uniform sampler and with the cosine sampler \
             (32 x 32, {} samples a pixel at the pixel centres) differ by {:.5} ± {:.5} on average in the {name} \
             channel, {t:.1} standard errors, expected 0 (both estimate the same A; the critical value is \
             {critical:.2}): one of the two samplers or pdfs, or the weighting cos θ / (π pdf), is off; the floor \
             checks say which",
            4 * RENDERS,
            d.mean,
            d.se()
        );
    }
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    let (c, u) = (mean(&cosine_var), mean(&uniform_var));
    println!(
        "Cornell box, 4 samples a pixel at the pixel centres: mean per-pixel variance cosine {c:.3e}, uniform {u:.3e}"
    );
    assert!(
        c < u,
        "ambient_visibility in the Cornell box (32 x 32, 4 samples a pixel at the pixel centres): the cosine \
         sampler's renders vary with a mean per-pixel variance {c:.3e}, not below the uniform sampler's {u:.3e}"
    );
}

/// At the pixel centres the direct light is the same in step 01's shading and in the
/// ambient-occlusion shading, so the difference is the ambient term, `AMBIENT · kd · (1 - A)`:
/// with the cosine sampler no pixel of the Cornell box (16 samples a pixel) is brighter than
/// with step 01's constant ambient light (a cosine estimate never exceeds 1), and a tenth of the
/// pixels or more lose 5 % of the white walls' ambient light, some 30 % of it (the corners).
///
/// Catches: estimates above 1 (a score without the division by the pdf's `1/π`, a sum not
/// divided by the number of rays), occlusion that never darkens (rays that never hit, or reach
/// nothing).
pub fn occlusion_only_takes_ambient_light_away(visibility: Visibility) {
    let scene = cornell();
    let ao = render_centres(&scene, visibility, HemisphereSampler::Cosine, 16, 4);
    let constant = |ctx: &mut ThreadContext, px: Pixel| {
        let (w, h) = (ctx.width() as f32, ctx.height() as f32);
        let ray = ctx.camera().make_ray((2 * px.j + 1) as f32 / w - 1.0, (2 * px.i + 1) as f32 / h - 1.0);
        let hit = ctx.bvh().intersect(&ray);
        let c = step01_pixel_sampling::shade(ctx, &ray, hit);
        ctx.image().set(px.i, px.j, c);
    };
    let before = render(&scene, &spec(1, 4), &constant).0;
    let ambient = step01_pixel_sampling::AMBIENT * 0.73; // kd of the white walls
    let (mut darker, mut most) = (0, 0.0f32);
    for (p, (a, b)) in ao.iter().zip(&before).enumerate() {
        let lost = *b - *a;
        assert!(
            lost.min_element() > -1e-5,
            "ambient_visibility with the cosine sampler: pixel {p} of the Cornell box is {a:?} with ambient occlusion, \
             brighter than {b:?} with step 01's constant ambient light: occlusion can only take light away (A <= 1)"
        );
        if lost.max_element() > 0.05 * ambient {
            darker += 1;
        }
        most = most.max(lost.max_element() / ambient);
    }
    assert!(
        darker > ao.len() / 10 && most > 0.3,
        "ambient_visibility with the cosine sampler: only {darker} of {} pixels of the Cornell box lose more than \
         5 % of the white walls' ambient light, the most {most:.2} of it: expected a tenth of the pixels or more, \
         and the corners losing more than 30 %",
        ao.len()
    );
}

/// The step's kernels as the front end runs them (box filter, random camera samples), 4 samples
/// a pixel on the 32 x 32 Cornell box: every pixel finite and not negative.
///
/// Catches: NaN from a sampler (a direction of zero length) or a pdf of 0 divided by, negative
/// estimates.
pub fn the_kernels_render_the_cornell_box(cosine: &dyn Kernel, uniform: &dyn Kernel) {
    let scene = cornell();
    for (name, kernel) in [("cosine", cosine), ("uniform", uniform)] {
        let image = render(&scene, &spec(4, 1), kernel).0;
        if let Some((p, c)) = image.iter().enumerate().find(|(_, c)| !(c.is_finite() && c.min_element() >= 0.0)) {
            panic!(
                "the ambient-occlusion kernel with the {name} sampler, Cornell box 32 x 32 at 4 samples a pixel: pixel \
                 {p} is {c:?}, expected a finite colour, not negative"
            );
        }
    }
}

/// `AoSettings::for_scene` (provided): [`AO_RAYS`] rays, reaching [`AO_RANGE`] times the scene's
/// largest side, starting `--epsilon` times it off the surface; the Cornell box is 559.2 deep.
pub fn ao_settings_follow_the_scene_size() {
    let kernel = |ctx: &mut ThreadContext, px: Pixel| {
        let ao = AoSettings::for_scene(ctx);
        ctx.image().set(px.i, px.j, Vec3::new(ao.distance, ao.rays as f32, ao.offset));
    };
    let fb = render(&cornell(), &RenderSpec::square(2), &kernel).0;
    let expected = AO_RANGE * 559.2;
    assert!(
        (fb[0].x - expected).abs() < 0.01,
        "AoSettings::for_scene: occlusion distance {}, expected {expected}",
        fb[0].x
    );
    assert_eq!(fb[0].y, AO_RAYS as f32, "AoSettings::for_scene: rays");
    assert!((fb[0].z - 1e-4 * 559.2).abs() < 1e-6, "AoSettings::for_scene: offset {}, expected 1e-4 · 559.2", fb[0].z);
}
