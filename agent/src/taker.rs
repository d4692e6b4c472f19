//! One taker's decision procedure (paper section 4, the AARL additions to Algorithm 1), shared
//! by the `aarl-taker` process and the in-process transport so both compute exactly the same
//! thing. A decision has two halves around the argument exchange:
//! [`Taker::observe`] reads the observation and returns the taker's applicable arguments for
//! its teammates; [`Taker::decide`] takes the teammates' arguments, builds SCAF → VSCAF → AF⁻,
//! takes the grounded extension, turns it into Φ and runs one SARSA(λ) step.

use crate::argumentation::features::Features;
use crate::argumentation::scene::Scene;
use crate::learning::shaping::{Shaping, ShapingConfig, ShapingContext, hand_coded_action};
use crate::learning::state_vector;
use crate::{ArgumentSet, Engine, Learner, LearnerConfig, Strategy};
use aarl_protocol::{ArgumentBits, MAX_TAKERS, Observation, TakerAction};
use serde::{Deserialize, Serialize};

/// Where a taker gets its teammates' applicable arguments from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum Exchange {
    /// Teammates publish the indexes of their applicable arguments (communication).
    #[default]
    Arguments,
    /// Each taker evaluates its teammates' premises on its own observation (no messages).
    Local,
}

impl Exchange {
    pub fn name(self) -> &'static str {
        match self {
            Exchange::Arguments => "arguments",
            Exchange::Local => "local",
        }
    }
}

/// Counters a taker reports at the end of a run.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct TakerCounters {
    pub decisions: u64,
    /// Decisions whose grounded extension was non-empty (argument strategies only).
    pub grounded_nonempty: u64,
    /// Episodes this taker saw end (terminal updates for learners).
    pub episodes_ended: u64,
}

/// A taker could not act on an observation.
#[derive(Debug, thiserror::Error)]
pub enum TakerError {
    #[error("strategy {0} has no taker processes (the server runs those takers itself)")]
    NoTakerProcess(Strategy),
    #[error("taker index {me} for {takers} takers")]
    Index { me: usize, takers: usize },
    #[error(transparent)]
    Engine(#[from] crate::EngineError),
    #[error(transparent)]
    Learner(#[from] crate::LearnerError),
    #[error(transparent)]
    StateVector(#[from] state_vector::StateVectorError),
    #[error("decide() called before observe()")]
    NoObservation,
}

/// What a taker needs to know about its run.
#[derive(Debug, Clone)]
pub struct TakerSetup<'a> {
    pub me: usize,
    pub takers: usize,
    pub strategy: Strategy,
    pub exchange: Exchange,
    pub arguments: &'a ArgumentSet,
    pub learner: &'a LearnerConfig,
    pub shaping: &'a ShapingConfig,
    /// The taker's own exploration seed (derive it from the run seed and the index).
    pub seed: u64,
}

/// The result of one decision.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TakerDecision {
    pub action: TakerAction,
    /// Digest of the grounded extension this taker computed (0 for strategies without
    /// arguments), so the server can count disagreements.
    pub grounded_digest: u64,
}

/// One taker: argumentation engine, learner and potential function, with every buffer
/// allocated at construction.
#[derive(Debug)]
pub struct Taker {
    me: usize,
    takers: usize,
    strategy: Strategy,
    exchange: Exchange,
    engine: Option<Engine>,
    learner: Option<Learner>,
    shaping: Option<Box<dyn Shaping>>,
    step_reward: f64,
    end_reward: f64,
    observed: Option<Observed>,
    state: Vec<f64>,
    potentials: Vec<f64>,
    counters: TakerCounters,
}

#[derive(Debug, Clone, Copy)]
struct Observed {
    scene: Scene,
    features: Features,
    episode_ended: bool,
    own_bits: ArgumentBits,
}

impl Taker {
    pub fn new(setup: &TakerSetup<'_>) -> Result<Taker, TakerError> {
        let TakerSetup {
            me,
            takers,
            strategy,
            exchange,
            ..
        } = *setup;
        if strategy == Strategy::Keepaway {
            return Err(TakerError::NoTakerProcess(strategy));
        }
        if me >= takers || takers > MAX_TAKERS {
            return Err(TakerError::Index { me, takers });
        }
        let engine = if strategy.uses_arguments() {
            Some(Engine::new(setup.arguments, takers)?)
        } else {
            None
        };
        let learner = if strategy.is_learning() {
            Some(Learner::takeaway(setup.learner, takers, setup.seed)?)
        } else {
            None
        };
        Ok(Taker {
            me,
            takers,
            strategy,
            exchange,
            engine,
            learner,
            shaping: strategy.shaping(setup.arguments.c, setup.shaping),
            step_reward: setup.learner.step_reward,
            end_reward: setup.learner.end_reward,
            observed: None,
            state: vec![0.0; state_vector::len(takers)],
            potentials: vec![0.0; TakerAction::count(takers)],
            counters: TakerCounters::default(),
        })
    }

    pub fn me(&self) -> usize {
        self.me
    }

    /// Whether this taker publishes its arguments and waits for its teammates' each decision.
    pub fn exchanges_arguments(&self) -> bool {
        self.engine.is_some() && self.exchange == Exchange::Arguments && self.takers > 1
    }

    pub fn counters(&self) -> TakerCounters {
        self.counters
    }

    pub fn learner(&self) -> Option<&Learner> {
        self.learner.as_ref()
    }

    /// First half of a decision: reads the observation and returns this taker's applicable
    /// arguments when it must publish them to its teammates.
    pub fn observe(&mut self, obs: &Observation) -> Option<ArgumentBits> {
        let scene = Scene::from_observation(obs);
        let features = Features::new(&scene);
        let own_bits = match &self.engine {
            Some(engine) => engine.applicable(&features, self.me),
            None => ArgumentBits::default(),
        };
        self.observed = Some(Observed {
            scene,
            features,
            episode_ended: obs.end_reason().is_some(),
            own_bits,
        });
        self.exchanges_arguments().then_some(own_bits)
    }

    /// Checks a teammate's argument message against the candidates it may hold.
    pub fn check_teammate(&self, sender: usize, bits: &ArgumentBits) -> bool {
        sender != self.me
            && sender < self.takers
            && self
                .engine
                .as_ref()
                .is_some_and(|e| e.check_bits(sender, bits).is_ok())
    }

    /// Second half of a decision. `teammates` are the argument bits received from the other
    /// takers (ignored unless this taker exchanges arguments; already validated).
    pub fn decide(&mut self, teammates: &[ArgumentBits]) -> Result<TakerDecision, TakerError> {
        let obs = self.observed.take().ok_or(TakerError::NoObservation)?;
        self.counters.decisions += 1;
        let (recommended, grounded_digest) = match &mut self.engine {
            Some(engine) => {
                let mut union = match self.exchange {
                    Exchange::Arguments => obs.own_bits,
                    Exchange::Local => engine.applicable_all(&obs.features),
                };
                if self.exchange == Exchange::Arguments {
                    for bits in teammates {
                        for (u, b) in union.iter_mut().zip(bits) {
                            *u |= b;
                        }
                    }
                }
                let decision = engine.decide(&union);
                if decision.grounded().iter().any(|w| *w != 0) {
                    self.counters.grounded_nonempty += 1;
                }
                (decision.recommended(self.me), decision.digest())
            }
            None => (None, 0),
        };
        if obs.episode_ended {
            self.counters.episodes_ended += 1;
        }
        let Some(learner) = &mut self.learner else {
            return Ok(TakerDecision {
                action: hand_coded_action(recommended),
                grounded_digest,
            });
        };
        if obs.episode_ended && learner.in_episode() {
            learner.end_episode(self.end_reward)?;
        }
        state_vector::write(&obs.features, self.me, &mut self.state)?;
        let potentials = match &mut self.shaping {
            Some(shaping) if self.strategy != Strategy::Sarsa => {
                let ctx = ShapingContext {
                    scene: &obs.scene,
                    features: &obs.features,
                    me: self.me,
                    recommended,
                };
                shaping.potentials(&ctx, &mut self.potentials);
                Some(self.potentials.as_slice())
            }
            _ => None,
        };
        let index = if learner.in_episode() {
            learner.step(self.step_reward, &self.state, potentials)?
        } else {
            learner.start_episode(&self.state, potentials)?
        };
        Ok(TakerDecision {
            action: TakerAction::from_index(index),
            grounded_digest,
        })
    }
}

/// The exploration seed of taker `me` in a run seeded with `run_seed`: a SplitMix64 step of
/// both, so takers (and the server's streams) never share a sequence.
pub fn taker_seed(run_seed: u64, me: usize) -> u64 {
    let mut z = run_seed
        .wrapping_add(0x5EED_7A4E_0000_0000)
        .wrapping_add((me as u64 + 1).wrapping_mul(0x9E37_79B9_7F4A_7C15));
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::learning::shaping::ShapingConfig;
    use aarl_protocol::{Body, Header};

    fn observation(me: usize) -> Observation {
        // 2-Takeaway: keeper 0 holds the ball; taker 0 is next to it, taker 1 far away.
        let mut obs = Observation {
            takers: 2,
            observer: me as u32,
            decision_due: 1,
            ..Default::default()
        };
        obs.header = Header::new(aarl_protocol::SERVER_SENDER, 0, 0, 0);
        obs.ball = Body {
            pos: [0.0, 0.0],
            ..Default::default()
        };
        for (k, p) in [[0.5, 0.0], [12.0, 0.0], [0.0, 15.0]]
            .into_iter()
            .enumerate()
        {
            obs.keepers[k].pos = p;
        }
        obs.takers_state[0].pos = [2.0, 1.0];
        obs.takers_state[1].pos = [8.0, 9.0];
        obs
    }

    fn taker(strategy: Strategy, exchange: Exchange, me: usize) -> Taker {
        let set = ArgumentSet::builtin();
        let learner = LearnerConfig::default();
        let shaping = ShapingConfig::default();
        Taker::new(&TakerSetup {
            me,
            takers: 2,
            strategy,
            exchange,
            arguments: &set,
            learner: &learner,
            shaping: &shaping,
            seed: taker_seed(1, me),
        })
        .unwrap()
    }

    #[test]
    fn exchanged_and_local_arguments_give_the_same_decision_on_the_same_view() {
        let obs = [observation(0), observation(1)];
        let mut exchanging = [
            taker(Strategy::HandCoded, Exchange::Arguments, 0),
            taker(Strategy::HandCoded, Exchange::Arguments, 1),
        ];
        let bits: Vec<ArgumentBits> = exchanging
            .iter_mut()
            .zip(&obs)
            .map(|(t, o)| t.observe(o).unwrap())
            .collect();
        assert!(exchanging[0].check_teammate(1, &bits[1]));
        assert!(
            !exchanging[0].check_teammate(1, &bits[0]),
            "taker 0's bits are not taker 1's"
        );
        let d0 = exchanging[0]
            .decide(&[ArgumentBits::default(), bits[1]])
            .unwrap();
        let d1 = exchanging[1]
            .decide(&[bits[0], ArgumentBits::default()])
            .unwrap();
        assert_eq!(d0.grounded_digest, d1.grounded_digest);
        // The taker closest to the holder is told to tackle (TK promotes the top value).
        assert_eq!(d0.action, TakerAction::TackleBall);

        let mut local = taker(Strategy::HandCoded, Exchange::Local, 0);
        assert_eq!(local.observe(&obs[0]), None, "a local taker sends nothing");
        assert_eq!(local.decide(&[]).unwrap(), d0);
    }

    #[test]
    fn learners_start_and_end_episodes_from_the_observation() {
        let mut t = taker(Strategy::Sarsa, Exchange::Arguments, 0);
        assert_eq!(
            t.observe(&observation(0)),
            None,
            "sarsa takers exchange no arguments"
        );
        t.decide(&[]).unwrap();
        assert!(t.learner().unwrap().in_episode());
        let mut ended = observation(0);
        ended.end = aarl_protocol::EndReason::Taken.code();
        t.observe(&ended);
        let d = t.decide(&[]).unwrap();
        assert_eq!(d.grounded_digest, 0);
        assert_eq!(t.counters().episodes_ended, 1);
        assert_eq!(t.counters().decisions, 2);
        assert!(matches!(t.decide(&[]), Err(TakerError::NoObservation)));
    }

    #[test]
    fn keepaway_takers_are_not_processes() {
        let set = ArgumentSet::builtin();
        let learner = LearnerConfig::default();
        let shaping = ShapingConfig::default();
        let setup = TakerSetup {
            me: 0,
            takers: 2,
            strategy: Strategy::Keepaway,
            exchange: Exchange::Arguments,
            arguments: &set,
            learner: &learner,
            shaping: &shaping,
            seed: 0,
        };
        assert!(matches!(
            Taker::new(&setup),
            Err(TakerError::NoTakerProcess(_))
        ));
        assert_ne!(taker_seed(1, 0), taker_seed(1, 1));
        assert_ne!(taker_seed(1, 0), taker_seed(2, 0));
    }
}
