//! What several commands share: reading scenarios and plan files, making planners, the
//! progress bar, thread pools, printing and staged writes of folders.

use std::io::{IsTerminal, Write};
use std::path::{Path, PathBuf};

use anyhow::{Context, Error, anyhow};
use indicatif::{ProgressBar, ProgressStyle};
use omaco_model::scenario::file::ScenarioError;
use omaco_model::{Instance, PlanFile, Problem, Scenario, SolverTable};
use omaco_solver::{Observer, Planner};

use crate::errors::{self, PlannerSource};

/// The scenario `omaco solve` plans when none is given.
pub const DEFAULT_SCENARIO: &str = "paper-complete-10";

/// A scenario and how to name its file in messages.
#[derive(Debug)]
pub struct Loaded {
    pub scenario: Scenario,
    /// The file as given, or `built-in NAME`.
    pub source: String,
    /// The file's text (for the lines of keys checked after reading); `None` for built-ins.
    pub text: Option<String>,
}

/// Reads the scenario: a file when `arg` names one that exists, else a built-in of that
/// name, else the file's error; the built-in `paper-complete-10` when `arg` is `None`.
pub fn load_scenario(arg: Option<&Path>) -> Result<Loaded, Error> {
    let Some(path) = arg else {
        let scenario = Scenario::builtin(DEFAULT_SCENARIO)
            .ok_or_else(|| anyhow!("the built-in scenario {DEFAULT_SCENARIO} is missing"))?;
        return Ok(Loaded {
            scenario,
            source: format!("built-in {DEFAULT_SCENARIO}"),
            text: None,
        });
    };
    if !path.exists()
        && let Some(name) = path.to_str()
        && let Some(scenario) = Scenario::builtin(name)
    {
        return Ok(Loaded {
            scenario,
            source: format!("built-in {name}"),
            text: None,
        });
    }
    // Read here (bounded, regular files only, as `Scenario::from_path` does) to keep the
    // text for the lines of keys checked later.
    let file = path.display().to_string();
    let result = omaco_graph::input::read_text(path, omaco_graph::input::MAX_TEXT_BYTES)
        .map_err(|source| ScenarioError::Io {
            path: file.clone(),
            source,
        })
        .and_then(|text| Scenario::from_toml_str(&text, &file).map(|s| (s, text)));
    let (scenario, text) = result.map_err(|e| {
        let e = errors::scenario(e);
        if path.exists() {
            e
        } else {
            anyhow!(
                "{e}; built-in scenarios: {}",
                Scenario::builtin_names().join(", ")
            )
        }
    })?;
    Ok(Loaded {
        scenario,
        source: file,
        text: Some(text),
    })
}

/// `file:LINE: key` of a key of the loaded scenario (`file: key` where the line is not
/// known), to prefix messages about values checked after reading.
pub fn key_at(loaded: &Loaded, key: &str) -> String {
    let line = loaded
        .text
        .as_deref()
        .and_then(|t| omaco_model::scenario::file::key_line(t, key));
    match line {
        Some(l) => format!("{}:{l}: {key}", loaded.source),
        None => format!("{}: {key}", loaded.source),
    }
}

/// The scenario's problem (its discretised graph).
pub fn problem(loaded: &Loaded) -> Result<Problem, Error> {
    loaded
        .scenario
        .problem()
        .map_err(|e| errors::model(e, &loaded.source))
}

/// A plan file and the instance rebuilt from it alone.
pub fn read_plan(path: &Path) -> Result<(PlanFile, Instance), Error> {
    errors::expect_file(path, "plan file")?;
    let file = PlanFile::read(path).map_err(errors::plan_file)?;
    let instance = file
        .instance(&path.display().to_string())
        .map_err(errors::plan_file)?;
    Ok((file, instance))
}

/// Settings a command line gives a planner on top of the scenario's `[solver]` table.
#[derive(Debug, Clone, Copy, Default)]
pub struct Effort {
    pub ants: Option<usize>,
    pub iterations: Option<usize>,
    pub rollouts: Option<usize>,
    /// `--pheromone`, for the colony planners.
    pub pheromone: Option<omaco_model::Pheromone>,
}

/// The most ants a run may have: each ant holds a whole joint plan, and the solver
/// allocates them all up front (the paper uses 15).
pub const MAX_ANTS: usize = omaco_model::scenario::file::MAX_ANTS;
/// The most iterations a run may have (the scenario reader's bound).
pub const MAX_ITERATIONS: usize = omaco_model::scenario::file::MAX_ITERATIONS;

/// Whether a planner is one of the colony family (it has ants and iterations).
pub fn is_colony(p: &dyn Planner) -> bool {
    p.params().contains_key("ants")
}

/// The planner `name` with the scenario's table (read from `source`), overridden by
/// `effort`. `--rollouts`
/// applies to the planners that take rollouts, `--ants` / `--iterations` to the colony.
pub fn make_planner(
    name: &str,
    table: &SolverTable,
    effort: Effort,
    from: PlannerSource<'_>,
    source: &str,
) -> Result<Box<dyn Planner>, Error> {
    let mut table = table.clone();
    if effort.ants.is_some() {
        table.ants = effort.ants;
    }
    if effort.iterations.is_some() {
        table.iterations = effort.iterations;
    }
    if effort.pheromone.is_some() {
        table.pheromone = effort.pheromone;
    }
    if let Some(ants) = table.ants.filter(|&a| a > MAX_ANTS) {
        let key = if effort.ants.is_some() {
            "--ants".to_string()
        } else {
            format!("{source}: solver.ants")
        };
        return Err(anyhow!("{key}: {ants} ants, at most {MAX_ANTS}"));
    }
    if let Some(n) = effort.iterations.filter(|&n| n > MAX_ITERATIONS) {
        return Err(anyhow!(
            "--iterations: {n} iterations, at most {MAX_ITERATIONS}"
        ));
    }
    let planner = omaco_solver::by_name(name, &table).map_err(|e| errors::solver(e, from))?;
    if let Some(r) = effort.rollouts
        && !is_colony(planner.as_ref())
        && let Some(p) = omaco_solver::planners::with_rollouts(name, r)
    {
        return Ok(p);
    }
    Ok(planner)
}

/// The most worker threads `--threads` may ask for: a multiple of the cores (more only
/// cost memory and switching; `--threads 4294967296` aborted the process).
pub fn max_threads() -> usize {
    (cores() * 8).max(64)
}

fn cores() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}

/// The threads a run will use: `--threads` after its bound, else one per core.
pub fn threads(threads: Option<usize>) -> Result<usize, Error> {
    match threads {
        Some(t) if t > max_threads() => Err(anyhow!(
            "--threads {t}: at most {} on this machine ({} cores)",
            max_threads(),
            cores()
        )),
        Some(t) => Ok(t),
        None => Ok(rayon::current_num_threads()),
    }
}

/// Where the effort of a run was set, to name in a refusal: `--iterations`, or
/// `file:12: solver.iterations`.
fn effort_source(loaded: &Loaded, effort: Effort, key: &str) -> String {
    let flag = match key {
        "ants" => effort.ants.is_some(),
        "iterations" => effort.iterations.is_some(),
        _ => effort.rollouts.is_some(),
    };
    let table = &loaded.scenario.solver;
    let in_file = match key {
        "ants" => table.ants.is_some(),
        "iterations" => table.iterations.is_some(),
        _ => false,
    };
    if flag {
        format!("--{key}")
    } else if in_file {
        key_at(loaded, &format!("solver.{key}"))
    } else {
        format!("--{key} (default)")
    }
}

/// Refuses, before it starts, a run estimated over [`omaco_solver::budget::Limits`]
/// unless `allow_long`: `runs` runs of each planner (the seeds of a comparison), on
/// `threads` threads. The message gives the estimate, what set the effort, and the flag.
pub fn check_budget(
    loaded: &Loaded,
    problem: &Problem,
    planners: &[&dyn Planner],
    effort: Effort,
    runs: usize,
    threads: usize,
    allow_long: bool,
) -> Result<(), Error> {
    use omaco_solver::budget::{self, Estimate, Limits, Work};
    if allow_long {
        return Ok(());
    }
    let mut total = Estimate {
        cpu_seconds: 0.0,
        parallel: 0.0,
        bytes: 0.0,
    };
    let mut knobs: Vec<String> = Vec::new();
    for p in planners {
        let params = p.params();
        let work = Work::of(problem, p.name(), &params);
        let one = budget::estimate(&work.times(runs as f64));
        total.cpu_seconds += one.cpu_seconds;
        // Runs of a comparison go in parallel, each with its own builders.
        let width = if runs > 1 { runs as f64 } else { one.parallel };
        total.parallel = total.parallel.max(width);
        let held = one.bytes * (runs as f64).min(threads as f64).max(1.0);
        total.bytes = total.bytes.max(held);
        let knob = if is_colony(*p) {
            format!(
                "{}: {} ants ({}) × {} iterations ({})",
                p.name(),
                work.slots,
                effort_source(loaded, effort, "ants"),
                work.iterations,
                effort_source(loaded, effort, "iterations")
            )
        } else {
            format!(
                "{}: {} rollouts ({})",
                p.name(),
                work.constructions,
                effort_source(loaded, effort, "rollouts")
            )
        };
        if !knobs.contains(&knob) {
            knobs.push(knob);
        }
    }
    let Some(why) = total.over(&Limits::default(), threads) else {
        return Ok(());
    };
    let inst = &problem.instance;
    let runs_note = if runs > 1 {
        format!(", {runs} seeds each")
    } else {
        String::new()
    };
    Err(anyhow!(
        "this run would need {why}: K = {} steps, M = {} UAVs, {} nodes, {} arcs; {}{runs_note}. \
         Lower the effort or the horizon, or pass --allow-long to run it anyway",
        inst.horizon,
        inst.uav_count(),
        problem.graph.node_count(),
        problem.graph.arc_count(),
        knobs.join("; ")
    ))
}

/// Refuses, before the search, a plan of `horizon` steps on `problem`'s site and fleet
/// whose file would be larger than every reader of plan files accepts
/// ([`omaco_model::planfile::MAX_PLAN_BYTES`]): `verify`, `evaluate`, `export` and the rest
/// would refuse the file the search made. No flag lifts it, as none lifts the readers'.
pub fn check_plan_size(problem: &Problem, horizon: usize) -> Result<(), Error> {
    use omaco_model::planfile::{MAX_PLAN_BYTES, estimated_bytes};
    let inst = &problem.instance;
    let bytes = estimated_bytes(inst, horizon, problem.graph.mean_arc_steps());
    if bytes <= MAX_PLAN_BYTES {
        return Ok(());
    }
    Err(anyhow!(
        "the plan file of this run would be about {} (limit {}, what verify, evaluate and \
         every other reader of plan files accept): K = {horizon} steps, M = {} UAVs, {} nodes, \
         {} UAV-steps. Lower the horizon or the fleet",
        omaco_solver::budget::bytes(bytes as f64),
        omaco_graph::input::size_text(MAX_PLAN_BYTES),
        inst.uav_count(),
        inst.node_count(),
        inst.uav_count() as u64 * horizon as u64
    ))
}

/// Refuses, before computing them, the metrics of a plan file estimated over
/// [`omaco_solver::budget::Limits`] unless `allow_long`: every metric `verify` or
/// `evaluate` computes (costs, checker, idleness, privacy with each of `settings`), by
/// [`omaco_model::privacy::metrics_cost`] from K, M, the task nodes and the visits. The
/// message gives the estimate, the figures it rests on, and the flag.
pub fn check_metrics_budget(
    path: &Path,
    instance: &omaco_model::Instance,
    plan: &omaco_model::Plan,
    settings: &[omaco_model::privacy::PrivacySettings],
    allow_long: bool,
) -> Result<(), Error> {
    use omaco_solver::budget::{Estimate, Limits};
    if allow_long {
        return Ok(());
    }
    let threads = rayon::current_num_threads();
    let mut total = Estimate {
        cpu_seconds: 0.0,
        parallel: 1.0,
        bytes: 0.0,
    };
    let mut scans = 0.0;
    // Without privacy settings the linear part (reading, checker, costs, idleness) stays.
    let linear = [omaco_model::privacy::PrivacySettings {
        follow_lag: 0,
        tau_fractions: Vec::new(),
        history: Vec::new(),
        estimate: Default::default(),
    }];
    let settings = if settings.is_empty() {
        &linear[..]
    } else {
        settings
    };
    for s in settings {
        let c = omaco_model::privacy::metrics_cost(instance, plan, s, threads);
        // As one estimate: the wall time on `threads` threads, over one thread's CPU.
        total.cpu_seconds += c.seconds(threads);
        total.bytes = total.bytes.max(c.bytes);
        scans += c.following_scans;
    }
    // `over` divides by the threads the work can use; the sum above is already wall time.
    let Some(why) = total.over(&Limits::default(), 1) else {
        return Ok(());
    };
    let why = why.replace("on 1 thread(s)", &format!("on {threads} thread(s)"));
    let visits: usize = plan
        .paths
        .iter()
        .map(|p| p.len().min(instance.horizon))
        .sum();
    Err(anyhow!(
        "{}: computing this plan's metrics would need {why}: K = {} steps, M = {} UAVs, {} \
         task nodes, {visits} UAV-steps, {scans:.0} steps of the following scan. Pass \
         --allow-long to compute them anyway",
        path.display(),
        instance.horizon,
        plan.uav_count(),
        instance.task_count,
    ))
}

/// Runs `f` in a pool of `threads` workers, or in rayon's global pool.
pub fn in_pool<T: Send>(threads: Option<usize>, f: impl FnOnce() -> T + Send) -> Result<T, Error> {
    Ok(install(pool(threads)?.as_ref(), f))
}

/// The thread pool of `--threads T`; `None` (the global pool) without it.
pub fn pool(threads: Option<usize>) -> Result<Option<rayon::ThreadPool>, Error> {
    match threads {
        None => Ok(None),
        Some(t) => {
            self::threads(Some(t))?;
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(t)
                .build()
                .with_context(|| format!("--threads {t}: cannot start the thread pool"))?;
            Ok(Some(pool))
        }
    }
}

/// Runs `f` in `pool`, or in the global pool when there is none.
pub fn install<T: Send>(pool: Option<&rayon::ThreadPool>, f: impl FnOnce() -> T + Send) -> T {
    match pool {
        None => f(),
        Some(p) => p.install(f),
    }
}

/// When `main` began: the start of `solve --timings`.
pub static STARTED: std::sync::OnceLock<std::time::Instant> = std::sync::OnceLock::new();

/// Wall time per phase of a command, for `--timings`.
#[derive(Debug)]
pub struct Timings {
    last: std::time::Instant,
    phases: Vec<(&'static str, std::time::Duration)>,
}

impl Timings {
    /// Starts with the phase from `main`'s start to now.
    pub fn new(first: &'static str) -> Self {
        let now = std::time::Instant::now();
        let started = *STARTED.get_or_init(|| now);
        Timings {
            last: now,
            phases: vec![(first, now - started)],
        }
    }

    /// Ends phase `name` now.
    pub fn lap(&mut self, name: &'static str) {
        let now = std::time::Instant::now();
        self.phases.push((name, now - self.last));
        self.last = now;
    }

    /// One line per phase, in milliseconds, and the total since `main` began.
    pub fn report(&self) -> String {
        let mut s = String::from("timings (wall, ms)\n");
        let mut total = std::time::Duration::ZERO;
        for (name, d) in &self.phases {
            total += *d;
            s.push_str(&format!("  {name:<15} {:>9.2}\n", d.as_secs_f64() * 1e3));
        }
        s.push_str(&format!(
            "  {:<15} {:>9.2}\n",
            "total",
            total.as_secs_f64() * 1e3
        ));
        s
    }
}

/// A progress bar on stderr, hidden with `quiet` or when stderr is not a terminal.
pub fn progress_bar(quiet: bool, unit: &str) -> ProgressBar {
    if quiet || !std::io::stderr().is_terminal() {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::new(0);
    let template = format!("{{elapsed_precise}} [{{wide_bar}}] {{pos}}/{{len}} {unit} {{msg}}");
    if let Ok(style) = ProgressStyle::with_template(&template) {
        bar.set_style(style.progress_chars("=> "));
    }
    bar
}

/// Feeds a planner's iterations to a progress bar.
#[derive(Debug)]
pub struct Progress {
    pub bar: ProgressBar,
}

impl Observer for Progress {
    fn on_iteration(&mut self, iteration: usize, total: usize, best_j: f64) {
        if self.bar.length() != Some(total as u64) {
            self.bar.set_length(total as u64);
        }
        self.bar.set_position(iteration as u64);
        self.bar.set_message(format!("best J {}", cost(best_j)));
    }
}

/// A cost for people: 4 decimals, `inf` for +infinity.
pub fn cost(x: f64) -> String {
    if x.is_infinite() {
        "inf".into()
    } else {
        format!("{x:.4}")
    }
}

/// Seconds without a useless fraction: `370`, `12.5`.
pub fn secs(x: f64) -> String {
    if x.fract() == 0.0 && x.abs() < 1e15 {
        format!("{x:.0}")
    } else {
        format!("{x:.2}")
    }
}

/// A JSON number, or `null` for a non-finite value.
pub fn json_num(x: f64) -> serde_json::Value {
    if x.is_finite() {
        serde_json::json!(x)
    } else {
        serde_json::Value::Null
    }
}

/// Prints to stdout; a closed pipe (`| head`) is not an error.
pub fn print(text: &str) -> Result<(), Error> {
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|_| out.flush()) {
        Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => {
            Err(anyhow!("cannot write to stdout: {e}"))
        }
        _ => Ok(()),
    }
}

/// A file name made of a scenario name: anything but letters, digits, `-`, `_` and `.`
/// becomes `_`.
pub fn file_stem(name: &str) -> String {
    let s: String = name
        .chars()
        .map(|c| {
            if c.is_alphanumeric() || matches!(c, '-' | '_' | '.') {
                c
            } else {
                '_'
            }
        })
        .collect();
    let s = s.trim_start_matches('.');
    if s.is_empty() {
        "scenario".into()
    } else {
        s.to_string()
    }
}

/// Writes the files of a folder through a staging folder, so that no file of `dir` is
/// ever partial: `fill` writes into the staging folder and returns the names it wrote.
/// When `dir` does not exist, the staging folder sits beside it and is renamed to `dir`
/// (all or nothing); when it exists, the staging folder sits inside it and every file is
/// renamed into place. On failure the staging folder is removed. Returns the paths in
/// `dir`.
pub fn write_folder(
    dir: &Path,
    fill: impl FnOnce(&Path) -> Result<Vec<String>, Error>,
) -> Result<Vec<PathBuf>, Error> {
    let exists = dir.is_dir();
    if !exists && let Ok(m) = std::fs::metadata(dir) {
        return Err(anyhow!(
            "--out {}: is {}, not a folder; --out names a folder to write the files into \
             (an existing folder or a new name), and nothing else is written",
            dir.display(),
            omaco_graph::input::kind_of(&m)
        ));
    }
    // A short staging name, so that a long folder name still leaves room for it.
    let stage_name = format!(".omaco-stage.{}.tmp", std::process::id());
    let stage = if exists {
        dir.join(&stage_name)
    } else {
        if dir.file_name().is_none() {
            return Err(anyhow!("--out {}: not a folder name", dir.display()));
        }
        let parent = match dir.parent() {
            Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
            _ => PathBuf::from("."),
        };
        if !parent.is_dir() {
            return Err(anyhow!(
                "--out {}: folder {} does not exist",
                dir.display(),
                parent.display()
            ));
        }
        parent.join(&stage_name)
    };
    crate::cleanup::watch(stage.parent().unwrap_or(Path::new(".")));
    let _ = std::fs::remove_dir_all(&stage);
    std::fs::create_dir(&stage).map_err(|e| errors::write(dir, &e))?;
    let result = (|| {
        let names = fill(&stage)?;
        if exists {
            // A FIFO or a link among the old files is refused, not replaced.
            for n in &names {
                omaco_model::planfile::check_output(&dir.join(n))
                    .map_err(|e| errors::write(&dir.join(n), &e))?;
            }
            for n in &names {
                std::fs::rename(stage.join(n), dir.join(n))
                    .map_err(|e| errors::write(&dir.join(n), &e))?;
            }
        } else {
            std::fs::rename(&stage, dir).map_err(|e| errors::write(dir, &e))?;
        }
        Ok(names.iter().map(|n| dir.join(n)).collect())
    })();
    if stage.exists() {
        let _ = std::fs::remove_dir_all(&stage);
    }
    result
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stems_and_numbers() {
        assert_eq!(file_stem("paper-complete-10"), "paper-complete-10");
        assert_eq!(file_stem("../a b"), "_a_b");
        assert_eq!(file_stem(""), "scenario");
        assert_eq!(secs(370.0), "370");
        assert_eq!(secs(12.5), "12.50");
        assert_eq!(cost(f64::INFINITY), "inf");
    }

    #[test]
    fn metrics_of_a_hostile_plan_are_refused_up_front() {
        use omaco_model::privacy::PrivacySettings;
        let problem = Scenario::builtin("paper-complete-10")
            .unwrap()
            .problem()
            .unwrap();
        let mut inst = problem.instance.clone();
        // 100 UAVs shuttling together between two task nodes (through the virtual node
        // between them): every arrival at a node is followed by the herd's of the L steps
        // before it. With the lag of 10,000 steps a file may ask `verify` for, that is
        // about 4·10¹¹ steps of the following scan (15 minutes); with the default 20 it is
        // small.
        let k = 40_000;
        inst.horizon = k;
        let (a, b) = (0u32, 1u32);
        let mid = problem.instance.adjacency.neighbours(a)[0];
        let shuttle: Vec<u32> = (0..k).map(|k0| [a, mid, b, mid][k0 % 4]).collect();
        let plan = omaco_model::Plan::new(vec![shuttle; 100]);
        let path = Path::new("herd.json");
        let lag = PrivacySettings {
            follow_lag: 10_000,
            ..PrivacySettings::default()
        };
        let e = check_metrics_budget(path, &inst, &plan, std::slice::from_ref(&lag), false)
            .unwrap_err()
            .to_string();
        println!("{e}"); // the message docs/cli.md quotes
        for want in [
            "herd.json: computing this plan's metrics would need about",
            "of computing on",
            "K = 40000 steps, M = 100 UAVs, 10 task nodes",
            "--allow-long",
        ] {
            assert!(e.contains(want), "{want:?} in {e}");
        }
        assert!(check_metrics_budget(path, &inst, &plan, &[lag], true).is_ok());
        let default = [PrivacySettings::default()];
        assert!(check_metrics_budget(path, &inst, &plan, &default, false).is_ok());
        assert!(check_metrics_budget(path, &inst, &plan, &[], false).is_ok());
    }
}
