//! Step 05's checks against the catalogue: every planted mistake fails at least one of them,
//! every alternative correct implementation passes them all.
//!
//! The implementations are tables of the step's functions (`Parts`), the reference table with
//! one entry replaced; `PathKernel` renders with a table. The checks are listed in
//! `trax_catalogue::step05`; a mutant or alternative runs those that call a function it changes
//! (the others give the reference's verdict: see `trax_catalogue`'s documentation), and the
//! cases of a test are judged side by side. Run with `--nocapture` to see which checks catch
//! each mutant, and the table of their levels.
//!
//! "Not blamed on an earlier step" is asserted once for all the mutants, against the checks of
//! steps 01 to 04. It holds by construction: a step-05 mutant replaces step-05 functions only,
//! and those checks read only their own step's functions, the same (the reference) for every
//! mutant here, so one run gives every mutant's verdict (the checks are deterministic). It is
//! asserted so that it stays so.

use step05_kajiya_path_tracing::{Kajiya, KajiyaSettings};
use trax_catalogue::step05::{Parts, PathKernel, REFERENCE, alternatives, checks, mutants};
use trax_catalogue::{Tally, assert_all_accepted, assert_not_blamed_on_steps_before, assert_reference_passes};
use trax_sim::prelude::*;
use trax_sim::scene::Scene;

#[test]
fn the_reference_table_renders_what_the_step_renders() {
    // The composed copies must be the step's functions: byte for byte the same image, with
    // both lights, bounces, roulette, a minimum attenuation and several paths a first hit.
    let scene: Scene = load_scene(&ScenePaths {
        model: concat!(env!("CARGO_MANIFEST_DIR"), "/../scenes/cornell/cornell.obj").into(),
        ..Default::default()
    })
    .unwrap_or_else(|e| panic!("the Cornell box: {e}"));
    for settings in
        [KajiyaSettings::DEFAULT, KajiyaSettings { min_attenuation: Some(0.05), roulette_from: Some(1), gi_rays: 3 }]
    {
        let (expected, _) = checks::render(&scene, 16, 4, 8, 3, &Kajiya { settings });
        let (got, _) = checks::render(&scene, 16, 4, 8, 3, &PathKernel { parts: REFERENCE, settings });
        assert!(
            got == expected,
            "the catalogue's reference table renders another image than step 05's Kajiya, {settings:?}"
        );
    }
}

#[test]
fn the_reference_passes_every_check() {
    assert_reference_passes::<Parts>("the reference solution");
}

#[test]
fn every_mutant_is_caught() {
    let cases = [
        (
            "continue_path adding the emission of every vertex on top of next-event estimation",
            Parts { continue_path: mutants::continue_path_adds_emission, ..REFERENCE },
        ),
        (
            "area_light_estimate weighting by the picked triangle's area (the pick's probability forgotten)",
            Parts { area_light_estimate: mutants::area_weighted_by_the_picked_triangle, ..REFERENCE },
        ),
        (
            "direct_light_one not dividing by the probability of the light chosen",
            Parts { direct_light_one: mutants::light_choice_not_divided, ..REFERENCE },
        ),
        (
            "continue_path not dividing a roulette survivor by its survival probability",
            Parts { continue_path: mutants::roulette_not_divided, ..REFERENCE },
        ),
        (
            "direct_light_one without the area light's 1/π (an extra π)",
            Parts { direct_light_one: mutants::area_without_one_over_pi, ..REFERENCE },
        ),
        (
            "area_light_estimate without the light's cosine",
            Parts { area_light_estimate: mutants::area_without_cos_light, ..REFERENCE },
        ),
        (
            "area_light_estimate lighting from the back of a light too",
            Parts { area_light_estimate: mutants::area_two_sided, ..REFERENCE },
        ),
        ("emitted from both sides of a light", Parts { emitted: mutants::emitted_two_sided, ..REFERENCE }),
        (
            "direct_light_one taking the area light's cosine with the mesh's normal, not turned toward the ray",
            Parts { direct_light_one: mutants::direct_light_with_the_mesh_normal, ..REFERENCE },
        ),
        (
            "continue_path bouncing around the mesh's normal, not turned toward the ray",
            Parts { continue_path: mutants::bounce_around_the_mesh_normal, ..REFERENCE },
        ),
        (
            "sample_triangle without the square root",
            Parts { sample_triangle: mutants::sample_triangle_without_sqrt, ..REFERENCE },
        ),
        (
            "pick_emitter comparing the running sums with u, not u times the total area",
            Parts { pick_emitter: mutants::pick_emitter_unscaled, ..REFERENCE },
        ),
        (
            "termination ending the path with probability q instead of keeping it",
            Parts { termination: mutants::roulette_turned_around, ..REFERENCE },
        ),
        (
            "continue_path tracing one bounce past the maximum depth",
            Parts { continue_path: mutants::one_bounce_too_many, ..REFERENCE },
        ),
        (
            "radiance summing the gi_rays paths instead of averaging them",
            Parts { radiance: mutants::gi_rays_summed, ..REFERENCE },
        ),
        (
            "continue_path keeping the attenuation grey (kd's largest channel at each bounce)",
            Parts { continue_path: mutants::attenuation_kept_grey, ..REFERENCE },
        ),
        (
            "triangle_pdf returning the area",
            Parts { triangle_pdf: step05_kajiya_path_tracing::triangle_area, ..REFERENCE },
        ),
    ];
    let mut tally = Tally::new("step 05");
    tally.caught(&cases);
    // a test of the reference-image check itself: a bias of the size it promises to see
    tally.caught_meant(&[(
        "radiance 3 % too bright (a test of the reference-image check)",
        Parts { radiance: mutants::radiance_three_percent_too_bright, ..REFERENCE },
        &["reference_image::kajiya_matches_the_reference_image"][..],
    )]);
    tally.print();
}

#[test]
fn every_alternative_passes_every_check() {
    let cases = [
        (
            "continue_path drawing each bounce's direction before the light sample",
            Parts { continue_path: alternatives::bounce_drawn_before_the_light, ..REFERENCE },
        ),
        (
            "area_light_estimate drawing the point on the triangle before the pick",
            Parts { area_light_estimate: alternatives::triangle_point_before_the_pick, ..REFERENCE },
        ),
        (
            "direct_light_one choosing the light by power, divided by that probability",
            Parts { direct_light_one: alternatives::light_chosen_by_power, ..REFERENCE },
        ),
        (
            "choose_light taking the point light with probability 1/4",
            Parts { choose_light: alternatives::choose_light_one_in_four, ..REFERENCE },
        ),
        ("pick_emitter by a linear search", Parts { pick_emitter: alternatives::pick_emitter_linear, ..REFERENCE }),
        (
            "sample_triangle folding the unit square onto the triangle",
            Parts { sample_triangle: alternatives::sample_triangle_folded, ..REFERENCE },
        ),
    ];
    assert_all_accepted(&cases);
}

#[test]
fn no_mutant_is_blamed_on_an_earlier_step() {
    assert_not_blamed_on_steps_before(5, "every step-05 mutant above");
}
