//! `Onb::to_world` and `Onb::to_local`: coordinates in a frame and in the world, in frames the
//! checks build themselves.

mod checks;

use step03_orthonormal_basis::Onb;

#[test]
fn to_world_combines_the_frame_vectors() {
    checks::to_world_combines_the_frame_vectors(Onb::to_world, "Onb::to_world");
}

#[test]
fn to_local_finds_the_coordinates_in_the_frame() {
    checks::to_local_finds_the_coordinates_in_the_frame(Onb::to_local, "Onb::to_local");
}
