//! Argument sets as data: TOML files naming argument schemes (action, premise from the
//! predicate library with its thresholds, value), the value preference and `c` of Eq. 1.
//! The paper's set ships as `agent/argsets/gao-toni-2014.toml`. Validation errors carry the
//! file and line; bad input never panics.

use crate::argumentation::vaf::Audience;
use serde::Deserialize;
use std::collections::BTreeMap;
use std::ops::Range;
use std::path::Path;
use toml::Spanned;

/// The built-in argument set (paper Examples 1 and 3), a file users can copy and edit.
pub const BUILTIN_TOML: &str = include_str!("../../argsets/gao-toni-2014.toml");
const BUILTIN_ORIGIN: &str = "<built-in gao-toni-2014.toml>";

/// Largest per-taker candidate count at N = 8 so that `N * per_taker` indexes fit
/// [`crate::argumentation::bitset::CAPACITY`]: `tackle schemes + 8 * mark schemes <= 40`.
pub const MAX_PER_TAKER_AT_8: usize =
    crate::argumentation::bitset::CAPACITY / aarl_protocol::MAX_TAKERS;

/// What an argument scheme's conclusion is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ActionKind {
    /// `TackleBall`: one instance per taker.
    Tackle,
    /// `MarkKeeper(p)` for `p = 2..=N+1`: N instances per taker.
    Mark,
}

/// The predicate library (Example 1). "i = argmin" premises hold for every taker attaining
/// the minimum.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Premise {
    /// `i = argmin_t dist(K1, T_t)`.
    ClosestToHolder,
    /// `min_t ang(K_p, T_t) >= min_angle_deg` (vertex at K1).
    KeeperOpen { min_angle_deg: f64 },
    /// `min_t dist(K_p, T_t) >= min_distance_m`.
    KeeperFar { min_distance_m: f64 },
    /// `i = argmin_t ang(K_p, T_t)`.
    SmallestAngle,
    /// `i = argmin_t dist(K_p, T_t)`.
    ClosestToKeeper,
}

impl Premise {
    /// Whether the premise refers to a keeper `K_p`, so that it needs a `mark` action.
    pub fn needs_keeper(&self) -> bool {
        !matches!(self, Premise::ClosestToHolder)
    }
}

/// One argument scheme, e.g. `A`: MarkKeeper(p) IF i = argmin ang(K_p, T_t).
#[derive(Debug, Clone, PartialEq)]
pub struct Scheme {
    /// Short name used in displays: `TK`, or `A` shown as `A(2)`.
    pub name: String,
    pub action: ActionKind,
    pub premise: Premise,
    /// Index into [`ArgumentSet::values`]; `None` is incomparable with every value.
    pub value: Option<usize>,
}

/// A validated argument set.
#[derive(Debug, Clone, PartialEq)]
pub struct ArgumentSet {
    pub name: String,
    /// Where it came from, for messages.
    pub origin: String,
    pub schemes: Vec<Scheme>,
    /// Value names, in order of first mention.
    pub values: Vec<String>,
    pub audience: Audience,
    /// `c` of Eq. 1.
    pub c: f64,
}

/// An argument set that cannot be used.
#[derive(Debug, thiserror::Error)]
pub enum ArgSetError {
    #[error("{file}: {source}")]
    Io {
        file: String,
        source: std::io::Error,
    },
    #[error("{file}:{line}: {reason}")]
    Invalid {
        file: String,
        line: usize,
        reason: String,
    },
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawSet {
    name: Option<String>,
    #[allow(
        dead_code,
        reason = "accepted so argument files can document themselves"
    )]
    description: Option<String>,
    c: Option<Spanned<f64>>,
    #[serde(default)]
    argument: Vec<Spanned<RawArgument>>,
    values: Option<Spanned<RawValues>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawArgument {
    name: Spanned<String>,
    action: Spanned<String>,
    premise: Spanned<String>,
    value: Option<Spanned<String>>,
    min_angle_deg: Option<Spanned<f64>>,
    min_distance_m: Option<Spanned<f64>>,
    #[allow(
        dead_code,
        reason = "accepted so argument files can document themselves"
    )]
    description: Option<String>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawValues {
    /// Highest first; values in one tier are equal.
    tiers: Option<Vec<Spanned<Vec<Spanned<String>>>>>,
    /// `[a, b]`: a preferred to b.
    prefer: Option<Vec<Spanned<Vec<Spanned<String>>>>>,
}

impl ArgumentSet {
    /// The paper's set: thresholds 15 degrees and 10 m, `VT > VA = VC > VO > VF`, `c = 2`.
    pub fn builtin() -> ArgumentSet {
        // The shipped file is checked by a unit test; failing here would be a build defect.
        ArgumentSet::from_toml_str(BUILTIN_TOML, BUILTIN_ORIGIN)
            .expect("the built-in argument set is valid")
    }

    pub fn from_file(path: &Path) -> Result<ArgumentSet, ArgSetError> {
        let file = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|source| ArgSetError::Io {
            file: file.clone(),
            source,
        })?;
        ArgumentSet::from_toml_str(&text, &file)
    }

    /// Parses and validates `text`; `origin` names it in errors.
    pub fn from_toml_str(text: &str, origin: &str) -> Result<ArgumentSet, ArgSetError> {
        let fail = |span: Option<Range<usize>>, reason: String| ArgSetError::Invalid {
            file: origin.to_string(),
            line: span.map_or(1, |s| line_of(text, s.start)),
            reason,
        };
        let raw: RawSet =
            toml::from_str(text).map_err(|e| fail(e.span(), e.message().trim().to_string()))?;
        if raw.argument.is_empty() {
            return Err(fail(
                None,
                "no [[argument]] given; an argument set needs at least one".into(),
            ));
        }

        let mut values: Vec<String> = Vec::new();
        let mut value_id = |name: &str| match values.iter().position(|v| v == name) {
            Some(i) => i,
            None => {
                values.push(name.to_string());
                values.len() - 1
            }
        };

        let mut schemes = Vec::with_capacity(raw.argument.len());
        let mut names: BTreeMap<String, usize> = BTreeMap::new();
        let mut per_taker_at_8 = 0;
        for arg in &raw.argument {
            let (span, arg) = (arg.span(), arg.get_ref());
            let name = arg.name.get_ref();
            let valid_name = name.chars().next().is_some_and(|c| c.is_ascii_alphabetic())
                && name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_');
            if !valid_name {
                return Err(fail(
                    Some(arg.name.span()),
                    format!(
                        "argument name {name:?} must be a letter followed by letters, digits or _"
                    ),
                ));
            }
            if let Some(first) = names.insert(name.clone(), line_of(text, span.start)) {
                return Err(fail(
                    Some(arg.name.span()),
                    format!("argument name {name:?} already used on line {first}"),
                ));
            }
            let action = match arg.action.get_ref().as_str() {
                "tackle" => ActionKind::Tackle,
                "mark" => ActionKind::Mark,
                other => {
                    return Err(fail(
                        Some(arg.action.span()),
                        format!("unknown action {other:?}; expected \"tackle\" or \"mark\""),
                    ));
                }
            };
            let premise = premise(arg)
                .map_err(|(s, reason)| fail(Some(s.unwrap_or(span.clone())), reason))?;
            if premise.needs_keeper() && action == ActionKind::Tackle {
                return Err(fail(
                    Some(arg.premise.span()),
                    format!(
                        "premise {:?} refers to a keeper K_p: use action = \"mark\"",
                        arg.premise.get_ref()
                    ),
                ));
            }
            per_taker_at_8 += match action {
                ActionKind::Tackle => 1,
                ActionKind::Mark => aarl_protocol::MAX_TAKERS,
            };
            if per_taker_at_8 > MAX_PER_TAKER_AT_8 {
                return Err(fail(
                    Some(span),
                    format!(
                        "too many arguments: with 8 takers each taker would have {per_taker_at_8} candidates, \
                         at most {MAX_PER_TAKER_AT_8} fit the wire format (a tackle scheme counts 1, a mark scheme 8)"
                    ),
                ));
            }
            let value = arg.value.as_ref().map(|v| value_id(v.get_ref()));
            schemes.push(Scheme {
                name: name.clone(),
                action,
                premise,
                value,
            });
        }
        let promoted = values.len();

        let mut pairs: Vec<(usize, usize)> = Vec::new();
        let mut pair_spans: Vec<Range<usize>> = Vec::new();
        if let Some(vals) = &raw.values {
            let known = |v: &Spanned<String>| match values.iter().position(|n| n == v.get_ref()) {
                Some(i) if i < promoted => Ok(i),
                _ => Err(fail(
                    Some(v.span()),
                    format!("value {:?} is promoted by no argument", v.get_ref()),
                )),
            };
            let mut tier_of: Vec<Option<usize>> = vec![None; promoted];
            let mut tiers: Vec<Vec<usize>> = Vec::new();
            for (t, tier) in vals.get_ref().tiers.iter().flatten().enumerate() {
                let mut ids = Vec::new();
                for v in tier.get_ref() {
                    let id = known(v)?;
                    if let Some(first) = tier_of[id] {
                        return Err(fail(
                            Some(v.span()),
                            format!("value {:?} already in tier {}", v.get_ref(), first + 1),
                        ));
                    }
                    tier_of[id] = Some(t);
                    ids.push(id);
                }
                for hi in tiers.iter().flatten() {
                    for &lo in &ids {
                        pairs.push((*hi, lo));
                        pair_spans.push(tier.span());
                    }
                }
                tiers.push(ids);
            }
            for pair in vals.get_ref().prefer.iter().flatten() {
                let [a, b] = pair.get_ref().as_slice() else {
                    return Err(fail(
                        Some(pair.span()),
                        "a preference is a pair [\"preferred\", \"less preferred\"]".into(),
                    ));
                };
                pairs.push((known(a)?, known(b)?));
                pair_spans.push(pair.span());
            }
        }
        let audience = Audience::from_pairs(promoted, &pairs).map_err(|e| {
            let (a, b) = pairs[e.pair];
            fail(
                Some(pair_spans[e.pair].clone()),
                format!(
                    "preference cycle: {:?} > {:?} but {:?} is also preferred to {:?}",
                    values[a], values[b], values[b], values[a]
                ),
            )
        })?;

        let c = match &raw.c {
            Some(c) if !(c.get_ref().is_finite() && *c.get_ref() > 0.0) => {
                return Err(fail(
                    Some(c.span()),
                    format!("c = {} must be a positive number", c.get_ref()),
                ));
            }
            Some(c) => *c.get_ref(),
            None => crate::argumentation::potential::DEFAULT_C,
        };
        Ok(ArgumentSet {
            name: raw.name.unwrap_or_else(|| origin.to_string()),
            origin: origin.to_string(),
            schemes,
            values,
            audience,
            c,
        })
    }

    /// Value id of a name.
    pub fn value_id(&self, name: &str) -> Option<usize> {
        self.values.iter().position(|v| v == name)
    }
}

/// The premise of one raw argument, checking its parameters.
fn premise(arg: &RawArgument) -> Result<Premise, (Option<Range<usize>>, String)> {
    let kind = arg.premise.get_ref().as_str();
    let angle = |required: bool| -> Result<f64, (Option<Range<usize>>, String)> {
        match (&arg.min_angle_deg, required) {
            (Some(a), true) if (0.0..=180.0).contains(a.get_ref()) => Ok(*a.get_ref()),
            (Some(a), true) => Err((
                Some(a.span()),
                format!("min_angle_deg = {} must be within 0 to 180", a.get_ref()),
            )),
            (None, true) => Err((
                Some(arg.premise.span()),
                format!("premise {kind:?} needs min_angle_deg"),
            )),
            (Some(a), false) => Err((
                Some(a.span()),
                format!("premise {kind:?} takes no min_angle_deg"),
            )),
            (None, false) => Ok(0.0),
        }
    };
    let distance = |required: bool| -> Result<f64, (Option<Range<usize>>, String)> {
        match (&arg.min_distance_m, required) {
            (Some(d), true) if d.get_ref().is_finite() && *d.get_ref() >= 0.0 => Ok(*d.get_ref()),
            (Some(d), true) => Err((
                Some(d.span()),
                format!("min_distance_m = {} must be a distance >= 0", d.get_ref()),
            )),
            (None, true) => Err((
                Some(arg.premise.span()),
                format!("premise {kind:?} needs min_distance_m"),
            )),
            (Some(d), false) => Err((
                Some(d.span()),
                format!("premise {kind:?} takes no min_distance_m"),
            )),
            (None, false) => Ok(0.0),
        }
    };
    let premise = match kind {
        "closest_to_holder" => Premise::ClosestToHolder,
        "keeper_open" => Premise::KeeperOpen {
            min_angle_deg: angle(true)?,
        },
        "keeper_far" => Premise::KeeperFar {
            min_distance_m: distance(true)?,
        },
        "smallest_angle" => Premise::SmallestAngle,
        "closest_to_keeper" => Premise::ClosestToKeeper,
        other => {
            return Err((
                Some(arg.premise.span()),
                format!(
                    "unknown premise {other:?}; the library has closest_to_holder, keeper_open, keeper_far, \
                     smallest_angle, closest_to_keeper"
                ),
            ));
        }
    };
    // Parameters that the chosen premise does not take are errors, not silently ignored.
    if !matches!(premise, Premise::KeeperOpen { .. }) {
        angle(false)?;
    }
    if !matches!(premise, Premise::KeeperFar { .. }) {
        distance(false)?;
    }
    Ok(premise)
}

use aarl_protocol::line_of;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn builtin_is_the_papers_set() {
        let set = ArgumentSet::builtin();
        let names: Vec<&str> = set.schemes.iter().map(|s| s.name.as_str()).collect();
        assert_eq!(names, ["TK", "O", "F", "A", "C"]);
        assert_eq!(
            set.schemes[1].premise,
            Premise::KeeperOpen {
                min_angle_deg: 15.0
            }
        );
        assert_eq!(
            set.schemes[2].premise,
            Premise::KeeperFar {
                min_distance_m: 10.0
            }
        );
        assert_eq!(set.c, 2.0);
        let v = |n: &str| set.value_id(n).unwrap();
        let aud = &set.audience;
        assert!(aud.prefers(v("VT"), v("VA")) && aud.prefers(v("VT"), v("VF")));
        assert!(!aud.prefers(v("VA"), v("VC")) && !aud.prefers(v("VC"), v("VA")));
        assert!(aud.prefers(v("VC"), v("VO")) && aud.prefers(v("VO"), v("VF")));
    }

    const GOOD: &str = r#"
[[argument]]
name = "TK"
action = "tackle"
premise = "closest_to_holder"
value = "VT"

[[argument]]
name = "O"
action = "mark"
premise = "keeper_open"
min_angle_deg = 20
value = "VO"

[values]
prefer = [["VT", "VO"]]
"#;

    fn error_of(text: &str) -> String {
        ArgumentSet::from_toml_str(text, "bad.toml")
            .unwrap_err()
            .to_string()
    }

    #[test]
    fn pairs_integers_and_default_c() {
        let set = ArgumentSet::from_toml_str(GOOD, "good.toml").unwrap();
        assert_eq!(
            set.schemes[1].premise,
            Premise::KeeperOpen {
                min_angle_deg: 20.0
            }
        );
        assert_eq!(set.c, 2.0);
        assert!(set.audience.prefers(0, 1));
    }

    #[test]
    fn bad_inputs_name_file_and_line() {
        let cases: &[(&str, &str, &str)] = &[
            ("TK\"", "\"tackle\"", "bad.toml:3:"), // unterminated string: TOML syntax
            (
                "\"tackle\"",
                "\"run\"",
                "bad.toml:4: unknown action \"run\"",
            ),
            (
                "\"closest_to_holder\"",
                "\"nearest\"",
                "bad.toml:5: unknown premise \"nearest\"",
            ),
            (
                "min_angle_deg = 20",
                "",
                "bad.toml:11: premise \"keeper_open\" needs min_angle_deg",
            ),
            (
                "min_angle_deg = 20",
                "min_angle_deg = 200",
                "bad.toml:12: min_angle_deg = 200",
            ),
            (
                "min_angle_deg = 20",
                "min_angle_deg = 20\nmin_distance_m = 3",
                "takes no min_distance_m",
            ),
            (
                "min_angle_deg = 20",
                "min_angle_deg = 20\nthreshold = 3",
                "bad.toml:13: unknown field `threshold`",
            ),
            (
                "name = \"O\"",
                "name = \"TK\"",
                "bad.toml:9: argument name \"TK\" already used on line 2",
            ),
            (
                "name = \"O\"",
                "name = \"O(2)\"",
                "bad.toml:9: argument name \"O(2)\"",
            ),
            (
                "[[\"VT\", \"VO\"]]",
                "[[\"VT\", \"VX\"]]",
                "bad.toml:16: value \"VX\" is promoted by no argument",
            ),
            (
                "[[\"VT\", \"VO\"]]",
                "[[\"VT\", \"VO\"], [\"VO\", \"VT\"]]",
                "bad.toml:16: preference cycle",
            ),
            (
                "[[\"VT\", \"VO\"]]",
                "[[\"VT\", \"VO\", \"VT\"]]",
                "bad.toml:16: a preference is a pair",
            ),
            (
                "prefer = [[\"VT\", \"VO\"]]",
                "tiers = [[\"VT\"], [\"VO\", \"VT\"]]",
                "already in tier 1",
            ),
            (
                "action = \"tackle\"",
                "action = \"tackle\"\nc = 0",
                "unknown field `c`",
            ),
            ("\"keeper_open\"", "\"keeper_far\"", "needs min_distance_m"),
            (
                "\"closest_to_holder\"",
                "\"closest_to_keeper\"",
                "bad.toml:5: premise \"closest_to_keeper\" refers to a keeper",
            ),
        ];
        for (from, to, expected) in cases {
            let text = GOOD.replacen(from, to, 1);
            let err = error_of(&text);
            assert!(
                err.contains(expected),
                "{from} -> {to}: got {err:?}, expected {expected:?}"
            );
        }
        assert!(
            error_of(&format!("c = -1\n{GOOD}"))
                .starts_with("bad.toml:1: c = -1 must be a positive")
        );
        assert!(error_of("name = \"x\"\n").contains("no [[argument]]"));
        assert!(error_of("").contains("no [[argument]]"));
        let many = GOOD.replace("[values]\nprefer = [[\"VT\", \"VO\"]]", "")
            + &(0..5).map(|i| format!("[[argument]]\nname = \"M{i}\"\naction = \"mark\"\npremise = \"smallest_angle\"\n")).collect::<String>();
        assert!(error_of(&many).contains("too many arguments"));
        assert!(matches!(
            ArgumentSet::from_file(Path::new("/nonexistent/set.toml")),
            Err(ArgSetError::Io { .. })
        ));
    }

    #[test]
    fn tiers_and_pairs_combine_and_cycles_across_them_fail() {
        let text = GOOD.replace(
            "prefer = [[\"VT\", \"VO\"]]",
            "tiers = [[\"VO\"], [\"VT\"]]\nprefer = [[\"VT\", \"VO\"]]",
        );
        assert!(error_of(&text).contains("preference cycle"));
    }
}
