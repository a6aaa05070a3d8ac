//! The speed-up of a Table 1 run on paper-complete-10 on more threads, measured per
//! iteration so that a loaded machine can still give it:
//! `cargo run --release -p omaco-solver --example speedup [PLANNER] [SEEDS] [REPEATS] [THREADS]`.
//!
//! Every seed is run REPEATS times on one thread and on THREADS (default 2), interleaved.
//! The same seed makes the same ants at any thread count, so iteration i of seed s is the
//! same work on both; the fastest of its repeats is the one that other processes
//! disturbed least. The figure is the median over (seed, iteration) of the ratio of those
//! fastest times, beside the fastest whole runs.

use std::time::Instant;

use omaco_model::Scenario;
use omaco_solver::{Observer, by_name};

/// Records when each iteration ends.
struct Clock {
    last: Instant,
    times: Vec<f64>,
}

impl Observer for Clock {
    fn on_iteration(&mut self, _iteration: usize, _total: usize, _best_j: f64) {
        let now = Instant::now();
        self.times.push((now - self.last).as_secs_f64() * 1e6);
        self.last = now;
    }
}

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    let mut args = std::env::args().skip(1);
    let planner = args.next().unwrap_or_else(|| "omaco".into());
    let mut num =
        |default: usize| -> usize { args.next().and_then(|s| s.parse().ok()).unwrap_or(default) };
    let (seeds, repeats, threads) = (num(4), num(5), num(2));
    let scenario = Scenario::builtin("paper-complete-10").expect("built-in");
    let problem = scenario.problem().expect("valid");
    let p = by_name(&planner, &scenario.solver).expect("known planner");
    let pools = [1, threads].map(|t| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(t)
            .build()
            .unwrap()
    });
    // [pool][seed][iteration]: the fastest time of that iteration; [pool]: fastest runs.
    let mut fastest: [Vec<Vec<f64>>; 2] = Default::default();
    let mut runs = [f64::INFINITY; 2];
    for seed in 1..=seeds as u64 {
        for f in &mut fastest {
            f.push(Vec::new());
        }
        for _ in 0..repeats {
            for (k, pool) in pools.iter().enumerate() {
                let mut clock = Clock {
                    last: Instant::now(),
                    times: Vec::new(),
                };
                let start = clock.last;
                pool.install(|| p.plan(&problem, seed, &mut clock).unwrap());
                runs[k] = runs[k].min(start.elapsed().as_secs_f64() * 1e3);
                let best = fastest[k].last_mut().unwrap();
                best.resize(clock.times.len(), f64::INFINITY);
                for (b, t) in best.iter_mut().zip(&clock.times) {
                    *b = b.min(*t);
                }
            }
        }
    }
    // The first iteration also holds the run's set-up (and the crew's start): left out.
    let per_iteration = |k: usize| -> Vec<f64> {
        fastest[k]
            .iter()
            .flat_map(|s| s.iter().skip(1).copied())
            .collect()
    };
    let (mut one, mut many) = (per_iteration(0), per_iteration(1));
    let mut ratios: Vec<f64> = one.iter().zip(&many).map(|(a, b)| a / b).collect();
    println!(
        "{planner}, {seeds} seeds x {repeats} repeats: per iteration (fastest of the repeats, median) \
         {:.1} us on 1 thread, {:.1} us on {threads}: speed-up {:.2}x (median of the ratios); \
         fastest whole runs {:.2} ms and {:.2} ms: {:.2}x",
        median(&mut one),
        median(&mut many),
        median(&mut ratios),
        runs[0],
        runs[1],
        runs[0] / runs[1]
    );
}
