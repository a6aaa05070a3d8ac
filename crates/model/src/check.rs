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

    /// Its place in a report's counts.
    fn slot(self) -> usize {
        self as usize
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

/// How many violations of each constraint, and how many swaps, a report lists in full;
/// the rest are counted only. A plan where every UAV collides at every step would
/// otherwise hold K·M messages (gigabytes), none of which a reader can use past the first.
pub const LISTED: usize = 1000;

/// What the checker found: every violation and swap counted, the first `LISTED` of each
/// kind listed in the order found.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Report {
    /// The first `LISTED` violations of each constraint, in the checker's order.
    pub violations: Vec<Violation>,
    /// The first `LISTED` swaps, in step order.
    pub swaps: Vec<Swap>,
    /// Violations found, per constraint (`Constraint::slot`), listed or not.
    counts: [usize; 5],
    swap_count: usize,
}

impl Report {
    /// True when (1)-(7) hold (swaps are reported, not counted here).
    pub fn is_feasible(&self) -> bool {
        self.total() == 0
    }

    /// Violations of `c` found, listed or not.
    pub fn count(&self, c: Constraint) -> usize {
        self.counts[c.slot()]
    }

    /// Violations found, listed or not.
    pub fn total(&self) -> usize {
        self.counts.iter().sum()
    }

    /// Swaps found, listed or not.
    pub fn swap_count(&self) -> usize {
        self.swap_count
    }

    /// True when some violation or swap was counted but not listed.
    pub fn is_truncated(&self) -> bool {
        self.total() > self.violations.len() || self.swap_count > self.swaps.len()
    }

    /// Counts a violation; lists it if fewer than `LISTED` of its constraint are. The
    /// detail is formatted only then.
    fn add(
        &mut self,
        constraint: Constraint,
        step: Option<usize>,
        uav: Option<usize>,
        detail: impl FnOnce() -> String,
    ) {
        let n = &mut self.counts[constraint.slot()];
        *n += 1;
        if *n <= LISTED {
            self.violations.push(Violation {
                constraint,
                step,
                uav,
                detail: detail(),
            });
        }
    }

    /// Counts the swaps of UAV `m` (0-based) with each of `others` over `nodes`; lists
    /// them while fewer than `LISTED` are.
    fn add_swaps(
        &mut self,
        step: usize,
        m: usize,
        nodes: [u32; 2],
        others: impl ExactSizeIterator<Item = usize>,
    ) {
        self.swap_count += others.len();
        let room = LISTED.saturating_sub(self.swaps.len());
        self.swaps.extend(others.take(room).map(|o| Swap {
            step,
            uavs: [m + 1, o + 1],
            nodes,
        }));
    }
}

/// Checks a plan against constraints (2)-(6) of the instance, and counts swaps.
/// O(K·M) time; never panics, whatever the plan holds.
pub fn check(instance: &Instance, plan: &Plan) -> Report {
    let mut r = Report::default();
    let k = instance.horizon;
    let n = instance.node_count();
    let m_count = plan.paths.len();
    if m_count != instance.uav_count() {
        r.add(Constraint::OnePosition, None, None, || {
            format!(
                "plan has {m_count} UAV paths; the instance has {} UAVs",
                instance.uav_count()
            )
        });
    }
    for (m, p) in plan.paths.iter().enumerate() {
        // A UAV that joins or leaves flies its span only (`state.rs`).
        let (first, len) = instance.span(m);
        if p.len() != len {
            r.add(Constraint::OnePosition, None, Some(m + 1), || {
                let what = if len == k {
                    format!("the horizon is {k} steps")
                } else {
                    format!("it flies steps {}..={}", first + 1, first + len)
                };
                format!("path has {} positions; {what}", p.len())
            });
        }
        // Steps 1..=K only, as the literal form: a longer path is reported once above,
        // and what it holds after step K is no position of the plan.
        for (k0, &v) in p.iter().enumerate().take(len) {
            if v as usize >= n {
                r.add(
                    Constraint::OnePosition,
                    Some(first + k0 + 1),
                    Some(m + 1),
                    || format!("node {v} does not exist ({n} nodes)"),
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
                r.add(Constraint::Start, Some(1), Some(m + 1), || {
                    format!("state: node {q} before step 1 is not adjacent to start {s}")
                });
            } else if !instance.is_task(s) && p.get(1) == Some(&q) && len > 1 {
                r.add(Constraint::Motion, Some(2), Some(m + 1), || {
                    format!("turns back on virtual node {s} towards node {q}")
                });
            }
        }
        if let Some(&s) = instance.starts.get(m) {
            if !instance.is_task(s) && previous.is_none() {
                r.add(Constraint::Start, Some(first + 1), Some(m + 1), || {
                    format!("start {s} is not a task node")
                });
            }
            match p.first() {
                Some(&v) if v != s => {
                    r.add(Constraint::Start, Some(first + 1), Some(m + 1), || {
                        format!("starts at node {v}, not at its start {s}")
                    })
                }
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
                r.add(
                    Constraint::Motion,
                    Some(first + k0 + 1),
                    Some(m + 1),
                    || format!("stays at node {a}"),
                );
            } else if !instance.adjacency.contains(a, b) {
                r.add(
                    Constraint::Motion,
                    Some(first + k0 + 1),
                    Some(m + 1),
                    || format!("jumps from node {a} to node {b}, which are not adjacent"),
                );
            } else if k0 >= 2 && !instance.is_task(a) && p[k0 - 2] == b {
                r.add(
                    Constraint::Motion,
                    Some(first + k0 + 1),
                    Some(m + 1),
                    || format!("turns back on virtual node {a} towards node {b}"),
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
    let mut moves: Vec<((u32, u32), usize)> = Vec::with_capacity(m_count);
    let mut covered = vec![false; instance.task_count];
    for k0 in 0..k {
        // Two UAVs on one node at this step (a collision, or the common base).
        let mut shared = false;
        for (m, p) in plan.paths.iter().enumerate() {
            let Some(v) = at(m, p, k0) else { continue };
            // A visit outside the node's span is none (`Instance::task_span`).
            if instance.is_task(v) {
                let (lo, hi) = instance.task_span(v as usize);
                covered[v as usize] |= (lo..hi).contains(&k0);
            }
            if stamp[v as usize] == k0 as u32 {
                shared = true;
                let other = who[v as usize];
                // A continued plan's step 1 is flown positions: no common base there.
                // In a loop, step 1 is also an arrival (from the last lap): no base.
                let shared_base = k0 == 0
                    && instance.state.is_none()
                    && !instance.is_loop()
                    && instance.starts.get(m) == Some(&v)
                    && instance.starts.get(other) == Some(&v);
                if !shared_base {
                    r.add(Constraint::OneUavPerNode, Some(k0 + 1), Some(m + 1), || {
                        format!("UAVs {} and {} are both at node {v}", other + 1, m + 1)
                    });
                }
            } else {
                stamp[v as usize] = k0 as u32;
                who[v as usize] = m;
            }
        }
        if k0 + 1 >= k {
            continue;
        }
        // Every UAV moving at this step, by its move, so that the opposite movers of each
        // are found by binary search: O(M log M) a step even when a hostile plan sends
        // many UAVs both ways over one segment.
        let mv = |m: usize, p: &Vec<u32>| match (at(m, p, k0), at(m, p, k0 + 1)) {
            (Some(a), Some(b)) if a != b => Some((a, b)),
            _ => None,
        };
        if !shared {
            // One UAV a node at this step: the only one that can fly b -> a against a move
            // a -> b is the one at b, `who[b]`. No sort; the same swaps in the same order.
            for (m, p) in plan.paths.iter().enumerate() {
                let Some((a, b)) = mv(m, p) else { continue };
                let o = who[b as usize];
                if a < b && stamp[b as usize] == k0 as u32 && mv(o, &plan.paths[o]) == Some((b, a))
                {
                    r.add_swaps(k0 + 1, m, [a, b], std::iter::once(o));
                }
            }
            continue;
        }
        moves.clear();
        moves.extend(
            plan.paths
                .iter()
                .enumerate()
                .filter_map(|(m, p)| Some((mv(m, p)?, m))),
        );
        moves.sort_unstable();
        for (m, p) in plan.paths.iter().enumerate() {
            let Some((a, b)) = mv(m, p) else { continue };
            if a > b {
                continue;
            }
            let back = opposite(&moves, (b, a));
            r.add_swaps(k0 + 1, m, [a, b], back.iter().rev().map(|&(_, o)| o));
        }
    }
    if instance.is_loop() {
        check_wrap(instance, plan, &mut r);
    }
    for (i, c) in covered.iter().enumerate() {
        if !c && instance.needs_visit(i) {
            let label = instance.labels.get(i).map(String::as_str).unwrap_or("?");
            r.add(Constraint::Coverage, None, None, || {
                format!("task node {i} ({label}) is never visited")
            });
        }
    }
    r
}

/// A loop plan's wrap (`HorizonMode::Loop`): the move from step K to step K + 1, which is
/// step 1 of the next lap, obeys (6) like any move, and no two UAVs swap on it. (2) at
/// step K + 1 is (2) at step 1, checked with the lap (no common base in a loop). Reported
/// at step K + 1.
fn check_wrap(instance: &Instance, plan: &Plan, r: &mut Report) {
    let k = instance.horizon;
    let n = instance.node_count();
    let wrap = k + 1;
    if instance.state.is_some() || instance.spans.is_some() {
        r.add(Constraint::OnePosition, None, None, || {
            "a loop plan flies every UAV over the whole lap from a cold start; this one has a \
             state or UAVs that join or leave"
                .into()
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
        r.add(Constraint::Motion, Some(wrap), Some(m + 1), || detail);
    }
    let mut by_end: Vec<((u32, u32), usize)> = ends
        .iter()
        .enumerate()
        .filter_map(|(m, e)| Some(((*e)?, m)))
        .collect();
    by_end.sort_unstable();
    for (m, e) in ends.iter().enumerate() {
        let Some((a, b)) = *e else { continue };
        if a == b {
            continue;
        }
        let back = opposite(&by_end, (b, a));
        let later = back.partition_point(|&(_, o)| o <= m);
        r.add_swaps(k, m, [a, b], back[later..].iter().map(|&(_, o)| o));
    }
}

/// The entries of `moves` (sorted) that fly `wanted`, in UAV order.
fn opposite(moves: &[((u32, u32), usize)], wanted: (u32, u32)) -> &[((u32, u32), usize)] {
    let lo = moves.partition_point(|&(e, _)| e < wanted);
    let hi = moves.partition_point(|&(e, _)| e <= wanted);
    &moves[lo..hi]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Scenario;

    /// Task nodes n0, n1, ... on a line one segment apart (as many as UAVs, which a
    /// fleet needs), `uavs` UAVs, half of them starting at n0 and half at n1 (set after
    /// the scenario checks, which would refuse so many on one base).
    fn pair(uavs: usize, steps: usize) -> Instance {
        let starts: Vec<String> = (0..uavs).map(|m| format!("\"n{m}\"")).collect();
        let mut toml = format!(
            "name = \"pair\"\n[world]\nsegment_length = 40.0\nspeed = 8.0\n[fleet]\nuavs = {uavs}\n\
             starts = [{}]\n[horizon]\nsteps = {steps}\n[cost]\nweight = 0.6\n[graph]\nedges = [",
            starts.join(", ")
        );
        for i in 1..uavs {
            toml.push_str(&format!("{{ a = \"n{}\", b = \"n{i}\" }},", i - 1));
        }
        toml.push_str("]\n");
        for i in 0..uavs {
            toml.push_str(&format!(
                "[[nodes]]\nid = \"n{i}\"\nx = {}\ny = 0.0\nperiod = 100.0\n",
                40 * i
            ));
        }
        let sc = Scenario::from_toml_str(&toml, "pair.toml").expect("pair scenario");
        let mut inst = sc.problem().expect("pair problem").instance;
        inst.starts = (0..uavs).map(|m| (m % 2) as u32).collect();
        inst
    }

    #[test]
    fn a_plan_that_always_collides_is_counted_exactly_and_listed_briefly() {
        // 60 UAVs shuttle: 30 at each end at every step, every pair of ends swapping.
        let (uavs, k) = (60, 100);
        let inst = pair(uavs, k);
        let paths = (0..uavs)
            .map(|m| (0..k).map(|t| ((m + t) % 2) as u32).collect())
            .collect();
        let r = check(&inst, &Plan::new(paths));
        // Step 1 is the shared base; from step 2 on, 29 of each 30 collide at each end.
        // The other 58 nodes are never visited.
        assert_eq!(r.count(Constraint::OneUavPerNode), 58 * (k - 1));
        assert_eq!(r.count(Constraint::Coverage), 58);
        assert_eq!(r.total(), 58 * (k - 1) + 58);
        assert_eq!(r.swap_count(), 30 * 30 * (k - 1));
        assert!(r.is_truncated() && !r.is_feasible());
        assert_eq!(listed_in(&r, Constraint::OneUavPerNode), LISTED);
        assert_eq!(r.violations.len(), LISTED + 58);
        assert_eq!(r.swaps.len(), LISTED);
        // The listed ones are the first found, in step order.
        let steps: Vec<_> = r.violations[..LISTED].iter().map(|v| v.step).collect();
        assert_eq!(steps[0], Some(2));
        assert!(steps.windows(2).all(|w| w[0] <= w[1]));
        assert_eq!(r.swaps[0].step, 1);
        assert!(r.swaps.windows(2).all(|w| w[0].step <= w[1].step));
        // Under the bound, nothing is left out: two UAVs swap at every step.
        let two = pair(2, k);
        let paths = (0..2)
            .map(|m| (0..k).map(|t| ((m + t) % 2) as u32).collect())
            .collect();
        let r = check(&two, &Plan::new(paths));
        assert_eq!((r.swap_count(), r.swaps.len()), (k - 1, k - 1));
        assert!(!r.is_truncated() && r.is_feasible(), "{:?}", r.violations);
    }

    #[test]
    fn each_constraint_is_listed_up_to_the_bound_on_its_own() {
        // One UAV that stays at node a for the whole horizon: K - 1 stays (6), node b
        // never visited (3). The (6) list is full; (3) is still listed.
        let k = 3 * LISTED;
        let inst = pair(2, k);
        let r = check(&inst, &Plan::new(vec![vec![0; k], vec![1; k]]));
        assert_eq!(r.count(Constraint::Motion), 2 * (k - 1));
        assert_eq!(r.count(Constraint::Coverage), 0);
        assert_eq!(listed_in(&r, Constraint::Motion), LISTED);
        // Both at a: UAV 2 also starts off its start (5) and collides at every step (2).
        let r = check(&inst, &Plan::new(vec![vec![0; k], vec![0; k]]));
        assert_eq!(r.count(Constraint::Coverage), 1);
        assert_eq!(r.count(Constraint::Start), 1);
        assert_eq!(r.count(Constraint::OneUavPerNode), k);
        assert_eq!(listed_in(&r, Constraint::Coverage), 1);
        assert_eq!(listed_in(&r, Constraint::Start), 1);
        assert_eq!(listed_in(&r, Constraint::OneUavPerNode), LISTED);
        assert_eq!(listed_in(&r, Constraint::Motion), LISTED);
        assert_eq!(r.total(), 1 + 1 + k + 2 * (k - 1));
        assert_eq!(r.violations.len(), 2 + 2 * LISTED);
    }

    fn listed_in(r: &Report, c: Constraint) -> usize {
        r.violations.iter().filter(|v| v.constraint == c).count()
    }
}
