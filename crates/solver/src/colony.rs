//! The ant-colony family of section 3, as swappable parts.
//!
//! OMACO and classic ACO are two named [`ColonyConfig`]s; every combination of the parts
//! runs, so an ablation is a loop over configurations.

use omaco_graph::Arc;
use omaco_model::{Costs, Plan, Problem, SolverTable};
use rayon::prelude::*;
use serde_json::{Map, Value, json};

use crate::rules::{Builder, Decision, Policy};
use crate::{Error, History, Observer, Outcome, Planner, rng};

/// The heuristic η of the transition rule.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Heuristic {
    /// (17): η_ij = 1 / (T_j d_ij).
    PeriodDistance,
    /// Classic: η_ij = 1 / d_ij.
    Distance,
}

/// What an ant lays on the edges it used.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Deposit {
    /// (21): Q / J_z.
    InverseCost,
    /// Classic: Q / L, L the metres flown (by the UAV for per-UAV matrices, by the fleet
    /// for a shared one).
    PathLength,
}

/// One pheromone matrix per UAV (multi-colony) or one for the fleet.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Layout {
    PerUav,
    Shared,
}

/// Numbers of Table 1 that the colony uses.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ColonyParams {
    /// Z.
    pub ants: usize,
    /// N_c.
    pub iterations: usize,
    pub alpha: f64,
    pub beta: f64,
    pub rho: f64,
    pub q: f64,
    /// Initial pheromone on every edge.
    pub tau0: f64,
}

impl Default for ColonyParams {
    fn default() -> Self {
        ColonyParams {
            ants: 15,
            iterations: 200,
            alpha: 1.2,
            beta: 4.0,
            rho: 0.3,
            q: 10.0,
            tau0: 1.0,
        }
    }
}

impl ColonyParams {
    /// Table 1 with the scenario's `[solver]` values over it.
    pub fn from_table(t: &SolverTable) -> Self {
        let d = ColonyParams::default();
        ColonyParams {
            ants: t.ants.unwrap_or(d.ants),
            iterations: t.iterations.unwrap_or(d.iterations),
            alpha: t.alpha.unwrap_or(d.alpha),
            beta: t.beta.unwrap_or(d.beta),
            rho: t.rho.unwrap_or(d.rho),
            q: t.q.unwrap_or(d.q),
            tau0: d.tau0,
        }
    }

    fn validate(&self) -> Result<(), Error> {
        let bad = |what: &str, v: String| Err(Error::Parameter(format!("{what} = {v}")));
        if self.ants == 0 {
            return bad("ants", "0 (must be >= 1)".into());
        }
        if self.iterations == 0 {
            return bad("iterations", "0 (must be >= 1)".into());
        }
        if !(self.rho > 0.0 && self.rho <= 1.0) {
            return bad("rho", format!("{} (must lie in (0, 1])", self.rho));
        }
        for (n, v) in [
            ("alpha", self.alpha),
            ("beta", self.beta),
            ("q", self.q),
            ("tau0", self.tau0),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return bad(n, format!("{v} (must be finite and >= 0)"));
            }
        }
        Ok(())
    }
}

/// A colony: which part goes where, and the numbers.
#[derive(Debug, Clone, PartialEq)]
pub struct ColonyConfig {
    pub name: String,
    pub heuristic: Heuristic,
    /// The pseudo-overdue factor R_j of (18) in the transition rule (19).
    pub greedy: bool,
    /// Target exclusion (section 3.2).
    pub exclusion: bool,
    pub deposit: Deposit,
    pub layout: Layout,
    pub params: ColonyParams,
}

impl ColonyConfig {
    /// OMACO: (17), R_j, target exclusion, Q/J, one matrix per UAV.
    pub fn omaco() -> Self {
        ColonyConfig {
            name: "omaco".into(),
            heuristic: Heuristic::PeriodDistance,
            greedy: true,
            exclusion: true,
            deposit: Deposit::InverseCost,
            layout: Layout::PerUav,
            params: ColonyParams::default(),
        }
    }

    /// Classic ACO (section 4.2, `model.md`): same numbers, η = 1/d, no R_j, no exclusion,
    /// the same J-based deposit, one shared matrix (a single colony).
    pub fn aco() -> Self {
        ColonyConfig {
            name: "aco".into(),
            heuristic: Heuristic::Distance,
            greedy: false,
            exclusion: false,
            deposit: Deposit::InverseCost,
            layout: Layout::Shared,
            params: ColonyParams::default(),
        }
    }

    pub fn with_params(mut self, params: ColonyParams) -> Self {
        self.params = params;
        self
    }

    /// The parameters as the plan file records them.
    pub fn params_json(&self) -> Map<String, Value> {
        let p = &self.params;
        let v = json!({
            "ants": p.ants, "iterations": p.iterations, "alpha": p.alpha, "beta": p.beta,
            "rho": p.rho, "q": p.q, "tau0": p.tau0,
            "heuristic": match self.heuristic { Heuristic::PeriodDistance => "period-distance", Heuristic::Distance => "distance" },
            "greedy": self.greedy, "exclusion": self.exclusion,
            "deposit": match self.deposit { Deposit::InverseCost => "inverse-cost", Deposit::PathLength => "path-length" },
            "layout": match self.layout { Layout::PerUav => "per-uav", Layout::Shared => "shared" },
        });
        match v {
            Value::Object(m) => m,
            _ => unreachable!(),
        }
    }
}

/// The transition rule (19) with per-iteration cached τ^α η^β.
struct ColonyPolicy<'a> {
    weights: &'a [f64],
    arcs: usize,
    per_uav: bool,
    greedy: bool,
    periods: &'a [f64],
    t0: f64,
}

impl Policy for ColonyPolicy<'_> {
    #[inline]
    fn score(&mut self, d: &Decision<'_>, arc_index: usize, arc: &Arc) -> f64 {
        let layer = if self.per_uav { d.uav } else { 0 };
        let w = self.weights[layer * self.arcs + arc_index];
        if self.greedy {
            // (18): R_j = f_{k,j} + c - T_j + T0 > 0 since T0 = max T.
            let j = arc.to;
            w * (d.waiting(j) + d.step_seconds() - self.periods[j as usize] + self.t0)
        } else {
            w
        }
    }
}

/// One ant's reusable slot: its builder and its last result.
struct Slot {
    builder: Builder,
    costs: Costs,
}

/// Orders results: fewer forced moves (a forced move may break a constraint), then lower
/// J, then lower J1; infinities compare equal among themselves.
pub(crate) fn better(a: &Costs, a_forced: usize, b: &Costs, b_forced: usize) -> bool {
    let (fa, fb) = (a_forced > 0, b_forced > 0);
    fa < fb || (fa == fb && (a.j < b.j || (a.j == b.j && a.j1 < b.j1)))
}

/// A colony planner (OMACO, ACO, or any mixture of parts).
#[derive(Debug, Clone)]
pub struct Colony {
    pub config: ColonyConfig,
}

impl Colony {
    pub fn new(config: ColonyConfig) -> Self {
        Colony { config }
    }
}

impl Planner for Colony {
    fn name(&self) -> &str {
        &self.config.name
    }

    fn params(&self) -> Map<String, Value> {
        self.config.params_json()
    }

    fn plan(
        &self,
        problem: &Problem,
        seed: u64,
        observer: &mut dyn Observer,
    ) -> Result<Outcome, Error> {
        let cfg = &self.config;
        let p = cfg.params;
        p.validate()?;
        crate::check_problem(problem)?;
        let graph = &problem.graph;
        let inst = &problem.instance;
        let uavs = inst.uav_count();
        let arcs = graph.arc_count();
        let edges = graph.edges().len();
        let layers = match cfg.layout {
            Layout::PerUav => uavs,
            Layout::Shared => 1,
        };
        // η^β per arc, scaled by the largest η: the roulette is scale-free, and the
        // scaling keeps η^β far from underflow on long edges.
        let mut eta = vec![0.0; arcs];
        for i in 0..graph.task_count() as u32 {
            let base = graph.arc_offset(i);
            for (l, a) in graph.arcs(i).iter().enumerate() {
                eta[base + l] = match cfg.heuristic {
                    Heuristic::PeriodDistance => 1.0 / (inst.periods[a.to as usize] * a.length),
                    Heuristic::Distance => 1.0 / a.length,
                };
            }
        }
        let eta_max = eta.iter().copied().fold(0.0, f64::max);
        let eta_beta: Vec<f64> = eta.iter().map(|e| (e / eta_max).powf(p.beta)).collect();
        let arc_edge: Vec<u32> = (0..graph.task_count() as u32)
            .flat_map(|i| graph.arcs(i).iter().map(|a| a.edge))
            .collect();
        let mut tau = vec![p.tau0; layers * edges];
        let mut weights = vec![0.0; layers * arcs];
        let t0 = inst.periods.iter().copied().fold(0.0, f64::max);
        let mut slots: Vec<Slot> = (0..p.ants)
            .map(|_| Slot {
                builder: Builder::new(problem),
                costs: Costs::combine(0.0, 0.0, 1.0),
            })
            .collect();
        let mut best: Option<(Costs, Vec<u32>, crate::rules::BuildStats)> = None;
        let mut history = History::default();
        let mut stamp = vec![u32::MAX; layers * edges];
        let k = inst.horizon;
        for it in 0..p.iterations {
            for l in 0..layers {
                for (a, &e) in arc_edge.iter().enumerate() {
                    weights[l * arcs + a] = tau[l * edges + e as usize].powf(p.alpha) * eta_beta[a];
                }
            }
            let policy = ColonyPolicy {
                weights: &weights,
                arcs,
                per_uav: layers > 1,
                greedy: cfg.greedy,
                periods: &inst.periods,
                t0,
            };
            let exclusion = cfg.exclusion;
            slots.par_iter_mut().enumerate().for_each(|(z, slot)| {
                let mut rng = rng::stream(seed, it as u64, z as u64);
                let mut pol = ColonyPolicy { ..policy };
                slot.costs = slot.builder.build(problem, &mut pol, exclusion, &mut rng);
            });
            // Sequential, in ant order: the result never depends on the thread count.
            let mut improved = false;
            for slot in &slots {
                let s = slot.builder.stats();
                history.forced_total += s.forced;
                history.constructions += 1;
                if best
                    .as_ref()
                    .is_none_or(|(c, _, bs)| better(&slot.costs, s.forced, c, bs.forced))
                {
                    best = Some((slot.costs, slot.builder.flat_paths().to_vec(), s));
                    improved = true;
                }
            }
            if improved {
                history.best_iteration = it + 1;
            }
            for t in tau.iter_mut() {
                *t *= 1.0 - p.rho;
            }
            for (z, slot) in slots.iter().enumerate() {
                let amount: Vec<f64> = match cfg.deposit {
                    Deposit::InverseCost if slot.costs.j.is_finite() => {
                        vec![p.q / slot.costs.j.max(1e-9); layers]
                    }
                    Deposit::InverseCost => continue,
                    Deposit::PathLength => {
                        let flown = slot.builder.flown();
                        if layers == 1 {
                            vec![p.q / flown.iter().sum::<f64>().max(1e-9)]
                        } else {
                            flown.iter().map(|f| p.q / f.max(1e-9)).collect()
                        }
                    }
                };
                // Once per edge used by the ant (per UAV for per-UAV matrices), as (21).
                let mark = (it * p.ants + z) as u32;
                for &(m, e) in slot.builder.moves() {
                    let l = if layers > 1 { m as usize } else { 0 };
                    let idx = l * edges + e as usize;
                    if stamp[idx] != mark {
                        stamp[idx] = mark;
                        tau[idx] += amount[l];
                    }
                }
            }
            let best_j = best.as_ref().map(|b| b.0.j).unwrap_or(f64::INFINITY);
            history.best_per_iteration.push(best_j);
            observer.on_iteration(it + 1, p.iterations, best_j);
        }
        let (costs, flat, stats) = best.expect("at least one ant ran");
        let plan = Plan::new(flat.chunks(k).map(<[u32]>::to_vec).collect());
        history.forced_in_plan = stats.forced;
        history.taboo_released = stats.taboo_released;
        history.lock_released = stats.lock_released;
        Ok(Outcome {
            plan,
            costs,
            history,
        })
    }
}
