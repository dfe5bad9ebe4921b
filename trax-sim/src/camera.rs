//! The 34-word TRaX camera block, computed from a `.view` file as simtrax's `Camera.cc` does.
//!
//! With `w = -gaze`, `u = norm(up x w)` and `v = norm(w x u)`:
//!
//! | offset | content |
//! |---|---|
//! | +0  | eye |
//! | +3  | corner = eye + left·u + bottom·v + distance·gaze |
//! | +6  | across = u·(right - left) |
//! | +9  | up = v·(top - bottom) |
//! | +12 | unit gaze |
//! | +15 | U = u / distance |
//! | +18 | V = norm(U x gaze) / distance / aspect, aspect = (right - left) / (top - bottom) |
//! | +21 | unit U |
//! | +24 | unit V |
//! | +27 | aperture radius |
//! | +28..+33 | left, right, bottom, top, near (= distance), far |
//!
//! simtrax's vectors hold doubles: the file's floats are widened, every vector above is
//! computed in double precision and each word is rounded to a float only when it is stored.
//! [`camera_block`] does the same operations in the same order (normalising by multiplying
//! with `1 / sqrt(x² + y² + z²)`, `V` from the gaze as the file gives it, the two differences
//! of the window and the aspect ratio in single precision, as simtrax's float members are), so
//! its words are simtrax's, bit for bit.
//!
//! A kernel's pinhole ray through image-plane point (x, y), both in [-1, 1], is
//! `dir = norm(gaze + U·x + V·y)` from the eye ([`crate::context::CameraView::make_ray`]).

use glam::DVec3;

use crate::scene::View;

pub const CAMERA_WORDS: usize = 34;
pub const EYE: i32 = 0;
pub const CORNER: i32 = 3;
pub const ACROSS: i32 = 6;
pub const UP: i32 = 9;
pub const GAZE: i32 = 12;
pub const U: i32 = 15;
pub const V: i32 = 18;
pub const UNIT_U: i32 = 21;
pub const UNIT_V: i32 = 24;
pub const APERTURE: i32 = 27;

/// `v` scaled to unit length as simtrax's `unitVector` does: times `1 / sqrt(x² + y² + z²)`.
fn unit(v: DVec3) -> DVec3 {
    let k = 1.0 / (v.x * v.x + v.y * v.y + v.z * v.z).sqrt();
    DVec3::new(v.x * k, v.y * k, v.z * k)
}

/// The cross product, component by component as simtrax's `cross` writes it.
fn cross(a: DVec3, b: DVec3) -> DVec3 {
    DVec3::new(a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x)
}

/// The camera block's 34 floats for `view`, with the given far distance.
pub fn camera_block(view: &View, far: f32) -> [f32; CAMERA_WORDS] {
    let (eye, gaze) = (view.eye.as_dvec3(), view.gaze.as_dvec3());
    let unit_gaze = unit(gaze);
    let w = unit(-gaze);
    let u = unit(cross(unit(view.up.as_dvec3()), w));
    let v = unit(cross(w, u));
    let (l, r, b, t, d) = (view.left, view.right, view.bottom, view.top, view.distance);
    let (l64, b64, d64) = (l as f64, b as f64, d as f64);
    let corner = eye + u * l64 + v * b64 + unit_gaze * d64;
    let big_u = u / d64;
    // single precision, as simtrax's float members compute it
    let aspect = (r - l) / (t - b);
    let big_v = unit(cross(big_u, gaze)) / d64 / aspect as f64;
    let across = u * (r - l) as f64;
    let up = v * (t - b) as f64;

    let mut out = [0.0f32; CAMERA_WORDS];
    let mut put = |at: i32, x: DVec3| out[at as usize..at as usize + 3].copy_from_slice(&x.as_vec3().to_array());
    put(EYE, eye);
    put(CORNER, corner);
    put(ACROSS, across);
    put(UP, up);
    put(GAZE, unit_gaze);
    put(U, big_u);
    put(V, big_v);
    put(UNIT_U, unit(big_u));
    put(UNIT_V, unit(big_v));
    out[APERTURE as usize] = view.aperture;
    out[28..34].copy_from_slice(&[l, r, b, t, d, far]);
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use glam::Vec3;

    #[test]
    fn simtrax_sample_view() {
        // simtrax's samples/scenes/cornell/cornell.view: 278 -549 274  0 1 0  0 0 1  0  -1 1 -1 1  2
        let view = View {
            eye: Vec3::new(278.0, -549.0, 274.0),
            gaze: Vec3::Y,
            up: Vec3::Z,
            aperture: 0.0,
            left: -1.0,
            right: 1.0,
            bottom: -1.0,
            top: 1.0,
            distance: 2.0,
        };
        let c = camera_block(&view, 1000.0);
        // w = -y, u = z x -y = +x, v = -y x x = +z
        assert_eq!(&c[21..24], &[1.0, 0.0, 0.0]);
        assert_eq!(&c[24..27], &[0.0, 0.0, 1.0]);
        assert_eq!(&c[15..18], &[0.5, 0.0, 0.0]);
        // U x gaze = x x y = z, /2
        assert_eq!(&c[18..21], &[0.0, 0.0, 0.5]);
        // corner = eye - u - v + 2 gaze
        assert_eq!(&c[3..6], &[277.0, -547.0, 273.0]);
        assert_eq!(&c[6..9], &[2.0, 0.0, 0.0]);
        assert_eq!(&c[9..12], &[0.0, 0.0, 2.0]);
        assert_eq!(&c[28..34], &[-1.0, 1.0, -1.0, 1.0, 2.0, 1000.0]);
    }

    #[test]
    fn aspect_scales_v() {
        let view = View {
            eye: Vec3::ZERO,
            gaze: Vec3::new(0.0, 0.0, 3.0),
            up: Vec3::Y,
            aperture: 0.5,
            left: -2.0,
            right: 2.0,
            bottom: -1.0,
            top: 1.0,
            distance: 4.0,
        };
        let c = camera_block(&view, 10.0);
        let vlen = Vec3::from_slice(&c[18..21]).length();
        assert_relative_eq!(vlen, 1.0 / 4.0 / 2.0);
        assert_eq!(&c[12..15], &[0.0, 0.0, 1.0]);
        assert_eq!(c[27], 0.5);
    }
}
