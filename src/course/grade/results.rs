//! What grading writes: `results.json` in Gradescope's autograder format
//! (<https://gradescope-autograders.readthedocs.io/en/latest/specs/>: `score`,
//! `execution_time`, `output`, and `tests`, each with `name`, `number`, `score`, `max_score`,
//! `status`, `output`, `visibility`), and the summary `trax grade` prints.

use std::fmt::Write as _;
use std::path::Path;

use serde::Serialize;

use super::rubric::{Integrated, Visibility};
use super::{Graded, StepResult};
use crate::error::{Error, Result};

#[derive(Serialize)]
struct Results {
    score: f64,
    execution_time: u64,
    output: String,
    tests: Vec<Test>,
}

#[derive(Serialize)]
struct Test {
    name: String,
    number: String,
    score: f64,
    max_score: f64,
    status: &'static str,
    output: String,
    visibility: Visibility,
}

/// Scores are written to 1e-6, so that thirds of a point add up the same way every time.
fn round(x: f64) -> f64 {
    (x * 1e6).round() / 1e6
}

/// The Gradescope results of `graded`: every test of the run that is scored, then, worth
/// nothing, one line per test file of the run that is reported beside it.
fn gradescope(graded: &Graded) -> Results {
    let (scored, beside, beside_name) = match (&graded.rubric.integrated, &graded.integrated) {
        (Integrated::Score, Some(run)) => (run, Some(&graded.per_step), "per step"),
        (_, run) => (&graded.per_step, run.as_ref(), "integrated"),
    };
    let mut tests = Vec::new();
    for step in scored {
        for (g, group) in step.groups.iter().enumerate() {
            for (k, t) in group.tests.iter().enumerate() {
                tests.push(Test {
                    name: t.name.clone(),
                    number: format!("{}.{}.{}", step.number, g + 1, k + 1),
                    score: round(t.score),
                    max_score: round(t.max_score),
                    status: if t.passed { "passed" } else { "failed" },
                    output: t.output.clone(),
                    visibility: group.group.visibility,
                });
            }
        }
    }
    if let Some(run) = beside {
        for step in run {
            for group in &step.groups {
                let passed = group.tests.iter().filter(|t| t.passed).count();
                tests.push(Test {
                    name: format!(
                        "{beside_name} run, step {:02}: {} ({} of {} pass)",
                        step.number,
                        group.group.file,
                        passed,
                        group.tests.len()
                    ),
                    number: format!("{beside_name} {}", step.number),
                    score: 0.0,
                    max_score: 0.0,
                    status: if passed == group.tests.len() { "passed" } else { "failed" },
                    output: group.problem.clone().unwrap_or_default(),
                    visibility: group.group.visibility,
                });
            }
        }
    }
    Results {
        score: round(graded.score()),
        execution_time: graded.seconds.round() as u64,
        output: overview(graded),
        tests,
    }
}

/// The grade step by step, for the top of the report and the terminal.
fn overview(graded: &Graded) -> String {
    let mut out = String::new();
    let _ = writeln!(out, "{}", graded.sandbox);
    let row = |out: &mut String, s: &StepResult, other: Option<&StepResult>| {
        let _ = write!(out, "step {:02} {:<22} {:>7.2} of {:>6.2}", s.number, s.name, s.score(), s.max_score());
        if let Some(o) = other {
            let _ = write!(out, "   integrated {:>7.2}", o.score());
        }
        if let Some(p) = &s.problem {
            let _ = write!(out, "   {}", p.lines().next().unwrap_or(""));
        } else {
            let troubled: Vec<String> = s
                .groups
                .iter()
                .filter_map(|g| g.problem.as_ref().map(|p| format!("{}: {}", g.group.file, p)))
                .collect();
            if !troubled.is_empty() {
                let _ = write!(out, "   {}", troubled.join("; "));
            }
        }
        let _ = writeln!(out);
    };
    for (k, s) in graded.per_step.iter().enumerate() {
        row(&mut out, s, graded.integrated.as_ref().and_then(|run| run.get(k)));
    }
    let total: f64 = graded.per_step.iter().map(StepResult::score).sum();
    let _ = write!(out, "total (step by step) {:.2} of {:.2}", total, graded.rubric.total());
    if let Some(run) = &graded.integrated {
        let _ = write!(out, "; integrated {:.2}", run.iter().map(StepResult::score).sum::<f64>());
    }
    let counted = match graded.rubric.integrated {
        Integrated::Score if graded.integrated.is_some() => "the integrated run",
        _ => "step by step",
    };
    let _ = writeln!(out, "; the score counts {counted}: {:.2}", graded.score());
    if !graded.ignored.is_empty() {
        let _ = writeln!(
            out,
            "ignored (only steps/*/src/** is graded): {}",
            graded.ignored.iter().take(20).cloned().collect::<Vec<_>>().join(", ")
        );
        if graded.ignored.len() > 20 {
            let _ = writeln!(out, "  and {} more", graded.ignored.len() - 20);
        }
    }
    for (file, why) in graded.refused.iter().take(20) {
        let _ = writeln!(out, "refused: {file}: {why}");
    }
    if graded.refused.len() > 20 {
        let _ = writeln!(out, "  and {} more refused", graded.refused.len() - 20);
    }
    for step in &graded.per_step {
        if let Some(p) = &step.problem
            && p.contains('\n')
        {
            let _ = writeln!(out, "\nstep {:02}: {p}", step.number);
        }
    }
    out
}

/// Writes `DIR/results.json` (through a temporary file and a rename).
pub fn write(graded: &Graded, dir: &Path) -> Result<()> {
    let json = serde_json::to_string_pretty(&gradescope(graded)).map_err(|e| Error::failed(e.to_string()))?;
    let path = dir.join("results.json");
    let tmp = dir.join(".results.json.tmp");
    std::fs::write(&tmp, json + "\n").map_err(|e| Error::failed(format!("{}: {e}", tmp.display())))?;
    std::fs::rename(&tmp, &path).map_err(|e| Error::failed(format!("{}: {e}", path.display())))?;
    Ok(())
}

/// Writes everything a graded submission gives: `results.json` and `report.html`.
pub fn write_all(graded: &Graded, dir: &Path) -> Result<()> {
    write(graded, dir)?;
    super::report::write(graded, dir)
}

/// What `trax grade` prints.
pub fn summary(graded: &Graded, dir: &Path) -> String {
    let mut out = overview(graded);
    for step in &graded.per_step {
        let build = step.build_seconds;
        let _ = writeln!(
            out,
            "  step {:02}: build {build:.1} s, tests {:.1} s{}",
            step.number,
            step.test_seconds,
            graded
                .integrated
                .as_ref()
                .and_then(|r| r.iter().find(|s| s.number == step.number))
                .map(|s| format!("; integrated build {:.1} s, tests {:.1} s", s.build_seconds, s.test_seconds))
                .unwrap_or_default()
        );
    }
    let _ = writeln!(
        out,
        "graded in {:.1} s; wrote {} and {}",
        graded.seconds,
        dir.join("results.json").display(),
        dir.join("report.html").display()
    );
    out
}
