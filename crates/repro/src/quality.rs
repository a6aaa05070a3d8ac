//! The quality benchmark behind `cargo xtask quality`: every planner over seeds on the
//! shipped maps (imported with `import-graph`'s defaults), both paper scenarios and
//! generated sites, summarised per instance, with a rank test of one candidate planner
//! against the best other one, and a figure. Written as `quality.md` (with the hand-written
//! reading of `notes/quality-reading.md` below the tables), `quality.csv` and
//! `figures/quality.{svg,png}`.

use std::path::{Path, PathBuf};
use std::time::Instant;

use omaco_model::scenario::import::{ImportSettings, PeriodRule, fleet_defaults};
use omaco_model::{Problem, Scenario, SolverTable};

use crate::figures;
use crate::generate::{Kind, Spec, generate};
use crate::runs::{Run, run_seeds};
use crate::stats::{mann_whitney, quantile};
use crate::table::{Table, num};

/// The hand-written reading shown below the tables.
const READING: &str = include_str!("notes/quality-reading.md");

/// Why the benchmark failed.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum QualityError {
    #[error("{0}")]
    Setup(String),
    #[error(transparent)]
    Scenario(#[from] omaco_model::scenario::file::ScenarioError),
    #[error(transparent)]
    Model(#[from] omaco_model::Error),
    #[error(transparent)]
    Solver(#[from] omaco_solver::Error),
    #[error(transparent)]
    Generate(#[from] crate::generate::GenerateError),
    #[error(transparent)]
    Figure(#[from] figures::FigureError),
    #[error("{path}: {source}")]
    Io {
        path: String,
        #[source]
        source: std::io::Error,
    },
}

/// What to run.
#[derive(Debug, Clone)]
pub struct Options {
    /// Folder of `quality.md`, `quality.csv` and `figures/`.
    pub out: PathBuf,
    /// Folder of the patrolling_sim maps (`*.graph`).
    pub maps: PathBuf,
    pub seeds: usize,
    /// Planners to run; `None`: every one of `omaco_solver::names()`.
    pub planners: Option<Vec<String>>,
    /// The planner judged against the others; `None`: `omaco-ls` when registered, else
    /// `omaco`.
    pub candidate: Option<String>,
    /// Few instances, few seeds and a small colony effort: a check of the pipeline.
    pub quick: bool,
    pub commit: Option<String>,
}

/// One instance of the benchmark.
#[derive(Debug, Clone)]
pub struct Case {
    pub name: String,
    /// Where it comes from, for the table.
    pub source: String,
    pub problem: Problem,
    pub table: SolverTable,
}

/// What a planner did on one instance, over the seeds.
#[derive(Debug, Clone, PartialEq)]
pub struct Cell {
    pub planner: String,
    pub j: Vec<f64>,
    pub j1: Vec<f64>,
    /// Whether the checker found the plan feasible, per seed.
    pub feasible: Vec<bool>,
    /// Checker violations, per seed.
    pub violations: Vec<usize>,
    /// Task nodes never visited, per seed.
    pub unvisited: Vec<usize>,
    /// ln(|p~_i|) − H_i at the node of least entropy, per seed (0: as unpredictable as
    /// that node's number of periods allows).
    pub entropy_gap: Vec<f64>,
    pub millis: Vec<f64>,
}

impl Cell {
    fn of(planner: &str, runs: &[Run]) -> Cell {
        Cell {
            planner: planner.to_string(),
            j: runs.iter().map(Run::j).collect(),
            j1: runs.iter().map(Run::j1).collect(),
            feasible: runs.iter().map(|r| r.report.is_feasible()).collect(),
            violations: runs.iter().map(|r| r.report.total()).collect(),
            unvisited: runs
                .iter()
                .map(|r| r.eval.per_node.iter().filter(|s| s.visits == 0).count())
                .collect(),
            entropy_gap: runs.iter().map(entropy_gap).collect(),
            millis: runs.iter().map(|r| r.millis).collect(),
        }
    }

    pub fn median_j(&self) -> f64 {
        quantile(&self.j, 0.5)
    }

    pub fn median_j1(&self) -> f64 {
        quantile(&self.j1, 0.5)
    }

    /// Interquartile range of J (infinite when a quarter of the seeds failed).
    pub fn iqr_j(&self) -> f64 {
        let (a, b) = (quantile(&self.j, 0.25), quantile(&self.j, 0.75));
        if b.is_infinite() { b } else { b - a }
    }

    /// Share of seeds whose plan is feasible and meets every period (J1 = 0).
    pub fn share_j1_zero(&self) -> f64 {
        let hits = self
            .feasible
            .iter()
            .zip(&self.j1)
            .filter(|(f, j1)| **f && **j1 == 0.0)
            .count();
        hits as f64 / self.j1.len().max(1) as f64
    }
}

/// ln(number of periods) − entropy at the node of least entropy.
fn entropy_gap(r: &Run) -> f64 {
    r.eval
        .per_node
        .iter()
        .min_by(|a, b| a.entropy.total_cmp(&b.entropy).then(a.index.cmp(&b.index)))
        .map(|s| (s.periods.len().max(1) as f64).ln() - s.entropy)
        .unwrap_or(f64::NAN)
}

/// The candidate against the best other planner on one instance.
#[derive(Debug, Clone, PartialEq)]
pub struct Verdict {
    pub best_other: String,
    pub candidate_j: f64,
    pub best_j: f64,
    /// Mann–Whitney p of candidate J against the best other planner's J.
    pub p: f64,
    /// Whether the candidate's J tends lower (U below its mean).
    pub candidate_lower: bool,
    /// candidate median J ≤ 0.9 × best other median J.
    pub ratio_ok: bool,
    /// candidate median J1 = 0 wherever some other planner's median J1 = 0.
    pub j1_ok: bool,
}

impl Verdict {
    pub fn passes(&self) -> bool {
        self.ratio_ok && self.j1_ok
    }
}

/// Judges `candidate` against the other cells of one instance; `None` when it did not
/// run or nothing else did.
pub fn verdict(cells: &[Cell], candidate: &str) -> Option<Verdict> {
    let cand = cells.iter().find(|c| c.planner == candidate)?;
    let best = cells
        .iter()
        .filter(|c| c.planner != candidate)
        .min_by(|a, b| {
            a.median_j()
                .total_cmp(&b.median_j())
                .then(a.median_j1().total_cmp(&b.median_j1()))
        })?;
    let t = mann_whitney(&cand.j, &best.j);
    let (cj, bj) = (cand.median_j(), best.median_j());
    let ratio_ok = cj.is_finite() && cj <= 0.9 * bj;
    let someone_meets = cells
        .iter()
        .any(|c| c.planner != candidate && c.median_j1() == 0.0);
    Some(Verdict {
        best_other: best.planner.clone(),
        candidate_j: cj,
        best_j: bj,
        p: t.p,
        candidate_lower: t.u < cand.j.len() as f64 * best.j.len() as f64 / 2.0,
        ratio_ok,
        j1_ok: !someone_meets || cand.median_j1() == 0.0,
    })
}

/// The patrolling_sim maps of `dir`, in name order, imported with the defaults of
/// `omaco import-graph` and 3 UAVs.
pub fn map_cases(dir: &Path, quick: bool) -> Result<Vec<Case>, QualityError> {
    let io = |source| QualityError::Io {
        path: dir.display().to_string(),
        source,
    };
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .map_err(io)?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "graph"))
        .collect();
    files.sort();
    let settings = ImportSettings {
        scale: None,
        periods: PeriodRule::Auto,
        uavs: 3,
        steps: None,
    };
    let mut out = Vec::new();
    for f in files {
        let imported = omaco_model::scenario::import::import_patrolling_sim(&f, &settings)?;
        let s = imported.scenario;
        let source = format!(
            "map {}, scale {}",
            f.file_name().unwrap_or_default().to_string_lossy(),
            imported.derivation.scale
        );
        out.push(case(s, source, quick)?);
    }
    Ok(out)
}

/// The generated sites: four kinds at three sizes (20 nodes and 2 UAVs, 80 and 4, 200 and
/// 8), periods and horizon as an import of the same graph would derive them. Sites are
/// denser than `generate`'s default (100 m, 2.5 segments an edge) so that the derived
/// horizon stays near the paper's K: one default-effort colony run on the 200-node tree
/// (K ≈ 1000) is the most expensive of the benchmark, about 5 s on 2 cores.
pub fn generated_specs(quick: bool) -> Vec<Spec> {
    let sizes: &[(usize, usize)] = if quick {
        &[(20, 2)]
    } else {
        &[(20, 2), (80, 4), (200, 8)]
    };
    let kinds: &[Kind] = if quick {
        &[Kind::Tree]
    } else {
        &[Kind::Geometric, Kind::Grid, Kind::Ring, Kind::Tree]
    };
    let mut out = Vec::new();
    for &kind in kinds {
        for &(nodes, uavs) in sizes {
            let mut spec = Spec::new(kind, nodes, uavs, 500, 1);
            spec.spacing = 100.0;
            out.push(spec);
        }
    }
    out
}

fn generated_case(spec: &Spec, quick: bool) -> Result<Case, QualityError> {
    let mut s = generate(spec)?;
    let (t, k) = fleet_defaults(&s.topology, s.segment_length, &s.starts);
    let period = t as f64 * s.step_seconds();
    s.periods = vec![period; s.topology.node_count()];
    s.steps = k;
    s.name = format!(
        "{}-{}n-{}u",
        spec.kind.as_str(),
        s.topology.node_count(),
        spec.uavs
    );
    let source = format!("generated {} seed {}", spec.kind.as_str(), spec.seed);
    case(s, source, quick)
}

fn case(s: Scenario, source: String, quick: bool) -> Result<Case, QualityError> {
    let mut table = s.solver.clone();
    if quick {
        table.ants = Some(4);
        table.iterations = Some(10);
    }
    Ok(Case {
        name: s.name.clone(),
        source,
        problem: s.problem()?,
        table,
    })
}

/// Every instance: the maps, both paper scenarios, the generated sites (quick: one map,
/// one paper scenario, one small tree).
pub fn cases(maps: &Path, quick: bool) -> Result<Vec<Case>, QualityError> {
    let mut out = map_cases(maps, quick)?;
    if quick {
        out.truncate(1);
    }
    let paper: &[&str] = if quick {
        &["paper-complete-10"]
    } else {
        &["paper-complete-10", "paper-incomplete-15"]
    };
    for name in paper {
        let s = Scenario::builtin(name)
            .ok_or_else(|| QualityError::Setup(format!("no built-in scenario {name}")))?;
        out.push(case(s, "paper".to_string(), quick)?);
    }
    for spec in generated_specs(quick) {
        out.push(generated_case(&spec, quick)?);
    }
    Ok(out)
}

/// What the benchmark wrote and found.
#[derive(Debug, Clone)]
pub struct Outcome {
    pub report: PathBuf,
    pub files: Vec<PathBuf>,
    pub candidate: String,
    pub instances: usize,
    pub passed: usize,
    pub plans_checked: usize,
    pub plans_infeasible: usize,
    pub seconds: f64,
}

/// The candidate when none is named: `omaco-ls` when registered, else `omaco`.
pub fn default_candidate(names: &[&str]) -> String {
    if names.contains(&"omaco-ls") {
        "omaco-ls".into()
    } else {
        "omaco".into()
    }
}

/// Runs the benchmark and writes its files; `log` gets one line per instance and planner.
pub fn run(opts: &Options, log: &mut dyn FnMut(&str)) -> Result<Outcome, QualityError> {
    let start = Instant::now();
    let known = omaco_solver::names();
    let planners: Vec<String> = match &opts.planners {
        Some(p) => p.clone(),
        None => known.iter().map(|s| s.to_string()).collect(),
    };
    for p in &planners {
        if !known.contains(&p.as_str()) {
            return Err(QualityError::Setup(format!(
                "unknown planner {p:?}; known: {}",
                known.join(", ")
            )));
        }
    }
    let candidate = opts
        .candidate
        .clone()
        .unwrap_or_else(|| default_candidate(&known));
    if !planners.contains(&candidate) {
        return Err(QualityError::Setup(format!(
            "the candidate {candidate:?} is not among the planners run ({})",
            planners.join(", ")
        )));
    }
    if opts.seeds == 0 {
        return Err(QualityError::Setup("at least one seed".into()));
    }
    let seeds: Vec<u64> = (1..=opts.seeds as u64).collect();
    let cases = cases(&opts.maps, opts.quick)?;
    let mut results: Vec<(Case, Vec<Cell>)> = Vec::new();
    let (mut checked, mut infeasible) = (0, 0);
    for (i, c) in cases.into_iter().enumerate() {
        let mut cells = Vec::new();
        for name in &planners {
            let t = Instant::now();
            let planner = omaco_solver::by_name(name, &c.table)?;
            let runs = run_seeds(&c.problem, planner.as_ref(), &seeds)?;
            checked += runs.len();
            infeasible += runs.iter().filter(|r| !r.report.is_feasible()).count();
            let cell = Cell::of(name, &runs);
            log(&format!(
                "[{}] {} ({} nodes, {} UAVs, K {}): {name}, median J {} in {:.1} s",
                i + 1,
                c.name,
                c.problem.instance.task_count,
                c.problem.scenario.uav_count(),
                c.problem.scenario.steps,
                num(cell.median_j(), 4),
                t.elapsed().as_secs_f64()
            ));
            cells.push(cell);
        }
        results.push((c, cells));
    }
    let mut out = write(opts, &candidate, &results, seeds.len())?;
    out.plans_checked = checked;
    out.plans_infeasible = infeasible;
    out.seconds = start.elapsed().as_secs_f64();
    Ok(out)
}

/// The per-planner table and the verdict table of `results`.
pub fn tables(candidate: &str, results: &[(Case, Vec<Cell>)]) -> (Table, Table) {
    let mut all = Table::new([
        "instance",
        "planner",
        "median J",
        "IQR J",
        "median J1",
        "J1 = 0 (feasible)",
        "violations / unvisited",
        "entropy gap",
        "median ms",
    ]);
    let mut verdicts = Table::new([
        "instance",
        "nodes / UAVs / K",
        "candidate J",
        "best other",
        "its J",
        "ratio",
        "Mann–Whitney p",
        "J1 rule",
        "verdict",
    ]);
    for (c, cells) in results {
        for cell in cells {
            let mean = |v: &[usize]| v.iter().sum::<usize>() as f64 / v.len().max(1) as f64;
            all.row([
                c.name.clone(),
                cell.planner.clone(),
                num(cell.median_j(), 4),
                num(cell.iqr_j(), 4),
                num(cell.median_j1(), 4),
                format!("{:.0}%", 100.0 * cell.share_j1_zero()),
                format!(
                    "{} / {}",
                    num(mean(&cell.violations), 1),
                    num(mean(&cell.unvisited), 1)
                ),
                num(quantile(&cell.entropy_gap, 0.5), 3),
                num(quantile(&cell.millis, 0.5), 1),
            ]);
        }
        let shape = format!(
            "{} / {} / {}",
            c.problem.instance.task_count,
            c.problem.scenario.uav_count(),
            c.problem.scenario.steps
        );
        match verdict(cells, candidate) {
            Some(v) => verdicts.row([
                c.name.clone(),
                shape,
                num(v.candidate_j, 4),
                v.best_other.clone(),
                num(v.best_j, 4),
                num(v.candidate_j / v.best_j, 3),
                format!(
                    "{}{}",
                    num(v.p, 3),
                    if v.candidate_lower {
                        " (lower)"
                    } else {
                        " (higher)"
                    }
                ),
                if v.j1_ok { "ok" } else { "missed" }.to_string(),
                if v.passes() { "pass" } else { "short" }.to_string(),
            ]),
            None => verdicts.row([
                c.name.clone(),
                shape,
                "–".into(),
                "–".into(),
                "–".into(),
                "–".into(),
                "–".into(),
                "–".into(),
                "–".into(),
            ]),
        }
    }
    (all, verdicts)
}

fn write(
    opts: &Options,
    candidate: &str,
    results: &[(Case, Vec<Cell>)],
    seeds: usize,
) -> Result<Outcome, QualityError> {
    let io = |path: &Path| {
        let path = path.display().to_string();
        move |source| QualityError::Io { path, source }
    };
    let figures_dir = opts.out.join("figures");
    std::fs::create_dir_all(&figures_dir).map_err(io(&figures_dir))?;
    let (all, verdicts) = tables(candidate, results);
    let passed = results
        .iter()
        .filter(|(_, cells)| verdict(cells, candidate).is_some_and(|v| v.passes()))
        .count();
    // The figure: each planner's median J over the best median J of the instance.
    let mut clouds: Vec<(String, Vec<(f64, f64)>)> = Vec::new();
    for (i, (_, cells)) in results.iter().enumerate() {
        let best = cells
            .iter()
            .map(Cell::median_j)
            .fold(f64::INFINITY, f64::min);
        for cell in cells {
            let y = cell.median_j() / best;
            let slot = match clouds.iter().position(|(n, _)| *n == cell.planner) {
                Some(k) => k,
                None => {
                    clouds.push((cell.planner.clone(), Vec::new()));
                    clouds.len() - 1
                }
            };
            if y.is_finite() {
                clouds[slot].1.push(((i + 1) as f64, y.min(5.0)));
            }
        }
    }
    let stem = figures_dir.join("quality");
    let fig = figures::scatter(
        &clouds,
        "instance (rows of the verdict table, in order)",
        "median J / best median J (capped at 5)",
        &format!("Quality: median J over {seeds} seeds, relative to the best planner"),
        &stem,
    )?;
    let csv = opts.out.join("quality.csv");
    std::fs::write(&csv, all.to_csv()).map_err(io(&csv))?;
    let mut md = String::new();
    md.push_str("# Quality benchmark\n\n");
    md.push_str(
        "Generated by `cargo xtask quality`; do not edit by hand (the reading below the \
         tables lives in `crates/repro/src/notes/quality-reading.md`).\n\n",
    );
    md.push_str(&format!(
        "{} instances × {} planners × {seeds} seeds{}{}. Candidate: `{candidate}`, judged \
         against the best other planner by median J on each instance. Verdict **pass**: \
         candidate median J ≤ 0.9 × the best other median J, and candidate median J1 = 0 \
         wherever another planner's median J1 is 0 (the J1 rule). p: two-sided Mann–Whitney \
         test of the candidate's J against that planner's over the seeds. Instances: the \
         maps of `configs/maps/patrolling_sim` imported with `omaco import-graph`'s \
         defaults and 3 UAVs, the two paper scenarios with their `[solver]` tables, and \
         generated sites (100 m spacing) with the periods and horizon an import derives. \
         Colony planners at default effort{}.\n\n",
        results.len(),
        results.first().map_or(0, |(_, c)| c.len()),
        if opts.quick { " (quick)" } else { "" },
        opts.commit
            .as_deref()
            .map(|c| format!(", commit {c}"))
            .unwrap_or_default(),
        if opts.quick {
            " reduced to 4 ants × 10 iterations (quick)"
        } else {
            ""
        }
    ));
    md.push_str(&format!(
        "**{passed} of {} instances pass.**\n\n",
        results.len()
    ));
    md.push_str("## Verdict per instance\n\n");
    md.push_str(&verdicts.to_markdown());
    md.push_str("\n![median J relative to the best](figures/quality.svg)\n\n");
    md.push_str("## Every planner\n\n");
    md.push_str(
        "IQR: spread of J over the seeds (∞ when a quarter of them failed). J1 = 0: share \
         of seeds whose plan is feasible and meets every period. Violations / unvisited: \
         checker violations and task nodes never visited, mean per plan. Entropy gap: \
         ln(number of periods) − H at the plan's node of least entropy, the median over \
         seeds (0: as unpredictable as that node's visits allow). Time: wall time of one \
         plan, on this machine, with the other seeds running beside it.\n\n",
    );
    md.push_str(&all.to_markdown());
    md.push_str("\n## Reading\n\n");
    md.push_str(READING);
    let report = opts.out.join("quality.md");
    std::fs::write(&report, md).map_err(io(&report))?;
    Ok(Outcome {
        report: report.clone(),
        files: vec![report, csv, fig.svg, fig.png],
        candidate: candidate.to_string(),
        instances: results.len(),
        passed,
        plans_checked: 0,
        plans_infeasible: 0,
        seconds: 0.0,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cell(planner: &str, j: &[f64], j1: &[f64]) -> Cell {
        let n = j.len();
        Cell {
            planner: planner.into(),
            j: j.to_vec(),
            j1: j1.to_vec(),
            feasible: vec![true; n],
            violations: vec![0; n],
            unvisited: vec![0; n],
            entropy_gap: vec![0.0; n],
            millis: vec![1.0; n],
        }
    }

    #[test]
    fn the_verdict_needs_ten_percent_and_the_j1_rule() {
        let good = cell("cand", &[0.8, 0.8, 0.8], &[0.0, 0.0, 0.0]);
        let other = cell("x", &[1.0, 1.0, 1.0], &[0.0, 0.0, 0.0]);
        let worse = cell("y", &[2.0, 2.0, 2.0], &[0.5, 0.5, 0.5]);
        let v = verdict(&[good.clone(), other.clone(), worse.clone()], "cand").unwrap();
        assert_eq!(v.best_other, "x");
        assert!(v.passes() && v.candidate_lower, "{v:?}");
        // 0.95 × the best: not enough.
        let close = cell("cand", &[0.95, 0.95, 0.95], &[0.0; 3]);
        assert!(!verdict(&[close, other.clone()], "cand").unwrap().ratio_ok);
        // Lower J but periods missed where another planner meets them.
        let overdue = cell("cand", &[0.5, 0.5, 0.5], &[0.1, 0.1, 0.1]);
        let v = verdict(&[overdue, other, worse], "cand").unwrap();
        assert!(v.ratio_ok && !v.j1_ok && !v.passes(), "{v:?}");
        assert!(verdict(&[good], "cand").is_none());
    }

    #[test]
    fn cells_count_only_feasible_plans_as_meeting_periods() {
        let inf = f64::INFINITY;
        let mut c = cell("a", &[1.0, 2.0, 3.0, inf, inf], &[0.0, 0.0, 0.0, 0.0, 0.2]);
        c.feasible[1] = false;
        assert_eq!(c.share_j1_zero(), 0.6);
        assert_eq!(c.median_j(), 3.0);
        // Two of five seeds failed: the upper quartile is infinite.
        assert!(c.iqr_j().is_infinite());
        let d = cell("b", &[1.0, 2.0, 3.0, 4.0, 5.0], &[0.0; 5]);
        assert_eq!(d.iqr_j(), 2.0);
    }

    #[test]
    fn the_default_candidate_is_omaco_ls_when_registered() {
        assert_eq!(default_candidate(&["omaco", "omaco-ls"]), "omaco-ls");
        assert_eq!(default_candidate(&["omaco", "cyclic"]), "omaco");
    }

    #[test]
    fn the_quick_run_writes_the_page_the_figure_and_the_csv() {
        let dir = tempfile::TempDir::new().unwrap();
        let opts = Options {
            out: dir.path().to_path_buf(),
            maps: Path::new(env!("CARGO_MANIFEST_DIR")).join("../../configs/maps/patrolling_sim"),
            seeds: 3,
            planners: Some(vec![
                "omaco-ls".into(),
                "omaco".into(),
                "cyclic".into(),
                "conscientious".into(),
            ]),
            candidate: None,
            quick: true,
            commit: None,
        };
        let mut lines = Vec::new();
        let out = run(&opts, &mut |l| lines.push(l.to_string())).unwrap();
        assert_eq!(out.instances, 3);
        assert_eq!(out.candidate, "omaco-ls");
        assert_eq!(out.plans_checked, 3 * 4 * 3);
        assert_eq!(lines.len(), 12, "{lines:?}");
        let md = std::fs::read_to_string(&out.report).unwrap();
        assert!(md.contains("## Verdict per instance"), "{md}");
        assert!(
            md.contains(&format!("**{} of 3 instances pass.**", out.passed)),
            "{md}"
        );
        assert!(
            md.contains("paper-complete-10") && md.contains("tree-20n-2u"),
            "{md}"
        );
        assert!(md.contains(READING.trim_end()), "the reading is included");
        // One row per instance in the verdict table, one per instance and planner below.
        let csv = std::fs::read_to_string(dir.path().join("quality.csv")).unwrap();
        assert_eq!(csv.lines().count(), 1 + 12);
        for f in &out.files {
            assert!(std::fs::metadata(f).unwrap().len() > 0, "{}", f.display());
        }
        // A candidate that is not run is refused.
        let mut bad = opts.clone();
        bad.candidate = Some("aco".into());
        assert!(matches!(
            run(&bad, &mut |_| {}),
            Err(QualityError::Setup(_))
        ));
        bad.candidate = None;
        bad.planners = Some(vec!["nope".into()]);
        assert!(matches!(
            run(&bad, &mut |_| {}),
            Err(QualityError::Setup(_))
        ));
    }

    #[test]
    fn generated_sites_get_import_defaults() {
        for spec in generated_specs(false) {
            let c = generated_case(&spec, true).unwrap();
            let s = &c.problem.scenario;
            let t = s.periods[0] / s.step_seconds();
            assert!(
                s.steps as f64 >= 4.0 * t + 1.0,
                "{}: K {} T {t}",
                c.name,
                s.steps
            );
            assert_eq!(s.topology.node_count(), spec.nodes, "{}", c.name);
        }
    }
}
