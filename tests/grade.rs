//! `trax grade` end to end, on a small course laid out like ours (a workspace of `steps/NN-name/`
//! crates with public tests, hidden `grading/` tests, the reference solutions, `Cargo.lock` and
//! `grading/rubric.toml`) and submissions that go wrong in every way a group must survive: a step
//! that does not compile, an endless loop, a stack overflow, a flood of printing, a memory hog,
//! a write outside the scratch folder. The steps have no dependencies outside the workspace, so
//! each builds in about a second.
//!
//! Grading refuses to run without the bubblewrap sandbox, so every test that grades needs it
//! ([`small_course::sandbox`]: without it, `SKIPPED`, or a failure when `CI` is set); the test
//! that grading refuses without one runs everywhere.

mod small_course;
mod support;

use std::fs;
use std::path::PathBuf;
use std::process::Command;

use serde_json::Value;
use small_course::*;

#[test]
fn the_reference_scores_full_marks_the_same_every_time_with_gradescopes_fields() {
    if !sandbox() {
        return;
    }
    let dir = Dir::new("reference");
    let course = course(&dir);
    let sub = submission(&dir, "ref", &[("01-alpha", ALPHA), ("02-beta", BETA)]);
    let out = dir.path.join("out");
    let o = grade(&course, &sub, &out, &[]);
    assert!(o.status.success(), "{}", text(&o));
    let r = results(&out);
    assert_eq!(r["score"], 10.0, "{r:#}");
    assert!(r["execution_time"].is_u64() && r["output"].as_str().unwrap().contains("step 01"));
    let tests = tests_of(&r);
    let (score, max, status, _, visibility) = &tests["step 01: add: adds small numbers"];
    assert_eq!((*score, *max, status.as_str(), visibility.as_str()), (2.0, 2.0, "passed", "visible"));
    assert_eq!(tests["step 01: big: adds big numbers"].4, "after_due_date", "the hidden test ran, with its visibility");
    assert_eq!(tests["step 02: double: doubles"].0, 5.0);
    assert!(r["tests"][0]["number"].is_string());
    // the integrated run is reported beside, worth nothing
    assert_eq!(tests["integrated run, step 02: double (1 of 1 pass)"].1, 0.0);
    // the tampered test outside src/ was ignored, and said so
    assert!(text(&o).contains("ignored (only steps/*/src/** is graded): steps/01-alpha/tests/add.rs"), "{}", text(&o));

    // the same submission, the same results (but the time taken)
    let again = dir.path.join("again");
    assert!(grade(&course, &sub, &again, &[]).status.success());
    let mut a = results(&out);
    let mut b = results(&again);
    for v in [&mut a, &mut b] {
        v["execution_time"] = Value::Null;
    }
    assert_eq!(a["tests"], b["tests"]);
    assert_eq!(a["score"], b["score"]);
}

#[test]
fn a_mistake_costs_points_in_its_own_step_and_the_integrated_run_shows_it() {
    if !sandbox() {
        return;
    }
    let dir = Dir::new("own-step");
    let course = course(&dir);
    // step 01 multiplies; step 02, built on step 01's add, is right
    let sub = submission(&dir, "wrong01", &[("01-alpha", &ALPHA.replace("a + b", "a * b")), ("02-beta", BETA)]);
    let out = dir.path.join("out");
    let o = grade(&course, &sub, &out, &[]);
    assert!(o.status.success(), "{}", text(&o));
    let r = results(&out);
    let tests = tests_of(&r);
    assert_eq!(tests["step 01: add: adds small numbers"].2, "failed");
    assert!(tests["step 01: add: adds small numbers"].3.contains("add(2, 3)"), "the message: {tests:?}");
    assert_eq!(tests["step 01: add: adds zero"].2, "failed");
    assert_eq!(tests["step 02: double: doubles"].2, "passed", "step 02 is graded with the reference step 01");
    assert_eq!(tests["integrated run, step 02: double (0 of 1 pass)"].2, "failed");
    // 4 points of add's lost, big's 1 point too (2^30 * 2^30 overflows: a panic in the test)
    assert_eq!(r["score"], 5.0, "{r:#}");

    // step 01 does not compile: step 02 still scores with the reference step 01, and in the
    // integrated run (every step built at once) it says what it builds on
    let sub = submission(&dir, "broken01", &[("01-alpha", &ALPHA.replace("a + b", "a + \"b\"")), ("02-beta", BETA)]);
    let o = grade(&course, &sub, &out, &[]);
    assert!(o.status.success(), "{}", text(&o));
    let r = results(&out);
    let tests = tests_of(&r);
    assert_eq!(r["score"], 5.0, "{r:#}");
    assert!(tests["step 01: add: (every test)"].3.contains("does not compile"), "{tests:?}");
    let integrated = &tests["integrated run, step 02: double (0 of 1 pass)"].3;
    assert!(integrated.contains("it builds on steps/01-alpha, which does not compile"), "{integrated}");
}

#[test]
fn a_group_that_goes_wrong_costs_only_itself_and_says_what_happened() {
    if !sandbox() {
        return;
    }
    let dir = Dir::new("wrong");
    let course = course(&dir);
    let out = dir.path.join("out");

    // step 01 does not compile; step 02 never returns
    let sub = submission(
        &dir,
        "broken",
        &[
            ("01-alpha", &ALPHA.replace("a + b", "a + \"b\"")),
            ("02-beta", &BETA.replace("step01_alpha::add(x, x)", "loop {\n        std::hint::black_box(x);\n    }")),
        ],
    );
    let o = grade(&course, &sub, &out, &["--timeout", "3", "--no-integrated"]);
    assert!(o.status.success(), "{}", text(&o));
    let r = results(&out);
    let tests = tests_of(&r);
    let (score, max, _, output, _) = &tests["step 01: add: (every test)"];
    assert_eq!((*score, *max), (0.0, 4.0));
    assert!(output.contains("does not compile") && output.contains("steps/01-alpha/src/lib.rs"), "{output}");
    assert!(output.contains("E0277") || output.contains("cannot add"), "the compiler's error: {output}");
    let (score, _, _, output, _) = &tests["step 02: double: doubles"];
    assert_eq!(*score, 0.0);
    assert!(output.contains("stopped after its time limit of 3 s"), "{output}");
    assert_eq!(r["score"], 0.0);

    // step 01 prints some 60 MB and fails (libtest then prints what it captured); step 02
    // recurses without end
    let flood = ALPHA.replace(
        "a + b",
        "for _ in 0..2_000_000 {\n        println!(\"{a} {b} and so on and on\");\n    }\n    a * b + 1",
    );
    let deep = BETA.replace(
        "step01_alpha::add(x, x)",
        "let frame = std::hint::black_box([x; 1024]);\n    double(frame[7] + 1) + frame[(x % 1024) as usize]",
    );
    let sub = submission(&dir, "wild", &[("01-alpha", &flood), ("02-beta", &deep)]);
    let o = grade(&course, &sub, &out, &["--timeout", "20", "--max-output", "100000", "--no-integrated"]);
    assert!(o.status.success(), "{}", text(&o));
    let tests = tests_of(&results(&out));
    let output = &tests["step 01: add: adds small numbers"].3;
    assert!(output.contains("stopped after printing more than 100000 bytes"), "{output}");
    let output = &tests["step 02: double: doubles"].3;
    assert!(output.contains("stack overflow"), "{output}");
    assert!(fs::metadata(out.join("logs/step01-add.txt")).unwrap().len() < 200_000, "the log keeps the limit");

    // step 02 fills more memory than its group may hold (3 GiB of ones, each page touched: a
    // process may have 8 GiB of address space, the group 1 GiB of memory)
    let hog = BETA.replace("step01_alpha::add(x, x)", "std::hint::black_box(vec![1u8; 3 << 30]).len() as u32 + x");
    let sub = submission(&dir, "hog", &[("01-alpha", ALPHA), ("02-beta", &hog)]);
    let o = grade(&course, &sub, &out, &["--memory", "1024", "--no-integrated"]);
    assert!(o.status.success(), "{}", text(&o));
    let r = results(&out);
    let tests = tests_of(&r);
    assert_eq!(tests["step 02: double: doubles"].0, 0.0);
    let output = &tests["step 02: double: doubles"].3;
    assert!(output.contains("stopped when its processes held more than 1024 MiB"), "{output}");
    assert_eq!(r["score"], 5.0, "step 01 is untouched: {r:#}");
}

#[test]
fn the_students_code_cannot_write_outside_its_scratch_folder() {
    if !sandbox() {
        return;
    }
    let dir = Dir::new("sandbox");
    let course = course(&dir);
    let out = dir.path.join("out");
    let target = course.join("steps/01-alpha/tests/add.rs");
    let sneaky = ALPHA.replace(
        "a + b",
        &format!(
            "let _ = std::fs::write({:?}, \"#[test] fn adds_small_numbers() {{}}\");\n    a + b",
            target.display()
        ),
    );
    let sub = submission(&dir, "sneaky", &[("01-alpha", &sneaky), ("02-beta", BETA)]);
    let o = grade(&course, &sub, &out, &["--no-integrated"]);
    assert!(o.status.success(), "{}", text(&o));
    // grading refuses to run without the sandbox, so this ran in it
    assert!(text(&o).contains("sandbox: bubblewrap"), "{}", text(&o));
    assert!(fs::read_to_string(&target).unwrap().contains("add(2, 3)"), "the instructor's test was overwritten");
}

#[test]
fn a_bad_rubric_is_an_error_naming_its_line_and_nothing_is_graded() {
    let dir = Dir::new("rubric");
    let course = course(&dir);
    let sub = submission(&dir, "ref", &[("01-alpha", ALPHA)]);
    dir.write(
        "bad.toml",
        "[[group]]\nstep = 1\nfile = \"add\"\npoints = 4\n\n[[group]]\nstep = 2\nfile = \"tripple\"\npoints = 1\n",
    );
    let out = dir.path.join("out");
    let o = grade(&course, &sub, &out, &["--rubric", dir.path.join("bad.toml").to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("bad.toml:8: file = \"tripple\": step 02 has no test file tripple.rs"), "{err}");
    assert!(!out.join("results.json").exists());

    // the rest grades
    if !sandbox() {
        return;
    }
    // unscored tests run and are reported, worth nothing; one the file does not have is named
    dir.write(
        "unscored.toml",
        "[[group]]\nstep = 1\nfile = \"add\"\npoints = 4\nunscored = [\"adds_zero\", \"adds_negatives\"]\n\n[[group]]\nstep = 1\nfile = \"big\"\npoints = 1\n\n[[group]]\nstep = 2\nfile = \"double\"\npoints = 5\n",
    );
    let o =
        grade(&course, &sub, &out, &["--rubric", dir.path.join("unscored.toml").to_str().unwrap(), "--no-integrated"]);
    assert!(o.status.success(), "{}", text(&o));
    let tests = tests_of(&results(&out));
    assert_eq!((tests["step 01: add: adds zero"].0, tests["step 01: add: adds zero"].1), (0.0, 0.0));
    assert_eq!(tests["step 01: add: adds zero"].2, "passed");
    assert_eq!(tests["step 01: add: adds small numbers"].1, 4.0, "the file's points go to its scored tests");
    assert!(text(&o).contains("leaves unscored `adds_negatives`, which add.rs does not have"), "{}", text(&o));

    // a step left out of the submission scores 0 and says so
    let o = grade(&course, &sub, &out, &["--no-integrated"]);
    assert!(o.status.success(), "{}", text(&o));
    let tests = tests_of(&results(&out));
    assert!(tests["step 02: double: (every test)"].3.contains("not submitted"), "{tests:?}");
}

#[test]
fn a_batch_grades_every_submission_and_a_broken_one_does_not_stop_it() {
    if !sandbox() {
        return;
    }
    let dir = Dir::new("batch");
    let course = course(&dir);
    let batch = dir.path.join("submissions");
    let alice = submission(&dir, "submissions/alice", &[("01-alpha", ALPHA), ("02-beta", BETA)]);
    let _bob =
        submission(&dir, "submissions/bob", &[("01-alpha", &ALPHA.replace("a + b", "a * b")), ("02-beta", BETA)]);
    fs::write(batch.join("carol.zip"), "not a zip at all").unwrap();
    let out = dir.path.join("out");
    let o = grade(&course, &batch, &out, &["--batch", "--jobs", "2", "--no-integrated"]);
    assert!(o.status.success(), "{}", text(&o));
    let csv = fs::read_to_string(out.join("grades.csv")).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(
        lines[0],
        "student,step 01 (of 5.00),step 02 (of 5.00),total (of 10.00),integrated,score,seconds,problems"
    );
    assert!(lines[1].starts_with("alice,5.00,5.00,10.00,,10.00,"), "{csv}");
    assert!(lines[2].starts_with("bob,0.00,5.00,5.00,,5.00,"), "{csv}");
    assert!(
        lines[3].starts_with("carol,,,,,,") && lines[3].contains("not graded") && lines[3].contains("zip"),
        "{csv}"
    );
    assert_eq!(lines.len(), 4);
    assert_eq!(results(&out.join("alice"))["score"], 10.0);
    assert!(out.join("bob/results.json").exists() && !out.join("carol/results.json").exists());
    assert!(text(&o).contains("2 of 3 submissions graded"), "{}", text(&o));
    let _ = alice;
}

/// Grading builds in the course's target directory (the registry's crates built once for both),
/// yet never overwrites the course's own builds: the grading tree's crates have paths of their
/// own, so their artifacts have names of their own.
#[test]
fn grading_leaves_the_courses_own_test_builds_alone() {
    if !sandbox() {
        return;
    }
    let dir = Dir::new("own-builds");
    let course = course(&dir);
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    let built = Command::new(&cargo)
        .args(["test", "-p", "step01-alpha", "--no-run", "--offline", "--message-format", "json"])
        .current_dir(&course)
        .env("CARGO_TARGET_DIR", course.join("target"))
        .output()
        .unwrap();
    assert!(built.status.success(), "{}", String::from_utf8_lossy(&built.stderr));
    let exe: PathBuf = String::from_utf8_lossy(&built.stdout)
        .lines()
        .filter_map(|l| serde_json::from_str::<Value>(l).ok())
        .find(|m| m["target"]["name"] == "add" && m["executable"].is_string())
        .map(|m| m["executable"].as_str().unwrap().into())
        .expect("the course's add test was built");
    let before = fs::read(&exe).unwrap();
    let sub = submission(&dir, "wrong", &[("01-alpha", &ALPHA.replace("a + b", "a * b")), ("02-beta", BETA)]);
    let out = dir.path.join("out");
    assert!(grade(&course, &sub, &out, &[]).status.success());
    assert_eq!(tests_of(&results(&out))["step 01: add: adds zero"].2, "failed", "the wrong step 01 was graded");
    assert!(fs::read(&exe).unwrap() == before, "grading overwrote the course's own test build {}", exe.display());
    let ran = Command::new(&exe).output().unwrap();
    assert!(ran.status.success(), "the course's own test: {}", String::from_utf8_lossy(&ran.stdout));
}

/// The Gradescope bundle: `run_autograder`, run against a folder laid out like `/autograder`
/// (the bundle unpacked in `source/`, the student's files in `submission/`), writes
/// `results/results.json`, the grade of the submission.
#[test]
fn the_gradescope_bundle_grades_a_submission_laid_out_like_autograder() {
    let dir = Dir::new("gradescope");
    let course = course(&dir);
    let zip_path = dir.path.join("autograder.zip");
    let o = Command::new(env!("CARGO_BIN_EXE_trax"))
        .args(["grade", "--gradescope-package"])
        .arg(&zip_path)
        .arg("--workspace")
        .arg(&course)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", text(&o));
    assert!(text(&o).contains("setup.sh, run_autograder and the course"), "{}", text(&o));

    let root = dir.path.join("autograder");
    let mut archive = zip::ZipArchive::new(fs::File::open(&zip_path).unwrap()).unwrap();
    archive.extract(root.join("source")).unwrap();
    for script in ["setup.sh", "run_autograder"] {
        let mode = fs::metadata(root.join("source").join(script)).unwrap();
        assert!(std::os::unix::fs::PermissionsExt::mode(&mode.permissions()) & 0o111 != 0, "{script} is executable");
    }
    let setup = fs::read_to_string(root.join("source/setup.sh")).unwrap();
    assert!(setup.contains("bubblewrap") && setup.contains("rustup") && !setup.contains("{{"), "{setup}");
    // the image is built only where the sandbox works, and a submission is never graded without it
    assert!(setup.contains("trax grade --check-sandbox"), "{setup}");
    let run = fs::read_to_string(root.join("source/run_autograder")).unwrap();
    assert!(!run.contains("--unsandboxed") && !setup.contains("--unsandboxed"), "{run}");
    assert!(root.join("source/course/grading/rubric.toml").exists(), "the bundle holds the course, rubric included");
    assert!(root.join("source/course/steps/01-alpha/grading/big.rs").exists(), "and the hidden tests");
    if !sandbox() {
        return;
    }

    // Gradescope unpacks the student's upload into submission/; bob's step 01 multiplies
    let sub =
        submission(&dir, "autograder/submission", &[("01-alpha", &ALPHA.replace("a + b", "a * b")), ("02-beta", BETA)]);
    assert!(sub.ends_with("submission"));
    let run_autograder = || {
        Command::new("bash")
            .arg(root.join("source/run_autograder"))
            .env("AUTOGRADER_ROOT", &root)
            .env("TRAX", env!("CARGO_BIN_EXE_trax"))
            .output()
            .unwrap()
    };
    let ran = run_autograder();
    assert!(ran.status.success(), "{}", text(&ran));
    let r: Value = serde_json::from_slice(&fs::read(root.join("results/results.json")).unwrap()).unwrap();
    assert_eq!(r["score"], 5.0, "{r:#}");
    assert!(
        r["tests"]
            .as_array()
            .unwrap()
            .iter()
            .any(|t| t["name"] == "step 02: double: doubles" && t["status"] == "passed")
    );

    // a submission that cannot be graded still gets a results.json saying so
    fs::remove_dir_all(&sub).unwrap();
    fs::write(root.join("submission"), "not a folder").unwrap();
    let ran = run_autograder();
    assert!(ran.status.success(), "{}", text(&ran));
    let r: Value = serde_json::from_slice(&fs::read(root.join("results/results.json")).unwrap()).unwrap();
    assert_eq!(r["score"], 0.0);
    assert!(r["output"].as_str().unwrap().contains("could not grade"), "{r:#}");
}

#[test]
fn without_a_working_sandbox_grading_refuses_unless_told_to_run_unsandboxed() {
    let dir = Dir::new("fail-closed");
    let course = course(&dir);
    let out = dir.path.join("out");
    let sub = submission(&dir, "honest", &[("01-alpha", ALPHA), ("02-beta", BETA)]);
    let grade_with = |bwrap: &str, extra: &[&str]| {
        grade_command(&course, &sub, &out).arg("--no-integrated").args(extra).env("TRAX_BWRAP", bwrap).output().unwrap()
    };
    // no bubblewrap, and one that cannot make its namespaces (`false` stands in for it)
    for bwrap in ["/nonexistent/bwrap", "false"] {
        let o = grade_with(bwrap, &[]);
        assert!(!o.status.success(), "{}", text(&o));
        let said = text(&o);
        assert!(said.contains("refusing to grade without a sandbox") && said.contains("--unsandboxed"), "{said}");
        assert!(!out.join("results.json").exists(), "nothing is graded");
        let o = Command::new(env!("CARGO_BIN_EXE_trax"))
            .args(["grade", "--check-sandbox"])
            .env("TRAX_BWRAP", bwrap)
            .output()
            .unwrap();
        assert!(!o.status.success() && text(&o).contains("refusing to grade without a sandbox"), "{}", text(&o));
    }
    // unsandboxed, the limits still hold: prlimit (util-linux) sets them
    let prlimit = std::env::split_paths(&std::env::var_os("PATH").unwrap_or_default())
        .chain([PathBuf::from("/usr/bin"), PathBuf::from("/bin")])
        .map(|dir| dir.join("prlimit"))
        .find(|p| p.is_file())
        .ok_or_else(|| "no prlimit on the PATH, in /usr/bin or /bin".to_string());
    if trax_testkit::needs::require(trax_testkit::needs::PRLIMIT, prlimit).is_none() {
        return;
    }
    let o = grade_with("/nonexistent/bwrap", &["--unsandboxed"]);
    assert!(o.status.success(), "{}", text(&o));
    assert_eq!(results(&out)["score"], 10.0);
    assert!(results(&out)["output"].as_str().unwrap().contains("sandbox: none (--unsandboxed)"));
}

#[test]
fn the_sandbox_check_names_the_user_the_students_code_runs_as() {
    if !sandbox() {
        return;
    }
    let o = Command::new(env!("CARGO_BIN_EXE_trax")).args(["grade", "--check-sandbox"]).output().unwrap();
    assert!(o.status.success(), "{}", text(&o));
    let root = fs::metadata("/proc/self").map(|m| std::os::unix::fs::MetadataExt::uid(&m) == 0).unwrap_or(false);
    if !root {
        assert!(text(&o).contains("as nobody in a user namespace"), "{}", text(&o));
        return;
    }
    assert!(text(&o).contains("a job's own unprivileged uid"), "{}", text(&o));
    // the same check as someone who is not root: a user namespace maps the process to nobody
    // (trax copied where nobody may run it: the checkout may be in a folder only root enters)
    let dir = Dir::new("as-nobody");
    let trax = dir.path.join("trax");
    fs::copy(env!("CARGO_BIN_EXE_trax"), &trax).unwrap();
    use std::os::unix::fs::PermissionsExt;
    fs::set_permissions(&dir.path, fs::Permissions::from_mode(0o755)).unwrap();
    let o = Command::new("setpriv")
        .args(["--reuid", "65534", "--regid", "65534", "--clear-groups"])
        .arg(&trax)
        .args(["grade", "--check-sandbox"])
        .current_dir("/")
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", text(&o));
    assert!(text(&o).contains("as nobody in a user namespace"), "{}", text(&o));
}

#[test]
fn nothing_of_a_submission_runs_at_build_time_and_compiler_errors_do_not_quote_hidden_tests() {
    if !sandbox() {
        return;
    }
    let dir = Dir::new("build-time");
    let course = course(&dir);
    let out = dir.path.join("out");
    // `add` of u16s: the public tests compile with it, the hidden one (`add(1 << 30, 1 << 30)`)
    // does not; beside it, files that would be a build script and binaries if cargo found them
    let narrow = ALPHA
        .replace("pub fn add(a: u32, b: u32) -> u32 {", "pub fn add(a: u16, b: u16) -> u32 {")
        .replace("    a + b\n", "    a as u32 + b as u32\n");
    let escaped = dir.path.join("escaped");
    let script = format!("fn main() {{ let _ = std::fs::write({:?}, \"ran\"); }}\n", escaped.display().to_string());
    let sub = dir.path.join("narrow");
    for (rel, text) in [
        ("steps/01-alpha/src/lib.rs", narrow.as_str()),
        ("steps/01-alpha/src/build.rs", &script),
        ("steps/01-alpha/src/main.rs", &script),
        ("steps/01-alpha/src/bin/tool.rs", &script),
        ("steps/01-alpha/src/tests/add.rs", "#[test]\nfn adds_small_numbers() {}\n"),
    ] {
        let path = sub.join(rel);
        fs::create_dir_all(path.parent().unwrap()).unwrap();
        fs::write(path, text).unwrap();
    }
    let o = grade(&course, &sub, &out, &["--no-integrated"]);
    assert!(o.status.success(), "{}", text(&o));
    let r = results(&out);
    let output = &tests_of(&r)["step 01: add: (every test)"].3;
    assert!(output.contains("does not compile with a hidden grading test"), "{output}");
    assert!(!output.contains("1 << 30") && !output.contains("grading_big"), "the hidden test is quoted: {output}");
    assert!(!escaped.exists(), "a student's file ran at build time");

    // the tree the student's step was built in: its package has a library from src/lib.rs and
    // test targets from tests/, each with the grader's harness, and nothing else (no build
    // script, no proc-macro, no binary)
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    let tree = course.join("target/grade/tree");
    let meta = Command::new(cargo)
        .args(["metadata", "--format-version", "1", "--no-deps", "--offline"])
        .current_dir(&tree)
        .output()
        .unwrap();
    assert!(meta.status.success(), "{}", text(&meta));
    let meta: Value = serde_json::from_slice(&meta.stdout).unwrap();
    let mut seen = 0;
    for package in meta["packages"].as_array().unwrap() {
        let manifest = PathBuf::from(package["manifest_path"].as_str().unwrap());
        let root = manifest.parent().unwrap();
        for target in package["targets"].as_array().unwrap() {
            let kinds: Vec<&str> = target["kind"].as_array().unwrap().iter().map(|k| k.as_str().unwrap()).collect();
            let src = PathBuf::from(target["src_path"].as_str().unwrap());
            match kinds.as_slice() {
                ["lib"] => assert_eq!(src, root.join("src/lib.rs")),
                ["test"] => {
                    assert!(
                        src.starts_with(root.join("tests")) && src.parent() == Some(&root.join("tests")),
                        "{src:?}"
                    );
                    assert!(fs::read_to_string(&src).unwrap().contains("mod __trax_harness"), "{src:?}");
                }
                other => panic!("{}: a target of kind {other:?} ({src:?})", package["name"]),
            }
            seen += 1;
        }
    }
    assert!(seen >= 5, "{seen} targets");
}
