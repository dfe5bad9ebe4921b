//! The front end's one error type: what went wrong, in one line for the user, and the exit
//! status that kind of failure gives.
//!
//! | Status | Meaning |
//! |---|---|
//! | 0 | done (a render stopped by `--max-passes` too: what it was asked for) |
//! | 1 | the command could not be carried out: a file that cannot be read or is malformed (scene, config, saved render, EXR), a render the memory cannot hold, a kernel fault, an output that cannot be written |
//! | 2 | the command line is wrong: an unknown flag or command, a value out of its range, flags that do not go together (clap's own errors have this status too) |
//! | 130 | interrupted by Ctrl-C (128 + SIGINT, as a shell reports it), whether or not the image so far was written |
//! | 101 | a bug in `trax` (a panic); please report it |
//!
//! [`EXIT_STATUS_HELP`] is the same table as `trax --help` prints it.

use std::fmt;
use std::path::Path;

use trax_sim::error::FileError;
use trax_sim::layout::LayoutError;
use trax_sim::runner::RunError;

/// What kind of failure an [`Error`] is; the kind sets the exit status.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ErrorKind {
    /// The command line asks for something that cannot be: a value out of its range, an unknown
    /// kernel or operator, flags that conflict. Nothing was read or rendered.
    Usage,
    /// An input file is missing, unreadable or malformed (the message names the file, and the
    /// line where there is one), or belongs to another render (`--resume`).
    Input,
    /// The render could not be carried out or its results not written: memory the image does not
    /// fit, a kernel's fault, an output path that cannot be written.
    Failed,
    /// Ctrl-C stopped the command before it could finish.
    Interrupted,
}

/// Exit status of a command that did what it was asked.
pub const EXIT_SUCCESS: u8 = 0;
/// Exit status of [`ErrorKind::Input`] and [`ErrorKind::Failed`].
pub const EXIT_FAILURE: u8 = 1;
/// Exit status of [`ErrorKind::Usage`], the status clap gives its own command-line errors.
pub const EXIT_USAGE: u8 = 2;
/// Exit status after Ctrl-C: 128 + SIGINT, as a shell reports a process the signal ended.
pub const EXIT_INTERRUPTED: u8 = 130;

/// The exit statuses, as `trax --help` lists them.
pub const EXIT_STATUS_HELP: &str = "\
Exit status:
  0    done (also a render stopped by --max-passes)
  1    a file could not be read or is malformed (scene, config, saved render, EXR), the render
       could not be carried out (memory, a kernel fault) or an output could not be written
  2    a bad command line: unknown flag, value out of range, flags that conflict
  130  interrupted by Ctrl-C (the image so far is written where a render in passes allows)
  101  a bug in trax (a panic)";

/// A failure of a `trax` command: its kind and the one line to show the user (without the
/// `error: ` that `main` puts in front).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Error {
    pub kind: ErrorKind,
    pub message: String,
}

impl Error {
    pub fn new(kind: ErrorKind, message: impl Into<String>) -> Self {
        Error { kind, message: message.into() }
    }

    /// A bad command line ([`ErrorKind::Usage`]).
    pub fn usage(message: impl Into<String>) -> Self {
        Error::new(ErrorKind::Usage, message)
    }

    /// A bad input file ([`ErrorKind::Input`]).
    pub fn input(message: impl Into<String>) -> Self {
        Error::new(ErrorKind::Input, message)
    }

    /// A render or an output that failed ([`ErrorKind::Failed`]).
    pub fn failed(message: impl Into<String>) -> Self {
        Error::new(ErrorKind::Failed, message)
    }

    /// Stopped by Ctrl-C ([`ErrorKind::Interrupted`]).
    pub fn interrupted(message: impl Into<String>) -> Self {
        Error::new(ErrorKind::Interrupted, message)
    }

    /// The process's exit status for this error.
    pub fn exit_status(&self) -> u8 {
        match self.kind {
            ErrorKind::Usage => EXIT_USAGE,
            ErrorKind::Input | ErrorKind::Failed => EXIT_FAILURE,
            ErrorKind::Interrupted => EXIT_INTERRUPTED,
        }
    }
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.message)
    }
}

impl std::error::Error for Error {}

/// A file trax-sim read and could not use (a scene file, a machine config: `file:line:
/// message`): [`ErrorKind::Input`]. A file trax-sim failed to *write* is not the input's fault:
/// give it [`Error::failed`].
impl From<FileError> for Error {
    fn from(e: FileError) -> Error {
        Error::input(e.to_string())
    }
}

/// A memory image that cannot be made: a setting out of range is [`ErrorKind::Usage`], a scene
/// the machine cannot hold (empty, too deep) [`ErrorKind::Input`] (`render::layout_error` puts
/// the model's name in front, where it is known), an image too large [`ErrorKind::Failed`].
impl From<LayoutError> for Error {
    fn from(e: LayoutError) -> Error {
        let kind = match e {
            LayoutError::Setting { .. } => ErrorKind::Usage,
            LayoutError::EmptyScene | LayoutError::TooDeep { .. } => ErrorKind::Input,
            LayoutError::TooLarge { .. } | LayoutError::OutOfMemory { .. } => ErrorKind::Failed,
        };
        Error::new(kind, e.to_string())
    }
}

/// A run that stopped with a fault, or could not start: [`ErrorKind::Failed`]. (A render in
/// passes tells a cancelled run and a kernel's panic apart first.)
impl From<RunError> for Error {
    fn from(e: RunError) -> Error {
        Error::failed(e.to_string())
    }
}

impl Error {
    /// `cannot write PATH: E`, an output that could not be written ([`ErrorKind::Failed`]).
    pub fn cannot_write(path: &Path, e: impl fmt::Display) -> Self {
        Error::failed(format!("cannot write {}: {e}", path.display()))
    }

    /// `cannot create DIR: E`, an output's directory that could not be made
    /// ([`ErrorKind::Failed`]).
    pub fn cannot_create(dir: &Path, e: impl fmt::Display) -> Self {
        Error::failed(format!("cannot create {}: {e}", dir.display()))
    }
}

/// The message alone, for callers that report errors as text (the examples).
impl From<Error> for String {
    fn from(e: Error) -> String {
        e.message
    }
}

/// The front end's result.
pub type Result<T, E = Error> = std::result::Result<T, E>;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_layout_error_is_the_settings_the_scene_or_the_size() {
        let setting = LayoutError::Setting { name: "width", value: "0".into(), allowed: "1 to 32768".into() };
        let e = Error::from(setting.clone());
        assert_eq!((e.kind, e.message), (ErrorKind::Usage, setting.to_string()));
        assert_eq!(Error::from(LayoutError::EmptyScene).kind, ErrorKind::Input);
        assert_eq!(Error::from(LayoutError::TooDeep { depth: 99 }).kind, ErrorKind::Input);
        assert_eq!(Error::from(LayoutError::TooLarge { words: 1 << 40 }).kind, ErrorKind::Failed);
    }

    #[test]
    fn a_file_error_is_the_input_s_and_an_unwritable_output_says_so() {
        let e = Error::from(FileError { path: "a.obj".into(), line: Some(3), message: "bad".into() });
        assert_eq!((e.kind, e.message.as_str()), (ErrorKind::Input, "a.obj:3: bad"));
        let e = Error::cannot_write(Path::new("out/x.png"), "disk full");
        assert_eq!((e.kind, e.message.as_str()), (ErrorKind::Failed, "cannot write out/x.png: disk full"));
    }
}
