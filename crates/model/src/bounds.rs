//! Lower bounds that no plan can beat: the fewest UAVs for which the periods can be met,
//! the shortest common period scale a fleet can meet, and the most period entropy a node
//! can have, hence the least J. The derivations are in `docs/sizing.md`; every bound uses
//! only the motion rules ((5), (6): no staying, an edge once entered is flown to its end)
//! and the definitions of (7), (9), (12), (13), so it holds for every planner.
//!
//! Everything works in whole steps. τ_i = ⌊T_i / c⌋ (computed the way the evaluator
//! compares, so that "a period of p steps is met" is exactly p ≤ τ_i); h_i is the fewest
//! segments of an edge at task node i (the shortest hop into i and out of it).
//!
//! All functions read only an [`Instance`], so they work on a plan file's instance too;
//! the fleet bounds do not depend on the instance's starts or its number of UAVs (they
//! answer "how many UAVs, wherever they start"), the entropy bounds use the instance's M.

use crate::{Costs, Instance, Reading};

/// An edge of G as the instance sees it: task nodes `a`, `b` and its number of segments.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TaskEdge {
    pub a: u32,
    pub b: u32,
    pub segments: u32,
}

/// The edges of G, recovered from the generalised graph: each chain of virtual nodes
/// between two task nodes is one edge. Each edge once, `a < b` (ties: listed once per
/// chain, so parallel chains stay separate).
pub fn task_edges(instance: &Instance) -> Vec<TaskEdge> {
    let adj = &instance.adjacency;
    let mut out = Vec::new();
    for i in 0..instance.task_count as u32 {
        for &first in adj.neighbours(i) {
            let (mut prev, mut cur, mut len) = (i, first, 1u32);
            // Virtual nodes have two neighbours; walk to the chain's other task end.
            while !instance.is_task(cur) {
                let next = adj.neighbours(cur).iter().copied().find(|&w| w != prev);
                let Some(next) = next else { break };
                prev = cur;
                cur = next;
                len += 1;
            }
            if !instance.is_task(cur) {
                continue; // a dangling chain; not produced by the discretisation
            }
            // Each chain is seen from both ends: keep the view from the lower end (from
            // the first virtual node's side when both ends are equal, which cannot occur).
            if i < cur || (i == cur && first < prev) {
                out.push(TaskEdge {
                    a: i,
                    b: cur,
                    segments: len,
                });
            }
        }
    }
    out
}

/// Shortest flight times in steps from task node `from` to every task node (`None`:
/// unreachable).
pub fn step_distances(instance: &Instance, from: u32) -> Vec<Option<u64>> {
    step_distances_on(&task_edges(instance), instance.task_count, from)
}

fn step_distances_on(edges: &[TaskEdge], n: usize, from: u32) -> Vec<Option<u64>> {
    let mut nbr: Vec<Vec<(u32, u64)>> = vec![Vec::new(); n];
    for e in edges {
        nbr[e.a as usize].push((e.b, e.segments as u64));
        nbr[e.b as usize].push((e.a, e.segments as u64));
    }
    let mut dist: Vec<Option<u64>> = vec![None; n];
    let mut heap = std::collections::BinaryHeap::new();
    dist[from as usize] = Some(0);
    heap.push(std::cmp::Reverse((0u64, from)));
    while let Some(std::cmp::Reverse((d, v))) = heap.pop() {
        if dist[v as usize].is_some_and(|x| x < d) {
            continue;
        }
        for &(w, s) in &nbr[v as usize] {
            let nd = d + s;
            if dist[w as usize].is_none_or(|x| nd < x) {
                dist[w as usize] = Some(nd);
                heap.push(std::cmp::Reverse((nd, w)));
            }
        }
    }
    dist
}

/// τ: the longest period, in whole steps of `c` seconds, that meets `t` seconds: the
/// largest p with p·c − t ≤ 0, the evaluator's own comparison.
pub fn period_steps_of(t: f64, c: f64) -> u64 {
    if !(t.is_finite() && c.is_finite() && c > 0.0) || t < c {
        return if t.is_infinite() && t > 0.0 {
            u64::MAX
        } else {
            0
        };
    }
    let mut p = (t / c).floor() as u64;
    while p > 0 && p as f64 * c - t > 0.0 {
        p -= 1;
    }
    while (p + 1) as f64 * c - t <= 0.0 {
        p += 1;
    }
    p
}

/// τ_i of task node `node`.
pub fn period_steps(instance: &Instance, node: usize) -> u64 {
    period_steps_of(instance.periods[node], instance.step_seconds)
}

/// h_i: the fewest segments of an edge at each task node (`None`: no edge).
pub fn shortest_hops(instance: &Instance) -> Vec<Option<u32>> {
    hops_of(&task_edges(instance), instance.task_count)
}

fn hops_of(edges: &[TaskEdge], n: usize) -> Vec<Option<u32>> {
    let mut h: Vec<Option<u32>> = vec![None; n];
    for e in edges {
        for v in [e.a, e.b] {
            let x = &mut h[v as usize];
            *x = Some(x.map_or(e.segments, |y| y.min(e.segments)));
        }
    }
    h
}

/// The fewest visits after step 1 that node `node` needs for J1 = 0 under `reading`
/// (`None`: no plan meets its period at all). With the tail counted, the K − 1 steps from
/// step 1 to step K are cut by the n visits into n + 1 intervals of at most τ_i steps, so
/// n ≥ ⌈(K − 1)/τ_i⌉ − 1. Under the paper's reading the open tail is free and the only
/// need is the first visit, which a start gives; so 0.
pub fn required_visits(instance: &Instance, node: usize, reading: Reading) -> Option<u64> {
    let span = instance.horizon.saturating_sub(1) as u64;
    let tau = period_steps(instance, node);
    match reading {
        Reading::Paper => Some(0),
        Reading::WithTail if span == 0 => Some(0),
        Reading::WithTail if tau == 0 => None,
        Reading::WithTail => Some(span.div_ceil(tau) - 1),
    }
}

/// The most arrivals one UAV can make at task node `node` in steps 2..=K, wherever it
/// starts: the first comes after at least h_i steps, each next one at least 2 h_i steps
/// later (out on an edge and back on one). 0 when the node has no edge.
pub fn arrivals_per_uav(instance: &Instance, node: usize) -> u64 {
    let hops = shortest_hops(instance);
    per_uav(instance.horizon, hops[node])
}

fn per_uav(horizon: usize, hop: Option<u32>) -> u64 {
    let span = horizon.saturating_sub(1) as u64;
    match hop {
        Some(h) if span >= h as u64 => 1 + (span - h as u64) / (2 * h as u64),
        _ => 0,
    }
}

/// Which argument gave the fleet bound (`docs/sizing.md` names them the same way).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Argument {
    /// Σ n_i h_i ≤ M (K − 1): every needed visit costs at least the shortest hop into it.
    Hops,
    /// 2 Σ n_i g_i ≤ M (K − 1 + max g) for node charges with g_a + g_b ≤ s_ab: every hop is
    /// paid by both of its ends (sharper where hubs are visited "for free" between leaves).
    Charges,
    /// n_i ≤ M × (arrivals one UAV can make at i): a single node's return time.
    Node(usize),
    /// Every node's first visit comes by step 1 + τ_i (its start or an arrival): the
    /// nodes of the t tightest deadlines need M (1 + ⌊t / h_min⌋) ≥ their number.
    Deadlines,
    /// With the tail counted, every node is visited in every window of τ_max + 1 steps
    /// (from step 2 on), so the fleet's M walks of τ_max steps span all task nodes: M τ_max
    /// ≥ the lightest spanning forest of at most M trees (the MST less its M − 1 heaviest
    /// edges).
    Window,
    /// Nothing binds beyond M ≥ 1.
    One,
}

/// The fewest UAVs that could meet every period, and why.
#[derive(Debug, Clone, PartialEq)]
pub struct FleetBound {
    /// `None`: no fleet of any size meets the periods (a period shorter than a step, or a
    /// node without edges that needs visits).
    pub uavs: Option<usize>,
    /// The argument that gave `uavs`.
    pub argument: Argument,
    /// n_i per task node (0 where `None` made the bound impossible).
    pub visits: Vec<u64>,
    /// Each argument's own bound, for the derivation's table.
    pub hops: usize,
    pub charges: usize,
    pub node: usize,
    pub deadlines: usize,
    pub window: usize,
}

/// The fewest UAVs for which J1 = 0 (under the instance's reading) and constraint (3) are
/// not excluded: `None` when no fleet can. The quality benchmark's bound column.
pub fn min_fleet(instance: &Instance) -> Option<usize> {
    fleet_bound(instance, instance.cost.reading).uavs
}

/// The fleet bound under `reading`, with every argument's value.
pub fn fleet_bound(instance: &Instance, reading: Reading) -> FleetBound {
    let n = instance.task_count;
    let edges = task_edges(instance);
    let hops = hops_of(&edges, n);
    let span = instance.horizon.saturating_sub(1) as u64;
    let mut visits = vec![0u64; n];
    let mut impossible = false;
    for (i, v) in visits.iter_mut().enumerate() {
        match required_visits(instance, i, reading) {
            Some(x) => *v = x,
            None => impossible = true,
        }
        if *v > 0 && hops[i].is_none() {
            impossible = true;
        }
    }
    let ceil_div = |a: u128, b: u128| -> usize {
        if a == 0 {
            0
        } else if b == 0 {
            usize::MAX
        } else {
            a.div_ceil(b).min(usize::MAX as u128) as usize
        }
    };

    // Hops: each arrival at i ends an edge of at least h_i segments; a UAV flies at most
    // K − 1 segments.
    let hop_cost: u128 = (0..n)
        .map(|i| visits[i] as u128 * hops[i].unwrap_or(0) as u128)
        .sum();
    let by_hops = ceil_div(hop_cost, span as u128);

    // Charges: the best of a few greedy maximal charge vectors (any feasible one is valid).
    let by_charges = (0..3)
        .map(|order| charge_bound(&edges, n, &visits, span, order))
        .max()
        .unwrap_or(0);

    // One node's return time.
    let mut by_node = 0usize;
    let mut node_at = 0usize;
    for i in 0..n {
        if visits[i] == 0 {
            continue;
        }
        let per = per_uav(instance.horizon, hops[i]);
        if per == 0 {
            impossible = true;
            continue;
        }
        let b = ceil_div(visits[i] as u128, per as u128);
        if b > by_node {
            by_node = b;
            node_at = i;
        }
    }

    // Deadlines: node i must be at a start or reached by step 1 + min(τ_i, K − 1).
    let h_min = hops.iter().flatten().copied().min();
    let mut deadlines: Vec<u64> = (0..n)
        .map(|i| period_steps(instance, i).min(span))
        .collect();
    deadlines.sort_unstable();
    let mut by_deadlines = 0usize;
    for (idx, &t) in deadlines.iter().enumerate() {
        // The nodes with deadline ≤ t: all up to the last of equal t.
        if deadlines.get(idx + 1) == Some(&t) {
            continue;
        }
        let count = idx as u128 + 1;
        let per = 1 + h_min.map_or(0, |h| t / h as u64) as u128;
        by_deadlines = by_deadlines.max(ceil_div(count, per));
    }

    // Window: needs a whole window [2, 2 + τ_max] inside the horizon.
    let by_window = match reading {
        Reading::WithTail => window_bound(&edges, n, instance),
        Reading::Paper => 0,
    };

    let candidates = [
        (by_hops, Argument::Hops),
        (by_charges, Argument::Charges),
        (by_node, Argument::Node(node_at)),
        (by_deadlines, Argument::Deadlines),
        (by_window, Argument::Window),
        (1, Argument::One),
    ];
    // The largest; on ties the first listed (the simplest argument).
    let (best, argument) =
        candidates.iter().copied().fold(
            (0, Argument::One),
            |acc, c| if c.0 > acc.0 { c } else { acc },
        );
    FleetBound {
        uavs: (!impossible).then_some(best),
        argument,
        visits,
        hops: by_hops,
        charges: by_charges,
        node: by_node,
        deadlines: by_deadlines,
        window: by_window,
    }
}

/// The smallest M with M τ_max ≥ (MST weight − its M − 1 heaviest edges), in steps; 0 when
/// the horizon holds no whole window or the graph is not connected.
fn window_bound(edges: &[TaskEdge], n: usize, instance: &Instance) -> usize {
    let tau = (0..n).map(|i| period_steps(instance, i)).max().unwrap_or(0);
    if n < 2 || tau == 0 || (instance.horizon as u64) < tau.saturating_add(2) {
        return 0;
    }
    // Kruskal with a union-find; the MST's edge weights in increasing order.
    let mut order: Vec<&TaskEdge> = edges.iter().collect();
    order.sort_by_key(|e| (e.segments, e.a, e.b));
    let mut parent: Vec<usize> = (0..n).collect();
    fn root(p: &mut [usize], mut x: usize) -> usize {
        while p[x] != x {
            p[x] = p[p[x]];
            x = p[x];
        }
        x
    }
    let mut tree: Vec<u64> = Vec::with_capacity(n - 1);
    for e in order {
        let (ra, rb) = (
            root(&mut parent, e.a as usize),
            root(&mut parent, e.b as usize),
        );
        if ra != rb {
            parent[ra] = rb;
            tree.push(e.segments as u64);
        }
    }
    if tree.len() + 1 != n {
        return 0;
    }
    let mut forest: u64 = tree.iter().sum();
    // M = 1: the whole tree; each further UAV may drop the heaviest remaining edge.
    for m in 1..=n {
        if (m as u64).saturating_mul(tau) >= forest {
            return m;
        }
        forest -= tree.pop().unwrap_or(0);
    }
    n
}

/// ⌈2 Σ n_i g_i / (K − 1 + max g)⌉ for a greedy maximal charge vector g (g_a + g_b ≤ s_ab
/// on every edge, g ≥ 0). Orders: 0 most-needed node first, 1 fewest edges first, 2 from
/// g = h/2 raised node by node.
fn charge_bound(edges: &[TaskEdge], n: usize, visits: &[u64], span: u64, order: u8) -> usize {
    let mut nbr: Vec<Vec<(usize, f64)>> = vec![Vec::new(); n];
    for e in edges {
        nbr[e.a as usize].push((e.b as usize, e.segments as f64));
        nbr[e.b as usize].push((e.a as usize, e.segments as f64));
    }
    let mut idx: Vec<usize> = (0..n).collect();
    let mut g = vec![0.0f64; n];
    match order {
        0 => idx.sort_by_key(|&i| (std::cmp::Reverse(visits[i]), i)),
        1 => idx.sort_by_key(|&i| (nbr[i].len(), std::cmp::Reverse(visits[i]), i)),
        _ => {
            for (i, gi) in g.iter_mut().enumerate() {
                *gi = nbr[i].iter().map(|&(_, s)| s).fold(f64::INFINITY, f64::min) / 2.0;
                if !gi.is_finite() {
                    *gi = 0.0;
                }
            }
            idx.sort_by_key(|&i| (std::cmp::Reverse(visits[i]), i));
        }
    }
    for &i in &idx {
        let room = nbr[i]
            .iter()
            .map(|&(j, s)| if j == i { s / 2.0 } else { s - g[j] })
            .fold(f64::INFINITY, f64::min);
        if room.is_finite() {
            g[i] = room.max(0.0);
        }
    }
    // Round g down to multiples of 1/2 so that the integer arithmetic below is exact and
    // g stays feasible (lowering a charge never breaks g_a + g_b ≤ s_ab).
    let halves: Vec<u128> = g
        .iter()
        .map(|&x| (x * 2.0).floor().max(0.0) as u128)
        .collect();
    let paid: u128 = (0..n).map(|i| visits[i] as u128 * halves[i]).sum();
    let max_halves = halves.iter().copied().max().unwrap_or(0);
    // 2 Σ n g ≤ M (span + max g), in halves: Σ n (2g) ≤ M (span + max g) → ×2 both sides.
    let denom = 2 * span as u128 + max_halves;
    if paid == 0 {
        0
    } else if denom == 0 {
        usize::MAX
    } else {
        (2 * paid).div_ceil(denom).min(usize::MAX as u128) as usize
    }
}

/// Whether the bound rules out `uavs` UAVs meeting the periods scaled by `factor`.
fn excluded(instance: &Instance, uavs: usize, factor: f64, reading: Reading) -> bool {
    let mut scaled = instance.clone();
    for t in &mut scaled.periods {
        *t *= factor;
    }
    fleet_bound(&scaled, reading).uavs.is_none_or(|b| b > uavs)
}

/// The shortest common factor on all periods that `uavs` UAVs could possibly meet: for
/// every factor below the returned one the bound proves that no plan meets the periods
/// (and meeting them only gets easier as periods grow). Bisection to a relative 1e-6.
pub fn min_period_factor(instance: &Instance, uavs: usize, reading: Reading) -> f64 {
    // With every period at least the horizon every plan meets it; that factor is the top.
    let t_min = instance
        .periods
        .iter()
        .copied()
        .fold(f64::INFINITY, f64::min);
    if !(t_min.is_finite() && t_min > 0.0) || uavs == 0 {
        return f64::INFINITY;
    }
    let span = instance.horizon.max(2) as f64 * instance.step_seconds;
    let mut hi = (span / t_min).max(1.0) * 1.01;
    if excluded(instance, uavs, hi, reading) {
        return f64::INFINITY; // the fleet misses a node whatever the periods (deadlines)
    }
    let mut lo = 0.0f64;
    while hi - lo > 1e-6 * hi {
        let mid = 0.5 * (lo + hi);
        if excluded(instance, uavs, mid, reading) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    hi
}

/// The most period entries node `node` can have with the instance's M UAVs: one per
/// arrival in steps 2..=K, at most K − 1 and at most M × [`arrivals_per_uav`].
pub fn max_visits(instance: &Instance, node: usize) -> u64 {
    let span = instance.horizon.saturating_sub(1) as u64;
    (instance.uav_count() as u64)
        .saturating_mul(arrivals_per_uav(instance, node))
        .min(span)
}

/// The most distinct period values any node can have: D values of at least 1, 2, .., D
/// steps sum to D(D + 1)/2, and a node's periods sum to at most K − 1.
fn max_distinct(horizon: usize) -> u64 {
    let span = horizon.saturating_sub(1) as u64;
    // D(D+1)/2 ≤ span.
    let mut d = (((8.0 * span as f64 + 1.0).sqrt() - 1.0) / 2.0).floor() as u64;
    while d * (d + 1) / 2 > span {
        d -= 1;
    }
    while (d + 1) * (d + 2) / 2 <= span {
        d += 1;
    }
    d
}

/// An upper bound on H_i: the entropy of p values with at most D distinct ones is at most
/// ln min(p, D), with p ≤ [`max_visits`] and D from the horizon.
pub fn entropy_bound(instance: &Instance, node: usize) -> f64 {
    let m = max_visits(instance, node).min(max_distinct(instance.horizon));
    if m < 2 { 0.0 } else { (m as f64).ln() }
}

/// [`entropy_bound`] for a plan that meets the node's period: its periods take at most
/// τ_i distinct values.
pub fn entropy_bound_met(instance: &Instance, node: usize) -> f64 {
    let m = max_visits(instance, node)
        .min(max_distinct(instance.horizon))
        .min(period_steps(instance, node));
    if m < 2 { 0.0 } else { (m as f64).ln() }
}

/// A lower bound on J of any plan of the instance: J1 ≥ 0 and J2 ≥ 1 / min_i max H_i.
/// +infinity when some node cannot have two distinct periods (and w < 1).
pub fn j_lower(instance: &Instance) -> f64 {
    let h = (0..instance.task_count)
        .map(|i| entropy_bound(instance, i))
        .fold(f64::INFINITY, f64::min);
    Costs::combine(
        0.0,
        if h.is_finite() { h } else { 0.0 },
        instance.cost.weight,
    )
    .j
}

/// A lower bound on J of any plan with J1 = 0, from [`entropy_bound_met`].
pub fn j_lower_met(instance: &Instance) -> f64 {
    let h = (0..instance.task_count)
        .map(|i| entropy_bound_met(instance, i))
        .fold(f64::INFINITY, f64::min);
    Costs::combine(
        0.0,
        if h.is_finite() { h } else { 0.0 },
        instance.cost.weight,
    )
    .j
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Plan, Scenario, check, evaluate};

    /// A ring of `n` nodes 80 m apart (2 segments of 40 m), all periods `t` seconds.
    fn ring(n: usize, uavs: usize, t: f64, steps: usize) -> Instance {
        let r = 80.0 / (2.0 * (std::f64::consts::PI / n as f64).sin());
        let mut toml = format!(
            "name = \"ring\"\n[world]\nsegment_length = 40.0\nspeed = 8.0\n[fleet]\nuavs = {uavs}\n\
             starts = [{}]\n[horizon]\nsteps = {steps}\n[cost]\nweight = 0.6\nreading = \"with-tail\"\n\
             [graph]\nedges = [",
            (0..uavs)
                .map(|m| format!("\"n{}\"", m * n / uavs))
                .collect::<Vec<_>>()
                .join(", ")
        );
        for i in 0..n {
            toml.push_str(&format!("{{ a = \"n{i}\", b = \"n{}\" }},", (i + 1) % n));
        }
        toml.push_str("]\n");
        for i in 0..n {
            let a = 2.0 * std::f64::consts::PI * i as f64 / n as f64;
            toml.push_str(&format!(
                "[[nodes]]\nid = \"n{i}\"\nx = {}\ny = {}\nperiod = {t}\n",
                r * a.cos(),
                r * a.sin()
            ));
        }
        Scenario::from_toml_str(&toml, "ring.toml")
            .expect("ring scenario")
            .problem()
            .expect("ring problem")
            .instance
    }

    /// Every UAV flies the ring the same way round, from evenly spaced starts.
    fn ring_walk(inst: &Instance) -> Plan {
        let n = inst.task_count as u32;
        let edges = task_edges(inst);
        let paths = inst
            .starts
            .iter()
            .map(|&s| {
                let mut path = vec![s];
                let mut at = s;
                while path.len() < inst.horizon {
                    let to = (at + 1) % n;
                    // The virtual node between `at` and `to`.
                    let mid = inst
                        .adjacency
                        .neighbours(at)
                        .iter()
                        .copied()
                        .find(|&v| !inst.is_task(v) && inst.adjacency.neighbours(v).contains(&to))
                        .expect("ring edge");
                    path.push(mid);
                    if path.len() < inst.horizon {
                        path.push(to);
                    }
                    at = to;
                }
                path
            })
            .collect();
        assert_eq!(edges.len(), n as usize);
        Plan::new(paths)
    }

    #[test]
    fn ring_edges_and_distances() {
        let inst = ring(6, 1, 100.0, 50);
        let edges = task_edges(&inst);
        assert_eq!(edges.len(), 6);
        assert!(edges.iter().all(|e| e.segments == 2 && e.a < e.b));
        let d = step_distances(&inst, 0);
        assert_eq!(
            d,
            vec![Some(0), Some(2), Some(4), Some(6), Some(4), Some(2)]
        );
        assert_eq!(shortest_hops(&inst), vec![Some(2); 6]);
    }

    #[test]
    fn period_steps_compare_like_the_evaluator() {
        assert_eq!(period_steps_of(370.0, 5.0), 74);
        assert_eq!(period_steps_of(374.9, 5.0), 74);
        assert_eq!(period_steps_of(4.9, 5.0), 0);
        assert_eq!(period_steps_of(0.3, 0.1), 2); // 3 × 0.1 = 0.30000000000000004 > 0.3
    }

    #[test]
    fn ring_bound_is_tight() {
        // 12 nodes, 2 segments apart: a lap is 24 steps. Periods of 60 s = 12 steps need
        // 2 UAVs evenly spaced, and the bound says 2.
        let inst = ring(12, 2, 60.0, 400);
        let b = fleet_bound(&inst, Reading::WithTail);
        assert_eq!(b.uavs, Some(2), "{b:?}");
        // The window argument agrees: 11 tree edges of 2 steps, less one, fit 2 × 12.
        assert_eq!(b.window, 2, "{b:?}");
        let plan = ring_walk(&inst);
        assert!(check(&inst, &plan).violations.is_empty());
        let eval = evaluate(&inst, &plan);
        assert_eq!(eval.costs.j1, 0.0);
        // A lap of 24 steps with 3 UAVs: periods of 8 steps = 40 s.
        let inst3 = ring(12, 3, 40.0, 400);
        let b3 = fleet_bound(&inst3, Reading::WithTail);
        assert_eq!((b3.uavs, b3.window), (Some(3), 3), "{b3:?}");
        let plan3 = ring_walk(&inst3);
        assert!(check(&inst3, &plan3).violations.is_empty());
        assert_eq!(evaluate(&inst3, &plan3).costs.j1, 0.0);
        // And 1 UAV cannot meet 12 steps: the bound excludes it, the shortest factor for
        // one UAV is 2 (periods of 24 steps, one lap).
        let f = min_period_factor(&inst, 1, Reading::WithTail);
        assert!((f - 2.0).abs() < 1e-4, "{f}");
        let f2 = min_period_factor(&inst, 2, Reading::WithTail);
        assert!(f2 <= 1.0 + 1e-6, "{f2}");
    }

    #[test]
    fn impossible_periods_have_no_fleet() {
        let inst = ring(4, 1, 4.0, 20);
        assert_eq!(min_fleet(&inst), None);
        // The paper's reading lets a start node keep a period shorter than a step.
        assert!(fleet_bound(&inst, Reading::Paper).uavs.is_some());
    }

    #[test]
    fn star_charges_beat_hops() {
        // A star: hub h, 4 leaves 1 segment away. Every leaf visit passes the hub.
        let mut toml = String::from(
            "name = \"star\"\n[world]\nsegment_length = 40.0\nspeed = 8.0\n[fleet]\nuavs = 1\n\
             starts = [\"h\"]\n[horizon]\nsteps = 200\n[cost]\nweight = 0.6\nreading = \"with-tail\"\n\
             [graph]\nedges = [",
        );
        for i in 0..4 {
            toml.push_str(&format!("{{ a = \"h\", b = \"l{i}\" }},"));
        }
        toml.push_str("]\n[[nodes]]\nid = \"h\"\nx = 0.0\ny = 0.0\nperiod = 1000.0\n");
        for (i, (x, y)) in [(40.0, 0.0), (0.0, 40.0), (-40.0, 0.0), (0.0, -40.0)]
            .into_iter()
            .enumerate()
        {
            toml.push_str(&format!(
                "[[nodes]]\nid = \"l{i}\"\nx = {x}\ny = {y}\nperiod = 20.0\n"
            ));
        }
        let inst = Scenario::from_toml_str(&toml, "star.toml")
            .unwrap()
            .problem()
            .unwrap()
            .instance;
        let b = fleet_bound(&inst, Reading::WithTail);
        // Leaves need a visit every 4 steps: 4 leaves × ~50 visits, each a round trip of 2.
        assert!(b.charges > b.hops, "{b:?}");
        assert_eq!(b.argument, Argument::Charges);
        assert_eq!(b.uavs, Some(2));
    }

    #[test]
    fn entropy_bound_holds_on_the_ring_walk() {
        let inst = ring(12, 2, 60.0, 400);
        let plan = ring_walk(&inst);
        let eval = evaluate(&inst, &plan);
        for i in 0..inst.task_count {
            assert!(eval.per_node[i].entropy <= entropy_bound(&inst, i) + 1e-12);
            assert!(max_visits(&inst, i) >= eval.per_node[i].periods.len() as u64);
        }
        assert!(eval.costs.j >= j_lower(&inst));
        assert!(j_lower_met(&inst) >= j_lower(&inst));
        assert_eq!(max_distinct(11), 4); // 1 + 2 + 3 + 4 = 10 ≤ 10 steps
    }
}
