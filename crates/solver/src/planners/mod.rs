//! Planners beyond the colony family, behind the same [`crate::Planner`] trait.
//! PLACEHOLDER: being written.

use omaco_model::SolverTable;

use crate::Planner;

/// Names of the planners of this module.
pub const NAMES: &[&str] = &[];

/// The planner of this module called `name`, if any.
pub fn lookup(_name: &str, _table: &SolverTable) -> Option<Box<dyn Planner>> {
    None
}
