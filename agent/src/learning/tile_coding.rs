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
//!
//! With [`Hashing::CollisionSafe`] that hash only picks the first slot to try, as keepaway's
//! `collision_table` with `safe = 1` does (tiles2.cc `hash`): each slot keeps a 64-bit check
//! value of the tile that claimed it (0: free), and a tile finding another's check probes on
//! by an odd step drawn from its own check value (double hashing visits every slot of a
//! power-of-two table) until it finds its own or a free slot. Only a learning step claims
//! slots ([`TileCoder::tiles`]); a read ([`TileCoder::visit`]) that meets a free slot stops
//! there, and that slot's weights have never been updated, so the value is the same as if it
//! had claimed it. A full table (keepaway exits with "out of memory") falls back to the first
//! slot, which is then shared, and counts the overflow.

use crate::learning::learner_config::Hashing;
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
    /// The collision table, for [`Hashing::CollisionSafe`].
    table: Option<CollisionTable>,
}

/// Which tile holds each slot (`collision_table::data`).
#[derive(Debug, Clone, PartialEq)]
pub struct CollisionTable {
    /// The check value of the tile that claimed each slot; 0 for a free one.
    pub(crate) check: Vec<u64>,
    /// Tiles that found the table full and share their first slot.
    pub(crate) overflows: u64,
}

impl CollisionTable {
    /// Slots claimed so far.
    pub fn used(&self) -> usize {
        self.check.iter().filter(|&&c| c != 0).count()
    }

    pub fn overflows(&self) -> u64 {
        self.overflows
    }
}

/// The check value of a tile with hash `h`: another mix of it, never 0 (the free mark).
#[inline]
fn check_of(h: u64) -> u64 {
    splitmix(h).max(1)
}

impl TileCoder {
    /// `widths[v]` is the tile width of variable `v` (> 0; checked by the learner config);
    /// the table has `2^bits` slots (`1 ≤ bits ≤ 32`).
    pub fn new(widths: &[f64], tilings: usize, bits: u32) -> TileCoder {
        TileCoder::with_hashing(widths, tilings, bits, Hashing::Plain)
    }

    /// [`TileCoder::new`] with the given slot mapping.
    pub fn with_hashing(widths: &[f64], tilings: usize, bits: u32, hashing: Hashing) -> TileCoder {
        let scale = widths.iter().map(|w| tilings as f64 / w).collect();
        let base = (0..widths.len() * tilings)
            .map(|i| splitmix(i as u64))
            .collect();
        let table = (hashing == Hashing::CollisionSafe).then(|| CollisionTable {
            check: vec![0; 1 << bits],
            overflows: 0,
        });
        TileCoder {
            tilings,
            bits,
            scale,
            base,
            table,
        }
    }

    /// The collision table, if the coder has one.
    pub fn collision_table(&self) -> Option<&CollisionTable> {
        self.table.as_ref()
    }

    /// Replaces the collision table's contents (a checkpoint's); `false` if the coder has no
    /// table or the sizes differ.
    pub(crate) fn restore_table(&mut self, check: Vec<u64>, overflows: u64) -> bool {
        match &mut self.table {
            Some(t) if t.check.len() == check.len() => {
                *t = CollisionTable { check, overflows };
                true
            }
            _ => check.is_empty() && self.table.is_none(),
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

    /// The table slot of tile `k` of tiling `j` of variable `v` under plain hashing (with a
    /// collision table, the first slot its probe tries).
    pub fn slot(&self, v: usize, j: usize, k: i64) -> u32 {
        let h = self.base[v * self.tilings + j].wrapping_add((k as u64).wrapping_mul(FIB));
        (h >> (64 - self.bits)) as u32
    }

    /// Writes the active slots of `state` into `out[..self.active()]`, variable-major
    /// (`out[v * tilings + j]`), claiming free slots in a collision table. `state.len()`
    /// must equal [`TileCoder::vars`].
    pub fn tiles(&mut self, state: &[f64], out: &mut [u32]) {
        debug_assert_eq!(state.len(), self.vars());
        debug_assert_eq!(out.len(), self.active());
        let shift = 64 - self.bits;
        if let Some(table) = &mut self.table {
            let mut i = 0;
            each_hash(&self.scale, &self.base, self.tilings, state, |h| {
                out[i] = match locate(&table.check, shift, h) {
                    (Ok(j), _) => j,
                    (Err(Some(j)), _) => {
                        table.check[j] = check_of(h);
                        j
                    }
                    (Err(None), first) => {
                        table.overflows += 1;
                        first
                    }
                } as u32;
                i += 1;
            });
            return;
        }
        for ((&x, &scale), (bases, slots)) in state.iter().zip(&self.scale).zip(
            self.base
                .chunks_exact(self.tilings)
                .zip(out.chunks_exact_mut(self.tilings)),
        ) {
            let (hm, hm1, r) = split(x, scale, self.tilings);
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
        if let Some(table) = &self.table {
            each_hash(&self.scale, &self.base, self.tilings, state, |h| {
                let ((Ok(j) | Err(Some(j)), _) | (Err(None), j)) = locate(&table.check, shift, h);
                f(j as u32);
            });
            return;
        }
        for ((&x, &scale), bases) in state
            .iter()
            .zip(&self.scale)
            .zip(self.base.chunks_exact(self.tilings))
        {
            let (hm, hm1, r) = split(x, scale, self.tilings);
            for (j, base) in bases.iter().enumerate() {
                let h = if j as i64 <= r { hm } else { hm1 };
                f((base.wrapping_add(h) >> shift) as u32);
            }
        }
    }
}

/// Calls `f` with the hash of every active tile of `state`, in the order of
/// [`TileCoder::tiles`].
fn each_hash(scale: &[f64], base: &[u64], tilings: usize, state: &[f64], mut f: impl FnMut(u64)) {
    for ((&x, &scale), bases) in state.iter().zip(scale).zip(base.chunks_exact(tilings)) {
        let (hm, hm1, r) = split(x, scale, tilings);
        for (j, b) in bases.iter().enumerate() {
            f(b.wrapping_add(if j as i64 <= r { hm } else { hm1 }));
        }
    }
}

/// For value `x` of a variable with `scale = T / w`: `(m · FIB, (m − 1) · FIB, r)`.
fn split(x: f64, scale: f64, tilings: usize) -> (u64, u64, i64) {
    let t = tilings as i64;
    let q = (x * scale).floor() as i64;
    let (m, r) = (q.div_euclid(t), q.rem_euclid(t));
    let hm = (m as u64).wrapping_mul(FIB);
    (hm, hm.wrapping_sub(FIB), r)
}

/// Where the tile with hash `h` stands on its probe sequence in `check`: `Ok(slot)` when it
/// holds that slot, `Err(Some(slot))` for the first free slot, `Err(None)` when the table is
/// full. Returns the first slot too.
fn locate(check: &[u64], shift: u32, h: u64) -> (Result<usize, Option<usize>>, usize) {
    let mask = check.len() - 1;
    let c = check_of(h);
    let first = (h >> shift) as usize;
    let step = (c as usize | 1) & mask;
    let mut j = first;
    for _ in 0..check.len() {
        if check[j] == c {
            return (Ok(j), first);
        }
        if check[j] == 0 {
            return (Err(Some(j)), first);
        }
        j = (j + step) & mask;
    }
    (Err(None), first)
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
        let mut coder = TileCoder::new(&[4.0, 10.0], 32, 16);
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
        let mut coder = TileCoder::new(&[1.0], 32, 20);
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

    /// Slots of `states` (one variable, unit tiles) through `tiles`, which claims.
    fn claimed(coder: &mut TileCoder, states: impl Iterator<Item = f64>) -> Vec<u32> {
        let mut all = Vec::new();
        let mut out = vec![0u32; coder.active()];
        for x in states {
            coder.tiles(&[x], &mut out);
            all.extend_from_slice(&out);
        }
        all
    }

    #[test]
    fn a_collision_safe_table_gives_distinct_tiles_distinct_slots_until_full() {
        // 8 tilings of unit tiles: states 0..56 touch 8 · 56 = 448 distinct tiles; 512 slots.
        let mut plain = TileCoder::new(&[1.0], 8, 9);
        let mut safe = TileCoder::with_hashing(&[1.0], 8, 9, Hashing::CollisionSafe);
        let distinct = |v: &[u32]| v.iter().collect::<std::collections::BTreeSet<_>>().len();
        let p = claimed(&mut plain, (0..56).map(f64::from));
        let s = claimed(&mut safe, (0..56).map(f64::from));
        assert!(
            distinct(&p) < 448,
            "plain hashing shares slots at this load"
        );
        assert_eq!(distinct(&s), 448);
        let table = safe.collision_table().unwrap();
        assert_eq!((table.used(), table.overflows()), (448, 0));
        // The same states again claim nothing new and land on the same slots; a read agrees.
        assert_eq!(claimed(&mut safe, (0..56).map(f64::from)), s);
        let mut read = Vec::new();
        for x in 0..56 {
            safe.visit(&[f64::from(x)], |slot| read.push(slot));
        }
        assert_eq!(read, s);
        assert_eq!(safe.collision_table().unwrap().used(), 448);
        // A read of an unseen state claims nothing; past 512 tiles the table is full.
        safe.visit(&[1000.0], |_| {});
        assert_eq!(safe.collision_table().unwrap().used(), 448);
        claimed(&mut safe, (56..80).map(f64::from));
        let table = safe.collision_table().unwrap();
        assert_eq!(table.used(), 512);
        assert_eq!(table.overflows(), 8 * 80 - 512, "each new tile comes once");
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
            let mut coder = TileCoder::new(&[4.0, 10.0, 2.0], 8, bits);
            let mut out = [0u32; 24];
            coder.tiles(&x, &mut out);
            prop_assert!(out.iter().all(|&s| (s as usize) < coder.slots()));
        }
    }
}
