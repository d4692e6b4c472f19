//! What a finished run left in its folder: `summary.json` (written atomically at the end, so
//! its presence marks a complete run) and `episodes.csv`.

use aarl_server::run::episodes;
use std::path::Path;

pub const SUMMARY: &str = "summary.json";
pub const EPISODES: &str = "episodes.csv";

pub use crate::run::RunSummary;

/// One finished episode, as the experiment needs it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Episode {
    pub end_cycle: u64,
    pub duration_cycles: u64,
}

#[derive(Debug, Clone)]
pub struct RunData {
    pub summary: RunSummary,
    pub episodes: Vec<Episode>,
}

#[derive(Debug, thiserror::Error)]
pub enum DataError {
    #[error("{file}: {source}")]
    Io {
        file: String,
        source: std::io::Error,
    },
    #[error("{file}: {message}")]
    Json { file: String, message: String },
    #[error(transparent)]
    Episodes(#[from] episodes::ReadEpisodesError),
}

/// What a run folder holds.
#[derive(Debug, Clone)]
pub enum Found {
    /// No summary (or an unreadable one, which only an interrupted writer could leave): the
    /// run did not finish.
    Unfinished,
    /// A summary whose `episodes.csv` is the file it recorded.
    Finished(Box<RunSummary>),
    /// A summary, but `episodes.csv` is not what it recorded (cut, changed, missing), or the
    /// summary records nothing to check it by (an older version wrote it).
    Untrusted(String),
}

/// The run in `dir`, trusted only when its files agree with each other.
pub fn finished_summary(dir: &Path) -> Found {
    let Ok(summary) = read_summary(&dir.join(SUMMARY)) else {
        return Found::Unfinished;
    };
    let Some(check) = &summary.episodes_csv else {
        return Found::Untrusted(
            "its summary.json records no check of episodes.csv (an older aarl wrote it)".into(),
        );
    };
    if check.episodes != summary.episodes {
        return Found::Untrusted(format!(
            "its summary.json counts {} episodes, its check of episodes.csv {}",
            summary.episodes, check.episodes
        ));
    }
    match check.mismatch(&dir.join(EPISODES)) {
        Some(why) => Found::Untrusted(why),
        None => Found::Finished(Box::new(summary)),
    }
}

pub fn read_summary(path: &Path) -> Result<RunSummary, DataError> {
    let file = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|source| DataError::Io {
        file: file.clone(),
        source,
    })?;
    serde_json::from_str(&text).map_err(|e| DataError::Json {
        file,
        message: e.to_string(),
    })
}

pub fn read_episodes(path: &Path) -> Result<Vec<Episode>, DataError> {
    Ok(episodes::read_episodes(path)?
        .iter()
        .map(|r| Episode {
            end_cycle: r.end_cycle,
            duration_cycles: r.duration_cycles,
        })
        .collect())
}

pub fn load_run(dir: &Path) -> Result<RunData, DataError> {
    let summary = read_summary(&dir.join(SUMMARY))?;
    let episodes = read_episodes(&dir.join(EPISODES))?;
    Ok(RunData { summary, episodes })
}

/// The `end_cycle` of the last complete line of a growing `episodes.csv`, read from its tail
/// so the progress bar can follow a running run cheaply.
pub fn last_end_cycle(path: &Path) -> Option<u64> {
    use std::io::{Read, Seek, SeekFrom};
    let mut f = std::fs::File::open(path).ok()?;
    let len = f.metadata().ok()?.len();
    let start = len.saturating_sub(512);
    f.seek(SeekFrom::Start(start)).ok()?;
    let mut tail = String::new();
    f.take(512).read_to_string(&mut tail).ok()?;
    let complete = &tail[..tail.rfind('\n')?];
    let line = complete.rsplit('\n').next()?;
    line.split(',').nth(2)?.parse().ok()
}

#[cfg(test)]
pub mod fixtures {
    //! Run folders written by hand, in the format `aarl run` writes.
    use std::path::Path;

    /// Writes `episodes.csv` and `summary.json` for a run of `cycles` cycles whose episodes
    /// (end cycle, duration) are given.
    pub fn write_run(
        dir: &Path,
        strategy: &str,
        takers: u32,
        seed: u64,
        cycles: u64,
        episodes: &[(u64, u64)],
    ) {
        std::fs::create_dir_all(dir).unwrap();
        let mut csv = String::from("episode,start_cycle,end_cycle,duration_cycles,end_reason\n");
        for (i, (end, dur)) in episodes.iter().enumerate() {
            csv.push_str(&format!("{},{},{end},{dur},taken\n", i + 1, end - dur));
        }
        let path = dir.join(super::EPISODES);
        std::fs::write(&path, csv).unwrap();
        let check = crate::run::summary::EpisodesCheck::of(&path).unwrap();
        let summary = serde_json::json!({
            "takers": takers, "strategy": strategy, "transport": "in-process", "seed": seed,
            "simulated_hours": cycles as f64 / 36000.0, "cycles": cycles, "episodes": episodes.len(),
            "wall_seconds": 1.5, "mean_episode_seconds": 0.0, "final_mean_episode_seconds": 0.0,
            "episodes_csv": check,
        });
        std::fs::write(dir.join(super::SUMMARY), summary.to_string()).unwrap();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_what_a_run_writes() {
        let dir = tempfile::tempdir().unwrap();
        fixtures::write_run(dir.path(), "aarl", 2, 3, 1000, &[(50, 50), (120, 70)]);
        let run = load_run(dir.path()).unwrap();
        assert_eq!(run.summary.seed, 3);
        assert_eq!(
            run.episodes,
            [
                Episode {
                    end_cycle: 50,
                    duration_cycles: 50
                },
                Episode {
                    end_cycle: 120,
                    duration_cycles: 70
                }
            ]
        );
        assert_eq!(last_end_cycle(&dir.path().join(EPISODES)), Some(120));
        assert!(matches!(finished_summary(dir.path()), Found::Finished(_)));
        // Cut to its first episode, the run is no longer trusted, and the message says why.
        let path = dir.path().join(EPISODES);
        let text = std::fs::read_to_string(&path).unwrap();
        let cut: String = text.lines().take(2).map(|l| format!("{l}\n")).collect();
        std::fs::write(&path, cut).unwrap();
        match finished_summary(dir.path()) {
            Found::Untrusted(why) => assert!(
                why.starts_with("episodes.csv holds 1 episodes ending at cycle 50")
                    && why.contains("recorded 2 ending at cycle 120"),
                "{why}"
            ),
            other => panic!("{other:?}"),
        }
        // A summary with nothing to check by (an older version's) is not trusted either.
        std::fs::write(dir.path().join(SUMMARY), "{\"takers\": 2}").unwrap();
        assert!(matches!(finished_summary(dir.path()), Found::Untrusted(_)));
    }

    #[test]
    fn a_partial_last_line_is_ignored_while_following_a_run() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join(EPISODES);
        std::fs::write(
            &path,
            "episode,start_cycle,end_cycle,duration_cycles,end_reason\n1,0,40,40,taken\n2,40,9",
        )
        .unwrap();
        assert_eq!(last_end_cycle(&path), Some(40));
        std::fs::write(
            &path,
            "episode,start_cycle,end_cycle,duration_cycles,end_reason\n",
        )
        .unwrap();
        assert_eq!(last_end_cycle(&path), None);
    }

    #[test]
    fn bad_episode_files_name_the_line() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join(EPISODES);
        std::fs::write(&path, "episode,start,end\n").unwrap();
        assert!(read_episodes(&path).unwrap_err().to_string().ends_with(":1: header is `episode,start,end`, expected `episode,start_cycle,end_cycle,duration_cycles,end_reason`"));
        std::fs::write(&path, "episode,start_cycle,end_cycle,duration_cycles,end_reason\n1,0,40,40,taken\n2,40,x,5,out\n").unwrap();
        let err = read_episodes(&path).unwrap_err().to_string();
        assert!(err.ends_with(":3: `x` is not a cycle count"), "{err}");
    }

    #[test]
    fn an_unfinished_run_has_no_summary() {
        let dir = tempfile::tempdir().unwrap();
        assert!(matches!(finished_summary(dir.path()), Found::Unfinished));
        std::fs::write(dir.path().join(SUMMARY), "{\"takers\": 2").unwrap();
        assert!(matches!(finished_summary(dir.path()), Found::Unfinished));
    }
}
