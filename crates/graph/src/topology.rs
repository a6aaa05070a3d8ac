//! The task graph G = (V, E) as the user describes it, validated once.

use petgraph::graph::{NodeIndex, UnGraph};

use crate::Error;

/// A task node: a site that must be watched.
#[derive(Debug, Clone, PartialEq)]
pub struct Node {
    /// The scenario's own name for the node.
    pub id: String,
    /// Position in metres.
    pub x: f64,
    /// Position in metres.
    pub y: f64,
}

/// An undirected edge of G between task nodes `a` and `b` (indices into the node list).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Edge {
    pub a: usize,
    pub b: usize,
    /// Length in metres: given, or the straight-line distance.
    pub length: f64,
}

/// An edge as the caller gives it: a length of `None` means the straight-line distance.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EdgeInput {
    pub a: usize,
    pub b: usize,
    pub length: Option<f64>,
}

/// An edge of a topology given again, with its length, to build another topology.
impl From<&Edge> for EdgeInput {
    fn from(e: &Edge) -> Self {
        EdgeInput {
            a: e.a,
            b: e.b,
            length: Some(e.length),
        }
    }
}

/// A validated, connected task graph. Knows nothing of UAVs or time.
#[derive(Debug, Clone)]
pub struct Topology {
    nodes: Vec<Node>,
    edges: Vec<Edge>,
    graph: UnGraph<(), f64, u32>,
}

impl Topology {
    /// Every pair of task nodes joined by a straight edge.
    pub fn complete(nodes: Vec<Node>) -> Result<Self, Error> {
        let n = nodes.len();
        let mut edges = Vec::with_capacity(n * n.saturating_sub(1) / 2);
        for a in 0..n {
            for b in a + 1..n {
                edges.push(EdgeInput { a, b, length: None });
            }
        }
        Self::new(nodes, &edges)
    }

    /// Validates nodes and edges: unique ids, finite coordinates, known endpoints, no
    /// self-loops or repeated edges, positive finite lengths, and a connected graph.
    pub fn new(nodes: Vec<Node>, edges: &[EdgeInput]) -> Result<Self, Error> {
        if nodes.is_empty() {
            return Err(Error::Empty);
        }
        let mut seen = std::collections::HashMap::with_capacity(nodes.len());
        for (i, node) in nodes.iter().enumerate() {
            if let Some(&first) = seen.get(node.id.as_str()) {
                return Err(Error::DuplicateId {
                    id: node.id.clone(),
                    first,
                    second: i,
                });
            }
            seen.insert(node.id.as_str(), i);
            if !node.x.is_finite() || !node.y.is_finite() {
                return Err(Error::NonFiniteCoordinate {
                    id: node.id.clone(),
                    x: node.x,
                    y: node.y,
                });
            }
        }
        let n = nodes.len();
        let mut graph = UnGraph::<(), f64, u32>::with_capacity(n, edges.len());
        for _ in 0..n {
            graph.add_node(());
        }
        let mut pairs = std::collections::HashSet::with_capacity(edges.len());
        let mut out = Vec::with_capacity(edges.len());
        for (index, e) in edges.iter().enumerate() {
            for node in [e.a, e.b] {
                if node >= n {
                    return Err(Error::UnknownNode {
                        index,
                        node,
                        count: n,
                    });
                }
            }
            if e.a == e.b {
                return Err(Error::SelfLoop {
                    index,
                    id: nodes[e.a].id.clone(),
                });
            }
            let key = (e.a.min(e.b), e.a.max(e.b));
            if !pairs.insert(key) {
                return Err(Error::DuplicateEdge {
                    index,
                    a: nodes[e.a].id.clone(),
                    b: nodes[e.b].id.clone(),
                });
            }
            let length = e.length.unwrap_or_else(|| euclid(&nodes[e.a], &nodes[e.b]));
            if !(length.is_finite() && length > 0.0) {
                return Err(Error::BadLength {
                    index,
                    a: nodes[e.a].id.clone(),
                    b: nodes[e.b].id.clone(),
                    length,
                });
            }
            graph.add_edge(NodeIndex::new(e.a), NodeIndex::new(e.b), length);
            out.push(Edge {
                a: e.a,
                b: e.b,
                length,
            });
        }
        let topo = Topology {
            nodes,
            edges: out,
            graph,
        };
        topo.check_connected()?;
        Ok(topo)
    }

    fn check_connected(&self) -> Result<(), Error> {
        let mut seen = vec![false; self.nodes.len()];
        let mut stack = vec![NodeIndex::new(0)];
        seen[0] = true;
        while let Some(v) = stack.pop() {
            for w in self.graph.neighbors(v) {
                if !seen[w.index()] {
                    seen[w.index()] = true;
                    stack.push(w);
                }
            }
        }
        match seen.iter().position(|s| !s) {
            None => Ok(()),
            Some(i) => Err(Error::NotConnected {
                from: self.nodes[0].id.clone(),
                unreachable: self.nodes[i].id.clone(),
            }),
        }
    }

    pub fn nodes(&self) -> &[Node] {
        &self.nodes
    }

    pub fn edges(&self) -> &[Edge] {
        &self.edges
    }

    pub fn node_count(&self) -> usize {
        self.nodes.len()
    }

    /// Index of the node with this id.
    pub fn index_of(&self, id: &str) -> Option<usize> {
        self.nodes.iter().position(|n| n.id == id)
    }

    /// Number of edges at node `i`.
    pub fn degree(&self, i: usize) -> usize {
        self.graph.neighbors(NodeIndex::new(i)).count()
    }

    /// All-pairs shortest path lengths over the edges of G, row-major `n x n`
    /// (Dijkstra from every node: the graph is sparse for real sites).
    pub fn shortest_paths(&self) -> Vec<f64> {
        let n = self.nodes.len();
        let mut out = vec![f64::INFINITY; n * n];
        for s in 0..n {
            let dist =
                petgraph::algo::dijkstra(&self.graph, NodeIndex::new(s), None, |e| *e.weight());
            for (v, d) in dist {
                out[s * n + v.index()] = d;
            }
        }
        out
    }
}

/// Straight-line distance between two nodes, in metres.
pub fn euclid(a: &Node, b: &Node) -> f64 {
    (a.x - b.x).hypot(a.y - b.y)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn node(id: &str, x: f64, y: f64) -> Node {
        Node {
            id: id.into(),
            x,
            y,
        }
    }

    #[test]
    fn complete_graph_has_all_pairs() {
        let t = Topology::complete(vec![
            node("a", 0.0, 0.0),
            node("b", 3.0, 4.0),
            node("c", 6.0, 0.0),
        ])
        .unwrap();
        assert_eq!(t.edges().len(), 3);
        assert_eq!(t.edges()[0].length, 5.0);
        assert_eq!(t.degree(1), 2);
    }

    #[test]
    fn refuses_disconnected_and_duplicates() {
        let nodes = vec![
            node("a", 0.0, 0.0),
            node("b", 1.0, 0.0),
            node("c", 2.0, 0.0),
        ];
        let e = |a, b| EdgeInput { a, b, length: None };
        assert!(matches!(
            Topology::new(nodes.clone(), &[e(0, 1)]),
            Err(Error::NotConnected { unreachable, .. }) if unreachable == "c"
        ));
        assert!(matches!(
            Topology::new(nodes.clone(), &[e(0, 1), e(1, 0), e(1, 2)]),
            Err(Error::DuplicateEdge { index: 1, .. })
        ));
        assert!(matches!(
            Topology::new(nodes.clone(), &[e(0, 0)]),
            Err(Error::SelfLoop { .. })
        ));
        assert!(matches!(
            Topology::new(nodes.clone(), &[e(0, 5)]),
            Err(Error::UnknownNode { node: 5, .. })
        ));
        let mut dup = nodes.clone();
        dup[2].id = "a".into();
        assert!(matches!(
            Topology::new(dup, &[e(0, 1), e(1, 2)]),
            Err(Error::DuplicateId {
                first: 0,
                second: 2,
                ..
            })
        ));
        let bad = EdgeInput {
            a: 0,
            b: 1,
            length: Some(-1.0),
        };
        assert!(matches!(
            Topology::new(nodes, &[bad, e(1, 2)]),
            Err(Error::BadLength { .. })
        ));
    }

    #[test]
    fn shortest_paths_follow_edges() {
        let nodes = vec![
            node("a", 0.0, 0.0),
            node("b", 1.0, 0.0),
            node("c", 2.0, 0.0),
        ];
        let e = |a, b| EdgeInput { a, b, length: None };
        let t = Topology::new(nodes, &[e(0, 1), e(1, 2)]).unwrap();
        let d = t.shortest_paths();
        assert_eq!(d[2], 2.0);
        assert_eq!(d[3 + 2], 1.0);
    }
}
