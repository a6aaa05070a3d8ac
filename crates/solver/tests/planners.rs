//! Every planner of `names()` on random small scenarios (the checker, determinism), and
//! the comparisons on a 10-node complete instance shaped like the paper's.

use omaco_graph::{EdgeInput, Node, Topology};
use omaco_model::{Constraint, CostSettings, Problem, Scenario, SolverTable, check, costs};
use omaco_solver::{Planner, Silent, by_name, names, planners};
use proptest::prelude::*;
use rand::Rng as _;

/// The table the tests give `by_name`: small colonies, so that a case stays fast.
fn table(ants: usize, iterations: usize) -> SolverTable {
    SolverTable {
        ants: Some(ants),
        iterations: Some(iterations),
        ..SolverTable::default()
    }
}

/// A random connected scenario: a random spanning tree plus random chords, 1–3 UAVs on a
/// shared base of degree >= M or on distinct starts, a short horizon.
fn random_problem(n: usize, uavs: usize, shared: bool, steps: usize, seed: u64) -> Problem {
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
    let chords = rng.random_range(0..=n);
    for _ in 0..chords {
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
    let uavs = uavs.min(n);
    let base = (0..n).find(|&v| topology.degree(v) >= uavs);
    let (starts, shared) = match base {
        Some(b) if shared => (vec![b; uavs], true),
        _ => {
            let first = rng.random_range(0..n);
            ((0..uavs).map(|m| (first + m) % n).collect(), false)
        }
    };
    Scenario {
        name: "random".into(),
        topology,
        complete: false,
        periods: (0..n).map(|_| rng.random_range(60.0..400.0)).collect(),
        segment_length: 40.0,
        speed: 8.0,
        starts,
        shared_start: shared,
        steps,
        cost: CostSettings::default(),
        solver: SolverTable::default(),
    }
    .problem()
    .unwrap()
}

/// The paper's complete environment as the project lays it out
/// (`configs/scenarios/paper-complete-10.toml`): 10 nodes in 1.2 km × 1 km, Table 2
/// periods, 3 UAVs on a shared base, δ 40 m, v 8 m/s, K 500.
fn paper10() -> Problem {
    let xy = [
        (90.0, 110.0),
        (520.0, 40.0),
        (1010.0, 150.0),
        (220.0, 520.0),
        (640.0, 430.0),
        (1180.0, 560.0),
        (60.0, 930.0),
        (470.0, 980.0),
        (880.0, 820.0),
        (1230.0, 1010.0),
    ];
    let nodes = xy
        .iter()
        .enumerate()
        .map(|(i, &(x, y))| Node {
            id: format!("{}", i + 1),
            x,
            y,
        })
        .collect();
    Scenario {
        name: "paper-complete-10".into(),
        topology: Topology::complete(nodes).unwrap(),
        complete: true,
        periods: vec![
            370.0, 380.0, 350.0, 375.0, 365.0, 390.0, 380.0, 380.0, 375.0, 360.0,
        ],
        segment_length: 40.0,
        speed: 8.0,
        starts: vec![0; 3],
        shared_start: true,
        steps: 500,
        cost: CostSettings::default(),
        solver: SolverTable::default(),
    }
    .problem()
    .unwrap()
}

fn assert_plan_obeys_rules(
    problem: &Problem,
    planner: &dyn Planner,
    seed: u64,
) -> Result<(), TestCaseError> {
    let inst = &problem.instance;
    let name = planner.name().to_string();
    let out = planner.plan(problem, seed, &mut Silent).unwrap();
    prop_assert_eq!(out.plan.paths.len(), inst.uav_count(), "{}", name);
    for p in &out.plan.paths {
        prop_assert_eq!(p.len(), inst.horizon, "{}", name);
    }
    let report = check(inst, &out.plan);
    for c in [
        Constraint::OnePosition,
        Constraint::Start,
        Constraint::Motion,
    ] {
        prop_assert_eq!(report.count(c), 0, "{}: {:?}", name, report.violations);
    }
    if out.history.forced_in_plan == 0 {
        // Coverage (3) is the planner's quality, not a rule of the builder.
        let broken: Vec<_> = report
            .violations
            .iter()
            .filter(|v| v.constraint != Constraint::Coverage)
            .collect();
        prop_assert!(broken.is_empty(), "{}: {:?}", name, broken);
        prop_assert!(report.swaps.is_empty(), "{}: {:?}", name, report.swaps);
    }
    prop_assert_eq!(costs(inst, &out.plan), out.costs, "{}", name);
    let h = &out.history;
    prop_assert!(h.constructions >= 1);
    prop_assert!(!h.best_per_iteration.is_empty());
    prop_assert!(h.best_per_iteration.len() <= h.constructions);
    if h.forced_total == 0 {
        // Without forced moves the ranking is by J, so the best J so far never rises.
        for w in h.best_per_iteration.windows(2) {
            prop_assert!(w[1] <= w[0] || (w[0].is_infinite() && w[1].is_infinite()));
        }
    }
    prop_assert!(h.forced_in_plan <= h.forced_total);
    prop_assert!(h.best_iteration >= 1 && h.best_iteration <= h.best_per_iteration.len());
    let again = planner.plan(problem, seed, &mut Silent).unwrap();
    prop_assert_eq!(&again, &out, "{} is not deterministic", name);
    Ok(())
}

proptest! {
    // 96 cases unless PROPTEST_CASES says otherwise.
    #![proptest_config(ProptestConfig {
        cases: std::env::var("PROPTEST_CASES").ok().and_then(|v| v.parse().ok()).unwrap_or(96),
        ..ProptestConfig::default()
    })]

    #[test]
    fn every_planner_obeys_the_rules_and_repeats(
        n in 2usize..14,
        uavs in 1usize..4,
        shared in any::<bool>(),
        steps in 2usize..200,
        seed in any::<u64>(),
    ) {
        let problem = random_problem(n, uavs, shared, steps, seed);
        for name in names() {
            let planner = by_name(name, &table(3, 3)).unwrap();
            assert_plan_obeys_rules(&problem, planner.as_ref(), seed ^ 0x5eed)?;
        }
        for name in planners::NAMES {
            let planner = planners::with_rollouts(name, 5).unwrap();
            assert_plan_obeys_rules(&problem, planner.as_ref(), seed)?;
        }
    }
}

#[test]
fn rollouts_do_not_depend_on_the_thread_count() {
    let problem = random_problem(8, 3, true, 120, 11);
    for name in planners::NAMES {
        // 40 rollouts: more than one parallel chunk.
        let planner = planners::with_rollouts(name, 40).unwrap();
        let run = |threads| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap()
                .install(|| planner.plan(&problem, 9, &mut Silent).unwrap())
        };
        let a = run(1);
        assert_eq!(a, run(3), "{name}");
        assert_eq!(a.history.constructions, 40);
        assert_eq!(a.history.best_per_iteration.len(), 40);
    }
}

#[test]
fn zero_rollouts_are_refused() {
    let problem = random_problem(4, 1, false, 20, 1);
    for name in planners::NAMES {
        let planner = planners::with_rollouts(name, 0).unwrap();
        assert!(planner.plan(&problem, 1, &mut Silent).is_err(), "{name}");
    }
}

#[test]
fn names_and_params() {
    for name in planners::NAMES {
        let p = by_name(name, &SolverTable::default()).unwrap();
        assert_eq!(p.name(), *name);
        assert_eq!(p.params()["rollouts"], 1);
        assert!(names().contains(name));
    }
}

/// Seeds the comparisons average over: one rollout of a random walk is a noisy sample.
const SEEDS: std::ops::RangeInclusive<u64> = 1..=8;

#[test]
fn paper10_cyclic_is_periodic_and_random_is_worst() {
    let problem = paper10();
    let mut means = Vec::new();
    for name in names() {
        let planner = by_name(name, &table(5, 20)).unwrap();
        let (mut j1, mut h) = (0.0, 0.0);
        for seed in SEEDS {
            let out = planner.plan(&problem, seed, &mut Silent).unwrap();
            assert!(check(&problem.instance, &out.plan).is_feasible(), "{name}");
            if name == "cyclic" {
                // Periodic: no overdue node, and every node sees one period but its first.
                assert_eq!(out.costs.j1, 0.0, "{:?}", out.costs);
                assert!(out.costs.min_entropy < 0.3, "{:?}", out.costs);
            }
            j1 += out.costs.j1;
            h += out.costs.min_entropy;
        }
        let k = SEEDS.count() as f64;
        println!(
            "{name:>24}: mean J1 {:.3}, mean min entropy {:.3}",
            j1 / k,
            h / k
        );
        means.push((name, j1 / k));
    }
    let random = means.iter().find(|m| m.0 == "random").unwrap().1;
    for &(name, j1) in &means {
        // `markov` (unit MERW) is the uniform walk on a complete graph: equal, not lower.
        assert!(random >= j1, "{name}: mean J1 {j1} > random's {random}");
    }
}
