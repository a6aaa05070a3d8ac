//! `omaco.Plan`: a plan with its instance, as a plan file (`omaco-plan/1`) holds it.
//!
//! A plan from `solve`, from `evaluate` or from `Plan.load` is a `PlanFile` and the
//! `Instance` it was made on; metrics are those of the file (computed by the model when the
//! plan was made), `check()` and `evaluate()` recompute from the paths.

use std::path::PathBuf;

use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray2};
use omaco_model::planfile::Metrics;
use omaco_model::{Instance, Plan, PlanFile, Violation, check, evaluate};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use serde_json::Value;

use crate::errors;
use crate::scenario::{pairs, positions};

/// A plan: one path of K generalised nodes per UAV, with its costs and checker report.
#[pyclass(module = "omaco", frozen, name = "Plan")]
#[derive(Debug, Clone)]
pub struct PyPlan {
    pub file: PlanFile,
    pub instance: Instance,
    /// How the planner's run went, for plans from `solve`.
    pub history: Option<omaco_solver::History>,
    /// Seconds the planner ran, for plans from `solve`.
    pub seconds: Option<f64>,
}

/// A JSON value as a Python object (through the json module: plain dicts and lists).
fn json<'py>(py: Python<'py>, v: &Value) -> PyResult<Bound<'py, PyAny>> {
    py.import("json")?.call_method1("loads", (v.to_string(),))
}

/// +infinity for the `null` a plan file writes for an infinite cost.
fn cost(x: Option<f64>) -> f64 {
    x.unwrap_or(f64::INFINITY)
}

pub fn violations<'py>(py: Python<'py>, list: &[Violation]) -> PyResult<Bound<'py, PyList>> {
    let out = PyList::empty(py);
    for v in list {
        let d = PyDict::new(py);
        d.set_item("constraint", v.constraint.number())?;
        d.set_item("step", v.step)?;
        d.set_item("uav", v.uav)?;
        d.set_item("detail", &v.detail)?;
        out.append(d)?;
    }
    Ok(out)
}

/// The metrics as a dict: scalars, `entropies`, `violations` and the `per_node` table as a
/// dict of arrays (one entry per task node).
fn metrics<'py>(py: Python<'py>, m: &Metrics, instance: &Instance) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("j1", m.j1)?;
    d.set_item("j2", cost(m.j2))?;
    d.set_item("j", cost(m.j))?;
    d.set_item("min_entropy", m.min_entropy)?;
    let entropies: Vec<f64> = m.per_node.iter().map(|s| s.entropy).collect();
    d.set_item("entropies", entropies.into_pyarray(py))?;
    d.set_item("feasible", m.violations.is_empty())?;
    d.set_item("violations", violations(py, &m.violations)?)?;
    d.set_item("violations_total", m.violation_count())?;
    d.set_item("swaps", m.swaps)?;
    d.set_item("forced_moves", m.forced_moves)?;
    let t = PyDict::new(py);
    let col = |f: &dyn Fn(&omaco_model::NodeStats) -> f64| -> Vec<f64> {
        m.per_node.iter().map(f).collect()
    };
    let index: Vec<i64> = m.per_node.iter().map(|s| s.index as i64).collect();
    let labels: Vec<String> = m
        .per_node
        .iter()
        .map(|s| instance.labels.get(s.index).cloned().unwrap_or_default())
        .collect();
    let visits: Vec<i64> = m.per_node.iter().map(|s| s.visits as i64).collect();
    let period: Vec<f64> = m
        .per_node
        .iter()
        .map(|s| instance.periods.get(s.index).copied().unwrap_or(f64::NAN))
        .collect();
    t.set_item("index", index.into_pyarray(py))?;
    t.set_item("label", labels)?;
    t.set_item("period", period.into_pyarray(py))?;
    t.set_item("visits", visits.into_pyarray(py))?;
    t.set_item("max_period", col(&|s| s.max_period).into_pyarray(py))?;
    t.set_item("mean_period", col(&|s| s.mean_period).into_pyarray(py))?;
    t.set_item("entropy", col(&|s| s.entropy).into_pyarray(py))?;
    t.set_item("overdue", col(&|s| s.overdue).into_pyarray(py))?;
    t.set_item("tail", col(&|s| s.tail).into_pyarray(py))?;
    d.set_item("per_node", t)?;
    if let Some(v) = &m.idleness {
        d.set_item("idleness", json(py, v)?)?;
    }
    if let Some(v) = &m.privacy {
        d.set_item("privacy", json(py, v)?)?;
    }
    Ok(d)
}

impl PyPlan {
    fn plan(&self) -> Plan {
        self.file.plan()
    }
}

#[pymethods]
impl PyPlan {
    /// The paths: an int64 array of shape (M, K), ``paths[m, k - 1]`` the generalised node
    /// of UAV m + 1 at step k. A path shorter than the longest (a plan that breaks
    /// constraint (4)) is padded with -1.
    #[getter]
    fn paths<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<i64>> {
        let rows = &self.file.uavs;
        let k = rows.iter().map(|u| u.path.len()).max().unwrap_or(0);
        let mut flat = vec![-1i64; rows.len() * k];
        for (m, u) in rows.iter().enumerate() {
            for (j, &v) in u.path.iter().enumerate() {
                flat[m * k + j] = v as i64;
            }
        }
        Array2::from_shape_vec((rows.len(), k), flat)
            .expect("M × K values")
            .into_pyarray(py)
    }

    /// The costs and checker report made with the plan: ``j1``, ``j2``, ``j`` (+inf where
    /// the minimum entropy is 0), ``min_entropy``, ``entropies`` (H_i per task node),
    /// ``feasible``, ``violations``, ``swaps``, ``forced_moves``, ``per_node`` (a dict of
    /// arrays: index, label, period, visits, max_period, mean_period, entropy, overdue,
    /// tail), and ``idleness`` and ``privacy`` where the plan file has them.
    #[getter]
    fn metrics<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        metrics(py, &self.file.metrics, &self.instance)
    }

    /// The model's costs recomputed from the paths (the same keys as ``metrics``, without
    /// ``idleness`` and ``privacy``).
    fn evaluate<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let plan = self.plan();
        let eval = evaluate(&self.instance, &plan);
        let report = check(&self.instance, &plan);
        let m = Metrics::new(&eval, &report, self.file.metrics.forced_moves);
        metrics(py, &m, &self.instance)
    }

    /// The checker run on the paths: every broken constraint of (2)-(6) as a dict
    /// ``{"constraint": "2", "step": 17 or None, "uav": 1 or None, "detail": "..."}``
    /// (steps and UAVs 1-based); an empty list when the plan is feasible.
    fn check<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        violations(py, &check(&self.instance, &self.plan()).violations)
    }

    /// Whether the checker finds no broken constraint.
    #[getter]
    fn feasible(&self) -> bool {
        check(&self.instance, &self.plan()).is_feasible()
    }

    /// Where the costs the plan carries differ from those recomputed (empty when every
    /// claim holds), as ``omaco verify`` reports them.
    fn mismatches(&self) -> Vec<String> {
        self.file.mismatches(&self.instance)
    }

    /// Writes the plan file (``omaco-plan/1``, JSON) atomically.
    fn save(&self, path: PathBuf) -> PyResult<()> {
        self.file.write(&path).map_err(|e| errors::write(&path, e))
    }

    /// Reads a plan file (``omaco-plan/1``) and rebuilds its instance from the file alone.
    #[staticmethod]
    fn load(path: PathBuf) -> PyResult<Self> {
        errors::expect_file(&path, "plan file")?;
        let file = PlanFile::read(&path).map_err(errors::plan_file)?;
        let instance = file
            .instance(&path.display().to_string())
            .map_err(errors::plan_file)?;
        Ok(PyPlan {
            file,
            instance,
            history: None,
            seconds: None,
        })
    }

    /// The plan file's JSON text.
    fn to_json(&self) -> String {
        self.file.to_json_string()
    }

    /// The scenario's name.
    #[getter]
    fn scenario(&self) -> &str {
        &self.file.scenario
    }

    /// The planner's name.
    #[getter]
    fn planner(&self) -> &str {
        &self.file.planner.name
    }

    #[getter]
    fn seed(&self) -> u64 {
        self.file.planner.seed
    }

    /// The planner's parameters, as the plan file records them.
    #[getter]
    fn params<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        json(py, &Value::Object(self.file.planner.params.clone()))
    }

    /// M.
    #[getter]
    fn uavs(&self) -> usize {
        self.file.uavs.len()
    }

    /// K.
    #[getter]
    fn horizon(&self) -> usize {
        self.file.horizon
    }

    #[getter]
    fn step_seconds(&self) -> f64 {
        self.file.step_seconds
    }

    /// N: generalised nodes 0..N are the task nodes.
    #[getter]
    fn task_count(&self) -> usize {
        self.instance.task_count
    }

    /// Ids of the task nodes.
    #[getter]
    fn labels(&self) -> Vec<String> {
        self.instance.labels.clone()
    }

    /// Positions of all generalised nodes, metres: shape (|V'|, 2).
    #[getter]
    fn positions<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        positions(py, &self.instance.positions)
    }

    /// Edges of the discretised graph by generalised node index: shape (E', 2).
    #[getter]
    fn graph_edges<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<i64>> {
        pairs(py, &self.instance.adjacency.pairs())
    }

    /// How the planner's run went (None for a loaded or evaluated plan):
    /// ``best_per_iteration`` (array), ``best_iteration``, ``constructions``,
    /// ``forced_total``, ``forced_in_plan``, ``uncovered_in_plan``, ``taboo_released``,
    /// ``lock_released``, ``seconds``.
    #[getter]
    fn history<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyDict>>> {
        let Some(h) = &self.history else {
            return Ok(None);
        };
        let d = PyDict::new(py);
        d.set_item(
            "best_per_iteration",
            h.best_per_iteration.clone().into_pyarray(py),
        )?;
        d.set_item("best_iteration", h.best_iteration)?;
        d.set_item("constructions", h.constructions)?;
        d.set_item("forced_total", h.forced_total)?;
        d.set_item("forced_in_plan", h.forced_in_plan)?;
        d.set_item("uncovered_in_plan", h.uncovered_in_plan)?;
        d.set_item("taboo_released", h.taboo_released)?;
        d.set_item("lock_released", h.lock_released)?;
        d.set_item("seconds", self.seconds)?;
        Ok(Some(d))
    }

    fn __repr__(&self) -> String {
        let m = &self.file.metrics;
        format!(
            "Plan({:?} by {} seed {}: {} UAVs, K = {}, J = {}, {} violations)",
            self.file.scenario,
            self.file.planner.name,
            self.file.planner.seed,
            self.file.uavs.len(),
            self.file.horizon,
            m.j.map(|j| format!("{j:.4}"))
                .unwrap_or_else(|| "inf".into()),
            m.violation_count()
        )
    }
}
