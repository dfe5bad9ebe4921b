//! Step 05's checks: functions that take the implementation under test as a parameter and panic,
//! with a message naming the function under test, the input, what was expected and what came,
//! when it is wrong.
//!
//! - pure functions as function pointers: `sample_triangle`, `triangle_pdf`, `emitted`,
//!   `choose_light`, `termination`, and `pick_emitter` (which reads the emitter list through a
//!   `ThreadContext`);
//! - the path tracer as a [`MakeKernel`] (the kernel built with given [`KajiyaSettings`]: the
//!   reference is `|settings| Box::new(Kajiya { settings })`) and, where a check follows single
//!   camera rays, as a [`Radiance`] (the reference: `radiance`).
//!
//! The step's test files call them with the reference solution; the catalogue
//! (`catalogue/tests/step05.rs`) includes this module by path and calls them with planted
//! mistakes and alternative correct implementations. Hence this module uses crates only.
//!
//! # Levels
//!
//! Every statistical test of the step runs at [`level`]: Šidák's share of [`ALPHA`] over the
//! [`TESTS`] tests the checks run. A correct implementation, whatever order it draws its
//! random numbers in, then fails any of the step's checks by chance with probability at most
//! `ALPHA` (1 %). The seeds are fixed, so each check gives the same answer on every run.

#![allow(dead_code)]

pub mod cornell;
pub mod direct_light;
pub mod furnace;
pub mod glowing_sphere;
pub mod light_sampling;
pub mod reference_image;
pub mod sphere;

use glam::Vec3;
use step05_kajiya_path_tracing::KajiyaSettings;
use trax_sim::prelude::*;
use trax_sim::scene::Scene;
use trax_testkit::{RenderSpec, Summary, sidak, t_quantile};

/// The path tracer under test, built with the given termination settings.
pub type MakeKernel<'a> = &'a dyn Fn(KajiyaSettings) -> Box<dyn Kernel>;

/// The radiance a camera ray brings back, as the step's `radiance` computes it.
pub type Radiance<'a> = &'a (dyn Fn(&mut ThreadContext<'_>, &Ray, &KajiyaSettings) -> Vec3 + Sync);

/// The probability that a correct implementation fails one of the step's statistical tests.
pub const ALPHA: f64 = 0.01;

/// The statistical tests each check runs (the checks with none are not listed).
pub const TESTS: &[(&str, usize)] = &[
    ("light_sampling::sample_triangle_is_uniform", 1),
    ("light_sampling::pick_emitter_picks_by_area", 1),
    ("light_sampling::termination_rules", 1),
    ("direct_light::one_triangle_gives_lamberts_irradiance", 1),
    ("direct_light::unequal_triangles_give_the_sum_of_their_irradiances", 1),
    ("direct_light::a_point_and_an_area_light_add_up", 1),
    ("direct_light::a_floor_seen_from_behind_is_lit_as_from_the_front", 1),
    ("furnace::each_bounce_adds_kd_of_the_light_before_it", 4),
    ("furnace::russian_roulette_leaves_the_mean_alone", 2),
    ("furnace::a_minimum_attenuation_loses_light", 1),
    ("furnace::gi_rays_average_the_indirect_light", 1),
    ("furnace::a_sphere_seen_from_behind_reflects_as_from_the_front", 1),
    ("glowing_sphere::emission_counts_once_with_next_event_estimation", 3),
    ("glowing_sphere::russian_roulette_keeps_the_glow", 1),
    ("cornell::gi_rays_and_more_samples_agree_in_the_box", 2),
    ("reference_image::kajiya_matches_the_reference_image", 1),
];

/// The level of each statistical test: `sidak(ALPHA, n)` over the `n` tests of [`TESTS`].
pub fn level() -> f64 {
    sidak(ALPHA, TESTS.iter().map(|(_, n)| n).sum())
}

/// The power the checks state their sample counts for: a bias of the size they print is found
/// with this probability.
pub const POWER: f64 = 0.99;

/// The smallest shift of the mean that a two-sided t-test at [`level`] on `s` detects with
/// probability [`POWER`]: `(t_{1 - level/2} + t_{POWER}) · se`.
pub fn detectable(s: &Summary) -> f64 {
    let df = s.n - 1.0;
    (t_quantile(df, level()) + t_quantile(df, 2.0 * (1.0 - POWER))) * s.se()
}

/// Paths end at the maximum depth only.
pub const NO_ROULETTE: KajiyaSettings = KajiyaSettings { min_attenuation: None, roulette_from: None, gi_rays: 1 };

/// Renders `scene` with `kernel` on a square image of `size` pixels.
pub fn render(
    scene: &Scene,
    size: u32,
    samples: u32,
    depth: u32,
    seed: u64,
    kernel: &dyn Kernel,
) -> (Vec<Vec3>, Stats) {
    trax_testkit::render(scene, &RenderSpec::square(size).samples(samples).depth(depth).seed(seed), kernel)
}

/// Asserts that the mean of `s` lies in `[lo, hi]` widened by the t margin at [`level`]; prints
/// the outcome and the smallest bias the test detects. `what` names the function under test and
/// the input. With `lo == hi` the expectation is one value (a closed form), and the messages
/// say so rather than print an interval of zero width.
pub fn assert_mean_within(what: &str, s: &Summary, lo: f64, hi: f64) {
    let m = s.margin(level());
    let expected = describe_expected(s, lo, hi);
    println!(
        "{what}: {expected}; the t margin at level {:.1e} is {m:.2e} ({:.2} standard errors); detects a bias of {:.2e} with probability {POWER}",
        level(),
        m / s.se(),
        detectable(s)
    );
    assert!(
        lo - m <= s.mean && s.mean <= hi + m,
        "{what}: {expected}, which is more than the t margin {m:.2e} ({:.2} standard errors, level {:.1e}) away",
        m / s.se(),
        level()
    );
}

/// The expectation `[lo, hi]` and where the mean of `s` lies from it, in words: the expected
/// value (or interval), the measured mean with its standard error and count, and by how many
/// standard errors the mean misses the value (or the nearer end of the interval; 0 inside it).
fn describe_expected(s: &Summary, lo: f64, hi: f64) -> String {
    let got = format!("got {:.6} ± {:.2e} (one standard error, {} estimates)", s.mean, s.se(), s.n);
    if lo == hi {
        let off = s.mean - lo;
        format!("expected {lo:.6}, {got}: off by {off:+.2e}, {:+.2} standard errors", off / s.se())
    } else {
        let off = if s.mean < lo {
            s.mean - lo
        } else if s.mean > hi {
            s.mean - hi
        } else {
            0.0
        };
        let place = if off == 0.0 {
            "inside the interval".to_string()
        } else {
            format!("{:+.2} standard errors outside the interval", off / s.se())
        };
        format!("expected a mean in [{lo:.6}, {hi:.6}], {got}: {place}")
    }
}

/// The red channel of every pixel, after checking that the image is grey (a grey scene must
/// render grey): `what` names the function under test and the input.
pub fn grey_pixels(what: &str, fb: &[Vec3]) -> Summary {
    if let Some(c) = fb.iter().find(|c| !(c.x == c.y && c.y == c.z)) {
        panic!("{what}: a grey scene must render grey, got the pixel {c}");
    }
    Summary::of(fb.iter().map(|c| c.x as f64))
}
