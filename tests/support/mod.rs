//! What the front end's end-to-end tests share: a temporary folder for each test, and running
//! the `trax` binary the tests were built with.
#![allow(dead_code)]

use std::ffi::OsStr;
use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::atomic::{AtomicUsize, Ordering};

/// A fresh folder under the system's temporary directory, unique to one test of one test
/// process: removed when the test passes, kept for a look when it fails.
pub struct TempDir {
    pub path: PathBuf,
}

impl TempDir {
    /// `trax-TESTFILE-NAME-PID-K`, empty.
    pub fn new(name: &str) -> TempDir {
        static NEXT: AtomicUsize = AtomicUsize::new(0);
        let k = NEXT.fetch_add(1, Ordering::Relaxed);
        let path =
            std::env::temp_dir().join(format!("trax-{}-{name}-{}-{k}", env!("CARGO_CRATE_NAME"), std::process::id()));
        let _ = fs::remove_dir_all(&path);
        fs::create_dir_all(&path).expect("create the test's folder");
        TempDir { path }
    }

    pub fn path(&self) -> &Path {
        &self.path
    }

    pub fn join(&self, rel: impl AsRef<Path>) -> PathBuf {
        self.path.join(rel)
    }

    /// Writes `rel` (its folders made) and returns the folder, for chaining.
    pub fn write(&self, rel: &str, contents: &str) -> &Self {
        self.file(rel, contents);
        self
    }

    /// Writes `rel` (its folders made) and returns its path.
    pub fn file(&self, rel: &str, contents: &str) -> PathBuf {
        let path = self.path.join(rel);
        fs::create_dir_all(path.parent().expect("a file has a folder")).expect("create a fixture's folder");
        fs::write(&path, contents).expect("write a fixture file");
        path
    }

    /// Copies the Cornell box (obj, mtl, view, light) here and returns the OBJ's path.
    pub fn cornell(&self) -> PathBuf {
        for ext in ["obj", "mtl", "view", "light"] {
            let name = format!("cornell.{ext}");
            fs::copy(repo_path("scenes/cornell").join(&name), self.path.join(&name)).expect("copy the Cornell box");
        }
        self.path.join("cornell.obj")
    }

    /// The names of the folder's entries, sorted.
    pub fn names(&self) -> Vec<String> {
        let mut names: Vec<String> = fs::read_dir(&self.path)
            .expect("read the test's folder")
            .map(|e| e.expect("an entry").file_name().to_string_lossy().into_owned())
            .collect();
        names.sort();
        names
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        if !std::thread::panicking() {
            let _ = fs::remove_dir_all(&self.path);
        }
    }
}

/// `relative` in the source tree (`scenes/...`, `configs/...`).
pub fn repo_path(relative: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(relative)
}

/// Runs the `trax` the tests were built with, in `dir`, with `args` (no backtraces).
pub fn trax<S: AsRef<OsStr>>(dir: &Path, args: &[S]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_trax"))
        .args(args)
        .current_dir(dir)
        .env("RUST_BACKTRACE", "0")
        .output()
        .expect("run the trax binary")
}

/// Bytes a process wrote, as text.
pub fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}
