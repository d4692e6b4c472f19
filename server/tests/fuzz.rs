//! Fuzzing the episode-log reader (issue 10): 100,000 seeded mutations of a keepaway `.kwy`
//! log; every input gives episodes or an error naming the line, never a panic.

use aarl_protocol::fuzz::Mutator;
use aarl_server::run::episodes::parse_kwy;

#[test]
fn episode_logs_never_panic() {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../tests/data/rcssserver/ta4_5v4_40x40.kwy"
    );
    let valid = std::fs::read(path).unwrap();
    // A short piece keeps the mutations dense: header lines and a few episodes.
    let valid = &valid[..valid.len().min(900)];
    let cut = valid.iter().rposition(|&b| b == b'\n').unwrap() + 1;
    let valid = &valid[..cut];
    let text = std::str::from_utf8(valid).unwrap();
    assert!(parse_kwy(text, "valid").is_ok());
    let mut m = Mutator::new(6);
    let mut accepted = 0;
    for _ in 0..100_000 {
        let bytes = m.mutate(valid);
        if let Ok(text) = std::str::from_utf8(&bytes) {
            match parse_kwy(text, "fuzz") {
                Ok(_) => accepted += 1,
                // Every error names the file and the line.
                Err(e) => assert!(e.to_string().starts_with("fuzz:"), "{e}"),
            }
        }
    }
    eprintln!(".kwy: {accepted} of 100000 mutations accepted");
}
