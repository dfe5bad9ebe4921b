//! `trax-tonemap`: from the linear radiance a path tracer computes to values a display can show
//! (slides 40-41).
//!
//! Library code that comes with step 06, not part of its exercise: step 06 re-exports it as
//! `step06_pure_path_tracing::tonemap` (its path statistics weigh colours by [`luminance`]), and
//! the `trax` command tone maps its PNGs with it. Its tests live in this crate, so that the tests
//! of step 06 are those of the student's code alone.
//!
//! # Why an image needs it
//!
//! A path tracer's framebuffer holds radiance: linear, unbounded, in whatever units the scene's
//! emitters use. The Cornell box's light emits (17, 12, 4), so a pixel that sees it is far
//! above 1, while a wall lit only by light that bounced twice may be a few hundredths. A display
//! shows a fixed range, and the PNG writer ([`trax_sim::output::to_display_byte`]) simply clips
//! to [0, 1] before it encodes. A pure path tracer makes this worse (slide 40): a path adds light
//! only when it happens to hit an emitter, and with a small light most paths never do, so the
//! image comes out dark and its few bright pixels clip. *Tone mapping* squeezes the range of
//! the radiance into the range of the display. It adds no information: slide 41's image is "the
//! exact same information as the previous image", shown differently.
//!
//! # Where it sits
//!
//! Every operator here maps a linear colour to a *display-linear* colour in [0, 1]: still linear
//! (twice the value is twice the light the display emits), but bounded. The sRGB transfer
//! curve ([`srgb_encode`], applied by the PNG writer) then turns display-linear values into the
//! bytes of the file. Tone mapping and the sRGB curve are different steps: the first decides how
//! much of the display's range a radiance gets, the second compensates for how displays turn
//! bytes into light. The EXR output keeps the radiance untouched.
//!
//! # Exposure
//!
//! All operators but [`ToneMap::Clamp`] first multiply the radiance by an *exposure*, as a
//! camera's shutter time and aperture scale the light that reaches the film. The exposure can be
//! chosen from the image itself ([`auto_exposure`]): Reinhard et al. (2002) measure the image's
//! *key*, how bright it is overall, by its log-average luminance ([`log_average_luminance`]),
//! and scale it so that this average lands on middle grey, 0.18.
//!
//! # The operators
//!
//! - [`ToneMap::Clamp`]: nothing, the radiance clips at 1. Right for images already in [0, 1].
//! - [`ToneMap::Exposure`]: scale, then clip. Linear up to the clipping point: faithful
//!   contrast, but everything brighter than `1 / exposure` is the same white.
//! - [`ToneMap::Reinhard`]: Reinhard's global operator with a white point. Compresses high
//!   luminances smoothly instead of clipping them, and keeps the hue.
//! - [`ToneMap::Filmic`]: John Hable's "Uncharted 2" curve, shaped like a film's response: a
//!   linear start in the shadows and a long, soft shoulder that compresses the highlights and
//!   reaches white at a fixed point. Applied to each channel, it also bleaches very bright
//!   colours toward white, as film does.
//!
//! Every operator is robust to what a renderer may produce by accident: a NaN or negative
//! channel counts as 0, a `+inf` channel as infinitely bright (1, white), and no output is NaN.
//!
//! # References
//!
//! - E. Reinhard, M. Stark, P. Shirley, J. Ferwerda, "Photographic Tone Reproduction for
//!   Digital Images", SIGGRAPH 2002 (equations 1-4).
//! - J. Hable, "Filmic Tonemapping Operators" (2010) and "Uncharted 2: HDR Lighting" (GDC 2010).
//! - IEC 61966-2-1 (sRGB).

use glam::Vec3;

/// The sRGB transfer curve, as the PNG writer applies it: re-exported for the tests.
pub use trax_sim::output::srgb_encode;

/// Middle grey: the display-linear value a scene's log-average luminance is mapped to by
/// [`auto_exposure`] (the key of Reinhard et al.'s "normal" scene).
pub const DEFAULT_KEY: f32 = 0.18;

/// The `δ` of [`log_average_luminance`]: keeps the logarithm of black pixels finite.
pub const LOG_DELTA: f32 = 1e-4;

/// The smallest white point [`resolve`] chooses, and the smallest [`ToneMap::Reinhard`] uses.
pub const MIN_WHITE: f32 = 1e-6;

/// Rec. 709 / sRGB luminance weights.
const LUMA: [f64; 3] = [0.2126, 0.7152, 0.0722];

/// Rec. 709 / sRGB luminance weights: `Y = 0.2126 r + 0.7152 g + 0.0722 b`.
///
/// Luminance is the brightness an eye perceives in a linear colour. The eye is most sensitive to
/// green and least to blue, hence the weights; they sum to 1, so a grey `(v, v, v)` has
/// luminance `v`. The weights are the Y row of the linear sRGB to CIE XYZ matrix: they apply to
/// *linear* values, never to sRGB-encoded ones.
pub fn luminance(c: Vec3) -> f32 {
    0.2126 * c.x + 0.7152 * c.y + 0.0722 * c.z
}

/// Luminance in f64: sums of large f32 radiance cannot overflow there.
fn luminance64(c: [f64; 3]) -> f64 {
    LUMA[0] * c[0] + LUMA[1] * c[1] + LUMA[2] * c[2]
}

/// A pixel an image statistic can use: every channel finite and not negative.
fn usable(c: Vec3) -> bool {
    c.is_finite() && c.min_element() >= 0.0
}

/// The log-average ("geometric mean") luminance of an image, Reinhard et al. 2002, equation 1:
///
/// ```text
/// L_avg = exp( (1 / N) Σ ln(δ + L(x, y)) ),    δ = 1e-4
/// ```
///
/// Why the logarithm: brightness is perceived in ratios, not differences. The arithmetic mean
/// of an image with a visible light source is dominated by the few pixels on the light; the
/// geometric mean treats a factor 2 the same wherever it happens, so it measures how bright the
/// image looks overall (its *key*). For a constant image it is that constant (plus `δ`); for an
/// image half `a`, half `b` it is `√(ab)`. The small `δ` keeps black pixels (`ln 0 = -∞`) from
/// pulling the average to 0.
///
/// Pixels with a non-finite or negative channel are skipped: they are left out of the sum and
/// of `N`, as if absent. An image with no pixels, or none usable, gives 0. The sum is taken in
/// f64, so a large image loses no precision.
pub fn log_average_luminance(pixels: &[Vec3]) -> f32 {
    let (sum, n) = pixels.iter().filter(|c| usable(**c)).fold((0.0f64, 0usize), |(sum, n), c| {
        let l = luminance64(c.as_dvec3().to_array());
        (sum + (f64::from(LOG_DELTA) + l).ln(), n + 1)
    });
    if n == 0 { 0.0 } else { (sum / n as f64).exp() as f32 }
}

/// The exposure that maps the image's log-average luminance to the middle grey `key`
/// ([`DEFAULT_KEY`], 0.18, by default): `key / L_avg` (Reinhard et al. 2002, equation 2).
///
/// After this exposure a "typical" pixel of the image sits at `key`, whatever the scene's units
/// and however few paths found the light: this is what rescues a dark pure path traced image
/// (slide 40). A larger key makes a brighter image (a snow scene), a smaller one a darker image.
/// An image with no usable pixels (`L_avg = 0`) gets exposure 1.
pub fn auto_exposure(pixels: &[Vec3], key: f32) -> f32 {
    let average = log_average_luminance(pixels);
    if average > 0.0 { key / average } else { 1.0 }
}

/// A tone-mapping operator with its parameters resolved: maps linear radiance to display-linear
/// values in [0, 1]. [`resolve`] builds one for an image from the command line's choice.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ToneMap {
    /// No operator: the values as they are, clipped to [0, 1] (what the PNG writer would do
    /// anyway). Radiance above 1 is lost to white, and a dark image stays dark.
    Clamp,
    /// Multiply by `exposure`, then clip to [0, 1] (the sRGB curve does the rest):
    /// `out = min(exposure · c, 1)` per channel. Everything brighter than `1 / exposure` clips.
    Exposure {
        /// The factor the radiance is multiplied by.
        exposure: f32,
    },
    /// Reinhard's global operator with a white point (Reinhard et al. 2002, equation 4), after
    /// multiplying by `exposure`. On the luminance `L` of the exposed colour:
    ///
    /// ```text
    /// L_d = L (1 + L / white²) / (1 + L)
    /// ```
    ///
    /// and the colour is scaled by `L_d / L`, so its chromaticity (the ratios of its channels)
    /// is kept: the operator changes brightness, not hue. Without the `L / white²` term,
    /// `L / (1 + L)` maps every luminance below 1 but reaches 1 only at infinity, which makes
    /// the brightest parts of an image grey. The term bends the curve up so that `L = white`
    /// maps to exactly 1: `white (1 + 1 / white) / (1 + white) = 1`. `white` is thus the
    /// smallest (exposed) luminance that maps to 1; brighter ones burn out on purpose.
    /// Small luminances are left nearly alone (`L_d ≈ L`); above them the curve rises ever more
    /// slowly, as `L / (1 + L)` does, until the white term lifts it to 1 at `white`.
    ///
    /// A saturated colour can still have a channel above 1 after the scaling; it clips.
    /// `white = +inf` gives the plain `L / (1 + L)`; a `white` below [`MIN_WHITE`] (or NaN) acts
    /// as [`MIN_WHITE`].
    Reinhard {
        /// The factor the radiance is multiplied by first.
        exposure: f32,
        /// The smallest exposed luminance that maps to 1.
        white: f32,
    },
    /// John Hable's filmic curve from Uncharted 2, with his published constants, his exposure
    /// bias of 2 and his linear white point `W = 11.2`, after multiplying by `exposure`. Per
    /// channel, with `x = 2 · exposure · c`:
    ///
    /// ```text
    /// f(x) = (x (A x + C B) + D E) / (x (A x + B) + D F) - E / F
    /// out  = min(f(x) / f(W), 1)
    ///
    /// A = 0.15 (shoulder strength)   B = 0.50 (linear strength)   C = 0.10 (linear angle)
    /// D = 0.20 (toe strength)        E = 0.02 (toe numerator)     F = 0.30 (toe denominator)
    /// ```
    ///
    /// `f` is a ratio of two quadratics. The `- E / F` makes `f(0) = 0`, and dividing by `f(W)`
    /// makes `W` white. Near 0 the curve is linear, with the slope `B (C F - E) / (D F²)`
    /// (0.383 after the division by `f(W)`): the toe constants `D`, `E`, `F` set how dark the
    /// shadows start. From there the slope falls steadily, so brighter and brighter values are
    /// compressed more and more (the shoulder, set by `A`) instead of clipping all at once; `f`
    /// tends to `1 - E / F`, above `f(W)`, so everything from `W` up is white. Hable's shader
    /// multiplies by his exposure bias of 2 before the curve: without it middle grey (0.18)
    /// would come out at 0.067, with it at 0.128, in the range the other operators put it.
    /// Because each channel goes through the curve on its own, a very bright saturated colour
    /// moves toward white, as on film, and the hue of bright colours is not kept.
    Filmic {
        /// The factor the radiance is multiplied by first (before Hable's own bias of 2).
        exposure: f32,
    },
}

/// Hable's constants (Uncharted 2), see [`ToneMap::Filmic`].
const HABLE_A: f64 = 0.15;
const HABLE_B: f64 = 0.50;
const HABLE_C: f64 = 0.10;
const HABLE_D: f64 = 0.20;
const HABLE_E: f64 = 0.02;
const HABLE_F: f64 = 0.30;
/// Hable's linear white point: the (biased) input that maps to 1.
pub const HABLE_WHITE: f32 = 11.2;
/// Hable's exposure bias, applied after the operator's exposure.
pub const HABLE_EXPOSURE_BIAS: f32 = 2.0;

/// Hable's curve `f(x)` before the division by `f(W)`.
fn hable(x: f64) -> f64 {
    (x * (HABLE_A * x + HABLE_C * HABLE_B) + HABLE_D * HABLE_E) / (x * (HABLE_A * x + HABLE_B) + HABLE_D * HABLE_F)
        - HABLE_E / HABLE_F
}

/// A channel as the operators see it: NaN and negative values (−∞ included) are 0, `+inf`
/// stays.
fn clean(v: f32) -> f64 {
    if v > 0.0 { f64::from(v) } else { 0.0 }
}

/// An exposure as the operators use it: NaN and negative exposures are 0.
fn clean_exposure(e: f32) -> f64 {
    if e > 0.0 { f64::from(e) } else { 0.0 }
}

/// `e · v` for a cleaned channel and exposure, with `0 · inf = 0` (black stays black).
fn expose(v: f64, e: f64) -> f64 {
    if v == 0.0 || e == 0.0 { 0.0 } else { v * e }
}

impl ToneMap {
    /// The display-linear value in [0, 1] of one linear colour.
    ///
    /// Robust: NaN or negative channels count as 0, a `+inf` channel gives 1 (white), and the
    /// result is never NaN. The arithmetic runs in f64, so exposing a huge radiance cannot
    /// overflow on the way.
    pub fn apply(&self, c: Vec3) -> Vec3 {
        let input = c.to_array();
        let x = input.map(clean);
        let out: [f64; 3] = match *self {
            ToneMap::Clamp => x,
            ToneMap::Exposure { exposure } => {
                let e = clean_exposure(exposure);
                x.map(|v| expose(v, e))
            }
            ToneMap::Reinhard { exposure, white } => {
                let e = clean_exposure(exposure);
                let x = x.map(|v| expose(v, e));
                let w = f64::from(white.max(MIN_WHITE));
                let l = luminance64(x);
                // scale = L_d / L = (1 + L / w²) / (1 + L); for L = inf its limit, 1 / w²
                let scale = if l == 0.0 {
                    0.0
                } else if l.is_infinite() {
                    1.0 / (w * w)
                } else {
                    (1.0 + l / (w * w)) / (1.0 + l)
                };
                // an infinite channel is white; with it every finite channel's share tends to v / w²
                x.map(|v| {
                    if v == 0.0 {
                        0.0
                    } else if v.is_infinite() {
                        1.0
                    } else {
                        v * scale
                    }
                })
            }
            ToneMap::Filmic { exposure } => {
                let e = clean_exposure(exposure) * f64::from(HABLE_EXPOSURE_BIAS);
                let white_scale = 1.0 / hable(f64::from(HABLE_WHITE));
                x.map(|v| {
                    let v = expose(v, e);
                    // f rises to its asymptote 1 - E/F, which is above f(W): inf is white
                    if v.is_infinite() {
                        1.0
                    } else if v == 0.0 {
                        // f(0) is 0, but D E / (D F) - E / F may round to a hair above it
                        0.0
                    } else {
                        hable(v) * white_scale
                    }
                })
            }
        };
        // +inf is white even under exposure 0; a NaN cannot arise above, but would be black
        Vec3::from_array(std::array::from_fn(|k| {
            if input[k] == f32::INFINITY {
                1.0
            } else if out[k].is_nan() {
                0.0
            } else {
                out[k].clamp(0.0, 1.0) as f32
            }
        }))
    }

    /// [`ToneMap::apply`] on every pixel of an image, in order.
    pub fn apply_image(&self, pixels: &[Vec3]) -> Vec<Vec3> {
        pixels.iter().map(|&c| self.apply(c)).collect()
    }

    /// Which operator this is.
    pub fn kind(&self) -> ToneMapKind {
        match self {
            ToneMap::Clamp => ToneMapKind::Clamp,
            ToneMap::Exposure { .. } => ToneMapKind::Exposure,
            ToneMap::Reinhard { .. } => ToneMapKind::Reinhard,
            ToneMap::Filmic { .. } => ToneMapKind::Filmic,
        }
    }

    /// The operator's name on the command line: "clamp", "exposure", "reinhard" or "filmic".
    pub fn name(&self) -> &'static str {
        self.kind().name()
    }
}

/// What the user asks for on the command line (`--tonemap NAME`), before the exposure and the
/// white point are resolved for an image ([`resolve`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ToneMapKind {
    /// [`ToneMap::Clamp`].
    Clamp,
    /// [`ToneMap::Exposure`].
    Exposure,
    /// [`ToneMap::Reinhard`].
    Reinhard,
    /// [`ToneMap::Filmic`].
    Filmic,
}

impl ToneMapKind {
    /// Every operator, in the order the help text lists them.
    pub const ALL: [ToneMapKind; 4] =
        [ToneMapKind::Clamp, ToneMapKind::Exposure, ToneMapKind::Reinhard, ToneMapKind::Filmic];

    /// The name on the command line.
    pub fn name(self) -> &'static str {
        match self {
            ToneMapKind::Clamp => "clamp",
            ToneMapKind::Exposure => "exposure",
            ToneMapKind::Reinhard => "reinhard",
            ToneMapKind::Filmic => "filmic",
        }
    }

    /// The operator with this name (ASCII case ignored), or `None`.
    pub fn parse(s: &str) -> Option<ToneMapKind> {
        ToneMapKind::ALL.into_iter().find(|k| k.name().eq_ignore_ascii_case(s))
    }
}

/// Builds the operator `kind` for an image.
///
/// - `exposure`: `None` asks for [`auto_exposure`] with the key [`DEFAULT_KEY`] (0.18).
///   [`ToneMap::Clamp`] has no exposure and ignores it.
/// - `white` (Reinhard only): `None` asks for the largest exposed luminance among the image's
///   usable pixels (finite, not negative), Reinhard et al. 2002's default choice: the brightest
///   pixel maps to white and nothing clips in luminance. It is at least [`MIN_WHITE`], so a
///   black image still gets a usable operator. A given `white` is in exposed units too.
pub fn resolve(kind: ToneMapKind, pixels: &[Vec3], exposure: Option<f32>, white: Option<f32>) -> ToneMap {
    let exposure = || exposure.unwrap_or_else(|| auto_exposure(pixels, DEFAULT_KEY));
    match kind {
        ToneMapKind::Clamp => ToneMap::Clamp,
        ToneMapKind::Exposure => ToneMap::Exposure { exposure: exposure() },
        ToneMapKind::Filmic => ToneMap::Filmic { exposure: exposure() },
        ToneMapKind::Reinhard => {
            let exposure = exposure();
            let white = white.unwrap_or_else(|| {
                let e = clean_exposure(exposure);
                let brightest = pixels
                    .iter()
                    .filter(|c| usable(**c))
                    .map(|c| expose(luminance64(c.as_dvec3().to_array()), e))
                    .fold(0.0f64, f64::max);
                brightest.min(f64::from(f32::MAX)).max(f64::from(MIN_WHITE)) as f32
            });
            ToneMap::Reinhard { exposure, white }
        }
    }
}
