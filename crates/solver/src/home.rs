//! Loop plans (`HorizonMode::Loop`, `docs/operations.md`): every UAV must be back at its
//! start exactly at step K + 1, step 1 of the next lap. The [`crate::rules::Builder`] asks
//! [`Home`] in its last steps whether a move keeps that possible; everything else (the
//! feasibility rule, the repair) is the builder's as for any plan. Kept apart from the
//! builder's hot path: it is consulted only in the last `binding` steps of a loop.

use omaco_model::Problem;
use omaco_model::looping::Homeward;

/// Per UAV, from which task nodes its start is reachable in exactly r steps.
#[derive(Debug, Clone)]
pub(crate) struct Home {
    /// Per UAV: its table in `ways` (UAVs of one start share one).
    of: Vec<usize>,
    ways: Vec<Homeward>,
    /// Decisions with at most this many steps left are checked; before, every move keeps
    /// home reachable (the residue rule of `omaco_model::looping`, K a multiple of g).
    binding: u32,
    horizon: u32,
}

impl Home {
    /// The home tables of a loop problem; `None` for the paper's once.
    pub(crate) fn new(problem: &Problem) -> Option<Box<Self>> {
        let inst = &problem.instance;
        if !inst.is_loop() {
            return None;
        }
        let g = &problem.graph;
        let arcs = omaco_model::looping::task_arcs(g);
        let max_segments = g.edges().iter().map(|e| e.segments).max().unwrap_or(1);
        let mut starts: Vec<u32> = Vec::new();
        let mut of = Vec::with_capacity(inst.uav_count());
        let mut ways = Vec::new();
        for &s in &inst.starts {
            let t = match starts.iter().position(|&t| t == s) {
                Some(t) => t,
                None => {
                    starts.push(s);
                    ways.push(Homeward::new(&arcs, s as usize, inst.horizon));
                    ways.len() - 1
                }
            };
            of.push(t);
        }
        let bound = ways.iter().map(Homeward::bound).max().unwrap_or(0);
        Some(Box::new(Home {
            of,
            ways,
            binding: (bound as u32).saturating_add(max_segments),
            horizon: inst.horizon as u32,
        }))
    }

    /// Whether a decision at 0-based step `k0` may lose the way home.
    #[inline]
    pub(crate) fn binds(&self, k0: u32) -> bool {
        self.horizon.saturating_sub(k0) <= self.binding
    }

    /// Whether UAV `m`, leaving at 0-based step `k0` on an edge of `segments` to task node
    /// `to`, can still be home at step K + 1 (0-based K).
    #[inline]
    pub(crate) fn allows(&self, m: usize, k0: u32, to: u32, segments: u32) -> bool {
        let left = self.horizon.saturating_sub(k0);
        segments <= left && self.ways[self.of[m]].reachable(to as usize, (left - segments) as usize)
    }
}
