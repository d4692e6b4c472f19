//! One taker's decision procedure (paper section 4, the AARL additions to Algorithm 1): the one
//! path from an observation to an action message, used by the `aarl-taker` process and the
//! in-process transport alike, so every transport computes exactly the same thing. A decision
//! has two halves around the argument exchange, which is the transport's business:
//!
//! 1. [`Taker::observe`] reads the observation and returns the taker's applicable arguments
//!    as the message to publish to its teammates;
//! 2. the transport hands each teammate's message to [`Taker::accept`], which validates it;
//! 3. [`Taker::step`] builds SCAF → VSCAF → AF⁻ from its own and the accepted arguments, takes
//!    the grounded extension, turns it into Φ (Eq. 1), runs one SARSA(λ) step and returns the
//!    action message, with `MarkKeeper(p)` resolved to the keeper that is `K_p` in this
//!    taker's own view.

use crate::argumentation::features::Features;
use crate::argumentation::scene::Scene;
use crate::channel::{Channel, ChannelConfig, Delivery, Fallback};
use crate::learning::shaping::{self, Shaping, ShapingConfig, ShapingContext, hand_coded_action};
use crate::learning::state_vector;
use crate::{ArgumentSet, Engine, Learner, LearnerConfig, Strategy};
use aarl_protocol::{
    ActionMsg, ArgumentBits, ArgumentMsg, Header, MAX_TAKERS, Observation, TakerAction,
};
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
#[serde(default)]
pub struct TakerCounters {
    pub decisions: u64,
    /// Decisions whose grounded extension was non-empty (argument strategies only).
    pub grounded_nonempty: u64,
    /// Episodes this taker saw end (terminal updates for learners).
    pub episodes_ended: u64,
    /// Teammate deliveries this taker expected (one per teammate per decision), and of
    /// those: lost, arrived late, or not yet arrived (sent in the previous episode); only
    /// with an imperfect `[exchange]` channel.
    pub deliveries_attempted: u64,
    pub deliveries_lost: u64,
    pub deliveries_late: u64,
    pub deliveries_not_yet: u64,
    /// Decisions where a fallback stood in for some teammate's arguments.
    pub fallback_decisions: u64,
    /// Decisions where this taker's recommended action differed from what a perfect exchange
    /// would have given it.
    pub recommendation_differs: u64,
    /// Real time: teammate deliveries this taker stopped waiting for at its exchange deadline
    /// (`[runtime] exchange_deadline_ms`); the `[exchange]` fallback stood in for them.
    #[serde(default)]
    pub deliveries_given_up: u64,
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
    #[error("step() called before observe()")]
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
    /// The simulated channel its teammates' arguments come through.
    pub channel: &'a ChannelConfig,
    /// Seed of its channel stream ([`crate::channel::channel_seed`]).
    pub channel_seed: u64,
}

/// One taker: argumentation engine, learner and potential function, with every buffer
/// allocated at construction.
#[derive(Debug)]
pub struct Taker {
    me: usize,
    takers: usize,
    exchange: Exchange,
    engine: Option<Engine>,
    learner: Option<Learner>,
    shaping: Option<Box<dyn Shaping>>,
    /// The imperfect channel, when there is one (`None`: every delivery arrives on time).
    channel: Option<Channel>,
    /// What stands in for a teammate's arguments that did not arrive in time (real time).
    fallback: Fallback,
    /// Teammates given up on for the current decision (bit per taker).
    given_up: u16,
    step_reward: f64,
    end_reward: f64,
    observed: Option<Observed>,
    /// Teammates' arguments accepted for the current decision (own slot stays empty).
    inbox: [ArgumentBits; MAX_TAKERS],
    state: Vec<f64>,
    potentials: Vec<f64>,
    counters: TakerCounters,
}

#[derive(Debug, Clone, Copy)]
struct Observed {
    header: Header,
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
        let channel =
            (engine.is_some() && takers > 1 && crate::channel::applies(exchange, setup.channel))
                .then(|| Channel::new(*setup.channel, takers, setup.channel_seed));
        Ok(Taker {
            me,
            takers,
            exchange,
            engine,
            learner,
            shaping: shaping::for_strategy(strategy, setup.arguments.c, setup.shaping),
            channel,
            fallback: setup.channel.fallback,
            given_up: 0,
            step_reward: setup.learner.step_reward,
            end_reward: setup.learner.end_reward,
            observed: None,
            inbox: [ArgumentBits::default(); MAX_TAKERS],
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

    /// Between decisions, a taker's state is its counters and its learner (weights, traces,
    /// exploration generator, the episode in progress); the engine and the potentials are
    /// functions of the setup, and the rest is scratch overwritten each decision.
    pub(crate) fn state(&self) -> (TakerCounters, Option<&Learner>, Option<&Channel>) {
        (self.counters, self.learner.as_ref(), self.channel.as_ref())
    }

    /// Puts back what [`Taker::state`] gave, refusing a learner of another shape or setting.
    pub(crate) fn restore(
        &mut self,
        counters: TakerCounters,
        learner: Option<Learner>,
        channel: Option<Channel>,
    ) -> Result<(), String> {
        match (&self.channel, &channel) {
            (None, None) => {}
            (Some(mine), Some(saved)) if mine.config() == saved.config() => {}
            _ => return Err("its [exchange] channel is not this run's".into()),
        }
        match (&self.learner, &learner) {
            (None, None) => {}
            (Some(mine), Some(saved))
                if mine.config == saved.config
                    && mine.kinds == saved.kinds
                    && mine.n_actions == saved.n_actions => {}
            (Some(_), Some(_)) => {
                return Err("its learner has another configuration than this run's".into());
            }
            (Some(_), None) => return Err("it has no learner; this run's takers learn".into()),
            (None, Some(_)) => {
                return Err("it has a learner; this run's takers do not learn".into());
            }
        }
        self.counters = counters;
        self.learner = learner;
        self.channel = channel;
        self.observed = None;
        Ok(())
    }

    /// First half of a decision: reads the observation and returns this taker's applicable
    /// arguments as the message to publish when it exchanges them with its teammates.
    pub fn observe(&mut self, obs: &Observation) -> Option<ArgumentMsg> {
        let scene = Scene::from_observation(obs);
        let features = Features::new(&scene);
        let own_bits = match &self.engine {
            Some(engine) => engine.applicable(&features, self.me),
            None => ArgumentBits::default(),
        };
        let h = obs.header;
        let header = Header::new(self.me as u32, h.run_id, h.episode, h.cycle);
        self.observed = Some(Observed {
            header,
            scene,
            features,
            episode_ended: obs.end_reason().is_some(),
            own_bits,
        });
        self.inbox = [ArgumentBits::default(); MAX_TAKERS];
        self.given_up = 0;
        self.exchanges_arguments()
            .then(|| ArgumentMsg::new(header, own_bits))
    }

    /// Takes teammate `sender`'s applicable arguments for the current decision, if they are a
    /// teammate's and name only candidates that teammate can hold; returns whether they were
    /// accepted (a refused message is the transport's to count).
    pub fn accept(&mut self, sender: u32, bits: &ArgumentBits) -> bool {
        let sender = sender as usize;
        let valid = self.exchanges_arguments()
            && sender != self.me
            && sender < self.takers
            && self
                .engine
                .as_ref()
                .is_some_and(|e| e.check_bits(sender, bits).is_ok());
        if valid {
            self.inbox[sender] = *bits;
        }
        valid
    }

    /// Real time: teammate `sender`'s arguments did not come by the exchange deadline; the
    /// decision uses the `[exchange]` fallback for them (and is flagged as having fallen back).
    pub fn give_up(&mut self, sender: usize) {
        if sender < self.takers && sender != self.me && self.given_up & (1 << sender) == 0 {
            self.given_up |= 1 << sender;
            self.counters.deliveries_given_up += 1;
        }
    }

    /// Fills in the teammates given up on with the fallback's arguments.
    fn stand_in_for_given_up(&mut self, obs: &Observed) -> u32 {
        let (Some(engine), true) = (&self.engine, self.given_up != 0) else {
            return 0;
        };
        for s in (0..self.takers).filter(|s| self.given_up & (1 << s) != 0) {
            self.inbox[s] = match self.fallback {
                Fallback::Local => engine.applicable(&obs.features, s),
                Fallback::Last => self
                    .channel
                    .as_ref()
                    .and_then(|c| c.last(s, obs.header.episode))
                    .unwrap_or_default(),
                Fallback::None => ArgumentBits::default(),
            };
        }
        self.counters.fallback_decisions += 1;
        ActionMsg::FELL_BACK
    }

    /// Second half of a decision: decides from the observation and the accepted teammates'
    /// arguments and returns the action message for the server.
    pub fn step(&mut self) -> Result<ActionMsg, TakerError> {
        let obs = self.observed.take().ok_or(TakerError::NoObservation)?;
        let (action, grounded_digest, flags) = self.decide(&obs)?;
        let keeper = match action {
            TakerAction::MarkKeeper(p) => Some(obs.features.keeper_order[p as usize - 1]),
            TakerAction::TackleBall => None,
        };
        let mut msg = ActionMsg::new(obs.header, action, keeper, grounded_digest);
        msg.flags = flags;
        Ok(msg)
    }

    /// The union of my arguments and my teammates' as the channel delivered them, with the
    /// [`ActionMsg`] flags saying how it was made; counts the deliveries.
    fn through_channel(&mut self, obs: &Observed) -> (ArgumentBits, u32) {
        let mut union = obs.own_bits;
        let mut flags = 0;
        let (Some(channel), Some(engine)) = (&mut self.channel, &self.engine) else {
            return (union, flags);
        };
        let c = &mut self.counters;
        let decision = c.decisions;
        let episode = obs.header.episode;
        for s in (0..self.takers).filter(|&s| s != self.me) {
            c.deliveries_attempted += 1;
            let bits = match channel.deliver(s, decision, episode, self.inbox[s]) {
                Delivery::OnTime(bits) => bits,
                Delivery::Late(bits) => {
                    c.deliveries_late += 1;
                    flags |= ActionMsg::LATE;
                    bits
                }
                missing => {
                    if missing == Delivery::Lost {
                        c.deliveries_lost += 1;
                    } else {
                        c.deliveries_not_yet += 1;
                    }
                    flags |= ActionMsg::FELL_BACK;
                    match channel.config().fallback {
                        Fallback::Local => engine.applicable(&obs.features, s),
                        Fallback::Last => channel.last(s, episode).unwrap_or_default(),
                        Fallback::None => ArgumentBits::default(),
                    }
                }
            };
            for (u, b) in union.iter_mut().zip(&bits) {
                *u |= b;
            }
        }
        if flags & ActionMsg::FELL_BACK != 0 {
            c.fallback_decisions += 1;
        }
        (union, flags)
    }

    /// The action (with `MarkKeeper` by rank), the digest of the grounded extension and the
    /// [`ActionMsg`] flags.
    fn decide(&mut self, obs: &Observed) -> Result<(TakerAction, u64, u32), TakerError> {
        let gave_up = self.stand_in_for_given_up(obs);
        let channelled = self.channel.is_some().then(|| self.through_channel(obs));
        self.counters.decisions += 1;
        let flags = channelled.map_or(0, |(_, f)| f) | gave_up;
        let (recommended, grounded_digest) = match &mut self.engine {
            Some(engine) => {
                let mut union = match self.exchange {
                    Exchange::Arguments => obs.own_bits,
                    Exchange::Local => engine.applicable_all(&obs.features),
                };
                if self.exchange == Exchange::Arguments {
                    for bits in &self.inbox[..self.takers] {
                        for (u, b) in union.iter_mut().zip(bits) {
                            *u |= b;
                        }
                    }
                }
                // `union` is what a perfect exchange gives; with a channel, what arrived.
                if let Some((arrived, _)) = channelled {
                    let perfect = engine.decide(&union).recommended(self.me);
                    union = arrived;
                    if engine.decide(&union).recommended(self.me) != perfect {
                        self.counters.recommendation_differs += 1;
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
            return Ok((hand_coded_action(recommended), grounded_digest, flags));
        };
        if obs.episode_ended && learner.in_episode() {
            learner.end_episode(self.end_reward)?;
        }
        state_vector::write(&obs.features, self.me, &mut self.state)?;
        let potentials = match &mut self.shaping {
            Some(shaping) => {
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
        Ok((TakerAction::from_index(index), grounded_digest, flags))
    }
}

/// The exploration seed of taker `me` in a run seeded with `run_seed`: a SplitMix64 step of
/// both, so takers (and the server's streams) never share a sequence.
pub fn taker_seed(run_seed: u64, me: usize) -> u64 {
    aarl_protocol::seed::mix(
        run_seed
            .wrapping_add(0x5EED_7A4E_0000_0000)
            .wrapping_add((me as u64 + 1).wrapping_mul(aarl_protocol::seed::GOLDEN)),
    )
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
            channel: &crate::channel::ChannelConfig::default(),
            channel_seed: 0,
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
        let msgs: Vec<ArgumentMsg> = exchanging
            .iter_mut()
            .zip(&obs)
            .map(|(t, o)| t.observe(o).unwrap())
            .collect();
        assert_eq!(msgs[1].header.sender, 1, "stamped with the sender");
        assert!(
            !exchanging[0].accept(1, &msgs[0].bits),
            "taker 0's bits are not taker 1's"
        );
        assert!(!exchanging[0].accept(0, &msgs[0].bits), "not from itself");
        assert!(exchanging[0].accept(1, &msgs[1].bits));
        assert!(exchanging[1].accept(0, &msgs[0].bits));
        let d0 = exchanging[0].step().unwrap();
        let d1 = exchanging[1].step().unwrap();
        assert_eq!(d0.grounded_digest, d1.grounded_digest);
        // The taker closest to the holder is told to tackle (TK promotes the top value).
        assert_eq!(d0.action, TakerAction::TackleBall.code());
        assert_eq!(d0.keeper, aarl_protocol::NO_KEEPER);
        assert_eq!(d0.header.sender, 0);

        let mut local = taker(Strategy::HandCoded, Exchange::Local, 0);
        assert_eq!(local.observe(&obs[0]), None, "a local taker sends nothing");
        assert!(!local.accept(1, &msgs[1].bits), "and accepts nothing");
        assert_eq!(local.step().unwrap(), d0);
    }

    #[test]
    fn a_teammate_given_up_on_is_replaced_by_the_local_fallback() {
        // The default fallback is `local`: the missing arguments are derived from my own view,
        // so with the same view the decision is the perfect exchange's, flagged as fallen back.
        let obs = [observation(0), observation(1)];
        let mut t = [
            taker(Strategy::HandCoded, Exchange::Arguments, 0),
            taker(Strategy::HandCoded, Exchange::Arguments, 1),
        ];
        let m1 = t[1].observe(&obs[1]).unwrap();
        t[0].observe(&obs[0]).unwrap();
        t[0].accept(1, &m1.bits);
        let perfect = t[0].step().unwrap();
        assert_eq!(perfect.flags, 0);
        t[0].observe(&obs[0]).unwrap();
        t[0].give_up(1);
        t[0].give_up(1);
        t[0].give_up(0);
        let fell_back = t[0].step().unwrap();
        assert_eq!(fell_back.flags, ActionMsg::FELL_BACK);
        assert_eq!(
            (fell_back.action, fell_back.grounded_digest),
            (perfect.action, perfect.grounded_digest)
        );
        let c = t[0].counters();
        assert_eq!((c.deliveries_given_up, c.fallback_decisions), (1, 1));
        // The next decision starts with nobody given up.
        t[0].observe(&obs[0]).unwrap();
        t[0].accept(1, &m1.bits);
        assert_eq!(t[0].step().unwrap().flags, 0);
    }

    #[test]
    fn mark_keeper_names_the_keeper_the_taker_saw() {
        // Keepers listed so that ids and ranks differ; sarsa explores every action.
        let mut t = taker(Strategy::Sarsa, Exchange::Arguments, 1);
        let mut seen = [false; 3];
        for round in 0..200 {
            let mut obs = observation(1);
            let shift = round % 3;
            let places = [[0.5, 0.0], [12.0, 0.0], [0.0, 15.0]];
            for k in 0..3 {
                obs.keepers[k].pos = places[(k + shift) % 3];
            }
            obs.header.cycle = 5 * round as u64;
            t.observe(&obs);
            let msg = t.step().unwrap();
            let action = TakerAction::from_code(msg.action, 2).unwrap();
            seen[action.index()] = true;
            let order = Features::new(&Scene::from_observation(&obs)).keeper_order;
            match action {
                TakerAction::MarkKeeper(p) => {
                    assert_eq!(msg.keeper as usize, order[p as usize - 1]);
                }
                TakerAction::TackleBall => assert_eq!(msg.keeper, aarl_protocol::NO_KEEPER),
            }
        }
        assert_eq!(seen, [true; 3], "every action was taken at least once");
    }

    #[test]
    fn learners_start_and_end_episodes_from_the_observation() {
        let mut t = taker(Strategy::Sarsa, Exchange::Arguments, 0);
        assert_eq!(
            t.observe(&observation(0)),
            None,
            "sarsa takers exchange no arguments"
        );
        t.step().unwrap();
        assert!(t.learner().unwrap().in_episode());
        let mut ended = observation(0);
        ended.end = aarl_protocol::EndReason::Taken.code();
        t.observe(&ended);
        let d = t.step().unwrap();
        assert_eq!(d.grounded_digest, 0);
        assert_eq!(t.counters().episodes_ended, 1);
        assert_eq!(t.counters().decisions, 2);
        assert!(matches!(t.step(), Err(TakerError::NoObservation)));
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
            channel: &crate::channel::ChannelConfig::default(),
            channel_seed: 0,
        };
        assert!(matches!(
            Taker::new(&setup),
            Err(TakerError::NoTakerProcess(_))
        ));
        assert_ne!(taker_seed(1, 0), taker_seed(1, 1));
        assert_ne!(taker_seed(1, 0), taker_seed(2, 0));
    }
}
