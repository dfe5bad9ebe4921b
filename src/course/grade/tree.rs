//! The tree a submission is graded in: the instructor's workspace, files and all (tests, hidden
//! grading tests, trax-sim, scenes, references, `Cargo.lock`), with some steps' `src/` taken
//! from the submission. One folder serves every step and every submission of a grading job:
//! each time only the files whose bytes differ are written, so cargo rebuilds only the crates
//! that changed, and the tests of unchanged crates are not built again.
//!
//! The hidden grading tests of a step (`steps/NN-name/grading/NAME.rs`) become test targets by
//! being copied beside its public tests as `tests/grading_NAME.rs`, where `mod checks;` finds
//! the step's checks just as the public tests do.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

use super::submission::is_plain;
use super::verdict;
use crate::error::{Error, Result};

/// What the test target of a hidden grading test file is called.
pub fn grading_target(file: &str) -> String {
    format!("grading_{file}")
}

/// The instructor's workspace, read once.
#[derive(Clone, Debug)]
pub struct Instructor {
    pub root: PathBuf,
    /// Every file, relative to the root (`target/` and `.git/` aside).
    pub files: BTreeMap<PathBuf, Vec<u8>>,
    /// What a grading tree holds instead of, or beside, the workspace's files: every step's test
    /// files made into ones the grader's harness runs (the hidden ones copied in as
    /// `tests/grading_NAME.rs`), and the steps' manifests naming exactly those test targets
    /// ([`verdict`]).
    pub graded: BTreeMap<PathBuf, Vec<u8>>,
    /// Per step directory, per test target, the names of its tests.
    pub tests: BTreeMap<String, BTreeMap<String, Vec<String>>>,
}

impl Instructor {
    pub fn read(root: &Path) -> Result<Instructor> {
        let mut files = BTreeMap::new();
        let mut stack = vec![PathBuf::new()];
        while let Some(rel) = stack.pop() {
            let dir = root.join(&rel);
            let entries = std::fs::read_dir(&dir).map_err(|e| Error::input(format!("{}: {e}", dir.display())))?;
            for entry in entries.flatten() {
                let name = entry.file_name();
                let path = rel.join(&name);
                let Ok(kind) = entry.file_type() else { continue };
                if kind.is_dir() {
                    if name != "target" && name != ".git" {
                        stack.push(path);
                    }
                } else if kind.is_file() {
                    let bytes = std::fs::read(entry.path())
                        .map_err(|e| Error::input(format!("{}: {e}", entry.path().display())))?;
                    files.insert(path, bytes);
                }
            }
        }
        Instructor::new(root, files)
    }

    /// The workspace at `root` holding `files`, its test files made ready for grading.
    pub fn new(root: &Path, files: BTreeMap<PathBuf, Vec<u8>>) -> Result<Instructor> {
        let mut graded = BTreeMap::new();
        let mut tests: BTreeMap<String, BTreeMap<String, Vec<String>>> = BTreeMap::new();
        for (path, bytes) in &files {
            let (step, target) = match (step_file(path, "tests"), step_file(path, "grading")) {
                (Some((step, name)), _) => (step, name.to_string()),
                (_, Some((step, name))) => (step, grading_target(name)),
                _ => continue,
            };
            let shown = root.join(path).display().to_string();
            let text = std::str::from_utf8(bytes).map_err(|_| Error::input(format!("{shown}: not UTF-8")))?;
            let (text, names) = verdict::test_file(&shown, text)?;
            graded.insert(Path::new("steps").join(step).join("tests").join(format!("{target}.rs")), text.into_bytes());
            tests.entry(step.to_string()).or_default().insert(target, names);
        }
        for (step, targets) in &tests {
            let path = Path::new("steps").join(step).join("Cargo.toml");
            let shown = root.join(&path).display().to_string();
            let Some(bytes) = files.get(&path) else {
                return Err(Error::input(format!("{shown}: missing (the step has tests)")));
            };
            let names: Vec<String> = targets.keys().cloned().collect();
            let manifest = verdict::manifest(&shown, &String::from_utf8_lossy(bytes), &names)?;
            graded.insert(path, manifest.into_bytes());
        }
        Ok(Instructor { root: root.to_path_buf(), files, graded, tests })
    }

    /// The files of the grading tree: the workspace under the folder `prefix` of the tree, with
    /// the `src/` of each step in `students` (step directory name to its files below `src/`)
    /// replaced, and every step's grading tests copied in as tests; at the tree's root, the
    /// workspace's manifest ([`split_manifest`]) and `Cargo.lock`.
    ///
    /// Why a prefix: cargo names a workspace member's artifacts by its path relative to the
    /// workspace's root, so a tree laid out as the course is would build the same file names as
    /// the course itself in the target directory they share (and two trees of two grading jobs
    /// the same names as each other), each build overwriting the other's. Under `prefix/` the
    /// members have paths of their own, while the registry's crates, built once, are shared.
    pub fn tree_files(
        &self,
        students: &BTreeMap<&str, &BTreeMap<PathBuf, Vec<u8>>>,
        prefix: &str,
    ) -> Result<BTreeMap<PathBuf, Vec<u8>>> {
        let mut files: BTreeMap<PathBuf, Vec<u8>> = BTreeMap::new();
        let under = |p: &Path| Path::new(prefix).join(p);
        for (path, bytes) in &self.files {
            if path == Path::new("Cargo.toml") {
                let text = String::from_utf8_lossy(bytes);
                let (root, package) = split_manifest(&text, prefix)
                    .map_err(|e| Error::input(format!("{}: {e}", self.root.join("Cargo.toml").display())))?;
                files.insert(PathBuf::from("Cargo.toml"), root.into_bytes());
                if let Some(package) = package {
                    files.insert(under(path), package.into_bytes());
                }
                continue;
            }
            if path == Path::new("Cargo.lock") {
                files.insert(path.clone(), bytes.clone());
                continue;
            }
            if let Some(step) = step_src(path)
                && students.contains_key(step)
            {
                continue;
            }
            files.insert(under(path), bytes.clone());
        }
        for (path, bytes) in &self.graded {
            files.insert(under(path), bytes.clone());
        }
        for (step, sources) in students {
            // where the tree is written, not only where the submission is read: a student's file
            // lands in `steps/STEP/src/` of a step the course has, or nowhere
            let manifest = Path::new("steps").join(step).join("Cargo.toml");
            if !is_plain(Path::new(step)) || step.contains('/') || !self.files.contains_key(&manifest) {
                return Err(Error::failed(format!(
                    "refusing to write a submission's step `{step}`: the course has no such step"
                )));
            }
            for (below, bytes) in *sources {
                if !is_plain(below) {
                    return Err(Error::failed(format!(
                        "refusing to write `{}` of step {step}: it is not a plain path below src/",
                        below.display()
                    )));
                }
                files.insert(under(&Path::new("steps").join(step).join("src").join(below)), bytes.clone());
            }
        }
        Ok(files)
    }
}

/// The workspace's root manifest split in two for a tree that holds the workspace under
/// `prefix/`: the root's (`[workspace]` with every member and path dependency moved under
/// `prefix/`, and the profiles) and, if the root is a package too, the package's, to be put at
/// `prefix/Cargo.toml`.
pub fn split_manifest(text: &str, prefix: &str) -> std::result::Result<(String, Option<String>), String> {
    let mut manifest: toml::Table = toml::from_str(text).map_err(|e| e.message().to_string())?;
    let mut root = toml::Table::new();
    for key in ["workspace", "profile", "patch", "replace"] {
        if let Some(v) = manifest.remove(key) {
            root.insert(key.to_string(), v);
        }
    }
    let prefixed = |v: &mut toml::Value| {
        if let toml::Value::String(s) = v {
            *s = format!("{prefix}/{s}");
        }
    };
    if let Some(toml::Value::Table(ws)) = root.get_mut("workspace") {
        for key in ["members", "exclude", "default-members"] {
            if let Some(toml::Value::Array(list)) = ws.get_mut(key) {
                list.iter_mut().for_each(prefixed);
            }
        }
        if !manifest.is_empty() {
            // the root package, now at prefix/, is a member too
            let members = ws.entry("members").or_insert_with(|| toml::Value::Array(Vec::new()));
            if let toml::Value::Array(list) = members {
                list.insert(0, toml::Value::String(prefix.to_string()));
            }
        }
        if let Some(toml::Value::Table(deps)) = ws.get_mut("dependencies") {
            for (_, dep) in deps.iter_mut() {
                if let toml::Value::Table(dep) = dep
                    && let Some(path) = dep.get_mut("path")
                {
                    prefixed(path);
                }
            }
        }
    }
    if let Some(toml::Value::Table(patches)) = root.get_mut("patch") {
        for (_, source) in patches.iter_mut() {
            if let toml::Value::Table(source) = source {
                for (_, dep) in source.iter_mut() {
                    if let toml::Value::Table(dep) = dep
                        && let Some(path) = dep.get_mut("path")
                    {
                        prefixed(path);
                    }
                }
            }
        }
    }
    let root = toml::to_string(&root).map_err(|e| e.to_string())?;
    let package = if manifest.is_empty() { None } else { Some(toml::to_string(&manifest).map_err(|e| e.to_string())?) };
    Ok((root, package))
}

/// The step directory of a path under `steps/NAME/src/`.
fn step_src(path: &Path) -> Option<&str> {
    let mut parts = path.components();
    (parts.next()?.as_os_str() == "steps").then_some(())?;
    let step = parts.next()?.as_os_str().to_str()?;
    (parts.next()?.as_os_str() == "src").then_some(step)
}

/// `(STEP, NAME)` of `steps/STEP/FOLDER/NAME.rs`: a public test file (`tests`, a test target of
/// its own) or a hidden one (`grading`).
fn step_file<'a>(path: &'a Path, folder: &str) -> Option<(&'a str, &'a str)> {
    let parts: Vec<&str> = path.components().map(|c| c.as_os_str().to_str()).collect::<Option<_>>()?;
    match parts.as_slice() {
        ["steps", step, f, file] if *f == folder => Some((step, file.strip_suffix(".rs")?)),
        _ => None,
    }
}

/// A grading tree taken by one grading: held while it lives, as the file `TREE.lock` beside the
/// tree holding the process's id, so that a second `trax grade` on the same `--work-dir` is
/// refused instead of rewriting the tree under the first one's builds. A lock whose process is
/// gone (killed, say) is taken over.
#[derive(Debug)]
pub struct TreeLock {
    path: PathBuf,
}

impl TreeLock {
    pub fn take(tree: &Path) -> Result<TreeLock> {
        let name = tree.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_else(|| "tree".into());
        let path = tree.with_file_name(format!("{name}.lock"));
        if let Some(parent) = path.parent() {
            std::fs::create_dir_all(parent).map_err(|e| Error::failed(format!("{}: {e}", parent.display())))?;
        }
        for _ in 0..2 {
            match std::fs::File::create_new(&path) {
                Ok(mut file) => {
                    use std::io::Write;
                    let _ = write!(file, "{}", std::process::id());
                    return Ok(TreeLock { path });
                }
                Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {
                    let holder = std::fs::read_to_string(&path).ok().and_then(|t| t.trim().parse::<u32>().ok());
                    let alive = holder.is_some_and(|pid| Path::new("/proc").join(pid.to_string()).exists());
                    if alive || !Path::new("/proc/self").exists() {
                        return Err(Error::failed(format!(
                            "{} is in use by another trax grade (process {}): wait for it, or give another --work-dir",
                            tree.display(),
                            holder.map_or("?".into(), |p| p.to_string())
                        )));
                    }
                    // its process is gone: the lock is stale
                    let _ = std::fs::remove_file(&path);
                }
                Err(e) => return Err(Error::failed(format!("{}: {e}", path.display()))),
            }
        }
        Err(Error::failed(format!("{}: cannot take the grading tree's lock", path.display())))
    }
}

impl Drop for TreeLock {
    fn drop(&mut self) {
        let _ = std::fs::remove_file(&self.path);
    }
}

/// Makes `dir` hold exactly `files`, writing only those whose bytes differ (so their times stay
/// as they were when nothing changed) and removing the rest. Returns the paths written.
pub fn sync(dir: &Path, files: &BTreeMap<PathBuf, Vec<u8>>) -> Result<Vec<PathBuf>> {
    let io = |p: &Path, e: std::io::Error| Error::failed(format!("{}: {e}", p.display()));
    let mut written = Vec::new();
    if let Some(bad) = files.keys().find(|rel| !is_plain(rel)) {
        return Err(Error::failed(format!(
            "refusing to write `{}`: not a plain path inside the grading tree",
            bad.display()
        )));
    }
    for (rel, bytes) in files {
        let path = dir.join(rel);
        if std::fs::read(&path).is_ok_and(|old| old == *bytes) {
            continue;
        }
        if let Some(parent) = path.parent() {
            std::fs::create_dir_all(parent).map_err(|e| io(parent, e))?;
        }
        std::fs::write(&path, bytes).map_err(|e| io(&path, e))?;
        written.push(rel.clone());
    }
    // what is there and should not be
    let wanted: BTreeSet<&PathBuf> = files.keys().collect();
    let mut stack = vec![PathBuf::new()];
    while let Some(rel) = stack.pop() {
        let Ok(entries) = std::fs::read_dir(dir.join(&rel)) else { continue };
        for entry in entries.flatten() {
            let path = rel.join(entry.file_name());
            if entry.file_type().is_ok_and(|t| t.is_dir()) {
                stack.push(path);
            } else if !wanted.contains(&path) {
                std::fs::remove_file(entry.path()).map_err(|e| io(&entry.path(), e))?;
            }
        }
    }
    Ok(written)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sources_are_replaced_and_grading_tests_copied_in() {
        let mut files = BTreeMap::new();
        for (p, b) in [
            ("Cargo.toml", "[workspace]\nmembers = [\"steps/*\"]\n"),
            ("steps/01-a/Cargo.toml", "[package]\nname = \"a\"\n"),
            ("steps/01-a/src/lib.rs", "reference 1"),
            ("steps/01-a/src/old.rs", "reference only"),
            ("steps/01-a/tests/t.rs", "#[test]\nfn public() {}\n"),
            ("steps/01-a/grading/edges.rs", "#[test]\nfn hidden() {}\n"),
            ("steps/02-b/src/lib.rs", "reference 2"),
        ] {
            files.insert(PathBuf::from(p), b.as_bytes().to_vec());
        }
        let instructor = Instructor::new(Path::new("/course"), files).unwrap();
        let student: BTreeMap<PathBuf, Vec<u8>> = [(PathBuf::from("lib.rs"), b"student 1".to_vec())].into();
        let files = instructor.tree_files(&[("01-a", &student)].into(), "c").unwrap();
        let text = |p: &str| files.get(Path::new(p)).map(|b| String::from_utf8_lossy(b).into_owned());
        assert_eq!(text("c/steps/01-a/src/lib.rs").as_deref(), Some("student 1"));
        assert_eq!(text("c/steps/01-a/src/old.rs"), None, "the reference's other files go with it");
        assert_eq!(text("c/steps/02-b/src/lib.rs").as_deref(), Some("reference 2"));
        let hidden = text("c/steps/01-a/tests/grading_edges.rs").unwrap();
        assert!(hidden.starts_with("\nfn hidden() {}") && hidden.contains("(\"hidden\", hidden as fn())"), "{hidden}");
        assert!(text("c/steps/01-a/tests/t.rs").unwrap().contains("(\"public\", public as fn())"));
        assert_eq!(instructor.tests["01-a"]["grading_edges"], ["hidden"]);
        assert_eq!(instructor.tests["01-a"]["t"], ["public"]);
        // the step's test targets are those two, each with the grader's harness
        let manifest: toml::Table = toml::from_str(&text("c/steps/01-a/Cargo.toml").unwrap()).unwrap();
        assert_eq!(manifest["package"]["autotests"].as_bool(), Some(false));
        let targets: Vec<(&str, bool)> = manifest["test"]
            .as_array()
            .unwrap()
            .iter()
            .map(|t| (t["name"].as_str().unwrap(), t["harness"].as_bool().unwrap()))
            .collect();
        assert_eq!(targets, [("grading_edges", false), ("t", false)]);
    }

    #[test]
    fn nothing_of_a_submission_is_written_outside_its_steps_src() {
        let files =
            [("Cargo.toml", "[workspace]\nmembers = [\"steps/*\"]\n"), ("steps/01-a/Cargo.toml", "[package]\n")]
                .map(|(p, b)| (PathBuf::from(p), b.as_bytes().to_vec()));
        let instructor = Instructor::new(Path::new("/course"), files.into()).unwrap();
        let climbing: BTreeMap<PathBuf, Vec<u8>> = [(PathBuf::from("../Cargo.toml"), b"x".to_vec())].into();
        let e = instructor.tree_files(&[("01-a", &climbing)].into(), "c").unwrap_err().message;
        assert!(e.contains("not a plain path below src/"), "{e}");
        let fine: BTreeMap<PathBuf, Vec<u8>> = [(PathBuf::from("lib.rs"), b"x".to_vec())].into();
        for step in ["99-not-a-step", "..", "01-a/../01-a"] {
            let e = instructor.tree_files(&[(step, &fine)].into(), "c").unwrap_err().message;
            assert!(e.contains("no such step"), "{step}: {e}");
        }
        let dir = std::env::temp_dir().join(format!("trax-tree-plain-{}", std::process::id()));
        let files: BTreeMap<PathBuf, Vec<u8>> = [(PathBuf::from("a/../../escaped"), b"x".to_vec())].into();
        assert!(sync(&dir, &files).unwrap_err().message.contains("not a plain path"));
        assert!(!dir.join("../escaped").exists());
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn the_manifest_moves_the_members_and_the_root_package_under_the_prefix() {
        let text = "[workspace]\nmembers = [\"trax-sim\", \"steps/*\"]\n\n[workspace.dependencies]\ntrax-sim = { path = \"trax-sim\" }\nglam = \"0.34\"\n\n[package]\nname = \"trax-course\"\n\n[dependencies]\ntrax-sim.workspace = true\n\n[profile.test]\nopt-level = 2\n";
        let (root, package) = split_manifest(text, "c").unwrap();
        let root: toml::Table = toml::from_str(&root).unwrap();
        let members: Vec<&str> =
            root["workspace"]["members"].as_array().unwrap().iter().map(|v| v.as_str().unwrap()).collect();
        assert_eq!(members, ["c", "c/trax-sim", "c/steps/*"]);
        assert_eq!(root["workspace"]["dependencies"]["trax-sim"]["path"].as_str(), Some("c/trax-sim"));
        assert_eq!(root["workspace"]["dependencies"]["glam"].as_str(), Some("0.34"));
        assert_eq!(root["profile"]["test"]["opt-level"].as_integer(), Some(2));
        let package: toml::Table = toml::from_str(&package.unwrap()).unwrap();
        assert_eq!(package["package"]["name"].as_str(), Some("trax-course"));
        assert!(package.get("workspace").is_none() && package.get("profile").is_none());
        // a virtual workspace has no package to move
        assert_eq!(split_manifest("[workspace]\nmembers = [\"steps/*\"]\n", "c").unwrap().1, None);
    }

    #[test]
    fn a_tree_is_taken_by_one_grading_at_a_time_and_a_stale_lock_taken_over() {
        let dir = std::env::temp_dir().join(format!("trax-tree-lock-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let tree = dir.join("tree");
        let first = TreeLock::take(&tree).unwrap();
        let e = TreeLock::take(&tree).unwrap_err().message;
        assert!(e.contains("in use by another trax grade") && e.contains(&std::process::id().to_string()), "{e}");
        drop(first);
        let again = TreeLock::take(&tree).unwrap();
        drop(again);
        // a lock left by a process that is gone (no process has id 0 under /proc)
        std::fs::write(dir.join("tree.lock"), "0").unwrap();
        drop(TreeLock::take(&tree).unwrap());
        assert!(!dir.join("tree.lock").exists());
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn sync_writes_only_what_changed_and_removes_the_rest() {
        let dir = std::env::temp_dir().join(format!("trax-tree-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let mut files: BTreeMap<PathBuf, Vec<u8>> =
            [("a/x.rs".into(), b"1".to_vec()), ("b.rs".into(), b"2".to_vec())].into();
        assert_eq!(sync(&dir, &files).unwrap().len(), 2);
        assert!(sync(&dir, &files).unwrap().is_empty(), "nothing changed, nothing written");
        files.remove(Path::new("b.rs"));
        files.insert("a/x.rs".into(), b"3".to_vec());
        assert_eq!(sync(&dir, &files).unwrap(), [PathBuf::from("a/x.rs")]);
        assert!(!dir.join("b.rs").exists());
        assert_eq!(std::fs::read(dir.join("a/x.rs")).unwrap(), b"3");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
