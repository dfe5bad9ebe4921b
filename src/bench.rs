//! `trax bench`: a fixed workload whose figures later work compares against.
//!
//! The Cornell box at 512x512 with a fixed sample count, rendered `--runs` times after one
//! warm-up run; it prints each run's time and the median's camera samples/s and rays/s.
//! Compare two builds by running both on the same machine in the same session: the figures
//! are only meaningful as ratios.

use std::time::Duration;

use clap::Args;
use trax_sim::prelude::*;

use crate::kernels;

#[derive(Args, Debug, Clone)]
pub struct BenchArgs {
    /// Kernel to time, by step number or name [default: the most advanced]
    #[arg(long, value_name = "N|NAME")]
    pub step: Option<String>,
    /// Samples per pixel
    #[arg(long, default_value_t = 8)]
    pub num_samples: u32,
    /// Image width and height
    #[arg(long, default_value_t = 512)]
    pub size: u32,
    /// Maximum path length (header word 16), for the path-tracing steps
    #[arg(long, default_value_t = 8)]
    pub ray_depth: u32,
    /// Timed runs (after one warm-up run)
    #[arg(long, default_value_t = 5)]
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

pub fn bench(args: &BenchArgs) -> Result<BenchResult, String> {
    let entry = match &args.step {
        Some(key) => kernels::find(key)?,
        None => kernels::default_entry(),
    };
    if args.runs == 0 {
        return Err("--runs 0: time at least one run".into());
    }
    let scene =
        load_scene(&ScenePaths { model: crate::default_model(), ..Default::default() }).map_err(|e| e.to_string())?;
    let settings = Settings {
        width: args.size,
        height: args.size,
        num_samples: args.num_samples,
        ray_depth: args.ray_depth,
        ..Settings::default()
    };
    args.path.validate()?;
    let kernel = entry.kernel(&args.path);
    let settings = crate::render::with_heap(settings, kernel.as_ref())?;
    let options = RunOptions { seed: 0, threads: args.threads };
    let mut times = Vec::new();
    let mut stats = None;
    for k in 0..=args.runs {
        let machine = Machine::load(&scene, &settings).map_err(|e| e.to_string())?;
        let r = run(&machine, kernel.as_ref(), &options, None).map_err(|e| e.to_string())?;
        if k > 0 {
            times.push(r.elapsed);
        }
        if let Some(prev) = &stats
            && prev != &r.stats
        {
            return Err("the benchmark's statistics changed between runs: the kernel is not deterministic".into());
        }
        stats = Some(r.stats);
    }
    Ok(BenchResult { kernel: entry.name, times, stats: stats.expect("at least one run") })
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
