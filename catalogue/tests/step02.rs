//! Step 02's catalogue: planted mistakes in `box_filter`, `box_filter_jittered` and
//! `Filter::weight`, each of which some check of step 02 must catch and no check of step 01 may
//! blame, and other correct ways to write them, which every check of step 02 must accept. Each
//! mutant is step 02's solution with one mistake; `cargo test -p trax-catalogue --test step02 --
//! --nocapture` prints which checks catch each, and the table of their levels. The checks are
//! listed in `trax_catalogue::step02`.

use glam::Vec3;
use step01_pixel_sampling::{jittered_sample, pixel_centre, random_sample};
use step02_box_filter::{Filter, Filtering, gaussian_norm};
use trax_catalogue::step02::REFERENCE;
use trax_catalogue::{Tally, assert_accepted, assert_not_blamed_on_steps_before, assert_reference_passes};
use trax_sim::prelude::*;

type Shade<'s> = &'s mut dyn FnMut(&mut ThreadContext, &Ray) -> Vec3;

fn with_box(box_filter: step02_box_filter::BoxFilterFn) -> Filtering {
    Filtering { box_filter, ..REFERENCE }
}

fn with_jittered(box_filter_jittered: step02_box_filter::BoxFilterFn) -> Filtering {
    Filtering { box_filter_jittered, ..REFERENCE }
}

fn with_weight(weight: fn(&Filter, f32, f32) -> f32) -> Filtering {
    Filtering { weight, ..REFERENCE }
}

// ---- box_filter --------------------------------------------------------------------------------

/// The sum of `n` samples over `n + d`: `d = 1` and `d = -1` are the off-by-one averages, `d`
/// the number of samples it adds to the divisor.
fn box_divided_by(ctx: &mut ThreadContext, px: Pixel, shade: Shade, d: i32) -> Vec3 {
    let n = ctx.num_samples();
    let mut result = Vec3::ZERO;
    for _ in 0..n {
        let (x, y) = random_sample(ctx, px);
        let ray = ctx.camera().make_ray(x, y);
        result += shade(ctx, &ray);
    }
    result / (n + d) as f32
}

fn box_over_n_plus_one(ctx: &mut ThreadContext, px: Pixel, shade: Shade) -> Vec3 {
    box_divided_by(ctx, px, shade, 1)
}

fn box_over_n_minus_one(ctx: &mut ThreadContext, px: Pixel, shade: Shade) -> Vec3 {
    box_divided_by(ctx, px, shade, -1)
}

/// The sum, never divided: the "> 1 intensity" of slide 10 left in.
fn box_not_divided(ctx: &mut ThreadContext, px: Pixel, shade: Shade) -> Vec3 {
    let n = ctx.num_samples();
    box_divided_by(ctx, px, shade, 1 - n)
}

/// `0..=n`: one sample too many, divided by `n`.
fn box_one_sample_too_many(ctx: &mut ThreadContext, px: Pixel, shade: Shade) -> Vec3 {
    let n = ctx.num_samples();
    let mut result = Vec3::ZERO;
    for _ in 0..=n {
        let (x, y) = random_sample(ctx, px);
        let ray = ctx.camera().make_ray(x, y);
        result += shade(ctx, &ray);
    }
    result / n as f32
}

/// The random point drawn once, before the loop: the same ray shaded `n` times.
fn box_one_point(ctx: &mut ThreadContext, px: Pixel, shade: Shade) -> Vec3 {
    let n = ctx.num_samples();
    let mut result = Vec3::ZERO;
    let (x, y) = random_sample(ctx, px);
    for _ in 0..n {
        let ray = ctx.camera().make_ray(x, y);
        result += shade(ctx, &ray);
    }
    result / n as f32
}

/// Every ray through the pixel's centre: `n` samples, no anti-aliasing.
fn box_through_the_centre(ctx: &mut ThreadContext, px: Pixel, shade: Shade) -> Vec3 {
    let n = ctx.num_samples();
    let (w, h) = (ctx.width() as u32, ctx.height() as u32);
    let mut result = Vec3::ZERO;
    for _ in 0..n {
        let (x, y) = pixel_centre(px.i, px.j, w, h);
        let ray = ctx.camera().make_ray(x, y);
        result += shade(ctx, &ray);
    }
    result / n as f32
}

// ---- box_filter_jittered -----------------------------------------------------------------------

/// The jittered filter over `k²` samples a stratum, `k` from `round` or `ceil`, divided by
/// `divisor(n, k)`, with `sample` for the points.
fn jittered_with(
    ctx: &mut ThreadContext,
    px: Pixel,
    shade: Shade,
    k_of: fn(f32) -> f32,
    divisor: fn(i32, u32) -> f32,
    stratified: bool,
) -> Vec3 {
    let n = ctx.num_samples();
    let k = k_of((n.max(1) as f32).sqrt()) as u32;
    let mut result = Vec3::ZERO;
    for index in 0..k * k {
        let (x, y) = if stratified { jittered_sample(ctx, px, index, k) } else { random_sample(ctx, px) };
        let ray = ctx.camera().make_ray(x, y);
        result += shade(ctx, &ray);
    }
    result / divisor(n, k)
}

/// Divided by `num_samples` instead of the `k²` samples taken (15 samples use 9).
fn jittered_over_num_samples(ctx: &mut ThreadContext, px: Pixel, shade: Shade) -> Vec3 {
    jittered_with(ctx, px, shade, f32::floor, |n, _| n as f32, true)
}

/// `k` rounded up: 15 samples a pixel take 16.
fn jittered_k_rounded_up(ctx: &mut ThreadContext, px: Pixel, shade: Shade) -> Vec3 {
    jittered_with(ctx, px, shade, f32::ceil, |_, k| (k * k) as f32, true)
}

/// Step 01's `random_sample` in place of `jittered_sample`: `k²` samples, not stratified.
fn jittered_not_stratified(ctx: &mut ThreadContext, px: Pixel, shade: Shade) -> Vec3 {
    jittered_with(ctx, px, shade, f32::floor, |_, k| (k * k) as f32, false)
}

// ---- Filter::weight ----------------------------------------------------------------------------

/// `weight` for tents and Gaussians as the solution computes it (`tent` and `gauss` may be
/// replaced), with `box_weight` for the box.
fn weight_with(
    filter: &Filter,
    dx: f32,
    dy: f32,
    box_weight: fn(f32, f32) -> f32,
    tent: fn(f32, f32, f32) -> f32,
    gauss: fn(f32, f32, f32) -> f32,
) -> f32 {
    let r = filter.radius();
    match *filter {
        Filter::Box => box_weight(dx, dy),
        _ if dx.abs() >= r || dy.abs() >= r => 0.0,
        Filter::Tent { radius } => tent(dx, dy, radius),
        Filter::Gaussian { sigma, .. } => {
            let norm = gaussian_norm(r, sigma);
            gauss(dx, r, sigma) * gauss(dy, r, sigma) / (norm * norm)
        }
    }
}

fn half_open_box(dx: f32, dy: f32) -> f32 {
    if (-0.5..0.5).contains(&dx) && (-0.5..0.5).contains(&dy) { 1.0 } else { 0.0 }
}

fn tent(dx: f32, dy: f32, r: f32) -> f32 {
    (1.0 - dx.abs() / r) * (1.0 - dy.abs() / r) / (r * r)
}

fn gauss(x: f32, r: f32, sigma: f32) -> f32 {
    (-x * x / (2.0 * sigma * sigma)).exp() - (-r * r / (2.0 * sigma * sigma)).exp()
}

/// The box as `|d| < 1/2`, like the others' `|d| < r`: a sample at exactly `-1/2` counts nowhere.
fn weight_open_box(filter: &Filter, dx: f32, dy: f32) -> f32 {
    weight_with(filter, dx, dy, |dx, dy| if dx.abs() < 0.5 && dy.abs() < 0.5 { 1.0 } else { 0.0 }, tent, gauss)
}

/// The box as `|d| <= 1/2`: a sample at exactly `-1/2` counts in two pixels.
fn weight_closed_box(filter: &Filter, dx: f32, dy: f32) -> f32 {
    weight_with(filter, dx, dy, |dx, dy| if dx.abs() <= 0.5 && dy.abs() <= 0.5 { 1.0 } else { 0.0 }, tent, gauss)
}

/// The tent without its `1/r²`: integrates to `r²`.
fn weight_tent_not_normalised(filter: &Filter, dx: f32, dy: f32) -> f32 {
    weight_with(filter, dx, dy, half_open_box, |dx, dy, r| (1.0 - dx.abs() / r) * (1.0 - dy.abs() / r), gauss)
}

/// The tent as a pyramid, `1 - max(|dx|, |dy|)/r`, normalised as the tent: not separable, and
/// integrating to 4/3.
fn weight_pyramid(filter: &Filter, dx: f32, dy: f32) -> f32 {
    weight_with(filter, dx, dy, half_open_box, |dx, dy, r| (1.0 - dx.abs().max(dy.abs()) / r) / (r * r), gauss)
}

/// The tent of `dx` alone: ignores `dy`.
fn weight_tent_of_dx(filter: &Filter, dx: f32, dy: f32) -> f32 {
    weight_with(filter, dx, dy, half_open_box, |dx, _, r| (1.0 - dx.abs() / r) / (r * r), gauss)
}

/// The Gaussian with `σ²` where `2σ²` belongs: narrower than the filter the lesson asks for.
fn weight_gaussian_too_narrow(filter: &Filter, dx: f32, dy: f32) -> f32 {
    weight_with(filter, dx, dy, half_open_box, tent, |x, r, s| (-x * x / (s * s)).exp() - (-r * r / (s * s)).exp())
}

/// The Gaussian not lowered by its value at the radius: a step down to 0 there.
fn weight_gaussian_not_lowered(filter: &Filter, dx: f32, dy: f32) -> f32 {
    weight_with(filter, dx, dy, half_open_box, tent, |x, _, s| (-x * x / (2.0 * s * s)).exp())
}

#[test]
fn the_solution_passes_every_check() {
    assert_reference_passes::<Filtering>("step 02's solution");
}

#[test]
fn every_mutant_is_caught() {
    let mut tally = Tally::new("step 02");
    tally.caught_meant(&[
        (
            "box_filter dividing by n + 1",
            with_box(box_over_n_plus_one),
            &[
                "box_filter_averages_num_samples_samples_of_the_pixel",
                "box_filter_gives_a_half_covered_pixel_its_binomial_spread",
            ],
        ),
        (
            "box_filter dividing by n - 1",
            with_box(box_over_n_minus_one),
            &[
                "box_filter_averages_num_samples_samples_of_the_pixel",
                "box_filter_gives_a_half_covered_pixel_its_binomial_spread",
            ],
        ),
        (
            "box_filter not dividing",
            with_box(box_not_divided),
            &["box_filter_averages_num_samples_samples_of_the_pixel"],
        ),
        (
            "box_filter over 0..=n",
            with_box(box_one_sample_too_many),
            &["box_filter_averages_num_samples_samples_of_the_pixel"],
        ),
        (
            "box_filter with the random point drawn before the loop",
            with_box(box_one_point),
            &[
                "box_filter_averages_num_samples_samples_of_the_pixel",
                "box_filter_gives_a_half_covered_pixel_its_binomial_spread",
            ],
        ),
        (
            "box_filter through the pixel's centre",
            with_box(box_through_the_centre),
            &[
                "box_filter_averages_num_samples_samples_of_the_pixel",
                "box_filter_gives_a_half_covered_pixel_its_binomial_spread",
            ],
        ),
        (
            "box_filter_jittered dividing by num_samples",
            with_jittered(jittered_over_num_samples),
            &[
                "box_filter_jittered_averages_one_sample_a_stratum",
                "box_filter_jittered_gives_a_half_covered_pixel_its_spread",
            ],
        ),
        (
            "box_filter_jittered with k = ceil(sqrt(n))",
            with_jittered(jittered_k_rounded_up),
            &["box_filter_jittered_averages_one_sample_a_stratum"],
        ),
        (
            "box_filter_jittered with random_sample",
            with_jittered(jittered_not_stratified),
            &[
                "box_filter_jittered_averages_one_sample_a_stratum",
                "box_filter_jittered_gives_a_half_covered_pixel_its_spread",
            ],
        ),
        (
            "Filter::weight with the box |d| < 1/2",
            with_weight(weight_open_box),
            &["filter_weight_has_the_lectures_shapes", "filter_weight_counts_each_box_sample_in_its_own_pixel"],
        ),
        (
            "Filter::weight with the box |d| <= 1/2",
            with_weight(weight_closed_box),
            &["filter_weight_has_the_lectures_shapes", "filter_weight_counts_each_box_sample_in_its_own_pixel"],
        ),
        (
            "Filter::weight with the tent without 1/r²",
            with_weight(weight_tent_not_normalised),
            &["filter_weight_vanishes_at_the_radius_and_integrates_to_one"],
        ),
        (
            "Filter::weight with a pyramid for the tent",
            with_weight(weight_pyramid),
            &["filter_weight_vanishes_at_the_radius_and_integrates_to_one", "filter_weight_has_the_lectures_shapes"],
        ),
        (
            "Filter::weight with the tent of dx alone",
            with_weight(weight_tent_of_dx),
            &["filter_weight_vanishes_at_the_radius_and_integrates_to_one", "filter_weight_has_the_lectures_shapes"],
        ),
        (
            "Filter::weight with σ² for 2σ²",
            with_weight(weight_gaussian_too_narrow),
            &["filter_weight_has_the_lectures_shapes", "tent_and_gaussian_spill_an_edge_into_the_next_pixel"],
        ),
        (
            "Filter::weight with the Gaussian not lowered by its value at the radius",
            with_weight(weight_gaussian_not_lowered),
            &["filter_weight_vanishes_at_the_radius_and_integrates_to_one"],
        ),
    ]);
    tally.print();
}

/// Step 01's checks, on step 01's reference: what step 02 builds on.
#[test]
fn no_mutant_is_blamed_on_an_earlier_step() {
    assert_not_blamed_on_steps_before(2, "every step-02 mutant");
}

// ---- correct alternatives ----------------------------------------------------------------------

/// The mean kept as it goes: `m += (L - m) / (k + 1)`.
fn box_running_mean(ctx: &mut ThreadContext, px: Pixel, shade: Shade) -> Vec3 {
    let n = ctx.num_samples();
    let mut mean = Vec3::ZERO;
    for k in 0..n {
        let (x, y) = random_sample(ctx, px);
        let ray = ctx.camera().make_ray(x, y);
        mean += (shade(ctx, &ray) - mean) / (k + 1) as f32;
    }
    mean
}

/// The points drawn first, then shaded, summed in f64 and multiplied by `1/n`.
fn box_points_first_in_f64(ctx: &mut ThreadContext, px: Pixel, shade: Shade) -> Vec3 {
    let n = ctx.num_samples() as usize;
    let points: Vec<(f32, f32)> = (0..n).map(|_| random_sample(ctx, px)).collect();
    let mut sum = glam::DVec3::ZERO;
    for (x, y) in points {
        let ray = ctx.camera().make_ray(x, y);
        sum += shade(ctx, &ray).as_dvec3();
    }
    (sum * (1.0 / n as f64)).as_vec3()
}

/// The strata visited from the last index down, `k` from an integer square root.
fn jittered_reversed(ctx: &mut ThreadContext, px: Pixel, shade: Shade) -> Vec3 {
    let n = ctx.num_samples().max(1) as u32;
    let k = (1..=n).take_while(|k| k * k <= n).last().unwrap_or(1);
    let mut result = Vec3::ZERO;
    for index in (0..k * k).rev() {
        let (x, y) = jittered_sample(ctx, px, index, k);
        let ray = ctx.camera().make_ray(x, y);
        result += shade(ctx, &ray);
    }
    result * (1.0 / (k * k) as f32)
}

/// The weights from one-dimensional profiles, in f64: the box's `⌊d + 1/2⌋ = 0`, the tent's
/// `max(0, 1 - |d|/r) / r`, the Gaussian's with its normalisation by `erf` computed here.
fn weight_in_f64(filter: &Filter, dx: f32, dy: f32) -> f32 {
    let profile = |d: f64| -> f64 {
        match *filter {
            // d + 1/2 is exact in f64, and in [0, 1) just when d is in [-1/2, 1/2)
            Filter::Box => f64::from(u8::from((d + 0.5).floor() == 0.0)),
            Filter::Tent { radius } => {
                let r = radius as f64;
                (1.0 - d.abs() / r).max(0.0) / r
            }
            Filter::Gaussian { radius, sigma } => {
                let (r, s) = (radius as f64, sigma as f64);
                if d.abs() >= r {
                    return 0.0;
                }
                let bell = |x: f64| (-0.5 * (x / s).powi(2)).exp();
                let c = s * (2.0 * std::f64::consts::PI).sqrt() * statrs::function::erf::erf(r / (s * 2f64.sqrt()))
                    - 2.0 * r * bell(r);
                (bell(d) - bell(r)) / c
            }
        }
    };
    (profile(dx as f64) * profile(dy as f64)) as f32
}

#[test]
fn a_box_filter_keeping_a_running_mean_is_accepted() {
    assert_accepted("box_filter with a running mean", with_box(box_running_mean));
}

#[test]
fn a_box_filter_drawing_its_points_first_is_accepted() {
    assert_accepted("box_filter drawing its points first, summing in f64", with_box(box_points_first_in_f64));
}

#[test]
fn a_jittered_filter_visiting_the_strata_in_reverse_is_accepted() {
    assert_accepted("box_filter_jittered in reverse order", with_jittered(jittered_reversed));
}

#[test]
fn weights_from_profiles_in_f64_are_accepted() {
    assert_accepted("Filter::weight from 1D profiles in f64", with_weight(weight_in_f64));
}
