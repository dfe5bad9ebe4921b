//! The catalogue of planted mistakes (*mutants*) and alternative correct solutions
//! (*alternatives*), for proving that each step's checks judge a student's code the way a
//! careful grader would: every mutant must fail at least one check of its own step, and no check
//! of an earlier step; every alternative must pass every check of its step.
//!
//! The checks are the steps' own public tests, written as functions that take the
//! implementation under test as a parameter (`steps/NN-*/tests/checks/`); the step's test
//! files call them with the reference solution. Each module `stepNN` here includes the step's
//! checks by path, once, and lists them in one place: [`Implementation::checks`] gives every
//! check of the step on one implementation, named and tagged with its [`Level`]. The tests
//! (`tests/stepNN.rs`) hold the cases and call [`assert_reference_passes`], [`Tally::caught`],
//! [`assert_accepted`] and [`assert_not_blamed_on_steps_before`]. This crate holds code that
//! gives the solutions away (a mutant is a solution with one mistake): it is never part of a
//! student release.
//!
//! # Which checks run on a mutant
//!
//! A mutant or alternative is the reference solution with some of its *parts* (the functions a
//! student writes) replaced. Each step's reference also exists *traced*: its parts note in a
//! [`Calls`] that they were called. The step's checks run once on the traced reference
//! ([`Trace`]), which gives each check's verdict on the reference and the parts it called. A
//! check that called none of the parts an implementation changes is not run on it: the checks
//! are deterministic (seeded), so until the check first calls a changed part the run is the
//! reference's, and it never calls one, so its verdict is the reference's, a pass. Each such skip
//! is printed.
//!
//! The changed parts are found by comparing the implementation's function pointers with the
//! reference's ([`std::ptr::fn_addr_eq`]): equal pointers are the same code, and different
//! pointers to the same code only make a check run for nothing. So that a part an
//! implementation keeps has the reference's very pointer, each step's reference is a `static`
//! ([`Implementation::reference`]), and implementations are built from it.
//!
//! The cases of one test are judged side by side, on as many threads as the machine has, and
//! reported in their order.

/// A part of a step's traced reference: `traced!(CALLS, Part::X, REFERENCE.x, (a, b))` is the
/// closure `|a, b| { CALLS.note(Part::X as usize); (REFERENCE.x)(a, b) }`, the reference's
/// function after a note of its call.
macro_rules! traced {
    ($calls:expr, $part:expr, $reference:expr, ($($arg:ident),*)) => {
        |$($arg),*| {
            $calls.note($part as usize);
            ($reference)($($arg),*)
        }
    };
}

pub mod references;
pub mod step01;
pub mod step02;
pub mod step03;
pub mod step04;
pub mod step05;
pub mod step06;

use std::cell::Cell;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::sync::atomic::{AtomicU64, AtomicUsize, Ordering};
use std::sync::{Mutex, Once};

/// What a check looks at, for the catalogue's summary of which kind of test catches a mistake.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Level {
    /// The check calls the functions under test on inputs it chooses and judges what they
    /// return: a unit test. (A function that needs a `ThreadContext` is called from a kernel that
    /// stores its results; nothing is shaded.)
    Function,
    /// The check renders a scene with a kernel built on the functions under test (camera rays,
    /// shading, filtering, paths) and judges the image or the render's counters.
    Image,
    /// The check renders a scene with the kernel under test and compares the picture, block by
    /// block, with a reference image the step ships (`steps/NN-name/references/`, rendered by
    /// the reference solution): `trax_testkit::image_check`.
    Reference,
}

/// A named check of one implementation, tagged with its [`Level`]: `function("name", move ||
/// checks::foo(&s))`.
pub struct Check<'a> {
    pub name: &'static str,
    pub level: Level,
    run: Box<dyn FnOnce() + 'a>,
}

impl Check<'_> {
    /// Runs the check and says how it ended.
    pub fn verdict(self) -> Verdict {
        verdict(self.run)
    }
}

/// A check that calls the functions under test ([`Level::Function`]).
pub fn function<'a>(name: &'static str, run: impl FnOnce() + 'a) -> Check<'a> {
    Check { name, level: Level::Function, run: Box::new(run) }
}

/// A check that renders an image with them ([`Level::Image`]).
pub fn image<'a>(name: &'static str, run: impl FnOnce() + 'a) -> Check<'a> {
    Check { name, level: Level::Image, run: Box::new(run) }
}

/// A check that compares their render with a shipped reference image ([`Level::Reference`]).
pub fn reference<'a>(name: &'static str, run: impl FnOnce() + 'a) -> Check<'a> {
    Check { name, level: Level::Reference, run: Box::new(run) }
}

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

// ---- Parts and traces --------------------------------------------------------------------------

/// A set of parts of a step's implementation, a bit each: bit `k` is the part whose `Part` enum
/// value (in the step's module) is `k`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct PartSet(u64);

impl PartSet {
    /// No part.
    pub const EMPTY: PartSet = PartSet(0);

    /// This set and the part of index `part`.
    pub const fn with(self, part: usize) -> PartSet {
        PartSet(self.0 | 1 << part)
    }

    /// This set and the part of index `part` if `changed`.
    pub const fn with_if(self, changed: bool, part: usize) -> PartSet {
        if changed { self.with(part) } else { self }
    }

    pub fn is_empty(self) -> bool {
        self.0 == 0
    }

    /// Whether the two sets share a part.
    pub fn meets(self, other: PartSet) -> bool {
        self.0 & other.0 != 0
    }
}

/// The parts of a traced reference that were called, since [`Trace::record`] last looked: each
/// part of the traced reference calls [`Calls::note`] before it runs the reference's code. One
/// static `Calls` a step; only that step's [`Trace::record`] reads it, once (in a `OnceLock`), so
/// no two traces share it at the same time.
pub struct Calls(AtomicU64);

impl Calls {
    pub const fn new() -> Calls {
        Calls(AtomicU64::new(0))
    }

    /// Records a call of the part of index `part` (from any thread: renders shade in parallel).
    pub fn note(&self, part: usize) {
        self.0.fetch_or(1 << part, Ordering::Relaxed);
    }

    /// The parts called since the last take; starts afresh.
    fn take(&self) -> PartSet {
        PartSet(self.0.swap(0, Ordering::Relaxed))
    }
}

impl Default for Calls {
    fn default() -> Calls {
        Calls::new()
    }
}

/// One check's run on the traced reference.
#[derive(Debug)]
struct Traced {
    name: &'static str,
    verdict: Verdict,
    called: PartSet,
}

/// Every check of a step run once, one after the other, on the step's traced reference: each
/// one's verdict and the parts it called.
#[derive(Debug)]
pub struct Trace {
    checks: Vec<Traced>,
}

impl Trace {
    /// Runs `checks`, the step's checks on its traced reference (whose parts note their calls in
    /// `calls`), one at a time.
    pub fn record(calls: &Calls, checks: Vec<Check<'_>>) -> Trace {
        calls.take();
        let checks = checks
            .into_iter()
            .map(|check| {
                let name = check.name;
                let verdict = check.verdict();
                Traced { name, verdict, called: calls.take() }
            })
            .collect();
        Trace { checks }
    }
}

/// An implementation of one step's exercise: the functions its checks take, as values, so that a
/// mutant or an alternative is the reference with some of them replaced.
pub trait Implementation: Copy + Send + Sync + 'static {
    /// The step, as messages name it: "step 05".
    const STEP: &'static str;

    /// The reference solution. The step's module holds it in a `static`, so that it has one
    /// value: an implementation built from it (`Parts { radiance: m, ..REFERENCE }`) has the
    /// same pointers in the fields it keeps. (A `const` holding a closure may give each crate its
    /// own copy of the closure's code, at another address.)
    fn reference() -> Self;

    /// Every check of the step on this implementation, in the step's order.
    fn checks(self) -> Vec<Check<'static>>;

    /// The parts in which this implementation differs from [`Implementation::reference`] (every
    /// part that might: see the crate's documentation).
    fn changed(&self) -> PartSet;

    /// The step's checks on its traced reference, run once (the first call runs them).
    fn trace() -> &'static Trace;
}

/// The checks of `imp` that may give another verdict than the reference's, those that called a
/// part `imp` changes; and the names of the others, which are not run.
fn affected<I: Implementation>(imp: I) -> (Vec<Check<'static>>, Vec<&'static str>) {
    let (trace, changed) = (I::trace(), imp.changed());
    let checks = imp.checks();
    assert_eq!(
        checks.iter().map(|c| c.name).collect::<Vec<_>>(),
        trace.checks.iter().map(|t| t.name).collect::<Vec<_>>(),
        "{}: the checks of an implementation are not those of the traced reference",
        I::STEP
    );
    let mut skipped = Vec::new();
    let run = checks
        .into_iter()
        .zip(&trace.checks)
        .filter_map(|(check, traced)| {
            if traced.called.meets(changed) {
                Some(check)
            } else {
                skipped.push(check.name);
                None
            }
        })
        .collect();
    (run, skipped)
}

/// Prints the checks not run on `who` (`mutant `x``, `alternative `y``), if any.
fn print_skipped(who: &str, skipped: &[&str]) {
    if !skipped.is_empty() {
        let list = skipped.iter().map(|s| format!("`{s}`")).collect::<Vec<_>>().join(", ");
        println!(
            "{who}: skips {} checks that call none of the functions it changes (their verdict is the \
             reference's): {list}",
            skipped.len()
        );
    }
}

// ---- Assertions --------------------------------------------------------------------------------

/// Asserts that the reference solution of `I`'s step, traced, passes every check of the step;
/// prints a line for each, as for an alternative called `name`.
pub fn assert_reference_passes<I: Implementation>(name: &str) {
    assert!(
        I::reference().changed().is_empty(),
        "{}: the reference differs from itself in {:?}: implementations built from it would run checks for nothing",
        I::STEP,
        I::reference().changed()
    );
    for traced in &I::trace().checks {
        if let Verdict::Failed(message) = &traced.verdict {
            panic!("correct alternative `{name}` fails `{}`: {message}", traced.name);
        }
        println!("alternative `{name}`: passes `{}`", traced.name);
    }
}

/// Runs `judge` on every one of `cases`, on as many threads as the machine has (each check runs
/// whole on one thread, its verdict as before), and gives the outcomes in the order of `cases`.
fn in_parallel<C: Sync, T: Send>(cases: &[C], judge: impl Fn(&C) -> T + Sync) -> Vec<T> {
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get()).clamp(1, cases.len().max(1));
    let next = AtomicUsize::new(0);
    let outcomes: Vec<Mutex<Option<T>>> = cases.iter().map(|_| Mutex::new(None)).collect();
    std::thread::scope(|scope| {
        for _ in 0..threads {
            scope.spawn(|| {
                loop {
                    let k = next.fetch_add(1, Ordering::Relaxed);
                    let Some(case) = cases.get(k) else { break };
                    let outcome = judge(case);
                    *outcomes[k].lock().expect("no judge panicked") = Some(outcome);
                }
            });
        }
    });
    outcomes.into_iter().map(|o| o.into_inner().expect("no judge panicked").expect("every case judged")).collect()
}

/// A check's name, level and verdict.
type Judged = (&'static str, Level, Verdict);

/// The verdicts of the checks of `imp` that call a part it changes, and the names of the others,
/// which are not run.
fn judge<I: Implementation>(imp: I) -> (Vec<Judged>, Vec<&'static str>) {
    let (checks, skipped) = affected(imp);
    (checks.into_iter().map(|c| (c.name, c.level, c.verdict())).collect(), skipped)
}

/// [`judge`] for a mutant, which needs one failure: the public checks (function and image
/// level) first, and the reference-image checks only if none of them failed (or if `meant`
/// names them), since the table asks which mutants only a reference image catches. Gives the
/// verdicts, the checks skipped (they call no changed part) and the reference checks not run.
fn judge_mutant<I: Implementation>(imp: I, meant: &[&str]) -> (Vec<Judged>, Vec<&'static str>, Vec<&'static str>) {
    let (checks, skipped) = affected(imp);
    let mut not_needed = Vec::new();
    let (public, references): (Vec<_>, Vec<_>) = checks.into_iter().partition(|c| c.level != Level::Reference);
    let mut verdicts: Vec<Judged> = public.into_iter().map(|c| (c.name, c.level, c.verdict())).collect();
    let caught = verdicts.iter().any(|(_, _, v)| v.failed());
    for check in references {
        if caught && !meant.contains(&check.name) {
            not_needed.push(check.name);
        } else {
            verdicts.push((check.name, check.level, check.verdict()));
        }
    }
    (verdicts, skipped, not_needed)
}

/// Asserts that every check of its step passes on the alternative `alternative`, running those
/// that call a part it changes; prints a line for each check run and one for those skipped.
pub fn assert_accepted<I: Implementation>(alternative: &str, imp: I) {
    assert_all_accepted(&[(alternative, imp)]);
}

/// [`assert_accepted`] for each of `cases` (name, implementation), judged side by side; the
/// lines are printed in the order of `cases`.
pub fn assert_all_accepted<I: Implementation>(cases: &[(&str, I)]) {
    let outcomes = in_parallel(cases, |&(_, imp)| judge(imp));
    for (&(alternative, _), (verdicts, skipped)) in cases.iter().zip(outcomes) {
        assert!(!verdicts.is_empty(), "alternative `{alternative}` changes nothing any check of {} calls", I::STEP);
        for (name, _, verdict) in verdicts {
            if let Verdict::Failed(message) = verdict {
                panic!("correct alternative `{alternative}` fails `{name}`: {message}");
            }
            println!("alternative `{alternative}`: passes `{name}`");
        }
        print_skipped(&format!("alternative `{alternative}`"), &skipped);
    }
}

/// A check that failed on a mutant: its name, its level and the first line of its message.
#[derive(Clone, Debug)]
pub struct Catch {
    pub check: &'static str,
    pub level: Level,
    pub message: String,
}

/// Asserts that at least one of `checks` fails on the mutant `mutant`; prints which did, and the
/// first line of each failure's message, so the catalogue's output reads as a report.
pub fn assert_caught(mutant: &str, checks: Vec<Check<'_>>) -> Vec<Catch> {
    let verdicts = checks.into_iter().map(|c| (c.name, c.level, c.verdict())).collect();
    assert_failed(mutant, verdicts)
}

/// Asserts that at least one of `verdicts` (a check's name, level and verdict on `mutant`) is a
/// failure; prints each failure's first line.
fn assert_failed(mutant: &str, verdicts: Vec<Judged>) -> Vec<Catch> {
    let mut caught = Vec::new();
    for (name, level, verdict) in verdicts {
        if let Verdict::Failed(message) = verdict {
            let first = message.lines().next().unwrap_or_default().to_string();
            caught.push(Catch { check: name, level, message: first });
        }
    }
    assert!(!caught.is_empty(), "mutant `{mutant}` passed every check it was given: no test catches it");
    for c in &caught {
        println!("mutant `{mutant}`: caught by `{}`: {}", c.check, c.message);
    }
    caught
}

/// Asserts that none of `checks` (an earlier step's) fails on `mutant`: a mistake in one step
/// must not be blamed on another.
pub fn assert_not_blamed_on(step: &str, mutant: &str, checks: Vec<Check<'_>>) {
    for check in checks {
        let name = check.name;
        if let Verdict::Failed(message) = check.verdict() {
            panic!("mutant `{mutant}` fails `{name}` of {step}, an earlier step: {message}");
        }
    }
}

/// Asserts that no check of steps 01 to `step - 1` fails on `mutants` (a group of step `step`'s).
///
/// Those checks take only their own step's functions, and a mutant of a later step replaces
/// only later functions, so they run on their step's reference, the same for every mutant of
/// the group: once gives every mutant's verdict (the checks are deterministic). It holds by
/// construction, and is asserted so that it stays so: it fails only if an earlier step's
/// reference fails its own checks in this build.
pub fn assert_not_blamed_on_steps_before(step: u32, mutants: &str) {
    fn earlier<I: Implementation>(mutants: &str) {
        assert_not_blamed_on(I::STEP, mutants, I::reference().checks());
    }
    let steps: [fn(&str); 5] = [
        earlier::<step01::PixelSampling>,
        earlier::<step02::Filtering>,
        earlier::<step03::Step03>,
        earlier::<step04::Step04>,
        earlier::<step05::Parts>,
    ];
    for run in steps.iter().take(step.saturating_sub(1) as usize) {
        run(mutants);
    }
}

// ---- The summary -------------------------------------------------------------------------------

/// The mutants of one step and the levels of the checks that caught each, for the table the
/// step's mutant test prints at its end.
#[derive(Debug)]
pub struct Tally {
    step: &'static str,
    /// Each mutant, and whether a function-level check caught it, an image-level one, and a
    /// comparison with a reference image.
    rows: Vec<Row>,
}

/// A mutant of a [`Tally`]: its name, and whether a function-level check caught it, an
/// image-level one, a reference-image one.
type Row = (String, bool, bool, bool);

/// How many mutants of a step each kind of check catches ([`Tally::counts`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Counts {
    pub mutants: usize,
    /// Caught by a function-level check.
    pub function: usize,
    /// Caught by an image-level check and no function-level one.
    pub image_only: usize,
    /// Caught by the public tests of the function and image levels (the reference comparisons
    /// are not run on these).
    pub public: usize,
    /// Caught only by a comparison with a reference image.
    pub reference_only: usize,
}

impl Tally {
    pub fn new(step: &'static str) -> Tally {
        Tally { step, rows: Vec::new() }
    }

    /// Asserts that each of `cases` (name, implementation) fails at least one check of its
    /// step, running the checks that call a part it changes (the reference-image checks only
    /// for a mutant the public checks miss), the cases side by side; prints, in
    /// the order of `cases`, which checks catch each, and keeps them for the table.
    pub fn caught<I: Implementation>(&mut self, cases: &[(&str, I)]) {
        let meant: Vec<_> = cases.iter().map(|&(name, imp)| (name, imp, &[][..])).collect();
        self.caught_meant(&meant);
    }

    /// [`Tally::caught`], and each mutant fails each of its list of checks too: the checks
    /// written to catch that mistake.
    pub fn caught_meant<I: Implementation>(&mut self, cases: &[(&str, I, &[&str])]) {
        let outcomes = in_parallel(cases, |&(_, imp, meant)| judge_mutant(imp, meant));
        for (&(mutant, _, meant), (verdicts, skipped, not_needed)) in cases.iter().zip(outcomes) {
            let caught = assert_failed(mutant, verdicts);
            print_skipped(&format!("mutant `{mutant}`"), &skipped);
            if !not_needed.is_empty() {
                println!(
                    "mutant `{mutant}`: caught by the public checks, so its reference-image checks are not run: {}",
                    not_needed.iter().map(|s| format!("`{s}`")).collect::<Vec<_>>().join(", ")
                );
            }
            for check in meant {
                assert!(
                    caught.iter().any(|c| c.check == *check),
                    "mutant `{mutant}` passes `{check}`, a check meant to catch it{}",
                    if skipped.contains(check) { " (it calls none of the functions the mutant changes)" } else { "" }
                );
            }
            self.record(mutant, &caught);
        }
    }

    /// Asserts that `mutant` fails at least one of `checks`, a list of its own (a mutant of
    /// provided code, judged by the one check it exists for), and keeps it for the table.
    pub fn caught_by(&mut self, mutant: &str, checks: Vec<Check<'_>>) {
        let caught = assert_caught(mutant, checks);
        self.record(mutant, &caught);
    }

    fn record(&mut self, mutant: &str, caught: &[Catch]) {
        let by = |level| caught.iter().any(|c| c.level == level);
        self.rows.push((mutant.to_string(), by(Level::Function), by(Level::Image), by(Level::Reference)));
    }

    /// How many mutants each kind of check catches.
    pub fn counts(&self) -> Counts {
        let count = |f: &dyn Fn(&Row) -> bool| self.rows.iter().filter(|r| f(r)).count();
        Counts {
            mutants: self.rows.len(),
            function: count(&|r| r.1),
            image_only: count(&|r| !r.1 && r.2),
            public: count(&|r| r.1 || r.2),
            reference_only: count(&|r| !r.1 && !r.2 && r.3),
        }
    }

    /// Prints the table: how many mutants the public tests catch (by a function-level check,
    /// some by those alone; by image-level checks only) and how many only a reference image
    /// catches, and which mutants the function-level checks miss.
    pub fn print(&self) {
        let c = self.counts();
        let function_only = self.rows.iter().filter(|r| r.1 && !r.2 && !r.3).count();
        println!("{}: {} mutants, by the level of the checks that catch them", self.step, c.mutants);
        let row = |label: &str, count: usize| println!("  {label:<52}{count:>4}");
        row("caught by the public tests (function or image level)", c.public);
        row("  by a function-level check", c.function);
        row("    by function-level checks only", function_only);
        row("  by image-level checks only", c.image_only);
        row("caught only by a reference image", c.reference_only);
        for (name, function, image, _) in &self.rows {
            if !function && *image {
                println!("    only image-level checks catch `{name}`");
            } else if !function && !image {
                println!("    only a reference image catches `{name}`");
            }
        }
    }
}
