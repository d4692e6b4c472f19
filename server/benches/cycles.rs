//! Simulated cycles per second on one thread, for 2-, 3- and 4-Takeaway with the keepaway
//! hand-coded takers (every player decides every cycle): the default simulator (each
//! hand-coded player on its own world model, the framework's interception) and, as
//! `-exact`, exact perception with the bounded interception of earlier runs, the setting the
//! original target of ≥ 300,000 cycles/s for 3-Takeaway was set for.

use aarl_server::sim::config::{InterceptModel, Perception};
use aarl_server::{TakerControl, World, WorldConfig};
use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use std::hint::black_box;

fn cycles(c: &mut Criterion) {
    let mut group = c.benchmark_group("cycles");
    group.throughput(Throughput::Elements(1));
    for takers in [2, 3, 4] {
        for (name, perception, intercept) in [
            ("", Perception::Framework, InterceptModel::Framework),
            ("-exact", Perception::Exact, InterceptModel::Bounded),
        ] {
            let config = WorldConfig {
                takers,
                taker_control: TakerControl::Keepaway,
                perception,
                intercept,
                ..WorldConfig::default()
            };
            let mut world = World::new(&config, 1).expect("valid config");
            // Warm up into a running episode so resets are part of the steady state.
            for _ in 0..10_000 {
                world.step();
            }
            group.bench_function(format!("{takers}-takeaway{name}"), |b| {
                b.iter(|| black_box(world.step()))
            });
        }
    }
    group.finish();
}

criterion_group!(benches, cycles);
criterion_main!(benches);
