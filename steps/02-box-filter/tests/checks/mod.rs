//! Step 02's checks: each takes the implementation under test, a [`Filtering`] (the box filter,
//! the jittered box filter and the filters' weight function), and panics with a message naming
//! the function, its input, what was expected and what came. The step's test files run them on
//! this crate's functions ([`step02_box_filter::FILTERING`]); the catalogue runs them on planted
//! mistakes and on other correct solutions. Only crates are used here, so another crate can
//! include this module by path.
//!
//! The oracles are independent of the solution: a shading function that counts its calls and
//! returns known colours, the pixels' footprints on the image plane, the exact distribution of a
//! half-covered pixel's value, and the filters' integrals in closed form (the Gaussian's through
//! the normal distribution of `statrs`).
//!
//! Statistical checks are seeded, so they give the same answer every run. Each test that has a
//! level runs at [`level`]: [`ALPHA`] shared out over all of them by Šidák's correction, so that
//! a correct implementation fails the step's checks, all files together, with probability
//! [`ALPHA`] over the choice of seeds.

#![allow(dead_code)]

pub mod reference_image;

use std::sync::Mutex;

use glam::{DVec2, Vec3};
use statrs::distribution::{Binomial, ContinuousCDF, Discrete, Normal};
use step02_box_filter::{Filter, Filtering, offset_in_pixels, offset_to};
use trax_sim::prelude::*;
use trax_sim::scene::{Material, PointLight, Scene, SceneTriangle, View};
use trax_testkit::{Grid, RenderSpec, render, sidak};

/// The probability that a correct implementation fails any of the tests with a level below.
pub const ALPHA: f64 = 0.01;

/// How many tests have a level: 2 in [`box_filter_gives_a_half_covered_pixel_its_binomial_spread`],
/// 1 in [`box_filter_jittered_gives_a_half_covered_pixel_its_spread`], and 1 in each of
/// [`reference_image::box_filter_matches_the_reference_image`] and
/// [`reference_image::tent_splat_matches_the_reference_image`].
pub const STATISTICAL_TESTS: usize = 5;

/// The level of each statistical test: Šidák's share of [`ALPHA`].
pub fn level() -> f64 {
    sidak(ALPHA, STATISTICAL_TESTS)
}

/// Pixel `c` of `n` spans `[2c/n - 1, 2(c+1)/n - 1)` on the image plane.
pub fn bounds(c: u32, n: u32) -> (f64, f64) {
    (2.0 * c as f64 / n as f64 - 1.0, 2.0 * (c + 1) as f64 / n as f64 - 1.0)
}

/// A rectangle of the plane z = -1.
fn rect(x0: f32, x1: f32, y0: f32, y1: f32, material: u32) -> [SceneTriangle; 2] {
    let p = |x: f32, y: f32| Vec3::new(x, y, -1.0);
    SceneTriangle::quad(p(x0, y0), p(x1, y0), p(x1, y1), p(x0, y1), material)
}

fn emitter(emission: Vec3) -> Material {
    Material {
        name: "emitter".into(),
        ka: Vec3::ZERO,
        kd: Vec3::ZERO,
        ks: Vec3::ZERO,
        emission,
        ..Material::default_grey()
    }
}

/// The camera at the origin looks down -z at the plane z = -1, where the image-plane point
/// `(x, y)` is the world point `(x, y, -1)`. `strips` are `(x0, x1, emission)`: vertical strips
/// of emitters without diffuse colour, so a camera ray sees exactly their emission.
fn strips(strips: &[(f32, f32, Vec3)]) -> Scene {
    Scene::in_memory(
        strips.iter().enumerate().flat_map(|(k, &(x0, x1, _))| rect(x0, x1, -5.0, 5.0, k as u32)).collect(),
        strips.iter().map(|&(_, _, e)| emitter(e)).collect(),
        View::pinhole(Vec3::ZERO, Vec3::NEG_Z, Vec3::Y, 1.0),
        PointLight { position: Vec3::new(0.0, 0.0, 5.0), intensity: Vec3::ONE },
    )
}

/// The image-plane point a camera ray of [`strips`]'s camera goes through.
fn image_point(ray: &Ray) -> DVec2 {
    let d = ray.dir.as_dvec3();
    DVec2::new(d.x / -d.z, d.y / -d.z)
}

/// What a box filter did in one pixel: where the camera rays it shaded went, and what it
/// returned.
#[derive(Clone, Debug)]
struct Record {
    px: Pixel,
    points: Vec<DVec2>,
    result: Vec3,
}

/// Runs `filter` on every pixel of a `width x height` image at `samples` a pixel, with a shading
/// function that records each camera ray and returns the colour `(c, 1, 0)` for its `c`-th call
/// in the pixel (from 1).
fn scripted(filter: BoxFilterFn, width: u32, height: u32, samples: u32) -> Vec<Record> {
    let scene = strips(&[(-5.0, 5.0, Vec3::ZERO)]);
    let records = Mutex::new(Vec::new());
    let kernel = |ctx: &mut ThreadContext, px: Pixel| {
        let mut points = Vec::new();
        let result = filter(ctx, px, &mut |_: &mut ThreadContext, ray: &Ray| {
            points.push(image_point(ray));
            Vec3::new(points.len() as f32, 1.0, 0.0)
        });
        records.lock().unwrap().push(Record { px, points, result });
    };
    let spec = RenderSpec { width, height, samples, depth: 1, seed: 3 };
    render(&scene, &spec, &kernel);
    records.into_inner().unwrap()
}

type BoxFilterFn = step02_box_filter::BoxFilterFn;

/// Checks that `r.result` is the mean of the colours `(c, 1, 0)` of `expected_calls` calls.
fn assert_mean(name: &str, samples: u32, r: &Record, expected_calls: usize) {
    let calls = r.points.len();
    assert!(
        calls == expected_calls,
        "{name} with num_samples = {samples}, pixel {:?}: shade was called {calls} times; expected {expected_calls} \
         (one camera ray a sample)",
        r.px
    );
    let mean = Vec3::new((calls as f32 + 1.0) / 2.0, 1.0, 0.0);
    assert!(
        (r.result - mean).abs().max_element() <= 1e-6 * mean.max_element(),
        "{name} with num_samples = {samples}, pixel {:?}: shade returned (1, 1, 0), (2, 1, 0), ... ({calls}, 1, 0) \
         for its {calls} samples; expected their mean {mean}, got {}",
        r.px,
        r.result
    );
}

/// The box filter shades exactly `num_samples` camera rays, through distinct points of the
/// pixel's footprint, and returns the mean of the colours (slides 10-11); for 1, 2, 3, 7 and 16
/// samples on every pixel of a 5x3 image, with a shading function that returns known colours.
/// Catches dividing by `n + 1` or `n - 1`, not dividing, one sample too many or too few, the same
/// point shaded `n` times (the random point drawn once, before the loop), and rays outside the
/// pixel.
pub fn box_filter_averages_num_samples_samples_of_the_pixel(f: &Filtering) {
    let (w, h) = (5, 3);
    for n in [1u32, 2, 3, 7, 16] {
        for r in scripted(f.box_filter, w, h, n) {
            assert_mean("box_filter", n, &r, n as usize);
            let ((x0, x1), (y0, y1)) = (bounds(r.px.j, w), bounds(r.px.i, h));
            for (k, p) in r.points.iter().enumerate() {
                let tol = 1e-6;
                assert!(
                    p.x >= x0 - tol && p.x <= x1 + tol && p.y >= y0 - tol && p.y <= y1 + tol,
                    "box_filter with num_samples = {n}, pixel {:?}: camera ray {k} goes through the image-plane point \
                     ({}, {}); expected a point of the pixel, x in [{x0}, {x1}), y in [{y0}, {y1})",
                    r.px,
                    p.x,
                    p.y
                );
            }
            for a in 0..r.points.len() {
                for b in a + 1..r.points.len() {
                    assert!(
                        r.points[a] != r.points[b],
                        "box_filter with num_samples = {n}, pixel {:?}: camera rays {a} and {b} go through the same \
                         point {:?}; expected {n} independent random points of the pixel",
                        r.px,
                        r.points[a]
                    );
                }
            }
        }
    }
}

/// The jittered box filter shades one camera ray in each of the `k x k` strata of the pixel,
/// `k = ⌊√num_samples⌋`, and returns the mean of the colours; for 1, 4, 9, 15, 16 and 17 samples
/// on every pixel of a 5x3 image. Catches dividing by `num_samples` instead of `k²`, `k` rounded
/// up, and samples that are not stratified (step 01's `random_sample` in place of
/// `jittered_sample`).
pub fn box_filter_jittered_averages_one_sample_a_stratum(f: &Filtering) {
    let (w, h) = (5, 3);
    for n in [1u32, 4, 9, 15, 16, 17] {
        let k = (n as f64).sqrt().floor() as usize;
        for r in scripted(f.box_filter_jittered, w, h, n) {
            assert_mean("box_filter_jittered", n, &r, k * k);
            let ((x0, x1), (y0, y1)) = (bounds(r.px.j, w), bounds(r.px.i, h));
            // the strata each point may be in: its own, and a neighbour when it lies within
            // rounding of a stratum's edge
            let tol = 1e-5;
            let candidates: Vec<Vec<usize>> = r
                .points
                .iter()
                .map(|p| {
                    let (u, v) = ((p.x - x0) / (x1 - x0) * k as f64, (p.y - y0) / (y1 - y0) * k as f64);
                    let near = |t: f64| -> Vec<usize> {
                        (0..k).filter(|&c| t >= c as f64 - tol && t <= (c + 1) as f64 + tol).collect()
                    };
                    near(u).iter().flat_map(|&cx| near(v).into_iter().map(move |cy| cy * k + cx)).collect()
                })
                .collect();
            let mut taken = vec![None; k * k];
            let mut order: Vec<usize> = (0..r.points.len()).collect();
            order.sort_by_key(|&s| candidates[s].len());
            for s in order {
                let p = r.points[s];
                let free = candidates[s].iter().copied().find(|&c| taken[c].is_none());
                match free {
                    Some(c) => taken[c] = Some(s),
                    None => panic!(
                        "box_filter_jittered with num_samples = {n} (k = {k}), pixel {:?}: camera ray {s} goes through \
                         ({}, {}), in stratum {:?} of {k}x{k} (column + {k} x row), which another ray already took \
                         ({:?}), or outside the pixel x in [{x0}, {x1}), y in [{y0}, {y1}); expected one ray in each \
                         stratum",
                        r.px,
                        p.x,
                        p.y,
                        candidates[s],
                        candidates[s].iter().map(|&c| taken[c]).collect::<Vec<_>>()
                    ),
                }
            }
        }
    }
}

/// The values of column 4 of an 8-column image of [`strips`] whose white strip ends in the
/// middle of that column (x = 0.125), 64 rows and 4 seeds; after checking that the columns wholly
/// on either side are 1 and 0.
fn half_covered_column(name: &str, kernel: &dyn Kernel, samples: u32) -> Vec<f32> {
    const W: u32 = 8;
    const H: u32 = 64;
    let scene = strips(&[(-5.0, 0.125, Vec3::ONE), (0.125, 5.0, Vec3::ZERO)]);
    let mut column = Vec::new();
    for seed in 1..=4 {
        let spec = RenderSpec { width: W, height: H, samples, depth: 1, seed };
        let (fb, _) = render(&scene, &spec, kernel);
        for i in 0..H {
            for j in 0..W {
                let v = fb[(i * W + j) as usize];
                let expected = match j {
                    0..4 => Vec3::ONE,
                    4 => {
                        column.push(v.x);
                        continue;
                    }
                    _ => Vec3::ZERO,
                };
                assert!(
                    (v - expected).abs().max_element() <= 1e-6,
                    "{name} with num_samples = {samples}, seed {seed}: pixel (i = {i}, j = {j}) lies wholly on the \
                     {} side of an edge between white and black; expected {expected}, got {v}",
                    if j < 4 { "white" } else { "black" }
                );
            }
        }
    }
    column
}

/// Pearson's test of the pixel values `column`, each `K / n` for a whole `K`, against the
/// distribution `pmf(K)` of `K` over `0..=n`.
fn test_spread(name: &str, samples: u32, n: u32, column: &[f32], pmf: impl Fn(u64) -> f64) {
    let grid = Grid::new((0.0, (n + 1) as f64), (0.0, 1.0), n as usize + 1, 1);
    let mut ks = Vec::new();
    for &v in column {
        let k = (v as f64 * n as f64).round();
        assert!(
            (v as f64 * n as f64 - k).abs() <= 1e-3,
            "{name} with num_samples = {samples}: a pixel half covered by white is {v}, which is not a mean of {n} \
             samples that are each 0 or 1 (expected a multiple of 1/{n})"
        );
        ks.push((k + 0.5, 0.5));
    }
    let h = grid.histogram(ks.iter().copied());
    let expected: Vec<f64> = (0..=n as u64).map(|k| column.len() as f64 * pmf(k)).collect();
    let r = grid.test(&h, &expected, level());
    assert!(
        r.passed(),
        "{name} with num_samples = {samples}, {} pixels half covered by white: expected n x the pixel value to follow \
         its exact distribution (cells = n x value from 0 to {n}); {r}",
        column.len()
    );
}

/// On a pixel half covered by a white emitter, each sample of the box filter is white with
/// probability 1/2, so `n` times the pixel's value is binomial `B(n, 1/2)`: Pearson's test of
/// 256 pixels' values against that distribution at [`level`], for 4 and 16 samples; the pixels
/// wholly on either side of the edge must be exactly white and black. The oracle is the pixels'
/// known coverage. Catches a biased mean (a wrong divisor makes the values no multiples of
/// `1/n`), samples that are not independent (the same point shaded `n` times: values 0 and 1
/// only), and samples outside the pixel.
pub fn box_filter_gives_a_half_covered_pixel_its_binomial_spread(f: &Filtering) {
    let kernel = |ctx: &mut ThreadContext, px: Pixel| f.shade_box(ctx, px);
    for n in [4u32, 16] {
        let column = half_covered_column("box_filter", &kernel, n);
        let binomial = Binomial::new(0.5, n as u64).expect("a binomial distribution");
        test_spread("box_filter", n, n, &column, |k| binomial.pmf(k));
    }
}

/// The jittered box filter on the same half-covered pixels: with 15 samples, `k = 3`, the left
/// column of strata is white, the right one black, and the middle one cut in half by the edge, so
/// 9 times the value is `3 + B(3, 1/2)` (Pearson's test of 256 pixels at [`level`]): a third of
/// the random box filter's variance at the same 9 samples. With 16 samples, `k = 4`, the edge runs
/// along the strata's edges and every value is exactly 1/2: no noise at all. Catches strata not
/// shrunk to the pixel, samples that are not stratified, and a wrong divisor.
pub fn box_filter_jittered_gives_a_half_covered_pixel_its_spread(f: &Filtering) {
    let kernel = |ctx: &mut ThreadContext, px: Pixel| f.shade_jittered(ctx, px);
    let column = half_covered_column("box_filter_jittered", &kernel, 15);
    let binomial = Binomial::new(0.5, 3).expect("a binomial distribution");
    test_spread(
        "box_filter_jittered",
        15,
        9,
        &column,
        |k| if (3..=6).contains(&k) { binomial.pmf(k - 3) } else { 0.0 },
    );
    let column = half_covered_column("box_filter_jittered", &kernel, 16);
    for (p, &v) in column.iter().enumerate() {
        assert!(
            (v - 0.5).abs() <= 1e-6,
            "box_filter_jittered with num_samples = 16 (k = 4): a pixel whose left half is white, right half black \
             (value {p} of column 4) is {v}; expected exactly 0.5: its 4x4 strata lie wholly on one side of the edge"
        );
    }
}

/// The filters the checks of [`Filter::weight`] try.
pub const FILTERS: [Filter; 6] = [
    Filter::Box,
    Filter::Tent { radius: 1.0 },
    Filter::Tent { radius: 2.0 },
    Filter::Tent { radius: 0.75 },
    Filter::Gaussian { radius: 1.5, sigma: 0.5 },
    Filter::Gaussian { radius: 2.0, sigma: 1.0 },
];

/// `weight` vanishes at and beyond the filter's radius, is positive at the centre, falls to zero
/// continuously at the radius (tent and Gaussian), and integrates to 1 over the plane (midpoint
/// rule on 500x500 points, within 1e-3), for boxes, tents and Gaussians of several radii
/// (slide 9). Catches a tent without its `1/r²`, a Gaussian without its normalisation or not
/// lowered by its value at the radius, and weights that reach past the radius.
pub fn filter_weight_vanishes_at_the_radius_and_integrates_to_one(f: &Filtering) {
    let weight = |filter: &Filter, dx: f32, dy: f32| (f.weight)(filter, dx, dy);
    for filter in FILTERS {
        let r = filter.radius();
        let mut outside =
            vec![(r, 0.0), (0.0, r), (r + 0.1, r + 0.1), (0.1, -r - 1.0), (-r - 0.01, 0.0), (0.0, -r - 0.01)];
        if filter != Filter::Box {
            outside.extend([(-r, 0.2), (0.2, -r)]);
        }
        for (dx, dy) in outside {
            let v = weight(&filter, dx, dy);
            assert!(
                v == 0.0,
                "Filter::weight({filter:?}, dx = {dx}, dy = {dy}) = {v}; expected 0 at and past the radius {r}"
            );
        }
        let centre = weight(&filter, 0.0, 0.0);
        assert!(centre > 0.0, "Filter::weight({filter:?}, 0, 0) = {centre}; expected a positive weight at the centre");
        if filter != Filter::Box {
            let near = weight(&filter, 0.999 * r, 0.0);
            assert!(
                near <= 0.01 * centre,
                "Filter::weight({filter:?}, dx = {}, dy = 0) = {near}, {:.3} of the centre's weight; expected the weight \
                 to fall to 0 at the radius {r} (the Gaussian less its value there)",
                0.999 * r,
                near / centre
            );
        }
        let n = 500;
        let h = 2.0 * r as f64 / n as f64;
        let mut integral = 0.0;
        for a in 0..n {
            for b in 0..n {
                let (x, y) = (-r as f64 + (a as f64 + 0.5) * h, -r as f64 + (b as f64 + 0.5) * h);
                integral += weight(&filter, x as f32, y as f32) as f64 * h * h;
            }
        }
        assert!(
            (integral - 1.0).abs() < 1e-3,
            "Filter::weight({filter:?}, dx, dy) integrates to {integral} over [-{r}, {r}]²; expected 1"
        );
    }
}

/// The profile of a filter, its weight along the x axis relative to the centre's: `1 - |x|/r` for
/// the tent, `(φ(x) - φ(r)) / (φ(0) - φ(r))` for the Gaussian (`φ` the normal density of
/// standard deviation σ, from `statrs`).
fn profile(filter: &Filter, x: f64) -> f64 {
    match *filter {
        Filter::Box => 1.0,
        Filter::Tent { radius } => 1.0 - x.abs() / radius as f64,
        Filter::Gaussian { radius, sigma } => {
            let phi = |t: f64| statrs::distribution::Continuous::pdf(&Normal::new(0.0, sigma as f64).unwrap(), t);
            (phi(x) - phi(radius as f64)) / (phi(0.0) - phi(radius as f64))
        }
    }
}

/// `weight` has the shapes of slide 9: the box is 1 on the half-open square `[-1/2, 1/2)²`,
/// including its lower edges `-1/2`, and 0 on its upper edges; tents and Gaussians are symmetric,
/// separable (`w(x, y) w(0, 0) = w(x, 0) w(0, y)`) and follow their profiles along each axis
/// (within 1e-4 of the centre's weight). Catches a box that drops samples at exactly `-1/2` (or
/// counts them at `+1/2`), a tent with `max(|x|, |y|)` (a pyramid, not separable), a Gaussian of the
/// wrong width (`σ²` in place of `2σ²`), and weights that ignore `dy`.
pub fn filter_weight_has_the_lectures_shapes(f: &Filtering) {
    let weight = |filter: &Filter, dx: f32, dy: f32| (f.weight)(filter, dx, dy);
    let b = Filter::Box;
    for (dx, dy, expected) in [
        (0.0, 0.0, 1.0),
        (-0.5, 0.0, 1.0),
        (0.0, -0.5, 1.0),
        (-0.5, -0.5, 1.0),
        (0.499, -0.499, 1.0),
        (0.5f32.next_down(), 0.5f32.next_down(), 1.0),
        (0.5, 0.0, 0.0),
        (0.0, 0.5, 0.0),
        (-0.5, 0.5, 0.0),
        ((-0.5f32).next_down(), 0.0, 0.0),
    ] {
        let v = weight(&b, dx, dy);
        assert!(
            v == expected,
            "Filter::weight(Box, dx = {dx}, dy = {dy}) = {v}; expected {expected}: the box is 1 on the half-open square \
             [-1/2, 1/2)², its lower edges included, its upper edges not"
        );
    }
    for filter in FILTERS.into_iter().filter(|&g| g != Filter::Box) {
        let r = filter.radius();
        let centre = weight(&filter, 0.0, 0.0) as f64;
        for t in [0.1f32, 0.25, 0.5, 0.75, 0.9] {
            let x = t * r;
            for (dx, dy) in [(x, 0.0), (-x, 0.0), (0.0, x), (0.0, -x)] {
                let v = weight(&filter, dx, dy) as f64 / centre;
                let expected = profile(&filter, x as f64);
                assert!(
                    (v - expected).abs() <= 1e-4,
                    "Filter::weight({filter:?}, dx = {dx}, dy = {dy}) is {v:.6} of the weight at the centre; expected \
                     {expected:.6} (the filter's profile at {t} of its radius)"
                );
            }
            for y in [0.2f32 * r, -0.6 * r] {
                let (both, alone) = (
                    weight(&filter, x, y) as f64 * centre,
                    weight(&filter, x, 0.0) as f64 * weight(&filter, 0.0, y) as f64,
                );
                assert!(
                    (both - alone).abs() <= 1e-4 * centre * centre,
                    "Filter::weight({filter:?}): w({x}, {y}) w(0, 0) = {both}, w({x}, 0) w(0, {y}) = {alone}; expected \
                     them equal, the filter being separable"
                );
            }
        }
    }
}

/// The box filter run through the splat counts every sample in its own pixel and in no other:
/// for samples at the lowest and highest points of each pixel (where the offset the splat stores
/// is `-1/2`, exactly, or just below `+1/2`) and at its middle, in images 2, 4, 7, 640 and 1001
/// pixels wide, the weight of the offset to the pixel's own centre must be 1 and to its
/// neighbours' centres 0, in x and in y. This is what makes the splatted box the box filter's
/// image. Catches a box of `|d| < 1/2`, which drops a sample at exactly `-1/2` (`trax_rand`
/// returning 0), and a box of `|d| <= 1/2`, which counts it in two pixels.
pub fn filter_weight_counts_each_box_sample_in_its_own_pixel(f: &Filtering) {
    for n in [2u32, 4, 7, 640, 1001] {
        for c in 0..n {
            let (lo, hi) = bounds(c, n);
            let mut lowest = lo as f32;
            if (lowest as f64) < lo {
                lowest = lowest.next_up();
            }
            let mut highest = hi as f32;
            if (highest as f64) >= hi {
                highest = highest.next_down();
            }
            for x in [lowest, lowest.next_up(), ((lo + hi) / 2.0) as f32, highest.next_down(), highest] {
                // the same point in x of an n x n image and in y
                let (sx, sy) = offset_in_pixels(x, x, Pixel { i: c, j: c }, n, n);
                for to in c.saturating_sub(1)..=(c + 1).min(n - 1) {
                    let expected = if to == c { 1.0 } else { 0.0 };
                    let (dx, dy) = (offset_to(sx, c, to), offset_to(sy, c, to));
                    let (wx, wy) = ((f.weight)(&Filter::Box, dx, 0.0), (f.weight)(&Filter::Box, 0.0, dy));
                    assert!(
                        wx == expected && wy == expected,
                        "Filter::weight(Box, ...) for a sample of pixel {c} of {n} at image-plane {x} (stored offset \
                         {sx}), seen from pixel {to}: weight({dx}, 0) = {wx}, weight(0, {dy}) = {wy}; expected \
                         {expected}: a box sample counts in its own pixel only"
                    );
                }
            }
        }
    }
}

/// A scene of one colour `c` gives exactly `c` in every pixel through the splats (box, tent of
/// radius 1, Gaussian of radius 1.5), at 1, 3, 7 and 16 samples a pixel: every pixel divides by
/// the weights it received, so the filter's scale cancels, but a weight that is zero everywhere,
/// negative or not a number does not. Powers of two make the weighted sums exact.
pub fn splat_filters_reproduce_a_constant(f: &Filtering) {
    let c = Vec3::new(0.5, 0.25, 1.0);
    let scene = strips(&[(-5.0, 5.0, c)]);
    for filter in [Filter::Box, Filter::Tent { radius: 1.0 }, Filter::Gaussian { radius: 1.5, sigma: 0.5 }] {
        for n in [1u32, 3, 7, 16] {
            let (fb, _) = render(&scene, &RenderSpec::square(12).samples(n).seed(5), &f.splat(filter));
            for (p, &v) in fb.iter().enumerate() {
                assert!(
                    (v - c).abs().max_element() <= 1e-6,
                    "the splat of Filter::weight({filter:?}, ..) with {n} samples a pixel, on a scene of one colour {c}: \
                     pixel (i = {}, j = {}) is {v}; expected {c}",
                    p / 12,
                    p % 12
                );
            }
        }
    }
}

/// The box filter run through the splat gives the box filter's image (to f32 rounding): a 16x16
/// image of two strips, at 9 samples a pixel; both draw the same random points, so pixel by pixel
/// they average the same samples. Catches a box weight that reaches into the neighbours (a box of
/// radius 1, or the closed square) and a box filter that averages other samples than the pixel's.
pub fn box_splat_gives_the_box_filters_image(f: &Filtering) {
    let scene = strips(&[(-5.0, 0.1, Vec3::ONE), (0.1, 5.0, Vec3::new(0.0, 0.3, 0.0))]);
    let spec = RenderSpec::square(16).samples(9).seed(2);
    let kernel = |ctx: &mut ThreadContext, px: Pixel| f.shade_box(ctx, px);
    let (plain, _) = render(&scene, &spec, &kernel);
    let (splat, _) = render(&scene, &spec, &f.splat(Filter::Box));
    for (p, (a, b)) in plain.iter().zip(&splat).enumerate() {
        assert!(
            (*a - *b).abs().max_element() <= 1e-6,
            "pixel (i = {}, j = {}) of a 16x16 image at 9 samples a pixel: box_filter gives {a}, the splat of \
             Filter::weight(Box, ..) {b}; expected the same mean of the pixel's own samples",
            p / 16,
            p % 16
        );
    }
}

/// `∫_a^b f(x) dx` of the filter's profile `f` along x, in closed form: the tent's by its
/// triangle, the Gaussian's through the normal distribution function of `statrs`.
fn profile_integral(filter: &Filter, a: f64, b: f64) -> f64 {
    match *filter {
        Filter::Box => (b.min(0.5) - a.max(-0.5)).max(0.0),
        Filter::Tent { radius } => {
            let r = radius as f64;
            // antiderivative of 1 - |x|/r on [-r, r]
            let big_f = |x: f64| {
                let x = x.clamp(-r, r);
                x - x * x.abs() / (2.0 * r)
            };
            big_f(b) - big_f(a)
        }
        Filter::Gaussian { radius, sigma } => {
            let (r, s) = (radius as f64, sigma as f64);
            let normal = Normal::new(0.0, s).unwrap();
            let (a, b) = (a.max(-r), b.min(r));
            let floor = (-r * r / (2.0 * s * s)).exp();
            s * (2.0 * std::f64::consts::PI).sqrt() * (normal.cdf(b) - normal.cdf(a)) - floor * (b - a)
        }
    }
}

/// The tent (radius 1) and the Gaussian (radius 1.5) spill a vertical edge into the next pixel
/// by as much as their profiles say: with white left of x = 0, between columns 7 and 8 of a 16x16
/// image, the centres of columns 7 and 8 are half a pixel from the edge, and in the limit of many
/// samples their values are the shares of the filter's integral on the white side,
/// `∫_{-r}^{1/2} f / ∫_{-r}^{r} f` and `∫_{-r}^{-1/2} f / ∫_{-r}^{r} f` (0.875 and 0.125 for the tent).
/// Columns 6 and 9, 1.5 pixels away, stay white and black; the box keeps the edge sharp. The means
/// of the columns over 16 rows and 4 seeds at 16 samples a pixel must come within 0.04 of those
/// values: measured, their standard deviation is about 0.008, so 0.04 is 5 of them. Catches
/// filters of the wrong width or shape (a Gaussian with `σ²` for `2σ²`, a tent of radius `r/2`).
pub fn tent_and_gaussian_spill_an_edge_into_the_next_pixel(f: &Filtering) {
    const SIZE: u32 = 16;
    const SEEDS: u64 = 4;
    let scene = strips(&[(-5.0, 0.0, Vec3::ONE), (0.0, 5.0, Vec3::ZERO)]);
    for filter in [Filter::Box, Filter::Tent { radius: 1.0 }, Filter::Gaussian { radius: 1.5, sigma: 0.5 }] {
        let r = filter.radius() as f64;
        let total = profile_integral(&filter, -r, r);
        let share = |a: f64, b: f64| profile_integral(&filter, a, b) / total;
        // columns 6 to 9: their centres 1.5, 0.5, -0.5, -1.5 pixels left of the edge
        let expected = [1.0, share(-r, 0.5), share(-r, -0.5), 0.0];
        let mut sums = [0.0f64; 4];
        for seed in 1..=SEEDS {
            let (fb, _) = render(&scene, &RenderSpec::square(SIZE).samples(16).seed(seed), &f.splat(filter));
            for i in 0..SIZE {
                for (c, sum) in sums.iter_mut().enumerate() {
                    let v = fb[(i * SIZE + 6 + c as u32) as usize];
                    if c == 0 || c == 3 {
                        assert!(
                            (v.x as f64 - expected[c]).abs() <= 1e-6,
                            "the splat of Filter::weight({filter:?}, ..), seed {seed}: pixel (i = {i}, j = {}), 1.5 \
                             pixels from an edge between white and black, is {v}; expected {}, the filter not reaching \
                             across",
                            6 + c,
                            expected[c]
                        );
                    }
                    *sum += v.x as f64;
                }
            }
        }
        for c in 1..=2 {
            let mean = sums[c] / (SIZE as u64 * SEEDS) as f64;
            assert!(
                (mean - expected[c]).abs() <= 0.04,
                "the splat of Filter::weight({filter:?}, ..) at 16 samples a pixel: column {} (its centre {} of an \
                 edge between white and black) averages {mean:.4} over {} pixels; expected {:.4} within 0.04, the \
                 share of the filter's integral on the white side",
                6 + c,
                if c == 1 { "half a pixel left" } else { "half a pixel right" },
                SIZE as u64 * SEEDS,
                expected[c]
            );
        }
    }
}
