//! The rubric: how many points each test file of each step is worth, and who sees its results
//! when. A TOML file (the course ships `grading/rubric.toml`):
//!
//! ```toml
//! # what the run with all of the student's own steps counts for: "report" (shown beside the
//! # per-step grades) or "score" (it is the grade)
//! integrated = "report"
//!
//! [[group]]
//! step = 4
//! file = "warps"             # steps/04-.../tests/warps.rs, or steps/04-.../grading/warps.rs
//! points = 6                 # shared evenly by the file's tests
//! visibility = "visible"     # Gradescope's: visible, hidden, after_due_date, after_published
//! unscored = ["ao_settings_follow_the_scene_size"]   # tests of given code: run, worth nothing
//! ```
//!
//! Every mistake is an error naming the rubric's line: a key it does not know, a step or a test
//! file the course does not have, a file listed twice, points that are negative or not a number.

use std::path::{Path, PathBuf};

use serde::Deserialize;
use toml::Spanned;

use crate::error::{Error, Result};

/// Who sees a test's result, and when (Gradescope's `visibility`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Visibility {
    Visible,
    Hidden,
    AfterDueDate,
    AfterPublished,
}

impl Visibility {
    fn parse(s: &str) -> Option<Visibility> {
        Some(match s {
            "visible" => Visibility::Visible,
            "hidden" => Visibility::Hidden,
            "after_due_date" => Visibility::AfterDueDate,
            "after_published" => Visibility::AfterPublished,
            _ => return None,
        })
    }
}

/// What the integrated run (every step the student's own) counts for.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Integrated {
    /// Reported beside the per-step grades; the per-step grades are the score.
    Report,
    /// The score; the per-step grades are reported beside it.
    Score,
}

/// One test file of a step and its points.
#[derive(Clone, Debug, PartialEq)]
pub struct Group {
    pub step: u32,
    /// The test file's name without `.rs`.
    pub file: String,
    /// Whether it is a hidden grading test (`grading/`) rather than a public one (`tests/`).
    pub hidden_test: bool,
    pub points: f64,
    pub visibility: Visibility,
    /// Tests of the file that are run and reported but worth nothing: they test code the step
    /// gives, which passes before the student writes a line.
    pub unscored: Vec<String>,
    /// The rubric's line, for messages.
    pub line: usize,
}

/// A rubric, checked against the course.
#[derive(Clone, Debug, PartialEq)]
pub struct Rubric {
    pub integrated: Integrated,
    pub groups: Vec<Group>,
    /// Test files of the course the rubric gives no points (reported, worth nothing).
    pub unlisted: Vec<String>,
}

impl Rubric {
    pub fn total(&self) -> f64 {
        self.groups.iter().map(|g| g.points).sum()
    }

    pub fn step_total(&self, step: u32) -> f64 {
        self.groups.iter().filter(|g| g.step == step).map(|g| g.points).sum()
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawRubric {
    integrated: Option<Spanned<String>>,
    #[serde(default)]
    group: Vec<Spanned<RawGroup>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawGroup {
    step: Spanned<i64>,
    file: Spanned<String>,
    points: Spanned<f64>,
    visibility: Option<Spanned<String>>,
    #[serde(default)]
    unscored: Vec<String>,
}

/// A step's test files, as the course has them: `(step, dir under steps/, public files,
/// grading files)`, each file's name without `.rs`.
#[derive(Clone, Debug, Default)]
pub struct CourseTests {
    pub steps: Vec<StepTests>,
}

#[derive(Clone, Debug, Default)]
pub struct StepTests {
    pub number: u32,
    pub dir_name: String,
    pub public: Vec<String>,
    pub grading: Vec<String>,
}

impl CourseTests {
    /// The test files of every step of `workspace`: `tests/*.rs` and `grading/*.rs`.
    pub fn read(workspace: &Path) -> Result<CourseTests> {
        let mut steps = Vec::new();
        for step in super::super::check::steps(workspace)? {
            let dir = workspace.join(step.dir());
            steps.push(StepTests {
                number: step.number,
                dir_name: step.dir_name.clone(),
                public: rust_files(&dir.join("tests")),
                grading: rust_files(&dir.join("grading")),
            });
        }
        Ok(CourseTests { steps })
    }

    pub fn step(&self, number: u32) -> Option<&StepTests> {
        self.steps.iter().find(|s| s.number == number)
    }
}

fn rust_files(dir: &Path) -> Vec<String> {
    let mut files: Vec<String> = std::fs::read_dir(dir)
        .into_iter()
        .flatten()
        .flatten()
        .filter(|e| e.file_type().is_ok_and(|t| t.is_file()))
        .filter_map(|e| e.file_name().to_str().and_then(|n| n.strip_suffix(".rs")).map(str::to_string))
        .collect();
    files.sort();
    files
}

/// The 1-based line of byte `offset` in `text` (the manifests' messages name it).
pub(crate) fn line_of(text: &str, offset: usize) -> usize {
    text[..offset.min(text.len())].bytes().filter(|&b| b == b'\n').count() + 1
}

/// Reads the rubric at `path` and checks it against `course`.
pub fn read(path: &Path, course: &CourseTests) -> Result<Rubric> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::input(format!("{}: {e}", path.display())))?;
    parse(&text, path, course)
}

/// Parses a rubric's text; `path` names it in messages.
pub fn parse(text: &str, path: &Path, course: &CourseTests) -> Result<Rubric> {
    let at = |offset: usize, message: String| {
        Error::input(format!("{}:{}: {message}", path.display(), line_of(text, offset)))
    };
    let raw: RawRubric = toml::from_str(text).map_err(|e| {
        let offset = e.span().map_or(0, |s| s.start);
        at(offset, e.message().trim().to_string())
    })?;
    let integrated = match &raw.integrated {
        None => Integrated::Report,
        Some(s) => match s.get_ref().as_str() {
            "report" => Integrated::Report,
            "score" => Integrated::Score,
            other => {
                return Err(at(s.span().start, format!("integrated = \"{other}\": expected \"report\" or \"score\"")));
            }
        },
    };
    let mut groups: Vec<Group> = Vec::new();
    for g in &raw.group {
        let line = line_of(text, g.span().start);
        let g = g.get_ref();
        let step_number = *g.step.get_ref();
        let known: Vec<String> = course.steps.iter().map(|s| s.number.to_string()).collect();
        let Some(step) = u32::try_from(step_number).ok().and_then(|n| course.step(n)) else {
            return Err(at(
                g.step.span().start,
                format!("step = {step_number}: the course has no such step (its steps: {})", known.join(", ")),
            ));
        };
        let file = g.file.get_ref().trim_end_matches(".rs").to_string();
        let hidden_test = if step.public.contains(&file) {
            false
        } else if step.grading.contains(&file) {
            true
        } else {
            let mut files: Vec<&str> = step.public.iter().chain(&step.grading).map(String::as_str).collect();
            files.sort();
            return Err(at(
                g.file.span().start,
                format!(
                    "file = \"{file}\": step {:02} has no test file {file}.rs in tests/ or grading/ (it has: {})",
                    step.number,
                    files.join(", ")
                ),
            ));
        };
        if let Some(first) = groups.iter().find(|o| o.step == step.number && o.file == file) {
            return Err(at(
                g.file.span().start,
                format!("step {:02}'s {file}.rs is in the rubric twice (first at line {})", step.number, first.line),
            ));
        }
        let points = *g.points.get_ref();
        if !(points.is_finite() && points >= 0.0) {
            return Err(at(g.points.span().start, format!("points = {points}: expected a number, 0 or more")));
        }
        let visibility = match &g.visibility {
            None => Visibility::Visible,
            Some(v) => Visibility::parse(v.get_ref()).ok_or_else(|| {
                at(
                    v.span().start,
                    format!(
                        "visibility = \"{}\": expected \"visible\", \"hidden\", \"after_due_date\" or \"after_published\"",
                        v.get_ref()
                    ),
                )
            })?,
        };
        groups.push(Group {
            step: step.number,
            file,
            hidden_test,
            points,
            visibility,
            unscored: g.unscored.clone(),
            line,
        });
    }
    let mut unlisted = Vec::new();
    for step in &course.steps {
        for (file, dir) in step.public.iter().map(|f| (f, "tests")).chain(step.grading.iter().map(|f| (f, "grading"))) {
            if !groups.iter().any(|g| g.step == step.number && &g.file == file) {
                unlisted.push(format!("steps/{}/{dir}/{file}.rs", step.dir_name));
            }
        }
    }
    Ok(Rubric { integrated, groups, unlisted })
}

/// Where the course keeps its default rubric.
pub fn default_path(workspace: &Path) -> PathBuf {
    workspace.join("grading").join("rubric.toml")
}

#[cfg(test)]
mod tests {
    use super::*;

    fn course() -> CourseTests {
        CourseTests {
            steps: vec![
                StepTests {
                    number: 1,
                    dir_name: "01-a".into(),
                    public: vec!["offset".into(), "provided".into()],
                    grading: vec![],
                },
                StepTests {
                    number: 4,
                    dir_name: "04-h".into(),
                    public: vec!["warps".into()],
                    grading: vec!["edges".into()],
                },
            ],
        }
    }

    fn parsed(text: &str) -> Result<Rubric> {
        parse(text, Path::new("rubric.toml"), &course())
    }

    #[test]
    fn a_rubric_gives_points_and_visibility_to_test_files() {
        let r = parsed(
            "integrated = \"score\"\n\n[[group]]\nstep = 1\nfile = \"offset\"\npoints = 3\n\n[[group]]\nstep = 4\nfile = \"edges.rs\"\npoints = 2.5\nvisibility = \"after_due_date\"\n",
        )
        .unwrap();
        assert_eq!(r.integrated, Integrated::Score);
        assert_eq!(r.groups.len(), 2);
        assert_eq!((r.groups[0].step, r.groups[0].file.as_str(), r.groups[0].points), (1, "offset", 3.0));
        assert_eq!(r.groups[0].visibility, Visibility::Visible);
        assert_eq!(r.groups[0].line, 3);
        assert!(r.groups[1].hidden_test && r.groups[1].visibility == Visibility::AfterDueDate);
        assert_eq!(r.total(), 5.5);
        assert_eq!(r.step_total(4), 2.5);
        assert_eq!(r.unlisted, ["steps/01-a/tests/provided.rs", "steps/04-h/tests/warps.rs"]);
    }

    #[test]
    fn every_mistake_names_its_line() {
        let cases = [
            (
                "[[group]]\nstep = 1\nfile = \"offset\"\npoints = 1\ncolour = 3\n",
                "rubric.toml:5: unknown field `colour`",
            ),
            (
                "[[group]]\nstep = 9\nfile = \"offset\"\npoints = 1\n",
                "rubric.toml:2: step = 9: the course has no such step (its steps: 1, 4)",
            ),
            (
                "[[group]]\nstep = 4\nfile = \"nope\"\npoints = 1\n",
                "rubric.toml:3: file = \"nope\": step 04 has no test file nope.rs in tests/ or grading/ (it has: edges, warps)",
            ),
            (
                "[[group]]\nstep = 4\nfile = \"warps\"\npoints = -1\n",
                "rubric.toml:4: points = -1: expected a number, 0 or more",
            ),
            (
                "[[group]]\nstep = 4\nfile = \"warps\"\npoints = 1\nvisibility = \"secret\"\n",
                "rubric.toml:5: visibility = \"secret\": expected",
            ),
            (
                "[[group]]\nstep = 4\nfile = \"warps\"\npoints = 1\n\n[[group]]\nstep = 4\nfile = \"warps\"\npoints = 1\n",
                "rubric.toml:8: step 04's warps.rs is in the rubric twice (first at line 1)",
            ),
            ("integrated = \"both\"\n", "rubric.toml:1: integrated = \"both\": expected \"report\" or \"score\""),
            ("[[group]]\nstep = 4\nfile = \"warps\"\n", "rubric.toml:1: missing field `points`"),
            ("[[group]\n", "rubric.toml:1: "),
        ];
        for (text, expected) in cases {
            let e = parsed(text).unwrap_err().message;
            assert!(e.starts_with(expected), "{text:?}: expected {expected:?}, got {e:?}");
        }
    }
}
