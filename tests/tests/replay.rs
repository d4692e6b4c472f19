//! Recording and replay (issue 13): `aarl run --record` writes the same files over shared
//! memory and in-process, a recorded episode re-simulated from the run's seed with the recorded
//! actions passes through exactly the recorded positions, `aarl explain --from` explains a
//! recorded decision as `aarl explain` does the same state, and the page `aarl replay` writes
//! loads in a real headless browser, draws the recorded first cycle and shows the first
//! decision's grounded extension.

use aarl_protocol::{ActionMsg, Header};

use aarl_server::World;
use aarl_server::run::replay::{self, ReplayEpisode};
use aarl_server::run::run_file::ServerRunFile;
use aarl_tests::{run_aarl, run_ok};
use std::path::{Path, PathBuf};
use std::time::Duration;

const LIMIT: Duration = Duration::from_secs(300);

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

fn record(out: &Path, transport: &str, extra: &[&str]) {
    let mut flags = vec![
        "--takers",
        "2",
        "--hours",
        "0.1",
        "--seed",
        "5",
        "--transport",
        transport,
        "--quiet",
        "--record",
    ];
    flags.extend_from_slice(extra);
    run_ok(out, &flags);
}

fn episodes_of(run: &Path) -> Vec<ReplayEpisode> {
    replay::recorded(run)
        .into_iter()
        .map(|k| replay::read(&replay::file(run, k)).unwrap())
        .collect()
}

#[test]
fn recordings_are_the_same_over_every_transport_and_re_simulate_exactly() {
    let dir = tempfile::tempdir().unwrap();
    let (shm, local) = (dir.path().join("shm"), dir.path().join("local"));
    record(&shm, "shm", &["all"]);
    record(&local, "in-process", &["all"]);
    let ks = replay::recorded(&shm);
    assert!(ks.len() > 5, "{} episodes recorded", ks.len());
    assert_eq!(ks, replay::recorded(&local));
    for &k in &ks {
        assert!(
            std::fs::read(replay::file(&shm, k)).unwrap()
                == std::fs::read(replay::file(&local, k)).unwrap(),
            "episode {k} recorded differently over shm and in-process"
        );
    }
    let csv = aarl_server::run::episodes::read_episodes(&shm.join("episodes.csv")).unwrap();
    assert_eq!(ks.len(), csv.len(), "every finished episode is recorded");

    // Re-simulate from the run's own config and seed, applying the recorded actions.
    let file = ServerRunFile::load(&shm.join("config.toml")).unwrap();
    let mut world = World::new(&file.world_config(0), file.seed).unwrap();
    let episodes = episodes_of(&shm);
    let mut compared = 0;
    for ep in &episodes {
        assert_eq!(ep.start_cycle, world.cycle(), "episode {}", ep.episode);
        assert_eq!((ep.start_cycle, ep.end_cycle), {
            let r = &csv[ep.episode as usize];
            (r.start_cycle, r.end_cycle)
        });
        let mut d = 0;
        for i in 0..ep.cycles() {
            let f = ep.frame(i);
            let b = world.ball().pos;
            assert_eq!(
                [f[0], f[1]],
                [b.x as f32, b.y as f32],
                "ball at cycle {}",
                world.cycle()
            );
            for (j, p) in world.keepers().iter().chain(world.takers()).enumerate() {
                let at = 2 + 3 * j;
                assert_eq!(
                    [f[at], f[at + 1], f[at + 2]],
                    [p.pos.x as f32, p.pos.y as f32, p.body.to_degrees() as f32],
                    "player {j} at cycle {}",
                    world.cycle()
                );
            }
            compared += 1;
            if ep.decision_cycles.get(d) == Some(&world.cycle()) {
                for t in 0..ep.n() {
                    let [action, keeper] = ep.actions[d * ep.n() + t];
                    let msg = ActionMsg {
                        header: Header::default(),
                        action,
                        keeper,
                        ..ActionMsg::default()
                    };
                    world.set_taker_action(t, &msg).unwrap();
                }
                d += 1;
            }
            let ended = world.step();
            assert_eq!(
                ended.is_some(),
                i + 1 == ep.cycles(),
                "episode {} ends",
                ep.episode
            );
        }
        assert_eq!(d, ep.decision_cycles.len());
    }
    assert!(compared > 1000, "{compared} cycles compared");
}

#[test]
fn a_selection_records_only_its_episodes() {
    let dir = tempfile::tempdir().unwrap();
    let (last, every, range) = (
        dir.path().join("last"),
        dir.path().join("every"),
        dir.path().join("range"),
    );
    record(&last, "in-process", &["last:3"]);
    record(&every, "in-process", &["every:4"]);
    record(&range, "in-process", &["2-4"]);
    let total = aarl_server::run::episodes::read_episodes(&last.join("episodes.csv"))
        .unwrap()
        .len() as u64;
    assert_eq!(
        replay::recorded(&last),
        (total - 3..total).collect::<Vec<_>>()
    );
    assert_eq!(
        replay::recorded(&every),
        (0..total).step_by(4).collect::<Vec<_>>()
    );
    assert_eq!(replay::recorded(&range), [2, 3, 4]);
    let bad = run_aarl(
        &[
            "run",
            "--record",
            "last:0",
            "--out",
            dir.path().join("bad").to_str().unwrap(),
        ],
        LIMIT,
    );
    assert_eq!(bad.status.code(), Some(2), "{}", text(&bad.stderr));
}

/// `aarl explain --from` of a recorded decision, and `aarl explain` of the same state written
/// as a scenario file, print the same.
fn explain_both(run: &Path, ep: &ReplayEpisode, d: usize) -> String {
    let view = ep.view(d, 0);
    let n = ep.n();
    let scenario = serde_json::json!({
        "ball": view[0],
        "keepers": view[1..n + 2],
        "takers": view[n + 2..],
    });
    let path = run.join(format!("scenario-{d}.json"));
    std::fs::write(&path, scenario.to_string()).unwrap();
    let direct = run_aarl(&["explain", path.to_str().unwrap()], LIMIT);
    assert!(direct.status.success(), "{}", text(&direct.stderr));
    let (k, c) = (ep.episode.to_string(), ep.decision_cycles[d].to_string());
    let from = run_aarl(
        &[
            "explain",
            "--from",
            run.to_str().unwrap(),
            "--episode",
            &k,
            "--cycle",
            &c,
        ],
        LIMIT,
    );
    assert!(from.status.success(), "{}", text(&from.stderr));
    assert_eq!(text(&from.stdout), text(&direct.stdout));
    text(&from.stdout)
}

fn chromium() -> Option<PathBuf> {
    if let Some(p) = std::env::var_os("AARL_CHROMIUM") {
        return Some(PathBuf::from(p));
    }
    [
        "/usr/bin/chromium",
        "/usr/bin/chromium-browser",
        "/usr/bin/google-chrome",
    ]
    .iter()
    .map(PathBuf::from)
    .find(|p| p.is_file())
}

/// Runs headless chromium with `extra` (bounded); returns what it printed on stdout (a file,
/// not a pipe: `--dump-dom` prints more than a pipe holds) and on stderr.
fn browser(exe: &Path, profile: &Path, extra: &[String]) -> (String, String) {
    let (out, err) = (profile.with_extension("out"), profile.with_extension("err"));
    let mut child = std::process::Command::new(exe)
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--disable-quic",
            "--no-first-run",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            "--virtual-time-budget=4000",
        ])
        .arg(format!("--user-data-dir={}", profile.display()))
        .args(extra)
        .stdout(std::fs::File::create(&out).unwrap())
        .stderr(std::fs::File::create(&err).unwrap())
        .spawn()
        .expect("start chromium");
    aarl_tests::wait_bounded(&mut child, Duration::from_secs(120));
    (
        std::fs::read_to_string(out).unwrap_or_default(),
        std::fs::read_to_string(err).unwrap_or_default(),
    )
}

#[test]
fn the_replay_page_loads_in_a_browser_and_shows_what_was_recorded() {
    let dir = tempfile::tempdir().unwrap();
    let run = dir.path().join("run");
    record(&run, "in-process", &["all"]);
    let episodes = episodes_of(&run);
    let ep = &episodes[0];
    let first = explain_both(&run, ep, 0);
    // A decision with a non-empty grounded extension, for the screenshot.
    let shown = (0..ep.decision_cycles.len())
        .find(|&d| !explain_both(&run, ep, d).contains("\"grounded\": []"))
        .unwrap_or(0);

    let page = dir.path().join("page.html");
    let out = run_aarl(
        &[
            "replay",
            run.to_str().unwrap(),
            "--episode",
            &ep.episode.to_string(),
            "--out",
            page.to_str().unwrap(),
        ],
        LIMIT,
    );
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert!(
        !text(&out.stderr).contains("differs"),
        "the recomputed argumentation is what the takers computed: {}",
        text(&out.stderr)
    );
    assert_eq!(text(&out.stdout).trim(), page.to_str().unwrap());
    let html = std::fs::read_to_string(&page).unwrap();
    assert!(
        !html.contains("/*AARL_REPLAY_DATA*/"),
        "the data is in the page"
    );
    assert!(
        !html.contains("http://") || !html.contains("src=\"http"),
        "nothing is fetched"
    );
    let missing = run_aarl(
        &["replay", run.to_str().unwrap(), "--episode", "99999"],
        LIMIT,
    );
    assert_eq!(missing.status.code(), Some(2));
    assert!(text(&missing.stderr).contains("was not recorded"));
    let default = run_aarl(&["replay", run.to_str().unwrap()], LIMIT);
    assert!(default.status.success(), "{}", text(&default.stderr));
    assert!(run.join("replay/index.html").is_file());

    let Some(exe) = chromium() else {
        assert!(
            std::env::var_os("AARL_REQUIRE_BROWSER").is_none(),
            "AARL_REQUIRE_BROWSER is set but no chromium was found"
        );
        eprintln!("no chromium: the page was not checked in a browser (CI installs it)");
        return;
    };
    let url = format!("file://{}#selftest", page.display());
    let (dom_text, _) = browser(
        &exe,
        &dir.path().join("profile"),
        &["--dump-dom".into(), url],
    );
    let start = dom_text
        .find("<pre id=\"selftest\">")
        .expect("the self-test ran")
        + 19;
    let end = start + dom_text[start..].find("</pre>").unwrap();
    let json = dom_text[start..end]
        .replace("&quot;", "\"")
        .replace("&lt;", "<")
        .replace("&gt;", ">")
        .replace("&amp;", "&");
    let report: serde_json::Value = serde_json::from_str(&json).unwrap();
    assert_eq!(report["errors"], serde_json::json!([]), "script errors");
    let n = ep.n();
    let f0 = ep.frame(0);
    let point = |v: &serde_json::Value| [v[0].as_f64().unwrap(), v[1].as_f64().unwrap()];
    let keepers = report["keepers"].as_array().unwrap();
    let takers = report["takers"].as_array().unwrap();
    assert_eq!((keepers.len(), takers.len()), (n + 1, n));
    let close = |drawn: [f64; 2], at: usize| {
        (drawn[0] - f64::from(f0[at])).abs() < 1e-4
            && (drawn[1] - f64::from(f0[at + 1])).abs() < 1e-4
    };
    assert!(
        close(point(&report["ball"]), 0),
        "ball {:?}",
        report["ball"]
    );
    for (j, p) in keepers.iter().chain(takers).enumerate() {
        assert!(close(point(p), 2 + 3 * j), "player {j} drawn at {p}");
    }
    // The grounded extension the page shows at the first decision is the one explain gives.
    let explained: serde_json::Value = serde_json::from_str(&first).unwrap();
    let mut grounded: Vec<String> = explained["grounded"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_str().unwrap().to_string())
        .collect();
    grounded.sort();
    assert_eq!(report["decision_cycle"], ep.decision_cycles[0]);
    assert_eq!(report["grounded"], serde_json::json!(grounded));

    // A screenshot at a decision, kept as a CI artefact under target/.
    let target = aarl_tests::bin_dir().parent().unwrap().to_path_buf();
    let shot = target.join("replay-screenshot.png");
    let frame = ep.decision_cycles[shown] - ep.start_cycle;
    let url = format!("file://{}#frame={frame}", page.display());
    let (_, taken) = browser(
        &exe,
        &dir.path().join("profile2"),
        &[
            format!("--screenshot={}", shot.display()),
            "--window-size=1300,820".into(),
            url,
        ],
    );
    assert!(
        std::fs::metadata(&shot).map(|m| m.len()).unwrap_or(0) > 10_000,
        "no screenshot: {taken}"
    );
}

/// With quantised observations every taker sees its own view; the page recomputes each
/// decision from the recorded views and checks it against the digests the takers reported.
#[test]
fn replays_of_differing_views_recompute_what_the_takers_computed() {
    let dir = tempfile::tempdir().unwrap();
    for exchange in ["arguments", "local"] {
        let run = dir.path().join(exchange);
        run_ok(
            &run,
            &[
                "--takers",
                "3",
                "--hours",
                "0.1",
                "--seed",
                "6",
                "--transport",
                "in-process",
                "--observation",
                "quantized",
                "--exchange",
                exchange,
                "--quiet",
                "--record",
                "last:2",
            ],
        );
        let ep = &episodes_of(&run)[0];
        assert_eq!(ep.views_per_decision, 3, "one view per taker");
        let out = run_aarl(&["replay", run.to_str().unwrap()], LIMIT);
        assert!(out.status.success(), "{}", text(&out.stderr));
        assert!(
            !text(&out.stderr).contains("differs"),
            "{exchange}: {}",
            text(&out.stderr)
        );
        let (k, c) = (ep.episode.to_string(), ep.decision_cycles[1].to_string());
        for taker in ["1", "3"] {
            let from = run_aarl(
                &[
                    "explain",
                    "--from",
                    run.to_str().unwrap(),
                    "--episode",
                    &k,
                    "--cycle",
                    &c,
                    "--taker",
                    taker,
                ],
                LIMIT,
            );
            assert!(from.status.success(), "{}", text(&from.stderr));
        }
    }
}
