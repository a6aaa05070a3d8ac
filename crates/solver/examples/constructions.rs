//! OMACO constructions one at a time on a scenario file, on one thread: the time of each,
//! its decisions and repairs, and the time per decision (`docs/performance.md`: where a
//! large site's time goes). The scale sites come from `omaco-repro`'s `dump_site`. A site
//! of `LOCALITY_FROM` task nodes or more is numbered along the curve as the planner numbers
//! it (`omaco_solver::locality`), unless the third argument is `own`.
//! `cargo run --release -p omaco-solver --example constructions SCENARIO.toml [ANTS] [own]`.

use std::time::Instant;

use omaco_solver::colony::ColonyRun;
use omaco_solver::locality::{LOCALITY_FROM, Renumbered};
use omaco_solver::{Colony, ColonyConfig};

mod common;

fn main() {
    let mut args = std::env::args().skip(1);
    let scenario = common::scenario(args.next(), "constructions SCENARIO.toml [ANTS] [own]");
    let ants: usize = args.next().and_then(|s| s.parse().ok()).unwrap_or(3);
    let own = args.next().is_some_and(|a| a == "own");
    let mut problem = scenario.problem().expect("a valid scenario");
    if !own && problem.graph.task_count() >= LOCALITY_FROM {
        let order = problem.graph.locality_order();
        if let Some(copy) = Renumbered::new(&problem, &order) {
            problem = copy.problem;
        }
    }
    let planner = Colony::new(ColonyConfig::omaco());
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .expect("a thread pool");
    pool.install(|| {
        let mut run = ColonyRun::new(&planner, &problem, 1).expect("a colony run");
        for z in 0..ants {
            let t = Instant::now();
            let costs = run.construct_one(z);
            let ms = t.elapsed().as_secs_f64() * 1e3;
            // The stats after the timing: reading the builder writes its paths.
            let s = run.builder(z).stats();
            println!(
                "ant {z}: {ms:.1} ms, J {:.4}, {} decisions ({:.1} ns each), {} repairs, {} forced",
                costs.j,
                s.decisions,
                ms * 1e6 / s.decisions.max(1) as f64,
                s.repairs,
                s.forced
            );
        }
    });
}
