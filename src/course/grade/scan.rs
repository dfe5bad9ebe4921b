//! What a submission's sources may not say. The student's crate is compiled outside the
//! sandbox, so nothing in it may read a file or the environment while compiling, or run code
//! before the test harness has taken its verdict channel:
//!
//! - the names `include`, `include_str`, `include_bytes`, `env`, `option_env` (files and
//!   environment read at compile time), `asm`, `global_asm`, `naked_asm` (code the compiler
//!   does not check, which can run before `main`), `unsafe`, `debugger_visualizer` (a file
//!   embedded in the binary), anywhere in code: a macro can paste a name wherever it likes, so
//!   they count as identifiers, not only before `!` (`r#include` is `include` too);
//! - an attribute other than the plain ones code needs (`allow`, `derive`, `inline`, `cfg`,
//!   `doc`, ...: [`ALLOWED_ATTRIBUTES`]): `#[path = ...]` reads any file as a module, `#[link]`
//!   links any library, `#[cfg_attr]` hides another attribute; and an attribute holding `$`
//!   (one a macro fills in), or a `#` that does not open an attribute at all.
//!
//! Strings, characters and comments are not code (the release's lexer, [`crate::course::markers`]).
//! The build script and the proc-macros the build runs are the course's: a submission holds
//! only `src/` files, and the grading tree's manifests are the course's own (`tests/grade.rs`
//! proves no target of the tree that runs at build time has a student's file).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use crate::course::markers::{Tok, lex};

/// Names refused anywhere in a submission's code, with why.
pub const FORBIDDEN_NAMES: &[(&str, &str)] = &[
    ("include", "it compiles another file's text"),
    ("include_str", "it reads a file while compiling"),
    ("include_bytes", "it reads a file while compiling"),
    ("env", "it reads the environment (`env!` while compiling, `std::env` while running)"),
    ("option_env", "it reads the environment while compiling"),
    ("asm", "inline assembly is not checked by the compiler"),
    ("global_asm", "assembly outside any function can run before the tests start"),
    ("naked_asm", "inline assembly is not checked by the compiler"),
    ("unsafe", "unsafe code is not allowed in the course"),
    ("debugger_visualizer", "it embeds a file in the binary"),
];

/// The attributes a submission may use (the first name inside `#[...]` or `#![...]`).
pub const ALLOWED_ATTRIBUTES: &[&str] = &[
    "allow",
    "warn",
    "deny",
    "forbid",
    "expect",
    "derive",
    "inline",
    "cold",
    "must_use",
    "track_caller",
    "doc",
    "cfg",
    "test",
    "should_panic",
    "ignore",
    "rustfmt",
    "clippy",
    "deprecated",
    "non_exhaustive",
    "repr",
    "default",
];

/// A refused construct: the file (as the course names it, `steps/NN-name/src/...`), its line,
/// and what is wrong.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Refusal {
    pub file: String,
    pub line: usize,
    pub message: String,
}

impl std::fmt::Display for Refusal {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}:{}: {}", self.file, self.line, self.message)
    }
}

/// Every refused construct of one step's sources (`files`: below `src/`, as submitted), in file
/// and line order. Files other than `.rs` are not compiled (nothing may include them), so they
/// are not read.
pub fn step(step_dir: &str, files: &BTreeMap<PathBuf, Vec<u8>>) -> Vec<Refusal> {
    let mut found = Vec::new();
    for (below, bytes) in files {
        if is_scanned(below) {
            let name = format!("steps/{step_dir}/src/{}", super::submission::slash(below));
            found.extend(source(&name, bytes));
        }
    }
    found
}

/// The refused constructs of one source file called `file`.
pub fn source(file: &str, bytes: &[u8]) -> Vec<Refusal> {
    let mut tokens: Vec<(Tok, usize)> = Vec::new();
    let _ = lex::<()>(bytes, &mut |tok, line| {
        if !matches!(tok, Tok::LineComment { .. } | Tok::BlockComment(_)) {
            tokens.push((tok, line));
        }
        Ok(())
    });
    let refuse = |line: usize, message: String| Refusal { file: file.to_string(), line, message };
    let mut found = Vec::new();
    for (tok, line) in &tokens {
        if let Tok::Ident(name) = tok
            && let Some((_, why)) = FORBIDDEN_NAMES.iter().find(|(n, _)| n == name)
        {
            found.push(refuse(*line, format!("`{name}` is not allowed in a submission: {why}")));
        }
    }
    let mut k = 0;
    while k < tokens.len() {
        if tokens[k].0 != Tok::Punct(b'#') {
            k += 1;
            continue;
        }
        let line = tokens[k].1;
        let mut open = k + 1;
        if tokens.get(open).is_some_and(|(t, _)| *t == Tok::Punct(b'!')) {
            open += 1;
        }
        if tokens.get(open).is_none_or(|(t, _)| *t != Tok::Punct(b'[')) {
            found.push(refuse(line, "a `#` that does not open an attribute (`#[...]`) is not allowed".into()));
            k += 1;
            continue;
        }
        // the attribute's tokens, to its matching `]`
        let mut depth = 0usize;
        let mut end = open;
        while end < tokens.len() {
            match tokens[end].0 {
                Tok::Punct(b'[' | b'(' | b'{') => depth += 1,
                Tok::Punct(b']' | b')' | b'}') => {
                    depth -= 1;
                    if depth == 0 {
                        break;
                    }
                }
                _ => {}
            }
            end += 1;
        }
        let inside = &tokens[open + 1..end.min(tokens.len())];
        if inside.iter().any(|(t, _)| *t == Tok::Punct(b'$')) {
            found.push(refuse(line, "an attribute a macro fills in (`#[$...]`) is not allowed".into()));
        } else {
            match inside.first() {
                Some((Tok::Ident(name), _)) if ALLOWED_ATTRIBUTES.contains(&name.as_str()) => {}
                Some((Tok::Ident(name), _)) => found.push(refuse(
                    line,
                    format!(
                        "the attribute `#[{name}]` is not allowed in a submission (only {})",
                        ALLOWED_ATTRIBUTES.iter().map(|a| format!("`{a}`")).collect::<Vec<_>>().join(", ")
                    ),
                )),
                _ => found.push(refuse(line, "an attribute that does not start with a name is not allowed".into())),
            }
        }
        k = end + 1;
    }
    found.sort_by_key(|r| r.line);
    found
}

/// The refusals of a whole step, as the problem its report shows ("refused: ..."), at most ten.
pub fn problem(refusals: &[Refusal]) -> String {
    let mut lines: Vec<String> = refusals.iter().take(10).map(Refusal::to_string).collect();
    if refusals.len() > 10 {
        lines.push(format!("... and {} more", refusals.len() - 10));
    }
    format!(
        "refused: the step's sources use what a submission may not (nothing of it was compiled):\n{}",
        lines.join("\n")
    )
}

/// Whether `path` is one of a step's sources a scan reads.
pub fn is_scanned(path: &Path) -> bool {
    path.extension().is_some_and(|e| e == "rs")
}

#[cfg(test)]
mod tests {
    use super::*;

    fn lines(src: &str) -> Vec<usize> {
        source("lib.rs", src.as_bytes()).iter().map(|r| r.line).collect()
    }

    #[test]
    fn compile_time_reads_are_refused_by_name_wherever_they_are() {
        let src = "pub fn a() -> &'static str {\n    include_str!(\"/etc/hostname\")\n}\nconst B: &[u8] = include_bytes!(\"x\");\nfn c() { let _ = env!(\"HOME\"); let _ = option_env!(\"X\"); }\ninclude!(\"other.rs\");\nmacro_rules! m { ($n:ident) => { $n!(\"x\") } }\nfn d() -> &'static str { m!(r#include_str) }\nfn e() { let _ = std::env::args(); }\n";
        assert_eq!(lines(src), [2, 4, 5, 5, 6, 8, 9]);
        let r = &source("steps/01-a/src/lib.rs", src.as_bytes())[0];
        assert_eq!(
            r.to_string(),
            "steps/01-a/src/lib.rs:2: `include_str` is not allowed in a submission: it reads a file while compiling"
        );
    }

    #[test]
    fn strings_and_comments_are_not_code() {
        let src = "// include_str!(\"x\") in a comment\n/* env!(\"HOME\") /* nested */ still */\npub fn a() -> &'static str { \"include_bytes!(x) #[path]\" }\npub fn b() -> &'static str { r#\"env!(\"X\") #\"# }\nconst C: char = '#';\n/// a doc comment: #[path = \"x\"]\npub fn d() {}\n";
        assert_eq!(lines(src), Vec::<usize>::new());
    }

    #[test]
    fn only_plain_attributes_are_allowed() {
        let fine = "#![allow(dead_code)]\n#[derive(Clone, Debug)]\nstruct A;\n#[inline]\n#[must_use]\nfn b() -> u32 { 1 }\n#[cfg(test)]\nmod tests {\n    #[test]\n    fn t() {}\n}\n";
        assert_eq!(lines(fine), Vec::<usize>::new());
        let bad = "#[path = \"/root/hidden.rs\"]\nmod a;\n#[cfg_attr(all(), path = \"x\")]\nmod b;\n#[link(name = \"c\")]\nextern \"C\" {}\n#![recursion_limit = \"100000\"]\nmacro_rules! m { ($a:meta) => { #[$a] mod c; } }\nmacro_rules! n { ($b:tt) => { # $b mod d; } }\n#[unsafe(no_mangle)]\npub fn main() {}\n";
        assert_eq!(lines(bad), [1, 3, 5, 7, 8, 9, 10, 10]);
        let messages: Vec<String> = source("lib.rs", bad.as_bytes()).into_iter().map(|r| r.message).collect();
        assert!(messages[0].contains("`#[path]` is not allowed"), "{messages:?}");
        assert!(messages[4].contains("a macro fills in"), "{messages:?}");
        assert!(messages[5].contains("does not open an attribute"), "{messages:?}");
    }

    #[test]
    fn the_reference_solutions_use_nothing_refused() {
        let steps = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("steps");
        let mut read = 0;
        for step in std::fs::read_dir(&steps).unwrap().flatten() {
            let src = step.path().join("src");
            let Ok(entries) = std::fs::read_dir(&src) else { continue };
            for entry in entries.flatten() {
                let path = entry.path();
                if is_scanned(&path) {
                    let found = source(&path.display().to_string(), &std::fs::read(&path).unwrap());
                    assert!(found.is_empty(), "{found:?}");
                    read += 1;
                }
            }
        }
        assert!(read >= 6, "{read} files");
    }
}
