//! The Cornell box (`scenes/cornell/`, its area light and the point light of `cornell.light`):
//! the kernel renders it without a NaN, depth 1 shows its light and nothing else, and slide 32's
//! two ways of spending rays estimate the same image.
//!
//! No closed form gives the box's image, so these checks do not judge its brightness: the
//! furnaces and the irradiance checks do that against closed forms, and step 06's agreement
//! check (`agrees_with_step_05_on_the_cornell_box`) compares the box with pure path tracing.
//! What these protect is said in each.

use std::path::Path;

use glam::Vec3;
use step01_pixel_sampling::pixel_centre;
use step05_kajiya_path_tracing::KajiyaSettings;
use trax_sim::prelude::*;
use trax_sim::scene::Scene;
use trax_testkit::{Summary, rmse};

use super::{MakeKernel, Radiance, level, render};

/// The area light's emitted radiance (cornell.mtl).
const KE: Vec3 = Vec3::new(17.0, 12.0, 4.0);
/// Image side: 16 x 16 pixels.
const SIZE: u32 = 16;

/// The Cornell box of `scenes/cornell/`, found above the crate that runs the check (this step,
/// or the catalogue).
fn cornell() -> Scene {
    let model = Path::new(env!("CARGO_MANIFEST_DIR"))
        .ancestors()
        .map(|dir| dir.join("scenes/cornell/cornell.obj"))
        .find(|path| path.exists())
        .unwrap_or_else(|| {
            panic!("the test's scene: no scenes/cornell/cornell.obj above {}", env!("CARGO_MANIFEST_DIR"))
        });
    load_scene(&ScenePaths { model, ..Default::default() }).unwrap_or_else(|e| panic!("the test's scene: {e}"))
}

/// The kernel renders the box (both lights, depth 8, 4 samples) with every pixel finite and
/// non-negative, the image not black, bounce and shadow rays traced. Protects against NaN and
/// infinity (a zero vector normalised, a division by a zero probability or area), negative
/// light, and a kernel that never bounces or never casts a shadow ray, in a real scene.
pub fn the_box_renders_without_nan_or_infinity(make: MakeKernel) {
    let (fb, stats) = render(&cornell(), SIZE, 4, 8, 1, &*make(KajiyaSettings::DEFAULT));
    let what = format!("the kernel on the Cornell box, {SIZE}x{SIZE} pixels, 4 samples, depth 8");
    if let Some(k) = (0..fb.len()).find(|&k| !(fb[k].is_finite() && fb[k].min_element() >= 0.0)) {
        panic!("{what}: expected finite, non-negative pixels, got {} at pixel {k}", fb[k]);
    }
    let mean = fb.iter().sum::<Vec3>() / fb.len() as f32;
    println!("{what}: mean {mean}, {}", stats.report());
    assert!(mean.min_element() > 0.0, "{what}: expected light in every channel, got the mean {mean}");
    assert!(
        stats.rays.secondary > 0 && stats.rays.shadow > 0,
        "{what}: expected bounce and shadow rays, got {} and {}",
        stats.rays.secondary,
        stats.rays.shadow
    );
}

/// Through every pixel centre at depth 1, `radiance` gives the light's `Ke` where the camera ray
/// meets the light (from below: its front), black on every other surface, the background where
/// the ray leaves the box; the expected image comes from the materials alone (a surface shows
/// its emission), not from the step's functions. At depth 2 the floor is lit (its mean over 16
/// estimates a pixel; a pixel may be black by chance where one light is hidden and the other
/// was not asked). Protects the depth rules in a real scene: no direct light at depth 1, direct
/// light at depth 2.
pub fn depth_one_shows_the_light_and_nothing_else(radiance: Radiance) {
    let scene = cornell();
    let reference = |ctx: &mut ThreadContext, px: Pixel| {
        let (x, y) = pixel_centre(px.i, px.j, SIZE, SIZE);
        let centre_ray = ctx.camera().make_ray(x, y);
        let c = match ctx.bvh().intersect(&centre_ray) {
            Some(hit) => ctx.material(hit.material).emission,
            None => ctx.background(),
        };
        ctx.image().set(px.i, px.j, c);
    };
    // the mean of --num-samples estimates along the ray through the pixel's centre
    let at_centres = |ctx: &mut ThreadContext, px: Pixel| {
        let (x, y) = pixel_centre(px.i, px.j, SIZE, SIZE);
        let centre_ray = ctx.camera().make_ray(x, y);
        let estimates = ctx.num_samples();
        let c = (0..estimates).map(|_| radiance(ctx, &centre_ray, &KajiyaSettings::DEFAULT)).sum::<Vec3>()
            / estimates as f32;
        ctx.image().set(px.i, px.j, c);
    };
    let (expected, _) = render(&scene, SIZE, 1, 1, 0, &reference);
    let lit = expected.iter().filter(|c| **c == KE).count();
    assert!(lit > 0, "the test's scene: the light is not in view");
    let (depth1, _) = render(&scene, SIZE, 1, 1, 0, &at_centres);
    if let Some(k) = (0..expected.len()).find(|&k| depth1[k] != expected[k]) {
        panic!(
            "radiance at depth 1 through the centre of pixel {k} of the Cornell box ({SIZE}x{SIZE}): expected {} (the emission of the surface hit, or the background), got {}",
            expected[k], depth1[k]
        );
    }

    let floor_mask = |ctx: &mut ThreadContext, px: Pixel| {
        let (x, y) = pixel_centre(px.i, px.j, SIZE, SIZE);
        let centre_ray = ctx.camera().make_ray(x, y);
        let on_floor =
            ctx.bvh().intersect(&centre_ray).is_some_and(|h| h.normal.y > 0.99 && centre_ray.at(h.t).y.abs() < 1e-2);
        ctx.image().set(px.i, px.j, Vec3::splat(on_floor as u32 as f32));
    };
    let (mask, _) = render(&scene, SIZE, 1, 1, 0, &floor_mask);
    let (depth2, _) = render(&scene, SIZE, 16, 2, 0, &at_centres);
    let floor: Vec<usize> = (0..mask.len()).filter(|&k| mask[k].x == 1.0).collect();
    assert!(floor.len() >= 20, "the test's scene: only {} floor pixels in view", floor.len());
    let floor_mean = floor.iter().map(|&k| depth2[k]).sum::<Vec3>() / floor.len() as f32;
    assert!(
        floor_mean.min_element() > 0.0,
        "radiance at depth 2 through the centres of the Cornell box's {} floor pixels, 16 estimates each: expected the floor lit, got the mean {floor_mean}",
        floor.len()
    );
}

/// Slide 32's two options estimate the same image of the box: option 1, 4 indirect paths at
/// each first hit and 16 camera samples a pixel, against option 2, 1 path and 64 samples, at
/// depth 8. The per-pixel differences (summed over the channels) must average to 0 (t-test at
/// [`level`], 256 pixels), with the camera rays jittered over the pixel by the kernel and through
/// the pixel centres (where only the paths' noise is left); option 1 traces a quarter of the
/// camera rays and fewer rays in all. Each option's error is estimated from two renders with
/// different seeds (their RMSE over √2) and printed with its ray count. The t-tests detect a
/// mean difference of about 0.16 (box filter) and 0.07 (centres) in the sum of a pixel's
/// channels, 14 % and 6 % of the box's mean, with probability 0.99: enough for a `gi_rays`
/// mistake, which shifts the indirect light by a factor.
///
/// This compares the kernel with itself, with `gi_rays` 1 as the reference: what it protects
/// is `gi_rays` in a scene with colour and occlusion (the furnace checks it against the closed
/// form in a grey, closed sphere): the paths averaged, each started from the first hit with its
/// own direction and the first hit's `kd`, the first hit's emission and direct light counted
/// once, not once a path.
pub fn gi_rays_and_more_samples_agree_in_the_box(make: MakeKernel, radiance: Radiance) {
    let scene = cornell();
    let depth = 8;
    for centres in [false, true] {
        let how = if centres { "camera rays through the pixel centres" } else { "the kernel's box filter" };
        let mut images = Vec::new();
        for (gi_rays, samples, seeds) in [(4, 16, [1, 11]), (1, 64, [2, 12])] {
            let settings = KajiyaSettings { gi_rays, ..KajiyaSettings::DEFAULT };
            let kernel = make(settings);
            let at_centres = move |ctx: &mut ThreadContext, px: Pixel| {
                let (x, y) = pixel_centre(px.i, px.j, SIZE, SIZE);
                let (n, mut sum) = (ctx.num_samples(), Vec3::ZERO);
                for _ in 0..n {
                    let centre_ray = ctx.camera().make_ray(x, y);
                    sum += radiance(ctx, &centre_ray, &settings);
                }
                ctx.image().set(px.i, px.j, sum / n as f32);
            };
            let kernel: &dyn Kernel = if centres { &at_centres } else { &*kernel };
            let (a, stats) = render(&scene, SIZE, samples, depth, seeds[0], kernel);
            let (b, _) = render(&scene, SIZE, samples, depth, seeds[1], kernel);
            let error = rmse(&a, &b) / 2f64.sqrt();
            let rays = stats.rays.total();
            println!(
                "Cornell box {SIZE}x{SIZE}, depth 8, {how}: gi_rays {gi_rays}, {samples:2} samples: RMSE {error:.4}, rays {rays:6} (camera {:5}, shadow {:5}, secondary {:5}), RMSE² x rays {:.0}",
                stats.rays.camera,
                stats.rays.shadow,
                stats.rays.secondary,
                error * error * rays as f64
            );
            images.push((a, stats));
        }
        let what = format!(
            "the kernel on the Cornell box ({how}), {SIZE}x{SIZE} pixels, depth 8: gi_rays 4 with 16 samples against gi_rays 1 with 64"
        );
        let (option1, option2) = (&images[0].0, &images[1].0);
        let diffs = Summary::of(option1.iter().zip(option2).map(|(a, b)| (*a - *b).element_sum() as f64));
        let m = diffs.margin(level());
        println!("{what}: mean difference {:.4} ± {m:.4} (t margin at level {:.1e})", diffs.mean, level());
        assert!(
            diffs.mean.abs() < m,
            "{what}: expected the same image, a mean pixel difference within ± {m:.4}, got {:.4}",
            diffs.mean
        );
        let (r1, r2) = (&images[0].1.rays, &images[1].1.rays);
        assert_eq!(4 * r1.camera, r2.camera, "{what}: expected a quarter of the camera rays");
        assert!(
            r1.total() < r2.total(),
            "{what}: expected fewer rays in all, got {} against {}",
            r1.total(),
            r2.total()
        );
    }
}
