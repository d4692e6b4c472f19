//! Progress on the terminal: the bar `aarl experiment` and `aarl run` share (elapsed, bar,
//! what is done, simulated hours of the total, ETA), and the follower that feeds a run's bar
//! from its `episodes.csv`, which every transport flushes per episode, so the bar needs
//! nothing from the processes. indicatif draws nothing when stderr is not a terminal.

use aarl_protocol::CYCLES_PER_HOUR;
use indicatif::{ProgressBar, ProgressState, ProgressStyle};
use std::io::{Read, Seek, SeekFrom};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

/// How often a run's bar reads its `episodes.csv`.
const PERIOD: Duration = Duration::from_millis(250);

/// The bar over `total_cycles` simulated cycles.
pub fn bar(total_cycles: u64) -> ProgressBar {
    let style = ProgressStyle::with_template(
        "{elapsed_precise} [{wide_bar:.cyan/blue}] {msg} · {hours} simulated h · ETA {eta}",
    )
    .expect("the template is valid")
    .with_key("hours", |s: &ProgressState, w: &mut dyn std::fmt::Write| {
        let per_hour = CYCLES_PER_HOUR as f64;
        let _ = write!(
            w,
            "{:.2}/{:.2}",
            s.pos() as f64 / per_hour,
            s.len().unwrap_or(0) as f64 / per_hour
        );
    })
    .progress_chars("=> ");
    let bar = ProgressBar::new(total_cycles).with_style(style);
    bar.enable_steady_tick(Duration::from_millis(500));
    bar
}

/// Episodes read so far from an `episodes.csv` that is still being written.
#[derive(Debug, Default)]
struct Tally {
    offset: u64,
    partial: String,
    episodes: u64,
    duration_cycles: u64,
    last_end: u64,
}

impl Tally {
    /// Reads what was appended since the last call (complete lines only).
    fn update(&mut self, path: &Path) {
        let Ok(mut file) = std::fs::File::open(path) else {
            return;
        };
        if file.seek(SeekFrom::Start(self.offset)).is_err() {
            return;
        }
        let mut text = String::new();
        let Ok(read) = file.read_to_string(&mut text) else {
            return;
        };
        self.offset += read as u64;
        self.partial.push_str(&text);
        while let Some(end) = self.partial.find('\n') {
            let line: String = self.partial.drain(..=end).collect();
            let fields: Vec<&str> = line.trim().split(',').collect();
            if let [_, _, end, duration, _] = fields[..]
                && let (Ok(end), Ok(duration)) = (end.parse::<u64>(), duration.parse::<u64>())
            {
                self.episodes += 1;
                self.duration_cycles += duration;
                self.last_end = end;
            }
        }
    }
}

/// A run's progress bar, kept up to date from its `episodes.csv` by a thread until dropped.
#[derive(Debug)]
pub struct RunProgress {
    bar: ProgressBar,
    done: Arc<AtomicBool>,
    thread: Option<JoinHandle<()>>,
}

impl RunProgress {
    /// Follows the run in `run` of `total_cycles` cycles; `quiet` draws nothing.
    pub fn start(run: &Path, total_cycles: u64, quiet: bool) -> RunProgress {
        let bar = if quiet {
            ProgressBar::hidden()
        } else {
            bar(total_cycles)
        };
        let done = Arc::new(AtomicBool::new(false));
        let thread = (!bar.is_hidden()).then(|| {
            let (bar, done) = (bar.clone(), Arc::clone(&done));
            let csv: PathBuf = run.join("episodes.csv");
            std::thread::spawn(move || follow(&bar, &csv, &done))
        });
        RunProgress { bar, done, thread }
    }
}

fn follow(bar: &ProgressBar, csv: &Path, done: &AtomicBool) {
    let mut tally = Tally::default();
    let started = Instant::now();
    let mut first: Option<u64> = None;
    while !done.load(Ordering::Relaxed) {
        tally.update(csv);
        let from = *first.get_or_insert(tally.last_end);
        bar.set_position(tally.last_end);
        let seconds = started.elapsed().as_secs_f64();
        let mean = if tally.episodes == 0 {
            0.0
        } else {
            tally.duration_cycles as f64 / tally.episodes as f64 / 10.0
        };
        bar.set_message(format!(
            "{} episodes · mean {mean:.1} s · {:.0} cycles/s",
            tally.episodes,
            (tally.last_end - from) as f64 / seconds.max(1e-9)
        ));
        std::thread::sleep(PERIOD);
    }
}

impl Drop for RunProgress {
    fn drop(&mut self) {
        self.done.store(true, Ordering::Relaxed);
        if let Some(thread) = self.thread.take() {
            let _ = thread.join();
        }
        self.bar.finish_and_clear();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_tally_reads_only_complete_rows_as_they_are_appended() {
        let dir = tempfile::tempdir().unwrap();
        let csv = dir.path().join("episodes.csv");
        std::fs::write(
            &csv,
            "episode,start_cycle,end_cycle,duration_cycles,end_reason\n0,0,120,120,taken\n1,12",
        )
        .unwrap();
        let mut t = Tally::default();
        t.update(&csv);
        assert_eq!((t.episodes, t.duration_cycles, t.last_end), (1, 120, 120));
        let mut f = std::fs::OpenOptions::new().append(true).open(&csv).unwrap();
        std::io::Write::write_all(&mut f, b"0,300,180,out\n").unwrap();
        t.update(&csv);
        assert_eq!((t.episodes, t.duration_cycles, t.last_end), (2, 300, 300));
    }
}
