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

/// What every visit of a node reads and writes, in one record (one bounds check) of 16
/// bytes, four to a cache line: on a large site the record of the node a UAV arrives at
/// is a miss, so what only a node's first visit, a span or `finish` reads is apart
/// ([`Cold`]).
#[derive(Debug, Clone, Default)]
#[repr(align(16))]
struct Node {
    last: u32,
    visits: u32,
    max_period: u32,
    /// Periods ended at the node so far (the wrap period included once `finish` adds it).
    periods: u32,
}

/// What only a node's first visit, a node with a span of its own, and `finish` read of it.
#[derive(Debug, Clone, Copy)]
struct Cold {
    /// The first visit of the plan (a loop's wrap period ends there).
    first: u32,
    /// 0-based steps `lo..hi` over which the node counts (`Instance::task_span`): a node
    /// added mid-horizon starts at `lo` as at a cold start; visits outside are no visits
    /// of the plan. `len` is `hi - lo` (0 for an empty span), so that the span is one
    /// comparison.
    lo: u32,
    len: u32,
    hi: u32,
    /// f_{1,i} / c of a plan that starts from a state (0 at a cold start): the first
    /// period of a node is measured from its last visit before step 1.
    origin: u32,
}

impl Cold {
    const START: Cold = Cold {
        first: NEVER,
        lo: 0,
        len: u32::MAX,
        hi: u32::MAX,
        origin: 0,
    };
}

impl Node {
    fn start() -> Self {
        let mut s = Node::default();
        s.clear();
        s
    }

    /// A cold start.
    fn clear(&mut self) {
        self.last = NEVER;
        self.visits = 0;
        self.max_period = 0;
        self.periods = 0;
    }
    fn wrap_steps(&self, cold: &Cold, horizon: u32) -> Option<u32> {
        (self.last != NEVER).then(|| horizon - self.last + cold.first)
    }

    /// f at the node's last step (K, or the step it was removed), in steps.
    fn tail_steps(&self, cold: &Cold, horizon: u32) -> u32 {
        let end = horizon.min(cold.hi).saturating_sub(1);
        if self.last == NEVER {
            return end.saturating_sub(cold.lo) + cold.origin;
        }
        end.saturating_sub(self.last)
    }
}

/// Accumulates task-node visits in non-decreasing step order and turns them into costs.
/// Buffers are reused between plans: no allocation once warm.
#[derive(Debug, Clone, Default)]
pub struct Evaluator {
    nodes: Vec<Node>,
    cold: Vec<Cold>,
    /// A loop plan's periods are read cyclically (`HorizonMode::Loop`): a node's first
    /// visit of the lap ends no period; [`Evaluator::finish`] adds the one across the wrap,
    /// from its last visit to its first of the next lap, K - last + first steps.
    looped: bool,
    wrapped: bool,
    /// Some node has a span of its own (`Instance::task_spans`): a visit reads its
    /// [`Cold`] record.
    spans: bool,
    /// Every period as it ends, (node, steps), in step order (a loop's wrap periods last,
    /// added by `finish`): one sequential stream. Per-node lists written as visits come
    /// were a scattered write per visit, a third of a 10,000-node construction's time.
    /// `finish` groups them by node (a counting sort that keeps their order) into
    /// `grouped`, node i's at `offsets[i]..offsets[i + 1]`.
    log: Vec<(u32, u32)>,
    grouped: Vec<u32>,
    offsets: Vec<usize>,
    fill: Vec<usize>,
    /// Scratch of the entropies: per period value, the stamp of the node being counted
    /// (high half) and its count of the value (low half), so that the table is never
    /// cleared; the last stamp given; one node's distinct values in order of first
    /// appearance.
    tally: Vec<u64>,
    stamp: u32,
    distinct: Vec<u32>,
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
        let state = instance.state.is_some();
        let spans = instance.task_spans.is_some();
        self.spans = spans;
        if !state && !spans {
            return;
        }
        for (i, cold) in self.cold.iter_mut().enumerate() {
            if state {
                cold.origin = instance.initial_waiting(i);
            }
            if spans {
                let (lo, hi) = instance.task_span(i);
                cold.lo = lo as u32;
                cold.hi = hi as u32;
                cold.len = cold.hi.saturating_sub(cold.lo);
            }
        }
    }

    /// Forgets the previous plan.
    pub fn reset(&mut self, task_count: usize) {
        self.nodes.truncate(task_count);
        for s in &mut self.nodes {
            s.clear();
        }
        self.nodes.resize_with(task_count, Node::start);
        self.cold.clear();
        self.cold.resize(task_count, Cold::START);
        self.wrapped = false;
        self.spans = false;
        self.log.clear();
        self.entropy.clear();
        self.entropy.resize(task_count, 0.0);
    }

    /// A UAV is at task node `node` at 0-based step `k0` (step k = k0 + 1). Steps must not
    /// decrease between calls; two UAVs on one node at one step count once (x is an OR).
    /// Returns the period that ended, in steps, if any.
    #[inline]
    pub fn visit(&mut self, node: u32, k0: u32) -> Option<u32> {
        let s = &mut self.nodes[node as usize];
        let last = s.last;
        if last == k0 {
            return None;
        }
        // Outside lo..hi, k0 - lo wraps to at least len.
        if self.spans {
            let cold = &self.cold[node as usize];
            if k0.wrapping_sub(cold.lo) >= cold.len {
                return None;
            }
        }
        s.visits += 1;
        s.last = k0;
        let period = if last == NEVER {
            // Once per node: a loop's first visit ends the period across the wrap, which
            // `finish` adds; k = 1 ends none at a cold start, nor a node's first step.
            let cold = &mut self.cold[node as usize];
            cold.first = k0;
            if k0 == cold.lo || self.looped {
                return None;
            }
            k0 - cold.lo + cold.origin
        } else {
            k0 - last
        };
        s.max_period = s.max_period.max(period);
        s.periods += 1;
        self.log.push((node, period));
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
        self.nodes[node].visits
    }

    /// Last step (0-based) at which `node` was visited, if any.
    pub fn last_visit(&self, node: usize) -> Option<u32> {
        let last = self.nodes[node].last;
        (last != NEVER).then_some(last)
    }

    /// Costs of the visits fed so far, for a horizon of `instance.horizon` steps.
    pub fn finish(&mut self, instance: &Instance) -> Costs {
        let c = instance.step_seconds;
        let horizon = instance.horizon as u32;
        if self.looped && !self.wrapped {
            self.wrapped = true;
            for (i, (s, cold)) in self.nodes.iter_mut().zip(&self.cold).enumerate() {
                if let Some(p) = s.wrap_steps(cold, horizon) {
                    s.max_period = s.max_period.max(p);
                    s.periods += 1;
                    self.log.push((i as u32, p));
                }
            }
        }
        let tail = instance.cost.reading == Reading::WithTail;
        let mut j1 = 0.0f64;
        for ((s, cold), &t) in self.nodes.iter().zip(&self.cold).zip(&instance.periods) {
            let mut worst = s.max_period;
            if tail {
                worst = worst.max(s.tail_steps(cold, horizon));
            }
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
        if !self.looped {
            return None;
        }
        self.nodes[i].wrap_steps(&self.cold[i], horizon)
    }

    /// The periods of the log grouped by node, in step order within each node
    /// (`grouped`, `offsets`): a counting sort on the counts the records keep.
    fn group(&mut self) {
        let n = self.nodes.len();
        self.offsets.clear();
        self.offsets.push(0);
        let mut at = 0;
        for s in &self.nodes {
            at += s.periods as usize;
            self.offsets.push(at);
        }
        self.fill.clear();
        self.fill.extend_from_slice(&self.offsets[..n]);
        self.grouped.resize(at, 0);
        let (grouped, fill) = (&mut self.grouped[..], &mut self.fill[..]);
        for &(i, p) in &self.log {
            let f = &mut fill[i as usize];
            grouped[*f] = p;
            *f += 1;
        }
    }

    /// Node `i`'s periods in steps, in step order (a loop's wrap period last), of the plan
    /// last finished.
    fn periods(&self, i: usize) -> &[u32] {
        &self.grouped[self.offsets[i]..self.offsets[i + 1]]
    }

    /// H_i of every node in O(visits + N + max period): each node's periods are counted
    /// per value (a table stamped per node, never cleared), and its distinct values summed
    /// in order of first appearance; no map.
    fn compute_entropies(&mut self) {
        self.group();
        let longest = self
            .nodes
            .iter()
            .map(|s| s.periods as usize)
            .max()
            .unwrap_or(0);
        while self.n_ln_n.len() <= longest {
            let x = self.n_ln_n.len() as f64;
            self.n_ln_n.push(if x > 0.0 { x * x.ln() } else { 0.0 });
        }
        let max_p = self.nodes.iter().map(|s| s.max_period).max().unwrap_or(0) as usize;
        if self.tally.len() <= max_p {
            self.tally.resize(max_p + 1, 0);
        }
        if self.distinct.len() < longest {
            self.distinct.resize(longest, 0);
        }
        // Local slices: the stores of the loops below cannot then alias the vectors'
        // pointers, which would be reloaded at every period.
        let tally = &mut self.tally[..];
        let distinct = &mut self.distinct[..];
        let n_ln_n = &self.n_ln_n[..];
        let mut stamp = self.stamp;
        for (i, h) in self.entropy.iter_mut().enumerate() {
            let periods = &self.grouped[self.offsets[i]..self.offsets[i + 1]];
            let len = periods.len();
            if len < 2 {
                *h = 0.0;
                continue;
            }
            // A fresh stamp per node; on wrap-around the table is cleared once.
            stamp = stamp.wrapping_add(1);
            if stamp == 0 {
                tally.fill(0);
                stamp = 1;
            }
            let mine = (stamp as u64) << 32;
            let mut found = 0;
            for &p in periods {
                // Without a branch on a value seen before: it is one half of the time.
                let t = &mut tally[p as usize];
                let seen = *t >> 32 == stamp as u64;
                *t = if seen { *t + 1 } else { mine | 1 };
                distinct[found] = p;
                found += !seen as usize;
            }
            // H = -Σ (c/n) ln(c/n) = (n ln n - Σ c ln c) / n, each distinct value once, in
            // order of first appearance (the order fixes the bits of the sum).
            let mut sum = 0.0;
            for &p in &distinct[..found] {
                sum += n_ln_n[tally[p as usize] as u32 as usize];
            }
            let total = n_ln_n[len];
            // One distinct value gives 0 up to rounding; report exactly 0, never below.
            *h = if sum == total {
                0.0
            } else {
                ((total - sum) / len as f64).max(0.0)
            };
        }
        self.stamp = stamp;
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
    e.visit_plan(instance, &plan.paths);
    let costs = e.finish(instance);
    let horizon = instance.horizon as u32;
    let per_node = e
        .nodes
        .iter()
        .enumerate()
        .map(|(i, s)| {
            // A loop's period across the wrap ends at the node's first visit: first in
            // step order here, although the evaluator adds it last.
            let mut steps = e.periods(i);
            let mut periods = Vec::with_capacity(steps.len());
            if e.wrap_steps(i, horizon).is_some()
                && let Some((&w, rest)) = steps.split_last()
            {
                periods.push(w as f64 * c);
                steps = rest;
            }
            periods.extend(steps.iter().map(|&p| p as f64 * c));
            let max_period = periods.iter().copied().fold(0.0, f64::max);
            let mean_period = if periods.is_empty() {
                0.0
            } else {
                periods.iter().sum::<f64>() / periods.len() as f64
            };
            let tail = s.tail_steps(&e.cold[i], horizon) as f64 * c;
            let worst = match instance.cost.reading {
                Reading::Paper => max_period,
                Reading::WithTail => max_period.max(tail),
            };
            NodeStats {
                index: i,
                visits: s.visits,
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{CostSettings, HorizonMode, Span, State};
    use omaco_graph::Adjacency;
    use proptest::prelude::*;

    /// The evaluator as it was before the per-node records: flat arrays, every period
    /// keyed (node, period) in step order and grouped by a counting sort in `finish`. The
    /// oracle of the bits: the plans the planners pick depend on them.
    struct Sorted {
        last: Vec<u32>,
        first: Vec<u32>,
        origin: Vec<u32>,
        lo: Vec<u32>,
        hi: Vec<u32>,
        max_period: Vec<u32>,
        keys: Vec<(u32, u32)>,
        looped: bool,
        entropy: Vec<f64>,
    }

    impl Sorted {
        fn new(inst: &Instance) -> Self {
            let n = inst.task_count;
            let spans: Vec<(usize, usize)> = (0..n).map(|i| inst.task_span(i)).collect();
            Sorted {
                last: vec![NEVER; n],
                first: vec![NEVER; n],
                origin: (0..n).map(|i| inst.initial_waiting(i)).collect(),
                lo: spans.iter().map(|s| s.0 as u32).collect(),
                hi: match inst.task_spans {
                    Some(_) => spans.iter().map(|s| s.1 as u32).collect(),
                    None => vec![u32::MAX; n],
                },
                max_period: vec![0; n],
                keys: Vec::new(),
                looped: inst.is_loop(),
                entropy: vec![0.0; n],
            }
        }

        fn visit(&mut self, node: u32, k0: u32) -> Option<u32> {
            let i = node as usize;
            let last = self.last[i];
            if last == k0 || k0 < self.lo[i] || k0 >= self.hi[i] {
                return None;
            }
            self.last[i] = k0;
            let period = if last == NEVER {
                self.first[i] = k0;
                if k0 == self.lo[i] || self.looped {
                    return None;
                }
                k0 - self.lo[i] + self.origin[i]
            } else {
                k0 - last
            };
            self.max_period[i] = self.max_period[i].max(period);
            self.keys.push((node, period));
            Some(period)
        }

        fn finish(&mut self, inst: &Instance) -> Costs {
            let horizon = inst.horizon as u32;
            let n = inst.task_count;
            if self.looped {
                for i in 0..n {
                    if self.last[i] != NEVER {
                        let p = horizon - self.last[i] + self.first[i];
                        self.max_period[i] = self.max_period[i].max(p);
                        self.keys.push((i as u32, p));
                    }
                }
            }
            let mut j1 = 0.0f64;
            for i in 0..n {
                let mut worst = self.max_period[i];
                if inst.cost.reading == Reading::WithTail {
                    let end = horizon.min(self.hi[i]).saturating_sub(1);
                    worst = worst.max(if self.last[i] == NEVER {
                        end.saturating_sub(self.lo[i]) + self.origin[i]
                    } else {
                        end.saturating_sub(self.last[i])
                    });
                }
                let t = inst.periods[i];
                j1 = j1.max((worst as f64 * inst.step_seconds - t).max(0.0) / t);
            }
            // The counting sort by node, keeping step order, then counts per value.
            let mut offsets = vec![0usize; n + 1];
            for &(i, _) in &self.keys {
                offsets[i as usize + 1] += 1;
            }
            for i in 0..n {
                offsets[i + 1] += offsets[i];
            }
            let mut fill = offsets.clone();
            let mut grouped = vec![0u32; self.keys.len()];
            for &(i, p) in &self.keys {
                grouped[fill[i as usize]] = p;
                fill[i as usize] += 1;
            }
            let max_p = self.max_period.iter().copied().max().unwrap_or(0) as usize;
            let mut stamp = vec![NEVER; max_p + 1];
            let mut count = vec![0u32; max_p + 1];
            let n_ln_n = |x: usize| {
                let x = x as f64;
                if x > 0.0 { x * x.ln() } else { 0.0 }
            };
            for i in 0..n {
                let periods = &grouped[offsets[i]..offsets[i + 1]];
                let len = periods.len();
                if len < 2 {
                    self.entropy[i] = 0.0;
                    continue;
                }
                for &p in periods {
                    let p = p as usize;
                    if stamp[p] != i as u32 {
                        stamp[p] = i as u32;
                        count[p] = 0;
                    }
                    count[p] += 1;
                }
                let mut sum = 0.0;
                for &p in periods {
                    let p = p as usize;
                    if stamp[p] == i as u32 {
                        sum += n_ln_n(count[p] as usize);
                        stamp[p] = NEVER;
                    }
                }
                let total = n_ln_n(len);
                self.entropy[i] = if sum == total {
                    0.0
                } else {
                    ((total - sum) / len as f64).max(0.0)
                };
            }
            let min_h = self.entropy.iter().copied().fold(f64::INFINITY, f64::min);
            let min_h = if min_h.is_finite() { min_h } else { 0.0 };
            Costs::combine(j1, min_h, inst.cost.weight)
        }
    }

    /// An instance of `n` task nodes alone (the evaluator reads no edges).
    fn nodes(n: usize, horizon: usize, periods: Vec<f64>, cost: CostSettings) -> Instance {
        Instance {
            name: "nodes".into(),
            task_count: n,
            labels: (0..n).map(|i| i.to_string()).collect(),
            periods,
            positions: vec![[0.0, 0.0]; n],
            adjacency: Adjacency::from_edges(n, &[]),
            step_seconds: 2.5,
            horizon,
            starts: vec![0],
            cost,
            state: None,
            spans: None,
            task_spans: None,
        }
    }

    fn bits(c: &Costs) -> [u64; 4] {
        [c.j1, c.j2, c.j, c.min_entropy].map(f64::to_bits)
    }

    /// Random instances: a cold start or a flown state, with or without task spans (empty
    /// and past-the-horizon ones included), once or looped, both readings.
    fn instance() -> impl Strategy<Value = Instance> {
        (1usize..7, 1usize..80)
            .prop_flat_map(|(n, k)| {
                (
                    Just((n, k)),
                    proptest::collection::vec(1.0f64..200.0, n),
                    (any::<bool>(), any::<bool>(), 0.0f64..1.2),
                    proptest::option::of(proptest::collection::vec(
                        proptest::option::of(0u32..50),
                        n,
                    )),
                    proptest::option::of(proptest::collection::vec(
                        (1usize..k + 3, 0usize..k + 3),
                        n,
                    )),
                )
            })
            .prop_map(
                |((n, k), periods, (looped, tail, weight), waiting, spans)| {
                    let cost = CostSettings {
                        weight,
                        reading: if tail {
                            Reading::WithTail
                        } else {
                            Reading::Paper
                        },
                        mode: if looped {
                            HorizonMode::Loop
                        } else {
                            HorizonMode::Once
                        },
                    };
                    let mut inst = nodes(n, k, periods, cost);
                    inst.state = waiting.map(|waiting_steps| State {
                        waiting_steps,
                        previous: vec![None],
                    });
                    inst.task_spans = spans.map(|s| {
                        s.into_iter()
                            .map(|(first, last)| Span { first, last })
                            .collect()
                    });
                    inst
                },
            )
    }

    /// Visits in non-decreasing step order, a node twice at one step now and then (two
    /// UAVs on it), few distinct nodes so that periods repeat.
    fn visits(n: usize, k: usize, seed: u64) -> Vec<(u32, u32)> {
        let mut x = seed | 1;
        let mut next = move || {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            x
        };
        let mut out = Vec::new();
        for k0 in 0..k as u32 {
            for _ in 0..next() % 4 {
                out.push(((next() % n as u64) as u32, k0));
            }
        }
        out
    }

    /// Feeds both evaluators `plans` one after the other through one warm [`Evaluator`]
    /// and asserts the same periods, costs and entropies, bit for bit.
    fn same_bits(inst: &Instance, e: &mut Evaluator, plans: &[Vec<(u32, u32)>]) {
        for plan in plans {
            e.reset_for(inst);
            let mut old = Sorted::new(inst);
            for &(v, k0) in plan {
                assert_eq!(e.visit(v, k0), old.visit(v, k0), "visit of {v} at {k0}");
            }
            let costs = e.finish(inst);
            assert_eq!(bits(&costs), bits(&old.finish(inst)));
            let h: Vec<u64> = e.entropies().iter().map(|h| h.to_bits()).collect();
            let want: Vec<u64> = old.entropy.iter().map(|h| h.to_bits()).collect();
            assert_eq!(h, want);
            // A second finish adds no second wrap period.
            assert_eq!(bits(&e.finish(inst)), bits(&costs));
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(256))]

        /// The per-node records and the stamped counts give the bits of the counting sort,
        /// plan after plan on one warm evaluator (stale stamps and buffers of the last plan
        /// must not leak into the next).
        #[test]
        fn records_match_the_counting_sort(inst in instance(), seeds in proptest::collection::vec(any::<u64>(), 1..4)) {
            let plans: Vec<_> = seeds.iter().map(|&s| visits(inst.task_count, inst.horizon, s)).collect();
            same_bits(&inst, &mut Evaluator::new(&inst), &plans);
        }
    }

    /// The stamps wrap around after 2^32 nodes counted: the table, which still holds the
    /// stamps of the plan before, is cleared then, and the entropies keep their bits. The
    /// plan after is the one before with its nodes relabelled, so that the first stamp
    /// after the wrap meets its own old values at another node.
    #[test]
    fn stamps_wrap_around() {
        let inst = nodes(3, 60, vec![10.0, 20.0, 30.0], CostSettings::default());
        let before = visits(3, 60, 7919);
        let after: Vec<_> = before.iter().map(|&(v, k0)| ((v + 1) % 3, k0)).collect();
        let mut e = Evaluator::new(&inst);
        for &(v, k0) in &before {
            e.visit(v, k0);
        }
        e.finish(&inst);
        assert_eq!(e.stamp, 3, "every node has two periods or more");
        e.stamp = u32::MAX - 1;
        same_bits(&inst, &mut e, &[after]);
        assert_eq!(e.stamp, 5, "the stamp wrapped around past 0");
    }

    /// A warm evaluator moved to an instance of fewer, then more nodes keeps no visit of
    /// the last plan.
    #[test]
    fn reset_to_another_size_forgets_everything() {
        let big = nodes(6, 40, vec![10.0; 6], CostSettings::default());
        let small = nodes(2, 40, vec![10.0; 2], CostSettings::default());
        let mut e = Evaluator::new(&big);
        same_bits(&big, &mut e, &[visits(6, 40, 3)]);
        same_bits(&small, &mut e, &[visits(2, 40, 5)]);
        same_bits(&big, &mut e, &[visits(6, 40, 11), Vec::new()]);
        assert_eq!(e.visits(5), 0);
        assert_eq!(e.last_visit(5), None);
    }
}
