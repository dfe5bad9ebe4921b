//! `trax render`: load a scene, run a kernel over every pixel, write the image and the report.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;
use std::time::{Duration, Instant};

use clap::Args;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use serde::Serialize;
use step06_pure_path_tracing::tonemap::ToneMap;
use trax_sim::layout::{Hardware, LayoutError, Settings, header};
use trax_sim::output;
use trax_sim::prelude::*;
use trax_sim::runner::{Progress, RunError, run_blocks, run_timed};
use trax_sim::scene::Scene;
use trax_sim::timing::config::MachineConfig;
use trax_sim::timing::model::TimingModel;
use trax_sim::timing::report::TimingReport;

use crate::accumulate::{self, Accumulation};
use crate::kernels;
use crate::tonemap_cmd::{ToneMapFlags, describe};

/// Flags of `trax render` (simtrax's names where simtrax has the flag).
#[derive(Args, Debug, Clone)]
pub struct RenderArgs {
    /// OBJ model to render [default: the Cornell box in scenes/cornell/]
    #[arg(long, value_name = "FILE")]
    pub model: Option<PathBuf>,
    /// TRaX view file (15 numbers: eye, gaze direction, up, aperture, left, right, bottom, top,
    /// distance) [default: the model's name with .view]
    #[arg(long, value_name = "FILE")]
    pub view_file: Option<PathBuf>,
    /// TRaX light file (3 numbers of position, optionally 3 of intensity)
    /// [default: the model's name with .light]
    #[arg(long, value_name = "FILE")]
    pub light_file: Option<PathBuf>,
    /// Image width in pixels (simtrax's default is 128)
    #[arg(long, default_value_t = 512)]
    pub width: u32,
    /// Image height in pixels (simtrax's default is 128)
    #[arg(long, default_value_t = 512)]
    pub height: u32,
    /// Samples per pixel, written to header word 17 for the kernel to read
    #[arg(long, default_value_t = 1)]
    pub num_samples: u32,
    /// Maximum path length in segments from the camera (1: emitters seen directly, 2: direct
    /// light, 8: up to seven bounces), written to header word 16 (simtrax's default is 1)
    #[arg(long, default_value_t = 8)]
    pub ray_depth: u32,
    /// Self-intersection offset, written to header word 18
    #[arg(long, default_value_t = 1e-4)]
    pub epsilon: f32,
    /// The camera's far distance (camera word 33)
    #[arg(long, default_value_t = 1000.0)]
    pub far_value: f32,
    /// Write PREFIX.png (clamped, sRGB) and PREFIX.exr (linear float)
    #[arg(long, default_value = "out", value_name = "PREFIX")]
    pub output_prefix: PathBuf,
    /// Kernel to run, by step number or name; see `trax steps` [default: the most advanced]
    #[arg(long, value_name = "N|NAME")]
    pub step: Option<String>,
    /// Seed of the per-pixel trax_rand streams: same seed, same image
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Host threads to render on [default: all cores]; the image does not depend on it
    #[arg(long)]
    pub threads: Option<usize>,
    /// Also write the statistics, with the settings that produced them, as JSON
    #[arg(long, value_name = "FILE")]
    pub json: Option<PathBuf>,
    /// TRaX thread multiprocessors (TMs) per L2 (simtrax also calls them cores)
    #[arg(long = "num-TMs", visible_alias = "num-cores", default_value_t = Hardware::default().num_tms)]
    pub num_tms: u32,
    /// Thread processors per TM
    #[arg(long, default_value_t = Hardware::default().thread_procs)]
    pub num_thread_procs: u32,
    /// Hardware threads per thread processor
    #[arg(long, default_value_t = Hardware::default().threads_per_proc)]
    pub threads_per_proc: u32,
    /// L2 groups on the chip
    #[arg(long, default_value_t = Hardware::default().num_l2s)]
    pub num_l2s: u32,
    /// Samples a pixel in each pass: after every pass the sum so far is saved in PREFIX.accum,
    /// so Ctrl-C or --max-passes loses no finished pass, and --resume continues. The image
    /// depends on --seed and --pass-samples, never on --threads [default: 16]
    #[arg(long, value_name = "N")]
    pub pass_samples: Option<u32>,
    /// Continue the render saved in PREFIX.accum up to --num-samples (same scene, kernel, size,
    /// seed and --pass-samples; the result is the same bytes as a render that never stopped)
    #[arg(long)]
    pub resume: bool,
    /// Stop after this many passes in this run, as Ctrl-C would: write the image so far and
    /// keep PREFIX.accum for --resume
    #[arg(long, value_name = "N")]
    pub max_passes: Option<u32>,
    /// No progress bar
    #[arg(long)]
    pub quiet: bool,
    /// Time the render on the TRaX timing model and print simtrax's report (cycles, FPS,
    /// instruction mix, unit use, L1 and L2 statistics). A first-order model, not a
    /// cycle-accurate simulation: the kernel's own arithmetic is not counted. A timed render
    /// runs all its samples in one pass (no --pass-samples, --resume or --max-passes)
    #[arg(long)]
    pub timing: bool,
    /// The machine to time, as a simtrax config file (NAME latency count lines, L1, L2,
    /// MEMORY; see configs/) [default: simtrax's default.config, built in]. Implies --timing
    #[arg(long, value_name = "FILE")]
    pub config_file: Option<PathBuf>,
    /// Time without L1 data caches: loads go to the L2. Implies --timing
    #[arg(long = "l1-off")]
    pub l1_off: bool,
    /// Time without L2 caches: L1 misses go to DRAM. Implies --timing
    #[arg(long = "l2-off")]
    pub l2_off: bool,
    #[command(flatten)]
    pub path: kernels::PathOptions,
    #[command(flatten)]
    pub tone: ToneMapFlags,
}

impl Default for RenderArgs {
    fn default() -> Self {
        use clap::Parser;
        #[derive(Parser)]
        struct Wrapper {
            #[command(flatten)]
            args: RenderArgs,
        }
        Wrapper::parse_from(["trax"]).args
    }
}

/// `--pass-samples` when it is not given.
pub const DEFAULT_PASS_SAMPLES: u32 = 16;

impl RenderArgs {
    /// Whether the render is timed: `--timing`, or a flag that implies it.
    pub fn timed(&self) -> bool {
        self.timing || self.config_file.is_some() || self.l1_off || self.l2_off
    }

    /// The flag that made the render timed, for messages.
    fn timing_flag(&self) -> &'static str {
        match () {
            _ if self.timing => "--timing",
            _ if self.config_file.is_some() => "--config-file",
            _ if self.l1_off => "--l1-off",
            _ => "--l2-off",
        }
    }

    /// The simulated machine of a timed render: `--config-file`, or the built-in default.
    pub fn machine_config(&self) -> Result<MachineConfig, String> {
        match &self.config_file {
            Some(path) => MachineConfig::from_file(path).map_err(|e| e.to_string()),
            None => Ok(MachineConfig::default()),
        }
    }

    pub fn settings(&self) -> Settings {
        Settings {
            width: self.width,
            height: self.height,
            num_samples: self.num_samples,
            ray_depth: self.ray_depth,
            epsilon: self.epsilon,
            far: self.far_value,
            hardware: Hardware {
                num_l2s: self.num_l2s,
                num_tms: self.num_tms,
                thread_procs: self.num_thread_procs,
                threads_per_proc: self.threads_per_proc,
            },
            heap_words: 0,
        }
    }

    pub fn scene_paths(&self) -> ScenePaths {
        ScenePaths {
            model: self.model.clone().unwrap_or_else(crate::default_model),
            view: self.view_file.clone(),
            light: self.light_file.clone(),
        }
    }
}

/// What `--json` writes.
#[derive(Serialize)]
struct JsonReport<'a> {
    kernel: &'a str,
    scene: SceneSummary,
    settings: Settings,
    seed: u64,
    samples: SampleSummary,
    tonemap: String,
    stats: &'a Stats,
    timing: Timing<'a>,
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
    per_pixel: u32,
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

/// What the timing model says about a timed render.
pub struct Timed {
    /// The machine, as printed before the render ([`TimingModel::describe`]).
    pub machine: String,
    pub config: MachineConfig,
    pub l1_on: bool,
    pub l2_on: bool,
    pub report: TimingReport,
}

/// The result of a render, for callers that want more than the files.
pub struct Rendered {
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

fn with_extension(prefix: &Path, ext: &str) -> PathBuf {
    let mut s = prefix.as_os_str().to_owned();
    s.push(".");
    s.push(ext);
    PathBuf::from(s)
}

/// Validates `settings` and gives them the heap `kernel` asks for.
pub fn with_heap(mut settings: Settings, kernel: &dyn Kernel) -> Result<Settings, String> {
    settings.validate().map_err(|e| e.to_string())?;
    let words = kernel.heap_words(&settings);
    settings.heap_words = u32::try_from(words)
        .ok()
        .filter(|&w| w < i32::MAX as u32)
        .ok_or_else(|| format!("the kernel needs a heap of {words} words at these settings: more than TRaX addresses reach; lower the resolution or the sample count"))?;
    Ok(settings)
}

/// Makes sure the directory `file` goes into exists (creating it if need be).
fn prepare_directory(file: &Path) -> Result<(), String> {
    let Some(dir) = file.parent().filter(|d| !d.as_os_str().is_empty()) else {
        return Ok(());
    };
    // The nearest existing ancestor must be a directory.
    if let Some(existing) = dir.ancestors().find(|a| a.exists())
        && !existing.is_dir()
    {
        return Err(format!("cannot write {}: {} is not a directory", file.display(), existing.display()));
    }
    std::fs::create_dir_all(dir).map_err(|e| format!("cannot create {}: {e}", dir.display()))
}

/// A progress bar, hidden until [`progress_callback`] shows it.
pub fn progress_bar() -> ProgressBar {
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
pub fn progress_callback(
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
pub fn render(args: &RenderArgs) -> Result<Rendered, String> {
    render_with(args, &AtomicBool::new(false))
}

/// [`render`], stopping after the current block of pixels once `cancel` is raised (Ctrl-C):
/// the passes finished so far, and the finished blocks of the pass it stopped, are written out
/// and saved for `--resume`.
pub fn render_with(args: &RenderArgs, cancel: &AtomicBool) -> Result<Rendered, String> {
    let entry = match &args.step {
        Some(key) => kernels::find(key)?,
        None => kernels::default_entry(),
    };
    args.path.validate()?;
    args.path.check_for(&entry)?;
    args.settings().validate().map_err(|e| e.to_string())?;
    let timed = args.timed();
    if timed {
        // A timed render is one run of all its samples: split into passes, or continued later,
        // its caches would see another access pattern, and its cycles would cover part of it.
        let flag = args.timing_flag();
        let one_pass =
            "a timed render runs all its --num-samples in one pass, so that the timing model sees the whole render";
        if let Some(n) = args.pass_samples {
            return Err(format!("--pass-samples {n} with {flag}: {one_pass}; leave out --pass-samples"));
        }
        if args.resume {
            return Err(format!(
                "--resume with {flag}: {one_pass}, and cannot continue a render in passes; leave out one of the two"
            ));
        }
        if let Some(n) = args.max_passes {
            return Err(format!("--max-passes {n} with {flag}: {one_pass}; leave out --max-passes"));
        }
    }
    let pass_samples = if timed { args.num_samples } else { args.pass_samples.unwrap_or(DEFAULT_PASS_SAMPLES) };
    if pass_samples == 0 || pass_samples > trax_sim::layout::MAX_SAMPLES {
        return Err(format!(
            "--pass-samples {pass_samples} is out of range: 1 to {} samples a pixel",
            trax_sim::layout::MAX_SAMPLES
        ));
    }
    let machine_config = if timed { Some(args.machine_config()?) } else { None };
    if args.max_passes == Some(0) {
        return Err("--max-passes 0: run at least one pass (or leave it out)".into());
    }
    if args.threads == Some(0) {
        return Err("--threads 0: give at least one host thread (or leave it out for all cores)".into());
    }
    let tonemap_kind = args.tone.kind(entry.tonemap)?;
    let kernel = entry.kernel(&args.path);
    // The machine is laid out for a full pass, whatever the total, so that a render and its
    // continuation have the same memory image; each pass writes its own count to word 17.
    let mut settings = args.settings();
    settings.num_samples = pass_samples;
    let settings = with_heap(settings, kernel.as_ref())?;
    let paths = args.scene_paths();
    let scene = load_scene(&paths).map_err(|e| e.to_string())?;
    for w in &scene.warnings {
        eprintln!("warning: {w}");
    }
    let machine = Machine::load(&scene, &settings).map_err(|e| match e {
        LayoutError::EmptyScene | LayoutError::TooDeep { .. } => format!("{}: {e}", paths.model.display()),
        _ => e.to_string(),
    })?;
    let mut model = match &machine_config {
        Some(config) => {
            let words = machine.memory().len() as u64;
            if words > config.memory.size_words {
                return Err(format!(
                    "the scene and image need {words} words of memory, more than the {} of the simulated machine's MEMORY line ({})",
                    config.memory.size_words, config.source
                ));
            }
            let model =
                TimingModel::new(config, settings.hardware, !args.l1_off, !args.l2_off, config.memory.size_words);
            Some(model)
        }
        None => None,
    };
    let png = with_extension(&args.output_prefix, "png");
    let exr = with_extension(&args.output_prefix, "exr");
    let state = with_extension(&args.output_prefix, "accum");
    // Before the render, so a bad output path does not waste it.
    prepare_directory(&png)?;
    if let Some(json) = &args.json {
        prepare_directory(json)?;
    }

    let identity = format!("{} {:?} depth {} epsilon {}", entry.name, args.path, args.ray_depth, args.epsilon);
    let fresh = Accumulation::new(
        args.width,
        args.height,
        args.seed,
        settings.num_samples,
        accumulate::fingerprint(&machine, &identity),
    );
    let mut acc = if args.resume {
        let saved = Accumulation::load(&state)?;
        saved.matches(&fresh).map_err(|e| format!("cannot resume from {}: {e}", state.display()))?;
        if saved.samples >= args.num_samples {
            eprintln!(
                "{} already holds {} samples a pixel (--num-samples {}): writing the images again",
                state.display(),
                saved.samples,
                args.num_samples
            );
        }
        saved
    } else {
        fresh
    };

    let per_pass = acc.pass_samples;
    let remaining_passes = args.num_samples.saturating_sub(acc.samples).div_ceil(per_pass);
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
    while acc.samples < args.num_samples {
        if args.max_passes.is_some_and(|m| passes_run >= m) {
            ending = Ending::Stopped;
            break;
        }
        // a pass stopped part way is finished first, with its own sample count
        let samples =
            if acc.has_partial() { acc.partial_samples } else { per_pass.min(args.num_samples - acc.samples) };
        let selected: Option<Vec<bool>> = acc.has_partial().then(|| acc.partial_blocks.iter().map(|d| !d).collect());
        machine.memory().write_i32s(header::NUM_SAMPLES as usize, &[samples as i32]);
        let callback = progress_callback(&bar, args.quiet, passes_run as u64 * kernel_passes * pixels, total, started);
        let options = RunOptions { seed: accumulate::pass_seed(args.seed, acc.passes), threads: args.threads };
        let stopped;
        let ran = match model.as_mut() {
            Some(model) => {
                run_timed(&machine, kernel.as_ref(), &options, model, Some(&callback), cancel).map(|result| {
                    let done = vec![true; trax_sim::runner::blocks(args.width, args.height)];
                    trax_sim::runner::PartialRun { result, done }
                })
            }
            None => run_blocks(&machine, kernel.as_ref(), &options, Some(&callback), cancel, selected.as_deref()),
        };
        match ran {
            Ok(partial) => {
                stats.merge(&partial.result.stats);
                printed.push_str(&partial.result.output);
                host_threads = partial.result.host_threads;
                // a block this run should have shaded and did not: stopped by Ctrl-C
                let wanted = |b: usize| selected.as_deref().is_none_or(|w| w[b]);
                stopped = partial.done.iter().enumerate().any(|(b, &d)| wanted(b) && !d);
                acc.add_blocks(&machine.framebuffer(), samples, &partial.done);
            }
            Err(RunError::Cancelled) if timed => {
                bar.finish_and_clear();
                return Err(format!(
                    "interrupted: a timed render ({}) is all or nothing, as its cycles would cover part of the image; nothing written",
                    args.timing_flag()
                ));
            }
            Err(RunError::Cancelled) => {
                ending = Ending::Stopped;
                break;
            }
            Err(e) => {
                bar.finish_and_clear();
                return Err(e.to_string());
            }
        }
        if stopped {
            ending = Ending::Stopped;
        } else {
            passes_run += 1;
        }
        if remaining_passes > 1 || args.resume || acc.passes > 1 || stopped {
            acc.save(&state).map_err(|e| format!("cannot write {}: {e}", state.display()))?;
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
        return Err("interrupted before the first block of pixels finished: nothing written".into());
    }
    if ending == Ending::Stopped && !state.exists() {
        acc.save(&state).map_err(|e| format!("cannot write {}: {e}", state.display()))?;
    }

    // The mean of the samples each pixel has: for one pass, the framebuffer itself, bit for
    // bit (x · n / n is exact in f64).
    let image = acc.mean();
    let tonemap = args.tone.resolve(tonemap_kind, &image);
    let display = tonemap.apply_image(&image);
    output::write_png_pixels(args.width, args.height, &display, &png)
        .map_err(|e| format!("cannot write {}: {e}", png.display()))?;
    output::write_exr_pixels(args.width, args.height, &image, &exr)
        .map_err(|e| format!("cannot write {}: {e}", exr.display()))?;
    let result = RunResult { stats, output: printed, elapsed, host_threads };
    let timing = model.zip(machine_config).map(|(model, config)| Timed {
        machine: model.describe(),
        report: model.report(),
        config,
        l1_on: !args.l1_off,
        l2_on: !args.l2_off,
    });

    if let Some(json) = &args.json {
        let report = JsonReport {
            kernel: entry.name,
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
            settings,
            seed: args.seed,
            samples: SampleSummary {
                per_pixel: acc.samples,
                passes: acc.passes,
                passes_this_run: passes_run,
                complete: ending == Ending::Complete,
            },
            tonemap: format!("{tonemap:?}"),
            stats: &result.stats,
            timing: Timing {
                seconds: result.elapsed.as_secs_f64(),
                host_threads: result.host_threads,
                machine: timing.as_ref().map(|t| SimulatedMachine {
                    config: &t.config,
                    l1_on: t.l1_on,
                    l2_on: t.l2_on,
                }),
                report: timing.as_ref().map(|t| &t.report),
            },
        };
        let text = serde_json::to_string_pretty(&report).map_err(|e| e.to_string())?;
        output::write_atomically(json, |out| {
            use std::io::Write;
            out.write_all(text.as_bytes())?;
            out.write_all(b"\n")
        })
        .map_err(|e| format!("cannot write {}: {e}", json.display()))?;
    }
    let report = kernel.report(&result.stats);
    Ok(Rendered {
        machine,
        result,
        scene,
        kernel: entry.name,
        report,
        image,
        tonemap,
        samples: acc.samples,
        samples_max: acc.max_samples(),
        passes: acc.passes,
        passes_this_run: passes_run,
        ending,
        state: state.exists().then_some(state),
        png,
        exr,
        timing,
    })
}

/// The banner and report printed after a render.
pub fn summary(r: &Rendered) -> String {
    let s = r.machine.settings();
    let secs = r.result.elapsed.as_secs_f64().max(1e-9);
    let mut text = format!(
        "trax-sim: kernel '{}' on {} ({} triangles, {} BVH nodes), {}x{}, {} sample(s) per pixel",
        r.kernel,
        r.scene.model_path.display(),
        r.scene.triangles.len(),
        r.machine.layout().num_nodes,
        s.width,
        s.height,
        r.samples
    );
    if r.passes > 1 {
        text += &format!(" in {} passes", r.passes);
        if r.passes_this_run != r.passes {
            text += &format!(" ({} in this run; the statistics count these)", r.passes_this_run);
        }
    }
    text.push('\n');
    if r.scene.degenerate_triangles > 0 {
        text += &format!("   skipped {} degenerate triangle(s)\n", r.scene.degenerate_triangles);
    }
    text += &r.result.stats.report();
    if let Some(extra) = &r.report {
        text += extra;
    }
    if let Some(t) = &r.timing {
        text += &t.report.simtrax_text();
    }
    text += &format!(
        "Host time: {:.3} s on {} thread(s), {:.2} M rays/s\n",
        secs,
        r.result.host_threads,
        r.result.stats.rays.total() as f64 / secs / 1e6
    );
    text += &format!("PNG tone mapped: {}\n", describe(&r.tonemap));
    text += &format!("Wrote {} and {}", r.png.display(), r.exr.display());
    if let Some(state) = &r.state {
        text += &format!(" (the sum so far: {})", state.display());
    }
    text.push('\n');
    if r.ending == Ending::Stopped {
        let samples = if r.samples_max > r.samples {
            format!("{} samples a pixel ({} in the blocks the last pass finished)", r.samples, r.samples_max)
        } else {
            format!("{} samples a pixel", r.samples)
        };
        text += &format!("Stopped after {samples}; `trax render --resume` with the same flags continues\n");
    }
    text
}
