//! Checks of `reflect(wo, n)`.

use super::oracle::{Frame, normals, rad};
use super::{Cases, Reflect, close, show};

/// Directions agree to this much in every coordinate (f32 arithmetic on unit vectors).
pub const TOLERANCE: f32 = 1e-5;

/// The law of reflection: for `wo` at the angle θ to the normal and the azimuth φ, the mirror
/// direction is at θ and φ + 180° (same side of the surface, same angle, the other side of the
/// normal), a unit vector, whichever way the normal given points. Tried for six normals, θ from
/// 0° to 89° and four azimuths.
///
/// Catches: the formula for the ray's direction applied to `wo` (the result goes into the
/// surface), a missing factor 2 on the normal part, a result that is not of unit length, a
/// reflection that depends on which way the normal points.
pub fn obeys_the_law_of_reflection(reflect: Reflect) {
    let mut cases =
        Cases::new("reflect", "the mirror direction breaks the law of reflection", "wo, n  ->  expected  got");
    for n in normals() {
        let frame = Frame::around(n);
        for theta in [0.0, 10.0, 30.0, 45.0, 60.0, 80.0, 89.0] {
            for phi in [0.0, 60.0, 150.0, 270.0] {
                let wo = frame.direction(rad(theta), rad(phi)).as_vec3();
                let expected = frame.direction(rad(theta), rad(phi + 180.0)).as_vec3();
                for normal in [n, -n] {
                    let got = reflect(wo, normal);
                    cases.case(close(got, expected, TOLERANCE), || {
                        format!("{}, {}  ->  {}  {}", show(wo), show(normal), show(expected), show(got))
                    });
                }
            }
        }
    }
    cases.finish();
}
