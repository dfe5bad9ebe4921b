//! The catalogue of planted mistakes (*mutants*) and alternative correct solutions
//! (*alternatives*), for proving that each step's checks judge a student's code the way a
//! careful grader would: every mutant must fail at least one check of its own step, and no check
//! of an earlier step; every alternative must pass every check of its step.
//!
//! The checks are the steps' own public tests, written as functions that take the
//! implementation under test as a parameter (`steps/NN-*/tests/checks/`); the step's test
//! files call them with the reference solution, and this crate's tests (`tests/stepNN.rs`)
//! include the same modules by path and call them with the implementations here. One build runs
//! every mutant. This crate holds code that gives the solutions away (a mutant is a solution
//! with one mistake): it is never part of a student release.

pub mod step03;
pub mod step04;
pub mod step05;
pub mod step06;

use std::cell::Cell;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::sync::Once;

/// A named check to run on one implementation: `check("name", || checks::foo(&mutant))`.
pub type Check<'a> = (&'a str, Box<dyn FnOnce() + 'a>);

thread_local! {
    /// Raised while [`verdict`] runs a check on this thread: its panic is the verdict, not news.
    static JUDGING: Cell<bool> = const { Cell::new(false) };
}

/// Installs, once, a panic hook that stays quiet for the checks [`verdict`] runs (their
/// messages go into the verdict) and reports every other panic as the default hook does.
fn quiet_judged_panics() {
    static INSTALL: Once = Once::new();
    INSTALL.call_once(|| {
        let default = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            if !JUDGING.with(Cell::get) {
                default(info);
            }
        }));
    });
}

/// What a check did with an implementation.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Verdict {
    Passed,
    /// The check failed, with its message.
    Failed(String),
}

impl Verdict {
    pub fn failed(&self) -> bool {
        matches!(self, Verdict::Failed(_))
    }
}

/// Runs `check`, which panics on failure as a test does, and says how it ended.
pub fn verdict(check: impl FnOnce()) -> Verdict {
    quiet_judged_panics();
    let was = JUDGING.with(|j| j.replace(true));
    let outcome = catch_unwind(AssertUnwindSafe(check));
    JUDGING.with(|j| j.set(was));
    match outcome {
        Ok(()) => Verdict::Passed,
        Err(payload) => Verdict::Failed(
            payload
                .downcast_ref::<String>()
                .cloned()
                .or_else(|| payload.downcast_ref::<&str>().map(|s| s.to_string()))
                .unwrap_or_else(|| "(a panic without a message)".into()),
        ),
    }
}

/// Asserts that at least one of `checks` (name, check) fails on the mutant `mutant`; prints
/// which did, and the first failure's message, so the catalogue's output reads as a report.
pub fn assert_caught(mutant: &str, checks: Vec<Check<'_>>) {
    let mut caught = Vec::new();
    for (name, check) in checks {
        if let Verdict::Failed(message) = verdict(check) {
            let first = message.lines().next().unwrap_or_default().to_string();
            caught.push((name, first));
        }
    }
    assert!(!caught.is_empty(), "mutant `{mutant}` passed every check it was given: no test catches it");
    for (name, message) in &caught {
        println!("mutant `{mutant}`: caught by `{name}`: {message}");
    }
}

/// Asserts that every one of `checks` passes on the alternative `alternative`.
pub fn assert_accepted(alternative: &str, checks: Vec<Check<'_>>) {
    for (name, check) in checks {
        if let Verdict::Failed(message) = verdict(check) {
            panic!("correct alternative `{alternative}` fails `{name}`: {message}");
        }
        println!("alternative `{alternative}`: passes `{name}`");
    }
}

/// Asserts that none of `checks` (an earlier step's) fails on `mutant`: a mistake in one step
/// must not be blamed on another.
pub fn assert_not_blamed_on(step: &str, mutant: &str, checks: Vec<Check<'_>>) {
    for (name, check) in checks {
        if let Verdict::Failed(message) = verdict(check) {
            panic!("mutant `{mutant}` fails `{name}` of {step}, an earlier step: {message}");
        }
    }
}

/// A boxed check, for the lists above: `check("name", || checks::foo(&mutant))`.
pub fn check<'a>(name: &'a str, f: impl FnOnce() + 'a) -> Check<'a> {
    (name, Box::new(f))
}
