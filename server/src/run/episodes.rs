//! The run records of the user contract: `episodes.csv` rows as episodes end (and the same
//! episodes in keepaway's `episodes.kwy` format, so keepaway's tools read our runs), and the
//! `summary.json` fields that apply to a run of the server on its own.

use crate::sim::world::{EpisodeRecord, World};
use aarl_protocol::{ActionMsg, EndReason, Observation};
use aarl_protocol::{MAX_KEEPERS, MAX_TAKERS};
use serde::{Deserialize, Serialize};
use std::io::{self, Write};
use std::path::Path;

pub const HEADER: &str = "episode,start_cycle,end_cycle,duration_cycles,end_reason";
const COLUMNS: [&str; 5] = [
    "episode",
    "start_cycle",
    "end_cycle",
    "duration_cycles",
    "end_reason",
];

/// An `episodes.csv` that cannot be read back; names the file and the line.
#[derive(Debug, thiserror::Error)]
pub enum ReadEpisodesError {
    #[error("{file}: {source}")]
    Io {
        file: String,
        source: std::io::Error,
    },
    #[error("{file}:{line}: {message}")]
    Csv {
        file: String,
        line: u64,
        message: String,
    },
}

/// Reads an `episodes.csv` back, checking the header and every field.
pub fn read_episodes(path: &Path) -> Result<Vec<EpisodeRecord>, ReadEpisodesError> {
    let file = path.display().to_string();
    let bytes = std::fs::read(path).map_err(|source| ReadEpisodesError::Io {
        file: file.clone(),
        source,
    })?;
    parse_episodes(&bytes, &file)
}

/// [`read_episodes`] on bytes already read; `file` names them in errors.
pub fn parse_episodes(bytes: &[u8], file: &str) -> Result<Vec<EpisodeRecord>, ReadEpisodesError> {
    let file = file.to_string();
    let csv_error = |e: csv::Error| {
        let line = e.position().map_or(0, csv::Position::line);
        let message = e.to_string();
        match e.into_kind() {
            csv::ErrorKind::Io(source) => ReadEpisodesError::Io {
                file: file.clone(),
                source,
            },
            _ => ReadEpisodesError::Csv {
                file: file.clone(),
                line,
                message,
            },
        }
    };
    let mut reader = csv::Reader::from_reader(bytes);
    let header = reader.headers().map_err(csv_error)?;
    if header.iter().ne(COLUMNS) {
        return Err(ReadEpisodesError::Csv {
            file,
            line: 1,
            message: format!(
                "header is `{}`, expected `{HEADER}`",
                header.iter().collect::<Vec<_>>().join(",")
            ),
        });
    }
    let mut out = Vec::new();
    for record in reader.records() {
        let record = record.map_err(csv_error)?;
        let line = record.position().map_or(0, csv::Position::line);
        let bad = |what: &str, i: usize| ReadEpisodesError::Csv {
            file: file.clone(),
            line,
            message: format!("`{}` is not {what}", record.get(i).unwrap_or("")),
        };
        let number = |i: usize, what: &str| -> Result<u64, ReadEpisodesError> {
            record
                .get(i)
                .and_then(|v| v.parse().ok())
                .ok_or_else(|| bad(what, i))
        };
        let cycles = |i: usize| number(i, "a cycle count");
        out.push(EpisodeRecord {
            episode: number(0, "an episode number")?,
            start_cycle: cycles(1)?,
            end_cycle: cycles(2)?,
            duration_cycles: cycles(3)?,
            reason: record
                .get(4)
                .and_then(EndReason::from_name)
                .ok_or_else(|| bad("an end reason (taken, out, timeout)", 4))?,
        });
    }
    Ok(out)
}

/// Where finished episodes go, one flushed record at a time; a sink may also follow every
/// cycle (the trace).
pub trait EpisodeSink {
    fn record(&mut self, r: &EpisodeRecord) -> io::Result<()>;

    /// Called once before the first cycle with the world as the run starts (or resumes).
    fn begin(&mut self, _world: &World) -> io::Result<()> {
        Ok(())
    }

    /// Called at every decision with what the takers were sent and what they answered.
    fn decision(&mut self, _observations: &[Observation], _actions: &[Option<ActionMsg>]) {}

    /// Called after every cycle with the world as it now is.
    fn cycle(&mut self, _world: &World) -> io::Result<()> {
        Ok(())
    }
}

impl<W: Write> EpisodeSink for EpisodeWriter<W> {
    fn record(&mut self, r: &EpisodeRecord) -> io::Result<()> {
        self.write(r)
    }
}

impl<W: Write> EpisodeSink for KwyWriter<W> {
    fn record(&mut self, r: &EpisodeRecord) -> io::Result<()> {
        self.write(r)
    }
}

/// Both logs of a run: `episodes.csv` first, then `episodes.kwy`.
impl<A: EpisodeSink, B: EpisodeSink> EpisodeSink for (A, B) {
    fn record(&mut self, r: &EpisodeRecord) -> io::Result<()> {
        self.0.record(r)?;
        self.1.record(r)
    }

    fn begin(&mut self, world: &World) -> io::Result<()> {
        self.0.begin(world)?;
        self.1.begin(world)
    }

    fn decision(&mut self, observations: &[Observation], actions: &[Option<ActionMsg>]) {
        self.0.decision(observations, actions);
        self.1.decision(observations, actions);
    }

    fn cycle(&mut self, world: &World) -> io::Result<()> {
        self.0.cycle(world)?;
        self.1.cycle(world)
    }
}

/// An optional sink (a trace that was not asked for).
impl<S: EpisodeSink> EpisodeSink for Option<S> {
    fn record(&mut self, r: &EpisodeRecord) -> io::Result<()> {
        self.as_mut().map_or(Ok(()), |s| s.record(r))
    }

    fn begin(&mut self, world: &World) -> io::Result<()> {
        self.as_mut().map_or(Ok(()), |s| s.begin(world))
    }

    fn decision(&mut self, observations: &[Observation], actions: &[Option<ActionMsg>]) {
        if let Some(s) = self {
            s.decision(observations, actions);
        }
    }

    fn cycle(&mut self, world: &World) -> io::Result<()> {
        self.as_mut().map_or(Ok(()), |s| s.cycle(world))
    }
}

/// A cycle-by-cycle trace in the format of the reference rcssserver trace
/// (`shared/reference/rcssserver/ta3_4v3_40x40.trace.csv.gz`): per cycle the ball's `x y vx vy`,
/// then per player (`k1..`, `t1..`) `x y vx vy body` (degrees) and cumulative counts of the
/// kick, dash, turn and tackle commands the server executed, counted as rcssserver counts
/// them ([`World::last_counted`]: a kick at a ball out of reach does not count), so
/// `docs/fidelity/trace_metrics.py` reads our runs as it reads rcssserver's.
#[derive(Debug)]
pub struct TraceWriter<W: Write> {
    out: W,
    counts: [[u64; 4]; MAX_KEEPERS + MAX_TAKERS],
}

impl<W: Write> TraceWriter<W> {
    pub fn new(mut out: W, keepers: usize, takers: usize) -> io::Result<Self> {
        write!(out, "cycle,ball_x,ball_y,ball_vx,ball_vy")?;
        let names = (1..=keepers)
            .map(|k| format!("k{k}"))
            .chain((1..=takers).map(|t| format!("t{t}")));
        for p in names {
            for f in [
                "x", "y", "vx", "vy", "body", "kicks", "dashes", "turns", "tackles",
            ] {
                write!(out, ",{p}_{f}")?;
            }
        }
        writeln!(out)?;
        Ok(TraceWriter {
            out,
            counts: [[0; 4]; MAX_KEEPERS + MAX_TAKERS],
        })
    }
}

impl<W: Write> EpisodeSink for TraceWriter<W> {
    fn record(&mut self, _r: &EpisodeRecord) -> io::Result<()> {
        Ok(())
    }

    fn cycle(&mut self, world: &World) -> io::Result<()> {
        use crate::sim::commands::Command;
        let b = world.ball();
        write!(
            self.out,
            "{},{:.4},{:.4},{:.4},{:.4}",
            world.cycle(),
            b.pos.x,
            b.pos.y,
            b.vel.x,
            b.vel.y
        )?;
        let players = world.keepers().iter().chain(world.takers());
        let executed = world.last_commands().iter().zip(world.last_counted());
        for (i, (pl, (cmd, &counted))) in players.zip(executed).enumerate() {
            let slot = match cmd {
                _ if !counted => None,
                Command::Kick { .. } => Some(0),
                Command::Dash { .. } => Some(1),
                Command::Turn { .. } => Some(2),
                Command::Tackle { .. } => Some(3),
                Command::None => None,
            };
            if let Some(s) = slot {
                self.counts[i][s] += 1;
            }
            let [k, d, t, x] = self.counts[i];
            write!(
                self.out,
                ",{:.4},{:.4},{:.4},{:.4},{:.3},{k},{d},{t},{x}",
                pl.pos.x,
                pl.pos.y,
                pl.vel.x,
                pl.vel.y,
                pl.body.to_degrees()
            )?;
        }
        writeln!(self.out)
    }
}

/// Writes `episodes.csv`: the header at creation, then one flushed row per episode.
#[derive(Debug)]
pub struct EpisodeWriter<W: Write> {
    out: W,
}

impl<W: Write> EpisodeWriter<W> {
    pub fn new(mut out: W) -> io::Result<Self> {
        writeln!(out, "{HEADER}")?;
        out.flush()?;
        Ok(EpisodeWriter { out })
    }

    /// Appends to a log that already has its header (a resumed run).
    pub fn resume(out: W) -> Self {
        EpisodeWriter { out }
    }

    pub fn write(&mut self, r: &EpisodeRecord) -> io::Result<()> {
        writeln!(
            self.out,
            "{},{},{},{},{}",
            r.episode,
            r.start_cycle,
            r.end_cycle,
            r.duration_cycles,
            r.reason.as_str()
        )?;
        self.out.flush()
    }

    pub fn into_inner(self) -> W {
        self.out
    }
}

/// Writes `episodes.kwy` as rcssserver's keepaway referee does (`KeepawayRef::logHeader` and
/// `logEpisode` in rcssserver's `src/referee.cpp`): a `#` header, then per episode its 1-based
/// number, start and end cycle, duration and `o` (out) or `t` (taken), tab separated. An
/// episode ended by our optional time limit, which keepaway does not have, is marked `x`.
#[derive(Debug)]
pub struct KwyWriter<W: Write> {
    out: W,
}

impl<W: Write> KwyWriter<W> {
    pub fn new(mut out: W, keepers: usize, takers: usize, field: f64) -> io::Result<Self> {
        write!(
            out,
            "# Keepers: {keepers}\n# Takers:  {takers}\n# Region:  {field} x {field}\n#\n\
             # Description of Fields:\n# 1) Episode number\n\
             # 2) Start time in simulator steps (100ms)\n\
             # 3) End time in simulator steps (100ms)\n\
             # 4) Duration in simulator steps (100ms)\n\
             # 5) (o)ut of bounds / (t)aken away\n#\n"
        )?;
        out.flush()?;
        Ok(KwyWriter { out })
    }

    /// Appends to a log that already has its header (a resumed run).
    pub fn resume(out: W) -> Self {
        KwyWriter { out }
    }

    pub fn write(&mut self, r: &EpisodeRecord) -> io::Result<()> {
        let code = match r.reason {
            EndReason::Out => 'o',
            EndReason::Taken => 't',
            EndReason::Timeout => 'x',
        };
        writeln!(
            self.out,
            "{}\t{}\t{}\t{}\t{code}",
            r.episode + 1,
            r.start_cycle,
            r.end_cycle,
            r.duration_cycles
        )?;
        self.out.flush()
    }
}

/// Reads a keepaway `.kwy` episode log (rcssserver's, or ours): `#` lines are comments, every
/// other line is `episode start end duration o|t` separated by white space. Episodes are
/// renumbered from 0 as in `episodes.csv`.
pub fn read_kwy(path: &Path) -> Result<Vec<EpisodeRecord>, ReadEpisodesError> {
    let file = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|source| ReadEpisodesError::Io {
        file: file.clone(),
        source,
    })?;
    parse_kwy(&text, &file)
}

/// [`read_kwy`] on text already read; `file` names it in errors.
pub fn parse_kwy(text: &str, file: &str) -> Result<Vec<EpisodeRecord>, ReadEpisodesError> {
    let file = file.to_string();
    let mut out = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let bad = |message: String| ReadEpisodesError::Csv {
            file: file.clone(),
            line: i as u64 + 1,
            message,
        };
        let f: Vec<&str> = line.split_whitespace().collect();
        let [_, start, end, duration, code] = f[..] else {
            return Err(bad(format!(
                "expected 5 fields (episode start end duration o|t), found {}",
                f.len()
            )));
        };
        let cycles = |v: &str| {
            v.parse::<u64>()
                .map_err(|_| bad(format!("`{v}` is not a cycle count")))
        };
        let reason = match code {
            "o" => EndReason::Out,
            "t" => EndReason::Taken,
            "x" => EndReason::Timeout,
            other => return Err(bad(format!("`{other}` is not o (out) or t (taken)"))),
        };
        out.push(EpisodeRecord {
            episode: out.len() as u64,
            start_cycle: cycles(start)?,
            end_cycle: cycles(end)?,
            duration_cycles: cycles(duration)?,
            reason,
        });
    }
    Ok(out)
}

/// Reads either episode log: keepaway's `.kwy` by its extension, else `episodes.csv`; a run
/// folder means its `episodes.csv`.
pub fn read_any(path: &Path) -> Result<Vec<EpisodeRecord>, ReadEpisodesError> {
    if path.is_dir() {
        read_episodes(&path.join("episodes.csv"))
    } else if path.extension().is_some_and(|e| e == "kwy") {
        read_kwy(path)
    } else {
        read_episodes(path)
    }
}

/// How many episodes ended each way.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct EndCounts {
    pub taken: u64,
    pub out: u64,
    pub timeout: u64,
}

/// Running episode statistics of a run whose length is known in advance.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct EpisodeStats {
    total_cycles: u64,
    episodes: u64,
    duration_sum: u64,
    final_episodes: u64,
    final_duration_sum: u64,
    ends: EndCounts,
}

impl EpisodeStats {
    /// Statistics for a run of `total_cycles`; "final" means ending in its last 10 %.
    pub fn new(total_cycles: u64) -> EpisodeStats {
        EpisodeStats {
            total_cycles,
            ..EpisodeStats::default()
        }
    }

    pub fn add(&mut self, r: &EpisodeRecord) {
        self.episodes += 1;
        self.duration_sum += r.duration_cycles;
        // end_cycle in the last 10 %: 10·end > 9·total, in integers.
        if r.end_cycle * 10 > self.total_cycles * 9 {
            self.final_episodes += 1;
            self.final_duration_sum += r.duration_cycles;
        }
        match r.reason {
            EndReason::Taken => self.ends.taken += 1,
            EndReason::Out => self.ends.out += 1,
            EndReason::Timeout => self.ends.timeout += 1,
        }
    }

    pub fn episodes(&self) -> u64 {
        self.episodes
    }

    /// Mean episode duration in seconds (0 without episodes).
    pub fn mean_seconds(&self) -> f64 {
        seconds(self.duration_sum, self.episodes)
    }

    /// Mean over the episodes that ended in the last 10 % of the run.
    pub fn final_mean_seconds(&self) -> f64 {
        seconds(self.final_duration_sum, self.final_episodes)
    }

    pub fn ends(&self) -> EndCounts {
        self.ends
    }
}

fn seconds(cycles: u64, episodes: u64) -> f64 {
    if episodes == 0 {
        0.0
    } else {
        cycles as f64 / episodes as f64 / 10.0
    }
}

/// `summary.json` of a standalone run (the contract's fields that need takers are absent).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    pub takers: usize,
    pub strategy: String,
    pub transport: String,
    pub observation: String,
    pub seed: u64,
    pub simulated_hours: f64,
    pub cycles: u64,
    pub episodes: u64,
    pub mean_episode_seconds: f64,
    pub final_mean_episode_seconds: f64,
    pub wall_seconds: f64,
    pub cycles_per_second: f64,
    pub field: f64,
    pub profile: String,
    pub noiseless: bool,
    pub hold_distance: f64,
    pub episode_timeout: Option<u64>,
    pub end_reasons: EndCounts,
    /// The keepers' passes and the episodes taken before the first.
    pub diagnostics: crate::run::diagnostics::DiagnosticsSummary,
}

/// Writes `value` as pretty JSON to `path` atomically: a temporary file in the same folder,
/// then a rename.
pub fn write_json_atomic<T: Serialize>(path: &Path, value: &T) -> io::Result<()> {
    let name = path
        .file_name()
        .and_then(|n| n.to_str())
        .unwrap_or("summary.json");
    let tmp = path.with_file_name(format!(".{name}.tmp"));
    {
        let mut f = std::fs::File::create(&tmp)?;
        serde_json::to_writer_pretty(&mut f, value).map_err(io::Error::other)?;
        f.write_all(b"\n")?;
        f.sync_all()?;
    }
    std::fs::rename(&tmp, path)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rec(episode: u64, start: u64, end: u64, reason: EndReason) -> EpisodeRecord {
        EpisodeRecord {
            episode,
            start_cycle: start,
            end_cycle: end,
            duration_cycles: end - start,
            reason,
        }
    }

    #[test]
    fn rows_follow_the_contract_header() {
        let mut w = EpisodeWriter::new(Vec::new()).unwrap();
        w.write(&rec(0, 0, 131, EndReason::Taken)).unwrap();
        w.write(&rec(1, 131, 170, EndReason::Out)).unwrap();
        let text = String::from_utf8(w.into_inner()).unwrap();
        assert_eq!(
            text,
            "episode,start_cycle,end_cycle,duration_cycles,end_reason\n0,0,131,131,taken\n1,131,170,39,out\n"
        );
    }

    #[test]
    fn rows_read_back_and_bad_rows_name_their_line() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("episodes.csv");
        let mut w = EpisodeWriter::new(std::fs::File::create(&path).unwrap()).unwrap();
        let rows = [
            rec(0, 0, 131, EndReason::Taken),
            rec(1, 131, 170, EndReason::Out),
        ];
        for r in &rows {
            w.write(r).unwrap();
        }
        assert_eq!(read_episodes(&path).unwrap(), rows);
        std::fs::write(&path, format!("{HEADER}\n0,0,5,5,taken\n1,5,9,x,out\n")).unwrap();
        let e = read_episodes(&path).unwrap_err().to_string();
        assert!(
            e.ends_with("episodes.csv:3: `x` is not a cycle count"),
            "{e}"
        );
        std::fs::write(&path, format!("{HEADER}\n0,0,5,5,lost\n")).unwrap();
        let e = read_episodes(&path).unwrap_err().to_string();
        assert!(e.contains(":2: `lost` is not an end reason"), "{e}");
        std::fs::write(&path, "a,b\n").unwrap();
        let e = read_episodes(&path).unwrap_err().to_string();
        assert!(e.contains(":1: header is `a,b`"), "{e}");
    }

    #[test]
    fn kwy_is_keepaways_format_and_reads_back() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("episodes.kwy");
        let mut w = KwyWriter::new(std::fs::File::create(&path).unwrap(), 4, 3, 40.0).unwrap();
        let rows = [
            rec(0, 0, 131, EndReason::Taken),
            rec(1, 131, 170, EndReason::Out),
        ];
        for r in &rows {
            w.write(r).unwrap();
        }
        let text = std::fs::read_to_string(&path).unwrap();
        assert!(text.starts_with("# Keepers: 4\n# Takers:  3\n# Region:  40 x 40\n#\n"));
        assert!(text.ends_with("#\n1\t0\t131\t131\tt\n2\t131\t170\t39\to\n"));
        assert_eq!(read_kwy(&path).unwrap(), rows);
        assert_eq!(read_any(&path).unwrap(), rows);
        std::fs::write(&path, "# h\n1\t0\t50\t50\tz\n").unwrap();
        let e = read_kwy(&path).unwrap_err().to_string();
        assert!(e.ends_with(":2: `z` is not o (out) or t (taken)"), "{e}");
    }

    #[test]
    fn the_reference_logs_read() {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../tests/data/rcssserver");
        let mut read = 0;
        for entry in std::fs::read_dir(&dir).unwrap().flatten() {
            let path = entry.path();
            if path.extension().is_some_and(|e| e == "kwy") {
                let episodes = read_kwy(&path).unwrap();
                assert!(episodes.len() > 100, "{}", path.display());
                assert!(
                    episodes
                        .iter()
                        .all(|e| e.end_cycle - e.start_cycle == e.duration_cycles)
                );
                read += 1;
            }
        }
        assert_eq!(read, 6, "the six reference logs in {}", dir.display());
    }

    /// rcssserver's game log counts a kick only when the ball was kickable; so does ours.
    #[test]
    fn the_trace_counts_only_executed_kicks() {
        use crate::sim::commands::Command;
        use crate::sim::config::WorldConfig;
        let config = WorldConfig {
            takers: 3,
            ..WorldConfig::default()
        };
        let mut world = World::new(&config, 1).unwrap();
        let mut trace = TraceWriter::new(Vec::new(), 4, 3).unwrap();
        let kick = Command::Kick {
            power: 100.0,
            dir: 0.0,
        };
        // Keeper 1 and taker 2 within reach of the ball, everybody else out of it, and all
        // seven kick.
        let reach = world.params().kickable_area();
        let at = |x: f64, y: f64| crate::sim::geom::v2(x, y);
        let keepers = [at(0.5, 0.0), at(1.2, 0.0), at(-5.0, 5.0), at(5.0, 5.0)];
        let takers = [at(0.0, -1.1), at(0.0, 0.9), at(3.0, -3.0)];
        world.set_positions(at(0.0, 0.0), &keepers, &takers);
        let in_reach: Vec<bool> = keepers
            .iter()
            .chain(&takers)
            .map(|pos| pos.norm() <= reach)
            .collect();
        assert_eq!(
            in_reach,
            [true, false, false, false, false, true, false],
            "the scene"
        );
        world.step_with(&[kick; 7]);
        trace.cycle(&world).unwrap();
        let text = String::from_utf8(trace.out).unwrap();
        let (header, row) = text.trim_end().split_once('\n').unwrap();
        // The `_kicks` columns come in player order, k1..k4 then t1..t3.
        let kicks: Vec<&str> = header
            .split(',')
            .zip(row.split(','))
            .filter(|(name, _)| name.ends_with("_kicks"))
            .map(|(_, count)| count)
            .collect();
        let expected: Vec<&str> = in_reach
            .iter()
            .map(|&r| if r { "1" } else { "0" })
            .collect();
        assert_eq!(kicks, expected);
        assert_eq!(world.last_counted(), in_reach.as_slice());
    }

    #[test]
    fn final_mean_uses_the_last_tenth_of_simulated_time() {
        let mut s = EpisodeStats::new(1000);
        s.add(&rec(0, 0, 800, EndReason::Out));
        s.add(&rec(1, 800, 900, EndReason::Taken));
        s.add(&rec(2, 900, 950, EndReason::Taken));
        assert_eq!(s.episodes(), 3);
        assert!((s.mean_seconds() - 95.0 / 3.0).abs() < 1e-9);
        assert!((s.final_mean_seconds() - 5.0).abs() < 1e-9);
        assert_eq!(
            s.ends(),
            EndCounts {
                taken: 2,
                out: 1,
                timeout: 0
            }
        );
    }

    #[test]
    fn summary_is_replaced_atomically() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("summary.json");
        write_json_atomic(&path, &serde_json::json!({"a": 1})).unwrap();
        write_json_atomic(&path, &serde_json::json!({"a": 2})).unwrap();
        let v: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
        assert_eq!(v["a"], 2);
        assert_eq!(
            std::fs::read_dir(dir.path()).unwrap().count(),
            1,
            "no temporary file left"
        );
    }
}
