//! A whole OMACO run on a scenario file, as `cargo xtask bench` runs its scale cases but
//! without regenerating the site (the scale sites come from `omaco-repro`'s `dump_site`):
//! the wall time of the solve and a fingerprint of the plan, so that two builds can be
//! compared for speed and for the same plan.
//! `cargo run --release -p omaco-solver --example scale_run SCENARIO.toml [Z] [N_C] [THREADS]`.

use std::time::Instant;

use omaco_model::Scenario;
use omaco_solver::{Colony, ColonyConfig, Planner, Silent};

fn main() {
    let mut args = std::env::args().skip(1);
    let Some(path) = args.next() else {
        eprintln!("usage: scale_run SCENARIO.toml [Z] [N_C] [THREADS]");
        std::process::exit(2);
    };
    let mut num = |default: usize| args.next().and_then(|s| s.parse().ok()).unwrap_or(default);
    let (ants, iterations, threads) = (num(8), num(20), num(2));
    let scenario = match Scenario::from_path(std::path::Path::new(&path)) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("{e}");
            std::process::exit(2);
        }
    };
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
    // FNV-1a over the paths, as `xtask bench-child` prints it.
    let mut h = 0xcbf29ce484222325u64;
    for p in &out.plan.paths {
        for &v in p {
            h = (h ^ v as u64).wrapping_mul(0x100000001b3);
        }
        h = (h ^ 0xff).wrapping_mul(0x100000001b3);
    }
    println!(
        "Z {ants}, N_c {iterations}, {threads} thread(s): {wall:.2} s, J {:.6}, plan {h:016x}",
        out.costs.j
    );
}
