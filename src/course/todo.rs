//! Where a student's step is unfinished: a panic's `file:line:column`, from a `todo!()` the
//! release left in place of a solution, turned into the function the student still has to
//! write, for `trax render` and `trax check` to name.

use std::fmt;
use std::path::{Path, PathBuf};

/// What `todo!` prints before its message.
pub const TODO_PREFIX: &str = "not yet implemented";

/// A place in the workspace's sources, as a panic names it.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Site {
    /// The path as the compiler saw it: relative to the workspace for the workspace's crates.
    pub file: PathBuf,
    pub line: usize,
    /// The function whose body holds the line, when the file could be read.
    pub function: Option<String>,
}

impl Site {
    /// The site of `location` (`file:line` or `file:line:column`), with the enclosing function
    /// looked up in `workspace`'s copy of the file (or the file itself, if absolute). `None`
    /// when `location` is not of that form.
    pub fn locate(location: &str, workspace: &Path) -> Option<Site> {
        let mut parts = location.rsplitn(3, ':');
        let (last, middle) = (parts.next()?, parts.next()?);
        let (file, line) = match (last.parse::<usize>(), middle.parse::<usize>(), parts.next()) {
            (Ok(_column), Ok(line), Some(file)) => (file, line),
            (Ok(line), _, _) => (location.rsplit_once(':')?.0, line),
            _ => return None,
        };
        if file.is_empty() || line == 0 {
            return None;
        }
        let function =
            std::fs::read_to_string(workspace.join(file)).ok().and_then(|source| enclosing_function(&source, line));
        Some(Site { file: PathBuf::from(file), line, function })
    }
}

impl fmt::Display for Site {
    /// "`sample_disc` in steps/04-hemisphere-sampling/src/lib.rs:123", or the place alone.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if let Some(function) = &self.function {
            write!(f, "`{function}` in ")?;
        }
        write!(f, "{}:{}", self.file.display(), self.line)
    }
}

/// The function whose body holds line `line` (1-based) of `source`: the nearest `fn NAME`
/// above it that is indented less than the line. Good enough for rustfmt-formatted code, where
/// a body is indented past its signature.
pub fn enclosing_function(source: &str, line: usize) -> Option<String> {
    let lines: Vec<&str> = source.lines().collect();
    let target = lines.get(line.checked_sub(1)?)?;
    let indent = |s: &str| s.len() - s.trim_start().len();
    let depth = indent(target);
    lines[..line - 1].iter().rev().filter(|l| !l.trim().is_empty() && indent(l) < depth).find_map(|l| fn_name(l))
}

/// `NAME` of a line declaring `fn NAME` (after any `pub`, `const`, `unsafe`, ...).
pub fn fn_name(line: &str) -> Option<String> {
    let code = line.split("//").next()?;
    let mut words = code.split(|c: char| !(c.is_alphanumeric() || c == '_')).filter(|w| !w.is_empty());
    words.by_ref().find(|w| *w == "fn")?;
    words.next().map(str::to_string)
}

/// A panic's message and place, told the student's way: a `todo!()` says which function is
/// still to write (and the task the release wrote in it), any other panic what it said and
/// where. `location` is `file:line:column` if known.
pub fn describe_panic(message: &str, location: Option<&str>, workspace: &Path) -> String {
    let site = location.and_then(|l| Site::locate(l, workspace));
    if let Some(task) = message.strip_prefix(TODO_PREFIX) {
        let task = task.trim_start_matches(':').trim();
        let place = site.map_or_else(|| "a function".to_string(), |s| s.to_string());
        return if task.is_empty() {
            format!("{place} is still todo!()")
        } else {
            format!("{place} is still todo!() ({task})")
        };
    }
    match site {
        Some(site) => format!("panicked at {site}: {message}"),
        None => format!("panicked: {message}"),
    }
}

/// The workspace this `trax` was built from (the student's release, or the instructor's tree),
/// where the sources a panic names are.
pub fn build_workspace() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

#[cfg(test)]
mod tests {
    use super::*;

    const SOURCE: &str = "\
/// Doc.
pub fn sample_disc(u: f32) -> f32 {
    let _ = u;
    todo!(\"step 04: sample the disc\")
}

impl Onb {
    pub const fn from_normal(n: Vec3) -> Onb {
        // fn in a comment
        panic!(\"x\")
    }
}
";

    #[test]
    fn the_enclosing_function_is_the_nearest_fn_indented_less() {
        assert_eq!(enclosing_function(SOURCE, 4).as_deref(), Some("sample_disc"));
        assert_eq!(enclosing_function(SOURCE, 3).as_deref(), Some("sample_disc"));
        assert_eq!(enclosing_function(SOURCE, 10).as_deref(), Some("from_normal"));
        assert_eq!(enclosing_function(SOURCE, 1), None);
        assert_eq!(enclosing_function(SOURCE, 99), None);
    }

    #[test]
    fn a_location_reads_with_or_without_its_column() {
        let dir = std::env::temp_dir().join(format!("trax-todo-{}", std::process::id()));
        std::fs::create_dir_all(dir.join("steps/04/src")).unwrap();
        std::fs::write(dir.join("steps/04/src/lib.rs"), SOURCE).unwrap();
        let site = Site::locate("steps/04/src/lib.rs:4:5", &dir).unwrap();
        assert_eq!(site.to_string(), "`sample_disc` in steps/04/src/lib.rs:4");
        assert_eq!(Site::locate("steps/04/src/lib.rs:4", &dir).unwrap(), site);
        // a file that is not there gives the place alone
        assert_eq!(Site::locate("steps/05/src/lib.rs:7:1", &dir).unwrap().to_string(), "steps/05/src/lib.rs:7");
        assert_eq!(Site::locate("no place", &dir), None);
        let todo =
            describe_panic("not yet implemented: step 04: sample the disc", Some("steps/04/src/lib.rs:4:5"), &dir);
        assert_eq!(todo, "`sample_disc` in steps/04/src/lib.rs:4 is still todo!() (step 04: sample the disc)");
        let other = describe_panic("index out of bounds", Some("steps/04/src/lib.rs:10:9"), &dir);
        assert_eq!(other, "panicked at `from_normal` in steps/04/src/lib.rs:10: index out of bounds");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_file_under_steps_belongs_to_its_step() {
        use crate::course::workspace::step_of;
        assert_eq!(step_of(Path::new("steps/04-hemisphere-sampling/src/lib.rs")), Some(4));
        assert_eq!(step_of(Path::new("trax-sim/src/lib.rs")), None);
        assert_eq!(step_of(Path::new("steps/notes/x.rs")), None);
    }
}
