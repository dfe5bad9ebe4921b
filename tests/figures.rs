//! `trax figures` end to end: every figure of `slides/figures.toml` is made (`--quick`, as CI
//! makes them), the same bytes at one thread and at several; bad manifests and unknown names
//! are errors naming the file and line, with the exit status of their kind, and write nothing.

mod support;
use support::TempDir;

use std::collections::BTreeMap;
use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn workspace() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// `trax figures ARGS` in the workspace, with `threads` rayon threads.
fn figures(args: &[&str], threads: usize) -> Output {
    Command::new(env!("CARGO_BIN_EXE_trax"))
        .arg("figures")
        .args(args)
        .current_dir(workspace())
        .env("RAYON_NUM_THREADS", threads.to_string())
        .output()
        .expect("run trax")
}

fn text(out: &Output) -> String {
    format!("{}{}", String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr))
}

/// The names `slides/figures.toml` lists, in its order.
fn manifest_names() -> Vec<String> {
    let text = fs::read_to_string(workspace().join("slides/figures.toml")).unwrap();
    let table: toml::Table = toml::from_str(&text).unwrap();
    table["figure"].as_array().unwrap().iter().map(|f| f["name"].as_str().unwrap().to_string()).collect()
}

/// The PNGs in `dir`, by name.
fn pngs(dir: &Path) -> BTreeMap<String, Vec<u8>> {
    fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "png"))
        .map(|p| (p.file_stem().unwrap().to_string_lossy().into_owned(), fs::read(&p).unwrap()))
        .collect()
}

/// Every figure is made, decodes as a PNG, and is the same bytes at 1 thread and at 3.
#[test]
fn every_figure_is_made_and_the_same_at_any_thread_count() {
    let dir = TempDir::new("all");
    let (one, three) = (dir.path.join("one"), dir.path.join("three"));
    for (out, threads) in [(&one, 1), (&three, 3)] {
        let run = figures(&["--quick", "--quiet", "--out", out.to_str().unwrap()], threads);
        assert!(run.status.success(), "trax figures --quick failed:\n{}", text(&run));
    }
    let (a, b) = (pngs(&one), pngs(&three));
    let names = manifest_names();
    assert_eq!(a.keys().cloned().collect::<Vec<_>>(), {
        let mut sorted = names.clone();
        sorted.sort();
        sorted
    });
    for name in &names {
        let picture = image::load_from_memory(&a[name]).unwrap_or_else(|e| panic!("{name}.png: {e}"));
        assert!(
            picture.width() >= 64 && picture.height() >= 64,
            "{name}.png is {}x{}",
            picture.width(),
            picture.height()
        );
        assert!(a[name] == b[name], "{name}.png differs between 1 and 3 threads");
    }
}

/// `--only` makes that figure alone; an unknown name is a usage error listing the figures.
#[test]
fn only_makes_one_figure_and_an_unknown_name_is_a_usage_error() {
    let dir = TempDir::new("only");
    let out = dir.path.to_str().unwrap();
    let run = figures(&["--quick", "--quiet", "--only", "onb-normals", "--out", out], 2);
    assert!(run.status.success(), "{}", text(&run));
    assert_eq!(pngs(&dir.path).keys().collect::<Vec<_>>(), ["onb-normals"]);
    let run = figures(&["--quick", "--only", "pie-chart", "--out", out], 2);
    assert_eq!(run.status.code(), Some(2), "{}", text(&run));
    let said = text(&run);
    assert!(said.contains("--only pie-chart") && said.contains("onb-normals") && said.contains("caustics"), "{said}");
}

/// A bad manifest is an input error (exit 1) naming its file and line, and nothing is written.
#[test]
fn a_bad_manifest_names_its_line_and_writes_nothing() {
    let dir = TempDir::new("bad");
    let out = dir.path.join("out");
    for (manifest, line, says) in [
        ("[[figure]]\nname = \"x\"\nkind = \"onb\"\ncaption = \"\"\nsize = -3\n", 5, "expected 1 to 4096"),
        ("[[figure]]\nname = \"x\"\ncaption = \"\"\nkind = \"scene\"\nkernel = \"nope\"\n", 5, "no kernel 'nope'"),
        (
            "[[figure]]\nname = \"x\"\nkind = \"onb\"\ncaption = \"\"\n[figure.settings]\nnormals = \"many\"\n",
            1,
            "settings.normals",
        ),
    ] {
        let path = dir.path.join("figures.toml");
        fs::write(&path, manifest).unwrap();
        let run =
            figures(&["--quick", "--quiet", "--manifest", path.to_str().unwrap(), "--out", out.to_str().unwrap()], 2);
        assert_eq!(run.status.code(), Some(1), "{manifest:?}:\n{}", text(&run));
        let said = text(&run);
        assert!(said.contains(&format!("figures.toml:{line}: ")) && said.contains(says), "{manifest:?}:\n{said}");
        assert!(!said.contains("panicked"), "{said}");
        assert!(!out.exists() || pngs(&out).is_empty(), "{manifest:?} wrote a figure");
    }
}

/// In a workspace without the figures' manifest (a student release), the error says why it is missing.
#[test]
fn a_workspace_without_slides_says_they_are_the_lecturers() {
    let dir = TempDir::new("release");
    fs::create_dir_all(dir.path.join("steps")).unwrap();
    fs::write(dir.path.join("Cargo.toml"), "[workspace]\nmembers = []\n").unwrap();
    let run = figures(&["--quiet", "--workspace", dir.path.to_str().unwrap()], 2);
    assert_eq!(run.status.code(), Some(1), "{}", text(&run));
    let said = text(&run);
    assert!(said.contains("figures.toml is not there") && said.contains("student release"), "{said}");
    assert!(!dir.path.join("slides").exists(), "it wrote into the workspace");
}
