//! Running a command the way `trax check` and `trax grade` run a student's tests: standard
//! output and standard error in one pipe (in the order they were written), in a process group of
//! its own, stopped with everything it started when it runs past its time or prints past its
//! share.

use std::io::Read;
use std::process::{Child, Command, ExitStatus, Stdio};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::time::{Duration, Instant};

/// How long a command may run and how much it may print.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Limits {
    /// Wall time; `None` for no limit.
    pub wall: Option<Duration>,
    /// Bytes of output kept and allowed; `None` for no limit.
    pub output: Option<usize>,
    /// Bytes of resident memory the command and every process it started may hold together
    /// (read from `/proc` every 50 ms); `None` for no limit.
    pub memory: Option<u64>,
}

/// How a command ended.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Ending {
    /// It exited with this status.
    Exited(i32),
    /// A signal ended it (an abort, a stack overflow, a kill from outside).
    Signalled(i32),
    /// It ran past [`Limits::wall`] and was stopped.
    TimedOut(Duration),
    /// It printed past [`Limits::output`] and was stopped.
    PrintedTooMuch(usize),
    /// Its processes together held more than [`Limits::memory`] bytes and were stopped.
    TooMuchMemory(u64),
    /// It could not be started.
    NotStarted(String),
}

impl Ending {
    pub fn success(&self) -> bool {
        *self == Ending::Exited(0)
    }

    /// What happened, for a report: "exit status 101", "stopped after 300 s", ...
    pub fn describe(&self) -> String {
        match self {
            Ending::Exited(code) if *code <= 128 || *code >= 160 => format!("exit status {code}"),
            Ending::Signalled(6) => "aborted (signal 6: a stack overflow, or a panic while panicking)".into(),
            Ending::Signalled(9) => "killed (signal 9: out of memory, or stopped from outside)".into(),
            Ending::Signalled(11) => "crashed (signal 11: a segmentation fault)".into(),
            Ending::Signalled(25) => "stopped (signal 25: it wrote a file past its size limit)".into(),
            Ending::Exited(code) => format!("exit status {code} (from the sandbox: signal {} ended it)", code - 128),
            Ending::Signalled(s) => format!("ended by signal {s}"),
            Ending::TimedOut(limit) => {
                format!("stopped after its time limit of {} s (an endless loop?)", limit.as_secs())
            }
            Ending::PrintedTooMuch(limit) => format!("stopped after printing more than {} bytes", limit),
            Ending::TooMuchMemory(limit) => {
                format!("stopped when its processes held more than {} MiB of memory", limit >> 20)
            }
            Ending::NotStarted(why) => format!("could not be started: {why}"),
        }
    }
}

/// What a command printed and how it ended.
#[derive(Clone, Debug)]
pub struct Ran {
    /// Standard output and error together, at most [`Limits::output`] bytes of it.
    pub output: String,
    pub ending: Ending,
    pub elapsed: Duration,
}

impl Ran {
    pub fn success(&self) -> bool {
        self.ending.success()
    }
}

/// Runs `cmd` within `limits`.
pub fn run(mut cmd: Command, limits: Limits) -> Ran {
    let started = Instant::now();
    let not_started =
        |why: String| Ran { output: String::new(), ending: Ending::NotStarted(why), elapsed: Duration::ZERO };
    let (mut reader, writer) = match std::io::pipe() {
        Ok(pipe) => pipe,
        Err(e) => return not_started(format!("cannot make a pipe: {e}")),
    };
    let writer2 = match writer.try_clone() {
        Ok(w) => w,
        Err(e) => return not_started(format!("cannot duplicate a pipe: {e}")),
    };
    cmd.stdin(Stdio::null()).stdout(writer).stderr(writer2);
    #[cfg(unix)]
    {
        use std::os::unix::process::CommandExt;
        cmd.process_group(0);
    }
    let mut child = match cmd.spawn() {
        Ok(child) => child,
        Err(e) => return not_started(format!("{}: {e}", cmd.get_program().to_string_lossy())),
    };
    drop(cmd); // closes our copies of the pipe's writing end

    let cap = limits.output.unwrap_or(usize::MAX);
    let printed = Arc::new(AtomicUsize::new(0));
    let over = Arc::new(AtomicBool::new(false));
    let reading = {
        let (printed, over) = (Arc::clone(&printed), Arc::clone(&over));
        std::thread::spawn(move || {
            let mut kept = Vec::new();
            let mut buffer = [0u8; 1 << 16];
            loop {
                match reader.read(&mut buffer) {
                    Ok(0) | Err(_) => break,
                    Ok(n) => {
                        let total = printed.fetch_add(n, Ordering::Relaxed) + n;
                        let room = cap.saturating_sub(kept.len());
                        kept.extend_from_slice(&buffer[..n.min(room)]);
                        if total > cap {
                            over.store(true, Ordering::Relaxed);
                        }
                    }
                }
            }
            kept
        })
    };
    let mut last_poll = Instant::now();
    let ending = loop {
        match child.try_wait() {
            Ok(Some(status)) => break ended(status),
            Ok(None) => {}
            Err(e) => {
                stop(&mut child);
                break Ending::NotStarted(format!("cannot wait for it: {e}"));
            }
        }
        if over.load(Ordering::Relaxed) {
            stop(&mut child);
            break Ending::PrintedTooMuch(cap);
        }
        if let Some(wall) = limits.wall
            && started.elapsed() > wall
        {
            stop(&mut child);
            break Ending::TimedOut(wall);
        }
        if let Some(memory) = limits.memory
            && last_poll.elapsed() >= Duration::from_millis(50)
        {
            last_poll = Instant::now();
            if group_memory(child.id()) > memory {
                stop(&mut child);
                break Ending::TooMuchMemory(memory);
            }
        }
        std::thread::sleep(Duration::from_millis(if limits.memory.is_some() { 10 } else { 20 }));
    };
    // a grandchild that left the group could hold the pipe open: do not wait for it forever
    let output = join_within(reading, Duration::from_secs(5)).unwrap_or_default();
    Ran { output: String::from_utf8_lossy(&output).into_owned(), ending, elapsed: started.elapsed() }
}

/// The resident memory of process `root` and of every process descended from it, in bytes, as
/// `/proc` tells (0 where there is no `/proc`).
pub fn group_memory(root: u32) -> u64 {
    let Ok(entries) = std::fs::read_dir("/proc") else { return 0 };
    let mut parents: Vec<(u32, u32)> = Vec::new();
    for entry in entries.flatten() {
        let Some(pid) = entry.file_name().to_str().and_then(|n| n.parse::<u32>().ok()) else { continue };
        let Ok(stat) = std::fs::read_to_string(entry.path().join("stat")) else { continue };
        // `PID (COMM) STATE PPID ...`: COMM may hold spaces and parentheses, so after the last `)`
        let Some(ppid) = stat.rsplit_once(')').and_then(|(_, rest)| rest.split_whitespace().nth(1)?.parse().ok())
        else {
            continue;
        };
        parents.push((pid, ppid));
    }
    let mut group = vec![root];
    let mut k = 0;
    while k < group.len() {
        let parent = group[k];
        group.extend(parents.iter().filter(|(_, pp)| *pp == parent).map(|(p, _)| *p));
        k += 1;
    }
    let page = 4096u64;
    group
        .iter()
        .filter_map(|pid| std::fs::read_to_string(format!("/proc/{pid}/statm")).ok())
        .filter_map(|statm| statm.split_whitespace().nth(1)?.parse::<u64>().ok())
        .map(|pages| pages * page)
        .sum()
}

fn join_within(handle: std::thread::JoinHandle<Vec<u8>>, limit: Duration) -> Option<Vec<u8>> {
    let started = Instant::now();
    while !handle.is_finished() {
        if started.elapsed() > limit {
            return None;
        }
        std::thread::sleep(Duration::from_millis(10));
    }
    handle.join().ok()
}

fn ended(status: ExitStatus) -> Ending {
    if let Some(code) = status.code() {
        return Ending::Exited(code);
    }
    #[cfg(unix)]
    {
        use std::os::unix::process::ExitStatusExt;
        if let Some(signal) = status.signal() {
            return Ending::Signalled(signal);
        }
    }
    Ending::Exited(-1)
}

/// Stops `child` and the processes it started (the test binaries under cargo).
fn stop(child: &mut Child) {
    #[cfg(unix)]
    {
        let _ = Command::new("kill").args(["-KILL", "--", &format!("-{}", child.id())]).status();
    }
    let _ = child.kill();
    let _ = child.wait();
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sh(script: &str) -> Command {
        let mut cmd = Command::new("sh");
        cmd.args(["-c", script]);
        cmd
    }

    #[test]
    fn output_of_both_streams_in_order_and_the_exit_status() {
        let ran = run(sh("echo one; echo two >&2; echo three; exit 3"), Limits::default());
        assert_eq!(ran.output, "one\ntwo\nthree\n");
        assert_eq!(ran.ending, Ending::Exited(3));
    }

    #[test]
    fn an_endless_command_and_its_children_are_stopped_at_the_limit() {
        let limits = Limits { wall: Some(Duration::from_millis(300)), output: None, memory: None };
        let ran = run(sh("sleep 30 & sleep 30; echo never"), limits);
        assert_eq!(ran.ending, Ending::TimedOut(Duration::from_millis(300)));
        assert!(ran.elapsed < Duration::from_secs(10), "{:?}", ran.elapsed);
        assert!(!ran.output.contains("never"));
    }

    #[test]
    fn printing_past_the_limit_stops_the_command_and_keeps_the_limit() {
        let limits = Limits { wall: Some(Duration::from_secs(30)), output: Some(10_000), memory: None };
        let ran = run(sh("yes 0123456789"), limits);
        assert_eq!(ran.ending, Ending::PrintedTooMuch(10_000));
        assert_eq!(ran.output.len(), 10_000);
    }

    #[test]
    fn memory_held_by_the_group_together_stops_it() {
        // three shells holding 150 MB each in a variable: 450 MB together, over a limit of
        // 400 MiB that each alone is well under
        let limits = Limits { wall: Some(Duration::from_secs(60)), output: None, memory: Some(400 << 20) };
        let hog = "x=$(head -c 150000000 /dev/zero | tr '\\0' a); sleep 30";
        let ran = run(sh(&format!("({hog}) & ({hog}) & ({hog}) & wait; echo survived")), limits);
        assert_eq!(ran.ending, Ending::TooMuchMemory(400 << 20), "{}", ran.output);
        assert!(ran.elapsed < Duration::from_secs(30), "{:?}", ran.elapsed);
        // and a group under the limit runs to its end
        let ran = run(sh("x=$(head -c 50000000 /dev/zero | tr '\\0' a); echo fine"), limits);
        assert_eq!(ran.ending, Ending::Exited(0));
    }

    #[test]
    fn a_signal_and_a_missing_program_are_told_apart() {
        let ran = run(sh("kill -ABRT $$"), Limits::default());
        assert_eq!(ran.ending, Ending::Signalled(6));
        assert!(ran.ending.describe().contains("stack overflow"));
        let ran = run(Command::new("/nonexistent/program"), Limits::default());
        assert!(matches!(ran.ending, Ending::NotStarted(_)), "{:?}", ran.ending);
    }
}
