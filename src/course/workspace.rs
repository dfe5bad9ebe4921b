//! What the course's commands share about a workspace: finding it, its crates' names, the step
//! a path belongs to. The steps themselves are the manifest's ([`super::manifest`]).

use std::fs;
use std::path::{Path, PathBuf};

use super::manifest;
use crate::error::{Error, Result};

/// The course workspace a command works on: `given` (its `--workspace`), or the one the
/// current directory is in.
pub fn given_or_current(given: Option<&Path>) -> Result<PathBuf> {
    match given {
        Some(dir) => Ok(dir.to_path_buf()),
        None => find_workspace(&std::env::current_dir().map_err(|e| Error::failed(format!("current directory: {e}")))?),
    }
}

/// The course workspace `dir` is in: the nearest directory, `dir` or above, with a `Cargo.toml`
/// that declares a workspace and the course manifest beside it.
pub fn find_workspace(dir: &Path) -> Result<PathBuf> {
    for d in dir.ancestors() {
        let manifest = d.join("Cargo.toml");
        if d.join(manifest::FILE).is_file() && fs::read_to_string(&manifest).is_ok_and(|m| m.contains("[workspace]")) {
            return Ok(d.to_path_buf());
        }
    }
    Err(Error::usage(format!(
        "{} is not inside the course's workspace (a Cargo.toml with [workspace] beside course.toml); give it with --workspace",
        dir.display()
    )))
}

/// The step a path (relative to the workspace) belongs to: the number of `steps/NN-name/`.
pub fn step_of(path: &Path) -> Option<u32> {
    let mut parts = path.components();
    if parts.next()?.as_os_str() != "steps" {
        return None;
    }
    let dir = parts.next()?.as_os_str().to_str()?;
    let (number, name) = dir.split_once('-')?;
    if name.is_empty() || !number.bytes().all(|b| b.is_ascii_digit()) {
        return None;
    }
    number.parse().ok()
}

/// The `name = "..."` of a manifest's `[package]` section.
pub fn package_name(manifest: &str) -> Option<String> {
    let mut in_package = false;
    for line in manifest.lines().map(str::trim) {
        if line.starts_with('[') {
            in_package = line == "[package]";
        } else if in_package
            && let Some(value) = line.strip_prefix("name").map(str::trim_start)
            && let Some(value) = value.strip_prefix('=')
        {
            return Some(value.trim().trim_matches('"').to_string());
        }
    }
    None
}
