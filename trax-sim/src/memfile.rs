//! Memory images in files, as simtrax's `--write-mem-file` writes them.
//!
//! simtrax's `--write-mem-file` lays the scene out, writes its memory image to `--mem-file`
//! (`memory.mem` by default) and exits without running a program. The file is the words
//! `mem[0 .. END)`, END being header word 14 (the first word after the image, where the queue
//! words start), each word 4 bytes, little-endian, with nothing before or after: a raw copy of
//! the header, the framebuffer, the z-buffer and every scene record. The queue words and the
//! heap after END are not part of it.
//!
//! [`image_words`] gives those words of a loaded [`Machine`], [`write()`] puts them in a file
//! (whole or not at all: a temporary file beside the target, then a rename), and [`read`] reads
//! such a file back into words, checking that it is one (a whole number of words, at least the
//! header, and as many words as its word 14 says), for comparing one image with another.

use std::io::Write;
use std::path::Path;

use crate::error::FileError;
use crate::layout::{HEADER_WORDS, header};
use crate::machine::Machine;
use crate::output::write_atomically;

/// simtrax's `--mem-file` when none is given.
pub const DEFAULT_FILE: &str = "memory.mem";

/// The words of `machine`'s memory image, `mem[0 .. END)`, as they are now.
pub fn image_words(machine: &Machine) -> Vec<u32> {
    machine.memory().snapshot(0, machine.layout().end as usize)
}

/// `words` as the file holds them: 4 bytes each, little-endian.
pub fn to_bytes(words: &[u32]) -> Vec<u8> {
    words.iter().flat_map(|w| w.to_le_bytes()).collect()
}

/// Writes `machine`'s memory image to `path` ([`image_words`], little-endian). The file appears
/// whole or not at all; an existing file of that name is replaced.
pub fn write(machine: &Machine, path: &Path) -> Result<(), FileError> {
    let bytes = to_bytes(&image_words(machine));
    write_atomically(path, |out| out.write_all(&bytes))
        .map_err(|e| FileError::new(path, None, format!("cannot write the memory image: {e}")))
}

/// Reads a memory image written by [`write()`] or by simtrax's `--write-mem-file`: its words,
/// `mem[0 .. END)`. A file that is not a whole number of words, is shorter than the header, or
/// whose word 14 (END) does not give its length is an error naming the file.
pub fn read(path: &Path) -> Result<Vec<u32>, FileError> {
    let bytes = std::fs::read(path).map_err(|e| FileError::new(path, None, format!("cannot read the file: {e}")))?;
    from_bytes(&bytes).map_err(|message| FileError::new(path, None, message))
}

/// The words of a memory image's bytes (see [`read`]); the message says what is wrong.
pub fn from_bytes(bytes: &[u8]) -> Result<Vec<u32>, String> {
    if !bytes.len().is_multiple_of(4) {
        return Err(format!(
            "{} bytes is not a whole number of 4-byte words: not a memory image (raw little-endian words)",
            bytes.len()
        ));
    }
    let words: Vec<u32> = bytes.chunks_exact(4).map(|b| u32::from_le_bytes([b[0], b[1], b[2], b[3]])).collect();
    if words.len() < HEADER_WORDS as usize {
        return Err(format!(
            "{} words is shorter than the memory image's {HEADER_WORDS}-word header: not a memory image",
            words.len()
        ));
    }
    let end = words[header::END_MEMORY as usize];
    if end as usize != words.len() {
        return Err(format!(
            "header word 14 (END) is {} but the file holds {} words: a memory image holds the words before END",
            end as i32,
            words.len()
        ));
    }
    Ok(words)
}
