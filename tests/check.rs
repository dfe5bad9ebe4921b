//! `trax check` end to end, on a small workspace laid out like the course's (a `Cargo.toml`
//! with `[workspace]`, `steps/NN-name/` crates) whose steps are each in one state: done, not
//! started (its own `todo!()`), blocked (an earlier step's `todo!()`, or it does not compile),
//! failing (a helper's mistake that its caller's test sees too), in an infinite loop, not
//! compiling. The steps have no dependencies outside the workspace, so each builds in about a
//! second.

use std::fs;
use std::io::{BufRead, BufReader};
use std::path::PathBuf;
use std::process::{Command, Output, Stdio};
use std::sync::mpsc;
use std::time::{Duration, Instant, SystemTime};

mod support;
use support::TempDir as Workspace;

const DONE: &str =
    "//! Step 01: adding (slides 3-4).\n\n/// Adds.\npub fn add(a: u32, b: u32) -> u32 {\n    a + b\n}\n";
const DONE_TEST: &str = "#[test]\nfn adds() {\n    assert_eq!(step01_alpha::add(2, 3), 5);\n}\n";
const TODO: &str = "//! Step 02: doubling (slides 5-6).\n\n/// Doubles.\npub fn double(x: u32) -> u32 {\n    let _ = x;\n    todo!(\"step 02: double x\")\n}\n";
const TODO_TEST: &str = "#[test]\nfn doubles() {\n    assert_eq!(step02_beta::double(2), 4);\n}\n";
// a helper's mistake (`split`) that its caller's test (`halve`) sees too: its test file, listed
// first in course.toml, comes after the caller's in the alphabetical order cargo runs them in
const WRONG: &str = "//! Step 03: halving (slides 7).\n\n/// Splits `x` in `parts`.\npub fn split(x: u32, parts: u32) -> u32 {\n    x / (parts + 1)\n}\n\n/// Halves.\npub fn halve(x: u32) -> u32 {\n    split(x, 2)\n}\n";
const SPLIT_TEST: &str = "#[test]\nfn split_nine_in_three() {\n    assert_eq!(step03_gamma::split(9, 3), 3, \"split(9, 3): expected 3\");\n}\n";
const HALVE_TEST: &str =
    "#[test]\nfn halve_eight() {\n    assert_eq!(step03_gamma::halve(8), 4, \"halve(8): expected 4\");\n}\n";
const LOOP: &str = "//! Step 04: waiting (slides 8).\n\n/// Waits.\npub fn wait() {\n    loop {\n        std::thread::sleep(std::time::Duration::from_millis(10));\n    }\n}\n";
const LOOP_TEST: &str = "#[test]\nfn waits() {\n    step04_delta::wait();\n}\n";
const BROKEN: &str = "//! Step 05: broken (slides 9).\n\npub fn broken() -> u32 {\n    \"not a number\"\n}\n";
const LATER: &str = "//! Step 06: quadrupling (slides 10).\n\n/// Quadruples.\npub fn quadruple(x: u32) -> u32 {\n    step02_beta::double(step02_beta::double(x))\n}\n";
const LATER_TEST: &str = "#[test]\nfn quadruples() {\n    assert_eq!(step06_zeta::quadruple(1), 4);\n}\n";
const BROKEN_TEST: &str = "#[test]\nfn builds() {\n    step05_epsilon::broken();\n}\n";
const ON_BROKEN: &str =
    "//! Step 07: building on (slides 11).\n\npub fn more() -> u32 {\n    step05_epsilon::broken() + 1\n}\n";
const ON_BROKEN_TEST: &str = "#[test]\nfn more() {\n    step07_eta::more();\n}\n";

/// A step of the fixture: its directory, lesson, test files (name, text) lowest level first,
/// and the step it builds on.
type Fixture = (&'static str, &'static str, &'static [(&'static str, &'static str)], Option<&'static str>);

fn workspace(test: &str) -> Workspace {
    let ws = Workspace::new(test);
    let root = ws.path.clone();
    fs::write(root.join("Cargo.toml"), "[workspace]\nmembers = [\"steps/*\"]\nresolver = \"3\"\n").unwrap();
    // (directory, lesson, test files lowest level first, the step it builds on)
    let steps: [Fixture; 7] = [
        ("01-alpha", DONE, &[("it", DONE_TEST)], None),
        ("02-beta", TODO, &[("it", TODO_TEST)], None),
        ("03-gamma", WRONG, &[("split", SPLIT_TEST), ("halve", HALVE_TEST)], None),
        ("04-delta", LOOP, &[("it", LOOP_TEST)], None),
        ("05-epsilon", BROKEN, &[("it", BROKEN_TEST)], None),
        ("06-zeta", LATER, &[("it", LATER_TEST)], Some("02-beta")),
        ("07-eta", ON_BROKEN, &[("it", ON_BROKEN_TEST)], Some("05-epsilon")),
    ];
    let mut course = String::new();
    for (dir, lib, tests, on) in steps {
        let number: u32 = dir[..2].parse().unwrap();
        let slides = lib.lines().next().and_then(|l| Some(l.split_once("(slides ")?.1.split_once(')')?.0)).unwrap();
        let files: Vec<String> = tests.iter().map(|(file, _)| format!("\"{file}\"")).collect();
        // the student's functions: every `pub fn` of the lesson
        let functions: Vec<String> = lib
            .lines()
            .filter_map(|l| l.strip_prefix("pub fn ")?.split('(').next().map(|f| format!("\"{f}\"")))
            .collect();
        course += &format!(
            "[[step]]\nnumber = {number}\ndir = \"steps/{dir}\"\npackage = \"step{dir}\"\nslides = \"{slides}\"\nkernels = [\"{dir}\"]\nfunctions = [{}]\ntests = [{}]\n\n",
            functions.join(", "),
            files.join(", ")
        );
        let step = root.join("steps").join(dir);
        fs::create_dir_all(step.join("src")).unwrap();
        fs::create_dir_all(step.join("tests")).unwrap();
        let name = format!("step{dir}");
        let deps = on.map_or(String::new(), |on| format!("\n[dependencies]\nstep{on} = {{ path = \"../{on}\" }}\n"));
        fs::write(
            step.join("Cargo.toml"),
            format!(
                "[package]\nname = \"{name}\"\nversion = \"0.1.0\"\nedition = \"2024\"\n\n[lib]\ndoctest = false\n{deps}"
            ),
        )
        .unwrap();
        fs::write(step.join("src/lib.rs"), lib).unwrap();
        for (file, test) in tests {
            fs::write(step.join("tests").join(format!("{file}.rs")), test).unwrap();
        }
    }
    fs::write(root.join("course.toml"), course).unwrap();
    let lock = cargo().args(["generate-lockfile", "--offline"]).current_dir(&root).output().unwrap();
    assert!(lock.status.success(), "cargo generate-lockfile: {}", String::from_utf8_lossy(&lock.stderr));
    ws
}

fn cargo() -> Command {
    let mut cmd = Command::new(std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into()));
    cmd.env_remove("CARGO_TARGET_DIR");
    cmd
}

fn trax(ws: &Workspace, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_trax"))
        .arg("check")
        .args(["--workspace", ws.path.to_str().unwrap()])
        .args(args)
        .env_remove("CARGO_TARGET_DIR")
        .output()
        .unwrap()
}

fn text(out: &Output) -> String {
    String::from_utf8_lossy(&out.stdout).into_owned()
}

/// The row of step `n` and the lines under it.
fn row(table: &str, n: u32) -> String {
    let mut lines = table.lines().skip_while(|l| !l.starts_with(&format!("{n:02}  ")));
    let first = lines.next().unwrap_or_else(|| panic!("no row {n:02} in:\n{table}"));
    let under = lines.take_while(|l| l.starts_with(' '));
    std::iter::once(first).chain(under).collect::<Vec<_>>().join("\n")
}

#[test]
fn each_state_of_a_step_gets_its_row_in_lecture_order() {
    let ws = workspace("states");
    let out = trax(&ws, &["--timeout", "5"]);
    let table = text(&out);
    println!("{table}");
    assert_eq!(out.status.code(), Some(1), "not every step is done:\n{table}");
    let rows: Vec<u32> = table.lines().filter_map(|l| l.get(..2)?.parse().ok()).collect();
    assert_eq!(rows, [1, 2, 3, 4, 5, 6, 7], "{table}");

    let done = row(&table, 1);
    assert!(done.contains("done") && done.contains("1 of 1 tests pass"), "{done}");

    let todo = row(&table, 2);
    assert!(todo.contains("not started"), "{todo}");
    assert!(
        todo.contains("`double` in steps/02-beta/src/lib.rs:6 is still todo!() (step 02: double x)"),
        "names the function and the line of its todo!(): {todo}"
    );
    assert!(todo.contains("reread: slides 5-6, and the doc of `double` in steps/02-beta/src/lib.rs"), "{todo}");

    let failing = row(&table, 3);
    assert!(
        failing.contains("failing") && failing.contains("first failure: split::split_nine_in_three"),
        "the helper's test first, as course.toml orders the files: {failing}"
    );
    assert!(failing.contains("split(9, 3): expected 3") && failing.contains("left: 2"), "the message: {failing}");
    assert!(!failing.contains("halve(8): expected 4"), "the caller's message is not shown: {failing}");
    assert!(failing.contains("also failing: halve::halve_eight"), "{failing}");
    assert!(failing.contains("reread: slides 7, and the doc of `split` in steps/03-gamma/src/lib.rs"), "{failing}");

    let timed_out = row(&table, 4);
    assert!(timed_out.contains("timed out"), "an infinite loop is stopped by the time limit: {timed_out}");

    let broken = row(&table, 5);
    assert!(broken.contains("does not compile"), "{broken}");
    assert!(broken.contains("steps/05-epsilon/src/lib.rs:4") && broken.contains("mismatched types"), "{broken}");

    let later = row(&table, 6);
    assert!(
        later.contains("blocked by step 02")
            && later.contains("0 of 1 tests pass; `double` in steps/02-beta/src/lib.rs:6 is still todo!()"),
        "a todo!() of an earlier step blocks the step: {later}"
    );
    assert!(later.contains("reread: slides 5-6, and the doc of `double` in steps/02-beta/src/lib.rs"), "{later}");

    let on_broken = row(&table, 7);
    assert!(on_broken.contains("blocked by step 05 (does not compile)"), "{on_broken}");
    assert!(on_broken.contains("steps/05-epsilon/src/lib.rs:4"), "the earlier step's errors: {on_broken}");

    assert!(table.contains("1 of 7 steps done."), "{table}");
}

#[test]
fn json_gives_the_same_for_tools_and_one_done_step_exits_0() {
    let ws = workspace("json");
    let out = trax(&ws, &["--json", "--timeout", "5", "2"]);
    assert_eq!(out.status.code(), Some(1));
    let report: serde_json::Value = serde_json::from_slice(&out.stdout).expect("--json prints JSON alone");
    let step = &report["steps"][0];
    assert_eq!(step["step"], 2);
    assert_eq!(step["status"], "not_started");
    assert_eq!(step["todo"]["function"], "double");
    assert_eq!(step["todo"]["line"], 6);
    assert_eq!(report["done"], 0);
    assert_eq!(step["blocked_by"], serde_json::Value::Null);

    let out = trax(&ws, &["--json", "--timeout", "5", "6"]);
    let report: serde_json::Value = serde_json::from_slice(&out.stdout).expect("--json prints JSON alone");
    let step = &report["steps"][0];
    assert_eq!(step["status"], "blocked", "{report}");
    assert_eq!(step["blocked_by"], 2, "{report}");
    assert_eq!(step["todo"]["function"], "double");

    let out = trax(&ws, &["alpha"]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out));
    let out = trax(&ws, &["9"]);
    assert_eq!(out.status.code(), Some(2), "a step that is not there is a usage error");
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("no step '9'") && err.contains("1 (alpha)"), "{err}");
}

/// Every file under `dir`.
fn files(dir: &std::path::Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    for entry in fs::read_dir(dir).unwrap().flatten() {
        let path = entry.path();
        if path.is_dir() { out.extend(files(&path)) } else { out.push(path) }
    }
    out
}

#[test]
fn watch_checks_the_step_again_when_its_files_change_and_only_then() {
    let ws = workspace("watch");
    let mut child = Command::new(env!("CARGO_BIN_EXE_trax"))
        .args(["check", "1", "--watch", "--workspace", ws.path.to_str().unwrap()])
        .env_remove("CARGO_TARGET_DIR")
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let (tx, rx) = mpsc::channel();
    let stdout = child.stdout.take().unwrap();
    std::thread::spawn(move || {
        for line in BufReader::new(stdout).lines().map_while(Result::ok) {
            if tx.send(line).is_err() {
                break;
            }
        }
    });
    // a generous wait for a build and a test run; the test fails only if nothing comes at all
    let wait_for = |what: &str| -> Vec<String> {
        let mut seen = Vec::new();
        while let Ok(line) = rx.recv_timeout(Duration::from_secs(120)) {
            let found = line.contains(what);
            seen.push(line);
            if found {
                return seen;
            }
        }
        panic!("no line with '{what}' from trax check --watch; it printed:\n{}", seen.join("\n"));
    };
    // what it prints in `quiet` (a debounce and a check of step 01 take well under that)
    let lines_within = |quiet: Duration| -> Vec<String> {
        let until = Instant::now() + quiet;
        let mut seen = Vec::new();
        while let Some(left) = until.checked_duration_since(Instant::now()) {
            match rx.recv_timeout(left) {
                Ok(line) => seen.push(line),
                Err(_) => break,
            }
        }
        seen
    };
    let checks = |lines: &[String]| lines.iter().filter(|l| l.contains("checking step")).count();
    let mut stop = || {
        let _ = child.kill();
        let _ = child.wait();
    };
    wait_for("watching");

    // reading every watched file, and its access time changing, is no change
    let steps = files(&ws.path.join("steps"));
    let reading = Instant::now();
    while reading.elapsed() < Duration::from_secs(3) {
        for file in &steps {
            let _ = fs::read(file).unwrap();
            fs::File::open(file).unwrap().set_times(fs::FileTimes::new().set_accessed(SystemTime::now())).unwrap();
        }
        std::thread::sleep(Duration::from_millis(50));
    }
    let lines = lines_within(Duration::from_secs(3));
    if checks(&lines) != 0 {
        stop();
        panic!("reading the files made a check: {lines:?}");
    }

    // a write to step 01 is one check of step 01
    fs::write(ws.path.join("steps/01-alpha/src/lib.rs"), DONE.replace("a + b", "a * b")).unwrap();
    let mut lines = wait_for("failing");
    lines.extend(lines_within(Duration::from_secs(5)));
    let again = lines.iter().filter(|l| l.contains("checking step 01 again")).count();
    if again != 1 || checks(&lines) != 1 {
        stop();
        panic!("one write, {again} checks of step 01: {lines:?}");
    }

    // a write to another step is none: only step 01 was asked for
    fs::write(ws.path.join("steps/03-gamma/src/lib.rs"), WRONG.replace("parts + 1", "parts")).unwrap();
    let lines = lines_within(Duration::from_secs(3));
    stop();
    assert_eq!(checks(&lines), 0, "step 03 changed, step 01 was watched: {lines:?}");
}
