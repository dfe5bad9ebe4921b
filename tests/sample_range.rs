//! Long renders split by sample range: `trax render --sample-range A..B` and `trax merge`, end
//! to end through the binary, and `scripts/slurm-reference.sh` run task by task without Slurm.
//!
//! The promise under test: however the samples of a render are split into ranges, and at
//! whatever host thread count each range runs, merging the ranges in any order gives the bytes
//! (accumulation file and EXR) of one render of them all. And a merge refuses what it cannot
//! merge (another render's file, an overlap, a gap, a damaged file), naming the file and the
//! reason, without writing anything.
//!
//! Every render here is 16x16 pixels with a few samples: the whole file takes a few seconds.

mod support;
use support::{TempDir, text, trax};

use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use trax_course::accumulate::checksum;

/// The settings every render of these tests shares: Kajiya path tracing (direct light at
/// every vertex, so that few samples already vary), passes of 2 samples.
const FLAGS: [&str; 11] =
    ["--quiet", "--width", "16", "--height", "16", "--step", "5", "--pass-samples", "2", "--seed", "7"];

/// `trax render FLAGS extra --output-prefix DIR/prefix` (a flag in `extra` replaces the same
/// flag of [`FLAGS`]), which must succeed.
#[track_caller]
fn render(dir: &TempDir, prefix: &str, extra: &[&str]) -> PathBuf {
    let out = render_output(dir, prefix, extra);
    assert!(out.status.success(), "trax render {extra:?} failed: {}", text(&out.stderr));
    dir.join(prefix)
}

fn render_output(dir: &TempDir, prefix: &str, extra: &[&str]) -> Output {
    let prefix = dir.join(prefix);
    let mut args: Vec<&str> = vec!["render", FLAGS[0]];
    // FLAGS' pairs, but those `extra` gives itself
    for pair in FLAGS[1..].chunks(2) {
        if !extra.contains(&pair[0]) {
            args.extend(pair);
        }
    }
    args.extend(extra);
    args.extend(["--output-prefix", prefix.to_str().expect("UTF-8 path")]);
    trax(&dir.path, &args)
}

/// `trax merge FILES --output-prefix DIR/prefix extra`.
fn merge(dir: &TempDir, files: &[&Path], prefix: &str, extra: &[&str]) -> Output {
    let prefix = dir.join(prefix);
    let mut args: Vec<&std::ffi::OsStr> = vec!["merge".as_ref()];
    args.extend(files.iter().map(|f| f.as_os_str()));
    args.extend(["--output-prefix".as_ref(), prefix.as_os_str()]);
    args.extend(extra.iter().map(std::ffi::OsStr::new));
    trax(&dir.path, &args)
}

fn with_ext(prefix: &Path, ext: &str) -> PathBuf {
    PathBuf::from(format!("{}.{ext}", prefix.display()))
}

fn read(path: &Path) -> Vec<u8> {
    fs::read(path).unwrap_or_else(|e| panic!("cannot read {}: {e}", path.display()))
}

/// The per-pixel sums of an accumulation file (format 3): the bytes between the block flags
/// and the checksum, 96 a pixel.
fn sums(path: &Path) -> Vec<u8> {
    let bytes = read(path);
    let pixels = 16 * 16;
    bytes[bytes.len() - 8 - 96 * pixels..bytes.len() - 8].to_vec()
}

/// Asserts that a command failed with exit status `code`, without a panic, its one error
/// naming everything in `needles`; returns the message.
#[track_caller]
fn assert_error(out: &Output, code: i32, needles: &[&str]) -> String {
    let err = text(&out.stderr);
    assert_eq!(out.status.code(), Some(code), "exit status; stderr: {err}");
    assert!(!err.contains("panicked"), "a panic: {err}");
    for n in needles {
        assert!(err.contains(n), "the error does not mention {n:?}: {err}");
    }
    err
}

#[test]
fn three_ranges_merged_in_any_order_are_one_render_bit_for_bit() {
    let dir = TempDir::new("three");
    let whole = render(&dir, "whole", &["--sample-range", "0..12", "--threads", "1"]);
    // ranges of unequal length, each on two host threads
    let ranges = ["0..4", "4..6", "6..12"];
    let parts: Vec<PathBuf> = ranges
        .iter()
        .map(|r| with_ext(&render(&dir, &format!("part-{r}"), &["--sample-range", r, "--threads", "2"]), "accum"))
        .collect();
    // the parts hold different samples: the test could tell a wrong split
    assert_ne!(sums(&parts[0]), sums(&parts[1]));
    assert_ne!(sums(&parts[1]), sums(&parts[2]));
    for (tag, order) in [("a", [2, 0, 1]), ("b", [1, 2, 0]), ("c", [0, 1, 2])] {
        let files: Vec<&Path> = order.iter().map(|&i| parts[i].as_path()).collect();
        let out = merge(&dir, &files, &format!("merged-{tag}"), &["--num-samples", "12"]);
        assert!(out.status.success(), "merge {order:?}: {}", text(&out.stderr));
        assert!(text(&out.stdout).contains("samples 0..12 of every pixel (6 passes of 2)"), "{}", text(&out.stdout));
        let merged = dir.join(format!("merged-{tag}"));
        assert!(sums(&with_ext(&merged, "accum")) == sums(&with_ext(&whole, "accum")), "order {order:?}: sums differ");
        assert!(read(&with_ext(&merged, "accum")) == read(&with_ext(&whole, "accum")), "order {order:?}: accum");
        for ext in ["exr", "png"] {
            assert!(
                read(&with_ext(&merged, ext)) == read(&with_ext(&whole, ext)),
                "order {order:?}: the {ext} differs"
            );
        }
        assert!(with_ext(&merged, "se.exr").exists(), "no standard-error EXR");
    }
    // a plain render of the same samples gives the same bytes
    let plain = render(&dir, "plain", &["--num-samples", "12"]);
    for ext in ["accum", "exr"] {
        assert!(read(&with_ext(&plain, ext)) == read(&with_ext(&whole, ext)), "--num-samples 12: the {ext} differs");
    }
    // and the image is not that of a part
    assert_ne!(read(&with_ext(&whole, "exr")), read(&dir.join("part-6..12.exr")));
}

#[test]
fn the_slurm_script_run_task_by_task_gives_the_single_render() {
    let dir = TempDir::new("slurm");
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("scripts/slurm-reference.sh");
    let run = |env: &[(&str, &str)], args: &[&str]| {
        let out = Command::new("bash")
            .arg(&script)
            .args(args)
            .env("TRAX", env!("CARGO_BIN_EXE_trax"))
            .env("TRAX_SAMPLES_PER_TASK", "4")
            .env("TRAX_OUT", dir.join("ref"))
            .env_remove("TRAX_STAGE")
            .env_remove("TRAX_TASK_ID")
            .env_remove("TRAX_RESUME")
            .envs(env.iter().copied())
            .current_dir(&dir.path)
            .output()
            .expect("run bash");
        assert!(out.status.success(), "slurm-reference.sh {env:?}: {}{}", text(&out.stdout), text(&out.stderr));
    };
    let mut flags = vec!["--"];
    flags.extend(&FLAGS[1..]);
    // tasks in another order than their ids, as a cluster runs them
    for id in ["2", "0", "1"] {
        run(&[("SLURM_ARRAY_TASK_ID", id), ("SLURM_ARRAY_TASK_COUNT", "3")], &flags);
    }
    run(&[("TRAX_STAGE", "merge"), ("SLURM_ARRAY_TASK_COUNT", "3")], &[]);
    let single = render(&dir, "single", &["--sample-range", "0..12"]);
    for ext in ["accum", "exr"] {
        assert!(read(&dir.join(format!("ref.{ext}"))) == read(&with_ext(&single, ext)), "the merged {ext} differs");
    }
    assert!(dir.join("ref.part-2.accum").exists());
}

#[test]
fn a_stopped_range_resumes_to_the_same_bytes() {
    let dir = TempDir::new("resume");
    let whole = render(&dir, "whole", &["--sample-range", "4..10"]);
    let out = render_output(&dir, "parts", &["--sample-range", "4..10", "--max-passes", "1"]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert!(text(&out.stdout).contains("samples 4..6, --sample-range 4..10"), "{}", text(&out.stdout));
    // the range's file is only part way: merging it with the next range leaves a gap
    render(&dir, "next", &["--sample-range", "10..12"]);
    let (parts, next) = (dir.join("parts.accum"), dir.join("next.accum"));
    assert_error(&merge(&dir, &[&parts, &next], "m", &[]), 1, &["samples 6..10 are in none of the files"]);
    render(&dir, "parts", &["--sample-range", "4..10", "--resume"]);
    for ext in ["accum", "exr"] {
        assert!(read(&dir.join(format!("parts.{ext}"))) == read(&with_ext(&whole, ext)), "resumed {ext} differs");
    }
    // a saved range continues only from its own start
    let out = render_output(&dir, "parts", &["--sample-range", "6..12", "--resume"]);
    assert_error(&out, 1, &["cannot resume", "parts.accum", "4..10", "starts at sample 6"]);
}

#[test]
fn files_of_another_render_are_refused_naming_both_and_the_setting() {
    let dir = TempDir::new("mismatch");
    let a = with_ext(&render(&dir, "a", &["--sample-range", "0..2"]), "accum");
    let b = with_ext(&render(&dir, "b", &["--sample-range", "2..4", "--seed", "8"]), "accum");
    let out = merge(&dir, &[&a, &b], "m", &[]);
    assert_error(&out, 1, &["a.accum", "b.accum", "seed", "7", "8", "--seed"]);
    assert!(!dir.join("m.exr").exists() && !dir.join("m.accum").exists(), "a refused merge wrote files");
    let c = with_ext(&render(&dir, "c", &["--sample-range", "4..8", "--pass-samples", "4"]), "accum");
    assert_error(&merge(&dir, &[&a, &c], "m", &[]), 1, &["a.accum", "c.accum", "--pass-samples"]);

    // the same scene from a copy of its files: the same render; then a comment added to the OBJ,
    // which changes no triangle, and the files' contents differ
    let model = dir.cornell();
    let model_arg = model.to_str().unwrap();
    let d = with_ext(&render(&dir, "d", &["--sample-range", "0..2", "--model", model_arg]), "accum");
    let e = with_ext(&render(&dir, "e", &["--sample-range", "2..4", "--model", model_arg]), "accum");
    assert!(merge(&dir, &[&d, &e], "de", &[]).status.success(), "the copied scene does not merge");
    let mut obj = read(&model);
    obj.extend_from_slice(b"# a comment changes the file, not the scene\n");
    fs::write(&model, obj).unwrap();
    let f = with_ext(&render(&dir, "f", &["--sample-range", "2..4", "--model", model_arg]), "accum");
    assert_error(&merge(&dir, &[&d, &f], "m", &[]), 1, &["d.accum", "f.accum", "scene-files", "--model"]);
    // the built-in Cornell box is the same files as the copy
    let g = with_ext(&render(&dir, "g", &["--sample-range", "2..4"]), "accum");
    assert!(merge(&dir, &[&d, &g], "dg", &[]).status.success(), "the built-in scene is not the copied one");
}

#[test]
fn overlaps_gaps_and_missing_samples_are_named() {
    let dir = TempDir::new("ranges");
    let files: Vec<PathBuf> = ["0..4", "2..6", "4..6", "8..10"]
        .iter()
        .map(|r| with_ext(&render(&dir, &format!("r{r}"), &["--sample-range", r]), "accum"))
        .collect();
    let [r04, r26, r46, r810] = [&files[0], &files[1], &files[2], &files[3]];
    let out = merge(&dir, &[r26, r04], "m", &[]);
    assert_error(&out, 1, &["r0..4.accum (samples 0..4)", "r2..6.accum (samples 2..6)", "overlap in samples 2..4"]);
    assert_error(&merge(&dir, &[r04, r04], "m", &[]), 1, &["overlap in samples 0..4"]);
    let out = merge(&dir, &[r810, r04, r46], "m", &[]);
    assert_error(
        &out,
        1,
        &["samples 6..8 are in none of the files", "r4..6.accum ends at 6", "r8..10.accum starts at 8"],
    );
    assert_error(&merge(&dir, &[r04, r46], "m", &["--num-samples", "8"]), 1, &["samples 6..8 are missing"]);
    assert_error(&merge(&dir, &[r46], "m", &["--num-samples", "6"]), 1, &["samples 0..4 are missing"]);
    assert_error(&merge(&dir, &[r04, r46], "m", &["--num-samples", "4"]), 1, &["up to 6, past --num-samples 4"]);
    assert!(!dir.join("m.accum").exists(), "a refused merge wrote a file");
    // without --num-samples a merge of ranges that meet is one range, which merges further
    let out = merge(&dir, &[r46, r04], "m", &[]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let out = merge(&dir, &[&dir.join("m.accum"), r810], "m2", &[]);
    assert_error(&out, 1, &["samples 6..8 are in none"]);
    // a render whose last pass is short (5 samples in passes of 2) does not merge
    let short = with_ext(&render(&dir, "short", &["--num-samples", "5"]), "accum");
    assert_error(&merge(&dir, &[&short], "m3", &[]), 1, &["short.accum", "0..5", "short pass"]);
}

/// `bytes` with its last 8 bytes replaced by the checksum of the rest.
fn with_checksum(mut bytes: Vec<u8>) -> Vec<u8> {
    let n = bytes.len() - 8;
    let sum = checksum(&bytes[..n]);
    bytes[n..].copy_from_slice(&sum.to_le_bytes());
    bytes
}

#[test]
fn damaged_files_are_errors_naming_the_file_and_the_place() {
    let dir = TempDir::new("damaged");
    let good = read(&with_ext(&render(&dir, "good", &["--sample-range", "0..2"]), "accum"));
    let next = with_ext(&render(&dir, "next", &["--sample-range", "2..4"]), "accum");
    let version = env!("CARGO_PKG_VERSION");
    let replace = |from: &str, to: &str| {
        let s = good.windows(from.len()).position(|w| w == from.as_bytes()).expect("the identity line");
        let mut b = good[..s].to_vec();
        b.extend_from_slice(to.as_bytes());
        b.extend_from_slice(&good[s + from.len()..]);
        // the identity's length, bytes 8..12
        let len = u32::from_le_bytes(b[8..12].try_into().unwrap()) as i64 + to.len() as i64 - from.len() as i64;
        b[8..12].copy_from_slice(&(len as u32).to_le_bytes());
        with_checksum(b)
    };
    let mut flipped = good.clone();
    let at = good.len() - 500;
    flipped[at] ^= 0x10;
    let mut out_of_range = good.clone();
    // the last pixel's B sum of squares: the top byte of an i128, beyond 2^126
    let o = good.len() - 8 - 16;
    out_of_range[o + 15] = 0x50;
    let cases: Vec<(&str, Vec<u8>, Vec<String>)> = vec![
        (
            "truncated",
            good[..good.len() - 100].to_vec(),
            vec!["truncated or damaged".into(), format!("{}", good.len())],
        ),
        ("header-only", good[..14].to_vec(), vec!["truncated or damaged".into()]),
        ("flipped", flipped, vec!["checksum".into()]),
        ("garbage", b"P6\n16 16\n255\n".to_vec(), vec!["not a saved render".into()]),
        ("old-format", b"TRAXACC2 an older file".to_vec(), vec!["format '2'".into(), "another version".into()]),
        (
            "other-version",
            replace(&format!("trax {version}\n"), "trax 0.0.1\n"),
            vec!["written by trax 0.0.1".into(), format!("this is trax {version}")],
        ),
        ("huge", replace("width 16\n", "width 4000000000\n"), vec!["a 4000000000x16 state needs".into()]),
        ("out-of-range", with_checksum(out_of_range), vec!["pixel (i=15, j=15) channel B".into(), format!("byte {o}")]),
    ];
    for (name, bytes, needles) in cases {
        let path = dir.join(format!("{name}.accum"));
        fs::write(&path, bytes).unwrap();
        let mut needles: Vec<&str> = needles.iter().map(String::as_str).collect();
        let file = format!("{name}.accum");
        needles.push(&file);
        let out = merge(&dir, &[&next, &path], "m", &[]);
        assert_error(&out, 1, &needles);
        assert!(!dir.join("m.accum").exists() && !dir.join("m.exr").exists(), "{name}: a refused merge wrote files");
        // --resume reads it the same way
        fs::copy(&path, dir.join("resumed.accum")).unwrap();
        let out = render_output(&dir, "resumed", &["--sample-range", "0..2", "--resume"]);
        assert_error(&out, 1, &["resumed.accum"]);
    }
    let out = merge(&dir, &[&dir.join("missing.accum")], "m", &[]);
    assert_error(&out, 1, &["cannot read", "missing.accum"]);
}

#[test]
fn bad_ranges_are_usage_errors_naming_the_nearest_valid_ones() {
    let dir = TempDir::new("bad-ranges");
    for (range, extra, needles) in [
        ("3..6", vec![], vec!["--sample-range 3..6", "multiples of 2", "2..6 or 4..6"]),
        ("0..5", vec!["--pass-samples", "4"], vec!["multiples of 4", "0..8 or 0..4"]),
        ("1..3", vec!["--pass-samples", "4"], vec!["0..4"]),
        ("6..2", vec![], vec!["6..2 is empty", "B must be greater than A"]),
        ("4..4", vec![], vec!["4..4 is empty"]),
        ("0..99999999999", vec![], vec!["99999999999 is too large", "4294967295"]),
        ("0-64", vec![], vec!["`0-64` is not a range", "A..B"]),
        ("a..4", vec![], vec!["`a` in `a..4` is not a whole number"]),
        ("0..4", vec!["--num-samples", "4"], vec!["--num-samples", "cannot be used with"]),
        ("0..4", vec!["--timing"], vec!["--sample-range 0..4 with --timing"]),
    ] {
        let mut args = vec!["--sample-range", range];
        args.extend(extra);
        let out = render_output(&dir, "bad", &args);
        assert_error(&out, 2, &needles);
        assert!(!dir.join("bad.accum").exists() && !dir.join("bad.exr").exists(), "{range}: wrote files");
    }
}

#[test]
fn the_help_explains_ranges_and_merging() {
    let dir = TempDir::new("help");
    let render_help = text(&trax(&dir.path, &["render", "--help"]).stdout);
    for needle in ["--sample-range <A..B>", "multiples of --pass-samples", "trax merge", "--resume"] {
        assert!(render_help.contains(needle), "trax render --help does not mention {needle:?}");
    }
    let out = trax(&dir.path, &["merge", "--help"]);
    assert!(out.status.success());
    let merge_help = text(&out.stdout);
    for needle in [
        "--sample-range",
        "--num-samples <N>",
        "--output-prefix",
        "overlap",
        "gap",
        "fixed point",
        "slurm-reference.sh",
    ] {
        assert!(merge_help.contains(needle), "trax merge --help does not mention {needle:?}: {merge_help}");
    }
    let top = text(&trax(&dir.path, &["--help"]).stdout);
    assert!(top.contains("merge"), "trax --help does not list merge");
    // no file given: a usage error
    assert_eq!(trax(&dir.path, &["merge"]).status.code(), Some(2));
}
