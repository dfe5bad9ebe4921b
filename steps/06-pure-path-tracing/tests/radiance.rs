//! `radiance`: whole paths, in renders (see `checks::radiance`).

mod checks;

use step06_pure_path_tracing::radiance;

#[test]
fn radiance_in_a_furnace_without_roulette_sums_the_series() {
    checks::radiance::furnace_without_roulette_sums_the_series(radiance);
}

#[test]
fn radiance_in_a_furnace_with_roulette_glows_with_one_over_one_minus_albedo() {
    checks::radiance::furnace_with_roulette_glows_with_one_over_one_minus_albedo(radiance);
}

#[test]
fn radiance_counts_paths_segments_and_energy() {
    checks::radiance::counts_paths_segments_and_energy(radiance);
}

#[test]
fn radiance_sees_emitters_from_their_front_only() {
    checks::radiance::emitters_shine_from_their_front_only(radiance);
}

#[test]
fn radiance_agrees_with_step_05_on_the_cornell_box() {
    checks::radiance::agrees_with_step_05_on_the_cornell_box(radiance);
}

#[test]
fn radiance_finds_the_caustic_under_the_glass_sphere() {
    checks::radiance::finds_the_caustic_under_the_glass_sphere(radiance);
}
