use omaco_graph::{EdgeInput, Node, Topology};
use omaco_model::{CostSettings, Problem, Scenario, SolverTable, check};
use omaco_solver::{Colony, ColonyConfig, ColonyParams, Planner, Silent, by_name};

fn ring_scenario(n: usize, uavs: usize, shared: bool) -> Problem {
    let nodes: Vec<Node> = (0..n)
        .map(|i| {
            let a = i as f64 / n as f64 * std::f64::consts::TAU;
            Node {
                id: format!("{}", i + 1),
                x: 500.0 * a.cos() + (i % 3) as f64 * 70.0,
                y: 450.0 * a.sin(),
            }
        })
        .collect();
    let mut edges = Vec::new();
    for i in 0..n {
        edges.push(EdgeInput {
            a: i,
            b: (i + 1) % n,
            length: None,
        });
        if i % 2 == 0 {
            edges.push(EdgeInput {
                a: i,
                b: (i + n / 2) % n,
                length: None,
            });
        }
    }
    edges.sort_by_key(|e| (e.a.min(e.b), e.a.max(e.b)));
    edges.dedup_by_key(|e| (e.a.min(e.b), e.a.max(e.b)));
    let topology = Topology::new(nodes, &edges).unwrap();
    let starts = if shared {
        vec![0; uavs]
    } else {
        (0..uavs).map(|m| m * 2).collect()
    };
    Scenario {
        name: "ring".into(),
        topology,
        complete: false,
        periods: (0..n).map(|i| 500.0 + 20.0 * (i % 4) as f64).collect(),
        segment_length: 40.0,
        speed: 8.0,
        starts,
        shared_start: shared,
        steps: 300,
        cost: CostSettings::default(),
        solver: SolverTable::default(),
    }
    .problem()
    .unwrap()
}

fn small(cfg: ColonyConfig) -> Colony {
    Colony::new(cfg.with_params(ColonyParams {
        ants: 6,
        iterations: 25,
        ..ColonyParams::default()
    }))
}

#[test]
fn plans_pass_the_checker_and_best_never_rises() {
    let problem = ring_scenario(12, 3, true);
    for cfg in [ColonyConfig::omaco(), ColonyConfig::aco()] {
        let planner = small(cfg);
        let out = planner.plan(&problem, 7, &mut Silent).unwrap();
        let report = check(&problem.instance, &out.plan);
        assert!(
            report.violations.is_empty(),
            "{}: {:?}",
            planner.name(),
            report.violations
        );
        assert!(
            report.swaps.is_empty(),
            "{}: {:?} {:?}",
            planner.name(),
            report.swaps,
            out.history
        );
        assert_eq!(out.history.best_per_iteration.len(), 25);
        for w in out.history.best_per_iteration.windows(2) {
            assert!(w[1] <= w[0] || (w[0].is_infinite() && w[1].is_infinite()));
        }
        let recomputed = omaco_model::costs(&problem.instance, &out.plan);
        assert_eq!(recomputed, out.costs);
        assert_eq!(out.history.forced_in_plan, 0);
    }
}

#[test]
fn same_seed_same_plan_on_one_and_two_threads() {
    let problem = ring_scenario(12, 3, false);
    let planner = by_name(
        "omaco",
        &SolverTable {
            ants: Some(5),
            iterations: Some(10),
            ..Default::default()
        },
    )
    .unwrap();
    let run = |threads| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| planner.plan(&problem, 42, &mut Silent).unwrap())
    };
    let a = run(1);
    let b = run(2);
    assert_eq!(a, b);
    let c = run(2);
    assert_eq!(a.plan.fingerprint(), c.plan.fingerprint());
    let other = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap()
        .install(|| planner.plan(&problem, 43, &mut Silent).unwrap());
    assert_ne!(
        a.plan, other.plan,
        "a different seed should give a different plan"
    );
}

#[test]
fn every_combination_of_parts_runs_and_passes() {
    use omaco_solver::{Deposit, Heuristic, Layout};
    let problem = ring_scenario(10, 2, true);
    for heuristic in [Heuristic::PeriodDistance, Heuristic::Distance] {
        for greedy in [false, true] {
            for exclusion in [false, true] {
                for deposit in [Deposit::InverseCost, Deposit::PathLength] {
                    for layout in [Layout::PerUav, Layout::Shared] {
                        let cfg = ColonyConfig {
                            name: "mix".into(),
                            heuristic,
                            greedy,
                            exclusion,
                            deposit,
                            layout,
                            params: ColonyParams {
                                ants: 3,
                                iterations: 3,
                                ..Default::default()
                            },
                        };
                        let out = Colony::new(cfg.clone())
                            .plan(&problem, 1, &mut Silent)
                            .unwrap();
                        let r = check(&problem.instance, &out.plan);
                        assert!(r.violations.is_empty(), "{cfg:?}: {:?}", r.violations);
                    }
                }
            }
        }
    }
}

#[test]
fn unknown_planner_is_an_error() {
    let err = by_name("nope", &SolverTable::default()).unwrap_err();
    assert!(err.to_string().contains("omaco"));
}
