//! The whole simulation state in one serialisable value, stepped one 100 ms cycle at a time in
//! the strict order of spec §7.2: every player decides from the same start-of-cycle state;
//! commands are applied in id order (keepers, then takers); ball and players accelerate,
//! clip, get noise, move and decay; overlaps are resolved; the referee checks; tackle freezes
//! count down; the cycle counter advances.

use crate::sim::commands::{self, Command};
use crate::sim::config::{
    ActionError, ConfigError, HearAt, InterceptModel, ObservationMode, OwnBody, OwnKick,
    Perception, PlayerQueries, SayEncoding, SeePhases, SeenVelocity, TakerControl, UnseenPlayers,
    WorldConfig,
};
use crate::sim::geom::V2;
use crate::sim::keepers::{self, KeeperMemory, KeeperView};
use crate::sim::observe;
use crate::sim::params::Params;
use crate::sim::perception::{self, Me, WorldModel};
use crate::sim::physics::{self, Ball, CollisionScratch, MAX_BODIES, Player};
use crate::sim::prediction::Predictions;
use crate::sim::referee::{self, Referee};
use crate::sim::rng::Streams;
use crate::sim::skills::{self, InterceptMemory};
use crate::sim::takers::{self, Macro, TakerView};
use aarl_protocol::{
    ActionMsg, DECISION_PERIOD, EndReason, Header, MAX_KEEPERS, MAX_TAKERS, Observation,
    SERVER_SENDER, TakerAction,
};
use rand::RngExt;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// One finished episode, as a row of `episodes.csv`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct EpisodeRecord {
    /// 0-based episode number.
    pub episode: u64,
    /// Run cycle of the reset that began it.
    pub start_cycle: u64,
    /// Run cycle after the step whose referee check ended it.
    pub end_cycle: u64,
    pub duration_cycles: u64,
    pub reason: EndReason,
}

/// The simulation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct World {
    config: WorldConfig,
    params: Params,
    ball: Ball,
    keepers: [Player; MAX_KEEPERS],
    takers: [Player; MAX_TAKERS],
    memory: [KeeperMemory; MAX_KEEPERS],
    /// Each taker's interception memory (the keepers' is in their [`KeeperMemory`]).
    taker_memory: [InterceptMemory; MAX_TAKERS],
    macros: [Macro; MAX_TAKERS],
    /// Each hand-coded player's world model (keepers, then takers) under
    /// [`Perception::Framework`].
    models: [WorldModel; MAX_KEEPERS + MAX_TAKERS],
    /// The models were wiped by a reset and have not been updated since.
    wiped: bool,
    referee: Referee,
    streams: Streams,
    cycle: u64,
    episode: u64,
    episode_start: u64,
    /// End code of the episode that ended at the previous step (0 if it did not).
    last_end: u8,
    #[serde(skip)]
    pred: Predictions,
    /// The last step's commands: kept in a checkpoint, since the next `sense_body` reads
    /// whether a player's kick was executed (`[world] own_kick = "performed"`).
    commands: [Command; MAX_KEEPERS + MAX_TAKERS],
    /// Which of `commands` the last step executed as rcssserver counts them
    /// ([`commands::apply`]'s answer; false for a frozen player's).
    counted: [bool; MAX_KEEPERS + MAX_TAKERS],
    #[serde(skip, default)]
    scratch: CollisionScratchCell,
}

/// Collision scratch space; not part of the state.
#[derive(Debug, Clone, Copy, Default)]
struct CollisionScratchCell(CollisionScratch);

impl PartialEq for CollisionScratchCell {
    fn eq(&self, _: &Self) -> bool {
        true
    }
}

impl World {
    /// A world at the reset of its first episode, all randomness derived from `seed`.
    pub fn new(config: &WorldConfig, seed: u64) -> Result<World, ConfigError> {
        let params = Params::for_profile(config.profile);
        let params = if config.noiseless {
            params.noiseless()
        } else {
            params
        };
        World::with_params(config, params, seed)
    }

    /// Like [`World::new`] with explicit constants (the config's profile and noiseless flag
    /// are then ignored).
    pub fn with_params(
        config: &WorldConfig,
        params: Params,
        seed: u64,
    ) -> Result<World, ConfigError> {
        config.validate()?;
        let mut world = World {
            config: config.clone(),
            params,
            ball: Ball::default(),
            keepers: [Player::default(); MAX_KEEPERS],
            takers: [Player {
                body: PI,
                ..Player::default()
            }; MAX_TAKERS],
            memory: [KeeperMemory::default(); MAX_KEEPERS],
            taker_memory: [InterceptMemory::default(); MAX_TAKERS],
            macros: [Macro::TackleBall; MAX_TAKERS],
            models: [WorldModel::new(0); MAX_KEEPERS + MAX_TAKERS],
            wiped: true,
            referee: Referee::default(),
            streams: Streams::new(seed),
            cycle: 0,
            episode: 0,
            episode_start: 0,
            last_end: 0,
            pred: Predictions::default(),
            commands: [Command::None; MAX_KEEPERS + MAX_TAKERS],
            counted: [false; MAX_KEEPERS + MAX_TAKERS],
            scratch: CollisionScratchCell::default(),
        };
        world.draw_see_phases();
        world.reset();
        Ok(world)
    }

    /// Each hand-coded player's `see` phase ([`SeePhases`]): when it connected, drawn once.
    fn draw_see_phases(&mut self) {
        let nk = self.n() + 1;
        let rng = &mut self.streams.perception;
        match self.config.see_phases {
            SeePhases::Players => {
                for m in self.models.iter_mut() {
                    *m = WorldModel::new(rng.random_range(0..4u8));
                }
            }
            SeePhases::Teams | SeePhases::Reference => {
                let keepers = rng.random_range(1..4u8);
                // Drawn in both modes, so `reference` keeps every other draw of `teams`.
                let drawn = rng.random_range(1..4u8);
                let takers = match self.config.see_phases {
                    SeePhases::Reference => SeePhases::one_think_later(keepers),
                    _ => drawn,
                };
                for (i, m) in self.models.iter_mut().enumerate() {
                    *m = WorldModel::new(if i < nk { keepers } else { takers });
                }
            }
        }
        let confident = self.config.player_queries == PlayerQueries::Confident;
        let change_info = self.config.seen_velocity == SeenVelocity::ChangeInfo;
        for m in self.models.iter_mut() {
            m.confident_queries = confident;
            m.change_info = change_info;
            m.performed_kicks = self.config.own_kick == OwnKick::Performed;
            m.unseen_ball_stop = self.config.unseen_ball_stop;
            m.guess_players = self.config.unseen_players == UnseenPlayers::Guessed;
        }
    }

    pub fn config(&self) -> &WorldConfig {
        &self.config
    }

    pub fn params(&self) -> &Params {
        &self.params
    }

    /// N of N-Takeaway.
    pub fn n(&self) -> usize {
        self.config.takers
    }

    /// Cycles since the start of the run.
    pub fn cycle(&self) -> u64 {
        self.cycle
    }

    /// 0-based number of the current episode.
    pub fn episode(&self) -> u64 {
        self.episode
    }

    /// Cycles since the current episode's reset (0 on the reset cycle).
    pub fn episode_cycle(&self) -> u64 {
        self.cycle - self.episode_start
    }

    /// Whether the takers choose a new macro action this cycle: on the first cycle of every
    /// episode and every [`DECISION_PERIOD`] cycles after.
    pub fn decision_due(&self) -> bool {
        self.episode_cycle().is_multiple_of(DECISION_PERIOD)
    }

    /// How the previous episode ended, on the first cycle of the next one.
    pub fn just_ended(&self) -> Option<EndReason> {
        EndReason::from_code(self.last_end)
    }

    pub fn ball(&self) -> &Ball {
        &self.ball
    }

    pub fn keepers(&self) -> &[Player] {
        &self.keepers[..self.n() + 1]
    }

    pub fn takers(&self) -> &[Player] {
        &self.takers[..self.n()]
    }

    pub fn set_run_id(&mut self, run_id: u64) {
        self.config.run_id = run_id;
    }

    /// Places the ball (at rest) and the players (at rest, bodies kept) where a test or a
    /// scenario tool wants them; the episode goes on.
    pub fn set_positions(&mut self, ball: V2, keepers: &[V2], takers: &[V2]) {
        self.ball = Ball {
            pos: ball,
            ..Ball::default()
        };
        for (pl, &pos) in self.keepers.iter_mut().zip(keepers) {
            *pl = Player {
                pos,
                body: pl.body,
                ..Player::default()
            };
        }
        for (pl, &pos) in self.takers.iter_mut().zip(takers) {
            *pl = Player {
                pos,
                body: pl.body,
                ..Player::default()
            };
        }
    }

    /// Sets taker `taker`'s macro action from its action message. `MarkKeeper(p)` marks the
    /// keeper the message names: the one that was `K_p` in the taker's own view (under
    /// quantised observations it may not be `K_p` in the true state; the taker acts on what it
    /// saw). That keeper stays the target until the next call. Meant for decision cycles
    /// ([`World::decision_due`]) in `Learning` mode.
    pub fn set_taker_action(&mut self, taker: usize, msg: &ActionMsg) -> Result<(), ActionError> {
        let n = self.n();
        if taker >= n {
            return Err(ActionError::Taker { taker, takers: n });
        }
        self.macros[taker] = match TakerAction::from_code(msg.action, n)? {
            TakerAction::TackleBall => Macro::TackleBall,
            TakerAction::MarkKeeper(_) if (msg.keeper as usize) <= n => {
                Macro::MarkKeeper(msg.keeper as usize)
            }
            TakerAction::MarkKeeper(_) => {
                return Err(ActionError::Keeper {
                    keeper: msg.keeper,
                    takers: n,
                });
            }
        };
        Ok(())
    }

    /// The commands applied at the last step: keepers in id order, then takers.
    pub fn last_commands(&self) -> &[Command] {
        &self.commands[..2 * self.n() + 1]
    }

    /// For each of [`World::last_commands`], whether the server executed it as rcssserver's
    /// command counters count (a kick at a ball out of reach is sent but not counted).
    pub fn last_counted(&self) -> &[bool] {
        &self.counted[..2 * self.n() + 1]
    }

    /// The keeper's memory of its last pass (for traces).
    pub fn keeper_memory(&self, keeper: usize) -> Option<KeeperMemory> {
        (keeper <= self.n()).then(|| self.memory[keeper])
    }

    /// The macro action taker `taker` is executing (keeper ids, not ranks).
    pub fn taker_macro(&self, taker: usize) -> Option<Macro> {
        (taker < self.n()).then(|| self.macros[taker])
    }

    /// Fills `out` with what taker `taker` observes now (a taker index out of range leaves
    /// `out` untouched).
    pub fn observe(&self, taker: usize, out: &mut Observation) {
        let n = self.n();
        if taker >= n {
            return;
        }
        out.header = Header::new(SERVER_SENDER, self.config.run_id, self.episode, self.cycle);
        out.observer = taker as u32;
        out.takers = n as u32;
        out.decision_due = u8::from(self.decision_due());
        out.end = if self.episode_cycle() == 0 {
            self.last_end
        } else {
            0
        };
        out.checkpoint = 0;
        out._pad = [0; 5];
        out.episode_cycle = self.episode_cycle();
        let observer = match self.config.observation {
            ObservationMode::Exact => None,
            ObservationMode::Quantized => Some(self.takers[taker].pos),
        };
        out.ball = match observer {
            None => observe::exact(self.ball.pos, self.ball.vel, 0.0),
            Some(o) => observe::seen(o, self.ball.pos, self.ball.vel, 0.0),
        };
        for (dst, pl) in out.keepers.iter_mut().zip(&self.keepers[..n + 1]) {
            *dst = observe::player(observer, pl);
        }
        for (dst, pl) in out.takers_state.iter_mut().zip(&self.takers[..n]) {
            *dst = observe::player(observer, pl);
        }
        for dst in &mut out.keepers[n + 1..] {
            *dst = aarl_protocol::Body::default();
        }
        for dst in &mut out.takers_state[n..] {
            *dst = aarl_protocol::Body::default();
        }
    }

    /// Advances one cycle with every player following its policy: the hand-coded keepers, and
    /// the takers' macro actions (`Learning`) or the hand-coded takers (`Keepaway`). Returns
    /// the record of the episode that ended on this cycle; the world is then already reset.
    ///
    /// With [`Perception::Exact`] every hand-coded player decides on the true state (one
    /// shared prediction); with [`Perception::Framework`] each decides on its own world model
    /// ([`crate::sim::perception`]). Learning takers always execute their macro actions on the
    /// exact state, as they observe it.
    pub fn step(&mut self) -> Option<EpisodeRecord> {
        let n = self.n();
        let nk = n + 1;
        let World {
            config,
            params,
            ball,
            keepers,
            takers,
            memory,
            taker_memory,
            macros,
            models,
            wiped,
            pred,
            commands,
            cycle,
            streams,
            counted,
            ..
        } = self;
        let p = &*params;
        let (keepers, takers) = (&keepers[..nk], &takers[..n]);
        let learning = config.taker_control == TakerControl::Learning;
        let bounded = config.intercept == InterceptModel::Bounded;
        let hand_coded = nk + if learning { 0 } else { n };
        let mut deciders = Deciders {
            config,
            p,
            pred,
            memory,
            taker_memory,
            cycle: *cycle,
        };
        let who = |i: usize| {
            if i < nk {
                Me::Keeper(i)
            } else {
                Me::Taker(i - nk)
            }
        };
        if config.perception == Perception::Exact {
            deciders.pred.update_with(p, ball, keepers, takers, bounded);
            for (i, slot) in commands[..hand_coded].iter_mut().enumerate() {
                let all = perception::Confident::ALL;
                *slot = deciders
                    .hand_coded(who(i), (ball, keepers, takers), true, all)
                    .0;
            }
            if learning {
                deciders.learning(macros, (ball, keepers, takers), &mut commands[nk..nk + n]);
            }
            return self.advance();
        }
        for (i, m) in models[..hand_coded].iter_mut().enumerate() {
            if *wiped {
                // The referee's `training` message goes out in the step that reset the field
                // (`KeepawayRef::analyse`), before that cycle's `sense_body` and `see`.
                m.wipe();
            }
            let truth = (&*ball, keepers, takers);
            let last_kick = matches!(commands[i], Command::Kick { .. }).then_some(counted[i]);
            m.update(
                p,
                who(i),
                truth,
                (*cycle, last_kick),
                &mut streams.perception,
            );
        }
        *wiped = false;
        if learning {
            deciders.pred.update_with(p, ball, keepers, takers, bounded);
            deciders.learning(macros, (ball, keepers, takers), &mut commands[nk..nk + n]);
        }
        let mut reports = [None; MAX_BODIES];
        let mut opponent_reports = [None; MAX_BODIES];
        for (i, m) in models[..hand_coded].iter_mut().enumerate() {
            let (b, ks, ts) = m.picture(n);
            let me_pl = who(i).body_in(&ks, &ts);
            let (cmd, look) = if m.ball.confidence(*cycle) < perception::BALL_CONF {
                // searchBall, alignNeckWithBody
                (
                    skills::search_ball(p, &me_pl, b.pos),
                    perception::Look::Body,
                )
            } else {
                let (ks, ts) = (&ks[..nk], &ts[..n]);
                let sure = m.all_players_confident(n, *cycle);
                let confident = config.player_queries == PlayerQueries::Confident;
                let known = if confident {
                    m.confident(*cycle)
                } else {
                    perception::Confident::ALL
                };
                // The opponents a decision asks about are the confident ones; its own team
                // keeps ids (the deciding player's among them) and a mask.
                let (opp_takers, opp_keepers);
                if i < nk {
                    let ts = if confident {
                        opp_takers = perception::confident_only(ts, &known.takers);
                        &opp_takers.0[..opp_takers.1]
                    } else {
                        ts
                    };
                    deciders
                        .pred
                        .update_known(p, &b, ks, ts, bounded, &known.keepers);
                    deciders.hand_coded(who(i), (&b, ks, ts), sure, known)
                } else {
                    // With no keeper known the framework would mark an illegal object; ours
                    // then asks about every belief.
                    let ks = if confident {
                        opp_keepers = perception::confident_only(ks, &known.keepers);
                        if opp_keepers.1 > 0 {
                            &opp_keepers.0[..opp_keepers.1]
                        } else {
                            ks
                        }
                    } else {
                        ks
                    };
                    deciders.pred.update_with(p, &b, ks, ts, bounded);
                    deciders.hand_coded(who(i), (&b, ks, ts), sure, known)
                }
            };
            let report = m.ball_report(p, &me_pl, cmd, *cycle);
            reports[i] = match config.say_encoding {
                SayEncoding::Exact => report,
                SayEncoding::Characters => report.map(|r| r.encoded(i >= nk)),
            };
            if config.say_opponent {
                let r = m.opponent_report(who(i), &me_pl, n, *cycle);
                opponent_reports[i] = match config.say_encoding {
                    SayEncoding::Exact => r,
                    SayEncoding::Characters => r.map(|r| r.encoded(i >= nk)),
                };
            }
            if let Command::Kick { power, dir } = cmd {
                m.kicked(p, &me_pl, &b, power, dir);
            }
            if config.own_body == OwnBody::DeadReckoned {
                m.steered(p, &me_pl, cmd);
            }
            m.turn_neck(p, &me_pl, cmd, look);
            if config.sense_collision {
                m.commanded(p, &me_pl, cmd);
            }
            commands[i] = cmd;
        }
        // One teammate's say message each, heard after every decision of this cycle.
        for i in 0..hand_coded {
            let (team, first) = if i < nk { (keepers, 0) } else { (takers, nk) };
            let Some(j) = perception::heard(team, i - first, &mut streams.perception) else {
                continue;
            };
            let message = (reports[first + j], opponent_reports[first + j]);
            match config.hear_at {
                HearAt::Decision => models[i].take_in(&team[i - first], who(i), message, *cycle),
                HearAt::NextSense => models[i].pending = Some(message),
            }
        }
        // A sight that came after the decision: it replaces what the model believed, and my
        // own kick is added again (`processLastCommand` runs at the next `sense_body`).
        for (i, m) in models[..hand_coded].iter_mut().enumerate() {
            if !m.sees_late(*cycle) {
                continue;
            }
            let truth = (&*ball, keepers, takers);
            m.see(p, who(i), truth, *cycle, &mut streams.perception);
            if let Command::Kick { power, dir } = commands[i] {
                let me_pl = who(i).body_in(keepers, takers);
                let b = Ball {
                    pos: m.ball.pos,
                    vel: m.ball.vel,
                    accel: V2::zeros(),
                };
                m.kicked(p, &me_pl, &b, power, dir);
            }
        }
        self.advance()
    }

    /// Advances one cycle with the given commands (keepers in id order, then takers; missing
    /// entries are `None`), bypassing every policy: for tests and tools.
    pub fn step_with(&mut self, commands: &[Command]) -> Option<EpisodeRecord> {
        let total = self.n() * 2 + 1;
        for (i, slot) in self.commands[..total].iter_mut().enumerate() {
            *slot = commands.get(i).copied().unwrap_or_default();
        }
        self.advance()
    }

    fn advance(&mut self) -> Option<EpisodeRecord> {
        let n = self.n();
        let nk = n + 1;
        self.last_end = 0;
        let World {
            params: p,
            ball,
            keepers,
            takers,
            streams,
            commands,
            counted,
            ..
        } = self;
        let players = keepers[..nk].iter_mut().chain(takers[..n].iter_mut());
        for ((pl, &cmd), counted) in players.zip(commands.iter()).zip(counted.iter_mut()) {
            *counted = pl.freeze == 0 && commands::apply(cmd, pl, ball, p, &mut streams.physics);
        }
        physics::move_ball(ball, p, &mut streams.physics);
        for pl in keepers[..nk].iter_mut().chain(takers[..n].iter_mut()) {
            physics::move_player(pl, p, &mut streams.physics);
        }
        self.collide();

        let elapsed = self.cycle + 1 - self.episode_start;
        let end = self.referee.check(
            &self.params,
            self.config.field,
            &self.ball,
            &self.keepers[..nk],
            &self.takers[..n],
            elapsed,
            self.config.episode_timeout,
        );
        for pl in self.keepers[..nk]
            .iter_mut()
            .chain(self.takers[..n].iter_mut())
        {
            pl.freeze = pl.freeze.saturating_sub(1);
        }
        self.cycle += 1;
        let reason = end?;
        let record = EpisodeRecord {
            episode: self.episode,
            start_cycle: self.episode_start,
            end_cycle: self.cycle,
            duration_cycles: self.cycle - self.episode_start,
            reason,
        };
        self.episode += 1;
        self.episode_start = self.cycle;
        self.reset();
        self.last_end = reason.code();
        Some(record)
    }

    fn collide(&mut self) {
        let n = self.n();
        let nk = n + 1;
        let count = 1 + nk + n;
        let mut pos = [V2::zeros(); MAX_BODIES];
        let mut vel = [V2::zeros(); MAX_BODIES];
        let mut radius = [self.params.player_size; MAX_BODIES];
        radius[0] = self.params.ball_size;
        pos[0] = self.ball.pos;
        vel[0] = self.ball.vel;
        for (i, pl) in self.keepers[..nk]
            .iter()
            .chain(&self.takers[..n])
            .enumerate()
        {
            pos[i + 1] = pl.pos;
            vel[i + 1] = pl.vel;
        }
        let hit = physics::resolve_collisions(
            &mut pos[..count],
            &mut vel[..count],
            &radius[..count],
            &mut self.scratch.0,
            &mut self.streams.tie_breaks,
        );
        if !hit {
            return;
        }
        self.ball.pos = pos[0];
        self.ball.vel = vel[0];
        for (i, pl) in self.keepers[..nk]
            .iter_mut()
            .chain(self.takers[..n].iter_mut())
            .enumerate()
        {
            pl.pos = pos[i + 1];
            pl.vel = vel[i + 1];
        }
    }

    fn reset(&mut self) {
        let n = self.n();
        referee::reset_positions(
            self.config.field,
            &mut self.ball,
            &mut self.keepers[..n + 1],
            &mut self.takers[..n],
            &mut self.streams.resets,
        );
        self.referee = Referee::default();
        self.memory = [KeeperMemory::default(); MAX_KEEPERS];
        self.taker_memory = [InterceptMemory::default(); MAX_TAKERS];
        self.macros = [Macro::TackleBall; MAX_TAKERS];
        self.wiped = true;
    }
}

/// What the players' decision code needs besides the picture they decide on.
struct Deciders<'a> {
    config: &'a WorldConfig,
    p: &'a Params,
    /// Updated by the caller for the picture before each decision.
    pred: &'a mut Predictions,
    memory: &'a mut [KeeperMemory; MAX_KEEPERS],
    taker_memory: &'a mut [InterceptMemory; MAX_TAKERS],
    cycle: u64,
}

/// The ball, the keepers and the takers as a decision sees them.
type Picture<'a> = (&'a Ball, &'a [Player], &'a [Player]);

impl Deciders<'_> {
    /// Hand-coded player `me` deciding on `(ball, keepers, takers)`; `sure` is whether it
    /// knows every player well enough (see [`KeeperView::sure`]), `known` which of its own
    /// team its questions count (the opponents in the picture are already only those).
    fn hand_coded(
        &mut self,
        me: Me,
        (ball, keepers, takers): Picture<'_>,
        sure: bool,
        known: perception::Confident,
    ) -> (Command, perception::Look) {
        match me {
            Me::Keeper(i) => {
                let kv = KeeperView {
                    p: self.p,
                    ball,
                    keepers,
                    takers,
                    pred: self.pred,
                    field: self.config.field,
                    hold_distance: self.config.hold_distance,
                    intercept: self.config.intercept,
                    follow_through: self.config.follow_through,
                    cycle: self.cycle,
                    sure,
                    known: known.keepers,
                };
                keepers::decide(&kv, i, &mut self.memory[i])
            }
            Me::Taker(t) => {
                let tv = taker_view(
                    self.config,
                    self.p,
                    self.pred,
                    self.cycle,
                    (ball, keepers, takers),
                    known.takers,
                );
                takers::keepaway(&tv, t, &mut self.taker_memory[t])
            }
        }
    }

    /// The learning takers' macro actions on the (exact) picture, into `out`.
    fn learning(&mut self, macros: &[Macro], picture: Picture<'_>, out: &mut [Command]) {
        let all = perception::Confident::ALL.takers;
        let tv = taker_view(self.config, self.p, self.pred, self.cycle, picture, all);
        let tackle = self.config.tackle_ball_uses_tackle;
        for (t, slot) in out.iter_mut().enumerate() {
            *slot = takers::learning(&tv, t, macros[t], tackle, &mut self.taker_memory[t]);
        }
    }
}

fn taker_view<'b>(
    config: &WorldConfig,
    p: &'b Params,
    pred: &'b Predictions,
    cycle: u64,
    (ball, keepers, takers): Picture<'b>,
    known: [bool; MAX_TAKERS],
) -> TakerView<'b> {
    TakerView {
        p,
        ball,
        keepers,
        takers,
        pred,
        intercept: config.intercept,
        cycle,
        known,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn phases(see_phases: SeePhases, seed: u64) -> Vec<u8> {
        let config = WorldConfig {
            takers: 3,
            taker_control: TakerControl::Keepaway,
            see_phases,
            ..WorldConfig::default()
        };
        let world = World::new(&config, seed).unwrap();
        world.models[..7].iter().map(|m| m.phase).collect()
    }

    /// `[world] see_phases = "teams"`: the four keepers share one phase and the three takers
    /// one, each of the three a `think` can start, never the late one; `players` draws each
    /// player's own of four.
    #[test]
    fn teams_share_a_see_phase_and_never_the_late_one() {
        let mut seen = [[false; 4]; 2];
        for seed in 0..60 {
            let ph = phases(SeePhases::Teams, seed);
            assert!(ph[..4].iter().all(|&x| x == ph[0]), "{ph:?}");
            assert!(ph[4..].iter().all(|&x| x == ph[4]), "{ph:?}");
            seen[0][usize::from(ph[0])] = true;
            seen[1][usize::from(ph[4])] = true;
        }
        assert_eq!(seen, [[false, true, true, true]; 2]);
        let players: Vec<u8> = (0..20)
            .flat_map(|s| phases(SeePhases::Players, s))
            .collect();
        assert!(players.contains(&0));
        assert!(players.windows(2).any(|w| w[0] != w[1]));
    }

    /// `[world] see_phases = "reference"`: each team one phase, the takers' the one a `think`
    /// after the keepers' gives, so every taker sees a cycle after the keepers do; the keepers'
    /// phase is the one `teams` draws for the same seed.
    #[test]
    fn reference_phases_put_the_takers_a_think_behind_the_keepers() {
        let mut seen = [false; 4];
        for seed in 0..30 {
            let ph = phases(SeePhases::Reference, seed);
            assert!(ph[..4].iter().all(|&x| x == ph[0]), "{ph:?}");
            assert!(ph[4..].iter().all(|&x| x == ph[4]), "{ph:?}");
            assert_eq!(ph[0], phases(SeePhases::Teams, seed)[0]);
            let (keeper, taker) = (WorldModel::new(ph[0]), WorldModel::new(ph[4]));
            for c in 0..6 {
                assert_eq!(taker.sees(c + 1), keeper.sees(c), "{ph:?} cycle {c}");
            }
            seen[usize::from(ph[0])] = true;
        }
        assert_eq!(seen, [false, true, true, true]);
    }

    /// A world decoded from its checkpoint encoding steps on exactly as the original, at
    /// any cycle: after a kick too, whose execution the next `sense_body` reads (the
    /// checkpoint once dropped the last step's commands), and on the simulator before
    /// 2026-12-24's connection and body rules as well.
    #[test]
    fn a_world_decoded_from_its_encoding_steps_on_as_the_original() {
        let cfg = bincode::config::standard();
        for (see_phases, own_body) in [
            (SeePhases::default(), OwnBody::default()),
            (SeePhases::Players, OwnBody::Exact),
        ] {
            let config = WorldConfig {
                takers: 2,
                taker_control: TakerControl::Keepaway,
                see_phases,
                own_body,
                ..WorldConfig::default()
            };
            let mut world = World::new(&config, 3).unwrap();
            let mut after_kick = 0;
            for c in 0..3000 {
                world.step();
                if c % 37 != 0 {
                    continue;
                }
                after_kick += usize::from(
                    world
                        .commands
                        .iter()
                        .any(|m| matches!(m, Command::Kick { .. })),
                );
                let bytes = bincode::serde::encode_to_vec(&world, cfg).unwrap();
                let (mut decoded, _): (World, usize) =
                    bincode::serde::decode_from_slice(&bytes, cfg).unwrap();
                let mut original = world.clone();
                for i in 0..20 {
                    original.step();
                    decoded.step();
                    assert!(
                        original.models == decoded.models
                            && original.ball().pos == decoded.ball().pos,
                        "{see_phases:?}/{own_body:?}: decoded at cycle {c} differs {i} steps on"
                    );
                }
            }
            assert!(after_kick > 10, "checked after {after_kick} kicks");
        }
    }
}
