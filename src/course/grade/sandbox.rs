//! Where a student's code runs: in a bubblewrap sandbox that holds only what the test reads,
//! as a user without rights, with limits that hold for everything it starts.
//!
//! What the contained process has:
//! - **A user without rights.** Run by root (Gradescope runs the autograder as root), bwrap
//!   sets up the sandbox and `setpriv` then becomes the sandbox's own unprivileged uid and gid
//!   (`200000 + slot`, no groups; no two sandboxes running at once share one), with every capability gone from every set, the bounding set
//!   included, and `no_new_privs`. Run by anyone else, a user namespace maps the process to
//!   `nobody` (65534) with every capability dropped, and no namespace can be made inside it.
//! - **Namespaces of its own**: pid (it sees its own processes only; when the test ends, the
//!   namespace's init ends and the kernel kills whatever is left, a `setsid` daemon included),
//!   mount, network (no interface but a loopback that is down), IPC, UTS, cgroup.
//! - **A minimal filesystem**, read-only: the shared libraries (`/usr/lib`, `/lib*`), `setpriv`
//!   and `prlimit`, `/dev/null`, `/dev/zero`, `/dev/random`, `/dev/urandom`, the test
//!   executable, and the course data it reads (scenes, configs, reference images), each at the
//!   path it has outside. No `/proc`, no `/sys`, no `/dev/shm`, no host `/tmp`, no `/root`, no
//!   instructor workspace, no sources, no other submission. The verdict channel's folder is
//!   `/verdict`. The one writable place is `/scratch` (also `/tmp`, `HOME` and `TMPDIR`), a
//!   tmpfs of [`Contained::scratch_mb`] MiB.
//! - **Limits for the whole group**: processes (`RLIMIT_NPROC` counts the uid's processes, and
//!   the uid is the sandbox's alone), file size, no core files, address space per process, and in
//!   [`crate::course::process::run`] wall time, output, and the resident memory of every
//!   process of the group together.
//!
//! Without bubblewrap, grading refuses to start ([`Sandbox::detect`]) unless `--unsandboxed`
//! is given; then the test is a plain process with the grader's rights and only the limits.

use std::ffi::{OsStr, OsString};
use std::path::{Path, PathBuf};
use std::process::Command;

use crate::error::{Error, Result};

/// How the student's code is contained.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Sandbox {
    /// Under `bwrap`; `as_root` when the grader is root (the uid is then switched with
    /// `setpriv`), else in a user namespace as `nobody`.
    Bubblewrap { as_root: bool },
    /// A plain process: the student's code can read and write what the grader can.
    None,
}

/// What a contained run is given.
#[derive(Clone, Debug)]
pub struct Contained<'a> {
    /// The program (the test executable), bound read-only at its own path.
    pub program: &'a Path,
    pub args: Vec<OsString>,
    /// Files and folders bound read-only at their own paths (those that do not exist are left
    /// out).
    pub data: Vec<PathBuf>,
    /// The folder of the verdict channel, seen as `/verdict`.
    pub verdict: Option<&'a Path>,
    /// Which of the sandboxes running at once this is (0, 1, ...; a grading job has
    /// [`super::GROUPS_AT_ONCE`]): the uid when run by root is `200000 + job`.
    pub job: u32,
    /// Address space a process may have, MiB.
    pub memory_mb: u64,
    /// Processes (and threads) the group may have at once.
    pub processes: u32,
    /// The size of the biggest file it may write, and of its scratch tmpfs, MiB.
    pub file_mb: u64,
    pub scratch_mb: u64,
    /// Without a sandbox: the folder standing in for `/scratch`.
    pub host_scratch: &'a Path,
    /// The environment (nothing else is passed on).
    pub env: Vec<(&'a str, OsString)>,
}

/// What the sandbox's scratch folder is called inside, and the verdict channel's folder.
pub const SCRATCH: &str = "/scratch";
pub const VERDICT: &str = "/verdict";

/// The first uid of the sandboxes when the grader is root.
pub const FIRST_UID: u32 = 200_000;

impl Sandbox {
    /// The sandbox, after a run in it proved that it works here and holds: the uid is not
    /// root and no capability is left. With `unsandboxed`, none, and a line saying so. Without
    /// a working sandbox, an error saying why and what to install.
    pub fn detect(unsandboxed: bool) -> Result<(Sandbox, String)> {
        if unsandboxed {
            return Ok((
                Sandbox::None,
                "sandbox: none (--unsandboxed): the student's code runs with the grader's rights".into(),
            ));
        }
        let sandbox = Sandbox::Bubblewrap { as_root: running_as_root() };
        match sandbox.probe(&bwrap()) {
            Ok(()) => Ok((sandbox, sandbox.describe())),
            Err(why) => Err(Error::failed(format!(
                "refusing to grade without a sandbox: {why}.\n  trax grade runs students' code in bubblewrap, as a user \
                 without rights (install bubblewrap and util-linux: apt-get install bubblewrap util-linux). To grade \
                 anyway, with the student's code holding the grader's rights, give --unsandboxed"
            ))),
        }
    }

    /// One line for the report.
    pub fn describe(&self) -> String {
        match self {
            Sandbox::Bubblewrap { as_root: true } => "sandbox: bubblewrap, as a job's own unprivileged uid without \
                capabilities; own pid, mount, network, IPC and UTS namespaces; only the test, its libraries and the \
                course data, read-only; a size-limited scratch tmpfs"
                .into(),
            Sandbox::Bubblewrap { as_root: false } => "sandbox: bubblewrap, as nobody in a user namespace without \
                capabilities; own pid, mount, network, IPC and UTS namespaces; only the test, its libraries and the \
                course data, read-only; a size-limited scratch tmpfs"
                .into(),
            Sandbox::None => "sandbox: none".into(),
        }
    }

    /// Runs `setpriv --dump` contained and reads what it says of itself.
    fn probe(&self, bwrap: &OsStr) -> std::result::Result<(), String> {
        let Some(setpriv) = find("setpriv") else { return Err("setpriv (util-linux) is not installed".into()) };
        if find("prlimit").is_none() {
            return Err("prlimit (util-linux) is not installed".into());
        }
        let scratch = std::env::temp_dir();
        let run = Contained {
            program: &setpriv,
            args: vec!["--dump".into()],
            data: Vec::new(),
            verdict: None,
            job: 0,
            memory_mb: 1024,
            processes: 16,
            file_mb: 1,
            scratch_mb: 1,
            host_scratch: &scratch,
            env: Vec::new(),
        };
        let out = self.command_with(&run, bwrap).output().map_err(|e| match e.kind() {
            std::io::ErrorKind::NotFound => "bubblewrap (bwrap) is not installed".to_string(),
            _ => format!("bwrap: {e}"),
        })?;
        let said = String::from_utf8_lossy(&out.stdout).into_owned() + &String::from_utf8_lossy(&out.stderr);
        if !out.status.success() {
            return Err(format!("bubblewrap does not work here: {}", said.trim()));
        }
        let field = |name: &str| {
            said.lines().find_map(|l| l.strip_prefix(name)).map(|v| v.trim_start_matches(':').trim().to_string())
        };
        let uid = field("uid").unwrap_or_default();
        if uid.is_empty() || uid == "0" {
            return Err(format!("the sandbox's process is root (setpriv --dump said: {})", said.trim()));
        }
        // setpriv leaves out the effective and permitted sets when they are empty
        for set in
            ["Effective capabilities", "Permitted capabilities", "Ambient capabilities", "Capability bounding set"]
        {
            let value = field(set);
            let empty = value.as_deref().is_none_or(|v| v == "[none]");
            if !empty || (set == "Capability bounding set" && value.is_none()) {
                return Err(format!("the sandbox's process keeps capabilities ({set}: {})", value.unwrap_or_default()));
            }
        }
        Ok(())
    }

    /// The command that runs `run` contained.
    pub fn command(&self, run: &Contained) -> Command {
        self.command_with(run, &bwrap())
    }

    fn command_with(&self, run: &Contained, bwrap: &OsStr) -> Command {
        // prlimit: the limits, then the program
        let limits: Vec<OsString> = [
            format!("--nproc={}", run.processes),
            format!("--as={}", run.memory_mb.saturating_mul(1 << 20)),
            format!("--fsize={}", run.file_mb.saturating_mul(1 << 20)),
            "--core=0".to_string(),
            "--nofile=1024".to_string(),
        ]
        .into_iter()
        .map(OsString::from)
        .collect();
        let prlimit = find("prlimit").unwrap_or_else(|| PathBuf::from("/usr/bin/prlimit"));
        let mut cmd = match self {
            Sandbox::Bubblewrap { as_root } => {
                let mut cmd = Command::new(bwrap);
                if *as_root {
                    // no user namespace: setpriv, still root inside, becomes the sandbox's uid
                    cmd.args([
                        "--unshare-pid",
                        "--unshare-net",
                        "--unshare-ipc",
                        "--unshare-uts",
                        "--unshare-cgroup-try",
                    ]);
                } else {
                    cmd.args([
                        "--unshare-all",
                        "--unshare-user",
                        "--uid",
                        "65534",
                        "--gid",
                        "65534",
                        "--disable-userns",
                        "--cap-drop",
                        "ALL",
                    ]);
                }
                cmd.args(["--die-with-parent", "--new-session"]);
                let mut links = Vec::new();
                let mut bound: Vec<PathBuf> = Vec::new();
                for lib in ["/usr/lib", "/usr/lib64", "/lib", "/lib64", "/lib32", "/usr/lib32"] {
                    let path = Path::new(lib);
                    match std::fs::read_link(path) {
                        Ok(to) => links.push((to, path)),
                        Err(_) if path.is_dir() => bound.push(path.to_path_buf()),
                        Err(_) => {}
                    }
                }
                bound.push(prlimit.clone());
                bound.push(run.program.to_path_buf());
                if *as_root && let Some(setpriv) = find("setpriv") {
                    bound.push(setpriv);
                }
                bound.extend(run.data.iter().filter(|p| p.exists()).cloned());
                // the folders above what is bound, made by hand: bwrap would make them 0700, which
                // the sandbox's user could not enter
                let mut above: Vec<&Path> =
                    bound.iter().flat_map(|p| p.ancestors().skip(1)).filter(|a| a.parent().is_some()).collect();
                above.sort_by_key(|a| a.components().count());
                above.dedup();
                let mut made = std::collections::BTreeSet::new();
                for dir in above {
                    if made.insert(dir) {
                        cmd.args(["--perms", "0755", "--dir"]).arg(dir);
                    }
                }
                for path in &bound {
                    cmd.arg("--ro-bind").arg(path).arg(path);
                }
                for (to, path) in links {
                    cmd.arg("--symlink").arg(to).arg(path);
                }
                cmd.args(["--perms", "0755", "--dir", "/dev"]);
                for dev in ["/dev/null", "/dev/zero", "/dev/random", "/dev/urandom"] {
                    cmd.args(["--dev-bind", dev, dev]);
                }
                if let Some(verdict) = run.verdict {
                    cmd.arg("--ro-bind").arg(verdict).arg(VERDICT);
                }
                cmd.args(["--perms", "1777", "--size"])
                    .arg(run.scratch_mb.saturating_mul(1 << 20).to_string())
                    .args(["--tmpfs", SCRATCH]);
                if !bound.iter().any(|p| p.starts_with("/tmp")) {
                    // else `/tmp` holds what is bound below it, read-only, and nothing of the host's
                    cmd.args(["--symlink", SCRATCH, "/tmp"]);
                }
                cmd.args(["--remount-ro", "/", "--chdir", SCRATCH, "--"]);
                if *as_root {
                    let uid = (FIRST_UID + run.job).to_string();
                    cmd.arg(find("setpriv").unwrap_or_else(|| PathBuf::from("/usr/bin/setpriv")))
                        .args(["--reuid", &uid, "--regid", &uid, "--clear-groups"])
                        .args(["--inh-caps=-all", "--ambient-caps=-all", "--bounding-set=-all", "--no-new-privs"]);
                }
                cmd.arg(&prlimit);
                cmd
            }
            Sandbox::None => {
                let mut cmd = Command::new(&prlimit);
                cmd.current_dir(run.host_scratch);
                cmd
            }
        };
        cmd.args(limits).arg("--").arg(run.program).args(&run.args);
        let scratch: &OsStr = match self {
            Sandbox::Bubblewrap { .. } => OsStr::new(SCRATCH),
            Sandbox::None => run.host_scratch.as_os_str(),
        };
        cmd.env_clear().env("PATH", "/usr/bin:/bin").env("HOME", scratch).env("TMPDIR", scratch);
        for (k, v) in &run.env {
            cmd.env(k, v);
        }
        cmd
    }

    /// Where the verdict channel's FIFO is, as the contained process sees it.
    pub fn verdict_path(&self, host_dir: &Path) -> PathBuf {
        match self {
            Sandbox::Bubblewrap { .. } => Path::new(VERDICT).join("v"),
            Sandbox::None => host_dir.join("v"),
        }
    }

    /// Where the contained process's scratch folder is, as it sees it.
    pub fn scratch_path(&self, host_scratch: &Path) -> PathBuf {
        match self {
            Sandbox::Bubblewrap { .. } => PathBuf::from(SCRATCH),
            Sandbox::None => host_scratch.to_path_buf(),
        }
    }
}

/// The bubblewrap to run: `$TRAX_BWRAP` (the tests point it at one that is not there), else
/// `bwrap` on the `PATH`.
fn bwrap() -> OsString {
    std::env::var_os("TRAX_BWRAP").unwrap_or_else(|| "bwrap".into())
}

/// Whether this process is root (the owner of `/proc/self` is the effective uid).
pub fn running_as_root() -> bool {
    use std::os::unix::fs::MetadataExt;
    std::fs::metadata("/proc/self").is_ok_and(|m| m.uid() == 0)
}

/// A program on the `PATH` (or in `/usr/bin`, `/bin`), its links resolved.
fn find(name: &str) -> Option<PathBuf> {
    let path = std::env::var_os("PATH").unwrap_or_default();
    std::env::split_paths(&path)
        .chain([PathBuf::from("/usr/bin"), PathBuf::from("/bin")])
        .map(|dir| dir.join(name))
        .find(|p| p.is_file())
        .and_then(|p| std::fs::canonicalize(p).ok())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::course::process::{self, Limits};

    fn contained<'a>(program: &'a Path, args: &[&str], scratch: &'a Path) -> Contained<'a> {
        Contained {
            program,
            args: args.iter().map(OsString::from).collect(),
            data: Vec::new(),
            verdict: None,
            job: 7,
            memory_mb: 1024,
            processes: 32,
            file_mb: 4,
            scratch_mb: 8,
            host_scratch: scratch,
            env: Vec::new(),
        }
    }

    /// The sandbox of this machine; `None` where there is none, after a `SKIPPED` line (a
    /// failure when `CI` is set: [`trax_testkit::needs`]).
    #[track_caller]
    fn sandbox() -> Option<Sandbox> {
        let found = Sandbox::detect(false).map(|(sandbox, _)| sandbox).map_err(|e| {
            assert!(e.message.contains("refusing to grade without a sandbox"), "{}", e.message);
            e.message.lines().next().unwrap_or_default().trim_end_matches('.').to_string()
        });
        trax_testkit::needs::require(trax_testkit::needs::SANDBOX, found)
    }

    #[test]
    fn the_sandboxed_process_is_no_one_sees_nothing_and_can_write_only_its_scratch() {
        let Some(sandbox) = sandbox() else { return };
        let scratch = std::env::temp_dir();
        // setpriv --dump, contained, says who the process is
        let setpriv = find("setpriv").unwrap();
        let ran = process::run(sandbox.command(&contained(&setpriv, &["--dump"], &scratch)), Limits::default());
        assert!(ran.success(), "{}", ran.output);
        let uid = if running_as_root() { (FIRST_UID + 7).to_string() } else { "65534".to_string() };
        assert!(ran.output.contains(&format!("uid: {uid}")), "{}", ran.output);
        assert!(ran.output.contains("Capability bounding set: [none]"), "{}", ran.output);
        assert!(ran.output.contains("Supplementary groups: [none]"), "{}", ran.output);
        // prlimit, contained, shows the limits it was given
        let prlimit = find("prlimit").unwrap();
        let ran = process::run(sandbox.command(&contained(&prlimit, &[], &scratch)), Limits::default());
        assert!(ran.success(), "{}", ran.output);
        let line = |name: &str| ran.output.lines().find(|l| l.starts_with(name)).unwrap_or_default().to_string();
        assert!(line("NPROC").contains(" 32 "), "{}", ran.output);
        assert!(line("FSIZE").contains(&(4u64 << 20).to_string()), "{}", ran.output);
        assert!(line("AS ").contains(&(1024u64 << 20).to_string()), "{}", ran.output);
        assert!(line("CORE").contains(" 0 "), "{}", ran.output);
    }

    #[test]
    fn what_the_sandbox_holds_is_only_what_it_was_given() {
        let Some(sandbox) = sandbox() else { return };
        // bash is not in the sandbox: it fails to start there, which is the point
        let scratch = std::env::temp_dir();
        let bash = find("bash").unwrap();
        let ran = process::run(sandbox.command(&contained(&bash, &["-c", "true"], &scratch)), Limits::default());
        assert!(ran.success(), "the program given is bound: {}", ran.output);
        let mut run = contained(&bash, &[], &scratch);
        run.args = vec![
            "-c".into(),
            "for p in /proc/self /sys /root /etc/passwd /dev/shm /usr/bin/bash /home; do [ -e $p ] && echo \"seen $p\"; done; \
             echo x > /scratch/a && echo wrote-scratch; echo x > /tmp/b && echo wrote-tmp; \
             echo x > /usr/lib/x 2>/dev/null && echo wrote-lib; echo x > /x 2>/dev/null && echo wrote-root; \
             (exec 3<>/dev/tcp/127.0.0.1/22) 2>/dev/null && echo network; true"
                .into(),
        ];
        let ran = process::run(sandbox.command(&run), Limits::default());
        assert!(ran.success(), "{}", ran.output);
        // bash itself is bound at its path; nothing else of /usr/bin or the host is there
        let seen: Vec<&str> = ran.output.lines().filter(|l| l.starts_with("seen ")).collect();
        let expected: &[&str] = if bash == Path::new("/usr/bin/bash") { &["seen /usr/bin/bash"] } else { &[] };
        assert_eq!(seen, expected, "{}", ran.output);
        assert!(ran.output.contains("wrote-scratch") && ran.output.contains("wrote-tmp"), "{}", ran.output);
        for never in ["wrote-lib", "wrote-root", "network"] {
            assert!(!ran.output.contains(never), "{never}: {}", ran.output);
        }
    }

    #[test]
    fn without_a_sandbox_grading_refuses_unless_told_to_run_unsandboxed() {
        let (sandbox, note) = Sandbox::detect(true).unwrap();
        assert_eq!(sandbox, Sandbox::None);
        assert!(note.contains("--unsandboxed"), "{note}");
        // the probe looks for util-linux's setpriv and prlimit first: where one is missing, it
        // says so whatever bwrap is
        let util_linux = match (find("setpriv"), find("prlimit")) {
            (None, _) => Some("setpriv (util-linux) is not installed"),
            (_, None) => Some("prlimit (util-linux) is not installed"),
            _ => None,
        };
        // a machine without bubblewrap
        let missing = Sandbox::Bubblewrap { as_root: running_as_root() }.probe(OsStr::new("/nonexistent/bwrap"));
        assert_eq!(missing, Err(util_linux.unwrap_or("bubblewrap (bwrap) is not installed").to_string()));
        // a bwrap that cannot make its namespaces (`false` stands in for one refused by the kernel)
        let refused = Sandbox::Bubblewrap { as_root: false }.probe(OsStr::new("false")).unwrap_err();
        assert!(refused.contains(util_linux.unwrap_or("does not work here")), "{refused}");
    }
}
