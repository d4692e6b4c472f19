//! The independent learners (paper section 3): tile coding over the state vector of Table 1,
//! SARSA(λ) with replacing traces and look-back advice, the potential functions it can be
//! advised by ([`shaping`]), its settings and checkpoints.

pub mod checkpoint;
pub mod learner_config;
pub mod sarsa;
pub mod shaping;
pub mod state_vector;
pub mod tile_coding;
