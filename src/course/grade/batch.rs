//! `trax grade --batch SUBMISSIONS/ --out DIR [--jobs N]`: every sub-folder (or `.zip`) of
//! SUBMISSIONS graded as one student's, into `DIR/NAME/`, and `DIR/grades.csv` with a row a
//! student. A submission that cannot be read or graded gets a row saying why; the batch goes on.
//! `--jobs N` grades N students at once, each job in a grading tree of its own (the builds share
//! the target directory, so cargo takes them one at a time; the tests run side by side).

use std::fmt::Write as _;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

use super::{Graded, Setup, StepResult, results};
use crate::error::{Error, Result};

/// One student's line of `grades.csv`.
#[derive(Clone, Debug, PartialEq)]
pub struct Row {
    pub student: String,
    /// Per step of the course, its score in the per-step run; `None` if grading failed.
    pub steps: Vec<Option<f64>>,
    pub total: Option<f64>,
    pub integrated: Option<f64>,
    /// The score as the rubric counts it.
    pub score: Option<f64>,
    pub seconds: f64,
    /// What went wrong, `; `-separated: a step that does not compile, a group that timed out,
    /// a submission that could not be read.
    pub problems: String,
}

/// The submissions of a batch folder: its sub-folders and `.zip` files, by name.
pub fn submissions(dir: &Path) -> Result<Vec<(String, PathBuf)>> {
    let entries = std::fs::read_dir(dir).map_err(|e| Error::input(format!("{}: {e}", dir.display())))?;
    let mut found: Vec<(String, PathBuf)> = entries
        .flatten()
        .filter_map(|e| {
            let path = e.path();
            let name = e.file_name().to_string_lossy().into_owned();
            if name.starts_with('.') {
                return None;
            }
            if path.is_dir() {
                Some((name, path))
            } else if path.extension().is_some_and(|x| x.eq_ignore_ascii_case("zip")) {
                Some((path.file_stem()?.to_string_lossy().into_owned(), path))
            } else {
                None
            }
        })
        .collect();
    found.sort();
    if found.is_empty() {
        return Err(Error::input(format!("{}: no submissions (sub-folders or .zip files) in it", dir.display())));
    }
    for pair in found.windows(2) {
        if pair[0].0 == pair[1].0 {
            return Err(Error::input(format!(
                "{} and {}: two submissions of the same name",
                pair[0].1.display(),
                pair[1].1.display()
            )));
        }
    }
    Ok(found)
}

/// Grades every submission of `dir` into `out`, `jobs` at a time; returns the rows, by name.
pub fn grade_all(setup: &Setup, dir: &Path, out: &Path, jobs: usize) -> Result<Vec<Row>> {
    let found = submissions(dir)?;
    std::fs::create_dir_all(out).map_err(|e| Error::failed(format!("{}: {e}", out.display())))?;
    let next = AtomicUsize::new(0);
    let rows: Mutex<Vec<Row>> = Mutex::new(Vec::new());
    let jobs = jobs.clamp(1, found.len());
    std::thread::scope(|scope| {
        for job in 0..jobs {
            let (found, next, rows) = (&found, &next, &rows);
            scope.spawn(move || {
                let tree = setup.work.join(format!("tree-{}", job + 1));
                let prefix = if job == 0 {
                    super::TREE_PREFIX.to_string()
                } else {
                    format!("{}-{}", super::TREE_PREFIX, job + 1)
                };
                loop {
                    let k = next.fetch_add(1, Ordering::Relaxed);
                    let Some((name, path)) = found.get(k) else { break };
                    let started = Instant::now();
                    let student_out = out.join(name);
                    // a bug of ours in one submission must not take the batch down either
                    let graded = catch_unwind(AssertUnwindSafe(|| setup.grade(path, &student_out, &tree, &prefix)))
                        .unwrap_or_else(|_| Err(Error::failed("the grader panicked on this submission")));
                    let row = match graded.and_then(|g| results::write_all(&g, &student_out).map(|()| g)) {
                        Ok(g) => row_of(name, &g, started.elapsed().as_secs_f64()),
                        Err(e) => Row {
                            student: name.clone(),
                            steps: vec![None; setup.steps.len()],
                            total: None,
                            integrated: None,
                            score: None,
                            seconds: started.elapsed().as_secs_f64(),
                            problems: format!("not graded: {}", e.message.lines().next().unwrap_or("")),
                        },
                    };
                    eprintln!("graded {name}: {}", row.score.map_or("not graded".into(), |s| format!("{s:.2}")));
                    rows.lock().unwrap_or_else(|e| e.into_inner()).push(row);
                }
            });
        }
    });
    let mut rows = rows.into_inner().unwrap_or_else(|e| e.into_inner());
    rows.sort_by(|a, b| a.student.cmp(&b.student));
    write_csv(&rows, setup, &out.join("grades.csv"))?;
    Ok(rows)
}

fn row_of(name: &str, g: &Graded, seconds: f64) -> Row {
    let mut problems = Vec::new();
    for step in &g.per_step {
        if let Some(p) = &step.problem {
            problems.push(format!("step {:02}: {}", step.number, p.lines().next().unwrap_or("")));
        }
        for group in &step.groups {
            if let (Some(p), None) = (&group.problem, &step.problem) {
                problems.push(format!("step {:02} {}: {p}", step.number, group.group.file));
            }
        }
    }
    Row {
        student: name.to_string(),
        steps: g.per_step.iter().map(|s| Some(s.score())).collect(),
        total: Some(g.per_step.iter().map(StepResult::score).sum()),
        integrated: g.integrated.as_ref().map(|run| run.iter().map(StepResult::score).sum()),
        score: Some(g.score()),
        seconds,
        problems: problems.join("; "),
    }
}

/// A CSV field, quoted when it holds a comma, a quote or a line break.
fn field(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) { format!("\"{}\"", s.replace('"', "\"\"")) } else { s.to_string() }
}

fn number(x: Option<f64>) -> String {
    x.map_or_else(String::new, |x| format!("{x:.2}"))
}

/// `grades.csv`: a header, then a row a student.
pub fn csv(rows: &[Row], setup: &Setup) -> String {
    let mut out = String::from("student");
    for step in &setup.steps {
        let _ = write!(out, ",step {:02} (of {:.2})", step.number, setup.rubric.step_total(step.number));
    }
    let _ = writeln!(out, ",total (of {:.2}),integrated,score,seconds,problems", setup.rubric.total());
    for r in rows {
        out.push_str(&field(&r.student));
        for s in &r.steps {
            let _ = write!(out, ",{}", number(*s));
        }
        let _ = writeln!(
            out,
            ",{},{},{},{:.1},{}",
            number(r.total),
            number(r.integrated),
            number(r.score),
            r.seconds,
            field(&r.problems)
        );
    }
    out
}

fn write_csv(rows: &[Row], setup: &Setup, path: &Path) -> Result<()> {
    let tmp = path.with_extension("csv.tmp");
    std::fs::write(&tmp, csv(rows, setup)).map_err(|e| Error::failed(format!("{}: {e}", tmp.display())))?;
    std::fs::rename(&tmp, path).map_err(|e| Error::failed(format!("{}: {e}", path.display())))
}

/// What `trax grade --batch` prints.
pub fn summary(rows: &[Row], out: &Path, seconds: f64) -> String {
    let graded = rows.iter().filter(|r| r.score.is_some()).count();
    let mut s = String::new();
    for r in rows {
        let _ = writeln!(
            s,
            "{:<24} {:>8}  {:.1} s  {}",
            r.student,
            r.score.map_or("-".into(), |x| format!("{x:.2}")),
            r.seconds,
            r.problems
        );
    }
    let _ = writeln!(
        s,
        "{graded} of {} submissions graded in {seconds:.1} s; wrote {}",
        rows.len(),
        out.join("grades.csv").display()
    );
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csv_fields_with_commas_quotes_and_lines_are_quoted() {
        assert_eq!(field("alice"), "alice");
        assert_eq!(field("a, b"), "\"a, b\"");
        assert_eq!(field("say \"hi\"\nthere"), "\"say \"\"hi\"\"\nthere\"");
    }

    #[test]
    fn a_batch_folder_lists_folders_and_zips_by_name() {
        let dir = std::env::temp_dir().join(format!("trax-batch-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(dir.join("bob")).unwrap();
        std::fs::create_dir_all(dir.join(".hidden")).unwrap();
        std::fs::write(dir.join("alice.zip"), "").unwrap();
        std::fs::write(dir.join("notes.txt"), "").unwrap();
        let names: Vec<String> = submissions(&dir).unwrap().into_iter().map(|(n, _)| n).collect();
        assert_eq!(names, ["alice", "bob"]);
        std::fs::write(dir.join("bob.zip"), "").unwrap();
        let e = submissions(&dir).unwrap_err().message;
        assert!(e.contains("two submissions of the same name"), "{e}");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
