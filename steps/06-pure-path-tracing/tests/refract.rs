//! `refract`: Snell's law and total internal reflection (see `checks::refract`).

mod checks;

use step06_pure_path_tracing::refract;

#[test]
fn refract_obeys_snells_law() {
    checks::refract::obeys_snells_law(refract);
}
