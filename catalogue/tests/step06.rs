//! Step 06's checks against the catalogue: every planted mistake fails at least one of them and
//! none of the earlier steps'; every alternative passes them all.
//!
//! "Not blamed on an earlier step" is asserted against the checks of steps 01 to 05, once for
//! all the mutants: it holds by construction, since those checks call only their own step's
//! functions, which no mutant of step 06 changes (and a check is deterministic: the same
//! functions, the same verdict); it is asserted so that it stays so.
//!
//! The checks are listed in `trax_catalogue::step06`; a mutant or alternative runs those that
//! call a function it changes (the others give the reference's verdict: see `trax_catalogue`'s
//! documentation). Run with `--nocapture` to see which checks catch each mutant, and the table
//! of their levels.

use trax_catalogue::step06::{Step06, Student, alternatives as alt, mutants as m};
use trax_catalogue::{Tally, assert_all_accepted, assert_not_blamed_on_steps_before, assert_reference_passes};

/// The case of the student `S`, called `name`.
fn student<S: Student>(name: &str) -> (&str, Step06) {
    (name, Step06::of::<S>())
}

#[test]
fn the_reference_solution_passes_every_check() {
    assert_reference_passes::<Step06>("the reference solution (the catalogue's copy of scatter and radiance)");
}

#[test]
fn every_mutant_is_caught() {
    let cases = [
        // the directions
        student::<m::ReflectThroughTheSurface>(
            "reflect: the mirror image through the surface (the normal term's sign)",
        ),
        student::<m::ReflectWithoutTheTwo>("reflect: without the factor 2"),
        student::<m::RefractEtaInverted>("refract: eta inverted (n1/n2 swapped)"),
        student::<m::RefractNanUnderTotalInternalReflection>("refract: total internal reflection not handled (NaN)"),
        student::<m::RefractAnywayUnderTotalInternalReflection>(
            "refract: refracts anyway under total internal reflection",
        ),
        // fresnel
        student::<m::FresnelIndicesSwappedInSnell>("fresnel_dielectric: the indices swapped in Snell's law"),
        student::<m::FresnelCosinesExchangedInRp>(
            "fresnel_dielectric: the transmitted cosine for the incident one in r_p",
        ),
        student::<m::FresnelSchlick>("fresnel_dielectric: Schlick's approximation"),
        student::<m::FresnelSchlickR0NotSquared>("fresnel_dielectric: Schlick's approximation with r0 not squared"),
        student::<m::FresnelNanUnderTotalInternalReflection>(
            "fresnel_dielectric: total internal reflection not handled (NaN)",
        ),
        // scatter
        student::<m::MirrorGivenTheRayDirection>("scatter: the mirror given the ray's direction for wo"),
        student::<m::LambertianAroundTheGivenNormal>("scatter: Lambertian around the normal not turned to wo"),
        student::<m::LambertianUniformWeightedKd>("scatter: Lambertian with uniform directions weighted kd"),
        student::<m::GlassIndicesSwapped>("scatter: glass with the indices of refraction swapped"),
        student::<m::GlassFresnelAtTheTransmittedAngle>("scatter: Fresnel at the transmitted angle"),
        student::<m::GlassShareCountedTwice>("scatter: Fresnel's share in the choice and in the weight"),
        student::<m::GlassAbsorbsUnderTotalInternalReflection>("scatter: total internal reflection ends the path"),
        student::<m::GlassHalfAndHalfUnweighted>("scatter: reflect or refract half and half, unweighted"),
        student::<m::GlassAlwaysRefracts>("scatter: glass refracts whenever it can"),
        // radiance
        student::<m::EmissionFromBothSides>("radiance: emission counted on both sides (two-sided emitters)"),
        student::<m::NextEventEstimationToo>("radiance: next-event estimation added (direct light counted twice)"),
        student::<m::RouletteWithoutDividing>("radiance: Russian roulette without dividing"),
        student::<m::OneSegmentShort>("radiance: one segment short of --ray-depth"),
        student::<m::NewRayFromTheWrongSide>("radiance: the new ray starts on the wrong side"),
        student::<m::RefractedRayFromTheNearSide>("radiance: refracted rays start on the near side"),
        student::<m::BackgroundForEveryEscape>("radiance: the background for every escaped bounce"),
        student::<m::AlwaysLambertian>("radiance: every surface Lambertian (illum ignored)"),
    ];
    let mut tally = Tally::new("step 06");
    tally.caught(&cases);
    tally.print();
}

#[test]
fn every_alternative_passes_every_check() {
    assert_all_accepted(&[
        student::<alt::ReflectByParts>("reflect from the normal and tangent parts"),
        student::<alt::RefractByParts>("refract from the tangent part"),
        student::<alt::FresnelRelativeIndex>("fresnel_dielectric with the relative index eta_t / eta_i"),
        student::<alt::GlassHalfAndHalf>("scatter: glass half and half, weighted 2F and 2(1 - F)"),
        student::<alt::LambertianAzimuthFirst>("scatter: the cosine lobe by its inverse CDF, azimuth first"),
        student::<alt::RouletteBeforeTheBounce>("radiance: Russian roulette before the bounce"),
    ]);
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

#[test]
fn no_mutant_is_blamed_on_an_earlier_step() {
    assert_not_blamed_on_steps_before(6, "any mutant of step 06");
}
