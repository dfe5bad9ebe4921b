//! `termination` and its use in the path: the rules one at a time, Russian roulette unbiased in
//! both furnaces, a minimum attenuation biased (the checks are in `checks/light_sampling.rs`,
//! `checks/furnace.rs` and `checks/glowing_sphere.rs`).

mod checks;

use step05_kajiya_path_tracing::{Kajiya, KajiyaSettings, termination};
use trax_sim::prelude::Kernel;

fn kajiya(settings: KajiyaSettings) -> Box<dyn Kernel> {
    Box::new(Kajiya { settings })
}

#[test]
fn termination_rules() {
    checks::light_sampling::termination_rules(&|settings, attenuation, segments, rng| {
        termination(settings, attenuation, segments, rng)
    });
}

#[test]
fn russian_roulette_leaves_the_mean_alone() {
    checks::furnace::russian_roulette_leaves_the_mean_alone(&kajiya);
}

#[test]
fn russian_roulette_keeps_the_glow_of_emitting_walls() {
    checks::glowing_sphere::russian_roulette_keeps_the_glow(&kajiya);
}

#[test]
fn a_minimum_attenuation_loses_light() {
    checks::furnace::a_minimum_attenuation_loses_light(&kajiya);
}
