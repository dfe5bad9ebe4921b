//! `scatter`: the bounce off a mirror, a Lambertian surface and glass (see `checks::scatter`).

mod checks;

use step06_pure_path_tracing::scatter;

#[test]
fn scatter_mirror_reflects_wo_with_weight_ks() {
    checks::scatter::mirror_reflects_wo_with_weight_ks(scatter);
}

#[test]
fn scatter_lambertian_is_cosine_distributed_on_the_side_of_wo() {
    checks::scatter::lambertian_is_cosine_distributed_on_the_side_of_wo(scatter);
}

#[test]
fn scatter_glass_reflects_fresnels_share() {
    checks::scatter::glass_reflects_fresnels_share(scatter);
}
