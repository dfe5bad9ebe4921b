//! `reflect`: the law of reflection (see `checks::reflect`).

mod checks;

use step06_pure_path_tracing::reflect;

#[test]
fn reflect_obeys_the_law_of_reflection() {
    checks::reflect::obeys_the_law_of_reflection(reflect);
}
