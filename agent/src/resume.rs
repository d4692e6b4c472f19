//! A taker's half of a run checkpoint (`aarl run --resume`): written when the taker reads an
//! observation flagged `checkpoint`, before it acts on it, so it holds the taker between two
//! decisions, at the cycle the server saved the world. The learner goes in its own checkpoint
//! format ([`crate::learning::checkpoint`]); file layout and writing:
//! [`aarl_protocol::checkpoint`].

use crate::learning::checkpoint as learner_checkpoint;
use crate::taker::{Taker, TakerCounters};
use aarl_protocol::checkpoint::{self, CheckpointFileError, Writer};
use aarl_protocol::shm::StatsRecord;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

const MAGIC: &[u8; 8] = b"AARLTKR2";

#[derive(Debug, Serialize, Deserialize)]
struct Saved {
    config_crc: u32,
    me: usize,
    cycle: u64,
    counters: TakerCounters,
    /// The taker's transport counters so far (absent in-process).
    exchange: Option<StatsRecord>,
    /// The learner in its own checkpoint format (absent for takers that do not learn).
    learner: Option<Vec<u8>>,
    /// The imperfect channel's stream and messages in flight (absent without one).
    channel: Option<crate::channel::Channel>,
}

#[derive(Debug, thiserror::Error)]
pub enum ResumeError {
    #[error(transparent)]
    File(#[from] CheckpointFileError),
    #[error("{path}: {what}")]
    Invalid { path: PathBuf, what: String },
}

/// Writes taker `me`'s checkpoint files and keeps its two newest.
#[derive(Debug)]
pub struct TakerCheckpointer {
    run: PathBuf,
    me: usize,
    config_crc: u32,
    kept: [Option<u64>; 2],
}

impl TakerCheckpointer {
    /// Checkpoints of taker `me` (0-based) of the run in `run`; `resumed_from` is the
    /// checkpoint a resumed run started from.
    pub fn new(
        run: &Path,
        me: usize,
        config_crc: u32,
        resumed_from: Option<u64>,
    ) -> TakerCheckpointer {
        TakerCheckpointer {
            run: run.to_path_buf(),
            me,
            config_crc,
            kept: [resumed_from, None],
        }
    }

    /// Saves `taker` as it is before deciding at `cycle`.
    pub fn save(
        &mut self,
        taker: &Taker,
        cycle: u64,
        exchange: Option<StatsRecord>,
    ) -> Result<(), CheckpointFileError> {
        let path = checkpoint::file(&self.run, Writer::Taker(self.me), cycle);
        let (counters, learner, channel) = taker.state();
        let learner = match learner {
            Some(l) => {
                let mut bytes = Vec::new();
                learner_checkpoint::save(l, &mut bytes).map_err(|e| CheckpointFileError::Io {
                    path: path.clone(),
                    source: std::io::Error::other(e.to_string()),
                })?;
                Some(bytes)
            }
            None => None,
        };
        let saved = Saved {
            config_crc: self.config_crc,
            me: self.me,
            cycle,
            counters,
            exchange,
            learner,
            channel: channel.cloned(),
        };
        checkpoint::write(&path, MAGIC, &saved)?;
        self.kept = [Some(cycle), self.kept[0]];
        let keep: Vec<u64> = self.kept.iter().flatten().copied().collect();
        checkpoint::prune(&self.run, Writer::Taker(self.me), &keep);
        Ok(())
    }
}

/// Puts taker `me`'s state from the checkpoint at `cycle` of the run in `run` into `taker`
/// (built from the same `config.toml`, whose CRC is `config_crc`); returns the transport
/// counters it had, to add to the resumed run's.
pub fn restore(
    taker: &mut Taker,
    run: &Path,
    cycle: u64,
    config_crc: u32,
) -> Result<Option<StatsRecord>, ResumeError> {
    let me = taker.me();
    let path = checkpoint::file(run, Writer::Taker(me), cycle);
    let invalid = |what: String| ResumeError::Invalid {
        path: path.clone(),
        what,
    };
    let saved: Saved = checkpoint::read(&path, MAGIC, "taker")?;
    if saved.config_crc != config_crc {
        return Err(invalid(
            "config.toml changed since the checkpoint was taken".into(),
        ));
    }
    if saved.me != me || saved.cycle != cycle {
        return Err(invalid(format!(
            "it is taker-{}'s checkpoint at cycle {}",
            saved.me + 1,
            saved.cycle
        )));
    }
    let learner = saved
        .learner
        .map(|bytes| learner_checkpoint::load(bytes.as_slice()))
        .transpose()
        .map_err(|e| invalid(e.to_string()))?;
    taker
        .restore(saved.counters, learner, saved.channel)
        .map_err(|what| invalid(format!("cannot resume this run's taker-{}: {what}", me + 1)))?;
    Ok(saved.exchange)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::learning::shaping::ShapingConfig;
    use crate::taker::{Exchange, TakerSetup, taker_seed};
    use crate::{ArgumentSet, LearnerConfig, Strategy};
    use aarl_protocol::{EndReason, Header, Observation, SERVER_SENDER};
    use rand::{RngExt, SeedableRng};

    fn taker(strategy: Strategy) -> Taker {
        let set = ArgumentSet::builtin();
        Taker::new(&TakerSetup {
            me: 0,
            takers: 2,
            strategy,
            exchange: Exchange::Local,
            arguments: &set,
            learner: &LearnerConfig::default(),
            shaping: &ShapingConfig::default(),
            seed: taker_seed(5, 0),
            channel: &crate::channel::ChannelConfig::default(),
            channel_seed: 0,
        })
        .unwrap()
    }

    /// Seeded observations of 2-Takeaway at decision cycles, an episode ending now and then.
    fn observations(count: usize) -> Vec<Observation> {
        let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(11);
        (0..count)
            .map(|i| {
                let mut obs = Observation {
                    takers: 2,
                    decision_due: 1,
                    ..Default::default()
                };
                obs.header = Header::new(SERVER_SENDER, 0, 0, 5 * i as u64);
                if i % 17 == 16 {
                    obs.end = EndReason::Taken.code();
                }
                let mut at = || [rng.random_range(-18.0..18.0), rng.random_range(-18.0..18.0)];
                obs.ball.pos = at();
                for k in 0..3 {
                    obs.keepers[k].pos = at();
                }
                for t in 0..2 {
                    obs.takers_state[t].pos = at();
                }
                obs
            })
            .collect()
    }

    fn decide(t: &mut Taker, obs: &Observation) -> aarl_protocol::ActionMsg {
        t.observe(obs);
        t.step().unwrap()
    }

    #[test]
    fn a_restored_taker_decides_and_learns_as_the_saved_one_goes_on() {
        let dir = tempfile::tempdir().unwrap();
        let obs = observations(300);
        let mut a = taker(Strategy::Aarl);
        for o in &obs[..150] {
            decide(&mut a, o);
        }
        let mut saver = TakerCheckpointer::new(dir.path(), 0, 7, None);
        saver.save(&a, 750, None).unwrap();
        let mut b = taker(Strategy::Aarl);
        restore(&mut b, dir.path(), 750, 7).unwrap();
        assert_eq!(b.counters(), a.counters());
        for o in &obs[150..] {
            assert_eq!(decide(&mut a, o), decide(&mut b, o));
        }
        assert!(a.learner() == b.learner(), "the learners end equal");

        // Another configuration's checkpoint, or another kind of taker, is refused.
        let e = restore(&mut taker(Strategy::Aarl), dir.path(), 750, 8).unwrap_err();
        assert!(e.to_string().contains("config.toml changed"), "{e}");
        let e = restore(&mut taker(Strategy::HandCoded), dir.path(), 750, 7).unwrap_err();
        assert!(e.to_string().contains("do not learn"), "{e}");
        assert!(restore(&mut taker(Strategy::Aarl), dir.path(), 755, 7).is_err());
    }

    #[test]
    fn a_taker_keeps_its_two_newest_checkpoints() {
        let dir = tempfile::tempdir().unwrap();
        let t = taker(Strategy::Sarsa);
        let mut saver = TakerCheckpointer::new(dir.path(), 0, 1, Some(5));
        for cycle in [10, 15, 20] {
            saver.save(&t, cycle, None).unwrap();
        }
        let kept = checkpoint::cycles(dir.path(), Writer::Taker(0));
        assert_eq!(kept, [20, 15]);
    }
}
