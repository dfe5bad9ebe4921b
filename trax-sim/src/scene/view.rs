//! Readers for TRaX `.view` and `.light` files.
//!
//! Both are plain lists of whitespace-separated numbers that may span lines; `#` starts a
//! comment that runs to the end of the line. simtrax's reader stops at a comment, so files meant
//! for simtrax too (the shipped scenes) hold numbers only.

use std::path::Path;

use glam::Vec3;

use super::{MemoryFiles, PointLight, SceneError, View};

/// The fifteen numbers of a view file, in file order.
const VIEW_FIELDS: [&str; 15] = [
    "eye x",
    "eye y",
    "eye z",
    "gaze direction x",
    "gaze direction y",
    "gaze direction z",
    "up x",
    "up y",
    "up z",
    "aperture",
    "left",
    "right",
    "bottom",
    "top",
    "distance",
];

/// One number of a view or light file with the line it is on.
#[derive(Clone, Copy, Debug)]
struct Number {
    value: f32,
    line: usize,
}

/// The part of a line before a `#` comment.
fn strip_comment(line: &str) -> &str {
    match line.find('#') {
        Some(i) => &line[..i],
        None => line,
    }
}

/// Splits `text` into numbers. `what` names the values for a message about a bad token
/// (given the index of the number being read).
fn numbers(text: &str, path: &Path, what: impl Fn(usize) -> String) -> Result<(Vec<Number>, usize), SceneError> {
    let mut out = Vec::new();
    let mut last_line = 1;
    for (i, line) in text.lines().enumerate() {
        let line_no = i + 1;
        last_line = line_no;
        for token in strip_comment(line).split_whitespace() {
            let value: f32 = token.parse().map_err(|_| {
                SceneError::new(
                    path,
                    Some(line_no),
                    format!("`{token}` is not a number (expected {})", what(out.len())),
                )
            })?;
            out.push(Number { value, line: line_no });
        }
    }
    Ok((out, last_line))
}

fn check_finite(n: &Number, name: &str, path: &Path) -> Result<(), SceneError> {
    if n.value.is_finite() {
        Ok(())
    } else {
        Err(SceneError::new(path, Some(n.line), format!("{name} is {}; it must be a finite number", n.value)))
    }
}

/// Parses the text of a TRaX `.view` file: 15 numbers,
/// `eye(3) gaze_dir(3) up(3) aperture left right bottom top distance`.
///
/// The gaze is a direction, not a look-at point. Gaze and up are returned as written (not
/// normalised).
pub fn parse_view(text: &str, path: &Path) -> Result<View, SceneError> {
    let field = |i: usize| VIEW_FIELDS.get(i).copied().unwrap_or("nothing more").to_string();
    let (nums, last_line) = numbers(text, path, field)?;

    if nums.len() < VIEW_FIELDS.len() {
        let missing = VIEW_FIELDS[nums.len()..].join(", ");
        return Err(SceneError::new(
            path,
            Some(nums.last().map_or(last_line, |n| n.line)),
            format!(
                "found {} numbers but a view file needs 15 \
                 (eye, gaze direction, up, aperture, left, right, bottom, top, distance): \
                 missing {missing}",
                nums.len()
            ),
        ));
    }
    if let Some(extra) = nums.get(VIEW_FIELDS.len()) {
        return Err(SceneError::new(
            path,
            Some(extra.line),
            format!("found {} numbers but a view file has exactly 15; the 16th is {}", nums.len(), extra.value),
        ));
    }
    for (n, name) in nums.iter().zip(VIEW_FIELDS) {
        check_finite(n, name, path)?;
    }

    let v = |i: usize| Vec3::new(nums[i].value, nums[i + 1].value, nums[i + 2].value);
    let err = |i: usize, msg: &str| Err(SceneError::new(path, Some(nums[i].line), msg));
    let view = View {
        eye: v(0),
        gaze: v(3),
        up: v(6),
        aperture: nums[9].value,
        left: nums[10].value,
        right: nums[11].value,
        bottom: nums[12].value,
        top: nums[13].value,
        distance: nums[14].value,
    };

    if view.gaze == Vec3::ZERO {
        return err(3, "the gaze direction is (0, 0, 0); it must be a non-zero vector");
    }
    if view.up == Vec3::ZERO {
        return err(6, "the up vector is (0, 0, 0); it must be a non-zero vector");
    }
    // Work in f64 so that large but finite vectors cannot overflow.
    let g = view.gaze.as_dvec3();
    let u = view.up.as_dvec3();
    if g.cross(u).length() <= 1e-6 * g.length() * u.length() {
        return err(6, "the up vector is parallel to the gaze direction");
    }
    if view.aperture < 0.0 {
        return err(9, "the aperture is negative");
    }
    if view.left == view.right {
        return err(10, "left and right are equal: the image would have no width");
    }
    if view.bottom == view.top {
        return err(12, "bottom and top are equal: the image would have no height");
    }
    if view.distance <= 0.0 {
        return err(14, "the image plane distance must be greater than 0");
    }
    Ok(view)
}

/// Reads and parses a TRaX `.view` file (see [`parse_view`]).
pub fn read_view_file(path: &Path) -> Result<View, SceneError> {
    parse_view(&MemoryFiles::default().read_text(path)?, path)
}

/// Parses the text of a `.light` file: a position (3 numbers, as in TRaX), optionally
/// followed by an RGB intensity (3 numbers; (1, 1, 1) when absent).
pub fn parse_light(text: &str, path: &Path) -> Result<PointLight, SceneError> {
    const FIELDS: [&str; 6] =
        ["position x", "position y", "position z", "intensity red", "intensity green", "intensity blue"];
    let field = |i: usize| FIELDS.get(i).copied().unwrap_or("nothing more").to_string();
    let (nums, last_line) = numbers(text, path, field)?;

    if let Some(extra) = nums.get(FIELDS.len()) {
        return Err(SceneError::new(
            path,
            Some(extra.line),
            format!("found {} numbers but a light file has 3 (position) or 6 (position and intensity)", nums.len()),
        ));
    }
    if nums.len() != 3 && nums.len() != 6 {
        let line = nums.last().map_or(last_line, |n| n.line);
        return Err(SceneError::new(
            path,
            Some(line),
            format!("found {} numbers but a light file has 3 (position) or 6 (position and intensity)", nums.len()),
        ));
    }
    for (n, name) in nums.iter().zip(FIELDS) {
        check_finite(n, name, path)?;
    }
    let position = Vec3::new(nums[0].value, nums[1].value, nums[2].value);
    let intensity = if nums.len() == 6 {
        for (n, name) in nums[3..].iter().zip(&FIELDS[3..]) {
            if n.value < 0.0 {
                return Err(SceneError::new(
                    path,
                    Some(n.line),
                    format!("{name} is {}; intensities must not be negative", n.value),
                ));
            }
        }
        Vec3::new(nums[3].value, nums[4].value, nums[5].value)
    } else {
        Vec3::ONE
    };
    Ok(PointLight { position, intensity })
}

/// Reads and parses a `.light` file (see [`parse_light`]).
pub fn read_light_file(path: &Path) -> Result<PointLight, SceneError> {
    parse_light(&MemoryFiles::default().read_text(path)?, path)
}
