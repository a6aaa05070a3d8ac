//! A colony plans in the numbering of its choice (`omaco_solver::locality`): large sites
//! are renumbered along a space-filling curve so that neighbours share cache lines, and
//! the plan is mapped back. The plan must be the one of the site's own numbering, bit for
//! bit, whatever the numbering: the same paths, costs and history, on random scenarios
//! (trees with dead ends, shared bases, loops), for OMACO and classic ACO, with one
//! pheromone matrix or one per UAV; and the planner must take the curve's order on a site
//! large enough, with the plan the checker accepts.

use omaco_model::{Constraint, Problem, check};
use omaco_repro::generate::{Kind, Spec, generate};
use omaco_solver::locality::{LOCALITY_FROM, Renumbered};
use omaco_solver::{Colony, ColonyConfig, Layout, Planner, Silent};
use omaco_tests::{SplitMix64, config, scenario};
use proptest::prelude::*;

fn colony(aco: bool, per_uav: bool) -> Colony {
    let mut config = if aco {
        ColonyConfig::aco()
    } else {
        ColonyConfig::omaco()
    };
    if per_uav {
        config.layout = Layout::PerUav;
    }
    config.params.ants = 4;
    config.params.iterations = 3;
    Colony::new(config)
}

/// A random numbering of the task nodes: `new_of[i]` for node i.
fn shuffled(n: usize, seed: u64) -> Vec<u32> {
    let mut new_of: Vec<u32> = (0..n as u32).collect();
    SplitMix64::new(seed).shuffle(&mut new_of);
    new_of
}

fn same_in_any_numbering(problem: &Problem, new_of: &[u32], planner: &Colony, seed: u64) {
    let own = planner.plan_numbered(problem, None, seed, &mut Silent);
    let other = planner.plan_numbered(problem, Some(new_of), seed, &mut Silent);
    match (own, other) {
        (Ok(a), Ok(b)) => assert_eq!(
            a, b,
            "{}: the numbering changed the plan",
            problem.instance.name
        ),
        // A problem no colony can fly (a loop without a closed walk) is refused alike.
        (Err(a), Err(b)) => assert_eq!(a.to_string(), b.to_string()),
        (a, b) => panic!("one numbering plans, the other does not: {a:?} / {b:?}"),
    }
}

proptest! {
    #![proptest_config(config(128))]

    #[test]
    fn the_plan_does_not_depend_on_the_numbering(
        sc in scenario(),
        seed in any::<u64>(),
        looped in any::<bool>(),
        aco in any::<bool>(),
        per_uav in any::<bool>(),
    ) {
        let problem = sc.problem(looped);
        let new_of = shuffled(problem.instance.task_count, seed);
        // The copy is made (no state, no spans): the comparison is not of a plan with itself.
        prop_assert!(Renumbered::new(&problem, &new_of).is_some());
        same_in_any_numbering(&problem, &new_of, &colony(aco, per_uav), seed);
    }
}

#[test]
fn a_large_site_is_planned_in_the_curves_order_to_the_same_plan() {
    // Generated sites number their nodes at random, so neighbours lie far apart in number:
    // a road-like one, and a tree of corridors (dead ends, the look-ahead, reservations).
    for kind in [Kind::Geometric, Kind::Tree] {
        let site = generate(&Spec::new(kind, LOCALITY_FROM + 8, 8, 400, 5));
        let problem = site.expect("a site").problem().expect("a valid site");
        let order = problem.graph.locality_order();
        assert!(Renumbered::new(&problem, &order).is_some());
        for aco in [false, true] {
            let what = format!("{kind:?}, aco {aco}");
            let planner = colony(aco, false);
            // `plan` takes the curve's order on a site this large: the same as the site's
            // own numbering.
            let auto = planner.plan(&problem, 3, &mut Silent).expect("plans");
            let own = planner
                .plan_numbered(&problem, None, 3, &mut Silent)
                .expect("plans");
            assert_eq!(auto, own, "{what}");
            // A short run need not reach every node of a large site, but whatever it flies
            // keeps (2), (4), (5) and (6), no two UAVs swap on an edge, and the nodes it
            // leaves unvisited are the ones its history says.
            let report = check(&problem.instance, &auto.plan);
            let (unvisited, broken): (Vec<_>, Vec<_>) =
                (report.violations.iter()).partition(|v| v.constraint == Constraint::Coverage);
            assert!(broken.is_empty(), "{what}: {broken:?}");
            assert!(report.swaps.is_empty(), "{what}: {:?}", report.swaps);
            assert_eq!(unvisited.len(), auto.history.uncovered_in_plan, "{what}");
        }
    }
}

#[test]
fn a_numbering_that_is_no_permutation_plans_in_the_sites_own() {
    let site = generate(&Spec::new(Kind::Geometric, 12, 2, 80, 1)).expect("a site");
    let problem = site.problem().expect("a valid site");
    assert!(Renumbered::new(&problem, &[0, 1, 2]).is_none());
    let planner = colony(false, false);
    let own = planner
        .plan_numbered(&problem, None, 2, &mut Silent)
        .expect("plans");
    let bad = planner
        .plan_numbered(&problem, Some(&[0; 12]), 2, &mut Silent)
        .expect("plans");
    assert_eq!(own, bad);
}
