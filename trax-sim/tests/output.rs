//! Image output: the PNG is clamped, sRGB-encoded and the right way up; the EXR keeps the
//! linear, unclamped framebuffer.

mod common;

use glam::Vec3;
use trax_sim::layout::Settings;
use trax_sim::machine::Machine;
use trax_sim::output::{to_display_byte, write_exr, write_png};
use trax_sim::prelude::*;

#[test]
fn png_is_clamped_srgb_top_row_first_and_exr_is_linear() {
    let scene = common::scene(&[[Vec3::ZERO, Vec3::X, Vec3::Y]]);
    let (w, h) = (5u32, 3u32);
    let machine = Machine::load(&scene, &Settings { width: w, height: h, ..Settings::default() }).unwrap();
    // row 0 (the bottom) is bright red beyond 1, the others a grey ramp by column
    let kernel = |ctx: &mut ThreadContext, px: Pixel| {
        let c = if px.i == 0 { Vec3::new(2.5, 0.0, 0.0) } else { Vec3::splat(px.j as f32 / 4.0) * px.i as f32 / 2.0 };
        ctx.image().set(px.i, px.j, c);
    };
    run(&machine, &kernel, &RunOptions::default(), None).unwrap();

    let dir = std::env::temp_dir().join(format!("trax-output-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (png, exr) = (dir.join("img.png"), dir.join("img.exr"));
    write_png(&machine, &png).unwrap();
    write_exr(&machine, &exr).unwrap();

    let p = image::open(&png).unwrap().to_rgb8();
    assert_eq!(p.dimensions(), (w, h));
    // the image's last row is framebuffer row 0: red, clamped to 255
    for j in 0..w {
        assert_eq!(p.get_pixel(j, h - 1).0, [255, 0, 0]);
        let grey = j as f32 / 4.0; // framebuffer row 2, the image's first row
        assert_eq!(p.get_pixel(j, 0).0, [to_display_byte(grey); 3]);
    }
    assert_eq!(p.get_pixel(2, 0).0, [188; 3], "linear 0.5 is sRGB 188");

    let e = image::open(&exr).unwrap().to_rgb32f();
    assert_eq!(e.dimensions(), (w, h));
    assert_eq!(e.get_pixel(1, h - 1).0, [2.5, 0.0, 0.0], "the EXR keeps values above 1");
    assert_eq!(e.get_pixel(1, 1).0, [0.125; 3]);
    std::fs::remove_dir_all(&dir).unwrap();
}
