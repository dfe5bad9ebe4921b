//! Step 03's checks, listed once, on [`Step03`] (the functions a student writes in step 03) as
//! the catalogue's [`Implementation`]; and the step's planted mistakes and alternative correct
//! constructions of the frame.

use std::ptr::fn_addr_eq;
use std::sync::OnceLock;

use glam::{Mat3, Vec3};
use step03_orthonormal_basis::{Onb, show_tangent, smallest_axis};
use trax_sim::prelude::*;

use crate::{Calls, Check, Implementation, PartSet, Trace, function, image};

// Step 03's public checks (`steps/03-orthonormal-basis/tests/checks/`).
#[path = "../../steps/03-orthonormal-basis/tests/checks/mod.rs"]
pub mod checks;

/// The functions a student writes in step 03.
#[derive(Clone, Copy)]
pub struct Step03 {
    pub smallest_axis: fn(Vec3) -> Vec3,
    pub from_normal: fn(Vec3) -> Onb,
    pub to_world: fn(&Onb, Vec3) -> Vec3,
    pub to_local: fn(&Onb, Vec3) -> Vec3,
}

/// The functions of step 03, as [`PartSet`] indices.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Part {
    SmallestAxis,
    FromNormal,
    ToWorld,
    ToLocal,
}

/// The reference solution, the step's own functions: build implementations from it
/// ([`Implementation::reference`]).
pub static REFERENCE: Step03 =
    Step03 { smallest_axis, from_normal: Onb::from_normal, to_world: Onb::to_world, to_local: Onb::to_local };

static CALLS: Calls = Calls::new();

/// The reference, each function noting its calls.
const TRACED: Step03 = Step03 {
    smallest_axis: traced!(CALLS, Part::SmallestAxis, REFERENCE.smallest_axis, (n)),
    from_normal: traced!(CALLS, Part::FromNormal, REFERENCE.from_normal, (n)),
    to_world: traced!(CALLS, Part::ToWorld, REFERENCE.to_world, (b, v)),
    to_local: traced!(CALLS, Part::ToLocal, REFERENCE.to_local, (b, v)),
};

impl Implementation for Step03 {
    const STEP: &'static str = "step 03";
    fn reference() -> Step03 {
        REFERENCE
    }

    fn checks(self) -> Vec<Check<'static>> {
        let s = self;
        let basis = s.from_normal;
        vec![
            function("smallest_axis_picks_the_smallest_component_in_size", move || {
                checks::smallest_axis_picks_the_smallest_component_in_size(s.smallest_axis)
            }),
            function("basis_keeps_the_normal_as_z", move || {
                checks::basis_keeps_the_normal_as_z(basis, "Onb::from_normal")
            }),
            function("basis_is_orthonormal", move || checks::basis_is_orthonormal(basis, "Onb::from_normal")),
            function("basis_is_right_handed", move || checks::basis_is_right_handed(basis, "Onb::from_normal")),
            function("to_world_combines_the_frame_vectors", move || {
                checks::to_world_combines_the_frame_vectors(s.to_world, "Onb::to_world")
            }),
            function("to_local_finds_the_coordinates_in_the_frame", move || {
                checks::to_local_finds_the_coordinates_in_the_frame(s.to_local, "Onb::to_local")
            }),
            image("kernel_colours_show_a_frame_around_the_normal", move || {
                let kernel_x = move |ctx: &mut ThreadContext, px: Pixel| show_tangent(ctx, px, basis, |b| b.x);
                let kernel_y = move |ctx: &mut ThreadContext, px: Pixel| show_tangent(ctx, px, basis, |b| b.y);
                checks::kernel_colours_show_a_frame_around_the_normal(&kernel_x, &kernel_y, "Onb::from_normal")
            }),
            image("kernel_samples_repeat_the_centre_ray", move || {
                let kernel = move |ctx: &mut ThreadContext, px: Pixel| show_tangent(ctx, px, basis, |b| b.x);
                checks::kernel_samples_repeat_the_centre_ray(&kernel)
            }),
        ]
    }

    fn changed(&self) -> PartSet {
        let Step03 { smallest_axis, from_normal, to_world, to_local } = *self;
        let r = REFERENCE;
        PartSet::EMPTY
            .with_if(!fn_addr_eq(smallest_axis, r.smallest_axis), Part::SmallestAxis as usize)
            .with_if(!fn_addr_eq(from_normal, r.from_normal), Part::FromNormal as usize)
            .with_if(!fn_addr_eq(to_world, r.to_world), Part::ToWorld as usize)
            .with_if(!fn_addr_eq(to_local, r.to_local), Part::ToLocal as usize)
    }

    fn trace() -> &'static Trace {
        static TRACE: OnceLock<Trace> = OnceLock::new();
        TRACE.get_or_init(|| Trace::record(&CALLS, TRACED.checks()))
    }
}

/// The lecture's frame around `n` with the helper axis `axis`: `x` the normalised `n × axis`,
/// `y = n × x`.
fn lecture_frame(n: Vec3, axis: Vec3) -> Onb {
    let x = n.cross(axis).normalize();
    Onb { x, y: n.cross(x), z: n }
}

/// Plausible mistakes, one each.
pub mod mutants {
    use super::*;

    /// `smallest_axis` with slide 21's comparison of the signed components: the axis of the
    /// most negative component, parallel to `n` on the negative axes.
    pub fn slide_axis(n: Vec3) -> Vec3 {
        if n.x < n.y && n.x < n.z {
            Vec3::X
        } else if n.y < n.z {
            Vec3::Y
        } else {
            Vec3::Z
        }
    }

    /// The lecture's frame on [`slide_axis`]: what a student gets who copies the slide.
    pub fn from_normal_slide_axis(n: Vec3) -> Onb {
        lecture_frame(n, slide_axis(n))
    }

    /// `smallest_axis` with the comparisons the wrong way round: the axis of the largest
    /// component in size, the one closest to `n`.
    pub fn largest_axis(n: Vec3) -> Vec3 {
        let a = n.abs();
        if a.x > a.y && a.x > a.z {
            Vec3::X
        } else if a.y > a.z {
            Vec3::Y
        } else {
            Vec3::Z
        }
    }

    /// The lecture's frame on [`largest_axis`].
    pub fn from_normal_largest_axis(n: Vec3) -> Onb {
        lecture_frame(n, largest_axis(n))
    }

    /// `x = n × axis` not normalised (its length is the sine of the angle to the axis), so `y`
    /// is not unit either.
    pub fn unnormalised(n: Vec3) -> Onb {
        let x = n.cross(smallest_axis(n));
        Onb { x, y: n.cross(x), z: n }
    }

    /// The normal stored in `x` and the frame's vectors shifted along: orthonormal and
    /// right-handed, but `z` is not the normal.
    pub fn normal_in_x(n: Vec3) -> Onb {
        let t = n.cross(smallest_axis(n)).normalize();
        Onb { x: n, y: t, z: n.cross(t) }
    }

    /// `y = x × n`: the cross product the other way round, a left-handed frame.
    pub fn left_handed(n: Vec3) -> Onb {
        let x = n.cross(smallest_axis(n)).normalize();
        Onb { x, y: x.cross(n), z: n }
    }

    /// Frisvad's frame ("Building an orthonormal basis from a 3D unit vector without
    /// normalization", JGT 2012), which divides by `1 + n.z` and loses its accuracy next to
    /// `-z` in single precision: the construction Duff et al. revisited.
    pub fn frisvad(n: Vec3) -> Onb {
        if n.z < -0.999_999_9 {
            return Onb { x: Vec3::new(0.0, -1.0, 0.0), y: Vec3::new(-1.0, 0.0, 0.0), z: n };
        }
        let a = 1.0 / (1.0 + n.z);
        let b = -n.x * n.y * a;
        Onb { x: Vec3::new(1.0 - n.x * n.x * a, b, -n.x), y: Vec3::new(b, 1.0 - n.y * n.y * a, -n.y), z: n }
    }

    /// `to_world` as the transpose: the projections on `x`, `y`, `z` (what `to_local` does).
    pub fn to_world_transposed(b: &Onb, v: Vec3) -> Vec3 {
        Vec3::new(v.dot(b.x), v.dot(b.y), v.dot(b.z))
    }

    /// `to_world` that forgets the normal's part: `u·x + v·y`.
    pub fn to_world_without_z(b: &Onb, v: Vec3) -> Vec3 {
        b.x * v.x + b.y * v.y
    }

    /// `to_local` with the first two coordinates swapped.
    pub fn to_local_swapped(b: &Onb, v: Vec3) -> Vec3 {
        Vec3::new(v.dot(b.y), v.dot(b.x), v.dot(b.z))
    }

    /// `to_local` as the combination `to_world` makes: the transpose the other way.
    pub fn to_local_as_to_world(b: &Onb, v: Vec3) -> Vec3 {
        b.x * v.x + b.y * v.y + b.z * v.z
    }
}

/// Correct constructions other than the reference solution.
pub mod alternatives {
    use super::*;

    /// Duff et al.'s frame, where the lecture's is asked for.
    pub fn duff(n: Vec3) -> Onb {
        Onb::from_normal_duff(n)
    }

    /// Gram-Schmidt on the smallest axis: `x` the axis minus its part along `n`, normalised.
    pub fn gram_schmidt(n: Vec3) -> Onb {
        let a = smallest_axis(n);
        let x = (a - n * n.dot(a)).normalize();
        Onb { x, y: n.cross(x), z: n }
    }

    /// `smallest_axis` breaking ties toward the first of the tied axes (`<=` for `<`): for
    /// `(0, 0, 1)` it gives `x` where the reference gives `y`.
    pub fn smallest_axis_first_of_ties(n: Vec3) -> Vec3 {
        let a = n.abs();
        if a.x <= a.y && a.x <= a.z {
            Vec3::X
        } else if a.y <= a.z {
            Vec3::Y
        } else {
            Vec3::Z
        }
    }

    /// The lecture's frame on [`smallest_axis_first_of_ties`].
    pub fn from_normal_first_of_ties(n: Vec3) -> Onb {
        lecture_frame(n, smallest_axis_first_of_ties(n))
    }

    /// `to_world` as a matrix with the frame's vectors as columns.
    pub fn to_world_matrix(b: &Onb, v: Vec3) -> Vec3 {
        Mat3::from_cols(b.x, b.y, b.z) * v
    }

    /// `to_local` as the transpose of that matrix.
    pub fn to_local_matrix(b: &Onb, v: Vec3) -> Vec3 {
        Mat3::from_cols(b.x, b.y, b.z).transpose() * v
    }
}
