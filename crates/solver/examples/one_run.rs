//! Full Table 1 runs on paper-complete-10, on one thread unless told, for profiling and
//! for the two-thread speed-up:
//! `cargo run --release -p omaco-solver --example one_run [PLANNER] [REPEATS] [THREADS]`.

use omaco_model::Scenario;
use omaco_solver::{Silent, by_name};

fn main() {
    let mut args = std::env::args().skip(1);
    let planner = args.next().unwrap_or_else(|| "omaco".into());
    let repeats: usize = args.next().and_then(|s| s.parse().ok()).unwrap_or(1);
    let threads: usize = args.next().and_then(|s| s.parse().ok()).unwrap_or(1);
    let scenario = Scenario::builtin("paper-complete-10").expect("built-in");
    let problem = scenario.problem().expect("valid");
    let p = by_name(&planner, &scenario.solver).expect("known planner");
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    let mut j = 0.0;
    // The fastest run as well as the mean: on a loaded machine the minimum is the figure
    // that other work disturbs least.
    let mut fastest = f64::INFINITY;
    let t = std::time::Instant::now();
    for seed in 0..repeats as u64 {
        let started = std::time::Instant::now();
        j += pool.install(|| p.plan(&problem, seed + 1, &mut Silent).unwrap().costs.j);
        fastest = fastest.min(started.elapsed().as_secs_f64() * 1e3);
    }
    println!(
        "{planner}: {repeats} runs on {threads} thread(s), mean J {:.4}, {:.2} ms per run, fastest {fastest:.2} ms",
        j / repeats as f64,
        t.elapsed().as_secs_f64() * 1e3 / repeats as f64
    );
}
