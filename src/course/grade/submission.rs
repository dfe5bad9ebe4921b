//! What a student hands in: a folder laid out like the release, a zip of one, or a git checkout
//! of one. Only the sources of the steps (`steps/NN-name/src/**`) are taken; everything else in
//! it is listed, so that the report can say it was ignored.

use std::collections::BTreeMap;
use std::io::Read;
use std::path::{Component, Path, PathBuf};

use crate::error::{Error, Result};

/// Files bigger than this are not sources: refused, named in the error.
const MAX_FILE: u64 = 4 << 20;
/// A zip may not unpack to more than this.
const MAX_TOTAL: u64 = 64 << 20;

/// A submission, read into memory.
#[derive(Clone, Debug, Default)]
pub struct Submission {
    /// Where it was read from.
    pub origin: PathBuf,
    /// Per step directory name (`04-hemisphere-sampling`), its `src/` files: the path below
    /// `src/` and the bytes.
    pub steps: BTreeMap<String, BTreeMap<PathBuf, Vec<u8>>>,
    /// Every other file, relative to the submission's root (`.git/` and `target/` aside).
    pub ignored: Vec<String>,
}

impl Submission {
    /// Reads `path`: a folder, or a `.zip` file. A zip whose files all sit in one top folder
    /// (`student/steps/...`) is read from inside it, and so is a folder holding nothing but one
    /// folder.
    pub fn read(path: &Path) -> Result<Submission> {
        let files = if path.is_dir() {
            read_folder(path)?
        } else if path.extension().is_some_and(|e| e.eq_ignore_ascii_case("zip")) {
            read_zip(path)?
        } else if path.exists() {
            return Err(Error::usage(format!("{}: a submission is a folder or a .zip file", path.display())));
        } else {
            return Err(Error::usage(format!("{}: no such submission", path.display())));
        };
        let files = strip_common_top(files);
        let mut submission = Submission { origin: path.to_path_buf(), ..Default::default() };
        for (rel, bytes) in files {
            match step_source(&rel) {
                Some((step, below)) => {
                    submission.steps.entry(step).or_default().insert(below, bytes);
                }
                None => submission.ignored.push(slash(&rel)),
            }
        }
        submission.ignored.sort();
        Ok(submission)
    }
}

/// `("04-hemisphere-sampling", "lib.rs")` for `steps/04-hemisphere-sampling/src/lib.rs`.
fn step_source(rel: &Path) -> Option<(String, PathBuf)> {
    let mut parts = rel.components();
    if parts.next()?.as_os_str() != "steps" {
        return None;
    }
    let step = parts.next()?.as_os_str().to_string_lossy().into_owned();
    let (number, name) = step.split_once('-')?;
    if number.len() != 2 || !number.bytes().all(|b| b.is_ascii_digit()) || name.is_empty() {
        return None;
    }
    if parts.next()?.as_os_str() != "src" {
        return None;
    }
    let below: PathBuf = parts.collect();
    (!below.as_os_str().is_empty()).then_some((step, below))
}

fn slash(path: &Path) -> String {
    path.components().map(|c| c.as_os_str().to_string_lossy()).collect::<Vec<_>>().join("/")
}

/// Whether a directory is left out of a submission altogether.
fn skipped_dir(name: &str) -> bool {
    matches!(name, ".git" | "target" | "__MACOSX")
}

fn read_folder(root: &Path) -> Result<Vec<(PathBuf, Vec<u8>)>> {
    let mut files = Vec::new();
    let mut total = 0u64;
    let mut stack = vec![PathBuf::new()];
    while let Some(rel) = stack.pop() {
        let dir = root.join(&rel);
        let entries = std::fs::read_dir(&dir).map_err(|e| Error::input(format!("{}: {e}", dir.display())))?;
        for entry in entries {
            let entry = entry.map_err(|e| Error::input(format!("{}: {e}", dir.display())))?;
            let name = entry.file_name().to_string_lossy().into_owned();
            let path = rel.join(&name);
            let kind = entry.file_type().map_err(|e| Error::input(format!("{}: {e}", entry.path().display())))?;
            if kind.is_dir() {
                if !skipped_dir(&name) {
                    stack.push(path);
                }
            } else if kind.is_file() {
                let size = entry.metadata().map(|m| m.len()).unwrap_or(0);
                if size > MAX_FILE {
                    return Err(Error::input(format!(
                        "{}: {size} bytes, more than a source file can be ({MAX_FILE})",
                        entry.path().display()
                    )));
                }
                total += size;
                if total > MAX_TOTAL {
                    return Err(Error::input(format!("{}: more than {MAX_TOTAL} bytes of files", root.display())));
                }
                let bytes = std::fs::read(entry.path())
                    .map_err(|e| Error::input(format!("{}: {e}", entry.path().display())))?;
                files.push((path, bytes));
            }
            // symbolic links and other special files are not followed: a link could point
            // anywhere on the grader's machine
        }
    }
    files.sort();
    Ok(files)
}

fn read_zip(path: &Path) -> Result<Vec<(PathBuf, Vec<u8>)>> {
    let bad = |e: &dyn std::fmt::Display| Error::input(format!("{}: not a readable zip file: {e}", path.display()));
    let file = std::fs::File::open(path).map_err(|e| Error::input(format!("{}: {e}", path.display())))?;
    let mut archive = zip::ZipArchive::new(file).map_err(|e| bad(&e))?;
    let mut files = Vec::new();
    let mut total = 0u64;
    for k in 0..archive.len() {
        let mut entry = archive.by_index(k).map_err(|e| bad(&e))?;
        if entry.is_dir() {
            continue;
        }
        // a name that climbs out of the archive (`../x`, `/etc/x`) is refused, not unpacked
        let Some(rel) = entry.enclosed_name() else {
            return Err(Error::input(format!(
                "{}: entry '{}' points outside the archive",
                path.display(),
                entry.name()
            )));
        };
        if rel.components().any(|c| matches!(c, Component::Normal(n) if skipped_dir(&n.to_string_lossy()))) {
            continue;
        }
        if entry.size() > MAX_FILE {
            return Err(Error::input(format!(
                "{}: '{}' unpacks to {} bytes, more than a source file can be ({MAX_FILE})",
                path.display(),
                entry.name(),
                entry.size()
            )));
        }
        let mut bytes = Vec::new();
        (&mut entry).take(MAX_FILE + 1).read_to_end(&mut bytes).map_err(|e| bad(&e))?;
        total += bytes.len() as u64;
        if bytes.len() as u64 > MAX_FILE || total > MAX_TOTAL {
            return Err(Error::input(format!("{}: unpacks to more than {MAX_TOTAL} bytes", path.display())));
        }
        files.push((rel, bytes));
    }
    files.sort();
    Ok(files)
}

/// The files with their common top folder dropped, when they all sit in one and it is not
/// `steps` itself.
fn strip_common_top(files: Vec<(PathBuf, Vec<u8>)>) -> Vec<(PathBuf, Vec<u8>)> {
    let top = |p: &Path| p.components().next().map(|c| c.as_os_str().to_os_string());
    let Some(first) = files.first().and_then(|(p, _)| top(p)) else { return files };
    let all_below = files.iter().all(|(p, _)| p.components().count() > 1 && top(p).as_ref() == Some(&first));
    if !all_below || first == "steps" {
        return files;
    }
    let stripped = files.into_iter().map(|(p, b)| (p.components().skip(1).collect(), b)).collect();
    strip_common_top(stripped)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::io::Write;

    fn dir(test: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("trax-submission-{test}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    #[test]
    fn only_the_steps_sources_are_taken_and_the_rest_is_listed() {
        let d = dir("folder");
        let root = d.join("alice");
        for (f, text) in [
            ("steps/04-hemisphere-sampling/src/lib.rs", "fn a() {}"),
            ("steps/04-hemisphere-sampling/src/extra/more.rs", "fn b() {}"),
            ("steps/04-hemisphere-sampling/tests/warps.rs", "tampered"),
            ("steps/04-hemisphere-sampling/Cargo.toml", "tampered"),
            ("Cargo.lock", "tampered"),
            ("target/debug/x", "build output"),
            (".git/HEAD", "ref"),
        ] {
            let p = root.join(f);
            std::fs::create_dir_all(p.parent().unwrap()).unwrap();
            std::fs::write(p, text).unwrap();
        }
        // read from above the folder: its one top folder is looked inside
        let s = Submission::read(&d).unwrap();
        let step = &s.steps["04-hemisphere-sampling"];
        assert_eq!(step.keys().cloned().collect::<Vec<_>>(), [PathBuf::from("extra/more.rs"), PathBuf::from("lib.rs")]);
        assert_eq!(step[Path::new("lib.rs")], b"fn a() {}");
        assert_eq!(
            s.ignored,
            ["Cargo.lock", "steps/04-hemisphere-sampling/Cargo.toml", "steps/04-hemisphere-sampling/tests/warps.rs"]
        );
        std::fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn a_zip_is_read_and_an_entry_outside_it_refused() {
        let d = dir("zip");
        let path = d.join("bob.zip");
        let mut zip = zip::ZipWriter::new(std::fs::File::create(&path).unwrap());
        let options = zip::write::SimpleFileOptions::default();
        zip.start_file("bob/steps/01-pixel-sampling/src/lib.rs", options).unwrap();
        zip.write_all(b"pub fn x() {}").unwrap();
        zip.start_file("bob/README.md", options).unwrap();
        zip.write_all(b"hi").unwrap();
        zip.finish().unwrap();
        let s = Submission::read(&path).unwrap();
        assert_eq!(s.steps["01-pixel-sampling"][Path::new("lib.rs")], b"pub fn x() {}");
        assert_eq!(s.ignored, ["README.md"]);

        let evil = d.join("evil.zip");
        let mut zip = zip::ZipWriter::new(std::fs::File::create(&evil).unwrap());
        zip.start_file("../../etc/steps/01-a/src/lib.rs", options).unwrap();
        zip.write_all(b"x").unwrap();
        zip.finish().unwrap();
        let e = Submission::read(&evil).unwrap_err().message;
        assert!(e.contains("points outside the archive"), "{e}");

        std::fs::write(d.join("notes.txt"), "x").unwrap();
        let e = Submission::read(&d.join("notes.txt")).unwrap_err().message;
        assert!(e.contains("a folder or a .zip file"), "{e}");
        let e = Submission::read(&d.join("missing")).unwrap_err().message;
        assert!(e.contains("no such submission"), "{e}");
        std::fs::write(d.join("broken.zip"), "not a zip").unwrap();
        let e = Submission::read(&d.join("broken.zip")).unwrap_err().message;
        assert!(e.contains("not a readable zip file"), "{e}");
        std::fs::remove_dir_all(&d).unwrap();
    }
}
