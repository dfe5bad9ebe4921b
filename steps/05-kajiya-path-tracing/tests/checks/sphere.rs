//! The closed sphere of the furnace checks: a UV sphere of flat triangles whose vertices lie on
//! the unit sphere, every triangle facing the centre, with the bounds of its geometry.

use std::f64::consts::{PI, TAU};

use glam::{DVec3, Vec3};
use trax_sim::scene::SceneTriangle;

/// Rings (in latitude) and segments (in longitude): 16,384 triangles, the largest reaching
/// about 2° from its centre.
pub const RINGS: usize = 64;
pub const SEGMENTS: usize = 128;

/// How far the kernel lifts a shading point off the surface: `--epsilon` (1e-4) times the size
/// of the coordinates, which is 1 here (step 01's `offset_point`).
pub const OFFSET: f64 = 1e-4;

pub struct UvSphere {
    /// Material 0, each facing the centre: `(p1 - p0) x (p2 - p0)` points inward.
    pub triangles: Vec<SceneTriangle>,
    /// The smallest distance from the centre to a facet's plane.
    pub h_min: f64,
    /// The largest distance from the centre to a vertex.
    pub r_max: f64,
}

impl UvSphere {
    pub fn new() -> UvSphere {
        // The same (ring, segment) always gives the same vertex, bit for bit, so neighbouring
        // triangles share their edges exactly and the mesh is closed.
        let vertex = |i: usize, j: usize| -> Vec3 {
            match i {
                0 => Vec3::Z,
                RINGS => Vec3::NEG_Z,
                _ => {
                    let (theta, phi) = (PI * i as f64 / RINGS as f64, TAU * (j % SEGMENTS) as f64 / SEGMENTS as f64);
                    DVec3::new(theta.sin() * phi.cos(), theta.sin() * phi.sin(), theta.cos()).as_vec3()
                }
            }
        };
        let mut triangles = Vec::new();
        for i in 0..RINGS {
            for j in 0..SEGMENTS {
                let (a, b, c, d) = (vertex(i, j), vertex(i + 1, j), vertex(i + 1, j + 1), vertex(i, j + 1));
                if i == 0 {
                    triangles.push(SceneTriangle::new([a, b, c], 0));
                } else if i == RINGS - 1 {
                    triangles.push(SceneTriangle::new([a, b, d], 0));
                } else {
                    triangles.extend(SceneTriangle::quad(a, b, c, d, 0));
                }
            }
        }
        for t in &mut triangles {
            let centre = (t.p[0] + t.p[1] + t.p[2]) / 3.0;
            if t.geometric_normal().dot(centre) > 0.0 {
                t.p.swap(1, 2);
            }
        }
        let (mut h_min, mut r_max) = (f64::INFINITY, 0.0f64);
        for t in &triangles {
            let [p0, p1, p2] = t.p.map(|p| p.as_dvec3());
            let n = (p1 - p0).cross(p2 - p0).normalize();
            assert!(n.dot(p0 + p1 + p2) < 0.0, "a facet of the sphere faces out");
            h_min = h_min.min(n.dot(p0).abs());
            r_max = r_max.max(p0.length()).max(p1.length()).max(p2.length());
        }
        UvSphere { triangles, h_min, r_max }
    }
}
