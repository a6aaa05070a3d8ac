//! Plans that do not start cold (`docs/operations.md`).
//!
//! A cold start is the paper's: every UAV at its start S_m at k = 1, f_{1,i} = 0 for every
//! task node. A [`State`] replaces it by the state a fleet is actually in at step 1: how long
//! each task node has waited, and, for a UAV standing on a virtual node at step 1, where it
//! came from (it must finish that edge: no turn on a virtual node). Step 1 of such a plan is
//! the state itself, as step 1 of a cold start is the start: no period ends at step 1.
//!
//! A [`Span`] lets a UAV join after step 1 or leave before step K (a replanned fleet).

use serde::{Deserialize, Serialize};

use crate::{Instance, Plan};

/// The state at step 1 of a plan that continues a flown one.
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct State {
    /// Per task node: f_{1,i} / c, the steps since its last visit as of step 1. `None`: no
    /// visit known, measured from step 1 as at a cold start (the same as 0). A node occupied
    /// at step 1 waits 0 whatever this says.
    pub waiting_steps: Vec<Option<u32>>,
    /// Per UAV: its position at the step before step 1. Required for a UAV standing on a
    /// virtual node at step 1 (it fixes the direction); `None` for one on a task node that
    /// may fly any edge.
    pub previous: Vec<Option<u32>>,
}

impl State {
    /// f_{1,i} / c of task node `i` before step 1's visits (0 where unknown).
    #[inline]
    pub fn waiting(&self, i: usize) -> u32 {
        self.waiting_steps.get(i).copied().flatten().unwrap_or(0)
    }

    /// The position of UAV `m` before step 1, if recorded.
    pub fn previous(&self, m: usize) -> Option<u32> {
        self.previous.get(m).copied().flatten()
    }
}

/// The steps a UAV is part of the fleet, 1-based and inclusive: its path has
/// `last - first + 1` positions, `path[0]` at step `first`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Span {
    pub first: usize,
    pub last: usize,
}

impl Instance {
    /// 0-based first step of UAV `m` and its number of steps.
    #[inline]
    pub fn span(&self, m: usize) -> (usize, usize) {
        match self.spans.as_ref().and_then(|s| s.get(m)) {
            Some(s) => (
                s.first.saturating_sub(1),
                (s.last + 1).saturating_sub(s.first),
            ),
            None => (0, self.horizon),
        }
    }

    /// The node of UAV `m` at 0-based step `k0`, if it is part of the fleet then and its
    /// path goes that far.
    #[inline]
    pub fn at(&self, path: &[u32], m: usize, k0: usize) -> Option<u32> {
        let (first, len) = self.span(m);
        if k0 < first || k0 - first >= len {
            return None;
        }
        path.get(k0 - first).copied()
    }

    /// f_{1,i} / c from the state (0 at a cold start). A node whose span begins after
    /// step 1 starts as at a cold start, at its first step (`docs/operations.md`).
    #[inline]
    pub fn initial_waiting(&self, i: usize) -> u32 {
        if self.task_span(i).0 > 0 {
            return 0;
        }
        self.state.as_ref().map_or(0, |s| s.waiting(i))
    }

    /// 0-based steps `first..end` over which task node `i` counts (periods, J1, entropy,
    /// (3)): `0..K` unless the node was added or removed by a replan.
    #[inline]
    pub fn task_span(&self, i: usize) -> (usize, usize) {
        match self.task_spans.as_ref().and_then(|s| s.get(i)) {
            Some(s) => (s.first.saturating_sub(1), s.last.min(self.horizon)),
            None => (0, self.horizon),
        }
    }

    /// Whether (3) asks a visit of task node `i`: a node still a task at step K. A node
    /// removed before the end no longer needs visiting (its periods until then count).
    #[inline]
    pub fn needs_visit(&self, i: usize) -> bool {
        self.task_span(i).1 >= self.horizon
    }
}

/// The state of `plan` on `instance` at 1-based step `step` (1..=K): each task node's
/// steps since its last visit (at step `step` itself, nodes visited then wait 0), and for
/// every UAV flying at `step`, its position there and the one before. `None` for a step
/// out of range. UAVs not flying at `step` have no position (`positions[m]` is `None`).
pub fn state_at(instance: &Instance, plan: &Plan, step: usize) -> Option<Flown> {
    if step == 0 || step > instance.horizon {
        return None;
    }
    let k_end = step - 1;
    let n = instance.task_count;
    // Last visit before or at k_end, as a signed step (negative: from the initial state).
    // A node added after step 1 is measured from its first step, as at a cold start, and
    // only visits within a node's span count.
    let mut last: Vec<i64> = (0..n)
        .map(|i| match instance.task_span(i).0 {
            0 => -(instance.initial_waiting(i) as i64),
            lo => lo as i64,
        })
        .collect();
    for k0 in 0..=k_end {
        for (m, p) in plan.paths.iter().enumerate() {
            if let Some(v) = instance.at(p, m, k0)
                && (v as usize) < n
                && (instance.task_span(v as usize).0..instance.task_span(v as usize).1)
                    .contains(&k0)
            {
                last[v as usize] = k0 as i64;
            }
        }
    }
    let waiting_steps = last
        .iter()
        .map(|&l| Some((k_end as i64 - l).max(0) as u32))
        .collect();
    let mut positions = Vec::with_capacity(plan.paths.len());
    let mut previous = Vec::with_capacity(plan.paths.len());
    for (m, p) in plan.paths.iter().enumerate() {
        positions.push(instance.at(p, m, k_end));
        let before = if k_end == 0 {
            instance.state.as_ref().and_then(|s| s.previous(m))
        } else {
            instance.at(p, m, k_end - 1)
        };
        previous.push(before);
    }
    Some(Flown {
        step,
        positions,
        state: State {
            waiting_steps,
            previous,
        },
    })
}

/// Where a fleet is at one step of a plan ([`state_at`]).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Flown {
    /// 1-based step.
    pub step: usize,
    /// Per UAV of the plan: its node at `step`, `None` when not flying then.
    pub positions: Vec<Option<u32>>,
    /// Waiting per task node and previous positions per UAV (of the plan's UAVs).
    pub state: State,
}
