//! Step 04's checks: functions that take the implementation under test as a parameter and
//! panic, naming the function, the input, what was expected and what came, when it falls short
//! of what the lesson asks. The step's test files call them with the reference solution; the
//! catalogue (`catalogue/tests/step04.rs`) includes this module by path and calls them with
//! planted mistakes and with other correct implementations.
//!
//! They judge what a function computes, never how: a sampler is judged by the distribution of
//! its directions (and the properties the lesson asks of each one), whatever order it draws its
//! uniform numbers in; a pdf by its formula; an ambient-occlusion estimate by answers worked out
//! by hand.
//!
//! Statistics: every test is seeded, so a run gives the same verdict every time; the levels say
//! how often a *correct* implementation would fail over the choice of seeds. All the statistical
//! tests of this module together reject a correct implementation with probability [`ALPHA`]:
//! each runs at the Šidák level [`level`], for [`STATISTICAL_TESTS`] tests.

#![allow(dead_code)]

pub mod occlusion;
pub mod reference_image;
pub mod warps;

use std::path::PathBuf;

use trax_sim::rng::{TraxRng, Uniform};

/// The probability that a correct implementation fails any of this module's statistical tests.
pub const ALPHA: f64 = 0.01;

/// The statistical tests of this module, one level each: five chi-square tests of directions and
/// disc points (`warps`: the hemicube, the disc, the projection, the cosine sampler, the tilted
/// frame), and in `occlusion` the uniform sampler's mean and variance on the open floor, both
/// samplers' means next to the wall, the cosine sampler's lower variance there, the three
/// channels of the Cornell box's two images, and its lower noise there; and the two kernels
/// against the reference image (`reference_image`).
pub const STATISTICAL_TESTS: usize = 16;

/// The level of each statistical test: Šidák's correction of [`ALPHA`] for
/// [`STATISTICAL_TESTS`] tests (about 6.3e-4).
pub fn level() -> f64 {
    trax_testkit::sidak(ALPHA, STATISTICAL_TESTS)
}

/// The seed of every stream of the warp checks; each check has its own stream indices.
pub const SEED: u64 = 0x5EED_0004;

/// Most uniform numbers one sample may draw before the check gives up on it: a rejection
/// sampler accepts at least half of its tries, so a correct one never comes near.
pub const MAX_DRAWS: u64 = 10_000;

/// The uniform numbers a sampler under test draws: a seeded stream, or in *coarse* mode the same
/// stream rounded down to multiples of 1/4, which offers the special points of a sampler's
/// domain (the half cube's centre, the disc's rim) in a few tries whatever order the sampler
/// draws its numbers in. It counts the numbers a sample draws and panics past [`MAX_DRAWS`],
/// so a sampler that never accepts fails with a message instead of hanging.
pub struct Source {
    rng: TraxRng,
    coarse: bool,
    drawn: u64,
    function: String,
}

impl Source {
    /// Stream `stream` of [`SEED`], for samples of `function`.
    pub fn new(stream: u64, function: &str) -> Source {
        Source { rng: TraxRng::for_pixel(SEED, stream), coarse: false, drawn: 0, function: function.into() }
    }

    /// As [`Source::new`], every number rounded down to a multiple of 1/4: 0, 0.25, 0.5, 0.75.
    pub fn coarse(stream: u64, function: &str) -> Source {
        Source { coarse: true, ..Source::new(stream, function) }
    }

    /// Starts counting the numbers of the next sample.
    pub fn next_sample(&mut self) {
        self.drawn = 0;
    }
}

impl Uniform for Source {
    fn uniform(&mut self) -> f32 {
        self.drawn += 1;
        assert!(
            self.drawn <= MAX_DRAWS,
            "{}: drew {MAX_DRAWS} uniform numbers for one sample without returning{}: does it ever accept a point?",
            self.function,
            if self.coarse { " (offered multiples of 1/4)" } else { "" }
        );
        let u = self.rng.next_f32();
        if self.coarse { (u * 4.0).floor() / 4.0 } else { u }
    }
}

/// A path under the workspace root (found from the crate running the check upwards: a step and
/// the catalogue sit at different depths).
pub fn workspace_file(relative: &str) -> PathBuf {
    let mut dir = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    loop {
        let candidate = dir.join(relative);
        if candidate.exists() {
            return candidate;
        }
        assert!(dir.pop(), "{relative} not found above {}", env!("CARGO_MANIFEST_DIR"));
    }
}
