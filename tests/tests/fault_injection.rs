//! Fault injection with real processes (issue 10): SIGKILL of the server, of a taker and of
//! the launcher at seeded random moments of a run (start-up included), 20 trials per role.
//! Every trial: the exit code as specified, the time until nothing of the run is left, no
//! process and no shared-memory file of the run left, every finished episode intact. The
//! figures go to stderr (`--nocapture`) for the README.

use aarl_protocol::seed::splitmix64;
use aarl_tests::{aarl, domain_files, processes_with, run_id_of, wait_bounded};
use nix::sys::signal::{Signal, kill};
use nix::unistd::Pid;
use std::path::Path;
use std::process::Stdio;
use std::time::{Duration, Instant};

const TRIALS: u64 = 20;

#[derive(Debug, Clone, Copy, PartialEq)]
enum Role {
    Server,
    Taker,
    Launcher,
}

/// Checks what a finished episode file must look like after any crash: a header and whole
/// rows only, in order.
fn episodes_intact(out: &Path) {
    let Ok(text) = std::fs::read_to_string(out.join("episodes.csv")) else {
        return; // killed before the server opened it
    };
    assert!(
        text.is_empty() || text.ends_with('\n'),
        "a cut row: {text:?}"
    );
    let mut last = 0;
    for (i, line) in text.lines().enumerate().skip(1) {
        let fields: Vec<&str> = line.split(',').collect();
        assert_eq!(fields.len(), 5, "row {i}: {line}");
        let end: u64 = fields[2].parse().unwrap();
        assert!(end >= last, "rows out of order at {i}");
        last = end;
    }
}

fn trial(role: Role, n: u64, dir: &Path) -> Duration {
    let out = dir.join(format!("{role:?}-{n}"));
    let seed = (n + 1).to_string();
    let mut launcher = aarl()
        .args([
            "run", "--takers", "2", "--hours", "500", "--seed", &seed, "--out",
        ])
        .arg(&out)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let needle = out.to_str().unwrap().to_owned();
    // A seeded moment between 0 and 1.5 s after the start: some during the handshake.
    let delay = Duration::from_millis(splitmix64(n ^ (role as u64) << 32) % 1500);
    let start = Instant::now();
    let mut run_hex = None;
    let victim = loop {
        let procs = processes_with(&needle);
        run_hex = run_hex.or_else(|| run_id_of(&procs));
        let pick = match role {
            Role::Launcher => Some(launcher.id()),
            Role::Server => procs
                .iter()
                .find(|(_, c)| c.contains("aarl-server"))
                .map(|p| p.0),
            Role::Taker => procs
                .iter()
                .find(|(_, c)| c.contains("aarl-taker") && c.contains("--taker 2 "))
                .map(|p| p.0),
        };
        if let Some(pid) = pick
            && start.elapsed() >= delay
            && (role == Role::Launcher || run_hex.is_some())
        {
            break pid;
        }
        if start.elapsed() > Duration::from_secs(60) || launcher.try_wait().unwrap().is_some() {
            let _ = launcher.kill();
            let _ = launcher.wait();
            panic!("{role:?} trial {n}: the run did not get going");
        }
        std::thread::sleep(Duration::from_millis(5));
    };
    let before = std::fs::read_to_string(out.join("episodes.csv")).unwrap_or_default();
    let killed = Instant::now();
    kill(Pid::from_raw(victim as i32), Signal::SIGKILL).unwrap();
    let status = wait_bounded(&mut launcher, Duration::from_secs(20));
    match role {
        // The launcher reports the dead process and exits 1.
        Role::Server | Role::Taker => assert_eq!(status.code(), Some(1), "{role:?} trial {n}"),
        Role::Launcher => assert_eq!(status.code(), None, "killed"),
    }
    while !processes_with(&needle).is_empty() {
        assert!(
            killed.elapsed() < Duration::from_secs(2),
            "{role:?} trial {n}: left running: {:?}",
            processes_with(&needle)
        );
        std::thread::sleep(Duration::from_millis(5));
    }
    let took = killed.elapsed();
    if role == Role::Launcher {
        // Nobody was left to clean up: the next run's sweep does it.
        aarl_protocol::shm::sweep_dead_domains().unwrap();
    }
    if let Some(hex) = &run_hex {
        assert!(
            domain_files(hex).is_empty(),
            "{role:?} trial {n}: {:?}",
            domain_files(hex)
        );
    }
    let after = std::fs::read_to_string(out.join("episodes.csv")).unwrap_or_default();
    assert!(
        after.starts_with(&before),
        "{role:?} trial {n}: finished episodes lost"
    );
    episodes_intact(&out);
    took
}

fn trials(role: Role) {
    let dir = tempfile::tempdir().unwrap();
    let mut times: Vec<Duration> = (0..TRIALS).map(|n| trial(role, n, dir.path())).collect();
    times.sort();
    eprintln!(
        "SIGKILL of the {role:?}: {TRIALS} trials, 0 failures; nothing of the run left after a \
         median {:?}, at most {:?}",
        times[times.len() / 2],
        times[times.len() - 1]
    );
}

#[test]
fn killing_the_server_at_random_moments() {
    trials(Role::Server);
}

#[test]
fn killing_a_taker_at_random_moments() {
    trials(Role::Taker);
}

#[test]
fn killing_the_launcher_at_random_moments() {
    trials(Role::Launcher);
}
