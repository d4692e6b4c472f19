//! `aarl-taker`: one learning taker process.

fn main() {
    eprintln!("aarl-taker: the multi-process runtime is not built yet");
    std::process::exit(1);
}
