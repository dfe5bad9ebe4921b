//! Steps 05 and 06 against an independent renderer: the Cornell box lit by its area light alone
//! (`area-only.light`), with a black background, as Mitsuba 3 renders it. The reference,
//! `tests/references/cornell-area-only-32.txt`, is made by `make_cornell_reference.py` beside it
//! (its README says how); it holds, for 32 x 32 pixels in 16 blocks of 8 x 8, each block's mean
//! radiance per channel and the standard error of that mean (8 renders of 16,384 samples a
//! pixel; the error is at most 13 % of ours in every block and channel, 4 % typically).
//!
//! Our side renders the same image [`RENDERS`] times with different seeds, paths of up to
//! [`DEPTH`] segments with the kernels' default roulette; a pixel's spread over the renders,
//! pooled over a block, gives our block mean's standard error. Every block and channel gives
//! `z = (ours - reference) / sqrt(se_ours² + se_reference²)`, and every channel the `z` of a
//! uniform relative bias over the image (the inverse-variance weighted mean of the blocks'
//! `ours / reference - 1`): 51 statistics. An image matches when every `|z|` stays below the
//! critical value of level [`ALPHA`] with Šidák's correction for the 51 (valid for correlated
//! statistics too: Šidák's inequality holds for two-sided tests of jointly normal ones), taken
//! from Student's t at the smaller side's degrees of freedom (conservative).
//!
//! What it can see (half the time; the test prints the numbers of each run): step 05's renders
//! detect a uniform bias of 0.6 % (red, green) to 0.7 % (blue), and a bias of one block of 1.5 %
//! in its best-measured block to 9 % in its noisiest; step 06's a uniform bias of 1.1 % to
//! 1.4 %, a block's of 1.5 % to 30 % (the dark blue blocks, which few paths reach the light
//! from). It rejects the light's emission scaled by 0.95, paths cut at 3 segments instead of 8,
//! and TRaX's white background.

use std::path::Path;
use std::sync::OnceLock;

use step05_kajiya_path_tracing::KAJIYA;
use step06_pure_path_tracing::PURE_PATH_TRACER;
use trax_sim::prelude::*;
use trax_sim::scene::Scene;
use trax_testkit::{RenderSpec, render_machine, sidak, t_quantile};

/// The image the reference holds: `SIZE x SIZE` pixels in blocks of `BLOCK x BLOCK`.
const SIZE: usize = 32;
const BLOCK: usize = 8;
const BLOCKS: usize = (SIZE / BLOCK) * (SIZE / BLOCK);
/// Independent renders of each image on our side (their spread gives our standard errors).
const RENDERS: u64 = 4;
/// Samples a pixel of each of our renders: step 05 (next-event estimation) needs far fewer
/// than step 06 for the same noise.
const KAJIYA_SAMPLES: u32 = 64;
const PURE_SAMPLES: u32 = 512;
/// Path segments, `--ray-depth` (and the reference's `max_depth`).
const DEPTH: u32 = 8;
/// The probability that the reference solution fails a comparison, over the choice of seeds.
const ALPHA: f64 = 0.01;
/// Statistics a comparison tests: every block and channel, and the whole image per channel.
const TESTS: usize = 3 * BLOCKS + 3;

const CHANNELS: [&str; 3] = ["red", "green", "blue"];

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// Block means and their standard errors, blocks by row from the bottom, then column.
#[derive(Clone, Debug)]
struct Blocks {
    mean: Vec<[f64; 3]>,
    se: Vec<[f64; 3]>,
    /// Degrees of freedom of each standard error.
    df: f64,
}

/// The reference table, read once. A malformed table fails with its `file:line`.
fn reference() -> &'static Blocks {
    static TABLE: OnceLock<Blocks> = OnceLock::new();
    TABLE.get_or_init(|| {
        let path = root().join("tests/references/cornell-area-only-32.txt");
        let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        parse_reference(&path, &text)
    })
}

fn parse_reference(path: &Path, text: &str) -> Blocks {
    let at = |line: usize| format!("{}:{}", path.display(), line + 1);
    let mut lines = text.lines().enumerate().filter(|(_, l)| !l.trim().is_empty() && !l.starts_with('#'));
    let (n, shape) = lines.next().unwrap_or_else(|| panic!("{}: no table", path.display()));
    let words: Vec<&str> = shape.split_whitespace().collect();
    let df = match words[..] {
        ["size", size, "block", block, "degrees_of_freedom", df]
            if size == SIZE.to_string() && block == BLOCK.to_string() =>
        {
            df.parse::<f64>().ok().filter(|&df| df >= 1.0)
        }
        _ => None,
    }
    .unwrap_or_else(|| {
        panic!("{}: expected `size {SIZE} block {BLOCK} degrees_of_freedom N` (N >= 1), found `{shape}`", at(n))
    });
    let (n, header) = lines.next().unwrap_or_else(|| panic!("{}: no column header", path.display()));
    assert!(
        header.split_whitespace().eq("block_row block_col mean_r mean_g mean_b se_r se_g se_b".split_whitespace()),
        "{}: not the column header: `{header}`",
        at(n)
    );
    let mut blocks = Blocks { mean: vec![[f64::NAN; 3]; BLOCKS], se: vec![[f64::NAN; 3]; BLOCKS], df };
    let mut seen = [false; BLOCKS];
    for (n, line) in lines {
        let words: Vec<&str> = line.split_whitespace().collect();
        assert!(words.len() == 8, "{}: 8 numbers expected, found {}", at(n), words.len());
        let index = |w: &str| w.parse::<usize>().ok().filter(|&k| k < SIZE / BLOCK);
        let (Some(bi), Some(bj)) = (index(words[0]), index(words[1])) else {
            panic!("{}: block row and column must be in 0..{}", at(n), SIZE / BLOCK)
        };
        let b = bi * (SIZE / BLOCK) + bj;
        assert!(!seen[b], "{}: block ({bi}, {bj}) given twice", at(n));
        seen[b] = true;
        for (k, w) in words[2..].iter().enumerate() {
            let x: f64 = w
                .parse()
                .ok()
                .filter(|x: &f64| x.is_finite() && *x >= 0.0)
                .unwrap_or_else(|| panic!("{}: column {} is not a non-negative number: `{w}`", at(n), k + 3));
            if k < 3 { blocks.mean[b][k] = x } else { blocks.se[b][k - 3] = x }
        }
    }
    assert!(
        seen.iter().all(|&s| s),
        "{}: {} of {BLOCKS} blocks given",
        path.display(),
        seen.iter().filter(|&&s| s).count()
    );
    blocks
}

/// The Cornell box with the point light off.
fn cornell_area_light() -> Scene {
    let dir = root().join("scenes").join("cornell");
    let paths = ScenePaths { model: dir.join("cornell.obj"), view: None, light: Some(dir.join("area-only.light")) };
    load_scene(&paths).unwrap_or_else(|e| panic!("loading the Cornell box: {e}"))
}

/// [`RENDERS`] renders of `scene` by `kernel` at `samples` a pixel, paths of `depth` segments,
/// black background, seeds `seed`, `seed + 1`, ...; the block means of their mean image, with
/// standard errors from each pixel's spread over the renders, pooled over the block.
fn ours(scene: &Scene, kernel: &dyn Kernel, samples: u32, depth: u32, background: [f32; 3], seed: u64) -> Blocks {
    let spec = RenderSpec::square(SIZE as u32).samples(samples).depth(depth);
    let settings = Settings { background, ..spec.settings(kernel) };
    let machine = Machine::load(scene, &settings).unwrap_or_else(|e| panic!("loading the scene: {e}"));
    let renders: Vec<Vec<Vec3>> = (0..RENDERS).map(|k| render_machine(&machine, seed + k, kernel).0).collect();
    let k = RENDERS as f64;
    let mut blocks =
        Blocks { mean: vec![[0.0; 3]; BLOCKS], se: vec![[0.0; 3]; BLOCKS], df: (BLOCK * BLOCK) as f64 * (k - 1.0) };
    for p in 0..SIZE * SIZE {
        let (i, j) = (p / SIZE, p % SIZE);
        let b = (i / BLOCK) * (SIZE / BLOCK) + j / BLOCK;
        for c in 0..3 {
            let xs = renders.iter().map(|r| r[p][c] as f64);
            let mean = xs.clone().sum::<f64>() / k;
            let variance = xs.map(|x| (x - mean) * (x - mean)).sum::<f64>() / (k - 1.0);
            blocks.mean[b][c] += mean;
            // the variance of the pixel's mean over the renders
            blocks.se[b][c] += variance / k;
        }
    }
    let n = (BLOCK * BLOCK) as f64;
    for b in 0..BLOCKS {
        for c in 0..3 {
            blocks.mean[b][c] /= n;
            blocks.se[b][c] = blocks.se[b][c].sqrt() / n;
        }
    }
    blocks
}

/// The comparison of one image with the reference.
struct Comparison {
    /// The largest `|z|`, and the critical value it must stay below.
    worst: f64,
    critical: f64,
    /// The relative bias of a block's mean that a block detects half the time (`critical` times
    /// the difference's standard error, over the reference's mean): the smallest and the largest
    /// over the blocks and channels.
    detectable_block: (f64, f64),
    /// The uniform relative bias the image detects half the time, per channel.
    detectable_uniform: [f64; 3],
    /// Every row: block row (from the bottom), column, channel, ours, reference, z.
    table: String,
}

/// Compares `ours` with `reference`: in every block and channel, `z` of the difference of the
/// block means; per channel, `z` of the image's uniform relative bias, estimated as the mean of
/// the blocks' relative differences `ours / reference - 1` weighted by their inverse variances
/// (the estimate with the least variance of a bias by the same factor everywhere, such as a
/// dimmer light).
fn compare(ours: &Blocks, reference: &Blocks) -> Comparison {
    let critical = t_quantile(ours.df.min(reference.df), sidak(ALPHA, TESTS));
    let mut table = String::from("block row (from the bottom), column, channel:  ours  reference  (z)\n");
    let mut worst = 0.0f64;
    let mut detectable_block = (f64::INFINITY, 0.0f64);
    let mut line = |label: String, values: String, z: f64| {
        worst = worst.max(z.abs());
        let mark = if z.abs() >= critical { "  <- beyond the critical value" } else { "" };
        table += &format!("  {label}:  {values}  ({z:+.2}){mark}\n");
    };
    // per channel: the sums of w and of w r, w = 1 / var(r), r the relative difference
    let mut weights = [[0.0f64; 2]; 3];
    for b in 0..BLOCKS {
        for c in 0..3 {
            let (a, r) = (ours.mean[b][c], reference.mean[b][c]);
            let se = ours.se[b][c].hypot(reference.se[b][c]);
            let z = (a - r) / se;
            line(
                format!("{}, {}, {}", b / (SIZE / BLOCK), b % (SIZE / BLOCK), CHANNELS[c]),
                format!("{a:.5}  {r:.5}"),
                z,
            );
            let relative_se = se / r;
            detectable_block.0 = detectable_block.0.min(critical * relative_se);
            detectable_block.1 = detectable_block.1.max(critical * relative_se);
            let w = 1.0 / (relative_se * relative_se);
            weights[c][0] += w;
            weights[c][1] += w * (a / r - 1.0);
        }
    }
    let mut detectable_uniform = [0.0; 3];
    for c in 0..3 {
        let (bias, se) = (weights[c][1] / weights[c][0], weights[c][0].sqrt().recip());
        let values = format!("a uniform bias of {:+.3} % (standard error {:.3} %)", 100.0 * bias, 100.0 * se);
        line(format!("every block, {}", CHANNELS[c]), values, bias / se);
        detectable_uniform[c] = critical * se;
    }
    Comparison { worst, critical, detectable_block, detectable_uniform, table }
}

fn report(name: &str, c: &Comparison) {
    println!(
        "{name}: largest |z| {:.2}, critical {:.2} (level {ALPHA} over {TESTS} statistics, Šidák); detects a block's bias of {:.1} % to {:.1} %, a uniform bias of {:.2} / {:.2} / {:.2} % (r / g / b)",
        c.worst,
        c.critical,
        100.0 * c.detectable_block.0,
        100.0 * c.detectable_block.1,
        100.0 * c.detectable_uniform[0],
        100.0 * c.detectable_uniform[1],
        100.0 * c.detectable_uniform[2],
    );
}

fn assert_matches(name: &str, c: &Comparison) {
    report(name, c);
    assert!(
        c.worst < c.critical,
        "{name} differs from Mitsuba's Cornell box beyond noise: |z| = {:.2} >= {:.2}\n{}",
        c.worst,
        c.critical,
        c.table
    );
}

fn assert_rejected(name: &str, c: &Comparison) {
    report(name, c);
    assert!(
        c.worst >= c.critical,
        "{name} passed as Mitsuba's Cornell box: |z| = {:.2} < {:.2}: the comparison cannot fail\n{}",
        c.worst,
        c.critical,
        c.table
    );
}

/// Step 05 (next-event estimation, roulette from five segments) renders Mitsuba's image.
#[test]
fn step_05_renders_the_independent_reference() {
    let blocks = ours(&cornell_area_light(), &KAJIYA, KAJIYA_SAMPLES, DEPTH, [0.0; 3], 51);
    assert_matches("step 05", &compare(&blocks, reference()));
}

/// Step 06 (pure path tracing, roulette from five segments) renders Mitsuba's image.
#[test]
fn step_06_renders_the_independent_reference() {
    let blocks = ours(&cornell_area_light(), &PURE_PATH_TRACER, PURE_SAMPLES, DEPTH, [0.0; 3], 61);
    assert_matches("step 06", &compare(&blocks, reference()));
}

/// The comparison can fail: step 05 with the light's emission scaled by 0.95 (5 % too dark
/// everywhere), with paths of at most 3 segments (no light after the second bounce), and with
/// TRaX's white background (brighter where camera samples leave the box) is rejected.
#[test]
fn a_dimmer_light_shorter_paths_or_a_white_background_are_rejected() {
    let mut dim = cornell_area_light();
    for m in &mut dim.materials {
        m.emission *= 0.95;
    }
    assert!(dim.materials.iter().any(|m| m.emission != Vec3::ZERO), "the Cornell box has no emitter");
    let dimmer = ours(&dim, &KAJIYA, KAJIYA_SAMPLES, DEPTH, [0.0; 3], 71);
    assert_rejected("step 05, emission x 0.95", &compare(&dimmer, reference()));
    let short = ours(&cornell_area_light(), &KAJIYA, KAJIYA_SAMPLES, 3, [0.0; 3], 81);
    assert_rejected("step 05, 3 segments", &compare(&short, reference()));
    let white = ours(&cornell_area_light(), &KAJIYA, KAJIYA_SAMPLES, DEPTH, [1.0; 3], 91);
    assert_rejected("step 05, white background", &compare(&white, reference()));
}

/// A malformed reference table fails with its file and line.
#[test]
fn a_malformed_reference_names_its_line() {
    let text = "# a comment\nsize 32 block 8 degrees_of_freedom 448\nblock_row block_col mean_r mean_g mean_b se_r se_g se_b\n0 0 1 1 x 1 1 1\n";
    let message = std::panic::catch_unwind(|| parse_reference(Path::new("bad.txt"), text))
        .err()
        .and_then(|e| e.downcast_ref::<String>().cloned())
        .unwrap_or_default();
    assert!(message.starts_with("bad.txt:4: column 5"), "message: {message}");
}
