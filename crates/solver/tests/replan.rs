//! Replanning and continuing (`replan.rs`): every planner plans from a flown state, the
//! prefix is kept exactly, and the whole plan passes the checker across the seam.

use omaco_model::{Plan, PlanFile, PlannerInfo, Problem, Scenario, SolverTable, check, evaluate};
use omaco_solver::replan::{self, Event, ReplanError};
use omaco_solver::{Silent, by_name, names};

/// paper-complete-10 with four UAVs and a short horizon.
fn problem(uavs: usize, steps: usize) -> Problem {
    let mut s = Scenario::builtin("paper-complete-10")
        .unwrap()
        .with_fleet(uavs)
        .unwrap();
    s.steps = steps;
    s.problem().unwrap()
}

/// Few iterations: the rules are under test here, not the search.
fn quick() -> SolverTable {
    SolverTable {
        ants: Some(3),
        iterations: Some(3),
        ..SolverTable::default()
    }
}

fn solve(p: &Problem, name: &str, seed: u64) -> Plan {
    by_name(name, &quick())
        .unwrap()
        .plan(p, seed, &mut Silent)
        .unwrap()
        .plan
}

fn assert_clean(p: &Problem, plan: &Plan, what: &str) {
    let r = check(&p.instance, plan);
    assert!(r.violations.is_empty(), "{what}: {:?}", r.violations);
    assert!(r.swaps.is_empty(), "{what}: swaps {:?}", r.swaps);
}

#[test]
fn every_planner_replans_after_a_loss_keeping_the_prefix() {
    let p = problem(4, 160);
    let parent = solve(&p, "greedy-overdue", 1);
    assert_clean(&p, &parent, "parent");
    for name in names() {
        let planner = by_name(name, &quick()).unwrap();
        for (at, lost) in [(37, 1usize), (80, 0), (121, 3)] {
            let r = replan::replan(
                &p,
                &parent,
                at,
                160,
                &[Event::Lose(lost)],
                planner.as_ref(),
                5,
                &mut Silent,
            )
            .unwrap();
            let what = format!("{name} losing UAV {} at {at}", lost + 1);
            assert_clean(&r.problem, &r.plan, &what);
            for (m, path) in r.plan.paths.iter().enumerate() {
                assert_eq!(path[..at], parent.paths[m][..at], "{what}: prefix of {m}");
            }
            assert_eq!(r.plan.paths[lost].len(), at, "{what}");
            // A UAV mid-edge at the event finishes its edge: its next positions are the
            // parent's up to the edge's end.
            for m in (0..4).filter(|&m| m != lost) {
                let mut k = at;
                while k < 160 && !p.graph.is_task(parent.paths[m][k - 1]) {
                    assert_eq!(r.plan.paths[m][k], parent.paths[m][k], "{what}: UAV {m}");
                    k += 1;
                }
            }
        }
    }
}

#[test]
fn a_new_uav_and_a_tighter_period_are_planned_for() {
    let p = problem(3, 150);
    let parent = solve(&p, "heuristic-conscientious", 2);
    let at = 60;
    // A free task node at step 60.
    let taken: Vec<u32> = parent.paths.iter().map(|q| q[at - 1]).collect();
    let node = (0..10u32).find(|v| !taken.contains(v)).unwrap();
    let planner = by_name("omaco", &quick()).unwrap();
    let events = [
        Event::AddUav(node),
        Event::Period {
            node: 4,
            seconds: 150.0,
        },
    ];
    let r = replan::replan(
        &p,
        &parent,
        at,
        150,
        &events,
        planner.as_ref(),
        3,
        &mut Silent,
    )
    .unwrap();
    assert_clean(&r.problem, &r.plan, "add + period");
    assert_eq!(r.plan.paths.len(), 4);
    assert_eq!(r.plan.paths[3].len(), 150 - at + 1);
    assert_eq!(r.plan.paths[3][0], node);
    assert_eq!(r.problem.instance.periods[4], 150.0);
    // The file round-trips: spans and all, and the problem rebuilds from it.
    let info = PlannerInfo {
        name: "omaco".into(),
        seed: 3,
        params: Default::default(),
    };
    let file = PlanFile::new(&r.problem.instance, &r.plan, info, 0);
    let back = PlanFile::from_json_str(&file.to_json_string(), "x.json").unwrap();
    let inst = back.instance("x.json").unwrap();
    assert_eq!(inst.spans, r.problem.instance.spans);
    assert!(back.mismatches(&inst).is_empty());
    let rebuilt = back.problem("x.json").unwrap();
    assert_eq!(rebuilt.graph.node_count(), p.graph.node_count());
    assert_clean(&rebuilt, &back.plan(), "read back");
}

#[test]
fn continuing_carries_the_waiting_over() {
    let p = problem(4, 120);
    let parent = solve(&p, "conscientious", 4);
    let planner = by_name("omaco-ls", &quick()).unwrap();
    let r = replan::continue_plan(&p, &parent, 100, planner.as_ref(), 9, &mut Silent).unwrap();
    assert_eq!(r.problem.instance.horizon, 220);
    assert_clean(&r.problem, &r.plan, "continued");
    for (m, path) in r.plan.paths.iter().enumerate() {
        assert_eq!(path.len(), 220);
        assert_eq!(path[..120], parent.paths[m][..]);
    }
    // The rest's costs count the waiting carried over: its first periods are those of the
    // whole plan after step 120.
    let whole = evaluate(&r.problem.instance, &r.plan);
    let rest = evaluate(&r.rest.instance, &r.outcome.plan);
    for i in 0..10 {
        let after: Vec<f64> = rest.per_node[i].periods.clone();
        let all = &whole.per_node[i].periods;
        assert_eq!(all[all.len() - after.len()..], after[..], "node {i}");
    }
}

#[test]
fn bad_events_are_refused_with_their_reason() {
    let p = problem(2, 80);
    let parent = solve(&p, "conscientious", 1);
    let planner = by_name("random", &quick()).unwrap();
    let go = |at, events: &[Event]| {
        replan::replan(
            &p,
            &parent,
            at,
            80,
            events,
            planner.as_ref(),
            1,
            &mut Silent,
        )
    };
    assert!(matches!(go(0, &[]), Err(ReplanError::Step { .. })));
    assert!(matches!(go(81, &[]), Err(ReplanError::Step { .. })));
    assert!(matches!(go(80, &[]), Err(ReplanError::Horizon { .. })));
    assert!(matches!(
        go(10, &[Event::Lose(2)]),
        Err(ReplanError::UnknownUav { uav: 3, count: 2 })
    ));
    assert!(matches!(
        go(10, &[Event::Lose(0), Event::Lose(1)]),
        Err(ReplanError::NoFleet { .. })
    ));
    let occupied = parent.paths[0][9];
    if occupied < 10 {
        assert!(matches!(
            go(10, &[Event::AddUav(occupied)]),
            Err(ReplanError::Occupied { by: 1, .. })
        ));
    }
    assert!(matches!(
        go(10, &[Event::AddUav(99)]),
        Err(ReplanError::UnknownNode { .. })
    ));
    assert!(matches!(
        go(
            10,
            &[Event::Period {
                node: 1,
                seconds: -1.0
            }]
        ),
        Err(ReplanError::Period { .. })
    ));
}

#[test]
fn survivors_keeping_their_paths_is_a_checked_plan() {
    let p = problem(4, 140);
    let parent = solve(&p, "greedy-overdue", 8);
    let (whole, kept) = replan::keep_old_paths(&p, &parent, 70, &[2]).unwrap();
    assert_clean(&whole, &kept, "kept");
    assert_eq!(kept.paths[2].len(), 70);
    assert_eq!(kept.paths[0], parent.paths[0]);
}
