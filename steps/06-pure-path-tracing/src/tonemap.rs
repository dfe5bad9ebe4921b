//! Tone mapping: from the linear radiance a path tracer computes to values a display can show.

use glam::Vec3;

/// Rec. 709 luminance.
pub fn luminance(c: Vec3) -> f32 {
    0.2126 * c.x + 0.7152 * c.y + 0.0722 * c.z
}
