//! Library errors as Python exceptions, with the messages the `omaco` command prints.
//!
//! The wording is not rewritten here: the CLI's own mapping (`crates/cli/src/errors.rs`) is
//! compiled into this crate as [`cli`], so a message names the same file, key and line in
//! both. Each kind of input has its exception class, all subclasses of `omaco.OmacoError`
//! and of `ValueError`.

use std::path::Path;

use omaco_model::planfile::PlanFileError as FileError;
use omaco_model::scenario::file::ScenarioError as InputError;
use pyo3::PyErr;
use pyo3::exceptions::PyValueError;

/// The CLI's error mapping, shared rather than copied (only its message makers are used).
#[allow(dead_code)]
#[path = "../../cli/src/errors.rs"]
mod cli;

pyo3::create_exception!(
    omaco,
    OmacoError,
    PyValueError,
    "Base class of every error omaco raises for bad input (also a ValueError)."
);
pyo3::create_exception!(
    omaco,
    ScenarioError,
    OmacoError,
    "A scenario (TOML file or text, graph values, patrolling_sim map) was refused; the \
     message names the file, the key and, where known, the line."
);
pyo3::create_exception!(
    omaco,
    PlanFileError,
    OmacoError,
    "A plan file (omaco-plan/1) could not be read, used or written."
);
pyo3::create_exception!(
    omaco,
    PlannerError,
    OmacoError,
    "An unknown planner, a bad planner parameter, or a problem no planner can fly."
);

fn one_line(e: &anyhow::Error) -> String {
    cli::one_line(&format!("{e:#}"))
}

/// A scenario file or text that was refused.
pub fn scenario(e: InputError) -> PyErr {
    ScenarioError::new_err(one_line(&cli::scenario(e)))
}

/// A scenario made of Python values (`Scenario.from_graph`): the values have no lines, so
/// the message keeps the key and drops the line of the TOML text they were written to.
pub fn values(e: InputError, origin: &str) -> PyErr {
    let text = e.to_string();
    if let Some(at) = e.location()
        && let Some(rest) = text.strip_prefix(&at.to_string())
    {
        let key = if at.key.is_empty() {
            String::new()
        } else {
            format!("{}: ", at.key)
        };
        return ScenarioError::new_err(format!("{origin}: {key}{rest}"));
    }
    ScenarioError::new_err(one_line(&cli::scenario(e)))
}

/// A patrolling_sim map that could not be read or made a scenario. The keys that the
/// arguments of `Scenario.import_patrolling_sim` set are named by argument, as the CLI
/// names them by flag.
pub fn map(e: InputError) -> PyErr {
    if let Some(at) = e.location() {
        let argument = match at.key.as_str() {
            "fleet.uavs" => Some("uavs"),
            "horizon.steps" => Some("steps"),
            "periods" => Some("period"),
            "world.segment_length" => Some("scale"),
            _ => None,
        };
        let text = e.to_string();
        if let (Some(argument), Some(rest)) = (argument, text.strip_prefix(&at.to_string())) {
            return ScenarioError::new_err(format!("{}: {argument}: {rest}", at.file));
        }
    }
    ScenarioError::new_err(one_line(&cli::map(e)))
}

/// A missing or unreadable file, worded as the CLI words it.
pub fn expect_file(path: &Path, what: &str) -> Result<(), PyErr> {
    cli::expect_file(path, what).map_err(|e| PlanFileError::new_err(one_line(&e)))
}

/// A plan file that could not be read or used.
pub fn plan_file(e: FileError) -> PyErr {
    PlanFileError::new_err(one_line(&cli::plan_file(e)))
}

/// A plan file that could not be written.
pub fn write(path: &Path, e: FileError) -> PyErr {
    match e {
        FileError::Io { source, .. } => {
            PlanFileError::new_err(one_line(&cli::write(path, &source)))
        }
        other => plan_file(other),
    }
}

/// The discretisation of a scenario failed.
pub fn model(e: omaco_model::Error, file: &str) -> PyErr {
    ScenarioError::new_err(one_line(&cli::model(e, file)))
}

/// A planner that could not be made or could not run; `flag` names the argument that
/// chose it (`planner`).
pub fn solver(e: omaco_solver::Error, argument: &'static str) -> PyErr {
    PlannerError::new_err(one_line(&cli::solver(
        e,
        cli::PlannerSource::Flag(argument),
    )))
}
