//! Checks of `fresnel_dielectric(cos_i, eta_i, eta_t)`.

use super::oracle::{critical_angle, fresnel, rad};
use super::refract::{INDICES, NEAR_CRITICAL};
use super::{Cases, Fresnel};

/// Reflectances agree to this much (f32 arithmetic on numbers in [0, 1]).
pub const TOLERANCE: f64 = 1e-5;

/// Fresnel's equations: the reflectance at every whole degree from 0° to 89°, and at grazing
/// incidence (`cos_i = 0`), for the pairs of indices of [`INDICES`], against Fresnel's sine and
/// tangent laws evaluated in f64. Among them: 0.04 at normal incidence on glass from either
/// side, 0 for matched indices, Brewster's angle (where the p polarisation is not reflected), 1
/// beyond the critical angle, and 1 at grazing incidence. Angles within [`NEAR_CRITICAL`] of a
/// critical angle are left out: there the reflectance rises to 1 with an infinite slope.
///
/// Catches: the indices swapped (η_t / η_i in Snell's law), the cosine of the transmitted angle
/// where the incident one belongs (or the reverse) in one polarisation, a missing square or
/// average, total internal reflection not handled (a NaN or a value below 1 beyond the critical
/// angle), and Schlick's approximation, which the lesson does not ask for (it is off by up to 0.02 on glass
/// at 60°-80°), with its `r0` right or wrong.
pub fn matches_fresnels_equations(fresnel_dielectric: Fresnel) {
    let mut cases = Cases::new(
        "fresnel_dielectric",
        "the reflectance differs from Fresnel's equations",
        "cos_i (θ_i), eta_i, eta_t  ->  expected  got",
    );
    for (eta_i, eta_t) in INDICES {
        let critical = critical_angle(eta_i as f64, eta_t as f64).map(f64::to_degrees);
        let mut inputs: Vec<(f32, f64)> = Vec::new();
        for degrees in 0..90 {
            let theta = degrees as f64;
            if critical.is_some_and(|c| (theta - c).abs() < NEAR_CRITICAL) {
                continue;
            }
            inputs.push((rad(theta).cos() as f32, theta));
        }
        inputs.push((0.0, 90.0));
        for (cos_i, degrees) in inputs {
            // the angle of the f32 cosine actually passed, so that rounding the input costs nothing
            let theta = (cos_i as f64).acos();
            let expected = fresnel(theta, eta_i as f64, eta_t as f64);
            let got = fresnel_dielectric(cos_i, eta_i, eta_t);
            cases.case((got as f64 - expected).abs() <= TOLERANCE, || {
                format!("{cos_i:.7} ({degrees}°), {eta_i}, {eta_t}  ->  {expected:.7}  {got:.7}")
            });
        }
    }
    cases.finish();
}
