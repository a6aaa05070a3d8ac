//! `omaco size`: how many UAVs a site needs, or how short its periods can be for its
//! fleet, beside the model's lower bounds (`docs/sizing.md`). The search is
//! `omaco_solver::sizing`; this module reads, prints and writes.

use std::fmt::Write;
use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{Error, anyhow};
use omaco_model::bounds::Argument;
use omaco_model::{PlanFile, PlannerInfo, Reading};
use omaco_repro::figures;
use omaco_solver::Planner;
use omaco_solver::sizing::{self, Settings, Trial};

use crate::args::{ReadingArg, SizeArgs};
use crate::common::{self, Effort};
use crate::errors::{self, PlannerSource};

pub fn run(a: SizeArgs) -> Result<ExitCode, Error> {
    let loaded = common::load_scenario(a.scenario.as_deref())?;
    let scenario = &loaded.scenario;
    let stem = common::file_stem(&scenario.name);
    let out = a
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from(format!("{stem}.size.plan.json")));
    errors::writable_file(&out, "--out")?;
    if let Some(input) = a.scenario.as_deref() {
        errors::not_an_input(&out, "--out", &[(input, "scenario file")])?;
    }
    let figure = a
        .figure
        .clone()
        .unwrap_or_else(|| PathBuf::from(format!("{stem}.size")));
    errors::writable_file(&figure, "--figure")?;
    // The problem as given must discretise, with the scenario file's messages.
    common::problem(&loaded)?;

    let name = a
        .planner
        .clone()
        .unwrap_or_else(|| omaco_solver::DEFAULT_PLANNER.to_string());
    let from = PlannerSource::Flag("--planner");
    let effort = Effort {
        ants: a.ants,
        iterations: a.iterations,
        rollouts: a.rollouts,
        pheromone: None,
    };
    let planner = common::make_planner(&name, &scenario.solver, effort, from, &loaded.source)?;
    let reading = match a.reading {
        ReadingArg::Paper => Reading::Paper,
        ReadingArg::WithTail => Reading::WithTail,
    };
    let settings = Settings {
        seeds: (1..=a.seeds as u64).collect(),
        share: a.share,
        reading,
    };
    let quiet = a.quiet;
    let mut progress = |t: &Trial| {
        if !quiet {
            let met = t.runs.iter().filter(|r| r.met).count();
            let what = if a.scale_periods {
                format!("periods × {:.4}", t.factor)
            } else {
                format!("M = {}", t.uavs)
            };
            crate::errors::say!(
                "omaco: size: {what}: {met}/{} seeds meet the periods, best J {}",
                t.runs.len(),
                common::cost(t.best_costs.j)
            );
        }
    };

    let mut s = String::new();
    let _ = writeln!(
        s,
        "scenario   {} ({}; {} task nodes, K = {} steps of {} s, J1 read {})",
        scenario.name,
        loaded.source,
        scenario.topology.node_count(),
        scenario.steps,
        common::secs(scenario.step_seconds()),
        reading.as_str()
    );
    let _ = writeln!(
        s,
        "planner    {}{}, seeds 1..={}, met = J1 0 and no broken constraint in ≥ {} of the seeds",
        planner.name(),
        effort_text(planner.as_ref()),
        a.seeds,
        a.share
    );

    let answer = if a.scale_periods {
        let scaling = common::in_pool(a.threads, || {
            sizing::scale_periods(scenario, planner.as_ref(), &settings, 0.01, &mut progress)
        })?
        .map_err(|e| errors::solver(e, from))?;
        write_scaling(&mut s, &scaling, scenario.uav_count(), a.share);
        let mut sorted: Vec<&Trial> = scaling.trials.iter().collect();
        sorted.sort_by(|x, y| x.factor.total_cmp(&y.factor));
        let series = series(&sorted, |t| t.factor);
        draw(
            &series,
            "common factor on the periods",
            &format!(
                "{}: {} UAVs, {} over seeds 1..={}",
                scenario.name,
                scenario.uav_count(),
                planner.name(),
                a.seeds
            ),
            &figure,
        )?;
        scaling
            .factor
            .and_then(|f| scaling.trials.iter().find(|t| t.factor == f).cloned())
    } else {
        let sizing = common::in_pool(a.threads, || {
            sizing::size_fleet(
                scenario,
                planner.as_ref(),
                &settings,
                a.max_uavs,
                &mut progress,
            )
        })?
        .map_err(|e| errors::solver(e, from))?;
        write_sizing(&mut s, &sizing, a.share);
        let sorted: Vec<&Trial> = sizing.trials.iter().collect();
        let series = series(&sorted, |t| t.uavs as f64);
        draw(
            &series,
            "UAVs M",
            &format!(
                "{}: fleet size, {} over seeds 1..={}",
                scenario.name,
                planner.name(),
                a.seeds
            ),
            &figure,
        )?;
        sizing
            .smallest
            .and_then(|m| sizing.trials.iter().find(|t| t.uavs == m).cloned())
    };
    let _ = writeln!(
        s,
        "figure     {}.svg, {}.png",
        figure.display(),
        figure.display()
    );

    if let Some(t) = answer {
        let file = PlanFile::new(
            &t.problem.instance,
            &t.best_plan,
            PlannerInfo {
                name: planner.name().to_string(),
                seed: t.best_seed,
                params: planner.params(),
            },
            t.best_forced,
        );
        file.write(&out).map_err(|e| match e {
            omaco_model::planfile::PlanFileError::Io { source, .. } => errors::write(&out, &source),
            other => errors::plan_file(other),
        })?;
        let _ = writeln!(
            s,
            "plan       {} (M = {}, periods × {:.4}, seed {})",
            out.display(),
            t.uavs,
            t.factor,
            t.best_seed
        );
    } else {
        let _ = writeln!(s, "plan       none written: no answer was found");
    }
    common::print(&s)?;
    Ok(ExitCode::SUCCESS)
}

fn effort_text(p: &dyn Planner) -> String {
    let params = p.params();
    if common::is_colony(p) {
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
    } else {
        String::new()
    }
}

fn argument_text(a: Argument, labels: &[String]) -> String {
    match a {
        Argument::Hops => "visits × shortest hop".into(),
        Argument::Charges => "hop charges".into(),
        Argument::Node(i) => format!(
            "return time of node {}",
            labels.get(i).map(String::as_str).unwrap_or("?")
        ),
        Argument::Deadlines => "first-visit deadlines".into(),
        Argument::Window => "spanning forest per period window".into(),
        Argument::One => "none (one UAV)".into(),
    }
}

fn header(s: &mut String, first: &str) {
    let _ = writeln!(
        s,
        "\n| {first} | met | best J | J bound | min H | H bound | intruder |"
    );
    let _ = writeln!(s, "|---|---|---|---|---|---|---|");
}

fn row(s: &mut String, first: String, t: &Trial) {
    let met = t.runs.iter().filter(|r| r.met).count();
    let _ = writeln!(
        s,
        "| {first} | {met}/{} | {} | {} | {:.4} | {:.4} | {:.3} |",
        t.runs.len(),
        common::cost(t.best_costs.j),
        common::cost(t.j_bound),
        t.best_costs.min_entropy,
        t.entropy_bound,
        t.intruder
    );
}

fn write_sizing(s: &mut String, z: &sizing::Sizing, share: f64) {
    let labels: Vec<String> = z
        .trials
        .first()
        .map(|t| t.problem.instance.labels.clone())
        .unwrap_or_default();
    let b = &z.bound;
    match b.uavs {
        Some(m) => {
            let _ = writeln!(
                s,
                "bound      M ≥ {m} ({}; hops {}, charges {}, one node {}, deadlines {}, window {})",
                argument_text(b.argument, &labels),
                b.hops,
                b.charges,
                b.node,
                b.deadlines,
                b.window
            );
        }
        None => {
            let _ = writeln!(s, "bound      no fleet of any size can meet these periods");
        }
    }
    if !z.trials.is_empty() {
        header(s, "M");
        for t in &z.trials {
            row(s, t.uavs.to_string(), t);
        }
        s.push('\n');
    }
    match z.smallest {
        Some(m) => {
            let t = z.trials.iter().find(|t| t.uavs == m);
            let met = t.map_or(0, |t| t.runs.iter().filter(|r| r.met).count());
            let n = t.map_or(0, |t| t.runs.len());
            let gap = b.uavs.map_or(String::new(), |lb| {
                if lb == m {
                    " = the bound".into()
                } else {
                    format!(", bound {lb}")
                }
            });
            let _ = writeln!(
                s,
                "smallest   M = {m}{gap} (met in {met} of {n} seeds, share ≥ {share})"
            );
        }
        None => {
            let why = z.stopped.as_deref().unwrap_or("no answer");
            let _ = writeln!(s, "smallest   not found: {why}");
        }
    }
}

fn write_scaling(s: &mut String, z: &sizing::Scaling, uavs: usize, share: f64) {
    if z.bound.is_finite() {
        let _ = writeln!(
            s,
            "bound      periods × ≥ {:.4} for {uavs} UAVs (below it no plan meets them)",
            z.bound
        );
    } else {
        let _ = writeln!(
            s,
            "bound      {uavs} UAVs cannot meet the periods at any factor"
        );
    }
    if !z.trials.is_empty() {
        header(s, "factor");
        let mut sorted: Vec<&Trial> = z.trials.iter().collect();
        sorted.sort_by(|x, y| x.factor.total_cmp(&y.factor));
        for t in sorted {
            row(s, format!("{:.4}", t.factor), t);
        }
        s.push('\n');
    }
    match z.factor {
        Some(f) => {
            let _ = writeln!(
                s,
                "tightest   periods × {f:.4} (bound {:.4}, share ≥ {share})",
                z.bound
            );
        }
        None => {
            let _ = writeln!(s, "tightest   not found");
        }
    }
}

type Series = Vec<(String, Vec<(f64, f64)>)>;

fn series(trials: &[&Trial], x: impl Fn(&Trial) -> f64) -> Series {
    vec![
        (
            "share of seeds meeting the periods".into(),
            trials.iter().map(|t| (x(t), t.met_share)).collect(),
        ),
        (
            "best J".into(),
            trials.iter().map(|t| (x(t), t.best_costs.j)).collect(),
        ),
        (
            "J lower bound (J1 = 0)".into(),
            trials.iter().map(|t| (x(t), t.j_bound)).collect(),
        ),
    ]
}

fn draw(series: &Series, x_label: &str, title: &str, stem: &std::path::Path) -> Result<(), Error> {
    figures::lines(series, x_label, "share / J", title, stem)
        .map_err(errors::figure)
        .map_err(|e| anyhow!("--figure {}: {e}", stem.display()))?;
    Ok(())
}
