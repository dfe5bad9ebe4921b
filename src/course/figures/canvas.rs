//! What a figure is drawn on: an RGB picture, renders placed on it as panels with their labels,
//! plots drawn on it by `plotters`, text in DejaVu Sans (built into the binary, so the pixels
//! of a label are the same on every machine). Saved as a PNG, whole or not at all.

use std::path::Path;
use std::sync::Once;

use glam::Vec3;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::{FontStyle, register_font};

/// The font family every figure's text is in.
pub const FONT: &str = "sans-serif";

/// Registers DejaVu Sans as [`FONT`], once: before any text style is made (plotters looks the
/// font up when a style is built), which [`Canvas::draw`] and [`Canvas::text`] do.
pub fn fonts() {
    static REGISTER: Once = Once::new();
    REGISTER.call_once(|| {
        if register_font(FONT, FontStyle::Normal, dejavu::sans::regular()).is_err()
            || register_font(FONT, FontStyle::Bold, dejavu::sans::bold()).is_err()
        {
            panic!("DejaVu Sans, built into trax, does not load as a font");
        }
    });
}

/// An 8-bit sRGB picture, top row first.
#[derive(Debug, Clone, PartialEq)]
pub struct Picture {
    pub width: u32,
    pub height: u32,
    /// `3 · width · height` bytes, R G B, top row first.
    pub rgb: Vec<u8>,
}

impl Picture {
    /// A linear image as TRaX stores it (`width · height` pixels, bottom row first), each
    /// channel mapped by `display` (linear value → 0-255) into a picture, top row first.
    pub fn from_linear(width: u32, height: u32, pixels: &[Vec3], display: impl Fn(f32) -> u8) -> Picture {
        assert_eq!(pixels.len(), width as usize * height as usize, "an image of {width}x{height}");
        let mut rgb = Vec::with_capacity(pixels.len() * 3);
        for row in (0..height as usize).rev() {
            for c in &pixels[row * width as usize..(row + 1) * width as usize] {
                rgb.extend(c.to_array().map(&display));
            }
        }
        Picture { width, height, rgb }
    }

    /// The picture of a linear image clamped to [0, 1] and sRGB encoded, as `trax render`
    /// writes a PNG with `--tonemap clamp`.
    pub fn clamped(width: u32, height: u32, pixels: &[Vec3]) -> Picture {
        Picture::from_linear(width, height, pixels, trax_sim::output::to_display_byte)
    }

    /// The picture of a linear image tone mapped by `map` (each pixel), then sRGB encoded.
    pub fn tone_mapped(
        width: u32,
        height: u32,
        pixels: &[Vec3],
        map: &step06_pure_path_tracing::tonemap::ToneMap,
    ) -> Picture {
        let mapped = map.apply_image(pixels);
        Picture::clamped(width, height, &mapped)
    }

    /// Every pixel repeated `k × k` times (nearest neighbour): small renders shown large, their
    /// pixels kept visible.
    pub fn enlarged(&self, k: u32) -> Picture {
        let (w, h) = (self.width * k, self.height * k);
        let mut rgb = Vec::with_capacity(3 * w as usize * h as usize);
        for y in 0..h {
            for x in 0..w {
                let at = 3 * ((y / k) * self.width + x / k) as usize;
                rgb.extend_from_slice(&self.rgb[at..at + 3]);
            }
        }
        Picture { width: w, height: h, rgb }
    }

    /// The part of the picture from `(x, y)` (top left), `width × height` pixels.
    pub fn crop(&self, x: u32, y: u32, width: u32, height: u32) -> Picture {
        let (width, height) = (width.min(self.width - x), height.min(self.height - y));
        let mut rgb = Vec::with_capacity(3 * width as usize * height as usize);
        for row in y..y + height {
            let start = 3 * (row * self.width + x) as usize;
            rgb.extend_from_slice(&self.rgb[start..start + 3 * width as usize]);
        }
        Picture { width, height, rgb }
    }
}

/// A figure being drawn: white, `width × height` pixels.
#[derive(Debug, Clone)]
pub struct Canvas {
    pub width: u32,
    pub height: u32,
    pub rgb: Vec<u8>,
}

impl Canvas {
    pub fn new(width: u32, height: u32) -> Canvas {
        Canvas { width, height, rgb: vec![255; 3 * width as usize * height as usize] }
    }

    /// Places `picture` with its top left corner at `(x, y)` (what falls outside is cut).
    pub fn place(&mut self, picture: &Picture, x: u32, y: u32) {
        for row in 0..picture.height.min(self.height.saturating_sub(y)) {
            let n = picture.width.min(self.width.saturating_sub(x)) as usize * 3;
            let from = 3 * (row * picture.width) as usize;
            let to = 3 * ((y + row) * self.width + x) as usize;
            self.rgb[to..to + n].copy_from_slice(&picture.rgb[from..from + n]);
        }
    }

    /// Draws on the canvas with `plotters` (a chart, text, shapes); the closure's error, if
    /// any, is returned as text.
    pub fn draw(
        &mut self,
        f: impl FnOnce(&DrawingArea<BitMapBackend<'_>, Shift>) -> Result<(), Box<dyn std::error::Error>>,
    ) -> Result<(), String> {
        fonts();
        let (w, h) = (self.width, self.height);
        let root = BitMapBackend::with_buffer(&mut self.rgb, (w, h)).into_drawing_area();
        f(&root).map_err(|e| format!("drawing: {e}"))?;
        root.present().map_err(|e| format!("drawing: {e}"))
    }

    /// Writes `text` (one line) at `(x, y)` (its top left), `size` pixels high, in black.
    pub fn text(&mut self, text: &str, x: i32, y: i32, size: u32) -> Result<(), String> {
        self.text_in(text, x, y, size, &BLACK)
    }

    /// [`Canvas::text`] in another colour.
    pub fn text_in(&mut self, text: &str, x: i32, y: i32, size: u32, colour: &RGBColor) -> Result<(), String> {
        // a font is looked up when its style is made
        fonts();
        let style = TextStyle::from((FONT, size as f64).into_font()).color(colour);
        self.draw(|root| {
            root.draw_text(text, &style, (x, y))?;
            Ok(())
        })
    }

    /// Writes the canvas to `path` as a PNG ([`Canvas::encode_png`]), through a temporary file.
    pub fn save(&self, path: &Path) -> std::io::Result<()> {
        trax_sim::output::write_atomically(path, |out| self.encode_png(out))
    }

    /// The canvas as a PNG, deflated at the encoder's default level with adaptive filtering: a
    /// plot's PNG is about a third of what the `image` crate's fast default makes of it.
    pub fn encode_png(&self, out: &mut dyn std::io::Write) -> std::io::Result<()> {
        use image::ImageEncoder;
        use image::codecs::png::{CompressionType, FilterType, PngEncoder};
        if self.rgb.len() != 3 * self.width as usize * self.height as usize {
            return Err(std::io::Error::other("the canvas's buffer does not match its size"));
        }
        PngEncoder::new_with_quality(out, CompressionType::Default, FilterType::Adaptive)
            .write_image(&self.rgb, self.width, self.height, image::ExtendedColorType::Rgb8)
            .map_err(std::io::Error::other)
    }
}

/// One picture of a row of panels and the lines of text under it.
#[derive(Debug, Clone)]
pub struct Panel {
    pub picture: Picture,
    pub label: Vec<String>,
}

impl Panel {
    pub fn new(picture: Picture, label: &[&str]) -> Panel {
        Panel { picture, label: label.iter().map(|s| s.to_string()).collect() }
    }
}

/// Margin around and between panels, in pixels.
const GAP: u32 = 12;
/// Height of a label's line of text, and of the title's.
const LABEL: u32 = 18;
const TITLE: u32 = 22;

/// Panels in a grid of `columns` (left to right, then down), each picture with its label lines
/// under it, `title` above them all. Pictures may differ in size: each cell is as large as the
/// largest.
pub fn panels(title: &str, panels: &[Panel], columns: usize) -> Result<Canvas, String> {
    let columns = columns.clamp(1, panels.len().max(1));
    let rows = panels.len().div_ceil(columns);
    let cell_w = panels.iter().map(|p| p.picture.width).max().unwrap_or(0);
    let cell_h = panels.iter().map(|p| p.picture.height).max().unwrap_or(0);
    let lines = panels.iter().map(|p| p.label.len()).max().unwrap_or(0) as u32;
    let title_h = if title.is_empty() { 0 } else { TITLE + GAP };
    let row_h = cell_h + lines * LABEL + GAP;
    let width = GAP + columns as u32 * (cell_w + GAP);
    let height = GAP + title_h + rows as u32 * row_h;
    let mut canvas = Canvas::new(width, height);
    if !title.is_empty() {
        canvas.text(title, GAP as i32, GAP as i32, TITLE - 4)?;
    }
    for (k, panel) in panels.iter().enumerate() {
        let (col, row) = ((k % columns) as u32, (k / columns) as u32);
        let x = GAP + col * (cell_w + GAP);
        let y = GAP + title_h + row * row_h;
        canvas.place(&panel.picture, x, y);
        for (l, line) in panel.label.iter().enumerate() {
            canvas.text(line, x as i32, (y + cell_h + 2 + l as u32 * LABEL) as i32, LABEL - 4)?;
        }
    }
    Ok(canvas)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pictures_are_top_row_first_and_enlarge_by_whole_pixels() {
        // bottom row red, top row green, as the framebuffer stores them
        let pixels = [Vec3::X, Vec3::X, Vec3::Y, Vec3::Y];
        let p = Picture::clamped(2, 2, &pixels);
        assert_eq!(&p.rgb[..3], &[0, 255, 0]);
        assert_eq!(&p.rgb[9..], &[255, 0, 0]);
        let big = p.enlarged(3);
        assert_eq!((big.width, big.height), (6, 6));
        assert_eq!(&big.rgb[3 * (2 * 6 + 5)..][..3], &[0, 255, 0]);
        assert_eq!(&big.rgb[3 * (3 * 6)..][..3], &[255, 0, 0]);
        assert_eq!(big.crop(3, 3, 10, 10), Picture::clamped(3, 3, &[Vec3::X; 9]));
    }

    #[test]
    fn panels_place_every_picture_and_draw_text_the_same_every_time() {
        let picture = Picture::clamped(4, 4, &[Vec3::ONE * 0.0; 16]);
        let make =
            || panels("Title", &[Panel::new(picture.clone(), &["one", "two"]), Panel::new(picture.clone(), &[])], 2);
        let a = make().unwrap();
        assert_eq!(a.width, GAP + 2 * (4 + GAP));
        assert_eq!(a.height, GAP + TITLE + GAP + 4 + 2 * LABEL + GAP);
        // the first picture's top left pixel is black, the margin white
        let at = |x: u32, y: u32| &a.rgb[3 * (y * a.width + x) as usize..][..3];
        assert_eq!(at(GAP, GAP + TITLE + GAP), &[0, 0, 0]);
        assert_eq!(at(0, 0), &[255, 255, 255]);
        // the title and the labels put ink on the canvas
        let ink = a.rgb.iter().filter(|&&b| b < 128).count();
        assert!(ink > 2 * 16 * 3 + 100, "{ink} dark bytes: no text?");
        assert_eq!(make().unwrap().rgb, a.rgb);
    }
}
