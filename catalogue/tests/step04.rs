//! Step 04's checks against the catalogue: every planted mistake fails at least one of them and
//! none of the earlier steps'; every alternative passes them all.
//!
//! "Not blamed on an earlier step" is asserted against the checks of steps 01, 02 and 03. It
//! holds by construction, since those checks call only their own step's functions, which no
//! mutant of this step changes; it is asserted so that it stays so.
//!
//! The checks are listed in `trax_catalogue::step04`; a mutant or alternative runs those that
//! call a function it changes (the others give the reference's verdict: see `trax_catalogue`'s
//! documentation). Run with `--nocapture` to see which checks catch each mutant, and the table
//! of their levels.

use glam::Vec3;
use step04_hemisphere_sampling::Onb;
use trax_catalogue::step04::checks::warps;
use trax_catalogue::step04::{AoMistake, REFERENCE, Step04, Warps, alternatives, mutants};
use trax_catalogue::{
    Tally, assert_all_accepted, assert_not_blamed_on_steps_before, assert_reference_passes, function,
};

fn warps(warps: Warps) -> Step04 {
    Step04::with_warps(warps)
}

#[test]
fn the_reference_solution_passes_every_check() {
    assert_reference_passes::<Step04>("the reference solution");
}

#[test]
fn every_mutant_is_caught() {
    let mut tally = Tally::new("step 04");
    // the uniform sampler
    tally.caught(&[
        (
            "sample_hemicube_rejection without rejection",
            warps(Warps { hemicube: mutants::hemicube_without_rejection, ..REFERENCE }),
        ),
        (
            "sample_hemicube_rejection in the whole cube",
            warps(Warps { hemicube: mutants::hemicube_whole_cube, ..REFERENCE }),
        ),
        (
            "sample_hemicube_rejection not scaled to length 1",
            warps(Warps { hemicube: mutants::hemicube_unscaled, ..REFERENCE }),
        ),
        (
            "sample_hemicube_rejection accepting the centre",
            warps(Warps { hemicube: mutants::hemicube_accepting_the_centre, ..REFERENCE }),
        ),
        (
            "uniform_hemisphere_pdf as 1/(4π)",
            warps(Warps { uniform_pdf: mutants::uniform_pdf_of_the_sphere, ..REFERENCE }),
        ),
        ("uniform_hemisphere_pdf as 1/π", warps(Warps { uniform_pdf: mutants::uniform_pdf_one_over_pi, ..REFERENCE })),
    ]);
    // the cosine sampler: a student's sample_cosine_hemisphere calls their disc sampler and
    // projection, so a mistake in either is planted in the cosine sampler too, as it would be in
    // the student's code
    tally.caught(&[
        (
            "sample_disc_rejection without rejection",
            warps(Warps {
                disc: mutants::disc_without_rejection,
                cosine: mutants::cosine_from_the_square,
                ..REFERENCE
            }),
        ),
        (
            "sample_disc_rejection in [0, 1)² (a quarter disc)",
            warps(Warps {
                disc: mutants::disc_in_the_unit_square,
                cosine: mutants::cosine_from_the_quarter_disc,
                ..REFERENCE
            }),
        ),
        (
            "sample_disc_rejection keeping the circle (u² + v² <= 1)",
            warps(Warps {
                disc: mutants::disc_keeping_the_circle,
                cosine: mutants::cosine_keeping_the_circle,
                ..REFERENCE
            }),
        ),
        (
            "project_to_hemisphere without the square root (normalised)",
            warps(Warps {
                project: mutants::project_without_sqrt_normalised,
                cosine: mutants::cosine_without_sqrt_normalised,
                ..REFERENCE
            }),
        ),
        (
            "project_to_hemisphere without the square root",
            warps(Warps { project: mutants::project_without_sqrt, cosine: mutants::cosine_without_sqrt, ..REFERENCE }),
        ),
        (
            "project_to_hemisphere without the clamp",
            warps(Warps {
                project: mutants::project_without_clamp,
                cosine: mutants::cosine_without_clamp,
                ..REFERENCE
            }),
        ),
        (
            "sample_cosine_hemisphere with z of the wrong sign",
            warps(Warps { cosine: mutants::cosine_below, ..REFERENCE }),
        ),
        (
            "sample_cosine_hemisphere returning uniform directions",
            warps(Warps { cosine: mutants::cosine_as_uniform, ..REFERENCE }),
        ),
        (
            "cosine_hemisphere_pdf without 1/π",
            warps(Warps { cosine_pdf: mutants::cosine_pdf_without_inv_pi, ..REFERENCE }),
        ),
        (
            "cosine_hemisphere_pdf as cos θ/(2π)",
            warps(Warps { cosine_pdf: mutants::cosine_pdf_over_two_pi, ..REFERENCE }),
        ),
        (
            "cosine_hemisphere_pdf negative below the horizon",
            warps(Warps { cosine_pdf: mutants::cosine_pdf_everywhere, ..REFERENCE }),
        ),
    ]);
    // ambient_visibility
    let ao = Step04::with_ao;
    tally.caught(&[
        ("ambient_visibility scoring cos θ without the pdf", ao(AoMistake::CosineOnly)),
        ("ambient_visibility without the 1/π", ao(AoMistake::WithoutInvPi)),
        ("ambient_visibility with Lambert's cosine twice", ao(AoMistake::CosineTwice)),
        ("ambient_visibility not divided by the number of rays", ao(AoMistake::NotAveraged)),
        ("ambient_visibility with directions left in the local frame", ao(AoMistake::LocalDirection)),
        ("ambient_visibility without the occlusion distance", ao(AoMistake::Unlimited)),
    ]);
    // `hemisphere_direction` is provided (step 03's `to_world`), so no student writes it; its
    // check still has to be able to fail, on the mistake a later step could make with it: a
    // direction left in the local frame, around +z whatever the normal
    tally.caught_by(
        "hemisphere_direction returning the local direction",
        vec![function("hemisphere_direction_carries_directions_to_the_normal", || {
            warps::hemisphere_direction_carries_directions_to_the_normal(
                |_: &Onb, local: Vec3| local,
                Onb::from_normal,
                "hemisphere_direction",
            )
        })],
    );
    tally.print();
    assert_not_blamed_on_steps_before(4, "the mutants of step 04");
}

#[test]
fn every_alternative_passes_every_check() {
    let cases = [
        (
            "sample_hemicube_rejection drawing z first",
            warps(Warps { hemicube: alternatives::hemicube_z_first, ..REFERENCE }),
        ),
        ("uniform directions from z = u1", warps(Warps { hemicube: alternatives::uniform_from_z, ..REFERENCE })),
        ("the disc from r = √u1", warps(Warps { disc: alternatives::disc_polar, ..REFERENCE })),
        (
            "cosine directions from the inverse CDF",
            warps(Warps { cosine: alternatives::cosine_inverse_cdf, ..REFERENCE }),
        ),
        (
            "cosine directions by Malley's method on the concentric disc",
            warps(Warps { cosine: alternatives::cosine_malley_concentric, ..REFERENCE }),
        ),
        ("ambient_visibility with the cosine of the world direction", Step04::with_ao(AoMistake::WorldCosine)),
    ];
    assert_all_accepted(&cases);
}
