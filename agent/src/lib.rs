//! The aarl learning taker as a library: the argumentation engine (AF, VAF, SCAF/VSCAF,
//! grounded extension, the potential of Eq. 1), the Takeaway argument set as data, and the
//! independent SARSA(λ) learners with look-back advice. No I/O on the hot path; the
//! `aarl-taker` binary and the in-process transport drive it.

pub mod af;
pub mod argset;
pub mod arguments;
pub mod bitset;
pub mod checkpoint;
pub mod engine;
pub mod explain;
pub mod features;
pub mod formats;
pub mod learner_config;
pub mod potential;
pub mod process;
pub mod run_file;
pub mod sarsa;
pub mod scaf;
pub mod scene;
pub mod shaping;
pub mod state_vector;
pub mod strategy;
pub mod taker;
pub mod tile_coding;
pub mod vaf;

pub use argset::{ArgSetError, ArgumentSet};
pub use engine::{Decision, Engine, EngineError};
pub use learner_config::LearnerConfig;
pub use sarsa::{Learner, LearnerError};
pub use strategy::Strategy;
pub use taker::{Exchange, Taker, TakerDecision, TakerSetup};
