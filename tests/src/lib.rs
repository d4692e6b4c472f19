//! Helpers for the end-to-end tests in `tests/tests/`: locating the built binaries, running
//! `aarl` with bounded waits, reading run folders and finding a run's processes.

use std::path::{Path, PathBuf};
use std::process::{Child, Command, ExitStatus, Output};
use std::time::{Duration, Instant};

/// The folder holding the workspace's binaries of the profile these tests were built with
/// (`target/release` for `cargo test --release`).
pub fn bin_dir() -> PathBuf {
    let exe = std::env::current_exe().expect("test executable path");
    // target/<profile>/deps/<test binary>
    let dir = exe
        .parent()
        .and_then(Path::parent)
        .expect("target/<profile>")
        .to_path_buf();
    for name in ["aarl", "aarl-server", "aarl-taker"] {
        assert!(
            dir.join(name).is_file(),
            "{} is missing: build the binaries first (cargo build --release --bins)",
            dir.join(name).display()
        );
    }
    dir
}

pub fn aarl() -> Command {
    Command::new(bin_dir().join("aarl"))
}

/// Waits for `child` at most `limit`; kills it and panics past that, so a broken peer can
/// never hang the test suite.
pub fn wait_bounded(child: &mut Child, limit: Duration) -> ExitStatus {
    let until = Instant::now() + limit;
    loop {
        if let Some(status) = child.try_wait().expect("try_wait") {
            return status;
        }
        if Instant::now() >= until {
            let _ = child.kill();
            let _ = child.wait();
            panic!("process did not finish within {limit:?}");
        }
        std::thread::sleep(Duration::from_millis(10));
    }
}

/// Runs `aarl` with `args` to completion (bounded by `limit`) and returns its output.
pub fn run_aarl(args: &[&str], limit: Duration) -> Output {
    let mut child = aarl()
        .args(args)
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("spawn aarl");
    let status = wait_bounded(&mut child, limit);
    let mut stdout = Vec::new();
    let mut stderr = Vec::new();
    use std::io::Read;
    child.stdout.take().map(|mut s| s.read_to_end(&mut stdout));
    child.stderr.take().map(|mut s| s.read_to_end(&mut stderr));
    Output {
        status,
        stdout,
        stderr,
    }
}

/// `aarl run` into `out` with the given extra flags; panics with the output if it fails.
pub fn run_ok(out: &Path, flags: &[&str]) -> serde_json::Value {
    let mut args = vec!["run", "--out", out.to_str().expect("utf-8 path")];
    args.extend_from_slice(flags);
    let output = run_aarl(&args, Duration::from_secs(300));
    assert!(
        output.status.success(),
        "aarl {args:?} failed ({}):\n{}\n{}",
        output.status,
        String::from_utf8_lossy(&output.stdout),
        String::from_utf8_lossy(&output.stderr)
    );
    summary(out)
}

pub fn summary(run: &Path) -> serde_json::Value {
    let text = std::fs::read_to_string(run.join("summary.json")).expect("summary.json");
    serde_json::from_str(&text).expect("summary.json is JSON")
}

pub fn episodes_csv(run: &Path) -> String {
    std::fs::read_to_string(run.join("episodes.csv")).expect("episodes.csv")
}

/// Pids of live processes whose command line contains `needle`, with their command lines.
pub fn processes_with(needle: &str) -> Vec<(u32, String)> {
    let mut found = Vec::new();
    let Ok(entries) = std::fs::read_dir("/proc") else {
        return found;
    };
    for entry in entries.flatten() {
        let Ok(pid) = entry.file_name().to_string_lossy().parse::<u32>() else {
            continue;
        };
        let Ok(raw) = std::fs::read(entry.path().join("cmdline")) else {
            continue;
        };
        let cmdline = String::from_utf8_lossy(&raw).replace('\0', " ");
        // Zombies have an empty command line and are not "left running".
        if cmdline.contains(needle) {
            found.push((pid, cmdline));
        }
    }
    found
}

/// The run id (hex) a run's processes were started with, read from their command lines.
pub fn run_id_of(processes: &[(u32, String)]) -> Option<String> {
    processes.iter().find_map(|(_, cmd)| {
        let mut words = cmd.split_whitespace();
        while let Some(w) = words.next() {
            if w == "--run-id" {
                return words.next().map(str::to_owned);
            }
        }
        None
    })
}

/// Shared-memory and root-path files of a run's iceoryx2 domain still on disk.
pub fn domain_files(run_hex: &str) -> Vec<PathBuf> {
    let run_id = u64::from_str_radix(run_hex, 16).expect("hex run id");
    aarl_protocol::shm::domain_leftovers(run_id)
}

/// Everything an exited child wrote to its piped stderr.
pub fn stderr_of(child: &mut Child) -> String {
    use std::io::Read;
    let mut text = String::new();
    if let Some(mut err) = child.stderr.take() {
        let _ = err.read_to_string(&mut text);
    }
    text
}

/// The cycles of the complete checkpoints in `run` (server file and one per taker).
pub fn complete_checkpoints(run: &Path, takers: usize) -> Vec<u64> {
    let dir = run.join("checkpoint");
    let names: Vec<String> = std::fs::read_dir(&dir)
        .into_iter()
        .flatten()
        .flatten()
        .filter_map(|e| e.file_name().into_string().ok())
        .collect();
    let mut cycles: Vec<u64> = names
        .iter()
        .filter_map(|n| {
            n.strip_prefix("server-")?
                .strip_suffix(".bin")?
                .parse()
                .ok()
        })
        .filter(|c| (1..=takers).all(|i| names.contains(&format!("taker-{i}-{c}.bin"))))
        .collect();
    cycles.sort_unstable();
    cycles
}

/// Waits (bounded) until no process of the run in `run` is left.
pub fn wait_gone(run: &Path) {
    let needle = run.to_str().unwrap();
    let until = Instant::now() + Duration::from_secs(10);
    while !processes_with(needle).is_empty() {
        assert!(
            Instant::now() < until,
            "processes of {needle} still running: {:?}",
            processes_with(needle)
        );
        std::thread::sleep(Duration::from_millis(20));
    }
}

/// Starts `aarl run FLAGS --out run` and returns once it has `want` complete checkpoints
/// (bounded); the run is still going then.
#[allow(
    clippy::zombie_processes,
    reason = "the launcher is returned to the caller, who waits for it"
)]
pub fn start_until_checkpoints(run: &Path, flags: &[&str], takers: usize, want: usize) -> Child {
    let mut child = aarl()
        .arg("run")
        .args(flags)
        .arg("--out")
        .arg(run)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let until = Instant::now() + Duration::from_secs(120);
    while complete_checkpoints(run, takers).len() < want {
        if let Some(status) = child.try_wait().unwrap() {
            panic!("the run ended ({status}) before it had {want} checkpoint(s)");
        }
        assert!(Instant::now() < until, "no checkpoint within 120 s");
        std::thread::sleep(Duration::from_millis(2));
    }
    child
}
