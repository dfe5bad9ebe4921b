//! What a render writes: `PREFIX.png` (tone mapped), `PREFIX.exr` (linear), the saved sum
//! `PREFIX.accum` (written by the passes) and, with `--json`, the statistics with the settings
//! that produced them. Every file is written whole or not at all.

use std::path::{Path, PathBuf};

use glam::Vec3;
use serde::Serialize;
use step06_pure_path_tracing::tonemap::{ToneMap, ToneMapKind};
use trax_sim::layout::{Hardware, Settings};
use trax_sim::output;
use trax_sim::prelude::*;
use trax_sim::timing::config::MachineConfig;
use trax_sim::timing::report::TimingReport;

use super::{Ending, RenderArgs, Rendered};
use crate::accumulate::Accumulation;
use crate::error::{Error, Result};

/// The files of a render.
pub(super) struct Files {
    pub png: PathBuf,
    pub exr: PathBuf,
    /// The saved sum, for `--resume`.
    pub state: PathBuf,
    pub json: Option<PathBuf>,
}

impl Files {
    pub fn of(args: &RenderArgs) -> Files {
        let prefix = &args.output_prefix;
        Files {
            png: with_extension(prefix, "png"),
            exr: with_extension(prefix, "exr"),
            state: with_extension(prefix, "accum"),
            json: args.json.clone(),
        }
    }
}

/// `prefix` with `.ext` appended (`out` gives `out.png`; dots in the prefix stay).
fn with_extension(prefix: &Path, ext: &str) -> PathBuf {
    let mut s = prefix.as_os_str().to_owned();
    s.push(".");
    s.push(ext);
    PathBuf::from(s)
}

/// Creates the directory `file` goes in, if it is missing.
pub(super) fn prepare_directory(file: &Path) -> Result<()> {
    let Some(dir) = file.parent().filter(|d| !d.as_os_str().is_empty()) else {
        return Ok(());
    };
    // The nearest existing ancestor must be a directory.
    if let Some(existing) = dir.ancestors().find(|a| a.exists())
        && !existing.is_dir()
    {
        return Err(Error::failed(format!(
            "cannot write {}: {} is not a directory",
            file.display(),
            existing.display()
        )));
    }
    std::fs::create_dir_all(dir).map_err(|e| Error::cannot_create(dir, e))
}

/// Writes the image so far: the EXR holds the mean of each pixel's samples (for one pass, the
/// framebuffer itself, bit for bit: x · n / n is exact in f64), the PNG that tone mapped.
/// Returns the linear image and the operator with its numbers.
pub(super) fn write_images(
    args: &RenderArgs,
    files: &Files,
    acc: &Accumulation,
    kind: ToneMapKind,
) -> Result<(Vec<Vec3>, ToneMap)> {
    let image = acc.mean();
    let tonemap = args.tone.resolve(kind, &image);
    let display = tonemap.apply_image(&image);
    output::write_png_pixels(args.width, args.height, &display, &files.png)
        .map_err(|e| Error::cannot_write(&files.png, e))?;
    output::write_exr_pixels(args.width, args.height, &image, &files.exr)
        .map_err(|e| Error::cannot_write(&files.exr, e))?;
    Ok((image, tonemap))
}

/// What `--json` writes.
#[derive(Serialize)]
struct JsonReport<'a> {
    kernel: &'a str,
    scene: SceneSummary,
    settings: JsonSettings,
    seed: u64,
    samples: SampleSummary,
    tonemap: String,
    stats: &'a Stats,
    timing: Timing<'a>,
}

/// The settings of the render: the machine's, but for `num_samples`, the samples a pixel in
/// the image (what was rendered, in all runs) rather than the pass the machine was laid out
/// for; `heap_words` is the kernel's heap as laid out (for that pass).
#[derive(Serialize)]
struct JsonSettings {
    width: u32,
    height: u32,
    num_samples: u32,
    ray_depth: u32,
    epsilon: f32,
    far: f32,
    hardware: Hardware,
    background: [f32; 3],
    heap_words: u32,
}

impl JsonSettings {
    /// `laid_out`, the machine's settings, with the image's `image_samples` a pixel.
    fn of(laid_out: &Settings, image_samples: u32) -> JsonSettings {
        let Settings { width, height, num_samples: _, ray_depth, epsilon, far, hardware, background, heap_words } =
            *laid_out;
        JsonSettings {
            width,
            height,
            num_samples: image_samples,
            ray_depth,
            epsilon,
            far,
            hardware,
            background,
            heap_words,
        }
    }
}

#[derive(Serialize)]
struct SceneSummary {
    model: String,
    view_file: Option<String>,
    light_file: Option<String>,
    triangles: usize,
    materials: usize,
    degenerate_triangles_skipped: usize,
    bvh_nodes: u32,
    bvh_depth: usize,
    memory_words: u32,
}

/// Samples in the image, and how they were rendered; the statistics count this run's passes.
#[derive(Serialize)]
struct SampleSummary {
    /// Samples a pixel in the image (after a stop part way through a pass, some pixels have
    /// more: those of the blocks it finished).
    per_pixel: u32,
    /// `--num-samples` (or the length of `--sample-range`): what the render is to reach
    /// (`complete` says whether it has).
    requested: u32,
    /// `--sample-range`, as `A..B`, for a render of a range.
    #[serde(skip_serializing_if = "Option::is_none")]
    range: Option<String>,
    /// `--pass-samples` (a timed render: all samples in one pass).
    pass_samples: u32,
    passes: u32,
    passes_this_run: u32,
    complete: bool,
}

/// The host's time (not part of the deterministic result) and, for a timed render, the
/// machine simulated and every number of the report, as [`TimingReport`] serializes them.
#[derive(Serialize)]
struct Timing<'a> {
    seconds: f64,
    host_threads: usize,
    #[serde(skip_serializing_if = "Option::is_none")]
    machine: Option<SimulatedMachine<'a>>,
    #[serde(flatten)]
    report: Option<&'a TimingReport>,
}

#[derive(Serialize)]
struct SimulatedMachine<'a> {
    config: &'a MachineConfig,
    l1_on: bool,
    l2_on: bool,
}

/// Writes `--json`'s report of `r` to `path`.
pub(super) fn write_json(path: &Path, args: &RenderArgs, requested: u32, r: &Rendered) -> Result<()> {
    let (scene, machine) = (&r.scene, &r.machine);
    let report = JsonReport {
        kernel: r.kernel,
        scene: SceneSummary {
            model: scene.model_path.display().to_string(),
            view_file: scene.view_path.as_ref().map(|p| p.display().to_string()),
            light_file: scene.light_path.as_ref().map(|p| p.display().to_string()),
            triangles: scene.triangles.len(),
            materials: scene.materials.len() + 1,
            degenerate_triangles_skipped: scene.degenerate_triangles,
            bvh_nodes: machine.layout().num_nodes,
            bvh_depth: machine.bvh_depth(),
            memory_words: machine.layout().memory_words,
        },
        settings: JsonSettings::of(machine.settings(), r.samples),
        seed: args.seed,
        samples: SampleSummary {
            per_pixel: r.samples,
            requested,
            range: args.sample_range.map(|r| r.to_string()),
            pass_samples: r.pass_samples,
            passes: r.passes,
            passes_this_run: r.passes_this_run,
            complete: r.ending == Ending::Complete,
        },
        tonemap: format!("{:?}", r.tonemap),
        stats: &r.result.stats,
        timing: Timing {
            seconds: r.result.elapsed.as_secs_f64(),
            host_threads: r.result.host_threads,
            machine: r.timing.as_ref().map(|t| SimulatedMachine { config: &t.config, l1_on: t.l1_on, l2_on: t.l2_on }),
            report: r.timing.as_ref().map(|t| &t.report),
        },
    };
    let text = serde_json::to_string_pretty(&report).map_err(|e| Error::failed(e.to_string()))?;
    output::write_atomically(path, |out| {
        use std::io::Write;
        out.write_all(text.as_bytes())?;
        out.write_all(b"\n")
    })
    .map_err(|e| Error::cannot_write(path, e))
}
