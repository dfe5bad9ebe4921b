//! `trax-sim`: a functional simulator of the TRaX ray-tracing architecture.
//!
//! It lays a scene out in word-addressed global memory exactly as the TRaX loader does
//! ([`layout`]), gives kernels TRaX's intrinsics and typed views built on them
//! ([`context`]), runs a kernel over every pixel on all host cores, deterministically
//! ([`runner`]), counts what the run did ([`stats`]) and writes the image ([`output`]) and, as
//! simtrax's `--write-mem-file` does, the memory image ([`memfile`]). A timed
//! run ([`runner::run_timed`]) also replays every pixel's accesses and operations on a
//! first-order model of the chip's threads, units and caches ([`timing`]), for simtrax's report.
//! It knows nothing about any lesson: the course's steps are kernels built on it.
//!
//! ```no_run
//! use trax_sim::prelude::*;
//!
//! let scene = load_scene(&ScenePaths { model: "scenes/cornell/cornell.obj".into(), ..Default::default() })?;
//! let machine = Machine::load(&scene, &Settings { width: 64, height: 64, ..Settings::default() })?;
//! // Every pixel shoots one ray through a random point of the whole image plane ([-1, 1] in x
//! // and y) and keeps whether it hit the scene: the share of white pixels, like the count in
//! // kernel slot 0, estimates how much of the view the scene covers.
//! let kernel = |ctx: &mut ThreadContext, px: Pixel| {
//!     let (x, y) = (2.0 * ctx.trax_rand() - 1.0, 2.0 * ctx.trax_rand() - 1.0);
//!     let ray = ctx.camera().make_ray(x, y);
//!     let hit = ctx.bvh().intersect(&ray).is_some();
//!     ctx.count(0, hit as u64);
//!     ctx.image().set(px.i, px.j, if hit { Vec3::ONE } else { Vec3::ZERO });
//! };
//! let result = run(&machine, &kernel, &RunOptions::default(), None)?;
//! println!("{}", result.stats.report());
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

pub mod bvh;
pub mod camera;
pub mod context;
pub mod error;
pub mod layout;
pub mod machine;
pub mod memfile;
pub mod memory;
pub mod output;
pub mod panics;
pub mod ray;
pub mod rng;
pub mod runner;
pub mod scene;
pub mod stats;
pub mod timing;

/// What a kernel or a front end usually needs.
pub mod prelude {
    pub use crate::context::{Light, Material, Pixel, ThreadContext, invsqrt, max, min};
    pub use crate::layout::{Hardware, Settings};
    pub use crate::machine::Machine;
    pub use crate::ray::{Hit, Ray, RayKind};
    pub use crate::rng::Uniform;
    pub use crate::runner::{Kernel, RunOptions, RunResult, run, run_cancellable};
    pub use crate::scene::{ScenePaths, load_scene};
    pub use crate::stats::Stats;
    pub use crate::trax_printf;
    pub use glam::Vec3;
}
