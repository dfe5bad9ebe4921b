//! `area_light_estimate` and `direct_light_one` against closed forms: Lambert's irradiance of
//! triangle lights, the sum of a point and an area light, step 01's direct light at depth 2
//! (the checks are in `checks/direct_light.rs`).

mod checks;

use step05_kajiya_path_tracing::{Kajiya, KajiyaSettings, radiance};
use trax_sim::prelude::Kernel;

fn kajiya(settings: KajiyaSettings) -> Box<dyn Kernel> {
    Box::new(Kajiya { settings })
}

#[test]
fn area_light_estimate_gives_lamberts_irradiance_of_one_triangle() {
    checks::direct_light::one_triangle_gives_lamberts_irradiance(&kajiya);
}

#[test]
fn area_light_estimate_adds_up_triangles_of_unequal_area() {
    checks::direct_light::unequal_triangles_give_the_sum_of_their_irradiances(&kajiya);
}

#[test]
fn direct_light_one_adds_up_a_point_and_an_area_light() {
    checks::direct_light::a_point_and_an_area_light_add_up(&kajiya);
}

#[test]
fn direct_light_one_at_depth_two_is_step_01s_direct_light() {
    checks::direct_light::depth_two_is_step_01s_direct_light(&radiance, &kajiya);
}
