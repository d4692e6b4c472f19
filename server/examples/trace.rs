use aarl_server::{TakerControl, World, WorldConfig};
fn main() {
    let args: Vec<String> = std::env::args().collect();
    let ep: u64 = args.get(1).map(|s| s.parse().unwrap()).unwrap_or(1);
    let n: usize = args.get(2).map(|s| s.parse().unwrap()).unwrap_or(3);
    let from: u64 = args.get(3).map(|s| s.parse().unwrap()).unwrap_or(0);
    let to: u64 = args.get(4).map(|s| s.parse().unwrap()).unwrap_or(10000);
    let cfg = WorldConfig { takers: n, taker_control: TakerControl::Keepaway, ..WorldConfig::default() };
    let mut w = World::new(&cfg, 1).unwrap();
    loop {
        let show = w.episode() == ep && (from..to).contains(&w.episode_cycle());
        let mut s = String::new();
        if show {
            let b = w.ball();
            s = format!("{:4} ball ({:6.2},{:6.2}) v({:5.2},{:5.2}) |", w.episode_cycle(), b.pos.x, b.pos.y, b.vel.x, b.vel.y);
            for k in w.keepers() { s += &format!(" K({:6.2},{:6.2} {:4.0}) d{:4.1}", k.pos.x, k.pos.y, k.body.to_degrees(), (k.pos-b.pos).norm()); }
            s += " |";
            for t in w.takers() { s += &format!(" T({:6.2},{:6.2} {:4.0}) d{:4.1}", t.pos.x, t.pos.y, t.body.to_degrees(), (t.pos-b.pos).norm()); }
        }
        let r = w.step();
        if show {
            println!("{s}");
            println!("      {:?}", w.last_commands());
        }
        if let Some(r) = r { if r.episode == ep { println!("{r:?}"); break; } }
    }
}
