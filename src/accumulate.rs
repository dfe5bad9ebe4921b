//! Long renders in passes: the running sum of every finished pass, and the file it is saved in
//! so that a later `trax render --resume` continues where the last one stopped.
//!
//! A render of `N` samples a pixel runs passes of `--pass-samples` samples each (the last one
//! may be shorter). Pass `k` draws its random numbers from its own seed ([`pass_seed`]), so a
//! render that stops after some passes and is resumed gives the same bytes as one that never
//! stopped. After every pass the linear sum of all samples so far, per pixel, and the number of
//! samples are written to `PREFIX.accum` (through a temporary file: a crash never leaves half a
//! state behind). A pass stopped part way (Ctrl-C) keeps the blocks of pixels it finished:
//! their samples are in the sum, and `--resume` shades the other blocks of that pass before
//! going on, so no finished sample is lost.
//!
//! The file records what it belongs to: the image size, the seed, the pass size, and a
//! fingerprint of the memory image the scene loaded into (every word but the framebuffer, the
//! sample count and the heap, which passes change or size: [`fingerprint`]) together with the
//! kernel and its options. `--resume` refuses a file that
//! belongs to anything else, naming what differs.

use std::path::Path;

use glam::{DVec3, Vec3};
use trax_sim::layout::header;
use trax_sim::machine::Machine;
use trax_sim::output;
use trax_sim::runner;

const MAGIC: &[u8; 8] = b"TRAXACC2";
/// Magic, then width, height (u32), seed (u64), pass size, passes, samples (u32), fingerprint
/// (u64), the samples of the pass in progress (u32), all little-endian; then a byte a block
/// of pixels (1: that block's part of the pass in progress is in the sum); then 3 f64 a pixel,
/// bottom row first.
const HEADER_BYTES: usize = 8 + 4 + 4 + 8 + 4 + 4 + 4 + 8 + 4;

/// The sum of the finished passes of a render.
#[derive(Clone, Debug, PartialEq)]
pub struct Accumulation {
    pub width: u32,
    pub height: u32,
    pub seed: u64,
    pub pass_samples: u32,
    /// Passes finished.
    pub passes: u32,
    /// Samples a pixel finished.
    pub samples: u32,
    pub fingerprint: u64,
    /// Samples a pixel of the pass stopped part way (0 if none), and which blocks of pixels
    /// ([`trax_sim::runner::blocks`]) it finished.
    pub partial_samples: u32,
    pub partial_blocks: Vec<bool>,
    /// Per pixel, the sum of its samples (the framebuffer of a pass times the pass's samples).
    pub sum: Vec<DVec3>,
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

/// FNV-1a over the machine's memory and `extra` (the kernel and its options), leaving out
/// what passes change or size: the framebuffer, the sample count (word 17), and the kernel's
/// heap with the memory size (word 15), which follow the samples of the largest pass a run
/// takes, so that a continuation with fewer samples left lays out a smaller heap.
pub fn fingerprint(machine: &Machine, extra: &str) -> u64 {
    const PRIME: u64 = 0x100_0000_01B3;
    let mut h: u64 = 0xCBF2_9CE4_8422_2325;
    let mut eat = |bytes: &[u8]| {
        for &b in bytes {
            h = (h ^ b as u64).wrapping_mul(PRIME);
        }
    };
    eat(extra.as_bytes());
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
        eat(&word.to_le_bytes());
    }
    h
}

impl Accumulation {
    pub fn new(width: u32, height: u32, seed: u64, pass_samples: u32, fingerprint: u64) -> Self {
        Accumulation {
            width,
            height,
            seed,
            pass_samples,
            passes: 0,
            samples: 0,
            fingerprint,
            partial_samples: 0,
            partial_blocks: vec![false; runner::blocks(width, height)],
            sum: vec![DVec3::ZERO; width as usize * height as usize],
        }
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
            for (s, c) in self.sum[range.clone()].iter_mut().zip(&framebuffer[range]) {
                *s += c.as_dvec3() * samples as f64;
            }
            *kept = true;
        }
        if self.partial_blocks.iter().all(|&d| d) {
            self.passes += 1;
            self.samples += samples;
            self.partial_samples = 0;
            self.partial_blocks.iter_mut().for_each(|d| *d = false);
        } else {
            self.partial_samples = samples;
        }
    }

    /// Whether a pass was stopped part way.
    pub fn has_partial(&self) -> bool {
        self.partial_blocks.iter().any(|&d| d)
    }

    /// Samples of pixel `p` in the sum.
    fn samples_of(&self, p: usize) -> u32 {
        let partial = self.partial_blocks[p / runner::BLOCK_PIXELS as usize];
        self.samples + if partial { self.partial_samples } else { 0 }
    }

    /// The image so far: the mean of every finished sample, per pixel.
    pub fn mean(&self) -> Vec<Vec3> {
        (0..self.sum.len()).map(|p| (self.sum[p] / self.samples_of(p).max(1) as f64).as_vec3()).collect()
    }

    /// The most samples any pixel has.
    pub fn max_samples(&self) -> u32 {
        self.samples + if self.has_partial() { self.partial_samples } else { 0 }
    }

    /// Writes the state to `path`, whole or not at all.
    pub fn save(&self, path: &Path) -> std::io::Result<()> {
        let mut bytes = Vec::with_capacity(HEADER_BYTES + 24 * self.sum.len());
        bytes.extend_from_slice(MAGIC);
        bytes.extend_from_slice(&self.width.to_le_bytes());
        bytes.extend_from_slice(&self.height.to_le_bytes());
        bytes.extend_from_slice(&self.seed.to_le_bytes());
        bytes.extend_from_slice(&self.pass_samples.to_le_bytes());
        bytes.extend_from_slice(&self.passes.to_le_bytes());
        bytes.extend_from_slice(&self.samples.to_le_bytes());
        bytes.extend_from_slice(&self.fingerprint.to_le_bytes());
        bytes.extend_from_slice(&self.partial_samples.to_le_bytes());
        bytes.extend(self.partial_blocks.iter().map(|&d| d as u8));
        for s in &self.sum {
            for v in s.to_array() {
                bytes.extend_from_slice(&v.to_le_bytes());
            }
        }
        output::write_atomically(path, |out| std::io::Write::write_all(out, &bytes))
    }

    /// Reads a state written by [`Accumulation::save`]; the error names the file and what is
    /// wrong with it.
    pub fn load(path: &Path) -> Result<Accumulation, String> {
        let bytes = std::fs::read(path).map_err(|e| format!("cannot read {}: {e}", path.display()))?;
        let bad = |what: &str| format!("{}: {what}", path.display());
        if bytes.len() < HEADER_BYTES || &bytes[..8] != MAGIC {
            return Err(bad("not a saved render (written by `trax render` with passes)"));
        }
        let u32_at = |o: usize| u32::from_le_bytes(bytes[o..o + 4].try_into().expect("4 bytes"));
        let u64_at = |o: usize| u64::from_le_bytes(bytes[o..o + 8].try_into().expect("8 bytes"));
        let (width, height) = (u32_at(8), u32_at(12));
        let pixels = width as usize * height as usize;
        let blocks = runner::blocks(width, height);
        let expected = HEADER_BYTES + blocks + 24 * pixels;
        if bytes.len() != expected {
            return Err(bad(&format!(
                "truncated or damaged: {} bytes, a {width}x{height} render needs {expected}",
                bytes.len()
            )));
        }
        let partial_blocks: Vec<bool> = bytes[HEADER_BYTES..HEADER_BYTES + blocks].iter().map(|&b| b != 0).collect();
        let mut sum = Vec::with_capacity(pixels);
        for p in 0..pixels {
            let o = HEADER_BYTES + blocks + 24 * p;
            let v = |k: usize| f64::from_le_bytes(bytes[o + 8 * k..o + 8 * k + 8].try_into().expect("8 bytes"));
            sum.push(DVec3::new(v(0), v(1), v(2)));
        }
        Ok(Accumulation {
            width,
            height,
            seed: u64_at(16),
            pass_samples: u32_at(24),
            passes: u32_at(28),
            samples: u32_at(32),
            fingerprint: u64_at(36),
            partial_samples: u32_at(44),
            partial_blocks,
            sum,
        })
    }

    /// Whether this state can continue a render of `other`'s kind: `Err` names the first
    /// difference, with the flag that would fix it where there is one.
    pub fn matches(&self, other: &Accumulation) -> Result<(), String> {
        if (self.width, self.height) != (other.width, other.height) {
            return Err(format!(
                "the saved render is {}x{}, this one {}x{} (--width, --height)",
                self.width, self.height, other.width, other.height
            ));
        }
        if self.seed != other.seed {
            return Err(format!("the saved render has --seed {}, this one {}", self.seed, other.seed));
        }
        if self.pass_samples != other.pass_samples {
            return Err(format!(
                "the saved render has --pass-samples {}, this one {}",
                self.pass_samples, other.pass_samples
            ));
        }
        if self.fingerprint != other.fingerprint {
            return Err(
                "the saved render is of another scene, kernel or setting (--model, --step, --ray-depth, ...)".into()
            );
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_state_survives_the_file() {
        let dir = std::env::temp_dir().join(format!("trax-accum-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("a.accum");
        let mut a = Accumulation::new(3, 2, 9, 16, 0xABCD);
        a.add_pass(&[Vec3::new(1.0, 2.0, 3.0); 6], 16);
        a.add_pass(&[Vec3::new(0.5, f32::INFINITY, -1.0); 6], 4);
        a.save(&path).unwrap();
        let b = Accumulation::load(&path).unwrap();
        assert_eq!(a, b);
        assert_eq!((b.passes, b.samples), (2, 20));
        assert_eq!(b.mean()[0], Vec3::new(18.0 / 20.0, f32::INFINITY, 44.0 / 20.0));
        // damaged files are refused with the reason
        std::fs::write(&path, &std::fs::read(&path).unwrap()[..100]).unwrap();
        assert!(Accumulation::load(&path).unwrap_err().contains("truncated"));
        std::fs::write(&path, b"P6 not a state").unwrap();
        assert!(Accumulation::load(&path).unwrap_err().contains("not a saved render"));
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_pass_stopped_part_way_keeps_its_finished_blocks() {
        // 10 x 20 pixels: blocks of 64 pixels, the last one of 8
        let mut a = Accumulation::new(10, 20, 1, 4, 0);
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
        let dir = std::env::temp_dir().join(format!("trax-accum-partial-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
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

    #[test]
    fn pass_seeds_differ_and_the_first_is_the_seed() {
        assert_eq!(pass_seed(7, 0), 7);
        let seeds: std::collections::BTreeSet<u64> = (0..1000).map(|k| pass_seed(7, k)).collect();
        assert_eq!(seeds.len(), 1000);
        assert_ne!(pass_seed(7, 1), pass_seed(8, 1));
    }

    #[test]
    fn a_mismatch_names_the_flag() {
        let a = Accumulation::new(4, 4, 1, 16, 5);
        assert!(a.matches(&Accumulation::new(4, 4, 1, 16, 5)).is_ok());
        assert!(a.matches(&Accumulation::new(4, 8, 1, 16, 5)).unwrap_err().contains("--height"));
        assert!(a.matches(&Accumulation::new(4, 4, 2, 16, 5)).unwrap_err().contains("--seed"));
        assert!(a.matches(&Accumulation::new(4, 4, 1, 8, 5)).unwrap_err().contains("--pass-samples"));
        assert!(a.matches(&Accumulation::new(4, 4, 1, 16, 6)).unwrap_err().contains("another scene"));
    }
}
