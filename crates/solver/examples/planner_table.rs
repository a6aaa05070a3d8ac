//! Regenerates the table of `docs/planners.md`: every planner on paper-complete-10, colonies
//! with 5 ants × 20 iterations, seed 1 and the means over seeds 1–8.
//! `cargo run --release -p omaco-solver --example planner_table`

use omaco_model::{Scenario, SolverTable};
use omaco_solver::{Silent, by_name, names};

fn main() {
    let s = Scenario::builtin("paper-complete-10").expect("built-in");
    let p = s.problem().expect("valid");
    let table = SolverTable {
        ants: Some(5),
        iterations: Some(20),
        ..s.solver.clone()
    };
    println!(
        "| planner | J1, seed 1 | min H, seed 1 | mean J1, seeds 1–8 | mean min H, seeds 1–8 |"
    );
    println!("|---|---|---|---|---|");
    for name in names() {
        let planner = by_name(name, &table).expect("known");
        let runs: Vec<_> = (1..=8)
            .map(|seed| planner.plan(&p, seed, &mut Silent).expect("plans").costs)
            .collect();
        let mean = |f: &dyn Fn(&omaco_model::Costs) -> f64| {
            runs.iter().map(f).sum::<f64>() / runs.len() as f64
        };
        let label = if name == "omaco" || name == "aco" {
            format!("{name} (5 × 20)")
        } else {
            name.to_string()
        };
        println!(
            "| {label} | {:.3} | {:.3} | {:.3} | {:.3} |",
            runs[0].j1,
            runs[0].min_entropy,
            mean(&|c| c.j1),
            mean(&|c| c.min_entropy)
        );
    }
}
