//! The `trax` front end: the course's kernels and the commands that run them.
//!
//! The binary (`src/main.rs`) parses the command line; everything it does lives here so that
//! tests can call it too.

pub mod accumulate;
pub mod bench;
pub mod course;
pub mod error;
pub mod kernels;
pub mod merge;
pub mod render;
pub mod tonemap_cmd;

pub use error::{Error, ErrorKind};

use std::path::PathBuf;

use trax_sim::scene::{MemoryFiles, Scene, SceneError, ScenePaths, load_scene_with};

/// The source tree's `scenes/` directory, for examples and tests run from the source tree.
/// `trax` itself does not look there: its default scene is built in ([`default_model`]).
pub fn scenes_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("scenes")
}

/// The directory the built-in files appear to be in. No file on disk is there, so the built-in
/// files never stand in for a file of the user's, and messages name them as built in.
pub const BUILT_IN: &str = "<built-in>";

/// The default scene: the Cornell box of `scenes/cornell/`, built into `trax`, so that `trax
/// render` with no `--model` renders it from any directory, wherever the binary was moved or
/// installed. Its view and light files are found beside it, built in too.
pub fn default_model() -> PathBuf {
    PathBuf::from(BUILT_IN).join("cornell").join("cornell.obj")
}

/// The files built into `trax`: the Cornell box's OBJ, MTL, view and light files, under
/// [`BUILT_IN`]`/cornell/`, as they were in `scenes/cornell/` when `trax` was built.
pub fn built_in_files() -> MemoryFiles {
    let dir = PathBuf::from(BUILT_IN).join("cornell");
    let mut files = MemoryFiles::new();
    files
        .insert(dir.join("cornell.obj"), &include_bytes!("../scenes/cornell/cornell.obj")[..])
        .insert(dir.join("cornell.mtl"), &include_bytes!("../scenes/cornell/cornell.mtl")[..])
        .insert(dir.join("cornell.view"), &include_bytes!("../scenes/cornell/cornell.view")[..])
        .insert(dir.join("cornell.light"), &include_bytes!("../scenes/cornell/cornell.light")[..]);
    files
}

/// The bytes of a scene file as [`load_scene`] reads them: a [`built_in_files`] path from
/// memory, any other from disk.
pub fn read_scene_file(path: &std::path::Path) -> std::io::Result<Vec<u8>> {
    let dir = PathBuf::from(BUILT_IN).join("cornell");
    let built_in: [(&str, &[u8]); 4] = [
        ("cornell.obj", include_bytes!("../scenes/cornell/cornell.obj")),
        ("cornell.mtl", include_bytes!("../scenes/cornell/cornell.mtl")),
        ("cornell.view", include_bytes!("../scenes/cornell/cornell.view")),
        ("cornell.light", include_bytes!("../scenes/cornell/cornell.light")),
    ];
    match built_in.iter().find(|(name, _)| dir.join(name) == path) {
        Some((_, bytes)) => Ok(bytes.to_vec()),
        None => std::fs::read(path),
    }
}

/// Loads a scene as [`trax_sim::scene::load_scene`] does, reading the [`built_in_files`] from
/// memory and every other file from disk.
pub fn load_scene(paths: &ScenePaths) -> Result<Scene, SceneError> {
    load_scene_with(paths, &built_in_files())
}
