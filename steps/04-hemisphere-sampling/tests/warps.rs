//! Statistical tests of the hemisphere samplers, after Nori's warp tests: draw a million
//! directions, count them in cells of the whole sphere, and compare the counts with what the
//! sampler's pdf predicts (Pearson's chi-square test). Every test is seeded, so it gives the
//! same answer on every run; the levels are chosen so that a correct sampler fails with
//! probability `ALPHA` = 1 % over seeds, and a wrong one is caught.
//!
//! Cells are equal-area in `(cos θ, φ)`: the solid angle is `dω = d(cos θ) dφ`, so a grid that is
//! even in `cos θ` and `φ` cuts the sphere into cells of equal solid angle. The number of rows is
//! odd, so that the horizon `cos θ = 0`, where both pdfs have a kink or a jump, runs through the
//! middle of a row instead of along a cell edge, where a rounding error could move samples from
//! one cell to the other. The expected count of a cell is `N ∫_cell pdf dω`, integrated with an
//! 8 x 8 midpoint rule; the rule splits the middle row exactly at the horizon, and both pdfs are
//! linear in `cos θ` on either side of it, so these integrals are exact up to rounding.

use std::f64::consts::TAU;

use glam::Vec3;
use step04_hemisphere_sampling::{
    HemisphereSampler, Onb, cosine_hemisphere_pdf, hemisphere_direction, project_to_hemisphere,
    sample_cosine_hemisphere, sample_disc_rejection, sample_hemicube_rejection, uniform_hemisphere_pdf,
};
use trax_sim::chi2::{ChiSquare, chi_square_test};
use trax_sim::rng::TraxRng;

/// Directions per test.
const SAMPLES: usize = 1_000_000;
/// Rows in `cos θ ∈ [-1, 1]`: odd, so the horizon is no cell edge.
const ROWS: usize = 21;
/// Columns in `φ ∈ [0, 2π)`.
const COLS: usize = 40;
/// Midpoint-rule points per cell side for the expected counts (8 x 8 a cell).
const SUB: usize = 8;
/// Level of the chi-square tests.
const ALPHA: f64 = 0.01;
/// The seed of every stream in this file; each test has its own stream index.
const SEED: u64 = 0x5EED_0004;

const SAMPLERS: [HemisphereSampler; 2] = [HemisphereSampler::Uniform, HemisphereSampler::Cosine];

/// A frame in which directions are binned: `z` is the pole of the grid, `φ` is measured from `x`
/// toward `y`.
#[derive(Clone, Copy)]
struct Frame {
    x: Vec3,
    y: Vec3,
    z: Vec3,
}

impl Frame {
    const AXES: Frame = Frame { x: Vec3::X, y: Vec3::Y, z: Vec3::Z };

    /// A frame around `n` built here by Gram-Schmidt, independently of step 03's [`Onb`], so that
    /// binning in it checks the basis instead of repeating it.
    fn around(n: Vec3) -> Frame {
        let z = n.normalize();
        let x = (Vec3::X - z * z.x).normalize();
        Frame { x, y: z.cross(x), z }
    }

    fn coordinates(&self, d: Vec3) -> Vec3 {
        Vec3::new(d.dot(self.x), d.dot(self.y), d.dot(self.z))
    }
}

/// The cell of the direction whose coordinates in the binning frame are `d`.
fn cell(d: Vec3) -> usize {
    let z = (d.z as f64).clamp(-1.0, 1.0);
    let row = (((z + 1.0) / 2.0 * ROWS as f64) as usize).min(ROWS - 1);
    let mut phi = (d.y as f64).atan2(d.x as f64);
    if phi < 0.0 {
        phi += TAU;
    }
    let col = ((phi / TAU * COLS as f64) as usize).min(COLS - 1);
    row * COLS + col
}

/// Counts `SAMPLES` directions of `sample` (world coordinates) per cell of `frame`'s grid.
fn histogram(stream: u64, frame: Frame, mut sample: impl FnMut(&mut TraxRng) -> Vec3) -> Vec<f64> {
    let mut rng = TraxRng::for_pixel(SEED, stream);
    let mut counts = vec![0.0; ROWS * COLS];
    for _ in 0..SAMPLES {
        counts[cell(frame.coordinates(sample(&mut rng)))] += 1.0;
    }
    counts
}

/// `∫_cell pdf dω` for every cell, by the midpoint rule on `SUB x SUB` points of the cell in
/// `(cos θ, φ)`, each standing for a solid angle of `area / SUB²`. `pdf` takes coordinates in the
/// binning frame.
fn cell_integrals(pdf: impl Fn(Vec3) -> f32) -> Vec<f64> {
    let (dz, dphi) = (2.0 / ROWS as f64, TAU / COLS as f64);
    let weight = dz * dphi / (SUB * SUB) as f64;
    let mut integrals = vec![0.0; ROWS * COLS];
    for row in 0..ROWS {
        for col in 0..COLS {
            let mut sum = 0.0;
            for a in 0..SUB {
                let z = -1.0 + dz * (row as f64 + (a as f64 + 0.5) / SUB as f64);
                let s = (1.0 - z * z).max(0.0).sqrt();
                for b in 0..SUB {
                    let phi = dphi * (col as f64 + (b as f64 + 0.5) / SUB as f64);
                    let d = Vec3::new((s * phi.cos()) as f32, (s * phi.sin()) as f32, z as f32);
                    sum += pdf(d) as f64;
                }
            }
            integrals[row * COLS + col] = sum * weight;
        }
    }
    integrals
}

/// The chi-square test of `SAMPLES` directions of `sample`, binned in `frame`, against `pdf`
/// (a function of the coordinates in `frame`).
fn chi_square(
    stream: u64,
    frame: Frame,
    sample: impl FnMut(&mut TraxRng) -> Vec3,
    pdf: impl Fn(Vec3) -> f32,
) -> ChiSquare {
    let observed = histogram(stream, frame, sample);
    let expected: Vec<f64> = cell_integrals(pdf).iter().map(|p| p * SAMPLES as f64).collect();
    chi_square_test(&observed, &expected, ALPHA)
}

#[test]
fn samplers_follow_their_pdf_on_the_whole_sphere() {
    for (k, sampler) in SAMPLERS.into_iter().enumerate() {
        let r = chi_square(k as u64, Frame::AXES, |rng| sampler.sample(rng), |d| sampler.pdf(d));
        println!("{} sampler, around +z: {r}", sampler.name());
        assert!(r.passed(), "{} sampler: {r}", sampler.name());
    }
}

#[test]
fn samplers_follow_their_pdf_around_a_tilted_normal() {
    // Sampled around +z, carried to the frame of n, binned in a frame around n made by this test.
    let n = Vec3::new(0.25, 0.5, 1.0).normalize();
    let onb = Onb::from_normal(n);
    let frame = Frame::around(n);
    for (k, sampler) in SAMPLERS.into_iter().enumerate() {
        let r =
            chi_square(10 + k as u64, frame, |rng| hemisphere_direction(&onb, sampler.sample(rng)), |d| sampler.pdf(d));
        println!("{} sampler, around n = {n}: {r}", sampler.name());
        assert!(r.passed(), "{} sampler around {n}: {r}", sampler.name());
    }
    // The test can tell: directions left around +z (a frame that ignores the normal, 29 degrees
    // off) fail it.
    let sampler = HemisphereSampler::Cosine;
    let r = chi_square(12, frame, |rng| sampler.sample(rng), |d| sampler.pdf(d));
    println!("cosine sampler not carried to n: {r}");
    assert!(!r.passed(), "directions around +z passed as directions around {n}: {r}");
}

#[test]
fn projecting_without_the_square_root_fails_the_test() {
    // A plausible slip: w = 1 - u² - v² instead of its square root, then normalised. The
    // directions still lie on the hemisphere, but too many sit near the horizon.
    let wrong = |rng: &mut TraxRng| {
        let (u, v) = sample_disc_rejection(rng);
        Vec3::new(u, v, 1.0 - u * u - v * v).normalize()
    };
    let r = chi_square(20, Frame::AXES, wrong, cosine_hemisphere_pdf);
    println!("disc projected without the square root, against the cosine pdf: {r}");
    assert!(!r.passed(), "the wrong sampler passed: {r}");
}

#[test]
fn pdfs_integrate_to_one_over_the_sphere() {
    for sampler in SAMPLERS {
        let total: f64 = cell_integrals(|d| sampler.pdf(d)).iter().sum();
        println!("{} pdf integrates to {total:.8}", sampler.name());
        assert!((total - 1.0).abs() < 1e-3, "{} pdf integrates to {total}", sampler.name());
    }
}

#[test]
fn pdfs_have_their_analytic_form() {
    let inv_pi = std::f32::consts::FRAC_1_PI;
    for k in 0..=18 {
        // θ from 0 to 180 degrees in steps of 10, at a few azimuths; at 90 degrees exactly on
        // the horizon (cos 90° in f32 would be -4e-8, just below it)
        let theta = (k as f32 * 10.0).to_radians();
        let (sin, cos) = if k == 9 { (1.0, 0.0) } else { theta.sin_cos() };
        for phi in [0.0f32, 1.0, 2.5, 4.0] {
            let d = Vec3::new(sin * phi.cos(), sin * phi.sin(), cos);
            let (uniform, cosine) = if k <= 9 { (0.5 * inv_pi, cos * inv_pi) } else { (0.0, 0.0) };
            let (u, c) = (uniform_hemisphere_pdf(d), cosine_hemisphere_pdf(d));
            assert!((u - uniform).abs() <= 1e-7, "uniform pdf at θ = {}°: {u}, expected {uniform}", k * 10);
            assert!((c - cosine).abs() <= 1e-7, "cosine pdf at θ = {}°: {c}, expected {cosine}", k * 10);
            assert_eq!(HemisphereSampler::Uniform.pdf(d), u);
            assert_eq!(HemisphereSampler::Cosine.pdf(d), c);
        }
    }
    // on the horizon exactly, and just below it
    assert_eq!(uniform_hemisphere_pdf(Vec3::X), 0.5 * inv_pi);
    assert_eq!(cosine_hemisphere_pdf(Vec3::X), 0.0);
    assert_eq!(uniform_hemisphere_pdf(Vec3::new(1.0, 0.0, -1e-6).normalize()), 0.0);
    assert_eq!(cosine_hemisphere_pdf(Vec3::new(1.0, 0.0, -1e-6).normalize()), 0.0);
    assert_eq!(cosine_hemisphere_pdf(Vec3::Z), inv_pi);
}

/// Draws `SAMPLES` directions, checks each is a unit vector of the upper hemisphere, and returns
/// the mean of `z`.
fn mean_z(stream: u64, mut sample: impl FnMut(&mut TraxRng) -> Vec3) -> f64 {
    let mut rng = TraxRng::for_pixel(SEED, stream);
    let mut sum = 0.0;
    for _ in 0..SAMPLES {
        let d = sample(&mut rng);
        assert!((d.length() - 1.0).abs() < 1e-5, "{d} has length {}", d.length());
        assert!(d.z >= 0.0, "{d} is below the horizon");
        sum += d.z as f64;
    }
    sum / SAMPLES as f64
}

#[test]
fn directions_are_unit_vectors_with_the_expected_mean_height() {
    // z = cos θ is uniform on [0, 1] for uniform directions (Archimedes' hat-box theorem):
    // mean 1/2, variance 1/12. For cosine-weighted ones its density is 2z: mean 2/3,
    // variance 1/2 - 4/9 = 1/18. Within 4 standard errors of the mean: a correct sampler
    // fails with probability 6e-5.
    for (stream, sampler, mean, variance) in
        [(30, HemisphereSampler::Uniform, 0.5, 1.0 / 12.0), (31, HemisphereSampler::Cosine, 2.0 / 3.0, 1.0 / 18.0)]
    {
        let m = mean_z(stream, |rng| sampler.sample(rng));
        let se = (variance / SAMPLES as f64).sqrt();
        println!(
            "{} sampler: mean z = {m:.6}, expected {mean:.6}, {:.2} standard errors off",
            sampler.name(),
            (m - mean) / se
        );
        assert!(
            (m - mean).abs() < 4.0 * se,
            "{} sampler: mean z = {m}, expected {mean} ± {}",
            sampler.name(),
            4.0 * se
        );
    }
}

#[test]
fn disc_points_lie_inside_the_unit_disc_and_fill_it_evenly() {
    // 10^5 points; each quadrant and the inner disc of radius 1/√2 (half the area) get half or a
    // quarter of them within 5 standard errors.
    let n = 100_000;
    let mut rng = TraxRng::for_pixel(SEED, 40);
    let (mut inner, mut quadrant) = (0usize, [0usize; 4]);
    for _ in 0..n {
        let (u, v) = sample_disc_rejection(&mut rng);
        let r2 = u * u + v * v;
        assert!(r2 < 1.0, "({u}, {v}) is outside the disc");
        inner += (r2 < 0.5) as usize;
        quadrant[(u < 0.0) as usize * 2 + (v < 0.0) as usize] += 1;
    }
    let check = |count: usize, p: f64| {
        let se = (n as f64 * p * (1.0 - p)).sqrt();
        assert!((count as f64 - n as f64 * p).abs() < 5.0 * se, "{count} of {n}, expected {}", n as f64 * p);
    };
    check(inner, 0.5);
    quadrant.into_iter().for_each(|q| check(q, 0.25));
}

#[test]
fn projection_lands_on_the_unit_hemisphere_and_clamps_the_rim() {
    assert_eq!(project_to_hemisphere(0.0, 0.0), Vec3::Z);
    assert_eq!(project_to_hemisphere(1.0, 0.0), Vec3::X);
    assert_eq!(project_to_hemisphere(0.6, 0.8).z, 0.0);
    // just outside the circle: the radicand is negative, the height is 0, not NaN
    let rim = project_to_hemisphere(0.8, 0.600_001);
    assert_eq!(rim.z, 0.0, "{rim}");
    let p = project_to_hemisphere(0.3, -0.4);
    assert!((p.length() - 1.0).abs() < 1e-6);
    assert!((p.z - 0.75f32.sqrt()).abs() < 1e-6);
}

#[test]
fn hemisphere_direction_is_the_frame_combination() {
    let mut rng = TraxRng::for_pixel(SEED, 50);
    for n in [Vec3::new(0.25, 0.5, 1.0).normalize(), Vec3::NEG_X, Vec3::Y, Vec3::new(-0.3, -0.9, 0.1).normalize()] {
        let onb = Onb::from_normal(n);
        assert!((hemisphere_direction(&onb, Vec3::Z) - n).length() < 1e-6);
        for _ in 0..100 {
            let local = sample_cosine_hemisphere(&mut rng);
            let world = hemisphere_direction(&onb, local);
            let expected = onb.x * local.x + onb.y * local.y + onb.z * local.z;
            assert!((world - expected).length() < 1e-6, "{world} vs {expected}");
            // the angle to the normal is kept
            assert!((world.dot(n) - local.z).abs() < 1e-5);
        }
    }
}

#[test]
fn hemicube_directions_are_unit_even_from_tiny_points() {
    // A source that first offers the centre of the cube (no direction), then a point outside the
    // half-ball, then a valid point: the sampler must skip the first two.
    struct Scripted(Vec<f32>);
    impl trax_sim::rng::Uniform for Scripted {
        fn uniform(&mut self) -> f32 {
            self.0.remove(0)
        }
    }
    let mut src = Scripted(vec![0.5, 0.5, 0.0, 0.99, 0.99, 0.9, 0.75, 0.5, 0.0]);
    let d = sample_hemicube_rejection(&mut src);
    assert!((d - Vec3::X).length() < 1e-6, "{d}");
    assert!(src.0.is_empty());
}
