//! The plan: the workspace read, every file of the release settled in memory.

use super::*;

/// Reads `workspace` and settles the release: every file's contents, the blocks replaced and
/// kept, what stays out. Every error found is reported, one `file:line: message` a line.
pub fn plan(workspace: &Path, through: Option<u32>) -> Result<Plan> {
    if !workspace.join("Cargo.toml").is_file() || !workspace.join("steps").is_dir() {
        return Err(Error::usage(format!(
            "{}: not a course workspace (no Cargo.toml or no steps/)",
            workspace.display()
        )));
    }
    let ignored = Ignore::read(workspace);
    let mut files = BTreeMap::new();
    let mut left_out = Vec::new();
    let mut errors = Vec::new();

    let mut top: Vec<_> = read_dir_sorted(workspace)?;
    top.retain(|name| {
        let keep = RELEASED.contains(&name.as_str());
        if !keep {
            let dir = workspace.join(name).is_dir();
            left_out.push(if dir { format!("{name}/") } else { name.clone() });
        }
        keep
    });
    for name in &top {
        collect(workspace, Path::new(name), &ignored, &mut files, &mut left_out, &mut errors)?;
    }

    let steps = crate::course::manifest::Course::load(workspace)?.steps;
    let last = steps.iter().map(|s| s.number).max().unwrap_or(0);
    let through = match through {
        Some(n) if n > last => {
            return Err(Error::usage(format!("--through {n}: the course has steps 1 to {last}")));
        }
        Some(n) => n,
        None => 0,
    };

    // mdBook's anchors: in a step, only as lines of their own, which the release removes
    for (path, file) in &files {
        if path.starts_with("steps")
            && let Ok(text) = std::str::from_utf8(&file.contents)
        {
            errors.extend(misplaced_anchors(path, text));
        }
    }

    // the solution blocks
    let mut removed = Vec::new();
    let mut kept = Vec::new();
    let mut origins = BTreeMap::new();
    let rust_files: Vec<PathBuf> = files.keys().filter(|p| p.extension().is_some_and(|e| e == "rs")).cloned().collect();
    for path in rust_files {
        let file = files.get_mut(&path).expect("listed");
        let Ok(source) = std::str::from_utf8(&file.contents) else {
            errors.push(format!("{}: not UTF-8", slash(&path)));
            continue;
        };
        let blocks = match markers::find_blocks(&path, source) {
            Ok(blocks) => blocks,
            Err(e) => {
                errors.push(e.to_string());
                continue;
            }
        };
        if blocks.is_empty() {
            continue;
        }
        let Some(step) = step_of(&path) else {
            for b in &blocks {
                errors.push(format!(
                    "{}:{}: a solution block outside a step's crate (steps/NN-name/): solutions belong to a step",
                    slash(&path),
                    b.begin
                ));
            }
            continue;
        };
        let solution = |b: &Block, todo_line| Solution {
            file: path.clone(),
            step,
            block: b.clone(),
            doc: markers::doc_summary(source, b.fn_line),
            lines: markers::block_lines(source, b).into_iter().map(String::from).collect(),
            todo_line,
        };
        if step <= through {
            kept.extend(blocks.iter().map(|b| solution(b, None)));
            continue;
        }
        let replacements: Vec<Vec<(String, usize)>> = blocks.iter().map(|b| released_block(source, b, step)).collect();
        let replaced = markers::splice_blocks(
            source,
            blocks.iter().zip(&replacements).map(|(b, lines)| (b, lines.iter().map(|(l, _)| l.as_str()).collect())),
        );
        // the imports only the solutions used, allowed to be unused until the student's code uses them
        let solutions_text: String =
            blocks.iter().flat_map(|b| markers::block_lines(source, b)).collect::<Vec<_>>().join("\n");
        let allow = markers::imports_for_solutions(&replaced, &solutions_text);
        let released = allow_unused(&replaced, &allow);
        // where each todo! landed: blocks are in order, each shifts the later ones, and so
        // does each allow line above it
        let mut shift: isize = 0;
        // where each released line comes from: each block's lines become its replacement's,
        // lines the release writes, and the anchor lines it keeps
        let mut origin = Vec::new();
        let mut next = 1;
        for (b, lines) in blocks.iter().zip(&replacements) {
            // the todo! is the last line the release writes
            let at = lines.iter().rposition(|(_, from)| *from == 0).unwrap_or(0);
            let todo_line = (b.begin as isize + shift) as usize + at;
            let todo_line = todo_line + allow.iter().filter(|&&l| l < todo_line).count();
            removed.push(solution(b, Some(todo_line)));
            shift += lines.len() as isize - (b.end - b.begin + 1) as isize;
            origin.extend(next..b.begin);
            origin.extend(lines.iter().map(|(_, from)| *from));
            next = b.end + 1;
        }
        origin.extend(next..=source.split_inclusive('\n').count());
        let mut with_allow = Vec::with_capacity(origin.len() + allow.len());
        for (k, &from) in origin.iter().enumerate() {
            if allow.contains(&(k + 1)) {
                with_allow.push(0);
            }
            with_allow.push(from);
        }
        origins.insert(path.clone(), with_allow);
        file.contents = released.into_bytes();
    }

    // the manifest's functions of each step are exactly those with a solution block (known
    // once every file's markers could be read)
    let markers_read = errors.is_empty();
    for step in steps.iter().filter(|_| markers_read) {
        let mut blocks: Vec<&str> = removed
            .iter()
            .chain(&kept)
            .filter(|s| s.step == step.number)
            .map(|s| crate::course::manifest::last_segment(&s.block.function))
            .collect();
        blocks.sort();
        blocks.dedup();
        let mut listed: Vec<&str> = step.functions.iter().map(|f| crate::course::manifest::last_segment(f)).collect();
        listed.sort();
        listed.dedup();
        if blocks != listed {
            errors.push(format!(
                "course.toml: step {}: functions lists {}, but the solution blocks of {} are in {}",
                step.number,
                listed.join(", "),
                slash(&step.path),
                blocks.join(", ")
            ));
        }
    }

    // the manifests and the lock
    let mut dropped_members = Vec::new();
    let mut dropped_dependencies = BTreeSet::new();
    let mut root_package = None;
    if let Some(manifest) =
        files.get(Path::new("Cargo.toml")).map(|f| String::from_utf8_lossy(&f.contents).into_owned())
    {
        root_package = package_name(&manifest);
        let (manifest, dropped) = student_manifest(&manifest);
        dropped_dependencies = dropped;
        match reduce_members(&manifest, &files) {
            Ok((text, dropped)) => {
                files.insert("Cargo.toml".into(), File { contents: text.into_bytes(), executable: false });
                dropped_members = dropped;
            }
            Err(e) => errors.push(format!("Cargo.toml:{e}")),
        }
    }
    for (path, file) in &files {
        if path.file_name().is_some_and(|n| n == "Cargo.toml") {
            errors.extend(check_paths(path, &String::from_utf8_lossy(&file.contents), &files));
        }
    }
    if let Some(lock) = files.get(Path::new("Cargo.lock")) {
        let mut dropped_packages = BTreeSet::new();
        for member in &dropped_members {
            if let Some(name) =
                fs::read_to_string(workspace.join(member).join("Cargo.toml")).ok().and_then(|m| package_name(&m))
            {
                dropped_packages.insert(name);
            }
        }
        let mut lock = String::from_utf8_lossy(&lock.contents).into_owned();
        if let Some(root) = &root_package {
            lock = drop_dependencies(&lock, root, &dropped_dependencies);
        }
        let pruned = prune_lock(&lock, &dropped_packages);
        files.insert("Cargo.lock".into(), File { contents: pruned.into_bytes(), executable: false });
    }

    let mut plan = Plan {
        workspace: workspace.to_path_buf(),
        through,
        files,
        steps,
        removed,
        kept,
        left_out,
        dropped_members,
        origins,
    };
    let readme = student_readme(&plan);
    plan.files.insert("README.md".into(), File { contents: readme.into_bytes(), executable: false });
    let stamp = match plan.through {
        0 => "A student release of the course, written by `trax release`: every step's solutions are todo!().\n"
            .to_string(),
        n => format!(
            "A student release of the course, written by `trax release --through {n}`: the solutions of steps 1 to {n} are in it, the later ones are todo!().\n"
        ),
    };
    plan.files.insert(STAMP.into(), File { contents: stamp.into_bytes(), executable: false });
    errors.extend(book_includes(&plan.files));
    errors.extend(leaks(&plan));
    if !errors.is_empty() {
        return Err(Error::input(format!(
            "{}\nnothing was written ({} problem{})",
            errors.join("\nerror: "),
            errors.len(),
            if errors.len() == 1 { "" } else { "s" }
        )));
    }
    Ok(plan)
}

/// What an `#[allow(unused_imports)]` above an import says.
pub const ALLOW_IMPORT: &str =
    "#[allow(unused_imports)] // what you write will use these; delete this line once it does";

/// `source` with [`ALLOW_IMPORT`] above each of the given lines (1-based), indented as it.
pub(super) fn allow_unused(source: &str, lines: &[usize]) -> String {
    let mut out = String::with_capacity(source.len());
    for (k, line) in source.split_inclusive('\n').enumerate() {
        if lines.contains(&(k + 1)) {
            let indent = &line[..line.len() - line.trim_start().len()];
            let newline = if line.ends_with("\r\n") { "\r\n" } else { "\n" };
            out += &format!("{indent}{ALLOW_IMPORT}{newline}");
        }
        out += line;
    }
    out
}

pub(super) fn read_dir_sorted(dir: &Path) -> Result<Vec<String>> {
    let entries = fs::read_dir(dir).map_err(|e| Error::input(format!("{}: {e}", dir.display())))?;
    let mut names = Vec::new();
    for entry in entries {
        let entry = entry.map_err(|e| Error::input(format!("{}: {e}", dir.display())))?;
        names.push(entry.file_name().to_string_lossy().into_owned());
    }
    names.sort();
    Ok(names)
}

/// Adds `rel` (a file or a directory, relative to `root`) to `files`, leaving out what a
/// release never holds.
pub(super) fn collect(
    root: &Path,
    rel: &Path,
    ignored: &Ignore,
    files: &mut BTreeMap<PathBuf, File>,
    left_out: &mut Vec<String>,
    errors: &mut Vec<String>,
) -> Result<()> {
    let path = root.join(rel);
    let meta = fs::metadata(&path).map_err(|e| Error::input(format!("{}: {e}", path.display())))?;
    let name = rel.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    if ignored.matches(rel) {
        return Ok(());
    }
    if INSTRUCTOR_ONLY.iter().any(|p| rel == Path::new(p)) {
        left_out.push(if meta.is_dir() { format!("{}/", slash(rel)) } else { slash(rel) });
        return Ok(());
    }
    if meta.is_dir() {
        if rel.components().count() > 1 && (name == "target" || name == "grading") {
            left_out.push(format!("{}/", slash(rel)));
            return Ok(());
        }
        let ignored = ignored.within(root, rel);
        for child in read_dir_sorted(&path)? {
            collect(root, &rel.join(child), &ignored, files, left_out, errors)?;
        }
        return Ok(());
    }
    if name.ends_with(".snap.new") || name.ends_with(".pending-snap") {
        return Ok(());
    }
    if name.ends_with(".snap") && rel.starts_with("steps") {
        errors.push(format!(
            "{}: a snapshot under steps/ holds a solution's output byte for byte; snapshots are the instructor's (tests/snapshots/)",
            slash(rel)
        ));
        return Ok(());
    }
    let contents = fs::read(&path).map_err(|e| Error::input(format!("{}: {e}", path.display())))?;
    files.insert(rel.to_path_buf(), File { contents, executable: is_executable(&meta) });
    Ok(())
}

#[cfg(unix)]
pub(super) fn is_executable(meta: &fs::Metadata) -> bool {
    use std::os::unix::fs::PermissionsExt;
    meta.permissions().mode() & 0o111 != 0
}

#[cfg(not(unix))]
pub(super) fn is_executable(_meta: &fs::Metadata) -> bool {
    false
}

/// A path with `/` between its components, as the messages show paths.
pub(super) fn slash(path: &Path) -> String {
    path.components().map(|c| c.as_os_str().to_string_lossy()).collect::<Vec<_>>().join("/")
}

/// The workspace's `.gitignore` files, read simply: the top one, and each one of a directory
/// below it (`slides/.gitignore`), whose patterns speak of what is under that directory. A
/// pattern with a leading `/` names a path from the file's directory, any other a file or
/// directory name anywhere below it; `*` stands for any characters.
#[derive(Clone)]
pub(super) struct Ignore {
    /// Each pattern with the directory (relative, `/`-separated, empty at the top) of the
    /// `.gitignore` it is in.
    patterns: Vec<(String, String)>,
}

impl Ignore {
    fn read(workspace: &Path) -> Ignore {
        Ignore { patterns: Vec::new() }.within(workspace, Path::new(""))
    }

    /// These patterns and those of `root/dir/.gitignore`, if there is one.
    fn within(&self, root: &Path, dir: &Path) -> Ignore {
        let mut out = self.clone();
        let text = fs::read_to_string(root.join(dir).join(".gitignore")).unwrap_or_default();
        let base = slash(dir);
        out.patterns.extend(
            text.lines()
                .map(str::trim)
                .filter(|l| !l.is_empty() && !l.starts_with('#') && !l.starts_with('!'))
                .map(|l| (base.clone(), l.trim_end_matches('/').to_string())),
        );
        out
    }

    fn matches(&self, rel: &Path) -> bool {
        let path = slash(rel);
        let name = rel.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
        self.patterns.iter().any(|(base, p)| {
            let Some(below) =
                (if base.is_empty() { Some(path.as_str()) } else { path.strip_prefix(&format!("{base}/")) })
            else {
                return false;
            };
            match p.strip_prefix('/') {
                Some(anchored) => glob(anchored, below),
                None => glob(p, &name),
            }
        })
    }
}

/// `text` matches `pattern`, in which `*` stands for any characters.
pub(super) fn glob(pattern: &str, text: &str) -> bool {
    match pattern.split_once('*') {
        None => pattern == text,
        Some((head, tail)) => text
            .strip_prefix(head)
            .is_some_and(|rest| (0..=rest.len()).filter(|&k| rest.is_char_boundary(k)).any(|k| glob(tail, &rest[k..]))),
    }
}
