//! Properties of the model: the fast evaluator against the literal dense oracle, the
//! invariants of (7)-(16), and the checker against random walks, their mutations and the
//! literal matrix form of the constraints.

use std::collections::BTreeSet;

use omaco_graph::{Discretised, EdgeInput, Node, Topology};
use omaco_model::dense::{dense_violations, evaluate_dense};
use omaco_model::{
    Constraint, CostSettings, HorizonMode, Instance, Plan, Reading, Violation, check, costs,
    evaluate,
};
use omaco_tests::{RandomScenario, SplitMix64, random_walk, scenario_and_walk, with_reading};
use proptest::prelude::*;

/// Equal, or within 1e-12 relative to max(1, |a|, |b|); infinities must match exactly.
fn close(a: f64, b: f64) -> bool {
    if a.is_infinite() || b.is_infinite() || a.is_nan() || b.is_nan() {
        return a == b;
    }
    (a - b).abs() <= 1e-12 * a.abs().max(b.abs()).max(1.0)
}

fn keys(v: &[Violation], c: Constraint) -> BTreeSet<(Option<usize>, Option<usize>)> {
    v.iter()
        .filter(|v| v.constraint == c)
        .map(|v| (v.step, v.uav))
        .collect()
}

fn steps(v: &[Violation], c: Constraint) -> BTreeSet<Option<usize>> {
    v.iter()
        .filter(|v| v.constraint == c)
        .map(|v| v.step)
        .collect()
}

fn has(v: &[Violation], c: Constraint, step: usize, uav: Option<usize>) -> bool {
    v.iter()
        .any(|v| v.constraint == c && v.step == Some(step) && (uav.is_none() || v.uav == uav))
}

/// A plan of random positions (any generalised node, a few out of the graph), K each.
fn random_positions(instance: &Instance, seed: u64) -> Plan {
    let mut rng = SplitMix64::new(seed);
    let n = instance.node_count();
    let paths = instance
        .starts
        .iter()
        .map(|&s| {
            let mut p: Vec<u32> = (0..instance.horizon)
                .map(|_| {
                    if rng.chance(0.02) {
                        (n + rng.below(3)) as u32
                    } else if rng.chance(0.5) {
                        rng.below(instance.task_count) as u32
                    } else {
                        rng.below(n) as u32
                    }
                })
                .collect();
            if rng.chance(0.7) {
                p[0] = s;
            }
            p
        })
        .collect();
    Plan::new(paths)
}

/// Asserts that the fast evaluator and the dense oracle agree on `plan`, under both
/// readings of J1.
fn assert_agree(instance: &Instance, plan: &Plan) -> Result<(), TestCaseError> {
    for reading in [Reading::Paper, Reading::WithTail] {
        let inst = with_reading(instance, reading);
        let fast = evaluate(&inst, plan);
        let dense = evaluate_dense(&inst, plan);
        prop_assert_eq!(costs(&inst, plan), fast.costs);
        let c = fast.costs;
        prop_assert!(
            close(c.j1, dense.j1),
            "J1 ({reading:?}) {} vs {}",
            c.j1,
            dense.j1
        );
        let want = match reading {
            Reading::Paper => dense.j1_paper,
            Reading::WithTail => dense.j1_with_tail,
        };
        prop_assert!(close(c.j1, want));
        prop_assert!(
            close(c.min_entropy, dense.min_entropy),
            "{} vs {}",
            c.min_entropy,
            dense.min_entropy
        );
        prop_assert!(close(c.j2, dense.j2), "J2 {} vs {}", c.j2, dense.j2);
        prop_assert!(close(c.j, dense.j), "J {} vs {}", c.j, dense.j);
        prop_assert_eq!(fast.per_node.len(), instance.task_count);
        for (i, s) in fast.per_node.iter().enumerate() {
            prop_assert_eq!(s.index, i);
            prop_assert_eq!(s.visits, dense.visits[i], "visits of node {}", i);
            prop_assert!(
                close(s.entropy, dense.entropies[i]),
                "H_{} {} vs {}",
                i,
                s.entropy,
                dense.entropies[i]
            );
            prop_assert_eq!(
                s.periods.len(),
                dense.periods[i].len(),
                "periods of node {}",
                i
            );
            for (a, b) in s.periods.iter().zip(&dense.periods[i]) {
                prop_assert!(close(*a, *b), "period of node {} {} vs {}", i, a, b);
            }
            prop_assert!(
                close(s.tail, dense.tails[i]),
                "tail of node {} {} vs {}",
                i,
                s.tail,
                dense.tails[i]
            );
            let max_p = dense.periods[i].iter().copied().fold(0.0, f64::max);
            prop_assert!(close(s.max_period, max_p));
            let worst = match reading {
                Reading::Paper => max_p,
                Reading::WithTail => max_p.max(dense.tails[i]),
            };
            let t = instance.periods[i];
            prop_assert!(
                close(s.overdue, (worst - t).max(0.0)),
                "overdue of node {}",
                i
            );
            let n = dense.periods[i].len();
            let mean = if n == 0 {
                0.0
            } else {
                dense.periods[i].iter().sum::<f64>() / n as f64
            };
            prop_assert!(close(s.mean_period, mean), "mean period of node {}", i);
        }
    }
    Ok(())
}

proptest! {
    #![proptest_config(omaco_tests::config(256))]

    #[test]
    fn fast_and_dense_evaluators_agree_on_walks((sc, plan) in scenario_and_walk()) {
        assert_agree(&sc.instance, &plan)?;
    }

    #[test]
    fn fast_and_dense_evaluators_agree_on_random_positions(seed in any::<u64>(), pseed in any::<u64>(), w1 in any::<bool>()) {
        let mut sc = RandomScenario::from_seed(seed);
        if w1 {
            sc.instance.cost.weight = 1.0;
        }
        let plan = random_positions(&sc.instance, pseed);
        assert_agree(&sc.instance, &plan)?;
        if w1 {
            let d = evaluate_dense(&sc.instance, &plan);
            prop_assert_eq!(d.j, d.j1);
            prop_assert!(close(evaluate(&sc.instance, &plan).costs.j, d.j1));
        }
    }

    #[test]
    fn waiting_times_are_nonnegative_and_reset_at_visits((sc, plan) in scenario_and_walk()) {
        let inst = &sc.instance;
        let d = evaluate_dense(inst, &plan);
        let c = inst.step_seconds;
        prop_assert_eq!(d.f.nrows(), inst.horizon);
        prop_assert_eq!(d.f.ncols(), inst.task_count);
        for i in 0..inst.task_count {
            prop_assert_eq!(d.f[(0, i)], 0.0);
            prop_assert_eq!(d.p[(0, i)], 0.0);
            for k in 1..inst.horizon {
                let f = d.f[(k, i)];
                prop_assert!(f >= 0.0);
                if d.x[(k, i)] == 1.0 {
                    prop_assert_eq!(f, 0.0, "f resets at a visit (node {}, step {})", i, k + 1);
                    prop_assert!(d.p[(k, i)] >= c * (1.0 - 1e-12));
                } else {
                    prop_assert_eq!(f, d.f[(k - 1, i)] + c);
                    prop_assert_eq!(d.p[(k, i)], 0.0);
                }
            }
        }
    }

    #[test]
    fn j1_is_zero_iff_every_period_is_within_its_bound((sc, plan) in scenario_and_walk()) {
        let inst = &sc.instance;
        let d = evaluate_dense(inst, &plan);
        let periods_ok = (0..inst.task_count)
            .all(|i| d.periods[i].iter().all(|&p| p <= inst.periods[i]));
        let tails_ok = (0..inst.task_count).all(|i| d.tails[i] <= inst.periods[i]);
        let paper = costs(&with_reading(inst, Reading::Paper), &plan).j1;
        let tail = costs(&with_reading(inst, Reading::WithTail), &plan).j1;
        prop_assert_eq!(paper == 0.0, periods_ok);
        prop_assert_eq!(tail == 0.0, periods_ok && tails_ok);
        prop_assert_eq!(d.j1_paper == 0.0, periods_ok);
        prop_assert_eq!(d.j1_with_tail == 0.0, periods_ok && tails_ok);
        prop_assert!(tail >= paper);
    }

    #[test]
    fn entropies_lie_between_zero_and_ln_len((sc, plan) in scenario_and_walk()) {
        let inst = &sc.instance;
        let d = evaluate_dense(inst, &plan);
        let fast = evaluate(inst, &plan);
        for i in 0..inst.task_count {
            let len = d.periods[i].len().max(1) as f64;
            for h in [d.entropies[i], fast.per_node[i].entropy] {
                prop_assert!(h >= 0.0, "H_{} = {}", i, h);
                prop_assert!(h <= len.ln() + 1e-12, "H_{} = {} > ln {}", i, h, len);
            }
        }
        prop_assert!(fast.costs.j2 >= 0.0);
    }

    #[test]
    fn random_walks_pass_motion_start_and_length((sc, plan) in scenario_and_walk()) {
        let r = check(&sc.instance, &plan);
        for c in [Constraint::OnePosition, Constraint::Start, Constraint::Motion] {
            prop_assert_eq!(r.count(c), 0, "{:?}", r.violations);
        }
        let dense = dense_violations(&sc.instance, &plan);
        for c in [Constraint::OnePosition, Constraint::Start, Constraint::Motion] {
            prop_assert!(keys(&dense, c).is_empty(), "{:?}", dense);
        }
    }

    #[test]
    fn teleport_breaks_6_at_its_step((sc, mut plan) in scenario_and_walk(), pick in any::<u64>()) {
        let inst = &sc.instance;
        let mut rng = SplitMix64::new(pick);
        let m = rng.below(plan.paths.len());
        let k0 = rng.between(1, inst.horizon - 1);
        let prev = plan.paths[m][k0 - 1];
        let far: Vec<u32> = (0..inst.node_count() as u32)
            .filter(|&v| v != prev && !inst.adjacency.contains(prev, v))
            .collect();
        prop_assume!(!far.is_empty());
        plan.paths[m][k0] = *rng.pick(&far);
        let r = check(inst, &plan);
        prop_assert!(has(&r.violations, Constraint::Motion, k0 + 1, Some(m + 1)), "{:?}", r.violations);
        prop_assert!(!r.violations.iter().any(|v| v.constraint == Constraint::Motion && v.step.unwrap() < k0 + 1));
        prop_assert!(has(&dense_violations(inst, &plan), Constraint::Motion, k0 + 1, Some(m + 1)));
    }

    #[test]
    fn staying_breaks_6_at_its_step((sc, mut plan) in scenario_and_walk(), pick in any::<u64>()) {
        let inst = &sc.instance;
        let mut rng = SplitMix64::new(pick);
        let m = rng.below(plan.paths.len());
        let k0 = rng.between(1, inst.horizon - 1);
        plan.paths[m][k0] = plan.paths[m][k0 - 1];
        let r = check(inst, &plan);
        prop_assert!(has(&r.violations, Constraint::Motion, k0 + 1, Some(m + 1)), "{:?}", r.violations);
        prop_assert!(!r.violations.iter().any(|v| v.constraint == Constraint::Motion && v.step.unwrap() < k0 + 1));
        prop_assert!(has(&dense_violations(inst, &plan), Constraint::Motion, k0 + 1, Some(m + 1)));
    }

    #[test]
    fn turning_on_a_virtual_node_breaks_6((sc, mut plan) in scenario_and_walk(), pick in any::<u64>()) {
        let inst = &sc.instance;
        let mut rng = SplitMix64::new(pick);
        let m = rng.below(plan.paths.len());
        // Steps k0 (0-based, 1 <= k0 <= K - 2) where UAV m is on a virtual node.
        let on_virtual: Vec<usize> = (1..inst.horizon - 1)
            .filter(|&k0| !inst.is_task(plan.paths[m][k0]))
            .collect();
        prop_assume!(!on_virtual.is_empty());
        let k0 = *rng.pick(&on_virtual);
        plan.paths[m][k0 + 1] = plan.paths[m][k0 - 1];
        let r = check(inst, &plan);
        prop_assert!(has(&r.violations, Constraint::Motion, k0 + 2, Some(m + 1)), "{:?}", r.violations);
        prop_assert!(!r.violations.iter().any(|v| v.constraint == Constraint::Motion && v.step.unwrap() < k0 + 2));
        prop_assert!(has(&dense_violations(inst, &plan), Constraint::Motion, k0 + 2, Some(m + 1)));
    }

    #[test]
    fn two_uavs_on_one_node_break_2((sc, mut plan) in scenario_and_walk(), pick in any::<u64>()) {
        let inst = &sc.instance;
        prop_assume!(plan.paths.len() >= 2);
        let mut rng = SplitMix64::new(pick);
        let a = rng.below(plan.paths.len());
        let b = (a + 1 + rng.below(plan.paths.len() - 1)) % plan.paths.len();
        let k0 = rng.between(1, inst.horizon - 1);
        plan.paths[b][k0] = plan.paths[a][k0];
        let r = check(inst, &plan);
        prop_assert!(has(&r.violations, Constraint::OneUavPerNode, k0 + 1, Some(a.max(b) + 1)), "{:?}", r.violations);
        prop_assert!(has(&dense_violations(inst, &plan), Constraint::OneUavPerNode, k0 + 1, None));
    }

    #[test]
    fn checker_agrees_with_matrix_form(seed in any::<u64>(), pseed in any::<u64>(), walk in any::<bool>()) {
        let sc = RandomScenario::from_seed(seed);
        let inst = &sc.instance;
        let plan = if walk { random_walk(&sc, pseed) } else { random_positions(inst, pseed) };
        let r = check(inst, &plan);
        let d = dense_violations(inst, &plan);
        // (2): the same steps (the checker names one UAV per extra UAV, the matrix form
        // one node per step).
        prop_assert_eq!(steps(&r.violations, Constraint::OneUavPerNode), steps(&d, Constraint::OneUavPerNode));
        // (3): the same number of uncovered task nodes.
        prop_assert_eq!(r.count(Constraint::Coverage), d.iter().filter(|v| v.constraint == Constraint::Coverage).count());
        // (4), (5), (6): the same (step, UAV) pairs.
        for c in [Constraint::OnePosition, Constraint::Start, Constraint::Motion] {
            prop_assert_eq!(keys(&r.violations, c), keys(&d, c), "constraint {}", c);
        }
    }

    #[test]
    fn swaps_are_the_pairwise_crossings((sc, plan) in scenario_and_walk()) {
        let r = check(&sc.instance, &plan);
        let p = &plan.paths;
        // Every step, those where a node holds two UAVs included (a shared base at k = 1,
        // or a plan that breaks (2)): `swap_from_a_shared_base_is_counted` pins the case
        // that was once missed.
        let mut want = BTreeSet::new();
        for k0 in 0..sc.instance.horizon - 1 {
            for a in 0..p.len() {
                for b in a + 1..p.len() {
                    if p[a][k0] != p[a][k0 + 1] && p[a][k0] == p[b][k0 + 1] && p[a][k0 + 1] == p[b][k0] {
                        want.insert((k0 + 1, [a + 1, b + 1]));
                    }
                }
            }
        }
        let got: BTreeSet<(usize, [usize; 2])> = r
            .swaps
            .iter()
            .map(|s| {
                let mut u = s.uavs;
                u.sort_unstable();
                (s.step, u)
            })
            .collect();
        prop_assert_eq!(got, want);
        for s in &r.swaps {
            let (a, b) = (s.uavs[0] - 1, s.uavs[1] - 1);
            prop_assert_eq!([p[a][s.step - 1], p[a][s.step]], s.nodes);
            prop_assert_eq!([p[b][s.step], p[b][s.step - 1]], s.nodes);
        }
    }

    #[test]
    fn checker_and_matrix_form_agree_on_path_counts_and_lengths(seed in any::<u64>(), pseed in any::<u64>(), how in 0u8..3) {
        let sc = RandomScenario::from_seed(seed);
        let inst = &sc.instance;
        let mut plan = random_walk(&sc, pseed);
        let mut rng = SplitMix64::new(pseed);
        let m = rng.below(plan.paths.len());
        match how {
            0 => { let len = rng.below(inst.horizon); plan.paths[m].truncate(len); }
            1 => { let extra = plan.paths[m].clone(); plan.paths.push(extra); }
            _ => { plan.paths.pop(); }
        }
        let r = check(inst, &plan);
        let d = dense_violations(inst, &plan);
        let uavs = |v: &[Violation]| -> BTreeSet<Option<usize>> {
            v.iter().filter(|v| v.constraint == Constraint::OnePosition).map(|v| v.uav).collect()
        };
        prop_assert!(!uavs(&r.violations).is_empty());
        prop_assert_eq!(uavs(&r.violations), uavs(&d));
    }
}

/// A - B - C on a line, 40 m apart, δ = 40 (no virtual node), c = 5 s.
fn line3(horizon: usize, starts: Vec<u32>) -> Instance {
    let node = |id: &str, x: f64| Node {
        id: id.into(),
        x,
        y: 0.0,
    };
    let e = |a, b| EdgeInput { a, b, length: None };
    let topo = Topology::new(
        vec![node("A", 0.0), node("B", 40.0), node("C", 80.0)],
        &[e(0, 1), e(1, 2)],
    )
    .unwrap();
    let graph = Discretised::new(&topo, 40.0).unwrap();
    Instance::from_discretised(
        "line3",
        &graph,
        vec!["A".into(), "B".into(), "C".into()],
        vec![20.0, 20.0, 20.0],
        5.0,
        horizon,
        starts,
        CostSettings::default(),
    )
}

const A: u32 = 0;
const B: u32 = 1;
const C: u32 = 2;

/// Regression (fixed): swap detection once kept one departure per node and step, so where
/// two UAVs leave one node at one step (always possible at k = 1 from a shared base, which
/// (2) allows) the later UAV hid the earlier one and a swap with the earlier one was
/// missed. The checker now lists every departure of a node. Here UAVs 2 and 3 share base
/// B; UAV 2 flies B -> A while UAV 1 flies A -> B on the same segment between steps 1 and
/// 2. The plan is otherwise feasible.
#[test]

fn swap_from_a_shared_base_is_counted() {
    let inst = line3(2, vec![A, B, B]);
    let plan = Plan::new(vec![vec![A, B], vec![B, A], vec![B, C]]);
    let r = check(&inst, &plan);
    assert!(r.violations.is_empty(), "{:?}", r.violations);
    assert_eq!(
        r.swaps.len(),
        1,
        "the A-B crossing of UAVs 1 and 2: {:?}",
        r.swaps
    );
    assert_eq!(r.swaps[0].step, 1);
}

/// The same crossing is found when the order of the two base UAVs is reversed (the old
/// bug depended on UAV order).
#[test]
fn swap_from_a_shared_base_found_in_the_other_order() {
    let inst = line3(2, vec![A, B, B]);
    let plan = Plan::new(vec![vec![A, B], vec![B, C], vec![B, A]]);
    let r = check(&inst, &plan);
    assert!(r.violations.is_empty(), "{:?}", r.violations);
    assert_eq!(r.swaps.len(), 1, "{:?}", r.swaps);
}

/// Regression (fixed; plans that break (4)): `check` once judged (2), (3) and swaps, and
/// the evaluator fed visits, only over the length of the *shortest* path, while the tails
/// used `instance.horizon`. With UAV 1's path cut to one step, task node B was reported as
/// never visited although UAV 2 is there at steps 2 and 4, and every visit after step 1
/// was ignored (visits [1, 0, 1] instead of [2, 2, 1]). The literal form judges every step
/// k = 1..K of every path, and so does the checker now.
#[test]

fn ragged_paths_are_judged_over_all_k_steps() {
    let inst = line3(4, vec![A, C]);
    let plan = Plan::new(vec![vec![A], vec![C, B, A, B]]);
    let r = check(&inst, &plan);
    let d = dense_violations(&inst, &plan);
    assert!(r.count(Constraint::OnePosition) > 0);
    assert_eq!(
        r.count(Constraint::Coverage),
        d.iter()
            .filter(|v| v.constraint == Constraint::Coverage)
            .count(),
        "checker: {:?}",
        r.violations
    );
    let fast = evaluate(&inst, &plan);
    let dense = evaluate_dense(&inst, &plan);
    let visits: Vec<u32> = fast.per_node.iter().map(|s| s.visits).collect();
    assert_eq!(visits, dense.visits);
}

/// What the literal form gives for that ragged plan, pinned by hand.
#[test]
fn ragged_paths_in_the_literal_form() {
    let inst = line3(4, vec![A, C]);
    let plan = Plan::new(vec![vec![A], vec![C, B, A, B]]);
    let d = evaluate_dense(&inst, &plan);
    assert_eq!(d.visits, vec![2, 2, 1]);
    assert_eq!(d.periods[0], vec![10.0]);
    assert_eq!(d.periods[1], vec![5.0, 10.0]);
    let v = dense_violations(&inst, &plan);
    let fours: BTreeSet<_> = keys(&v, Constraint::OnePosition);
    assert_eq!(
        fours,
        [(Some(2), Some(1)), (Some(3), Some(1)), (Some(4), Some(1))]
            .into_iter()
            .collect()
    );
    assert!(!v.iter().any(|v| v.constraint == Constraint::Coverage));
}

/// A path longer than K: what it holds after step K (a stay, a jump, a node that does not
/// exist) is no position of the plan. The checker reports the length once under (4) and
/// judges (4) and (6) over steps 1..=K only, as the literal form does.
#[test]
fn long_paths_are_judged_up_to_step_k() {
    let inst = line3(3, vec![A, C]);
    let plan = Plan::new(vec![vec![A, B, C, C, A, 99], vec![C, B, A]]);
    let r = check(&inst, &plan);
    let d = dense_violations(&inst, &plan);
    assert_eq!(r.count(Constraint::Motion), 0, "{:?}", r.violations);
    assert_eq!(
        keys(&r.violations, Constraint::Motion),
        keys(&d, Constraint::Motion)
    );
    // Exactly one (4): the path's length, with no step; node 99 after K is not judged.
    assert_eq!(
        keys(&r.violations, Constraint::OnePosition),
        [(None, Some(1))].into_iter().collect()
    );
    assert!(
        keys(&d, Constraint::OnePosition)
            .iter()
            .all(|(step, _)| step.is_none_or(|s| s <= 3)),
        "{d:?}"
    );
}

/// The rest of a walk from 1-based step `s` on, as a plan that starts from the state at
/// `s`, and the instance it is on.
fn rest_of(inst: &Instance, plan: &Plan, s: usize) -> (Instance, Plan) {
    let flown = omaco_model::state_at(inst, plan, s).unwrap();
    let mut rest = inst.clone();
    rest.horizon = inst.horizon - s + 1;
    rest.starts = flown.positions.iter().map(|p| p.unwrap()).collect();
    rest.state = Some(flown.state);
    let paths = plan.paths.iter().map(|p| p[s - 1..].to_vec()).collect();
    (rest, Plan::new(paths))
}

proptest! {
    #![proptest_config(omaco_tests::config(128))]

    /// From a flown state, the fast evaluator and the dense oracle still agree, the checker
    /// and the matrix form find the same constraints, and the periods of the rest are the
    /// last periods of the whole walk: the waiting is carried over the seam exactly.
    #[test]
    fn a_state_carries_the_walk_over_the_seam((sc, plan) in scenario_and_walk(), pick in any::<u64>()) {
        let inst = &sc.instance;
        prop_assume!(inst.horizon >= 3);
        let s = 2 + (pick as usize) % (inst.horizon - 2);
        let (rest, rplan) = rest_of(inst, &plan, s);
        assert_agree(&rest, &rplan)?;
        let r = check(&rest, &rplan);
        let d = dense_violations(&rest, &rplan);
        for c in [Constraint::Motion, Constraint::Start, Constraint::Coverage] {
            prop_assert_eq!(keys(&r.violations, c), keys(&d, c), "({}) {:?} vs {:?}", c, r.violations, d);
        }
        // A walk is a walk from any of its steps, mid-edge starts included.
        for c in [Constraint::Motion, Constraint::Start, Constraint::OnePosition] {
            prop_assert_eq!(r.count(c), 0, "{:?}", r.violations);
        }
        let whole = evaluate(inst, &plan);
        let part = evaluate(&rest, &rplan);
        for i in 0..inst.task_count {
            let all = &whole.per_node[i].periods;
            let after = &part.per_node[i].periods;
            prop_assert!(after.len() <= all.len());
            for (a, b) in all[all.len() - after.len()..].iter().zip(after) {
                prop_assert!(close(*a, *b), "node {}: {} vs {}", i, a, b);
            }
            prop_assert!(close(whole.per_node[i].tail, part.per_node[i].tail));
        }
    }

    /// A UAV cut short (a span ending before K) is read as flying its span only: the
    /// checker finds no (4) violation, the dense oracle agrees, and its visits after the
    /// cut count for nothing.
    #[test]
    fn spans_cut_a_path_short_consistently((sc, mut plan) in scenario_and_walk(), pick in any::<u64>()) {
        let mut inst = sc.instance.clone();
        prop_assume!(inst.horizon >= 2);
        let m = (pick as usize) % plan.paths.len();
        let last = 1 + (pick as usize >> 8) % inst.horizon;
        plan.paths[m].truncate(last);
        inst.spans = Some(
            (0..plan.paths.len())
                .map(|u| omaco_model::Span { first: 1, last: if u == m { last } else { inst.horizon } })
                .collect(),
        );
        assert_agree(&inst, &plan)?;
        let r = check(&inst, &plan);
        prop_assert_eq!(r.count(Constraint::OnePosition), 0, "{:?}", r.violations);
        let d = dense_violations(&inst, &plan);
        prop_assert_eq!(
            d.iter().filter(|v| v.constraint == Constraint::OnePosition).count(),
            0
        );
    }
}

/// The instance as a loop plan's (`HorizonMode::Loop`: periods read across the wrap).
fn as_loop(instance: &Instance) -> Instance {
    let mut i = instance.clone();
    i.cost.mode = HorizonMode::Loop;
    i
}

proptest! {
    #![proptest_config(omaco_tests::config(256))]

    /// The wrap reading of J1, H, J2 and J (the evaluator's cyclic gaps) is the literal
    /// one: the lap flown twice from a cold start, its second lap's periods.
    #[test]
    fn fast_and_dense_evaluators_agree_on_loops((sc, plan) in scenario_and_walk(), pseed in any::<u64>(), walk in any::<bool>()) {
        let inst = as_loop(&sc.instance);
        let plan = if walk { plan } else { random_positions(&inst, pseed) };
        assert_agree(&inst, &plan)?;
    }

    /// The checker and the matrix form read a loop's wrap alike: the move from step K to
    /// step 1, reported at step K + 1, and no common base at step 1.
    #[test]
    fn checker_agrees_with_matrix_form_on_loops(seed in any::<u64>(), pseed in any::<u64>(), walk in any::<bool>()) {
        let sc = RandomScenario::from_seed(seed);
        let inst = as_loop(&sc.instance);
        let plan = if walk { random_walk(&sc, pseed) } else { random_positions(&inst, pseed) };
        let r = check(&inst, &plan);
        let d = dense_violations(&inst, &plan);
        prop_assert_eq!(steps(&r.violations, Constraint::OneUavPerNode), steps(&d, Constraint::OneUavPerNode));
        prop_assert_eq!(r.count(Constraint::Coverage), d.iter().filter(|v| v.constraint == Constraint::Coverage).count());
        for c in [Constraint::OnePosition, Constraint::Start, Constraint::Motion] {
            prop_assert_eq!(keys(&r.violations, c), keys(&d, c), "constraint {}", c);
        }
    }

    /// Three laps flown back to back, evaluated as one plan of 3K steps from a cold start:
    /// its periods after the first lap are the loop's, twice, so J1 is the loop's whenever
    /// the lap visits every node (a cold first period is never longer than the wrap's).
    #[test]
    fn three_laps_read_as_one_plan_have_the_loops_periods((sc, plan) in scenario_and_walk()) {
        let inst = as_loop(&sc.instance);
        let k = inst.horizon;
        let mut long = sc.instance.clone();
        long.horizon = 3 * k;
        let laps = Plan::new(plan.paths.iter().map(|p| p.repeat(3)).collect());
        let looped = evaluate(&inst, &plan);
        let once = evaluate_dense(&long, &laps);
        for i in 0..inst.task_count {
            let mut after: Vec<u64> = (k..3 * k)
                .map(|k0| once.p[(k0, i)])
                .filter(|&p| p > 0.0)
                .map(|p| (p / inst.step_seconds).round() as u64)
                .collect();
            let mut want: Vec<u64> = looped.per_node[i]
                .periods
                .iter()
                .chain(&looped.per_node[i].periods)
                .map(|p| (p / inst.step_seconds).round() as u64)
                .collect();
            after.sort_unstable();
            want.sort_unstable();
            prop_assert_eq!(after, want, "node {}", i);
        }
        if looped.per_node.iter().all(|s| s.visits > 0) {
            prop_assert!(close(costs(&long, &laps).j1, looped.costs.j1));
        }
    }
}

/// Random task spans (a node added at `first`, removed after `last`; about half the nodes
/// keep the whole horizon), with a random state on top at times.
fn with_task_spans(instance: &Instance, seed: u64) -> Instance {
    let mut rng = SplitMix64::new(seed);
    let mut inst = instance.clone();
    let k = inst.horizon;
    inst.task_spans = Some(
        (0..inst.task_count)
            .map(|_| {
                let first = if rng.chance(0.5) {
                    1
                } else {
                    rng.between(1, k)
                };
                let last = if rng.chance(0.5) {
                    k
                } else {
                    rng.between(first, k)
                };
                omaco_model::Span { first, last }
            })
            .collect(),
    );
    if rng.chance(0.3) {
        inst.state = Some(omaco_model::State {
            waiting_steps: (0..inst.task_count)
                .map(|_| rng.chance(0.8).then(|| rng.below(50) as u32))
                .collect(),
            previous: vec![None; inst.uav_count()],
        });
    }
    inst
}

proptest! {
    #![proptest_config(omaco_tests::config(256))]

    /// Task spans (nodes added or removed mid-horizon): the fast evaluator and the dense
    /// oracle agree term by term, and the checker's (3) is the matrix form's.
    #[test]
    fn task_spans_agree_with_the_dense_oracle(seed in any::<u64>(), pseed in any::<u64>(), sseed in any::<u64>(), walk in any::<bool>()) {
        let sc = RandomScenario::from_seed(seed);
        let inst = with_task_spans(&sc.instance, sseed);
        let plan = if walk { random_walk(&sc, pseed) } else { random_positions(&inst, pseed) };
        assert_agree(&inst, &plan)?;
        let r = check(&inst, &plan);
        let d = dense_violations(&inst, &plan);
        prop_assert_eq!(
            r.count(Constraint::Coverage),
            d.iter().filter(|v| v.constraint == Constraint::Coverage).count()
        );
    }

    /// A node's periods over a span are those of the plan cut to that span and started
    /// cold at its first step: visits outside count for nothing, the first one inside
    /// ends a period measured from the span's first step.
    #[test]
    fn a_task_span_is_a_cold_start_at_its_first_step((sc, plan) in scenario_and_walk(), sseed in any::<u64>()) {
        let inst = with_task_spans(&sc.instance, sseed);
        prop_assume!(inst.state.is_none());
        let e = evaluate(&inst, &plan);
        let c = inst.step_seconds;
        for i in 0..inst.task_count {
            let (lo, hi) = inst.task_span(i);
            let steps: Vec<usize> = (lo..hi)
                .filter(|&k0| plan.paths.iter().any(|p| p.get(k0) == Some(&(i as u32))))
                .collect();
            let mut want = Vec::new();
            let mut prev = lo;
            for &k0 in &steps {
                if k0 > prev || (k0 > lo && k0 == prev) {
                    want.push((k0 - prev) as f64 * c);
                }
                prev = k0;
            }
            prop_assert_eq!(e.per_node[i].visits as usize, steps.len());
            prop_assert_eq!(e.per_node[i].periods.len(), want.len(), "node {}", i);
            for (a, b) in e.per_node[i].periods.iter().zip(&want) {
                prop_assert!(close(*a, *b), "node {}: {} vs {}", i, a, b);
            }
            let covered = !steps.is_empty();
            let required = hi >= inst.horizon;
            prop_assert_eq!(e.unvisited().contains(&i), !covered && required);
        }
    }
}

#[test]
fn full_task_spans_are_the_cold_start() {
    let sc = RandomScenario::from_seed(11);
    let plan = random_walk(&sc, 3);
    let mut inst = sc.instance.clone();
    inst.task_spans = Some(vec![
        omaco_model::Span {
            first: 1,
            last: inst.horizon
        };
        inst.task_count
    ]);
    assert_eq!(evaluate(&inst, &plan), evaluate(&sc.instance, &plan));
    assert_eq!(check(&inst, &plan), check(&sc.instance, &plan));
}
