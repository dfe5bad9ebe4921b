//! The random stream behind `trax_rand`.
//!
//! simtrax computes `trax_rand()` from one global, never-seeded `drand48` stream shared by all
//! threads, so which thread gets which number depends on scheduling. Here every pixel owns its
//! own PCG32 stream (O'Neill's `pcg32`, XSH-RR output), keyed by `(seed, pixel)`: the numbers a
//! pixel draws depend on nothing else, so an image is identical at any thread count.

/// A source of uniform numbers in [0, 1): what sampling routines that loop (rejection
/// sampling) take, so they run on `trax_rand` in a kernel and on a plain generator in tests.
pub trait Uniform {
    fn uniform(&mut self) -> f32;
}

impl Uniform for TraxRng {
    fn uniform(&mut self) -> f32 {
        self.next_f32()
    }
}

/// A PCG32 generator: 64-bit LCG state, 32-bit permuted output.
#[derive(Clone, Debug)]
pub struct TraxRng {
    state: u64,
    inc: u64,
}

const MULTIPLIER: u64 = 6364136223846793005;

/// SplitMix64 finaliser: spreads nearby keys over the whole 64-bit range.
fn mix64(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E3779B97F4A7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58476D1CE4E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D049BB133111EB);
    z ^ (z >> 31)
}

impl TraxRng {
    /// The stream of pixel `pixel` (`i * width + j`) under `seed`.
    pub fn for_pixel(seed: u64, pixel: u64) -> Self {
        let key = mix64(seed ^ mix64(pixel));
        let mut rng = TraxRng { state: 0, inc: (mix64(key ^ 0xDA3E39CB94B95BDB) << 1) | 1 };
        rng.next_u32();
        rng.state = rng.state.wrapping_add(key);
        rng.next_u32();
        rng
    }

    /// The stream of pixel `pixel` in pass `pass` of a multi-pass kernel; pass 0 is
    /// [`TraxRng::for_pixel`].
    pub fn for_pixel_pass(seed: u64, pixel: u64, pass: u64) -> Self {
        if pass == 0 { Self::for_pixel(seed, pixel) } else { Self::for_pixel(mix64(seed ^ mix64(!pass)), pixel) }
    }

    #[inline]
    pub fn next_u32(&mut self) -> u32 {
        let old = self.state;
        self.state = old.wrapping_mul(MULTIPLIER).wrapping_add(self.inc);
        let xorshifted = (((old >> 18) ^ old) >> 27) as u32;
        let rot = (old >> 59) as u32;
        xorshifted.rotate_right(rot)
    }

    /// Uniform in [0, 1): the top 24 bits, so every value is an exact float and 1.0 never occurs.
    #[inline]
    pub fn next_f32(&mut self) -> f32 {
        (self.next_u32() >> 8) as f32 * (1.0 / 16_777_216.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn same_key_same_stream_and_keys_differ() {
        let a: Vec<u32> = {
            let mut r = TraxRng::for_pixel(7, 12);
            (0..8).map(|_| r.next_u32()).collect()
        };
        let b: Vec<u32> = {
            let mut r = TraxRng::for_pixel(7, 12);
            (0..8).map(|_| r.next_u32()).collect()
        };
        assert_eq!(a, b);
        for (seed, pixel) in [(7, 13), (8, 12), (0, 0)] {
            let mut r = TraxRng::for_pixel(seed, pixel);
            let c: Vec<u32> = (0..8).map(|_| r.next_u32()).collect();
            assert_ne!(a, c, "stream ({seed}, {pixel}) equals (7, 12)");
        }
    }

    #[test]
    fn floats_lie_in_unit_interval_with_mean_one_half() {
        // 10^6 draws; the mean of U(0,1) has standard deviation 1/sqrt(12e6) = 2.9e-4,
        // so |mean - 0.5| < 2e-3 fails with probability far below 1e-9.
        let mut r = TraxRng::for_pixel(1, 2);
        let n = 1_000_000;
        let mut sum = 0.0f64;
        for _ in 0..n {
            let x = r.next_f32();
            assert!((0.0..1.0).contains(&x));
            sum += x as f64;
        }
        assert!((sum / n as f64 - 0.5).abs() < 2e-3);
    }
}
