//! Learning happens: in-process 2-Takeaway runs of 12 simulated hours (seeds 1–3, averaged),
//! where the takers' mean episode duration over the last four hours is clearly below the first
//! hour's (the hour that starts from zero weights). Hourly means are noisy against the framework-faithful
//! keepers (15–23 s from hour to hour once learnt), hence a four-hour window at the end (two
//! two-hour windows flipped on a keeper change that left episode durations as they were).
//! Fixed seeds, so the outcome is deterministic; the statistical comparison of strategies belongs to
//! `aarl experiment`.

use aarl_server::run::episodes::read_episodes;
use aarl_tests::run_ok;
use std::path::Path;

/// Mean episode seconds of the episodes ending in each simulated hour.
fn hourly_means(run: &Path) -> Vec<f64> {
    let mut sums: Vec<(f64, u32)> = Vec::new();
    for e in read_episodes(&run.join("episodes.csv")).unwrap() {
        let (end, duration) = (e.end_cycle, e.duration_cycles as f64);
        // An episode ending on the last cycle of hour h (end = 36,000·(h+1)) belongs to h.
        let hour = (end.saturating_sub(1) / aarl_protocol::CYCLES_PER_HOUR) as usize;
        if sums.len() <= hour {
            sums.resize(hour + 1, (0.0, 0));
        }
        sums[hour].0 += duration / 10.0;
        sums[hour].1 += 1;
    }
    sums.into_iter()
        .map(|(s, n)| s / f64::from(n.max(1)))
        .collect()
}

fn learns(strategy: &str) {
    let (mut first, mut last) = (0.0, 0.0);
    let mut all = Vec::new();
    for seed in SEEDS {
        let dir = tempfile::tempdir().unwrap();
        let seed = seed.to_string();
        let flags = [
            "--takers",
            "2",
            "--hours",
            "12",
            "--seed",
            &seed,
            "--strategy",
            strategy,
        ];
        run_ok(
            dir.path(),
            &[&flags[..], &["--transport", "in-process"]].concat(),
        );
        let means = hourly_means(dir.path());
        assert_eq!(means.len(), 12, "{means:?}");
        first += means[0] / SEEDS.len() as f64;
        last += means[8..].iter().sum::<f64>() / 4.0 / SEEDS.len() as f64;
        all.push(means);
    }
    assert!(
        last < 0.9 * first,
        "{strategy}: first hour {first:.1} s, last four hours {last:.1} s (seeds {SEEDS:?}: {all:?})"
    );
}

/// Three runs: one seed's hourly means swing by 2–4 s against the framework-faithful keepers
/// (seed 2's SARSA run alone: 16.0 s first hour, 15.1 s last four).
const SEEDS: [u64; 3] = [1, 2, 3];

#[test]
fn aarl_takers_learn() {
    learns("aarl");
}

#[test]
fn sarsa_takers_learn() {
    learns("sarsa");
}
