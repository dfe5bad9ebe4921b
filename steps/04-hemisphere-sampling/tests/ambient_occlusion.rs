//! Ambient occlusion: the estimate against answers worked out by hand, and the noise of the two
//! samplers in the Cornell box.

use glam::Vec3;
use step01_pixel_sampling::pixel_centre;
use step04_hemisphere_sampling::{
    AO_RANGE, AmbientOcclusion, AoSettings, COSINE, HemisphereSampler, UNIFORM, ambient_visibility,
};
use trax_sim::layout::Settings;
use trax_sim::machine::Machine;
use trax_sim::prelude::*;
use trax_sim::scene::{Material, PointLight, Scene, SceneTriangle, View};

/// Image side of every render here: 1024 pixels.
const SIZE: u32 = 32;

fn run_kernel(scene: &Scene, samples: u32, kernel: &dyn Kernel, seed: u64) -> Vec<Vec3> {
    let settings = Settings { width: SIZE, height: SIZE, num_samples: samples, ..Settings::default() };
    let machine = Machine::load(scene, &settings).unwrap();
    run(&machine, kernel, &RunOptions { seed, threads: None }, None).unwrap();
    machine.framebuffer()
}

/// Mean and variance (unbiased) of the red channel over the image.
fn mean_variance(fb: &[Vec3]) -> (f64, f64) {
    let n = fb.len() as f64;
    let mean = fb.iter().map(|c| c.x as f64).sum::<f64>() / n;
    let var = fb.iter().map(|c| (c.x as f64 - mean).powi(2)).sum::<f64>() / (n - 1.0);
    (mean, var)
}

// ---- The estimate on a floor next to a wall ---------------------------------------------------

/// A 2000 x 2000 floor at y = 0 and, if `wall` is given, a wall in the plane x = wall, 1000 high
/// and 2000 wide, facing the origin. The camera is never used.
fn floor_scene(wall: Option<f32>) -> Scene {
    let mut triangles = SceneTriangle::floor(Vec3::new(0.0, 0.0, 0.0), 1000.0, 0).to_vec();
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

/// Every pixel makes one independent estimate of `A` at the origin of the floor (normal +y), with
/// `rays` rays reaching `distance`: 1024 estimates.
fn estimates(scene: &Scene, sampler: HemisphereSampler, rays: u32, distance: f32, seed: u64) -> Vec<Vec3> {
    let ao = AoSettings { rays, distance, offset: 0.01 };
    let kernel = move |ctx: &mut ThreadContext, px: Pixel| {
        let a = ambient_visibility(ctx, sampler, Vec3::ZERO, Vec3::Y, &ao);
        ctx.image().set(px.i, px.j, Vec3::splat(a));
    };
    run_kernel(scene, 1, &kernel, seed)
}

/// The exact ambient visibility at distance `d` from an (effectively) infinite wall standing on
/// the floor, with occlusion distance `r`. Cosine-weighted directions are uniform disc points
/// lifted up, so the disc coordinate toward the wall, `ω_x`, is that of a uniform disc point; a
/// ray is blocked when it reaches the wall within `r`, that is when `ω_x > d / r = c`. The
/// blocked share is the circular segment beyond `c`: `(acos c - c √(1 - c²)) / π`.
fn visibility_near_wall(d: f64, r: f64) -> f64 {
    let c = (d / r).min(1.0);
    1.0 - (c.acos() - c * (1.0 - c * c).sqrt()) / std::f64::consts::PI
}

#[test]
fn an_open_floor_sees_everything() {
    let scene = floor_scene(None);
    // Cosine weighting: every free ray scores 1 (cos θ / (π · cos θ / π)), so every estimate is 1.
    for c in estimates(&scene, HemisphereSampler::Cosine, 8, 1e4, 1) {
        assert!((c.x - 1.0).abs() < 1e-5, "cosine estimate {}", c.x);
    }
    // Uniform: every free ray scores 2 cos θ, right on average but spread over [0, 2].
    let (mean, var) = mean_variance(&estimates(&scene, HemisphereSampler::Uniform, 8, 1e4, 1));
    let se = (var / (SIZE * SIZE) as f64).sqrt();
    println!("open floor, uniform sampler: A = {mean:.4} ± {se:.4}, variance of an 8-ray estimate {var:.4}");
    assert!((mean - 1.0).abs() < 4.0 * se, "uniform sampler: A = {mean} ± {se}, expected 1");
    // One ray scores 2 cos θ with cos θ uniform on [0, 1]: variance 4/12 = 1/3, so 1/24 for 8 rays.
    assert!((var - 1.0 / 24.0).abs() < 0.2 / 24.0, "variance {var}, expected {}", 1.0 / 24.0);
}

#[test]
fn next_to_a_wall_both_samplers_find_the_exact_visibility() {
    let (d, r) = (50.0, 100.0);
    let scene = floor_scene(Some(d as f32));
    let exact = visibility_near_wall(d, r); // 0.8045
    let mut variances = vec![];
    for sampler in [HemisphereSampler::Cosine, HemisphereSampler::Uniform] {
        let (mean, var) = mean_variance(&estimates(&scene, sampler, 8, r as f32, 2));
        let se = (var / (SIZE * SIZE) as f64).sqrt();
        println!("wall at {d}, distance {r}, {} sampler: A = {mean:.4} ± {se:.4}, exact {exact:.4}", sampler.name());
        assert!((mean - exact).abs() < 4.0 * se, "{} sampler: A = {mean} ± {se}, exact {exact}", sampler.name());
        variances.push(var);
    }
    assert!(variances[0] < variances[1], "cosine variance {} is not below uniform {}", variances[0], variances[1]);
    // Out of reach: a wall farther than the occlusion distance does not darken the point.
    for c in estimates(&scene, HemisphereSampler::Cosine, 8, 0.9 * d as f32, 3) {
        assert!((c.x - 1.0).abs() < 1e-5, "a wall out of reach darkened the floor: {}", c.x);
    }
}

// ---- The Cornell box --------------------------------------------------------------------------

fn cornell() -> Scene {
    load_scene(&ScenePaths {
        model: concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenes/cornell/cornell.obj").into(),
        ..Default::default()
    })
    .unwrap()
}

fn rmse(a: &[Vec3], b: &[Vec3]) -> f64 {
    let s: f64 = a.iter().zip(b).map(|(x, y)| (*x - *y).length_squared() as f64).sum();
    (s / (3 * a.len()) as f64).sqrt()
}

#[test]
fn the_occlusion_distance_and_offset_follow_the_scene_size() {
    let kernel = |ctx: &mut ThreadContext, px: Pixel| {
        let ao = AoSettings::for_scene(ctx);
        ctx.image().set(px.i, px.j, Vec3::new(ao.distance, ao.rays as f32, ao.offset));
    };
    let fb = run_kernel(&cornell(), 1, &kernel, 0);
    // The box's largest side is its depth, 559.2 mm (the BVH root box adds TRaX's 0.001).
    let expected = AO_RANGE * 559.2;
    assert!((fb[0].x - expected).abs() < 0.01, "occlusion distance {}, expected {expected}", fb[0].x);
    assert_eq!(fb[0].y, step04_hemisphere_sampling::AO_RAYS as f32);
    // --epsilon (1e-4 by default) times the scene's size
    assert!((fb[0].z - 1e-4 * 559.2).abs() < 1e-6, "offset {}", fb[0].z);
}

/// The kernel's shading ([`AmbientOcclusion::shade_ray`]) of `samples` camera rays through each
/// pixel's centre, averaged: the kernel without the pixel jitter of its box filter, so that the
/// only noise left is that of the ambient-occlusion estimate.
fn render_centres(kernel: &'static AmbientOcclusion, samples: u32, seed: u64) -> Vec<Vec3> {
    let centres = move |ctx: &mut ThreadContext, px: Pixel| {
        let ao = AoSettings::for_scene(ctx);
        let (x, y) = pixel_centre(px.i, px.j, SIZE, SIZE);
        let mut sum = Vec3::ZERO;
        for _ in 0..samples {
            let ray = ctx.camera().make_ray(x, y);
            sum += kernel.shade_ray(ctx, &ray, &ao);
        }
        ctx.image().set(px.i, px.j, sum / samples as f32);
    };
    run_kernel(&cornell(), samples, &centres, seed)
}

#[test]
fn cosine_sampling_is_less_noisy_than_uniform() {
    // 4 camera samples a pixel, 8 ambient rays each, against a reference of 256 samples with the
    // cosine sampler (its own error is about 1/8 of the 4-sample error).
    let reference = render_centres(&COSINE, 256, 1000);
    let cosine = render_centres(&COSINE, 4, 1);
    let uniform = render_centres(&UNIFORM, 4, 1);
    let (rc, ru) = (rmse(&cosine, &reference), rmse(&uniform, &reference));
    println!("Cornell box 32x32, 4 samples a pixel at the pixel centres: RMSE cosine {rc:.5}, uniform {ru:.5}");
    assert!(rc < ru, "cosine RMSE {rc} is not below uniform RMSE {ru}");

    // Same expectation: the uniform image differs from the reference by noise only. The mean of
    // the per-pixel differences is within 4 standard errors of 0.
    let diffs: Vec<Vec3> = uniform.iter().zip(&reference).map(|(u, r)| *u - *r).collect();
    for (channel, name) in [(0, "red"), (1, "green"), (2, "blue")] {
        let d: Vec<f64> = diffs.iter().map(|v| v[channel] as f64).collect();
        let n = d.len() as f64;
        let mean = d.iter().sum::<f64>() / n;
        let se = (d.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0) / n).sqrt();
        assert!(mean.abs() < 4.0 * se, "{name}: uniform - reference = {mean} ± {se}");
    }
}

#[test]
fn the_kernel_renders_the_cornell_box_with_either_sampler() {
    // The kernel as the front end runs it, box filter and all. At 32 x 32 a pixel spans 17 mm of
    // the box, and the pixel jitter across edges (the light's rim above all, radiance 17 against
    // about 0.5) is far noisier than the ambient term, which is only AMBIENT = 0.1 times kd times
    // A: the two RMSEs below differ by chance more than by sampler, so they are printed, not
    // compared. The comparison is `cosine_sampling_is_less_noisy_than_uniform`.
    let scene = cornell();
    let reference = run_kernel(&scene, 256, &COSINE, 1000);
    let cosine = run_kernel(&scene, 4, &COSINE, 1);
    let uniform = run_kernel(&scene, 4, &UNIFORM, 1);
    println!(
        "Cornell box 32x32, full kernel with box filter, 4 samples a pixel: RMSE cosine {:.5}, uniform {:.5}",
        rmse(&cosine, &reference),
        rmse(&uniform, &reference)
    );
    for (name, fb) in [("reference", &reference), ("cosine", &cosine), ("uniform", &uniform)] {
        assert!(
            fb.iter().all(|c| c.is_finite() && c.min_element() >= 0.0),
            "{name}: a pixel is negative or not finite"
        );
    }
}

#[test]
fn occlusion_only_ever_takes_ambient_light_away() {
    // At the pixel centres the direct light is the same in step 01's shading and here, so the
    // difference is the ambient term: AMBIENT · kd · (1 - A) >= 0, as a cosine estimate of A is
    // never above 1. Somewhere it must take a good part of the ambient light away (the corners).
    let scene = cornell();
    let ao = render_centres(&COSINE, 16, 4);
    let constant = |ctx: &mut ThreadContext, px: Pixel| {
        let (x, y) = pixel_centre(px.i, px.j, SIZE, SIZE);
        let ray = ctx.camera().make_ray(x, y);
        let hit = ctx.bvh().intersect(&ray);
        let c = step01_pixel_sampling::shade(ctx, &ray, hit);
        ctx.image().set(px.i, px.j, c);
    };
    let before = run_kernel(&scene, 1, &constant, 4);
    let ambient = step01_pixel_sampling::AMBIENT * 0.73; // kd of the white walls
    let (mut darker, mut most) = (0, 0.0f32);
    for (a, b) in ao.iter().zip(&before) {
        let lost = *b - *a;
        assert!(lost.min_element() > -1e-5, "occlusion added light: {a} against {b}");
        if lost.max_element() > 0.05 * ambient {
            darker += 1;
        }
        most = most.max(lost.max_element() / ambient);
    }
    println!(
        "{darker} of {} pixels lose more than 5 % of the white walls' ambient light, the most {most:.2} of it",
        ao.len()
    );
    assert!(darker > ao.len() / 10, "only {darker} pixels are darkened");
    assert!(most > 0.3, "no pixel loses even 30 % of its ambient light");
}
