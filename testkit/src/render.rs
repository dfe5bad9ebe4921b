//! Rendering a scene in a test.

use glam::Vec3;
use trax_sim::layout::Settings;
use trax_sim::machine::Machine;
use trax_sim::prelude::*;
use trax_sim::scene::Scene;

/// What a test render looks like: image size, samples a pixel, path length, seed. The rest of
/// the settings are trax-sim's defaults (`--epsilon 1e-4`, the default chip).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RenderSpec {
    pub width: u32,
    pub height: u32,
    /// Camera samples a pixel (memory word 17).
    pub samples: u32,
    /// Maximum path length in segments (`--ray-depth`, memory word 16).
    pub depth: u32,
    /// The seed of the `trax_rand` streams.
    pub seed: u64,
}

impl RenderSpec {
    /// A square image of `size x size` pixels, one sample a pixel, depth 1, seed 0.
    pub fn square(size: u32) -> RenderSpec {
        RenderSpec { width: size, height: size, samples: 1, depth: 1, seed: 0 }
    }

    pub fn samples(self, samples: u32) -> RenderSpec {
        RenderSpec { samples, ..self }
    }

    pub fn depth(self, depth: u32) -> RenderSpec {
        RenderSpec { depth, ..self }
    }

    pub fn seed(self, seed: u64) -> RenderSpec {
        RenderSpec { seed, ..self }
    }

    /// The machine settings, with the heap `kernel` asks for.
    pub fn settings(&self, kernel: &dyn Kernel) -> Settings {
        let mut settings = Settings {
            width: self.width,
            height: self.height,
            num_samples: self.samples,
            ray_depth: self.depth,
            ..Settings::default()
        };
        settings.heap_words = u32::try_from(kernel.heap_words(&settings)).expect("a test's heap fits in memory");
        settings
    }
}

/// Renders `scene` with `kernel` as `spec` says; returns the framebuffer (row-major, row 0 at the
/// bottom, as TRaX stores it) and the run's statistics. Panics with the loader's or the run's
/// error: in a test, a scene that does not load is a broken test.
pub fn render(scene: &Scene, spec: &RenderSpec, kernel: &dyn Kernel) -> (Vec<Vec3>, Stats) {
    let machine = Machine::load(scene, &spec.settings(kernel)).unwrap_or_else(|e| panic!("loading the scene: {e}"));
    render_machine(&machine, spec.seed, kernel)
}

/// Runs `kernel` on a machine already loaded (when a test looks at memory too), with `seed`.
pub fn render_machine(machine: &Machine, seed: u64, kernel: &dyn Kernel) -> (Vec<Vec3>, Stats) {
    let result = run(machine, kernel, &RunOptions { seed, threads: None }, None)
        .unwrap_or_else(|e| panic!("running the kernel: {e}"));
    (machine.framebuffer(), result.stats)
}
