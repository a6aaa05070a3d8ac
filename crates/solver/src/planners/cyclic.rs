//! `cyclic`: one closed walk over all task nodes, flown by every UAV, the UAVs spread
//! evenly along it in time.
//!
//! 1. Tour: nearest neighbour from the first UAV's start, then 2-opt, on the all-pairs
//!    shortest-path matrix in steps (segments; metres break ties).
//! 2. Walk: consecutive tour nodes joined by shortest paths that obey the taboo of the
//!    builder (never straight back to the node just left, unless it is a dead end), found
//!    by Dijkstra on the arcs of G; the last leg arrives at the first node so that the walk
//!    can go round again. A graph without a Hamiltonian cycle repeats nodes. The walk takes
//!    S steps per round.
//! 3. Entry: starts are fixed, so every UAV first flies a transient onto the walk. A timed
//!    search finds every walk position p and exact step count t (up to one round and two
//!    edges) at which the UAV can stand on p's node, free by the taboo to follow the walk;
//!    joining there gives it the phase o_p - t (o_p: steps from the walk's start to p).
//!    The entries are chosen together so that the phases are φ, φ + S/M, ...,
//!    φ + (M-1) S/M as nearly as possible (every anchor φ the first UAV can have, every
//!    order of the others when M <= 6), at cost (S/M) |phase error| + t per UAV. UAVs
//!    sharing a base thus fly shortcuts or detours of different lengths to different
//!    points of the walk and are evenly spaced from then on.
//! 4. Flight: the policy (Max) scores 1 for the arc that continues the UAV's route, and
//!    below 1/2 for the others, more for those closer to where it wanted to go. When the
//!    rules refuse its arc, it takes what they give and re-joins: the same entry choice,
//!    from where it now is, towards its own phase.

use std::cmp::Reverse;
use std::collections::BinaryHeap;

use omaco_graph::{Arc, Discretised};
use omaco_model::Problem;
use serde_json::{Value, json};

use super::{Rollout, Rollouts};
use crate::rules::{Decision, Policy, Selection};
use crate::{Error, Outcome};

const NONE: u32 = u32::MAX;
/// A node of a timed search reached from several nodes (or standing at the start).
const MANY: u32 = u32::MAX - 1;
/// Neither a node nor a search state: the next node of a walk position on a dead end.
const LEAF: u32 = u32::MAX - 2;

/// Steps in the high 64 bits, millimetres in the low: sums and comparisons are exact and
/// order by steps first.
type Cost = u128;

fn steps(c: Cost) -> u64 {
    (c >> 64) as u64
}

/// `cyclic`.
#[derive(Debug, Clone, PartialEq)]
pub struct Cyclic {
    /// Constructions; they differ only where a conflict leaves a choice to the stream.
    pub rollouts: usize,
    /// Off by default: the spacing along the walk already keeps UAVs apart.
    pub exclusion: bool,
}

impl Cyclic {
    pub fn new(rollouts: usize) -> Self {
        Cyclic {
            rollouts,
            exclusion: false,
        }
    }
}

impl Rollout for Cyclic {
    fn label(&self) -> &str {
        "cyclic"
    }

    fn extra_params(&self) -> Value {
        json!({ "tour": "nearest-neighbour+2-opt", "metric": "steps" })
    }

    fn plan_rollouts(&self, run: Rollouts<'_>) -> Result<Outcome, Error> {
        run.check()?;
        let tour = Tour::new(run.problem);
        run.fly(|| Follow::new(&tour))
    }
}

/// Rocking walks, seeds of `omaco-ls`: the fleet spread on `cyclic`'s walk, each UAV
/// flying it forwards for `forward` steps and back along it for `back` steps, cycle after
/// cycle (by the step at which it decides, so the fleet turns nearly together and keeps
/// its spacing). A walk flown round and round is periodic (zero entropy); turning back
/// gives every node periods of many lengths while the spacing keeps them near S / M.
/// `each` sees the builder after every construction: first the plain walk (`None`, what
/// `cyclic` flies), then one per `(forward, back)` pair; the tour (an N × N table) is
/// built once for all of them.
pub(crate) fn rocking(
    problem: &Problem,
    cycles: &[(u64, u64)],
    rng: &mut crate::Rng,
    builder: &mut crate::rules::Builder,
    mut each: impl FnMut(&crate::rules::Builder, omaco_model::Costs, Option<(u64, u64)>),
) {
    if !problem.graph.arcs(0).is_empty() {
        let tour = Tour::new(problem);
        if tour.walk.is_empty() {
            return;
        }
        let costs = builder.build(problem, &mut Follow::new(&tour), false, rng);
        each(builder, costs, None);
        let gap = tour.gap.max(1.0);
        for &(f, b) in cycles {
            let mut follow = Follow::new(&tour);
            // Cycles are given in units of S / M / 64 steps.
            let unit = |x: u64| ((x as f64 * gap / 64.0).round() as u64).max(1);
            follow.rock = Some((unit(f), unit(b)));
            let costs = builder.build(problem, &mut follow, false, rng);
            each(builder, costs, Some((f, b)));
        }
    }
}

/// Where a search starts: standing on a node with no previous one (k = 1), or having
/// just flown an arc.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Source {
    Node(u32),
    Arc(u32),
}

/// The graph as arcs, with what the taboo-respecting search needs.
#[derive(Debug)]
struct Arcs<'a> {
    graph: &'a Discretised,
    from: Vec<u32>,
    /// The reverse arc.
    rev: Vec<u32>,
    cost: Vec<Cost>,
    /// Segments of the longest edge.
    longest: u32,
}

/// A timed search ([`Arcs::timed_start`]): `state[t · n + v]` says how task node `v` can
/// be stood on exactly t steps after the source: NONE (it cannot), the one node it can be
/// reached from, or MANY (from several, so that the taboo forbids nothing there; also
/// the source node at t = 0 when no node was left). Built layer by layer on demand
/// ([`Arcs::timed_push`]): a search that finds what it wants early never touches the
/// later layers (nor allocates them).
#[derive(Debug, Clone, Default)]
struct Timed {
    state: Vec<u32>,
    /// The nodes of each layer that are not NONE, in the order they were reached: a
    /// layer is pushed and scanned in O(what it reaches), not O(n).
    reached: Vec<Vec<u32>>,
    horizon: usize,
    /// Layers 0..pushed have sent their successors on: layers 0..=pushed are final.
    pushed: usize,
}

impl Timed {
    /// Makes layers 0..rows exist (empty ones NONE).
    fn grow(&mut self, rows: usize, n: usize) {
        if self.state.len() < rows * n {
            self.state.resize(rows * n, NONE);
        }
        if self.reached.len() < rows {
            self.reached.resize_with(rows, Vec::new);
        }
    }
}

/// Reusable search buffers.
#[derive(Debug, Clone, Default)]
struct Search {
    dist: Vec<Cost>,
    pred: Vec<u32>,
    heap: BinaryHeap<Reverse<(Cost, u32)>>,
}

impl<'a> Arcs<'a> {
    fn new(graph: &'a Discretised) -> Self {
        let m = graph.arc_count();
        let mut from = vec![0; m];
        let mut rev = vec![NONE; m];
        let mut cost = vec![0; m];
        for i in 0..graph.task_count() as u32 {
            let base = graph.arc_offset(i);
            for (l, a) in graph.arcs(i).iter().enumerate() {
                from[base + l] = i;
                cost[base + l] = ((a.segments as Cost) << 64) | (a.length * 1000.0).round() as Cost;
                let back = graph.arcs(a.to).binary_search_by_key(&i, |b| b.to);
                rev[base + l] = (graph.arc_offset(a.to) + back.expect("undirected")) as u32;
            }
        }
        Arcs {
            graph,
            from,
            rev,
            cost,
            longest: graph.edges().iter().map(|e| e.segments).max().unwrap_or(1),
        }
    }

    fn arc(&self, a: u32) -> &Arc {
        let i = self.from[a as usize];
        &self.graph.arcs(i)[a as usize - self.graph.arc_offset(i)]
    }

    fn to(&self, a: u32) -> u32 {
        self.arc(a).to
    }

    fn degree(&self, v: u32) -> usize {
        self.graph.arcs(v).len()
    }

    /// Whether arc `b` may follow arc `a` under the taboo (a dead end may turn back).
    fn follows(&self, a: u32, b: u32) -> bool {
        let v = self.to(a);
        self.from[b as usize] == v && (self.to(b) != self.from[a as usize] || self.degree(v) == 1)
    }

    /// The arcs that may be flown first from `src`.
    fn first_arcs(&self, src: Source) -> (u32, std::ops::Range<usize>, Option<u32>) {
        let (v, prev) = match src {
            Source::Node(v) => (v, None),
            Source::Arc(a) => (self.to(a), Some(a)),
        };
        let base = self.graph.arc_offset(v);
        (v, base..base + self.degree(v), prev)
    }

    /// Dijkstra over arcs from `src`: `dist[a]` is the least cost of a taboo-respecting
    /// route from `src` whose last arc is `a`.
    fn search(&self, src: Source, s: &mut Search) {
        let m = self.from.len();
        s.dist.clear();
        s.dist.resize(m, Cost::MAX);
        s.pred.clear();
        s.pred.resize(m, NONE);
        s.heap.clear();
        let (_, first, prev) = self.first_arcs(src);
        for b in first {
            let b = b as u32;
            if prev.is_none_or(|a| self.follows(a, b)) {
                s.dist[b as usize] = self.cost[b as usize];
                s.heap.push(Reverse((self.cost[b as usize], b)));
            }
        }
        while let Some(Reverse((c, a))) = s.heap.pop() {
            if c > s.dist[a as usize] {
                continue;
            }
            let v = self.to(a);
            let base = self.graph.arc_offset(v);
            for b in base..base + self.degree(v) {
                let b = b as u32;
                if !self.follows(a, b) {
                    continue;
                }
                let nc = c + self.cost[b as usize];
                if nc < s.dist[b as usize] {
                    s.dist[b as usize] = nc;
                    s.pred[b as usize] = a;
                    s.heap.push(Reverse((nc, b)));
                }
            }
        }
    }

    /// Whether a UAV standing on `v` in search state `state` may fly to `w`.
    fn may_leave(&self, state: u32, v: u32, w: u32) -> bool {
        state == MANY || (state != NONE && (state != w || self.degree(v) == 1))
    }

    /// Starts a timed search from `src` up to `horizon` steps: layer 0 only. Each layer
    /// is O(arcs) when pushed ([`Arcs::timed_push`]), so a whole search is O(horizon · arcs).
    fn timed_start(&self, src: Source, horizon: usize, tm: &mut Timed) {
        let n = self.graph.task_count();
        tm.horizon = horizon;
        tm.pushed = 0;
        tm.state.clear();
        // Only the layers of the last search hold nodes (the others are empty already).
        let rows = tm.reached.len();
        for r in &mut tm.reached[..rows] {
            r.clear();
        }
        tm.grow(1, n);
        let (v, st) = match src {
            Source::Node(v) => (v, MANY),
            Source::Arc(a) => (self.to(a), self.from[a as usize]),
        };
        tm.state[v as usize] = st;
        tm.reached[0].push(v);
    }

    /// Pushes layers until layer `t` is final (every layer before it has sent its
    /// successors on). The state of a node is a function of the set of its predecessors,
    /// so the order of the pushes does not matter.
    fn timed_push(&self, tm: &mut Timed, t: usize) {
        let n = self.graph.task_count();
        while tm.pushed < t {
            let t1 = tm.pushed;
            tm.pushed += 1;
            // Every layer this one can reach, at once (edges are at most `longest` long).
            tm.grow((t1 + self.longest as usize).min(tm.horizon) + 1, n);
            // The layer's list is taken out while its successors (later layers) grow.
            let layer = std::mem::take(&mut tm.reached[t1]);
            for &v in &layer {
                let st = tm.state[t1 * n + v as usize];
                for arc in self.graph.arcs(v) {
                    let t2 = t1 + arc.segments as usize;
                    if t2 > tm.horizon || !self.may_leave(st, v, arc.to) {
                        continue;
                    }
                    let slot = &mut tm.state[t2 * n + arc.to as usize];
                    if *slot == NONE {
                        *slot = v;
                        tm.reached[t2].push(arc.to);
                    } else if *slot != v {
                        *slot = MANY;
                    }
                }
            }
            tm.reached[t1] = layer;
        }
        tm.grow(t + 1, n);
    }

    /// Whether the last timed search can stand on `v` after `t` steps, free to fly to `w`.
    fn ready(&self, tm: &Timed, t: usize, v: u32, w: u32) -> bool {
        let n = self.graph.task_count();
        self.may_leave(tm.state[t * n + v as usize], v, w)
    }

    /// A route (arcs in order) of exactly `t` steps from the source of the last timed
    /// search to `v`, after which the UAV may fly to `next`; the lowest-numbered
    /// predecessor is taken at each step back.
    fn timed_route(&self, tm: &Timed, mut t: usize, mut v: u32, mut next: u32, out: &mut Vec<u32>) {
        out.clear();
        while t > 0 {
            let base = self.graph.arc_offset(v);
            let (l, u) = self
                .graph
                .arcs(v)
                .iter()
                .enumerate()
                .filter(|(_, a)| a.to != next || self.degree(v) == 1)
                .filter(|(_, a)| a.segments as usize <= t)
                .find(|(_, a)| self.ready(tm, t - a.segments as usize, a.to, v))
                .map(|(l, a)| (l, a.to))
                .expect("a timed state has a predecessor");
            out.push(self.rev[base + l]);
            t -= self.arc(self.rev[base + l]).segments as usize;
            next = v;
            v = u;
        }
        out.reverse();
    }

    /// The route (arcs in order) of the last search that ends with arc `a`.
    fn route(s: &Search, a: u32, out: &mut Vec<u32>) {
        out.clear();
        let mut cur = a;
        while cur != NONE {
            out.push(cur);
            cur = s.pred[cur as usize];
        }
        out.reverse();
    }

    /// Best arc into `v` of the last search, among those after which arc `then` may
    /// follow (any arc into `v` when `then` is `None`).
    fn best_into(&self, s: &Search, v: u32, then: Option<u32>) -> Option<(Cost, u32)> {
        let base = self.graph.arc_offset(v);
        (base..base + self.degree(v))
            .map(|b| self.rev[b])
            .filter(|&a| then.is_none_or(|t| self.follows(a, t)))
            .filter(|&a| s.dist[a as usize] != Cost::MAX)
            .map(|a| (s.dist[a as usize], a))
            .min()
    }
}

/// A way onto the walk: fly `route`, then follow the walk from position `pos`.
#[derive(Debug, Clone, Default)]
struct Entry {
    route: Vec<u32>,
    pos: usize,
}

/// The closed walk and the UAVs' entries and phases, computed once per problem.
#[derive(Debug)]
struct Tour<'a> {
    arcs: Arcs<'a>,
    /// Plain shortest steps between task nodes, row-major.
    steps: Vec<u64>,
    n: usize,
    /// The walk, as arcs; position p flies `walk[p]`.
    walk: Vec<u32>,
    /// Steps from the walk's start to position p.
    offset: Vec<u64>,
    /// Per position p: the node it stands on and the node it flies to next, or `LEAF`
    /// when the node is a dead end (which may turn back: any state lets it leave).
    stand: Vec<(u32, u32)>,
    /// The walk positions standing on each node: `positions[at_node[v]..at_node[v + 1]]`.
    at_node: Vec<u32>,
    positions: Vec<u32>,
    /// Steps of one round.
    period: u64,
    entries: Vec<Entry>,
    /// Target phase of each UAV, in steps.
    phase: Vec<f64>,
    /// S / M.
    gap: f64,
}

impl<'a> Tour<'a> {
    fn new(problem: &'a Problem) -> Self {
        let graph = &problem.graph;
        let arcs = Arcs::new(graph);
        let n = graph.task_count();
        // All-pairs shortest (steps, mm) by Floyd–Warshall.
        let mut d = vec![Cost::MAX; n * n];
        for i in 0..n {
            d[i * n + i] = 0;
        }
        for (a, &c) in arcs.cost.iter().enumerate() {
            let (i, j) = (arcs.from[a] as usize, arcs.to(a as u32) as usize);
            d[i * n + j] = d[i * n + j].min(c);
        }
        for k in 0..n {
            for i in 0..n {
                let dik = d[i * n + k];
                if dik == Cost::MAX {
                    continue;
                }
                for j in 0..n {
                    let dkj = d[k * n + j];
                    if dkj != Cost::MAX && dik + dkj < d[i * n + j] {
                        d[i * n + j] = dik + dkj;
                    }
                }
            }
        }
        let order = two_opt(
            &d,
            n,
            nearest_neighbour(&d, n, crate::replan::heading(problem, 0)),
        );
        let mut search = Search::default();
        let mut walk: Vec<u32> = Vec::new();
        let mut route = Vec::new();
        if n > 1 {
            let mut src = Source::Node(order[0]);
            for q in 1..=n {
                let target = order[q % n];
                let closing = q == n && !walk.is_empty();
                let then = if closing { Some(walk[0]) } else { None };
                // A plain shortest path never turns back inside; when its ends also suit
                // the taboo, it is the leg (the search below is the expensive case).
                let here = match src {
                    Source::Node(v) => v,
                    Source::Arc(a) => arcs.to(a),
                };
                plain_path(&arcs, &d, n, here, target, &mut route);
                let first_ok = match src {
                    Source::Node(_) => true,
                    Source::Arc(a) => arcs.follows(a, route[0]),
                };
                let last = *route.last().expect("distinct tour nodes");
                if first_ok && then.is_none_or(|w| arcs.follows(last, w)) {
                    walk.extend_from_slice(&route);
                    src = Source::Arc(last);
                    continue;
                }
                arcs.search(src, &mut search);
                let pick = arcs
                    .best_into(&search, target, then)
                    .or_else(|| arcs.best_into(&search, target, None));
                match pick {
                    Some((_, a)) => {
                        Arcs::route(&search, a, &mut route);
                        walk.extend_from_slice(&route);
                        src = Source::Arc(a);
                    }
                    None => {
                        // Unreachable under the taboo (not expected in a connected graph
                        // whose dead ends turn back; kept for safety): the plain path.
                        walk.extend_from_slice(&route);
                        src = Source::Arc(last);
                    }
                }
            }
        }
        let mut offset = Vec::with_capacity(walk.len());
        let mut total = 0u64;
        for &a in &walk {
            offset.push(total);
            total += arcs.arc(a).segments as u64;
        }
        let stand: Vec<(u32, u32)> = walk
            .iter()
            .map(|&a| {
                let v = arcs.from[a as usize];
                (
                    v,
                    if arcs.degree(v) == 1 {
                        LEAF
                    } else {
                        arcs.to(a)
                    },
                )
            })
            .collect();
        let mut at_node = vec![0u32; n + 1];
        for &(v, _) in &stand {
            at_node[v as usize + 1] += 1;
        }
        for v in 0..n {
            at_node[v + 1] += at_node[v];
        }
        let mut fill = at_node.clone();
        let mut positions = vec![0u32; stand.len()];
        for (p, &(v, _)) in stand.iter().enumerate() {
            positions[fill[v as usize] as usize] = p as u32;
            fill[v as usize] += 1;
        }
        let mut tour = Tour {
            stand,
            at_node,
            positions,
            arcs,
            steps: d.iter().map(|&c| steps(c)).collect(),
            n,
            walk,
            offset,
            period: total.max(1),
            entries: Vec::new(),
            phase: Vec::new(),
            gap: total.max(1) as f64 / problem.instance.uav_count() as f64,
        };
        // From a state, a UAV mid-edge is placed where that edge ends.
        let starts: Vec<u32> = (0..problem.instance.uav_count())
            .map(|m| crate::replan::heading(problem, m))
            .collect();
        tour.place(&starts);
        tour
    }

    /// Steps a timed search looks ahead: one round and two edges at the start; one gap
    /// S/M and two edges when re-joining (enough to shift a phase by up to a gap, and it
    /// bounds the search's memory, (steps + 1) · n per worker).
    fn lookahead(&self, rejoin: bool) -> usize {
        let longest = self.walk.iter().map(|&a| self.arcs.arc(a).segments).max();
        let span = if rejoin {
            (self.gap.ceil() as usize).min(self.period as usize)
        } else {
            self.period as usize
        };
        span + 2 * longest.unwrap_or(1) as usize
    }

    /// The ways onto the walk from `src`, reached at step `t0`, by the phase they give:
    /// `out[q]` = (steps, position) of the quickest way whose phase o_p - t0 - steps is
    /// q mod S (steps = u64::MAX where none). t0 > 0 is a re-join, with the shorter
    /// look-ahead. With `toward`, only the ways that can still be [`Tour::best`] towards
    /// that phase are sure to be there; returns the best.
    ///
    /// The search runs layer by layer (steps t = 0, 1, ...), and a slot, once filled,
    /// keeps its (t, p): a later layer has more steps. So it stops as soon as every phase
    /// has a way, or (with `toward`) once no later way can be the best
    /// ([`Tour::settled`]): the answer is the one of the whole look-ahead, exactly,
    /// without the layers no way needs.
    fn ways(
        &self,
        src: Source,
        t0: u64,
        toward: Option<f64>,
        tm: &mut Timed,
        out: &mut Vec<(u64, usize)>,
    ) -> Option<(f64, usize)> {
        let horizon = self.lookahead(t0 > 0);
        self.arcs.timed_start(src, horizon, tm);
        let sp = self.period;
        out.clear();
        out.resize(sp as usize, (u64::MAX, usize::MAX));
        let n = self.n;
        let mut filled = 0u64;
        let mut least = f64::INFINITY;
        for t in 0..=horizon {
            if filled == sp || toward.is_some_and(|target| self.settled(out, target, least, t)) {
                break;
            }
            self.arcs.timed_push(tm, t);
            let row = &tm.state[t * n..(t + 1) * n];
            // Phase of position p after t steps: (o_p - t0 - t) mod S.
            let shift = (t0 + t as u64) % sp;
            for &v in &tm.reached[t] {
                let st = row[v as usize];
                let at = self.at_node[v as usize] as usize..self.at_node[v as usize + 1] as usize;
                for &p in &self.positions[at] {
                    let p = p as usize;
                    // `Arcs::may_leave`, with a dead end's `next` never a state.
                    if st == self.stand[p].1 {
                        continue;
                    }
                    // (o_p + S - shift) mod S, both terms below S: no division.
                    let q = self.offset[p] + sp - shift;
                    let q = if q >= sp { q - sp } else { q };
                    let slot = &mut out[q as usize];
                    // Positions give distinct phases at one t, so the first way found for
                    // a phase is its quickest.
                    if slot.0 == u64::MAX {
                        *slot = (t as u64, p);
                        filled += 1;
                        if let Some(target) = toward {
                            least =
                                least.min(self.gap * self.circular(q as f64, target) + t as f64);
                        }
                    }
                }
            }
        }
        toward.and_then(|target| self.best(out, target))
    }

    /// Whether no way of `t` or more steps can be [`Tour::best`] towards `target` any more,
    /// given the least cost `least` among the ways found: such a way costs at least
    /// g · |phase error| + t, so only the phases within (least - t) / g of the target could
    /// still win (or tie), and they all have their quickest way already. The window is
    /// widened by a phase on each side, so rounding never stops a search too early.
    fn settled(&self, out: &[(u64, usize)], target: f64, least: f64, t: usize) -> bool {
        let r = (least - t as f64) / self.gap;
        if r < 0.0 {
            return true;
        }
        let sp = self.period as i64;
        if !r.is_finite() || 2.0 * r + 3.0 >= sp as f64 {
            return false;
        }
        let (lo, hi) = (
            (target - r).floor() as i64 - 1,
            (target + r).ceil() as i64 + 1,
        );
        (lo..=hi).all(|q| out[q.rem_euclid(sp) as usize].0 != u64::MAX)
    }

    /// The entry of way `(steps, p)` from the last `timed` search.
    fn entry(&self, (t, p): (u64, usize), tm: &mut Timed) -> Entry {
        self.arcs.timed_push(tm, t as usize);
        let mut route = Vec::new();
        let w = self.walk[p];
        self.arcs.timed_route(
            tm,
            t as usize,
            self.arcs.from[w as usize],
            self.arcs.to(w),
            &mut route,
        );
        Entry { route, pos: p }
    }

    fn circular(&self, a: f64, b: f64) -> f64 {
        let sp = self.period as f64;
        let x = (a - b).rem_euclid(sp);
        x.min(sp - x)
    }

    /// The best way towards phase `target`: least g · |phase error| + steps, g = S / M
    /// (a step of error is worth a transient of one gap), then the lower phase. Returns
    /// (cost, phase).
    fn best(&self, ways: &[(u64, usize)], target: f64) -> Option<(f64, usize)> {
        let weight = self.gap;
        ways.iter()
            .enumerate()
            .filter(|(_, w)| w.0 != u64::MAX)
            .map(|(q, w)| (weight * self.circular(q as f64, target) + w.0 as f64, q))
            .min_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)))
    }

    /// Chooses the UAVs' entries and phases (module docs, step 3).
    fn place(&mut self, starts: &[u32]) {
        let m = starts.len();
        let mut tm = Timed::default();
        let per: Vec<Vec<(u64, usize)>> = starts
            .iter()
            .map(|&st| {
                let mut w = Vec::new();
                self.ways(Source::Node(st), 0, None, &mut tm, &mut w);
                w
            })
            .collect();
        let gap = self.gap;
        let ranks: Vec<Vec<usize>> = if m <= 6 {
            permutations(m - 1)
        } else {
            vec![(0..m - 1).collect()]
        };
        // envelope[(u, r)][x]: the least cost of UAV u + 1 towards phase x + (r + 1) S/M,
        // for every integer x at once (a circular L1 distance transform, O(S)), so that
        // trying every anchor costs O(S · (M-1)! · M), not O(S²).
        let mut envelope: Vec<Option<Vec<f64>>> = vec![None; (m - 1) * (m - 1)];
        for perm in &ranks {
            for (u, &r) in perm.iter().enumerate() {
                let slot = &mut envelope[u * (m - 1) + r];
                if slot.is_none() {
                    let shift = (r + 1) as f64 * gap;
                    *slot = Some(distance_transform(&per[u + 1], gap, shift.fract()));
                }
            }
        }
        let sp = self.period as usize;
        let mut best: Option<(f64, usize, usize)> = None;
        for (q0, w0) in per[0].iter().enumerate() {
            if w0.0 == u64::MAX {
                continue;
            }
            for (pi, perm) in ranks.iter().enumerate() {
                let mut total = w0.0 as f64;
                for (u, &r) in perm.iter().enumerate() {
                    let shift = ((r + 1) as f64 * gap).floor() as usize;
                    let env = envelope[u * (m - 1) + r].as_ref().expect("filled above");
                    total += env[(q0 + shift) % sp];
                }
                if total.is_finite() && best.is_none_or(|b| total < b.0) {
                    best = Some((total, q0, pi));
                }
            }
        }
        let best = best.and_then(|(_, q0, pi)| {
            let anchor = q0 as f64;
            let mut choice = vec![q0];
            let mut phases = vec![anchor];
            for (u, &r) in ranks[pi].iter().enumerate() {
                let target = anchor + (r + 1) as f64 * gap;
                phases.push(target);
                choice.push(self.best(&per[u + 1], target)?.1);
            }
            Some(((), choice, phases))
        });
        let Some((_, choice, phases)) = best else {
            // No way onto the walk (a walk of one node): every UAV is left to the rules.
            self.phase = vec![0.0; m];
            self.entries = vec![Entry::default(); m];
            return;
        };
        self.phase = phases;
        let horizon = self.lookahead(false);
        self.entries = starts
            .iter()
            .zip(&choice)
            .enumerate()
            .map(|(u, (&st, &q))| {
                // The UAV's own search again, as far as its way, for its route.
                self.arcs.timed_start(Source::Node(st), horizon, &mut tm);
                self.entry(per[u][q], &mut tm)
            })
            .collect();
    }
}

/// For ways `ways[q]` = (steps t_q, _) on a circle of S = `ways.len()` phases:
/// `out[x]` = min over q of t_q + w · circular distance(q, x + δ), with 0 <= δ < 1,
/// infinite where no way exists. Two sweeps, each twice round the circle.
fn distance_transform(ways: &[(u64, usize)], w: f64, delta: f64) -> Vec<f64> {
    let sp = ways.len();
    let t = |q: usize| {
        let s = ways[q % sp].0;
        if s == u64::MAX {
            f64::INFINITY
        } else {
            s as f64
        }
    };
    let mut out = vec![f64::INFINITY; sp];
    // Ways at or behind x: distance x - q + δ.
    let mut run = f64::INFINITY;
    for x in 0..2 * sp {
        run = (run + w).min(t(x) + w * delta);
        out[x % sp] = out[x % sp].min(run);
    }
    // Ways ahead of x: distance q - x - δ = (q - x - 1) + (1 - δ).
    let mut run = f64::INFINITY;
    for x in (0..2 * sp).rev() {
        run = (run + w).min(t(x + 1) + w * (1.0 - delta));
        out[x % sp] = out[x % sp].min(run);
    }
    out
}

/// Nearest neighbour tour from `start` on the cost matrix `d`.
fn nearest_neighbour(d: &[Cost], n: usize, start: u32) -> Vec<u32> {
    let mut seen = vec![false; n];
    let mut out = Vec::with_capacity(n);
    let mut cur = start as usize;
    seen[cur] = true;
    out.push(start);
    for _ in 1..n {
        let next = (0..n)
            .filter(|&j| !seen[j])
            .min_by_key(|&j| (d[cur * n + j], j))
            .expect("an unseen node");
        seen[next] = true;
        out.push(next as u32);
        cur = next;
    }
    out
}

/// 2-opt on a closed tour (its first node stays first), until no exchange improves.
fn two_opt(d: &[Cost], n: usize, mut t: Vec<u32>) -> Vec<u32> {
    if n < 4 {
        return t;
    }
    let c = |a: u32, b: u32| d[a as usize * n + b as usize];
    for _pass in 0..(100 * n) {
        let mut improved = false;
        for i in 0..n - 2 {
            for j in i + 2..n {
                if i == 0 && j == n - 1 {
                    continue;
                }
                let (a, b, x, y) = (t[i], t[i + 1], t[j], t[(j + 1) % n]);
                if c(a, x).saturating_add(c(b, y)) < c(a, b).saturating_add(c(x, y)) {
                    t[i + 1..=j].reverse();
                    improved = true;
                }
            }
        }
        if !improved {
            break;
        }
    }
    t
}

/// The arcs of a plain (taboo-ignoring) shortest path from `u` to `v`, into `out`.
fn plain_path(arcs: &Arcs<'_>, d: &[Cost], n: usize, u: u32, v: u32, out: &mut Vec<u32>) {
    out.clear();
    let mut cur = u;
    while cur != v {
        let base = arcs.graph.arc_offset(cur);
        let (a, next) = arcs
            .graph
            .arcs(cur)
            .iter()
            .enumerate()
            .filter(|(_, a)| d[a.to as usize * n + v as usize] != Cost::MAX)
            .min_by_key(|(l, a)| {
                (
                    arcs.cost[base + l] + d[a.to as usize * n + v as usize],
                    a.to,
                )
            })
            .map(|(l, a)| ((base + l) as u32, a.to))
            .expect("a connected graph");
        out.push(a);
        cur = next;
    }
}

/// All orders of 0..k.
fn permutations(k: usize) -> Vec<Vec<usize>> {
    let mut out = Vec::new();
    let mut cur: Vec<usize> = (0..k).collect();
    fn go(i: usize, cur: &mut Vec<usize>, out: &mut Vec<Vec<usize>>) {
        if i == cur.len() {
            out.push(cur.clone());
            return;
        }
        for j in i..cur.len() {
            cur.swap(i, j);
            go(i + 1, cur, out);
            cur.swap(i, j);
        }
    }
    go(0, &mut cur, &mut out);
    out
}

/// Where each UAV is on its way.
#[derive(Debug, Clone, Default)]
struct Uav {
    entry: Entry,
    /// Arcs of `entry.route` flown so far.
    at: usize,
    /// Position on the walk once the route is flown.
    pos: usize,
    /// No way back onto the walk was found (kept trying at every decision).
    lost: bool,
}

/// The policy of `cyclic`.
#[derive(Debug)]
struct Follow<'a> {
    tour: &'a Tour<'a>,
    uavs: Vec<Uav>,
    timed: Timed,
    ways: Vec<(u64, usize)>,
    /// Rocking (see [`rocking`]): `(forward, back)` steps of one cycle.
    rock: Option<(u64, u64)>,
}

impl<'a> Follow<'a> {
    fn new(tour: &'a Tour<'a>) -> Self {
        Follow {
            tour,
            uavs: Vec::new(),
            timed: Timed::default(),
            ways: Vec::new(),
            rock: None,
        }
    }

    /// Whether a UAV deciding at 0-based step `step` flies the walk backwards.
    fn backward(&self, step: u32) -> bool {
        self.rock.is_some_and(|(f, b)| step as u64 % (f + b) >= f)
    }

    fn desired(&self, m: usize, step: u32) -> Option<u32> {
        let u = &self.uavs[m];
        let len = self.tour.walk.len();
        if u.lost || len == 0 {
            None
        } else if u.at < u.entry.route.len() {
            Some(u.entry.route[u.at])
        } else if self.backward(step) {
            // Back along the arc that led to this position, reversed.
            Some(self.tour.arcs.rev[self.tour.walk[(u.pos + len - 1) % len] as usize])
        } else {
            Some(self.tour.walk[u.pos])
        }
    }

    fn rejoin(&mut self, m: usize, src: Source, t: u64) {
        let tour = self.tour;
        let best = tour.ways(src, t, Some(tour.phase[m]), &mut self.timed, &mut self.ways);
        let u = &mut self.uavs[m];
        match best {
            Some((_, q)) => {
                u.entry = tour.entry(self.ways[q], &mut self.timed);
                u.at = 0;
                u.pos = u.entry.pos;
                u.lost = false;
            }
            None => u.lost = true,
        }
    }
}

impl Policy for Follow<'_> {
    fn selection(&self) -> Selection {
        Selection::Max
    }

    fn score(&mut self, d: &Decision<'_>, arc_index: usize, arc: &Arc) -> f64 {
        match self.desired(d.uav, d.step) {
            Some(w) if w as usize == arc_index => 1.0,
            Some(w) => {
                let goal = self.tour.arcs.to(w) as usize;
                let rest = self.tour.steps[arc.to as usize * self.tour.n + goal];
                0.5 / (1.0 + arc.segments as f64 + rest as f64)
            }
            None => 0.0,
        }
    }

    fn chosen(&mut self, d: &Decision<'_>, arc_index: usize, arc: &Arc) {
        let m = d.uav;
        if self.desired(m, d.step) == Some(arc_index as u32) {
            let len = self.tour.walk.len();
            let back = self.backward(d.step);
            let u = &mut self.uavs[m];
            if u.at < u.entry.route.len() {
                u.at += 1;
            } else if back {
                u.pos = (u.pos + len - 1) % len;
            } else {
                u.pos = (u.pos + 1) % len;
            }
        } else {
            self.rejoin(
                m,
                Source::Arc(arc_index as u32),
                d.step as u64 + arc.segments as u64,
            );
        }
    }

    fn taboo(&self) -> bool {
        // Rocking turns back at the node it stands on.
        self.rock.is_none()
    }

    fn reset(&mut self, uavs: usize) {
        self.uavs.resize_with(uavs, Uav::default);
        for (m, u) in self.uavs.iter_mut().enumerate() {
            let e = &self.tour.entries[m];
            u.entry.route.clone_from(&e.route);
            u.entry.pos = e.pos;
            u.at = 0;
            u.pos = e.pos;
            u.lost = false;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use omaco_graph::{EdgeInput, Node, Topology};
    use omaco_model::{CostSettings, Scenario, SolverTable};

    fn problem(edges: &[(usize, usize)], xy: &[(f64, f64)], starts: Vec<usize>) -> Problem {
        let nodes = xy
            .iter()
            .enumerate()
            .map(|(i, &(x, y))| Node {
                id: format!("{i}"),
                x,
                y,
            })
            .collect();
        let e: Vec<EdgeInput> = edges
            .iter()
            .map(|&(a, b)| EdgeInput { a, b, length: None })
            .collect();
        Scenario {
            name: "t".into(),
            topology: Topology::new(nodes, &e).unwrap(),
            complete: false,
            periods: vec![400.0; xy.len()],
            segment_length: 40.0,
            speed: 8.0,
            shared_start: false,
            starts,
            steps: 200,
            cost: CostSettings::default(),
            solver: SolverTable::default(),
        }
        .problem()
        .unwrap()
    }

    fn assert_closed_and_taboo_free(t: &Tour<'_>) {
        let l = t.walk.len();
        let mut seen = vec![false; t.n];
        for p in 0..l {
            let (a, b) = (t.walk[p], t.walk[(p + 1) % l]);
            assert!(t.arcs.follows(a, b), "walk breaks at {p}");
            seen[t.arcs.from[a as usize] as usize] = true;
        }
        assert!(seen.iter().all(|&s| s), "walk misses a node");
    }

    /// A star with a tail: 0 - 1, 0 - 2, 0 - 3 - 4.
    fn star_with_tail(starts: Vec<usize>) -> Problem {
        problem(
            &[(0, 1), (0, 2), (0, 3), (3, 4)],
            &[
                (0.0, 0.0),
                (200.0, 0.0),
                (0.0, 200.0),
                (-200.0, 0.0),
                (-400.0, 0.0),
            ],
            starts,
        )
    }

    #[test]
    fn a_tree_walk_turns_back_only_at_leaves() {
        let p = star_with_tail(vec![0]);
        let t = Tour::new(&p);
        assert_closed_and_taboo_free(&t);
    }

    /// A ring of six nodes 300 m from the centre, two UAVs on opposite sides.
    fn ring6() -> Problem {
        let xy: Vec<(f64, f64)> = (0..6)
            .map(|i| {
                let a = i as f64 * std::f64::consts::TAU / 6.0;
                (300.0 * a.cos(), 300.0 * a.sin())
            })
            .collect();
        let edges: Vec<(usize, usize)> = (0..6).map(|i| (i, (i + 1) % 6)).collect();
        problem(&edges, &xy, vec![0, 3])
    }

    #[test]
    fn a_ring_walk_goes_round_once() {
        let p = ring6();
        let t = Tour::new(&p);
        assert_closed_and_taboo_free(&t);
        assert_eq!(t.walk.len(), 6);
        // Two UAVs on opposite sides of a ring are already half a round apart.
        assert!(t.entries.iter().all(|e| e.route.is_empty()));
        let diff = t.circular(t.phase[0], t.phase[1]);
        assert!((diff - t.period as f64 / 2.0).abs() < 1e-9);
    }

    #[test]
    fn rocking_walks_turn_back_keep_every_period_and_are_not_periodic() {
        let p = ring6();
        let mut b = crate::rules::Builder::new(&p);
        let mut rng = crate::rng::stream(1, 0, 0);
        // Round and round: every period but the first is the same.
        let tour = Tour::new(&p);
        let plain = b.build(&p, &mut Follow::new(&tour), false, &mut rng);
        assert!(plain.min_entropy <= 2f64.ln() + 1e-12, "{plain:?}");
        let mut seen = Vec::new();
        rocking(
            &p,
            &[(32, 8), (40, 8), (64, 16)],
            &mut rng,
            &mut b,
            |b, costs, cycle| {
                if cycle.is_none() {
                    assert_eq!(costs.j1, plain.j1);
                    return;
                }
                let plan = omaco_model::Plan::new(
                    b.flat_paths()
                        .chunks(p.instance.horizon)
                        .map(<[u32]>::to_vec)
                        .collect(),
                );
                assert!(omaco_model::check(&p.instance, &plan).is_feasible());
                let turns = plan
                    .paths
                    .iter()
                    .map(|q| {
                        let t: Vec<u32> =
                            q.iter().copied().filter(|&v| p.graph.is_task(v)).collect();
                        t.windows(3).filter(|w| w[0] == w[2]).count()
                    })
                    .sum::<usize>();
                seen.push((costs, turns));
            },
        );
        assert_eq!(seen.len(), 3);
        assert!(seen.iter().all(|(_, turns)| *turns > 0));
        assert!(
            seen.iter()
                .any(|(c, _)| c.j1 == 0.0 && c.min_entropy > plain.min_entropy + 0.1),
            "{seen:?}"
        );
    }

    /// The ways of the whole look-ahead, as first written: every layer of the timed
    /// search, then every walk position at every step.
    fn ways_reference(tour: &Tour<'_>, src: Source, t0: u64) -> Vec<(u64, usize)> {
        let arcs = &tour.arcs;
        let n = tour.n;
        let horizon = tour.lookahead(t0 > 0);
        // The timed search in one sweep over every layer and node.
        let mut tm = Timed {
            state: vec![NONE; (horizon + 1) * n],
            horizon,
            ..Timed::default()
        };
        match src {
            Source::Node(v) => tm.state[v as usize] = MANY,
            Source::Arc(a) => tm.state[arcs.to(a) as usize] = arcs.from[a as usize],
        }
        for t in 0..=horizon {
            for v in 0..n {
                let st = tm.state[t * n + v];
                if st == NONE {
                    continue;
                }
                for arc in arcs.graph.arcs(v as u32) {
                    let t2 = t + arc.segments as usize;
                    if t2 > horizon || !arcs.may_leave(st, v as u32, arc.to) {
                        continue;
                    }
                    let slot = &mut tm.state[t2 * n + arc.to as usize];
                    if *slot == NONE {
                        *slot = v as u32;
                    } else if *slot != v as u32 {
                        *slot = MANY;
                    }
                }
            }
        }
        let sp = tour.period;
        let mut out = vec![(u64::MAX, usize::MAX); sp as usize];
        for (p, &w) in tour.walk.iter().enumerate() {
            let (v, next) = (tour.arcs.from[w as usize], tour.arcs.to(w));
            for t in 0..=horizon {
                if tour.arcs.ready(&tm, t, v, next) {
                    let t = t as u64;
                    let q = (tour.offset[p] + sp * (t0 + t + 1).div_ceil(sp) - t0 - t) % sp;
                    let slot = &mut out[q as usize];
                    if (t, p) < *slot {
                        *slot = (t, p);
                    }
                }
            }
        }
        out
    }

    #[test]
    fn ways_stop_early_with_the_answer_of_the_whole_lookahead() {
        // A ring (no phase is reachable at every step: the search runs to its horizon), a
        // tree with dead ends and a denser site.
        let tree = star_with_tail(vec![0, 4]);
        let xy: Vec<(f64, f64)> = (0..9)
            .map(|i| {
                (
                    (i % 3) as f64 * 230.0 + (i * 17 % 7) as f64 * 20.0,
                    (i / 3) as f64 * 260.0,
                )
            })
            .collect();
        let mut edges = vec![];
        for i in 0..9 {
            if i % 3 < 2 {
                edges.push((i, i + 1));
            }
            if i < 6 {
                edges.push((i, i + 3));
            }
        }
        edges.push((0, 4));
        let grid = problem(&edges, &xy, vec![0, 8, 4]);
        for p in [ring6(), tree, grid] {
            let tour = Tour::new(&p);
            let mut tm = Timed::default();
            let mut out = Vec::new();
            let n = p.graph.task_count() as u32;
            let sources = (0..n)
                .map(Source::Node)
                .chain((0..p.graph.arc_count() as u32).map(Source::Arc));
            for src in sources {
                for t0 in [0, 1, 7, tour.period + 3] {
                    let want = ways_reference(&tour, src, t0);
                    // Every phase, without a target.
                    tour.ways(src, t0, None, &mut tm, &mut out);
                    assert_eq!(out, want, "{src:?} t0 {t0}");
                    // Towards each phase: the same best way as over the whole table.
                    for target in [0.0, 0.5, tour.gap, tour.period as f64 - 0.25] {
                        let got = tour.ways(src, t0, Some(target), &mut tm, &mut out);
                        assert_eq!(got, tour.best(&want, target), "{src:?} t0 {t0} {target}");
                        if let Some((_, q)) = got {
                            // Its route is a real one: taboo-free, `t` steps long.
                            let e = tour.entry(out[q], &mut tm);
                            let steps: u64 = e
                                .route
                                .iter()
                                .map(|&a| tour.arcs.arc(a).segments as u64)
                                .sum();
                            assert_eq!(steps, out[q].0);
                        }
                    }
                }
            }
        }
    }

    #[test]
    fn distance_transform_is_the_brute_force_minimum() {
        let ways: Vec<(u64, usize)> = [5u64, u64::MAX, 0, 9, u64::MAX, 3, 14]
            .iter()
            .map(|&t| (t, 0))
            .collect();
        let sp = ways.len() as f64;
        for (w, delta) in [(2.5, 0.0), (1.0, 0.25), (7.0, 0.75)] {
            let got = distance_transform(&ways, w, delta);
            for (x, g) in got.iter().enumerate() {
                let want = ways
                    .iter()
                    .enumerate()
                    .filter(|(_, wq)| wq.0 != u64::MAX)
                    .map(|(q, wq)| {
                        let d = (q as f64 - x as f64 - delta).rem_euclid(sp);
                        wq.0 as f64 + w * d.min(sp - d)
                    })
                    .fold(f64::INFINITY, f64::min);
                assert!((g - want).abs() < 1e-9, "x {x}: {g} vs {want}");
            }
        }
    }
}
