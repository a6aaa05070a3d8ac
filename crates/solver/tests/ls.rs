//! `omaco-ls`: thread-independent, never worse than the plans it starts from, and its
//! reading of other planners' plans as decisions is exact.

use omaco_graph::{EdgeInput, Node, Topology};
use omaco_model::{CostSettings, Problem, Scenario, SolverTable, check};
use omaco_solver::planners::{OmacoLs, log_of_plan, with_rollouts};
use omaco_solver::rules::Builder;
use omaco_solver::{Planner, Silent, by_name, rng};
use rand::Rng as _;

/// A corridor-like site: a random tree with a few chords, 3 UAVs on distinct starts.
fn site(n: usize, seed: u64) -> Problem {
    let mut r = rng::stream(seed, 5, 5);
    let nodes: Vec<Node> = (0..n)
        .map(|i| Node {
            id: format!("n{i}"),
            x: r.random_range(0.0..800.0),
            y: r.random_range(0.0..800.0),
        })
        .collect();
    let mut pairs = std::collections::BTreeSet::new();
    for i in 1..n {
        pairs.insert((r.random_range(0..i), i));
    }
    for _ in 0..n / 4 {
        let (a, b) = (r.random_range(0..n), r.random_range(0..n));
        if a != b {
            pairs.insert((a.min(b), a.max(b)));
        }
    }
    let edges: Vec<EdgeInput> = pairs
        .iter()
        .map(|&(a, b)| EdgeInput { a, b, length: None })
        .collect();
    Scenario {
        name: "site".into(),
        topology: Topology::new(nodes, &edges).unwrap(),
        complete: false,
        periods: (0..n).map(|_| r.random_range(300.0..900.0)).collect(),
        segment_length: 40.0,
        speed: 8.0,
        starts: vec![0, n as u32 as usize / 3, 2 * n / 3],
        shared_start: false,
        steps: 400,
        cost: CostSettings::default(),
        solver: SolverTable::default(),
    }
    .problem()
    .unwrap()
}

#[test]
fn same_seed_same_plan_on_one_and_two_threads() {
    let p = site(30, 1);
    let planner = OmacoLs::new(400);
    let run = |threads| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| planner.plan(&p, 7, &mut Silent).unwrap())
    };
    let a = run(1);
    assert_eq!(a, run(2));
    assert!(check(&p.instance, &a.plan).is_feasible() || a.history.uncovered_in_plan > 0);
}

#[test]
fn never_worse_than_the_cheap_planners_it_starts_from() {
    for seed in 1..=3 {
        let p = site(40, seed);
        let ours = OmacoLs::new(600).plan(&p, seed, &mut Silent).unwrap();
        let ours_clean = ours.history.forced_in_plan == 0 && ours.history.uncovered_in_plan == 0;
        for name in [
            "cyclic",
            "conscientious",
            "heuristic-conscientious",
            "greedy-overdue",
        ] {
            let theirs = with_rollouts(name, 1)
                .unwrap()
                .plan(&p, seed, &mut Silent)
                .unwrap();
            let clean = theirs.history.forced_in_plan == 0 && theirs.history.uncovered_in_plan == 0;
            if clean {
                assert!(ours_clean, "{name} is clean, omaco-ls is not (seed {seed})");
                assert!(
                    ours.costs.j <= theirs.costs.j,
                    "seed {seed}: omaco-ls J {} > {name} J {}",
                    ours.costs.j,
                    theirs.costs.j
                );
            }
        }
        // Its plan passes the checker, and its costs are the model's.
        let report = check(&p.instance, &ours.plan);
        assert_eq!(
            report.violations.is_empty(),
            ours_clean,
            "{:?}",
            report.violations
        );
        assert_eq!(omaco_model::costs(&p.instance, &ours.plan), ours.costs);
    }
}

#[test]
fn a_plan_read_as_decisions_is_the_builders_log() {
    let p = site(25, 3);
    for name in ["random", "conscientious", "cyclic", "markov"] {
        let out = with_rollouts(name, 1)
            .unwrap()
            .plan(&p, 2, &mut Silent)
            .unwrap();
        let log = log_of_plan(&p, &out.plan).expect("a walk of whole edges");
        let mut b = Builder::new(&p);
        let costs = b.build_replay(
            &p,
            &mut Uniform,
            false,
            &mut rng::stream(0, 0, 0),
            &log,
            u32::MAX,
            None,
        );
        if out.history.forced_in_plan == 0 {
            assert_eq!(costs, out.costs, "{name}");
            assert_eq!(b.log(), &log[..], "{name}");
            let k = p.instance.horizon;
            let flat: Vec<u32> = out.plan.paths.concat();
            assert_eq!(b.flat_paths(), &flat[..k * out.plan.paths.len()], "{name}");
        }
    }
    // Not a walk of this graph: no log.
    let mut bad = by_name("random", &SolverTable::default())
        .unwrap()
        .plan(&p, 1, &mut Silent)
        .unwrap()
        .plan;
    bad.paths[0][1] = bad.paths[0][0];
    assert!(log_of_plan(&p, &bad).is_none());
}

struct Uniform;

impl omaco_solver::rules::Policy for Uniform {
    fn score(
        &mut self,
        _d: &omaco_solver::rules::Decision<'_>,
        _arc_index: usize,
        _arc: &omaco_graph::Arc,
    ) -> f64 {
        1.0
    }
}

/// A ring of `n` nodes 100 m apart (about two segments an edge), `m` UAVs spread on it.
fn ring(n: usize, m: usize, period: f64) -> Problem {
    let r = 100.0 * n as f64 / std::f64::consts::TAU;
    let nodes: Vec<Node> = (0..n)
        .map(|i| {
            let a = std::f64::consts::TAU * i as f64 / n as f64;
            Node {
                id: format!("r{i}"),
                x: r * a.cos(),
                y: r * a.sin(),
            }
        })
        .collect();
    let edges: Vec<EdgeInput> = (0..n)
        .map(|i| EdgeInput {
            a: i,
            b: (i + 1) % n,
            length: None,
        })
        .collect();
    Scenario {
        name: "ring".into(),
        topology: Topology::new(nodes, &edges).unwrap(),
        complete: false,
        periods: vec![period; n],
        segment_length: 40.0,
        speed: 8.0,
        starts: (0..m).map(|u| u * n / m).collect(),
        shared_start: false,
        steps: 500,
        cost: CostSettings::default(),
        solver: SolverTable::default(),
    }
    .problem()
    .unwrap()
}

#[test]
fn on_a_ring_it_turns_back_at_task_nodes_and_beats_the_colony() {
    // Under the taboo a UAV on a ring can only go round, so every period of a node is the
    // same few values; turning back at a task node (allowed by constraint (6)) is the
    // only freedom, and omaco-ls uses it.
    let p = ring(12, 2, 600.0);
    let ours = OmacoLs::new(600).plan(&p, 1, &mut Silent).unwrap();
    assert!(check(&p.instance, &ours.plan).is_feasible());
    let g = &p.graph;
    let turns = ours
        .plan
        .paths
        .iter()
        .map(|path| {
            let tasks: Vec<u32> = path.iter().copied().filter(|&v| g.is_task(v)).collect();
            tasks.windows(3).filter(|w| w[0] == w[2]).count()
        })
        .sum::<usize>();
    assert!(turns > 0, "no UAV ever turned back");
    let colony = by_name("omaco", &SolverTable::default())
        .unwrap()
        .plan(&p, 1, &mut Silent)
        .unwrap();
    assert!(
        ours.costs.j < colony.costs.j,
        "omaco-ls J {} against omaco J {}",
        ours.costs.j,
        colony.costs.j
    );
}
