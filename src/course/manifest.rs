//! The course manifest, `course.toml` at the workspace's top: every step, in lecture order,
//! defined once. `trax check`, `trax release` and `trax grade` take their steps from it, and
//! [`Course::load`] refuses a manifest that disagrees with the workspace: a step directory it
//! does not list, a package name, test file, extra-credit function or slide range that is not
//! what the step's files say, a chapter of the lecture (`lecture`) that is not in `slides/src/`
//! or whose index pages leave one of the step's slides unnamed. The kernel registry, the reference images and the catalogue are
//! held to it by their tests.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

use serde::Deserialize;

use crate::error::{Error, Result};

/// The manifest's file name, at the workspace's top.
pub const FILE: &str = "course.toml";

/// A step of the course, as the manifest defines it.
#[derive(Clone, Debug, PartialEq, Eq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Step {
    pub number: u32,
    /// `steps/04-hemisphere-sampling`, relative to the workspace.
    #[serde(rename = "dir")]
    pub path: PathBuf,
    /// `04-hemisphere-sampling`, the directory's name under `steps/`.
    #[serde(skip)]
    pub dir_name: String,
    /// `hemisphere-sampling`.
    #[serde(skip)]
    pub name: String,
    /// The crate, for `cargo test -p`.
    pub package: String,
    /// The slides the lesson follows ("24-27", "16-17 and 32-38"), as the lesson's first line
    /// names them.
    #[serde(default)]
    pub slides: Option<String>,
    /// The chapters of the lecture's book that teach those slides, each a directory of
    /// `slides/src/` with its `index.md` (`slides/src/hemisphere-sampling`), in lecture order.
    /// Each chapter's index names its slides (`*Slides 24-26 · ...*`), and together they name
    /// every slide of [`Step::slides`].
    #[serde(default)]
    pub lecture: Vec<PathBuf>,
    /// The names `trax render --step` accepts for the step: its own kernel first.
    pub kernels: Vec<String>,
    /// The functions the student writes (`pixel_offset`, `Onb::from_normal`): those whose
    /// bodies are solution blocks in the course's workspace.
    pub functions: Vec<String>,
    /// The step's test files (`tests/NAME.rs`), lowest level first.
    pub tests: Vec<String>,
    /// The student's functions that are extra credit.
    #[serde(default)]
    pub extra_credit: Vec<String>,
    /// The reference images the step's image check compares with.
    #[serde(default)]
    pub references: Vec<String>,
    /// The first line of the lesson (`src/lib.rs`'s first `//!` line), read by [`Course::load`].
    #[serde(skip)]
    pub title: String,
}

impl Step {
    /// `steps/04-hemisphere-sampling`, relative to the workspace.
    pub fn dir(&self) -> PathBuf {
        self.path.clone()
    }

    /// Whether `key` names this step: `4`, `04`, `hemisphere-sampling` or `04-hemisphere-sampling`.
    pub fn is(&self, key: &str) -> bool {
        key.parse::<u32>().is_ok_and(|n| n == self.number) || key == self.name || key == self.dir_name
    }

    /// Where `file` (a test file's name, `warps`) stands in the order the failures are reported
    /// in: lowest level first; a file the manifest does not order comes last.
    pub fn test_rank(&self, file: &str) -> usize {
        self.tests.iter().position(|t| t == file).unwrap_or(self.tests.len())
    }

    /// Whether `function` (`weight` or `Filter::weight`) is one of the step's extra credit.
    pub fn is_extra_credit(&self, function: &str) -> bool {
        self.extra_credit.iter().any(|e| last_segment(e) == last_segment(function))
    }

    /// Where the lecture of the step is, for a reader: "slides/src/hemisphere-sampling/ and
    /// slides/src/cosine-weighting/"; `None` without a `lecture`.
    pub fn lecture_chapters(&self) -> Option<String> {
        let dirs: Vec<String> =
            self.lecture.iter().map(|d| format!("{}/", d.to_string_lossy().trim_end_matches('/'))).collect();
        match dirs.split_last() {
            None => None,
            Some((last, [])) => Some(last.clone()),
            Some((last, rest)) => Some(format!("{} and {last}", rest.join(", "))),
        }
    }

    /// Whether `function` (`from_normal` or `Onb::from_normal`) is one the student writes.
    pub fn is_students(&self, function: &str) -> bool {
        self.functions.iter().any(|e| last_segment(e) == last_segment(function))
    }
}

/// `weight` of `Filter::weight`.
pub fn last_segment(path: &str) -> &str {
    path.rsplit("::").next().unwrap_or(path)
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Manifest {
    step: Vec<Step>,
}

/// The course: its steps in lecture order.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Course {
    pub steps: Vec<Step>,
}

impl Course {
    /// Reads `workspace/course.toml` and checks it against the workspace's files; every
    /// disagreement is reported, one `course.toml: step N: ...` a line.
    pub fn load(workspace: &Path) -> Result<Course> {
        let path = workspace.join(FILE);
        let text = std::fs::read_to_string(&path).map_err(|e| {
            Error::input(format!(
                "{}: {e} (the course manifest, which lists every step; is {} the course's workspace?)",
                path.display(),
                workspace.display()
            ))
        })?;
        let mut course = Course::parse(&text).map_err(|e| Error::input(format!("{}: {e}", path.display())))?;
        let errors = course.check(workspace);
        if !errors.is_empty() {
            return Err(Error::input(
                errors.iter().map(|e| format!("{}: {e}", path.display())).collect::<Vec<_>>().join("\n"),
            ));
        }
        Ok(course)
    }

    /// The manifest's steps, checked for what the text alone can show: numbers 1, 2, ... in
    /// order, a directory `steps/NN-name` of that number, no name twice.
    pub fn parse(text: &str) -> std::result::Result<Course, String> {
        let mut manifest: Manifest = toml::from_str(text).map_err(|e| e.to_string())?;
        for step in &mut manifest.step {
            step.dir_name = step.path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
            step.name = step.dir_name.split_once('-').map_or(step.dir_name.clone(), |(_, name)| name.to_string());
        }
        let mut errors = Vec::new();
        let mut packages = BTreeSet::new();
        for (k, step) in manifest.step.iter().enumerate() {
            let n = step.number;
            if n as usize != k + 1 {
                errors
                    .push(format!("step {n} is [[step]] number {} (the steps are numbered 1, 2, ... in order)", k + 1));
            }
            let dir = step.path.to_string_lossy();
            let dir_ok = dir
                .strip_prefix("steps/")
                .and_then(|d| d.split_once('-'))
                .is_some_and(|(num, name)| num.parse::<u32>() == Ok(n) && !name.is_empty() && !name.contains('/'));
            if !dir_ok {
                errors.push(format!("step {n}: dir \"{dir}\" is not steps/{n:02}-NAME"));
            }
            if !packages.insert(step.package.clone()) {
                errors.push(format!("step {n}: package {} is another step's too", step.package));
            }
            if step.kernels.is_empty() {
                errors.push(format!("step {n}: no kernels (its own kernel comes first)"));
            }
            let mut seen = BTreeSet::new();
            for t in &step.tests {
                if !seen.insert(t) {
                    errors.push(format!("step {n}: the test file {t} is listed twice"));
                }
            }
        }
        if errors.is_empty() { Ok(Course { steps: manifest.step }) } else { Err(errors.join("\n")) }
    }

    /// What the workspace's files say against the manifest: each problem in a line.
    fn check(&mut self, workspace: &Path) -> Vec<String> {
        let mut errors = Vec::new();
        // every steps/NN-name/ with a Cargo.toml is a step of the manifest
        let listed: BTreeSet<PathBuf> = self.steps.iter().map(|s| s.path.clone()).collect();
        if let Ok(entries) = std::fs::read_dir(workspace.join("steps")) {
            let mut dirs: Vec<String> =
                entries.flatten().map(|e| e.file_name().to_string_lossy().into_owned()).collect();
            dirs.sort();
            for name in dirs {
                let dir = Path::new("steps").join(&name);
                if workspace.join(&dir).join("Cargo.toml").is_file() && !listed.contains(&dir) {
                    errors.push(format!("{}/ is a crate of steps/ but no [[step]] of the manifest", dir.display()));
                }
            }
        }
        for step in &mut self.steps {
            let n = step.number;
            let dir = workspace.join(&step.path);
            let Ok(cargo) = std::fs::read_to_string(dir.join("Cargo.toml")) else {
                errors.push(format!("step {n}: {}/Cargo.toml is missing", step.path.display()));
                continue;
            };
            match super::workspace::package_name(&cargo) {
                Some(name) if name == step.package => {}
                other => errors.push(format!(
                    "step {n}: package \"{}\", but {}/Cargo.toml names {}",
                    step.package,
                    step.path.display(),
                    other.map_or("no package".into(), |o| format!("\"{o}\""))
                )),
            }
            let lesson = std::fs::read_to_string(dir.join("src/lib.rs")).unwrap_or_default();
            step.title = lesson
                .lines()
                .find_map(|l| l.strip_prefix("//!").map(str::trim).filter(|l| !l.is_empty()).map(String::from))
                .unwrap_or_default();
            let said = lesson.lines().next().and_then(slides_of);
            if said != step.slides {
                let show = |s: &Option<String>| s.as_ref().map_or("none".into(), |s| format!("\"{s}\""));
                errors.push(format!(
                    "step {n}: slides {}, but the lesson's first line ({}/src/lib.rs:1) says {}",
                    show(&step.slides),
                    step.path.display(),
                    show(&said)
                ));
            }
            errors.extend(lecture_errors(workspace, step));
            // the test files: exactly those of tests/
            let mut files = BTreeSet::new();
            if let Ok(entries) = std::fs::read_dir(dir.join("tests")) {
                for e in entries.flatten() {
                    let p = e.path();
                    if p.is_file() && p.extension().is_some_and(|x| x == "rs") {
                        files.insert(p.file_stem().unwrap_or_default().to_string_lossy().into_owned());
                    }
                }
            }
            let ordered: BTreeSet<String> = step.tests.iter().cloned().collect();
            for f in files.difference(&ordered) {
                errors.push(format!(
                    "step {n}: {}/tests/{f}.rs is not in its tests (list it where its level puts it)",
                    step.path.display()
                ));
            }
            for f in ordered.difference(&files) {
                errors.push(format!("step {n}: tests lists {f}, but {}/tests/{f}.rs is missing", step.path.display()));
            }
            let sources = rust_sources(&dir.join("src"));
            for f in &step.functions {
                let name = last_segment(f);
                if !sources.iter().any(|s| s.contains(&format!("fn {name}("))) {
                    errors.push(format!("step {n}: functions: {f}: no `fn {name}(` in {}/src", step.path.display()));
                }
            }
            for f in &step.extra_credit {
                if !step.is_students(f) {
                    errors.push(format!("step {n}: extra_credit {f} is not one of its functions"));
                }
            }
        }
        errors
    }

    /// The step `key` names (see [`Step::is`]).
    pub fn find(&self, key: &str) -> Option<&Step> {
        self.steps.iter().find(|s| s.is(key))
    }

    /// The step whose directory holds `path` (relative to the workspace).
    pub fn step_of(&self, path: &Path) -> Option<&Step> {
        self.steps.iter().find(|s| path.starts_with(&s.path))
    }
}

/// The texts of the `.rs` files below `dir`.
fn rust_sources(dir: &Path) -> Vec<String> {
    let mut out = Vec::new();
    let Ok(entries) = std::fs::read_dir(dir) else { return out };
    for e in entries.flatten() {
        let p = e.path();
        if p.is_dir() {
            out.extend(rust_sources(&p));
        } else if p.extension().is_some_and(|x| x == "rs")
            && let Ok(text) = std::fs::read_to_string(&p)
        {
            out.push(text);
        }
    }
    out
}

/// What is wrong with a step's `lecture`: a chapter that is not a directory of `slides/src/`
/// with an `index.md`, or a slide of the step's that no chapter's index names.
fn lecture_errors(workspace: &Path, step: &Step) -> Vec<String> {
    let n = step.number;
    let mut errors = Vec::new();
    let mut named = BTreeSet::new();
    for chapter in &step.lecture {
        let index = workspace.join(chapter).join("index.md");
        let Ok(text) = std::fs::read_to_string(&index) else {
            errors.push(format!(
                "step {n}: lecture: {} is no chapter of the book (no {}/index.md)",
                chapter.display(),
                chapter.display()
            ));
            continue;
        };
        if !chapter.starts_with("slides/src") {
            errors.push(format!("step {n}: lecture: {} is not under slides/src/", chapter.display()));
        }
        named.extend(text.lines().find_map(chapter_slides).map(|s| slide_numbers(&s)).unwrap_or_default());
    }
    if step.lecture.is_empty() || !errors.is_empty() {
        return errors;
    }
    if let Some(slides) = &step.slides {
        let missing: Vec<String> = slide_numbers(slides).difference(&named).map(|k| k.to_string()).collect();
        if !missing.is_empty() {
            errors.push(format!(
                "step {n}: slides {slides}, but no index.md of its lecture names slide {} (each chapter's index says `*Slides N-M · ...*`)",
                missing.join(", ")
            ));
        }
    }
    errors
}

/// "24-26" from a chapter index's line `*Slides 24-26 · step 04, ...*` (or `*Slide 27 · ...*`).
pub fn chapter_slides(line: &str) -> Option<String> {
    let rest = line.trim().strip_prefix('*')?;
    let rest = rest.strip_prefix("Slides ").or_else(|| rest.strip_prefix("Slide "))?;
    let numbers = rest.split(['·', '*']).next()?.trim();
    (!numbers.is_empty()).then(|| numbers.to_string())
}

/// The slide numbers of "16-17 and 32-38" (ranges and single numbers, between "and" and commas).
pub fn slide_numbers(slides: &str) -> BTreeSet<u32> {
    let mut out = BTreeSet::new();
    for part in slides.split([',', ' ']).filter(|p| !p.is_empty() && *p != "and") {
        match part.split_once('-') {
            Some((a, b)) => {
                if let (Ok(a), Ok(b)) = (a.trim().parse::<u32>(), b.trim().parse::<u32>()) {
                    out.extend(a..=b);
                }
            }
            None => out.extend(part.parse::<u32>().ok()),
        }
    }
    out
}

/// "24-27" from a lesson's first line, "//! Step 04: ... (slides 24-27), and ...".
pub fn slides_of(line: &str) -> Option<String> {
    let at = line.find("(slide")?;
    let inside = &line[at + 1..];
    let inside = &inside[..inside.find(')')?];
    let numbers = inside.trim_start_matches("slides").trim_start_matches("slide").trim();
    (!numbers.is_empty()).then(|| numbers.to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn workspace() -> PathBuf {
        PathBuf::from(env!("CARGO_MANIFEST_DIR"))
    }

    #[test]
    fn the_workspace_agrees_with_its_manifest() {
        let course = Course::load(&workspace()).unwrap();
        assert_eq!(course.steps.len(), 6);
        assert!(course.steps.iter().all(|s| s.title.starts_with(&format!("Step {:02}:", s.number))));
        assert_eq!(course.find("04").unwrap().package, "step04-hemisphere-sampling");
        let step = course.find("hemisphere-sampling").unwrap();
        assert_eq!(
            (step.number, step.dir_name.as_str(), step.name.as_str()),
            (4, "04-hemisphere-sampling", "hemisphere-sampling")
        );
        assert!(step.is("4") && step.is("04") && step.is("hemisphere-sampling") && step.is("04-hemisphere-sampling"));
        assert!(!step.is("5") && !step.is("step04-hemisphere-sampling2"));
    }

    #[test]
    fn a_manifest_out_of_order_or_with_a_stray_key_is_refused() {
        let step = |n: u32| {
            format!(
                "[[step]]\nnumber = {n}\ndir = \"steps/0{n}-x\"\npackage = \"p{n}\"\nslides = \"1\"\nkernels = [\"k\"]\nfunctions = []\ntests = []\n"
            )
        };
        assert!(Course::parse(&(step(1) + &step(2))).is_ok());
        let e = Course::parse(&(step(2) + &step(1))).unwrap_err();
        assert!(e.contains("step 2 is [[step]] number 1"), "{e}");
        let e = Course::parse(&(step(1) + "colour = \"red\"\n")).unwrap_err();
        assert!(e.contains("unknown field `colour`"), "{e}");
        let e = Course::parse(&step(1).replace("steps/01-x", "steps/1x")).unwrap_err();
        assert!(e.contains("dir \"steps/1x\" is not steps/01-NAME"), "{e}");
    }

    #[test]
    fn a_test_file_the_manifest_does_not_order_is_an_error() {
        let dir = std::env::temp_dir().join(format!("trax-manifest-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(dir.join("steps/01-x/src")).unwrap();
        std::fs::create_dir_all(dir.join("steps/01-x/tests")).unwrap();
        std::fs::create_dir_all(dir.join("steps/02-y/src")).unwrap();
        std::fs::write(dir.join("steps/01-x/Cargo.toml"), "[package]\nname = \"p1\"\n").unwrap();
        std::fs::write(dir.join("steps/02-y/Cargo.toml"), "[package]\nname = \"p2\"\n").unwrap();
        std::fs::write(dir.join("steps/01-x/src/lib.rs"), "//! Step 01: x (slides 1).\npub fn f() {}\n").unwrap();
        std::fs::write(dir.join("steps/01-x/tests/f.rs"), "").unwrap();
        std::fs::write(dir.join("steps/01-x/tests/g.rs"), "").unwrap();
        std::fs::write(
            dir.join(FILE),
            "[[step]]\nnumber = 1\ndir = \"steps/01-x\"\npackage = \"p1\"\nslides = \"2\"\nkernels = [\"k\"]\nfunctions = [\"f\", \"e\"]\ntests = [\"f\", \"h\"]\nextra_credit = [\"e\"]\n",
        )
        .unwrap();
        let e = Course::load(&dir).unwrap_err().to_string();
        std::fs::remove_dir_all(&dir).unwrap();
        for expected in [
            "steps/02-y/ is a crate of steps/ but no [[step]] of the manifest",
            "step 1: slides \"2\", but the lesson's first line (steps/01-x/src/lib.rs:1) says \"1\"",
            "step 1: steps/01-x/tests/g.rs is not in its tests",
            "step 1: tests lists h, but steps/01-x/tests/h.rs is missing",
            "step 1: functions: e: no `fn e(` in steps/01-x/src",
        ] {
            assert!(e.contains(expected), "{expected}\nnot in\n{e}");
        }
    }

    #[test]
    fn each_lecture_chapter_is_in_the_book_and_together_they_name_the_steps_slides() {
        let dir = std::env::temp_dir().join(format!("trax-manifest-lecture-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        for (path, text) in [
            ("steps/01-x/Cargo.toml", "[package]\nname = \"p1\"\n"),
            ("steps/01-x/src/lib.rs", "//! Step 01: x (slides 3-8 and 10).\npub fn f() {}\n"),
            ("slides/src/a/index.md", "# A\n\n*Slides 2-6 · step 01*\n"),
            ("slides/src/b/index.md", "# B\n\n*Slide 8 · step 01*\n"),
        ] {
            std::fs::create_dir_all(dir.join(path).parent().unwrap()).unwrap();
            std::fs::write(dir.join(path), text).unwrap();
        }
        let manifest = |lecture: &str| {
            format!(
                "[[step]]\nnumber = 1\ndir = \"steps/01-x\"\npackage = \"p1\"\nslides = \"3-8 and 10\"\nlecture = {lecture}\nkernels = [\"k\"]\nfunctions = [\"f\"]\ntests = []\n"
            )
        };
        std::fs::write(dir.join(FILE), manifest("[\"slides/src/a\", \"slides/src/b\", \"slides/src/c\"]")).unwrap();
        let e = Course::load(&dir).unwrap_err().to_string();
        assert!(
            e.contains("step 1: lecture: slides/src/c is no chapter of the book (no slides/src/c/index.md)"),
            "{e}"
        );
        std::fs::write(dir.join(FILE), manifest("[\"slides/src/a\", \"slides/src/b\"]")).unwrap();
        let e = Course::load(&dir).unwrap_err().to_string();
        assert!(e.contains("step 1: slides 3-8 and 10, but no index.md of its lecture names slide 7, 10"), "{e}");
        std::fs::write(dir.join("slides/src/b/index.md"), "# B\n\n*Slides 7-8 and 10 · step 01*\n").unwrap();
        let course = Course::load(&dir).unwrap_or_else(|e| panic!("{e}"));
        std::fs::remove_dir_all(&dir).unwrap();
        assert_eq!(course.steps[0].lecture_chapters().as_deref(), Some("slides/src/a/ and slides/src/b/"));
    }

    #[test]
    fn slide_numbers_read_ranges_and_lists() {
        assert_eq!(slide_numbers("16-17 and 32-34").into_iter().collect::<Vec<_>>(), [16, 17, 32, 33, 34]);
        assert_eq!(slide_numbers("39 and 42").into_iter().collect::<Vec<_>>(), [39, 42]);
        assert_eq!(
            chapter_slides("*Slides 16-17 and 35-38 · step 05, `steps/05-kajiya-path-tracing`*").as_deref(),
            Some("16-17 and 35-38")
        );
        assert_eq!(chapter_slides("*Slide 27 · step 04*").as_deref(), Some("27"));
        assert_eq!(chapter_slides("Slides 1-2"), None);
    }

    #[test]
    fn slides_come_from_the_lessons_first_line() {
        assert_eq!(slides_of("//! Step 04: random directions (slides 24-27), and more").as_deref(), Some("24-27"));
        assert_eq!(
            slides_of("//! Step 05: Kajiya path tracing (slides 16-17 and 32-38).").as_deref(),
            Some("16-17 and 32-38")
        );
        assert_eq!(slides_of("//! Step 09: (slide 4)").as_deref(), Some("4"));
        assert_eq!(slides_of("//! Step 09: no slides"), None);
    }
}
