//! Tests that need a program a Rust toolchain does not bring: mdbook (the slides), headless
//! Chromium (pages the course writes), the bubblewrap sandbox (`trax grade`).
//!
//! [`require`] decides what such a test does, the same way for every tool ([`decide`]):
//! - the tool is there: the test runs;
//! - it is not, and `CI` is set (`.ci/run` sets `CI=true`): the test fails, naming the tool and
//!   how `.ci/run` installs it, so that CI never passes by skipping;
//! - it is not, elsewhere: the test prints `SKIPPED: TEST: TOOL not found (...); set CI=true to
//!   make this a failure` on stderr and returns early, passing. The line goes to the process's
//!   stderr itself, past libtest's capture, so `cargo test` shows it.

use std::ffi::OsStr;
use std::io::Write;

/// What a test that needs a tool does.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Decision {
    /// The tool is there.
    Run,
    /// The tool is missing, outside CI: say so and pass.
    Skip,
    /// The tool is missing in CI: fail.
    Fail,
}

/// What a test does given whether its tool was `found` and whether it runs in CI.
pub fn decide(found: bool, ci: bool) -> Decision {
    match (found, ci) {
        (true, _) => Decision::Run,
        (false, false) => Decision::Skip,
        (false, true) => Decision::Fail,
    }
}

/// Whether a value of the `CI` variable means CI: set to anything but nothing, `0` or `false`
/// (`.ci/run` sets `CI=true`; insta reads the same variable).
pub fn is_ci(value: Option<&OsStr>) -> bool {
    value.is_some_and(|v| !(v.is_empty() || v == "0" || v.eq_ignore_ascii_case("false")))
}

/// Whether this process runs in CI ([`is_ci`] of `$CI`).
pub fn in_ci() -> bool {
    is_ci(std::env::var_os("CI").as_deref())
}

/// A tool a test needs, for the messages: `name` says what it is (`"mdbook 0.5"`), `install`
/// how to get it, as `.ci/run` does.
#[derive(Clone, Copy, Debug)]
pub struct Tool<'a> {
    pub name: &'a str,
    pub install: &'a str,
}

/// mdbook, which builds the lecture's slides (`tests/slides.rs`).
pub const MDBOOK: Tool = Tool {
    name: "mdbook 0.5",
    install: "`cargo install mdbook --locked --version 0.5.4 --no-default-features --features search`, as .ci/run \
              does (into ~/.cargo/bin; `--root DIR` puts it in DIR/bin), then put it on the PATH or name it with \
              TRAX_MDBOOK=PATH",
};

/// Headless Chromium, which opens the pages the course writes (`tests/browser/`).
pub const CHROMIUM: Tool = Tool {
    name: "headless Chromium",
    install: "`apt-get install -y chromium` (Debian), as .ci/run does, or name one with TRAX_CHROMIUM=PATH",
};

/// The bubblewrap sandbox `trax grade` runs a student's code in, and refuses to grade without.
pub const SANDBOX: Tool = Tool {
    name: "the bubblewrap sandbox (bwrap, setpriv, prlimit)",
    install: "`apt-get install -y bubblewrap util-linux` (Debian), as .ci/run does",
};

/// util-linux's `prlimit`, which sets a test's limits, sandboxed or not.
pub const PRLIMIT: Tool =
    Tool { name: "prlimit (util-linux)", install: "`apt-get install -y util-linux` (Debian), as .ci/run does" };

/// `found` (the tool, or why it was not found) as the calling test may use it: `Some` when the
/// tool is there; `None`, after the `SKIPPED` line, when it is not and this is not CI; a panic
/// naming the tool and how to install it when it is not and this is CI. The test is named after
/// its thread (libtest names it so).
#[track_caller]
pub fn require<T>(tool: Tool, found: Result<T, String>) -> Option<T> {
    require_in(tool, found, in_ci(), &mut std::io::stderr())
}

/// [`require`], in CI or not as `ci` says, the `SKIPPED` line written to `out`.
#[track_caller]
pub fn require_in<T>(tool: Tool, found: Result<T, String>, ci: bool, out: &mut dyn Write) -> Option<T> {
    let why = match found {
        Ok(tool) => return Some(tool),
        Err(why) => why,
    };
    let thread = std::thread::current();
    let test = thread.name().filter(|n| *n != "main").unwrap_or("a test");
    match decide(false, ci) {
        Decision::Run => unreachable!(),
        Decision::Skip => {
            let _ = writeln!(
                out,
                "SKIPPED: {test}: {} not found ({why}; install: {}); set CI=true to make this a failure",
                tool.name, tool.install
            );
            None
        }
        Decision::Fail => panic!(
            "\n\n*** {test} needs {}, which was not found: {why} ***\nCI is set, so a missing tool is a failure. \
             Install it: {}\n",
            tool.name, tool.install
        ),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_test_runs_with_its_tool_skips_without_it_and_fails_without_it_in_ci() {
        assert_eq!(decide(true, false), Decision::Run);
        assert_eq!(decide(true, true), Decision::Run);
        assert_eq!(decide(false, false), Decision::Skip);
        assert_eq!(decide(false, true), Decision::Fail);
    }

    #[test]
    fn ci_is_any_value_of_ci_but_nothing_zero_or_false() {
        for (value, ci) in
            [(None, false), (Some(""), false), (Some("0"), false), (Some("false"), false), (Some("FALSE"), false)]
                .into_iter()
                .chain([(Some("true"), true), (Some("1"), true), (Some("yes"), true)])
        {
            assert_eq!(is_ci(value.map(OsStr::new)), ci, "CI={value:?}");
        }
    }

    const TOOL: Tool = Tool { name: "a tool", install: "from nowhere" };

    #[test]
    fn a_found_tool_is_handed_back_whatever_ci_says() {
        for ci in [false, true] {
            let mut said = Vec::new();
            assert_eq!(require_in(TOOL, Ok::<_, String>(7), ci, &mut said), Some(7));
            assert!(said.is_empty(), "{}", String::from_utf8_lossy(&said));
        }
    }

    #[test]
    fn a_missing_tool_is_skipped_outside_ci_with_a_line_saying_so() {
        let mut said = Vec::new();
        assert_eq!(require_in(TOOL, Err::<u32, _>("not on the PATH".into()), false, &mut said), None);
        assert_eq!(
            String::from_utf8(said).unwrap(),
            "SKIPPED: needs::tests::a_missing_tool_is_skipped_outside_ci_with_a_line_saying_so: a tool not found (not \
             on the PATH; install: from nowhere); set CI=true to make this a failure\n"
        );
    }

    #[test]
    #[should_panic(expected = "needs a tool, which was not found: not on the PATH")]
    fn a_missing_tool_fails_in_ci() {
        require_in(TOOL, Err::<u32, _>("not on the PATH".into()), true, &mut Vec::new());
    }
}
