//! Plans out to other programs: waypoints, GeoJSON, QGroundControl WPL 110 and CSV.
//!
//! Waypoints of a UAV are the positions of its path that a flight controller needs: the
//! first and the last, every task node, and every node where the direction changes (a
//! corner). Virtual nodes in the middle of a straight stretch are dropped, so a flight
//! along one edge of G is one leg, as it would be flown. The CSV keeps every step.

use omaco_model::PlanFile;
use serde_json::{Value, json};

use crate::geo::Origin;
use crate::wpl::{self, WplItem};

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

fn positions(file: &PlanFile) -> (Vec<[f64; 2]>, usize) {
    let pos = file.nodes.iter().map(|n| [n.x, n.y]).collect();
    let tasks = file
        .nodes
        .iter()
        .take_while(|n| n.kind == omaco_model::planfile::NodeKind::Task)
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

/// A GeoJSON FeatureCollection: one LineString Feature per UAV through its waypoints,
/// coordinates `[lon, lat]`, properties `uav`, `planner`, `seed`, `scenario`, `waypoints`.
/// A path of one position is written as a LineString of two equal positions.
pub fn geojson(file: &PlanFile, origin: Origin) -> Value {
    let features: Vec<Value> = plan_waypoints(file)
        .into_iter()
        .map(|(id, wps)| {
            let mut coords: Vec<Value> = wps
                .iter()
                .map(|w| {
                    let (lat, lon) = origin.to_geo(w.x, w.y);
                    json!([lon, lat])
                })
                .collect();
            if coords.len() == 1 {
                coords.push(coords[0].clone());
            }
            json!({
                "type": "Feature",
                "properties": {
                    "uav": id,
                    "planner": file.planner.name,
                    "seed": file.planner.seed,
                    "scenario": file.scenario,
                    "waypoints": wps.len(),
                },
                "geometry": { "type": "LineString", "coordinates": coords },
            })
        })
        .collect();
    json!({ "type": "FeatureCollection", "features": features })
}

/// The QGC WPL 110 mission of one UAV: item 0 the home position at the first waypoint
/// (current = 1, frame 0 global, altitude 0), then one NAV_WAYPOINT (16) per waypoint at
/// `altitude` metres relative to home (frame 3).
pub fn mission(wps: &[Waypoint], origin: Origin, altitude: f64) -> Vec<WplItem> {
    let mut items = Vec::with_capacity(wps.len() + 1);
    if let Some(first) = wps.first() {
        let (lat, lon) = origin.to_geo(first.x, first.y);
        items.push(WplItem {
            index: 0,
            current: true,
            frame: wpl::FRAME_GLOBAL,
            command: wpl::NAV_WAYPOINT,
            params: [0.0; 4],
            lat,
            lon,
            alt: 0.0,
            autocontinue: true,
        });
    }
    for (i, w) in wps.iter().enumerate() {
        let (lat, lon) = origin.to_geo(w.x, w.y);
        items.push(WplItem {
            index: i + 1,
            current: false,
            frame: wpl::FRAME_GLOBAL_RELATIVE_ALT,
            command: wpl::NAV_WAYPOINT,
            params: [0.0; 4],
            lat,
            lon,
            alt: altitude,
            autocontinue: true,
        });
    }
    items
}

/// The file name of UAV `id`'s mission in a QGC WPL export folder.
pub fn wpl_file_name(id: usize) -> String {
    format!("uav-{id}.waypoints")
}

/// Every step of every UAV: `uav,step,time_s,node,x,y`, with time_s = (step - 1) c and
/// `node` the node's label in the plan file (a task node's id, `v<k>` for a virtual node).
pub fn csv(file: &PlanFile) -> String {
    use std::fmt::Write;
    let mut out = String::from("uav,step,time_s,node,x,y\n");
    for u in &file.uavs {
        for (k0, &v) in u.path.iter().enumerate() {
            let node = &file.nodes[v as usize];
            let _ = writeln!(
                out,
                "{},{},{},{},{},{}",
                u.id,
                k0 + 1,
                k0 as f64 * file.step_seconds,
                csv_field(&node.label),
                node.x,
                node.y
            );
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
    fn csv_quotes() {
        assert_eq!(csv_field("a"), "a");
        assert_eq!(csv_field("a,b"), "\"a,b\"");
        assert_eq!(csv_field("say \"x\""), "\"say \"\"x\"\"\"");
    }
}
