//! The message exchange allocates nothing per message once the ports are open: counted with a
//! global allocator over many warmed-up lock-step rounds, for both service types and both
//! wait strategies (including waits that run into their deadline).

use aarl_protocol::shm::{
    Domain, Received, ServerPorts, ShmError, TakerPorts, WaitStrategy, ipc, local,
    remove_domain_resources,
};
use aarl_protocol::shm::Service;
use aarl_protocol::{
    ARGUMENT_WORDS, ActionMsg, ArgumentMsg, Header, MAX_TAKERS, Observation, SERVER_SENDER,
    TakerAction,
};
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::time::{Duration, Instant};

struct Counting;

thread_local! {
    static ALLOCATIONS: Cell<u64> = const { Cell::new(0) };
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.with(|c| c.set(c.get() + 1));
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCATIONS.with(|c| c.set(c.get() + 1));
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn allocations() -> u64 {
    ALLOCATIONS.with(Cell::get)
}

const LONG: Duration = Duration::from_secs(20);

/// One lock-step decision driven by hand in this thread, plus one wait that times out.
fn round<S: Service>(
    run: u64,
    cycle: u64,
    server: &mut ServerPorts<S>,
    takers: &mut [TakerPorts<S>],
    obs: &mut Observation,
) {
    let n = takers.len();
    for i in 0..n {
        let o = Observation {
            header: Header::new(SERVER_SENDER, run, 0, cycle),
            observer: i as u32,
            takers: n as u32,
            decision_due: 1,
            ..Observation::default()
        };
        server.publish_observation(i, &o).unwrap();
    }
    for (me, t) in takers.iter_mut().enumerate() {
        assert_eq!(t.receive_observation(Instant::now() + LONG, obs).unwrap(), Received::Observation);
        let bits = [cycle ^ me as u64; ARGUMENT_WORDS];
        t.publish_arguments(&ArgumentMsg::new(Header::new(me as u32, run, 0, cycle), bits))
            .unwrap();
    }
    let mut all = [[0u64; ARGUMENT_WORDS]; MAX_TAKERS];
    for (me, t) in takers.iter_mut().enumerate() {
        t.collect_arguments(cycle, Instant::now() + LONG, &mut all, |_, _| true).unwrap();
        let header = Header::new(me as u32, run, 0, cycle);
        t.publish_action(&ActionMsg::new(header, TakerAction::TackleBall, 1)).unwrap();
    }
    let mut out = [ActionMsg::default(); MAX_TAKERS];
    server.collect_actions(cycle, Instant::now() + LONG, &mut out).unwrap();
    let timeout = takers[0].receive_observation(Instant::now() + Duration::from_micros(50), obs);
    assert!(matches!(timeout, Err(ShmError::NoObservation { .. })));
}

fn allocations_per_round<S: Service>(run: u64, wait: WaitStrategy) -> u64 {
    let n = 3;
    let domain = Domain::new(run).unwrap();
    let mut server = ServerPorts::<S>::create(&domain, n, wait).unwrap();
    let mut takers: Vec<_> =
        (0..n).map(|i| TakerPorts::<S>::open(&domain, i, n, wait).unwrap()).collect();
    server.wait_for_takers(LONG).unwrap();
    let mut obs = Observation::default();
    for cycle in 0..50 {
        round(run, cycle, &mut server, &mut takers, &mut obs);
    }
    let before = allocations();
    for cycle in 50..550 {
        round(run, cycle, &mut server, &mut takers, &mut obs);
    }
    allocations() - before
}

fn run_id(k: u64) -> u64 {
    (u64::from(std::process::id()) << 24) | (k << 4) | 0xc
}

#[test]
fn local_exchange_allocates_nothing_per_message() {
    for (k, wait) in [WaitStrategy::blocking(), WaitStrategy::default()].into_iter().enumerate() {
        assert_eq!(allocations_per_round::<local::Service>(run_id(k as u64), wait), 0, "{wait:?}");
    }
}

#[test]
fn ipc_exchange_allocates_nothing_per_message() {
    for (k, wait) in [WaitStrategy::blocking(), WaitStrategy::default()].into_iter().enumerate() {
        let run = run_id(10 + k as u64);
        let count = allocations_per_round::<ipc::Service>(run, wait);
        remove_domain_resources(run).unwrap();
        assert_eq!(count, 0, "{wait:?}");
    }
}

#[test]
fn probe() {
    let run = run_id(99);
    let n = 3;
    let wait = WaitStrategy::blocking();
    let domain = Domain::new(run).unwrap();
    let mut server = ServerPorts::<local::Service>::create(&domain, n, wait).unwrap();
    let mut takers: Vec<_> =
        (0..n).map(|i| TakerPorts::<local::Service>::open(&domain, i, n, wait).unwrap()).collect();
    server.wait_for_takers(LONG).unwrap();
    let mut obs = Observation::default();
    for cycle in 0..50 {
        round(run, cycle, &mut server, &mut takers, &mut obs);
    }
    let cycle = 50;
    let a = allocations();
    let o = Observation { header: Header::new(SERVER_SENDER, run, 0, cycle), observer: 0, takers: 3, decision_due: 1, ..Observation::default() };
    server.publish_observation(0, &o).unwrap();
    let b = allocations();
    takers[0].receive_observation(Instant::now() + LONG, &mut obs).unwrap();
    let c = allocations();
    takers[0].publish_arguments(&ArgumentMsg::new(Header::new(0, run, 0, cycle), [0; 5])).unwrap();
    let d = allocations();
    let header = Header::new(0, run, 0, cycle);
    takers[0].publish_action(&ActionMsg::new(header, TakerAction::TackleBall, 1)).unwrap();
    let e = allocations();
    let _ = takers[1].receive_observation(Instant::now() + Duration::from_micros(50), &mut obs);
    let f = allocations();
    eprintln!("publish_obs {} receive {} pub_args {} pub_action {} timeout {}", b - a, c - b, d - c, e - d, f - e);
}
