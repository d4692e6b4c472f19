//! `aarl run --resume` (issue 10, item 5): a run killed or interrupted part-way goes on from
//! its newest complete checkpoint, and its `episodes.csv` and `episodes.kwy` end byte for byte
//! as the uninterrupted run's, over shared memory and in-process.

use aarl_tests::{
    complete_checkpoints, run_aarl, run_ok, start_until_checkpoints, summary, wait_bounded,
    wait_gone,
};
use nix::sys::signal::{Signal, kill};
use nix::unistd::Pid;
use std::path::Path;
use std::process::Output;
use std::time::Duration;

const LIMIT: Duration = Duration::from_secs(300);

fn resume(run: &Path) -> Output {
    run_aarl(&["run", "--resume", run.to_str().unwrap()], LIMIT)
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

fn assert_same_run(full: &Path, resumed: &Path) {
    for file in ["episodes.csv", "episodes.kwy"] {
        let (a, b) = (
            std::fs::read(full.join(file)).unwrap(),
            std::fs::read(resumed.join(file)).unwrap(),
        );
        assert!(a.len() > 200, "{file} of the full run has episodes");
        assert!(
            a == b,
            "{file} of the resumed run differs from the uninterrupted one"
        );
    }
    let (a, b) = (summary(full), summary(resumed));
    for key in [
        "episodes",
        "cycles",
        "decisions",
        "agreement_violations",
        "end_reasons",
        "diagnostics",
    ] {
        assert_eq!(a[key], b[key], "summary.json {key}");
    }
    assert!(
        !resumed.join("checkpoint").exists(),
        "a finished run keeps no checkpoints"
    );
}

fn killed_and_resumed(transport: &str, takers: usize) {
    let dir = tempfile::tempdir().unwrap();
    let (full, cut) = (dir.path().join("full"), dir.path().join("cut"));
    let n = takers.to_string();
    let flags = [
        "--takers",
        &n,
        "--hours",
        "2",
        "--seed",
        "7",
        "--transport",
        transport,
    ];
    run_ok(&full, &flags);
    let mut with_checkpoints = flags.to_vec();
    with_checkpoints.extend(["--checkpoint-every", "20"]);
    let mut launcher = start_until_checkpoints(&cut, &with_checkpoints, takers, 1);
    launcher.kill().unwrap();
    wait_bounded(&mut launcher, Duration::from_secs(10));
    wait_gone(&cut);
    assert!(
        !cut.join("summary.json").exists(),
        "the run was killed before its end"
    );
    let out = resume(&cut);
    assert!(out.status.success(), "resume failed: {}", text(&out.stderr));
    assert!(
        text(&out.stderr).contains("from its checkpoint at cycle"),
        "{}",
        text(&out.stderr)
    );
    assert_same_run(&full, &cut);
}

#[test]
fn a_killed_shm_run_resumed_ends_as_the_uninterrupted_one() {
    killed_and_resumed("shm", 3);
}

#[test]
fn a_killed_in_process_run_resumed_ends_as_the_uninterrupted_one() {
    killed_and_resumed("in-process", 2);
}

#[test]
fn a_damaged_newest_checkpoint_gives_way_to_the_one_before() {
    let dir = tempfile::tempdir().unwrap();
    let (full, cut) = (dir.path().join("full"), dir.path().join("cut"));
    let flags = [
        "--takers",
        "2",
        "--hours",
        "2",
        "--seed",
        "8",
        "--transport",
        "in-process",
    ];
    run_ok(&full, &flags);
    let mut with_checkpoints = flags.to_vec();
    with_checkpoints.extend(["--checkpoint-every", "10"]);
    let mut launcher = start_until_checkpoints(&cut, &with_checkpoints, 2, 2);
    launcher.kill().unwrap();
    wait_bounded(&mut launcher, Duration::from_secs(10));
    let cycles = complete_checkpoints(&cut, 2);
    let newest = *cycles.last().unwrap();
    let damaged = cut.join(format!("checkpoint/taker-2-{newest}.bin"));
    let bytes = std::fs::read(&damaged).unwrap();
    std::fs::write(&damaged, &bytes[..bytes.len() / 3]).unwrap();
    let out = resume(&cut);
    let err = text(&out.stderr);
    assert!(out.status.success(), "resume failed: {err}");
    assert!(
        err.contains(&format!("the checkpoint at cycle {newest} cannot be used"))
            && err.contains("taker-2"),
        "{err}"
    );
    // The kill may land between the server's file and the takers' of the newest checkpoint,
    // leaving one complete checkpoint; then the run starts afresh.
    match cycles.len().checked_sub(2).map(|i| cycles[i]) {
        Some(older) => assert!(err.contains(&format!("at cycle {older}")), "{err}"),
        None => assert!(err.contains("starting the run afresh"), "{err}"),
    }
    assert_same_run(&full, &cut);
}

#[test]
fn an_interrupted_run_says_how_to_go_on_and_a_finished_one_has_nothing_to_resume() {
    let dir = tempfile::tempdir().unwrap();
    let (full, cut) = (dir.path().join("full"), dir.path().join("cut"));
    let flags = ["--takers", "2", "--hours", "2", "--seed", "9"];
    run_ok(&full, &flags);
    let mut with_checkpoints = flags.to_vec();
    with_checkpoints.extend(["--checkpoint-every", "20"]);
    let mut launcher = start_until_checkpoints(&cut, &with_checkpoints, 2, 1);
    kill(Pid::from_raw(launcher.id() as i32), Signal::SIGINT).unwrap();
    let status = wait_bounded(&mut launcher, Duration::from_secs(10));
    let err = aarl_tests::stderr_of(&mut launcher);
    assert_eq!(status.code(), Some(130), "{err}");
    assert!(
        err.contains(&format!("aarl run --resume {}", cut.display())),
        "{err}"
    );
    wait_gone(&cut);
    let out = resume(&cut);
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert_same_run(&full, &cut);
    let again = resume(&cut);
    assert!(again.status.success());
    assert!(
        text(&again.stdout).contains("nothing to resume"),
        "{}",
        text(&again.stdout)
    );
}

#[test]
fn a_run_without_a_checkpoint_starts_afresh_and_bad_requests_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let (full, cut) = (dir.path().join("full"), dir.path().join("cut"));
    let flags = [
        "--takers",
        "2",
        "--hours",
        "0.5",
        "--seed",
        "10",
        "--transport",
        "in-process",
    ];
    run_ok(&full, &flags);
    run_ok(&cut, &flags);
    // As a run killed before its first checkpoint leaves it.
    std::fs::remove_file(cut.join("summary.json")).unwrap();
    let csv = std::fs::read(cut.join("episodes.csv")).unwrap();
    std::fs::write(cut.join("episodes.csv"), &csv[..csv.len() / 2]).unwrap();
    let out = resume(&cut);
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert!(
        text(&out.stderr).contains("no complete checkpoint; starting the run afresh"),
        "{}",
        text(&out.stderr)
    );
    assert_same_run(&full, &cut);

    let empty = dir.path().join("empty");
    std::fs::create_dir(&empty).unwrap();
    let out = resume(&empty);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        text(&out.stderr).contains("holds no run"),
        "{}",
        text(&out.stderr)
    );
    let out = run_aarl(
        &["run", "--resume", cut.to_str().unwrap(), "--hours", "3"],
        LIMIT,
    );
    assert_eq!(out.status.code(), Some(2), "{}", text(&out.stderr));
}
