//! `trax check [STEP]`: the student's loop. Runs each step's public tests, each step in a
//! process of its own with a time limit, and says where the student stands, in lecture order:
//! done, failing (the first failing test and what it said), not started (the first function
//! still `todo!()`), timed out, or not compiling (the compiler's first errors). Each row names
//! the slides and the part of the lesson to reread, and the z-map of an image check that failed.
//!
//! The tests are run with `cargo test -p STEP --locked --no-fail-fast`, built first with
//! `--no-run` (no time limit: the first build of a workspace takes minutes), then run with the
//! limit; libtest's plain output is read back (`test NAME ... ok`, the `---- NAME stdout ----`
//! sections of the failures).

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
use super::workspace::{given_or_current, step_of};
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
    /// After checking, watch steps/ and check again the step whose files change (Ctrl-C stops)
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
    /// Every test that fails hits a `todo!()`.
    NotStarted,
    /// A test fails on something other than a `todo!()`.
    Failing,
    /// The tests ran past the time limit and were stopped.
    TimedOut,
    /// The step (or a step it builds on) does not compile.
    DoesNotCompile,
}

impl Status {
    pub fn as_str(self) -> &'static str {
        match self {
            Status::Done => "done",
            Status::NotStarted => "not started",
            Status::Failing => "failing",
            Status::TimedOut => "timed out",
            Status::DoesNotCompile => "does not compile",
        }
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
    /// `binary::test`: the test file's name (named after the function it tests) and the test.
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
    pub passed: usize,
    pub failed: usize,
    /// The first function hit that is still `todo!()` (in source order).
    pub todo: Option<Todo>,
    /// The first test that failed on something else (in the order cargo ran them).
    pub failure: Option<Failure>,
    /// The compiler's first errors.
    pub compile_errors: Option<String>,
    /// Tests still running when the time limit stopped them (as far as libtest said).
    pub still_running: Vec<String>,
    /// PNGs an image check wrote on failure: the z-map, the student's render, the reference.
    pub images: Vec<String>,
    /// What to reread.
    pub reread: String,
    pub seconds: f64,
}

/// The whole check, for `--json`.
#[derive(Clone, Debug, Serialize)]
pub struct Report {
    pub workspace: String,
    pub steps: Vec<StepReport>,
    pub done: usize,
    pub checked: usize,
}

/// `trax check`: checks the steps asked for, printing each row as it comes (or the JSON at the
/// end), then watches if asked. Returns whether every step checked is done (the exit status is
/// 0 only then).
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
    let runner = Runner { workspace: workspace.clone(), timeout: Duration::from_secs(args.timeout.max(1)) };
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
    let done = reports.iter().filter(|r| r.status == Status::Done).count();
    if args.json {
        let report =
            Report { workspace: workspace.display().to_string(), done, checked: reports.len(), steps: reports.clone() };
        println!("{}", serde_json::to_string_pretty(&report).map_err(|e| Error::failed(e.to_string()))?);
    } else {
        println!("\n{done} of {} step{} done.", reports.len(), if reports.len() == 1 { "" } else { "s" });
    }
    if args.watch {
        watch(&runner, &all, &mut reports)?;
    }
    Ok(done == reports.len())
}

/// A step's row of the table: the status and its detail, then what to reread.
pub fn row(r: &StepReport) -> String {
    const INDENT: &str = "                                            ";
    let mut out = format!("{:02}  {:<20}  {:<16}  ", r.step, r.name, r.status.as_str());
    let tests = format!("{} of {} tests pass", r.passed, r.passed + r.failed);
    match r.status {
        Status::Done => writeln!(out, "{tests}").unwrap(),
        Status::NotStarted => {
            let todo = r.todo.as_ref().map_or_else(|| "a function is still todo!()".to_string(), describe_todo);
            let todo = match r.todo.as_ref().and_then(|t| step_of(Path::new(&t.file))).filter(|&n| n != r.step) {
                Some(n) => format!("needs step {n:02} first: {todo}"),
                None => todo,
            };
            writeln!(out, "{todo}").unwrap();
            if r.passed > 0 {
                writeln!(out, "{INDENT}{tests}").unwrap();
            }
        }
        Status::Failing => {
            if let Some(f) = &r.failure {
                writeln!(out, "{tests}; first failure: {}", f.test).unwrap();
                for line in f.message.lines().take(8) {
                    writeln!(out, "{INDENT}  {line}").unwrap();
                }
            } else {
                writeln!(out, "{tests}").unwrap();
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
        format!("{site} is still todo!() ({})", todo.task)
    }
}

/// Runs a step's tests.
pub struct Runner {
    pub workspace: PathBuf,
    pub timeout: Duration,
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
        let mut report = StepReport {
            step: step.number,
            name: step.name.clone(),
            package: step.package.clone(),
            status: Status::Done,
            passed: 0,
            failed: 0,
            todo: None,
            failure: None,
            compile_errors: None,
            still_running: Vec::new(),
            images: Vec::new(),
            reread: String::new(),
            seconds: 0.0,
        };
        if progress {
            eprint!("building step {:02} ...\r", step.number);
        }
        let mut build = self.cargo();
        build.args(["test", "-p", &step.package, "--locked", "--no-run", "--message-format", "short"]);
        let built = process::run(build, Limits::default());
        if !built.success() {
            report.status = Status::DoesNotCompile;
            report.compile_errors = Some(first_errors(&built.output));
            report.reread = reread(&self.workspace, step, None);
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
        let parsed = parse_tests(&ran.output);
        report.passed = parsed.passed.len();
        report.failed = parsed.failed.len();
        let mut todos: Vec<Todo> = Vec::new();
        let mut failures: Vec<Failure> = Vec::new();
        for (test, output) in &parsed.failed {
            report.images.extend(images_in(output));
            match todo_in(output, &self.workspace) {
                Some(todo) => todos.push(todo),
                None => failures.push(Failure { test: test.clone(), message: failure_message(output) }),
            }
        }
        // the z-map first, then the pair it compares
        let rank = |l: &String| ["z-map: ", "student: ", "reference: "].iter().position(|p| l.starts_with(p));
        report.images.sort_by(|a, b| (rank(a), a).cmp(&(rank(b), b)));
        report.images.dedup();
        // the step's own functions first, in source order, then those of the steps it builds on
        let own = |t: &Todo| step_of(Path::new(&t.file)) == Some(step.number);
        todos.sort_by(|a, b| (!own(a), &a.file, a.line).cmp(&(!own(b), &b.file, b.line)));
        report.todo = todos.into_iter().next();
        report.failure = failures.into_iter().next();
        report.status = if timed_out {
            report.still_running = parsed.still_running;
            Status::TimedOut
        } else if report.failure.is_some() {
            Status::Failing
        } else if report.todo.is_some() {
            Status::NotStarted
        } else if ran.success() && report.passed > 0 {
            Status::Done
        } else {
            // cargo failed without a failing test: a test binary that died (an abort, a stack
            // overflow) before its summary
            report.failure = Some(Failure { test: "(a test binary)".into(), message: last_lines(&ran.output, 8) });
            Status::Failing
        };
        let function = report
            .todo
            .as_ref()
            .and_then(|t| t.function.clone())
            .or_else(|| report.failure.as_ref().and_then(|f| f.test.split("::").next().map(str::to_string)));
        report.reread = reread(&self.workspace, step, function.as_deref());
        report.seconds = started.elapsed().as_secs_f64();
        report
    }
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

/// What to reread for `step`: its slides, and the doc of `function` (the one still to write, or
/// the one the failing test is named after) if the step's lesson has it, else the lesson.
fn reread(workspace: &Path, step: &Step, function: Option<&str>) -> String {
    let lesson = step.dir().join("src/lib.rs");
    let slides = step.slides.as_ref().map_or_else(String::new, |s| format!("slides {s}, and "));
    let has = |f: &str| {
        std::fs::read_to_string(workspace.join(&lesson)).is_ok_and(|source| source.contains(&format!("fn {f}(")))
    };
    match function.filter(|f| has(f)) {
        Some(f) => format!("{slides}the doc of `{f}` in {}", lesson.display()),
        None => format!("{slides}the lesson at the top of {} (its section \"Your part\")", lesson.display()),
    }
}

/// `--watch`: checks a step again whenever a file under its directory changes, and prints its
/// row. Runs until the process is stopped.
fn watch(runner: &Runner, steps: &[Step], reports: &mut Vec<StepReport>) -> Result<()> {
    use notify::{RecursiveMode, Watcher};
    let (tx, rx) = mpsc::channel();
    let mut watcher = notify::recommended_watcher(move |event: notify::Result<notify::Event>| {
        if let Ok(event) = event {
            let _ = tx.send(event.paths);
        }
    })
    .map_err(|e| Error::failed(format!("cannot watch steps/: {e}")))?;
    let dir = runner.workspace.join("steps");
    watcher
        .watch(&dir, RecursiveMode::Recursive)
        .map_err(|e| Error::failed(format!("cannot watch {}: {e}", dir.display())))?;
    println!("\nwatching {} (Ctrl-C to stop)", dir.display());
    loop {
        let Ok(first) = rx.recv() else { return Ok(()) };
        let mut paths = first;
        // let a burst of events (an editor's save) settle
        while let Ok(more) = rx.recv_timeout(Duration::from_millis(300)) {
            paths.extend(more);
        }
        let mut changed: Vec<&Step> =
            steps.iter().filter(|s| paths.iter().any(|p| step_of_path(&dir, p) == Some(s.number))).collect();
        changed.dedup();
        for step in changed {
            println!("\n{} changed: checking step {:02} again", step.dir().display(), step.number);
            let report = runner.check(step, std::io::stderr().is_terminal());
            print!("{}", row(&report));
            match reports.iter_mut().find(|r| r.step == step.number) {
                Some(slot) => *slot = report,
                None => reports.push(report),
            }
            let done = reports.iter().filter(|r| r.status == Status::Done).count();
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
}
