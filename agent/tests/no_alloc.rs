//! A decision allocates nothing once the engine is built: checked with a counting allocator.

use aarl_agent::argumentation::bitset;
use aarl_agent::argumentation::features::Features;
use aarl_agent::argumentation::scene::Scene;
use aarl_agent::{ArgumentSet, Engine};
use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

struct Counting;
static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        // SAFETY: forwarded unchanged to the system allocator.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: `ptr` came from `System.alloc` with this layout.
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn decisions_do_not_allocate() {
    for n in [1, 3, 8] {
        let mut engine = Engine::new(&ArgumentSet::builtin(), n).unwrap();
        let keepers: Vec<[f64; 2]> = (0..=n)
            .map(|k| [k as f64 * 3.0 - 10.0, (k * k) as f64 % 7.0])
            .collect();
        let takers: Vec<[f64; 2]> = (0..n)
            .map(|t| [t as f64 * 2.5 - 4.0, 5.0 - t as f64])
            .collect();
        let scene = Scene::new(keepers[0], &keepers, &takers).unwrap();
        let mut phi = vec![0.0; n + 1];
        let before = ALLOCATIONS.load(Ordering::Relaxed);
        let mut checksum = 0u64;
        for _ in 0..100 {
            let f = Features::new(&scene);
            let mut union = bitset::EMPTY;
            for t in 0..n {
                let bits = engine.applicable(&f, t);
                engine.check_bits(t, &bits).unwrap();
                union = bitset::or(&union, &bits);
            }
            let d = engine.decide(&union);
            d.potentials(0, &mut phi);
            checksum ^= d.digest() ^ phi[0].to_bits();
        }
        assert_eq!(
            ALLOCATIONS.load(Ordering::Relaxed),
            before,
            "N = {n} allocated (checksum {checksum})"
        );
    }
}
