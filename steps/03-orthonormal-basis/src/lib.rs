//! Step 03: an orthonormal basis built around the surface normal (slides 19-23).
//!
//! # Why a basis
//!
//! A path tracer continues a path from a hit point in a random direction of the hemisphere
//! above the surface. Routines that draw such directions are simplest to write for one fixed
//! hemisphere, the one around +z: they return a local vector `(u, v, w)` with `w >= 0`. To use
//! that vector at a hit point we need a frame `(x, y, z)` attached to the surface, with `z` the
//! normal and `x`, `y` two unit tangents, all three mutually perpendicular. The local vector
//! then lands in the world as `u·x + v·y + w·z`; the frame does for the surface what the
//! camera's `U`, `V` and gaze do for the image plane.
//!
//! # The construction
//!
//! The lecture builds the frame from the normal `n` (assumed unit length) with cross products:
//!
//! 1. `z = n`.
//! 2. A cross product `n × a` is perpendicular to `n` for any `a`, but it vanishes when `a` is
//!    parallel to `n`. So pick for `a` the coordinate axis along which `n` is smallest: that
//!    axis is as far from `n` as a coordinate axis can be.
//! 3. `x = normalize(n × a)`.
//! 4. `y = n × x`. It needs no normalisation: `n` and `x` are perpendicular unit vectors.
//!
//! The frame is right-handed: `x × y = x × (n × x) = n (x·x) - x (x·n) = n`.
//!
//! # The pitfall in the slide
//!
//! Slide 21 chooses the axis by comparing the components themselves
//! (`N.x < N.y && N.x < N.z`, ...), not their sizes. That picks the axis of the most
//! *negative* component, which is the axis closest to `-n` whenever that component is large.
//! For `n = (-1, 0, 0)` it picks `(1, 0, 0)`: then `n × a = 0`, and normalising the zero vector
//! divides 0 by 0, so every component of `x` (and then of `y`) is NaN. The same happens for
//! `(0, -1, 0)` and `(0, 0, -1)`:
//!
//! ```
//! use trax_sim::prelude::Vec3;
//!
//! let n = Vec3::NEG_X;
//! // The slide's comparison takes the x axis here, since -1 < 0: parallel to n.
//! assert_eq!(n.cross(Vec3::X), Vec3::ZERO);
//! assert!(n.cross(Vec3::X).normalize().is_nan()); // 0 / 0
//! ```
//!
//! These are no corner cases: in the Cornell box the ceiling and the back wall face the camera
//! with exactly these normals, and the red wall's is less than a degree from `-x`, where the
//! slide's axis leaves a cross product only 0.013 long.
//!
//! The fix is to compare the sizes `|n.x|`, `|n.y|`, `|n.z|` ([`smallest_axis`]). The axis it
//! picks carries the smallest component of a unit vector, at most `1/√3` in size, so
//! `|n × a| >= √(2/3)` and the normalisation is always safe.
//!
//! # A branch-free alternative
//!
//! [`Onb::from_normal_duff`] is the construction of Duff et al., "Building an Orthonormal
//! Basis, Revisited" (JCGT 2017): closed-form tangents with one `copysign` and no axis choice,
//! accurate right up to `n = -z`. It is provided for comparison; the tests hold both
//! constructions to the same properties and the same accuracy.
//!
//! # Your part
//!
//! Write the bodies of [`smallest_axis`], [`Onb::from_normal`], [`Onb::to_world`] and
//! [`Onb::to_local`]. Then render [`kernel`]: the tangent `x` shown as a colour. The box is
//! made of flat triangles, so each wall, block face and the floor comes out in a flat colour;
//! a black wall means a NaN basis (the PNG writer shows NaN as 0).
//!
//! The tests judge what the lesson asks of each function, not one way to write it: that
//! [`smallest_axis`] returns an axis of the smallest component in size; that the frame of
//! [`Onb::from_normal`] has `z = n`, is orthonormal and right-handed for every unit normal,
//! the axes and their neighbours included; and that [`Onb::to_world`] and [`Onb::to_local`]
//! change coordinates between the frame and the world, each the inverse of the other.
//!
//! # The machine API you need
//!
//! None: [`smallest_axis`] and the [`Onb`] functions are vector arithmetic on
//! [`Vec3`] (`cross`, `dot`, `normalize`, `abs`). The provided kernel feeds them
//! the unit geometric normal of each hit, [`Hit::normal`](trax_sim::ray::Hit::normal), turned
//! toward the camera by step 01's [`facing_normal`] (the mesh's normal points to whichever side
//! its triangle's winding gives), from
//! [`ctx.bvh().intersect(&ray)`](trax_sim::context::BvhView::intersect).

use step01_pixel_sampling::{facing_normal, pixel_centre};
use trax_sim::prelude::*;

/// An orthonormal frame: `z` is the surface normal, `x` and `y` are tangents, and
/// `x × y = z` (right-handed).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Onb {
    pub x: Vec3,
    pub y: Vec3,
    pub z: Vec3,
}

impl Onb {
    // ANCHOR: from_normal
    /// A frame around the unit normal `n`: `z = n`, `x` and `y` unit tangents perpendicular to
    /// each other, `x × y = z`, accurate (orthonormal to float precision, never NaN) for every
    /// unit normal, the coordinate axes of either sign included.
    ///
    /// That is the contract the tests check; any construction that meets it passes. The one to
    /// write is the lecture's (slides 20-22), with the axis of [`smallest_axis`]: `x` is the
    /// normalised cross product of `n` with the axis, `y` the cross product of `n` with `x`
    /// (the module's introduction says why each step holds).
    pub fn from_normal(n: Vec3) -> Onb {
        // BEGIN SOLUTION
        let x = n.cross(smallest_axis(n)).normalize();
        Onb { x, y: n.cross(x), z: n }
        // END SOLUTION
    }
    // ANCHOR_END: from_normal

    // ANCHOR: from_normal_duff
    /// The frame of Duff, Burgess, Christensen, Hery, Kensler, Liani and Villemin, "Building an
    /// Orthonormal Basis, Revisited" (JCGT 6(1), 2017): no branch on the axis. The sign of
    /// `n.z` comes from `copysign`, which gives ±1 for ±0.0 too (a sign function that returns 0
    /// there would divide by zero), so `sign + n.z` is never smaller than 1 in size. `z = n`
    /// exactly; the frame is right-handed. Provided code, not part of the step.
    pub fn from_normal_duff(n: Vec3) -> Onb {
        let sign = 1.0f32.copysign(n.z);
        let a = -1.0 / (sign + n.z);
        let b = n.x * n.y * a;
        Onb {
            x: Vec3::new(1.0 + sign * n.x * n.x * a, sign * b, -sign * n.x),
            y: Vec3::new(b, sign + n.y * n.y * a, -n.y),
            z: n,
        }
    }
    // ANCHOR_END: from_normal_duff

    // ANCHOR: to_world_and_to_local
    /// A vector given in this frame's coordinates, in world coordinates:
    /// `x·v.x + y·v.y + z·v.z`. A direction sampled around +z becomes one around the normal.
    pub fn to_world(&self, v: Vec3) -> Vec3 {
        // BEGIN SOLUTION
        self.x * v.x + self.y * v.y + self.z * v.z
        // END SOLUTION
    }

    /// A world vector in this frame's coordinates: its projections on `x`, `y` and `z`. The
    /// inverse of [`Onb::to_world`], since the frame is orthonormal.
    pub fn to_local(&self, v: Vec3) -> Vec3 {
        // BEGIN SOLUTION
        Vec3::new(v.dot(self.x), v.dot(self.y), v.dot(self.z))
        // END SOLUTION
    }
    // ANCHOR_END: to_world_and_to_local
}

// ANCHOR: smallest_axis
/// The coordinate axis, one of `(1, 0, 0)`, `(0, 1, 0)`, `(0, 0, 1)`, along which `n` has its
/// smallest component **in size**: slide 21's choice with the slide's comparison of signed
/// components replaced by one of `|n.x|`, `|n.y|`, `|n.z|`. When two or three sizes tie for the
/// smallest, any of the tied axes will do (the tests accept each). For a unit `n` the result is
/// never close to parallel to `n`.
///
/// This function's contract is the lesson's construction itself: the tests check the axis it
/// returns, not only the frame built from it.
pub fn smallest_axis(n: Vec3) -> Vec3 {
    // BEGIN SOLUTION
    let a = n.abs();
    if a.x < a.y && a.x < a.z {
        Vec3::X
    } else if a.y < a.z {
        Vec3::Y
    } else {
        Vec3::Z
    }
    // END SOLUTION
}
// ANCHOR_END: smallest_axis

/// The visualisation for slides 19-23: at the first hit through the pixel centre, the tangent
/// `x` of [`Onb::from_normal`] around the geometric normal (turned to face the ray), as the
/// colour `x·0.5 + 0.5`; the background where the ray misses.
///
/// A face whose normal is ±y (floor, ceiling, block tops) has `x` in the horizontal plane, so
/// its green channel is exactly 0.5: a quick check that `x` is perpendicular to the normal.
///
/// The kernel traces `--num-samples` rays through the pixel centre and stores their mean,
/// like the front end's diagnostic kernels: every ray is the same (no anti-aliasing, which
/// would only blur the edges between faces), but the workload, and the ray count in the
/// report, grow with the sample count.
pub fn kernel(ctx: &mut ThreadContext, px: Pixel) {
    show_tangent(ctx, px, Onb::from_normal, |onb| onb.x);
}

/// As [`kernel`], but shows the second tangent `y`.
pub fn kernel_y(ctx: &mut ThreadContext, px: Pixel) {
    show_tangent(ctx, px, Onb::from_normal, |onb| onb.y);
}

/// What [`kernel`] and [`kernel_y`] do, for any construction of the frame (`basis`) and either
/// tangent (`tangent`): the mean over `--num-samples` rays through the pixel centre of
/// `tangent(basis(n))·0.5 + 0.5` at the first hit, `n` the geometric normal turned to face the
/// ray (step 01's [`facing_normal`]); the background where the ray misses.
pub fn show_tangent(ctx: &mut ThreadContext, px: Pixel, basis: fn(Vec3) -> Onb, tangent: fn(&Onb) -> Vec3) {
    let (x, y) = pixel_centre(px.i, px.j, ctx.width() as u32, ctx.height() as u32);
    let samples = ctx.num_samples();
    let mut sum = Vec3::ZERO;
    for _ in 0..samples {
        let ray = ctx.camera().make_ray(x, y);
        sum += match ctx.bvh().intersect(&ray) {
            Some(hit) => tangent(&basis(facing_normal(&hit, &ray))) * 0.5 + Vec3::splat(0.5),
            None => ctx.background(),
        };
    }
    ctx.image().set(px.i, px.j, sum / samples as f32);
}
