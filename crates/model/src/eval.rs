//! The evaluator of waiting times, periods, J1, entropies, J2 and J, in O(K·M + visits).
//!
//! Waiting times are never stored per step: a node's period at a visit is the time since
//! its last visit (or since k = 1), which is what (7) and (9) give when unrolled. The
//! literal, term-by-term form of (1)-(16) is [`crate::dense`], kept as the test oracle.

use crate::{Instance, Plan, Reading};

const NEVER: u32 = u32::MAX;

/// The costs of (12), (15) and (16).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Costs {
    pub j1: f64,
    /// +infinity when the minimum entropy is 0.
    pub j2: f64,
    /// +infinity when J2 is (and w < 1).
    pub j: f64,
    pub min_entropy: f64,
}

impl Costs {
    /// J = w J1 + (1 - w) J2, with w = 1 meaning J1 alone even when J2 is infinite.
    pub fn combine(j1: f64, min_entropy: f64, weight: f64) -> Costs {
        let j2 = if min_entropy > 0.0 {
            1.0 / min_entropy
        } else {
            f64::INFINITY
        };
        let j = if weight >= 1.0 {
            j1
        } else {
            weight * j1 + (1.0 - weight) * j2
        };
        Costs {
            j1,
            j2,
            j,
            min_entropy,
        }
    }
}

/// Per-task-node results, as `per_node` of the plan file.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct NodeStats {
    pub index: usize,
    /// Steps at which the node is occupied, k = 1 included.
    pub visits: u32,
    /// p~_i in seconds, in step order.
    pub periods: Vec<f64>,
    /// 0 when there is no period.
    pub max_period: f64,
    /// 0 when there is no period.
    pub mean_period: f64,
    /// H_i, natural logarithm.
    pub entropy: f64,
    /// max(0, max period - T_i) in seconds, under the instance's reading (with-tail
    /// compares the open interval after the last visit too).
    pub overdue: f64,
    /// f_{K,i}: seconds from the last visit (or k = 1) to the end of the horizon.
    /// Absent from files of other programs: read as 0 there.
    #[serde(default)]
    pub tail: f64,
}

/// A full evaluation of a plan.
#[derive(Debug, Clone, PartialEq)]
pub struct Evaluation {
    pub costs: Costs,
    pub reading: Reading,
    pub per_node: Vec<NodeStats>,
    /// Task nodes removed before step K (`Instance::needs_visit`): (3) asks no visit of
    /// them, so they are never "unvisited"; their periods until then count.
    pub retired: Vec<usize>,
}

impl Evaluation {
    /// The worst task node: a never-visited one before any visited one (the longest
    /// normalised open interval among those, i.e. the shortest T_i), then the largest
    /// normalised overdue, then the lowest entropy.
    pub fn worst_node(&self, instance: &Instance) -> usize {
        let mut best = 0;
        let key = |s: &NodeStats| {
            let t = instance.periods[s.index];
            if s.visits == 0 {
                (1u8, s.tail / t, 0.0)
            } else {
                (0u8, s.overdue / t, -s.entropy)
            }
        };
        for (i, s) in self.per_node.iter().enumerate() {
            if s.visits == 0 && self.retired.contains(&i) {
                continue;
            }
            if key(s) > key(&self.per_node[best]) {
                best = i;
            }
        }
        best
    }

    /// Task nodes never visited (constraint (3)), in index order.
    pub fn unvisited(&self) -> Vec<usize> {
        self.per_node
            .iter()
            .filter(|s| s.visits == 0 && !self.retired.contains(&s.index))
            .map(|s| s.index)
            .collect()
    }
}

/// Accumulates task-node visits in non-decreasing step order and turns them into costs.
/// Buffers are reused between plans: no allocation once warm.
#[derive(Debug, Clone, Default)]
pub struct Evaluator {
    last: Vec<u32>,
    /// f_{1,i} / c of a plan that starts from a state (0 at a cold start): the first period
    /// of a node is measured from its last visit before step 1.
    origin: Vec<u32>,
    /// 0-based steps `lo[i]..hi[i]` over which task node i counts (`Instance::task_span`):
    /// a node added mid-horizon starts at `lo` as at a cold start; visits outside are no
    /// visits of the plan.
    lo: Vec<u32>,
    hi: Vec<u32>,
    /// A loop plan's periods are read cyclically (`HorizonMode::Loop`): a node's first
    /// visit of the lap ends no period; [`Evaluator::finish`] adds the one across the wrap,
    /// from its last visit to its first of the next lap, K - last + first steps.
    looped: bool,
    wrapped: bool,
    first: Vec<u32>,
    visits: Vec<u32>,
    max_period: Vec<u32>,
    /// (node, period in steps) of every period, in step order, for the entropies.
    keys: Vec<(u32, u32)>,
    /// Scratch of the entropies: periods grouped by node, and counts per period value.
    offsets: Vec<u32>,
    fill: Vec<u32>,
    grouped: Vec<u32>,
    stamp: Vec<u32>,
    count: Vec<u32>,
    entropy: Vec<f64>,
    /// n ln n for n = 0.. (grown on demand): H = ln n - (1/n) Σ c ln c needs no log per
    /// distinct value.
    n_ln_n: Vec<f64>,
}

impl Evaluator {
    pub fn new(instance: &Instance) -> Self {
        let mut e = Evaluator::default();
        e.reset_for(instance);
        e
    }

    /// Forgets the previous plan and takes the instance's initial state (a cold start when
    /// it has none).
    pub fn reset_for(&mut self, instance: &Instance) {
        self.reset(instance.task_count);
        self.looped = instance.is_loop();
        if instance.state.is_some() {
            for (i, o) in self.origin.iter_mut().enumerate() {
                *o = instance.initial_waiting(i);
            }
        }
        if instance.task_spans.is_some() {
            for i in 0..instance.task_count {
                let (lo, hi) = instance.task_span(i);
                self.lo[i] = lo as u32;
                self.hi[i] = hi as u32;
            }
        }
    }

    /// Forgets the previous plan.
    pub fn reset(&mut self, task_count: usize) {
        self.last.clear();
        self.last.resize(task_count, NEVER);
        self.visits.clear();
        self.visits.resize(task_count, 0);
        self.first.clear();
        self.first.resize(task_count, NEVER);
        self.wrapped = false;
        self.origin.clear();
        self.origin.resize(task_count, 0);
        self.lo.clear();
        self.lo.resize(task_count, 0);
        self.hi.clear();
        self.hi.resize(task_count, u32::MAX);
        self.max_period.clear();
        self.max_period.resize(task_count, 0);
        self.keys.clear();
        self.entropy.clear();
        self.entropy.resize(task_count, 0.0);
    }

    /// A UAV is at task node `node` at 0-based step `k0` (step k = k0 + 1). Steps must not
    /// decrease between calls; two UAVs on one node at one step count once (x is an OR).
    /// Returns the period that ended, in steps, if any.
    #[inline]
    pub fn visit(&mut self, node: u32, k0: u32) -> Option<u32> {
        let i = node as usize;
        let last = self.last[i];
        if last == k0 || k0 < self.lo[i] || k0 >= self.hi[i] {
            return None;
        }
        self.visits[i] += 1;
        self.last[i] = k0;
        let period = if last == NEVER {
            // Once per node: a loop's first visit ends the period across the wrap, which
            // `finish` adds; k = 1 ends none at a cold start, nor a node's first step.
            self.first[i] = k0;
            if k0 == self.lo[i] || self.looped {
                return None;
            }
            k0 - self.lo[i] + self.origin[i]
        } else {
            k0 - last
        };
        if period > self.max_period[i] {
            self.max_period[i] = period;
        }
        self.keys.push((node, period));
        Some(period)
    }

    /// Feeds every task-node position of `paths` in step order, each path placed at its
    /// UAV's span ([`Instance::at`]); what lies outside the horizon or the span is no
    /// position of the plan.
    pub fn visit_plan<P: AsRef<[u32]>>(&mut self, instance: &Instance, paths: &[P]) {
        if instance.spans.is_none() {
            self.visit_paths(instance.task_count, instance.horizon, paths);
            return;
        }
        for k0 in 0..instance.horizon {
            for (m, p) in paths.iter().enumerate() {
                if let Some(v) = instance.at(p.as_ref(), m, k0)
                    && (v as usize) < instance.task_count
                {
                    self.visit(v, k0 as u32);
                }
            }
        }
    }

    /// Feeds every task-node position of `paths` in step order, over the first `horizon`
    /// steps: a path shorter than that (a (4) violation) counts as far as it goes, and
    /// positions past the horizon are not part of the plan.
    pub fn visit_paths<P: AsRef<[u32]>>(&mut self, task_count: usize, horizon: usize, paths: &[P]) {
        for k0 in 0..horizon {
            for p in paths {
                if let Some(&v) = p.as_ref().get(k0)
                    && (v as usize) < task_count
                {
                    self.visit(v, k0 as u32);
                }
            }
        }
    }

    /// Visits so far at task node `node`.
    pub fn visits(&self, node: usize) -> u32 {
        self.visits[node]
    }

    /// Last step (0-based) at which `node` was visited, if any.
    pub fn last_visit(&self, node: usize) -> Option<u32> {
        (self.last[node] != NEVER).then_some(self.last[node])
    }

    /// Costs of the visits fed so far, for a horizon of `instance.horizon` steps.
    pub fn finish(&mut self, instance: &Instance) -> Costs {
        let c = instance.step_seconds;
        let horizon = instance.horizon as u32;
        if self.looped && !self.wrapped {
            self.wrapped = true;
            for i in 0..instance.task_count {
                if let Some(p) = self.wrap_steps(i, horizon) {
                    self.max_period[i] = self.max_period[i].max(p);
                    self.keys.push((i as u32, p));
                }
            }
        }
        let mut j1 = 0.0f64;
        for i in 0..instance.task_count {
            let mut worst = self.max_period[i];
            if instance.cost.reading == Reading::WithTail {
                worst = worst.max(self.tail_steps(i, horizon));
            }
            let t = instance.periods[i];
            let over = (worst as f64 * c - t).max(0.0) / t;
            j1 = j1.max(over);
        }
        self.compute_entropies();
        let min_h = self.entropy.iter().copied().fold(f64::INFINITY, f64::min);
        let min_h = if min_h.is_finite() { min_h } else { 0.0 };
        Costs::combine(j1, min_h, instance.cost.weight)
    }

    /// H_i of every task node of the plan last finished (0 for fewer than two periods).
    pub fn entropies(&self) -> &[f64] {
        &self.entropy
    }

    /// A loop plan's period across the wrap of node `i`, in steps: from its last visit of
    /// a lap to its first of the next (K for a node visited once). `None` outside a loop
    /// and for a node never visited.
    pub fn wrap_steps(&self, i: usize, horizon: u32) -> Option<u32> {
        (self.looped && self.last[i] != NEVER).then(|| horizon - self.last[i] + self.first[i])
    }

    /// f at the node's last step (K, or the step it was removed), in steps.
    fn tail_steps(&self, i: usize, horizon: u32) -> u32 {
        let end = horizon.min(self.hi[i]).saturating_sub(1);
        if self.last[i] == NEVER {
            return end.saturating_sub(self.lo[i]) + self.origin[i];
        }
        end.saturating_sub(self.last[i])
    }

    /// H_i of every node in O(visits + N + K): periods are grouped by node (a counting
    /// sort that keeps step order), then counted per value with stamps; no sort, no map.
    fn compute_entropies(&mut self) {
        let n = self.entropy.len();
        self.offsets.clear();
        self.offsets.resize(n + 1, 0);
        for &(i, _) in &self.keys {
            self.offsets[i as usize + 1] += 1;
        }
        for i in 0..n {
            self.offsets[i + 1] += self.offsets[i];
        }
        self.fill.clear();
        self.fill.extend_from_slice(&self.offsets[..n]);
        self.grouped.resize(self.keys.len(), 0);
        for &(i, p) in &self.keys {
            let f = &mut self.fill[i as usize];
            self.grouped[*f as usize] = p;
            *f += 1;
        }
        let max_p = self.max_period.iter().copied().max().unwrap_or(0) as usize;
        if self.stamp.len() <= max_p {
            self.stamp.resize(max_p + 1, NEVER);
            self.count.resize(max_p + 1, 0);
        }
        for i in 0..n {
            let periods = &self.grouped[self.offsets[i] as usize..self.offsets[i + 1] as usize];
            let len = periods.len();
            if len < 2 {
                self.entropy[i] = 0.0;
                continue;
            }
            while self.n_ln_n.len() <= len {
                let x = self.n_ln_n.len() as f64;
                self.n_ln_n.push(if x > 0.0 { x * x.ln() } else { 0.0 });
            }
            for &p in periods {
                let p = p as usize;
                if self.stamp[p] != i as u32 {
                    self.stamp[p] = i as u32;
                    self.count[p] = 0;
                }
                self.count[p] += 1;
            }
            // H = -Σ (c/n) ln(c/n) = (n ln n - Σ c ln c) / n, each distinct value once.
            let mut sum = 0.0;
            for &p in periods {
                let p = p as usize;
                if self.stamp[p] == i as u32 {
                    sum += self.n_ln_n[self.count[p] as usize];
                    self.stamp[p] = NEVER;
                }
            }
            let total = self.n_ln_n[len];
            // One distinct value gives 0 up to rounding; report exactly 0, never below.
            self.entropy[i] = if sum == total {
                0.0
            } else {
                ((total - sum) / len as f64).max(0.0)
            };
        }
    }
}

/// Costs of a plan (allocates its scratch; planners keep an [`Evaluator`] instead).
pub fn costs(instance: &Instance, plan: &Plan) -> Costs {
    let mut e = Evaluator::new(instance);
    e.visit_plan(instance, &plan.paths);
    e.finish(instance)
}

/// Full evaluation: costs and per-node statistics.
pub fn evaluate(instance: &Instance, plan: &Plan) -> Evaluation {
    let n = instance.task_count;
    let c = instance.step_seconds;
    let mut e = Evaluator::new(instance);
    let mut periods: Vec<Vec<f64>> = vec![Vec::new(); n];
    for k0 in 0..instance.horizon {
        for (m, p) in plan.paths.iter().enumerate() {
            let Some(v) = instance.at(p, m, k0) else {
                continue;
            };
            if (v as usize) < n
                && let Some(steps) = e.visit(v, k0 as u32)
            {
                periods[v as usize].push(steps as f64 * c);
            }
        }
    }
    let costs = e.finish(instance);
    let horizon = instance.horizon as u32;
    // A loop's period across the wrap ends at the node's first visit: first in step order.
    for (i, p) in periods.iter_mut().enumerate() {
        if let Some(w) = e.wrap_steps(i, horizon) {
            p.insert(0, w as f64 * c);
        }
    }
    let per_node = periods
        .into_iter()
        .enumerate()
        .map(|(i, periods)| {
            let max_period = periods.iter().copied().fold(0.0, f64::max);
            let mean_period = if periods.is_empty() {
                0.0
            } else {
                periods.iter().sum::<f64>() / periods.len() as f64
            };
            let tail = e.tail_steps(i, horizon) as f64 * c;
            let worst = match instance.cost.reading {
                Reading::Paper => max_period,
                Reading::WithTail => max_period.max(tail),
            };
            NodeStats {
                index: i,
                visits: e.visits[i],
                max_period,
                mean_period,
                entropy: e.entropy[i],
                overdue: (worst - instance.periods[i]).max(0.0),
                tail,
                periods,
            }
        })
        .collect();
    Evaluation {
        costs,
        reading: instance.cost.reading,
        per_node,
        retired: (0..n).filter(|&i| !instance.needs_visit(i)).collect(),
    }
}
