//! A small deterministic generator (SplitMix64) for seeded inputs: the random states of
//! `ava bench`, the seeds of campaign cases, and the benchmarks' inputs. Not for cryptography;
//! the same seed gives the same numbers on every machine.

/// SplitMix64 (Steele, Lea and Flood): one 64-bit state, advanced by a Weyl increment and mixed.
#[derive(Clone, Debug)]
pub struct SplitMix(pub u64);

impl SplitMix {
    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1).
    pub fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Uniform in [−1, 1).
    pub fn symmetric(&mut self) -> f64 {
        2.0 * self.unit() - 1.0
    }

    /// `n` values uniform in [−half_width, half_width).
    pub fn vector(&mut self, n: usize, half_width: f64) -> Vec<f64> {
        (0..n).map(|_| self.symmetric() * half_width).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The first outputs of seed 0 are SplitMix64's published reference values.
    #[test]
    fn matches_the_reference_sequence() {
        let mut r = SplitMix(0);
        assert_eq!(r.next_u64(), 0xE220_A839_7B1D_CDAF);
        assert_eq!(r.next_u64(), 0x6E78_9E6A_A1B9_65F4);
        let mut a = SplitMix(7);
        let mut b = SplitMix(7);
        for _ in 0..10 {
            let x = a.unit();
            assert!((0.0..1.0).contains(&x));
            assert_eq!(x, b.unit());
        }
    }
}
