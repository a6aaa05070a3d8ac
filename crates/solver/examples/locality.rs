//! What planning in locality order (`omaco_solver::locality`) gains on a scenario file:
//! an OMACO run (Z 4, N_c 3, one thread) in the site's own numbering and in the curve's,
//! alternated three times, the fastest of the 90 runs each, and the copy alone (the fastest
//! of 30). `LOCALITY_FROM` comes from it.
//! `cargo run --release -p omaco-solver --example locality SCENARIO.toml`.

use std::time::Instant;

use omaco_solver::locality::Renumbered;
use omaco_solver::{Colony, ColonyConfig, Silent};

mod common;

fn main() {
    let scenario = common::scenario(std::env::args().nth(1), "locality SCENARIO.toml");
    let problem = scenario.problem().expect("a valid scenario");
    let mut config = ColonyConfig::omaco();
    config.params.ants = 4;
    config.params.iterations = 3;
    let planner = Colony::new(config);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .expect("a thread pool");
    let order = problem.graph.locality_order();
    let fastest = |f: &mut dyn FnMut(u64)| {
        let mut best = f64::INFINITY;
        for i in 0..30 {
            let t = Instant::now();
            f(i + 1);
            best = best.min(t.elapsed().as_secs_f64() * 1e3);
        }
        best
    };
    pool.install(|| {
        let (mut own, mut curve) = (f64::INFINITY, f64::INFINITY);
        // Alternated, so that a slower phase of the machine hits both alike.
        for _ in 0..3 {
            own = own.min(fastest(&mut |s| {
                planner.plan_numbered(&problem, None, s, &mut Silent).expect("plans");
            }));
            curve = curve.min(fastest(&mut |s| {
                (planner.plan_numbered(&problem, Some(&order), s, &mut Silent)).expect("plans");
            }));
        }
        let copy = fastest(&mut |_| {
            Renumbered::new(&problem, &order).expect("a copy");
        });
        println!(
            "{} task nodes: own numbering {own:.2} ms, curve {curve:.2} ms ({:+.1} %), the copy alone {copy:.2} ms",
            problem.graph.task_count(),
            (curve / own - 1.0) * 100.0
        );
    });
}
