//! The pieces of light sampling, one function at a time: `sample_triangle`, `triangle_pdf`,
//! `emitted`, `choose_light`, `pick_emitter` (the checks are in `checks/light_sampling.rs`).

mod checks;

use step05_kajiya_path_tracing::{choose_light, emitted, pick_emitter, sample_triangle, triangle_pdf};

#[test]
fn sample_triangle_is_uniform() {
    checks::light_sampling::sample_triangle_is_uniform(sample_triangle);
}

#[test]
fn triangle_pdf_is_one_over_the_area() {
    checks::light_sampling::triangle_pdf_is_one_over_the_area(triangle_pdf);
}

#[test]
fn emitted_is_one_sided() {
    checks::light_sampling::emitted_is_one_sided(emitted);
}

#[test]
fn choose_light_reports_its_probability() {
    checks::light_sampling::choose_light_reports_its_probability(choose_light);
}

#[test]
fn pick_emitter_picks_by_area() {
    checks::light_sampling::pick_emitter_picks_by_area(pick_emitter);
}
