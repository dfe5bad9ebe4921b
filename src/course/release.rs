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
//! made from `student-readme.md` (beside this file) and the list of what each step asks, and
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

use super::markers::{self, Block};
use super::workspace::{given_or_current, package_name, step_of};
use crate::error::{Error, Result};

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
pub const INSTRUCTOR_ONLY: &[&str] = &[
    "slides/figures.toml",
    "src/course/figures",
    "src/course/grade",
    "src/course/markers.rs",
    "src/course/release.rs",
    "src/course/student-readme.md",
];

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

pub use super::manifest::Step;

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

// ---------------------------------------------------------------------------------------------
// The plan.

/// Reads `workspace` and settles the release: every file's contents, the blocks replaced and
/// kept, what stays out. Every error found is reported, one `file:line: message` a line.
pub fn plan(workspace: &Path, through: Option<u32>) -> Result<Plan> {
    if !workspace.join("Cargo.toml").is_file() || !workspace.join("steps").is_dir() {
        return Err(Error::usage(format!(
            "{}: not a course workspace (no Cargo.toml or no steps/)",
            workspace.display()
        )));
    }
    let ignored = Ignore::read(workspace);
    let mut files = BTreeMap::new();
    let mut left_out = Vec::new();
    let mut errors = Vec::new();

    let mut top: Vec<_> = read_dir_sorted(workspace)?;
    top.retain(|name| {
        let keep = RELEASED.contains(&name.as_str());
        if !keep {
            let dir = workspace.join(name).is_dir();
            left_out.push(if dir { format!("{name}/") } else { name.clone() });
        }
        keep
    });
    for name in &top {
        collect(workspace, Path::new(name), &ignored, &mut files, &mut left_out, &mut errors)?;
    }

    let steps = super::manifest::Course::load(workspace)?.steps;
    let last = steps.iter().map(|s| s.number).max().unwrap_or(0);
    let through = match through {
        Some(n) if n > last => {
            return Err(Error::usage(format!("--through {n}: the course has steps 1 to {last}")));
        }
        Some(n) => n,
        None => 0,
    };

    // mdBook's anchors: in a step, only as lines of their own, which the release removes
    for (path, file) in &files {
        if path.starts_with("steps")
            && let Ok(text) = std::str::from_utf8(&file.contents)
        {
            errors.extend(misplaced_anchors(path, text));
        }
    }

    // the solution blocks
    let mut removed = Vec::new();
    let mut kept = Vec::new();
    let mut origins = BTreeMap::new();
    let rust_files: Vec<PathBuf> = files.keys().filter(|p| p.extension().is_some_and(|e| e == "rs")).cloned().collect();
    for path in rust_files {
        let file = files.get_mut(&path).expect("listed");
        let Ok(source) = std::str::from_utf8(&file.contents) else {
            errors.push(format!("{}: not UTF-8", slash(&path)));
            continue;
        };
        let blocks = match markers::find_blocks(&path, source) {
            Ok(blocks) => blocks,
            Err(e) => {
                errors.push(e.to_string());
                continue;
            }
        };
        if blocks.is_empty() {
            continue;
        }
        let Some(step) = step_of(&path) else {
            for b in &blocks {
                errors.push(format!(
                    "{}:{}: a solution block outside a step's crate (steps/NN-name/): solutions belong to a step",
                    slash(&path),
                    b.begin
                ));
            }
            continue;
        };
        let solution = |b: &Block, todo_line| Solution {
            file: path.clone(),
            step,
            block: b.clone(),
            doc: markers::doc_summary(source, b.fn_line),
            lines: markers::block_lines(source, b).into_iter().map(String::from).collect(),
            todo_line,
        };
        if step <= through {
            kept.extend(blocks.iter().map(|b| solution(b, None)));
            continue;
        }
        let replacements: Vec<Vec<(String, usize)>> = blocks.iter().map(|b| released_block(source, b, step)).collect();
        let replaced = replace_keeping_anchors(source, &blocks, &replacements);
        // the imports only the solutions used, allowed to be unused until the student's code uses them
        let solutions_text: String =
            blocks.iter().flat_map(|b| markers::block_lines(source, b)).collect::<Vec<_>>().join("\n");
        let allow = markers::imports_for_solutions(&replaced, &solutions_text);
        let released = allow_unused(&replaced, &allow);
        // where each todo! landed: blocks are in order, each shifts the later ones, and so
        // does each allow line above it
        let mut shift: isize = 0;
        // where each released line comes from: each block's lines become its replacement's,
        // lines the release writes, and the anchor lines it keeps
        let mut origin = Vec::new();
        let mut next = 1;
        for (b, lines) in blocks.iter().zip(&replacements) {
            // the todo! is the last line the release writes
            let at = lines.iter().rposition(|(_, from)| *from == 0).unwrap_or(0);
            let todo_line = (b.begin as isize + shift) as usize + at;
            let todo_line = todo_line + allow.iter().filter(|&&l| l < todo_line).count();
            removed.push(solution(b, Some(todo_line)));
            shift += lines.len() as isize - (b.end - b.begin + 1) as isize;
            origin.extend(next..b.begin);
            origin.extend(lines.iter().map(|(_, from)| *from));
            next = b.end + 1;
        }
        origin.extend(next..=source.split_inclusive('\n').count());
        let mut with_allow = Vec::with_capacity(origin.len() + allow.len());
        for (k, &from) in origin.iter().enumerate() {
            if allow.contains(&(k + 1)) {
                with_allow.push(0);
            }
            with_allow.push(from);
        }
        origins.insert(path.clone(), with_allow);
        file.contents = released.into_bytes();
    }

    // the manifest's functions of each step are exactly those with a solution block (known
    // once every file's markers could be read)
    let markers_read = errors.is_empty();
    for step in steps.iter().filter(|_| markers_read) {
        let mut blocks: Vec<&str> = removed
            .iter()
            .chain(&kept)
            .filter(|s| s.step == step.number)
            .map(|s| super::manifest::last_segment(&s.block.function))
            .collect();
        blocks.sort();
        blocks.dedup();
        let mut listed: Vec<&str> = step.functions.iter().map(|f| super::manifest::last_segment(f)).collect();
        listed.sort();
        listed.dedup();
        if blocks != listed {
            errors.push(format!(
                "course.toml: step {}: functions lists {}, but the solution blocks of {} are in {}",
                step.number,
                listed.join(", "),
                slash(&step.path),
                blocks.join(", ")
            ));
        }
    }

    // the manifests and the lock
    let mut dropped_members = Vec::new();
    let mut dropped_dependencies = BTreeSet::new();
    let mut root_package = None;
    if let Some(manifest) =
        files.get(Path::new("Cargo.toml")).map(|f| String::from_utf8_lossy(&f.contents).into_owned())
    {
        root_package = package_name(&manifest);
        let (manifest, dropped) = student_manifest(&manifest);
        dropped_dependencies = dropped;
        match reduce_members(&manifest, &files) {
            Ok((text, dropped)) => {
                files.insert("Cargo.toml".into(), File { contents: text.into_bytes(), executable: false });
                dropped_members = dropped;
            }
            Err(e) => errors.push(format!("Cargo.toml:{e}")),
        }
    }
    for (path, file) in &files {
        if path.file_name().is_some_and(|n| n == "Cargo.toml") {
            errors.extend(check_paths(path, &String::from_utf8_lossy(&file.contents), &files));
        }
    }
    if let Some(lock) = files.get(Path::new("Cargo.lock")) {
        let mut dropped_packages = BTreeSet::new();
        for member in &dropped_members {
            if let Some(name) =
                fs::read_to_string(workspace.join(member).join("Cargo.toml")).ok().and_then(|m| package_name(&m))
            {
                dropped_packages.insert(name);
            }
        }
        let mut lock = String::from_utf8_lossy(&lock.contents).into_owned();
        if let Some(root) = &root_package {
            lock = drop_dependencies(&lock, root, &dropped_dependencies);
        }
        let pruned = prune_lock(&lock, &dropped_packages);
        files.insert("Cargo.lock".into(), File { contents: pruned.into_bytes(), executable: false });
    }

    let mut plan = Plan {
        workspace: workspace.to_path_buf(),
        through,
        files,
        steps,
        removed,
        kept,
        left_out,
        dropped_members,
        origins,
    };
    let readme = student_readme(&plan);
    plan.files.insert("README.md".into(), File { contents: readme.into_bytes(), executable: false });
    let stamp = match plan.through {
        0 => "A student release of the course, written by `trax release`: every step's solutions are todo!().\n"
            .to_string(),
        n => format!(
            "A student release of the course, written by `trax release --through {n}`: the solutions of steps 1 to {n} are in it, the later ones are todo!().\n"
        ),
    };
    plan.files.insert(STAMP.into(), File { contents: stamp.into_bytes(), executable: false });
    errors.extend(book_includes(&plan.files));
    errors.extend(leaks(&plan));
    if !errors.is_empty() {
        return Err(Error::input(format!(
            "{}\nnothing was written ({} problem{})",
            errors.join("\nerror: "),
            errors.len(),
            if errors.len() == 1 { "" } else { "s" }
        )));
    }
    Ok(plan)
}

/// What an `#[allow(unused_imports)]` above an import says.
pub const ALLOW_IMPORT: &str =
    "#[allow(unused_imports)] // what you write will use these; delete this line once it does";

/// `source` with [`ALLOW_IMPORT`] above each of the given lines (1-based), indented as it.
fn allow_unused(source: &str, lines: &[usize]) -> String {
    let mut out = String::with_capacity(source.len());
    for (k, line) in source.split_inclusive('\n').enumerate() {
        if lines.contains(&(k + 1)) {
            let indent = &line[..line.len() - line.trim_start().len()];
            let newline = if line.ends_with("\r\n") { "\r\n" } else { "\n" };
            out += &format!("{indent}{ALLOW_IMPORT}{newline}");
        }
        out += line;
    }
    out
}

fn read_dir_sorted(dir: &Path) -> Result<Vec<String>> {
    let entries = fs::read_dir(dir).map_err(|e| Error::input(format!("{}: {e}", dir.display())))?;
    let mut names = Vec::new();
    for entry in entries {
        let entry = entry.map_err(|e| Error::input(format!("{}: {e}", dir.display())))?;
        names.push(entry.file_name().to_string_lossy().into_owned());
    }
    names.sort();
    Ok(names)
}

/// Adds `rel` (a file or a directory, relative to `root`) to `files`, leaving out what a
/// release never holds.
fn collect(
    root: &Path,
    rel: &Path,
    ignored: &Ignore,
    files: &mut BTreeMap<PathBuf, File>,
    left_out: &mut Vec<String>,
    errors: &mut Vec<String>,
) -> Result<()> {
    let path = root.join(rel);
    let meta = fs::metadata(&path).map_err(|e| Error::input(format!("{}: {e}", path.display())))?;
    let name = rel.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    if ignored.matches(rel) {
        return Ok(());
    }
    if INSTRUCTOR_ONLY.iter().any(|p| rel == Path::new(p)) {
        left_out.push(if meta.is_dir() { format!("{}/", slash(rel)) } else { slash(rel) });
        return Ok(());
    }
    if meta.is_dir() {
        if rel.components().count() > 1 && (name == "target" || name == "grading") {
            left_out.push(format!("{}/", slash(rel)));
            return Ok(());
        }
        let ignored = ignored.within(root, rel);
        for child in read_dir_sorted(&path)? {
            collect(root, &rel.join(child), &ignored, files, left_out, errors)?;
        }
        return Ok(());
    }
    if name.ends_with(".snap.new") || name.ends_with(".pending-snap") {
        return Ok(());
    }
    if name.ends_with(".snap") && rel.starts_with("steps") {
        errors.push(format!(
            "{}: a snapshot under steps/ holds a solution's output byte for byte; snapshots are the instructor's (tests/snapshots/)",
            slash(rel)
        ));
        return Ok(());
    }
    let contents = fs::read(&path).map_err(|e| Error::input(format!("{}: {e}", path.display())))?;
    files.insert(rel.to_path_buf(), File { contents, executable: is_executable(&meta) });
    Ok(())
}

#[cfg(unix)]
fn is_executable(meta: &fs::Metadata) -> bool {
    use std::os::unix::fs::PermissionsExt;
    meta.permissions().mode() & 0o111 != 0
}

#[cfg(not(unix))]
fn is_executable(_meta: &fs::Metadata) -> bool {
    false
}

/// A path with `/` between its components, as the messages show paths.
fn slash(path: &Path) -> String {
    path.components().map(|c| c.as_os_str().to_string_lossy()).collect::<Vec<_>>().join("/")
}

/// The workspace's `.gitignore` files, read simply: the top one, and each one of a directory
/// below it (`slides/.gitignore`), whose patterns speak of what is under that directory. A
/// pattern with a leading `/` names a path from the file's directory, any other a file or
/// directory name anywhere below it; `*` stands for any characters.
#[derive(Clone)]
struct Ignore {
    /// Each pattern with the directory (relative, `/`-separated, empty at the top) of the
    /// `.gitignore` it is in.
    patterns: Vec<(String, String)>,
}

impl Ignore {
    fn read(workspace: &Path) -> Ignore {
        Ignore { patterns: Vec::new() }.within(workspace, Path::new(""))
    }

    /// These patterns and those of `root/dir/.gitignore`, if there is one.
    fn within(&self, root: &Path, dir: &Path) -> Ignore {
        let mut out = self.clone();
        let text = fs::read_to_string(root.join(dir).join(".gitignore")).unwrap_or_default();
        let base = slash(dir);
        out.patterns.extend(
            text.lines()
                .map(str::trim)
                .filter(|l| !l.is_empty() && !l.starts_with('#') && !l.starts_with('!'))
                .map(|l| (base.clone(), l.trim_end_matches('/').to_string())),
        );
        out
    }

    fn matches(&self, rel: &Path) -> bool {
        let path = slash(rel);
        let name = rel.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
        self.patterns.iter().any(|(base, p)| {
            let Some(below) =
                (if base.is_empty() { Some(path.as_str()) } else { path.strip_prefix(&format!("{base}/")) })
            else {
                return false;
            };
            match p.strip_prefix('/') {
                Some(anchored) => glob(anchored, below),
                None => glob(p, &name),
            }
        })
    }
}

/// `text` matches `pattern`, in which `*` stands for any characters.
fn glob(pattern: &str, text: &str) -> bool {
    match pattern.split_once('*') {
        None => pattern == text,
        Some((head, tail)) => text
            .strip_prefix(head)
            .is_some_and(|rest| (0..=rest.len()).filter(|&k| rest.is_char_boundary(k)).any(|k| glob(tail, &rest[k..]))),
    }
}

/// Whether the release holds `path` (relative), as a file or as a directory of files.
fn holds(files: &BTreeMap<PathBuf, File>, path: &Path) -> bool {
    files.contains_key(path) || files.range(path.to_path_buf()..).next().is_some_and(|(p, _)| p.starts_with(path))
}

/// The root manifest a student gets, and the dependencies it no longer names: every line that
/// ends in [`INSTRUCTOR_LINE`] left out (the `instructor` feature's place among the defaults,
/// the dependencies of the root package's tests), and the release profile made for the edit
/// loop: no whole-program LTO and incremental, so that an edit to a step rebuilds `trax` in
/// seconds rather than a minute. The feature itself and its optional dependencies stay, so that
/// the lock stays Cargo's own; off, they are neither fetched nor built, and on, the build fails
/// for want of the sources the release leaves out.
pub fn student_manifest(manifest: &str) -> (String, BTreeSet<String>) {
    let mut out = String::with_capacity(manifest.len());
    let mut dropped = BTreeSet::new();
    let mut section = String::new();
    let mut in_release_profile = false;
    for line in manifest.split_inclusive('\n') {
        let trimmed = line.trim();
        if trimmed.starts_with('[') {
            section = trimmed.to_string();
            if in_release_profile {
                in_release_profile = false;
            }
            if section == "[profile.release]" {
                in_release_profile = true;
                out.push_str(STUDENT_RELEASE_PROFILE);
                continue;
            }
        }
        if in_release_profile {
            continue;
        }
        if trimmed.ends_with(INSTRUCTOR_LINE) {
            if section.ends_with("dependencies]")
                && let Some(name) = trimmed.split(['=', '.', ' ']).next().filter(|n| !n.is_empty())
            {
                dropped.insert(name.to_string());
            }
            continue;
        }
        out.push_str(line);
    }
    let out = without_empty_sections(&out);
    // a dependency kept on another line (a dev-dependency that is a dependency too) stays
    let mut section = "";
    let mut kept = BTreeSet::new();
    for line in out.lines().map(str::trim) {
        if line.starts_with('[') {
            section = line;
        } else if ["[dependencies]", "[dev-dependencies]", "[build-dependencies]"].contains(&section)
            && let Some(name) = line.split(['=', '.', ' ']).next()
        {
            kept.insert(name.to_string());
        }
    }
    dropped.retain(|d| !kept.contains(d));
    (out, dropped)
}

/// `manifest` without the `[features]` and `[...dependencies]` sections that hold nothing but
/// comments and blanks (all their lines were the instructor's), nor the comments just above them.
fn without_empty_sections(manifest: &str) -> String {
    let lines: Vec<&str> = manifest.split_inclusive('\n').collect();
    let is_header = |l: &str| l.trim_start().starts_with('[');
    let mut keep = vec![true; lines.len()];
    for (k, line) in lines.iter().enumerate() {
        let header = line.trim();
        if !(is_header(line) && (header == "[features]" || header.ends_with("dependencies]"))) {
            continue;
        }
        let end = (k + 1..lines.len()).find(|&j| is_header(lines[j])).unwrap_or(lines.len());
        if lines[k + 1..end].iter().any(|l| !l.trim().is_empty() && !l.trim_start().starts_with('#')) {
            continue;
        }
        let mut start = k;
        while start > 0 && lines[start - 1].trim_start().starts_with('#') {
            start -= 1;
        }
        // the blank lines after the section go with it
        keep[start..end].iter_mut().for_each(|x| *x = false);
    }
    lines.iter().zip(keep).filter(|(_, k)| *k).map(|(l, _)| *l).collect()
}

/// The release profile of a student's release.
const STUDENT_RELEASE_PROFILE: &str = "[profile.release]
# For the edit loop: without whole-program LTO and with incremental builds, an edit to a step
# rebuilds `trax` in a few seconds (the course's own workspace links it with LTO, for speed).
debug = \"line-tables-only\"
incremental = true
";

/// `Cargo.lock` with `dependencies` no longer among those of the workspace package `package`
/// (the entries themselves stay: [`prune_lock`] drops what nothing reaches any more).
pub fn drop_dependencies(lock: &str, package: &str, dependencies: &BTreeSet<String>) -> String {
    if dependencies.is_empty() {
        return lock.to_string();
    }
    let mut out = String::with_capacity(lock.len());
    let mut in_package = false;
    let mut in_list = false;
    for line in lock.split_inclusive('\n') {
        let trimmed = line.trim();
        if trimmed == "[[package]]" {
            in_package = false;
            in_list = false;
        } else if trimmed == format!("name = \"{package}\"") {
            in_package = true;
        } else if in_package && trimmed == "dependencies = [" {
            in_list = true;
        } else if in_list && trimmed == "]" {
            in_list = false;
        } else if in_list {
            // "name", "name version" or "name version (source)"
            let name = trimmed.trim_end_matches(',').trim_matches('"').split_whitespace().next().unwrap_or("");
            if dependencies.contains(name) {
                continue;
            }
        }
        out.push_str(line);
    }
    out
}

/// The root manifest with its `[workspace] members` reduced to what the release holds, and the
/// members dropped. The error is `line: message`.
fn reduce_members(
    manifest: &str,
    files: &BTreeMap<PathBuf, File>,
) -> std::result::Result<(String, Vec<String>), String> {
    let mut section = String::new();
    let mut offset = 0;
    for (number, line) in manifest.split_inclusive('\n').enumerate() {
        let trimmed = line.trim();
        if trimmed.starts_with('[') {
            section = trimmed.to_string();
        }
        if section == "[workspace]" && trimmed.starts_with("members") && trimmed[7..].trim_start().starts_with('=') {
            let start = offset + line.find('[').ok_or(format!("{}: members is not a list", number + 1))?;
            let len = manifest[start..].find(']').ok_or(format!("{}: members has no closing ]", number + 1))?;
            let list = &manifest[start + 1..start + len];
            let members: Vec<String> =
                list.split(',').map(|m| m.trim().trim_matches('"').to_string()).filter(|m| !m.is_empty()).collect();
            let (kept, dropped): (Vec<String>, Vec<String>) = members.into_iter().partition(|m| {
                let dir = m.split_once('*').map_or(m.as_str(), |(head, _)| head).trim_end_matches('/');
                holds(files, Path::new(dir))
            });
            let list = kept.iter().map(|m| format!("\"{m}\"")).collect::<Vec<_>>().join(", ");
            let text = format!("{}[{list}]{}", &manifest[..start], &manifest[start + len + 1..]);
            return Ok((text, dropped));
        }
        offset += line.len();
    }
    Ok((manifest.to_string(), Vec::new()))
}

/// Errors for the `path = "..."` entries of a released manifest that point at something the
/// release does not hold.
fn check_paths(manifest_path: &Path, manifest: &str, files: &BTreeMap<PathBuf, File>) -> Vec<String> {
    let dir = manifest_path.parent().unwrap_or(Path::new(""));
    let mut errors = Vec::new();
    for (number, line) in manifest.lines().enumerate() {
        // `path = "..."` alone on its line, or as a key of an inline table
        for piece in line.split([',', '{']) {
            let Some(value) = piece.trim_start().strip_prefix("path").map(str::trim_start) else { continue };
            let Some(value) = value.strip_prefix('=').map(str::trim_start).and_then(|v| v.strip_prefix('"')) else {
                continue;
            };
            let Some(end) = value.find('"') else { continue };
            let target = normalise(&dir.join(&value[..end]));
            if !holds(files, &target) {
                errors.push(format!(
                    "{}:{}: path \"{}\" points at {}, which the release leaves out",
                    slash(manifest_path),
                    number + 1,
                    &value[..end],
                    slash(&target)
                ));
            }
        }
    }
    errors
}

/// `a/b/../c` as `a/c` (no file system access).
pub fn normalise(path: &Path) -> PathBuf {
    let mut out = PathBuf::new();
    for c in path.components() {
        match c {
            Component::ParentDir => {
                out.pop();
            }
            Component::CurDir => {}
            c => out.push(c),
        }
    }
    out
}

/// `Cargo.lock` without the packages `dropped` and whatever only they needed: the packages kept
/// are those reachable from the remaining workspace packages (the entries without a `source`),
/// which is what Cargo writes for the reduced workspace.
pub fn prune_lock(lock: &str, dropped: &BTreeSet<String>) -> String {
    if dropped.is_empty() {
        return lock.to_string();
    }
    // the header, then one chunk a [[package]]
    let mut chunks: Vec<String> = vec![String::new()];
    for line in lock.split_inclusive('\n') {
        if line.trim_end() == "[[package]]" {
            chunks.push(String::new());
        }
        chunks.last_mut().expect("one chunk at least").push_str(line);
    }
    struct Pkg {
        name: String,
        version: String,
        local: bool,
        deps: Vec<String>,
    }
    let field = |chunk: &str, key: &str| {
        chunk.lines().find_map(|l| {
            l.strip_prefix(key)
                .and_then(|r| r.trim_start().strip_prefix('='))
                .map(|v| v.trim().trim_matches('"').to_string())
        })
    };
    let packages: Vec<Pkg> = chunks[1..]
        .iter()
        .map(|c| {
            let deps = match c.find("dependencies = [") {
                Some(k) => {
                    let list = &c[k + 16..];
                    let list = &list[..list.find(']').unwrap_or(list.len())];
                    list.split(',').map(|d| d.trim().trim_matches('"').to_string()).filter(|d| !d.is_empty()).collect()
                }
                None => Vec::new(),
            };
            Pkg {
                name: field(c, "name").unwrap_or_default(),
                version: field(c, "version").unwrap_or_default(),
                local: field(c, "source").is_none(),
                deps,
            }
        })
        .collect();
    // a dependency is "name", "name version" or "name version (source)"
    let find = |dep: &str| -> Vec<usize> {
        let mut parts = dep.split_whitespace();
        let name = parts.next().unwrap_or("");
        let version = parts.next();
        (0..packages.len())
            .filter(|&k| packages[k].name == name && version.is_none_or(|v| packages[k].version == v))
            .collect()
    };
    let mut reached = vec![false; packages.len()];
    let mut todo: Vec<usize> =
        (0..packages.len()).filter(|&k| packages[k].local && !dropped.contains(&packages[k].name)).collect();
    while let Some(k) = todo.pop() {
        if reached[k] {
            continue;
        }
        reached[k] = true;
        for dep in &packages[k].deps {
            todo.extend(find(dep));
        }
    }
    let mut out = chunks[0].clone();
    for (k, chunk) in chunks[1..].iter().enumerate() {
        if reached[k] {
            out.push_str(chunk);
        }
    }
    // the last chunk kept may have lost the blank line after it, or keep one too many
    let trimmed = out.trim_end_matches('\n').len();
    out.truncate(trimmed);
    out.push('\n');
    out
}

// ---------------------------------------------------------------------------------------------
// mdBook's anchors.

/// Whether `line` is one of mdBook's anchor lines: a line comment alone on its line (blanks
/// aside), `// ANCHOR: name` or `// ANCHOR_END: name`, with which the slides cut a part out of
/// a step's source (`{{#include ../../../steps/NN-name/src/lib.rs:name}}`). The release keeps
/// them, those inside a replaced solution block too ([`released_block`]), so that the released
/// book's includes cut the same parts out of the student's code.
pub fn is_anchor_line(line: &str) -> bool {
    let Some(comment) = line.trim().strip_prefix("//") else { return false };
    let comment = comment.trim_start();
    let Some(name) = comment.strip_prefix("ANCHOR_END:").or_else(|| comment.strip_prefix("ANCHOR:")) else {
        return false;
    };
    let name = name.trim();
    !name.is_empty() && name.chars().all(|c| c.is_alphanumeric() || c == '_' || c == '-')
}

/// Whether mdBook would take `line` for an anchor: it looks for `ANCHOR: name` or
/// `ANCHOR_END: name` anywhere in a line, and leaves such a line out of what it includes.
fn mdbook_reads_an_anchor(line: &str) -> bool {
    ["ANCHOR:", "ANCHOR_END:"].iter().any(|key| {
        line.match_indices(key).any(|(at, _)| {
            line[at + key.len()..]
                .trim_start()
                .chars()
                .next()
                .is_some_and(|c| c.is_alphanumeric() || c == '_' || c == '-')
        })
    })
}

/// Whether an anchor line ([`is_anchor_line`]) opens its anchor (`// ANCHOR: name`) rather
/// than closes it (`// ANCHOR_END: name`).
fn opens_anchor(line: &str) -> bool {
    line.trim().trim_start_matches('/').trim_start().starts_with("ANCHOR:")
}

/// What replaces block `b` of `source` in a release, line by line, each with its line in the
/// workspace (0 for a line the release writes): the block's [`Block::replacement`] between the
/// anchor lines the block holds, those that open an anchor before it and those that close one
/// after it, each as it is in the workspace. An anchor the slides put inside a solution (the
/// loop of a kernel, say) stays where mdBook finds it, and the released book shows the
/// student's `todo!()` there.
fn released_block(source: &str, b: &Block, step: u32) -> Vec<(String, usize)> {
    let lines: Vec<&str> = source.split_inclusive('\n').collect();
    let marker = lines.get(b.begin - 1).copied().unwrap_or("");
    let newline = if marker.ends_with("\r\n") { "\r\n" } else { "\n" };
    let anchors: Vec<(usize, &str)> =
        (b.begin + 1..b.end).map(|n| (n, lines[n - 1])).filter(|(_, l)| is_anchor_line(l)).collect();
    let mut out: Vec<(String, usize)> =
        anchors.iter().filter(|(_, l)| opens_anchor(l)).map(|(n, l)| (l.to_string(), *n)).collect();
    out.extend(b.replacement(step, newline).split_inclusive('\n').map(|l| (l.to_string(), 0)));
    out.extend(anchors.iter().filter(|(_, l)| !opens_anchor(l)).map(|(n, l)| (l.to_string(), *n)));
    out
}

/// `source` with each of `blocks` replaced by its lines of `replacements` ([`released_block`]);
/// every other line kept byte for byte, line endings included.
fn replace_keeping_anchors(source: &str, blocks: &[Block], replacements: &[Vec<(String, usize)>]) -> String {
    let mut out = String::with_capacity(source.len());
    let mut skip_to = 0;
    for (i, line) in source.split_inclusive('\n').enumerate() {
        let number = i + 1;
        if number <= skip_to {
            continue;
        }
        match blocks.iter().position(|b| b.begin == number) {
            Some(k) => {
                replacements[k].iter().for_each(|(l, _)| out += l);
                skip_to = blocks[k].end;
            }
            None => out += line,
        }
    }
    out
}

/// An error for each line of a step's file that mdBook would read as an anchor but that is not
/// an anchor line of its own (`let x = 1; // ANCHOR: x`, `/// ANCHOR: x`): mdBook leaves the
/// whole line out of what it includes, code or doc with it, and inside a solution block the
/// release could not keep the anchor without keeping the solution's line.
fn misplaced_anchors(path: &Path, text: &str) -> Vec<String> {
    text.lines()
        .enumerate()
        .filter(|(_, line)| mdbook_reads_an_anchor(line) && !is_anchor_line(line))
        .map(|(k, line)| {
            format!(
                "{}:{}: an mdBook anchor must be a line comment alone on its line, `// ANCHOR: name` or `// ANCHOR_END: name` (mdBook leaves an anchor's whole line out of what it includes): `{}`",
                slash(path),
                k + 1,
                line.trim()
            )
        })
        .collect()
}

// ---------------------------------------------------------------------------------------------
// The book's includes.

/// Where the released book's pages are: `slides/src/**/*.md`.
pub const BOOK_PAGES: &str = "slides/src";

/// Whether `name` follows `key` in `line` as mdBook reads an anchor (`ANCHOR:\s*([\w_-]+)`:
/// the whole run of word characters is the name).
fn names_anchor(line: &str, key: &str, name: &str) -> bool {
    line.match_indices(key).any(|(at, _)| {
        let rest = line[at + key.len()..].trim_start();
        let word: String = rest.chars().take_while(|c| c.is_alphanumeric() || *c == '_' || *c == '-').collect();
        word == name
    })
}

/// `dir/rel` with `..` and `.` resolved, or `None` if it climbs above the release's top.
fn inside(dir: &Path, rel: &str) -> Option<PathBuf> {
    let mut out = PathBuf::new();
    for c in dir.join(rel).components() {
        match c {
            Component::ParentDir => {
                if !out.pop() {
                    return None;
                }
            }
            Component::CurDir => {}
            Component::Normal(n) => out.push(n),
            _ => return None,
        }
    }
    Some(out)
}

/// An error for each of mdBook's includes in a released page of the book ([`BOOK_PAGES`]:
/// `{{#include FILE}}`, `{{#include FILE:ANCHOR}}`, `{{#include FILE:LINES}}`, and
/// `{{#rustdoc_include ...}}` and `{{#playground ...}}` alike) that the release cannot
/// satisfy: FILE, relative to the page, must be a file the release holds (not one of
/// `catalogue/`, the root `tests/`, a `grading/` directory, ...), and an ANCHOR must open and
/// then close in FILE as released. The book is built from the release's own sources, so an
/// include that does not resolve there would show the student an empty block or an error.
fn book_includes(files: &BTreeMap<PathBuf, File>) -> Vec<String> {
    let mut errors = Vec::new();
    for (page, file) in files.range(PathBuf::from(BOOK_PAGES)..) {
        if !page.starts_with(BOOK_PAGES) {
            break;
        }
        if page.extension().is_none_or(|e| e != "md") {
            continue;
        }
        let Ok(text) = std::str::from_utf8(&file.contents) else { continue };
        let dir = page.parent().unwrap_or(Path::new(""));
        for (n, line) in text.lines().enumerate() {
            for (at, _) in line.match_indices("{{#") {
                // an escaped directive is text mdBook shows as it is
                if line[..at].ends_with('\\') {
                    continue;
                }
                let rest = &line[at + 3..];
                let Some(end) = rest.find("}}") else { continue };
                let mut words = rest[..end].split_whitespace();
                if !matches!(words.next(), Some("include" | "rustdoc_include" | "playground")) {
                    continue;
                }
                let Some(target) = words.next() else { continue };
                let directive = &line[at..at + 3 + end + 2];
                let place = format!("{}:{}", slash(page), n + 1);
                let (name, part) = target.split_once(':').map_or((target, None), |(f, p)| (f, Some(p)));
                let Some(path) = inside(dir, name) else {
                    errors.push(format!("{place}: `{directive}` names a file outside the release"));
                    continue;
                };
                let Some(included) = files.get(&path) else {
                    errors.push(format!(
                        "{place}: `{directive}` names {}, which the release leaves out (the book is built from the release's own files)",
                        slash(&path)
                    ));
                    continue;
                };
                let Some(anchor) = part.map(|p| p.split(':').next().unwrap_or(p)) else { continue };
                if anchor.is_empty() || anchor.chars().all(|c| c.is_ascii_digit()) {
                    continue;
                }
                let Ok(source) = std::str::from_utf8(&included.contents) else { continue };
                let lines: Vec<&str> = source.lines().collect();
                let start = lines.iter().position(|l| names_anchor(l, "ANCHOR:", anchor));
                let closed =
                    start.is_some_and(|s| lines[s + 1..].iter().any(|l| names_anchor(l, "ANCHOR_END:", anchor)));
                if !closed {
                    errors.push(format!(
                        "{place}: `{directive}`: {} as released has no `// ANCHOR: {anchor}` followed by its `// ANCHOR_END: {anchor}`",
                        slash(&path)
                    ));
                }
            }
        }
    }
    errors
}

// ---------------------------------------------------------------------------------------------
// Solutions that would leak.

/// Words that say nothing of a solution on their own.
const KEYWORDS: &[&str] = &[
    "_", "as", "break", "const", "continue", "crate", "else", "enum", "Err", "false", "fn", "for", "if", "impl", "in",
    "let", "loop", "match", "mod", "move", "mut", "None", "Ok", "pub", "ref", "return", "self", "Self", "Some",
    "static", "struct", "super", "true", "type", "use", "where", "while",
];

/// Whether a line of a solution is too plain to give anything away: once keywords and
/// punctuation are set aside, at most one word or number is left (`}`, `} else {`, `loop {`,
/// `break;`, `result`, `return Vec3::ZERO;`, `for _ in 0..n {`, `Some(x)`).
pub fn is_trivial(line: &str) -> bool {
    line.split(|c: char| !(c.is_alphanumeric() || c == '_' || c == ':' || c == '.'))
        .map(|w| w.trim_matches([':', '.']))
        .filter(|w| !w.is_empty() && !KEYWORDS.contains(w))
        .count()
        <= 1
}

/// A line with its blanks at both ends dropped and each run of blanks inside made one space.
pub fn normalise_line(line: &str) -> String {
    line.split_whitespace().collect::<Vec<_>>().join(" ")
}

/// Lines a solution shares with the given code because that is how the course's API is used:
/// each gives nothing away (it names a value every kernel needs, the way the given kernels and
/// the tests get it), so it is as trivial as a lone `}` and may appear in the release. Every
/// other line of a removed solution, trivial ones aside ([`is_trivial`]), is a leak wherever it
/// appears. An entry is a line with its blanks normalised ([`normalise_line`]); the tests hold
/// every entry to be in a solution of the course, so the list cannot outgrow the solutions.
pub const SHARED_LINES: &[&str] = &[
    // the camera ray through an image-plane point, as every kernel makes it
    "let ray = ctx.camera().make_ray(x, y);",
    // the header's samples a pixel
    "let n = ctx.num_samples();",
    // a surface's material, and its diffuse colour
    "let material = ctx.material(hit.material);",
    "let kd = ctx.material_kd(hit.material);",
    // step 01's given shading (which step 05's direct light reuses)
    "let n = facing_normal(hit, ray);",
    "let p = offset_point(ctx, ray, hit.t, n);",
    "let d2 = to_light.length_squared();",
    // a random point of the pixel from step 01, as step 02's given splatting kernel takes it
    "let (x, y) = random_sample(ctx, px);",
    // a running sum
    "let mut sum = 0.0;",
    // a loop over a pixel's k x k strata (the tests draw every stratum too)
    "for index in 0..k * k {",
    // a match arm naming a filter's fields
    "Filter::Gaussian { radius, sigma } => {",
    // Snell's law past the critical angle (the tests' oracle has its own, in Fresnel's sine form)
    "if sin_t >= 1.0 {",
];

/// A released line matches a solution's line when they are equal, blanks aside, or, in a
/// comment or a file that is not Rust, when it holds the solution's line (a line of 16
/// characters or more) anywhere: a solution quoted in a doc comment or a README.
const QUOTED_MIN: usize = 16;

/// Whether a normalised line of a solution may appear in the release: trivial
/// ([`is_trivial`]) or one of the [`SHARED_LINES`].
fn may_appear(line: &str) -> bool {
    line.is_empty() || is_trivial(line) || SHARED_LINES.contains(&line)
}

/// An error for each line of a removed solution that a released file holds (trivial and
/// [`SHARED_LINES`] aside), naming the file's line (in the workspace, [`Plan::origin`]) and the
/// solution's. Lines of kept solutions
/// (with `--through`) are not searched: a step handed out may share lines with a later one.
fn leaks(plan: &Plan) -> Vec<String> {
    // each removed solution's lines that must not appear, with their line in the source
    let mut by_line: HashMap<String, Vec<(&Solution, usize)>> = HashMap::new();
    for s in &plan.removed {
        for (k, l) in s.lines.iter().enumerate() {
            let line = normalise_line(l);
            // an anchor line is the slides', not the solution's: the release keeps it
            if !may_appear(&line) && !is_anchor_line(l) {
                by_line.entry(line).or_default().push((s, s.block.begin + 1 + k));
            }
        }
    }
    let long: Vec<(&str, &(&Solution, usize))> = by_line
        .iter()
        .filter(|(l, _)| l.chars().count() >= QUOTED_MIN)
        .flat_map(|(l, places)| places.iter().map(move |p| (l.as_str(), p)))
        .collect();

    let mut errors = Vec::new();
    for (path, file) in &plan.files {
        let Ok(text) = std::str::from_utf8(&file.contents) else { continue };
        let rust = path.extension().is_some_and(|e| e == "rs");
        let kept: Vec<(usize, usize)> =
            plan.kept.iter().filter(|s| &s.file == path).map(|s| (s.block.begin, s.block.end)).collect();
        for (k, raw) in text.lines().enumerate() {
            // the line in the workspace, where it would be mended (a line the release wrote, a
            // todo!, is named by its place in the release)
            let n = plan.origin(path, k + 1).unwrap_or(k + 1);
            let line = normalise_line(raw);
            if may_appear(&line) || kept.iter().any(|&(b, e)| (b..=e).contains(&n)) {
                continue;
            }
            let mut found: Vec<&(&Solution, usize)> = by_line.get(&line).into_iter().flatten().collect();
            if !rust || line.starts_with("//") {
                found.extend(long.iter().filter(|(s, _)| line.contains(s)).map(|(_, p)| *p));
            }
            if let Some((solution, at)) = found.first() {
                errors.push(format!(
                    "{}:{n}: a line of the solution of `{}` ({}:{at}): `{}`",
                    slash(path),
                    solution.block.function,
                    slash(&solution.file),
                    raw.trim()
                ));
            }
        }
    }
    errors
}

// ---------------------------------------------------------------------------------------------
// The student README.

/// The student README: [`README_TEMPLATE`] with the steps, what each asks, and the solutions
/// handed out.
pub fn student_readme(plan: &Plan) -> String {
    let mut steps = String::from("| Step | Crate | The lesson | The lecture | Its tests |\n|---|---|---|---|---|\n");
    for s in &plan.steps {
        let _ = writeln!(
            steps,
            "| {:02} | `{}` | {} | {} | `cargo test -p {}` |",
            s.number,
            slash(&s.path),
            lesson(&s.title),
            lecture_cell(s),
            s.package
        );
    }
    let mut tasks = String::new();
    for s in &plan.steps {
        let removed: Vec<&Solution> = plan.removed.iter().filter(|r| r.step == s.number).collect();
        let _ = writeln!(tasks, "### Step {:02}: {}\n", s.number, lesson(&s.title));
        if s.number <= plan.through {
            let _ = writeln!(tasks, "Handed out: this step's solutions are in the code.\n");
            continue;
        }
        if removed.is_empty() {
            let _ = writeln!(tasks, "Nothing to write: read the lesson and run its tests.\n");
            continue;
        }
        for r in removed {
            // the marker's text if it has one, else what the doc comment says the function does
            let what = match (&r.block.task, r.doc.is_empty()) {
                (None, false) => r.doc.clone(),
                _ => r.block.task(),
            };
            let _ = writeln!(
                tasks,
                "- `{}` ({}:{}): {}",
                r.block.function,
                slash(&r.file),
                r.todo_line.unwrap_or(r.block.begin),
                what
            );
        }
        tasks.push('\n');
    }
    let kept = match plan.through {
        0 => "Every step's functions are yours to write.".to_string(),
        1 => {
            "Step 01's solutions are handed out: they are in the code; the later steps are yours to write.".to_string()
        }
        n => format!(
            "The solutions of steps 01 to {n:02} are handed out: they are in the code; the later steps are yours to write."
        ),
    };
    let rust_version = plan
        .text("Cargo.toml")
        .and_then(|m| m.lines().find_map(|l| l.trim().strip_prefix("rust-version")?.trim_start().strip_prefix('=')))
        .map_or("1.88".to_string(), |v| v.trim().trim_matches('"').to_string());
    README_TEMPLATE
        .replace("{{RUST_VERSION}}", &rust_version)
        .replace("{{STEPS}}", steps.trim_end())
        .replace("{{TASKS}}", tasks.trim_end())
        .replace("{{KEPT}}", &kept)
}

/// The README's cell of a step's lecture: each chapter's directory, linked to its first page
/// (the lesson's cell names the slides).
fn lecture_cell(step: &Step) -> String {
    let chapters: Vec<String> = step
        .lecture
        .iter()
        .map(|c| {
            let dir = slash(c);
            format!("[`{dir}/`]({dir}/index.md)")
        })
        .collect();
    chapters.join(", ")
}

/// A lesson's title without its "Step NN: " and its final full stop.
fn lesson(title: &str) -> String {
    let t = title.split_once(": ").filter(|(head, _)| head.starts_with("Step")).map_or(title, |(_, rest)| rest);
    t.trim_end_matches('.').to_string()
}

// ---------------------------------------------------------------------------------------------
// Writing.

/// How [`write()`] puts the release in place.
#[derive(Clone, Debug, Default)]
pub struct WriteOptions {
    /// Replace `out` if it is an earlier release (it holds [`STAMP`]).
    pub force: bool,
    /// Build the release before putting it in place.
    pub check: bool,
    /// The target directory of that build; by default a temporary one beside `out`, removed
    /// after the build.
    pub target_dir: Option<PathBuf>,
}

/// Writes `plan` to `out`: into a temporary directory beside it, built there with `--check`,
/// then renamed to `out`. `out` must not exist, or be an empty directory, or, with
/// [`WriteOptions::force`], an earlier release. On any error nothing is left behind.
pub fn write(plan: &Plan, out: &Path, options: &WriteOptions) -> Result<()> {
    let out = std::path::absolute(out).map_err(|e| Error::usage(format!("{}: {e}", out.display())))?;
    let name = out.file_name().ok_or_else(|| Error::usage(format!("--out {}: names no directory", out.display())))?;
    let parent = out.parent().ok_or_else(|| Error::usage(format!("--out {}: names no directory", out.display())))?;
    if !parent.is_dir() {
        return Err(Error::usage(format!("--out {}: {} is not a directory", out.display(), parent.display())));
    }
    check_place(&plan.workspace, &out)?;
    let replace = match fs::read_dir(&out).map(|mut entries| entries.next().is_none()) {
        Ok(true) => Replace::Empty,
        Ok(false) if options.force && out.join(STAMP).is_file() => Replace::Release,
        Ok(_) if options.force => {
            return Err(Error::usage(format!(
                "--out {}: the directory is not empty and is no release (it has no {STAMP}); --force replaces only an earlier release",
                out.display()
            )));
        }
        Ok(_) => {
            return Err(Error::usage(format!(
                "--out {}: the directory is not empty (--force replaces an earlier release)",
                out.display()
            )));
        }
        Err(_) if out.exists() => {
            return Err(Error::usage(format!("--out {}: exists and is not a directory", out.display())));
        }
        Err(_) => Replace::Nothing,
    };
    let name = name.to_string_lossy();
    let pid = std::process::id();
    let staging = parent.join(format!(".{name}.release-{pid}"));
    let result = stage(plan, &staging, options, parent, &name)
        .and_then(|()| put_in_place(&staging, &out, replace, parent, &name));
    if result.is_err() {
        let _ = fs::remove_dir_all(&staging);
    }
    result
}

#[derive(Clone, Copy)]
enum Replace {
    Nothing,
    Empty,
    Release,
}

/// Refuses an `out` that is the workspace, holds it, or lies inside a part of it that is
/// released (the release would copy itself).
fn check_place(workspace: &Path, out: &Path) -> Result<()> {
    let workspace = fs::canonicalize(workspace).map_err(|e| Error::input(format!("{}: {e}", workspace.display())))?;
    // the nearest existing ancestor, canonical, and the rest as given
    let mut existing = out.to_path_buf();
    let mut rest = Vec::new();
    while !existing.exists() {
        rest.push(existing.file_name().map(|n| n.to_os_string()).unwrap_or_default());
        if !existing.pop() {
            break;
        }
    }
    let mut out_abs = fs::canonicalize(&existing).unwrap_or(existing);
    out_abs.extend(rest.iter().rev());
    if workspace.starts_with(&out_abs) {
        return Err(Error::usage(format!("--out {}: holds the workspace itself", out.display())));
    }
    if let Ok(inside) = out_abs.strip_prefix(&workspace)
        && let Some(top) = inside.components().next()
        && RELEASED.contains(&top.as_os_str().to_string_lossy().as_ref())
    {
        return Err(Error::usage(format!(
            "--out {}: inside the workspace's {}, which the release copies",
            out.display(),
            top.as_os_str().to_string_lossy()
        )));
    }
    Ok(())
}

fn io(path: &Path) -> impl Fn(std::io::Error) -> Error + '_ {
    move |e| Error::failed(format!("{}: {e}", path.display()))
}

fn stage(plan: &Plan, staging: &Path, options: &WriteOptions, parent: &Path, name: &str) -> Result<()> {
    if staging.exists() {
        fs::remove_dir_all(staging).map_err(io(staging))?;
    }
    fs::create_dir(staging).map_err(io(staging))?;
    for (rel, file) in &plan.files {
        let path = staging.join(rel);
        if let Some(dir) = path.parent() {
            fs::create_dir_all(dir).map_err(io(dir))?;
        }
        fs::write(&path, &file.contents).map_err(io(&path))?;
        #[cfg(unix)]
        if file.executable {
            use std::os::unix::fs::PermissionsExt;
            fs::set_permissions(&path, fs::Permissions::from_mode(0o755)).map_err(io(&path))?;
        }
    }
    if options.check {
        build(staging, options.target_dir.as_deref(), parent, name)?;
    }
    Ok(())
}

/// `cargo build --locked --offline` in the staged release. The compiler's errors, one line each
/// (`--message-format short`: `file:line:column: error...`, paths from the release's top), make
/// the error's message; the files' lines are the released files'.
fn build(staging: &Path, target_dir: Option<&Path>, parent: &Path, name: &str) -> Result<()> {
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    let own_target = target_dir.is_none();
    let target = match target_dir {
        Some(dir) => dir.to_path_buf(),
        None => parent.join(format!(".{name}.release-target-{}", std::process::id())),
    };
    eprintln!("checking the release: cargo build --locked --offline (a few minutes for a full build)");
    let output = Command::new(&cargo)
        .args(["build", "--locked", "--offline", "--message-format", "short"])
        .current_dir(staging)
        .env("CARGO_TARGET_DIR", &target)
        .output();
    if own_target {
        let _ = fs::remove_dir_all(&target);
    }
    match output {
        Ok(o) if o.status.success() => Ok(()),
        Ok(o) => {
            let stderr = String::from_utf8_lossy(&o.stderr);
            let errors: Vec<&str> =
                stderr.lines().filter(|l| l.contains(": error") || l.starts_with("error: failed")).collect();
            let shown = if errors.is_empty() {
                stderr.lines().rev().take(20).collect::<Vec<_>>().into_iter().rev().collect::<Vec<_>>()
            } else {
                errors
            };
            Err(Error::failed(format!(
                "the release does not build (cargo build --locked --offline: {}):\n{}\nnothing was written",
                o.status,
                shown.join("\n")
            )))
        }
        Err(e) => Err(Error::failed(format!("could not run {}: {e}; nothing was written", cargo.to_string_lossy()))),
    }
}

fn put_in_place(staging: &Path, out: &Path, replace: Replace, parent: &Path, name: &str) -> Result<()> {
    match replace {
        Replace::Nothing => fs::rename(staging, out).map_err(io(out)),
        Replace::Empty => {
            fs::remove_dir(out).map_err(io(out))?;
            fs::rename(staging, out).map_err(io(out))
        }
        Replace::Release => {
            let old = parent.join(format!(".{name}.old-{}", std::process::id()));
            fs::rename(out, &old).map_err(io(out))?;
            if let Err(e) = fs::rename(staging, out) {
                let _ = fs::rename(&old, out);
                return Err(io(out)(e));
            }
            fs::remove_dir_all(&old).map_err(io(&old))
        }
    }
}

/// What `trax release` prints when it is done.
pub fn summary(plan: &Plan, out: &Path) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "Wrote {}: {} files, {:.1} MB, from {}",
        out.display(),
        plan.files.len(),
        plan.bytes() as f64 / 1e6,
        plan.workspace.display()
    );
    let per_step = |list: &[Solution]| {
        let mut counts: BTreeMap<u32, usize> = BTreeMap::new();
        for r in list {
            *counts.entry(r.step).or_default() += 1;
        }
        counts.iter().map(|(step, n)| format!("step {step:02}: {n}")).collect::<Vec<_>>().join(", ")
    };
    let _ = writeln!(s, "  solutions replaced by todo!(): {} ({})", plan.removed.len(), per_step(&plan.removed));
    if plan.through > 0 {
        let _ = writeln!(
            s,
            "  solutions kept (--through {}): {} ({})",
            plan.through,
            plan.kept.len(),
            per_step(&plan.kept)
        );
    }
    let mut left_out = plan.left_out.clone();
    for entry in left_out.iter_mut().filter(|e| *e == "README.md") {
        entry.push_str(" (the student README replaces it)");
    }
    for member in &plan.dropped_members {
        if let Some(entry) = left_out.iter_mut().find(|e| e.trim_end_matches('/') == member) {
            entry.push_str(" (and its workspace membership)");
        }
    }
    let _ = writeln!(s, "  left out: {}", left_out.join(", "));
    let _ = writeln!(s, "  the student README is {}", out.join("README.md").display());
    s
}
