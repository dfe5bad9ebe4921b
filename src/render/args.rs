//! The flags of `trax render`, and the checks of their values that need no file.

use std::path::PathBuf;

use clap::Args;
use step06_pure_path_tracing::tonemap::ToneMapKind;
use trax_sim::layout::{Hardware, MAX_SAMPLES, Settings};
use trax_sim::scene::ScenePaths;
use trax_sim::timing::config::MachineConfig;

use crate::error::{Error, Result};
use crate::kernels::{self, Entry};
use crate::tonemap_cmd::ToneMapFlags;

/// Flags of `trax render` (simtrax's names where simtrax has the flag).
#[derive(Args, Debug, Clone)]
pub struct RenderArgs {
    /// OBJ model to render [default: the Cornell box of scenes/cornell/, built into trax]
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
    /// Background colour, linear RGB, each a number >= 0, written where header word 11
    /// points: what a camera ray that hits nothing shows. TRaX's white is the default;
    /// independent renderers use black (0 0 0)
    #[arg(
        long,
        num_args = 3,
        value_names = ["R", "G", "B"],
        allow_negative_numbers = true,
        default_values_t = [1.0f32, 1.0, 1.0]
    )]
    pub background: Vec<f32>,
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
    /// Render only samples A..B of every pixel (half-open; whole passes, so A and B are
    /// multiples of --pass-samples) and save their sums in PREFIX.accum, for `trax merge` to
    /// combine with the other ranges. Sample s lies in pass s / --pass-samples, whose random
    /// numbers depend on --seed and the pass alone, so however a render is split, merging its
    /// ranges gives the bytes of one render of them all. Instead of --num-samples; with
    /// --resume, continues a range that was stopped
    #[arg(long, value_name = "A..B", value_parser = parse_sample_range, conflicts_with = "num_samples")]
    pub sample_range: Option<SampleRange>,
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
    /// Write the memory image and exit without rendering, as simtrax's --write-mem-file does:
    /// the scene laid out with these settings, mem[0 .. END) as little-endian 4-byte words, in
    /// --mem-file
    #[arg(long)]
    pub write_mem_file: bool,
    /// The file --write-mem-file writes [default: memory.mem]. trax writes memory images but
    /// does not load them (simtrax's --load-mem-file)
    #[arg(long, value_name = "FILE", requires = "write_mem_file")]
    pub mem_file: Option<PathBuf>,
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

/// Samples `start..end` of every pixel (`--sample-range`), half-open.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SampleRange {
    pub start: u32,
    pub end: u32,
}

impl std::fmt::Display for SampleRange {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}..{}", self.start, self.end)
    }
}

/// Parses `A..B` (two whole numbers, `A < B <= 2^32 - 1`).
pub fn parse_sample_range(text: &str) -> std::result::Result<SampleRange, String> {
    let usage = "give the range as A..B, two whole numbers with A < B (samples A to B - 1 of every pixel), e.g. 0..64";
    let (a, b) = text.split_once("..").ok_or_else(|| format!("`{text}` is not a range: {usage}"))?;
    let number = |s: &str| -> std::result::Result<u32, String> {
        let s = s.trim();
        match s.parse::<u64>() {
            Ok(v) => u32::try_from(v)
                .map_err(|_| format!("{v} is too large: sample indices go up to {} (2^32 - 1)", u32::MAX)),
            Err(_) => Err(format!("`{s}` in `{text}` is not a whole number: {usage}")),
        }
    };
    let (start, end) = (number(a)?, number(b)?);
    if end <= start {
        return Err(format!("the range {start}..{end} is empty: B must be greater than A ({usage})"));
    }
    Ok(SampleRange { start, end })
}

/// `--pass-samples` when it is not given.
pub const DEFAULT_PASS_SAMPLES: u32 = 16;

/// Samples a pixel of the command with no arguments (`trax`, `cargo run --release`): with
/// [`FIRST_LOOK_STEP`], a clean Cornell box in a few seconds, where `trax render`'s default (pure
/// path tracing, 1 sample) leaves most pixels black.
pub const FIRST_LOOK_SAMPLES: u32 = 16;

/// The kernel of the command with no arguments: step 05, Kajiya path tracing, whose direct light
/// at every vertex gives the least noise for the time (pure path tracing, step 06, waits for
/// paths to hit the light by chance: at 32 samples a pixel more than half its pixels are black).
pub const FIRST_LOOK_STEP: &str = "kajiya-path-tracing";

/// The flags' values once checked, with what they select.
pub(super) struct Checked {
    pub entry: Entry,
    /// Samples a pixel in each pass, as `--pass-samples` (or the timed render's one pass) asks.
    pub pass_samples: u32,
    /// The first pass the render's sums start at (`--sample-range`'s A / pass size; else 0),
    /// and the samples a pixel they are to hold (B - A, or `--num-samples`).
    pub first_pass: u32,
    pub samples: u32,
    pub tonemap: ToneMapKind,
}

impl RenderArgs {
    /// The render `trax` makes when given no command: `trax render`'s defaults, with step 05
    /// ([`FIRST_LOOK_STEP`]) at [`FIRST_LOOK_SAMPLES`] samples a pixel in one pass (so that it
    /// leaves no `out.accum`).
    pub fn first_look() -> Self {
        RenderArgs {
            step: Some(FIRST_LOOK_STEP.to_string()),
            num_samples: FIRST_LOOK_SAMPLES,
            pass_samples: Some(FIRST_LOOK_SAMPLES),
            ..RenderArgs::default()
        }
    }

    /// Whether the render is timed: `--timing`, or a flag that implies it.
    pub fn timed(&self) -> bool {
        self.timing || self.config_file.is_some() || self.l1_off || self.l2_off
    }

    /// The flag that made the render timed, for messages.
    pub(super) fn timing_flag(&self) -> &'static str {
        match () {
            _ if self.timing => "--timing",
            _ if self.config_file.is_some() => "--config-file",
            _ if self.l1_off => "--l1-off",
            _ => "--l2-off",
        }
    }

    /// The simulated machine of a timed render: `--config-file`, or the built-in default.
    pub fn machine_config(&self) -> Result<MachineConfig> {
        match &self.config_file {
            Some(path) => Ok(MachineConfig::from_file(path)?),
            None => Ok(MachineConfig::default()),
        }
    }

    /// `--background` as a colour; white if the flag does not hold three numbers (which
    /// `trax render` refuses before rendering).
    pub fn background_colour(&self) -> [f32; 3] {
        <[f32; 3]>::try_from(self.background.as_slice()).unwrap_or([1.0; 3])
    }

    /// The settings the flags ask for, as simtrax lays them out: all of `--num-samples` in one
    /// run (header word 17) and no heap, what `--write-mem-file` writes. A render lays the
    /// machine out for its largest pass instead, with the kernel's heap at that many samples
    /// (see [`with_heap`](super::with_heap)).
    pub fn settings(&self) -> Settings {
        Settings {
            width: self.width,
            height: self.height,
            num_samples: self.num_samples,
            ray_depth: self.ray_depth,
            epsilon: self.epsilon,
            far: self.far_value,
            background: self.background_colour(),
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

    /// Checks every flag that can be checked without reading a file, in the order they are
    /// listed: each error is a [usage error](crate::error::ErrorKind::Usage) naming the flag.
    pub(super) fn check(&self) -> Result<Checked> {
        let entry = match &self.step {
            Some(key) => kernels::find(key)?,
            None => kernels::default_entry(),
        };
        self.path.validate()?;
        self.path.check_for(&entry)?;
        if self.background.len() != 3 {
            // clap takes three numbers each time the flag is given
            return Err(Error::usage(format!(
                "--background is given {} times: give it once, as three numbers R G B",
                self.background.len() / 3
            )));
        }
        if self.background.iter().any(|c| !(c.is_finite() && *c >= 0.0)) {
            let given: Vec<String> = self.background.iter().map(|c| c.to_string()).collect();
            return Err(Error::usage(format!(
                "--background {}: give three numbers R G B, each finite and >= 0 (linear RGB; 1 1 1 is white)",
                given.join(" ")
            )));
        }
        self.settings().validate()?;
        if self.timed() {
            // A timed render is one run of all its samples: split into passes, or continued
            // later, its caches would see another access pattern, and its cycles would cover
            // part of it.
            let flag = self.timing_flag();
            if let Some(range) = self.sample_range {
                return Err(Error::usage(format!(
                    "--sample-range {range} with {flag}: a timed render runs all its samples in one pass; leave out one of the two"
                )));
            }
            let one_pass =
                "a timed render runs all its --num-samples in one pass, so that the timing model sees the whole render";
            if let Some(n) = self.pass_samples {
                return Err(Error::usage(format!(
                    "--pass-samples {n} with {flag}: {one_pass}; leave out --pass-samples"
                )));
            }
            if self.resume {
                return Err(Error::usage(format!(
                    "--resume with {flag}: {one_pass}, and cannot continue a render in passes; leave out one of the two"
                )));
            }
            if let Some(n) = self.max_passes {
                return Err(Error::usage(format!("--max-passes {n} with {flag}: {one_pass}; leave out --max-passes")));
            }
        }
        let pass_samples =
            if self.timed() { self.num_samples } else { self.pass_samples.unwrap_or(DEFAULT_PASS_SAMPLES) };
        if pass_samples == 0 || pass_samples > MAX_SAMPLES {
            return Err(Error::usage(format!(
                "--pass-samples {pass_samples} is out of range: 1 to {MAX_SAMPLES} samples a pixel"
            )));
        }
        let (first_pass, samples) = match self.sample_range {
            None => (0, self.num_samples),
            Some(range) => {
                let p = pass_samples;
                if range.start % p != 0 || range.end % p != 0 {
                    return Err(Error::usage(format!(
                        "--sample-range {range} with --pass-samples {p}: a range is made of whole passes, so A and B must be \
                         multiples of {p}; the nearest: {}",
                        nearest_ranges(range, p)
                    )));
                }
                (range.start / p, range.end - range.start)
            }
        };
        if self.max_passes == Some(0) {
            return Err(Error::usage("--max-passes 0: run at least one pass (or leave it out)"));
        }
        if self.threads == Some(0) {
            return Err(Error::usage("--threads 0: give at least one host thread (or leave it out for all cores)"));
        }
        let tonemap = self.tone.kind(entry.tonemap)?;
        Ok(Checked { entry, pass_samples, first_pass, samples, tonemap })
    }
}

/// The ranges of whole passes of `p` samples nearest `range`: the smallest that holds it, and
/// the largest inside it when there is one.
fn nearest_ranges(range: SampleRange, p: u32) -> String {
    let (p64, a, b) = (p as u64, range.start as u64, range.end as u64);
    let (down, up) = (a / p64 * p64, b.div_ceil(p64) * p64);
    let (inner_a, inner_b) = (a.div_ceil(p64) * p64, b / p64 * p64);
    let mut text = if up <= u32::MAX as u64 { format!("{down}..{up}") } else { String::new() };
    if inner_b > inner_a && (inner_a, inner_b) != (down, up) {
        if !text.is_empty() {
            text += " or ";
        }
        text += &format!("{inner_a}..{inner_b}");
    }
    if text.is_empty() {
        text = format!("a range of multiples of {p}");
    }
    text
}
