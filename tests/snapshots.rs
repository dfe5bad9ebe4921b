//! Snapshot tests of the diagnostic kernels on the Cornell box: the exact statistics of a
//! small render, and a coarse picture of the image. A change to the loader, the BVH or a
//! kernel shows up here as a reviewed diff (`cargo insta review`).

use trax_course::render::{RenderArgs, render};

fn small_render(step: &str, name: &str) -> trax_course::render::Rendered {
    let dir = std::env::temp_dir().join(format!("trax-snapshots-{}-{name}", std::process::id()));
    let args = RenderArgs {
        width: 24,
        height: 24,
        num_samples: 2,
        step: Some(step.into()),
        threads: Some(2),
        quiet: true,
        output_prefix: dir.join("out"),
        ..RenderArgs::default()
    };
    let r = render(&args).unwrap();
    std::fs::remove_dir_all(&dir).unwrap();
    r
}

/// The image as characters, top row first: ' ' dark to '@' bright (by luminance).
fn ascii(r: &trax_course::render::Rendered) -> String {
    let ramp: Vec<char> = " .:-=+*#%@".chars().collect();
    let (w, h) = (r.machine.width() as usize, r.machine.height() as usize);
    let fb = r.machine.framebuffer();
    let mut s = String::new();
    for i in (0..h).rev() {
        for j in 0..w {
            let c = fb[i * w + j].clamp(glam::Vec3::ZERO, glam::Vec3::ONE);
            let y = 0.2126 * c.x + 0.7152 * c.y + 0.0722 * c.z;
            s.push(ramp[((y * (ramp.len() - 1) as f32).round() as usize).min(ramp.len() - 1)]);
        }
        s.push('\n');
    }
    s
}

#[test]
fn eyelight_cornell() {
    let r = small_render("eyelight", "eyelight");
    insta::assert_snapshot!("eyelight_stats", r.result.stats.report());
    insta::assert_snapshot!("eyelight_image", ascii(&r));
}

#[test]
fn normals_cornell() {
    let r = small_render("normals", "normals");
    insta::assert_snapshot!("normals_image", ascii(&r));
}
