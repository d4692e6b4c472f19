//! Sta-specific cooperative argumentation frameworks (Definitions 1 and 2).
//!
//! Whether one candidate attacks another depends only on the two candidates (their agents
//! and conclusions), and whether the attack survives the simplification only on their
//! values, so both relations are fixed over `Arg*` and computed once. The SCAF, VSCAF and
//! simplified AF⁻ of a state are then the sub-frameworks induced by the union of the takers'
//! applicable arguments.

use crate::argumentation::af::BitAf;
use crate::argumentation::arguments::Candidates;
use crate::argumentation::vaf::Audience;

/// Definition 1 over `Arg*`: `(A, B)` iff A and B belong to different agents and have the
/// same conclusion, or belong to one agent and have different conclusions.
pub fn attacks(candidates: &Candidates) -> BitAf {
    let mut af = BitAf::new(candidates.len());
    for (a, ca) in candidates.iter().enumerate() {
        for (b, cb) in candidates.iter().enumerate() {
            let same_agent = ca.taker == cb.taker;
            let same_conclusion = ca.action == cb.action;
            if same_agent != same_conclusion {
                af.add(a, b);
            }
        }
    }
    af
}

/// The simplification of the VAF derived from the VSCAF (Definition 2): the attacks of
/// `attacks` whose target's value is not preferred to the attacker's.
pub fn defeats(candidates: &Candidates, attacks: &BitAf, audience: &Audience) -> BitAf {
    let mut af = BitAf::new(candidates.len());
    for a in 0..candidates.len() {
        for b in crate::argumentation::bitset::iter(attacks.attacked_by(a)) {
            if audience.keeps_attack(candidates.get(a).value, candidates.get(b).value) {
                af.add(a, b);
            }
        }
    }
    af
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::argumentation::argset::ArgumentSet;

    #[test]
    fn attacks_are_symmetric_and_irreflexive() {
        let set = ArgumentSet::builtin();
        let c = Candidates::new(&set, 3);
        let att = attacks(&c);
        for a in 0..c.len() {
            assert!(!att.attacks(a, a));
            for b in 0..c.len() {
                assert_eq!(att.attacks(a, b), att.attacks(b, a));
            }
        }
        // T1 TK attacks T1 A(2) (same agent, different conclusion) and T2 TK (other agent,
        // same conclusion), not T2 A(2).
        let (t1tk, t1a2, t2tk, t2a2) = (
            c.find(0, "TK").unwrap(),
            c.find(0, "A(2)").unwrap(),
            c.find(1, "TK").unwrap(),
            c.find(1, "A(2)").unwrap(),
        );
        assert!(att.attacks(t1tk, t1a2) && att.attacks(t1tk, t2tk) && !att.attacks(t1tk, t2a2));
        let def = defeats(&c, &att, &set.audience);
        assert!(def.attacks(t1tk, t1a2) && !def.attacks(t1a2, t1tk));
    }
}
