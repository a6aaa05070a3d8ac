//! Fleet sizing (`docs/sizing.md`): from the model's lower bound upwards, the smallest
//! number of UAVs for which a planner meets every period (J1 = 0, no broken constraint)
//! in a stated share of seeds; and for a fixed fleet the tightest common factor on the
//! periods that the planner meets. The planner is any [`Planner`]; seeds run in parallel,
//! each deterministic, so a result does not depend on the number of threads.

use omaco_model::bounds::{self, FleetBound};
use omaco_model::privacy::{PrivacySettings, privacy};
use omaco_model::{Costs, Plan, Problem, Reading, Scenario, check};
use rayon::prelude::*;

use crate::{Error, Outcome, Planner, Silent};

/// What a sizing run asks.
#[derive(Debug, Clone)]
pub struct Settings {
    /// The seeds every fleet is planned with.
    pub seeds: Vec<u64>,
    /// The share of seeds (0, 1] that must meet the periods.
    pub share: f64,
    /// The reading of J1 that "meets the periods" uses.
    pub reading: Reading,
}

/// One planner run of a trial.
#[derive(Debug, Clone)]
pub struct Run {
    pub seed: u64,
    pub costs: Costs,
    /// Constraints (2)-(6) broken (the checker's count).
    pub violations: usize,
    /// No broken constraint and J1 = 0.
    pub met: bool,
}

/// A fleet size (or period factor) tried over all seeds.
#[derive(Debug, Clone)]
pub struct Trial {
    pub uavs: usize,
    /// The factor on every period (1 for fleet sizing).
    pub factor: f64,
    pub runs: Vec<Run>,
    /// Runs that met the periods / runs.
    pub met_share: f64,
    /// The best run's plan (the solver's ranking), its seed and costs.
    pub best_seed: u64,
    pub best_plan: Plan,
    pub best_costs: Costs,
    /// Forced moves in the best plan (the plan file records them).
    pub best_forced: usize,
    /// Intruder success at τ = 0.5 T_i of the best plan (`privacy.rs`).
    pub intruder: f64,
    /// Lower bound on J for this fleet with J1 = 0 ([`bounds::j_lower_met`]).
    pub j_bound: f64,
    /// Upper bound on the minimum entropy with J1 = 0.
    pub entropy_bound: f64,
    /// The problem planned (its instance under the sizing reading).
    pub problem: Problem,
}

impl Trial {
    pub fn met(&self, share: f64) -> bool {
        // Shares compare as counts so that 0.8 of 5 seeds means 4, not 3.9999.
        let met = self.runs.iter().filter(|r| r.met).count() as f64;
        met + 1e-9 >= share * self.runs.len() as f64
    }
}

/// The scenario's problem under `reading`, its periods times `factor`.
pub fn problem_for(scenario: &Scenario, reading: Reading, factor: f64) -> Result<Problem, Error> {
    let mut s = scenario.clone();
    s.cost.reading = reading;
    for t in &mut s.periods {
        *t *= factor;
    }
    s.problem().map_err(|e| Error::Problem(e.to_string()))
}

/// Plans `problem` with every seed (in parallel) and summarises the runs.
pub fn trial(problem: Problem, planner: &dyn Planner, settings: &Settings) -> Result<Trial, Error> {
    let instance = &problem.instance;
    let outcomes: Vec<Result<(u64, Outcome, usize), Error>> = settings
        .seeds
        .par_iter()
        .map(|&seed| {
            let out = planner.plan(&problem, seed, &mut Silent)?;
            let violations = check(instance, &out.plan).total();
            Ok((seed, out, violations))
        })
        .collect();
    let mut runs = Vec::with_capacity(outcomes.len());
    let mut best: Option<(u64, Outcome)> = None;
    let mut best_violations = 0usize;
    for o in outcomes {
        let (seed, out, violations) = o?;
        runs.push(Run {
            seed,
            costs: out.costs,
            violations,
            met: violations == 0 && out.costs.j1 == 0.0,
        });
        let replace = match &best {
            None => true,
            Some((_, b)) => rank(&out, violations) < rank(b, best_violations),
        };
        if replace {
            best_violations = violations;
        }
        if replace {
            best = Some((seed, out));
        }
    }
    let Some((best_seed, best)) = best else {
        return Err(Error::Parameter("sizing needs at least one seed".into()));
    };
    let met = runs.iter().filter(|r| r.met).count();
    let intruder = privacy(instance, &best.plan, &PrivacySettings::default())
        .headline_intruder_success()
        .unwrap_or(0.0);
    let entropy_bound = (0..instance.task_count)
        .map(|i| bounds::entropy_bound_met(instance, i))
        .fold(f64::INFINITY, f64::min);
    Ok(Trial {
        uavs: instance.uav_count(),
        factor: 1.0,
        met_share: met as f64 / runs.len() as f64,
        runs,
        best_seed,
        best_costs: best.costs,
        best_forced: best.history.forced_in_plan,
        best_plan: best.plan,
        intruder,
        j_bound: bounds::j_lower_met(instance),
        entropy_bound: if entropy_bound.is_finite() {
            entropy_bound
        } else {
            0.0
        },
        problem,
    })
}

/// The order of plans, as the solver ranks them: clean ones first (no broken constraint,
/// no forced move, every node visited), then J, then J1; earlier seeds win ties.
fn rank(o: &Outcome, violations: usize) -> (bool, f64, f64) {
    let dirty = violations > 0 || o.history.forced_in_plan > 0 || o.history.uncovered_in_plan > 0;
    (dirty, o.costs.j, o.costs.j1)
}

/// The answer of [`size_fleet`].
#[derive(Debug)]
pub struct Sizing {
    /// The lower bound (under the sizing reading), with its arguments.
    pub bound: FleetBound,
    /// Every fleet tried, in increasing size.
    pub trials: Vec<Trial>,
    /// The smallest fleet that met the share, when one did.
    pub smallest: Option<usize>,
    /// Why the search stopped without an answer, if it did.
    pub stopped: Option<String>,
}

/// From the lower bound up to `max_uavs`: the smallest fleet whose runs meet the periods
/// in `settings.share` of the seeds, and the fleet one larger beside it. `progress` hears
/// of every trial as it ends.
pub fn size_fleet(
    scenario: &Scenario,
    planner: &dyn Planner,
    settings: &Settings,
    max_uavs: usize,
    progress: &mut dyn FnMut(&Trial),
) -> Result<Sizing, Error> {
    let base = problem_for(scenario, settings.reading, 1.0)?;
    let bound = bounds::fleet_bound(&base.instance, settings.reading);
    let mut out = Sizing {
        bound: bound.clone(),
        trials: Vec::new(),
        smallest: None,
        stopped: None,
    };
    let Some(first) = bound.uavs else {
        out.stopped = Some("no fleet of any size meets these periods (the bound)".into());
        return Ok(out);
    };
    let nodes = scenario.topology.node_count();
    let top = max_uavs.min(nodes);
    let mut m = first.max(1);
    if m > top {
        out.stopped = Some(format!(
            "the bound is {m} UAVs, above the limit of {top} (--max-uavs, or one UAV per task node)"
        ));
        return Ok(out);
    }
    while m <= top {
        let fleet = match scenario.with_fleet(m) {
            Ok(f) => f,
            Err(e) => {
                out.stopped = Some(format!("no valid starts for {m} UAVs: {e}"));
                break;
            }
        };
        let t = trial(
            problem_for(&fleet, settings.reading, 1.0)?,
            planner,
            settings,
        )?;
        progress(&t);
        let met = t.met(settings.share);
        out.trials.push(t);
        if let Some(s) = out.smallest {
            // The row for the smallest fleet + 1 is done.
            let _ = s;
            break;
        }
        if met {
            out.smallest = Some(m);
        }
        m += 1;
    }
    if out.smallest.is_none() && out.stopped.is_none() {
        out.stopped = Some(format!(
            "no fleet up to {top} UAVs met the periods in the share of seeds"
        ));
    }
    Ok(out)
}

/// The answer of [`scale_periods`].
#[derive(Debug)]
pub struct Scaling {
    /// The bound: below this factor no plan of this fleet meets the periods.
    pub bound: f64,
    /// Every factor tried, in the order tried.
    pub trials: Vec<Trial>,
    /// The smallest factor tried that met the share, when one did.
    pub factor: Option<f64>,
}

/// For the scenario's own fleet: the smallest common factor on all periods that the
/// planner meets in `settings.share` of the seeds, by bisection from the bound to a
/// factor that is met, to a relative `tolerance`.
pub fn scale_periods(
    scenario: &Scenario,
    planner: &dyn Planner,
    settings: &Settings,
    tolerance: f64,
    progress: &mut dyn FnMut(&Trial),
) -> Result<Scaling, Error> {
    let base = problem_for(scenario, settings.reading, 1.0)?;
    let m = scenario.uav_count();
    let bound = bounds::min_period_factor(&base.instance, m, settings.reading);
    let mut out = Scaling {
        bound,
        trials: Vec::new(),
        factor: None,
    };
    if !bound.is_finite() {
        return Ok(out);
    }
    let mut run = |factor: f64, out: &mut Scaling| -> Result<bool, Error> {
        let mut t = trial(
            problem_for(scenario, settings.reading, factor)?,
            planner,
            settings,
        )?;
        t.factor = factor;
        progress(&t);
        let met = t.met(settings.share);
        out.trials.push(t);
        Ok(met)
    };
    // Every plan meets periods of the whole horizon: the top of the search.
    let span = scenario.steps.max(2) as f64 * scenario.step_seconds();
    let t_min = scenario
        .periods
        .iter()
        .copied()
        .fold(f64::INFINITY, f64::min);
    let top = (span / t_min).max(bound) * 1.01;
    let mut lo = bound;
    if run(lo, &mut out)? {
        out.factor = Some(lo);
        return Ok(out);
    }
    let mut hi = bound.max(1.0);
    loop {
        if hi > lo && run(hi, &mut out)? {
            break;
        }
        lo = lo.max(hi);
        if hi >= top {
            return Ok(out); // the planner breaks a constraint whatever the periods
        }
        hi = (hi * 2.0).min(top);
    }
    while hi - lo > tolerance * hi {
        let mid = 0.5 * (lo + hi);
        if run(mid, &mut out)? {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    out.factor = Some(hi);
    Ok(out)
}
