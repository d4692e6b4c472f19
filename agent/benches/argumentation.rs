//! Per-decision cost of the argumentation engine (SCAF, simplification, grounded extension,
//! Φ) for N = 2, 3, 5, 8, and of the file solver on a large ICCMA framework.
//!
//! `cargo bench -p aarl-agent --bench argumentation`

use aarl_agent::argumentation::af::Grounded;
use aarl_agent::argumentation::bitset;
use aarl_agent::argumentation::features::Features;
use aarl_agent::argumentation::formats::{Format, Framework};
use aarl_agent::argumentation::scene::Scene;
use aarl_agent::{ArgumentSet, Engine};
use aarl_protocol::{ArgumentBits, TakerAction};
use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64Mcg;
use std::hint::black_box;

/// Random 40 m x 40 m states and each taker's applicable arguments for them.
fn states(n: usize, engine: &Engine, count: usize) -> Vec<(Features, ArgumentBits)> {
    let mut rng = Pcg64Mcg::seed_from_u64(7 + n as u64);
    let mut p = move || [rng.random_range(-20.0..20.0), rng.random_range(-20.0..20.0)];
    (0..count)
        .map(|_| {
            let keepers: Vec<_> = (0..=n).map(|_| p()).collect();
            let takers: Vec<_> = (0..n).map(|_| p()).collect();
            let ball = keepers[0];
            let f = Features::new(&Scene::new(ball, &keepers, &takers).unwrap());
            let union = engine.applicable_all(&f);
            (f, union)
        })
        .collect()
}

fn decision(c: &mut Criterion) {
    let set = ArgumentSet::builtin();
    let mut group = c.benchmark_group("decision");
    for n in [2usize, 3, 5, 8] {
        let mut engine = Engine::new(&set, n).unwrap();
        let states = states(n, &engine, 1024);
        let mut phi = vec![0.0; TakerAction::count(n)];
        // What one taker does per decision once the teammates' bits have arrived: SCAF from
        // the union, AF⁻, grounded extension, Φ for all its actions.
        group.bench_with_input(BenchmarkId::new("scaf+grounded+phi", n), &n, |b, _| {
            let mut k = 0;
            b.iter(|| {
                let (_, union) = &states[k % states.len()];
                k += 1;
                let d = engine.decide(black_box(union));
                d.potentials(0, &mut phi);
                black_box((d.digest(), phi[0]))
            })
        });
        // Plus computing this taker's own applicable arguments from the features.
        group.bench_with_input(BenchmarkId::new("applicable(one taker)", n), &n, |b, _| {
            let mut k = 0;
            b.iter(|| {
                let (f, _) = &states[k % states.len()];
                k += 1;
                black_box(engine.applicable(black_box(f), 0))
            })
        });
    }
    group.finish();
    let engine = Engine::new(&set, 3).unwrap();
    let nonempty = states(3, &engine, 1024)
        .iter()
        .filter(|(_, u)| {
            let mut e = engine.clone();
            !bitset::is_empty(e.decide(u).grounded())
        })
        .count();
    eprintln!("N=3: grounded extension non-empty in {nonempty}/1024 random states");
}

/// An ICCMA file with `n` arguments and `m` random attacks (seeded), as bytes.
fn iccma_file(n: u32, m: usize, seed: u64) -> Vec<u8> {
    let mut rng = Pcg64Mcg::seed_from_u64(seed);
    let mut s = format!("p af {n}\n").into_bytes();
    for _ in 0..m {
        let a: u32 = rng.random_range(1..=n);
        let b: u32 = rng.random_range(1..=n);
        s.extend_from_slice(format!("{a} {b}\n").as_bytes());
    }
    s
}

fn file_solver(c: &mut Criterion) {
    let bytes = iccma_file(200_000, 1_600_000, 1);
    // Left for timing the whole `aarl grounded` process (see the README); not committed.
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../target/iccma-200k-1.6M.af");
    match std::fs::write(&path, &bytes) {
        Ok(()) => eprintln!("wrote {}", path.display()),
        Err(e) => eprintln!("could not write {}: {e}", path.display()),
    }
    let mut group = c.benchmark_group("iccma-200k-1.6M");
    group.sample_size(10);
    group.bench_function("parse", |b| {
        b.iter(|| Framework::parse(Format::Iccma, black_box(&bytes)).unwrap())
    });
    let fw = Framework::parse(Format::Iccma, &bytes).unwrap();
    let mut solver = Grounded::new();
    group.bench_function("grounded", |b| {
        b.iter(|| black_box(solver.solve(black_box(&fw.af)).len()))
    });
    group.bench_function("parse+grounded+answer", |b| {
        b.iter(|| {
            let fw = Framework::parse(Format::Iccma, black_box(&bytes)).unwrap();
            let line = fw.extension_line(solver.solve(&fw.af));
            black_box(line.len())
        })
    });
    group.finish();
}

criterion_group!(benches, decision, file_solver);
criterion_main!(benches);
