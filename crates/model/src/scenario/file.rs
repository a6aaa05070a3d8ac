//! The TOML layer of scenario files (`shared/spec/scenario-format.md`, user guide in
//! `docs/scenarios.md`).
//!
//! Reading is done in two passes, the low/high split of the workspace:
//!
//! 1. serde turns the text into private `Raw*` structs whose every value is a
//!    [`toml::Spanned`], with `deny_unknown_fields` everywhere. A TOML error (syntax, type,
//!    unknown or missing key) is turned into a [`ScenarioError`] whose key path is found by
//!    walking the spanned document ([`toml::de::DeTable`]) for the entry at the error's
//!    byte offset.
//! 2. Every value is checked with its key and line, the topology is built (its errors
//!    mapped back to keys), and the checks that need the whole scenario run last (shared
//!    starts against degrees, the horizon against the distances). Only then is a
//!    [`Scenario`] made, so no lower layer ever sees an unchecked value.
//!
//! Nothing here panics on any input: every index into the text is clamped, every count is
//! bounded ([`MAX_STEPS`], [`MAX_VIRTUAL_NODES`]) before anything is allocated from it.

use std::collections::{BinaryHeap, HashMap};
use std::fmt;
use std::ops::Range;
use std::path::Path;

use omaco_graph::{EdgeInput, Node, Topology, euclid, number, segment_count};
use serde::Deserialize;
use serde::de::{self, Deserializer, SeqAccess, Visitor};
use toml::Spanned;
use toml::de::{DeTable, DeValue};

use super::{Pheromone, Scenario, SolverTable};
use crate::{CostSettings, HorizonMode, Reading};

/// The most steps a horizon may have; larger values are refused before anything is
/// allocated from them.
pub const MAX_STEPS: usize = 10_000_000;

/// The most virtual nodes the discretisation of a scenario may create (δ too small for the
/// site is refused rather than exhausting memory).
pub const MAX_VIRTUAL_NODES: u64 = 20_000_000;

/// A count of virtual nodes for a message: one that saturated says only that it is beyond
/// counting.
fn count(v: u64) -> String {
    if v == u64::MAX {
        "more than 10¹⁹".into()
    } else {
        v.to_string()
    }
}

/// Shortest step c = δ / v, period and horizon the model computes with, seconds: below,
/// ratios such as waiting time over period overflow once squared and summed.
pub const MIN_SECONDS: f64 = 1e-6;
/// Longest step, period and horizon c · K, seconds (~30,000 years): beyond, squared
/// waiting times summed over the horizon overflow.
pub const MAX_SECONDS: f64 = 1e12;
/// Largest |x|, |y| of a node, metres: distances between any two stay finite (and far
/// beyond any site on Earth).
pub const MAX_COORDINATE: f64 = 1e15;
/// The most ants `solver.ants` (or `--ants`) may ask for: each ant holds a whole joint
/// plan, all allocated up front (the paper uses 15).
pub const MAX_ANTS: usize = 10_000;
/// The most iterations `solver.iterations` (or `--iterations`) may ask for: at a
/// microsecond each, more would run for over a quarter of an hour on any scenario.
pub const MAX_ITERATIONS: usize = 1_000_000_000;

/// The most edges `edges = "complete"` may create (about 1400 nodes).
pub const MAX_EDGES: u64 = 1_000_000;

/// Where a refused value sits: the file, the line where known, and the key
/// (`fleet.starts[2]`, `graph.edges[3].b`, `nodes[4].period`; empty for the whole file).
///
/// Displays as the prefix of an error message: `file:12: nodes[4].period: `.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Location {
    pub file: String,
    /// 1-based line, where the TOML parser gave a span.
    pub line: Option<usize>,
    pub key: String,
}

impl fmt::Display for Location {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.file)?;
        if let Some(line) = self.line {
            write!(f, ":{line}")?;
        }
        f.write_str(": ")?;
        if !self.key.is_empty() {
            write!(f, "{}: ", self.key)?;
        }
        Ok(())
    }
}

/// The two starts of [`ScenarioError::StartsCollide`].
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct CollidingStarts {
    pub first: usize,
    pub second: usize,
    pub a: String,
    pub b: String,
    pub node: String,
    pub segments: u64,
}

/// Why a scenario file (or an imported map) was refused. Every variant but [`Io`] and
/// [`Map`] carries the [`Location`] of the offending value; the message starts with it.
///
/// [`Io`]: ScenarioError::Io
/// [`Map`]: ScenarioError::Map
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ScenarioError {
    #[error("{path}: cannot read the file: {source}")]
    Io {
        path: String,
        #[source]
        source: std::io::Error,
    },
    /// The patrolling_sim map of an import could not be read.
    #[error("{path}: {message}")]
    Map { path: String, message: String },
    /// Not valid TOML, or a value of the wrong type.
    #[error("{at}{message}")]
    Syntax { at: Location, message: String },
    #[error("{at}unknown key `{name}`; {expected}")]
    UnknownKey {
        at: Location,
        name: String,
        expected: String,
    },
    #[error("{at}required key is missing")]
    MissingKey { at: Location },
    #[error("{at}name must not be empty")]
    EmptyName { at: Location },
    #[error("{at}segment_length must be finite and > 0, found {}", number(*.value))]
    BadSegmentLength { at: Location, value: f64 },
    #[error("{at}speed must be finite and > 0, found {}", number(*.value))]
    BadSpeed { at: Location, value: f64 },
    #[error(
        "{at}segment length {} m cuts the edges into {} virtual nodes, more than \
         {MAX_VIRTUAL_NODES}; use a larger segment_length (for an imported map, a smaller \
         --scale)",
        number(*.segment_length),
        count(*.virtual_nodes)
    )]
    TooFine {
        at: Location,
        segment_length: f64,
        virtual_nodes: u64,
    },
    #[error("{at}the scenario has no task nodes; add [[nodes]] tables")]
    NoNodes { at: Location },
    #[error("{at}node id must not be empty")]
    EmptyId { at: Location },
    #[error("{at}node id {id:?} is used twice (first by {first})")]
    DuplicateId {
        at: Location,
        id: String,
        first: String,
    },
    #[error("{at}coordinate must be finite, found {}", number(*.value))]
    NonFiniteCoordinate { at: Location, value: f64 },
    #[error("{at}period must be > 0 and finite, found {}", number(*.value))]
    BadPeriod { at: Location, value: f64 },
    #[error("{at}uavs must be >= 1, found {value}")]
    NoUavs { at: Location, value: i64 },
    #[error("{at}{uavs} UAVs but only {nodes} task nodes; at most one UAV per task node")]
    TooManyUavs {
        at: Location,
        uavs: usize,
        nodes: usize,
    },
    #[error("{at}give either `start` (one start for all UAVs) or `starts` (one per UAV), not both")]
    BothStarts { at: Location },
    #[error("{at}give `start` (one start for all UAVs) or `starts` (one per UAV)")]
    NoStart { at: Location },
    #[error("{at}starts lists {found} start(s) but uavs = {uavs}; give one per UAV")]
    StartsLength {
        at: Location,
        found: usize,
        uavs: usize,
    },
    #[error("{at}start {id:?} is not a task node")]
    UnknownStart { at: Location, id: String },
    #[error(
        "{at}{uavs} UAV(s) start at {id:?}, which has only {degree} edge(s); UAVs that share a \
         start must leave it on distinct edges (model.md, constraint (5))"
    )]
    StartOverShared {
        at: Location,
        id: String,
        uavs: usize,
        degree: usize,
    },
    #[error("{at}start {id:?} has no edge: a UAV there cannot fly anywhere")]
    StartIsolated { at: Location, id: String },
    #[error(
        "{at}UAVs {} and {} start on dead ends {:?} and {:?} whose only edges reach {:?} after \
         the same {} segment(s): both must be there at step {step}, which constraint (2) forbids",
        .pair.first, .pair.second, .pair.a, .pair.b, .pair.node, .pair.segments
    )]
    StartsCollide {
        at: Location,
        step: u64,
        /// Boxed: the error type stays small for the common variants.
        pair: Box<CollidingStarts>,
    },
    #[error("{at}steps must be between 1 and {MAX_STEPS}, found {value}")]
    BadSteps { at: Location, value: i64 },
    #[error(
        "{at}{steps} steps are too few: task node {node:?} is {distance} steps from the nearest \
         start, so visiting it needs at least {needed} steps"
    )]
    HorizonTooShort {
        at: Location,
        steps: usize,
        node: String,
        distance: u64,
        needed: u64,
    },
    /// The fleet flies too few segments in K steps to arrive at every task node: each
    /// node that is no start needs its own arrival over one of its edges.
    #[error(
        "{at}{steps} steps are too few for {uavs} UAVs to visit all {nodes} task nodes: \
         every plan needs at least {needed} steps; raise the steps or the number of UAVs"
    )]
    FleetCannotCover {
        at: Location,
        steps: usize,
        uavs: usize,
        nodes: usize,
        needed: u64,
    },
    #[error("{at}mode must be \"once\" or \"loop\", found {value:?}")]
    BadMode { at: Location, value: String },
    /// A loop plan brings every UAV home at step K + 1: two on one start would arrive there
    /// at one step.
    #[error(
        "{at}UAVs {first} and {second} share start {id:?}: in a loop every UAV is back at its \
         start at step K + 1 (step 1 of the next lap), and two arrivals at one node at one step \
         break constraint (2); the common base exists only at a cold start's takeoff, so give \
         each UAV its own start"
    )]
    LoopSharedStart {
        at: Location,
        id: String,
        first: usize,
        second: usize,
    },
    #[error(
        "{at}no loop of {} steps leaves start {:?} of UAV {} and comes back: {}",
        .failure.steps, .failure.id, .failure.uav, .failure.why
    )]
    NoLoop {
        at: Location,
        /// Boxed: the error type stays small for the common variants.
        failure: Box<LoopFailure>,
    },
    #[error("{at}weight must be in [0, 1], found {}", number(*.value))]
    BadWeight { at: Location, value: f64 },
    #[error("{at}reading must be \"paper\" or \"with-tail\", found {value:?}")]
    BadReading { at: Location, value: String },
    #[error(
        "{at}a complete graph of this many nodes has {edges} edges, more than {MAX_EDGES}; give \
         an edge list"
    )]
    TooManyEdges { at: Location, edges: u64 },
    #[error("{at}edges must be \"complete\" or a list of edges, found {value:?}")]
    BadEdges { at: Location, value: String },
    #[error("{at}edge names node {id:?}, which is not a task node")]
    UnknownNode { at: Location, id: String },
    #[error("{at}edge joins node {id:?} to itself")]
    SelfLoop { at: Location, id: String },
    #[error("{at}edge between {a:?} and {b:?} is listed twice (first as graph.edges[{first}])")]
    DuplicateEdge {
        at: Location,
        a: String,
        b: String,
        /// Index of the first listing.
        first: usize,
    },
    #[error("{at}edge length must be finite and > 0, found {}", number(*.value))]
    BadEdgeLength { at: Location, value: f64 },
    #[error(
        "{at}nodes {a:?} and {b:?} are at the same position, so their straight edge has length \
         0; move one or give the edge a length"
    )]
    CoincidentNodes { at: Location, a: String, b: String },
    #[error("{at}the graph is not connected: node {unreachable:?} cannot be reached from {from:?}")]
    NotConnected {
        at: Location,
        from: String,
        unreachable: String,
    },
    #[error("{at}{message}")]
    BadSolver { at: Location, message: String },
    /// A value that is valid alone but makes a derived quantity (the step c = δ / v, the
    /// horizon in seconds, a distance) unrepresentable or meaningless.
    #[error("{at}{message}")]
    BadValue { at: Location, message: String },
    /// A topology error with no better mapping (kept for errors added to omaco-graph later).
    #[error("{at}{source}")]
    Graph {
        at: Location,
        #[source]
        source: Box<omaco_graph::Error>,
    },
}

impl ScenarioError {
    /// Where the refused value sits, for every variant that knows it.
    pub fn location(&self) -> Option<&Location> {
        use ScenarioError::*;
        match self {
            Io { .. } | Map { .. } => None,
            Syntax { at, .. }
            | UnknownKey { at, .. }
            | MissingKey { at }
            | EmptyName { at }
            | BadSegmentLength { at, .. }
            | BadSpeed { at, .. }
            | TooFine { at, .. }
            | NoNodes { at }
            | EmptyId { at }
            | DuplicateId { at, .. }
            | NonFiniteCoordinate { at, .. }
            | BadPeriod { at, .. }
            | NoUavs { at, .. }
            | TooManyUavs { at, .. }
            | BothStarts { at }
            | NoStart { at }
            | StartsLength { at, .. }
            | UnknownStart { at, .. }
            | StartOverShared { at, .. }
            | StartIsolated { at, .. }
            | StartsCollide { at, .. }
            | BadSteps { at, .. }
            | HorizonTooShort { at, .. }
            | FleetCannotCover { at, .. }
            | BadMode { at, .. }
            | LoopSharedStart { at, .. }
            | NoLoop { at, .. }
            | BadWeight { at, .. }
            | BadReading { at, .. }
            | BadEdges { at, .. }
            | TooManyEdges { at, .. }
            | UnknownNode { at, .. }
            | SelfLoop { at, .. }
            | DuplicateEdge { at, .. }
            | BadEdgeLength { at, .. }
            | CoincidentNodes { at, .. }
            | NotConnected { at, .. }
            | BadSolver { at, .. }
            | BadValue { at, .. }
            | Graph { at, .. } => Some(at),
        }
    }
}

// ---------------------------------------------------------------------------------------
// Raw file layout (pass 1).

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawFile {
    #[serde(default)]
    name: Option<Spanned<String>>,
    world: Spanned<RawWorld>,
    fleet: Spanned<RawFleet>,
    horizon: Spanned<RawHorizon>,
    #[serde(default)]
    cost: Option<Spanned<RawCost>>,
    graph: Spanned<RawGraph>,
    nodes: Spanned<Vec<Spanned<RawNode>>>,
    #[serde(default)]
    solver: Option<Spanned<RawSolver>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawWorld {
    segment_length: Spanned<f64>,
    speed: Spanned<f64>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawFleet {
    uavs: Spanned<i64>,
    #[serde(default)]
    start: Option<Spanned<String>>,
    #[serde(default)]
    starts: Option<Spanned<Vec<Spanned<String>>>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawHorizon {
    steps: Spanned<i64>,
    #[serde(default)]
    mode: Option<Spanned<String>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawCost {
    #[serde(default)]
    weight: Option<Spanned<f64>>,
    #[serde(default)]
    reading: Option<Spanned<String>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawGraph {
    edges: Spanned<RawEdges>,
}

/// `edges = "complete"` or a list of edge tables.
enum RawEdges {
    Named(String),
    List(Vec<Spanned<RawEdge>>),
}

impl<'de> Deserialize<'de> for RawEdges {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct EdgesVisitor;
        impl<'de> Visitor<'de> for EdgesVisitor {
            type Value = RawEdges;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("\"complete\" or an array of edge tables {a, b, length?}")
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<RawEdges, E> {
                Ok(RawEdges::Named(v.to_string()))
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<RawEdges, A::Error> {
                let mut out = Vec::new();
                while let Some(edge) = seq.next_element::<Spanned<RawEdge>>()? {
                    out.push(edge);
                }
                Ok(RawEdges::List(out))
            }
        }
        deserializer.deserialize_any(EdgesVisitor)
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawEdge {
    a: Spanned<String>,
    b: Spanned<String>,
    #[serde(default)]
    length: Option<Spanned<f64>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawNode {
    id: Spanned<String>,
    x: Spanned<f64>,
    y: Spanned<f64>,
    period: Spanned<f64>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawSolver {
    #[serde(default)]
    name: Option<Spanned<String>>,
    #[serde(default)]
    seed: Option<Spanned<u64>>,
    #[serde(default)]
    ants: Option<Spanned<i64>>,
    #[serde(default)]
    iterations: Option<Spanned<i64>>,
    #[serde(default)]
    alpha: Option<Spanned<f64>>,
    #[serde(default)]
    beta: Option<Spanned<f64>>,
    #[serde(default)]
    rho: Option<Spanned<f64>>,
    #[serde(default)]
    q: Option<Spanned<f64>>,
    #[serde(default)]
    pheromone: Option<Spanned<String>>,
}

// ---------------------------------------------------------------------------------------
// Locations.

/// The file being read and its text, to turn byte spans into lines.
struct Source<'a> {
    file: &'a str,
    text: &'a str,
}

impl Source<'_> {
    fn line(&self, offset: usize) -> usize {
        let bytes = self.text.as_bytes();
        let end = offset.min(bytes.len());
        bytes[..end].iter().filter(|&&b| b == b'\n').count() + 1
    }

    fn at(&self, key: impl Into<String>, span: Option<Range<usize>>) -> Location {
        Location {
            file: self.file.to_string(),
            line: span.map(|s| self.line(s.start)),
            key: key.into(),
        }
    }

    fn spanned<T>(&self, key: impl Into<String>, value: &Spanned<T>) -> Location {
        self.at(key, Some(value.span()))
    }

    /// A TOML error of pass 1 as a [`ScenarioError`] with the key it concerns.
    fn toml_error(&self, error: &toml::de::Error) -> ScenarioError {
        let message = error.message().trim().to_string();
        let span = error.span();
        let path = span.as_ref().and_then(|s| key_path_at(self.text, s.start));
        if let Some(field) = backticked(&message, "missing field `") {
            // The span is the table that lacks the key; an empty span is the whole file.
            let (line, parent) = match &span {
                Some(s) if !s.is_empty() => (Some(self.line(s.start)), path.unwrap_or_default()),
                _ => (None, String::new()),
            };
            let key = if parent.is_empty() {
                field.to_string()
            } else {
                format!("{parent}.{field}")
            };
            return ScenarioError::MissingKey {
                at: Location {
                    file: self.file.to_string(),
                    line,
                    key,
                },
            };
        }
        let at = self.at(path.unwrap_or_default(), span.clone());
        if let Some(name) = backticked(&message, "unknown field `") {
            let rest = message
                .split_once("`, ")
                .map(|(_, r)| r.to_string())
                .unwrap_or_else(|| "no keys are allowed here".to_string());
            return ScenarioError::UnknownKey {
                at,
                name: name.to_string(),
                expected: rest,
            };
        }
        let mut message = plain_words(&message);
        if at.key.is_empty()
            && let Some(s) = &span
        {
            // No key path (the text is not TOML): quote the line instead.
            let start = s.start.min(self.text.len());
            let from = self.text.as_bytes()[..start]
                .iter()
                .rposition(|&b| b == b'\n')
                .map_or(0, |i| i + 1);
            let line = self.text[from..].lines().next().unwrap_or("").trim();
            if !line.is_empty() {
                let shown: String = line.chars().take(60).collect();
                message = format!("{message} (in `{shown}`)");
            }
        }
        ScenarioError::Syntax { at, message }
    }
}

/// serde's type names in words a scenario author knows.
fn plain_words(message: &str) -> String {
    let mut out = String::with_capacity(message.len());
    let mut rest = message;
    // "struct RawWorld" -> "a table"
    while let Some(i) = rest.find("struct Raw") {
        out.push_str(&rest[..i]);
        out.push_str("a table");
        let tail = &rest[i + "struct Raw".len()..];
        let end = tail
            .find(|c: char| !c.is_ascii_alphanumeric())
            .unwrap_or(tail.len());
        rest = &tail[end..];
    }
    out.push_str(rest);
    out.replace("expected i64", "expected an integer")
        .replace("expected u64", "expected an integer >= 0")
        .replace("expected f64", "expected a number")
}

/// The text between `prefix` and the next backtick.
fn backticked<'m>(message: &'m str, prefix: &str) -> Option<&'m str> {
    let rest = message.strip_prefix(prefix)?;
    rest.split('`').next()
}

/// The key path (`nodes[4].period`) of the innermost entry of the document at byte
/// `offset`, if the text parses as TOML. Tables of `[[array]]` headers span only their
/// header, so every entry is looked at, not only those inside their parent's span; the
/// deepest match wins, then the shortest span.
fn key_path_at(text: &str, offset: usize) -> Option<String> {
    let root = DeTable::parse(text).ok()?;
    let mut best: Option<(usize, usize, String)> = None;
    walk_table(root.get_ref(), "", 0, offset, &mut best);
    best.map(|(_, _, path)| path)
}

/// The 1-based line of the value of `key` (a dotted path of tables, `solver.iterations`)
/// in the TOML `text`, for messages about values checked after reading (a planner name, a
/// run too long for its `[solver]` settings).
pub fn key_line(text: &str, key: &str) -> Option<usize> {
    let root = DeTable::parse(text).ok()?;
    let mut table = root.get_ref();
    let parts: Vec<&str> = key.split('.').collect();
    for (i, part) in parts.iter().enumerate() {
        let (_, value) = table.iter().find(|(k, _)| &**k.get_ref() == *part)?;
        if i + 1 == parts.len() {
            let src = Source { file: "", text };
            return Some(src.line(value.span().start));
        }
        match value.get_ref() {
            DeValue::Table(t) => table = t,
            _ => return None,
        }
    }
    None
}

fn covers(span: &Range<usize>, offset: usize) -> bool {
    span.start <= offset && (offset < span.end || offset == span.start)
}

fn offer(best: &mut Option<(usize, usize, String)>, depth: usize, span: &Range<usize>, path: &str) {
    let len = span.end.saturating_sub(span.start);
    let better = match best {
        None => true,
        Some((d, l, _)) => depth > *d || (depth == *d && len < *l),
    };
    if better {
        *best = Some((depth, len, path.to_string()));
    }
}

fn walk_table(
    table: &DeTable<'_>,
    prefix: &str,
    depth: usize,
    offset: usize,
    best: &mut Option<(usize, usize, String)>,
) {
    for (key, value) in table.iter() {
        let path = if prefix.is_empty() {
            key.get_ref().to_string()
        } else {
            format!("{prefix}.{}", key.get_ref())
        };
        for span in [key.span(), value.span()] {
            if covers(&span, offset) {
                offer(best, depth + 1, &span, &path);
            }
        }
        walk_value(value, &path, depth + 1, offset, best);
    }
}

fn walk_value(
    value: &Spanned<DeValue<'_>>,
    path: &str,
    depth: usize,
    offset: usize,
    best: &mut Option<(usize, usize, String)>,
) {
    match value.get_ref() {
        DeValue::Table(table) => walk_table(table, path, depth, offset, best),
        DeValue::Array(array) => {
            for (i, item) in array.iter().enumerate() {
                let item_path = format!("{path}[{i}]");
                let span = item.span();
                if covers(&span, offset) {
                    offer(best, depth + 1, &span, &item_path);
                }
                walk_value(item, &item_path, depth + 1, offset, best);
            }
        }
        _ => {}
    }
}

/// Lines and keys of the values the whole-scenario checks refer to. Imports have no lines.
pub(crate) struct Spots {
    pub file: String,
    pub fleet: Option<usize>,
    /// One per UAV: the key and line naming its start.
    pub starts: Vec<(String, Option<usize>)>,
    pub steps: Option<usize>,
    pub segment_length: Option<usize>,
}

impl Spots {
    /// Keys for a scenario that has no file (an import).
    pub(crate) fn unlocated(file: &str, uavs: usize, shared: bool) -> Self {
        Spots {
            file: file.to_string(),
            fleet: None,
            starts: (0..uavs)
                .map(|i| {
                    let key = if shared {
                        "fleet.start".to_string()
                    } else {
                        format!("fleet.starts[{i}]")
                    };
                    (key, None)
                })
                .collect(),
            steps: None,
            segment_length: None,
        }
    }

    fn at(&self, key: impl Into<String>, line: Option<usize>) -> Location {
        Location {
            file: self.file.clone(),
            line,
            key: key.into(),
        }
    }
}

// ---------------------------------------------------------------------------------------
// Checks shared by files and imports.

/// s = max(1, round(d / δ)) of every edge, in edge order.
pub(crate) fn edge_segments(topology: &Topology, segment_length: f64) -> Vec<u64> {
    topology
        .edges()
        .iter()
        .map(|e| segment_count(e.length, segment_length))
        .collect()
}

/// Shortest distances in segments (steps) from the nearest of `sources` to every node.
pub(crate) fn step_distances(topology: &Topology, segments: &[u64], sources: &[usize]) -> Vec<u64> {
    let n = topology.node_count();
    let mut adjacency: Vec<Vec<(usize, u64)>> = vec![Vec::new(); n];
    for (e, &s) in topology.edges().iter().zip(segments) {
        adjacency[e.a].push((e.b, s));
        adjacency[e.b].push((e.a, s));
    }
    let mut dist = vec![u64::MAX; n];
    let mut heap = BinaryHeap::new();
    for &s in sources {
        if s < n && dist[s] != 0 {
            dist[s] = 0;
            heap.push(std::cmp::Reverse((0u64, s)));
        }
    }
    while let Some(std::cmp::Reverse((d, v))) = heap.pop() {
        if d > dist[v] {
            continue;
        }
        for &(w, s) in &adjacency[v] {
            let nd = d.saturating_add(s);
            if nd < dist[w] {
                dist[w] = nd;
                heap.push(std::cmp::Reverse((nd, w)));
            }
        }
    }
    dist
}

/// δ must not cut the site into more than [`MAX_VIRTUAL_NODES`] virtual nodes.
pub(crate) fn check_fineness(
    topology: &Topology,
    segment_length: f64,
    spots: &Spots,
) -> Result<Vec<u64>, ScenarioError> {
    let segments = edge_segments(topology, segment_length);
    let virtual_nodes = segments
        .iter()
        .fold(0u64, |acc, &s| acc.saturating_add(s - 1));
    if virtual_nodes > MAX_VIRTUAL_NODES {
        return Err(ScenarioError::TooFine {
            at: spots.at("world.segment_length", spots.segment_length),
            segment_length,
            virtual_nodes,
        });
    }
    Ok(segments)
}

/// The checks that need the whole scenario: UAV count against task nodes, shared starts
/// against degrees (constraint (5)), and the horizon against the distances (constraint (3),
/// a necessary condition: every task node within K - 1 steps of some start).
pub(crate) fn check_whole(
    topology: &Topology,
    segment_length: f64,
    starts: &[usize],
    steps: usize,
    spots: &Spots,
) -> Result<(), ScenarioError> {
    let n = topology.node_count();
    if starts.len() > n {
        return Err(ScenarioError::TooManyUavs {
            at: spots.at("fleet.uavs", spots.fleet),
            uavs: starts.len(),
            nodes: n,
        });
    }
    let segments = check_fineness(topology, segment_length, spots)?;
    let mut sharing = vec![0usize; n];
    let start_key = |m: usize| {
        spots
            .starts
            .get(m)
            .cloned()
            .unwrap_or_else(|| ("fleet".to_string(), spots.fleet))
    };
    for (m, &s) in starts.iter().enumerate() {
        sharing[s] += 1;
        let degree = topology.degree(s);
        if degree == 0 {
            let (key, line) = start_key(m);
            return Err(ScenarioError::StartIsolated {
                at: spots.at(key, line),
                id: topology.nodes()[s].id.clone(),
            });
        }
        if sharing[s] > degree {
            let (key, line) = spots
                .starts
                .get(m)
                .cloned()
                .unwrap_or_else(|| ("fleet".to_string(), spots.fleet));
            let uavs = starts.iter().filter(|&&t| t == s).count();
            return Err(ScenarioError::StartOverShared {
                at: spots.at(key, line),
                id: topology.nodes()[s].id.clone(),
                uavs,
                degree,
            });
        }
    }
    // UAVs on distinct dead ends have one move each: two that reach the same node after the
    // same number of segments collide there whatever any planner does.
    let mut first_arrival: std::collections::HashMap<(usize, u64), usize> =
        std::collections::HashMap::new();
    for (m, &s) in starts.iter().enumerate() {
        if topology.degree(s) != 1 || sharing[s] != 1 {
            continue;
        }
        let Some((e, edge)) = topology
            .edges()
            .iter()
            .enumerate()
            .find(|(_, e)| e.a == s || e.b == s)
        else {
            continue;
        };
        let other = if edge.a == s { edge.b } else { edge.a };
        if 1 + segments[e] > steps as u64 {
            continue; // they would meet only after the horizon
        }
        let key = (other, segments[e]);
        if let Some(&first) = first_arrival.get(&key) {
            let (k, line) = start_key(m);
            return Err(ScenarioError::StartsCollide {
                at: spots.at(k, line),
                step: 1 + segments[e],
                pair: Box::new(CollidingStarts {
                    first: first + 1,
                    second: m + 1,
                    a: topology.nodes()[starts[first]].id.clone(),
                    b: topology.nodes()[s].id.clone(),
                    node: topology.nodes()[other].id.clone(),
                    segments: segments[e],
                }),
            });
        }
        first_arrival.insert(key, m);
    }
    let dist = step_distances(topology, &segments, starts);
    // UAVs stand on their starts at step 1, so a node d steps away is reached at step 1 + d.
    let reach = steps.saturating_sub(1) as u64;
    // The farthest node, the first of them on ties.
    let farthest = dist
        .iter()
        .enumerate()
        .max_by_key(|&(i, &d)| (d, std::cmp::Reverse(i)));
    if let Some((i, &d)) = farthest
        && d > reach
    {
        return Err(ScenarioError::HorizonTooShort {
            at: spots.at("horizon.steps", spots.steps),
            steps,
            node: topology.nodes()[i].id.clone(),
            distance: d,
            needed: d.saturating_add(1),
        });
    }
    Ok(())
}

/// Why a loop scenario's lap cannot close from a start (`ScenarioError::NoLoop`).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct LoopFailure {
    pub steps: usize,
    /// The start's node id.
    pub id: String,
    /// 1-based.
    pub uav: usize,
    pub why: String,
}

/// A loop scenario (`[horizon] mode = "loop"`): every UAV has a start of its own, and a
/// closed walk of exactly K segments leaves it and comes back (`crate::looping`).
pub(crate) fn check_loop(
    topology: &Topology,
    segment_length: f64,
    starts: &[usize],
    steps: usize,
    spots: &Spots,
    mode_at: Option<Location>,
) -> Result<(), ScenarioError> {
    let start_at = |m: usize| {
        let (key, line) = spots
            .starts
            .get(m)
            .cloned()
            .unwrap_or_else(|| ("fleet".to_string(), spots.fleet));
        spots.at(key, line)
    };
    let mut owner: std::collections::HashMap<usize, usize> = std::collections::HashMap::new();
    for (m, &s) in starts.iter().enumerate() {
        if let Some(&first) = owner.get(&s) {
            return Err(ScenarioError::LoopSharedStart {
                at: start_at(m),
                id: topology.nodes()[s].id.clone(),
                first: first + 1,
                second: m + 1,
            });
        }
        owner.insert(s, m);
    }
    let segments = edge_segments(topology, segment_length);
    let mut arcs: Vec<Vec<(usize, u64)>> = vec![Vec::new(); topology.node_count()];
    for (e, &sg) in topology.edges().iter().zip(&segments) {
        arcs[e.a].push((e.b, sg));
        arcs[e.b].push((e.a, sg));
    }
    for (m, &s) in starts.iter().enumerate() {
        if let Err(why) = crate::looping::closed_walk(&arcs, s, steps) {
            return Err(ScenarioError::NoLoop {
                at: mode_at
                    .clone()
                    .unwrap_or_else(|| spots.at("horizon.steps", spots.steps)),
                failure: Box::new(LoopFailure {
                    steps,
                    id: topology.nodes()[s].id.clone(),
                    uav: m + 1,
                    why: why.to_string(),
                }),
            });
        }
    }
    Ok(())
}

// ---------------------------------------------------------------------------------------
// Pass 2: checking and conversion.

fn check_positive(value: f64) -> bool {
    value.is_finite() && value > 0.0
}

fn convert(src: &Source<'_>, raw: RawFile) -> Result<Scenario, ScenarioError> {
    // name
    let name = match &raw.name {
        Some(n) => {
            if n.get_ref().trim().is_empty() {
                return Err(ScenarioError::EmptyName {
                    at: src.spanned("name", n),
                });
            }
            n.get_ref().clone()
        }
        None => Path::new(src.file)
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .filter(|s| !s.is_empty())
            .unwrap_or_else(|| "scenario".to_string()),
    };

    // [world]
    let world = raw.world.get_ref();
    let segment_length = *world.segment_length.get_ref();
    if !check_positive(segment_length) {
        return Err(ScenarioError::BadSegmentLength {
            at: src.spanned("world.segment_length", &world.segment_length),
            value: segment_length,
        });
    }
    let speed = *world.speed.get_ref();
    if !check_positive(speed) {
        return Err(ScenarioError::BadSpeed {
            at: src.spanned("world.speed", &world.speed),
            value: speed,
        });
    }

    // [[nodes]]
    let raw_nodes = raw.nodes.get_ref();
    if raw_nodes.is_empty() {
        return Err(ScenarioError::NoNodes {
            at: src.spanned("nodes", &raw.nodes),
        });
    }
    let mut index_of: HashMap<&str, usize> = HashMap::with_capacity(raw_nodes.len());
    let mut nodes = Vec::with_capacity(raw_nodes.len());
    let mut periods = Vec::with_capacity(raw_nodes.len());
    for (i, node) in raw_nodes.iter().enumerate() {
        let node = node.get_ref();
        let id = node.id.get_ref();
        if id.is_empty() {
            return Err(ScenarioError::EmptyId {
                at: src.spanned(format!("nodes[{i}].id"), &node.id),
            });
        }
        if let Some(&first) = index_of.get(id.as_str()) {
            let first_line = src.line(raw_nodes[first].get_ref().id.span().start);
            return Err(ScenarioError::DuplicateId {
                at: src.spanned(format!("nodes[{i}].id"), &node.id),
                id: id.clone(),
                first: format!("nodes[{first}] on line {first_line}"),
            });
        }
        index_of.insert(id.as_str(), i);
        for (axis, value) in [("x", &node.x), ("y", &node.y)] {
            if !value.get_ref().is_finite() {
                return Err(ScenarioError::NonFiniteCoordinate {
                    at: src.spanned(format!("nodes[{i}].{axis}"), value),
                    value: *value.get_ref(),
                });
            }
            if value.get_ref().abs() > MAX_COORDINATE {
                return Err(ScenarioError::BadValue {
                    at: src.spanned(format!("nodes[{i}].{axis}"), value),
                    message: format!(
                        "coordinate {} m is too far out: distances would overflow; \
                         coordinates must be within ±{} m",
                        number(*value.get_ref()),
                        number(MAX_COORDINATE)
                    ),
                });
            }
        }
        let period = *node.period.get_ref();
        if !check_positive(period) {
            return Err(ScenarioError::BadPeriod {
                at: src.spanned(format!("nodes[{i}].period"), &node.period),
                value: period,
            });
        }
        if !(MIN_SECONDS..=MAX_SECONDS).contains(&period) {
            return Err(ScenarioError::BadValue {
                at: src.spanned(format!("nodes[{i}].period"), &node.period),
                message: format!(
                    "period {} s is out of the range the costs can be computed in, \
                     [{}, {}] s",
                    number(period),
                    number(MIN_SECONDS),
                    number(MAX_SECONDS)
                ),
            });
        }
        nodes.push(Node {
            id: id.clone(),
            x: *node.x.get_ref(),
            y: *node.y.get_ref(),
        });
        periods.push(period);
    }

    // [fleet]
    let fleet = raw.fleet.get_ref();
    let fleet_line = Some(src.line(raw.fleet.span().start));
    let uavs_value = *fleet.uavs.get_ref();
    if uavs_value < 1 {
        return Err(ScenarioError::NoUavs {
            at: src.spanned("fleet.uavs", &fleet.uavs),
            value: uavs_value,
        });
    }
    let uavs = usize::try_from(uavs_value).unwrap_or(usize::MAX);
    if uavs > nodes.len() {
        return Err(ScenarioError::TooManyUavs {
            at: src.spanned("fleet.uavs", &fleet.uavs),
            uavs,
            nodes: nodes.len(),
        });
    }
    let resolve = |key: String, id: &Spanned<String>| -> Result<usize, ScenarioError> {
        index_of
            .get(id.get_ref().as_str())
            .copied()
            .ok_or_else(|| ScenarioError::UnknownStart {
                at: src.spanned(key, id),
                id: id.get_ref().clone(),
            })
    };
    let (starts, start_spots, shared_start) = match (&fleet.start, &fleet.starts) {
        (Some(_), Some(list)) => {
            return Err(ScenarioError::BothStarts {
                at: src.spanned("fleet.starts", list),
            });
        }
        (None, None) => {
            return Err(ScenarioError::NoStart {
                at: src.at("fleet", Some(raw.fleet.span())),
            });
        }
        (Some(start), None) => {
            let s = resolve("fleet.start".to_string(), start)?;
            let line = Some(src.line(start.span().start));
            (
                vec![s; uavs],
                vec![("fleet.start".to_string(), line); uavs],
                true,
            )
        }
        (None, Some(list)) => {
            if list.get_ref().len() != uavs {
                return Err(ScenarioError::StartsLength {
                    at: src.spanned("fleet.starts", list),
                    found: list.get_ref().len(),
                    uavs,
                });
            }
            let mut starts = Vec::with_capacity(uavs);
            let mut spots = Vec::with_capacity(uavs);
            for (m, id) in list.get_ref().iter().enumerate() {
                let key = format!("fleet.starts[{m}]");
                starts.push(resolve(key.clone(), id)?);
                spots.push((key, Some(src.line(id.span().start))));
            }
            (starts, spots, false)
        }
    };

    // [horizon]
    let horizon = raw.horizon.get_ref();
    let steps_value = *horizon.steps.get_ref();
    let steps = match usize::try_from(steps_value) {
        Ok(k) if (1..=MAX_STEPS).contains(&k) => k,
        _ => {
            return Err(ScenarioError::BadSteps {
                at: src.spanned("horizon.steps", &horizon.steps),
                value: steps_value,
            });
        }
    };

    // c = δ / v and the horizon c · K in seconds: each value may be fine alone and the
    // derived one inf, 0 or subnormal (speed = 5e-324), which no plan file can hold.
    let step = segment_length / speed;
    let span = step * steps as f64;
    if !(MIN_SECONDS..=MAX_SECONDS).contains(&step) || span.is_nan() || span > MAX_SECONDS {
        // Blame the more extreme of the two (the farther from 1 on a log scale).
        let (key, value) = if speed.ln().abs() > segment_length.ln().abs() {
            ("world.speed", &world.speed)
        } else {
            ("world.segment_length", &world.segment_length)
        };
        return Err(ScenarioError::BadValue {
            at: src.spanned(key, value),
            message: format!(
                "segment_length / speed = {} s per step (horizon {} s); a step must last \
                 between {} and {} s and the horizon at most {} s",
                number(step),
                number(step * steps as f64),
                number(MIN_SECONDS),
                number(MAX_SECONDS),
                number(MAX_SECONDS)
            ),
        });
    }

    // [cost]
    let mut cost = CostSettings::default();
    if let Some(mode) = &horizon.mode {
        cost.mode = HorizonMode::parse(mode.get_ref()).ok_or_else(|| ScenarioError::BadMode {
            at: src.spanned("horizon.mode", mode),
            value: mode.get_ref().clone(),
        })?;
    }
    if let Some(raw_cost) = &raw.cost {
        let raw_cost = raw_cost.get_ref();
        if let Some(w) = &raw_cost.weight {
            let value = *w.get_ref();
            if !(0.0..=1.0).contains(&value) {
                return Err(ScenarioError::BadWeight {
                    at: src.spanned("cost.weight", w),
                    value,
                });
            }
            cost.weight = value;
        }
        if let Some(r) = &raw_cost.reading {
            cost.reading =
                Reading::parse(r.get_ref()).ok_or_else(|| ScenarioError::BadReading {
                    at: src.spanned("cost.reading", r),
                    value: r.get_ref().clone(),
                })?;
        }
    }

    // [solver]
    let solver = match &raw.solver {
        Some(s) => convert_solver(src, s.get_ref())?,
        None => SolverTable::default(),
    };

    // [graph]
    let graph = raw.graph.get_ref();
    let edges_key_at = src.spanned("graph.edges", &graph.edges);
    let (complete, edge_inputs, listed): (bool, Vec<EdgeInput>, &[Spanned<RawEdge>]) =
        match graph.edges.get_ref() {
            RawEdges::Named(s) if s == "complete" => {
                let n = nodes.len() as u64;
                let count = n * n.saturating_sub(1) / 2;
                if count > MAX_EDGES {
                    return Err(ScenarioError::TooManyEdges {
                        at: edges_key_at,
                        edges: count,
                    });
                }
                let n = nodes.len();
                let mut inputs = Vec::with_capacity(count as usize);
                for a in 0..n {
                    for b in a + 1..n {
                        inputs.push(EdgeInput { a, b, length: None });
                    }
                }
                (true, inputs, &[])
            }
            RawEdges::Named(s) => {
                return Err(ScenarioError::BadEdges {
                    at: edges_key_at,
                    value: s.clone(),
                });
            }
            RawEdges::List(list) => {
                let mut inputs = Vec::with_capacity(list.len());
                for (i, edge) in list.iter().enumerate() {
                    let e = edge.get_ref();
                    let mut ends = [0usize; 2];
                    for (end, (which, id)) in ends.iter_mut().zip([("a", &e.a), ("b", &e.b)]) {
                        *end = *index_of.get(id.get_ref().as_str()).ok_or_else(|| {
                            ScenarioError::UnknownNode {
                                at: src.spanned(format!("graph.edges[{i}].{which}"), id),
                                id: id.get_ref().clone(),
                            }
                        })?;
                    }
                    inputs.push(EdgeInput {
                        a: ends[0],
                        b: ends[1],
                        length: e.length.as_ref().map(|l| *l.get_ref()),
                    });
                }
                (false, inputs, list.as_slice())
            }
        };
    // Where edge `index` of `edge_inputs` is written: its entry in the list, or for a
    // complete graph the second of its nodes.
    let edge_at = |index: usize| -> Location {
        if complete {
            edge_inputs
                .get(index)
                .and_then(|e| raw_nodes.get(e.b).map(|n| (e.b, n)))
                .map(|(b, n)| src.spanned(format!("nodes[{b}]"), n))
        } else {
            listed
                .get(index)
                .map(|e| src.spanned(format!("graph.edges[{index}]"), &e.get_ref().a))
        }
        .unwrap_or_else(|| edges_key_at.clone())
    };
    let topology = Topology::new(nodes, &edge_inputs).map_err(|error| {
        map_topology_error(error, &edge_inputs, &edge_at, &edges_key_at, src, raw_nodes)
    })?;

    let spots = Spots {
        file: src.file.to_string(),
        fleet: fleet_line,
        starts: start_spots,
        steps: Some(src.line(horizon.steps.span().start)),
        segment_length: Some(src.line(world.segment_length.span().start)),
    };
    check_whole(&topology, segment_length, &starts, steps, &spots)?;
    if cost.mode == HorizonMode::Loop {
        let mode_at = horizon
            .mode
            .as_ref()
            .map(|m| src.spanned("horizon.mode", m));
        check_loop(&topology, segment_length, &starts, steps, &spots, mode_at)?;
    }

    Ok(Scenario {
        name,
        topology,
        complete,
        periods,
        segment_length,
        speed,
        starts,
        shared_start,
        steps,
        cost,
        solver,
    })
}

/// An error of [`Topology::new`] with the key and line of what caused it.
fn map_topology_error(
    error: omaco_graph::Error,
    inputs: &[EdgeInput],
    edge_at: &dyn Fn(usize) -> Location,
    edges_at: &Location,
    src: &Source<'_>,
    raw_nodes: &[Spanned<RawNode>],
) -> ScenarioError {
    use omaco_graph::Error as G;
    let node_index = |id: &str| {
        raw_nodes
            .iter()
            .position(|n| n.get_ref().id.get_ref() == id)
    };
    match error {
        G::Empty => ScenarioError::NoNodes {
            at: edges_at.clone(),
        },
        G::DuplicateId { id, first, second } => ScenarioError::DuplicateId {
            at: raw_nodes
                .get(second)
                .map(|n| src.spanned(format!("nodes[{second}].id"), &n.get_ref().id))
                .unwrap_or_else(|| edges_at.clone()),
            id,
            first: format!("nodes[{first}]"),
        },
        G::NonFiniteCoordinate { id, x, y } => {
            let (axis, value) = if x.is_finite() { ("y", y) } else { ("x", x) };
            let at = node_index(&id)
                .map(|i| src.at(format!("nodes[{i}].{axis}"), Some(raw_nodes[i].span())))
                .unwrap_or_else(|| edges_at.clone());
            ScenarioError::NonFiniteCoordinate { at, value }
        }
        G::UnknownNode { index, node, .. } => ScenarioError::UnknownNode {
            at: edge_at(index),
            id: format!("#{node}"),
        },
        G::SelfLoop { index, id } => ScenarioError::SelfLoop {
            at: edge_at(index),
            id,
        },
        G::DuplicateEdge { index, a, b } => {
            let key = inputs.get(index).map(|e| (e.a.min(e.b), e.a.max(e.b)));
            let first = inputs
                .iter()
                .position(|e| Some((e.a.min(e.b), e.a.max(e.b))) == key)
                .unwrap_or(0);
            ScenarioError::DuplicateEdge {
                at: edge_at(index),
                a,
                b,
                first,
            }
        }
        G::BadLength {
            index,
            a,
            b,
            length,
        } => match inputs.get(index).and_then(|e| e.length) {
            Some(_) => {
                let mut at = edge_at(index);
                at.key.push_str(".length");
                ScenarioError::BadEdgeLength { at, value: length }
            }
            None if length == 0.0 => ScenarioError::CoincidentNodes {
                at: edge_at(index),
                a,
                b,
            },
            None => ScenarioError::BadValue {
                at: edge_at(index),
                message: format!(
                    "the straight edge between nodes {a:?} and {b:?} has length {}: the nodes \
                     are too far apart to measure; bring them closer or give the edge a length",
                    number(length)
                ),
            },
        },
        G::NotConnected { from, unreachable } => ScenarioError::NotConnected {
            at: edges_at.clone(),
            from,
            unreachable,
        },
        other => ScenarioError::Graph {
            at: edges_at.clone(),
            source: Box::new(other),
        },
    }
}

fn convert_solver(src: &Source<'_>, raw: &RawSolver) -> Result<SolverTable, ScenarioError> {
    let bad = |key: &str, span: Range<usize>, message: String| ScenarioError::BadSolver {
        at: src.at(format!("solver.{key}"), Some(span)),
        message,
    };
    let mut table = SolverTable::default();
    if let Some(name) = &raw.name {
        if name.get_ref().trim().is_empty() {
            return Err(bad("name", name.span(), "name must not be empty".into()));
        }
        table.name = Some(name.get_ref().clone());
    }
    table.seed = raw.seed.as_ref().map(|s| *s.get_ref());
    for (key, value, slot) in [
        ("ants", &raw.ants, &mut table.ants),
        ("iterations", &raw.iterations, &mut table.iterations),
    ] {
        if let Some(v) = value {
            let most = if key == "ants" {
                MAX_ANTS
            } else {
                MAX_ITERATIONS
            };
            match usize::try_from(*v.get_ref()) {
                Ok(n) if n > most => {
                    return Err(bad(
                        key,
                        v.span(),
                        format!("{key} = {n} is more than {most}"),
                    ));
                }
                Ok(n) if n >= 1 => *slot = Some(n),
                _ => {
                    return Err(bad(
                        key,
                        v.span(),
                        format!("{key} must be >= 1, found {}", v.get_ref()),
                    ));
                }
            }
        }
    }
    let real = |key: &str,
                value: &Option<Spanned<f64>>,
                ok: fn(f64) -> bool,
                what: &str|
     -> Result<Option<f64>, ScenarioError> {
        match value {
            Some(v) if !ok(*v.get_ref()) => Err(bad(
                key,
                v.span(),
                // A short form: a 300-digit number printed in full says nothing more.
                format!("{key} must be {what}, found {}", number(*v.get_ref())),
            )),
            Some(v) => Ok(Some(*v.get_ref())),
            None => Ok(None),
        }
    };
    let non_negative = |v: f64| v.is_finite() && v >= 0.0;
    table.alpha = real("alpha", &raw.alpha, non_negative, "finite and >= 0")?;
    table.beta = real("beta", &raw.beta, non_negative, "finite and >= 0")?;
    table.rho = real("rho", &raw.rho, |v| v > 0.0 && v <= 1.0, "in (0, 1]")?;
    table.q = real("q", &raw.q, check_positive, "finite and > 0")?;
    if let Some(p) = &raw.pheromone {
        table.pheromone = Some(Pheromone::parse(p.get_ref()).ok_or_else(|| {
            bad(
                "pheromone",
                p.span(),
                format!(
                    "pheromone must be \"shared\" or \"per-uav\", found {:?}",
                    p.get_ref()
                ),
            )
        })?);
    }
    Ok(table)
}

// ---------------------------------------------------------------------------------------
// Writing.

/// A TOML basic string with the escapes it needs.
fn quote(s: &str) -> String {
    let mut out = String::with_capacity(s.len() + 2);
    out.push('"');
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            '\n' => out.push_str("\\n"),
            '\t' => out.push_str("\\t"),
            '\r' => out.push_str("\\r"),
            c if c.is_control() => out.push_str(&format!("\\u{:04X}", c as u32)),
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

/// A float as TOML reads it back exactly (Rust's shortest round-trip form).
fn float(v: f64) -> String {
    let s = format!("{v:?}");
    if s.contains(['.', 'e', 'E', 'n', 'i']) {
        s
    } else {
        format!("{s}.0")
    }
}

// ---------------------------------------------------------------------------------------
// Public entry points.

const BUILTIN: &[(&str, &str)] = &[
    (
        "paper-complete-10",
        include_str!("../../../../configs/scenarios/paper-complete-10.toml"),
    ),
    (
        "paper-incomplete-15",
        include_str!("../../../../configs/scenarios/paper-incomplete-15.toml"),
    ),
];

const BUILTIN_NAMES: &[&str] = &["paper-complete-10", "paper-incomplete-15"];

impl Scenario {
    /// Reads and validates a scenario from TOML text; `file` names it in error messages.
    pub fn from_toml_str(text: &str, file: &str) -> Result<Scenario, ScenarioError> {
        let src = Source { file, text };
        let raw: RawFile = toml::from_str(text).map_err(|e| src.toml_error(&e))?;
        convert(&src, raw)
    }

    /// Reads and validates a scenario file.
    pub fn from_path(path: &Path) -> Result<Scenario, ScenarioError> {
        let file = path.display().to_string();
        let text = omaco_graph::input::read_text(path, omaco_graph::input::MAX_TEXT_BYTES)
            .map_err(|source| ScenarioError::Io {
                path: file.clone(),
                source,
            })?;
        Scenario::from_toml_str(&text, &file)
    }

    /// The scenario as a TOML file that [`Scenario::from_toml_str`] reads back to an equal
    /// scenario (floats are written in their shortest exact form; an edge length is written
    /// only where it differs from the straight-line distance).
    pub fn to_toml_string(&self) -> String {
        use std::fmt::Write;
        let mut out = String::new();
        let nodes = self.topology.nodes();
        let _ = writeln!(out, "name = {}", quote(&self.name));
        let _ = writeln!(out, "\n[world]");
        let _ = writeln!(out, "segment_length = {}", float(self.segment_length));
        let _ = writeln!(out, "speed = {}", float(self.speed));
        let _ = writeln!(out, "\n[fleet]");
        let _ = writeln!(out, "uavs = {}", self.starts.len());
        let one_start = self
            .starts
            .first()
            .filter(|&&s| self.starts.iter().all(|&t| t == s));
        match one_start {
            Some(&s) if self.shared_start => {
                let _ = writeln!(out, "start = {}", quote(&nodes[s].id));
            }
            _ => {
                let list: Vec<String> = self.starts.iter().map(|&s| quote(&nodes[s].id)).collect();
                let _ = writeln!(out, "starts = [{}]", list.join(", "));
            }
        }
        let _ = writeln!(out, "\n[horizon]");
        let _ = writeln!(out, "steps = {}", self.steps);
        if self.cost.mode != HorizonMode::Once {
            let _ = writeln!(out, "mode = {}", quote(self.cost.mode.as_str()));
        }
        let _ = writeln!(out, "\n[cost]");
        let _ = writeln!(out, "weight = {}", float(self.cost.weight));
        let _ = writeln!(out, "reading = {}", quote(self.cost.reading.as_str()));
        let s = &self.solver;
        if *s != SolverTable::default() {
            let _ = writeln!(out, "\n[solver]");
            if let Some(v) = &s.name {
                let _ = writeln!(out, "name = {}", quote(v));
            }
            if let Some(v) = s.seed {
                let _ = writeln!(out, "seed = {v}");
            }
            if let Some(v) = s.ants {
                let _ = writeln!(out, "ants = {v}");
            }
            if let Some(v) = s.iterations {
                let _ = writeln!(out, "iterations = {v}");
            }
            for (key, value) in [
                ("alpha", s.alpha),
                ("beta", s.beta),
                ("rho", s.rho),
                ("q", s.q),
            ] {
                if let Some(v) = value {
                    let _ = writeln!(out, "{key} = {}", float(v));
                }
            }
            if let Some(p) = s.pheromone {
                let _ = writeln!(out, "pheromone = {}", quote(p.as_str()));
            }
        }
        let _ = writeln!(out, "\n[graph]");
        if self.complete {
            let _ = writeln!(out, "edges = \"complete\"");
        } else if self.topology.edges().is_empty() {
            let _ = writeln!(out, "edges = []");
        } else {
            let _ = writeln!(out, "edges = [");
            for e in self.topology.edges() {
                let (a, b) = (&nodes[e.a], &nodes[e.b]);
                let _ = write!(out, "  {{ a = {}, b = {}", quote(&a.id), quote(&b.id));
                if e.length.to_bits() != euclid(a, b).to_bits() {
                    let _ = write!(out, ", length = {}", float(e.length));
                }
                let _ = writeln!(out, " }},");
            }
            let _ = writeln!(out, "]");
        }
        for (node, period) in nodes.iter().zip(&self.periods) {
            let _ = writeln!(out, "\n[[nodes]]");
            let _ = writeln!(out, "id = {}", quote(&node.id));
            let _ = writeln!(out, "x = {}", float(node.x));
            let _ = writeln!(out, "y = {}", float(node.y));
            let _ = writeln!(out, "period = {}", float(*period));
        }
        out
    }

    /// One of the shipped scenarios (`configs/scenarios/`), by name; see
    /// [`Scenario::builtin_names`].
    pub fn builtin(name: &str) -> Option<Scenario> {
        let name = name.strip_suffix(".toml").unwrap_or(name);
        let (_, text) = BUILTIN.iter().find(|(n, _)| *n == name)?;
        Scenario::from_toml_str(text, &format!("configs/scenarios/{name}.toml")).ok()
    }

    /// Names of the shipped scenarios.
    pub fn builtin_names() -> &'static [&'static str] {
        BUILTIN_NAMES
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const FILE: &str = "configs/x.toml";

    /// A small valid scenario: a 4-node square with a diagonal, lines numbered for tests.
    const BASE: &str = r#"name = "square"

[world]
segment_length = 40.0
speed = 8.0

[fleet]
uavs = 2
start = "a"

[horizon]
steps = 100

[cost]
weight = 0.6
reading = "paper"

[graph]
edges = [
  { a = "a", b = "b" },
  { a = "b", b = "c" },
  { a = "c", b = "d" },
  { a = "d", b = "a", length = 500.0 },
  { a = "a", b = "c" },
]

[[nodes]]
id = "a"
x = 0.0
y = 0.0
period = 300.0

[[nodes]]
id = "b"
x = 400.0
y = 0.0
period = 300.0

[[nodes]]
id = "c"
x = 400.0
y = 400.0
period = 300.0

[[nodes]]
id = "d"
x = 0.0
y = 400.0
period = 300.0
"#;

    /// `BASE` with the first occurrence of `from` replaced by `to`.
    fn edit(from: &str, to: &str) -> String {
        assert!(BASE.contains(from), "{from:?} not in BASE");
        BASE.replacen(from, to, 1)
    }

    /// Reads `text`, expects an error matching `variant`, and checks that the message
    /// contains the key and `file:line`.
    #[track_caller]
    fn check(
        text: &str,
        variant: fn(&ScenarioError) -> bool,
        key: &str,
        line: Option<usize>,
    ) -> ScenarioError {
        let err = match Scenario::from_toml_str(text, FILE) {
            Ok(_) => panic!("expected an error for key {key}"),
            Err(e) => e,
        };
        let msg = err.to_string();
        assert!(variant(&err), "wrong variant: {err:?}\n{msg}");
        if !key.is_empty() {
            assert!(
                msg.contains(&format!(": {key}: ")),
                "key {key} not in {msg:?}"
            );
        }
        match line {
            Some(l) => assert!(
                msg.starts_with(&format!("{FILE}:{l}: ")),
                "line {l}: {msg:?}"
            ),
            None => assert!(msg.starts_with(&format!("{FILE}: ")), "{msg:?}"),
        }
        err
    }

    fn same(a: &Scenario, b: &Scenario) {
        assert_eq!(a.name, b.name);
        assert_eq!(a.topology.nodes(), b.topology.nodes());
        assert_eq!(a.topology.edges(), b.topology.edges());
        assert_eq!(a.complete, b.complete);
        assert_eq!(a.periods, b.periods);
        assert_eq!(a.segment_length, b.segment_length);
        assert_eq!(a.speed, b.speed);
        assert_eq!(a.starts, b.starts);
        assert_eq!(a.shared_start, b.shared_start);
        assert_eq!(a.steps, b.steps);
        assert_eq!(a.cost, b.cost);
        assert_eq!(a.solver, b.solver);
    }

    #[test]
    fn base_reads() {
        let s = Scenario::from_toml_str(BASE, FILE).unwrap();
        assert_eq!(s.name, "square");
        assert_eq!(s.starts, vec![0, 0]);
        assert!(s.shared_start && !s.complete);
        assert_eq!(s.topology.edges().len(), 5);
        assert_eq!(s.topology.edges()[3].length, 500.0);
        assert_eq!(s.topology.edges()[0].length, 400.0);
        assert_eq!(s.step_seconds(), 5.0);
        assert_eq!(s.solver, SolverTable::default());
        s.problem().unwrap();
    }

    #[test]
    fn defaults_for_optional_tables() {
        let text = edit("[cost]\nweight = 0.6\nreading = \"paper\"\n", "").replacen(
            "name = \"square\"\n",
            "",
            1,
        );
        let s = Scenario::from_toml_str(&text, "dir/my-site.toml").unwrap();
        assert_eq!(s.cost, CostSettings::default());
        assert_eq!(s.name, "my-site");
        let text = edit("reading = \"paper\"", "reading = \"with-tail\"");
        let s = Scenario::from_toml_str(&text, FILE).unwrap();
        assert_eq!(s.cost.reading, Reading::WithTail);
        // Integers are read as numbers where a number is expected.
        let text = edit("period = 300.0", "period = 300").replacen("x = 400.0", "x = 400", 1);
        let s = Scenario::from_toml_str(&text, FILE).unwrap();
        assert_eq!((s.periods[0], s.topology.nodes()[1].x), (300.0, 400.0));
    }

    #[test]
    fn starts_and_inline_or_table_edges() {
        let text = edit("start = \"a\"", "starts = [\"a\", \"c\"]");
        let s = Scenario::from_toml_str(&text, FILE).unwrap();
        assert_eq!(s.starts, vec![0, 2]);
        assert!(!s.shared_start);
        let tables = edit(
            "edges = [\n  { a = \"a\", b = \"b\" },\n  { a = \"b\", b = \"c\" },\n  { a = \"c\", b = \"d\" },\n  { a = \"d\", b = \"a\", length = 500.0 },\n  { a = \"a\", b = \"c\" },\n]\n",
            "\n[[graph.edges]]\na = \"a\"\nb = \"b\"\n\n[[graph.edges]]\na = \"b\"\nb = \"c\"\n\n[[graph.edges]]\na = \"c\"\nb = \"d\"\n\n[[graph.edges]]\na = \"d\"\nb = \"a\"\nlength = 500.0\n\n[[graph.edges]]\na = \"a\"\nb = \"c\"\n",
        );
        let t = Scenario::from_toml_str(&tables, FILE).unwrap();
        same(&Scenario::from_toml_str(BASE, FILE).unwrap(), &t);
        // A key error inside an [[graph.edges]] table gets its index and line.
        let bad = tables.replacen("length = 500.0", "lenght = 500.0", 1);
        let line = bad.lines().position(|l| l.starts_with("lenght")).unwrap() + 1;
        check(
            &bad,
            |e| matches!(e, ScenarioError::UnknownKey { .. }),
            "graph.edges[3].lenght",
            Some(line),
        );
    }

    #[test]
    fn round_trip() {
        let mut s = Scenario::from_toml_str(BASE, FILE).unwrap();
        s.solver = SolverTable {
            name: Some("omaco \"x\"".into()),
            seed: Some(7),
            ants: Some(15),
            iterations: Some(200),
            alpha: Some(1.2),
            beta: Some(4.0),
            rho: Some(0.3),
            q: Some(10.0),
            pheromone: Some(Pheromone::PerUav),
        };
        s.periods[1] = 0.1 + 0.2;
        let text = s.to_toml_string();
        let back = Scenario::from_toml_str(&text, FILE).unwrap();
        same(&s, &back);
        assert_eq!(back.to_toml_string(), text);
        let text = edit("start = \"a\"", "starts = [\"a\", \"c\"]");
        let s = Scenario::from_toml_str(&text, FILE).unwrap();
        same(
            &s,
            &Scenario::from_toml_str(&s.to_toml_string(), FILE).unwrap(),
        );
        for name in Scenario::builtin_names() {
            let s = Scenario::builtin(name).unwrap();
            same(
                &s,
                &Scenario::from_toml_str(&s.to_toml_string(), FILE).unwrap(),
            );
        }
    }

    #[test]
    fn builtins() {
        assert_eq!(Scenario::builtin_names().len(), 2);
        let c = Scenario::builtin("paper-complete-10").unwrap();
        assert!(c.complete);
        assert_eq!(c.topology.node_count(), 10);
        assert_eq!(
            c.periods,
            vec![
                370.0, 380.0, 350.0, 375.0, 365.0, 390.0, 380.0, 380.0, 375.0, 360.0
            ]
        );
        assert_eq!((c.uav_count(), c.steps, c.starts[0]), (3, 500, 0));
        assert_eq!(c.solver.ants, Some(15));
        assert_eq!(c.solver.name.as_deref(), Some("omaco"));
        let i = Scenario::builtin("paper-incomplete-15.toml").unwrap();
        assert!(!i.complete);
        assert_eq!(i.topology.node_count(), 15);
        assert_eq!(
            i.periods,
            vec![
                700.0, 750.0, 1050.0, 950.0, 950.0, 850.0, 950.0, 850.0, 700.0, 850.0, 850.0,
                750.0, 700.0, 700.0, 750.0
            ]
        );
        let e = i.topology.edges().len();
        assert!((25..=30).contains(&e), "{e} edges");
        for v in 0..15 {
            assert!((2..=5).contains(&i.topology.degree(v)), "degree of {v}");
        }
        assert!(i.topology.degree(i.starts[0]) >= 3);
        assert_eq!(i.uav_count(), 3);
        for s in [&c, &i] {
            s.problem().unwrap();
        }
        assert!(Scenario::builtin("nope").is_none());
    }

    // --- one test per error variant -----------------------------------------------------

    #[test]
    fn from_path_reads_a_file() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("site.toml");
        std::fs::write(&path, BASE).unwrap();
        let s = Scenario::from_path(&path).unwrap();
        assert_eq!(s.name, "square");
        std::fs::write(&path, edit("uavs = 2", "uavs = 0")).unwrap();
        let err = Scenario::from_path(&path).unwrap_err();
        let prefix = format!("{}:8: fleet.uavs: ", path.display());
        assert!(err.to_string().starts_with(&prefix), "{err}");
    }

    #[test]
    fn io_error() {
        let err = Scenario::from_path(Path::new("/nonexistent/x.toml")).unwrap_err();
        assert!(matches!(err, ScenarioError::Io { .. }));
        assert!(err.to_string().contains("/nonexistent/x.toml"), "{err}");
    }

    #[test]
    fn syntax_error() {
        let err = check(
            &edit("speed = 8.0", "speed = 8.0.0"),
            |e| matches!(e, ScenarioError::Syntax { .. }),
            "",
            Some(5),
        );
        assert!(err.to_string().ends_with("(in `speed = 8.0.0`)"), "{err}");
        let err = check(
            &edit("x = 0.0", "x = 0.0\nx = 1.0"),
            |e| matches!(e, ScenarioError::Syntax { .. }),
            "",
            Some(30),
        );
        assert!(err.to_string().contains("duplicate key"), "{err}");
        let err = check(
            &edit("[world]", "world = 3\n[worldx]"),
            |e| matches!(e, ScenarioError::Syntax { .. }),
            "world",
            Some(3),
        );
        assert!(err.to_string().ends_with("expected a table"), "{err}");
        // A wrong type names the key.
        check(
            &edit("speed = 8.0", "speed = \"fast\""),
            |e| matches!(e, ScenarioError::Syntax { .. }),
            "world.speed",
            Some(5),
        );
        check(
            &edit("x = 400.0", "x = \"far\""),
            |e| matches!(e, ScenarioError::Syntax { .. }),
            "nodes[1].x",
            Some(35),
        );
    }

    #[test]
    fn unknown_key() {
        let err = check(
            &edit("speed = 8.0", "speed = 8.0\nwind = 3.0"),
            |e| matches!(e, ScenarioError::UnknownKey { .. }),
            "world.wind",
            Some(6),
        );
        assert!(err.to_string().contains("unknown key `wind`"), "{err}");
        check(
            &edit(
                "period = 300.0\n\n[[nodes]]\nid = \"c\"",
                "period = 300.0\nz = 1.0\n\n[[nodes]]\nid = \"c\"",
            ),
            |e| matches!(e, ScenarioError::UnknownKey { .. }),
            "nodes[1].z",
            Some(38),
        );
        check(
            &edit("[horizon]", "[extra]\nfoo = 1\n\n[horizon]"),
            |e| matches!(e, ScenarioError::UnknownKey { .. }),
            "extra",
            Some(11),
        );
        check(
            &edit(
                "{ a = \"b\", b = \"c\" }",
                "{ a = \"b\", b = \"c\", w = 2 }",
            ),
            |e| matches!(e, ScenarioError::UnknownKey { .. }),
            "graph.edges[1].w",
            Some(21),
        );
    }

    #[test]
    fn missing_key() {
        check(
            &edit("speed = 8.0\n", ""),
            |e| matches!(e, ScenarioError::MissingKey { .. }),
            "world.speed",
            Some(3),
        );
        check(
            &edit("[horizon]\nsteps = 100\n", ""),
            |e| matches!(e, ScenarioError::MissingKey { .. }),
            "horizon",
            None,
        );
        check(
            &edit(
                "period = 300.0\n\n[[nodes]]\nid = \"c\"",
                "\n[[nodes]]\nid = \"c\"",
            ),
            |e| matches!(e, ScenarioError::MissingKey { .. }),
            "nodes[1].period",
            Some(33),
        );
    }

    #[test]
    fn empty_name() {
        check(
            &edit("name = \"square\"", "name = \" \""),
            |e| matches!(e, ScenarioError::EmptyName { .. }),
            "name",
            Some(1),
        );
    }

    #[test]
    fn bad_segment_length() {
        for v in ["0.0", "-40.0", "nan", "inf"] {
            check(
                &edit("segment_length = 40.0", &format!("segment_length = {v}")),
                |e| matches!(e, ScenarioError::BadSegmentLength { .. }),
                "world.segment_length",
                Some(4),
            );
        }
    }

    #[test]
    fn bad_speed() {
        for v in ["0", "-8.0", "nan"] {
            check(
                &edit("speed = 8.0", &format!("speed = {v}")),
                |e| matches!(e, ScenarioError::BadSpeed { .. }),
                "world.speed",
                Some(5),
            );
        }
    }

    #[test]
    fn too_fine() {
        check(
            &edit("segment_length = 40.0", "segment_length = 1e-5"),
            |e| matches!(e, ScenarioError::TooFine { .. }),
            "world.segment_length",
            Some(4),
        );
    }

    #[test]
    fn no_nodes() {
        let text = BASE[..BASE.find("[[nodes]]").unwrap()]
            .replacen("\n", "\nnodes = []\n", 1)
            .replace("\"a\"", "\"x\"");
        check(
            &text,
            |e| matches!(e, ScenarioError::NoNodes { .. }),
            "nodes",
            Some(2),
        );
    }

    #[test]
    fn empty_id() {
        check(
            &edit("id = \"b\"", "id = \"\""),
            |e| matches!(e, ScenarioError::EmptyId { .. }),
            "nodes[1].id",
            Some(34),
        );
    }

    #[test]
    fn duplicate_id() {
        let err = check(
            &edit("id = \"c\"", "id = \"a\""),
            |e| matches!(e, ScenarioError::DuplicateId { .. }),
            "nodes[2].id",
            Some(40),
        );
        assert!(err.to_string().contains("nodes[0] on line 28"), "{err}");
    }

    #[test]
    fn non_finite_coordinate() {
        check(
            &edit("y = 400.0", "y = -inf"),
            |e| matches!(e, ScenarioError::NonFiniteCoordinate { .. }),
            "nodes[2].y",
            Some(42),
        );
        check(
            &edit("x = 400.0", "x = nan"),
            |e| matches!(e, ScenarioError::NonFiniteCoordinate { .. }),
            "nodes[1].x",
            Some(35),
        );
    }

    #[test]
    fn bad_period() {
        let last = BASE.rfind("period = 300.0").unwrap();
        let text = format!("{}period = -3\n", &BASE[..last]);
        let err = check(
            &text,
            |e| matches!(e, ScenarioError::BadPeriod { .. }),
            "nodes[3].period",
            Some(49),
        );
        assert_eq!(
            err.to_string(),
            "configs/x.toml:49: nodes[3].period: period must be > 0 and finite, found -3"
        );
        check(
            &edit("period = 300.0", "period = nan"),
            |e| matches!(e, ScenarioError::BadPeriod { .. }),
            "nodes[0].period",
            Some(31),
        );
    }

    #[test]
    fn no_uavs() {
        for v in ["0", "-2"] {
            check(
                &edit("uavs = 2", &format!("uavs = {v}")),
                |e| matches!(e, ScenarioError::NoUavs { .. }),
                "fleet.uavs",
                Some(8),
            );
        }
    }

    #[test]
    fn too_many_uavs() {
        check(
            &edit("uavs = 2\nstart = \"a\"", "uavs = 5\nstart = \"a\""),
            |e| matches!(e, ScenarioError::TooManyUavs { .. }),
            "fleet.uavs",
            Some(8),
        );
    }

    #[test]
    fn both_starts() {
        check(
            &edit("start = \"a\"", "start = \"a\"\nstarts = [\"a\", \"b\"]"),
            |e| matches!(e, ScenarioError::BothStarts { .. }),
            "fleet.starts",
            Some(10),
        );
    }

    #[test]
    fn no_start() {
        check(
            &edit("start = \"a\"\n", ""),
            |e| matches!(e, ScenarioError::NoStart { .. }),
            "fleet",
            Some(7),
        );
    }

    #[test]
    fn starts_length() {
        check(
            &edit("start = \"a\"", "starts = [\"a\"]"),
            |e| matches!(e, ScenarioError::StartsLength { .. }),
            "fleet.starts",
            Some(9),
        );
    }

    #[test]
    fn unknown_start() {
        check(
            &edit("start = \"a\"", "start = \"q\""),
            |e| matches!(e, ScenarioError::UnknownStart { .. }),
            "fleet.start",
            Some(9),
        );
        check(
            &edit("start = \"a\"", "starts = [\"a\",\n  \"q\"]"),
            |e| matches!(e, ScenarioError::UnknownStart { .. }),
            "fleet.starts[1]",
            Some(10),
        );
    }

    #[test]
    fn start_on_an_isolated_node() {
        let text = "name = \"one\"\n[world]\nsegment_length = 40.0\nspeed = 8.0\n\
            [fleet]\nuavs = 1\nstart = \"a\"\n[horizon]\nsteps = 5\n[graph]\nedges = \"complete\"\n\
            [[nodes]]\nid = \"a\"\nx = 0.0\ny = 0.0\nperiod = 10.0\n";
        let err = Scenario::from_toml_str(text, FILE).unwrap_err();
        assert!(matches!(err, ScenarioError::StartIsolated { .. }), "{err}");
        assert!(err.to_string().contains("has no edge"), "{err}");
        assert!(err.to_string().contains("fleet.start"), "{err}");
    }

    #[test]
    fn starts_on_twin_dead_ends_collide() {
        // l1 and l2 hang off b at the same distance (two segments): UAVs on them meet at b.
        let text = "name = \"fork\"\n[world]\nsegment_length = 40.0\nspeed = 8.0\n\
            [fleet]\nuavs = 2\nstarts = [\"l1\", \"l2\"]\n[horizon]\nsteps = 50\n\
            [graph]\nedges = [{ a = \"l1\", b = \"b\" }, { a = \"l2\", b = \"b\" }, { a = \"b\", b = \"c\" }]\n\
            [[nodes]]\nid = \"b\"\nx = 0.0\ny = 0.0\nperiod = 100.0\n\
            [[nodes]]\nid = \"l1\"\nx = 80.0\ny = 0.0\nperiod = 100.0\n\
            [[nodes]]\nid = \"l2\"\nx = 0.0\ny = 80.0\nperiod = 100.0\n\
            [[nodes]]\nid = \"c\"\nx = -80.0\ny = 0.0\nperiod = 100.0\n";
        let err = Scenario::from_toml_str(text, FILE).unwrap_err();
        assert!(
            matches!(err, ScenarioError::StartsCollide { step: 3, .. }),
            "{err}"
        );
        assert!(err.to_string().contains("fleet.starts[1]"), "{err}");
        // One of them further away: no forced meeting.
        let moved = text.replace(
            "id = \"l2\"\nx = 0.0\ny = 80.0",
            "id = \"l2\"\nx = 0.0\ny = 120.0",
        );
        Scenario::from_toml_str(&moved, FILE).unwrap();
    }

    #[test]
    fn start_over_shared() {
        // "b" has two edges; three UAVs cannot leave it on distinct edges.
        let text = edit("uavs = 2\nstart = \"a\"", "uavs = 3\nstart = \"b\"");
        let err = check(
            &text,
            |e| matches!(e, ScenarioError::StartOverShared { .. }),
            "fleet.start",
            Some(9),
        );
        assert!(err.to_string().contains("only 2 edge(s)"), "{err}");
        let text = edit(
            "uavs = 2\nstart = \"a\"",
            "uavs = 4\nstarts = [\"a\", \"d\", \"d\", \"d\"]",
        );
        check(
            &text,
            |e| matches!(e, ScenarioError::StartOverShared { .. }),
            "fleet.starts[3]",
            Some(9),
        );
        // Two at "b" is fine.
        let text = edit("start = \"a\"", "start = \"b\"");
        Scenario::from_toml_str(&text, FILE).unwrap();
    }

    #[test]
    fn bad_steps() {
        for v in ["0", "-1", "100000000000"] {
            check(
                &edit("steps = 100", &format!("steps = {v}")),
                |e| matches!(e, ScenarioError::BadSteps { .. }),
                "horizon.steps",
                Some(12),
            );
        }
    }

    #[test]
    fn horizon_too_short() {
        // a -> c is 566 m = 14 segments (diagonal), reached at step 15.
        check(
            &edit("steps = 100", "steps = 14"),
            |e| matches!(e, ScenarioError::HorizonTooShort { .. }),
            "horizon.steps",
            Some(12),
        );
        Scenario::from_toml_str(&edit("steps = 100", "steps = 15"), FILE).unwrap();
    }

    #[test]
    fn bad_weight() {
        for v in ["1.5", "-0.1", "nan"] {
            check(
                &edit("weight = 0.6", &format!("weight = {v}")),
                |e| matches!(e, ScenarioError::BadWeight { .. }),
                "cost.weight",
                Some(15),
            );
        }
    }

    #[test]
    fn bad_reading() {
        check(
            &edit("reading = \"paper\"", "reading = \"tail\""),
            |e| matches!(e, ScenarioError::BadReading { .. }),
            "cost.reading",
            Some(16),
        );
    }

    #[test]
    fn too_many_edges() {
        let mut text = BASE[..BASE.find("edges = [").unwrap()].to_string();
        text.push_str("edges = \"complete\"\n");
        for i in 0..1500 {
            let (x, y) = (i % 40, i / 40);
            text.push_str(&format!(
                "[[nodes]]\nid = \"{i}\"\nx = {x}\ny = {y}\nperiod = 9\n"
            ));
        }
        let text = text.replace("start = \"a\"", "start = \"0\"");
        check(
            &text,
            |e| matches!(e, ScenarioError::TooManyEdges { .. }),
            "graph.edges",
            Some(19),
        );
    }

    #[test]
    fn bad_edges() {
        let text = BASE[..BASE.find("edges = [").unwrap()].to_string()
            + "edges = \"full\"\n"
            + &BASE[BASE.find("[[nodes]]").unwrap()..];
        check(
            &text,
            |e| matches!(e, ScenarioError::BadEdges { .. }),
            "graph.edges",
            Some(19),
        );
    }

    #[test]
    fn unknown_node() {
        check(
            &edit("{ a = \"c\", b = \"d\" }", "{ a = \"c\", b = \"e\" }"),
            |e| matches!(e, ScenarioError::UnknownNode { .. }),
            "graph.edges[2].b",
            Some(22),
        );
    }

    #[test]
    fn self_loop() {
        check(
            &edit("{ a = \"c\", b = \"d\" }", "{ a = \"c\", b = \"c\" }"),
            |e| matches!(e, ScenarioError::SelfLoop { .. }),
            "graph.edges[2]",
            Some(22),
        );
    }

    #[test]
    fn duplicate_edge() {
        let err = check(
            &edit("{ a = \"a\", b = \"c\" }", "{ a = \"c\", b = \"b\" }"),
            |e| matches!(e, ScenarioError::DuplicateEdge { .. }),
            "graph.edges[4]",
            Some(24),
        );
        assert!(err.to_string().contains("first as graph.edges[1]"), "{err}");
    }

    #[test]
    fn bad_edge_length() {
        for v in ["0.0", "-5.0", "inf"] {
            check(
                &edit("length = 500.0", &format!("length = {v}")),
                |e| matches!(e, ScenarioError::BadEdgeLength { .. }),
                "graph.edges[3].length",
                Some(23),
            );
        }
    }

    #[test]
    fn coincident_nodes() {
        let text = edit("x = 400.0\ny = 400.0", "x = 400.0\ny = 0.0");
        check(
            &text,
            |e| matches!(e, ScenarioError::CoincidentNodes { .. }),
            "graph.edges[1]",
            Some(21),
        );
        let complete = BASE[..BASE.find("edges = [").unwrap()].to_string()
            + "edges = \"complete\"\n"
            + &text[text.find("[[nodes]]").unwrap()..];
        check(
            &complete,
            |e| matches!(e, ScenarioError::CoincidentNodes { .. }),
            "nodes[2]",
            Some(32),
        );
    }

    #[test]
    fn not_connected() {
        let isolated = BASE[..BASE.find("edges = [").unwrap()].to_string()
            + "edges = [\n  { a = \"a\", b = \"b\" },\n  { a = \"b\", b = \"d\" },\n]\n\n"
            + &BASE[BASE.find("[[nodes]]").unwrap()..];
        let err = check(
            &isolated,
            |e| matches!(e, ScenarioError::NotConnected { .. }),
            "graph.edges",
            Some(19),
        );
        assert!(err.to_string().contains("\"c\""), "{err}");
    }

    #[test]
    fn bad_solver() {
        let with = |table: &str| format!("{BASE}\n[solver]\n{table}\n");
        let line = BASE.lines().count() + 3;
        for (table, key) in [
            ("ants = 0", "solver.ants"),
            ("iterations = -4", "solver.iterations"),
            ("rho = 0.0", "solver.rho"),
            ("rho = 1.5", "solver.rho"),
            ("alpha = -1.0", "solver.alpha"),
            ("beta = nan", "solver.beta"),
            ("q = 0.0", "solver.q"),
            ("name = \"\"", "solver.name"),
            ("pheromone = \"both\"", "solver.pheromone"),
            ("pheromone = \"Shared\"", "solver.pheromone"),
        ] {
            check(
                &with(table),
                |e| matches!(e, ScenarioError::BadSolver { .. }),
                key,
                Some(line),
            );
        }
        let s =
            Scenario::from_toml_str(&with("name = \"aco\"\nseed = 3\nrho = 1.0"), FILE).unwrap();
        assert_eq!(s.solver.name.as_deref(), Some("aco"));
        assert_eq!((s.solver.seed, s.solver.rho), (Some(3), Some(1.0)));
        assert_eq!(s.solver.pheromone, None);
        for p in Pheromone::ALL {
            let text = with(&format!("pheromone = \"{}\"", p.as_str()));
            let s = Scenario::from_toml_str(&text, FILE).unwrap();
            assert_eq!(s.solver.pheromone, Some(p));
        }
        let err = Scenario::from_toml_str(&with("pheromone = \"both\""), FILE).unwrap_err();
        assert!(
            err.to_string().contains("\"shared\" or \"per-uav\""),
            "{err}"
        );
        check(
            &with("seed = -1"),
            |e| matches!(e, ScenarioError::Syntax { .. }),
            "solver.seed",
            Some(line),
        );
    }

    #[test]
    fn graph_fallback_maps_unknown_errors() {
        let err = ScenarioError::Graph {
            at: Location {
                file: FILE.into(),
                line: Some(3),
                key: "graph.edges".into(),
            },
            source: Box::new(omaco_graph::Error::BadSegmentLength(0.0)),
        };
        assert!(
            err.to_string()
                .starts_with("configs/x.toml:3: graph.edges: ")
        );
        assert!(err.location().is_some());
    }

    #[test]
    fn garbage_never_panics() {
        let mut inputs: Vec<String> = vec![
            String::new(),
            "\0\u{1}\u{ffff}".into(),
            "[[[".into(),
            "nodes = 3".into(),
            "[graph]\nedges = 5".into(),
            "[graph]\nedges = [1, 2]".into(),
            "[graph]\nedges = [[\"a\"]]".into(),
            "[fleet]\nuavs = 9223372036854775807\n".into(),
            "a.b.c = 1\n[a]\n".into(),
            "é = \"ü\"\n[[nodes]]\nid = \"é\"\n".into(),
            format!("a = {}{}", "[".repeat(5000), "]".repeat(5000)),
            format!("a = {}1{}", "{b = ".repeat(5000), "}".repeat(5000)),
            format!("[{}]", vec!["n"; 5000].join(".")),
        ];
        // Every prefix of the base file, cut at every char boundary.
        for (i, _) in BASE.char_indices() {
            inputs.push(BASE[..i].to_string());
        }
        // And a few byte flips.
        let bytes = BASE.as_bytes();
        for i in (0..bytes.len()).step_by(7) {
            let mut b = bytes.to_vec();
            b[i] = b"=[]\"{}.,#\n"[i % 10];
            if let Ok(s) = String::from_utf8(b) {
                inputs.push(s);
            }
        }
        for text in &inputs {
            let r = std::panic::catch_unwind(|| Scenario::from_toml_str(text, FILE).map(|_| ()));
            let r = r.unwrap_or_else(|_| panic!("panicked on {text:?}"));
            if let Err(e) = r {
                assert!(e.to_string().starts_with(FILE), "{e}");
            }
        }
    }

    #[test]
    fn location_line_numbers() {
        let src = Source {
            file: "f",
            text: "a\nb\nc",
        };
        assert_eq!(src.line(0), 1);
        assert_eq!(src.line(2), 2);
        assert_eq!(src.line(100), 3);
    }
}
