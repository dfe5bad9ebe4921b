//! Mirror and glass: the directions, Fresnel's equations, and how [`scatter`] chooses.

use glam::Vec3;
use statrs::distribution::{ContinuousCDF, Normal};
use step06_pure_path_tracing::{Surface, fresnel_dielectric, reflect, refract, scatter};
use trax_sim::context::Material;
use trax_sim::rng::TraxRng;

fn close(a: Vec3, b: Vec3) -> bool {
    (a - b).length() < 1e-5
}

/// A direction arriving at the plane z = 0 from above, at angle `theta` from the normal.
fn incoming(theta: f32) -> Vec3 {
    Vec3::new(theta.sin(), 0.0, -theta.cos())
}

#[test]
fn a_mirror_keeps_the_tangent_part_and_flips_the_normal_part() {
    let d = Vec3::new(0.6, 0.0, -0.8);
    assert!(close(reflect(d, Vec3::Z), Vec3::new(0.6, 0.0, 0.8)));
    // the side of the normal does not matter
    assert!(close(reflect(d, -Vec3::Z), Vec3::new(0.6, 0.0, 0.8)));
    // straight in, straight back
    assert!(close(reflect(-Vec3::Z, Vec3::Z), Vec3::Z));
    // any normal: the angle to the normal is kept, the length too
    let n = Vec3::new(1.0, 2.0, 3.0).normalize();
    let d = Vec3::new(-0.3, -0.9, 0.1).normalize();
    let r = reflect(d, n);
    assert!((r.length() - 1.0).abs() < 1e-6);
    assert!((r.dot(n) + d.dot(n)).abs() < 1e-6);
    assert!(close(r - r.dot(n) * n, d - d.dot(n) * n));
}

#[test]
fn refraction_obeys_snells_law() {
    for (eta_i, eta_t) in [(1.0f32, 1.5f32), (1.5, 1.0), (1.0, 2.4), (1.33, 1.0)] {
        for k in 0..20 {
            let theta = k as f32 / 20.0 * std::f32::consts::FRAC_PI_2;
            let d = incoming(theta);
            let critical = if eta_i > eta_t { (eta_t / eta_i).asin() } else { f32::INFINITY };
            match refract(d, Vec3::Z, eta_i / eta_t) {
                None => assert!(theta >= critical - 1e-4, "{eta_i}->{eta_t}: no refraction at {theta}"),
                Some(t) => {
                    assert!(theta <= critical + 1e-4, "{eta_i}->{eta_t}: refraction beyond the critical angle");
                    assert!((t.length() - 1.0).abs() < 1e-5, "not a unit vector: {t}");
                    assert!(t.z < 0.0, "the refracted ray does not cross the surface");
                    // same plane of incidence, and η_i sin θ_i = η_t sin θ_t
                    assert!(t.y.abs() < 1e-6 && t.x >= 0.0);
                    assert!((eta_i * theta.sin() - eta_t * t.x).abs() < 1e-5, "Snell at {theta}: {t}");
                }
            }
        }
    }
    // straight through at normal incidence, whatever the indices
    assert!(close(refract(-Vec3::Z, Vec3::Z, 1.0 / 1.5).unwrap(), -Vec3::Z));
    // just past the critical angle of glass to air (41.8°): totally reflected
    assert!(refract(incoming(42f32.to_radians()), Vec3::Z, 1.5).is_none());
    assert!(refract(incoming(41.5f32.to_radians()), Vec3::Z, 1.5).is_some());
}

#[test]
fn fresnel_at_known_angles() {
    // normal incidence: ((n1 - n2) / (n1 + n2))², the same from both sides
    assert!((fresnel_dielectric(1.0, 1.0, 1.5) - 0.04).abs() < 1e-6);
    assert!((fresnel_dielectric(1.0, 1.5, 1.0) - 0.04).abs() < 1e-6);
    assert!((fresnel_dielectric(1.0, 1.0, 1.33) - (0.33f32 / 2.33).powi(2)).abs() < 1e-6);
    // matched indices: no reflection at any angle
    for c in [0.1f32, 0.5, 0.9] {
        assert!(fresnel_dielectric(c, 1.5, 1.5).abs() < 1e-6);
    }
    // Brewster's angle tan θ = n2 / n1: the p polarisation is not reflected, so F = r_s² / 2,
    // with r_s = (cos θ_i - n cos θ_t) / (cos θ_i + n cos θ_t) and θ_i + θ_t = 90°
    let brewster = 1.5f32.atan();
    let (ci, ct) = (brewster.cos(), brewster.sin());
    let rs = (ci - 1.5 * ct) / (ci + 1.5 * ct);
    assert!((fresnel_dielectric(ci, 1.0, 1.5) - rs * rs / 2.0).abs() < 1e-6);
    // grazing incidence reflects everything; inside glass beyond 41.8° too
    assert!(fresnel_dielectric(0.0, 1.0, 1.5) > 0.999);
    assert_eq!(fresnel_dielectric(42f32.to_radians().cos(), 1.5, 1.0), 1.0);
    // reciprocity: light crossing either way at corresponding angles reflects the same share
    let theta_i = 0.6f32;
    let theta_t = (theta_i.sin() / 1.5).asin();
    assert!((fresnel_dielectric(theta_i.cos(), 1.0, 1.5) - fresnel_dielectric(theta_t.cos(), 1.5, 1.0)).abs() < 1e-6);
    // it rises with the angle, from air onto glass
    let mut previous = 0.0;
    for k in 0..=90 {
        let f = fresnel_dielectric((k as f32).to_radians().cos(), 1.0, 1.5);
        assert!((0.0..=1.0).contains(&f) && f >= previous - 1e-7, "{k}°: {f}");
        previous = f;
    }
}

fn material(illum: i32, ni: f32) -> Material {
    Material { illum, ka: Vec3::ZERO, kd: Vec3::splat(0.3), ks: Vec3::splat(0.9), ni, emission: Vec3::ZERO }
}

#[test]
fn illum_selects_the_surface() {
    for illum in [0, 1, 2, 8, 9, 10] {
        assert_eq!(Surface::of(&material(illum, 1.5)), Surface::Lambertian { kd: Vec3::splat(0.3) });
    }
    for illum in [3, 5] {
        assert_eq!(Surface::of(&material(illum, 1.5)), Surface::Mirror { ks: Vec3::splat(0.9) });
    }
    for illum in [4, 6, 7] {
        assert_eq!(Surface::of(&material(illum, 1.33)), Surface::Dielectric { ior: 1.33 });
        // no usable index: glass
        assert_eq!(Surface::of(&material(illum, 1.0)), Surface::Dielectric { ior: 1.5 });
        assert_eq!(Surface::of(&material(illum, f32::NAN)), Surface::Dielectric { ior: 1.5 });
    }
}

#[test]
fn mirrors_and_diffuse_surfaces_bounce_back_to_the_side_they_were_hit_from() {
    let mut rng = TraxRng::for_pixel_pass(5, 0, 0);
    let d = incoming(0.7);
    let b = scatter(Surface::Mirror { ks: Vec3::splat(0.9) }, d, Vec3::Z, &mut rng);
    assert!(close(b.wi, reflect(d, Vec3::Z)) && b.weight == Vec3::splat(0.9) && !b.transmitted);
    // hit from below (the normal points away from the ray's side): reflected downward
    let b = scatter(Surface::Mirror { ks: Vec3::ONE }, -d, Vec3::Z, &mut rng);
    assert!(b.wi.z < 0.0);
    for from_above in [true, false] {
        let (d, n) = if from_above { (d, Vec3::Z) } else { (-d, Vec3::Z) };
        for _ in 0..1000 {
            let b = scatter(Surface::Lambertian { kd: Vec3::splat(0.25) }, d, n, &mut rng);
            assert!(b.wi.dot(n) * d.dot(n) < 0.0, "a diffuse bounce went through the surface");
            assert!((b.wi.length() - 1.0).abs() < 1e-5 && b.weight == Vec3::splat(0.25));
        }
    }
}

/// Glass chooses reflection with probability F: a binomial count over 200,000 bounces at each
/// of four angles, from outside and from inside, must lie within the two-sided 1 - 0.01/8
/// normal interval (level 0.01 over the eight cases, Bonferroni).
#[test]
fn glass_reflects_a_share_fresnel_of_the_paths() {
    const N: u32 = 200_000;
    let z = Normal::new(0.0, 1.0).unwrap().inverse_cdf(1.0 - 0.01 / 8.0 / 2.0);
    let glass = Surface::Dielectric { ior: 1.5 };
    let mut rng = TraxRng::for_pixel_pass(9, 1, 0);
    for theta_deg in [0.0f32, 30.0, 60.0, 80.0] {
        for outside in [true, false] {
            let theta = theta_deg.to_radians();
            // from outside: arriving from above onto a surface whose outside is up; from inside:
            // the same ray, but the surface's outside is down
            let n = if outside { Vec3::Z } else { -Vec3::Z };
            let (eta_i, eta_t) = if outside { (1.0, 1.5) } else { (1.5, 1.0) };
            let f = fresnel_dielectric(theta.cos(), eta_i, eta_t) as f64;
            let mut reflected = 0u32;
            for _ in 0..N {
                let b = scatter(glass, incoming(theta), n, &mut rng);
                assert_eq!(b.weight, Vec3::ONE);
                if b.transmitted {
                    let t = refract(incoming(theta), Vec3::Z, eta_i / eta_t).unwrap();
                    assert!(close(b.wi, t), "refracted the wrong way: {} against {t}", b.wi);
                } else {
                    assert!(close(b.wi, reflect(incoming(theta), Vec3::Z)));
                    reflected += 1;
                }
            }
            let share = reflected as f64 / N as f64;
            let margin = z * (f * (1.0 - f) / N as f64).sqrt();
            println!(
                "{theta_deg}°, from {}: reflected {share:.5}, Fresnel {f:.5} ± {margin:.5}",
                if outside { "outside" } else { "inside" }
            );
            if f >= 1.0 {
                assert_eq!(reflected, N, "total internal reflection let light through");
            } else {
                assert!((share - f).abs() <= margin.max(1.0 / N as f64), "{theta_deg}°: {share} against {f}");
            }
        }
    }
}
