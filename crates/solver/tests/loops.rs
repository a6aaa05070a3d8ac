//! Loop plans (`[horizon] mode = "loop"`, `docs/operations.md`): every planner, on random
//! loop scenarios and on the paper's complete site, returns a plan that the checker passes
//! across the wrap (every UAV back at its start at step K + 1), whose costs are the
//! model's cyclic reading; a loop no walk can close is refused.

use omaco_graph::{EdgeInput, Node, Topology};
use omaco_model::{
    CostSettings, HorizonMode, Plan, Problem, Scenario, SolverTable, check, costs, looping,
};
use omaco_solver::{Planner, Silent, by_name, names, planners};
use proptest::prelude::*;
use rand::Rng as _;

fn table(ants: usize, iterations: usize) -> SolverTable {
    SolverTable {
        ants: Some(ants),
        iterations: Some(iterations),
        ..SolverTable::default()
    }
}

fn loop_cost() -> CostSettings {
    CostSettings {
        mode: HorizonMode::Loop,
        ..CostSettings::default()
    }
}

/// A random connected site with distinct starts and a horizon some closed walk of every
/// start takes (the next such length from `steps` on).
fn random_loop(n: usize, uavs: usize, steps: usize, seed: u64) -> Problem {
    let mut rng = omaco_solver::rng::stream(seed, 0, 0);
    let nodes: Vec<Node> = (0..n)
        .map(|i| Node {
            id: format!("n{i}"),
            x: rng.random_range(0.0..600.0),
            y: rng.random_range(0.0..600.0),
        })
        .collect();
    let mut pairs = std::collections::BTreeSet::new();
    for i in 1..n {
        pairs.insert((rng.random_range(0..i), i));
    }
    for _ in 0..rng.random_range(0..=n) {
        let (a, b) = (rng.random_range(0..n), rng.random_range(0..n));
        if a != b {
            pairs.insert((a.min(b), a.max(b)));
        }
    }
    let edges: Vec<EdgeInput> = pairs
        .iter()
        .map(|&(a, b)| EdgeInput { a, b, length: None })
        .collect();
    let topology = Topology::new(nodes, &edges).unwrap();
    let first = rng.random_range(0..n);
    let starts: Vec<usize> = (0..uavs.min(n)).map(|m| (first + m) % n).collect();
    let mut scenario = Scenario {
        name: "random-loop".into(),
        topology,
        complete: false,
        periods: (0..n).map(|_| rng.random_range(60.0..400.0)).collect(),
        segment_length: 40.0,
        speed: 8.0,
        starts,
        shared_start: false,
        steps,
        cost: loop_cost(),
        solver: SolverTable::default(),
    };
    let problem = scenario.problem().unwrap();
    let g = &problem.graph;
    let arcs = looping::task_arcs(g);
    scenario.steps = (steps..)
        .find(|&k| {
            scenario
                .starts
                .iter()
                .all(|&s| looping::closed_walk(&arcs, s, k).is_ok())
        })
        .unwrap();
    scenario.problem().unwrap()
}

/// The paper's complete site (`configs/scenarios/paper-complete-10.toml`) as a loop: its
/// base keeps UAV 1, the others start where `with_fleet` puts them (a loop has no base).
fn paper10_loop(uavs: usize, steps: usize) -> Problem {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../configs/scenarios/paper-complete-10.toml"
    );
    let mut s = Scenario::from_toml_str(&std::fs::read_to_string(path).unwrap(), path).unwrap();
    s.starts.truncate(1);
    s.shared_start = false;
    let mut s = s.with_fleet(uavs).unwrap();
    s.cost.mode = HorizonMode::Loop;
    s.steps = steps;
    Scenario::from_toml_str(&s.to_toml_string(), "paper-complete-10 loop")
        .unwrap()
        .problem()
        .unwrap()
}

/// The plan closes: every UAV's last position leads to its start in one move.
fn closes(problem: &Problem, plan: &Plan) -> bool {
    let inst = &problem.instance;
    plan.paths.iter().enumerate().all(|(m, p)| {
        let last = *p.last().unwrap();
        last != inst.starts[m] && inst.adjacency.contains(last, inst.starts[m])
    })
}

fn assert_loop(problem: &Problem, planner: &dyn Planner, seed: u64) -> Result<(), TestCaseError> {
    let inst = &problem.instance;
    let name = planner.name().to_string();
    let out = planner.plan(problem, seed, &mut Silent).unwrap();
    prop_assert!(closes(problem, &out.plan), "{}: does not close", name);
    let report = check(inst, &out.plan);
    let broken: Vec<_> = report
        .violations
        .iter()
        .filter(|v| v.constraint != omaco_model::Constraint::Coverage)
        .collect();
    if out.history.forced_in_plan == 0 {
        prop_assert!(broken.is_empty(), "{}: {:?}", name, broken);
        prop_assert!(report.swaps.is_empty(), "{}: {:?}", name, report.swaps);
    }
    prop_assert_eq!(costs(inst, &out.plan), out.costs, "{}", name);
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: std::env::var("PROPTEST_CASES").ok().and_then(|v| v.parse().ok()).unwrap_or(32),
        ..ProptestConfig::default()
    })]

    #[test]
    fn every_planner_closes_its_loop(
        n in 2usize..12,
        uavs in 1usize..4,
        steps in 4usize..150,
        seed in any::<u64>(),
    ) {
        let problem = random_loop(n, uavs, steps, seed);
        for name in names() {
            let planner = by_name(name, &table(3, 3)).unwrap();
            assert_loop(&problem, planner.as_ref(), seed ^ 0x100b)?;
        }
        for name in planners::NAMES {
            let planner = planners::with_rollouts(name, 3).unwrap();
            assert_loop(&problem, planner.as_ref(), seed)?;
        }
    }
}

#[test]
fn every_planner_flies_a_clean_loop_on_the_paper_site() {
    let problem = paper10_loop(3, 500);
    for name in names() {
        let planner = by_name(name, &table(5, 10)).unwrap();
        let out = planner.plan(&problem, 3, &mut Silent).unwrap();
        let report = check(&problem.instance, &out.plan);
        assert!(report.is_feasible(), "{name}: {:?}", report.violations);
        assert!(report.swaps.is_empty(), "{name}: {:?}", report.swaps);
        assert!(closes(&problem, &out.plan), "{name}");
    }
}

#[test]
fn a_loop_no_walk_closes_is_refused() {
    // Two nodes 40 m apart: every closed walk is even.
    let nodes = vec![
        Node {
            id: "a".into(),
            x: 0.0,
            y: 0.0,
        },
        Node {
            id: "b".into(),
            x: 40.0,
            y: 0.0,
        },
    ];
    let problem = Scenario {
        name: "pair".into(),
        topology: Topology::complete(nodes).unwrap(),
        complete: true,
        periods: vec![10.0, 10.0],
        segment_length: 40.0,
        speed: 8.0,
        starts: vec![0],
        shared_start: false,
        steps: 7,
        cost: loop_cost(),
        solver: SolverTable::default(),
    }
    .problem()
    .unwrap();
    let err = by_name("omaco", &table(2, 2))
        .unwrap()
        .plan(&problem, 1, &mut Silent)
        .unwrap_err();
    assert!(err.to_string().contains("multiple of 2"), "{err}");
    let mut even = problem.clone();
    even.instance.horizon = 8;
    even.scenario.steps = 8;
    let out = by_name("omaco", &table(2, 2))
        .unwrap()
        .plan(&even, 1, &mut Silent)
        .unwrap();
    assert_eq!(out.plan.paths[0], vec![0, 1, 0, 1, 0, 1, 0, 1]);
    assert!(check(&even.instance, &out.plan).is_feasible());
}
