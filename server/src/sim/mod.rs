//! The simulation core: no I/O and no clock. [`world::World`] holds the whole state and steps
//! one 100 ms cycle in the order of the testbed spec §7.2: rcssserver [`physics`] and
//! [`commands`], the keepaway framework's [`skills`] over one shared per-cycle [`prediction`],
//! hand-coded [`keepers`] and [`takers`], the keepaway [`referee`], and what a taker
//! [`observe`]s; what the hand-coded players know ([`perception`]). Constants in [`params`],
//! settings in [`config`], seeded streams in [`rng`].

pub mod commands;
pub mod config;
pub mod geom;
pub mod keepers;
pub mod observe;
pub mod params;
pub mod perception;
pub mod physics;
pub mod prediction;
pub mod referee;
pub mod rng;
pub mod skills;
pub mod takers;
pub mod world;
