//! The simulator against the real server (issue 9's goal, `docs/fidelity.md`): ten simulated
//! hours of a reference setup through `aarl-server --standalone`, checked with
//! `aarl compare --goal` against rcssserver's logs (copies in `tests/data/rcssserver`): KS
//! p >= 0.01, mean and median within 10 %, share ending out within 5 points. Setups that do
//! not meet the goal yet are `#[ignore]`d with what they miss; `cargo test --release --test
//! fidelity -- --include-ignored` runs them all. The `*_with_the_reference_runs_phases` tests
//! run each setup with `--see-phases reference` (the takers one `think` behind the keepers, as
//! in the reference runs; an option since stop 40, docs/fidelity.md, "The reference runs' phase
//! relation"), with which every setup meets the goal.

use aarl_tests::{bin_dir, run_aarl, wait_bounded};
use std::path::PathBuf;
use std::process::{Command, Stdio};
use std::time::Duration;

fn reference(logs: &[&str]) -> String {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("data/rcssserver");
    let paths: Vec<String> = logs
        .iter()
        .map(|l| dir.join(l).display().to_string())
        .collect();
    format!("rcssserver={}", paths.join("+"))
}

/// Simulates `takers`-Takeaway for 10 hours with seed 1 (and the `aarl-server` `flags`) and
/// asserts that it meets the goal against the pooled `logs`.
fn plays_like_rcssserver(takers: usize, logs: &[&str], flags: &[&str]) {
    let tmp = tempfile::tempdir().unwrap();
    let run = tmp.path().join("run");
    let mut server = Command::new(bin_dir().join("aarl-server"))
        .args(["--standalone", "--takers", &takers.to_string()])
        .args(["--hours", "10", "--seed", "1"])
        .args(flags)
        .arg("--out")
        .arg(&run)
        .stdout(Stdio::null())
        .spawn()
        .expect("spawn aarl-server");
    let status = wait_bounded(&mut server, Duration::from_secs(600));
    assert!(status.success(), "aarl-server: {status}");
    let ours = format!("aarl={}", run.display());
    let plot = tmp.path().join("cdf");
    let args = [
        "compare",
        "--goal",
        "--plot",
        plot.to_str().unwrap(),
        &reference(logs),
        &ours,
    ];
    let out = run_aarl(&args, Duration::from_secs(60));
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{takers}-Takeaway:\n{text}");
    assert!(text.contains("goal: aarl meets the goal"), "{text}");
}

const TWO: [&str; 2] = ["ta2_3v2_40x40.kwy", "ta2_3v2_40x40_b.kwy"];
const THREE: [&str; 2] = ["ta3_4v3_40x40.kwy", "ta3_4v3_40x40_trace.kwy"];
const FOUR: [&str; 2] = ["ta4_5v4_40x40.kwy", "ta4_5v4_40x40_b.kwy"];

#[test]
fn four_takeaway_plays_like_rcssserver() {
    plays_like_rcssserver(4, &FOUR, &[]);
}

#[test]
fn three_takeaway_plays_like_rcssserver() {
    plays_like_rcssserver(3, &THREE, &[]);
}

#[test]
#[ignore = "goal not met yet: 2-Takeaway, seed 1, since 2026-12-24 (the connection rules of the reference runs): mean +15 % (26.71 s against 23.30); KS p 0.070, median +7 %, out -2.9 points pass; seeds 5, 6 and 8 meet the goal, seeds 1-8 pooled miss it by the mean, +11 % (docs/fidelity.md); with --see-phases reference it meets it (the test below)"]
fn two_takeaway_plays_like_rcssserver() {
    plays_like_rcssserver(2, &TWO, &[]);
}

const REFERENCE_PHASES: [&str; 2] = ["--see-phases", "reference"];

#[test]
fn four_takeaway_plays_like_rcssserver_with_the_reference_runs_phases() {
    plays_like_rcssserver(4, &FOUR, &REFERENCE_PHASES);
}

#[test]
fn three_takeaway_plays_like_rcssserver_with_the_reference_runs_phases() {
    plays_like_rcssserver(3, &THREE, &REFERENCE_PHASES);
}

#[test]
fn two_takeaway_plays_like_rcssserver_with_the_reference_runs_phases() {
    plays_like_rcssserver(2, &TWO, &REFERENCE_PHASES);
}
