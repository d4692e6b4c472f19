//! Whole-world behaviour: the termination check of spec §7.12, determinism (§7.11),
//! observations, macro actions, and invariants under arbitrary commands.

use aarl_protocol::{ActionMsg, DECISION_PERIOD, EndReason, Header, Observation, TakerAction};
use aarl_server::run::standalone::{self, StandaloneOptions};
use aarl_server::sim::commands::Command;
use aarl_server::sim::geom::{V2, v2};
use aarl_server::{
    ActionError, ConfigError, ObservationMode, Profile, TakerControl, World, WorldConfig,
};
use proptest::prelude::*;

fn keepaway(takers: usize) -> WorldConfig {
    WorldConfig {
        takers,
        taker_control: TakerControl::Keepaway,
        ..WorldConfig::default()
    }
}

/// Spec §7.12: a taker parked within kickable distance of a stationary ball (no keeper near)
/// ends the episode as `taken` on the 5th cycle of contact.
#[test]
fn a_taker_parked_on_a_stationary_ball_takes_it_on_cycle_5() {
    let config = WorldConfig {
        takers: 1,
        noiseless: true,
        ..WorldConfig::default()
    };
    let mut world = World::new(&config, 0).unwrap();
    world.set_positions(
        v2(0.0, 0.0),
        &[v2(10.0, 10.0), v2(-10.0, 10.0)],
        &[v2(0.6, 0.0)],
    );
    let start = world.cycle();
    for contact in 1..=4 {
        assert_eq!(world.step_with(&[]), None, "cycle {contact} of contact");
    }
    let record = world
        .step_with(&[])
        .expect("the 5th cycle of contact ends the episode");
    assert_eq!(record.reason, EndReason::Taken);
    assert_eq!(
        (record.start_cycle, record.end_cycle, record.duration_cycles),
        (start, start + 5, 5)
    );
    assert_eq!(world.episode(), 1);
    assert_eq!(world.episode_cycle(), 0);
    assert_eq!(world.just_ended(), Some(EndReason::Taken));
}

fn run(
    config: &WorldConfig,
    seed: u64,
    cycles: usize,
) -> (Vec<String>, Vec<aarl_server::EpisodeRecord>) {
    let mut world = World::new(config, seed).unwrap();
    let mut states = Vec::new();
    let mut episodes = Vec::new();
    for c in 0..cycles {
        episodes.extend(world.step());
        if c % 250 == 0 {
            states.push(serde_json::to_string(&world).unwrap());
        }
    }
    states.push(serde_json::to_string(&world).unwrap());
    (states, episodes)
}

#[test]
fn the_same_seed_gives_the_same_trajectory_and_another_seed_does_not() {
    let config = keepaway(3);
    let (a, ea) = run(&config, 11, 6000);
    let (b, eb) = run(&config, 11, 6000);
    let (c, _) = run(&config, 12, 6000);
    assert_eq!(a, b);
    assert_eq!(ea, eb);
    assert!(!ea.is_empty(), "6000 cycles hold at least one episode");
    assert_ne!(a, c);
}

#[test]
fn a_world_restored_from_its_serialisation_continues_identically() {
    let mut world = World::new(&keepaway(2), 5).unwrap();
    for _ in 0..777 {
        world.step();
    }
    // bincode: exact f64 round trip (serde_json's default float parsing may be 1 ulp off).
    let cfg = bincode::config::standard();
    let bytes = bincode::serde::encode_to_vec(&world, cfg).unwrap();
    let (mut copy, _): (World, usize) = bincode::serde::decode_from_slice(&bytes, cfg).unwrap();
    for _ in 0..2000 {
        assert_eq!(world.step(), copy.step());
    }
    assert_eq!(world, copy);
}

fn standalone_csv(seed: u64, dir: &std::path::Path) -> Vec<u8> {
    let opts = StandaloneOptions {
        takers: 3,
        hours: 0.25,
        seed,
        out: dir.to_path_buf(),
        field: 40.0,
        noiseless: false,
        profile: Profile::V15Takeaway,
        hold_distance: 10.0,
        intercept: aarl_server::sim::config::InterceptModel::Framework,
        perception: aarl_server::sim::config::Perception::Framework,
        follow_through: aarl_server::sim::config::FollowThrough::Rank,
        sense_collision: true,
        see_phases: aarl_server::sim::config::SeePhases::Players,
        own_body: aarl_server::sim::config::OwnBody::Exact,
        player_queries: aarl_server::sim::config::PlayerQueries::EveryBelief,
        seen_velocity: aarl_server::sim::config::SeenVelocity::ChangeInfo,
        own_kick: aarl_server::sim::config::OwnKick::Performed,
        unseen_ball_stop: true,
        unseen_players: aarl_server::sim::config::UnseenPlayers::Guessed,
        say_encoding: aarl_server::sim::config::SayEncoding::Exact,
        say_opponent: false,
        hear_at: aarl_server::sim::config::HearAt::Decision,
        trace: Some(dir.join("trace.csv")),
        episode_timeout: None,
        record: None,
    };
    let summary = standalone::run(&opts).unwrap();
    assert_eq!(summary.cycles, 9000);
    // The trace: the reference trace's columns, one row per cycle.
    let trace = std::fs::read_to_string(dir.join("trace.csv")).unwrap();
    let header = trace.lines().next().unwrap();
    assert!(header.starts_with("cycle,ball_x,ball_y,ball_vx,ball_vy,k1_x,k1_y,k1_vx,k1_vy,k1_body,k1_kicks,k1_dashes,k1_turns,k1_tackles,"));
    assert!(
        header.ends_with(",t3_x,t3_y,t3_vx,t3_vy,t3_body,t3_kicks,t3_dashes,t3_turns,t3_tackles")
    );
    assert_eq!(header.split(',').count(), 5 + 7 * 9);
    assert_eq!(trace.lines().count(), 1 + 9000);
    // .kwy beside the csv, with the same episodes.
    let kwy = aarl_server::run::episodes::read_kwy(&dir.join("episodes.kwy")).unwrap();
    let csv = aarl_server::run::episodes::read_episodes(&dir.join("episodes.csv")).unwrap();
    assert_eq!(kwy, csv);
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    for field in [
        "takers",
        "strategy",
        "transport",
        "seed",
        "simulated_hours",
        "cycles",
        "episodes",
    ] {
        assert!(json.get(field).is_some(), "summary.json lacks {field}");
    }
    assert_eq!(json["strategy"], "keepaway");
    std::fs::read(dir.join("episodes.csv")).unwrap()
}

#[test]
fn standalone_runs_with_the_same_seed_write_identical_episode_logs() {
    let (d1, d2, d3) = (
        tempfile::tempdir().unwrap(),
        tempfile::tempdir().unwrap(),
        tempfile::tempdir().unwrap(),
    );
    let a = standalone_csv(3, d1.path());
    let b = standalone_csv(3, d2.path());
    let c = standalone_csv(4, d3.path());
    assert!(a.starts_with(b"episode,start_cycle,end_cycle,duration_cycles,end_reason\n"));
    assert!(
        a.iter().filter(|&&b| b == b'\n').count() > 2,
        "several episodes in 0.25 h"
    );
    assert_eq!(a, b);
    assert_ne!(a, c);
}

#[test]
fn observations_carry_the_episode_clock_and_how_the_last_episode_ended() {
    let config = WorldConfig {
        takers: 2,
        run_id: 0xabc,
        ..WorldConfig::default()
    };
    let mut world = World::new(&config, 1).unwrap();
    let mut obs = Observation::default();
    world.observe(1, &mut obs);
    assert_eq!(
        (
            obs.header.run_id,
            obs.header.cycle,
            obs.observer,
            obs.takers
        ),
        (0xabc, 0, 1, 2)
    );
    assert!(obs.check(0xabc, 2).is_ok());
    assert_eq!((obs.decision_due, obs.end, obs.episode_cycle), (1, 0, 0));
    assert_eq!(obs.keepers().len(), 3);
    assert_eq!(
        obs.keepers()[0].pos,
        [world.keepers()[0].pos.x, world.keepers()[0].pos.y]
    );
    for c in 1..=2 * DECISION_PERIOD {
        world.step();
        world.observe(0, &mut obs);
        if world.episode() > 0 {
            break;
        }
        assert_eq!(obs.decision_due == 1, c % DECISION_PERIOD == 0, "cycle {c}");
        assert_eq!(obs.episode_cycle, c);
    }
    // End an episode by parking a taker on the ball, then look at the first new cycle.
    world.set_positions(
        v2(0.0, 0.0),
        &[v2(10.0, 10.0), v2(-10.0, 10.0), v2(10.0, -10.0)],
        &[v2(0.6, 0.0), v2(-15.0, 0.0)],
    );
    let ended = (0..20)
        .find_map(|_| world.step_with(&[]))
        .expect("taken within 5 cycles");
    world.observe(0, &mut obs);
    assert_eq!(obs.end, ended.reason.code());
    assert_eq!(
        (obs.episode_cycle, obs.decision_due, obs.header.episode),
        (0, 1, ended.episode + 1)
    );
    world.step();
    world.observe(0, &mut obs);
    assert_eq!(obs.end, 0);
}

#[test]
fn quantised_observations_depend_on_the_observer_and_nothing_else() {
    let config = WorldConfig {
        takers: 3,
        observation: ObservationMode::Quantized,
        ..WorldConfig::default()
    };
    let mut world = World::new(&config, 2).unwrap();
    for _ in 0..37 {
        world.step();
    }
    let (mut a, mut b, mut a2) = (
        Observation::default(),
        Observation::default(),
        Observation::default(),
    );
    world.observe(0, &mut a);
    world.observe(1, &mut b);
    world.observe(0, &mut a2);
    assert_eq!(a.keepers, a2.keepers);
    assert_ne!(
        a.keepers, b.keepers,
        "two takers see the keepers slightly differently"
    );
    let exact = world.keepers()[2].pos;
    let seen = V2::new(a.keepers[2].pos[0], a.keepers[2].pos[1]);
    let d = (exact - world.takers()[0].pos).norm();
    assert!(
        (seen - exact).norm() <= 0.06 * d + 0.1,
        "quantisation stays within about 5 %"
    );
    assert_eq!(
        a.takers_state[0].pos,
        [world.takers()[0].pos.x, world.takers()[0].pos.y],
        "the observer is exact"
    );
}

/// An action message as a taker sends it: MarkKeeper names the keeper it saw as `K_p`.
fn order(action: TakerAction, keeper: Option<usize>) -> ActionMsg {
    ActionMsg::new(Header::default(), action, keeper, 0)
}

#[test]
fn mark_keeper_marks_the_keeper_the_taker_named_and_keeps_it() {
    let mut world = World::new(
        &WorldConfig {
            takers: 2,
            ..WorldConfig::default()
        },
        0,
    )
    .unwrap();
    world.set_positions(
        v2(0.0, 0.0),
        &[v2(9.0, 0.0), v2(3.0, 0.0), v2(6.0, 0.0)],
        &[v2(-5.0, 0.0), v2(-6.0, 0.0)],
    );
    // The takers saw K_2 = keeper 2 and K_3 = keeper 0.
    world
        .set_taker_action(0, &order(TakerAction::MarkKeeper(2), Some(2)))
        .unwrap();
    world
        .set_taker_action(1, &order(TakerAction::MarkKeeper(3), Some(0)))
        .unwrap();
    use aarl_server::sim::takers::Macro;
    assert_eq!(world.taker_macro(0), Some(Macro::MarkKeeper(2)));
    assert_eq!(world.taker_macro(1), Some(Macro::MarkKeeper(0)));
    world.set_positions(
        v2(9.0, 0.5),
        &[v2(9.0, 0.0), v2(3.0, 0.0), v2(6.0, 0.0)],
        &[v2(-5.0, 0.0), v2(-6.0, 0.0)],
    );
    assert_eq!(
        world.taker_macro(0),
        Some(Macro::MarkKeeper(2)),
        "kept until the next decision"
    );
    assert_eq!(
        world.set_taker_action(0, &order(TakerAction::MarkKeeper(1), Some(1))),
        Err(ActionError::Code(aarl_protocol::ActionCodeError {
            code: 1,
            takers: 2
        }))
    );
    assert_eq!(
        world.set_taker_action(0, &order(TakerAction::MarkKeeper(2), Some(3))),
        Err(ActionError::Keeper {
            keeper: 3,
            takers: 2
        })
    );
    assert_eq!(
        world.set_taker_action(0, &order(TakerAction::MarkKeeper(2), None)),
        Err(ActionError::Keeper {
            keeper: aarl_protocol::NO_KEEPER,
            takers: 2
        })
    );
    assert_eq!(
        world.set_taker_action(2, &order(TakerAction::TackleBall, None)),
        Err(ActionError::Taker {
            taker: 2,
            takers: 2
        })
    );
}

#[test]
fn bad_configurations_are_refused_with_the_field_named() {
    let bad = |c: WorldConfig| World::new(&c, 0).unwrap_err();
    assert_eq!(
        bad(WorldConfig {
            takers: 0,
            ..WorldConfig::default()
        }),
        ConfigError::Takers(0)
    );
    assert_eq!(
        bad(WorldConfig {
            takers: 9,
            ..WorldConfig::default()
        }),
        ConfigError::Takers(9)
    );
    assert_eq!(
        bad(WorldConfig {
            field: f64::NAN,
            ..WorldConfig::default()
        })
        .to_string()
        .split(':')
        .next(),
        Some("field = NaN m")
    );
    assert_eq!(
        bad(WorldConfig {
            hold_distance: -1.0,
            ..WorldConfig::default()
        }),
        ConfigError::HoldDistance(-1.0)
    );
    assert_eq!(
        bad(WorldConfig {
            episode_timeout: Some(0),
            ..WorldConfig::default()
        }),
        ConfigError::Timeout
    );
    let toml_like: Result<WorldConfig, _> =
        serde_json::from_str(r#"{"takers": 3, "colour": "red"}"#);
    assert!(toml_like.is_err(), "unknown fields are rejected");
}

#[test]
fn every_takeaway_size_runs_and_ends_episodes() {
    for n in 1..=aarl_protocol::MAX_TAKERS {
        for control in [TakerControl::Keepaway, TakerControl::Learning] {
            let config = WorldConfig {
                takers: n,
                taker_control: control,
                episode_timeout: Some(600),
                ..WorldConfig::default()
            };
            let mut world = World::new(&config, n as u64).unwrap();
            let mut obs = Observation::default();
            let ended = (0..3000)
                .filter_map(|_| {
                    if world.decision_due() {
                        for t in 0..n {
                            let a = TakerAction::from_index(
                                (world.cycle() as usize + t) % TakerAction::count(n),
                            );
                            let keeper = a.index(); // any keeper id in 0..=n
                            world.set_taker_action(t, &order(a, Some(keeper))).unwrap();
                        }
                    }
                    world.observe(n - 1, &mut obs);
                    world.step()
                })
                .count();
            assert!(ended >= 5, "{n} takers, {control:?}: {ended} episodes");
        }
    }
}

fn command() -> impl Strategy<Value = Command> {
    prop_oneof![
        Just(Command::None),
        (-150.0..150.0f64).prop_map(|power| Command::Dash { power }),
        (-400.0..400.0f64).prop_map(|moment| Command::Turn { moment }),
        (-150.0..150.0f64, -200.0..200.0f64).prop_map(|(power, dir)| Command::Kick { power, dir }),
        (-200.0..200.0f64).prop_map(|arg| Command::Tackle { arg }),
    ]
}

/// Bodies may overlap by at most this much after collision resolution (metres). The
/// resolution runs 10 averaging passes as rcssserver does; with the bodies starting anywhere
/// in a 10 × 10 m box none is left, while 8 bodies packed into 4 × 4 m can keep a residue
/// after 10 passes (as in rcssserver).
const OVERLAP_TOLERANCE: f64 = 1e-3;

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    #[test]
    fn bodies_stay_finite_within_speed_limits_and_apart(
        seed in any::<u64>(),
        // One body per cell of a 4 × 2 grid over the 10 × 10 m box, so that no two start on
        // top of each other (coincident bodies have no direction to be pushed apart in, in
        // rcssserver too); where they run to from there is up to the commands.
        spots in proptest::collection::vec((0.3..2.2f64, 0.5..4.5f64), 8),
        steps in proptest::collection::vec(proptest::collection::vec(command(), 7), 1..40),
    ) {
        let config = WorldConfig { takers: 3, ..WorldConfig::default() };
        let mut world = World::new(&config, seed).unwrap();
        let p = *world.params();
        let at = |i: usize| {
            v2(-5.0 + 2.5 * (i % 4) as f64 + spots[i].0, -5.0 + 5.0 * (i / 4) as f64 + spots[i].1)
        };
        world.set_positions(at(0), &[at(1), at(2), at(3), at(4)], &[at(5), at(6), at(7)]);
        for cmds in &steps {
            let reset = world.step_with(cmds).is_some();
            let ball = world.ball();
            prop_assert!(ball.pos.iter().all(|c| c.is_finite()));
            prop_assert!(ball.vel.norm() <= p.ball_speed_max * (1.0 + p.ball_rand) * p.ball_decay + 1e-9);
            let players: Vec<_> = world.keepers().iter().chain(world.takers()).copied().collect();
            for pl in &players {
                prop_assert!(pl.pos.iter().all(|c| c.is_finite()) && pl.body.is_finite());
                prop_assert!(pl.vel.norm() <= p.player_speed_max * (1.0 + p.player_rand) * p.player_decay + 1e-9);
            }
            if reset {
                continue; // reset positions are placed, not resolved (as in rcssserver)
            }
            for (i, a) in players.iter().enumerate() {
                prop_assert!((a.pos - ball.pos).norm() >= p.player_size + p.ball_size - OVERLAP_TOLERANCE);
                for b in &players[i + 1..] {
                    prop_assert!((a.pos - b.pos).norm() >= 2.0 * p.player_size - OVERLAP_TOLERANCE);
                }
            }
        }
    }
}
