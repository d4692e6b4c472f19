//! `aarl explain` and `aarl grounded` as a user runs them: output, exit codes, error lines.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn aarl(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_aarl"))
        .args(args)
        .output()
        .expect("aarl runs")
}

fn file(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// The layout of `agent/tests/paper_example.rs` (Fig. 2).
const FIG2: &str =
    r#"{"keepers": [[12, 4], [0, 0], [12, 0]], "takers": [[7, 0.8], [11, 7]], "ball": [0.5, 0]}"#;

#[test]
fn explain_prints_the_contract_json_and_dot() {
    let dir = tempfile::tempdir().unwrap();
    let scenario = file(dir.path(), "fig2.json", FIG2);
    let o = aarl(&["explain", scenario.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert_eq!(v["keeper_order"], serde_json::json!([2, 3, 1]));
    assert_eq!(
        v["applicable"]["T1"],
        serde_json::json!(["TK", "A(2)", "A(3)", "C(2)"])
    );
    assert_eq!(v["attacks"].as_array().unwrap().len(), 12);
    assert_eq!(v["defeats"].as_array().unwrap().len(), 9);
    assert_eq!(v["grounded"], serde_json::json!(["T1:TK", "T2:C(3)"]));
    assert_eq!(
        v["recommended"],
        serde_json::json!({"T1": "TackleBall", "T2": "MarkKeeper(3)"})
    );
    assert_eq!(v["potential"]["T2"]["MarkKeeper(3)"], 2.0);

    let o = aarl(&["explain", scenario.to_str().unwrap(), "--dot"]);
    assert_eq!(o.status.code(), Some(0));
    assert!(stdout(&o).starts_with("digraph") && stdout(&o).contains("\"T1:TK\" -> \"T1:A(2)\";"));

    // The shipped argument set, copied, gives the same answer through --args.
    let set = file(
        dir.path(),
        "set.toml",
        aarl_agent::argumentation::argset::BUILTIN_TOML,
    );
    let o2 = aarl(&[
        "explain",
        scenario.to_str().unwrap(),
        "--args",
        set.to_str().unwrap(),
    ]);
    assert_eq!(o2.status.code(), Some(0));
    assert_eq!(
        serde_json::from_str::<serde_json::Value>(&stdout(&o2)).unwrap(),
        v
    );
}

#[test]
fn explain_bad_input_exits_2_with_file_and_line() {
    let dir = tempfile::tempdir().unwrap();
    let bad = file(
        dir.path(),
        "bad.json",
        "{\"keepers\": [[0, 0], [1, 1]],\n \"takers\": [[2, 2]],\n \"ball\": [0, 0],}",
    );
    let o = aarl(&["explain", bad.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("bad.json:3: "), "{}", stderr(&o));

    let shape = file(
        dir.path(),
        "shape.json",
        r#"{"keepers": [[0, 0]], "takers": [[2, 2]], "ball": [0, 0]}"#,
    );
    let o = aarl(&["explain", shape.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("shape.json:1: 1 keepers for 1 takers"),
        "{}",
        stderr(&o)
    );

    let scenario = file(dir.path(), "fig2.json", FIG2);
    let set = file(
        dir.path(),
        "set.toml",
        &aarl_agent::argumentation::argset::BUILTIN_TOML
            .replace("\"keeper_far\"", "\"keeper_faraway\""),
    );
    let o = aarl(&[
        "explain",
        scenario.to_str().unwrap(),
        "--args",
        set.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    let line = aarl_agent::argumentation::argset::BUILTIN_TOML
        .lines()
        .position(|l| l.contains("premise = \"keeper_far\""))
        .unwrap()
        + 1;
    assert!(
        stderr(&o).contains(&format!(
            "set.toml:{line}: unknown premise \"keeper_faraway\""
        )),
        "{}",
        stderr(&o)
    );

    let o = aarl(&["explain", dir.path().join("missing.json").to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
}

#[test]
fn grounded_on_each_format_and_the_iccma_convention() {
    let dir = tempfile::tempdir().unwrap();
    let af = file(
        dir.path(),
        "chain.af",
        "p af 5\n# a chain and a mutual attack\n1 2\n2 3\n4 5\n5 4\n",
    );
    let f = af.to_str().unwrap();
    let o = aarl(&["grounded", f]);
    assert_eq!((o.status.code(), stdout(&o).as_str()), (Some(0), "w 1 3\n"));
    assert_eq!(
        stdout(&aarl(&["grounded", "-p", "SE-GR", "-f", f])),
        "w 1 3\n"
    );
    assert_eq!(
        stdout(&aarl(&["grounded", "-p", "DC-GR", "-f", f, "-a", "3"])),
        "YES\n"
    );
    assert_eq!(
        stdout(&aarl(&["grounded", "-p", "DC-GR", "-f", f, "-a", "4"])),
        "NO\n"
    );
    assert_eq!(
        stdout(&aarl(&["grounded", "--problems"])),
        "[SE-GR,DC-GR]\n"
    );

    let empty = file(dir.path(), "cycle.af", "p af 2\n1 2\n2 1\n");
    assert_eq!(stdout(&aarl(&["grounded", empty.to_str().unwrap()])), "w\n");

    let apx = file(
        dir.path(),
        "dinner.apx",
        "arg(a).\narg(b).\natt(a,b).\natt(b,a).\nval(a,cheap).\nval(b,time).\nvalpref(cheap,time).\n",
    );
    assert_eq!(stdout(&aarl(&["grounded", apx.to_str().unwrap()])), "w a\n");
    assert_eq!(
        stdout(&aarl(&[
            "grounded",
            "-p",
            "DC-GR",
            "-f",
            apx.to_str().unwrap(),
            "-a",
            "b"
        ])),
        "NO\n"
    );

    let vaf = file(
        dir.path(),
        "dinner.vaf",
        "p vaf 2\n1 2\n2 1\nv 1 cheap\nv 2 time\npref cheap time\n",
    );
    assert_eq!(stdout(&aarl(&["grounded", vaf.to_str().unwrap()])), "w 1\n");
    // --format overrides the extension.
    let txt = file(
        dir.path(),
        "dinner.txt",
        "p vaf 2\n1 2\n2 1\nv 1 cheap\nv 2 time\npref time cheap\n",
    );
    assert_eq!(
        stdout(&aarl(&[
            "grounded",
            txt.to_str().unwrap(),
            "--format",
            "vaf"
        ])),
        "w 2\n"
    );
}

#[test]
fn grounded_bad_input_exits_2() {
    let dir = tempfile::tempdir().unwrap();
    let bad = file(dir.path(), "bad.af", "p af 3\n1 2\n2 7\n");
    let o = aarl(&["grounded", bad.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("bad.af:3: argument 7 does not exist"),
        "{}",
        stderr(&o)
    );

    let cyc = file(dir.path(), "cyc.vaf", "p vaf 2\npref a b\npref b a\n");
    let o = aarl(&["grounded", cyc.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("cyc.vaf:2: preference cycle"),
        "{}",
        stderr(&o)
    );

    let apx = file(dir.path(), "bad.apx", "arg(a).\natt(a,z).\n");
    let o = aarl(&["grounded", apx.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("bad.apx:2: argument z is not declared"),
        "{}",
        stderr(&o)
    );

    let good = file(dir.path(), "good.af", "p af 2\n");
    let g = good.to_str().unwrap();
    let missing = dir.path().join("missing.af");
    for args in [
        vec!["grounded", "-p", "EE-PR", "-f", g],
        vec!["grounded", "-p", "DC-GR", "-f", g],
        vec!["grounded", "-p", "DC-GR", "-f", g, "-a", "9"],
        vec!["grounded", "-p", "SE-GR", "-f", g, "-a", "1"],
        vec!["grounded"],
        vec!["grounded", missing.to_str().unwrap()],
    ] {
        assert_eq!(aarl(&args).status.code(), Some(2), "{args:?}");
    }
}
