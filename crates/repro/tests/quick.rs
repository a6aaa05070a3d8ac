//! `cargo xtask reproduce-paper --quick` end to end: one run of the quick mode (2 seeds),
//! then every output checked against its layout (`reproduce.rs`), the figures decoded, and
//! every row of `runs.csv` and every cell of Table 3 recomputed from the plan files.
//!
//! The checks collect their failures and report them together, so one broken output does
//! not hide the others.

use std::collections::{BTreeMap, BTreeSet};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

use omaco_model::planfile::PlanFile;
use omaco_repro::figures::{HEIGHT, WIDTH};
use omaco_repro::reproduce::{Options, Summary2, reproduce};

const SEEDS: u64 = 2;
/// Seeds on each generated layout.
const LAYOUT_SEEDS: u64 = 1;
/// The pheromone readings and the suffix of their plan files.
const READINGS: [(&str, &str); 2] = [("shared", ""), ("per-uav", "-per-uav")];
const SCENARIOS: [&str; 2] = ["paper-complete-10", "paper-incomplete-15"];
const MAIN_PLANNERS: [&str; 2] = ["omaco", "aco"];

const TABLES: &[&str] = &[
    "table1",
    "table2",
    "table3",
    "table4",
    "table5",
    "table4-per-uav",
    "claims",
    "claims-shared",
    "claims-per-uav",
    "layouts",
    "ablation",
    "sensitivity-w",
    "sensitivity-uavs",
    "planners",
    "privacy-front-paper-complete-10",
    "privacy-front-paper-incomplete-15",
];

/// Each figure's stem and a piece of its title that the SVG must contain.
const FIGURES: &[(&str, &str)] = &[
    ("fig3", "Fig. 3: complete graph"),
    ("fig4", "Fig. 4: OMACO paths"),
    ("fig5", "Fig. 5: OMACO actual periods"),
    ("fig6", "Fig. 6: ACO paths"),
    ("fig7", "Fig. 7: ACO actual periods"),
    ("fig8", "Fig. 8: best J per iteration"),
    ("fig9", "Fig. 9: incomplete graph"),
    ("fig10", "Fig. 10: OMACO paths, incomplete graph"),
    ("fig11", "Fig. 11: OMACO actual periods, incomplete graph"),
    ("ablation", "Ablation of OMACO"),
    ("sensitivity-w", "against weight w"),
    ("sensitivity-uavs", "against number of UAVs M"),
    ("planners", "Every planner on paper-complete-10"),
    (
        "privacy-front-paper-complete-10",
        "Frequency against privacy, paper-complete-10",
    ),
    (
        "privacy-front-paper-incomplete-15",
        "Frequency against privacy, paper-incomplete-15",
    ),
];

/// Failures, collected rather than panicking at the first.
#[derive(Debug, Default)]
struct Failures(Vec<String>);

impl Failures {
    fn ensure(&mut self, ok: bool, what: impl FnOnce() -> String) {
        if !ok {
            self.0.push(what());
        }
    }

    fn fail(&mut self, what: String) {
        self.0.push(what);
    }
}

/// RFC 4180 fields: quoted fields may hold commas, doubled quotes and newlines.
fn parse_csv(text: &str) -> Vec<Vec<String>> {
    let mut rows = Vec::new();
    let mut row = Vec::new();
    let mut field = String::new();
    let mut quoted = false;
    let mut chars = text.chars().peekable();
    while let Some(c) = chars.next() {
        match (quoted, c) {
            (true, '"') if chars.peek() == Some(&'"') => {
                chars.next();
                field.push('"');
            }
            (true, '"') => quoted = false,
            (true, c) => field.push(c),
            (false, '"') if field.is_empty() => quoted = true,
            (false, ',') => row.push(std::mem::take(&mut field)),
            (false, '\n') => {
                row.push(std::mem::take(&mut field));
                rows.push(std::mem::take(&mut row));
            }
            (false, c) => field.push(c),
        }
    }
    assert!(!quoted, "CSV ends inside a quoted field");
    if !field.is_empty() || !row.is_empty() {
        row.push(field);
        rows.push(row);
    }
    rows
}

/// A CSV as a header and rows keyed by column name.
struct Csv {
    headers: Vec<String>,
    rows: Vec<Vec<String>>,
}

impl Csv {
    fn read(path: &Path) -> Csv {
        let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{path:?}: {e}"));
        let mut rows = parse_csv(&text);
        assert!(!rows.is_empty(), "{path:?} has no header");
        let headers = rows.remove(0);
        for (i, r) in rows.iter().enumerate() {
            assert_eq!(
                r.len(),
                headers.len(),
                "{path:?} row {}: {} fields, header has {}",
                i + 2,
                r.len(),
                headers.len()
            );
        }
        Csv { headers, rows }
    }

    fn col(&self, name: &str) -> usize {
        self.headers
            .iter()
            .position(|h| h == name)
            .unwrap_or_else(|| panic!("no column {name:?} in {:?}", self.headers))
    }
}

fn close(a: f64, b: f64) -> bool {
    a == b || (a - b).abs() <= 1e-12 * a.abs().max(b.abs())
}

fn expected_files(out: &Path) -> Vec<PathBuf> {
    let mut v = vec![
        out.join("REPORT.md"),
        out.join("privacy.md"),
        out.join("runs.csv"),
    ];
    for t in TABLES {
        for ext in ["csv", "md"] {
            v.push(out.join("tables").join(format!("{t}.{ext}")));
        }
    }
    for (f, _) in FIGURES {
        for ext in ["svg", "png"] {
            v.push(out.join("figures").join(format!("{f}.{ext}")));
        }
    }
    for s in SCENARIOS {
        for p in MAIN_PLANNERS {
            for (_, suffix) in READINGS {
                for seed in 1..=SEEDS {
                    v.push(out.join(format!("plans/{s}/{p}{suffix}-seed-{seed}.json")));
                }
            }
        }
        for seed in omaco_repro::generate::LAYOUT_SEEDS {
            v.push(out.join(format!("layouts/{s}-layout-{seed}.toml")));
        }
    }
    v
}

fn walk(dir: &Path, out: &mut Vec<PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            walk(&p, out);
        } else {
            out.push(p);
        }
    }
}

/// 1: every expected file exists and is non-empty; the summary lists exactly what is on
/// disk.
fn check_files(out: &Path, summary: &Summary2, f: &mut Failures) {
    for p in expected_files(out) {
        match std::fs::metadata(&p) {
            Ok(m) => f.ensure(m.is_file() && m.len() > 0, || format!("{p:?} is empty")),
            Err(e) => f.fail(format!("{p:?} is missing: {e}")),
        }
    }
    let listed: BTreeSet<PathBuf> = summary.files.iter().cloned().collect();
    f.ensure(listed.len() == summary.files.len(), || {
        "summary.files lists a file twice".into()
    });
    for p in &summary.files {
        f.ensure(p.is_file(), || {
            format!("summary lists {p:?}, which is missing")
        });
    }
    for p in expected_files(out) {
        f.ensure(listed.contains(&p), || {
            format!("summary.files does not list {p:?}")
        });
    }
    let mut on_disk = Vec::new();
    walk(out, &mut on_disk);
    for p in on_disk {
        f.ensure(listed.contains(&p), || {
            format!("{p:?} was written but summary.files does not list it")
        });
    }
    f.ensure(summary.report == out.join("REPORT.md"), || {
        format!("summary.report is {:?}", summary.report)
    });
}

/// 2: every PNG decodes at WIDTH x HEIGHT and is not flat; every SVG carries its title.
fn check_figures(out: &Path, f: &mut Failures) {
    for (stem, title) in FIGURES {
        let png_path = out.join("figures").join(format!("{stem}.png"));
        let svg_path = out.join("figures").join(format!("{stem}.svg"));
        match std::fs::read(&png_path) {
            Err(e) => f.fail(format!("{png_path:?}: {e}")),
            Ok(bytes) => match png::Decoder::new(std::io::Cursor::new(bytes)).read_info() {
                Err(e) => f.fail(format!("{png_path:?} does not decode: {e}")),
                Ok(mut reader) => {
                    let mut buf = vec![0; reader.output_buffer_size()];
                    match reader.next_frame(&mut buf) {
                        Err(e) => f.fail(format!("{png_path:?} frame: {e}")),
                        Ok(info) => {
                            f.ensure((info.width, info.height) == (WIDTH, HEIGHT), || {
                                format!(
                                    "{png_path:?} is {}x{}, not {WIDTH}x{HEIGHT}",
                                    info.width, info.height
                                )
                            });
                            let bpp = info.color_type.samples() * info.bit_depth as usize / 8;
                            let px = &buf[..info.buffer_size()];
                            let first = &px[..bpp.max(1)];
                            let other = px.chunks(bpp.max(1)).filter(|p| p != &first).count();
                            // Text, axes and marks: thousands of pixels off the background.
                            f.ensure(other > 1000, || {
                                format!("{png_path:?} is nearly flat: {other} pixels differ")
                            });
                        }
                    }
                }
            },
        }
        match std::fs::read_to_string(&svg_path) {
            Err(e) => f.fail(format!("{svg_path:?}: {e}")),
            Ok(svg) => {
                let head = svg.trim_start();
                f.ensure(
                    head.starts_with("<svg") || head.starts_with("<?xml"),
                    || {
                        format!(
                            "{svg_path:?} starts with {:?}",
                            head.chars().take(40).collect::<String>()
                        )
                    },
                );
                f.ensure(svg.contains(title), || {
                    format!("{svg_path:?} lacks its title {title:?}")
                });
                f.ensure(svg.trim_end().ends_with("</svg>"), || {
                    format!("{svg_path:?} does not end with </svg>")
                });
            }
        }
    }
}

/// 3: every row of runs.csv against the plan file it names. Returns the plan files read,
/// by their path relative to `out`.
fn check_runs(out: &Path, f: &mut Failures) -> BTreeMap<String, PlanFile> {
    let csv = Csv::read(&out.join("runs.csv"));
    let c = |n: &str| csv.col(n);
    let (scenario, planner, seed, plan_col) = (c("scenario"), c("planner"), c("seed"), c("plan"));
    let (pheromone, best_it, first_j) =
        (c("pheromone"), c("best_iteration"), c("j_first_iteration"));
    let (j1, j2, j, h) = (c("j1"), c("j2"), c("j"), c("min_entropy"));
    let (viol, visits) = (c("violations"), c("mean_visits"));
    f.ensure(
        csv.rows.len() == SCENARIOS.len() * MAIN_PLANNERS.len() * READINGS.len() * SEEDS as usize,
        || format!("runs.csv has {} rows", csv.rows.len()),
    );
    let mut plans = BTreeMap::new();
    let mut keys = BTreeSet::new();
    for (i, row) in csv.rows.iter().enumerate() {
        let line = i + 2;
        let rel = &row[plan_col];
        let path = out.join(rel);
        let file = match PlanFile::read(&path) {
            Ok(p) => p,
            Err(e) => {
                f.fail(format!("runs.csv:{line}: plan {rel}: {e}"));
                continue;
            }
        };
        keys.insert((
            row[scenario].clone(),
            row[planner].clone(),
            row[pheromone].clone(),
            row[seed].clone(),
        ));
        let suffix = READINGS
            .iter()
            .find(|r| r.0 == row[pheromone])
            .map_or("?", |r| r.1);
        let expect_rel = format!(
            "plans/{}/{}{suffix}-seed-{}.json",
            row[scenario], row[planner], row[seed]
        );
        f.ensure(
            file.planner.params.get("layout").and_then(|v| v.as_str()) == Some(&row[pheromone]),
            || {
                format!(
                    "runs.csv:{line}: pheromone {} but {rel} has layout {:?}",
                    row[pheromone],
                    file.planner.params.get("layout")
                )
            },
        );
        // The history in the file is the one the row reports.
        match &file.history {
            None => f.fail(format!("{rel} has no history")),
            Some(h) => {
                f.ensure(h.best_iteration.to_string() == row[best_it], || {
                    format!(
                        "runs.csv:{line}: best_iteration {} but {rel} says {}",
                        row[best_it], h.best_iteration
                    )
                });
                let want = h.first_iteration_j.unwrap_or(f64::INFINITY);
                f.ensure(
                    row[first_j].parse::<f64>().is_ok_and(|x| close(x, want)),
                    || {
                        format!(
                            "runs.csv:{line}: j_first_iteration {} but {rel} says {want}",
                            row[first_j]
                        )
                    },
                );
            }
        }
        f.ensure(rel == &expect_rel, || {
            format!("runs.csv:{line}: plan {rel}, expected {expect_rel}")
        });
        f.ensure(file.scenario == row[scenario], || {
            format!(
                "runs.csv:{line}: scenario {} but {rel} says {}",
                row[scenario], file.scenario
            )
        });
        f.ensure(file.planner.name == row[planner], || {
            format!(
                "runs.csv:{line}: planner {} but {rel} says {}",
                row[planner], file.planner.name
            )
        });
        f.ensure(file.planner.seed.to_string() == row[seed], || {
            format!(
                "runs.csv:{line}: seed {} but {rel} says {}",
                row[seed], file.planner.seed
            )
        });
        let m = &file.metrics;
        let mut num = |col: usize, name: &str, claim: Option<f64>| {
            let cell = &row[col];
            match cell.parse::<f64>() {
                Err(e) => f.fail(format!("runs.csv:{line}: {name} {cell:?}: {e}")),
                Ok(x) => {
                    // The file writes +infinity as null.
                    let want = claim.unwrap_or(f64::INFINITY);
                    f.ensure(close(x, want), || {
                        format!("runs.csv:{line}: {name} = {cell} but {rel} says {claim:?}")
                    });
                }
            }
        };
        num(j1, "j1", Some(m.j1));
        num(j2, "j2", m.j2);
        num(j, "j", m.j);
        num(h, "min_entropy", Some(m.min_entropy));
        let mean = m.per_node.iter().map(|n| f64::from(n.visits)).sum::<f64>()
            / m.per_node.len().max(1) as f64;
        num(visits, "mean_visits", Some(mean));
        f.ensure(row[viol] == m.violation_count().to_string(), || {
            format!(
                "runs.csv:{line}: violations {} but {rel} counts {}",
                row[viol],
                m.violation_count()
            )
        });
        // The file alone: its claims hold and its plan is feasible.
        match file.instance(rel) {
            Err(e) => f.fail(format!("{rel}: {e}")),
            Ok(inst) => {
                let mism = file.mismatches(&inst);
                f.ensure(mism.is_empty(), || format!("{rel}: {mism:?}"));
                let report = omaco_model::check(&inst, &file.plan());
                f.ensure(report.violations.is_empty(), || {
                    format!(
                        "{rel}: {} violations (forced moves {}): {:?}",
                        report.violations.len(),
                        m.forced_moves,
                        report.violations
                    )
                });
                f.ensure(m.violations.is_empty(), || {
                    format!("{rel} lists violations {:?}", m.violations)
                });
            }
        }
        plans.insert(rel.clone(), file);
    }
    f.ensure(keys.len() == csv.rows.len(), || {
        "runs.csv repeats a (scenario, planner, pheromone, seed)".into()
    });
    // Every plan file has its row.
    let mut on_disk = Vec::new();
    walk(&out.join("plans"), &mut on_disk);
    for p in on_disk {
        let rel = p
            .strip_prefix(out)
            .unwrap()
            .to_string_lossy()
            .replace('\\', "/");
        f.ensure(plans.contains_key(&rel), || {
            format!("{rel} has no row in runs.csv")
        });
    }
    plans
}

/// 4: Table 3's visit cells start with the mean over the plan files, one decimal.
fn check_table3(out: &Path, plans: &BTreeMap<String, PlanFile>, f: &mut Failures) {
    let csv = Csv::read(&out.join("tables/table3.csv"));
    let (om, ac) = (csv.col("visits OMACO"), csv.col("visits ACO"));
    let scenario = "paper-complete-10";
    let of = |planner: &str| {
        let mut v: Vec<&PlanFile> = plans
            .values()
            .filter(|p| {
                p.scenario == scenario
                    && p.planner.name == planner
                    && p.planner.params.get("layout").and_then(|v| v.as_str()) == Some("shared")
            })
            .collect();
        v.sort_by_key(|p| p.planner.seed);
        v
    };
    let (po, pa) = (of("omaco"), of("aco"));
    f.ensure(
        po.len() == SEEDS as usize && pa.len() == SEEDS as usize,
        || {
            format!(
                "{} OMACO and {} ACO plans of {scenario}",
                po.len(),
                pa.len()
            )
        },
    );
    let Some(first) = po.first() else { return };
    let labels: Vec<&str> = first
        .nodes
        .iter()
        .filter(|n| n.period.is_some())
        .map(|n| n.label.as_str())
        .collect();
    let node_rows: Vec<&Vec<String>> = csv.rows.iter().filter(|r| r[0] != "average").collect();
    f.ensure(node_rows.len() == labels.len(), || {
        format!(
            "table3 has {} node rows, {scenario} has {} task nodes",
            node_rows.len(),
            labels.len()
        )
    });
    f.ensure(csv.rows.last().is_some_and(|r| r[0] == "average"), || {
        "table3's last row is not the average".into()
    });
    let mean = |ps: &[&PlanFile], i: usize| {
        ps.iter()
            .map(|p| f64::from(p.metrics.per_node[i].visits))
            .sum::<f64>()
            / ps.len() as f64
    };
    for (i, row) in node_rows.iter().enumerate() {
        f.ensure(labels.get(i) == Some(&row[0].as_str()), || {
            format!(
                "table3 row {}: node {:?}, expected {:?}",
                i + 1,
                row[0],
                labels.get(i)
            )
        });
        for (col, ps, name) in [(om, &po, "OMACO"), (ac, &pa, "ACO")] {
            let want = format!("{:.1} ± ", mean(ps, i));
            f.ensure(row[col].starts_with(&want), || {
                format!(
                    "table3 node {}: visits {name} {:?}, plan files give mean {want:?}",
                    row[0], row[col]
                )
            });
        }
    }
}

/// 5: the report's claims, figures and wall time.
fn check_report(out: &Path, f: &mut Failures) {
    let report = std::fs::read_to_string(out.join("REPORT.md")).unwrap_or_default();
    for k in 1..=7 {
        f.ensure(report.contains(&format!("| {k}. ")), || {
            format!("REPORT.md does not state claim {k}")
        });
    }
    // Each claim under both readings, with its count over the generated layouts, and the
    // layouts listed.
    let claims = Csv::read(&out.join("tables/claims.csv"));
    for (r, _) in READINGS {
        let col = claims.col(&format!("{r}: generated layouts"));
        claims.col(&format!("{r}: {SEEDS} seeds, hand-made layouts"));
        for row in &claims.rows {
            let cell = &row[col];
            let n = cell
                .strip_prefix("holds on ")
                .and_then(|c| c.split(" of 10 layouts").next())
                .and_then(|c| c.parse::<usize>().ok());
            f.ensure(n.is_some_and(|n| n <= 10), || {
                format!("claims.csv: {r} layouts cell {cell:?}")
            });
        }
        f.ensure(
            report.contains(&format!("### In detail: the {r} reading")),
            || format!("REPORT.md has no detail for the {r} reading"),
        );
    }
    f.ensure(claims.rows.len() == 8, || {
        format!("claims.csv has {} rows, not 8", claims.rows.len())
    });
    for seed in omaco_repro::generate::LAYOUT_SEEDS {
        f.ensure(
            report.contains(&format!("| paper-complete-10-layout-{seed} | {seed} |")),
            || format!("REPORT.md does not list layout {seed}"),
        );
    }
    for n in 3..=11 {
        f.ensure(report.contains(&format!("](figures/fig{n}.png)")), || {
            format!("REPORT.md does not embed figures/fig{n}.png")
        });
    }
    f.ensure(report.contains("Wall time"), || {
        "REPORT.md states no wall time".into()
    });
    f.ensure(report.contains("--quick"), || {
        "REPORT.md does not say it was made in quick mode".into()
    });
    let privacy = std::fs::read_to_string(out.join("privacy.md")).unwrap_or_default();
    for s in SCENARIOS {
        f.ensure(
            privacy.contains(&format!("(figures/privacy-front-{s}.png)")),
            || format!("privacy.md does not embed the front of {s}"),
        );
    }
}

#[test]
fn quick_reproduction_writes_consistent_outputs() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let start = Instant::now();
    let summary = reproduce(
        &Options {
            out: out.clone(),
            seeds: SEEDS as usize,
            quick: true,
            commit: None,
            layout_seeds: LAYOUT_SEEDS as usize,
        },
        &mut |_| {},
    )
    .expect("quick reproduction");
    let ran = start.elapsed();

    let mut f = Failures::default();
    check_files(&out, &summary, &mut f);
    check_figures(&out, &mut f);
    let plans = check_runs(&out, &mut f);
    check_table3(&out, &plans, &mut f);
    check_report(&out, &mut f);

    // 6: every plan the reproduction made was checked, and the report says how many broke
    // a constraint. The main OMACO and ACO plans (plans/) are feasible (checked above).
    // The planner comparison on the patrolling_sim maps does produce violations: (2) only
    // in plans with forced moves, and coverage (3), a matter of plan quality, also without
    // (`docs/planners.md`); they are counted, not asserted away.
    let n = omaco_solver::names().len();
    // main runs under both readings, ablation (7 variants), sensitivity (4 + 4), planners
    // (2 paper scenarios and 4 maps), fronts (2 scenarios, every planner but OMACO plus
    // OMACO at 4 weights); then the generated layouts: 10 pairs, both readings, OMACO and
    // ACO on both scenarios.
    let planner_plans = 6 * n * SEEDS as usize;
    let per_seed = 8 + 7 + 8 + 6 * n + 2 * (n - 1 + 4);
    let layouts = omaco_repro::generate::LAYOUT_SEEDS.len() * 2 * 4 * LAYOUT_SEEDS as usize;
    f.ensure(
        summary.plans_checked == per_seed * SEEDS as usize + layouts,
        || {
            format!(
                "{} plans checked, expected {per_seed} per seed and {layouts} on the layouts",
                summary.plans_checked
            )
        },
    );
    // The planner comparison's table counts its violating plans; the total counts those
    // and at most every plan outside the comparison.
    let table = Csv::read(&out.join("tables/planners.csv"));
    let col = table.col("plans with a violation");
    let in_table: usize = table
        .rows
        .iter()
        .map(|r| r[col].parse::<usize>().unwrap_or(usize::MAX / 1024))
        .sum();
    f.ensure(
        in_table <= summary.plans_with_violations
            && summary.plans_with_violations <= in_table + (summary.plans_checked - planner_plans),
        || {
            format!(
                "{} violating plans in all, {in_table} in the planner table alone",
                summary.plans_with_violations
            )
        },
    );
    let report = std::fs::read_to_string(&summary.report).unwrap_or_default();
    let stated = format!(
        "{} plans were checked by the model's checker; {} had a violation.",
        summary.plans_checked, summary.plans_with_violations
    );
    f.ensure(report.contains(&stated), || {
        format!("REPORT.md does not state {stated:?}")
    });

    let mut msg = String::new();
    for (i, e) in f.0.iter().enumerate() {
        let _ = writeln!(msg, "{}. {e}", i + 1);
    }
    assert!(
        f.0.is_empty(),
        "quick reproduction ({:.1} s): {} failures\n{msg}",
        ran.as_secs_f64(),
        f.0.len()
    );
}
