//! Driving the simulation: the run loop over a [`session::TakerLink`] (the same for every
//! transport), the `aarl-server` process over iceoryx2 or Zenoh ([`serve`], [`ports_link`]), the run's
//! `config.toml` as the server reads it ([`run_file`]), standalone runs with the framework's
//! takers ([`standalone`]) and `episodes.csv` ([`episodes`]), and what the players did ([`diagnostics`]). This half does the I/O.

pub mod checkpoint;
pub mod diagnostics;
pub mod episodes;
pub mod ports_link;
pub mod replay;
pub mod run_file;
pub mod serve;
pub mod session;
pub mod standalone;
