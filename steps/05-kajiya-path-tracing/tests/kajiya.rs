//! The kernel on the Cornell box: no NaN, depth 1 shows the light alone, slide 32's two ways of
//! spending rays agree (the checks are in `checks/cornell.rs`).

mod checks;

use step05_kajiya_path_tracing::{Kajiya, KajiyaSettings, radiance};
use trax_sim::prelude::Kernel;

fn kajiya(settings: KajiyaSettings) -> Box<dyn Kernel> {
    Box::new(Kajiya { settings })
}

#[test]
fn kajiya_renders_the_box_without_nan_or_infinity() {
    checks::cornell::the_box_renders_without_nan_or_infinity(&kajiya);
}

#[test]
fn radiance_at_depth_one_shows_the_box_light_and_nothing_else() {
    checks::cornell::depth_one_shows_the_light_and_nothing_else(&radiance);
}

#[test]
fn gi_rays_and_more_samples_agree_in_the_box() {
    checks::cornell::gi_rays_and_more_samples_agree_in_the_box(&kajiya, &radiance);
}
