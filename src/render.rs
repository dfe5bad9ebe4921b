//! `trax render`: load a scene, run a kernel over every pixel, write the image and the report.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::sync::Once;
use std::time::Duration;

use clap::Args;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use serde::Serialize;
use trax_sim::layout::{Hardware, LayoutError, Settings};
use trax_sim::output;
use trax_sim::prelude::*;
use trax_sim::runner::Progress;
use trax_sim::scene::Scene;

use crate::kernels;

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
    /// TRaX thread multiprocessors (TMs) per L2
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
    /// No progress bar
    #[arg(long)]
    pub quiet: bool,
    #[command(flatten)]
    pub path: kernels::PathOptions,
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

impl RenderArgs {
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
    stats: &'a Stats,
    /// Not part of the deterministic result.
    timing: Timing,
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

#[derive(Serialize)]
struct Timing {
    seconds: f64,
    host_threads: usize,
}

/// The result of a render, for callers that want more than the files.
pub struct Rendered {
    pub machine: Machine,
    pub result: RunResult,
    pub scene: Scene,
    pub kernel: &'static str,
    /// The kernel's own report on its counters, if it keeps any.
    pub report: Option<String>,
    pub png: PathBuf,
    pub exr: PathBuf,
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
/// render has run for a second.
pub fn progress_callback(bar: &ProgressBar, quiet: bool) -> impl Fn(Progress) + Sync + '_ {
    let shown = Once::new();
    let visible = !quiet && std::io::stderr().is_terminal();
    move |p: Progress| {
        if visible && p.elapsed > Duration::from_secs(1) {
            shown.call_once(|| {
                bar.set_length(p.pixels_total);
                bar.set_draw_target(ProgressDrawTarget::stderr());
            });
        }
        bar.set_position(p.pixels_done);
        let secs = p.elapsed.as_secs_f64().max(1e-9);
        bar.set_message(format!("{:.2} M rays/s", p.rays as f64 / secs / 1e6));
    }
}

/// Renders and writes `PREFIX.png` and `PREFIX.exr` (and `--json`). Messages for the
/// user go to stderr; the returned error is the one line to print.
pub fn render(args: &RenderArgs) -> Result<Rendered, String> {
    let entry = match &args.step {
        Some(key) => kernels::find(key)?,
        None => kernels::default_entry(),
    };
    args.path.validate()?;
    let kernel = entry.kernel(&args.path);
    let settings = with_heap(args.settings(), kernel.as_ref())?;
    if args.threads == Some(0) {
        return Err("--threads 0: give at least one host thread (or leave it out for all cores)".into());
    }
    let paths = args.scene_paths();
    let scene = load_scene(&paths).map_err(|e| e.to_string())?;
    for w in &scene.warnings {
        eprintln!("warning: {w}");
    }
    let machine = Machine::load(&scene, &settings).map_err(|e| match e {
        LayoutError::EmptyScene | LayoutError::TooDeep { .. } => format!("{}: {e}", paths.model.display()),
        _ => e.to_string(),
    })?;
    let png = with_extension(&args.output_prefix, "png");
    let exr = with_extension(&args.output_prefix, "exr");
    // Before the render, so a bad output path does not waste it.
    prepare_directory(&png)?;
    if let Some(json) = &args.json {
        prepare_directory(json)?;
    }

    let bar = progress_bar();
    let callback = progress_callback(&bar, args.quiet);
    let options = RunOptions { seed: args.seed, threads: args.threads };
    let result = run(&machine, kernel.as_ref(), &options, Some(&callback)).map_err(|e| e.to_string())?;
    bar.finish_and_clear();
    if !result.output.is_empty() {
        print!("{}", result.output);
    }

    output::write_png(&machine, &png).map_err(|e| format!("cannot write {}: {e}", png.display()))?;
    output::write_exr(&machine, &exr).map_err(|e| format!("cannot write {}: {e}", exr.display()))?;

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
            stats: &result.stats,
            timing: Timing { seconds: result.elapsed.as_secs_f64(), host_threads: result.host_threads },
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
    Ok(Rendered { machine, result, scene, kernel: entry.name, report, png, exr })
}

/// The banner and report printed after a render.
pub fn summary(r: &Rendered) -> String {
    let s = r.machine.settings();
    let secs = r.result.elapsed.as_secs_f64().max(1e-9);
    let mut text = format!(
        "trax-sim: kernel '{}' on {} ({} triangles, {} BVH nodes), {}x{}, {} sample(s) per pixel\n",
        r.kernel,
        r.scene.model_path.display(),
        r.scene.triangles.len(),
        r.machine.layout().num_nodes,
        s.width,
        s.height,
        s.num_samples
    );
    if r.scene.degenerate_triangles > 0 {
        text += &format!("   skipped {} degenerate triangle(s)\n", r.scene.degenerate_triangles);
    }
    text += &r.result.stats.report();
    if let Some(extra) = &r.report {
        text += extra;
    }
    text += &format!(
        "Host time: {:.3} s on {} thread(s), {:.2} M rays/s\n",
        secs,
        r.result.host_threads,
        r.result.stats.rays.total() as f64 / secs / 1e6
    );
    text += &format!("Wrote {} and {}\n", r.png.display(), r.exr.display());
    text
}
