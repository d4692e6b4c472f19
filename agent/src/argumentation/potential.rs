//! The potential Φ of Eq. 1, seen by one taker: `c` for the action the grounded extension
//! recommends to it, 0 for every other action (and for all actions when it gets no
//! recommendation). The grounded extension holds at most one action per taker (Theorem 1),
//! and "its" arguments are what Eq. 1's `∃A ∈ G, con(A) = a_j` refers to for that taker: a
//! teammate's recommendation (by Theorem 2 a different action) is not advice to this taker.

use aarl_protocol::TakerAction;

/// `c` of Eq. 1 in the paper's experiments (section 5).
pub const DEFAULT_C: f64 = 2.0;

/// Φ(s, action) for a taker whose recommended action is `recommended`.
pub fn phi(recommended: Option<TakerAction>, action: TakerAction, c: f64) -> f64 {
    if recommended == Some(action) { c } else { 0.0 }
}

/// Φ(s, a) for every action, indexed by [`TakerAction::index`]; `out.len()` is the number of
/// actions (N+1).
pub fn fill(recommended: Option<TakerAction>, c: f64, out: &mut [f64]) {
    out.fill(0.0);
    if let Some(a) = recommended
        && let Some(slot) = out.get_mut(a.index())
    {
        *slot = c;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn eq1() {
        let mut out = [9.0; 4];
        fill(Some(TakerAction::MarkKeeper(3)), 2.0, &mut out);
        assert_eq!(out, [0.0, 0.0, 2.0, 0.0]);
        fill(None, 2.0, &mut out);
        assert_eq!(out, [0.0; 4]);
        assert_eq!(
            phi(Some(TakerAction::TackleBall), TakerAction::TackleBall, 2.0),
            2.0
        );
        assert_eq!(
            phi(
                Some(TakerAction::TackleBall),
                TakerAction::MarkKeeper(2),
                2.0
            ),
            0.0
        );
    }
}
