//! Writing the framebuffer out: PNG for viewing, EXR for the numbers.
//!
//! The framebuffer's row 0 is the bottom of the image; both files are written top row
//! first. Each file is written to a temporary name beside the target and renamed into place,
//! so a failed or interrupted write never leaves a partial image under the target name.

use std::fs::{self, File};
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use glam::Vec3;
use image::{ImageFormat, Rgb32FImage, RgbImage};

use crate::machine::Machine;

/// sRGB transfer function (IEC 61966-2-1) of a linear value in [0, 1].
pub fn srgb_encode(linear: f32) -> f32 {
    if linear <= 0.0031308 { 12.92 * linear } else { 1.055 * linear.powf(1.0 / 2.4) - 0.055 }
}

/// One display byte: clamped to [0, 1] (NaN as 0), sRGB-encoded, rounded.
pub fn to_display_byte(linear: f32) -> u8 {
    let x = if linear.is_nan() { 0.0 } else { linear.clamp(0.0, 1.0) };
    (srgb_encode(x) * 255.0 + 0.5) as u8
}

/// Flips a bottom-row-first buffer to top-row-first.
fn top_first(fb: &[Vec3], width: u32, height: u32) -> impl Iterator<Item = Vec3> + '_ {
    (0..height).rev().flat_map(move |i| {
        let row = i as usize * width as usize;
        fb[row..row + width as usize].iter().copied()
    })
}

/// Removes the temporary file unless the write completed.
struct TempFile {
    path: PathBuf,
    keep: bool,
}

impl Drop for TempFile {
    fn drop(&mut self) {
        if !self.keep {
            let _ = fs::remove_file(&self.path);
        }
    }
}

/// Writes `path` through a temporary file and a rename.
pub fn write_atomically(
    path: &Path,
    write: impl FnOnce(&mut BufWriter<File>) -> std::io::Result<()>,
) -> std::io::Result<()> {
    let name =
        path.file_name().ok_or_else(|| std::io::Error::other(format!("{} is not a file name", path.display())))?;
    let mut tmp_name = std::ffi::OsString::from(".");
    tmp_name.push(name);
    tmp_name.push(format!(".{}.partial", std::process::id()));
    let tmp = TempFile { path: path.with_file_name(tmp_name), keep: false };
    let mut tmp = tmp;
    {
        let mut out = BufWriter::new(File::create(&tmp.path)?);
        write(&mut out)?;
        out.flush()?;
        out.get_ref().sync_all()?;
    }
    fs::rename(&tmp.path, path)?;
    tmp.keep = true;
    Ok(())
}

fn image_error(e: image::ImageError) -> std::io::Error {
    std::io::Error::other(e.to_string())
}

/// 8-bit sRGB PNG of the framebuffer, clamped.
pub fn write_png(machine: &Machine, path: &Path) -> std::io::Result<()> {
    write_png_pixels(machine.width(), machine.height(), &machine.framebuffer(), path)
}

/// Linear float32 OpenEXR of the framebuffer, unclamped.
pub fn write_exr(machine: &Machine, path: &Path) -> std::io::Result<()> {
    write_exr_pixels(machine.width(), machine.height(), &machine.framebuffer(), path)
}

/// 8-bit sRGB PNG of `pixels` (bottom row first, as in the framebuffer), each channel clamped
/// to [0, 1] (NaN as 0) and sRGB-encoded: for values a tone-mapping operator has already
/// brought to the display's range, or for the plain clamp.
pub fn write_png_pixels(width: u32, height: u32, pixels: &[Vec3], path: &Path) -> std::io::Result<()> {
    check_size(width, height, pixels)?;
    let bytes: Vec<u8> = top_first(pixels, width, height).flat_map(|c| c.to_array().map(to_display_byte)).collect();
    let img = RgbImage::from_raw(width, height, bytes).expect("buffer size matches the image");
    write_atomically(path, |out| img.write_to(out, ImageFormat::Png).map_err(image_error))
}

/// Linear float32 OpenEXR of `pixels` (bottom row first), unclamped.
pub fn write_exr_pixels(width: u32, height: u32, pixels: &[Vec3], path: &Path) -> std::io::Result<()> {
    check_size(width, height, pixels)?;
    let floats: Vec<f32> = top_first(pixels, width, height).flat_map(|c| c.to_array()).collect();
    let img = Rgb32FImage::from_raw(width, height, floats).expect("buffer size matches the image");
    write_atomically(path, |out| img.write_to(out, ImageFormat::OpenExr).map_err(image_error))
}

fn check_size(width: u32, height: u32, pixels: &[Vec3]) -> std::io::Result<()> {
    if pixels.len() as u64 != width as u64 * height as u64 {
        return Err(std::io::Error::other(format!("{} pixels for a {width}x{height} image", pixels.len())));
    }
    Ok(())
}

/// Reads a linear RGB OpenEXR (as [`write_exr_pixels`] writes it): width, height and the
/// pixels, bottom row first.
pub fn read_exr(path: &Path) -> Result<(u32, u32, Vec<Vec3>), String> {
    let img = image::ImageReader::open(path)
        .map_err(|e| format!("cannot read {}: {e}", path.display()))?
        .with_guessed_format()
        .map_err(|e| format!("cannot read {}: {e}", path.display()))?;
    if img.format() != Some(ImageFormat::OpenExr) {
        return Err(format!("{}: not an OpenEXR image", path.display()));
    }
    let img = img.decode().map_err(|e| format!("{}: {e}", path.display()))?.into_rgb32f();
    let (w, h) = img.dimensions();
    let top: Vec<Vec3> = img.pixels().map(|p| Vec3::from_array(p.0)).collect();
    Ok((w, h, top_first(&top, w, h).collect()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn srgb_endpoints_and_knee() {
        assert_eq!(to_display_byte(0.0), 0);
        assert_eq!(to_display_byte(1.0), 255);
        assert_eq!(to_display_byte(7.0), 255);
        assert_eq!(to_display_byte(-1.0), 0);
        assert_eq!(to_display_byte(f32::NAN), 0);
        // 0.5 linear is 0.7354 in sRGB: byte 188
        assert_eq!(to_display_byte(0.5), 188);
        // continuous at the knee
        let k: f32 = 0.0031308;
        assert!((12.92 * k - (1.055 * k.powf(1.0 / 2.4) - 0.055)).abs() < 1e-6);
    }

    #[test]
    fn failed_write_leaves_nothing() {
        let dir = std::env::temp_dir().join(format!("trax-output-{}", std::process::id()));
        fs::create_dir_all(&dir).unwrap();
        let target = dir.join("half.png");
        let err = write_atomically(&target, |out| {
            out.write_all(b"partial")?;
            Err(std::io::Error::other("interrupted"))
        });
        assert!(err.is_err());
        assert!(!target.exists());
        assert_eq!(fs::read_dir(&dir).unwrap().count(), 0, "temporary file left behind");
        write_atomically(&target, |out| out.write_all(b"whole")).unwrap();
        assert_eq!(fs::read(&target).unwrap(), b"whole");
        assert_eq!(fs::read_dir(&dir).unwrap().count(), 1);
        fs::remove_dir_all(&dir).unwrap();
    }
}
