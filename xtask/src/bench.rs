//! `cargo xtask bench`: the performance targets of the project, measured, in one table,
//! written to `docs/performance.md` with the machine it ran on.
//!
//! Wall times come from repeated runs (median, min–max). The scale case runs in a child
//! process so that its peak resident memory (VmHWM, what getrusage's ru_maxrss reports)
//! is its own.

use std::fmt::Write as _;
use std::path::Path;
use std::time::Instant;

use anyhow::{Context, Result, bail};
use omaco_model::{Problem, Scenario};
use omaco_repro::generate::{Kind, Spec, generate};
use omaco_solver::{Colony, ColonyConfig, ColonyParams, Planner, Silent};

fn pool(threads: usize) -> rayon::ThreadPool {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .expect("a thread pool")
}

/// Milliseconds of `runs` calls of `f`, sorted.
fn time_ms(runs: usize, mut f: impl FnMut(usize)) -> Vec<f64> {
    let mut v: Vec<f64> = (0..runs)
        .map(|i| {
            let t = Instant::now();
            f(i);
            t.elapsed().as_secs_f64() * 1e3
        })
        .collect();
    v.sort_by(f64::total_cmp);
    v
}

/// Milliseconds of `runs` calls each of `a` and `b`, interleaved (a b a b ...), each
/// sorted: the two see the same state of a machine whose speed drifts (on the 2-core CI
/// kind it swung by half within minutes), which two series run one after the other do
/// not, and a ratio of their medians needs.
fn time_ms_pair(
    runs: usize,
    mut a: impl FnMut(usize),
    mut b: impl FnMut(usize),
) -> (Vec<f64>, Vec<f64>) {
    let (mut ta, mut tb) = (Vec::with_capacity(runs), Vec::with_capacity(runs));
    for i in 0..runs {
        let t = Instant::now();
        a(i);
        ta.push(t.elapsed().as_secs_f64() * 1e3);
        let t = Instant::now();
        b(i);
        tb.push(t.elapsed().as_secs_f64() * 1e3);
    }
    ta.sort_by(f64::total_cmp);
    tb.sort_by(f64::total_cmp);
    (ta, tb)
}

fn median(v: &[f64]) -> f64 {
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

struct Row {
    figure: String,
    target: String,
    measured: String,
    spread: String,
    /// `None` for a figure without a target.
    pass: Option<bool>,
}

fn omaco(params: ColonyParams) -> Colony {
    Colony::new(ColonyConfig::omaco().with_params(params))
}

/// Least-squares slope of log(y) on log(x).
fn slope(points: &[(f64, f64)]) -> f64 {
    let n = points.len() as f64;
    let (lx, ly): (Vec<f64>, Vec<f64>) = points.iter().map(|&(x, y)| (x.ln(), y.ln())).unzip();
    let (mx, my) = (lx.iter().sum::<f64>() / n, ly.iter().sum::<f64>() / n);
    let cov: f64 = lx.iter().zip(&ly).map(|(x, y)| (x - mx) * (y - my)).sum();
    let var: f64 = lx.iter().map(|x| (x - mx).powi(2)).sum();
    cov / var
}

pub fn run(root: &Path, args: &[String]) -> Result<()> {
    let mut quick = false;
    let mut write_doc = true;
    for a in args {
        match a.as_str() {
            "--quick" => quick = true,
            "--no-doc" => write_doc = false,
            other => bail!("unknown flag {other:?} for bench"),
        }
    }
    let reps = if quick { 3 } else { 11 };
    // The Table 1 runs, in process and in the binary, and the whole process: short, so
    // more of them (a median of 31 moves less with a passing disturbance than one of 11).
    let table1_reps = if quick { 3 } else { 31 };
    let scenario = Scenario::builtin("paper-complete-10").context("built-in scenario")?;
    let problem = scenario.problem()?;
    let table1 = ColonyParams::from_table(&scenario.solver);
    let planner = omaco(table1);
    let mut rows = Vec::new();
    let started = Instant::now();

    eprintln!(
        "bench: paper-complete-10, Table 1 (Z {}, N_c {}, K {}, M {})",
        table1.ants,
        table1.iterations,
        problem.instance.horizon,
        problem.instance.uav_count()
    );
    let one = pool(1);
    let two = pool(2);
    // A run on each pool first, untimed: a new pool's threads take a while to start (the
    // first two-thread runs of a process were seen at one-thread speed), and the first
    // run pays the page faults of its buffers.
    one.install(|| planner.plan(&problem, 1, &mut Silent).unwrap());
    two.install(|| planner.plan(&problem, 1, &mut Silent).unwrap());
    // One and two threads interleaved, seed by seed (a run takes tens of milliseconds: many are cheap).
    let (t1, t2) = time_ms_pair(
        table1_reps,
        |i| {
            one.install(|| planner.plan(&problem, i as u64 + 1, &mut Silent).unwrap());
        },
        |i| {
            two.install(|| planner.plan(&problem, i as u64 + 1, &mut Silent).unwrap());
        },
    );
    let m1 = median(&t1);
    rows.push(Row {
        figure: "full Table 1 OMACO run, 1 thread".into(),
        target: "< 20 ms".into(),
        measured: format!("{m1:.1} ms"),
        spread: format!("{:.1}–{:.1} ms", t1[0], t1[t1.len() - 1]),
        pass: Some(m1 < 20.0),
    });
    let m2 = median(&t2);
    rows.push(Row {
        figure: "same, 2 threads: speed-up".into(),
        target: "≥ 1.7×".into(),
        measured: format!("{:.2}× ({m2:.1} ms)", m1 / m2),
        spread: format!("{:.1}–{:.1} ms", t2[0], t2[t2.len() - 1]),
        pass: Some(m1 / m2 >= 1.7),
    });
    let constructions = table1.ants * table1.iterations;
    let random =
        omaco_solver::planners::with_rollouts("random", constructions).context("random planner")?;
    let tr = time_ms(reps, |i| {
        one.install(|| random.plan(&problem, i as u64 + 1, &mut Silent).unwrap());
    });
    let mr = median(&tr);
    rows.push(Row {
        figure: format!("OMACO / random planner, {constructions} constructions each, 1 thread"),
        target: "≤ 3×".into(),
        measured: format!("{:.2}× (random {mr:.1} ms)", m1 / mr),
        spread: format!("{:.1}–{:.1} ms", tr[0], tr[tr.len() - 1]),
        pass: Some(m1 / mr <= 3.0),
    });

    eprintln!("bench: the whole process, omaco solve");
    whole_process(root, table1_reps, &mut rows)?;

    let cases: &[ScaleCase] = if quick {
        &[
            (300, 15, 10_000, 4, 5, "omaco", 1.5, 1024.0),
            (300, 15, 10_000, 4, 5, "omaco-ls", f64::NAN, f64::NAN),
        ]
    } else {
        &[
            (1000, 50, 50_000, 8, 20, "omaco", 1.5, 1024.0),
            (10_000, 200, 100_000, 8, 20, "omaco", 10.0, 2048.0),
            (1000, 50, 50_000, 8, 20, "omaco-ls", f64::NAN, f64::NAN),
        ]
    };
    for &(n, m, k, z, nc, planner, time_target, mem_target) in cases {
        eprintln!("bench: scale case {n} x {m} x {k} ({planner}) in a child process");
        let exe = std::env::current_exe()?;
        let args: Vec<String> = [n, m, k, z, nc]
            .iter()
            .map(|v| v.to_string())
            .chain([planner.to_string()])
            .collect();
        let out = std::process::Command::new(&exe)
            .arg("bench-child")
            .args(&args)
            .output()?;
        if !out.status.success() {
            bail!(
                "scale child failed: {}",
                String::from_utf8_lossy(&out.stderr)
            );
        }
        let text = String::from_utf8(out.stdout)?;
        let mut fields = text.split_whitespace();
        let wall: f64 = fields.next().context("child wall time")?.parse()?;
        let rss_kib: f64 = fields.next().context("child memory")?.parse()?;
        let gen_ms: f64 = fields.next().context("child generation time")?.parse()?;
        let effort = if planner == "omaco" {
            format!("Z {z}, N_c {nc}")
        } else {
            format!("effort {} constructions", z * nc)
        };
        let desc = format!(
            "{planner}, geometric site {n} nodes, {m} UAVs, K {k}, {effort}, 2 threads, one run"
        );
        let target = |t: f64, unit: &str| {
            if t.is_nan() {
                "—".to_string()
            } else {
                format!("< {t} {unit}")
            }
        };
        rows.push(Row {
            figure: format!("{desc}: solve wall time"),
            target: target(time_target, "s"),
            measured: format!("{:.2} s", wall / 1e3),
            spread: format!("(site generated in {:.2} s)", gen_ms / 1e3),
            pass: (!time_target.is_nan()).then_some(wall < time_target * 1e3),
        });
        rows.push(Row {
            figure: format!("{desc}: peak memory"),
            target: if mem_target.is_nan() {
                "—".into()
            } else {
                format!("< {:.0} GiB", mem_target / 1024.0)
            },
            measured: format!("{:.0} MiB", rss_kib / 1024.0),
            spread: "VmHWM of the child from the solve's start".into(),
            pass: (!mem_target.is_nan()).then_some(rss_kib < mem_target * 1024.0),
        });
    }

    eprintln!("bench: scaling series");
    let base = if quick {
        (100usize, 5usize, 1000usize, 2usize)
    } else {
        (200, 10, 5000, 4)
    };
    let iterations = 3;
    let series_reps = if quick { 1 } else { 3 };
    let measure = |n: usize, m: usize, k: usize, z: usize| -> Result<f64> {
        let s = generate(&Spec::new(Kind::Geometric, n, m, k, 1))?;
        let p: Problem = s.problem()?;
        let planner = omaco(ColonyParams {
            ants: z,
            iterations,
            ..table1
        });
        let t = time_ms(series_reps, |i| {
            one.install(|| planner.plan(&p, i as u64 + 1, &mut Silent).unwrap());
        });
        Ok(median(&t))
    };
    let (bn, bm, bk, bz) = base;
    let mut series = Vec::new();
    for (name, xs) in [
        ("K", [bk / 2, bk, bk * 2, bk * 4]),
        ("M", [bm / 2, bm, bm * 2, bm * 4]),
        ("Z", [bz / 2, bz, bz * 2, bz * 4]),
        ("N", [bn / 2, bn, bn * 2, bn * 4]),
    ] {
        let mut pts = Vec::new();
        for &x in &xs {
            let (n, m, k, z) = match name {
                "K" => (bn, bm, x, bz),
                "M" => (bn, x, bk, bz),
                "Z" => (bn, bm, bk, x),
                _ => (x, bm, bk, bz),
            };
            pts.push((x as f64, measure(n, m, k, z)?));
        }
        let s = slope(&pts);
        rows.push(Row {
            figure: format!("time against {name} (log-log slope)"),
            target: "0.9–1.2".into(),
            measured: format!("{s:.2}"),
            spread: pts
                .iter()
                .map(|(x, t)| format!("{x}: {t:.0} ms"))
                .collect::<Vec<_>>()
                .join(", "),
            pass: Some((0.9..=1.2).contains(&s)),
        });
        series.push((name, pts));
    }

    let mut table =
        String::from("| figure | target | measured (median) | spread | |\n|---|---|---|---|---|\n");
    for r in &rows {
        let _ = writeln!(
            table,
            "| {} | {} | {} | {} | {} |",
            r.figure,
            r.target,
            r.measured,
            r.spread,
            match r.pass {
                Some(true) => "pass",
                Some(false) => "short",
                None => "",
            }
        );
    }
    println!("{table}");
    println!("bench took {:.0} s", started.elapsed().as_secs_f64());
    if write_doc && !quick {
        let doc = root.join("docs").join("performance.md");
        let mut s = String::from(
            "# Performance\n\nWritten by `cargo xtask bench`; the numbers are those of the run below, not edited.\n\n",
        );
        let _ = writeln!(s, "Machine: {}.\n", machine());
        let _ = writeln!(
            s,
            "Scaling series: geometric sites at fixed density, base N {bn}, M {bm}, K {bk}, Z {bz}, {iterations} iterations, one thread, median of {series_reps}.\n"
        );
        s.push_str(&table);
        s.push_str(include_str!("bench-notes.md"));
        std::fs::write(&doc, s)?;
        println!("wrote {}", doc.display());
    }
    Ok(())
}

/// The scale case, run as `xtask bench-child N M K Z NC [PLANNER]` on two threads: prints
/// wall ms, VmHWM KiB (from the solve's start), generation ms and the plan's fingerprint. PLANNER is `omaco` (Z ants, N_c iterations, the
/// default) or a planner of the library with Z × N_c constructions.
pub fn child(args: &[String]) -> Result<()> {
    let num = |i: usize| -> Result<usize> {
        args.get(i)
            .context("bench-child N M K Z NC")?
            .parse()
            .context("a number")
    };
    let (n, m, k, z, nc) = (num(0)?, num(1)?, num(2)?, num(3)?, num(4)?);
    let t = Instant::now();
    let s = generate(&Spec::new(Kind::Geometric, n, m, k, 1))?;
    let problem = s.problem()?;
    drop(s);
    let gen_ms = t.elapsed().as_secs_f64() * 1e3;
    // The peak memory of the solve, not of the generator (whose site derivation holds an
    // N × N table of steps, 800 MB at 10,000 nodes): "5" resets VmHWM to the current
    // resident set (Linux >= 4.0; where it fails, the peak includes the generator).
    let _ = std::fs::write("/proc/self/clear_refs", "5");
    let name = args.get(5).map_or("omaco", String::as_str);
    let planner: Box<dyn Planner> = if name == "omaco" {
        Box::new(omaco(ColonyParams {
            ants: z,
            iterations: nc,
            ..ColonyParams::default()
        }))
    } else {
        omaco_solver::planners::with_rollouts(name, z * nc)
            .with_context(|| format!("unknown planner {name}"))?
    };
    let two = pool(2);
    let t = Instant::now();
    let out = two.install(|| planner.plan(&problem, 1, &mut Silent))?;
    let wall = t.elapsed().as_secs_f64() * 1e3;
    let report = omaco_model::check(&problem.instance, &out.plan);
    if !report.violations.is_empty() && out.history.forced_in_plan == 0 {
        bail!("the scale plan breaks a constraint without a forced move");
    }
    let status = std::fs::read_to_string("/proc/self/status").unwrap_or_default();
    let hwm = status
        .lines()
        .find(|l| l.starts_with("VmHWM:"))
        .and_then(|l| l.split_whitespace().nth(1))
        .unwrap_or("0");
    // A fingerprint of the plan (FNV-1a over the paths): two builds that print the same
    // make the same plan.
    let mut h = 0xcbf29ce484222325u64;
    for p in &out.plan.paths {
        for &v in p {
            h = (h ^ v as u64).wrapping_mul(0x100000001b3);
        }
        h = (h ^ 0xff).wrapping_mul(0x100000001b3);
    }
    println!("{wall} {hwm} {gen_ms} {h:016x}");
    Ok(())
}

/// (nodes, UAVs, K, Z, N_c, planner, time target s, memory target MiB; NaN: no target)
type ScaleCase = (usize, usize, usize, usize, usize, &'static str, f64, f64);

/// `omaco solve paper-complete-10 --threads 1 --quiet` as a child process, `reps` times:
/// the median wall time of the whole process (start, parsing, search, metrics, plan file,
/// exit), then the median of each phase `--timings` reports.
fn whole_process(root: &Path, reps: usize, rows: &mut Vec<Row>) -> Result<()> {
    // The binary of this build: built beside xtask (same profile, same target folder).
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let status = std::process::Command::new(cargo)
        .args([
            "build",
            "--release",
            "--quiet",
            "-p",
            "omaco-cli",
            "--bin",
            "omaco",
        ])
        .current_dir(root)
        .status()?;
    if !status.success() {
        bail!("cargo build -p omaco-cli failed");
    }
    let exe = std::env::current_exe()?;
    let omaco = exe.with_file_name("omaco");
    let dir = std::env::temp_dir().join(format!("omaco-bench-{}", std::process::id()));
    std::fs::create_dir_all(&dir)?;
    let out = dir.join("p.plan.json");
    let run = |timings: bool| -> Result<(f64, String)> {
        let mut cmd = std::process::Command::new(&omaco);
        cmd.args([
            "solve",
            "paper-complete-10",
            "--threads",
            "1",
            "--quiet",
            "--out",
        ])
        .arg(&out);
        if timings {
            cmd.arg("--timings");
        }
        let t = Instant::now();
        let o = cmd.output()?;
        let ms = t.elapsed().as_secs_f64() * 1e3;
        if !o.status.success() {
            bail!("omaco solve failed: {}", String::from_utf8_lossy(&o.stderr));
        }
        Ok((ms, String::from_utf8_lossy(&o.stderr).into_owned()))
    };
    run(false)?; // warm the page cache
    let mut walls = (0..reps)
        .map(|_| run(false).map(|r| r.0))
        .collect::<Result<Vec<f64>>>()?;
    walls.sort_by(f64::total_cmp);
    let mw = median(&walls);
    // Phases: name -> the value of each run.
    let mut phases: Vec<(String, Vec<f64>)> = Vec::new();
    for _ in 0..reps {
        let (_, err) = run(true)?;
        for line in err
            .lines()
            .skip_while(|l| !l.starts_with("timings"))
            .skip(1)
        {
            let mut parts = line.trim().rsplitn(2, ' ');
            let (Some(v), Some(name)) = (parts.next(), parts.next()) else {
                continue;
            };
            let v: f64 = v.parse().context("a --timings value")?;
            let name = name.trim().to_string();
            match phases.iter_mut().find(|p| p.0 == name) {
                Some(p) => p.1.push(v),
                None => phases.push((name, vec![v])),
            }
        }
    }
    // The Table 1 run inside the product binary: its `--timings` search phase, seeds 1 to
    // `reps` as above, on one and two threads. The same code reads differently in another
    // binary (code placement), and this is the binary users run.
    let search = |threads: &str, seed: usize| -> Result<f64> {
        let o = std::process::Command::new(&omaco)
            .args([
                "solve",
                "paper-complete-10",
                "--threads",
                threads,
                "--quiet",
            ])
            .args(["--seed", &seed.to_string(), "--timings", "--out"])
            .arg(&out)
            .output()?;
        if !o.status.success() {
            bail!("omaco solve failed: {}", String::from_utf8_lossy(&o.stderr));
        }
        let err = String::from_utf8_lossy(&o.stderr);
        let ms = err
            .lines()
            .find_map(|l| l.trim().strip_prefix("search"))
            .context("a --timings search phase")?
            .trim()
            .parse::<f64>()?;
        Ok(ms)
    };
    // One and two threads interleaved, seed by seed, as in process.
    let (mut s1, mut s2) = (Vec::with_capacity(reps), Vec::with_capacity(reps));
    for seed in 1..=reps {
        s1.push(search("1", seed)?);
        s2.push(search("2", seed)?);
    }
    s1.sort_by(f64::total_cmp);
    s2.sort_by(f64::total_cmp);
    let _ = std::fs::remove_dir_all(&dir);
    let (m1, m2) = (median(&s1), median(&s2));
    rows.push(Row {
        figure: "Table 1 OMACO run in the `omaco` binary (`--timings` search phase), 1 thread"
            .into(),
        target: "< 20 ms".into(),
        measured: format!("{m1:.1} ms"),
        spread: format!("{:.1}–{:.1} ms", s1[0], s1[s1.len() - 1]),
        pass: Some(m1 < 20.0),
    });
    rows.push(Row {
        figure: "same, 2 threads: speed-up".into(),
        target: "≥ 1.7×".into(),
        measured: format!("{:.2}× ({m2:.1} ms)", m1 / m2),
        spread: format!("{:.1}–{:.1} ms", s2[0], s2[s2.len() - 1]),
        pass: Some(m1 / m2 >= 1.7),
    });
    let breakdown = phases
        .iter_mut()
        .map(|(name, v)| {
            v.sort_by(f64::total_cmp);
            format!("{name} {:.2}", median(v))
        })
        .collect::<Vec<_>>()
        .join(", ");
    rows.push(Row {
        figure: "whole process `omaco solve paper-complete-10 --threads 1 --quiet`".into(),
        target: "< 35 ms".into(),
        measured: format!("{mw:.1} ms"),
        spread: format!("{:.1}–{:.1} ms", walls[0], walls[walls.len() - 1]),
        pass: Some(mw < 35.0),
    });
    rows.push(Row {
        figure: "same, `--timings` phases (median ms; total: inside `main`)".into(),
        target: "—".into(),
        measured: breakdown,
        spread: String::new(),
        pass: None,
    });
    Ok(())
}

fn machine() -> String {
    let cpu = std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|c| {
            c.lines()
                .find(|l| l.starts_with("model name"))
                .map(|l| l.split(':').nth(1).unwrap_or("").trim().to_string())
        })
        .unwrap_or_else(|| "unknown CPU".into());
    let cores = std::thread::available_parallelism().map_or(0, |n| n.get());
    let mem = std::fs::read_to_string("/proc/meminfo")
        .ok()
        .and_then(|c| {
            c.lines()
                .next()
                .map(|l| l.split_whitespace().nth(1).unwrap_or("0").to_string())
        })
        .and_then(|k| k.parse::<f64>().ok())
        .map_or("unknown".into(), |k| {
            format!("{:.0} GiB", k / 1024.0 / 1024.0)
        });
    format!("{cpu}, {cores} cores available, {mem} memory")
}
