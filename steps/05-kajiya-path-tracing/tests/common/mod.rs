//! What the tests share: rendering a scene, and the statistics of a t-test.

#![allow(dead_code)]

use glam::Vec3;
use statrs::distribution::{ContinuousCDF, StudentsT};
use trax_sim::layout::Settings;
use trax_sim::machine::Machine;
use trax_sim::prelude::*;
use trax_sim::scene::Scene;

/// Level of every t-test in these tests: a correct kernel fails one with probability 1 % over
/// seeds (the seeds are fixed, so each test gives the same answer on every run).
pub const ALPHA: f64 = 0.01;

/// Renders `scene` with `kernel`: `size x size` pixels, `samples` camera samples a pixel, paths of
/// at most `depth` segments. Returns the framebuffer and the run's statistics.
pub fn render(
    scene: &Scene,
    size: u32,
    samples: u32,
    depth: u32,
    kernel: &dyn Kernel,
    seed: u64,
) -> (Vec<Vec3>, Stats) {
    let settings =
        Settings { width: size, height: size, num_samples: samples, ray_depth: depth, ..Settings::default() };
    let machine = Machine::load(scene, &settings).unwrap();
    let result = run(&machine, kernel, &RunOptions { seed, threads: None }, None).unwrap();
    (machine.framebuffer(), result.stats)
}

/// Mean, variance (unbiased) and count of a set of independent estimates.
#[derive(Clone, Copy, Debug)]
pub struct Summary {
    pub mean: f64,
    pub variance: f64,
    pub n: f64,
}

impl Summary {
    pub fn of(xs: impl IntoIterator<Item = f64>) -> Summary {
        let xs: Vec<f64> = xs.into_iter().collect();
        let n = xs.len() as f64;
        let mean = xs.iter().sum::<f64>() / n;
        let variance = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0);
        Summary { mean, variance, n }
    }

    /// The standard error of the mean.
    pub fn se(&self) -> f64 {
        (self.variance / self.n).sqrt()
    }

    /// The half-width of the two-sided `1 - ALPHA` confidence interval of the mean: Student's t
    /// quantile with `n - 1` degrees of freedom times the standard error.
    pub fn margin(&self) -> f64 {
        t_quantile(self.n - 1.0) * self.se()
    }
}

/// The two-sided critical value of Student's t at level `ALPHA` with `df` degrees of freedom.
pub fn t_quantile(df: f64) -> f64 {
    StudentsT::new(0.0, 1.0, df).unwrap().inverse_cdf(1.0 - ALPHA / 2.0)
}

/// Welch's t-test of "same mean": the statistic and its critical value (Welch-Satterthwaite
/// degrees of freedom).
pub fn welch(a: &Summary, b: &Summary) -> (f64, f64) {
    let (va, vb) = (a.variance / a.n, b.variance / b.n);
    let t = (a.mean - b.mean) / (va + vb).sqrt();
    let df = (va + vb).powi(2) / (va * va / (a.n - 1.0) + vb * vb / (b.n - 1.0));
    (t, t_quantile(df))
}

/// Root-mean-square difference of two images over all channels.
pub fn rmse(a: &[Vec3], b: &[Vec3]) -> f64 {
    let s: f64 = a.iter().zip(b).map(|(x, y)| (*x - *y).as_dvec3().length_squared()).sum();
    (s / (3 * a.len()) as f64).sqrt()
}
