//! Times every metric a plan file carries on a long plan: paper-complete-10 with K steps
//! (default 10⁶) and its 3 UAVs flying a seeded random walk (no turn on a virtual node,
//! a task node's neighbours in turn). Run with `--release`:
//!
//! ```text
//! cargo run --release -p omaco-model --example metrics_scale -- 1000000
//! ```

use std::time::Instant;

/// CPU seconds of this process (user + system, from /proc; 0 where there is none): on a
/// shared machine the wall time also counts the other processes' turns.
fn cpu_seconds() -> f64 {
    let Ok(stat) = std::fs::read_to_string("/proc/self/stat") else {
        return 0.0;
    };
    // Fields after the command name, which is in parentheses: utime and stime are the
    // 12th and 13th of them, in clock ticks of 1/100 s.
    let rest = stat.rsplit(')').next().unwrap_or("");
    let f: Vec<f64> = rest
        .split_whitespace()
        .map(|x| x.parse().unwrap_or(0.0))
        .collect();
    f.get(11)
        .zip(f.get(12))
        .map_or(0.0, |(u, s)| (u + s) / 100.0)
}

use omaco_model::{Plan, Scenario, check, evaluate, idleness, privacy};

fn main() {
    let k: usize = std::env::args()
        .nth(1)
        .and_then(|a| a.parse().ok())
        .unwrap_or(1_000_000);
    let mut scenario = Scenario::builtin("paper-complete-10").expect("built-in scenario");
    scenario.steps = k;
    let problem = scenario.problem().expect("a valid scenario");
    let inst = &problem.instance;
    let mut seed = 7u64;
    let mut next = || {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (seed >> 33) as usize
    };
    let paths: Vec<Vec<u32>> = inst
        .starts
        .iter()
        .map(|&s| {
            let mut p = Vec::with_capacity(k);
            let (mut prev, mut at) = (u32::MAX, s);
            for _ in 0..k {
                p.push(at);
                let ns = inst.adjacency.neighbours(at);
                let ahead: Vec<u32> = ns.iter().copied().filter(|&n| n != prev).collect();
                let pick = if inst.is_task(at) || ahead.is_empty() {
                    ns[next() % ns.len()]
                } else {
                    ahead[0]
                };
                prev = at;
                at = pick;
            }
            p
        })
        .collect();
    let plan = Plan::new(paths);
    let (all, cpu) = (Instant::now(), cpu_seconds());
    let t = Instant::now();
    let _ = evaluate(inst, &plan);
    let _ = check(inst, &plan);
    let eval_s = t.elapsed().as_secs_f64();
    let t = Instant::now();
    let _ = idleness::idleness(inst, &plan);
    let idle_s = t.elapsed().as_secs_f64();
    let t = Instant::now();
    let p = privacy::privacy(inst, &plan, &privacy::PrivacySettings::default());
    let priv_s = t.elapsed().as_secs_f64();
    let (all_s, cpu_s) = (all.elapsed().as_secs_f64(), cpu_seconds() - cpu);
    let t = Instant::now();
    let no_intruder = privacy::PrivacySettings {
        tau_fractions: Vec::new(),
        ..privacy::PrivacySettings::default()
    };
    let _ = privacy::privacy(inst, &plan, &no_intruder);
    let rest_s = t.elapsed().as_secs_f64();
    println!("privacy without the intruder {rest_s:.3} s");
    let t = Instant::now();
    let threads = rayon::current_num_threads();
    let est = privacy::metrics_cost(inst, &plan, &privacy::PrivacySettings::default(), threads);
    println!(
        "estimate (made in {:.3} s): {:.2} s CPU, {:.2} s on {threads} thread(s), {:.0} MB \
         ({} intruder nodes, {:.0} following scans)",
        t.elapsed().as_secs_f64(),
        est.cpu_seconds,
        est.seconds(threads),
        est.bytes / 1e6,
        est.intruder_nodes,
        est.following_scans
    );
    println!(
        "K = {k}, {} UAVs: evaluate + check {eval_s:.3} s, idleness {idle_s:.3} s, privacy \
         {priv_s:.3} s (longest repeat {}, intruder {:?})",
        plan.uav_count(),
        p.longest_repeat,
        p.headline_intruder_success()
    );
    println!("every metric: {all_s:.3} s wall, {cpu_s:.2} s CPU");
}
