//! Running the experiment's runs, `--jobs` at a time, each as a child `aarl run` process in its
//! own run folder. A folder that already holds a complete `summary.json` from the same settings
//! is skipped (resuming); a failed run is reported and the others go on.

use super::plan::{Plan, RunSpec, Series};
use super::results::{self, EPISODES, SUMMARY};
use super::stats::CYCLES_PER_HOUR;
use crate::run::{RunConfig, Transport};
use aarl_agent::Strategy;
use indicatif::ProgressBar;
use std::ffi::OsString;
use std::fmt::Write as _;
use std::fs::File;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, AtomicU64, AtomicUsize, Ordering};
use std::time::Duration;

/// The run's input config (the experiment's `[run]` table with the swept values applied).
pub const CONFIG_IN: &str = "config-in.toml";
/// What the child `aarl run` printed (its processes log under `logs/`).
pub const RUN_LOG: &str = "aarl-run.log";
/// How often the progress bar reads the running runs' `episodes.csv`.
const PROGRESS_PERIOD: Duration = Duration::from_millis(250);

/// One run still to do.
#[derive(Debug, Clone)]
pub struct Job {
    /// Run folder relative to the experiment folder, for messages.
    pub name: String,
    pub dir: PathBuf,
    /// Arguments after the program.
    pub args: Vec<OsString>,
    /// Simulated cycles the run will play, for the progress bar.
    pub cycles: u64,
}

#[derive(Debug, Clone, PartialEq)]
pub enum Outcome {
    Finished {
        wall_seconds: f64,
    },
    /// The run failed; `bad_input` when `aarl run` rejected its input (exit code 2), which every
    /// further run would repeat.
    Failed {
        reason: String,
        bad_input: bool,
    },
    /// Stopped by Ctrl-C while it ran.
    Interrupted,
    /// Not started: the experiment was interrupted, or a run rejected its input.
    NotStarted,
}

/// `aarl run`'s exit code for bad input (usage, config, file).
const EXIT_BAD_INPUT: i32 = 2;

#[derive(Debug, thiserror::Error)]
pub enum JobsError {
    #[error("{path}: {source}")]
    Io {
        path: String,
        source: std::io::Error,
    },
    #[error(
        "{dir} holds a finished run with other settings ({what}); give another --out or remove that folder"
    )]
    Conflict { dir: String, what: String },
    #[error("{dir}: the run settings do not form a TOML file: {message}")]
    Config { dir: String, message: String },
}

fn io(path: &Path) -> impl FnOnce(std::io::Error) -> JobsError + '_ {
    move |source| JobsError::Io {
        path: path.display().to_string(),
        source,
    }
}

/// The plan's runs split into those already finished in `out` and jobs for the others, and a
/// notice for each run that looked finished but whose files disagree (it is run again). The
/// folder of an unfinished run (interrupted, failed) is emptied so the run starts clean.
pub fn prepare(out: &Path, plan: &Plan) -> Result<Prepared, JobsError> {
    let mut done = Vec::new();
    let mut jobs = Vec::new();
    let mut notices = Vec::new();
    for spec in plan.runs() {
        let series = &plan.series[spec.series];
        let dir = out.join(&spec.dir);
        let config = toml::to_string(&series.config).map_err(|e| JobsError::Config {
            dir: spec.dir.display().to_string(),
            message: e.to_string(),
        })?;
        let config_path = dir.join(CONFIG_IN);
        let summary = match results::finished_summary(&dir) {
            results::Found::Finished(summary) => Some(summary),
            results::Found::Unfinished => None,
            results::Found::Untrusted(why) => {
                notices.push(format!("{}: {why}; running it again", spec.dir.display()));
                None
            }
        };
        if let Some(summary) = summary {
            let old_config = std::fs::read_to_string(&config_path).unwrap_or_default();
            let mut what = Vec::new();
            if summary.strategy != series.strategy {
                what.push(format!(
                    "strategy {} instead of {}",
                    summary.strategy, series.strategy
                ));
            }
            if summary.takers != series.takers as usize {
                what.push(format!(
                    "{} takers instead of {}",
                    summary.takers, series.takers
                ));
            }
            if summary.seed != spec.seed {
                what.push(format!("seed {} instead of {}", summary.seed, spec.seed));
            }
            if (summary.simulated_hours - series.hours).abs() > 1e-6 {
                what.push(format!(
                    "{} hours instead of {}",
                    summary.simulated_hours, series.hours
                ));
            }
            if !same_settings(
                &dir,
                &old_config,
                &config,
                series,
                spec.seed,
                plan.transport,
            ) {
                what.push(format!("a different {CONFIG_IN}"));
            }
            if !what.is_empty() {
                return Err(JobsError::Conflict {
                    dir: dir.display().to_string(),
                    what: what.join(", "),
                });
            }
            done.push(spec);
            continue;
        }
        // An interrupted run with a checkpoint and the same settings goes on from it
        // (`aarl run --resume` checks the checkpoint and starts afresh if it cannot).
        let old_config = std::fs::read_to_string(&config_path).unwrap_or_default();
        let checkpointed =
            !aarl_protocol::checkpoint::cycles(&dir, aarl_protocol::checkpoint::Writer::Server)
                .is_empty();
        if checkpointed && old_config == config && dir.join("config.toml").is_file() {
            notices.push(format!(
                "{}: interrupted; going on from its checkpoint",
                spec.dir.display()
            ));
            jobs.push(Job {
                name: spec.dir.display().to_string(),
                args: vec![
                    "run".into(),
                    "--resume".into(),
                    dir.clone().into_os_string(),
                ],
                dir,
                cycles: aarl_protocol::cycles_for_hours(series.hours),
            });
            continue;
        }
        if dir.exists() {
            std::fs::remove_dir_all(&dir).map_err(io(&dir))?;
        }
        std::fs::create_dir_all(&dir).map_err(io(&dir))?;
        std::fs::write(&config_path, &config).map_err(io(&config_path))?;
        let mut args: Vec<OsString> = vec!["run".into()];
        let mut flag = |k: &str, v: String| {
            args.push(k.into());
            args.push(v.into());
        };
        flag("--takers", series.takers.to_string());
        flag("--strategy", series.strategy.clone());
        flag("--hours", series.hours.to_string());
        flag("--seed", spec.seed.to_string());
        if let Some(t) = plan.transport {
            flag("--transport", t.name().into());
        }
        args.extend([
            "--config".into(),
            config_path.into_os_string(),
            "--out".into(),
            dir.clone().into_os_string(),
        ]);
        jobs.push(Job {
            name: spec.dir.display().to_string(),
            dir,
            args,
            cycles: aarl_protocol::cycles_for_hours(series.hours),
        });
    }
    Ok((done, jobs, notices))
}

/// Whether the finished run in `dir` (its `config-in.toml` text `old`) was made with the
/// settings this experiment gives it (`new`): the same text, or a text that resolves to the run's
/// `config.toml` (a preset that spells out a default, such as `hashing = "collision-safe"`, asks
/// for the same run as one that leaves it out, so its finished runs are reused).
fn same_settings(
    dir: &Path,
    old: &str,
    new: &str,
    series: &Series,
    seed: u64,
    transport: Option<Transport>,
) -> bool {
    if old == new {
        return true;
    }
    let Ok(made) = std::fs::read_to_string(dir.join("config.toml")) else {
        return false;
    };
    let (Ok(made), Ok(wanted)) = (
        RunConfig::from_toml_str(&made, "config.toml"),
        run_config(dir, new, series, seed, transport),
    ) else {
        return false;
    };
    made == wanted
}

/// The `config.toml` that `aarl run` resolves for a job of [`prepare`]: `config` (the job's
/// `config-in.toml` in `dir`) with the flags [`prepare`] passes.
fn run_config(
    dir: &Path,
    config: &str,
    series: &Series,
    seed: u64,
    transport: Option<Transport>,
) -> anyhow::Result<RunConfig> {
    let mut c = RunConfig::from_toml_in(config, CONFIG_IN, dir)?;
    c.takers = series.takers as usize;
    c.strategy = series.strategy.parse::<Strategy>()?;
    c.hours = series.hours;
    c.seed = seed;
    if let Some(t) = transport {
        c.transport = t;
    }
    c.resolve()?;
    Ok(c)
}

/// What [`prepare`] found: finished runs, jobs to run, notices for the user.
pub type Prepared = (Vec<RunSpec>, Vec<Job>, Vec<String>);

/// Runs `program job.args` for every job, `parallel` at a time, and returns each job's outcome
/// in job order. Once `stop` is set (Ctrl-C) or a run rejects its input, no further job starts.
pub fn run_all(
    program: &Path,
    jobs: &[Job],
    parallel: usize,
    resumed: usize,
    stop: &AtomicBool,
) -> Vec<Outcome> {
    let abort = AtomicBool::new(false);
    let total_runs = jobs.len() + resumed;
    let bar = crate::progress::bar(jobs.iter().map(|j| j.cycles).sum());
    let next = AtomicUsize::new(0);
    let finished = AtomicUsize::new(0);
    let failed = AtomicUsize::new(0);
    let done_cycles = AtomicU64::new(0);
    let workers = parallel.clamp(1, jobs.len().max(1));
    // Per worker: the job it runs and the child's process id.
    let running: Mutex<Vec<Option<(usize, u32)>>> = Mutex::new(vec![None; workers]);
    let outcomes: Mutex<Vec<Outcome>> = Mutex::new(vec![Outcome::NotStarted; jobs.len()]);
    let all_done = AtomicBool::new(false);
    let message = |finished: usize, failed: usize| {
        let mut m = format!("{}/{total_runs} runs", finished + resumed);
        if resumed > 0 {
            let _ = write!(m, " ({resumed} resumed)");
        }
        if failed > 0 {
            let _ = write!(m, ", {failed} failed");
        }
        m
    };
    bar.set_message(message(0, 0));

    std::thread::scope(|scope| {
        let (running_ref, done_ref, all_done_ref, bar_ref) =
            (&running, &done_cycles, &all_done, &bar);
        scope.spawn(move || {
            let mut forwarded = false;
            while !all_done_ref.load(Ordering::SeqCst) {
                if stop.load(Ordering::SeqCst) && !forwarded {
                    // A terminal's Ctrl-C reaches the runs too (same process group); a SIGTERM
                    // to the experiment alone does not, so pass the stop on. A run takes a
                    // second signal as the same request.
                    for &(_, pid) in lock(running_ref).iter().flatten() {
                        terminate(pid);
                    }
                    forwarded = true;
                }
                let partial: u64 = lock(running_ref)
                    .iter()
                    .flatten()
                    .filter_map(|&(i, _)| {
                        results::last_end_cycle(&jobs[i].dir.join(EPISODES))
                            .map(|c| c.min(jobs[i].cycles))
                    })
                    .sum();
                bar_ref.set_position(done_ref.load(Ordering::SeqCst) + partial);
                std::thread::sleep(PROGRESS_PERIOD);
            }
        });
        let workers: Vec<_> = (0..workers)
            .map(|slot| {
                let (next, finished, failed, done_cycles, running, outcomes, bar, abort) = (
                    &next,
                    &finished,
                    &failed,
                    &done_cycles,
                    &running,
                    &outcomes,
                    &bar,
                    &abort,
                );
                scope.spawn(move || {
                    while !stop.load(Ordering::SeqCst) && !abort.load(Ordering::SeqCst) {
                        let i = next.fetch_add(1, Ordering::SeqCst);
                        let Some(job) = jobs.get(i) else { break };
                        let outcome = run_one(program, job, stop, |pid| {
                            lock(running)[slot] = Some((i, pid))
                        });
                        lock(running)[slot] = None;
                        done_cycles.fetch_add(job.cycles, Ordering::SeqCst);
                        // Counting and printing under one lock keeps the lines in order.
                        let mut outcomes = lock(outcomes);
                        let n = finished.fetch_add(1, Ordering::SeqCst) + 1;
                        let line = match &outcome {
                            Outcome::Failed { reason, bad_input } => {
                                failed.fetch_add(1, Ordering::SeqCst);
                                if *bad_input {
                                    abort.store(true, Ordering::SeqCst);
                                }
                                let then = if *bad_input {
                                    "; it rejected its input, so no further run starts"
                                } else {
                                    ""
                                };
                                Some(format!("run {} failed: {reason}{then}", job.name))
                            }
                            Outcome::Finished { wall_seconds } if bar.is_hidden() => Some(format!(
                                "[{}/{total_runs}] {} finished ({wall_seconds:.1} s)",
                                n + resumed,
                                job.name
                            )),
                            _ => None,
                        };
                        if let Some(line) = line {
                            say(bar, &line);
                        }
                        bar.set_message(message(n, failed.load(Ordering::SeqCst)));
                        outcomes[i] = outcome;
                    }
                })
            })
            .collect();
        for worker in workers {
            // A worker only panics on a bug; its job stays `NotStarted` and the others finish.
            let _ = worker.join();
        }
        all_done.store(true, Ordering::SeqCst);
    });
    bar.set_position(done_cycles.load(Ordering::SeqCst));
    bar.finish_and_clear();
    let outcomes = outcomes
        .into_inner()
        .unwrap_or_else(std::sync::PoisonError::into_inner);
    let count = |f: fn(&Outcome) -> bool| outcomes.iter().filter(|o| f(o)).count();
    eprintln!(
        "{} of {total_runs} runs finished ({resumed} before, {} now, {} failed, {} not run); {:.1} simulated h in {:.1?}",
        resumed + count(|o| matches!(o, Outcome::Finished { .. })),
        count(|o| matches!(o, Outcome::Finished { .. })),
        count(|o| matches!(o, Outcome::Failed { .. })),
        count(|o| matches!(o, Outcome::Interrupted | Outcome::NotStarted)),
        jobs.iter()
            .zip(&outcomes)
            .filter(|(_, o)| matches!(o, Outcome::Finished { .. }))
            .map(|(j, _)| j.cycles as f64 / CYCLES_PER_HOUR)
            // Not `sum`: an empty f64 sum is -0.0, printed "-0.0" when every run was reused.
            .fold(0.0, |hours, h| hours + h),
        bar.elapsed()
    );
    outcomes
}

fn lock<T>(m: &Mutex<T>) -> std::sync::MutexGuard<'_, T> {
    m.lock().unwrap_or_else(std::sync::PoisonError::into_inner)
}

/// A line above the bar, or on stderr when there is no bar (not a terminal).
fn say(bar: &ProgressBar, line: &str) {
    if bar.is_hidden() {
        eprintln!("{line}");
    } else {
        bar.println(line);
    }
}

/// Runs one job to its end; `started` gets the child's process id.
fn run_one(program: &Path, job: &Job, stop: &AtomicBool, started: impl FnOnce(u32)) -> Outcome {
    let failed = |reason: String, bad_input: bool| Outcome::Failed { reason, bad_input };
    let log_path = job.dir.join(RUN_LOG);
    let log = match File::create(&log_path) {
        Ok(f) => f,
        Err(e) => return failed(format!("{}: {e}", log_path.display()), false),
    };
    let err_log = match log.try_clone() {
        Ok(f) => f,
        Err(e) => return failed(format!("{}: {e}", log_path.display()), false),
    };
    let status = Command::new(program)
        .args(&job.args)
        // The run ends with the experiment, however it dies (`follow_launcher`).
        .env(
            aarl_protocol::process::LAUNCHER_ENV,
            std::process::id().to_string(),
        )
        .stdin(Stdio::null())
        .stdout(log)
        .stderr(err_log)
        .spawn()
        .and_then(|mut child| {
            started(child.id());
            if stop.load(Ordering::SeqCst) {
                // The stop came between the check before this run and its start.
                terminate(child.id());
            }
            child.wait()
        });
    let (why, bad_input) = match status {
        Err(e) => (format!("could not start {}: {e}", program.display()), false),
        Ok(s) if s.success() => match results::read_summary(&job.dir.join(SUMMARY)) {
            Ok(summary) => {
                return Outcome::Finished {
                    wall_seconds: summary.wall_seconds,
                };
            }
            Err(e) => (
                format!("it exited successfully but left no valid summary ({e})"),
                false,
            ),
        },
        Ok(_) if stop.load(Ordering::SeqCst) => return Outcome::Interrupted,
        Ok(s) => (crate::run::describe(s), s.code() == Some(EXIT_BAD_INPUT)),
    };
    failed(format!("{why}{}", tail(&log_path)), bad_input)
}

/// Asks a run to stop the way Ctrl-C does (it shuts its processes down and exits 130).
fn terminate(pid: u32) {
    if let Ok(pid) = i32::try_from(pid) {
        let _ = nix::sys::signal::kill(
            nix::unistd::Pid::from_raw(pid),
            nix::sys::signal::Signal::SIGTERM,
        );
    }
}

/// The last lines of a run's log, to say why it failed without opening the file.
fn tail(log: &Path) -> String {
    let text = std::fs::read_to_string(log).unwrap_or_default();
    let lines: Vec<&str> = text.lines().filter(|l| !l.trim().is_empty()).collect();
    if lines.is_empty() {
        return String::new();
    }
    let last = &lines[lines.len().saturating_sub(3)..];
    format!(
        "; {} ends with:\n    {}",
        log.display(),
        last.join("\n    ")
    )
}

#[cfg(test)]
mod tests {
    use super::super::plan::{Overrides, Plan};
    use super::super::results::fixtures;
    use super::*;

    fn plan(text: &str) -> Plan {
        let path = tempfile::NamedTempFile::new().unwrap();
        std::fs::write(path.path(), text).unwrap();
        Plan::from_file(path.path(), Overrides::default()).unwrap()
    }

    #[test]
    fn prepare_skips_finished_runs_and_restarts_unfinished_ones() {
        let out = tempfile::tempdir().unwrap();
        let p = plan(
            "takers = 2\nstrategies = [\"aarl\", \"sarsa\"]\nruns = 2\nhours = 0.5\ntransport = \"in-process\"\n[run]\nlearner = { alpha = 0.1 }",
        );
        let (done, jobs, _) = prepare(out.path(), &p).unwrap();
        assert!(done.is_empty());
        assert_eq!(jobs.len(), 4);
        let args: Vec<String> = jobs[1]
            .args
            .iter()
            .map(|a| a.to_string_lossy().into_owned())
            .collect();
        let dir = out.path().join("aarl-2t-s2");
        assert_eq!(
            args,
            [
                "run",
                "--takers",
                "2",
                "--strategy",
                "aarl",
                "--hours",
                "0.5",
                "--seed",
                "2",
                "--transport",
                "in-process",
                "--config",
                &dir.join(CONFIG_IN).display().to_string(),
                "--out",
                &dir.display().to_string()
            ]
        );
        assert_eq!(jobs[1].cycles, 18_000);
        assert_eq!(
            std::fs::read_to_string(dir.join(CONFIG_IN)).unwrap(),
            "[learner]\nalpha = 0.1\n"
        );

        // aarl-2t-s1 finished; sarsa-2t-s1 was interrupted (episodes but no summary).
        fixtures::write_run(
            &out.path().join("aarl-2t-s1"),
            "aarl",
            2,
            1,
            18_000,
            &[(50, 50)],
        );
        let partial = out.path().join("sarsa-2t-s1");
        std::fs::write(
            partial.join(EPISODES),
            "episode,start_cycle,end_cycle,duration_cycles,end_reason\n",
        )
        .unwrap();
        let (done, jobs, _) = prepare(out.path(), &p).unwrap();
        assert_eq!(
            done.iter()
                .map(|s| s.dir.display().to_string())
                .collect::<Vec<_>>(),
            ["aarl-2t-s1"]
        );
        assert_eq!(
            jobs.iter().map(|j| j.name.as_str()).collect::<Vec<_>>(),
            ["aarl-2t-s2", "sarsa-2t-s1", "sarsa-2t-s2"]
        );
        assert!(
            !partial.join(EPISODES).exists(),
            "an unfinished run starts from a clean folder"
        );
        assert!(
            out.path().join("aarl-2t-s1").join(SUMMARY).exists(),
            "a finished run is left alone"
        );
    }

    #[test]
    fn a_finished_run_with_other_settings_is_not_reused() {
        let out = tempfile::tempdir().unwrap();
        let p = plan("strategies = [\"aarl\"]\nruns = 1\nhours = 0.5");
        prepare(out.path(), &p).unwrap();
        fixtures::write_run(
            &out.path().join("aarl-2t-s1"),
            "aarl",
            2,
            1,
            36_000,
            &[(50, 50)],
        );
        let err = prepare(out.path(), &p).unwrap_err().to_string();
        assert!(
            err.contains(
                "aarl-2t-s1 holds a finished run with other settings (1 hours instead of 0.5)"
            ),
            "{err}"
        );
        let changed = plan("strategies = [\"aarl\"]\nruns = 1\nhours = 1\n[run]\nx = 1");
        let err = prepare(out.path(), &changed).unwrap_err().to_string();
        assert!(err.contains("a different config-in.toml"), "{err}");
    }

    /// What the child `aarl run` resolves from a job's arguments (its `config.toml`).
    fn resolved_by_aarl_run(job: &Job) -> RunConfig {
        #[derive(clap::Parser)]
        struct Aarl {
            #[command(subcommand)]
            command: Sub,
        }
        #[derive(clap::Subcommand)]
        enum Sub {
            Run(crate::run::RunArgs),
        }
        let args = std::iter::once(OsString::from("aarl")).chain(job.args.iter().cloned());
        let Sub::Run(run) = <Aarl as clap::Parser>::try_parse_from(args)
            .unwrap()
            .command;
        run.resolve().unwrap()
    }

    #[test]
    fn a_finished_run_whose_config_in_spells_out_a_default_is_reused() {
        let out = tempfile::tempdir().unwrap();
        let head = "strategies = [\"aarl\"]\nruns = 1\nhours = 0.5\ntransport = \"in-process\"";
        let explicit = plan(&format!(
            "{head}\n[run]\nlearner = {{ hashing = \"collision-safe\" }}"
        ));
        let (_, jobs, _) = prepare(out.path(), &explicit).unwrap();
        let dir = out.path().join("aarl-2t-s1");
        fixtures::write_run(&dir, "aarl", 2, 1, 18_000, &[(50, 50)]);
        let made = resolved_by_aarl_run(&jobs[0]);
        std::fs::write(dir.join("config.toml"), made.to_toml().unwrap()).unwrap();

        // The default spelt out or left out: the same run, reused.
        let (done, jobs, _) = prepare(out.path(), &plan(head)).unwrap();
        assert_eq!((done.len(), jobs.len()), (1, 0));
        assert_eq!(
            std::fs::read_to_string(dir.join(CONFIG_IN)).unwrap(),
            "[learner]\nhashing = \"collision-safe\"\n",
            "the run's own input is left as it was made"
        );
        // Another value resolves to another run.
        let plain = plan(&format!(
            "{head}\n[run]\nlearner = {{ hashing = \"plain\" }}"
        ));
        let err = prepare(out.path(), &plain).unwrap_err().to_string();
        assert!(err.contains("a different config-in.toml"), "{err}");
        // So does another transport (the flag, not the file).
        let shm = plan(&head.replace("in-process", "shm"));
        let err = prepare(out.path(), &shm).unwrap_err().to_string();
        assert!(err.contains("a different config-in.toml"), "{err}");
        // Without the run's config.toml only the same text counts.
        std::fs::remove_file(dir.join("config.toml")).unwrap();
        let err = prepare(out.path(), &plan(head)).unwrap_err().to_string();
        assert!(err.contains("a different config-in.toml"), "{err}");
    }

    #[test]
    fn prepare_resolves_a_run_as_aarl_run_does() {
        let out = tempfile::tempdir().unwrap();
        let p = plan(
            "takers = [2, 3]\nstrategies = [\"aarl\", \"keepaway\"]\nruns = 2\nbase_seed = 7\nhours = 0.5\nfixed_hours = 0.25\ntransport = \"in-process\"\n[run]\nlearner = { alpha = 0.2 }\nworld = { hold_distance = 5.0 }",
        );
        let (_, jobs, _) = prepare(out.path(), &p).unwrap();
        assert_eq!(jobs.len(), 8);
        for (job, spec) in jobs.iter().zip(p.runs()) {
            let series = &p.series[spec.series];
            let text = std::fs::read_to_string(job.dir.join(CONFIG_IN)).unwrap();
            let ours = run_config(&job.dir, &text, series, spec.seed, p.transport).unwrap();
            assert_eq!(ours, resolved_by_aarl_run(job), "{}", job.name);
        }
    }

    /// A shell stands in for `aarl run`: `$9` is the seed, `${13}` the run folder.
    fn shell_jobs(out: &Path, runs: u32) -> Vec<Job> {
        let p = plan(&format!(
            "strategies = [\"sarsa\"]\nruns = {runs}\nhours = 0.01"
        ));
        let (_, jobs, _) = prepare(out, &p).unwrap();
        let script = r#"
dir="${13}"
crc() { gzip -c "$1" | tail -c 8 | head -c 4 | od -An -tx4 | tr -d ' \n'; }
if [ "$9" = 2 ]; then echo "deadline passed" >&2; exit 1; fi
printf 'episode,start_cycle,end_cycle,duration_cycles,end_reason\n1,0,60,60,taken\n' > "$dir/episodes.csv"
printf '{"takers":2,"strategy":"sarsa","seed":%s,"simulated_hours":0.01,"cycles":360,"episodes":1,"wall_seconds":0.25,"episodes_csv":{"episodes":1,"last_end_cycle":60,"crc32":"%s"}}' "$9" "$(crc "$dir/episodes.csv")" > "$dir/summary.json"
"#;
        jobs.into_iter()
            .map(|mut j| {
                let mut args: Vec<OsString> = vec!["-c".into(), script.into(), "aarl".into()];
                args.extend(j.args);
                j.args = args;
                j
            })
            .collect()
    }

    #[test]
    fn a_failed_run_is_reported_and_the_others_go_on() {
        let out = tempfile::tempdir().unwrap();
        let jobs = shell_jobs(out.path(), 4);
        let outcomes = run_all(Path::new("/bin/sh"), &jobs, 2, 0, &AtomicBool::new(false));
        assert_eq!(outcomes.len(), 4);
        assert_eq!(outcomes[0], Outcome::Finished { wall_seconds: 0.25 });
        match &outcomes[1] {
            Outcome::Failed {
                reason,
                bad_input: false,
            } => {
                assert!(
                    reason.starts_with("exit code 1;") && reason.ends_with("deadline passed"),
                    "{reason}"
                );
            }
            other => panic!("seed 2 should fail, got {other:?}"),
        }
        assert_eq!(outcomes[2], Outcome::Finished { wall_seconds: 0.25 });
        assert_eq!(outcomes[3], Outcome::Finished { wall_seconds: 0.25 });
        assert!(out.path().join("sarsa-2t-s4").join(RUN_LOG).exists());
    }

    #[test]
    fn no_run_starts_once_stopped() {
        let out = tempfile::tempdir().unwrap();
        let jobs = shell_jobs(out.path(), 3);
        let outcomes = run_all(Path::new("/bin/sh"), &jobs, 1, 0, &AtomicBool::new(true));
        assert_eq!(outcomes, vec![Outcome::NotStarted; 3]);
    }

    #[test]
    fn a_missing_program_fails_the_run() {
        let out = tempfile::tempdir().unwrap();
        let jobs = shell_jobs(out.path(), 1);
        let outcomes = run_all(
            Path::new("/nonexistent/aarl"),
            &jobs,
            1,
            0,
            &AtomicBool::new(false),
        );
        assert!(
            matches!(&outcomes[0], Outcome::Failed { reason, .. } if reason.starts_with("could not start /nonexistent/aarl"))
        );
    }

    #[test]
    fn a_stop_is_passed_on_to_the_running_runs() {
        let out = tempfile::tempdir().unwrap();
        let mut jobs = shell_jobs(out.path(), 3);
        for j in &mut jobs {
            // Bounded: were the stop not passed on, the run would end by itself after 20 s
            // and the test would fail on its outcome.
            j.args[1] = "exec sleep 20".into();
        }
        let stop = AtomicBool::new(false);
        let outcomes = std::thread::scope(|s| {
            s.spawn(|| {
                std::thread::sleep(Duration::from_millis(300));
                stop.store(true, Ordering::SeqCst);
            });
            run_all(Path::new("/bin/sh"), &jobs, 2, 0, &stop)
        });
        assert_eq!(
            outcomes,
            [
                Outcome::Interrupted,
                Outcome::Interrupted,
                Outcome::NotStarted
            ]
        );
    }

    #[test]
    fn a_run_rejecting_its_input_stops_the_experiment() {
        let out = tempfile::tempdir().unwrap();
        let mut jobs = shell_jobs(out.path(), 4);
        for j in &mut jobs {
            j.args[1] = "echo 'config-in.toml:3: unknown field `alpah`' >&2; exit 2".into();
        }
        let outcomes = run_all(Path::new("/bin/sh"), &jobs, 1, 0, &AtomicBool::new(false));
        match &outcomes[0] {
            Outcome::Failed {
                reason,
                bad_input: true,
            } => assert!(reason.ends_with("unknown field `alpah`"), "{reason}"),
            other => panic!("expected a bad-input failure, got {other:?}"),
        }
        assert_eq!(
            outcomes[1..],
            [
                Outcome::NotStarted,
                Outcome::NotStarted,
                Outcome::NotStarted
            ]
        );
    }
}
