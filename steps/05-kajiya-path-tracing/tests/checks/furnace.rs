//! The point-light furnace: a closed grey sphere lit by a point light at its centre, seen from
//! the centre. Every bounce adds a known share of light, so the image's mean at each maximum
//! depth is known in closed form.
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
//! The mesh is a UV sphere of flat triangles ([`super::sphere`]), so a facet's plane lies a
//! distance `h <= 1` from the centre. On a facet the direct light is `0.5 · h / d³`
//! (cos θ = h / d), and `h <= d <= r_max` bounds it between `0.5 h_min / r_max³` and
//! `0.5 / h_min²`, `h_min` being the smallest facet distance (computed from the mesh, after the
//! kernel's shading points are lifted 1e-4 off the surface, toward the centre). The path's
//! attenuation is exactly `0.5^k` whatever the geometry, and the point light is the only light,
//! so every sample, and with it the mean, lies in `[L(d) · lo, L(d) · hi]` with
//! `lo = (h_min - 1e-4) / r_max³` and `hi = 1 / (h_min - 1e-4)²`: a tolerance of -0.07 % to
//! +0.14 % for this mesh. The checks accept a mean within the t margin (at [`super::level`]) of
//! that interval.
//!
//! Renders: 32 x 32 pixels, 8 samples each (8,192 paths; 64 samples with Russian roulette, far
//! noisier). The per-pixel means are the independent estimates of the t-tests. Without roulette
//! the estimates hardly vary (a t margin of 1e-5), so the mesh's interval is the tolerance; with
//! roulette the tests detect a shift of 1.1 % (roulette from segment 2), 0.3 % (the default)
//! and 1.7 % (four paths a first hit) with probability 0.99 at [`super::level`] (printed).

use glam::Vec3;
use step05_kajiya_path_tracing::KajiyaSettings;
use trax_sim::scene::{Material, PointLight, Scene, View};
use trax_testkit::Summary;

use super::sphere::{OFFSET, UvSphere};
use super::{MakeKernel, NO_ROULETTE, assert_mean_within, grey_pixels, render};

const SIZE: u32 = 32;
const SAMPLES: u32 = 8;
const KD: f32 = 0.5;
/// Rounding of the f32 arithmetic, relative: far below the tessellation's share.
const ROUNDING: f64 = 1e-5;

/// The sphere, its light, and the bounds of its geometry.
pub struct Furnace {
    scene: Scene,
    h_min: f64,
    r_max: f64,
}

impl Furnace {
    pub fn new() -> Furnace {
        Furnace::with_sphere(UvSphere::new())
    }

    /// The same sphere with every facet wound the other way: the mesh's normals point out, and
    /// from inside, where the camera and the light are, every surface is seen from its back.
    /// The bounds are those of [`Furnace::new`]: the geometry is the same.
    pub fn facing_out() -> Furnace {
        let mut sphere = UvSphere::new();
        for t in &mut sphere.triangles {
            t.p.swap(1, 2);
        }
        Furnace::with_sphere(sphere)
    }

    fn with_sphere(sphere: UvSphere) -> Furnace {
        let material = Material { kd: Vec3::splat(KD), ..Material::default_grey() };
        let scene = Scene::in_memory(
            sphere.triangles,
            vec![material],
            View::pinhole(Vec3::ZERO, Vec3::Z, Vec3::Y, 1.0),
            PointLight { position: Vec3::ZERO, intensity: Vec3::splat(std::f32::consts::PI) },
        );
        Furnace { scene, h_min: sphere.h_min, r_max: sphere.r_max }
    }

    /// The interval every sample of a path tracer that stops after `reflections` reflections
    /// lies in, on this mesh: `Σ_{k=1}^{reflections} 0.5^k` times the facets' bounds.
    pub fn bounds(&self, reflections: u32) -> (f64, f64) {
        let series: f64 = (1..=reflections).map(|k| 0.5f64.powi(k as i32)).sum();
        let h = self.h_min - OFFSET;
        (series * h / self.r_max.powi(3) * (1.0 - ROUNDING), series / (h * h) * (1.0 + ROUNDING))
    }

    /// The per-pixel means (red channel; the sphere is grey) of a render at `depth` segments.
    fn render(&self, make: MakeKernel, depth: u32, samples: u32, settings: KajiyaSettings, seed: u64) -> Summary {
        let (fb, _) = render(&self.scene, SIZE, samples, depth, seed, &*make(settings));
        grey_pixels(&describe(depth, samples, &settings), &fb)
    }
}

fn describe(depth: u32, samples: u32, settings: &KajiyaSettings) -> String {
    format!(
        "the kernel (radiance, continue_path, direct_light_one) in a grey sphere (kd {KD}) lit by a point light at its centre, {SIZE}x{SIZE} pixels, {samples} samples, depth {depth}, {settings:?}"
    )
}

/// Without termination rules, depth 2, 3, 5 and 16 give `1 - 0.5^(depth - 1)` (within the
/// mesh's bounds), each brighter than the last. Catches: a path that goes on one bounce too far
/// or stops one short (the depth rule), an attenuation not multiplied by `kd` or multiplied
/// twice, a cosine-weighted bounce weighted by the cosine again (or by π), a missing `kd / π` in
/// the point light's term, a bounce that does not add the direct light where it lands.
pub fn each_bounce_adds_kd_of_the_light_before_it(make: MakeKernel) {
    let furnace = Furnace::new();
    let (lo1, hi1) = furnace.bounds(1);
    println!(
        "UV sphere: h_min = {:.6}, r_max = {:.8}; samples lie within [{:.5}, {:.5}] of the series",
        furnace.h_min,
        furnace.r_max,
        lo1 / 0.5,
        hi1 / 0.5
    );
    let mut previous = 0.0;
    for (k, depth) in [2, 3, 5, 16].into_iter().enumerate() {
        let s = furnace.render(make, depth, SAMPLES, NO_ROULETTE, 100 + k as u64);
        let (lo, hi) = furnace.bounds(depth - 1);
        let what = describe(depth, SAMPLES, &NO_ROULETTE);
        assert_mean_within(&what, &s, lo, hi);
        assert!(s.mean > previous, "{what}: expected a mean brighter than depth's before ({previous}), got {}", s.mean);
        previous = s.mean;
    }
}

/// Russian roulette from segment 2 on (long before the default 5, so that it decides most of
/// the paths' fates: every bounce survives with probability 0.5 and is then weighted by 2), and
/// the default settings, leave the mean at depth 8 where the series puts it. And the roulette
/// is played: its noise is ten times the noise without it. Catches: a survivor not divided by
/// its survival probability, the roulette never played, a survival probability other than the
/// one divided by.
pub fn russian_roulette_leaves_the_mean_alone(make: MakeKernel) {
    let furnace = Furnace::new();
    let depth = 8;
    let (lo, hi) = furnace.bounds(depth - 1);
    let exact = furnace.render(make, depth, SAMPLES, NO_ROULETTE, 7);
    let from_2 = KajiyaSettings { roulette_from: Some(2), ..NO_ROULETTE };
    let samples = 8 * SAMPLES;
    for (settings, seed) in [(from_2, 8), (KajiyaSettings::DEFAULT, 9)] {
        let s = furnace.render(make, depth, samples, settings, seed);
        assert_mean_within(&describe(depth, samples, &settings), &s, lo, hi);
        if settings == from_2 {
            // Not for free: the roulette's noise (per pixel, with eight times the samples).
            assert!(
                s.variance > 10.0 * exact.variance,
                "{}: expected the roulette's noise, a pixel variance over 10 times {:.3e} (the variance without roulette), got {:.3e}",
                describe(depth, samples, &settings),
                exact.variance,
                s.variance
            );
        }
    }
}

/// The furnace with its facets facing out ([`Furnace::facing_out`]), seen from inside: every
/// vertex of every path is on the back of a triangle. A Lambertian surface reflects alike on
/// both sides, so without termination rules depth 3 gives `0.5 + 0.25` of the series, within the
/// mesh's bounds, as the sphere facing in does. Render: 32 x 32 pixels, 8 samples (8,192
/// paths); without roulette the estimates hardly vary, so the mesh's interval (-0.07 % to
/// +0.14 %) is the tolerance, widened by the t margin at [`super::level`]. Catches: the bounce
/// drawn around the mesh's normal as it is (`Hit::normal` is not turned toward the ray), whose
/// directions leave the sphere through its wall, so the mean stays at the direct light's 0.5;
/// the bounce's origin lifted to the wall's outside.
pub fn a_sphere_seen_from_behind_reflects_as_from_the_front(make: MakeKernel) {
    let furnace = Furnace::facing_out();
    let depth = 3;
    let s = furnace.render(make, depth, SAMPLES, NO_ROULETTE, 14);
    let (lo, hi) = furnace.bounds(depth - 1);
    let what = format!("{}, every facet facing out (seen from behind)", describe(depth, SAMPLES, &NO_ROULETTE));
    assert_mean_within(&what, &s, lo, hi);
}

/// A minimum attenuation of 0.2 stops the path once its attenuation is 0.5³ = 0.125, after the
/// direct light at the third vertex, whatever the maximum depth: it keeps 0.5 + 0.25 + 0.125 of
/// the 1 - 0.5^7 = 0.9922 that depth 8 allows. Catches: the threshold ignored, compared with the
/// wrong channel or after the wrong vertex.
pub fn a_minimum_attenuation_loses_light(make: MakeKernel) {
    let furnace = Furnace::new();
    let depth = 8;
    let settings = KajiyaSettings { min_attenuation: Some(0.2), ..NO_ROULETTE };
    let s = furnace.render(make, depth, SAMPLES, settings, 11);
    let (lo, hi) = furnace.bounds(3);
    assert_mean_within(&describe(depth, SAMPLES, &settings), &s, lo, hi);
}

/// Four paths from each first hit (slide 32's option 1), with roulette from segment 2 on, give
/// the series' mean at depth 8; and with all the noise in the paths after the first hit (the
/// direct light there hardly varies), four paths a first hit have about a quarter of the
/// variance of one. Catches: the `gi_rays` paths summed instead of averaged, only one of them
/// continued, or all continued from the same direction.
pub fn gi_rays_average_the_indirect_light(make: MakeKernel) {
    let furnace = Furnace::new();
    let depth = 8;
    let (lo, hi) = furnace.bounds(depth - 1);
    let settings = |gi_rays| KajiyaSettings { roulette_from: Some(2), gi_rays, ..NO_ROULETTE };
    let one = furnace.render(make, depth, SAMPLES, settings(1), 12);
    let four = furnace.render(make, depth, SAMPLES, settings(4), 13);
    let what = describe(depth, SAMPLES, &settings(4));
    assert_mean_within(&what, &four, lo, hi);
    let ratio = four.variance / one.variance;
    println!("{what}: pixel variance {:.3e}, with gi_rays 1 {:.3e}: ratio {ratio:.3}", four.variance, one.variance);
    assert!(
        (0.15..0.35).contains(&ratio),
        "{what}: expected about 1/4 of the pixel variance of gi_rays 1 ({:.3e}), got {:.3e} (ratio {ratio:.3})",
        one.variance,
        four.variance
    );
}
