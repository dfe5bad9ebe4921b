//! Errors in input files: which file, which line, and what is wrong.
//!
//! Every reader of a file the user gives (the scene's OBJ, MTL, `.view` and `.light` files, a
//! simtrax config file, a memory image) reports a bad file with one [`FileError`], printed as
//! `file:line: message` (or `file: message` when the problem is not on one line).

use std::fmt;
use std::path::{Path, PathBuf};

/// An error in an input file, naming the file and, where there is one, the line.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct FileError {
    pub path: PathBuf,
    /// 1-based line number, when the problem is on one line.
    pub line: Option<usize>,
    pub message: String,
}

impl FileError {
    pub fn new(path: &Path, line: Option<usize>, message: impl Into<String>) -> Self {
        FileError { path: path.to_path_buf(), line, message: message.into() }
    }
}

impl fmt::Display for FileError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.line {
            Some(line) => write!(f, "{}:{}: {}", self.path.display(), line, self.message),
            None => write!(f, "{}: {}", self.path.display(), self.message),
        }
    }
}

impl std::error::Error for FileError {}

/// Reads the text of an input file, turning I/O and encoding errors into [`FileError`]s.
pub fn read_text(path: &Path) -> Result<String, FileError> {
    let bytes = std::fs::read(path).map_err(|e| FileError::new(path, None, format!("cannot read the file: {e}")))?;
    decode_text(bytes, path)
}

/// Turns the bytes of an input file into text, naming the line of a byte that is not UTF-8.
/// A byte-order mark is dropped: it is not part of the first line.
pub fn decode_text(bytes: Vec<u8>, path: &Path) -> Result<String, FileError> {
    let mut text = String::from_utf8(bytes).map_err(|e| {
        let valid = &e.as_bytes()[..e.utf8_error().valid_up_to()];
        let line = 1 + valid.iter().filter(|&&b| b == b'\n').count();
        FileError::new(path, Some(line), "the file is not valid UTF-8 text")
    })?;
    if text.starts_with('\u{feff}') {
        text.drain(..'\u{feff}'.len_utf8());
    }
    Ok(text)
}
