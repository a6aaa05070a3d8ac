//! The lower bounds of `omaco_model::bounds` against plans that exist: a plan that meets
//! the periods with M UAVs means every bound is at most M, whatever made the plan.
//!
//! The sharpest form: take any plan that obeys the motion rules (a random walk), set every
//! period to the longest interval the plan leaves at that node, so that the plan meets
//! them exactly, and ask the bound. And the form: a planner's clean plan with
//! J1 = 0 on a random scenario.

use omaco_model::bounds::{
    self, entropy_bound, entropy_bound_met, fleet_bound, j_lower, j_lower_met, min_fleet,
    min_period_factor,
};
use omaco_model::{Instance, Plan, Reading, check, evaluate};
use omaco_solver::Silent;
use omaco_tests::{RandomScenario, config, random_walk, scenario, with_reading};
use proptest::prelude::*;

/// The longest interval in steps at each task node: from step 1 to the first visit,
/// between visits, and from the last visit to step K (the tail); and the longest of the
/// completed ones (no tail). Visits are steps 2..=K at which a UAV stands on the node.
fn intervals(inst: &Instance, plan: &Plan) -> (Vec<u64>, Vec<u64>, Vec<bool>) {
    let n = inst.task_count;
    let k = inst.horizon;
    let mut last = vec![0usize; n];
    let mut with_tail = vec![0u64; n];
    let mut completed = vec![0u64; n];
    let mut seen = vec![false; n];
    for k0 in 0..k {
        let mut here = vec![false; n];
        for p in &plan.paths {
            if let Some(&v) = p.get(k0)
                && (v as usize) < n
            {
                here[v as usize] = true;
            }
        }
        for i in 0..n {
            if here[i] {
                seen[i] = true;
                if k0 > 0 {
                    let gap = (k0 - last[i]) as u64;
                    completed[i] = completed[i].max(gap);
                    with_tail[i] = with_tail[i].max(gap);
                    last[i] = k0;
                }
            }
        }
    }
    for i in 0..n {
        with_tail[i] = with_tail[i].max((k - 1 - last[i]) as u64);
    }
    (with_tail, completed, seen)
}

/// The instance with every period set to `steps` whole steps (at least one).
fn with_periods(inst: &Instance, steps: &[u64], reading: Reading) -> Instance {
    let mut i = with_reading(inst, reading);
    for (t, &s) in i.periods.iter_mut().zip(steps) {
        *t = s.max(1) as f64 * inst.step_seconds;
    }
    i
}

fn check_walk(sc: &RandomScenario, plan: &Plan) -> Result<(), TestCaseError> {
    let m = sc.instance.uav_count();
    let (tail, completed, seen) = intervals(&sc.instance, plan);
    let covered = seen.iter().all(|&s| s);
    for (reading, steps) in [(Reading::WithTail, &tail), (Reading::Paper, &completed)] {
        let inst = with_periods(&sc.instance, steps, reading);
        let eval = evaluate(&inst, plan);
        // The periods were made so that the plan meets them: the model agrees.
        prop_assert_eq!(
            eval.costs.j1,
            0.0,
            "{:?}: plan misses its own periods",
            reading
        );
        let b = fleet_bound(&inst, reading);
        prop_assert!(b.hops <= m, "hops {} > M {m}: {b:?}", b.hops);
        prop_assert!(b.charges <= m, "charges {} > M {m}: {b:?}", b.charges);
        prop_assert!(b.node <= m, "node {} > M {m}: {b:?}", b.node);
        prop_assert!(b.window <= m, "window {} > M {m}: {b:?}", b.window);
        if covered {
            // The deadline argument also needs every node visited (constraint (3)).
            prop_assert!(b.deadlines <= m, "deadlines {} > M {m}: {b:?}", b.deadlines);
            prop_assert!(b.uavs.is_some_and(|u| u <= m), "{b:?} with M {m}");
            let f = min_period_factor(&inst, m, reading);
            prop_assert!(
                f <= 1.0 + 1e-6,
                "factor {f} > 1 though the plan meets the periods"
            );
        }
        for i in 0..inst.task_count {
            let h = eval.per_node[i].entropy;
            prop_assert!(h <= entropy_bound(&inst, i) + 1e-12, "node {i}: H {h}");
            prop_assert!(
                h <= entropy_bound_met(&inst, i) + 1e-12,
                "node {i}: H {h} (met)"
            );
            prop_assert!(
                eval.per_node[i].periods.len() as u64 <= bounds::max_visits(&inst, i),
                "node {i}: more periods than visits can give"
            );
        }
        prop_assert!(eval.costs.j >= j_lower(&inst));
        prop_assert!(eval.costs.j >= j_lower_met(&inst));
    }
    Ok(())
}

proptest! {
    #![proptest_config(config(256))]

    #[test]
    fn a_walk_that_meets_its_periods_respects_every_bound(
        sc in scenario(),
        walk_seed in any::<u64>(),
    ) {
        let plan = random_walk(&sc, walk_seed);
        check_walk(&sc, &plan)?;
    }
}

proptest! {
    #![proptest_config(config(48))]

    #[test]
    fn a_planner_that_meets_the_periods_respects_the_bound(
        sc in scenario(),
        seed in 1u64..1000,
    ) {
        let problem = sc.problem(false);
        for name in ["greedy-overdue", "conscientious", "random"] {
            let planner = omaco_solver::planners::with_rollouts(name, 20).expect("planner");
            let out = planner.plan(&problem, seed, &mut Silent).expect("plan");
            let inst = &problem.instance;
            let clean = check(inst, &out.plan).violations.is_empty();
            if clean && out.costs.j1 == 0.0 {
                let m = inst.uav_count();
                let b = min_fleet(inst);
                prop_assert!(b.is_some_and(|b| b <= m), "{name}: bound {b:?} > M {m}");
            }
            // The J of any plan is at least the bound on J.
            prop_assert!(out.costs.j >= j_lower(inst), "{name}");
        }
    }
}

/// The planner property is not vacuous: on a good share of random scenarios some planner
/// meets the periods, and there the bound is often exactly M (the bound is not trivially
/// low either).
#[test]
fn planners_meet_the_periods_often_enough_to_test_the_bound() {
    let (mut met, mut tight, mut walks_tight) = (0, 0, 0);
    for seed in 0..60u64 {
        let sc = RandomScenario::from_seed(seed.wrapping_mul(0x9e37_79b9_7f4a_7c15));
        let problem = sc.problem(false);
        let inst = &problem.instance;
        let m = inst.uav_count();
        let planner = omaco_solver::planners::with_rollouts("greedy-overdue", 20).unwrap();
        let out = planner.plan(&problem, 1, &mut Silent).unwrap();
        if check(inst, &out.plan).violations.is_empty() && out.costs.j1 == 0.0 {
            met += 1;
            let b = min_fleet(inst).unwrap();
            assert!(b <= m, "seed {seed}: bound {b} > M {m}");
            tight += usize::from(b == m);
        }
        // A walk's own intervals as periods: the bound reaches M on some of them.
        let plan = random_walk(&sc, seed);
        let (tail, _, _) = intervals(inst, &plan);
        let b = fleet_bound(
            &with_periods(inst, &tail, Reading::WithTail),
            Reading::WithTail,
        );
        walks_tight += usize::from(b.hops.max(b.charges).max(b.node).max(b.window) == m);
    }
    assert!(met >= 5, "only {met} of 60 scenarios met their periods");
    assert!(tight + walks_tight >= 1, "the bound never reached M");
}
