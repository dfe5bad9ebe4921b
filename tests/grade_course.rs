//! `trax grade` on the course itself: the reference solutions score full marks, per step and in
//! the integrated run; submissions made from them by one edit each
//! (`catalogue/graded/submissions.toml`) lose points in their own step and in no other if the
//! edit is a mistake, and score full marks if it is an alternative correct solution; the
//! untouched student release scores nothing.
//!
//! Grading builds the steps in a grading tree of its own, so this is the costliest test of the
//! command (a minute or two per submission on a 2-core machine). CI grades the reference and
//! the submissions marked `ci = true`; `TRAX_GRADE_CATALOGUE=all` grades every one. Grading
//! needs the bubblewrap sandbox: without it the test says `SKIPPED`, or fails when `CI` is set
//! ([`small_course::sandbox`]).

use std::collections::BTreeMap;
use std::fs;
use std::path::{Path, PathBuf};
use std::process::Command;

use serde::Deserialize;
use serde_json::Value;

mod small_course;
mod support;

const ROOT: &str = env!("CARGO_MANIFEST_DIR");

#[derive(Deserialize)]
struct Catalogue {
    submission: Vec<Edit>,
}

#[derive(Deserialize)]
struct Edit {
    name: String,
    kind: String,
    step: u32,
    #[serde(default)]
    ci: bool,
    file: String,
    find: String,
    replace: String,
}

/// A submission: every step's `src/` of the reference, with `edit` made.
fn submission(dir: &Path, edit: Option<&Edit>) -> PathBuf {
    let _ = fs::remove_dir_all(dir);
    for step in fs::read_dir(Path::new(ROOT).join("steps")).unwrap().flatten() {
        let src = step.path().join("src");
        if src.is_dir() {
            copy_dir(&src, &dir.join("steps").join(step.file_name()).join("src"));
        }
    }
    if let Some(edit) = edit {
        let path = dir.join(&edit.file);
        let text = fs::read_to_string(&path).unwrap();
        assert_eq!(text.matches(&edit.find).count(), 1, "{}: `find` must occur once in {}", edit.name, edit.file);
        fs::write(&path, text.replace(&edit.find, &edit.replace)).unwrap();
    }
    dir.to_path_buf()
}

fn copy_dir(from: &Path, to: &Path) {
    fs::create_dir_all(to).unwrap();
    for entry in fs::read_dir(from).unwrap().flatten() {
        let path = entry.path();
        if path.is_dir() {
            copy_dir(&path, &to.join(entry.file_name()));
        } else {
            fs::copy(&path, to.join(entry.file_name())).unwrap();
        }
    }
}

/// Grades `submission`; returns each step's (score, max) in the per-step run and the integrated
/// run's total, if it ran.
fn grade(submission: &Path, out: &Path, integrated: bool) -> (BTreeMap<u32, (f64, f64)>, Option<f64>, String) {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_trax"));
    cmd.arg("grade").arg(submission).arg("--out").arg(out).arg("--workspace").arg(ROOT);
    cmd.arg("--work-dir").arg(Path::new(ROOT).join("target/grade-catalogue"));
    if !integrated {
        cmd.arg("--no-integrated");
    }
    let o = cmd.output().unwrap();
    let printed = format!("{}{}", String::from_utf8_lossy(&o.stdout), String::from_utf8_lossy(&o.stderr));
    assert!(o.status.success(), "trax grade {}: {printed}", submission.display());
    let results: Value = serde_json::from_slice(&fs::read(out.join("results.json")).unwrap()).unwrap();
    let mut steps: BTreeMap<u32, (f64, f64)> = BTreeMap::new();
    for t in results["tests"].as_array().unwrap() {
        let name = t["name"].as_str().unwrap();
        let Some(step) = name.strip_prefix("step ").and_then(|r| r.get(..2)).and_then(|n| n.parse().ok()) else {
            continue;
        };
        let e = steps.entry(step).or_default();
        e.0 += t["score"].as_f64().unwrap();
        e.1 += t["max_score"].as_f64().unwrap();
    }
    let integrated = printed
        .lines()
        .find_map(|l| l.split("; integrated ").nth(1))
        .and_then(|r| r.split(';').next())
        .and_then(|n| n.trim().parse().ok());
    (steps, integrated, printed)
}

fn full(steps: &BTreeMap<u32, (f64, f64)>, step: u32) -> bool {
    steps.get(&step).is_some_and(|&(s, m)| (s - m).abs() < 1e-9 && m > 0.0)
}

#[test]
fn the_reference_scores_full_marks_and_each_catalogued_edit_is_judged_in_its_own_step() {
    if !small_course::sandbox() {
        return;
    }
    let scratch = Path::new(ROOT).join("target/grade-catalogue/submissions");
    let out = Path::new(ROOT).join("target/grade-catalogue/out");

    let reference = submission(&scratch.join("reference"), None);
    let (steps, integrated, printed) = grade(&reference, &out, true);
    assert_eq!(steps.len(), 6, "{printed}");
    for step in 1..=6 {
        assert!(full(&steps, step), "the reference loses points in step {step:02}: {steps:?}\n{printed}");
    }
    let total: f64 = steps.values().map(|s| s.1).sum();
    assert_eq!(integrated, Some(total), "the integrated run of the reference: {printed}");

    // the release, untouched: every student function todo!(), every step 0 (tests of the code
    // a step gives are worth nothing in the rubric)
    let release = scratch.join("release");
    let _ = fs::remove_dir_all(&release);
    let made = Command::new(env!("CARGO_BIN_EXE_trax"))
        .args(["release", "--out"])
        .arg(&release)
        .arg("--workspace")
        .arg(ROOT)
        .output()
        .unwrap();
    assert!(made.status.success(), "{}", String::from_utf8_lossy(&made.stderr));
    let (steps, _, printed) = grade(&release, &out, false);
    for (step, (score, max)) in &steps {
        assert!(
            *score == 0.0 && *max > 0.0,
            "the untouched release scores {score} of {max} in step {step:02}\n{printed}"
        );
    }

    let catalogue: Catalogue =
        toml::from_str(&fs::read_to_string(Path::new(ROOT).join("catalogue/graded/submissions.toml")).unwrap())
            .unwrap();
    let all = std::env::var("TRAX_GRADE_CATALOGUE").is_ok_and(|v| v == "all");
    for edit in catalogue.submission.iter().filter(|e| all || e.ci) {
        let dir = submission(&scratch.join(edit.name.replace(|c: char| !c.is_alphanumeric(), "-")), Some(edit));
        let (steps, _, printed) = grade(&dir, &out, false);
        println!("{} ({}, step {:02}): {steps:?}", edit.name, edit.kind, edit.step);
        for step in 1..=6 {
            let expect_full = edit.kind == "alternative" || step != edit.step;
            assert_eq!(
                full(&steps, step),
                expect_full,
                "{} ({}): step {step:02} scores {:?}; expected {}\n{printed}",
                edit.name,
                edit.kind,
                steps.get(&step),
                if expect_full { "full marks" } else { "a loss" }
            );
        }
    }
}
