//! A whole OMACO run on a scenario file, as `cargo xtask bench` runs its scale cases but
//! without regenerating the site (the scale sites come from `omaco-repro`'s `dump_site`):
//! the wall time of the solve, the plan's fingerprint (`Plan::fingerprint`) and what the
//! model's checker finds, so that two builds can be compared for speed and for the same
//! plan.
//! `cargo run --release -p omaco-solver --example scale_run SCENARIO.toml [Z] [N_C] [THREADS]`.

use std::time::Instant;

use omaco_solver::{Colony, ColonyConfig, Planner, Silent};

mod common;

fn main() {
    let mut args = std::env::args().skip(1);
    let usage = "scale_run SCENARIO.toml [Z] [N_C] [THREADS]";
    let scenario = common::scenario(args.next(), usage);
    let mut num = |default: usize| args.next().and_then(|s| s.parse().ok()).unwrap_or(default);
    let (ants, iterations, threads) = (num(8), num(20), num(2));
    let problem = scenario.problem().expect("a valid scenario");
    let mut config = ColonyConfig::omaco();
    config.params.ants = ants;
    config.params.iterations = iterations;
    let planner = Colony::new(config);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .expect("a thread pool");
    let t = Instant::now();
    let out = pool
        .install(|| planner.plan(&problem, 1, &mut Silent))
        .expect("a plan");
    let wall = t.elapsed().as_secs_f64();
    // The model's checker, as `xtask bench-child` runs it: a plan that breaks a constraint
    // says so beside its time.
    let report = omaco_model::check(&problem.instance, &out.plan);
    println!(
        "Z {ants}, N_c {iterations}, {threads} thread(s): {wall:.2} s, J {:.6}, plan {:016x}, \
         {} violation(s) listed, {} forced move(s)",
        out.costs.j,
        out.plan.fingerprint(),
        report.violations.len(),
        out.history.forced_in_plan
    );
}
