//! Differences of whole images.

use glam::Vec3;

/// Root-mean-square difference of two images of the same size, over all channels.
pub fn rmse(a: &[Vec3], b: &[Vec3]) -> f64 {
    assert_eq!(a.len(), b.len(), "rmse of images of different sizes");
    let s: f64 = a.iter().zip(b).map(|(x, y)| (*x - *y).as_dvec3().length_squared()).sum();
    (s / (3 * a.len()) as f64).sqrt()
}

/// The mean of every channel over an image.
pub fn mean(image: &[Vec3]) -> glam::DVec3 {
    image.iter().map(|c| c.as_dvec3()).sum::<glam::DVec3>() / image.len() as f64
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rmse_of_a_known_difference() {
        let a = [Vec3::ZERO, Vec3::ONE];
        let b = [Vec3::new(3.0, 0.0, 0.0), Vec3::ONE];
        // one channel of six differs by 3: sqrt(9 / 6)
        assert!((rmse(&a, &b) - 1.5f64.sqrt()).abs() < 1e-12);
        assert_eq!(rmse(&a, &a), 0.0);
        assert_eq!(mean(&a), glam::DVec3::splat(0.5));
    }
}
