use thiserror::Error;

use crate::planfile::PlanFileError;
use crate::scenario::file::ScenarioError;

/// Any error of the model crate.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum Error {
    #[error(transparent)]
    Graph(#[from] omaco_graph::Error),
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    #[error(transparent)]
    PlanFile(#[from] PlanFileError),
}
