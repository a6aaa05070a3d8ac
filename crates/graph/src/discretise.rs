//! Discretisation (paper section 2.2, `model.md`): every edge of G is cut into
//! s = max(1, round(d / δ)) equal segments; the s - 1 inner points are virtual nodes.
//!
//! Node numbering of the generalised graph V' = V ∪ U: task nodes keep their indices
//! 0..N; the virtual nodes of edge e follow in edge order, from its end `a` towards `b`.

use crate::{Error, Topology};

/// Compact undirected adjacency (CSR) of a graph with nodes 0..n.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Adjacency {
    offsets: Vec<u32>,
    targets: Vec<u32>,
}

impl Adjacency {
    /// Builds the adjacency from undirected pairs; repeated pairs are kept once.
    /// Pairs must name nodes below `n` and not be loops (callers validate first).
    pub fn from_edges(n: usize, edges: &[(u32, u32)]) -> Self {
        let mut deg = vec![0u32; n + 1];
        for &(a, b) in edges {
            deg[a as usize] += 1;
            deg[b as usize] += 1;
        }
        let mut offsets = vec![0u32; n + 1];
        for i in 0..n {
            offsets[i + 1] = offsets[i] + deg[i];
        }
        let mut fill = offsets.clone();
        let mut targets = vec![0u32; offsets[n] as usize];
        for &(a, b) in edges {
            targets[fill[a as usize] as usize] = b;
            fill[a as usize] += 1;
            targets[fill[b as usize] as usize] = a;
            fill[b as usize] += 1;
        }
        // Sorted rows make `contains` a binary search and the layout canonical.
        let mut out_targets = Vec::with_capacity(targets.len());
        let mut out_offsets = vec![0u32; n + 1];
        for i in 0..n {
            let row = &mut targets[offsets[i] as usize..offsets[i + 1] as usize];
            row.sort_unstable();
            let start = out_targets.len();
            for &t in row.iter() {
                if out_targets.len() == start || *out_targets.last().unwrap() != t {
                    out_targets.push(t);
                }
            }
            out_offsets[i + 1] = out_targets.len() as u32;
        }
        Adjacency {
            offsets: out_offsets,
            targets: out_targets,
        }
    }

    pub fn node_count(&self) -> usize {
        self.offsets.len() - 1
    }

    /// Neighbours of `v`, sorted.
    #[inline]
    pub fn neighbours(&self, v: u32) -> &[u32] {
        &self.targets[self.offsets[v as usize] as usize..self.offsets[v as usize + 1] as usize]
    }

    #[inline]
    pub fn contains(&self, a: u32, b: u32) -> bool {
        (a as usize) < self.node_count() && self.neighbours(a).binary_search(&b).is_ok()
    }

    /// Each undirected pair once, as (smaller, larger), in order.
    pub fn pairs(&self) -> Vec<(u32, u32)> {
        let mut out = Vec::with_capacity(self.targets.len() / 2);
        for a in 0..self.node_count() as u32 {
            for &b in self.neighbours(a) {
                if a < b {
                    out.push((a, b));
                }
            }
        }
        out
    }
}

/// One edge of G after discretisation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DiscreteEdge {
    pub a: u32,
    pub b: u32,
    /// Length in metres.
    pub length: f64,
    /// Number of segments s >= 1; flying the edge takes this many steps.
    pub segments: u32,
    /// Index of the first virtual node (next to `a`); the edge has `segments - 1` of them.
    pub first_virtual: u32,
}

impl DiscreteEdge {
    /// The generalised node `offset` segments along the edge from end `from`
    /// (`offset` 0 is `from`, `segments` is the other end).
    #[inline]
    pub fn node_at(&self, from: u32, offset: u32) -> u32 {
        debug_assert!(offset <= self.segments && (from == self.a || from == self.b));
        if offset == 0 {
            from
        } else if offset == self.segments {
            self.other(from)
        } else if from == self.a {
            self.first_virtual + offset - 1
        } else {
            self.first_virtual + (self.segments - offset) - 1
        }
    }

    #[inline]
    pub fn other(&self, end: u32) -> u32 {
        if end == self.a { self.b } else { self.a }
    }
}

/// A move a UAV standing on a task node can decide: fly edge `edge` to task node `to`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Arc {
    pub to: u32,
    pub edge: u32,
    pub length: f64,
    pub segments: u32,
}

/// The generalised graph V' with positions, its CSR adjacency, and for each task node its
/// task neighbours (the decisions of the planners).
#[derive(Debug, Clone)]
pub struct Discretised {
    task_count: usize,
    segment_length: f64,
    positions: Vec<[f64; 2]>,
    adjacency: Adjacency,
    edges: Vec<DiscreteEdge>,
    arc_offsets: Vec<u32>,
    arcs: Vec<Arc>,
    virtual_edge: Vec<u32>,
}

/// s = max(1, round(d / δ)).
pub fn segment_count(length: f64, segment_length: f64) -> u64 {
    ((length / segment_length).round() as u64).max(1)
}

impl Discretised {
    /// Cuts every edge of `topology` into equal segments of about `segment_length` metres.
    pub fn new(topology: &Topology, segment_length: f64) -> Result<Self, Error> {
        if !(segment_length.is_finite() && segment_length > 0.0) {
            return Err(Error::BadSegmentLength(segment_length));
        }
        let n = topology.node_count();
        let mut positions: Vec<[f64; 2]> = topology.nodes().iter().map(|v| [v.x, v.y]).collect();
        let mut edges = Vec::with_capacity(topology.edges().len());
        let mut pairs = Vec::new();
        let mut virtual_edge = Vec::new();
        let mut next = n as u64;
        for (ei, e) in topology.edges().iter().enumerate() {
            let s = segment_count(e.length, segment_length);
            if next + s > u32::MAX as u64 / 2 {
                return Err(Error::TooManySegments {
                    segment_length,
                    total: next + s,
                });
            }
            let s = s as u32;
            let first = next as u32;
            let (pa, pb) = (positions[e.a], positions[e.b]);
            for t in 1..s {
                let f = t as f64 / s as f64;
                positions.push([pa[0] + f * (pb[0] - pa[0]), pa[1] + f * (pb[1] - pa[1])]);
                virtual_edge.push(ei as u32);
            }
            let de = DiscreteEdge {
                a: e.a as u32,
                b: e.b as u32,
                length: e.length,
                segments: s,
                first_virtual: first,
            };
            let mut prev = de.a;
            for t in 1..=s {
                let cur = de.node_at(de.a, t);
                pairs.push((prev, cur));
                prev = cur;
            }
            edges.push(de);
            next += (s - 1) as u64;
        }
        let total = next as usize;
        let adjacency = Adjacency::from_edges(total, &pairs);
        let mut per_node: Vec<Vec<Arc>> = vec![Vec::new(); n];
        for (ei, e) in edges.iter().enumerate() {
            for (from, to) in [(e.a, e.b), (e.b, e.a)] {
                per_node[from as usize].push(Arc {
                    to,
                    edge: ei as u32,
                    length: e.length,
                    segments: e.segments,
                });
            }
        }
        let mut arc_offsets = Vec::with_capacity(n + 1);
        let mut arcs = Vec::with_capacity(edges.len() * 2);
        arc_offsets.push(0);
        for mut row in per_node {
            row.sort_by_key(|a| a.to);
            arcs.extend(row);
            arc_offsets.push(arcs.len() as u32);
        }
        Ok(Discretised {
            task_count: n,
            segment_length,
            positions,
            adjacency,
            edges,
            arc_offsets,
            arcs,
            virtual_edge,
        })
    }

    /// |V|: task nodes are 0..task_count.
    pub fn task_count(&self) -> usize {
        self.task_count
    }

    /// |V'| = |V| + |U|.
    pub fn node_count(&self) -> usize {
        self.positions.len()
    }

    pub fn segment_length(&self) -> f64 {
        self.segment_length
    }

    #[inline]
    pub fn is_task(&self, v: u32) -> bool {
        (v as usize) < self.task_count
    }

    pub fn position(&self, v: u32) -> [f64; 2] {
        self.positions[v as usize]
    }

    pub fn positions(&self) -> &[[f64; 2]] {
        &self.positions
    }

    /// CSR adjacency of the generalised graph.
    pub fn adjacency(&self) -> &Adjacency {
        &self.adjacency
    }

    /// The discretised edges of G, in the topology's edge order.
    pub fn edges(&self) -> &[DiscreteEdge] {
        &self.edges
    }

    #[inline]
    pub fn edge(&self, e: u32) -> &DiscreteEdge {
        &self.edges[e as usize]
    }

    /// The edge a virtual node lies on.
    pub fn edge_of_virtual(&self, v: u32) -> Option<u32> {
        (v as usize)
            .checked_sub(self.task_count)
            .map(|i| self.virtual_edge[i])
    }

    /// Task neighbours of task node `i`, sorted by target (in a [`Discretised::renumbered`]
    /// copy: in the order of the original's).
    #[inline]
    pub fn arcs(&self, i: u32) -> &[Arc] {
        &self.arcs[self.arc_offsets[i as usize] as usize..self.arc_offsets[i as usize + 1] as usize]
    }

    /// Index of the first arc of task node `i` in the flat arc list (for per-arc tables).
    #[inline]
    pub fn arc_offset(&self, i: u32) -> usize {
        self.arc_offsets[i as usize] as usize
    }

    /// The harmonic mean of the steps (segments) of the arcs, 1 for a graph without arcs:
    /// fewer than a UAV picking its arcs at random flies between two task nodes (their
    /// arithmetic mean), about what planners that prefer short arcs fly (8.6 against the
    /// 8.9 of an `omaco` plan on the largest scale case). For estimates of the visits.
    pub fn mean_arc_steps(&self) -> f64 {
        let (mut arcs, mut rate) = (0.0, 0.0);
        for i in 0..self.task_count() as u32 {
            for a in self.arcs(i) {
                arcs += 1.0;
                rate += 1.0 / f64::from(a.segments.max(1));
            }
        }
        if rate > 0.0 { arcs / rate } else { 1.0 }
    }

    /// Total number of arcs (2 per edge of G).
    pub fn arc_count(&self) -> usize {
        self.arcs.len()
    }

    /// The same graph with task node `i` numbered `new_of[i]` (a permutation of
    /// 0..task_count): the edges keep their order and ends (`a`, `b`), so the virtual
    /// nodes keep their numbers, and each node keeps its arcs in the original's order,
    /// targets renumbered. A construction that reads arcs by their position at a node
    /// then takes the same decisions on either graph. `None` if `new_of` is no such
    /// permutation.
    pub fn renumbered(&self, new_of: &[u32]) -> Option<Discretised> {
        let n = self.task_count;
        if new_of.len() != n {
            return None;
        }
        let mut old_of = vec![u32::MAX; n];
        for (old, &new) in new_of.iter().enumerate() {
            let slot = old_of.get_mut(new as usize)?;
            if *slot != u32::MAX {
                return None;
            }
            *slot = old as u32;
        }
        let map = |v: u32| {
            if (v as usize) < n {
                new_of[v as usize]
            } else {
                v
            }
        };
        let mut positions = self.positions.clone();
        for (old, &new) in new_of.iter().enumerate() {
            positions[new as usize] = self.positions[old];
        }
        let edges = self
            .edges
            .iter()
            .map(|e| DiscreteEdge {
                a: map(e.a),
                b: map(e.b),
                ..*e
            })
            .collect();
        let mut arc_offsets = Vec::with_capacity(n + 1);
        let mut arcs = Vec::with_capacity(self.arcs.len());
        arc_offsets.push(0);
        for &old in &old_of {
            arcs.extend(self.arcs(old).iter().map(|a| Arc {
                to: map(a.to),
                ..*a
            }));
            arc_offsets.push(arcs.len() as u32);
        }
        let pairs: Vec<(u32, u32)> = (self.adjacency.pairs().into_iter())
            .map(|(a, b)| (map(a), map(b)))
            .collect();
        Some(Discretised {
            task_count: n,
            segment_length: self.segment_length,
            adjacency: Adjacency::from_edges(positions.len(), &pairs),
            positions,
            edges,
            arc_offsets,
            arcs,
            virtual_edge: self.virtual_edge.clone(),
        })
    }

    /// A numbering of the task nodes (`new_of[i]` for node i) that keeps nodes close in
    /// the plane close in number: their order along a Hilbert curve over the bounding
    /// box (ties by index). Neighbours then share cache lines in per-node tables, which
    /// on a large site a construction reads at random otherwise.
    pub fn locality_order(&self) -> Vec<u32> {
        let n = self.task_count;
        let task = &self.positions[..n];
        let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
        for p in task {
            for d in 0..2 {
                lo[d] = lo[d].min(p[d]);
                hi[d] = hi[d].max(p[d]);
            }
        }
        const SIDE: u32 = 1 << 16;
        let cell = |p: &[f64; 2], d: usize| {
            let span = hi[d] - lo[d];
            if span > 0.0 {
                (((p[d] - lo[d]) / span) * f64::from(SIDE - 1)) as u32
            } else {
                0
            }
        };
        let mut by_curve: Vec<(u64, u32)> = task
            .iter()
            .enumerate()
            .map(|(i, p)| (hilbert(cell(p, 0), cell(p, 1), SIDE), i as u32))
            .collect();
        by_curve.sort_unstable();
        let mut new_of = vec![0u32; n];
        for (new, &(_, old)) in by_curve.iter().enumerate() {
            new_of[old as usize] = new as u32;
        }
        new_of
    }
}

/// The distance along the Hilbert curve of `side` × `side` cells (a power of two) of
/// cell (x, y).
fn hilbert(mut x: u32, mut y: u32, side: u32) -> u64 {
    let mut d = 0u64;
    let mut s = side / 2;
    while s > 0 {
        let rx = u32::from(x & s != 0);
        let ry = u32::from(y & s != 0);
        d += u64::from(s) * u64::from(s) * u64::from((3 * rx) ^ ry);
        if ry == 0 {
            if rx == 1 {
                x = side - 1 - x;
                y = side - 1 - y;
            }
            std::mem::swap(&mut x, &mut y);
        }
        s /= 2;
    }
    d
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{EdgeInput, Node};

    fn line() -> Topology {
        let nodes = vec![
            Node {
                id: "a".into(),
                x: 0.0,
                y: 0.0,
            },
            Node {
                id: "b".into(),
                x: 100.0,
                y: 0.0,
            },
            Node {
                id: "c".into(),
                x: 100.0,
                y: 30.0,
            },
        ];
        let e = |a, b| EdgeInput { a, b, length: None };
        Topology::new(nodes, &[e(0, 1), e(1, 2)]).unwrap()
    }

    #[test]
    fn segments_round_and_never_vanish() {
        let d = Discretised::new(&line(), 40.0).unwrap();
        // 100 / 40 = 2.5 rounds to 3; 30 / 40 rounds to 1 but at least 1.
        assert_eq!(d.edges()[0].segments, 3);
        assert_eq!(d.edges()[1].segments, 1);
        assert_eq!(d.node_count(), 3 + 2);
        assert!((d.position(3)[0] - 100.0 / 3.0).abs() < 1e-12);
        assert!(d.adjacency().contains(0, 3));
        assert!(d.adjacency().contains(3, 4));
        assert!(d.adjacency().contains(4, 1));
        assert!(d.adjacency().contains(1, 2));
        assert!(!d.adjacency().contains(0, 1));
        assert_eq!(d.adjacency().pairs().len(), 4);
    }

    #[test]
    fn node_at_walks_both_ways() {
        let d = Discretised::new(&line(), 40.0).unwrap();
        let e = d.edges()[0];
        let fwd: Vec<u32> = (0..=3).map(|t| e.node_at(0, t)).collect();
        let back: Vec<u32> = (0..=3).map(|t| e.node_at(1, t)).collect();
        assert_eq!(fwd, vec![0, 3, 4, 1]);
        assert_eq!(back, vec![1, 4, 3, 0]);
        assert_eq!(d.edge_of_virtual(4), Some(0));
        assert_eq!(d.edge_of_virtual(1), None);
    }

    #[test]
    fn arcs_list_task_neighbours() {
        let d = Discretised::new(&line(), 40.0).unwrap();
        let arcs: Vec<u32> = d.arcs(1).iter().map(|a| a.to).collect();
        assert_eq!(arcs, vec![0, 2]);
        assert_eq!(d.arcs(0)[0].segments, 3);
        assert_eq!(d.arc_count(), 4);
    }

    #[test]
    fn bad_segment_length_is_refused() {
        assert!(Discretised::new(&line(), 0.0).is_err());
        assert!(Discretised::new(&line(), f64::NAN).is_err());
    }

    /// A grid of `w` × `h` nodes numbered row by row, with edges to the right and down.
    fn grid(w: usize, h: usize) -> Topology {
        let nodes = (0..w * h)
            .map(|i| Node {
                id: i.to_string(),
                x: (i % w) as f64 * 90.0,
                y: (i / w) as f64 * 70.0,
            })
            .collect();
        let mut edges = Vec::new();
        for i in 0..w * h {
            if i % w + 1 < w {
                edges.push(EdgeInput {
                    a: i,
                    b: i + 1,
                    length: None,
                });
            }
            if i + w < w * h {
                edges.push(EdgeInput {
                    a: i,
                    b: i + w,
                    length: None,
                });
            }
        }
        Topology::new(nodes, &edges).unwrap()
    }

    #[test]
    fn a_renumbered_copy_is_the_same_graph_in_other_numbers() {
        let d = Discretised::new(&grid(7, 5), 40.0).unwrap();
        let new_of = d.locality_order();
        let mut seen = new_of.clone();
        seen.sort_unstable();
        assert_eq!(seen, (0..35).collect::<Vec<u32>>(), "a permutation");
        assert_ne!(
            new_of,
            (0..35).collect::<Vec<u32>>(),
            "row order is not the curve's"
        );
        let r = d.renumbered(&new_of).unwrap();
        let map = |v: u32| {
            if (v as usize) < 35 {
                new_of[v as usize]
            } else {
                v
            }
        };
        assert_eq!(r.task_count(), d.task_count());
        assert_eq!(r.node_count(), d.node_count());
        assert_eq!(r.arc_count(), d.arc_count());
        for old in 0..35u32 {
            assert_eq!(r.position(map(old)), d.position(old));
            // The same arcs in the same order, targets renumbered.
            let (a, b) = (d.arcs(old), r.arcs(map(old)));
            assert_eq!(a.len(), b.len());
            for (x, y) in a.iter().zip(b) {
                assert_eq!((map(x.to), x.edge, x.segments), (y.to, y.edge, y.segments));
                assert_eq!(x.length, y.length);
            }
        }
        for v in 35..d.node_count() as u32 {
            assert_eq!(r.position(v), d.position(v));
            assert_eq!(r.edge_of_virtual(v), d.edge_of_virtual(v));
        }
        for (x, y) in d.edges().iter().zip(r.edges()) {
            assert_eq!(
                (map(x.a), map(x.b), x.first_virtual),
                (y.a, y.b, y.first_virtual)
            );
            // Virtual nodes are numbered from the same end.
            for t in 0..=x.segments {
                assert_eq!(map(x.node_at(x.a, t)), y.node_at(y.a, t));
            }
        }
        let pairs = d.adjacency().pairs();
        assert_eq!(pairs.len(), r.adjacency().pairs().len());
        for (a, b) in pairs {
            assert!(r.adjacency().contains(map(a), map(b)));
        }
        // Neighbours are closer in number along the curve than row by row.
        let spread = |g: &Discretised| -> u64 {
            (0..35u32)
                .flat_map(|i| g.arcs(i).iter().map(move |a| u64::from(a.to.abs_diff(i))))
                .sum()
        };
        assert!(spread(&r) < spread(&d), "{} vs {}", spread(&r), spread(&d));
    }

    #[test]
    fn a_numbering_that_is_no_permutation_is_refused() {
        let d = Discretised::new(&line(), 40.0).unwrap();
        assert!(d.renumbered(&[0, 1]).is_none(), "too short");
        assert!(d.renumbered(&[0, 1, 1]).is_none(), "twice the same");
        assert!(d.renumbered(&[0, 1, 3]).is_none(), "out of range");
        assert!(d.renumbered(&[2, 0, 1]).is_some());
    }
}
