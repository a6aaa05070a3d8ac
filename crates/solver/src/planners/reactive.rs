//! One-step reactive planners: each decision looks only at the neighbours of the node the
//! UAV stands on and at the shared waiting times f_{k,j}.

use omaco_graph::{Arc, Discretised};
use serde_json::{Value, json};

use super::{Rollout, Rollouts};
use crate::rules::{Decision, Policy, Selection};
use crate::{Error, Outcome};

/// `random`: a uniform choice among the allowed task neighbours (the random reactive
/// agent of the patrolling literature). No target exclusion.
#[derive(Debug, Clone, PartialEq)]
pub struct Random {
    /// Constructions; the best one is returned.
    pub rollouts: usize,
    pub exclusion: bool,
}

impl Random {
    /// `rollouts` constructions, e.g. Z · N_c to match a colony run.
    pub fn new(rollouts: usize) -> Self {
        Random {
            rollouts,
            exclusion: false,
        }
    }
}

#[derive(Debug, Clone, Copy)]
struct Uniform;

impl Policy for Uniform {
    fn selection(&self) -> Selection {
        Selection::Roulette
    }

    #[inline]
    fn score(&mut self, _d: &Decision<'_>, _arc_index: usize, _arc: &Arc) -> f64 {
        1.0
    }

    fn score_some(
        &mut self,
        _d: &Decision<'_>,
        _base: usize,
        _arcs: &[Arc],
        _locals: &[u32],
        out: &mut [f64],
    ) -> bool {
        out.fill(1.0);
        true
    }
}

impl Rollout for Random {
    fn label(&self) -> &str {
        "random"
    }

    fn plan_rollouts(&self, run: Rollouts<'_>) -> Result<Outcome, Error> {
        run.fly(|| Uniform)
    }
}

/// `conscientious`: the neighbour that has waited longest (largest f_{k,j}), ties broken
/// by the stream. `heuristic-conscientious` (`heuristic = true`): the largest
/// min–max-normalised waiting time plus min–max-normalised closeness over the neighbours,
/// as Portugal & Rocha's HCR. Waiting times are the fleet's (shared idleness). No target
/// exclusion by default, as the reactive agents have none.
#[derive(Debug, Clone, PartialEq)]
pub struct Conscientious {
    pub heuristic: bool,
    pub rollouts: usize,
    pub exclusion: bool,
}

impl Conscientious {
    pub fn new(rollouts: usize) -> Self {
        Conscientious {
            heuristic: false,
            rollouts,
            exclusion: false,
        }
    }

    pub fn heuristic(rollouts: usize) -> Self {
        Conscientious {
            heuristic: true,
            ..Self::new(rollouts)
        }
    }
}

#[derive(Debug, Clone, Copy)]
struct Waiting;

impl Policy for Waiting {
    fn selection(&self) -> Selection {
        Selection::Max
    }

    #[inline]
    fn score(&mut self, d: &Decision<'_>, _arc_index: usize, arc: &Arc) -> f64 {
        d.waiting(arc.to)
    }
}

/// HCR's score: (w_j - w_min) / (w_max - w_min) + (d_max - d_ij) / (d_max - d_min) over
/// all task neighbours of the current node; a term is 0 when its range is 0.
#[derive(Debug)]
struct Hcr<'a> {
    graph: &'a Discretised,
    /// (uav, step) of the cached ranges.
    key: (usize, u32),
    w: (f64, f64),
    d: (f64, f64),
}

impl Policy for Hcr<'_> {
    fn selection(&self) -> Selection {
        Selection::Max
    }

    fn score(&mut self, dec: &Decision<'_>, _arc_index: usize, arc: &Arc) -> f64 {
        if self.key != (dec.uav, dec.step) {
            self.key = (dec.uav, dec.step);
            let (mut w, mut d) = (
                (f64::INFINITY, f64::NEG_INFINITY),
                (f64::INFINITY, f64::NEG_INFINITY),
            );
            for a in self.graph.arcs(dec.from) {
                let f = dec.waiting(a.to);
                w = (w.0.min(f), w.1.max(f));
                d = (d.0.min(a.length), d.1.max(a.length));
            }
            self.w = w;
            self.d = d;
        }
        let ((wl, wh), (dl, dh)) = (self.w, self.d);
        let idleness = if wh > wl {
            (dec.waiting(arc.to) - wl) / (wh - wl)
        } else {
            0.0
        };
        let closeness = if dh > dl {
            (dh - arc.length) / (dh - dl)
        } else {
            0.0
        };
        idleness + closeness
    }

    fn reset(&mut self, _uavs: usize) {
        self.key = (usize::MAX, u32::MAX);
    }
}

impl Rollout for Conscientious {
    fn label(&self) -> &str {
        if self.heuristic {
            "heuristic-conscientious"
        } else {
            "conscientious"
        }
    }

    fn extra_params(&self) -> Value {
        if self.heuristic {
            json!({ "normalisation": "min-max", "distance": "edge-length" })
        } else {
            json!({})
        }
    }

    fn plan_rollouts(&self, run: Rollouts<'_>) -> Result<Outcome, Error> {
        if self.heuristic {
            let graph = &run.problem.graph;
            run.fly(|| Hcr {
                graph,
                key: (usize::MAX, u32::MAX),
                w: (0.0, 0.0),
                d: (0.0, 0.0),
            })
        } else {
            run.fly(|| Waiting)
        }
    }
}

/// `greedy-overdue`: the largest pseudo-overdue per metre, R_j / d_ij with
/// R_j = f_{k,j} + c - T_j + T0 and T0 = max T (18): OMACO's greedy term alone, taken
/// deterministically (ties by the stream). Target exclusion on by default, as in OMACO.
#[derive(Debug, Clone, PartialEq)]
pub struct GreedyOverdue {
    pub rollouts: usize,
    pub exclusion: bool,
}

impl GreedyOverdue {
    pub fn new(rollouts: usize) -> Self {
        GreedyOverdue {
            rollouts,
            exclusion: true,
        }
    }
}

#[derive(Debug)]
struct Overdue<'a> {
    periods: &'a [f64],
    t0: f64,
}

impl Policy for Overdue<'_> {
    fn selection(&self) -> Selection {
        Selection::Max
    }

    #[inline]
    fn score(&mut self, d: &Decision<'_>, _arc_index: usize, arc: &Arc) -> f64 {
        let j = arc.to;
        (d.waiting(j) + d.step_seconds() - self.periods[j as usize] + self.t0) / arc.length
    }
}

impl Rollout for GreedyOverdue {
    fn label(&self) -> &str {
        "greedy-overdue"
    }

    fn plan_rollouts(&self, run: Rollouts<'_>) -> Result<Outcome, Error> {
        let periods = &run.problem.instance.periods;
        let t0 = periods.iter().copied().fold(0.0, f64::max);
        run.fly(|| Overdue { periods, t0 })
    }
}
