//! Plans out to other programs: waypoints, GeoJSON and CSV (missions: [`crate::mission`]).
//!
//! Waypoints of a UAV are the positions of its path that a flight controller needs: the
//! first and the last, every task node, and every node where the direction changes (a
//! corner). Virtual nodes in the middle of a straight stretch are dropped, so a flight
//! along one edge of G is one leg, as it would be flown. The CSV keeps every step.

use omaco_model::PlanFile;
use omaco_model::planfile::NodeKind;
use serde_json::{Value, json};

use crate::geo::Origin;

/// One waypoint of a UAV: the step (1-based) at which it is reached, the generalised node,
/// its local position in metres.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Waypoint {
    pub step: usize,
    pub node: u32,
    pub x: f64,
    pub y: f64,
}

/// Relative tolerance under which two legs count as going the same way.
const STRAIGHT: f64 = 1e-9;

/// The waypoints of `path` over `positions` (all generalised nodes; 0..task_count are task
/// nodes): the first and last positions, the task nodes, the corners. A step that stays on
/// the node of the step before adds nothing (so a path ending on a stay ends on the first
/// step of that stay). Every node of `path` must be below
/// `positions.len()`.
pub fn waypoints(positions: &[[f64; 2]], task_count: usize, path: &[u32]) -> Vec<Waypoint> {
    let at = |k0: usize| {
        let v = path[k0];
        let [x, y] = positions[v as usize];
        Waypoint {
            step: k0 + 1,
            node: v,
            x,
            y,
        }
    };
    let mut out: Vec<Waypoint> = Vec::new();
    for k0 in 0..path.len() {
        let v = path[k0];
        if k0 > 0 && path[k0 - 1] == v {
            continue;
        }
        let keep = k0 == 0
            || (v as usize) < task_count
            || match path[k0 + 1..].iter().find(|&&u| u != v) {
                None => true,
                Some(&next) => turns(
                    positions[path[k0 - 1] as usize],
                    positions[v as usize],
                    positions[next as usize],
                ),
            };
        if keep {
            out.push(at(k0));
        }
    }
    out
}

/// Whether going a -> b -> c changes direction at b.
fn turns(a: [f64; 2], b: [f64; 2], c: [f64; 2]) -> bool {
    let d1 = [b[0] - a[0], b[1] - a[1]];
    let d2 = [c[0] - b[0], c[1] - b[1]];
    let n1 = d1[0].hypot(d1[1]);
    let n2 = d2[0].hypot(d2[1]);
    if n1 == 0.0 || n2 == 0.0 {
        // Coincident positions: no direction to compare.
        return false;
    }
    let cross = d1[0] * d2[1] - d1[1] * d2[0];
    let dot = d1[0] * d2[0] + d1[1] * d2[1];
    cross.abs() > STRAIGHT * n1 * n2 || dot <= 0.0
}

/// Why a plan file cannot be exported.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ExportError(pub String);

impl std::fmt::Display for ExportError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for ExportError {}

/// Refuses a plan file whose paths name nodes it does not have.
pub fn check_nodes(file: &PlanFile) -> Result<(), ExportError> {
    let n = file.nodes.len();
    for (m, u) in file.uavs.iter().enumerate() {
        if let Some((k0, v)) = u.path.iter().enumerate().find(|(_, v)| **v as usize >= n) {
            return Err(ExportError(format!(
                "uavs[{m}].path[{k0}]: node {v} does not exist ({n} nodes)"
            )));
        }
    }
    Ok(())
}

/// Refuses a site that degrees around `origin` cannot hold: a node whose latitude would
/// leave ±85° or that lies more than half way round in longitude. The projection of
/// `geo` is meant for sites of some km; beyond that the degrees would be wrong, not only
/// imprecise (a node at x = 1e15 m would land at some arbitrary longitude).
pub fn check_geo(file: &PlanFile, origin: crate::geo::Origin) -> Result<(), ExportError> {
    use crate::geo::{EARTH_RADIUS_M, MAX_ORIGIN_LATITUDE};
    let half_round = std::f64::consts::PI * EARTH_RADIUS_M * origin.lat.to_radians().cos();
    for (i, n) in file.nodes.iter().enumerate() {
        let (lat, _) = origin.to_geo(n.x, n.y);
        if !(lat.abs() <= MAX_ORIGIN_LATITUDE && n.x.abs() <= half_round) {
            return Err(ExportError(format!(
                "nodes[{i}] ({}) at ({}, {}) m lies beyond what degrees around the origin \
                 {origin} can hold (latitude within ±{MAX_ORIGIN_LATITUDE}°, less than half \
                 way round); give another --origin, or export csv without one",
                n.label,
                omaco_graph::number(n.x),
                omaco_graph::number(n.y)
            )));
        }
    }
    Ok(())
}

fn positions(file: &PlanFile) -> (Vec<[f64; 2]>, usize) {
    let pos = file.nodes.iter().map(|n| [n.x, n.y]).collect();
    let tasks = file
        .nodes
        .iter()
        .take_while(|n| n.kind == NodeKind::Task)
        .count();
    (pos, tasks)
}

/// The waypoints of every UAV of a plan file, as (UAV id, waypoints). Call
/// [`check_nodes`] first.
pub fn plan_waypoints(file: &PlanFile) -> Vec<(usize, Vec<Waypoint>)> {
    let (pos, tasks) = positions(file);
    file.uavs
        .iter()
        .map(|u| (u.id, waypoints(&pos, tasks, &u.path)))
        .collect()
}

/// A GeoJSON FeatureCollection (RFC 7946), coordinates `[lon, lat]`:
///
/// - one Feature per UAV (`"kind": "route"`) through its waypoints: a `LineString`, a
///   `MultiLineString` where the route crosses the antimeridian (split there, §3.1.9), a
///   `Point` for a route of one position, `null` geometry for an empty path (never an
///   empty geometry). Properties `uav`, `planner`, `seed`, `scenario`, `waypoints`, and
///   `steps` and `times_s`, parallel to the coordinates (nested like them): the plan step
///   k of each vertex and its time (k - 1) c in seconds. A vertex added at an antimeridian
///   crossing carries the interpolated (fractional) step and time.
/// - one `Point` Feature per task node (`"kind": "task"`): `index`, `label`, `period_s`.
pub fn geojson(file: &PlanFile, origin: Origin) -> Value {
    let c = file.step_seconds;
    let mut features: Vec<Value> = plan_waypoints(file)
        .into_iter()
        .map(|(id, wps)| {
            let points: Vec<(f64, f64, f64)> = wps
                .iter()
                .map(|w| {
                    let (lat, lon) = origin.to_geo(w.x, w.y);
                    (lon, lat, w.step as f64)
                })
                .collect();
            let coords = |part: &[(f64, f64, f64)]| -> Vec<Value> {
                part.iter().map(|p| json!([p.0, p.1])).collect()
            };
            let steps = |part: &[(f64, f64, f64)]| -> Vec<Value> {
                part.iter().map(|p| step_value(p.2)).collect()
            };
            let times = |part: &[(f64, f64, f64)]| -> Vec<Value> {
                part.iter().map(|p| json!((p.2 - 1.0) * c)).collect()
            };
            let (geometry, st, ti) = match points.len() {
                0 => (Value::Null, json!([]), json!([])),
                1 => (
                    json!({ "type": "Point", "coordinates": [points[0].0, points[0].1] }),
                    json!(steps(&points)),
                    json!(times(&points)),
                ),
                _ => {
                    let parts = split_antimeridian(&points);
                    if parts.len() == 1 {
                        (
                            json!({ "type": "LineString", "coordinates": coords(&parts[0]) }),
                            json!(steps(&parts[0])),
                            json!(times(&parts[0])),
                        )
                    } else {
                        (
                            json!({
                                "type": "MultiLineString",
                                "coordinates": parts.iter().map(|p| coords(p)).collect::<Vec<_>>(),
                            }),
                            json!(parts.iter().map(|p| steps(p)).collect::<Vec<_>>()),
                            json!(parts.iter().map(|p| times(p)).collect::<Vec<_>>()),
                        )
                    }
                }
            };
            json!({
                "type": "Feature",
                "properties": {
                    "kind": "route",
                    "uav": id,
                    "planner": file.planner.name,
                    "seed": file.planner.seed,
                    "scenario": file.scenario,
                    "waypoints": wps.len(),
                    "steps": st,
                    "times_s": ti,
                },
                "geometry": geometry,
            })
        })
        .collect();
    for n in file.nodes.iter().filter(|n| n.kind == NodeKind::Task) {
        let (lat, lon) = origin.to_geo(n.x, n.y);
        features.push(json!({
            "type": "Feature",
            "properties": {
                "kind": "task",
                "index": n.index,
                "label": n.label,
                "period_s": n.period,
            },
            "geometry": { "type": "Point", "coordinates": [lon, lat] },
        }));
    }
    json!({ "type": "FeatureCollection", "features": features })
}

/// A step as JSON: a whole number where it is one.
fn step_value(k: f64) -> Value {
    if k.fract() == 0.0 && k.abs() < 1e15 {
        json!(k as i64)
    } else {
        json!(k)
    }
}

/// Splits a line of (lon, lat, step) vertices, longitudes in [-180, 180], where a segment
/// crosses the antimeridian (taken as the shorter way round: |Δlon| > 180): the part before
/// ends at ±180 and the next starts at ∓180, at the interpolated latitude and step.
pub fn split_antimeridian(points: &[(f64, f64, f64)]) -> Vec<Vec<(f64, f64, f64)>> {
    let mut parts = vec![Vec::new()];
    for (i, &p) in points.iter().enumerate() {
        if i > 0 {
            let a = points[i - 1];
            let d = p.0 - a.0;
            if d.abs() > 180.0 {
                // Unwrap p's longitude next to a's and cut at the side a is on.
                let lon = if d > 0.0 { p.0 - 360.0 } else { p.0 + 360.0 };
                let edge = if a.0 >= 0.0 { 180.0 } else { -180.0 };
                let f = (edge - a.0) / (lon - a.0);
                let lat = a.1 + f * (p.1 - a.1);
                let step = a.2 + f * (p.2 - a.2);
                let last = parts.last_mut().expect("one part at least");
                if last.last().is_none_or(|q: &(f64, f64, f64)| q.0 != edge) {
                    last.push((edge, lat, step));
                }
                parts.push(vec![(-edge, lat, step)]);
                if p.0 == -edge {
                    // p lies on the line itself: it starts the new part.
                    parts.last_mut().expect("just pushed").pop();
                }
            }
        }
        parts.last_mut().expect("one part at least").push(p);
    }
    // A part of one vertex (a crossing at a route's first or last point) is no line.
    parts.retain(|p| p.len() >= 2);
    if parts.is_empty() {
        parts.push(points.to_vec());
    }
    parts
}

/// The file name of UAV `id`'s mission in a QGC WPL export folder.
pub fn wpl_file_name(id: usize) -> String {
    format!("uav-{id}.waypoints")
}

/// Every step of every UAV, one row each: `uav,step,time_s,index,kind,label,x_m,y_m`,
/// then `lat_deg,lon_deg` when an origin is given. `time_s` = (step - 1) c; `index` the
/// node's index in the plan file (unique, unlike labels: a task node may be called `v3`
/// like virtual node 3); `kind` `task` or `virtual`; `label` the plan file's label.
pub fn csv(file: &PlanFile, origin: Option<Origin>) -> String {
    use std::fmt::Write;
    let mut out = String::from("uav,step,time_s,index,kind,label,x_m,y_m");
    out.push_str(if origin.is_some() {
        ",lat_deg,lon_deg\n"
    } else {
        "\n"
    });
    for u in &file.uavs {
        for (k0, &v) in u.path.iter().enumerate() {
            let node = &file.nodes[v as usize];
            let kind = match node.kind {
                NodeKind::Task => "task",
                NodeKind::Virtual => "virtual",
            };
            let _ = write!(
                out,
                "{},{},{},{},{},{},{},{}",
                u.id,
                k0 + 1,
                k0 as f64 * file.step_seconds,
                v,
                kind,
                csv_field(&node.label),
                node.x,
                node.y
            );
            if let Some(o) = origin {
                let (lat, lon) = o.to_geo(node.x, node.y);
                let _ = write!(out, ",{lat:.8},{lon:.8}");
            }
            out.push('\n');
        }
    }
    out
}

/// A CSV field, quoted (RFC 4180) when it holds a comma, a quote or a line break.
pub fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Task nodes 0 (0,0), 1 (100,0), 2 (100,100); virtual nodes 3 (50,0) on 0-1 and
    /// 4 (100,50) on 1-2, 5 (50, 50) on 0-2.
    fn pos() -> Vec<[f64; 2]> {
        vec![
            [0.0, 0.0],
            [100.0, 0.0],
            [100.0, 100.0],
            [50.0, 0.0],
            [100.0, 50.0],
            [50.0, 50.0],
        ]
    }

    fn nodes(w: &[Waypoint]) -> Vec<u32> {
        w.iter().map(|w| w.node).collect()
    }

    #[test]
    fn straight_virtual_nodes_are_dropped() {
        let w = waypoints(&pos(), 3, &[0, 3, 1, 4, 2, 5, 0]);
        assert_eq!(nodes(&w), vec![0, 1, 2, 0]);
        assert_eq!(
            w.iter().map(|w| w.step).collect::<Vec<_>>(),
            vec![1, 3, 5, 7]
        );
    }

    #[test]
    fn ends_and_corners_are_kept() {
        // Starts and ends on virtual nodes.
        let w = waypoints(&pos(), 3, &[3, 1, 4]);
        assert_eq!(nodes(&w), vec![3, 1, 4]);
        // With no task node, 3 -> 5 -> 4 -> 2 turns at 5 and at 4.
        let w = waypoints(&pos(), 0, &[3, 5, 4, 2]);
        assert_eq!(nodes(&w), vec![3, 5, 4, 2]);
        // ... and 0 -> 3 -> 1 -> 4 is straight through 3, a corner at 1.
        let w = waypoints(&pos(), 0, &[0, 3, 1, 4]);
        assert_eq!(nodes(&w), vec![0, 1, 4]);
        // Turning back on a virtual node is a change of direction.
        let w = waypoints(&pos(), 0, &[0, 3, 0, 3]);
        assert_eq!(nodes(&w), vec![0, 3, 0, 3]);
        // A stay adds nothing.
        let w = waypoints(&pos(), 0, &[0, 3, 3, 1, 1]);
        assert_eq!(nodes(&w), vec![0, 1]);
        assert!(waypoints(&pos(), 3, &[]).is_empty());
        assert_eq!(nodes(&waypoints(&pos(), 3, &[2])), vec![2]);
    }

    #[test]
    fn antimeridian_crossings_split_the_line() {
        // 179 -> -179 crosses at 180, halfway: latitude and step interpolated.
        let parts =
            split_antimeridian(&[(179.0, 0.0, 1.0), (-179.0, 2.0, 3.0), (-178.0, 2.0, 4.0)]);
        assert_eq!(parts.len(), 2, "{parts:?}");
        assert_eq!(parts[0], vec![(179.0, 0.0, 1.0), (180.0, 1.0, 2.0)]);
        assert_eq!(
            parts[1],
            vec![(-180.0, 1.0, 2.0), (-179.0, 2.0, 3.0), (-178.0, 2.0, 4.0)]
        );
        // Westwards too, and back again: three parts.
        let parts = split_antimeridian(&[
            (-179.5, 0.0, 1.0),
            (179.5, 0.0, 2.0),
            (-179.5, 0.0, 3.0),
            (-179.0, 0.0, 4.0),
        ]);
        assert_eq!(parts.len(), 3, "{parts:?}");
        assert_eq!(parts[0].last().unwrap().0, -180.0);
        assert_eq!(parts[1][0].0, 180.0);
        assert!(parts.iter().all(|p| p.len() >= 2));
        // No crossing: one part, unchanged.
        let line = vec![(10.0, 0.0, 1.0), (-10.0, 0.0, 2.0)];
        assert_eq!(split_antimeridian(&line), vec![line]);
    }

    /// Task nodes 0 (0,0) and 1 (80,0), virtual node 2 between them; paths as given.
    fn tiny_file(paths: Vec<Vec<u32>>) -> PlanFile {
        use omaco_model::planfile::{Metrics, NodeEntry, PlannerInfo, UavEntry};
        let node = |index: usize, kind: NodeKind, x: f64| NodeEntry {
            index,
            label: if kind == NodeKind::Task {
                format!("t{index}")
            } else {
                "v0".into()
            },
            kind,
            x,
            y: 0.0,
            period: (kind == NodeKind::Task).then_some(100.0),
            first_step: None,
            last_step: None,
        };
        PlanFile {
            format: omaco_model::planfile::FORMAT.into(),
            scenario: "tiny".into(),
            planner: PlannerInfo {
                name: "test".into(),
                seed: 1,
                params: Default::default(),
            },
            step_seconds: 5.0,
            horizon: paths.iter().map(Vec::len).max().unwrap_or(0),
            weight: 0.6,
            reading: None,
            history: None,
            operations: None,
            nodes: vec![
                node(0, NodeKind::Task, 0.0),
                node(1, NodeKind::Task, 80.0),
                node(2, NodeKind::Virtual, 40.0),
            ],
            edges: vec![[0, 2], [2, 1]],
            uavs: paths
                .into_iter()
                .enumerate()
                .map(|(m, path)| UavEntry {
                    id: m + 1,
                    start: path.first().copied().unwrap_or(0),
                    path,
                    first_step: None,
                    last_step: None,
                })
                .collect(),
            metrics: Metrics {
                j1: 0.0,
                j2: None,
                j: None,
                min_entropy: 0.0,
                per_node: Vec::new(),
                violations: Vec::new(),
                violations_total: None,
                swaps: 0,
                forced_moves: 0,
                idleness: None,
                privacy: None,
            },
        }
    }

    #[test]
    fn geojson_has_no_empty_geometries() {
        let file = tiny_file(vec![vec![0, 2, 1], vec![1], vec![]]);
        let g = geojson(&file, Origin::default());
        let f = g["features"].as_array().unwrap();
        // Three routes, then the two task nodes.
        assert_eq!(f.len(), 5);
        assert_eq!(f[0]["geometry"]["type"], "LineString");
        assert_eq!(f[0]["properties"]["steps"], json!([1, 3]));
        assert_eq!(f[0]["properties"]["times_s"], json!([0.0, 10.0]));
        assert_eq!(f[1]["geometry"]["type"], "Point");
        assert_eq!(f[1]["properties"]["steps"], json!([1]));
        assert!(f[2]["geometry"].is_null());
        for t in &f[3..] {
            assert_eq!(t["properties"]["kind"], "task");
            assert_eq!(t["properties"]["period_s"], 100.0);
        }
        assert_eq!(f[4]["properties"]["label"], "t1");
    }

    #[test]
    fn csv_quotes() {
        assert_eq!(csv_field("a"), "a");
        assert_eq!(csv_field("a,b"), "\"a,b\"");
        assert_eq!(csv_field("say \"x\""), "\"say \"\"x\"\"\"");
    }
}
