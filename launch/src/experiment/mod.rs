//! `aarl experiment`: many seeded runs of several strategies, then learning curves, plots and a
//! statistical report, like the paper's Fig. 4. Each run is an ordinary run folder made by a
//! child `aarl run`, so an experiment can be resumed and every run inspected on its own.

mod comms;
mod curves;
mod jobs;
mod plan;
pub(crate) mod plot;
mod report;
pub(crate) mod results;
pub(crate) mod stats;

use plan::{Overrides, Plan, Preset, Transport};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::atomic::AtomicBool;
use std::time::Instant;

#[derive(Debug, clap::Args)]
#[command(group(clap::ArgGroup::new("what").required(true).args(["preset", "config"])))]
pub struct ExperimentArgs {
    /// A preset: the paper's Fig. 4, fig4-2 (2-Takeaway) or fig4-3 (3-Takeaway), or comms (lossy
    /// argument exchange, 3-Takeaway).
    #[arg(long, value_enum)]
    pub preset: Option<Preset>,
    /// An experiment file (TOML): strategies, takers, runs, hours, thresholds, `[run]` settings
    /// passed to every run and `[sweep]` lists of values to try.
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// Runs per strategy (seeds base_seed .. base_seed + R - 1).
    #[arg(long)]
    pub runs: Option<u32>,
    /// Simulated hours per learning run.
    #[arg(long)]
    pub hours: Option<f64>,
    /// Runs at the same time [default: the number of cores in-process; over shm, cores
    /// divided by the processes of the largest run (at least 1)].
    #[arg(long)]
    pub jobs: Option<usize>,
    #[arg(long, value_enum)]
    pub transport: Option<Transport>,
    /// Experiment folder [default: experiments/<name>]; rerunning into it skips finished runs.
    #[arg(long)]
    pub out: Option<PathBuf>,
}

pub fn main(args: ExperimentArgs) -> anyhow::Result<ExitCode> {
    let overrides = Overrides {
        runs: args.runs,
        hours: args.hours,
        transport: args.transport,
    };
    let plan = match (&args.preset, &args.config) {
        (Some(preset), _) => Plan::from_preset(*preset, overrides),
        (None, Some(path)) => Plan::from_file(path, overrides),
        (None, None) => unreachable!("clap requires --preset or --config"),
    };
    let plan = match plan {
        Ok(plan) => plan,
        Err(err) => {
            eprintln!("aarl: {err}");
            return Ok(ExitCode::from(2));
        }
    };
    if args.jobs == Some(0) {
        eprintln!("aarl: --jobs must be at least 1");
        return Ok(ExitCode::from(2));
    }
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| Path::new("experiments").join(&plan.name));
    let cores = std::thread::available_parallelism().map_or(1, usize::from);
    let parallel = args.jobs.unwrap_or_else(|| default_jobs(&plan, cores));
    let exe = std::env::current_exe()
        .map_err(|e| anyhow::anyhow!("cannot find the aarl executable: {e}"))?;
    let stop = aarl_protocol::process::stop_flag()
        .map_err(|e| anyhow::anyhow!("cannot install the Ctrl-C handler: {e}"))?;
    run_experiment(&plan, &out, &exe, parallel, &stop)
}

/// Runs at a time when `--jobs` is not given. An shm run is N+1 processes that wait on each
/// other in lock-step; more of them than cores slows every run down (fig4-3 over shm on 2
/// cores: 16.6 s per run with 2 jobs, 6.3 s with 1), so over shm the cores are shared out.
fn default_jobs(plan: &Plan, cores: usize) -> usize {
    if plan.transport == Some(Transport::InProcess) {
        return cores;
    }
    let largest = plan
        .series
        .iter()
        .map(|s| s.takers as usize + 1)
        .max()
        .unwrap_or(1);
    (cores / largest).max(1)
}

/// Runs what is left of `plan` in `out` with `program` (the `aarl` executable), then writes the
/// curves, plots and report from every finished run.
fn run_experiment(
    plan: &Plan,
    out: &Path,
    program: &Path,
    parallel: usize,
    stop: &AtomicBool,
) -> anyhow::Result<ExitCode> {
    let started = Instant::now();
    std::fs::create_dir_all(out).map_err(|e| anyhow::anyhow!("{}: {e}", out.display()))?;
    let plan_path = out.join("experiment.json");
    std::fs::write(&plan_path, serde_json::to_string_pretty(plan)? + "\n")
        .map_err(|e| anyhow::anyhow!("{}: {e}", plan_path.display()))?;
    let (done, todo) = match jobs::prepare(out, plan) {
        Ok((done, todo, notices)) => {
            for n in notices {
                eprintln!("aarl: {n}");
            }
            (done, todo)
        }
        Err(err @ (jobs::JobsError::Conflict { .. } | jobs::JobsError::Config { .. })) => {
            eprintln!("aarl: {err}");
            return Ok(ExitCode::from(2));
        }
        Err(err) => return Err(err.into()),
    };
    eprintln!(
        "{}: {} runs ({} finished before, {} to run, {} at a time) in {}",
        plan.name,
        done.len() + todo.len(),
        done.len(),
        todo.len(),
        parallel.min(todo.len().max(1)),
        out.display()
    );
    let outcomes = jobs::run_all(program, &todo, parallel, done.len(), stop);
    let failed: Vec<report::FailedRun> = todo
        .iter()
        .zip(&outcomes)
        .filter_map(|(job, outcome)| match outcome {
            jobs::Outcome::Failed { reason, .. } => Some(report::FailedRun {
                dir: job.name.clone(),
                reason: reason.clone(),
            }),
            _ => None,
        })
        .collect();
    let bad_input = outcomes.iter().any(|o| {
        matches!(
            o,
            jobs::Outcome::Failed {
                bad_input: true,
                ..
            }
        )
    });
    let interrupted = !bad_input
        && outcomes
            .iter()
            .any(|o| matches!(o, jobs::Outcome::NotStarted | jobs::Outcome::Interrupted));

    let mut per_series: Vec<Vec<results::RunData>> = vec![Vec::new(); plan.series.len()];
    for spec in plan.runs() {
        let dir = out.join(&spec.dir);
        if matches!(results::finished_summary(&dir), results::Found::Finished(_)) {
            per_series[spec.series].push(results::load_run(&dir)?);
        }
    }
    let curves: Vec<Vec<curves::CurvePoint>> = per_series
        .iter()
        .map(|runs| curves::series_curve(runs, plan.bin_hours))
        .collect();
    let rows: Vec<(&plan::Series, &[curves::CurvePoint])> = plan
        .series
        .iter()
        .zip(&curves)
        .map(|(s, c)| (s, c.as_slice()))
        .collect();
    let csv_path = out.join("curves.csv");
    curves::write_csv(&csv_path, &rows)
        .map_err(|e| anyhow::anyhow!("{}: {e}", csv_path.display()))?;

    let summary = report::summarise(
        plan,
        &per_series,
        &curves,
        failed,
        started.elapsed().as_secs_f64(),
    );
    let panels: Vec<plot::Panel<'_>> = plan
        .taker_counts()
        .into_iter()
        .map(|n| plot::Panel {
            title: format!("{n}-Takeaway"),
            series: plan
                .series
                .iter()
                .enumerate()
                .filter(|(_, s)| s.takers == n)
                .map(|(i, s)| plot::PlotSeries {
                    strategy: &s.strategy,
                    label: s.label(),
                    learning: s.learning,
                    points: &curves[i],
                    level: summary.series[i].mean_episode_seconds.map(|m| m.mean),
                })
                .collect(),
        })
        .collect();
    plot::write_plots(&out.join("curves.svg"), &out.join("curves.png"), &panels)?;
    let mut written = "report.md,summary.json,curves.csv,curves.svg,curves.png";
    if let Some((points, references)) = comms::study(&plan.series, &per_series) {
        write_atomically(&out.join("comms.csv"), &comms::csv(&points, &references))?;
        comms::write_plots(
            &out.join("comms.svg"),
            &out.join("comms.png"),
            &points,
            &references,
        )
        .map_err(anyhow::Error::msg)?;
        written =
            "report.md,summary.json,curves.csv,curves.svg,curves.png,comms.csv,comms.svg,comms.png";
    }
    write_atomically(
        &out.join("summary.json"),
        &(serde_json::to_string_pretty(&summary)? + "\n"),
    )?;
    let md = report::markdown(&summary);
    write_atomically(&out.join("report.md"), &md)?;
    println!("{md}");
    eprintln!("wrote {}/{{{written}}}", out.display());

    Ok(if bad_input {
        eprintln!("aarl: a run rejected its input; fix the experiment's [run] settings and rerun");
        ExitCode::from(2)
    } else if interrupted {
        eprintln!("aarl: interrupted; rerun the same command to resume");
        ExitCode::from(130)
    } else if summary.runs_failed.is_empty() {
        ExitCode::SUCCESS
    } else {
        eprintln!(
            "aarl: {} of {} runs failed (see report.md)",
            summary.runs_failed.len(),
            summary.runs_planned
        );
        ExitCode::from(1)
    })
}

/// Readers never see a half-written file: write beside it, then rename.
fn write_atomically(path: &Path, text: &str) -> anyhow::Result<()> {
    let tmp = path.with_extension("tmp");
    std::fs::write(&tmp, text).map_err(|e| anyhow::anyhow!("{}: {e}", tmp.display()))?;
    std::fs::rename(&tmp, path).map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shm_experiments_share_the_cores_out_between_runs() {
        let plan = |transport| {
            let overrides = Overrides {
                runs: Some(2),
                hours: Some(1.0),
                transport,
            };
            Plan::from_preset(Preset::Fig4Three, overrides).unwrap()
        };
        assert_eq!(default_jobs(&plan(Some(Transport::InProcess)), 2), 2);
        assert_eq!(default_jobs(&plan(Some(Transport::Shm)), 2), 1);
        assert_eq!(
            default_jobs(&plan(None), 8),
            2,
            "3 takers + the server per run"
        );
    }

    /// The whole pipeline with a shell in place of `aarl run`, which writes a run folder in the
    /// contract's format: episodes get shorter with simulated time, aarl faster than sarsa.
    #[test]
    fn an_experiment_folder_gets_curves_plots_and_a_report_and_resumes() {
        let dir = tempfile::tempdir().unwrap();
        let config = dir.path().join("exp.toml");
        std::fs::write(&config, "strategies = [\"aarl\", \"sarsa\", \"hand-coded\"]\nruns = 3\nhours = 1\nbin_hours = 0.25\nthresholds = [\"hand-coded\"]\n").unwrap();
        let plan = Plan::from_file(&config, Overrides::default()).unwrap();
        let out = dir.path().join("out");
        let script = dir.path().join("fake-aarl");
        // $5 strategy, $9 seed, ${13} run folder; 100 episodes over 36000 cycles.
        std::fs::write(
            &script,
            r#"#!/bin/sh
dir="${13}"; strategy="$5"; seed="$9"
# CRC-32 of a file, from gzip's trailer (the checksum summary.json records).
crc() { gzip -c "$1" | tail -c 8 | head -c 4 | od -An -tx4 | tr -d ' \n'; }
case "$strategy" in aarl) base=90; slope=5;; sarsa) base=110; slope=4;; *) base=60; slope=0;; esac
awk -v base="$base" -v slope="$slope" -v seed="$seed" 'BEGIN {
  print "episode,start_cycle,end_cycle,duration_cycles,end_reason"
  for (i = 1; i <= 100; i++) { d = base - int(slope * i / 10) + seed; e = i * 360; printf "%d,%d,%d,%d,taken\n", i, e - d, e, d }
}' > "$dir/episodes.csv"
printf '{"takers":2,"strategy":"%s","seed":%s,"simulated_hours":1,"cycles":36000,"episodes":100,"wall_seconds":0.5,"episodes_csv":{"episodes":100,"last_end_cycle":36000,"crc32":"%s"}}' "$strategy" "$seed" "$(crc "$dir/episodes.csv")" > "$dir/summary.json"
"#,
        )
        .unwrap();
        use std::os::unix::fs::PermissionsExt;
        std::fs::set_permissions(&script, std::fs::Permissions::from_mode(0o755)).unwrap();

        let code = run_experiment(&plan, &out, &script, 2, &AtomicBool::new(false)).unwrap();
        assert_eq!(code, ExitCode::SUCCESS);
        for f in [
            "curves.csv",
            "curves.svg",
            "curves.png",
            "summary.json",
            "report.md",
            "experiment.json",
        ] {
            assert!(std::fs::metadata(out.join(f)).unwrap().len() > 0, "{f}");
        }
        let csv = std::fs::read_to_string(out.join("curves.csv")).unwrap();
        assert_eq!(csv.lines().count(), 1 + 3 * 4);
        let summary: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap())
                .unwrap();
        assert_eq!(summary["runs_completed"], 9);
        assert!(
            summary["comparisons"][0]["welch"]["p_value"]
                .as_f64()
                .unwrap()
                < 0.05
        );

        // Rerunning skips everything: a program that always fails is never called.
        let rerun_failing = || {
            run_experiment(
                &plan,
                &out,
                Path::new("/bin/false"),
                2,
                &AtomicBool::new(false),
            )
            .unwrap()
        };
        let code = rerun_failing();
        assert_eq!(code, ExitCode::SUCCESS);
        // One run lost its summary: only that one runs again, and it fails.
        std::fs::remove_file(out.join("sarsa-2t-s2/summary.json")).unwrap();
        let code = rerun_failing();
        assert_eq!(code, ExitCode::from(1));
        let report = std::fs::read_to_string(out.join("report.md")).unwrap();
        assert!(
            report.contains("Runs finished: 8 of 9 (1 failed, listed below)"),
            "{report}"
        );
        assert!(report.contains("- `sarsa-2t-s2`: exit code 1"), "{report}");
        // Another run's episodes.csv cut to 10 rows: its summary no longer vouches for it, so
        // it runs again (and fails here) instead of counting with n = 10.
        let episodes = out.join("aarl-2t-s1/episodes.csv");
        let text = std::fs::read_to_string(&episodes).unwrap();
        let cut: String = text.lines().take(11).map(|l| format!("{l}\n")).collect();
        std::fs::write(&episodes, cut).unwrap();
        let code = rerun_failing();
        assert_eq!(code, ExitCode::from(1));
        let report = std::fs::read_to_string(out.join("report.md")).unwrap();
        assert!(
            report.contains("Runs finished: 7 of 9 (2 failed, listed below)"),
            "{report}"
        );
        assert!(report.contains("- `aarl-2t-s1`: exit code 1"), "{report}");
    }
}
