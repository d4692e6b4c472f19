//! The paper's worked example (Examples 2 and 3, Fig. 2 and 3) through `explain`.
//!
//! Layout (metres; the paper gives only a sketch): the holder K1 is keeper 2 at (0, 0) with
//! the ball at (0.5, 0); K2 is keeper 3 at (12, 0), K3 keeper 1 at (12, 4), so the keeper ids
//! and ranks differ. T1 at (7, 0.8) is closest to K1 and, seen from K1, 6.5 degrees off K2
//! and 11.9 off K3; T2 at (11, 7) is 32.5 degrees off K2 and 14.1 off K3. Hence no keeper is
//! open (min angles 6.5 and 11.9 < 15) or far (K2 is 5.1 m from T1, K3 3.2 m from T2), T1 has
//! the smallest angles to K2 and K3 and is closest to K2 (5.1 m against 7.1 m), T2 is
//! closest to K3 (3.2 m against 5.9 m).

use aarl_agent::ArgumentSet;
use aarl_agent::argumentation::explain::{Explanation, Scenario};

const SCENARIO: &str = r#"{"keepers": [[12, 4], [0, 0], [12, 0]],
 "takers": [[7, 0.8], [11, 7]],
 "ball": [0.5, 0]}"#;

fn explain(set: &ArgumentSet) -> Explanation {
    let scene = Scenario::from_json(SCENARIO).unwrap().scene().unwrap();
    Explanation::new(&scene, set).unwrap()
}

fn pairs(list: &[[String; 2]]) -> Vec<(&str, &str)> {
    list.iter().map(|[a, b]| (a.as_str(), b.as_str())).collect()
}

#[test]
fn examples_2_and_3() {
    let e = explain(&ArgumentSet::builtin());
    assert_eq!(e.keeper_order, vec![2, 3, 1]);
    let applicable: Vec<(&str, Vec<&str>)> = e
        .applicable
        .0
        .iter()
        .map(|(t, a)| (t.as_str(), a.iter().map(String::as_str).collect()))
        .collect();
    assert_eq!(
        applicable,
        vec![
            ("T1", vec!["TK", "A(2)", "A(3)", "C(2)"]),
            ("T2", vec!["C(3)"])
        ]
    );

    // Definition 1 by hand: within T1, TK/A(2)/A(3)/C(2) pairwise with different conclusions
    // (TK-A(2), TK-A(3), TK-C(2), A(2)-A(3), A(3)-C(2); A(2) and C(2) agree), plus
    // T1A(3)-T2C(3) across agents; each mutual: 2 x 6 = 12.
    let mut expected_attacks = vec![
        ("T1:TK", "T1:A(2)"),
        ("T1:TK", "T1:A(3)"),
        ("T1:TK", "T1:C(2)"),
        ("T1:A(2)", "T1:A(3)"),
        ("T1:A(3)", "T1:C(2)"),
        ("T1:A(3)", "T2:C(3)"),
    ];
    expected_attacks.extend(expected_attacks.clone().into_iter().map(|(a, b)| (b, a)));
    let mut attacks = pairs(&e.attacks);
    attacks.sort();
    expected_attacks.sort();
    assert_eq!(attacks.len(), 12);
    assert_eq!(attacks, expected_attacks);

    // VT > VA = VC removes exactly the three attacks on T1TK (Fig. 3).
    let defeats = pairs(&e.defeats);
    let removed: Vec<_> = attacks
        .iter()
        .filter(|a| !defeats.contains(a))
        .copied()
        .collect();
    assert_eq!(
        removed,
        vec![
            ("T1:A(2)", "T1:TK"),
            ("T1:A(3)", "T1:TK"),
            ("T1:C(2)", "T1:TK")
        ]
    );
    assert_eq!(defeats.len(), 9);

    assert_eq!(e.grounded, vec!["T1:TK", "T2:C(3)"]);
    let rec: Vec<(&str, &str)> = e
        .recommended
        .0
        .iter()
        .map(|(t, a)| (t.as_str(), a.as_str()))
        .collect();
    assert_eq!(rec, vec![("T1", "TackleBall"), ("T2", "MarkKeeper(3)")]);
    let t1: Vec<(&str, f64)> = e.potential.0[0]
        .1
        .0
        .iter()
        .map(|(a, v)| (a.as_str(), *v))
        .collect();
    assert_eq!(
        t1,
        vec![
            ("TackleBall", 2.0),
            ("MarkKeeper(2)", 0.0),
            ("MarkKeeper(3)", 0.0)
        ]
    );
    let t2: Vec<f64> = e.potential.0[1].1.0.iter().map(|(_, v)| *v).collect();
    assert_eq!(t2, vec![0.0, 0.0, 2.0]);

    let json: serde_json::Value = serde_json::from_str(&e.to_json()).unwrap();
    assert_eq!(json["grounded"], serde_json::json!(["T1:TK", "T2:C(3)"]));
    assert_eq!(json["recommended"]["T2"], "MarkKeeper(3)");
    assert_eq!(json["potential"]["T1"]["TackleBall"], 2.0);
    let text = e.to_json();
    let keys: Vec<&str> = text
        .lines()
        .filter(|l| l.starts_with("  \""))
        .filter_map(|l| l.trim().split('"').nth(1))
        .collect();
    assert_eq!(
        keys,
        [
            "keeper_order",
            "applicable",
            "attacks",
            "defeats",
            "grounded",
            "recommended",
            "potential"
        ]
    );

    let dot = e.to_dot();
    assert!(dot.starts_with("digraph"));
    assert!(dot.contains("\"T1:TK\" [label=\"T1TK\", style=filled"));
    assert!(dot.contains("\"T2:C(3)\" [label=\"T2C(3)\", style=filled"));
    assert!(dot.contains("\"T1:A(2)\" [label=\"T1A(2)\"];"));
    assert!(dot.contains("\"T1:TK\" -> \"T1:A(2)\";"));
    assert!(dot.contains("\"T1:A(3)\" -> \"T2:C(3)\" [dir=both];"));
    // 9 defeats: 3 one-way from T1TK, 3 mutual pairs drawn once each.
    assert_eq!(dot.matches(" -> ").count(), 6);
}

#[test]
fn without_values_the_grounded_extension_is_empty() {
    let valueless: String = aarl_agent::argumentation::argset::BUILTIN_TOML
        .lines()
        .filter(|l| {
            !l.starts_with("value") && !l.starts_with("tiers") && !l.starts_with("[values]")
        })
        .map(|l| format!("{l}\n"))
        .collect();
    let set = ArgumentSet::from_toml_str(&valueless, "valueless.toml").unwrap();
    assert!(set.values.is_empty());
    let e = explain(&set);
    assert_eq!(e.attacks.len(), 12);
    assert_eq!(e.defeats, e.attacks);
    assert!(e.grounded.is_empty());
    assert!(e.recommended.0.is_empty());
    assert!(
        e.potential
            .0
            .iter()
            .all(|(_, row)| row.0.iter().all(|(_, v)| *v == 0.0))
    );
}
