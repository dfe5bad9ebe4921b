//! Summaries of independent estimates, t-tests, and corrections for many tests.

use statrs::distribution::{Binomial, ContinuousCDF, DiscreteCDF, StudentsT};

/// Mean, unbiased variance and count of a set of independent estimates.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Summary {
    pub mean: f64,
    pub variance: f64,
    pub n: f64,
}

impl Summary {
    /// The summary of `xs` (at least two of them, or the variance is undefined).
    pub fn of(xs: impl IntoIterator<Item = f64>) -> Summary {
        let xs: Vec<f64> = xs.into_iter().collect();
        assert!(xs.len() >= 2, "a summary needs at least two estimates, got {}", xs.len());
        let n = xs.len() as f64;
        let mean = xs.iter().sum::<f64>() / n;
        let variance = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0);
        Summary { mean, variance, n }
    }

    /// The standard error of the mean.
    pub fn se(&self) -> f64 {
        (self.variance / self.n).sqrt()
    }

    /// The half-width of the two-sided `1 - alpha` confidence interval of the mean: Student's t
    /// quantile with `n - 1` degrees of freedom times the standard error.
    pub fn margin(&self, alpha: f64) -> f64 {
        t_quantile(self.n - 1.0, alpha) * self.se()
    }

    /// The one-sample t statistic of "the mean is `value`".
    pub fn t_against(&self, value: f64) -> f64 {
        (self.mean - value) / self.se()
    }
}

impl std::fmt::Display for Summary {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "mean {:.6} (standard error {:.2e}, {} estimates)", self.mean, self.se(), self.n)
    }
}

/// The two-sided critical value of Student's t at level `alpha` with `df` degrees of freedom.
pub fn t_quantile(df: f64, alpha: f64) -> f64 {
    StudentsT::new(0.0, 1.0, df).expect("positive degrees of freedom").inverse_cdf(1.0 - alpha / 2.0)
}

/// Welch's t-test of "same mean": the statistic and its two-sided critical value at level
/// `alpha` (Welch-Satterthwaite degrees of freedom).
pub fn welch(a: &Summary, b: &Summary, alpha: f64) -> (f64, f64) {
    let (va, vb) = (a.variance / a.n, b.variance / b.n);
    let t = (a.mean - b.mean) / (va + vb).sqrt();
    let df = (va + vb).powi(2) / (va * va / (a.n - 1.0) + vb * vb / (b.n - 1.0));
    (t, t_quantile(df, alpha))
}

/// The level each of `tests` independent tests must use so that all of them together reject a
/// correct implementation with probability `alpha` (Šidák): `1 - (1 - alpha)^(1 / tests)`.
pub fn sidak(alpha: f64, tests: usize) -> f64 {
    assert!(tests >= 1, "at least one test");
    let per_test = (-alpha).ln_1p() / tests as f64;
    -per_test.exp_m1()
}

/// Bonferroni's level for `tests` tests, dependent or not: `alpha / tests` (a little stricter
/// than [`sidak`]).
pub fn bonferroni(alpha: f64, tests: usize) -> f64 {
    assert!(tests >= 1, "at least one test");
    alpha / tests as f64
}

/// The two-sided p-value of `successes` in `trials` independent trials that each succeed with
/// probability `p` (the exact binomial test): twice the smaller tail, at most 1.
pub fn binomial_p_value(successes: u64, trials: u64, p: f64) -> f64 {
    assert!(successes <= trials, "{successes} successes in {trials} trials");
    let dist = Binomial::new(p, trials).expect("a probability in [0, 1]");
    let below = dist.cdf(successes);
    let above = if successes == 0 { 1.0 } else { dist.sf(successes - 1) };
    (2.0 * below.min(above)).min(1.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sidak_keeps_the_family_level() {
        for n in [1, 2, 16, 1000] {
            let a = sidak(0.01, n);
            let family = 1.0 - (1.0 - a).powi(n as i32);
            assert!((family - 0.01).abs() < 1e-12, "{n} tests: family level {family}");
            assert!(a >= bonferroni(0.01, n));
        }
    }

    #[test]
    fn summary_and_welch() {
        let s = Summary::of([1.0, 2.0, 3.0, 4.0]);
        assert_eq!(s.mean, 2.5);
        assert!((s.variance - 5.0 / 3.0).abs() < 1e-12);
        // the 99 % two-sided quantile of t with 3 degrees of freedom
        assert!((t_quantile(3.0, 0.01) - 5.8409).abs() < 1e-3);
        let (t, _) = welch(&s, &s, 0.01);
        assert_eq!(t, 0.0);
        let shifted = Summary { mean: s.mean + 10.0, ..s };
        let (t, critical) = welch(&shifted, &s, 0.01);
        assert!(t > critical);
    }

    #[test]
    fn binomial_tails() {
        // 10 fair coins: P(X <= 1) = 11 / 1024, so 1 head is rejected at 0.05, 3 heads is not
        assert!((binomial_p_value(1, 10, 0.5) - 22.0 / 1024.0).abs() < 1e-12);
        assert!((binomial_p_value(9, 10, 0.5) - 22.0 / 1024.0).abs() < 1e-12);
        assert!(binomial_p_value(3, 10, 0.5) > 0.05);
        assert_eq!(binomial_p_value(5, 10, 0.5), 1.0);
        assert_eq!(binomial_p_value(0, 10, 0.0), 1.0);
        assert!(binomial_p_value(0, 100, 0.25) < 1e-10);
    }
}
