//! Spawning and supervising the run's processes: one process group for the server and the
//! takers, a bounded watch loop, and the stop ladder (cooperative stop, grace, SIGTERM, SIGKILL)
//! so that no child outlives the launcher and every child is reaped (an unreaped zombie keeps
//! its iceoryx2 node "alive" and blocks cleanup).

use nix::sys::signal::{Signal, kill, killpg};
use nix::unistd::Pid;
use std::fs::File;
use std::os::unix::process::{CommandExt, ExitStatusExt};
use std::process::{Child, Command, ExitStatus, Stdio};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

/// How often the watch loop looks at the children and the interrupt flag.
const POLL: Duration = Duration::from_millis(10);

#[derive(Debug)]
struct Supervised {
    name: String,
    child: Child,
    status: Option<ExitStatus>,
}

/// How the watched processes ended.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Outcome {
    /// The primary process (the server) exited successfully and the others followed.
    Completed,
    /// Ctrl-C or SIGTERM reached the launcher.
    Interrupted,
    /// A process exited before the run was over, or with a failure status. `stalled` names
    /// a process found stopped (SIGSTOP, a debugger) at that moment: the dead one most likely
    /// gave up waiting for it.
    Died {
        name: String,
        status: String,
        stalled: Option<String>,
    },
}

/// The children of one run, in one process group.
#[derive(Debug)]
pub struct Supervisor {
    children: Vec<Supervised>,
    pgid: Option<Pid>,
    interrupted: Arc<AtomicBool>,
}

/// Describes an exit status the way a person reads it.
pub fn describe(status: ExitStatus) -> String {
    match (status.code(), status.signal()) {
        (Some(code), _) => format!("exit code {code}"),
        (None, Some(sig)) => match Signal::try_from(sig) {
            Ok(s) => format!("killed by {s}"),
            Err(_) => format!("killed by signal {sig}"),
        },
        _ => "unknown status".into(),
    }
}

impl Supervisor {
    pub fn new(interrupted: Arc<AtomicBool>) -> Supervisor {
        Supervisor {
            children: Vec::new(),
            pgid: None,
            interrupted,
        }
    }

    /// Starts `cmd` in the run's process group with stdout and stderr going to `log`.
    pub fn spawn(&mut self, name: &str, mut cmd: Command, log: File) -> std::io::Result<()> {
        let err = log.try_clone()?;
        cmd.stdin(Stdio::null()).stdout(log).stderr(err);
        cmd.process_group(self.pgid.map_or(0, |p| p.as_raw()));
        // The child ends with this process, however it dies (`follow_launcher`).
        cmd.env(
            aarl_protocol::process::LAUNCHER_ENV,
            std::process::id().to_string(),
        );
        let child = cmd.spawn()?;
        if self.pgid.is_none() {
            self.pgid = Some(Pid::from_raw(child.id() as i32));
        }
        self.children.push(Supervised {
            name: name.to_string(),
            child,
            status: None,
        });
        Ok(())
    }

    fn reap(&mut self) {
        for c in &mut self.children {
            if c.status.is_none()
                && let Ok(Some(status)) = c.child.try_wait()
            {
                c.status = Some(status);
            }
        }
    }

    fn all_exited(&self) -> bool {
        self.children.iter().all(|c| c.status.is_some())
    }

    /// Watches the children until the primary one finishes, one dies, or an interrupt arrives.
    /// After the primary exits successfully, the others get `grace` to exit on their own.
    pub fn watch(&mut self, primary: &str, grace: Duration) -> Outcome {
        loop {
            if self.interrupted.load(Ordering::SeqCst) {
                return Outcome::Interrupted;
            }
            self.reap();
            // A clean exit of a taker before the server is not a failure by itself: takers
            // leave on the server's stop message, and the server notices a missing taker.
            for c in &self.children {
                if let Some(status) = c.status.filter(|s| !s.success()) {
                    return Outcome::Died {
                        name: c.name.clone(),
                        status: describe(status),
                        stalled: self.stopped_child(),
                    };
                }
            }
            let primary_done = primary_done_before(&self.children, primary);
            if primary_done {
                let until = Instant::now() + grace;
                while Instant::now() < until && !self.all_exited() {
                    std::thread::sleep(POLL);
                    self.reap();
                }
                for c in &self.children {
                    match c.status {
                        Some(s) if s.success() => {}
                        Some(s) => {
                            return Outcome::Died {
                                name: c.name.clone(),
                                status: describe(s),
                                stalled: self.stopped_child(),
                            };
                        }
                        None => {
                            return Outcome::Died {
                                name: c.name.clone(),
                                status: "still running after the server finished".into(),
                                stalled: self.stopped_child(),
                            };
                        }
                    }
                }
                return Outcome::Completed;
            }
            std::thread::sleep(POLL);
        }
    }

    /// The first child that is still running but stopped (state `T` or `t` in
    /// `/proc/PID/stat`).
    fn stopped_child(&self) -> Option<String> {
        self.children
            .iter()
            .filter(|c| c.status.is_none())
            .find(|c| aarl_protocol::procfs::is_stopped(c.child.id()))
            .map(|c| c.name.clone())
    }

    /// The stop ladder: SIGTERM to `primary` (the server treats it as a cooperative stop and
    /// tells the takers), `grace` to finish, then SIGTERM to the whole group, then SIGKILL.
    /// Returns when every child has been reaped.
    pub fn shutdown(&mut self, primary: &str, grace: Duration) {
        self.reap();
        if self.all_exited() {
            return;
        }
        if let Some(c) = self
            .children
            .iter()
            .find(|c| c.name == primary && c.status.is_none())
        {
            let _ = kill(Pid::from_raw(c.child.id() as i32), Signal::SIGTERM);
        }
        if self.wait_all(grace) {
            return;
        }
        self.signal_all(Signal::SIGTERM);
        if self.wait_all(Duration::from_millis(300)) {
            return;
        }
        self.signal_all(Signal::SIGKILL);
        for c in &mut self.children {
            if c.status.is_none() {
                c.status = c.child.wait().ok();
            }
        }
    }

    fn signal_all(&mut self, sig: Signal) {
        if let Some(pgid) = self.pgid {
            let _ = killpg(pgid, sig);
        }
        // Children that left the group (none of ours do) still get the signal directly.
        for c in &self.children {
            if c.status.is_none() {
                let _ = kill(Pid::from_raw(c.child.id() as i32), sig);
            }
        }
    }

    fn wait_all(&mut self, limit: Duration) -> bool {
        let until = Instant::now() + limit;
        loop {
            self.reap();
            if self.all_exited() {
                return true;
            }
            if Instant::now() >= until {
                return false;
            }
            std::thread::sleep(POLL);
        }
    }
}

fn primary_done_before(children: &[Supervised], primary: &str) -> bool {
    children
        .iter()
        .any(|c| c.name == primary && c.status.is_some_and(|s| s.success()))
}

impl Drop for Supervisor {
    fn drop(&mut self) {
        // Never leave a child behind, whatever path led here.
        self.signal_all(Signal::SIGKILL);
        for c in &mut self.children {
            if c.status.is_none() {
                let _ = c.child.wait();
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn log() -> File {
        tempfile::tempfile().unwrap()
    }

    fn sh(script: &str) -> Command {
        let mut c = Command::new("sh");
        c.arg("-c").arg(script);
        c
    }

    #[test]
    fn a_dying_child_is_reported_by_name_and_the_rest_are_stopped() {
        let flag = Arc::new(AtomicBool::new(false));
        let mut s = Supervisor::new(flag);
        s.spawn("server", sh("sleep 30"), log()).unwrap();
        s.spawn("taker-1", sh("sleep 0.1; exit 3"), log()).unwrap();
        let out = s.watch("server", Duration::from_secs(1));
        assert_eq!(
            out,
            Outcome::Died {
                name: "taker-1".into(),
                status: "exit code 3".into(),
                stalled: None,
            }
        );
        let t = Instant::now();
        s.shutdown("server", Duration::from_millis(200));
        assert!(s.all_exited());
        assert!(t.elapsed() < Duration::from_secs(5));
    }

    #[test]
    fn completion_waits_for_the_others() {
        let flag = Arc::new(AtomicBool::new(false));
        let mut s = Supervisor::new(flag);
        s.spawn("server", sh("sleep 0.1"), log()).unwrap();
        s.spawn("taker-1", sh("sleep 0.2"), log()).unwrap();
        assert_eq!(
            s.watch("server", Duration::from_secs(5)),
            Outcome::Completed
        );
    }

    #[test]
    fn interrupt_flag_stops_the_watch_and_the_ladder_kills_stubborn_children() {
        let flag = Arc::new(AtomicBool::new(true));
        let mut s = Supervisor::new(flag);
        s.spawn("server", sh("trap '' TERM; sleep 30"), log())
            .unwrap();
        assert_eq!(
            s.watch("server", Duration::from_secs(1)),
            Outcome::Interrupted
        );
        s.shutdown("server", Duration::from_millis(100));
        assert!(s.all_exited());
    }
}
