//! The builder's decision log and its repair: a log replays its construction exactly, a
//! replay keeps the prefix, and on sparse graphs with dead ends and many UAVs no planner
//! returns a plan in which two UAVs meet (`model.md`: repair before a forced move).

use omaco_graph::{Arc, EdgeInput, Node, Topology};
use omaco_model::{Constraint, CostSettings, Problem, Scenario, SolverTable, check};
use omaco_solver::rules::{Builder, Decision, Policy};
use omaco_solver::{Silent, by_name, names, rng};
use proptest::prelude::*;
use rand::Rng as _;

/// Uniform scores: the builder's roulette picks at random among the allowed moves.
struct Uniform;

impl Policy for Uniform {
    fn score(&mut self, _d: &Decision<'_>, _arc_index: usize, _arc: &Arc) -> f64 {
        1.0
    }
}

/// A sparse scenario: a random tree (many leaves, so many dead-end corridors) plus a few
/// chords, `uavs` UAVs on distinct starts, edges of 1–4 segments.
fn sparse(n: usize, uavs: usize, chords: usize, steps: usize, seed: u64) -> Problem {
    let mut r = rng::stream(seed, 7, 7);
    let nodes: Vec<Node> = (0..n)
        .map(|i| Node {
            id: format!("n{i}"),
            x: r.random_range(0.0..500.0),
            y: r.random_range(0.0..500.0),
        })
        .collect();
    let mut pairs = std::collections::BTreeSet::new();
    for i in 1..n {
        pairs.insert((r.random_range(0..i), i));
    }
    for _ in 0..chords {
        let (a, b) = (r.random_range(0..n), r.random_range(0..n));
        if a != b {
            pairs.insert((a.min(b), a.max(b)));
        }
    }
    let edges: Vec<EdgeInput> = pairs
        .iter()
        .map(|&(a, b)| EdgeInput {
            a,
            b,
            length: Some(40.0 * r.random_range(1..=4) as f64),
        })
        .collect();
    let topology = Topology::new(nodes, &edges).unwrap();
    let first = r.random_range(0..n);
    Scenario {
        name: "sparse".into(),
        topology,
        complete: false,
        periods: (0..n).map(|_| r.random_range(100.0..600.0)).collect(),
        segment_length: 40.0,
        speed: 8.0,
        starts: (0..uavs.min(n)).map(|m| (first + 3 * m) % n).collect(),
        shared_start: false,
        steps,
        cost: CostSettings::default(),
        solver: SolverTable::default(),
    }
    .problem()
    .unwrap()
}

/// A star: hub 0 and `leaves` leaves of 1, 2, 3, ... segments, a UAV in each of the first
/// `uavs` leaves (so that they reach the hub at distinct steps). Every move out of a leaf
/// is back to the hub, so a UAV entering a leaf another one is in meets it head-on, and
/// two returning at one step meet at the hub, unless the builder looks ahead or repairs.
fn star(leaves: usize, uavs: usize, steps: usize) -> Problem {
    let mut nodes = vec![Node {
        id: "hub".into(),
        x: 0.0,
        y: 0.0,
    }];
    for l in 0..leaves {
        let a = l as f64 * std::f64::consts::TAU / leaves as f64;
        nodes.push(Node {
            id: format!("leaf{l}"),
            x: 80.0 * a.cos(),
            y: 80.0 * a.sin(),
        });
    }
    let edges: Vec<EdgeInput> = (1..=leaves)
        .map(|b| EdgeInput {
            a: 0,
            b,
            length: Some(40.0 * b as f64),
        })
        .collect();
    Scenario {
        name: "star".into(),
        topology: Topology::new(nodes, &edges).unwrap(),
        complete: false,
        periods: vec![400.0; leaves + 1],
        segment_length: 40.0,
        speed: 8.0,
        starts: (1..=uavs).collect(),
        shared_start: false,
        steps,
        cost: CostSettings::default(),
        solver: SolverTable::default(),
    }
    .problem()
    .unwrap()
}

fn collisions(problem: &Problem, plan: &omaco_model::Plan) -> usize {
    check(&problem.instance, plan).count(Constraint::OneUavPerNode)
}

#[test]
fn a_log_replays_its_construction_and_a_replay_keeps_the_prefix() {
    for seed in 0..6 {
        let p = sparse(24, 3, 6, 300, seed);
        let mut b = Builder::new(&p);
        let costs = b.build(&p, &mut Uniform, false, &mut rng::stream(seed, 1, 0));
        let log = b.log().to_vec();
        let paths = b.flat_paths().to_vec();
        // With another stream: the log alone decides.
        let again = b.build_replay(
            &p,
            &mut Uniform,
            false,
            &mut rng::stream(seed, 2, 0),
            &log,
            u32::MAX,
            None,
        );
        assert_eq!(again, costs, "seed {seed}");
        assert_eq!(b.flat_paths(), &paths[..], "seed {seed}");
        // Up to a cut the paths are the log's, for every UAV.
        let k = p.instance.horizon;
        for cut in [0u32, 40, 150] {
            b.build_replay(
                &p,
                &mut Uniform,
                false,
                &mut rng::stream(seed, 3, cut as u64),
                &log,
                cut,
                None,
            );
            for m in 0..p.instance.uav_count() {
                let a = &paths[m * k..(m + 1) * k];
                assert_eq!(
                    &b.path(m)[..=cut as usize],
                    &a[..=cut as usize],
                    "seed {seed} cut {cut} uav {m}"
                );
            }
        }
        // Re-routing UAV 0 from step 100 leaves the others' paths as long as nothing
        // refuses them; at least the prefix is kept for all.
        b.build_replay(
            &p,
            &mut Uniform,
            false,
            &mut rng::stream(seed, 4, 0),
            &log,
            100,
            Some(0),
        );
        for m in 0..p.instance.uav_count() {
            assert_eq!(&b.path(m)[..=100], &paths[m * k..m * k + 101]);
        }
    }
}

#[test]
fn the_star_case_is_repaired_for_every_planner() {
    // Issue 12: a UAV entering a leaf while another is inside meets it head-on. With
    // repair no planner returns such a plan.
    let p = star(6, 3, 240);
    for name in names() {
        let planner = by_name(
            name,
            &SolverTable {
                ants: Some(5),
                iterations: Some(10),
                ..SolverTable::default()
            },
        )
        .unwrap();
        for seed in 1..=3 {
            let out = planner.plan(&p, seed, &mut Silent).unwrap();
            assert_eq!(collisions(&p, &out.plan), 0, "{name} seed {seed}");
            assert_eq!(out.history.forced_in_plan, 0, "{name} seed {seed}");
        }
    }
}

/// Collisions of every planner's plan (small colonies) on `p`, by name.
fn collisions_by_planner(p: &Problem, seed: u64) -> Vec<(&'static str, usize, usize)> {
    names()
        .into_iter()
        .map(|name| {
            let planner = by_name(
                name,
                &SolverTable {
                    ants: Some(4),
                    iterations: Some(5),
                    ..SolverTable::default()
                },
            )
            .unwrap();
            let out = planner.plan(p, seed, &mut Silent).unwrap();
            (name, collisions(p, &out.plan), out.history.forced_in_plan)
        })
        .collect()
}

/// Where one planner shows that a collision-free plan exists, every planner returns one.
fn assert_all_collision_free_if_one_is(p: &Problem, seed: u64) -> Result<(), String> {
    let found = collisions_by_planner(p, seed);
    if found.iter().any(|f| f.1 == 0) {
        for &(name, c, forced) in &found {
            if c != 0 {
                return Err(format!(
                    "{name}: {c} collisions ({forced} forced) in {found:?}"
                ));
            }
        }
    }
    Ok(())
}

#[test]
fn cases_that_collided_before_the_repair_do_not() {
    // Found by the property test below before repairs explored past the failure:
    // heuristic-conscientious and random met another UAV on these sites.
    for (n, chords, seed) in [(25, 1, 919_340), (30, 3, 465_627)] {
        let p = sparse(n, (n / 6).clamp(2, 5), chords, 200, seed);
        assert_all_collision_free_if_one_is(&p, seed).unwrap();
        assert!(collisions_by_planner(&p, seed).iter().all(|f| f.1 == 0));
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]

    /// Every planner on random sparse graphs with dead ends and one UAV per six nodes (up to
    /// five): where any planner finds a plan in which no two UAVs meet, every planner does
    /// (some starts force a meeting that no plan avoids).
    #[test]
    fn no_planner_returns_a_collision_on_sparse_graphs(
        n in 12usize..31,
        chords in 1usize..5,
        seed in 0u64..1_000_000,
    ) {
        let uavs = (n / 6).clamp(2, 5);
        let p = sparse(n, uavs, chords, 200, seed);
        if let Err(e) = assert_all_collision_free_if_one_is(&p, seed) {
            prop_assert!(false, "{}", e);
        }
    }
}
