//! Fuzzing the agent's parsers (issue 10): 100,000 seeded mutations of a valid input per
//! parser: `.af`, `.apx`, `.vaf`, the argument-set TOML and `aarl explain`'s scenario JSON.
//! Every input must give a value or an error, never a panic or an abort; the inputs that
//! once broke a parser are kept in `tests/data/fuzz/` and run first.

use aarl_agent::ArgumentSet;
use aarl_agent::argumentation::af::Grounded;
use aarl_agent::argumentation::argset::BUILTIN_TOML;
use aarl_agent::argumentation::explain::Scenario;
use aarl_agent::argumentation::formats::{Format, Framework};
use aarl_protocol::fuzz::Mutator;
use std::path::Path;

const MUTATIONS: u64 = 100_000;

/// Runs `parse` on the kept regression inputs whose names start with `prefix`, then on
/// [`MUTATIONS`] mutations of `valid`; returns how many were accepted.
fn fuzz(prefix: &str, valid: &[u8], seed: u64, mut parse: impl FnMut(&[u8]) -> bool) -> u64 {
    let corpus = Path::new(env!("CARGO_MANIFEST_DIR")).join("../tests/data/fuzz");
    for entry in std::fs::read_dir(&corpus).unwrap().flatten() {
        if entry.file_name().to_string_lossy().starts_with(prefix) {
            parse(&std::fs::read(entry.path()).unwrap());
        }
    }
    assert!(parse(valid), "the valid {prefix} input is accepted");
    let mut m = Mutator::new(seed);
    (0..MUTATIONS).filter(|_| parse(&m.mutate(valid))).count() as u64
}

#[test]
fn frameworks_never_panic() {
    let af = b"p af 5\n# a comment\n1 2\n2 3\n3 1\n4 5\n5 4\n2 2\n";
    let apx = b"arg(a1).\narg(a2).\narg(a3).\natt(a1,a2).\natt(a2,a3).\natt(a3,a3).\n";
    let vaf = b"p vaf 3\n1 2\n2 3\nv 1 TK\nv 2 A\nv 3 TK\npref TK A\n";
    for (prefix, format, valid, seed) in [
        ("af-", Format::Iccma, &af[..], 1),
        ("apx-", Format::Apx, &apx[..], 2),
        ("vaf-", Format::Vaf, &vaf[..], 3),
    ] {
        let mut solver = Grounded::new();
        let accepted = fuzz(prefix, valid, seed, |bytes| {
            Framework::parse(format, bytes).is_ok_and(|f| {
                // Whatever is accepted can be solved.
                solver.solve(&f.af).len() == f.af.len()
            })
        });
        eprintln!("{prefix}: {accepted} of {MUTATIONS} mutations accepted");
    }
}

#[test]
fn argument_sets_never_panic() {
    let accepted = fuzz("argset-", BUILTIN_TOML.as_bytes(), 4, |bytes| {
        std::str::from_utf8(bytes).is_ok_and(|t| ArgumentSet::from_toml_str(t, "fuzz").is_ok())
    });
    eprintln!("argument sets: {accepted} of {MUTATIONS} mutations accepted");
}

#[test]
fn scenarios_never_panic() {
    let valid = br#"{"keepers": [[-10.5, 3], [12, -4.25], [0, 0]], "takers": [[1, 1], [-2, 7]], "ball": [-10, 3.5]}"#;
    let accepted = fuzz("scenario-", valid, 5, |bytes| {
        std::str::from_utf8(bytes)
            .is_ok_and(|t| Scenario::from_json(t).is_ok_and(|s| s.scene().is_ok()))
    });
    eprintln!("scenarios: {accepted} of {MUTATIONS} mutations accepted");
}
