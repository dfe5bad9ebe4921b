//! Course tooling, apart from rendering.
//!
//! What a student runs:
//! - [`manifest`]: `course.toml`, the course's steps defined once, checked against the files;
//! - [`check`]: `trax check [STEP]`, the student's loop: each step's tests, where it stands;
//! - [`process`]: running a student's tests with limits on time, output and memory;
//! - [`todo`](mod@todo): a panic's place turned into the function a student still has to write;
//! - [`workspace`]: finding the workspace, a crate's name, the step a path belongs to.
//!
//! The instructor's, behind the `instructor` feature (on in the course's workspace; a student's
//! release has neither the feature nor these files):
//! - `markers`: the `// BEGIN SOLUTION` / `// END SOLUTION` blocks of the steps' sources, found
//!   and checked, and what replaces them in a student's copy;
//! - `release`: `trax release --out DIR [--through N]`, the student workspace;
//! - `grade`: `trax grade SUBMISSION --out DIR`, a submission graded step by step, for Gradescope;
//! - `figures`: `trax figures`, the lecture's pictures from `slides/figures.toml`.

pub mod check;
#[cfg(feature = "instructor")]
pub mod figures;
#[cfg(feature = "instructor")]
pub mod grade;
pub mod manifest;
#[cfg(feature = "instructor")]
pub mod markers;
pub mod process;
#[cfg(feature = "instructor")]
pub mod release;
pub mod todo;
pub mod workspace;
