//! The lecture's slides, `slides/`: an mdBook, built here by the test itself (`mdbook build
//! slides --dest-dir TMP`) and checked as a reader gets it.
//!
//! - **The sources**: every `{{#include FILE:ANCHOR}}` of `slides/src/**/*.md` names a file that
//!   has `ANCHOR: name` and `ANCHOR_END: name` lines with something between them (mdBook
//!   includes nothing, silently, for an anchor it cannot find); every `figures/NAME.png` a page
//!   uses is a `[[figure]]` of `slides/figures.toml` (what `trax figures` draws), and every
//!   figure of the manifest is used by some page.
//! - **The build**: mdbook exits 0 and says nothing but its `INFO` lines.
//! - **A student's book**: the book a real `trax release` of this workspace ships, built from
//!   the release's own sources, builds with nothing but INFO said, its links resolve, and its
//!   pages show the student's `todo!()` where the course's book shows a solution.
//! - **The built book's files**: no page holds a leftover `{{#include` (a file mdBook could not
//!   read); every internal `href` and `src` of every page (not `http(s):`, `mailto:` or `data:`)
//!   and every `url(...)` of its style sheets resolves to a file of the book, and a `#fragment`
//!   to an element of the page with that id.
//! - **In headless Chromium** (`tests/browser/`): every page of the built book opens with
//!   nothing said on its console, no uncaught exception, no script or style sheet that fails to
//!   load, every image decoded (`naturalWidth > 0`), and no leftover `{{#include` showing.
//!   Scripts put into the temporary book's copy of each page see to it: one, first in `<head>`,
//!   keeps what the page says; one at `load` writes `data-images-decoded="K/N"` (and the images
//!   that did not decode) on `<body>`. The pages are opened in the frames of a page of ours,
//!   many a browser (their documents readable from it with `--allow-file-access-from-files`);
//!   the first page and the first with a figure are also opened on their own, where the
//!   browser's console log is read as well, and their screenshots kept in
//!   `target/artefacts/slides-first.png` and `target/artefacts/slides-figure.png`.
//!
//! The figures are PNGs that `trax figures --out slides/src/figures` renders: until they are
//! there, the link and image checks fail on each page that uses one, naming it.
//!
//! A small book built here with a fault of each kind proves that each check finds its fault.
//!
//! mdbook is the one `TRAX_MDBOOK` names or `mdbook` on the PATH, version 0.5 (CI installs
//! 0.5.4: `cargo install mdbook --locked --version 0.5.4 --no-default-features --features
//! search`). Chromium is found as `tests/grade_report.rs` finds it. Without mdbook the tests
//! of the sources still run and those that build the book say `SKIPPED` and pass; without
//! Chromium, the checks of the built files still run and those in the browser say `SKIPPED`;
//! with `CI` set (`.ci/run` sets `CI=true`), a missing tool is a failure instead
//! ([`trax_testkit::needs`]). `TRAX_SLIDES=DIR` checks another book than `slides/` (a copy,
//! say).
//!
//! Cost, on a 2-core machine: the book builds in about 0.3 s. A browser takes about a second
//! to start, and its page one more; opening the book's 88 pages one browser each took 140 s (3
//! at a time, on a loaded machine). In frames, [`PAGES_A_BROWSER`] pages a browser and
//! [`BROWSERS`] browsers at a time, the 88 pages take 20 to 30 s, and the two pages of the
//! screenshots on their own about 4 s more.

mod browser;

use std::collections::{BTreeMap, BTreeSet, HashMap};
use std::fs;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

use browser::{Opened, body_attribute, is_png};
use trax_course::course::release::normalise;

/// How many browsers run at once (each with [`PAGES_A_BROWSER`] pages): two keep 2 cores busy.
const BROWSERS: usize = 2;

/// The window the pages are opened in (and the screenshots taken of).
const WINDOW: (u32, u32) = (1280, 900);

/// The mdBook minor version the book is written for.
const MDBOOK_VERSION: &str = "0.5";

// ---- Where things are ----------------------------------------------------------------------------

/// The book checked: `TRAX_SLIDES`, or the workspace's `slides/`.
fn slides() -> PathBuf {
    std::env::var_os("TRAX_SLIDES")
        .filter(|p| !p.is_empty())
        .map(PathBuf::from)
        .unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join("slides"))
}

/// `<target>/artefacts/NAME`.
fn artefact(name: &str) -> PathBuf {
    Path::new(env!("CARGO_TARGET_TMPDIR")).parent().unwrap().join("artefacts").join(name)
}

/// A temporary folder, removed when the test passes (kept, and named, when it fails).
struct TempDir(PathBuf);

impl TempDir {
    fn new(name: &str) -> TempDir {
        static NEXT: AtomicUsize = AtomicUsize::new(0);
        let path = std::env::temp_dir().join(format!(
            "trax-slides-{name}-{}-{}",
            std::process::id(),
            NEXT.fetch_add(1, Ordering::Relaxed)
        ));
        let _ = fs::remove_dir_all(&path);
        fs::create_dir_all(&path).unwrap();
        TempDir(path)
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        if std::thread::panicking() {
            eprintln!("kept for a look: {}", self.0.display());
        } else {
            let _ = fs::remove_dir_all(&self.0);
        }
    }
}

/// The files under `dir` whose name ends with `.ext`, sorted, relative to `dir`.
fn files(dir: &Path, ext: &str) -> Vec<PathBuf> {
    fn walk(root: &Path, dir: &Path, ext: &str, out: &mut Vec<PathBuf>) {
        let Ok(entries) = fs::read_dir(dir) else { return };
        for entry in entries {
            let path = entry.unwrap().path();
            if path.is_dir() {
                walk(root, &path, ext, out);
            } else if path.extension().is_some_and(|e| e == ext) {
                out.push(path.strip_prefix(root).unwrap().to_path_buf());
            }
        }
    }
    let mut out = Vec::new();
    walk(dir, dir, ext, &mut out);
    out.sort();
    out
}

/// Panics listing `faults`, one a line, if there are any.
fn assert_none(faults: &[String], what: &str) {
    assert!(faults.is_empty(), "\n{what}: {} problem(s)\n  {}\n", faults.len(), faults.join("\n  "));
}

// ---- mdbook ------------------------------------------------------------------------------------

/// mdbook: the one `TRAX_MDBOOK` names, else `mdbook` on the `PATH`, at version
/// [`MDBOOK_VERSION`]. Without it, `None` after a `SKIPPED` line (the book is not built; the
/// tests of its sources run all the same); under CI, a failure ([`trax_testkit::needs`]).
#[track_caller]
fn mdbook() -> Option<PathBuf> {
    trax_testkit::needs::require(
        trax_testkit::needs::MDBOOK,
        find_mdbook().map_err(|why| format!("{why}, to build the book")),
    )
}

fn find_mdbook() -> Result<PathBuf, String> {
    let mdbook = match std::env::var_os("TRAX_MDBOOK").filter(|p| !p.is_empty()) {
        Some(path) if Path::new(&path).is_file() => PathBuf::from(path),
        Some(path) => return Err(format!("TRAX_MDBOOK={} is not a file", Path::new(&path).display())),
        None => std::env::var_os("PATH")
            .into_iter()
            .flat_map(|p| std::env::split_paths(&p).collect::<Vec<_>>())
            .map(|dir| dir.join("mdbook"))
            .find(|path| path.is_file())
            .ok_or_else(|| "no mdbook on the PATH".to_string())?,
    };
    let version = Command::new(&mdbook)
        .arg("--version")
        .output()
        .map_err(|e| format!("{}: {e}", mdbook.display()))
        .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string())?;
    if version.starts_with(&format!("mdbook v{MDBOOK_VERSION}.")) {
        Ok(mdbook)
    } else {
        Err(format!("{} is {version:?}", mdbook.display()))
    }
}

/// `mdbook build BOOK --dest-dir DEST`, which must exit 0; returns the lines of its output that
/// are not `INFO` (a warning, an error: a file an include names that is not there).
fn build(mdbook: &Path, book: &Path, dest: &Path) -> Vec<String> {
    let o = Command::new(mdbook)
        .arg("build")
        .arg(book)
        .arg("--dest-dir")
        .arg(dest)
        .env_remove("RUST_LOG")
        .env("NO_COLOR", "1")
        .output()
        .unwrap_or_else(|e| panic!("{}: {e}", mdbook.display()));
    let said = format!("{}{}", String::from_utf8_lossy(&o.stdout), String::from_utf8_lossy(&o.stderr));
    assert!(o.status.success(), "mdbook build {} failed ({}):\n{said}", book.display(), o.status);
    assert!(dest.join("index.html").is_file(), "mdbook build {} wrote no index.html:\n{said}", book.display());
    said.lines().filter(|l| !l.trim().is_empty() && !is_info(l)).map(str::to_string).collect()
}

/// Whether a line of mdbook's output is an `INFO` line (after a timestamp, if it has one).
fn is_info(line: &str) -> bool {
    let levels = ["TRACE", "DEBUG", "INFO", "WARN", "ERROR"];
    line.split_whitespace().find(|w| levels.contains(w)) == Some("INFO")
}

// ---- The sources ---------------------------------------------------------------------------------

/// The book's Markdown pages: their path under `src/` and text.
fn sources(book: &Path) -> Vec<(PathBuf, String)> {
    let src = book.join("src");
    let pages = files(&src, "md");
    assert!(!pages.is_empty(), "{}: no Markdown page", src.display());
    pages.into_iter().map(|p| (p.clone(), fs::read_to_string(src.join(&p)).unwrap())).collect()
}

/// The directives mdBook replaces: what is left of one in a built page is a fault.
const DIRECTIVES: [&str; 4] = ["{{#include", "{{#rustdoc_include", "{{#playground", "{{#title"];

/// Whether `name` follows `key` in `line` as mdBook's anchor regex reads it
/// (`ANCHOR:\s*(?P<anchor_name>[\w_-]+)`: the whole run of word characters is the name).
fn names_anchor(line: &str, key: &str, name: &str) -> bool {
    line.match_indices(key).any(|(at, _)| {
        let rest = line[at + key.len()..].trim_start();
        let word: String = rest.chars().take_while(|c| c.is_alphanumeric() || *c == '_' || *c == '-').collect();
        word == name
    })
}

/// What is wrong with the `{{#include FILE[:ANCHOR or :RANGE]}}` directives of one page.
fn include_faults(book: &Path, page: &Path, text: &str) -> Vec<String> {
    let mut faults = Vec::new();
    let dir = book.join("src").join(page).parent().unwrap().to_path_buf();
    for (n, line) in text.lines().enumerate() {
        let place = format!("{}:{}", book.join("src").join(page).display(), n + 1);
        for (at, _) in line.match_indices("{{#") {
            // an escaped directive is text mdBook shows as it is
            if line[..at].ends_with('\\') {
                continue;
            }
            let rest = &line[at + 3..];
            let Some(end) = rest.find("}}") else {
                faults.push(format!("{place}: a directive with no closing }}}}"));
                continue;
            };
            let mut words = rest[..end].split_whitespace();
            let kind = words.next().unwrap_or("");
            if kind != "include" && kind != "rustdoc_include" {
                continue;
            }
            let Some(target) = words.next() else {
                faults.push(format!("{place}: {{{{#{kind}}}}} names no file"));
                continue;
            };
            let mut parts = target.splitn(2, ':');
            let file = parts.next().unwrap();
            let part = parts.next();
            let path = normalise(&dir.join(file));
            let Ok(source) = fs::read_to_string(&path) else {
                faults.push(format!("{place}: {target}: no such file {}", path.display()));
                continue;
            };
            let lines: Vec<&str> = source.lines().collect();
            match part {
                None => {}
                // a line range, `:N`, `:N:M`, `:N:`, `::M`
                Some(range) if range.split(':').all(|p| p.is_empty() || p.parse::<usize>().is_ok()) => {
                    let largest = range.split(':').filter_map(|p| p.parse::<usize>().ok()).max().unwrap_or(0);
                    if largest > lines.len() {
                        faults.push(format!("{place}: {target}: the file has {} lines", lines.len()));
                    }
                }
                Some(anchor) => {
                    let anchor = anchor.split(':').next().unwrap();
                    let start = lines.iter().position(|l| names_anchor(l, "ANCHOR:", anchor));
                    let Some(start) = start else {
                        faults.push(format!("{place}: {target}: {} has no `ANCHOR: {anchor}`", path.display()));
                        continue;
                    };
                    let Some(len) = lines[start + 1..].iter().position(|l| names_anchor(l, "ANCHOR_END:", anchor))
                    else {
                        faults.push(format!(
                            "{place}: {target}: {} has no `ANCHOR_END: {anchor}` after its `ANCHOR: {anchor}` (line {})",
                            path.display(),
                            start + 1
                        ));
                        continue;
                    };
                    let shown = lines[start + 1..start + 1 + len]
                        .iter()
                        .filter(|l| !l.trim().is_empty() && !l.contains("ANCHOR:") && !l.contains("ANCHOR_END:"))
                        .count();
                    if shown == 0 {
                        faults.push(format!(
                            "{place}: {target}: nothing between lines {} and {} of {}",
                            start + 1,
                            start + len + 2,
                            path.display()
                        ));
                    }
                }
            }
        }
    }
    faults
}

/// Every `figures/NAME.EXT` the pages use, with the places that use it.
fn figures_used(sources: &[(PathBuf, String)], src: &Path) -> BTreeMap<String, Vec<String>> {
    let mut used: BTreeMap<String, Vec<String>> = BTreeMap::new();
    for (page, text) in sources {
        for (n, line) in text.lines().enumerate() {
            for (at, _) in line.match_indices("figures/") {
                let name: String = line[at + 8..]
                    .chars()
                    .take_while(|c| c.is_alphanumeric() || matches!(c, '_' | '-' | '.'))
                    .collect();
                let name = name.trim_end_matches('.').to_string();
                if !name.is_empty() {
                    used.entry(name).or_default().push(format!("{}:{}", src.join(page).display(), n + 1));
                }
            }
        }
    }
    used
}

/// The `[[figure]]` names of a manifest, or what is wrong with it (each figure needs a `name`,
/// unique, and a `caption`).
fn manifest_figures(manifest: &Path) -> Result<Vec<String>, Vec<String>> {
    let text = fs::read_to_string(manifest).map_err(|e| vec![format!("{}: {e}", manifest.display())])?;
    let table: toml::Table = toml::from_str(&text).map_err(|e| vec![format!("{}: {e}", manifest.display())])?;
    let Some(figures) = table.get("figure").and_then(|f| f.as_array()) else {
        return Err(vec![format!("{}: no [[figure]]", manifest.display())]);
    };
    let mut names = Vec::new();
    let mut faults = Vec::new();
    for (k, figure) in figures.iter().enumerate() {
        let name = figure.get("name").and_then(|n| n.as_str()).filter(|n| !n.is_empty());
        let caption = figure.get("caption").and_then(|c| c.as_str()).filter(|c| !c.trim().is_empty());
        match (name, caption) {
            (Some(name), Some(_)) if names.iter().any(|n| n == name) => {
                faults.push(format!("{}: figure `{name}` twice", manifest.display()));
            }
            (Some(name), Some(_)) => names.push(name.to_string()),
            (Some(name), None) => faults.push(format!("{}: figure `{name}` has no caption", manifest.display())),
            (None, _) => faults.push(format!("{}: the {}th [[figure]] has no name", manifest.display(), k + 1)),
        }
    }
    if faults.is_empty() { Ok(names) } else { Err(faults) }
}

/// What is wrong between the figures the pages use and the manifest's.
fn figure_faults(book: &Path) -> Vec<String> {
    let src = book.join("src");
    let used = figures_used(&sources(book), &src);
    let manifest = book.join("figures.toml");
    let names = match manifest_figures(&manifest) {
        Ok(names) => names,
        Err(faults) => return faults,
    };
    let mut faults = Vec::new();
    for (file, places) in &used {
        match file.strip_suffix(".png") {
            Some(name) if names.iter().any(|n| n == name) => {}
            Some(name) => faults.push(format!(
                "{}: figures/{file} is no [[figure]] of {} (no figure named `{name}`)",
                places[0],
                manifest.display()
            )),
            None => faults.push(format!("{}: figures/{file}: a figure is a PNG that trax figures draws", places[0])),
        }
    }
    for name in &names {
        if !used.contains_key(&format!("{name}.png")) {
            faults.push(format!("{}: figure `{name}` is used by no page of {}", manifest.display(), src.display()));
        }
    }
    faults
}

// ---- The built book's files ----------------------------------------------------------------------

/// A tag of an HTML page: its name (lower case) and its attributes, values with their entities
/// decoded.
struct Tag {
    name: String,
    attributes: Vec<(String, String)>,
}

/// The tags of `html`, comments and the contents of `<script>` and `<style>` skipped.
fn tags(html: &str) -> Vec<Tag> {
    let mut out = Vec::new();
    let mut rest = html;
    while let Some(at) = rest.find('<') {
        rest = &rest[at..];
        if rest.starts_with("<!--") {
            rest = rest.find("-->").map_or("", |e| &rest[e + 3..]);
            continue;
        }
        if !rest[1..].starts_with(|c: char| c.is_ascii_alphabetic()) {
            rest = &rest[1..];
            continue;
        }
        // the tag, up to its '>' outside quotes
        let mut quote = None;
        let mut end = None;
        for (k, c) in rest.char_indices().skip(1) {
            match quote {
                Some(q) if c == q => quote = None,
                Some(_) => {}
                None if c == '"' || c == '\'' => quote = Some(c),
                None if c == '>' => {
                    end = Some(k);
                    break;
                }
                None => {}
            }
        }
        let Some(end) = end else { break };
        let tag = parse_tag(&rest[1..end]);
        rest = &rest[end + 1..];
        if tag.name == "script" || tag.name == "style" {
            let close = format!("</{}", tag.name);
            rest = rest.find(&close).map_or("", |e| &rest[e..]);
        }
        out.push(tag);
    }
    out
}

/// `name attr="value" attr='value' attr=value attr` (the text between `<` and `>`).
fn parse_tag(text: &str) -> Tag {
    let chars: Vec<char> = text.chars().collect();
    let mut k = 0;
    let word = |k: &mut usize| {
        let start = *k;
        while *k < chars.len() && !chars[*k].is_whitespace() && !matches!(chars[*k], '=' | '/' | '>') {
            *k += 1;
        }
        chars[start..*k].iter().collect::<String>()
    };
    let name = word(&mut k).to_ascii_lowercase();
    let mut attributes = Vec::new();
    while k < chars.len() {
        while k < chars.len() && (chars[k].is_whitespace() || chars[k] == '/') {
            k += 1;
        }
        let attribute = word(&mut k).to_ascii_lowercase();
        if attribute.is_empty() {
            k += 1;
            continue;
        }
        while k < chars.len() && chars[k].is_whitespace() {
            k += 1;
        }
        let mut value = String::new();
        if k < chars.len() && chars[k] == '=' {
            k += 1;
            while k < chars.len() && chars[k].is_whitespace() {
                k += 1;
            }
            if k < chars.len() && (chars[k] == '"' || chars[k] == '\'') {
                let q = chars[k];
                let start = k + 1;
                k = start;
                while k < chars.len() && chars[k] != q {
                    k += 1;
                }
                value = chars[start..k].iter().collect();
                k += 1;
            } else {
                value = word(&mut k);
            }
        }
        attributes.push((attribute, decode_entities(&value)));
    }
    Tag { name, attributes }
}

fn decode_entities(value: &str) -> String {
    value.replace("&quot;", "\"").replace("&#39;", "'").replace("&lt;", "<").replace("&gt;", ">").replace("&amp;", "&")
}

/// `%20` and the like, decoded (a link's path as the file system has it).
fn percent_decode(text: &str) -> String {
    let bytes = text.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut k = 0;
    while k < bytes.len() {
        if bytes[k] == b'%'
            && let Some(byte) = text.get(k + 1..k + 3).and_then(|h| u8::from_str_radix(h, 16).ok())
        {
            out.push(byte);
            k += 3;
        } else {
            out.push(bytes[k]);
            k += 1;
        }
    }
    String::from_utf8_lossy(&out).into_owned()
}

/// The ids of a page's elements (and the names of its anchors), read once a page.
#[derive(Default)]
struct Ids(HashMap<PathBuf, BTreeSet<String>>);

impl Ids {
    fn of(&mut self, page: &Path) -> &BTreeSet<String> {
        self.0.entry(page.to_path_buf()).or_insert_with(|| {
            let html = fs::read_to_string(page).unwrap_or_default();
            tags(&html)
                .into_iter()
                .flat_map(|t| {
                    let is_a = t.name == "a";
                    t.attributes.into_iter().filter(move |(a, _)| a == "id" || is_a && a == "name").map(|(_, v)| v)
                })
                .collect()
        })
    }
}

/// What is wrong with `link`, found in the book's file `from` (absolute): `None` if it is
/// external or resolves (to a file of the book under `root`, and its fragment to an element).
fn link_fault(root: &Path, from: &Path, link: &str, ids: &mut Ids) -> Option<String> {
    let lower = link.to_ascii_lowercase();
    if link.is_empty() || ["http://", "https://", "mailto:", "data:"].iter().any(|s| lower.starts_with(s)) {
        return None;
    }
    let scheme = link.find(':').is_some_and(|c| !link[..c].contains(['/', '?', '#']));
    if scheme {
        return Some("a link with a scheme the book cannot follow offline".into());
    }
    let (path, fragment) = link.split_once('#').unwrap_or((link, ""));
    let path = path.split_once('?').map_or(path, |(p, _)| p);
    if path.starts_with('/') {
        return Some("an absolute path, which a book opened from its files does not find".into());
    }
    let mut target = if path.is_empty() {
        from.to_path_buf()
    } else {
        normalise(&from.parent().unwrap().join(percent_decode(path)))
    };
    if !target.starts_with(root) {
        return Some("outside the book".into());
    }
    if target.is_dir() {
        target = target.join("index.html");
    }
    if !target.is_file() {
        return Some(format!("no such file {}", target.strip_prefix(root).unwrap_or(&target).display()));
    }
    let fragment = percent_decode(fragment);
    if !fragment.is_empty() && target.extension().is_some_and(|e| e == "html") && !ids.of(&target).contains(&fragment) {
        return Some(format!(
            "{} has no element with id `{fragment}`",
            target.strip_prefix(root).unwrap_or(&target).display()
        ));
    }
    None
}

/// The `url(...)` references of a style sheet.
fn css_urls(css: &str) -> Vec<String> {
    css.match_indices("url(")
        .filter_map(|(at, _)| {
            let rest = &css[at + 4..];
            let value = &rest[..rest.find(')')?];
            Some(value.trim().trim_matches(['"', '\'']).to_string())
        })
        .collect()
}

/// What is wrong with the built book at `root`: leftover directives in its pages, and links of
/// its pages and style sheets that do not resolve. Also returns the number of pages.
fn built_faults(root: &Path) -> (Vec<String>, usize) {
    let root = fs::canonicalize(root).unwrap();
    let mut faults = Vec::new();
    let mut ids = Ids::default();
    let pages = files(&root, "html");
    let mut seen = BTreeSet::new();
    let mut fault = |f: String| {
        if seen.insert(f.clone()) {
            faults.push(f);
        }
    };
    for rel in &pages {
        let page = root.join(rel);
        let html = fs::read_to_string(&page).unwrap();
        for (n, line) in html.lines().enumerate() {
            if let Some(d) = DIRECTIVES.iter().find(|d| line.contains(**d)) {
                fault(format!("{}:{}: a leftover {d}...: `{}`", rel.display(), n + 1, line.trim()));
            }
        }
        for tag in tags(&html) {
            for (attribute, value) in &tag.attributes {
                if (attribute == "href" || attribute == "src")
                    && let Some(f) = link_fault(&root, &page, value, &mut ids)
                {
                    fault(format!("{}: <{} {attribute}=\"{value}\">: {f}", rel.display(), tag.name));
                }
            }
        }
    }
    for rel in files(&root, "css") {
        let sheet = root.join(&rel);
        for url in css_urls(&fs::read_to_string(&sheet).unwrap()) {
            if let Some(f) = link_fault(&root, &sheet, &url, &mut ids) {
                fault(format!("{}: url({url}): {f}", rel.display()));
            }
        }
    }
    (faults, pages.len())
}

// ---- In the browser ------------------------------------------------------------------------------

/// The script put first in each page's `<head>`, before the page's own scripts run: it keeps
/// what the page says on the console, its uncaught exceptions and the scripts and style sheets
/// that fail to load (an image that fails is the image check's) in `window.__traxSaid`.
const RECORD_SCRIPT: &str = "<script>(function () {\
 var said = window.__traxSaid = [];\
 ['log', 'info', 'warn', 'error', 'debug'].forEach(function (level) {\
 var original = console[level];\
 console[level] = function () {\
 said.push('console.' + level + ': ' + Array.prototype.map.call(arguments, String).join(' '));\
 return original.apply(console, arguments);\
 };\
 });\
 window.addEventListener('error', function (e) {\
 var t = e.target;\
 if (t && t !== window && t.tagName) {\
 if (t.tagName !== 'IMG') { said.push('failed to load <' + t.tagName.toLowerCase() + '> ' + (t.src || t.href)); }\
 } else {\
 said.push('uncaught: ' + e.message + ' (' + e.filename + ':' + e.lineno + ')');\
 }\
 }, true);\
 window.addEventListener('unhandledrejection', function (e) { said.push('unhandled rejection: ' + e.reason); });\
 })();</script>";

/// The script put before `</body>` of each page's copy: at `load`, once every image has
/// loaded or failed, it writes on `<body>` how many decoded (`data-images-decoded="K/N"`),
/// which did not, and what [`RECORD_SCRIPT`] kept.
const CHECK_SCRIPT: &str = "<script>window.addEventListener('load', function () {\
 var images = Array.prototype.slice.call(document.images);\
 var broken = images.filter(function (i) { return !i.complete || i.naturalWidth === 0; });\
 document.body.setAttribute('data-images-decoded', (images.length - broken.length) + '/' + images.length);\
 document.body.setAttribute('data-images-broken', broken.map(function (i) { return i.getAttribute('src'); }).join(' '));\
 document.body.setAttribute('data-said', (window.__traxSaid || ['the record script did not run']).join('\\n'));\
 document.body.setAttribute('data-checked', '1');\
 });</script>";

/// Puts [`RECORD_SCRIPT`] first into the `<head>` of the page at `path`, and [`CHECK_SCRIPT`]
/// before its last `</body>`.
fn inject(path: &Path) {
    let html = fs::read_to_string(path).unwrap();
    let head = html.find("<head").and_then(|at| html[at..].find('>').map(|end| at + end + 1));
    let head = head.unwrap_or_else(|| panic!("{}: no <head>", path.display()));
    let body = html.rfind("</body>").unwrap_or_else(|| panic!("{}: no </body>", path.display()));
    assert!(head < body, "{}: </body> before <head>", path.display());
    let page = format!("{}{RECORD_SCRIPT}{}{CHECK_SCRIPT}{}", &html[..head], &html[head..body], &html[body..]);
    fs::write(path, page).unwrap();
}

/// What the check's scripts found on a page once it had loaded.
#[derive(Debug, Default)]
struct Report {
    /// [`CHECK_SCRIPT`] ran at `load`.
    checked: bool,
    /// `K/N`: K of the page's N images decoded.
    decoded: Option<String>,
    /// The `src` of each image that did not decode.
    broken: String,
    /// What [`RECORD_SCRIPT`] kept: console messages, uncaught exceptions, failed loads.
    said: Vec<String>,
    /// The [`DIRECTIVES`] left in the page.
    leftovers: Vec<String>,
}

/// What is wrong with a page, from its [`Report`].
fn report_faults(report: &Report) -> Vec<String> {
    let mut faults: Vec<String> = report.said.iter().map(|s| format!("said {s}")).collect();
    if !report.checked {
        faults.push("the check's script did not run at load".into());
    }
    if let Some(decoded) = &report.decoded {
        let (k, n) = decoded.split_once('/').unwrap_or(("?", "?"));
        if k != n {
            // each once: mdBook shows an image twice (the second to zoom)
            let mut broken: Vec<&str> = Vec::new();
            for src in report.broken.split_whitespace() {
                if !broken.contains(&src) {
                    broken.push(src);
                }
            }
            faults.push(format!("only {decoded} images decoded; not: {}", broken.join(" ")));
        }
    }
    faults.extend(report.leftovers.iter().map(|d| format!("a leftover {d}... shows")));
    faults
}

/// What is wrong with a page opened on its own: its [`Report`], read from the dumped DOM's
/// `<body>`, and every console line of the browser's log.
fn page_faults(opened: &Opened) -> Vec<String> {
    let report = Report {
        checked: body_attribute(&opened.dom, "data-checked").as_deref() == Some("1"),
        decoded: body_attribute(&opened.dom, "data-images-decoded"),
        broken: body_attribute(&opened.dom, "data-images-broken").unwrap_or_default(),
        said: body_attribute(&opened.dom, "data-said")
            .map(|s| decode_entities(&s).lines().map(str::to_string).collect())
            .unwrap_or_default(),
        leftovers: DIRECTIVES.iter().filter(|d| opened.dom.contains(**d)).map(|d| d.to_string()).collect(),
    };
    let mut faults = report_faults(&report);
    faults.extend(opened.console.iter().map(|l| format!("console: {l}")));
    faults
}

/// How many pages one browser opens at once, each in a frame of a page of its own (a
/// browser's start costs about a second; a page in a frame, a fraction of that).
const PAGES_A_BROWSER: usize = 15;

/// The page that holds `pages` (relative to the book's top, where it is written) in frames of
/// [`WINDOW`]'s size, and at `load` (after every frame's) writes each frame's [`Report`] as
/// JSON into `<pre id="trax-results">`. The frames' documents are the page's to read because
/// the browser is given `--allow-file-access-from-files`.
fn frames_page(pages: &[PathBuf]) -> String {
    let directives = DIRECTIVES.map(|d| format!("'{d}'")).join(", ");
    let frames: String = pages
        .iter()
        .map(|p| {
            let src = p.to_string_lossy().replace('&', "&amp;").replace('"', "&quot;").replace(' ', "%20");
            format!("<iframe src=\"{src}\" width=\"{}\" height=\"{}\"></iframe>\n", WINDOW.0, WINDOW.1)
        })
        .collect();
    format!(
        "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>the slides, checked</title></head><body>\n\
         <pre id=\"trax-results\"></pre>\n{frames}<script>window.addEventListener('load', function () {{\n\
         var directives = [{directives}];\n\
         var results = Array.prototype.map.call(document.querySelectorAll('iframe'), function (f) {{\n\
         var r = {{ page: f.getAttribute('src'), checked: false, decoded: null, broken: '', said: [], leftovers: [] }};\n\
         try {{\n\
         var d = f.contentDocument, b = d.body;\n\
         r.checked = b.getAttribute('data-checked') === '1';\n\
         r.decoded = b.getAttribute('data-images-decoded');\n\
         r.broken = b.getAttribute('data-images-broken') || '';\n\
         r.said = (f.contentWindow.__traxSaid || ['the record script did not run']).slice();\n\
         var html = d.documentElement.outerHTML;\n\
         r.leftovers = directives.filter(function (x) {{ return html.indexOf(x) >= 0; }});\n\
         }} catch (e) {{ r.said.push('the frame could not be read: ' + e); }}\n\
         return r;\n\
         }});\n\
         document.getElementById('trax-results').textContent = JSON.stringify(results);\n\
         }});</script>\n</body></html>\n"
    )
}

/// Opens `pages` (under `root`, each already [`inject`]ed) in frames, [`PAGES_A_BROWSER`] a
/// browser and [`BROWSERS`] browsers at a time, and returns the faults of each page that has
/// some. A console line of a browser's log is laid at the page it names, or at the pages of
/// its browser when it names none.
fn open_in_frames(browser: &Path, root: &Path, pages: &[PathBuf]) -> BTreeMap<PathBuf, Vec<String>> {
    let batches: Vec<&[PathBuf]> = pages.chunks(PAGES_A_BROWSER).collect();
    let next = AtomicUsize::new(0);
    let found: Mutex<BTreeMap<PathBuf, Vec<String>>> = Mutex::new(BTreeMap::new());
    std::thread::scope(|s| {
        for _ in 0..BROWSERS {
            s.spawn(|| {
                loop {
                    let k = next.fetch_add(1, Ordering::Relaxed);
                    let Some(batch) = batches.get(k) else { break };
                    let frames = root.join(format!("trax-check-{k}.html"));
                    fs::write(&frames, frames_page(batch)).unwrap();
                    let opened = browser::open(browser, &frames, WINDOW, None, &["--allow-file-access-from-files"]);
                    let _ = fs::remove_file(&frames);
                    let mut faults = frame_faults(&opened, batch);
                    let root_url = format!("file://{}/", fs::canonicalize(root).unwrap().display());
                    for line in &opened.console {
                        let at = batch.iter().find(|p| line.contains(&format!("{root_url}{}", p.display())));
                        let pages = at.map_or(batch.to_vec(), |p| vec![p.clone()]);
                        for page in pages {
                            faults.entry(page).or_default().push(format!("console: {line}"));
                        }
                    }
                    found.lock().unwrap().extend(faults);
                }
            });
        }
    });
    found.into_inner().unwrap()
}

/// The faults of each page of `batch` that has some, from the frames page's results.
fn frame_faults(opened: &Opened, batch: &[PathBuf]) -> BTreeMap<PathBuf, Vec<String>> {
    let mut faults = BTreeMap::new();
    let results = opened
        .dom
        .find("<pre id=\"trax-results\">")
        .map(|at| &opened.dom[at + 23..])
        .and_then(|rest| rest.find("</pre>").map(|end| decode_entities(&rest[..end])));
    let parsed: Option<Vec<serde_json::Value>> = results.as_deref().and_then(|r| serde_json::from_str(r).ok());
    let Some(parsed) = parsed.filter(|p| p.len() == batch.len()) else {
        for page in batch {
            faults.insert(page.clone(), vec![format!("the frames page gave no results: {results:?}")]);
        }
        return faults;
    };
    for (page, r) in batch.iter().zip(&parsed) {
        let strings = |key: &str| -> Vec<String> {
            r[key].as_array().into_iter().flatten().filter_map(|v| v.as_str().map(str::to_string)).collect()
        };
        let report = Report {
            checked: r["checked"].as_bool() == Some(true),
            decoded: r["decoded"].as_str().map(str::to_string),
            broken: r["broken"].as_str().unwrap_or_default().to_string(),
            said: strings("said"),
            leftovers: strings("leftovers"),
        };
        let f = report_faults(&report);
        if !f.is_empty() {
            faults.insert(page.clone(), f);
        }
    }
    faults
}

/// The pages of `SUMMARY.md`, in its order (paths under `src/`).
fn summary_order(book: &Path) -> Vec<PathBuf> {
    let summary = fs::read_to_string(book.join("src/SUMMARY.md")).unwrap();
    summary
        .match_indices("](")
        .filter_map(|(at, _)| {
            let rest = &summary[at + 2..];
            let link = &rest[..rest.find(')')?];
            link.ends_with(".md").then(|| PathBuf::from(link))
        })
        .collect()
}

// ---- The slides ----------------------------------------------------------------------------------

#[test]
fn every_include_names_a_file_and_an_anchor_it_has() {
    let book = slides();
    let faults: Vec<String> =
        sources(&book).iter().flat_map(|(page, text)| include_faults(&book, page, text)).collect();
    assert_none(&faults, "the slides' includes");
}

#[test]
fn the_figures_the_pages_use_are_the_manifests_and_each_is_used() {
    assert_none(&figure_faults(&slides()), "the slides' figures");
}

#[test]
fn the_book_builds_and_every_link_of_its_pages_resolves() {
    let Some(mdbook) = mdbook() else { return };
    let dest = TempDir::new("book");
    let started = Instant::now();
    let said = build(&mdbook, &slides(), &dest.0);
    let built = started.elapsed();
    assert_none(&said, "mdbook build slides said more than INFO");
    let (faults, pages) = built_faults(&dest.0);
    eprintln!("built in {:.2} s: {pages} pages", built.as_secs_f64());
    assert_none(&faults, "the built slides");
}

#[test]
fn every_page_opens_in_chromium_with_its_images_and_no_console_message() {
    let Some(mdbook) = mdbook() else { return };
    let Some(browser) = browser::chromium("every page of the slides") else { return };
    let book = slides();
    let dest = TempDir::new("browser");
    assert_none(&build(&mdbook, &book, &dest.0), "mdbook build slides said more than INFO");
    let pages = files(&dest.0, "html");
    for page in &pages {
        inject(&dest.0.join(page));
    }
    // the first page, and the first page (in the book's order) with a figure
    let sources = sources(&book);
    let with_figure = summary_order(&book)
        .into_iter()
        .find(|p| sources.iter().any(|(s, text)| s == p && text.contains("figures/")))
        .map(|p| p.with_extension("html"))
        .expect("a page with a figure");
    let shots = [
        (PathBuf::from("index.html"), artefact("slides-first.png")),
        (with_figure.clone(), artefact("slides-figure.png")),
    ];
    let started = Instant::now();
    let mut faults = open_in_frames(&browser, &dest.0, &pages);
    let in_frames = started.elapsed();
    // the two pages of the screenshots, on their own as well (a page in a frame is laid out in
    // the frame's size, as in a window of that size)
    for (page, shot) in &shots {
        let f = page_faults(&browser::open(&browser, &dest.0.join(page), WINDOW, Some(shot), &[]));
        if !f.is_empty() {
            faults.entry(PathBuf::from(format!("{} (on its own)", page.display()))).or_default().extend(f);
        }
    }
    eprintln!(
        "opened {} pages in {:.1} s ({PAGES_A_BROWSER} a browser, {BROWSERS} browsers at a time), and 2 on their own in {:.1} s; \
         screenshots: {} (index.html), {} ({})",
        pages.len(),
        in_frames.as_secs_f64(),
        (started.elapsed() - in_frames).as_secs_f64(),
        shots[0].1.display(),
        shots[1].1.display(),
        with_figure.display(),
    );
    let said: Vec<String> =
        faults.iter().flat_map(|(page, f)| f.iter().map(move |f| format!("{}: {f}", page.display()))).collect();
    assert_none(&said, "the slides in Chromium");
    for (page, shot) in &shots {
        let bytes = fs::read(shot).unwrap_or_else(|e| panic!("{}: {e}", shot.display()));
        assert!(is_png(&bytes, WINDOW.0, 10_000), "the screenshot of {}: {}", page.display(), shot.display());
    }
}

// ---- The student's book ----------------------------------------------------------------------------

/// A student release ships the book, and its pages include the release's own sources: built
/// from a real `trax release` of this workspace, mdbook says nothing but INFO, every link of
/// the built pages resolves, and the code of the pages is the student's (`todo!()` where the
/// course's book shows a solution).
#[test]
fn the_book_of_a_student_release_builds_and_shows_the_students_code() {
    let Some(mdbook) = mdbook() else { return };
    let dir = TempDir::new("release");
    let release = dir.0.join("release");
    let o = Command::new(env!("CARGO_BIN_EXE_trax"))
        .arg("release")
        .arg("--out")
        .arg(&release)
        .arg("--workspace")
        .arg(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap();
    assert!(o.status.success(), "trax release: {}", String::from_utf8_lossy(&o.stderr));
    let book = release.join("slides");
    assert!(!book.join("figures.toml").exists() && !book.join("book").exists());
    let dest = dir.0.join("built");
    assert_none(&build(&mdbook, &book, &dest), "mdbook build of the released slides said more than INFO");
    let (faults, pages) = built_faults(&dest);
    assert_none(&faults, "the released book");
    // the same pages as the course's book, the code on them the student's
    let ours = TempDir::new("ours");
    assert_none(&build(&mdbook, &slides(), &ours.0), "mdbook build slides said more than INFO");
    assert_eq!(files(&dest, "html"), files(&ours.0, "html"), "the released book's pages");
    let hemicube = fs::read_to_string(dest.join("hemisphere-sampling/hemicube.html")).unwrap();
    assert!(hemicube.contains("todo!("), "the released hemicube page shows no todo!():\n{hemicube}");
    let theirs = fs::read_to_string(ours.0.join("hemisphere-sampling/hemicube.html")).unwrap();
    assert!(!theirs.contains("todo!("), "the course's own hemicube page shows a todo!()");
    // the pages whose code is a solution in the course's book and a todo!() in the student's
    let todos = |root: &Path, page: &Path| fs::read_to_string(root.join(page)).unwrap().matches("todo!(").count();
    let changed = files(&dest, "html").iter().filter(|p| todos(&dest, p) > todos(&ours.0, p)).count();
    eprintln!("the released book: {pages} pages, {changed} of them with the student's todo!() in their code");
    assert!(changed >= 15, "{changed} pages of the released book show the student's todo!()");
}

// ---- The checks themselves -----------------------------------------------------------------------

/// Copies what makes `from` look as it does into `to`: every file but the pages
/// (`src/**/*.md`), the figures (`src/figures/`, `figures.toml`) and the built book (`book/`):
/// `book.toml`, the style sheets it adds, a theme.
fn copy_theme(from: &Path, to: &Path) {
    fn walk(root: &Path, dir: &Path, to: &Path) {
        for entry in fs::read_dir(dir).unwrap() {
            let path = entry.unwrap().path();
            let rel = path.strip_prefix(root).unwrap();
            let page = rel.starts_with("src") && path.extension().is_some_and(|e| e == "md");
            if rel == Path::new("book") || rel.starts_with("src/figures") || rel == Path::new("figures.toml") || page {
                continue;
            }
            if path.is_dir() {
                walk(root, &path, to);
            } else {
                fs::create_dir_all(to.join(rel).parent().unwrap()).unwrap();
                fs::copy(&path, to.join(rel)).unwrap();
            }
        }
    }
    walk(from, from, to);
}

/// A book that looks as the slides do and has one fault of each kind the checks look for;
/// the source checks run on it whether or not mdbook is there.
fn faulty_book(dir: &Path) -> PathBuf {
    let book = dir.join("book");
    let w = |rel: &str, text: &[u8]| {
        let path = book.join(rel);
        fs::create_dir_all(path.parent().unwrap()).unwrap();
        fs::write(path, text).unwrap();
    };
    copy_theme(&slides(), &book);
    w("src/SUMMARY.md", b"# Summary\n\n- [A](a.md)\n- [B](part/b.md)\n- [C](c.md)\n");
    w("src/c.md", b"# C\n\nA page with nothing wrong: ![good](figures/good.png), [A](a.md#here).\n");
    w(
        "src/a.md",
        b"# A\n\n## Here\n\n![good](figures/good.png) ![broken](figures/broken.png) ![gone](figures/gone.png)\n\n\
[nowhere](missing.md), [no heading](part/b.md#no-such-heading), [a heading](part/b.md#b), [here](#here), [not here](#there)\n\n\
\\{{#include ../code.rs:here}}\n\n<script>no_such_function();</script>\n\n<script src=\"no-such-script.js\"></script>\n",
    );
    w(
        "src/part/b.md",
        b"# B\n\n```rust\n{{#include ../../code.rs:here}}\n```\n\n```rust\n{{#include ../../code.rs:nowhere}}\n```\n\n\
```rust\n{{#include ../../code.rs:empty}}\n```\n\n```rust\n{{#include ../../no-such-file.rs}}\n```\n",
    );
    w("code.rs", b"// ANCHOR: here\nfn here() {}\n// ANCHOR_END: here\n// ANCHOR: empty\n\n// ANCHOR_END: empty\n");
    w("figures.toml", b"[[figure]]\nname = \"good\"\ncaption = \"A good one\"\n\n[[figure]]\nname = \"unused\"\ncaption = \"Used by none\"\n");
    let pixels = vec![glam::Vec3::new(0.8, 0.4, 0.1); 16 * 16];
    fs::create_dir_all(book.join("src/figures")).unwrap();
    trax_sim::output::write_png_pixels(16, 16, &pixels, &book.join("src/figures/good.png")).unwrap();
    // a PNG's signature and nothing a decoder can use
    w("src/figures/broken.png", b"\x89PNG\r\n\x1a\nnot a picture");
    book
}

#[test]
fn the_source_checks_find_a_missing_anchor_file_and_figure() {
    let dir = TempDir::new("faulty-sources");
    let book = faulty_book(&dir.0);
    let b = book.join("src/part/b.md").display().to_string();
    let faults: Vec<String> =
        sources(&book).iter().flat_map(|(page, text)| include_faults(&book, page, text)).collect();
    let said = faults.join("\n");
    assert!(
        said.contains(&format!("{b}:8: ../../code.rs:nowhere: ")) && said.contains("has no `ANCHOR: nowhere`"),
        "{said}"
    );
    assert!(said.contains(&format!("{b}:12: ../../code.rs:empty: nothing between lines 4 and 6")), "{said}");
    assert!(said.contains(&format!("{b}:16: ../../no-such-file.rs: no such file")), "{said}");
    assert_eq!(faults.len(), 3, "the escaped include of a.md and the good one of b.md are no fault: {said}");

    let said = figure_faults(&book).join("\n");
    for name in ["broken", "gone"] {
        assert!(said.contains(&format!("figures/{name}.png is no [[figure]]")), "{said}");
    }
    assert!(said.contains("figure `unused` is used by no page"), "{said}");
    assert!(!said.contains("`good`"), "{said}");
    // a manifest figure without a caption, and one named twice
    fs::write(book.join("figures.toml"), "[[figure]]\nname = \"good\"\n\n[[figure]]\nname = \"x\"\ncaption = \"x\"\n\n[[figure]]\nname = \"x\"\ncaption = \"y\"\n").unwrap();
    let said = figure_faults(&book).join("\n");
    assert!(said.contains("figure `good` has no caption") && said.contains("figure `x` twice"), "{said}");
}

#[test]
fn the_built_checks_find_a_broken_link_a_leftover_include_a_broken_image_and_a_console_error() {
    let Some(mdbook) = mdbook() else { return };
    let dir = TempDir::new("faulty-built");
    let book = faulty_book(&dir.0);
    let dest = dir.0.join("built");
    let said = build(&mdbook, &book, &dest).join("\n");
    assert!(said.contains("no-such-file.rs"), "mdbook's error on the include of a missing file: {said}");
    let (faults, pages) = built_faults(&dest);
    let said = faults.join("\n");
    for fault in [
        "a.html: <img src=\"figures/gone.png\">: no such file figures/gone.png",
        "a.html: <a href=\"missing.html\">: no such file missing.html",
        "a.html: <a href=\"part/b.html#no-such-heading\">: part/b.html has no element with id `no-such-heading`",
        "a.html: <a href=\"#there\">: a.html has no element with id `there`",
    ] {
        assert!(said.contains(fault), "`{fault}` in\n{said}");
    }
    assert!(said.contains("a leftover {{#include...: `<p>{{#include ../code.rs:here}}</p>`"), "{said}");
    assert!(
        said.contains(
            "a leftover {{#include...: `<pre><code class=\"language-rust\">{{#include ../../no-such-file.rs}}</code></pre>`"
        ),
        "{said}"
    );
    assert!(said.contains("a.html: <script src=\"no-such-script.js\">: no such file no-such-script.js"), "{said}");
    assert!(
        !said.contains("#here") && !said.contains("part/b.html#b") && !said.contains("c.html"),
        "links that resolve: {said}"
    );
    assert!(pages >= 4, "{pages} pages");

    let Some(browser) = browser::chromium("the faulty book's pages") else { return };
    let pages = ["a.html", "part/b.html", "c.html"].map(PathBuf::from);
    for page in &pages {
        inject(&dest.join(page));
    }
    // in frames, and on its own (a.html); mdBook shows each image twice (the second to zoom)
    let found = open_in_frames(&browser, &dest, &pages);
    let said = |page: &str| found.get(Path::new(page)).map(|f| f.join("\n")).unwrap_or_default();
    let alone = page_faults(&browser::open(&browser, &dest.join("a.html"), WINDOW, None, &[])).join("\n");
    for a in [said("a.html"), alone] {
        assert!(a.contains("only 2/6 images decoded; not: figures/broken.png figures/gone.png\n"), "{a}");
        assert!(a.contains("said uncaught: Uncaught ReferenceError: no_such_function is not defined"), "{a}");
        assert!(a.contains("said failed to load <script> file://") && a.contains("/no-such-script.js"), "{a}");
        assert!(a.contains("a leftover {{#include... shows"), "{a}");
        assert!(!a.contains("good.png"), "{a}");
    }
    assert!(said("part/b.html").contains("a leftover {{#include... shows"), "{}", said("part/b.html"));
    assert!(!found.contains_key(Path::new("c.html")), "c.html, a page with nothing wrong: {}", said("c.html"));
}
