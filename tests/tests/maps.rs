//! OMACO and classic ACO with Table 1 parameters on both paper scenarios and on every
//! patrolling_sim map: each returned plan passes the model's checker with no violation
//! (and no forced move), from several seeds.

use omaco_model::{Scenario, check};
use omaco_solver::{Silent, by_name};

fn scenarios() -> Vec<Scenario> {
    let mut v: Vec<Scenario> = Scenario::builtin_names()
        .iter()
        .map(|n| Scenario::builtin(n).expect("built-in"))
        .collect();
    v.extend(omaco_repro::reproduce::map_scenarios().expect("maps import"));
    v
}

#[test]
fn colonies_return_clean_plans_on_paper_scenarios_and_maps() {
    let mut failures = Vec::new();
    for s in scenarios() {
        let problem = s.problem().expect("valid");
        for planner in ["omaco", "aco", "omaco-ls"] {
            let p = by_name(planner, &s.solver).expect("known");
            for seed in [1, 2] {
                let out = p.plan(&problem, seed, &mut Silent).expect("plans");
                let r = check(&problem.instance, &out.plan);
                if !r.violations.is_empty() || out.history.forced_in_plan > 0 {
                    failures.push(format!(
                        "{} {planner} seed {seed}: {} violations ({:?}), {} forced",
                        s.name,
                        r.violations.len(),
                        r.violations.first().map(|v| v.detail.clone()),
                        out.history.forced_in_plan
                    ));
                }
            }
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
}

/// On both paper scenarios with Table 1 parameters: OMACO's best J never rises over the
/// iterations, and the same seed gives the same outcome on 1 and 2 threads.
#[test]
fn omaco_on_the_paper_scenarios_is_monotone_and_thread_independent() {
    for name in Scenario::builtin_names() {
        let s = Scenario::builtin(name).expect("built-in");
        let problem = s.problem().expect("valid");
        let p = by_name("omaco", &s.solver).expect("known");
        let run = |threads| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .expect("pool")
                .install(|| p.plan(&problem, 11, &mut Silent).expect("plans"))
        };
        let one = run(1);
        let two = run(2);
        assert_eq!(one, two, "{name}: 1 and 2 threads differ");
        let best = &one.history.best_per_iteration;
        assert_eq!(best.len(), 200);
        for (it, w) in best.windows(2).enumerate() {
            assert!(
                w[1] <= w[0],
                "{name}: best J rose at iteration {}: {:?}",
                it + 2,
                w
            );
        }
        assert_eq!(best[best.len() - 1], one.costs.j);
        assert!(one.history.best_iteration >= 1 && one.history.best_iteration <= 200);
    }
}
