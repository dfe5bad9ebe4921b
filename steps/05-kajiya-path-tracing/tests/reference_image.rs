//! The path tracer on the Cornell box against the step's reference image (`references/`),
//! block by block: the same picture up to noise (the check is in `checks/reference_image.rs`).

mod checks;

use step05_kajiya_path_tracing::{Kajiya, KajiyaSettings};
use trax_sim::prelude::Kernel;

fn kajiya(settings: KajiyaSettings) -> Box<dyn Kernel> {
    Box::new(Kajiya { settings })
}

#[test]
fn kajiya_matches_the_reference_image() {
    checks::reference_image::kajiya_matches_the_reference_image(&kajiya);
}
