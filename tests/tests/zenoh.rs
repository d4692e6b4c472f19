//! The Zenoh transport (issue 12): `aarl run --transport zenoh` gives the same episodes as
//! shared memory, and a server started by hand with `--listen` serves takers started on their
//! own with `--connect` (as on other hosts), with the shm runtime's handshake, dead-peer
//! detection and exit codes.

use aarl_tests::{bin_dir, episodes_csv, run_ok, wait_bounded};
use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

fn flags(transport: &str) -> Vec<&str> {
    vec![
        "--takers",
        "3",
        "--hours",
        "0.3",
        "--seed",
        "11",
        "--observation",
        "quantized",
        "--transport",
        transport,
        "--quiet",
    ]
}

#[test]
fn zenoh_over_loopback_gives_the_episodes_of_shared_memory() {
    let dir = tempfile::tempdir().unwrap();
    let (shm, zenoh) = (dir.path().join("shm"), dir.path().join("zenoh"));
    let a = run_ok(&shm, &flags("shm"));
    let b = run_ok(&zenoh, &flags("zenoh"));
    assert_eq!(episodes_csv(&shm), episodes_csv(&zenoh));
    for key in ["decisions", "agreement_violations", "episodes"] {
        assert_eq!(a[key], b[key], "{key}");
    }
    assert_eq!(b["transport"], "zenoh");
    let m = &b["messages"];
    let deliveries = m["argument_messages"].as_u64().unwrap();
    assert_eq!(deliveries, 3 * 2 * b["decisions"].as_u64().unwrap());
    // Encoded frames: at most 16 bytes a delivery (the shm struct is 72).
    let per = m["payload_bytes_per_delivery"].as_f64().unwrap();
    assert!(per > 9.0 && per <= 16.0, "{per} bytes per delivery");
    assert_eq!(a["messages"]["payload_bytes_per_delivery"], 72.0);
    // On the connections: every observation, argument (in and relayed out) and action with
    // Zenoh's framing, per decision and taker; more than the payloads, not absurdly more.
    let tcp = m["tcp_bytes_per_decision_per_taker"].as_f64().unwrap();
    assert!(
        tcp > 300.0 && tcp < 2_000.0,
        "{tcp} bytes per decision per taker"
    );
    assert_eq!(a["messages"]["tcp_bytes_per_decision_per_taker"], 0.0);
    assert!(m["exchange_latency_us"]["p50"].as_f64().unwrap() > 0.0);
    assert!(m["decision_latency_us"]["p99"].as_f64().unwrap() > 0.0);
}

/// A free loopback TCP port right now.
fn free_port() -> u16 {
    std::net::TcpListener::bind(("127.0.0.1", 0))
        .unwrap()
        .local_addr()
        .unwrap()
        .port()
}

fn spawn(bin: &str, args: &[&str], log: &Path) -> Child {
    let log = std::fs::File::create(log).unwrap();
    Command::new(bin_dir().join(bin))
        .args(args)
        .stdin(Stdio::null())
        .stdout(log.try_clone().unwrap())
        .stderr(log)
        .spawn()
        .unwrap()
}

/// The three takers of the run in `run`, connecting to `endpoint`, each logging in `run`.
fn spawn_takers(run: &Path, config: &str, endpoint: &str) -> Vec<Child> {
    (1..=3)
        .map(|i| {
            let i = i.to_string();
            let log = run.join(format!("taker-{i}.log"));
            let args = ["--config", config, "--connect", endpoint, "--taker", &i];
            spawn("aarl-taker", &args, &log)
        })
        .collect()
}

fn spawn_server(run: &Path, config: &str, listen: &str) -> Child {
    let args = ["--config", config, "--listen", listen];
    spawn("aarl-server", &args, &run.join("server.log"))
}

/// A run folder with only the config.toml of a 3-taker run of `hours` (written by a short
/// run, then the run's files removed).
fn hand_made_folder(dir: &Path, name: &str, hours: &str) -> std::path::PathBuf {
    let made = dir.join(format!("{name}-template"));
    run_ok(
        &made,
        &[
            "--takers", "3", "--hours", "0.01", "--seed", "11", "--quiet",
        ],
    );
    let text = std::fs::read_to_string(made.join("config.toml")).unwrap();
    let text = text.replace("hours = 0.01", &format!("hours = {hours}"));
    assert!(text.contains(&format!("hours = {hours}")), "{text}");
    let run = dir.join(name);
    std::fs::create_dir_all(&run).unwrap();
    std::fs::write(run.join("config.toml"), text).unwrap();
    run
}

#[test]
fn hand_started_processes_over_an_endpoint_play_the_run() {
    let dir = tempfile::tempdir().unwrap();
    let run = hand_made_folder(dir.path(), "by-hand", "0.2");
    let config = run.join("config.toml");
    let config = config.to_str().unwrap();
    let endpoint = format!("tcp/127.0.0.1:{}", free_port());
    // Takers first: they wait for the server (retrying) as remote hosts would.
    let mut takers = spawn_takers(&run, config, &endpoint);
    let mut server = spawn_server(&run, config, &endpoint);
    let status = wait_bounded(&mut server, Duration::from_secs(120));
    let log = std::fs::read_to_string(run.join("server.log")).unwrap();
    assert!(status.success(), "server: {status}\n{log}");
    for t in &mut takers {
        assert!(wait_bounded(t, Duration::from_secs(10)).success());
    }
    assert!(run.join("logs/server-stats.json").is_file());
    for i in 1..=3 {
        assert!(run.join(format!("logs/taker-{i}-stats.json")).is_file());
    }
    // The same run through `aarl run` over shared memory plays the same episodes.
    let shm = dir.path().join("shm");
    run_ok(&shm, &["--config", config, "--transport", "shm", "--quiet"]);
    assert_eq!(episodes_csv(&shm), episodes_csv(&run));
}

#[test]
fn a_taker_that_vanishes_ends_the_run_within_two_seconds_naming_it() {
    let dir = tempfile::tempdir().unwrap();
    let run = hand_made_folder(dir.path(), "vanish", "100");
    let config = run.join("config.toml");
    let config = config.to_str().unwrap();
    let endpoint = format!("tcp/127.0.0.1:{}", free_port());
    let mut server = spawn_server(&run, config, &endpoint);
    let mut takers = spawn_takers(&run, config, &endpoint);
    // Running: a few episodes are written.
    let until = Instant::now() + Duration::from_secs(60);
    while std::fs::read_to_string(run.join("episodes.csv")).map_or(0, |t| t.lines().count()) < 4 {
        assert!(Instant::now() < until, "the run did not start");
        assert!(
            server.try_wait().unwrap().is_none(),
            "the server ended early"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    takers[1].kill().unwrap();
    let killed = Instant::now();
    takers[1].wait().unwrap();
    let status = wait_bounded(&mut server, Duration::from_secs(10));
    let took = killed.elapsed();
    let log = std::fs::read_to_string(run.join("server.log")).unwrap();
    assert_eq!(status.code(), Some(1), "{log}");
    assert!(took < Duration::from_secs(2), "took {took:?}");
    eprintln!("the server ended {took:?} after the taker's SIGKILL");
    assert!(log.contains("taker(s) 2 left the run"), "{log}");
    for (i, t) in takers.iter_mut().enumerate() {
        if i != 1 {
            // The others end too (the server left), with a failure status.
            let s = wait_bounded(t, Duration::from_secs(10));
            assert!(!s.success(), "taker-{} ended with {s}", i + 1);
        }
    }
    // Episodes finished before the failure stay on disk.
    assert!(episodes_csv(&run).lines().count() >= 4);
}

#[test]
fn bad_endpoints_and_missing_peers_are_clear_errors() {
    let dir = tempfile::tempdir().unwrap();
    let run = hand_made_folder(dir.path(), "bad", "0.1");
    let config = run.join("config.toml");
    let config = config.to_str().unwrap();
    let mut server = spawn_server(&run, config, "nonsense:1");
    let status = wait_bounded(&mut server, Duration::from_secs(20));
    let log = std::fs::read_to_string(run.join("server.log")).unwrap();
    assert!(!status.success());
    assert!(log.contains("nonsense:1"), "{log}");
}
