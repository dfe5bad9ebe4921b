//! `trax render --write-mem-file [--mem-file FILE]`: simtrax's memory image dump. The file is
//! the image the flags lay out (the same words as trax-sim's loader gives), written whole or
//! not at all, and nothing is rendered; a path that cannot be written is a clear error.

mod support;
use support::{TempDir, text, trax};

use std::fs;
use std::path::{Path, PathBuf};

use trax_sim::layout::{Hardware, Settings, header};
use trax_sim::machine::Machine;
use trax_sim::memfile;
use trax_sim::scene::{ScenePaths, load_scene};

/// The inputs simtrax's own dumps were written from (trax-sim's test fixture).
fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("trax-sim/tests/simtrax").join(name)
}

/// The settings of simtrax's tilted 40x24 dump, as flags and as trax-sim settings.
const TILTED: [&str; 14] = [
    "--width",
    "40",
    "--height",
    "24",
    "--num-samples",
    "3",
    "--ray-depth",
    "5",
    "--epsilon",
    "0.001",
    "--num-TMs",
    "3",
    "--num-thread-procs",
    "5",
];

fn tilted_settings() -> Settings {
    Settings {
        width: 40,
        height: 24,
        num_samples: 3,
        ray_depth: 5,
        epsilon: 0.001,
        hardware: Hardware { num_l2s: 1, num_tms: 3, thread_procs: 5, threads_per_proc: 1 },
        ..Settings::default()
    }
}

fn scene_flags() -> Vec<String> {
    let f = |n: &str| fixture(n).display().to_string();
    vec![
        "--model".into(),
        f("cornell-no-final-newline.obj"),
        "--view-file".into(),
        f("tilted.simtrax.view"),
        "--light-file".into(),
        f("cornell.simtrax.light"),
    ]
}

#[test]
fn writes_the_image_the_flags_lay_out_and_renders_nothing() {
    let dir = TempDir::new("tilted");
    let scene = scene_flags();
    let mut args: Vec<&str> = vec!["render", "--write-mem-file", "--mem-file", "tilted.mem"];
    args.extend(scene.iter().map(String::as_str));
    args.extend(TILTED);
    let out = trax(&dir.path, &args);
    assert!(out.status.success(), "{}\n{}", text(&out.stdout), text(&out.stderr));
    assert!(text(&out.stdout).contains("Wrote tilted.mem"), "{}", text(&out.stdout));
    assert_eq!(dir.names(), ["tilted.mem"], "the image and nothing else: no PNG, EXR or saved sum");

    let words = memfile::read(&dir.path.join("tilted.mem")).unwrap();
    // the flags, in the header
    let h = |k: i32| words[k as usize];
    assert_eq!((h(header::XRES), h(header::YRES)), (40, 24));
    assert_eq!((h(header::NUM_SAMPLES), h(header::RAY_DEPTH)), (3, 5), "the whole --num-samples, not a pass");
    assert_eq!(f32::from_bits(h(header::EPSILON)), 0.001);
    assert_eq!((h(header::NUM_TMS), h(header::THREADS)), (3, 15));
    // and word for word what trax-sim's loader lays out from the same files and settings
    let paths = ScenePaths {
        model: fixture("cornell-no-final-newline.obj"),
        view: Some(fixture("tilted.simtrax.view")),
        light: Some(fixture("cornell.simtrax.light")),
    };
    let machine = Machine::load(&load_scene(&paths).unwrap(), &tilted_settings()).unwrap();
    assert_eq!(words, memfile::image_words(&machine));
    // no kernel's heap: the last address is END + 1 (the two queue words)
    assert_eq!(h(header::MEM_SIZE), h(header::END_MEMORY) + 1);
}

#[test]
fn the_default_file_is_memory_mem_and_an_old_one_is_replaced_whole() {
    let dir = TempDir::new("default");
    fs::write(dir.path.join("memory.mem"), vec![0xEE; 3_000_000]).unwrap();
    let out = trax(&dir.path, &["render", "--write-mem-file", "--width", "8", "--height", "4"]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let words = memfile::read(&dir.path.join("memory.mem")).unwrap();
    assert_eq!((words[header::XRES as usize], words[header::YRES as usize]), (8, 4));
    assert_eq!(dir.names(), ["memory.mem"]);
}

#[test]
fn a_path_that_cannot_be_written_is_an_error_naming_it() {
    let dir = TempDir::new("bad-path");
    let target = dir.path.join("no such directory").join("image.mem");
    let out = trax(&dir.path, &["render", "--write-mem-file", "--mem-file", &target.display().to_string()]);
    assert_eq!(out.status.code(), Some(1), "{}", text(&out.stderr));
    let err = text(&out.stderr);
    assert!(err.starts_with(&format!("error: {}: cannot write the memory image: ", target.display())), "{err}");
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(dir.names().is_empty(), "nothing written: {:?}", dir.names());
}

#[test]
fn a_failed_load_leaves_an_old_file_as_it_was() {
    let dir = TempDir::new("bad-scene");
    let old = dir.path.join("image.mem");
    fs::write(&old, b"old").unwrap();
    let model = dir.path.join("bad.obj");
    fs::write(&model, "v 0 0 0\nv 1 2\n").unwrap();
    let out = trax(
        &dir.path,
        &["render", "--write-mem-file", "--mem-file", "image.mem", "--model", &model.display().to_string()],
    );
    assert_eq!(out.status.code(), Some(1));
    assert!(text(&out.stderr).contains("bad.obj:2:"), "{}", text(&out.stderr));
    assert_eq!(fs::read(&old).unwrap(), b"old");
    assert_eq!(dir.names(), ["bad.obj", "image.mem"]);
}

#[test]
fn mem_file_alone_is_refused_trax_cannot_load_an_image() {
    let dir = TempDir::new("alone");
    fs::write(dir.path.join("image.mem"), b"").unwrap();
    let out = trax(&dir.path, &["render", "--mem-file", "image.mem"]);
    assert_eq!(out.status.code(), Some(2), "a command-line error");
    assert!(text(&out.stderr).contains("--write-mem-file"), "{}", text(&out.stderr));
    assert_eq!(dir.names(), ["image.mem"], "nothing rendered");
}
