//! Solves both paper scenarios with OMACO and classic ACO and prints the costs.
//! `cargo run --release -p omaco-solver --example paper [SEED]`

use omaco_model::{Scenario, check};
use omaco_solver::{Silent, by_name};

fn main() {
    let seed = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(1);
    for name in Scenario::builtin_names() {
        let scenario = Scenario::builtin(name).expect("built-in");
        let problem = scenario.problem().expect("valid");
        for planner in ["omaco", "aco"] {
            let p = by_name(planner, &scenario.solver).expect("known planner");
            let t = std::time::Instant::now();
            let out = p.plan(&problem, seed, &mut Silent).expect("plans");
            let dt = t.elapsed();
            let eval = omaco_model::evaluate(&problem.instance, &out.plan);
            let visits: u32 = eval.per_node.iter().map(|s| s.visits).sum();
            let report = check(&problem.instance, &out.plan);
            println!(
                "{name:22} {planner:6} J1 {:.3} J2 {:.3} J {:.3} minH {:.3} visits {visits} best@{} forced {} violations {} swaps {} in {:.1?}",
                out.costs.j1,
                out.costs.j2,
                out.costs.j,
                out.costs.min_entropy,
                out.history.best_iteration,
                out.history.forced_in_plan,
                report.total(),
                report.swap_count(),
                dt
            );
        }
    }
}
