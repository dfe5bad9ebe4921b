//! Running a render's passes: each an ordinary run of the kernel with its own seed and sample
//! count, added to the running sum, which is saved after every pass so that a stop loses
//! nothing finished. Ctrl-C stops after the current block of pixels; `--max-passes` after a
//! whole pass. A timed render is one pass through the timing model.

use std::io::IsTerminal;
use std::sync::atomic::AtomicBool;
use std::time::{Duration, Instant};

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use trax_sim::context::KernelFault;
use trax_sim::panics::Caught;
use trax_sim::prelude::*;
use trax_sim::runner::{self, PartialRun, Progress, RunError, run_blocks, run_timed};

use super::Ending;
use super::plan::Plan;
use crate::accumulate;
use crate::course::todo::{Site, TODO_PREFIX, build_workspace, describe_panic};
use crate::course::workspace::step_of;
use crate::error::{Error, Result};
use crate::kernels::Entry;

/// What the passes of this run did.
pub(super) struct Ran {
    /// This run's statistics and kernel output, all its passes together.
    pub result: RunResult,
    pub ending: Ending,
    /// Whole passes this run finished.
    pub passes_run: u32,
}

/// Runs the passes `plan.acc` still lacks, up to `plan.total_samples` (`--num-samples`, or the
/// length of `--sample-range`; or `--max-passes`, or `cancel`), adding each to `plan.acc` and
/// saving it when the render has more than one pass or renders a range.
pub(super) fn run(plan: &mut Plan, cancel: &AtomicBool) -> Result<Ran> {
    let args = plan.args;
    let acc = &mut plan.acc;
    let kernel = plan.kernel.as_ref();
    let machine = &mut plan.machine;
    let mut model = plan.timing.as_mut().map(|(_, model)| model);
    let state = &plan.files.state;
    let save = |acc: &accumulate::Accumulation| acc.save(state).map_err(|e| Error::cannot_write(state, e));

    let per_pass = acc.pass_samples;
    let target = plan.total_samples;
    let remaining_passes = target.saturating_sub(acc.samples).div_ceil(per_pass);
    let kernel_passes = kernel.passes().max(1) as u64;
    let pixels = args.width as u64 * args.height as u64;
    let total = remaining_passes as u64 * kernel_passes * pixels;
    if let Some(model) = &model {
        print!("{}", model.describe());
    }
    let bar = progress_bar();
    let started = Instant::now();
    let mut stats = Stats::default();
    let mut printed = String::new();
    let mut host_threads = 0;
    let mut ending = Ending::Complete;
    let mut passes_run = 0u32;
    while acc.samples < target {
        if args.max_passes.is_some_and(|m| passes_run >= m) {
            ending = Ending::Stopped;
            break;
        }
        // a pass stopped part way is finished first, with its own sample count
        let samples = if acc.has_partial() { acc.partial_samples } else { per_pass.min(target - acc.samples) };
        let selected: Option<Vec<bool>> = acc.has_partial().then(|| acc.partial_blocks.iter().map(|d| !d).collect());
        machine.set_pass_samples(samples);
        let machine = &*machine;
        let callback = progress_callback(&bar, args.quiet, passes_run as u64 * kernel_passes * pixels, total, started);
        // pass k of the whole sequence, whichever range renders it
        let seed = accumulate::pass_seed(args.seed, acc.first_pass + acc.passes);
        let options = RunOptions { seed, threads: args.threads };
        let ran = match model.as_deref_mut() {
            Some(model) => run_timed(machine, kernel, &options, model, Some(&callback), cancel).map(|result| {
                let done = vec![true; runner::blocks(args.width, args.height)];
                PartialRun { result, done }
            }),
            None => run_blocks(machine, kernel, &options, Some(&callback), cancel, selected.as_deref()),
        };
        let partial = match ran {
            Ok(partial) => partial,
            Err(RunError::Cancelled) if model.is_some() => {
                bar.finish_and_clear();
                return Err(Error::interrupted(format!(
                    "interrupted: a timed render ({}) is all or nothing, as its cycles would cover part of the image; nothing written",
                    args.timing_flag()
                )));
            }
            Err(RunError::Cancelled) => {
                ending = Ending::Stopped;
                break;
            }
            Err(RunError::Fault(KernelFault::Panic { pixel, caught })) => {
                bar.finish_and_clear();
                return Err(kernel_panic(&plan.entry, pixel, &caught));
            }
            Err(e) => {
                bar.finish_and_clear();
                return Err(e.into());
            }
        };
        stats.merge(&partial.result.stats);
        printed.push_str(&partial.result.output);
        host_threads = partial.result.host_threads;
        // a block this run should have shaded and did not: stopped by Ctrl-C
        let wanted = |b: usize| selected.as_deref().is_none_or(|w| w[b]);
        let stopped = partial.done.iter().enumerate().any(|(b, &d)| wanted(b) && !d);
        acc.add_blocks(&machine.framebuffer(), samples, &partial.done);
        if stopped {
            ending = Ending::Stopped;
        } else {
            passes_run += 1;
        }
        if remaining_passes > 1 || args.resume || acc.passes > 1 || stopped || args.sample_range.is_some() {
            save(acc)?;
        }
        if stopped {
            break;
        }
    }
    bar.finish_and_clear();
    let elapsed = started.elapsed();
    if !printed.is_empty() {
        print!("{printed}");
    }
    if acc.samples == 0 && !acc.has_partial() {
        return Err(Error::interrupted("interrupted before the first block of pixels finished: nothing written"));
    }
    if ending == Ending::Stopped && !state.exists() {
        save(acc)?;
    }
    Ok(Ran { result: RunResult { stats, output: printed, elapsed, host_threads }, ending, passes_run })
}

/// A progress bar, hidden until [`progress_callback`] shows it.
fn progress_bar() -> ProgressBar {
    let bar = ProgressBar::with_draw_target(None, ProgressDrawTarget::hidden());
    let style =
        ProgressStyle::with_template("{wide_bar:.cyan/blue} {percent:>3}%  elapsed {elapsed}  remaining {eta}  {msg}")
            .expect("valid template");
    bar.set_style(style);
    bar
}

/// Feeds the runner's progress into `bar`, showing it (on a terminal, unless `quiet`) once the
/// render has run for a second. `done_before` and `total` count pixel-passes over the whole
/// render, of which this run is a part (a render in passes runs the runner once a pass).
fn progress_callback(
    bar: &ProgressBar,
    quiet: bool,
    done_before: u64,
    total: u64,
    started: Instant,
) -> impl Fn(Progress) + Sync + '_ {
    let visible = !quiet && std::io::stderr().is_terminal();
    move |p: Progress| {
        if visible && started.elapsed() > Duration::from_secs(1) && bar.is_hidden() {
            bar.set_length(total);
            bar.set_draw_target(ProgressDrawTarget::stderr());
        }
        bar.set_position(done_before + p.pixels_done);
        let secs = p.elapsed.as_secs_f64().max(1e-9);
        bar.set_message(format!("{:.2} M rays/s", p.rays as f64 / secs / 1e6));
    }
}

/// A panic in the kernel, as one error: which step, which pixel, what it said and where (for a
/// `todo!()`, the function still to write). The render stops before anything is written.
fn kernel_panic(entry: &Entry, pixel: (u32, u32), caught: &Caught) -> Error {
    let what = describe_panic(&caught.message, caught.location.as_deref(), build_workspace());
    let (i, j) = pixel;
    if caught.message.starts_with(TODO_PREFIX) {
        // a todo!() of an earlier step than the kernel's (or under a diagnostic kernel)
        let earlier = caught
            .location
            .as_deref()
            .and_then(|l| Site::locate(l, build_workspace()))
            .and_then(|site| step_of(&site.file))
            .filter(|&n| Some(n) != entry.number);
        match earlier {
            Some(n) => Error::failed(format!("{} needs step {n:02} first: {what}; nothing written", entry.label())),
            None => Error::failed(format!("{} is not finished: {what}; nothing written", entry.label())),
        }
    } else {
        Error::failed(format!("{}: the kernel {what}, at pixel (i={i}, j={j}); nothing written", entry.label()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kernels;

    fn caught(message: &str, location: &str) -> Caught {
        Caught { message: message.to_string(), location: Some(location.to_string()) }
    }

    #[test]
    fn a_todo_names_the_step_and_the_function_still_to_write() {
        let entry = kernels::find("1").unwrap();
        // a line of the step's own source inside `pixel_offset`
        let file = "steps/01-pixel-sampling/src/lib.rs";
        let source = std::fs::read_to_string(build_workspace().join(file)).unwrap();
        let line = source.lines().position(|l| l.contains("pub fn pixel_offset")).unwrap() + 2;
        let e = kernel_panic(
            &entry,
            (0, 0),
            &caught("not yet implemented: step 01: map the sample", &format!("{file}:{line}:5")),
        );
        assert_eq!(e.exit_status(), crate::error::EXIT_FAILURE);
        assert_eq!(
            e.message,
            format!(
                "step 01 (pixel-sampling) is not finished: `pixel_offset` in {file}:{line} is still todo!() \
                 (step 01: map the sample); nothing written"
            )
        );
    }

    #[test]
    fn a_todo_of_an_earlier_step_says_that_step_comes_first() {
        let file = "steps/01-pixel-sampling/src/lib.rs";
        let source = std::fs::read_to_string(build_workspace().join(file)).unwrap();
        let line = source.lines().position(|l| l.contains("pub fn pixel_centre")).unwrap() + 2;
        let todo = caught("not yet implemented: step 01: x", &format!("{file}:{line}:5"));
        let e = kernel_panic(&kernels::find("4").unwrap(), (0, 0), &todo);
        assert_eq!(
            e.message,
            format!(
                "step 04 (hemisphere-sampling) needs step 01 first: `pixel_centre` in {file}:{line} is still todo!() \
                 (step 01: x); nothing written"
            )
        );
        let e = kernel_panic(&kernels::find("normals").unwrap(), (0, 0), &todo);
        assert!(e.message.starts_with("the 'normals' kernel needs step 01 first: `pixel_centre`"), "{}", e.message);
    }

    #[test]
    fn another_panic_names_the_step_the_pixel_and_the_message() {
        let entry = kernels::find("5").unwrap();
        let e = kernel_panic(&entry, (3, 7), &caught("index out of bounds", "trax-sim/src/nowhere.rs:12:3"));
        assert_eq!(
            e.message,
            "step 05 (kajiya-path-tracing): the kernel panicked at trax-sim/src/nowhere.rs:12: index out of bounds, \
             at pixel (i=3, j=7); nothing written"
        );
    }
}
