//! The simulator against the real server (issue 9's goal, `docs/fidelity.md`): ten simulated
//! hours of a reference setup through `aarl-server --standalone`, checked with
//! `aarl compare --goal` against rcssserver's logs (copies in `tests/data/rcssserver`): KS
//! p >= 0.01, mean and median within 10 %, share ending out within 5 points. Every setup runs
//! the default options; 2-Takeaway meets the goal since the takers see one `think` behind the
//! keepers, as in the reference runs (`see_phases = "reference"`, the default since stop 41;
//! docs/fidelity.md, "The reference runs' phase relation").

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

/// Simulates `takers`-Takeaway for 10 hours with seed 1 and asserts that it meets the goal
/// against the pooled `logs`.
fn plays_like_rcssserver(takers: usize, logs: &[&str]) {
    let tmp = tempfile::tempdir().unwrap();
    let run = tmp.path().join("run");
    let mut server = Command::new(bin_dir().join("aarl-server"))
        .args(["--standalone", "--takers", &takers.to_string()])
        .args(["--hours", "10", "--seed", "1"])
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
    plays_like_rcssserver(4, &FOUR);
}

#[test]
fn three_takeaway_plays_like_rcssserver() {
    plays_like_rcssserver(3, &THREE);
}

#[test]
fn two_takeaway_plays_like_rcssserver() {
    plays_like_rcssserver(2, &TWO);
}
