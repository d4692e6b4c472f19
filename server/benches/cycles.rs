//! Simulated cycles per second on one thread, for 2- and 3-Takeaway with the keepaway
//! hand-coded takers (every player decides every cycle). Target: ≥ 300,000 cycles/s for
//! 3-Takeaway.

use aarl_server::{TakerControl, World, WorldConfig};
use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use std::hint::black_box;

fn cycles(c: &mut Criterion) {
    let mut group = c.benchmark_group("cycles");
    group.throughput(Throughput::Elements(1));
    for takers in [2, 3] {
        let config = WorldConfig {
            takers,
            taker_control: TakerControl::Keepaway,
            ..WorldConfig::default()
        };
        let mut world = World::new(&config, 1).expect("valid config");
        // Warm up into a running episode so resets are part of the steady state.
        for _ in 0..10_000 {
            world.step();
        }
        group.bench_function(format!("{takers}-takeaway"), |b| {
            b.iter(|| black_box(world.step()))
        });
    }
    group.finish();
}

criterion_group!(benches, cycles);
criterion_main!(benches);
