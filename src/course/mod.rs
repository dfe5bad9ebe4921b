//! Course tooling: what turns the instructor's workspace into what students get.
//!
//! - [`markers`]: the `// BEGIN SOLUTION` / `// END SOLUTION` blocks of the steps' sources, found
//!   and checked, and what replaces them in a student's copy;
//! - [`release`]: `trax release --out DIR [--through N]`, the student workspace.
//! - [`grade`]: `trax grade SUBMISSION --out DIR`, a submission graded step by step, for Gradescope;
//! - [`check`]: `trax check [STEP]`, the student's loop: each step's tests, where it stands;
//! - [`process`]: running a student's tests with limits on time and output;
//! - [`figures`]: `trax figures`, the lecture's pictures from `slides/figures.toml`;
//! - [`todo`](mod@todo): a panic's place turned into the function a student still has to write.
//!
//! None of it renders: it reads and writes the workspace's files, and builds a release only when
//! asked to (`--check`).

pub mod check;
pub mod figures;
pub mod grade;
pub mod manifest;
pub mod markers;
pub mod process;
pub mod release;
pub mod todo;
pub mod workspace;
