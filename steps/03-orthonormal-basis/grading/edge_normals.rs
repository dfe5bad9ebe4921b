//! Hidden grading tests of `Onb::from_normal`, beyond the public ones: normals a hair off each
//! signed axis, in every direction, and a larger sample of random normals. Judged by the same
//! properties as the public tests (z = n, orthonormal, right-handed), never by one way of
//! building the frame.

#[path = "../tests/checks/mod.rs"]
mod checks;

use glam::Vec3;
use step03_orthonormal_basis::Onb;

/// Unit normals within `eps` of each signed axis, tilted towards each of the other axes' signs.
fn hair_off_the_axes(eps: f32) -> Vec<Vec3> {
    let mut normals = Vec::new();
    for axis in checks::signed_axes() {
        for tilt in checks::signed_axes() {
            if tilt.dot(axis).abs() < 0.5 {
                normals.push((axis + eps * tilt).normalize());
            }
        }
    }
    normals
}

fn check_frames(normals: &[Vec3], what: &str) {
    for &n in normals {
        let b = Onb::from_normal(n);
        let frame = [b.x, b.y, b.z];
        assert!(
            frame.iter().all(|v| v.is_finite()),
            "Onb::from_normal({n}) ({what}): a frame with NaN or infinity: {b:?}"
        );
        assert!(
            (b.z - n).length() <= checks::Z_TOLERANCE,
            "Onb::from_normal({n}) ({what}): z = {}, expected the normal",
            b.z
        );
        let error = checks::ortho_error(&b);
        assert!(
            error <= checks::MAX_ERROR,
            "Onb::from_normal({n}) ({what}): not orthonormal (error {error:e}): {b:?}"
        );
        let handed = b.x.cross(b.y).dot(b.z);
        assert!(
            (handed - 1.0).abs() <= checks::HANDEDNESS_TOLERANCE,
            "Onb::from_normal({n}) ({what}): x × y · z = {handed}, expected 1 (right-handed)"
        );
    }
}

#[test]
fn normals_a_hair_off_each_axis_get_a_frame() {
    for eps in [1e-7, 1e-5, 1e-3] {
        check_frames(&hair_off_the_axes(eps), &format!("{eps} off an axis"));
    }
}

#[test]
fn a_hundred_thousand_random_normals_get_a_frame() {
    check_frames(&checks::random_normals(0x6a7e, 100_000), "random");
}
