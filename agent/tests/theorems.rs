//! Proposition 1, Lemma 1 and Theorems 1 to 3 of the paper on random Takeaway states for
//! N = 1 to 8 with the built-in argument set, through the public engine API.

use aarl_agent::argumentation::bitset;
use aarl_agent::argumentation::features::Features;
use aarl_agent::argumentation::scene::Scene;
use aarl_agent::{ArgumentSet, Engine};
use aarl_protocol::{ArgumentBits, MAX_TAKERS};
use proptest::prelude::*;

/// N, then N+1 keepers, N takers and the ball on a 40 m x 40 m field. Coordinates are drawn
/// on a 0.5 m grid some of the time, so exact ties in the "argmin" premises occur too.
fn state() -> impl Strategy<Value = (usize, Scene)> {
    (1..=MAX_TAKERS, any::<bool>()).prop_flat_map(|(n, grid)| {
        let coord = move || {
            (-20.0f64..20.0).prop_map(move |x| if grid { (x * 2.0).round() / 2.0 } else { x })
        };
        let point = move || [coord(), coord()];
        (
            Just(n),
            prop::collection::vec(point(), n + 1),
            prop::collection::vec(point(), n),
            point(),
            any::<bool>(),
        )
            .prop_map(|(n, keepers, takers, ball, at_keeper)| {
                // The ball is usually at a keeper's feet in Takeaway.
                let ball = if at_keeper { keepers[0] } else { ball };
                (n, Scene::new(ball, &keepers, &takers).unwrap())
            })
    })
}

struct Case {
    engine: Engine,
    per_taker: Vec<ArgumentBits>,
    union: ArgumentBits,
    grounded: ArgumentBits,
}

fn case(n: usize, scene: &Scene) -> Case {
    let mut engine = Engine::new(&ArgumentSet::builtin(), n).unwrap();
    let f = Features::new(scene);
    let per_taker: Vec<ArgumentBits> = (0..n).map(|t| engine.applicable(&f, t)).collect();
    let union = per_taker
        .iter()
        .fold(bitset::EMPTY, |a, b| bitset::or(&a, b));
    let grounded = *engine.decide(&union).grounded();
    Case {
        engine,
        per_taker,
        union,
        grounded,
    }
}

impl Case {
    /// `Arg_ij`: taker i's applicable arguments concluding action j.
    fn arg_ij(&self, i: usize, j: usize) -> Vec<usize> {
        let c = self.engine.candidates();
        bitset::iter(&self.per_taker[i])
            .filter(|&a| c.get(a).action.index() == j)
            .collect()
    }

    fn attacks(&self, a: usize, b: usize) -> bool {
        self.engine.attack_relation().attacks(a, b)
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2000))]

    #[test]
    fn applicable_arguments_stay_in_their_block((n, scene) in state()) {
        let c = case(n, &scene);
        for (t, bits) in c.per_taker.iter().enumerate() {
            prop_assert!(c.engine.check_bits(t, bits).is_ok());
            if n > 1 && !bitset::is_empty(bits) {
                prop_assert!(c.engine.check_bits((t + 1) % n, bits).is_err());
            }
        }
        // Someone is closest to the holder, and every keeper has a closest taker.
        prop_assert!(c.per_taker.iter().any(|b| bitset::iter(b).any(|a| c.engine.candidates().label(a) == "TK")));
    }

    /// Proposition 1: each Arg_ij is an admissible extension of the AF derived from the SCAF.
    #[test]
    fn proposition_1((n, scene) in state()) {
        let c = case(n, &scene);
        for i in 0..n {
            for j in 0..=n {
                let s = c.arg_ij(i, j);
                for &a in &s {
                    for &b in &s {
                        prop_assert!(!c.attacks(a, b), "Arg_ij not conflict-free");
                    }
                    for attacker in bitset::iter(&c.union).filter(|&x| c.attacks(x, a)) {
                        prop_assert!(s.iter().any(|&d| c.attacks(d, attacker)), "Arg_ij does not defend");
                    }
                }
            }
        }
    }

    /// Lemma 1 and Theorems 1 and 2: a non-empty grounded extension recommends something to
    /// some taker, at most one action per taker and each action to at most one taker.
    #[test]
    fn lemma_1_theorems_1_2((n, scene) in state()) {
        let c = case(n, &scene);
        let cands = c.engine.candidates();
        prop_assert!(bitset::iter(&c.grounded).all(|a| bitset::contains(&c.union, a)));
        let d = c.engine.decision();
        if !bitset::is_empty(&c.grounded) {
            prop_assert!((0..n).any(|i| d.recommended(i).is_some()));
        }
        for i in 0..n {
            let actions: Vec<_> = bitset::iter(&c.grounded).filter(|&a| cands.get(a).taker == i).map(|a| cands.get(a).action).collect();
            prop_assert!(actions.windows(2).all(|w| w[0] == w[1]), "taker {} gets {:?}", i, actions);
            prop_assert_eq!(d.recommended(i), actions.first().copied());
        }
        for j in 0..=n {
            let takers: Vec<_> = bitset::iter(&c.grounded).filter(|&a| cands.get(a).action.index() == j).map(|a| cands.get(a).taker).collect();
            prop_assert!(takers.windows(2).all(|w| w[0] == w[1]), "action {} to takers {:?}", j, takers);
        }
        // Eq. 1 follows the recommendation.
        let mut phi = vec![0.0; n + 1];
        for i in 0..n {
            d.potentials(i, &mut phi);
            let expected: Vec<f64> = (0..=n).map(|j| if d.recommended(i).map(|a| a.index()) == Some(j) { 2.0 } else { 0.0 }).collect();
            prop_assert_eq!(&phi, &expected);
        }
    }

    /// Theorem 3, in the form that holds for audiences given as ranked tiers (the paper's):
    /// for a taker with grounded arguments, any of its applicable arguments promoting a higher
    /// value than its best grounded one is defeated by a teammate's grounded argument for the
    /// same action. So the recommendation promotes the taker's highest achievable value
    /// unless a teammate has been given that action (the paper's literal statement omits
    /// this case; see `theorem_3_literal_counterexample`).
    #[test]
    fn theorem_3((n, scene) in state()) {
        let c = case(n, &scene);
        let cands = c.engine.candidates();
        let set = ArgumentSet::builtin();
        let aud = &set.audience;
        let defeats = c.engine.defeat_relation();
        for i in 0..n {
            let mine: Vec<usize> = bitset::iter(&c.grounded).filter(|&a| cands.get(a).taker == i).collect();
            let Some(best) = mine.iter().map(|&a| cands.get(a).value.unwrap()).reduce(|x, y| if aud.prefers(y, x) { y } else { x }) else {
                continue;
            };
            let mut claimed_by_teammate = false;
            for b in bitset::iter(&c.per_taker[i]) {
                let vb = cands.get(b).value.unwrap();
                if aud.prefers(vb, best) {
                    let by_teammate = bitset::iter(&c.grounded).any(|d| {
                        cands.get(d).taker != i && cands.get(d).action == cands.get(b).action && defeats.attacks(d, b)
                    });
                    prop_assert!(by_teammate, "taker {} settles for a lower value without a teammate taking its action", i);
                    claimed_by_teammate = true;
                }
            }
            if !claimed_by_teammate {
                // The paper's statement: some grounded argument promotes a maximal achievable value.
                let achievable: Vec<usize> = bitset::iter(&c.per_taker[i]).map(|a| cands.get(a).value.unwrap()).collect();
                prop_assert!(mine.iter().any(|&a| aud.is_maximal_among(cands.get(a).value.unwrap(), achievable.iter().copied())));
            }
        }
    }
}

/// The paper's Theorem 3 read literally ("if G ∩ Arg_i ≠ ∅, some A ∈ G promotes v_max^i")
/// fails in about 0.3% of random 3-Takeaway states (found by a seeded search; never for
/// N = 2): here T1's best value VO (O(3)) loses to T3's A(3) (VA) for the same action, and
/// T1 is recommended F(4) (VF). The proof overlooks that G may defend T1's lower argument by
/// defeating the higher one through a teammate. `theorem_3` above checks the corrected form.
#[test]
fn theorem_3_literal_counterexample() {
    let keepers = [[8.0, -18.0], [5.0, -14.5], [-18.0, -4.5], [18.0, 6.5]];
    let takers = [[0.0, 18.5], [-2.0, -11.0], [4.5, 19.0]];
    let scene = Scene::new(keepers[0], &keepers, &takers).unwrap();
    let c = case(3, &scene);
    let cands = c.engine.candidates();
    let names = |bits: &ArgumentBits| {
        bitset::iter(bits)
            .map(|a| cands.qualified_name(a))
            .collect::<Vec<_>>()
    };
    assert_eq!(names(&c.per_taker[0]), ["T1:O(3)", "T1:F(3)", "T1:F(4)"]);
    assert_eq!(
        names(&c.grounded),
        [
            "T1:F(4)", "T2:TK", "T3:O(3)", "T3:F(3)", "T3:A(3)", "T3:C(3)"
        ]
    );
    let (t3a3, t1o3) = (
        cands.find(2, "A(3)").unwrap(),
        cands.find(0, "O(3)").unwrap(),
    );
    assert!(c.engine.defeat_relation().attacks(t3a3, t1o3));
    assert_eq!(
        c.engine.decision().recommended(0),
        Some(aarl_protocol::TakerAction::MarkKeeper(4))
    );
}
