//! Imperfect argument exchange (issue 12): losses, delays and bursts drawn from each
//! receiver's own seeded stream, so a lossy run is the same over shared memory and in-process,
//! never stalls, resumes exactly, and reports what the channel did.

use aarl_tests::{run_aarl, run_ok, start_until_checkpoints, summary, wait_bounded};
use std::path::Path;
use std::time::Duration;

const LOSSY: [&str; 8] = [
    "--exchange-loss",
    "0.3",
    "--exchange-burst",
    "2",
    "--exchange-delay",
    "1",
    "--exchange-fallback",
    "last",
];

fn run(out: &Path, transport: &str, extra: &[&str]) -> serde_json::Value {
    let mut flags = vec![
        "--takers",
        "3",
        "--hours",
        "0.5",
        "--seed",
        "4",
        "--transport",
        transport,
        "--quiet",
    ];
    flags.extend_from_slice(extra);
    run_ok(out, &flags)
}

fn same_episodes(a: &Path, b: &Path) -> bool {
    std::fs::read(a.join("episodes.csv")).unwrap() == std::fs::read(b.join("episodes.csv")).unwrap()
}

#[test]
fn a_lossy_exchange_is_the_same_over_every_transport_and_is_counted() {
    let dir = tempfile::tempdir().unwrap();
    let (shm, local) = (dir.path().join("shm"), dir.path().join("local"));
    let a = run(&shm, "shm", &LOSSY);
    let b = run(&local, "in-process", &LOSSY);
    assert!(same_episodes(&shm, &local));
    assert_eq!(a["channel"], b["channel"]);
    assert_eq!(a["agreement_violations"], b["agreement_violations"]);
    let ch = &a["channel"];
    let count = |k: &str| ch[k].as_u64().unwrap();
    // Three takers, two teammates each, every decision.
    assert_eq!(
        count("deliveries_attempted"),
        3 * 2 * a["decisions"].as_u64().unwrap()
    );
    let lost = count("deliveries_lost") as f64 / count("deliveries_attempted") as f64;
    assert!((lost - 0.3).abs() < 0.05, "lost {lost}");
    assert!(count("deliveries_late") > 0 && count("deliveries_not_yet") > 0);
    assert!(count("fallback_decisions") > 0 && count("recommendation_differs") > 0);
    // Exact observations: every disagreement is the channel's.
    let causes = &a["agreement_violations_by_cause"];
    assert_eq!(causes["views"], 0);
    assert_eq!(causes["channel"], a["agreement_violations"]);
    assert!(a["agreement_violations"].as_u64().unwrap() > 0);
}

#[test]
fn a_perfect_channel_changes_nothing_and_losing_everything_locally_is_the_local_exchange() {
    let dir = tempfile::tempdir().unwrap();
    let (plain, perfect) = (dir.path().join("plain"), dir.path().join("perfect"));
    run(&plain, "in-process", &[]);
    let s = run(
        &perfect,
        "in-process",
        &["--exchange-loss", "0", "--exchange-delay", "0"],
    );
    assert!(same_episodes(&plain, &perfect));
    assert!(
        s.get("channel").is_none(),
        "a perfect channel reports nothing"
    );
    let config = std::fs::read_to_string(perfect.join("config.toml")).unwrap();
    assert!(config.contains("exchange = \"arguments\""), "{config}");

    let (all_lost, local) = (dir.path().join("all-lost"), dir.path().join("local"));
    let lossy = run(
        &all_lost,
        "in-process",
        &["--exchange-loss", "1", "--exchange-fallback", "local"],
    );
    run(&local, "in-process", &["--exchange", "local"]);
    assert!(
        same_episodes(&all_lost, &local),
        "deriving every lost teammate's arguments from my own view is what the local exchange does"
    );
    assert_eq!(
        lossy["channel"]["deliveries_lost"],
        lossy["channel"]["deliveries_attempted"]
    );
}

#[test]
fn a_lossy_run_resumes_exactly() {
    let dir = tempfile::tempdir().unwrap();
    let (full, cut) = (dir.path().join("full"), dir.path().join("cut"));
    let mut flags = vec![
        "--takers",
        "2",
        "--hours",
        "2",
        "--seed",
        "3",
        "--transport",
        "in-process",
    ];
    flags.extend_from_slice(&LOSSY);
    run_ok(&full, &flags);
    flags.extend(["--checkpoint-every", "20"]);
    let mut launcher = start_until_checkpoints(&cut, &flags, 2, 1);
    launcher.kill().unwrap();
    wait_bounded(&mut launcher, Duration::from_secs(10));
    let out = run_aarl(
        &["run", "--resume", cut.to_str().unwrap()],
        Duration::from_secs(300),
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(same_episodes(&full, &cut));
    assert_eq!(summary(&full)["channel"], summary(&cut)["channel"]);
}

#[test]
fn channel_settings_out_of_range_are_refused_naming_the_key() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("x");
    let bad = run_aarl(
        &[
            "run",
            "--exchange-loss",
            "1.5",
            "--out",
            out.to_str().unwrap(),
        ],
        Duration::from_secs(60),
    );
    assert_eq!(bad.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("[exchange] loss = 1.5"));
    let config = dir.path().join("c.toml");
    std::fs::write(&config, "[exchange]\nloss = 0.2\nburst = 0.5\n").unwrap();
    let bad = run_aarl(
        &[
            "run",
            "--config",
            config.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ],
        Duration::from_secs(60),
    );
    assert_eq!(bad.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("[exchange] burst"));
}
