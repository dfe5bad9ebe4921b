//! Judging a render against a reference image by its *distribution*, not its bytes.
//!
//! A Monte Carlo render is a random image: two correct kernels that draw their random numbers
//! in another order give other bytes, and both are right. What they share is the image they
//! estimate, the mean each pixel converges to. So a render is compared with a reference as two
//! estimates of that mean, each with its standard error:
//!
//! 1. An [`Estimate`] holds, per pixel and channel, a mean and the standard error of that mean.
//!    [`Estimate::render`] makes one by rendering `R` independent *replicates* (seeds `seed`,
//!    `seed + 1`, ...) of `S` samples a pixel each: the mean is the replicates' mean, the
//!    standard error their sample standard deviation over `√R`. A reference is the same thing
//!    with many more samples, saved as two OpenEXR files, `NAME.mean.exr` and `NAME.se.exr`
//!    ([`Estimate::save`], [`Estimate::load`]).
//! 2. [`compare`] cuts both images into square blocks and tests, in every block and channel,
//!    "the two block means are equal". A block mean over `n` pixels whose estimates are
//!    independent has the standard error `√(Σ se²) / n`, so the difference of the two block
//!    means has `σ = √(σ_student² + σ_reference²)` and `z = (student − reference) / σ` is close
//!    to a standard normal when both estimate the same image. Every block and channel is one
//!    two-sided test, at Šidák's share of the check's level `alpha` over all of them: a correct
//!    kernel then fails the whole comparison with probability `alpha` at most.
//! 3. [`Comparison`] keeps every block's `z` and relative difference, says how small a bias the
//!    comparison can see ([`Comparison::detectable`]), and on failure
//!    ([`Comparison::assert_agrees`]) says where: the worst blocks by row, column, pixel range
//!    and channel, and pictures of the student's image, the reference and the map of `z`.
//!
//! # What a comparison can see
//!
//! A block whose mean is shifted by `δ` gives `z ≈ δ / σ` plus a standard normal, so the test
//! rejects it at least half the time once `|δ| ≥ z_crit · σ`. Relative to the block's mean `m`,
//! that is the *smallest detectable shift* `z_crit · σ / m` ([`Cell::detectable_shift`]): a
//! bright, smooth block sees small shifts, a dark or noisy one only large ones. Shrinking it
//! costs samples: `σ` falls as one over the square root of the samples in the block.
//!
//! # Coordinates
//!
//! An estimate's pixels are in the framebuffer's order (row-major, row 0 at the bottom, as TRaX
//! stores them). Messages and pictures use the picture's coordinates: `x` the column from the
//! left, `y` the row from the top, as an image viewer shows the EXR and PNG files; block
//! `(row r, column c)` covers `y` in `[r·b, (r + 1)·b)` and `x` in `[c·b, (c + 1)·b)` (the last
//! row and column of blocks are smaller if the size is not a multiple of `b`).

use std::fmt;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use glam::{DVec3, Vec3};
use statrs::distribution::{ContinuousCDF, Normal};
use trax_sim::output::{read_exr, write_exr_pixels, write_png_pixels};
use trax_sim::prelude::Kernel;
use trax_sim::scene::Scene;

use crate::render::{RenderSpec, render};
use crate::stats::sidak;

/// A standard error this small relative to the value is taken as rounding, not noise: it is
/// added to every block's `σ` (as `RELATIVE_FLOOR · |reference|`), so that a block both images
/// show without noise (a wall lit by a point light, every sample alike) is judged to the
/// rounding of f32 arithmetic, 1e-5, instead of demanding the same bits.
pub const RELATIVE_FLOOR: f64 = 1e-5;

/// The channels' names, for messages.
pub const CHANNELS: [&str; 3] = ["red", "green", "blue"];

// ---- Errors -------------------------------------------------------------------------------------

/// A reference image that could not be read or written: the file, and what went wrong.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ImageCheckError {
    pub path: PathBuf,
    pub what: String,
}

impl fmt::Display for ImageCheckError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: {}", self.path.display(), self.what)
    }
}

impl std::error::Error for ImageCheckError {}

fn error(path: &Path, what: impl Into<String>) -> ImageCheckError {
    ImageCheckError { path: path.to_path_buf(), what: what.into() }
}

// ---- Estimates ----------------------------------------------------------------------------------

/// An image as an estimate: per pixel and channel, the mean and its standard error (linear RGB,
/// framebuffer order: row 0 at the bottom).
#[derive(Clone, Debug, PartialEq)]
pub struct Estimate {
    pub width: u32,
    pub height: u32,
    pub mean: Vec<Vec3>,
    /// The standard error of each pixel's mean, per channel.
    pub se: Vec<Vec3>,
}

/// The render a reference is: `replicates` independent renders of `spec`, the `k`-th with the
/// seed `spec.seed + k`.
impl Estimate {
    /// The estimate `replicates` give: each is one render (same size, framebuffer order) of
    /// the same image with its own seed. The mean is their mean; the standard error their
    /// sample standard deviation (the unbiased variance, `R − 1` in the denominator) over `√R`.
    /// Needs two replicates at least.
    pub fn from_replicates(width: u32, height: u32, replicates: &[Vec<Vec3>]) -> Estimate {
        let r = replicates.len();
        assert!(r >= 2, "an estimate's standard error needs at least two replicates, got {r}");
        let n = width as usize * height as usize;
        for (k, image) in replicates.iter().enumerate() {
            assert_eq!(image.len(), n, "replicate {k} has {} pixels, a {width}x{height} image has {n}", image.len());
        }
        let mut mean = Vec::with_capacity(n);
        let mut se = Vec::with_capacity(n);
        for p in 0..n {
            let m = replicates.iter().map(|image| image[p].as_dvec3()).sum::<DVec3>() / r as f64;
            let ss = replicates.iter().map(|image| (image[p].as_dvec3() - m).powf(2.0)).sum::<DVec3>();
            let variance = ss / (r - 1) as f64;
            mean.push(m.as_vec3());
            se.push((variance / r as f64).powf(0.5).as_vec3());
        }
        Estimate { width, height, mean, se }
    }

    /// Renders `scene` with `kernel` `replicates` times as `spec` says, the `k`-th replicate
    /// with the seed `spec.seed + k`, and gives their [`Estimate::from_replicates`]. Each pixel's
    /// mean then averages `replicates · spec.samples` samples (for a kernel that takes
    /// `--num-samples` samples a pixel).
    pub fn render(scene: &Scene, spec: &RenderSpec, replicates: u32, kernel: &dyn Kernel) -> Estimate {
        let images: Vec<Vec<Vec3>> =
            (0..replicates as u64).map(|k| render(scene, &spec.seed(spec.seed + k), kernel).0).collect();
        Estimate::from_replicates(spec.width, spec.height, &images)
    }

    /// `DIR/NAME.mean.exr`, where [`Estimate::save`] writes the means.
    pub fn mean_path(dir: &Path, name: &str) -> PathBuf {
        dir.join(format!("{name}.mean.exr"))
    }

    /// `DIR/NAME.se.exr`, where [`Estimate::save`] writes the standard errors.
    pub fn se_path(dir: &Path, name: &str) -> PathBuf {
        dir.join(format!("{name}.se.exr"))
    }

    /// Writes the means and the standard errors as two linear float OpenEXR files,
    /// [`Estimate::mean_path`] and [`Estimate::se_path`] (top row first, as viewers show them),
    /// each through a temporary file and a rename. Creates `dir` if needed.
    pub fn save(&self, dir: &Path, name: &str) -> Result<(), ImageCheckError> {
        std::fs::create_dir_all(dir).map_err(|e| error(dir, format!("cannot create the folder: {e}")))?;
        for (path, pixels) in [(Estimate::mean_path(dir, name), &self.mean), (Estimate::se_path(dir, name), &self.se)] {
            write_exr_pixels(self.width, self.height, pixels, &path).map_err(|e| error(&path, e.to_string()))?;
        }
        Ok(())
    }

    /// Reads `DIR/NAME.mean.exr` and `DIR/NAME.se.exr`. Fails, naming the file, if one is
    /// missing or is not an OpenEXR image, if the two differ in size, or if a value is negative
    /// (a standard error) or not finite.
    pub fn load(dir: &Path, name: &str) -> Result<Estimate, ImageCheckError> {
        let read = |path: &Path| {
            if !path.is_file() {
                return Err(error(path, "missing (the reference images are made by the catalogue's make-references)"));
            }
            read_exr(path).map_err(|e| error(path, e))
        };
        let (mean_path, se_path) = (Estimate::mean_path(dir, name), Estimate::se_path(dir, name));
        let (width, height, mean) = read(&mean_path)?;
        let (w, h, se) = read(&se_path)?;
        if (w, h) != (width, height) {
            return Err(error(&se_path, format!("{w}x{h} pixels, but the mean image beside it has {width}x{height}")));
        }
        if let Some(k) = mean.iter().position(|c| !c.is_finite()) {
            return Err(error(&mean_path, format!("pixel {k} is not finite: {}", mean[k])));
        }
        if let Some(k) = se.iter().position(|c| !(c.is_finite() && c.min_element() >= 0.0)) {
            return Err(error(&se_path, format!("pixel {k} is not a standard error (finite, >= 0): {}", se[k])));
        }
        Ok(Estimate { width, height, mean, se })
    }

    /// The framebuffer index of the picture's pixel `(x, y)`, `y` counted from the top.
    fn index(&self, x: u32, y: u32) -> usize {
        (self.height - 1 - y) as usize * self.width as usize + x as usize
    }

    /// This estimate with every mean scaled by `factor` (and its standard errors with it): a
    /// biased copy, for testing a check on a known bias.
    pub fn scaled(&self, factor: f32) -> Estimate {
        Estimate {
            mean: self.mean.iter().map(|&c| c * factor).collect(),
            se: self.se.iter().map(|&c| c * factor.abs()).collect(),
            ..self.clone()
        }
    }
}

/// A reference image is an [`Estimate`] made with many samples, loaded from its two files.
pub type Reference = Estimate;

// ---- Comparing ----------------------------------------------------------------------------------

/// One block and channel of a [`Comparison`].
#[derive(Clone, Debug, PartialEq)]
pub struct Cell {
    /// The block's row (from the top) and column.
    pub row: u32,
    pub col: u32,
    /// The pixels it covers: `x` columns, `y` rows from the top (half-open).
    pub x: std::ops::Range<u32>,
    pub y: std::ops::Range<u32>,
    /// 0, 1, 2: red, green, blue.
    pub channel: usize,
    /// The block means of the two images.
    pub student: f64,
    pub reference: f64,
    /// The standard error of their difference (with [`RELATIVE_FLOOR`]).
    pub sigma: f64,
    /// `(student − reference) / sigma`; 0 when both are equal, infinite when they differ with
    /// `sigma` 0.
    pub z: f64,
}

impl Cell {
    /// `(student − reference) / reference`; infinite or NaN for a black reference block.
    pub fn relative_difference(&self) -> f64 {
        (self.student - self.reference) / self.reference
    }

    /// The relative shift of this block's mean that a test with critical value `z_critical`
    /// detects with probability 1/2 at least: `z_critical · sigma / reference` (infinite for a
    /// black reference block).
    pub fn detectable_shift(&self, z_critical: f64) -> f64 {
        z_critical * self.sigma / self.reference
    }

    /// Which pixels, for messages: `block (row 1, column 2), x 16..24, y 8..16, green`.
    pub fn place(&self) -> String {
        format!(
            "block (row {}, column {}), x {}..{}, y {}..{}, {}",
            self.row, self.col, self.x.start, self.x.end, self.y.start, self.y.end, CHANNELS[self.channel]
        )
    }
}

/// The smallest detectable shifts of a comparison's blocks (see [`Cell::detectable_shift`]),
/// over the cells whose reference mean is positive.
#[derive(Clone, Debug, PartialEq)]
pub struct Detectable {
    /// The median over those cells.
    pub median: f64,
    /// The largest, and where.
    pub worst: f64,
    pub worst_place: String,
    /// How many cells had a positive reference mean, of how many.
    pub cells: usize,
    pub of: usize,
}

impl fmt::Display for Detectable {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "detects a shift of a block's mean of {:.1} % (median over {} of {} blocks x channels, the others black), {:.1} % at worst ({})",
            100.0 * self.median,
            self.cells,
            self.of,
            100.0 * self.worst,
            self.worst_place
        )
    }
}

/// The outcome of [`compare`]: every block and channel, the level, the critical value.
#[derive(Clone, Debug)]
pub struct Comparison {
    pub width: u32,
    pub height: u32,
    pub block_size: u32,
    /// The probability that a correct image fails the comparison.
    pub alpha: f64,
    /// Each cell's level: Šidák's share of `alpha` over the cells.
    pub level: f64,
    /// The two-sided critical value of `|z|` at `level`.
    pub z_critical: f64,
    /// Block by block (rows from the top, then columns), red, green, blue in each.
    pub cells: Vec<Cell>,
}

/// The two-sided critical value of a standard normal at level `level`: `Φ⁻¹(1 − level / 2)`.
pub fn z_critical(level: f64) -> f64 {
    Normal::new(0.0, 1.0).expect("the standard normal").inverse_cdf(1.0 - level / 2.0)
}

/// Compares `student` with `reference` block by block: in each square block of `block_size`
/// pixels and each channel, `z` of the difference of the block means (see the module's
/// documentation), against the two-sided critical value at Šidák's share of `alpha` over all
/// blocks and channels. Panics if the two images differ in size (a broken check, not a wrong
/// kernel: the sizes come from the same settings).
pub fn compare(student: &Estimate, reference: &Estimate, block_size: u32, alpha: f64) -> Comparison {
    assert!(
        (student.width, student.height) == (reference.width, reference.height),
        "compare: the student's image is {}x{}, the reference {}x{}",
        student.width,
        student.height,
        reference.width,
        reference.height
    );
    assert!(block_size >= 1, "compare: a block of {block_size} pixels");
    let (width, height) = (reference.width, reference.height);
    let (rows, cols) = (height.div_ceil(block_size), width.div_ceil(block_size));
    let level = sidak(alpha, 3 * (rows * cols) as usize);
    let z_crit = z_critical(level);
    let mut cells = Vec::with_capacity(3 * (rows * cols) as usize);
    for row in 0..rows {
        for col in 0..cols {
            let y = row * block_size..((row + 1) * block_size).min(height);
            let x = col * block_size..((col + 1) * block_size).min(width);
            let pixels: Vec<usize> = y
                .clone()
                .flat_map(|py| x.clone().map(move |px| (px, py)))
                .map(|(px, py)| reference.index(px, py))
                .collect();
            let n = pixels.len() as f64;
            let block = |image: &[Vec3]| pixels.iter().map(|&p| image[p].as_dvec3()).sum::<DVec3>() / n;
            let block_se =
                |se: &[Vec3]| pixels.iter().map(|&p| se[p].as_dvec3().powf(2.0)).sum::<DVec3>().powf(0.5) / n;
            let (ms, mr) = (block(&student.mean), block(&reference.mean));
            let (ss, sr) = (block_se(&student.se), block_se(&reference.se));
            for channel in 0..3 {
                let (s, r) = (ms[channel], mr[channel]);
                let floor = RELATIVE_FLOOR * r.abs();
                let sigma = (ss[channel].powi(2) + sr[channel].powi(2) + floor * floor).sqrt();
                let z = if s == r { 0.0 } else { (s - r) / sigma };
                cells.push(Cell { row, col, x: x.clone(), y: y.clone(), channel, student: s, reference: r, sigma, z });
            }
        }
    }
    Comparison { width, height, block_size, alpha, level, z_critical: z_crit, cells }
}

impl Comparison {
    /// Whether every cell's `|z|` is below the critical value (a NaN `z` fails).
    pub fn passed(&self) -> bool {
        self.cells.iter().all(|c| self.within(c))
    }

    /// The cells beyond the critical value, the largest `|z|` first.
    pub fn failures(&self) -> Vec<&Cell> {
        let mut failed: Vec<&Cell> = self.cells.iter().filter(|c| !self.within(c)).collect();
        failed.sort_by(|a, b| b.z.abs().total_cmp(&a.z.abs()));
        failed
    }

    /// Whether `cell`'s `|z|` is below the critical value (not for a NaN).
    pub fn within(&self, cell: &Cell) -> bool {
        cell.z.abs() < self.z_critical
    }

    /// The largest `|z|` of all cells, and the cell.
    pub fn worst(&self) -> &Cell {
        self.cells.iter().max_by(|a, b| a.z.abs().total_cmp(&b.z.abs())).expect("a comparison has cells")
    }

    /// The smallest detectable relative shift of a block's mean, median and worst over the
    /// cells with a positive reference mean (a black block has no relative shift); `None` if
    /// every block is black.
    pub fn detectable(&self) -> Option<Detectable> {
        let mut shifts: Vec<(f64, &Cell)> =
            self.cells.iter().filter(|c| c.reference > 0.0).map(|c| (c.detectable_shift(self.z_critical), c)).collect();
        if shifts.is_empty() {
            return None;
        }
        shifts.sort_by(|a, b| a.0.total_cmp(&b.0));
        let median = shifts[shifts.len() / 2].0;
        let (worst, cell) = shifts[shifts.len() - 1];
        Some(Detectable { median, worst, worst_place: cell.place(), cells: shifts.len(), of: self.cells.len() })
    }

    /// One line: the blocks, the level, the largest `|z|`, what it can detect.
    pub fn summary(&self) -> String {
        let worst = self.worst();
        let detectable = self.detectable().map_or("every block black".to_string(), |d| d.to_string());
        format!(
            "{} blocks of {b}x{b} pixels x 3 channels, each at level {:.2e} (Šidák's share of {}), |z| < {:.2}; largest |z| {:.2} at {}; {detectable}",
            self.cells.len() / 3,
            self.level,
            self.alpha,
            self.z_critical,
            worst.z.abs(),
            worst.place(),
            b = self.block_size,
        )
    }

    /// Prints [`Comparison::summary`] after `what` (the function under test and the render);
    /// if the comparison failed, writes the pictures ([`write_pictures`] into
    /// [`output_dir`]`(check)`) and panics with a message that names the worst failing blocks
    /// (at most [`Comparison::SHOWN`]), each with its channel, both values, the relative
    /// difference, `z` and the threshold, then the pictures' paths on lines of their own:
    /// `  z-map: PATH`, `  student: PATH`, `  reference: PATH`.
    pub fn assert_agrees(&self, check: &str, what: &str, student: &Estimate, reference: &Estimate) {
        println!("{what}: {}", self.summary());
        if self.passed() {
            return;
        }
        let failures = self.failures();
        let mut message = format!(
            "{what}: differs from the reference image beyond its noise in {} of {} blocks x channels (blocks of {b}x{b} pixels, two-sided z-tests at level {:.2e} each, Šidák's share of {}: |z| must stay below {:.2}; x columns from the left, y rows from the top); the worst:",
            failures.len(),
            self.cells.len(),
            self.level,
            self.alpha,
            self.z_critical,
            b = self.block_size,
        );
        for c in failures.iter().take(Comparison::SHOWN) {
            message.push_str(&format!(
                "\n  {}: student {:.5}, reference {:.5} ({:+.1} %), z = {:+.2} (threshold ±{:.2})",
                c.place(),
                c.student,
                c.reference,
                100.0 * c.relative_difference(),
                c.z,
                self.z_critical
            ));
        }
        if let Some(d) = self.detectable() {
            message.push_str(&format!("\n  the comparison {d}"));
        }
        match write_pictures(&output_dir(check), self, student, reference) {
            Ok(p) => message.push_str(&format!(
                "\n  z-map: {}\n  student: {}\n  reference: {}",
                p.z_map.display(),
                p.student.display(),
                p.reference.display()
            )),
            Err(e) => message.push_str(&format!("\n  (the pictures could not be written: {e})")),
        }
        panic!("{message}");
    }

    /// How many failing blocks a message lists.
    pub const SHOWN: usize = 8;
}

// ---- Pictures -----------------------------------------------------------------------------------

/// Where [`Comparison::assert_agrees`] writes a failing check's pictures:
/// `$TRAX_IMAGE_CHECK_DIR/CHECK/` if that variable is set, else
/// `WORKSPACE/target/image-checks/CHECK/` ([`workspace_root`]; the current directory's
/// `target/image-checks/CHECK/` outside a workspace).
pub fn output_dir(check: &str) -> PathBuf {
    let base = match std::env::var_os("TRAX_IMAGE_CHECK_DIR") {
        Some(dir) if !dir.is_empty() => PathBuf::from(dir),
        _ => workspace_root().unwrap_or_default().join("target").join("image-checks"),
    };
    base.join(check)
}

/// The course's workspace: the nearest ancestor of `CARGO_MANIFEST_DIR` (the crate whose
/// tests run, as cargo sets it when it runs them; else this crate's) that holds `scenes/`.
pub fn workspace_root() -> Option<PathBuf> {
    let start =
        std::env::var_os("CARGO_MANIFEST_DIR").map_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")), PathBuf::from);
    start.ancestors().find(|dir| dir.join("scenes").is_dir()).map(Path::to_path_buf)
}

/// The three pictures of a failed comparison.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Pictures {
    pub z_map: PathBuf,
    pub student: PathBuf,
    pub reference: PathBuf,
}

/// Pictures are small; this many display pixels a pixel at least, so they can be seen.
pub const MIN_PICTURE_SIDE: u32 = 256;

/// Writes into `dir` (created if needed) `z-map.png`, each block coloured by the `z` of its
/// channel with the largest `|z|` (blue for negative, the student darker; red for positive,
/// brighter; full colour at the threshold and beyond, black for 0), and `student.png` and
/// `reference.png`, both tone mapped alike (divided by the 99th percentile of the reference's
/// pixels' brightest channels, clamped, sRGB). Each is enlarged by a whole factor to be
/// [`MIN_PICTURE_SIDE`] pixels wide at least. Writes run one at a time in a process (checks
/// running side by side may fail the same check), each through a temporary file and a rename.
pub fn write_pictures(
    dir: &Path,
    comparison: &Comparison,
    student: &Estimate,
    reference: &Estimate,
) -> Result<Pictures, ImageCheckError> {
    static WRITING: Mutex<()> = Mutex::new(());
    let _one_at_a_time = WRITING.lock().unwrap_or_else(|e| e.into_inner());
    std::fs::create_dir_all(dir).map_err(|e| error(dir, format!("cannot create the folder: {e}")))?;
    let (w, h) = (comparison.width, comparison.height);
    let scale = MIN_PICTURE_SIDE.div_ceil(w.max(1)).max(1);

    // the z-map, top row first
    let mut z_map = vec![Vec3::ZERO; (w * h) as usize];
    for block in comparison.cells.chunks(3) {
        let c = block.iter().max_by(|a, b| a.z.abs().total_cmp(&b.z.abs())).expect("3 channels");
        let t = if c.z.is_nan() { 1.0 } else { (c.z.abs() / comparison.z_critical).min(1.0) as f32 };
        let colour = if c.z.is_nan() {
            Vec3::ONE
        } else if c.z < 0.0 {
            Vec3::new(0.0, 0.0, t)
        } else {
            Vec3::new(t, 0.0, 0.0)
        };
        for y in c.y.clone() {
            for x in c.x.clone() {
                z_map[(y * w + x) as usize] = colour;
            }
        }
    }

    // the same exposure for both images: the reference's 99th-percentile brightest channel
    let mut brightest: Vec<f32> = reference.mean.iter().map(|c| c.max_element()).collect();
    brightest.sort_by(f32::total_cmp);
    let white = brightest[(brightest.len() * 99 / 100).min(brightest.len() - 1)].max(1e-6);
    let exposed = |e: &Estimate| -> Vec<Vec3> {
        (0..h).flat_map(|y| (0..w).map(move |x| (x, y))).map(|(x, y)| e.mean[e.index(x, y)] / white).collect()
    };

    let pictures = Pictures {
        z_map: dir.join("z-map.png"),
        student: dir.join("student.png"),
        reference: dir.join("reference.png"),
    };
    for (path, pixels) in
        [(&pictures.z_map, z_map), (&pictures.student, exposed(student)), (&pictures.reference, exposed(reference))]
    {
        write_png(path, w, h, scale, &pixels)?;
    }
    Ok(pictures)
}

/// An 8-bit sRGB PNG of `pixels` (linear, top row first, clamped to [0, 1]), each pixel a
/// `scale x scale` square.
fn write_png(path: &Path, w: u32, h: u32, scale: u32, pixels: &[Vec3]) -> Result<(), ImageCheckError> {
    let (sw, sh) = (w * scale, h * scale);
    // trax-sim's writer takes the framebuffer's order, bottom row first
    let enlarged: Vec<Vec3> = (0..sh)
        .rev()
        .flat_map(|y| (0..sw).map(move |x| (x, y)))
        .map(|(x, y)| pixels[((y / scale) * w + x / scale) as usize])
        .collect();
    write_png_pixels(sw, sh, &enlarged, path).map_err(|e| error(path, e.to_string()))
}

#[cfg(test)]
mod tests {
    use super::*;
    use trax_sim::rng::{TraxRng, Uniform};

    const SIZE: u32 = 32;
    const BLOCK: u32 = 8;
    /// The noise of one synthetic replicate's pixel, relative to its mean.
    const NOISE: f32 = 0.05;
    const REPLICATES: usize = 8;

    /// A smooth image: a gradient, a different one in each channel, every value in [0.2, 1].
    fn truth(p: usize) -> Vec3 {
        let (x, y) = ((p % SIZE as usize) as f32 / SIZE as f32, (p / SIZE as usize) as f32 / SIZE as f32);
        Vec3::new(0.2 + 0.8 * x, 0.2 + 0.8 * y, 0.6 + 0.4 * (x - y))
    }

    /// `REPLICATES` noisy renders of `truth` (uniform noise of relative half-width `NOISE · √3`,
    /// standard deviation `NOISE`), the pixels of `shifted` multiplied by `1 + shift` in
    /// `channel`.
    fn estimate(seed: u64, shifted: &dyn Fn(usize) -> bool, channel: usize, shift: f32) -> Estimate {
        let mut rng = TraxRng::for_pixel(seed, 0);
        let replicates: Vec<Vec<Vec3>> = (0..REPLICATES)
            .map(|_| {
                (0..(SIZE * SIZE) as usize)
                    .map(|p| {
                        let mut c = truth(p);
                        if shifted(p) {
                            c[channel] *= 1.0 + shift;
                        }
                        let noise = Vec3::new(rng.uniform(), rng.uniform(), rng.uniform()) * 2.0 - Vec3::ONE;
                        c * (Vec3::ONE + NOISE * 3f32.sqrt() * noise)
                    })
                    .collect()
            })
            .collect();
        Estimate::from_replicates(SIZE, SIZE, &replicates)
    }

    fn plain(seed: u64) -> Estimate {
        estimate(seed, &|_| false, 0, 0.0)
    }

    /// Pixels of block (row 1, column 2) of the picture: x 16..24, y 8..16 from the top, i.e.
    /// framebuffer rows 16..24.
    fn in_block_1_2(p: usize) -> bool {
        let (x, i) = (p as u32 % SIZE, p as u32 / SIZE);
        let y = SIZE - 1 - i;
        (16..24).contains(&x) && (8..16).contains(&y)
    }

    #[test]
    fn replicates_give_their_mean_and_standard_error() {
        let a = vec![Vec3::new(1.0, 2.0, 0.0); 4];
        let b = vec![Vec3::new(3.0, 2.0, 0.0); 4];
        let e = Estimate::from_replicates(2, 2, &[a, b]);
        assert_eq!(e.mean[0], Vec3::new(2.0, 2.0, 0.0));
        // variance (1 + 1) / 1 = 2 over 2 replicates: se = 1
        assert!((e.se[0].x - 1.0).abs() < 1e-6 && e.se[0].y == 0.0, "{}", e.se[0]);
    }

    #[test]
    fn images_alike_in_distribution_pass() {
        // 10 pairs of independent noisy images of the same truth: at level 0.01 each, all pass
        // (a false alarm in any of them would have probability 0.1 over the seeds)
        for seed in 0..10 {
            let c = compare(&plain(100 + seed), &plain(200 + seed), BLOCK, 0.01);
            assert!(c.passed(), "seed {seed}: {}", c.summary());
            assert_eq!(c.cells.len(), 3 * 16);
        }
    }

    #[test]
    fn a_shifted_block_fails_naming_its_place_and_channel() {
        let reference = plain(1);
        let student = estimate(2, &in_block_1_2, 1, 0.03);
        let c = compare(&student, &reference, BLOCK, 0.01);
        let failures = c.failures();
        assert_eq!(failures.len(), 1, "{}", c.summary());
        let f = failures[0];
        assert_eq!((f.row, f.col, f.channel), (1, 2, 1));
        assert_eq!((f.x.clone(), f.y.clone()), (16..24, 8..16));
        assert!(f.z > 0.0 && (f.relative_difference() - 0.03).abs() < 0.015, "{f:?}");

        let dir = std::env::temp_dir().join(format!("trax-image-check-{}", std::process::id()));
        let message = panic_message(|| {
            let pictures = write_pictures(&dir, &c, &student, &reference).expect("pictures written");
            assert!(pictures.z_map.is_file() && pictures.student.is_file() && pictures.reference.is_file());
            c.assert_agrees("unit-test-shifted-block", "a synthetic image", &student, &reference);
        });
        assert!(message.contains("block (row 1, column 2), x 16..24, y 8..16, green"), "{message}");
        assert!(message.contains("threshold"), "{message}");
        for label in ["z-map", "student", "reference"] {
            let line = message
                .lines()
                .find(|l| l.starts_with(&format!("  {label}: ")))
                .unwrap_or_else(|| panic!("no `  {label}: PATH` line in {message}"));
            let path = PathBuf::from(&line[label.len() + 4..]);
            assert!(path.is_file(), "{} was not written", path.display());
        }
        std::fs::remove_dir_all(&dir).ok();
    }

    /// The message `f` panics with.
    fn panic_message(f: impl FnOnce()) -> String {
        let payload = std::panic::catch_unwind(std::panic::AssertUnwindSafe(f)).expect_err("expected a panic");
        payload
            .downcast_ref::<String>()
            .cloned()
            .or_else(|| payload.downcast_ref::<&str>().map(|s| s.to_string()))
            .unwrap_or_default()
    }

    #[test]
    fn the_detectable_shift_is_the_thresholds_arithmetic() {
        let (s, r) = (plain(3), plain(4));
        let c = compare(&s, &r, BLOCK, 0.01);
        // 16 blocks x 3 channels at 0.01: each at 1 - 0.99^(1/48)
        let level = 1.0 - 0.99f64.powf(1.0 / 48.0);
        assert!((c.level - level).abs() < 1e-12);
        let z = z_critical(level);
        assert!((z - 3.707).abs() < 0.001, "z_crit {z}");
        // a cell's detectable shift is z_crit σ / mean, σ from both images' pixel errors
        let cell = &c.cells[3 * 5 + 2];
        let b = |e: &Estimate| {
            let p: Vec<usize> = (cell.y.clone())
                .flat_map(|y| cell.x.clone().map(move |x| (x, y)))
                .map(|(x, y)| e.index(x, y))
                .collect();
            let m = p.iter().map(|&k| e.mean[k].z as f64).sum::<f64>() / 64.0;
            let v = p.iter().map(|&k| (e.se[k].z as f64).powi(2)).sum::<f64>() / 64.0 / 64.0;
            (m, v)
        };
        let ((_, vs), (mr, vr)) = (b(&s), b(&r));
        let sigma = (vs + vr + (RELATIVE_FLOOR * mr).powi(2)).sqrt();
        assert!((cell.sigma - sigma).abs() < 1e-9 * sigma);
        assert!((cell.detectable_shift(c.z_critical) - z * sigma / mr).abs() < 1e-9);
        // with 8 replicates of noise 0.05 a pixel: σ ≈ 0.05 m √2 / √(8 · 64), so about 1.2 %
        let expected = z * NOISE as f64 * 2f64.sqrt() / (8.0 * 64f64).sqrt();
        let d = c.detectable().expect("bright blocks");
        assert!((d.median - expected).abs() < 0.15 * expected, "median {} against {expected}", d.median);
        // and a shift of twice that is caught (z ≈ 2 z_crit), one of a third is not flagged
        let caught = compare(&estimate(5, &in_block_1_2, 2, 2.0 * d.worst as f32), &r, BLOCK, 0.01);
        assert!(caught.failures().iter().any(|f| (f.row, f.col, f.channel) == (1, 2, 2)), "{}", caught.summary());
        let missed = compare(&estimate(5, &in_block_1_2, 2, d.median as f32 / 3.0), &r, BLOCK, 0.01);
        assert!(missed.passed(), "{}", missed.summary());
    }

    #[test]
    fn noiseless_blocks_are_judged_to_rounding() {
        let flat = Estimate { width: 8, height: 8, mean: vec![Vec3::splat(0.5); 64], se: vec![Vec3::ZERO; 64] };
        assert!(compare(&flat, &flat, 8, 0.01).passed());
        let rounded = flat.scaled(1.0 + 1e-7);
        assert!(compare(&rounded, &flat, 8, 0.01).passed());
        let brighter = flat.scaled(1.001);
        assert!(!compare(&brighter, &flat, 8, 0.01).passed());
        let black = Estimate { mean: vec![Vec3::ZERO; 64], ..flat.clone() };
        let c = compare(&black, &black, 8, 0.01);
        assert!(c.passed() && c.detectable().is_none());
    }

    #[test]
    fn save_and_load_round_trip_and_errors_name_the_file() {
        let dir = std::env::temp_dir().join(format!("trax-image-check-io-{}", std::process::id()));
        let e = plain(9);
        e.save(&dir, "gradient").expect("saved");
        assert_eq!(Estimate::load(&dir, "gradient").expect("loaded"), e);
        let missing = Estimate::load(&dir, "nothing").expect_err("no such files");
        assert_eq!(missing.path, dir.join("nothing.mean.exr"));
        assert!(missing.to_string().contains("nothing.mean.exr: missing"), "{missing}");
        // a standard-error image of another size
        Estimate { width: 2, height: 2, mean: vec![Vec3::ONE; 4], se: vec![Vec3::ONE; 4] }.save(&dir, "small").unwrap();
        std::fs::copy(Estimate::se_path(&dir, "small"), Estimate::se_path(&dir, "gradient")).unwrap();
        let mismatch = Estimate::load(&dir, "gradient").expect_err("sizes differ");
        assert_eq!(mismatch.path, dir.join("gradient.se.exr"));
        assert!(mismatch.what.contains("2x2") && mismatch.what.contains("32x32"), "{mismatch}");
        // not an image at all
        std::fs::write(Estimate::mean_path(&dir, "small"), b"not an image").unwrap();
        let broken = Estimate::load(&dir, "small").expect_err("not an EXR");
        assert_eq!(broken.path, dir.join("small.mean.exr"));
        std::fs::remove_dir_all(&dir).ok();
    }
}
