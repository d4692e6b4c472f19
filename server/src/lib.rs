//! The aarl field server as a library: an rcssserver-faithful simulation of N-Takeaway with
//! the keepaway framework's hand-coded keepers and takers. No I/O, no clock, except in
//! [`standalone`] and [`episodes`], which drive and record a run.
//!
//! - [`World`] holds the whole state (serde) and [`World::step`] advances one 100 ms cycle in
//!   the order of the testbed spec §7.2; [`World::observe`] fills a taker's
//!   [`aarl_protocol::Observation`], exact or quantised per observer (§7.7).
//! - Constants: [`Params`] with the `v15-takeaway` (default) and `classic` profiles and a
//!   `noiseless` switch. Stamina is not modelled: keepaway switches it off (§1.6, §7.5).
//! - Randomness: one master seed, separate streams for physics noise, resets, tie-breaks and
//!   agents ([`rng`]); the fixed update order replaces rcssserver's per-cycle shuffle.
//! - Policies: hand-coded keepers ([`keepers`], §2.3), the framework's hand-coded takers and
//!   the execution of learning takers' macro actions ([`takers`], §2.4, §3.2), built on the
//!   framework's skills ([`skills`]) and one shared per-cycle prediction ([`prediction`]).
//!
//! Standalone run (keepaway takers): `aarl-server --standalone --takers 3 --hours 5 --seed 1
//! --out DIR` writes `DIR/episodes.csv` and `DIR/summary.json`.

pub mod commands;
pub mod config;
pub mod episodes;
pub mod geom;
pub mod keepers;
pub mod observe;
pub mod params;
pub mod physics;
pub mod prediction;
pub mod referee;
pub mod rng;
pub mod run_file;
pub mod serve;
pub mod session;
pub mod shm_link;
pub mod skills;
pub mod standalone;
pub mod takers;
pub mod world;

pub use config::{ActionError, ConfigError, ObservationMode, TakerControl, WorldConfig};
pub use params::{Params, Profile};
pub use world::{EpisodeRecord, World};
