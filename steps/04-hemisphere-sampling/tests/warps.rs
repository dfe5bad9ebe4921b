//! The samplers and their pdfs: each sampler's directions (or points) against the density it
//! must have, each pdf against its formula, the projection against its definition.

mod checks;

use checks::warps;
use step04_hemisphere_sampling::{
    cosine_hemisphere_pdf, project_to_hemisphere, sample_cosine_hemisphere, sample_disc_rejection,
    sample_hemicube_rejection, uniform_hemisphere_pdf,
};

#[test]
fn sample_hemicube_rejection_is_uniform_on_the_hemisphere() {
    warps::hemicube_directions_are_uniform_on_the_hemisphere(sample_hemicube_rejection, "sample_hemicube_rejection");
}

#[test]
fn sample_hemicube_rejection_skips_the_centre() {
    warps::hemicube_skips_the_centre(sample_hemicube_rejection, "sample_hemicube_rejection");
}

#[test]
fn uniform_hemisphere_pdf_is_one_over_two_pi_on_the_hemisphere() {
    warps::uniform_pdf_is_one_over_two_pi_on_the_hemisphere(uniform_hemisphere_pdf, "uniform_hemisphere_pdf");
}

#[test]
fn sample_disc_rejection_is_uniform_in_the_unit_disc() {
    warps::disc_points_are_uniform_in_the_unit_disc(sample_disc_rejection, "sample_disc_rejection");
}

#[test]
fn sample_disc_rejection_excludes_the_circle() {
    warps::disc_points_exclude_the_circle(sample_disc_rejection, "sample_disc_rejection");
}

#[test]
fn project_to_hemisphere_lifts_the_point_straight_up() {
    warps::projection_lifts_the_point_straight_up(project_to_hemisphere, "project_to_hemisphere");
}

#[test]
fn project_to_hemisphere_turns_uniform_disc_points_into_cosine_directions() {
    warps::projected_disc_points_follow_the_cosine_density(project_to_hemisphere, "project_to_hemisphere");
}

#[test]
fn sample_cosine_hemisphere_follows_cos_theta_over_pi() {
    warps::cosine_directions_follow_cos_theta_over_pi(sample_cosine_hemisphere, "sample_cosine_hemisphere");
}

#[test]
fn cosine_hemisphere_pdf_is_cos_theta_over_pi() {
    warps::cosine_pdf_is_cos_theta_over_pi(cosine_hemisphere_pdf, "cosine_hemisphere_pdf");
}
