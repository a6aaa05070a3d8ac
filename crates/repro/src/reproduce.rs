//! `cargo xtask reproduce-paper`: every table and figure of the paper over many seeds,
//! the seven claims of `paper-claims.md` judged on them, and the studies beyond the paper
//! (ablation, sensitivity, other planners, the frequency–privacy front).
//!
//! Layout of the output folder:
//! `REPORT.md`, `privacy.md`, `runs.csv`, `tables/*.{csv,md}`, `figures/*.{svg,png}`,
//! `plans/<scenario>/<planner>-seed-<n>.json` (every plan behind Tables 3 and 4).

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

use omaco_model::planfile::{PlanFile, PlannerInfo, RunHistory};
use omaco_model::scenario::import::{PeriodRule, from_patrolling_sim_str};
use omaco_model::{Pheromone, Problem, Scenario};
use omaco_solver::{
    Colony, ColonyConfig, ColonyParams, Deposit, Heuristic, Layout, Planner, by_name,
};

use crate::figures::{self, FigureError};
use crate::generate::{LAYOUT_SEEDS, relaid};
use crate::paper;
use crate::runs::{Run, median_run, run_seeds};
use crate::stats::{Summary, mann_whitney};
use crate::table::{Table, num};

/// What to run and where to write it.
#[derive(Debug, Clone)]
pub struct Options {
    pub out: PathBuf,
    /// Seeds 1..=seeds for every sample.
    pub seeds: usize,
    /// Few ants and iterations, for tests: the files are the same, the numbers are not
    /// the paper's configuration.
    pub quick: bool,
    /// The commit that produced the outputs, written into the report.
    pub commit: Option<String>,
    /// Seeds 1..=layout_seeds on each generated layout (fewer than `seeds`, to keep the
    /// whole run within minutes).
    pub layout_seeds: usize,
}

/// Why the reproduction stopped.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ReproError {
    #[error("{path}: {source}")]
    Io {
        path: String,
        #[source]
        source: std::io::Error,
    },
    #[error(transparent)]
    Figure(#[from] FigureError),
    #[error(transparent)]
    Solver(#[from] omaco_solver::Error),
    #[error(transparent)]
    Model(#[from] omaco_model::Error),
    #[error(transparent)]
    Graph(#[from] omaco_graph::Error),
    #[error(transparent)]
    Generate(#[from] crate::generate::GenerateError),
    #[error("{0}")]
    Other(String),
}

/// What was written.
#[derive(Debug, Clone)]
pub struct Summary2 {
    pub report: PathBuf,
    pub files: Vec<PathBuf>,
    pub seconds: f64,
    /// Plans checked by the model's checker, and how many had a violation.
    pub plans_checked: usize,
    pub plans_with_violations: usize,
}

/// The patrolling_sim maps of the planner comparison, shipped in `configs/maps`.
const MAPS: &[(&str, &str)] = &[
    (
        "grid",
        include_str!("../../../configs/maps/patrolling_sim/grid.graph"),
    ),
    (
        "example",
        include_str!("../../../configs/maps/patrolling_sim/example.graph"),
    ),
    (
        "cumberland",
        include_str!("../../../configs/maps/patrolling_sim/cumberland.graph"),
    ),
    (
        "1r5",
        include_str!("../../../configs/maps/patrolling_sim/1r5.graph"),
    ),
];

/// Mean edge length, in metres, that the maps are scaled to (indoor maps are tiny).
pub const MAP_MEAN_EDGE: f64 = 300.0;

struct Ctx {
    out: PathBuf,
    files: Vec<PathBuf>,
    checked: usize,
    violated: usize,
}

impl Ctx {
    fn io<T>(&self, path: &Path, r: std::io::Result<T>) -> Result<T, ReproError> {
        r.map_err(|source| ReproError::Io {
            path: path.display().to_string(),
            source,
        })
    }

    fn table(&mut self, name: &str, t: &Table) -> Result<(), ReproError> {
        let stem = self.out.join("tables").join(name);
        self.io(&stem, t.write(&stem))?;
        self.files.push(stem.with_extension("csv"));
        self.files.push(stem.with_extension("md"));
        Ok(())
    }

    fn figure(&mut self, w: figures::Written) {
        self.files.push(w.svg);
        self.files.push(w.png);
    }

    fn fig_stem(&self, name: &str) -> PathBuf {
        self.out.join("figures").join(name)
    }

    fn count(&mut self, runs: &[Run]) {
        self.checked += runs.len();
        self.violated += runs
            .iter()
            .filter(|r| !r.report.violations.is_empty())
            .count();
    }
}

fn colony_table(s: &Scenario, quick: bool) -> omaco_model::SolverTable {
    let mut t = s.solver.clone();
    if quick {
        t.ants = Some(4);
        t.iterations = Some(10);
    }
    t
}

/// `t` with the pheromone reading `p`.
fn reading(t: &omaco_model::SolverTable, p: Pheromone) -> omaco_model::SolverTable {
    omaco_model::SolverTable {
        pheromone: Some(p),
        ..t.clone()
    }
}

/// OMACO and ACO on both paper scenarios under one pheromone reading.
struct Main {
    pheromone: Pheromone,
    om_c: Vec<Run>,
    ac_c: Vec<Run>,
    om_i: Vec<Run>,
    ac_i: Vec<Run>,
}

fn main_runs(
    pc: &Problem,
    pi: &Problem,
    table_c: &omaco_model::SolverTable,
    table_i: &omaco_model::SolverTable,
    pheromone: Pheromone,
    seeds: &[u64],
) -> Result<Main, ReproError> {
    let (tc, ti) = (reading(table_c, pheromone), reading(table_i, pheromone));
    Ok(Main {
        pheromone,
        om_c: run_seeds(pc, by_name("omaco", &tc)?.as_ref(), seeds)?,
        ac_c: run_seeds(pc, by_name("aco", &tc)?.as_ref(), seeds)?,
        om_i: run_seeds(pi, by_name("omaco", &ti)?.as_ref(), seeds)?,
        ac_i: run_seeds(pi, by_name("aco", &ti)?.as_ref(), seeds)?,
    })
}

impl Main {
    fn claims(&self, pc: &Problem, pi: &Problem) -> Claims {
        claims(
            &self.om_c,
            &self.ac_c,
            &self.om_i,
            &self.ac_i,
            &pc.instance.periods,
            &pi.instance.periods,
        )
    }
}

fn builtin(name: &str) -> Result<Scenario, ReproError> {
    Scenario::builtin(name).ok_or_else(|| ReproError::Other(format!("no built-in scenario {name}")))
}

/// Runs the whole reproduction; `log` gets one line per stage.
pub fn reproduce(opts: &Options, log: &mut dyn FnMut(&str)) -> Result<Summary2, ReproError> {
    let start = Instant::now();
    let mut ctx = Ctx {
        out: opts.out.clone(),
        files: Vec::new(),
        checked: 0,
        violated: 0,
    };
    let seeds: Vec<u64> = (1..=opts.seeds.max(1) as u64).collect();
    let complete = builtin("paper-complete-10")?;
    let incomplete = builtin("paper-incomplete-15")?;
    let pc = complete.problem()?;
    let pi = incomplete.problem()?;
    let table_c = colony_table(&complete, opts.quick);
    let table_i = colony_table(&incomplete, opts.quick);

    log(&format!(
        "main runs: OMACO and ACO, 2 scenarios, both pheromone readings, {} seeds",
        seeds.len()
    ));
    let mains: Vec<Main> = Pheromone::ALL
        .into_iter()
        .map(|p| main_runs(&pc, &pi, &table_c, &table_i, p, &seeds))
        .collect::<Result<_, _>>()?;
    for m in &mains {
        for r in [&m.om_c, &m.ac_c, &m.om_i, &m.ac_i] {
            ctx.count(r);
        }
    }
    // Tables 3 and 4 and the figures show the default (shared) reading.
    let Main {
        om_c, ac_c, om_i, ..
    } = &mains[0];
    let (om_c, ac_c, om_i) = (om_c.as_slice(), ac_c.as_slice(), om_i.as_slice());
    log("plan files and runs.csv");
    let mut runs_csv = Table::new([
        "scenario",
        "planner",
        "pheromone",
        "seed",
        "j1",
        "j2",
        "j",
        "min_entropy",
        "best_iteration",
        "j_first_iteration",
        "mean_visits",
        "mean_period",
        "longest_repeat",
        "following_events",
        "intruder_success_0.5",
        "violations",
        "millis",
        "plan",
    ]);
    let mut written = Vec::new();
    for m in &mains {
        let (tc, ti) = (
            reading(&table_c, m.pheromone),
            reading(&table_i, m.pheromone),
        );
        written.push((&pc, tc.clone(), &m.om_c, m.pheromone));
        written.push((&pc, tc, &m.ac_c, m.pheromone));
        written.push((&pi, ti.clone(), &m.om_i, m.pheromone));
        written.push((&pi, ti, &m.ac_i, m.pheromone));
    }
    for (problem, table, runs, pheromone) in written {
        let planner = by_name(&runs[0].planner, &table)?;
        for r in runs {
            // The default reading keeps the file names of earlier reports.
            let suffix = match pheromone {
                Pheromone::Shared => String::new(),
                other => format!("-{}", other.as_str()),
            };
            let rel = format!(
                "plans/{}/{}{suffix}-seed-{}.json",
                problem.scenario.name, r.planner, r.seed
            );
            let path = ctx.out.join(&rel);
            if let Some(dir) = path.parent() {
                ctx.io(dir, std::fs::create_dir_all(dir))?;
            }
            let file = PlanFile::new(
                &problem.instance,
                &r.outcome.plan,
                PlannerInfo {
                    name: r.planner.clone(),
                    seed: r.seed,
                    params: planner.params(),
                },
                r.outcome.history.forced_in_plan,
            )
            .with_history(RunHistory::new(
                &r.outcome.history.best_per_iteration,
                r.outcome.history.best_iteration,
            ));
            file.write(&path)
                .map_err(|e| ReproError::Other(e.to_string()))?;
            ctx.files.push(path);
            runs_csv.row([
                problem.scenario.name.clone(),
                r.planner.clone(),
                pheromone.as_str().to_string(),
                r.seed.to_string(),
                format!("{}", r.outcome.costs.j1),
                format!("{}", r.outcome.costs.j2),
                format!("{}", r.outcome.costs.j),
                format!("{}", r.outcome.costs.min_entropy),
                r.outcome.history.best_iteration.to_string(),
                format!("{}", r.outcome.history.best_per_iteration[0]),
                format!("{}", r.mean_visits()),
                format!("{}", r.mean_period()),
                r.privacy.longest_repeat.to_string(),
                r.privacy.following.events.to_string(),
                format!("{}", r.intruder()),
                r.report.total().to_string(),
                format!("{:.3}", r.millis),
                rel,
            ]);
        }
    }
    let runs_path = ctx.out.join("runs.csv");
    ctx.io(&runs_path, std::fs::write(&runs_path, runs_csv.to_csv()))?;
    ctx.files.push(runs_path);

    log("tables 1-5");
    table1(&mut ctx, &complete, &table_c)?;
    periods_table(&mut ctx, "table2", &complete, &paper::TABLE2)?;
    periods_table(&mut ctx, "table5", &incomplete, &paper::TABLE5)?;
    let t3 = table3(om_c, ac_c, &pc);
    ctx.table("table3", &t3)?;
    let t4 = table4(om_c, ac_c);
    ctx.table("table4", &t4)?;
    let t4_per_uav = table4(&mains[1].om_c, &mains[1].ac_c);
    ctx.table("table4-per-uav", &t4_per_uav)?;

    log("figures 3-11");
    let caption =
        |what: &str, r: &Run, n: usize| format!("{what} (seed {}, median J of {n} seeds)", r.seed);
    let n = seeds.len();
    let (mo_c, ma_c, mo_i) = (median_run(om_c), median_run(ac_c), median_run(om_i));
    let w = figures::graph(
        &pc.instance,
        "Fig. 3: complete graph after discretisation",
        &ctx.fig_stem("fig3"),
    )?;
    ctx.figure(w);
    let w = figures::paths(
        &pc.instance,
        &mo_c.outcome.plan,
        &caption("Fig. 4: OMACO paths", mo_c, n),
        &ctx.fig_stem("fig4"),
    )?;
    ctx.figure(w);
    let w = figures::periods(
        &pc.instance,
        &mo_c.eval,
        &caption("Fig. 5: OMACO actual periods", mo_c, n),
        &ctx.fig_stem("fig5"),
    )?;
    ctx.figure(w);
    let w = figures::paths(
        &pc.instance,
        &ma_c.outcome.plan,
        &caption("Fig. 6: ACO paths", ma_c, n),
        &ctx.fig_stem("fig6"),
    )?;
    ctx.figure(w);
    let w = figures::periods(
        &pc.instance,
        &ma_c.eval,
        &caption("Fig. 7: ACO actual periods", ma_c, n),
        &ctx.fig_stem("fig7"),
    )?;
    ctx.figure(w);
    let w = figures::convergence(
        &[
            (
                format!("OMACO (seed {})", mo_c.seed),
                mo_c.outcome.history.best_per_iteration.clone(),
            ),
            (
                format!("ACO (seed {})", ma_c.seed),
                ma_c.outcome.history.best_per_iteration.clone(),
            ),
        ],
        "Fig. 8: best J per iteration, median runs",
        &ctx.fig_stem("fig8"),
    )?;
    ctx.figure(w);
    let w = figures::graph(
        &pi.instance,
        "Fig. 9: incomplete graph after discretisation",
        &ctx.fig_stem("fig9"),
    )?;
    ctx.figure(w);
    let w = figures::paths(
        &pi.instance,
        &mo_i.outcome.plan,
        &caption("Fig. 10: OMACO paths, incomplete graph", mo_i, n),
        &ctx.fig_stem("fig10"),
    )?;
    ctx.figure(w);
    let w = figures::periods(
        &pi.instance,
        &mo_i.eval,
        &caption("Fig. 11: OMACO actual periods, incomplete graph", mo_i, n),
        &ctx.fig_stem("fig11"),
    )?;
    ctx.figure(w);

    log("claims");
    let readings: Vec<(Pheromone, Claims)> = mains
        .iter()
        .map(|m| (m.pheromone, m.claims(&pc, &pi)))
        .collect();
    for (p, c) in &readings {
        ctx.table(&format!("claims-{}", p.as_str()), &c.table)?;
    }

    let layout_seeds: Vec<u64> = (1..=opts.layout_seeds.max(1) as u64).collect();
    log(&format!(
        "claims on {} generated layouts per scenario, both readings, {} seeds each",
        LAYOUT_SEEDS.len(),
        layout_seeds.len()
    ));
    let layouts = generated_layouts(&mut ctx, &complete, &incomplete, opts.quick, &layout_seeds)?;
    let claims = claims_summary(&readings, &layouts, seeds.len());
    ctx.table("claims", &claims)?;

    log("ablation");
    let ablation_seeds: Vec<u64> = seeds.clone();
    let params = ColonyParams::from_table(&table_c);
    let ablation = ablation(&mut ctx, &pc, params, &ablation_seeds)?;

    log("sensitivity: w and number of UAVs");
    let sens = sensitivity(&mut ctx, &complete, &table_c, &seeds)?;

    log("all planners on the paper scenarios and the maps");
    let planners = planner_comparison(
        &mut ctx,
        &[(&pc, &table_c), (&pi, &table_i)],
        &seeds,
        opts.quick,
    )?;

    log("frequency-privacy front");
    let front = privacy_front(
        &mut ctx,
        &[(&complete, &table_c), (&incomplete, &table_i)],
        &seeds,
    )?;

    let seconds = start.elapsed().as_secs_f64();
    let report = report(
        opts,
        &ctx,
        seconds,
        &ReportParts {
            t3: &t3,
            t4: &t4,
            t4_per_uav: &t4_per_uav,
            claims: &claims,
            readings: &readings,
            layouts: &layouts,
            layout_seeds: layout_seeds.len(),
            ablation: &ablation,
            sens: &sens,
            planners: &planners,
            front: &front,
            medians: [mo_c.seed, ma_c.seed, mo_i.seed],
        },
    );
    let report_path = ctx.out.join("REPORT.md");
    ctx.io(&report_path, std::fs::write(&report_path, report))?;
    let privacy_path = ctx.out.join("privacy.md");
    ctx.io(
        &privacy_path,
        std::fs::write(&privacy_path, privacy_doc(opts, &front)),
    )?;
    ctx.files.push(report_path.clone());
    ctx.files.push(privacy_path);
    Ok(Summary2 {
        report: report_path,
        files: ctx.files,
        seconds,
        plans_checked: ctx.checked,
        plans_with_violations: ctx.violated,
    })
}

fn table1(ctx: &mut Ctx, s: &Scenario, t: &omaco_model::SolverTable) -> Result<(), ReproError> {
    let p = ColonyParams::from_table(t);
    let ours = [
        s.speed,
        s.segment_length,
        p.ants as f64,
        s.step_seconds(),
        p.iterations as f64,
        p.alpha,
        p.beta,
        p.rho,
        p.q,
        s.steps as f64,
        s.cost.weight,
    ];
    let mut table = Table::new(["parameter", "ours", "paper", "note"]);
    for ((sym, paper, note), ours) in paper::TABLE1.iter().zip(ours) {
        table.row([
            sym.to_string(),
            format!("{ours}"),
            format!("{paper}"),
            note.to_string(),
        ]);
    }
    ctx.table("table1", &table)
}

fn periods_table(ctx: &mut Ctx, name: &str, s: &Scenario, paper: &[f64]) -> Result<(), ReproError> {
    let mut table = Table::new(["node", "T_i ours (s)", "T_i paper (s)"]);
    for (i, node) in s.topology.nodes().iter().enumerate() {
        table.row([
            node.id.clone(),
            format!("{}", s.periods[i]),
            paper.get(i).map_or("–".into(), |v| format!("{v}")),
        ]);
    }
    ctx.table(name, &table)
}

fn per_node(runs: &[Run], i: usize, f: impl Fn(&omaco_model::NodeStats) -> f64) -> Vec<f64> {
    runs.iter().map(|r| f(&r.eval.per_node[i])).collect()
}

fn p_value(a: &[f64], b: &[f64]) -> String {
    let t = mann_whitney(a, b);
    if t.p.is_nan() {
        "–".into()
    } else if t.p < 1e-4 {
        format!("{:.1e}", t.p)
    } else {
        format!("{:.4}", t.p)
    }
}

fn table3(om: &[Run], ac: &[Run], problem: &Problem) -> Table {
    let mut t = Table::new([
        "node",
        "visits OMACO",
        "paper",
        "visits ACO",
        "paper",
        "p (visits)",
        "mean period OMACO (s)",
        "paper",
        "mean period ACO (s)",
        "paper",
        "p (period)",
    ]);
    let cell = |s: Summary, d| format!("{} {}", s.pm(d), s.range(d));
    for i in 0..problem.instance.task_count {
        let (vo, va) = (
            per_node(om, i, |s| s.visits as f64),
            per_node(ac, i, |s| s.visits as f64),
        );
        let (po, pa) = (
            per_node(om, i, |s| s.mean_period),
            per_node(ac, i, |s| s.mean_period),
        );
        let p3 = paper::TABLE3.get(i).copied();
        let pv =
            |f: fn((f64, f64, f64, f64)) -> f64| p3.map_or("–".into(), |r| format!("{}", f(r)));
        t.row([
            problem.instance.labels[i].clone(),
            cell(Summary::of(&vo), 1),
            pv(|r| r.0),
            cell(Summary::of(&va), 1),
            pv(|r| r.1),
            p_value(&vo, &va),
            cell(Summary::of(&po), 1),
            pv(|r| r.2),
            cell(Summary::of(&pa), 1),
            pv(|r| r.3),
            p_value(&po, &pa),
        ]);
    }
    let (vo, va): (Vec<f64>, Vec<f64>) = (
        om.iter().map(Run::mean_visits).collect(),
        ac.iter().map(Run::mean_visits).collect(),
    );
    let (po, pa): (Vec<f64>, Vec<f64>) = (
        om.iter().map(Run::mean_period).collect(),
        ac.iter().map(Run::mean_period).collect(),
    );
    let a = paper::TABLE3_AVERAGE;
    t.row([
        "average".to_string(),
        cell(Summary::of(&vo), 2),
        format!("{}", a.0),
        cell(Summary::of(&va), 2),
        format!("{}", a.1),
        p_value(&vo, &va),
        cell(Summary::of(&po), 1),
        format!("{}", a.2),
        cell(Summary::of(&pa), 1),
        format!("{}", a.3),
        p_value(&po, &pa),
    ]);
    t
}

fn series(runs: &[Run], f: impl Fn(&Run) -> f64) -> Vec<f64> {
    runs.iter().map(f).collect()
}

fn table4(om: &[Run], ac: &[Run]) -> Table {
    let mut t = Table::new([
        "measure",
        "OMACO mean ± sd",
        "OMACO [min, max]",
        "paper OMACO",
        "ACO mean ± sd",
        "ACO [min, max]",
        "paper ACO",
        "p (Mann–Whitney)",
    ]);
    type Measure = (&'static str, fn(&Run) -> f64, usize, Option<(f64, f64)>);
    let rows: [Measure; 5] = [
        (
            "iteration of the best",
            |r| r.outcome.history.best_iteration as f64,
            1,
            Some(paper::TABLE4_ITERATION),
        ),
        ("minimum cost J", Run::j, 3, Some(paper::TABLE4_MIN_J)),
        (
            "J after iteration 1",
            |r| r.outcome.history.best_per_iteration[0],
            3,
            None,
        ),
        ("J1 of the best plan", Run::j1, 3, None),
        (
            "min entropy of the best plan",
            |r| r.outcome.costs.min_entropy,
            3,
            None,
        ),
    ];
    for (name, f, d, paper) in rows {
        let (a, b) = (series(om, f), series(ac, f));
        let (sa, sb) = (Summary::of(&a), Summary::of(&b));
        let inf = |v: &[f64]| v.iter().filter(|x| x.is_infinite()).count();
        let note = |s: Summary, v: &[f64]| {
            let k = inf(v);
            if k > 0 {
                format!("{} ({k} runs ∞)", s.pm(d))
            } else {
                s.pm(d)
            }
        };
        t.row([
            name.to_string(),
            note(sa, &a),
            sa.range(d),
            paper.map_or("–".into(), |p| format!("{}", p.0)),
            note(sb, &b),
            sb.range(d),
            paper.map_or("–".into(), |p| format!("{}", p.1)),
            p_value(&a, &b),
        ]);
    }
    t
}

/// The outcome of a claim over the seeds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Verdict {
    Holds,
    DoesNotHold,
    /// Too few seeds for the rank test to reach p < 0.05 at all.
    Inconclusive,
}

impl Verdict {
    fn text(self) -> &'static str {
        match self {
            Verdict::Holds => "holds",
            Verdict::DoesNotHold => "does not hold",
            Verdict::Inconclusive => "inconclusive (too few seeds)",
        }
    }
}

/// Fewest seeds per side for which the two-sided normal-approximation Mann–Whitney test
/// can reach p < 0.05 when the two samples do not overlap at all.
const MIN_SEEDS_FOR_TEST: usize = 4;

struct Claims {
    table: Table,
    /// (id such as "1" or "1b", claim, verdict)
    verdicts: Vec<(String, String, Verdict)>,
    /// The paper's figure for each claim, in the order of `verdicts`.
    papers: Vec<String>,
}

fn share(v: &[f64], f: impl Fn(f64) -> bool) -> f64 {
    v.iter().filter(|&&x| f(x)).count() as f64 / v.len().max(1) as f64
}

/// Share of runs with J1 = 0 whose plan breaks no constraint (an unvisited node leaves
/// J1 at 0; such a run must not count as punctual).
fn feasible_zero(runs: &[Run]) -> f64 {
    runs.iter().filter(|r| r.punctual_and_feasible()).count() as f64 / runs.len().max(1) as f64
}

fn claims(
    om_c: &[Run],
    ac_c: &[Run],
    om_i: &[Run],
    ac_i: &[Run],
    periods_c: &[f64],
    periods_i: &[f64],
) -> Claims {
    let mut table = Table::new(["claim", "paper", "ours (over seeds)", "test", "verdict"]);
    let mut verdicts = Vec::new();
    let mut papers = Vec::new();
    let n = om_c.len().min(ac_c.len());
    let mut add = |claim: &str, paper: &str, ours: String, test: String, v: Verdict| {
        papers.push(paper.to_string());
        table.row([
            claim.to_string(),
            paper.to_string(),
            ours,
            test,
            v.text().to_string(),
        ]);
        let id = claim.split('.').next().unwrap_or("").to_string();
        verdicts.push((id, claim.to_string(), v));
    };
    let plain = |holds: bool| {
        if holds {
            Verdict::Holds
        } else {
            Verdict::DoesNotHold
        }
    };
    let tested = |holds: bool| {
        if n < MIN_SEEDS_FOR_TEST {
            Verdict::Inconclusive
        } else {
            plain(holds)
        }
    };
    let j1 = |r: &[Run]| series(r, Run::j1);
    let lower = |a: &[f64], b: &[f64]| {
        let t = mann_whitney(a, b);
        let (ma, mb) = (Summary::of(a).median, Summary::of(b).median);
        let med = |x: &[f64]| {
            let mut v = x.to_vec();
            v.sort_by(f64::total_cmp);
            v[(v.len() - 1) / 2]
        };
        let _ = (ma, mb);
        (med(a) <= med(b) && t.z < 0.0 && t.p < 0.05, t.p)
    };
    let (a, b) = (j1(om_c), j1(om_i));
    let (sa, sb) = (feasible_zero(om_c), feasible_zero(om_i));
    add(
        "1. OMACO meets every expected period on both instances (J1 = 0)",
        "J1 = 0 (Fig. 5, 11)",
        format!(
            "J1 = 0 and feasible in {:.0}% of seeds (complete), {:.0}% (incomplete); max J1 {} / {}",
            sa * 100.0,
            sb * 100.0,
            num(Summary::of(&a).max, 3),
            num(Summary::of(&b).max, 3)
        ),
        "every seed".into(),
        plain(sa == 1.0 && sb == 1.0),
    );
    // The same with the open interval after the last visit counted (`model.md`'s
    // with-tail reading): a plan that leaves a node alone at the end is not punctual.
    let tail_ok = |r: &Run, p: &[f64]| {
        r.eval
            .per_node
            .iter()
            .all(|s| s.max_period.max(s.tail) <= p[s.index])
    };
    let pc: Vec<f64> = periods_c.to_vec();
    let pi: Vec<f64> = periods_i.to_vec();
    let (ta, tb) = (
        om_c.iter().filter(|r| tail_ok(r, &pc)).count() as f64 / om_c.len().max(1) as f64,
        om_i.iter().filter(|r| tail_ok(r, &pi)).count() as f64 / om_i.len().max(1) as f64,
    );
    add(
        "1b. The same, with the open interval after the last visit counted (with-tail reading, not in the paper)",
        "–",
        format!(
            "no node waits longer than T_i, the end included, in {:.0}% of seeds (complete), {:.0}% (incomplete)",
            ta * 100.0,
            tb * 100.0
        ),
        "every seed".into(),
        plain(ta == 1.0 && tb == 1.0),
    );
    let c = j1(ac_c);
    let sc = share(&c, |x| x > 0.0);
    add(
        "2. Classic ACO misses some period on the complete instance (J1 > 0)",
        "J1 > 0 (Fig. 7, node 10)",
        format!(
            "J1 > 0 in {:.0}% of seeds; J1 {}",
            sc * 100.0,
            Summary::of(&c).pm(3)
        ),
        "in most seeds (> 50%)".into(),
        plain(sc > 0.5),
    );
    let (jo, ja) = (series(om_c, Run::j), series(ac_c, Run::j));
    let (h, p) = lower(&jo, &ja);
    add(
        "3. OMACO's final J is lower than ACO's",
        "0.433 vs 0.814 (Table 4)",
        format!("{} vs {}", Summary::of(&jo).pm(3), Summary::of(&ja).pm(3)),
        format!("lower median, Mann–Whitney p = {}", num(p, 4)),
        tested(h),
    );
    let (fo, fa) = (
        series(om_c, |r| r.outcome.history.best_per_iteration[0]),
        series(ac_c, |r| r.outcome.history.best_per_iteration[0]),
    );
    let (h, p) = lower(&fo, &fa);
    add(
        "4. OMACO's J after the first iteration is already lower than ACO's",
        "lower (Fig. 8)",
        format!("{} vs {}", Summary::of(&fo).pm(3), Summary::of(&fa).pm(3)),
        format!("lower median, p = {}", num(p, 4)),
        tested(h),
    );
    let (io, ia) = (
        series(om_c, |r| r.outcome.history.best_iteration as f64),
        series(ac_c, |r| r.outcome.history.best_iteration as f64),
    );
    let (h, p) = lower(&io, &ia);
    add(
        "5. OMACO reaches its best in fewer iterations than ACO",
        "4 vs 28 (Table 4)",
        format!("{} vs {}", Summary::of(&io).pm(1), Summary::of(&ia).pm(1)),
        format!("lower median, p = {}", num(p, 4)),
        tested(h),
    );
    let (vo, va) = (
        series(om_c, Run::mean_visits),
        series(ac_c, Run::mean_visits),
    );
    let (po, pa) = (
        series(om_c, Run::mean_period),
        series(ac_c, Run::mean_period),
    );
    let (hv, pv) = lower(&va, &vo);
    let (hp, pp) = lower(&po, &pa);
    add(
        "6. OMACO visits nodes more often and has the shorter mean period",
        "11.1 vs 9.9 visits; 219.07 vs 257.56 s (Table 3)",
        format!(
            "{} vs {} visits; {} vs {} s",
            Summary::of(&vo).pm(2),
            Summary::of(&va).pm(2),
            Summary::of(&po).pm(1),
            Summary::of(&pa).pm(1)
        ),
        format!("both, p = {} / {}", num(pv, 4), num(pp, 4)),
        tested(hv && hp),
    );
    let (ro, ra) = (
        series(om_c, |r| r.privacy.longest_repeat as f64),
        series(ac_c, |r| r.privacy.longest_repeat as f64),
    );
    let (fo, fa) = (
        series(om_c, |r| r.privacy.following.events as f64),
        series(ac_c, |r| r.privacy.following.events as f64),
    );
    let (hr, pr) = lower(&ro, &ra);
    let (hf, pf) = lower(&fo, &fa);
    add(
        "7. OMACO paths show no long repeated cycle and no UAV following, where ACO's do",
        "6→7→9 repeated 8 times, UAV 3 follows UAV 1 (Fig. 6)",
        format!(
            "longest repeated run {} vs {} task nodes; following events {} vs {}",
            Summary::of(&ro).pm(1),
            Summary::of(&ra).pm(1),
            Summary::of(&fo).pm(1),
            Summary::of(&fa).pm(1)
        ),
        format!("both lower, p = {} / {}", num(pr, 4), num(pf, 4)),
        tested(hr && hf),
    );
    let _ = ac_i;
    Claims {
        table,
        verdicts,
        papers,
    }
}

/// Per claim id: the layouts on which it holds, and those on which it is inconclusive.
type LayoutCounts = Vec<(String, usize, usize)>;

/// The claims on the generated layouts: the layouts themselves and, per reading, how many
/// layout pairs (complete and incomplete drawn from one seed) each claim holds on.
struct Layouts {
    list: Table,
    /// Per reading, per claim id: the layouts on which it holds, and those on which it is
    /// inconclusive.
    holds: Vec<(Pheromone, LayoutCounts)>,
}

fn layout_row(s: &Scenario, seed: u64) -> [String; 6] {
    let t = &s.topology;
    let lengths: Vec<f64> = t.edges().iter().map(|e| e.length).collect();
    let nodes = t.nodes();
    let nearest: Vec<f64> = nodes
        .iter()
        .enumerate()
        .map(|(i, a)| {
            nodes
                .iter()
                .enumerate()
                .filter(|&(j, _)| j != i)
                .map(|(_, b)| omaco_graph::euclid(a, b))
                .fold(f64::INFINITY, f64::min)
        })
        .collect();
    let l = Summary::of(&lengths);
    [
        s.name.clone(),
        seed.to_string(),
        t.node_count().to_string(),
        t.edges().len().to_string(),
        format!("{:.0} / {:.0} / {:.0}", l.min, l.mean, l.max),
        format!("{:.0}", Summary::of(&nearest).mean),
    ]
}

fn generated_layouts(
    ctx: &mut Ctx,
    complete: &Scenario,
    incomplete: &Scenario,
    quick: bool,
    seeds: &[u64],
) -> Result<Layouts, ReproError> {
    let mut list = Table::new([
        "layout",
        "seed",
        "nodes",
        "edges",
        "edge length (m): min / mean / max",
        "mean nearest-neighbour distance (m)",
    ]);
    let mut holds: Vec<(Pheromone, LayoutCounts)> = Pheromone::ALL
        .into_iter()
        .map(|p| (p, Vec::new()))
        .collect();
    let dir = ctx.out.join("layouts");
    ctx.io(&dir, std::fs::create_dir_all(&dir))?;
    for seed in LAYOUT_SEEDS {
        let (c, i) = (relaid(complete, seed)?, relaid(incomplete, seed)?);
        for s in [&c, &i] {
            list.row(layout_row(s, seed));
            let path = dir.join(format!("{}.toml", s.name));
            ctx.io(&path, std::fs::write(&path, s.to_toml_string()))?;
            ctx.files.push(path);
        }
        let (pc, pi) = (c.problem()?, i.problem()?);
        let (tc, ti) = (colony_table(&c, quick), colony_table(&i, quick));
        for (p, counts) in &mut holds {
            let m = main_runs(&pc, &pi, &tc, &ti, *p, seeds)?;
            for r in [&m.om_c, &m.ac_c, &m.om_i, &m.ac_i] {
                ctx.count(r);
            }
            for (id, _, v) in m.claims(&pc, &pi).verdicts {
                let k = match counts.iter().position(|(c, _, _)| *c == id) {
                    Some(k) => k,
                    None => {
                        counts.push((id, 0, 0));
                        counts.len() - 1
                    }
                };
                counts[k].1 += usize::from(v == Verdict::Holds);
                counts[k].2 += usize::from(v == Verdict::Inconclusive);
            }
        }
    }
    ctx.table("layouts", &list)?;
    Ok(Layouts { list, holds })
}

/// One row per claim: the verdict over the seeds on the hand-made layouts and the count
/// over the generated layouts, under each reading.
fn claims_summary(readings: &[(Pheromone, Claims)], layouts: &Layouts, seeds: usize) -> Table {
    let mut headers = vec!["claim".to_string(), "paper".to_string()];
    for (p, _) in readings {
        headers.push(format!("{}: {seeds} seeds, hand-made layouts", p.as_str()));
        headers.push(format!("{}: generated layouts", p.as_str()));
    }
    let mut t = Table::new(headers);
    let Some((_, first)) = readings.first() else {
        return t;
    };
    for (k, (id, claim, _)) in first.verdicts.iter().enumerate() {
        let mut row = vec![claim.clone(), first.papers[k].clone()];
        for (p, c) in readings {
            row.push(c.verdicts[k].2.text().to_string());
            let (n, unsure) = layouts
                .holds
                .iter()
                .find(|(q, _)| q == p)
                .and_then(|(_, v)| v.iter().find(|(i, _, _)| i == id))
                .map_or((0, 0), |x| (x.1, x.2));
            let mut cell = format!("holds on {n} of {} layouts", LAYOUT_SEEDS.len());
            if unsure > 0 {
                let _ = write!(cell, " ({unsure} inconclusive)");
            }
            row.push(cell);
        }
        t.row(row);
    }
    t
}

struct Study {
    table: Table,
    figure: String,
}

fn variant(name: &str, params: ColonyParams, f: impl FnOnce(&mut ColonyConfig)) -> Colony {
    let mut c = ColonyConfig::omaco().with_params(params);
    c.name = name.to_string();
    f(&mut c);
    Colony::new(c)
}

fn study_row(
    name: &str,
    runs: &[Run],
    problem: &Problem,
    reference: Option<&[Run]>,
) -> Vec<String> {
    let j = series(runs, Run::j);
    let j1 = series(runs, Run::j1);
    let h = series(runs, |r| r.outcome.costs.min_entropy);
    let wp = series(runs, |r| r.worst_normalised_period(problem));
    let intr = series(runs, Run::intruder);
    vec![
        name.to_string(),
        Summary::of(&j1).pm(3),
        format!("{:.0}%", feasible_zero(runs) * 100.0),
        Summary::of(&h).pm(3),
        Summary::of(&j).pm(3),
        Summary::of(&wp).pm(3),
        Summary::of(&intr).pm(3),
        reference.map_or("–".into(), |r| p_value(&j, &series(r, Run::j))),
    ]
}

const STUDY_HEADERS: [&str; 8] = [
    "configuration",
    "J1",
    "J1 = 0 (feasible)",
    "min entropy",
    "J",
    "worst period / T",
    "intruder success (τ = 0.5 T)",
    "p (J vs first row)",
];

fn ablation(
    ctx: &mut Ctx,
    pc: &Problem,
    params: ColonyParams,
    seeds: &[u64],
) -> Result<Study, ReproError> {
    let variants = [
        variant("OMACO (all parts)", params, |_| {}),
        variant("without greedy term R_j", params, |c| c.greedy = false),
        variant("without target exclusion", params, |c| c.exclusion = false),
        variant("heuristic 1/d instead of (17)", params, |c| {
            c.heuristic = Heuristic::Distance
        }),
        variant("path-length deposit instead of Q/J", params, |c| {
            c.deposit = Deposit::PathLength
        }),
        variant("one pheromone layer per UAV", params, |c| {
            c.layout = Layout::PerUav
        }),
        Colony::new(ColonyConfig::aco().with_params(params)),
    ];
    let mut table = Table::new(STUDY_HEADERS);
    let mut clouds = Vec::new();
    let mut first: Option<Vec<Run>> = None;
    for v in &variants {
        let runs = run_seeds(pc, v, seeds)?;
        ctx.count(&runs);
        table.row(study_row(v.name(), &runs, pc, first.as_deref()));
        clouds.push((
            v.name().to_string(),
            runs.iter()
                .map(|r| (r.j1(), r.outcome.costs.min_entropy))
                .collect(),
        ));
        if first.is_none() {
            first = Some(runs);
        }
    }
    ctx.table("ablation", &table)?;
    let w = figures::scatter(
        &clouds,
        "J1 (normalised overdue)",
        "min entropy (nats)",
        "Ablation of OMACO's parts (paper-complete-10)",
        &ctx.fig_stem("ablation"),
    )?;
    ctx.figure(w);
    Ok(Study {
        table,
        figure: "figures/ablation.png".into(),
    })
}

fn sensitivity(
    ctx: &mut Ctx,
    complete: &Scenario,
    t: &omaco_model::SolverTable,
    seeds: &[u64],
) -> Result<[Study; 2], ReproError> {
    let omaco = by_name("omaco", t)?;
    let mut out = Vec::new();
    for (name, xs, x_label) in [
        ("sensitivity-w", vec![0.2, 0.4, 0.6, 0.8], "weight w"),
        (
            "sensitivity-uavs",
            vec![2.0, 3.0, 4.0, 5.0],
            "number of UAVs M",
        ),
    ] {
        let mut headers = STUDY_HEADERS.to_vec();
        headers[0] = x_label;
        let mut table = Table::new(headers);
        let (mut j1s, mut hs, mut intr) = (Vec::new(), Vec::new(), Vec::new());
        for &x in &xs {
            let mut s = complete.clone();
            if name == "sensitivity-w" {
                s.cost.weight = x;
            } else {
                s.starts = vec![s.starts[0]; x as usize];
            }
            let p = s.problem()?;
            let runs = run_seeds(&p, omaco.as_ref(), seeds)?;
            ctx.count(&runs);
            table.row(study_row(&format!("{x}"), &runs, &p, None));
            j1s.push((x, Summary::of(&series(&runs, Run::j1)).mean));
            hs.push((
                x,
                Summary::of(&series(&runs, |r| r.outcome.costs.min_entropy)).mean,
            ));
            intr.push((x, Summary::of(&series(&runs, Run::intruder)).mean));
        }
        ctx.table(name, &table)?;
        let w = figures::lines(
            &[
                ("mean J1".to_string(), j1s),
                ("mean min entropy (nats)".to_string(), hs),
                ("mean intruder success (τ = 0.5 T)".to_string(), intr),
            ],
            x_label,
            "value",
            &format!("OMACO on paper-complete-10 against {x_label}"),
            &ctx.fig_stem(name),
        )?;
        ctx.figure(w);
        out.push(Study {
            table,
            figure: format!("figures/{name}.png"),
        });
    }
    let b = out.pop().expect("two studies");
    let a = out.pop().expect("two studies");
    Ok([a, b])
}

/// The patrolling_sim maps as the comparison uses them: scaled to a mean edge of
/// [`MAP_MEAN_EDGE`] metres, automatic periods, 3 UAVs, K = 500.
pub fn map_scenarios() -> Result<Vec<Scenario>, ReproError> {
    let mut out = Vec::new();
    for (name, text) in MAPS {
        let unit = omaco_graph::patrolling_sim::parse(text, name, 1.0)?;
        let mean =
            unit.edges().iter().map(|e| e.length).sum::<f64>() / unit.edges().len().max(1) as f64;
        let scale = (MAP_MEAN_EDGE / mean).round().max(1.0);
        let s = from_patrolling_sim_str(
            text,
            &format!("{name}.graph"),
            scale,
            PeriodRule::Auto,
            3,
            500,
        )
        .map_err(omaco_model::Error::from)?;
        out.push(s);
    }
    Ok(out)
}

fn planner_comparison(
    ctx: &mut Ctx,
    paper: &[(&Problem, &omaco_model::SolverTable)],
    seeds: &[u64],
    quick: bool,
) -> Result<Study, ReproError> {
    let maps = map_scenarios()?;
    let map_problems: Vec<(Problem, omaco_model::SolverTable)> = maps
        .iter()
        .map(|s| Ok((s.problem()?, colony_table(s, quick))))
        .collect::<Result<_, ReproError>>()?;
    let mut all: Vec<(&Problem, &omaco_model::SolverTable)> = paper.to_vec();
    all.extend(map_problems.iter().map(|(p, t)| (p, t)));
    let mut table = Table::new([
        "scenario",
        "planner",
        "J1",
        "J1 = 0 (feasible)",
        "J2",
        "J",
        "worst period / T",
        "mean visits",
        "min entropy",
        "intruder (τ = 0.5 T)",
        "plans with a violation",
        "unvisited nodes (max)",
        "plans with a collision",
        "forced moves per plan",
        "ms per run",
    ]);
    let mut clouds: Vec<(String, Vec<(f64, f64)>)> = Vec::new();
    for (problem, t) in all {
        for name in omaco_solver::names() {
            let planner = by_name(name, t)?;
            let runs = run_seeds(problem, planner.as_ref(), seeds)?;
            ctx.count(&runs);
            let j1 = series(&runs, Run::j1);
            let j2 = series(&runs, |r| r.outcome.costs.j2);
            let j = series(&runs, Run::j);
            let inf = j2.iter().filter(|x| x.is_infinite()).count();
            let infnote = |s: String| {
                if inf > 0 {
                    format!("{s} ({inf} ∞)")
                } else {
                    s
                }
            };
            table.row([
                problem.scenario.name.clone(),
                name.to_string(),
                Summary::of(&j1).pm(3),
                format!("{:.0}%", feasible_zero(&runs) * 100.0),
                infnote(Summary::of(&j2).pm(3)),
                infnote(Summary::of(&j).pm(3)),
                Summary::of(&series(&runs, |r| r.worst_normalised_period(problem))).pm(3),
                Summary::of(&series(&runs, Run::mean_visits)).pm(2),
                Summary::of(&series(&runs, |r| r.outcome.costs.min_entropy)).pm(3),
                Summary::of(&series(&runs, Run::intruder)).pm(3),
                runs.iter()
                    .filter(|r| !r.report.violations.is_empty())
                    .count()
                    .to_string(),
                runs.iter()
                    .map(Run::unvisited)
                    .max()
                    .unwrap_or(0)
                    .to_string(),
                runs.iter()
                    .filter(|r| r.collisions() > 0)
                    .count()
                    .to_string(),
                num(
                    Summary::of(&series(&runs, |r| r.outcome.history.forced_in_plan as f64)).mean,
                    2,
                ),
                num(Summary::of(&series(&runs, |r| r.millis)).mean, 2),
            ]);
            if problem.scenario.name == "paper-complete-10" {
                clouds.push((
                    name.to_string(),
                    runs.iter()
                        .map(|r| (r.outcome.costs.min_entropy, r.j1()))
                        .collect(),
                ));
            }
        }
    }
    ctx.table("planners", &table)?;
    let w = figures::scatter(
        &clouds,
        "min entropy (nats, privacy)",
        "J1 (normalised overdue, frequency)",
        "Every planner on paper-complete-10: frequency against privacy",
        &ctx.fig_stem("planners"),
    )?;
    ctx.figure(w);
    Ok(Study {
        table,
        figure: "figures/planners.png".into(),
    })
}

fn privacy_front(
    ctx: &mut Ctx,
    paper: &[(&Scenario, &omaco_model::SolverTable)],
    seeds: &[u64],
) -> Result<Vec<Study>, ReproError> {
    let mut out = Vec::new();
    for (scenario, t) in paper {
        let mut table = Table::new([
            "planner",
            "worst period / T",
            "intruder success (τ = 0.5 T)",
            "J1 = 0 (feasible)",
            "min entropy",
        ]);
        let mut clouds = Vec::new();
        let mut entries: Vec<(String, Scenario)> = omaco_solver::names()
            .into_iter()
            .filter(|n| *n != "omaco")
            .map(|n| (n.to_string(), (*scenario).clone()))
            .collect();
        for w in [0.2, 0.4, 0.6, 0.8] {
            let mut s = (*scenario).clone();
            s.cost.weight = w;
            entries.push((format!("omaco w={w}"), s));
        }
        for (label, s) in &entries {
            let problem = s.problem()?;
            let name = label.split(' ').next().unwrap_or(label);
            let planner = by_name(name, t)?;
            let runs = run_seeds(&problem, planner.as_ref(), seeds)?;
            ctx.count(&runs);
            let wp = series(&runs, |r| r.worst_normalised_period(&problem));
            let intr = series(&runs, Run::intruder);
            table.row([
                label.clone(),
                Summary::of(&wp).pm(3),
                Summary::of(&intr).pm(3),
                format!("{:.0}%", feasible_zero(&runs) * 100.0),
                Summary::of(&series(&runs, |r| r.outcome.costs.min_entropy)).pm(3),
            ]);
            clouds.push((label.clone(), wp.into_iter().zip(intr).collect()));
        }
        let stem = format!("privacy-front-{}", scenario.name);
        ctx.table(&stem, &table)?;
        let w = figures::scatter(
            &clouds,
            "worst period / T_i (frequency; ≤ 1 meets every bound)",
            "intruder success at τ = 0.5 T_i",
            &format!("Frequency against privacy, {}", scenario.name),
            &ctx.fig_stem(&stem),
        )?;
        ctx.figure(w);
        out.push(Study {
            table,
            figure: format!("figures/{stem}.png"),
        });
    }
    Ok(out)
}

struct ReportParts<'a> {
    t3: &'a Table,
    t4: &'a Table,
    t4_per_uav: &'a Table,
    /// The summary: both readings, seeds and generated layouts.
    claims: &'a Table,
    /// The claims in detail, per reading.
    readings: &'a [(Pheromone, Claims)],
    layouts: &'a Layouts,
    layout_seeds: usize,
    ablation: &'a Study,
    sens: &'a [Study; 2],
    planners: &'a Study,
    front: &'a [Study],
    medians: [u64; 3],
}

fn report(opts: &Options, ctx: &Ctx, seconds: f64, p: &ReportParts<'_>) -> String {
    let mut s = String::new();
    let holds: Vec<String> = p
        .readings
        .iter()
        .map(|(r, c)| {
            format!(
                "{} of {} under the {} reading",
                c.verdicts.iter().filter(|v| v.2 == Verdict::Holds).count(),
                c.verdicts.len(),
                r.as_str()
            )
        })
        .collect();
    let _ = writeln!(s, "# Reproduction of the OMACO paper\n");
    let _ = writeln!(
        s,
        "Generated by `cargo xtask reproduce-paper{}` with {} seeds per sample on the hand-made layouts and {} seeds per sample on each generated layout{}{}. Wall time of the whole reproduction: {:.1} s. \
         {} plans were checked by the model's checker; {} had a violation.\n",
        if opts.quick { " --quick" } else { "" },
        opts.seeds,
        p.layout_seeds,
        if opts.quick {
            " (quick mode: 4 ants, 10 iterations — not the paper's configuration)"
        } else {
            " (Table 1 parameters)"
        },
        opts.commit
            .as_ref()
            .map_or(String::new(), |c| format!(", commit `{c}`")),
        seconds,
        ctx.checked,
        ctx.violated,
    );
    let _ = writeln!(
        s,
        "Node positions of the paper's figures are not published: the two scenarios use our own layouts \
         (`docs/scenarios.md`) with the periods of Tables 2 and 5, so absolute costs cannot match; the claims are \
         comparisons, judged over seeds with a two-sided Mann–Whitney U test (p < 0.05 and the median in the claimed direction). \
         Every claim is judged under both pheromone readings of `model.md`: `shared` (one τ on the edges of G, the literal \
         reading of (19)–(21) and the default) and `per-uav` (one layer per UAV). On the hand-made layouts, {} claims hold.\n",
        holds.join(", ")
    );
    let _ = writeln!(
        s,
        "Besides the hand-made layout, each claim is judged on {} generated layout pairs, drawn from the seeds {} \
         (fixed before any result was seen; `omaco_repro::generate::relaid`): the complete instance with its 10 nodes \
         placed uniformly at random inside the bounding box of the hand-made layout, the incomplete instance with its \
         edge list kept, its 15 nodes placed the same way and the edge lengths taken from the new positions; periods, \
         starts, fleet, horizon and costs unchanged. Claims 1 and 1b need both instances of a pair; the others use the \
         complete one. Each generated layout is judged with {} seeds per sample (fewer than the hand-made layouts' {}, \
         to keep the run within minutes), and the same test. The layouts are listed at the end of this section and \
         written to `layouts/*.toml` beside this report.\n",
        LAYOUT_SEEDS.len(),
        LAYOUT_SEEDS
            .iter()
            .map(u64::to_string)
            .collect::<Vec<_>>()
            .join(", "),
        p.layout_seeds,
        opts.seeds,
    );
    let _ = writeln!(s, "## The claims\n\n{}", p.claims.to_markdown());
    for (r, c) in p.readings {
        let _ = writeln!(
            s,
            "### In detail: the {} reading, hand-made layouts\n\n{}",
            r.as_str(),
            c.table.to_markdown()
        );
    }
    if let Some((_, c)) = p.readings.iter().find(|(r, _)| *r == Pheromone::PerUav) {
        let _ = writeln!(s, "{}", claim_notes(c));
    }
    let _ = writeln!(
        s,
        "### The generated layouts\n\n{}",
        p.layouts.list.to_markdown()
    );
    let _ = writeln!(
        s,
        "## Table 3: visits and mean actual period per node (paper-complete-10)\n\nmean ± sd [min, max] over seeds; the paper's single run beside.\n\n{}",
        p.t3.to_markdown()
    );
    let _ = writeln!(
        s,
        "## Table 4: convergence and cost (paper-complete-10)\n\nShared pheromone (the default):\n\n{}\nOne pheromone layer per UAV:\n\n{}",
        p.t4.to_markdown(),
        p.t4_per_uav.to_markdown()
    );
    let _ = writeln!(
        s,
        "Tables 1, 2 and 5 (parameters and periods, read back from the configuration) are in `tables/`.\n"
    );
    let _ = writeln!(
        s,
        "## Figures\n\nEach figure shows the median run (by J) of its sample: OMACO seed {}, ACO seed {} on the complete graph, OMACO seed {} on the incomplete graph.\n",
        p.medians[0], p.medians[1], p.medians[2]
    );
    for (f, what) in [
        (
            "fig3",
            "Fig. 3: the complete graph after discretisation (task nodes red, virtual nodes green, edges blue)",
        ),
        ("fig4", "Fig. 4: OMACO paths"),
        (
            "fig5",
            "Fig. 5: OMACO actual periods against the expected ones",
        ),
        ("fig6", "Fig. 6: ACO paths"),
        ("fig7", "Fig. 7: ACO actual periods"),
        ("fig8", "Fig. 8: best J per iteration"),
        ("fig9", "Fig. 9: the incomplete graph"),
        ("fig10", "Fig. 10: OMACO paths on the incomplete graph"),
        (
            "fig11",
            "Fig. 11: OMACO actual periods on the incomplete graph",
        ),
    ] {
        let _ = writeln!(s, "### {what}\n\n![{what}](figures/{f}.png)\n");
    }
    let _ = writeln!(
        s,
        "## Beyond the paper\n\n### Ablation: each part of OMACO switched off in turn (same seeds)\n\n{}\n![ablation]({})\n",
        p.ablation.table.to_markdown(),
        p.ablation.figure
    );
    let _ = writeln!(
        s,
        "### Sensitivity to w\n\n{}\n![w]({})\n",
        p.sens[0].table.to_markdown(),
        p.sens[0].figure
    );
    let _ = writeln!(
        s,
        "### Sensitivity to the number of UAVs (shared base)\n\n{}\n![uavs]({})\n",
        p.sens[1].table.to_markdown(),
        p.sens[1].figure
    );
    let _ = writeln!(
        s,
        "### Every planner on the paper scenarios and the patrolling_sim maps\n\nMaps are scaled to a mean edge of {MAP_MEAN_EDGE} m, with automatic periods, 3 UAVs, K = 500.\n\n{}\n![planners]({})\n",
        p.planners.table.to_markdown(),
        p.planners.figure
    );
    let _ = writeln!(s, "### The frequency–privacy front\n\nSee `privacy.md`.\n");
    for f in p.front {
        let _ = writeln!(s, "{}\n![front]({})\n", f.table.to_markdown(), f.figure);
    }
    s
}

/// Hand-written readings of the claims that failed in the published 30-seed run, one per
/// claim number; each is shown only when its claim fails.
const CLAIM_NOTES: &[(&str, &str)] = &[
    ("1", include_str!("notes/claim1.md")),
    ("1b", include_str!("notes/claim1b.md")),
    ("5", include_str!("notes/claim5.md")),
    ("6", include_str!("notes/claim6.md")),
    ("7", include_str!("notes/claim7.md")),
];

/// What the layout choice means for the claims (`notes/layout.md`), always shown.
const LAYOUT_NOTE: &str = include_str!("notes/layout.md");

/// The hand-written reading of the privacy front (`notes/privacy-reading.md`).
const PRIVACY_READING: &str = include_str!("notes/privacy-reading.md");

fn claim_notes(c: &Claims) -> String {
    let mut s = String::new();
    let failing: Vec<&(String, String, Verdict)> = c
        .verdicts
        .iter()
        .filter(|v| v.2 != Verdict::Holds)
        .collect();
    if failing.is_empty() {
        s.push_str("Every claim holds over the seeds.\n\n");
    } else {
        s.push_str(
            "### Claims that do not hold under the per-uav reading, and our reading of why\n\n",
        );
        s.push_str(
            "The verdicts above are computed; the readings below were written by hand about \
             the earlier published 30-seed run, which used the per-uav reading, and appear only \
             for a claim that fails under that reading here.\n\n",
        );
        for (number, claim, verdict) in failing {
            let _ = write!(s, "- **{claim}** ({}). ", verdict.text());
            match (verdict, CLAIM_NOTES.iter().find(|(k, _)| k == number)) {
                (Verdict::Inconclusive, _) => s.push_str(
                    "Too few seeds for the rank test; run with more seeds (the default is 30).\n",
                ),
                (_, Some((_, note))) => {
                    s.push_str(&note.split_whitespace().collect::<Vec<_>>().join(" "));
                    s.push('\n');
                }
                (_, None) => s.push_str("No reading has been written for this outcome.\n"),
            }
        }
        s.push('\n');
    }
    s.push_str(LAYOUT_NOTE);
    s
}

fn privacy_doc(opts: &Options, front: &[Study]) -> String {
    let mut s = String::from("# Frequency against privacy\n\n");
    let _ = writeln!(
        s,
        "Every planner, and OMACO with w in {{0.2, 0.4, 0.6, 0.8}}, on both paper scenarios, {} seeds each{}. \
         x: the worst normalised period (max over nodes of the longest revisit interval, the open tail included, over T_i; \
         at most 1 meets every bound). y: the measured success rate of the intruder of `docs/metrics.md` that needs \
         τ = 0.5 T_i alone at a node, learns on the first half of the horizon and attacks on the second.\n",
        opts.seeds,
        opts.commit
            .as_ref()
            .map_or(String::new(), |c| format!(" (commit `{c}`)"))
    );
    for f in front {
        let _ = writeln!(s, "{}\n![front]({})\n", f.table.to_markdown(), f.figure);
    }
    s.push_str(PRIVACY_READING);
    s
}
