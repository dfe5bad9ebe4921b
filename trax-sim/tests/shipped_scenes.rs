//! The scene files under `scenes/` load in simtrax as they load here (scenes/README.md):
//! `.view` and `.light` files hold numbers only (simtrax's `fscanf` stops at a `#` comment),
//! and an OBJ file's last line is a comment (simtrax reads the last line twice).

use std::path::{Path, PathBuf};

use trax_sim::scene::{read_light_file, read_view_file};

/// Every file under `scenes/` whose name ends with `.ext`, sorted.
fn shipped(ext: &str) -> Vec<PathBuf> {
    fn walk(dir: &Path, ext: &str, out: &mut Vec<PathBuf>) {
        for entry in std::fs::read_dir(dir).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                walk(&path, ext, out);
            } else if path.extension().is_some_and(|e| e == ext) {
                out.push(path);
            }
        }
    }
    let mut out = Vec::new();
    walk(&Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenes"), ext, &mut out);
    out.sort();
    out
}

/// The file's whitespace-separated tokens, each of which must be a number as C's `%f` reads
/// it (no comments, no words).
fn numbers_only(path: &Path) -> Vec<f32> {
    let text = std::fs::read_to_string(path).unwrap();
    text.split_whitespace()
        .map(|t| {
            t.parse::<f32>().unwrap_or_else(|_| {
                panic!("{}: `{t}` is not a number; simtrax's reader would stop here", path.display())
            })
        })
        .collect()
}

#[test]
fn view_files_are_fifteen_plain_numbers() {
    let views = shipped("view");
    assert!(views.len() >= 2, "the Cornell box's and the caustics scene's: {views:?}");
    for path in views {
        let numbers = numbers_only(&path);
        assert_eq!(numbers.len(), 15, "{}: simtrax reads exactly 15 numbers", path.display());
        let view = read_view_file(&path).unwrap();
        let ours = [view.eye.to_array(), view.gaze.to_array(), view.up.to_array()].concat();
        let rest = [view.aperture, view.left, view.right, view.bottom, view.top, view.distance];
        assert_eq!(
            [ours, rest.to_vec()].concat(),
            numbers,
            "{}: our reader reads the numbers in order",
            path.display()
        );
    }
}

#[test]
fn light_files_start_with_the_position_in_plain_numbers() {
    let lights = shipped("light");
    assert!(lights.len() >= 3, "cornell, area-only and caustics: {lights:?}");
    for path in lights {
        let numbers = numbers_only(&path);
        assert!(numbers.len() == 3 || numbers.len() == 6, "{}: position, then optionally intensity", path.display());
        let light = read_light_file(&path).unwrap();
        // simtrax reads the first three, the position; ours may add the intensity.
        assert_eq!(light.position.to_array(), numbers[..3], "{}", path.display());
        if numbers.len() == 6 {
            assert_eq!(light.intensity.to_array(), numbers[3..], "{}", path.display());
        }
    }
}

#[test]
fn obj_files_end_with_a_comment_line() {
    let models = shipped("obj");
    assert!(models.len() >= 2, "{models:?}");
    for path in models {
        let text = std::fs::read_to_string(&path).unwrap();
        let last = text.lines().last().unwrap_or("");
        assert!(
            last.starts_with('#'),
            "{}: the last line is `{last}`; simtrax reads a file's last line twice, so it must be a comment",
            path.display()
        );
    }
}
