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
