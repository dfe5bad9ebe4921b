//! Verdicts from a channel the student's code cannot write.
//!
//! The student's code runs in the test process, so nothing that process prints, and no exit
//! status, may turn into a pass. In a grading tree every test file is therefore built with the
//! grader's own harness instead of libtest's ([`test_file`]: the `#[test]` attributes taken
//! out, `main` calling the harness of `harness.rs` with the file's tests; [`manifest`]: `harness =
//! false` for each test target). The harness opens the verdict channel, a FIFO the grader holds
//! ([`Channel`]), before any test runs, and hands in a record a test. A test passes only if its
//! one verdict on the channel says so; a test without one did not finish, whatever the process
//! printed or how it ended.

use std::collections::BTreeMap;
use std::fs::File;
use std::io::{Read, Write};
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use crate::course::markers::{Tok, lex};
use crate::error::{Error, Result};

/// The most a run may hand in on the channel, bytes: 48 images of 4 MiB and the verdicts.
const MAX_CHANNEL: usize = 256 << 20;

/// The harness's source, pasted into every test file of a grading tree.
pub const HARNESS: &str = include_str!("harness.rs");

/// A course test file made into one the grader's harness runs: the file with its `#[test]`
/// lines taken out, the harness as a module, and a `main` that runs the tests. Returns the new
/// text and the tests' names, in file order. `file` names the file in errors.
pub fn test_file(file: &str, source: &str) -> Result<(String, Vec<String>)> {
    let mut tokens: Vec<(Tok, usize)> = Vec::new();
    let _ = lex::<()>(source.as_bytes(), &mut |tok, line| {
        if !matches!(tok, Tok::LineComment { .. } | Tok::BlockComment(_)) {
            tokens.push((tok, line));
        }
        Ok(())
    });
    let bad =
        |line: usize, what: &str| Error::input(format!("{file}:{line}: {what} (the grading harness cannot run it)"));
    let mut names = Vec::new();
    let mut test_lines = Vec::new();
    let mut depth = 0usize;
    let mut k = 0;
    while k < tokens.len() {
        match &tokens[k].0 {
            Tok::Punct(b'{') => depth += 1,
            Tok::Punct(b'}') => depth = depth.saturating_sub(1),
            Tok::Ident(f) if f == "fn" && depth == 0 => {
                if let Some((Tok::Ident(name), line)) = tokens.get(k + 1)
                    && name == "main"
                {
                    return Err(bad(*line, "a test file with its own `main`"));
                }
            }
            Tok::Punct(b'#') if matches!(tokens.get(k + 1), Some((Tok::Punct(b'['), _))) => {
                let line = tokens[k].1;
                let attribute = match tokens.get(k + 2) {
                    Some((Tok::Ident(a), _)) => a.as_str(),
                    _ => "",
                };
                if matches!(attribute, "should_panic" | "ignore") {
                    return Err(bad(line, &format!("`#[{attribute}]`")));
                }
                if attribute == "test" {
                    if let (Some((Tok::Punct(b'#'), _)), Some((Tok::Ident(next), _))) =
                        (tokens.get(k + 4), tokens.get(k + 6))
                        && matches!(next.as_str(), "should_panic" | "ignore")
                    {
                        return Err(bad(tokens[k + 4].1, &format!("`#[{next}]`")));
                    }
                    if !matches!(tokens.get(k + 3), Some((Tok::Punct(b']'), _))) {
                        return Err(bad(line, "a `#[test]` with arguments"));
                    }
                    if depth != 0 {
                        return Err(bad(line, "a `#[test]` inside a module or a function"));
                    }
                    if source.lines().nth(line - 1).is_none_or(|l| l.trim() != "#[test]") {
                        return Err(bad(line, "a `#[test]` that is not alone on its line"));
                    }
                    let (Some((Tok::Ident(f), _)), Some((Tok::Ident(name), _))) =
                        (tokens.get(k + 4), tokens.get(k + 5))
                    else {
                        return Err(bad(line, "a `#[test]` not followed by `fn NAME`"));
                    };
                    if f != "fn"
                        || tokens.get(k + 6).map(|t| &t.0) != Some(&Tok::Punct(b'('))
                        || tokens.get(k + 7).map(|t| &t.0) != Some(&Tok::Punct(b')'))
                        || tokens.get(k + 8).map(|t| &t.0) != Some(&Tok::Punct(b'{'))
                    {
                        return Err(bad(line, "a test that is not `fn NAME() { ... }`"));
                    }
                    names.push(name.clone());
                    test_lines.push(line);
                    k += 4;
                    continue;
                }
            }
            _ => {}
        }
        k += 1;
    }
    let mut out = String::with_capacity(source.len() + HARNESS.len() + 256);
    for (n, line) in source.lines().enumerate() {
        if !test_lines.contains(&(n + 1)) {
            out.push_str(line);
        }
        out.push('\n');
    }
    out.push_str("\n#[allow(clippy::all, unused)]\nmod __trax_harness {\n");
    out.push_str(HARNESS);
    out.push_str("}\n\nfn main() {\n    __trax_harness::main(&[\n");
    for name in &names {
        out.push_str(&format!("        (\"{name}\", {name} as fn()),\n"));
    }
    out.push_str("    ]);\n}\n");
    Ok((out, names))
}

/// A step's manifest for a grading tree: targets found by name only (`autotests`, `autobins`,
/// `autoexamples`, `autobenches` off, so nothing of `src/` becomes a target), the library
/// without unit or doc tests (they are not graded), and each of `tests` (names of
/// `tests/NAME.rs`) a test target with the grader's harness.
pub fn manifest(file: &str, text: &str, tests: &[String]) -> Result<String> {
    let mut manifest: toml::Table =
        toml::from_str(text).map_err(|e| Error::input(format!("{file}: {}", e.message())))?;
    let Some(toml::Value::Table(package)) = manifest.get_mut("package") else {
        return Err(Error::input(format!("{file}: no [package]")));
    };
    for key in ["autotests", "autobins", "autoexamples", "autobenches"] {
        package.insert(key.into(), toml::Value::Boolean(false));
    }
    let targets = tests
        .iter()
        .map(|name| {
            let mut t = toml::Table::new();
            t.insert("name".into(), toml::Value::String(name.clone()));
            t.insert("path".into(), toml::Value::String(format!("tests/{name}.rs")));
            t.insert("harness".into(), toml::Value::Boolean(false));
            toml::Value::Table(t)
        })
        .collect();
    manifest.insert("test".into(), toml::Value::Array(targets));
    // the library's own unit tests and doc tests are not graded: not built either
    let lib = manifest.entry("lib").or_insert_with(|| toml::Value::Table(toml::Table::new()));
    if let toml::Value::Table(lib) = lib {
        lib.insert("test".into(), toml::Value::Boolean(false));
        lib.insert("doctest".into(), toml::Value::Boolean(false));
    }
    toml::to_string(&manifest).map_err(|e| Error::input(format!("{file}: {e}")))
}

/// One record the harness handed in.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Record {
    Hello,
    Pass(String),
    /// The test's name and what it said.
    Fail(String, String),
    /// A PNG: its path below the image folder, and its bytes.
    Image(String, Vec<u8>),
    Done,
}

/// The records in `bytes`, and whether they end cleanly (a record cut short, by a kill in the
/// middle of a write, is dropped). A malformed record ends the reading: nothing after it
/// counts.
pub fn parse(bytes: &[u8]) -> (Vec<Record>, bool) {
    let mut records = Vec::new();
    let mut at = 0;
    while at < bytes.len() {
        let Some(nl) = bytes[at..].iter().position(|&b| b == b'\n') else { return (records, false) };
        let header = String::from_utf8_lossy(&bytes[at..at + nl]).into_owned();
        let Some((kind, len)) = header.split_once(' ') else { return (records, false) };
        let Ok(len) = len.parse::<usize>() else { return (records, false) };
        let start = at + nl + 1;
        if bytes.len() - start < len {
            return (records, false);
        }
        let payload = &bytes[start..start + len];
        at = start + len;
        let text = || String::from_utf8_lossy(payload).into_owned();
        let split = || {
            let nl = payload.iter().position(|&b| b == b'\n').unwrap_or(payload.len());
            (String::from_utf8_lossy(&payload[..nl]).into_owned(), payload.get(nl + 1..).unwrap_or(&[]).to_vec())
        };
        records.push(match kind {
            "hello" => Record::Hello,
            "pass" => Record::Pass(text()),
            "fail" => {
                let (name, said) = split();
                Record::Fail(name, String::from_utf8_lossy(&said).into_owned())
            }
            "image" => {
                let (name, png) = split();
                Record::Image(name, png)
            }
            "done" => Record::Done,
            _ => return (records, false),
        });
    }
    (records, true)
}

/// The verdicts of a run: per test, passed or what it said; a test with more than one verdict
/// failed ("more than one verdict").
pub fn verdicts(records: &[Record]) -> BTreeMap<String, std::result::Result<(), String>> {
    let mut seen: BTreeMap<String, Vec<std::result::Result<(), String>>> = BTreeMap::new();
    for r in records {
        match r {
            Record::Pass(n) => seen.entry(n.clone()).or_default().push(Ok(())),
            Record::Fail(n, said) => seen.entry(n.clone()).or_default().push(Err(said.clone())),
            _ => {}
        }
    }
    seen.into_iter()
        .map(|(name, mut v)| {
            let verdict = if v.len() == 1 { v.pop().unwrap_or(Ok(())) } else { Err("more than one verdict".into()) };
            (name, verdict)
        })
        .collect()
}

/// The grader's end of the verdict channel: a FIFO at `DIR/v` (the folder the sandbox sees as
/// `/verdict`), held open for reading and writing (so that opening it never blocks and it does
/// not end when the harness closes it). A thread reads it; once the harness has said hello it
/// removes the FIFO's name, so that nothing started later can open it. When the test process
/// has ended, [`Channel::finish`] writes an end mark of its own and returns what came before.
pub struct Channel {
    dir: PathBuf,
    file: File,
    mark: Vec<u8>,
    read: Arc<Mutex<Vec<u8>>>,
    /// More than [`MAX_CHANNEL`] bytes came: the records are cut.
    overflowed: Arc<std::sync::atomic::AtomicBool>,
    reader: Option<std::thread::JoinHandle<()>>,
}

impl Channel {
    /// Makes the FIFO in the new folder `dir` (readable and writable by the sandbox's user:
    /// the folder can be entered, not listed, by others).
    pub fn open(dir: &Path) -> Result<Channel> {
        let failed = |e: &dyn std::fmt::Display| Error::failed(format!("{}: the verdict channel: {e}", dir.display()));
        let _ = std::fs::remove_dir_all(dir);
        std::fs::create_dir_all(dir).map_err(|e| failed(&e))?;
        use std::os::unix::fs::PermissionsExt;
        std::fs::set_permissions(dir, std::fs::Permissions::from_mode(0o711)).map_err(|e| failed(&e))?;
        let fifo = dir.join("v");
        let made = std::process::Command::new("mkfifo").arg("-m").arg("0622").arg(&fifo).output();
        match made {
            Ok(o) if o.status.success() => {}
            Ok(o) => return Err(failed(&String::from_utf8_lossy(&o.stderr).trim())),
            Err(e) => return Err(failed(&format!("mkfifo: {e}"))),
        }
        let file = std::fs::OpenOptions::new().read(true).write(true).open(&fifo).map_err(|e| failed(&e))?;
        let mut reading = file.try_clone().map_err(|e| failed(&e))?;
        let mark = end_mark();
        let read = Arc::new(Mutex::new(Vec::new()));
        let overflowed = Arc::new(std::sync::atomic::AtomicBool::new(false));
        let reader = {
            let (read, mark, fifo, overflowed) =
                (Arc::clone(&read), mark.clone(), fifo.clone(), Arc::clone(&overflowed));
            std::thread::spawn(move || {
                let mut buffer = vec![0u8; 1 << 16];
                let mut unlinked = false;
                // the stream's last bytes, where the end mark shows, kept even past the cap
                let mut tail: Vec<u8> = Vec::new();
                loop {
                    let n = match reading.read(&mut buffer) {
                        Ok(0) | Err(_) => break,
                        Ok(n) => n,
                    };
                    tail.extend_from_slice(&buffer[..n]);
                    tail.drain(..tail.len().saturating_sub(mark.len()));
                    let mut all = read.lock().unwrap_or_else(|e| e.into_inner());
                    if all.len() + n > MAX_CHANNEL + mark.len() {
                        // more than a harness hands in: the rest is read and dropped (so the
                        // writer never blocks), and the records end cut short
                        overflowed.store(true, std::sync::atomic::Ordering::SeqCst);
                    } else {
                        all.extend_from_slice(&buffer[..n]);
                    }
                    if !unlinked && all.len() >= 8 {
                        // the harness has it open: its name goes, so nothing else can open it
                        let _ = std::fs::remove_file(&fifo);
                        unlinked = true;
                    }
                    if tail == mark {
                        break;
                    }
                }
            })
        };
        Ok(Channel { dir: dir.to_path_buf(), file, mark, read, overflowed, reader: Some(reader) })
    }

    /// The folder holding the FIFO, for the sandbox to see as `/verdict`.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// The FIFO's path as the grader sees it.
    pub fn path(&self) -> PathBuf {
        self.dir.join("v")
    }

    /// After the test process has ended: the records it handed in, and whether they end cleanly.
    pub fn finish(mut self) -> (Vec<Record>, bool) {
        let _ = self.file.write_all(&self.mark);
        let started = Instant::now();
        if let Some(reader) = self.reader.take() {
            while !reader.is_finished() && started.elapsed() < Duration::from_secs(10) {
                std::thread::sleep(Duration::from_millis(5));
            }
            if reader.is_finished() {
                let _ = reader.join();
            }
        }
        let mut bytes = std::mem::take(&mut *self.read.lock().unwrap_or_else(|e| e.into_inner()));
        if bytes.ends_with(&self.mark) {
            bytes.truncate(bytes.len() - self.mark.len());
        }
        let _ = std::fs::remove_dir_all(&self.dir);
        let (records, clean) = parse(&bytes);
        (records, clean && !self.overflowed.load(std::sync::atomic::Ordering::SeqCst))
    }
}

/// An end mark no record holds: not a header line (no space before its newline).
fn end_mark() -> Vec<u8> {
    let nanos = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map_or(0, |d| d.as_nanos());
    format!("\n#end-of-verdicts-{nanos:x}-{}#\n", std::process::id()).into_bytes()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_test_file_becomes_one_the_harness_runs() {
        let src = "//! Doc.\nmod checks;\n\n#[test]\nfn adds() {\n    assert_eq!(1 + 1, 2);\n}\n\n/// Not a test.\nfn helper() {}\n\n#[test]\nfn zero() {\n    let _ = \"#[test]\";\n}\n";
        let (text, names) = test_file("t.rs", src).unwrap();
        assert_eq!(names, ["adds", "zero"]);
        assert!(!text.lines().any(|l| l.trim() == "#[test]"), "{text}");
        assert!(text.contains("(\"adds\", adds as fn()),") && text.contains("fn main() {"), "{text}");
        // the lines stay where they were, so that a panic's line is the course file's
        assert_eq!(text.lines().nth(5), src.lines().nth(5));
        for (bad, says) in [
            ("mod a {\n    #[test]\n    fn b() {}\n}\n", "inside a module"),
            ("#[test]\n#[should_panic]\nfn b() {}\n", "should_panic"),
            ("#[test] fn b() {}\n", "not alone on its line"),
            ("#[test]\nfn b() -> Result<(), String> { Ok(()) }\n", "not `fn NAME() { ... }`"),
            ("fn main() {}\n", "its own `main`"),
        ] {
            let e = test_file("t.rs", bad).unwrap_err().message;
            assert!(e.contains(says) && e.starts_with("t.rs:"), "{bad}: {e}");
        }
    }

    #[test]
    fn every_test_file_of_the_course_can_be_run_by_the_harness() {
        let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("steps");
        let mut files = 0;
        for step in std::fs::read_dir(&root).unwrap().flatten() {
            for dir in ["tests", "grading"] {
                for entry in std::fs::read_dir(step.path().join(dir)).into_iter().flatten().flatten() {
                    let path = entry.path();
                    if path.extension().is_some_and(|e| e == "rs") {
                        let text = std::fs::read_to_string(&path).unwrap();
                        let (_, names) = test_file(&path.display().to_string(), &text).unwrap();
                        assert_eq!(names.len(), text.matches("#[test]").count(), "{}", path.display());
                        files += 1;
                    }
                }
            }
        }
        assert!(files > 25, "{files}");
    }

    #[test]
    fn records_are_read_back_and_a_cut_one_dropped() {
        let mut bytes = b"hello 0\npass 4\naddsfail 12\nzero\nit saidimage 9\na.png\nPNG".to_vec();
        let (records, clean) = parse(&bytes);
        assert!(clean);
        assert_eq!(
            records,
            [
                Record::Hello,
                Record::Pass("adds".into()),
                Record::Fail("zero".into(), "it said".into()),
                Record::Image("a.png".into(), b"PNG".to_vec())
            ]
        );
        bytes.extend_from_slice(b"pass 10\nab");
        let (cut, clean) = parse(&bytes);
        assert!(!clean && cut.len() == 4);
        let v = verdicts(&[Record::Pass("a".into()), Record::Pass("b".into()), Record::Fail("b".into(), "x".into())]);
        assert_eq!(v["a"], Ok(()));
        assert_eq!(v["b"], Err("more than one verdict".into()));
    }

    #[test]
    fn more_than_a_harness_hands_in_is_dropped_and_the_records_are_cut() {
        let dir = std::env::temp_dir().join(format!("trax-verdict-flood-{}", std::process::id()));
        let channel = Channel::open(&dir).unwrap();
        let mut harness = std::fs::OpenOptions::new().write(true).open(channel.path()).unwrap();
        harness.write_all(b"hello 0\npass 1\na").unwrap();
        // a record that claims more than the cap, and its bytes, all read (the writer never blocks)
        harness.write_all(format!("image {}\nx.png\n", MAX_CHANNEL + 10).as_bytes()).unwrap();
        let chunk = vec![0u8; 1 << 20];
        for _ in 0..(MAX_CHANNEL >> 20) + 1 {
            harness.write_all(&chunk).unwrap();
        }
        drop(harness);
        let (records, clean) = channel.finish();
        assert!(!clean);
        assert_eq!(records, [Record::Hello, Record::Pass("a".into())]);
        assert!(!dir.exists());
    }

    #[test]
    fn the_fifo_loses_its_name_once_the_harness_has_said_hello() {
        let dir = std::env::temp_dir().join(format!("trax-verdict-{}", std::process::id()));
        let channel = Channel::open(&dir).unwrap();
        let fifo = channel.path();
        let mut harness = std::fs::OpenOptions::new().write(true).open(&fifo).unwrap();
        harness.write_all(b"hello 0\npass 1\na").unwrap();
        let started = Instant::now();
        while fifo.exists() && started.elapsed() < Duration::from_secs(5) {
            std::thread::sleep(Duration::from_millis(2));
        }
        assert!(!fifo.exists(), "the name is gone");
        drop(harness);
        let (records, clean) = channel.finish();
        assert!(clean);
        assert_eq!(records, [Record::Hello, Record::Pass("a".into())]);
    }
}
