//! `omaco replan` and `omaco continue`: the plan files they write verify across the seam,
//! keep the parent's prefix, record the parent, and bad events exit 2.

mod common;

use common::{COMPLETE, ok, run};
use omaco_model::PlanFile;

fn solved(dir: &std::path::Path) -> PlanFile {
    ok(
        dir,
        &[
            "solve",
            COMPLETE,
            "--planner",
            "greedy-overdue",
            "--seed",
            "3",
            "--quiet",
            "--out",
            "p.json",
        ],
    );
    PlanFile::read(&dir.join("p.json")).unwrap()
}

#[test]
fn replan_after_a_loss_verifies_and_keeps_the_prefix() {
    let dir = tempfile::tempdir().unwrap();
    let parent = solved(dir.path());
    let out = ok(
        dir.path(),
        &[
            "replan",
            "p.json",
            "--at",
            "250",
            "--lose",
            "2",
            "--period",
            "3=300",
            "--planner",
            "omaco",
            "--ants",
            "3",
            "--iterations",
            "3",
            "--out",
            "r.json",
        ],
    );
    assert!(out.stdout.starts_with("FEASIBLE"), "{}", out.stdout);
    let r = PlanFile::read(&dir.path().join("r.json")).unwrap();
    assert_eq!(r.uavs[1].path.len(), 250);
    assert_eq!(r.uavs[1].last_step, Some(250));
    for (a, b) in parent.uavs.iter().zip(&r.uavs) {
        assert_eq!(a.path[..250], b.path[..250]);
    }
    let ops = r.operations.as_ref().unwrap();
    let bytes = std::fs::read(dir.path().join("p.json")).unwrap();
    assert_eq!(
        ops.parent.as_ref().unwrap().hash,
        omaco_model::planfile::file_hash(&bytes)
    );
    let v = ok(dir.path(), &["verify", "r.json"]);
    assert!(v.stdout.contains("result        OK"), "{}", v.stdout);
    assert!(v.stdout.contains("steps 1..=250 kept"), "{}", v.stdout);
    // A replanned plan replans again: a new UAV on a task node free at step 400.
    let taken: Vec<u32> = r
        .uavs
        .iter()
        .filter(|u| u.path.len() >= 400)
        .map(|u| u.path[399])
        .collect();
    let free = (0..10u32).find(|v| !taken.contains(v)).unwrap();
    let label = r.nodes[free as usize].label.clone();
    ok(
        dir.path(),
        &[
            "replan",
            "r.json",
            "--at",
            "400",
            "--add-uav",
            &label,
            "--planner",
            "greedy-overdue",
            "--out",
            "r2.json",
        ],
    );
    ok(dir.path(), &["verify", "r2.json"]);
}

#[test]
fn continue_extends_the_horizon() {
    let dir = tempfile::tempdir().unwrap();
    solved(dir.path());
    ok(
        dir.path(),
        &[
            "continue",
            "p.json",
            "--steps",
            "120",
            "--planner",
            "conscientious",
            "--out",
            "c.json",
        ],
    );
    let c = PlanFile::read(&dir.path().join("c.json")).unwrap();
    assert_eq!(c.horizon, 620);
    assert!(c.uavs.iter().all(|u| u.path.len() == 620));
    ok(dir.path(), &["verify", "c.json"]);
}

#[test]
fn bad_events_exit_2_with_the_reason() {
    let dir = tempfile::tempdir().unwrap();
    solved(dir.path());
    let cases: &[(&[&str], &str)] = &[
        (&["--at", "100", "--lose", "9"], "UAV 9 does not exist"),
        (&["--at", "900", "--lose", "1"], "--at 900"),
        (
            &["--at", "100", "--add-uav", "nowhere"],
            "no task node \"nowhere\"",
        ),
        (&["--at", "100", "--period", "3"], "expected NODE=SECONDS"),
        (
            &["--at", "100", "--period", "3=-4"],
            "not a number of seconds",
        ),
        (&["--at", "100"], "no event"),
        (
            &["--at", "100", "--lose", "1", "--lose", "1"],
            "--lose 1 is given twice",
        ),
        (
            &["--at", "100", "--lose", "1", "--lose", "2", "--lose", "3"],
            "no UAV is left",
        ),
    ];
    for (extra, expect) in cases {
        let mut args = vec!["replan", "p.json"];
        args.extend_from_slice(extra);
        let out = run(dir.path(), &args);
        assert_eq!(out.code, 2, "{args:?}: {out:?}");
        assert!(out.stderr.contains(expect), "{args:?}: {}", out.stderr);
    }
    let out = run(dir.path(), &["continue", "missing.json", "--steps", "5"]);
    assert_eq!(out.code, 2);
}

/// paper-complete-10 as a loop with three distinct starts, written into `dir`.
fn loop_scenario(dir: &std::path::Path) -> String {
    let text = std::fs::read_to_string(COMPLETE).unwrap();
    let text = text
        .replace("start = \"1\"", "starts = [\"1\", \"6\", \"8\"]")
        .replace("steps = 500", "steps = 500\nmode = \"loop\"");
    std::fs::write(dir.join("loop.toml"), &text).unwrap();
    std::fs::write(
        dir.join("base.toml"),
        text.replace("starts = [\"1\", \"6\", \"8\"]", "start = \"1\""),
    )
    .unwrap();
    "loop.toml".into()
}

#[test]
fn a_loop_plan_closes_verifies_and_laps() {
    let dir = tempfile::tempdir().unwrap();
    let scenario = loop_scenario(dir.path());
    ok(
        dir.path(),
        &[
            "solve",
            &scenario,
            "--planner",
            "omaco",
            "--ants",
            "3",
            "--iterations",
            "3",
            "--quiet",
            "--out",
            "loop.json",
        ],
    );
    let file = PlanFile::read(&dir.path().join("loop.json")).unwrap();
    let ops = file.operations.as_ref().expect("a loop plan says so");
    assert_eq!(ops.mode, Some(omaco_model::HorizonMode::Loop));
    for u in &file.uavs {
        let last = *u.path.last().unwrap();
        assert!(file.edges.contains(&[last.min(u.start), last.max(u.start)]));
    }
    ok(dir.path(), &["verify", "loop.json"]);
    let out = ok(
        dir.path(),
        &[
            "continue",
            "loop.json",
            "--steps",
            "1000",
            "--out",
            "three.json",
        ],
    );
    assert!(out.stdout.starts_with("FEASIBLE"), "{}", out.stdout);
    let three = PlanFile::read(&dir.path().join("three.json")).unwrap();
    assert_eq!(three.horizon, 1500);
    assert_eq!(three.metrics.j1, file.metrics.j1);
    assert_eq!(three.uavs[0].path[..500], file.uavs[0].path[..]);
    assert_eq!(three.uavs[0].path[1000..], file.uavs[0].path[..]);
    ok(dir.path(), &["verify", "three.json"]);
    // Not a whole number of laps, a planner for what plans nothing, a shared base.
    for args in [
        vec!["continue", "loop.json", "--steps", "300"],
        vec![
            "continue",
            "loop.json",
            "--steps",
            "500",
            "--planner",
            "omaco",
        ],
        vec!["solve", "base.toml"],
    ] {
        let out = run(dir.path(), &args);
        assert_eq!(out.code, 2, "{args:?}: {out:?}");
    }
    // A lap whose last move does not lead home fails verify (the wrap is a move).
    let mut broken = file.clone();
    let k = broken.horizon;
    broken.uavs[0].path[k - 1] = broken.uavs[0].start;
    std::fs::write(
        dir.path().join("broken.json"),
        serde_json::to_string(&broken).unwrap(),
    )
    .unwrap();
    let out = run(dir.path(), &["verify", "broken.json"]);
    assert_eq!(out.code, 1, "{out:?}");
    assert!(out.stdout.contains("step 501"), "{}", out.stdout);
}

/// paper-complete-10 with node 11 added (complete graph: edges to every node), or with
/// node 10 removed, or node 1 moved, written into `dir` as `NAME.toml`.
fn site(dir: &std::path::Path, name: &str) -> String {
    let text = std::fs::read_to_string(COMPLETE).unwrap();
    let text = match name {
        "added" => {
            format!("{text}\n[[nodes]]\nid = \"11\"\nx = 560.0\ny = 260.0\nperiod = 400.0\n")
        }
        "removed" => text[..text.find("[[nodes]]\nid = \"10\"").unwrap()].to_string(),
        "moved" => text.replacen("x = 90.0", "x = 95.0", 1),
        _ => text,
    };
    let path = format!("{name}.toml");
    std::fs::write(dir.join(&path), text).unwrap();
    path
}

/// The first step from `from` at which no UAV of `plan` is on an edge of task node `node`
/// (every UAV on a task node other than it, or inside an edge between two others).
fn clear_of(plan: &PlanFile, node: u32, from: usize) -> usize {
    let inst = plan.instance("p").unwrap();
    let on_edge_of = |v: u32| {
        v == node
            || (!inst.is_task(v)
                && inst.adjacency.neighbours(v).iter().any(|&w| {
                    // Walk the chain of virtual nodes to its ends.
                    let (mut prev, mut cur) = (v, w);
                    while !inst.is_task(cur) {
                        let next = *inst
                            .adjacency
                            .neighbours(cur)
                            .iter()
                            .find(|&&x| x != prev)
                            .unwrap();
                        prev = cur;
                        cur = next;
                    }
                    cur == node
                }))
    };
    (from..plan.horizon)
        .find(|&k| plan.uavs.iter().all(|u| !on_edge_of(u.path[k - 1])))
        .unwrap()
}

#[test]
fn a_node_added_at_a_step_is_visited_counts_from_there_and_verifies() {
    let dir = tempfile::tempdir().unwrap();
    let parent = solved(dir.path());
    let s = site(dir.path(), "added");
    let out = ok(
        dir.path(),
        &[
            "replan",
            "p.json",
            "--at",
            "250",
            "--add-node",
            &s,
            "--out",
            "a.json",
        ],
    );
    assert!(out.stdout.starts_with("FEASIBLE"), "{}", out.stdout);
    assert!(
        out.stdout.contains("add node 11 (10 edge(s))"),
        "{}",
        out.stdout
    );
    let a = PlanFile::read(&dir.path().join("a.json")).unwrap();
    // The prefix is the parent's, on the union graph: the same task nodes at the same
    // steps (virtual nodes are renumbered after the new node).
    for (p, q) in parent.uavs.iter().zip(&a.uavs) {
        for k in 0..250 {
            let (v, w) = (p.path[k] as usize, q.path[k] as usize);
            assert_eq!(parent.nodes[v].x, a.nodes[w].x, "step {}", k + 1);
            assert_eq!(parent.nodes[v].y, a.nodes[w].y, "step {}", k + 1);
        }
    }
    let node11 = a.nodes.iter().position(|n| n.label == "11").unwrap();
    assert_eq!(node11, 10);
    assert_eq!(a.nodes[10].first_step, Some(250));
    assert_eq!(a.operations.as_ref().unwrap().version, 2);
    let visits: Vec<usize> = (0..500)
        .filter(|&k| a.uavs.iter().any(|u| u.path[k] == 10))
        .collect();
    assert!(!visits.is_empty() && visits[0] >= 249, "{visits:?}");
    // Its first period runs from step 250, as at a cold start there.
    let stats = &a.metrics.per_node[10];
    let c = a.step_seconds;
    let first = visits.iter().find(|&&k| k > 249).unwrap();
    assert_eq!(stats.periods[0], (first - 249) as f64 * c);
    let v = ok(dir.path(), &["verify", "a.json"]);
    assert!(v.stdout.contains("result        OK"), "{}", v.stdout);
}

#[test]
fn a_removed_node_is_no_longer_required_and_verifies() {
    let dir = tempfile::tempdir().unwrap();
    let parent = solved(dir.path());
    let s = site(dir.path(), "removed");
    let at = clear_of(&parent, 9, 250);
    let at_s = at.to_string();
    let out = ok(
        dir.path(),
        &[
            "replan",
            "p.json",
            "--at",
            &at_s,
            "--remove-node",
            &s,
            "--out",
            "r.json",
        ],
    );
    assert!(out.stdout.contains("remove node 10"), "{}", out.stdout);
    let r = PlanFile::read(&dir.path().join("r.json")).unwrap();
    assert_eq!(r.nodes[9].last_step, Some(at));
    // Never visited after the event, yet the plan is clean: (3) asks no more of it.
    assert!(r.uavs.iter().all(|u| u.path[at..].iter().all(|&v| v != 9)));
    let stats = &r.metrics.per_node[9];
    let before: usize = (0..at)
        .filter(|&k| r.uavs.iter().any(|u| u.path[k] == 9))
        .count();
    assert_eq!(stats.visits as usize, before);
    let v = ok(dir.path(), &["verify", "r.json"]);
    assert!(v.stdout.contains("result        OK"), "{}", v.stdout);
    // The same file, its node counted over the whole horizon again by hand: now (3) or
    // the claims fail, so the span is what makes it clean.
    let mut edited = r.clone();
    edited.nodes[9].last_step = None;
    edited.write(&dir.path().join("e.json")).unwrap();
    let e = run(dir.path(), &["verify", "e.json"]);
    assert_eq!(e.code, 1, "{e:?}");
}

#[test]
fn site_changes_that_cannot_be_done_exit_2_with_the_reason() {
    let dir = tempfile::tempdir().unwrap();
    let parent = solved(dir.path());
    let added = site(dir.path(), "added");
    let removed = site(dir.path(), "removed");
    let moved = site(dir.path(), "moved");
    let same = site(dir.path(), "same");
    // A step at which some UAV is on an edge of node 10.
    let busy = (2..499)
        .find(|&k| clear_of(&parent, 9, k) != k)
        .unwrap()
        .to_string();
    let cases: Vec<(Vec<&str>, String)> = vec![
        (vec!["--add-node", &removed], "adds no task node".into()),
        (vec!["--remove-node", &added], "removes no task node".into()),
        (vec!["--site", &same], "changes no node and no edge".into()),
        (
            vec!["--site", &moved],
            "node \"1\" moved from (90, 110) to (95, 110)".into(),
        ),
    ];
    for (extra, expect) in cases {
        let mut args = vec!["replan", "p.json", "--at", "250"];
        args.extend_from_slice(&extra);
        let out = run(dir.path(), &args);
        assert_eq!(out.code, 2, "{args:?}: {out:?}");
        assert!(out.stderr.contains(&expect), "{args:?}: {}", out.stderr);
        assert!(
            out.stderr.contains(extra[1]),
            "names the file: {}",
            out.stderr
        );
    }
    let out = run(
        dir.path(),
        &["replan", "p.json", "--at", &busy, "--remove-node", &removed],
    );
    assert_eq!(out.code, 2, "{out:?}");
    assert!(
        out.stderr.contains("which the site removes"),
        "{}",
        out.stderr
    );
    assert!(
        out.stderr
            .contains("every UAV of the parent is on the new site"),
        "{}",
        out.stderr
    );
    let out = run(
        dir.path(),
        &[
            "replan",
            "p.json",
            "--at",
            "250",
            "--add-node",
            &added,
            "--remove-node",
            &removed,
        ],
    );
    assert_eq!(out.code, 2, "{out:?}");
}
