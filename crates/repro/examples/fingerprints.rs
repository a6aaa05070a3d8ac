//! Fingerprints of the plans of every planner on the paper scenarios, the maps and
//! generated sites of each kind (corridors, reservations and repairs included), at small
//! effort: `cargo run --release -p omaco-repro --example fingerprints [THREADS]`. Two
//! builds that print the same lines make the same plans; an optimisation of the engine
//! is checked so, beyond the pins of `tests/tests/pinned.rs`.

use omaco_model::{Pheromone, Scenario};
use omaco_repro::generate::{Kind, Spec, generate};
use omaco_solver::{Silent, by_name, names};

fn fnv(paths: &[Vec<u32>]) -> u64 {
    let mut h = 0xcbf29ce484222325u64;
    for p in paths {
        for &v in p {
            h = (h ^ v as u64).wrapping_mul(0x100000001b3);
        }
        h = (h ^ 0xff).wrapping_mul(0x100000001b3);
    }
    h
}

fn main() {
    let threads: usize = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(1);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    let mut scenarios: Vec<Scenario> = Scenario::builtin_names()
        .iter()
        .map(|n| Scenario::builtin(n).expect("built-in"))
        .collect();
    scenarios.extend(omaco_repro::reproduce::map_scenarios().expect("maps"));
    for (kind, n, m, k) in [
        (Kind::Geometric, 80, 8, 900),
        (Kind::Grid, 49, 6, 700),
        (Kind::Ring, 20, 3, 400),
        (Kind::Tree, 60, 6, 900),
        (Kind::Tree, 40, 10, 600),
    ] {
        scenarios.push(generate(&Spec::new(kind, n, m, k, 7)).expect("generated"));
    }
    for s in &scenarios {
        let problem = s.problem().expect("valid");
        let mut table = s.solver.clone();
        table.ants = Some(6);
        table.iterations = Some(8);
        for name in names() {
            let layouts: &[Option<Pheromone>] = if name == "omaco" {
                &[None, Some(Pheromone::PerUav)]
            } else {
                &[None]
            };
            for &layout in layouts {
                let mut t = table.clone();
                t.pheromone = layout.or(t.pheromone);
                let planner = if ["omaco", "aco", "omaco-ls"].contains(&name) {
                    by_name(name, &t).unwrap()
                } else {
                    omaco_solver::planners::with_rollouts(name, 24).unwrap()
                };
                for seed in [1u64, 2] {
                    let out = pool.install(|| planner.plan(&problem, seed, &mut Silent).unwrap());
                    println!(
                        "{} {name}{} seed {seed}: J {:016x} paths {:016x} forced {} uncovered {}",
                        s.name,
                        if layout.is_some() { "/per-uav" } else { "" },
                        out.costs.j.to_bits(),
                        fnv(&out.plan.paths),
                        out.history.forced_in_plan,
                        out.history.uncovered_in_plan,
                    );
                }
            }
        }
    }
}
