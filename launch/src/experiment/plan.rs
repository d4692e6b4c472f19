//! What an experiment runs: a preset or a TOML file expanded into series (one learning curve
//! each: a strategy at N takers with one assignment of the swept parameters) and their seeded
//! runs. The presets are TOML files too (`launch/assets/experiments/`), parsed by the same code,
//! so a user can copy one and edit it.

use aarl_agent::Strategy;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use toml::{Spanned, Table, Value};

/// The strategy compared against every other one in the report.
pub const REFERENCE_STRATEGY: &str = "aarl";
/// `[run]` keys that the experiment sets per run through `aarl run` flags.
const RUN_FLAG_KEYS: [&str; 6] = ["takers", "strategy", "seed", "hours", "transport", "out"];

const FIG4_2: &str = include_str!("../../assets/experiments/fig4-2.toml");
const FIG4_3: &str = include_str!("../../assets/experiments/fig4-3.toml");
const COMMS: &str = include_str!("../../assets/experiments/comms.toml");

#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Preset {
    /// Fig. 4, upper panel: 2-Takeaway.
    #[value(name = "fig4-2")]
    Fig4Two,
    /// Fig. 4, lower panel: 3-Takeaway.
    #[value(name = "fig4-3")]
    Fig4Three,
    /// Lossy argument exchange: loss x fallback, against no messages and SARSA (3-Takeaway).
    #[value(name = "comms")]
    Comms,
}

impl Preset {
    pub fn name(self) -> &'static str {
        match self {
            Preset::Fig4Two => "fig4-2",
            Preset::Fig4Three => "fig4-3",
            Preset::Comms => "comms",
        }
    }

    fn text(self) -> &'static str {
        match self {
            Preset::Fig4Two => FIG4_2,
            Preset::Fig4Three => FIG4_3,
            Preset::Comms => COMMS,
        }
    }
}

pub use crate::run::Transport;

/// A level a learner's curve has to reach: seconds of mean episode duration, or the level of
/// another strategy of the same panel (e.g. the hand-coded takers).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum Threshold {
    Seconds(f64),
    Strategy(String),
}

/// Command-line values that replace the file's.
#[derive(Debug, Clone, Copy, Default)]
pub struct Overrides {
    pub runs: Option<u32>,
    pub hours: Option<f64>,
    pub transport: Option<Transport>,
}

/// The fully expanded experiment.
#[derive(Debug, Clone, Serialize)]
pub struct Plan {
    pub name: String,
    /// Where it came from: `preset fig4-2` or the config file's path.
    pub source: String,
    pub runs: u32,
    pub base_seed: u64,
    pub hours: f64,
    pub fixed_hours: f64,
    pub bin_hours: f64,
    pub final_fraction: f64,
    pub transport: Option<Transport>,
    pub thresholds: Vec<Threshold>,
    pub series: Vec<Series>,
}

/// One learning curve: all runs of one strategy at N takers with one assignment of swept values.
#[derive(Debug, Clone, Serialize)]
pub struct Series {
    pub strategy: String,
    pub takers: u32,
    /// The swept values, e.g. `learner.c=1`; empty when nothing is swept for this series.
    pub variant: String,
    pub hours: f64,
    pub learning: bool,
    /// Written to each run's `config-in.toml`.
    pub config: Table,
    /// Folder (relative to the experiment folder) holding this series' run folders.
    #[serde(skip)]
    pub folder: PathBuf,
}

impl Series {
    /// How the series is named in tables and legends.
    pub fn label(&self) -> String {
        if self.variant.is_empty() {
            self.strategy.clone()
        } else {
            format!("{} [{}]", self.strategy, self.variant)
        }
    }
}

/// One run of a series. Run `index` of every series uses seed `base_seed + index` (common random
/// numbers: strategies are compared on the same seeds).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RunSpec {
    pub series: usize,
    pub index: u32,
    pub seed: u64,
    /// Relative to the experiment folder: `[variant/]<strategy>-<N>t-s<seed>`.
    pub dir: PathBuf,
}

#[derive(Debug, thiserror::Error)]
pub enum PlanError {
    #[error("{file}: {source}")]
    Read {
        file: String,
        source: std::io::Error,
    },
    #[error("{file}:{line}: {message}")]
    At {
        file: String,
        line: usize,
        message: String,
    },
    #[error("{0}")]
    Invalid(String),
}

impl Plan {
    pub fn from_preset(preset: Preset, overrides: Overrides) -> Result<Plan, PlanError> {
        parse(
            preset.text(),
            &format!("preset {}", preset.name()),
            preset.name(),
            overrides,
        )
    }

    pub fn from_file(path: &Path, overrides: Overrides) -> Result<Plan, PlanError> {
        let file = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|source| PlanError::Read {
            file: file.clone(),
            source,
        })?;
        let stem = path
            .file_stem()
            .map_or("experiment".into(), |s| s.to_string_lossy());
        parse(&text, &file, &stem, overrides)
    }

    /// Every run, series by series, seeds in order.
    pub fn runs(&self) -> Vec<RunSpec> {
        let mut out = Vec::with_capacity(self.series.len() * self.runs as usize);
        for (i, series) in self.series.iter().enumerate() {
            for index in 0..self.runs {
                let seed = self.base_seed + u64::from(index);
                let name = format!("{}-{}t-s{seed}", series.strategy, series.takers);
                out.push(RunSpec {
                    series: i,
                    index,
                    seed,
                    dir: series.folder.join(name),
                });
            }
        }
        out
    }

    /// The distinct taker counts, in the order the file gives them (one plot panel each).
    pub fn taker_counts(&self) -> Vec<u32> {
        let mut out: Vec<u32> = Vec::new();
        for s in &self.series {
            if !out.contains(&s.takers) {
                out.push(s.takers);
            }
        }
        out
    }
}

#[derive(Debug, Deserialize)]
#[serde(untagged)]
enum OneOrMany<T> {
    One(T),
    Many(Vec<T>),
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct File {
    name: Option<String>,
    takers: Option<Spanned<OneOrMany<i64>>>,
    strategies: Option<Spanned<Vec<Spanned<String>>>>,
    runs: Option<Spanned<i64>>,
    base_seed: Option<Spanned<i64>>,
    hours: Option<Spanned<f64>>,
    fixed_hours: Option<Spanned<f64>>,
    bin_hours: Option<Spanned<f64>>,
    final_fraction: Option<Spanned<f64>>,
    transport: Option<Transport>,
    thresholds: Option<Vec<Spanned<Threshold>>>,
    run: Option<Spanned<Table>>,
    sweep: Option<BTreeMap<String, Spanned<Value>>>,
    sweep_strategies: Option<Spanned<Vec<Spanned<String>>>>,
    extra: Option<Vec<Spanned<Extra>>>,
}

/// `[[extra]]`: one more series beside the sweep's, e.g. a reference with one setting changed
/// (`variant` names it; `run` is merged over the experiment's `[run]`, key by key).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct Extra {
    strategy: Spanned<String>,
    variant: String,
    #[serde(default)]
    run: Table,
}

/// `over` merged into `base`: tables key by key, any other value replaced.
fn merge(base: &mut Table, over: &Table) {
    for (k, v) in over {
        match (base.get_mut(k), v) {
            (Some(Value::Table(b)), Value::Table(o)) => merge(b, o),
            _ => {
                base.insert(k.clone(), v.clone());
            }
        }
    }
}

/// Reports problems at their line in the file.
struct Source<'a> {
    file: &'a str,
    text: &'a str,
}

impl Source<'_> {
    fn line(&self, offset: usize) -> usize {
        aarl_protocol::line_of(self.text, offset)
    }

    fn at(&self, span: std::ops::Range<usize>, message: impl Into<String>) -> PlanError {
        PlanError::At {
            file: self.file.into(),
            line: self.line(span.start),
            message: message.into(),
        }
    }
}

fn parse(text: &str, file: &str, default_name: &str, ov: Overrides) -> Result<Plan, PlanError> {
    let src = Source { file, text };
    let f: File = toml::from_str(text).map_err(|e| PlanError::At {
        file: file.into(),
        line: e.span().map_or(1, |s| src.line(s.start)),
        message: e.message().trim().to_string(),
    })?;

    let takers: Vec<u32> = match &f.takers {
        None => vec![2],
        Some(t) => {
            let values = match t.get_ref() {
                OneOrMany::One(n) => vec![*n],
                OneOrMany::Many(v) => v.clone(),
            };
            let max = aarl_protocol::MAX_TAKERS as i64;
            if values.is_empty() {
                return Err(src.at(t.span(), "`takers` is empty"));
            }
            let mut out = Vec::new();
            for n in values {
                if !(1..=max).contains(&n) {
                    return Err(src.at(t.span(), format!("takers must be 1 to {max}, not {n}")));
                }
                if out.contains(&(n as u32)) {
                    return Err(src.at(t.span(), format!("takers {n} is listed twice")));
                }
                out.push(n as u32);
            }
            out
        }
    };

    let strategies: Vec<String> = match &f.strategies {
        None => vec!["aarl".into(), "sarsa".into(), "hand-coded".into()],
        Some(list) => {
            if list.get_ref().is_empty() {
                return Err(src.at(list.span(), "`strategies` is empty"));
            }
            let mut out: Vec<String> = Vec::new();
            for s in list.get_ref() {
                check_strategy(&src, s)?;
                if out.contains(s.get_ref()) {
                    return Err(src.at(
                        s.span(),
                        format!("strategy `{}` is listed twice", s.get_ref()),
                    ));
                }
                out.push(s.get_ref().clone());
            }
            out
        }
    };

    let runs = match (ov.runs, &f.runs) {
        (Some(0), _) => return Err(PlanError::Invalid("--runs must be at least 1".into())),
        (Some(r), _) => r,
        (None, None) => 30,
        (None, Some(r)) => match u32::try_from(*r.get_ref()) {
            Ok(n) if n >= 1 => n,
            _ => return Err(src.at(r.span(), "`runs` must be at least 1")),
        },
    };
    let base_seed = match &f.base_seed {
        None => 1,
        Some(s) => u64::try_from(*s.get_ref())
            .map_err(|_| src.at(s.span(), "`base_seed` must not be negative"))?,
    };

    let hours = match ov.hours {
        Some(h) if !(h.is_finite() && h > 0.0) => {
            return Err(PlanError::Invalid(format!(
                "--hours must be positive, not {h}"
            )));
        }
        Some(h) => h,
        None => positive(&src, f.hours.as_ref(), "hours")?.unwrap_or(20.0),
    };
    let fixed_hours = positive(&src, f.fixed_hours.as_ref(), "fixed_hours")?
        .unwrap_or(hours)
        .min(hours);
    let final_fraction =
        positive(&src, f.final_fraction.as_ref(), "final_fraction")?.unwrap_or(0.1);
    if final_fraction > 1.0 {
        let span = f.final_fraction.as_ref().map_or(0..0, Spanned::span);
        return Err(src.at(span, "`final_fraction` must be at most 1"));
    }

    let config = match &f.run {
        None => Table::new(),
        Some(t) => {
            if let Some(key) = RUN_FLAG_KEYS.iter().find(|k| t.get_ref().contains_key(**k)) {
                return Err(src.at(
                    t.span(),
                    format!("`{key}` is set by the experiment for every run; give it at the top level, not in [run]"),
                ));
            }
            t.get_ref().clone()
        }
    };

    let sweep_only: Option<Vec<String>> = match &f.sweep_strategies {
        None => None,
        Some(list) => {
            let mut out = Vec::new();
            for s in list.get_ref() {
                if !strategies.contains(s.get_ref()) {
                    return Err(src.at(
                        s.span(),
                        format!(
                            "`{}` in sweep_strategies is not one of this experiment's strategies",
                            s.get_ref()
                        ),
                    ));
                }
                out.push(s.get_ref().clone());
            }
            Some(out)
        }
    };

    let axes = sweep_axes(&src, f.sweep.as_ref())?;
    let variants = variants(&axes);

    let mut series = Vec::new();
    for &n in &takers {
        for strategy in &strategies {
            let learning = strategy
                .parse::<Strategy>()
                .is_ok_and(Strategy::is_learning);
            let swept = sweep_only
                .as_ref()
                .is_none_or(|only| only.contains(strategy));
            let assignments: &[Vec<(usize, usize)>] = if swept && !axes.is_empty() {
                &variants
            } else {
                &[]
            };
            if assignments.is_empty() {
                let h = if learning { hours } else { fixed_hours };
                series.push(Series {
                    strategy: strategy.clone(),
                    takers: n,
                    variant: String::new(),
                    hours: h,
                    learning,
                    config: config.clone(),
                    folder: PathBuf::new(),
                });
                continue;
            }
            for assignment in assignments {
                let mut cfg = config.clone();
                let mut h = if learning { hours } else { fixed_hours };
                let mut parts = Vec::new();
                for &(axis, value) in assignment {
                    let a = &axes[axis];
                    let v = &a.values[value];
                    parts.push(format!("{}={}", a.key, show(v)));
                    if a.key == "hours" {
                        h = v
                            .as_float()
                            .or_else(|| v.as_integer().map(|i| i as f64))
                            .unwrap_or(h);
                        if !learning {
                            h = h.min(fixed_hours);
                        }
                    } else {
                        set_path(&mut cfg, &a.key)
                            .map_err(|m| src.at(a.span.clone(), m))?
                            .clone_from(v);
                    }
                }
                let variant = parts.join(",");
                let folder = PathBuf::from(slug(&variant));
                series.push(Series {
                    strategy: strategy.clone(),
                    takers: n,
                    variant,
                    hours: h,
                    learning,
                    config: cfg,
                    folder,
                });
            }
        }
    }

    for extra in f.extra.iter().flatten() {
        let e = extra.get_ref();
        check_strategy(&src, &e.strategy)?;
        if e.variant.trim().is_empty() {
            return Err(src.at(extra.span(), "an [[extra]] series needs a `variant` name"));
        }
        if let Some(key) = RUN_FLAG_KEYS.iter().find(|k| e.run.contains_key(**k)) {
            return Err(src.at(
                extra.span(),
                format!("`{key}` is set by the experiment; it cannot differ in [[extra]]"),
            ));
        }
        let strategy = e.strategy.get_ref().clone();
        let learning = strategy
            .parse::<Strategy>()
            .is_ok_and(Strategy::is_learning);
        let mut cfg = config.clone();
        merge(&mut cfg, &e.run);
        for &n in &takers {
            if series
                .iter()
                .any(|s: &Series| s.strategy == strategy && s.variant == e.variant && s.takers == n)
            {
                return Err(src.at(
                    extra.span(),
                    format!("series `{strategy} [{}]` is given twice", e.variant),
                ));
            }
            series.push(Series {
                strategy: strategy.clone(),
                takers: n,
                variant: e.variant.clone(),
                hours: if learning { hours } else { fixed_hours },
                learning,
                config: cfg.clone(),
                folder: PathBuf::from(slug(&e.variant)),
            });
        }
    }

    let max_hours = series.iter().map(|s| s.hours).fold(0.0, f64::max);
    let bin_hours = positive(&src, f.bin_hours.as_ref(), "bin_hours")?.unwrap_or(max_hours / 40.0);

    let mut thresholds = Vec::new();
    for t in f.thresholds.unwrap_or_default() {
        match t.get_ref() {
            Threshold::Seconds(s) if !(s.is_finite() && *s > 0.0) => {
                return Err(src.at(t.span(), "a threshold in seconds must be positive"));
            }
            Threshold::Strategy(s) if !strategies.contains(s) => {
                return Err(src.at(
                    t.span(),
                    format!("threshold `{s}` names no strategy of this experiment (give seconds or a strategy)"),
                ));
            }
            _ => thresholds.push(t.into_inner()),
        }
    }

    Ok(Plan {
        name: f.name.unwrap_or_else(|| default_name.to_string()),
        source: file.to_string(),
        runs,
        base_seed,
        hours,
        fixed_hours,
        bin_hours,
        final_fraction,
        transport: ov.transport.or(f.transport),
        thresholds,
        series,
    })
}

fn check_strategy(src: &Source<'_>, s: &Spanned<String>) -> Result<(), PlanError> {
    if s.get_ref().parse::<Strategy>().is_ok() {
        Ok(())
    } else {
        Err(src.at(
            s.span(),
            format!(
                "unknown strategy `{}` (expected one of: {})",
                s.get_ref(),
                Strategy::NAMES.join(", ")
            ),
        ))
    }
}

fn positive(
    src: &Source<'_>,
    v: Option<&Spanned<f64>>,
    key: &str,
) -> Result<Option<f64>, PlanError> {
    match v {
        None => Ok(None),
        Some(v) if v.get_ref().is_finite() && *v.get_ref() > 0.0 => Ok(Some(*v.get_ref())),
        Some(v) => Err(src.at(
            v.span(),
            format!("`{key}` must be positive, not {}", v.get_ref()),
        )),
    }
}

/// One swept parameter: a dotted path into the run config (or `hours`) and its values.
#[derive(Debug)]
struct Axis {
    key: String,
    values: Vec<Value>,
    span: std::ops::Range<usize>,
}

/// `[sweep]` entries are lists of values; nested tables (`learner.c = [..]` written as a dotted
/// key) name the path to the parameter. Keys come out sorted, so variants are deterministic.
fn sweep_axes(
    src: &Source<'_>,
    sweep: Option<&BTreeMap<String, Spanned<Value>>>,
) -> Result<Vec<Axis>, PlanError> {
    let mut axes = Vec::new();
    for (key, value) in sweep.into_iter().flatten() {
        flatten(src, key.clone(), value.get_ref(), value.span(), &mut axes)?;
    }
    Ok(axes)
}

fn flatten(
    src: &Source<'_>,
    key: String,
    value: &Value,
    span: std::ops::Range<usize>,
    out: &mut Vec<Axis>,
) -> Result<(), PlanError> {
    match value {
        Value::Array(values) if values.is_empty() => {
            Err(src.at(span, format!("sweep `{key}` has no values")))
        }
        Value::Array(values) => {
            if RUN_FLAG_KEYS.contains(&key.as_str()) && key != "hours" {
                return Err(src.at(
                    span,
                    format!(
                        "`{key}` cannot be swept here; list its values at the top level of the file"
                    ),
                ));
            }
            if key == "hours"
                && !values.iter().all(|v| {
                    v.as_float().is_some_and(|h| h > 0.0) || v.as_integer().is_some_and(|h| h > 0)
                })
            {
                return Err(src.at(span, "swept `hours` must be positive numbers"));
            }
            out.push(Axis {
                key,
                values: values.clone(),
                span,
            });
            Ok(())
        }
        Value::Table(t) => {
            for (k, v) in t {
                flatten(src, format!("{key}.{k}"), v, span.clone(), out)?;
            }
            Ok(())
        }
        _ => Err(src.at(
            span,
            format!("sweep `{key}` must be a list of values, e.g. `{key} = [1, 2]`"),
        )),
    }
}

/// The Cartesian product of the axes, as (axis, value index) pairs; the last axis varies fastest.
fn variants(axes: &[Axis]) -> Vec<Vec<(usize, usize)>> {
    let mut out: Vec<Vec<(usize, usize)>> = vec![Vec::new()];
    for (a, axis) in axes.iter().enumerate() {
        out = out
            .into_iter()
            .flat_map(|prefix| {
                (0..axis.values.len()).map(move |v| {
                    let mut next = prefix.clone();
                    next.push((a, v));
                    next
                })
            })
            .collect();
    }
    out
}

/// The slot for a dotted path in a run config, creating tables on the way.
fn set_path<'t>(table: &'t mut Table, path: &str) -> Result<&'t mut Value, String> {
    let mut parts = path.split('.').peekable();
    let mut current = table;
    while let Some(part) = parts.next() {
        if parts.peek().is_none() {
            return Ok(current.entry(part).or_insert(Value::Boolean(false)));
        }
        let next = current
            .entry(part)
            .or_insert_with(|| Value::Table(Table::new()));
        current = match next {
            Value::Table(t) => t,
            _ => return Err(format!("sweep `{path}`: `{part}` in [run] is not a table")),
        };
    }
    Err(format!("sweep key `{path}` is empty"))
}

fn show(v: &Value) -> String {
    match v {
        Value::String(s) => s.clone(),
        other => other.to_string(),
    }
}

/// A folder name for a variant: keeps letters, digits and `.=,-_`.
fn slug(variant: &str) -> String {
    variant
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || ".=,-_".contains(c) {
                c
            } else {
                '_'
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    // The other shipped experiment files (the presets' are in the module above).
    const BASELINES: &str = include_str!("../../assets/experiments/baselines.toml");
    const TABLES: &str = include_str!("../../assets/experiments/tables.toml");
    const TABLES_4T: &str = include_str!("../../assets/experiments/tables-4t.toml");
    const HASHING: &str = include_str!("../../assets/experiments/hashing.toml");
    const SAFE_4T: &str = include_str!("../../assets/experiments/safe-4t.toml");
    const COMMS_SAFE: &str = include_str!("../../assets/experiments/comms-safe.toml");
    const ABLATION_C: &str = include_str!("../../assets/experiments/ablation-c.toml");
    const ABLATION_SIMULATOR: &str =
        include_str!("../../assets/experiments/ablation-simulator.toml");

    fn plan(text: &str) -> Result<Plan, PlanError> {
        parse(text, "exp.toml", "exp", Overrides::default())
    }

    fn error(text: &str) -> String {
        plan(text).expect_err("should be rejected").to_string()
    }

    #[test]
    fn presets_reproduce_fig4() {
        for (preset, takers) in [(Preset::Fig4Two, 2), (Preset::Fig4Three, 3)] {
            let p = Plan::from_preset(preset, Overrides::default()).unwrap();
            assert_eq!(p.name, preset.name());
            assert_eq!(p.runs, 30);
            let names: Vec<_> = p.series.iter().map(|s| s.strategy.as_str()).collect();
            assert_eq!(names, ["aarl", "sarsa", "hand-coded"]);
            assert!(p.series.iter().all(|s| s.takers == takers));
            assert_eq!(p.runs().len(), 90);
            assert_eq!(p.thresholds, [Threshold::Strategy("hand-coded".into())]);
            assert_eq!((p.hours, p.fixed_hours, p.bin_hours), (20.0, 2.0, 0.5));
            let small = Overrides {
                runs: Some(2),
                hours: Some(0.05),
                transport: None,
            };
            let p = Plan::from_preset(preset, small).unwrap();
            assert_eq!(p.runs().len(), 6);
            assert!(p.series.iter().all(|s| s.hours == 0.05));
        }
    }

    #[test]
    fn shipped_example_files_parse() {
        let p = parse(
            BASELINES,
            "baselines.toml",
            "baselines",
            Overrides::default(),
        )
        .unwrap();
        assert_eq!(p.taker_counts(), [2, 3, 4]);
        assert_eq!(p.series.len(), 21);
        let p = parse(
            ABLATION_C,
            "ablation-c.toml",
            "ablation-c",
            Overrides::default(),
        )
        .unwrap();
        let labels: Vec<_> = p.series.iter().map(Series::label).collect();
        assert_eq!(
            labels,
            [
                "aarl [c=0.5]",
                "aarl [c=1.0]",
                "aarl [c=2.0]",
                "aarl [c=4.0]",
                "sarsa"
            ]
        );
        assert_eq!(p.series[2].config["c"].as_float(), Some(2.0));
        let p = parse(
            ABLATION_SIMULATOR,
            "ablation-simulator.toml",
            "a",
            Overrides::default(),
        )
        .unwrap();
        assert_eq!(p.series.len(), 3 * 18);
        let old = p
            .series
            .iter()
            .find(|s| s.variant == "before issue 9" && s.strategy == "keepaway" && s.takers == 2)
            .unwrap();
        let world = old.config["world"].as_table().unwrap();
        assert_eq!(world["perception"].as_str(), Some("exact"));
        assert_eq!(world["hold_distance"].as_float(), Some(5.0));
        assert_eq!(world["follow_through"].as_str(), Some("keeper"));
        assert_eq!(world["sense_collision"].as_bool(), Some(false));
        assert!(p.series.iter().all(|s| !s.learning && s.hours == 2.0));
        // The weight-table studies: every learner table they set is a valid `[learner]`.
        for (name, text, series) in [
            ("tables.toml", TABLES, 8),
            ("tables-4t.toml", TABLES_4T, 10),
            ("hashing.toml", HASHING, 8),
            ("safe-4t.toml", SAFE_4T, 2),
            ("comms-safe.toml", COMMS_SAFE, 3),
        ] {
            let p = parse(text, name, "t", Overrides::default()).unwrap();
            assert_eq!(p.series.len(), series, "{name}");
            for s in &p.series {
                let learner = s.config["learner"].clone();
                let c: aarl_agent::LearnerConfig = learner.try_into().unwrap();
                c.validate().unwrap();
            }
        }
        let p = parse(SAFE_4T, "safe-4t.toml", "t", Overrides::default()).unwrap();
        assert!(p.series.iter().all(|s| {
            s.config["learner"]["hashing"].as_str() == Some("collision-safe") && s.takers == 4
        }));
        // The studies made with plain hashing pin it, so they reproduce under the default.
        for (name, text) in [
            ("tables.toml", TABLES),
            ("tables-4t.toml", TABLES_4T),
            ("comms.toml", COMMS),
        ] {
            let p = parse(text, name, "t", Overrides::default()).unwrap();
            assert!(
                p.series
                    .iter()
                    .all(|s| s.config["learner"]["hashing"].as_str() == Some("plain")),
                "{name}"
            );
        }
    }

    /// The `[world]` settings of each series of a shipped preset that pin an older simulator,
    /// where the series sets them (`None` where it leaves the default).
    #[derive(Debug, Default)]
    struct ShippedWorld {
        variant: String,
        follow_through: Option<String>,
        sense_collision: Option<bool>,
        seen_velocity: Option<String>,
        own_kick: Option<String>,
        unseen_ball_stop: Option<bool>,
        unseen_players: Option<String>,
        see_phases: Option<String>,
        own_body: Option<String>,
        /// `player_queries`, `hear_at`, `say_encoding`, `say_opponent`.
        framework_four: (Option<String>, Option<String>, Option<String>, Option<bool>),
    }

    fn shipped_worlds(name: &str, text: &str) -> Vec<ShippedWorld> {
        parse(text, name, "t", Overrides::default())
            .unwrap()
            .series
            .iter()
            .map(|s| {
                let world = s.config.get("world");
                let get = |key: &str| world.and_then(|w| w.get(key));
                let text = |key: &str| get(key).and_then(|v| v.as_str()).map(str::to_string);
                ShippedWorld {
                    variant: s.variant.clone(),
                    follow_through: text("follow_through"),
                    sense_collision: get("sense_collision").and_then(|v| v.as_bool()),
                    seen_velocity: text("seen_velocity"),
                    own_kick: text("own_kick"),
                    unseen_ball_stop: get("unseen_ball_stop").and_then(|v| v.as_bool()),
                    unseen_players: text("unseen_players"),
                    see_phases: text("see_phases"),
                    own_body: text("own_body"),
                    framework_four: (
                        text("player_queries"),
                        text("hear_at"),
                        text("say_encoding"),
                        get("say_opponent").and_then(|v| v.as_bool()),
                    ),
                }
            })
            .collect()
    }

    #[test]
    fn presets_run_the_simulator_their_committed_results_were_made_with() {
        // None pins the simulator before 2026-12-16 (rank follow-through, collision check), and
        // none the seen velocities rounded before 2026-12-22 (every committed result was
        // regenerated on change info on 2026-12-23 and -24).
        let all = [
            ("fig4-2", FIG4_2),
            ("fig4-3", FIG4_3),
            ("baselines", BASELINES),
            ("safe-4t", SAFE_4T),
            ("comms-safe", COMMS_SAFE),
            ("hashing", HASHING),
            ("tables", TABLES),
            ("tables-4t", TABLES_4T),
            ("comms", COMMS),
        ];
        for (name, text) in all {
            for w in shipped_worlds(name, text) {
                assert!(
                    matches!(w.follow_through.as_deref(), None | Some("rank")),
                    "{name}"
                );
                assert!(matches!(w.sense_collision, None | Some(true)), "{name}");
                // An unpinned series runs the default.
                assert_eq!(
                    w.seen_velocity.as_deref().unwrap_or("change-info"),
                    "change-info",
                    "{name}"
                );
            }
        }
        // The simulator ablation varies the old settings on purpose, on today's seen velocities.
        for w in shipped_worlds("ablation-simulator", ABLATION_SIMULATOR) {
            assert_eq!(w.seen_velocity, None, "ablation-simulator");
        }
        // The framework's own-kick bookkeeping and its guesses for what a player does not see
        // (the default since 2026-12-24): every committed result was regenerated on it, so no
        // preset pins the simulator before, but for the one ablation series that undoes it.
        check_default_group(
            &all,
            |w| {
                (
                    w.own_kick.clone(),
                    w.unseen_ball_stop,
                    w.unseen_players.clone(),
                )
            },
            |_, variant| match variant {
                "own kicks as sent, unseen players rolled" => {
                    (Some("sent".into()), Some(false), Some("rolled".into()))
                }
                _ => Default::default(),
            },
        );
        // The framework's dead-reckoned body (the default since 2026-12-24's stop 36): each
        // preset's committed result was regenerated on it (comms last, in stop 38).
        check_default_group(
            &all,
            |w| w.own_body.clone(),
            |_, variant| match variant {
                "see phases per player, exact body" => Some("exact".into()),
                _ => None,
            },
        );
        // The presets whose committed results are not yet regenerated on stop 41's default:
        // they pin the simulator of stops 36-40 (each team's phase drawn, the four off).
        let before_stop_41 =
            |name: &str| ["comms", "comms-safe", "hashing", "tables", "tables-4t"].contains(&name);
        // The framework's last four mechanisms (the default since stop 41).
        check_default_group(
            &all,
            |w| w.framework_four.clone(),
            |name, variant| {
                if variant == "every belief queried, exact say, heard at decision"
                    || before_stop_41(name)
                {
                    (
                        Some("every-belief".into()),
                        Some("decision".into()),
                        Some("exact".into()),
                        Some(false),
                    )
                } else {
                    Default::default()
                }
            },
        );
        // The see phases: per team (stop 36) and the takers one think behind the keepers as in
        // the reference runs (the default since stop 41).
        check_default_group(
            &all,
            |w| w.see_phases.clone(),
            |name, variant| match variant {
                "see phases per player, exact body" => Some("players".into()),
                "takers' see phase drawn" => Some("teams".into()),
                _ if before_stop_41(name) => Some("teams".into()),
                _ => None,
            },
        );
    }

    /// Checks one group of `[world]` settings that became the default: each series of each
    /// preset (and the simulator ablation's) runs `expected(preset, variant)`, today's default
    /// (`T::default()`, the keys left out) but for the ablation's series that undo it and the
    /// presets not yet regenerated on it.
    fn check_default_group<T: PartialEq + std::fmt::Debug>(
        all: &[(&str, &str)],
        keys: impl Fn(&ShippedWorld) -> T,
        expected: impl Fn(&str, &str) -> T,
    ) {
        for &(name, text) in all
            .iter()
            .chain(&[("ablation-simulator", ABLATION_SIMULATOR)])
        {
            for w in shipped_worlds(name, text) {
                assert_eq!(
                    keys(&w),
                    expected(name, &w.variant),
                    "{name}: {} runs the simulator its results were made on",
                    w.variant
                );
            }
        }
    }

    #[test]
    fn seeds_are_common_to_all_strategies_and_folders_follow_the_contract() {
        let p = plan("takers = 3\nstrategies = [\"aarl\", \"sarsa\"]\nruns = 2\nbase_seed = 7")
            .unwrap();
        let dirs: Vec<_> = p
            .runs()
            .iter()
            .map(|r| (r.dir.display().to_string(), r.seed))
            .collect();
        assert_eq!(
            dirs,
            [
                ("aarl-3t-s7".into(), 7),
                ("aarl-3t-s8".into(), 8),
                ("sarsa-3t-s7".into(), 7),
                ("sarsa-3t-s8".into(), 8)
            ]
        );
    }

    #[test]
    fn overrides_replace_file_values_and_cap_fixed_hours() {
        let text = "strategies = [\"aarl\", \"hand-coded\"]\nruns = 5\nhours = 10\nfixed_hours = 2";
        let ov = Overrides {
            runs: Some(2),
            hours: Some(1.0),
            transport: Some(Transport::InProcess),
        };
        let p = parse(text, "f", "f", ov).unwrap();
        assert_eq!(p.runs, 2);
        assert_eq!(p.series[0].hours, 1.0);
        assert_eq!(
            p.series[1].hours, 1.0,
            "fixed runs never last longer than learning runs"
        );
        assert_eq!(p.transport, Some(Transport::InProcess));
        assert!((p.bin_hours - 1.0 / 40.0).abs() < 1e-12);
    }

    #[test]
    fn sweep_expands_to_the_cartesian_product_with_run_config_passed_through() {
        let text = r#"
strategies = ["aarl", "sarsa"]
runs = 1
sweep_strategies = ["aarl"]
[run]
learner = { alpha = 0.125 }
[sweep]
learner.c = [1, 2]
"learner.lambda" = [0.2, 0.5]
"#;
        let p = plan(text).unwrap();
        let labels: Vec<_> = p.series.iter().map(Series::label).collect();
        assert_eq!(
            labels,
            [
                "aarl [learner.c=1,learner.lambda=0.2]",
                "aarl [learner.c=1,learner.lambda=0.5]",
                "aarl [learner.c=2,learner.lambda=0.2]",
                "aarl [learner.c=2,learner.lambda=0.5]",
                "sarsa",
            ]
        );
        let learner = p.series[3].config["learner"].as_table().unwrap();
        assert_eq!(learner["alpha"].as_float(), Some(0.125));
        assert_eq!(learner["c"].as_integer(), Some(2));
        assert_eq!(learner["lambda"].as_float(), Some(0.5));
        assert!(
            !p.series[4].config["learner"]
                .as_table()
                .unwrap()
                .contains_key("c")
        );
        let dirs: Vec<_> = p
            .runs()
            .iter()
            .map(|r| r.dir.display().to_string())
            .collect();
        assert_eq!(dirs[1], "learner.c=1,learner.lambda=0.5/aarl-2t-s1");
        assert_eq!(dirs[4], "sarsa-2t-s1");
    }

    #[test]
    fn extra_series_merge_their_run_settings_over_the_experiment_s() {
        let text = r#"
strategies = ["aarl", "sarsa"]
runs = 1
sweep_strategies = ["aarl"]
[run]
observation = "quantized"
exchange = { mode = "arguments", fallback = "local" }
[sweep]
"exchange.loss" = [0, 0.5]
[[extra]]
strategy = "aarl"
variant = "exchange=local"
run = { exchange = "local" }
"#;
        let p = plan(text).unwrap();
        let labels: Vec<_> = p.series.iter().map(Series::label).collect();
        assert_eq!(
            labels,
            [
                "aarl [exchange.loss=0]",
                "aarl [exchange.loss=0.5]",
                "sarsa",
                "aarl [exchange=local]",
            ]
        );
        let extra = &p.series[3].config;
        assert_eq!(extra["exchange"].as_str(), Some("local"));
        assert_eq!(extra["observation"].as_str(), Some("quantized"));
        let swept = p.series[1].config["exchange"].as_table().unwrap();
        assert_eq!(swept["loss"].as_float(), Some(0.5));
        assert_eq!(swept["fallback"].as_str(), Some("local"));
        assert!(
            plan(
                "[[extra]]
strategy = \"aarl\"
variant = \"\"
"
            )
            .is_err()
        );
        assert!(
            plan(
                "[[extra]]
strategy = \"aarl\"
variant = \"x\"
run = { seed = 3 }
"
            )
            .is_err()
        );
    }

    #[test]
    fn hours_can_be_swept() {
        let p = plan("strategies = [\"sarsa\"]\n[sweep]\nhours = [1, 2.5]").unwrap();
        let hours: Vec<_> = p.series.iter().map(|s| s.hours).collect();
        assert_eq!(hours, [1.0, 2.5]);
        assert!(p.series.iter().all(|s| !s.config.contains_key("hours")));
    }

    #[test]
    fn thresholds_take_seconds_or_a_strategy() {
        let p = plan("thresholds = [6.5, \"hand-coded\", 7]").unwrap();
        assert_eq!(
            p.thresholds,
            [
                Threshold::Seconds(6.5),
                Threshold::Strategy("hand-coded".into()),
                Threshold::Seconds(7.0)
            ]
        );
    }

    #[test]
    fn bad_input_is_reported_with_file_and_line() {
        assert_eq!(
            error("runs = 3\nstrategies = [\"aarl\", \"sarsa-x\"]\n")
                .split(" (")
                .next()
                .unwrap(),
            "exp.toml:2: unknown strategy `sarsa-x`"
        );
        assert!(error("runs = 3\n\ntakers = 9\n").starts_with("exp.toml:3: takers must be 1 to 8"));
        assert!(error("runs = 0\n").starts_with("exp.toml:1: `runs` must be at least 1"));
        assert!(error("\nhours = -1\n").starts_with("exp.toml:2: `hours` must be positive"));
        assert!(
            error("runs = 1\nrunz = 2\n").starts_with("exp.toml:2: unknown field `runz`"),
            "{}",
            error("runs = 1\nrunz = 2\n")
        );
        assert!(
            error("runs = 1\nhours = [\n").starts_with("exp.toml:2"),
            "{}",
            error("runs = 1\nhours = [\n")
        );
        assert!(error("[run]\ntakers = 3\n").contains("`takers` is set by the experiment"));
        assert!(
            error("\n[sweep]\nlearner.c = 2\n")
                .starts_with("exp.toml:3: sweep `learner.c` must be a list")
        );
        assert!(error("[sweep]\ntakers = [2, 3]\n").contains("cannot be swept here"));
        assert!(
            error("strategies = [\"aarl\"]\nthresholds = [\"sarsa\"]")
                .starts_with("exp.toml:2: threshold `sarsa` names no strategy")
        );
        assert!(error("strategies = [\"aarl\", \"aarl\"]").contains("listed twice"));
        assert!(
            error("strategies = [\"aarl\"]\nsweep_strategies = [\"sarsa\"]")
                .starts_with("exp.toml:2:")
        );
        assert!(
            error("[run]\nlearner = 1\n[sweep]\nlearner.c = [1]")
                .contains("`learner` in [run] is not a table")
        );
        assert!(error("transport = \"udp\"").starts_with("exp.toml:1:"));
    }

    #[test]
    fn a_missing_file_names_the_file() {
        let err =
            Plan::from_file(Path::new("/nonexistent/exp.toml"), Overrides::default()).unwrap_err();
        assert!(
            err.to_string().starts_with("/nonexistent/exp.toml: "),
            "{err}"
        );
    }
}
