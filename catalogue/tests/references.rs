//! The reference images against what their checks promise: every image of
//! `trax_testkit::references::REFERENCES` has a reference solution's kernel to make it, and the
//! smallest shift of a block's mean its check detects half the time, at the level of the
//! step's check, is at most the manifest's `detects` (computed from the shipped standard
//! errors, with the check's own render as noisy as the samples say: see
//! `ReferenceImage::predicted`).

use trax_catalogue::references::kernel_of;
use trax_catalogue::{step01, step02, step04, step05, step06};
use trax_testkit::image_check::compare;
use trax_testkit::references::REFERENCES;

/// The level each step's image check runs at.
fn level_of(step: &str) -> f64 {
    match step {
        "01-pixel-sampling" => step01::checks::level(),
        "02-box-filter" => step02::checks::level(),
        "04-hemisphere-sampling" => step04::checks::level(),
        "05-kajiya-path-tracing" => step05::checks::level(),
        "06-pure-path-tracing" => step06::checks::check_level(),
        _ => panic!("no level for the reference images of step {step}"),
    }
}

#[test]
fn every_reference_image_has_a_kernel_to_make_it() {
    for r in REFERENCES {
        let _ = kernel_of(r.name);
    }
}

#[test]
fn each_check_detects_the_shift_its_manifest_promises() {
    for r in REFERENCES {
        let reference = r.load().unwrap_or_else(|e| panic!("{e}"));
        let level = level_of(r.step);
        let predicted = r.predicted(&reference, level);
        let d = predicted.detectable().unwrap_or_else(|| panic!("{}: every block black", r.name));
        println!("{} at level {level:.2e}: the check {d}", r.name);
        assert!(
            d.median <= r.detects,
            "{}: the check detects a shift of {:.2} % (median over the blocks), the manifest promises {:.2} %",
            r.name,
            100.0 * d.median,
            100.0 * r.detects
        );
        // and a whole picture shifted by twice the promise fails the comparison
        let brighter = reference.scaled(1.0 + 2.0 * r.detects as f32);
        let student = trax_testkit::image_check::Estimate { se: predicted_se(r, &reference), ..brighter };
        assert!(
            !compare(&student, &reference, r.block, level).passed(),
            "{}: a picture {:.0} % too bright passes",
            r.name,
            200.0 * r.detects
        );
    }
}

/// The standard errors of the check's render: the reference's times √(its samples / the
/// check's).
fn predicted_se(
    r: &trax_testkit::references::ReferenceImage,
    reference: &trax_testkit::image_check::Estimate,
) -> Vec<glam::Vec3> {
    let ratio = (r.reference.total() as f64 / r.student.total() as f64).sqrt() as f32;
    reference.se.iter().map(|&s| s * ratio).collect()
}
