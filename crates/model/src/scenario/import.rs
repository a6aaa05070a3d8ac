//! A scenario from a patrolling_sim `.graph` map (`configs/maps/patrolling_sim/SOURCE.md`),
//! with defaults chosen for UAVs; used by `omaco import-graph`, which writes the result with
//! [`Scenario::to_toml_string`].
//!
//! Defaults: δ = [`DEFAULT_SEGMENT_LENGTH`], v = [`DEFAULT_SPEED`], the paper's cost
//! (w = 0.6, reading "paper"), no `[solver]` table. All UAVs start at node "0" when its
//! degree lets them leave on distinct edges (constraint (5)); otherwise they start on
//! distinct nodes of highest degree (ties: lowest index).
//!
//! [`import_patrolling_sim`] derives what the user leaves out from the graph alone
//! ([`Derivation`]), never from a list of known maps:
//! - scale: the smallest whole factor at which the mean edge is at least
//!   [`MIN_MEAN_SEGMENTS`] segments (indoor maps at scale 1 are one step an edge);
//! - periods ([`PeriodRule::Auto`]): one period for every node, T = max(⌈1.5 L / M⌉, C − 1)
//!   steps. L is a closed walk through every node (nearest neighbour over shortest paths,
//!   then 2-opt): M UAVs spread evenly along it revisit each node every ⌈L / M⌉ steps, and
//!   1.5 leaves room for collisions and the entry onto the walk. C is the steps a
//!   constructed plan needs to visit every node once from the starts (the walk cut into M
//!   pieces, each flown by one UAV after a shortest path to one of its ends), so that the
//!   first period, counted from the start, fits as well. On a graph with dead ends
//!   (degree-1 nodes) T is also at least 2 P, P the longest piece of that cut: UAVs
//!   spread on one walk would meet head-on in the corridors, so each shuttles along its own
//!   piece instead. The visit-rate bound
//!   R = ⌈Σ_i m_i / M⌉ (m_i the shortest edge at node i, in steps) is what no fleet of M can
//!   beat: every visit is followed by leaving the node over one of its edges, and M UAVs fly
//!   M segments a step;
//! - horizon: K = max(500, 4 T + 1, C), at least four periods and never under the paper's K.
//!
//! Refused (with the flag that fixes it): a task node farther than K − 1 steps from every
//! start, and a K in which M UAVs cannot even fly the Σ m_i segments that arriving at every
//! node needs. Reported as [`ImportWarning`]s: short edges at a given scale, a given horizon
//! under four periods or under C, a given period under R.

use std::path::Path;

use omaco_graph::Topology;

use super::Scenario;
use super::file::{
    Location, MAX_STEPS, ScenarioError, Spots, check_fineness, check_whole, step_distances,
};
use crate::CostSettings;

/// δ of an imported scenario, metres (the paper's).
pub const DEFAULT_SEGMENT_LENGTH: f64 = 40.0;
/// v of an imported scenario, m/s (the paper's).
pub const DEFAULT_SPEED: f64 = 8.0;
/// Slack of [`PeriodRule::Auto`] over an even spread of the fleet on one closed walk.
pub const AUTO_PERIOD_FACTOR: f64 = 1.5;
/// The mean edge of an import at its automatic scale is at least this many segments.
pub const MIN_MEAN_SEGMENTS: f64 = 2.0;
/// The automatic horizon covers at least this many periods.
pub const MIN_PERIODS: usize = 4;
/// The automatic horizon is never shorter than the paper's K.
pub const MIN_AUTO_STEPS: usize = 500;

/// How an import sets the expected periods T_i.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PeriodRule {
    /// The same period for every node, from a closed-walk estimate (see the module docs).
    Auto,
    /// The same given period for every node, seconds.
    Fixed(f64),
}

/// What the user asked of an import; `None` lets the graph decide (module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ImportSettings {
    pub scale: Option<f64>,
    pub periods: PeriodRule,
    pub uavs: usize,
    pub steps: Option<usize>,
}

/// How an import chose its values, for the written file's header and the user.
#[derive(Debug, Clone, PartialEq)]
pub struct Derivation {
    /// The scale used, and whether it was derived.
    pub scale: f64,
    pub scale_auto: bool,
    /// Mean edge length after scaling, metres.
    pub mean_edge: f64,
    /// L: steps of the closed walk through every node.
    pub walk_steps: u64,
    /// Σ_i m_i: a lower bound on any closed walk through every node, steps.
    pub walk_lower: u64,
    /// C: steps in which a constructed plan visits every node once from the starts.
    pub cover_steps: u64,
    /// P: the longest piece of the cut behind C, steps.
    pub piece_steps: u64,
    /// Whether the graph has dead ends, so that T is at least 2 P.
    pub dead_ends: bool,
    /// Steps that any plan needs to arrive at every node (the rate argument on K).
    pub cover_lower: u64,
    /// T of [`PeriodRule::Auto`], steps (computed even when the period was given).
    pub auto_period_steps: u64,
    /// R = ⌈Σ_i m_i / M⌉: no fleet of M can keep every period under this, steps.
    pub rate_bound_steps: u64,
    /// The period used, steps (may be fractional when given in seconds).
    pub period_steps: f64,
    pub steps_auto: bool,
    pub warnings: Vec<ImportWarning>,
}

/// Something an import accepted but a user should know.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum ImportWarning {
    /// The given scale leaves the mean edge under [`MIN_MEAN_SEGMENTS`] segments.
    ShortEdges {
        mean_edge: f64,
        segment_length: f64,
        suggested_scale: f64,
    },
    /// The given horizon covers fewer than [`MIN_PERIODS`] periods.
    FewPeriods {
        steps: usize,
        periods: f64,
        suggested_steps: usize,
    },
    /// The given horizon is under C: visiting every node may be impossible for any plan.
    MayNotCover { steps: usize, cover_steps: u64 },
    /// The given period is under R: no plan of this fleet meets it at every node.
    PeriodUnderRate {
        period_steps: f64,
        rate_bound_steps: u64,
        uavs: usize,
    },
}

impl std::fmt::Display for ImportWarning {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ImportWarning::ShortEdges {
                mean_edge,
                segment_length,
                suggested_scale,
            } => write!(
                f,
                "the mean edge is {mean_edge:.1} m, under {MIN_MEAN_SEGMENTS} segments of \
                 {segment_length} m, so most edges are a single step; --scale \
                 {suggested_scale} (or leaving --scale out) gives the planners room"
            ),
            ImportWarning::FewPeriods {
                steps,
                periods,
                suggested_steps,
            } => write!(
                f,
                "{steps} steps cover only {periods:.1} periods, too few to judge a plan by; \
                 --steps {suggested_steps} (or leaving --steps out) covers {MIN_PERIODS}"
            ),
            ImportWarning::MayNotCover { steps, cover_steps } => write!(
                f,
                "{steps} steps may be too few to visit every task node: the plan built from \
                 the closed walk needs {cover_steps}; unvisited nodes make every plan \
                 infeasible, so give --steps {cover_steps} or more UAVs"
            ),
            ImportWarning::PeriodUnderRate {
                period_steps,
                rate_bound_steps,
                uavs,
            } => write!(
                f,
                "a period of {period_steps} steps is under {rate_bound_steps}, the least that \
                 {uavs} UAVs can keep at every node (each visit leaves over an edge of the \
                 node); every plan will be overdue: give a longer --period, or --period auto"
            ),
        }
    }
}

/// A scenario and how it was derived.
#[derive(Debug, Clone)]
pub struct Imported {
    pub scenario: Scenario,
    pub derivation: Derivation,
}

/// Reads a patrolling_sim map and makes a validated scenario of it. `scale` multiplies
/// every length (indoor maps are small for UAVs); `uavs` and `steps` are M and K.
pub fn from_patrolling_sim(
    path: &Path,
    scale: f64,
    periods: PeriodRule,
    uavs: usize,
    steps: usize,
) -> Result<Scenario, ScenarioError> {
    let settings = ImportSettings {
        scale: Some(scale),
        periods,
        uavs,
        steps: Some(steps),
    };
    import_patrolling_sim(path, &settings).map(|i| i.scenario)
}

/// [`from_patrolling_sim`] on the text of a map; `name` (a path or a bare name) is used in
/// error messages, and its file stem names the scenario.
pub fn from_patrolling_sim_str(
    text: &str,
    name: &str,
    scale: f64,
    periods: PeriodRule,
    uavs: usize,
    steps: usize,
) -> Result<Scenario, ScenarioError> {
    let settings = ImportSettings {
        scale: Some(scale),
        periods,
        uavs,
        steps: Some(steps),
    };
    import_patrolling_sim_str(text, name, &settings).map(|i| i.scenario)
}

/// Reads a patrolling_sim map and imports it with `settings`, deriving what they leave out.
pub fn import_patrolling_sim(
    path: &Path,
    settings: &ImportSettings,
) -> Result<Imported, ScenarioError> {
    let file = path.display().to_string();
    // Regular files only, size-bounded: a FIFO or /dev/zero is an error, not a hang.
    let text = omaco_graph::input::read_text(path, omaco_graph::input::MAX_TEXT_BYTES).map_err(
        |source| ScenarioError::Io {
            path: file.clone(),
            source,
        },
    )?;
    import_patrolling_sim_str(&text, &file, settings)
}

fn parse_map(text: &str, name: &str, scale: f64) -> Result<Topology, ScenarioError> {
    omaco_graph::patrolling_sim::parse(text, name, scale).map_err(|e| match e {
        omaco_graph::Error::MapFile { path, message } => ScenarioError::Map { path, message },
        other => ScenarioError::Map {
            path: name.to_string(),
            message: other.to_string(),
        },
    })
}

fn mean_edge(topology: &Topology) -> f64 {
    let edges = topology.edges();
    edges.iter().map(|e| e.length).sum::<f64>() / edges.len().max(1) as f64
}

/// The smallest whole scale (at least 1) that makes the mean edge of a map read at scale 1
/// at least [`MIN_MEAN_SEGMENTS`] segments.
pub fn auto_scale(mean_edge_at_1: f64, segment_length: f64) -> f64 {
    let want = MIN_MEAN_SEGMENTS * segment_length;
    if !(mean_edge_at_1.is_finite() && mean_edge_at_1 > 0.0) {
        return 1.0;
    }
    let mut s = (want / mean_edge_at_1).ceil().max(1.0);
    // Guard against the rounding of the division landing just under the target.
    while mean_edge_at_1 * s < want {
        s += 1.0;
    }
    s
}

/// [`import_patrolling_sim`] on the text of a map (see [`from_patrolling_sim_str`]).
pub fn import_patrolling_sim_str(
    text: &str,
    name: &str,
    settings: &ImportSettings,
) -> Result<Imported, ScenarioError> {
    let (topology, scale) = match settings.scale {
        Some(scale) => (parse_map(text, name, scale)?, scale),
        None => {
            let unit = parse_map(text, name, 1.0)?;
            let scale = auto_scale(mean_edge(&unit), DEFAULT_SEGMENT_LENGTH);
            if scale == 1.0 {
                (unit, scale)
            } else {
                (parse_map(text, name, scale)?, scale)
            }
        }
    };
    let at = |key: &str| Location {
        file: name.to_string(),
        line: None,
        key: key.to_string(),
    };
    let n = topology.node_count();
    let uavs = settings.uavs;
    if uavs == 0 {
        return Err(ScenarioError::NoUavs {
            at: at("fleet.uavs"),
            value: 0,
        });
    }
    if uavs > n {
        return Err(ScenarioError::TooManyUavs {
            at: at("fleet.uavs"),
            uavs,
            nodes: n,
        });
    }
    if let Some(steps) = settings.steps
        && !(1..=MAX_STEPS).contains(&steps)
    {
        return Err(ScenarioError::BadSteps {
            at: at("horizon.steps"),
            value: i64::try_from(steps).unwrap_or(i64::MAX),
        });
    }
    let (starts, shared_start) = default_starts(&topology, uavs);
    let spots = Spots::unlocated(name, uavs, shared_start);
    let segments = check_fineness(&topology, DEFAULT_SEGMENT_LENGTH, &spots)?;
    let c = DEFAULT_SEGMENT_LENGTH / DEFAULT_SPEED;
    let walk = closed_walk(&topology, DEFAULT_SEGMENT_LENGTH);
    let bounds = Bounds::new(&topology, &segments, &walk, &starts);
    let auto_steps = bounds.auto_period_steps(uavs);
    let period = match settings.periods {
        PeriodRule::Fixed(p) => {
            if !(p.is_finite() && p > 0.0) {
                return Err(ScenarioError::BadPeriod {
                    at: at("periods"),
                    value: p,
                });
            }
            // The same bounds as a scenario file's periods (costs stay representable).
            if !(super::file::MIN_SECONDS..=super::file::MAX_SECONDS).contains(&p) {
                return Err(ScenarioError::BadValue {
                    at: at("periods"),
                    message: format!(
                        "period {} s is out of the range the costs can be computed in, \
                         [{}, {}] s",
                        omaco_graph::number(p),
                        omaco_graph::number(super::file::MIN_SECONDS),
                        omaco_graph::number(super::file::MAX_SECONDS)
                    ),
                });
            }
            p
        }
        PeriodRule::Auto => auto_steps as f64 * c,
    };
    let period_steps = period / c;
    let rate_bound_steps = bounds.walk_lower.div_ceil(uavs as u64).max(1);
    let mut warnings = Vec::new();
    let mean = mean_edge(&topology);
    if settings.scale.is_some() && mean < MIN_MEAN_SEGMENTS * DEFAULT_SEGMENT_LENGTH {
        warnings.push(ImportWarning::ShortEdges {
            mean_edge: mean,
            segment_length: DEFAULT_SEGMENT_LENGTH,
            suggested_scale: auto_scale(mean / scale, DEFAULT_SEGMENT_LENGTH),
        });
    }
    if period_steps < rate_bound_steps as f64 {
        warnings.push(ImportWarning::PeriodUnderRate {
            period_steps,
            rate_bound_steps,
            uavs,
        });
    }
    let wanted_steps = auto_horizon(period_steps, bounds.cover_steps);
    let steps = match settings.steps {
        Some(k) => {
            let periods = (k.saturating_sub(1)) as f64 / period_steps;
            if periods < MIN_PERIODS as f64 {
                warnings.push(ImportWarning::FewPeriods {
                    steps: k,
                    periods,
                    suggested_steps: wanted_steps,
                });
            }
            k
        }
        None => wanted_steps,
    };
    if wanted_steps > MAX_STEPS && settings.steps.is_none() {
        return Err(ScenarioError::BadSteps {
            at: at("horizon.steps"),
            value: i64::try_from(wanted_steps).unwrap_or(i64::MAX),
        });
    }
    // Constraint (3) node by node first: its message names the node.
    check_whole(&topology, DEFAULT_SEGMENT_LENGTH, &starts, steps, &spots)?;
    let cover_lower = bounds.cover_lower(&starts, uavs);
    if (steps as u64) < cover_lower {
        return Err(ScenarioError::FleetCannotCover {
            at: at("horizon.steps"),
            steps,
            uavs,
            nodes: n,
            needed: cover_lower,
        });
    }
    if (steps as u64) < bounds.cover_steps {
        warnings.push(ImportWarning::MayNotCover {
            steps,
            cover_steps: bounds.cover_steps,
        });
    }
    let stem = Path::new(name)
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .filter(|s| !s.is_empty())
        .unwrap_or_else(|| "imported".to_string());
    let derivation = Derivation {
        scale,
        scale_auto: settings.scale.is_none(),
        mean_edge: mean,
        walk_steps: walk.steps,
        walk_lower: bounds.walk_lower,
        cover_steps: bounds.cover_steps,
        piece_steps: bounds.piece_steps,
        dead_ends: bounds.dead_ends,
        cover_lower,
        auto_period_steps: auto_steps,
        rate_bound_steps,
        period_steps,
        steps_auto: settings.steps.is_none(),
        warnings,
    };
    Ok(Imported {
        scenario: Scenario {
            name: stem,
            periods: vec![period; n],
            topology,
            complete: false,
            segment_length: DEFAULT_SEGMENT_LENGTH,
            speed: DEFAULT_SPEED,
            starts,
            shared_start,
            steps,
            cost: CostSettings::default(),
            solver: Default::default(),
        },
        derivation,
    })
}

/// The automatic period T and horizon K that an import would derive (module docs) for a
/// fleet with these starts on `topology`, at δ = `segment_length`: for sites built by
/// other means (the generated benchmark sites) that should be judged like imported maps.
/// Returns (T in steps, K).
pub fn fleet_defaults(topology: &Topology, segment_length: f64, starts: &[usize]) -> (u64, usize) {
    let segments = super::file::edge_segments(topology, segment_length);
    let walk = closed_walk(topology, segment_length);
    let bounds = Bounds::new(topology, &segments, &walk, starts);
    let t = bounds.auto_period_steps(starts.len());
    (t, auto_horizon(t as f64, bounds.cover_steps))
}

/// K = max([`MIN_AUTO_STEPS`], [`MIN_PERIODS`] T + 1, C): step 1 is the start, so K steps
/// hold K − 1 steps of flight.
fn auto_horizon(period_steps: f64, cover_steps: u64) -> usize {
    let periods = (MIN_PERIODS as f64 * period_steps).ceil() as usize + 1;
    let cover = usize::try_from(cover_steps).unwrap_or(usize::MAX);
    MIN_AUTO_STEPS.max(periods).max(cover)
}

/// Node "0" for all UAVs if its degree allows, else distinct nodes of highest degree.
fn default_starts(topology: &Topology, uavs: usize) -> (Vec<usize>, bool) {
    if let Some(base) = topology.index_of("0")
        && topology.degree(base) >= uavs
    {
        return (vec![base; uavs], true);
    }
    let mut order: Vec<usize> = (0..topology.node_count()).collect();
    order.sort_by_key(|&i| (std::cmp::Reverse(topology.degree(i)), i));
    order.truncate(uavs);
    (order, false)
}

/// Shortest distances in steps between all task nodes, row-major n × n.
fn step_matrix(topology: &Topology, segment_length: f64) -> Vec<u64> {
    let segments = super::file::edge_segments(topology, segment_length);
    let n = topology.node_count();
    let mut out = Vec::with_capacity(n * n);
    for s in 0..n {
        out.extend(step_distances(topology, &segments, &[s]));
    }
    out
}

/// A closed walk through every task node: the tour order, its length in steps, and the
/// shortest distances in steps it was built on.
struct Walk {
    tour: Vec<usize>,
    steps: u64,
    /// Row-major n × n.
    dist: Vec<u64>,
}

/// A nearest-neighbour tour over the shortest paths (from node 0), improved by 2-opt until
/// no move shortens it.
fn closed_walk(topology: &Topology, segment_length: f64) -> Walk {
    let n = topology.node_count();
    if n < 2 {
        return Walk {
            tour: (0..n).collect(),
            steps: 0,
            dist: vec![0; n * n],
        };
    }
    let d = step_matrix(topology, segment_length);
    let at = |a: usize, b: usize| d[a * n + b];
    // Nearest neighbour.
    let mut tour = Vec::with_capacity(n);
    let mut used = vec![false; n];
    let mut cur = 0;
    used[0] = true;
    tour.push(0);
    for _ in 1..n {
        let next = (0..n)
            .filter(|&j| !used[j])
            .min_by_key(|&j| (at(cur, j), j))
            .unwrap_or(0);
        used[next] = true;
        tour.push(next);
        cur = next;
    }
    // 2-opt on the closed tour: reverse tour[i+1..=j] when it shortens the walk.
    let mut improved = true;
    let mut passes = 0;
    while improved && passes < 100 {
        improved = false;
        passes += 1;
        for i in 0..n - 1 {
            for j in i + 2..n {
                let (a, b) = (tour[i], tour[i + 1]);
                let (c, e) = (tour[j], tour[(j + 1) % n]);
                if a == e {
                    continue;
                }
                let before = at(a, b).saturating_add(at(c, e));
                let after = at(a, c).saturating_add(at(b, e));
                if after < before {
                    tour[i + 1..=j].reverse();
                    improved = true;
                }
            }
        }
    }
    let steps = (0..n).fold(0u64, |acc, i| {
        acc.saturating_add(at(tour[i], tour[(i + 1) % n]))
    });
    Walk {
        tour,
        steps,
        dist: d,
    }
}

/// Length in steps of a closed walk through every task node: a nearest-neighbour tour over
/// the shortest paths (from node 0), improved by 2-opt until no move shortens it.
pub fn closed_walk_steps(topology: &Topology, segment_length: f64) -> u64 {
    closed_walk(topology, segment_length).steps
}

/// The graph's bounds on what a fleet can do (module docs).
struct Bounds {
    /// m_i: the shortest edge at each node, steps.
    shortest_edge: Vec<u64>,
    /// Σ_i m_i.
    walk_lower: u64,
    /// L.
    walk_steps: u64,
    /// C.
    cover_steps: u64,
    /// P: the longest piece of the cut behind C, steps.
    piece_steps: u64,
    /// Whether some node is a dead end (degree 1).
    dead_ends: bool,
}

impl Bounds {
    fn new(topology: &Topology, segments: &[u64], walk: &Walk, starts: &[usize]) -> Self {
        let n = topology.node_count();
        let mut shortest_edge = vec![u64::MAX; n];
        for (e, &s) in topology.edges().iter().zip(segments) {
            shortest_edge[e.a] = shortest_edge[e.a].min(s);
            shortest_edge[e.b] = shortest_edge[e.b].min(s);
        }
        for m in &mut shortest_edge {
            if *m == u64::MAX {
                *m = 0;
            }
        }
        let walk_lower = shortest_edge.iter().fold(0u64, |a, &m| a.saturating_add(m));
        let (cover_steps, piece_steps) = cover_steps(walk, starts);
        Bounds {
            shortest_edge,
            walk_lower,
            walk_steps: walk.steps,
            cover_steps,
            piece_steps,
            dead_ends: (0..n).any(|i| topology.degree(i) == 1),
        }
    }

    /// T = max(⌈1.5 L / M⌉, C − 1), and on a graph with dead ends at least 2 P, at least
    /// one step. A walk into a dead end comes back over the same edges, so UAVs spread on
    /// one walk meet head-on there (and the builder lets one UAV at a time into a dead-end
    /// corridor); each UAV shuttling along its own piece of the cut revisits it every 2 P.
    fn auto_period_steps(&self, uavs: usize) -> u64 {
        let spread = (AUTO_PERIOD_FACTOR * self.walk_steps as f64 / uavs.max(1) as f64).ceil();
        let shuttle = if self.dead_ends && uavs > 1 {
            2 * self.piece_steps
        } else {
            0
        };
        (spread as u64)
            .max(self.cover_steps.saturating_sub(1))
            .max(shuttle)
            .max(1)
    }

    /// The least K in which M UAVs can arrive at every node that is no start: each such
    /// arrival is a distinct flight over an edge of that node, at least m_i segments, and
    /// the fleet flies M segments a step after step 1.
    fn cover_lower(&self, starts: &[usize], uavs: usize) -> u64 {
        let need = self
            .shortest_edge
            .iter()
            .enumerate()
            .filter(|(i, _)| !starts.contains(i))
            .fold(0u64, |a, (_, &m)| a.saturating_add(m));
        need.div_ceil(uavs.max(1) as u64) + 1
    }
}

/// C: the steps (K) of a plan that visits every task node once: the closed walk cut into
/// at most M pieces of consecutive tour nodes, each flown by its own UAV after a shortest
/// path from its start to one end of the piece. The least bottleneck over every rotation
/// of the tour is found by bisection; the cut of one rotation is greedy, so C is an upper
/// bound of what the best plan needs (ignoring collisions), plus one for the start step.
/// Also returns the longest piece of that cut, steps.
fn cover_steps(walk: &Walk, starts: &[usize]) -> (u64, u64) {
    let n = walk.tour.len();
    if n < 2 || starts.is_empty() {
        return (1, 0);
    }
    let (mut lo, mut hi) = (
        0u64,
        walk.steps
            .saturating_add(walk.dist.iter().copied().max().unwrap_or(0)),
    );
    while lo < hi {
        let mid = lo + (hi - lo) / 2;
        if cover_within(walk, starts, mid).is_some() {
            hi = mid;
        } else {
            lo = mid + 1;
        }
    }
    (lo + 1, cover_within(walk, starts, lo).unwrap_or(walk.steps))
}

/// Whether some rotation of the tour cuts into pieces that distinct UAVs fly within
/// `bound` steps each.
fn cover_within(walk: &Walk, starts: &[usize], bound: u64) -> Option<u64> {
    let n = walk.tour.len();
    let d = |a: usize, b: usize| walk.dist[a * n + b];
    let cost = |s: usize, first: usize, last: usize, len: u64| {
        d(s, first).min(d(s, last)).saturating_add(len)
    };
    let mut pieces: Vec<Piece> = Vec::with_capacity(starts.len());
    for r in 0..n {
        pieces.clear();
        let mut pos = 0;
        let mut ok = true;
        while pos < n {
            if pieces.len() == starts.len() {
                ok = false;
                break;
            }
            let first = walk.tour[(r + pos) % n];
            if !starts.iter().any(|&s| d(s, first) <= bound) {
                ok = false;
                break;
            }
            let (mut last, mut len) = (first, 0u64);
            pos += 1;
            while pos < n {
                let next = walk.tour[(r + pos) % n];
                let l = len.saturating_add(d(last, next));
                if !starts.iter().any(|&s| cost(s, first, next, l) <= bound) {
                    break;
                }
                last = next;
                len = l;
                pos += 1;
            }
            pieces.push((first, last, len));
        }
        if ok
            && assign(&pieces, starts, &|s, p: &Piece| {
                cost(s, p.0, p.1, p.2) <= bound
            })
        {
            return Some(pieces.iter().map(|p| p.2).max().unwrap_or(0));
        }
    }
    None
}

/// A piece of the cut: first and last tour node, steps along the tour between them.
type Piece = (usize, usize, u64);

/// Whether every piece gets its own UAV that can fly it (augmenting paths; M is small).
fn assign(pieces: &[Piece], starts: &[usize], can: &dyn Fn(usize, &Piece) -> bool) -> bool {
    fn augment(
        p: usize,
        pieces: &[Piece],
        starts: &[usize],
        can: &dyn Fn(usize, &Piece) -> bool,
        owner: &mut [usize],
        seen: &mut [bool],
    ) -> bool {
        for (u, &s) in starts.iter().enumerate() {
            if seen[u] || !can(s, &pieces[p]) {
                continue;
            }
            seen[u] = true;
            if owner[u] == usize::MAX || augment(owner[u], pieces, starts, can, owner, seen) {
                owner[u] = p;
                return true;
            }
        }
        false
    }
    let mut owner = vec![usize::MAX; starts.len()];
    (0..pieces.len()).all(|p| {
        let mut seen = vec![false; starts.len()];
        augment(p, pieces, starts, can, &mut owner, &mut seen)
    })
}

/// The period of [`PeriodRule::Auto`], seconds: [`AUTO_PERIOD_FACTOR`] × L / M with L the
/// [`closed_walk_steps`], rounded up to whole steps (at least one).
pub fn auto_period(topology: &Topology, segment_length: f64, speed: f64, uavs: usize) -> f64 {
    let walk = closed_walk_steps(topology, segment_length) as f64;
    let steps = (AUTO_PERIOD_FACTOR * walk / uavs.max(1) as f64)
        .ceil()
        .max(1.0);
    steps * (segment_length / speed)
}

#[cfg(test)]
mod tests {
    use super::*;

    macro_rules! map {
        ($name:literal) => {
            concat!(
                env!("CARGO_MANIFEST_DIR"),
                "/../../configs/maps/patrolling_sim/",
                $name
            )
        };
    }

    /// Imports `file` and checks that the scenario validates, round-trips through TOML and
    /// discretises.
    #[track_caller]
    fn check(file: &str, scale: f64, uavs: usize) -> Scenario {
        let s = from_patrolling_sim(Path::new(file), scale, PeriodRule::Auto, uavs, 500)
            .unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(s.uav_count(), uavs);
        let c = s.step_seconds();
        for &p in &s.periods {
            assert!(p > 0.0 && (p / c).fract() == 0.0, "period {p}");
        }
        let text = s.to_toml_string();
        let back = Scenario::from_toml_str(&text, "import.toml").unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(back.to_toml_string(), text);
        assert_eq!(back.topology.edges(), s.topology.edges());
        let problem = s.problem().unwrap();
        assert_eq!(problem.instance.task_count, s.topology.node_count());
        s
    }

    #[test]
    fn all_four_maps_import() {
        let grid = check(map!("grid.graph"), 100.0, 3);
        assert_eq!(grid.name, "grid");
        assert_eq!(grid.topology.node_count(), 25);
        let example = check(map!("example.graph"), 30.0, 3);
        assert_eq!(example.topology.node_count(), 29);
        let cumberland = check(map!("cumberland.graph"), 50.0, 4);
        assert_eq!(cumberland.topology.node_count(), 40);
        let tree = check(map!("1r5.graph"), 80.0, 2);
        assert_eq!(tree.topology.node_count(), 12);
    }

    #[test]
    fn starts_shared_at_zero_or_spread() {
        // grid node 0 is a corner of the 5x5 lattice: degree 2.
        let two = check(map!("grid.graph"), 100.0, 2);
        assert!(two.shared_start);
        assert_eq!(two.starts, vec![0, 0]);
        let three = check(map!("grid.graph"), 100.0, 3);
        assert!(!three.shared_start);
        let mut distinct = three.starts.clone();
        distinct.dedup();
        assert_eq!(distinct.len(), 3);
        for &s in &three.starts {
            assert_eq!(three.topology.degree(s), 4);
        }
    }

    #[test]
    fn auto_period_on_the_grid() {
        // 25 nodes 570 m apart (76 px * 0.075 m/px * 100): 14 segments an edge, and a
        // closed walk of the 5x5 lattice needs at least 26 edges.
        let s = check(map!("grid.graph"), 100.0, 3);
        let walk = closed_walk_steps(&s.topology, 40.0);
        assert!(walk >= 26 * 14, "{walk}");
        assert!(walk <= 30 * 14, "{walk}");
        let expect = (1.5 * walk as f64 / 3.0).ceil() * 5.0;
        assert_eq!(s.periods[0], expect);
        assert!(s.periods.iter().all(|&p| p == expect));
    }

    #[test]
    fn fixed_periods_and_errors() {
        let text = std::fs::read_to_string(map!("grid.graph")).unwrap();
        let s = from_patrolling_sim_str(&text, "grid", 100.0, PeriodRule::Fixed(600.0), 3, 500)
            .unwrap();
        assert!(s.periods.iter().all(|&p| p == 600.0));
        let tiny = from_patrolling_sim_str(&text, "grid", 100.0, PeriodRule::Fixed(5e-324), 3, 500)
            .unwrap_err()
            .to_string();
        assert!(
            tiny.contains("period 5e-324 s is out of the range"),
            "{tiny}"
        );
        let err = from_patrolling_sim_str(&text, "grid", 100.0, PeriodRule::Fixed(-1.0), 3, 500)
            .unwrap_err();
        assert!(matches!(err, ScenarioError::BadPeriod { .. }), "{err}");
        assert!(err.to_string().contains("periods"), "{err}");
        let err =
            from_patrolling_sim_str(&text, "grid", 100.0, PeriodRule::Auto, 0, 500).unwrap_err();
        assert!(matches!(err, ScenarioError::NoUavs { .. }), "{err}");
        let err =
            from_patrolling_sim_str(&text, "grid", 100.0, PeriodRule::Auto, 26, 500).unwrap_err();
        assert!(matches!(err, ScenarioError::TooManyUavs { .. }), "{err}");
        let err =
            from_patrolling_sim_str(&text, "grid", 100.0, PeriodRule::Auto, 3, 5).unwrap_err();
        assert!(
            matches!(err, ScenarioError::HorizonTooShort { .. }),
            "{err}"
        );
        assert!(
            err.to_string().starts_with("grid: horizon.steps: "),
            "{err}"
        );
        let err =
            from_patrolling_sim_str(&text, "grid", 100.0, PeriodRule::Auto, 3, 0).unwrap_err();
        assert!(matches!(err, ScenarioError::BadSteps { .. }), "{err}");
        let err = from_patrolling_sim_str(&text[..30], "grid", 1.0, PeriodRule::Auto, 3, 500)
            .unwrap_err();
        assert!(matches!(err, ScenarioError::Map { .. }), "{err}");
        let err = from_patrolling_sim(Path::new("/nonexistent.graph"), 1.0, PeriodRule::Auto, 1, 9)
            .unwrap_err();
        assert!(matches!(err, ScenarioError::Io { .. }), "{err}");
        let err =
            from_patrolling_sim_str(&text, "grid", 1e7, PeriodRule::Auto, 3, 500).unwrap_err();
        assert!(matches!(err, ScenarioError::TooFine { .. }), "{err}");
    }

    fn settings(scale: Option<f64>, uavs: usize, steps: Option<usize>) -> ImportSettings {
        ImportSettings {
            scale,
            periods: PeriodRule::Auto,
            uavs,
            steps,
        }
    }

    fn import(file: &str, s: &ImportSettings) -> Imported {
        import_patrolling_sim(Path::new(file), s).unwrap_or_else(|e| panic!("{e}"))
    }

    /// A ring of `n` nodes, one segment (40 m) an edge.
    fn ring(n: usize) -> Topology {
        let nodes = (0..n)
            .map(|i| omaco_graph::Node {
                id: i.to_string(),
                x: 40.0 * i as f64,
                y: 0.0,
            })
            .collect();
        let edges: Vec<_> = (0..n)
            .map(|i| omaco_graph::EdgeInput {
                a: i,
                b: (i + 1) % n,
                length: Some(40.0),
            })
            .collect();
        Topology::new(nodes, &edges).unwrap()
    }

    #[test]
    fn auto_scale_gives_two_segments_and_no_more_than_needed() {
        // grid.graph at scale 1: every edge 76 px * 0.075 m/px = 5.7 m.
        let i = import(map!("grid.graph"), &settings(None, 3, None));
        let d = &i.derivation;
        assert!(d.scale_auto);
        assert_eq!(d.scale, (80.0f64 / 5.7).ceil());
        assert!(d.mean_edge >= 80.0, "{d:?}");
        assert!(d.mean_edge * (d.scale - 1.0) / d.scale < 80.0, "{d:?}");
        assert!(d.warnings.is_empty(), "{:?}", d.warnings);
        // Every shipped map gets there, whatever its unit.
        for (file, uavs) in [
            (map!("example.graph"), 3),
            (map!("cumberland.graph"), 3),
            (map!("1r5.graph"), 2),
        ] {
            let i = import(file, &settings(None, uavs, None));
            assert!(i.derivation.mean_edge >= 80.0, "{file}: {:?}", i.derivation);
        }
        assert_eq!(auto_scale(100.0, 40.0), 1.0);
        assert_eq!(auto_scale(40.0, 40.0), 2.0);
        assert_eq!(auto_scale(f64::NAN, 40.0), 1.0);
    }

    #[test]
    fn auto_horizon_and_periods_follow_the_bounds() {
        for (file, uavs) in [
            (map!("grid.graph"), 3),
            (map!("example.graph"), 3),
            (map!("cumberland.graph"), 5),
            (map!("1r5.graph"), 2),
        ] {
            let i = import(file, &settings(None, uavs, None));
            let (s, d) = (&i.scenario, &i.derivation);
            let t = d.auto_period_steps;
            assert_eq!(s.periods[0], t as f64 * s.step_seconds(), "{file}");
            // The spread along the walk and the first visits both fit in T.
            assert!(
                t as f64 >= 1.5 * d.walk_steps as f64 / uavs as f64,
                "{file}: {d:?}"
            );
            assert!(t + 1 >= d.cover_steps, "{file}: {d:?}");
            // Only the tree and the corridors of example have dead ends; there each UAV
            // can shuttle its own piece.
            let dead = s
                .topology
                .nodes()
                .iter()
                .enumerate()
                .any(|(i, _)| s.topology.degree(i) == 1);
            assert_eq!(d.dead_ends, dead, "{file}");
            if dead {
                assert!(t >= 2 * d.piece_steps && d.piece_steps > 0, "{file}: {d:?}");
            }
            // Lower bounds stay below what the construction reaches.
            assert!(d.walk_lower <= d.walk_steps, "{file}: {d:?}");
            assert!(d.rate_bound_steps <= t, "{file}: {d:?}");
            assert!(d.cover_lower <= d.cover_steps, "{file}: {d:?}");
            // At least four periods, the paper's K and the cover.
            assert!(d.steps_auto);
            assert!(s.steps > 4 * t as usize, "{file}: K {}", s.steps);
            assert!(s.steps >= 500 && s.steps as u64 >= d.cover_steps, "{file}");
            assert!(d.warnings.is_empty(), "{file}: {:?}", d.warnings);
            s.problem().unwrap();
        }
    }

    #[test]
    fn cover_steps_on_a_ring_by_hand() {
        let t = ring(12);
        let walk = closed_walk(&t, 40.0);
        assert_eq!(walk.steps, 12);
        // One UAV at 0 flies 11 edges to visit the other 11 nodes: K = 12.
        assert_eq!(cover_steps(&walk, &[0]).0, 12);
        // Two from a base split the ring, one each way: 6 and 5 edges.
        assert_eq!(cover_steps(&walk, &[0, 0]).0, 7);
        // Three spread evenly: 3 edges each at most (0..3, 4..7 from 4, 8..11 from 8).
        assert_eq!(cover_steps(&walk, &[0, 4, 8]), (4, 3));
        let segments = vec![1; 12];
        let b = Bounds::new(&t, &segments, &walk, &[0, 0]);
        assert_eq!(b.walk_lower, 12);
        // 11 arrivals of one segment each, two UAVs: 6 flying steps after step 1.
        assert_eq!(b.cover_lower(&[0, 0], 2), 7);
        // T = max(⌈1.5 · 12 / 2⌉, 7 - 1) = 9.
        assert_eq!(b.auto_period_steps(2), 9);
    }

    #[test]
    fn a_fleet_that_cannot_visit_every_node_is_refused() {
        // grid at scale 100: 14 segments an edge; the far corner is 8 edges (112 steps)
        // from the start, so 200 steps pass constraint (3) node by node, but one UAV must
        // arrive at 24 nodes over edges of 14 segments: 24 · 14 + 1 = 337 steps.
        let text = std::fs::read_to_string(map!("grid.graph")).unwrap();
        let err = import_patrolling_sim_str(&text, "grid", &settings(Some(100.0), 1, Some(200)))
            .unwrap_err();
        match &err {
            ScenarioError::FleetCannotCover { needed, uavs, .. } => {
                assert_eq!((*needed, *uavs), (337, 1));
            }
            other => panic!("{other}"),
        }
        assert!(
            err.to_string().starts_with("grid: horizon.steps: "),
            "{err}"
        );
        assert!(err.to_string().contains("337"), "{err}");
        // Enough for the count but under the construction: accepted with a warning.
        let i =
            import_patrolling_sim_str(&text, "grid", &settings(Some(100.0), 1, Some(340))).unwrap();
        assert!(i.derivation.cover_steps > 340, "{:?}", i.derivation);
        assert!(
            i.derivation
                .warnings
                .iter()
                .any(|w| matches!(w, ImportWarning::MayNotCover { steps: 340, .. })),
            "{:?}",
            i.derivation.warnings
        );
    }

    #[test]
    fn given_values_that_hurt_are_warned_about() {
        let text = std::fs::read_to_string(map!("grid.graph")).unwrap();
        // Scale 1: every edge one step.
        let i =
            import_patrolling_sim_str(&text, "grid", &settings(Some(1.0), 3, Some(500))).unwrap();
        let w = &i.derivation.warnings;
        assert!(
            w.iter().any(
                |w| matches!(w, ImportWarning::ShortEdges { suggested_scale, .. }
                if *suggested_scale == (80.0f64 / 5.7).ceil())
            ),
            "{w:?}"
        );
        assert!(w[0].to_string().contains("--scale 15"), "{}", w[0]);
        // A horizon of two periods.
        let auto =
            import_patrolling_sim_str(&text, "grid", &settings(Some(100.0), 3, None)).unwrap();
        let t = auto.derivation.auto_period_steps as usize;
        let i = import_patrolling_sim_str(&text, "grid", &settings(Some(100.0), 3, Some(2 * t)))
            .unwrap();
        let few = i
            .derivation
            .warnings
            .iter()
            .find(|w| matches!(w, ImportWarning::FewPeriods { .. }))
            .expect("few periods");
        assert!(
            few.to_string()
                .contains(&format!("--steps {}", auto.scenario.steps)),
            "{few}"
        );
        // A period that three UAVs cannot keep: 14 segments an edge, 25 nodes.
        let mut fixed = settings(Some(100.0), 3, None);
        fixed.periods = PeriodRule::Fixed(5.0 * 20.0);
        let i = import_patrolling_sim_str(&text, "grid", &fixed).unwrap();
        assert_eq!(i.derivation.rate_bound_steps, (25u64 * 14).div_ceil(3));
        assert!(
            i.derivation
                .warnings
                .iter()
                .any(|w| matches!(w, ImportWarning::PeriodUnderRate { .. })),
            "{:?}",
            i.derivation.warnings
        );
        // The given horizon is kept, the given period sets the automatic one.
        assert!(i.scenario.steps > 4 * 20);
    }
}
