//! Hot paths on `paper-complete-10` with Table 1 parameters, for OMACO and classic ACO:
//! one ant's construction (warm buffers, as inside an iteration), both the same ant again
//! and again and a new ant (a new random stream) every time, and one decision (the new-ant
//! figure per decision); one iteration (Z = 15), a full run (N_c = 200) on one thread and
//! on all, and the evaluation of one plan. The same ant again is the faster figure: the
//! branch predictor learns its one construction (`docs/performance.md`); the new-ant
//! figures are what an iteration pays.
//! Run with `cargo bench -p omaco-solver`.

use std::hint::black_box;

use criterion::{BatchSize, Criterion, Throughput, criterion_group, criterion_main};
use omaco_model::{Evaluator, Scenario};
use omaco_solver::colony::ColonyRun;
use omaco_solver::{Colony, ColonyConfig, Planner, Silent};

fn colony(c: &mut Criterion) {
    let scenario = Scenario::builtin("paper-complete-10").expect("built-in scenario");
    let problem = scenario.problem().expect("valid scenario");
    let one_thread = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    for config in [ColonyConfig::omaco(), ColonyConfig::aco()] {
        let name = config.name.clone();
        let planner = Colony::new(config);
        let mut run = ColonyRun::new(&planner, &problem, 1).unwrap();
        run.construct_one(0);
        let decisions = run.builder(0).stats().decisions as u64;
        let mut group = c.benchmark_group(format!("{name}/construction"));
        group.bench_function("one ant, the same again", |b| {
            b.iter(|| black_box(run.construct_one(0)))
        });
        let mut z = 0;
        group.bench_function("one ant, a new one each time", |b| {
            b.iter(|| {
                z += 1;
                black_box(run.construct_one(z))
            })
        });
        // The same work counted per decision: criterion reports time per element.
        group.throughput(Throughput::Elements(decisions));
        group.bench_function("per decision", |b| {
            b.iter(|| {
                z += 1;
                black_box(run.construct_one(z))
            })
        });
        group.finish();
        let mut group = c.benchmark_group(format!("{name}/1 thread"));
        group.sample_size(20);
        group.bench_function("one iteration", |b| {
            let mut run = ColonyRun::new(&planner, &problem, 1).unwrap();
            b.iter(|| one_thread.install(|| black_box(run.iterate())))
        });
        group.bench_function("full Table 1 run", |b| {
            b.iter(|| {
                one_thread.install(|| black_box(planner.plan(&problem, 1, &mut Silent).unwrap()))
            })
        });
        group.finish();
        let mut group = c.benchmark_group(format!("{name}/all threads"));
        group.sample_size(20);
        group.bench_function("full Table 1 run", |b| {
            b.iter(|| black_box(planner.plan(&problem, 1, &mut Silent).unwrap()))
        });
        group.finish();
    }
    // Evaluation of one plan by the model's evaluator, with warm buffers.
    let plan = Colony::new(ColonyConfig::omaco())
        .plan(&problem, 1, &mut Silent)
        .unwrap()
        .plan;
    let inst = &problem.instance;
    let mut evaluator = Evaluator::new(inst);
    c.bench_function("evaluate one plan (warm)", |b| {
        b.iter(|| {
            evaluator.reset(inst.task_count);
            evaluator.visit_paths(inst.task_count, inst.horizon, &plan.paths);
            black_box(evaluator.finish(inst))
        })
    });
    c.bench_function("evaluate one plan (full, per-node statistics)", |b| {
        b.iter_batched(
            || (),
            |()| black_box(omaco_model::evaluate(inst, &plan)),
            BatchSize::SmallInput,
        )
    });
}

criterion_group!(benches, colony);
criterion_main!(benches);
