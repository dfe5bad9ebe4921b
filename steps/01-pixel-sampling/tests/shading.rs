//! Step 01's shading against answers worked out by hand: a point light above a floor.

use glam::Vec3;
use step01_pixel_sampling::{AMBIENT, kernel};
use trax_sim::layout::Settings;
use trax_sim::machine::Machine;
use trax_sim::prelude::*;
use trax_sim::scene::{Material, PointLight, Scene, SceneTriangle, View};

const KD: f32 = 0.5;

/// A 20x20 floor at y = 0 (material 0), optionally a small blocker at y = 0.5 over the
/// origin, a light of intensity 2 at (0, 1, 0), and a camera at (0, 3, 0) looking down.
fn scene(blocker: bool) -> Scene {
    let mut triangles = SceneTriangle::floor(Vec3::new(0.0, 0.0, 0.0), 10.0, 0).to_vec();
    if blocker {
        // a small square right under the light, seen from below
        triangles.extend(SceneTriangle::floor(Vec3::new(0.0, 0.5, 0.0), 0.3, 0));
    }
    let material = Material { kd: Vec3::splat(KD), ..Material::default_grey() };
    Scene::in_memory(
        triangles,
        vec![material],
        View::pinhole(Vec3::new(0.0, 3.0, 0.0), Vec3::NEG_Y, Vec3::Z, 1.0),
        PointLight { position: Vec3::new(0.0, 1.0, 0.0), intensity: Vec3::splat(2.0) },
    )
}

fn render(scene: &Scene, size: u32) -> Vec<Vec3> {
    let m = Machine::load(scene, &Settings { width: size, height: size, ..Settings::default() }).unwrap();
    run(&m, &kernel, &RunOptions { seed: 3, threads: None }, None).unwrap();
    m.framebuffer()
}

#[test]
fn lambert_with_inverse_square_falloff() {
    // 201x201, the camera sees x, z in [-3, 3]; pixels are 0.03 wide on the floor
    let size = 201;
    let fb = render(&scene(false), size);
    let at = |i: u32, j: u32| fb[(i * size + j) as usize];
    // the centre pixel sees the floor under the light: d = 1, cos = 1
    let expected = KD / std::f32::consts::PI * 2.0 + AMBIENT * KD;
    assert!((at(100, 100).x - expected).abs() < 2e-3, "{} vs {expected}", at(100, 100).x);
    // a pixel about 1.5 units off to the side: d² = 1 + r², cos = 1 / d
    let (i, j) = (100, 150);
    let c = at(i, j).x;
    // the sample lies somewhere in the pixel: bound the answer over the pixel's extent
    let floor_r = |jj: f32| 3.0 * (2.0 * (jj - size as f32 / 2.0) / size as f32).abs();
    let radiance = |r: f32| KD / std::f32::consts::PI * 2.0 / (1.0 + r * r).powf(1.5) + AMBIENT * KD;
    let (lo, hi) = (radiance(floor_r(j as f32 + 1.0)), radiance(floor_r(j as f32)));
    assert!(lo <= c && c <= hi, "{c} not in [{lo}, {hi}]");
    // grey material: all channels alike
    assert_eq!(at(i, j).x, at(i, j).z);
}

#[test]
fn a_blocker_casts_a_hard_shadow() {
    let size = 101;
    let fb = render(&scene(true), size);
    let at = |i: u32, j: u32| fb[(i * size + j) as usize];
    // the camera, above the blocker, sees its top under the centre pixel: lit from 0.5 away
    let top = KD / std::f32::consts::PI * 2.0 / 0.25 + AMBIENT * KD;
    assert!((at(50, 50).x - top).abs() < 5e-3, "{} vs {top}", at(50, 50).x);
    // just outside the blocker's image, the floor is in its shadow: ambient only.
    // The blocker spans |x| < 0.3 at height 0.5; its shadow on the floor from a light at
    // height 1 spans |x| < 0.6; the camera at height 3 sees floor |x| = 0.45 at image x = 0.15
    let j = (size as f32 * (0.15 + 1.0) / 2.0) as u32;
    assert_eq!(at(50, j).x, AMBIENT * KD, "pixel ({}, {j})", 50);
}
