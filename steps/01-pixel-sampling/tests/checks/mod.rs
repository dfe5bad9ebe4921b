//! Step 01's checks: each takes the implementation under test, a [`PixelSampling`] (the three
//! functions of the exercise), and panics with a message naming the function, its input, what
//! was expected and what came. The step's test files run them on this crate's functions
//! ([`step01_pixel_sampling::PIXEL_SAMPLING`]); the catalogue runs them on planted mistakes and
//! on other correct solutions. Only crates are used here, so another crate can include this
//! module by path.
//!
//! The oracles are the pixels' footprints (column `j` of `W` covers `[2j/W - 1, 2(j+1)/W - 1)`
//! of the image plane) and the uniform distribution over them, never a formula of the solution.
//!
//! Statistical checks are seeded, so they give the same answer every run. Each of their tests
//! runs at [`level`]: `ALPHA` shared out over all the step's statistical tests by Šidák's
//! correction, so that a correct implementation fails the step's checks, all files together, with
//! probability [`ALPHA`] over the choice of seeds.

#![allow(dead_code)]

pub mod reference_image;

use glam::Vec3;
use step01_pixel_sampling::{PixelSampling, Resolution};
use trax_sim::prelude::*;
use trax_sim::rng::TraxRng;
use trax_sim::scene::{Material, PointLight, Scene, SceneTriangle, View};
use trax_testkit::{Grid, RenderSpec, binomial_p_value, render, sidak};

/// The probability that a correct implementation fails any of the statistical tests below.
pub const ALPHA: f64 = 0.01;

/// How many statistical tests the checks run: 1 in [`pixel_offset_is_uniform_over_the_pixel`],
/// 2 in [`the_kernel_samples_the_whole_pixel`], 2 in
/// [`jittered_offset_is_uniform_within_each_stratum`], 1 in
/// [`reference_image::the_kernel_matches_the_reference_image`].
pub const STATISTICAL_TESTS: usize = 6;

/// The level of each statistical test: Šidák's share of [`ALPHA`].
pub fn level() -> f64 {
    sidak(ALPHA, STATISTICAL_TESTS)
}

/// Image sizes where rounding can bite: odd sizes make `1/W` and the centres inexact in f32, and
/// wide and tall ones tell x from y.
pub const SIZES: [(u32, u32); 9] = [(1, 1), (2, 2), (4, 2), (2, 4), (7, 5), (5, 7), (640, 3), (3, 1000), (1001, 1)];

/// Pixel `c` of `n` spans `[2c/n - 1, 2(c+1)/n - 1)` on the image plane.
pub fn bounds(c: u32, n: u32) -> (f64, f64) {
    (2.0 * c as f64 / n as f64 - 1.0, 2.0 * (c + 1) as f64 / n as f64 - 1.0)
}

/// Uniform numbers from the course's own generator, stream `stream` of `seed`.
fn uniforms(seed: u64, stream: u64) -> TraxRng {
    TraxRng::for_pixel(seed, stream)
}

/// Uniform numbers at the ends of `[0, 1)` and inside it.
const EDGE_U: [f32; 6] = [0.0, 1.0 / 16_777_216.0, 0.25, 0.5, 0.75, 1.0 - 1.0 / 16_777_216.0];

/// An offset `(dx, dy)` as a point of the unit square: `(0, 0)` at the footprint's lower-left
/// corner, `(1, 1)` at its upper-right one.
fn in_footprint(d: (f32, f32), res: &Resolution) -> (f64, f64) {
    let u = (d.0 as f64 / res.inv_width as f64 + 1.0) / 2.0;
    let v = (d.1 as f64 / res.inv_height as f64 + 1.0) / 2.0;
    (u, v)
}

/// `pixel_centre` gives the midpoint of the pixel's footprint, for every pixel of images of
/// several sizes (slide 5). Catches a centre at the pixel's corner (the `+ 1/2` forgotten), rows
/// and columns swapped, width and height swapped, `W/2` rounded down in integers for odd sizes,
/// and a centre that is off by a factor (the `2` forgotten).
pub fn pixel_centre_is_the_middle_of_the_pixel(s: &PixelSampling) {
    for (w, h) in SIZES {
        for i in 0..h {
            for j in 0..w {
                let (x, y) = (s.pixel_centre)(i, j, w, h);
                let ((x0, x1), (y0, y1)) = (bounds(j, w), bounds(i, h));
                let (xm, ym) = ((x0 + x1) / 2.0, (y0 + y1) / 2.0);
                // f32 rounding of a number in (-1, 1): a few units of 1.2e-7
                let tol = 1e-6;
                assert!(
                    (x as f64 - xm).abs() <= tol && (y as f64 - ym).abs() <= tol,
                    "pixel_centre(i = {i}, j = {j}, width = {w}, height = {h}) = ({x}, {y}); expected the middle \
                     of the pixel's footprint x in [{x0}, {x1}), y in [{y0}, {y1}): ({xm}, {ym}), within {tol}"
                );
            }
        }
    }
}

/// `pixel_offset` stays within the pixel's footprint `[-1/W, 1/W] x [-1/H, 1/H]` around the
/// centre for uniform numbers at the ends of `[0, 1)` and inside it, and reaches both edges in
/// each axis (slides 7-8). Catches the `- 0.5` forgotten (offsets up to `2/W`, into the next
/// pixel), the `2` forgotten (only the middle half of the pixel), and `1/W` and `1/H` swapped.
pub fn pixel_offset_stays_in_the_pixel(s: &PixelSampling) {
    for (w, h) in SIZES {
        let res = Resolution::new(w, h);
        let (iw, ih) = (res.inv_width, res.inv_height);
        let (mut lo, mut hi) = ((f32::INFINITY, f32::INFINITY), (f32::NEG_INFINITY, f32::NEG_INFINITY));
        for u1 in EDGE_U {
            for u2 in EDGE_U {
                let (dx, dy) = (s.pixel_offset)(u1, u2, iw, ih);
                // rounding may touch the far edge; keep_in_pixel moves such a point back
                let (tx, ty) = (iw * (1.0 + 1e-6), ih * (1.0 + 1e-6));
                assert!(
                    (-tx..=tx).contains(&dx) && (-ty..=ty).contains(&dy),
                    "pixel_offset(u1 = {u1}, u2 = {u2}, inv_width = {iw}, inv_height = {ih}) = ({dx}, {dy}); expected \
                     an offset in the pixel's footprint [-{iw}, {iw}] x [-{ih}, {ih}] ({w}x{h} image)"
                );
                lo = (lo.0.min(dx), lo.1.min(dy));
                hi = (hi.0.max(dx), hi.1.max(dy));
            }
        }
        // u within 2^-24 of both ends: the offsets come within a thousandth of both edges
        let reach = |v: f32, edge: f32| (v - edge).abs() <= 1e-3 * edge.abs();
        assert!(
            reach(lo.0, -iw) && reach(hi.0, iw) && reach(lo.1, -ih) && reach(hi.1, ih),
            "pixel_offset with inv_width = {iw}, inv_height = {ih} and u1, u2 in {EDGE_U:?}: offsets span \
             [{}, {}] x [{}, {}]; expected them to reach the footprint's edges, [-{iw}, {iw}] x [-{ih}, {ih}]",
            lo.0,
            hi.0,
            lo.1,
            hi.1
        );
    }
}

/// `pixel_offset` of independent uniform numbers is uniform over the footprint: Pearson's
/// chi-square test of 2^20 offsets of a 7x5 image's pixel on 16x16 cells, at [`level`]. Catches
/// one number used for both axes (every offset on the diagonal), offsets that cover only part of
/// the pixel, and any warp of the uniform numbers (a square, a missing scale).
pub fn pixel_offset_is_uniform_over_the_pixel(s: &PixelSampling) {
    const N: usize = 1 << 20;
    let res = Resolution::new(7, 5);
    let grid = Grid::unit_square(16);
    let mut rng = uniforms(7, 0);
    let points = (0..N).map(|_| {
        let (u1, u2) = (rng.next_f32(), rng.next_f32());
        in_footprint((s.pixel_offset)(u1, u2, res.inv_width, res.inv_height), &res)
    });
    let h = grid.histogram(points);
    let expected = grid.expected(N as f64, 1, |_, _| 1.0);
    let r = grid.test(&h, &expected, level());
    assert!(
        r.passed(),
        "pixel_offset(u1, u2, inv_width = 1/7, inv_height = 1/5) for {N} pairs of uniform numbers: expected \
         offsets uniform over the pixel's footprint (u across the pixel from left to right, v from bottom to top); \
         {r}"
    );
}

/// A strip of the plane z = -1, `x` in `[x0, x1]` and `y` in `[y0, y1]`.
fn rect(x0: f32, x1: f32, y0: f32, y1: f32, material: u32) -> [SceneTriangle; 2] {
    let p = |x: f32, y: f32| Vec3::new(x, y, -1.0);
    SceneTriangle::quad(p(x0, y0), p(x1, y0), p(x1, y1), p(x0, y1), material)
}

/// The camera at the origin looks down -z at the plane z = -1, where the image-plane point
/// `(x, y)` is the world point `(x, y, -1)`. The plane is black, except for a white emitter over
/// `x < edge` (`vertical`) or `y < edge`.
fn edge_scene(edge: f32, vertical: bool) -> Scene {
    let (lit, dark) = if vertical {
        (rect(-5.0, edge, -5.0, 5.0, 0), rect(edge, 5.0, -5.0, 5.0, 1))
    } else {
        (rect(-5.0, 5.0, -5.0, edge, 0), rect(-5.0, 5.0, edge, 5.0, 1))
    };
    let emitter = |name: &str, emission: Vec3| Material {
        name: name.into(),
        ka: Vec3::ZERO,
        kd: Vec3::ZERO,
        ks: Vec3::ZERO,
        emission,
        ..Material::default_grey()
    };
    Scene::in_memory(
        [lit, dark].concat(),
        vec![emitter("white", Vec3::ONE), emitter("black", Vec3::ZERO)],
        View::pinhole(Vec3::ZERO, Vec3::NEG_Z, Vec3::Y, 1.0),
        PointLight { position: Vec3::new(0.0, 0.0, 5.0), intensity: Vec3::ONE },
    )
}

/// Step 01's kernel, built from `s`, shows what covers the pixel where its one sample lands: on
/// a 32x32 image of a white emitter next to a black surface, pixels wholly on either side are
/// exactly 1 or 0, and a pixel the edge crosses at a quarter (or three quarters) of its width is
/// lit in that share of the renders (8 seeds, 256 pixels an edge; exact binomial test at
/// [`level`], once for a vertical edge and once for a horizontal one). The oracle is the pixel's
/// known footprint on the plane z = -1. Catches every sample in the far half of the pixel (the
/// `- 0.5` forgotten), samples confined to the middle of the pixel (the `2` forgotten), and
/// centres or offsets that mix up x and y.
pub fn the_kernel_samples_the_whole_pixel(s: &PixelSampling) {
    const SIZE: u32 = 32;
    const SEEDS: u64 = 8;
    // column 20 spans x in [0.25, 0.3125): the edge at a quarter of it; row 9 spans
    // y in [-0.4375, -0.375): the edge at three quarters of it
    for (vertical, line, edge, share) in [(true, 20u32, 0.265625f32, 0.25), (false, 9, -0.390625, 0.75)] {
        let scene = edge_scene(edge, vertical);
        let (mut lit, mut trials) = (0u64, 0u64);
        for seed in 1..=SEEDS {
            let (fb, _) = render(&scene, &RenderSpec::square(SIZE).seed(seed), s);
            for i in 0..SIZE {
                for j in 0..SIZE {
                    let (along, px) = (if vertical { j } else { i }, Pixel { i, j });
                    let v = fb[(i * SIZE + j) as usize];
                    let expected = match along.cmp(&line) {
                        std::cmp::Ordering::Less => Some(Vec3::ONE),
                        std::cmp::Ordering::Greater => Some(Vec3::ZERO),
                        std::cmp::Ordering::Equal => None,
                    };
                    match expected {
                        Some(e) => assert!(
                            v == e,
                            "step 01's kernel (one sample of pixel_centre + pixel_offset a pixel), {SIZE}x{SIZE}, \
                             seed {seed}: pixel {px:?} lies wholly on the {} side of the edge at {} = {edge}, \
                             expected {e}, got {v}",
                            if e == Vec3::ONE { "white" } else { "black" },
                            if vertical { "x" } else { "y" },
                        ),
                        None => {
                            assert!(
                                v == Vec3::ONE || v == Vec3::ZERO,
                                "step 01's kernel, seed {seed}: pixel {px:?} is {v}; one sample sees white or black"
                            );
                            lit += (v == Vec3::ONE) as u64;
                            trials += 1;
                        }
                    }
                }
            }
        }
        let p = binomial_p_value(lit, trials, share);
        assert!(
            p > level(),
            "step 01's kernel (pixel_centre + pixel_offset): the {} edge at {} = {edge} covers {share} of the pixels \
             of {} {line}, so a uniform sample sees white with probability {share}; {lit} of {trials} samples did \
             (expected about {:.0}; two-sided binomial p = {p:.2e}, level {:.2e})",
            if vertical { "vertical" } else { "horizontal" },
            if vertical { "x" } else { "y" },
            if vertical { "column" } else { "row" },
            share * trials as f64,
            level()
        );
    }
}

/// The stratum `(column, row)` of `k x k` that the unit-square point `(u, v)` falls in, and the
/// point's position inside it, each in `[0, 1]`.
fn stratum_of((u, v): (f64, f64), k: u32) -> ((u32, u32), (f64, f64)) {
    let kf = k as f64;
    let (sx, sy) = (((u * kf).floor() as u32).min(k - 1), ((v * kf).floor() as u32).min(k - 1));
    ((sx, sy), (u * kf - sx as f64, v * kf - sy as f64))
}

/// Jittered sampling gives each of the `k x k` strata exactly one of the indices `0..k²`, and
/// keeps sample `index` inside its stratum whatever the uniform numbers (at the ends of `[0, 1)`
/// and 64 random pairs an index), for `k` from 1 to 16 (slide 3). Which index gets which stratum
/// is free. Catches strata indexed wrongly (one stratum for two indices, another for none: both
/// coordinates from `index % k`, or a row length other than `k`), and points that leave their
/// stratum (the uniform numbers not shrunk to the stratum, or the strata not shrunk to the
/// pixel).
pub fn jittered_offset_gives_each_stratum_one_sample(s: &PixelSampling) {
    for (w, h) in [(7, 5), (640, 3)] {
        let res = Resolution::new(w, h);
        let (iw, ih) = (res.inv_width, res.inv_height);
        for k in [1u32, 2, 3, 4, 5, 16] {
            let call = |index: u32, u1: f32, u2: f32| (s.jittered_offset)(index, k, u1, u2, iw, ih);
            let describe = |index: u32, u1: f32, u2: f32| {
                format!(
                    "jittered_offset(index = {index}, k = {k}, u1 = {u1}, u2 = {u2}, inv_width = {iw}, inv_height = {ih})"
                )
            };
            // the stratum of each index, from the middle of its uniform square
            let mut owner: Vec<Option<u32>> = vec![None; (k * k) as usize];
            let mut stratum = Vec::new();
            for index in 0..k * k {
                let d = call(index, 0.5, 0.5);
                let ((sx, sy), _) = stratum_of(in_footprint(d, &res), k);
                let cell = (sy * k + sx) as usize;
                if let Some(other) = owner[cell] {
                    let empty: Vec<(u32, u32)> =
                        (0..k * k).filter(|&c| owner[c as usize].is_none()).map(|c| (c % k, c / k)).collect();
                    panic!(
                        "{} = {d:?} lands in stratum (column {sx}, row {sy}) of {k}x{k}, as index {other} does; expected \
                         one index a stratum (strata with no index so far: {empty:?})",
                        describe(index, 0.5, 0.5)
                    );
                }
                owner[cell] = Some(index);
                stratum.push((sx, sy));
            }
            // every index stays in its stratum
            let mut rng = uniforms(11, k as u64);
            for index in 0..k * k {
                let edges = EDGE_U.iter().flat_map(|&a| EDGE_U.iter().map(move |&b| (a, b)));
                let random: Vec<(f32, f32)> = (0..64).map(|_| (rng.next_f32(), rng.next_f32())).collect();
                for (u1, u2) in edges.chain(random) {
                    let d = call(index, u1, u2);
                    let (u, v) = in_footprint(d, &res);
                    let (sx, sy) = stratum[index as usize];
                    // a stratum's edges, widened by rounding (a millionth of the pixel)
                    let inside =
                        |t: f64, c: u32| t >= c as f64 / k as f64 - 1e-6 && t <= (c + 1) as f64 / k as f64 + 1e-6;
                    assert!(
                        inside(u, sx) && inside(v, sy),
                        "{} = {d:?}, at ({u:.6}, {v:.6}) of the pixel (0 to 1 across, left to right and bottom to \
                         top); expected it inside the stratum of index {index}, (column {sx}, row {sy}) of {k}x{k}, \
                         where u1 = u2 = 0.5 put it",
                        describe(index, u1, u2)
                    );
                }
            }
        }
    }
}

/// Jittered samples are uniform inside their strata: the position of each sample within its
/// stratum, pooled over the `k²` strata and 4096 pixels' random streams, must be uniform on the
/// unit square (Pearson's chi-square on 8x8 cells, at [`level`], for `k` = 3 and 4). Catches
/// samples at the strata's centres (no randomness: the check of one sample a stratum cannot see
/// it), one uniform number used for both axes inside the stratum, and any warp of the uniform
/// numbers within the stratum.
pub fn jittered_offset_is_uniform_within_each_stratum(s: &PixelSampling) {
    const PIXELS: u64 = 4096;
    let res = Resolution::new(7, 5);
    let grid = Grid::unit_square(8);
    for k in [3u32, 4] {
        let mut points = Vec::with_capacity((PIXELS * (k * k) as u64) as usize);
        for pixel in 0..PIXELS {
            let mut rng = uniforms(13 + k as u64, pixel);
            for index in 0..k * k {
                let (u1, u2) = (rng.next_f32(), rng.next_f32());
                let d = (s.jittered_offset)(index, k, u1, u2, res.inv_width, res.inv_height);
                points.push(stratum_of(in_footprint(d, &res), k).1);
            }
        }
        let h = grid.histogram(points.iter().copied());
        let expected = grid.expected(points.len() as f64, 1, |_, _| 1.0);
        let r = grid.test(&h, &expected, level());
        assert!(
            r.passed(),
            "jittered_offset(index, k = {k}, u1, u2, inv_width = 1/7, inv_height = 1/5) for every index of {PIXELS} \
             pixels' uniform numbers: expected each sample's position inside its stratum (u across it, v up it) \
             uniform on the unit square, pooled over the strata; {r}"
        );
    }
}
