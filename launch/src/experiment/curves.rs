//! Learning curves: episodes binned by the simulated time at which they end. Each run gives the
//! mean episode duration of its episodes in each bin; a series' curve is the mean and standard
//! deviation of those per-run values across its runs (so every run weighs the same, however many
//! episodes it played).

use super::plan::Series;
use super::results::{Episode, RunData};
use super::stats::{CYCLES_PER_HOUR, SECONDS_PER_CYCLE, mean, sample_std};
use serde::Serialize;
use std::path::Path;

/// One bin of a series' curve.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct CurvePoint {
    /// Centre of the bin, in simulated hours (the `hour` column of `curves.csv`).
    pub hour: f64,
    /// End of the bin, in simulated hours (a threshold counts as reached at the bin's end).
    pub end_hour: f64,
    pub mean: f64,
    pub std: Option<f64>,
    /// Runs with at least one episode ending in the bin.
    pub runs: usize,
}

/// The mean episode duration (seconds) of the episodes ending in each bin of one run; `None`
/// where no episode ended. An episode ending exactly at the last cycle counts in the last bin.
pub fn run_bins(episodes: &[Episode], cycles: u64, bin_hours: f64) -> Vec<Option<f64>> {
    let width = bin_hours * CYCLES_PER_HOUR;
    let count = bin_count(cycles, bin_hours);
    let mut sums = vec![(0.0f64, 0u64); count];
    for e in episodes {
        let bin = ((e.end_cycle as f64 / width) as usize).min(count.saturating_sub(1));
        if let Some(slot) = sums.get_mut(bin) {
            slot.0 += e.duration_cycles as f64 * SECONDS_PER_CYCLE;
            slot.1 += 1;
        }
    }
    sums.into_iter()
        .map(|(s, n)| (n > 0).then(|| s / n as f64))
        .collect()
}

fn bin_count(cycles: u64, bin_hours: f64) -> usize {
    let bins = cycles as f64 / (bin_hours * CYCLES_PER_HOUR);
    // A run of exactly k bins must not grow a (k+1)-th empty bin through rounding.
    ((bins - 1e-9).ceil().max(1.0)) as usize
}

/// Bin ends (hours) of a run of `cycles` cycles; the last bin stops at the run's end.
fn bin_end(bin: usize, cycles: u64, bin_hours: f64) -> f64 {
    tidy(((bin + 1) as f64 * bin_hours).min(cycles as f64 / CYCLES_PER_HOUR))
}

/// Rounds away the binary noise of multiples like 3 × 0.1 h, which would otherwise show as
/// 0.30000000000000004 in the CSV and the report (a nanohour is 3.6 µs of simulated time).
fn tidy(hours: f64) -> f64 {
    (hours * 1e9).round() / 1e9
}

/// `(bin end hour, mean seconds)` of one run, for its own time to a threshold.
pub fn run_points(run: &RunData, bin_hours: f64) -> Vec<(f64, f64)> {
    run_bins(&run.episodes, run.summary.cycles, bin_hours)
        .into_iter()
        .enumerate()
        .filter_map(|(i, v)| v.map(|v| (bin_end(i, run.summary.cycles, bin_hours), v)))
        .collect()
}

/// Mean and standard deviation across runs, bin by bin.
pub fn series_curve(runs: &[RunData], bin_hours: f64) -> Vec<CurvePoint> {
    let Some(cycles) = runs.iter().map(|r| r.summary.cycles).max() else {
        return Vec::new();
    };
    let per_run: Vec<Vec<Option<f64>>> = runs
        .iter()
        .map(|r| run_bins(&r.episodes, r.summary.cycles, bin_hours))
        .collect();
    (0..bin_count(cycles, bin_hours))
        .filter_map(|bin| {
            let values: Vec<f64> = per_run
                .iter()
                .filter_map(|r| r.get(bin).copied().flatten())
                .collect();
            let end_hour = bin_end(bin, cycles, bin_hours);
            let start_hour = bin as f64 * bin_hours;
            Some(CurvePoint {
                hour: tidy((start_hour + end_hour) / 2.0),
                end_hour,
                mean: mean(&values)?,
                std: sample_std(&values),
                runs: values.len(),
            })
        })
        .collect()
}

#[derive(Debug, Serialize)]
struct Row<'a> {
    strategy: &'a str,
    hour: f64,
    mean_episode_seconds: f64,
    std_episode_seconds: Option<f64>,
    runs: usize,
    takers: u32,
    variant: &'a str,
}

/// `curves.csv`: the contract's columns `strategy,hour,mean_episode_seconds,std_episode_seconds,
/// runs`, then `takers` and `variant` (the swept values) so several panels and sweeps fit in one
/// file. The std is empty where fewer than two runs contribute.
pub fn write_csv(path: &Path, curves: &[(&Series, &[CurvePoint])]) -> Result<(), csv::Error> {
    let mut w = csv::Writer::from_path(path)?;
    for (series, points) in curves {
        for p in *points {
            w.serialize(Row {
                strategy: &series.strategy,
                hour: p.hour,
                mean_episode_seconds: p.mean,
                std_episode_seconds: p.std,
                runs: p.runs,
                takers: series.takers,
                variant: &series.variant,
            })?;
        }
    }
    w.flush()?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::super::results::{fixtures, load_run};
    use super::*;

    fn e(end_cycle: u64, duration_cycles: u64) -> Episode {
        Episode {
            end_cycle,
            duration_cycles,
        }
    }

    #[test]
    fn episodes_fall_in_the_bin_where_they_end() {
        // Bins of 0.5 h = 18000 cycles, run of 1 h.
        let eps = [e(100, 100), e(17_999, 60), e(18_000, 80), e(36_000, 40)];
        let bins = run_bins(&eps, 36_000, 0.5);
        assert_eq!(bins.len(), 2);
        assert!((bins[0].unwrap() - 8.0).abs() < 1e-12);
        assert!(
            (bins[1].unwrap() - 6.0).abs() < 1e-12,
            "the episode ending on the last cycle counts"
        );
        assert_eq!(run_bins(&[e(10, 10)], 54_000, 0.5), [Some(1.0), None, None]);
    }

    #[test]
    fn a_partial_last_bin_ends_with_the_run() {
        let eps = [e(100, 100), e(20_000, 50)];
        let bins = run_bins(&eps, 27_000, 0.5);
        assert_eq!(bins.len(), 2);
        assert_eq!(bin_end(1, 27_000, 0.5), 0.75);
        assert_eq!(bin_end(2, 36_000, 0.1), 0.3);
    }

    #[test]
    fn series_curve_averages_runs_not_episodes() {
        let dir = tempfile::tempdir().unwrap();
        let a = dir.path().join("a");
        let b = dir.path().join("b");
        // Run a: bin 0 mean 10 s (one episode), bin 1 mean 6 s.
        fixtures::write_run(&a, "aarl", 2, 1, 36_000, &[(100, 100), (20_000, 60)]);
        // Run b: bin 0 mean 4 s (three episodes), bin 1 empty.
        fixtures::write_run(&b, "aarl", 2, 2, 36_000, &[(40, 40), (80, 40), (120, 40)]);
        let runs = [load_run(&a).unwrap(), load_run(&b).unwrap()];
        let curve = series_curve(&runs, 0.5);
        assert_eq!(curve.len(), 2);
        assert_eq!(
            (curve[0].hour, curve[0].end_hour, curve[0].runs),
            (0.25, 0.5, 2)
        );
        assert!((curve[0].mean - 7.0).abs() < 1e-12);
        assert!((curve[0].std.unwrap() - 18f64.sqrt()).abs() < 1e-12);
        assert_eq!(
            (curve[1].hour, curve[1].runs, curve[1].std),
            (0.75, 1, None)
        );
        assert!((curve[1].mean - 6.0).abs() < 1e-12);
        assert_eq!(run_points(&runs[0], 0.5), [(0.5, 10.0), (1.0, 6.0)]);
    }

    #[test]
    fn csv_has_the_contract_columns_first() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("curves.csv");
        let plan = super::super::plan::Plan::from_preset(
            super::super::plan::Preset::Fig4Two,
            Default::default(),
        )
        .unwrap();
        let pts = [
            CurvePoint {
                hour: 0.25,
                end_hour: 0.5,
                mean: 7.0,
                std: Some(1.5),
                runs: 2,
            },
            CurvePoint {
                hour: 0.75,
                end_hour: 1.0,
                mean: 6.0,
                std: None,
                runs: 1,
            },
        ];
        write_csv(&path, &[(&plan.series[0], &pts)]).unwrap();
        let text = std::fs::read_to_string(&path).unwrap();
        assert_eq!(
            text,
            "strategy,hour,mean_episode_seconds,std_episode_seconds,runs,takers,variant\n\
             aarl,0.25,7.0,1.5,2,2,\naarl,0.75,6.0,,1,2,\n"
        );
    }
}
