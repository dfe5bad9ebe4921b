//! Surfaces that do not emit, seen from their back: the mesh's normal points away from the ray,
//! and a Lambertian surface must still be lit and reflect as it does from the front. The direct
//! light on a floor turned over (Lambert's irradiance) and the bounces in a furnace whose facets
//! face out (the series), in `checks/direct_light.rs` and `checks/furnace.rs`.

mod checks;

use step05_kajiya_path_tracing::{Kajiya, KajiyaSettings};
use trax_sim::prelude::Kernel;

fn kajiya(settings: KajiyaSettings) -> Box<dyn Kernel> {
    Box::new(Kajiya { settings })
}

#[test]
fn direct_light_one_lights_a_floor_seen_from_behind() {
    checks::direct_light::a_floor_seen_from_behind_is_lit_as_from_the_front(&kajiya);
}

#[test]
fn continue_path_bounces_off_a_sphere_seen_from_behind() {
    checks::furnace::a_sphere_seen_from_behind_reflects_as_from_the_front(&kajiya);
}
