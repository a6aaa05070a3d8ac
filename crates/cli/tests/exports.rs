//! Round trips of every exporter, each read back by a reader written here (or by the
//! `geojson` crate), independent of the exporters' own code: WPL 110 missions and
//! QGroundControl `.plan` files are parsed, flown under the mission model (constant speed
//! per leg) and their arrival times compared with the plan's steps; GeoJSON and CSV are
//! read back and compared with the plan file. On both paper scenarios and a generated
//! 150-node grid.

use std::fs;
use std::path::{Path, PathBuf};

use omaco_cli::mission::ARRIVAL_TOLERANCE_S;
use omaco_model::PlanFile;
use omaco_model::planfile::NodeKind;
use serde_json::Value;
use tempfile::TempDir;

mod common;
use common::{COMPLETE, INCOMPLETE, ok, run};

const CLI_DOC: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../docs/cli.md");

/// WGS84 equatorial radius: the documented conversion, written again here.
const R: f64 = 6_378_137.0;

#[track_caller]
fn bad(dir: &Path, args: &[&str], needles: &[&str]) {
    let out = run(dir, args);
    assert_eq!(out.code, 2, "omaco {args:?}: {out:?}");
    let line = out.stderr.trim_end();
    assert_eq!(line.lines().count(), 1, "not one line: {line:?}");
    for n in needles {
        assert!(line.contains(n), "{line:?} lacks {n:?}");
    }
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// A 15 x 10 grid of task nodes 80 m apart (two segments per edge), three UAVs at three
/// corners of the map.
fn grid_150(dir: &Path) -> PathBuf {
    use std::fmt::Write;
    let mut t = String::from(
        "name = \"grid-150\"\n[world]\nsegment_length = 40.0\nspeed = 8.0\n\
         [fleet]\nuavs = 3\nstarts = [\"n0_0\", \"n14_9\", \"n7_5\"]\n\
         [horizon]\nsteps = 400\n[cost]\nweight = 0.6\nreading = \"paper\"\n",
    );
    for i in 0..15 {
        for j in 0..10 {
            let _ = write!(
                t,
                "[[nodes]]\nid = \"n{i}_{j}\"\nx = {}\ny = {}\nperiod = 1500.0\n",
                i * 80,
                j * 80
            );
        }
    }
    for i in 0..15 {
        for j in 0..10 {
            if i + 1 < 15 {
                let _ = write!(
                    t,
                    "[[graph.edges]]\na = \"n{i}_{j}\"\nb = \"n{}_{j}\"\n",
                    i + 1
                );
            }
            if j + 1 < 10 {
                let _ = write!(
                    t,
                    "[[graph.edges]]\na = \"n{i}_{j}\"\nb = \"n{i}_{}\"\n",
                    j + 1
                );
            }
        }
    }
    let p = dir.join("grid-150.toml");
    fs::write(&p, t).unwrap();
    p
}

fn solve(dir: &Path, scenario: &Path) -> (PathBuf, PlanFile) {
    let plan = dir.join("plan.json");
    ok(
        dir,
        &[
            "solve",
            s(scenario),
            "--seed",
            "2",
            "--ants",
            "3",
            "--iterations",
            "4",
            "--quiet",
            "--out",
            s(&plan),
        ],
    );
    let file = PlanFile::read(&plan).unwrap();
    (plan, file)
}

/// One mission item, as both readers below give it.
#[derive(Debug, Clone, PartialEq)]
struct Item {
    seq: usize,
    frame: u64,
    command: u64,
    params: [f64; 4],
    lat: f64,
    lon: f64,
    alt: f64,
}

/// A reader of the WPL 110 text format: header, then 12 fields per line.
fn read_wpl(text: &str) -> Vec<Item> {
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("QGC WPL 110"));
    lines
        .filter(|l| !l.trim().is_empty())
        .enumerate()
        .map(|(i, l)| {
            let f: Vec<&str> = l.split('\t').collect();
            assert_eq!(f.len(), 12, "{l:?}");
            let n = |k: usize| f[k].parse::<f64>().unwrap_or_else(|_| panic!("{l:?}"));
            assert_eq!(f[0].parse::<usize>().unwrap(), i, "{l:?}");
            assert_eq!(f[1], if i == 0 { "1" } else { "0" }, "current: {l:?}");
            assert_eq!(f[11], "1", "autocontinue: {l:?}");
            Item {
                seq: i,
                frame: f[2].parse().unwrap(),
                command: f[3].parse().unwrap(),
                params: [n(4), n(5), n(6), n(7)],
                lat: n(8),
                lon: n(9),
                alt: n(10),
            }
        })
        .collect()
}

/// A reader of QGroundControl's `.plan`, checking the field set QGC writes; returns the
/// home as item 0 followed by the mission items.
fn read_qgc_plan(v: &Value) -> Vec<Item> {
    assert_eq!(v["fileType"], "Plan");
    assert_eq!(v["version"], 1);
    assert!(v["groundStation"].is_string());
    for (key, list) in [
        ("geoFence", "circles"),
        ("geoFence", "polygons"),
        ("rallyPoints", "points"),
    ] {
        assert_eq!(v[key]["version"], 2, "{key}");
        assert!(v[key][list].is_array(), "{key}.{list}");
    }
    let m = &v["mission"];
    assert_eq!(m["version"], 2);
    for key in ["firmwareType", "vehicleType"] {
        assert!(m[key].is_u64(), "{key}");
    }
    for key in ["cruiseSpeed", "hoverSpeed"] {
        assert!(m[key].as_f64().unwrap() > 0.0, "{key}");
    }
    let home = m["plannedHomePosition"].as_array().unwrap();
    assert_eq!(home.len(), 3);
    let mut items = vec![Item {
        seq: 0,
        frame: 0,
        command: 16,
        params: [0.0; 4],
        lat: home[0].as_f64().unwrap(),
        lon: home[1].as_f64().unwrap(),
        alt: home[2].as_f64().unwrap(),
    }];
    for (i, it) in m["items"].as_array().unwrap().iter().enumerate() {
        assert_eq!(it["type"], "SimpleItem");
        assert_eq!(it["autoContinue"], true);
        assert_eq!(it["doJumpId"].as_u64().unwrap() as usize, i + 1);
        let p = it["params"].as_array().unwrap();
        assert_eq!(p.len(), 7, "{it}");
        let n = |k: usize| p[k].as_f64().unwrap_or(f64::NAN);
        items.push(Item {
            seq: i + 1,
            frame: it["frame"].as_u64().unwrap(),
            command: it["command"].as_u64().unwrap(),
            params: [n(0), n(1), n(2), n(3)],
            lat: n(4),
            lon: n(5),
            alt: n(6),
        });
    }
    items
}

/// Local metres of a position around the origin (the documented equirectangular rule).
fn local(origin: (f64, f64), lat: f64, lon: f64) -> (f64, f64) {
    let mut dlon = lon - origin.1;
    if dlon > 180.0 {
        dlon -= 360.0;
    } else if dlon < -180.0 {
        dlon += 360.0;
    }
    (
        dlon.to_radians() * R * origin.0.to_radians().cos(),
        (lat - origin.0).to_radians() * R,
    )
}

/// Checks the structure of one UAV's mission and flies it: takeoff to `altitude`, speed
/// items, route waypoints, the end item. Returns the largest |arrival - plan time| over the
/// route's waypoints and the home position in local metres.
fn fly(
    items: &[Item],
    file: &PlanFile,
    m: usize,
    origin: (f64, f64),
    altitude: f64,
    end: u64,
) -> (f64, (f64, f64)) {
    let c = file.step_seconds;
    let path = &file.uavs[m].path;
    let home = &items[0];
    assert_eq!((home.frame, home.command), (0, 16));
    let takeoff = &items[1];
    assert_eq!((takeoff.command, takeoff.frame), (22, 3), "{takeoff:?}");
    assert_eq!(takeoff.alt, altitude);
    assert_eq!(items.last().unwrap().command, end);
    let route_end = items.len() - 1;
    let mut speed = f64::NAN;
    let mut t = 0.0;
    let mut prev: Option<(f64, f64)> = None;
    let mut k = 0; // 0-based step of the last waypoint
    let mut worst: f64 = 0.0;
    let mut task_arrivals = 0;
    for it in &items[2..route_end] {
        match it.command {
            178 => {
                assert_eq!(it.frame, 2);
                assert_eq!(it.params[0], 1.0, "ground speed");
                speed = it.params[1];
                assert!(speed > 0.0 && speed.is_finite(), "{it:?}");
            }
            16 => {
                assert_eq!(it.frame, 3);
                assert_eq!(it.alt, altitude, "one layer per UAV");
                let p = local(origin, it.lat, it.lon);
                let at = |k0: usize| {
                    let n = &file.nodes[path[k0] as usize];
                    (n.x - p.0).hypot(n.y - p.1) < 0.05
                };
                if let Some(q) = prev {
                    assert!(speed.is_finite(), "a speed is set before the first leg");
                    t += (p.0 - q.0).hypot(p.1 - q.1) / speed;
                    // The next step after the last waypoint's stay where the UAV is here.
                    k = (k + 1..path.len())
                        .find(|&k0| at(k0) && path[k0] != path[k0 - 1])
                        .unwrap_or_else(|| panic!("UAV {m}: waypoint {it:?} is not on the path"));
                } else {
                    assert!(at(0), "the route starts where the plan does");
                }
                worst = worst.max((t - k as f64 * c).abs());
                if (path[k] as usize) < file.metrics.per_node.len() {
                    task_arrivals += 1;
                }
                // The hold is the stay.
                let stay = path[k + 1..].iter().take_while(|&&v| v == path[k]).count();
                assert_eq!(it.params[0], stay as f64 * c, "{it:?}");
                t += it.params[0];
                k += stay;
                prev = Some(p);
            }
            other => panic!("unexpected command {other} in the route: {it:?}"),
        }
    }
    // Every arrival at a task node of the plan is a waypoint of the mission.
    let expected = (0..path.len())
        .filter(|&k0| {
            (path[k0] as usize) < file.metrics.per_node.len()
                && (k0 == 0 || path[k0 - 1] != path[k0])
        })
        .count();
    assert_eq!(task_arrivals, expected, "UAV {m}");
    (worst, local(origin, home.lat, home.lon))
}

/// Both mission formats of `plan`, read back and flown; the report on stdout agrees.
fn missions_round_trip(dir: &Path, plan: &Path, file: &PlanFile) {
    let origin = (52.52, 13.405);
    let uavs = file.uavs.len();
    let wpl = ok(
        dir,
        &[
            "export",
            s(plan),
            "--format",
            "qgc-wpl",
            "--origin",
            "52.52,13.405",
            "--altitude",
            "30",
            "--altitude-step",
            "5",
            "--out",
            "wpl",
        ],
    );
    let qgc = ok(
        dir,
        &[
            "export",
            s(plan),
            "--format",
            "qgc-plan",
            "--origin",
            "52.52,13.405",
            "--altitude",
            "30",
            "--altitude-step",
            "5",
            "--out",
            "qgc",
        ],
    );
    let mut homes = Vec::new();
    for (m, u) in file.uavs.iter().enumerate() {
        let altitude = 30.0 + 5.0 * m as f64;
        let text =
            fs::read_to_string(dir.join("wpl").join(format!("uav-{}.waypoints", u.id))).unwrap();
        let a = read_wpl(&text);
        let (worst, home) = fly(&a, file, m, origin, altitude, 20);
        assert!(worst <= ARRIVAL_TOLERANCE_S, "UAV {}: {worst} s", u.id);
        homes.push(home);
        let json: Value = serde_json::from_str(
            &fs::read_to_string(dir.join("qgc").join(format!("uav-{}.plan", u.id))).unwrap(),
        )
        .unwrap();
        let b = read_qgc_plan(&json);
        let (worst_b, _) = fly(&b, file, m, origin, altitude, 20);
        assert!(worst_b <= ARRIVAL_TOLERANCE_S, "UAV {}: {worst_b} s", u.id);
        // The two formats hold the same mission (WPL rounds positions to 1e-8 degrees).
        assert_eq!(a.len(), b.len());
        for (x, y) in a.iter().zip(&b) {
            assert_eq!(
                (x.seq, x.frame, x.command, x.params),
                (y.seq, y.frame, y.command, y.params)
            );
            assert!(
                (x.lat - y.lat).abs() < 1e-8 && (x.lon - y.lon).abs() < 1e-8,
                "{x:?} {y:?}"
            );
            assert!((x.alt - y.alt).abs() < 1e-3 || x.seq == 0);
        }
        // The report names the UAV, its legs and its arrival error.
        for out in [&wpl.stdout, &qgc.stdout] {
            assert!(out.contains(&format!("UAV {}: ", u.id)), "{out}");
            assert!(out.contains("max arrival error"), "{out}");
            assert!(out.contains("turns sharper than 90°"), "{out}");
        }
    }
    // Homes apart, so that climb-outs from a shared start are separated.
    for i in 0..uavs {
        for j in 0..i {
            let d = (homes[i].0 - homes[j].0).hypot(homes[i].1 - homes[j].1);
            assert!(d > 5.0, "homes of UAVs {i} and {j} are {d} m apart");
        }
    }
}

/// GeoJSON through the `geojson` crate: routes with steps and times parallel to the
/// coordinates, task nodes as points with their period and label.
fn geojson_round_trip(dir: &Path, plan: &Path, file: &PlanFile, origin_arg: &str) -> usize {
    use geojson::{GeoJson, Value as G};
    ok(
        dir,
        &[
            "export",
            s(plan),
            "--format",
            "geojson",
            "--origin",
            origin_arg,
            "--out",
            "plan.geojson",
        ],
    );
    let text = fs::read_to_string(dir.join("plan.geojson")).unwrap();
    let parsed: GeoJson = text.parse().expect("valid GeoJSON");
    let GeoJson::FeatureCollection(fc) = parsed else {
        panic!("not a FeatureCollection")
    };
    let origin: Vec<f64> = origin_arg.split(',').map(|x| x.parse().unwrap()).collect();
    let origin = (origin[0], origin[1]);
    let tasks: Vec<_> = file
        .nodes
        .iter()
        .filter(|n| n.kind == NodeKind::Task)
        .collect();
    assert_eq!(fc.features.len(), file.uavs.len() + tasks.len());
    let mut split = 0;
    for (m, f) in fc.features[..file.uavs.len()].iter().enumerate() {
        let props = f.properties.as_ref().unwrap();
        assert_eq!(props["kind"], "route");
        assert_eq!(props["uav"], file.uavs[m].id);
        let geometry = f
            .geometry
            .as_ref()
            .expect("a path of 400 steps has a geometry");
        let lines: Vec<Vec<Vec<f64>>> = match &geometry.value {
            G::LineString(l) => vec![l.clone()],
            G::MultiLineString(l) => {
                split += 1;
                l.clone()
            }
            other => panic!("{other:?}"),
        };
        let (steps, times): (Vec<Vec<Value>>, Vec<Vec<Value>>) = if lines.len() == 1 {
            (
                vec![props["steps"].as_array().unwrap().clone()],
                vec![props["times_s"].as_array().unwrap().clone()],
            )
        } else {
            let nest = |v: &Value| -> Vec<Vec<Value>> {
                v.as_array()
                    .unwrap()
                    .iter()
                    .map(|p| p.as_array().unwrap().clone())
                    .collect()
            };
            (nest(&props["steps"]), nest(&props["times_s"]))
        };
        assert_eq!(steps.len(), lines.len());
        let path = &file.uavs[m].path;
        for ((line, st), ti) in lines.iter().zip(&steps).zip(&times) {
            assert!(line.len() >= 2, "no empty or one-point lines");
            assert_eq!(line.len(), st.len());
            assert_eq!(line.len(), ti.len());
            for w in line.windows(2) {
                assert!(
                    (w[1][0] - w[0][0]).abs() <= 180.0,
                    "a segment across the antimeridian"
                );
            }
            for ((pos, k), t) in line.iter().zip(st).zip(ti) {
                assert!((-180.0..=180.0).contains(&pos[0]) && pos[1].abs() <= 90.0);
                let k = k.as_f64().unwrap();
                assert!((t.as_f64().unwrap() - (k - 1.0) * file.step_seconds).abs() < 1e-9);
                if k.fract() == 0.0 {
                    // A vertex of the path: at the plan's node of that step.
                    let n = &file.nodes[path[k as usize - 1] as usize];
                    let (x, y) = local(origin, pos[1], pos[0]);
                    assert!(
                        (x - n.x).abs() < 1e-4 && (y - n.y).abs() < 1e-4,
                        "{pos:?} vs {n:?}"
                    );
                } else {
                    // Added where the line meets the antimeridian.
                    assert_eq!(pos[0].abs(), 180.0, "{pos:?}");
                }
            }
        }
    }
    for (f, n) in fc.features[file.uavs.len()..].iter().zip(&tasks) {
        let props = f.properties.as_ref().unwrap();
        assert_eq!(props["kind"], "task");
        assert_eq!(props["label"], n.label.as_str());
        assert_eq!(props["index"], n.index);
        assert_eq!(props["period_s"].as_f64(), n.period);
        let G::Point(p) = &f.geometry.as_ref().unwrap().value else {
            panic!("task node not a Point")
        };
        let (x, y) = local(origin, p[1], p[0]);
        assert!((x - n.x).abs() < 1e-4 && (y - n.y).abs() < 1e-4);
    }
    split
}

/// The CSV read back: units in the header, a kind column, unique node indices, lat/lon.
fn csv_round_trip(dir: &Path, plan: &Path, file: &PlanFile) {
    ok(
        dir,
        &[
            "export",
            s(plan),
            "--format",
            "csv",
            "--origin",
            "52.52,13.405",
            "--out",
            "steps.csv",
        ],
    );
    let text = fs::read_to_string(dir.join("steps.csv")).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(
        header,
        [
            "uav", "step", "time_s", "index", "kind", "label", "x_m", "y_m", "lat_deg", "lon_deg"
        ]
    );
    let mut rows = 0;
    for (r, line) in lines.enumerate() {
        let f: Vec<&str> = line.split(',').collect();
        assert_eq!(f.len(), header.len(), "{line}");
        let (m, k0) = (r / file.horizon, r % file.horizon);
        assert_eq!(f[0], file.uavs[m].id.to_string());
        assert_eq!(f[1], (k0 + 1).to_string());
        let v = file.uavs[m].path[k0] as usize;
        let n = &file.nodes[v];
        assert_eq!(f[3].parse::<usize>().unwrap(), v);
        assert_eq!(
            f[4],
            if n.kind == NodeKind::Task {
                "task"
            } else {
                "virtual"
            }
        );
        assert_eq!(f[5], n.label);
        let (x, y) = local(
            (52.52, 13.405),
            f[8].parse().unwrap(),
            f[9].parse().unwrap(),
        );
        assert!((x - n.x).abs() < 0.01 && (y - n.y).abs() < 0.01, "{line}");
        rows += 1;
    }
    assert_eq!(rows, file.uavs.len() * file.horizon);
}

fn all_round_trips(scenario_src: Option<&str>) {
    let dir = TempDir::new().unwrap();
    let d = dir.path();
    let scenario = match scenario_src {
        Some(src) => {
            let p = d.join("scenario.toml");
            fs::copy(src, &p).unwrap();
            p
        }
        None => grid_150(d),
    };
    let (plan, file) = solve(d, &scenario);
    missions_round_trip(d, &plan, &file);
    assert_eq!(geojson_round_trip(d, &plan, &file, "52.52,13.405"), 0);
    csv_round_trip(d, &plan, &file);
}

#[test]
fn round_trips_on_paper_complete_10() {
    all_round_trips(Some(COMPLETE));
}

#[test]
fn round_trips_on_paper_incomplete_15() {
    all_round_trips(Some(INCOMPLETE));
}

#[test]
fn round_trips_on_a_150_node_grid() {
    all_round_trips(None);
}

#[test]
fn routes_across_the_antimeridian_are_split() {
    let dir = TempDir::new().unwrap();
    let d = dir.path();
    let (plan, file) = solve(d, &grid_150(d));
    // The grid is 1120 m wide: from 179.995° E its east side lies beyond 180°.
    let split = geojson_round_trip(d, &plan, &file, "0,179.995");
    assert!(split > 0, "no route was split");
}

#[test]
fn mission_options_land_loop_and_layers() {
    let dir = TempDir::new().unwrap();
    let d = dir.path();
    let (plan, file) = solve(d, std::path::Path::new(COMPLETE));
    let origin = (47.0, 8.0);
    ok(
        d,
        &[
            "export",
            s(&plan),
            "--format",
            "qgc-wpl",
            "--origin",
            "47,8",
            "--end",
            "land",
            "--altitude",
            "20",
            "--altitude-step",
            "10",
            "--out",
            "land",
        ],
    );
    ok(
        d,
        &[
            "export",
            s(&plan),
            "--format",
            "qgc-plan",
            "--origin",
            "47,8",
            "--end",
            "loop",
            "--out",
            "loop",
        ],
    );
    for (m, u) in file.uavs.iter().enumerate() {
        let a = read_wpl(
            &fs::read_to_string(d.join("land").join(format!("uav-{}.waypoints", u.id))).unwrap(),
        );
        let (worst, _) = fly(&a, &file, m, origin, 20.0 + 10.0 * m as f64, 21);
        assert!(worst <= ARRIVAL_TOLERANCE_S);
        // LAND at the last waypoint, on the ground.
        let land = a.last().unwrap();
        let last = a.iter().rev().find(|it| it.command == 16).unwrap();
        assert_eq!((land.lat, land.lon, land.alt), (last.lat, last.lon, 0.0));
        let json: Value = serde_json::from_str(
            &fs::read_to_string(d.join("loop").join(format!("uav-{}.plan", u.id))).unwrap(),
        )
        .unwrap();
        let b = read_qgc_plan(&json);
        fly(&b, &file, m, origin, 30.0 + 5.0 * m as f64, 177);
        // DO_JUMP names the first route waypoint by its doJumpId, repeating for ever.
        let jump = b.last().unwrap();
        let target = jump.params[0] as usize;
        assert_eq!(b[target].command, 16);
        assert!(
            b[2..target].iter().all(|it| it.command != 16),
            "the first route waypoint"
        );
        assert_eq!(jump.params[1], -1.0);
    }
}

#[test]
fn flags_a_format_does_not_use_and_out_of_bounds_values_are_refused() {
    let dir = TempDir::new().unwrap();
    let d = dir.path();
    let (plan, _) = solve(d, std::path::Path::new(COMPLETE));
    let p = s(&plan);
    for (fmt, flag, value) in [
        ("geojson", "--altitude", "40"),
        ("csv", "--altitude", "40"),
        ("csv", "--altitude-step", "3"),
        ("geojson", "--end", "land"),
        ("csv", "--max-speed", "10"),
    ] {
        bad(
            d,
            &["export", p, "--format", fmt, flag, value, "--out", "x"],
            &[flag, fmt, "not used"],
        );
    }
    bad(
        d,
        &[
            "export",
            p,
            "--format",
            "qgc-wpl",
            "--altitude",
            "1e6",
            "--out",
            "x",
        ],
        &["--altitude", "500"],
    );
    bad(
        d,
        &[
            "export",
            p,
            "--format",
            "qgc-plan",
            "--altitude",
            "1",
            "--out",
            "x",
        ],
        &["--altitude", "[2, 500]"],
    );
    // 100 UAV layers would not fit; here 3 UAVs at 200 m steps reach 430 m: accepted, 250 not.
    ok(
        d,
        &[
            "export",
            p,
            "--format",
            "qgc-wpl",
            "--altitude",
            "30",
            "--altitude-step",
            "200",
            "--out",
            "hi",
        ],
    );
    bad(
        d,
        &[
            "export",
            p,
            "--format",
            "qgc-wpl",
            "--altitude",
            "30",
            "--altitude-step",
            "250",
            "--out",
            "x",
        ],
        &["UAV 3", "530"],
    );
    bad(
        d,
        &[
            "export",
            p,
            "--format",
            "qgc-wpl",
            "--max-speed",
            "5",
            "--out",
            "x",
        ],
        &["--max-speed 5", "m/s", "UAV 1"],
    );
    bad(
        d,
        &[
            "export",
            p,
            "--format",
            "qgc-wpl",
            "--min-speed",
            "9",
            "--out",
            "x",
        ],
        &["--min-speed"],
    );
    bad(
        d,
        &[
            "export",
            p,
            "--format",
            "qgc-wpl",
            "--max-speed",
            "1000",
            "--out",
            "x",
        ],
        &["--max-speed", "50"],
    );
    bad(
        d,
        &[
            "export", p, "--format", "qgc-wpl", "--end", "hover", "--out", "x",
        ],
        &["--end"],
    );
    assert!(!d.join("x").exists());
}

#[test]
fn csv_labels_that_look_alike_stay_apart() {
    let dir = TempDir::new().unwrap();
    let d = dir.path();
    let (plan, file) = solve(d, std::path::Path::new(COMPLETE));
    // Rename task node 0 to the label of a virtual node on a path.
    let mut v: Value = serde_json::from_str(&fs::read_to_string(&plan).unwrap()).unwrap();
    let virtual_label = file.nodes[file.uavs[0].path[1] as usize].label.clone();
    assert!(virtual_label.starts_with('v'));
    v["nodes"][0]["label"] = Value::from(virtual_label.clone());
    let renamed = d.join("renamed.json");
    fs::write(&renamed, v.to_string()).unwrap();
    ok(
        d,
        &["export", s(&renamed), "--format", "csv", "--out", "r.csv"],
    );
    let text = fs::read_to_string(d.join("r.csv")).unwrap();
    let rows: Vec<Vec<&str>> = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').collect())
        .collect();
    let same: Vec<&Vec<&str>> = rows.iter().filter(|r| r[5] == virtual_label).collect();
    let kinds: std::collections::BTreeSet<(&str, &str)> =
        same.iter().map(|r| (r[3], r[4])).collect();
    assert!(kinds.contains(&("0", "task")), "{kinds:?}");
    assert!(
        kinds.iter().any(|k| k.1 == "virtual" && k.0 != "0"),
        "{kinds:?}"
    );
    // Without --origin there are no lat/lon columns.
    assert_eq!(
        text.lines().next().unwrap(),
        "uav,step,time_s,index,kind,label,x_m,y_m"
    );
}

#[test]
fn the_guide_states_the_arrival_tolerance() {
    let doc = fs::read_to_string(CLI_DOC).unwrap();
    let stated = format!("within {ARRIVAL_TOLERANCE_S} s");
    assert!(doc.contains(&stated), "docs/cli.md must say {stated:?}");
}

#[test]
fn a_stay_on_a_task_node_is_a_hold() {
    let dir = TempDir::new().unwrap();
    let d = dir.path();
    let (plan, file) = solve(d, std::path::Path::new(COMPLETE));
    // UAV 1 waits two more steps at its second task-node arrival (the path keeps its length).
    let tasks = file.metrics.per_node.len();
    let path = &file.uavs[0].path;
    let k = (1..path.len())
        .filter(|&k0| (path[k0] as usize) < tasks && path[k0 - 1] != path[k0])
        .nth(1)
        .unwrap();
    let mut stayed: Vec<u32> = path[..=k].to_vec();
    stayed.extend([path[k], path[k]]);
    stayed.extend(&path[k + 1..]);
    stayed.truncate(path.len());
    let mut v: Value = serde_json::from_str(&fs::read_to_string(&plan).unwrap()).unwrap();
    v["uavs"][0]["path"] = serde_json::json!(stayed);
    let edited = d.join("stay.json");
    fs::write(&edited, v.to_string()).unwrap();
    let mut file = file;
    file.uavs[0].path = stayed;
    ok(
        d,
        &[
            "export",
            s(&edited),
            "--format",
            "qgc-wpl",
            "--origin",
            "47,8",
            "--out",
            "m",
        ],
    );
    let items = read_wpl(&fs::read_to_string(d.join("m/uav-1.waypoints")).unwrap());
    let (worst, _) = fly(&items, &file, 0, (47.0, 8.0), 30.0, 20);
    assert!(worst <= ARRIVAL_TOLERANCE_S, "{worst}");
    let holds: Vec<f64> = items
        .iter()
        .filter(|it| it.command == 16)
        .map(|it| it.params[0])
        .collect();
    assert!(holds.contains(&(2.0 * file.step_seconds)), "{holds:?}");
}
