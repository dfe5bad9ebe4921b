//! Step 01: where the samples land.
//!
//! Samples are gathered by running small kernels on a scene with one triangle (the scene does
//! not matter: only the sample positions are looked at).

use std::sync::Mutex;

use glam::Vec3;
use step01_pixel_sampling::{jittered_sample, keep_in_pixel, pixel_centre, pixel_offset, random_sample};
use trax_sim::chi2::chi_square_test;
use trax_sim::layout::Settings;
use trax_sim::machine::Machine;
use trax_sim::prelude::*;
use trax_sim::scene::{Material, PointLight, Scene, SceneTriangle, View};

fn machine(width: u32, height: u32) -> Machine {
    let scene = Scene::in_memory(
        vec![SceneTriangle::new(
            [Vec3::new(-1.0, -1.0, -2.0), Vec3::new(1.0, -1.0, -2.0), Vec3::new(0.0, 1.0, -2.0)],
            0,
        )],
        vec![Material::default_grey()],
        View::pinhole(Vec3::ZERO, Vec3::NEG_Z, Vec3::Y, 1.0),
        PointLight::trax_default(),
    );
    Machine::load(&scene, &Settings { width, height, ..Settings::default() }).unwrap()
}

/// Every sample of every pixel: `samples[p][k]` is pixel p's k-th sample (x, y).
fn gather(
    width: u32,
    height: u32,
    seed: u64,
    per_pixel: u32,
    sample: impl Fn(&mut ThreadContext, Pixel, u32) -> (f32, f32) + Sync,
) -> Vec<Vec<(f32, f32)>> {
    let m = machine(width, height);
    let out = Mutex::new(vec![Vec::new(); (width * height) as usize]);
    let kernel = |ctx: &mut ThreadContext, px: Pixel| {
        let s: Vec<(f32, f32)> = (0..per_pixel).map(|k| sample(ctx, px, k)).collect();
        out.lock().unwrap()[(px.i * width + px.j) as usize] = s;
    };
    run(&m, &kernel, &RunOptions { seed, threads: None }, None).unwrap();
    out.into_inner().unwrap()
}

/// Pixel `c` of `n` spans [2c/n - 1, 2(c+1)/n - 1) on the image plane.
fn bounds(c: u32, n: u32) -> (f64, f64) {
    (2.0 * c as f64 / n as f64 - 1.0, 2.0 * (c + 1) as f64 / n as f64 - 1.0)
}

/// A sample's position inside its pixel, each coordinate in [0, 1).
fn sub_pixel(s: (f32, f32), px: Pixel, w: u32, h: u32) -> (f64, f64) {
    let (x0, x1) = bounds(px.j, w);
    let (y0, y1) = bounds(px.i, h);
    ((s.0 as f64 - x0) / (x1 - x0), (s.1 as f64 - y0) / (y1 - y0))
}

#[test]
fn pixel_centres_follow_the_lecture() {
    // the 2x2 example: centres at ±0.5
    assert_eq!(pixel_centre(0, 0, 2, 2), (-0.5, -0.5));
    assert_eq!(pixel_centre(0, 1, 2, 2), (0.5, -0.5));
    assert_eq!(pixel_centre(1, 0, 2, 2), (-0.5, 0.5));
    assert_eq!(pixel_centre(1, 1, 2, 2), (0.5, 0.5));
    // a wide image: x and y use their own sizes
    assert_eq!(pixel_centre(0, 0, 4, 2), (-0.75, -0.5));
    assert_eq!(pixel_offset(0.0, 0.5, 0.25, 0.5), (-0.25, 0.0));
    assert_eq!(pixel_offset(0.75, 0.25, 0.25, 0.5), (0.125, -0.25));
}

#[test]
fn every_sample_lies_inside_its_pixel() {
    // odd sizes make 1/W and the centres inexact in f32: where rounding can bite
    for (w, h) in [(7u32, 5u32), (640, 3), (3, 1000)] {
        for (name, samples) in [
            ("random", gather(w, h, 1, 16, |ctx, px, _| random_sample(ctx, px))),
            ("jittered", gather(w, h, 1, 16, |ctx, px, k| jittered_sample(ctx, px, k, 4))),
        ] {
            for (p, s) in samples.iter().enumerate() {
                let px = Pixel { i: p as u32 / w, j: p as u32 % w };
                let ((x0, x1), (y0, y1)) = (bounds(px.j, w), bounds(px.i, h));
                for &(x, y) in s {
                    assert!((x0..x1).contains(&(x as f64)), "{name} {w}x{h} pixel {px:?}: x = {x} not in [{x0}, {x1})");
                    assert!((y0..y1).contains(&(y as f64)), "{name} {w}x{h} pixel {px:?}: y = {y} not in [{y0}, {y1})");
                }
            }
        }
    }
}

#[test]
fn the_far_edge_is_never_reached() {
    // u just below 1 for every pixel of a 1001-wide image: the f32 sum can round onto the far
    // edge, which belongs to the next pixel; keep_in_pixel moves it back inside
    let w = 1001;
    let inv = 1.0 / w as f32;
    let mut rounded_onto_edge = 0;
    for j in 0..w {
        let (x, _) = pixel_centre(0, j, w, 1);
        let (dx, _) = pixel_offset(1.0 - f32::EPSILON / 2.0, 0.5, inv, 1.0);
        let (_, x1) = bounds(j, w);
        if (x + dx) as f64 >= x1 {
            rounded_onto_edge += 1;
        }
        assert!(((keep_in_pixel(x + dx, j, w)) as f64) < x1);
    }
    // the guard is not dead code: plain f32 arithmetic does hit the edge
    assert!(rounded_onto_edge > 0, "no pixel's far edge was hit without the guard");
}

#[test]
fn same_seed_pixel_and_index_give_the_same_sample() {
    let a = gather(9, 7, 42, 8, |ctx, px, _| random_sample(ctx, px));
    let b = gather(9, 7, 42, 8, |ctx, px, _| random_sample(ctx, px));
    assert_eq!(a, b);
    let c = gather(9, 7, 43, 8, |ctx, px, _| random_sample(ctx, px));
    assert_ne!(a, c, "another seed, other samples");
    // neighbouring pixels get different sub-pixel positions
    for p in 0..a.len() - 1 {
        let (pa, pb) =
            (Pixel { i: p as u32 / 9, j: p as u32 % 9 }, Pixel { i: (p + 1) as u32 / 9, j: (p + 1) as u32 % 9 });
        let (sa, sb) = (sub_pixel(a[p][0], pa, 9, 7), sub_pixel(a[p + 1][0], pb, 9, 7));
        assert_ne!(sa, sb, "pixels {pa:?} and {pb:?} share their first sample's position");
    }
}

/// Chi-square test of pooled sub-pixel positions against the uniform density on 16x16 cells.
/// 64x64 pixels x 256 samples = 1,048,576 samples; alpha = 0.01.
fn uniform_over_the_pixel(samples: &[Vec<(f32, f32)>], w: u32, h: u32) -> trax_sim::chi2::ChiSquare {
    const CELLS: usize = 16;
    let mut observed = vec![0.0; CELLS * CELLS];
    let mut n = 0usize;
    for (p, s) in samples.iter().enumerate() {
        let px = Pixel { i: p as u32 / w, j: p as u32 % w };
        for &sample in s {
            let (u, v) = sub_pixel(sample, px, w, h);
            let (cx, cy) = (((u * CELLS as f64) as usize).min(CELLS - 1), ((v * CELLS as f64) as usize).min(CELLS - 1));
            observed[cy * CELLS + cx] += 1.0;
            n += 1;
        }
    }
    let expected = vec![n as f64 / (CELLS * CELLS) as f64; CELLS * CELLS];
    chi_square_test(&observed, &expected, 0.01)
}

#[test]
fn random_samples_are_uniform_over_the_pixel() {
    let samples = gather(64, 64, 7, 256, |ctx, px, _| random_sample(ctx, px));
    let r = uniform_over_the_pixel(&samples, 64, 64);
    assert!(r.passed(), "{r}");
}

#[test]
fn jittered_samples_are_uniform_and_fill_every_stratum_once() {
    // k = 16: 256 strata, one sample each, so the 16x16 chi-square cells are the strata
    // themselves and each holds exactly one sample per pixel
    let samples = gather(64, 64, 7, 256, |ctx, px, k| jittered_sample(ctx, px, k, 16));
    let r = uniform_over_the_pixel(&samples, 64, 64);
    assert!(r.passed(), "{r}");
    // k = 4 on a few pixels: exactly one sample in each of the 16 strata
    let few = gather(5, 5, 3, 16, |ctx, px, k| jittered_sample(ctx, px, k, 4));
    for (p, s) in few.iter().enumerate() {
        let px = Pixel { i: p as u32 / 5, j: p as u32 % 5 };
        let mut count = [0; 16];
        for &sample in s {
            let (u, v) = sub_pixel(sample, px, 5, 5);
            count[(v * 4.0) as usize * 4 + (u * 4.0) as usize] += 1;
        }
        assert_eq!(count, [1; 16], "pixel {px:?}");
    }
}

#[test]
fn a_biased_offset_fails_the_same_test() {
    // the classic mistake: forgetting the "- 0.5", so every sample lands in the pixel's far
    // half... clamped back in, the positions pile up at the edge: the test must reject it
    let samples = gather(64, 64, 7, 256, |ctx, px, _| {
        let (w, h) = (ctx.width() as u32, ctx.height() as u32);
        let (x, y) = pixel_centre(px.i, px.j, w, h);
        let u = ctx.trax_rand();
        let v = ctx.trax_rand();
        (keep_in_pixel(x + u * 2.0 / w as f32, px.j, w), keep_in_pixel(y + v * 2.0 / h as f32, px.i, h))
    });
    assert!(!uniform_over_the_pixel(&samples, 64, 64).passed());
}
