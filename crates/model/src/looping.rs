//! Loop plans (`[horizon] mode = "loop"`, `docs/operations.md`): when can a UAV be back at
//! its start after exactly r more steps?
//!
//! A UAV on task node u with r steps left can be home at S exactly then iff a walk of G
//! from u to S has length r in segments (turning back at task nodes is allowed by (6)).
//! [`Homeward`] answers that for every u and r in O(1) after a small dynamic programme:
//! every closed walk's length is a sum of reduced lengths d(a) + s_ab - d(b) (d: distance
//! to S, which telescopes), so the lengths of walks u -> S are d(u) plus multiples of g,
//! the gcd of the reduced lengths, and from some r on every such length is reachable. The
//! table holds r up to the first window of `max segments` steps in which every length of
//! the right residue is reachable; past it the residue alone decides (induction: each
//! node has an arc whose rest falls into the window with the right residue).

/// The arcs of `g` between task nodes as `(to, segments)`, per task node: the graph
/// [`Homeward`] and [`closed_walk`] read.
pub fn task_arcs(g: &omaco_graph::Discretised) -> Vec<Vec<(usize, u64)>> {
    (0..g.task_count() as u32)
        .map(|i| {
            g.arcs(i)
                .iter()
                .map(|a| (a.to as usize, a.segments as u64))
                .collect()
        })
        .collect()
}

/// Exact-length reachability of one start S.
#[derive(Debug, Clone)]
pub struct Homeward {
    n: usize,
    /// `table[r * n + u]`: S is reachable from u in exactly r segments, r <= `bound`.
    table: Vec<bool>,
    bound: usize,
    /// Whether the table ended in a full window (past it the residue rule holds) rather
    /// than at the limit (past it nothing is known and nothing is claimed).
    stable: bool,
    /// g, the gcd of every closed walk's length (0 when the graph has no edge).
    period: u64,
    /// d(u) mod g, d the shortest distance in segments from u to S.
    residue: Vec<u64>,
}

impl Homeward {
    /// For start `start` of a graph of `n` task nodes whose `arcs[u]` are (v, segments),
    /// with a table no longer than `limit` steps (r past `limit` is never asked; the
    /// residue rule answers it anyway).
    pub fn new(arcs: &[Vec<(usize, u64)>], start: usize, limit: usize) -> Self {
        let n = arcs.len();
        let dist = distances(arcs, start);
        let mut g = 0u64;
        let mut max_s = 1u64;
        for (u, out) in arcs.iter().enumerate() {
            for &(v, s) in out {
                max_s = max_s.max(s);
                if dist[u] == u64::MAX || dist[v] == u64::MAX {
                    continue;
                }
                // d(u) + s - d(v) >= 0 (triangle inequality).
                g = gcd(g, dist[u] + s - dist[v]);
            }
        }
        let residue = dist
            .iter()
            .map(|&d| if g == 0 || d == u64::MAX { 0 } else { d % g })
            .collect();
        let mut h = Homeward {
            n,
            table: Vec::new(),
            bound: 0,
            stable: false,
            period: g,
            residue,
        };
        let window = max_s as usize;
        let mut settled = 0usize;
        let mut r = 0usize;
        loop {
            let row: Vec<bool> = (0..n)
                .map(|u| {
                    if r == 0 {
                        return u == start;
                    }
                    arcs[u].iter().any(|&(v, s)| {
                        let s = s as usize;
                        s <= r && h.table[(r - s) * n + v]
                    })
                })
                .collect();
            let full = g > 0
                && (0..n).all(|u| {
                    dist[u] == u64::MAX || !(r as u64 + h.residue[u]).is_multiple_of(g) || row[u]
                });
            h.table.extend_from_slice(&row);
            h.bound = r;
            settled = if full { settled + 1 } else { 0 };
            if settled >= window {
                h.stable = true;
                break;
            }
            if r >= limit {
                break;
            }
            r += 1;
        }
        h
    }

    /// Whether S is reachable from task node `u` in exactly `r` segments.
    #[inline]
    pub fn reachable(&self, u: usize, r: usize) -> bool {
        if r <= self.bound {
            return self.table[r * self.n + u];
        }
        self.stable && self.period > 0 && (r as u64 + self.residue[u]).is_multiple_of(self.period)
    }

    /// The longest r the table holds: past it, every decision keeps home reachable when
    /// the lap's length is right (a multiple of [`Homeward::period`]).
    pub fn bound(&self) -> usize {
        self.bound
    }

    /// g: every closed walk from S has a length that is a multiple of it.
    pub fn period(&self) -> u64 {
        self.period
    }
}

/// Why a loop of K steps cannot be flown from a start.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum NoLoop {
    /// Every closed walk from the start has a length that is a multiple of `period`.
    Period { period: u64 },
    /// No closed walk takes exactly `steps` steps (too few, or a gap of the lengths); the
    /// next length that one takes is `next`, when known.
    Length { steps: usize, next: Option<usize> },
}

impl std::fmt::Display for NoLoop {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            NoLoop::Period { period } => write!(
                f,
                "every closed walk from it is a multiple of {period} steps long; make the steps a \
                 multiple of {period}"
            ),
            NoLoop::Length {
                steps,
                next: Some(next),
            } => write!(
                f,
                "no closed walk from it takes exactly {steps} steps; the next length one takes is \
                 {next} steps"
            ),
            NoLoop::Length { steps, next: None } => {
                write!(f, "no closed walk from it takes exactly {steps} steps")
            }
        }
    }
}

/// Whether a closed walk of exactly `steps` segments leaves `start` and comes back.
pub fn closed_walk(arcs: &[Vec<(usize, u64)>], start: usize, steps: usize) -> Result<(), NoLoop> {
    // Going there and back along the shortest edge is a closed walk: the table reaches it.
    let back_and_forth = arcs
        .get(start)
        .and_then(|out| out.iter().map(|&(_, s)| 2 * s as usize).min())
        .unwrap_or(0);
    // Twice the steps: room for the next length that works, where the table is not stable.
    let h = Homeward::new(arcs, start, steps.saturating_mul(2).max(back_and_forth));
    if h.reachable(start, steps) {
        return Ok(());
    }
    let g = h.period();
    if g > 1 && !(steps as u64).is_multiple_of(g) {
        return Err(NoLoop::Period { period: g });
    }
    // Past a stable table every length of the residue is reachable: the search ends.
    let last = h.bound() + if h.stable { g.max(1) as usize } else { 0 };
    let next = (steps + 1..=last).find(|&r| h.reachable(start, r));
    Err(NoLoop::Length { steps, next })
}

fn gcd(a: u64, b: u64) -> u64 {
    if b == 0 { a } else { gcd(b, a % b) }
}

/// Shortest distances in segments from `start` (undirected arcs).
fn distances(arcs: &[Vec<(usize, u64)>], start: usize) -> Vec<u64> {
    let n = arcs.len();
    let mut dist = vec![u64::MAX; n];
    if start >= n {
        return dist;
    }
    let mut heap = std::collections::BinaryHeap::new();
    dist[start] = 0;
    heap.push(std::cmp::Reverse((0u64, start)));
    while let Some(std::cmp::Reverse((d, v))) = heap.pop() {
        if d > dist[v] {
            continue;
        }
        for &(w, s) in &arcs[v] {
            let nd = d.saturating_add(s);
            if nd < dist[w] {
                dist[w] = nd;
                heap.push(std::cmp::Reverse((nd, w)));
            }
        }
    }
    dist
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Brute force: positions reachable after exactly r segments, walking from S.
    fn brute(arcs: &[Vec<(usize, u64)>], start: usize, u: usize, r: usize) -> bool {
        // reach[t][v]: from v, S in exactly t.
        let n = arcs.len();
        let mut reach = vec![vec![false; n]; r + 1];
        reach[0][start] = true;
        for t in 1..=r {
            for v in 0..n {
                reach[t][v] = arcs[v]
                    .iter()
                    .any(|&(w, s)| s as usize <= t && reach[t - s as usize][w]);
            }
        }
        reach[r][u]
    }

    fn undirected(n: usize, edges: &[(usize, usize, u64)]) -> Vec<Vec<(usize, u64)>> {
        let mut a = vec![Vec::new(); n];
        for &(u, v, s) in edges {
            a[u].push((v, s));
            a[v].push((u, s));
        }
        a
    }

    #[test]
    fn the_table_and_the_residue_rule_agree_with_brute_force() {
        let graphs = [
            // A square of unit segments: bipartite, g = 2.
            undirected(4, &[(0, 1, 1), (1, 2, 1), (2, 3, 1), (3, 0, 1)]),
            // A triangle with lengths 2, 3, 4 and a tail of 3: g = 1 late.
            undirected(4, &[(0, 1, 2), (1, 2, 3), (2, 0, 4), (2, 3, 3)]),
            // A path of even lengths: g = 4.
            undirected(3, &[(0, 1, 2), (1, 2, 4)]),
        ];
        for a in &graphs {
            for s in 0..a.len() {
                let h = Homeward::new(a, s, 1000);
                for u in 0..a.len() {
                    for r in 0..60 {
                        assert_eq!(h.reachable(u, r), brute(a, s, u, r), "s {s} u {u} r {r}");
                    }
                }
            }
        }
        let square = &graphs[0];
        assert_eq!(Homeward::new(square, 0, 100).period(), 2);
        assert_eq!(closed_walk(square, 0, 7), Err(NoLoop::Period { period: 2 }));
        assert_eq!(closed_walk(square, 0, 8), Ok(()));
        assert_eq!(
            closed_walk(&graphs[2], 0, 2),
            Err(NoLoop::Period { period: 4 })
        );
        // From node 0 of the triangle: 4 (0-1-0), 8, 9, 10, ... but neither 3 nor 5.
        assert_eq!(
            closed_walk(&graphs[1], 0, 3),
            Err(NoLoop::Length {
                steps: 3,
                next: Some(4)
            })
        );
        assert_eq!(
            closed_walk(&graphs[1], 0, 5),
            Err(NoLoop::Length {
                steps: 5,
                next: Some(8)
            })
        );
        assert_eq!(closed_walk(&graphs[1], 0, 4), Ok(()));
    }
}
