//! `omaco.Scenario`: a validated scenario and its discretised graph.
//!
//! Every way in ends in the model's own readers, so a scenario made here is checked
//! exactly as `omaco solve` checks a file: TOML through `Scenario::from_toml_str`, Python
//! values written as the TOML of `scenario-format.md` and read the same way, maps through
//! the patrolling_sim importer.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1, PyArray2};
use omaco_model::scenario::import::{self, PeriodRule};
use omaco_model::{Problem, Scenario};
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString};
use toml::{Table, Value};

use crate::errors;

/// The file name that messages give a scenario read from TOML text.
const TEXT_SOURCE: &str = "<string>";
/// The file name that messages give a scenario made of Python values.
const VALUES_SOURCE: &str = "from_graph";

/// A validated scenario: the site (task nodes with periods, edges), the fleet, the horizon
/// and the cost settings, with its discretised graph.
#[pyclass(module = "omaco", frozen, name = "Scenario")]
#[derive(Debug, Clone)]
pub struct PyScenario {
    pub problem: Arc<Problem>,
    /// The file as given, `<string>`, `from_graph` or `built-in NAME`: how messages name it.
    pub source: String,
}

impl PyScenario {
    /// Discretises `scenario`; `source` names it in messages.
    pub fn new(scenario: Scenario, source: String) -> PyResult<Self> {
        let problem = scenario.problem().map_err(|e| errors::model(e, &source))?;
        Ok(PyScenario {
            problem: Arc::new(problem),
            source,
        })
    }

    pub fn scenario(&self) -> &Scenario {
        &self.problem.scenario
    }
}

/// A path-like argument (str or os.PathLike) as a path, or `None` for anything else.
fn as_path(value: &Bound<'_, PyAny>) -> Option<PathBuf> {
    if value.is_instance_of::<PyString>() {
        return None;
    }
    value.extract::<PathBuf>().ok()
}

/// A node id given as a string or an integer.
fn node_id(value: &Bound<'_, PyAny>, what: &str) -> PyResult<String> {
    if let Ok(s) = value.extract::<String>() {
        return Ok(s);
    }
    if let Ok(i) = value.extract::<i64>() {
        return Ok(i.to_string());
    }
    Err(PyTypeError::new_err(format!(
        "{what}: a node id must be a str or an int, not {}",
        value.get_type().name()?
    )))
}

fn float(value: &Bound<'_, PyAny>, what: &str) -> PyResult<f64> {
    value
        .extract::<f64>()
        .map_err(|_| PyTypeError::new_err(format!("{what}: expected a number")))
}

fn float_value(x: f64) -> Value {
    Value::Float(x)
}

#[pymethods]
impl PyScenario {
    /// Reads a scenario from a TOML file (a path) or from TOML text.
    ///
    /// A str that names an existing file is read as a file; a str with a newline or an
    /// ``=`` is TOML text (named ``<string>`` in messages); any other str is a path.
    /// Raises ScenarioError with the file, key and line of the first refused value.
    #[staticmethod]
    fn from_toml(path_or_text: &Bound<'_, PyAny>) -> PyResult<Self> {
        let (path, text) = match as_path(path_or_text) {
            Some(p) => (Some(p), None),
            None => {
                let s: String = path_or_text.extract().map_err(|_| {
                    PyTypeError::new_err("from_toml: expected a path or a str of TOML text")
                })?;
                if Path::new(&s).is_file() || !(s.contains('\n') || s.contains('=')) {
                    (Some(PathBuf::from(s)), None)
                } else {
                    (None, Some(s))
                }
            }
        };
        match (path, text) {
            (Some(path), _) => {
                let scenario = Scenario::from_path(&path).map_err(errors::scenario)?;
                PyScenario::new(scenario, path.display().to_string())
            }
            (None, Some(text)) => {
                let scenario =
                    Scenario::from_toml_str(&text, TEXT_SOURCE).map_err(errors::scenario)?;
                PyScenario::new(scenario, TEXT_SOURCE.to_string())
            }
            (None, None) => unreachable!("one of path and text is set"),
        }
    }

    /// A scenario made of Python values.
    ///
    /// ``nodes``: a dict ``{id: (x, y)}`` or a sequence of ``(x, y)`` (ids ``"0"``,
    /// ``"1"``, ...), metres. ``edges``: ``"complete"`` or a sequence of ``(a, b)`` or
    /// ``(a, b, length)`` by node id. ``periods``: T_i in seconds, one number for all
    /// nodes, a sequence in node order or a dict by id. The fleet is ``uavs`` UAVs that
    /// all start at ``start`` (a base), or one UAV per entry of ``starts``.
    ///
    /// The values are checked as a scenario file is; a message names the key of the file
    /// format (``nodes[3].period``, ``fleet.start``, ``graph.edges[2].b``).
    #[staticmethod]
    #[pyo3(signature = (nodes, edges, periods, *, steps, uavs=None, start=None, starts=None,
        segment_length=40.0, speed=8.0, weight=0.6, reading="paper", name="graph"))]
    #[allow(clippy::too_many_arguments)]
    fn from_graph(
        nodes: &Bound<'_, PyAny>,
        edges: &Bound<'_, PyAny>,
        periods: &Bound<'_, PyAny>,
        steps: i64,
        uavs: Option<i64>,
        start: Option<&Bound<'_, PyAny>>,
        starts: Option<&Bound<'_, PyAny>>,
        segment_length: f64,
        speed: f64,
        weight: f64,
        reading: &str,
        name: &str,
    ) -> PyResult<Self> {
        // (id, x, y) in the caller's order.
        let mut points: Vec<(String, f64, f64)> = Vec::new();
        if let Ok(d) = nodes.cast::<PyDict>() {
            for (k, v) in d.iter() {
                let id = node_id(&k, "nodes")?;
                let (x, y): (Bound<'_, PyAny>, Bound<'_, PyAny>) = v.extract().map_err(|_| {
                    PyTypeError::new_err(format!("nodes[{id:?}]: expected a pair (x, y)"))
                })?;
                points.push((id.clone(), float(&x, "nodes")?, float(&y, "nodes")?));
            }
        } else {
            for (i, v) in nodes.try_iter()?.enumerate() {
                let v = v?;
                let (x, y): (Bound<'_, PyAny>, Bound<'_, PyAny>) = v.extract().map_err(|_| {
                    PyTypeError::new_err(format!("nodes[{i}]: expected a pair (x, y)"))
                })?;
                let what = format!("nodes[{i}]");
                points.push((i.to_string(), float(&x, &what)?, float(&y, &what)?));
            }
        }
        let period_of: Vec<f64> = if let Ok(p) = periods.extract::<f64>() {
            vec![p; points.len()]
        } else if let Ok(d) = periods.cast::<PyDict>() {
            let mut out = Vec::with_capacity(points.len());
            for (id, _, _) in &points {
                let v = d
                    .iter()
                    .find(|(k, _)| node_id(k, "periods").ok().as_deref() == Some(id))
                    .map(|(_, v)| v)
                    .ok_or_else(|| {
                        errors::ScenarioError::new_err(format!(
                            "{VALUES_SOURCE}: periods: no period for node {id:?}"
                        ))
                    })?;
                out.push(float(&v, "periods")?);
            }
            out
        } else {
            let list: Vec<f64> = periods.extract().map_err(|_| {
                PyTypeError::new_err("periods: expected a number, a sequence or a dict")
            })?;
            if list.len() != points.len() {
                return Err(errors::ScenarioError::new_err(format!(
                    "{VALUES_SOURCE}: periods: {} periods for {} nodes",
                    list.len(),
                    points.len()
                )));
            }
            list
        };

        let mut doc = Table::new();
        doc.insert("name".into(), Value::String(name.to_string()));
        let mut world = Table::new();
        world.insert("segment_length".into(), float_value(segment_length));
        world.insert("speed".into(), float_value(speed));
        doc.insert("world".into(), Value::Table(world));
        let mut fleet = Table::new();
        if let Some(u) = uavs {
            fleet.insert("uavs".into(), Value::Integer(u));
        }
        if let Some(s) = start {
            fleet.insert("start".into(), Value::String(node_id(s, "start")?));
        }
        if let Some(list) = starts {
            let mut ids = Vec::new();
            for s in list.try_iter()? {
                ids.push(Value::String(node_id(&s?, "starts")?));
            }
            if uavs.is_none() {
                fleet.insert("uavs".into(), Value::Integer(ids.len() as i64));
            }
            fleet.insert("starts".into(), Value::Array(ids));
        }
        doc.insert("fleet".into(), Value::Table(fleet));
        let mut horizon = Table::new();
        horizon.insert("steps".into(), Value::Integer(steps));
        doc.insert("horizon".into(), Value::Table(horizon));
        let mut cost = Table::new();
        cost.insert("weight".into(), float_value(weight));
        cost.insert("reading".into(), Value::String(reading.to_string()));
        doc.insert("cost".into(), Value::Table(cost));
        let mut graph = Table::new();
        if let Ok(s) = edges.extract::<String>() {
            graph.insert("edges".into(), Value::String(s));
        } else {
            let mut list = Vec::new();
            for (i, e) in edges.try_iter()?.enumerate() {
                let e = e?;
                let items: Vec<Bound<'_, PyAny>> = e.extract().map_err(|_| {
                    PyTypeError::new_err(format!("edges[{i}]: expected (a, b) or (a, b, length)"))
                })?;
                if !(items.len() == 2 || items.len() == 3) {
                    return Err(PyTypeError::new_err(format!(
                        "edges[{i}]: expected (a, b) or (a, b, length), got {} values",
                        items.len()
                    )));
                }
                let what = format!("edges[{i}]");
                let mut t = Table::new();
                t.insert("a".into(), Value::String(node_id(&items[0], &what)?));
                t.insert("b".into(), Value::String(node_id(&items[1], &what)?));
                if let Some(l) = items.get(2) {
                    t.insert("length".into(), float_value(float(l, &what)?));
                }
                list.push(Value::Table(t));
            }
            graph.insert("edges".into(), Value::Array(list));
        }
        doc.insert("graph".into(), Value::Table(graph));
        let node_tables = points
            .iter()
            .zip(&period_of)
            .map(|((id, x, y), p)| {
                let mut t = Table::new();
                t.insert("id".into(), Value::String(id.clone()));
                t.insert("x".into(), float_value(*x));
                t.insert("y".into(), float_value(*y));
                t.insert("period".into(), float_value(*p));
                Value::Table(t)
            })
            .collect();
        doc.insert("nodes".into(), Value::Array(node_tables));

        let text = toml::to_string(&doc).map_err(|e| {
            errors::ScenarioError::new_err(format!("{VALUES_SOURCE}: cannot be written: {e}"))
        })?;
        let scenario = Scenario::from_toml_str(&text, VALUES_SOURCE)
            .map_err(|e| errors::values(e, VALUES_SOURCE))?;
        PyScenario::new(scenario, VALUES_SOURCE.to_string())
    }

    /// A scenario from a patrolling_sim ``.graph`` map, as ``omaco import-graph`` makes it:
    /// lengths times ``scale``, ``uavs`` UAVs (starts chosen by degree), a horizon of
    /// ``steps``, and every period ``period`` seconds, or a closed-walk estimate when
    /// ``period`` is None.
    #[staticmethod]
    #[pyo3(signature = (path, *, uavs=3, steps=500, scale=1.0, period=None))]
    fn import_patrolling_sim(
        path: PathBuf,
        uavs: usize,
        steps: usize,
        scale: f64,
        period: Option<f64>,
    ) -> PyResult<Self> {
        let rule = match period {
            Some(p) => PeriodRule::Fixed(p),
            None => PeriodRule::Auto,
        };
        let scenario =
            import::from_patrolling_sim(&path, scale, rule, uavs, steps).map_err(errors::map)?;
        PyScenario::new(scenario, path.display().to_string())
    }

    /// One of the scenarios shipped with omaco (see ``Scenario.builtin_names()``).
    #[staticmethod]
    fn builtin(name: &str) -> PyResult<Self> {
        let scenario = Scenario::builtin(name).ok_or_else(|| {
            errors::ScenarioError::new_err(format!(
                "no built-in scenario {name:?}; built-in scenarios: {}",
                Scenario::builtin_names().join(", ")
            ))
        })?;
        PyScenario::new(scenario, format!("built-in {name}"))
    }

    /// Names of the shipped scenarios.
    #[staticmethod]
    fn builtin_names() -> Vec<&'static str> {
        Scenario::builtin_names().to_vec()
    }

    /// The scenario as the TOML of a scenario file (reads back to an equal scenario).
    fn to_toml(&self) -> String {
        self.scenario().to_toml_string()
    }

    #[getter]
    fn name(&self) -> &str {
        &self.scenario().name
    }

    /// Where the scenario came from, as messages name it.
    #[getter]
    fn source(&self) -> &str {
        &self.source
    }

    /// Ids of the task nodes, in index order.
    #[getter]
    fn labels(&self) -> Vec<String> {
        self.problem.instance.labels.clone()
    }

    /// N, the number of task nodes; they are the generalised nodes 0..N.
    #[getter]
    fn task_count(&self) -> usize {
        self.problem.instance.task_count
    }

    /// |V'|, task and virtual nodes.
    #[getter]
    fn node_count(&self) -> usize {
        self.problem.instance.node_count()
    }

    /// Positions of all generalised nodes, metres: an array of shape (|V'|, 2).
    #[getter]
    fn positions<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        positions(py, &self.problem.instance.positions)
    }

    /// Edges of the discretised graph by generalised node index: shape (E', 2).
    #[getter]
    fn graph_edges<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<i64>> {
        pairs(py, &self.problem.instance.adjacency.pairs())
    }

    /// Edges of the task graph: (a, b, length in metres) by task node index.
    #[getter]
    fn edges(&self) -> Vec<(usize, usize, f64)> {
        self.scenario()
            .topology
            .edges()
            .iter()
            .map(|e| (e.a, e.b, e.length))
            .collect()
    }

    /// T_i, seconds, one per task node.
    #[getter]
    fn periods<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.scenario().periods.clone().into_pyarray(py)
    }

    /// M, the number of UAVs.
    #[getter]
    fn uavs(&self) -> usize {
        self.scenario().uav_count()
    }

    /// S_m, the start of each UAV, as task node indices.
    #[getter]
    fn starts<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<i64>> {
        let v: Vec<i64> = self.scenario().starts.iter().map(|&s| s as i64).collect();
        v.into_pyarray(py)
    }

    /// K, the number of steps.
    #[getter]
    fn steps(&self) -> usize {
        self.scenario().steps
    }

    /// c = segment_length / speed, seconds per step.
    #[getter]
    fn step_seconds(&self) -> f64 {
        self.scenario().step_seconds()
    }

    #[getter]
    fn segment_length(&self) -> f64 {
        self.scenario().segment_length
    }

    #[getter]
    fn speed(&self) -> f64 {
        self.scenario().speed
    }

    /// w of J = w J1 + (1 - w) J2.
    #[getter]
    fn weight(&self) -> f64 {
        self.scenario().cost.weight
    }

    /// The reading of J1: "paper" or "with-tail".
    #[getter]
    fn reading(&self) -> &'static str {
        self.scenario().cost.reading.as_str()
    }

    /// The scenario's ``[solver]`` table (only the keys it sets).
    #[getter]
    fn solver<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let t = &self.scenario().solver;
        let d = PyDict::new(py);
        if let Some(v) = &t.name {
            d.set_item("name", v)?;
        }
        if let Some(v) = t.seed {
            d.set_item("seed", v)?;
        }
        if let Some(v) = t.ants {
            d.set_item("ants", v)?;
        }
        if let Some(v) = t.iterations {
            d.set_item("iterations", v)?;
        }
        for (k, v) in [
            ("alpha", t.alpha),
            ("beta", t.beta),
            ("rho", t.rho),
            ("q", t.q),
        ] {
            if let Some(v) = v {
                d.set_item(k, v)?;
            }
        }
        Ok(d)
    }

    fn __repr__(&self) -> String {
        let s = self.scenario();
        format!(
            "Scenario({:?}: {} task nodes, {} UAVs, K = {} steps of {} s)",
            s.name,
            s.topology.node_count(),
            s.uav_count(),
            s.steps,
            s.step_seconds()
        )
    }
}

/// Positions as an array of shape (n, 2).
pub fn positions<'py>(py: Python<'py>, points: &[[f64; 2]]) -> Bound<'py, PyArray2<f64>> {
    let flat: Vec<f64> = points.iter().flatten().copied().collect();
    Array2::from_shape_vec((points.len(), 2), flat)
        .expect("n × 2 values")
        .into_pyarray(py)
}

/// Index pairs as an array of shape (n, 2).
pub fn pairs<'py>(py: Python<'py>, pairs: &[(u32, u32)]) -> Bound<'py, PyArray2<i64>> {
    let flat: Vec<i64> = pairs
        .iter()
        .flat_map(|&(a, b)| [a as i64, b as i64])
        .collect();
    Array2::from_shape_vec((pairs.len(), 2), flat)
        .expect("n × 2 values")
        .into_pyarray(py)
}
