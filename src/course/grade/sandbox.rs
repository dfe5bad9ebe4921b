//! Where a student's code runs: under bubblewrap when it is installed (no network, the whole
//! machine read-only, the instructor's tree and the built tests included, only a scratch folder
//! and a private `/tmp` writable), else as a plain process, and said so. Either way with a limit
//! on its address space (`ulimit -v`), and the time and output limits of [`crate::course::process`].

use std::ffi::OsStr;
use std::path::Path;
use std::process::Command;

/// How the student's code is contained.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Sandbox {
    /// Under `bwrap`.
    Bubblewrap,
    /// A plain process: the student's code can read and write what the grader can.
    None,
}

impl Sandbox {
    /// Bubblewrap if `bwrap` is installed and works here (`unsandboxed` forces none), with a
    /// line saying which.
    pub fn detect(unsandboxed: bool) -> (Sandbox, String) {
        if unsandboxed {
            return (
                Sandbox::None,
                "sandbox: none (--unsandboxed): the student's code runs with the grader's rights".into(),
            );
        }
        let works = Command::new("bwrap")
            .args(["--ro-bind", "/", "/", "--dev", "/dev", "--proc", "/proc", "--unshare-net", "--", "true"])
            .output()
            .is_ok_and(|o| o.status.success());
        if works {
            (Sandbox::Bubblewrap, "sandbox: bubblewrap (no network, read-only but for a scratch folder)".into())
        } else {
            (
                Sandbox::None,
                "sandbox: none: bubblewrap (bwrap) is not installed or does not work here, so the student's code \
                 runs unsandboxed, with the grader's rights (apt-get install bubblewrap)"
                    .into(),
            )
        }
    }

    /// The command that runs `program args` contained, in the writable folder `scratch` (its
    /// working directory and `HOME`), with at most `memory_mb` MiB of address space and the
    /// environment `env` only. `/tmp` is a private empty folder; the folders of `keep` (the
    /// built tests, the tree they read), wherever they are, /tmp included, stay visible,
    /// read-only.
    pub fn command<S: AsRef<OsStr>>(
        &self,
        program: &Path,
        args: &[S],
        scratch: &Path,
        keep: &[&Path],
        memory_mb: u64,
        env: &[(&str, &OsStr)],
    ) -> Command {
        // `sh -c 'ulimit -v N; exec "$0" "$@"' program args...`: the limit, then the program
        let limit = format!("ulimit -v {} 2>/dev/null; exec \"$0\" \"$@\"", memory_mb.saturating_mul(1024));
        let mut cmd = match self {
            Sandbox::Bubblewrap => {
                let mut cmd = Command::new("bwrap");
                cmd.args(["--ro-bind", "/", "/", "--dev", "/dev", "--proc", "/proc", "--tmpfs", "/tmp"]);
                for dir in keep {
                    cmd.arg("--ro-bind").arg(dir).arg(dir);
                }
                cmd.arg("--bind")
                    .arg(scratch)
                    .arg(scratch)
                    .args(["--unshare-net", "--unshare-ipc", "--unshare-uts", "--die-with-parent", "--new-session"])
                    .arg("--chdir")
                    .arg(scratch)
                    .args(["--", "sh", "-c", &limit]);
                cmd
            }
            Sandbox::None => {
                let mut cmd = Command::new("sh");
                cmd.args(["-c", &limit]).current_dir(scratch);
                cmd
            }
        };
        cmd.arg(program).args(args);
        cmd.env_clear()
            .env("PATH", std::env::var_os("PATH").unwrap_or_else(|| "/usr/bin:/bin".into()))
            .env("HOME", scratch)
            .env("TMPDIR", if *self == Sandbox::Bubblewrap { Path::new("/tmp") } else { scratch });
        for (k, v) in env {
            cmd.env(k, v);
        }
        cmd
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::course::process::{self, Limits};

    #[test]
    fn the_sandbox_lets_the_scratch_folder_be_written_and_nothing_else() {
        let (sandbox, note) = Sandbox::detect(false);
        if sandbox == Sandbox::None {
            // without bubblewrap there is nothing to hold; the note says so
            assert!(note.contains("unsandboxed"), "{note}");
            return;
        }
        let scratch = std::env::temp_dir().join(format!("trax-sandbox-{}", std::process::id()));
        std::fs::create_dir_all(&scratch).unwrap();
        // outside the scratch folder and outside /tmp (which is private to the sandbox)
        let outside = std::env::current_dir().unwrap().join(format!("trax-sandbox-outside-{}", std::process::id()));
        let script = format!(
            "echo in > inside.txt && echo ok-inside; echo out > {} 2>/dev/null || echo refused-outside; \
             (exec 3<>/dev/tcp/1.1.1.1/80) 2>/dev/null && echo network || echo no-network",
            outside.display()
        );
        let cmd = sandbox.command(Path::new("bash"), &["-c", &script], &scratch, &[], 1024, &[]);
        let ran = process::run(cmd, Limits::default());
        assert!(ran.output.contains("ok-inside"), "{}", ran.output);
        assert!(ran.output.contains("refused-outside"), "{}", ran.output);
        assert!(ran.output.contains("no-network"), "{}", ran.output);
        assert!(scratch.join("inside.txt").exists());
        assert!(!outside.exists());
        std::fs::remove_dir_all(&scratch).unwrap();
    }

    #[test]
    fn memory_is_limited_in_either_mode() {
        let scratch = std::env::temp_dir().join(format!("trax-sandbox-mem-{}", std::process::id()));
        std::fs::create_dir_all(&scratch).unwrap();
        for sandbox in [Sandbox::detect(false).0, Sandbox::None] {
            let cmd = sandbox.command(Path::new("sh"), &["-c", "ulimit -v"], &scratch, &[], 512, &[]);
            let ran = process::run(cmd, Limits::default());
            assert_eq!(ran.output.trim(), "524288", "{sandbox:?}: {}", ran.output);
        }
        std::fs::remove_dir_all(&scratch).unwrap();
    }
}
