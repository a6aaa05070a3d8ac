//! PLACEHOLDER: the TOML layer of scenario files is being written.

/// Why a scenario file was refused.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ScenarioError {
    #[error("{0}")]
    Other(String),
}
