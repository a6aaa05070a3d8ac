//! Summaries that cannot mislead and a `verify` that checks every claim (issue 12):
//! exit 3 and the INFEASIBLE line of `solve`, unvisited nodes in `evaluate` and
//! `compare`, inconsistent plan files refused with exit 2, and every claim that `verify`
//! recomputes, tampered with, named with exit 1.

use std::fs;
use std::path::{Path, PathBuf};

use serde_json::Value;
use tempfile::TempDir;

mod common;
use common::{COMPLETE, run};

const FAST: &[&str] = &["--ants", "4", "--iterations", "5", "--quiet"];

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// paper-complete-10 with a horizon of `steps`: 40 steps of 5 s reach the farthest node
/// (the scenario check asks that much) but not all ten.
fn scenario(dir: &Path, steps: usize) -> PathBuf {
    let text = fs::read_to_string(COMPLETE).unwrap();
    assert!(text.contains("steps = 500"));
    let p = dir.join(format!("k{steps}.toml"));
    fs::write(&p, text.replace("steps = 500", &format!("steps = {steps}"))).unwrap();
    p
}

/// A feasible plan of paper-complete-10 and its JSON.
fn feasible(dir: &Path) -> (PathBuf, Value) {
    let plan = dir.join("plan.json");
    let mut args = vec!["solve", COMPLETE, "--out", s(&plan)];
    args.extend_from_slice(FAST);
    let out = run(dir, &args);
    assert_eq!(out.code, 0, "{out:?}");
    let v: Value = serde_json::from_str(&fs::read_to_string(&plan).unwrap()).unwrap();
    (plan, v)
}

fn write(dir: &Path, name: &str, v: &Value) -> PathBuf {
    let p = dir.join(name);
    fs::write(&p, serde_json::to_string(v).unwrap()).unwrap();
    p
}

/// `verify` on `v`: exit 1 and a mismatch line that starts with `field`.
#[track_caller]
fn names(dir: &Path, v: &Value, field: &str) {
    let p = write(dir, "tampered.json", v);
    let out = run(dir, &["verify", s(&p)]);
    assert_eq!(out.code, 1, "{field}: {out:?}");
    assert!(
        out.stdout
            .lines()
            .any(|l| l.trim_start().starts_with(field)),
        "{field} not named:\n{}",
        out.stdout
    );
    assert!(out.stdout.contains("claims do not hold"), "{}", out.stdout);
}

/// `verify` on `v`: exit 2, one line naming `key` and `what`, nothing else written.
#[track_caller]
fn refused(dir: &Path, v: &Value, key: &str, what: &str) {
    let p = write(dir, "inconsistent.json", v);
    let before = fs::read_dir(dir).unwrap().count();
    for cmd in [
        vec!["verify", s(&p)],
        vec!["evaluate", s(&p)],
        vec!["export", s(&p), "--format", "qgc-wpl", "--out", "missions"],
    ] {
        let out = run(dir, &cmd);
        assert_eq!(out.code, 2, "{cmd:?}: {out:?}");
        let line = out.stderr.trim_end();
        assert_eq!(line.lines().count(), 1, "{line}");
        assert!(line.contains(key) && line.contains(what), "{line}");
    }
    assert_eq!(
        fs::read_dir(dir).unwrap().count(),
        before,
        "something was written"
    );
}

#[test]
fn a_short_horizon_gives_exit_3_and_an_infeasible_summary() {
    let dir = TempDir::new().unwrap();
    let sc = scenario(dir.path(), 40);
    let plan = dir.path().join("short.json");
    // One random rollout of 40 steps leaves nodes unvisited (seed 1: four of them).
    let args = [
        "solve",
        s(&sc),
        "--planner",
        "random",
        "--out",
        s(&plan),
        "--quiet",
    ];
    let out = run(dir.path(), &args);
    assert_eq!(out.code, 3, "{out:?}");
    let first = out.stdout.lines().next().unwrap();
    assert!(
        first.starts_with("INFEASIBLE: ") && first.contains(" of 10 task nodes never visited; "),
        "{first}"
    );
    assert!(first.contains("collision"), "{first}");
    assert!(out.stdout.contains("unvisited     "), "{}", out.stdout);
    assert!(
        out.stdout.contains(": never visited (T = "),
        "{}",
        out.stdout
    );
    assert!(!out.stdout.contains("best found"), "{}", out.stdout);
    assert!(
        out.stdout.contains("no feasible plan found"),
        "{}",
        out.stdout
    );
    // The plan is still written, and the checker agrees with the summary.
    let v = run(dir.path(), &["verify", s(&plan)]);
    assert_eq!(v.code, 1, "{v:?}");
    assert!(v.stdout.contains("constraint (3)"), "{}", v.stdout);

    // evaluate leads with the same verdict and marks the unvisited nodes.
    let e = run(dir.path(), &["evaluate", s(&plan)]);
    assert_eq!(e.code, 0, "{e:?}");
    assert_eq!(e.stdout.lines().next().unwrap(), first);
    assert!(e.stdout.contains("never") && e.stdout.contains("unvisited"));
    assert!(e.stdout.contains(": never visited (T = "), "{}", e.stdout);
    let j = run(dir.path(), &["evaluate", s(&plan), "--json"]);
    let j: Value = serde_json::from_str(&j.stdout).unwrap();
    assert_eq!(j["feasibility"]["feasible"], Value::Bool(false));
    assert!(!j["feasibility"]["unvisited"].as_array().unwrap().is_empty());
    assert_eq!(j["totals"]["worst_node"]["visited"], Value::Bool(false));
}

#[test]
fn a_feasible_plan_says_so_and_exits_0() {
    let dir = TempDir::new().unwrap();
    let plan = dir.path().join("plan.json");
    let mut args = vec!["solve", COMPLETE, "--out", s(&plan)];
    args.extend_from_slice(FAST);
    let out = run(dir.path(), &args);
    assert_eq!(out.code, 0, "{out:?}");
    assert!(
        out.stdout
            .starts_with("feasible: all 10 task nodes visited; 0 collisions\n"),
        "{}",
        out.stdout
    );
    assert!(out.stdout.contains("best found at iteration"));
}

#[test]
fn compare_counts_j1_zero_only_for_feasible_plans() {
    let dir = TempDir::new().unwrap();
    let sc = scenario(dir.path(), 40);
    let out = run(
        dir.path(),
        &[
            "compare",
            s(&sc),
            "--planners",
            "random,cyclic",
            "--seeds",
            "2",
            "--quiet",
        ],
    );
    assert_eq!(out.code, 0, "{out:?}");
    assert!(out.stdout.contains("J1 = 0 (feasible)"), "{}", out.stdout);
    for row in out
        .stdout
        .lines()
        .filter(|l| l.starts_with("| random") || l.starts_with("| cyclic"))
    {
        // No plan of 40 steps visits 10 nodes: no feasible J1 = 0, every run unvisited.
        assert!(row.contains("| 0 % | 2 | 2 runs, up to "), "{row}");
    }
    let csv = run(
        dir.path(),
        &[
            "compare",
            s(&sc),
            "--planners",
            "random",
            "--seeds",
            "2",
            "--format",
            "csv",
            "--quiet",
        ],
    );
    let header = csv.stdout.lines().next().unwrap();
    assert!(
        header.ends_with("unvisited_runs,unvisited_max,collision_runs"),
        "{header}"
    );
    assert!(csv.stdout.lines().nth(1).unwrap().contains(",0,"));
}

#[test]
fn inconsistent_files_are_refused_with_exit_2() {
    let dir = TempDir::new().unwrap();
    let (_, v) = feasible(dir.path());

    let mut twin = v.clone();
    twin["uavs"][1]["id"] = twin["uavs"][0]["id"].clone();
    refused(dir.path(), &twin, "uavs[1].id", "also the id of uavs[0]");

    let mut edge = v.clone();
    let e0 = edge["edges"][0].clone();
    edge["edges"].as_array_mut().unwrap().push(e0);
    refused(dir.path(), &edge, "edges[", "listed twice");
    let mut reversed = v.clone();
    let (a, b) = (v["edges"][3][0].clone(), v["edges"][3][1].clone());
    reversed["edges"]
        .as_array_mut()
        .unwrap()
        .push(Value::Array(vec![b, a]));
    refused(dir.path(), &reversed, "edges[", "listed twice");

    let mut label = v.clone();
    label["nodes"][4]["label"] = label["nodes"][2]["label"].clone();
    refused(
        dir.path(),
        &label,
        "nodes[4].label",
        "also the label of nodes[2]",
    );

    let mut period = v.clone();
    period["nodes"][12]["period"] = Value::from(100.0);
    assert_eq!(period["nodes"][12]["kind"], "virtual");
    refused(dir.path(), &period, "nodes[12].period", "virtual node");

    let mut long = v.clone();
    let path = long["uavs"][2]["path"].as_array_mut().unwrap();
    path.push(path[path.len() - 2].clone());
    refused(
        dir.path(),
        &long,
        "uavs[2].path",
        "501 positions, more than the horizon of 500",
    );
}

#[test]
fn a_huge_path_is_refused_before_it_is_read() {
    let dir = TempDir::new().unwrap();
    let (_, v) = feasible(dir.path());
    // Three million entries (the case had 30 million; the first pass only
    // counts them either way).
    let text = serde_json::to_string(&v).unwrap();
    let first = format!(
        "\"path\":{}",
        serde_json::to_string(&v["uavs"][0]["path"]).unwrap()
    );
    assert!(text.contains(&first));
    let huge = format!("\"path\":[{}0]", "0,".repeat(3_000_000 - 1));
    let p = dir.path().join("huge.json");
    fs::write(&p, text.replacen(&first, &huge, 1)).unwrap();
    let out = run(
        dir.path(),
        &["export", s(&p), "--format", "csv", "--out", "x.csv"],
    );
    assert_eq!(out.code, 2, "{out:?}");
    assert!(
        out.stderr
            .contains("uavs[0].path: 3000000 positions, more than the horizon of 500"),
        "{}",
        out.stderr
    );
    assert!(!dir.path().join("x.csv").exists());
}

#[test]
fn verify_recomputes_every_claim() {
    let dir = TempDir::new().unwrap();
    let (plan, v) = feasible(dir.path());
    let out = run(dir.path(), &["verify", s(&plan)]);
    assert_eq!(out.code, 0, "{out:?}");
    assert!(
        out.stdout.contains("claims        0 mismatch(es)"),
        "{}",
        out.stdout
    );
    // What it cannot recompute, it says.
    assert!(out.stdout.contains("not checked"), "{}", out.stdout);
    assert!(
        out.stdout.contains("metrics.forced_moves (0): echoed"),
        "{}",
        out.stdout
    );

    let tamper = |f: &dyn Fn(&mut Value)| {
        let mut t = v.clone();
        f(&mut t);
        t
    };
    // An integer stays an integer, so that the file still parses.
    let bump = |x: &mut Value| {
        *x = match x.as_u64() {
            Some(u) => Value::from(u + 1),
            None => Value::from(x.as_f64().unwrap() + 1.0),
        };
    };
    names(
        dir.path(),
        &tamper(&|t| bump(&mut t["metrics"]["privacy"]["longest_repeat"])),
        "privacy.longest_repeat:",
    );
    names(
        dir.path(),
        &tamper(&|t| t["metrics"]["privacy"]["intruder"][1]["success_rate"] = Value::from(0.123)),
        "privacy.intruder[1].success_rate:",
    );
    names(
        dir.path(),
        &tamper(&|t| bump(&mut t["metrics"]["privacy"]["following"]["events"])),
        "privacy.following.events:",
    );
    names(
        dir.path(),
        &tamper(&|t| bump(&mut t["metrics"]["privacy"]["uavs"][0]["entropy"][0]["value"])),
        "privacy.uavs[0].entropy[0].value:",
    );
    names(
        dir.path(),
        &tamper(&|t| bump(&mut t["metrics"]["idleness"]["graph"]["mean"])),
        "idleness.graph.mean:",
    );
    names(
        dir.path(),
        &tamper(&|t| bump(&mut t["metrics"]["idleness"]["per_node"][3]["intervals"][0])),
        "idleness.per_node[3].intervals[0]:",
    );
    names(
        dir.path(),
        &tamper(&|t| bump(&mut t["metrics"]["idleness"]["cycles"])),
        "idleness.cycles:",
    );
    names(
        dir.path(),
        &tamper(&|t| bump(&mut t["metrics"]["per_node"][0]["tail"])),
        "per_node[0].tail:",
    );
    names(
        dir.path(),
        &tamper(&|t| bump(&mut t["metrics"]["per_node"][2]["visits"])),
        "per_node[2].visits:",
    );
    names(
        dir.path(),
        &tamper(&|t| t["step_seconds"] = Value::from(4.0)),
        "step_seconds:",
    );
    names(
        dir.path(),
        &tamper(&|t| bump(&mut t["metrics"]["swaps"])),
        "swaps:",
    );
    // A violation the plan does not have.
    names(
        dir.path(),
        &tamper(&|t| {
            t["metrics"]["violations"] = serde_json::json!([
                { "constraint": "2", "step": 3, "uav": 1, "detail": "made up" }
            ])
        }),
        "violations:",
    );
    // A figure this program does not compute is no silent pass either.
    names(
        dir.path(),
        &tamper(&|t| t["metrics"]["idleness"]["bogus"] = Value::from(1)),
        "idleness.bogus:",
    );
}

#[test]
fn changed_privacy_settings_are_recomputed_not_trusted() {
    let dir = TempDir::new().unwrap();
    let (_, v) = feasible(dir.path());
    // Another lag with the old figures: the following numbers no longer follow.
    let mut t = v.clone();
    t["metrics"]["privacy"]["settings"]["follow_lag"] = Value::from(1);
    let p = write(dir.path(), "lag.json", &t);
    let out = run(dir.path(), &["verify", s(&p)]);
    assert_eq!(out.code, 1, "{out:?}");
    assert!(out.stdout.contains("privacy.following"), "{}", out.stdout);
    // Settings a check cannot afford are refused as a mismatch, not computed.
    let mut t = v.clone();
    t["metrics"]["privacy"]["settings"]["history"] = Value::from(vec![1; 100]);
    let p = write(dir.path(), "many.json", &t);
    let out = run(dir.path(), &["verify", s(&p)]);
    assert_eq!(out.code, 1, "{out:?}");
    assert!(out.stdout.contains("privacy.settings:"), "{}", out.stdout);
}

#[test]
fn arbitrary_bytes_are_refused_and_nothing_is_written() {
    let dir = TempDir::new().unwrap();
    let (_, v) = feasible(dir.path());
    let valid = serde_json::to_string(&v).unwrap().into_bytes();
    let mut seed = 0x9e37_79b9_7f4a_7c15u64;
    let mut next = || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        seed
    };
    let work = dir.path().join("work");
    fs::create_dir(&work).unwrap();
    for case in 0..12 {
        // Pure noise, or a valid file with bytes overwritten.
        let bytes: Vec<u8> = if case % 2 == 0 {
            (0..(next() % 2000)).map(|_| next() as u8).collect()
        } else {
            let mut b = valid.clone();
            for _ in 0..1 + next() % 8 {
                let i = (next() % b.len() as u64) as usize;
                b[i] = b"{}[],:\"0-9eE.\x00\xff"[(next() % 15) as usize];
            }
            b
        };
        let p = dir.path().join("noise.json");
        fs::write(&p, &bytes).unwrap();
        for cmd in [
            vec!["verify", s(&p)],
            vec!["export", s(&p), "--format", "csv", "--out", "work/out.csv"],
        ] {
            let out = run(dir.path(), &cmd);
            // A byte flip may leave valid JSON whose claims no longer hold (exit 1), or even
            // a valid file; never a crash.
            assert!(
                [0, 1, 2].contains(&out.code),
                "case {case} {cmd:?}: {out:?}"
            );
            assert!(!out.stderr.contains("panicked"), "{out:?}");
            if case % 2 == 0 {
                assert_eq!(out.code, 2, "noise accepted: {out:?}");
            }
            if out.code == 2 {
                assert_eq!(out.stderr.trim_end().lines().count(), 1, "{out:?}");
                assert!(
                    !work.join("out.csv").exists(),
                    "case {case}: written on error"
                );
            }
        }
        let _ = fs::remove_file(work.join("out.csv"));
    }
}
