//! The Cornell box: the kernel renders it, depth 1 shows its light and nothing else, and slide
//! 32's two ways of spending rays estimate the same image.

mod common;

use common::{ALPHA, Summary, render, rmse};
use glam::Vec3;
use step01_pixel_sampling::pixel_centre;
use step05_kajiya_path_tracing::{KAJIYA, Kajiya, KajiyaSettings, emitted, radiance};
use trax_sim::prelude::*;
use trax_sim::scene::Scene;

/// The area light's emitted radiance (cornell.mtl).
const KE: Vec3 = Vec3::new(17.0, 12.0, 4.0);
/// Image side: 16 x 16 pixels.
const SIZE: u32 = 16;

fn cornell() -> Scene {
    load_scene(&ScenePaths {
        model: concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenes/cornell/cornell.obj").into(),
        ..Default::default()
    })
    .unwrap()
}

#[test]
fn the_kernel_renders_the_box_without_nan_or_infinity() {
    let (fb, stats) = render(&cornell(), SIZE, 4, 8, &KAJIYA, 1);
    assert!(fb.iter().all(|c| c.is_finite() && c.min_element() >= 0.0), "a pixel is negative or not finite");
    let mean = fb.iter().sum::<Vec3>() / fb.len() as f32;
    println!("Cornell box {SIZE}x{SIZE}, 4 samples, depth 8: mean {mean}, {}", stats.report());
    assert!(mean.min_element() > 0.0);
    assert!(stats.rays.secondary > 0 && stats.rays.shadow > 0);
}

#[test]
fn depth_one_shows_the_light_and_nothing_else() {
    // Through every pixel centre: the light's own Ke where the camera ray meets it (from below,
    // its front), black on every other surface, the background where the ray leaves the box.
    let scene = cornell();
    let shade = |depth_one_reference: bool| {
        move |ctx: &mut ThreadContext, px: Pixel| {
            let (x, y) = pixel_centre(px.i, px.j, SIZE, SIZE);
            let ray = ctx.camera().make_ray(x, y);
            let c = if depth_one_reference {
                match ctx.bvh().intersect(&ray) {
                    Some(hit) => emitted(ctx.material(hit.material).emission, hit.normal, ray.dir),
                    None => ctx.background(),
                }
            } else {
                // the mean of --num-samples estimates along the same ray
                let n = ctx.num_samples();
                (0..n).map(|_| radiance(ctx, &ray, &KajiyaSettings::DEFAULT)).sum::<Vec3>() / n as f32
            };
            ctx.image().set(px.i, px.j, c);
        }
    };
    let (expected, _) = render(&scene, SIZE, 1, 1, &shade(true), 0);
    let (depth1, _) = render(&scene, SIZE, 1, 1, &shade(false), 0);
    assert_eq!(depth1, expected);
    let lit = depth1.iter().filter(|c| **c == KE).count();
    println!("depth 1, pixel centres: {lit} of {} pixels show the light's Ke", depth1.len());
    assert!(lit > 0, "the light is not visible");

    // The floor (y = 0): black at depth 1 everywhere, and lit at depth 2 except where both lights
    // are hidden (16 estimates a pixel, so that each light is asked several times).
    let floor_mask = |ctx: &mut ThreadContext, px: Pixel| {
        let (x, y) = pixel_centre(px.i, px.j, SIZE, SIZE);
        let ray = ctx.camera().make_ray(x, y);
        let on_floor = ctx.bvh().intersect(&ray).is_some_and(|h| h.normal.y > 0.99 && ray.at(h.t).y.abs() < 1e-2);
        ctx.image().set(px.i, px.j, Vec3::splat(on_floor as u32 as f32));
    };
    let (mask, _) = render(&scene, SIZE, 1, 1, &floor_mask, 0);
    let (depth2, _) = render(&scene, SIZE, 16, 2, &shade(false), 0);
    let floor: Vec<usize> = (0..mask.len()).filter(|&k| mask[k].x == 1.0).collect();
    let lit = floor.iter().filter(|&&k| depth2[k].min_element() > 0.0).count();
    println!("{} floor pixels, black at depth 1; {lit} of them lit at depth 2", floor.len());
    assert!(floor.iter().all(|&k| depth1[k] == Vec3::ZERO), "the floor is lit at depth 1");
    assert!(floor.len() >= 20 && lit * 4 >= floor.len() * 3, "the floor is dark at depth 2");
}

/// Slide 32's two options, rendered four ways: option 1 with 16 camera samples a pixel and 4
/// indirect paths at each first hit; option 2 with 64 samples; option 2 with 16 samples; and a
/// reference of 4096 samples with option 2. Through `centres`, every camera sample of a pixel
/// takes the ray through the pixel's centre, which leaves only the noise of the paths;
/// otherwise the kernel's box filter jitters them over the pixel. Returns the images with their
/// statistics, the reference last.
fn gi_renders(centres: bool) -> Vec<(String, Vec<Vec3>, Stats)> {
    let scene = cornell();
    let depth = 8;
    let runs = [(4, 16, 1), (1, 64, 2), (1, 16, 3), (1, 4096, 1000)];
    runs.iter()
        .map(|&(gi_rays, samples, seed)| {
            let kajiya = Kajiya { settings: KajiyaSettings { gi_rays, ..KajiyaSettings::DEFAULT } };
            let at_centres = move |ctx: &mut ThreadContext, px: Pixel| {
                let (x, y) = pixel_centre(px.i, px.j, SIZE, SIZE);
                let (n, mut sum) = (ctx.num_samples(), Vec3::ZERO);
                for _ in 0..n {
                    let ray = ctx.camera().make_ray(x, y);
                    sum += radiance(ctx, &ray, &kajiya.settings);
                }
                ctx.image().set(px.i, px.j, sum / n as f32);
            };
            let kernel: &dyn Kernel = if centres { &at_centres } else { &kajiya };
            let (fb, stats) = render(&scene, SIZE, samples, depth, kernel, seed);
            (format!("gi_rays {gi_rays}, {samples:4} samples"), fb, stats)
        })
        .collect()
}

#[test]
fn more_gi_rays_or_more_samples_estimate_the_same_image() {
    // Same expectation, different cost and noise. The RMSE against the reference includes the
    // reference's own error, about 1/8 of that of 64 samples.
    for centres in [false, true] {
        let renders = gi_renders(centres);
        let reference = &renders[3].1;
        println!(
            "Cornell box {SIZE}x{SIZE}, depth 8, {}:",
            if centres { "camera rays through the pixel centres" } else { "the kernel (box filter over the pixel)" }
        );
        for (name, fb, stats) in &renders[..3] {
            let r = rmse(fb, reference);
            let rays = stats.rays.total();
            println!(
                "  {name}: RMSE {r:.4}, rays {rays:6} (camera {:5}, shadow {:5}, secondary {:5}), RMSE² x rays {:.0}",
                stats.rays.camera,
                stats.rays.shadow,
                stats.rays.secondary,
                r * r * rays as f64
            );
        }
        // The per-pixel differences between the options (summed over the channels) average to 0.
        let (option1, option2) = (&renders[0].1, &renders[1].1);
        let diffs = Summary::of(option1.iter().zip(option2).map(|(a, b)| (*a - *b).element_sum() as f64));
        let m = diffs.margin();
        println!("  option 1 - option 2: mean difference {:.4} ± {m:.4} (t margin at alpha = {ALPHA})", diffs.mean);
        assert!(diffs.mean.abs() < m, "option 1 and option 2 differ: {} ± {m}", diffs.mean);
        // Option 1 saves the camera rays and the first direct light of three paths out of four.
        let (r1, r2) = (&renders[0].2.rays, &renders[1].2.rays);
        assert_eq!(4 * r1.camera, r2.camera);
        assert!(r1.total() < r2.total());
    }
}
