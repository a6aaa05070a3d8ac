//! End-to-end tests of the `omaco` binary: every command on the two paper scenarios and on
//! an imported patrolling_sim map, the exit codes, and every kind of bad input.

use std::fs;
use std::path::{Path, PathBuf};

use omaco_cli::{export, geo::Origin, wpl};
use omaco_model::PlanFile;
use serde_json::Value;
use tempfile::TempDir;

mod common;
use common::{COMPLETE, INCOMPLETE, ok, run};

const GRID: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../configs/maps/patrolling_sim/grid.graph"
);

/// Small colony settings that keep the suite fast.
const FAST: &[&str] = &["--ants", "4", "--iterations", "10", "--quiet"];

/// Runs and expects exit 2 with one line `omaco: error: ...` that holds every needle.
#[track_caller]
fn bad(dir: &Path, args: &[&str], needles: &[&str]) -> String {
    let out = run(dir, args);
    assert_eq!(out.code, 2, "omaco {args:?}: {out:?}");
    let line = out.stderr.trim_end();
    assert_eq!(line.lines().count(), 1, "not one line: {line:?}");
    assert!(line.starts_with("omaco: error: "), "{line:?}");
    for n in needles {
        assert!(line.contains(n), "{line:?} lacks {n:?}");
    }
    for n in ["panicked", "backtrace", "RUST_BACKTRACE"] {
        assert!(!line.contains(n), "{line:?}");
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

fn read_json(p: &Path) -> Value {
    serde_json::from_str(&fs::read_to_string(p).unwrap()).unwrap()
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// solve -> verify -> evaluate -> export (three formats) on `scenario`, in `dir`.
fn pipeline(dir: &Path, scenario: &Path, task_nodes: usize) {
    let plan = dir.join("plan.json");
    let mut args = vec![
        "solve",
        s(scenario),
        "--planner",
        "omaco",
        "--seed",
        "3",
        "--out",
        s(&plan),
    ];
    args.extend_from_slice(FAST);
    let out = ok(dir, &args);
    for key in [
        "planner       omaco",
        "seed          3",
        "J1 ",
        "J2 ",
        "J ",
        "min entropy",
        "worst node",
        "vs T =",
        "forced moves",
        "violations",
        "time",
        "plan.json",
    ] {
        assert!(out.stdout.contains(key), "{key:?} in {}", out.stdout);
    }
    let file = PlanFile::read(&plan).unwrap();
    assert_eq!(file.planner.seed, 3);
    assert_eq!(file.planner.params["ants"], 4);
    assert_eq!(file.planner.params["iterations"], 10);

    // verify: the planner's plans satisfy the constraints and their claims hold.
    let v = ok(dir, &["verify", s(&plan)]);
    assert!(v.stdout.contains("violations    0"), "{}", v.stdout);
    assert!(
        v.stdout.contains("claims        0 mismatch"),
        "{}",
        v.stdout
    );
    assert!(v.stdout.contains("result        OK"), "{}", v.stdout);

    // evaluate: the table has a row per task node; the JSON agrees with the plan file.
    let e = ok(dir, &["evaluate", s(&plan)]);
    let instance = file.instance("plan.json").unwrap();
    for label in &instance.labels {
        assert!(
            e.stdout
                .lines()
                .any(|l| l.split_whitespace().next() == Some(label)),
            "no row for {label}: {}",
            e.stdout
        );
    }
    for key in [
        "J1",
        "J2",
        "min entropy",
        "worst node",
        "overdue (s)",
        "T (s)",
    ] {
        assert!(e.stdout.contains(key), "{key}: {}", e.stdout);
    }
    let j = ok(dir, &["evaluate", s(&plan), "--json"]);
    let j: Value = serde_json::from_str(&j.stdout).unwrap();
    assert_eq!(j["per_node"].as_array().unwrap().len(), task_nodes);
    assert_eq!(j["totals"]["j1"].as_f64().unwrap(), file.metrics.j1);
    assert_eq!(
        j["totals"]["min_entropy"].as_f64().unwrap(),
        file.metrics.min_entropy
    );
    assert_eq!(j["reading"], "paper");
    assert!(j["privacy"].is_object() && j["idleness"].is_object(), "{j}");
    let t = ok(
        dir,
        &["evaluate", s(&plan), "--json", "--reading", "with-tail"],
    );
    let t: Value = serde_json::from_str(&t.stdout).unwrap();
    assert_eq!(t["reading"], "with-tail");
    assert!(t["totals"]["j1"].as_f64().unwrap() >= file.metrics.j1);

    export_all(dir, &plan, &file);
}

/// The three exports of `plan`, each read back.
fn export_all(dir: &Path, plan: &Path, file: &PlanFile) {
    let uavs = file.uavs.len();
    let origin = Origin::new(52.52, 13.405).unwrap();
    let expected = export::plan_waypoints(file);

    // GeoJSON: a FeatureCollection with one LineString per UAV.
    let gj = dir.join("plan.geojson");
    ok(
        dir,
        &[
            "export",
            s(plan),
            "--format",
            "geojson",
            "--origin",
            "52.52,13.405",
            "--out",
            s(&gj),
        ],
    );
    let g = read_json(&gj);
    assert_eq!(g["type"], "FeatureCollection");
    let features = g["features"].as_array().unwrap();
    assert_eq!(features.len(), uavs + file.metrics.per_node.len());
    for (f, (id, wps)) in features.iter().zip(&expected) {
        assert_eq!(f["type"], "Feature");
        assert_eq!(f["properties"]["kind"], "route");
        assert_eq!(f["properties"]["uav"], *id);
        assert_eq!(f["properties"]["planner"], "omaco");
        assert_eq!(f["properties"]["seed"], 3);
        assert_eq!(f["geometry"]["type"], "LineString");
        let coords = f["geometry"]["coordinates"].as_array().unwrap();
        assert_eq!(coords.len(), wps.len().max(2));
        for (c, w) in coords.iter().zip(wps) {
            let (lon, lat) = (c[0].as_f64().unwrap(), c[1].as_f64().unwrap());
            assert_eq!(c.as_array().unwrap().len(), 2);
            let (x, y) = origin.to_local(lat, lon);
            assert!(
                (x - w.x).abs() < 1e-6 && (y - w.y).abs() < 1e-6,
                "{c} vs {w:?}"
            );
        }
    }

    // QGC WPL: a folder with one file per UAV that parses back to the same waypoints.
    let folder = dir.join("missions");
    let out = ok(
        dir,
        &[
            "export",
            s(plan),
            "--format",
            "qgc-wpl",
            "--origin",
            "52.52,13.405",
            "--altitude",
            "40",
            "--out",
            s(&folder),
        ],
    );
    let mut names: Vec<String> = (1..=uavs).map(|m| format!("uav-{m}.waypoints")).collect();
    names.sort();
    assert_eq!(listing(&folder), names);
    assert!(out.stdout.contains("uav-1.waypoints"), "{}", out.stdout);
    for (id, wps) in &expected {
        let text = fs::read_to_string(folder.join(format!("uav-{id}.waypoints"))).unwrap();
        assert!(text.starts_with("QGC WPL 110\n"));
        let items = wpl::parse(&text).unwrap();
        let home = &items[0];
        assert!(home.current && home.frame == 0 && home.command == 16);
        // Takeoff, then the route's waypoints (speed items between them), then RTL.
        assert_eq!(items[1].command, 22);
        assert_eq!(items.last().unwrap().command, 20);
        let route: Vec<&wpl::WplItem> = items[2..].iter().filter(|it| it.command == 16).collect();
        assert_eq!(route.len(), wps.len());
        // UAV m flies 5 m above UAV m - 1 (the default --altitude-step).
        let layer = 40.0 + 5.0 * (id - 1) as f64;
        for (it, w) in route.iter().zip(wps) {
            assert!(!it.current && it.frame == 3 && it.command == 16 && it.autocontinue);
            assert_eq!(it.alt, layer);
            let (x, y) = origin.to_local(it.lat, it.lon);
            // 8 decimals of a degree: about a millimetre.
            assert!(
                (x - w.x).abs() < 0.01 && (y - w.y).abs() < 0.01,
                "{it:?} vs {w:?}"
            );
        }
        // Every task-node arrival of the path is a waypoint, in order.
        let path = &file.uavs[id - 1].path;
        let tasks: Vec<u32> = path
            .iter()
            .enumerate()
            .filter(|&(k, &v)| {
                (v as usize) < file.metrics.per_node.len() && (k == 0 || path[k - 1] != v)
            })
            .map(|(_, &v)| v)
            .collect();
        let wp_tasks: Vec<u32> = wps
            .iter()
            .map(|w| w.node)
            .filter(|&v| (v as usize) < file.metrics.per_node.len())
            .collect();
        assert_eq!(tasks, wp_tasks);
    }

    // CSV: every step of every UAV.
    let csv = dir.join("plan.csv");
    ok(
        dir,
        &["export", s(plan), "--format", "csv", "--out", s(&csv)],
    );
    let text = fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    assert_eq!(
        lines.next(),
        Some("uav,step,time_s,index,kind,label,x_m,y_m")
    );
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), uavs * file.horizon);
    let r = &rows[file.horizon + 4]; // UAV 2, step 5
    assert_eq!((r[0], r[1]), ("2", "5"));
    assert_eq!(r[2].parse::<f64>().unwrap(), 4.0 * file.step_seconds);
    let v = file.uavs[1].path[4];
    let node = &file.nodes[v as usize];
    assert_eq!(r[3], v.to_string());
    assert_eq!(r[5], node.label);
    assert_eq!(r[6].parse::<f64>().unwrap(), node.x);
    assert_eq!(r[7].parse::<f64>().unwrap(), node.y);
}

#[test]
fn pipeline_on_paper_complete_10() {
    let dir = TempDir::new().unwrap();
    let scenario = dir.path().join("complete.toml");
    fs::copy(COMPLETE, &scenario).unwrap();
    pipeline(dir.path(), &scenario, 10);
}

#[test]
fn pipeline_on_paper_incomplete_15() {
    let dir = TempDir::new().unwrap();
    let scenario = dir.path().join("incomplete.toml");
    fs::copy(INCOMPLETE, &scenario).unwrap();
    pipeline(dir.path(), &scenario, 15);
}

#[test]
fn pipeline_on_an_imported_grid() {
    let dir = TempDir::new().unwrap();
    let toml = dir.path().join("grid.toml");
    let out = ok(dir.path(), &["import-graph", GRID, "--out", s(&toml)]);
    assert!(out.stdout.contains("25 task nodes"), "{}", out.stdout);
    let text = fs::read_to_string(&toml).unwrap();
    // The defaults are in the file: scale and period rule in the header, M and K as keys.
    assert!(text.starts_with("# Imported from"), "{text}");
    assert!(
        text.contains("--scale 15 --period auto --uavs 3 --steps 500"),
        "{text}"
    );
    assert!(
        text.contains("uavs = 3\n") && text.contains("steps = 500\n"),
        "{text}"
    );
    assert_eq!(listing(dir.path()), vec!["grid.toml"]);
    pipeline(dir.path(), &toml, 25);

    // An imported scenario names no planner: solve takes omaco-ls, the default.
    let default = dir.path().join("default.json");
    let out = ok(
        dir.path(),
        &["solve", s(&toml), "--rollouts", "64", "--out", s(&default)],
    );
    assert!(
        out.stdout.contains("planner       omaco-ls"),
        "{}",
        out.stdout
    );
    assert_eq!(
        PlanFile::read(&default).unwrap().planner.params["effort"],
        64
    );

    // Explicit settings.
    let big = dir.path().join("grid-big.toml");
    ok(
        dir.path(),
        &[
            "import-graph",
            GRID,
            "--scale",
            "100",
            "--period",
            "900",
            "--uavs",
            "2",
            "--steps",
            "800",
            "--out",
            s(&big),
        ],
    );
    let text = fs::read_to_string(&big).unwrap();
    assert!(
        text.contains("uavs = 2\n") && text.contains("steps = 800\n"),
        "{text}"
    );
    assert!(text.contains("period = 900.0"), "{text}");
}

#[test]
fn solve_without_arguments_plans_the_builtin() {
    let dir = TempDir::new().unwrap();
    let out = ok(dir.path(), &["solve", "--ants", "2", "--iterations", "3"]);
    assert!(out.stdout.contains("paper-complete-10"), "{}", out.stdout);
    assert!(out.stdout.contains("planner       omaco"), "{}", out.stdout);
    assert!(out.stdout.contains("seed          1\n"), "{}", out.stdout);
    // Not a terminal: no progress bar on stderr.
    assert_eq!(out.stderr, "");
    assert_eq!(listing(dir.path()), vec!["paper-complete-10.plan.json"]);
    ok(dir.path(), &["verify", "paper-complete-10.plan.json"]);
    // A built-in may also be named.
    let out = ok(
        dir.path(),
        &[
            "solve",
            "paper-incomplete-15",
            "--planner",
            "aco",
            "--ants",
            "2",
            "--iterations",
            "3",
        ],
    );
    assert!(out.stdout.contains("planner       aco"), "{}", out.stdout);
    assert!(dir.path().join("paper-incomplete-15.plan.json").is_file());
}

#[test]
fn solve_timings_lists_every_phase_on_stderr_and_leaves_the_rest_alone() {
    let dir = TempDir::new().unwrap();
    let mut args = vec!["solve", COMPLETE, "--threads", "1", "--out", "a.json"];
    args.extend_from_slice(FAST);
    let plain = ok(dir.path(), &args);
    args[5] = "b.json";
    args.push("--timings");
    let timed = ok(dir.path(), &args);
    assert_eq!(
        fs::read(dir.path().join("a.json")).unwrap(),
        fs::read(dir.path().join("b.json")).unwrap()
    );
    // The summary is the same but for the time and the plan's name.
    let strip = |s: &str| {
        s.lines()
            .filter(|l| !l.starts_with("time") && !l.starts_with("plan "))
            .collect::<Vec<_>>()
            .join("\n")
    };
    assert_eq!(strip(&plain.stdout), strip(&timed.stdout));
    assert_eq!(plain.stderr, "");
    let lines: Vec<&str> = timed.stderr.lines().collect();
    assert_eq!(
        lines.first(),
        Some(&"timings (wall, ms)"),
        "{}",
        timed.stderr
    );
    let mut sum = 0.0;
    let mut names = Vec::new();
    for l in &lines[1..] {
        let (name, v) = l.trim().rsplit_once(' ').expect("name and value");
        let v: f64 = v.parse().expect("milliseconds");
        assert!(v >= 0.0, "{l}");
        if name.trim() == "total" {
            assert!((v - sum).abs() < 0.1, "total {v} vs sum {sum}");
        } else {
            sum += v;
        }
        names.push(name.trim().to_string());
    }
    for phase in [
        "start-up",
        "scenario",
        "discretisation",
        "search",
        "plan metrics",
        "plan file",
        "total",
    ] {
        assert!(names.iter().any(|n| n == phase), "no {phase}: {names:?}");
    }
}

#[test]
fn same_seed_same_plan_whatever_the_threads() {
    let dir = TempDir::new().unwrap();
    let run_with = |t: &str, name: &str| {
        let mut args = vec![
            "solve",
            COMPLETE,
            "--seed",
            "7",
            "--threads",
            t,
            "--out",
            name,
        ];
        args.extend_from_slice(FAST);
        ok(dir.path(), &args);
        fs::read(dir.path().join(name)).unwrap()
    };
    let one = run_with("1", "t1.json");
    let two = run_with("2", "t2.json");
    assert!(
        one == two,
        "plans differ between --threads 1 and --threads 2"
    );
    let other = {
        let mut args = vec!["solve", COMPLETE, "--seed", "8", "--out", "s8.json"];
        args.extend_from_slice(FAST);
        ok(dir.path(), &args);
        fs::read(dir.path().join("s8.json")).unwrap()
    };
    assert!(one != other, "seeds 7 and 8 gave the same plan");
}

/// A solved plan in `dir`, as JSON.
fn solved(dir: &Path) -> (PathBuf, Value) {
    let plan = dir.join("plan.json");
    let mut args = vec!["solve", COMPLETE, "--out", "plan.json"];
    args.extend_from_slice(FAST);
    ok(dir, &args);
    let v = read_json(&plan);
    (plan, v)
}

#[test]
fn verify_names_a_teleport_as_constraint_6() {
    let dir = TempDir::new().unwrap();
    let (_, mut v) = solved(dir.path());
    // UAV 1 jumps at step 101 to a node that is not adjacent to where it is at step 100.
    let here = v["uavs"][0]["path"][99].as_u64().unwrap();
    let adjacent = |a: u64, b: u64| {
        v["edges"].as_array().unwrap().iter().any(|e| {
            let (x, y) = (e[0].as_u64().unwrap(), e[1].as_u64().unwrap());
            (x, y) == (a, b) || (x, y) == (b, a)
        })
    };
    let n = v["nodes"].as_array().unwrap().len() as u64;
    let far = (0..n).find(|&t| t != here && !adjacent(here, t)).unwrap();
    v["uavs"][0]["path"][100] = Value::from(far);
    let bad_plan = dir.path().join("teleport.json");
    fs::write(&bad_plan, serde_json::to_string(&v).unwrap()).unwrap();
    let out = run(dir.path(), &["verify", s(&bad_plan)]);
    assert_eq!(out.code, 1, "{out:?}");
    assert!(
        out.stdout.contains("constraint (6) step 101 UAV 1"),
        "{}",
        out.stdout
    );
    assert!(
        out.stdout.contains("result        FAILED"),
        "{}",
        out.stdout
    );
}

#[test]
fn verify_refuses_an_edited_claim() {
    let dir = TempDir::new().unwrap();
    let (_, mut v) = solved(dir.path());
    let j1 = v["metrics"]["j1"].as_f64().unwrap();
    v["metrics"]["j1"] = Value::from(j1 + 0.125);
    let edited = dir.path().join("edited.json");
    fs::write(&edited, serde_json::to_string_pretty(&v).unwrap()).unwrap();
    let out = run(dir.path(), &["verify", s(&edited)]);
    assert_eq!(out.code, 1, "{out:?}");
    assert!(out.stdout.contains("violations    0"), "{}", out.stdout);
    assert!(out.stdout.contains("j1: file says"), "{}", out.stdout);
    assert!(out.stdout.contains("claims do not hold"), "{}", out.stdout);
}

#[test]
fn bad_inputs_give_one_line_and_exit_2() {
    let dir = TempDir::new().unwrap();
    let d = dir.path();
    let base = fs::read_to_string(COMPLETE).unwrap();

    // Unknown key, with the file, the key and the line.
    let unknown = base.replacen("speed = 8.0", "speed = 8.0\nsped = 9.0", 1);
    let line = unknown.lines().position(|l| l.starts_with("sped")).unwrap() + 1;
    fs::write(d.join("unknown.toml"), &unknown).unwrap();
    bad(
        d,
        &["solve", "unknown.toml"],
        &[
            &format!("unknown.toml:{line}:"),
            "world.sped",
            "unknown key",
        ],
    );

    // Duplicate node id.
    let dup = base.replacen("id = \"2\"", "id = \"1\"", 1);
    fs::write(d.join("dup.toml"), &dup).unwrap();
    bad(
        d,
        &["solve", "dup.toml"],
        &["dup.toml:", "\"1\"", "used twice"],
    );

    // A missing file, a directory, for every command that reads one.
    bad(
        d,
        &["solve", "missing.toml"],
        &["missing.toml", "no such file"],
    );
    bad(d, &["solve", s(d)], &["is a directory"]);
    bad(
        d,
        &["compare", "missing.toml"],
        &["missing.toml", "no such file"],
    );
    for cmd in ["verify", "evaluate"] {
        bad(d, &[cmd, "missing.json"], &["missing.json", "no such file"]);
        bad(d, &[cmd, s(d)], &["is a directory", "plan file"]);
    }
    bad(
        d,
        &["plot", "missing.json", "--out", "figs"],
        &["missing.json"],
    );
    bad(
        d,
        &[
            "export",
            "missing.json",
            "--format",
            "csv",
            "--out",
            "x.csv",
        ],
        &["missing.json"],
    );
    bad(
        d,
        &["import-graph", "missing.graph", "--out", "x.toml"],
        &["missing.graph", "no such file"],
    );
    bad(
        d,
        &["import-graph", s(d), "--out", "x.toml"],
        &["is a directory"],
    );

    // A plan file of another format version, and one that is not JSON.
    let (plan, mut v) = solved(d);
    v["format"] = Value::from("omaco-plan/2");
    fs::write(d.join("v2.json"), serde_json::to_string(&v).unwrap()).unwrap();
    for cmd in ["verify", "evaluate"] {
        bad(
            d,
            &[cmd, "v2.json"],
            &["v2.json", "omaco-plan/2", "omaco-plan/1"],
        );
    }
    fs::write(d.join("broken.json"), "{\n  \"format\": ").unwrap();
    bad(
        d,
        &["verify", "broken.json"],
        &["broken.json:", "not a valid plan file"],
    );

    // Unknown planners, from a flag and from the scenario.
    bad(
        d,
        &["solve", "--planner", "nope"],
        &["--planner", "unknown planner \"nope\"", "omaco"],
    );
    bad(
        d,
        &["compare", "--planners", "omaco,nope", "--seeds", "1"],
        &["unknown planner \"nope\""],
    );
    let named = base.replacen("name = \"omaco\"", "name = \"nope\"", 1);
    fs::write(d.join("named.toml"), &named).unwrap();
    bad(
        d,
        &["solve", "named.toml"],
        &["named.toml", "solver.name", "unknown planner"],
    );

    // Bad flag values.
    bad(d, &["solve", "--ants", "0"], &["--ants", "at least 1"]);
    bad(
        d,
        &["solve", "--ants", "100000000000"],
        &["--ants", "at most"],
    );
    bad(
        d,
        &["compare", "--seeds", "100000000"],
        &["--seeds", "at most"],
    );
    bad(d, &["solve", "--iterations", "-3"], &["--iterations"]);
    bad(d, &["solve", "--seed", "x"], &["--seed"]);
    bad(d, &["solve", "--threads", "0"], &["--threads"]);
    bad(d, &["solve", "--bogus"], &["--bogus"]);
    bad(
        d,
        &["evaluate", s(&plan), "--reading", "tail"],
        &["--reading", "with-tail"],
    );
    bad(d, &["compare", "--format", "xml"], &["--format"]);
    bad(
        d,
        &["export", s(&plan), "--format", "kml", "--out", "x"],
        &["--format", "geojson"],
    );
    bad(
        d,
        &[
            "export",
            s(&plan),
            "--format",
            "csv",
            "--origin",
            "91,0",
            "--out",
            "x",
        ],
        &["--origin", "latitude"],
    );
    bad(
        d,
        &[
            "export",
            s(&plan),
            "--format",
            "qgc-wpl",
            "--altitude",
            "-5",
            "--out",
            "x",
        ],
        &["--altitude"],
    );
    bad(
        d,
        &["import-graph", GRID, "--period", "-1", "--out", "x.toml"],
        &["--period"],
    );
    bad(
        d,
        &["import-graph", GRID, "--scale", "0", "--out", "x.toml"],
        &["--scale"],
    );
    bad(
        d,
        &["import-graph", GRID, "--uavs", "26", "--out", "x.toml"],
        &["--uavs", "25 task nodes"],
    );
    bad(
        d,
        &[
            "import-graph",
            GRID,
            "--scale",
            "100",
            "--steps",
            "5",
            "--out",
            "x.toml",
        ],
        &["--steps", "too few"],
    );
    bad(d, &[], &["subcommand"]);
    bad(d, &["frobnicate"], &["frobnicate"]);

    // A directory where an output file is expected.
    fs::create_dir(d.join("somedir")).unwrap();
    bad(
        d,
        &["solve", "--out", "somedir"],
        &["somedir", "is a directory"],
    );
    bad(
        d,
        &[
            "export",
            s(&plan),
            "--format",
            "geojson",
            "--out",
            "somedir",
        ],
        &["is a directory"],
    );
    fs::write(d.join("afile"), "x").unwrap();
    bad(
        d,
        &["export", s(&plan), "--format", "qgc-wpl", "--out", "afile"],
        &["afile", "folder"],
    );

    // Nothing was written by any failed command.
    let mut expected = vec![
        "afile",
        "broken.json",
        "dup.toml",
        "named.toml",
        "plan.json",
        "somedir",
        "unknown.toml",
        "v2.json",
    ];
    expected.sort();
    assert_eq!(listing(d), expected);
    assert!(listing(&d.join("somedir")).is_empty());
}

#[test]
fn failed_writes_leave_no_partial_output() {
    let dir = TempDir::new().unwrap();
    let d = dir.path();
    let (plan, _) = solved(d);
    let before = listing(d);

    // Into a folder that does not exist.
    bad(
        d,
        &["solve", "--out", "nowhere/p.json", "--quiet"],
        &["nowhere", "does not exist"],
    );
    for (fmt, out) in [
        ("geojson", "nowhere/p.geojson"),
        ("csv", "nowhere/p.csv"),
        ("qgc-wpl", "nowhere/m"),
    ] {
        bad(
            d,
            &["export", s(&plan), "--format", fmt, "--out", out],
            &["nowhere", "does not exist"],
        );
    }
    bad(
        d,
        &["plot", s(&plan), "--out", "nowhere/figs"],
        &["nowhere", "does not exist"],
    );
    bad(
        d,
        &["import-graph", GRID, "--out", "nowhere/g.toml"],
        &["nowhere", "does not exist"],
    );
    assert_eq!(listing(d), before);

    // A write that fails after the file was produced (the rename) is covered by
    // `planfile::tests::failed_write_leaves_nothing` in the model crate.
}

#[test]
fn overwriting_keeps_every_file_whole() {
    let dir = TempDir::new().unwrap();
    let d = dir.path();
    let (plan, _) = solved(d);
    // A second export into an existing folder replaces its files, leaves others alone.
    ok(
        d,
        &["export", s(&plan), "--format", "qgc-wpl", "--out", "m"],
    );
    fs::write(d.join("m/notes.txt"), "mine").unwrap();
    ok(
        d,
        &["export", s(&plan), "--format", "qgc-wpl", "--out", "m"],
    );
    assert_eq!(
        listing(&d.join("m")),
        vec![
            "notes.txt",
            "uav-1.waypoints",
            "uav-2.waypoints",
            "uav-3.waypoints"
        ]
    );
    // No staging folder or temporary file is left behind.
    assert_eq!(listing(d), vec!["m", "plan.json"]);
}

#[test]
fn compare_tabulates_every_planner() {
    let dir = TempDir::new().unwrap();
    let d = dir.path();
    let md = ok(
        d,
        &[
            "compare",
            "--planners",
            "omaco,aco,random",
            "--seeds",
            "2",
            "--ants",
            "3",
            "--iterations",
            "4",
            "--quiet",
        ],
    );
    let rows: Vec<&str> = md.stdout.lines().filter(|l| l.starts_with("| ")).collect();
    assert_eq!(rows.len(), 4, "{}", md.stdout); // header + 3 planners
    assert!(
        rows[0].contains("J1") && rows[0].contains("ms/run"),
        "{}",
        rows[0]
    );
    for (row, p) in rows[1..].iter().zip(["omaco", "aco", "random"]) {
        assert!(row.starts_with(&format!("| {p} | 2 | ")), "{row}");
        assert!(row.contains(" ± "), "{row}");
    }
    let csv = ok(
        d,
        &[
            "compare",
            COMPLETE,
            "--planners",
            "omaco,cyclic",
            "--seeds",
            "2",
            "--ants",
            "3",
            "--iterations",
            "4",
            "--format",
            "csv",
        ],
    );
    let lines: Vec<&str> = csv.stdout.lines().collect();
    assert_eq!(lines.len(), 3, "{}", csv.stdout);
    assert!(
        lines[0].starts_with("planner,runs,j1_mean,j1_sd,"),
        "{}",
        lines[0]
    );
    assert!(lines[1].starts_with("omaco,2,"), "{}", lines[1]);
    assert!(lines[2].starts_with("cyclic,2,"), "{}", lines[2]);
    let header = lines[0].split(',').count();
    assert!(lines[1..].iter().all(|l| l.split(',').count() == header));
    assert!(listing(d).is_empty(), "compare writes no file");
}

#[test]
fn plot_writes_the_three_figures() {
    let dir = TempDir::new().unwrap();
    let d = dir.path();
    let (plan, _) = solved(d);
    let out = ok(d, &["plot", s(&plan), "--out", "figs"]);
    let names = [
        "graph.png",
        "graph.svg",
        "paths.png",
        "paths.svg",
        "periods.png",
        "periods.svg",
        "timeline.png",
        "timeline.svg",
    ];
    assert_eq!(listing(&d.join("figs")), names);
    for n in names {
        assert!(out.stdout.contains(&format!("figs/{n}")), "{}", out.stdout);
        assert!(fs::metadata(d.join("figs").join(n)).unwrap().len() > 100);
    }
    assert_eq!(listing(d), vec!["figs", "plan.json"]);
    // Into an existing folder, here the current one: no staging folder is left.
    ok(d, &["plot", s(&plan), "--out", "."]);
    let mut all: Vec<&str> = names.to_vec();
    all.extend(["figs", "plan.json"]);
    all.sort();
    assert_eq!(listing(d), all);
}

#[test]
fn help_on_every_command_and_version() {
    let dir = TempDir::new().unwrap();
    let d = dir.path();
    let top = ok(d, &["--help"]);
    assert!(top.stdout.contains("Examples:"), "{}", top.stdout);
    for cmd in [
        "solve",
        "verify",
        "evaluate",
        "compare",
        "plot",
        "export",
        "import-graph",
        "view",
    ] {
        let h = ok(d, &[cmd, "--help"]);
        assert!(h.stdout.contains("Example"), "{cmd}: {}", h.stdout);
        assert!(
            h.stdout.contains(&format!("omaco {cmd}")),
            "{cmd}: {}",
            h.stdout
        );
    }
    let solve = ok(d, &["solve", "--help"]).stdout;
    assert!(solve.contains("<scenario name>.plan.json"), "{solve}");
    let v = ok(d, &["--version"]);
    assert_eq!(
        v.stdout.trim(),
        format!("omaco {}", env!("CARGO_PKG_VERSION"))
    );
}

#[test]
fn pheromone_flag_and_key_reach_the_plan_file_with_its_history() {
    let dir = TempDir::new().unwrap();
    let d = dir.path();
    let layout = |name: &str| {
        let v = read_json(&d.join(name));
        v["planner"]["params"]["layout"]
            .as_str()
            .unwrap_or("")
            .to_string()
    };
    let mut args = vec!["solve", COMPLETE, "--out", "shared.json"];
    args.extend_from_slice(FAST);
    ok(d, &args);
    assert_eq!(layout("shared.json"), "shared");
    let mut args = vec![
        "solve",
        COMPLETE,
        "--pheromone",
        "per-uav",
        "--out",
        "per.json",
    ];
    args.extend_from_slice(FAST);
    ok(d, &args);
    assert_eq!(layout("per.json"), "per-uav");
    // The scenario's key, and the flag over it.
    let text = fs::read_to_string(COMPLETE).unwrap() + "";
    let with_key = if text.contains("[solver]") {
        text.replacen("[solver]", "[solver]\npheromone = \"per-uav\"", 1)
    } else {
        text + "\n[solver]\npheromone = \"per-uav\"\n"
    };
    fs::write(d.join("site.toml"), with_key).unwrap();
    let mut args = vec!["solve", "site.toml", "--out", "key.json"];
    args.extend_from_slice(FAST);
    ok(d, &args);
    assert_eq!(layout("key.json"), "per-uav");
    let mut args = vec![
        "solve",
        "site.toml",
        "--pheromone",
        "shared",
        "--out",
        "flag.json",
    ];
    args.extend_from_slice(FAST);
    ok(d, &args);
    assert_eq!(layout("flag.json"), "shared");
    bad(
        d,
        &["solve", COMPLETE, "--pheromone", "both"],
        &["--pheromone"],
    );
    let broken = fs::read_to_string(d.join("site.toml"))
        .unwrap()
        .replace("pheromone = \"per-uav\"", "pheromone = \"per uav\"");
    fs::write(d.join("broken.toml"), broken).unwrap();
    bad(
        d,
        &["solve", "broken.toml"],
        &["solver.pheromone", "per uav"],
    );
    // The history: one best J per iteration, its first entry, the iteration of the best.
    let file = PlanFile::read(&d.join("shared.json")).unwrap();
    let h = file.history.as_ref().expect("solve writes the history");
    assert_eq!(h.best_per_iteration.len(), 10);
    assert_eq!(h.first_iteration_j, h.best_per_iteration[0]);
    assert_eq!(*h.best_per_iteration.last().unwrap(), file.metrics.j);
    let first = h
        .best_per_iteration
        .iter()
        .position(|&j| j == file.metrics.j)
        .unwrap();
    assert_eq!(h.best_iteration, first + 1);
    let out = ok(d, &["verify", "shared.json"]);
    assert!(out.stdout.contains("0 mismatch"), "{}", out.stdout);
    let mut args = vec!["compare", COMPLETE, "--planners", "aco", "--seeds", "1"];
    args.extend_from_slice(&[
        "--pheromone",
        "per-uav",
        "--ants",
        "2",
        "--iterations",
        "2",
        "--quiet",
    ]);
    ok(d, &args);
}
