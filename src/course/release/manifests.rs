//! The manifests and the lock: what a student's `Cargo.toml` and `Cargo.lock` hold.

use super::*;

/// Whether the release holds `path` (relative), as a file or as a directory of files.
pub(super) fn holds(files: &BTreeMap<PathBuf, File>, path: &Path) -> bool {
    files.contains_key(path) || files.range(path.to_path_buf()..).next().is_some_and(|(p, _)| p.starts_with(path))
}

/// The root manifest a student gets, and the dependencies it no longer names: every line that
/// ends in [`INSTRUCTOR_LINE`] left out (the `instructor` feature's place among the defaults,
/// the dependencies of the root package's tests), and the release profile made for the edit
/// loop: no whole-program LTO and incremental, so that an edit to a step rebuilds `trax` in
/// seconds rather than a minute. The feature itself and its optional dependencies stay, so that
/// the lock stays Cargo's own; off, they are neither fetched nor built, and on, the build fails
/// for want of the sources the release leaves out.
pub fn student_manifest(manifest: &str) -> (String, BTreeSet<String>) {
    let mut out = String::with_capacity(manifest.len());
    let mut dropped = BTreeSet::new();
    let mut section = String::new();
    let mut in_release_profile = false;
    for line in manifest.split_inclusive('\n') {
        let trimmed = line.trim();
        if trimmed.starts_with('[') {
            section = trimmed.to_string();
            if in_release_profile {
                in_release_profile = false;
            }
            if section == "[profile.release]" {
                in_release_profile = true;
                out.push_str(STUDENT_RELEASE_PROFILE);
                continue;
            }
        }
        if in_release_profile {
            continue;
        }
        if trimmed.ends_with(INSTRUCTOR_LINE) {
            if section.ends_with("dependencies]")
                && let Some(name) = trimmed.split(['=', '.', ' ']).next().filter(|n| !n.is_empty())
            {
                dropped.insert(name.to_string());
            }
            continue;
        }
        out.push_str(line);
    }
    let out = without_empty_sections(&out);
    // a dependency kept on another line (a dev-dependency that is a dependency too) stays
    let mut section = "";
    let mut kept = BTreeSet::new();
    for line in out.lines().map(str::trim) {
        if line.starts_with('[') {
            section = line;
        } else if ["[dependencies]", "[dev-dependencies]", "[build-dependencies]"].contains(&section)
            && let Some(name) = line.split(['=', '.', ' ']).next()
        {
            kept.insert(name.to_string());
        }
    }
    dropped.retain(|d| !kept.contains(d));
    (out, dropped)
}

/// `manifest` without the `[features]` and `[...dependencies]` sections that hold nothing but
/// comments and blanks (all their lines were the instructor's), nor the comments just above them.
pub(super) fn without_empty_sections(manifest: &str) -> String {
    let lines: Vec<&str> = manifest.split_inclusive('\n').collect();
    let is_header = |l: &str| l.trim_start().starts_with('[');
    let mut keep = vec![true; lines.len()];
    for (k, line) in lines.iter().enumerate() {
        let header = line.trim();
        if !(is_header(line) && (header == "[features]" || header.ends_with("dependencies]"))) {
            continue;
        }
        let end = (k + 1..lines.len()).find(|&j| is_header(lines[j])).unwrap_or(lines.len());
        if lines[k + 1..end].iter().any(|l| !l.trim().is_empty() && !l.trim_start().starts_with('#')) {
            continue;
        }
        let mut start = k;
        while start > 0 && lines[start - 1].trim_start().starts_with('#') {
            start -= 1;
        }
        // the blank lines after the section go with it
        keep[start..end].iter_mut().for_each(|x| *x = false);
    }
    lines.iter().zip(keep).filter(|(_, k)| *k).map(|(l, _)| *l).collect()
}

/// The release profile of a student's release.
pub(super) const STUDENT_RELEASE_PROFILE: &str = "[profile.release]
# For the edit loop: without whole-program LTO and with incremental builds, an edit to a step
# rebuilds `trax` in a few seconds (the course's own workspace links it with LTO, for speed).
debug = \"line-tables-only\"
incremental = true
";

/// `Cargo.lock` with `dependencies` no longer among those of the workspace package `package`
/// (the entries themselves stay: [`prune_lock`] drops what nothing reaches any more).
pub fn drop_dependencies(lock: &str, package: &str, dependencies: &BTreeSet<String>) -> String {
    if dependencies.is_empty() {
        return lock.to_string();
    }
    let mut out = String::with_capacity(lock.len());
    let mut in_package = false;
    let mut in_list = false;
    for line in lock.split_inclusive('\n') {
        let trimmed = line.trim();
        if trimmed == "[[package]]" {
            in_package = false;
            in_list = false;
        } else if trimmed == format!("name = \"{package}\"") {
            in_package = true;
        } else if in_package && trimmed == "dependencies = [" {
            in_list = true;
        } else if in_list && trimmed == "]" {
            in_list = false;
        } else if in_list {
            // "name", "name version" or "name version (source)"
            let name = trimmed.trim_end_matches(',').trim_matches('"').split_whitespace().next().unwrap_or("");
            if dependencies.contains(name) {
                continue;
            }
        }
        out.push_str(line);
    }
    out
}

/// The root manifest with its `[workspace] members` reduced to what the release holds, and the
/// members dropped. The error is `line: message`.
pub(super) fn reduce_members(
    manifest: &str,
    files: &BTreeMap<PathBuf, File>,
) -> std::result::Result<(String, Vec<String>), String> {
    let mut section = String::new();
    let mut offset = 0;
    for (number, line) in manifest.split_inclusive('\n').enumerate() {
        let trimmed = line.trim();
        if trimmed.starts_with('[') {
            section = trimmed.to_string();
        }
        if section == "[workspace]" && trimmed.starts_with("members") && trimmed[7..].trim_start().starts_with('=') {
            let start = offset + line.find('[').ok_or(format!("{}: members is not a list", number + 1))?;
            let len = manifest[start..].find(']').ok_or(format!("{}: members has no closing ]", number + 1))?;
            let list = &manifest[start + 1..start + len];
            let members: Vec<String> =
                list.split(',').map(|m| m.trim().trim_matches('"').to_string()).filter(|m| !m.is_empty()).collect();
            let (kept, dropped): (Vec<String>, Vec<String>) = members.into_iter().partition(|m| {
                let dir = m.split_once('*').map_or(m.as_str(), |(head, _)| head).trim_end_matches('/');
                holds(files, Path::new(dir))
            });
            let list = kept.iter().map(|m| format!("\"{m}\"")).collect::<Vec<_>>().join(", ");
            let text = format!("{}[{list}]{}", &manifest[..start], &manifest[start + len + 1..]);
            return Ok((text, dropped));
        }
        offset += line.len();
    }
    Ok((manifest.to_string(), Vec::new()))
}

/// Errors for the `path = "..."` entries of a released manifest that point at something the
/// release does not hold.
pub(super) fn check_paths(manifest_path: &Path, manifest: &str, files: &BTreeMap<PathBuf, File>) -> Vec<String> {
    let dir = manifest_path.parent().unwrap_or(Path::new(""));
    let mut errors = Vec::new();
    for (number, line) in manifest.lines().enumerate() {
        // `path = "..."` alone on its line, or as a key of an inline table
        for piece in line.split([',', '{']) {
            let Some(value) = piece.trim_start().strip_prefix("path").map(str::trim_start) else { continue };
            let Some(value) = value.strip_prefix('=').map(str::trim_start).and_then(|v| v.strip_prefix('"')) else {
                continue;
            };
            let Some(end) = value.find('"') else { continue };
            let target = normalise(&dir.join(&value[..end]));
            if !holds(files, &target) {
                errors.push(format!(
                    "{}:{}: path \"{}\" points at {}, which the release leaves out",
                    slash(manifest_path),
                    number + 1,
                    &value[..end],
                    slash(&target)
                ));
            }
        }
    }
    errors
}

/// `a/b/../c` as `a/c` (no file system access).
pub fn normalise(path: &Path) -> PathBuf {
    let mut out = PathBuf::new();
    for c in path.components() {
        match c {
            Component::ParentDir => {
                out.pop();
            }
            Component::CurDir => {}
            c => out.push(c),
        }
    }
    out
}

/// `Cargo.lock` without the packages `dropped` and whatever only they needed: the packages kept
/// are those reachable from the remaining workspace packages (the entries without a `source`),
/// which is what Cargo writes for the reduced workspace.
pub fn prune_lock(lock: &str, dropped: &BTreeSet<String>) -> String {
    if dropped.is_empty() {
        return lock.to_string();
    }
    // the header, then one chunk a [[package]]
    let mut chunks: Vec<String> = vec![String::new()];
    for line in lock.split_inclusive('\n') {
        if line.trim_end() == "[[package]]" {
            chunks.push(String::new());
        }
        chunks.last_mut().expect("one chunk at least").push_str(line);
    }
    struct Pkg {
        name: String,
        version: String,
        local: bool,
        deps: Vec<String>,
    }
    let field = |chunk: &str, key: &str| {
        chunk.lines().find_map(|l| {
            l.strip_prefix(key)
                .and_then(|r| r.trim_start().strip_prefix('='))
                .map(|v| v.trim().trim_matches('"').to_string())
        })
    };
    let packages: Vec<Pkg> = chunks[1..]
        .iter()
        .map(|c| {
            let deps = match c.find("dependencies = [") {
                Some(k) => {
                    let list = &c[k + 16..];
                    let list = &list[..list.find(']').unwrap_or(list.len())];
                    list.split(',').map(|d| d.trim().trim_matches('"').to_string()).filter(|d| !d.is_empty()).collect()
                }
                None => Vec::new(),
            };
            Pkg {
                name: field(c, "name").unwrap_or_default(),
                version: field(c, "version").unwrap_or_default(),
                local: field(c, "source").is_none(),
                deps,
            }
        })
        .collect();
    // a dependency is "name", "name version" or "name version (source)"
    let find = |dep: &str| -> Vec<usize> {
        let mut parts = dep.split_whitespace();
        let name = parts.next().unwrap_or("");
        let version = parts.next();
        (0..packages.len())
            .filter(|&k| packages[k].name == name && version.is_none_or(|v| packages[k].version == v))
            .collect()
    };
    let mut reached = vec![false; packages.len()];
    let mut todo: Vec<usize> =
        (0..packages.len()).filter(|&k| packages[k].local && !dropped.contains(&packages[k].name)).collect();
    while let Some(k) = todo.pop() {
        if reached[k] {
            continue;
        }
        reached[k] = true;
        for dep in &packages[k].deps {
            todo.extend(find(dep));
        }
    }
    let mut out = chunks[0].clone();
    for (k, chunk) in chunks[1..].iter().enumerate() {
        if reached[k] {
            out.push_str(chunk);
        }
    }
    // the last chunk kept may have lost the blank line after it, or keep one too many
    let trimmed = out.trim_end_matches('\n').len();
    out.truncate(trimmed);
    out.push('\n');
    out
}
