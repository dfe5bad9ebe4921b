//! Memory images in files: what `memfile::write` writes, what `memfile::read` accepts.

mod common;

use std::path::PathBuf;

use glam::Vec3;
use trax_sim::layout::{Settings, header};
use trax_sim::machine::Machine;
use trax_sim::memfile;

fn machine() -> Machine {
    let scene = common::scene(&[[Vec3::new(0.0, 0.0, -2.0), Vec3::new(1.0, 0.0, -2.0), Vec3::new(0.0, 1.0, -2.0)]]);
    let settings = Settings { width: 3, height: 2, heap_words: 5, ..Settings::default() };
    Machine::load(&scene, &settings).unwrap()
}

/// A fresh directory for one test.
fn dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("trax-memfile-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn the_file_is_the_words_before_end_little_endian() {
    let m = machine();
    let end = m.layout().end as usize;
    let words = memfile::image_words(&m);
    assert_eq!(words.len(), end, "mem[0 .. END), without the queue words and the heap");
    assert_eq!(words, m.memory().snapshot(0, end));
    assert_eq!(words[header::END_MEMORY as usize] as usize, end);

    let d = dir("layout");
    let path = d.join("image.mem");
    memfile::write(&m, &path).unwrap();
    let bytes = std::fs::read(&path).unwrap();
    assert_eq!(bytes.len(), 4 * end);
    // word 1 is the width, 3: bytes 4..8 are 03 00 00 00
    assert_eq!(&bytes[4..8], &[3, 0, 0, 0]);
    // word 2 is 1/3 as a float, least significant byte first
    assert_eq!(&bytes[8..12], &(1.0f32 / 3.0).to_bits().to_le_bytes());
    assert_eq!(memfile::read(&path).unwrap(), words);
    // Only the image is left in the directory: the temporary file was renamed.
    let names: Vec<_> = std::fs::read_dir(&d).unwrap().map(|e| e.unwrap().file_name()).collect();
    assert_eq!(names, ["image.mem"]);
}

#[test]
fn writing_replaces_a_file_whole() {
    let d = dir("replace");
    let path = d.join("image.mem");
    std::fs::write(&path, vec![0xAB; 100_000]).unwrap();
    memfile::write(&machine(), &path).unwrap();
    assert_eq!(memfile::read(&path).unwrap(), memfile::image_words(&machine()));
}

#[test]
fn a_bad_path_is_an_error_naming_it_and_writes_nothing() {
    let d = dir("bad-path");
    let missing = d.join("no such directory").join("image.mem");
    let err = memfile::write(&machine(), &missing).unwrap_err();
    assert_eq!(err.path, missing);
    let text = err.to_string();
    assert!(text.starts_with(&missing.display().to_string()), "{text}");
    assert!(text.contains("cannot write the memory image"), "{text}");
    // A directory is not a file to write.
    let err = memfile::write(&machine(), &d).unwrap_err();
    assert!(err.to_string().contains("cannot write the memory image"), "{err}");
    assert!(std::fs::read_dir(&d).unwrap().next().is_none(), "nothing is left behind");
}

#[test]
fn reading_checks_that_the_file_is_an_image() {
    let d = dir("read");
    let words = memfile::image_words(&machine());
    let bytes = memfile::to_bytes(&words);
    let cases: [(&str, Vec<u8>, &str); 4] = [
        ("odd.mem", bytes[..bytes.len() - 1].to_vec(), "not a whole number of 4-byte words"),
        ("short.mem", bytes[..4 * 41].to_vec(), "shorter than the memory image's 42-word header"),
        ("cut.mem", bytes[..bytes.len() - 4].to_vec(), "header word 14 (END) is"),
        ("long.mem", [bytes.clone(), vec![0; 8]].concat(), "but the file holds"),
    ];
    for (name, content, expected) in cases {
        let path = d.join(name);
        std::fs::write(&path, content).unwrap();
        let err = memfile::read(&path).unwrap_err();
        assert_eq!(err.path, path);
        assert_eq!(err.line, None);
        assert!(err.message.contains(expected), "{name}: {err}");
    }
    let err = memfile::read(&d.join("absent.mem")).unwrap_err();
    assert!(err.message.starts_with("cannot read the file"), "{err}");
}
