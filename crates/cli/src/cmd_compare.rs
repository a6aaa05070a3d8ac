//! `omaco compare`: every planner on seeds 1..=N, one summary row per planner.

use std::process::ExitCode;
use std::time::Instant;

use anyhow::{Error, anyhow};
use omaco_cli::stats::{self, Row, Run};
use omaco_solver::{Planner, Silent};
use rayon::prelude::*;

use crate::args::{CompareArgs, TableFormat};
use crate::common::{self, Effort};
use crate::errors::{self, PlannerSource};

/// The most seeds a comparison runs per planner.
const MAX_SEEDS: usize = 100_000;

pub fn run(a: CompareArgs) -> Result<ExitCode, Error> {
    if a.seeds > MAX_SEEDS {
        return Err(anyhow!("--seeds {}: at most {MAX_SEEDS}", a.seeds));
    }
    let loaded = common::load_scenario(a.scenario.as_deref())?;
    let problem = common::problem(&loaded)?;
    let effort = Effort {
        ants: a.ants,
        iterations: a.iterations,
        rollouts: a.rollouts,
        pheromone: a.pheromone.map(Into::into),
    };
    let mut planners: Vec<Box<dyn Planner>> = Vec::new();
    for name in &a.planners.0 {
        planners.push(common::make_planner(
            name,
            &loaded.scenario.solver,
            effort,
            PlannerSource::Flag("--planners"),
            &loaded.source,
        )?);
    }
    let threads = common::threads(a.threads)?;
    let refs: Vec<&dyn Planner> = planners.iter().map(|p| p.as_ref()).collect();
    common::check_budget(
        &loaded,
        &problem,
        &refs,
        effort,
        a.seeds,
        threads,
        a.allow_long,
    )?;
    let seeds = a.seeds as u64;
    let jobs: Vec<(usize, u64)> = (0..planners.len())
        .flat_map(|p| (1..=seeds).map(move |s| (p, s)))
        .collect();
    let bar = common::progress_bar(a.quiet, "runs");
    bar.set_length(jobs.len() as u64);
    let instance = &problem.instance;
    let results: Vec<Result<Run, omaco_solver::Error>> = common::in_pool(a.threads, || {
        jobs.par_iter()
            .map(|&(p, seed)| {
                let started = Instant::now();
                let outcome = planners[p].plan(&problem, seed, &mut Silent)?;
                let millis = started.elapsed().as_secs_f64() * 1e3;
                let eval = omaco_model::evaluate(instance, &outcome.plan);
                let worst_normalised = eval
                    .per_node
                    .iter()
                    .map(|n| n.max_period / instance.periods[n.index])
                    .fold(0.0, f64::max);
                let report = omaco_model::check(instance, &outcome.plan);
                let violations = report.total();
                let feasibility = omaco_model::Feasibility::of(&report, &eval);
                bar.inc(1);
                Ok(Run {
                    seed,
                    j1: eval.costs.j1,
                    j2: eval.costs.j2,
                    j: eval.costs.j,
                    worst_normalised,
                    violations,
                    unvisited: feasibility.unvisited.len(),
                    collisions: feasibility.collisions,
                    millis,
                })
            })
            .collect()
    })?;
    bar.finish_and_clear();
    let mut rows = Vec::new();
    let mut it = results.into_iter();
    for p in &planners {
        let runs = it
            .by_ref()
            .take(a.seeds)
            .collect::<Result<Vec<Run>, _>>()
            .map_err(|e| errors::solver(e, PlannerSource::Flag("--planners")))?;
        rows.push(Row::new(p.name(), &runs));
    }
    let table = match a.format {
        TableFormat::Markdown => {
            let mut s = format!(
                "{} ({}), seeds 1..={}\n\n",
                loaded.scenario.name, loaded.source, a.seeds
            );
            s.push_str(&stats::markdown(&rows).to_markdown());
            s
        }
        TableFormat::Csv => stats::csv(&rows).to_csv(),
    };
    common::print(&table)?;
    Ok(ExitCode::SUCCESS)
}
