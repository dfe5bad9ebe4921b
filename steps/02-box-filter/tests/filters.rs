//! Step 02: box filtering and the splatting filters, on scenes with known answers.

use glam::Vec3;
use step02_box_filter::{BOX_SPLAT, Filter, GAUSSIAN, SplatFilter, TENT, kernel, kernel_jittered};
use trax_sim::layout::Settings;
use trax_sim::machine::Machine;
use trax_sim::prelude::*;
use trax_sim::scene::{Material, PointLight, Scene, SceneTriangle, View};

/// A strip of the plane z = -1 over x in [x0, x1], y in [-3, 3].
fn strip(x0: f32, x1: f32, material: u32) -> [SceneTriangle; 2] {
    let p = |x: f32, y: f32| Vec3::new(x, y, -1.0);
    SceneTriangle::quad(p(x0, -3.0), p(x1, -3.0), p(x1, 3.0), p(x0, 3.0), material)
}

fn emitter(name: &str, ke: Vec3) -> Material {
    Material { name: name.into(), kd: Vec3::ZERO, emission: ke, ..Material::default_grey() }
}

/// The camera at the origin looks down -z at the plane z = -1, where image-plane (x, y) is
/// world (x, y). `quads` are (x0, x1, emission) strips covering y in [-3, 3].
fn scene(quads: &[(f32, f32, Vec3)]) -> Scene {
    Scene::in_memory(
        quads.iter().enumerate().flat_map(|(k, &(a, b, _))| strip(a, b, k as u32)).collect(),
        quads.iter().map(|&(_, _, ke)| emitter("strip", ke)).collect(),
        View::pinhole(Vec3::ZERO, Vec3::NEG_Z, Vec3::Y, 1.0),
        PointLight { position: Vec3::new(0.0, 0.0, 5.0), intensity: Vec3::ONE },
    )
}

fn render(scene: &Scene, size: u32, samples: u32, k: &dyn Kernel, seed: u64) -> Vec<Vec3> {
    let mut settings = Settings { width: size, height: size, num_samples: samples, ..Settings::default() };
    settings.heap_words = k.heap_words(&settings) as u32;
    let m = Machine::load(scene, &settings).unwrap();
    run(&m, k, &RunOptions { seed, threads: None }, None).unwrap();
    m.framebuffer()
}

fn rmse(a: &[Vec3], b: &[Vec3]) -> f64 {
    let s: f64 = a.iter().zip(b).map(|(x, y)| (*x - *y).length_squared() as f64).sum();
    (s / (3 * a.len()) as f64).sqrt()
}

#[test]
fn a_constant_scene_gives_exactly_the_constant() {
    // powers of two, so sums of weighted copies are exact
    let c = Vec3::new(0.5, 0.25, 1.0);
    let s = scene(&[(-5.0, 5.0, c)]);
    let kernels: [(&str, &dyn Kernel); 4] =
        [("box", &kernel), ("box splat", &BOX_SPLAT), ("tent", &TENT), ("gaussian", &GAUSSIAN)];
    for (name, k) in kernels {
        for n in [1, 3, 7, 16] {
            let fb = render(&s, 12, n, k, 5);
            assert!(fb.iter().all(|&p| p == c), "{name} with {n} samples: {:?}", fb.iter().find(|&&p| p != c));
        }
    }
}

#[test]
fn filters_vanish_past_their_radius_and_integrate_to_one() {
    for f in [
        Filter::Box,
        Filter::Tent { radius: 1.0 },
        Filter::Tent { radius: 2.0 },
        Filter::Gaussian { radius: 1.5, sigma: 0.5 },
        Filter::Gaussian { radius: 2.0, sigma: 1.0 },
    ] {
        let r = f.radius();
        for &(dx, dy) in &[(r, 0.0), (0.0, r), (-r, 0.2), (r + 0.1, r + 0.1), (0.1, -r - 1.0)] {
            assert_eq!(f.weight(dx, dy), 0.0, "{f:?} at ({dx}, {dy})");
        }
        assert!(f.weight(0.0, 0.0) > 0.0);
        // midpoint rule on a 1000 x 1000 grid over [-r, r]²
        let n = 1000;
        let h = 2.0 * r as f64 / n as f64;
        let mut integral = 0.0;
        for a in 0..n {
            for b in 0..n {
                let (x, y) = (-r as f64 + (a as f64 + 0.5) * h, -r as f64 + (b as f64 + 0.5) * h);
                integral += f.weight(x as f32, y as f32) as f64 * h * h;
            }
        }
        assert!((integral - 1.0).abs() < 1e-3, "{f:?} integrates to {integral}");
    }
}

#[test]
fn box_splat_is_the_box_filter_bit_for_bit() {
    let s = scene(&[(-5.0, 0.1, Vec3::ONE), (0.1, 5.0, Vec3::new(0.0, 0.3, 0.0))]);
    assert_eq!(render(&s, 16, 9, &kernel, 2), render(&s, 16, 9, &BOX_SPLAT, 2));
}

#[test]
fn a_half_covered_pixel_converges_to_one_half() {
    // 8 columns: column 4 spans image x in [0, 0.25); the emitter covers x < 0.125, the rest
    // is black
    let s = scene(&[(-5.0, 0.125, Vec3::ONE), (0.125, 5.0, Vec3::ZERO)]);
    let mut errors = Vec::new();
    for n in [4u32, 64, 1024] {
        let fb = render(&s, 8, n, &kernel, 11);
        for i in 0..8 {
            for j in 0..8 {
                let v = fb[i * 8 + j].x;
                match j {
                    0..4 => assert_eq!(v, 1.0),
                    4 => {}
                    _ => assert_eq!(v, 0.0),
                }
            }
        }
        let column: Vec<f64> = (0..8).map(|i| fb[i * 8 + 4].x as f64).collect();
        let rms = (column.iter().map(|v| (v - 0.5).powi(2)).sum::<f64>() / 8.0).sqrt();
        // each pixel's value is Binomial(n, 1/2) / n: standard deviation 0.5 / sqrt(n).
        // Within 5 of them everywhere: fails by chance with probability below 1e-5.
        let sigma = 0.5 / (n as f64).sqrt();
        assert!(column.iter().all(|v| (v - 0.5).abs() < 5.0 * sigma), "n = {n}: {column:?}");
        errors.push(rms);
    }
    assert!(errors[0] > errors[1] && errors[1] > errors[2], "errors do not fall with n: {errors:?}");
}

fn cornell(size: u32, samples: u32, k: &dyn Kernel, seed: u64) -> Vec<Vec3> {
    let scene = load_scene(&ScenePaths {
        model: concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenes/cornell/cornell.obj").into(),
        ..Default::default()
    })
    .unwrap();
    render(&scene, size, samples, k, seed)
}

#[test]
fn more_samples_come_closer_to_a_high_sample_render() {
    // 24x24 Cornell box; reference 1024 samples a pixel, another seed
    let reference = cornell(24, 1024, &kernel, 99);
    let errors: Vec<f64> = [2, 16, 128].iter().map(|&n| rmse(&cornell(24, n, &kernel, 1), &reference)).collect();
    assert!(errors[0] > errors[1] && errors[1] > errors[2], "{errors:?}");
    // noise falls as 1/sqrt(n): 8x the samples, well under half the error
    assert!(errors[2] < 0.5 * errors[1], "{errors:?}");
}

#[test]
fn jittered_samples_are_less_noisy_than_independent_ones() {
    // 16 samples a pixel on the 24x24 Cornell box, against a 1024-sample reference; the
    // error is averaged over 4 seeds so one lucky seed cannot decide
    let reference = cornell(24, 1024, &kernel, 99);
    let mean_error =
        |k: &dyn Kernel| (1..=4).map(|seed| rmse(&cornell(24, 16, k, seed), &reference)).sum::<f64>() / 4.0;
    let (random, jittered) = (mean_error(&kernel), mean_error(&kernel_jittered));
    assert!(jittered < random, "jittered {jittered} vs random {random}");
}

#[test]
fn tent_and_gaussian_spill_an_edge_into_the_next_pixel() {
    // a vertical edge at x = 0, between columns 7 and 8 of 16. The box keeps it sharp. The
    // tent (radius 1) and the Gaussian (radius 1.5) let samples from across the edge reach
    // columns 7 and 8, whose centres are half a pixel away; column 6's centre is 1.5 pixels
    // away, where both weights are zero, so it stays pure
    let s = scene(&[(-5.0, 0.0, Vec3::ONE), (0.0, 5.0, Vec3::ZERO)]);
    let row = |k: &SplatFilter| -> Vec<f32> {
        let fb = render(&s, 16, 16, k, 4);
        (0..16).map(|j| fb[8 * 16 + j].x).collect()
    };
    assert_eq!(&row(&BOX_SPLAT)[6..10], &[1.0, 1.0, 0.0, 0.0]);
    for (name, k) in [("tent", &TENT), ("gaussian", &GAUSSIAN)] {
        let r = row(k);
        assert_eq!((r[6], r[9]), (1.0, 0.0), "{name}: {r:?}");
        assert!(r[7] < 1.0 && r[7] > 0.5 && r[8] > 0.0 && r[8] < 0.5, "{name}: {r:?}");
    }
}
