//! Checks of the warps: the two hemisphere samplers, their pdfs, the disc and the projection,
//! and the frame that carries a direction to the normal.
//!
//! Directions are counted in the cells of [`trax_testkit::Grid::directions`]: even in `φ` and
//! `cos θ`, so every cell has the same solid angle (`dω = dφ d(cos θ)`), with an odd number of
//! rows so that the horizon, where both densities jump or bend, runs through the middle of a row
//! and not along a cell edge. The expected counts integrate the true density (written here, not
//! the pdf under test) by the midpoint rule on 8 x 8 points a cell, which splits the middle row
//! at the horizon; both densities are linear in `cos θ` on either side of it, so the integrals
//! are exact up to rounding.

use std::f64::consts::{PI, TAU};

use std::f32::consts::FRAC_1_SQRT_2;

use glam::{DVec3, Vec3};
use step04_hemisphere_sampling::Onb;
use trax_sim::rng::TraxRng;
use trax_testkit::{ChiSquare, Grid};

use super::{Source, level};

// The implementations under test come as closures or functions: a hemisphere sampler is
// `Fn(&mut Source) -> Vec3`, a disc sampler `Fn(&mut Source) -> (f32, f32)`, a pdf (the density
// per steradian at a unit direction) `Fn(Vec3) -> f32`, a projection `Fn(f32, f32) -> Vec3`.

/// Directions (or points) per distribution test.
pub const SAMPLES: usize = 1_000_000;
/// Rows in `cos θ ∈ [-1, 1]` (odd: the horizon is no cell edge) and columns in `φ`.
pub const ROWS: usize = 21;
pub const COLS: usize = 40;
/// Midpoint-rule points per cell side for the expected counts.
pub const SUB: usize = 8;

/// The density of uniform directions on the upper hemisphere, per steradian, at `cos θ`.
pub fn uniform_density(cos_theta: f64) -> f64 {
    if cos_theta >= 0.0 { 1.0 / TAU } else { 0.0 }
}

/// The density of cosine-weighted directions on the upper hemisphere, per steradian.
pub fn cosine_density(cos_theta: f64) -> f64 {
    if cos_theta >= 0.0 { cos_theta / PI } else { 0.0 }
}

/// Why a direction fails what every sampler's direction must be: a finite unit vector (to
/// 1e-5) with `z >= 0`.
fn not_a_hemisphere_direction(d: Vec3) -> Option<String> {
    if !d.is_finite() {
        Some("is not finite".into())
    } else if (d.length() - 1.0).abs() > 1e-5 {
        Some(format!("has length {}: expected a unit vector", d.length()))
    } else if d.z < 0.0 {
        Some(format!("is below the horizon (z = {}): expected z >= 0, the hemisphere around +z", d.z))
    } else {
        None
    }
}

/// Draws `SAMPLES` directions with `draw` (its argument is the sample's index), asserting that
/// each is a unit vector of the upper hemisphere, and returns their histogram on the grid.
fn directions(function: &str, grid: &Grid, mut draw: impl FnMut(usize) -> Vec3) -> trax_testkit::chi2::Histogram {
    let mut points = Vec::with_capacity(SAMPLES);
    for k in 0..SAMPLES {
        let d = draw(k);
        if let Some(why) = not_a_hemisphere_direction(d) {
            panic!("{function}: direction {k} of {SAMPLES} (seed {:#x}) is {d:?}, which {why}", super::SEED);
        }
        points.push(Grid::direction_point(d.as_dvec3()));
    }
    grid.histogram(points)
}

/// The chi-square test of a histogram of directions against `density` (of `cos θ`).
fn test_directions(grid: &Grid, observed: &trax_testkit::chi2::Histogram, density: fn(f64) -> f64) -> ChiSquare {
    let expected = grid.expected(SAMPLES as f64, SUB, |_, cos_theta| density(cos_theta));
    grid.test(observed, &expected, level())
}

fn draw_with(sample: &impl Fn(&mut Source) -> Vec3, source: &mut Source) -> Vec3 {
    source.next_sample();
    sample(source)
}

// ---- Option 1: the hemicube ------------------------------------------------------------------

/// A million directions of the hemicube sampler are unit vectors of the upper hemisphere and
/// uniform over it: Pearson's chi-square test against `1 / (2π)` per steradian, on 21 x 40
/// cells of equal solid angle, at the Šidák level. Any order of drawing the three numbers of a
/// try passes.
///
/// Catches: a sampler that does not reject (normalises every point of the half cube, crowding
/// directions toward the cube's corners), one that draws in the whole cube (directions below
/// the horizon), one that forgets to scale to unit length, `z` drawn in `[-1, 1]`.
pub fn hemicube_directions_are_uniform_on_the_hemisphere(sample: impl Fn(&mut Source) -> Vec3, function: &str) {
    let grid = Grid::directions(ROWS, COLS);
    let mut source = Source::new(1, function);
    let observed = directions(function, &grid, |_| draw_with(&sample, &mut source));
    let r = test_directions(&grid, &observed, uniform_density);
    assert!(
        r.passed(),
        "{function}: {SAMPLES} directions (seed {:#x}) against the uniform density 1/(2π) on the upper hemisphere: {r}",
        super::SEED
    );
    println!("{function}: {r}");
}

/// Offered uniform numbers that are multiples of 1/4, so that with the lecture's mapping
/// (`2u - 1` across, `u` up) a try lands on the half cube's centre `(0, 0, 0)` about once in 64,
/// in whatever order the three numbers are drawn, the hemicube sampler still returns unit
/// vectors of the upper hemisphere (10 000 of them): the centre has no direction and must be
/// drawn again.
///
/// Catches: a sampler that accepts the centre and divides by its zero length (NaN).
pub fn hemicube_skips_the_centre(sample: impl Fn(&mut Source) -> Vec3, function: &str) {
    let mut source = Source::coarse(2, function);
    for k in 0..10_000 {
        let d = draw_with(&sample, &mut source);
        if let Some(why) = not_a_hemisphere_direction(d) {
            panic!(
                "{function}: offered uniform numbers that are multiples of 1/4 (so that a try lands on the half \
                 cube's centre (0, 0, 0) once in 64), returned {d:?} as direction {k}, which {why}; a point at \
                 the centre has no direction and must be drawn again"
            );
        }
    }
}

/// The uniform pdf is `1 / (2π)` on the upper hemisphere (the horizon included) and 0 below it,
/// at 19 angles from the pole to the south pole and 4 azimuths, and integrates to 1 over the
/// sphere.
///
/// Catches: `1 / (4π)` (the whole sphere's), `1 / π`, a pdf that is not 0 below the horizon.
pub fn uniform_pdf_is_one_over_two_pi_on_the_hemisphere(pdf: impl Fn(Vec3) -> f32, function: &str) {
    pdf_has_its_formula(pdf, function, "1/(2π) for z >= 0, 0 below", uniform_density);
}

// ---- Option 2: the disc ----------------------------------------------------------------------

/// A million points of the disc sampler lie inside the open unit disc and are uniform over it:
/// Pearson's test of `(φ, r²)` on 16 x 10 cells (a uniform disc point has `φ` and `r²` uniform
/// and independent) at the Šidák level. Any order of drawing the two numbers passes.
///
/// Catches: a sampler that does not reject (returns points of the whole square, corners
/// included), one that draws in `[0, 1)²` (one quadrant), one that keeps the points it should
/// reject (`< 1` the wrong way round).
pub fn disc_points_are_uniform_in_the_unit_disc(sample: impl Fn(&mut Source) -> (f32, f32), function: &str) {
    let grid = Grid::new((0.0, TAU), (0.0, 1.0), 16, 10);
    let mut source = Source::new(3, function);
    let mut points = Vec::with_capacity(SAMPLES);
    for k in 0..SAMPLES {
        source.next_sample();
        let (u, v) = sample(&mut source);
        let r2 = u * u + v * v;
        assert!(
            u.is_finite() && v.is_finite() && r2 < 1.0,
            "{function}: point {k} of {SAMPLES} (seed {:#x}) is ({u}, {v}), with u² + v² = {r2}: expected a point \
             inside the unit disc, u² + v² < 1",
            super::SEED
        );
        let mut phi = (v as f64).atan2(u as f64);
        if phi < 0.0 {
            phi += TAU;
        }
        points.push((phi, r2 as f64));
    }
    let observed = grid.histogram(points);
    // uniform on the disc: density 1/π per unit area = 1/(2π) per unit of φ · r²
    let expected = grid.expected(SAMPLES as f64, 2, |_, _| 1.0 / TAU);
    let r = grid.test(&observed, &expected, level());
    assert!(
        r.passed(),
        "{function}: {SAMPLES} points (seed {:#x}) against the uniform density on the disc, cells in the angle φ \
         (across) and r² (down): {r}",
        super::SEED
    );
    println!("{function}: {r}");
}

/// Offered uniform numbers that are multiples of 1/4, so that with the lecture's mapping
/// `2u - 1` the square's points on the circle, `(-1, 0)` and `(0, -1)`, come up in one try of
/// eight, the disc sampler returns only points strictly inside the circle (10 000 of them).
/// Points on the circle project onto the horizon, where the cosine pdf is 0.
///
/// Catches: a loop that keeps points with `u² + v² = 1` (`> 1` where slide 25 has `>= 1`).
pub fn disc_points_exclude_the_circle(sample: impl Fn(&mut Source) -> (f32, f32), function: &str) {
    let mut source = Source::coarse(4, function);
    for k in 0..10_000 {
        source.next_sample();
        let (u, v) = sample(&mut source);
        assert!(
            u * u + v * v < 1.0,
            "{function}: offered uniform numbers that are multiples of 1/4, returned ({u}, {v}) as point {k}, with \
             u² + v² = {}: expected a point of the open disc, u² + v² < 1 (slide 25 draws again when u² + v² >= 1)",
            u * u + v * v
        );
    }
}

/// The projection keeps `(u, v)` and lifts it to the unit hemisphere: for disc points on a grid
/// and on the rim, `x = u`, `y = v`, `|p| = 1` (to 1e-6), `z >= 0`; and a point on the circle,
/// or just outside it by rounding, lands on the horizon (`z` finite, at most 1e-3) instead of
/// giving NaN.
///
/// Catches: the height without its square root (`1 - u² - v²`, whether the result is then
/// normalised or not), a height that is not clamped at the rim (NaN), a projection that moves
/// `(u, v)`.
pub fn projection_lifts_the_point_straight_up(project: impl Fn(f32, f32) -> Vec3, function: &str) {
    for a in -20..=20 {
        for b in -20..=20 {
            let (u, v) = (a as f32 / 20.0, b as f32 / 20.0);
            if (u as f64).powi(2) + (v as f64).powi(2) >= 1.0 {
                continue;
            }
            let p = project(u, v);
            let expected_z = (1.0 - (u as f64).powi(2) - (v as f64).powi(2)).sqrt();
            assert!(
                p.is_finite()
                    && (p.x - u).abs() <= 1e-7
                    && (p.y - v).abs() <= 1e-7
                    && (p.length() - 1.0).abs() <= 1e-6
                    && p.z >= 0.0,
                "{function}({u}, {v}) = {p:?}, of length {}: expected the point of the unit hemisphere straight above \
                 (u, v), x = u, y = v, z = √(1 - u² - v²) = {expected_z:.7}",
                p.length()
            );
        }
    }
    for (u, v) in [(1.0f32, 0.0f32), (0.0, -1.0), (0.6, 0.8), (0.8, 0.600_001), (-FRAC_1_SQRT_2, FRAC_1_SQRT_2)] {
        let p = project(u, v);
        assert!(
            p.is_finite() && p.z >= 0.0 && p.z <= 1e-3,
            "{function}({u}, {v}) = {p:?}: (u, v) is on the unit circle or outside it by rounding (u² + v² = {}), \
             expected a point on the horizon (z = 0), never NaN",
            u * u + v * v
        );
    }
}

/// Uniform disc points (drawn here by `r = √u1`, `φ = 2π u2`, not by the code under test)
/// pushed up by the projection are cosine-distributed: a million directions, unit vectors of
/// the upper hemisphere, against `cos θ / π` (chi-square, 21 x 40 cells, Šidák level). The
/// distribution the lecture's slide 27 promises, checked on the projection alone.
///
/// Catches: the height without its square root (normalised afterwards: too many directions
/// near the horizon; not normalised: not unit), any other height.
pub fn projected_disc_points_follow_the_cosine_density(project: impl Fn(f32, f32) -> Vec3, function: &str) {
    let grid = Grid::directions(ROWS, COLS);
    let mut rng = TraxRng::for_pixel(super::SEED, 5);
    let observed = directions(function, &grid, |_| {
        let (u1, u2) = (rng.next_f32() as f64, rng.next_f32() as f64);
        let (r, phi) = (u1.sqrt(), TAU * u2);
        project((r * phi.cos()) as f32, (r * phi.sin()) as f32)
    });
    let r = test_directions(&grid, &observed, cosine_density);
    assert!(
        r.passed(),
        "{function}: {SAMPLES} uniform disc points (seed {:#x}) projected onto the hemisphere, against the cosine \
         density cos θ / π: {r}",
        super::SEED
    );
    println!("{function}: {r}");
}

/// A million directions of the cosine sampler are unit vectors of the upper hemisphere
/// distributed as `cos θ / π` (chi-square, 21 x 40 cells of equal solid angle, Šidák level).
/// Any way of getting that distribution passes: the disc by rejection and the projection, the
/// inverse of the cumulative distribution, Malley's method with a concentric disc.
///
/// Catches: directions below the horizon (`z` of the wrong sign), the projection without its
/// square root, a disc sampler that does not reject, uniform directions where cosine-weighted
/// ones are asked.
pub fn cosine_directions_follow_cos_theta_over_pi(sample: impl Fn(&mut Source) -> Vec3, function: &str) {
    let grid = Grid::directions(ROWS, COLS);
    let mut source = Source::new(6, function);
    let observed = directions(function, &grid, |_| draw_with(&sample, &mut source));
    let r = test_directions(&grid, &observed, cosine_density);
    assert!(
        r.passed(),
        "{function}: {SAMPLES} directions (seed {:#x}) against the cosine density cos θ / π on the upper hemisphere: {r}",
        super::SEED
    );
    println!("{function}: {r}");
}

/// The cosine pdf is `cos θ / π` on the upper hemisphere and 0 below it (at 19 angles and 4
/// azimuths; 0 on the horizon, `1/π` at the pole), and integrates to 1 over the sphere.
///
/// Catches: `cos θ` without the `1/π`, `cos θ / (2π)`, a pdf that is negative below the horizon
/// (`z / π` everywhere), the uniform pdf in its place.
pub fn cosine_pdf_is_cos_theta_over_pi(pdf: impl Fn(Vec3) -> f32, function: &str) {
    pdf_has_its_formula(pdf, function, "cos θ / π for z >= 0, 0 below", cosine_density);
}

/// `pdf` against `density` of `cos θ`: at θ = 0°, 10°, ..., 180° (90° exactly on the horizon,
/// 180° the south pole) and 4 azimuths, within 1e-7; just below the horizon 0; and the integral
/// over the sphere (8 x 8 midpoint points on each of 21 x 40 cells) within 1e-3 of 1.
fn pdf_has_its_formula(pdf: impl Fn(Vec3) -> f32, function: &str, formula: &str, density: fn(f64) -> f64) {
    for k in 0..=18 {
        let theta = (k as f32 * 10.0).to_radians();
        // cos 90° in f32 is -4e-8, just below the horizon: put the 90° direction on it exactly
        let (sin, cos) = if k == 9 { (1.0, 0.0) } else { theta.sin_cos() };
        for phi in [0.0f32, 1.0, 2.5, 4.0] {
            let d = Vec3::new(sin * phi.cos(), sin * phi.sin(), cos);
            let (got, expected) = (pdf(d), density(cos as f64) as f32);
            assert!(
                (got - expected).abs() <= 1e-7,
                "{function}({d:?}) (θ = {}°) = {got}, expected {expected}: the density is {formula}",
                k * 10
            );
        }
    }
    let below = Vec3::new(1.0, 0.0, -1e-6).normalize();
    assert_eq!(pdf(below), 0.0, "{function}({below:?}), just below the horizon: expected 0, the density is {formula}");
    let grid = Grid::directions(ROWS, COLS);
    let total: f64 = grid
        .expected(1.0, SUB, |phi, cos_theta| pdf(Grid::point_direction(phi, cos_theta).as_vec3()) as f64)
        .iter()
        .sum();
    assert!(
        (total - 1.0).abs() < 1e-3,
        "{function} integrates to {total:.6} over the sphere of directions: a pdf must integrate to 1 ({formula})"
    );
}

// ---- Leaving the local frame -----------------------------------------------------------------

/// A frame around `n` made here by Gram-Schmidt from whichever axis is farthest from `n`, in
/// f64: `z = n`, `x` the axis minus its part along `n`, normalised, `y = z × x`.
fn gram_schmidt(n: Vec3) -> (DVec3, DVec3, DVec3) {
    let z = n.as_dvec3().normalize();
    let axis = if z.x.abs() < 0.5 { DVec3::X } else { DVec3::Y };
    let x = (axis - z * z.dot(axis)).normalize();
    (x, z.cross(x), z)
}

/// `direction(&basis(n), local)` carries cosine-distributed local directions (drawn here) to the
/// frame of `n`: for 4 normals, 1000 directions each, the result is a unit vector whose
/// projections on the frame's `x`, `y`, `z` are the local coordinates (to 1e-5), so its angle to
/// `n` is the local angle to +z; and around a tilted normal, a million of them binned in a frame
/// made here by Gram-Schmidt follow `cos θ / π` (chi-square, Šidák level).
///
/// Catches: a direction left in the local frame (around +z, whatever the normal), a direction
/// built from the wrong frame vectors; through `basis`, step 03's frame mistakes.
pub fn hemisphere_direction_carries_directions_to_the_normal(
    direction: impl Fn(&Onb, Vec3) -> Vec3,
    basis: impl Fn(Vec3) -> Onb,
    function: &str,
) {
    let mut rng = TraxRng::for_pixel(super::SEED, 7);
    let mut cosine = move || {
        let (u1, u2) = (rng.next_f32() as f64, rng.next_f32() as f64);
        let (r, phi) = (u1.sqrt(), TAU * u2);
        DVec3::new(r * phi.cos(), r * phi.sin(), (1.0 - u1).sqrt()).as_vec3()
    };
    let tilted = Vec3::new(0.25, 0.5, 1.0).normalize();
    for n in [tilted, Vec3::NEG_X, Vec3::Y, Vec3::new(-0.3, -0.9, 0.1).normalize()] {
        let onb = basis(n);
        for _ in 0..1000 {
            let local = cosine();
            let world = direction(&onb, local);
            let coordinates = Vec3::new(world.dot(onb.x), world.dot(onb.y), world.dot(onb.z));
            assert!(
                (coordinates - local).abs().max_element() <= 1e-5 && (world.length() - 1.0).abs() <= 1e-5,
                "{function}(frame of n = {n:?}: {onb:?}, local {local:?}) = {world:?}: its projections on the \
                 frame's x, y, z are {coordinates:?}, expected the local coordinates {local:?}"
            );
        }
    }
    let onb = basis(tilted);
    let (x, y, z) = gram_schmidt(tilted);
    let grid = Grid::directions(ROWS, COLS);
    let observed = directions(function, &grid, |_| {
        let w = direction(&onb, cosine()).as_dvec3();
        DVec3::new(w.dot(x), w.dot(y), w.dot(z)).as_vec3()
    });
    let r = test_directions(&grid, &observed, cosine_density);
    assert!(
        r.passed(),
        "{function}: {SAMPLES} cosine-distributed local directions carried to the frame of n = {tilted:?} and \
         binned around n (in a frame made by the check) do not follow cos θ / π around n: {r}"
    );
    println!("{function}: {r}");
}
