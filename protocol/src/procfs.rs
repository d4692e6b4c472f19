//! What the launcher and the shared-memory sweep read about other processes from Linux's
//! `/proc`: start times (a live process or a later one reusing its pid), stopped states and
//! command lines.

/// The fields of `/proc/PID/stat` from the third (the state) on; the second, the command name
/// in parentheses, may hold spaces.
fn stat(pid: u32) -> Option<Vec<String>> {
    let text = std::fs::read_to_string(format!("/proc/{pid}/stat")).ok()?;
    let after = &text[text.rfind(')')? + 1..];
    Some(after.split_whitespace().map(str::to_owned).collect())
}

/// A process's start time in clock ticks since boot (field 22); `None` when it does not exist.
pub fn start_time(pid: u32) -> Option<u64> {
    stat(pid)?.get(19)?.parse().ok()
}

/// Whether the process exists and is stopped (state `T` or `t`: SIGSTOP, a debugger).
pub fn is_stopped(pid: u32) -> bool {
    stat(pid).is_some_and(|f| f.first().is_some_and(|s| s == "T" || s == "t"))
}

/// Every live process but this one: its pid and its command-line arguments (zombies have
/// none).
pub fn processes() -> impl Iterator<Item = (u32, Vec<Vec<u8>>)> {
    let me = std::process::id();
    std::fs::read_dir("/proc")
        .into_iter()
        .flatten()
        .flatten()
        .filter_map(move |entry| {
            let pid = entry.file_name().to_str()?.parse::<u32>().ok()?;
            if pid == me {
                return None;
            }
            let cmd = std::fs::read(entry.path().join("cmdline")).ok()?;
            let args = cmd
                .split(|&b| b == 0)
                .filter(|a| !a.is_empty())
                .map(<[u8]>::to_vec)
                .collect();
            Some((pid, args))
        })
}

/// Whether `args` holds `flag` followed by `value`.
pub fn has_arg(args: &[Vec<u8>], flag: &str, value: &[u8]) -> bool {
    args.windows(2)
        .any(|w| w[0] == flag.as_bytes() && w[1] == value)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn this_process_is_running_and_listed_from_elsewhere() {
        let me = std::process::id();
        assert!(start_time(me).is_some());
        assert!(!is_stopped(me));
        assert!(start_time(u32::MAX).is_none());
        let mut child = std::process::Command::new("sleep")
            .arg("5")
            .spawn()
            .unwrap();
        // Until the child has exec'd, /proc shows the parent's command line: look again for
        // a while.
        let until = std::time::Instant::now() + std::time::Duration::from_secs(5);
        let listed = loop {
            let found =
                processes().any(|(pid, args)| pid == child.id() && has_arg(&args, "sleep", b"5"));
            if found || std::time::Instant::now() > until {
                break found;
            }
            std::thread::sleep(std::time::Duration::from_millis(5));
        };
        child.kill().unwrap();
        child.wait().unwrap();
        assert!(listed);
    }
}
