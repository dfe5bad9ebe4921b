//! Two estimators, one image: step 05 (next-event estimation) and step 06 (pure path tracing)
//! render the Cornell box lit by its area light alone. On Lambertian surfaces both are unbiased
//! estimates of the same radiance with paths of the same maximum length, so the two images may
//! differ by noise only.
//!
//! The test compares them block by block: 32 x 32 pixels in 16 blocks of 8 x 8. In a block, the
//! differences of the two images' pixels are 64 independent estimates of 0; a one-sample
//! t-test on them at level 0.01 / 16 (Bonferroni: level 0.01 for the whole image) must not
//! reject. The pixels of step 06 take 1,024 samples, those of step 05 64.

#[path = "../../05-kajiya-path-tracing/tests/common/mod.rs"]
mod common;

use common::{Summary, render};
use glam::Vec3;
use statrs::distribution::{ContinuousCDF, StudentsT};
use step05_kajiya_path_tracing::Kajiya;
use step06_pure_path_tracing::{KajiyaSettings, PurePathTracer};
use trax_sim::prelude::*;
use trax_sim::scene::Scene;

const SIZE: u32 = 32;
const BLOCK: u32 = 8;
const BLOCKS: u32 = (SIZE / BLOCK) * (SIZE / BLOCK);
const ALPHA: f64 = 0.01;

fn cornell_area_light() -> Scene {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenes/cornell");
    load_scene(&ScenePaths {
        model: format!("{dir}/cornell.obj").into(),
        view: None,
        light: Some(format!("{dir}/area-only.light").into()),
    })
    .unwrap()
}

/// The largest |t| over the blocks, and the blocks' t values.
fn block_t(a: &[Vec3], b: &[Vec3]) -> (f64, Vec<f64>) {
    let mut ts = Vec::new();
    for bi in 0..SIZE / BLOCK {
        for bj in 0..SIZE / BLOCK {
            let mut d = Vec::new();
            for i in bi * BLOCK..(bi + 1) * BLOCK {
                for j in bj * BLOCK..(bj + 1) * BLOCK {
                    let p = (i * SIZE + j) as usize;
                    // luminance: one number a pixel, all three channels weighed
                    let (x, y) = (a[p].as_dvec3(), b[p].as_dvec3());
                    d.push(0.2126 * (x.x - y.x) + 0.7152 * (x.y - y.y) + 0.0722 * (x.z - y.z));
                }
            }
            let s = Summary::of(d);
            ts.push(s.mean / s.se());
        }
    }
    (ts.iter().fold(0.0, |m: f64, t| m.max(t.abs())), ts)
}

#[test]
fn kajiya_and_pure_path_tracing_agree_block_by_block() {
    let scene = cornell_area_light();
    let settings = KajiyaSettings::DEFAULT;
    let depth = 8;
    let (kajiya, _) = render(&scene, SIZE, 64, depth, &Kajiya { settings }, 31);
    let (pure, stats) = render(&scene, SIZE, 1024, depth, &PurePathTracer { settings }, 32);
    let df = (BLOCK * BLOCK - 1) as f64;
    let critical = StudentsT::new(0.0, 1.0, df).unwrap().inverse_cdf(1.0 - ALPHA / BLOCKS as f64 / 2.0);
    let (worst, ts) = block_t(&kajiya, &pure);
    let mean = |fb: &[Vec3]| fb.iter().map(|c| c.as_dvec3().element_sum()).sum::<f64>() / (3 * fb.len()) as f64;
    println!(
        "image means: step 05 {:.4}, step 06 {:.4}; block t values {:?}; largest |t| {worst:.2}, critical {critical:.2}",
        mean(&kajiya),
        mean(&pure),
        ts.iter().map(|t| format!("{t:.2}")).collect::<Vec<_>>()
    );
    assert!(worst < critical, "a block differs: |t| = {worst} > {critical}");
    print!("{}", step06_pure_path_tracing::PathCounters::report(&stats));

    // The test can tell a different image apart: step 05 with paths of at most 3 segments
    // (no light after the second bounce) is rejected.
    let (short, _) = render(&scene, SIZE, 64, 3, &Kajiya { settings }, 33);
    let (worst_short, _) = block_t(&short, &pure);
    println!("step 05 at depth 3 against step 06 at depth 8: largest |t| {worst_short:.2}");
    assert!(worst_short > critical, "a darker image passed: |t| = {worst_short}");
}
