//! A furnace test: the camera inside a closed box whose walls all glow with radiance 1 and
//! reflect a share `a` of the light they receive (Lambertian, albedo `a`).
//!
//! Wherever a path goes it meets a wall, and every wall sends the same radiance `L` in every
//! direction, so `L = 1 + a · L`: `L = 1 / (1 - a)`, 2 at `a = 0.5` and 5 at `a = 0.8`, whatever
//! the box's shape. A path of at most `D` segments meets `D` walls and brings back
//! `1 + a + ... + a^(D-1) = (1 - a^D) / (1 - a)`.
//!
//! Without Russian roulette every path brings back exactly that, so every pixel must equal it.
//! With Russian roulette the paths' lengths are random and the tests compare the per-pixel
//! means with `1 / (1 - a)` by a t-test at level `ALPHA` = 0.01 (32 x 32 pixels, 16 samples a
//! pixel: 1,024 independent estimates a test).

#[path = "../../05-kajiya-path-tracing/tests/common/mod.rs"]
mod common;

use common::{ALPHA, Summary, render};
use glam::Vec3;
use step06_pure_path_tracing::{KajiyaSettings, PurePathTracer};
use trax_sim::scene::{Material, PointLight, Scene, SceneTriangle, View};

const SIZE: u32 = 32;
const SAMPLES: u32 = 16;

/// The cube [-1, 1]³ with its faces turned inward (their normals point to the centre), every
/// face glowing with radiance 1 and reflecting `albedo`; the camera at the centre.
fn glowing_box(albedo: f32) -> Scene {
    let c = |x: f32, y: f32, z: f32| Vec3::new(x, y, z);
    let mut triangles = Vec::new();
    for axis in 0..3 {
        for sign in [-1.0f32, 1.0] {
            // corners of the face at coordinate `sign` on `axis`, around it in some order
            let corner = |u: f32, v: f32| {
                let mut p = [0.0; 3];
                p[axis] = sign;
                p[(axis + 1) % 3] = u;
                p[(axis + 2) % 3] = v;
                c(p[0], p[1], p[2])
            };
            let mut quad =
                SceneTriangle::quad(corner(-1.0, -1.0), corner(1.0, -1.0), corner(1.0, 1.0), corner(-1.0, 1.0), 0);
            // turn the face inward: its normal must point to the centre, against `sign`
            if quad[0].geometric_normal()[axis] * sign > 0.0 {
                for t in &mut quad {
                    t.p.swap(1, 2);
                }
            }
            triangles.extend(quad);
        }
    }
    for t in &triangles {
        let centre = (t.p[0] + t.p[1] + t.p[2]) / 3.0;
        assert!(t.geometric_normal().dot(-centre) > 0.0, "a wall faces out of the box");
    }
    let material = Material { kd: Vec3::splat(albedo), emission: Vec3::ONE, ..Material::default_grey() };
    Scene::in_memory(
        triangles,
        vec![material],
        View::pinhole(Vec3::ZERO, Vec3::new(0.3, 0.2, 1.0), Vec3::Y, 1.0),
        PointLight { position: Vec3::ZERO, intensity: Vec3::ZERO },
    )
}

fn pixel_means(albedo: f32, depth: u32, settings: KajiyaSettings, seed: u64) -> (Vec<Vec3>, Summary) {
    let (fb, stats) = render(&glowing_box(albedo), SIZE, SAMPLES, depth, &PurePathTracer { settings }, seed);
    assert_eq!(stats.rays.shadow, 0, "pure path tracing traced shadow rays");
    assert!(fb.iter().all(|c| c.x == c.y && c.y == c.z), "a grey scene rendered in colour");
    let s = Summary::of(fb.iter().map(|c| c.x as f64));
    (fb, s)
}

const NO_ROULETTE: KajiyaSettings = KajiyaSettings { min_attenuation: None, roulette_from: None, gi_rays: 1 };

#[test]
fn without_roulette_every_pixel_is_the_series() {
    for (albedo, depth) in [(0.5f32, 1), (0.5, 2), (0.5, 8), (0.8, 8)] {
        let a = albedo as f64;
        let expected = (1.0 - a.powi(depth as i32)) / (1.0 - a);
        let (fb, s) = pixel_means(albedo, depth, NO_ROULETTE, 1);
        let worst = fb.iter().map(|c| (c.x as f64 - expected).abs()).fold(0.0, f64::max);
        println!(
            "albedo {albedo}, depth {depth}: every pixel {expected:.6}; mean {:.6}, worst error {worst:.1e}",
            s.mean
        );
        assert!(worst < 1e-5 * expected, "albedo {albedo}, depth {depth}: a pixel is {worst} off {expected}");
    }
}

#[test]
fn with_roulette_the_box_glows_with_one_over_one_minus_albedo() {
    // 256 segments: the series misses a^256 of the light (1e-25 at a = 0.8): nothing
    for (albedo, seed) in [(0.5f32, 21), (0.8, 22)] {
        let expected = 1.0 / (1.0 - albedo as f64);
        let settings = KajiyaSettings { roulette_from: Some(2), ..NO_ROULETTE };
        let (_, s) = pixel_means(albedo, 256, settings, seed);
        let t = (s.mean - expected) / s.se();
        let critical = common::t_quantile(s.n - 1.0);
        println!(
            "albedo {albedo}: mean {:.4} ± {:.4} (sd of a pixel {:.3}), expected {expected}; t = {t:.2}, critical {critical:.2} at alpha = {ALPHA}",
            s.mean,
            s.se(),
            s.variance.sqrt()
        );
        assert!(t.abs() < critical, "albedo {albedo}: mean {} against {expected} (t = {t})", s.mean);
        // the roulette's noise is real: a test with no spread would prove nothing
        assert!(s.variance > 1e-3);
    }
}

#[test]
fn the_path_statistics_count_every_path_and_segment() {
    // Without roulette every path has exactly `depth` segments and meets the glowing walls at
    // each of them; no path leaves the box.
    let depth = 5;
    let (_, stats) = render(&glowing_box(0.5), SIZE, SAMPLES, depth, &PurePathTracer { settings: NO_ROULETTE }, 3);
    use step06_pure_path_tracing::PathCounters as C;
    let k = &stats.kernel.0;
    let paths = (SIZE * SIZE * SAMPLES) as u64;
    assert_eq!(k[C::PATHS], paths);
    assert_eq!(k[C::REACHED_EMITTER], paths);
    assert_eq!(k[C::ESCAPED], 0);
    assert_eq!(k[C::SEGMENTS], depth as u64 * paths);
    // the energy found at segment s is 0.5^(s-1) per path: halves from one segment to the next
    let energy = &k[C::ENERGY..C::ENERGY + depth as usize];
    for s in 1..depth as usize {
        let ratio = energy[s] as f64 / energy[s - 1] as f64;
        assert!((ratio - 0.5).abs() < 1e-4, "segment {}: energy ratio {ratio}", s + 1);
    }
    assert!(k[C::ENERGY + depth as usize..].iter().all(|&e| e == 0));
    let report = C::report(&stats);
    assert!(report.contains("reached an emitter  16384  (100.00 %)"), "{report}");
    assert!(report.contains("mean path length    5.000 segments"), "{report}");
}
