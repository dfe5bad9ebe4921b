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
//! A kernel's pinhole ray through image-plane point (x, y), both in [-1, 1], is
//! `dir = norm(gaze + U·x + V·y)` from the eye ([`crate::context::CameraView::make_ray`]).

use glam::Vec3;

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

/// The camera block's 34 floats for `view`, with the given far distance.
pub fn camera_block(view: &View, far: f32) -> [f32; CAMERA_WORDS] {
    let gaze = view.gaze.normalize();
    let w = -gaze;
    let u = view.up.cross(w).normalize();
    let v = w.cross(u).normalize();
    let (l, r, b, t, d) = (view.left, view.right, view.bottom, view.top, view.distance);
    let corner = view.eye + l * u + b * v + d * gaze;
    let across = u * (r - l);
    let up = v * (t - b);
    let aspect = (r - l) / (t - b);
    let big_u = u / d;
    let big_v = big_u.cross(gaze).normalize() / d / aspect;
    let mut out = [0.0f32; CAMERA_WORDS];
    let mut put = |at: i32, x: Vec3| out[at as usize..at as usize + 3].copy_from_slice(&x.to_array());
    put(EYE, view.eye);
    put(CORNER, corner);
    put(ACROSS, across);
    put(UP, up);
    put(GAZE, gaze);
    put(U, big_u);
    put(V, big_v);
    put(UNIT_U, u);
    put(UNIT_V, v);
    out[APERTURE as usize] = view.aperture;
    out[28..34].copy_from_slice(&[l, r, b, t, d, far]);
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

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
