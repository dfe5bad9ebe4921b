//! The small course the `trax grade` tests grade: a workspace laid out like ours (a workspace of
//! `steps/NN-name/` crates with public tests, hidden `grading/` tests, the reference solutions,
//! `Cargo.lock` and `grading/rubric.toml`). The steps have no dependencies outside the workspace,
//! so each builds in about a second.
#![allow(dead_code)]

use std::collections::BTreeMap;
use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use serde_json::Value;

/// Text that only the instructor's files hold (step 01's and step 02's reference solutions, the
/// hidden test, the rubric): none of it may reach what a student is shown.
pub const CANARIES: [&str; 4] =
    ["canary: REFERENCE-ONE-b1e7", "canary: REFERENCE-TWO-c2f8", "canary: HIDDEN-TEST-d3a9", "canary: RUBRIC-e4b0"];

/// The test's temporary folder.
pub use crate::support::TempDir as Dir;

pub const ALPHA: &str = "//! Step 01: adding (slides 1-2).\n\n/// Adds.\npub fn add(a: u32, b: u32) -> u32 {\n    // BEGIN SOLUTION\n    a + b\n    // END SOLUTION\n}\n";
pub const BETA: &str = "//! Step 02: doubling (slide 3).\n\n/// Doubles, with step 01's `add`.\npub fn double(x: u32) -> u32 {\n    // BEGIN SOLUTION\n    step01_alpha::add(x, x)\n    // END SOLUTION\n}\n";

/// The course: step 01 (`add`, a public test file of two tests and a hidden one) and step 02
/// (`double`, built on step 01's `add`; one public test file).
pub fn course(dir: &Dir) -> PathBuf {
    let root = dir.path.join("course");
    let w = |rel: &str, text: &str| {
        let path = root.join(rel);
        fs::create_dir_all(path.parent().unwrap()).unwrap();
        fs::write(path, text).unwrap();
    };
    w("Cargo.toml", "[workspace]\nmembers = [\"steps/*\"]\nresolver = \"3\"\n");
    w(
        "course.toml",
        "[[step]]\nnumber = 1\ndir = \"steps/01-alpha\"\npackage = \"step01-alpha\"\nslides = \"1-2\"\nkernels = [\"alpha\"]\nfunctions = [\"add\"]\ntests = [\"add\"]\n\n\
         [[step]]\nnumber = 2\ndir = \"steps/02-beta\"\npackage = \"step02-beta\"\nslides = \"3\"\nkernels = [\"beta\"]\nfunctions = [\"double\"]\ntests = [\"double\"]\n",
    );
    w(
        "steps/01-alpha/Cargo.toml",
        "[package]\nname = \"step01-alpha\"\nversion = \"0.1.0\"\nedition = \"2024\"\n\n[lib]\ndoctest = false\n",
    );
    w("steps/01-alpha/src/lib.rs", &format!("{ALPHA}// {}\n", CANARIES[0]));
    w(
        "steps/01-alpha/tests/add.rs",
        "#[test]\nfn adds_small_numbers() {\n    assert_eq!(step01_alpha::add(2, 3), 5, \"add(2, 3)\");\n}\n\n#[test]\nfn adds_zero() {\n    assert_eq!(step01_alpha::add(0, 7), 7, \"add(0, 7)\");\n}\n",
    );
    w(
        "steps/01-alpha/grading/big.rs",
        &format!(
            "// {}\n#[test]\nfn adds_big_numbers() {{\n    assert_eq!(step01_alpha::add(1 << 30, 1 << 30), 1 << 31);\n}}\n",
            CANARIES[2]
        ),
    );
    w(
        "steps/02-beta/Cargo.toml",
        "[package]\nname = \"step02-beta\"\nversion = \"0.1.0\"\nedition = \"2024\"\n\n[lib]\ndoctest = false\n\n[dependencies]\nstep01-alpha = { path = \"../01-alpha\" }\n",
    );
    w("steps/02-beta/src/lib.rs", &format!("{BETA}// {}\n", CANARIES[1]));
    w(
        "steps/02-beta/tests/double.rs",
        "#[test]\nfn doubles() {\n    assert_eq!(step02_beta::double(21), 42, \"double(21)\");\n}\n",
    );
    w(
        "grading/rubric.toml",
        &format!(
            "# {}\nintegrated = \"report\"\n\n[[group]]\nstep = 1\nfile = \"add\"\npoints = 4\n\n[[group]]\nstep = 1\nfile = \"big\"\npoints = 1\nvisibility = \"after_due_date\"\n\n[[group]]\nstep = 2\nfile = \"double\"\npoints = 5\n",
            CANARIES[3]
        ),
    );
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    let lock = Command::new(cargo).args(["generate-lockfile", "--offline"]).current_dir(&root).output().unwrap();
    assert!(lock.status.success(), "{}", String::from_utf8_lossy(&lock.stderr));
    root
}

/// A submission with these step sources (directory name to `lib.rs`), plus a file outside
/// `src/` that must be ignored.
pub fn submission(dir: &Dir, name: &str, steps: &[(&str, &str)]) -> PathBuf {
    let root = dir.path.join(name);
    for (step, lib) in steps {
        let path = root.join("steps").join(step).join("src/lib.rs");
        fs::create_dir_all(path.parent().unwrap()).unwrap();
        fs::write(path, lib).unwrap();
    }
    let tampered = root.join("steps/01-alpha/tests/add.rs");
    fs::create_dir_all(tampered.parent().unwrap()).unwrap();
    fs::write(tampered, "#[test]\nfn adds_small_numbers() {}\n").unwrap();
    root
}

/// `trax grade SUBMISSION --out OUT` of `course`, its grading trees and builds in the course's
/// `target/`, to be given more arguments.
pub fn grade_command(course: &Path, submission: &Path, out: &Path) -> Command {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_trax"));
    cmd.arg("grade")
        .arg(submission)
        .arg("--out")
        .arg(out)
        .arg("--workspace")
        .arg(course)
        .arg("--work-dir")
        .arg(course.join("target/grade"))
        .env("CARGO_TARGET_DIR", course.join("target"));
    cmd
}

pub fn grade(course: &Path, submission: &Path, out: &Path, extra: &[&str]) -> Output {
    grade_command(course, submission, out).args(extra).output().unwrap()
}

/// Whether this machine has the sandbox `trax grade` needs, as `trax grade --check-sandbox`
/// finds it (it proves the sandbox by a run in it). Without one, grading refuses, so a test that
/// grades returns early on `false`, after a `SKIPPED` line; under CI it fails instead
/// ([`trax_testkit::needs::require`]).
#[track_caller]
pub fn sandbox() -> bool {
    let o = Command::new(env!("CARGO_BIN_EXE_trax")).args(["grade", "--check-sandbox"]).output().unwrap();
    let found = if o.status.success() {
        Ok(())
    } else {
        let said = String::from_utf8_lossy(&o.stderr);
        let why = said.lines().next().unwrap_or_default().trim_start_matches("error: ");
        Err(format!("trax grade --check-sandbox: {}", why.trim_end_matches('.')))
    };
    trax_testkit::needs::require(trax_testkit::needs::SANDBOX, found).is_some()
}

pub fn results(out: &Path) -> Value {
    serde_json::from_slice(&fs::read(out.join("results.json")).unwrap()).unwrap()
}

/// Test name to (score, max_score, status, output, visibility).
pub fn tests_of(results: &Value) -> BTreeMap<String, (f64, f64, String, String, String)> {
    results["tests"]
        .as_array()
        .unwrap()
        .iter()
        .map(|t| {
            (
                t["name"].as_str().unwrap().to_string(),
                (
                    t["score"].as_f64().unwrap(),
                    t["max_score"].as_f64().unwrap(),
                    t["status"].as_str().unwrap().to_string(),
                    t["output"].as_str().unwrap().to_string(),
                    t["visibility"].as_str().unwrap().to_string(),
                ),
            )
        })
        .collect()
}

pub fn text(o: &Output) -> String {
    format!("{}{}", String::from_utf8_lossy(&o.stdout), String::from_utf8_lossy(&o.stderr))
}
