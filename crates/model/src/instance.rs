//! What a checker and an evaluator need to know of a problem. It can be built from a
//! scenario (through its discretised graph) or from a plan file alone.

use omaco_graph::{Adjacency, Discretised};
use serde::{Deserialize, Serialize};

use crate::{Span, State};

/// How J1 treats the open interval after a node's last visit (`model.md`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Reading {
    /// Only completed periods count, as the paper writes (12).
    #[default]
    Paper,
    /// The open interval after the last visit counts too (f_{K,i} is compared with T_i).
    WithTail,
}

impl Reading {
    pub fn as_str(self) -> &'static str {
        match self {
            Reading::Paper => "paper",
            Reading::WithTail => "with-tail",
        }
    }

    pub fn parse(s: &str) -> Option<Self> {
        match s {
            "paper" => Some(Reading::Paper),
            "with-tail" => Some(Reading::WithTail),
            _ => None,
        }
    }
}

/// What a horizon of K steps is (`[horizon] mode`, `docs/operations.md`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum HorizonMode {
    /// The paper's: K steps from a cold start, flown once.
    #[default]
    Once,
    /// A lap flown again and again: every UAV is back at its start at step K + 1 (step 1
    /// of the next lap), and a node's periods are the gaps of its visits read cyclically,
    /// the one from its last visit of a lap to its first of the next included.
    Loop,
}

impl HorizonMode {
    pub fn as_str(self) -> &'static str {
        match self {
            HorizonMode::Once => "once",
            HorizonMode::Loop => "loop",
        }
    }

    pub fn parse(s: &str) -> Option<Self> {
        match s {
            "once" => Some(HorizonMode::Once),
            "loop" => Some(HorizonMode::Loop),
            _ => None,
        }
    }
}

/// The cost of (16): J = w J1 + (1 - w) J2 under a reading of J1, and how the horizon's
/// periods are read (`mode`: once, or cyclically for a loop plan). The mode sits here
/// because it is a reading of the periods first; planners read it to bring UAVs home.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CostSettings {
    pub weight: f64,
    pub reading: Reading,
    pub mode: HorizonMode,
}

impl Default for CostSettings {
    fn default() -> Self {
        CostSettings {
            weight: 0.6,
            reading: Reading::Paper,
            mode: HorizonMode::Once,
        }
    }
}

/// A problem as the model sees it: the generalised graph, periods, starts, time.
#[derive(Debug, Clone)]
pub struct Instance {
    /// Scenario name.
    pub name: String,
    /// |V|: nodes 0..task_count are task nodes, the rest virtual.
    pub task_count: usize,
    /// Scenario ids of the task nodes.
    pub labels: Vec<String>,
    /// T_i in seconds, one per task node.
    pub periods: Vec<f64>,
    /// Positions of all generalised nodes, metres.
    pub positions: Vec<[f64; 2]>,
    /// Adjacency of the generalised graph.
    pub adjacency: Adjacency,
    /// c: seconds per step.
    pub step_seconds: f64,
    /// K.
    pub horizon: usize,
    /// S_m, one per UAV.
    /// S_m, one per UAV: its position at its first step (a task node, or with a
    /// [`State`] the node it is at when the plan takes over).
    pub starts: Vec<u32>,
    pub cost: CostSettings,
    /// The state at step 1; `None` is the paper's cold start.
    pub state: Option<State>,
    /// The steps each UAV flies; `None`: every UAV flies steps 1..=K.
    pub spans: Option<Vec<Span>>,
    /// The steps each task node counts (a node added or removed by a replan,
    /// `docs/operations.md`); `None`: every task node counts over steps 1..=K.
    pub task_spans: Option<Vec<Span>>,
}

impl Instance {
    /// The instance of a discretised scenario graph.
    #[allow(clippy::too_many_arguments)]
    pub fn from_discretised(
        name: &str,
        graph: &Discretised,
        labels: Vec<String>,
        periods: Vec<f64>,
        step_seconds: f64,
        horizon: usize,
        starts: Vec<u32>,
        cost: CostSettings,
    ) -> Self {
        Instance {
            name: name.to_string(),
            task_count: graph.task_count(),
            labels,
            periods,
            positions: graph.positions().to_vec(),
            adjacency: graph.adjacency().clone(),
            step_seconds,
            horizon,
            starts,
            cost,
            state: None,
            spans: None,
            task_spans: None,
        }
    }

    pub fn node_count(&self) -> usize {
        self.positions.len()
    }

    pub fn uav_count(&self) -> usize {
        self.starts.len()
    }

    #[inline]
    pub fn is_task(&self, v: u32) -> bool {
        (v as usize) < self.task_count
    }

    /// Whether the plan is a loop plan (`HorizonMode::Loop`).
    #[inline]
    pub fn is_loop(&self) -> bool {
        self.cost.mode == HorizonMode::Loop
    }
}
