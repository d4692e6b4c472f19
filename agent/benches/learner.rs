//! One learner decision in 3-Takeaway: the state vector from precomputed `Features`,
//! Q(s', ·) for all 4 actions, ε-greedy and the SARSA(λ) update with look-back advice.
//! Target ≤ 5 µs. Episodes end every 40 decisions so the trace list is at steady state.
//! `random`: independent scenes (every decision on cold tiles, the worst case);
//! `trajectory`: players move ≤ 5 m per decision, as in play. `_with_features` adds
//! `Features::new` from the scene. bits18 shows the cost of a 4× larger table; bits20 and
//! bits20_safe keepaway's table size, plain and with its collision-safe hashing (which at
//! bits16_safe learns exactly the same). `_cold` runs each decision after streaming through a
//! buffer larger than L2, as in a run, where five simulated cycles and the other takers'
//! decisions pass between two decisions of one taker: the weights and the collision table are
//! then out of L2, which the warm benchmarks never see.

use aarl_agent::argumentation::features::Features;
use aarl_agent::argumentation::scene::Scene;
use aarl_agent::learning::learner_config::Hashing;
use aarl_agent::learning::shaping::{ArgumentationShaping, Shaping, ShapingContext};
use aarl_agent::learning::state_vector;
use aarl_agent::{Learner, LearnerConfig};
use aarl_protocol::TakerAction;
use criterion::{BatchSize, Criterion, criterion_group, criterion_main};
use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64Mcg;
use std::hint::black_box;

const N: usize = 3;

/// Bytes streamed before each `_cold` decision: 4 MiB, more than the 1 MiB of L2 per core of
/// the machine the README's figures come from and less than its 32 MiB of L3, where a run
/// keeps the three takers' tables.
const EVICT_BYTES: usize = 4 << 20;

/// Independent random scenes: every decision lands on cold tiles (the worst case).
fn random_scenes(count: usize) -> Vec<Scene> {
    let mut rng = Pcg64Mcg::seed_from_u64(9);
    let mut p = || [rng.random_range(-20.0..20.0), rng.random_range(-20.0..20.0)];
    (0..count)
        .map(|_| {
            let keepers: Vec<_> = (0..=N).map(|_| p()).collect();
            let takers: Vec<_> = (0..N).map(|_| p()).collect();
            Scene::new(keepers[0], &keepers, &takers).unwrap()
        })
        .collect()
}

/// Episodes of 40 decisions in which every player moves at most 1 m per cycle (5 m per
/// decision), as in play: consecutive states share most of their tiles.
fn trajectory_scenes(count: usize) -> Vec<Scene> {
    let mut rng = Pcg64Mcg::seed_from_u64(10);
    let mut players = [[0.0f64; 2]; 2 * N + 1];
    let mut ball = 0;
    (0..count)
        .map(|i| {
            if i.is_multiple_of(40) {
                for p in &mut players {
                    *p = [rng.random_range(-20.0..20.0), rng.random_range(-20.0..20.0)];
                }
            }
            for p in &mut players {
                for c in p.iter_mut() {
                    *c = (*c + rng.random_range(-5.0..5.0)).clamp(-20.0, 20.0);
                }
            }
            if i.is_multiple_of(8) {
                ball = rng.random_range(0..=N);
            }
            let (keepers, takers) = players.split_at(N + 1);
            Scene::new(keepers[ball], keepers, takers).unwrap()
        })
        .collect()
}

fn decision(c: &mut Criterion) {
    for (kind, bits, hashing, scenes) in [
        ("random", 16, Hashing::Plain, random_scenes(64)),
        ("random", 18, Hashing::Plain, random_scenes(64)),
        ("trajectory", 16, Hashing::Plain, trajectory_scenes(4_000)),
        ("trajectory", 20, Hashing::Plain, trajectory_scenes(4_000)),
        (
            "trajectory",
            16,
            Hashing::CollisionSafe,
            trajectory_scenes(4_000),
        ),
        (
            "trajectory",
            20,
            Hashing::CollisionSafe,
            trajectory_scenes(4_000),
        ),
    ] {
        let features: Vec<Features> = scenes.iter().map(Features::new).collect();
        let config = LearnerConfig {
            table_bits: bits,
            hashing,
            ..LearnerConfig::default()
        };
        let mut learner = Learner::takeaway(&config, N, 1).unwrap();
        let mut shaping = ArgumentationShaping { c: 2.0 };
        let mut s = [0.0; state_vector::len(N)];
        let mut phi = [0.0; N + 1];
        let mut i = 0usize;
        let mut run = |with_features: bool| {
            i += 1;
            let k = i % scenes.len();
            let owned;
            let f = if with_features {
                owned = Features::new(black_box(&scenes[k]));
                &owned
            } else {
                &features[k]
            };
            state_vector::write(f, 0, &mut s).unwrap();
            let recommended = Some(TakerAction::from_index(i % (N + 1)));
            let ctx = ShapingContext {
                scene: &scenes[k],
                features: f,
                me: 0,
                recommended,
            };
            shaping.potentials(&ctx, &mut phi);
            if !learner.in_episode() {
                learner.start_episode(&s, Some(&phi)).unwrap()
            } else if i.is_multiple_of(40) {
                learner.end_episode(10.0).unwrap();
                0
            } else {
                learner.step(-1.0, &s, Some(&phi)).unwrap()
            }
        };
        for _ in 0..10_000 {
            run(false);
        }
        let safe = if hashing == Hashing::CollisionSafe {
            "_safe"
        } else {
            ""
        };
        let name = format!("decision_n3_{kind}_bits{bits}{safe}");
        c.bench_function(&name, |b| b.iter(|| black_box(run(false))));
        c.bench_function(&format!("{name}_with_features"), |b| {
            b.iter(|| black_box(run(true)))
        });
        if kind == "trajectory" && bits == 16 {
            let mut evict = vec![1u64; EVICT_BYTES / 8];
            c.bench_function(&format!("{name}_cold"), |b| {
                b.iter_batched(
                    || {
                        for x in evict.iter_mut() {
                            *x = x.wrapping_add(1);
                        }
                        black_box(evict[0])
                    },
                    |_| black_box(run(false)),
                    BatchSize::PerIteration,
                )
            });
        }
    }
}

criterion_group!(benches, decision);
criterion_main!(benches);
