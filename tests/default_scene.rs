//! `trax` with no arguments renders the Cornell box from any directory, wherever the binary is:
//! the default scene is built into it, not looked for in the source tree it was built from.

mod support;
use support::TempDir;

use std::fs;
use std::path::Path;
use std::process::Command;

/// Width and height from a PNG's IHDR chunk.
fn png_size(path: &Path) -> (u32, u32) {
    let bytes = fs::read(path).unwrap();
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "{} is not a PNG", path.display());
    let be = |at: usize| u32::from_be_bytes(bytes[at..at + 4].try_into().unwrap());
    (be(16), be(20))
}

#[test]
fn a_moved_binary_renders_the_built_in_cornell_box_with_no_arguments() {
    let (bin_dir, work) = (TempDir::new("bin"), TempDir::new("work"));
    let trax = bin_dir.path.join("trax");
    fs::copy(env!("CARGO_BIN_EXE_trax"), &trax).unwrap();

    let out = Command::new(&trax).current_dir(&work.path).output().unwrap();
    let (stdout, stderr) = (String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr));
    assert!(out.status.success(), "trax failed: {}\nstdout:\n{stdout}\nstderr:\n{stderr}", out.status);
    // The scene came from the binary, not from the source tree's scenes/.
    let source = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes");
    assert!(stdout.contains("<built-in>/cornell/cornell.obj (32 triangles"), "{stdout}");
    assert!(!stdout.contains(&*source.to_string_lossy()), "{stdout}");
    assert!(!stderr.contains("warning"), "the built-in scene has its view and light: {stderr}");
    // The images appear where trax was run, not beside the binary.
    assert_eq!(png_size(&work.path.join("out.png")), (512, 512));
    let exr = fs::read(work.path.join("out.exr")).unwrap();
    assert_eq!(&exr[..4], &[0x76, 0x2f, 0x31, 0x01], "out.exr is an OpenEXR file");
    let beside: Vec<_> = fs::read_dir(&bin_dir.path).unwrap().map(|e| e.unwrap().file_name()).collect();
    assert_eq!(beside, ["trax"]);
}
