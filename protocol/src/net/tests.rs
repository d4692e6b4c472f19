//! The Zenoh transport over loopback, server and takers as threads of this test.

use super::{NetServerPorts, NetTakerPorts};
use crate::shm::{CollectError, Received};
use crate::{
    ActionMsg, ArgumentBits, ArgumentMsg, Header, Observation, SERVER_SENDER, TakerAction,
};
use std::time::{Duration, Instant};

const RUN: u64 = 0x5eed_0000_0000_0001;
const PATIENCE: Duration = Duration::from_secs(10);

fn server(takers: usize, run: u64) -> (NetServerPorts, String) {
    let endpoint = super::free_loopback_endpoint().unwrap();
    let ports = NetServerPorts::open(&endpoint, run, takers).unwrap();
    (ports, endpoint)
}

fn observation(run: u64, me: usize, takers: usize, cycle: u64) -> Observation {
    Observation {
        header: Header::new(SERVER_SENDER, run, 1, cycle),
        observer: me as u32,
        takers: takers as u32,
        decision_due: 1,
        ..Observation::default()
    }
}

/// Each taker: per decision, publish bits {me + cycle}, collect the teammates', act with
/// a digest of what it got.
fn taker_loop(endpoint: String, run: u64, me: usize, takers: usize) -> Vec<u64> {
    let mut ports = NetTakerPorts::open(&endpoint, PATIENCE, run, me, takers).unwrap();
    let mut obs = Observation::default();
    let mut digests = Vec::new();
    loop {
        let deadline = Instant::now() + Duration::from_secs(10);
        match ports.receive_observation(deadline, &mut obs).unwrap() {
            Received::Stop => break,
            Received::Observation => {}
        }
        let c = obs.header.cycle;
        let mut bits = ArgumentBits::default();
        bits[0] = 1 << ((me as u64 + c) % 64);
        ports
            .publish_arguments(&ArgumentMsg::new(Header::new(me as u32, run, 1, c), bits))
            .unwrap();
        let mut union = bits[0];
        ports
            .collect_arguments(c, deadline, |_, b| {
                union |= b[0];
                true
            })
            .unwrap();
        digests.push(union);
        let header = Header::new(me as u32, run, 1, c);
        ports
            .publish_action(&ActionMsg::new(
                header,
                TakerAction::TackleBall,
                None,
                union,
            ))
            .unwrap();
    }
    digests
}

#[test]
fn lock_step_over_loopback_delivers_every_message() {
    let takers = 3;
    let (mut server, endpoint) = server(takers, RUN);
    let handles: Vec<_> = (0..takers)
        .map(|me| {
            let e = endpoint.clone();
            std::thread::spawn(move || taker_loop(e, RUN, me, takers))
        })
        .collect();
    server.wait_for_takers(PATIENCE).unwrap();
    let mut out = [ActionMsg::default(); crate::MAX_TAKERS];
    for d in 0..50u64 {
        let cycle = 5 * d + 5;
        for i in 0..takers {
            server
                .publish_observation(i, &observation(RUN, i, takers, cycle))
                .unwrap();
        }
        server
            .collect_actions(cycle, Instant::now() + Duration::from_secs(10), &mut out)
            .unwrap();
        let expected: u64 = (0..takers).map(|i| 1 << ((i as u64 + cycle) % 64)).sum();
        for a in &out[..takers] {
            assert_eq!(a.grounded_digest, expected, "cycle {cycle}");
        }
    }
    server.stop(Duration::from_secs(5)).unwrap();
    for h in handles {
        assert_eq!(h.join().unwrap().len(), 50);
    }
    let s = server.stats();
    assert_eq!((s.observations_sent, s.actions_received), (150, 150));
    assert_eq!(s.rejected.total(), 0);
}

#[test]
fn a_taker_that_leaves_ends_the_wait_at_once_naming_it() {
    let run = RUN + 1;
    let (mut server, endpoint) = server(2, run);
    let keep = NetTakerPorts::open(&endpoint, PATIENCE, run, 0, 2).unwrap();
    let gone = NetTakerPorts::open(&endpoint, PATIENCE, run, 1, 2).unwrap();
    server.wait_for_takers(PATIENCE).unwrap();
    drop(gone);
    let mut out = [ActionMsg::default(); crate::MAX_TAKERS];
    let start = Instant::now();
    let err = server
        .collect_actions(5, start + Duration::from_secs(30), &mut out)
        .unwrap_err();
    assert!(
        start.elapsed() < Duration::from_secs(2),
        "{:?}",
        start.elapsed()
    );
    match err {
        CollectError::Left { left, .. } => assert_eq!(left.to_string(), "2"),
        e => panic!("{e}"),
    }
    drop(keep);
}

#[test]
fn a_taker_of_another_setup_is_not_counted_as_hello() {
    let run = RUN + 2;
    let (mut server, endpoint) = server(2, run);
    let _wrong = NetTakerPorts::open(&endpoint, PATIENCE, run, 0, 3).unwrap();
    let err = server
        .wait_for_takers(Duration::from_millis(800))
        .unwrap_err();
    assert!(err.to_string().contains("missing taker(s) 1, 2"), "{err}");
    assert!(server.stats().rejected.total() >= 1);
}

#[test]
fn a_taker_without_a_server_gives_up_after_its_patience() {
    let start = Instant::now();
    let err =
        NetTakerPorts::open("tcp/127.0.0.1:9", Duration::from_millis(300), RUN, 0, 2).unwrap_err();
    assert!(start.elapsed() < Duration::from_secs(5));
    assert!(err.to_string().contains("tcp/127.0.0.1:9"), "{err}");
}
