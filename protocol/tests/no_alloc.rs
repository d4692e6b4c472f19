//! The message exchange allocates nothing of its own per message once the ports are open:
//! counted with a global allocator over many warmed-up lock-step rounds, for both service
//! types and both wait strategies (including waits that run into their deadline).
//!
//! iceoryx2 0.10 itself allocates exactly one small `Arc` (its `ChunkMutSharedState`) for every
//! sample a publisher loans, and every send path (`send_copy`, `loan_uninit`) loans one; a
//! direct probe of the raw API showed `loan_uninit` = 1 allocation, `write_payload`, `send`,
//! `receive`, `notify` and `try_wait` = 0. So the expected count is one per message sent.

use aarl_protocol::shm::ShmService;
use aarl_protocol::shm::{
    Domain, ReceiveError, Received, ServerPorts, TakerPorts, WaitStrategy, ipc, local,
    remove_domain_resources,
};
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
fn round<S: ShmService>(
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
        assert_eq!(
            t.receive_observation(Instant::now() + LONG, obs).unwrap(),
            Received::Observation
        );
        let bits = [cycle ^ me as u64; ARGUMENT_WORDS];
        t.publish_arguments(&ArgumentMsg::new(
            Header::new(me as u32, run, 0, cycle),
            bits,
        ))
        .unwrap();
    }
    let mut all = [[0u64; ARGUMENT_WORDS]; MAX_TAKERS];
    for (me, t) in takers.iter_mut().enumerate() {
        t.collect_arguments(cycle, Instant::now() + LONG, |s, b| {
            all[s as usize] = *b;
            true
        })
        .unwrap();
        let header = Header::new(me as u32, run, 0, cycle);
        t.publish_action(&ActionMsg::new(header, TakerAction::TackleBall, None, 1))
            .unwrap();
    }
    let mut out = [ActionMsg::default(); MAX_TAKERS];
    server
        .collect_actions(cycle, Instant::now() + LONG, &mut out)
        .unwrap();
    let timeout = takers[0].receive_observation(Instant::now() + Duration::from_micros(50), obs);
    assert!(matches!(timeout, Err(ReceiveError::Timeout { .. })));
}

const N: usize = 3;
const ROUNDS: u64 = 500;
/// Messages sent per round: N observations, N argument messages, N actions.
const SENT_PER_ROUND: u64 = 3 * N as u64;

/// Allocations over `ROUNDS` warmed-up rounds.
fn allocations_over_rounds<S: ShmService>(run: u64, wait: WaitStrategy) -> u64 {
    let n = N;
    let domain = Domain::new(run).unwrap();
    let mut server = ServerPorts::<S>::create(&domain, n, wait).unwrap();
    let mut takers: Vec<_> = (0..n)
        .map(|i| TakerPorts::<S>::open(&domain, i, n, wait).unwrap())
        .collect();
    server.wait_for_takers(LONG).unwrap();
    let mut obs = Observation::default();
    for cycle in 0..50 {
        round(run, cycle, &mut server, &mut takers, &mut obs);
    }
    let before = allocations();
    for cycle in 50..50 + ROUNDS {
        round(run, cycle, &mut server, &mut takers, &mut obs);
    }
    allocations() - before
}

fn run_id(k: u64) -> u64 {
    (u64::from(std::process::id()) << 24) | (k << 4) | 0xc
}

/// Removes the domain's files even when the test fails half-way.
struct Cleanup(u64);

impl Drop for Cleanup {
    fn drop(&mut self) {
        let _ = remove_domain_resources(self.0);
    }
}

#[test]
fn local_exchange_allocates_only_iceoryx2s_loan_per_message() {
    for (k, wait) in [WaitStrategy::blocking(), WaitStrategy::default()]
        .into_iter()
        .enumerate()
    {
        let count = allocations_over_rounds::<local::Service>(run_id(k as u64), wait);
        assert_eq!(count, ROUNDS * SENT_PER_ROUND, "{wait:?}");
    }
}

#[test]
fn ipc_exchange_allocates_only_iceoryx2s_loan_per_message() {
    for (k, wait) in [WaitStrategy::blocking(), WaitStrategy::default()]
        .into_iter()
        .enumerate()
    {
        let run = run_id(10 + k as u64);
        let _cleanup = Cleanup(run);
        let count = allocations_over_rounds::<ipc::Service>(run, wait);
        assert_eq!(count, ROUNDS * SENT_PER_ROUND, "{wait:?}");
    }
}
