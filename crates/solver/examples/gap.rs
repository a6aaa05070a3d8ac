//! One construction alone against one inside an iteration (`docs/performance.md`): the
//! same ant again and again, a new ant (a new random stream) each time, and the ants of
//! whole iterations, in µs per construction on one thread.
//! `cargo run --release -p omaco-solver --example gap [same|new|iterations|all] [REPS]`;
//! one mode at a time under callgrind counts its instructions alone.

use std::time::Instant;

use omaco_model::Scenario;
use omaco_solver::colony::ColonyRun;
use omaco_solver::{Colony, ColonyConfig};

fn main() {
    let mut args = std::env::args().skip(1);
    let mode = args.next().unwrap_or_else(|| "all".into());
    let reps: usize = args.next().and_then(|s| s.parse().ok()).unwrap_or(3000);
    let scenario = Scenario::builtin("paper-complete-10").expect("built-in");
    let problem = scenario.problem().expect("valid");
    let planner = Colony::new(ColonyConfig::omaco());
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    pool.install(|| {
        let mut run = ColonyRun::new(&planner, &problem, 1).unwrap();
        let mut z = 0;
        for round in 0..3 {
            let mut line = format!("round {round}:");
            if mode == "same" || mode == "all" {
                let t = Instant::now();
                for _ in 0..reps {
                    std::hint::black_box(run.construct_one(0));
                }
                let us = t.elapsed().as_secs_f64() * 1e6 / reps as f64;
                line += &format!(" same ant {us:.2} µs");
            }
            if mode == "new" || mode == "all" {
                let t = Instant::now();
                for _ in 0..reps {
                    z += 1;
                    std::hint::black_box(run.construct_one(z));
                }
                let us = t.elapsed().as_secs_f64() * 1e6 / reps as f64;
                line += &format!(" new ant {us:.2} µs");
            }
            if mode == "iterations" || mode == "all" {
                let t = Instant::now();
                for _ in 0..reps / 15 {
                    std::hint::black_box(run.iterate());
                }
                let us = t.elapsed().as_secs_f64() * 1e6 / (reps / 15 * 15) as f64;
                line += &format!(" in iterations {us:.2} µs");
            }
            println!("{line}");
        }
    });
}
