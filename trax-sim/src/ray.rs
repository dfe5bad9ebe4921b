//! Rays and hit records.

use glam::Vec3;

pub use crate::stats::RayKind;

/// A ray `origin + t·dir` for `t` strictly between `t_min` and `t_max`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ray {
    pub origin: Vec3,
    pub dir: Vec3,
    pub t_min: f32,
    pub t_max: f32,
    /// What the ray is for; only the statistics use it.
    pub kind: RayKind,
}

impl Ray {
    /// A ray over `(0, inf)`.
    pub fn new(origin: Vec3, dir: Vec3, kind: RayKind) -> Self {
        Ray { origin, dir, t_min: 0.0, t_max: f32::INFINITY, kind }
    }

    /// A secondary ray (a bounce) over `(epsilon, inf)`.
    pub fn secondary(origin: Vec3, dir: Vec3, epsilon: f32) -> Self {
        Ray { t_min: epsilon, ..Ray::new(origin, dir, RayKind::Secondary) }
    }

    /// A shadow ray from `origin` toward `target`, over `(epsilon, 1 - epsilon)` in units of
    /// the distance to the target (`dir` is `target - origin`, not normalised).
    pub fn shadow_to(origin: Vec3, target: Vec3, epsilon: f32) -> Self {
        Ray { origin, dir: target - origin, t_min: epsilon, t_max: 1.0 - epsilon, kind: RayKind::Shadow }
    }

    pub fn at(&self, t: f32) -> Vec3 {
        self.origin + t * self.dir
    }
}

/// The closest intersection along a ray.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hit {
    pub t: f32,
    /// The triangle's index in BVH order (its TRaX object id, word 9).
    pub triangle: u32,
    /// Global-memory address of the triangle's 11-word record.
    pub triangle_address: u32,
    /// Material id (word 10 of the triangle).
    pub material: u32,
    /// Unit geometric normal, `(p1 - p0) x (p2 - p0)` normalised (not flipped toward the ray).
    pub normal: Vec3,
    /// Barycentric weights of p1 and p2 (p0's is `1 - b1 - b2`).
    pub b1: f32,
    pub b2: f32,
}
