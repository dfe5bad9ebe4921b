//! `trax check` end to end, on a small workspace laid out like the course's (a `Cargo.toml`
//! with `[workspace]`, `steps/NN-name/` crates) whose steps are each in one state: done, not
//! started (a `todo!()`, its own or an earlier step's), failing, in an infinite loop, not
//! compiling. The steps have no dependencies outside the workspace, so each builds in about a
//! second.

use std::fs;
use std::io::{BufRead, BufReader};
use std::path::PathBuf;
use std::process::{Command, Output, Stdio};
use std::sync::mpsc;
use std::time::Duration;

struct Workspace {
    root: PathBuf,
}

impl Drop for Workspace {
    fn drop(&mut self) {
        if !std::thread::panicking() {
            let _ = fs::remove_dir_all(&self.root);
        }
    }
}

const DONE: &str =
    "//! Step 01: adding (slides 3-4).\n\n/// Adds.\npub fn add(a: u32, b: u32) -> u32 {\n    a + b\n}\n";
const DONE_TEST: &str = "#[test]\nfn adds() {\n    assert_eq!(step01_alpha::add(2, 3), 5);\n}\n";
const TODO: &str = "//! Step 02: doubling (slides 5-6).\n\n/// Doubles.\npub fn double(x: u32) -> u32 {\n    let _ = x;\n    todo!(\"step 02: double x\")\n}\n";
const TODO_TEST: &str = "#[test]\nfn doubles() {\n    assert_eq!(step02_beta::double(2), 4);\n}\n";
const WRONG: &str = "//! Step 03: halving (slides 7).\n\n/// Halves.\npub fn halve(x: u32) -> u32 {\n    x / 3\n}\n";
const WRONG_TEST: &str =
    "#[test]\nfn halves() {\n    assert_eq!(step03_gamma::halve(8), 4, \"halve(8): expected 4\");\n}\n";
const LOOP: &str = "//! Step 04: waiting (slides 8).\n\n/// Waits.\npub fn wait() {\n    loop {\n        std::thread::sleep(std::time::Duration::from_millis(10));\n    }\n}\n";
const LOOP_TEST: &str = "#[test]\nfn waits() {\n    step04_delta::wait();\n}\n";
const BROKEN: &str = "//! Step 05: broken (slides 9).\n\npub fn broken() -> u32 {\n    \"not a number\"\n}\n";
const LATER: &str = "//! Step 06: quadrupling (slides 10).\n\n/// Quadruples.\npub fn quadruple(x: u32) -> u32 {\n    step02_beta::double(step02_beta::double(x))\n}\n";
const LATER_TEST: &str = "#[test]\nfn quadruples() {\n    assert_eq!(step06_zeta::quadruple(1), 4);\n}\n";
const BROKEN_TEST: &str = "#[test]\nfn builds() {\n    step05_epsilon::broken();\n}\n";

fn workspace(test: &str) -> Workspace {
    let root = std::env::temp_dir().join(format!("trax-check-{test}-{}", std::process::id()));
    let _ = fs::remove_dir_all(&root);
    fs::create_dir_all(&root).unwrap();
    fs::write(root.join("Cargo.toml"), "[workspace]\nmembers = [\"steps/*\"]\nresolver = \"3\"\n").unwrap();
    let steps = [
        ("01-alpha", DONE, DONE_TEST),
        ("02-beta", TODO, TODO_TEST),
        ("03-gamma", WRONG, WRONG_TEST),
        ("04-delta", LOOP, LOOP_TEST),
        ("05-epsilon", BROKEN, BROKEN_TEST),
        ("06-zeta", LATER, LATER_TEST),
    ];
    let mut course = String::new();
    for (dir, lib, test) in steps {
        let number: u32 = dir[..2].parse().unwrap();
        let slides = lib.lines().next().and_then(|l| Some(l.split_once("(slides ")?.1.split_once(')')?.0)).unwrap();
        course += &format!(
            "[[step]]\nnumber = {number}\ndir = \"steps/{dir}\"\npackage = \"step{dir}\"\nslides = \"{slides}\"\nkernels = [\"{dir}\"]\ntests = [\"it\"]\n\n"
        );
        let step = root.join("steps").join(dir);
        fs::create_dir_all(step.join("src")).unwrap();
        fs::create_dir_all(step.join("tests")).unwrap();
        let name = format!("step{dir}");
        // step 06 builds on step 02
        let deps = if dir == "06-zeta" { "\n[dependencies]\nstep02-beta = { path = \"../02-beta\" }\n" } else { "" };
        fs::write(
            step.join("Cargo.toml"),
            format!(
                "[package]\nname = \"{name}\"\nversion = \"0.1.0\"\nedition = \"2024\"\n\n[lib]\ndoctest = false\n{deps}"
            ),
        )
        .unwrap();
        fs::write(step.join("src/lib.rs"), lib).unwrap();
        fs::write(step.join("tests/it.rs"), test).unwrap();
    }
    fs::write(root.join("course.toml"), course).unwrap();
    let lock = cargo().args(["generate-lockfile", "--offline"]).current_dir(&root).output().unwrap();
    assert!(lock.status.success(), "cargo generate-lockfile: {}", String::from_utf8_lossy(&lock.stderr));
    Workspace { root }
}

fn cargo() -> Command {
    let mut cmd = Command::new(std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into()));
    cmd.env_remove("CARGO_TARGET_DIR");
    cmd
}

fn trax(ws: &Workspace, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_trax"))
        .arg("check")
        .args(["--workspace", ws.root.to_str().unwrap()])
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
    assert_eq!(rows, [1, 2, 3, 4, 5, 6], "{table}");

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
    assert!(failing.contains("failing") && failing.contains("first failure: it::halves"), "{failing}");
    assert!(failing.contains("halve(8): expected 4") && failing.contains("left: 2"), "the message: {failing}");
    assert!(failing.contains("reread: slides 7"), "{failing}");

    let timed_out = row(&table, 4);
    assert!(timed_out.contains("timed out"), "an infinite loop is stopped by the time limit: {timed_out}");

    let broken = row(&table, 5);
    assert!(broken.contains("does not compile"), "{broken}");
    assert!(broken.contains("steps/05-epsilon/src/lib.rs:4") && broken.contains("mismatched types"), "{broken}");

    let later = row(&table, 6);
    assert!(
        later.contains("not started") && later.contains("needs step 02 first: `double` in steps/02-beta/src/lib.rs:6"),
        "a todo!() of an earlier step is named as that step's: {later}"
    );

    assert!(table.contains("1 of 6 steps done."), "{table}");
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

    let out = trax(&ws, &["alpha"]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out));
    let out = trax(&ws, &["9"]);
    assert_eq!(out.status.code(), Some(2), "a step that is not there is a usage error");
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("no step '9'") && err.contains("1 (alpha)"), "{err}");
}

#[test]
fn watch_checks_a_step_again_when_its_files_change() {
    let ws = workspace("watch");
    let mut child = Command::new(env!("CARGO_BIN_EXE_trax"))
        .args(["check", "1", "--watch", "--workspace", ws.root.to_str().unwrap()])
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
    wait_for("watching");
    fs::write(ws.root.join("steps/01-alpha/src/lib.rs"), DONE.replace("a + b", "a * b")).unwrap();
    let lines = wait_for("failing");
    assert!(lines.iter().any(|l| l.contains("checking step 01 again")), "{lines:?}");
    let _ = child.kill();
    let _ = child.wait();
}
