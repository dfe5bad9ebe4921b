//! `Onb::from_normal`: a right-handed orthonormal frame whose z is the normal, for every unit
//! normal (the axes, signed zeros, normals next to the axes, random normals).

mod checks;

use step03_orthonormal_basis::Onb;

#[test]
fn from_normal_keeps_the_normal_as_z() {
    checks::basis_keeps_the_normal_as_z(Onb::from_normal, "Onb::from_normal");
}

#[test]
fn from_normal_is_orthonormal() {
    checks::basis_is_orthonormal(Onb::from_normal, "Onb::from_normal");
}

#[test]
fn from_normal_is_right_handed() {
    checks::basis_is_right_handed(Onb::from_normal, "Onb::from_normal");
}
