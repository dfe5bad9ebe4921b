//! `trax-testkit`: what the course's tests share, so that every step judges its kernels the same
//! way.
//!
//! - [`mod@render`]: run a kernel on a scene and get the framebuffer back, with the heap the kernel
//!   asks for ([`RenderSpec`]).
//! - [`stats`]: summaries of independent estimates, Student's t and Welch's t-tests, and the
//!   Šidák and Bonferroni corrections for running many tests at one level, the exact binomial
//!   test.
//! - [`chi2`]: Pearson's chi-square test, and [`chi2::Grid`], a domain cut into cells (a
//!   rectangle of the plane, the sphere of directions in `(cos θ, φ)`) with the expected counts
//!   a pdf gives, and the table of observed against expected counts printed on failure.
//! - [`image`]: differences of whole images.
//! - [`image_check`]: a render judged against a reference image by its distribution (per-pixel
//!   means and standard errors, block by block), with pictures of where it differs; and
//!   [`references`], the settings of every reference image the steps ship.
//! - [`needs`]: tests that need a program the Rust toolchain does not bring (mdbook, Chromium,
//!   the sandbox) run with it, skip without it, and fail without it in CI.
//!
//! Every statistical test here is deterministic once its samples are: the tests seed their
//! random streams, so a run gives the same answer every time; the levels are the probability
//! that a *correct* implementation would fail over the choice of seed.

pub mod chi2;
pub mod image;
pub mod image_check;
pub mod needs;
pub mod references;
pub mod render;
pub mod stats;

pub use chi2::{ChiSquare, Grid, chi_square_test};
pub use image::rmse;
pub use render::{RenderSpec, render, render_machine};
pub use stats::{Summary, binomial_p_value, bonferroni, sidak, t_quantile, welch};
