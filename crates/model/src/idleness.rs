//! Idleness as patrol simulators report it (patrolling_sim's "idleness" figures), on the
//! model's own periods (`docs/metrics.md`).
//!
//! - A node is *visited* at step k when some UAV is at it (x_{k,i} of (1)); two UAVs at one
//!   node at one step are one visit. `visits` counts every such step, k = 1 included, as the
//!   plan file's `per_node[*].visits` does.
//! - The *intervals* of a task node are exactly the periods p~_i of (9), in seconds: the
//!   time between consecutive visits, the first one measured from k = 1 (so a node not
//!   visited at k = 1 has a first interval from the start of the horizon to its first
//!   visit). A visit at k = 1 closes no interval.
//! - The *tail* is the open interval after the last visit, f_{K,i} = (K - last visit step)
//!   steps (from k = 1 when the node is never visited), in seconds. `intervals` leaves it
//!   out; the `with_tail` figures add it when it is longer than 0 (a node visited at k = K
//!   has no tail).
//! - Per node: mean, max and population standard deviation of the intervals (0 when there
//!   are none). Over the graph: the mean, worst (max), median and population standard
//!   deviation of the per-node means, over the nodes that have at least one interval.
//! - `cycles`: the number of complete patrol cycles, the fewest visits of any task node
//!   (visits as above, k = 1 included).
//!
//! One pass over the plan: O(K·M + visits).

use serde::{Deserialize, Serialize};

use crate::{Instance, Plan};

/// Count, mean, max and population standard deviation of a set of intervals, seconds.
/// All 0 for an empty set.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct IntervalStats {
    pub count: usize,
    pub mean: f64,
    pub max: f64,
    /// Population standard deviation (divides by `count`).
    pub std: f64,
}

impl IntervalStats {
    pub fn of(values: &[f64]) -> Self {
        if values.is_empty() {
            return IntervalStats::default();
        }
        let n = values.len() as f64;
        let mean = values.iter().sum::<f64>() / n;
        let var = values.iter().map(|x| (x - mean) * (x - mean)).sum::<f64>() / n;
        IntervalStats {
            count: values.len(),
            mean,
            max: values.iter().copied().fold(0.0, f64::max),
            std: var.max(0.0).sqrt(),
        }
    }
}

/// Idleness of one task node.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct NodeIdleness {
    pub index: usize,
    pub label: String,
    /// Steps at which the node is occupied, k = 1 included.
    pub visits: u32,
    /// Intervals between consecutive visits in seconds, the first from k = 1; the open tail
    /// is not included. Equal to p~_i of (9) (`per_node[*].periods` of the plan file).
    pub intervals: Vec<f64>,
    /// Open interval after the last visit (f_{K,i}), seconds; 0 when visited at k = K.
    pub tail: f64,
    /// Mean of `intervals`, 0 when there are none.
    pub mean: f64,
    /// Max of `intervals`, 0 when there are none.
    pub max: f64,
    /// Population standard deviation of `intervals`, 0 when there are none.
    pub std: f64,
    /// The same figures over `intervals` plus `tail` (when `tail` > 0).
    pub with_tail: IntervalStats,
}

/// Over the graph: statistics of the per-node mean intervals.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct GraphIdleness {
    /// Task nodes that have at least one interval (the others are left out).
    pub nodes: usize,
    /// Mean of the per-node means, seconds.
    pub mean: f64,
    /// Largest per-node mean, seconds.
    pub worst: f64,
    /// Median of the per-node means (mean of the two middle ones for an even count).
    pub median: f64,
    /// Population standard deviation of the per-node means.
    pub std: f64,
}

impl GraphIdleness {
    pub fn of(means: &[f64]) -> Self {
        if means.is_empty() {
            return GraphIdleness::default();
        }
        let s = IntervalStats::of(means);
        let mut sorted = means.to_vec();
        sorted.sort_by(f64::total_cmp);
        let n = sorted.len();
        let median = if n % 2 == 1 {
            sorted[n / 2]
        } else {
            0.5 * (sorted[n / 2 - 1] + sorted[n / 2])
        };
        GraphIdleness {
            nodes: n,
            mean: s.mean,
            worst: s.max,
            median,
            std: s.std,
        }
    }
}

/// Idleness of a plan (`docs/metrics.md`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Idleness {
    /// c, seconds per step.
    pub step_seconds: f64,
    /// K.
    pub horizon: usize,
    /// Complete patrol cycles: the fewest visits of any task node (k = 1 included).
    pub cycles: u32,
    /// Over the per-node means of the intervals without tail.
    pub graph: GraphIdleness,
    /// Over the per-node means of the intervals with tail.
    pub graph_with_tail: GraphIdleness,
    /// Longest single interval of any node, tail not included, seconds.
    pub max_interval: f64,
    /// Longest single interval of any node, tail included, seconds.
    pub max_interval_with_tail: f64,
    /// Task nodes in index order.
    pub per_node: Vec<NodeIdleness>,
}

/// The idleness of `plan` on `instance`, over steps 1..K with K = `instance.horizon`, as
/// the evaluator reads a plan: a shorter path counts as far as it goes, positions past K
/// are not part of the plan; nodes out of range and virtual nodes are skipped.
/// O(K·M + visits).
pub fn idleness(instance: &Instance, plan: &Plan) -> Idleness {
    let n = instance.task_count;
    let c = instance.step_seconds;
    let horizon = instance.horizon;
    let mut last: Vec<Option<usize>> = vec![None; n];
    let mut visits = vec![0u32; n];
    let mut intervals: Vec<Vec<f64>> = vec![Vec::new(); n];
    for k0 in 0..horizon {
        for p in &plan.paths {
            let Some(&v) = p.get(k0) else { continue };
            let i = v as usize;
            if i >= n || last[i] == Some(k0) {
                continue;
            }
            visits[i] += 1;
            if k0 > 0 {
                let steps = k0 - last[i].unwrap_or(0);
                intervals[i].push(steps as f64 * c);
            }
            last[i] = Some(k0);
        }
    }
    let mut per_node = Vec::with_capacity(n);
    for (i, intervals) in intervals.into_iter().enumerate() {
        let tail_steps = horizon
            .saturating_sub(1)
            .saturating_sub(last[i].unwrap_or(0));
        let tail = tail_steps as f64 * c;
        let closed = IntervalStats::of(&intervals);
        let with_tail = if tail_steps > 0 {
            let mut all = intervals.clone();
            all.push(tail);
            IntervalStats::of(&all)
        } else {
            closed
        };
        per_node.push(NodeIdleness {
            index: i,
            label: instance.labels.get(i).cloned().unwrap_or_default(),
            visits: visits[i],
            intervals,
            tail,
            mean: closed.mean,
            max: closed.max,
            std: closed.std,
            with_tail,
        });
    }
    let means: Vec<f64> = per_node
        .iter()
        .filter(|s| !s.intervals.is_empty())
        .map(|s| s.mean)
        .collect();
    let means_tail: Vec<f64> = per_node
        .iter()
        .filter(|s| s.with_tail.count > 0)
        .map(|s| s.with_tail.mean)
        .collect();
    Idleness {
        step_seconds: c,
        horizon,
        cycles: visits.iter().copied().min().unwrap_or(0),
        graph: GraphIdleness::of(&means),
        graph_with_tail: GraphIdleness::of(&means_tail),
        max_interval: per_node.iter().map(|s| s.max).fold(0.0, f64::max),
        max_interval_with_tail: per_node.iter().map(|s| s.with_tail.max).fold(0.0, f64::max),
        per_node,
    }
}

#[cfg(test)]
pub(crate) mod test_util {
    use crate::{CostSettings, Instance};
    use omaco_graph::Adjacency;

    /// Line 0 - v3 - 1 - v4 - 2 (task nodes 0, 1, 2 at 80 m spacing, virtual nodes 3, 4
    /// half-way), c = 5 s.
    pub(crate) fn line(horizon: usize, periods: Vec<f64>, starts: Vec<u32>) -> Instance {
        Instance {
            name: "line".into(),
            task_count: 3,
            labels: vec!["a".into(), "b".into(), "c".into()],
            periods,
            positions: vec![
                [0.0, 0.0],
                [80.0, 0.0],
                [160.0, 0.0],
                [40.0, 0.0],
                [120.0, 0.0],
            ],
            adjacency: Adjacency::from_edges(5, &[(0, 3), (3, 1), (1, 4), (4, 2)]),
            step_seconds: 5.0,
            horizon,
            starts,
            cost: CostSettings::default(),
            state: None,
            spans: None,
            task_spans: None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::evaluate;

    /// [`test_util::line`] with T = 40, 20, 40 s.
    fn line(horizon: usize, starts: Vec<u32>) -> Instance {
        test_util::line(horizon, vec![40.0, 20.0, 40.0], starts)
    }

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() < 1e-9
    }

    #[test]
    fn hand_computed_plan() {
        // Steps k:  1  2  3  4  5  6  7  8  9 10
        // UAV 1:    0  3  1  4  2  4  1  3  0  3
        let inst = line(10, vec![0]);
        let plan = Plan::new(vec![vec![0, 3, 1, 4, 2, 4, 1, 3, 0, 3]]);
        let idl = idleness(&inst, &plan);
        // Node 0: visits k = 1, 9; interval 8 steps = 40 s; tail k 9 -> 10: 1 step = 5 s.
        let a = &idl.per_node[0];
        assert_eq!(a.visits, 2);
        assert_eq!(a.intervals, vec![40.0]);
        assert!(close(a.tail, 5.0));
        assert!(close(a.mean, 40.0) && close(a.max, 40.0) && close(a.std, 0.0));
        assert_eq!(a.with_tail.count, 2);
        assert!(close(a.with_tail.mean, 22.5) && close(a.with_tail.std, 17.5));
        assert!(close(a.with_tail.max, 40.0));
        // Node 1: visits k = 3, 7; intervals 2 steps (from k = 1) and 4 steps; tail 3 steps.
        let b = &idl.per_node[1];
        assert_eq!(b.visits, 2);
        assert_eq!(b.intervals, vec![10.0, 20.0]);
        assert!(close(b.mean, 15.0) && close(b.max, 20.0) && close(b.std, 5.0));
        assert!(close(b.tail, 15.0));
        assert!(close(b.with_tail.mean, 15.0));
        // Node 2: visit k = 5; interval 4 steps; tail 5 steps.
        let c = &idl.per_node[2];
        assert_eq!(c.visits, 1);
        assert_eq!(c.intervals, vec![20.0]);
        assert!(close(c.tail, 25.0));
        // Graph: per-node means 40, 15, 20.
        assert_eq!(idl.graph.nodes, 3);
        assert!(close(idl.graph.mean, 25.0));
        assert!(close(idl.graph.worst, 40.0));
        assert!(close(idl.graph.median, 20.0));
        let var: f64 = (225.0 + 100.0 + 25.0) / 3.0;
        assert!(close(idl.graph.std, var.sqrt()));
        assert!(close(idl.max_interval, 40.0));
        assert!(close(idl.max_interval_with_tail, 40.0));
        assert_eq!(idl.cycles, 1);
        assert_eq!(idl.per_node[0].label, "a");
    }

    #[test]
    fn intervals_are_the_models_periods() {
        let inst = line(40, vec![0, 2]);
        let a: Vec<u32> = [0, 3, 1, 4, 2, 4, 1, 3]
            .iter()
            .cycle()
            .take(40)
            .copied()
            .collect();
        let b: Vec<u32> = [2, 4, 1, 3, 0, 3, 1, 4]
            .iter()
            .cycle()
            .take(40)
            .copied()
            .collect();
        let plan = Plan::new(vec![a, b]);
        let idl = idleness(&inst, &plan);
        let eval = evaluate(&inst, &plan);
        for (s, e) in idl.per_node.iter().zip(&eval.per_node) {
            assert_eq!(s.intervals, e.periods);
            assert_eq!(s.visits, e.visits);
            assert!(close(s.tail, e.tail));
            assert!(close(s.max, e.max_period));
            assert!(close(s.mean, e.mean_period));
        }
        // Both UAVs meet node 1 at the same step: one visit, counted once.
        let mut expect = vec![20.0; 10];
        expect[0] = 10.0;
        assert_eq!(idl.per_node[1].intervals, expect);
        assert_eq!(idl.per_node[1].visits, 10);
        assert_eq!(idl.cycles, 10);
    }

    #[test]
    fn odd_plans_do_not_panic() {
        let inst = line(1, vec![0]);
        let empty = idleness(&inst, &Plan::default());
        assert_eq!(empty.cycles, 0);
        assert_eq!(empty.graph, GraphIdleness::default());
        let one = idleness(&inst, &Plan::new(vec![vec![0]]));
        assert_eq!(one.per_node[0].visits, 1);
        assert!(one.per_node[0].intervals.is_empty());
        assert_eq!(one.per_node[0].with_tail.count, 0);
        let inst = line(4, vec![0]);
        let out = idleness(&inst, &Plan::new(vec![vec![0, 99, u32::MAX, 1]]));
        assert_eq!(out.per_node[1].intervals, vec![15.0]);
        assert_eq!(out.per_node[2].with_tail.count, 1);
        assert!(close(out.per_node[2].tail, 15.0));
        // Ragged paths: counted as far as they go, nothing past K.
        let ragged = Plan::new(vec![vec![0, 3, 1], vec![2, 4, 1, 4, 2, 4, 1]]);
        let out = idleness(&inst, &ragged);
        assert_eq!(out.per_node[1].intervals, vec![10.0]);
        // Node 2 again at k = 5 only, past K = 4.
        assert_eq!(out.per_node[2].visits, 1);
        assert!(out.per_node[2].intervals.is_empty());
        assert!(close(out.per_node[2].tail, 15.0));
        for (s, e) in out.per_node.iter().zip(&evaluate(&inst, &ragged).per_node) {
            assert_eq!((&s.intervals, s.visits), (&e.periods, e.visits));
        }
        let out = idleness(&inst, &Plan::new(vec![vec![0, 99, u32::MAX, 1]]));
        // Round trip through JSON.
        let v = serde_json::to_value(&out).unwrap();
        let back: Idleness = serde_json::from_value(v).unwrap();
        assert_eq!(back, out);
    }
}
