//! The same seed gives the same plan on any number of threads: OMACO and classic ACO on a
//! paper scenario and on a generated site, on 1, 2 and 3 threads. Fifteen ants do not
//! split evenly over 2 or 3 threads, so the threads take different numbers of ants, and
//! which thread builds which ant changes from run to run.

use omaco_model::{Problem, Scenario, SolverTable, check};
use omaco_repro::generate::{Kind, Spec, generate};
use omaco_solver::{Outcome, Silent, by_name};

fn plan_on(threads: usize, problem: &Problem, planner: &str, solver: &SolverTable) -> Outcome {
    let table = SolverTable {
        ants: Some(15),
        iterations: Some(25),
        ..solver.clone()
    };
    let p = by_name(planner, &table).expect("known planner");
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .expect("a thread pool")
        .install(|| p.plan(problem, 11, &mut Silent).expect("plans"))
}

fn check_scenario(s: &Scenario) {
    let problem = s.problem().expect("valid scenario");
    for planner in ["omaco", "aco"] {
        let one = plan_on(1, &problem, planner, &s.solver);
        assert!(
            check(&problem.instance, &one.plan).is_feasible(),
            "{planner} on {}: the checker refuses the plan",
            s.name
        );
        for threads in [2, 3] {
            let many = plan_on(threads, &problem, planner, &s.solver);
            // Paths, costs (to the bit) and the whole history.
            assert_eq!(
                one, many,
                "{planner} on {}: 1 and {threads} threads differ",
                s.name
            );
        }
    }
}

#[test]
fn a_paper_scenario_plans_the_same_on_one_two_and_three_threads() {
    check_scenario(&Scenario::builtin("paper-complete-10").expect("built-in scenario"));
}

#[test]
fn a_generated_site_plans_the_same_on_one_two_and_three_threads() {
    let site = generate(&Spec::new(Kind::Geometric, 30, 4, 400, 7)).expect("a site");
    check_scenario(&site);
}
