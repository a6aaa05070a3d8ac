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
        for planner in ["omaco", "aco"] {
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
