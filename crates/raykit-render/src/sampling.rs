//! Deterministic random numbers: each pixel seeds its own generator from
//! its position, so an image does not depend on how rows are shared among
//! threads.

/// SplitMix64: tiny, fast and good enough for jitter.
#[derive(Clone, Debug)]
pub struct Rng(u64);

impl Rng {
    pub fn for_pixel(x: u32, y: u32, salt: u64) -> Rng {
        let seed = (u64::from(x) << 32 | u64::from(y)) ^ salt.wrapping_mul(0x9E37_79B9_7F4A_7C15);
        let mut rng = Rng(seed);
        rng.next_u64();
        rng
    }

    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1).
    pub fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_are_in_range_and_reproducible() {
        let mut a = Rng::for_pixel(3, 4, 0);
        let mut b = Rng::for_pixel(3, 4, 0);
        for _ in 0..1000 {
            let x = a.uniform();
            assert!((0.0..1.0).contains(&x));
            assert_eq!(x, b.uniform());
        }
        assert_ne!(
            Rng::for_pixel(4, 3, 0).uniform(),
            Rng::for_pixel(3, 4, 0).uniform()
        );
    }
}
