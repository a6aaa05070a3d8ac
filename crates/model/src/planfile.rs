//! The plan file `omaco-plan/1` (`shared/spec/plan-format.md`): the one interchange format
//! of a solved plan. It carries the discretised graph, the paths and the claimed costs, so
//! that any program can check a plan from the file alone.

use std::io::{BufRead, Read, Write};
use std::path::Path;

use omaco_graph::Adjacency;
use serde::{Deserialize, Serialize};
use serde_json::{Map, Value};

use crate::{
    CostSettings, Evaluation, Instance, NodeStats, Plan, Reading, Report, Violation, check,
    evaluate,
};

/// The format tag this version reads and writes.
pub const FORMAT: &str = "omaco-plan/1";

/// Why a plan file could not be read or used.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum PlanFileError {
    #[error("{path}: {source}")]
    Io {
        path: String,
        #[source]
        source: std::io::Error,
    },
    #[error("{path}:{line}:{column}: {message}")]
    Json {
        path: String,
        line: usize,
        column: usize,
        message: String,
    },
    #[error("{path}: format {found:?} is not supported; this program reads {FORMAT:?}")]
    Format { path: String, found: String },
    #[error("{path}: {key}: {message}")]
    Invalid {
        path: String,
        key: String,
        message: String,
    },
    /// Counted before it is parsed ([`MAX_PLAN_MEMORY`]).
    #[error(
        "{path}: reading this plan file could take up to {} of memory (limit {}): \
         {positions} positions and {values} other values",
        omaco_graph::input::size_approx(*need as f64),
        omaco_graph::input::size_text(*limit)
    )]
    TooMuch {
        path: String,
        need: u64,
        limit: u64,
        positions: u64,
        values: u64,
    },
}

/// Who made the plan and how.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PlannerInfo {
    pub name: String,
    pub seed: u64,
    #[serde(default)]
    pub params: Map<String, Value>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum NodeKind {
    Task,
    Virtual,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct NodeEntry {
    pub index: usize,
    pub label: String,
    pub kind: NodeKind,
    pub x: f64,
    pub y: f64,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub period: Option<f64>,
    /// The first step a task node counts, when it was added after step 1 (`operations`
    /// version 2, `docs/operations.md`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub first_step: Option<usize>,
    /// The last step a task node counts, when it was removed before step K (version 2).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub last_step: Option<usize>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct UavEntry {
    pub id: usize,
    pub start: u32,
    pub path: Vec<u32>,
    /// The first step this UAV flies, when it joins after step 1 (`operations/1`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub first_step: Option<usize>,
    /// The last step this UAV flies, when it leaves before step K (`operations/1`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub last_step: Option<usize>,
}

/// The version of the operations addition to `omaco-plan/1` this program writes for a
/// file without task spans (`docs/operations.md`); it reads 1 and 2.
pub const OPERATIONS_VERSION: u32 = 1;

/// The version that adds task spans (`nodes[*].first_step`, `last_step`: a task node added
/// or removed by a replan). Written only when a file has them, so that a program that
/// reads version 1 refuses such a file instead of counting the nodes over every step.
pub const TASK_SPANS_VERSION: u32 = 2;

/// The operations version a file of `instance` is written with.
pub fn operations_version(instance: &Instance) -> u32 {
    if instance.task_spans.is_some() {
        TASK_SPANS_VERSION
    } else {
        OPERATIONS_VERSION
    }
}

/// The operations addition (`"operations"`, absent from plans that start cold and were
/// never replanned): the state a plan starts from and the plan it was derived from.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Operations {
    pub version: u32,
    /// `"loop"` for a loop plan (`HorizonMode::Loop`: periods read across the wrap, every
    /// UAV back at its start at step K + 1); absent for the paper's once.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mode: Option<crate::HorizonMode>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub state: Option<crate::State>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub parent: Option<Parent>,
}

/// The plan a replanned or continued plan was derived from.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Parent {
    /// `fnv1a64:` and the hex FNV-1a hash of the parent file's bytes.
    pub hash: String,
    /// Steps 1..=`kept` are the parent's, exactly.
    pub kept: usize,
    /// The events applied, as given on the command line.
    pub events: Vec<String>,
}

/// Spans from (first_step, last_step) entries of `key` (`uavs` or `nodes`): `None` when
/// no entry has one, else each within 1..=`horizon` in order (defaults 1 and `horizon`).
fn read_spans(
    path: &str,
    key: &str,
    horizon: usize,
    entries: impl Iterator<Item = (Option<usize>, Option<usize>)> + Clone,
) -> Result<Option<Vec<crate::Span>>, PlanFileError> {
    if entries.clone().all(|(f, l)| f.is_none() && l.is_none()) {
        return Ok(None);
    }
    let mut spans = Vec::new();
    for (i, (f, l)) in entries.enumerate() {
        let (first, last) = (f.unwrap_or(1), l.unwrap_or(horizon));
        if first == 0 || first > last || last > horizon {
            return Err(PlanFileError::Invalid {
                path: path.to_string(),
                key: format!("{key}[{i}].first_step"),
                message: format!("steps {first}..={last} do not lie in 1..={horizon} in order"),
            });
        }
        spans.push(crate::Span { first, last });
    }
    Ok(Some(spans))
}

/// The hash recorded in [`Parent::hash`].
pub fn file_hash(bytes: &[u8]) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= b as u64;
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    format!("fnv1a64:{h:016x}")
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Metrics {
    pub j1: f64,
    /// `null` where +infinity.
    pub j2: Option<f64>,
    /// `null` where +infinity.
    pub j: Option<f64>,
    pub min_entropy: f64,
    /// The model's per-node statistics (`tail`, f_{K,i}, is an addition to the format).
    pub per_node: Vec<NodeStats>,
    /// The first `check::LISTED` violations of each constraint (all of them, but for a
    /// plan that breaks its constraints thousands of times).
    pub violations: Vec<Violation>,
    /// Every violation counted, where `violations` lists only some (an addition to the
    /// format; absent when the list is whole).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub violations_total: Option<usize>,
    /// Edge swaps (not a constraint of the paper; reported beside them).
    #[serde(default)]
    pub swaps: usize,
    /// Moves a planner made although nothing feasible was allowed (`model.md`).
    #[serde(default)]
    pub forced_moves: usize,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub idleness: Option<Value>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub privacy: Option<Value>,
}

/// How the planner's run converged (optional: files written before it, and plans not made
/// by a planner, have none). Lets a reader check the J after the first iteration and the
/// iteration of the best (`model.md`) without rerunning.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunHistory {
    /// The best-so-far J after each iteration (or rollout); `null` where +infinity.
    pub best_per_iteration: Vec<Option<f64>>,
    /// J after the first iteration; `null` where +infinity.
    pub first_iteration_j: Option<f64>,
    /// The first 1-based iteration whose best-so-far J equals the final J.
    pub best_iteration: usize,
}

impl RunHistory {
    /// The history of a run from its best-so-far J per iteration and its iteration of the
    /// best.
    pub fn new(best_per_iteration: &[f64], best_iteration: usize) -> Self {
        RunHistory {
            best_per_iteration: best_per_iteration.iter().map(|&j| finite(j)).collect(),
            first_iteration_j: best_per_iteration.first().and_then(|&j| finite(j)),
            best_iteration,
        }
    }

    /// Where the history contradicts itself or the plan's J (`j`, `None` for +infinity;
    /// relative tolerance 1e-9, as [`PlanFile::mismatches`]).
    pub fn mismatches(&self, j: Option<f64>) -> Vec<String> {
        let mut out = Vec::new();
        let h = &self.best_per_iteration;
        let Some(&last) = h.last() else {
            return out;
        };
        if h[0] != self.first_iteration_j {
            out.push("history.first_iteration_j: not the first entry of best_per_iteration".into());
        }
        let close = match (last, j) {
            (None, None) => true,
            (Some(a), Some(b)) => (a - b).abs() <= 1e-9 * a.abs().max(b.abs()).max(1.0),
            _ => false,
        };
        if !close {
            out.push(format!(
                "history.best_per_iteration: ends at {}, the plan's J is {}",
                last.map_or("null".into(), |v| v.to_string()),
                j.map_or("null".into(), |v| v.to_string())
            ));
        }
        // The history's own final entry, bit for bit: the definition of `model.md`.
        let first = h.iter().position(|&x| x == last).map_or(0, |i| i + 1);
        if first != self.best_iteration {
            out.push(format!(
                "history.best_iteration: file says {}, the first iteration with the final J is \
                 {first}",
                self.best_iteration
            ));
        }
        out
    }
}

/// The whole plan file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PlanFile {
    pub format: String,
    pub scenario: String,
    pub planner: PlannerInfo,
    pub step_seconds: f64,
    pub horizon: usize,
    pub weight: f64,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reading: Option<Reading>,
    pub nodes: Vec<NodeEntry>,
    pub edges: Vec<[u32; 2]>,
    pub uavs: Vec<UavEntry>,
    pub metrics: Metrics,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub history: Option<RunHistory>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub operations: Option<Operations>,
}

fn finite(x: f64) -> Option<f64> {
    x.is_finite().then_some(x)
}

impl Metrics {
    /// Every violation the file counts, listed or not.
    pub fn violation_count(&self) -> usize {
        self.violations_total.unwrap_or(self.violations.len())
    }

    /// The metrics of an evaluation and a checker report.
    pub fn new(eval: &Evaluation, report: &Report, forced_moves: usize) -> Self {
        Metrics {
            j1: eval.costs.j1,
            j2: finite(eval.costs.j2),
            j: finite(eval.costs.j),
            min_entropy: eval.costs.min_entropy,
            per_node: eval.per_node.clone(),
            violations: report.violations.clone(),
            violations_total: (report.total() > report.violations.len()).then(|| report.total()),
            swaps: report.swap_count(),
            forced_moves,
            idleness: None,
            privacy: None,
        }
    }
}

impl PlanFile {
    /// A plan file for `plan` on `instance`, with costs recomputed by the model.
    pub fn new(
        instance: &Instance,
        plan: &Plan,
        planner: PlannerInfo,
        forced_moves: usize,
    ) -> Self {
        let eval = evaluate(instance, plan);
        let report = check(instance, plan);
        Self::measured(instance, plan, planner, forced_moves, &eval, &report)
    }

    /// [`PlanFile::new`] with the model's evaluation and checker report of `plan` made
    /// already (`evaluate(instance, plan)`, `check(instance, plan)`), for a caller that
    /// needs them too: on a long plan each is seconds.
    pub fn measured(
        instance: &Instance,
        plan: &Plan,
        planner: PlannerInfo,
        forced_moves: usize,
        eval: &Evaluation,
        report: &Report,
    ) -> Self {
        let mut metrics = Metrics::new(eval, report, forced_moves);
        metrics.idleness = serde_json::to_value(crate::idleness::idleness(instance, plan)).ok();
        metrics.privacy = serde_json::to_value(crate::privacy::privacy(
            instance,
            plan,
            &crate::privacy::PrivacySettings::default(),
        ))
        .ok();
        let nodes = instance
            .positions
            .iter()
            .enumerate()
            .map(|(i, p)| {
                let task = i < instance.task_count;
                NodeEntry {
                    index: i,
                    label: if task {
                        instance.labels[i].clone()
                    } else {
                        format!("v{}", i - instance.task_count)
                    },
                    kind: if task {
                        NodeKind::Task
                    } else {
                        NodeKind::Virtual
                    },
                    x: p[0],
                    y: p[1],
                    period: task.then(|| instance.periods[i]),
                    first_step: task
                        .then(|| instance.task_span(i).0 + 1)
                        .filter(|&f| f != 1),
                    last_step: task
                        .then(|| instance.task_span(i).1)
                        .filter(|&l| l != instance.horizon),
                }
            })
            .collect();
        PlanFile {
            format: FORMAT.to_string(),
            scenario: instance.name.clone(),
            planner,
            step_seconds: instance.step_seconds,
            horizon: instance.horizon,
            weight: instance.cost.weight,
            reading: (instance.cost.reading != Reading::Paper).then_some(instance.cost.reading),
            nodes,
            edges: instance
                .adjacency
                .pairs()
                .into_iter()
                .map(|(a, b)| [a, b])
                .collect(),
            uavs: plan
                .paths
                .iter()
                .enumerate()
                .map(|(m, p)| UavEntry {
                    id: m + 1,
                    // A plan with more paths than UAVs breaks (4); the checker says so.
                    start: instance
                        .starts
                        .get(m)
                        .copied()
                        .unwrap_or_else(|| p.first().copied().unwrap_or(0)),
                    path: p.clone(),
                    first_step: instance
                        .spans
                        .as_ref()
                        .and_then(|s| s.get(m))
                        .map(|s| s.first)
                        .filter(|&f| f != 1),
                    last_step: instance
                        .spans
                        .as_ref()
                        .and_then(|s| s.get(m))
                        .map(|s| s.last)
                        .filter(|&l| l != instance.horizon),
                })
                .collect(),
            metrics,
            history: None,
            operations: (instance.state.is_some()
                || instance.is_loop()
                || instance.task_spans.is_some())
            .then(|| Operations {
                version: operations_version(instance),
                mode: instance.is_loop().then_some(crate::HorizonMode::Loop),
                state: instance.state.clone(),
                parent: None,
            }),
        }
    }

    /// The file with the run's history recorded.
    pub fn with_history(mut self, history: RunHistory) -> Self {
        self.history = Some(history);
        self
    }

    pub fn plan(&self) -> Plan {
        Plan::new(self.uavs.iter().map(|u| u.path.clone()).collect())
    }

    /// Rebuilds the instance from the file alone, checking that it is self-consistent.
    /// `path` names the file in errors.
    pub fn instance(&self, path: &str) -> Result<Instance, PlanFileError> {
        let bad = |key: &str, message: String| PlanFileError::Invalid {
            path: path.to_string(),
            key: key.to_string(),
            message,
        };
        if self.format != FORMAT {
            return Err(PlanFileError::Format {
                path: path.to_string(),
                found: self.format.clone(),
            });
        }
        if !(self.step_seconds.is_finite() && self.step_seconds > 0.0) {
            return Err(bad(
                "step_seconds",
                format!("{} must be > 0", self.step_seconds),
            ));
        }
        if !(0.0..=1.0).contains(&self.weight) {
            return Err(bad("weight", format!("{} must lie in [0, 1]", self.weight)));
        }
        let max = crate::scenario::file::MAX_STEPS;
        if self.horizon == 0 || self.horizon > max {
            return Err(bad(
                "horizon",
                format!("{} must lie in 1..={max}", self.horizon),
            ));
        }
        let n = self.nodes.len();
        if n >= u32::MAX as usize {
            return Err(bad("nodes", "too many nodes".into()));
        }
        let mut task_count = 0;
        let mut labels = Vec::new();
        let mut periods = Vec::new();
        let mut positions = Vec::with_capacity(n);
        for (i, node) in self.nodes.iter().enumerate() {
            let key = format!("nodes[{i}]");
            if node.index != i {
                return Err(bad(
                    &key,
                    format!("index {} is not its position {i}", node.index),
                ));
            }
            if !(node.x.is_finite() && node.y.is_finite()) {
                return Err(bad(&key, "non-finite coordinate".into()));
            }
            // As in a scenario: farther out, distances (and exported degrees) overflow.
            let far = crate::scenario::file::MAX_COORDINATE;
            for (axis, v) in [("x", node.x), ("y", node.y)] {
                if v.abs() > far {
                    return Err(bad(
                        &format!("{key}.{axis}"),
                        format!(
                            "coordinate {} m is too far out: distances would overflow; \
                             coordinates must be within ±{} m",
                            omaco_graph::number(v),
                            omaco_graph::number(far)
                        ),
                    ));
                }
            }
            match node.kind {
                NodeKind::Virtual if node.first_step.is_some() || node.last_step.is_some() => {
                    return Err(bad(
                        &format!("{key}.first_step"),
                        "a virtual node has no span; only task nodes count over steps".into(),
                    ));
                }
                NodeKind::Virtual if node.period.is_some() => {
                    return Err(bad(
                        &format!("{key}.period"),
                        "a virtual node has no period; only task nodes do".into(),
                    ));
                }
                NodeKind::Task => {
                    if task_count != i {
                        return Err(bad(
                            &key,
                            "task nodes must come before virtual nodes".into(),
                        ));
                    }
                    let t = node
                        .period
                        .ok_or_else(|| bad(&key, "task node without a period".into()))?;
                    if !(t.is_finite() && t > 0.0) {
                        return Err(bad(&key, format!("period {t} must be > 0")));
                    }
                    task_count += 1;
                    labels.push(node.label.clone());
                    periods.push(t);
                }
                NodeKind::Virtual => {}
            }
            positions.push([node.x, node.y]);
        }
        if task_count == 0 {
            return Err(bad("nodes", "no task node".into()));
        }
        // Two task nodes with one label would be one node to anyone reading the labels.
        let mut seen_labels = std::collections::HashMap::with_capacity(task_count);
        for (i, l) in labels.iter().enumerate() {
            if let Some(j) = seen_labels.insert(l.as_str(), i) {
                return Err(bad(
                    &format!("nodes[{i}].label"),
                    format!("label {l:?} is also the label of nodes[{j}]"),
                ));
            }
        }
        let mut pairs = Vec::with_capacity(self.edges.len());
        let mut seen_edges = std::collections::HashMap::with_capacity(self.edges.len());
        for (e, &[a, b]) in self.edges.iter().enumerate() {
            if a == b && (a as usize) < n {
                return Err(bad(
                    &format!("edges[{e}]"),
                    format!("[{a}, {b}] joins node {a} to itself; an edge joins two nodes"),
                ));
            }
            if a as usize >= n || b as usize >= n {
                return Err(bad(
                    &format!("edges[{e}]"),
                    format!("[{a}, {b}] is not an edge of {n} nodes"),
                ));
            }
            if let Some(f) = seen_edges.insert((a.min(b), a.max(b)), e) {
                return Err(bad(
                    &format!("edges[{e}]"),
                    format!("[{a}, {b}] is listed twice (also edges[{f}]); each pair once"),
                ));
            }
            pairs.push((a, b));
        }
        let adjacency = Adjacency::from_edges(n, &pairs);
        // A virtual node is an inner point of one edge: exactly two neighbours.
        if let Some(v) = (task_count..n).find(|&v| adjacency.neighbours(v as u32).len() != 2) {
            return Err(bad(
                &format!("nodes[{v}]"),
                format!(
                    "virtual node with {} neighbours; an inner point of an edge has 2",
                    adjacency.neighbours(v as u32).len()
                ),
            ));
        }
        let mut starts = Vec::with_capacity(self.uavs.len());
        let mut seen_ids = std::collections::HashMap::with_capacity(self.uavs.len());
        for (m, u) in self.uavs.iter().enumerate() {
            // Exporters name files by id: two UAVs with one id would overwrite a mission.
            if let Some(o) = seen_ids.insert(u.id, m) {
                return Err(bad(
                    &format!("uavs[{m}].id"),
                    format!("id {} is also the id of uavs[{o}]", u.id),
                ));
            }
            if u.path.len() > self.horizon {
                return Err(bad(
                    &format!("uavs[{m}].path"),
                    format!(
                        "{} positions, more than the horizon of {} steps",
                        u.path.len(),
                        self.horizon
                    ),
                ));
            }
            if u.start as usize >= n {
                return Err(bad(
                    &format!("uavs[{m}].start"),
                    format!("node {} does not exist", u.start),
                ));
            }
            starts.push(u.start);
        }
        let spans = self.spans(path)?;
        let task_spans = self.task_spans(path, task_count)?;
        let version = self.operations.as_ref().map(|o| o.version);
        if task_spans.is_some() && version.is_none_or(|v| v < TASK_SPANS_VERSION) {
            return Err(bad(
                "operations.version",
                format!(
                    "task nodes with first_step or last_step need operations version \
                     {TASK_SPANS_VERSION}"
                ),
            ));
        }
        let state = match &self.operations {
            None => None,
            Some(ops) => {
                if !(OPERATIONS_VERSION..=TASK_SPANS_VERSION).contains(&ops.version) {
                    return Err(bad(
                        "operations.version",
                        format!(
                            "{} is not supported; this program reads versions \
                             {OPERATIONS_VERSION} and {TASK_SPANS_VERSION}",
                            ops.version
                        ),
                    ));
                }
                if let Some(st) = &ops.state {
                    if st.waiting_steps.len() != task_count {
                        return Err(bad(
                            "operations.state.waiting_steps",
                            format!(
                                "{} entries for {task_count} task nodes",
                                st.waiting_steps.len()
                            ),
                        ));
                    }
                    if st.previous.len() != self.uavs.len() {
                        return Err(bad(
                            "operations.state.previous",
                            format!("{} entries for {} UAVs", st.previous.len(), self.uavs.len()),
                        ));
                    }
                    if let Some(&w) = st
                        .waiting_steps
                        .iter()
                        .flatten()
                        .find(|&&w| w as usize > max)
                    {
                        return Err(bad(
                            "operations.state.waiting_steps",
                            format!("{w} steps is more than {max}"),
                        ));
                    }
                    if let Some(q) = st.previous.iter().flatten().find(|&&q| q as usize >= n) {
                        return Err(bad(
                            "operations.state.previous",
                            format!("node {q} does not exist"),
                        ));
                    }
                }
                if ops.mode == Some(crate::HorizonMode::Loop)
                    && (ops.state.is_some() || spans.is_some() || task_spans.is_some())
                {
                    return Err(bad(
                        "operations.mode",
                        "a loop plan starts cold and flies every UAV over the whole lap; this \
                         file also has a state, UAVs that join or leave or task spans"
                            .into(),
                    ));
                }
                ops.state.clone()
            }
        };
        let mode = self
            .operations
            .as_ref()
            .and_then(|o| o.mode)
            .unwrap_or_default();
        Ok(Instance {
            name: self.scenario.clone(),
            task_count,
            labels,
            periods,
            positions,
            adjacency,
            step_seconds: self.step_seconds,
            horizon: self.horizon,
            starts,
            cost: CostSettings {
                weight: self.weight,
                reading: self.reading.unwrap_or_default(),
                mode,
            },
            state,
            spans,
            task_spans,
        })
    }

    /// The spans of task nodes added or removed by a replan (`None` when every task node
    /// counts over 1..=K).
    fn task_spans(
        &self,
        path: &str,
        task_count: usize,
    ) -> Result<Option<Vec<crate::Span>>, PlanFileError> {
        let nodes = self.nodes[..task_count]
            .iter()
            .map(|u| (u.first_step, u.last_step));
        read_spans(path, "nodes", self.horizon, nodes)
    }

    /// The spans of UAVs that join or leave (`None` when every UAV flies 1..=K).
    fn spans(&self, path: &str) -> Result<Option<Vec<crate::Span>>, PlanFileError> {
        let uavs = self.uavs.iter().map(|u| (u.first_step, u.last_step));
        read_spans(path, "uavs", self.horizon, uavs)
    }

    /// Where the file's claimed metrics differ from those recomputed on `instance`
    /// (relative tolerance 1e-9). Empty when every claim holds.
    pub fn mismatches(&self, instance: &Instance) -> Vec<String> {
        let plan = self.plan();
        let fresh = Metrics::new(&evaluate(instance, &plan), &check(instance, &plan), 0);
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-9 * a.abs().max(b.abs()).max(1.0);
        let opt = |a: Option<f64>, b: Option<f64>| match (a, b) {
            (None, None) => true,
            (Some(a), Some(b)) => close(a, b),
            _ => false,
        };
        // `null` is how the file writes +infinity.
        let show = |x: Option<f64>| x.map_or("null (+infinity)".to_string(), |v| v.to_string());
        let mut out = Vec::new();
        let claim = &self.metrics;
        if !close(claim.j1, fresh.j1) {
            out.push(format!(
                "j1: file says {}, recomputed {}",
                claim.j1, fresh.j1
            ));
        }
        if !opt(claim.j2, fresh.j2) {
            out.push(format!(
                "j2: file says {}, recomputed {}",
                show(claim.j2),
                show(fresh.j2)
            ));
        }
        if !opt(claim.j, fresh.j) {
            out.push(format!(
                "j: file says {}, recomputed {}",
                show(claim.j),
                show(fresh.j)
            ));
        }
        if !close(claim.min_entropy, fresh.min_entropy) {
            out.push(format!(
                "min_entropy: file says {}, recomputed {}",
                claim.min_entropy, fresh.min_entropy
            ));
        }
        if claim.per_node.len() != fresh.per_node.len() {
            out.push(format!(
                "per_node: file lists {} nodes, the plan has {} task nodes",
                claim.per_node.len(),
                fresh.per_node.len()
            ));
        } else {
            for (a, b) in claim.per_node.iter().zip(&fresh.per_node) {
                let mut wrong = Vec::new();
                if a.index != b.index {
                    wrong.push("index");
                }
                if a.visits != b.visits {
                    wrong.push("visits");
                }
                if a.periods.len() != b.periods.len()
                    || !a.periods.iter().zip(&b.periods).all(|(x, y)| close(*x, *y))
                {
                    wrong.push("periods");
                }
                for (name, x, y) in [
                    ("max_period", a.max_period, b.max_period),
                    ("mean_period", a.mean_period, b.mean_period),
                    ("entropy", a.entropy, b.entropy),
                    ("overdue", a.overdue, b.overdue),
                ] {
                    if !close(x, y) {
                        wrong.push(name);
                    }
                }
                // Files of other programs have no tail (read as 0): only a claimed,
                // non-zero tail is a claim ([`PlanFile::unchecked`] lists the others).
                if a.tail != 0.0 && !close(a.tail, b.tail) {
                    wrong.push("tail");
                }
                if !wrong.is_empty() {
                    out.push(format!(
                        "per_node[{}].{}: the file's figures differ from the plan's",
                        b.index,
                        wrong.join(", .")
                    ));
                }
            }
        }
        if let Some(c) = self.implied_step_seconds(instance, &fresh)
            && !close(c, self.step_seconds)
        {
            out.push(format!(
                "step_seconds: file says {}, but its periods are those of {c} s per step",
                self.step_seconds
            ));
        }
        if claim.violation_count() != fresh.violation_count() {
            out.push(format!(
                "violations: file counts {}, the checker finds {}",
                claim.violation_count(),
                fresh.violation_count()
            ));
        } else if claim.violations.len() != fresh.violations.len() {
            out.push(format!(
                "violations: file lists {}, the checker lists {}",
                claim.violations.len(),
                fresh.violations.len()
            ));
        } else if let Some((t, (a, b))) = claim
            .violations
            .iter()
            .zip(&fresh.violations)
            .enumerate()
            .find(|(_, (a, b))| a != b)
        {
            out.push(format!(
                "violations[{t}]: file says ({}) step {:?} UAV {:?} {:?}, the checker finds ({}) \
                 step {:?} UAV {:?} {:?}",
                a.constraint, a.step, a.uav, a.detail, b.constraint, b.step, b.uav, b.detail
            ));
        }
        if claim.swaps != fresh.swaps {
            out.push(format!(
                "swaps: file says {}, recomputed {}",
                claim.swaps, fresh.swaps
            ));
        }
        if let Some(said) = &claim.idleness {
            let again = serde_json::to_value(crate::idleness::idleness(instance, &plan))
                .unwrap_or(Value::Null);
            diff_claims("idleness", said, &again, &mut out);
        }
        if let Some(said) = &claim.privacy {
            // The settings are the file's own choice; the figures must follow from them.
            match said
                .get("settings")
                .map(crate::privacy::PrivacySettings::deserialize)
            {
                Some(Ok(settings)) if settings_are_bounded(&settings) => {
                    let again =
                        serde_json::to_value(crate::privacy::privacy(instance, &plan, &settings))
                            .unwrap_or(Value::Null);
                    diff_claims("privacy", said, &again, &mut out);
                }
                Some(Ok(_)) => out.push(
                    "privacy.settings: more than a check can recompute (at most 16 \
                     histories of up to 64 entries, 16 tau fractions, a lag of 10000 steps)"
                        .into(),
                ),
                Some(Err(e)) => out.push(format!("privacy.settings: unreadable ({e})")),
                None => out.push("privacy.settings: missing; the figures cannot be checked".into()),
            }
        }
        if let Some(h) = &self.history {
            out.extend(h.mismatches(fresh.j));
        }
        out
    }

    /// The seconds per step that the claimed periods imply, when they imply one: every
    /// claimed period divided by the recomputed one in steps. `None` when there is no
    /// period or they disagree among themselves (then `per_node` says so).
    fn implied_step_seconds(&self, instance: &Instance, fresh: &Metrics) -> Option<f64> {
        let c = instance.step_seconds;
        let mut ratio: Option<f64> = None;
        for (a, b) in self.metrics.per_node.iter().zip(&fresh.per_node) {
            if a.periods.len() != b.periods.len() {
                return None;
            }
            for (x, y) in a.periods.iter().zip(&b.periods) {
                let r = x / (y / c);
                match ratio {
                    None => ratio = Some(r),
                    Some(q) if (q - r).abs() <= 1e-9 * q.abs().max(1.0) => {}
                    Some(_) => return None,
                }
            }
        }
        ratio.filter(|r| r.is_finite())
    }

    /// Fields of the file that [`PlanFile::mismatches`] does not check, each with why.
    pub fn unchecked(&self) -> Vec<String> {
        let mut out = vec![
            "planner (name, seed, params) and scenario: who made the plan, not a figure of it"
                .to_string(),
            format!(
                "metrics.forced_moves ({}): echoed; the planner's count of moves made against \
                 its rules cannot be recounted from the paths",
                self.metrics.forced_moves
            ),
        ];
        let no_tail = self
            .metrics
            .per_node
            .iter()
            .filter(|s| s.tail == 0.0)
            .count();
        if no_tail > 0 {
            out.push(format!(
                "per_node[*].tail of {no_tail} node(s): absent or 0, read as no claim"
            ));
        }
        if self.metrics.idleness.is_none() {
            out.push("metrics.idleness: absent".into());
        }
        if self.metrics.privacy.is_none() {
            out.push("metrics.privacy: absent".into());
        }
        out
    }

    /// Parses a plan file's text; `path` names it in errors.
    ///
    /// A first pass reads only the format, the horizon and the length of each path,
    /// skipping every value without storing it, so that a path far longer than the
    /// horizon is refused before it is allocated.
    pub fn from_json_str(text: &str, path: &str) -> Result<Self, PlanFileError> {
        Self::from_json_bytes(text.as_bytes(), path, MAX_PLAN_MEMORY)
    }

    /// [`PlanFile::from_json_str`] of bytes (UTF-8 is checked where it matters, in
    /// strings: any other byte above 127 is a syntax error), a byte-order mark skipped,
    /// parsed into at most `memory` by [`Tally::bytes`].
    fn from_json_bytes(bytes: &[u8], path: &str, memory: u64) -> Result<Self, PlanFileError> {
        let text = bytes.strip_prefix("\u{feff}".as_bytes()).unwrap_or(bytes);
        Self::parse(|| Ok(serde_json::de::SliceRead::new(text)), path, memory)
    }

    /// Reads the plan file at `path`, at most [`MAX_PLAN_BYTES`] of it.
    pub fn read(path: &Path) -> Result<Self, PlanFileError> {
        Self::read_limited(path, MAX_PLAN_BYTES, MAX_PLAN_MEMORY)
    }

    /// [`PlanFile::read`] under other limits: at most `bytes` of text, parsed into at
    /// most `memory` by [`Tally::bytes`].
    pub fn read_limited(path: &Path, bytes: u64, memory: u64) -> Result<Self, PlanFileError> {
        Self::read_with(path, bytes, memory, READ_WHOLE)
    }

    /// A file of at most `whole` bytes is read whole and parsed from memory, 2 to 3 times
    /// faster; a larger one is parsed as it is read, in the same two passes, and never
    /// held as text: a file near the limit would otherwise hold its text and the plan
    /// parsed from it at once.
    fn read_with(path: &Path, bytes: u64, memory: u64, whole: u64) -> Result<Self, PlanFileError> {
        let name = path.display().to_string();
        let io = |source| PlanFileError::Io {
            path: name.clone(),
            source,
        };
        let mut file = omaco_graph::input::open_limited(path, bytes).map_err(io)?;
        if file.size() <= whole {
            let mut text = Vec::new();
            file.read_to_end(&mut text).map_err(io)?;
            return Self::from_json_bytes(&text, &name, memory);
        }
        let open = || Ok(serde_json::de::IoRead::new(text_start(file.again()?)?));
        Self::parse(open, &name, memory)
    }

    /// The two passes over a text that `open` gives from its first byte at each call.
    fn parse<'de, R: serde_json::de::Read<'de>>(
        mut open: impl FnMut() -> std::io::Result<R>,
        path: &str,
        memory: u64,
    ) -> Result<Self, PlanFileError> {
        let io = |source| PlanFileError::Io {
            path: path.to_string(),
            source,
        };
        let json = |e: serde_json::Error| {
            if e.is_io() {
                // Over the limit, or the disk failed: the file's fault is not its syntax.
                io(e.into())
            } else {
                PlanFileError::Json {
                    path: path.to_string(),
                    line: e.line(),
                    column: e.column(),
                    message: e.to_string(),
                }
            }
        };
        let (shape, counted) = Shape::of(open().map_err(io)?);
        match counted {
            Ok(()) => {
                // serde would read an array as a struct, field by field (`[1, 2]` as format 1).
                if shape.array {
                    return Err(PlanFileError::Json {
                        path: path.to_string(),
                        line: 1,
                        column: 1,
                        message: "a JSON array; a plan file is one JSON object".into(),
                    });
                }
                shape.check(path, memory)?;
            }
            Err(e) if e.is_io() => return Err(json(e)),
            // The full parse reports what is wrong, where: it stops there too, holding at
            // most what was counted before.
            Err(_) => shape.check_memory(path, memory)?,
        }
        let mut de = serde_json::Deserializer::new(open().map_err(io)?);
        let file = Self::deserialize(&mut de).map_err(json)?;
        de.end().map_err(json)?;
        Ok(file)
    }

    pub fn to_json_string(&self) -> String {
        let mut out = Vec::new();
        self.write_json(&mut out)
            .expect("a plan file always serialises");
        // serde_json writes UTF-8 only.
        String::from_utf8(out).expect("JSON is UTF-8")
    }

    /// The file's text, as [`PlanFile::to_json_string`] makes it, into `w`.
    fn write_json<W: Write>(&self, w: W) -> std::io::Result<()> {
        let mut ser = serde_json::Serializer::with_formatter(w, Pretty::default());
        // An I/O error comes back as itself (`From<serde_json::Error> for io::Error`).
        self.serialize(&mut ser).map_err(std::io::Error::from)
    }

    /// Writes atomically: a temporary file beside `path`, then a rename, so that a failed
    /// or killed write never leaves a partial plan. The text is streamed into the file,
    /// never held whole: a plan of 10⁷ positions is hundreds of megabytes.
    pub fn write(&self, path: &Path) -> Result<(), PlanFileError> {
        write_atomic_with(path, |f| {
            let mut w = std::io::BufWriter::with_capacity(1 << 16, f);
            self.write_json(&mut w)?;
            w.flush()
        })
        .map_err(|source| PlanFileError::Io {
            path: path.display().to_string(),
            source,
        })
    }
}

/// serde_json's pretty layout (`to_string_pretty`: two spaces, `": "`) byte for byte,
/// with each line break and its indentation written as one slice: most lines of a plan
/// file are one position of a path, and serde_json's `PrettyFormatter` writes their
/// indentation two bytes at a time.
#[derive(Debug, Default)]
struct Pretty {
    depth: usize,
    has_value: bool,
    /// "\n" and then at least 2 × `depth` spaces.
    line: Vec<u8>,
}

impl Pretty {
    fn new_line<W: ?Sized + Write>(&mut self, w: &mut W) -> std::io::Result<()> {
        let len = 1 + 2 * self.depth;
        if self.line.len() < len {
            self.line.resize(len.max(1), b' ');
            self.line[0] = b'\n';
        }
        w.write_all(&self.line[..len])
    }

    fn next<W: ?Sized + Write>(&mut self, w: &mut W, first: bool) -> std::io::Result<()> {
        if !first {
            w.write_all(b",")?;
        }
        self.new_line(w)
    }

    fn close<W: ?Sized + Write>(&mut self, w: &mut W, bracket: &[u8]) -> std::io::Result<()> {
        self.depth -= 1;
        if self.has_value {
            self.new_line(w)?;
        }
        w.write_all(bracket)
    }
}

impl serde_json::ser::Formatter for Pretty {
    fn begin_array<W: ?Sized + Write>(&mut self, w: &mut W) -> std::io::Result<()> {
        self.depth += 1;
        self.has_value = false;
        w.write_all(b"[")
    }

    fn end_array<W: ?Sized + Write>(&mut self, w: &mut W) -> std::io::Result<()> {
        self.close(w, b"]")
    }

    fn begin_array_value<W: ?Sized + Write>(
        &mut self,
        w: &mut W,
        first: bool,
    ) -> std::io::Result<()> {
        self.next(w, first)
    }

    fn end_array_value<W: ?Sized + Write>(&mut self, _w: &mut W) -> std::io::Result<()> {
        self.has_value = true;
        Ok(())
    }

    fn begin_object<W: ?Sized + Write>(&mut self, w: &mut W) -> std::io::Result<()> {
        self.depth += 1;
        self.has_value = false;
        w.write_all(b"{")
    }

    fn end_object<W: ?Sized + Write>(&mut self, w: &mut W) -> std::io::Result<()> {
        self.close(w, b"}")
    }

    fn begin_object_key<W: ?Sized + Write>(
        &mut self,
        w: &mut W,
        first: bool,
    ) -> std::io::Result<()> {
        self.next(w, first)
    }

    fn begin_object_value<W: ?Sized + Write>(&mut self, w: &mut W) -> std::io::Result<()> {
        w.write_all(b": ")
    }

    fn end_object_value<W: ?Sized + Write>(&mut self, _w: &mut W) -> std::io::Result<()> {
        self.has_value = true;
        Ok(())
    }
}

impl PlanFile {
    /// The privacy settings [`PlanFile::mismatches`] recomputes the file's privacy claims
    /// with: the file's own, when it has them and they are bounded; `None` otherwise (its
    /// figures are then reported, not recomputed). For estimating that work up front.
    pub fn recheck_settings(&self) -> Option<crate::privacy::PrivacySettings> {
        let said = self.metrics.privacy.as_ref()?.get("settings")?;
        crate::privacy::PrivacySettings::deserialize(said)
            .ok()
            .filter(settings_are_bounded)
    }
}

/// Settings a check can afford to recompute: a file is not trusted to ask for 10⁶
/// histories (each costs a sort), histories as long as the plan, or a lag that makes
/// following quadratic.
fn settings_are_bounded(s: &crate::privacy::PrivacySettings) -> bool {
    s.history.len() <= 16
        && s.tau_fractions.len() <= 16
        && s.history.iter().all(|&h| h <= MAX_HISTORY)
        && s.follow_lag <= MAX_FOLLOW_LAG
}

/// Longest history and lag [`settings_are_bounded`] lets through.
const MAX_HISTORY: usize = 64;
const MAX_FOLLOW_LAG: usize = 10_000;

/// At most this many differences are listed per measure; the rest are counted.
const MAX_LISTED: usize = 5;

/// Compares a claimed JSON measure with the recomputed one, key by key (numbers within
/// a relative 1e-9), and pushes the paths that differ; keys the file does not have are
/// no claim.
fn diff_claims(root: &str, said: &Value, again: &Value, out: &mut Vec<String>) {
    let mut found = Vec::new();
    diff_value(root.to_string(), said, again, &mut found);
    let extra = found.len().saturating_sub(MAX_LISTED);
    out.extend(found.into_iter().take(MAX_LISTED));
    if extra > 0 {
        out.push(format!("{root}: and {extra} more difference(s)"));
    }
}

fn diff_value(at: String, said: &Value, again: &Value, out: &mut Vec<String>) {
    match (said, again) {
        (Value::Number(a), Value::Number(b)) => {
            let (a, b) = (
                a.as_f64().unwrap_or(f64::NAN),
                b.as_f64().unwrap_or(f64::NAN),
            );
            // NaN on either side is a difference too.
            let same = (a - b).abs() <= 1e-9 * a.abs().max(b.abs()).max(1.0);
            if !same {
                out.push(format!("{at}: file says {a}, recomputed {b}"));
            }
        }
        (Value::Object(a), Value::Object(b)) => {
            for (k, v) in a {
                match b.get(k) {
                    Some(w) => diff_value(format!("{at}.{k}"), v, w, out),
                    None => out.push(format!("{at}.{k}: not a figure this program computes")),
                }
            }
        }
        (Value::Array(a), Value::Array(b)) => {
            if a.len() != b.len() {
                out.push(format!(
                    "{at}: file lists {} entries, recomputed {}",
                    a.len(),
                    b.len()
                ));
            } else {
                for (t, (v, w)) in a.iter().zip(b).enumerate() {
                    diff_value(format!("{at}[{t}]"), v, w, out);
                }
            }
        }
        (a, b) if a == b => {}
        (a, b) => out.push(format!("{at}: file says {a}, recomputed {b}")),
    }
}

/// What the first pass of [`PlanFile::parse`] reads: the format, the horizon, the longest
/// path, and a count of every value the full parse will store ([`Tally`]). Values of keys a
/// plan file does not have are skipped uncounted (the full parse skips them too).
#[derive(Default)]
struct Shape {
    /// The text is a JSON array.
    array: bool,
    format: Option<String>,
    horizon: Option<u64>,
    /// The longest path (the first of them) and its length.
    longest: Option<(usize, u64)>,
    tally: Tally,
}

/// What the values of a text hold once parsed.
#[derive(Debug, Default, Clone, Copy, PartialEq)]
struct Tally {
    /// Entries of `uavs[*].path`.
    positions: u64,
    /// Every other value, each key of an object included.
    values: u64,
    /// Bytes of the strings among them.
    string_bytes: u64,
}

impl Tally {
    /// An upper bound on the bytes the parsed values hold: a position is a `u32` in a `Vec`
    /// that may have grown to twice its length; any other value at most a
    /// `serde_json::Value` (32 bytes, the largest of what the fields hold per value) in a
    /// `Vec` or a map that may be half empty; a string its bytes besides. `[0,0,...]` in a
    /// free-form claim is 2 bytes of text a value: this is what a byte limit alone misses.
    fn bytes(&self) -> u64 {
        self.positions
            .saturating_mul(8)
            .saturating_add(self.values.saturating_mul(64))
            .saturating_add(self.string_bytes)
    }
}

/// Plan files up to this size are read whole before they are parsed ([`PlanFile::read`]).
const READ_WHOLE: u64 = 64 * 1024 * 1024;

/// Plan files larger than this are refused when read: 1 GiB, over twice the largest scale
/// case's file (10,000 task nodes, 200 UAVs, K = 100,000: 2·10⁷ positions, 453 MB), which
/// `solve` refuses to write above ([`estimated_bytes`]).
pub const MAX_PLAN_BYTES: u64 = 1024 * 1024 * 1024;

/// An estimate, made before there is a plan, of the bytes [`PlanFile::write`] writes for
/// a plan of `horizon` steps on the site and fleet of `instance` (its own horizon, or a
/// continued one), whose UAVs reach a task node every `steps_per_visit` steps on average
/// (the metrics grow with the visits). Nodes, edges and positions are counted as
/// their lines of the layout, a coordinate as [`COORDINATE`] bytes and every position at
/// the width of the largest node index; a visit as its lines in `per_node` and
/// `idleness` (40 bytes, for periods of five or six digits), a task node and a UAV as
/// their fixed entries in the metrics (1,500 and 2,000 bytes; the intruder's figures make
/// a node's entries vary from 700 to 2,400 bytes). It errs high where the periods are
/// short numbers: 3 % over the file of the largest scale case (453 MB), 25 % over that of
/// a grid of one-segment edges.
pub fn estimated_bytes(instance: &Instance, horizon: usize, steps_per_visit: f64) -> u64 {
    let digits = |n: u64| u64::from(n.checked_ilog10().unwrap_or(0)) + 1;
    let n = instance.node_count() as u64;
    let mut bytes = 0;
    for v in 0..instance.node_count() {
        let i = v as u64;
        // `{`, index, label, kind, x, y and `},` lines: 99 bytes of keys and indentation.
        bytes += 99 + digits(i) + 2 * COORDINATE;
        bytes += match instance.labels.get(v) {
            Some(label) => label.len() as u64 + 21,
            None => 1 + digits(i - instance.task_count as u64),
        };
        for &u in instance.adjacency.neighbours(v as u32) {
            if u as usize > v {
                bytes += 28 + digits(i) + digits(u64::from(u));
            }
        }
    }
    let steps = instance.uav_count() as u64 * horizon as u64;
    bytes += steps * (10 + digits(n.saturating_sub(1)));
    let visits = steps as f64 / steps_per_visit.max(1.0);
    bytes += (40.0 * visits) as u64;
    bytes += 1_500 * instance.task_count as u64 + 2_000 * instance.uav_count() as u64;
    bytes
}

/// The bytes [`estimated_bytes`] counts a coordinate: those of a virtual node, a fraction
/// of an edge, have 16 or 17 digits (`15239.42857142857`), a task node's often fewer.
const COORDINATE: u64 = 17;

/// The most memory the parse of a plan file may take, by [`Tally::bytes`] (4 GiB, the
/// memory limit of a run and of its metrics): a file `omaco` writes is bounded at about
/// 1.7 bytes a byte of its text (717 MiB for the 453 MB file of the largest scale case),
/// and holds 0.8 (340 MiB).
pub const MAX_PLAN_MEMORY: u64 = 4 * 1024 * 1024 * 1024;

impl Shape {
    /// The first pass over a text, and how it ended: an error leaves what was read before
    /// it.
    fn of<'de, R: serde_json::de::Read<'de>>(r: R) -> (Shape, serde_json::Result<()>) {
        let mut shape = Shape::default();
        let mut de = serde_json::Deserializer::new(r);
        let ended = serde::de::DeserializeSeed::deserialize(ShapeOf(&mut shape), &mut de)
            .and_then(|()| de.end());
        (shape, ended)
    }

    /// Another format, a path longer than the horizon, or a parse too large to make.
    fn check(&self, path: &str, memory: u64) -> Result<(), PlanFileError> {
        if let Some(f) = &self.format
            && f != FORMAT
        {
            return Err(PlanFileError::Format {
                path: path.to_string(),
                found: f.clone(),
            });
        }
        if let (Some(horizon), Some((m, len))) = (self.horizon, self.longest)
            && len > horizon
        {
            return Err(PlanFileError::Invalid {
                path: path.to_string(),
                key: format!("uavs[{m}].path"),
                message: format!("{len} positions, more than the horizon of {horizon} steps"),
            });
        }
        self.check_memory(path, memory)
    }

    fn check_memory(&self, path: &str, memory: u64) -> Result<(), PlanFileError> {
        let need = self.tally.bytes();
        if need > memory {
            return Err(PlanFileError::TooMuch {
                path: path.to_string(),
                need,
                limit: memory,
                positions: self.tally.positions,
                values: self.tally.values,
            });
        }
        Ok(())
    }
}

/// A text read from its first byte, a byte-order mark skipped (some Windows editors write
/// one; it is not JSON, though TOML allows it).
fn text_start<R: Read>(r: R) -> std::io::Result<std::io::BufReader<R>> {
    let mut r = std::io::BufReader::with_capacity(1 << 16, r);
    if r.fill_buf()?.starts_with("\u{feff}".as_bytes()) {
        r.consume(3);
    }
    Ok(r)
}

/// Keys of a plan file, read without storing them.
enum Key {
    Format,
    Horizon,
    Uavs,
    /// A key the full parse stores.
    Stored,
    /// A key of a UAV, not of the file.
    Path,
    Other,
}

impl<'de> Deserialize<'de> for Key {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl serde::de::Visitor<'_> for V {
            type Value = Key;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a key")
            }
            fn visit_str<E: serde::de::Error>(self, k: &str) -> Result<Key, E> {
                Ok(match k {
                    "format" => Key::Format,
                    "horizon" => Key::Horizon,
                    "uavs" => Key::Uavs,
                    "path" => Key::Path,
                    "scenario" | "planner" | "step_seconds" | "weight" | "reading" | "nodes"
                    | "edges" | "metrics" | "history" | "operations" => Key::Stored,
                    _ => Key::Other,
                })
            }
        }
        d.deserialize_str(V)
    }
}

/// A visitor that is its own seed, read by `$how`.
macro_rules! self_seed {
    ($t:ident, $v:ty, $how:ident) => {
        impl<'de> serde::de::DeserializeSeed<'de> for $t<'_> {
            type Value = $v;
            fn deserialize<D: serde::Deserializer<'de>>(self, d: D) -> Result<$v, D::Error> {
                d.$how(self)
            }
        }
    };
}

/// Reads a whole text into a [`Shape`]. Anything but an object or an array is an error
/// here (the full parse names its type), as is a `uavs` that is not an array of objects:
/// what was counted until then is what the full parse can hold before it fails there.
struct ShapeOf<'a>(&'a mut Shape);

self_seed!(ShapeOf, (), deserialize_any);

impl<'de> serde::de::Visitor<'de> for ShapeOf<'_> {
    type Value = ();
    fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        f.write_str("a plan file")
    }
    fn visit_map<A: serde::de::MapAccess<'de>>(self, mut map: A) -> Result<(), A::Error> {
        let s = self.0;
        while let Some(key) = map.next_key::<Key>()? {
            let probe = Probe {
                tally: &mut s.tally,
                depth: 1,
            };
            match key {
                Key::Format => s.format = map.next_value_seed(probe)?.rendered(),
                Key::Horizon => {
                    s.horizon = match map.next_value_seed(probe)? {
                        Scalar::U64(h) => Some(h),
                        _ => None,
                    };
                }
                Key::Uavs => map.next_value_seed(Uavs(&mut *s))?,
                Key::Stored => {
                    map.next_value_seed(probe)?;
                }
                Key::Path | Key::Other => {
                    map.next_value::<serde::de::IgnoredAny>()?;
                }
            }
        }
        Ok(())
    }
    fn visit_seq<A: serde::de::SeqAccess<'de>>(self, mut seq: A) -> Result<(), A::Error> {
        self.0.array = true;
        while seq.next_element::<serde::de::IgnoredAny>()?.is_some() {}
        Ok(())
    }
}

/// A value as the first pass keeps it: a string or a count whole, anything else counted
/// and rendered, short, for a message.
enum Scalar {
    Null,
    Str(String),
    U64(u64),
    Other(String),
}

impl Scalar {
    /// The value as a message shows it (`null` as absent).
    fn rendered(self) -> Option<String> {
        match self {
            Scalar::Null => None,
            Scalar::Str(s) | Scalar::Other(s) => Some(s),
            Scalar::U64(n) => Some(n.to_string()),
        }
    }
}

/// serde_json refuses the 128th array or object nested in one another; so does the full
/// parse, but for values it skips, which it skips at any depth.
const MAX_DEPTH: usize = 127;

/// Reads a value as a [`Scalar`], counting it and what it holds into a [`Tally`]; `depth`
/// arrays and objects hold it. Nested deeper than the full parse can store, a value is
/// skipped (and counted as one).
struct Probe<'a> {
    tally: &'a mut Tally,
    depth: usize,
}

impl Probe<'_> {
    fn inner(&mut self) -> Probe<'_> {
        Probe {
            tally: &mut *self.tally,
            depth: self.depth + 1,
        }
    }
}

impl<'de> serde::de::DeserializeSeed<'de> for Probe<'_> {
    type Value = Scalar;
    fn deserialize<D: serde::Deserializer<'de>>(self, d: D) -> Result<Scalar, D::Error> {
        if self.depth >= MAX_DEPTH {
            self.tally.values += 1;
            d.deserialize_ignored_any(serde::de::IgnoredAny)?;
            return Ok(Scalar::Other("...".into()));
        }
        d.deserialize_any(self)
    }
}

impl<'de> serde::de::Visitor<'de> for Probe<'_> {
    type Value = Scalar;
    fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        f.write_str("any value")
    }
    fn visit_bool<E>(self, v: bool) -> Result<Scalar, E> {
        self.tally.values += 1;
        Ok(Scalar::Other(v.to_string()))
    }
    fn visit_i64<E>(self, v: i64) -> Result<Scalar, E> {
        self.tally.values += 1;
        Ok(Scalar::Other(v.to_string()))
    }
    fn visit_u64<E>(self, v: u64) -> Result<Scalar, E> {
        self.tally.values += 1;
        Ok(Scalar::U64(v))
    }
    fn visit_f64<E>(self, v: f64) -> Result<Scalar, E> {
        self.tally.values += 1;
        Ok(Scalar::Other(Value::from(v).to_string()))
    }
    fn visit_str<E>(self, v: &str) -> Result<Scalar, E> {
        self.tally.values += 1;
        self.tally.string_bytes += v.len() as u64;
        Ok(Scalar::Str(v.to_string()))
    }
    fn visit_unit<E>(self) -> Result<Scalar, E> {
        self.tally.values += 1;
        Ok(Scalar::Null)
    }
    fn visit_seq<A: serde::de::SeqAccess<'de>>(mut self, mut seq: A) -> Result<Scalar, A::Error> {
        self.tally.values += 1;
        while seq.next_element_seed(self.inner())?.is_some() {}
        Ok(Scalar::Other("[...]".into()))
    }
    fn visit_map<A: serde::de::MapAccess<'de>>(mut self, mut map: A) -> Result<Scalar, A::Error> {
        self.tally.values += 1;
        while map.next_key_seed(self.inner())?.is_some() {
            map.next_value_seed(self.inner())?;
        }
        Ok(Scalar::Other("{...}".into()))
    }
}

/// The `uavs` array: the length of each path (its entries counted as positions, skipped
/// unstored: the full parse refuses any that is not a number), every other value counted.
struct Uavs<'a>(&'a mut Shape);

self_seed!(Uavs, (), deserialize_seq);

impl<'de> serde::de::Visitor<'de> for Uavs<'_> {
    type Value = ();
    fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        f.write_str("the UAVs")
    }
    fn visit_seq<A: serde::de::SeqAccess<'de>>(self, mut seq: A) -> Result<(), A::Error> {
        let s = self.0;
        s.tally.values += 1;
        let mut m = 0;
        while seq.next_element_seed(Uav { shape: &mut *s, m })?.is_some() {
            m += 1;
        }
        Ok(())
    }
}

/// The `m`-th entry of `uavs`.
struct Uav<'a> {
    shape: &'a mut Shape,
    m: usize,
}

self_seed!(Uav, (), deserialize_map);

impl<'de> serde::de::Visitor<'de> for Uav<'_> {
    type Value = ();
    fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        f.write_str("a UAV")
    }
    fn visit_map<A: serde::de::MapAccess<'de>>(self, mut map: A) -> Result<(), A::Error> {
        let Uav { shape, m } = self;
        shape.tally.values += 1;
        while let Some(key) = map.next_key::<Key>()? {
            shape.tally.values += 1;
            if matches!(key, Key::Path) {
                let len = map.next_value_seed(Positions(&mut shape.tally))?;
                if shape.longest.is_none_or(|(_, l)| len > l) {
                    shape.longest = Some((m, len));
                }
            } else {
                map.next_value_seed(Probe {
                    tally: &mut shape.tally,
                    depth: 3,
                })?;
            }
        }
        Ok(())
    }
}

/// A path: its entries counted as positions and skipped unstored (the full parse refuses
/// any that is not a number).
struct Positions<'a>(&'a mut Tally);

self_seed!(Positions, u64, deserialize_seq);

impl<'de> serde::de::Visitor<'de> for Positions<'_> {
    type Value = u64;
    fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        f.write_str("a path")
    }
    fn visit_seq<A: serde::de::SeqAccess<'de>>(self, mut seq: A) -> Result<u64, A::Error> {
        let mut n = 0;
        while seq.next_element::<serde::de::IgnoredAny>()?.is_some() {
            n += 1;
        }
        self.0.positions += n;
        Ok(n)
    }
}

/// Writes `bytes` to a temporary file in the target's folder and renames it over `path`.
///
/// Only a regular file (or a link to one, which the rename replaces, not follows) or a new
/// name is written: a FIFO, a device (`/dev/null`, `/dev/stdout`) or a socket at `path` is
/// refused with `InvalidInput` and left alone. The temporary file is created with O_EXCL and
/// O_NOFOLLOW, so a file or link planted at its name is never opened, truncated or followed;
/// it is named [`temp_prefix`]`N.tmp`, so that a signal handler can find and remove it.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    write_atomic_with(path, |f| f.write_all(bytes))
}

/// [`write_atomic`] of what `fill` writes into the temporary file (all of it before the
/// file is synced and renamed; on any error the temporary file is removed).
pub fn write_atomic_with(
    path: &Path,
    fill: impl FnOnce(&mut std::fs::File) -> std::io::Result<()>,
) -> std::io::Result<()> {
    static COUNTER: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => std::path::PathBuf::from("."),
    };
    if path.file_name().is_none() {
        return Err(std::io::Error::new(
            std::io::ErrorKind::InvalidInput,
            "not a file name",
        ));
    }
    check_output(path)?;
    // A short name of its own, so that a target name near the length limit still works.
    let mut attempt = 0;
    let (tmp, mut f) = loop {
        let n = COUNTER.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        let tmp = dir.join(format!("{}{n}.tmp", temp_prefix()));
        match create_exclusive(&tmp) {
            Ok(f) => break (tmp, f),
            // Someone else's file (or a planted link) has this name: never touch it.
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists && attempt < 100 => {
                attempt += 1;
            }
            Err(e) => return Err(e),
        }
    };
    let result = (|| {
        fill(&mut f)?;
        f.sync_all()?;
        drop(f);
        std::fs::rename(&tmp, path)
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}

/// The start of the names of this process's temporary files: `.omaco-<pid>-`.
pub fn temp_prefix() -> String {
    format!(".omaco-{}-", std::process::id())
}

/// Refuses an existing `path` that is not a regular file: a FIFO, a device, a socket, and
/// a symbolic link (the rename would replace the link itself — `/dev/stdout` is one — so
/// the file it names would not get the output). A missing `path` is fine: it will be
/// created.
pub fn check_output(path: &Path) -> std::io::Result<()> {
    if let Ok(m) = std::fs::symlink_metadata(path)
        && m.file_type().is_symlink()
    {
        let to = std::fs::read_link(path)
            .map(|t| format!(" to {}", t.display()))
            .unwrap_or_default();
        return Err(std::io::Error::new(
            std::io::ErrorKind::InvalidInput,
            format!(
                "is a symbolic link{to}, which would be replaced rather than followed; \
                 give the path of a regular file"
            ),
        ));
    }
    match std::fs::metadata(path) {
        Ok(m) if m.is_file() => Ok(()),
        Ok(m) if m.is_dir() => Err(std::io::Error::new(
            std::io::ErrorKind::IsADirectory,
            "is a directory",
        )),
        Ok(m) => Err(std::io::Error::new(
            std::io::ErrorKind::InvalidInput,
            format!(
                "is {}, not a regular file; it is left alone",
                omaco_graph::input::kind_of(&m)
            ),
        )),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(()),
        Err(e) => Err(e),
    }
}

#[cfg(unix)]
fn create_exclusive(path: &Path) -> std::io::Result<std::fs::File> {
    use std::os::unix::fs::OpenOptionsExt;
    // create_new is O_CREAT | O_EXCL, which already fails on a link; O_NOFOLLOW says so
    // twice, on purpose.
    std::fs::OpenOptions::new()
        .write(true)
        .create_new(true)
        .custom_flags(libc::O_NOFOLLOW | libc::O_CLOEXEC)
        .open(path)
}

#[cfg(not(unix))]
fn create_exclusive(path: &Path) -> std::io::Result<std::fs::File> {
    std::fs::OpenOptions::new()
        .write(true)
        .create_new(true)
        .open(path)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn failed_write_leaves_nothing() {
        let dir = tempfile::tempdir().unwrap();
        // The target is a non-empty folder: the rename fails after the bytes were written.
        let target = dir.path().join("plan.json");
        std::fs::create_dir(&target).unwrap();
        std::fs::write(target.join("keep"), b"x").unwrap();
        assert!(write_atomic(&target, b"{}").is_err());
        let names: Vec<_> = std::fs::read_dir(dir.path())
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(names, vec![std::ffi::OsString::from("plan.json")]);
    }

    fn tiny_file() -> PlanFile {
        // Two task nodes joined through one virtual node.
        let adjacency = Adjacency::from_edges(3, &[(0, 2), (2, 1)]);
        let instance = Instance {
            name: "tiny".into(),
            task_count: 2,
            labels: vec!["a".into(), "b".into()],
            periods: vec![10.0, 10.0],
            positions: vec![[0.0, 0.0], [80.0, 0.0], [40.0, 0.0]],
            adjacency,
            step_seconds: 5.0,
            horizon: 5,
            starts: vec![0],
            cost: CostSettings::default(),
            state: None,
            spans: None,
            task_spans: None,
        };
        let plan = Plan::new(vec![vec![0, 2, 1, 2, 0]]);
        let info = PlannerInfo {
            name: "hand".into(),
            seed: 0,
            params: Map::new(),
        };
        PlanFile::new(&instance, &plan, info, 0)
    }

    #[test]
    fn the_byte_limit_holds_to_the_byte_and_names_the_file() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("p.json");
        let text = tiny_file().to_json_string();
        // With a byte-order mark, which is read past.
        std::fs::write(&path, format!("\u{feff}{text}")).unwrap();
        let n = text.len() as u64 + 3;
        // Read whole (a small file) and parsed as it is read (a large one), alike.
        for whole in [READ_WHOLE, 0] {
            let back = PlanFile::read_with(&path, n, MAX_PLAN_MEMORY, whole).unwrap();
            assert_eq!(back, tiny_file());
            let e = PlanFile::read_with(&path, n - 1, MAX_PLAN_MEMORY, whole).unwrap_err();
            match &e {
                PlanFileError::Io { source, .. } => {
                    assert_eq!(source.kind(), std::io::ErrorKind::FileTooLarge)
                }
                other => panic!("{other:?}"),
            }
            assert_eq!(
                e.to_string(),
                format!(
                    "{}: larger than the limit of {} bytes",
                    path.display(),
                    n - 1
                )
            );
        }
        // Errors at the same place either way.
        std::fs::write(&path, &text[..text.len() / 2]).unwrap();
        let (a, b) = (
            PlanFile::read_with(&path, n, MAX_PLAN_MEMORY, READ_WHOLE).unwrap_err(),
            PlanFile::read_with(&path, n, MAX_PLAN_MEMORY, 0).unwrap_err(),
        );
        assert!(matches!(a, PlanFileError::Json { .. }), "{a:?}");
        assert_eq!(a.to_string(), b.to_string());
        // The limit of every reader: a file of the largest scale case (453 MB) is read.
        const { assert!(MAX_PLAN_BYTES >= 2 * 453_678_171) };
    }

    #[test]
    fn the_memory_of_a_parse_is_bounded_before_it_is_made() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("p.json");
        let mut file = tiny_file();
        let text = file.to_json_string();
        let (shape, ended) = Shape::of(serde_json::de::SliceRead::new(text.as_bytes()));
        ended.unwrap();
        // 5 positions; the rest are values, keys included.
        assert_eq!(shape.tally.positions, 5);
        let need = shape.tally.bytes();
        std::fs::write(&path, &text).unwrap();
        assert!(PlanFile::read_limited(&path, MAX_PLAN_BYTES, need).is_ok());
        let e = PlanFile::read_limited(&path, MAX_PLAN_BYTES, need - 1).unwrap_err();
        assert!(matches!(e, PlanFileError::TooMuch { .. }), "{e:?}");
        // Small numbers in a free-form claim: 2 bytes of text, 32 bytes each once parsed.
        file.metrics.idleness = Some(Value::from(vec![0; 100_000]));
        let text = file.to_json_string().replace(['\n', ' '], "");
        std::fs::write(&path, &text).unwrap();
        let (shape2, ended) = Shape::of(serde_json::de::SliceRead::new(text.as_bytes()));
        ended.unwrap();
        assert!(shape2.tally.values > 100_000, "{:?}", shape2.tally);
        assert!(shape2.tally.bytes() > 64 * 100_000);
        let limit = 1024 * 1024;
        let e = PlanFile::read_limited(&path, MAX_PLAN_BYTES, limit).unwrap_err();
        let message = e.to_string();
        assert!(
            message.starts_with(&format!("{}: reading this plan file", path.display()))
                && message.contains("(limit 1 MiB)")
                && message.contains("5 positions and 100"),
            "{message}"
        );
        assert!(PlanFile::read_limited(&path, MAX_PLAN_BYTES, 64 * limit).is_ok());
        // Parsed as it is read, the same.
        let e = PlanFile::read_with(&path, MAX_PLAN_BYTES, limit, 0).unwrap_err();
        assert_eq!(e.to_string(), message);
    }

    #[test]
    fn a_failed_first_pass_still_bounds_the_parse() {
        // A `uavs` that is not an array ends the first pass; what came before is counted,
        // and the full parse names the error.
        let mut file = tiny_file();
        file.metrics.idleness = Some(Value::from(vec![0; 10_000]));
        let mut v = serde_json::to_value(&file).unwrap();
        let text = serde_json::to_string(&v).unwrap();
        let idle = text.find("\"idleness\"").unwrap();
        let uavs = text.find("\"uavs\"").unwrap();
        // serde_json writes keys in order: metrics (with idleness) before uavs.
        assert!(idle < uavs);
        v["uavs"] = Value::from(7);
        let text = serde_json::to_string(&v).unwrap();
        let e = PlanFile::from_json_bytes(text.as_bytes(), "x.json", 64 * 1024).unwrap_err();
        assert!(matches!(e, PlanFileError::TooMuch { .. }), "{e:?}");
        let e = PlanFile::from_json_bytes(text.as_bytes(), "x.json", MAX_PLAN_MEMORY).unwrap_err();
        assert!(e.to_string().contains("expected a sequence"), "{e}");
    }

    #[test]
    fn nesting_deeper_than_the_parser_stores_is_skipped_once_counted() {
        let file = tiny_file();
        let text = file.to_json_string();
        let deep = format!("{}{}", "[".repeat(200), "]".repeat(200));
        // In a key the full parse skips: accepted, as before.
        let unknown = format!("{},\"extra\":{deep}}}", &text[..text.len() - 1]);
        assert_eq!(PlanFile::from_json_str(&unknown, "x").unwrap(), file);
        // In a stored claim: the full parse refuses it, and the first pass does not fail
        // before it.
        let mut v = serde_json::to_value(&file).unwrap();
        v["metrics"]["idleness"] = Value::Null;
        let stored = serde_json::to_string(&v)
            .unwrap()
            .replace("\"idleness\":null", &format!("\"idleness\":{deep}"));
        let (_, ended) = Shape::of(serde_json::de::SliceRead::new(stored.as_bytes()));
        ended.unwrap();
        let e = PlanFile::from_json_str(&stored, "x").unwrap_err();
        assert!(e.to_string().contains("recursion limit"), "{e}");
    }

    #[test]
    fn absurd_horizons_are_refused_not_looped_over() {
        let mut f = tiny_file();
        assert!(f.instance("t").is_ok());
        f.horizon = 4_294_967_306;
        let err = f.instance("t").unwrap_err().to_string();
        assert!(err.contains("horizon"), "{err}");
    }

    #[test]
    fn a_branching_virtual_node_is_refused() {
        let mut f = tiny_file();
        // Give the virtual node a third neighbour: a task node c.
        f.nodes.insert(
            2,
            NodeEntry {
                index: 2,
                label: "c".into(),
                kind: NodeKind::Task,
                x: 40.0,
                y: 40.0,
                period: Some(10.0),
                first_step: None,
                last_step: None,
            },
        );
        f.nodes[3].index = 3;
        f.edges = vec![[0, 3], [3, 1], [3, 2]];
        let err = f.instance("t").unwrap_err().to_string();
        assert!(err.contains("virtual node with 3 neighbours"), "{err}");
    }

    #[cfg(unix)]
    #[test]
    fn a_planted_link_is_never_followed() {
        let dir = tempfile::tempdir().unwrap();
        let victim = dir.path().join("victim");
        std::fs::write(&victim, b"precious").unwrap();
        // Plant links at the next temporary names this process would use.
        for n in 0..2000 {
            let name = dir.path().join(format!("{}{n}.tmp", temp_prefix()));
            std::os::unix::fs::symlink(&victim, name).unwrap();
        }
        let target = dir.path().join("plan.json");
        // Either it finds a free name past the links or it gives up; the victim is intact.
        match write_atomic(&target, b"new") {
            Ok(()) => assert_eq!(std::fs::read(&target).unwrap(), b"new"),
            Err(e) => assert_eq!(e.kind(), std::io::ErrorKind::AlreadyExists),
        }
        assert_eq!(std::fs::read(&victim).unwrap(), b"precious");
        assert!(std::fs::symlink_metadata(&target).is_err() || target.is_file());
    }

    #[cfg(unix)]
    #[test]
    fn special_files_are_not_replaced() {
        // Only checked, never written: a regression must not replace the real /dev/null.
        let e = check_output(Path::new("/dev/null")).unwrap_err();
        assert_eq!(e.kind(), std::io::ErrorKind::InvalidInput);
        assert!(e.to_string().contains("character device"), "{e}");
        let dir = tempfile::tempdir().unwrap();
        let link = dir.path().join("stdout");
        std::os::unix::fs::symlink("/proc/self/fd/1", &link).unwrap();
        let e = write_atomic(&link, b"x").unwrap_err();
        assert!(e.to_string().contains("symbolic link"), "{e}");
        assert!(
            std::fs::symlink_metadata(&link)
                .unwrap()
                .file_type()
                .is_symlink()
        );
        let real = dir.path().join("real");
        std::fs::write(&real, b"old").unwrap();
        let link = dir.path().join("to-real");
        std::os::unix::fs::symlink(&real, &link).unwrap();
        assert!(write_atomic(&link, b"new").is_err());
        assert_eq!(std::fs::read(&real).unwrap(), b"old");
    }

    #[test]
    fn history_is_optional_and_checked_against_the_plan() {
        let f = tiny_file();
        let inst = f.instance("t").unwrap();
        // The file writes +infinity as null; the history compares like for like.
        let j = f.metrics.j.unwrap_or(f64::INFINITY);
        // Old files have no history; they read and write back without one.
        let text = f.to_json_string();
        assert!(!text.contains("\"best_per_iteration\""));
        let back = PlanFile::from_json_str(&text, "t").unwrap();
        assert_eq!(back.history, None);
        assert_eq!(
            RunHistory::new(&[f64::INFINITY, 1.0], 2).first_iteration_j,
            None
        );
        let good = f
            .clone()
            .with_history(RunHistory::new(&[5.0, 3.0, j, j], 3));
        assert_eq!(good.history.as_ref().unwrap().first_iteration_j, Some(5.0));
        let back = PlanFile::from_json_str(&good.to_json_string(), "t").unwrap();
        assert_eq!(back, good);
        assert!(
            back.mismatches(&inst).is_empty(),
            "{:?}",
            back.mismatches(&inst)
        );
        // A wrong iteration of the best, or a history that ends elsewhere, is reported.
        let wrong = f.clone().with_history(RunHistory::new(&[j + 1.0, j, j], 3));
        let m = wrong.mismatches(&inst);
        assert!(
            m.iter().any(|s| s.starts_with("history.best_iteration")),
            "{m:?}"
        );
        let wrong = f.with_history(RunHistory::new(&[5.0], 1));
        let m = wrong.mismatches(&inst);
        assert!(m.iter().any(|s| s.contains("ends at")), "{m:?}");
    }

    #[test]
    fn long_names_fit() {
        let dir = tempfile::tempdir().unwrap();
        let target = dir.path().join("p".repeat(250));
        write_atomic(&target, b"ok").unwrap();
        assert_eq!(std::fs::read(&target).unwrap(), b"ok");
    }
    #[test]
    fn the_layout_is_serde_jsons_pretty_one_byte_for_byte() {
        // Empty arrays and objects, nested ones, params and the privacy and idleness values
        // (maps of arrays of maps), a history with nulls: every turn of the layout.
        let mut f = tiny_file().with_history(RunHistory::new(&[f64::INFINITY, 2.0], 2));
        f.planner
            .params
            .insert("empty".into(), Value::Object(Map::new()));
        f.planner
            .params
            .insert("list".into(), serde_json::json!([[], [1, [2]], {}]));
        let ours = f.to_json_string();
        assert_eq!(ours, serde_json::to_string_pretty(&f).unwrap());
        assert!(
            ours.contains("\"empty\": {}") && ours.contains("[]"),
            "{ours}"
        );
        // The file written is that text, and nothing is left beside it.
        let dir = tempfile::tempdir().unwrap();
        let target = dir.path().join("plan.json");
        f.write(&target).unwrap();
        assert_eq!(std::fs::read_to_string(&target).unwrap(), ours);
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
    }

    #[test]
    fn a_measured_file_is_the_new_one() {
        let f = tiny_file();
        let instance = f.instance("t").unwrap();
        let plan = f.plan();
        let (eval, report) = (evaluate(&instance, &plan), check(&instance, &plan));
        let g = PlanFile::measured(&instance, &plan, f.planner.clone(), 0, &eval, &report);
        assert_eq!(g, f);
    }
}
