//! `trax release --out DIR [--through N]`: the student workspace.
//!
//! A release is a copy of the course's workspace that a student can be handed: it builds with
//! `cargo build --locked`, every step's tests run, and no reference solution is in it. It is
//! made in two stages: [`plan()`] reads the workspace and settles every file of the release in
//! memory, checking everything that can be checked without building; [`write()`] puts the files in
//! a temporary directory beside `DIR`, optionally builds them there (`--check`), and renames the
//! directory to `DIR` at the end. Whatever fails, nothing is left at `DIR`.
//!
//! # What goes in
//!
//! Only the top-level entries of [`RELEASED`]: `trax-sim/`, `testkit/`, `steps/`, `scenes/`,
//! `configs/`, `slides/` (the lecture's book: `book.toml`, its pages and figures, which include
//! the release's own sources, so that the student's book shows their code), `src/` (the `trax`
//! command; the front end calls the steps' functions, whose
//! `todo!()` bodies compile), `examples/`, `workspace-hack/` (the features shared dependencies
//! are built with, so that one step's build reuses the others'), `Cargo.toml` (its workspace
//! members reduced to what the release holds), `Cargo.lock` (the removed members' entries
//! pruned, as Cargo itself would prune them), `rustfmt.toml`, `.gitignore` and
//! `ARCHITECTURE.md`; then a student `README.md`
//! made from `student-readme.md` (in this module's folder) and the list of what each step asks, and
//! [`STAMP`]. Every other top-level entry stays out and the summary lists it: the instructor's
//! `README.md`, `catalogue/` (planted mistakes and alternative solutions), the root package's
//! `tests/` (the front end's end-to-end tests and the byte-exact snapshots of the solutions'
//! renders, `tests/snapshots/`), `.ci/`, `.git/`, `target/`, and anything added later
//! until it is listed here (a manifest's `path` into an entry left out is an error, so a new
//! crate the workspace needs cannot be forgotten silently).
//!
//! Inside those entries:
//! - each solution block of a step beyond `--through` becomes `todo!("step NN: ...")`
//!   ([`super::markers`]); a marker outside `steps/NN-name/` is an error;
//! - directories named `grading/` stay out: the hidden grading tests live in
//!   `steps/NN-name/grading/`, and no step's `Cargo.toml` names them (a grader includes them by
//!   path, as the catalogue includes the public checks);
//! - directories named `target/`, the files a `.gitignore` ignores (the workspace's, and one of
//!   a directory for what is below it: `slides/.gitignore` keeps the built book, `slides/book/`,
//!   out), and insta's pending snapshots (`*.snap.new`, `*.pending-snap`) stay out; so do the
//!   [`INSTRUCTOR_ONLY`] paths, `slides/figures.toml` among them (what `trax figures` draws);
//! - a snapshot (`*.snap`) under `steps/` is an error: it would hold a solution's output byte for
//!   byte (trax-sim's own snapshots hold the simulator's report, not a solution, and go in);
//! - a `path = "..."` in a released `Cargo.toml` that points at something left out is an error
//!   naming the manifest's line, since the release would not build;
//! - mdBook's anchor lines (`// ANCHOR: name`, `// ANCHOR_END: name`, alone on their lines;
//!   [`is_anchor_line`]), with which the slides include parts of a step's source, stay; those
//!   inside a replaced solution block are kept around its `todo!()` ([`released_block`]), so
//!   that the book's include shows the student's code there. Anything else in a step that
//!   mdBook would read as an anchor (one after code on its line, in a doc comment) is an error:
//!   mdBook leaves its whole line out of what it includes;
//! - every include of a released page of the book (`{{#include FILE...}}` in
//!   `slides/src/**/*.md`) must name a file the release holds, and an anchor that FILE has as
//!   released ([`book_includes`]): an include of `catalogue/`, the root `tests/` or a
//!   `grading/` directory is an error naming the page and line.
//!
//! Last, no line of a removed solution may be in any released file, trivial lines aside
//! ([`is_trivial`]: `}`, `} else {`, `return Vec3::ZERO;`) and the few [`SHARED_LINES`] that are
//! how the given code uses the course's API too (`let ray = ctx.camera().make_ray(x, y);`); in
//! comments and other text files (the book's pages among them) a line quoted anywhere in a line
//! counts. A solution copied into a doc comment, another step, a test or a page of the book is
//! an error naming both places.
//!
//! Whether the release *compiles* is known only by building it: `--check` runs `cargo build
//! --locked --offline` in the temporary directory and writes nothing if it fails. The release
//! gate builds every release it checks; `trax release` without `--check` leaves that to it.

use std::collections::{BTreeMap, BTreeSet, HashMap};
use std::fmt::Write as _;
use std::fs;
use std::path::{Component, Path, PathBuf};
use std::process::Command;

use crate::course::markers::{self, Block};
use crate::course::workspace::{given_or_current, package_name, step_of};
use crate::error::{Error, Result};

mod anchors;
mod book;
mod leaks;
mod manifests;
mod plan;
mod readme;
mod write;
pub use anchors::*;
pub use book::*;
pub use leaks::*;
pub use manifests::*;
pub use plan::*;
pub use readme::*;
pub use write::*;

/// The top-level entries of the workspace that go into a release (those that exist).
pub const RELEASED: &[&str] = &[
    ".cargo",
    ".gitignore",
    "ARCHITECTURE.md",
    "Cargo.lock",
    "Cargo.toml",
    "configs",
    "course.toml",
    "examples",
    "rustfmt.toml",
    "scenes",
    "slides",
    "src",
    "steps",
    "testkit",
    "trax-sim",
    "workspace-hack",
];

/// What stays out of the released entries because only the instructor runs it: the sources of
/// `trax release`, `trax grade` and `trax figures` (built behind the root package's
/// `instructor` feature, which the release's `Cargo.toml` does not have: see
/// [`student_manifest`]), and the manifest `trax figures` draws the slides' figures from (the
/// released book has the figures themselves, `slides/src/figures/*.png`). A student's build
/// compiles none of it and its source is not handed out.
pub const INSTRUCTOR_ONLY: &[&str] =
    &["slides/figures.toml", "src/course/figures", "src/course/grade", "src/course/markers.rs", "src/course/release"];

/// The mark that keeps a line of the root `Cargo.toml` out of a release (at the line's end).
pub const INSTRUCTOR_LINE: &str = "# instructor-only";

/// The file a release carries at its top, which `--force` looks for before it replaces a
/// directory: only a release is ever replaced.
pub const STAMP: &str = ".trax-release";

/// The student README's template: `{{STEPS}}` becomes the table of steps, `{{TASKS}}` what
/// each step asks, `{{KEPT}}` a sentence on the solutions handed out with `--through`, and
/// `{{RUST_VERSION}}` the workspace's `rust-version`.
pub const README_TEMPLATE: &str = include_str!("student-readme.md");

/// `trax release`'s flags.
#[derive(clap::Args, Debug, Clone)]
pub struct ReleaseArgs {
    /// Write the student workspace to DIR (which must not exist, or be empty)
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// Keep the solutions of steps 1 to N (handed out after their deadlines)
    #[arg(long, value_name = "N")]
    pub through: Option<u32>,
    /// Replace DIR if it holds an earlier release (a directory `trax release` wrote)
    #[arg(long)]
    pub force: bool,
    /// Build the release (`cargo build --locked --offline`) before putting it at DIR; nothing
    /// is written if it does not build. $CARGO_TARGET_DIR, if set, is the build's target
    /// directory, otherwise a temporary one beside DIR
    #[arg(long)]
    pub check: bool,
    /// The course workspace to release (default: the one the current directory is in)
    #[arg(long, value_name = "DIR")]
    pub workspace: Option<PathBuf>,
}

pub use crate::course::manifest::Step;

/// A solution block and where it is.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Solution {
    /// Relative to the workspace (and to the release).
    pub file: PathBuf,
    pub step: u32,
    pub block: Block,
    /// The block's lines, markers left out.
    pub lines: Vec<String>,
    /// The first sentence of the function's doc comment ([`markers::doc_summary`]).
    pub doc: String,
    /// Where the `todo!` is in the released file (1-based), for a removed block.
    pub todo_line: Option<usize>,
}

/// A file of the release.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct File {
    pub contents: Vec<u8>,
    pub executable: bool,
}

/// Everything a release holds, settled before anything is written.
#[derive(Clone, Debug)]
pub struct Plan {
    pub workspace: PathBuf,
    /// Solutions of steps `1..=through` are kept (0: none).
    pub through: u32,
    /// Relative path to contents.
    pub files: BTreeMap<PathBuf, File>,
    pub steps: Vec<Step>,
    /// The blocks replaced by `todo!()`.
    pub removed: Vec<Solution>,
    /// The blocks of steps `1..=through`, kept.
    pub kept: Vec<Solution>,
    /// What stayed out, for the summary: top-level entries and paths inside released ones.
    pub left_out: Vec<String>,
    /// Workspace members the release does not hold (their packages pruned from the lock).
    pub dropped_members: Vec<String>,
    /// For each file whose lines are not the workspace's (a block replaced, an allow line added,
    /// an anchor line removed), each released line's line in the workspace (1-based), or 0 for a
    /// line the release wrote. See [`Plan::origin`].
    pub origins: BTreeMap<PathBuf, Vec<usize>>,
}

impl Plan {
    /// The release's size in bytes.
    pub fn bytes(&self) -> u64 {
        self.files.values().map(|f| f.contents.len() as u64).sum()
    }

    /// A file's text, if the release holds it.
    pub fn text(&self, path: impl AsRef<Path>) -> Option<&str> {
        self.files.get(path.as_ref()).and_then(|f| std::str::from_utf8(&f.contents).ok())
    }

    /// The workspace's line (1-based) that line `line` of the released file `path` comes from;
    /// `None` for a line the release wrote (a `todo!`, an allow above an import).
    pub fn origin(&self, path: &Path, line: usize) -> Option<usize> {
        match self.origins.get(path) {
            Some(origin) => origin.get(line.wrapping_sub(1)).copied().filter(|&l| l > 0),
            None => Some(line),
        }
    }
}

/// `trax release`: plans the release, writes it, and returns the summary to print.
pub fn run(args: &ReleaseArgs) -> Result<String> {
    let workspace = given_or_current(args.workspace.as_deref())?;
    let plan = plan(&workspace, args.through)?;
    let target_dir = std::env::var_os("CARGO_TARGET_DIR").map(PathBuf::from);
    write(&plan, &args.out, &WriteOptions { force: args.force, check: args.check, target_dir })?;
    Ok(summary(&plan, &args.out))
}
