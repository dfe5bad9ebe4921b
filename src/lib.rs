//! The `trax` front end: the course's kernels and the commands that run them.
//!
//! The binary (`src/main.rs`) parses the command line; everything it does lives here so that
//! tests can call it too.

pub mod accumulate;
pub mod bench;
pub mod error;
pub mod kernels;
pub mod render;
pub mod tonemap_cmd;

pub use error::{Error, ErrorKind};

use std::path::PathBuf;

/// The repository's `scenes/` directory (where the default scene lives).
pub fn scenes_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("scenes")
}

/// The default scene: the Cornell box.
pub fn default_model() -> PathBuf {
    scenes_dir().join("cornell").join("cornell.obj")
}
