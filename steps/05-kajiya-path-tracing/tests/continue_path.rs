//! `radiance` and `continue_path` in the furnaces, closed spheres whose image is known in closed
//! form: lit by a point light at the centre, or glowing walls seen with next-event estimation
//! (the checks are in `checks/furnace.rs`, `checks/glowing_sphere.rs` and
//! `checks/direct_light.rs`).

mod checks;

use step05_kajiya_path_tracing::{Kajiya, KajiyaSettings};
use trax_sim::prelude::Kernel;

fn kajiya(settings: KajiyaSettings) -> Box<dyn Kernel> {
    Box::new(Kajiya { settings })
}

#[test]
fn continue_path_adds_kd_of_the_light_at_each_bounce() {
    checks::furnace::each_bounce_adds_kd_of_the_light_before_it(&kajiya);
}

#[test]
fn continue_path_counts_emission_once_with_next_event_estimation() {
    checks::glowing_sphere::emission_counts_once_with_next_event_estimation(&kajiya);
}

#[test]
fn radiance_at_depth_one_shows_only_the_lights_seen_directly() {
    checks::direct_light::depth_one_shows_only_the_lights_seen_directly(&kajiya);
}

#[test]
fn radiance_averages_the_gi_rays_paths() {
    checks::furnace::gi_rays_average_the_indirect_light(&kajiya);
}
