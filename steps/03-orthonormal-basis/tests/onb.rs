//! The basis on hard and random normals, for both constructions. All inputs are fixed or drawn
//! from seeded streams, so every run checks the same vectors.
//!
//! Run with `--nocapture` to see the largest orthonormality error of each family.

use std::f64::consts::PI;

use step03_orthonormal_basis::{Onb, slide_axis, smallest_axis};
use trax_sim::prelude::Vec3;
use trax_sim::rng::TraxRng;

/// The bound on the orthonormality error. f32 rounding alone gives errors near 1e-14.
const MAX_ERROR: f64 = 1e-10;

type Construction = (&'static str, fn(Vec3) -> Onb);

const CONSTRUCTIONS: [Construction; 2] = [("lecture", Onb::from_normal), ("duff", Onb::from_normal_duff)];

fn f64s(v: Vec3) -> [f64; 3] {
    [v.x as f64, v.y as f64, v.z as f64]
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// Duff et al.'s orthonormality error: the mean of the squared deviations of the three
/// squared lengths from 1 and of the three pairwise dot products from 0, in f64.
fn ortho_error(b: &Onb) -> f64 {
    let (x, y, z) = (f64s(b.x), f64s(b.y), f64s(b.z));
    let sq = |t: f64| t * t;
    (sq(dot(x, x) - 1.0) + sq(dot(y, y) - 1.0) + sq(dot(z, z) - 1.0) + sq(dot(x, y)) + sq(dot(y, z)) + sq(dot(z, x)))
        / 6.0
}

fn unit(x: f64, y: f64, z: f64) -> Vec3 {
    let len = (x * x + y * y + z * z).sqrt();
    Vec3::new((x / len) as f32, (y / len) as f32, (z / len) as f32)
}

/// `count` points uniform on the unit sphere: z uniform in [-1, 1], azimuth uniform.
fn random_normals(seed: u64, count: u64) -> Vec<Vec3> {
    (0..count)
        .map(|k| {
            let mut rng = TraxRng::for_pixel(seed, k);
            let z = 1.0 - 2.0 * rng.next_f32() as f64;
            let phi = 2.0 * PI * rng.next_f32() as f64;
            let r = (1.0 - z * z).max(0.0).sqrt();
            unit(r * phi.cos(), r * phi.sin(), z)
        })
        .collect()
}

fn signed_axes() -> Vec<Vec3> {
    vec![Vec3::X, Vec3::NEG_X, Vec3::Y, Vec3::NEG_Y, Vec3::Z, Vec3::NEG_Z]
}

/// Duff et al.'s hard cases: normals a hair away from -z. `z = -1 + eps` for `eps` from 1e-7 to
/// 1e-3 (geometric steps) at 16 azimuths, and `(x, y, -sqrt(1 - x² - y²))` for tiny `x`, `y`
/// (also mirrored to +z).
fn near_minus_z() -> Vec<Vec3> {
    let mut normals = Vec::new();
    for k in 0..=40 {
        let eps = 1e-7 * 10f64.powf(k as f64 / 10.0);
        let z = -1.0 + eps;
        let r = (1.0 - z * z).sqrt();
        for a in 0..16 {
            let phi = 2.0 * PI * (a as f64 + 0.25) / 16.0;
            normals.push(unit(r * phi.cos(), r * phi.sin(), z));
        }
    }
    let tiny: [f64; 11] = [0.0, 1e-9, -1e-8, 3e-8, -1e-7, 2e-7, 1e-6, -5e-6, 1e-5, -1e-4, 3e-4];
    for &x in &tiny {
        for &y in &tiny {
            let w = (1.0 - x * x - y * y).sqrt();
            normals.push(Vec3::new(x as f32, y as f32, -w as f32));
            normals.push(Vec3::new(x as f32, y as f32, w as f32));
        }
    }
    normals
}

/// ±0.0 in the two small components, ±1 in the third: every combination.
fn signed_zeros() -> Vec<Vec3> {
    let mut normals = Vec::new();
    for axis in 0..3 {
        let (s, t) = ((axis + 1) % 3, (axis + 2) % 3);
        for one in [1.0f32, -1.0] {
            for (a, b) in [(0.0f32, 0.0f32), (0.0, -0.0), (-0.0, 0.0), (-0.0, -0.0)] {
                let mut v = [0.0f32; 3];
                v[axis] = one;
                v[s] = a;
                v[t] = b;
                normals.push(Vec3::from_array(v));
            }
        }
    }
    normals
}

/// Checks every basis of `normals` under both constructions and returns the largest error of
/// each: finite, orthonormal to `MAX_ERROR`, `z` bit for bit `n`, and `x × y = n`.
fn check_family(family: &str, normals: &[Vec3]) -> [f64; 2] {
    assert!(!normals.is_empty());
    let mut worst = [0.0f64; 2];
    for (c, (name, build)) in CONSTRUCTIONS.iter().enumerate() {
        for &n in normals {
            let b = build(n);
            assert!(b.x.is_finite() && b.y.is_finite() && b.z.is_finite(), "{name}: {n:?} gives {b:?}");
            assert_eq!(
                b.z.to_array().map(f32::to_bits),
                n.to_array().map(f32::to_bits),
                "{name}: z is not n for {n:?}"
            );
            let e = ortho_error(&b);
            assert!(e < MAX_ERROR, "{name}: orthonormality error {e:e} for {n:?}: {b:?}");
            let handed = b.x.cross(b.y) - n;
            assert!(handed.abs().max_element() <= 1e-5, "{name}: x × y = {:?}, not {n:?}", b.x.cross(b.y));
            worst[c] = worst[c].max(e);
        }
    }
    println!("{family:>14} ({:>5} normals): max error lecture {:.3e}, duff {:.3e}", normals.len(), worst[0], worst[1]);
    worst
}

#[test]
fn signed_axes_give_orthonormal_frames() {
    check_family("signed axes", &signed_axes());
}

#[test]
fn normals_next_to_minus_z_give_orthonormal_frames() {
    check_family("near -z", &near_minus_z());
}

#[test]
fn signed_zero_components_give_orthonormal_frames() {
    let normals = signed_zeros();
    assert_eq!(normals.len(), 24);
    // The set really holds negative zeros.
    assert!(normals.iter().any(|n| n.x == 0.0 && n.x.is_sign_negative()));
    check_family("signed zeros", &normals);
    check_family("listed zeros", &[Vec3::new(0.0, -0.0, -1.0), Vec3::new(-0.0, 0.0, 1.0), Vec3::new(-0.0, 1.0, 0.0)]);
}

#[test]
fn random_normals_give_orthonormal_frames() {
    check_family("random", &random_normals(3, 10_000));
}

#[test]
fn frames_round_trip_random_vectors() {
    let normals = random_normals(5, 2_000);
    for (name, build) in CONSTRUCTIONS {
        for (k, &n) in normals.iter().enumerate() {
            let b = build(n);
            let mut rng = TraxRng::for_pixel(11, k as u64);
            let mut draw = || 8.0 * rng.next_f32() - 4.0;
            let v = Vec3::new(draw(), draw(), draw());
            let tol = 1e-5 * v.length();
            let back = b.to_local(b.to_world(v));
            assert!((back - v).length() <= tol, "{name}: to_local(to_world({v:?})) = {back:?} for n = {n:?}");
            let back = b.to_world(b.to_local(v));
            assert!((back - v).length() <= tol, "{name}: to_world(to_local({v:?})) = {back:?} for n = {n:?}");
        }
    }
}

#[test]
fn local_axes_map_to_the_frame() {
    let n = unit(0.3, -0.5, 0.8);
    let b = Onb::from_normal(n);
    assert_eq!(b.to_world(Vec3::X), b.x);
    assert_eq!(b.to_world(Vec3::Y), b.y);
    assert_eq!(b.to_world(Vec3::Z), b.z);
    // The normal itself is straight up in the local frame.
    assert!((b.to_local(n) - Vec3::Z).abs().max_element() < 1e-6);
    // A direction sampled above the local xy-plane ends up on the normal's side.
    let up = b.to_world(Vec3::new(0.6, -0.3, 0.1));
    assert!(up.dot(n) > 0.0);
}

#[test]
fn smallest_axis_follows_the_slide_order_on_magnitudes() {
    assert_eq!(smallest_axis(Vec3::new(-0.1, 0.7, -0.7)), Vec3::X);
    assert_eq!(smallest_axis(Vec3::new(0.9, 0.1, -0.4)), Vec3::Y);
    assert_eq!(smallest_axis(Vec3::new(-0.6, -0.8, 0.0)), Vec3::Z);
    assert_eq!(smallest_axis(Vec3::new(-0.6, 0.0, -0.8)), Vec3::Y);
    // Ties: x is chosen only when strictly smallest, then y only when strictly below z.
    assert_eq!(smallest_axis(Vec3::Z), Vec3::Y);
    assert_eq!(smallest_axis(Vec3::NEG_X), Vec3::Z);
    assert_eq!(smallest_axis(Vec3::Y), Vec3::Z);
    assert_eq!(smallest_axis(Vec3::splat(-1.0 / 3f32.sqrt())), Vec3::Z);
}

#[test]
fn smallest_axis_is_never_near_the_normal() {
    // The smallest of three components of a unit vector is at most 1/sqrt(3) in size.
    for n in random_normals(7, 10_000).into_iter().chain(signed_axes()).chain(near_minus_z()) {
        let a = smallest_axis(n);
        assert!(n.dot(a).abs() <= 1.0 / 3f32.sqrt() + 1e-6, "axis {a:?} for {n:?}");
    }
}

#[test]
fn slide_comparison_fails_on_negative_x_normal() {
    let n = Vec3::new(-1.0, 0.0, 0.0);
    // Slide 21 asks whether N.x is below N.y and N.z, signs included: -1 < 0, so it takes the
    // x axis, which is the axis of the LARGEST component in size, parallel to n.
    let a = slide_axis(n);
    assert_eq!(a, Vec3::X);
    assert_eq!(n.cross(a), Vec3::ZERO);
    // Normalising the zero vector is 0 · (1/0) = 0 · inf: every component NaN.
    let x = n.cross(a).normalize();
    assert!(x.x.is_nan() && x.y.is_nan() && x.z.is_nan());
    assert!(n.cross(x).is_nan());

    // Ours compares |components|: 1, 0, 0. x is not strictly the smallest, y is not strictly
    // below z, so it takes z, perpendicular to n, and the frame is exact.
    let a = smallest_axis(n);
    assert_eq!(a, Vec3::Z);
    assert_eq!(n.cross(a).length(), 1.0);
    let b = Onb::from_normal(n);
    assert_eq!(b, Onb { x: Vec3::Y, y: Vec3::NEG_Z, z: n });
}

#[test]
fn slide_comparison_fails_on_every_negative_axis() {
    // The same happens on -y and -z; the positive axes are fine, the slide picks z or y there.
    for n in [Vec3::NEG_X, Vec3::NEG_Y, Vec3::NEG_Z] {
        let a = slide_axis(n);
        assert_eq!(n.cross(a), Vec3::ZERO, "{n:?}");
        assert!(n.cross(a).normalize().is_nan());
    }
    for n in [Vec3::X, Vec3::Y, Vec3::Z] {
        assert!(n.cross(slide_axis(n)).normalize().is_finite(), "{n:?}");
    }
    // Off the axes the slide still picks the most negative component: here the axis is 8°
    // from -n, so the cross product is short and the frame loses accuracy for nothing.
    let n = unit(-0.99, 0.1, 0.1);
    assert_eq!(slide_axis(n), Vec3::X);
    assert!(n.cross(slide_axis(n)).length() < 0.15);
    assert!(n.cross(smallest_axis(n)).length() > 0.99);
}
