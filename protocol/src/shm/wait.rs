use super::ShmError;
use iceoryx2::port::listener::Listener;
use iceoryx2::port::listener::ListenerWaitError;
use iceoryx2::service::Service;
use std::time::{Duration, Instant};

/// How a port waits for the next message: poll for up to `spin`, yielding the core between
/// polls so the peers it waits for can run (2 cores, N+1 processes), then block on the
/// port's listener in timed slices of at most `slice` until the caller's deadline.
///
/// Nothing waits unboundedly: the spin is capped, every block is a timed wait, and the
/// deadline ends the wait. `spin = 0` always blocks.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct WaitStrategy {
    pub spin: Duration,
    pub slice: Duration,
}

impl WaitStrategy {
    /// Default polling budget, chosen by measurement (`cargo run -p aarl-protocol --release
    /// --example lockstep`): see the crate README figures.
    pub const DEFAULT_SPIN: Duration = Duration::from_micros(30);
    /// Longest single block; bounds how late a wait notices a condition that comes without a
    /// notification (a peer that appeared or vanished).
    pub const DEFAULT_SLICE: Duration = Duration::from_millis(10);

    /// Always block on the listener (lowest CPU use).
    pub const fn blocking() -> WaitStrategy {
        WaitStrategy {
            spin: Duration::ZERO,
            slice: WaitStrategy::DEFAULT_SLICE,
        }
    }

    /// Poll for up to `spin` before blocking.
    pub const fn spin_then_block(spin: Duration) -> WaitStrategy {
        WaitStrategy {
            spin,
            slice: WaitStrategy::DEFAULT_SLICE,
        }
    }

    /// Polls `ready` until it returns `Ok(true)` (→ `Ok(true)`) or `deadline` passes
    /// (→ `Ok(false)`). `ready` must drain the subscribers it looks at: a notification that
    /// came with an already-consumed message only causes one spurious re-check.
    pub(crate) fn wait_until<S: Service>(
        &self,
        listener: &Listener<S>,
        deadline: Instant,
        mut ready: impl FnMut() -> Result<bool, ShmError>,
    ) -> Result<bool, ShmError> {
        if ready()? {
            return Ok(true);
        }
        let start = Instant::now();
        let spin_end = start + self.spin;
        let mut now = start;
        while now < spin_end && now < deadline {
            std::thread::yield_now();
            if ready()? {
                return Ok(true);
            }
            now = Instant::now();
        }
        let slice = self.slice.max(Duration::from_micros(1));
        while now < deadline {
            match listener.timed_wait(|_| {}, (deadline - now).min(slice)) {
                // A signal handler installed by the binary interrupted the wait: re-check and
                // go on until the deadline.
                Ok(_) | Err(ListenerWaitError::InterruptSignal) => {}
                Err(e) => return Err(ShmError::ipc("wait on", "listener", e)),
            }
            if ready()? {
                return Ok(true);
            }
            now = Instant::now();
        }
        Ok(false)
    }
}

impl Default for WaitStrategy {
    fn default() -> WaitStrategy {
        WaitStrategy::spin_then_block(WaitStrategy::DEFAULT_SPIN)
    }
}
