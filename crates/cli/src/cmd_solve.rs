//! `omaco solve`: plan a scenario, write the plan file, print a summary.

use std::fmt::Write;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

use anyhow::Error;
use omaco_model::{PlanFile, PlannerInfo, RunHistory};

use crate::args::SolveArgs;
use crate::common::{self, Effort, Progress};
use crate::errors::{self, PlannerSource};

pub fn run(a: SolveArgs) -> Result<ExitCode, Error> {
    // Start-up: from `main` to here (arguments, signal watcher, panic hook).
    let mut timings = common::Timings::new("start-up");
    let loaded = common::load_scenario(a.scenario.as_deref())?;
    timings.lap("scenario");
    let scenario = &loaded.scenario;
    let out = a.out.clone().unwrap_or_else(|| {
        PathBuf::from(format!("{}.plan.json", common::file_stem(&scenario.name)))
    });
    errors::writable_file(&out, "--out")?;
    if let Some(input) = a.scenario.as_deref() {
        errors::not_an_input(&out, "--out", &[(input, "scenario file")])?;
    }
    timings.lap("output checks");
    let problem = common::problem(&loaded)?;
    timings.lap("discretisation");
    let table = &scenario.solver;
    let name_at = common::key_at(&loaded, "solver.name");
    let (name, from) = match (&a.planner, &table.name) {
        (Some(p), _) => (p.clone(), PlannerSource::Flag("--planner")),
        (None, Some(p)) => (p.clone(), PlannerSource::At(&name_at)),
        (None, None) => (
            omaco_solver::DEFAULT_PLANNER.to_string(),
            PlannerSource::Flag("--planner"),
        ),
    };
    let seed = a.seed.or(table.seed).unwrap_or(1);
    let effort = Effort {
        ants: a.ants,
        iterations: a.iterations,
        rollouts: a.rollouts,
        pheromone: a.pheromone.map(Into::into),
    };
    let planner = common::make_planner(&name, table, effort, from, &loaded.source)?;
    // Bounded work: refused now, with the estimate, rather than left running.
    let threads = common::threads(a.threads)?;
    common::check_budget(
        &loaded,
        &problem,
        &[planner.as_ref()],
        effort,
        1,
        threads,
        a.allow_long,
    )?;
    common::check_plan_size(&problem, problem.instance.horizon)?;
    let colony = common::is_colony(planner.as_ref());
    timings.lap("planner, budget");
    if !a.quiet {
        if colony && a.rollouts.is_some() {
            crate::errors::say!(
                "omaco: note: --rollouts is for non-colony planners; {name} ignores it"
            );
        }
        // omaco-ls takes its effort from ants × iterations (or --rollouts).
        let effort_from_table = planner.params().contains_key("effort");
        if !colony && !effort_from_table && (a.ants.is_some() || a.iterations.is_some()) {
            crate::errors::say!(
                "omaco: note: --ants and --iterations are for the colony planners; {name} \
                 ignores them (use --rollouts)"
            );
        }
        if !colony && a.pheromone.is_some() {
            crate::errors::say!(
                "omaco: note: --pheromone is for the colony planners; {name} ignores it"
            );
        }
    }

    let mut progress = Progress {
        bar: common::progress_bar(a.quiet, "iterations"),
    };
    let pool = common::pool(a.threads)?;
    timings.lap("thread pool");
    let started = Instant::now();
    let outcome = common::install(pool.as_ref(), || {
        planner.plan(&problem, seed, &mut progress)
    });
    let elapsed = started.elapsed();
    timings.lap("search");
    progress.bar.finish_and_clear();
    let outcome = outcome.map_err(|e| errors::solver(e, from))?;

    let instance = &problem.instance;
    // Measured once, for the file and the summary; in the pool, so that `--threads`
    // bounds the metrics' threads too (privacy attacks nodes in parallel).
    let (file, eval, report) = common::install(pool.as_ref(), || {
        let eval = omaco_model::evaluate(instance, &outcome.plan);
        let report = omaco_model::check(instance, &outcome.plan);
        let file = PlanFile::measured(
            instance,
            &outcome.plan,
            PlannerInfo {
                name: planner.name().to_string(),
                seed,
                params: planner.params(),
            },
            outcome.history.forced_in_plan,
            &eval,
            &report,
        )
        .with_history(RunHistory::new(
            &outcome.history.best_per_iteration,
            outcome.history.best_iteration,
        ));
        (file, eval, report)
    });
    timings.lap("plan metrics");
    file.write(&out).map_err(|e| match e {
        omaco_model::planfile::PlanFileError::Io { source, .. } => errors::write(&out, &source),
        other => errors::plan_file(other),
    })?;
    timings.lap("plan file");

    let m = &file.metrics;
    let worst = eval.worst_node(instance);
    let ws = &eval.per_node[worst];
    let feasibility = omaco_model::Feasibility::of(&report, &eval);
    timings.lap("summary metrics");
    let mut s = String::new();
    // The verdict leads: J1 = 0 of a plan that never visits a node must not read as good.
    let _ = writeln!(s, "{}", feasibility.headline());
    if !feasibility.unvisited.is_empty() {
        let _ = writeln!(
            s,
            "unvisited     {}",
            list_labels(instance, &feasibility.unvisited)
        );
    }
    let _ = writeln!(
        s,
        "scenario      {} ({}; {} task nodes, {} UAVs, K = {} steps of {} s)",
        scenario.name,
        loaded.source,
        instance.task_count,
        instance.uav_count(),
        instance.horizon,
        common::secs(instance.step_seconds)
    );
    if instance.is_loop() {
        let _ = writeln!(
            s,
            "loop          every UAV back at its start at step {} (step 1 of the next lap); periods read across the wrap",
            instance.horizon + 1
        );
    }
    let params = file.planner.params.clone();
    let effort = if colony {
        format!(
            " (ants {}, iterations {})",
            params
                .get("ants")
                .map(|v| v.to_string())
                .unwrap_or_default(),
            params
                .get("iterations")
                .map(|v| v.to_string())
                .unwrap_or_default()
        )
    } else if let Some(r) = params.get("rollouts") {
        format!(" (rollouts {r})")
    } else if let Some(e) = params.get("effort") {
        format!(" (effort {e} constructions)")
    } else {
        String::new()
    };
    let _ = writeln!(s, "planner       {}{effort}", file.planner.name);
    let _ = writeln!(s, "seed          {seed}");
    let _ = writeln!(s, "J1            {}", common::cost(eval.costs.j1));
    let _ = writeln!(s, "J2            {}", common::cost(eval.costs.j2));
    let _ = writeln!(
        s,
        "J             {}  (w = {})",
        common::cost(eval.costs.j),
        instance.cost.weight
    );
    let _ = writeln!(s, "min entropy   {:.4}", eval.costs.min_entropy);
    if ws.visits == 0 {
        let _ = writeln!(
            s,
            "worst node    {}: never visited (T = {} s)",
            instance.labels[ws.index],
            common::secs(instance.periods[ws.index])
        );
    } else {
        let _ = writeln!(
            s,
            "worst node    {}: max period {} s vs T = {} s{}",
            instance.labels[ws.index],
            common::secs(ws.max_period),
            common::secs(instance.periods[ws.index]),
            if ws.overdue > 0.0 {
                format!(" (overdue {} s)", common::secs(ws.overdue))
            } else {
                String::new()
            }
        );
    }
    let _ = writeln!(s, "forced moves  {}", m.forced_moves);
    let _ = writeln!(
        s,
        "violations    {}{}",
        m.violation_count(),
        if m.swaps > 0 {
            format!(" (and {} edge swaps)", m.swaps)
        } else {
            String::new()
        }
    );
    let _ = writeln!(
        s,
        "time          {:.2} s ({} at iteration {})",
        elapsed.as_secs_f64(),
        if feasibility.is_feasible() {
            "best found"
        } else {
            "no feasible plan found; this infeasible one"
        },
        outcome.history.best_iteration
    );
    let _ = writeln!(s, "plan          {}", out.display());
    common::print(&s)?;
    timings.lap("summary");
    if a.timings {
        {
            use std::io::Write as _;
            let _ = write!(std::io::stderr(), "{}", timings.report());
        }
    }
    let code = if feasibility.is_feasible() {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(INFEASIBLE_PLAN)
    };
    // The process ends now and its memory goes back whole: freeing the plan, the file and
    // the problem piece by piece (a label per node, a path per UAV, the metrics' maps) would
    // only delay the exit.
    std::mem::forget((file, eval, outcome, problem, loaded, planner));
    Ok(code)
}

/// Exit code of `solve` when the plan it wrote breaks a constraint (`docs/cli.md`).
pub const INFEASIBLE_PLAN: u8 = 3;

/// Up to 10 labels of `nodes`, then how many more.
fn list_labels(instance: &omaco_model::Instance, nodes: &[usize]) -> String {
    let mut s: Vec<String> = nodes
        .iter()
        .take(10)
        .map(|&i| instance.labels[i].clone())
        .collect();
    if nodes.len() > 10 {
        s.push(format!("... ({} more)", nodes.len() - 10));
    }
    s.join(", ")
}
