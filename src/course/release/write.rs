//! Writing: staged beside the destination, built if asked, renamed into place.

use super::*;

/// How [`write()`] puts the release in place.
#[derive(Clone, Debug, Default)]
pub struct WriteOptions {
    /// Replace `out` if it is an earlier release (it holds [`STAMP`]).
    pub force: bool,
    /// Build the release before putting it in place.
    pub check: bool,
    /// The target directory of that build; by default a temporary one beside `out`, removed
    /// after the build.
    pub target_dir: Option<PathBuf>,
}

/// Writes `plan` to `out`: into a temporary directory beside it, built there with `--check`,
/// then renamed to `out`. `out` must not exist, or be an empty directory, or, with
/// [`WriteOptions::force`], an earlier release. On any error nothing is left behind.
pub fn write(plan: &Plan, out: &Path, options: &WriteOptions) -> Result<()> {
    let out = std::path::absolute(out).map_err(|e| Error::usage(format!("{}: {e}", out.display())))?;
    let name = out.file_name().ok_or_else(|| Error::usage(format!("--out {}: names no directory", out.display())))?;
    let parent = out.parent().ok_or_else(|| Error::usage(format!("--out {}: names no directory", out.display())))?;
    if !parent.is_dir() {
        return Err(Error::usage(format!("--out {}: {} is not a directory", out.display(), parent.display())));
    }
    check_place(&plan.workspace, &out)?;
    let replace = match fs::read_dir(&out).map(|mut entries| entries.next().is_none()) {
        Ok(true) => Replace::Empty,
        Ok(false) if options.force && out.join(STAMP).is_file() => Replace::Release,
        Ok(_) if options.force => {
            return Err(Error::usage(format!(
                "--out {}: the directory is not empty and is no release (it has no {STAMP}); --force replaces only an earlier release",
                out.display()
            )));
        }
        Ok(_) => {
            return Err(Error::usage(format!(
                "--out {}: the directory is not empty (--force replaces an earlier release)",
                out.display()
            )));
        }
        Err(_) if out.exists() => {
            return Err(Error::usage(format!("--out {}: exists and is not a directory", out.display())));
        }
        Err(_) => Replace::Nothing,
    };
    let name = name.to_string_lossy();
    let pid = std::process::id();
    let staging = parent.join(format!(".{name}.release-{pid}"));
    let result = stage(plan, &staging, options, parent, &name)
        .and_then(|()| put_in_place(&staging, &out, replace, parent, &name));
    if result.is_err() {
        let _ = fs::remove_dir_all(&staging);
    }
    result
}

#[derive(Clone, Copy)]
pub(super) enum Replace {
    Nothing,
    Empty,
    Release,
}

/// Refuses an `out` that is the workspace, holds it, or lies inside a part of it that is
/// released (the release would copy itself).
pub(super) fn check_place(workspace: &Path, out: &Path) -> Result<()> {
    let workspace = fs::canonicalize(workspace).map_err(|e| Error::input(format!("{}: {e}", workspace.display())))?;
    // the nearest existing ancestor, canonical, and the rest as given
    let mut existing = out.to_path_buf();
    let mut rest = Vec::new();
    while !existing.exists() {
        rest.push(existing.file_name().map(|n| n.to_os_string()).unwrap_or_default());
        if !existing.pop() {
            break;
        }
    }
    let mut out_abs = fs::canonicalize(&existing).unwrap_or(existing);
    out_abs.extend(rest.iter().rev());
    if workspace.starts_with(&out_abs) {
        return Err(Error::usage(format!("--out {}: holds the workspace itself", out.display())));
    }
    if let Ok(inside) = out_abs.strip_prefix(&workspace)
        && let Some(top) = inside.components().next()
        && RELEASED.contains(&top.as_os_str().to_string_lossy().as_ref())
    {
        return Err(Error::usage(format!(
            "--out {}: inside the workspace's {}, which the release copies",
            out.display(),
            top.as_os_str().to_string_lossy()
        )));
    }
    Ok(())
}

pub(super) fn io(path: &Path) -> impl Fn(std::io::Error) -> Error + '_ {
    move |e| Error::failed(format!("{}: {e}", path.display()))
}

pub(super) fn stage(plan: &Plan, staging: &Path, options: &WriteOptions, parent: &Path, name: &str) -> Result<()> {
    if staging.exists() {
        fs::remove_dir_all(staging).map_err(io(staging))?;
    }
    fs::create_dir(staging).map_err(io(staging))?;
    for (rel, file) in &plan.files {
        let path = staging.join(rel);
        if let Some(dir) = path.parent() {
            fs::create_dir_all(dir).map_err(io(dir))?;
        }
        fs::write(&path, &file.contents).map_err(io(&path))?;
        #[cfg(unix)]
        if file.executable {
            use std::os::unix::fs::PermissionsExt;
            fs::set_permissions(&path, fs::Permissions::from_mode(0o755)).map_err(io(&path))?;
        }
    }
    if options.check {
        build(staging, options.target_dir.as_deref(), parent, name)?;
    }
    Ok(())
}

/// `cargo build --locked --offline` in the staged release. The compiler's errors, one line each
/// (`--message-format short`: `file:line:column: error...`, paths from the release's top), make
/// the error's message; the files' lines are the released files'.
pub(super) fn build(staging: &Path, target_dir: Option<&Path>, parent: &Path, name: &str) -> Result<()> {
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    let own_target = target_dir.is_none();
    let target = match target_dir {
        Some(dir) => dir.to_path_buf(),
        None => parent.join(format!(".{name}.release-target-{}", std::process::id())),
    };
    eprintln!("checking the release: cargo build --locked --offline (a few minutes for a full build)");
    let output = Command::new(&cargo)
        .args(["build", "--locked", "--offline", "--message-format", "short"])
        .current_dir(staging)
        .env("CARGO_TARGET_DIR", &target)
        .output();
    if own_target {
        let _ = fs::remove_dir_all(&target);
    }
    match output {
        Ok(o) if o.status.success() => Ok(()),
        Ok(o) => {
            let stderr = String::from_utf8_lossy(&o.stderr);
            let errors: Vec<&str> =
                stderr.lines().filter(|l| l.contains(": error") || l.starts_with("error: failed")).collect();
            let shown = if errors.is_empty() {
                stderr.lines().rev().take(20).collect::<Vec<_>>().into_iter().rev().collect::<Vec<_>>()
            } else {
                errors
            };
            Err(Error::failed(format!(
                "the release does not build (cargo build --locked --offline: {}):\n{}\nnothing was written",
                o.status,
                shown.join("\n")
            )))
        }
        Err(e) => Err(Error::failed(format!("could not run {}: {e}; nothing was written", cargo.to_string_lossy()))),
    }
}

pub(super) fn put_in_place(staging: &Path, out: &Path, replace: Replace, parent: &Path, name: &str) -> Result<()> {
    match replace {
        Replace::Nothing => fs::rename(staging, out).map_err(io(out)),
        Replace::Empty => {
            fs::remove_dir(out).map_err(io(out))?;
            fs::rename(staging, out).map_err(io(out))
        }
        Replace::Release => {
            let old = parent.join(format!(".{name}.old-{}", std::process::id()));
            fs::rename(out, &old).map_err(io(out))?;
            if let Err(e) = fs::rename(staging, out) {
                let _ = fs::rename(&old, out);
                return Err(io(out)(e));
            }
            fs::remove_dir_all(&old).map_err(io(&old))
        }
    }
}

/// What `trax release` prints when it is done.
pub fn summary(plan: &Plan, out: &Path) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "Wrote {}: {} files, {:.1} MB, from {}",
        out.display(),
        plan.files.len(),
        plan.bytes() as f64 / 1e6,
        plan.workspace.display()
    );
    let per_step = |list: &[Solution]| {
        let mut counts: BTreeMap<u32, usize> = BTreeMap::new();
        for r in list {
            *counts.entry(r.step).or_default() += 1;
        }
        counts.iter().map(|(step, n)| format!("step {step:02}: {n}")).collect::<Vec<_>>().join(", ")
    };
    let _ = writeln!(s, "  solutions replaced by todo!(): {} ({})", plan.removed.len(), per_step(&plan.removed));
    if plan.through > 0 {
        let _ = writeln!(
            s,
            "  solutions kept (--through {}): {} ({})",
            plan.through,
            plan.kept.len(),
            per_step(&plan.kept)
        );
    }
    let mut left_out = plan.left_out.clone();
    for entry in left_out.iter_mut().filter(|e| *e == "README.md") {
        entry.push_str(" (the student README replaces it)");
    }
    for member in &plan.dropped_members {
        if let Some(entry) = left_out.iter_mut().find(|e| e.trim_end_matches('/') == member) {
            entry.push_str(" (and its workspace membership)");
        }
    }
    let _ = writeln!(s, "  left out: {}", left_out.join(", "));
    let _ = writeln!(s, "  the student README is {}", out.join("README.md").display());
    s
}
