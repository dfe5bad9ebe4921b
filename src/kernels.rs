//! The kernels `trax render --step` can run: the course's steps, in lecture order, and two
//! diagnostics that need no lesson.

use clap::Args;
use step06_pure_path_tracing::tonemap::ToneMapKind;
use trax_sim::layout::Settings;
use trax_sim::prelude::*;
use trax_sim::scene::Scene;

use crate::error::{Error, Result};

/// How the path-tracing steps end and branch their paths (flags of `render` and `bench`).
#[derive(Args, Debug, Clone, Copy, PartialEq)]
pub struct PathOptions {
    /// Path tracing: Russian roulette from this many path segments on (unbiased)
    #[arg(long, default_value_t = 5, value_name = "SEGMENTS")]
    pub roulette_from: u32,
    /// Path tracing: no Russian roulette (paths end at --ray-depth only)
    #[arg(long)]
    pub no_roulette: bool,
    /// Path tracing: end a path once its attenuation falls below this (biased: loses energy)
    #[arg(long, value_name = "X")]
    pub min_attenuation: Option<f32>,
    /// Kajiya path tracing (step 05): GI rays at the first hit point, each continuing its own path
    #[arg(long, default_value_t = 1, value_name = "N")]
    pub gi_rays: u32,
}

impl Default for PathOptions {
    fn default() -> Self {
        PathOptions { roulette_from: 5, no_roulette: false, min_attenuation: None, gi_rays: 1 }
    }
}

impl PathOptions {
    /// Checks the values (before anything is rendered).
    pub fn validate(&self) -> Result<()> {
        if self.gi_rays == 0 || self.gi_rays > 1 << 16 {
            return Err(Error::usage(format!("--gi-rays {} is out of range: 1 to {}", self.gi_rays, 1 << 16)));
        }
        if let Some(x) = self.min_attenuation
            && !(x.is_finite() && (0.0..1.0).contains(&x))
        {
            return Err(Error::usage(format!("--min-attenuation {x} is out of range: a number in [0, 1)")));
        }
        Ok(())
    }
}

/// The kernel that branches paths at the first hit (`--gi-rays`).
const GI_RAYS_KERNEL: &str = "kajiya-path-tracing";

impl PathOptions {
    /// Checks that the options mean something for `entry`: `--gi-rays` is step 05's alone, and
    /// another kernel would ignore it silently.
    pub fn check_for(&self, entry: &Entry) -> Result<()> {
        if self.gi_rays != 1 && entry.name != GI_RAYS_KERNEL {
            return Err(Error::usage(format!(
                "--gi-rays {}: only step 05 ({GI_RAYS_KERNEL}) branches its paths at the first hit; '{}' traces one path a sample",
                self.gi_rays, entry.name
            )));
        }
        Ok(())
    }
}

/// Where an entry's kernel comes from.
#[derive(Clone, Copy)]
pub enum Source {
    /// A kernel with nothing to set.
    Fixed(&'static (dyn Kernel + Sync)),
    /// A kernel built from the path options.
    Configured(fn(&PathOptions) -> Box<dyn Kernel + Sync>),
}

/// A kernel the front end can run.
pub struct Entry {
    /// Lesson number (`--step 1`); diagnostics have none.
    pub number: Option<u32>,
    /// `--step NAME`.
    pub name: &'static str,
    pub summary: &'static str,
    pub source: Source,
    /// How `trax render` tone maps this kernel's PNG unless `--tonemap` says otherwise.
    pub tonemap: ToneMapKind,
    /// The kernel sees every surface as Lambertian with its diffuse colour `Kd`, and a path
    /// ends at a surface of `Kd` 0: mirrors and glass (MTL `illum` 3 to 7, `Kd 0`) come out
    /// black. `trax render` warns when the scene has such surfaces ([`Entry::scene_warnings`]).
    pub diffuse_only: bool,
}

/// A fixed kernel behind a box, so both sources look alike to the runner.
struct Shared(&'static (dyn Kernel + Sync));

impl Kernel for Shared {
    fn shade(&self, ctx: &mut ThreadContext<'_>, pixel: Pixel) {
        self.0.shade(ctx, pixel)
    }
    fn passes(&self) -> usize {
        self.0.passes()
    }
    fn shade_pass(&self, ctx: &mut ThreadContext<'_>, pixel: Pixel, pass: usize) {
        self.0.shade_pass(ctx, pixel, pass)
    }
    fn heap_words(&self, settings: &Settings) -> u64 {
        self.0.heap_words(settings)
    }
    fn report(&self, stats: &Stats) -> Option<String> {
        self.0.report(stats)
    }
}

impl Entry {
    /// How messages name the kernel: "step 04 (hemisphere-sampling)", or "the 'normals' kernel".
    pub fn label(&self) -> String {
        match self.number {
            Some(n) => format!("step {n:02} ({})", self.name),
            None => format!("the '{}' kernel", self.name),
        }
    }

    /// The kernel, set up with `options` if it takes any.
    pub fn kernel(&self, options: &PathOptions) -> Box<dyn Kernel + Sync> {
        match self.source {
            Source::Fixed(k) => Box::new(Shared(k)),
            Source::Configured(make) => make(options),
        }
    }

    /// What the user should know before this kernel renders `scene`: for a
    /// [`diffuse_only`](Entry::diffuse_only) kernel, the materials that it renders black
    /// although they are not (a `Kd` of 0 without emission, on some triangle: mirrors, glass).
    pub fn scene_warnings(&self, scene: &Scene) -> Vec<String> {
        if !self.diffuse_only {
            return Vec::new();
        }
        let mut used = vec![false; scene.materials.len()];
        for t in &scene.triangles {
            if let Some(u) = used.get_mut(t.material as usize) {
                *u = true;
            }
        }
        let black: Vec<String> = scene
            .materials
            .iter()
            .zip(&used)
            .filter(|(m, used)| **used && m.kd.max_element() <= 0.0 && m.emission.max_element() <= 0.0)
            .map(|(m, _)| format!("'{}' (illum {})", m.name, m.illum))
            .collect();
        if black.is_empty() {
            return Vec::new();
        }
        vec![format!(
            "{}: '{}' treats every surface as diffuse, and {} {} Kd 0: {} black, paths that reach {} end there. \
             Step 06 (--step 6, pure-path-tracing) renders mirrors and glass",
            scene.model_path.display(),
            self.name,
            black.join(", "),
            if black.len() == 1 { "has" } else { "have" },
            if black.len() == 1 { "it renders" } else { "they render" },
            if black.len() == 1 { "it" } else { "them" },
        )]
    }
}

/// Every kernel, diagnostics first, then the steps in lecture order.
pub fn all() -> Vec<Entry> {
    vec![
        Entry {
            number: None,
            name: "normals",
            summary: "diagnostic: the surface normal at the first hit, as a colour",
            source: Source::Fixed(&normals),
            tonemap: ToneMapKind::Clamp,
            diffuse_only: false,
        },
        Entry {
            number: None,
            name: "eyelight",
            summary: "diagnostic: diffuse colour lit from the eye, plus emission",
            source: Source::Fixed(&eyelight),
            tonemap: ToneMapKind::Clamp,
            diffuse_only: false,
        },
        Entry {
            number: Some(1),
            name: "pixel-sampling",
            summary: "one random sample in each pixel; direct light, hard shadows, constant ambient",
            source: Source::Fixed(&step01_pixel_sampling::kernel),
            tonemap: ToneMapKind::Clamp,
            diffuse_only: false,
        },
        Entry {
            number: Some(2),
            name: "box-filter",
            summary: "--num-samples random samples a pixel, averaged (box filter)",
            source: Source::Fixed(&step02_box_filter::kernel),
            tonemap: ToneMapKind::Clamp,
            diffuse_only: false,
        },
        Entry {
            number: None,
            name: "jittered",
            summary: "step 02 with jittered samples: floor(sqrt(N))² strata, one sample in each",
            source: Source::Fixed(&step02_box_filter::kernel_jittered),
            tonemap: ToneMapKind::Clamp,
            diffuse_only: false,
        },
        Entry {
            number: None,
            name: "tent-filter",
            summary: "step 02's extra credit: samples splatted with a tent filter of radius 1 pixel",
            source: Source::Fixed(&step02_box_filter::TENT),
            tonemap: ToneMapKind::Clamp,
            diffuse_only: false,
        },
        Entry {
            number: None,
            name: "gaussian-filter",
            summary: "step 02's extra credit: samples splatted with a Gaussian (radius 1.5, sigma 0.5)",
            source: Source::Fixed(&step02_box_filter::GAUSSIAN),
            tonemap: ToneMapKind::Clamp,
            diffuse_only: false,
        },
        Entry {
            number: Some(3),
            name: "orthonormal-basis",
            summary: "the tangent X of the basis built on each hit's normal, as a colour",
            source: Source::Fixed(&step03_orthonormal_basis::kernel),
            tonemap: ToneMapKind::Clamp,
            diffuse_only: false,
        },
        Entry {
            number: None,
            name: "orthonormal-basis-y",
            summary: "step 03's bitangent Y as a colour",
            source: Source::Fixed(&step03_orthonormal_basis::kernel_y),
            tonemap: ToneMapKind::Clamp,
            diffuse_only: false,
        },
        Entry {
            number: Some(4),
            name: "hemisphere-sampling",
            summary: "ambient occlusion: each hit point's visibility of its surroundings as grey, from cosine-weighted hemisphere samples",
            source: Source::Fixed(&step04_hemisphere_sampling::COSINE),
            tonemap: ToneMapKind::Clamp,
            diffuse_only: false,
        },
        Entry {
            number: None,
            name: "ambient-occlusion-uniform",
            summary: "step 04 with uniform hemisphere samples (same mean, more noise)",
            source: Source::Fixed(&step04_hemisphere_sampling::UNIFORM),
            tonemap: ToneMapKind::Clamp,
            diffuse_only: false,
        },
        Entry {
            number: Some(5),
            name: "kajiya-path-tracing",
            summary: "Kajiya path tracing: cosine-weighted bounces, direct light from one random light at every vertex; diffuse surfaces only: mirrors and glass (Kd 0) render black",
            source: Source::Configured(kajiya),
            tonemap: ToneMapKind::Clamp,
            diffuse_only: true,
        },
        Entry {
            number: Some(6),
            name: "pure-path-tracing",
            summary: "pure path tracing: emission from materials only; mirrors and glass; caustics for free",
            source: Source::Configured(pure),
            tonemap: ToneMapKind::Reinhard,
            diffuse_only: false,
        },
    ]
}

/// How paths end, from the path options.
fn termination_settings(o: &PathOptions) -> step05_kajiya_path_tracing::KajiyaSettings {
    step05_kajiya_path_tracing::KajiyaSettings {
        min_attenuation: o.min_attenuation,
        roulette_from: (!o.no_roulette).then_some(o.roulette_from),
        gi_rays: o.gi_rays,
    }
}

/// Step 06's kernel with the path options.
fn pure(o: &PathOptions) -> Box<dyn Kernel + Sync> {
    Box::new(step06_pure_path_tracing::PurePathTracer { settings: termination_settings(o) })
}

/// Step 05's kernel with the path options.
fn kajiya(o: &PathOptions) -> Box<dyn Kernel + Sync> {
    Box::new(step05_kajiya_path_tracing::Kajiya { settings: termination_settings(o) })
}

/// The most advanced kernel available: the step with the highest number, or the eye-light
/// diagnostic if there is none.
pub fn default_entry() -> Entry {
    let mut all = all();
    match all.iter().enumerate().filter_map(|(k, e)| e.number.map(|n| (n, k))).max() {
        Some((_, k)) => all.swap_remove(k),
        None => all.swap_remove(all.iter().position(|e| e.name == "eyelight").expect("the eye-light diagnostic")),
    }
}

/// Finds a kernel by lesson number or name.
pub fn find(key: &str) -> Result<Entry> {
    let key = key.trim();
    let number: Option<u32> = key.parse().ok();
    all()
        .into_iter()
        .find(|e| e.name == key || (number.is_some() && e.number == number))
        .ok_or_else(|| Error::usage(format!("no kernel '{key}'; available: {}", names().join(", "))))
}

/// "1 (pixel-sampling)", "eyelight", ... for messages.
pub fn names() -> Vec<String> {
    all()
        .iter()
        .map(|e| match e.number {
            Some(n) => format!("{n} ({})", e.name),
            None => e.name.to_string(),
        })
        .collect()
}

/// Runs `shade` on `--num-samples` rays through the pixel centre and stores the mean. The
/// diagnostics do no anti-aliasing (that is step 01's lesson); repeating the ray only gives
/// the benchmark a workload that grows with the sample count.
fn centre_rays(ctx: &mut ThreadContext, px: Pixel, shade: fn(&mut ThreadContext, &Ray, Option<Hit>) -> Vec3) {
    // the camera-plane point of the pixel's centre, as step 01 maps it
    let (x, y) = step01_pixel_sampling::pixel_centre(px.i, px.j, ctx.width() as u32, ctx.height() as u32);
    let n = ctx.num_samples();
    let mut sum = Vec3::ZERO;
    for _ in 0..n {
        let ray = ctx.camera().make_ray(x, y);
        let hit = ctx.bvh().intersect(&ray);
        sum += shade(ctx, &ray, hit);
    }
    ctx.image().set(px.i, px.j, sum / n as f32);
}

/// The normal facing the ray.
fn facing(normal: Vec3, ray: &Ray) -> Vec3 {
    if normal.dot(ray.dir) > 0.0 { -normal } else { normal }
}

fn normals(ctx: &mut ThreadContext, px: Pixel) {
    centre_rays(ctx, px, |ctx, ray, hit| match hit {
        Some(h) => facing(h.normal, ray) * 0.5 + Vec3::splat(0.5),
        None => ctx.background(),
    });
}

fn eyelight(ctx: &mut ThreadContext, px: Pixel) {
    centre_rays(ctx, px, |ctx, ray, hit| match hit {
        Some(h) => {
            let m = ctx.material(h.material);
            let cos = facing(h.normal, ray).dot(-ray.dir.normalize()).max(0.0);
            m.kd * cos + m.emission
        }
        None => ctx.background(),
    });
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::course::manifest::Course;

    /// The registry runs what the course manifest says each step renders with: the step's own
    /// kernel under its number, its variants after it, nothing the manifest does not list but
    /// the two diagnostics.
    #[test]
    fn the_registry_holds_the_kernels_of_the_course_manifest() {
        let course = Course::load(std::path::Path::new(env!("CARGO_MANIFEST_DIR"))).unwrap();
        let all = all();
        for step in &course.steps {
            let own = all.iter().find(|e| e.name == step.kernels[0]).unwrap_or_else(|| {
                panic!("step {}: its kernel {} is not in the registry (src/kernels.rs)", step.number, step.kernels[0])
            });
            assert_eq!(own.number, Some(step.number), "{} is step {}'s own kernel", own.name, step.number);
            for variant in &step.kernels[1..] {
                let entry = all.iter().find(|e| e.name == *variant).unwrap_or_else(|| {
                    panic!("step {}: its kernel {variant} is not in the registry (src/kernels.rs)", step.number)
                });
                assert_eq!(entry.number, None, "{variant} is a variant: --step takes it by name");
            }
        }
        let listed: Vec<&str> = course.steps.iter().flat_map(|s| s.kernels.iter().map(String::as_str)).collect();
        let registered: Vec<&str> =
            all.iter().map(|e| e.name).filter(|n| !["normals", "eyelight"].contains(n)).collect();
        assert_eq!(registered, listed, "the registry's step kernels, in order, are the manifest's");
    }
}
