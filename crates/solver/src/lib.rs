//! # omaco-solver
//!
//! Planners behind one trait, [`Planner`]: given a [`Problem`], a seed and an
//! [`Observer`], return a plan and its [`History`]. The CLI and the reproduction call
//! planners only through this trait and [`by_name`].
//!
//! - [`rules`]: the construction engine every planner shares (decisions at task nodes,
//!   whole edges, taboo, target exclusion, the feasibility rule and the fallback order of
//!   `model.md`); a planner only supplies a [`rules::Policy`] that scores moves.
//! - [`colony`]: the ant-colony family as parts (heuristic, greedy term, exclusion,
//!   deposit, pheromone layout); OMACO and classic ACO are two configurations.
//!
//! Randomness comes only from the seed: each unit of parallel work draws from its own
//! stream derived from (seed, iteration, ant) ([`rng::stream`]), so a result does not
//! depend on the number of threads. This crate does no I/O.

pub mod budget;
pub mod colony;
mod crew;
mod home;
pub mod locality;
pub mod planners;
pub mod replan;
pub mod resite;
pub mod rng;
pub mod rules;
pub mod sizing;

use omaco_model::{Costs, Plan, Problem, SolverTable};
use serde_json::{Map, Value};

pub use colony::{Colony, ColonyConfig, ColonyParams, Deposit, Heuristic, Layout};
pub use rng::Rng;

/// Why a planner could not run.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    #[error("unknown planner {name:?}; known planners: {known}")]
    UnknownPlanner { name: String, known: String },
    #[error("bad planner parameter: {0}")]
    Parameter(String),
    #[error("the problem cannot be planned: {0}")]
    Problem(String),
}

/// Progress hooks, called between iterations on the caller's thread.
pub trait Observer {
    /// After iteration `iteration` (1-based) of `total`, with the best J so far.
    fn on_iteration(&mut self, _iteration: usize, _total: usize, _best_j: f64) {}
}

/// An observer that ignores everything.
#[derive(Debug, Default, Clone, Copy)]
pub struct Silent;

impl Observer for Silent {}

/// How a run went.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct History {
    /// Best J so far after each iteration (+infinity while no finite J was found).
    pub best_per_iteration: Vec<f64>,
    /// The iteration of the best (`model.md`): the first (1-based) iteration whose
    /// best-so-far J equals the returned plan's J; later changes that keep J (a lower J1,
    /// a clean plan over an unclean one of the same J) do not move it.
    pub best_iteration: usize,
    /// Constructions (ants × iterations, or rollouts).
    pub constructions: usize,
    /// Forced moves over all constructions.
    pub forced_total: usize,
    /// Forced moves in the returned plan (the checker reports what they broke).
    pub forced_in_plan: usize,
    /// Task nodes the returned plan never visits (the checker reports them as (3)).
    pub uncovered_in_plan: usize,
    /// Decisions of the returned plan where the taboo was dropped (dead ends included).
    pub taboo_released: usize,
    /// Decisions of the returned plan where the lock was dropped.
    pub lock_released: usize,
}

impl History {
    /// The first 1-based iteration whose best-so-far J equals `final_j` (0 when none does,
    /// which a planner's own history never gives: its last entry is `final_j`).
    pub fn iteration_of_best(best_per_iteration: &[f64], final_j: f64) -> usize {
        best_per_iteration
            .iter()
            .position(|&j| j == final_j)
            .map_or(0, |i| i + 1)
    }
}

/// A planner's answer.
#[derive(Debug, Clone, PartialEq)]
pub struct Outcome {
    pub plan: Plan,
    /// Costs of `plan`, by the model's evaluator.
    pub costs: Costs,
    pub history: History,
}

/// Every planner implements this. Swapping planners is choosing another implementation.
pub trait Planner: Send + Sync + std::fmt::Debug {
    /// The name the CLI and the plan file use.
    fn name(&self) -> &str;

    /// The parameters, as the plan file records them.
    fn params(&self) -> Map<String, Value>;

    /// Plans the problem. The same seed gives the same outcome on any number of threads.
    fn plan(
        &self,
        problem: &Problem,
        seed: u64,
        observer: &mut dyn Observer,
    ) -> Result<Outcome, Error>;
}

/// The planner used when neither the command line nor the scenario names one: the
/// strongest we have (`docs/quality.md`). The paper scenarios name `omaco` themselves.
pub const DEFAULT_PLANNER: &str = "omaco-ls";

/// Names [`by_name`] knows: the colony configurations, `omaco-ls`, then
/// [`planners::NAMES`].
pub fn names() -> Vec<&'static str> {
    let mut v = vec!["omaco", "aco", "omaco-ls"];
    v.extend_from_slice(planners::NAMES);
    v
}

/// The planner called `name`, configured by a scenario's `[solver]` table.
pub fn by_name(name: &str, table: &SolverTable) -> Result<Box<dyn Planner>, Error> {
    Ok(match name {
        "omaco" => Box::new(Colony::new(ColonyConfig::omaco().with_table(table))),
        "aco" => Box::new(Colony::new(ColonyConfig::aco().with_table(table))),
        other => {
            if let Some(p) = planners::lookup(other, table) {
                return Ok(p);
            }
            return Err(Error::UnknownPlanner {
                name: name.to_string(),
                known: names().join(", "),
            });
        }
    })
}

/// Refuses problems no planner can fly: no UAV, no step, starts that are not task nodes.
pub(crate) fn check_problem(problem: &Problem) -> Result<(), Error> {
    let inst = &problem.instance;
    if inst.uav_count() == 0 {
        return Err(Error::Problem("no UAV".into()));
    }
    if inst.horizon == 0 {
        return Err(Error::Problem("a horizon of 0 steps".into()));
    }
    if inst.is_loop() {
        check_loop(problem)?;
    }
    // From a state, a UAV may stand on a virtual node when the node before it is known.
    let previous = |m: usize| inst.state.as_ref().and_then(|st| st.previous(m));
    if let Some((m, s)) =
        (inst.starts.iter().enumerate()).find(|&(m, &s)| !inst.is_task(s) && previous(m).is_none())
    {
        return Err(Error::Problem(format!(
            "start {s} of UAV {} is not a task node",
            m + 1
        )));
    }
    Ok(())
}

/// A loop problem (`HorizonMode::Loop`) no planner can fly: a state or spans, UAVs that
/// share a start, or a start with no closed walk of exactly K steps.
fn check_loop(problem: &Problem) -> Result<(), Error> {
    let inst = &problem.instance;
    if inst.state.is_some() || inst.spans.is_some() {
        return Err(Error::Problem(
            "a loop plan starts cold and flies every UAV over the whole lap".into(),
        ));
    }
    for (m, s) in inst.starts.iter().enumerate() {
        if let Some(o) = inst.starts[..m].iter().position(|t| t == s) {
            return Err(Error::Problem(format!(
                "UAVs {} and {} share start {s}: in a loop both would arrive there at step K + 1",
                o + 1,
                m + 1
            )));
        }
    }
    let g = &problem.graph;
    let arcs = omaco_model::looping::task_arcs(g);
    for (m, &s) in inst.starts.iter().enumerate() {
        omaco_model::looping::closed_walk(&arcs, s as usize, inst.horizon).map_err(|why| {
            Error::Problem(format!(
                "no loop of {} steps from the start of UAV {}: {why}",
                inst.horizon,
                m + 1
            ))
        })?;
    }
    Ok(())
}

/// Whether result `a` ranks above `b`: plans without a forced move and without an
/// unvisited task node first, then lower J, then lower J1. Every planner ranks plans so.
pub fn better(
    a: &Costs,
    a_stats: &rules::BuildStats,
    b: &Costs,
    b_stats: &rules::BuildStats,
) -> bool {
    colony::better(a, a_stats, b, b_stats)
}
