//! Transport tests: single-threaded ones drive server and takers by hand (deterministic), the
//! lock-step ones run one thread per participant over `local::Service`, and one runs over
//! `ipc::Service` to check that the domain cleanup leaves no file behind.

use super::*;
use crate::{
    ActionMsg, ArgumentBits, ArgumentMsg, DECISION_PERIOD, Header, MAX_TAKERS, Observation,
    PROTOCOL_VERSION, SERVER_SENDER, TakerAction,
};
use std::time::{Duration, Instant};

/// Generous bound for waits that must succeed; a broken peer fails the test instead of
/// hanging it.
const LONG: Duration = Duration::from_secs(20);
/// Bound for waits that are expected to run out.
const SHORT: Duration = Duration::from_millis(30);

fn run_id(test: u64) -> u64 {
    (u64::from(std::process::id()) << 20) | (test << 4) | 0xa
}

fn soon(d: Duration) -> Instant {
    Instant::now() + d
}

fn observation(run: u64, me: usize, takers: usize, cycle: u64, decision: bool) -> Observation {
    Observation {
        header: Header::new(SERVER_SENDER, run, 0, cycle),
        observer: me as u32,
        takers: takers as u32,
        decision_due: u8::from(decision),
        ..Observation::default()
    }
}

/// The argument bits taker `me` "has" at `cycle`: distinct per taker and cycle.
fn bits_of(me: usize, cycle: u64) -> ArgumentBits {
    let mut b = [0u64; crate::ARGUMENT_WORDS];
    b[me % crate::ARGUMENT_WORDS] = cycle.wrapping_mul(0x9e37_79b9_7f4a_7c15) | 1 << me;
    b[(me + 1) % crate::ARGUMENT_WORDS] = me as u64 + 1;
    b
}

fn digest(all: &[ArgumentBits]) -> u64 {
    all.iter().flatten().fold(0xcbf2_9ce4_8422_2325u64, |h, w| {
        (h ^ w).wrapping_mul(0x100_0000_01b3)
    })
}

/// `collect_arguments` keeping what `valid` accepts in `out[sender]`.
fn collect<S: Service>(
    taker: &mut TakerPorts<S>,
    cycle: u64,
    deadline: Instant,
    out: &mut [ArgumentBits; MAX_TAKERS],
    mut valid: impl FnMut(u32, &ArgumentBits) -> bool,
) -> Result<(), CollectError> {
    taker.collect_arguments(cycle, deadline, |sender, bits| {
        let ok = valid(sender, bits);
        if ok {
            out[sender as usize] = *bits;
        }
        ok
    })
}

fn setup(
    run: u64,
    takers: usize,
) -> (
    Domain,
    ServerPorts<local::Service>,
    Vec<TakerPorts<local::Service>>,
) {
    let domain = Domain::new(run).unwrap();
    let mut server =
        ServerPorts::<local::Service>::create(&domain, takers, WaitStrategy::blocking()).unwrap();
    let ports: Vec<_> = (0..takers)
        .map(|i| TakerPorts::open(&domain, i, takers, WaitStrategy::blocking()).unwrap())
        .collect();
    assert!(ports.iter().all(|t| t.hello_sent()));
    server.wait_for_takers(LONG).unwrap();
    (domain, server, ports)
}

fn action(run: u64, sender: u32, cycle: u64) -> ActionMsg {
    ActionMsg::new(
        Header::new(sender, run, 0, cycle),
        TakerAction::TackleBall,
        None,
        7,
    )
}

#[test]
fn actions_from_another_run_version_cycle_or_sender_are_rejected_and_counted() {
    let run = run_id(1);
    let (_d, mut server, mut takers) = setup(run, 2);
    let cycle = 10;
    let mut bad_version = action(run, 0, cycle);
    bad_version.header.version = PROTOCOL_VERSION + 1;
    let mut bad_code = action(run, 0, cycle);
    bad_code.action = 1;
    // Each taker's queue holds ACTION_BUFFER messages, so the bad ones go in two rounds.
    for msg in [
        bad_version,
        action(run ^ 1, 0, cycle),
        action(run, 0, cycle - 5),
        action(run, 0, cycle + 5),
    ] {
        takers[0].publish_action(&msg).unwrap();
    }
    takers[1].publish_action(&action(run, 1, cycle)).unwrap();
    let mut out = [ActionMsg::default(); MAX_TAKERS];
    match server.collect_actions(cycle, soon(SHORT), &mut out) {
        Err(CollectError::Missing { missing, .. }) => assert_eq!(missing, TakerSet::EMPTY.with(0)),
        r => panic!("unexpected {r:?}"),
    }
    for msg in [
        action(run, 5, cycle),
        action(run, SERVER_SENDER, cycle),
        bad_code,
        action(run, 0, cycle),
    ] {
        takers[0].publish_action(&msg).unwrap();
    }
    takers[1].publish_action(&action(run, 1, cycle)).unwrap();
    takers[1].publish_action(&action(run, 1, cycle)).unwrap();
    server.collect_actions(cycle, soon(LONG), &mut out).unwrap();
    assert_eq!(out[0].header.sender, 0);
    assert_eq!(out[1].header.sender, 1);
    let r = &server.stats().rejected;
    assert_eq!(r.get(RejectReason::Version), 1);
    assert_eq!(r.get(RejectReason::Run), 1);
    assert_eq!(r.get(RejectReason::Stale), 1);
    assert_eq!(r.get(RejectReason::Future), 1);
    assert_eq!(r.get(RejectReason::Sender), 2);
    assert_eq!(r.get(RejectReason::Action), 1);
    assert_eq!(r.get(RejectReason::Duplicate), 1);
    assert_eq!(r.total(), 8);
    assert_eq!(server.stats().actions_received, 3);
}

#[test]
fn action_deadline_names_the_missing_taker() {
    let run = run_id(2);
    let (_d, mut server, mut takers) = setup(run, 3);
    takers[0].publish_action(&action(run, 0, 0)).unwrap();
    takers[2].publish_action(&action(run, 2, 0)).unwrap();
    let mut out = [ActionMsg::default(); MAX_TAKERS];
    let err = server
        .collect_actions(0, soon(SHORT), &mut out)
        .unwrap_err();
    match err {
        CollectError::Missing {
            missing, cycle: 0, ..
        } => {
            assert_eq!(missing, TakerSet::EMPTY.with(1));
        }
        e => panic!("unexpected {e}"),
    }
    assert!(err.to_string().contains("taker(s) 2"), "1-based: {err}");
    assert_eq!(out[0].header.sender, 0);
    assert_eq!(out[2].header.sender, 2);
    assert_eq!(server.stats().missed_deadlines, 1);
}

#[test]
fn an_invalid_action_code_ends_the_wait_with_rejected() {
    let run = run_id(3);
    let (_d, mut server, mut takers) = setup(run, 2);
    let mut bad = action(run, 1, 0);
    bad.action = 99;
    takers[0].publish_action(&action(run, 0, 0)).unwrap();
    takers[1].publish_action(&bad).unwrap();
    let mut out = [ActionMsg::default(); 2];
    match server.collect_actions(0, soon(LONG), &mut out) {
        Err(CollectError::Rejected { rejected, .. }) => {
            assert_eq!(rejected, TakerSet::EMPTY.with(1))
        }
        r => panic!("unexpected {r:?}"),
    }
}

#[test]
fn invalid_observations_are_rejected_and_the_valid_one_delivered() {
    let run = run_id(4);
    let (_d, mut server, mut takers) = setup(run, 2);
    let mut wrong_version = observation(run, 0, 2, 1, false);
    wrong_version.header.version = 0;
    let mut from_a_taker = observation(run, 0, 2, 1, false);
    from_a_taker.header.sender = 1;
    let sent = [
        observation(run, 0, 2, 3, true),
        observation(run ^ 7, 0, 2, 4, false),
        wrong_version,
        observation(run, 1, 2, 4, false),
        observation(run, 0, 3, 4, false),
        observation(run, 0, 2, 3, false),
        from_a_taker,
        observation(run, 0, 2, 6, false),
    ];
    for obs in &sent {
        server.publish_observation(0, obs).unwrap();
    }
    let mut got = Observation::default();
    let t = &mut takers[0];
    assert_eq!(
        t.receive_observation(soon(LONG), &mut got).unwrap(),
        Received::Observation
    );
    assert_eq!(got.header.cycle, 3);
    assert!(got.is_decision());
    assert_eq!(
        t.receive_observation(soon(LONG), &mut got).unwrap(),
        Received::Observation
    );
    assert_eq!(got.header.cycle, 6);
    let r = &t.stats().rejected;
    assert_eq!(r.get(RejectReason::Run), 1);
    assert_eq!(r.get(RejectReason::Version), 1);
    assert_eq!(r.get(RejectReason::Observer), 1);
    assert_eq!(r.get(RejectReason::Takers), 1);
    assert_eq!(r.get(RejectReason::Stale), 1);
    assert_eq!(r.get(RejectReason::Sender), 1);
    assert_eq!(t.stats().observation_gaps, 2);
    assert!(matches!(
        t.receive_observation(soon(SHORT), &mut got),
        Err(ReceiveError::Timeout { .. })
    ));
    assert!(server.publish_observation(2, &sent[0]).is_err());
}

#[test]
fn stop_arrives_after_the_observations_sent_before_it() {
    let run = run_id(5);
    let (_d, mut server, mut takers) = setup(run, 2);
    server
        .publish_observation(1, &observation(run, 1, 2, 0, true))
        .unwrap();
    server.stop().unwrap();
    let mut got = Observation::default();
    assert_eq!(
        takers[1].receive_observation(soon(LONG), &mut got).unwrap(),
        Received::Observation
    );
    assert_eq!(
        takers[1].receive_observation(soon(LONG), &mut got).unwrap(),
        Received::Stop
    );
    assert_eq!(
        takers[0].receive_observation(soon(LONG), &mut got).unwrap(),
        Received::Stop
    );
}

fn arguments(run: u64, sender: usize, cycle: u64) -> ArgumentMsg {
    ArgumentMsg::new(
        Header::new(sender as u32, run, 0, cycle),
        bits_of(sender, cycle),
    )
}

#[test]
fn an_early_future_cycle_argument_message_is_kept_for_its_cycle() {
    let run = run_id(6);
    let (_d, _server, mut takers) = setup(run, 3);
    let c = 20;
    let next = c + DECISION_PERIOD;
    // Taker 1 is fast: it has sent cycle c and already the next decision's message before
    // taker 0 collects cycle c; taker 2 is slow and sends c only now.
    takers[1].publish_arguments(&arguments(run, 1, c)).unwrap();
    takers[1]
        .publish_arguments(&arguments(run, 1, next))
        .unwrap();
    takers[2].publish_arguments(&arguments(run, 2, c)).unwrap();
    let mut out = [[0u64; crate::ARGUMENT_WORDS]; MAX_TAKERS];
    collect(&mut takers[0], c, soon(LONG), &mut out, |_, _| true).unwrap();
    assert_eq!(out[1], bits_of(1, c));
    assert_eq!(out[2], bits_of(2, c));
    takers[2]
        .publish_arguments(&arguments(run, 2, next))
        .unwrap();
    collect(&mut takers[0], next, soon(LONG), &mut out, |_, _| true).unwrap();
    assert_eq!(out[1], bits_of(1, next));
    assert_eq!(out[2], bits_of(2, next));
    assert_eq!(takers[0].stats().rejected.total(), 0);
    assert_eq!(takers[0].stats().argument_messages_received, 4);
    assert_eq!(takers[0].stats().exchange_latency_ns().len(), 2);
}

#[test]
fn a_teammate_that_skipped_a_cycle_is_named_and_its_later_message_kept() {
    let run = run_id(7);
    let (_d, _server, mut takers) = setup(run, 2);
    let c = 5;
    let next = c + DECISION_PERIOD;
    takers[1]
        .publish_arguments(&arguments(run, 1, c - DECISION_PERIOD))
        .unwrap();
    takers[1]
        .publish_arguments(&arguments(run, 1, next))
        .unwrap();
    let mut out = [[0u64; crate::ARGUMENT_WORDS]; MAX_TAKERS];
    match collect(&mut takers[0], c, soon(LONG), &mut out, |_, _| true) {
        Err(CollectError::Missing { missing, cycle, .. }) => {
            assert_eq!((missing, cycle), (TakerSet::EMPTY.with(1), c));
        }
        r => panic!("unexpected {r:?}"),
    }
    assert_eq!(takers[0].stats().rejected.get(RejectReason::Stale), 1);
    collect(&mut takers[0], next, soon(LONG), &mut out, |_, _| true).unwrap();
    assert_eq!(out[1], bits_of(1, next));
}

#[test]
fn invalid_argument_messages_are_rejected() {
    let run = run_id(8);
    let (_d, _server, mut takers) = setup(run, 3);
    let c = 0;
    let mut wrong_version = arguments(run, 1, c);
    wrong_version.header.version = 9;
    let mut impostor = arguments(run, 1, c);
    impostor.header.sender = 2;
    for msg in [
        wrong_version,
        arguments(run ^ 1, 1, c),
        impostor,
        arguments(run, 1, c),
    ] {
        takers[1].publish_arguments(&msg).unwrap();
    }
    takers[2].publish_arguments(&arguments(run, 2, c)).unwrap();
    let mut out = [[0u64; crate::ARGUMENT_WORDS]; MAX_TAKERS];
    // Taker 2's bits fail the receiver's own check (say, an index outside its candidates).
    match collect(&mut takers[0], c, soon(LONG), &mut out, |sender, _| {
        sender != 2
    }) {
        Err(CollectError::Rejected { rejected, .. }) => {
            assert_eq!(rejected, TakerSet::EMPTY.with(2))
        }
        r => panic!("unexpected {r:?}"),
    }
    assert_eq!(out[1], bits_of(1, c));
    let r = &takers[0].stats().rejected;
    assert_eq!(r.get(RejectReason::Version), 1);
    assert_eq!(r.get(RejectReason::Run), 1);
    assert_eq!(r.get(RejectReason::Sender), 1);
    assert_eq!(r.get(RejectReason::Argument), 1);
}

#[test]
fn argument_deadline_names_the_missing_teammates() {
    let run = run_id(9);
    let (_d, _server, mut takers) = setup(run, 4);
    takers[2].publish_arguments(&arguments(run, 2, 0)).unwrap();
    let mut out = [[0u64; crate::ARGUMENT_WORDS]; MAX_TAKERS];
    let err = collect(&mut takers[0], 0, soon(SHORT), &mut out, |_, _| true).unwrap_err();
    assert!(err.to_string().contains("taker(s) 2, 4"), "1-based: {err}");
}

#[test]
fn handshake_names_the_taker_that_never_came() {
    let run = run_id(10);
    let domain = Domain::new(run).unwrap();
    let mut server =
        ServerPorts::<local::Service>::create(&domain, 2, WaitStrategy::blocking()).unwrap();
    let _t0 = TakerPorts::<local::Service>::open(&domain, 0, 2, WaitStrategy::blocking()).unwrap();
    match server.wait_for_takers(SHORT) {
        Err(HandshakeError::Timeout { missing, .. }) => {
            assert_eq!(missing, TakerSet::EMPTY.with(1))
        }
        r => panic!("unexpected {r:?}"),
    }
    assert!(TakerPorts::<local::Service>::open(&domain, 2, 2, WaitStrategy::blocking()).is_err());
    assert!(ServerPorts::<local::Service>::create(&domain, 0, WaitStrategy::blocking()).is_err());
}

#[test]
fn a_raised_stop_flag_ends_the_handshake_at_once() {
    // A server stopped (its launcher died) before its takers came must not sit out the
    // handshake timeout.
    let run = run_id(11);
    let domain = Domain::new(run).unwrap();
    let mut server =
        ServerPorts::<local::Service>::create(&domain, 2, WaitStrategy::blocking()).unwrap();
    let stop = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(true));
    server.abort_on(stop);
    let started = Instant::now();
    match server.wait_for_takers(Duration::from_secs(600)) {
        Err(HandshakeError::Aborted { missing, .. }) => assert_eq!(missing, TakerSet::all(2)),
        r => panic!("unexpected {r:?}"),
    }
    assert!(
        started.elapsed() < Duration::from_secs(60),
        "sat out the timeout"
    );
}

/// One taker's side of the lock-step loop; returns its stats.
fn taker_loop<S: ShmService>(
    domain: Domain,
    me: usize,
    n: usize,
    wait: WaitStrategy,
) -> ExchangeStats {
    let run = domain.run_id();
    let mut ports = TakerPorts::<S>::open(&domain, me, n, wait).unwrap();
    let mut obs = Observation::default();
    let mut all = [[0u64; crate::ARGUMENT_WORDS]; MAX_TAKERS];
    loop {
        match ports.receive_observation(soon(LONG), &mut obs).unwrap() {
            Received::Stop => break,
            Received::Observation if !obs.is_decision() => continue,
            Received::Observation => {}
        }
        let cycle = obs.header.cycle;
        ports.publish_arguments(&arguments(run, me, cycle)).unwrap();
        all[me] = bits_of(me, cycle);
        collect(&mut ports, cycle, soon(LONG), &mut all, |s, b| {
            *b == bits_of(s as usize, cycle)
        })
        .unwrap();
        let msg = ActionMsg::new(
            Header::new(me as u32, run, 0, cycle),
            TakerAction::MarkKeeper(2),
            Some(1),
            digest(&all[..n]),
        );
        ports.publish_action(&msg).unwrap();
    }
    ports.stats().clone()
}

/// Server side: `decisions` lock-step decisions with the non-decision cycles in between.
fn server_loop<S: ShmService>(
    domain: &Domain,
    n: usize,
    decisions: u64,
    wait: WaitStrategy,
    open_takers: impl FnOnce(),
) -> (ExchangeStats, Vec<ExchangeStats>) {
    let run = domain.run_id();
    let mut server = ServerPorts::<S>::create(domain, n, wait).unwrap();
    let handles: Vec<_> = (0..n)
        .map(|me| {
            let d = domain.clone();
            std::thread::spawn(move || taker_loop::<S>(d, me, n, wait))
        })
        .collect();
    open_takers();
    server.wait_for_takers(LONG).unwrap();
    let mut out = [ActionMsg::default(); MAX_TAKERS];
    for d in 0..decisions {
        for offset in 0..DECISION_PERIOD {
            let cycle = d * DECISION_PERIOD + offset;
            for i in 0..n {
                server
                    .publish_observation(i, &observation(run, i, n, cycle, offset == 0))
                    .unwrap();
            }
            if offset == 0 {
                server.collect_actions(cycle, soon(LONG), &mut out).unwrap();
                let first = out[0].grounded_digest;
                assert!(
                    out[..n].iter().all(|a| a.grounded_digest == first),
                    "cycle {cycle}"
                );
                assert!(out[..n].iter().all(|a| a.header.cycle == cycle));
            }
        }
    }
    server.stop().unwrap();
    let takers = handles.into_iter().map(|h| h.join().unwrap()).collect();
    (server.stats().clone(), takers)
}

fn check_lockstep_counts(
    n: usize,
    decisions: u64,
    server: &ExchangeStats,
    takers: &[ExchangeStats],
) {
    assert_eq!(server.actions_received, decisions * n as u64);
    assert_eq!(server.rejected.total(), 0);
    assert_eq!(server.decision_latency_ns().len(), decisions);
    let mut merged = server.clone();
    for t in takers {
        assert_eq!(t.observations_received, decisions * DECISION_PERIOD);
        assert_eq!(t.observation_gaps, 0);
        assert_eq!(t.argument_messages_received, decisions * (n as u64 - 1));
        assert_eq!(t.rejected.total(), 0);
        assert_eq!(
            t.exchange_latency_ns().len(),
            if n > 1 { decisions } else { 0 }
        );
        merged.merge(t);
    }
    let summary = MessageSummary::new(&merged, decisions, n);
    assert_eq!(
        summary.argument_messages,
        decisions * n as u64 * (n as u64 - 1)
    );
    assert_eq!(
        summary.argument_payload_bytes,
        summary.argument_messages * std::mem::size_of::<ArgumentMsg>() as u64
    );
}

#[test]
fn lockstep_rounds_over_threads_blocking() {
    for n in [1, 2, 3] {
        let domain = Domain::new(run_id(20 + n as u64)).unwrap();
        let (s, t) =
            server_loop::<local::Service>(&domain, n, 300, WaitStrategy::blocking(), || {});
        check_lockstep_counts(n, 300, &s, &t);
    }
}

#[test]
fn lockstep_rounds_over_threads_polling() {
    let domain = Domain::new(run_id(30)).unwrap();
    let wait = WaitStrategy::spin_then_block(Duration::from_micros(30));
    let (s, t) = server_loop::<local::Service>(&domain, 4, 300, wait, || {});
    check_lockstep_counts(4, 300, &s, &t);
}

#[test]
fn takers_that_start_before_the_server_still_shake_hands() {
    let run = run_id(31);
    let domain = Domain::new(run).unwrap();
    let n = 2;
    let (tx, rx) = std::sync::mpsc::channel();
    let handles: Vec<_> = (0..n)
        .map(|me| {
            let d = domain.clone();
            let tx = tx.clone();
            std::thread::spawn(move || {
                let mut ports =
                    TakerPorts::<local::Service>::open(&d, me, n, WaitStrategy::blocking())
                        .unwrap();
                let early = ports.hello_sent();
                tx.send(()).unwrap();
                let mut obs = Observation::default();
                let r = ports.receive_observation(soon(LONG), &mut obs).unwrap();
                (early, r, obs.header.cycle)
            })
        })
        .collect();
    for _ in 0..n {
        rx.recv_timeout(LONG).unwrap();
    }
    let mut server =
        ServerPorts::<local::Service>::create(&domain, n, WaitStrategy::blocking()).unwrap();
    server.wait_for_takers(LONG).unwrap();
    for i in 0..n {
        server
            .publish_observation(i, &observation(run, i, n, 42, false))
            .unwrap();
    }
    for h in handles {
        let (early, r, cycle) = h.join().unwrap();
        assert!(!early, "no server yet, so no hello yet");
        assert_eq!((r, cycle), (Received::Observation, 42));
    }
}

/// Removes the domain's files even when the test fails half-way.
struct Cleanup(u64);

impl Drop for Cleanup {
    fn drop(&mut self) {
        let _ = remove_domain_resources(self.0);
    }
}

#[test]
fn ipc_lockstep_leaves_no_file_behind() {
    let run = run_id(40);
    let _cleanup = Cleanup(run);
    let domain = Domain::new(run).unwrap();
    let (s, t) = server_loop::<ipc::Service>(&domain, 2, 50, WaitStrategy::default(), || {});
    check_lockstep_counts(2, 50, &s, &t);
    assert!(
        !domain_leftovers(run).is_empty(),
        "the run created files to clean up"
    );
    assert!(remove_domain_resources(run).unwrap() > 0);
    assert_eq!(domain_leftovers(run), Vec::<std::path::PathBuf>::new());
}
