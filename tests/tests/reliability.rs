//! What a supervisor must guarantee when things go wrong around a run (issue 10): the run's
//! processes end with their launcher however it dies, a later run removes what a dead one
//! left in shared memory, and a run folder is held by one run at a time.

use aarl_tests::{aarl, domain_files, processes_with, run_aarl, run_id_of, wait_bounded};
use nix::sys::signal::{SigHandler, Signal, kill, signal};
use nix::unistd::Pid;
use std::os::unix::process::CommandExt;
use std::path::Path;
use std::process::{Child, Stdio};
use std::time::{Duration, Instant};

/// `aarl ARGS... PATH` with its output discarded, and SIGHUP's default action restored: the
/// tests kill launchers with it, and an ignored SIGHUP is inherited (a test run under `nohup`
/// would otherwise leave the launcher alive).
#[allow(
    clippy::zombie_processes,
    reason = "the child is returned to the caller, who waits for it"
)]
fn quiet(args: &[&str], path: &Path) -> Child {
    let mut cmd = aarl();
    cmd.args(args)
        .arg(path)
        .stdout(Stdio::null())
        .stderr(Stdio::null());
    // SAFETY: between fork and exec the closure only calls signal(2), which is
    // async-signal-safe, and allocates nothing.
    unsafe {
        cmd.pre_exec(|| {
            signal(Signal::SIGHUP, SigHandler::SigDfl)
                .map(|_| ())
                .map_err(std::io::Error::from)
        });
    }
    cmd.spawn().unwrap()
}

/// Starts a long `aarl run` into `out` and waits (bounded) until its processes are up and it
/// has finished an episode; returns the launcher and the run id.
#[allow(
    clippy::zombie_processes,
    reason = "the launcher is returned to the caller, who waits for it"
)]
fn start_long_run(out: &Path, seed: u32) -> (Child, String) {
    let seed = seed.to_string();
    let args = [
        "run", "--takers", "2", "--hours", "500", "--seed", &seed, "--out",
    ];
    let mut launcher = quiet(&args, out);
    let needle = out.to_str().unwrap();
    let until = Instant::now() + Duration::from_secs(60);
    loop {
        if Instant::now() > until {
            let _ = launcher.kill();
            let _ = launcher.wait();
            panic!("the run did not start");
        }
        let procs = processes_with(needle);
        let rows =
            std::fs::read_to_string(out.join("episodes.csv")).map_or(0, |t| t.lines().count());
        if procs
            .iter()
            .filter(|(_, c)| c.contains("aarl-taker"))
            .count()
            == 2
            && rows > 1
        {
            return (
                launcher,
                run_id_of(&procs).expect("run id on the command line"),
            );
        }
        std::thread::sleep(Duration::from_millis(20));
    }
}

/// Waits (bounded by `limit`) until no process names `needle`; returns how long it took.
fn gone_within(needle: &str, limit: Duration) -> Duration {
    let start = Instant::now();
    while !processes_with(needle).is_empty() {
        assert!(
            start.elapsed() < limit,
            "still running after {limit:?}: {:?}",
            processes_with(needle)
        );
        std::thread::sleep(Duration::from_millis(10));
    }
    start.elapsed()
}

#[test]
fn the_run_ends_with_its_launcher_however_it_dies_and_the_next_run_sweeps_up() {
    let dir = tempfile::tempdir().unwrap();
    for (trial, signal) in [Signal::SIGKILL, Signal::SIGHUP, Signal::SIGKILL]
        .into_iter()
        .enumerate()
    {
        let out = dir.path().join(format!("run-{trial}"));
        let (mut launcher, run_hex) = start_long_run(&out, trial as u32 + 1);
        let rows_before = std::fs::read_to_string(out.join("episodes.csv")).unwrap();
        kill(Pid::from_raw(launcher.id() as i32), signal).unwrap();
        let _ = wait_bounded(&mut launcher, Duration::from_secs(10));
        let took = gone_within(out.to_str().unwrap(), Duration::from_secs(2));
        eprintln!("{signal}: the run's processes ended {took:?} after the launcher");
        // Finished episodes are intact.
        let rows = std::fs::read_to_string(out.join("episodes.csv")).unwrap();
        assert!(rows.starts_with(&rows_before) && rows.ends_with('\n'));
        // The next run removes what the dead one left in shared memory.
        let next = dir.path().join(format!("next-{trial}"));
        let ran = run_aarl(
            &[
                "run",
                "--takers",
                "2",
                "--hours",
                "0.01",
                "--out",
                next.to_str().unwrap(),
            ],
            Duration::from_secs(60),
        );
        assert!(
            ran.status.success(),
            "{}",
            String::from_utf8_lossy(&ran.stderr)
        );
        assert!(
            domain_files(&run_hex).is_empty(),
            "left by the dead run: {:?}",
            domain_files(&run_hex)
        );
    }
}

#[test]
fn an_experiment_takes_its_runs_with_it() {
    let dir = tempfile::tempdir().unwrap();
    let config = dir.path().join("exp.toml");
    std::fs::write(
        &config,
        "name = \"long\"\ntakers = 2\nstrategies = [\"sarsa\"]\nruns = 2\nhours = 500\n",
    )
    .unwrap();
    let out = dir.path().join("exp");
    let config = config.to_str().unwrap();
    let mut experiment = quiet(
        &["experiment", "--jobs", "2", "--config", config, "--out"],
        &out,
    );
    let needle = out.to_str().unwrap();
    let until = Instant::now() + Duration::from_secs(60);
    while processes_with(needle)
        .iter()
        .filter(|(_, c)| c.contains("aarl-taker"))
        .count()
        < 4
    {
        assert!(
            Instant::now() < until,
            "the experiment's runs did not start"
        );
        assert!(
            experiment.try_wait().unwrap().is_none(),
            "the experiment exited"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    kill(Pid::from_raw(experiment.id() as i32), Signal::SIGKILL).unwrap();
    let _ = wait_bounded(&mut experiment, Duration::from_secs(10));
    let took = gone_within(needle, Duration::from_secs(2));
    eprintln!("the experiment's runs ended {took:?} after it");
}

#[test]
fn a_run_folder_is_held_by_one_run_and_a_used_one_needs_force() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    let (mut first, _) = start_long_run(&out, 7);
    let out_s = out.to_str().unwrap();
    // A second run into the same folder is refused while the first holds it.
    let second = run_aarl(
        &["run", "--hours", "0.01", "--out", out_s],
        Duration::from_secs(30),
    );
    assert_eq!(second.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&second.stderr);
    assert!(stderr.contains("in use by another run"), "{stderr}");
    kill(Pid::from_raw(first.id() as i32), Signal::SIGINT).unwrap();
    assert_eq!(
        wait_bounded(&mut first, Duration::from_secs(10)).code(),
        Some(130)
    );
    // The finished (here: interrupted) run's files are not overwritten silently ...
    let again = run_aarl(
        &["run", "--hours", "0.01", "--out", out_s],
        Duration::from_secs(30),
    );
    assert_eq!(again.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&again.stderr);
    assert!(
        stderr.contains("already holds a run") && stderr.contains("--force"),
        "{stderr}"
    );
    // ... and with --force none of them survives: the new run's files only.
    let forced = run_aarl(
        &[
            "run", "--hours", "0.01", "--seed", "3", "--force", "--out", out_s,
        ],
        Duration::from_secs(60),
    );
    assert!(
        forced.status.success(),
        "{}",
        String::from_utf8_lossy(&forced.stderr)
    );
    let config = std::fs::read_to_string(out.join("config.toml")).unwrap();
    assert!(config.contains("seed = 3"), "{config}");
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["seed"], 3);
    let rows = std::fs::read_to_string(out.join("episodes.csv")).unwrap();
    let last_end: u64 = rows
        .lines()
        .last()
        .and_then(|l| l.split(',').nth(2))
        .and_then(|c| c.parse().ok())
        .unwrap_or(0);
    assert!(
        last_end <= 360,
        "rows of the old run survived: last end cycle {last_end}"
    );
}

#[test]
fn a_stopped_peer_is_found_within_seconds_and_named() {
    let dir = tempfile::tempdir().unwrap();
    for (trial, victim) in ["aarl-taker", "aarl-server"].into_iter().enumerate() {
        let out = dir.path().join(format!("run-{trial}"));
        let seed = (trial + 11).to_string();
        let args = [
            "run", "--takers", "2", "--hours", "500", "--seed", &seed, "--out",
        ];
        let mut launcher = aarl()
            .args(args)
            .arg(&out)
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        let needle = out.to_str().unwrap();
        let until = Instant::now() + Duration::from_secs(60);
        let pid = loop {
            let procs = processes_with(needle);
            let rows =
                std::fs::read_to_string(out.join("episodes.csv")).map_or(0, |t| t.lines().count());
            let found = procs.iter().find(|(_, c)| {
                c.contains(victim) && (victim == "aarl-server" || c.contains("--taker 2 "))
            });
            if let Some((pid, _)) = found
                && rows > 1
            {
                break *pid;
            }
            if Instant::now() > until {
                let _ = launcher.kill();
                let _ = launcher.wait();
                panic!("the run did not start");
            }
            std::thread::sleep(Duration::from_millis(20));
        };
        let stopped = Instant::now();
        kill(Pid::from_raw(pid as i32), Signal::SIGSTOP).unwrap();
        let status = wait_bounded(&mut launcher, Duration::from_secs(20));
        let took = stopped.elapsed();
        let stderr = aarl_tests::stderr_of(&mut launcher);
        eprintln!("{victim} stopped: the run ended after {took:?}");
        assert_eq!(status.code(), Some(1), "{stderr}");
        let name = if victim == "aarl-server" {
            "server"
        } else {
            "taker-2"
        };
        assert!(
            stderr.contains(&format!("{name} stalled")),
            "the message names the stopped process: {stderr}"
        );
        // Detected after the 1 s lock-step timeout, then the stop ladder (under a second).
        assert!(took < Duration::from_secs(4), "took {took:?}");
        gone_within(needle, Duration::from_secs(2));
    }
}

#[test]
fn out_of_range_input_exits_2_naming_what_is_wrong() {
    let dir = tempfile::tempdir().unwrap();
    let cases = [
        (
            "field = 1e308\n",
            "field = 1e308 m: the region must be 10 to 105 m",
        ),
        (
            "[learner]\nalpha = 1e300\n",
            "alpha = 1e300: expected 0 < alpha <= 1",
        ),
        (
            "[runtime]\nmessage_timeout_ms = 0\n",
            "[runtime] message_timeout_ms = 0: expected 1 to 3600000 milliseconds",
        ),
        (
            "hours = 1e300\n",
            "hours = 1e300: must be more than 0 and at most 1000000",
        ),
    ];
    for (i, (toml, message)) in cases.into_iter().enumerate() {
        let config = dir.path().join(format!("c{i}.toml"));
        std::fs::write(&config, toml).unwrap();
        let out = dir.path().join(format!("run{i}"));
        let ran = run_aarl(
            &[
                "run",
                "--config",
                config.to_str().unwrap(),
                "--out",
                out.to_str().unwrap(),
            ],
            Duration::from_secs(30),
        );
        let stderr = String::from_utf8_lossy(&ran.stderr);
        assert_eq!(ran.status.code(), Some(2), "{toml}: {stderr}");
        assert!(stderr.contains(message), "{toml}: {stderr}");
        assert!(!out.exists(), "no run folder for a refused config");
    }
    // An argument count beyond what the solvers can hold, and a scene 500 m out.
    let af = dir.path().join("big.af");
    std::fs::write(&af, "p af 4294967295\n").unwrap();
    let ran = run_aarl(
        &["grounded", "-p", "SE-GR", "-f", af.to_str().unwrap()],
        Duration::from_secs(30),
    );
    assert_eq!(ran.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&ran.stderr).contains("more than this tool handles"));
    let scene = dir.path().join("scene.json");
    std::fs::write(
        &scene,
        r#"{"keepers": [[0,0],[500,0],[3,3]], "takers": [[1,1],[2,2]], "ball": [0,1]}"#,
    )
    .unwrap();
    let ran = run_aarl(
        &["explain", scene.to_str().unwrap()],
        Duration::from_secs(30),
    );
    assert_eq!(ran.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&ran.stderr).contains("keeper 2 is at 500.0, 0.0"));
}
