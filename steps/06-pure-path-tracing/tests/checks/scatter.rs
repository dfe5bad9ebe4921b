//! Checks of `scatter(surface, wo, normal, rng)`.

use glam::Vec3;
use step06_pure_path_tracing::Surface;
use trax_sim::rng::TraxRng;
use trax_testkit::{Grid, Summary, sidak, t_quantile};

use super::oracle::{Frame, fresnel, normals, rad, snell_sin_t};
use super::{Cases, Scatter, check_level, close, show};

/// Directions agree to this much in every coordinate.
pub const TOLERANCE: f32 = 1e-5;

/// A mirror: the bounce is the mirror direction of `wo` about the normal (from the oracle: the
/// same angle θ, the azimuth φ + 180°), on `wo`'s side whether the normal given faces `wo` or
/// not, with the weight `ks`, not transmitted. Six normals, both ways, θ from 0° to 85°, three
/// azimuths.
///
/// Catches: the ray's direction passed where `reflect` wants `wo` (the bounce goes into the
/// mirror), a mirror hit from behind reflected through itself, a weight other than `ks`, a
/// reflection flagged as transmitted.
pub fn mirror_reflects_wo_with_weight_ks(scatter: Scatter) {
    let ks = Vec3::new(0.9, 0.5, 0.2);
    let mut cases = Cases::new(
        "scatter",
        format!("Surface::Mirror {{ ks: {} }} does not reflect as a mirror", show(ks)),
        "wo, normal  ->  expected wi, weight, transmitted  got",
    );
    let mut rng = TraxRng::for_pixel_pass(61, 0, 0);
    for n in normals() {
        let frame = Frame::around(n);
        for theta in [0.0, 20.0, 45.0, 70.0, 85.0] {
            for phi in [0.0, 130.0, 250.0] {
                let wo = frame.direction(rad(theta), rad(phi)).as_vec3();
                let expected = frame.direction(rad(theta), rad(phi + 180.0)).as_vec3();
                for normal in [n, -n] {
                    let b = scatter(Surface::Mirror { ks }, wo, normal, &mut rng);
                    let ok = close(b.wi, expected, TOLERANCE) && close(b.weight, ks, 1e-6) && !b.transmitted;
                    cases.case(ok, || {
                        format!(
                            "{}, {}  ->  {}, {}, false  {}, {}, {}",
                            show(wo),
                            show(normal),
                            show(expected),
                            show(ks),
                            show(b.wi),
                            show(b.weight),
                            b.transmitted
                        )
                    });
                }
            }
        }
    }
    cases.finish();
}

/// Lambertian bounces per case of [`lambertian_is_cosine_distributed_on_the_side_of_wo`].
pub const LAMBERTIAN_SAMPLES: usize = 40_000;

/// A Lambertian surface: every bounce is a unit direction on `wo`'s side of the surface (the
/// normal given may face either way), with the weight `kd`, not transmitted; and the directions
/// are cosine-distributed around the normal turned to `wo`: in that normal's frame, `φ` and
/// `cos² θ` are uniform on [0, 2π) x [0, 1]. A chi-square test on 8 x 8 cells of `(φ, cos² θ)`
/// with [`LAMBERTIAN_SAMPLES`] bounces, for two normals hit from either side: four tests at
/// Šidák's share of [`check_level`].
///
/// Catches: the cosine-weighted direction around the normal as given instead of the normal
/// turned to `wo` (a bounce through the surface when it is hit from behind), uniform directions
/// with the weight `kd` (whose pdf does not cancel the cosine), a weight other than `kd`.
pub fn lambertian_is_cosine_distributed_on_the_side_of_wo(scatter: Scatter) {
    let kd = Vec3::new(0.25, 0.5, 0.75);
    let surface = Surface::Lambertian { kd };
    let level = sidak(check_level(), 4);
    let grid = Grid::new((0.0, std::f64::consts::TAU), (0.0, 1.0), 8, 8);
    let mut rng = TraxRng::for_pixel_pass(62, 0, 0);
    for (k, n) in [Vec3::Z, Vec3::new(1.0, 2.0, 3.0).normalize()].into_iter().enumerate() {
        for facing in [true, false] {
            // wo comes from the side `n` faces, or from the other side
            let wo_frame = Frame::around(n);
            let wo = wo_frame.direction(rad(35.0 + 20.0 * k as f64), rad(70.0)).as_vec3();
            let (wo, facing_normal) = if facing { (wo, n) } else { (-wo, -n) };
            let frame = Frame::around(facing_normal);
            let mut cases = Cases::new(
                "scatter",
                format!(
                    "Surface::Lambertian {{ kd: {} }} with wo = {}, normal = {}: a bounce is off",
                    show(kd),
                    show(wo),
                    show(n)
                ),
                "bounce  ->  expected  got",
            );
            let mut points = Vec::with_capacity(LAMBERTIAN_SAMPLES);
            for s in 0..LAMBERTIAN_SAMPLES {
                let b = scatter(surface, wo, n, &mut rng);
                let on_side = b.wi.dot(facing_normal) > 0.0;
                let ok = on_side && (b.wi.length() - 1.0).abs() < 1e-5 && close(b.weight, kd, 1e-6) && !b.transmitted;
                cases.case(ok, || {
                    format!(
                        "{s}  ->  a unit wi with wi · {} > 0, weight {}, not transmitted  wi {} (length {:.6}), weight {}, transmitted {}",
                        show(facing_normal),
                        show(kd),
                        show(b.wi),
                        b.wi.length(),
                        show(b.weight),
                        b.transmitted
                    )
                });
                let (phi, cos_theta) = frame.angles(b.wi.as_dvec3());
                points.push((phi, cos_theta * cos_theta));
            }
            cases.finish();
            let histogram = grid.histogram(points);
            let expected = grid.expected(LAMBERTIAN_SAMPLES as f64, 1, |_, _| 1.0 / std::f64::consts::TAU);
            let test = grid.test(&histogram, &expected, level);
            assert!(
                test.passed(),
                "`scatter`: Surface::Lambertian with wo = {}, normal = {}: the directions are not cosine-distributed around {} ({LAMBERTIAN_SAMPLES} bounces; cells of (φ, cos² θ), expected uniform): {test}",
                show(wo),
                show(n),
                show(facing_normal)
            );
        }
    }
}

/// Glass bounces per case of [`glass_reflects_fresnels_share`].
pub const GLASS_SAMPLES: usize = 100_000;

/// Glass (index 1.5): every bounce is either the mirror direction, not transmitted, or the
/// refracted direction (Snell's law, entering the glass if `wo` is on the normal's side,
/// leaving it otherwise), transmitted, with a grey, finite, non-negative weight; and the mean
/// of the weight over reflections is Fresnel's reflectance `F`, over refractions `1 - F`. That
/// is what any correct choice does (reflect with probability `F` and weight 1, or with
/// probability 1/2 and weight `2F`, ...). For θ of 0°, 30°, 60° and 80°, from outside and from
/// inside (where 60° and 80° are totally reflected), [`GLASS_SAMPLES`] bounces each: two
/// t-tests a case, sixteen at Šidák's share of [`check_level`]; where a mean has no spread (all
/// bounces the same), it must equal its expectation to 1e-6.
///
/// Catches: the indices swapped (refracting as if leaving when entering), Fresnel evaluated at
/// the transmitted angle, the weight multiplied by the share as well as the choice made with it
/// (counting `F` twice), a path that ends under total internal reflection (weight 0), a choice
/// that is not weighted by its probability.
pub fn glass_reflects_fresnels_share(scatter: Scatter) {
    const IOR: f32 = 1.5;
    let level = sidak(check_level(), 16);
    let critical = t_quantile(GLASS_SAMPLES as f64 - 1.0, level);
    let n = Vec3::new(0.2, -0.3, 0.9).normalize();
    let mut rng = TraxRng::for_pixel_pass(63, 0, 0);
    let mut means = Cases::new(
        "scatter",
        format!(
            "Surface::Dielectric {{ ior: {IOR} }}: the weights do not average to Fresnel's shares ({GLASS_SAMPLES} bounces a case, t-tests at level {level:.2e} each, critical |t| {critical:.2})"
        ),
        "wo at θ, from  ->  expected mean weight of reflections, of refractions  got (t)",
    );
    for theta in [0.0, 30.0, 60.0, 80.0] {
        for outside in [true, false] {
            let (eta_i, eta_t) = if outside { (1.0, IOR as f64) } else { (IOR as f64, 1.0) };
            // from outside wo is on the normal's side; from inside, on the other
            let facing = if outside { n } else { -n };
            let frame = Frame::around(facing);
            let wo = frame.direction(rad(theta), rad(40.0)).as_vec3();
            let mirror = frame.direction(rad(theta), rad(220.0)).as_vec3();
            let sin_t = snell_sin_t(rad(theta), eta_i, eta_t);
            let refracted =
                (sin_t < 1.0).then(|| frame.direction(std::f64::consts::PI - sin_t.asin(), rad(220.0)).as_vec3());
            let f = fresnel(rad(theta), eta_i, eta_t);
            let side = if outside { "outside" } else { "inside" };
            let mut bounces = Cases::new(
                "scatter",
                format!(
                    "Surface::Dielectric {{ ior: {IOR} }} with wo = {} from {side} (normal {}): a bounce is neither reflected nor refracted",
                    show(wo),
                    show(n)
                ),
                "bounce  ->  expected  got",
            );
            let (mut reflected, mut transmitted) =
                (Vec::with_capacity(GLASS_SAMPLES), Vec::with_capacity(GLASS_SAMPLES));
            for s in 0..GLASS_SAMPLES {
                let b = scatter(Surface::Dielectric { ior: IOR }, wo, n, &mut rng);
                let w = b.weight;
                let grey = w.is_finite() && w.min_element() >= 0.0 && w.x == w.y && w.y == w.z;
                let direction = if b.transmitted {
                    refracted.is_some_and(|t| close(b.wi, t, TOLERANCE))
                } else {
                    close(b.wi, mirror, TOLERANCE)
                };
                bounces.case(grey && direction, || {
                    let want = match (b.transmitted, refracted) {
                        (false, _) => format!("reflected {}", show(mirror)),
                        (true, Some(t)) => format!("refracted {}", show(t)),
                        (true, None) => "no refraction (total internal reflection)".into(),
                    };
                    format!(
                        "{s}  ->  {want}, a grey weight >= 0  {} {}, weight {}",
                        if b.transmitted { "refracted" } else { "reflected" },
                        show(b.wi),
                        show(w)
                    )
                });
                let w = w.x as f64;
                reflected.push(if b.transmitted { 0.0 } else { w });
                transmitted.push(if b.transmitted { w } else { 0.0 });
            }
            bounces.finish();
            let (r, t) = (Summary::of(reflected), Summary::of(transmitted));
            let judge = |s: &Summary, expected: f64| -> (bool, String) {
                if s.variance == 0.0 {
                    ((s.mean - expected).abs() <= 1e-6, "no spread".into())
                } else {
                    let t = s.t_against(expected);
                    (t.abs() < critical, format!("t = {t:.2}"))
                }
            };
            let (ok_r, why_r) = judge(&r, f);
            let (ok_t, why_t) = judge(&t, 1.0 - f);
            means.row(ok_r && ok_t, || {
                format!(
                    "{theta}°, {side}  ->  {f:.5}, {:.5}  {:.5} ({why_r}), {:.5} ({why_t})",
                    1.0 - f,
                    r.mean,
                    t.mean
                )
            });
        }
    }
    means.finish();
}
