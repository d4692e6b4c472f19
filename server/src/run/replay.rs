//! Recording episodes for replay (`aarl run --record`): per recorded episode, every cycle's
//! positions of the ball and the players, and at each decision what the takers saw (their
//! views, in full precision, so the argumentation behind the decision can be recomputed
//! exactly) and the actions they sent. The server records it, so a run gives the same files
//! over every transport.
//!
//! Format: `RUN/replay/episode-<k>.bin` (`k` as in `episodes.csv`), the 8 bytes `AARLRPL1`,
//! then bincode 2 (standard configuration) of [`ReplayEpisode`], whose `version` is
//! [`VERSION`]. Buffers are reused from episode to episode, so recording allocates only while
//! an episode is longer than every one before it.

use crate::sim::config::ObservationMode;
use crate::sim::world::{EpisodeRecord, World};
use aarl_protocol::{ActionMsg, Observation};
use serde::{Deserialize, Serialize};
use std::collections::VecDeque;
use std::fmt;
use std::io;
use std::path::{Path, PathBuf};
use std::str::FromStr;

/// The folder of a run's recorded episodes.
pub const DIR: &str = "replay";
/// Version of [`ReplayEpisode`]'s layout.
pub const VERSION: u32 = 1;
const MAGIC: &[u8; 8] = b"AARLRPL1";
const LIMIT: usize = 1 << 30;

fn config() -> impl bincode::config::Config {
    bincode::config::standard().with_limit::<LIMIT>()
}

/// Which finished episodes to record (`episode` numbers as in `episodes.csv`, from 0).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RecordSelection {
    All,
    /// The last K episodes of the run.
    Last(u64),
    /// Episodes 0, K, 2K, ...
    Every(u64),
    /// Episodes A to B, both included.
    Range(u64, u64),
}

impl RecordSelection {
    /// Whether episode `episode` is written when it ends (`Last` writes every episode and
    /// removes the one that falls out of the window).
    fn writes(self, episode: u64) -> bool {
        match self {
            RecordSelection::All | RecordSelection::Last(_) => true,
            RecordSelection::Every(k) => episode.is_multiple_of(k),
            RecordSelection::Range(a, b) => (a..=b).contains(&episode),
        }
    }
}

impl fmt::Display for RecordSelection {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            RecordSelection::All => write!(f, "all"),
            RecordSelection::Last(k) => write!(f, "last:{k}"),
            RecordSelection::Every(k) => write!(f, "every:{k}"),
            RecordSelection::Range(a, b) => write!(f, "{a}-{b}"),
        }
    }
}

impl FromStr for RecordSelection {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, String> {
        let bad = || {
            format!(
                "record selection `{s}`: expected all, last:K, every:K (K >= 1) or A-B \
                 (episode numbers as in episodes.csv, A <= B)"
            )
        };
        let count = |k: &str| match k.parse::<u64>() {
            Ok(k) if k >= 1 => Ok(k),
            _ => Err(bad()),
        };
        if s == "all" {
            Ok(RecordSelection::All)
        } else if let Some(k) = s.strip_prefix("last:") {
            Ok(RecordSelection::Last(count(k)?))
        } else if let Some(k) = s.strip_prefix("every:") {
            Ok(RecordSelection::Every(count(k)?))
        } else if let Some((a, b)) = s.split_once('-') {
            match (a.parse::<u64>(), b.parse::<u64>()) {
                (Ok(a), Ok(b)) if a <= b => Ok(RecordSelection::Range(a, b)),
                _ => Err(bad()),
            }
        } else {
            Err(bad())
        }
    }
}

impl Serialize for RecordSelection {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_str(self)
    }
}

impl<'de> Deserialize<'de> for RecordSelection {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let s = String::deserialize(d)?;
        s.parse().map_err(serde::de::Error::custom)
    }
}

/// One recorded episode.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ReplayEpisode {
    pub version: u32,
    /// N of N-Takeaway.
    pub takers: u32,
    /// Side of the square region, metres.
    pub field: f64,
    /// Views stored per decision: 1 when every taker sees the exact state, else N (one per
    /// taker, in taker order).
    pub views_per_decision: u32,
    pub episode: u64,
    /// Run cycles of the reset and of the end (as in `episodes.csv`).
    pub start_cycle: u64,
    pub end_cycle: u64,
    /// `taken`, `out` or `timeout`.
    pub reason: String,
    /// For every cycle from `start_cycle` to `end_cycle - 1`, the state at its start: ball x,
    /// y, then per keeper and per taker (id order) x, y and body direction in degrees; metres
    /// from the region's centre, y down as in rcssserver.
    pub frames: Vec<f32>,
    /// Run cycles of the decisions.
    pub decision_cycles: Vec<u64>,
    /// Per decision and view: ball, keepers, takers, each x and y, as the taker saw them.
    pub views: Vec<f64>,
    /// Per decision and taker: the action code sent and the keeper id it names
    /// (`u32::MAX` for none).
    pub actions: Vec<[u32; 2]>,
    /// Per decision and taker: the digest of its grounded extension (0 without arguments).
    pub digests: Vec<u64>,
}

impl ReplayEpisode {
    fn empty(takers: usize, field: f64, views_per_decision: u32) -> ReplayEpisode {
        ReplayEpisode {
            version: VERSION,
            takers: takers as u32,
            field,
            views_per_decision,
            episode: 0,
            start_cycle: 0,
            end_cycle: 0,
            reason: String::new(),
            frames: Vec::new(),
            decision_cycles: Vec::new(),
            views: Vec::new(),
            actions: Vec::new(),
            digests: Vec::new(),
        }
    }

    pub fn n(&self) -> usize {
        self.takers as usize
    }

    /// Numbers per frame: 2 for the ball, 3 per player.
    pub fn frame_len(&self) -> usize {
        2 + 3 * (2 * self.n() + 1)
    }

    /// Numbers per view: x and y of the ball and of every player.
    pub fn view_len(&self) -> usize {
        2 * (2 * self.n() + 2)
    }

    pub fn cycles(&self) -> usize {
        self.frames.len() / self.frame_len().max(1)
    }

    /// The state at the start of episode cycle `i` (0 is the reset).
    pub fn frame(&self, i: usize) -> &[f32] {
        let len = self.frame_len();
        &self.frames[i * len..(i + 1) * len]
    }

    /// View `v` of decision `d`: ball, then keepers, then takers, as points.
    pub fn view(&self, d: usize, v: usize) -> Vec<[f64; 2]> {
        let len = self.view_len();
        let at = (d * self.views_per_decision as usize + v) * len;
        self.views[at..at + len]
            .chunks_exact(2)
            .map(|p| [p[0], p[1]])
            .collect()
    }

    /// Everything that must hold for the accessors not to go out of bounds.
    fn check(&self) -> Result<(), String> {
        let n = self.n();
        if self.version != VERSION {
            return Err(format!(
                "replay format version {}, this aarl reads {VERSION}",
                self.version
            ));
        }
        if !(1..=aarl_protocol::MAX_TAKERS).contains(&n) {
            return Err(format!("{n} takers"));
        }
        if self.views_per_decision != 1 && self.views_per_decision as usize != n {
            return Err(format!("{} views per decision", self.views_per_decision));
        }
        if self.end_cycle < self.start_cycle
            || self.frames.len() as u64
                != (self.end_cycle - self.start_cycle) * self.frame_len() as u64
        {
            return Err("frames do not cover the episode".into());
        }
        let d = self.decision_cycles.len();
        if self.views.len() != d * self.views_per_decision as usize * self.view_len()
            || self.actions.len() != d * n
            || self.digests.len() != d * n
        {
            return Err("decision records of different lengths".into());
        }
        if self
            .decision_cycles
            .iter()
            .any(|c| !(self.start_cycle..self.end_cycle).contains(c))
        {
            return Err("a decision outside the episode".into());
        }
        Ok(())
    }
}

/// A recorded episode that cannot be read.
#[derive(Debug, thiserror::Error)]
pub enum ReplayError {
    #[error("{path}: {source}")]
    Io { path: PathBuf, source: io::Error },
    #[error("{path}: not an aarl replay (wrong header)")]
    Magic { path: PathBuf },
    #[error("{path}: the replay is damaged: {what}")]
    Damaged { path: PathBuf, what: String },
}

/// The file of recorded episode `episode` in `run`.
pub fn file(run: &Path, episode: u64) -> PathBuf {
    run.join(DIR).join(format!("episode-{episode}.bin"))
}

/// The recorded episodes of `run`, in order.
pub fn recorded(run: &Path) -> Vec<u64> {
    let mut found: Vec<u64> = std::fs::read_dir(run.join(DIR))
        .into_iter()
        .flatten()
        .filter_map(|e| {
            let name = e.ok()?.file_name();
            name.to_str()?
                .strip_prefix("episode-")?
                .strip_suffix(".bin")?
                .parse()
                .ok()
        })
        .collect();
    found.sort_unstable();
    found
}

/// Reads a recorded episode, checking it whole.
pub fn read(path: &Path) -> Result<ReplayEpisode, ReplayError> {
    let bytes = std::fs::read(path).map_err(|source| ReplayError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let Some(body) = bytes.strip_prefix(MAGIC) else {
        return Err(ReplayError::Magic {
            path: path.to_path_buf(),
        });
    };
    let damaged = |what: String| ReplayError::Damaged {
        path: path.to_path_buf(),
        what,
    };
    let (episode, _): (ReplayEpisode, usize) =
        bincode::serde::decode_from_slice(body, config()).map_err(|e| damaged(e.to_string()))?;
    episode.check().map_err(damaged)?;
    Ok(episode)
}

fn write(path: &Path, episode: &ReplayEpisode) -> io::Result<()> {
    let mut bytes = Vec::with_capacity(MAGIC.len() + episode.frames.len() * 4 + 256);
    bytes.extend_from_slice(MAGIC);
    bincode::serde::encode_into_std_write(episode, &mut bytes, config())
        .map_err(io::Error::other)?;
    std::fs::write(path, bytes)
}

/// The recording sink of a run (see the module docs).
#[derive(Debug)]
pub struct Recorder {
    run: PathBuf,
    selection: RecordSelection,
    current: ReplayEpisode,
    /// Episodes written, oldest first (for `last:K`).
    written: VecDeque<u64>,
}

impl Recorder {
    /// Records `selection` of the episodes of `world`'s run into `run/replay/`; episodes
    /// already there (a resumed run) count as written.
    pub fn new(run: &Path, selection: RecordSelection, world: &World) -> io::Result<Recorder> {
        std::fs::create_dir_all(run.join(DIR))?;
        let config = world.config();
        let views = match config.observation {
            ObservationMode::Exact => 1,
            ObservationMode::Quantized => config.takers as u32,
        };
        Ok(Recorder {
            run: run.to_path_buf(),
            selection,
            current: ReplayEpisode::empty(config.takers, config.field, views),
            written: recorded(run).into(),
        })
    }

    fn push_frame(&mut self, world: &World) {
        let f = &mut self.current.frames;
        let b = world.ball().pos;
        f.extend([b.x as f32, b.y as f32]);
        for p in world.keepers().iter().chain(world.takers()) {
            f.extend([p.pos.x as f32, p.pos.y as f32, p.body.to_degrees() as f32]);
        }
    }

    /// Empties the buffer (keeping its capacity) for episode `episode` reset at `start_cycle`.
    fn restart(&mut self, episode: u64, start_cycle: u64) {
        let c = &mut self.current;
        c.episode = episode;
        c.start_cycle = start_cycle;
        c.frames.clear();
        c.decision_cycles.clear();
        c.views.clear();
        c.actions.clear();
        c.digests.clear();
    }
}

impl crate::run::episodes::EpisodeSink for Recorder {
    fn begin(&mut self, world: &World) -> io::Result<()> {
        self.restart(world.episode(), world.cycle() - world.episode_cycle());
        // A resumed run starts mid-episode: that episode's earlier cycles are not known here,
        // so it is not recorded (its frames would not start at the reset); the ones after it
        // are.
        if world.episode_cycle() == 0 {
            self.push_frame(world);
        } else {
            self.current.start_cycle = u64::MAX;
        }
        Ok(())
    }

    fn decision(&mut self, observations: &[Observation], actions: &[Option<ActionMsg>]) {
        let Some(first) = observations.first() else {
            return;
        };
        if self.current.start_cycle == u64::MAX {
            return;
        }
        let c = &mut self.current;
        c.decision_cycles.push(first.header.cycle);
        for obs in &observations[..c.views_per_decision as usize] {
            c.views.extend(obs.ball.pos);
            for b in obs.keepers().iter().chain(obs.takers()) {
                c.views.extend(b.pos);
            }
        }
        for a in actions {
            let (action, keeper, digest) = a.map_or((u32::MAX, u32::MAX, 0), |m| {
                (m.action, m.keeper, m.grounded_digest)
            });
            c.actions.push([action, keeper]);
            c.digests.push(digest);
        }
    }

    fn record(&mut self, r: &EpisodeRecord) -> io::Result<()> {
        if self.current.start_cycle == r.start_cycle && self.selection.writes(r.episode) {
            self.current.end_cycle = r.end_cycle;
            self.current.reason = r.reason.as_str().to_string();
            write(&file(&self.run, r.episode), &self.current)?;
            if let RecordSelection::Last(k) = self.selection {
                // A resumed run records again what its crashed part had already written.
                if !self.written.contains(&r.episode) {
                    self.written.push_back(r.episode);
                }
                while self.written.len() as u64 > k {
                    if let Some(old) = self.written.pop_front() {
                        std::fs::remove_file(file(&self.run, old))?;
                    }
                }
            }
        }
        // The next episode starts at this cycle; its reset frame comes with the next cycle().
        self.restart(r.episode + 1, r.end_cycle);
        Ok(())
    }

    fn cycle(&mut self, world: &World) -> io::Result<()> {
        if self.current.start_cycle != u64::MAX {
            self.push_frame(world);
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::run::episodes::EpisodeSink;
    use crate::{TakerControl, WorldConfig};

    #[test]
    fn selections_parse_print_and_refuse_nonsense() {
        for (text, sel) in [
            ("all", RecordSelection::All),
            ("last:20", RecordSelection::Last(20)),
            ("every:100", RecordSelection::Every(100)),
            ("1-5", RecordSelection::Range(1, 5)),
        ] {
            assert_eq!(text.parse::<RecordSelection>(), Ok(sel));
            assert_eq!(sel.to_string(), text);
        }
        for bad in ["", "last:0", "every:x", "5-1", "some", "last:-1", "1-"] {
            assert!(bad.parse::<RecordSelection>().is_err(), "{bad}");
        }
        assert!(RecordSelection::Every(3).writes(6) && !RecordSelection::Every(3).writes(7));
        assert!(RecordSelection::Range(2, 4).writes(4) && !RecordSelection::Range(2, 4).writes(5));
    }

    #[test]
    fn a_recorded_episode_reads_back_equal_and_damage_is_an_error() {
        let dir = tempfile::tempdir().unwrap();
        let config = WorldConfig {
            takers: 3,
            taker_control: TakerControl::Keepaway,
            ..WorldConfig::default()
        };
        let mut world = World::new(&config, 4).unwrap();
        let mut rec = Recorder::new(dir.path(), RecordSelection::All, &world).unwrap();
        rec.begin(&world).unwrap();
        let mut ended = Vec::new();
        while ended.len() < 2 {
            if let Some(r) = world.step() {
                rec.record(&r).unwrap();
                ended.push(r);
            }
            rec.cycle(&world).unwrap();
        }
        assert_eq!(recorded(dir.path()), [0, 1]);
        let second = read(&file(dir.path(), 1)).unwrap();
        assert_eq!(
            (second.start_cycle, second.end_cycle),
            (ended[1].start_cycle, ended[1].end_cycle)
        );
        assert_eq!(second.cycles() as u64, ended[1].duration_cycles);
        assert_eq!(second.frame_len(), 2 + 3 * 7);
        // Written, read, written again: the same bytes.
        let path = file(dir.path(), 1);
        let bytes = std::fs::read(&path).unwrap();
        write(&path, &second).unwrap();
        assert_eq!(std::fs::read(&path).unwrap(), bytes);
        std::fs::write(&path, &bytes[..bytes.len() - 9]).unwrap();
        assert!(matches!(read(&path), Err(ReplayError::Damaged { .. })));
        std::fs::write(&path, b"not a replay").unwrap();
        assert!(matches!(read(&path), Err(ReplayError::Magic { .. })));
    }
}
