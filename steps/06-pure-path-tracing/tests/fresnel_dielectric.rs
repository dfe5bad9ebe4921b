//! `fresnel_dielectric`: Fresnel's equations (see `checks::fresnel_dielectric`).

mod checks;

use step06_pure_path_tracing::fresnel_dielectric;

#[test]
fn fresnel_dielectric_matches_fresnels_equations() {
    checks::fresnel_dielectric::matches_fresnels_equations(fresnel_dielectric);
}
