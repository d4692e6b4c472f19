//! `aarl replay RUN [--episode K] [--out FILE.html]`: one self-contained HTML page (no
//! network, no build step) that plays a recorded episode on the field to scale, with a
//! timeline of its decisions and, at each decision, the SCAF as in the paper's Fig. 2(b)/3
//! (applicable arguments per taker, attacks, defeats after the value order, the grounded
//! extension) and what each taker was told and did. The argumentation is recomputed from the
//! recorded views with the run's own argument set, through the same engine the takers ran;
//! `aarl explain --from` prints the same for one decision.

use aarl_agent::argumentation::explain::Explanation;
use aarl_agent::argumentation::scene::{Point, Scene};
use aarl_agent::run_file::TakerRunFile;
use aarl_agent::{ArgumentSet, Exchange};
use aarl_protocol::{NO_KEEPER, TakerAction};
use aarl_server::run::episodes::read_episodes;
use aarl_server::run::replay::{self, ReplayEpisode};
use anyhow::Context;
use serde::Serialize;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

const TEMPLATE: &str = include_str!("../assets/replay.html");
const DATA_MARK: &str = "/*AARL_REPLAY_DATA*/null";

#[derive(Debug, clap::Args)]
pub struct ReplayArgs {
    /// The run folder (recorded with `aarl run --record`).
    pub run: PathBuf,
    /// The episode to show (its number in episodes.csv) [default: the longest recorded].
    #[arg(long)]
    pub episode: Option<u64>,
    /// Where to write the page [default: RUN/replay/index.html].
    #[arg(long)]
    pub out: Option<PathBuf>,
}

/// A recorded run as the replay and `explain --from` read it.
#[derive(Debug)]
pub struct RecordedRun {
    pub taker_file: TakerRunFile,
    pub arguments: ArgumentSet,
    /// Recorded episodes with their durations (cycles) and end reasons, in order.
    pub episodes: Vec<(u64, u64, String)>,
}

impl RecordedRun {
    pub fn open(run: &Path) -> anyhow::Result<RecordedRun> {
        let config = run.join("config.toml");
        let recorded = replay::recorded(run);
        let taker_file = if config.is_file() {
            TakerRunFile::load(&config)?
        } else if run.join("episodes.csv").is_file() && !recorded.is_empty() {
            // `aarl-server --standalone`: the framework's takers, exact views, the paper's set.
            TakerRunFile {
                strategy: aarl_agent::Strategy::Keepaway,
                ..TakerRunFile::default()
            }
        } else {
            anyhow::bail!("{} holds no run (no config.toml)", run.display());
        };
        let arguments = taker_file.argument_set()?;
        if recorded.is_empty() {
            anyhow::bail!(
                "{} has no recorded episodes (record them with `aarl run --record`)",
                run.display()
            );
        }
        let csv = read_episodes(&run.join("episodes.csv"))?;
        let episodes = recorded
            .iter()
            .filter_map(|&k| {
                let r = csv.iter().find(|r| r.episode == k)?;
                Some((k, r.duration_cycles, r.reason.as_str().to_string()))
            })
            .collect();
        Ok(RecordedRun {
            taker_file,
            arguments,
            episodes,
        })
    }

    /// Episode `episode` if it was recorded, else the longest one.
    pub fn load(&self, run: &Path, episode: Option<u64>) -> anyhow::Result<ReplayEpisode> {
        let k = match episode {
            Some(k) => {
                if !self.episodes.iter().any(|e| e.0 == k) {
                    let list: Vec<String> = self
                        .episodes
                        .iter()
                        .take(20)
                        .map(|e| e.0.to_string())
                        .collect();
                    anyhow::bail!(
                        "episode {k} of {} was not recorded; recorded: {}{}",
                        run.display(),
                        list.join(", "),
                        if self.episodes.len() > 20 {
                            ", ..."
                        } else {
                            ""
                        }
                    );
                }
                k
            }
            None => {
                self.episodes
                    .iter()
                    .max_by_key(|e| (e.1, std::cmp::Reverse(e.0)))
                    .context("no recorded episode")?
                    .0
            }
        };
        Ok(replay::read(&replay::file(run, k))?)
    }

    /// The explanation of decision `d` of `episode` as taker `taker` (0-based) computed it:
    /// exchanged arguments give every taker the same SCAF; with `--exchange local` each
    /// derives its teammates' arguments from its own view.
    pub fn explain(
        &self,
        episode: &ReplayEpisode,
        d: usize,
        taker: usize,
    ) -> anyhow::Result<Explanation> {
        let views: Vec<Scene> = (0..episode.n())
            .map(|t| {
                let v = if episode.views_per_decision == 1 {
                    0
                } else {
                    t
                };
                scene(episode, d, v)
            })
            .collect::<anyhow::Result<_>>()?;
        Ok(match self.taker_file.exchange.mode {
            Exchange::Arguments => Explanation::exchanged(&views, &self.arguments)?,
            Exchange::Local => Explanation::new(&views[taker], &self.arguments)?,
        })
    }
}

fn scene(episode: &ReplayEpisode, d: usize, v: usize) -> anyhow::Result<Scene> {
    let n = episode.n();
    let points: Vec<Point> = episode.view(d, v);
    Ok(Scene::new(
        points[0],
        &points[1..n + 2],
        &points[n + 2..2 * n + 2],
    )?)
}

#[derive(Debug, Serialize)]
struct Page<'a> {
    run: String,
    strategy: &'a str,
    exchange: &'a str,
    uses_arguments: bool,
    takers: usize,
    field: f64,
    episode: u64,
    start_cycle: u64,
    end_cycle: u64,
    reason: &'a str,
    /// Per cycle: ball x, y, then per keeper and taker x, y, body degrees.
    frames: Vec<Vec<f32>>,
    decisions: Vec<PageDecision>,
    /// Other recorded episodes: number, seconds, end reason.
    episodes: Vec<(u64, f64, &'a str)>,
    /// Decisions where a recomputed grounded extension is not the one a taker reported (its
    /// digest); 0 unless the run's argument set changed since.
    digest_mismatches: usize,
}

#[derive(Debug, Serialize)]
struct PageDecision {
    /// Episode cycle (frame index).
    frame: u64,
    cycle: u64,
    /// One explanation, or one per taker when the takers did not share their arguments.
    explanations: Vec<Explanation>,
    /// Per taker: the action it sent, and the keeper (1-based) it named.
    chosen: Vec<(String, Option<u32>)>,
}

pub fn main(args: ReplayArgs) -> anyhow::Result<ExitCode> {
    let page = match build(&args) {
        Ok(page) => page,
        Err(e) => {
            eprintln!("aarl replay: {e:#}");
            return Ok(ExitCode::from(2));
        }
    };
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| args.run.join(replay::DIR).join("index.html"));
    std::fs::write(&out, page).with_context(|| out.display().to_string())?;
    println!("{}", out.display());
    Ok(ExitCode::SUCCESS)
}

/// The page for `args` as one string.
pub fn build(args: &ReplayArgs) -> anyhow::Result<String> {
    let run = RecordedRun::open(&args.run)?;
    let episode = run.load(&args.run, args.episode)?;
    let n = episode.n();
    let per_taker = run.taker_file.exchange.mode == Exchange::Local;
    let mut decisions = Vec::with_capacity(episode.decision_cycles.len());
    let mut mismatches = 0;
    for (d, &cycle) in episode.decision_cycles.iter().enumerate() {
        let explanations: Vec<Explanation> = if per_taker {
            (0..n)
                .map(|t| run.explain(&episode, d, t))
                .collect::<anyhow::Result<_>>()?
        } else {
            vec![run.explain(&episode, d, 0)?]
        };
        // What the takers reported is the check that the page shows what they computed.
        if run.taker_file.strategy.uses_arguments() {
            let differs = (0..n).any(|t| {
                let e = &explanations[t.min(explanations.len() - 1)];
                let [code, _] = episode.actions[d * n + t];
                code != u32::MAX && e.digest != episode.digests[d * n + t]
            });
            mismatches += usize::from(differs);
        }
        let chosen = (0..n)
            .map(|t| {
                let [code, keeper] = episode.actions[d * n + t];
                let action = TakerAction::from_code(code, n)
                    .map_or_else(|_| "none (missed)".to_string(), |a| a.to_string());
                (action, (keeper != NO_KEEPER).then_some(keeper + 1))
            })
            .collect();
        decisions.push(PageDecision {
            frame: cycle - episode.start_cycle,
            cycle,
            explanations,
            chosen,
        });
    }
    let frames = (0..episode.cycles())
        .map(|i| episode.frame(i).to_vec())
        .collect();
    let file = &run.taker_file;
    let page = Page {
        run: args.run.display().to_string(),
        strategy: file.strategy.name(),
        exchange: file.exchange.mode.name(),
        uses_arguments: file.strategy.uses_arguments(),
        takers: n,
        field: episode.field,
        episode: episode.episode,
        start_cycle: episode.start_cycle,
        end_cycle: episode.end_cycle,
        reason: &episode.reason,
        frames,
        decisions,
        episodes: run
            .episodes
            .iter()
            .map(|(k, d, r)| (*k, *d as f64 / 10.0, r.as_str()))
            .collect(),
        digest_mismatches: mismatches,
    };
    let channel = &run.taker_file.exchange.channel;
    if mismatches > 0 && channel.is_perfect() {
        eprintln!(
            "aarl replay: warning: at {mismatches} decision(s) the recomputed grounded extension \
             differs from the one the takers reported (was the argument set changed?)"
        );
    } else if mismatches > 0 {
        eprintln!(
            "aarl replay: the page shows the perfect exchange; at {mismatches} decision(s) the \
             [exchange] channel (loss {}, delay {}) gave some taker another grounded extension",
            channel.loss, channel.delay
        );
    }
    // `</` would end the script element the data sits in.
    let json = serde_json::to_string(&page)?.replace("</", "<\\/");
    anyhow::ensure!(
        TEMPLATE.contains(DATA_MARK),
        "the page template lost its data mark"
    );
    Ok(TEMPLATE.replacen(DATA_MARK, &json, 1))
}
