use super::IpcError;
use iceoryx2::port::listener::{Listener, ListenerWaitError};
use iceoryx2::prelude::FileDescriptorBased;
use iceoryx2::service::Service;
use std::time::{Duration, Instant};

/// The iceoryx2 service types the transport runs on: those whose listener is a file
/// descriptor (`ipc`, `local` and their thread-safe variants), so a wait can block on it with
/// a precise timeout.
///
/// Why the descriptor: in 0.10 `Listener::timed_wait` is a socket receive timeout
/// (`SO_RCVTIMEO`), which the kernel rounds to scheduler ticks; measured here,
/// `timed_wait(50 µs)` returned after about 8 ms and `timed_wait(20 ms)` after 24 ms. A
/// real-time server cannot keep a 100 ms cycle on that, so the last stretch before a deadline
/// polls the descriptor (`ppoll` honours the timeout to within the timer slack).
pub trait ShmService: Service {
    fn listener_fd(listener: &Listener<Self>) -> i32;
}

impl<S: Service> ShmService for S
where
    Listener<S>: FileDescriptorBased,
{
    fn listener_fd(listener: &Listener<S>) -> i32 {
        // SAFETY: the descriptor is only read here and used while `listener` is borrowed
        // (it never changes during the listener's life).
        unsafe { listener.file_descriptor().native_handle() }
    }
}

/// Bound on how late `Listener::timed_wait` returns after its timeout (measured up to ~8 ms
/// here; two scheduler ticks at HZ=100 is 20 ms).
const COARSE: Duration = Duration::from_millis(20);
/// Longest single poll in the last `COARSE` before a deadline.
const FINE_SLICE: Duration = Duration::from_millis(1);

/// Blocks until `fd` is readable or `timeout` passed; true when readable. An interrupted
/// wait counts as a wake-up (the caller re-checks and goes on until its deadline).
fn wait_readable(fd: i32, timeout: Duration) -> Result<bool, IpcError> {
    let mut pfd = libc::pollfd {
        fd,
        events: libc::POLLIN,
        revents: 0,
    };
    let ts = libc::timespec {
        tv_sec: timeout.as_secs().min(i32::MAX as u64) as libc::time_t,
        tv_nsec: libc::c_long::from(timeout.subsec_nanos() as i32),
    };
    // SAFETY: `pfd` and `ts` are valid for the call; one descriptor; no signal mask.
    let n = unsafe { libc::ppoll(&mut pfd, 1, &ts, std::ptr::null()) };
    if n >= 0 {
        return Ok(n > 0);
    }
    let err = std::io::Error::last_os_error();
    if err.kind() == std::io::ErrorKind::Interrupted {
        return Ok(true);
    }
    Err(IpcError::new("poll", "listener", err))
}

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
    /// --example lockstep`, 2-vCPU VM): with 3 taker processes a decision step took 10.6-15 µs
    /// mean polling 30-100 µs, 31-95 µs when always blocking (the blocking figure depends on
    /// how idle the cores are); 10 µs was too short for 3-4 takers, 50 µs was the best or
    /// within noise of it for 2, 3 and 4 takers.
    pub const DEFAULT_SPIN: Duration = Duration::from_micros(50);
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
    pub(crate) fn wait_until<S: ShmService>(
        &self,
        listener: &Listener<S>,
        deadline: Instant,
        mut ready: impl FnMut() -> Result<bool, IpcError>,
    ) -> Result<bool, IpcError> {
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
        let fd = S::listener_fd(listener);
        while now < deadline {
            let remaining = deadline - now;
            if remaining > COARSE {
                // iceoryx2's own wait: wakes on every notification; its timeout is coarse, so
                // stop it early enough to meet the deadline.
                match listener.timed_wait(|_| {}, slice.min(remaining - COARSE)) {
                    Ok(_) | Err(ListenerWaitError::InterruptSignal) => {}
                    Err(e) => return Err(IpcError::new("wait on", "listener", e)),
                }
            } else {
                // The last stretch, to the deadline's precision. Blocking on the descriptor
                // bypasses the listener's notified flag, which can be left set with an empty
                // socket when a drain races a notification; then the notifier sends no
                // datagram and the poll does not wake. Short polls followed by a drain bound
                // that miss to FINE_SLICE.
                wait_readable(fd, remaining.min(FINE_SLICE))?;
                match listener.try_wait(|_| {}) {
                    Ok(_) | Err(ListenerWaitError::InterruptSignal) => {}
                    Err(e) => return Err(IpcError::new("drain", "listener", e)),
                }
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
