//! Running planners over seeds and keeping what the tables need of each run.

use std::time::Instant;

use omaco_model::privacy::{Privacy, PrivacySettings, privacy};
use omaco_model::{Evaluation, Problem, Report, check, evaluate};
use omaco_solver::{Outcome, Planner, Silent};
use rayon::prelude::*;

/// One planner run on one seed, with its evaluation, checker report and privacy measures.
#[derive(Debug, Clone)]
pub struct Run {
    pub planner: String,
    pub seed: u64,
    pub outcome: Outcome,
    pub eval: Evaluation,
    pub report: Report,
    pub privacy: Privacy,
    /// Wall time of the planner alone.
    pub millis: f64,
}

impl Run {
    pub fn j(&self) -> f64 {
        self.outcome.costs.j
    }

    pub fn j1(&self) -> f64 {
        self.outcome.costs.j1
    }

    /// max over nodes of (max period / T_i), the open tail included: above 1 means a
    /// period was missed.
    pub fn worst_normalised_period(&self, problem: &Problem) -> f64 {
        self.eval
            .per_node
            .iter()
            .map(|s| s.max_period.max(s.tail) / problem.instance.periods[s.index])
            .fold(0.0, f64::max)
    }

    /// Task nodes the plan never visits (constraint (3)).
    pub fn unvisited(&self) -> usize {
        self.eval.per_node.iter().filter(|s| s.visits == 0).count()
    }

    /// Violations of (2): two UAVs on one node at one step.
    pub fn collisions(&self) -> usize {
        self.report.count(omaco_model::Constraint::OneUavPerNode)
    }

    /// J1 = 0 and no constraint broken: J1 of a plan that leaves nodes unvisited can be 0,
    /// and that is no success.
    pub fn punctual_and_feasible(&self) -> bool {
        self.j1() == 0.0 && self.report.is_feasible()
    }

    /// Mean visits per task node.
    pub fn mean_visits(&self) -> f64 {
        let n = self.eval.per_node.len().max(1) as f64;
        self.eval
            .per_node
            .iter()
            .map(|s| s.visits as f64)
            .sum::<f64>()
            / n
    }

    /// Mean over nodes of the mean actual period (nodes without a period left out).
    pub fn mean_period(&self) -> f64 {
        let v: Vec<f64> = self
            .eval
            .per_node
            .iter()
            .filter(|s| !s.periods.is_empty())
            .map(|s| s.mean_period)
            .collect();
        v.iter().sum::<f64>() / v.len().max(1) as f64
    }

    pub fn intruder(&self) -> f64 {
        self.privacy.headline_intruder_success().unwrap_or(f64::NAN)
    }
}

/// Runs `planner` on every seed, in parallel across seeds; results in seed order.
pub fn run_seeds(
    problem: &Problem,
    planner: &dyn Planner,
    seeds: &[u64],
) -> Result<Vec<Run>, omaco_solver::Error> {
    let settings = PrivacySettings::default();
    seeds
        .par_iter()
        .map(|&seed| {
            let t = Instant::now();
            let outcome = planner.plan(problem, seed, &mut Silent)?;
            let millis = t.elapsed().as_secs_f64() * 1e3;
            let inst = &problem.instance;
            Ok(Run {
                planner: planner.name().to_string(),
                seed,
                eval: evaluate(inst, &outcome.plan),
                report: check(inst, &outcome.plan),
                privacy: privacy(inst, &outcome.plan, &settings),
                outcome,
                millis,
            })
        })
        .collect()
}

/// The run of median J (lower median; infinite J ranks last): the one a figure shows.
pub fn median_run(runs: &[Run]) -> &Run {
    let mut idx: Vec<usize> = (0..runs.len()).collect();
    idx.sort_by(|&a, &b| {
        runs[a]
            .j()
            .total_cmp(&runs[b].j())
            .then(runs[a].seed.cmp(&runs[b].seed))
    });
    &runs[idx[(idx.len() - 1) / 2]]
}
