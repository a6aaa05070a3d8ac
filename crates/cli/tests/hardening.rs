//! The hostile and careless cases of issue 12 (part A): work refused up front with its
//! estimate, inputs that are not regular files, outputs that must never be replaced,
//! interrupted runs, extreme numbers, and messages that say what is wrong. Plus property
//! tests: arbitrary bytes and mutations fed to the scenario and map readers never panic,
//! and what they accept is within the model's bounds.

use std::fs;
use std::path::{Path, PathBuf};
use std::process::Stdio;
use std::time::Duration;

use assert_cmd::Command;
use omaco_model::Scenario;
use omaco_model::scenario::file::{MAX_SECONDS, MIN_SECONDS};
use omaco_model::scenario::import::{PeriodRule, from_patrolling_sim_str};
use proptest::prelude::*;
use tempfile::TempDir;

const COMPLETE: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../configs/scenarios/paper-complete-10.toml"
);
const INCOMPLETE: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../configs/scenarios/paper-incomplete-15.toml"
);
const GRID: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../configs/maps/patrolling_sim/grid.graph"
);

/// No case here may run longer: a refusal is immediate, a hang is a failure.
const LIMIT: Duration = Duration::from_secs(60);

#[derive(Debug)]
struct Out {
    code: Option<i32>,
    stderr: String,
}

fn run(dir: &Path, args: &[&str]) -> Out {
    let out = Command::cargo_bin("omaco")
        .unwrap()
        .current_dir(dir)
        .args(args)
        .timeout(LIMIT)
        .output()
        .unwrap();
    Out {
        code: out.status.code(),
        stderr: String::from_utf8_lossy(&out.stderr).into_owned(),
    }
}

/// Runs and expects exit 2 with one line `omaco: error: ...` that holds every needle and
/// none of `not`.
#[track_caller]
fn bad(dir: &Path, args: &[&str], needles: &[&str], not: &[&str]) -> String {
    let out = run(dir, args);
    assert_eq!(out.code, Some(2), "omaco {args:?}: {out:?}");
    let line = out.stderr.trim_end();
    assert_eq!(line.lines().count(), 1, "not one line: {line:?}");
    assert!(line.starts_with("omaco: error: "), "{line:?}");
    for n in needles {
        assert!(line.contains(n), "{line:?} lacks {n:?}");
    }
    for n in not.iter().chain(&["panicked", "internal error"]) {
        assert!(!line.contains(n), "{line:?} has {n:?}");
    }
    line.to_string()
}

fn listing(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

/// The incomplete paper scenario with one edit (a `sed`-like first-match replacement).
fn edited(dir: &Path, name: &str, from: &str, to: &str) -> PathBuf {
    let text = fs::read_to_string(INCOMPLETE).unwrap();
    assert!(text.contains(from), "{from:?} not in the scenario");
    let p = dir.join(name);
    fs::write(&p, text.replacen(from, to, 1)).unwrap();
    p
}

/// 1-based line of the first line of `path` that starts with `prefix`.
fn line_of(path: &Path, prefix: &str) -> usize {
    fs::read_to_string(path)
        .unwrap()
        .lines()
        .position(|l| l.starts_with(prefix))
        .unwrap()
        + 1
}

fn mkfifo(path: &Path) {
    let st = std::process::Command::new("mkfifo")
        .arg(path)
        .status()
        .unwrap();
    assert!(st.success());
}

fn is_fifo(path: &Path) -> bool {
    use std::os::unix::fs::FileTypeExt;
    fs::symlink_metadata(path).unwrap().file_type().is_fifo()
}

#[test]
fn threads_are_capped() {
    let dir = TempDir::new().unwrap();
    for t in ["10000", "4294967296"] {
        bad(
            dir.path(),
            &["solve", "--threads", t, "--quiet"],
            &["--threads", t, "at most"],
            &[],
        );
        bad(
            dir.path(),
            &["compare", "--seeds", "1", "--threads", t],
            &["--threads", "at most"],
            &[],
        );
    }
    assert!(listing(dir.path()).is_empty());
}

#[test]
fn endless_runs_are_refused_with_the_estimate_and_the_override() {
    let dir = TempDir::new().unwrap();
    let d = dir.path();
    let line = bad(
        d,
        &[
            "solve",
            "--planner",
            "random",
            "--rollouts",
            "1000000000000",
            "--quiet",
        ],
        &["--rollouts", "--allow-long", "of computing", "limit 10 min"],
        &[],
    );
    assert!(line.contains("1000000000000 rollouts"), "{line}");
    bad(
        d,
        &["solve", "--ants", "10000", "--iterations", "10000000", "-q"],
        &[
            "10000 ants (--ants)",
            "10000000 iterations (--iterations)",
            "--allow-long",
        ],
        &[],
    );
    // A comparison counts its seeds.
    bad(
        d,
        &["compare", "--seeds", "100000", "--planners", "omaco"],
        &["100000 seeds each", "--allow-long"],
        &[],
    );
    // K = 10^7 is a valid horizon, but not a run of minutes.
    let big_k = edited(d, "k.toml", "steps = 500", "steps = 10000000");
    bad(
        d,
        &["solve", big_k.to_str().unwrap(), "-q"],
        &["K = 10000000 steps", "--allow-long"],
        &[],
    );
    // A 1,000-leaf star with 100 UAVs at the paper's effort.
    let star = star(d, 1000, 100);
    bad(
        d,
        &["solve", star.to_str().unwrap(), "-q"],
        &["of computing on", "M = 100 UAVs", "--allow-long"],
        &[],
    );
    let names = listing(d);
    assert!(names.iter().all(|n| n.ends_with(".toml")), "{names:?}");
}

/// A `side` × `side` grid of task nodes 40 m apart (one segment an edge) with `uavs` UAVs
/// on distinct starts.
fn grid(dir: &Path, side: usize, uavs: usize) -> PathBuf {
    let id = |r: usize, c: usize| format!("g{r}_{c}");
    let starts: Vec<String> = (0..uavs)
        .map(|u| format!("\"{}\"", id(u / side, u % side)))
        .collect();
    let mut s = format!(
        "name = \"grid\"\n[world]\nsegment_length = 40.0\nspeed = 8.0\n[fleet]\nuavs = {uavs}\n\
         starts = [{}]\n[horizon]\nsteps = 500\n[graph]\nedges = [\n",
        starts.join(", ")
    );
    for r in 0..side {
        for c in 0..side {
            if c + 1 < side {
                s.push_str(&format!(
                    "{{ a = \"{}\", b = \"{}\" }},\n",
                    id(r, c),
                    id(r, c + 1)
                ));
            }
            if r + 1 < side {
                s.push_str(&format!(
                    "{{ a = \"{}\", b = \"{}\" }},\n",
                    id(r, c),
                    id(r + 1, c)
                ));
            }
        }
    }
    s.push_str("]\n");
    for r in 0..side {
        for c in 0..side {
            s.push_str(&format!(
                "[[nodes]]\nid = \"{}\"\nx = {}.0\ny = {}.0\nperiod = 1000000.0\n",
                id(r, c),
                40 * c,
                40 * r
            ));
        }
    }
    let p = dir.join("grid.toml");
    fs::write(&p, s).unwrap();
    p
}

#[test]
fn plans_whose_file_no_reader_accepts_are_refused_before_the_search() {
    use omaco_model::planfile::estimated_bytes;
    let dir = TempDir::new().unwrap();
    let d = dir.path();
    let g = grid(d, 10, 5);
    let text = fs::read_to_string(&g).unwrap();
    let small = d.join("small.toml");
    fs::write(&small, text.replacen("steps = 500", "steps = 2000", 1)).unwrap();
    let small = small.to_str().unwrap();
    // 5 UAVs over 10^7 steps: 5·10^7 positions, about 2.4 GiB of plan file. Even with
    // --allow-long it is refused before the search, which would take hours.
    let big = d.join("big.toml");
    fs::write(&big, text.replacen("steps = 500", "steps = 10000000", 1)).unwrap();
    let line = bad(
        d,
        &[
            "solve",
            big.to_str().unwrap(),
            "--planner",
            "random",
            "--rollouts",
            "1",
            "--allow-long",
            "-q",
            "-o",
            "big.json",
        ],
        &[
            "the plan file of this run would be about",
            "(limit 1 GiB, what verify",
            "K = 10000000 steps, M = 5 UAVs",
            "Lower the horizon or the fleet",
        ],
        &[],
    );
    assert!(line.contains("GiB"), "{line}");
    assert!(!d.join("big.json").exists());
    // The estimate of a file that is written errs high, and not by much: 5 UAVs over 2,000
    // steps on a grid of one-segment edges, where the metrics (a visit every step, of
    // short periods) weigh the most.
    let out = run(
        d,
        &[
            "solve",
            small,
            "--planner",
            "random",
            "--rollouts",
            "1",
            "-q",
            "-o",
            "s.json",
        ],
    );
    assert_eq!(out.code, Some(0), "{out:?}");
    let size = fs::metadata(d.join("s.json")).unwrap().len() as f64;
    let problem = Scenario::from_path(Path::new(small))
        .unwrap()
        .problem()
        .unwrap();
    let steps = problem.graph.mean_arc_steps();
    assert_eq!(steps, 1.0);
    let est = estimated_bytes(&problem.instance, 2000, steps) as f64;
    assert!(
        est > size && est < 1.4 * size,
        "estimated {est}, written {size}"
    );
    // `continue` to 10^7 steps: refused the same way, before any planning.
    bad(
        d,
        &["continue", "s.json", "--steps", "9998000", "-o", "c.json"],
        &[
            "the plan file of this run would be about",
            "K = 10000000 steps",
        ],
        &[],
    );
    assert!(!d.join("c.json").exists());
}

#[test]
fn a_300_by_300_grid_with_1000_uavs_is_refused_for_its_memory() {
    let dir = TempDir::new().unwrap();
    let d = dir.path();
    let g = grid(d, 300, 1000);
    let g = g.to_str().unwrap();
    // Per-UAV pheromone: M layers over ~180,000 edges, what aborted with an allocation
    // failure before. Refused up front, with the estimate and the override.
    let line = bad(
        d,
        &[
            "solve",
            g,
            "--planner",
            "omaco",
            "--pheromone",
            "per-uav",
            "--out",
            "plan.json",
            "-q",
        ],
        &["of memory (limit 4.0 GiB)", "M = 1000 UAVs", "--allow-long"],
        &[],
    );
    assert!(line.contains("GiB of memory"), "{line}");
    // The default planner on the same site is refused too (for its time), never aborted.
    bad(
        d,
        &["solve", g, "--out", "plan.json", "-q"],
        &["M = 1000 UAVs", "--allow-long"],
        &[],
    );
    assert_eq!(listing(d), vec!["grid.toml".to_string()]);
}

/// A plan of the complete paper scenario (one random rollout) at `dir/plan.json`.
fn a_plan(dir: &Path) -> PathBuf {
    let out = run(
        dir,
        &[
            "solve",
            COMPLETE,
            "--planner",
            "random",
            "--rollouts",
            "1",
            "--out",
            "plan.json",
            "-q",
        ],
    );
    assert_eq!(out.code, Some(0), "{out:?}");
    dir.join("plan.json")
}

#[test]
fn an_output_is_never_one_of_the_inputs() {
    let dir = TempDir::new().unwrap();
    let d = dir.path();
    let plan = a_plan(d);
    let scenario = d.join("s.toml");
    fs::copy(COMPLETE, &scenario).unwrap();
    // Another name for the same file: a hard link.
    fs::hard_link(&scenario, d.join("same.toml")).unwrap();
    let map = d.join("grid.graph");
    fs::copy(GRID, &map).unwrap();
    let before: Vec<Vec<u8>> = [&plan, &scenario, &map]
        .iter()
        .map(|p| fs::read(p).unwrap())
        .collect();
    for (args, what) in [
        (
            vec!["solve", "s.toml", "--out", "s.toml", "-q"],
            "scenario file",
        ),
        (
            vec!["solve", "s.toml", "--out", "same.toml", "-q"],
            "scenario file",
        ),
        (
            vec!["size", "s.toml", "--out", "s.toml", "-q"],
            "scenario file",
        ),
        (
            vec!["import-graph", "grid.graph", "--out", "grid.graph"],
            "map",
        ),
        (
            vec![
                "export",
                "plan.json",
                "--format",
                "csv",
                "--out",
                "plan.json",
            ],
            "plan file",
        ),
        (
            vec![
                "export",
                "plan.json",
                "--format",
                "geojson",
                "--out",
                "plan.json",
            ],
            "plan file",
        ),
        (vec!["view", "plan.json", "--out", "plan.json"], "plan file"),
    ] {
        bad(
            d,
            &args,
            &[&format!("is the input {what}"), "another name"],
            &[],
        );
    }
    let after: Vec<Vec<u8>> = [&plan, &scenario, &map]
        .iter()
        .map(|p| fs::read(p).unwrap())
        .collect();
    assert!(before == after, "an input was changed");
    let names = listing(d);
    assert_eq!(
        names,
        ["grid.graph", "plan.json", "s.toml", "same.toml"],
        "{names:?}"
    );
}

#[test]
fn odd_files_are_clear_errors() {
    let dir = TempDir::new().unwrap();
    let d = dir.path();
    let plan = a_plan(d);
    let text = fs::read_to_string(COMPLETE).unwrap();
    let plan_text = fs::read_to_string(&plan).unwrap();
    let scen = |name: &str, body: String| {
        fs::write(d.join(name), body).unwrap();
        name.to_string()
    };
    // Scenarios: each (file, needles of the one-line error).
    let cases: Vec<(String, Vec<&str>)> = vec![
        (
            scen("empty.toml", String::new()),
            vec!["empty.toml", "world", "missing"],
        ),
        (
            scen(
                "deep.toml",
                format!("a = {}{}", "[".repeat(100_000), "]".repeat(100_000)),
            ),
            vec!["deep.toml:1", "recursion"],
        ),
        (
            scen(
                "inline.toml",
                format!("a = {}1{}", "{ b = ".repeat(50_000), " }".repeat(50_000)),
            ),
            vec!["inline.toml:1", "recursion"],
        ),
        (
            scen("dotted.toml", format!("{}y = 1", "x.".repeat(100_000))),
            vec!["dotted.toml:1", "recursion"],
        ),
        (
            scen(
                "dup.toml",
                text.replacen("uavs = 3", "uavs = 3\nuavs = 4", 1),
            ),
            vec!["dup.toml:11", "duplicate key"],
        ),
        (
            scen("nan.toml", text.replacen("x = 90.0", "x = nan", 1)),
            vec!["nan.toml:", "nodes[0].x", "finite"],
        ),
        (
            scen(
                "big.toml",
                text.replacen("steps = 500", "steps = 99999999999999999999999", 1),
            ),
            vec!["big.toml:14", "horizon.steps"],
        ),
        (
            scen("ctl.toml", "\u{0}\u{1}\u{ff}".into()),
            vec!["ctl.toml"],
        ),
        (
            scen(
                "edges.toml",
                text.replacen(
                    "edges = \"complete\"",
                    &format!(
                        "edges = [{}]",
                        vec!["{ a = \"1\", b = \"2\" }"; 200_000].join(",")
                    ),
                    1,
                ),
            ),
            vec!["edges.toml:", "graph.edges[1]", "listed twice"],
        ),
    ];
    for (file, needles) in &cases {
        bad(d, &["solve", file, "-q"], needles, &[]);
    }
    // A file of /proc (length 0 in its metadata) is read within the limit and refused.
    bad(
        d,
        &["solve", "/proc/self/status", "-q"],
        &["/proc/self/status:1"],
        &[],
    );
    // A byte-order mark and CRLF line ends are accepted, in scenarios and plan files.
    let crlf = scen(
        "crlf.toml",
        format!("\u{feff}{}", text.replace('\n', "\r\n")),
    );
    let ok = run(
        d,
        &[
            "solve",
            &crlf,
            "--planner",
            "random",
            "--rollouts",
            "1",
            "--out",
            "crlf.json",
            "-q",
        ],
    );
    assert_eq!(ok.code, Some(0), "{ok:?}");
    fs::write(d.join("bom.json"), format!("\u{feff}{plan_text}")).unwrap();
    let ok = run(d, &["verify", "bom.json"]);
    assert_eq!(ok.code, Some(0), "{ok:?}");
    // Plan files: each (file, needles).
    let json = |name: &str, body: String| {
        fs::write(d.join(name), body).unwrap();
        name.to_string()
    };
    let step = "\"step_seconds\": 5.0";
    assert!(plan_text.contains(step));
    let cases: Vec<(String, Vec<&str>)> = vec![
        (json("e.json", String::new()), vec!["e.json:1:0", "EOF"]),
        (
            json(
                "deep.json",
                format!("{}{}", "[".repeat(100_000), "]".repeat(100_000)),
            ),
            vec!["deep.json:1:1", "not a valid plan file"],
        ),
        (
            json("cut.json", plan_text[..plan_text.len() / 2].to_string()),
            vec!["cut.json:", "EOF while parsing"],
        ),
        (
            json(
                "e400.json",
                plan_text.replacen(step, "\"step_seconds\": 1e400", 1),
            ),
            vec!["e400.json:", "number out of range"],
        ),
        (
            json(
                "neg0.json",
                plan_text.replacen(step, "\"step_seconds\": -0.0", 1),
            ),
            vec!["neg0.json", "step_seconds", "must be > 0"],
        ),
        (
            json(
                "v9.json",
                plan_text.replacen("omaco-plan/1", "omaco-plan/9", 1),
            ),
            vec!["v9.json", "\"omaco-plan/9\" is not supported"],
        ),
    ];
    for (file, needles) in &cases {
        for cmd in [
            vec!["verify", file],
            vec!["evaluate", file],
            vec!["plot", file, "--out", "fig"],
            vec!["export", file, "--format", "csv", "--out", "x.csv"],
            vec!["export", file, "--format", "qgc-wpl", "--out", "wpl"],
            vec!["view", file, "--out", "x.html"],
        ] {
            bad(d, &cmd, needles, &[]);
        }
    }
    let names = listing(d);
    assert!(
        names
            .iter()
            .all(|n| n.ends_with(".toml") || n.ends_with(".json")),
        "{names:?}"
    );
}

/// A star of `leaves` leaves around a hub where all `uavs` start.
fn star(dir: &Path, leaves: usize, uavs: usize) -> PathBuf {
    let mut s = format!(
        "name = \"star\"\n[world]\nsegment_length = 40.0\nspeed = 8.0\n[fleet]\nuavs = {uavs}\n\
         start = \"h\"\n[horizon]\nsteps = 500\n[graph]\nedges = [\n"
    );
    for i in 0..leaves {
        s.push_str(&format!("{{ a = \"h\", b = \"l{i}\" }},\n"));
    }
    s.push_str("]\n[[nodes]]\nid = \"h\"\nx = 0.0\ny = 0.0\nperiod = 100000.0\n");
    for i in 0..leaves {
        let a = i as f64 / leaves as f64 * std::f64::consts::TAU;
        s.push_str(&format!(
            "[[nodes]]\nid = \"l{i}\"\nx = {}\ny = {}\nperiod = 100000.0\n",
            120.0 * a.cos(),
            120.0 * a.sin()
        ));
    }
    let p = dir.join("star.toml");
    fs::write(&p, s).unwrap();
    p
}

/// Spawns `omaco args` in `dir`, waits `wait`, asserts it is still running, sends
/// `signal` (TERM, INT) and returns its exit code.
fn interrupt(dir: &Path, args: &[&str], wait: Duration, signal: &str) -> Option<i32> {
    let bin = assert_cmd::cargo::cargo_bin("omaco");
    let mut child = std::process::Command::new(bin)
        .current_dir(dir)
        .args(args)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    std::thread::sleep(wait);
    let early = child.try_wait().unwrap();
    let st = std::process::Command::new("kill")
        .args([format!("-{signal}"), child.id().to_string()])
        .status()
        .unwrap();
    let status = child.wait().unwrap();
    assert!(early.is_none(), "omaco {args:?} ended early: {status:?}");
    assert!(st.success());
    status.code()
}

#[test]
fn allow_long_lets_a_refused_run_start() {
    let dir = TempDir::new().unwrap();
    let args = ["solve", "--ants", "10000", "--iterations", "10000000", "-q"];
    bad(dir.path(), &args, &["--allow-long"], &[]);
    // With the flag the search starts (and is still running when stopped).
    let mut with = args.to_vec();
    with.extend(["--allow-long", "--out", "plan.json"]);
    let code = interrupt(dir.path(), &with, Duration::from_millis(1500), "TERM");
    assert_eq!(code, Some(143));
    assert!(listing(dir.path()).is_empty());
}

#[test]
fn effort_from_a_scenario_file_is_located() {
    let dir = TempDir::new().unwrap();
    let d = dir.path();
    let f = edited(
        d,
        "it.toml",
        "iterations = 200",
        "iterations = 1000000000000",
    );
    let l = line_of(&f, "iterations =");
    bad(
        d,
        &["solve", f.to_str().unwrap(), "-q"],
        &[&format!("it.toml:{l}: solver.iterations"), "more than"],
        &[],
    );
    let f = edited(d, "ants.toml", "ants = 15", "ants = 100000");
    let l = line_of(&f, "ants =");
    bad(
        d,
        &["solve", f.to_str().unwrap(), "-q"],
        &[&format!("ants.toml:{l}: solver.ants"), "more than 10000"],
        &[],
    );
    let f = edited(d, "name.toml", "name = \"omaco\"", "name = \"nope\"");
    let l = line_of(&f, "name = \"nope\"");
    bad(
        d,
        &["solve", f.to_str().unwrap(), "-q"],
        &[&format!("name.toml:{l}: solver.name"), "unknown planner"],
        &[],
    );
    // Within the reader's bounds, over the estimate: the refusal names the file's keys.
    let f = edited(d, "long.toml", "iterations = 200", "iterations = 100000000");
    let l = line_of(&f, "iterations =");
    bad(
        d,
        &["solve", f.to_str().unwrap(), "-q"],
        &[&format!("long.toml:{l}: solver.iterations"), "--allow-long"],
        &[],
    );
    let names = listing(d);
    assert!(names.iter().all(|n| n.ends_with(".toml")), "{names:?}");
}

#[test]
fn inputs_that_are_not_regular_files_are_refused_without_reading() {
    let dir = TempDir::new().unwrap();
    let d = dir.path();
    let fifo = d.join("pipe");
    mkfifo(&fifo);
    let p = fifo.to_str().unwrap();
    // A FIFO without a writer would block an ordinary open for ever.
    bad(d, &["solve", p, "-q"], &["FIFO", "scenario file"], &[]);
    bad(d, &["verify", p], &["FIFO", "plan file"], &[]);
    bad(d, &["evaluate", p], &["FIFO", "plan file"], &[]);
    bad(
        d,
        &["import-graph", p, "--out", "x.toml"],
        &["FIFO", "patrolling_sim map"],
        &[],
    );
    // /dev/zero would be read until memory runs out.
    bad(
        d,
        &["solve", "/dev/zero", "-q"],
        &["/dev/zero", "character device"],
        &[],
    );
    bad(d, &["verify", "/dev/zero"], &["character device"], &[]);
    bad(
        d,
        &["import-graph", "/dev/zero", "--out", "x.toml"],
        &["character device"],
        &[],
    );
    assert_eq!(listing(d), vec!["pipe".to_string()]);
}

#[test]
fn oversized_inputs_are_refused() {
    let dir = TempDir::new().unwrap();
    let d = dir.path();
    // A sparse file: 65 MiB long, no disk used.
    let big = d.join("big.toml");
    let f = fs::File::create(&big).unwrap();
    f.set_len(65 * 1024 * 1024).unwrap();
    drop(f);
    bad(
        d,
        &["solve", big.to_str().unwrap(), "-q"],
        &["larger than the limit of 64 MiB", "scenario file"],
        &[],
    );
}

#[test]
fn special_outputs_are_refused_and_left_alone() {
    let dir = TempDir::new().unwrap();
    let d = dir.path();
    let fifo = d.join("pipe");
    mkfifo(&fifo);
    bad(
        d,
        &["solve", "-q", "--out", "pipe"],
        &["--out pipe", "FIFO", "not a regular file"],
        &[],
    );
    assert!(is_fifo(&fifo), "the FIFO was replaced");
    // Links to a device and to the standard output (what /dev/stdout is), made here so
    // that a regression can never replace the real ones.
    std::os::unix::fs::symlink("/dev/null", d.join("null")).unwrap();
    std::os::unix::fs::symlink("/proc/self/fd/1", d.join("stdout")).unwrap();
    for name in ["null", "stdout"] {
        bad(
            d,
            &["solve", "-q", "--out", name],
            &["symbolic link", "regular file"],
            &[],
        );
        assert!(
            fs::symlink_metadata(d.join(name))
                .unwrap()
                .file_type()
                .is_symlink()
        );
    }
    // The real special files: refused before anything is written.
    bad(
        d,
        &["solve", "-q", "--out", "/dev/null"],
        &["character device"],
        &[],
    );
    bad(
        d,
        &["solve", "-q", "--out", "/dev/stdout"],
        &["/dev/stdout", "symbolic link"],
        &[],
    );
    // The exporters and the importer write through the same checks.
    let plan = d.join("p.json");
    let out = Command::cargo_bin("omaco")
        .unwrap()
        .current_dir(d)
        .args(["solve", "-q", "--ants", "2", "--iterations", "2", "--out"])
        .arg(&plan)
        .timeout(LIMIT)
        .output()
        .unwrap();
    assert!(out.status.success(), "{out:?}");
    bad(
        d,
        &["export", "p.json", "--format", "csv", "--out", "pipe"],
        &["FIFO"],
        &[],
    );
    bad(d, &["import-graph", GRID, "--out", "pipe"], &["FIFO"], &[]);
    assert!(is_fifo(&fifo));
    let mut names = listing(d);
    names.sort();
    assert_eq!(names, ["null", "p.json", "pipe", "stdout"]);
}

#[test]
fn unwritable_outputs_say_why_before_the_search() {
    let dir = TempDir::new().unwrap();
    let d = dir.path();
    fs::write(d.join("afile"), b"x").unwrap();
    // An effort that takes minutes: the refusal must come before it.
    let long = [
        "--ants",
        "15",
        "--iterations",
        "100000",
        "--allow-long",
        "-q",
    ];
    let mut args = vec!["solve", "--out", "/proc/plan.json"];
    args.extend(long);
    bad(
        d,
        &args,
        &["/proc/plan.json", "folder /proc does not accept new files"],
        &["does not exist"],
    );
    let mut args = vec!["solve", "--out", "afile/x.json"];
    args.extend(long);
    bad(
        d,
        &args,
        &["afile is a regular file, not a folder"],
        &["does not exist"],
    );
    let mut args = vec!["solve", "--out", "nope/x.json"];
    args.extend(long);
    bad(d, &args, &["folder nope does not exist"], &[]);
    assert_eq!(listing(d), ["afile"]);
    assert_eq!(fs::read(d.join("afile")).unwrap(), b"x");
}

#[test]
fn sigterm_sigint_and_sighup_leave_the_old_plan_and_no_temporary_file() {
    for (signal, code) in [("TERM", 143), ("INT", 130), ("HUP", 129)] {
        let dir = TempDir::new().unwrap();
        let d = dir.path();
        let plan = d.join("plan.json");
        fs::write(&plan, b"the old plan").unwrap();
        let args = [
            "solve",
            "--ants",
            "15",
            "--iterations",
            "1000000",
            "--allow-long",
            "-q",
            "--out",
            "plan.json",
        ];
        // Long enough for the signal watcher and the search to have started.
        let got = interrupt(d, &args, Duration::from_millis(1500), signal);
        assert_eq!(got, Some(code), "SIG{signal}");
        assert_eq!(listing(d), ["plan.json"], "SIG{signal}");
        assert_eq!(fs::read(&plan).unwrap(), b"the old plan");
    }
}

#[test]
fn numbers_no_plan_file_can_hold_are_refused_at_load() {
    let dir = TempDir::new().unwrap();
    let d = dir.path();
    for (name, from, to, key) in [
        ("speed.toml", "speed = 8.0", "speed = 5e-324", "world.speed"),
        (
            "period.toml",
            "period = 700.0",
            "period = 5e-324",
            "nodes[0].period",
        ),
        (
            "delta.toml",
            "segment_length = 40.0",
            "segment_length = 1e308",
            "world.segment_length",
        ),
        (
            "huge.toml",
            "period = 700.0",
            "period = 1e300",
            "nodes[0].period",
        ),
    ] {
        let f = edited(d, name, from, to);
        let key_line = line_of(&f, to.split(' ').next().unwrap());
        let line = bad(
            d,
            &["solve", f.to_str().unwrap(), "-q", "--out", "p.json"],
            &[&format!("{name}:{key_line}: {key}: ")],
            &[],
        );
        // Short numbers, never hundreds of digits.
        assert!(line.len() < 400, "{line}");
        assert!(!line.contains("0000000000000"), "{line}");
    }
    assert!(!d.join("p.json").exists());
}

#[test]
fn messages_say_what_is_wrong() {
    let dir = TempDir::new().unwrap();
    let d = dir.path();
    // Nodes at ±1e308: far apart, not "at the same position".
    let text = fs::read_to_string(INCOMPLETE)
        .unwrap()
        .replacen("x = 0.0", "x = 1e308", 1)
        .replacen("x = 40.0", "x = -1e308", 1);
    fs::write(d.join("far.toml"), text).unwrap();
    bad(
        d,
        &["solve", "far.toml", "-q"],
        &["far.toml:", "1e308", "too far"],
        &["same position", "000000000000"],
    );
    // A map edge of negative cost: said so, not "length 0".
    let map = "3\n10\n10\n0.5\n0\n0\n\n0\n0\n0\n1\n1\nE\n-76\n\n1\n10\n0\n2\n0\nW\n-76\n2\nS\n20\
               \n\n2\n10\n20\n1\n1\nN\n30\n";
    fs::write(d.join("neg.graph"), map).unwrap();
    bad(
        d,
        &["import-graph", "neg.graph", "--out", "neg.toml"],
        &["neg.graph", "cost -76", "> 0"],
        &["length 0"],
    );
    assert!(!d.join("neg.toml").exists());
}

/// A plan file whose metrics would take hours is refused before any is computed, with
/// the estimate and the flag: 100 UAVs arriving together at two task nodes, and the lag of
/// 10,000 steps its `privacy.settings` asks `verify` to recompute the following with.
#[test]
fn metrics_of_a_hostile_plan_file_are_refused_up_front() {
    let dir = TempDir::new().unwrap();
    let d = dir.path();
    let plan = a_plan(d);
    let mut v: serde_json::Value =
        serde_json::from_str(&fs::read_to_string(plan).unwrap()).unwrap();
    let k = 40_000; // some 10¹¹ steps of the following scan: over ten minutes
    // Task nodes come first (0..10 here), virtual ones after.
    let shuttle: Vec<u32> = (0..k).map(|k0| [0, 10, 1, 10][k0 % 4]).collect();
    v["horizon"] = k.into();
    v["uavs"] = (1..=100)
        .map(|id| serde_json::json!({"id": id, "start": 0, "path": shuttle}))
        .collect();
    v["metrics"]["privacy"]["settings"]["follow_lag"] = 10_000.into();
    fs::write(d.join("herd.json"), v.to_string()).unwrap();
    bad(
        d,
        &["verify", "herd.json"],
        &[
            "herd.json: computing this plan's metrics would need about",
            "K = 40000 steps, M = 100 UAVs, 10 task nodes",
            "--allow-long",
        ],
        &[],
    );
    // (At the default lag of 20 steps the same herd is priced under the limit: the unit
    // test of `check_metrics_budget`.)
}

/// Cases found by trying inputs the issue does not list (this round): each was accepted
/// or misleading before.
#[test]
fn unlisted_inputs_are_refused_or_said_briefly() {
    let dir = TempDir::new().unwrap();
    let d = dir.path();
    // A solver number of 300 digits is shown short.
    let p = edited(d, "beta.toml", "beta = 4.0", "beta = -1e300");
    let l = line_of(&p, "beta");
    bad(
        d,
        &["solve", "beta.toml", "-q"],
        &[&format!("beta.toml:{l}: solver.beta"), "-1e300"],
        &["000000000000"],
    );
    // A replan never writes over the plan it starts from.
    let plan = a_plan(d);
    let before = fs::read(&plan).unwrap();
    bad(
        d,
        &[
            "replan",
            "plan.json",
            "--at",
            "10",
            "--lose",
            "1",
            "--out",
            "plan.json",
        ],
        &["--out plan.json", "plan file"],
        &[],
    );
    assert_eq!(
        fs::read(&plan).unwrap(),
        before,
        "the parent plan was changed"
    );
    // A new period is held to the scenario reader's bounds.
    bad(
        d,
        &[
            "replan",
            "plan.json",
            "--at",
            "10",
            "--period",
            "1=1e308",
            "--out",
            "r.json",
        ],
        &["--period 1=1e308", "[1e-6, 1e12] s"],
        &[],
    );
    assert!(!d.join("r.json").exists());
    // A scale that makes the virtual nodes beyond counting says so, and what to change.
    let map = d.join("grid.graph");
    fs::copy(GRID, &map).unwrap();
    bad(
        d,
        &[
            "import-graph",
            "grid.graph",
            "--scale",
            "1e300",
            "--out",
            "g.toml",
        ],
        &["more than 10¹⁹ virtual nodes", "smaller --scale"],
        &["18446744073709551615"],
    );
    assert!(!d.join("g.toml").exists());
    // A tiny scale is printed short in the summary and in the file's first line.
    let out = Command::cargo_bin("omaco")
        .unwrap()
        .current_dir(d)
        .args([
            "import-graph",
            "grid.graph",
            "--scale",
            "1e-300",
            "--out",
            "g.toml",
        ])
        .timeout(LIMIT)
        .output()
        .unwrap();
    let said = String::from_utf8_lossy(&out.stdout);
    assert!(said.contains("scale 1e-300"), "{said}");
    let text = fs::read_to_string(d.join("g.toml")).unwrap();
    assert!(
        text.lines().next().unwrap().contains("--scale 1e-300"),
        "{text}"
    );
    assert!(!text.contains("0.00000000000"));
}

/// A copy of the plan at `plan` with `edit` applied to its JSON, written as `name`.
fn mutated(plan: &Path, name: &str, edit: impl FnOnce(&mut serde_json::Value)) -> PathBuf {
    let mut v: serde_json::Value = serde_json::from_slice(&fs::read(plan).unwrap()).unwrap();
    edit(&mut v);
    let p = plan.with_file_name(name);
    fs::write(&p, serde_json::to_vec(&v).unwrap()).unwrap();
    p
}

/// The cases of `docs/hardening-cases.md` that were found wrong, one assertion each.
#[test]
fn second_hostile_pass_regressions() {
    let dir = TempDir::new().unwrap();
    let d = dir.path();
    let plan = a_plan(d);
    // A plan where every UAV sits on one node: counted exactly, listed briefly, exit 1.
    mutated(&plan, "herd.json", |v| {
        for u in v["uavs"].as_array_mut().unwrap() {
            u["path"] = serde_json::json!(vec![0; 500]);
        }
    });
    let out = Command::cargo_bin("omaco")
        .unwrap()
        .current_dir(d)
        .args(["verify", "herd.json"])
        .timeout(LIMIT)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    let said = String::from_utf8_lossy(&out.stdout);
    // (6): 3 × 499 stays; (2): 2 × 500 collisions (no common base: starts differ or not,
    // the count is exact); (3): 9 nodes never visited; (5) where a start differs.
    let head = said.lines().find(|l| l.starts_with("violations")).unwrap();
    assert!(
        head.ends_with("(first 1000 of each constraint listed)"),
        "{head}"
    );
    let listed = said
        .lines()
        .filter(|l| l.starts_with("  constraint"))
        .count();
    let total: usize = head.split_whitespace().nth(1).unwrap().parse().unwrap();
    assert!(
        total > listed && listed <= 5 * 1000,
        "{head}: {listed} listed"
    );
    // A self-loop, or a neighbour listed twice with two costs, in a map: refused at its
    // line (the same cost twice is read once: example.graph has one).
    let text = fs::read_to_string(GRID).unwrap();
    for (name, to, said) in [
        (
            "loop.graph",
            "\n0\nE\n76",
            "vertex 0 lists itself as a neighbour (a self-loop)",
        ),
        (
            "twice.graph",
            "\n1\nE\n70",
            "lists neighbour 1 twice, with costs 76 and 70",
        ),
    ] {
        fs::write(d.join(name), text.replacen("\n5\nE\n76", to, 1)).unwrap();
        let at = format!("{name}:15: ");
        bad(
            d,
            &["import-graph", name, "--out", "l.toml"],
            &[&at, said],
            &[],
        );
    }
    // A byte-order mark before a map is read past, as before a scenario.
    fs::write(d.join("bom.graph"), format!("\u{feff}{text}")).unwrap();
    assert_eq!(
        run(d, &["import-graph", "bom.graph", "--out", "b.toml"]).code,
        Some(0)
    );
    // Folder outputs say what the path is instead.
    fs::write(d.join("afile"), b"x").unwrap();
    for (out, what) in [
        ("/dev/null", "is a character device"),
        ("afile", "is a regular file"),
    ] {
        for args in [
            &["export", "plan.json", "--format", "qgc-wpl", "--out", out][..],
            &["plot", "plan.json", "--out", out][..],
        ] {
            bad(
                d,
                args,
                &[what, "not a folder", "new name"],
                &["is a file,"],
            );
        }
    }
    // A trailing slash names a folder: refused before the search, not after it.
    bad(
        d,
        &["solve", "-q", "--out", "newdir/"],
        &["names a folder"],
        &["a part of"],
    );
    // Flags out of range, and their numbers short.
    bad(
        d,
        &[
            "export",
            "plan.json",
            "--format",
            "qgc-wpl",
            "--turn-threshold",
            "400",
            "--out",
            "w",
        ],
        &["--turn-threshold", "[0, 180]"],
        &[],
    );
    bad(
        d,
        &[
            "export",
            "plan.json",
            "--format",
            "qgc-wpl",
            "--altitude",
            "1e308",
            "--out",
            "w",
        ],
        &["--altitude 1e308"],
        &["000000000000"],
    );
    bad(
        d,
        &[
            "export",
            "plan.json",
            "--format",
            "qgc-plan",
            "--min-speed",
            "1e300",
            "--out",
            "w",
        ],
        &["--min-speed 1e300"],
        &["000000000000"],
    );
    // Plan files: an array, a self-loop, coordinates no distance can hold.
    fs::write(d.join("array.json"), b"[1, 2]").unwrap();
    bad(
        d,
        &["verify", "array.json"],
        &["array.json:1:1", "JSON array"],
        &["format"],
    );
    mutated(&plan, "self.json", |v| {
        v["edges"]
            .as_array_mut()
            .unwrap()
            .push(serde_json::json!([3, 3]))
    });
    bad(
        d,
        &["verify", "self.json"],
        &["self.json", "joins node 3 to itself"],
        &[],
    );
    mutated(&plan, "far.json", |v| {
        v["nodes"][0]["x"] = serde_json::json!(1e300)
    });
    for cmd in ["verify", "evaluate"] {
        bad(
            d,
            &[cmd, "far.json"],
            &["far.json", "nodes[0].x", "1e300", "±1e15"],
            &[],
        );
    }
    // Within ±1e15 m but beyond what degrees hold: refused by the geographic exports.
    mutated(&plan, "wide.json", |v| {
        v["nodes"][0]["x"] = serde_json::json!(1e15)
    });
    for f in ["geojson", "qgc-wpl"] {
        bad(
            d,
            &["export", "wide.json", "--format", f, "--out", "w.out"],
            &["wide.json", "nodes[0]", "degrees"],
            &[],
        );
    }
    assert_eq!(
        run(
            d,
            &["export", "wide.json", "--format", "csv", "--out", "w.csv"]
        )
        .code,
        Some(0)
    );
    // A socket is named as one (it cannot even be opened).
    let sock = std::os::unix::net::UnixListener::bind(d.join("sock")).unwrap();
    bad(
        d,
        &["verify", "sock"],
        &["sock: is a socket", "regular file"],
        &[],
    );
    drop(sock);
    // An error with stderr full: exit 2 all the same, no abort.
    let full = fs::OpenOptions::new()
        .write(true)
        .open("/dev/full")
        .unwrap();
    let st = std::process::Command::new(assert_cmd::cargo::cargo_bin("omaco"))
        .current_dir(d)
        .args(["verify", "nope.json"])
        .stderr(full)
        .output()
        .unwrap();
    assert_eq!(st.status.code(), Some(2), "{st:?}");
}

// ---------------------------------------------------------------------------------------
// Property tests of the readers.

/// What a reader accepted must be within the model's bounds and discretise without panic.
fn accepted_is_sound(s: &Scenario) {
    let step = s.step_seconds();
    assert!((MIN_SECONDS..=MAX_SECONDS).contains(&step), "step {step}");
    assert!(step * s.steps as f64 <= MAX_SECONDS);
    for &t in &s.periods {
        assert!(t.is_finite() && t > 0.0, "period {t}");
    }
    let _ = s.problem();
}

/// Mutations of one token of a text: a value replaced, a line dropped or doubled, bytes
/// cut.
#[derive(Debug, Clone)]
enum Mutation {
    Replace(usize, String),
    DropLine(usize),
    DoubleLine(usize),
    Truncate(usize),
}

fn mutation() -> impl Strategy<Value = Mutation> {
    let values = prop_oneof![
        Just("0".to_string()),
        Just("-1".to_string()),
        Just("5e-324".to_string()),
        Just("1e308".to_string()),
        Just("-1e308".to_string()),
        Just("nan".to_string()),
        Just("inf".to_string()),
        Just("9223372036854775807".to_string()),
        Just("\"\"".to_string()),
        Just("[".to_string()),
        Just("1".repeat(300)),
        any::<f64>().prop_map(|v| format!("{v:e}")),
        any::<i64>().prop_map(|v| v.to_string()),
        "[a-z =\\[\\]\"{},.0-9]{0,12}",
    ];
    prop_oneof![
        (any::<usize>(), values).prop_map(|(i, v)| Mutation::Replace(i, v)),
        any::<usize>().prop_map(Mutation::DropLine),
        any::<usize>().prop_map(Mutation::DoubleLine),
        any::<usize>().prop_map(Mutation::Truncate),
    ]
}

/// Applies `m` to `text`; `Replace` changes the value after the i-th `=` (TOML) or the
/// i-th whitespace-separated token (maps).
fn mutate(text: &str, m: &Mutation, toml: bool) -> String {
    let lines: Vec<&str> = text.lines().collect();
    if lines.is_empty() || text.split_whitespace().next().is_none() {
        return text.to_string();
    }
    match m {
        Mutation::DropLine(i) => {
            let i = i % lines.len();
            let mut v = lines.clone();
            v.remove(i);
            v.join("\n")
        }
        Mutation::DoubleLine(i) => {
            let i = i % lines.len();
            let mut v = lines.clone();
            v.insert(i, lines[i]);
            v.join("\n")
        }
        Mutation::Truncate(i) => {
            let mut cut = i % (text.len() + 1);
            while !text.is_char_boundary(cut) {
                cut -= 1;
            }
            text[..cut].to_string()
        }
        Mutation::Replace(i, value) if toml => {
            let with_values: Vec<usize> = lines
                .iter()
                .enumerate()
                .filter(|(_, l)| l.contains(" = ") && !l.trim_start().starts_with('#'))
                .map(|(n, _)| n)
                .collect();
            if with_values.is_empty() {
                return text.to_string();
            }
            let n = with_values[i % with_values.len()];
            let mut v: Vec<String> = lines.iter().map(|l| l.to_string()).collect();
            let (key, _) = v[n].split_once(" = ").unwrap();
            v[n] = format!("{key} = {value}");
            v.join("\n")
        }
        Mutation::Replace(i, value) => {
            let mut tokens: Vec<String> = text.split_whitespace().map(str::to_string).collect();
            let n = i % tokens.len();
            tokens[n] = value.clone();
            tokens.join("\n")
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn scenario_reader_never_panics_on_bytes(bytes in proptest::collection::vec(any::<u8>(), 0..400)) {
        let text = String::from_utf8_lossy(&bytes);
        // Random bytes are never a whole scenario: always an error, never a panic.
        prop_assert!(Scenario::from_toml_str(&text, "bytes.toml").is_err());
    }

    #[test]
    fn scenario_reader_checks_every_mutation(ms in proptest::collection::vec(mutation(), 1..4)) {
        let base = fs::read_to_string(COMPLETE).unwrap();
        let mut text = base;
        for m in &ms {
            text = mutate(&text, m, true);
        }
        match Scenario::from_toml_str(&text, "m.toml") {
            Ok(s) => accepted_is_sound(&s),
            Err(e) => {
                let msg = e.to_string();
                prop_assert!(msg.starts_with("m.toml"), "{}", msg);
                prop_assert!(msg.len() < 2000, "{}", msg);
            }
        }
    }

    #[test]
    fn map_reader_never_panics(
        bytes in proptest::collection::vec(any::<u8>(), 0..300),
        ms in proptest::collection::vec(mutation(), 1..4),
    ) {
        let text = String::from_utf8_lossy(&bytes);
        if let Ok(s) = from_patrolling_sim_str(&text, "b.graph", 1.0, PeriodRule::Auto, 1, 500) {
            accepted_is_sound(&s);
        }
        let mut text = fs::read_to_string(GRID).unwrap();
        for m in &ms {
            text = mutate(&text, m, false);
        }
        match from_patrolling_sim_str(&text, "m.graph", 1.0, PeriodRule::Auto, 2, 500) {
            Ok(s) => accepted_is_sound(&s),
            Err(e) => prop_assert!(e.to_string().contains("m.graph"), "{}", e),
        }
    }
}

proptest! {
    // Each case spawns the binary: few cases, the readers' own properties run above.
    #![proptest_config(ProptestConfig::with_cases(8))]

    #[test]
    fn the_binary_refuses_mangled_files_with_exit_2_and_writes_nothing(
        m in mutation(),
        bytes in proptest::collection::vec(any::<u8>(), 0..200),
    ) {
        let dir = TempDir::new().unwrap();
        let d = dir.path();
        fs::write(d.join("bytes.toml"), &bytes).unwrap();
        let out = run(d, &["solve", "bytes.toml", "-q", "--ants", "2", "--iterations", "2",
                           "--out", "p.json"]);
        prop_assert_eq!(out.code, Some(2), "{:?}", out);
        fs::write(d.join("bytes.graph"), &bytes).unwrap();
        let out = run(d, &["import-graph", "bytes.graph", "--out", "g.toml"]);
        prop_assert_eq!(out.code, Some(2), "{:?}", out);
        prop_assert!(!d.join("p.json").exists() && !d.join("g.toml").exists());
        // A mutated scenario either runs (exit 0, a whole plan) or is refused (exit 2,
        // nothing written).
        let text = mutate(&fs::read_to_string(COMPLETE).unwrap(), &m, true);
        fs::write(d.join("m.toml"), text).unwrap();
        let out = run(d, &["solve", "m.toml", "-q", "--ants", "2", "--iterations", "2",
                           "--out", "m.json"]);
        prop_assert!(!out.stderr.contains("panicked"), "{:?}", out);
        match out.code {
            Some(0) => prop_assert!(omaco_model::PlanFile::read(&d.join("m.json")).is_ok()),
            Some(2) => prop_assert!(!d.join("m.json").exists()),
            other => prop_assert!(false, "exit {:?}: {:?}", other, out),
        }
    }
}
