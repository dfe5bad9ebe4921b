//! The glowing furnace: the camera at the centre of a closed sphere whose walls all emit the
//! radiance `Le` toward the inside and reflect `kd` of the light they receive. No point light:
//! every light sample goes to the walls themselves, through the emitter list (16,384 triangles
//! of unequal area), so the checks exercise next-event estimation from area lights at every
//! vertex of a path.
//!
//! # The answer
//!
//! A point inside a closed surface whose inner side glows with `Le` everywhere receives `Le` from
//! every direction of its hemisphere, whatever the surface's shape: the irradiance is
//! `∫ Le cos θ dω = π Le`, and the direct light it reflects `kd / π · π Le = kd Le`. This holds
//! exactly on the tessellated sphere too: every direction from a point inside the closed mesh
//! meets the front of some facet. (It also holds at the kernel's shading points, lifted 1e-4 off
//! a facet toward the centre: still inside.) The path's attenuation after `k` reflections is
//! `kd^k`, exactly. With next-event estimation a path of at most `d` segments brings back the
//! camera hit's own emission and the direct light at its first `d - 1` vertices:
//!
//! ```text
//! L(d) = Le + kd Le + kd² Le + ... + kd^(d-1) Le = Le (1 - kd^d) / (1 - kd)
//! ```
//!
//! the same as pure path tracing, which finds the light by hitting the walls. So no tessellation
//! bounds are needed here (unlike the point-light furnace, where the distance to the light
//! varies from facet to facet): only the rounding of f32 arithmetic, [`ROUNDING`]. And the
//! estimates hardly vary: on a true sphere `cos θ cos θ_l / d²` is `1 / (4 r²)` for every pair
//! of points, so sampling a point by area gives the same answer wherever it lands; the flat
//! facets make it vary a little.
//!
//! A kernel that adds the emission again at every vertex brings back `kd Le + ... + kd^(d-2) Le`
//! more (+29 % at depth 3, +49 % at depth 8); one that weighs a light sample by the picked
//! triangle's area instead of the total area (forgetting the probability of the pick) brings
//! `Σ (A_k / A) E_k` instead of `Σ E_k`: a direct light some 16,000 times too small.
//!
//! The t-tests detect a shift of the mean of 0.3 % without roulette and 2 % with it, with
//! probability 0.99 at [`super::level`] (printed with each render).
//!
//! Renders: 16 x 16 pixels, 4 samples each (1,024 paths; 32 samples with Russian roulette); the
//! per-pixel means are the independent estimates of the t-tests.

use glam::Vec3;
use step05_kajiya_path_tracing::KajiyaSettings;
use trax_sim::scene::{Material, PointLight, Scene, View};
use trax_testkit::Summary;

use super::sphere::UvSphere;
use super::{MakeKernel, NO_ROULETTE, assert_mean_within, grey_pixels, render};

const SIZE: u32 = 16;
const SAMPLES: u32 = 4;
const KD: f64 = 0.5;
const LE: f64 = 1.0;
/// Rounding of the f32 arithmetic (a path's sums, the emitter list's running sums of 16,384
/// areas), relative.
pub const ROUNDING: f64 = 1e-4;

fn glowing_sphere() -> Scene {
    let sphere = UvSphere::new();
    let material =
        Material { kd: Vec3::splat(KD as f32), emission: Vec3::splat(LE as f32), ..Material::default_grey() };
    Scene::in_memory(
        sphere.triangles,
        vec![material],
        View::pinhole(Vec3::ZERO, Vec3::new(0.3, 0.2, 1.0), Vec3::Y, 1.0),
        PointLight { position: Vec3::ZERO, intensity: Vec3::ZERO },
    )
}

/// `Le (1 - kd^depth) / (1 - kd)`: what paths of at most `depth` segments bring back.
pub fn series(depth: u32) -> f64 {
    LE * (1.0 - KD.powi(depth as i32)) / (1.0 - KD)
}

fn describe(depth: u32, samples: u32, settings: &KajiyaSettings) -> String {
    format!(
        "the kernel (radiance, continue_path, direct_light_one, area_light_estimate) inside a sphere whose walls glow with Le = {LE} and reflect kd = {KD}, no point light, {SIZE}x{SIZE} pixels, {samples} samples, depth {depth}, {settings:?}"
    )
}

fn pixel_means(
    scene: &Scene,
    make: MakeKernel,
    depth: u32,
    samples: u32,
    settings: KajiyaSettings,
    seed: u64,
) -> Summary {
    let (fb, _) = render(scene, SIZE, samples, depth, seed, &*make(settings));
    grey_pixels(&describe(depth, samples, &settings), &fb)
}

/// Depth 1 shows the walls' `Le` in every pixel, exactly; depths 2, 3 and 8 give
/// `Le (1 - kd^d) / (1 - kd)` (1.5, 1.75, 1.992). Catches: emission added again at the vertices
/// after the first (with next-event estimation it is counted twice), a light sample weighted by
/// the picked triangle's area instead of the total area, a missing `kd / π` or an extra π, the
/// light's cosine `cos θ_l` left out, the emission not added at the camera's hit.
pub fn emission_counts_once_with_next_event_estimation(make: MakeKernel) {
    let scene = glowing_sphere();
    let (fb, _) = render(&scene, SIZE, SAMPLES, 1, 1, &*make(NO_ROULETTE));
    let what = describe(1, SAMPLES, &NO_ROULETTE);
    if let Some(c) = fb.iter().find(|c| (c.as_dvec3() - LE).abs().max_element() > ROUNDING * LE) {
        panic!("{what}: expected every pixel to show the walls' Le = {LE}, got {c}");
    }
    for (depth, seed) in [(2, 2), (3, 3), (8, 4)] {
        let s = pixel_means(&scene, make, depth, SAMPLES, NO_ROULETTE, seed);
        let expected = series(depth);
        assert_mean_within(
            &describe(depth, SAMPLES, &NO_ROULETTE),
            &s,
            expected * (1.0 - ROUNDING),
            expected * (1.0 + ROUNDING),
        );
    }
}

/// Russian roulette from segment 2 on, with paths of up to 64 segments: the mean stays
/// `Le (1 - kd^64) / (1 - kd)` = 2, with emission and next-event estimation together. Catches:
/// a survivor not divided by its survival probability, the roulette played on the emission or
/// the direct light instead of the path.
pub fn russian_roulette_keeps_the_glow(make: MakeKernel) {
    let scene = glowing_sphere();
    let settings = KajiyaSettings { roulette_from: Some(2), ..NO_ROULETTE };
    let (depth, samples) = (64, 8 * SAMPLES);
    let s = pixel_means(&scene, make, depth, samples, settings, 5);
    let expected = series(depth);
    assert_mean_within(
        &describe(depth, samples, &settings),
        &s,
        expected * (1.0 - ROUNDING),
        expected * (1.0 + ROUNDING),
    );
}
