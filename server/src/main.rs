//! `aarl-server`: the field server.

fn main() {
    eprintln!("aarl-server: not built yet");
    std::process::exit(1);
}
