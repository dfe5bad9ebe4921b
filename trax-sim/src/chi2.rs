//! Pearson's chi-square goodness-of-fit test, for the statistical tests of samplers.
//!
//! Usage as in Nori's warp tests: histogram the samples into cells, integrate the pdf over
//! each cell for the expected counts, then [`chi_square_test`]. Cells expecting fewer than
//! [`MIN_EXPECTED`] samples are pooled into one; a sample in a cell whose expectation is zero
//! fails the test outright.

use statrs::distribution::{ChiSquared, ContinuousCDF};

/// Cells expecting fewer samples than this are pooled.
pub const MIN_EXPECTED: f64 = 5.0;

/// The outcome of a test.
#[derive(Clone, Debug, PartialEq)]
pub struct ChiSquare {
    pub statistic: f64,
    pub degrees_of_freedom: usize,
    /// Probability of a statistic at least this large if the samples follow the pdf.
    pub p_value: f64,
    pub alpha: f64,
    /// Why the test failed without computing a p-value, if it did.
    pub impossible: Option<String>,
}

impl ChiSquare {
    /// Whether the hypothesis "the samples follow the pdf" survives at level `alpha`.
    pub fn passed(&self) -> bool {
        self.impossible.is_none() && self.p_value > self.alpha
    }
}

impl std::fmt::Display for ChiSquare {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match &self.impossible {
            Some(why) => write!(f, "chi-square test failed: {why}"),
            None => write!(
                f,
                "chi-square = {:.2} with {} degrees of freedom, p = {:.4} ({} at alpha = {})",
                self.statistic,
                self.degrees_of_freedom,
                self.p_value,
                if self.passed() { "accepted" } else { "rejected" },
                self.alpha
            ),
        }
    }
}

/// Tests observed counts against expected counts (same total, up to rounding) at level `alpha`.
pub fn chi_square_test(observed: &[f64], expected: &[f64], alpha: f64) -> ChiSquare {
    assert_eq!(observed.len(), expected.len(), "one expected count per cell");
    let mut result = ChiSquare { statistic: 0.0, degrees_of_freedom: 0, p_value: 0.0, alpha, impossible: None };
    for (k, (&o, &e)) in observed.iter().zip(expected).enumerate() {
        if e <= 0.0 && o > 0.0 {
            result.impossible = Some(format!("{o} sample(s) in cell {k}, whose expected count is zero"));
            return result;
        }
    }
    // Pool every sparse cell; if the pool is still sparse, add the next smallest cells to it.
    let mut cells: Vec<(f64, f64)> = observed.iter().copied().zip(expected.iter().copied()).collect();
    cells.sort_by(|a, b| a.1.total_cmp(&b.1));
    let (mut pool_o, mut pool_e) = (0.0, 0.0);
    let mut used = 0;
    for &(o, e) in &cells {
        if e >= MIN_EXPECTED && (pool_e == 0.0 || pool_e >= MIN_EXPECTED) {
            break;
        }
        pool_o += o;
        pool_e += e;
        used += 1;
    }
    let mut terms: Vec<(f64, f64)> = cells[used..].to_vec();
    if pool_e > 0.0 {
        terms.push((pool_o, pool_e));
    }
    terms.retain(|&(_, e)| e > 0.0);
    if terms.len() < 2 {
        result.impossible = Some("fewer than two cells with an expected count".into());
        return result;
    }
    result.statistic = terms.iter().map(|&(o, e)| (o - e) * (o - e) / e).sum();
    result.degrees_of_freedom = terms.len() - 1;
    let dist = ChiSquared::new(result.degrees_of_freedom as f64).expect("positive degrees of freedom");
    result.p_value = dist.sf(result.statistic);
    result
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::TraxRng;

    fn histogram(n: usize, cells: usize, warp: impl Fn(f32) -> f32) -> Vec<f64> {
        let mut rng = TraxRng::for_pixel(3, 4);
        let mut h = vec![0.0; cells];
        for _ in 0..n {
            let x = warp(rng.next_f32());
            h[((x * cells as f32) as usize).min(cells - 1)] += 1.0;
        }
        h
    }

    #[test]
    fn accepts_uniform_and_rejects_a_skewed_sampler() {
        // 10^5 samples, 50 cells, alpha = 0.01
        let expected = vec![1e5 / 50.0; 50];
        let fair = chi_square_test(&histogram(100_000, 50, |u| u), &expected, 0.01);
        assert!(fair.passed(), "{fair}");
        let skewed = chi_square_test(&histogram(100_000, 50, |u| u.powf(1.05)), &expected, 0.01);
        assert!(!skewed.passed(), "{skewed}");
    }

    #[test]
    fn a_sample_where_none_is_expected_fails() {
        let r = chi_square_test(&[10.0, 10.0, 1.0], &[10.5, 10.5, 0.0], 0.01);
        assert!(!r.passed());
        assert!(r.to_string().contains("cell 2"), "{r}");
    }

    #[test]
    fn sparse_cells_are_pooled() {
        // 4 cells expecting 1 each pool to 4 < 5, so the next cell joins them: 2 cells remain
        let r = chi_square_test(&[1.0, 0.0, 2.0, 1.0, 50.0, 46.0], &[1.0, 1.0, 1.0, 1.0, 48.0, 48.0], 0.01);
        assert!(r.passed(), "{r}");
        assert_eq!(r.degrees_of_freedom, 1);
        let r = chi_square_test(&[3.0, 4.0, 50.0, 46.0, 40.0], &[3.0, 3.0, 48.0, 48.0, 40.0], 0.01);
        assert_eq!(r.degrees_of_freedom, 3, "{r}");
    }
}
