//! `trax grade SUBMISSION --out DIR`: grades what a student made from the release, one step at
//! a time, with the public tests and the hidden grading tests, for Gradescope.
//!
//! - Only `steps/*/src/**` comes from the submission ([`submission`]); the tests, trax-sim,
//!   the scenes, the references, the manifests and `Cargo.lock` are the instructor's
//!   ([`tree`]).
//! - Step N is built with the student's step N and the reference solutions of every other
//!   step, so a mistake in step 03 costs points in step 03 only. A second, *integrated* run has
//!   every step the student's own; the rubric says whether it is the score or a report beside
//!   it ([`rubric::Integrated`]).
//! - Every test file is a group, graded in a process of its own ([`sandbox`]) with limits on
//!   wall time, memory and output: an endless loop, a crash or a flood of printing costs that
//!   group only, and says so. A step that does not compile scores 0, with the compiler's first
//!   errors; the other steps are still graded.
//! - The build runs outside the sandbox: it compiles the student's code but runs none of it (a
//!   submission brings only sources below `src/`: no manifest, build script, proc-macro or
//!   dependency), and sources that read files at compile time are refused first ([`scan`]).
//! - Verdicts come from a channel the student's code cannot write ([`verdict`]), never from what
//!   the test process prints or how it exits.
//! - The tests are seeded, so the same submission gets the same score every time and at any
//!   thread count.
//!
//! Out: `DIR/results.json` in Gradescope's autograder format ([`results`]), `DIR/report.html`
//! for people ([`report`]), `DIR/logs/` with every group's output, and `DIR/images/` with the
//! pictures of the image checks that failed. `--batch` grades a folder of submissions
//! ([`batch`]); `--gradescope-package` writes Gradescope's autograder bundle ([`package`]).

pub mod batch;
#[cfg(test)]
mod harness;
pub mod package;
pub mod report;
pub mod results;
pub mod rubric;
pub mod sandbox;
pub mod scan;
pub mod submission;
pub mod tree;
pub mod verdict;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

use crate::course::check::{self, Step};
use crate::course::process::{self, Limits};
use crate::course::workspace::given_or_current;
use crate::error::{Error, Result};
use rubric::{CourseTests, Group, Rubric};
use sandbox::Sandbox;
use submission::Submission;
use tree::Instructor;

/// `trax grade`'s flags.
#[derive(clap::Args, Debug, Clone)]
pub struct GradeArgs {
    /// The submission: a folder laid out like the release, or a .zip of one (a git checkout is
    /// a folder). Only steps/*/src/** is taken from it
    #[arg(required_unless_present_any = ["gradescope_package", "check_sandbox"])]
    pub submission: Option<PathBuf>,
    /// Write results.json (Gradescope's format), report.html, logs/ and images/ here
    #[arg(long, value_name = "DIR", required_unless_present_any = ["gradescope_package", "check_sandbox"])]
    pub out: Option<PathBuf>,
    /// Instead of grading, write Gradescope's autograder bundle (setup.sh, run_autograder and the
    /// course) to this zip file
    #[arg(long, value_name = "ZIP", conflicts_with_all = ["submission", "out", "batch"])]
    pub gradescope_package: Option<PathBuf>,
    /// The rubric (TOML): points and visibility of each test file [default: grading/rubric.toml
    /// of the course]
    #[arg(long, value_name = "FILE")]
    pub rubric: Option<PathBuf>,
    /// The course workspace, with the reference solutions and the hidden tests (default: the one
    /// the current directory is in)
    #[arg(long, value_name = "DIR")]
    pub workspace: Option<PathBuf>,
    /// Seconds a test file may run before it is stopped
    #[arg(long, value_name = "SECONDS", default_value_t = 300)]
    pub timeout: u64,
    /// Memory a test file's processes may hold together (resident), in MiB; past it they are
    /// stopped
    #[arg(long, value_name = "MIB", default_value_t = 2048)]
    pub memory: u64,
    /// Processes and threads a test file may have at once
    #[arg(long, value_name = "N", default_value_t = 64)]
    pub processes: u32,
    /// Size of a test file's scratch folder, in MiB: a tmpfs in memory, also its /tmp, and the
    /// only place it may write
    #[arg(long, value_name = "MIB", default_value_t = 256)]
    pub scratch: u64,
    /// Bytes of output a test file may print before it is stopped
    #[arg(long, value_name = "BYTES", default_value_t = 4 << 20)]
    pub max_output: usize,
    /// Instead of grading, check that the sandbox works on this machine (a contained process is
    /// not root and holds no capability): say which sandbox it is, or fail saying why
    #[arg(long, conflicts_with_all = ["submission", "out", "batch", "gradescope_package", "unsandboxed"])]
    pub check_sandbox: bool,
    /// Run the student's code without a sandbox, with the grader's rights (without this, grading
    /// refuses to start where bubblewrap does not work)
    #[arg(long)]
    pub unsandboxed: bool,
    /// Leave out the integrated run (every step the student's own)
    #[arg(long)]
    pub no_integrated: bool,
    /// Where the grading trees live [default: grade/ in the cargo target directory, where the
    /// builds go]
    #[arg(long, value_name = "DIR")]
    pub work_dir: Option<PathBuf>,
    /// SUBMISSION is a folder of submissions (sub-folders or .zip files, one a student): grade
    /// each into DIR/NAME/ and write DIR/grades.csv
    #[arg(long)]
    pub batch: bool,
    /// With --batch: grade this many submissions at once
    #[arg(long, value_name = "N", default_value_t = 1, requires = "batch")]
    pub jobs: usize,
}

/// How one test came out.
#[derive(Clone, Debug, PartialEq)]
pub struct TestResult {
    /// `step 04: warps: cosine pdf integrates to one`.
    pub name: String,
    pub passed: bool,
    pub score: f64,
    pub max_score: f64,
    pub output: String,
}

/// A test file's results.
#[derive(Clone, Debug)]
pub struct GroupResult {
    pub group: Group,
    pub tests: Vec<TestResult>,
    /// What went wrong with the file as a whole: not built, timed out, crashed, printed too much.
    pub problem: Option<String>,
    /// PNGs of failed image checks, copied under `DIR/images/`.
    pub images: Vec<PathBuf>,
    pub seconds: f64,
}

impl GroupResult {
    pub fn score(&self) -> f64 {
        self.tests.iter().map(|t| t.score).sum()
    }
}

/// A step's results in one run.
#[derive(Clone, Debug)]
pub struct StepResult {
    pub number: u32,
    pub name: String,
    pub groups: Vec<GroupResult>,
    /// Why nothing ran: not submitted, does not compile.
    pub problem: Option<String>,
    pub build_seconds: f64,
    pub test_seconds: f64,
}

impl StepResult {
    pub fn score(&self) -> f64 {
        self.groups.iter().map(GroupResult::score).sum()
    }
    pub fn max_score(&self) -> f64 {
        self.groups.iter().map(|g| g.group.points).sum()
    }
}

/// A graded submission.
#[derive(Clone, Debug)]
pub struct Graded {
    pub submission: PathBuf,
    pub rubric: Rubric,
    /// Step by step, each with the reference solutions of the other steps.
    pub per_step: Vec<StepResult>,
    /// Every step the student's own; `None` with `--no-integrated`.
    pub integrated: Option<Vec<StepResult>>,
    pub ignored: Vec<String>,
    /// Files of the submission not taken for their name or kind, with why ([`submission`]).
    pub refused: Vec<(String, String)>,
    pub sandbox: String,
    pub seconds: f64,
}

impl Graded {
    /// The score, as the rubric counts it.
    pub fn score(&self) -> f64 {
        match (&self.rubric.integrated, &self.integrated) {
            (rubric::Integrated::Score, Some(run)) => run.iter().map(StepResult::score).sum(),
            _ => self.per_step.iter().map(StepResult::score).sum(),
        }
    }
}

/// `trax grade`: grades the submission (or, with `--batch`, every submission of the folder),
/// writes `DIR`, and returns the summary to print.
pub fn run(args: &GradeArgs) -> Result<String> {
    let started = Instant::now();
    if let Some(zip) = &args.gradescope_package {
        return package::write(&workspace(args)?, zip);
    }
    if args.check_sandbox {
        let (_, note) = Sandbox::detect(false)?;
        return Ok(format!("{note}\n"));
    }
    let (submission, out) = submission_and_out(args)?;
    let setup = Setup::new(args)?;
    if args.batch {
        let rows = batch::grade_all(&setup, submission, out, args.jobs)?;
        return Ok(batch::summary(&rows, out, started.elapsed().as_secs_f64()));
    }
    let graded = setup.grade(submission, out, &setup.work.join("tree"), TREE_PREFIX)?;
    results::write_all(&graded, out)?;
    Ok(results::summary(&graded, out))
}

/// Grades `args.submission` into `args.out` (without writing the results).
pub fn grade(args: &GradeArgs) -> Result<Graded> {
    let (submission, out) = submission_and_out(args)?;
    let setup = Setup::new(args)?;
    setup.grade(submission, out, &setup.work.join("tree"), TREE_PREFIX)
}

fn submission_and_out(args: &GradeArgs) -> Result<(&Path, &Path)> {
    match (&args.submission, &args.out) {
        (Some(s), Some(o)) => Ok((s, o)),
        _ => Err(Error::usage("trax grade needs a SUBMISSION and --out DIR (or --gradescope-package ZIP)")),
    }
}

/// The course workspace: `--workspace`, or the one the current directory is in.
fn workspace(args: &GradeArgs) -> Result<PathBuf> {
    given_or_current(args.workspace.as_deref())
}

/// The folder of a grading tree that holds the course (`course-2`, ... for the other jobs of a
/// batch).
pub const TREE_PREFIX: &str = "course";

/// What every submission of a grading run shares: the course, its rubric, the sandbox, the
/// limits, where the builds go.
pub struct Setup {
    pub workspace: PathBuf,
    pub rubric: Rubric,
    pub instructor: Instructor,
    pub steps: Vec<Step>,
    pub sandbox: Sandbox,
    pub sandbox_note: String,
    /// Cargo's target directory.
    pub target: PathBuf,
    /// Where the grading trees live.
    pub work: PathBuf,
    pub limits: Limits,
    pub processes: u32,
    pub scratch: u64,
    pub integrated: bool,
}

impl Setup {
    /// Reads the course and the rubric, and finds the sandbox.
    pub fn new(args: &GradeArgs) -> Result<Setup> {
        let workspace = workspace(args)?;
        let course = CourseTests::read(&workspace)?;
        let rubric_path = args.rubric.clone().unwrap_or_else(|| rubric::default_path(&workspace));
        let rubric = rubric::read(&rubric_path, &course)?;
        let instructor = Instructor::read(&workspace)?;
        let steps = check::steps(&workspace)?;
        let (sandbox, sandbox_note) = Sandbox::detect(args.unsandboxed)?;
        let target = std::env::var_os("CARGO_TARGET_DIR").map_or_else(|| workspace.join("target"), PathBuf::from);
        let work = args.work_dir.clone().unwrap_or_else(|| target.join("grade"));
        Ok(Setup {
            workspace,
            rubric,
            instructor,
            steps,
            sandbox,
            sandbox_note,
            target,
            work,
            limits: Limits {
                wall: Some(Duration::from_secs(args.timeout.max(1))),
                output: Some(args.max_output.max(1024)),
                memory: Some(args.memory.max(64) << 20),
            },
            processes: args.processes.max(8),
            scratch: args.scratch.max(1),
            integrated: !args.no_integrated,
        })
    }

    /// Grades the submission at `path` in the grading tree `tree` (its members under the folder
    /// `prefix`, one a grading job: see [`Instructor::tree_files`]), its logs and images into
    /// `out`.
    pub fn grade(&self, path: &Path, out: &Path, tree: &Path, prefix: &str) -> Result<Graded> {
        let started = Instant::now();
        let mut submission = Submission::read(path)?;
        // a step the course does not have is not taken (its files are listed as ignored)
        let known: Vec<&str> = self.steps.iter().map(|s| s.dir_name.as_str()).collect();
        let unknown: Vec<String> = submission.steps.keys().filter(|d| !known.contains(&d.as_str())).cloned().collect();
        for dir in unknown {
            if let Some(files) = submission.steps.remove(&dir) {
                submission.ignored.extend(files.keys().map(|f| format!("steps/{dir}/src/{}", submission::slash(f))));
            }
        }
        submission.ignored.sort();
        // a step whose sources use what a submission may not is neither compiled nor run
        let mut refused: BTreeMap<String, String> = BTreeMap::new();
        for (dir, files) in &submission.steps {
            let found = scan::step(dir, files);
            if !found.is_empty() {
                refused.insert(dir.clone(), scan::problem(&found));
            }
        }
        submission.steps.retain(|dir, _| !refused.contains_key(dir));
        let _lock = tree::TreeLock::take(tree)?;
        let job = prefix.rsplit_once('-').and_then(|(_, n)| n.parse::<u32>().ok()).map_or(0, |n| n.saturating_sub(1));
        let mut grader = Grader {
            prefix: prefix.to_string(),
            tree: tree.to_path_buf(),
            target: self.target.clone(),
            out: out.to_path_buf(),
            work: tree.with_file_name(format!(
                "{}.run",
                tree.file_name().map_or("tree".into(), |n| n.to_string_lossy().into_owned())
            )),
            sandbox: self.sandbox,
            limits: self.limits,
            processes: self.processes,
            scratch: self.scratch,
            job,
            tests: self.instructor.tests.clone(),
            students: Vec::new(),
            prebuilt: None,
        };
        std::fs::create_dir_all(out).map_err(|e| Error::failed(format!("{}: {e}", out.display())))?;
        let (rubric, instructor, steps) = (&self.rubric, &self.instructor, &self.steps);
        let mut per_step = Vec::new();
        for step in steps {
            let mine: BTreeMap<&str, &BTreeMap<PathBuf, Vec<u8>>> =
                submission.steps.get(&step.dir_name).map(|src| (step.dir_name.as_str(), src)).into_iter().collect();
            let files = instructor.tree_files(&mine, prefix)?;
            let submitted = !mine.is_empty();
            let blocked = refused.get(&step.dir_name).map(String::as_str);
            grader.students = mine.keys().map(|d| d.to_string()).collect();
            per_step.push(grader.step(step, rubric, &files, submitted, blocked, "")?);
        }
        let integrated = if self.integrated {
            let mine: BTreeMap<&str, &BTreeMap<PathBuf, Vec<u8>>> =
                submission.steps.iter().map(|(dir, src)| (dir.as_str(), src)).collect();
            let files = instructor.tree_files(&mine, prefix)?;
            grader.students = mine.keys().map(|d| d.to_string()).collect();
            // every step the student's: one build for them all
            tree::sync(&grader.tree, &files)?;
            let to_build: Vec<&Step> = steps
                .iter()
                .filter(|s| mine.contains_key(s.dir_name.as_str()) && !refused.contains_key(&s.dir_name))
                .collect();
            let started = Instant::now();
            // (with no step to build, `cargo test` without `-p` would build the whole workspace)
            let built = if to_build.is_empty() { BTreeMap::new() } else { grader.build(&to_build) };
            grader.prebuilt = Some((built, started.elapsed().as_secs_f64()));
            let mut run = Vec::new();
            for step in steps {
                let submitted = mine.contains_key(step.dir_name.as_str());
                let blocked = refused.get(&step.dir_name).map(String::as_str);
                run.push(grader.step(step, rubric, &files, submitted, blocked, "integrated-")?);
            }
            Some(run)
        } else {
            None
        };
        let _ = std::fs::remove_dir_all(&grader.work);
        Ok(Graded {
            submission: path.to_path_buf(),
            rubric: rubric.clone(),
            per_step,
            integrated,
            ignored: submission.ignored,
            refused: submission.refused,
            sandbox: self.sandbox_note.clone(),
            seconds: started.elapsed().as_secs_f64(),
        })
    }
}

/// Builds and runs one grading job's steps.
struct Grader {
    /// The folder of the tree that holds the workspace.
    prefix: String,
    /// The grading tree.
    tree: PathBuf,
    /// Cargo's target directory.
    target: PathBuf,
    out: PathBuf,
    /// Where the verdict channels and, unsandboxed, the scratch folders go: beside the tree,
    /// never inside `out`.
    work: PathBuf,
    sandbox: Sandbox,
    limits: Limits,
    processes: u32,
    scratch: u64,
    /// The grading job (its own uid in the sandbox).
    job: u32,
    /// Per step directory, per test target, its tests ([`Instructor::tests`]).
    tests: BTreeMap<String, BTreeMap<String, Vec<String>>>,
    /// The steps whose sources in the tree are the student's.
    students: Vec<String>,
    /// The builds of a run built at once (the integrated run), by step directory, and the
    /// seconds the build took.
    prebuilt: Option<(BTreeMap<String, Built>, f64)>,
}

/// A step's build: its test targets' executables by name, or what the compiler said.
type Built = std::result::Result<BTreeMap<String, PathBuf>, String>;

impl Grader {
    /// Grades `step` in a tree holding `files`; `prefix` tells the runs apart in `logs/`.
    fn step(
        &self,
        step: &Step,
        rubric: &Rubric,
        files: &BTreeMap<PathBuf, Vec<u8>>,
        submitted: bool,
        blocked: Option<&str>,
        prefix: &str,
    ) -> Result<StepResult> {
        let groups: Vec<&Group> = rubric.groups.iter().filter(|g| g.step == step.number).collect();
        let mut result = StepResult {
            number: step.number,
            name: step.name.clone(),
            groups: Vec::new(),
            problem: None,
            build_seconds: 0.0,
            test_seconds: 0.0,
        };
        let fail_all = |result: &mut StepResult, problem: String| {
            result.groups = groups.iter().map(|g| unrun(g, &problem)).collect();
            result.problem = Some(problem);
        };
        if let Some(problem) = blocked {
            fail_all(&mut result, problem.to_string());
            return Ok(result);
        }
        if !submitted {
            fail_all(&mut result, format!("not submitted: the submission has no steps/{}/src/", step.dir_name));
            return Ok(result);
        }
        let built = match self.prebuilt.as_ref().and_then(|(all, seconds)| Some((all.get(&step.dir_name)?, *seconds))) {
            Some((built, seconds)) => {
                result.build_seconds = seconds;
                built.clone()
            }
            None => {
                tree::sync(&self.tree, files)?;
                let started = Instant::now();
                let built = self.build(&[step]).remove(&step.dir_name).unwrap_or_else(|| Err("not built".into()));
                result.build_seconds = started.elapsed().as_secs_f64();
                built
            }
        };
        let executables = match built {
            Ok(executables) => executables,
            Err(errors) => {
                let errors = self.clean(&errors);
                // the compiler's errors below the line; what it builds on, on it
                let sep = if errors.starts_with("it builds on ") { " " } else { "\n" };
                fail_all(&mut result, format!("does not compile:{sep}{errors}"));
                return Ok(result);
            }
        };
        let started = Instant::now();
        // GROUPS_AT_ONCE test files at a time, each in a sandbox of its own, the results in
        // rubric order whatever order they finish in
        let next = std::sync::atomic::AtomicUsize::new(0);
        let done: Vec<std::sync::Mutex<Option<GroupResult>>> = groups.iter().map(|_| Default::default()).collect();
        std::thread::scope(|scope| {
            for slot in 0..GROUPS_AT_ONCE.min(groups.len() as u32) {
                let (next, done, groups, executables) = (&next, &done, &groups, &executables);
                scope.spawn(move || {
                    loop {
                        let k = next.fetch_add(1, std::sync::atomic::Ordering::SeqCst);
                        let Some(group) = groups.get(k) else { break };
                        let target =
                            if group.hidden_test { tree::grading_target(&group.file) } else { group.file.clone() };
                        let log = self.out.join("logs").join(format!("{prefix}step{:02}-{target}.txt", step.number));
                        let names = self.tests.get(&step.dir_name).and_then(|t| t.get(&target));
                        let result_of = match (executables.get(&target), names) {
                            (Some(exe), Some(names)) => self.run_group(step, group, exe, names, &log, prefix, slot),
                            _ => unrun(group, &format!("no test target {target} was built")),
                        };
                        *done[k].lock().unwrap_or_else(|e| e.into_inner()) = Some(result_of);
                    }
                });
            }
        });
        for (group, slot) in groups.iter().zip(done) {
            let result_of = slot.into_inner().unwrap_or_else(|e| e.into_inner());
            result.groups.push(result_of.unwrap_or_else(|| unrun(group, "the grader did not run it")));
        }
        result.test_seconds = started.elapsed().as_secs_f64();
        Ok(result)
    }

    /// `text` with the course's paths as the course names them: `steps/04-.../src/lib.rs`, not
    /// the tree's `course/steps/...` or its absolute path.
    fn clean(&self, text: &str) -> String {
        let mut text = text.replace(&format!("{}/{}/", self.tree.display(), self.prefix), "");
        for top in ["steps/", "trax-sim/", "testkit/", "src/", "tests/"] {
            text = text.replace(&format!("{}/{top}", self.prefix), top);
        }
        text
    }

    /// A compiler error as the student may see it: rendered, if every file it quotes is the
    /// student's own or public (the step's sources from the submission, the public tests,
    /// trax-sim, testkit, the toolchain's and the registry's crates); otherwise only where it is
    /// in the student's files, since its text would show a hidden grading test or a reference
    /// solution.
    fn shown_error(&self, message: &serde_json::Value) -> String {
        fn files(message: &serde_json::Value, into: &mut Vec<(String, u64, bool)>) {
            for span in message["spans"].as_array().into_iter().flatten() {
                if let Some(file) = span["file_name"].as_str() {
                    let line = span["line_start"].as_u64().unwrap_or(0);
                    into.push((file.to_string(), line, span["is_primary"].as_bool().unwrap_or(false)));
                }
                // a span from a macro's expansion quotes the macro's definition too
                if !span["expansion"].is_null() {
                    files(
                        &serde_json::json!({ "spans": [span["expansion"]["span"], span["expansion"]["def_site_span"]] }),
                        into,
                    );
                }
            }
            for child in message["children"].as_array().into_iter().flatten() {
                files(child, into);
            }
        }
        let mut quoted = Vec::new();
        files(message, &mut quoted);
        let text = message["message"].as_str().unwrap_or("an error");
        if quoted.iter().all(|(file, _, _)| self.is_public(file)) {
            return message["rendered"].as_str().unwrap_or(text).trim_end().to_string();
        }
        let mine: Vec<String> = quoted
            .iter()
            .filter(|(file, _, primary)| *primary && self.is_public(file) && !file.starts_with('/'))
            .map(|(file, line, _)| format!("{}:{line}", self.clean(&format!("{}/{file}", self.tree.display()))))
            .collect();
        let at = if mine.is_empty() {
            "in code the grader keeps hidden".to_string()
        } else {
            format!("at {}", mine.join(", "))
        };
        format!(
            "error {at}: the step does not compile with a hidden grading test or another step's reference (the \
             compiler's text is not shown: it quotes the grader's files); check that every public function keeps \
             the name and signature the release gave it"
        )
    }

    /// Whether a file the compiler names (relative to the tree, or absolute) may be shown to the
    /// student.
    fn is_public(&self, file: &str) -> bool {
        let path = Path::new(file);
        if path.is_absolute() {
            // the toolchain's library and the registry's crates; never the tree itself
            return !path.starts_with(&self.tree);
        }
        let Ok(rel) = path.strip_prefix(&self.prefix) else { return false };
        let parts: Vec<&str> = rel.components().filter_map(|c| c.as_os_str().to_str()).collect();
        match parts.as_slice() {
            ["trax-sim" | "testkit", ..] => true,
            ["steps", step, "src", ..] => self.students.iter().any(|s| s == step),
            ["steps", _, "tests", file, ..] => !file.starts_with("grading_"),
            _ => false,
        }
    }

    /// `cargo test -p PACKAGE... --no-run` in the tree, for `steps` at once (as far as it gets:
    /// a step that does not compile does not stop the others): per step directory, its test
    /// targets' executables by name, or the compiler's first errors.
    fn build(&self, steps: &[&Step]) -> BTreeMap<String, Built> {
        let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
        let mut cmd = Command::new(cargo);
        cmd.current_dir(&self.tree).arg("test");
        for step in steps {
            cmd.args(["-p", &step.package]);
        }
        cmd.args(["--no-run", "--no-fail-fast", "--locked", "--offline", "--message-format", "json"])
            .env("CARGO_TARGET_DIR", &self.target)
            .env("CARGO_TERM_COLOR", "never");
        let ran =
            process::run(cmd, Limits { wall: Some(Duration::from_secs(1800)), output: Some(256 << 20), memory: None });
        // the step a message is about, by its manifest's folder
        let step_of = |message: &serde_json::Value| {
            let manifest = Path::new(message["manifest_path"].as_str().unwrap_or(""));
            let dir = manifest.parent().and_then(Path::file_name).and_then(|n| n.to_str()).unwrap_or("");
            steps.iter().find(|s| s.dir_name == dir).map(|s| s.dir_name.clone())
        };
        let mut executables: BTreeMap<String, BTreeMap<String, PathBuf>> = BTreeMap::new();
        let mut errors: BTreeMap<String, Vec<String>> = BTreeMap::new();
        for line in ran.output.lines() {
            let Ok(message) = serde_json::from_str::<serde_json::Value>(line) else { continue };
            let Some(dir) = step_of(&message) else { continue };
            match message["reason"].as_str() {
                Some("compiler-artifact") => {
                    let is_test = message["target"]["kind"].as_array().is_some_and(|k| k.iter().any(|k| k == "test"));
                    if is_test
                        && let (Some(name), Some(exe)) =
                            (message["target"]["name"].as_str(), message["executable"].as_str())
                    {
                        executables.entry(dir).or_default().insert(name.to_string(), PathBuf::from(exe));
                    }
                }
                Some("compiler-message") if message["message"]["level"] == "error" => {
                    errors.entry(dir).or_default().push(self.shown_error(&message["message"]));
                }
                _ => {}
            }
        }
        let failed: Vec<String> = errors.keys().cloned().collect();
        steps
            .iter()
            .map(|step| {
                let dir = &step.dir_name;
                let built = executables.remove(dir).unwrap_or_default();
                let expected = self.tests.get(dir).map(|t| t.keys().all(|k| built.contains_key(k))).unwrap_or(true);
                let outcome = if let Some(errors) = errors.get(dir) {
                    Err(errors.iter().take(3).cloned().collect::<Vec<_>>().join("\n\n"))
                } else if expected && (ran.success() || !failed.is_empty()) {
                    Ok(built)
                } else if !failed.is_empty() {
                    let names: Vec<String> = failed.iter().map(|d| format!("steps/{d}")).collect();
                    Err(format!("it builds on {}, which does not compile", names.join(" and ")))
                } else {
                    // cargo's own error (a lock file, a manifest): its plain lines
                    Err(ran.output.lines().filter(|l| !l.starts_with('{')).collect::<Vec<_>>().join("\n"))
                };
                (dir.clone(), outcome)
            })
            .collect()
    }

    /// Runs one test file in the sandbox and scores its tests (`names`, from the course's
    /// file) by the verdicts on the channel alone.
    #[allow(clippy::too_many_arguments)]
    fn run_group(
        &self,
        step: &Step,
        group: &Group,
        exe: &Path,
        names: &[String],
        log: &Path,
        prefix: &str,
        slot: u32,
    ) -> GroupResult {
        let started = Instant::now();
        let target = exe.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
        let label = format!("{prefix}step{:02}-{}", step.number, group.file);
        let mut group_result =
            GroupResult { group: group.clone(), tests: Vec::new(), problem: None, images: Vec::new(), seconds: 0.0 };
        if names.is_empty() {
            let mut r = unrun(group, "the test file holds no tests");
            r.seconds = started.elapsed().as_secs_f64();
            return r;
        }
        let channel = match verdict::Channel::open(&self.work.join(format!("verdict-{label}"))) {
            Ok(channel) => channel,
            Err(e) => return unrun(group, &format!("the grader could not open the verdict channel: {}", e.message)),
        };
        let host_scratch = self.work.join(format!("scratch-{label}"));
        let _ = std::fs::remove_dir_all(&host_scratch);
        if self.sandbox == Sandbox::None {
            let _ = std::fs::create_dir_all(&host_scratch);
        }
        let inside = self.sandbox.scratch_path(&host_scratch);
        let course = self.tree.join(&self.prefix);
        let mut data = vec![course.join("scenes"), course.join("configs")];
        for entry in std::fs::read_dir(course.join("steps")).into_iter().flatten().flatten() {
            data.push(entry.path().join("references"));
        }
        let run = sandbox::Contained {
            program: exe,
            args: Vec::new(),
            data,
            verdict: Some(channel.dir()),
            job: self.job * GROUPS_AT_ONCE + slot,
            memory_mb: ADDRESS_SPACE_MB,
            processes: self.processes,
            // the scratch tmpfs fills first (a write the code sees fail); the file limit is
            // for a place to write that should not be there
            file_mb: self.scratch + 16,
            scratch_mb: self.scratch,
            host_scratch: &host_scratch,
            env: vec![
                ("RUST_BACKTRACE", "0".into()),
                ("RUST_TEST_THREADS", "2".into()),
                ("RAYON_NUM_THREADS", "2".into()),
                ("TRAX_VERDICTS", self.sandbox.verdict_path(channel.dir()).into()),
                ("TRAX_IMAGE_CHECK_DIR", inside.join("images").into()),
                ("CARGO_MANIFEST_DIR", course.join("steps").join(&step.dir_name).into()),
            ],
        };
        let ran = process::run(self.sandbox.command(&run), self.limits);
        let (records, clean) = channel.finish();
        let _ = std::fs::remove_dir_all(&host_scratch);
        let _ = std::fs::create_dir_all(log.parent().unwrap_or(Path::new(".")));
        let _ = std::fs::write(log, format!("{target}: {}\n\n{}", ran.ending.describe(), ran.output));
        let verdicts = verdict::verdicts(&records);
        let finished = records.last() == Some(&verdict::Record::Done) && clean;
        if !finished {
            let mut problem = ran.ending.describe();
            if ran.output.contains("has overflowed its stack") {
                problem = format!("a stack overflow (endless recursion?): {problem}");
            } else if ran.output.contains("memory allocation of") {
                problem = format!("out of memory (a process may have {ADDRESS_SPACE_MB} MiB): {problem}");
            } else if !records.contains(&verdict::Record::Hello) {
                problem = format!("it never reached the grader's harness: {problem}");
            }
            group_result.problem = Some(problem);
        }
        let unknown: Vec<&String> = group.unscored.iter().filter(|u| !names.contains(u)).collect();
        if !unknown.is_empty() {
            let listed: Vec<String> = unknown.iter().map(|u| format!("`{u}`")).collect();
            group_result.problem = Some(format!(
                "the rubric (line {}) leaves unscored {}, which {}.rs does not have",
                group.line,
                listed.join(", "),
                group.file
            ));
        }
        let scored = names.iter().filter(|n| !group.unscored.contains(n)).count();
        let each = if scored == 0 { 0.0 } else { group.points / scored as f64 };
        for name in names {
            let each = if group.unscored.contains(name) { 0.0 } else { each };
            let verdict = verdicts.get(name);
            let passed = verdict == Some(&Ok(()));
            let output = match verdict {
                Some(Ok(())) => String::new(),
                Some(Err(said)) => {
                    let said = self.clean(&match check::todo_in(said, &self.tree) {
                        Some(todo) => check::describe_todo(&todo),
                        None => check::failure_message(said),
                    });
                    match &group_result.problem {
                        Some(problem) => format!("the test file was {problem}\n{}", shorten(&said)),
                        None => shorten(&said),
                    }
                }
                None => format!(
                    "did not finish: the test file was {}",
                    group_result.problem.as_deref().unwrap_or("ended early")
                ),
            };
            group_result.tests.push(TestResult {
                name: test_name(step.number, &group.file, name),
                passed,
                score: if passed { each } else { 0.0 },
                max_score: each,
                output,
            });
        }
        group_result.images = self.keep_images(&records, &label);
        group_result.seconds = started.elapsed().as_secs_f64();
        group_result
    }

    /// Writes the PNGs the harness handed in under `DIR/images/NAME/`: each at a plain path,
    /// a PNG by its first bytes, at most [`MAX_IMAGE`] bytes, at most [`MAX_IMAGES`] of them.
    fn keep_images(&self, records: &[verdict::Record], name: &str) -> Vec<PathBuf> {
        let dir = self.out.join("images").join(name);
        let _ = std::fs::remove_dir_all(&dir);
        let mut kept = Vec::new();
        for record in records {
            let verdict::Record::Image(rel, bytes) = record else { continue };
            let rel = Path::new(rel);
            if kept.len() >= MAX_IMAGES
                || !submission::is_plain(rel)
                || rel.extension().is_none_or(|e| e != "png")
                || !bytes.starts_with(b"\x89PNG\r\n\x1a\n")
                || bytes.len() > MAX_IMAGE
            {
                continue;
            }
            let to = dir.join(rel);
            if to.parent().is_some_and(|p| std::fs::create_dir_all(p).is_ok()) && std::fs::write(&to, bytes).is_ok() {
                kept.push(to);
            }
        }
        kept.sort();
        kept.dedup();
        kept
    }
}

/// How many test files of a step run at once (each in its own sandbox, with its own uid and
/// limits).
pub const GROUPS_AT_ONCE: u32 = 2;

/// The address space one process of a test may have, MiB (the memory of the group together is
/// [`GradeArgs::memory`]).
const ADDRESS_SPACE_MB: u64 = 8192;
/// The biggest PNG kept in the report, and how many a test file may leave there.
const MAX_IMAGE: usize = 4 << 20;
const MAX_IMAGES: usize = 48;

/// At most 40 lines and 4000 characters of a failure's message, for the report.
fn shorten(message: &str) -> String {
    let mut out: String = message.lines().take(40).collect::<Vec<_>>().join("\n");
    if out.len() > 4000 {
        let mut end = 4000;
        while !out.is_char_boundary(end) {
            end -= 1;
        }
        out.truncate(end);
    }
    if out.len() < message.trim_end().len() {
        out.push_str("\n... (cut; the whole output is in the log)");
    }
    out
}

/// A group that did not run: one entry worth its points, scored 0, saying why.
fn unrun(group: &Group, why: &str) -> GroupResult {
    GroupResult {
        group: group.clone(),
        tests: vec![TestResult {
            name: test_name(group.step, &group.file, "(every test)"),
            passed: false,
            score: 0.0,
            max_score: group.points,
            output: why.to_string(),
        }],
        problem: Some(why.lines().next().unwrap_or(why).to_string()),
        images: Vec::new(),
        seconds: 0.0,
    }
}

/// `step 04: warps: cosine pdf integrates to one` from the test `cosine_pdf_integrates_to_one`
/// of `warps.rs` (a module path's `::` kept as `: `).
pub fn test_name(step: u32, file: &str, test: &str) -> String {
    format!("step {step:02}: {file}: {}", test.replace("::", ": ").replace('_', " "))
}
