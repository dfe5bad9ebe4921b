//! Long renders in passes: the running sum of every finished pass, and the file it is saved in,
//! so that a later `trax render --resume` continues where the last one stopped and `trax merge`
//! combines ranges of samples rendered on different machines.
//!
//! A render of `N` samples a pixel runs passes of `--pass-samples` samples each (the last one
//! may be shorter). Pass `k` draws its random numbers from its own seed ([`pass_seed`]), so a
//! render that stops after some passes and is resumed gives the same bytes as one that never
//! stopped, and sample `s` of a pixel (in pass `s / P`) is the same sample whichever run
//! renders it: `trax render --sample-range A..B` renders the passes `A / P .. B / P` alone.
//! After every pass the sums so far are written to `PREFIX.accum` (through a temporary file: a
//! crash never leaves half a state behind). A pass stopped part way (Ctrl-C) keeps the blocks
//! of pixels it finished: their samples are in the sum, and `--resume` shades the other blocks
//! of that pass before going on, so no finished sample is lost.
//!
//! # Sums that do not depend on the order they are added in
//!
//! A pass gives, per pixel and channel, the mean `m` of its `n` samples (an `f32`: the
//! framebuffer). The state keeps two sums a channel, over the passes: `Σ n·m` (the sum of the
//! samples) and `Σ n·m²` (the sum of the squares of the pass's unit, the pass mean, once for each
//! of its samples; with `--pass-samples 1` these are the samples' own sums of squares). Both are
//! held in **fixed point**: an `i128` counting units of 2^-[`FRACTION_BITS`] (2^-64). Each
//! pass's `n·m` and `n·m²` is converted to that grid once (exactly: an `f32` times an integer is
//! an integer times a power of two; rounded to nearest, ties to even, only below 2^-64), and
//! the passes are then added as integers, which is associative: merging ranges in any order, or
//! rendering them in one go, gives the same bits. The limits:
//!
//! - `n·m` is exact for every `|m| >= 2^-41` (about 4.5e-13); smaller values are rounded to the
//!   nearest 2^-64 (an absolute error below 2.8e-20). `n·m²` is exact for `|m| >= 2^-9` and
//!   rounded the same way below.
//! - A pass mean with `|m| > 2^30` ([`MAX_MEAN`]), infinite or NaN makes that channel's sum
//!   non-finite, as `f64` addition would: `+inf`, `-inf`, or NaN (`+inf` plus `-inf` is NaN,
//!   NaN stays NaN), a rule that is associative too. The sum of squares does the same above
//!   `|m| > 2^14` ([`MAX_SQUARED_MEAN`]). With at most 2^32 samples a pixel, no finite sum can
//!   leave the `i128`'s range, whatever the order.
//! - The image is `sum / samples`: the sum rounded to `f64` once, divided, rounded to `f32`. For
//!   one pass this is the framebuffer itself, bit for bit (`n·m` holds at most 44 significant
//!   bits); for several it is the exact sum rounded once, which is what the sequential `f64`
//!   sum of earlier versions gave whenever that sum was exact (passes within a factor of about
//!   2^29 of each other).
//!
//! # What a state belongs to
//!
//! The file records what made the image ([`Identity`]): the trax version, the kernel and its
//! options, the image size, depth, epsilon, far distance, background, the machine's shape, the
//! seed, the pass size, a hash of the scene files' bytes (OBJ, MTL, view, light) and a
//! fingerprint of the memory image the scene loaded into ([`memory_fingerprint`]). `--resume`
//! and `trax merge` refuse a file that belongs to anything else, naming what differs.
//!
//! # The file (format 3, little-endian)
//!
//! | Bytes | What |
//! |---|---|
//! | 8 | magic `TRAXACC3` |
//! | 4 | `L`, the length of the identity text |
//! | `L` | the identity: UTF-8 lines `key value` ([`Identity`]) |
//! | 4 × 4 | first pass, passes finished, samples a pixel finished, samples of the pass in progress (0 if none) |
//! | 1 a block | 1 if that block of pixels ([`trax_sim::runner::blocks`]) holds the pass in progress |
//! | 96 a pixel | bottom row first; R, G, B, each `i128` `Σ n·m` then `i128` `Σ n·m²` |
//! | 8 | checksum of every byte before it ([`checksum`]) |
//!
//! The non-finite sums are `i128::MAX` (+inf), `i128::MIN` (-inf) and `i128::MIN + 1` (NaN); a
//! finite sum is below 2^126 in magnitude.

use std::fmt::Write as _;
use std::path::Path;

use glam::Vec3;
use trax_sim::layout::header;
use trax_sim::machine::Machine;
use trax_sim::output;
use trax_sim::runner;

/// The magic of the current format; `TRAXACC` and a digit for every format.
const MAGIC: &[u8; 8] = b"TRAXACC3";
/// The format this version reads and writes.
pub const FORMAT: u8 = 3;

/// Bits after the binary point of the fixed-point sums.
pub const FRACTION_BITS: u32 = 64;
/// The largest `|m|` (a pass's mean) whose `n·m` is summed as a finite number: 2^30.
pub const MAX_MEAN: f32 = (1u64 << 30) as f32;
/// The largest `|m|` whose `n·m²` is summed as a finite number: 2^14.
pub const MAX_SQUARED_MEAN: f32 = (1u64 << 14) as f32;

/// Non-finite sums, as they are stored.
const POS_INF: i128 = i128::MAX;
const NEG_INF: i128 = i128::MIN;
const NAN: i128 = i128::MIN + 1;
/// Every finite sum is below this in magnitude (2^32 samples of at most 2^30, at 2^64 a unit).
const FINITE_LIMIT: i128 = 1 << 126;

/// A pass's `n·m` (or, with `square`, `n·m²`) in units of 2^-64: exact where the grid holds it,
/// else rounded to nearest, ties to even; non-finite (see the module's doc) when `m` is NaN,
/// infinite or above [`MAX_MEAN`] (squares: [`MAX_SQUARED_MEAN`]).
pub fn to_fixed(m: f32, n: u32, square: bool) -> i128 {
    if m.is_nan() {
        return NAN;
    }
    let limit = if square { MAX_SQUARED_MEAN } else { MAX_MEAN };
    if m.abs() > limit {
        return if square || m > 0.0 { POS_INF } else { NEG_INF };
    }
    if m == 0.0 || n == 0 {
        return 0;
    }
    // m = mantissa · 2^exp exactly
    let bits = m.to_bits();
    let field = ((bits >> 23) & 0xFF) as i32;
    let (mantissa, exp) = match field {
        0 => ((bits & 0x7F_FFFF) as u128, -149),
        _ => (((bits & 0x7F_FFFF) | 0x80_0000) as u128, field - 150),
    };
    let (mantissa, exp) = if square { (mantissa * mantissa, 2 * exp) } else { (mantissa, exp) };
    // at most 48 + 20 bits
    let value = mantissa * n as u128;
    let shift = exp + FRACTION_BITS as i32;
    let magnitude = if shift >= 0 {
        value << shift
    } else if -shift >= 128 {
        0
    } else {
        let s = -shift as u32;
        let (q, r) = (value >> s, value & ((1u128 << s) - 1));
        let half = 1u128 << (s - 1);
        q + u128::from(r > half || (r == half && q & 1 == 1))
    };
    let magnitude = magnitude as i128;
    if !square && m < 0.0 { -magnitude } else { magnitude }
}

/// `a + b` of two fixed-point sums: exact for finite sums, IEEE's rule for the non-finite.
pub fn add_fixed(a: i128, b: i128) -> i128 {
    match (a, b) {
        (NAN, _) | (_, NAN) | (POS_INF, NEG_INF) | (NEG_INF, POS_INF) => NAN,
        (POS_INF, _) | (_, POS_INF) => POS_INF,
        (NEG_INF, _) | (_, NEG_INF) => NEG_INF,
        // below FINITE_LIMIT as long as the samples stay below 2^32 (the files are held to
        // their samples' bound when read); NaN, never a wrapped sum, should that fail
        _ => a.checked_add(b).filter(|s| s.unsigned_abs() < FINITE_LIMIT as u128).unwrap_or(NAN),
    }
}

/// A fixed-point sum as an `f64`, rounded once (to nearest, ties to even).
pub fn fixed_to_f64(v: i128) -> f64 {
    match v {
        NAN => f64::NAN,
        POS_INF => f64::INFINITY,
        NEG_INF => f64::NEG_INFINITY,
        // the scale is a power of two: exact
        _ => v as f64 * 2f64.powi(-(FRACTION_BITS as i32)),
    }
}

/// Whether `v` can be a sum of `samples` samples: non-finite, or at most `samples` times the
/// largest finite contribution (2^30 a sample for sums, 2^28 for squares, in units of 2^-64). A
/// file's sums are held to this when it is read, so that no merge of files can leave the range.
fn is_valid_fixed(v: i128, samples: u32, square: bool) -> bool {
    let unit_bits = FRACTION_BITS + if square { 28 } else { 30 };
    matches!(v, NAN | POS_INF | NEG_INF) || v.unsigned_abs() <= (samples as u128) << unit_bits
}

/// What a render's image depends on, as `key value` lines in a fixed order; two states can be
/// continued or merged only if every line agrees. [`Identity::difference`] names the first that
/// does not.
#[derive(Clone, Debug, PartialEq, Eq, Default)]
pub struct Identity {
    pub fields: Vec<(String, String)>,
}

/// The flags behind each key of an [`Identity`], for messages.
fn flags_of(key: &str) -> &'static str {
    match key {
        "trax" => "the trax version",
        "kernel" => "--step",
        "path-options" => "--roulette-from, --no-roulette, --min-attenuation, --gi-rays",
        "width" => "--width",
        "height" => "--height",
        "ray-depth" => "--ray-depth",
        "epsilon" => "--epsilon",
        "far" => "--far-value",
        "background" => "--background",
        "hardware" => "--num-TMs, --num-l2s, --num-thread-procs, --threads-per-proc",
        "seed" => "--seed",
        "pass-samples" => "--pass-samples",
        "scene-files" => "the scene files' contents (--model, --view-file, --light-file, the MTL files)",
        "memory" => "the scene as laid out in memory",
        _ => "a setting",
    }
}

impl Identity {
    /// Adds the line `key value` (`value` on one line).
    pub fn with(mut self, key: &str, value: impl std::fmt::Display) -> Self {
        let value = value.to_string().replace('\n', " ");
        self.fields.push((key.to_string(), value));
        self
    }

    /// The value of `key`.
    pub fn get(&self, key: &str) -> Option<&str> {
        self.fields.iter().find(|(k, _)| k == key).map(|(_, v)| v.as_str())
    }

    /// The lines, as the file holds them.
    pub fn text(&self) -> String {
        let mut s = String::new();
        for (k, v) in &self.fields {
            let _ = writeln!(s, "{k} {v}");
        }
        s
    }

    fn parse(text: &str) -> Result<Identity, String> {
        let mut fields = Vec::new();
        for (i, line) in text.lines().enumerate() {
            let (k, v) = line.split_once(' ').ok_or_else(|| format!("identity line {} is not `key value`", i + 1))?;
            fields.push((k.to_string(), v.to_string()));
        }
        Ok(Identity { fields })
    }

    /// FNV-1a 64 of the text: one number for what the image depends on.
    pub fn fingerprint(&self) -> u64 {
        fnv1a(0xCBF2_9CE4_8422_2325, self.text().as_bytes())
    }

    /// The first setting in which `self` (described as `ours`) and `other` (`theirs`) differ,
    /// as `(key, the flags behind it, our value, their value)`, or `None` if they agree.
    pub fn difference<'a>(&'a self, other: &'a Identity) -> Option<(&'a str, &'static str, String, String)> {
        let value = |id: &Identity, k: &str| id.get(k).map_or("(none)".to_string(), str::to_string);
        let mut keys: Vec<&str> = self.fields.iter().map(|(k, _)| k.as_str()).collect();
        keys.extend(other.fields.iter().map(|(k, _)| k.as_str()).filter(|k| self.get(k).is_none()));
        keys.into_iter()
            .find(|k| self.get(k) != other.get(k))
            .map(|k| (k, flags_of(k), value(self, k), value(other, k)))
    }
}

/// The running sums of a render's finished passes.
#[derive(Clone, Debug, PartialEq)]
pub struct Accumulation {
    pub width: u32,
    pub height: u32,
    pub seed: u64,
    pub pass_samples: u32,
    /// What the image depends on (width, height, seed and pass size among it).
    pub identity: Identity,
    /// The first pass in the sums: sample `first_pass · pass_samples` is the first one.
    pub first_pass: u32,
    /// Passes finished.
    pub passes: u32,
    /// Samples a pixel finished.
    pub samples: u32,
    /// Samples a pixel of the pass stopped part way (0 if none), and which blocks of pixels
    /// ([`trax_sim::runner::blocks`]) it finished.
    pub partial_samples: u32,
    pub partial_blocks: Vec<bool>,
    /// Per pixel and channel, `Σ n·m` over the passes in fixed point ([`to_fixed`]).
    pub sum: Vec<[i128; 3]>,
    /// Per pixel and channel, `Σ n·m²` over the passes in fixed point.
    pub sum_sq: Vec<[i128; 3]>,
}

/// The seed of pass `k` of a render with seed `seed`: `seed` itself for the first pass (so a
/// render of one pass is the render it always was), a SplitMix64 mix of both after that.
pub fn pass_seed(seed: u64, k: u32) -> u64 {
    if k == 0 {
        return seed;
    }
    let mut z = seed ^ (k as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// The file's checksum: FNV-1a 64 taken a little-endian 8-byte word at a time (the last word
/// padded with zeros), eight times fewer steps than byte by byte on a file of tens of megabytes.
pub fn checksum(bytes: &[u8]) -> u64 {
    const PRIME: u64 = 0x100_0000_01B3;
    let mut h: u64 = 0xCBF2_9CE4_8422_2325;
    let mut words = bytes.chunks_exact(8);
    for w in &mut words {
        h = (h ^ u64::from_le_bytes(w.try_into().expect("8 bytes"))).wrapping_mul(PRIME);
    }
    let rest = words.remainder();
    if !rest.is_empty() {
        let mut last = [0u8; 8];
        last[..rest.len()].copy_from_slice(rest);
        h = (h ^ u64::from_le_bytes(last)).wrapping_mul(PRIME);
    }
    h
}

fn fnv1a(mut h: u64, bytes: &[u8]) -> u64 {
    const PRIME: u64 = 0x100_0000_01B3;
    for &b in bytes {
        h = (h ^ b as u64).wrapping_mul(PRIME);
    }
    h
}

/// FNV-1a 64 over the files of a scene: each file's role, length and bytes, in the order
/// given (paths left out, so that the same files elsewhere give the same hash).
pub fn hash_files(files: &[(&str, &[u8])]) -> u64 {
    let mut h = 0xCBF2_9CE4_8422_2325;
    for (role, bytes) in files {
        h = fnv1a(h, role.as_bytes());
        h = fnv1a(h, &(bytes.len() as u64).to_le_bytes());
        h = fnv1a(h, bytes);
    }
    h
}

/// FNV-1a over the machine's memory, leaving out what passes change or size: the
/// framebuffer, the pass's sample count (word 17, which [`Machine::set_pass_samples`] sets),
/// and the kernel's heap with the memory size (word 15), which follow the samples of the largest pass a run takes, so that a continuation with
/// fewer samples left lays out a smaller heap.
pub fn memory_fingerprint(machine: &Machine) -> u64 {
    let mut h: u64 = 0xCBF2_9CE4_8422_2325;
    let memory = machine.memory();
    let fb_start = trax_sim::layout::FRAMEBUFFER as usize;
    let fb_end = fb_start + 3 * (machine.width() as usize * machine.height() as usize);
    let words = memory.snapshot(0, memory.len());
    // the heap starts after END and the two queue words
    let heap = (words[header::END_MEMORY as usize] as usize + 2).min(words.len());
    let sized_by_passes = [header::NUM_SAMPLES as usize, header::MEM_SIZE as usize];
    for (addr, word) in words[..heap].iter().enumerate() {
        if (fb_start..fb_end).contains(&addr) || sized_by_passes.contains(&addr) {
            continue;
        }
        h = fnv1a(h, &word.to_le_bytes());
    }
    h
}

/// Bytes of the fixed part after the identity text: four u32.
const COUNTS_BYTES: usize = 16;
/// Bytes a pixel: 3 channels of two i128.
const PIXEL_BYTES: usize = 3 * 2 * 16;

impl Accumulation {
    /// An empty state: no pass yet, starting at pass `first_pass`. `identity` must hold `width`,
    /// `height`, `seed` and `pass-samples` ([`Accumulation::identity_for`] gives them).
    pub fn new(identity: Identity, first_pass: u32) -> Result<Self, String> {
        let number = |key: &str| -> Result<u64, String> {
            let v = identity.get(key).ok_or_else(|| format!("the identity has no `{key}`"))?;
            v.parse().map_err(|_| format!("`{key}` is `{v}`, not a whole number"))
        };
        let small = |key: &str| -> Result<u32, String> {
            u32::try_from(number(key)?).map_err(|_| format!("`{key}` is out of range"))
        };
        let (width, height, seed, pass_samples) =
            (small("width")?, small("height")?, number("seed")?, small("pass-samples")?);
        let pixels = width as usize * height as usize;
        Ok(Accumulation {
            width,
            height,
            seed,
            pass_samples,
            identity,
            first_pass,
            passes: 0,
            samples: 0,
            partial_samples: 0,
            partial_blocks: vec![false; runner::blocks(width, height)],
            sum: vec![[0; 3]; pixels],
            sum_sq: vec![[0; 3]; pixels],
        })
    }

    /// An identity holding the four numbers every state has, followed by `rest`.
    pub fn identity_for(width: u32, height: u32, seed: u64, pass_samples: u32, rest: Identity) -> Identity {
        let mut id = Identity::default()
            .with("trax", env!("CARGO_PKG_VERSION"))
            .with("width", width)
            .with("height", height)
            .with("seed", seed)
            .with("pass-samples", pass_samples);
        id.fields.extend(rest.fields);
        id
    }

    /// The first sample in the sums and the sample after the last: the range `A..B`.
    pub fn sample_range(&self) -> (u64, u64) {
        let start = self.first_pass as u64 * self.pass_samples as u64;
        (start, start + self.samples as u64)
    }

    /// Adds a finished pass: its framebuffer holds the mean of `samples` samples a pixel.
    #[cfg(test)]
    pub fn add_pass(&mut self, framebuffer: &[Vec3], samples: u32) {
        let all = vec![true; self.partial_blocks.len()];
        self.add_blocks(framebuffer, samples, &all);
    }

    /// Adds the blocks `done` marks of a pass of `samples` samples a pixel (the pass in
    /// progress, if there is one: then `samples` must be its). Once every block of the pass is
    /// in, the pass counts as finished.
    pub fn add_blocks(&mut self, framebuffer: &[Vec3], samples: u32, done: &[bool]) {
        let block = runner::BLOCK_PIXELS as usize;
        for (b, (&run, kept)) in done.iter().zip(self.partial_blocks.iter_mut()).enumerate() {
            if !run || *kept {
                continue;
            }
            let range = b * block..((b + 1) * block).min(self.sum.len());
            let sums = self.sum[range.clone()].iter_mut().zip(&mut self.sum_sq[range.clone()]);
            for ((s, q), c) in sums.zip(&framebuffer[range]) {
                for (k, m) in c.to_array().into_iter().enumerate() {
                    s[k] = add_fixed(s[k], to_fixed(m, samples, false));
                    q[k] = add_fixed(q[k], to_fixed(m, samples, true));
                }
            }
            *kept = true;
        }
        if self.partial_blocks.iter().all(|&d| d) {
            self.passes += 1;
            self.samples += samples;
            self.partial_samples = 0;
            self.partial_blocks.iter_mut().for_each(|d| *d = false);
        } else {
            // a pass stopped before any of its blocks finished leaves no pass in progress
            self.partial_samples = if self.has_partial() { samples } else { 0 };
        }
    }

    /// Whether a pass was stopped part way.
    pub fn has_partial(&self) -> bool {
        self.partial_blocks.iter().any(|&d| d)
    }

    /// Whether pixel `p` is in a block of the pass stopped part way.
    fn in_partial(&self, p: usize) -> bool {
        self.partial_blocks[p / runner::BLOCK_PIXELS as usize]
    }

    /// Samples of pixel `p` in the sum.
    fn samples_of(&self, p: usize) -> u32 {
        self.samples + if self.in_partial(p) { self.partial_samples } else { 0 }
    }

    /// The image so far: the mean of every finished sample, per pixel.
    pub fn mean(&self) -> Vec<Vec3> {
        (0..self.sum.len())
            .map(|p| {
                let n = self.samples_of(p).max(1) as f64;
                let [r, g, b] = self.sum[p].map(|s| (fixed_to_f64(s) / n) as f32);
                Vec3::new(r, g, b)
            })
            .collect()
    }

    /// The standard error of each pixel's mean, from the spread of its passes' means: with `K`
    /// passes of `n_k` samples, `N = Σ n_k` and mean `M`, the samples' variance is estimated as
    /// `σ² = (Σ n_k·m_k² − N·M²) / (K − 1)` (unbiased when each pass mean has variance `σ²/n_k`),
    /// and the error of `M` is `σ / √N`. Computed in `f64` from the exact sums, clamped at 0;
    /// `None` with fewer than two passes.
    pub fn standard_error(&self) -> Option<Vec<Vec3>> {
        if self.passes < 2 || self.has_partial() {
            return None;
        }
        let (k, n) = (self.passes as f64, self.samples as f64);
        let se = |s: i128, q: i128| {
            let (s, q) = (fixed_to_f64(s), fixed_to_f64(q));
            let spread = (q - s * s / n).max(0.0);
            (spread / (k - 1.0) / n).sqrt() as f32
        };
        Some(
            self.sum
                .iter()
                .zip(&self.sum_sq)
                .map(|(s, q)| Vec3::new(se(s[0], q[0]), se(s[1], q[1]), se(s[2], q[2])))
                .collect(),
        )
    }

    /// The most samples any pixel has.
    pub fn max_samples(&self) -> u32 {
        self.samples + if self.has_partial() { self.partial_samples } else { 0 }
    }

    /// Adds `other`'s passes to these: the caller has checked that both have the same identity,
    /// that neither holds a pass stopped part way, that their ranges meet, and that the samples
    /// stay below 2^32. Integer sums: the result does not depend on the order of the additions.
    pub fn absorb(&mut self, other: &Accumulation) {
        debug_assert_eq!(self.identity, other.identity);
        for (mine, theirs) in self.sum.iter_mut().zip(&other.sum).chain(self.sum_sq.iter_mut().zip(&other.sum_sq)) {
            for k in 0..3 {
                mine[k] = add_fixed(mine[k], theirs[k]);
            }
        }
        self.first_pass = self.first_pass.min(other.first_pass);
        self.passes += other.passes;
        self.samples += other.samples;
    }

    /// The file's bytes (see the module's doc).
    pub fn to_bytes(&self) -> Vec<u8> {
        let text = self.identity.text();
        let mut bytes = Vec::with_capacity(
            8 + 4 + text.len() + COUNTS_BYTES + self.partial_blocks.len() + PIXEL_BYTES * self.sum.len() + 8,
        );
        bytes.extend_from_slice(MAGIC);
        bytes.extend_from_slice(&(text.len() as u32).to_le_bytes());
        bytes.extend_from_slice(text.as_bytes());
        for v in [self.first_pass, self.passes, self.samples, self.partial_samples] {
            bytes.extend_from_slice(&v.to_le_bytes());
        }
        bytes.extend(self.partial_blocks.iter().map(|&d| d as u8));
        for (s, q) in self.sum.iter().zip(&self.sum_sq) {
            for k in 0..3 {
                bytes.extend_from_slice(&s[k].to_le_bytes());
                bytes.extend_from_slice(&q[k].to_le_bytes());
            }
        }
        let check = checksum(&bytes);
        bytes.extend_from_slice(&check.to_le_bytes());
        bytes
    }

    /// Writes the state to `path`, whole or not at all.
    pub fn save(&self, path: &Path) -> std::io::Result<()> {
        let bytes = self.to_bytes();
        output::write_atomically(path, |out| std::io::Write::write_all(out, &bytes))
    }

    /// Reads a state written by [`Accumulation::save`]; the error names the file and what is
    /// wrong with it (the field and its byte offset where there is one).
    pub fn load(path: &Path) -> Result<Accumulation, String> {
        let bytes = std::fs::read(path).map_err(|e| format!("cannot read {}: {e}", path.display()))?;
        Accumulation::from_bytes(&bytes).map_err(|e| format!("{}: {e}", path.display()))
    }

    /// Reads the bytes of a state ([`Accumulation::to_bytes`]).
    pub fn from_bytes(bytes: &[u8]) -> Result<Accumulation, String> {
        let what = "not a saved render (an accumulation file written by `trax render` with passes or `trax merge`)";
        if bytes.len() < 8 || &bytes[..7] != b"TRAXACC" {
            return Err(what.to_string());
        }
        if bytes[7] != b'0' + FORMAT {
            let format = bytes[7] as char;
            return Err(format!(
                "not a saved render this trax can read: it is in accumulation format {format:?}, written by \
                 another version of trax; this one (trax {}) reads format {FORMAT}",
                env!("CARGO_PKG_VERSION")
            ));
        }
        let truncated = |at: usize, field: &str| {
            format!("truncated or damaged: the file ends at byte {} before {field} (byte {at})", bytes.len())
        };
        let u32_at = |o: usize, field: &str| -> Result<u32, String> {
            let b = bytes.get(o..o + 4).ok_or_else(|| truncated(o, field))?;
            Ok(u32::from_le_bytes(b.try_into().expect("4 bytes")))
        };
        let text_len = u32_at(8, "the identity's length")? as usize;
        let text = bytes.get(12..12 + text_len).ok_or_else(|| truncated(12, "the end of the identity"))?;
        let text =
            std::str::from_utf8(text).map_err(|e| format!("damaged identity (bytes 12..{}): {e}", 12 + text_len))?;
        let identity =
            Identity::parse(text).map_err(|e| format!("damaged identity (bytes 12..{}): {e}", 12 + text_len))?;
        let damaged = |e: String| format!("damaged identity (bytes 12..{}): {e}", 12 + text_len);
        // the size the file must have, before anything of that size is allocated
        let dimension = |key: &str| identity.get(key).and_then(|v| v.parse::<u32>().ok());
        let (Some(width), Some(height)) = (dimension("width"), dimension("height")) else {
            return Err(damaged("no valid `width` and `height`".to_string()));
        };
        let pixels = width as u64 * height as u64;
        let expected = 12
            + text_len as u64
            + COUNTS_BYTES as u64
            + runner::blocks(width, height) as u64
            + PIXEL_BYTES as u64 * pixels
            + 8;
        if bytes.len() as u64 != expected {
            return Err(format!(
                "truncated or damaged: {} bytes, a {width}x{height} state needs {expected}",
                bytes.len()
            ));
        }
        let mut acc = Accumulation::new(identity, 0).map_err(damaged)?;
        if acc.identity.get("trax") != Some(env!("CARGO_PKG_VERSION")) {
            return Err(format!(
                "written by trax {}, this is trax {}: its samples may differ; render it again with this version",
                acc.identity.get("trax").unwrap_or("(unknown)"),
                env!("CARGO_PKG_VERSION")
            ));
        }
        let counts = 12 + text_len;
        let field = ["first pass", "passes", "samples", "samples of the pass in progress"];
        let mut v = [0u32; 4];
        for (k, f) in field.iter().enumerate() {
            v[k] = u32_at(counts + 4 * k, f)?;
        }
        [acc.first_pass, acc.passes, acc.samples, acc.partial_samples] = v;
        let blocks = counts + COUNTS_BYTES;
        let pixels_at = blocks + acc.partial_blocks.len();
        let expected = pixels_at + PIXEL_BYTES * acc.sum.len() + 8;
        let check = u64::from_le_bytes(bytes[expected - 8..].try_into().expect("8 bytes"));
        if check != checksum(&bytes[..expected - 8]) {
            return Err(format!(
                "damaged: the checksum (bytes {}..{expected}) does not match the contents",
                expected - 8
            ));
        }
        for (b, flag) in acc.partial_blocks.iter_mut().enumerate() {
            *flag = match bytes[blocks + b] {
                0 => false,
                1 => true,
                x => return Err(format!("damaged: block flag {b} (byte {}) is {x}, not 0 or 1", blocks + b)),
            };
        }
        if acc.has_partial() != (acc.partial_samples > 0) {
            return Err(format!("damaged: the pass in progress (byte {}) disagrees with its blocks", counts + 12));
        }
        let fits = |n: u64| n <= u32::MAX as u64;
        // every pass has 1 to pass-samples samples (the last of a render, and each pass of a
        // continuation that asked for more, may be short)
        if (acc.samples as u64) < acc.passes as u64
            || acc.samples as u64 > acc.passes as u64 * acc.pass_samples as u64
            || !fits(acc.first_pass as u64 + acc.passes as u64 + 1)
            || !fits(acc.sample_range().1 + acc.partial_samples as u64)
        {
            return Err(format!(
                "damaged: {} passes of {} samples from pass {} do not hold {} samples (bytes {counts}..{blocks})",
                acc.passes, acc.pass_samples, acc.first_pass, acc.samples
            ));
        }
        for p in 0..acc.sum.len() {
            for (k, channel) in ["R", "G", "B"].into_iter().enumerate() {
                for (j, name) in ["sum", "sum of squares"].into_iter().enumerate() {
                    let o = pixels_at + PIXEL_BYTES * p + 32 * k + 16 * j;
                    let v = i128::from_le_bytes(bytes[o..o + 16].try_into().expect("16 bytes"));
                    if !is_valid_fixed(v, acc.samples_of(p), j == 1) {
                        let (i, row) = (p as u32 % acc.width, p as u32 / acc.width);
                        return Err(format!(
                            "damaged: the {name} of pixel (i={i}, j={row}) channel {channel} (byte {o}) is out of range"
                        ));
                    }
                    if j == 0 { acc.sum[p][k] = v } else { acc.sum_sq[p][k] = v }
                }
            }
        }
        Ok(acc)
    }

    /// Whether this state can continue a render of `other`'s kind: `Err` names the first
    /// difference, with the flag that would fix it where there is one.
    pub fn matches(&self, other: &Accumulation) -> Result<(), String> {
        let Some((key, flags, saved, this)) = self.identity.difference(&other.identity) else {
            return Ok(());
        };
        Err(match key {
            "width" | "height" => format!(
                "the saved render is {}x{}, this one {}x{} (--width, --height)",
                self.width, self.height, other.width, other.height
            ),
            "seed" | "pass-samples" => format!("the saved render has {flags} {saved}, this one {this}"),
            "trax" => format!("the saved render was made by trax {saved}, this is trax {this}"),
            _ => format!(
                "the saved render is of another scene, kernel or setting ({flags}): {key} is {saved} there, {this} here"
            ),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn identity(width: u32, height: u32, seed: u64, pass: u32, extra: &str) -> Identity {
        Accumulation::identity_for(width, height, seed, pass, Identity::default().with("kernel", extra))
    }

    fn state(width: u32, height: u32, seed: u64, pass: u32) -> Accumulation {
        Accumulation::new(identity(width, height, seed, pass, "k"), 0).unwrap()
    }

    fn temp(name: &str) -> std::path::PathBuf {
        let dir = std::env::temp_dir().join(format!("trax-accum-{name}-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    #[test]
    fn a_state_survives_the_file() {
        let dir = temp("survives");
        let path = dir.join("a.accum");
        let mut a = state(3, 2, 9, 16);
        a.add_pass(&[Vec3::new(1.0, 2.0, 3.0); 6], 16);
        a.add_pass(&[Vec3::new(0.5, f32::INFINITY, -1.0); 6], 4);
        a.save(&path).unwrap();
        let b = Accumulation::load(&path).unwrap();
        assert_eq!(a, b);
        assert_eq!((b.passes, b.samples), (2, 20));
        assert_eq!(b.mean()[0], Vec3::new(18.0 / 20.0, f32::INFINITY, 44.0 / 20.0));
        // damaged files are refused with the reason
        let bytes = std::fs::read(&path).unwrap();
        std::fs::write(&path, &bytes[..100]).unwrap();
        assert!(Accumulation::load(&path).unwrap_err().contains("truncated"));
        let mut flipped = bytes.clone();
        let last = flipped.len() - 20;
        flipped[last] ^= 4;
        std::fs::write(&path, &flipped).unwrap();
        assert!(Accumulation::load(&path).unwrap_err().contains("checksum"));
        std::fs::write(&path, b"P6 not a state").unwrap();
        assert!(Accumulation::load(&path).unwrap_err().contains("not a saved render"));
        std::fs::write(&path, b"TRAXACC2 and an older layout").unwrap();
        let e = Accumulation::load(&path).unwrap_err();
        assert!(e.contains("format '2'") && e.contains("another version"), "{e}");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_sum_beyond_what_its_samples_can_give_is_refused() {
        let mut a = state(2, 2, 0, 4);
        a.add_pass(&[Vec3::splat(MAX_MEAN); 4], 4);
        // 4 samples of at most 2^30: the largest sum a file may hold
        assert_eq!(a.sum[3][2], 4i128 << 94);
        assert!(Accumulation::from_bytes(&a.to_bytes()).is_ok());
        a.sum[3][2] += 1;
        let e = Accumulation::from_bytes(&a.to_bytes()).unwrap_err();
        assert!(e.contains("the sum of pixel (i=1, j=1) channel B") && e.contains("out of range"), "{e}");
    }

    #[test]
    fn a_pass_stopped_part_way_keeps_its_finished_blocks() {
        // 10 x 20 pixels: blocks of 64 pixels, the last one of 8
        let mut a = state(10, 20, 1, 4);
        assert_eq!(a.partial_blocks.len(), 4);
        a.add_pass(&[Vec3::ONE; 200], 4);
        a.add_blocks(&[Vec3::splat(3.0); 200], 4, &[true, false, true, false]);
        assert_eq!((a.passes, a.samples, a.partial_samples), (1, 4, 4));
        assert!(a.has_partial());
        let m = a.mean();
        assert_eq!(m[0], Vec3::splat(2.0)); // block 0: both passes
        assert_eq!(m[64], Vec3::ONE); // block 1: the first pass only
        assert_eq!(m[199], Vec3::ONE);
        // the state survives the file, partial blocks and all
        let dir = temp("partial");
        a.save(&dir.join("p.accum")).unwrap();
        let mut b = Accumulation::load(&dir.join("p.accum")).unwrap();
        assert_eq!(a, b);
        std::fs::remove_dir_all(&dir).unwrap();
        // the rest of the pass: blocks already in are not added twice
        b.add_blocks(&[Vec3::splat(3.0); 200], 4, &[true, true, true, true]);
        assert_eq!((b.passes, b.samples, b.partial_samples), (2, 8, 0));
        assert!(!b.has_partial());
        assert!(b.mean().iter().all(|&c| c == Vec3::splat(2.0)));
    }

    /// Ctrl-C may land after a pass has started and before any of its blocks finished: the
    /// state then has no pass in progress, and its file reads back.
    #[test]
    fn a_pass_stopped_before_any_block_finished_leaves_no_pass_in_progress() {
        let mut a = state(10, 20, 1, 4);
        a.add_pass(&[Vec3::ONE; 200], 4);
        a.add_blocks(&[Vec3::splat(3.0); 200], 4, &[false; 4]);
        assert_eq!((a.passes, a.samples, a.partial_samples), (1, 4, 0));
        assert!(!a.has_partial());
        assert_eq!(Accumulation::from_bytes(&a.to_bytes()), Ok(a));
    }

    #[test]
    fn pass_seeds_differ_and_the_first_is_the_seed() {
        assert_eq!(pass_seed(7, 0), 7);
        let seeds: std::collections::BTreeSet<u64> = (0..1000).map(|k| pass_seed(7, k)).collect();
        assert_eq!(seeds.len(), 1000);
        assert_ne!(pass_seed(7, 1), pass_seed(8, 1));
    }

    #[test]
    fn a_mismatch_names_the_flag() {
        let a = state(4, 4, 1, 16);
        assert!(a.matches(&state(4, 4, 1, 16)).is_ok());
        assert!(a.matches(&state(4, 8, 1, 16)).unwrap_err().contains("--height"));
        assert!(a.matches(&state(4, 4, 2, 16)).unwrap_err().contains("--seed"));
        assert!(a.matches(&state(4, 4, 1, 8)).unwrap_err().contains("--pass-samples"));
        let other = Accumulation::new(identity(4, 4, 1, 16, "other"), 0).unwrap();
        let e = a.matches(&other).unwrap_err();
        assert!(e.contains("another scene") && e.contains("--step") && e.contains("k there, other here"), "{e}");
    }

    /// A deterministic stream of awkward f32s: every exponent, both signs, zero, subnormals.
    fn awkward(count: usize) -> Vec<f32> {
        let mut x: u64 = 0x1234_5678_9ABC_DEF0;
        (0..count)
            .map(|_| {
                x = x.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
                f32::from_bits((x >> 32) as u32)
            })
            .filter(|m| m.is_finite() && m.abs() <= MAX_MEAN)
            .collect()
    }

    #[test]
    fn fixed_point_is_exact_on_its_grid_and_rounds_to_nearest_below() {
        for m in awkward(20_000) {
            for n in [1u32, 3, 16, 1 << 20] {
                let exact = m as f64 * n as f64; // exact: 24 + 21 bits
                let got = fixed_to_f64(to_fixed(m, n, false));
                if m.abs() >= 2f32.powi(-41) {
                    assert_eq!(got, exact, "n·m for m = {m:e}, n = {n}");
                } else {
                    assert!((got - exact).abs() <= 2f64.powi(-65), "n·m for m = {m:e}, n = {n}: {got:e}");
                }
                if m.abs() <= MAX_SQUARED_MEAN {
                    let sq = m as f64 * m as f64 * n as f64; // m² exact, times n rounded once
                    let got = fixed_to_f64(to_fixed(m, n, true));
                    assert!((got - sq).abs() <= 2f64.powi(-65) + sq * 2f64.powi(-52), "n·m² for m = {m:e}: {got:e}");
                }
            }
        }
        // ties go to even: 3 · 2^-66 is 0.75 units of 2^-64, 2^-65 is half a unit
        assert_eq!(to_fixed(3.0 * 2f32.powi(-66), 1, false), 1);
        assert_eq!(to_fixed(2f32.powi(-65), 1, false), 0);
        assert_eq!(to_fixed(3.0 * 2f32.powi(-65), 1, false), 2);
        assert_eq!(to_fixed(-1.5, 2, false), -3i128 << 64);
    }

    #[test]
    fn non_finite_sums_follow_ieee_in_any_order() {
        let big = MAX_MEAN * 2.0;
        assert_eq!(to_fixed(big, 1, false), POS_INF);
        assert_eq!(to_fixed(-big, 1, false), NEG_INF);
        assert_eq!(to_fixed(-big, 1, true), POS_INF);
        assert_eq!(to_fixed(f32::NAN, 1, false), NAN);
        assert_eq!(to_fixed(MAX_MEAN, 1, false), 1i128 << 94);
        let values = [5i128, POS_INF, -7, NEG_INF, NAN, 0];
        for a in values {
            for b in values {
                assert_eq!(add_fixed(a, b), add_fixed(b, a));
                for c in values {
                    assert_eq!(add_fixed(add_fixed(a, b), c), add_fixed(a, add_fixed(b, c)), "{a} {b} {c}");
                }
            }
        }
        assert_eq!(add_fixed(POS_INF, NEG_INF), NAN);
        assert!(fixed_to_f64(NAN).is_nan());
    }

    #[test]
    fn one_pass_gives_back_its_framebuffer_bit_for_bit() {
        let values = awkward(4000);
        let fb: Vec<Vec3> = values.chunks_exact(3).map(|c| Vec3::new(c[0], c[1], c[2])).take(64 * 4).collect();
        let mut a = state(16, 16, 0, 12);
        a.add_pass(&fb, 12);
        for (p, (got, want)) in a.mean().iter().zip(&fb).enumerate() {
            for k in 0..3 {
                // exact wherever n·m is on the grid (|m| >= 2^-41)
                if want[k].abs() >= 2f32.powi(-41) {
                    assert_eq!(got[k].to_bits(), want[k].to_bits(), "pixel {p} channel {k}");
                }
            }
        }
    }

    #[test]
    fn passes_added_in_any_grouping_give_the_same_bits() {
        let values = awkward(30_000);
        let passes: Vec<Vec<Vec3>> =
            values.chunks_exact(3 * 64).take(8).map(|c| c.chunks_exact(3).map(Vec3::from_slice).collect()).collect();
        let mut whole = state(8, 8, 0, 2);
        for fb in &passes {
            whole.add_pass(fb, 2);
        }
        // ranges of 3, 1 and 4 passes, merged in another order
        let mut parts = Vec::new();
        for (first, count) in [(3u32, 1u32), (4, 4), (0, 3)] {
            let mut part = state(8, 8, 0, 2);
            part.first_pass = first;
            for fb in &passes[first as usize..(first + count) as usize] {
                part.add_pass(fb, 2);
            }
            parts.push(part);
        }
        let mut merged = parts[0].clone();
        merged.absorb(&parts[1]);
        merged.absorb(&parts[2]);
        assert_eq!(merged.sample_range(), (0, 16));
        assert_eq!(merged.to_bytes(), whole.to_bytes());
        let bits = |v: Vec<Vec3>| v.iter().flat_map(|c| c.to_array().map(f32::to_bits)).collect::<Vec<_>>();
        assert_eq!(bits(merged.mean()), bits(whole.mean()));
    }

    #[test]
    fn the_standard_error_is_that_of_the_pass_means() {
        // two pixels: passes of 4 samples with means 1, 2, 3 (σ² of a sample = 4 · var(m) = 4)
        let mut a = state(2, 1, 0, 4);
        assert!(a.standard_error().is_none());
        for m in [1.0f32, 2.0, 3.0] {
            a.add_pass(&[Vec3::splat(m), Vec3::splat(0.25)], 4);
        }
        let se = a.standard_error().unwrap();
        // σ² = (4·(1 + 4 + 9) − 12·4) / 2 = 4, error of the mean = √(4 / 12)
        assert!((se[0].x - (4.0f32 / 12.0).sqrt()).abs() < 1e-6, "{}", se[0]);
        assert_eq!(se[1], Vec3::ZERO);
    }
}
