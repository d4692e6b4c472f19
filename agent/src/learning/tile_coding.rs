//! Single-variable tile coding (the keepaway learners' scheme, spec §2.5 and §7.10): every
//! state variable has its own group of `T` tilings; tiling `j` of a variable with width `w`
//! has tile boundaries at `w·(k + j/T)`, so the tilings are offset by `j/T` of a width. The
//! tile `(variable, tiling, k)` is hashed into a table of `2^bits` slots shared by all
//! variables; [`crate::learning::sarsa`] keeps one weight per slot and action.
//!
//! The hash is deterministic (no RNG): slot = top `bits` bits of
//! `base(v, j) + k · 0x9E3779B97F4A7C15` (wrapping), with `base(v, j)` the SplitMix64 output
//! for `v·T + j`. Fibonacci hashing spreads the consecutive `k` of one tiling; the random
//! per-tiling base keeps tilings apart. Nothing needs a division or a multiplication per
//! tiling: with `q = ⌊x·T/w⌋ = T·m + r`, tiling `j` holds tile `k = m` if `j ≤ r`, else
//! `m − 1`, so each variable has two candidate `k · FIB` and the inner loop is a select, an
//! add and a shift (it vectorises).

use aarl_protocol::seed::{GOLDEN as FIB, splitmix64 as splitmix};

/// Maps a state vector to its active tiles: `vars · tilings` slots, variable-major.
#[derive(Debug, Clone, PartialEq)]
pub struct TileCoder {
    tilings: usize,
    bits: u32,
    /// `tilings / width` per variable.
    scale: Vec<f64>,
    /// `base(v, j)` at `v * tilings + j`.
    base: Vec<u64>,
}

impl TileCoder {
    /// `widths[v]` is the tile width of variable `v` (> 0; checked by the learner config);
    /// the table has `2^bits` slots (`1 ≤ bits ≤ 32`).
    pub fn new(widths: &[f64], tilings: usize, bits: u32) -> TileCoder {
        let scale = widths.iter().map(|w| tilings as f64 / w).collect();
        let base = (0..widths.len() * tilings)
            .map(|i| splitmix(i as u64))
            .collect();
        TileCoder {
            tilings,
            bits,
            scale,
            base,
        }
    }

    pub fn vars(&self) -> usize {
        self.scale.len()
    }

    pub fn tilings(&self) -> usize {
        self.tilings
    }

    /// Active tiles per state: one per variable and tiling.
    pub fn active(&self) -> usize {
        self.base.len()
    }

    /// Number of table slots, `2^bits`.
    pub fn slots(&self) -> usize {
        1 << self.bits
    }

    /// The tile of tiling `j` (of `tilings`) containing `x`, before hashing: the `k` with
    /// `w·(k + j/T) ≤ x < w·(k + 1 + j/T)`. Non-finite `x` saturates (NaN reads as 0) rather
    /// than panicking.
    pub fn tile_coordinate(x: f64, width: f64, tilings: usize, j: usize) -> i64 {
        // Same rounding as `tiles` (x · (T / w)), so the two always agree.
        let q = (x * (tilings as f64 / width)).floor() as i64;
        let t = tilings as i64;
        let (m, r) = (q.div_euclid(t), q.rem_euclid(t));
        if j as i64 <= r { m } else { m - 1 }
    }

    /// The table slot of tile `k` of tiling `j` of variable `v`.
    pub fn slot(&self, v: usize, j: usize, k: i64) -> u32 {
        let h = self.base[v * self.tilings + j].wrapping_add((k as u64).wrapping_mul(FIB));
        (h >> (64 - self.bits)) as u32
    }

    /// For value `x` of a variable with `scale = T / w`: `(m · FIB, (m − 1) · FIB, r)`.
    fn split(&self, x: f64, scale: f64) -> (u64, u64, i64) {
        let t = self.tilings as i64;
        let q = (x * scale).floor() as i64;
        let (m, r) = (q.div_euclid(t), q.rem_euclid(t));
        let hm = (m as u64).wrapping_mul(FIB);
        (hm, hm.wrapping_sub(FIB), r)
    }

    /// Writes the active slots of `state` into `out[..self.active()]`, variable-major
    /// (`out[v * tilings + j]`). `state.len()` must equal [`TileCoder::vars`].
    pub fn tiles(&self, state: &[f64], out: &mut [u32]) {
        debug_assert_eq!(state.len(), self.vars());
        debug_assert_eq!(out.len(), self.active());
        let shift = 64 - self.bits;
        for ((&x, &scale), (bases, slots)) in state.iter().zip(&self.scale).zip(
            self.base
                .chunks_exact(self.tilings)
                .zip(out.chunks_exact_mut(self.tilings)),
        ) {
            let (hm, hm1, r) = self.split(x, scale);
            for (j, (base, slot)) in bases.iter().zip(slots.iter_mut()).enumerate() {
                let h = if j as i64 <= r { hm } else { hm1 };
                *slot = (base.wrapping_add(h) >> shift) as u32;
            }
        }
    }

    /// Calls `f` with every active slot of `state`, in the order of [`TileCoder::tiles`]
    /// (for reads that need no buffer).
    pub fn visit(&self, state: &[f64], mut f: impl FnMut(u32)) {
        debug_assert_eq!(state.len(), self.vars());
        let shift = 64 - self.bits;
        for ((&x, &scale), bases) in state
            .iter()
            .zip(&self.scale)
            .zip(self.base.chunks_exact(self.tilings))
        {
            let (hm, hm1, r) = self.split(x, scale);
            for (j, base) in bases.iter().enumerate() {
                let h = if j as i64 <= r { hm } else { hm1 };
                f((base.wrapping_add(h) >> shift) as u32);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn hand_computed_coordinates() {
        // x = 5 m, width 4 m, 32 tilings: tiling j starts tiles at 4k + j/8 m; 5.0 is the
        // first point of tile 1 in tiling 8, and still in tile 0 for tilings 9..31.
        for j in 0..=8 {
            assert_eq!(TileCoder::tile_coordinate(5.0, 4.0, 32, j), 1, "tiling {j}");
        }
        for j in 9..32 {
            assert_eq!(TileCoder::tile_coordinate(5.0, 4.0, 32, j), 0, "tiling {j}");
        }
        // x = -1 m: tiling 24's tile -1 starts at -4 + 3 = -1; tiling 25's at -0.875.
        assert_eq!(TileCoder::tile_coordinate(-1.0, 4.0, 32, 24), -1);
        assert_eq!(TileCoder::tile_coordinate(-1.0, 4.0, 32, 25), -2);
        // 47° with 10° tiles: q = floor(47 * 3.2) = 150 = 32*4 + 22.
        assert_eq!(TileCoder::tile_coordinate(47.0, 10.0, 32, 22), 4);
        assert_eq!(TileCoder::tile_coordinate(47.0, 10.0, 32, 23), 3);
        assert_eq!(TileCoder::tile_coordinate(f64::NAN, 10.0, 32, 3), -1);
    }

    #[test]
    fn tiles_are_the_hashed_coordinates() {
        let coder = TileCoder::new(&[4.0, 10.0], 32, 16);
        let mut out = [0u32; 64];
        coder.tiles(&[5.0, 47.0], &mut out);
        let mut visited = Vec::new();
        coder.visit(&[5.0, 47.0], |s| visited.push(s));
        assert_eq!(visited, out);
        for j in 0..32 {
            let k0 = TileCoder::tile_coordinate(5.0, 4.0, 32, j);
            let k1 = TileCoder::tile_coordinate(47.0, 10.0, 32, j);
            assert_eq!(out[j], coder.slot(0, j, k0));
            assert_eq!(out[32 + j], coder.slot(1, j, k1));
        }
        // Hand-computed slot of variable 0, tiling 0, tile 1: base = splitmix(0).
        let base0 = splitmix(0);
        assert_eq!(base0, 0xE220_A839_7B1D_CDAF); // SplitMix64's first output for seed 0
        assert_eq!(out[0], (base0.wrapping_add(FIB) >> 48) as u32);
        // 0xE220A8397B1DCDAF + 0x9E3779B97F4A7C15 = 0x805821F2FA6849C4 (mod 2^64).
        assert_eq!(out[0], 0x8058);
    }

    #[test]
    fn one_width_apart_never_shares_a_tile() {
        let coder = TileCoder::new(&[1.0], 32, 20);
        let (mut a, mut b) = ([0u32; 32], [0u32; 32]);
        coder.tiles(&[3.0], &mut a);
        coder.tiles(&[4.0], &mut b);
        // Every tiling has moved exactly one tile on.
        for j in 0..32 {
            assert_eq!(
                TileCoder::tile_coordinate(4.0, 1.0, 32, j),
                TileCoder::tile_coordinate(3.0, 1.0, 32, j) + 1
            );
        }
        assert!(a.iter().all(|s| !b.contains(s)));
    }

    proptest! {
        #[test]
        fn coordinate_brackets_x(x in -500.0f64..500.0, w in 0.5f64..20.0, j in 0usize..32) {
            let k = TileCoder::tile_coordinate(x, w, 32, j) as f64;
            let lo = w * (k + j as f64 / 32.0);
            let hi = w * (k + 1.0 + j as f64 / 32.0);
            // Rounding in x·T/w can put x within an ulp of a boundary on either side.
            prop_assert!(lo <= x + 1e-9 && x < hi + 1e-9, "{lo} <= {x} < {hi}");
        }

        #[test]
        fn slots_fit_the_table(x in proptest::collection::vec(-1e6f64..1e6, 3), bits in 1u32..=28) {
            let coder = TileCoder::new(&[4.0, 10.0, 2.0], 8, bits);
            let mut out = [0u32; 24];
            coder.tiles(&x, &mut out);
            prop_assert!(out.iter().all(|&s| (s as usize) < coder.slots()));
        }
    }
}
