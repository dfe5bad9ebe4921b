//! The code the step provides around the exercise: the kernels, their settings, and
//! `hemisphere_direction` (step 03's `Onb::to_world`), run on the exercise's functions.

mod checks;

use checks::{occlusion, warps};
use step04_hemisphere_sampling::{COSINE, Onb, UNIFORM, hemisphere_direction};

#[test]
fn kernels_render_the_cornell_box() {
    occlusion::the_kernels_render_the_cornell_box(&COSINE, &UNIFORM);
}

#[test]
fn ao_settings_follow_the_scene_size() {
    occlusion::ao_settings_follow_the_scene_size();
}

#[test]
fn hemisphere_direction_carries_directions_to_the_normal() {
    warps::hemisphere_direction_carries_directions_to_the_normal(
        hemisphere_direction,
        Onb::from_normal,
        "hemisphere_direction",
    );
}
