//! Hot paths of the colony on `paper-complete-10` with Table 1 parameters:
//! one ant's construction, one iteration (Z = 15), and a full run (N_c = 200),
//! for OMACO and classic ACO. Run with `cargo bench -p omaco-solver`.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use omaco_model::Scenario;
use omaco_solver::colony::ColonyRun;
use omaco_solver::{Colony, ColonyConfig, Planner, Silent};

fn colony(c: &mut Criterion) {
    let scenario = Scenario::builtin("paper-complete-10").expect("built-in scenario");
    let problem = scenario.problem().expect("valid scenario");
    let one_thread = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
    for config in [ColonyConfig::omaco(), ColonyConfig::aco()] {
        let name = config.name.clone();
        let planner = Colony::new(config);
        let mut run = ColonyRun::new(&planner, &problem, 1).unwrap();
        c.bench_function(&format!("{name}/one ant"), |b| {
            b.iter(|| black_box(run.construct_one(0)))
        });
        let mut group = c.benchmark_group(format!("{name}/1 thread"));
        group.sample_size(20);
        group.bench_function("one iteration", |b| {
            let mut run = ColonyRun::new(&planner, &problem, 1).unwrap();
            b.iter(|| one_thread.install(|| black_box(run.iterate())))
        });
        group.bench_function("full Table 1 run", |b| {
            b.iter(|| one_thread.install(|| black_box(planner.plan(&problem, 1, &mut Silent).unwrap())))
        });
        group.finish();
        let mut group = c.benchmark_group(format!("{name}/all threads"));
        group.sample_size(20);
        group.bench_function("full Table 1 run", |b| {
            b.iter(|| black_box(planner.plan(&problem, 1, &mut Silent).unwrap()))
        });
        group.finish();
    }
}

criterion_group!(benches, colony);
criterion_main!(benches);
