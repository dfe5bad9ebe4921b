//! Scenes built in code, for tests.
#![allow(dead_code)]

use glam::Vec3;
use trax_sim::prelude::{Pixel, Ray, ThreadContext};
use trax_sim::scene::{Material, PointLight, Scene, SceneTriangle, View};

/// A material with the given diffuse colour.
pub fn material(name: &str, kd: Vec3, emission: Vec3) -> Material {
    Material { name: name.into(), illum: 2, ka: Vec3::ZERO, kd, ks: Vec3::ZERO, emission, ni: 1.5 }
}

/// A camera at the origin looking down -z.
pub fn view() -> View {
    View {
        eye: Vec3::ZERO,
        gaze: Vec3::NEG_Z,
        up: Vec3::Y,
        aperture: 0.0,
        left: -1.0,
        right: 1.0,
        bottom: -1.0,
        top: 1.0,
        distance: 1.0,
    }
}

/// A scene of bare triangles (all material 0) and one white material.
pub fn scene(triangles: &[[Vec3; 3]]) -> Scene {
    Scene {
        triangles: triangles.iter().map(|&p| SceneTriangle { p, n: None, uv: None, material: 0 }).collect(),
        materials: vec![material("white", Vec3::splat(0.5), Vec3::ZERO)],
        view: view(),
        light: PointLight { position: Vec3::new(0.0, 5.0, 0.0), intensity: Vec3::splat(10.0) },
        model_path: "in-memory".into(),
        view_path: None,
        light_path: None,
        degenerate_triangles: 0,
        warnings: vec![],
    }
}

/// A small deterministic generator for test geometry (SplitMix64).
pub struct TestRng(pub u64);

impl TestRng {
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E3779B97F4A7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58476D1CE4E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D049BB133111EB);
        z ^ (z >> 31)
    }
    pub fn f32(&mut self) -> f32 {
        (self.next_u64() >> 40) as f32 / (1u64 << 24) as f32
    }
    pub fn range(&mut self, lo: f32, hi: f32) -> f32 {
        lo + (hi - lo) * self.f32()
    }
    pub fn vec3(&mut self, lo: f32, hi: f32) -> Vec3 {
        Vec3::new(self.range(lo, hi), self.range(lo, hi), self.range(lo, hi))
    }
}

/// Jittered camera rays, a random bounce and a shadow ray: every source of variation and every
/// kind of access.
pub fn noisy_kernel(ctx: &mut ThreadContext, px: Pixel) {
    let (w, h) = (ctx.width() as f32, ctx.height() as f32);
    let mut sum = Vec3::ZERO;
    let n = ctx.num_samples();
    for _ in 0..n {
        let x = 2.0 * (px.j as f32 + ctx.trax_rand() - w / 2.0) / w;
        let y = 2.0 * (px.i as f32 + ctx.trax_rand() - h / 2.0) / h;
        let ray = ctx.camera().make_ray(x, y);
        if let Some(hit) = ctx.bvh().intersect(&ray) {
            let p = ray.at(hit.t);
            let light = ctx.light();
            let lit = !ctx.bvh().occluded(&Ray::shadow_to(p, light.position, 1e-3));
            let d = Vec3::new(ctx.trax_rand() - 0.5, ctx.trax_rand() - 0.5, ctx.trax_rand() - 0.5);
            let bounce = ctx.bvh().intersect(&Ray::secondary(p, d, 1e-3)).map_or(0.0, |b| b.t);
            sum += ctx.material(hit.material).kd * (lit as u32 as f32 + bounce * 1e-3);
        }
    }
    ctx.image().set(px.i, px.j, sum / n as f32);
}
