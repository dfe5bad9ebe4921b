//! The timing model's figures for the lecture, with simtrax's default machine (`default.config`,
//! 4 TMs of 32 threads, one L2):
//!
//! 1. one sample a pixel against sixteen with step 05 (Kajiya path tracing), on the Cornell box
//!    (32 triangles: its BVH fits in an L1) and on the caustics scene (20,492 triangles, about
//!    2 MB of BVH and triangles): cycles, cycles a sample, L1 and L2 hit rates, what bounds the
//!    frame;
//! 2. uniform against cosine-weighted ambient occlusion (step 04) on the Cornell box at equal
//!    noise: the noise of each at the same sample count, the sample count that gives the uniform
//!    sampler the cosine sampler's noise, and the cycles of both at equal noise;
//! 3. figure 1 again on `configs/bigcache.config` (simtrax's machine "for assignment 3": 8 to 16
//!    units of each class a TM and a 128 KB L1), where the functional units no longer bound the
//!    frame.
//!
//! Noise is that of the ambient-occlusion estimate alone: step 04's shading at the pixel centres
//! (the box filter's pixel jitter would swamp it, see `AtCentres`), measured without a
//! reference image: renders with different seeds differ by noise alone, so the variance of each
//! pixel over six seeds, averaged over the pixels and channels, is the noise of one render. It
//! falls as 1 / samples, so the ratio of the two samplers' variances at the same sample count is
//! the ratio of samples that gives them equal noise. The cycles are those of the step's two
//! kernels (`hemisphere-sampling`, `ambient-occlusion-uniform`) at those sample counts.
//!
//! ```sh
//! cargo run --release --example timing_figures              # 128x128, simtrax's default size
//! cargo run --release --example timing_figures -- 64        # another size
//! ```

use std::sync::atomic::AtomicBool;

use step01_pixel_sampling::pixel_centre;
use step04_hemisphere_sampling::{AmbientOcclusion, AoSettings, COSINE, UNIFORM};
use trax_course::kernels::{self, PathOptions};
use trax_course::render::with_heap;
use trax_sim::prelude::*;
use trax_sim::runner::run_timed;
use trax_sim::timing::config::MachineConfig;
use trax_sim::timing::model::TimingModel;
use trax_sim::timing::report::TimingReport;

/// A render of `step` on `scene` (a directory of `scenes/` holding `NAME.obj`) at `size`², `spp`
/// samples a pixel, seed `seed`: the linear image and, if `timed`, the timing model's report.
fn render(
    scene: &str,
    step: &str,
    size: u32,
    spp: u32,
    seed: u64,
    timed: Option<&MachineConfig>,
) -> Result<(Vec<Vec3>, Option<TimingReport>), String> {
    let entry = kernels::find(step)?;
    run_kernel(scene, entry.kernel(&PathOptions::default()).as_ref(), size, spp, seed, timed)
}

/// [`render`] with any kernel.
fn run_kernel(
    scene: &str,
    kernel: &dyn Kernel,
    size: u32,
    spp: u32,
    seed: u64,
    timed: Option<&MachineConfig>,
) -> Result<(Vec<Vec3>, Option<TimingReport>), String> {
    let settings = Settings { width: size, height: size, num_samples: spp, ray_depth: 8, ..Settings::default() };
    let settings = with_heap(settings, kernel)?;
    let model = trax_course::scenes_dir().join(scene).join(format!("{scene}.obj"));
    let scene = load_scene(&ScenePaths { model, ..Default::default() }).map_err(|e| e.to_string())?;
    let machine = Machine::load(&scene, &settings).map_err(|e| e.to_string())?;
    let options = RunOptions { seed, threads: None };
    let report = if let Some(config) = timed {
        let mut model = TimingModel::new(config, settings.hardware, true, true, config.memory.size_words);
        run_timed(&machine, kernel, &options, &mut model, None, &AtomicBool::new(false)).map_err(|e| e.to_string())?;
        Some(model.report())
    } else {
        run(&machine, kernel, &options, None).map_err(|e| e.to_string())?;
        None
    };
    Ok((machine.framebuffer(), report))
}

/// Renders a noise estimate takes: one for each seed.
const SEEDS: u64 = 6;

/// Step 04's shading ([`AmbientOcclusion::shade_ray`]) of `--num-samples` camera rays through
/// each pixel's centre, averaged: the kernel without its box filter's pixel jitter, whose noise
/// at the edges (the light's rim above all) would swamp that of the ambient term, so that the
/// only noise left is the ambient-occlusion estimate's (as in step 04's own noise test).
struct AtCentres(&'static AmbientOcclusion);

impl Kernel for AtCentres {
    fn shade(&self, ctx: &mut ThreadContext<'_>, px: Pixel) {
        let ao = AoSettings::for_scene(ctx);
        let (w, h) = (ctx.width() as u32, ctx.height() as u32);
        let (x, y) = pixel_centre(px.i, px.j, w, h);
        let n = ctx.num_samples();
        let mut sum = Vec3::ZERO;
        for _ in 0..n {
            let ray = ctx.camera().make_ray(x, y);
            sum += self.0.shade_ray(ctx, &ray, &ao);
        }
        ctx.image().set(px.i, px.j, sum / n as f32);
    }
}

/// The RMS noise of the ambient-occlusion estimate of `sampler` at `spp` samples a pixel on the
/// Cornell box: the square root of the per-pixel variance of [`AtCentres`] over [`SEEDS`]
/// renders with different seeds, averaged over the pixels and the three channels.
fn noise(sampler: &'static AmbientOcclusion, size: u32, spp: u32) -> Result<f64, String> {
    let images = (1..=SEEDS)
        .map(|seed| run_kernel("cornell", &AtCentres(sampler), size, spp, seed, None).map(|r| r.0))
        .collect::<Result<Vec<_>, _>>()?;
    let pixels = images[0].len();
    let mut sum = 0.0;
    for p in 0..pixels {
        let mean = images.iter().map(|im| im[p].as_dvec3()).sum::<glam::DVec3>() / SEEDS as f64;
        let var = images.iter().map(|im| (im[p].as_dvec3() - mean).length_squared()).sum::<f64>() / (SEEDS - 1) as f64;
        sum += var / 3.0;
    }
    Ok((sum / pixels as f64).sqrt())
}

fn line(label: &str, spp: u32, r: &TimingReport) {
    println!(
        "   {label:<28} {spp:>4} spp  {:>12} cycles  {:>10.0} cycles/spp  L1 hit rate {:.4}  L2 hit rate {:.4}  bound: {}",
        r.cycles,
        r.cycles as f64 / spp as f64,
        r.l1.hit_rate(),
        r.l2.first().map_or(0.0, |l2| l2.hit_rate()),
        r.bound_by
    );
}

fn main() -> Result<(), String> {
    let size: u32 = match std::env::args().nth(1) {
        Some(s) => s.parse().map_err(|_| format!("the image size must be a number, not {s:?}"))?,
        None => 128,
    };
    println!("{size}x{size}, default.config, 4 TMs x 32 threads, 1 L2 (trax-sim's first-order timing model)");

    let default = MachineConfig::default();
    let one_against_sixteen = |config: &MachineConfig| -> Result<(), String> {
        for scene in ["cornell", "caustics"] {
            for spp in [1, 16] {
                let (_, r) = render(scene, "kajiya-path-tracing", size, spp, 1, Some(config))?;
                line(scene, spp, &r.expect("timed"));
            }
        }
        Ok(())
    };
    println!("1. One sample a pixel against sixteen (step 05, kajiya-path-tracing):");
    one_against_sixteen(&default)?;

    println!("2. Uniform against cosine-weighted ambient occlusion (step 04, Cornell box) at equal noise:");
    let base = 8;
    let (cosine, uniform) = (noise(&COSINE, size, base)?, noise(&UNIFORM, size, base)?);
    // Noise falls as 1/sqrt(spp): the uniform sampler needs (uniform / cosine)^2 times the samples.
    let ratio = (uniform / cosine).powi(2);
    println!(
        "   RMS noise at {base} spp: cosine {cosine:.5}, uniform {uniform:.5}: the uniform sampler needs about {ratio:.2}x the samples"
    );
    let equal = (base as f64 * ratio).round().max(1.0) as u32;
    println!("   uniform at {equal} spp: RMS noise {:.5}", noise(&UNIFORM, size, equal)?);
    let (_, c) = render("cornell", "hemisphere-sampling", size, base, 1, Some(&default))?;
    let (_, u) = render("cornell", "ambient-occlusion-uniform", size, equal, 1, Some(&default))?;
    let (c, u) = (c.expect("timed"), u.expect("timed"));
    line("cosine (hemisphere-sampling)", base, &c);
    line("uniform", equal, &u);
    println!("   at equal noise the uniform sampler takes {:.2}x the cycles", u.cycles as f64 / c.cycles as f64);

    let path = trax_course::scenes_dir().join("../configs/bigcache.config");
    let big = MachineConfig::from_file(&path).map_err(|e| e.to_string())?;
    println!("3. Figure 1 on configs/bigcache.config:");
    one_against_sixteen(&big)
}
