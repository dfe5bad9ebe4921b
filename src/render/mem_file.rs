//! `trax render --write-mem-file`: the memory image, written as simtrax's `--write-mem-file`
//! writes it, and no render.
//!
//! The scene is laid out with the flags' settings (`--num-samples` whole in header word 17, no
//! kernel's heap: no kernel runs) and `mem[0 .. END)` is written to `--mem-file` (`memory.mem` by
//! default) as little-endian 4-byte words ([`trax_sim::memfile`]), through a temporary file and
//! a rename, so the file appears whole or not at all. Then `trax` exits, as simtrax does.

use std::path::PathBuf;

use trax_sim::machine::Machine;
use trax_sim::memfile;

use super::RenderArgs;
use super::plan::layout_error;
use crate::error::{Error, Result};

/// Checks the flags as a render would, lays the scene out and writes its memory image; returns
/// the line to print.
pub fn write_mem_file(args: &RenderArgs) -> Result<String> {
    args.check()?;
    let paths = args.scene_paths();
    let scene = crate::load_scene(&paths)?;
    for w in &scene.warnings {
        eprintln!("warning: {w}");
    }
    let machine = Machine::load(&scene, &args.settings()).map_err(|e| layout_error(e, &paths.model))?;
    let path = args.mem_file.clone().unwrap_or_else(|| PathBuf::from(memfile::DEFAULT_FILE));
    // a file this writes: the output's failure, not the input's
    memfile::write(&machine, &path).map_err(|e| Error::failed(e.to_string()))?;
    Ok(format!(
        "Wrote {}: the memory image of {} at {}x{}, {} words (mem[0 .. END), little-endian); nothing rendered\n",
        path.display(),
        scene.model_path.display(),
        args.width,
        args.height,
        machine.layout().end
    ))
}
