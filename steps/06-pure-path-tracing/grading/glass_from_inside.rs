//! Hidden grading tests of glass seen from inside: a path leaving glass (index 1.5) into air
//! refracts by Snell's law below the critical angle (41.8°) and is totally reflected beyond it,
//! and Fresnel's reflectance from inside is 1 beyond it and meets the outside's at normal
//! incidence. Against the independent oracle of the public checks (Fresnel's sine and tangent
//! laws, in f64).

#[path = "../tests/checks/mod.rs"]
mod checks;

use checks::oracle::{Frame, critical_angle, fresnel, rad, snell_sin_t};
use step06_pure_path_tracing::{fresnel_dielectric, refract};

const GLASS: f64 = 1.5;

#[test]
fn leaving_glass_refracts_below_the_critical_angle_and_reflects_beyond() {
    let critical = critical_angle(GLASS, 1.0).unwrap();
    for n in checks::oracle::normals() {
        let frame = Frame::around(n);
        for degrees in [0.0, 10.0, 30.0, 41.0, 42.5, 60.0, 89.0] {
            let theta = rad(degrees);
            let wo = frame.direction(theta, 0.7).as_vec3();
            let wt = refract(wo, n, GLASS as f32);
            if theta < critical - 1e-3 {
                let wt = wt.unwrap_or_else(|| panic!("refract({wo}, {n}, 1.5) at {degrees}° from inside: None, expected a direction (below the critical angle {:.1}°)", critical.to_degrees()));
                let sin_t = snell_sin_t(theta, GLASS, 1.0);
                let got = wt.as_dvec3().cross(-frame.n).length();
                assert!(
                    (got - sin_t).abs() < 1e-4,
                    "refract({wo}, {n}, 1.5) at {degrees}° from inside: sin θ_t = {got}, Snell says {sin_t}"
                );
                assert!(wt.dot(n) < 0.0, "refract from inside at {degrees}°: {wt} stays on wo's side");
            } else if theta > critical + 1e-3 {
                assert_eq!(
                    wt, None,
                    "refract({wo}, {n}, 1.5) at {degrees}° from inside: expected None (total internal reflection)"
                );
            }
        }
    }
}

#[test]
fn fresnel_from_inside_is_total_beyond_the_critical_angle() {
    for degrees in [0.0, 20.0, 40.0, 41.5, 42.0, 60.0, 89.9] {
        let theta = rad(degrees);
        let expected = fresnel(theta, GLASS, 1.0);
        let got = fresnel_dielectric(theta.cos() as f32, GLASS as f32, 1.0) as f64;
        assert!(
            (got - expected).abs() < 1e-4,
            "fresnel_dielectric(cos {degrees}°, 1.5, 1): {got}, expected {expected}"
        );
    }
    let inside = fresnel_dielectric(1.0, 1.5, 1.0);
    let outside = fresnel_dielectric(1.0, 1.0, 1.5);
    assert!(
        (inside - outside).abs() < 1e-6,
        "at normal incidence: {inside} from inside, {outside} from outside; expected the same"
    );
}
