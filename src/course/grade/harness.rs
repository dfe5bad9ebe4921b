//! The test harness of a grading tree's test files (std only: its text is pasted into every
//! test file the grader builds, as the module `__trax_harness`, and `main` calls [`main`]).
//!
//! Before any test runs, and so before any of the student's code, it opens the verdict
//! channel: the FIFO `$TRAX_VERDICTS`, which the grader made and holds open. It says hello on
//! it, then waits until the grader has removed the FIFO's name. From then on the open file is
//! the only way to the channel: its descriptor is close-on-exec (no child inherits it), there
//! is no `/proc` or `/dev/fd` in the sandbox to reopen it by, and the student's code has no
//! `unsafe` to forge a file from a number. Every test's verdict, and the PNGs the image checks
//! wrote, go on the channel as records the grader reads; what the process prints, and how it
//! exits, decide nothing.
//!
//! A record is a line `KIND LENGTH` and then LENGTH bytes: `hello` (empty), `pass` (the test's
//! name), `fail` (the name, a newline, what it said: `thread 'NAME' panicked at FILE:LINE:COL:`
//! and the message, as libtest prints it), `image` (the file's path below the image folder, a
//! newline, its bytes), `done` (empty).
#![allow(dead_code)]

use std::collections::{BTreeSet, HashMap};
use std::fs::File;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Mutex, OnceLock};
use std::time::{Duration, Instant};

/// A test: its name and its function.
pub type Test = (&'static str, fn());

/// The biggest PNG an image check may hand in, and how many.
const MAX_IMAGE: u64 = 4 << 20;
const MAX_IMAGES: usize = 48;

struct Channel {
    file: Option<File>,
    images_sent: BTreeSet<PathBuf>,
}

static CHANNEL: Mutex<Channel> = Mutex::new(Channel { file: None, images_sent: BTreeSet::new() });
/// What each test's thread said when it panicked, by thread name.
static PANICS: OnceLock<Mutex<HashMap<String, String>>> = OnceLock::new();

fn record(kind: &str, payload: &[u8]) {
    let mut channel = CHANNEL.lock().unwrap_or_else(|e| e.into_inner());
    if let Some(file) = channel.file.as_mut() {
        let mut bytes = format!("{kind} {}\n", payload.len()).into_bytes();
        bytes.extend_from_slice(payload);
        if file.write_all(&bytes).is_err() {
            // the grader is gone: nothing more can count
            std::process::exit(3);
        }
    }
}

/// Opens the channel, or stops the process if it cannot (without a channel no verdict would
/// count). Without `$TRAX_VERDICTS` (run by hand) the verdicts are only printed.
fn open_channel() {
    let Some(path) = std::env::var_os("TRAX_VERDICTS").map(PathBuf::from) else { return };
    let file = match std::fs::OpenOptions::new().write(true).open(&path) {
        Ok(file) => file,
        Err(e) => {
            eprintln!("grading harness: cannot open the verdict channel {}: {e}", path.display());
            std::process::exit(2);
        }
    };
    CHANNEL.lock().unwrap_or_else(|e| e.into_inner()).file = Some(file);
    record("hello", b"");
    let started = Instant::now();
    while std::fs::symlink_metadata(&path).is_ok() {
        if started.elapsed() > Duration::from_secs(30) {
            eprintln!("grading harness: the grader did not take the verdict channel");
            std::process::exit(2);
        }
        std::thread::sleep(Duration::from_millis(1));
    }
}

fn panics() -> &'static Mutex<HashMap<String, String>> {
    PANICS.get_or_init(|| Mutex::new(HashMap::new()))
}

/// What a panic's payload says.
fn payload_text(payload: &(dyn std::any::Any + Send)) -> String {
    if let Some(s) = payload.downcast_ref::<&str>() {
        s.to_string()
    } else if let Some(s) = payload.downcast_ref::<String>() {
        s.clone()
    } else {
        "Box<dyn Any>".to_string()
    }
}

/// The PNGs below `dir` not handed in yet, each a regular file (links are not followed) that
/// starts as a PNG does and ends with its IEND chunk (so not one still being written).
fn send_images(dir: &Path) {
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        let Ok(entries) = std::fs::read_dir(&d) else { continue };
        for entry in entries.flatten() {
            let path = entry.path();
            let Ok(meta) = std::fs::symlink_metadata(&path) else { continue };
            if meta.is_dir() {
                stack.push(path);
                continue;
            }
            let Ok(rel) = path.strip_prefix(dir) else { continue };
            if !meta.is_file() || meta.len() > MAX_IMAGE || path.extension().is_none_or(|e| e != "png") {
                continue;
            }
            {
                let channel = CHANNEL.lock().unwrap_or_else(|e| e.into_inner());
                if channel.images_sent.contains(rel) || channel.images_sent.len() >= MAX_IMAGES {
                    continue;
                }
            }
            let Ok(bytes) = std::fs::read(&path) else { continue };
            let complete = bytes.starts_with(b"\x89PNG\r\n\x1a\n") && bytes.ends_with(b"IEND\xaeB`\x82");
            let Some(name) = rel.to_str().filter(|_| complete) else { continue };
            let mut payload = format!("{name}\n").into_bytes();
            payload.extend_from_slice(&bytes);
            record("image", &payload);
            CHANNEL.lock().unwrap_or_else(|e| e.into_inner()).images_sent.insert(rel.to_path_buf());
        }
    }
}

/// Starts `test` in a thread named after it. A thread that cannot be started now (the group is
/// at its limit of processes, say while another test's threads are running) is tried again for
/// a while before the test fails.
fn spawn_test(name: &str, test: fn()) -> std::io::Result<std::thread::JoinHandle<()>> {
    let started = Instant::now();
    loop {
        match std::thread::Builder::new().name(name.to_string()).spawn(test) {
            Ok(thread) => return Ok(thread),
            Err(e) if started.elapsed() > Duration::from_secs(10) => return Err(e),
            Err(_) => std::thread::sleep(Duration::from_millis(20)),
        }
    }
}

/// Runs `tests`, `$RUST_TEST_THREADS` (default 2) at a time, each in a thread of its own named
/// after it, and hands in a verdict for each.
pub fn main(tests: &[Test]) {
    open_channel();
    std::panic::set_hook(Box::new(|info| {
        let name = std::thread::current().name().unwrap_or("<unnamed>").to_string();
        let place =
            info.location().map_or_else(|| "?".to_string(), |l| format!("{}:{}:{}", l.file(), l.line(), l.column()));
        let said = format!("thread '{name}' panicked at {place}:\n{}", payload_text(info.payload()));
        eprintln!("{said}");
        panics().lock().unwrap_or_else(|e| e.into_inner()).entry(name).or_insert(said);
    }));
    let images = std::env::var_os("TRAX_IMAGE_CHECK_DIR").map(PathBuf::from);
    let threads = std::env::var("RUST_TEST_THREADS").ok().and_then(|t| t.parse::<usize>().ok()).unwrap_or(2).max(1);
    println!("running {} tests", tests.len());
    let next = AtomicUsize::new(0);
    std::thread::scope(|scope| {
        for _ in 0..threads.min(tests.len()) {
            scope.spawn(|| {
                loop {
                    let k = next.fetch_add(1, Ordering::SeqCst);
                    let Some(&(name, test)) = tests.get(k) else { break };
                    let ran = spawn_test(name, test).map(|t| t.join());
                    match ran {
                        Ok(Ok(())) => {
                            println!("test {name} ... ok");
                            record("pass", name.as_bytes());
                        }
                        Ok(Err(payload)) => {
                            println!("test {name} ... FAILED");
                            let said = panics().lock().unwrap_or_else(|e| e.into_inner()).remove(name);
                            let said = said.unwrap_or_else(|| {
                                format!("thread '{name}' panicked at ?:\n{}", payload_text(payload.as_ref()))
                            });
                            record("fail", format!("{name}\n{said}").as_bytes());
                        }
                        Err(e) => {
                            println!("test {name} ... FAILED");
                            record("fail", format!("{name}\nthe test's thread could not be started: {e}").as_bytes());
                        }
                    }
                    if let Some(dir) = &images {
                        send_images(dir);
                    }
                }
            });
        }
    });
    record("done", b"");
    println!("test result: see the grader's verdicts");
    std::process::exit(0);
}
