//! `Onb::from_normal_duff`, provided code (not part of the exercise): held to the same
//! properties as the lecture's frame.

mod checks;

use step03_orthonormal_basis::Onb;

#[test]
fn from_normal_duff_keeps_the_normal_as_z() {
    checks::basis_keeps_the_normal_as_z(Onb::from_normal_duff, "Onb::from_normal_duff");
}

#[test]
fn from_normal_duff_is_orthonormal() {
    checks::basis_is_orthonormal(Onb::from_normal_duff, "Onb::from_normal_duff");
}

#[test]
fn from_normal_duff_is_right_handed() {
    checks::basis_is_right_handed(Onb::from_normal_duff, "Onb::from_normal_duff");
}
