//! Pearson's chi-square goodness-of-fit test over a domain, for the statistical tests of samplers.
//!
//! Usage as in Nori's and Mitsuba's warp tests: cut the domain into cells ([`Grid`]), count the
//! samples in each ([`Grid::histogram`]), integrate the pdf over each cell for the expected
//! counts ([`Grid::expected`]), then [`Grid::test`]. Cells expecting fewer than
//! [`MIN_EXPECTED`] samples are pooled into one; a sample in a cell whose expectation is zero,
//! or outside the domain, fails the test outright. A failed test prints the table of observed
//! against expected counts, cell by cell, so that the failure shows *where* the sampler is off.
//!
//! A file that runs several tests at one level should give each the level
//! [`crate::sidak`]`(alpha, tests)`, so that a correct sampler fails the file with probability
//! `alpha`, not `tests` times that.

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
    /// The observed and expected counts, cell by cell, printed when the test fails (empty when
    /// the counts came without a grid).
    pub table: String,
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
            Some(why) => write!(f, "chi-square test failed: {why}")?,
            None => write!(
                f,
                "chi-square = {:.2} with {} degrees of freedom, p = {:.4} ({} at alpha = {})",
                self.statistic,
                self.degrees_of_freedom,
                self.p_value,
                if self.passed() { "accepted" } else { "rejected" },
                self.alpha
            )?,
        }
        if !self.passed() && !self.table.is_empty() {
            write!(f, "\n{}", self.table)?;
        }
        Ok(())
    }
}

/// Tests observed counts against expected counts (same total, up to rounding) at level `alpha`.
pub fn chi_square_test(observed: &[f64], expected: &[f64], alpha: f64) -> ChiSquare {
    assert_eq!(observed.len(), expected.len(), "one expected count per cell");
    let mut result = ChiSquare {
        statistic: 0.0,
        degrees_of_freedom: 0,
        p_value: 0.0,
        alpha,
        impossible: None,
        table: String::new(),
    };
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

/// A rectangle `[u0, u1) x [v0, v1)` of some parameter plane, cut into `cols x rows` equal
/// cells: the domain of a chi-square test. Samples are mapped to `(u, v)` by the test; the
/// density given to [`Grid::expected`] is per unit of `u · v`.
///
/// [`Grid::directions`] is the sphere of directions with `u = φ ∈ [0, 2π)` and `v = cos θ ∈
/// [-1, 1]`: since `dω = dφ d(cos θ)`, its cells have equal solid angle, and a pdf per unit solid
/// angle is a density per unit of `u · v` as it stands.
#[derive(Clone, Debug, PartialEq)]
pub struct Grid {
    pub u: (f64, f64),
    pub v: (f64, f64),
    pub cols: usize,
    pub rows: usize,
}

/// Where a sample of a [`Grid`] histogram fell.
#[derive(Clone, Debug, PartialEq)]
pub struct Histogram {
    /// Samples per cell, row-major (row = `v`).
    pub counts: Vec<f64>,
    /// Samples outside the grid's rectangle, or not finite; the first one seen.
    pub outside: usize,
    pub first_outside: Option<(f64, f64)>,
}

impl Grid {
    pub fn new(u: (f64, f64), v: (f64, f64), cols: usize, rows: usize) -> Grid {
        assert!(u.0 < u.1 && v.0 < v.1 && cols > 0 && rows > 0, "an empty grid");
        Grid { u, v, cols, rows }
    }

    /// The unit square `[0, 1)²` in `cells x cells` cells.
    pub fn unit_square(cells: usize) -> Grid {
        Grid::new((0.0, 1.0), (0.0, 1.0), cells, cells)
    }

    /// The sphere of directions, `cols` cells in `φ` and `rows` in `cos θ`. An odd `rows` puts
    /// the horizon `cos θ = 0`, where hemisphere pdfs jump, inside a row instead of on a cell
    /// edge, where rounding could move samples across.
    pub fn directions(rows: usize, cols: usize) -> Grid {
        Grid::new((0.0, std::f64::consts::TAU), (-1.0, 1.0), cols, rows)
    }

    /// `(φ, cos θ)` of the direction `d` (not necessarily of unit length) around the z axis.
    pub fn direction_point(d: glam::DVec3) -> (f64, f64) {
        let d = d.normalize();
        let mut phi = d.y.atan2(d.x);
        if phi < 0.0 {
            phi += std::f64::consts::TAU;
        }
        (phi, d.z.clamp(-1.0, 1.0))
    }

    /// The unit direction at `(φ, cos θ)`.
    pub fn point_direction(phi: f64, cos_theta: f64) -> glam::DVec3 {
        let s = (1.0 - cos_theta * cos_theta).max(0.0).sqrt();
        glam::DVec3::new(s * phi.cos(), s * phi.sin(), cos_theta)
    }

    pub fn cells(&self) -> usize {
        self.cols * self.rows
    }

    /// The cell of `(u, v)`, or `None` outside the rectangle. The upper edges belong to the last
    /// cells (a sampler may return exactly 1 after rounding).
    pub fn cell(&self, u: f64, v: f64) -> Option<usize> {
        let inside = |x: f64, (a, b): (f64, f64)| x.is_finite() && a <= x && x <= b;
        if !inside(u, self.u) || !inside(v, self.v) {
            return None;
        }
        let col = (((u - self.u.0) / (self.u.1 - self.u.0) * self.cols as f64) as usize).min(self.cols - 1);
        let row = (((v - self.v.0) / (self.v.1 - self.v.0) * self.rows as f64) as usize).min(self.rows - 1);
        Some(row * self.cols + col)
    }

    /// Counts the points per cell.
    pub fn histogram(&self, points: impl IntoIterator<Item = (f64, f64)>) -> Histogram {
        let mut h = Histogram { counts: vec![0.0; self.cells()], outside: 0, first_outside: None };
        for (u, v) in points {
            match self.cell(u, v) {
                Some(k) => h.counts[k] += 1.0,
                None => {
                    h.outside += 1;
                    h.first_outside.get_or_insert((u, v));
                }
            }
        }
        h
    }

    /// The expected count of every cell for `n` samples of `density` (per unit `u · v`): `n`
    /// times its integral over the cell, by the midpoint rule on `sub x sub` points a cell.
    pub fn expected(&self, n: f64, sub: usize, density: impl Fn(f64, f64) -> f64) -> Vec<f64> {
        let (du, dv) = ((self.u.1 - self.u.0) / self.cols as f64, (self.v.1 - self.v.0) / self.rows as f64);
        let weight = du * dv / (sub * sub) as f64;
        let mut expected = vec![0.0; self.cells()];
        for row in 0..self.rows {
            for col in 0..self.cols {
                let mut sum = 0.0;
                for a in 0..sub {
                    let v = self.v.0 + dv * (row as f64 + (a as f64 + 0.5) / sub as f64);
                    for b in 0..sub {
                        let u = self.u.0 + du * (col as f64 + (b as f64 + 0.5) / sub as f64);
                        sum += density(u, v);
                    }
                }
                expected[row * self.cols + col] = n * sum * weight;
            }
        }
        expected
    }

    /// Pearson's test of the histogram against the expected counts at level `alpha`; a sample
    /// outside the grid fails it. The result carries the table of counts.
    pub fn test(&self, observed: &Histogram, expected: &[f64], alpha: f64) -> ChiSquare {
        let mut result = chi_square_test(&observed.counts, expected, alpha);
        if observed.outside > 0 {
            result.impossible = Some(format!(
                "{} sample(s) outside the domain u in [{}, {}], v in [{}, {}] (the first at {:?})",
                observed.outside, self.u.0, self.u.1, self.v.0, self.v.1, observed.first_outside
            ));
        }
        result.table = self.table(&observed.counts, expected);
        result
    }

    /// The counts as a table, one line a row of cells (top row = largest `v`), each cell
    /// `observed/expected`, rounded; the cells that add most to the statistic are marked `*`.
    pub fn table(&self, observed: &[f64], expected: &[f64]) -> String {
        let terms: Vec<f64> = observed
            .iter()
            .zip(expected)
            .map(|(&o, &e)| {
                if e > 0.0 {
                    (o - e) * (o - e) / e
                } else if o > 0.0 {
                    f64::INFINITY
                } else {
                    0.0
                }
            })
            .collect();
        let mut sorted = terms.clone();
        sorted.sort_by(|a, b| b.total_cmp(a));
        let worst = sorted.get(self.cells().min(8) - 1).copied().unwrap_or(f64::INFINITY).max(f64::MIN_POSITIVE);
        let mut s = format!(
            "observed/expected counts, {} x {} cells (u across [{}, {}], v down from {} to {}; * = among the 8 largest terms):\n",
            self.cols, self.rows, self.u.0, self.u.1, self.v.1, self.v.0
        );
        for row in (0..self.rows).rev() {
            for col in 0..self.cols {
                let k = row * self.cols + col;
                let mark = if terms[k] >= worst && terms[k] > 0.0 { '*' } else { ' ' };
                s += &format!("{:>6.0}/{:<6.0}{mark}", observed[k], expected[k]);
            }
            s.push('\n');
        }
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use trax_sim::rng::TraxRng;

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

    /// 10^5 points of the unit square, 10 x 10 cells, alpha = 0.01: uniform passes, a density
    /// tilted toward u = 1 fails and prints its table; a point outside fails by itself.
    #[test]
    fn a_grid_judges_points_of_the_square() {
        let grid = Grid::unit_square(10);
        let mut rng = TraxRng::for_pixel(5, 6);
        let points: Vec<(f64, f64)> = (0..100_000).map(|_| (rng.next_f32() as f64, rng.next_f32() as f64)).collect();
        let expected = grid.expected(1e5, 4, |_, _| 1.0);
        let fair = grid.test(&grid.histogram(points.iter().copied()), &expected, 0.01);
        assert!(fair.passed(), "{fair}");
        let tilted = grid.histogram(points.iter().map(|&(u, v)| (u.powf(0.95), v)));
        let r = grid.test(&tilted, &expected, 0.01);
        assert!(!r.passed());
        assert!(r.to_string().contains("observed/expected"), "{r}");
        let mut outside = grid.histogram(points.iter().copied());
        outside.outside = 1;
        outside.first_outside = Some((1.5, 0.0));
        assert!(!grid.test(&outside, &expected, 0.01).passed());
    }

    /// Uniform directions on the sphere (10^5, 9 x 16 cells, alpha = 0.01) against 1 / 4π.
    #[test]
    fn a_grid_of_directions_has_cells_of_equal_solid_angle() {
        let grid = Grid::directions(9, 16);
        let mut rng = TraxRng::for_pixel(7, 8);
        let points = (0..100_000).map(|_| {
            let (u1, u2) = (rng.next_f32() as f64, rng.next_f32() as f64);
            Grid::direction_point(Grid::point_direction(std::f64::consts::TAU * u1, 1.0 - 2.0 * u2))
        });
        let h = grid.histogram(points);
        let expected = grid.expected(1e5, 2, |_, _| 1.0 / (4.0 * std::f64::consts::PI));
        assert!((expected.iter().sum::<f64>() - 1e5).abs() < 1e-6);
        let r = grid.test(&h, &expected, 0.01);
        assert!(r.passed(), "{r}");
    }
}
