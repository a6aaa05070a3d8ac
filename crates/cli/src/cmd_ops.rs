//! `omaco replan` and `omaco continue`: a plan file planned on from one of its steps
//! (`docs/operations.md`). The problem is rebuilt from the plan file alone.

use std::fmt::Write;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use anyhow::{Error, anyhow};
use omaco_model::planfile::{Operations, Parent, file_hash};
use omaco_model::{Instance, PlanFile, PlannerInfo, SolverTable};
use omaco_solver::Silent;
use omaco_solver::replan::{self, Event, Replanned};
use omaco_solver::resite;

use crate::args::{ContinueArgs, OpsRun, ReplanArgs};
use crate::common::{self, Effort};
use crate::errors::{self, PlannerSource};

/// Exit code when the returned plan breaks a constraint.
const PLAN_BROKEN: u8 = 3;

pub fn replan(a: ReplanArgs) -> Result<ExitCode, Error> {
    let (file, bytes, problem) = load(&a.plan)?;
    let inst = &problem.instance;
    let mut events = Vec::new();
    let mut said = Vec::new();
    for (n, &m) in a.lose.iter().enumerate() {
        // A UAV lost twice is a slip in the command line, not two events.
        if a.lose[..n].contains(&m) {
            return Err(anyhow!("--lose {m} is given twice"));
        }
        events.push(Event::Lose(m - 1));
        said.push(format!("lose UAV {m}"));
    }
    for label in &a.add_uav {
        let node = task_node(inst, label).map_err(|e| anyhow!("--add-uav {label}: {e}"))?;
        events.push(Event::AddUav(node as u32));
        said.push(format!("add a UAV at {label}"));
    }
    for p in &a.period {
        let (label, secs) = p
            .split_once('=')
            .ok_or_else(|| anyhow!("--period {p:?}: expected NODE=SECONDS"))?;
        let node = task_node(inst, label).map_err(|e| anyhow!("--period {p}: {e}"))?;
        let seconds: f64 = secs
            .parse()
            .ok()
            .filter(|s: &f64| s.is_finite() && *s > 0.0)
            .ok_or_else(|| anyhow!("--period {p}: {secs:?} is not a number of seconds > 0"))?;
        // The scenario reader's bounds on a period (beyond, the costs overflow).
        use omaco_model::scenario::file::{MAX_SECONDS, MIN_SECONDS};
        if !(MIN_SECONDS..=MAX_SECONDS).contains(&seconds) {
            return Err(anyhow!(
                "--period {label}={}: a period must lie in [{MIN_SECONDS:e}, {MAX_SECONDS:e}] s",
                omaco_graph::number(seconds)
            ));
        }
        events.push(Event::Period { node, seconds });
        said.push(format!("period of {label} = {seconds} s"));
    }
    let site = site_arg(&a)?;
    if events.is_empty() && site.is_none() {
        return Err(anyhow!(
            "no event: give --lose, --add-uav, --period, --site, --add-node or --remove-node \
             (to extend a plan, use continue)"
        ));
    }
    if a.at >= inst.horizon {
        return Err(anyhow!(
            "--at {}: the event step must lie in 1..={} (the plan has {} steps; to extend it, use continue)",
            a.at,
            inst.horizon - 1,
            inst.horizon
        ));
    }
    let out = out_path(&a.run, &a.plan, "replanned");
    let k = inst.horizon;
    let at = a.at;
    let parent = file.plan();
    if let Some((flag, path, scenario)) = &site {
        let site_err = |e: replan::ReplanError| anyhow!("{flag} {}: {e}", path.display());
        let change = resite::diff(&problem, &parent, at, scenario).map_err(site_err)?;
        // The names say what the file does: one that also removes (adds) is a --site.
        let (wrong, what) = match *flag {
            "--add-node" if change.added.is_empty() => (true, "adds no task node".to_string()),
            "--add-node" if !change.removed.is_empty() => {
                (true, format!("also removes {}", change.removed.join(", ")))
            }
            "--remove-node" if change.removed.is_empty() => {
                (true, "removes no task node".to_string())
            }
            "--remove-node" if !change.added.is_empty() => {
                (true, format!("also adds {}", change.added.join(", ")))
            }
            _ => (false, String::new()),
        };
        if wrong {
            return Err(anyhow!(
                "{flag} {}: the site {what}; give it as --site for any change of nodes and edges",
                path.display()
            ));
        }
        said.extend(change.phrases());
    }
    run(
        &a.run,
        &a.plan,
        &file,
        &bytes,
        &problem,
        &out,
        said,
        |p, planner, seed| match &site {
            None => replan::replan(&problem, &parent, at, k, &events, p, seed, planner),
            Some((flag, path, scenario)) => {
                resite::replan_site(&problem, &parent, at, scenario, &events, p, seed, planner)
                    .map(|(done, _)| done)
                    .map_err(|e| match e {
                        e if e.is_site() => {
                            replan::ReplanError::Site(format!("{flag} {}: {e}", path.display()))
                        }
                        e => e,
                    })
            }
        },
    )
}

pub fn cont(a: ContinueArgs) -> Result<ExitCode, Error> {
    let (file, bytes, problem) = load(&a.plan)?;
    if problem.instance.is_loop() {
        return laps(&a, &file, &bytes, &problem);
    }
    let max = omaco_model::scenario::file::MAX_STEPS;
    if problem.instance.horizon + a.steps > max {
        return Err(anyhow!(
            "--steps {}: {} steps in all, more than {max}",
            a.steps,
            problem.instance.horizon + a.steps
        ));
    }
    common::check_plan_size(&problem, problem.instance.horizon + a.steps)?;
    let out = out_path(&a.run, &a.plan, "continued");
    let said = vec![format!("continue by {} steps", a.steps)];
    let steps = a.steps;
    run(
        &a.run,
        &a.plan,
        &file,
        &bytes,
        &problem,
        &out,
        said,
        |p, planner, seed| replan::continue_plan(&problem, &file.plan(), steps, p, seed, planner),
    )
}

/// `continue` on a loop plan flies the lap again (`docs/operations.md`): its end state is
/// its start state, so the only continuation that keeps it a loop is the lap itself.
/// Nothing is planned; the result is a loop plan of the laps.
fn laps(
    a: &ContinueArgs,
    parent: &PlanFile,
    bytes: &[u8],
    problem: &omaco_model::Problem,
) -> Result<ExitCode, Error> {
    let k = problem.instance.horizon;
    let r = &a.run;
    if r.planner.is_some()
        || r.seed.is_some()
        || r.ants.is_some()
        || r.iterations.is_some()
        || r.rollouts.is_some()
    {
        return Err(anyhow!(
            "{}: a loop plan is continued by flying its lap again, which plans nothing: drop \
             --planner, --seed, --ants, --iterations and --rollouts",
            a.plan.display()
        ));
    }
    if !a.steps.is_multiple_of(k) {
        return Err(anyhow!(
            "--steps {}: {} is a loop plan of {k} steps, continued by flying it again: give a \
             multiple of {k} (--steps {} flies it three times in all)",
            a.steps,
            a.plan.display(),
            2 * k
        ));
    }
    let max = omaco_model::scenario::file::MAX_STEPS;
    if k + a.steps > max {
        return Err(anyhow!(
            "--steps {}: {} steps in all, more than {max}",
            a.steps,
            k + a.steps
        ));
    }
    common::check_plan_size(problem, k + a.steps)?;
    let out = out_path(r, &a.plan, "continued");
    errors::writable_file(&out, "--out")?;
    let count = 1 + a.steps / k;
    let (whole, plan) = replan::lap(problem, &parent.plan(), count)
        .ok_or_else(|| anyhow!("{}: not a loop plan", a.plan.display()))?;
    let inst = &whole.instance;
    let mut file = PlanFile::new(
        inst,
        &plan,
        parent.planner.clone(),
        parent.metrics.forced_moves * count,
    );
    let events = vec![format!("fly the lap {} more time(s)", count - 1)];
    file.operations = Some(Operations {
        version: omaco_model::planfile::OPERATIONS_VERSION,
        mode: Some(omaco_model::HorizonMode::Loop),
        state: None,
        parent: Some(Parent {
            hash: file_hash(bytes),
            kept: k,
            events: events.clone(),
        }),
    });
    file.write(&out).map_err(|e| match e {
        omaco_model::planfile::PlanFileError::Io { source, .. } => errors::write(&out, &source),
        other => errors::plan_file(other),
    })?;
    let report = omaco_model::check(inst, &plan);
    // The same laps read once, from a cold start: what a fleet that began cold sees.
    let mut cold = inst.clone();
    cold.cost.mode = omaco_model::HorizonMode::Once;
    let once = omaco_model::costs(&cold, &plan);
    let m = &file.metrics;
    let mut s = String::new();
    let _ = writeln!(
        s,
        "{}",
        if report.violations.is_empty() {
            "FEASIBLE: the laps pass the checker across every seam"
        } else {
            "INFEASIBLE: the laps break a constraint"
        }
    );
    let _ = writeln!(
        s,
        "parent        {} ({}, a loop plan of K = {k}, J1 {}, J {})",
        a.plan.display(),
        file_hash(bytes),
        common::cost(parent.metrics.j1),
        common::cost(parent.metrics.j.unwrap_or(f64::INFINITY)),
    );
    let _ = writeln!(
        s,
        "laps          {count} (K = {}): the parent's lap flown {count} times, nothing planned",
        inst.horizon
    );
    let _ = writeln!(
        s,
        "loop reading  J1 {}  J2 {}  J {}  (periods across every seam and the wrap)",
        common::cost(m.j1),
        common::cost(m.j2.unwrap_or(f64::INFINITY)),
        common::cost(m.j.unwrap_or(f64::INFINITY)),
    );
    let _ = writeln!(
        s,
        "read once     J1 {}  J2 {}  J {}  (the laps from a cold start, no wrap)",
        common::cost(once.j1),
        common::cost(once.j2),
        common::cost(once.j),
    );
    let _ = writeln!(s, "wrote         {}", out.display());
    common::print(&s)?;
    Ok(if report.violations.is_empty() {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(PLAN_BROKEN)
    })
}

/// The new site of `--site`, `--add-node` or `--remove-node`: the flag, the path, the
/// scenario read from it.
fn site_arg(
    a: &ReplanArgs,
) -> Result<Option<(&'static str, PathBuf, omaco_model::Scenario)>, Error> {
    let given = [
        ("--site", &a.site),
        ("--add-node", &a.add_node),
        ("--remove-node", &a.remove_node),
    ];
    let Some((flag, Some(path))) = given.into_iter().find(|(_, p)| p.is_some()) else {
        return Ok(None);
    };
    let scenario = omaco_model::Scenario::from_path(path).map_err(errors::scenario)?;
    Ok(Some((flag, path.clone(), scenario)))
}

type Load = (PlanFile, Vec<u8>, omaco_model::Problem);

fn load(path: &Path) -> Result<Load, Error> {
    let (file, _) = common::read_plan(path)?;
    // For the parent's hash; bounded as the plan was (the file may have changed since).
    let mut bytes = Vec::new();
    omaco_graph::input::open_limited(path, omaco_model::planfile::MAX_PLAN_BYTES)
        .and_then(|mut f| std::io::Read::read_to_end(&mut f, &mut bytes))
        .map_err(|e| anyhow!("{}: {e}", path.display()))?;
    let problem = file
        .problem(&path.display().to_string())
        .map_err(errors::plan_file)?;
    Ok((file, bytes, problem))
}

fn out_path(run: &OpsRun, plan: &Path, what: &str) -> PathBuf {
    run.out.clone().unwrap_or_else(|| {
        let stem = plan
            .file_name()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default();
        let stem = stem.strip_suffix(".json").unwrap_or(&stem);
        let stem = stem.strip_suffix(".plan").unwrap_or(stem);
        plan.with_file_name(format!("{stem}.{what}.json"))
    })
}

/// Task node by its label.
fn task_node(inst: &Instance, label: &str) -> Result<usize, String> {
    inst.labels.iter().position(|l| l == label).ok_or_else(|| {
        let known: Vec<&str> = inst.labels.iter().map(String::as_str).take(20).collect();
        format!("no task node {label:?} (task nodes: {})", known.join(", "))
    })
}

#[allow(clippy::too_many_arguments)]
fn run(
    r: &OpsRun,
    plan_path: &Path,
    parent: &PlanFile,
    bytes: &[u8],
    problem: &omaco_model::Problem,
    out: &Path,
    events: Vec<String>,
    go: impl Fn(
        &dyn omaco_solver::Planner,
        &mut dyn omaco_solver::Observer,
        u64,
    ) -> Result<Replanned, replan::ReplanError>,
) -> Result<ExitCode, Error> {
    errors::writable_file(out, "--out")?;
    // Never over the plan it starts from (the parent would be lost).
    errors::not_an_input(out, "--out", &[(plan_path, "plan file")])?;
    let name = r
        .planner
        .clone()
        .unwrap_or_else(|| omaco_solver::DEFAULT_PLANNER.to_string());
    let seed = r.seed.unwrap_or(1);
    let effort = Effort {
        ants: r.ants,
        iterations: r.iterations,
        rollouts: r.rollouts,
        pheromone: None,
    };
    let planner = common::make_planner(
        &name,
        &SolverTable::default(),
        effort,
        PlannerSource::Flag("--planner"),
        &plan_path.display().to_string(),
    )?;
    let started = Instant::now();
    let done = go(planner.as_ref(), &mut Silent, seed).map_err(|e| match e {
        replan::ReplanError::Planner(e) => errors::solver(e, PlannerSource::Flag("--planner")),
        // Already located in the site file.
        replan::ReplanError::Site(m) => anyhow!("{m}"),
        other => anyhow!("{}: {other}", plan_path.display()),
    })?;
    let elapsed = started.elapsed();
    let inst = &done.problem.instance;
    let mut file = PlanFile::new(
        inst,
        &done.plan,
        PlannerInfo {
            name: planner.name().to_string(),
            seed,
            params: planner.params(),
        },
        done.outcome.history.forced_in_plan,
    );
    file.operations = Some(Operations {
        version: omaco_model::planfile::operations_version(inst),
        mode: None,
        state: inst.state.clone(),
        parent: Some(Parent {
            hash: file_hash(bytes),
            kept: done.kept,
            events: events.clone(),
        }),
    });
    file.write(out).map_err(|e| match e {
        omaco_model::planfile::PlanFileError::Io { source, .. } => errors::write(out, &source),
        other => errors::plan_file(other),
    })?;
    let report = omaco_model::check(inst, &done.plan);
    let before = &parent.metrics;
    let m = &file.metrics;
    let mut s = String::new();
    let verdict = if report.violations.is_empty() {
        "FEASIBLE: the whole plan passes the checker across the seam"
    } else {
        "INFEASIBLE: the returned plan breaks a constraint"
    };
    let _ = writeln!(s, "{verdict}");
    let _ = writeln!(
        s,
        "parent        {} ({}, K = {}, J1 {}, J {})",
        plan_path.display(),
        file_hash(bytes),
        problem.instance.horizon,
        common::cost(before.j1),
        common::cost(before.j.unwrap_or(f64::INFINITY)),
    );
    let _ = writeln!(s, "events        {}", events.join("; "));
    let _ = writeln!(
        s,
        "kept          steps 1..={} exactly; planned {} steps from the state at step {}",
        done.kept,
        inst.horizon - done.kept,
        done.kept
    );
    let _ = writeln!(
        s,
        "planner       {} seed {} ({} UAVs after the event)",
        planner.name(),
        seed,
        done.rest_uavs.len()
    );
    let _ = writeln!(
        s,
        "whole plan    J1 {}  J2 {}  J {}  (K = {}, {} swaps)",
        common::cost(m.j1),
        common::cost(m.j2.unwrap_or(f64::INFINITY)),
        common::cost(m.j.unwrap_or(f64::INFINITY)),
        inst.horizon,
        report.swap_count()
    );
    let _ = writeln!(s, "time          {:.3} s", elapsed.as_secs_f64());
    let _ = writeln!(s, "wrote         {}", out.display());
    common::print(&s)?;
    Ok(if report.violations.is_empty() {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(PLAN_BROKEN)
    })
}
