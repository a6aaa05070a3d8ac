//! Planners beyond the colony family, behind the same [`crate::Planner`] trait.
//!
//! Every planner here supplies only a [`Policy`]; plans are flown by the shared
//! [`Builder`], so feasibility, whole edges, taboo, target exclusion and forced-move
//! counting are the rules of `model.md` for all of them. What they are and where they come
//! from: `docs/planners.md`.
//!
//! - [`Random`] (`random`): a uniform choice among the allowed neighbours.
//! - [`Conscientious`] (`conscientious`, `heuristic-conscientious`): the neighbour that has
//!   waited longest, alone or with a closeness term (the reactive agents of the patrolling
//!   literature).
//! - [`GreedyOverdue`] (`greedy-overdue`): the largest pseudo-overdue (18) per metre.
//! - [`Cyclic`] (`cyclic`): one closed tour over all task nodes, the UAVs spread along it.
//! - [`Markov`] (`markov`, `markov-rate`): a Markov chain on the task graph, the
//!   maximal-entropy random walk or a chain whose visit rates follow 1/T_i.
//!
//! The stochastic ones take `rollouts` constructions (default 1), rollout r drawing from
//! [`rng::stream`]`(seed, 0, r)`, run in parallel in chunks and ranked in rollout order by
//! [`crate::better`]; one rollout is one round of [`History::best_per_iteration`]. The
//! scenario's `[solver]` table carries nothing these planners use (its `seed` is the
//! caller's): `rollouts` stays 1 unless a constructor or [`with_rollouts`] sets it.

mod cyclic;
mod ls;
mod markov;
mod reactive;

use omaco_model::{Costs, Plan, Problem, SolverTable};
use rayon::prelude::*;
use serde_json::{Map, Value, json};

use crate::rules::{BuildStats, Builder, Policy};
use crate::{Error, History, Observer, Outcome, Planner, rng};

pub use cyclic::Cyclic;
pub use ls::{OmacoLs, Targets, log_of_plan};
pub use markov::{Chain, Markov, TransitionMatrix, Weighting};
pub use reactive::{Conscientious, GreedyOverdue, Random};

/// What a planner of this module states beyond its `rollouts` and `exclusion` fields;
/// [`rollout_planner!`] makes a [`Planner`] of it.
trait Rollout {
    /// The name the CLI and the plan file use.
    fn label(&self) -> &str;

    /// The parameters recorded after `rollouts` and `exclusion` (a JSON object).
    fn extra_params(&self) -> Value {
        json!({})
    }

    /// Prepares what the policies need and flies them with [`Rollouts::fly`].
    fn plan_rollouts(&self, run: Rollouts<'_>) -> Result<Outcome, Error>;
}

/// `impl Planner` for planners of this module: `params()` are `rollouts`, `exclusion` and
/// [`Rollout::extra_params`]; `plan()` is [`Rollout::plan_rollouts`] with the planner's rollouts
/// and exclusion.
macro_rules! rollout_planner {
    ($($planner:ty),* $(,)?) => {$(
        impl Planner for $planner {
            fn name(&self) -> &str {
                self.label()
            }

            fn params(&self) -> Map<String, Value> {
                let mut m = Map::new();
                m.insert("rollouts".into(), json!(self.rollouts));
                m.insert("exclusion".into(), json!(self.exclusion));
                if let Value::Object(extra) = self.extra_params() {
                    m.extend(extra);
                }
                m
            }

            fn plan(
                &self,
                problem: &Problem,
                seed: u64,
                observer: &mut dyn Observer,
            ) -> Result<Outcome, Error> {
                self.plan_rollouts(Rollouts {
                    problem,
                    seed,
                    rollouts: self.rollouts,
                    exclusion: self.exclusion,
                    observer,
                })
            }
        }
    )*};
}

rollout_planner!(Random, Conscientious, GreedyOverdue, Cyclic, Markov);

/// One `plan()` call of a planner of this module: everything [`run_rollouts`] takes but the
/// policies.
struct Rollouts<'a> {
    problem: &'a Problem,
    seed: u64,
    rollouts: usize,
    exclusion: bool,
    observer: &'a mut dyn Observer,
}

impl Rollouts<'_> {
    /// [`check`]: for a planner to call before it prepares its policies.
    fn check(&self) -> Result<(), Error> {
        check(self.problem, self.rollouts)
    }

    /// [`run_rollouts`] with policies made by `make`.
    fn fly<P, F>(self, make: F) -> Result<Outcome, Error>
    where
        P: Policy + Send,
        F: Fn() -> P,
    {
        run_rollouts(
            self.problem,
            self.seed,
            self.rollouts,
            self.exclusion,
            self.observer,
            make,
        )
    }
}

/// Names of the rollout planners of this module (`omaco-ls`, a search, is listed by
/// [`crate::names`] beside the colonies).
pub const NAMES: &[&str] = &[
    "random",
    "conscientious",
    "heuristic-conscientious",
    "greedy-overdue",
    "cyclic",
    "markov",
    "markov-rate",
];

/// The planner of this module called `name`, if any, with its default parameters (one
/// rollout). The `[solver]` table has no field the rollout planners read; `omaco-ls` takes
/// its effort from `ants` × `iterations`.
pub fn lookup(name: &str, table: &SolverTable) -> Option<Box<dyn Planner>> {
    if name == "omaco-ls" {
        // The effort of the colony run the table describes (Table 1: 15 × 200).
        let d = crate::ColonyParams::default();
        let effort = table.ants.unwrap_or(d.ants) * table.iterations.unwrap_or(d.iterations);
        return Some(Box::new(OmacoLs::new(effort)));
    }
    with_rollouts(name, 1)
}

/// The planner called `name` with `rollouts` constructions, e.g. as many as a colony run
/// makes (ants × iterations), for a comparison at equal effort.
pub fn with_rollouts(name: &str, rollouts: usize) -> Option<Box<dyn Planner>> {
    Some(match name {
        "random" => Box::new(Random::new(rollouts)),
        "conscientious" => Box::new(Conscientious::new(rollouts)),
        "heuristic-conscientious" => Box::new(Conscientious::heuristic(rollouts)),
        "greedy-overdue" => Box::new(GreedyOverdue::new(rollouts)),
        "cyclic" => Box::new(Cyclic::new(rollouts)),
        "markov" => Box::new(Markov::new(Chain::MaxEntropy, rollouts)),
        "markov-rate" => Box::new(Markov::new(Chain::Rate, rollouts)),
        // Its rollouts are its whole effort: constructions in all.
        "omaco-ls" => Box::new(OmacoLs::new(rollouts)),
        _ => return None,
    })
}

/// Most rollouts added to a run whose best plan still forces a move.
const SAFETY_ROLLOUTS: usize = 64;

/// Rollouts run in parallel this many at a time; ranking and observer calls follow, in
/// rollout order, so the chunk size never changes a result.
const CHUNK: usize = 32;

struct Slot<P> {
    builder: Builder,
    policy: P,
    costs: Costs,
}

/// Refuses what no policy of this module can fly (on top of [`crate::check_problem`]).
fn check(problem: &Problem, rollouts: usize) -> Result<(), Error> {
    if rollouts == 0 {
        return Err(Error::Parameter("rollouts = 0 (must be >= 1)".into()));
    }
    crate::check_problem(problem)?;
    let g = &problem.graph;
    if let Some(i) = (0..g.task_count() as u32).find(|&i| g.arcs(i).is_empty()) {
        return Err(Error::Problem(format!("task node {i} has no edge")));
    }
    Ok(())
}

/// The best plan so far of a rollout run: costs, flat paths, counts.
type Best = Option<(Costs, Vec<u32>, BuildStats)>;

/// Counts rollout `s` into `history` and keeps it when it ranks above `best`; returns the
/// best J so far, which it records as one round of the history.
fn rank_rollout<P>(best: &mut Best, history: &mut History, s: &Slot<P>) -> f64 {
    let stats = s.builder.stats();
    history.constructions += 1;
    history.forced_total += stats.forced;
    if best
        .as_ref()
        .is_none_or(|(c, _, bs)| crate::better(&s.costs, &stats, c, bs))
    {
        *best = Some((s.costs, s.builder.flat_paths().to_vec(), stats));
    }
    let best_j = best.as_ref().map_or(f64::INFINITY, |b| b.0.j);
    history.best_per_iteration.push(best_j);
    best_j
}

/// Builds `rollouts` plans with policies made by `make`, rollout r on stream
/// (seed, 0, r), and keeps the best by [`crate::better`] (the first one on ties).
fn run_rollouts<P, F>(
    problem: &Problem,
    seed: u64,
    rollouts: usize,
    exclusion: bool,
    observer: &mut dyn Observer,
    make: F,
) -> Result<Outcome, Error>
where
    P: Policy + Send,
    F: Fn() -> P,
{
    check(problem, rollouts)?;
    let k = problem.instance.horizon;
    let mut slots: Vec<Slot<P>> = (0..CHUNK.min(rollouts))
        .map(|_| Slot {
            builder: Builder::new(problem),
            policy: make(),
            costs: Costs::combine(0.0, 0.0, 1.0),
        })
        .collect();
    let mut best: Best = None;
    let mut history = History::default();
    let mut start = 0;
    while start < rollouts {
        let n = slots.len().min(rollouts - start);
        slots[..n].par_iter_mut().enumerate().for_each(|(z, s)| {
            let mut rng = rng::stream(seed, 0, (start + z) as u64);
            s.costs = s.builder.build(problem, &mut s.policy, exclusion, &mut rng);
        });
        for (z, s) in slots[..n].iter().enumerate() {
            let best_j = rank_rollout(&mut best, &mut history, s);
            observer.on_iteration(start + z + 1, rollouts, best_j);
        }
        start += n;
    }
    // A plan that forces a move is never returned while another rollout may avoid it: up
    // to `SAFETY_ROLLOUTS` more, on streams (seed, 1, r), until one builds without.
    let mut extra = 0;
    while extra < SAFETY_ROLLOUTS && best.as_ref().is_some_and(|b| b.2.forced > 0) {
        let n = slots.len().min(SAFETY_ROLLOUTS - extra);
        slots[..n].par_iter_mut().enumerate().for_each(|(z, s)| {
            let mut rng = rng::stream(seed, 1, (extra + z) as u64);
            s.costs = s.builder.build(problem, &mut s.policy, exclusion, &mut rng);
        });
        for s in &slots[..n] {
            rank_rollout(&mut best, &mut history, s);
        }
        extra += n;
    }
    let (costs, flat, stats) = best.expect("at least one rollout ran");
    history.best_iteration = History::iteration_of_best(&history.best_per_iteration, costs.j);
    history.forced_in_plan = stats.forced;
    history.uncovered_in_plan = stats.uncovered;
    history.taboo_released = stats.taboo_released;
    history.lock_released = stats.lock_released;
    Ok(Outcome {
        plan: Plan::new(flat.chunks(k).map(<[u32]>::to_vec).collect()),
        costs,
        history,
    })
}
