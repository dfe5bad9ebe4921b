//! `ambient_visibility`: the estimate against answers worked out by hand, and the Cornell box
//! shaded with it.

mod checks;

use checks::occlusion;
use step04_hemisphere_sampling::ambient_visibility;

#[test]
fn ambient_visibility_on_an_open_floor_is_one() {
    occlusion::an_open_floor_sees_everything(&ambient_visibility);
}

#[test]
fn ambient_visibility_next_to_a_wall_is_the_exact_visibility() {
    occlusion::next_to_a_wall_the_estimate_is_the_exact_visibility(&ambient_visibility);
}

#[test]
fn ambient_visibility_shades_the_cornell_box_alike_with_both_samplers() {
    occlusion::both_samplers_shade_the_cornell_box_alike(&ambient_visibility);
}

#[test]
fn ambient_visibility_only_takes_ambient_light_away() {
    occlusion::occlusion_only_takes_ambient_light_away(&ambient_visibility);
}
