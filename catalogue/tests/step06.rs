//! Step 06's checks against the catalogue: every planted mistake fails at least one of them,
//! every alternative passes them all.
//!
//! Run with `--nocapture` to see which checks catch each mutant.

#[path = "../../steps/06-pure-path-tracing/tests/checks/mod.rs"]
mod checks;

use trax_catalogue::step06::{Reference, Student, alternatives as alt, mutants as m};
use trax_catalogue::{assert_accepted, assert_caught, check};

/// Every check of step 06, on the student `S`.
fn all_checks<S: Student>() -> Vec<(&'static str, Box<dyn FnOnce()>)> {
    use checks::{fresnel_dielectric, radiance, reflect, refract, scatter};
    vec![
        check("reflect::obeys_the_law_of_reflection", || reflect::obeys_the_law_of_reflection(S::reflect)),
        check("refract::obeys_snells_law", || refract::obeys_snells_law(S::refract)),
        check("fresnel_dielectric::matches_fresnels_equations", || {
            fresnel_dielectric::matches_fresnels_equations(S::fresnel_dielectric)
        }),
        check("scatter::mirror_reflects_wo_with_weight_ks", || scatter::mirror_reflects_wo_with_weight_ks(S::scatter)),
        check("scatter::lambertian_is_cosine_distributed_on_the_side_of_wo", || {
            scatter::lambertian_is_cosine_distributed_on_the_side_of_wo(S::scatter)
        }),
        check("scatter::glass_reflects_fresnels_share", || scatter::glass_reflects_fresnels_share(S::scatter)),
        check("radiance::furnace_without_roulette_sums_the_series", || {
            radiance::furnace_without_roulette_sums_the_series(S::radiance)
        }),
        check("radiance::furnace_with_roulette_glows_with_one_over_one_minus_albedo", || {
            radiance::furnace_with_roulette_glows_with_one_over_one_minus_albedo(S::radiance)
        }),
        check("radiance::counts_paths_segments_and_energy", || radiance::counts_paths_segments_and_energy(S::radiance)),
        check("radiance::emitters_shine_from_their_front_only", || {
            radiance::emitters_shine_from_their_front_only(S::radiance)
        }),
        check("radiance::agrees_with_step_05_on_the_cornell_box", || {
            radiance::agrees_with_step_05_on_the_cornell_box(S::radiance)
        }),
        check("radiance::finds_the_caustic_under_the_glass_sphere", || {
            radiance::finds_the_caustic_under_the_glass_sphere(S::radiance)
        }),
    ]
}

fn caught<S: Student>(name: &str) {
    assert_caught(name, all_checks::<S>());
}

fn accepted<S: Student>(name: &str) {
    assert_accepted(name, all_checks::<S>());
}

#[test]
fn the_reference_solution_passes_every_check() {
    accepted::<Reference>("the reference solution (the catalogue's copy of scatter and radiance)");
}

#[test]
fn every_mutant_of_the_directions_is_caught() {
    caught::<m::ReflectThroughTheSurface>("reflect: the mirror image through the surface (the normal term's sign)");
    caught::<m::ReflectWithoutTheTwo>("reflect: without the factor 2");
    caught::<m::RefractEtaInverted>("refract: eta inverted (n1/n2 swapped)");
    caught::<m::RefractNanUnderTotalInternalReflection>("refract: total internal reflection not handled (NaN)");
    caught::<m::RefractAnywayUnderTotalInternalReflection>("refract: refracts anyway under total internal reflection");
}

#[test]
fn every_mutant_of_fresnel_is_caught() {
    caught::<m::FresnelIndicesSwappedInSnell>("fresnel_dielectric: the indices swapped in Snell's law");
    caught::<m::FresnelCosinesExchangedInRp>("fresnel_dielectric: the transmitted cosine for the incident one in r_p");
    caught::<m::FresnelSchlick>("fresnel_dielectric: Schlick's approximation");
    caught::<m::FresnelSchlickR0NotSquared>("fresnel_dielectric: Schlick's approximation with r0 not squared");
    caught::<m::FresnelNanUnderTotalInternalReflection>(
        "fresnel_dielectric: total internal reflection not handled (NaN)",
    );
}

#[test]
fn every_mutant_of_scatter_is_caught() {
    caught::<m::MirrorGivenTheRayDirection>("scatter: the mirror given the ray's direction for wo");
    caught::<m::LambertianAroundTheGivenNormal>("scatter: Lambertian around the normal not turned to wo");
    caught::<m::LambertianUniformWeightedKd>("scatter: Lambertian with uniform directions weighted kd");
    caught::<m::GlassIndicesSwapped>("scatter: glass with the indices of refraction swapped");
    caught::<m::GlassFresnelAtTheTransmittedAngle>("scatter: Fresnel at the transmitted angle");
    caught::<m::GlassShareCountedTwice>("scatter: Fresnel's share in the choice and in the weight");
    caught::<m::GlassAbsorbsUnderTotalInternalReflection>("scatter: total internal reflection ends the path");
    caught::<m::GlassHalfAndHalfUnweighted>("scatter: reflect or refract half and half, unweighted");
    caught::<m::GlassAlwaysRefracts>("scatter: glass refracts whenever it can");
}

#[test]
fn every_mutant_of_radiance_is_caught() {
    caught::<m::EmissionFromBothSides>("radiance: emission counted on both sides (two-sided emitters)");
    caught::<m::NextEventEstimationToo>("radiance: next-event estimation added (direct light counted twice)");
    caught::<m::RouletteWithoutDividing>("radiance: Russian roulette without dividing");
    caught::<m::OneSegmentShort>("radiance: one segment short of --ray-depth");
    caught::<m::NewRayFromTheWrongSide>("radiance: the new ray starts on the wrong side");
    caught::<m::RefractedRayFromTheNearSide>("radiance: refracted rays start on the near side");
    caught::<m::BackgroundForEveryEscape>("radiance: the background for every escaped bounce");
    caught::<m::AlwaysLambertian>("radiance: every surface Lambertian (illum ignored)");
}

#[test]
fn every_alternative_passes_every_check() {
    accepted::<alt::ReflectByParts>("reflect from the normal and tangent parts");
    accepted::<alt::RefractByParts>("refract from the tangent part");
    accepted::<alt::FresnelRelativeIndex>("fresnel_dielectric with the relative index eta_t / eta_i");
    accepted::<alt::GlassHalfAndHalf>("scatter: glass half and half, weighted 2F and 2(1 - F)");
    accepted::<alt::LambertianAzimuthFirst>("scatter: the cosine lobe by its inverse CDF, azimuth first");
    accepted::<alt::RouletteBeforeTheBounce>("radiance: Russian roulette before the bounce");
}

/// Provided code, not the student's: `Surface::of` reads the MTL `illum` as the lesson's table
/// says. Tested here, with the instructors' tests, rather than among step 06's, where it would
/// pass before the student has written anything.
#[test]
fn provided_surface_of_follows_the_illum_table() {
    use glam::Vec3;
    use step06_pure_path_tracing::Surface;
    use trax_sim::context::Material;
    let material = |illum: i32, ni: f32| Material {
        illum,
        ka: Vec3::ZERO,
        kd: Vec3::splat(0.3),
        ks: Vec3::splat(0.9),
        ni,
        emission: Vec3::ZERO,
    };
    for illum in [0, 1, 2, 8, 9, 10] {
        assert_eq!(Surface::of(&material(illum, 1.5)), Surface::Lambertian { kd: Vec3::splat(0.3) }, "illum {illum}");
    }
    for illum in [3, 5] {
        assert_eq!(Surface::of(&material(illum, 1.5)), Surface::Mirror { ks: Vec3::splat(0.9) }, "illum {illum}");
    }
    for illum in [4, 6, 7] {
        assert_eq!(Surface::of(&material(illum, 1.33)), Surface::Dielectric { ior: 1.33 }, "illum {illum}");
        // no usable index: glass
        for ni in [1.0, 0.5, f32::NAN] {
            assert_eq!(
                Surface::of(&material(illum, ni)),
                Surface::Dielectric { ior: Surface::DEFAULT_IOR },
                "illum {illum}, Ni {ni}"
            );
        }
    }
}
