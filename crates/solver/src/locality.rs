//! Large sites planned in an order of their own. A construction reads, at every
//! decision, the per-node records of the deciding node's neighbours and the per-arc
//! records of the node itself; in the site's own numbering (often the order a map was
//! drawn or generated in) those lie anywhere in memory, a cache miss each on a large
//! site. [`Renumbered`] gives the planner a copy of the problem whose task nodes are
//! numbered along a space-filling curve ([`omaco_graph::Discretised::locality_order`]),
//! so neighbours share cache lines, and maps the plan back.
//!
//! The plan is the same, bit for bit: the copy keeps every edge (its number, its ends,
//! its virtual nodes) and every node's arcs in their order, and nothing a colony computes
//! depends on the numbers of task nodes but through them (per-node sums and maxima are
//! per node; J1 is a maximum and J2 a minimum over nodes, exact in any order). Only
//! instances without per-node or per-UAV state take the copy (no flown state, no spans):
//! they carry tables of their own that would have to follow.

use omaco_model::{Instance, Plan, Problem};

/// Sites with at least this many task nodes are planned in locality order
/// (`examples/locality`: one thread, Z 4, N_c 3, the fastest of 30 or 90 runs, on the
/// 2-core bench machine, whose noise is a few per cent): at 1,000 nodes -7 % to +1 % over
/// two measurements, at 3,000 -0.2 % to +1.4 %, at 10,000 -8 % to -9 %. The copy costs
/// 0.5, 2.6 and 6 ms, against runs of a second and more at these sizes; on smaller sites
/// the per-node tables fit the caches whatever the numbering, and a short run would pay
/// the copy for nothing.
pub const LOCALITY_FROM: usize = 1000;

/// A problem renumbered for locality, and the way back.
#[derive(Debug, Clone)]
pub struct Renumbered {
    pub problem: Problem,
    /// The problem's number of each task node of the copy.
    old_of: Vec<u32>,
}

impl Renumbered {
    /// `problem` with task node i numbered `new_of[i]`; `None` when `new_of` is no
    /// permutation of the task nodes, or the instance has a flown state or spans.
    pub fn new(problem: &Problem, new_of: &[u32]) -> Option<Self> {
        let inst = &problem.instance;
        if inst.state.is_some() || inst.spans.is_some() || inst.task_spans.is_some() {
            return None;
        }
        let graph = problem.graph.renumbered(new_of)?;
        let n = inst.task_count;
        let mut old_of = vec![0u32; n];
        for (old, &new) in new_of.iter().enumerate() {
            old_of[new as usize] = old as u32;
        }
        let by_new = |table: &[f64]| old_of.iter().map(|&o| table[o as usize]).collect();
        let map = |v: u32| {
            if (v as usize) < n {
                new_of[v as usize]
            } else {
                v
            }
        };
        let instance = Instance {
            name: inst.name.clone(),
            task_count: n,
            labels: old_of
                .iter()
                // (Labels only name nodes in messages, which come from the problem.)
                .map(|&o| inst.labels.get(o as usize).cloned().unwrap_or_default())
                .collect(),
            periods: by_new(&inst.periods),
            positions: graph.positions().to_vec(),
            adjacency: graph.adjacency().clone(),
            step_seconds: inst.step_seconds,
            horizon: inst.horizon,
            starts: inst.starts.iter().map(|&s| map(s)).collect(),
            cost: inst.cost,
            state: None,
            spans: None,
            task_spans: None,
        };
        Some(Renumbered {
            problem: Problem {
                scenario: problem.scenario.clone(),
                graph,
                instance,
            },
            old_of,
        })
    }

    /// `plan` (over the copy) in the problem's own numbering.
    pub fn restore(&self, mut plan: Plan) -> Plan {
        let n = self.old_of.len();
        for path in &mut plan.paths {
            for v in path.iter_mut() {
                if (*v as usize) < n {
                    *v = self.old_of[*v as usize];
                }
            }
        }
        plan
    }
}
