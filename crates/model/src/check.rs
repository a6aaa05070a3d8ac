//! The constraint checker: every plan, from any planner or any file, must pass it.
//!
//! Constraints (1) and (7) hold by construction in this representation: x and f are
//! derived from the paths, never stored. (8) is the soft bound that J1 measures. The
//! checker reports (2)-(6) with step and UAV, and edge swaps beside them (`model.md`).

use std::fmt;

use serde::{Deserialize, Serialize};

use crate::{Instance, Plan};

/// A constraint of the model, by its number in the paper.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Constraint {
    /// (2) at most one UAV on a generalised node at a step.
    OneUavPerNode,
    /// (3) every task node visited at least once.
    Coverage,
    /// (4) one position per UAV per step (path length, node index).
    OnePosition,
    /// (5) start at S_m, a task node.
    Start,
    /// (6) no stay, adjacent moves, no turn on a virtual node.
    Motion,
}

impl Constraint {
    pub fn number(self) -> &'static str {
        match self {
            Constraint::OneUavPerNode => "2",
            Constraint::Coverage => "3",
            Constraint::OnePosition => "4",
            Constraint::Start => "5",
            Constraint::Motion => "6",
        }
    }

    pub fn from_number(s: &str) -> Option<Self> {
        Some(match s {
            "2" => Constraint::OneUavPerNode,
            "3" => Constraint::Coverage,
            "4" => Constraint::OnePosition,
            "5" => Constraint::Start,
            "6" => Constraint::Motion,
            _ => return None,
        })
    }
}

impl fmt::Display for Constraint {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.number())
    }
}

impl Serialize for Constraint {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(self.number())
    }
}

impl<'de> Deserialize<'de> for Constraint {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let s = String::deserialize(d)?;
        Constraint::from_number(&s)
            .ok_or_else(|| serde::de::Error::custom(format!("unknown constraint {s:?}")))
    }
}

/// One broken constraint. `step` is 1-based, `uav` 1-based as in the plan file.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Violation {
    pub constraint: Constraint,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub step: Option<usize>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub uav: Option<usize>,
    pub detail: String,
}

/// Two UAVs crossing one segment in opposite directions between `step` and `step + 1`.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Swap {
    pub step: usize,
    pub uavs: [usize; 2],
    pub nodes: [u32; 2],
}

/// What the checker found.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Report {
    pub violations: Vec<Violation>,
    pub swaps: Vec<Swap>,
}

impl Report {
    /// True when (1)-(7) hold (swaps are reported, not counted here).
    pub fn is_feasible(&self) -> bool {
        self.violations.is_empty()
    }

    pub fn count(&self, c: Constraint) -> usize {
        self.violations.iter().filter(|v| v.constraint == c).count()
    }
}

/// Checks a plan against constraints (2)-(6) of the instance, and counts swaps.
/// O(K·M) time; never panics, whatever the plan holds.
pub fn check(instance: &Instance, plan: &Plan) -> Report {
    let mut violations = Vec::new();
    let mut swaps = Vec::new();
    let k = instance.horizon;
    let n = instance.node_count();
    let m_count = plan.paths.len();
    let mut push = |c, step, uav, detail: String| {
        violations.push(Violation {
            constraint: c,
            step,
            uav,
            detail,
        })
    };
    if m_count != instance.uav_count() {
        push(
            Constraint::OnePosition,
            None,
            None,
            format!(
                "plan has {m_count} UAV paths; the instance has {} UAVs",
                instance.uav_count()
            ),
        );
    }
    for (m, p) in plan.paths.iter().enumerate() {
        // A UAV that joins or leaves flies its span only (`state.rs`).
        let (first, len) = instance.span(m);
        if p.len() != len {
            let what = if len == k {
                format!("the horizon is {k} steps")
            } else {
                format!("it flies steps {}..={}", first + 1, first + len)
            };
            push(
                Constraint::OnePosition,
                None,
                Some(m + 1),
                format!("path has {} positions; {what}", p.len()),
            );
        }
        // Steps 1..=K only, as the literal form: a longer path is reported once above,
        // and what it holds after step K is no position of the plan.
        for (k0, &v) in p.iter().enumerate().take(len) {
            if v as usize >= n {
                push(
                    Constraint::OnePosition,
                    Some(first + k0 + 1),
                    Some(m + 1),
                    format!("node {v} does not exist ({n} nodes)"),
                );
            }
        }
        // With a state, a UAV may stand on a virtual node at step 1: it came from
        // `previous` and must fly on, away from it.
        let previous = if first == 0 {
            instance.state.as_ref().and_then(|st| st.previous(m))
        } else {
            None
        };
        if let Some(q) = previous
            && let Some(&s) = instance.starts.get(m)
        {
            if q as usize >= n || s as usize >= n || !instance.adjacency.contains(q, s) {
                push(
                    Constraint::Start,
                    Some(1),
                    Some(m + 1),
                    format!("state: node {q} before step 1 is not adjacent to start {s}"),
                );
            } else if !instance.is_task(s) && p.get(1) == Some(&q) && len > 1 {
                push(
                    Constraint::Motion,
                    Some(2),
                    Some(m + 1),
                    format!("turns back on virtual node {s} towards node {q}"),
                );
            }
        }
        if let Some(&s) = instance.starts.get(m) {
            if !instance.is_task(s) && previous.is_none() {
                push(
                    Constraint::Start,
                    Some(first + 1),
                    Some(m + 1),
                    format!("start {s} is not a task node"),
                );
            }
            match p.first() {
                Some(&v) if v != s => push(
                    Constraint::Start,
                    Some(first + 1),
                    Some(m + 1),
                    format!("starts at node {v}, not at its start {s}"),
                ),
                _ => {}
            }
        }
        let valid = |v: u32| (v as usize) < n;
        for k0 in 1..p.len().min(len) {
            let (a, b) = (p[k0 - 1], p[k0]);
            if !valid(a) || !valid(b) {
                continue;
            }
            if a == b {
                push(
                    Constraint::Motion,
                    Some(first + k0 + 1),
                    Some(m + 1),
                    format!("stays at node {a}"),
                );
            } else if !instance.adjacency.contains(a, b) {
                push(
                    Constraint::Motion,
                    Some(first + k0 + 1),
                    Some(m + 1),
                    format!("jumps from node {a} to node {b}, which are not adjacent"),
                );
            } else if k0 >= 2 && !instance.is_task(a) && p[k0 - 2] == b {
                push(
                    Constraint::Motion,
                    Some(first + k0 + 1),
                    Some(m + 1),
                    format!("turns back on virtual node {a} towards node {b}"),
                );
            }
        }
    }

    // (2) and swaps, step by step over the horizon (a short path counts as far as it
    // goes), with stamp arrays and per-node lists instead of pairwise comparisons.
    let at =
        |m: usize, p: &Vec<u32>, k0: usize| instance.at(p, m, k0).filter(|&v| (v as usize) < n);
    let mut stamp = vec![u32::MAX; n];
    let mut who = vec![0usize; n];
    let mut dep_stamp = vec![u32::MAX; n];
    let mut dep_head = vec![usize::MAX; n];
    let mut dep_next = vec![usize::MAX; m_count];
    let mut covered = vec![false; instance.task_count];
    for k0 in 0..k {
        for (m, p) in plan.paths.iter().enumerate() {
            let Some(v) = at(m, p, k0) else { continue };
            // A visit outside the node's span is none (`Instance::task_span`).
            if instance.is_task(v) {
                let (lo, hi) = instance.task_span(v as usize);
                covered[v as usize] |= (lo..hi).contains(&k0);
            }
            if stamp[v as usize] == k0 as u32 {
                let other = who[v as usize];
                // A continued plan's step 1 is flown positions: no common base there.
                // In a loop, step 1 is also an arrival (from the last lap): no base.
                let shared_base = k0 == 0
                    && instance.state.is_none()
                    && !instance.is_loop()
                    && instance.starts.get(m) == Some(&v)
                    && instance.starts.get(other) == Some(&v);
                if !shared_base {
                    push(
                        Constraint::OneUavPerNode,
                        Some(k0 + 1),
                        Some(m + 1),
                        format!("UAVs {} and {} are both at node {v}", other + 1, m + 1),
                    );
                }
            } else {
                stamp[v as usize] = k0 as u32;
                who[v as usize] = m;
            }
        }
        if k0 + 1 >= k {
            continue;
        }
        // Every UAV leaving a node at this step, listed at that node (several may leave
        // one node at once, as from a shared base).
        let mv = |m: usize, p: &Vec<u32>| match (at(m, p, k0), at(m, p, k0 + 1)) {
            (Some(a), Some(b)) if a != b => Some((a, b)),
            _ => None,
        };
        for (m, p) in plan.paths.iter().enumerate() {
            let Some((a, _)) = mv(m, p) else { continue };
            if dep_stamp[a as usize] != k0 as u32 {
                dep_stamp[a as usize] = k0 as u32;
                dep_head[a as usize] = usize::MAX;
            }
            dep_next[m] = dep_head[a as usize];
            dep_head[a as usize] = m;
        }
        for (m, p) in plan.paths.iter().enumerate() {
            let Some((a, b)) = mv(m, p) else { continue };
            if a > b || dep_stamp[b as usize] != k0 as u32 {
                continue;
            }
            let mut o = dep_head[b as usize];
            while o != usize::MAX {
                if at(o, &plan.paths[o], k0 + 1) == Some(a) {
                    swaps.push(Swap {
                        step: k0 + 1,
                        uavs: [m + 1, o + 1],
                        nodes: [a, b],
                    });
                }
                o = dep_next[o];
            }
        }
    }
    if instance.is_loop() {
        check_wrap(instance, plan, &mut violations, &mut swaps);
    }
    for (i, c) in covered.iter().enumerate() {
        if !c && instance.needs_visit(i) {
            let label = instance.labels.get(i).map(String::as_str).unwrap_or("?");
            violations.push(Violation {
                constraint: Constraint::Coverage,
                step: None,
                uav: None,
                detail: format!("task node {i} ({label}) is never visited"),
            });
        }
    }
    Report { violations, swaps }
}

/// A loop plan's wrap (`HorizonMode::Loop`): the move from step K to step K + 1, which is
/// step 1 of the next lap, obeys (6) like any move, and no two UAVs swap on it. (2) at
/// step K + 1 is (2) at step 1, checked with the lap (no common base in a loop). Reported
/// at step K + 1.
fn check_wrap(
    instance: &Instance,
    plan: &Plan,
    violations: &mut Vec<Violation>,
    swaps: &mut Vec<Swap>,
) {
    let k = instance.horizon;
    let n = instance.node_count();
    let wrap = k + 1;
    if instance.state.is_some() || instance.spans.is_some() {
        violations.push(Violation {
            constraint: Constraint::OnePosition,
            step: None,
            uav: None,
            detail: "a loop plan flies every UAV over the whole lap from a cold start; this one \
                     has a state or UAVs that join or leave"
                .into(),
        });
        return;
    }
    // (last, first) of every UAV whose path is whole and valid.
    let ends: Vec<Option<(u32, u32)>> = plan
        .paths
        .iter()
        .map(|p| {
            (k > 0 && p.len() >= k && (p[0] as usize) < n && (p[k - 1] as usize) < n)
                .then(|| (p[k - 1], p[0]))
        })
        .collect();
    for (m, e) in ends.iter().enumerate() {
        let Some((a, b)) = *e else { continue };
        let p = &plan.paths[m];
        let detail = if a == b {
            format!("stays at node {a} across the wrap (a lap must end next to its start)")
        } else if !instance.adjacency.contains(a, b) {
            format!(
                "jumps across the wrap from node {a} at step {k} to node {b}, its step 1, which \
                 are not adjacent (a loop ends where it began)"
            )
        } else if k >= 2 && !instance.is_task(a) && p[k - 2] == b {
            format!("turns back on virtual node {a} towards node {b} across the wrap")
        } else {
            continue;
        };
        violations.push(Violation {
            constraint: Constraint::Motion,
            step: Some(wrap),
            uav: Some(m + 1),
            detail,
        });
    }
    for (m, e) in ends.iter().enumerate() {
        let Some((a, b)) = *e else { continue };
        for (o, f) in ends.iter().enumerate().skip(m + 1) {
            if a != b && *f == Some((b, a)) {
                swaps.push(Swap {
                    step: k,
                    uavs: [m + 1, o + 1],
                    nodes: [a, b],
                });
            }
        }
    }
}
