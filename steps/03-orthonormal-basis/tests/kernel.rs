//! The visualisation kernels (provided) on a small Cornell box: what their colours say about
//! `Onb::from_normal` at the box's normals.

mod checks;

use step03_orthonormal_basis::{kernel, kernel_y};

#[test]
fn kernel_colours_show_a_frame_around_the_normal() {
    checks::kernel_colours_show_a_frame_around_the_normal(&kernel, &kernel_y, "Onb::from_normal");
}

#[test]
fn kernel_samples_repeat_the_centre_ray() {
    checks::kernel_samples_repeat_the_centre_ray(&kernel);
}
