//! The aarl learning taker as a library: the argumentation engine (AF, VAF, SCAF/VSCAF,
//! grounded extension, the potential of Eq. 1), the Takeaway argument set as data, and the
//! independent SARSA(λ) learners with look-back advice. No I/O on the hot path; the
//! `aarl-taker` binary and the in-process transport drive it.

pub mod features;
pub mod scene;
