//! What a student hands in: a folder laid out like the release, a zip of one, or a git checkout
//! of one. Only the sources of the steps (`steps/NN-name/src/**`) are taken; everything else in
//! it is listed, so that the report can say it was ignored.
//!
//! A path is taken only when every one of its components is a plain name: not empty, not `.`
//! or `..`, no `/` or `\\` inside, no drive (`C:`), no NUL, not absolute. A zip entry or a folder's
//! file that breaks this, a symbolic link (never followed) or any other special file is
//! *refused*: left out, and listed with the reason, for the report. Nothing of a submission can
//! name a file outside `steps/NN-name/src/` of its step ([`plain_components`]).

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
    /// What was not taken because of its name or kind: (the name as the submission gives it,
    /// why), in the submission's order.
    pub refused: Vec<(String, String)>,
}

impl Submission {
    /// Reads `path`: a folder, or a `.zip` file. A zip whose files all sit in one top folder
    /// (`student/steps/...`) is read from inside it, and so is a folder holding nothing but one
    /// folder.
    pub fn read(path: &Path) -> Result<Submission> {
        let mut refused = Vec::new();
        let files = if path.is_dir() {
            read_folder(path, &mut refused)?
        } else if path.extension().is_some_and(|e| e.eq_ignore_ascii_case("zip")) {
            read_zip(path, &mut refused)?
        } else if path.exists() {
            return Err(Error::usage(format!("{}: a submission is a folder or a .zip file", path.display())));
        } else {
            return Err(Error::usage(format!("{}: no such submission", path.display())));
        };
        let files = strip_common_top(files);
        let mut submission = Submission { origin: path.to_path_buf(), refused, ..Default::default() };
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

/// `name` split at `/`, when every component is a plain name (see the module's doc); else why
/// not. Zip entries are checked as their bytes name them, before anything makes a path of them.
pub fn plain_components(name: &str) -> std::result::Result<Vec<&str>, String> {
    if name.starts_with('/') {
        return Err("an absolute path".into());
    }
    if name.contains('\\') {
        return Err("a backslash in the name".into());
    }
    if name.contains('\0') {
        return Err("a NUL character in the name".into());
    }
    let parts: Vec<&str> = name.split('/').collect();
    for part in &parts {
        match *part {
            "" => return Err("an empty component (`//`, or a trailing `/`)".into()),
            "." => return Err("a `.` component".into()),
            ".." => return Err("a `..` component".into()),
            p if p.len() >= 2 && p.as_bytes()[1] == b':' && p.as_bytes()[0].is_ascii_alphabetic() => {
                return Err("a drive (`C:`)".into());
            }
            _ => {}
        }
    }
    Ok(parts)
}

/// Whether every component of `path` is a plain name.
pub fn is_plain(path: &Path) -> bool {
    path.to_str().is_some_and(|s| !s.is_empty() && plain_components(s).is_ok())
        && path.components().all(|c| matches!(c, Component::Normal(_)))
}

pub fn slash(path: &Path) -> String {
    path.components().map(|c| c.as_os_str().to_string_lossy()).collect::<Vec<_>>().join("/")
}

/// Whether a directory is left out of a submission altogether.
fn skipped_dir(name: &str) -> bool {
    matches!(name, ".git" | "target" | "__MACOSX")
}

fn read_folder(root: &Path, refused: &mut Vec<(String, String)>) -> Result<Vec<(PathBuf, Vec<u8>)>> {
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
            let file_name = entry.file_name();
            let Some(plain) = file_name.to_str().filter(|n| plain_components(n).is_ok()) else {
                refused.push((slash(&path), "a name that is not plain UTF-8 without `/` or `\\`".into()));
                continue;
            };
            if skipped_dir(plain) && kind.is_dir() {
                continue;
            }
            if kind.is_symlink() {
                // never followed: a link could point anywhere on the grader's machine
                refused.push((slash(&path), "a symbolic link (links are not followed)".into()));
                continue;
            }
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
            } else {
                refused.push((slash(&path), "not a regular file (a device, a FIFO or a socket)".into()));
            }
        }
    }
    files.sort();
    Ok(files)
}

fn read_zip(path: &Path, refused: &mut Vec<(String, String)>) -> Result<Vec<(PathBuf, Vec<u8>)>> {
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
        // the name as the archive holds it: `steps/01-a/src/../Cargo.toml` stays inside the
        // archive, yet it names a file outside `src/`, so every component must be plain
        let name = String::from_utf8_lossy(entry.name_raw()).into_owned();
        let parts = match plain_components(&name) {
            Ok(parts) => parts,
            Err(why) => {
                refused.push((name, why));
                continue;
            }
        };
        if entry.unix_mode().is_some_and(|m| m & 0o170000 == 0o120000) {
            refused.push((name, "a symbolic link (links are not followed)".into()));
            continue;
        }
        if parts.iter().any(|p| skipped_dir(p)) {
            continue;
        }
        let rel: PathBuf = parts.iter().collect();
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
    fn a_folders_links_and_special_files_are_refused_and_not_followed() {
        let d = dir("links");
        let src = d.join("s/steps/01-a/src");
        std::fs::create_dir_all(&src).unwrap();
        std::fs::write(src.join("lib.rs"), "fn a() {}").unwrap();
        std::os::unix::fs::symlink("/etc/hostname", src.join("host.rs")).unwrap();
        std::os::unix::fs::symlink("/etc", src.join("etc")).unwrap();
        let fifo = std::process::Command::new("mkfifo").arg(src.join("pipe.rs")).status();
        let s = Submission::read(&d.join("s")).unwrap();
        assert_eq!(s.steps["01-a"].keys().collect::<Vec<_>>(), [Path::new("lib.rs")]);
        let refused: Vec<&str> = s.refused.iter().map(|(n, _)| n.as_str()).collect();
        assert!(refused.contains(&"steps/01-a/src/host.rs") && refused.contains(&"steps/01-a/src/etc"), "{refused:?}");
        if fifo.is_ok_and(|s| s.success()) {
            assert!(s.refused.iter().any(|(n, r)| n == "steps/01-a/src/pipe.rs" && r.contains("not a regular file")));
        }
        std::fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn plain_components_only() {
        assert_eq!(plain_components("steps/01-a/src/lib.rs").unwrap(), ["steps", "01-a", "src", "lib.rs"]);
        for bad in ["", "a//b", "a/", "./a", "a/..", "/a", "a\\b", "c:/x", "a/\0"] {
            assert!(plain_components(bad).is_err(), "{bad:?}");
        }
        assert!(is_plain(Path::new("steps/01-a/src/lib.rs")));
        assert!(!is_plain(Path::new("steps/../x")) && !is_plain(Path::new("/x")) && !is_plain(Path::new("")));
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

        // every name that is not made of plain components is refused and listed, none taken
        let evil = d.join("evil.zip");
        let mut zip = zip::ZipWriter::new(std::fs::File::create(&evil).unwrap());
        let bad = [
            ("../../etc/steps/01-a/src/lib.rs", "`..`"),
            ("steps/01-a/src/../Cargo.toml", "`..`"),
            ("steps/01-a/src/../references/a.exr", "`..`"),
            ("steps/01-a/./src/lib.rs", "`.`"),
            ("steps/01-a/src//lib.rs", "empty"),
            ("/steps/01-a/src/lib.rs", "absolute"),
            ("steps\\01-a\\src\\lib.rs", "backslash"),
            ("C:/steps/01-a/src/lib.rs", "drive"),
        ];
        for (name, _) in bad {
            zip.start_file(name, options).unwrap();
            zip.write_all(b"tampered").unwrap();
        }
        zip.add_symlink("steps/01-a/src/link.rs", "/etc/hostname", options).unwrap();
        zip.start_file("steps/01-a/src/lib.rs", options).unwrap();
        zip.write_all(b"fine").unwrap();
        zip.finish().unwrap();
        let s = Submission::read(&evil).unwrap();
        assert_eq!(s.steps.keys().collect::<Vec<_>>(), ["01-a"]);
        assert_eq!(s.steps["01-a"].keys().collect::<Vec<_>>(), [Path::new("lib.rs")], "{:?}", s.steps);
        assert_eq!(s.steps["01-a"][Path::new("lib.rs")], b"fine");
        assert_eq!(s.refused.len(), bad.len() + 1, "{:?}", s.refused);
        for (name, why) in bad {
            let (_, reason) = s.refused.iter().find(|(n, _)| n == name).unwrap_or_else(|| panic!("{name} not refused"));
            assert!(reason.contains(why), "{name}: {reason}");
        }
        assert!(s.refused.iter().any(|(n, r)| n == "steps/01-a/src/link.rs" && r.contains("symbolic link")));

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
