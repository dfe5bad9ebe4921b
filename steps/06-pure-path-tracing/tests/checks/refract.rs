//! Checks of `refract(wo, n, eta)`.

use super::oracle::{Frame, critical_angle, normals, rad, snell_sin_t};
use super::{Cases, Refract, close, show};

/// Directions agree to this much in every coordinate.
pub const TOLERANCE: f32 = 1e-5;

/// Angles closer than this to a critical angle (degrees) are not tried: there f32 cannot tell
/// "just crosses" from "totally reflected" reliably.
pub const NEAR_CRITICAL: f64 = 0.25;

/// Pairs of indices of refraction (the side of `wo`, the other side) the checks try: air and
/// glass, air and water, air and diamond, both ways, and a boundary the light cannot see.
pub const INDICES: [(f32, f32); 7] =
    [(1.0, 1.5), (1.5, 1.0), (1.0, 1.33), (1.33, 1.0), (1.0, 2.4), (2.4, 1.0), (1.5, 1.5)];

/// Snell's law: for `wo` at the angle θ_i to the normal (on the normal's side) and the azimuth
/// φ, with `eta = η_i / η_t`, the refracted direction is on the other side of the surface at
/// the angle θ_t from `-n` with `η_i sin θ_i = η_t sin θ_t`, at the azimuth φ + 180°, a unit
/// vector; and there is none (`None`) exactly when `sin θ_t` would exceed 1. Tried for the seven
/// pairs of [`INDICES`], six normals, θ_i from 0° to 89° in steps of 5° (and 89°) and three
/// azimuths, and 41.5° and 42° either side of glass's critical angle into air (41.81°); angles
/// within [`NEAR_CRITICAL`] of a critical angle are left out.
///
/// Catches: `eta` inverted (η_t / η_i), total internal reflection not detected (a NaN
/// direction, or a direction made up when none exists), the refracted ray on the wrong side or
/// bent the wrong way, a result that is not of unit length.
pub fn obeys_snells_law(refract: Refract) {
    let mut cases = Cases::new(
        "refract",
        "the refracted direction breaks Snell's law",
        "wo, n, eta = eta_i/eta_t  ->  expected  got",
    );
    let mut thetas: Vec<f64> = (0..18).map(|k| 5.0 * k as f64).collect();
    thetas.extend([41.5, 42.0, 89.0]);
    for (eta_i, eta_t) in INDICES {
        let eta = eta_i / eta_t;
        for n in normals() {
            let frame = Frame::around(n);
            for &theta in &thetas {
                let sin_t = snell_sin_t(rad(theta), eta_i as f64, eta_t as f64);
                if critical_angle(eta_i as f64, eta_t as f64)
                    .is_some_and(|c| (theta - c.to_degrees()).abs() < NEAR_CRITICAL)
                {
                    continue;
                }
                for phi in [0.0, 100.0, 220.0] {
                    let wo = frame.direction(rad(theta), rad(phi)).as_vec3();
                    let expected = (sin_t <= 1.0)
                        .then(|| frame.direction(std::f64::consts::PI - sin_t.asin(), rad(phi + 180.0)).as_vec3());
                    let got = refract(wo, n, eta);
                    let ok = match (expected, got) {
                        (None, None) => true,
                        (Some(e), Some(g)) => close(g, e, TOLERANCE),
                        _ => false,
                    };
                    let text = |d: Option<glam::Vec3>| match d {
                        None => "None (total internal reflection)".to_string(),
                        Some(d) => show(d),
                    };
                    cases.case(ok, || {
                        format!(
                            "{}, {}, {eta:.4} ({eta_i} -> {eta_t}, θ_i = {theta}°)  ->  {}  {}",
                            show(wo),
                            show(n),
                            text(expected),
                            text(got)
                        )
                    });
                }
            }
        }
    }
    cases.finish();
}
