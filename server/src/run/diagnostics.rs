//! What the players did, counted by the server so a strategy's result can be explained: how
//! many takers tackle at each decision, how far apart the takers stand, how often the keepers
//! pass and how many episodes the takers win before the first pass. These are the figures a
//! reviewer asks for when a taker strategy collapses (every taker chasing the ball, the
//! keepers passing around the pack); they are counted the same for every transport and
//! carried through a checkpoint with the rest of the [`super::session::SessionReport`].

use crate::sim::takers::Macro;
use crate::sim::world::World;
use aarl_protocol::{EndReason, MAX_KEEPERS, MAX_TAKERS};
use serde::{Deserialize, Serialize};

/// The counters; all sums, so a resumed run adds to its checkpoint's.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Diagnostics {
    /// Decisions by the number of takers that chose `TackleBall` (index = that number).
    pub tackling: [u64; MAX_TAKERS + 1],
    /// Over those decisions, the sum of the takers' mean pairwise distance (m).
    pub spread_sum: f64,
    /// Passes the keepers started (the first kick of each; a pass of several kicks is one).
    pub passes: u64,
    /// Episodes ending `taken` before any keeper had passed in them.
    pub taken_before_first_pass: u64,
    /// A keeper has passed in the episode under way.
    pub passed: bool,
}

/// The counters as `summary.json` gives them (`diagnostics`).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct DiagnosticsSummary {
    /// Decisions of learning-taker processes counted (the framework's takers of
    /// `--strategy keepaway` decide inside the server every cycle and are not counted).
    pub decisions: u64,
    /// Mean number of takers choosing `TackleBall` per decision (`null` without decisions).
    pub takers_tackling_mean: Option<f64>,
    /// Decisions by the number of takers tackling, 0 to N.
    pub decisions_by_takers_tackling: Vec<u64>,
    /// Mean over decisions of the takers' mean pairwise distance, metres (`null` without
    /// decisions).
    pub takers_spread_m: Option<f64>,
    /// Passes the keepers started, and per finished episode.
    pub passes: u64,
    pub passes_per_episode: f64,
    /// Episodes the takers won before any pass, and as a share of the episodes they won.
    pub taken_before_first_pass: u64,
    pub taken_before_first_pass_fraction: f64,
}

/// The keepers' pass memories before a step, to tell a new pass from the next kick of one.
pub type PassMemory = [Option<(usize, u64)>; MAX_KEEPERS];

impl Diagnostics {
    /// At a decision, after the takers' actions were applied to `world`.
    pub fn decision(&mut self, world: &World) {
        let n = world.n();
        let tackling = (0..n)
            .filter(|&t| world.taker_macro(t) == Some(Macro::TackleBall))
            .count();
        self.tackling[tackling] += 1;
        let takers = &world.takers()[..n];
        let (mut sum, mut pairs) = (0.0, 0u32);
        for (i, a) in takers.iter().enumerate() {
            for b in &takers[i + 1..] {
                sum += (a.pos - b.pos).norm();
                pairs += 1;
            }
        }
        if pairs > 0 {
            self.spread_sum += sum / f64::from(pairs);
        }
    }

    /// The pass memories to hand to [`Diagnostics::stepped`] after the next step.
    pub fn before_step(world: &World) -> PassMemory {
        let mut out = [None; MAX_KEEPERS];
        for (k, slot) in out[..=world.n()].iter_mut().enumerate() {
            *slot = world.keeper_memory(k).and_then(|m| m.pass);
        }
        out
    }

    /// After the step that began at cycle `cycle`, with what it returned.
    pub fn stepped(
        &mut self,
        world: &World,
        before: &PassMemory,
        cycle: u64,
        ended: Option<EndReason>,
    ) {
        for (k, prev) in before[..=world.n()].iter().enumerate() {
            let now = world.keeper_memory(k).and_then(|m| m.pass);
            // `keepers::with_ball` carries a pass on only from a kick the cycle before.
            let started = matches!(now, Some((to, at)) if at == cycle
                && *prev != Some((to, cycle.wrapping_sub(1))));
            if started {
                self.passes += 1;
                self.passed = true;
            }
        }
        if let Some(reason) = ended {
            if reason == EndReason::Taken && !self.passed {
                self.taken_before_first_pass += 1;
            }
            self.passed = false;
        }
    }

    /// The summary of a run of `n` takers with `episodes` finished, `taken` of them won by
    /// the takers.
    pub fn summary(&self, n: usize, episodes: u64, taken: u64) -> DiagnosticsSummary {
        let decisions = self.decisions();
        let per = |a: u64, b: u64| if b == 0 { 0.0 } else { a as f64 / b as f64 };
        DiagnosticsSummary {
            decisions,
            takers_tackling_mean: (decisions > 0).then(|| self.mean_tackling()),
            decisions_by_takers_tackling: self.tackling[..=n.min(MAX_TAKERS)].to_vec(),
            takers_spread_m: (decisions > 0).then(|| self.mean_spread()),
            passes: self.passes,
            passes_per_episode: per(self.passes, episodes),
            taken_before_first_pass: self.taken_before_first_pass,
            taken_before_first_pass_fraction: per(self.taken_before_first_pass, taken),
        }
    }

    /// Decisions counted.
    pub fn decisions(&self) -> u64 {
        self.tackling.iter().sum()
    }

    /// Mean number of takers tackling per decision (0 without decisions).
    pub fn mean_tackling(&self) -> f64 {
        let d = self.decisions();
        if d == 0 {
            return 0.0;
        }
        let sum: u64 = (0u64..).zip(self.tackling).map(|(k, c)| k * c).sum();
        sum as f64 / d as f64
    }

    /// Mean of the takers' mean pairwise distance over decisions (m; 0 without decisions).
    pub fn mean_spread(&self) -> f64 {
        let d = self.decisions();
        if d == 0 {
            0.0
        } else {
            self.spread_sum / d as f64
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::geom::V2;
    use crate::{TakerControl, WorldConfig};

    #[test]
    fn the_framework_keepers_pass_and_the_counts_add_up() {
        // 2-Takeaway: the framework's takers win about a quarter of their episodes before the
        // first pass (the initial holder's early mode).
        let config = WorldConfig {
            takers: 2,
            taker_control: TakerControl::Keepaway,
            ..WorldConfig::default()
        };
        let mut world = World::new(&config, 2).unwrap();
        let mut d = Diagnostics::default();
        let (mut taken, mut episodes) = (0, 0);
        while world.cycle() < 30_000 {
            let before = Diagnostics::before_step(&world);
            let cycle = world.cycle();
            let ended = world.step().map(|r| r.reason);
            d.stepped(&world, &before, cycle, ended);
            if let Some(r) = ended {
                episodes += 1;
                taken += u64::from(r == EndReason::Taken);
            }
        }
        assert!(episodes > 50, "{episodes}");
        // Keepers pass about 0.6 times per second of play in rcssserver (its 3-Takeaway
        // trace); none, or one per cycle (10 per second), is a broken count.
        let per_second = d.passes as f64 / (world.cycle() as f64 / 10.0);
        assert!((0.2..2.0).contains(&per_second), "{per_second}");
        assert!(d.taken_before_first_pass > 0 && d.taken_before_first_pass < taken);
    }

    #[test]
    fn tackling_and_spread_at_a_decision() {
        let config = WorldConfig {
            takers: 2,
            ..WorldConfig::default()
        };
        let mut world = World::new(&config, 1).unwrap();
        let keepers = [V2::new(-5.0, 0.0), V2::new(5.0, 0.0), V2::new(0.0, 5.0)];
        world.set_positions(
            V2::zeros(),
            &keepers,
            &[V2::new(0.0, -3.0), V2::new(4.0, -3.0)],
        );
        let mut d = Diagnostics::default();
        d.decision(&world);
        // Learning takers start with `TackleBall`.
        assert_eq!(d.tackling[2], 1);
        assert_eq!(d.mean_tackling(), 2.0);
        assert!((d.mean_spread() - 4.0).abs() < 1e-9);
    }
}
