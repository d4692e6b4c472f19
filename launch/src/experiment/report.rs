//! The experiment's `summary.json` and `report.md`: final performance per strategy, Welch's
//! t-test of `aarl` against each other strategy, the simulated time each learner needs to reach
//! each threshold, and the wall time.

use super::curves::{self, CurvePoint};
use super::plan::{Plan, REFERENCE_STRATEGY, Series, Threshold};
use super::results::RunData;
use super::stats::{self, Spread, Welch};
use aarl_server::run::diagnostics::DiagnosticsSummary;
use serde::Serialize;
use std::fmt::Write as _;

#[derive(Debug, Clone, Serialize)]
pub struct FailedRun {
    pub dir: String,
    pub reason: String,
}

#[derive(Debug, Serialize)]
pub struct ExperimentSummary {
    pub name: String,
    pub source: String,
    pub runs_per_series: u32,
    pub seeds: [u64; 2],
    pub bin_hours: f64,
    pub final_fraction: f64,
    pub transport: Option<String>,
    pub runs_planned: usize,
    pub runs_completed: usize,
    pub runs_failed: Vec<FailedRun>,
    /// Wall time of this invocation (a resumed experiment counts only what it ran now).
    pub wall_seconds: f64,
    /// The finished runs' own wall times added up.
    pub runs_wall_seconds: f64,
    pub series: Vec<SeriesSummary>,
    pub comparisons: Vec<Comparison>,
}

#[derive(Debug, Serialize)]
pub struct SeriesSummary {
    pub strategy: String,
    pub takers: u32,
    pub variant: String,
    pub learning: bool,
    pub hours: f64,
    pub runs: usize,
    /// Per run: mean episode seconds over the last `final_fraction` of simulated time.
    pub final_episode_seconds: Option<Spread>,
    /// Per run: mean episode seconds over the whole run (a fixed strategy's level).
    pub mean_episode_seconds: Option<Spread>,
    pub run_wall_seconds: Option<Spread>,
    pub thresholds: Vec<ThresholdTime>,
    /// What the players did, per run over the whole run (`summary.json` `diagnostics`), then
    /// mean ± std over runs; absent for runs without those counts (older versions).
    pub diagnostics: Option<SeriesDiagnostics>,
}

/// A series' diagnostics: per-run figures spread over its runs.
#[derive(Debug, Serialize)]
pub struct SeriesDiagnostics {
    /// Takers choosing `TackleBall` per decision (`None` for takers deciding in the server).
    pub takers_tackling: Option<Spread>,
    /// The takers' mean pairwise distance at decisions, metres.
    pub takers_spread_m: Option<Spread>,
    pub passes_per_episode: Option<Spread>,
    /// Share of the episodes the takers won that ended before any pass.
    pub taken_before_first_pass: Option<Spread>,
}

fn series_diagnostics(runs: &[RunData]) -> Option<SeriesDiagnostics> {
    // A run without a single counted pass or decision predates the counts.
    let runs: Vec<_> = runs
        .iter()
        .map(|r| &r.summary.diagnostics)
        .filter(|d| d.passes > 0 || d.decisions > 0)
        .collect();
    if runs.is_empty() {
        return None;
    }
    let of = |f: &dyn Fn(&DiagnosticsSummary) -> Option<f64>| {
        stats::spread(&runs.iter().filter_map(|d| f(d)).collect::<Vec<_>>())
    };
    Some(SeriesDiagnostics {
        takers_tackling: of(&|d| d.takers_tackling_mean),
        takers_spread_m: of(&|d| d.takers_spread_m),
        passes_per_episode: of(&|d| Some(d.passes_per_episode)),
        taken_before_first_pass: of(&|d| Some(d.taken_before_first_pass_fraction)),
    })
}

#[derive(Debug, Serialize)]
pub struct ThresholdTime {
    pub threshold: Threshold,
    /// The threshold in seconds (a strategy's threshold is its level in the same panel).
    pub seconds: f64,
    /// Hours until the mean curve is first at or below the threshold.
    pub mean_curve_hours: Option<f64>,
    /// Per run hours, over the runs that reach it.
    pub run_hours: Option<Spread>,
    pub runs_reaching: usize,
    pub runs: usize,
}

#[derive(Debug, Serialize)]
pub struct Comparison {
    pub takers: u32,
    pub reference: String,
    pub other: String,
    pub reference_final: Option<Spread>,
    pub other_final: Option<Spread>,
    /// Welch's t-test of reference minus other on per-run final performance.
    pub welch: Option<Welch>,
}

/// Builds the summary from the finished runs of each series (in plan order) and their curves.
pub fn summarise(
    plan: &Plan,
    runs: &[Vec<RunData>],
    curves: &[Vec<CurvePoint>],
    failed: Vec<FailedRun>,
    wall_seconds: f64,
) -> ExperimentSummary {
    let finals: Vec<Vec<f64>> = runs
        .iter()
        .map(|rs| {
            rs.iter()
                .filter_map(|r| {
                    stats::final_performance(&r.episodes, r.summary.cycles, plan.final_fraction)
                })
                .collect()
        })
        .collect();
    let overall: Vec<Vec<f64>> = runs
        .iter()
        .map(|rs| {
            rs.iter()
                .filter_map(|r| stats::overall_performance(&r.episodes))
                .collect()
        })
        .collect();
    // The level a strategy stands for as a threshold: a fixed strategy's average, a learner's
    // final performance.
    let level = |i: usize| -> Option<f64> {
        let s = &plan.series[i];
        stats::mean(if s.learning { &finals[i] } else { &overall[i] })
    };

    let mut series = Vec::with_capacity(plan.series.len());
    for (i, s) in plan.series.iter().enumerate() {
        let mut thresholds = Vec::new();
        if s.learning {
            for t in &plan.thresholds {
                let seconds = match t {
                    Threshold::Seconds(v) => Some(*v),
                    Threshold::Strategy(name) => partner(plan, i, name).and_then(level),
                };
                let Some(seconds) = seconds else { continue };
                let per_run: Vec<f64> = runs[i]
                    .iter()
                    .filter_map(|r| {
                        stats::time_to_threshold(curves::run_points(r, plan.bin_hours), seconds)
                    })
                    .collect();
                thresholds.push(ThresholdTime {
                    threshold: t.clone(),
                    seconds,
                    mean_curve_hours: stats::time_to_threshold(
                        curves[i].iter().map(|p| (p.end_hour, p.mean)),
                        seconds,
                    ),
                    run_hours: stats::spread(&per_run),
                    runs_reaching: per_run.len(),
                    runs: runs[i].len(),
                });
            }
        }
        let walls: Vec<f64> = runs[i].iter().map(|r| r.summary.wall_seconds).collect();
        series.push(SeriesSummary {
            strategy: s.strategy.clone(),
            takers: s.takers,
            variant: s.variant.clone(),
            learning: s.learning,
            hours: s.hours,
            runs: runs[i].len(),
            final_episode_seconds: stats::spread(&finals[i]),
            mean_episode_seconds: stats::spread(&overall[i]),
            run_wall_seconds: stats::spread(&walls),
            thresholds,
            diagnostics: series_diagnostics(&runs[i]),
        });
    }

    let mut comparisons = Vec::new();
    for (i, a) in plan
        .series
        .iter()
        .enumerate()
        .filter(|(_, s)| s.strategy == REFERENCE_STRATEGY)
    {
        for (j, b) in plan.series.iter().enumerate() {
            if b.strategy == REFERENCE_STRATEGY || b.takers != a.takers || !comparable(a, b) {
                continue;
            }
            comparisons.push(Comparison {
                takers: a.takers,
                reference: a.label(),
                other: b.label(),
                reference_final: stats::spread(&finals[i]),
                other_final: stats::spread(&finals[j]),
                welch: stats::welch_t_test(&finals[i], &finals[j]),
            });
        }
    }

    let completed = runs.iter().map(Vec::len).sum();
    ExperimentSummary {
        name: plan.name.clone(),
        source: plan.source.clone(),
        runs_per_series: plan.runs,
        seeds: [plan.base_seed, plan.base_seed + u64::from(plan.runs) - 1],
        bin_hours: plan.bin_hours,
        final_fraction: plan.final_fraction,
        transport: plan.transport.map(|t| t.name().to_string()),
        runs_planned: plan.series.len() * plan.runs as usize,
        runs_completed: completed,
        runs_failed: failed,
        wall_seconds,
        runs_wall_seconds: runs.iter().flatten().map(|r| r.summary.wall_seconds).sum(),
        series,
        comparisons,
    }
}

/// Series of one panel that are compared: same swept values, or one of them swept nothing.
fn comparable(a: &Series, b: &Series) -> bool {
    a.variant == b.variant || a.variant.is_empty() || b.variant.is_empty()
}

/// The series of strategy `name` that series `i` is measured against.
fn partner(plan: &Plan, i: usize, name: &str) -> Option<usize> {
    let me = &plan.series[i];
    let candidates = || {
        plan.series
            .iter()
            .enumerate()
            .filter(|(_, s)| s.strategy == name && s.takers == me.takers)
    };
    candidates()
        .find(|(_, s)| s.variant == me.variant)
        .or_else(|| candidates().find(|(_, s)| comparable(me, s)))
        .map(|(j, _)| j)
}

fn spread_cell(s: Option<&Spread>, digits: usize) -> String {
    match s {
        None => "–".into(),
        Some(Spread {
            mean,
            std: Some(sd),
            ..
        }) => format!("{mean:.digits$} ± {sd:.digits$}"),
        Some(Spread {
            mean, std: None, ..
        }) => format!("{mean:.digits$}"),
    }
}

fn p_cell(p: f64) -> String {
    if p < 1e-4 {
        format!("{p:.1e}")
    } else {
        format!("{p:.4}")
    }
}

fn duration(seconds: f64) -> String {
    let s = seconds.round() as u64;
    match s {
        0..60 => format!("{seconds:.1} s"),
        60..3600 => format!("{} min {} s", s / 60, s % 60),
        _ => format!("{} h {} min", s / 3600, (s % 3600) / 60),
    }
}

fn threshold_name(t: &Threshold) -> String {
    match t {
        Threshold::Seconds(s) => format!("{s} s"),
        Threshold::Strategy(name) => name.clone(),
    }
}

fn label(s: &SeriesSummary) -> String {
    if s.variant.is_empty() {
        s.strategy.clone()
    } else {
        format!("{} [{}]", s.strategy, s.variant)
    }
}

/// What the players did in each series of a panel (nothing when no series has the counts).
fn diagnostics_table<'a>(w: &mut String, series: impl Iterator<Item = &'a SeriesSummary>) {
    let rows: Vec<_> = series
        .filter_map(|s| s.diagnostics.as_ref().map(|d| (s, d)))
        .collect();
    if rows.is_empty() {
        return;
    }
    let _ = writeln!(
        w,
        "\nWhat the players did over the whole run (mean ± std over runs): takers choosing \
         `TackleBall` per decision, the takers' mean pairwise distance at decisions, the keepers' \
         passes per episode, and the share of the episodes the takers won that ended before the \
         first pass:\n"
    );
    let _ = writeln!(
        w,
        "| strategy | takers tackling | takers' spread (m) | passes per episode | taken before the first pass |"
    );
    let _ = writeln!(w, "|---|---:|---:|---:|---:|");
    for (s, d) in rows {
        let share = d.taken_before_first_pass.as_ref().map(|p| Spread {
            mean: p.mean * 100.0,
            std: p.std.map(|v| v * 100.0),
            ..*p
        });
        let _ = writeln!(
            w,
            "| {} | {} | {} | {} | {} % |",
            label(s),
            spread_cell(d.takers_tackling.as_ref(), 2),
            spread_cell(d.takers_spread_m.as_ref(), 1),
            spread_cell(d.passes_per_episode.as_ref(), 2),
            spread_cell(share.as_ref(), 1)
        );
    }
}

pub fn markdown(sum: &ExperimentSummary) -> String {
    let mut md = String::new();
    let w = &mut md;
    let _ = writeln!(w, "# Experiment `{}`\n", sum.name);
    let _ = writeln!(
        w,
        "Source: {}. {} runs per series with seeds {}–{} (the same seeds for every strategy); \
         transport {}.\n",
        sum.source,
        sum.runs_per_series,
        sum.seeds[0],
        sum.seeds[1],
        sum.transport.as_deref().unwrap_or("shm (default)")
    );
    let _ = writeln!(
        w,
        "Runs finished: {} of {}{}. Wall time of this invocation: {}; the finished runs' own wall \
         times add up to {}.\n",
        sum.runs_completed,
        sum.runs_planned,
        if sum.runs_failed.is_empty() {
            String::new()
        } else {
            format!(" ({} failed, listed below)", sum.runs_failed.len())
        },
        duration(sum.wall_seconds),
        duration(sum.runs_wall_seconds)
    );
    let _ = writeln!(
        w,
        "Episode duration is in seconds of simulated time; shorter is better (the takers win the \
         ball sooner). Final performance: each run's mean episode duration over the last {:.0}% \
         of its simulated time, then mean ± standard deviation over runs. Curves: `curves.csv`, \
         `curves.svg`, `curves.png` (bins of {} h).\n",
        sum.final_fraction * 100.0,
        sum.bin_hours
    );

    let mut takers: Vec<u32> = Vec::new();
    for s in &sum.series {
        if !takers.contains(&s.takers) {
            takers.push(s.takers);
        }
    }
    for n in takers {
        let _ = writeln!(w, "## {n}-Takeaway\n");
        let _ = writeln!(
            w,
            "| strategy | runs | simulated h | final (s) | whole run (s) | wall per run (s) |"
        );
        let _ = writeln!(w, "|---|---:|---:|---:|---:|---:|");
        for s in sum.series.iter().filter(|s| s.takers == n) {
            let _ = writeln!(
                w,
                "| {} | {} | {} | {} | {} | {} |",
                label(s),
                s.runs,
                s.hours,
                spread_cell(s.final_episode_seconds.as_ref(), 3),
                spread_cell(s.mean_episode_seconds.as_ref(), 3),
                spread_cell(s.run_wall_seconds.as_ref(), 1)
            );
        }
        diagnostics_table(w, sum.series.iter().filter(|s| s.takers == n));
        let comps: Vec<&Comparison> = sum.comparisons.iter().filter(|c| c.takers == n).collect();
        if !comps.is_empty() {
            let _ = writeln!(
                w,
                "\nWelch's t-test on per-run final performance (difference = {REFERENCE_STRATEGY} − other; negative means {REFERENCE_STRATEGY} is faster):\n"
            );
            let _ = writeln!(
                w,
                "| {REFERENCE_STRATEGY} | other | difference (s) | t | df | p (two-sided) |"
            );
            let _ = writeln!(w, "|---|---|---:|---:|---:|---:|");
            for c in comps {
                match &c.welch {
                    Some(t) => {
                        let _ = writeln!(
                            w,
                            "| {} | {} | {:.3} | {:.2} | {:.1} | {} |",
                            c.reference,
                            c.other,
                            t.mean_difference,
                            t.t,
                            t.df,
                            p_cell(t.p_value)
                        );
                    }
                    None => {
                        let _ = writeln!(
                            w,
                            "| {} | {} | – | – | – | not defined (fewer than 2 runs or no variance) |",
                            c.reference, c.other
                        );
                    }
                }
            }
        }
        let rows: Vec<(&SeriesSummary, &ThresholdTime)> = sum
            .series
            .iter()
            .filter(|s| s.takers == n)
            .flat_map(|s| s.thresholds.iter().map(move |t| (s, t)))
            .collect();
        if !rows.is_empty() {
            let _ = writeln!(
                w,
                "\nSimulated time to reach a threshold: the end of the first bin where the mean curve \
                 is at or below it; per run, the same on each run's own curve (mean ± std over the \
                 runs that reach it):\n"
            );
            let _ = writeln!(
                w,
                "| learner | threshold | seconds | mean curve (h) | per run (h) | runs reaching it |"
            );
            let _ = writeln!(w, "|---|---|---:|---:|---:|---:|");
            for (s, t) in rows {
                let _ = writeln!(
                    w,
                    "| {} | {} | {:.3} | {} | {} | {}/{} |",
                    label(s),
                    threshold_name(&t.threshold),
                    t.seconds,
                    t.mean_curve_hours
                        .map_or("not reached".into(), |h| format!("{h}")),
                    spread_cell(t.run_hours.as_ref(), 2),
                    t.runs_reaching,
                    t.runs
                );
            }
        }
        let _ = writeln!(w);
    }
    if !sum.runs_failed.is_empty() {
        let _ = writeln!(w, "## Failed runs\n");
        for f in &sum.runs_failed {
            let first = f.reason.lines().next().unwrap_or("");
            let _ = writeln!(w, "- `{}`: {first}", f.dir);
        }
        let _ = writeln!(w);
    }
    md
}

#[cfg(test)]
mod tests {
    use super::super::plan::{Overrides, Plan};
    use super::super::results::{fixtures, load_run};
    use super::*;

    /// Two learners and a fixed strategy, 3 runs each, 1 hour (2 bins of 0.5 h).
    fn experiment(dir: &std::path::Path) -> (Plan, Vec<Vec<RunData>>) {
        let text = "strategies = [\"aarl\", \"sarsa\", \"hand-coded\"]\nruns = 3\nhours = 1\nbin_hours = 0.5\nthresholds = [\"hand-coded\", 5.0]";
        let path = dir.join("exp.toml");
        std::fs::write(&path, text).unwrap();
        let plan = Plan::from_file(&path, Overrides::default()).unwrap();
        // (first half duration, second half duration) in cycles, per run.
        let shapes: [&[(u64, u64)]; 3] = [
            &[(80, 50), (82, 48), (78, 52)],
            &[(90, 70), (95, 75), (85, 65)],
            &[(60, 60), (62, 62), (58, 58)],
        ];
        let mut runs = Vec::new();
        for (s, series) in plan.series.iter().enumerate() {
            let mut rs = Vec::new();
            for (r, &(first, second)) in shapes[s].iter().enumerate() {
                let run_dir = dir.join(format!("{}-{r}", series.strategy));
                // One episode at the start of each bin and one in the last 10% (after cycle 32400).
                let eps = [(first, first), (18_000 + second, second), (35_000, second)];
                fixtures::write_run(&run_dir, &series.strategy, 2, r as u64 + 1, 36_000, &eps);
                rs.push(load_run(&run_dir).unwrap());
            }
            runs.push(rs);
        }
        (plan, runs)
    }

    #[test]
    fn summary_holds_final_performance_tests_and_threshold_times() {
        let dir = tempfile::tempdir().unwrap();
        let (plan, runs) = experiment(dir.path());
        let curves: Vec<_> = runs
            .iter()
            .map(|r| curves::series_curve(r, plan.bin_hours))
            .collect();
        let failed = vec![FailedRun {
            dir: "aarl-2t-s4".into(),
            reason: "exit code 1\nmore".into(),
        }];
        let sum = summarise(&plan, &runs, &curves, failed, 12.5);
        assert_eq!((sum.runs_planned, sum.runs_completed), (9, 9));
        assert!((sum.runs_wall_seconds - 13.5).abs() < 1e-12);

        let aarl = &sum.series[0];
        let fin = aarl.final_episode_seconds.unwrap();
        assert!(
            (fin.mean - 5.0).abs() < 1e-12 && (fin.std.unwrap() - 0.2).abs() < 1e-12,
            "{fin:?}"
        );
        // Hand-coded's level: the mean of its runs' overall means, 6.0 s.
        let hc = &sum.series[2];
        assert!((hc.mean_episode_seconds.unwrap().mean - 6.0).abs() < 1e-12);
        assert!(
            hc.thresholds.is_empty(),
            "only learners get threshold times"
        );
        // aarl's curve: bin 0 = 8.0 s, bin 1 = 5.0 s: reaches 6.0 s at 1.0 h; 5.0 s also at 1.0 h.
        assert_eq!(aarl.thresholds.len(), 2);
        assert_eq!(
            (
                aarl.thresholds[0].seconds,
                aarl.thresholds[0].mean_curve_hours
            ),
            (6.0, Some(1.0))
        );
        assert_eq!(aarl.thresholds[0].runs_reaching, 3);
        // sarsa's curve never gets below 7.0 s.
        assert_eq!(sum.series[1].thresholds[0].mean_curve_hours, None);
        assert_eq!(sum.series[1].thresholds[0].runs_reaching, 0);

        assert_eq!(sum.comparisons.len(), 2);
        let vs_sarsa = &sum.comparisons[0];
        assert_eq!(
            (vs_sarsa.reference.as_str(), vs_sarsa.other.as_str()),
            ("aarl", "sarsa")
        );
        let reference = stats::welch_t_test(&[5.0, 4.8, 5.2], &[7.0, 7.5, 6.5]).unwrap();
        let welch = vs_sarsa.welch.unwrap();
        assert!(
            (welch.t - reference.t).abs() < 1e-9
                && (welch.p_value - reference.p_value).abs() < 1e-9,
            "{welch:?}"
        );

        let md = markdown(&sum);
        assert!(md.contains("| aarl | 3 | 1 | 5.000 ± 0.200 |"), "{md}");
        assert!(md.contains("| aarl | sarsa | -2.000 |"), "{md}");
        assert!(
            md.contains("| sarsa | hand-coded | 6.000 | not reached | – | 0/3 |"),
            "{md}"
        );
        assert!(md.contains("- `aarl-2t-s4`: exit code 1\n"), "{md}");
        let json = serde_json::to_value(&sum).unwrap();
        assert_eq!(json["series"][0]["final_episode_seconds"]["n"], 3);
    }
}
