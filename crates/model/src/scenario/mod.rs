//! A validated scenario: the site, the fleet, the horizon, the cost and solver settings.
//!
//! The TOML layer (`scenario-format.md`) lives in [`file`]; it checks every value with its
//! location and converts once into [`Scenario`], so that lower layers never see an
//! unchecked value.

pub mod file;
mod fleet;
pub mod import;

use omaco_graph::{Discretised, Topology};

use crate::{CostSettings, Error, Instance};

/// The optional `[solver]` table of a scenario; command-line flags override it.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SolverTable {
    pub name: Option<String>,
    pub seed: Option<u64>,
    pub ants: Option<usize>,
    pub iterations: Option<usize>,
    pub alpha: Option<f64>,
    pub beta: Option<f64>,
    pub rho: Option<f64>,
    pub q: Option<f64>,
    /// The pheromone layout of the colony planners (`model.md`); `None` is the default,
    /// [`Pheromone::Shared`].
    pub pheromone: Option<Pheromone>,
}

/// How a colony keeps its pheromone (`model.md`, "Pheromone layout").
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Pheromone {
    /// One τ on the edges of G for the whole fleet: the literal reading of (19)–(21).
    #[default]
    Shared,
    /// One τ per UAV: UAV m reads and marks only its own layer.
    PerUav,
}

impl Pheromone {
    /// Both readings, the default first.
    pub const ALL: [Pheromone; 2] = [Pheromone::Shared, Pheromone::PerUav];

    /// The name used in scenario files, plan files and on the command line.
    pub fn as_str(self) -> &'static str {
        match self {
            Pheromone::Shared => "shared",
            Pheromone::PerUav => "per-uav",
        }
    }

    /// The reading called `s`, if any.
    pub fn parse(s: &str) -> Option<Self> {
        Pheromone::ALL.into_iter().find(|p| p.as_str() == s)
    }
}

/// A validated scenario (see `shared/spec/scenario-format.md`).
#[derive(Debug, Clone)]
pub struct Scenario {
    pub name: String,
    /// Task nodes and edges of G.
    pub topology: Topology,
    /// Whether `[graph] edges = "complete"` produced the edges (kept for writing back).
    pub complete: bool,
    /// T_i in seconds, in node order.
    pub periods: Vec<f64>,
    /// δ in metres.
    pub segment_length: f64,
    /// v in m/s.
    pub speed: f64,
    /// S_m as node indices, one per UAV.
    pub starts: Vec<usize>,
    /// Whether the file gave one `start` for all UAVs (a base) rather than `starts`.
    pub shared_start: bool,
    /// K.
    pub steps: usize,
    pub cost: CostSettings,
    pub solver: SolverTable,
}

/// A scenario with its discretised graph and the model's view of it: what planners take.
#[derive(Debug, Clone)]
pub struct Problem {
    pub scenario: Scenario,
    pub graph: Discretised,
    pub instance: Instance,
}

impl Scenario {
    pub fn uav_count(&self) -> usize {
        self.starts.len()
    }

    /// c = δ / v, seconds per step.
    pub fn step_seconds(&self) -> f64 {
        self.segment_length / self.speed
    }

    /// Discretises the graph and builds the model's instance.
    pub fn problem(&self) -> Result<Problem, Error> {
        let graph = Discretised::new(&self.topology, self.segment_length)?;
        let instance = Instance::from_discretised(
            &self.name,
            &graph,
            self.topology.nodes().iter().map(|n| n.id.clone()).collect(),
            self.periods.clone(),
            self.step_seconds(),
            self.steps,
            self.starts.iter().map(|&s| s as u32).collect(),
            self.cost,
        );
        Ok(Problem {
            scenario: self.clone(),
            graph,
            instance,
        })
    }
}
