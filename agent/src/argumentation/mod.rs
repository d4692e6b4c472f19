//! The argumentation engine of AARL (paper sections 2 and 4): what a taker sees ([`scene`],
//! [`features`]), its candidate and applicable arguments ([`argset`], [`arguments`]), the
//! frameworks ([`af`], [`vaf`], [`scaf`] over [`bitset`]s), one decision ([`engine`]) and the
//! potential Φ of Eq. 1 ([`potential`]); plus [`explain`] and the file [`formats`] of `aarl
//! explain` and `aarl grounded`. Nothing here imports the learning half.

pub mod af;
pub mod argset;
pub mod arguments;
pub mod bitset;
pub mod engine;
pub mod explain;
pub mod features;
pub mod formats;
pub mod potential;
pub mod scaf;
pub mod scene;
pub mod vaf;
