//! `trax grade --gradescope-package autograder.zip`: the bundle Gradescope's autograder runs,
//! so that every submission is graded in a container of its own, in parallel.
//!
//! The zip holds the course under `course/` (every file of the instructor's workspace but
//! `target/` and `.git/`: the reference solutions, the hidden tests and the rubric included,
//! which Gradescope keeps from the students) and two scripts at its top, as Gradescope asks:
//!
//! - `setup.sh`, run once when the image is built (as root, in `/autograder/source`, on
//!   Gradescope's Ubuntu): installs what building needs, bubblewrap and util-linux (the
//!   sandbox), the Rust toolchain this bundle was made with, builds `trax`, checks that the
//!   sandbox works on the image (`trax grade --check-sandbox`: the build fails if it does not),
//!   and grades the reference solutions once, so that the grading tree's crates are built into
//!   the image and a student's grading rebuilds only their steps;
//! - `run_autograder`, run for each submission: grades `/autograder/submission` into
//!   `/autograder/results/results.json`, always sandboxed (it never passes `--unsandboxed`: where
//!   the sandbox fails, the submission's results say that it could not be graded). Its root is `$AUTOGRADER_ROOT` (default `/autograder`)
//!   and its `trax` is `$TRAX` (default the one `setup.sh` built), so that it can be tried
//!   anywhere with a folder laid out like `/autograder`.

use std::io::Write;
use std::path::Path;

use zip::write::SimpleFileOptions;

use super::tree::Instructor;
use crate::error::{Error, Result};

const SETUP: &str = r#"#!/usr/bin/env bash
# Gradescope runs this once, as root, in /autograder/source, when it builds the autograder's image.
set -euo pipefail
cd "$(dirname "$0")"
export DEBIAN_FRONTEND=noninteractive
apt-get update
apt-get install -y --no-install-recommends ca-certificates curl build-essential bubblewrap util-linux
if ! command -v cargo >/dev/null; then
  curl --proto '=https' --tlsv1.2 -sSf https://sh.rustup.rs |
    sh -s -- -y --profile minimal --default-toolchain {{TOOLCHAIN}}
fi
# shellcheck disable=SC1091
source "$HOME/.cargo/env"
cd course
cargo build --release --locked --bin trax
# Grading refuses to run students' code unsandboxed: make sure the sandbox works on this image
# now, when the instructor sees the build's log, rather than at the first submission.
./target/release/trax grade --check-sandbox
# Grade the reference solutions once: the grading tree's crates are then built into the image,
# and a student's grading rebuilds only the steps they wrote.
./target/release/trax grade . --out /tmp/trax-warm-up --workspace . --no-integrated >/dev/null || true
rm -rf /tmp/trax-warm-up
"#;

const RUN: &str = r#"#!/usr/bin/env bash
# Gradescope runs this for each submission: it grades /autograder/submission into
# /autograder/results/results.json. $AUTOGRADER_ROOT stands for /autograder, $TRAX for the trax
# that setup.sh built (to try the bundle in a folder laid out like /autograder).
set -uo pipefail
ROOT=${AUTOGRADER_ROOT:-/autograder}
COURSE=$ROOT/source/course
# shellcheck disable=SC1091
[[ -f $HOME/.cargo/env ]] && source "$HOME/.cargo/env"
TRAX=${TRAX:-$COURSE/target/release/trax}
mkdir -p "$ROOT/results"
if "$TRAX" grade "$ROOT/submission" --out "$ROOT/results/grading" --workspace "$COURSE" \
  >"$ROOT/results/grading.log" 2>&1; then
  cp "$ROOT/results/grading/results.json" "$ROOT/results/results.json"
else
  # grading itself failed (not the student's code: that only costs its tests): say so, with the
  # log's last line, escaped for JSON
  last=$(tail -n 1 "$ROOT/results/grading.log" | sed 's/\\/\\\\/g; s/"/\\"/g' | tr -d '\000-\037')
  printf '{"score": 0, "output": "The autograder could not grade this submission: %s", "tests": []}\n' \
    "$last" >"$ROOT/results/results.json"
fi
"#;

/// The toolchain `setup.sh` installs: the one `rustc` here reports, else stable.
fn toolchain() -> String {
    std::process::Command::new("rustc")
        .arg("--version")
        .output()
        .ok()
        .and_then(|o| String::from_utf8(o.stdout).ok())
        .and_then(|v| v.split_whitespace().nth(1).map(str::to_string))
        .filter(|v| v.chars().all(|c| c.is_ascii_digit() || c == '.'))
        .unwrap_or_else(|| "stable".to_string())
}

/// Writes the bundle of `workspace`'s course to `zip_path` (through a temporary file and a
/// rename); returns the line to print.
pub fn write(workspace: &Path, zip_path: &Path) -> Result<String> {
    let instructor = Instructor::read(workspace)?;
    if !instructor.files.contains_key(Path::new("grading/rubric.toml")) {
        return Err(Error::input(format!(
            "{}: no grading/rubric.toml: the bundle grades with the course's rubric",
            workspace.display()
        )));
    }
    let tmp = zip_path.with_extension("zip.tmp");
    let failed = |e: &dyn std::fmt::Display| Error::failed(format!("{}: {e}", tmp.display()));
    let file = std::fs::File::create(&tmp).map_err(|e| failed(&e))?;
    let mut zip = zip::ZipWriter::new(file);
    let plain = SimpleFileOptions::default().unix_permissions(0o644);
    let exec = SimpleFileOptions::default().unix_permissions(0o755);
    let setup = SETUP.replace("{{TOOLCHAIN}}", &toolchain());
    for (name, text) in [("setup.sh", setup.as_str()), ("run_autograder", RUN)] {
        zip.start_file(name, exec).map_err(|e| failed(&e))?;
        zip.write_all(text.as_bytes()).map_err(|e| failed(&e))?;
    }
    let mut bytes = 0u64;
    for (path, contents) in &instructor.files {
        let name = format!(
            "course/{}",
            path.components().map(|c| c.as_os_str().to_string_lossy()).collect::<Vec<_>>().join("/")
        );
        let executable = path.extension().is_some_and(|e| e == "sh") || path.starts_with(".ci");
        zip.start_file(name, if executable { exec } else { plain }).map_err(|e| failed(&e))?;
        zip.write_all(contents).map_err(|e| failed(&e))?;
        bytes += contents.len() as u64;
    }
    zip.finish().map_err(|e| failed(&e))?;
    std::fs::rename(&tmp, zip_path).map_err(|e| Error::failed(format!("{}: {e}", zip_path.display())))?;
    Ok(format!(
        "Wrote {}: setup.sh, run_autograder and the course ({} files, {:.1} MB); upload it as the autograder of a \
         Gradescope programming assignment\n",
        zip_path.display(),
        instructor.files.len(),
        bytes as f64 / 1e6
    ))
}
