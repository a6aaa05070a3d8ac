//! One full Table 1 OMACO run on paper-complete-10 on one thread, for profiling:
//! `cargo run --release -p omaco-solver --example one_run [PLANNER] [REPEATS]`.

use omaco_model::Scenario;
use omaco_solver::{Silent, by_name};

fn main() {
    let mut args = std::env::args().skip(1);
    let planner = args.next().unwrap_or_else(|| "omaco".into());
    let repeats: usize = args.next().and_then(|s| s.parse().ok()).unwrap_or(1);
    let scenario = Scenario::builtin("paper-complete-10").expect("built-in");
    let problem = scenario.problem().expect("valid");
    let p = by_name(&planner, &scenario.solver).expect("known planner");
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let t = std::time::Instant::now();
    let mut j = 0.0;
    for seed in 0..repeats as u64 {
        j += pool.install(|| p.plan(&problem, seed + 1, &mut Silent).unwrap().costs.j);
    }
    println!(
        "{planner}: {repeats} runs, mean J {:.4}, {:.2} ms per run",
        j / repeats as f64,
        t.elapsed().as_secs_f64() * 1e3 / repeats as f64
    );
}
