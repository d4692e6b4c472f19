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
