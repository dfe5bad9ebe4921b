//! Hidden grading tests of the hemisphere warps at the horizon: a million directions of each
//! sampler are unit vectors on the upper hemisphere (none below it, none NaN), and the pdfs
//! are 0 below the horizon and finite at it.

use glam::Vec3;
use step04_hemisphere_sampling::{
    cosine_hemisphere_pdf, sample_cosine_hemisphere, sample_hemicube_rejection, uniform_hemisphere_pdf,
};
use trax_sim::rng::TraxRng;

const SAMPLES: u32 = 1_000_000;

fn check_sampler(name: &str, sample: impl Fn(&mut TraxRng) -> Vec3) {
    let mut rng = TraxRng::for_pixel(0x9a2, 7);
    for k in 0..SAMPLES {
        let d = sample(&mut rng);
        assert!(d.is_finite(), "{name}: sample {k} is {d}, not finite");
        assert!((d.length() - 1.0).abs() < 1e-5, "{name}: sample {k} is {d}, of length {}, expected 1", d.length());
        assert!(d.z >= 0.0, "{name}: sample {k} is {d}, below the horizon");
    }
}

#[test]
fn a_million_samples_stay_on_the_upper_hemisphere() {
    check_sampler("sample_cosine_hemisphere", |rng| sample_cosine_hemisphere(rng));
    check_sampler("sample_hemicube_rejection", |rng| sample_hemicube_rejection(rng));
}

#[test]
fn the_pdfs_vanish_below_the_horizon_and_stay_finite_at_it() {
    for (name, pdf) in [
        ("cosine_hemisphere_pdf", cosine_hemisphere_pdf as fn(Vec3) -> f32),
        ("uniform_hemisphere_pdf", uniform_hemisphere_pdf),
    ] {
        for below in [Vec3::new(1.0, 0.0, -1e-4).normalize(), -Vec3::Z, Vec3::new(0.0, 0.6, -0.8)] {
            assert_eq!(pdf(below), 0.0, "{name}({below}): expected 0 below the horizon");
        }
        let at = pdf(Vec3::X);
        assert!(at.is_finite() && at >= 0.0, "{name}(1, 0, 0) = {at}: expected a finite density at the horizon");
    }
    assert!(cosine_hemisphere_pdf(Vec3::X) < 1e-6, "cosine_hemisphere_pdf at the horizon: expected 0 (cos θ = 0)");
}
