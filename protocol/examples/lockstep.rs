//! Bare lock-step exchange over iceoryx2 shared memory between real processes: a server and N
//! taker processes (this binary re-spawned), each decision step being observation → every
//! taker publishes its arguments and waits for its N−1 teammates' → action → server has all N
//! actions. No simulation, no learning: this is the transport's share of a decision step.
//!
//! ```text
//! cargo run -p aarl-protocol --release --example lockstep -- [--takers 2,3,4] [--spin-us 0,30]
//!     [--steps 20000] [--warmup 2000] [--files]
//! ```
//!
//! Every run gets its own domain, which is removed at the end (the binary fails if a file of
//! it is left behind).

use aarl_protocol::shm::{
    Domain, ExchangeStats, LatencySummary, Received, ServerPorts, StatsRecord, TakerPorts,
    WaitStrategy, domain_leftovers, ipc, remove_domain_resources,
};
use aarl_protocol::{
    ActionMsg, ArgumentMsg, Header, MAX_TAKERS, Observation, SERVER_SENDER, TakerAction,
};
use hdrhistogram::Histogram;
use std::io::{BufRead, BufReader};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

const DEADLINE: Duration = Duration::from_secs(10);

#[derive(Debug)]
struct Options {
    takers: Vec<usize>,
    spins_us: Vec<u64>,
    steps: u64,
    warmup: u64,
    files: bool,
}

fn parse_list<T: std::str::FromStr>(flag: &str, value: Option<String>) -> Result<Vec<T>, String> {
    let value = value.ok_or(format!("{flag} needs a value"))?;
    value
        .split(',')
        .map(|v| {
            v.trim()
                .parse()
                .map_err(|_| format!("{flag}: cannot parse {v:?}"))
        })
        .collect()
}

fn parse_one<T: std::str::FromStr>(flag: &str, value: Option<String>) -> Result<T, String> {
    let value = value.ok_or(format!("{flag} needs a value"))?;
    value
        .parse()
        .map_err(|_| format!("{flag}: cannot parse {value:?}"))
}

fn parse(mut args: impl Iterator<Item = String>) -> Result<Options, String> {
    let mut o = Options {
        takers: vec![2, 3, 4],
        spins_us: vec![0, 30],
        steps: 20_000,
        warmup: 2_000,
        files: false,
    };
    while let Some(flag) = args.next() {
        match flag.as_str() {
            "--takers" => o.takers = parse_list(&flag, args.next())?,
            "--spin-us" => o.spins_us = parse_list(&flag, args.next())?,
            "--steps" => o.steps = parse_one(&flag, args.next())?,
            "--warmup" => o.warmup = parse_one(&flag, args.next())?,
            "--files" => o.files = true,
            "--bench" => {}
            other => return Err(format!("unknown argument {other:?}")),
        }
    }
    if o.takers.iter().any(|&n| n == 0 || n > MAX_TAKERS) {
        return Err(format!("--takers must be within 1..={MAX_TAKERS}"));
    }
    Ok(o)
}

fn main() {
    let mut args = std::env::args().skip(1).peekable();
    if args.peek().map(String::as_str) == Some("taker") {
        args.next();
        if let Err(e) = taker_process(args) {
            eprintln!("lockstep taker: {e}");
            std::process::exit(1);
        }
        return;
    }
    let options = match parse(args) {
        Ok(o) => o,
        Err(e) => {
            eprintln!("lockstep: {e}");
            std::process::exit(2);
        }
    };
    println!(
        "{:>6} {:>8} {:>8} {:>10} {:>9} {:>9} {:>9} {:>9} {:>11} {:>9}",
        "takers",
        "spin_us",
        "steps",
        "steps/s",
        "mean_us",
        "p50_us",
        "p99_us",
        "max_us",
        "exch_p50_us",
        "rejected"
    );
    let mut failed = false;
    for &n in &options.takers {
        for &spin in &options.spins_us {
            if let Err(e) = measure(&options, n, spin) {
                eprintln!("lockstep: {n} takers, spin {spin} µs: {e}");
                failed = true;
            }
        }
    }
    if failed {
        std::process::exit(1);
    }
}

fn unique_run_id(n: usize, spin: u64) -> u64 {
    let nanos = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.subsec_nanos())
        .unwrap_or(0);
    (u64::from(std::process::id()) << 32) ^ (u64::from(nanos) << 8) ^ ((n as u64) << 4) ^ spin
}

fn measure(o: &Options, n: usize, spin_us: u64) -> Result<(), String> {
    let run = unique_run_id(n, spin_us);
    let result = measure_in_domain(o, run, n, spin_us);
    remove_domain_resources(run).map_err(|e| format!("cleanup: {e}"))?;
    let left = domain_leftovers(run);
    if !left.is_empty() {
        return Err(format!("files left behind: {left:?}"));
    }
    result
}

fn measure_in_domain(o: &Options, run: u64, n: usize, spin_us: u64) -> Result<(), String> {
    let wait = WaitStrategy::spin_then_block(Duration::from_micros(spin_us));
    let domain = Domain::new(run).map_err(|e| e.to_string())?;
    let mut server =
        ServerPorts::<ipc::Service>::create(&domain, n, wait).map_err(|e| e.to_string())?;
    let exe = std::env::current_exe().map_err(|e| e.to_string())?;
    let mut children: Vec<Child> = Vec::with_capacity(n);
    for me in 0..n {
        let child = Command::new(&exe)
            .args([
                "taker",
                &run.to_string(),
                &me.to_string(),
                &n.to_string(),
                &spin_us.to_string(),
            ])
            .stdout(Stdio::piped())
            .spawn()
            .map_err(|e| format!("spawn taker {me}: {e}"))?;
        children.push(child);
    }
    let outcome = drive(o, &mut server, run, n);
    if outcome.is_err() {
        let _ = server.stop();
    }
    let records = reap(&mut children);
    if o.files {
        for f in domain_leftovers(run) {
            println!("  file: {}", f.display());
        }
    }
    drop(server);
    let (steps_hist, elapsed) = outcome?;
    let records = records?;
    let mut merged = ExchangeStats::default();
    for r in &records {
        merged.merge(&ExchangeStats::from_record(r));
    }
    let step = LatencySummary::from_ns(&steps_hist);
    let exchange = LatencySummary::from_ns(merged.exchange_latency_ns());
    let counted = steps_hist.len();
    println!(
        "{:>6} {:>8} {:>8} {:>10.0} {:>9.1} {:>9.1} {:>9.1} {:>9.1} {:>11.1} {:>9}",
        n,
        spin_us,
        counted,
        counted as f64 / elapsed.as_secs_f64(),
        step.mean,
        step.p50,
        step.p99,
        step.max,
        exchange.p50,
        merged.rejected.total()
    );
    Ok(())
}

/// The server's loop: returns the per-step histogram (ns) and the wall time of the counted
/// steps.
fn drive(
    o: &Options,
    server: &mut ServerPorts<ipc::Service>,
    run: u64,
    n: usize,
) -> Result<(Histogram<u64>, Duration), String> {
    server
        .wait_for_takers(DEADLINE)
        .map_err(|e| e.to_string())?;
    let mut hist =
        Histogram::<u64>::new_with_bounds(1, 60_000_000_000, 3).map_err(|e| e.to_string())?;
    let mut out = [ActionMsg::default(); MAX_TAKERS];
    let mut obs = Observation {
        takers: n as u32,
        decision_due: 1,
        ..Observation::default()
    };
    let mut counted_start = Instant::now();
    for cycle in 0..o.warmup + o.steps {
        if cycle == o.warmup {
            counted_start = Instant::now();
        }
        let t0 = Instant::now();
        obs.header = Header::new(SERVER_SENDER, run, 0, cycle);
        for i in 0..n {
            obs.observer = i as u32;
            server
                .publish_observation(i, &obs)
                .map_err(|e| e.to_string())?;
        }
        server
            .collect_actions(cycle, t0 + DEADLINE, &mut out)
            .map_err(|e| e.to_string())?;
        if cycle >= o.warmup {
            hist.saturating_record(t0.elapsed().as_nanos() as u64);
        }
    }
    let elapsed = counted_start.elapsed();
    if server.stats().rejected.total() != 0 {
        return Err(format!(
            "server rejected {} messages",
            server.stats().rejected.total()
        ));
    }
    server.stop().map_err(|e| e.to_string())?;
    Ok((hist, elapsed))
}

/// Waits (bounded) for every taker to exit and reads the stats line each printed.
fn reap(children: &mut [Child]) -> Result<Vec<StatsRecord>, String> {
    let deadline = Instant::now() + DEADLINE;
    let mut records = Vec::with_capacity(children.len());
    let mut error = None;
    for (me, child) in children.iter_mut().enumerate() {
        let status = loop {
            match child.try_wait() {
                Ok(Some(status)) => break Some(status),
                Ok(None) if Instant::now() < deadline => {
                    // Reaping a process, not synchronising messages.
                    std::thread::sleep(Duration::from_millis(2));
                }
                Ok(None) | Err(_) => {
                    let _ = child.kill();
                    let _ = child.wait();
                    break None;
                }
            }
        };
        let mut line = String::new();
        if let Some(stdout) = child.stdout.take() {
            let _ = BufReader::new(stdout).read_line(&mut line);
        }
        match (status, parse_record(&line)) {
            (Some(s), Some(r)) if s.success() => records.push(r),
            (s, _) => {
                error.get_or_insert(format!("taker {me} ended with {s:?}, stats line {line:?}"));
            }
        }
    }
    match error {
        Some(e) => Err(e),
        None => Ok(records),
    }
}

/// The stats line: counts and the exchange histogram's buckets, space-separated.
fn format_record(r: &StatsRecord) -> String {
    let mut s = format!(
        "stats {} {} {}",
        r.argument_messages_received,
        r.rejected.iter().map(|(_, n)| n).sum::<u64>(),
        r.exchange_latency_ns.len()
    );
    for (v, c) in &r.exchange_latency_ns {
        s.push_str(&format!(" {v}:{c}"));
    }
    s
}

fn parse_record(line: &str) -> Option<StatsRecord> {
    let mut parts = line.split_whitespace();
    if parts.next()? != "stats" {
        return None;
    }
    let received = parts.next()?.parse().ok()?;
    let rejected: u64 = parts.next()?.parse().ok()?;
    let buckets: usize = parts.next()?.parse().ok()?;
    let mut r = StatsRecord {
        argument_messages_received: received,
        ..StatsRecord::default()
    };
    if rejected > 0 {
        r.rejected
            .push((aarl_protocol::shm::RejectReason::Stale, rejected));
    }
    for _ in 0..buckets {
        let (v, c) = parts.next()?.split_once(':')?;
        r.exchange_latency_ns
            .push((v.parse().ok()?, c.parse().ok()?));
    }
    Some(r)
}

fn taker_process(mut args: impl Iterator<Item = String>) -> Result<(), String> {
    let run: u64 = parse_one("run", args.next())?;
    let me: usize = parse_one("me", args.next())?;
    let n: usize = parse_one("takers", args.next())?;
    let spin_us: u64 = parse_one("spin", args.next())?;
    let wait = WaitStrategy::spin_then_block(Duration::from_micros(spin_us));
    let domain = Domain::new(run).map_err(|e| e.to_string())?;
    let mut ports =
        TakerPorts::<ipc::Service>::open(&domain, me, n, wait).map_err(|e| e.to_string())?;
    let mut obs = Observation::default();
    let mut teammates = [[0u64; aarl_protocol::ARGUMENT_WORDS]; MAX_TAKERS];
    loop {
        let received = ports
            .receive_observation(Instant::now() + DEADLINE, &mut obs)
            .map_err(|e| e.to_string())?;
        if received == Received::Stop {
            break;
        }
        let cycle = obs.header.cycle;
        let mut bits = [0u64; aarl_protocol::ARGUMENT_WORDS];
        bits[me % bits.len()] = cycle;
        let header = Header::new(me as u32, run, 0, cycle);
        ports
            .publish_arguments(&ArgumentMsg::new(header, bits))
            .map_err(|e| e.to_string())?;
        ports
            .collect_arguments(cycle, Instant::now() + DEADLINE, |s, b| {
                teammates[s as usize] = *b;
                true
            })
            .map_err(|e| e.to_string())?;
        let digest = teammates[..n]
            .iter()
            .flatten()
            .fold(0u64, |h, w| h.rotate_left(5) ^ w);
        ports
            .publish_action(&ActionMsg::new(
                header,
                TakerAction::TackleBall,
                None,
                digest,
            ))
            .map_err(|e| e.to_string())?;
    }
    println!("{}", format_record(&ports.stats().to_record()));
    Ok(())
}
