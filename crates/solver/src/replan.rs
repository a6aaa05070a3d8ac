//! Replanning a flown plan after an event, and continuing a plan past its horizon
//! (`docs/operations.md`).
//!
//! The event happens at step `at`: steps 1..=`at` are kept exactly as flown (the lost UAV's
//! last position is at `at`, a new UAV stands on its node at `at`). The rest is planned by
//! any planner from the state at `at`: every task node's waiting carried over, and each
//! UAV that is mid-edge at `at` finishes that edge ([`omaco_model::State`], which the
//! shared [`crate::rules::Builder`] starts from). The result is one plan over the whole
//! horizon, on an instance whose spans say which UAV flies when; the model's checker
//! verifies it across the seam like any plan.

use omaco_model::{HorizonMode, Instance, Plan, Problem, Span, State, state_at};

use crate::{Error, Observer, Outcome, Planner};

/// The task node UAV `m` next stands on: its start, or from a state the end of the edge it
/// is flying at step 1. For planners that place UAVs on task nodes (tours).
pub fn heading(problem: &Problem, m: usize) -> u32 {
    let inst = &problem.instance;
    let s = inst.starts[m];
    if inst.is_task(s) {
        return s;
    }
    let q = inst.state.as_ref().and_then(|st| st.previous(m));
    match (q, problem.graph.edge_of_virtual(s)) {
        (Some(q), Some(e)) => {
            let e = problem.graph.edge(e);
            let off_a = s - e.first_virtual + 1;
            if e.node_at(e.a, off_a - 1) == q {
                e.b
            } else {
                e.a
            }
        }
        _ => 0,
    }
}

/// What changes at the event step.
#[derive(Debug, Clone, PartialEq)]
pub enum Event {
    /// UAV `m` (0-based, in the parent plan) is lost after step `at`.
    Lose(usize),
    /// A new UAV stands on task node `node` at step `at`.
    AddUav(u32),
    /// Task node `node`'s expected period becomes `seconds` (for the whole plan: the file
    /// holds one T_i per node).
    Period { node: usize, seconds: f64 },
}

/// Why a replan request was refused.
#[derive(Debug, thiserror::Error)]
pub enum ReplanError {
    #[error("step {at} is out of range: the kept steps must lie in 1..={max}")]
    Step { at: usize, max: usize },
    #[error("UAV {uav} does not exist (the plan has {count} UAVs)")]
    UnknownUav { uav: usize, count: usize },
    #[error("UAV {uav} does not fly at step {at}")]
    NotFlying { uav: usize, at: usize },
    #[error("node {node} is not a task node (the plan has {count})")]
    UnknownNode { node: u32, count: usize },
    #[error("node {node} is taken at step {at} (by UAV {by}); a new UAV needs a free node")]
    Occupied { node: u32, at: usize, by: usize },
    #[error("period {seconds} of node {node} must be a finite number > 0")]
    Period { node: usize, seconds: f64 },
    #[error("no UAV is left to fly after step {at}")]
    NoFleet { at: usize },
    #[error("the horizon {horizon} must be longer than the kept steps ({at})")]
    Horizon { horizon: usize, at: usize },
    #[error(
        "the site's steps last {site} s, the plan's {plan} s: give [world] the plan's segment_length / speed"
    )]
    SiteStep { plan: f64, site: f64 },
    #[error("{0}")]
    Site(String),
    #[error("node {node:?} moved from ({}, {}) to ({}, {}); a node of the plan keeps its position", from[0], from[1], to[0], to[1])]
    SiteMoved {
        node: String,
        from: [f64; 2],
        to: [f64; 2],
    },
    #[error("node {node:?} was removed after step {last}; adding it back is not supported")]
    SiteReadded { node: String, last: usize },
    #[error(
        "edge {a}-{b} has {site} segments in the site and {plan} in the plan; a kept edge keeps its length"
    )]
    SiteSegments {
        a: String,
        b: String,
        plan: u32,
        site: u32,
    },
    #[error(
        "edge {a}-{b} is dropped, but UAV {uav} flies it at step {step}, which is kept (steps before the event and each UAV's edge at it stay as flown)"
    )]
    SiteEdgeFlown {
        a: String,
        b: String,
        step: usize,
        uav: usize,
    },
    #[error(
        "UAV {uav} is on {node} at step {at}, which the site removes: it cannot fly on from there on the new site; replan at another step ({hint})"
    )]
    SiteStranded {
        uav: usize,
        at: usize,
        node: String,
        hint: String,
    },
    #[error("the site changes no node and no edge of the plan")]
    SiteUnchanged,
    #[error(transparent)]
    Planner(#[from] Error),
}

impl ReplanError {
    /// Whether the error is about the new site file (`resite`), not the plan or the events.
    pub fn is_site(&self) -> bool {
        matches!(
            self,
            ReplanError::SiteStep { .. }
                | ReplanError::Site(_)
                | ReplanError::SiteMoved { .. }
                | ReplanError::SiteReadded { .. }
                | ReplanError::SiteSegments { .. }
                | ReplanError::SiteEdgeFlown { .. }
                | ReplanError::SiteStranded { .. }
                | ReplanError::SiteUnchanged
        )
    }
}

/// A replanned plan and what was planned to make it.
#[derive(Debug, Clone)]
pub struct Replanned {
    /// The whole problem: new horizon, new periods, the spans of UAVs that join or leave.
    pub problem: Problem,
    /// The whole plan: steps 1..=`kept` are the parent's.
    pub plan: Plan,
    /// The problem the planner solved: step 1 is step `kept` of the whole plan.
    pub rest: Problem,
    /// The planner's outcome on `rest`.
    pub outcome: Outcome,
    pub kept: usize,
    /// For each UAV of `rest`, its index in the whole plan.
    pub rest_uavs: Vec<usize>,
}

/// The whole problem after the events, and the problem of the steps from `at` on, with the
/// map from the latter's UAVs to the former's. Validates the events.
pub fn split(
    problem: &Problem,
    plan: &Plan,
    at: usize,
    horizon: usize,
    events: &[Event],
) -> Result<(Problem, Problem, Vec<usize>), ReplanError> {
    let inst = &problem.instance;
    let max = inst.horizon;
    if at == 0 || at > max {
        return Err(ReplanError::Step { at, max });
    }
    if horizon <= at {
        return Err(ReplanError::Horizon { horizon, at });
    }
    let flown = state_at(inst, plan, at).ok_or(ReplanError::Step { at, max })?;
    let count = plan.paths.len();
    let mut periods = inst.periods.clone();
    let mut lost = vec![false; count];
    let mut added: Vec<u32> = Vec::new();
    for e in events {
        match *e {
            Event::Lose(m) => {
                if m >= count {
                    return Err(ReplanError::UnknownUav { uav: m + 1, count });
                }
                if flown.positions[m].is_none() {
                    return Err(ReplanError::NotFlying { uav: m + 1, at });
                }
                lost[m] = true;
            }
            Event::AddUav(node) => {
                if node as usize >= inst.task_count {
                    return Err(ReplanError::UnknownNode {
                        node,
                        count: inst.task_count,
                    });
                }
                let by = flown
                    .positions
                    .iter()
                    .position(|&p| p == Some(node))
                    .map(|m| m + 1)
                    .or_else(|| added.iter().position(|&a| a == node).map(|a| count + a + 1));
                if let Some(by) = by {
                    return Err(ReplanError::Occupied { node, at, by });
                }
                added.push(node);
            }
            Event::Period { node, seconds } => {
                if node >= inst.task_count {
                    return Err(ReplanError::UnknownNode {
                        node: node as u32,
                        count: inst.task_count,
                    });
                }
                if !(seconds.is_finite() && seconds > 0.0) {
                    return Err(ReplanError::Period { node, seconds });
                }
                periods[node] = seconds;
            }
        }
    }
    // The whole instance: who flies when, over the new horizon.
    let mut spans = Vec::with_capacity(count + added.len());
    let mut rest_uavs = Vec::new();
    let mut rest_starts = Vec::new();
    let mut previous = Vec::new();
    for (m, (&position, &is_lost)) in flown.positions.iter().zip(&lost).enumerate() {
        let (first, len) = inst.span(m);
        let first = first + 1;
        let last = match position {
            None => first + len - 1,
            Some(_) if is_lost => at,
            Some(node) => {
                rest_uavs.push(m);
                rest_starts.push(node);
                previous.push(flown.state.previous[m]);
                horizon
            }
        };
        spans.push(Span { first, last });
    }
    for &node in &added {
        rest_uavs.push(spans.len());
        rest_starts.push(node);
        previous.push(None);
        spans.push(Span {
            first: at,
            last: horizon,
        });
    }
    if rest_uavs.is_empty() {
        return Err(ReplanError::NoFleet { at });
    }
    let mut whole = problem.clone();
    // An event or a plan beyond the lap breaks a loop: the result is an ordinary plan
    // (`lap` flies a loop again instead).
    whole.instance.cost.mode = HorizonMode::Once;
    whole.scenario.cost.mode = HorizonMode::Once;
    let wi: &mut Instance = &mut whole.instance;
    wi.horizon = horizon;
    wi.periods = periods.clone();
    wi.starts.extend(added.iter().copied());
    let full = spans.iter().all(|s| s.first == 1 && s.last == horizon);
    wi.spans = (!full).then_some(spans);
    // Task nodes still counting at the old end count to the new one (a continuation).
    let old_k = inst.horizon;
    if let Some(ts) = wi.task_spans.as_mut() {
        for t in ts.iter_mut().filter(|t| t.last == old_k) {
            t.last = horizon;
        }
    }
    whole.scenario.steps = horizon;
    whole.scenario.periods = periods.clone();

    let mut rest = problem.clone();
    rest.instance.cost.mode = HorizonMode::Once;
    rest.scenario.cost.mode = HorizonMode::Once;
    let ri = &mut rest.instance;
    ri.horizon = horizon - at + 1;
    ri.periods = periods.clone();
    ri.starts = rest_starts.clone();
    ri.spans = None;
    // The rest's step 1 is step `at`: a node's span shifted there (an empty one, 1..=0,
    // for a node removed before the event: it counts for nothing in the rest).
    ri.task_spans = whole.instance.task_spans.as_ref().map(|ts| {
        ts.iter()
            .map(|t| Span {
                first: t.first.max(at) - at + 1,
                last: (t.last + 1).saturating_sub(at),
            })
            .collect()
    });
    ri.state = Some(State {
        waiting_steps: flown.state.waiting_steps.clone(),
        previous,
    });
    rest.scenario.steps = ri.horizon;
    rest.scenario.periods = periods;
    // A scenario's starts are task nodes; the planners read the instance's.
    rest.scenario.starts = rest_starts
        .iter()
        .map(|&s| {
            let s = s as usize;
            if s < inst.task_count {
                s
            } else {
                let e = problem.graph.edge_of_virtual(s as u32).expect("virtual");
                problem.graph.edge(e).b as usize
            }
        })
        .collect();
    Ok((whole, rest, rest_uavs))
}

/// Replans `plan` (made on `problem`) after `events` at step `at`, over `horizon` steps in
/// all (the parent's horizon to replan, more to continue), with `planner` and `seed`.
#[allow(clippy::too_many_arguments)]
pub fn replan(
    problem: &Problem,
    plan: &Plan,
    at: usize,
    horizon: usize,
    events: &[Event],
    planner: &dyn Planner,
    seed: u64,
    observer: &mut dyn Observer,
) -> Result<Replanned, ReplanError> {
    let (whole, rest, rest_uavs) = split(problem, plan, at, horizon, events)?;
    let outcome = planner.plan(&rest, seed, observer)?;
    let plan = glue(problem, plan, &whole, at, &rest_uavs, &outcome.plan);
    Ok(Replanned {
        problem: whole,
        plan,
        rest,
        outcome,
        kept: at,
        rest_uavs,
    })
}

/// Continues `plan` by `steps` more steps from its final state.
pub fn continue_plan(
    problem: &Problem,
    plan: &Plan,
    steps: usize,
    planner: &dyn Planner,
    seed: u64,
    observer: &mut dyn Observer,
) -> Result<Replanned, ReplanError> {
    let k = problem.instance.horizon;
    replan(problem, plan, k, k + steps, &[], planner, seed, observer)
}

/// The whole plan: each parent path up to step `at`, then the rest's path of that UAV from
/// its second step (its first is step `at`, kept).
pub fn glue(
    parent_problem: &Problem,
    parent: &Plan,
    whole: &Problem,
    at: usize,
    rest_uavs: &[usize],
    rest: &Plan,
) -> Plan {
    let pi = &parent_problem.instance;
    let mut paths: Vec<Vec<u32>> = Vec::with_capacity(whole.instance.uav_count());
    for (m, p) in parent.paths.iter().enumerate() {
        let (first, _) = pi.span(m);
        let keep = (at.saturating_sub(first)).min(p.len());
        paths.push(p[..keep].to_vec());
    }
    while paths.len() < whole.instance.uav_count() {
        paths.push(Vec::new());
    }
    for (u, &m) in rest_uavs.iter().enumerate() {
        let r = &rest.paths[u];
        if m < parent.paths.len() {
            paths[m].extend_from_slice(r.get(1..).unwrap_or(&[]));
        } else {
            paths[m].extend_from_slice(r);
        }
    }
    Plan::new(paths)
}

/// The reference "survivors keep their old paths": the parent plan with the lost UAVs'
/// paths cut after step `at` (no replanning at all).
pub fn keep_old_paths(
    problem: &Problem,
    plan: &Plan,
    at: usize,
    lost: &[usize],
) -> Result<(Problem, Plan), ReplanError> {
    let events: Vec<Event> = lost.iter().map(|&m| Event::Lose(m)).collect();
    let k = problem.instance.horizon;
    let (whole, _, _) = split(problem, plan, at, k, &events)?;
    let paths = plan
        .paths
        .iter()
        .enumerate()
        .map(|(m, p)| {
            let (_, len) = whole.instance.span(m);
            p[..len.min(p.len())].to_vec()
        })
        .collect();
    Ok((whole, Plan::new(paths)))
}

/// A loop plan flown `laps` times back to back (`HorizonMode::Loop`: every UAV is back at
/// its start at step K + 1, so lap two begins where lap one began): a loop plan of
/// `laps` · K steps whose cyclic reading is the lap's. No planning: `omaco continue` on a
/// loop plan. `None` when the plan is no loop plan or `laps` is 0.
pub fn lap(problem: &Problem, plan: &Plan, laps: usize) -> Option<(Problem, Plan)> {
    let inst = &problem.instance;
    if !inst.is_loop() || laps == 0 || inst.spans.is_some() || inst.state.is_some() {
        return None;
    }
    let mut whole = problem.clone();
    whole.instance.horizon = inst.horizon * laps;
    whole.scenario.steps = whole.instance.horizon;
    let paths = plan.paths.iter().map(|p| p.repeat(laps)).collect();
    Some((whole, Plan::new(paths)))
}
