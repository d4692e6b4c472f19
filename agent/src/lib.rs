//! The aarl learning taker as a library, in two halves that the folders keep apart:
//!
//! - [`argumentation`]: the engine (AF, VAF, SCAF/VSCAF, grounded extension, the potential of
//!   Eq. 1), the Takeaway argument set as data, the scene and features it reads, `aarl
//!   explain` and the ICCMA/ASPARTIX file formats. It knows nothing of reinforcement learning.
//! - [`learning`]: tile coding, the state vector of Table 1, SARSA(λ) with look-back advice,
//!   the shaping potentials and checkpoints.
//!
//! On top: [`taker`] (one decision, observation to action message, for every transport; the
//! [`Strategy`] says which halves it uses), [`run_file`] and [`process`] (the `aarl-taker`
//! process over iceoryx2), [`resume`] (a taker's half of a run checkpoint). No I/O on the
//! decision path.

pub mod argumentation;
pub mod channel;
pub mod learning;
pub mod process;
pub mod resume;
pub mod run_file;
pub mod taker;

pub use aarl_protocol::Strategy;
pub use argumentation::argset::{ArgSetError, ArgumentSet};
pub use argumentation::engine::{Decision, Engine, EngineError};
pub use learning::learner_config::LearnerConfig;
pub use learning::sarsa::{Learner, LearnerError};
pub use taker::{Exchange, Taker, TakerSetup};
