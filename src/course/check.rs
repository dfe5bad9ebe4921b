//! `trax check [STEP]`: the student's loop. Runs each step's public tests, each step in a
//! process of its own with a time limit, and says where the student stands, in lecture order
//! ([`Status`]): done, done with its extra credit left, in progress, not started (the first
//! function still `todo!()`), blocked by an earlier step (a function of it still `todo!()`, or
//! it does not compile), failing (the lowest-level failing test and what it said, then the
//! others), timed out, or not compiling (the compiler's first errors). Each row names the slides
//! and the function of the lesson to reread (and where the slides are: the chapters of the
//! lecture's book, `slides/src/`, the manifest's `lecture`), and the z-map of an image check
//! that failed.
//!
//! The tests are run with `cargo test -p STEP --locked --no-fail-fast`, built first with
//! `--no-run` (no time limit: the first build of a workspace takes minutes), then run with the
//! limit; libtest's plain output is read back (`test NAME ... ok`, the `---- NAME stdout ----`
//! sections of the failures) and judged by [`judge`]: the failures in the order of the step's
//! test files in the manifest (lowest level first), each `todo!()` placed in the step whose
//! file holds it.
//!
//! `--json` prints a [`Report`]: `workspace`, `checked`, `done` (done with or without extra
//! credit), and `steps`, one [`StepReport`] a step, whose fields are documented there; `status`
//! is one of `done`, `done_extra_credit_left`, `in_progress`, `not_started`, `blocked` (with
//! `blocked_by`, the earlier step's number), `failing`, `timed_out`, `does_not_compile`.

use std::collections::BTreeSet;
use std::ffi::OsString;
use std::fmt::Write as _;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::mpsc;
use std::time::{Duration, Instant};

use serde::Serialize;

use super::manifest::Course;
use super::process::{self, Ending, Limits};
use super::todo::{Site, TODO_PREFIX};
use super::workspace::given_or_current;
use crate::error::{Error, Result};

/// `trax check`'s flags.
#[derive(clap::Args, Debug, Clone)]
pub struct CheckArgs {
    /// The step to check: its number (4, 04) or name (hemisphere-sampling); every step if left
    /// out
    pub step: Option<String>,
    /// The course workspace (default: the one the current directory is in)
    #[arg(long, value_name = "DIR")]
    pub workspace: Option<PathBuf>,
    /// Seconds a step's tests may run (after they are built) before they are stopped and the
    /// step reported as timed out
    #[arg(long, value_name = "SECONDS", default_value_t = 600)]
    pub timeout: u64,
    /// Print the results as JSON (one object, `steps` in lecture order) instead of the table
    #[arg(long, conflicts_with = "watch")]
    pub json: bool,
    /// After checking, watch steps/ and check again a step asked for whose files change:
    /// written, created, removed or renamed (Ctrl-C stops)
    #[arg(long)]
    pub watch: bool,
}

pub use super::manifest::Step;

/// The steps of `workspace`, in lecture order: those of its manifest (`course.toml`), checked
/// against its files.
pub fn steps(workspace: &Path) -> Result<Vec<Step>> {
    Ok(Course::load(workspace)?.steps)
}

/// Where a step stands.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Status {
    /// Every test passes.
    Done,
    /// Every test that fails hits a `todo!()` of a function the manifest lists as extra credit
    /// (`extra_credit` in course.toml): the step is done, its extra credit is not.
    DoneExtraCreditLeft,
    /// Some of the step's own functions are written and their tests pass; every test that fails
    /// hits a `todo!()` of the step itself.
    InProgress,
    /// Every test that fails hits a `todo!()` of the step itself, and none of its own functions
    /// is written (no test of one passes).
    NotStarted,
    /// The tests fail only on an earlier step: a test hits a function of it still `todo!()`, or
    /// it does not compile (`blocked_by` is its number).
    Blocked,
    /// A test fails on something other than a `todo!()`.
    Failing,
    /// The tests ran past the time limit and were stopped.
    TimedOut,
    /// The step does not compile.
    DoesNotCompile,
}

impl Status {
    pub fn as_str(self) -> &'static str {
        match self {
            Status::Done => "done",
            Status::DoneExtraCreditLeft => "done (extra credit left)",
            Status::InProgress => "in progress",
            Status::NotStarted => "not started",
            Status::Blocked => "blocked",
            Status::Failing => "failing",
            Status::TimedOut => "timed out",
            Status::DoesNotCompile => "does not compile",
        }
    }

    /// Done, with or without its extra credit: what the exit status counts as done.
    pub fn is_done(self) -> bool {
        matches!(self, Status::Done | Status::DoneExtraCreditLeft)
    }
}

/// A function still `todo!()`.
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
pub struct Todo {
    pub function: Option<String>,
    pub file: String,
    pub line: usize,
    /// What the `todo!` says ("step 04: sample the disc by rejection").
    pub task: String,
}

/// A failing test.
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
pub struct Failure {
    /// `binary::test`: the test file's name and the test's (which starts with the name of the
    /// function it checks).
    pub test: String,
    /// What it said: the panic's message, and where.
    pub message: String,
}

/// One step's row.
#[derive(Clone, Debug, Serialize)]
pub struct StepReport {
    pub step: u32,
    pub name: String,
    pub package: String,
    pub status: Status,
    /// The earlier step this one waits for, when `status` is `blocked`: a function of it is
    /// still `todo!()` (`todo` names it) or, when `compile_errors` is set, it does not compile.
    pub blocked_by: Option<u32>,
    pub passed: usize,
    pub failed: usize,
    /// The function still `todo!()` to write next: when `blocked`, the earlier step's; else the
    /// step's own first (in source order), then an earlier step's, then extra credit.
    pub todo: Option<Todo>,
    /// The first test that failed on something other than a `todo!()`, lowest level first: in
    /// the order of the step's test files in the manifest (`tests` in course.toml), then by
    /// test name.
    pub failure: Option<Failure>,
    /// The other tests that failed on something other than a `todo!()`, in the same order.
    pub also_failing: Vec<String>,
    /// The compiler's first errors (the step's own, or, when `blocked`, the earlier step's).
    pub compile_errors: Option<String>,
    /// Tests still running when the time limit stopped them (as far as libtest said).
    pub still_running: Vec<String>,
    /// PNGs an image check wrote on failure: the z-map, the student's render, the reference.
    pub images: Vec<String>,
    /// What to reread: the slides, and the doc of the function the first failure checks (or of
    /// the one still `todo!()`), else the lesson.
    pub reread: String,
    pub seconds: f64,
}

impl StepReport {
    fn new(step: &Step) -> StepReport {
        StepReport {
            step: step.number,
            name: step.name.clone(),
            package: step.package.clone(),
            status: Status::Done,
            blocked_by: None,
            passed: 0,
            failed: 0,
            todo: None,
            failure: None,
            also_failing: Vec::new(),
            compile_errors: None,
            still_running: Vec::new(),
            images: Vec::new(),
            reread: String::new(),
            seconds: 0.0,
        }
    }
}

/// The whole check, for `--json`.
#[derive(Clone, Debug, Serialize)]
pub struct Report {
    pub workspace: String,
    pub steps: Vec<StepReport>,
    /// The steps checked that are done, with or without their extra credit.
    pub done: usize,
    pub checked: usize,
}

/// `trax check`: checks the steps asked for, printing each row as it comes (or the JSON at the
/// end), then watches if asked. Returns whether every step checked is done, with or without its
/// extra credit (the exit status is 0 only then).
pub fn run(args: &CheckArgs) -> Result<bool> {
    let workspace = given_or_current(args.workspace.as_deref())?;
    let all = steps(&workspace)?;
    if all.is_empty() {
        return Err(Error::input(format!("{}: no steps (steps/NN-name/ with a Cargo.toml)", workspace.display())));
    }
    let chosen: Vec<Step> = match &args.step {
        Some(key) => {
            let Some(step) = all.iter().find(|s| s.is(key)) else {
                let known: Vec<String> = all.iter().map(|s| format!("{} ({})", s.number, s.name)).collect();
                return Err(Error::usage(format!(
                    "no step '{key}' in {}: the steps are {}",
                    workspace.display(),
                    known.join(", ")
                )));
            };
            vec![step.clone()]
        }
        None => all.clone(),
    };
    let runner =
        Runner { workspace: workspace.clone(), timeout: Duration::from_secs(args.timeout.max(1)), steps: all.clone() };
    if !args.json {
        println!(
            "trax check: {} step{} in {}\n",
            chosen.len(),
            if chosen.len() == 1 { "" } else { "s" },
            workspace.display()
        );
    }
    let progress = !args.json && std::io::stderr().is_terminal();
    let mut reports = Vec::new();
    for step in &chosen {
        let report = runner.check(step, progress);
        if !args.json {
            print!("{}", row(&report));
        }
        reports.push(report);
    }
    let done = reports.iter().filter(|r| r.status.is_done()).count();
    if args.json {
        let report =
            Report { workspace: workspace.display().to_string(), done, checked: reports.len(), steps: reports.clone() };
        println!("{}", serde_json::to_string_pretty(&report).map_err(|e| Error::failed(e.to_string()))?);
    } else {
        println!("\n{done} of {} step{} done.", reports.len(), if reports.len() == 1 { "" } else { "s" });
    }
    if args.watch {
        watch(&runner, &chosen, &mut reports)?;
    }
    Ok(done == reports.len())
}

/// The failing tests listed by name under the first failure; past this many, a count.
const ALSO_FAILING_SHOWN: usize = 5;

/// A step's row of the table: the status and its detail, then what to reread.
pub fn row(r: &StepReport) -> String {
    const INDENT: &str = "                                            ";
    let label = match (r.status, r.blocked_by) {
        (Status::Blocked, Some(n)) if r.compile_errors.is_some() => {
            format!("blocked by step {n:02} (does not compile)")
        }
        (Status::Blocked, Some(n)) => format!("blocked by step {n:02}"),
        (status, _) => status.as_str().to_string(),
    };
    let mut out = format!("{:02}  {:<20}  {:<16}  ", r.step, r.name, label);
    let tests = format!("{} of {} tests pass", r.passed, r.passed + r.failed);
    let todo = || r.todo.as_ref().map_or_else(|| "a function is still todo!()".to_string(), describe_todo);
    match r.status {
        Status::Done => writeln!(out, "{tests}").unwrap(),
        Status::DoneExtraCreditLeft => writeln!(out, "{tests}; extra credit left: {}", todo()).unwrap(),
        Status::InProgress => writeln!(out, "{tests}; next: {}", todo()).unwrap(),
        Status::NotStarted => {
            writeln!(out, "{}", todo()).unwrap();
            if r.passed > 0 {
                writeln!(out, "{INDENT}{tests}").unwrap();
            }
        }
        Status::Blocked if r.compile_errors.is_some() => {
            writeln!(out, "its first errors:").unwrap();
            for line in r.compile_errors.as_deref().unwrap_or("").lines().take(12) {
                writeln!(out, "{INDENT}  {line}").unwrap();
            }
        }
        Status::Blocked => writeln!(out, "{tests}; {}", todo()).unwrap(),
        Status::Failing => {
            if let Some(f) = &r.failure {
                writeln!(out, "{tests}; first failure: {}", f.test).unwrap();
                for line in f.message.lines().take(8) {
                    writeln!(out, "{INDENT}  {line}").unwrap();
                }
            } else {
                writeln!(out, "{tests}").unwrap();
            }
            if r.also_failing.len() > ALSO_FAILING_SHOWN {
                writeln!(out, "{INDENT}and {} other tests fail", r.also_failing.len()).unwrap();
            } else {
                for test in &r.also_failing {
                    writeln!(out, "{INDENT}also failing: {test}").unwrap();
                }
            }
            if let Some(todo) = &r.todo {
                writeln!(out, "{INDENT}and {}", describe_todo(todo)).unwrap();
            }
        }
        Status::TimedOut => {
            let finished = if r.passed + r.failed == 0 {
                "no test finished before it".to_string()
            } else {
                format!("{tests} before it")
            };
            writeln!(out, "stopped after the time limit; {finished}").unwrap();
            if !r.still_running.is_empty() {
                writeln!(out, "{INDENT}still running: {}", r.still_running.join(", ")).unwrap();
            }
        }
        Status::DoesNotCompile => {
            writeln!(out, "the compiler's first errors:").unwrap();
            for line in r.compile_errors.as_deref().unwrap_or("").lines().take(12) {
                writeln!(out, "{INDENT}  {line}").unwrap();
            }
        }
    }
    for image in &r.images {
        writeln!(out, "{INDENT}{image}").unwrap();
    }
    if r.status != Status::Done {
        writeln!(out, "{INDENT}reread: {}", r.reread).unwrap();
    }
    out
}

pub fn describe_todo(todo: &Todo) -> String {
    let site = match &todo.function {
        Some(f) => format!("`{f}` in {}:{}", todo.file, todo.line),
        None => format!("{}:{}", todo.file, todo.line),
    };
    if todo.task.is_empty() {
        format!("{site} is still todo!()")
    } else {
        format!("{site} is still todo!() ({task})", task = todo.task)
    }
}

/// Runs a step's tests.
pub struct Runner {
    pub workspace: PathBuf,
    pub timeout: Duration,
    /// Every step of the course: a `todo!()` or a crate that does not compile is placed in its
    /// step through them.
    pub steps: Vec<Step>,
}

impl Runner {
    fn cargo(&self) -> Command {
        let cargo = std::env::var_os("CARGO").unwrap_or_else(|| OsString::from("cargo"));
        let mut cmd = Command::new(cargo);
        cmd.current_dir(&self.workspace)
            .env("RUST_BACKTRACE", "0")
            .env("CARGO_TERM_COLOR", "never")
            .stdin(Stdio::null());
        cmd
    }

    /// Builds and runs `step`'s tests; `progress` prints what it is doing on stderr.
    pub fn check(&self, step: &Step, progress: bool) -> StepReport {
        let started = Instant::now();
        if progress {
            eprint!("building step {:02} ...\r", step.number);
        }
        let mut build = self.cargo();
        build.args(["test", "-p", &step.package, "--locked", "--no-run", "--message-format", "short"]);
        let built = process::run(build, Limits::default());
        if !built.success() {
            let mut report = judge_build(step, &self.steps, &built.output, &self.workspace);
            report.seconds = started.elapsed().as_secs_f64();
            return report;
        }
        if progress {
            eprint!("testing step {:02} ... \r", step.number);
        }
        let mut test = self.cargo();
        test.args(["test", "-p", &step.package, "--locked", "--no-fail-fast", "--", "--color", "never"]);
        let ran = process::run(test, Limits { wall: Some(self.timeout), output: None, memory: None });
        let timed_out = matches!(ran.ending, Ending::TimedOut(_));
        if progress {
            eprint!("                      \r");
        }
        let run = Run { log: &ran.output, success: ran.success(), timed_out };
        let mut report = judge(step, &self.steps, run, &self.workspace);
        report.seconds = started.elapsed().as_secs_f64();
        report
    }
}

/// A finished `cargo test` of a step, as [`judge`] reads it.
#[derive(Clone, Copy, Debug)]
pub struct Run<'a> {
    /// What cargo and the test binaries printed.
    pub log: &'a str,
    /// Whether cargo exited with success.
    pub success: bool,
    /// Whether the time limit stopped it.
    pub timed_out: bool,
}

/// The row of a step that did not build: its own errors, or an earlier step's (`blocked`), as
/// the `error: could not compile `PACKAGE`` lines of `output` tell.
pub fn judge_build(step: &Step, steps: &[Step], output: &str, workspace: &Path) -> StepReport {
    let mut report = StepReport::new(step);
    report.compile_errors = Some(first_errors(output));
    let crates = uncompiled_crates(output);
    let blocker = steps
        .iter()
        .filter(|s| s.number != step.number && crates.contains(&s.package))
        .min_by_key(|s| s.number)
        .filter(|_| !crates.contains(&step.package));
    match blocker {
        Some(earlier) => {
            report.status = Status::Blocked;
            report.blocked_by = Some(earlier.number);
            report.reread = reread(workspace, earlier, None);
        }
        None => {
            report.status = Status::DoesNotCompile;
            report.reread = reread(workspace, step, None);
        }
    }
    report
}

/// The packages of cargo's `error: could not compile `NAME` (lib) ...` lines.
fn uncompiled_crates(output: &str) -> Vec<String> {
    output
        .lines()
        .filter_map(|l| l.strip_prefix("error: could not compile `")?.split_once('`').map(|(name, _)| name.to_string()))
        .collect()
}

/// The row of a step whose tests ran: the tests read from the log, the failures ordered lowest
/// level first (the manifest's order of the step's test files, then the tests' names), each
/// `todo!()` placed in the step whose file holds it, and the status decided from them.
pub fn judge(step: &Step, steps: &[Step], run: Run<'_>, workspace: &Path) -> StepReport {
    let mut report = StepReport::new(step);
    let parsed = parse_tests(run.log);
    report.passed = parsed.passed.len();
    report.failed = parsed.failed.len();
    let mut failed = parsed.failed.clone();
    failed.sort_by(|(a, _), (b, _)| {
        let key = |name: &str| {
            let (binary, test) = name.split_once("::").unwrap_or(("", name));
            (step.test_rank(binary), binary.to_string(), test.to_string())
        };
        key(a).cmp(&key(b))
    });
    // a todo's class: 0 the step's own, 1 an earlier step's, 2 extra credit (anyone's)
    let owner = |t: &Todo| steps.iter().find(|s| Path::new(&t.file).starts_with(&s.path));
    let class = |t: &Todo| match owner(t) {
        Some(s) if t.function.as_deref().is_some_and(|f| s.is_extra_credit(f)) => 2,
        Some(s) if s.number != step.number => 1,
        _ => 0,
    };
    let mut todos: Vec<Todo> = Vec::new();
    let mut failures: Vec<Failure> = Vec::new();
    for (test, output) in &failed {
        report.images.extend(images_in(output));
        match todo_in(output, workspace) {
            Some(todo) => todos.push(todo),
            None => failures.push(Failure { test: test.clone(), message: failure_message(output) }),
        }
    }
    // the z-map first, then the pair it compares
    let rank = |l: &String| ["z-map: ", "student: ", "reference: "].iter().position(|p| l.starts_with(p));
    report.images.sort_by(|a, b| (rank(a), a).cmp(&(rank(b), b)));
    report.images.dedup();
    // within a class, the step's own first, in source order
    let key = |t: &Todo| (class(t), owner(t).is_some_and(|s| s.number != step.number), t.file.clone(), t.line);
    todos.sort_by_key(key);
    todos.dedup();
    let lesson = lesson_functions(workspace, step);
    let blocker = todos.iter().filter(|t| class(t) == 1).filter_map(owner).min_by_key(|s| s.number);
    report.status = if run.timed_out {
        report.still_running = parsed.still_running.clone();
        Status::TimedOut
    } else if !failures.is_empty() {
        Status::Failing
    } else if let Some(earlier) = blocker {
        report.blocked_by = Some(earlier.number);
        Status::Blocked
    } else if !todos.is_empty() && todos.iter().all(|t| class(t) == 2) {
        Status::DoneExtraCreditLeft
    } else if !todos.is_empty() {
        if own_work_passes(step, &parsed.passed, &lesson) { Status::InProgress } else { Status::NotStarted }
    } else if run.success && report.passed > 0 {
        Status::Done
    } else {
        // cargo failed without a failing test: a test binary that died (an abort, a stack
        // overflow) before its summary
        failures.push(Failure { test: "(a test binary)".into(), message: last_lines(run.log, 8) });
        Status::Failing
    };
    report.todo = match report.blocked_by {
        Some(n) => todos.iter().find(|t| class(t) == 1 && owner(t).is_some_and(|s| s.number == n)).cloned(),
        None => todos.first().cloned(),
    };
    let mut failures = failures.into_iter();
    report.failure = failures.next();
    report.also_failing = failures.map(|f| f.test).collect();
    report.reread = match (report.status, &report.failure, report.blocked_by) {
        (Status::Failing, Some(f), _) => {
            let checked = checked_function(&f.test, &lesson).or_else(|| named_function(&f.message, &lesson));
            reread(workspace, step, checked.as_deref())
        }
        (Status::Blocked, _, Some(n)) => {
            let earlier = steps.iter().find(|s| s.number == n).unwrap_or(step);
            reread(workspace, earlier, report.todo.as_ref().and_then(|t| t.function.as_deref()))
        }
        (Status::TimedOut, _, _) => {
            let checked = report.still_running.first().and_then(|t| checked_function(t, &lesson));
            reread(workspace, step, checked.as_deref())
        }
        _ => reread(workspace, step, report.todo.as_ref().and_then(|t| t.function.as_deref())),
    };
    report
}

/// The function of the lesson (`lesson`, the names of its `fn`s) that `test` (`binary::name`)
/// checks: the longest whose name the test's starts with (`sample_disc_rejection` for
/// `sample_disc_rejection_is_uniform`), else the one the test file is named after.
pub fn checked_function(test: &str, lesson: &[String]) -> Option<String> {
    let (binary, name) = test.split_once("::").unwrap_or(("", test));
    let name = name.rsplit("::").next().unwrap_or(name);
    lesson
        .iter()
        .filter(|f| name == f.as_str() || name.strip_prefix(f.as_str()).is_some_and(|rest| rest.starts_with('_')))
        .max_by_key(|f| f.len())
        .or_else(|| lesson.iter().find(|f| f.as_str() == binary))
        .cloned()
}

/// The longest function of the lesson named, as a whole word, in a failure's message.
fn named_function(message: &str, lesson: &[String]) -> Option<String> {
    let words: BTreeSet<&str> =
        message.split(|c: char| !(c.is_alphanumeric() || c == '_')).filter(|w| !w.is_empty()).collect();
    lesson.iter().filter(|f| words.contains(f.as_str())).max_by_key(|f| f.len()).cloned()
}

/// The names of the `fn`s of `step`'s lesson (its `src/lib.rs`).
fn lesson_functions(workspace: &Path, step: &Step) -> Vec<String> {
    let source = std::fs::read_to_string(workspace.join(step.dir()).join("src/lib.rs")).unwrap_or_default();
    let mut names: Vec<String> = source.lines().filter_map(super::todo::fn_name).collect();
    names.sort();
    names.dedup();
    names
}

/// Whether a passing test of the step's own test files checks one of the student's functions
/// (the manifest's `functions`): the step is under way, not untouched. Tests of provided code (step 01's `shade`) pass from the
/// start and show nothing.
fn own_work_passes(step: &Step, passed: &[String], lesson: &[String]) -> bool {
    passed.iter().any(|test| {
        let binary = test.split_once("::").map_or("", |(b, _)| b);
        step.tests.iter().any(|t| t == binary) && checked_function(test, lesson).is_some_and(|f| step.is_students(&f))
    })
}

/// The tests of a `cargo test` log.
#[derive(Debug, Default, PartialEq)]
pub struct Parsed {
    /// `binary::test` of every test that passed.
    pub passed: Vec<String>,
    /// `binary::test` of every test that failed, with what it printed, in the order run.
    pub failed: Vec<(String, String)>,
    /// Tests libtest said were running long, and that had not finished.
    pub still_running: Vec<String>,
}

/// Reads libtest's plain output: `Running tests/NAME.rs (...)` (or `unittests`, `Doc-tests`)
/// starts a binary, `test T ... ok|FAILED` ends a test, `---- T stdout ----` starts what a
/// failed test printed, up to the next such line or `failures:`. Tests of a binary run side by
/// side and finish in any order, so the tests are listed by binary, in the order cargo ran them,
/// then by name: the first failure is the same on every run.
pub fn parse_tests(log: &str) -> Parsed {
    let mut parsed = Parsed::default();
    let mut binary = String::new();
    let mut binaries = 0usize;
    let mut passed: Vec<(usize, String)> = Vec::new();
    let mut failed_names: Vec<(usize, String)> = Vec::new();
    let mut outputs: Vec<(String, String)> = Vec::new();
    let mut section: Option<(String, String)> = None;
    let mut long: BTreeSet<String> = BTreeSet::new();
    let mut finished: BTreeSet<String> = BTreeSet::new();
    for line in log.lines() {
        let trimmed = line.trim_start();
        if let Some(rest) = trimmed.strip_prefix("Running ").filter(|_| line.starts_with(' ')) {
            if let Some(s) = section.take() {
                outputs.push(s);
            }
            binary = binary_name(rest);
            binaries += 1;
            continue;
        }
        if let Some(rest) = trimmed.strip_prefix("Doc-tests ").filter(|_| line.starts_with(' ')) {
            if let Some(s) = section.take() {
                outputs.push(s);
            }
            binary = format!("doc({})", rest.trim());
            binaries += 1;
            continue;
        }
        if let Some(name) = line.strip_prefix("---- ").and_then(|l| l.strip_suffix(" stdout ----")) {
            if let Some(s) = section.take() {
                outputs.push(s);
            }
            section = Some((format!("{binary}::{name}"), String::new()));
            continue;
        }
        if line == "failures:" || line.starts_with("test result: ") {
            if let Some(s) = section.take() {
                outputs.push(s);
            }
            continue;
        }
        if let Some((_, text)) = &mut section {
            text.push_str(line);
            text.push('\n');
            continue;
        }
        if let Some(rest) = line.strip_prefix("test ") {
            if let Some(name) = rest.strip_suffix(" has been running for over 60 seconds") {
                long.insert(format!("{binary}::{name}"));
            } else if let Some((name, result)) = rest.rsplit_once(" ... ") {
                let name = format!("{binary}::{}", name.trim());
                match result.trim() {
                    "ok" => passed.push((binaries, name.clone())),
                    "FAILED" => failed_names.push((binaries, name.clone())),
                    _ => {}
                }
                finished.insert(name);
            }
        }
    }
    if let Some(s) = section.take() {
        outputs.push(s);
    }
    passed.sort();
    parsed.passed = passed.into_iter().map(|(_, name)| name).collect();
    failed_names.sort();
    for (_, name) in failed_names {
        let output = outputs.iter().find(|(n, _)| *n == name).map(|(_, o)| o.clone()).unwrap_or_default();
        parsed.failed.push((name, output));
    }
    parsed.still_running = long.into_iter().filter(|n| !finished.contains(n)).collect();
    parsed
}

/// `pixel_offset` from `tests/pixel_offset.rs (target/debug/deps/pixel_offset-1a2b)`, `lib`
/// from `unittests src/lib.rs (...)`.
fn binary_name(running: &str) -> String {
    let path = running.split(" (").next().unwrap_or(running).trim();
    if path.starts_with("unittests") {
        return "lib".into();
    }
    Path::new(path).file_stem().map_or_else(|| path.to_string(), |s| s.to_string_lossy().into_owned())
}

/// The `todo!()` a failed test hit, if it hit one: its place (the last `panicked at` before
/// the message: a kernel's panic is reported inside the runner's error) and its task.
pub fn todo_in(output: &str, workspace: &Path) -> Option<Todo> {
    let at = output.find(TODO_PREFIX)?;
    let before = &output[..at];
    let location = before.rfind("panicked at ").map(|p| &before[p + "panicked at ".len()..]).and_then(|rest| {
        // the location ends at the first ':' followed by white space
        let end = rest.char_indices().find(|&(i, c)| c == ':' && rest[i + 1..].starts_with(char::is_whitespace))?.0;
        Some(&rest[..end])
    });
    let task = output[at + TODO_PREFIX.len()..].lines().next().unwrap_or("").trim_start_matches(':').trim().to_string();
    let site = location.and_then(|l| Site::locate(l, workspace));
    Some(match site {
        Some(site) => Todo { function: site.function, file: site.file.display().to_string(), line: site.line, task },
        None => Todo { function: None, file: "?".into(), line: 0, task },
    })
}

/// What a failed test said: from its `panicked at` on, without libtest's notes.
pub fn failure_message(output: &str) -> String {
    let from = output.find("panicked at ").map_or(0, |p| p + "panicked at ".len());
    let text = &output[from..];
    let mut lines: Vec<&str> = Vec::new();
    for line in text.lines() {
        if line.starts_with("note: run with `RUST_BACKTRACE") || line.starts_with("stack backtrace:") {
            break;
        }
        lines.push(line);
    }
    // "file:line:col:" on its own, then the message: put the place after the message
    if let Some(first) = lines.first()
        && let Some(place) = first.strip_suffix(':')
        && lines.len() > 1
    {
        let mut message: Vec<String> = lines[1..].iter().map(|l| l.to_string()).collect();
        while message.last().is_some_and(|l| l.trim().is_empty()) {
            message.pop();
        }
        message.push(format!("(at {place})"));
        return message.join("\n");
    }
    lines.join("\n").trim().to_string()
}

/// The PNG paths an image check printed (`  z-map: PATH`, `  student: PATH`, `  reference: PATH`).
pub fn images_in(output: &str) -> Vec<String> {
    output
        .lines()
        .map(str::trim)
        .filter(|l| ["z-map: ", "student: ", "reference: "].iter().any(|p| l.starts_with(p)) && l.ends_with(".png"))
        .map(str::to_string)
        .collect()
}

/// The compiler's first errors from a `--message-format short` build: every `error` line.
pub fn first_errors(output: &str) -> String {
    let errors: Vec<&str> = output
        .lines()
        .filter(|l| l.contains(": error") || l.starts_with("error"))
        .filter(|l| !l.starts_with("error: could not compile") && !l.starts_with("error: aborting"))
        .take(10)
        .collect();
    if errors.is_empty() { last_lines(output, 12) } else { errors.join("\n") }
}

fn last_lines(text: &str, n: usize) -> String {
    let lines: Vec<&str> = text.lines().collect();
    lines[lines.len().saturating_sub(n)..].join("\n")
}

/// What to reread for `step`: its slides and the book's chapters that teach them (the manifest's
/// `lecture`), and the doc of `function` (the one the first failure
/// checks, or the one still to write) if the step's lesson has it, else the lesson.
fn reread(workspace: &Path, step: &Step, function: Option<&str>) -> String {
    let lesson = step.dir().join("src/lib.rs");
    let slides = match (&step.slides, step.lecture_chapters()) {
        (Some(s), Some(book)) => format!("slides {s} (the lecture: {book}), and "),
        (Some(s), None) => format!("slides {s}, and "),
        (None, Some(book)) => format!("the lecture ({book}), and "),
        (None, None) => String::new(),
    };
    let functions = lesson_functions(workspace, step);
    match function.filter(|f| functions.iter().any(|g| g == f)) {
        Some(f) => format!("{slides}the doc of `{f}` in {}", lesson.display()),
        None => format!("{slides}the lesson at the top of {} (its section \"Your part\")", lesson.display()),
    }
}

/// How long the file system must be quiet after a change before the step is checked again: an
/// editor's save (a write, a rename, a removal) is one change.
const SETTLE: Duration = Duration::from_millis(300);

/// Whether a file system event changes what a step's tests see: data written, a file created,
/// removed or renamed. Opening, reading and closing a file, and its times or permissions
/// changing, are not changes (the check itself reads every source).
pub fn is_change(kind: &notify::EventKind) -> bool {
    use notify::EventKind;
    use notify::event::ModifyKind;
    match kind {
        EventKind::Create(_) | EventKind::Remove(_) => true,
        EventKind::Modify(ModifyKind::Data(_) | ModifyKind::Name(_) | ModifyKind::Any) => true,
        EventKind::Modify(_) | EventKind::Access(_) | EventKind::Any | EventKind::Other => false,
    }
}

/// `--watch`: checks a step of `watched` (the steps asked for) again when a file under its
/// directory changes, and prints its row. Changes are collected until they settle, so a burst
/// is one check; those that come during a check make at most one more. Runs until the process
/// is stopped.
fn watch(runner: &Runner, watched: &[Step], reports: &mut Vec<StepReport>) -> Result<()> {
    use notify::{RecursiveMode, Watcher};
    let dir = runner.workspace.join("steps");
    let (tx, rx) = mpsc::channel::<Vec<u32>>();
    let steps_dir = dir.clone();
    let mut watcher = notify::recommended_watcher(move |event: notify::Result<notify::Event>| {
        if let Ok(event) = event
            && is_change(&event.kind)
        {
            let steps: Vec<u32> = event.paths.iter().filter_map(|p| step_of_path(&steps_dir, p)).collect();
            if !steps.is_empty() {
                let _ = tx.send(steps);
            }
        }
    })
    .map_err(|e| Error::failed(format!("cannot watch steps/: {e}")))?;
    watcher
        .watch(&dir, RecursiveMode::Recursive)
        .map_err(|e| Error::failed(format!("cannot watch {}: {e}", dir.display())))?;
    println!("\nwatching {} (Ctrl-C to stop)", dir.display());
    loop {
        let Ok(first) = rx.recv() else { return Ok(()) };
        let mut changed: BTreeSet<u32> = first.into_iter().collect();
        // let a burst of events (an editor's save) settle
        loop {
            match rx.recv_timeout(SETTLE) {
                Ok(more) => changed.extend(more),
                Err(mpsc::RecvTimeoutError::Timeout) => break,
                Err(mpsc::RecvTimeoutError::Disconnected) => return Ok(()),
            }
        }
        for step in watched.iter().filter(|s| changed.contains(&s.number)) {
            println!("\n{} changed: checking step {:02} again", step.dir().display(), step.number);
            let report = runner.check(step, std::io::stderr().is_terminal());
            print!("{}", row(&report));
            match reports.iter_mut().find(|r| r.step == step.number) {
                Some(slot) => *slot = report,
                None => reports.push(report),
            }
            let done = reports.iter().filter(|r| r.status.is_done()).count();
            println!("{done} of {} steps done.", reports.len());
        }
    }
}

/// The step whose directory holds `path` (under `steps_dir`), unless the change is in a build
/// directory or an editor's temporary file.
pub fn step_of_path(steps_dir: &Path, path: &Path) -> Option<u32> {
    let rest = path.strip_prefix(steps_dir).ok()?;
    let mut parts = rest.components().map(|c| c.as_os_str().to_string_lossy().into_owned());
    let step_dir = parts.next()?;
    let rest: Vec<String> = parts.collect();
    if rest.iter().any(|p| p == "target") {
        return None;
    }
    let file = rest.last()?;
    if file.starts_with('.') || file.ends_with('~') || file.ends_with(".swp") {
        return None;
    }
    step_dir.split_once('-')?.0.parse().ok()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_reread_names_the_chapters_of_the_lecture() {
        let manifest = "[[step]]\nnumber = 1\ndir = \"steps/01-a\"\npackage = \"p1\"\nslides = \"24-27\"\nlecture = [\"slides/src/hemisphere-sampling\", \"slides/src/cosine-weighting\"]\nkernels = [\"a\"]\nfunctions = []\ntests = []\n\n\
            [[step]]\nnumber = 2\ndir = \"steps/02-b\"\npackage = \"p2\"\nlecture = [\"slides/src/kajiya\"]\nkernels = [\"b\"]\nfunctions = []\ntests = []\n";
        let steps = Course::parse(manifest).unwrap().steps;
        let nowhere = Path::new("/nonexistent");
        assert_eq!(
            reread(nowhere, &steps[0], None),
            "slides 24-27 (the lecture: slides/src/hemisphere-sampling/ and slides/src/cosine-weighting/), and the lesson at the top of steps/01-a/src/lib.rs (its section \"Your part\")"
        );
        assert!(reread(nowhere, &steps[1], None).starts_with("the lecture (slides/src/kajiya/), and the lesson"));
    }

    const LOG: &str = "   Compiling step04 v0.1.0
    Finished `test` profile [optimized] target(s) in 1.2s
     Running unittests src/lib.rs (target/debug/deps/step04-abc)

running 1 test
test tests::inner ... ok

test result: ok. 1 passed; 0 failed; 0 ignored; 0 measured; 0 filtered out; finished in 0.00s

     Running tests/warps.rs (target/debug/deps/warps-def)

running 3 tests
test disc_is_uniform ... FAILED
test uniform_is_uniform ... ok
test cosine_is_cosine ... FAILED

failures:

---- cosine_is_cosine stdout ----

thread 'cosine_is_cosine' panicked at steps/04-h/tests/checks/warps.rs:40:9:
sample_cosine_hemisphere: expected the cosine density, got chi2 = 312
note: run with `RUST_BACKTRACE=1` environment variable to display a backtrace

---- disc_is_uniform stdout ----

thread 'disc_is_uniform' panicked at testkit/src/render.rs:66:36:
running the kernel: pixel (i=0, j=0): the kernel panicked at steps/04-h/src/lib.rs:7:5: not yet implemented: step 04: sample the disc
  z-map: /tmp/x/zmap.png


failures:
    cosine_is_cosine
    disc_is_uniform

test result: FAILED. 1 passed; 2 failed; 0 ignored; 0 measured; 0 filtered out; finished in 0.20s

   Doc-tests step04

running 0 tests
test slow_one has been running for over 60 seconds
";

    #[test]
    fn a_log_gives_the_passed_and_failed_tests_with_their_output() {
        let p = parse_tests(LOG);
        assert_eq!(p.passed, ["lib::tests::inner", "warps::uniform_is_uniform"]);
        let names: Vec<&str> = p.failed.iter().map(|(n, _)| n.as_str()).collect();
        assert_eq!(names, ["warps::cosine_is_cosine", "warps::disc_is_uniform"]);
        assert!(p.failed[0].1.contains("got chi2 = 312"));
        assert!(!p.failed[0].1.contains("not yet implemented"));
        assert_eq!(p.still_running, ["doc(step04)::slow_one"]);
        assert_eq!(images_in(&p.failed[1].1), ["z-map: /tmp/x/zmap.png"]);
    }

    #[test]
    fn a_failure_says_what_and_where_and_a_todo_its_function() {
        let p = parse_tests(LOG);
        assert_eq!(
            failure_message(&p.failed[0].1),
            "sample_cosine_hemisphere: expected the cosine density, got chi2 = 312\n(at steps/04-h/tests/checks/warps.rs:40:9)"
        );
        assert_eq!(todo_in(&p.failed[0].1, Path::new("/nowhere")), None);
        let dir = std::env::temp_dir().join(format!("trax-check-{}", std::process::id()));
        std::fs::create_dir_all(dir.join("steps/04-h/src")).unwrap();
        std::fs::write(dir.join("steps/04-h/src/lib.rs"), "//! Step 04: x (slides 24-27).\n\npub fn sample_disc() {\n    let _ = ();\n\n\n    todo!(\"step 04: sample the disc\")\n}\n")
            .unwrap();
        let todo = todo_in(&p.failed[1].1, &dir).unwrap();
        assert_eq!(
            todo,
            Todo {
                function: Some("sample_disc".into()),
                file: "steps/04-h/src/lib.rs".into(),
                line: 7,
                task: "step 04: sample the disc".into()
            }
        );
        assert_eq!(
            describe_todo(&todo),
            "`sample_disc` in steps/04-h/src/lib.rs:7 is still todo!() (step 04: sample the disc)"
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_change_belongs_to_the_step_whose_directory_holds_it() {
        let steps = Path::new("/w/steps");
        assert_eq!(step_of_path(steps, Path::new("/w/steps/04-h/src/lib.rs")), Some(4));
        assert_eq!(step_of_path(steps, Path::new("/w/steps/04-h/src/.lib.rs.swp")), None);
        assert_eq!(step_of_path(steps, Path::new("/w/steps/04-h/target/debug/x")), None);
        assert_eq!(step_of_path(steps, Path::new("/w/src/main.rs")), None);
        assert_eq!(step_of_path(steps, Path::new("/w/steps/notes.txt")), None);
    }

    /// A workspace of two steps, each function still `todo!()`: step 01's `helper` (line 3) and
    /// `extra` (line 6, extra credit), step 02's `split` (3), `halve` (6) and `bonus` (9, extra
    /// credit). Step 02's test files are `split` (the helper's, lower level) then `halve`, the
    /// reverse of the alphabetical order cargo runs them in.
    struct Course2 {
        root: PathBuf,
        steps: Vec<Step>,
    }

    impl Drop for Course2 {
        fn drop(&mut self) {
            let _ = std::fs::remove_dir_all(&self.root);
        }
    }

    fn course2(name: &str) -> Course2 {
        let root = std::env::temp_dir().join(format!("trax-check-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&root);
        for dir in ["steps/01-a/src", "steps/02-b/src"] {
            std::fs::create_dir_all(root.join(dir)).unwrap();
        }
        std::fs::write(
            root.join("steps/01-a/src/lib.rs"),
            "//! Step 01: a (slides 1).\npub fn helper(x: u32) -> u32 {\n    todo!(\"step 01: help\")\n}\npub fn extra(x: u32) -> u32 {\n    todo!(\"step 01: extra\")\n}\n",
        )
        .unwrap();
        std::fs::write(
            root.join("steps/02-b/src/lib.rs"),
            "//! Step 02: b (slides 2).\npub fn split(x: u32) -> u32 {\n    todo!(\"step 02: split\")\n}\npub fn halve(x: u32) -> u32 {\n    todo!(\"step 02: halve\")\n}\npub fn bonus() {\n    todo!(\"step 02: bonus\")\n}\n",
        )
        .unwrap();
        let manifest = "[[step]]\nnumber = 1\ndir = \"steps/01-a\"\npackage = \"p1\"\nslides = \"1\"\nkernels = [\"a\"]\nfunctions = [\"helper\", \"extra\"]\ntests = [\"helper\", \"extra\"]\nextra_credit = [\"extra\"]\n\n\
            [[step]]\nnumber = 2\ndir = \"steps/02-b\"\npackage = \"p2\"\nslides = \"2\"\nkernels = [\"b\"]\nfunctions = [\"split\", \"halve\", \"bonus\"]\ntests = [\"split\", \"halve\"]\nextra_credit = [\"bonus\"]\n";
        let steps = Course::parse(manifest).unwrap().steps;
        Course2 { root, steps }
    }

    const OK: &str = "ok";

    /// A `todo!()` hit at `file:line`.
    fn todo_at(file: &str, line: usize, task: &str) -> String {
        format!("{file}:{line}:5:\nnot yet implemented: {task}")
    }

    /// A libtest log of test files in the order given (cargo's, alphabetical), each test `OK` or
    /// failing with the panic given (`place:\nmessage`).
    fn log(files: &[(&str, &[(&str, &str)])]) -> String {
        let mut out = String::from("    Finished `test` profile [unoptimized] target(s) in 0.1s\n");
        for (file, tests) in files {
            let _ = write!(
                out,
                "     Running tests/{file}.rs (target/debug/deps/{file}-0123)\n\nrunning {} tests\n",
                tests.len()
            );
            for (name, outcome) in tests.iter() {
                let _ = writeln!(out, "test {name} ... {}", if *outcome == OK { "ok" } else { "FAILED" });
            }
            let failed: Vec<&(&str, &str)> = tests.iter().filter(|(_, o)| *o != OK).collect();
            if !failed.is_empty() {
                out.push_str("\nfailures:\n\n");
                for (name, panic) in &failed {
                    let _ = write!(
                        out,
                        "---- {name} stdout ----\n\nthread '{name}' panicked at {panic}\nnote: run with `RUST_BACKTRACE=1` environment variable to display a backtrace\n\n"
                    );
                }
                out.push_str("\nfailures:\n");
                for (name, _) in &failed {
                    let _ = writeln!(out, "    {name}");
                }
            }
            let _ =
                write!(out, "\ntest result: ok. {} passed; {} failed\n\n", tests.len() - failed.len(), failed.len());
        }
        out
    }

    fn judged(c: &Course2, step: u32, log: &str) -> StepReport {
        let run = Run { log, success: !log.contains("FAILED"), timed_out: false };
        judge(&c.steps[step as usize - 1], &c.steps, run, &c.root)
    }

    #[test]
    fn the_lowest_level_failure_comes_first_whatever_order_cargo_ran_the_files_in() {
        let c = course2("order");
        let wrong = |m: &str| format!("steps/02-b/tests/checks.rs:9:5:\n{m}");
        let log = log(&[
            (
                "halve",
                &[
                    ("halve_of_8_is_4", &wrong("halve(8): expected 4, got 2")),
                    ("halve_of_0_is_0", &wrong("expected 0")),
                ],
            ),
            ("split", &[("split_nine_in_three", &wrong("split(9, 3): expected 3")), ("split_zero", OK)]),
        ]);
        let r = judged(&c, 2, &log);
        assert_eq!(r.status, Status::Failing);
        assert_eq!((r.passed, r.failed), (1, 3));
        let first = r.failure.as_ref().unwrap();
        assert_eq!(first.test, "split::split_nine_in_three");
        assert_eq!(first.message, "split(9, 3): expected 3\n(at steps/02-b/tests/checks.rs:9:5)");
        assert_eq!(r.also_failing, ["halve::halve_of_0_is_0", "halve::halve_of_8_is_4"]);
        assert_eq!(r.reread, "slides 2, and the doc of `split` in steps/02-b/src/lib.rs");
        let table = row(&r);
        assert!(table.contains("1 of 4 tests pass; first failure: split::split_nine_in_three"), "{table}");
        assert!(table.contains("also failing: halve::halve_of_0_is_0\n"), "{table}");
        assert!(table.contains("also failing: halve::halve_of_8_is_4\n"), "{table}");
        assert!(!table.contains("todo"), "{table}");

        // a test not named after its function: the function its message names, else the lesson
        let lesson = lesson_functions(&c.root, &c.steps[1]);
        assert_eq!(lesson, ["bonus", "halve", "split"]);
        assert_eq!(checked_function("halve::halve_of_8_is_4", &lesson).as_deref(), Some("halve"));
        assert_eq!(checked_function("halve::halves", &lesson).as_deref(), Some("halve"), "the file's name");
        assert_eq!(checked_function("kernel::halves", &lesson), None);
        let log = self::log(&[(
            "kernel",
            &[("renders", &wrong("the kernel: split(4, 2) returned 7")), ("renders_again", &wrong("no"))],
        )]);
        let r = judged(&c, 2, &log);
        assert_eq!(r.failure.as_ref().unwrap().test, "kernel::renders");
        assert_eq!(r.reread, "slides 2, and the doc of `split` in steps/02-b/src/lib.rs");
        let r = judged(&c, 2, &log.replace("split(4, 2)", "it"));
        assert_eq!(
            r.reread,
            "slides 2, and the lesson at the top of steps/02-b/src/lib.rs (its section \"Your part\")"
        );
    }

    #[test]
    fn many_other_failures_are_counted() {
        let c = course2("many");
        let wrong = "steps/02-b/tests/checks.rs:9:5:\nwrong".to_string();
        let names: Vec<String> = (0..8).map(|k| format!("halve_{k}")).collect();
        let tests: Vec<(&str, &str)> = names.iter().map(|n| (n.as_str(), wrong.as_str())).collect();
        let r = judged(&c, 2, &log(&[("halve", &tests)]));
        assert_eq!(r.also_failing.len(), 7);
        let table = row(&r);
        assert!(table.contains("first failure: halve::halve_0") && table.contains("and 7 other tests fail"), "{table}");
        assert!(!table.contains("also failing"), "{table}");
    }

    #[test]
    fn a_step_held_up_by_an_earlier_steps_todo_is_blocked_by_it() {
        let c = course2("blocked");
        let log = log(&[
            ("halve", &[("halve_of_8_is_4", &todo_at("steps/02-b/src/lib.rs", 6, "step 02: halve"))]),
            ("split", &[("split_nine", &todo_at("steps/01-a/src/lib.rs", 3, "step 01: help")), ("split_zero", OK)]),
        ]);
        let r = judged(&c, 2, &log);
        assert_eq!((r.status, r.blocked_by), (Status::Blocked, Some(1)));
        assert_eq!(r.todo.as_ref().and_then(|t| t.function.as_deref()), Some("helper"));
        assert_eq!(r.reread, "slides 1, and the doc of `helper` in steps/01-a/src/lib.rs");
        let table = row(&r);
        assert!(
            table.starts_with("02  b                     blocked by step 01  1 of 3 tests pass; `helper` in steps/01-a/src/lib.rs:3 is still todo!() (step 01: help)\n"),
            "{table}"
        );
        let json = serde_json::to_value(&r).unwrap();
        assert_eq!((json["status"].as_str(), json["blocked_by"].as_u64()), (Some("blocked"), Some(1)));
        // a failure of its own comes first
        let r = judged(&c, 2, &log.replace("not yet implemented: step 02: halve", "wrong"));
        assert_eq!((r.status, r.blocked_by), (Status::Failing, None));
    }

    #[test]
    fn a_step_whose_own_functions_are_partly_written_is_in_progress() {
        let c = course2("progress");
        let halve = todo_at("steps/02-b/src/lib.rs", 6, "step 02: halve");
        let log = log(&[
            ("halve", &[("halve_of_8_is_4", &halve), ("halve_of_0_is_0", &halve)]),
            ("split", &[("split_nine", OK), ("split_zero", OK)]),
        ]);
        let r = judged(&c, 2, &log);
        assert_eq!(r.status, Status::InProgress);
        assert_eq!(serde_json::to_value(r.status).unwrap(), "in_progress");
        assert_eq!(r.todo.as_ref().and_then(|t| t.function.as_deref()), Some("halve"));
        let table = row(&r);
        assert!(
            table.contains("in progress       2 of 4 tests pass; next: `halve` in steps/02-b/src/lib.rs:6 is still todo!() (step 02: halve)"),
            "{table}"
        );
        assert!(table.contains("reread: slides 2, and the doc of `halve` in steps/02-b/src/lib.rs"), "{table}");

        // the manifest says which functions are the student's: tests of others (of provided
        // code) pass from the start and show no progress
        let mut c = c;
        c.steps[1].functions = vec!["halve".into(), "bonus".into()];
        assert_eq!(judged(&c, 2, &log).status, Status::NotStarted);
        c.steps[1].functions = vec!["split".into(), "halve".into(), "bonus".into()];
        assert_eq!(judged(&c, 2, &log).status, Status::InProgress);
    }

    #[test]
    fn a_step_with_no_function_written_is_not_started() {
        let c = course2("fresh");
        let log = log(&[
            ("halve", &[("halve_of_8_is_4", &todo_at("steps/02-b/src/lib.rs", 6, "step 02: halve"))]),
            ("split", &[("split_nine", &todo_at("steps/02-b/src/lib.rs", 3, "step 02: split"))]),
        ]);
        let r = judged(&c, 2, &log);
        assert_eq!(r.status, Status::NotStarted);
        assert_eq!(serde_json::to_value(r.status).unwrap(), "not_started");
        assert_eq!(r.todo.as_ref().and_then(|t| t.function.as_deref()), Some("split"), "the first in source order");
        assert!(
            row(&r).contains("not started       `split` in steps/02-b/src/lib.rs:3 is still todo!()"),
            "{}",
            row(&r)
        );
        // a step with no earlier step: its own todo!()s
        let r = judged(
            &c,
            1,
            &self::log(&[("helper", &[("helper_helps", &todo_at("steps/01-a/src/lib.rs", 3, "step 01: help"))])]),
        );
        assert_eq!((r.status, r.blocked_by), (Status::NotStarted, None));
    }

    #[test]
    fn a_step_left_with_its_extra_credit_alone_is_done() {
        let c = course2("extra");
        let log = log(&[
            (
                "halve",
                &[("halve_of_8_is_4", OK), ("bonus_works", &todo_at("steps/02-b/src/lib.rs", 9, "step 02: bonus"))],
            ),
            ("split", &[("split_nine", OK), ("split_extra", &todo_at("steps/01-a/src/lib.rs", 6, "step 01: extra"))]),
        ]);
        let r = judged(&c, 2, &log);
        assert_eq!(r.status, Status::DoneExtraCreditLeft);
        assert!(r.status.is_done() && Status::Done.is_done() && !Status::InProgress.is_done());
        assert_eq!(serde_json::to_value(r.status).unwrap(), "done_extra_credit_left");
        assert_eq!(r.todo.as_ref().and_then(|t| t.function.as_deref()), Some("bonus"), "the step's own first");
        let table = row(&r);
        assert!(
            table.contains(
                "done (extra credit left)  2 of 4 tests pass; extra credit left: `bonus` in steps/02-b/src/lib.rs:9"
            ),
            "{table}"
        );
        // with another of its functions still todo!(), it is not done
        let log = self::log(&[
            ("halve", &[("halve_of_8_is_4", &todo_at("steps/02-b/src/lib.rs", 6, "step 02: halve"))]),
            ("split", &[("split_nine", OK), ("split_extra", &todo_at("steps/02-b/src/lib.rs", 9, "step 02: bonus"))]),
        ]);
        let r = judged(&c, 2, &log);
        assert_eq!(r.status, Status::InProgress);
        assert_eq!(r.todo.as_ref().and_then(|t| t.function.as_deref()), Some("halve"));
    }

    #[test]
    fn a_step_that_does_not_compile_because_an_earlier_one_does_not_is_blocked() {
        let c = course2("build");
        let output = "steps/01-a/src/lib.rs:3:5: error[E0308]: mismatched types\nerror: could not compile `p1` (lib) due to 1 previous error\n";
        let r = judge_build(&c.steps[1], &c.steps, output, &c.root);
        assert_eq!((r.status, r.blocked_by), (Status::Blocked, Some(1)));
        assert_eq!(r.compile_errors.as_deref(), Some("steps/01-a/src/lib.rs:3:5: error[E0308]: mismatched types"));
        let table = row(&r);
        assert!(
            table.starts_with("02  b                     blocked by step 01 (does not compile)  its first errors:\n"),
            "{table}"
        );
        assert!(table.contains("reread: slides 1, and the lesson at the top of steps/01-a/src/lib.rs"), "{table}");
        let r = judge_build(&c.steps[1], &c.steps, &output.replace("`p1`", "`p2`"), &c.root);
        assert_eq!((r.status, r.blocked_by), (Status::DoesNotCompile, None));
        let r = judge_build(&c.steps[0], &c.steps, output, &c.root);
        assert_eq!((r.status, r.blocked_by), (Status::DoesNotCompile, None));
    }

    #[test]
    fn only_writes_creations_removals_and_renames_are_changes() {
        use notify::EventKind;
        use notify::event::{
            AccessKind, AccessMode, CreateKind, DataChange, MetadataKind, ModifyKind, RemoveKind, RenameMode,
        };
        assert!(is_change(&EventKind::Create(CreateKind::File)));
        assert!(is_change(&EventKind::Remove(RemoveKind::File)));
        assert!(is_change(&EventKind::Modify(ModifyKind::Data(DataChange::Content))));
        assert!(is_change(&EventKind::Modify(ModifyKind::Name(RenameMode::Both))));
        assert!(is_change(&EventKind::Modify(ModifyKind::Any)));
        assert!(!is_change(&EventKind::Access(AccessKind::Open(AccessMode::Any))));
        assert!(!is_change(&EventKind::Access(AccessKind::Read)));
        assert!(!is_change(&EventKind::Access(AccessKind::Close(AccessMode::Write))));
        assert!(!is_change(&EventKind::Modify(ModifyKind::Metadata(MetadataKind::AccessTime))));
        assert!(!is_change(&EventKind::Other));
    }
}
