//! The reference solutions' kernels that make the reference images of
//! `trax_testkit::references::REFERENCES` (`--bin make-references`).

use trax_sim::prelude::Kernel;

/// The reference solution's kernel the reference image `name` is rendered with (the manifest's
/// [`trax_testkit::references::ReferenceImage::kernel`] describes it). Panics for a name the
/// manifest does not list; the catalogue's tests check that every name it lists has one.
pub fn kernel_of(name: &str) -> &'static dyn Kernel {
    match name {
        "step01-cornell" => &step01_pixel_sampling::PIXEL_SAMPLING,
        "step02-cornell-box" => &step02_box_filter::kernel,
        "step02-cornell-tent" => &step02_box_filter::TENT,
        "step04-cornell-cosine" => &step04_hemisphere_sampling::COSINE,
        "step05-cornell" => &step05_kajiya_path_tracing::KAJIYA,
        "step06-cornell" | "step06-caustics" => &step06_pure_path_tracing::PURE_PATH_TRACER,
        _ => panic!("no kernel for the reference image {name}: add it to trax_catalogue::references::kernel_of"),
    }
}
