//! Independent answers for the checks, in f64: directions built from their angles in a frame
//! around the normal, and Fresnel's equations in the form Fresnel wrote them (sines and
//! tangents of the angles), not the cosine form the lesson states.

use glam::{DVec3, Vec3};

/// A right-handed orthonormal frame `(t, b, n)` around the unit normal `n`, by Gram-Schmidt
/// from whichever coordinate axis is least parallel to `n`.
#[derive(Clone, Copy, Debug)]
pub struct Frame {
    pub t: DVec3,
    pub b: DVec3,
    pub n: DVec3,
}

impl Frame {
    pub fn around(n: Vec3) -> Frame {
        let n = n.as_dvec3().normalize();
        let axis = if n.x.abs() < 0.6 { DVec3::X } else { DVec3::Y };
        let t = (axis - axis.dot(n) * n).normalize();
        Frame { t, b: n.cross(t), n }
    }

    /// The unit direction at the angle `theta` from `n` and the azimuth `phi` from `t`
    /// (radians).
    pub fn direction(&self, theta: f64, phi: f64) -> DVec3 {
        theta.sin() * (phi.cos() * self.t + phi.sin() * self.b) + theta.cos() * self.n
    }

    /// `(φ in [0, 2π), cos θ)` of the direction `d` (of any length) in this frame.
    pub fn angles(&self, d: DVec3) -> (f64, f64) {
        let d = d.normalize();
        let phi = d.dot(self.b).atan2(d.dot(self.t)).rem_euclid(std::f64::consts::TAU);
        (phi, d.dot(self.n).clamp(-1.0, 1.0))
    }
}

/// The unit normals the direction checks try: the axes both ways and some oblique ones.
pub fn normals() -> Vec<Vec3> {
    vec![
        Vec3::Z,
        -Vec3::Y,
        Vec3::X,
        Vec3::new(1.0, 2.0, 3.0).normalize(),
        Vec3::new(-0.3, 0.2, -0.93).normalize(),
        Vec3::new(0.0, -0.6, 0.8),
    ]
}

/// Degrees to radians.
pub fn rad(degrees: f64) -> f64 {
    degrees.to_radians()
}

/// The sine of the refracted angle by Snell's law, `sin θ_t = (η_i / η_t) sin θ_i`: above 1
/// when no light crosses.
pub fn snell_sin_t(theta_i: f64, eta_i: f64, eta_t: f64) -> f64 {
    eta_i / eta_t * theta_i.sin()
}

/// The reflectance of unpolarised light at a smooth boundary, arriving at `theta_i` from the
/// side of index `eta_i` (Fresnel's sine and tangent laws):
///
/// ```text
/// r_s = -sin(θ_i - θ_t) / sin(θ_i + θ_t)      r_p = tan(θ_i - θ_t) / tan(θ_i + θ_t)
/// ```
///
/// with the limit `((η_i - η_t) / (η_i + η_t))²` at normal incidence, where both are 0 / 0, and
/// 1 beyond the critical angle.
pub fn fresnel(theta_i: f64, eta_i: f64, eta_t: f64) -> f64 {
    let sin_t = snell_sin_t(theta_i, eta_i, eta_t);
    if sin_t >= 1.0 {
        return 1.0;
    }
    if eta_i == eta_t {
        return 0.0;
    }
    if theta_i < 1e-6 {
        return ((eta_i - eta_t) / (eta_i + eta_t)).powi(2);
    }
    let theta_t = sin_t.asin();
    let rs = -(theta_i - theta_t).sin() / (theta_i + theta_t).sin();
    let rp = (theta_i - theta_t).tan() / (theta_i + theta_t).tan();
    (rs * rs + rp * rp) / 2.0
}

/// The critical angle from the side of index `eta_i` into `eta_t` (radians), or `None` if the
/// light always crosses.
pub fn critical_angle(eta_i: f64, eta_t: f64) -> Option<f64> {
    (eta_i > eta_t).then(|| (eta_t / eta_i).asin())
}
