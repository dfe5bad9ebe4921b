//! The `trax` binary end to end: bad input gives a handled error (one `error: ` line naming
//! the file and line, no panic, no image written) whose exit status says its kind (1 for a bad
//! file or a render that failed, 2 for a bad command line, 130 after Ctrl-C); good input writes
//! a PNG and an EXR of the requested size, deterministically whatever the host thread count.

mod support;
use support::{TempDir, repo_path, trax};

use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::{Duration, Instant};

/// What these tests add to the shared temporary folder.
trait CliDir {
    /// Writes `<stem>.obj` with `obj`, beside the Cornell box's view and light files (as
    /// `<stem>.view` and `<stem>.light`), so that only the OBJ is under test.
    fn model(&self, stem: &str, obj: &str) -> PathBuf;
    /// The output prefix the tests render to.
    fn out(&self) -> PathBuf;
}

impl CliDir for TempDir {
    fn model(&self, stem: &str, obj: &str) -> PathBuf {
        for ext in ["view", "light"] {
            fs::copy(cornell_dir().join(format!("cornell.{ext}")), self.path.join(format!("{stem}.{ext}")))
                .expect("copy the Cornell box's view and light");
        }
        self.file(&format!("{stem}.obj"), obj)
    }

    fn out(&self) -> PathBuf {
        self.path.join("out")
    }
}

fn cornell_dir() -> PathBuf {
    repo_path("scenes/cornell")
}

fn read_cornell(ext: &str) -> String {
    fs::read_to_string(cornell_dir().join(format!("cornell.{ext}"))).expect("read the Cornell box")
}

/// Runs `trax render --quiet --output-prefix <dir>/out` with `args`, adding `--width 16`
/// and `--height 16` unless `args` gives them.
fn render(dir: &TempDir, args: &[&str]) -> Output {
    render_to(dir, &dir.out(), args)
}

fn render_to(dir: &TempDir, prefix: &Path, args: &[&str]) -> Output {
    let mut all: Vec<String> = vec!["render".into(), "--quiet".into(), "--output-prefix".into()];
    all.push(prefix.to_str().expect("UTF-8 temporary path").into());
    for (flag, value) in [("--width", "16"), ("--height", "16")] {
        if !args.iter().any(|a| *a == flag || a.starts_with(&format!("{flag}="))) {
            all.extend([flag.to_string(), value.to_string()]);
        }
    }
    all.extend(args.iter().map(|a| a.to_string()));
    trax(&dir.path, &all)
}

/// Runs [`render_to`] with prefix `<dir>/<tag>` and `--json <dir>/<tag>.json`, asserts that it
/// succeeded, and returns the run and the JSON report.
#[track_caller]
fn render_json(dir: &TempDir, tag: &str, args: &[&str]) -> (Output, serde_json::Value) {
    let json = dir.path.join(format!("{tag}.json"));
    let out = assert_ok(render_to(dir, &dir.path.join(tag), &[args, &["--json", path_arg(&json)]].concat()));
    (out, read_json(&json))
}

/// A JSON report, parsed.
#[track_caller]
fn read_json(path: &Path) -> serde_json::Value {
    let text = fs::read_to_string(path).unwrap_or_else(|e| panic!("cannot read {}: {e}", path.display()));
    serde_json::from_str(&text).unwrap_or_else(|e| panic!("{} is not JSON ({e}):\n{text}", path.display()))
}

fn path_arg(path: &Path) -> &str {
    path.to_str().expect("UTF-8 temporary path")
}

fn stdout(out: &Output) -> String {
    String::from_utf8_lossy(&out.stdout).into_owned()
}

fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

/// Asserts that the run did not panic.
#[track_caller]
fn assert_no_panic(out: &Output) {
    let err = stderr(out);
    assert_ne!(out.status.code(), Some(101), "trax panicked (exit code 101); stderr:\n{err}");
    assert!(!err.contains("panicked"), "trax panicked; stderr:\n{err}");
}

/// Asserts that the run succeeded and returns its stderr.
#[track_caller]
fn assert_success(out: &Output) -> String {
    assert_no_panic(out);
    assert!(
        out.status.success(),
        "trax failed ({:?}); stdout:\n{}\nstderr:\n{}",
        out.status.code(),
        stdout(out),
        stderr(out)
    );
    stderr(out)
}

/// The exit statuses `trax --help` documents: a file that cannot be read or is malformed, or
/// a render that failed; a bad command line (clap's own status for its errors); Ctrl-C.
const FAILURE: i32 = 1;
const USAGE: i32 = 2;
const INTERRUPTED: i32 = 130;

/// Asserts that the run succeeded and returns it.
#[track_caller]
fn assert_ok(out: Output) -> Output {
    assert_success(&out);
    out
}

/// Asserts a handled error with exit status `status`: no panic, stderr starting with
/// `error: `, and no image (nor a temporary file) under the output prefix of `dir`. Returns
/// stderr.
#[track_caller]
fn assert_error(out: &Output, dir: &TempDir, status: i32) -> String {
    assert_no_panic(out);
    let err = stderr(out);
    assert_eq!(out.status.code(), Some(status), "expected a handled error (exit status {status}); stderr:\n{err}");
    assert!(err.starts_with("error: "), "stderr does not start with `error: `:\n{err}");
    assert!(!stdout(out).contains("Wrote"), "stdout claims a write:\n{}", stdout(out));
    assert_no_output(dir);
    err
}

/// [`assert_error`] for a bad file or a failed render (exit status 1).
#[track_caller]
fn assert_handled_error(out: &Output, dir: &TempDir) -> String {
    assert_error(out, dir, FAILURE)
}

/// [`assert_error`] for a bad command line (exit status 2).
#[track_caller]
fn assert_usage_error(out: &Output, dir: &TempDir) -> String {
    assert_error(out, dir, USAGE)
}

fn read(path: &Path) -> Vec<u8> {
    fs::read(path).unwrap_or_else(|e| panic!("cannot read {}: {e}", path.display()))
}

/// Asserts that nothing named `out.*` (or a temporary `.out.*`) is in `dir`.
#[track_caller]
fn assert_no_output(dir: &TempDir) {
    let written: Vec<String> = fs::read_dir(&dir.path)
        .expect("list the test directory")
        .map(|e| e.expect("directory entry").file_name().to_string_lossy().into_owned())
        .filter(|name| name.starts_with("out.") || name.starts_with(".out."))
        .collect();
    assert!(written.is_empty(), "an error run left output behind: {written:?}");
}

/// Asserts that `err` contains `<path>:<line>:`.
#[track_caller]
fn assert_names_line(err: &str, path: &Path, line: usize) {
    let at = format!("{}:{line}:", path.display());
    assert!(err.contains(&at), "stderr does not name `{at}`:\n{err}");
}

#[track_caller]
fn assert_mentions(text: &str, needles: &[&str]) {
    for needle in needles {
        assert!(text.contains(needle), "`{needle}` is not mentioned in:\n{text}");
    }
}

/// One triangle that fills much of the Cornell camera's view (the back of the box).
const GOOD_TRIANGLE: &str = "v 0 0 559.2\nv 556 0 559.2\nv 278 548.8 559.2\nf 1 2 3\n";

/// Width and height from a PNG's IHDR chunk, after checking the signature.
#[track_caller]
fn png_size(path: &Path) -> (u32, u32) {
    let bytes = fs::read(path).unwrap_or_else(|e| panic!("cannot read {}: {e}", path.display()));
    assert!(bytes.len() > 24, "{} is too short to be a PNG", path.display());
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "{} has no PNG signature", path.display());
    assert_eq!(&bytes[12..16], b"IHDR", "{}: the first chunk is not IHDR", path.display());
    let be = |at: usize| u32::from_be_bytes(bytes[at..at + 4].try_into().expect("4 bytes"));
    (be(16), be(20))
}

/// Checks the OpenEXR magic number.
#[track_caller]
fn assert_exr(path: &Path) {
    let bytes = fs::read(path).unwrap_or_else(|e| panic!("cannot read {}: {e}", path.display()));
    assert!(bytes.len() > 4 && bytes[..4] == [0x76, 0x2f, 0x31, 0x01], "{} is not an OpenEXR file", path.display());
}

// ---------------------------------------------------------------------------------------
// Bad scene files

#[test]
fn missing_model_is_an_error_naming_the_path() {
    let dir = TempDir::new("missing-model");
    let model = dir.path.join("no-such-model.obj");
    let out = render(&dir, &["--model", path_arg(&model)]);
    let err = assert_handled_error(&out, &dir);
    assert_mentions(&err, &[&model.display().to_string()]);
}

#[test]
fn malformed_vertex_names_file_and_line() {
    let dir = TempDir::new("malformed-vertex");
    let model = dir.model("bad", "# a comment\nv 0 0 0\nv 1 2\nv 0 1 0\nf 1 2 3\n");
    let out = render(&dir, &["--model", path_arg(&model)]);
    let err = assert_handled_error(&out, &dir);
    assert_names_line(&err, &model, 3);
}

#[test]
fn malformed_faces_name_file_and_line() {
    let dir = TempDir::new("malformed-face");
    // Too few vertices.
    let model = dir.model("short", "v 0 0 0\nv 1 0 0\nv 0 1 0\n\nf 1 2\n");
    let out = render(&dir, &["--model", path_arg(&model)]);
    let err = assert_handled_error(&out, &dir);
    assert_names_line(&err, &model, 5);

    // An index past the vertices defined.
    let model = dir.model("range", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 1 2 99\n");
    let out = render(&dir, &["--model", path_arg(&model)]);
    let err = assert_handled_error(&out, &dir);
    assert_names_line(&err, &model, 5);
    assert_mentions(&err, &["99"]);
}

#[test]
fn non_finite_coordinates_name_file_and_line() {
    let dir = TempDir::new("non-finite");
    for (k, bad) in ["NaN", "nan", "inf", "-inf", "infinity"].into_iter().enumerate() {
        let model = dir.model(&format!("m{k}"), &format!("v 0 0 0\nv 1 {bad} 0\nv 0 1 0\nf 1 2 3\n"));
        let out = render(&dir, &["--model", path_arg(&model)]);
        let err = assert_handled_error(&out, &dir);
        assert_names_line(&err, &model, 2);
        assert_mentions(&err, &["non-finite"]);
    }
}

#[test]
fn malformed_mtl_names_the_mtl_file_and_line_and_grey_kd_is_accepted() {
    let dir = TempDir::new("malformed-mtl");
    let model = dir.cornell();
    let mtl = dir.path.join("cornell.mtl");
    let original = read_cornell("mtl");
    let kd_line = original.lines().position(|l| l.starts_with("Kd ")).expect("a Kd line") + 1;
    let replace_kd = |with: &str| -> String {
        original
            .lines()
            .enumerate()
            .map(|(i, l)| if i + 1 == kd_line { with } else { l })
            .collect::<Vec<_>>()
            .join("\n")
            + "\n"
    };

    fs::write(&mtl, replace_kd("Kd 0.5 0.5")).expect("write the MTL");
    let out = render(&dir, &["--model", path_arg(&model)]);
    let err = assert_handled_error(&out, &dir);
    assert_names_line(&err, &mtl, kd_line);

    // One number is a grey.
    fs::write(&mtl, replace_kd("Kd 0.5")).expect("write the MTL");
    let out = render(&dir, &["--model", path_arg(&model)]);
    assert_success(&out);
    assert!(dir.path.join("out.png").is_file() && dir.path.join("out.exr").is_file());
}

#[test]
fn malformed_view_file_names_the_view_file_and_line() {
    let dir = TempDir::new("malformed-view");
    // 14 numbers: the distance is missing; the last number is on line 6.
    let view = dir.file("fourteen.view", "# eye\n278 273 -800\n0 0 1\n0 1 0\n0\n-1 1 -1 1\n");
    let out = render(&dir, &["--view-file", path_arg(&view)]);
    let err = assert_handled_error(&out, &dir);
    assert_names_line(&err, &view, 6);
    assert_mentions(&err, &["14"]);

    // A token that is not a number, on line 4.
    let view = dir.file("token.view", "278 273 -800\n0 0 1\n# up\n0 one 0\n0\n-1 1 -1 1\n2.8\n");
    let out = render(&dir, &["--view-file", path_arg(&view)]);
    let err = assert_handled_error(&out, &dir);
    assert_names_line(&err, &view, 4);
    assert_mentions(&err, &["one"]);
}

#[test]
fn malformed_light_file_names_the_light_file() {
    let dir = TempDir::new("malformed-light");
    let light = dir.file("four.light", "# position and something\n278 500 279.5 1\n");
    let out = render(&dir, &["--light-file", path_arg(&light)]);
    let err = assert_handled_error(&out, &dir);
    assert_mentions(&err, &[&light.display().to_string()]);
    assert_names_line(&err, &light, 2);
}

#[test]
fn degenerate_triangles_are_skipped_with_a_warning() {
    let dir = TempDir::new("degenerate");
    // One good triangle, one with a repeated vertex, one with collinear vertices.
    let model = dir.model("degenerate", &format!("{GOOD_TRIANGLE}v 100 0 559.2\nf 1 1 2\nf 1 2 4\n"));
    let out = render(&dir, &["--model", path_arg(&model)]);
    let err = assert_success(&out);
    assert!(
        err.lines().any(|l| l.starts_with("warning: ") && l.contains("degenerate")),
        "no warning about degenerate triangles:\n{err}"
    );
    assert_mentions(&stdout(&out), &["skipped 2 degenerate"]);
    assert!(dir.path.join("out.png").is_file() && dir.path.join("out.exr").is_file());
}

#[test]
fn empty_scenes_are_errors() {
    let dir = TempDir::new("empty-scene");
    for (stem, obj) in [("no-faces", "v 0 0 0\nv 1 0 0\nv 0 1 0\n"), ("empty", "")] {
        let model = dir.model(stem, obj);
        let out = render(&dir, &["--model", path_arg(&model)]);
        let err = assert_handled_error(&out, &dir);
        assert_mentions(&err, &[&model.display().to_string(), "no triangles"]);
    }
}

// ---------------------------------------------------------------------------------------
// Bad flags, and the exit status of each kind of failure

#[test]
fn zero_sizes_counts_and_threads_are_errors_naming_the_flag() {
    let dir = TempDir::new("zero-flags");
    for (args, needles) in [
        (["--width", "0"], ["width", "out of range"]),
        (["--height", "0"], ["height", "out of range"]),
        (["--num-samples", "0"], ["num-samples", "out of range"]),
        (["--threads", "0"], ["--threads", "0"]),
        (["--gi-rays", "0"], ["--gi-rays", "out of range"]),
        (["--min-attenuation", "1.5"], ["--min-attenuation", "out of range"]),
        (["--min-attenuation", "NaN"], ["--min-attenuation", "out of range"]),
    ] {
        let out = render(&dir, &args);
        let err = assert_usage_error(&out, &dir);
        assert_mentions(&err, &needles);
    }
}

#[test]
fn absurd_resolution_is_refused_quickly_without_allocating() {
    let dir = TempDir::new("absurd-resolution");
    let start = Instant::now();
    let out = render(&dir, &["--width", "32768", "--height", "32768"]);
    let took = start.elapsed();
    let err = assert_handled_error(&out, &dir);
    assert!(err.contains("memory") || err.contains("address"), "the error does not say why:\n{err}");
    assert!(took < Duration::from_secs(10), "refusing took {took:?}: did it allocate or render?");
}

#[test]
fn width_beyond_u32_is_a_usage_error() {
    let dir = TempDir::new("width-u32");
    let out = render(&dir, &["--width", "99999999999"]);
    // clap's own error: the same exit status as ours for a value out of range
    let err = assert_usage_error(&out, &dir);
    assert_mentions(&err, &["--width", "99999999999"]);
    let err = assert_usage_error(&render(&dir, &["--width", "0"]), &dir);
    assert_mentions(&err, &["width", "out of range"]);
}

/// One case of each kind of failure, with the exit status `trax --help` gives it (Ctrl-C's 130
/// is tested with the Ctrl-C tests below).
#[test]
fn the_exit_status_says_what_kind_of_failure_it_was() {
    let dir = TempDir::new("exit-status");
    for args in [&["--help"][..], &["render", "--help"]] {
        let help = stdout(&assert_ok(trax(&dir.path, args)));
        assert_mentions(&help, &["Exit status:", "  1 ", "  2 ", "  130 ", "Ctrl-C", "out of range"]);
    }
    let missing = dir.path.join("missing.obj");
    let config = dir.file("broken.config", "FPADD 2\n");
    let afile = dir.file("afile", "not a directory\n");
    let under_a_file = afile.join("report.json");
    for (what, args, status) in [
        ("a value out of range", vec!["--num-samples", "0"], USAGE),
        ("a value clap cannot read", vec!["--seed", "seven"], USAGE),
        ("an unknown flag", vec!["--no-such-flag"], USAGE),
        ("an unknown kernel", vec!["--step", "nope"], USAGE),
        ("flags that conflict", vec!["--timing", "--resume"], USAGE),
        ("a missing model", vec!["--model", path_arg(&missing)], FAILURE),
        ("a malformed config file", vec!["--config-file", path_arg(&config)], FAILURE),
        ("no saved render to resume", vec!["--resume"], FAILURE),
        ("an image the memory cannot hold", vec!["--width", "32768", "--height", "32768"], FAILURE),
        ("an output that cannot be written", vec!["--json", path_arg(&under_a_file)], FAILURE),
    ] {
        let out = render(&dir, &args);
        let err = stderr(&out);
        assert_eq!(out.status.code(), Some(status), "{what} ({args:?}): expected exit status {status}; stderr:\n{err}");
        assert_error(&out, &dir, status);
    }
    // done, and stopped by --max-passes as asked: 0
    assert_ok(render(&dir, &["--num-samples", "2", "--pass-samples", "1", "--max-passes", "1"]));
}

/// `Hardware::total_threads` multiplies the chip's u32 counts; each count is in range but
/// the product must not wrap past the "at most 2^24 hardware threads" check.
#[test]
fn hardware_thread_product_overflow_is_an_error() {
    let dir = TempDir::new("hardware-overflow");
    for args in [
        ["--num-TMs", "65536", "--num-thread-procs", "65536", "--num-l2s", "1"],
        ["--num-TMs", "65536", "--num-thread-procs", "256", "--num-l2s", "256"],
    ] {
        let out = render(&dir, &args);
        let err = assert_usage_error(&out, &dir);
        assert_mentions(&err, &["hardware threads"]);
    }
}

/// `--background R G B`: three finite numbers >= 0, once; anything else is a usage error
/// naming the flag, before anything is read or rendered.
#[test]
fn bad_backgrounds_are_usage_errors_naming_the_flag() {
    let dir = TempDir::new("bad-background");
    for (args, needles) in [
        (vec!["--background", "1", "-1", "0"], vec!["--background 1 -1 0", ">= 0"]),
        (vec!["--background", "nan", "0", "0"], vec!["--background NaN 0 0", "finite"]),
        (vec!["--background", "0", "inf", "0"], vec!["--background 0 inf 0", "finite"]),
        (vec!["--background", "0", "0", "0", "--background", "1", "1", "1"], vec!["--background", "once"]),
        // clap's own: too few numbers, or not numbers
        (vec!["--background", "1", "1"], vec!["--background", "3 values"]),
        (vec!["--background", "white", "0", "0"], vec!["--background", "white"]),
    ] {
        let err = assert_usage_error(&render(&dir, &args), &dir);
        assert_mentions(&err, &needles);
    }
    assert_ok(render(&dir, &["--background", "0", "0.5", "2"]));
}

#[test]
fn unknown_step_lists_the_kernels() {
    let dir = TempDir::new("unknown-step");
    let out = render(&dir, &["--step", "nope"]);
    let err = assert_usage_error(&out, &dir);
    assert_mentions(&err, &["nope", "available", "eyelight", "normals"]);
}

// ---------------------------------------------------------------------------------------
// Outputs

#[test]
fn successful_render_writes_png_and_exr_of_the_requested_size() {
    let dir = TempDir::new("success");
    let out = render(&dir, &[]);
    assert_success(&out);
    let (png, exr) = (dir.path.join("out.png"), dir.path.join("out.exr"));
    assert_eq!(png_size(&png), (16, 16));
    assert_exr(&exr);
    assert_mentions(&stdout(&out), &["Wrote", &png.display().to_string(), &exr.display().to_string()]);

    // Width and height are not swapped.
    let rect = dir.path.join("rect");
    let out = render_to(&dir, &rect, &["--width", "16", "--height", "9"]);
    assert_success(&out);
    assert_eq!(png_size(&dir.path.join("rect.png")), (16, 9));
}

#[test]
fn output_is_identical_whatever_the_host_thread_count() {
    let dir = TempDir::new("determinism");
    let runs: Vec<(Vec<u8>, Vec<u8>, serde_json::Value)> = ["1", "2"]
        .into_iter()
        .map(|threads| {
            let (_, report) = render_json(&dir, &format!("t{threads}"), &["--threads", threads, "--seed", "7"]);
            let text = format!("{report:#}");
            assert_eq!(report["stats"]["pixels"], 256, "{text}");
            assert_eq!(report["settings"]["width"], 16, "{text}");
            assert_eq!(report["settings"]["height"], 16, "{text}");
            assert_eq!(report["seed"], 7, "{text}");
            assert_eq!(report["timing"]["host_threads"].as_u64(), threads.parse().ok(), "{text}");
            let exr = fs::read(dir.path.join(format!("t{threads}.exr"))).expect("the EXR");
            let png = fs::read(dir.path.join(format!("t{threads}.png"))).expect("the PNG");
            (exr, png, report)
        })
        .collect();
    let ((exr1, png1, json1), (exr2, png2, json2)) = (&runs[0], &runs[1]);
    assert!(exr1 == exr2, "the EXR differs between --threads 1 and --threads 2");
    assert!(png1 == png2, "the PNG differs between --threads 1 and --threads 2");
    for key in ["stats", "settings", "scene", "kernel", "seed"] {
        assert_eq!(json1[key], json2[key], "`{key}` differs between --threads 1 and --threads 2");
    }
}

/// `--json`'s `settings.num_samples` is the samples a pixel the image holds, whatever the pass
/// size, which `samples.pass_samples` records apart; the camera samples counted agree.
#[test]
fn json_records_the_samples_rendered_and_the_pass_size_apart() {
    let dir = TempDir::new("json-samples");
    let pixels = 16 * 16;
    // (flags, samples in the image, --num-samples, passes, complete)
    for (tag, args, image, requested, passes, complete) in [
        ("one-short-pass", vec!["--num-samples", "4"], 4, 4, 1, true),
        ("three-passes", vec!["--num-samples", "40"], 40, 40, 3, true),
        ("stopped", vec!["--num-samples", "48", "--max-passes", "1"], 16, 48, 1, false),
    ] {
        let (_, r) = render_json(&dir, tag, &args);
        let context = format!("{args:?}: {r:#}");
        assert_eq!(r["settings"]["num_samples"], image, "{context}");
        assert_eq!(r["samples"]["per_pixel"], image, "{context}");
        assert_eq!(r["samples"]["requested"], requested, "{context}");
        assert_eq!(r["samples"]["pass_samples"], trax_course::render::DEFAULT_PASS_SAMPLES, "{context}");
        assert_eq!(r["samples"]["passes"], passes, "{context}");
        assert_eq!(r["samples"]["complete"], complete, "{context}");
        assert_eq!(r["stats"]["samples"], pixels * image, "{context}: camera samples");
    }
}

/// The two-pass splatting filters (step 02's extra credit) keep every sample of a pass in the
/// heap until the second pass gathers them: the heap is laid out for the samples of the largest
/// pass the render takes, never for more samples than it asks for. A single-sample render with
/// a large `--pass-samples` used to be refused as too big.
#[test]
fn splatting_filters_size_the_heap_by_the_samples_a_pass_takes() {
    use trax_sim::prelude::Kernel;
    let dir = TempDir::new("splat-heap");
    // the words the kernel asks for at `size`² pixels and `samples` samples a pixel
    let heap_for = |size: u32, samples: u32| {
        let settings =
            trax_sim::layout::Settings { width: size, height: size, num_samples: samples, ..Default::default() };
        step02_box_filter::TENT.heap_words(&settings)
    };
    // (--num-samples, --pass-samples, the samples of the largest pass)
    for (samples, pass, largest) in [(1, 1 << 20, 1), (1, 16, 1), (4, 16, 4), (40, 16, 16)] {
        let tag = format!("tent-{samples}-{pass}");
        let (samples, pass) = (samples.to_string(), pass.to_string());
        let size = ["--width", "32", "--height", "32"];
        let flags = ["--step", "tent-filter", "--num-samples", &samples, "--pass-samples", &pass];
        let (_, r) = render_json(&dir, &tag, &[&size[..], &flags[..]].concat());
        assert_eq!(r["settings"]["heap_words"], heap_for(32, largest), "{tag}: {}", r["settings"]);
    }
    assert_eq!(heap_for(32, 16), 16 * heap_for(32, 1));

    // A continuation lays out the heap of its own passes (4 samples here, 16 before), and gives
    // the bytes of the render that never stopped.
    let flags = ["--step", "tent-filter", "--pass-samples", "16", "--seed", "3"];
    assert_ok(render_to(&dir, &dir.path.join("whole"), &[&flags[..], &["--num-samples", "20"]].concat()));
    let parts = dir.path.join("parts");
    assert_ok(render_to(&dir, &parts, &[&flags[..], &["--num-samples", "20", "--max-passes", "1"]].concat()));
    let json = dir.path.join("resumed.json");
    let resumed = ["--num-samples", "20", "--resume", "--json", path_arg(&json)];
    assert_ok(render_to(&dir, &parts, &[&flags[..], &resumed[..]].concat()));
    let r = read_json(&json);
    assert_eq!(r["settings"]["heap_words"], heap_for(16, 4));
    for ext in ["exr", "png"] {
        let (a, b) = (dir.path.join(format!("whole.{ext}")), dir.path.join(format!("parts.{ext}")));
        assert!(read(&a) == read(&b), "{} and {} differ", a.display(), b.display());
    }
}

/// Step 05 treats every surface as diffuse: a path ends at a surface of `Kd` 0, so mirrors and
/// glass come out black. `trax steps` says so, and a render with step 05 of a scene that has
/// such surfaces warns, naming them; step 06 and scenes without them get no warning.
#[test]
fn step_05_warns_that_mirrors_and_glass_render_black() {
    let dir = TempDir::new("step05-mirrors");
    let steps = stdout(&assert_ok(trax(&dir.path, &["steps"])));
    let line = steps.lines().find(|l| l.contains("kajiya-path-tracing")).expect("step 05 in `trax steps`");
    assert_mentions(line, &["mirrors and glass", "black"]);

    let caustics = repo_path("scenes/caustics/caustics.obj");
    let warnings = |args: &[&str]| -> Vec<String> {
        let err = assert_success(&render(&dir, args));
        err.lines().filter(|l| l.starts_with("warning: ")).map(str::to_string).collect()
    };
    for step in ["5", "kajiya-path-tracing"] {
        let w = warnings(&["--step", step, "--model", path_arg(&caustics), "--num-samples", "1"]);
        assert_eq!(w.len(), 1, "--step {step}: {w:?}");
        assert_mentions(
            &w[0],
            &["caustics.obj", "'glass' (illum 7)", "'mirror' (illum 3)", "Kd 0", "black", "--step 6"],
        );
        // the light has Kd 0 too, but it emits: not black
        assert!(!w[0].contains("'light'"), "{}", w[0]);
    }
    assert_eq!(warnings(&["--step", "6", "--model", path_arg(&caustics), "--num-samples", "1"]), Vec::<String>::new());
    assert_eq!(warnings(&["--step", "5", "--num-samples", "1"]), Vec::<String>::new(), "the Cornell box");
}

/// `trax` with no arguments, the first command a newcomer runs, renders a clean Cornell box:
/// step 05 with more samples than `trax render`'s 1 (where pure path tracing leaves 91 % of the
/// pixels black). Every camera ray meets a surface that sees a light directly or after a bounce,
/// so at most 1 % of the pixels may stay black after 16 samples (0.6 % do, on this seed), and
/// the image's mean is within the clamp (nothing burnt out).
#[test]
fn the_command_with_no_arguments_renders_a_recognisable_cornell_box() {
    let dir = TempDir::new("no-arguments");
    let out = assert_ok(trax::<&str>(&dir.path, &[]));
    let samples = trax_course::render::FIRST_LOOK_SAMPLES;
    assert!(samples > 1);
    assert_mentions(
        &stdout(&out),
        &[
            &format!("kernel '{}'", trax_course::render::FIRST_LOOK_STEP),
            "512x512",
            &format!("{samples} sample(s) per pixel"),
        ],
    );
    // the images and nothing else (no saved sum: one pass)
    let mut written: Vec<String> =
        fs::read_dir(&dir.path).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    written.sort();
    assert_eq!(written, ["out.exr", "out.png"]);
    let (w, h, image) = trax_sim::output::read_exr(&dir.path.join("out.exr")).expect("the EXR");
    assert_eq!((w, h), (512, 512));
    let black = image.iter().filter(|c| c.max_element() <= 0.0).count();
    let share = black as f64 / image.len() as f64;
    println!("no arguments: {samples} samples a pixel, {:.1} % of the pixels black", 100.0 * share);
    assert!(share <= 0.01, "{:.1} % of the pixels are black", 100.0 * share);
    let mean = image.iter().map(|c| c.as_dvec3()).sum::<glam::DVec3>() / image.len() as f64;
    assert!(mean.min_element() > 0.05 && mean.max_element() < 1.0, "the image's mean is {mean}");
}

#[test]
fn steps_and_help() {
    let dir = TempDir::new("help");
    let out = trax(&dir.path, &["steps"]);
    assert_success(&out);
    assert_mentions(&stdout(&out), &["eyelight", "normals"]);

    // The top level lists the commands (its flags are the subcommands').
    let out = trax(&dir.path, &["--help"]);
    assert_success(&out);
    assert_mentions(&stdout(&out), &["render", "steps", "bench", "trax <COMMAND> --help"]);

    for args in [&["render", "--help"][..], &["help", "render"]] {
        let out = trax(&dir.path, args);
        assert_success(&out);
        assert_mentions(&stdout(&out), &["--model", "--view-file", "--num-samples", "--output-prefix", "--json"]);
    }
    assert_no_output(&dir);
}

#[test]
fn output_into_missing_directories_creates_them() {
    let dir = TempDir::new("nested-output");
    let prefix = dir.path.join("sub").join("deeper").join("out");
    let out = render_to(&dir, &prefix, &[]);
    assert_success(&out);
    let deeper = dir.path.join("sub").join("deeper");
    assert_eq!(png_size(&deeper.join("out.png")), (16, 16));
    assert_exr(&deeper.join("out.exr"));
}

#[test]
fn unwritable_output_prefix_is_an_error() {
    let dir = TempDir::new("unwritable-output");
    let afile = dir.file("afile", "not a directory\n");
    let out = render_to(&dir, &afile.join("out"), &[]);
    let err = assert_handled_error(&out, &dir);
    assert_mentions(&err, &["cannot", &afile.display().to_string()]);
    assert_eq!(fs::read_to_string(&afile).expect("read afile"), "not a directory\n", "afile was changed");
}

/// `--json` into a directory that does not exist creates it, as `--output-prefix` does;
/// `--json` under a plain file is a handled error naming it, found before anything is rendered.
#[test]
fn json_directories_are_created_and_bad_json_paths_are_errors() {
    let dir = TempDir::new("json-paths");
    let json = dir.path.join("no-such-dir").join("report.json");
    let out = render(&dir, &["--json", path_arg(&json)]);
    assert_eq!(out.status.code(), Some(0), "stderr:\n{}", stderr(&out));
    assert!(json.is_file());

    let dir = TempDir::new("json-under-file");
    let afile = dir.file("afile", "not a directory\n");
    let json = afile.join("report.json");
    let out = render(&dir, &["--json", path_arg(&json)]);
    let err = assert_handled_error(&out, &dir);
    assert_mentions(&err, &["cannot write", "is not a directory", &afile.display().to_string()]);
}

// ---------------------------------------------------------------------------------------
// Long renders: passes, --resume, Ctrl-C, tone mapping flags

#[test]
fn a_stopped_and_resumed_render_is_the_render_that_never_stopped() {
    let dir = TempDir::new("resume");
    let whole = dir.path.join("whole");
    let flags = ["--step", "6", "--num-samples", "48", "--pass-samples", "16", "--seed", "5"];
    assert_success(&render_to(&dir, &whole, &flags));
    // the same render, stopped after one pass of three, then resumed twice (one pass each)
    let parts = dir.path.join("parts");
    let mut stopped: Vec<&str> = flags.to_vec();
    stopped.extend(["--max-passes", "1"]);
    let out = render_to(&dir, &parts, &stopped);
    assert_success(&out);
    assert_mentions(&stdout(&out), &["Stopped after 16 samples a pixel", "--resume"]);
    assert!(dir.path.join("parts.accum").exists(), "no saved state after a stopped render");
    assert_ne!(read(&dir.path.join("parts.exr")), read(&dir.path.join("whole.exr")));
    stopped.push("--resume");
    assert_mentions(&stdout(&assert_ok(render_to(&dir, &parts, &stopped))), &["32 sample(s) per pixel in 2 passes"]);
    let mut resumed: Vec<&str> = flags.to_vec();
    resumed.push("--resume");
    assert_ok(render_to(&dir, &parts, &resumed));
    for ext in ["exr", "png"] {
        let (a, b) = (dir.path.join(format!("whole.{ext}")), dir.path.join(format!("parts.{ext}")));
        assert!(read(&a) == read(&b), "{} and {} differ", a.display(), b.display());
    }
    // a finished render can be taken further
    let mut more: Vec<&str> = vec!["--step", "6", "--num-samples", "64", "--pass-samples", "16", "--seed", "5"];
    more.push("--resume");
    assert_mentions(&stdout(&assert_ok(render_to(&dir, &parts, &more))), &["64 sample(s) per pixel in 4 passes"]);
}

#[test]
fn resume_refuses_a_state_of_another_render() {
    let dir = TempDir::new("resume-mismatch");
    let prefix = dir.path.join("saved");
    let flags = ["--step", "6", "--num-samples", "32", "--pass-samples", "16", "--max-passes", "1"];
    // nothing saved yet
    let mut args = flags.to_vec();
    args.push("--resume");
    let out = render_to(&dir, &prefix, &args);
    assert_eq!(out.status.code(), Some(FAILURE));
    assert_mentions(&stderr(&out), &["cannot read", "saved.accum"]);
    assert_ok(render_to(&dir, &prefix, &flags));
    let before = read(&dir.path.join("saved.exr"));
    let other_model = dir.model("other", GOOD_TRIANGLE);
    for (flag, value, needle) in [
        ("--seed", "9", "--seed"),
        ("--pass-samples", "8", "--pass-samples"),
        ("--width", "32", "--width"),
        ("--ray-depth", "3", "another scene, kernel or setting"),
        ("--step", "5", "another scene, kernel or setting"),
        ("--model", path_arg(&other_model), "another scene, kernel or setting"),
    ] {
        // the saved render's flags, with one changed
        let mut changed: Vec<&str> = args.clone();
        match changed.iter().position(|a| *a == flag) {
            Some(i) => changed[i + 1] = value,
            None => changed.extend([flag, value]),
        }
        let out = render_to(&dir, &prefix, &changed);
        assert_no_panic(&out);
        assert_eq!(out.status.code(), Some(FAILURE), "{flag} {value}: {}", stderr(&out));
        assert_mentions(&stderr(&out), &["cannot resume from", "saved.accum", needle]);
        assert_eq!(read(&dir.path.join("saved.exr")), before, "{flag} {value}: a refused resume rewrote the image");
    }
    // a damaged state names the file
    fs::write(dir.path.join("saved.accum"), b"TRAXACC1 but short").unwrap();
    let out = render_to(&dir, &prefix, &args);
    assert_eq!(out.status.code(), Some(FAILURE));
    assert_mentions(&stderr(&out), &["saved.accum", "not a saved render"]);
}

#[test]
fn bad_pass_and_tone_mapping_flags_are_errors_naming_the_flag() {
    let dir = TempDir::new("tonemap-flags");
    for (args, needles) in [
        (vec!["--tonemap", "aces2"], vec!["--tonemap aces2", "clamp, exposure, reinhard, filmic"]),
        (vec!["--exposure=-1"], vec!["--exposure"]),
        (vec!["--exposure", "inf"], vec!["--exposure"]),
        (vec!["--white", "NaN"], vec!["--white"]),
        (vec!["--white", "0"], vec!["--white"]),
        (vec!["--pass-samples", "0"], vec!["--pass-samples 0", "out of range"]),
        (vec!["--step", "6", "--gi-rays", "4"], vec!["--gi-rays 4", "only step 05", "'pure-path-tracing'"]),
        (vec!["--pass-samples", "99999999"], vec!["--pass-samples 99999999", "out of range"]),
        (vec!["--max-passes", "0"], vec!["--max-passes"]),
    ] {
        let out = render(&dir, &args);
        let err = assert_usage_error(&out, &dir);
        assert_mentions(&err, &needles);
    }
}

#[test]
fn tone_mapping_changes_the_png_and_never_the_exr() {
    let dir = TempDir::new("tonemap-exr");
    let mut images = Vec::new();
    for op in ["clamp", "exposure", "reinhard", "filmic"] {
        let prefix = dir.path.join(op);
        let out = assert_ok(render_to(&dir, &prefix, &["--step", "6", "--num-samples", "8", "--tonemap", op]));
        assert_mentions(&stdout(&out), &["PNG tone mapped: ", op]);
        images.push((read(&dir.path.join(format!("{op}.exr"))), read(&dir.path.join(format!("{op}.png")))));
    }
    for (exr, png) in &images[1..] {
        assert!(*exr == images[0].0, "tone mapping changed the linear EXR");
        assert!(*png != images[0].1, "an operator left the PNG as clamped");
    }
}

/// A `trax` started in the background, its stdout and stderr collected as they come.
#[cfg(unix)]
struct Running {
    child: std::process::Child,
    stdout: std::sync::Arc<std::sync::Mutex<Vec<u8>>>,
    stderr: std::sync::Arc<std::sync::Mutex<Vec<u8>>>,
    readers: Vec<std::thread::JoinHandle<()>>,
}

#[cfg(unix)]
impl Running {
    /// Starts `trax` with `args` in `dir`.
    fn start(dir: &Path, args: &[&str]) -> Running {
        use std::io::Read;
        use std::sync::{Arc, Mutex};
        let mut child = Command::new(env!("CARGO_BIN_EXE_trax"))
            .args(args)
            .current_dir(dir)
            .env("RUST_BACKTRACE", "0")
            .stdout(std::process::Stdio::piped())
            .stderr(std::process::Stdio::piped())
            .spawn()
            .expect("start trax");
        let mut readers = Vec::new();
        let mut collect = |pipe: Box<dyn std::io::Read + Send>| {
            let buffer = Arc::new(Mutex::new(Vec::new()));
            let sink = Arc::clone(&buffer);
            readers.push(std::thread::spawn(move || {
                let mut pipe = pipe;
                let mut chunk = [0u8; 4096];
                while let Ok(n @ 1..) = pipe.read(&mut chunk) {
                    sink.lock().expect("the output buffer").extend_from_slice(&chunk[..n]);
                }
            }));
            buffer
        };
        let stdout = collect(Box::new(child.stdout.take().expect("piped stdout")));
        let stderr = collect(Box::new(child.stderr.take().expect("piped stderr")));
        Running { child, stdout, stderr, readers }
    }

    fn stdout_so_far(&self) -> String {
        String::from_utf8_lossy(&self.stdout.lock().expect("the output buffer")).into_owned()
    }

    /// Polls `ready` until it holds. Fails at once if `trax` exits first (showing its status
    /// and stderr: a panic, an error), and after `limit` if it is still running.
    #[track_caller]
    fn wait_until(&mut self, what: &str, limit: Duration, ready: impl Fn(&Running) -> bool) {
        let start = Instant::now();
        while !ready(self) {
            if let Some(status) = self.child.try_wait().expect("poll trax") {
                let out = self.output(status);
                panic!("trax exited before {what} ({status}); stderr:\n{}", stderr(&out));
            }
            if start.elapsed() > limit {
                let so_far = String::from_utf8_lossy(&self.stderr.lock().expect("the output buffer")).into_owned();
                panic!("{what}: not within {limit:?}; stderr so far:\n{so_far}");
            }
            std::thread::sleep(Duration::from_millis(20));
        }
    }

    /// Sends Ctrl-C (SIGINT), through the shell's own `kill`, there even where no kill program
    /// is installed.
    fn interrupt(&self) {
        let kill = Command::new("sh").args(["-c", &format!("kill -INT {}", self.child.id())]).status().expect("run sh");
        assert!(kill.success(), "kill -INT failed");
    }

    /// Waits for `trax` to exit (killing it and failing after `limit`) and returns what it
    /// wrote.
    #[track_caller]
    fn finish(mut self, limit: Duration) -> Output {
        let start = Instant::now();
        loop {
            if let Some(status) = self.child.try_wait().expect("poll trax") {
                return self.output(status);
            }
            if start.elapsed() > limit {
                let _ = self.child.kill();
                let status = self.child.wait().expect("wait for trax");
                let out = self.output(status);
                panic!("trax still running after {limit:?}; killed. stderr:\n{}", stderr(&out));
            }
            std::thread::sleep(Duration::from_millis(20));
        }
    }

    /// The output of a `trax` that has exited with `status`.
    fn output(&mut self, status: std::process::ExitStatus) -> Output {
        for reader in self.readers.drain(..) {
            reader.join().expect("an output reader");
        }
        let take = |b: &std::sync::Mutex<Vec<u8>>| std::mem::take(&mut *b.lock().expect("the output buffer"));
        Output { status, stdout: take(&self.stdout), stderr: take(&self.stderr) }
    }
}

/// How long the tests below wait for `trax` to reach a point, or to exit, before failing.
#[cfg(unix)]
const PATIENCE: Duration = Duration::from_secs(120);

/// The wait on a background `trax` fails as soon as the process is gone, instead of waiting
/// its time out on a file that will never come.
#[cfg(unix)]
#[test]
#[should_panic(expected = "trax exited before the first pass")]
fn waiting_on_a_trax_that_has_exited_fails_at_once() {
    // exits at once with a usage error, writing nothing
    let mut running = Running::start(&std::env::temp_dir(), &["render", "--width", "0"]);
    running.wait_until("the first pass", PATIENCE, |_| false);
}

/// Ctrl-C (SIGINT) in the middle of a long render: the finished passes, and the finished blocks
/// of the pass it stopped, are written, exit status 130; `--resume` goes on from there, to the
/// very bytes of a render that never stopped.
#[cfg(unix)]
#[test]
fn ctrl_c_writes_the_image_so_far_and_resume_loses_no_sample() {
    let dir = TempDir::new("ctrl-c");
    let prefix = dir.out();
    let args = ["render", "--quiet", "--step", "6", "--width", "64", "--height", "64", "--pass-samples", "4"];
    let mut running = Running::start(
        &dir.path,
        &[&args[..], &["--num-samples", "1000000", "--output-prefix", path_arg(&prefix)]].concat(),
    );
    let state = dir.path.join("out.accum");
    running.wait_until("the first pass is saved", PATIENCE, |_| state.exists());
    running.interrupt();
    let out = running.finish(PATIENCE);
    assert_no_panic(&out);
    assert_eq!(out.status.code(), Some(INTERRUPTED), "stderr:\n{}", stderr(&out));
    assert_mentions(&stderr(&out), &["interrupted"]);
    assert_mentions(&stdout(&out), &["Stopped after", "--resume"]);
    assert_eq!(png_size(&dir.path.join("out.png")), (64, 64));
    assert_exr(&dir.path.join("out.exr"));
    // every pixel has at least the samples of the finished passes
    let saved = stdout(&out);
    let samples: u32 = saved
        .split("Stopped after ")
        .nth(1)
        .and_then(|s| s.split(' ').next())
        .and_then(|n| n.parse().ok())
        .expect("the sample count in the message");
    assert!(samples >= 4 && samples.is_multiple_of(4), "{samples} samples: not whole passes");
    // resume past the stop; the same total without a stop gives the same bytes
    let total = (samples + 12).to_string();
    let out = trax(
        &dir.path,
        &[&args[..], &["--num-samples", &total, "--output-prefix", path_arg(&prefix), "--resume"]].concat(),
    );
    assert_mentions(&stdout(&assert_ok(out)), &[&format!("{total} sample(s) per pixel")]);
    let whole = dir.path.join("whole");
    assert_ok(trax(&dir.path, &[&args[..], &["--num-samples", &total, "--output-prefix", path_arg(&whole)]].concat()));
    for ext in ["exr", "png"] {
        let (a, b) = (dir.path.join(format!("out.{ext}")), dir.path.join(format!("whole.{ext}")));
        assert!(read(&a) == read(&b), "the resumed {} differs from the render that never stopped", a.display());
    }
}

/// Ctrl-C in a timed render: all or nothing, so nothing is written, and the exit status is
/// 130 all the same.
#[cfg(unix)]
#[test]
fn ctrl_c_stops_a_timed_render_without_writing_anything() {
    let dir = TempDir::new("ctrl-c-timed");
    let prefix = dir.out();
    let mut running = Running::start(
        &dir.path,
        &[
            "render",
            "--quiet",
            "--step",
            "6",
            "--width",
            "128",
            "--height",
            "128",
            "--num-samples",
            "4096",
            "--timing",
            "--output-prefix",
            path_arg(&prefix),
        ],
    );
    // the machine is printed just before the first pixel
    running.wait_until("the timed render starts", PATIENCE, |r| r.stdout_so_far().contains("# Machine simulated"));
    running.interrupt();
    let out = running.finish(PATIENCE);
    assert_no_panic(&out);
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(INTERRUPTED), "stderr:\n{err}");
    // after the notice that the first Ctrl-C prints, the one error line
    let error = err.lines().find(|l| l.starts_with("error: ")).unwrap_or_else(|| panic!("no error line:\n{err}"));
    assert_mentions(error, &["interrupted", "--timing", "nothing written"]);
    assert!(!stdout(&out).contains("Wrote"), "stdout claims a write:\n{}", stdout(&out));
    assert_no_output(&dir);
}

#[test]
fn tonemap_rereads_an_exr_into_the_png_a_render_writes() {
    let dir = TempDir::new("tonemap-cmd");
    let flags = ["--step", "6", "--num-samples", "8"];
    let clamp = dir.path.join("clamp");
    assert_ok(render_to(&dir, &clamp, &[&flags[..], &["--tonemap", "clamp"]].concat()));
    let reinhard = dir.path.join("reinhard");
    assert_ok(render_to(&dir, &reinhard, &[&flags[..], &["--tonemap", "reinhard"]].concat()));
    let exr = dir.path.join("clamp.exr");
    let out = trax(&dir.path, &["tonemap", path_arg(&exr), "--output", "after.png", "--before", "before.png"]);
    assert_mentions(&stdout(&assert_ok(out)), &["Wrote before.png (clamped)", "Wrote after.png (reinhard"]);
    assert!(read(&dir.path.join("before.png")) == read(&dir.path.join("clamp.png")));
    assert!(read(&dir.path.join("after.png")) == read(&dir.path.join("reinhard.png")));
    // bad input: named, nothing written
    for (args, needle, status) in [
        (vec!["tonemap", "missing.exr", "-o", "x.png"], "missing.exr", FAILURE),
        (vec!["tonemap", "clamp.png", "-o", "x.png"], "not an OpenEXR image", FAILURE),
        (vec!["tonemap", "clamp.exr", "-o", "x.png", "--tonemap", "sepia"], "--tonemap sepia", USAGE),
    ] {
        let out = trax(&dir.path, &args);
        assert_no_panic(&out);
        assert_eq!(out.status.code(), Some(status), "{args:?}: {}", stderr(&out));
        assert_mentions(&stderr(&out), &[needle]);
        assert!(!dir.path.join("x.png").exists());
    }
}

#[test]
fn bench_times_both_path_tracers_by_default() {
    let dir = TempDir::new("bench");
    let out = trax(&dir.path, &["bench", "--size", "16", "--num-samples", "2", "--runs", "2"]);
    let text = stdout(&assert_ok(out));
    assert_mentions(
        &text,
        &["kernel 'kajiya-path-tracing'", "kernel 'pure-path-tracing'", "camera samples/s", "rays/s"],
    );
    let out = trax(
        &dir.path,
        &["bench", "--size", "16", "--num-samples", "1", "--runs", "1", "--step", "2", "--step", "eyelight"],
    );
    let text = stdout(&assert_ok(out));
    assert_mentions(&text, &["kernel 'box-filter'", "kernel 'eyelight'"]);
    assert!(!text.contains("kajiya"));
    for (args, needle) in [(vec!["bench", "--runs", "0"], "--runs 0"), (vec!["bench", "--step", "nope"], "nope")] {
        let out = trax(&dir.path, &args);
        assert_no_panic(&out);
        assert_eq!(out.status.code(), Some(USAGE), "{args:?}: {}", stderr(&out));
        assert_mentions(&stderr(&out), &[needle]);
    }
}

// ---------------------------------------------------------------------------------------
// The timing model

#[test]
fn a_bad_config_file_names_file_and_line() {
    let dir = TempDir::new("bad-config");
    let config = dir.file("broken.config", "# a machine\nFPADD 2 2\nFPMUL 2 many\n");
    let out = render(&dir, &["--config-file", path_arg(&config)]);
    let err = assert_handled_error(&out, &dir);
    assert_names_line(&err, &config, 3);
    assert_mentions(&err, &["FPMUL"]);
    // A file that is not there names the file.
    let missing = dir.path.join("none.config");
    let err = assert_handled_error(&render(&dir, &["--config-file", path_arg(&missing)]), &dir);
    assert_mentions(&err, &[path_arg(&missing)]);
    // A machine whose memory cannot hold the image.
    let default = fs::read_to_string(repo_path("configs/default.config")).unwrap();
    let small = dir.file("small.config", &default.replace("MEMORY 100 536870912", "MEMORY 100 1000"));
    let err = assert_handled_error(&render(&dir, &["--config-file", path_arg(&small)]), &dir);
    assert_mentions(&err, &["MEMORY", "small.config", "1000"]);
}

#[test]
fn timing_with_pass_flags_is_an_error_naming_both() {
    let dir = TempDir::new("timing-conflicts");
    for (args, needles) in [
        (vec!["--timing", "--resume"], vec!["--resume", "--timing", "one pass"]),
        (vec!["--l1-off", "--pass-samples", "4"], vec!["--pass-samples 4", "--l1-off"]),
        (vec!["--l2-off", "--max-passes", "1"], vec!["--max-passes 1", "--l2-off"]),
    ] {
        let out = render(&dir, &args);
        let err = assert_usage_error(&out, &dir);
        assert_mentions(&err, &needles);
    }
}

#[test]
fn a_timed_render_prints_the_machine_and_the_report_and_json_holds_the_numbers() {
    let dir = TempDir::new("timed");
    let json = dir.path.join("stats.json");
    let config = dir.file("small.config", &fs::read_to_string(repo_path("configs/tiny.config")).unwrap());
    let out = render(
        &dir,
        &["--step", "1", "--config-file", path_arg(&config), "--num-cores", "2", "--l2-off", "--json", path_arg(&json)],
    );
    assert_success(&out);
    let text = stdout(&out);
    // The machine first, then the functional counts, then simtrax's report.
    let machine = text.find("# Machine simulated (from").expect("the machine is printed");
    let functional = text.find("Functional statistics").expect("the functional report");
    let report = text.find("first-order model").expect("the banner");
    assert!(machine < functional && functional < report, "{text}");
    assert_mentions(
        &text,
        &[
            "small.config",
            "MEMORY 50",
            "= 2 TM(s)",
            "L2 off (--l2-off)",
            "Dynamic Instruction Mix:",
            "Issue statistics:",
            "Module Utilization",
            "System-wide L1 stats (sum of all TMs):",
            "Bandwidth numbers for 1000MHz clock (GB/s):",
            "FPS Statistics:",
            "   Total clock cycles: \t\t ",
        ],
    );
    let cycles: u64 = text
        .lines()
        .find_map(|l| l.strip_prefix("   Total clock cycles: \t\t "))
        .and_then(|n| n.trim().parse().ok())
        .expect("a cycle count");
    let report = read_json(&json);
    let timing = &report["timing"];
    assert_eq!(timing["cycles"].as_u64(), Some(cycles));
    assert_eq!(timing["num_tms"].as_u64(), Some(2));
    assert_eq!(timing["machine"]["l2_on"], false);
    assert_eq!(timing["machine"]["config"]["memory"]["latency"], 50);
    assert_eq!(timing["l2"][0]["accesses"], 0);
    assert!(timing["derived"]["fps"].as_f64().unwrap() > 0.0);
    assert!(timing["host_threads"].as_u64().is_some());

    // An untimed render's JSON has no model numbers, and the same image.
    let (_, untimed) = render_json(&dir, "plain", &["--step", "1", "--num-cores", "2"]);
    assert!(untimed["timing"].get("cycles").is_none());
    assert_eq!(untimed["stats"], report["stats"]);
    assert_eq!(fs::read(dir.path.join("plain.exr")).unwrap(), fs::read(dir.path.join("out.exr")).unwrap());
}

#[test]
fn render_help_explains_the_timing_flags() {
    let dir = TempDir::new("timing-help");
    let out = trax(&dir.path, &["render", "--help"]);
    assert_success(&out);
    assert_mentions(
        &stdout(&out),
        &["--timing", "--config-file", "--l1-off", "--l2-off", "--num-TMs", "num-cores", "first-order"],
    );
}
