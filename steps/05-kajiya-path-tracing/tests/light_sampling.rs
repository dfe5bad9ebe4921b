//! The pieces of the direct light estimate and of path termination, one at a time: the uniform
//! point on a triangle, the choice of a light, the choice of an emitter by area, one-sided
//! emission, and the termination rules.

mod common;

use common::{ALPHA, render};
use glam::Vec3;
use statrs::distribution::{ContinuousCDF, Normal};
use step05_kajiya_path_tracing::{
    KajiyaSettings, LightChoice, Termination, choose_light, emitted, pick_emitter, sample_triangle, termination,
    triangle_area, triangle_pdf,
};
use trax_sim::chi2::chi_square_test;
use trax_sim::prelude::*;
use trax_sim::rng::TraxRng;
use trax_sim::scene::{Material, PointLight, Scene, SceneTriangle, View};

const SEED: u64 = 0x5EED_0005;

/// The two-sided critical value of the standard normal at level `ALPHA`.
fn z() -> f64 {
    Normal::new(0.0, 1.0).unwrap().inverse_cdf(1.0 - ALPHA / 2.0)
}

#[test]
fn triangle_points_are_uniform() {
    // A million points in the reference triangle b1, b2 >= 0, b1 + b2 <= 1, binned in a K x K
    // grid of the unit square. The triangle covers cells with i + j <= K - 2 whole, cuts the
    // cells with i + j = K - 1 exactly in half along their diagonal, and misses the rest; its
    // density is 2 (area 1/2), so a whole cell expects N · 2 / K² points.
    const N: usize = 1_000_000;
    const K: usize = 20;
    let mut rng = TraxRng::for_pixel(SEED, 0);
    let mut observed = vec![0.0; K * K];
    for _ in 0..N {
        let (b1, b2) = sample_triangle(rng.next_f32(), rng.next_f32());
        assert!(b1 >= 0.0 && b2 >= 0.0 && b1 + b2 <= 1.0, "({b1}, {b2}) is outside the triangle");
        let cell = |b: f32| ((b * K as f32) as usize).min(K - 1);
        observed[cell(b1) * K + cell(b2)] += 1.0;
    }
    let whole = N as f64 * 2.0 / (K * K) as f64;
    let expected: Vec<f64> = (0..K * K)
        .map(|c| match (c / K + c % K).cmp(&(K - 1)) {
            std::cmp::Ordering::Less => whole,
            std::cmp::Ordering::Equal => whole / 2.0,
            std::cmp::Ordering::Greater => 0.0,
        })
        .collect();
    let r = chi_square_test(&observed, &expected, ALPHA);
    println!("uniform point on a triangle: {r}");
    assert!(r.passed(), "{r}");
}

#[test]
fn the_triangle_pdf_is_one_over_the_area() {
    let (p0, p1, p2) = (Vec3::new(1.0, 1.0, 1.0), Vec3::new(3.0, 1.0, 1.0), Vec3::new(1.0, 1.0, 4.0));
    assert_eq!(triangle_area(p0, p1, p2), 3.0);
    assert!((triangle_pdf(p0, p1, p2) - 1.0 / 3.0).abs() < 1e-7);
    // the same for any winding and in any plane
    let (q0, q1, q2) = (Vec3::ZERO, Vec3::new(0.0, 2.0, 2.0), Vec3::new(1.0, 0.0, 0.0));
    assert!((triangle_pdf(q0, q2, q1) * 2f32.sqrt() - 1.0).abs() < 1e-6);
}

#[test]
fn lights_emit_from_their_front_only() {
    let (ke, n) = (Vec3::new(17.0, 12.0, 4.0), Vec3::NEG_Y);
    // a ray going up meets a light facing down from the front
    assert_eq!(emitted(ke, n, Vec3::new(0.1, 1.0, 0.2).normalize()), ke);
    assert_eq!(emitted(ke, n, Vec3::new(0.1, -1.0, 0.2).normalize()), Vec3::ZERO);
    assert_eq!(emitted(ke, n, Vec3::X), Vec3::ZERO);
}

#[test]
fn the_light_choice_divides_by_the_right_probability() {
    assert_eq!(choose_light(false, false, 0.3), LightChoice::Nothing);
    for u in [0.0, 0.49, 0.5, 0.99] {
        assert_eq!(choose_light(true, false, u), LightChoice::Point { probability: 1.0 });
        assert_eq!(choose_light(false, true, u), LightChoice::Area { probability: 1.0 });
    }
    // both: each with probability 1/2, over an even grid of u
    let n = 1000;
    let points = (0..n)
        .filter(|k| match choose_light(true, true, (*k as f32 + 0.5) / n as f32) {
            LightChoice::Point { probability } => {
                assert_eq!(probability, 0.5);
                true
            }
            LightChoice::Area { probability } => {
                assert_eq!(probability, 0.5);
                false
            }
            LightChoice::Nothing => panic!("no light chosen"),
        })
        .count();
    assert_eq!(points, n / 2);
}

/// Three emissive right triangles of areas 1, 2 and 5 (legs 1 x 2, 2 x 2, 2 x 5) under a
/// ceiling that does not emit.
fn emitters_scene() -> Scene {
    let tri = |x: f32, a: f32, b: f32| {
        SceneTriangle::new([Vec3::new(x, 1.0, 0.0), Vec3::new(x + a, 1.0, 0.0), Vec3::new(x, 1.0, b)], 1)
    };
    let mut triangles = SceneTriangle::quad(
        Vec3::new(-10.0, 2.0, -10.0),
        Vec3::new(10.0, 2.0, -10.0),
        Vec3::new(10.0, 2.0, 10.0),
        Vec3::new(-10.0, 2.0, 10.0),
        0,
    )
    .to_vec();
    triangles.extend([tri(0.0, 1.0, 2.0), tri(3.0, 2.0, 2.0), tri(-6.0, 2.0, 5.0)]);
    let light = Material { kd: Vec3::ZERO, emission: Vec3::ONE, name: "light".into(), ..Material::default_grey() };
    Scene::in_memory(
        triangles,
        vec![Material::default_grey(), light],
        View::pinhole(Vec3::ZERO, Vec3::Y, Vec3::Z, 1.0),
        PointLight { position: Vec3::ZERO, intensity: Vec3::ZERO },
    )
}

#[test]
fn emitters_are_picked_in_proportion_to_their_area() {
    // Every pixel picks 64 emitters with pick_emitter and counts how often it got the triangle
    // of each area (read back from the chosen triangle's vertices, so the test does not depend
    // on the order of the list): 64 x 64 x 64 = 262,144 picks.
    const PICKS: u32 = 64;
    let kernel = |ctx: &mut ThreadContext, px: Pixel| {
        let (list, count) = ctx.emitters();
        assert_eq!(count, 3);
        assert_eq!(ctx.loadf(list, 2 * (count - 1) + 1), 8.0, "total area");
        let mut counts = Vec3::ZERO;
        for _ in 0..PICKS {
            let u = ctx.trax_rand();
            let k = pick_emitter(ctx, list, count, u);
            assert!((0..count).contains(&k));
            let tri = ctx.loadi(list, 2 * k);
            let area = triangle_area(ctx.load_vec3(tri, 0), ctx.load_vec3(tri, 3), ctx.load_vec3(tri, 6));
            match area as u32 {
                1 => counts.x += 1.0,
                2 => counts.y += 1.0,
                5 => counts.z += 1.0,
                _ => panic!("an emitter of area {area}"),
            }
        }
        ctx.image().set(px.i, px.j, counts);
    };
    let (fb, _) = render(&emitters_scene(), 64, 1, 1, &kernel, SEED);
    let total: Vec3 = fb.iter().sum();
    let n = total.element_sum() as f64;
    let observed = [total.x as f64, total.y as f64, total.z as f64];
    let expected = [n / 8.0, 2.0 * n / 8.0, 5.0 * n / 8.0];
    let r = chi_square_test(&observed, &expected, ALPHA);
    println!("emitters of areas 1, 2, 5 picked {observed:?} times: {r}");
    assert!(r.passed(), "{r}");

    // The ends of [0, 1): u = 0 takes the first entry, the largest u below 1 the last.
    let ends = |ctx: &mut ThreadContext, px: Pixel| {
        let (list, count) = ctx.emitters();
        let first = pick_emitter(ctx, list, count, 0.0);
        let last = pick_emitter(ctx, list, count, 1.0f32.next_down());
        ctx.image().set(px.i, px.j, Vec3::new(first as f32, last as f32, 0.0));
    };
    let (fb, _) = render(&emitters_scene(), 1, 1, 1, &ends, 0);
    assert_eq!(fb[0], Vec3::new(0.0, 2.0, 0.0));
}

/// A uniform source that counts its draws.
struct Counting(TraxRng, u32);

impl Uniform for Counting {
    fn uniform(&mut self) -> f32 {
        self.1 += 1;
        self.0.next_f32()
    }
}

#[test]
fn the_termination_rules() {
    let mut rng = Counting(TraxRng::for_pixel(SEED, 1), 0);
    let plain = KajiyaSettings { min_attenuation: None, roulette_from: None, gi_rays: 1 };
    // a black attenuation ends every path, whatever the settings
    assert_eq!(termination(&plain, Vec3::ZERO, 1, &mut rng), Termination::Absorbed);
    // minimum attenuation: the largest channel counts
    let min = KajiyaSettings { min_attenuation: Some(0.2), ..plain };
    assert_eq!(termination(&min, Vec3::new(0.1, 0.15, 0.05), 1, &mut rng), Termination::MinAttenuation);
    assert_eq!(termination(&min, Vec3::new(0.1, 0.25, 0.0), 1, &mut rng), Termination::Continue { survival: 1.0 });
    // no roulette before `roulette_from` segments, nor when the attenuation is 1 or more
    let roulette = KajiyaSettings { roulette_from: Some(3), ..plain };
    let dim = Vec3::new(0.3, 0.1, 0.2);
    assert_eq!(termination(&roulette, dim, 2, &mut rng), Termination::Continue { survival: 1.0 });
    assert_eq!(termination(&roulette, Vec3::new(1.2, 0.1, 0.1), 3, &mut rng), Termination::Continue { survival: 1.0 });
    assert_eq!(rng.1, 0, "a uniform number was drawn where no roulette is played");

    // Roulette from segment 3 on: survival with probability 0.3, the survivor weighted by 1/0.3,
    // so that the expected weight is 1. The count of survivors is binomial: it must lie within
    // the normal approximation's margin at level ALPHA.
    const N: u32 = 100_000;
    let mut survived = 0u32;
    for segments in [3, 10] {
        for _ in 0..N {
            match termination(&roulette, dim, segments, &mut rng) {
                Termination::Continue { survival } => {
                    assert_eq!(survival, 0.3);
                    survived += 1;
                }
                Termination::Roulette => {}
                other => panic!("{other:?}"),
            }
        }
    }
    let (n, q) = (2.0 * N as f64, 0.3);
    let margin = z() * (n * q * (1.0 - q)).sqrt();
    println!("roulette with q = 0.3: {survived} of {n} survived, expected {} ± {margin:.0}", n * q);
    assert!((survived as f64 - n * q).abs() < margin);
    assert_eq!(rng.1, 2 * N, "one uniform number a roulette");
}
