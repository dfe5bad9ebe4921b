//! `trax render`: load a scene, run a kernel over every pixel, write the image and the report.
//!
//! A render goes through four stages, one module each:
//!
//! - `args`: the flags (simtrax's names where simtrax has the flag) and the checks of their
//!   values;
//! - `plan`: the kernel, the scene laid out in memory, the timing model, the output paths and
//!   the sum to start from, all settled (and every file read) before the first pixel;
//! - `passes`: the passes, each added to the running sum and saved; Ctrl-C and
//!   `--max-passes`; with `--sample-range A..B`, the passes `A / P .. B / P` alone, their sums
//!   saved for [`crate::merge`] to combine with the other ranges;
//! - `outputs`: the PNG, the EXR and `--json`;
//!
//! and `summary` is the report printed after it ([`summary()`]). Every failure is a [`crate::Error`],
//! whose kind gives the exit status.

mod args;
mod mem_file;
mod outputs;
mod passes;
mod plan;
mod summary;

use std::path::PathBuf;
use std::sync::atomic::AtomicBool;

use glam::Vec3;
use step06_pure_path_tracing::tonemap::ToneMap;
use trax_sim::prelude::*;
use trax_sim::scene::Scene;
use trax_sim::timing::config::MachineConfig;
use trax_sim::timing::report::TimingReport;

pub use args::{
    DEFAULT_PASS_SAMPLES, FIRST_LOOK_SAMPLES, FIRST_LOOK_STEP, RenderArgs, SampleRange, parse_sample_range,
};
pub use mem_file::write_mem_file;
pub use plan::with_heap;
pub use summary::summary;

use crate::error::Result;

/// What the timing model says about a timed render.
pub struct Timed {
    /// The machine, as printed before the render ([`TimingModel::describe`]).
    ///
    /// [`TimingModel::describe`]: trax_sim::timing::model::TimingModel::describe
    pub machine: String,
    pub config: MachineConfig,
    pub l1_on: bool,
    pub l2_on: bool,
    pub report: TimingReport,
}

/// The result of a render, for callers that want more than the files.
pub struct Rendered {
    /// The machine as laid out: its settings' `num_samples` is the largest pass (see
    /// `samples` for the image's).
    pub machine: Machine,
    pub result: RunResult,
    pub scene: Scene,
    pub kernel: &'static str,
    /// The kernel's own report on its counters, if it keeps any.
    pub report: Option<String>,
    /// The linear image written to the EXR (bottom row first).
    pub image: Vec<Vec3>,
    /// The operator the PNG was tone mapped with.
    pub tonemap: ToneMap,
    /// Samples a pixel in the image, and the passes they took (all runs; this run's). After a
    /// stop part way through a pass, the pixels of its finished blocks have `samples_max`.
    pub samples: u32,
    pub samples_max: u32,
    /// The index of the first sample in the image (`--sample-range`'s A; else 0), and the
    /// range asked for.
    pub first_sample: u64,
    pub sample_range: Option<SampleRange>,
    /// Samples a pixel in a pass (`--pass-samples`; a timed render: all of them).
    pub pass_samples: u32,
    pub passes: u32,
    pub passes_this_run: u32,
    pub ending: Ending,
    /// The saved state (PREFIX.accum), if the render has one.
    pub state: Option<PathBuf>,
    pub png: PathBuf,
    pub exr: PathBuf,
    /// The timing model's report, for a timed render.
    pub timing: Option<Timed>,
}

/// How a render ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Ending {
    /// Every sample a pixel asked for is in the image.
    Complete,
    /// Stopped early (Ctrl-C, or --max-passes) after a finished pass; --resume continues.
    Stopped,
}

/// Renders and writes `PREFIX.png` and `PREFIX.exr` (and `--json`). Messages for the
/// user go to stderr; the returned error is the one line to print.
pub fn render(args: &RenderArgs) -> Result<Rendered> {
    render_with(args, &AtomicBool::new(false))
}

/// [`render`], stopping after the current block of pixels once `cancel` is raised (Ctrl-C):
/// the passes finished so far, and the finished blocks of the pass it stopped, are written out
/// and saved for `--resume`.
pub fn render_with(args: &RenderArgs, cancel: &AtomicBool) -> Result<Rendered> {
    let mut plan = plan::Plan::new(args)?;
    let ran = passes::run(&mut plan, cancel)?;
    let plan::Plan { entry, kernel, tonemap, scene, machine, timing, files, acc, total_samples, .. } = plan;
    let (image, tonemap) = outputs::write_images(args, &files, &acc, tonemap)?;
    let timing = timing.map(|(config, model)| Timed {
        machine: model.describe(),
        report: model.report(),
        config,
        l1_on: !args.l1_off,
        l2_on: !args.l2_off,
    });
    let rendered = Rendered {
        report: kernel.report(&ran.result.stats),
        machine,
        result: ran.result,
        scene,
        kernel: entry.name,
        image,
        tonemap,
        samples: acc.samples,
        samples_max: acc.max_samples(),
        first_sample: acc.sample_range().0,
        sample_range: args.sample_range,
        pass_samples: acc.pass_samples,
        passes: acc.passes,
        passes_this_run: ran.passes_run,
        ending: ran.ending,
        state: files.state.exists().then_some(files.state),
        png: files.png,
        exr: files.exr,
        timing,
    };
    if let Some(json) = &files.json {
        outputs::write_json(json, args, total_samples, &rendered)?;
    }
    Ok(rendered)
}
