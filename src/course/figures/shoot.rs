//! The renders a figure is made of: a kernel of `trax steps` (or any [`Kernel`]) on a scene of
//! the workspace, seeded, with the timing model when a figure reports cycles; and what a figure
//! measures them against (a step's reference image, [`reference()`]).

use std::path::Path;
use std::sync::atomic::AtomicBool;

use trax_sim::layout::Settings;
use trax_sim::prelude::*;
use trax_sim::runner::run_timed;
use trax_sim::scene::{Scene, ScenePaths};
use trax_sim::timing::config::MachineConfig;
use trax_sim::timing::model::TimingModel;
use trax_sim::timing::report::TimingReport;
use trax_testkit::image_check::Estimate;
use trax_testkit::references::{ReferenceImage, reference_image};

use crate::kernels::{self, PathOptions};

use super::Context;

/// One render: `samples` samples a pixel of a square image of `size` pixels, paths of at most
/// `depth` segments, seed `seed`, what a ray that leaves the scene brings back (`background`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Shot {
    pub size: u32,
    pub samples: u32,
    pub depth: u32,
    pub seed: u64,
    pub background: [f32; 3],
}

impl Shot {
    /// `size²` pixels, `samples` a pixel, depth 8 and the background of `trax render`'s defaults,
    /// seed `seed`.
    pub fn new(size: u32, samples: u32, seed: u64) -> Shot {
        Shot { size, samples, depth: 8, seed, background: Settings::default().background }
    }

    pub fn background(self, background: [f32; 3]) -> Shot {
        Shot { background, ..self }
    }

    pub fn depth(self, depth: u32) -> Shot {
        Shot { depth, ..self }
    }

    pub fn samples(self, samples: u32) -> Shot {
        Shot { samples, ..self }
    }

    pub fn seed(self, seed: u64) -> Shot {
        Shot { seed, ..self }
    }
}

/// What a render gives: the linear image (bottom row first, as TRaX stores it), the run's
/// statistics, and with the timing model its report.
#[derive(Debug)]
pub struct Rendered {
    pub size: u32,
    pub pixels: Vec<Vec3>,
    pub stats: Stats,
    pub timing: Option<TimingReport>,
}

/// Loads a figure's scene (`cornell`, `caustics` or a path relative to the workspace).
pub fn scene(ctx: &Context, scene: &str) -> Result<Scene, String> {
    let model = ctx.scene_path(scene);
    crate::load_scene(&ScenePaths { model, ..Default::default() }).map_err(|e| e.to_string())
}

/// The kernel `name` of `trax steps`, with the path options `options`.
pub fn kernel(name: &str, options: &PathOptions) -> Result<Box<dyn Kernel + Sync>, String> {
    let entry = kernels::find(name).map_err(|e| e.to_string())?;
    options.check_for(&entry).map_err(|e| e.to_string())?;
    Ok(entry.kernel(options))
}

/// Renders `scene` with `kernel` as `shot` says; with `timing`, on that machine's timing model.
pub fn render(
    scene: &Scene,
    kernel: &dyn Kernel,
    shot: Shot,
    timing: Option<&MachineConfig>,
) -> Result<Rendered, String> {
    let settings = Settings {
        width: shot.size,
        height: shot.size,
        num_samples: shot.samples,
        ray_depth: shot.depth,
        background: shot.background,
        ..Settings::default()
    };
    let settings = crate::render::with_heap(settings, kernel).map_err(|e| e.to_string())?;
    let machine = Machine::load(scene, &settings).map_err(|e| e.to_string())?;
    let options = RunOptions { seed: shot.seed, threads: None };
    let (stats, timing) = match timing {
        Some(config) => {
            let mut model = TimingModel::new(config, settings.hardware, true, true, config.memory.size_words);
            let result = run_timed(&machine, kernel, &options, &mut model, None, &AtomicBool::new(false))
                .map_err(|e| e.to_string())?;
            (result.stats, Some(model.report()))
        }
        None => (run(&machine, kernel, &options, None).map_err(|e| e.to_string())?.stats, None),
    };
    Ok(Rendered { size: shot.size, pixels: machine.framebuffer(), stats, timing })
}

/// [`render`] of the kernel named `name` with the default path options.
pub fn render_named(scene: &Scene, name: &str, shot: Shot, timing: Option<&MachineConfig>) -> Result<Rendered, String> {
    render(scene, kernel(name, &PathOptions::default())?.as_ref(), shot, timing)
}

/// A step's reference image by its name (`step05-cornell`, ...): its settings and its
/// converged mean and standard error, read from `steps/STEP/references/` of the workspace.
pub fn reference(ctx: &Context, name: &str) -> Result<(&'static ReferenceImage, Estimate), String> {
    let known = trax_testkit::references::REFERENCES.iter().map(|r| r.name).collect::<Vec<_>>();
    if !known.contains(&name) {
        return Err(format!("no reference image `{name}`; the steps ship {}", known.join(", ")));
    }
    let image = reference_image(name);
    let dir = ctx.workspace.join("steps").join(image.step).join("references");
    let estimate = Estimate::load(&dir, name).map_err(|e| e.to_string())?;
    Ok((image, estimate))
}

/// The scene a reference image was made of, loaded.
pub fn reference_scene(ctx: &Context, image: &ReferenceImage) -> Result<Scene, String> {
    let light = image.light.map(|l| ctx.workspace.join(l));
    let model = ctx.workspace.join(image.model);
    crate::load_scene(&ScenePaths { model, light, ..Default::default() }).map_err(|e| e.to_string())
}

/// The root-mean-square difference of two images over every pixel and channel.
pub fn rmse(a: &[Vec3], b: &[Vec3]) -> f64 {
    trax_testkit::rmse(a, b)
}

/// The relative RMS error of `image` against `reference`: [`rmse`] over the reference's RMS
/// value, so that errors of different scenes and steps compare.
pub fn relative_rmse(image: &[Vec3], reference: &[Vec3]) -> f64 {
    let zero = vec![Vec3::ZERO; reference.len()];
    rmse(image, reference) / rmse(reference, &zero).max(f64::MIN_POSITIVE)
}

/// simtrax's default machine, or the config file `path` (relative to the workspace).
pub fn machine(ctx: &Context, path: Option<&str>) -> Result<MachineConfig, String> {
    match path {
        None => Ok(MachineConfig::default()),
        Some(p) => MachineConfig::from_file(&ctx.workspace.join(Path::new(p))).map_err(|e| e.to_string()),
    }
}
