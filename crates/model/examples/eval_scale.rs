//! The evaluator alone on a stream of visits the size of the largest scale case (10,000
//! task nodes, 200 UAVs, K 100,000: about 4.2 M visits per construction), for profilers
//! and for before/after timings of `Evaluator::reset_for`, `visit` and `finish`. Each UAV
//! reaches a seeded random task node every 3 to 6 steps. Run with `--release`:
//!
//! ```text
//! cargo run --release -p omaco-model --example eval_scale -- [NODES] [UAVS] [K] [REPEATS]
//! ```

use std::time::Instant;

use omaco_graph::Adjacency;
use omaco_model::{CostSettings, Evaluator, Instance};

fn main() {
    let mut args = std::env::args().skip(1).map(|a| a.parse::<usize>().ok());
    let mut arg = |default| args.next().flatten().unwrap_or(default);
    let (n, m, k, repeats) = (arg(10_000), arg(200), arg(100_000), arg(5));
    let instance = Instance {
        name: "eval-scale".into(),
        task_count: n,
        labels: (0..n).map(|i| i.to_string()).collect(),
        periods: vec![500.0; n],
        positions: vec![[0.0, 0.0]; n],
        adjacency: Adjacency::from_edges(n, &[]),
        step_seconds: 1.0,
        horizon: k,
        starts: vec![0; m],
        cost: CostSettings::default(),
        state: None,
        spans: None,
        task_spans: None,
    };
    // xorshift64: the stream is the same on every run.
    let mut x = 0x9e37_79b9_7f4a_7c15u64;
    let mut next = move || {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        x
    };
    let mut arrive: Vec<u32> = (0..m).map(|_| (next() % 6) as u32).collect();
    let mut visits = Vec::new();
    for k0 in 0..k as u32 {
        for a in arrive.iter_mut().filter(|a| **a == k0) {
            visits.push(((next() % n as u64) as u32, k0));
            *a = k0 + 3 + (next() % 4) as u32;
        }
    }
    let mut e = Evaluator::new(&instance);
    let (mut reset, mut visit, mut finish) = (f64::MAX, f64::MAX, f64::MAX);
    let mut costs = None;
    for _ in 0..repeats {
        let t = Instant::now();
        e.reset_for(&instance);
        let t1 = Instant::now();
        for &(v, k0) in &visits {
            e.visit(v, k0);
        }
        let t2 = Instant::now();
        let c = e.finish(&instance);
        let t3 = Instant::now();
        reset = reset.min((t1 - t).as_secs_f64());
        visit = visit.min((t2 - t1).as_secs_f64());
        finish = finish.min((t3 - t2).as_secs_f64());
        costs = Some(c);
    }
    let c = costs.expect("one repeat or more");
    println!(
        "{n} nodes, {m} UAVs, K {k}: {} visits; best of {repeats}: reset {:.2} ms, visits {:.2} ms ({:.1} ns each), finish {:.2} ms",
        visits.len(),
        reset * 1e3,
        visit * 1e3,
        visit * 1e9 / visits.len() as f64,
        finish * 1e3
    );
    println!(
        "J1 {:e} J2 {:e} min H bits {:016x}",
        c.j1,
        c.j2,
        c.min_entropy.to_bits()
    );
}
