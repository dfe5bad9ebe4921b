//! Snapshot tests of every kernel `trax render --step` offers, on the Cornell box.
//!
//! Each kernel renders 64x64 at 4 samples a pixel with seed 1. Two snapshots per kernel, in
//! `tests/snapshots/`: a text digest (size, per-channel mean, an 8x8 grid of mean luminance,
//! the functional counters) that shows in a review what changed, and the PNG itself.
//! A change to the loader, the BVH, the sampling or a kernel fails here until the new
//! snapshots are reviewed and accepted: `cargo insta review` (with `cargo-insta`), or run the
//! tests with `INSTA_UPDATE=always` and inspect the diff in git. With `CI=true` a missing or
//! changed snapshot fails.

use std::fmt::Write as _;

use trax_course::kernels;
use trax_course::render::{RenderArgs, Rendered, render};

const SIZE: u32 = 64;
const GRID: usize = 8;

fn small_render(step: &str) -> (Rendered, Vec<u8>) {
    let dir = std::env::temp_dir().join(format!("trax-snapshots-{}-{step}", std::process::id()));
    let args = RenderArgs {
        width: SIZE,
        height: SIZE,
        num_samples: 4,
        seed: 1,
        step: Some(step.into()),
        threads: Some(2),
        quiet: true,
        output_prefix: dir.join("out"),
        ..RenderArgs::default()
    };
    let r = render(&args).unwrap();
    let png = std::fs::read(&r.png).unwrap();
    std::fs::remove_dir_all(&dir).unwrap();
    (r, png)
}

/// Size, mean colour, a coarse luminance grid (top row first) and the counters.
fn digest(r: &Rendered) -> String {
    let (w, h) = (r.machine.width() as usize, r.machine.height() as usize);
    let fb = r.machine.framebuffer();
    let mean = fb.iter().fold(glam::DVec3::ZERO, |s, c| s + c.as_dvec3()) / fb.len() as f64;
    let mut s = format!("kernel {}\nsize {w}x{h}\nmean {:.4} {:.4} {:.4}\n", r.kernel, mean.x, mean.y, mean.z);
    s += "luminance, 8x8 cells, top row first:\n";
    let (cw, ch) = (w / GRID, h / GRID);
    for gi in (0..GRID).rev() {
        for gj in 0..GRID {
            let mut y = 0.0f64;
            for i in gi * ch..(gi + 1) * ch {
                for j in gj * cw..(gj + 1) * cw {
                    let c = fb[i * w + j].as_dvec3();
                    y += 0.2126 * c.x + 0.7152 * c.y + 0.0722 * c.z;
                }
            }
            let _ = write!(s, " {:6.3}", y / (cw * ch) as f64);
        }
        s.push('\n');
    }
    s + &r.result.stats.report() + r.report.as_deref().unwrap_or("")
}

#[test]
fn every_kernel_on_the_cornell_box() {
    for entry in kernels::all() {
        let (r, png) = small_render(entry.name);
        insta::assert_snapshot!(format!("{}_digest", entry.name), digest(&r));
        insta::assert_binary_snapshot!(format!("{}.png", entry.name).as_str(), png);
    }
}
