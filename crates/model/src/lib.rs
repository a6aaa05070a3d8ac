//! # omaco-model
//!
//! The model of the paper's section 2 as `shared/spec/model.md` reads it:
//!
//! - [`Scenario`] (read from TOML by [`scenario::file`]) and [`Problem`], the scenario with
//!   its discretised graph;
//! - [`Instance`]: what checking and evaluating need, buildable from a plan file alone;
//! - [`Plan`]: one node sequence of length K per UAV;
//! - [`check`]: constraints (2)-(6) with step and UAV, and edge swaps;
//! - [`Evaluator`] / [`evaluate`]: periods, J1 (both readings), entropies, J2, J in
//!   O(K·M + visits), no per-step waiting-time arrays;
//! - [`dense`]: the literal, term-by-term evaluation with dense faer matrices, the oracle;
//! - [`planfile`]: the `omaco-plan/1` JSON file;
//! - [`State`] / [`Span`]: plans that continue a flown state, UAVs that join or leave;
//! - [`looping`]: loop plans (`HorizonMode::Loop`): which nodes lead home in exactly r steps;
//! - [`bounds`]: lower bounds on the fleet size, the period scale and J (`docs/sizing.md`).
//!
//! No randomness and no global state here.

pub mod bounds;
mod check;
pub mod dense;
mod error;
mod eval;
mod feasibility;
pub mod idleness;
mod instance;
pub mod looping;
mod plan;
pub mod planfile;
pub mod privacy;
mod rebuild;
pub mod scenario;
mod state;

pub use check::{Constraint, LISTED, Report, Swap, Violation, check};
pub use error::Error;
pub use eval::{Costs, Evaluation, Evaluator, NodeStats, costs, evaluate};
pub use feasibility::Feasibility;
pub use instance::{CostSettings, HorizonMode, Instance, Reading};
pub use plan::Plan;
pub use planfile::{PlanFile, PlannerInfo, RunHistory};
pub use scenario::{Pheromone, Problem, Scenario, SolverTable};
pub use state::{Flown, Span, State, state_at};
