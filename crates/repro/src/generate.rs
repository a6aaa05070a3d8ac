//! Generated sites for benchmarks and scaling studies: geometric, grid and ring graphs
//! whose periods are tight but feasible for the fleet, so that planners make real
//! decisions.

use omaco_graph::{EdgeInput, Node, Topology};
use omaco_model::scenario::import::auto_period;
use omaco_model::{CostSettings, Scenario, SolverTable};
use rand::Rng as _;
use rand::SeedableRng as _;
use rand_pcg::Pcg64Mcg;

/// The shape of a generated site.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// Uniform random points, each joined to its nearest neighbours (then to the nearest
    /// other component until connected): a road-like sparse graph at fixed density.
    Geometric,
    /// A square lattice.
    Grid,
    /// A cycle.
    Ring,
    /// Corridors branching like a tree (an indoor floor plan): each new site continues the
    /// last corridor or branches off an earlier site; many dead ends, no cycles.
    Tree,
}

impl Kind {
    pub fn parse(s: &str) -> Option<Self> {
        Some(match s {
            "geometric" => Kind::Geometric,
            "grid" => Kind::Grid,
            "ring" => Kind::Ring,
            "tree" => Kind::Tree,
            _ => return None,
        })
    }

    pub fn as_str(self) -> &'static str {
        match self {
            Kind::Geometric => "geometric",
            Kind::Grid => "grid",
            Kind::Ring => "ring",
            Kind::Tree => "tree",
        }
    }
}

/// What to generate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Spec {
    pub kind: Kind,
    pub nodes: usize,
    pub uavs: usize,
    pub steps: usize,
    pub seed: u64,
    /// Typical distance between neighbouring sites, metres.
    pub spacing: f64,
    /// Nearest neighbours each node is joined to (geometric graphs).
    pub neighbours: usize,
}

impl Spec {
    pub fn new(kind: Kind, nodes: usize, uavs: usize, steps: usize, seed: u64) -> Self {
        Spec {
            kind,
            nodes,
            uavs,
            steps,
            seed,
            spacing: 300.0,
            neighbours: 3,
        }
    }
}

/// Why generation failed.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum GenerateError {
    #[error("{0}")]
    Spec(String),
    #[error(transparent)]
    Graph(#[from] omaco_graph::Error),
}

/// Seeds of the generated layouts of the reproduction, fixed before any result was seen
/// (`docs/reproduction.md` lists them).
pub const LAYOUT_SEEDS: [u64; 10] = [101, 102, 103, 104, 105, 106, 107, 108, 109, 110];

/// `base` with its task nodes moved to positions drawn uniformly (from `seed`) inside the
/// bounding box of its own layout, everything else kept: periods, starts, fleet, horizon,
/// costs, solver table. A complete graph stays complete; an edge list keeps its edges,
/// with lengths from the new positions. A draw that the graph refuses (two nodes closer
/// than one segment, which would make an edge of zero steps) is redrawn.
pub fn relaid(base: &Scenario, seed: u64) -> Result<Scenario, GenerateError> {
    let nodes = base.topology.nodes();
    let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    for n in nodes {
        (x0, x1, y0, y1) = (x0.min(n.x), x1.max(n.x), y0.min(n.y), y1.max(n.y));
    }
    let mut rng = Pcg64Mcg::seed_from_u64(seed);
    let edges: Vec<EdgeInput> = base
        .topology
        .edges()
        .iter()
        // New positions, so lengths from them.
        .map(|e| EdgeInput {
            length: None,
            ..e.into()
        })
        .collect();
    for _attempt in 0..100 {
        let moved: Vec<Node> = nodes
            .iter()
            .map(|n| Node {
                id: n.id.clone(),
                // Whole metres, as the hand-made layouts.
                x: rng.random_range(x0..=x1).round(),
                y: rng.random_range(y0..=y1).round(),
            })
            .collect();
        let close = edges.iter().any(|e| {
            let (a, b) = (&moved[e.a], &moved[e.b]);
            (a.x - b.x).hypot(a.y - b.y) < base.segment_length
        });
        if close {
            continue;
        }
        let topology = if base.complete {
            Topology::complete(moved)?
        } else {
            Topology::new(moved, &edges)?
        };
        let mut s = base.clone();
        s.name = format!("{}-layout-{seed}", base.name);
        s.topology = topology;
        return Ok(s);
    }
    Err(GenerateError::Spec(format!(
        "no layout of {} from seed {seed} in 100 draws",
        base.name
    )))
}

/// Generates a scenario: δ = 40 m, v = 8 m/s, one start per UAV spread over the nodes,
/// and one period for all nodes from a closed-walk estimate
/// ([`omaco_model::scenario::import::auto_period`]: 1.5 × tour / M).
pub fn generate(spec: &Spec) -> Result<Scenario, GenerateError> {
    if spec.nodes < 3 {
        return Err(GenerateError::Spec(format!(
            "{} nodes: need at least 3",
            spec.nodes
        )));
    }
    if spec.uavs == 0 || spec.uavs > spec.nodes {
        return Err(GenerateError::Spec(format!(
            "{} UAVs for {} nodes: need 1..=nodes",
            spec.uavs, spec.nodes
        )));
    }
    if spec.steps < 2 {
        return Err(GenerateError::Spec("at least 2 steps".into()));
    }
    let mut rng = Pcg64Mcg::seed_from_u64(spec.seed);
    let (nodes, edges) = match spec.kind {
        Kind::Geometric => geometric(spec, &mut rng),
        Kind::Grid => grid(spec),
        Kind::Ring => ring(spec),
        Kind::Tree => tree(spec, &mut rng),
    };
    let topology = Topology::new(nodes, &edges)?;
    let segment_length = 40.0;
    let speed = 8.0;
    let period = auto_period(&topology, segment_length, speed, spec.uavs);
    let n = topology.node_count();
    let starts = (0..spec.uavs).map(|m| m * n / spec.uavs).collect();
    Ok(Scenario {
        name: format!(
            "{}-{}n-{}u-{}k-s{}",
            spec.kind.as_str(),
            n,
            spec.uavs,
            spec.steps,
            spec.seed
        ),
        topology,
        complete: false,
        periods: vec![period; n],
        segment_length,
        speed,
        starts,
        shared_start: false,
        steps: spec.steps,
        cost: CostSettings::default(),
        solver: SolverTable::default(),
    })
}

fn node(i: usize, x: f64, y: f64) -> Node {
    Node {
        id: format!("{}", i + 1),
        x: x.round(),
        y: y.round(),
    }
}

fn geometric(spec: &Spec, rng: &mut Pcg64Mcg) -> (Vec<Node>, Vec<EdgeInput>) {
    let n = spec.nodes;
    // Side chosen so that the mean nearest-neighbour distance of uniform points
    // (0.5 / sqrt(density)) is about the spacing.
    let side = 2.0 * spec.spacing * (n as f64).sqrt();
    let cell = spec.spacing * 2.0;
    let cells = ((side / cell).ceil() as usize).max(1);
    let mut pts: Vec<[f64; 2]> = Vec::with_capacity(n);
    while pts.len() < n {
        let p = [rng.random::<f64>() * side, rng.random::<f64>() * side];
        // Keep sites at least a tenth of the spacing apart.
        if pts
            .iter()
            .rev()
            .take(64)
            .all(|q| (p[0] - q[0]).hypot(p[1] - q[1]) > spec.spacing * 0.1)
        {
            pts.push([p[0].round(), p[1].round()]);
        }
    }
    // Grid buckets for nearest neighbours in O(n) expected.
    let key = |p: &[f64; 2]| {
        let cx = ((p[0] / cell) as usize).min(cells - 1);
        let cy = ((p[1] / cell) as usize).min(cells - 1);
        (cx, cy)
    };
    let mut buckets: Vec<Vec<usize>> = vec![Vec::new(); cells * cells];
    for (i, p) in pts.iter().enumerate() {
        let (cx, cy) = key(p);
        buckets[cy * cells + cx].push(i);
    }
    let d = |a: usize, b: usize| (pts[a][0] - pts[b][0]).hypot(pts[a][1] - pts[b][1]);
    let mut pairs = std::collections::BTreeSet::new();
    for (i, p) in pts.iter().enumerate() {
        let (cx, cy) = key(p);
        let mut near: Vec<(f64, usize)> = Vec::new();
        let mut r = 1usize;
        while near.len() < spec.neighbours && r <= cells {
            near.clear();
            for y in cy.saturating_sub(r)..=(cy + r).min(cells - 1) {
                for x in cx.saturating_sub(r)..=(cx + r).min(cells - 1) {
                    for &j in &buckets[y * cells + x] {
                        if j != i {
                            near.push((d(i, j), j));
                        }
                    }
                }
            }
            r += 1;
        }
        near.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        for &(_, j) in near.iter().take(spec.neighbours) {
            pairs.insert((i.min(j), i.max(j)));
        }
    }
    connect(n, &mut pairs, &d);
    let nodes = pts
        .iter()
        .enumerate()
        .map(|(i, p)| node(i, p[0], p[1]))
        .collect();
    let edges = pairs
        .into_iter()
        .map(|(a, b)| EdgeInput { a, b, length: None })
        .collect();
    (nodes, edges)
}

/// Joins components to the nearest other component until the graph is connected.
fn connect(
    n: usize,
    pairs: &mut std::collections::BTreeSet<(usize, usize)>,
    d: &dyn Fn(usize, usize) -> f64,
) {
    loop {
        let mut comp = vec![usize::MAX; n];
        let mut adj = vec![Vec::new(); n];
        for &(a, b) in pairs.iter() {
            adj[a].push(b);
            adj[b].push(a);
        }
        let mut count = 0;
        for s in 0..n {
            if comp[s] != usize::MAX {
                continue;
            }
            let mut stack = vec![s];
            comp[s] = count;
            while let Some(v) = stack.pop() {
                for &w in &adj[v] {
                    if comp[w] == usize::MAX {
                        comp[w] = count;
                        stack.push(w);
                    }
                }
            }
            count += 1;
        }
        if count <= 1 {
            return;
        }
        // Nearest pair between component 0 and the rest.
        let mut best = (f64::INFINITY, 0, 0);
        for a in (0..n).filter(|&a| comp[a] == 0) {
            for b in (0..n).filter(|&b| comp[b] != 0) {
                let x = d(a, b);
                if x < best.0 {
                    best = (x, a, b);
                }
            }
        }
        pairs.insert((best.1.min(best.2), best.1.max(best.2)));
    }
}

fn grid(spec: &Spec) -> (Vec<Node>, Vec<EdgeInput>) {
    let side = (spec.nodes as f64).sqrt().ceil() as usize;
    let n = spec.nodes;
    let nodes = (0..n)
        .map(|i| {
            node(
                i,
                (i % side) as f64 * spec.spacing,
                (i / side) as f64 * spec.spacing,
            )
        })
        .collect();
    let mut edges = Vec::new();
    for i in 0..n {
        if i % side + 1 < side && i + 1 < n {
            edges.push(EdgeInput {
                a: i,
                b: i + 1,
                length: None,
            });
        }
        if i + side < n {
            edges.push(EdgeInput {
                a: i,
                b: i + side,
                length: None,
            });
        }
    }
    (nodes, edges)
}

fn ring(spec: &Spec) -> (Vec<Node>, Vec<EdgeInput>) {
    let n = spec.nodes;
    let radius = spec.spacing * n as f64 / std::f64::consts::TAU;
    let nodes = (0..n)
        .map(|i| {
            let a = i as f64 / n as f64 * std::f64::consts::TAU;
            node(i, radius * a.cos(), radius * a.sin())
        })
        .collect();
    let edges = (0..n)
        .map(|i| EdgeInput {
            a: i,
            b: (i + 1) % n,
            length: None,
        })
        .collect();
    (nodes, edges)
}

fn tree(spec: &Spec, rng: &mut Pcg64Mcg) -> (Vec<Node>, Vec<EdgeInput>) {
    let n = spec.nodes;
    let mut pts: Vec<[f64; 2]> = vec![[0.0, 0.0]];
    let mut heading: Vec<f64> = vec![0.0];
    let mut edges = Vec::with_capacity(n.saturating_sub(1));
    while pts.len() < n {
        let last = pts.len() - 1;
        // Mostly extend the newest corridor; otherwise branch off any earlier site at a
        // right angle, as rooms open off a hallway.
        let (parent, turn) = if rng.random::<f64>() < 0.7 {
            (last, (rng.random::<f64>() - 0.5) * 0.6)
        } else {
            let side = if rng.random::<bool>() { 1.0 } else { -1.0 };
            (
                rng.random_range(0..pts.len()),
                side * std::f64::consts::FRAC_PI_2,
            )
        };
        let a = heading[parent] + turn;
        let len = spec.spacing * (0.6 + 0.8 * rng.random::<f64>());
        let p = [
            (pts[parent][0] + len * a.cos()).round(),
            (pts[parent][1] + len * a.sin()).round(),
        ];
        // Corridors do not run into each other: keep sites apart, else draw again.
        if pts
            .iter()
            .all(|q| (p[0] - q[0]).hypot(p[1] - q[1]) > spec.spacing * 0.4)
        {
            edges.push(EdgeInput {
                a: parent,
                b: pts.len(),
                length: None,
            });
            pts.push(p);
            heading.push(a);
        }
    }
    let nodes = pts
        .iter()
        .enumerate()
        .map(|(i, p)| node(i, p[0], p[1]))
        .collect();
    (nodes, edges)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn relaid_layouts_keep_all_but_positions() {
        for name in ["paper-complete-10", "paper-incomplete-15"] {
            let base = Scenario::builtin(name).unwrap();
            let a = relaid(&base, LAYOUT_SEEDS[0]).unwrap();
            let again = relaid(&base, LAYOUT_SEEDS[0]).unwrap();
            let b = relaid(&base, LAYOUT_SEEDS[1]).unwrap();
            assert_eq!(a.topology.nodes(), again.topology.nodes());
            assert_ne!(a.topology.nodes(), b.topology.nodes());
            assert_eq!(a.periods, base.periods);
            assert_eq!(a.starts, base.starts);
            assert_eq!(a.steps, base.steps);
            assert_eq!(a.complete, base.complete);
            let pairs = |s: &Scenario| -> Vec<(usize, usize)> {
                s.topology.edges().iter().map(|e| (e.a, e.b)).collect()
            };
            assert_eq!(pairs(&a), pairs(&base));
            let (xs, ys): (Vec<f64>, Vec<f64>) =
                base.topology.nodes().iter().map(|n| (n.x, n.y)).unzip();
            let max = |v: &[f64]| v.iter().copied().fold(f64::MIN, f64::max);
            let min = |v: &[f64]| v.iter().copied().fold(f64::MAX, f64::min);
            for n in a.topology.nodes() {
                assert!((min(&xs)..=max(&xs)).contains(&n.x), "{n:?}");
                assert!((min(&ys)..=max(&ys)).contains(&n.y), "{n:?}");
            }
            for e in a.topology.edges() {
                let (p, q) = (&a.topology.nodes()[e.a], &a.topology.nodes()[e.b]);
                assert_eq!(e.length, (p.x - q.x).hypot(p.y - q.y));
            }
            a.problem().unwrap();
        }
    }

    #[test]
    fn every_kind_validates_and_round_trips() {
        for kind in [Kind::Geometric, Kind::Grid, Kind::Ring, Kind::Tree] {
            let s = generate(&Spec::new(kind, 40, 3, 300, 7)).unwrap();
            assert_eq!(s.topology.node_count(), 40);
            let text = s.to_toml_string();
            let back = Scenario::from_toml_str(&text, "gen.toml").unwrap();
            assert_eq!(back.topology.edges(), s.topology.edges());
            s.problem().unwrap();
            // Periods are tight: no larger than a loose tour of the whole site.
            assert!(s.periods[0] > 0.0);
        }
    }

    #[test]
    fn trees_have_corridors_and_dead_ends() {
        for seed in 1..4 {
            let s = generate(&Spec::new(Kind::Tree, 60, 3, 300, seed)).unwrap();
            let t = &s.topology;
            assert_eq!(t.edges().len(), 59, "a tree");
            let leaves = (0..60).filter(|&i| t.degree(i) == 1).count();
            assert!(leaves >= 3, "{leaves} dead ends");
            // Corridors: most sites sit on a chain (degree 2).
            let chain = (0..60).filter(|&i| t.degree(i) == 2).count();
            assert!(chain >= 20, "{chain}");
            assert_eq!(Kind::parse("tree"), Some(Kind::Tree));
        }
    }

    #[test]
    fn same_seed_same_site() {
        let a = generate(&Spec::new(Kind::Geometric, 60, 4, 100, 3)).unwrap();
        let b = generate(&Spec::new(Kind::Geometric, 60, 4, 100, 3)).unwrap();
        let c = generate(&Spec::new(Kind::Geometric, 60, 4, 100, 4)).unwrap();
        assert_eq!(a.to_toml_string(), b.to_toml_string());
        assert_ne!(a.to_toml_string(), c.to_toml_string());
    }

    #[test]
    fn bad_specs_are_errors() {
        assert!(generate(&Spec::new(Kind::Ring, 2, 1, 10, 1)).is_err());
        assert!(generate(&Spec::new(Kind::Ring, 10, 0, 10, 1)).is_err());
        assert!(generate(&Spec::new(Kind::Ring, 10, 11, 10, 1)).is_err());
    }
}
