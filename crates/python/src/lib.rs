//! # omaco-python
//!
//! The Python extension `omaco._omaco`, re-exported by the package `omaco`
//! (`python/omaco/__init__.py`; user guide `docs/python.md`). It sits on the library crates
//! as the CLI does and has no logic of its own: scenarios are read by the model's readers
//! ([`scenario`]), planners are made by `omaco_solver::by_name` from the scenario's
//! `[solver]` table with keyword arguments on top, plans are the model's `PlanFile`
//! ([`plan`]), and errors carry the CLI's messages ([`errors`]).
//!
//! Built with maturin (`crates/python/pyproject.toml`), abi3 for CPython >= 3.9. The
//! planner runs with the GIL released.

mod errors;
mod plan;
mod scenario;

/// What the CLI's `errors.rs` (compiled in for its messages) calls once it has checked an
/// output folder: the binary registers the folder with its SIGINT/SIGTERM clean-up. An
/// extension module must leave the interpreter's signal handling alone, so here the call
/// does nothing; the atomic writer still never leaves a partial plan.
mod cleanup {
    pub(crate) fn watch(_folder: &std::path::Path) {}
}

use std::time::Instant;

use omaco_model::{Plan, PlanFile, PlannerInfo, SolverTable};
use omaco_solver::{Observer, Planner};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use plan::PyPlan;
use scenario::PyScenario;

/// The keyword arguments `solve` takes on top of the scenario's `[solver]` table.
const COLONY_PARAMS: &[&str] = &["ants", "iterations", "alpha", "beta", "rho", "q"];
const ROLLOUT_PARAMS: &[&str] = &["rollouts"];

/// Calls a Python progress callback between iterations. An exception in it stops further
/// calls and is raised when the run ends (the planner cannot be interrupted).
struct Callback {
    f: Py<PyAny>,
    error: Option<PyErr>,
}

impl Observer for Callback {
    fn on_iteration(&mut self, iteration: usize, total: usize, best_j: f64) {
        if self.error.is_some() {
            return;
        }
        Python::attach(|py| {
            let result = py
                .check_signals()
                .and_then(|_| self.f.call1(py, (iteration, total, best_j)).map(|_| ()));
            if let Err(e) = result {
                self.error = Some(e);
            }
        });
    }
}

/// The scenario's table with the keyword arguments applied; `rollouts` apart.
fn table_with(
    table: &SolverTable,
    params: Option<&Bound<'_, PyDict>>,
) -> PyResult<(SolverTable, Option<usize>, Vec<String>)> {
    let mut t = table.clone();
    let mut rollouts = None;
    let mut given = Vec::new();
    let Some(params) = params else {
        return Ok((t, rollouts, given));
    };
    for (k, v) in params.iter() {
        let key: String = k.extract()?;
        let count = |v: &Bound<'_, PyAny>| -> PyResult<usize> {
            if v.is_instance_of::<pyo3::types::PyBool>() {
                return Err(PyTypeError::new_err(format!("{key}: expected an int")));
            }
            v.extract::<usize>().map_err(|_| {
                errors::PlannerError::new_err(format!(
                    "bad planner parameter: {key} = {v} (must be an int >= 0)"
                ))
            })
        };
        let real = |v: &Bound<'_, PyAny>| -> PyResult<f64> {
            v.extract::<f64>()
                .map_err(|_| PyTypeError::new_err(format!("{key}: expected a number")))
        };
        match key.as_str() {
            "ants" => t.ants = Some(count(&v)?),
            "iterations" => t.iterations = Some(count(&v)?),
            "rollouts" => rollouts = Some(count(&v)?),
            "alpha" => t.alpha = Some(real(&v)?),
            "beta" => t.beta = Some(real(&v)?),
            "rho" => t.rho = Some(real(&v)?),
            "q" => t.q = Some(real(&v)?),
            _ => {
                return Err(PyTypeError::new_err(format!(
                    "solve() got an unexpected keyword argument '{key}'; planner parameters: {}",
                    [COLONY_PARAMS, ROLLOUT_PARAMS].concat().join(", ")
                )));
            }
        }
        given.push(key);
    }
    Ok((t, rollouts, given))
}

/// The planner `name` as `omaco solve --planner NAME` makes it, with `params` on top of
/// the scenario's table. A parameter the planner does not take is an error (the CLI notes
/// and ignores it; a keyword argument that does nothing is a trap in a script).
fn make_planner(
    name: &str,
    table: &SolverTable,
    params: Option<&Bound<'_, PyDict>>,
) -> PyResult<Box<dyn Planner>> {
    let (table, rollouts, given) = table_with(table, params)?;
    let planner = omaco_solver::by_name(name, &table).map_err(|e| errors::solver(e, "planner"))?;
    let recorded = planner.params();
    // omaco-ls takes its effort from ants × iterations (as the CLI's table) or rollouts.
    let takes: &[&str] = if recorded.contains_key("ants") {
        COLONY_PARAMS
    } else if recorded.contains_key("effort") {
        &["ants", "iterations", "rollouts"]
    } else {
        ROLLOUT_PARAMS
    };
    if let Some(k) = given.iter().find(|k| !takes.contains(&k.as_str())) {
        return Err(errors::PlannerError::new_err(format!(
            "bad planner parameter: {name} does not take {k}; it takes {}",
            takes.join(", ")
        )));
    }
    if let Some(r) = rollouts {
        return omaco_solver::planners::with_rollouts(name, r).ok_or_else(|| {
            errors::PlannerError::new_err(format!(
                "bad planner parameter: {name} does not take rollouts"
            ))
        });
    }
    Ok(planner)
}

/// Plans a scenario and returns the plan.
///
/// ``planner`` and ``seed`` default to the scenario's ``[solver]`` table, else "omaco-ls"
/// and 1, as ``omaco solve`` does. Keyword arguments set planner parameters over the
/// table: ``ants``, ``iterations``, ``alpha``, ``beta``, ``rho``, ``q`` for the colony
/// planners, ``rollouts`` for the others. The GIL is released while the planner runs;
/// ``progress(iteration, total, best_j)`` is called between iterations; ``threads`` sizes
/// the worker pool (default: all cores). The same seed gives the same plan on any number
/// of threads.
#[pyfunction]
#[pyo3(signature = (scenario, planner=None, seed=None, *, progress=None, threads=None, **params))]
fn solve(
    py: Python<'_>,
    scenario: &PyScenario,
    planner: Option<&str>,
    seed: Option<u64>,
    progress: Option<Py<PyAny>>,
    threads: Option<usize>,
    params: Option<&Bound<'_, PyDict>>,
) -> PyResult<PyPlan> {
    let table = &scenario.scenario().solver;
    let name = planner
        .map(str::to_string)
        .or_else(|| table.name.clone())
        .unwrap_or_else(|| omaco_solver::DEFAULT_PLANNER.to_string());
    let seed = seed.or(table.seed).unwrap_or(1);
    let planner = make_planner(&name, table, params)?;
    let pool = match threads {
        Some(0) => return Err(PyValueError::new_err("threads: must be >= 1")),
        Some(t) => Some(
            rayon::ThreadPoolBuilder::new()
                .num_threads(t)
                .build()
                .map_err(|e| PyValueError::new_err(format!("threads {t}: {e}")))?,
        ),
        None => None,
    };
    let problem = scenario.problem.clone();
    let mut callback = progress.map(|f| Callback { f, error: None });
    let (outcome, seconds) = py.detach(|| {
        let started = Instant::now();
        // The observer is made inside the pool's closure: a `dyn Observer` is not `Send`.
        let run = |callback: &mut Option<Callback>| {
            let mut silent = omaco_solver::Silent;
            let observer: &mut dyn Observer = match callback.as_mut() {
                Some(c) => c,
                None => &mut silent,
            };
            planner.plan(&problem, seed, observer)
        };
        let outcome = match &pool {
            Some(pool) => pool.install(|| run(&mut callback)),
            None => run(&mut callback),
        };
        (outcome, started.elapsed().as_secs_f64())
    });
    if let Some(e) = callback.and_then(|c| c.error) {
        return Err(e);
    }
    let outcome = outcome.map_err(|e| errors::solver(e, "planner"))?;
    let instance = &problem.instance;
    let file = py.detach(|| {
        PlanFile::new(
            instance,
            &outcome.plan,
            PlannerInfo {
                name: planner.name().to_string(),
                seed,
                params: planner.params(),
            },
            outcome.history.forced_in_plan,
        )
        // As `omaco solve` writes it: the convergence history travels with the plan.
        .with_history(omaco_model::RunHistory::new(
            &outcome.history.best_per_iteration,
            outcome.history.best_iteration,
        ))
    });
    Ok(PyPlan {
        file,
        instance: instance.clone(),
        history: Some(outcome.history),
        seconds: Some(seconds),
    })
}

/// Scores paths made by any code with the model: costs, checker report and the plan file
/// they make, as a ``Plan``.
///
/// ``paths``: one sequence of K generalised node indices per UAV (a list of lists or an
/// (M, K) integer array), ``paths[m][k - 1]`` the node of UAV m + 1 at step k. Paths that
/// break constraints are scored and reported, not refused: ``Plan.check()`` lists what they
/// break. Only a value that is no node index at all (negative, or not an int) raises.
#[pyfunction]
#[pyo3(signature = (scenario, paths, *, planner="python", seed=0))]
fn evaluate(
    py: Python<'_>,
    scenario: &PyScenario,
    paths: &Bound<'_, PyAny>,
    planner: &str,
    seed: u64,
) -> PyResult<PyPlan> {
    let rows: Vec<Vec<Bound<'_, PyAny>>> = paths.extract().map_err(|_| {
        PyTypeError::new_err("paths: expected one sequence of node indices per UAV")
    })?;
    let mut plan = Vec::with_capacity(rows.len());
    for (m, row) in rows.iter().enumerate() {
        let mut path = Vec::with_capacity(row.len());
        for (k, v) in row.iter().enumerate() {
            let bad = || {
                PyValueError::new_err(format!(
                    "paths[{m}][{k}]: {} is not a node index (an int >= 0)",
                    v.repr().map(|r| r.to_string()).unwrap_or_default()
                ))
            };
            if v.is_instance_of::<pyo3::types::PyBool>() {
                return Err(bad());
            }
            let i: i64 = v.extract().map_err(|_| bad())?;
            path.push(u32::try_from(i).map_err(|_| bad())?);
        }
        plan.push(path);
    }
    let plan = Plan::new(plan);
    let instance = &scenario.problem.instance;
    let file = py.detach(|| {
        PlanFile::new(
            instance,
            &plan,
            PlannerInfo {
                name: planner.to_string(),
                seed,
                params: Default::default(),
            },
            0,
        )
    });
    Ok(PyPlan {
        file,
        instance: instance.clone(),
        history: None,
        seconds: None,
    })
}

/// Names of every planner ``solve`` knows.
#[pyfunction]
fn planner_names() -> Vec<&'static str> {
    omaco_solver::names()
}

#[pymodule]
fn _omaco(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add_class::<PyScenario>()?;
    m.add_class::<PyPlan>()?;
    m.add_function(wrap_pyfunction!(solve, m)?)?;
    m.add_function(wrap_pyfunction!(evaluate, m)?)?;
    m.add_function(wrap_pyfunction!(planner_names, m)?)?;
    m.add("OmacoError", py.get_type::<errors::OmacoError>())?;
    m.add("ScenarioError", py.get_type::<errors::ScenarioError>())?;
    m.add("PlanFileError", py.get_type::<errors::PlanFileError>())?;
    m.add("PlannerError", py.get_type::<errors::PlannerError>())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
