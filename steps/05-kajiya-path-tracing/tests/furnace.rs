//! A furnace test: a closed grey sphere lit by a point light at its centre, seen from the
//! centre. Every bounce adds a known share of light, so the image's mean at each maximum depth
//! is known in closed form.
//!
//! On a true sphere of radius 1 with `kd = 0.5` and a light of intensity π at the centre, the
//! direct light everywhere is `kd / π · I · cos θ / d² = 0.5` (cos θ = 1, d = 1). After that the
//! sphere is evenly lit, so each further reflection passes on exactly `kd` of what reaches it:
//! the paths with `k` reflections bring `0.5^k`, and a maximum depth of `d` segments allows
//! `d - 1` reflections:
//!
//! ```text
//! L(d) = 0.5 + 0.25 + ... + 0.5^(d-1) = 1 - 0.5^(d-1)      (0.5, 0.75, 0.9375, ... → 1)
//! ```
//!
//! The mesh is a UV sphere of flat triangles whose vertices lie on the unit sphere, so a facet's
//! plane lies a distance `h <= 1` from the centre. On a facet the direct light is
//! `0.5 · h / d³` (cos θ = h / d), and `h <= d <= r_max` bounds it between `0.5 h_min / r_max³`
//! and `0.5 / h_min²`, `h_min` being the smallest facet distance (computed from the mesh, after
//! the kernel's shading points are lifted 1e-4 off the surface, toward the centre). The path's
//! attenuation is exactly `0.5^k` whatever the geometry, and the point light is the only light,
//! so every sample, and with it the mean, lies in `[L(d) · lo, L(d) · hi]` with
//! `lo = (h_min - 1e-4) / r_max³` and `hi = 1 / (h_min - 1e-4)²`: a tolerance of -0.07 % to
//! +0.14 % for this mesh. The tests accept a mean within the Student-t margin (level `ALPHA`) of
//! that interval.

mod common;

use std::f64::consts::{PI, TAU};

use common::{ALPHA, Summary, render, welch};
use glam::{DVec3, Vec3};
use step05_kajiya_path_tracing::{Kajiya, KajiyaSettings};
use trax_sim::scene::{Material, PointLight, Scene, SceneTriangle, View};

/// Rings (in latitude) and segments (in longitude) of the UV sphere: 16,384 triangles, the
/// largest reaching about 2° from its centre.
const RINGS: usize = 64;
const SEGMENTS: usize = 128;
/// Image side and samples a pixel: 32 x 32 pixels, 8 samples each, 8,192 paths a render (the
/// renders with Russian roulette, far noisier, take 64). The per-pixel means are the independent
/// estimates of the t-tests.
const SIZE: u32 = 32;
const SAMPLES: u32 = 8;
const KD: f32 = 0.5;
/// How far the kernel lifts a shading point off the surface: `--epsilon` (1e-4) times the size
/// of the coordinates, which is 1 here (step 01's `offset_point`).
const OFFSET: f64 = 1e-4;
/// Rounding of the f32 arithmetic, relative: far below the tessellation's share.
const ROUNDING: f64 = 1e-5;

/// The sphere and the bounds of its geometry.
struct Sphere {
    scene: Scene,
    /// The smallest distance from the centre to a facet's plane.
    h_min: f64,
    /// The largest distance from the centre to a vertex.
    r_max: f64,
}

impl Sphere {
    fn new() -> Sphere {
        // The same (ring, segment) always gives the same vertex, bit for bit, so neighbouring
        // triangles share their edges exactly and the mesh is closed.
        let vertex = |i: usize, j: usize| -> Vec3 {
            match i {
                0 => Vec3::Z,
                RINGS => Vec3::NEG_Z,
                _ => {
                    let (theta, phi) = (PI * i as f64 / RINGS as f64, TAU * (j % SEGMENTS) as f64 / SEGMENTS as f64);
                    DVec3::new(theta.sin() * phi.cos(), theta.sin() * phi.sin(), theta.cos()).as_vec3()
                }
            }
        };
        let mut triangles = Vec::new();
        for i in 0..RINGS {
            for j in 0..SEGMENTS {
                let (a, b, c, d) = (vertex(i, j), vertex(i + 1, j), vertex(i + 1, j + 1), vertex(i, j + 1));
                if i == 0 {
                    triangles.push(SceneTriangle::new([a, b, c], 0));
                } else if i == RINGS - 1 {
                    triangles.push(SceneTriangle::new([a, b, d], 0));
                } else {
                    triangles.extend(SceneTriangle::quad(a, b, c, d, 0));
                }
            }
        }
        let (mut h_min, mut r_max) = (f64::INFINITY, 0.0f64);
        for t in &triangles {
            let [p0, p1, p2] = t.p.map(|p| p.as_dvec3());
            let n = (p1 - p0).cross(p2 - p0).normalize();
            h_min = h_min.min(n.dot(p0).abs());
            r_max = r_max.max(p0.length()).max(p1.length()).max(p2.length());
        }
        let material = Material { kd: Vec3::splat(KD), ..Material::default_grey() };
        let scene = Scene::in_memory(
            triangles,
            vec![material],
            View::pinhole(Vec3::ZERO, Vec3::Z, Vec3::Y, 1.0),
            PointLight { position: Vec3::ZERO, intensity: Vec3::splat(std::f32::consts::PI) },
        );
        Sphere { scene, h_min, r_max }
    }

    /// The interval every sample of a path tracer that stops after `reflections` reflections
    /// lies in, on this mesh: `Σ_{k=1}^{reflections} 0.5^k` times the facets' bounds.
    fn bounds(&self, reflections: u32) -> (f64, f64) {
        let series: f64 = (1..=reflections).map(|k| 0.5f64.powi(k as i32)).sum();
        let h = self.h_min - OFFSET;
        (series * h / self.r_max.powi(3) * (1.0 - ROUNDING), series / (h * h) * (1.0 + ROUNDING))
    }

    /// The per-pixel means (red channel; the sphere is grey) of a render at `depth` segments.
    fn render(&self, depth: u32, samples: u32, settings: KajiyaSettings, seed: u64) -> Summary {
        let (fb, _) = render(&self.scene, SIZE, samples, depth, &Kajiya { settings }, seed);
        assert!(fb.iter().all(|c| c.x == c.y && c.y == c.z), "a grey scene rendered in colour");
        Summary::of(fb.iter().map(|c| c.x as f64))
    }
}

const NO_ROULETTE: KajiyaSettings = KajiyaSettings { min_attenuation: None, roulette_from: None, gi_rays: 1 };

/// `1 - 0.5^(depth - 1)`: the true sphere's radiance with paths of at most `depth` segments.
fn series(depth: u32) -> f64 {
    1.0 - 0.5f64.powi(depth as i32 - 1)
}

#[test]
fn every_bounce_adds_half_of_the_light_before_it() {
    let sphere = Sphere::new();
    let (lo1, hi1) = sphere.bounds(1);
    println!(
        "UV sphere {RINGS} x {SEGMENTS}: h_min = {:.6}, r_max = {:.8}; samples lie within [{:.5}, {:.5}] of the series",
        sphere.h_min,
        sphere.r_max,
        lo1 / 0.5,
        hi1 / 0.5
    );
    let mut previous = 0.0;
    for (k, depth) in [2, 3, 5, 16].into_iter().enumerate() {
        let s = sphere.render(depth, SAMPLES, NO_ROULETTE, 100 + k as u64);
        let (lo, hi) = sphere.bounds(depth - 1);
        let m = s.margin();
        println!(
            "depth {depth:2}: mean {:.6} ± {:.1e} (t margin at alpha = {ALPHA}), series {:.6}, mesh bounds [{lo:.6}, {hi:.6}]",
            s.mean,
            m,
            series(depth)
        );
        assert!(lo - m <= s.mean && s.mean <= hi + m, "depth {depth}: mean {} outside [{lo}, {hi}] ± {m}", s.mean);
        assert!(s.mean > previous, "depth {depth} is not brighter than the depth before");
        previous = s.mean;
    }
    // Sixteen segments leave out 0.5^15 of the light: the image has converged to 1.
    assert!((previous - 1.0).abs() < 2e-3, "depth 16: {previous}, expected about 1");
}

#[test]
fn russian_roulette_leaves_the_mean_alone() {
    // Roulette from segment 2 on (long before the default 5, so that it decides most of the
    // paths' fates): every bounce survives with probability 0.5 and is then weighted by 2.
    let sphere = Sphere::new();
    let depth = 8;
    let exact = sphere.render(depth, SAMPLES, NO_ROULETTE, 7);
    let roulette_settings = KajiyaSettings { roulette_from: Some(2), ..NO_ROULETTE };
    let roulette = sphere.render(depth, 8 * SAMPLES, roulette_settings, 8);
    let default = sphere.render(depth, 8 * SAMPLES, KajiyaSettings::DEFAULT, 9);
    for (name, s) in [("roulette from 2", roulette), ("default, roulette from 5", default)] {
        let (t, critical) = welch(&s, &exact);
        println!(
            "depth {depth}: {name}: mean {:.5} (sd of a pixel {:.4}), without roulette {:.5} (sd {:.5}); Welch t = {t:.2}, critical {critical:.2}",
            s.mean,
            s.variance.sqrt(),
            exact.mean,
            exact.variance.sqrt()
        );
        assert!(t.abs() < critical, "{name}: mean {} against {} without roulette (t = {t})", s.mean, exact.mean);
    }
    // Not for free: the roulette's noise (per pixel, with eight times the samples)
    assert!(roulette.variance > 10.0 * exact.variance);
}

#[test]
fn a_minimum_attenuation_loses_light() {
    // With a threshold of 0.2 the path stops once the attenuation is 0.5³ = 0.125: after the
    // direct light at the third vertex, whatever the maximum depth. It keeps 0.5 + 0.25 + 0.125
    // of the 1 - 0.5^7 = 0.9922 that depth 8 allows.
    let sphere = Sphere::new();
    let depth = 8;
    let settings = KajiyaSettings { min_attenuation: Some(0.2), ..NO_ROULETTE };
    let s = sphere.render(depth, SAMPLES, settings, 11);
    let (lo, hi) = sphere.bounds(3);
    let m = s.margin();
    println!(
        "depth {depth}, minimum attenuation 0.2: mean {:.5} ± {m:.1e}, expected [{lo:.5}, {hi:.5}]; without it {:.5}",
        s.mean,
        series(depth)
    );
    assert!(lo - m <= s.mean && s.mean <= hi + m, "mean {} outside [{lo}, {hi}] ± {m}", s.mean);
    assert!(s.mean < series(depth) - 0.1, "no clear loss of light: {}", s.mean);
}

#[test]
fn more_gi_rays_at_the_first_hit_average_the_indirect_light() {
    // With roulette from segment 2 on, all the noise is in the paths after the first hit (the
    // direct light there hardly varies), so four paths a first hit have a quarter of the
    // variance of one, with the same mean.
    let sphere = Sphere::new();
    let depth = 8;
    let settings = |gi_rays| KajiyaSettings { roulette_from: Some(2), gi_rays, ..NO_ROULETTE };
    let one = sphere.render(depth, SAMPLES, settings(1), 12);
    let four = sphere.render(depth, SAMPLES, settings(4), 13);
    let (t, critical) = welch(&four, &one);
    let ratio = four.variance / one.variance;
    println!(
        "depth {depth}, roulette from 2: gi_rays 1 mean {:.5}, gi_rays 4 mean {:.5} (Welch t = {t:.2}, critical {critical:.2}); variance ratio {ratio:.3}",
        one.mean, four.mean
    );
    assert!(t.abs() < critical, "gi_rays 4: mean {} against {}", four.mean, one.mean);
    assert!((0.15..0.35).contains(&ratio), "variance ratio {ratio}, expected about 1/4");
}
