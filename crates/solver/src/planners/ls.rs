//! `omaco-ls`: OMACO's model and rules, searched from good starting plans and improved by
//! a large-neighbourhood search judged by the model's evaluator.
//!
//! 1. Targets beyond the neighbours: [`Targets`] keeps, for every task node, its nearest
//!    task nodes by shortest path (in steps) and the first arc towards each. A UAV on a task
//!    node picks a target among them by how overdue it will be on arrival against its
//!    period and by distance, and flies the shortest path there; every task node on the way
//!    is a visit, and the walk is still made of whole edges under the builder's rules.
//!    Targets are claimed: another UAV does not aim at a node already aimed at. Half the
//!    constructions of the target policy may turn back at a task node (no taboo: the
//!    taboo is OMACO's transition rule, not a constraint; constraint (6) only forbids
//!    turning on a virtual node), so a target behind the UAV is reached directly: on
//!    rings and corridors this is the only freedom there is.
//! 2. Seeds: the plans of the cheap planners (cyclic, conscientious, heuristic-conscientious,
//!    greedy-overdue), an OMACO run on 5 % of the effort, and rollouts of the target
//!    policy; the search starts from the best of them, so it never ends worse than any.
//! 3. Improvement: each round rebuilds, in parallel, `batch` candidates from the incumbent:
//!    the incumbent's decisions are replayed up to a random step ([`Builder::build_replay`]);
//!    from there one UAV leaves its route while the others keep their logged moves as long
//!    as the rules allow. Nine re-routes in ten are small ([`Rejoin`]): the UAV takes one to
//!    three other decisions (or flies to one node that needs a visit), then flies back to
//!    the visit of its old route ahead whose time it best keeps and follows the route from
//!    there. The others fly the whole suffix afresh, half the time by the target policy
//!    with freshly drawn weights, half by OMACO's transition rule with the pheromone the
//!    seed run left. The best candidate (by the one ranking, [`crate::better`]) replaces
//!    the incumbent when it ranks above it. While the incumbent misses a period, half of
//!    the re-routes start inside one of its overdue gaps, and a small re-route there flies
//!    to that gap's node half the time; once it meets every period, they start just before
//!    a visit of its node of least entropy, re-routing the UAV that made it. While the
//!    incumbent misses a period, three candidates in four rebuild a second incumbent
//!    instead: the most punctual plan found (clean, then lowest J1, then the ranking). The
//!    J ranking alone drifts towards entropy at a small overdue; the second incumbent keeps
//!    a line of plans that meet every period and improves their entropy. What is returned
//!    is the best plan by the one ranking, whichever line found it.
//!
//! Same seed, same plan on any number of threads: candidate z of round r draws from
//! stream (seed, r, z), and the round is reduced in candidate order.

use std::cmp::Reverse;
use std::collections::BinaryHeap;

use omaco_graph::{Arc, Discretised};
use omaco_model::{Costs, Plan, Problem};
use rand::Rng as _;
use rayon::prelude::*;
use serde_json::{Map, Value, json};

use crate::colony::ColonyRun;
use crate::rules::{BuildStats, Builder, Decision, Logged, Policy, Selection};
use crate::{
    Colony, ColonyConfig, ColonyParams, Error, History, Observer, Outcome, Planner, Rng, Silent,
    rng,
};

const NONE: u32 = u32::MAX;

/// Targets a UAV may aim at from a node: its nearest task nodes. Bounds the memory
/// (N × this) and the work of a decision on large sites.
const BALL: usize = 64;

/// `omaco-ls`.
#[derive(Debug, Clone, PartialEq)]
pub struct OmacoLs {
    /// Constructions in all (seeds, rollouts and candidates); the default matches one
    /// Table 1 OMACO run (15 ants × 200 iterations).
    pub effort: usize,
    /// Candidates per improvement round.
    pub batch: usize,
}

impl Default for OmacoLs {
    fn default() -> Self {
        OmacoLs {
            effort: 3000,
            batch: 16,
        }
    }
}

impl OmacoLs {
    pub fn new(effort: usize) -> Self {
        OmacoLs {
            effort,
            ..Self::default()
        }
    }
}

/// Most constructions `omaco-ls` accepts (as the colony's ants × iterations).
pub const MAX_EFFORT: usize = 100_000_000;

/// The cheap planners whose plans seed the search.
const SEED_PLANNERS: &[&str] = &[
    "cyclic",
    "conscientious",
    "heuristic-conscientious",
    "greedy-overdue",
];

/// The rocking walks among the seeds: (forward, back) steps of a cycle, in 64ths of the
/// walk's steps per UAV (`cyclic::rocking`).
const ROCKING: &[(u64, u64)] = &[(20, 4), (32, 4), (40, 8), (64, 8), (80, 16), (128, 16)];

/// For every task node, its nearest task nodes (itself excluded) by shortest path in
/// steps, with the local index of the first arc of one such path.
#[derive(Debug, Clone)]
pub struct Targets {
    offsets: Vec<u32>,
    node: Vec<u32>,
    steps: Vec<u32>,
    hop: Vec<u32>,
}

impl Targets {
    /// Truncated Dijkstra from every task node over the arcs of G (steps, then metres).
    pub fn new(g: &Discretised, ball: usize) -> Self {
        let n = g.task_count();
        let mut t = Targets {
            offsets: Vec::with_capacity(n + 1),
            node: Vec::new(),
            steps: Vec::new(),
            hop: Vec::new(),
        };
        let mut dist = vec![(u32::MAX, f64::INFINITY); n];
        let mut first = vec![NONE; n];
        let mut done = vec![false; n];
        let mut touched = Vec::new();
        let mut heap = BinaryHeap::new();
        t.offsets.push(0);
        for s in 0..n as u32 {
            heap.clear();
            dist[s as usize] = (0, 0.0);
            touched.push(s);
            heap.push(Reverse((0u32, Mm(0.0), s)));
            let mut settled = 0;
            while let Some(Reverse((d, Mm(len), v))) = heap.pop() {
                if done[v as usize] || (d, len) != dist[v as usize] {
                    continue;
                }
                done[v as usize] = true;
                if v != s {
                    t.node.push(v);
                    t.steps.push(d);
                    t.hop.push(first[v as usize]);
                    settled += 1;
                    if settled >= ball {
                        break;
                    }
                }
                for (l, a) in g.arcs(v).iter().enumerate() {
                    let nd = (d + a.segments, len + a.length);
                    let cur = dist[a.to as usize];
                    if !done[a.to as usize] && (nd.0 < cur.0 || (nd.0 == cur.0 && nd.1 < cur.1)) {
                        if cur.0 == u32::MAX {
                            touched.push(a.to);
                        }
                        dist[a.to as usize] = nd;
                        first[a.to as usize] = if v == s { l as u32 } else { first[v as usize] };
                        heap.push(Reverse((nd.0, Mm(nd.1), a.to)));
                    }
                }
            }
            for &v in &touched {
                dist[v as usize] = (u32::MAX, f64::INFINITY);
                first[v as usize] = NONE;
                done[v as usize] = false;
            }
            touched.clear();
            t.offsets.push(t.node.len() as u32);
        }
        t
    }

    fn range(&self, i: u32) -> std::ops::Range<usize> {
        self.offsets[i as usize] as usize..self.offsets[i as usize + 1] as usize
    }
}

/// Metres with a total order (lengths are finite and non-negative).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Mm(f64);
impl Eq for Mm {}
impl PartialOrd for Mm {
    fn partial_cmp(&self, o: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(o))
    }
}
impl Ord for Mm {
    fn cmp(&self, o: &Self) -> std::cmp::Ordering {
        self.0.total_cmp(&o.0)
    }
}

/// Weights of one construction of the target policy, drawn per construction so that the
/// search sees many trade-offs between urgency and distance.
#[derive(Debug, Clone, Copy)]
struct Weights {
    /// Sharpness of the preference for urgent targets.
    urgency: f64,
    /// Penalty on distance (steps, relative to the target's period in steps).
    distance: f64,
    /// Share of the urgency measured against the longest period instead of the node's own:
    /// 1 visits every node at one rate (balanced entropies), 0 just in time.
    balance: f64,
    /// Preference for the task nodes with the fewest visits so far: the node with the
    /// fewest periods bounds the minimum entropy (H_i <= ln of its periods).
    rarity: f64,
    /// May turn back at a task node (no taboo).
    turn: bool,
}

/// The target policy: aims at a task node beyond the neighbours and flies towards it.
#[derive(Debug)]
struct Aim<'a> {
    targets: &'a Targets,
    periods: &'a [f64],
    /// Per UAV: its target, or NONE.
    target: Vec<u32>,
    /// Per task node: 1 + the UAV aiming at it, or 0.
    claimed: Vec<u32>,
    weights: Weights,
    /// The longest period.
    t_max: f64,
    /// Per task node: arrivals committed so far in this construction.
    visits: Vec<u32>,
    rng: Rng,
    /// Scratch: the weights of the targets of one decision.
    cum: Vec<f64>,
}

impl<'a> Aim<'a> {
    fn new(problem: &'a Problem, targets: &'a Targets) -> Self {
        Aim {
            targets,
            periods: &problem.instance.periods,
            target: Vec::new(),
            claimed: vec![0; problem.instance.task_count],
            weights: Weights {
                urgency: 8.0,
                distance: 1.0,
                balance: 0.0,
                rarity: 0.0,
                turn: false,
            },
            visits: vec![0; problem.instance.task_count],
            t_max: problem.instance.periods.iter().copied().fold(0.0, f64::max),
            rng: rng::stream(0, 0, 0),
            cum: Vec::with_capacity(BALL),
        }
    }

    /// Draws this construction's weights and target choices from `rng`.
    fn draw(&mut self, rng: &mut Rng) {
        self.weights = Weights {
            urgency: 0.5 + 15.5 * rng.random::<f64>(),
            distance: 3.0 * rng.random::<f64>(),
            balance: rng.random::<f64>(),
            rarity: 2.0 * rng.random::<f64>(),
            turn: rng.random::<f64>() < 0.5,
        };
        self.rng = rng::stream(rng.random(), 1, 1);
    }

    /// Picks a new target for `d.uav` among the targets of `d.from` that no other UAV
    /// aims at (any target when all are claimed).
    fn retarget(&mut self, d: &Decision<'_>) {
        let m = d.uav;
        let old = self.target[m];
        if old != NONE && self.claimed[old as usize] == m as u32 + 1 {
            self.claimed[old as usize] = 0;
        }
        let range = self.targets.range(d.from);
        let c = d.step_seconds();
        let w = self.weights;
        self.cum.clear();
        let mut total = 0.0;
        let mut best = (f64::NEG_INFINITY, NONE);
        let fewest = range
            .clone()
            .map(|e| self.visits[self.targets.node[e] as usize])
            .min()
            .unwrap_or(0);
        for e in range.clone() {
            let j = self.targets.node[e];
            let t = self.targets.steps[e] as f64 * c;
            let period = self.periods[j as usize];
            // Waiting of j on arrival, against its period.
            let a = d.waiting(j) + t;
            let u = ((1.0 - w.balance) * a / period + w.balance * a / self.t_max).min(20.0);
            let extra = (self.visits[j as usize] - fewest) as f64;
            let score = w.urgency * u - w.distance * t / period - w.rarity * extra;
            let free = self.claimed[j as usize] == 0;
            if free && score > best.0 {
                best = (score, e as u32);
            }
            self.cum.push(if free { score } else { f64::NEG_INFINITY });
        }
        if best.1 == NONE {
            self.target[m] = NONE;
            return;
        }
        // Roulette on exp(score - best): sharp for large urgency weights, exact ties fair.
        for s in self.cum.iter_mut() {
            *s = (*s - best.0).exp();
            total += *s;
        }
        let mut r = self.rng.random::<f64>() * total;
        let mut pick = best.1 as usize - range.start;
        for (l, &s) in self.cum.iter().enumerate() {
            if s > 0.0 {
                pick = l;
                r -= s;
                if r < 0.0 {
                    break;
                }
            }
        }
        let j = self.targets.node[range.start + pick];
        self.target[m] = j;
        self.claimed[j as usize] = m as u32 + 1;
    }
}

impl Policy for Aim<'_> {
    fn selection(&self) -> Selection {
        Selection::Max
    }

    fn score(&mut self, d: &Decision<'_>, _arc_index: usize, arc: &Arc) -> f64 {
        // Only reached through `score_all`'s fallback shape: urgency per step.
        d.waiting(arc.to) / self.periods[arc.to as usize] / arc.segments as f64
    }

    fn score_all(&mut self, d: &Decision<'_>, _base: usize, arcs: &[Arc], out: &mut [f64]) {
        let m = d.uav;
        let t = self.target[m];
        let hop = (t != NONE && t != d.from)
            .then(|| {
                self.targets
                    .range(d.from)
                    .find(|&e| self.targets.node[e] == t)
                    .map(|e| self.targets.hop[e])
            })
            .flatten();
        let hop = match hop {
            Some(h) => h,
            None => {
                self.retarget(d);
                let t = self.target[m];
                self.targets
                    .range(d.from)
                    .find(|&e| self.targets.node[e] == t)
                    .map_or(NONE, |e| self.targets.hop[e])
            }
        };
        for (l, (o, a)) in out.iter_mut().zip(arcs).enumerate() {
            // Other arcs rank by urgency per step, below the arc towards the target, so
            // that a refused hop falls back on the most useful neighbour.
            let u = d.waiting(a.to) / self.periods[a.to as usize] / a.segments as f64;
            *o = if l as u32 == hop { 1e12 } else { u.min(1e9) };
        }
    }

    fn chosen(&mut self, _d: &Decision<'_>, _arc_index: usize, arc: &Arc) {
        self.visits[arc.to as usize] += 1;
    }

    fn taboo(&self) -> bool {
        // Without it a target behind the UAV is reached by turning back at the node it
        // stands on (corridors and rings); with it the UAV sweeps on. Drawn per
        // construction, like the weights: neither is better on every site.
        !self.weights.turn
    }

    fn reset(&mut self, uavs: usize) {
        self.visits.fill(0);
        self.target.clear();
        self.target.resize(uavs, NONE);
        self.claimed.fill(0);
    }
}

/// The task nodes each UAV of a plan stands on, in order, with the 0-based step: the
/// route a [`Rejoin`] re-route leaves and comes back to.
#[derive(Debug, Default)]
struct Routes {
    /// Per UAV, its `(step, node)` visits of task nodes, one range of `visits` each.
    offsets: Vec<usize>,
    visits: Vec<(u32, u32)>,
}

impl Routes {
    fn of(&mut self, problem: &Problem, paths: &[u32]) {
        let k = problem.instance.horizon.max(1);
        self.offsets.clear();
        self.visits.clear();
        self.offsets.push(0);
        for path in paths.chunks(k) {
            for (t, &v) in path.iter().enumerate() {
                if problem.graph.is_task(v) {
                    self.visits.push((t as u32, v));
                }
            }
            self.offsets.push(self.visits.len());
        }
    }

    fn of_uav(&self, m: usize) -> &[(u32, u32)] {
        self.offsets
            .get(m..m + 2)
            .map_or(&[][..], |o| &self.visits[o[0]..o[1]])
    }
}

/// Share of the re-routes of an incumbent that are small ([`Rejoin`]).
const REJOIN_SHARE: f64 = 0.9;

/// Most decisions a [`Rejoin`] detour takes before it flies back to the old route.
const MAX_DETOUR: u32 = 3;

/// The share of the effort spent on the seed colony run. Its plan is rarely the best start
/// and its pheromone is read by a few candidates only; re-routes of the incumbent did more
/// with the same constructions (30 % and a fifth of fresh rounds before: over 10 seeds of
/// the 18 quality sites, median J lower on 10, equal on 4, higher by 0.2 % to 3.2 % on 4).
const COLONY_SHARE: f64 = 0.05;

/// The same share in a loop plan. There the colony run is the seed that meets the periods
/// across the wrap: paper-complete-10 flown three laps met every period across both seams
/// in 8 seeds of 10 with 30 %, in 2 with 5 % (`cargo xtask operations`).
const COLONY_SHARE_LOOP: f64 = 0.3;

/// The share of the improvement rounds spent on fresh rollouts of the target policy before
/// the search settles on one incumbent (a fifth before).
const FRESH_SHARE: f64 = 0.05;

/// Rejoin points a re-route considers: the next task nodes of the old route.
const REJOIN_AHEAD: usize = 8;

/// What a UAV does under [`Rejoin`].
#[derive(Debug, Clone, Copy, PartialEq)]
enum Leg {
    /// Not yet asked: the first decision decides.
    Unset,
    /// Leaving the old route for this many more decisions.
    Detour(u32),
    /// Flying to task node `i` first.
    Via(u32),
    /// Flying to the old route's visit `q` (index into the UAV's route).
    To(usize),
    /// On the old route at visit `q`.
    On(usize),
}

/// A small re-route: the re-routed UAV leaves its old route at the cut for a few decisions
/// (the target policy, its old arc excluded at the first), then flies back to the visit of
/// the old route ahead whose time it best keeps, and follows the route from there, late or
/// early by what the detour changed. Any other UAV that the rules push off its logged
/// moves comes back the same way. A suffix flown afresh changes every later visit of the
/// UAV; this changes a few, which is what mending one overdue gap, or one node's entropy,
/// without breaking the rest takes.
struct Rejoin<'a, 'b> {
    aim: &'b mut Aim<'a>,
    routes: &'b Routes,
    targets: &'a Targets,
    uav: usize,
    /// The step from which `uav` leaves its route.
    cut: u32,
    /// A task node the detour flies to first (`NONE`: none): one more visit of it splits
    /// its overdue gap, or adds a period to the node of least entropy.
    via: u32,
    /// Decisions of the detour; 0 once it has begun.
    detour: u32,
    leg: Vec<Leg>,
}

impl Rejoin<'_, '_> {
    /// The steps of a shortest path from `from` to `to` (0 for itself), if within the ball.
    fn steps(&self, from: u32, to: u32) -> Option<u32> {
        if from == to {
            return Some(0);
        }
        self.targets
            .range(from)
            .find(|&e| self.targets.node[e] == to)
            .map(|e| self.targets.steps[e])
    }

    /// The local arc of the first hop from `from` towards `to`.
    fn hop(&self, from: u32, to: u32) -> Option<u32> {
        self.targets
            .range(from)
            .find(|&e| self.targets.node[e] == to)
            .map(|e| self.targets.hop[e])
    }

    /// The visit of `route` from `p0` on (the next few) whose time is best kept when flown
    /// to from `from` at `step`.
    fn rejoin_point(&self, route: &[(u32, u32)], p0: usize, from: u32, step: u32) -> Option<usize> {
        let end = route.len().min(p0 + REJOIN_AHEAD);
        (p0..end)
            .filter_map(|q| {
                let (t, v) = route[q];
                let s = self.steps(from, v)?;
                Some(((step + s).abs_diff(t), q))
            })
            .min()
            .map(|(_, q)| q)
    }

    /// The leg of `d.uav` at this decision, moved on for where it now stands.
    fn leg_now(&mut self, d: &Decision<'_>) -> Leg {
        let m = d.uav;
        let route = self.routes.of_uav(m);
        let mut leg = self.leg[m];
        // The policy is asked at replayed decisions too: every UAV keeps track of its old
        // route until the re-routed one leaves it at the cut.
        if m == self.uav && self.detour > 0 && d.step >= self.cut {
            leg = if self.via != NONE && self.via != d.from && self.hop(d.from, self.via).is_some()
            {
                self.detour = 0;
                Leg::Via(self.via)
            } else {
                Leg::Detour(self.detour)
            };
        }
        if let Leg::Via(i) = leg {
            if d.from == i || self.hop(d.from, i).is_none() {
                leg = Leg::To(route.partition_point(|&(t, _)| t <= d.step));
            }
        } else if leg == Leg::Unset {
            leg = Leg::To(route.partition_point(|&(t, _)| t < d.step));
        }
        // On the route only while standing on its visit; pushed off, it flies back.
        if let Leg::On(q) = leg
            && route.get(q).is_none_or(|&(_, v)| v != d.from)
        {
            leg = Leg::To(q);
        }
        if let Leg::To(q) = leg {
            if route.get(q).is_some_and(|&(_, v)| v == d.from) {
                leg = Leg::On(q);
            } else {
                leg = match self.rejoin_point(route, q, d.from, d.step) {
                    Some(r) if route[r].1 == d.from => Leg::On(r),
                    Some(r) => Leg::To(r),
                    None => Leg::Detour(0),
                };
            }
        }
        self.leg[m] = leg;
        leg
    }
}

impl Policy for Rejoin<'_, '_> {
    fn selection(&self) -> Selection {
        Selection::Max
    }

    fn score(&mut self, d: &Decision<'_>, _arc_index: usize, arc: &Arc) -> f64 {
        d.waiting(arc.to) / self.aim.periods[arc.to as usize] / arc.segments as f64
    }

    fn score_all(&mut self, d: &Decision<'_>, base: usize, arcs: &[Arc], out: &mut [f64]) {
        let m = d.uav;
        let route = self.routes.of_uav(m);
        let want = match self.leg_now(d) {
            Leg::On(q) => route
                .get(q + 1)
                .and_then(|&(_, v)| arcs.iter().position(|a| a.to == v))
                .map(|l| l as u32),
            Leg::To(q) => self.hop(d.from, route[q].1),
            Leg::Via(i) => self.hop(d.from, i),
            Leg::Detour(left) => {
                self.aim.score_all(d, base, arcs, out);
                if m == self.uav && left == self.detour {
                    self.detour = 0;
                    // The first decision of the detour leaves the old route.
                    let old = route
                        .iter()
                        .position(|&(t, _)| t > d.step)
                        .map(|q| route[q].1);
                    if arcs.len() > 1 {
                        for (o, a) in out.iter_mut().zip(arcs) {
                            *o = if Some(a.to) == old { 0.0 } else { o.max(1e-12) };
                        }
                    }
                }
                self.leg[m] = if left <= 1 {
                    // Back to the old route: its visits after this step.
                    Leg::To(route.partition_point(|&(t, _)| t <= d.step))
                } else {
                    Leg::Detour(left - 1)
                };
                return;
            }
            Leg::Unset => None,
        };
        for (l, (o, a)) in out.iter_mut().zip(arcs).enumerate() {
            let u = d.waiting(a.to) / self.aim.periods[a.to as usize] / a.segments as f64;
            *o = if Some(l as u32) == want {
                1e12
            } else {
                u.min(1e9)
            };
        }
    }

    fn chosen(&mut self, d: &Decision<'_>, arc_index: usize, arc: &Arc) {
        self.aim.chosen(d, arc_index, arc);
        if let Some(Leg::On(q)) = self.leg.get(d.uav).copied() {
            let next = self.routes.of_uav(d.uav).get(q + 1).map(|&(_, v)| v);
            self.leg[d.uav] = if next == Some(arc.to) {
                Leg::On(q + 1)
            } else {
                Leg::To(q + 1)
            };
        }
    }

    fn taboo(&self) -> bool {
        false
    }

    fn reset(&mut self, uavs: usize) {
        self.aim.reset(uavs);
        self.leg.clear();
        self.leg.resize(uavs, Leg::Unset);
    }
}

/// The decisions of a plan, as the builder would log them: at every step at which a UAV
/// stands on a task node before the last step, the arc it flies next. `None` when the plan
/// is not a walk of whole edges on `problem`'s graph.
pub fn log_of_plan(problem: &Problem, plan: &Plan) -> Option<Vec<Logged>> {
    let g = &problem.graph;
    let k = problem.instance.horizon;
    let mut log = Vec::new();
    for (m, path) in plan.paths.iter().enumerate() {
        if path.len() != k {
            return None;
        }
        // From a state, a UAV may begin mid-edge: that flight is committed, not decided.
        let mut step = 0;
        if problem.instance.state.is_some() {
            while step < k && !g.is_task(path[step]) {
                step += 1;
            }
        }
        while step + 1 < k {
            let i = path[step];
            if !g.is_task(i) {
                return None;
            }
            let next = path[step + 1];
            let local = g.arcs(i).iter().position(|a| {
                let e = g.edge(a.edge);
                if a.segments == 1 {
                    next == a.to
                } else {
                    next == e.node_at(i, 1)
                }
            })?;
            log.push(Logged {
                step: step as u32,
                uav: m as u32,
                local: local as u32,
            });
            step += g.arcs(i)[local].segments as usize;
        }
    }
    log.sort_by_key(|l| (l.step, l.uav));
    Some(log)
}

/// A candidate plan: its decisions, costs and counts.
#[derive(Debug, Clone)]
struct Found {
    log: Vec<Logged>,
    paths: Vec<u32>,
    costs: Costs,
    stats: BuildStats,
    soft: f64,
    /// H_i per task node.
    entropies: Vec<f64>,
}

impl Found {
    /// The construction `b` has just made, with its costs.
    fn of(b: &Builder, costs: Costs) -> Self {
        Found {
            log: b.log().to_vec(),
            paths: b.flat_paths().to_vec(),
            costs,
            stats: b.stats(),
            soft: soft_min(b.entropies()),
            entropies: b.entropies().to_vec(),
        }
    }
}

/// A smooth companion of the minimum entropy, Σ_i exp(-4 H_i): J moves in steps (one more
/// distinct period at the worst node), so among plans the ranking cannot tell apart the
/// search prefers those whose low-entropy nodes are fewer and higher.
fn soft_min(entropies: &[f64]) -> f64 {
    entropies.iter().map(|h| (-4.0 * h).exp()).sum()
}

/// The ranking of plans ([`crate::better`]), ties broken by [`soft_min`].
fn ahead(a: (&Costs, &BuildStats, f64), b: (&Costs, &BuildStats, f64)) -> bool {
    crate::better(a.0, a.1, b.0, b.1) || (!crate::better(b.0, b.1, a.0, a.1) && a.2 < b.2)
}

/// The ranking of the second incumbent, the most punctual plan: clean first, then lower
/// J1, then the one ranking. It steers part of the search into plans that meet every
/// period, where the J ranking alone drifts towards entropy at a small overdue; what is
/// returned is still the best plan by the one ranking.
fn punctual(a: (&Costs, &BuildStats, f64), b: (&Costs, &BuildStats, f64)) -> bool {
    if a.1.clean() != b.1.clean() {
        return a.1.clean();
    }
    if a.0.j1 != b.0.j1 {
        return a.0.j1 < b.0.j1;
    }
    ahead(a, b)
}

struct Slot<'a> {
    builder: Builder,
    aim: Aim<'a>,
    costs: Costs,
}

/// Where a re-route may mend a plan: `(from, to, uav, node)`, a cut in `from..to`, the UAV
/// to re-route (`NONE`: any) and the task node whose period it is about.
type Focus = (u32, u32, u32, u32);

/// The overdue gaps of a plan (`paths` flat, UAV after UAV): the 0-based steps of two
/// consecutive visits of a task node further apart than its period (equation (9) against
/// T_i), into `out` (any UAV). At a cold start k = 1 counts as a visit of every node; in a
/// loop plan the gap across the wrap (from a node's last visit to its first of the next
/// lap, `docs/operations.md`) counts instead, as its two ends: after the last visit and
/// before the first.
fn overdue_gaps(problem: &Problem, paths: &[u32], last: &mut Vec<u32>, out: &mut Vec<Focus>) {
    let inst = &problem.instance;
    let k = inst.horizon;
    let looped = inst.is_loop();
    let over = |steps: u32, i: usize| steps as f64 * inst.step_seconds > inst.periods[i];
    last.clear();
    last.resize(inst.task_count, if looped { NONE } else { 0 });
    let mut first = vec![NONE; if looped { inst.task_count } else { 0 }];
    out.clear();
    for t in (if looped { 0 } else { 1 })..k {
        for path in paths.chunks(k) {
            let i = path[t];
            if problem.graph.is_task(i) {
                let from = last[i as usize];
                if from == t as u32 {
                    continue; // two UAVs on one node at k = 1 (a common start)
                }
                if from == NONE {
                    first[i as usize] = t as u32;
                } else if over(t as u32 - from, i as usize) {
                    out.push((from, t as u32, NONE, i));
                }
                last[i as usize] = t as u32;
            }
        }
    }
    for (i, &f) in first.iter().enumerate() {
        let l = last[i];
        if f != NONE && over(k as u32 - l + f, i) {
            out.push((l, k as u32, NONE, i as u32));
            out.push((0, f.max(1), NONE, i as u32));
        }
    }
}

/// The visits of the task nodes of least entropy (every node at the minimum, not the first
/// of them), each as the period before it, the UAV that made it and the node: re-routing
/// that UAV there changes one of the node's periods, the one thing that can raise the
/// minimum entropy (J2). Outside a loop, also the open interval after the node's last
/// visit (any UAV): a visit there adds a period and moves none of the others.
fn weakest_visits(problem: &Problem, paths: &[u32], entropies: &[f64], out: &mut Vec<Focus>) {
    let inst = &problem.instance;
    let k = inst.horizon;
    out.clear();
    let low = entropies.iter().copied().fold(f64::INFINITY, f64::min);
    for (i, &h) in entropies.iter().enumerate() {
        if h > low + 1e-9 {
            continue;
        }
        let window = (inst.periods[i] / inst.step_seconds).ceil().max(1.0) as u32;
        let mut last = 0;
        for (m, path) in paths.chunks(k).enumerate() {
            for (t, &v) in path.iter().enumerate().skip(1) {
                if v == i as u32 {
                    let t = t as u32;
                    last = last.max(t);
                    out.push((t.saturating_sub(window), t, m as u32, i as u32));
                }
            }
        }
        if !inst.is_loop() && (last as usize) + 1 < k {
            out.push((last, k as u32, NONE, i as u32));
        }
    }
}

/// Where a re-route of the incumbent cuts, and which UAV it re-routes (`None`: the whole
/// fleet's suffix). Half the time, with a `focus`, both come from one of its windows.
fn cut_of(rng: &mut Rng, k: usize, focus: &[Focus], uavs: usize) -> (u32, Option<usize>, u32) {
    // Mostly one UAV re-routed from the cut, the others kept; now and then the whole
    // fleet's suffix.
    let (cut, uav, node) = if focus.is_empty() || rng.random::<f64>() < 0.5 {
        (rng.random_range(0..k.max(1) as u32), NONE, NONE)
    } else {
        let (from, to, uav, node) = focus[rng.random_range(0..focus.len())];
        (rng.random_range(from..to.max(from + 1)), uav, node)
    };
    let reroute = (rng.random::<f64>() < 0.8).then(|| {
        if uav == NONE {
            rng.random_range(0..uavs)
        } else {
            uav as usize
        }
    });
    (cut, reroute, node)
}

/// Flies `policy` from the incumbent's log (or afresh without one). Half the time, with a
/// `focus`, the cut and the re-routed UAV come from one of its windows.
#[allow(clippy::too_many_arguments)]
fn candidate<P: Policy + ?Sized>(
    builder: &mut Builder,
    problem: &Problem,
    policy: &mut P,
    exclusion: bool,
    rng: &mut Rng,
    incumbent: Option<&[Logged]>,
    focus: &[Focus],
    uavs: usize,
) -> Costs {
    match incumbent {
        Some(log) => {
            let (cut, reroute, _) = cut_of(rng, problem.instance.horizon, focus, uavs);
            builder.build_replay(problem, policy, exclusion, rng, log, cut, reroute)
        }
        None => builder.build(problem, policy, exclusion, rng),
    }
}

impl Planner for OmacoLs {
    fn name(&self) -> &str {
        "omaco-ls"
    }

    fn params(&self) -> Map<String, Value> {
        let v = json!({
            "effort": self.effort,
            "batch": self.batch,
            "targets": BALL,
            "seeds": SEED_PLANNERS,
        });
        match v {
            Value::Object(m) => m,
            _ => unreachable!(),
        }
    }

    fn plan(
        &self,
        problem: &Problem,
        seed: u64,
        observer: &mut dyn Observer,
    ) -> Result<Outcome, Error> {
        if self.effort == 0 || self.effort > MAX_EFFORT {
            return Err(Error::Parameter(format!(
                "effort = {} (must lie in 1..={MAX_EFFORT})",
                self.effort
            )));
        }
        if self.batch == 0 || self.batch > 1024 {
            return Err(Error::Parameter(format!(
                "batch = {} (must lie in 1..=1024)",
                self.batch
            )));
        }
        super::check(problem, 1)?;
        let k = problem.instance.horizon;
        let uavs = problem.instance.uav_count();
        let targets = Targets::new(&problem.graph, BALL);
        let mut history = History::default();
        let mut best: Option<Found> = None;
        let mut most_punctual: Option<Found> = None;
        let offer = |best: &mut Option<Found>, most_punctual: &mut Option<Found>, f: Found| {
            let me = (&f.costs, &f.stats, f.soft);
            if most_punctual
                .as_ref()
                .is_none_or(|b| punctual(me, (&b.costs, &b.stats, b.soft)))
            {
                *most_punctual = Some(f.clone());
            }
            if best
                .as_ref()
                .is_none_or(|b| ahead(me, (&b.costs, &b.stats, b.soft)))
            {
                *best = Some(f);
            }
        };
        // A plan of another planner enters as its decisions, flown again by the builder (so
        // that a repair can still mend what it forced).
        let mut scratch = Builder::new(problem);
        let mut replay_plan = |plan: &Plan, history: &mut History| -> Option<Found> {
            let log = log_of_plan(problem, plan)?;
            let mut rng = rng::stream(seed, 0, 0);
            let mut aim = Aim::new(problem, &targets);
            let costs =
                scratch.build_replay(problem, &mut aim, false, &mut rng, &log, u32::MAX, None);
            history.constructions += 1;
            Some(Found::of(&scratch, costs))
        };
        // 1. Seeds: the cheap planners, then a short colony run ([`COLONY_SHARE`] of the effort).
        for name in SEED_PLANNERS {
            if *name == "cyclic" {
                // Flown below with the rocking walks, on the one tour they share.
                continue;
            }
            let planner = super::with_rollouts(name, 1).expect("a known planner");
            if let Ok(out) = planner.plan(problem, seed, &mut Silent) {
                history.constructions += out.history.constructions;
                if let Some(f) = replay_plan(&out.plan, &mut history) {
                    offer(&mut best, &mut most_punctual, f);
                }
            }
        }
        // Rocking walks: the fleet on cyclic's walk, turning back along it now and then
        // (walks flown round and round are periodic; rocking ones keep the spacing).
        let mut rng = rng::stream(seed, 0, 1);
        let mut rocker = Builder::new(problem);
        super::cyclic::rocking(
            problem,
            ROCKING,
            &mut rng,
            &mut rocker,
            |b, costs, cycle| {
                history.constructions += 1;
                // The plain walk always enters; a rocking one only when it meets every period:
                // one that does not is a poor basin for the search (the walk is too slow for
                // the periods).
                if cycle.is_some() && costs.j1 > 0.0 {
                    return;
                }
                offer(&mut best, &mut most_punctual, Found::of(b, costs));
            },
        );
        let colony_effort = ((self.effort as f64
            * if problem.instance.is_loop() {
                COLONY_SHARE_LOOP
            } else {
                COLONY_SHARE
            }) as usize)
            .max(1);
        let ants = 15.min(colony_effort);
        let params = ColonyParams {
            ants,
            iterations: (colony_effort / ants).max(1),
            ..ColonyParams::default()
        };
        let colony = Colony::new(ColonyConfig::omaco().with_params(params));
        let mut transition = None;
        if let Ok(mut run) = ColonyRun::new(&colony, problem, seed) {
            for _ in 0..params.iterations {
                run.iterate();
            }
            let (out, t) = run.finish_with_transition();
            transition = Some(t);
            history.constructions += out.history.constructions;
            if let Some(f) = replay_plan(&out.plan, &mut history) {
                offer(&mut best, &mut most_punctual, f);
            }
        }

        // 2 and 3. Rounds of `batch` candidates: fresh rollouts of the target policy for the
        // first [`FRESH_SHARE`] of the rounds, then rebuilds of the incumbent's suffix.
        let remaining = self
            .effort
            .saturating_sub(history.constructions)
            .max(self.batch);
        let rounds = remaining.div_ceil(self.batch);
        let fresh_rounds = ((rounds as f64 * FRESH_SHARE) as usize).max(1);
        let mut slots: Vec<Slot<'_>> = (0..self.batch)
            .map(|_| Slot {
                builder: Builder::new(problem),
                aim: Aim::new(problem, &targets),
                costs: Costs::combine(0.0, 0.0, 1.0),
            })
            .collect();
        let (mut gaps, mut last_scratch, mut weak) = (Vec::new(), Vec::new(), Vec::new());
        let (mut main_routes, mut second_routes) = (Routes::default(), Routes::default());
        for round in 0..rounds {
            let fresh = round < fresh_rounds;
            let main = best.as_ref().map(|b| &b.log[..]).filter(|_| !fresh);
            // Three candidates in four rebuild the most punctual plan while the best one misses a
            // period and the punctual one is clean.
            let second = most_punctual
                .as_ref()
                .filter(|p| {
                    !fresh && p.stats.clean() && best.as_ref().is_some_and(|b| b.costs.j1 > 0.0)
                })
                .map(|p| &p.log[..]);
            // Where re-routes of the best plan aim half the time: its overdue gaps (mending
            // the small overdue of a plan with high entropy is how a punctual one is
            // found), or once it meets every period, the visits of its weakest node.
            gaps.clear();
            if let Some(b) = best.as_ref().filter(|_| !fresh) {
                if b.costs.j1 > 0.0 {
                    overdue_gaps(problem, &b.paths, &mut last_scratch, &mut gaps);
                } else {
                    weakest_visits(problem, &b.paths, &b.entropies, &mut gaps);
                }
            }
            // The punctual line's re-routes aim at its weakest node: it meets every period
            // already, so only its entropy can improve.
            weak.clear();
            if let (Some(_), Some(p)) = (second, most_punctual.as_ref()) {
                weakest_visits(problem, &p.paths, &p.entropies, &mut weak);
                second_routes.of(problem, &p.paths);
            }
            if let Some(b) = best.as_ref().filter(|_| main.is_some()) {
                main_routes.of(problem, &b.paths);
            }
            slots.par_iter_mut().enumerate().for_each(|(z, s)| {
                let (incumbent, gaps, routes) = match second {
                    Some(log) if 4 * z < 3 * self.batch => (Some(log), &weak[..], &second_routes),
                    _ => (main, &gaps[..], &main_routes),
                };
                let mut rng = rng::stream(seed, round as u64 + 1, z as u64);
                s.aim.draw(&mut rng);
                if let Some(log) = incumbent.filter(|_| rng.random::<f64>() < REJOIN_SHARE) {
                    let (cut, reroute, node) = cut_of(&mut rng, k, gaps, uavs);
                    let uav = reroute.unwrap_or_else(|| rng.random_range(0..uavs));
                    let mut p = Rejoin {
                        aim: &mut s.aim,
                        routes,
                        targets: &targets,
                        uav,
                        cut,
                        via: if rng.random::<f64>() < 0.5 {
                            node
                        } else {
                            NONE
                        },
                        detour: rng.random_range(1..=MAX_DETOUR),
                        leg: Vec::new(),
                    };
                    s.costs = s.builder.build_replay(
                        problem,
                        &mut p,
                        false,
                        &mut rng,
                        log,
                        cut,
                        Some(uav),
                    );
                    return;
                }
                // Half the candidates go on by the colony's rule with its pheromone (OMACO's
                // choice among neighbours), half by the target policy.
                s.costs = match transition.as_ref().filter(|_| rng.random::<f64>() < 0.5) {
                    Some(t) => {
                        let mut p = t.policy();
                        candidate(
                            &mut s.builder,
                            problem,
                            &mut p,
                            true,
                            &mut rng,
                            incumbent,
                            gaps,
                            uavs,
                        )
                    }
                    None => candidate(
                        &mut s.builder,
                        problem,
                        &mut s.aim,
                        false,
                        &mut rng,
                        incumbent,
                        gaps,
                        uavs,
                    ),
                };
            });
            let mut top: Option<(usize, f64)> = None;
            let mut pick_punctual: Option<(usize, f64)> = None;
            for (z, s) in slots.iter().enumerate() {
                history.constructions += 1;
                history.forced_total += s.builder.stats().forced;
                let stats = s.builder.stats();
                let me = (&s.costs, &stats, soft_min(s.builder.entropies()));
                if top.is_none_or(|(p, soft)| {
                    ahead(me, (&slots[p].costs, &slots[p].builder.stats(), soft))
                }) {
                    top = Some((z, me.2));
                }
                let over = pick_punctual.is_none_or(|(p, soft)| {
                    punctual(me, (&slots[p].costs, &slots[p].builder.stats(), soft))
                });
                if over
                    && most_punctual
                        .as_ref()
                        .is_none_or(|b| punctual(me, (&b.costs, &b.stats, b.soft)))
                {
                    pick_punctual = Some((z, me.2));
                }
            }
            let found = |(p, _): (usize, f64)| Found::of(&slots[p].builder, slots[p].costs);
            if let Some(p) = pick_punctual {
                most_punctual = Some(found(p));
            }
            if let Some((p, soft)) = top {
                let me = (&slots[p].costs, &slots[p].builder.stats(), soft);
                if best
                    .as_ref()
                    .is_none_or(|b| ahead(me, (&b.costs, &b.stats, b.soft)))
                {
                    best = Some(found((p, soft)));
                }
            }
            let best_j = best.as_ref().map_or(f64::INFINITY, |b| b.costs.j);
            history.best_per_iteration.push(best_j);
            observer.on_iteration(round + 1, rounds, best_j);
        }
        let best = best.expect("at least one construction ran");
        // model.md: the first round whose best-so-far J equals the final J.
        history.best_iteration =
            History::iteration_of_best(&history.best_per_iteration, best.costs.j);
        history.forced_in_plan = best.stats.forced;
        history.uncovered_in_plan = best.stats.uncovered;
        history.taboo_released = best.stats.taboo_released;
        history.lock_released = best.stats.lock_released;
        Ok(Outcome {
            plan: Plan::new(best.paths.chunks(k).map(<[u32]>::to_vec).collect()),
            costs: best.costs,
            history,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::planners::with_rollouts;

    fn paper_complete_10() -> Problem {
        let text = include_str!("../../../../configs/scenarios/paper-complete-10.toml");
        omaco_model::Scenario::from_toml_str(text, "paper-complete-10.toml")
            .unwrap()
            .problem()
            .unwrap()
    }

    fn plan_of(p: &Problem, name: &str, seed: u64) -> Outcome {
        with_rollouts(name, 1)
            .unwrap()
            .plan(p, seed, &mut Silent)
            .unwrap()
    }

    #[test]
    fn overdue_gaps_are_where_j1_comes_from() {
        let p = paper_complete_10();
        let inst = &p.instance;
        let k = inst.horizon;
        let (mut last, mut gaps) = (Vec::new(), Vec::new());
        let mut seen_overdue = false;
        for (name, seed) in [
            ("random", 1),
            ("random", 2),
            ("cyclic", 1),
            ("greedy-overdue", 1),
        ] {
            let out = plan_of(&p, name, seed);
            overdue_gaps(&p, &out.plan.paths.concat(), &mut last, &mut gaps);
            // Independently: each node's visit steps (the start k = 1 counting for all).
            let mut expected = Vec::new();
            let mut j1: f64 = 0.0;
            for i in 0..inst.task_count as u32 {
                let mut prev = 0;
                for t in 1..k {
                    if out.plan.paths.iter().any(|q| q[t] == i) {
                        let gap = (t - prev) as f64 * inst.step_seconds;
                        let period = inst.periods[i as usize];
                        if gap > period {
                            expected.push((prev as u32, t as u32, NONE, i));
                            j1 = j1.max((gap - period) / period);
                        }
                        prev = t;
                    }
                }
            }
            let mut got = gaps.clone();
            got.sort_unstable();
            expected.sort_unstable();
            assert_eq!(got, expected, "{name} {seed}");
            assert!(
                (j1 - out.costs.j1).abs() < 1e-9,
                "{name} {seed}: {j1} vs {}",
                out.costs.j1
            );
            seen_overdue |= !gaps.is_empty();
        }
        assert!(seen_overdue, "the random plans should miss some period");
    }
    #[test]
    fn overdue_gaps_of_a_loop_plan_include_the_wrap() {
        let text = include_str!("../../../../configs/scenarios/paper-complete-10.toml");
        let mut s = omaco_model::Scenario::from_toml_str(text, "paper-complete-10.toml").unwrap();
        s.starts.truncate(1);
        s.shared_start = false;
        let mut s = s.with_fleet(3).unwrap();
        s.cost.mode = omaco_model::HorizonMode::Loop;
        let p = omaco_model::Scenario::from_toml_str(&s.to_toml_string(), "loop")
            .unwrap()
            .problem()
            .unwrap();
        let inst = &p.instance;
        let k = inst.horizon;
        let (mut last, mut gaps) = (Vec::new(), Vec::new());
        let mut seen_wrap = false;
        for (name, seed) in [("random", 1), ("random", 2), ("greedy-overdue", 1)] {
            let out = plan_of(&p, name, seed);
            overdue_gaps(&p, &out.plan.paths.concat(), &mut last, &mut gaps);
            // Independently: each node's visit steps as a cycle of K steps.
            let mut j1: f64 = 0.0;
            let mut wraps = 0;
            let mut overdue_nodes = Vec::new();
            for i in 0..inst.task_count as u32 {
                let steps: Vec<usize> = (0..k)
                    .filter(|&t| out.plan.paths.iter().any(|q| q[t] == i))
                    .collect();
                let period = inst.periods[i as usize];
                for (n, &t) in steps.iter().enumerate() {
                    let gap = if n == 0 {
                        k - steps[steps.len() - 1] + t
                    } else {
                        t - steps[n - 1]
                    } as f64
                        * inst.step_seconds;
                    if gap > period {
                        j1 = j1.max((gap - period) / period);
                        wraps += (n == 0) as usize;
                        if overdue_nodes.last() != Some(&i) {
                            overdue_nodes.push(i);
                        }
                    }
                }
            }
            // Each overdue wrap is two windows: after the last visit and before the first.
            let at_end = gaps.iter().filter(|g| g.1 == k as u32).count();
            assert_eq!(at_end, wraps, "{name} {seed}");
            // The nodes of the windows are the nodes that miss a period.
            let mut nodes: Vec<u32> = gaps.iter().map(|g| g.3).collect();
            nodes.sort_unstable();
            nodes.dedup();
            assert_eq!(nodes, overdue_nodes, "{name} {seed}");
            assert!(
                (j1 - out.costs.j1).abs() < 1e-9,
                "{name} {seed}: {j1} vs {}",
                out.costs.j1
            );
            seen_wrap |= wraps > 0;
        }
        assert!(seen_wrap, "some plan should miss a period across the wrap");
    }

    #[test]
    fn weakest_visits_aim_at_every_node_at_the_minimum_and_its_tail() {
        let p = paper_complete_10();
        let k = p.instance.horizon;
        let paths = plan_of(&p, "greedy-overdue", 1).plan.paths.concat();
        // Nodes 2 and 5 tie at the minimum; node 7 is only just above it.
        let mut entropies = vec![2.3; p.instance.task_count];
        (entropies[2], entropies[5], entropies[7]) = (1.5, 1.5, 1.5 + 1e-6);
        let mut out = Vec::new();
        weakest_visits(&p, &paths, &entropies, &mut out);
        for i in [2u32, 5] {
            let window = (p.instance.periods[i as usize] / p.instance.step_seconds).ceil() as u32;
            // Independently: every visit after step 1, by the UAV that made it.
            let mut expected = Vec::new();
            let mut last = 0;
            for (m, path) in paths.chunks(k).enumerate() {
                for (t, _) in path.iter().enumerate().skip(1).filter(|&(_, &v)| v == i) {
                    expected.push((t as u32 - window.min(t as u32), t as u32, m as u32, i));
                    last = last.max(t as u32);
                }
            }
            assert!(!expected.is_empty(), "node {i} is visited");
            // The open interval after the last visit, for any UAV.
            if (last as usize) + 1 < k {
                expected.push((last, k as u32, NONE, i));
            }
            let mut got: Vec<Focus> = out.iter().copied().filter(|f| f.3 == i).collect();
            got.sort_unstable();
            expected.sort_unstable();
            assert_eq!(got, expected, "node {i}");
        }
        assert!(
            out.iter().all(|f| f.3 == 2 || f.3 == 5),
            "only the nodes at the minimum"
        );
    }

    /// The task nodes of `path` from step `from` on, in order.
    fn route_after(p: &Problem, path: &[u32], from: usize) -> Vec<u32> {
        path[from..]
            .iter()
            .copied()
            .filter(|&v| p.graph.is_task(v))
            .collect()
    }

    /// The longest run of `a` found contiguous in `b`.
    fn longest_common_run(a: &[u32], b: &[u32]) -> usize {
        let mut best = 0;
        for i in 0..a.len() {
            for j in 0..b.len() {
                let l = a[i..]
                    .iter()
                    .zip(&b[j..])
                    .take_while(|(x, y)| x == y)
                    .count();
                best = best.max(l);
            }
        }
        best
    }

    #[test]
    fn a_rejoin_reroute_leaves_the_route_and_comes_back_to_it() {
        let p = paper_complete_10();
        let k = p.instance.horizon;
        let targets = Targets::new(&p.graph, BALL);
        let old = plan_of(&p, "greedy-overdue", 1).plan;
        let log = log_of_plan(&p, &old).unwrap();
        let flat = old.paths.concat();
        let mut routes = Routes::default();
        routes.of(&p, &flat);
        let mut builder = Builder::new(&p);
        let mut aim = Aim::new(&p, &targets);
        let mut changed = 0;
        for (trial, cut) in [60u32, 150, 240, 330].into_iter().enumerate() {
            let uav = trial % p.instance.uav_count();
            let mut rng = rng::stream(7, trial as u64, 0);
            aim.draw(&mut rng);
            let mut policy = Rejoin {
                aim: &mut aim,
                routes: &routes,
                targets: &targets,
                uav,
                cut,
                via: NONE,
                detour: 1,
                leg: Vec::new(),
            };
            builder.build_replay(&p, &mut policy, false, &mut rng, &log, cut, Some(uav));
            let new = builder.flat_paths();
            let cut = cut as usize;
            // The prefix is the old plan's, exactly.
            for m in 0..p.instance.uav_count() {
                assert_eq!(
                    new[m * k..m * k + cut],
                    flat[m * k..m * k + cut],
                    "trial {trial}"
                );
            }
            let (was, now) = (
                route_after(&p, &flat[uav * k..(uav + 1) * k], cut),
                route_after(&p, &new[uav * k..(uav + 1) * k], cut),
            );
            if was != now {
                changed += 1;
            }
            // Back on the old route after a detour of one decision: most of the old visits
            // follow in their order (a suffix flown afresh on ten nodes would not).
            let run = longest_common_run(&was, &now);
            assert!(
                2 * run >= was.len(),
                "trial {trial}: only {run} of {} old visits in order",
                was.len()
            );
            let plan = Plan::new(new.chunks(k).map(<[u32]>::to_vec).collect());
            let report = omaco_model::check(&p.instance, &plan);
            assert!(report.is_feasible(), "trial {trial}: {report:?}");
        }
        assert!(
            changed >= 3,
            "the detour should change the route: {changed} of 4"
        );
    }
}
