//! `--background R G B`, simtrax's flag: the colour at the address header word 11 holds, which
//! a camera ray that hits nothing shows (TRaX's white by default). Independent renderers show
//! black there; with `--background 0 0 0`, the Cornell box lit by its area light alone is their
//! image: nothing but the light's own paths reaches the camera.
//!
//! Every render here goes through the front end (`trax_course::render::render`, what `trax
//! render` runs), so the flag is tested on its way from the arguments to the kernels.

use std::path::{Path, PathBuf};

use glam::Vec3;
use trax_course::kernels;
use trax_course::render::{RenderArgs, Rendered, render};
use trax_sim::layout::header;
use trax_testkit::stats::{Summary, bonferroni, t_quantile};

fn cornell_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes").join("cornell")
}

/// A directory of its own for each render, removed when the render is done.
fn scratch(tag: &str) -> PathBuf {
    std::env::temp_dir().join(format!("trax-background-{}-{tag}", std::process::id()))
}

/// Renders `step` at `size`² pixels, `samples` a pixel, with `background`, after `change`.
fn render_step(
    tag: &str,
    step: &str,
    size: u32,
    samples: u32,
    background: [f32; 3],
    change: impl FnOnce(&mut RenderArgs),
) -> Rendered {
    let dir = scratch(tag);
    let mut args = RenderArgs {
        width: size,
        height: size,
        num_samples: samples,
        step: Some(step.into()),
        background: background.to_vec(),
        quiet: true,
        output_prefix: dir.join("out"),
        ..RenderArgs::default()
    };
    change(&mut args);
    let r = render(&args).unwrap_or_else(|e| panic!("{tag}: {e}"));
    std::fs::remove_dir_all(&dir).unwrap();
    r
}

/// The Cornell box lit by its area light alone (`area-only.light`).
fn area_light_only(args: &mut RenderArgs) {
    args.light_file = Some(cornell_dir().join("area-only.light"));
}

/// The three words header word 11 points to.
fn background_words(r: &Rendered) -> [f32; 3] {
    let memory = r.machine.memory();
    let at = memory.read_i32(header::START_BG as usize) as usize;
    [memory.read_f32(at), memory.read_f32(at + 1), memory.read_f32(at + 2)]
}

/// Where nothing is hit, every kernel shows the background: a scene whose only triangle is
/// behind the camera gives an image of the background colour alone (the splatting filters'
/// weighted means of it, to rounding), and word 11's address holds it.
#[test]
fn every_kernel_shows_the_background_where_nothing_is_hit() {
    let dir = scratch("behind");
    std::fs::create_dir_all(&dir).unwrap();
    // the Cornell camera at z = -800 looks toward +z; the triangle is 1200 mm behind it
    let model = dir.join("behind.obj");
    std::fs::write(&model, "v 0 0 -2000\nv 556 0 -2000\nv 278 548 -2000\nf 1 2 3\n").unwrap();
    for ext in ["view", "light"] {
        std::fs::copy(cornell_dir().join(format!("cornell.{ext}")), dir.join(format!("behind.{ext}"))).unwrap();
    }
    let background = [0.25, 0.5, 0.75];
    for entry in kernels::all() {
        let r = render_step(&format!("behind-{}", entry.name), entry.name, 8, 4, background, |a| {
            a.model = Some(model.clone());
        });
        assert_eq!(background_words(&r), background, "{}", entry.name);
        let expected = Vec3::from(background);
        let worst = r.image.iter().map(|c| (*c - expected).abs().max_element()).fold(0.0f32, f32::max);
        assert!(worst <= 1e-6, "{}: a pixel differs from the background by {worst}", entry.name);
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The background enters only where a camera ray leaves the scene, and costs no random
/// numbers: with the same seed, the white render minus the black one is, in every pixel and
/// channel, the share of its camera samples that left the box (k of 16), and 0 where none did.
/// The Cornell camera sees past the box's walls only in the image's outermost pixels.
#[test]
fn a_black_background_adds_nothing_where_white_adds_the_escaped_samples() {
    const SAMPLES: u32 = 16;
    for step in ["kajiya-path-tracing", "pure-path-tracing"] {
        let white = render_step(&format!("white-{step}"), step, 32, SAMPLES, [1.0; 3], area_light_only);
        let black = render_step(&format!("black-{step}"), step, 32, SAMPLES, [0.0; 3], area_light_only);
        assert_eq!(background_words(&white), [1.0; 3]);
        assert_eq!(background_words(&black), [0.0; 3]);
        let mut escaping = 0;
        for (p, (w, b)) in white.image.iter().zip(&black.image).enumerate() {
            let share = (*w - *b).x;
            let k = (share * SAMPLES as f32).round();
            // the sums of 16 radiances round differently with and without the white samples
            let tolerance = 1e-5 * (1.0 + w.max_element());
            assert!(
                (0.0..=SAMPLES as f32).contains(&k)
                    && ((*w - *b) - Vec3::splat(k / SAMPLES as f32)).abs().max_element() <= tolerance,
                "{step}, pixel {p}: white {w} - black {b} is not a share of {SAMPLES} samples"
            );
            if k > 0.0 {
                escaping += 1;
                let (i, j) = (p / 32, p % 32);
                assert!(i == 0 || j == 0 || i == 31 || j == 31, "{step}: pixel (i={i}, j={j}) sees the background");
            }
        }
        println!("{step}: {escaping} of {} pixels have camera samples that leave the box", white.image.len());
        assert!(escaping > 0, "{step}: no camera sample left the box: the test shows nothing");
    }
}

/// With the black background and the area light alone, step 05 (next-event estimation) and step
/// 06 (pure path tracing), rendered as `trax render --background 0 0 0 --light-file
/// scenes/cornell/area-only.light` renders them, estimate the same image: 32 x 32 pixels in 16
/// blocks of 8 x 8; in each block the 64 pixel differences (luminance) are independent
/// estimates of 0, and a one-sample t-test at level 0.01 / 16 (Bonferroni: 0.01 for the whole
/// image) must not reject. Step 06 takes 1,024 samples a pixel, step 05 64. The test can fail:
/// step 05 with paths of at most 3 segments (no light after the second bounce) is rejected.
#[test]
fn steps_05_and_06_agree_on_the_cornell_box_with_a_black_background() {
    const SIZE: usize = 32;
    const BLOCK: usize = 8;
    const ALPHA: f64 = 0.01;
    let blocks = (SIZE / BLOCK) * (SIZE / BLOCK);
    let black = [0.0; 3];
    let kajiya = render_step("agree-05", "5", SIZE as u32, 64, black, |a| {
        area_light_only(a);
        a.seed = 31;
    });
    let pure = render_step("agree-06", "6", SIZE as u32, 1024, black, |a| {
        area_light_only(a);
        a.seed = 32;
        a.pass_samples = Some(1024);
    });
    let short = render_step("agree-05-short", "5", SIZE as u32, 64, black, |a| {
        area_light_only(a);
        a.seed = 33;
        a.ray_depth = 3;
    });
    let critical = t_quantile((BLOCK * BLOCK - 1) as f64, bonferroni(ALPHA, blocks));
    // the largest |t| over the blocks of a - b
    let worst_t = |a: &[Vec3], b: &[Vec3]| {
        let luminance = |c: Vec3| 0.2126 * c.x as f64 + 0.7152 * c.y as f64 + 0.0722 * c.z as f64;
        let mut worst = 0.0f64;
        for bi in 0..SIZE / BLOCK {
            for bj in 0..SIZE / BLOCK {
                let d = (bi * BLOCK..(bi + 1) * BLOCK).flat_map(|i| {
                    (bj * BLOCK..(bj + 1) * BLOCK).map(move |j| luminance(a[i * SIZE + j]) - luminance(b[i * SIZE + j]))
                });
                worst = worst.max(Summary::of(d).t_against(0.0).abs());
            }
        }
        worst
    };
    let agree = worst_t(&kajiya.image, &pure.image);
    let apart = worst_t(&short.image, &pure.image);
    println!(
        "largest block |t|: step 05 against 06 {agree:.2}, step 05 at depth 3 against 06 {apart:.2}; critical {critical:.2}"
    );
    assert!(agree < critical, "steps 05 and 06 differ on a block: |t| = {agree:.2} > {critical:.2}");
    assert!(apart > critical, "a darker image passed: |t| = {apart:.2} <= {critical:.2}");
}
