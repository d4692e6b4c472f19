//! End-to-end runs of `aarl run` with real processes: the field server and N takers over
//! iceoryx2 shared memory, each run in its own domain.

use aarl_tests::{
    domain_files, episodes_csv, processes_with, run_aarl, run_id_of, run_ok, wait_bounded,
};
use std::time::{Duration, Instant};

fn u(v: &serde_json::Value, key: &str) -> u64 {
    v[key]
        .as_u64()
        .unwrap_or_else(|| panic!("{key} missing in {v}"))
}

fn check_shm_run(takers: usize) {
    let dir = tempfile::tempdir().unwrap();
    let n = takers.to_string();
    let s = run_ok(
        dir.path(),
        &["--takers", &n, "--hours", "0.1", "--seed", "7"],
    );
    assert_eq!(u(&s, "cycles"), 3600);
    assert!(u(&s, "episodes") > 0, "{s}");
    assert_eq!(u(&s, "agreement_violations"), 0);
    let decisions = u(&s, "decisions");
    assert!(decisions >= 3600 / 5);
    let messages = s["messages"]["argument_messages"].as_u64().unwrap();
    assert_eq!(messages, decisions * (takers * (takers - 1)) as u64);
    let rows = episodes_csv(dir.path()).lines().count() as u64;
    assert_eq!(
        rows,
        u(&s, "episodes") + 1,
        "header plus one row per episode"
    );
}

#[test]
fn two_takeaway_over_shared_memory() {
    check_shm_run(2);
}

#[test]
fn three_takeaway_over_shared_memory() {
    check_shm_run(3);
}

#[test]
fn shm_and_in_process_write_the_same_episodes_and_so_do_two_shm_runs() {
    let dir = tempfile::tempdir().unwrap();
    let flags = ["--takers", "3", "--hours", "0.1", "--seed", "11"];
    let a = dir.path().join("shm-a");
    let b = dir.path().join("shm-b");
    let c = dir.path().join("in-process");
    run_ok(&a, &flags);
    run_ok(&b, &flags);
    let mut in_process = flags.to_vec();
    in_process.extend(["--transport", "in-process"]);
    run_ok(&c, &in_process);
    let reference = episodes_csv(&a);
    assert!(reference.lines().count() > 1);
    assert_eq!(reference, episodes_csv(&b));
    assert_eq!(reference, episodes_csv(&c));
    // A different seed is a different run.
    let d = dir.path().join("other-seed");
    run_ok(
        &d,
        &[
            "--takers",
            "3",
            "--hours",
            "0.1",
            "--seed",
            "12",
            "--transport",
            "in-process",
        ],
    );
    assert_ne!(reference, episodes_csv(&d));
    // Quantised views: each taker marks the keeper it saw as K_p (the action message names it),
    // the same over shm and in-process.
    let quantized = [
        "--takers",
        "3",
        "--hours",
        "0.1",
        "--seed",
        "11",
        "--strategy",
        "hand-coded",
        "--observation",
        "quantized",
    ];
    let e = dir.path().join("quantized-shm");
    let f = dir.path().join("quantized-in-process");
    run_ok(&e, &quantized);
    let mut in_process = quantized.to_vec();
    in_process.extend(["--transport", "in-process"]);
    run_ok(&f, &in_process);
    assert!(episodes_csv(&e).lines().count() > 1);
    assert_eq!(episodes_csv(&e), episodes_csv(&f));
}

#[test]
fn two_runs_at_once_do_not_interfere() {
    let dir = tempfile::tempdir().unwrap();
    let run = |name: &str, seed: &str| {
        let out = dir.path().join(name);
        let child = aarl_tests::aarl()
            .args([
                "run", "--takers", "2", "--hours", "0.1", "--seed", seed, "--out",
            ])
            .arg(&out)
            .stdout(std::process::Stdio::null())
            .spawn()
            .unwrap();
        (out, child)
    };
    let (out_a, mut a) = run("a", "21");
    let (out_b, mut b) = run("b", "22");
    assert!(wait_bounded(&mut a, Duration::from_secs(120)).success());
    assert!(wait_bounded(&mut b, Duration::from_secs(120)).success());
    for (out, seed) in [(&out_a, "21"), (&out_b, "22")] {
        let solo = dir.path().join(format!("solo-{seed}"));
        run_ok(
            &solo,
            &[
                "--takers",
                "2",
                "--hours",
                "0.1",
                "--seed",
                seed,
                "--transport",
                "in-process",
            ],
        );
        assert_eq!(
            episodes_csv(out),
            episodes_csv(&solo),
            "run with seed {seed}"
        );
    }
}

#[test]
fn killing_a_taker_ends_the_run_cleanly() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    let mut launcher = aarl_tests::aarl()
        .args([
            "run", "--takers", "3", "--hours", "500", "--seed", "5", "--out",
        ])
        .arg(&out)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let needle = out.to_str().unwrap().to_owned();
    // Wait (bounded) until the run is under way and has finished some episodes.
    let until = Instant::now() + Duration::from_secs(60);
    let (victim, run_hex) = loop {
        assert!(Instant::now() < until, "the run did not start");
        assert!(
            launcher.try_wait().unwrap().is_none(),
            "the launcher exited early"
        );
        let procs = processes_with(&needle);
        let rows =
            std::fs::read_to_string(out.join("episodes.csv")).map_or(0, |t| t.lines().count());
        if let Some((pid, _)) = procs
            .iter()
            .find(|(_, cmd)| cmd.contains("aarl-taker") && cmd.contains("--taker 2 "))
            && rows > 3
        {
            break (*pid, run_id_of(&procs).expect("run id on the command line"));
        }
        std::thread::sleep(Duration::from_millis(50));
    };
    let before = episodes_csv(&out);
    let killed = Instant::now();
    nix::sys::signal::kill(
        nix::unistd::Pid::from_raw(victim as i32),
        nix::sys::signal::Signal::SIGKILL,
    )
    .unwrap();
    let status = wait_bounded(&mut launcher, Duration::from_secs(30));
    let took = killed.elapsed();
    assert_eq!(status.code(), Some(1));
    assert!(
        took < Duration::from_secs(2),
        "the launcher took {took:?} to end the run"
    );
    let stderr = aarl_tests::stderr_of(&mut launcher);
    assert!(
        stderr.contains("taker-2"),
        "the message names the dead taker: {stderr}"
    );
    assert!(
        processes_with(&needle).is_empty(),
        "processes of the run are left"
    );
    assert!(
        domain_files(&run_hex).is_empty(),
        "shared memory left: {:?}",
        domain_files(&run_hex)
    );
    // Every episode finished before the kill is still there, each row complete.
    let after = episodes_csv(&out);
    assert!(after.starts_with(&before));
    assert!(after.ends_with('\n'));
    for line in after.lines().skip(1) {
        assert_eq!(line.split(',').count(), 5, "{line}");
    }
}

#[test]
fn exchanged_arguments_agree_even_when_views_differ_but_local_ones_do_not() {
    let dir = tempfile::tempdir().unwrap();
    let flags = [
        "--takers",
        "3",
        "--hours",
        "0.3",
        "--seed",
        "9",
        "--observation",
        "quantized",
    ];
    let shm = run_ok(&dir.path().join("arguments"), &flags);
    assert_eq!(u(&shm, "agreement_violations"), 0);
    let mut local = flags.to_vec();
    local.extend(["--exchange", "local", "--transport", "in-process"]);
    let local = run_ok(&dir.path().join("local"), &local);
    assert!(u(&local, "agreement_violations") > 0, "{local}");
    assert_eq!(local["messages"]["argument_messages"].as_u64(), Some(0));
}

#[test]
fn bad_input_exits_2_with_a_message() {
    let out = run_aarl(
        &["run", "--takers", "9", "--out", "/tmp/aarl-never-created"],
        Duration::from_secs(30),
    );
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("takers"));
}

#[test]
fn ctrl_c_stops_the_run_cleanly_with_exit_130() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    let mut launcher = aarl_tests::aarl()
        .args([
            "run", "--takers", "2", "--hours", "500", "--seed", "6", "--out",
        ])
        .arg(&out)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let needle = out.to_str().unwrap().to_owned();
    let until = Instant::now() + Duration::from_secs(60);
    let run_hex = loop {
        assert!(Instant::now() < until, "the run did not start");
        let procs = processes_with(&needle);
        let rows =
            std::fs::read_to_string(out.join("episodes.csv")).map_or(0, |t| t.lines().count());
        if procs.len() >= 3 && rows > 2 {
            break run_id_of(&procs).unwrap();
        }
        std::thread::sleep(Duration::from_millis(50));
    };
    let pid = nix::unistd::Pid::from_raw(launcher.id() as i32);
    nix::sys::signal::kill(pid, nix::sys::signal::Signal::SIGINT).unwrap();
    let status = wait_bounded(&mut launcher, Duration::from_secs(30));
    assert_eq!(status.code(), Some(130));
    assert!(
        processes_with(&needle).is_empty(),
        "processes of the run are left"
    );
    assert!(domain_files(&run_hex).is_empty());
    let csv = episodes_csv(&out);
    assert!(csv.lines().count() > 2 && csv.ends_with('\n'));
}

#[test]
fn real_time_mode_paces_cycles_at_100_ms() {
    let dir = tempfile::tempdir().unwrap();
    // 20 cycles: 2 s of wall clock at 100 ms per cycle.
    let s = run_ok(
        dir.path(),
        &["--takers", "2", "--hours", "0.000556", "--realtime"],
    );
    assert_eq!(u(&s, "cycles"), 20);
    assert!(s["wall_seconds"].as_f64().unwrap() >= 1.9, "{s}");
    assert_eq!(s["realtime"].as_bool(), Some(true));
}
