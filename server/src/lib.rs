//! The aarl field server as a library: an rcssserver-faithful simulation of N-Takeaway with
//! the keepaway framework's hand-coded keepers and takers. [`sim`] is the simulation core (no
//! I/O, no clock); [`run`] drives it: the session loop shared by every transport, the
//! `aarl-server` process, standalone runs and `episodes.csv`.
//!
//! - [`World`] holds the whole state (serde) and [`World::step`] advances one 100 ms cycle in
//!   the order of the testbed spec §7.2; [`World::observe`] fills a taker's
//!   [`aarl_protocol::Observation`], exact or quantised per observer (§7.7).
//! - Constants: [`Params`] with the `v15-takeaway` (default) and `classic` profiles and a
//!   `noiseless` switch. Stamina is not modelled: keepaway switches it off (§1.6, §7.5).
//! - Randomness: one master seed, separate streams for physics noise, resets, tie-breaks and
//!   agents ([`sim::rng`]); the fixed update order replaces rcssserver's per-cycle shuffle.
//! - Policies: hand-coded keepers ([`sim::keepers`], §2.3), the framework's hand-coded takers and
//!   the execution of learning takers' macro actions ([`sim::takers`], §2.4, §3.2), built on the
//!   framework's skills ([`sim::skills`]) and one shared per-cycle prediction ([`sim::prediction`]).
//!
//! Standalone run (keepaway takers): `aarl-server --standalone --takers 3 --hours 5 --seed 1
//! --out DIR` writes `DIR/episodes.csv` and `DIR/summary.json`.

pub mod run;
pub mod sim;

pub use sim::config::{ActionError, ConfigError, ObservationMode, TakerControl, WorldConfig};
pub use sim::params::{Params, Profile};
pub use sim::world::{EpisodeRecord, World};
