//! Free caustics (slide 39): in `scenes/caustics/`, a glass sphere focuses the area light onto
//! the floor beneath it. Pure path tracing finds that light by following paths through the
//! glass; the floor there receives several times the light it would without the sphere.
//!
//! The test measures the light arriving at one floor point: the foot of the line from the
//! light's centre through the sphere's centre, the axis of the ball lens. A test kernel
//! traces, from just above that point, cosine-weighted rays into the hemisphere with this
//! step's [`radiance`]: their mean is `E / π`, the point's irradiance over π. Each of the
//! 16 x 16 pixels averages 256 such paths, an independent estimate; the scene with the
//! sphere must be brighter than the scene without it by Welch's one-sided t-test at level
//! 0.01, and by at least half as much again.

#[path = "../../05-kajiya-path-tracing/tests/common/mod.rs"]
mod common;

use common::{ALPHA, Summary};
use glam::Vec3;
use statrs::distribution::{ContinuousCDF, StudentsT};
use step03_orthonormal_basis::Onb;
use step04_hemisphere_sampling::{hemisphere_direction, sample_cosine_hemisphere};
use step06_pure_path_tracing::{KajiyaSettings, radiance, tonemap::luminance};
use trax_sim::layout::Settings;
use trax_sim::prelude::*;
use trax_sim::scene::Scene;

const SIZE: u32 = 16;
const PATHS: u32 = 256;

fn caustics_scene() -> Scene {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenes/caustics");
    load_scene(&ScenePaths { model: format!("{dir}/caustics.obj").into(), view: None, light: None }).unwrap()
}

/// The scene without the triangles of material `name`.
fn without(mut scene: Scene, name: &str) -> Scene {
    let id = scene.materials.iter().position(|m| m.name == name).expect("the material") as u32;
    let before = scene.triangles.len();
    scene.triangles.retain(|t| t.material != id);
    assert!(scene.triangles.len() < before, "no triangle of {name}");
    scene
}

/// The centre of the triangles of material `name` (their vertices' mean).
fn centre_of(scene: &Scene, name: &str) -> Vec3 {
    let id = scene.materials.iter().position(|m| m.name == name).expect("the material") as u32;
    let points: Vec<Vec3> = scene.triangles.iter().filter(|t| t.material == id).flat_map(|t| t.p).collect();
    points.iter().sum::<Vec3>() / points.len() as f32
}

/// Per pixel, the mean luminance of `PATHS` paths leaving `point` upward, cosine-weighted.
fn light_at(scene: &Scene, point: Vec3, seed: u64) -> Summary {
    let settings = Settings { width: SIZE, height: SIZE, num_samples: 1, ray_depth: 8, ..Settings::default() };
    let machine = Machine::load(scene, &settings).unwrap();
    let kernel = |ctx: &mut ThreadContext, px: Pixel| {
        let onb = Onb::from_normal(Vec3::Y);
        let mut sum = Vec3::ZERO;
        for _ in 0..PATHS {
            let dir = hemisphere_direction(&onb, sample_cosine_hemisphere(ctx));
            let ray = Ray::new(point + 0.01 * Vec3::Y, dir, RayKind::Secondary);
            sum += radiance(ctx, &ray, &KajiyaSettings::DEFAULT);
        }
        ctx.image().set(px.i, px.j, sum / PATHS as f32);
    };
    run(&machine, &kernel, &RunOptions { seed, threads: None }, None).unwrap();
    Summary::of(machine.framebuffer().iter().map(|&c| luminance(c) as f64))
}

#[test]
fn the_glass_sphere_focuses_light_under_it() {
    let scene = caustics_scene();
    let light = centre_of(&scene, "light");
    let sphere = centre_of(&scene, "glass");
    // the floor is y = 0: follow the line light -> sphere centre down to it
    let axis = sphere - light;
    let point = light + axis * (light.y / -axis.y);
    assert!(point.y.abs() < 1e-3);
    let with_glass = light_at(&scene, point, 41);
    let no_glass = light_at(&without(scene, "glass"), point, 42);
    let (va, vb) = (with_glass.variance / with_glass.n, no_glass.variance / no_glass.n);
    let t = (with_glass.mean - no_glass.mean) / (va + vb).sqrt();
    let df = (va + vb).powi(2) / (va * va / (with_glass.n - 1.0) + vb * vb / (no_glass.n - 1.0));
    let critical = StudentsT::new(0.0, 1.0, df).unwrap().inverse_cdf(1.0 - ALPHA);
    println!(
        "floor point {point}: E/π with the glass sphere {:.3} ± {:.3}, without {:.3} ± {:.3}; ratio {:.2}; Welch t = {t:.1}, one-sided critical {critical:.2}",
        with_glass.mean,
        with_glass.se(),
        no_glass.mean,
        no_glass.se(),
        with_glass.mean / no_glass.mean
    );
    assert!(t > critical, "no brighter with the glass: t = {t}");
    assert!(
        with_glass.mean > 1.5 * no_glass.mean,
        "the caustic is weak: {} against {}",
        with_glass.mean,
        no_glass.mean
    );
}
