//! `aarl explain`: for one scenario, the applicable arguments of each taker, the SCAF's
//! attacks, the defeats of AF⁻, the grounded extension, the recommendations and Φ, in the
//! contract's JSON, or AF⁻ as Graphviz DOT (the paper's Fig. 3).

use crate::argumentation::argset::ArgumentSet;
use crate::argumentation::bitset;
use crate::argumentation::engine::{Engine, EngineError};
use crate::argumentation::features::Features;
use crate::argumentation::scene::{Point, Scene, SceneError};
use aarl_protocol::TakerAction;
use serde::Deserialize;
use serde::ser::{Serialize, SerializeMap, Serializer};
use std::fmt::Write as _;

/// The scenario file: positions in metres, ids in order.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    pub keepers: Vec<Point>,
    pub takers: Vec<Point>,
    pub ball: Point,
}

/// A scenario that cannot be explained.
#[derive(Debug, thiserror::Error)]
pub enum ScenarioError {
    #[error("{line}: {reason}")]
    Json { line: usize, reason: String },
    #[error("1: {0}")]
    Scene(#[from] SceneError),
}

impl Scenario {
    /// Parses the JSON scenario; the error's line is where serde_json stopped.
    pub fn from_json(text: &str) -> Result<Scenario, ScenarioError> {
        serde_json::from_str(text).map_err(|e| ScenarioError::Json {
            line: e.line().max(1),
            reason: strip_position(&e.to_string()),
        })
    }

    pub fn scene(&self) -> Result<Scene, SceneError> {
        Scene::new(self.ball, &self.keepers, &self.takers)
    }
}

/// serde_json appends " at line L column C"; the line is reported in front instead.
fn strip_position(msg: &str) -> String {
    match msg.rfind(" at line ") {
        Some(i) => msg[..i].to_string(),
        None => msg.to_string(),
    }
}

/// A JSON object whose keys keep their insertion order.
#[derive(Debug, Clone, PartialEq)]
pub struct Ordered<V>(pub Vec<(String, V)>);

impl<V: Serialize> Serialize for Ordered<V> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut map = s.serialize_map(Some(self.0.len()))?;
        for (k, v) in &self.0 {
            map.serialize_entry(k, v)?;
        }
        map.end()
    }
}

/// Everything `aarl explain` prints, in the contract's field order.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Explanation {
    /// Keeper ids (1-based) by distance to the ball; the first is K1.
    pub keeper_order: Vec<usize>,
    pub applicable: Ordered<Vec<String>>,
    pub attacks: Vec<[String; 2]>,
    pub defeats: Vec<[String; 2]>,
    pub grounded: Vec<String>,
    pub recommended: Ordered<String>,
    pub potential: Ordered<Ordered<f64>>,
    /// [`crate::Decision::digest`] of the grounded extension, as the takers report it in
    /// their action messages (not part of the printed explanation).
    #[serde(skip)]
    pub digest: u64,
}

impl Explanation {
    /// The decision of takers that all see `scene` (the exact state).
    pub fn new(scene: &Scene, set: &ArgumentSet) -> Result<Explanation, EngineError> {
        Explanation::exchanged(&vec![*scene; scene.n()], set)
    }

    /// The decision of takers that exchange their arguments, taker `t` seeing `views[t]`: each
    /// contributes the arguments applicable in its own view, and all build the same SCAF from
    /// their union. The keeper order is the first taker's.
    pub fn exchanged(views: &[Scene], set: &ArgumentSet) -> Result<Explanation, EngineError> {
        let n = views.len();
        let mut engine = Engine::new(set, n)?;
        let per_taker: Vec<_> = views
            .iter()
            .enumerate()
            .map(|(t, v)| engine.applicable(&Features::new(v), t))
            .collect();
        let f = Features::new(&views[0]);
        let union = per_taker
            .iter()
            .fold(bitset::EMPTY, |acc, b| bitset::or(&acc, b));
        let decision = engine.decide(&union).clone();
        let cands = engine.candidates();
        let name = |i: usize| cands.qualified_name(i);
        let pairs = |rel: &crate::argumentation::af::BitAf| {
            let mut out = Vec::new();
            for a in bitset::iter(&union) {
                for b in bitset::iter(&bitset::and(rel.attacked_by(a), &union)) {
                    out.push([name(a), name(b)]);
                }
            }
            out
        };
        let mut actions = vec![0.0; TakerAction::count(n)];
        Ok(Explanation {
            keeper_order: f.keeper_order[..=n].iter().map(|k| k + 1).collect(),
            applicable: Ordered(
                per_taker
                    .iter()
                    .enumerate()
                    .map(|(t, bits)| {
                        (
                            format!("T{}", t + 1),
                            bitset::iter(bits)
                                .map(|i| cands.label(i).to_string())
                                .collect(),
                        )
                    })
                    .collect(),
            ),
            attacks: pairs(engine.attack_relation()),
            defeats: pairs(engine.defeat_relation()),
            grounded: bitset::iter(decision.grounded()).map(name).collect(),
            recommended: Ordered(
                (0..n)
                    .filter_map(|t| {
                        decision
                            .recommended(t)
                            .map(|a| (format!("T{}", t + 1), a.to_string()))
                    })
                    .collect(),
            ),
            digest: decision.digest(),
            potential: Ordered(
                (0..n)
                    .map(|t| {
                        decision.potentials(t, &mut actions);
                        let row = actions
                            .iter()
                            .enumerate()
                            .map(|(i, &v)| (TakerAction::from_index(i).to_string(), v));
                        (format!("T{}", t + 1), Ordered(row.collect()))
                    })
                    .collect(),
            ),
        })
    }

    /// One top-level field per line, each value compact: readable, and still one JSON value.
    pub fn to_json(&self) -> String {
        use serde_json::to_string as compact;
        let fields = [
            ("keeper_order", compact(&self.keeper_order)),
            ("applicable", compact(&self.applicable)),
            ("attacks", compact(&self.attacks)),
            ("defeats", compact(&self.defeats)),
            ("grounded", compact(&self.grounded)),
            ("recommended", compact(&self.recommended)),
            ("potential", compact(&self.potential)),
        ];
        // Serialising strings, numbers and maps of them cannot fail.
        let body: Vec<String> = fields
            .into_iter()
            .map(|(k, v)| format!("  \"{k}\": {}", v.unwrap_or_default()))
            .collect();
        format!("{{\n{}\n}}", body.join(",\n"))
    }

    /// AF⁻ as Graphviz DOT: one cluster per taker, grounded arguments filled, a mutual defeat
    /// drawn as one double-headed edge (as in the paper's figures).
    pub fn to_dot(&self) -> String {
        let mut s = String::from(
            "digraph simplified_af {\n  rankdir=LR;\n  node [shape=ellipse, fontname=\"Helvetica\"];\n",
        );
        for (taker, args) in &self.applicable.0 {
            let _ = writeln!(
                s,
                "  subgraph \"cluster_{taker}\" {{\n    label=\"{taker}\";"
            );
            for a in args {
                let id = format!("{taker}:{a}");
                let style = if self.grounded.contains(&id) {
                    ", style=filled, fillcolor=\"#9be39b\", penwidth=2"
                } else {
                    ""
                };
                let _ = writeln!(s, "    \"{id}\" [label=\"{taker}{a}\"{style}];");
            }
            s.push_str("  }\n");
        }
        for [a, b] in &self.defeats {
            let back = self.defeats.iter().any(|[x, y]| x == b && y == a);
            if back && a > b {
                continue;
            }
            let dir = if back { " [dir=both]" } else { "" };
            let _ = writeln!(s, "  \"{a}\" -> \"{b}\"{dir};");
        }
        s.push_str("}\n");
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scenario_errors_carry_lines() {
        let e =
            Scenario::from_json("{\"keepers\": [[0,0]],\n \"takers\": [[1,1]],\n \"bal\": [0,0]}")
                .unwrap_err();
        assert!(matches!(e, ScenarioError::Json { line: 3, .. }), "{e}");
        assert!(e.to_string().contains("unknown field `bal`"), "{e}");
        let e = Scenario::from_json("{\"keepers\": [[0,0]], \"takers\": [[1,1]], \"ball\": [0]}")
            .unwrap_err();
        assert!(e.to_string().starts_with("1: "), "{e}");
        let s = Scenario::from_json("{\"keepers\": [[0,0]], \"takers\": [[1,1]], \"ball\": [0,0]}")
            .unwrap();
        assert!(matches!(s.scene(), Err(SceneError::Keepers { .. })));
    }
}
