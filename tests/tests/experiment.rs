//! `aarl experiment` end to end with real runs: a small config, every output file, and a
//! rerun that resumes instead of running again.

use aarl_tests::run_aarl;
use std::time::Duration;

#[test]
fn a_small_experiment_produces_curves_plots_and_a_report_and_resumes() {
    let dir = tempfile::tempdir().unwrap();
    let config = dir.path().join("small.toml");
    std::fs::write(
        &config,
        "name = \"small\"\ntakers = 2\nstrategies = [\"aarl\", \"sarsa\", \"hand-coded\"]\n\
         runs = 2\nhours = 0.2\nfixed_hours = 0.1\nthresholds = [\"hand-coded\"]\n",
    )
    .unwrap();
    let out = dir.path().join("exp");
    let args = [
        "experiment",
        "--config",
        config.to_str().unwrap(),
        "--transport",
        "in-process",
        "--out",
        out.to_str().unwrap(),
    ];
    let first = run_aarl(&args, Duration::from_secs(300));
    assert!(
        first.status.success(),
        "{}",
        String::from_utf8_lossy(&first.stderr)
    );
    for file in [
        "curves.csv",
        "curves.svg",
        "curves.png",
        "summary.json",
        "report.md",
    ] {
        let len = std::fs::metadata(out.join(file))
            .map(|m| m.len())
            .unwrap_or(0);
        assert!(len > 0, "{file} is missing or empty");
    }
    let curves = std::fs::read_to_string(out.join("curves.csv")).unwrap();
    assert!(curves.starts_with("strategy,hour,mean_episode_seconds,std_episode_seconds,runs"));
    assert!(
        curves.lines().any(|l| l.starts_with("aarl,"))
            && curves.lines().any(|l| l.starts_with("sarsa,"))
    );
    let report = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(report.contains("Welch"), "{report}");
    for run in [
        "aarl-2t-s1",
        "aarl-2t-s2",
        "sarsa-2t-s1",
        "hand-coded-2t-s2",
    ] {
        assert!(out.join(run).join("summary.json").is_file(), "{run}");
    }
    let csv_before = std::fs::read(out.join("aarl-2t-s1").join("episodes.csv")).unwrap();
    let again = run_aarl(&args, Duration::from_secs(300));
    assert!(again.status.success());
    let text = String::from_utf8_lossy(&again.stdout).to_string()
        + &String::from_utf8_lossy(&again.stderr);
    assert!(
        text.contains("6 finished before"),
        "the rerun resumes: {text}"
    );
    assert_eq!(
        std::fs::read(out.join("aarl-2t-s1").join("episodes.csv")).unwrap(),
        csv_before
    );
}

/// A run of an experiment killed part-way goes on from its checkpoint when the experiment is
/// started again, and ends as the same run started alone.
#[test]
fn an_experiment_killed_mid_run_goes_on_from_the_run_checkpoint() {
    let dir = tempfile::tempdir().unwrap();
    let config = dir.path().join("one.toml");
    std::fs::write(
        &config,
        "name = \"one\"\ntakers = 2\nstrategies = [\"aarl\"]\nruns = 1\nhours = 3\n\
         [run.runtime]\ncheckpoint_episodes = 10\n",
    )
    .unwrap();
    let out = dir.path().join("exp");
    let args = [
        "experiment",
        "--config",
        config.to_str().unwrap(),
        "--transport",
        "in-process",
        "--out",
        out.to_str().unwrap(),
    ];
    let run = out.join("aarl-2t-s1");
    let mut experiment = aarl_tests::aarl()
        .args(args)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let until = std::time::Instant::now() + Duration::from_secs(120);
    while aarl_tests::complete_checkpoints(&run, 2).is_empty() {
        assert!(
            experiment.try_wait().unwrap().is_none(),
            "the experiment ended before its run had a checkpoint"
        );
        assert!(
            std::time::Instant::now() < until,
            "no checkpoint within 120 s"
        );
        std::thread::sleep(Duration::from_millis(2));
    }
    experiment.kill().unwrap();
    aarl_tests::wait_bounded(&mut experiment, Duration::from_secs(10));
    // Its run ends with it (parent-death signal).
    aarl_tests::wait_gone(&run);
    assert!(!run.join("summary.json").exists());
    let again = run_aarl(&args, Duration::from_secs(300));
    let text = String::from_utf8_lossy(&again.stdout).to_string()
        + &String::from_utf8_lossy(&again.stderr);
    assert!(again.status.success(), "{text}");
    assert!(text.contains("going on from its checkpoint"), "{text}");
    let alone = dir.path().join("alone");
    let config_in = run.join("config-in.toml");
    let solo = run_aarl(
        &[
            "run",
            "--config",
            config_in.to_str().unwrap(),
            "--takers",
            "2",
            "--strategy",
            "aarl",
            "--hours",
            "3",
            "--seed",
            "1",
            "--transport",
            "in-process",
            "--out",
            alone.to_str().unwrap(),
        ],
        Duration::from_secs(300),
    );
    assert!(
        solo.status.success(),
        "{}",
        String::from_utf8_lossy(&solo.stderr)
    );
    assert!(
        std::fs::read(run.join("episodes.csv")).unwrap()
            == std::fs::read(alone.join("episodes.csv")).unwrap(),
        "the resumed run of the experiment equals the run started alone"
    );
}
