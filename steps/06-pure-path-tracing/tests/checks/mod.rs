//! Step 06's checks: each takes the function under test as a parameter (a `fn` pointer with the
//! signature of the student's function) and panics, as a failing test does, with a message that
//! names the function, the input, what was expected and what came.
//!
//! The step's test files (`tests/reflect.rs`, ...) call them with the reference solution; the
//! instructors' catalogue (`catalogue/tests/step06.rs`) includes this module by path and calls
//! them with planted mistakes and with other correct solutions. So the checks use only crates
//! (no module of the test directory but their own), and judge what the lesson asks for (the law
//! of reflection, Snell's law, Fresnel's equations, an unbiased estimate of the radiance), not
//! one way to write it: tolerances allow other arithmetic, the statistical checks accept any
//! order of random numbers and any correctly weighted choice.
//!
//! Expected values come from independent oracles ([`oracle`]): directions built from angles in a
//! frame, Fresnel's equations in their sine and tangent form, in f64; and, for whole paths, known
//! answers (a furnace's geometric series) or another estimator (step 05's).
//!
//! # Levels
//!
//! [`STATISTICAL_CHECKS`] of the checks are statistical; each rejects a correct implementation
//! with probability at most [`check_level`] (Šidák: all of them together, `ALPHA` = 0.01), and
//! splits that level again over the tests it runs inside. Every random stream is seeded, so a
//! check gives the same answer on every run.

#![allow(dead_code)]

pub mod fresnel_dielectric;
pub mod oracle;
pub mod radiance;
pub mod reference_image;
pub mod reflect;
pub mod refract;
pub mod scatter;

use glam::Vec3;
use step06_pure_path_tracing::{Bounce, KajiyaSettings, Surface};
use trax_sim::prelude::*;
use trax_sim::rng::TraxRng;

/// The signature of [`step06_pure_path_tracing::reflect`].
pub type Reflect = fn(Vec3, Vec3) -> Vec3;
/// The signature of [`step06_pure_path_tracing::refract`].
pub type Refract = fn(Vec3, Vec3, f32) -> Option<Vec3>;
/// The signature of [`step06_pure_path_tracing::fresnel_dielectric`].
pub type Fresnel = fn(f32, f32, f32) -> f32;
/// The signature of [`step06_pure_path_tracing::scatter`], on the tests' random stream.
pub type Scatter = fn(Surface, Vec3, Vec3, &mut TraxRng) -> Bounce;
/// The signature of [`step06_pure_path_tracing::radiance`].
pub type Radiance = fn(&mut ThreadContext<'_>, &Ray, &KajiyaSettings) -> Vec3;

/// The probability that a correct implementation fails any of the step's statistical checks.
pub const ALPHA: f64 = 0.01;

/// How many of the checks are statistical: `scatter::lambertian_...`, `scatter::glass_...`,
/// `radiance::furnace_with_roulette...`, `radiance::agrees_with_step_05...`,
/// `radiance::finds_the_caustic...`, and the two of `reference_image`.
pub const STATISTICAL_CHECKS: usize = 7;

/// The level of each statistical check: Šidák's share of [`ALPHA`].
pub fn check_level() -> f64 {
    trax_testkit::sidak(ALPHA, STATISTICAL_CHECKS)
}

/// The cases a check tried, for its message: a header, then the failing cases (the first
/// [`Cases::SHOWN`] of them) with the input, the expected value and what came. Cases added with
/// [`Cases::row`] (the few lines of a statistical check) are all shown, failing or not, and
/// printed on success too (`cargo test -- --nocapture` shows them).
pub struct Cases {
    function: &'static str,
    what: String,
    header: String,
    rows: Vec<(bool, String)>,
    failed: Vec<String>,
    total: usize,
}

impl Cases {
    /// How many failing cases a message shows.
    pub const SHOWN: usize = 16;

    /// Cases of `function` (the student's function, as its name), checking `what`, with a
    /// table whose columns `header` names.
    pub fn new(function: &'static str, what: impl Into<String>, header: impl Into<String>) -> Cases {
        Cases { function, what: what.into(), header: header.into(), rows: Vec::new(), failed: Vec::new(), total: 0 }
    }

    /// One of many cases: `ok` or not, and its line of the table, made only if it failed.
    pub fn case(&mut self, ok: bool, line: impl FnOnce() -> String) {
        self.total += 1;
        if !ok {
            self.failed.push(line());
        }
    }

    /// One of a few cases, shown whether it failed or not.
    pub fn row(&mut self, ok: bool, line: impl FnOnce() -> String) {
        self.total += 1;
        self.rows.push((ok, line()));
    }

    /// Prints the rows; panics with the table of the failing cases, if any failed.
    pub fn finish(self) {
        let failed = self.failed.len() + self.rows.iter().filter(|(ok, _)| !ok).count();
        let mut table = format!("   {}\n", self.header);
        for (ok, line) in &self.rows {
            table += &format!(" {} {line}\n", if *ok { ' ' } else { 'x' });
        }
        for line in self.failed.iter().take(Self::SHOWN) {
            table += &format!(" x {line}\n");
        }
        if self.failed.len() > Self::SHOWN {
            table += &format!("   ... and {} more\n", self.failed.len() - Self::SHOWN);
        }
        if failed == 0 {
            if !self.rows.is_empty() {
                println!("`{}`: {} cases passed\n{table}", self.function, self.total);
            }
            return;
        }
        panic!("`{}`: {} ({failed} of {} cases wrong)\n{table}", self.function, self.what, self.total);
    }
}

/// Whether two directions agree to `tolerance` in every coordinate (false if either is NaN).
pub fn close(a: Vec3, b: Vec3, tolerance: f32) -> bool {
    (a - b).abs().max_element() <= tolerance
}

/// A vector with 5 decimals, for the tables.
pub fn show(v: Vec3) -> String {
    format!("({:8.5}, {:8.5}, {:8.5})", v.x, v.y, v.z)
}
