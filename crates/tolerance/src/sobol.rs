//! Scrambled Sobol points: Joe and Kuo's direction numbers (`new-joe-kuo-6.21201`, the
//! table SciPy's `qmc.Sobol` uses), linear matrix scrambling and a random digital shift
//! (Matoušek 1998; what SciPy does with `scramble=True`), seeded.
//!
//! Point `i` is computed from `i` alone (the natural order: the XOR of the direction
//! numbers of the set bits of `i`), so a study split into chunks, threads or Dask tasks
//! draws the same points, bit for bit, as one run. The first `2^m` points of the
//! sequence form a (t, m, s)-net: studies round their sample count to a power of two.

use rand::{Rng, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;

/// Bits of each coordinate (a coordinate is a multiple of `2^-BITS`).
const BITS: usize = 52;

/// Most dimensions: the first 32 of Joe and Kuo's table (dimension 1 is the van der
/// Corput sequence).
pub const MAX_DIMENSIONS: usize = 32;

/// Joe and Kuo (2008) `new-joe-kuo-6.21201`, dimensions 2 to 32: `(s, a, m_1..m_s)`, the
/// degree of the primitive polynomial, its inner coefficients and the initial direction
/// numbers. (S. Joe and F. Y. Kuo, "Constructing Sobol sequences with better
/// two-dimensional projections", SIAM J. Sci. Comput. 30, 2635–2654, 2008; the table is
/// published under a BSD-style licence at web.maths.unsw.edu.au/~fkuo/sobol.)
const JOE_KUO: [(u32, u32, &[u64]); MAX_DIMENSIONS - 1] = [
    (1, 0, &[1]),
    (2, 1, &[1, 3]),
    (3, 1, &[1, 3, 1]),
    (3, 2, &[1, 1, 1]),
    (4, 1, &[1, 1, 3, 3]),
    (4, 4, &[1, 3, 5, 13]),
    (5, 2, &[1, 1, 5, 5, 17]),
    (5, 4, &[1, 1, 5, 5, 5]),
    (5, 7, &[1, 1, 7, 11, 19]),
    (5, 11, &[1, 1, 5, 1, 1]),
    (5, 13, &[1, 1, 1, 3, 11]),
    (5, 14, &[1, 3, 5, 5, 31]),
    (6, 1, &[1, 3, 3, 9, 7, 49]),
    (6, 13, &[1, 1, 1, 15, 21, 21]),
    (6, 16, &[1, 3, 1, 13, 27, 49]),
    (6, 19, &[1, 1, 1, 15, 7, 5]),
    (6, 22, &[1, 3, 1, 15, 13, 25]),
    (6, 25, &[1, 1, 5, 5, 19, 61]),
    (7, 1, &[1, 3, 7, 11, 23, 15, 103]),
    (7, 4, &[1, 3, 7, 13, 13, 15, 69]),
    (7, 7, &[1, 1, 3, 13, 7, 35, 63]),
    (7, 8, &[1, 3, 5, 9, 1, 25, 53]),
    (7, 14, &[1, 3, 1, 13, 9, 35, 107]),
    (7, 19, &[1, 3, 1, 5, 27, 61, 31]),
    (7, 21, &[1, 1, 5, 11, 19, 41, 61]),
    (7, 28, &[1, 3, 5, 3, 3, 13, 69]),
    (7, 31, &[1, 1, 7, 13, 1, 19, 1]),
    (7, 32, &[1, 3, 7, 5, 13, 49, 47]),
    (7, 37, &[1, 1, 5, 11, 21, 17, 19]),
    (7, 41, &[1, 1, 1, 1, 5, 29, 89]),
    (7, 42, &[1, 3, 3, 15, 15, 41, 95]),
];

/// Direction numbers `v[d][k]` as `BITS`-bit fractions (bit `BITS - 1` is 1/2).
fn directions(dimensions: usize) -> Vec<[u64; BITS]> {
    (0..dimensions)
        .map(|d| {
            let mut v = [0u64; BITS];
            if d == 0 {
                for (k, vk) in v.iter_mut().enumerate() {
                    *vk = 1u64 << (BITS - 1 - k);
                }
                return v;
            }
            let (s, a, m) = JOE_KUO[d - 1];
            let s = s as usize;
            for k in 0..s.min(BITS) {
                v[k] = m[k] << (BITS - 1 - k);
            }
            for k in s..BITS {
                let mut x = v[k - s] ^ (v[k - s] >> s);
                for i in 1..s {
                    if (a >> (s - 1 - i)) & 1 == 1 {
                        x ^= v[k - i];
                    }
                }
                v[k] = x;
            }
            v
        })
        .collect()
}

/// A scrambled Sobol point set in `dimensions` dimensions.
#[derive(Debug, Clone)]
pub struct Sobol {
    v: Vec<[u64; BITS]>,
    shift: Vec<u64>,
}

impl Sobol {
    /// The unscrambled sequence (point 0 is the origin): for tests against the published
    /// sequence.
    pub fn plain(dimensions: usize) -> Self {
        let d = dimensions.clamp(1, MAX_DIMENSIONS);
        Self {
            v: directions(d),
            shift: vec![0; d],
        }
    }

    /// The sequence scrambled by `seed`: each dimension's generator matrix multiplied by
    /// a random lower-triangular binary matrix with unit diagonal, then a random digital
    /// shift (xoshiro256++ seeded with `seed`; the same seed gives the same points on
    /// every machine).
    pub fn scrambled(dimensions: usize, seed: u64) -> Self {
        let mut s = Self::plain(dimensions);
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
        let mask = (1u64 << BITS) - 1;
        for vd in &mut s.v {
            // Lower-triangular L with unit diagonal: row r (bit BITS-1-r, from the most
            // significant) gets random bits below the diagonal.
            let rows: Vec<u64> = (0..BITS)
                .map(|r| {
                    let below = if r == 0 {
                        0
                    } else {
                        rng.random::<u64>() >> (64 - r) << (BITS - r)
                    };
                    (below | (1u64 << (BITS - 1 - r))) & mask
                })
                .collect();
            for vk in vd.iter_mut() {
                // (L v)_r = parity(row_r & v) for output bit r.
                let mut out = 0u64;
                for (r, row) in rows.iter().enumerate() {
                    if (row & *vk).count_ones() % 2 == 1 {
                        out |= 1u64 << (BITS - 1 - r);
                    }
                }
                *vk = out;
            }
        }
        for sh in &mut s.shift {
            *sh = rng.random::<u64>() >> (64 - BITS);
        }
        s
    }

    /// Dimensions.
    pub fn dimensions(&self) -> usize {
        self.v.len()
    }

    /// Point `index` in `[0, 1)^d`; with scrambling, in `(0, 1)^d` almost surely (a
    /// coordinate is 0 only when its shift and digits cancel, probability `2^-52`).
    pub fn point(&self, index: u64) -> Vec<f64> {
        let scale = 1.0 / (1u64 << BITS) as f64;
        self.v
            .iter()
            .zip(&self.shift)
            .map(|(vd, &sh)| {
                let mut x = sh;
                let mut i = index;
                let mut k = 0;
                while i != 0 && k < BITS {
                    if i & 1 == 1 {
                        x ^= vd[k];
                    }
                    i >>= 1;
                    k += 1;
                }
                x as f64 * scale
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The first points of the unscrambled sequence are SciPy's `Sobol(d=3,
    /// scramble=False)` ones, in natural (not Gray-code) order: 0, 1/2, then (3/4, 1/4,
    /// 1/4) and (1/4, 3/4, 3/4) in swapped places.
    #[test]
    fn plain_points_are_the_published_ones() {
        let s = Sobol::plain(3);
        assert_eq!(s.point(0), vec![0.0, 0.0, 0.0]);
        assert_eq!(s.point(1), vec![0.5, 0.5, 0.5]);
        assert_eq!(s.point(2), vec![0.25, 0.75, 0.75]);
        assert_eq!(s.point(3), vec![0.75, 0.25, 0.25]);
    }

    /// Every one-dimensional projection of the first 2^m points hits each of the 2^m
    /// intervals of width 2^-m exactly once (the net property), scrambled or not, in all
    /// 32 dimensions.
    #[test]
    fn first_power_of_two_points_stratify_every_dimension() {
        for s in [Sobol::plain(32), Sobol::scrambled(32, 7)] {
            let n = 256u64;
            for d in 0..32 {
                let mut seen = vec![false; n as usize];
                for i in 0..n {
                    let x = s.point(i)[d];
                    assert!((0.0..1.0).contains(&x));
                    let cell = (x * n as f64) as usize;
                    assert!(!seen[cell], "dimension {d}: two points in cell {cell}");
                    seen[cell] = true;
                }
            }
        }
    }

    /// Two-dimensional projections of 1024 points stratify into 32 x 32 squares with at
    /// most a few points each (a (t, m, 2)-net with small t), and a different seed gives
    /// different points; the same seed the same ones.
    #[test]
    fn scrambling_is_seeded_and_keeps_the_net() {
        let a = Sobol::scrambled(8, 1);
        let b = Sobol::scrambled(8, 2);
        assert_eq!(a.point(5), Sobol::scrambled(8, 1).point(5));
        assert_ne!(a.point(5), b.point(5));
        let mut counts = vec![0u32; 32 * 32];
        for i in 0..1024 {
            let p = a.point(i);
            counts[(p[2] * 32.0) as usize * 32 + (p[5] * 32.0) as usize] += 1;
        }
        assert!(counts.iter().all(|&c| c <= 4), "{counts:?}");
        // The mean of each coordinate over the net is 1/2 to within the net's resolution.
        for d in 0..8 {
            let m: f64 = (0..1024).map(|i| a.point(i)[d]).sum::<f64>() / 1024.0;
            assert!((m - 0.5).abs() < 1.0 / 1024.0, "dimension {d}: mean {m}");
        }
    }
}
