//! One independent learner: SARSA(λ) with replacing eligibility traces (Algorithm 1 of the
//! paper), linear in hashed single-variable tiles ([`crate::learning::tile_coding`]), ε-greedy, with
//! look-back advice (paper §4, Wiewiora et al.) when potentials are given.
//!
//! The runtime drives one episode as `start_episode` (s_0) → `step` (r_t, s_{t+1}) … →
//! `end_episode` (r_T). Inside, at every learning step for the pair (s_t, a_t):
//!
//! ```text
//! a_{t+1} ← ε-greedy(Q(s_{t+1}, ·))
//! δ ← r_t + γ Q(s_{t+1}, a_{t+1}) − Q(s_t, a_t) + Φ(s_t, a_t) − γ⁻¹ lp
//! e(s_t, a_t) ← 1;  w ← w + α/#tiles · δ · e;  e ← γλ e
//! lp ← Φ(s_t, a_t)
//! ```
//!
//! with `lp = 0` at the start of every episode. The terminal update is the same with
//! Q(terminal, ·) = 0: it is the last learning step of the pair (s_T, a_T), so it uses
//! Φ(s_T, a_T) (the potential given with the last decision's state) and `lp` from the step
//! before; no potential of the terminal state is involved (it has no action). Without
//! potentials (`None`) the shaping term is omitted, which is exactly plain SARSA(λ).
//!
//! Action selection uses Q alone: look-back advice, unlike look-ahead advice, needs no bias
//! in the policy. Weights start at 0. Traces are sparse (generations of weight indices with
//! one trace value each, plus a position index for replacing; see `Traces`), and traces
//! that decay below `trace_threshold` are dropped, so one update costs O(active tiles ×
//! trace life), never O(table); it matches a dense per-weight Algorithm 1 bit for bit (a
//! test checks it). Weights are laid out slot-major (`slot · actions + action`): logically
//! one table per action, but the Q values of all actions of a tile share a cache line. Q
//! sums use four interleaved partial sums (fixed order, so deterministic).
//!
//! Also known and kept from Algorithm 1: the traces of the other actions in s_t are not
//! cleared (the keepaway code clears them; the paper's Algorithm 1 does not).

use crate::learning::learner_config::{ConfigError, LearnerConfig};
use crate::learning::state_vector::{self, VarKind};
use crate::learning::tile_coding::TileCoder;
use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64Mcg;
use serde::{Deserialize, Serialize};

/// Most actions a learner supports (N + 1 for the largest N-Takeaway).
pub const MAX_ACTIONS: usize = aarl_protocol::MAX_TAKERS + 1;

/// Misuse of a learner, or input it cannot learn from.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LearnerError {
    #[error(transparent)]
    Config(#[from] ConfigError),
    #[error("a learner needs at least one state variable")]
    NoVariables,
    #[error("{got} actions; a learner supports 1 to {MAX_ACTIONS}")]
    Actions { got: usize },
    #[error(
        "{got} takers; N-Takeaway learners support 1 to {}",
        aarl_protocol::MAX_TAKERS
    )]
    Takers { got: usize },
    #[error("state has {got} variables; this learner was built for {need}")]
    StateLength { got: usize, need: usize },
    #[error("{got} potentials given; this learner has {need} actions")]
    PotentialsLength { got: usize, need: usize },
    #[error("non-finite {what}: {value}")]
    NotFinite { what: &'static str, value: f64 },
    #[error("{call} called outside an episode (call start_episode first)")]
    NoEpisode { call: &'static str },
}

/// Sparse replacing traces, kept as generations: every update sets exactly `active` traces
/// to 1 (the tiles of s_t for a_t), and those then decay together, so one trace value per
/// generation suffices. Generation slot `g` owns `ring[g·active..(g+1)·active]` (weight
/// indices), `value[g]` its trace. `pos[w]` is where weight `w` was last pushed; it may be
/// stale (its generation dropped, the slot reused), which `ring[pos[w]] == w` tells apart,
/// so dropping a generation costs nothing. Replacing a live trace turns its old entry into
/// [`Traces::trash`] (a spare weight nobody reads), so every weight is in at most one live
/// generation and the update loop is branch-free. A generation is dropped when its trace
/// falls below the threshold; at most `lives` generations are alive.
#[derive(Debug, Clone)]
pub(crate) struct Traces {
    active: usize,
    /// Weight indices; one extra slot at the end soaks up writes for absent weights.
    pub(crate) ring: Vec<u32>,
    /// Trace value of each generation slot.
    pub(crate) value: Vec<f64>,
    /// Generation slot of the newest generation.
    pub(crate) newest: usize,
    /// Number of live generations (newest, newest − 1, … modulo the slot count).
    pub(crate) live: usize,
    /// Ring position where each weight was last pushed, or `ABSENT`; possibly stale.
    pub(crate) pos: Vec<u32>,
}

const ABSENT: u32 = u32::MAX;

/// Longest trace life considered; beyond it (λγ ≈ 1 with a tiny threshold) older traces
/// are cut, which bounds memory and the cost of one update.
pub const MAX_TRACE_LIFE: usize = 4096;

impl PartialEq for Traces {
    /// Equal when the live generations hold the same weights with the same values.
    fn eq(&self, other: &Traces) -> bool {
        self.active == other.active
            && self.live == other.live
            && (0..self.live).all(|age| {
                let (a, b) = (self.slot(age), other.slot(age));
                self.value[a].to_bits() == other.value[b].to_bits()
                    && self.generation(a) == other.generation(b)
            })
    }
}

impl Traces {
    /// Traces for `weights` weights (the trash weight is index `weights`), `active` tiles per
    /// update, living at most `lives` updates.
    pub(crate) fn new(weights: usize, active: usize, lives: usize) -> Traces {
        let lives = lives.clamp(1, MAX_TRACE_LIFE);
        Traces {
            active,
            ring: vec![weights as u32; lives * active + 1],
            value: vec![0.0; lives],
            newest: lives - 1,
            live: 0,
            pos: vec![ABSENT; weights + 1],
        }
    }

    /// The weight index dead entries point at.
    pub(crate) fn trash(&self) -> u32 {
        (self.pos.len() - 1) as u32
    }

    pub(crate) fn lives(&self) -> usize {
        self.value.len()
    }

    /// Generation slot of the generation `age` updates old.
    pub(crate) fn slot(&self, age: usize) -> usize {
        (self.newest + self.lives() - age) % self.lives()
    }

    pub(crate) fn generation(&self, slot: usize) -> &[u32] {
        &self.ring[slot * self.active..(slot + 1) * self.active]
    }

    /// Rebuilds the position index after the ring was loaded; `false` if a weight is out of
    /// range or live twice.
    pub(crate) fn reindex(&mut self) -> bool {
        let trash = self.trash();
        self.pos.fill(ABSENT);
        for age in (0..self.live).rev() {
            let slot = self.slot(age);
            for p in slot * self.active..(slot + 1) * self.active {
                let w = self.ring[p];
                if w == trash {
                    continue;
                }
                match self.pos.get_mut(w as usize) {
                    Some(q) if *q == ABSENT => *q = p as u32,
                    _ => return false,
                }
            }
        }
        true
    }

    /// Whether weight `w` has a live trace at ring position `p`.
    #[cfg(test)]
    pub(crate) fn is_live_at(&self, w: u32, p: usize) -> bool {
        (0..self.live).any(|age| {
            let slot = self.slot(age);
            (slot * self.active..(slot + 1) * self.active).contains(&p)
        }) && self.ring[p] == w
    }

    /// One update: starts a generation with trace 1 on `weight(j)` for `j < active`
    /// (replacing traces: an older entry of the same weight is killed), then
    /// `w += step · e` for every live trace and `e ← decay · e`, dropping the generations
    /// that fall below `threshold` (or reach 0). The new generation's `+= step` is done in
    /// the same pass that records it; a weight listed twice in one state gets it once.
    fn update(
        &mut self,
        weight: impl Fn(usize) -> usize,
        weights: &mut [f64],
        step: f64,
        decay: f64,
        threshold: f64,
    ) {
        if self.live == self.lives() {
            self.live -= 1;
        }
        self.newest = (self.newest + 1) % self.lives();
        self.live += 1;
        self.value[self.newest] = 1.0;
        let sink = self.ring.len() - 1;
        let trash = self.trash();
        let base = self.newest * self.active;
        for j in 0..self.active {
            let w = weight(j);
            let old = (self.pos[w] as usize).min(sink);
            // Kill the previous entry if it is still this weight's (entries of dropped
            // generations are never read, so killing one there is harmless).
            let previous = self.ring[old] == w as u32;
            let twice = previous && (base..base + j).contains(&old);
            self.ring[if previous { old } else { sink }] = trash;
            self.ring[base + j] = w as u32;
            self.pos[w] = (base + j) as u32;
            weights[w] += if twice { 0.0 } else { step };
        }
        self.value[self.newest] *= decay;
        for age in 1..self.live {
            let slot = self.slot(age);
            let delta = step * self.value[slot];
            for &w in &self.ring[slot * self.active..(slot + 1) * self.active] {
                weights[w as usize] += delta;
            }
            self.value[slot] *= decay;
        }
        weights[trash as usize] = 0.0;
        while self.live > 0 {
            let e = self.value[self.slot(self.live - 1)];
            if e < threshold || e == 0.0 {
                self.live -= 1;
            } else {
                break;
            }
        }
    }

    fn clear(&mut self) {
        self.live = 0;
    }

    /// Live traces (excluding dead entries).
    fn len(&self) -> usize {
        let trash = self.trash();
        (0..self.live)
            .map(|age| {
                self.generation(self.slot(age))
                    .iter()
                    .filter(|&&w| w != trash)
                    .count()
            })
            .sum()
    }
}

/// Where the learner is within an episode: the pair (s_t, a_t) awaiting its update, the
/// potential Φ(s_t, a_t) given with it, and lp = Φ(s_{t−1}, a_{t−1}).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub(crate) struct Episode {
    pub(crate) active: bool,
    pub(crate) action: usize,
    pub(crate) advised: bool,
    pub(crate) phi: f64,
    pub(crate) lp: f64,
}

/// An independent SARSA(λ) learner with its own seeded generator; see the module docs.
#[derive(Clone)]
pub struct Learner {
    pub(crate) config: LearnerConfig,
    pub(crate) kinds: Vec<VarKind>,
    pub(crate) n_actions: usize,
    pub(crate) coder: TileCoder,
    pub(crate) weights: Vec<f64>,
    pub(crate) traces: Traces,
    pub(crate) rng: Pcg64Mcg,
    pub(crate) episode: Episode,
    /// Active tiles of s_t.
    pub(crate) tiles: Vec<u32>,
    /// Scratch: tiles of s_{t+1}, then swapped in.
    next_tiles: Vec<u32>,
    /// Scratch: Q(s_{t+1}, ·).
    q: [f64; MAX_ACTIONS],
}

/// Equal learners behave identically from here on: everything but the scratch buffers,
/// which are overwritten before they are read.
impl PartialEq for Learner {
    fn eq(&self, other: &Learner) -> bool {
        self.config == other.config
            && self.kinds == other.kinds
            && self.n_actions == other.n_actions
            && self.coder == other.coder
            && self.weights.len() == other.weights.len()
            && self
                .weights
                .iter()
                .zip(&other.weights)
                .all(|(a, b)| a.to_bits() == b.to_bits())
            && self.traces == other.traces
            && self.rng == other.rng
            && self.episode == other.episode
            && self.tiles == other.tiles
    }
}

impl std::fmt::Debug for Learner {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Learner")
            .field("config", &self.config)
            .field("vars", &self.kinds.len())
            .field("actions", &self.n_actions)
            .field("weights", &self.weights.len())
            .field("live_traces", &self.traces.len())
            .field("episode", &self.episode)
            .finish_non_exhaustive()
    }
}

impl Learner {
    /// A learner over state variables of the given kinds (tile widths from the config) with
    /// `n_actions` actions, exploring with `Pcg64Mcg::seed_from_u64(seed)`.
    pub fn new(
        config: &LearnerConfig,
        kinds: &[VarKind],
        n_actions: usize,
        seed: u64,
    ) -> Result<Learner, LearnerError> {
        Learner::with_rng(config, kinds, n_actions, Pcg64Mcg::seed_from_u64(seed))
    }

    /// The learner of one taker in N-Takeaway: the 6N − 1 variables of
    /// [`crate::learning::state_vector`] and N + 1 actions (`TakerAction::index` order).
    pub fn takeaway(config: &LearnerConfig, n: usize, seed: u64) -> Result<Learner, LearnerError> {
        if n == 0 || n > aarl_protocol::MAX_TAKERS {
            return Err(LearnerError::Takers { got: n });
        }
        let kinds: Vec<VarKind> = (0..state_vector::len(n))
            .map(|i| state_vector::var_kind(n, i))
            .collect();
        Learner::new(config, &kinds, aarl_protocol::TakerAction::count(n), seed)
    }

    pub(crate) fn with_rng(
        config: &LearnerConfig,
        kinds: &[VarKind],
        n_actions: usize,
        rng: Pcg64Mcg,
    ) -> Result<Learner, LearnerError> {
        config.validate()?;
        if kinds.is_empty() {
            return Err(LearnerError::NoVariables);
        }
        if n_actions == 0 || n_actions > MAX_ACTIONS {
            return Err(LearnerError::Actions { got: n_actions });
        }
        let widths: Vec<f64> = kinds.iter().map(|&k| config.width(k)).collect();
        let coder =
            TileCoder::with_hashing(&widths, config.tilings, config.table_bits, config.hashing);
        let weights = coder.slots() * n_actions;
        let active = coder.active();
        Ok(Learner {
            config: config.clone(),
            kinds: kinds.to_vec(),
            n_actions,
            traces: Traces::new(weights, active, trace_lives(config)),
            // One more than the table: the trash weight of dead trace entries.
            weights: vec![0.0; weights + 1],
            rng,
            episode: Episode {
                active: false,
                action: 0,
                advised: false,
                phi: 0.0,
                lp: 0.0,
            },
            tiles: vec![0; active],
            next_tiles: vec![0; active],
            q: [0.0; MAX_ACTIONS],
            coder,
        })
    }

    pub fn config(&self) -> &LearnerConfig {
        &self.config
    }

    pub fn n_vars(&self) -> usize {
        self.kinds.len()
    }

    pub fn n_actions(&self) -> usize {
        self.n_actions
    }

    /// All weights, slot-major (`slot · actions + action`).
    pub fn weights(&self) -> &[f64] {
        &self.weights[..self.weights.len() - 1]
    }

    /// Traces currently above the drop threshold.
    pub fn live_traces(&self) -> usize {
        self.traces.len()
    }

    pub fn in_episode(&self) -> bool {
        self.episode.active
    }

    /// Begins an episode in state s_0: clears the traces, sets lp = 0 and returns a_0
    /// (ε-greedy). An unfinished episode is dropped without a terminal update.
    pub fn start_episode(
        &mut self,
        state: &[f64],
        potentials: Option<&[f64]>,
    ) -> Result<usize, LearnerError> {
        self.check_state(state)?;
        self.check_potentials(potentials)?;
        self.traces.clear();
        self.coder.tiles(state, &mut self.tiles);
        q_all(&self.weights, &self.tiles, self.n_actions, &mut self.q);
        let a = self.choose();
        self.episode = Episode {
            active: true,
            action: a,
            advised: potentials.is_some(),
            phi: potentials.map_or(0.0, |p| p[a]),
            lp: 0.0,
        };
        Ok(a)
    }

    /// One learning step: `reward` for the transition from s_t to `state` (= s_{t+1}), which
    /// is not terminal; `potentials` are Φ(s_{t+1}, ·). Returns a_{t+1}.
    pub fn step(
        &mut self,
        reward: f64,
        state: &[f64],
        potentials: Option<&[f64]>,
    ) -> Result<usize, LearnerError> {
        if !self.episode.active {
            return Err(LearnerError::NoEpisode { call: "step" });
        }
        check_finite("reward", reward)?;
        self.check_state(state)?;
        self.check_potentials(potentials)?;
        self.coder.tiles(state, &mut self.next_tiles);
        q_all(&self.weights, &self.next_tiles, self.n_actions, &mut self.q);
        let next = self.choose();
        let target = reward + self.config.gamma * self.q[next];
        self.learn(target);
        std::mem::swap(&mut self.tiles, &mut self.next_tiles);
        self.episode.action = next;
        self.episode.advised = potentials.is_some();
        self.episode.phi = potentials.map_or(0.0, |p| p[next]);
        Ok(next)
    }

    /// The terminal learning step: `reward` for the transition from s_t into the terminal
    /// state, whose Q is 0. Uses Φ(s_t, a_t) as documented in the module.
    pub fn end_episode(&mut self, reward: f64) -> Result<(), LearnerError> {
        if !self.episode.active {
            return Err(LearnerError::NoEpisode {
                call: "end_episode",
            });
        }
        check_finite("reward", reward)?;
        self.learn(reward);
        self.traces.clear();
        self.episode.active = false;
        Ok(())
    }

    /// The greedy action in `state`; ties go to the lowest index, and no random number is
    /// drawn, so evaluating a policy never perturbs the learner's exploration stream.
    pub fn greedy(&self, state: &[f64]) -> Result<usize, LearnerError> {
        let mut q = [0.0; MAX_ACTIONS];
        self.q_values(state, &mut q[..self.n_actions])?;
        let mut best = 0;
        for (a, &v) in q[..self.n_actions].iter().enumerate().skip(1) {
            if v > q[best] {
                best = a;
            }
        }
        Ok(best)
    }

    /// Q(state, a) for every action into `out[..n_actions]`.
    pub fn q_values(&self, state: &[f64], out: &mut [f64]) -> Result<(), LearnerError> {
        self.check_state(state)?;
        if out.len() != self.n_actions {
            return Err(LearnerError::PotentialsLength {
                got: out.len(),
                need: self.n_actions,
            });
        }
        let m = self.n_actions;
        let mut lanes = [[0.0; MAX_ACTIONS]; LANES];
        let mut j = 0;
        self.coder.visit(state, |slot| {
            let row = &self.weights[slot as usize * m..][..m];
            for (o, w) in lanes[j % LANES].iter_mut().zip(row) {
                *o += w;
            }
            j += 1;
        });
        for (a, o) in out.iter_mut().enumerate() {
            *o = combine([lanes[0][a], lanes[1][a], lanes[2][a], lanes[3][a]]);
        }
        Ok(())
    }

    /// δ = target − Q(s_t, a_t) (+ look-back term), then the trace update of Algorithm 1
    /// lines 10–13 and lp ← Φ(s_t, a_t).
    fn learn(&mut self, target: f64) {
        let (m, a) = (self.n_actions, self.episode.action);
        let q_sa = q_one(&self.weights, &self.tiles, m, a);
        let mut delta = target - q_sa;
        let ep = self.episode;
        if ep.advised || ep.lp != 0.0 {
            delta += ep.phi - ep.lp / self.config.gamma;
        }
        let tiles = &self.tiles;
        let step = self.config.alpha / tiles.len() as f64 * delta;
        let decay = self.config.gamma * self.config.lambda;
        let threshold = self.config.trace_threshold;
        self.traces.update(
            |j| tiles[j] as usize * m + a,
            &mut self.weights,
            step,
            decay,
            threshold,
        );
        self.episode.lp = ep.phi;
    }

    /// ε-greedy over `self.q`; greedy ties broken uniformly with the learner's generator.
    fn choose(&mut self) -> usize {
        let m = self.n_actions;
        if self.rng.random::<f64>() < self.config.epsilon {
            return self.rng.random_range(0..m);
        }
        let q = &self.q[..m];
        let best = q.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let ties = q.iter().filter(|&&v| v == best).count();
        let pick = if ties > 1 {
            self.rng.random_range(0..ties)
        } else {
            0
        };
        // `ties` is 0 only if every Q is NaN; fall back to action 0 rather than panic.
        q.iter()
            .enumerate()
            .filter(|&(_, &v)| v == best)
            .nth(pick)
            .map_or(0, |(a, _)| a)
    }

    fn check_state(&self, state: &[f64]) -> Result<(), LearnerError> {
        if state.len() != self.kinds.len() {
            return Err(LearnerError::StateLength {
                got: state.len(),
                need: self.kinds.len(),
            });
        }
        match state.iter().find(|v| !v.is_finite()) {
            Some(&v) => Err(LearnerError::NotFinite {
                what: "state variable",
                value: v,
            }),
            None => Ok(()),
        }
    }

    fn check_potentials(&self, potentials: Option<&[f64]>) -> Result<(), LearnerError> {
        let Some(p) = potentials else { return Ok(()) };
        if p.len() != self.n_actions {
            return Err(LearnerError::PotentialsLength {
                got: p.len(),
                need: self.n_actions,
            });
        }
        match p.iter().find(|v| !v.is_finite()) {
            Some(&v) => Err(LearnerError::NotFinite {
                what: "potential",
                value: v,
            }),
            None => Ok(()),
        }
    }
}

fn check_finite(what: &'static str, value: f64) -> Result<(), LearnerError> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(LearnerError::NotFinite { what, value })
    }
}

/// Q sums run in `LANES` interleaved partial sums (tile `j` into lane `j % LANES`, combined
/// as `(l0 + l1) + (l2 + l3)`), which breaks the chain of dependent additions; every Q the
/// learner computes is summed this way, so they all agree bit for bit.
const LANES: usize = 4;

fn combine(l: [f64; LANES]) -> f64 {
    (l[0] + l[1]) + (l[2] + l[3])
}

/// Q(s, a) for one action from the active tiles of s.
fn q_one(weights: &[f64], tiles: &[u32], m: usize, a: usize) -> f64 {
    let mut lanes = [0.0; LANES];
    let chunks = tiles.chunks_exact(LANES);
    let rest = chunks.remainder();
    for chunk in chunks {
        for (lane, &s) in lanes.iter_mut().zip(chunk) {
            *lane += weights[s as usize * m + a];
        }
    }
    for (lane, &s) in lanes.iter_mut().zip(rest) {
        *lane += weights[s as usize * m + a];
    }
    combine(lanes)
}

/// Q(s, ·) from the active tiles of s into `out[..m]`, specialised per action count so the
/// inner loop is unrolled.
fn q_all(weights: &[f64], tiles: &[u32], m: usize, out: &mut [f64; MAX_ACTIONS]) {
    fn fixed<const M: usize>(weights: &[f64], tiles: &[u32], out: &mut [f64; MAX_ACTIONS]) {
        let mut lanes = [[0.0; M]; LANES];
        let add = |lane: &mut [f64; M], s: u32| {
            let base = s as usize * M;
            let row: &[f64; M] = weights[base..base + M].try_into().unwrap_or(&[0.0; M]);
            for (o, w) in lane.iter_mut().zip(row) {
                *o += w;
            }
        };
        let chunks = tiles.chunks_exact(LANES);
        let rest = chunks.remainder();
        for chunk in chunks {
            for (lane, &s) in lanes.iter_mut().zip(chunk) {
                add(lane, s);
            }
        }
        for (lane, &s) in lanes.iter_mut().zip(rest) {
            add(lane, s);
        }
        for (a, o) in out[..M].iter_mut().enumerate() {
            *o = combine([lanes[0][a], lanes[1][a], lanes[2][a], lanes[3][a]]);
        }
    }
    match m {
        1 => fixed::<1>(weights, tiles, out),
        2 => fixed::<2>(weights, tiles, out),
        3 => fixed::<3>(weights, tiles, out),
        4 => fixed::<4>(weights, tiles, out),
        5 => fixed::<5>(weights, tiles, out),
        6 => fixed::<6>(weights, tiles, out),
        7 => fixed::<7>(weights, tiles, out),
        8 => fixed::<8>(weights, tiles, out),
        _ => fixed::<9>(weights, tiles, out),
    }
}

/// How many updates a trace takes part in: it starts at 1 and survives each decay while it
/// stays at or above the threshold. Counted by the same multiplications the update does, so
/// the ring is never one generation short through rounding.
pub(crate) fn trace_lives(config: &LearnerConfig) -> usize {
    let decay = config.gamma * config.lambda;
    let mut e = 1.0f64;
    let mut lives = 1;
    while lives < MAX_TRACE_LIFE {
        e *= decay;
        if e < config.trace_threshold || e == 0.0 {
            break;
        }
        lives += 1;
    }
    lives
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::learning::learner_config::Hashing;

    /// A learner whose single variable has unit tiles, so the integers are tabular states
    /// (each state owns its 32 tiles); `bits` large enough that no two collide (checked).
    fn tabular(config: LearnerConfig, states: usize, actions: usize, seed: u64) -> Learner {
        let config = LearnerConfig {
            distance_width: 1.0,
            table_bits: 20,
            ..config
        };
        let mut l = Learner::new(&config, &[VarKind::Distance], actions, seed).unwrap();
        let mut seen = std::collections::BTreeSet::new();
        let mut tiles = [0u32; 32];
        for s in 0..states {
            l.coder.tiles(&[s as f64], &mut tiles);
            for t in tiles {
                assert!(
                    seen.insert(t),
                    "hash collision; the test needs tabular features"
                );
            }
        }
        l
    }

    fn q(l: &Learner, s: usize) -> Vec<f64> {
        let mut out = vec![0.0; l.n_actions()];
        l.q_values(&[s as f64], &mut out).unwrap();
        out
    }

    /// A chain 0 → 1 → … → K−1 → terminal, one action: reward `step` per move and `end` on
    /// leaving K−1. V(i) = step·(1 + γ + … + γ^{K−2−i}) + γ^{K−1−i}·end.
    #[test]
    fn chain_values_match_the_closed_form() {
        const K: usize = 6;
        for (gamma, lambda) in [(1.0, 0.2), (0.9, 0.2), (0.9, 0.0), (0.8, 0.9)] {
            let config = LearnerConfig {
                gamma,
                lambda,
                epsilon: 0.0,
                ..LearnerConfig::default()
            };
            let mut l = tabular(config.clone(), K, 1, 7);
            for _ in 0..400 {
                l.start_episode(&[0.0], None).unwrap();
                for s in 1..K {
                    l.step(config.step_reward, &[s as f64], None).unwrap();
                }
                l.end_episode(config.end_reward).unwrap();
            }
            for i in 0..K {
                let moves = K - 1 - i;
                let v = (0..moves)
                    .map(|k| config.step_reward * gamma.powi(k as i32))
                    .sum::<f64>()
                    + gamma.powi(moves as i32) * config.end_reward;
                let got = q(&l, i)[0];
                assert!(
                    (got - v).abs() < 1e-6,
                    "γ {gamma} λ {lambda} state {i}: {got} vs {v}"
                );
            }
        }
    }

    /// A deterministic 3×3 grid walk, cells `x + 3y`, from (0, 0) to the goal (2, 2).
    /// Action 0 moves right, 1 moves up (on an edge both move along it), so every step moves
    /// on and the start is never revisited: the only place a constant Φ enters is the first
    /// update of an episode, for whichever action is taken there. Entering a cell costs its
    /// `COST`; entering the goal ends the episode with +10. The optimal interior policy is
    /// up at (0,0), right at (0,1), up at (1,0), up at (1,1) (path cost 3 against ≥ 6).
    const COST: [f64; 9] = [0.0, 5.0, 1.0, 1.0, 1.0, 5.0, 4.0, 1.0, 0.0];
    const INTERIOR: [(usize, usize); 4] = [(0, 1), (1, 1), (3, 0), (4, 1)];

    fn grid(potential: Option<f64>, seed: u64, episodes: usize) -> Learner {
        let config = LearnerConfig {
            epsilon: 0.1,
            ..LearnerConfig::default()
        };
        let mut l = tabular(config, 9, 2, seed);
        let phi = potential.map(|c| [c, c]);
        let phi = phi.as_ref().map(|p| &p[..]);
        for _ in 0..episodes {
            let (mut x, mut y) = (0, 0);
            let mut a = l.start_episode(&[0.0], phi).unwrap();
            loop {
                let right = if a == 0 { x < 2 } else { y == 2 };
                if right {
                    x += 1
                } else {
                    y += 1
                }
                let cell = x + 3 * y;
                if cell == 8 {
                    break;
                }
                a = l.step(-COST[cell], &[cell as f64], phi).unwrap();
            }
            l.end_episode(10.0).unwrap();
        }
        l
    }

    #[test]
    fn zero_potentials_are_exactly_plain_sarsa() {
        let plain = grid(None, 3, 200);
        let advised = grid(Some(0.0), 3, 200);
        assert!(plain.weights.iter().any(|w| *w != 0.0));
        let bits = |l: &Learner| l.weights.iter().map(|w| w.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&plain), bits(&advised));
        assert_eq!(plain.rng, advised.rng);
    }

    #[test]
    fn constant_potential_keeps_the_optimal_greedy_policy() {
        for seed in [1, 2, 3] {
            let plain = grid(None, seed, 2000);
            for (cell, best) in INTERIOR {
                assert_eq!(
                    plain.greedy(&[cell as f64]).unwrap(),
                    best,
                    "plain, cell {cell}"
                );
            }
            for c in [2.0, -5.0, 40.0] {
                let shaped = grid(Some(c), seed, 2000);
                for (cell, best) in INTERIOR {
                    let got = shaped.greedy(&[cell as f64]).unwrap();
                    assert_eq!(got, best, "Φ = {c}, seed {seed}, cell {cell}");
                }
                // With γ = 1 a constant Φ adds c to the first update of each episode and
                // cancels on every later one: values at the start move by c, the policy not.
                let (p0, s0) = (q(&plain, 0), q(&shaped, 0));
                assert!(((s0[1] - p0[1]) - c).abs() < 0.5, "{p0:?} {s0:?}");
            }
        }
    }

    #[test]
    fn look_back_term_is_phi_now_minus_lp_over_gamma() {
        // λ = 0 and one state per step, so each update touches only (s_t, a_t): the shaping
        // term of each step can be read off the weights.
        let config = LearnerConfig {
            lambda: 0.0,
            gamma: 0.5,
            epsilon: 0.0,
            alpha: 1.0,
            ..LearnerConfig::default()
        };
        let mut l = tabular(config, 3, 1, 0);
        l.start_episode(&[0.0], Some(&[3.0])).unwrap();
        l.step(0.0, &[1.0], Some(&[5.0])).unwrap();
        // δ = 0 + 0.5·0 − 0 + Φ(s_0) − lp/γ = 3 − 0; α = 1 spreads it over the 32 tiles.
        assert!((q(&l, 0)[0] - 3.0).abs() < 1e-12);
        l.end_episode(1.0).unwrap();
        // Terminal: δ = 1 − Q(s_1) + Φ(s_1) − lp/γ = 1 − 0 + 5 − 3/0.5 = 0.
        assert!(q(&l, 1)[0].abs() < 1e-12);
        assert!(!l.in_episode() && l.live_traces() == 0);
    }

    #[test]
    fn traces_stay_sparse_and_bounded() {
        let config = LearnerConfig::default();
        let mut l = Learner::takeaway(&config, 3, 5).unwrap();
        // γλ = 0.2 and threshold 0.01: a trace takes part in 3 updates (1, 0.2, 0.04).
        assert_eq!(trace_lives(&config), 3);
        let ring = l.traces.ring.len();
        let mut s = [0.0; 17];
        l.start_episode(&s, None).unwrap();
        for i in 0..200 {
            for (k, v) in s.iter_mut().enumerate() {
                // Some steps repeat the previous state, so replacing traces are exercised.
                *v = (((i / 2) * 7 + k * 13) % 40) as f64;
            }
            l.step(-1.0, &s, None).unwrap();
            assert!(l.traces.live <= 3);
            assert!(l.live_traces() <= 3 * 17 * 32);
            // Every live weight is indexed where it lives, and lives only there.
            let mut copy = l.traces.clone();
            assert!(copy.reindex());
            let trash = l.traces.trash();
            for (w, &p) in copy.pos.iter().enumerate().filter(|&(_, &p)| p != ABSENT) {
                assert_eq!(l.traces.pos[w], p);
                assert!(l.traces.is_live_at(w as u32, p as usize));
            }
            for (w, &p) in l
                .traces
                .pos
                .iter()
                .enumerate()
                .filter(|&(_, &p)| p != ABSENT)
            {
                if l.traces.is_live_at(w as u32, p as usize) {
                    assert_eq!(copy.pos[w], p, "weight {w}");
                }
            }
            assert!(copy.pos[trash as usize] == ABSENT);
        }
        assert_eq!(l.traces.ring.len(), ring);
        assert_eq!(l.weights[l.traces.trash() as usize], 0.0);
    }

    #[test]
    fn generations_match_per_weight_replacing_traces() {
        // Reference: Algorithm 1 with a dense trace per weight (O(table) per update).
        let config = LearnerConfig {
            lambda: 0.6,
            gamma: 0.9,
            epsilon: 0.3,
            table_bits: 6,
            ..LearnerConfig::default()
        };
        let mut l = Learner::new(&config, &[VarKind::Distance, VarKind::Angle], 3, 8).unwrap();
        let n = l.weights().len();
        let mut dense_w = vec![0.0; n];
        let mut dense_e = vec![0.0; n];
        let state = |i: usize| [((i * 37) % 23) as f64, ((i * 11) % 90) as f64];
        let mut a = l.start_episode(&state(0), None).unwrap();
        let mut tiles = vec![0u32; l.coder.active()];
        l.coder.tiles(&state(0), &mut tiles);
        for i in 1..300 {
            let s = state(i);
            let q_sa: f64 = tiles.iter().map(|&t| dense_w[t as usize * 3 + a]).sum();
            let next = l.step(-1.0, &s, None).unwrap();
            let mut q_next = 0.0;
            l.coder
                .visit(&s, |t| q_next += dense_w[t as usize * 3 + next]);
            let delta = -1.0 + 0.9 * q_next - q_sa;
            for &t in &tiles {
                dense_e[t as usize * 3 + a] = 1.0;
            }
            let step = config.alpha / tiles.len() as f64 * delta;
            for (w, e) in dense_w.iter_mut().zip(dense_e.iter_mut()) {
                *w += step * *e;
                *e *= 0.9 * 0.6;
                if *e < config.trace_threshold {
                    *e = 0.0;
                }
            }
            l.coder.tiles(&s, &mut tiles);
            a = next;
            for (x, y) in dense_w.iter().zip(l.weights()) {
                assert!((x - y).abs() < 1e-9, "step {i}: {x} vs {y}");
            }
        }
    }

    /// With collision-safe hashing no two tiles share a weight while the table has room, so
    /// the table size only relabels slots: two sizes learn bit for bit alike (which is why the
    /// default 2^16 checked table stands for keepaway's 2^20 one).
    #[test]
    fn a_collision_safe_learner_does_not_depend_on_the_table_size() {
        let learner = |bits| {
            let config = LearnerConfig {
                epsilon: 0.2,
                table_bits: bits,
                hashing: Hashing::CollisionSafe,
                ..LearnerConfig::default()
            };
            Learner::takeaway(&config, 2, 3).unwrap()
        };
        let (mut small, mut large) = (learner(13), learner(18));
        let state = |i: usize| -> [f64; 11] {
            std::array::from_fn(|k| ((i * 31 + k * 17) % 97) as f64 * 0.41)
        };
        for i in 0..400 {
            let s = state(i);
            let actions = if !small.in_episode() {
                (
                    small.start_episode(&s, None).unwrap(),
                    large.start_episode(&s, None).unwrap(),
                )
            } else if i % 23 == 0 {
                small.end_episode(10.0).unwrap();
                large.end_episode(10.0).unwrap();
                (0, 0)
            } else {
                (
                    small.step(-1.0, &s, None).unwrap(),
                    large.step(-1.0, &s, None).unwrap(),
                )
            };
            assert_eq!(actions.0, actions.1, "decision {i}");
        }
        for i in 0..100 {
            let (mut a, mut b) = ([0.0; 3], [0.0; 3]);
            small.q_values(&state(i), &mut a).unwrap();
            large.q_values(&state(i), &mut b).unwrap();
            assert_eq!(a.map(f64::to_bits), b.map(f64::to_bits), "state {i}");
        }
        let table = small.coder.collision_table().unwrap();
        assert_eq!(table.overflows(), 0);
        assert_eq!(table.used(), large.coder.collision_table().unwrap().used());
        // Plain hashing at the small size does share weights, and so learns otherwise.
        let config = LearnerConfig {
            epsilon: 0.2,
            table_bits: 13,
            hashing: Hashing::Plain,
            ..LearnerConfig::default()
        };
        let mut plain = Learner::takeaway(&config, 2, 3).unwrap();
        let mut slots = vec![0u32; plain.coder.active()];
        let mut seen = std::collections::BTreeSet::new();
        let mut tiles = 0;
        for i in 0..400 {
            plain.coder.tiles(&state(i), &mut slots);
            seen.extend(slots.iter().copied());
            tiles += slots.len();
        }
        assert!(seen.len() < table.used() && tiles > table.used());
    }

    #[test]
    fn misuse_is_an_error_not_a_panic() {
        let mut l = Learner::takeaway(&LearnerConfig::default(), 2, 0).unwrap();
        assert!(matches!(
            l.step(-1.0, &[0.0; 11], None),
            Err(LearnerError::NoEpisode { .. })
        ));
        assert!(matches!(
            l.start_episode(&[0.0; 10], None),
            Err(LearnerError::StateLength { got: 10, need: 11 })
        ));
        assert!(l.start_episode(&[0.0; 11], Some(&[1.0, 2.0])).is_err());
        let mut s = [0.0; 11];
        s[3] = f64::NAN;
        assert!(l.start_episode(&s, None).is_err());
        assert!(Learner::new(&LearnerConfig::default(), &[], 2, 0).is_err());
        assert!(Learner::new(&LearnerConfig::default(), &[VarKind::Angle], 10, 0).is_err());
    }

    #[test]
    fn same_seed_same_learning_different_seed_different_exploration() {
        let a = grid(None, 11, 50);
        let b = grid(None, 11, 50);
        let c = grid(None, 12, 50);
        assert_eq!(a, b);
        assert_ne!(a.rng, c.rng);
    }
}
