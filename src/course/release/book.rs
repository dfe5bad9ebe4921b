//! The book's includes, which must resolve inside the release.

use super::*;

/// Where the released book's pages are: `slides/src/**/*.md`.
pub const BOOK_PAGES: &str = "slides/src";

/// Whether `name` follows `key` in `line` as mdBook reads an anchor (`ANCHOR:\s*([\w_-]+)`:
/// the whole run of word characters is the name).
pub(super) fn names_anchor(line: &str, key: &str, name: &str) -> bool {
    line.match_indices(key).any(|(at, _)| {
        let rest = line[at + key.len()..].trim_start();
        let word: String = rest.chars().take_while(|c| c.is_alphanumeric() || *c == '_' || *c == '-').collect();
        word == name
    })
}

/// `dir/rel` with `..` and `.` resolved, or `None` if it climbs above the release's top.
pub(super) fn inside(dir: &Path, rel: &str) -> Option<PathBuf> {
    let mut out = PathBuf::new();
    for c in dir.join(rel).components() {
        match c {
            Component::ParentDir => {
                if !out.pop() {
                    return None;
                }
            }
            Component::CurDir => {}
            Component::Normal(n) => out.push(n),
            _ => return None,
        }
    }
    Some(out)
}

/// An error for each of mdBook's includes in a released page of the book ([`BOOK_PAGES`]:
/// `{{#include FILE}}`, `{{#include FILE:ANCHOR}}`, `{{#include FILE:LINES}}`, and
/// `{{#rustdoc_include ...}}` and `{{#playground ...}}` alike) that the release cannot
/// satisfy: FILE, relative to the page, must be a file the release holds (not one of
/// `catalogue/`, the root `tests/`, a `grading/` directory, ...), and an ANCHOR must open and
/// then close in FILE as released. The book is built from the release's own sources, so an
/// include that does not resolve there would show the student an empty block or an error.
pub fn book_includes(files: &BTreeMap<PathBuf, File>) -> Vec<String> {
    let mut errors = Vec::new();
    for (page, file) in files.range(PathBuf::from(BOOK_PAGES)..) {
        if !page.starts_with(BOOK_PAGES) {
            break;
        }
        if page.extension().is_none_or(|e| e != "md") {
            continue;
        }
        let Ok(text) = std::str::from_utf8(&file.contents) else { continue };
        let dir = page.parent().unwrap_or(Path::new(""));
        for (n, line) in text.lines().enumerate() {
            for (at, _) in line.match_indices("{{#") {
                // an escaped directive is text mdBook shows as it is
                if line[..at].ends_with('\\') {
                    continue;
                }
                let rest = &line[at + 3..];
                let Some(end) = rest.find("}}") else { continue };
                let mut words = rest[..end].split_whitespace();
                if !matches!(words.next(), Some("include" | "rustdoc_include" | "playground")) {
                    continue;
                }
                let Some(target) = words.next() else { continue };
                let directive = &line[at..at + 3 + end + 2];
                let place = format!("{}:{}", slash(page), n + 1);
                let (name, part) = target.split_once(':').map_or((target, None), |(f, p)| (f, Some(p)));
                let Some(path) = inside(dir, name) else {
                    errors.push(format!("{place}: `{directive}` names a file outside the release"));
                    continue;
                };
                let Some(included) = files.get(&path) else {
                    errors.push(format!(
                        "{place}: `{directive}` names {}, which the release leaves out (the book is built from the release's own files)",
                        slash(&path)
                    ));
                    continue;
                };
                let Some(anchor) = part.map(|p| p.split(':').next().unwrap_or(p)) else { continue };
                if anchor.is_empty() || anchor.chars().all(|c| c.is_ascii_digit()) {
                    continue;
                }
                let Ok(source) = std::str::from_utf8(&included.contents) else { continue };
                let lines: Vec<&str> = source.lines().collect();
                let start = lines.iter().position(|l| names_anchor(l, "ANCHOR:", anchor));
                let closed =
                    start.is_some_and(|s| lines[s + 1..].iter().any(|l| names_anchor(l, "ANCHOR_END:", anchor)));
                if !closed {
                    errors.push(format!(
                        "{place}: `{directive}`: {} as released has no `// ANCHOR: {anchor}` followed by its `// ANCHOR_END: {anchor}`",
                        slash(&path)
                    ));
                }
            }
        }
    }
    errors
}
