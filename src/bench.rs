//! `trax bench`: a fixed workload whose figures later work compares against.
//!
//! The Cornell box at 512x512, 64 samples a pixel, paths of at most 8 segments with Russian
//! roulette from segment 5, rendered `--runs` times by each kernel after a small warm-up run
//! (64x64); it prints each run's time and the median's camera samples/s and rays/s (shadow
//! rays counted). Without `--step` it times the two path tracers, steps 05 and 06.
//! Compare two builds by running both on the same machine in the same session: the figures
//! are only meaningful as ratios.

use std::time::Duration;

use clap::Args;
use trax_sim::prelude::*;

use crate::error::{Error, Result};
use crate::kernels;

#[derive(Args, Debug, Clone)]
pub struct BenchArgs {
    /// Kernel to time, by step number or name; repeat for several [default: steps 5 and 6]
    #[arg(long, value_name = "N|NAME")]
    pub step: Vec<String>,
    /// Samples per pixel
    #[arg(long, default_value_t = 64)]
    pub num_samples: u32,
    /// Image width and height
    #[arg(long, default_value_t = 512)]
    pub size: u32,
    /// Maximum path length (header word 16), for the path-tracing steps
    #[arg(long, default_value_t = 8)]
    pub ray_depth: u32,
    /// Timed runs of each kernel (after one small warm-up run)
    #[arg(long, default_value_t = 3)]
    pub runs: usize,
    /// Host threads [default: all cores]
    #[arg(long)]
    pub threads: Option<usize>,
    #[command(flatten)]
    pub path: kernels::PathOptions,
}

/// The figures of one benchmark.
#[derive(Debug, Clone)]
pub struct BenchResult {
    pub kernel: &'static str,
    pub times: Vec<Duration>,
    pub stats: Stats,
}

impl BenchResult {
    pub fn median(&self) -> Duration {
        let mut t = self.times.clone();
        t.sort();
        t[t.len() / 2]
    }
    pub fn samples_per_second(&self) -> f64 {
        self.stats.samples as f64 / self.median().as_secs_f64()
    }
    pub fn rays_per_second(&self) -> f64 {
        self.stats.rays.total() as f64 / self.median().as_secs_f64()
    }
}

/// The kernels `--step` names, or steps 05 and 06.
pub fn entries(args: &BenchArgs) -> Result<Vec<kernels::Entry>> {
    if args.step.is_empty() {
        return ["5", "6"].iter().map(|k| kernels::find(k)).collect();
    }
    args.step.iter().map(|k| kernels::find(k)).collect()
}

/// Times every kernel of [`entries`].
pub fn bench(args: &BenchArgs) -> Result<Vec<BenchResult>> {
    if args.runs == 0 {
        return Err(Error::usage("--runs 0: time at least one run"));
    }
    args.path.validate()?;
    let entries = entries(args)?;
    for e in &entries {
        args.path.check_for(e)?;
    }
    let scene = crate::load_scene(&ScenePaths { model: crate::default_model(), ..Default::default() })?;
    entries.iter().map(|e| bench_one(args, e, &scene)).collect()
}

fn bench_one(args: &BenchArgs, entry: &kernels::Entry, scene: &trax_sim::scene::Scene) -> Result<BenchResult> {
    let settings = Settings {
        width: args.size,
        height: args.size,
        num_samples: args.num_samples,
        ray_depth: args.ray_depth,
        ..Settings::default()
    };
    let kernel = entry.kernel(&args.path);
    let settings = crate::render::with_heap(settings, kernel.as_ref())?;
    let options = RunOptions { seed: 0, threads: args.threads };
    // warm-up: caches, page faults and the thread pool, on a small image
    let small = Settings { width: args.size.min(64), height: args.size.min(64), ..settings };
    let machine = Machine::load(scene, &crate::render::with_heap(small, kernel.as_ref())?)?;
    run(&machine, kernel.as_ref(), &options, None)?;
    let mut times = Vec::new();
    let mut stats = None;
    for _ in 0..args.runs {
        let machine = Machine::load(scene, &settings)?;
        let r = run(&machine, kernel.as_ref(), &options, None)?;
        times.push(r.elapsed);
        if let Some(prev) = &stats
            && prev != &r.stats
        {
            return Err(Error::failed(
                "the benchmark's statistics changed between runs: the kernel is not deterministic",
            ));
        }
        stats = Some(r.stats);
    }
    Ok(BenchResult { kernel: entry.name, times, stats: stats.expect("at least one run") })
}

/// The figures of every kernel timed.
pub fn report_all(args: &BenchArgs, results: &[BenchResult]) -> String {
    results.iter().map(|r| report(args, r)).collect()
}

pub fn report(args: &BenchArgs, r: &BenchResult) -> String {
    let times: Vec<String> = r.times.iter().map(|t| format!("{:.3}", t.as_secs_f64())).collect();
    format!(
        "trax bench: kernel '{}', Cornell box {}x{}, {} sample(s) per pixel, {} timed run(s)\n\
         \x20  run times (s)       {}\n\
         \x20  median              {:.3} s\n\
         \x20  camera samples/s    {:.3} M\n\
         \x20  rays/s              {:.3} M   ({} rays a run: camera {}, shadow {}, secondary {})\n",
        r.kernel,
        args.size,
        args.size,
        args.num_samples,
        r.times.len(),
        times.join(" "),
        r.median().as_secs_f64(),
        r.samples_per_second() / 1e6,
        r.rays_per_second() / 1e6,
        r.stats.rays.total(),
        r.stats.rays.camera,
        r.stats.rays.shadow,
        r.stats.rays.secondary,
    )
}
