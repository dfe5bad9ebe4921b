//! `trax-sim`: a functional simulator of the TRaX ray-tracing architecture.
//!
//! It lays a scene out in word-addressed global memory exactly as the TRaX loader does
//! ([`layout`]), gives kernels TRaX's intrinsics and typed views built on them
//! ([`context`]), runs a kernel over every pixel on all host cores, deterministically
//! ([`runner`]), counts what the run did ([`stats`]) and writes the image ([`output`]). A timed
//! run ([`runner::run_timed`]) also replays every pixel's accesses and operations on a
//! first-order model of the chip's threads, units and caches ([`timing`]), for simtrax's report.
//! It knows nothing about any lesson: the course's steps are kernels built on it.
//!
//! ```no_run
//! use trax_sim::prelude::*;
//!
//! let scene = load_scene(&ScenePaths { model: "scenes/cornell/cornell.obj".into(), ..Default::default() })?;
//! let machine = Machine::load(&scene, &Settings { width: 64, height: 64, ..Settings::default() })?;
//! let kernel = |ctx: &mut ThreadContext, px: Pixel| {
//!     let (w, h) = (ctx.width() as f32, ctx.height() as f32);
//!     let x = 2.0 * (px.j as f32 - w / 2.0 + 0.5) / w;
//!     let y = 2.0 * (px.i as f32 - h / 2.0 + 0.5) / h;
//!     let ray = ctx.camera().make_ray(x, y);
//!     let c = if ctx.bvh().intersect(&ray).is_some() { Vec3::ONE } else { Vec3::ZERO };
//!     ctx.image().set(px.i, px.j, c);
//! };
//! let result = run(&machine, &kernel, &RunOptions::default(), None)?;
//! println!("{}", result.stats.report());
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

pub mod bvh;
pub mod camera;
pub mod chi2;
pub mod context;
pub mod error;
pub mod layout;
pub mod machine;
pub mod memfile;
pub mod memory;
pub mod output;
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
