//! How many of the tiles a learner can ever touch share their weight with another tile, for
//! the default table (`2^16` slots per action) and keepaway's `2^20`. Every reachable tile of
//! every state variable is enumerated (distances 0 to the field's diagonal, angles 0–180°) and
//! hashed as the learner hashes it.
//!
//! `cargo run --release -p aarl-agent --example tile_collisions [-- FIELD_M]`

use aarl_agent::LearnerConfig;
use aarl_agent::learning::state_vector::{self, VarKind};
use aarl_agent::learning::tile_coding::TileCoder;
use std::collections::BTreeMap;

fn main() {
    let field: f64 = std::env::args()
        .nth(1)
        .map_or(Ok(40.0), |a| a.parse())
        .unwrap_or_else(|e| {
            eprintln!("FIELD_M: {e}");
            std::process::exit(2)
        });
    let c = LearnerConfig::default();
    println!("N  bits  reachable tiles  slots  tiles sharing a slot");
    for n in [2, 3, 4] {
        let kinds: Vec<VarKind> = (0..state_vector::len(n))
            .map(|v| state_vector::var_kind(n, v))
            .collect();
        let widths: Vec<f64> = kinds.iter().map(|&k| c.width(k)).collect();
        for bits in [c.table_bits, 20] {
            let coder = TileCoder::new(&widths, c.tilings, bits);
            let mut per_slot: BTreeMap<u32, u32> = BTreeMap::new();
            let mut tiles = 0u64;
            for (v, (kind, &w)) in kinds.iter().zip(&widths).enumerate() {
                let max = match kind {
                    VarKind::Distance => field * std::f64::consts::SQRT_2,
                    VarKind::Angle => 180.0,
                };
                for j in 0..c.tilings {
                    let lo = TileCoder::tile_coordinate(0.0, w, c.tilings, j);
                    let hi = TileCoder::tile_coordinate(max, w, c.tilings, j);
                    for k in lo..=hi {
                        *per_slot.entry(coder.slot(v, j, k)).or_default() += 1;
                        tiles += 1;
                    }
                }
            }
            let shared: u64 = per_slot
                .values()
                .filter(|&&c| c > 1)
                .map(|&c| u64::from(c))
                .sum();
            println!(
                "{n}  {bits:>4}  {tiles:>15}  {:>5}  {:.2} %",
                coder.slots(),
                100.0 * shared as f64 / tiles as f64
            );
        }
    }
}
