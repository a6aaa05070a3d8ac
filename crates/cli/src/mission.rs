//! Flyable missions: a plan's waypoints turned into the mission items a flight controller
//! (ArduPilot, PX4) flies, timed so that every waypoint is reached at the plan's step.
//!
//! Per UAV (m = 0, 1, ... in the order of the plan file), the items are:
//!
//! ```text
//! 0   home            (NAV_WAYPOINT 16, frame 0, current)   first waypoint + offset m
//! 1   NAV_TAKEOFF 22  to the UAV's layer altitude + m * altitude_step
//! 2   DO_CHANGE_SPEED 178, the speed of the first leg
//! 3   NAV_WAYPOINT 16 the first waypoint (step 1), hold = its stay
//!     then per leg: DO_CHANGE_SPEED (when the speed changes) and NAV_WAYPOINT
//!     end: RTL 20 | LAND 21 at the last waypoint | DO_JUMP 177 back to item 3
//! ```
//!
//! **Timing.** Time 0 is the moment the UAV reaches its first waypoint (the climb-out and
//! the flight from home are not part of the plan). A waypoint reached at step k is due at
//! (k - 1) c; a stay on it for s more steps is a hold (p1) of s c seconds. Each leg's speed
//! is its length over the time left to its due arrival, *given the arrival that the speeds
//! already written imply* (error diffusion), rounded to [`SPEED_DECIMALS`] decimals: so the
//! rounding does not add up along the route and every arrival is within
//! [`ARRIVAL_TOLERANCE_S`] of the plan under the mission's own model (constant speed on a
//! leg, instant speed changes, straight legs). Acceleration and turns are not modelled;
//! the report counts the turns sharper than a threshold so that a user sees where the
//! vehicle will slow down.

use omaco_graph::number;
use omaco_model::PlanFile;
use omaco_model::planfile::NodeKind;

use crate::export::{self, Waypoint};
use crate::geo::Origin;
use crate::wpl::{self, WplItem};

/// The largest altitude (of the highest layer) accepted, metres relative to home.
pub const MAX_ALTITUDE_M: f64 = 500.0;
/// The smallest altitude accepted, metres relative to home (clear of the ground).
pub const MIN_ALTITUDE_M: f64 = 2.0;
/// The largest leg speed any setting may allow, m/s.
pub const MAX_SPEED_M_S: f64 = 50.0;
/// Decimals of a written speed (mm/s).
pub const SPEED_DECIMALS: i32 = 3;
/// The bound on |arrival time - plan time| that every exported waypoint meets, seconds,
/// under the mission's model (see the module documentation; stated in `docs/cli.md`).
pub const ARRIVAL_TOLERANCE_S: f64 = 0.1;

/// MAV_FRAME_MISSION: items without a position (DO_* commands, RTL).
pub const FRAME_MISSION: u8 = 2;
/// MAV_CMD_NAV_RETURN_TO_LAUNCH.
pub const NAV_RTL: u16 = 20;
/// MAV_CMD_NAV_LAND.
pub const NAV_LAND: u16 = 21;
/// MAV_CMD_NAV_TAKEOFF.
pub const NAV_TAKEOFF: u16 = 22;
/// MAV_CMD_DO_JUMP.
pub const DO_JUMP: u16 = 177;
/// MAV_CMD_DO_CHANGE_SPEED.
pub const DO_CHANGE_SPEED: u16 = 178;
/// The item index of the first route waypoint (after home, takeoff and the first speed).
pub const FIRST_WAYPOINT_ITEM: usize = 3;

/// What a mission does after its last waypoint.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MissionEnd {
    /// Return to launch (the default).
    Rtl,
    /// Land at the last waypoint.
    Land,
    /// Jump back to the first waypoint and fly the route again, for ever (DO_JUMP with
    /// repeat -1); the closing leg is not part of the plan and is not timed.
    Loop,
}

/// How missions are made.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MissionSettings {
    pub origin: Origin,
    /// The first UAV's altitude, metres relative to home.
    pub altitude: f64,
    /// Each further UAV flies this much higher, metres.
    pub altitude_step: f64,
    /// Radius of the circle around the first waypoint on which the homes are spread,
    /// metres, so that vehicles sharing a start do not take off from one point.
    pub home_offset: f64,
    pub min_speed: f64,
    pub max_speed: f64,
    pub end: MissionEnd,
    /// A change of heading above this, degrees, counts as a sharp turn in the report.
    pub turn_threshold_deg: f64,
}

impl Default for MissionSettings {
    fn default() -> Self {
        MissionSettings {
            origin: Origin::default(),
            altitude: 30.0,
            altitude_step: 5.0,
            home_offset: 10.0,
            min_speed: 0.5,
            max_speed: 20.0,
            end: MissionEnd::Rtl,
            turn_threshold_deg: 90.0,
        }
    }
}

/// Why missions cannot be made. Each message names the flag that sets the bound.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum MissionError {
    #[error(
        "--altitude {} with --altitude-step {} puts UAV {uav} at {} m; \
         altitudes must lie in [{MIN_ALTITUDE_M}, {MAX_ALTITUDE_M}] m relative to home",
        number(*.altitude),
        number(*.step),
        number(*.top)
    )]
    Altitude {
        altitude: f64,
        step: f64,
        uav: usize,
        top: f64,
    },
    #[error(
        "--min-speed {} and --max-speed {}: need 0 < min <= max <= {MAX_SPEED_M_S} m/s",
        number(*.min),
        number(*.max)
    )]
    SpeedBounds { min: f64, max: f64 },
    #[error(
        "UAV {uav}: the leg from step {from_step} to step {to_step} ({length:.1} m in \
         {seconds} s) needs {speed:.3} m/s, outside [--min-speed {min}, --max-speed {max}]"
    )]
    Speed {
        uav: usize,
        from_step: usize,
        to_step: usize,
        length: f64,
        seconds: f64,
        speed: f64,
        min: f64,
        max: f64,
    },
    #[error("UAV {uav}: the path is empty; there is nothing to fly")]
    Empty { uav: usize },
    #[error("{what} {} must be finite and >= 0", number(*.value))]
    Setting { what: &'static str, value: f64 },
}

/// One leg of a mission: between two consecutive waypoints.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Leg {
    pub from_step: usize,
    pub to_step: usize,
    pub length_m: f64,
    /// The written speed, m/s.
    pub speed: f64,
    /// Arrival at the leg's end that the written speeds imply, minus the plan's time, s.
    pub arrival_error_s: f64,
}

/// A change of heading at a waypoint sharper than the threshold.
#[derive(Debug, Clone, PartialEq)]
pub struct Turn {
    pub step: usize,
    /// The node's label, `v<k>` for a virtual node.
    pub label: String,
    /// Change of heading, degrees (180: a reversal).
    pub angle_deg: f64,
}

/// What an exported mission leaves of the plan, per UAV.
#[derive(Debug, Clone, PartialEq)]
pub struct MissionReport {
    pub uav: usize,
    pub altitude: f64,
    pub waypoints: usize,
    pub legs: Vec<Leg>,
    pub sharp_turns: Vec<Turn>,
    /// Largest |arrival error| over all waypoints, seconds.
    pub max_arrival_error_s: f64,
}

impl MissionReport {
    /// (min, max) of the leg speeds, or None without legs.
    pub fn speed_range(&self) -> Option<(f64, f64)> {
        let mut it = self.legs.iter().map(|l| l.speed);
        let first = it.next()?;
        Some(it.fold((first, first), |(a, b), s| (a.min(s), b.max(s))))
    }
}

/// The mission of one UAV: its WPL items (item 0 the home) and its report.
#[derive(Debug, Clone, PartialEq)]
pub struct Mission {
    pub uav: usize,
    pub items: Vec<WplItem>,
    /// (lat, lon) of home.
    pub home: (f64, f64),
    /// The speed set before the first waypoint, m/s.
    pub cruise_speed: f64,
    pub report: MissionReport,
}

fn round_speed(v: f64) -> f64 {
    let f = 10f64.powi(SPEED_DECIMALS);
    (v * f).round() / f
}

/// Heading change at b of a -> b -> c, degrees; 0 where a leg has no length.
pub fn heading_change(a: [f64; 2], b: [f64; 2], c: [f64; 2]) -> f64 {
    let d1 = [b[0] - a[0], b[1] - a[1]];
    let d2 = [c[0] - b[0], c[1] - b[1]];
    if d1[0].hypot(d1[1]) == 0.0 || d2[0].hypot(d2[1]) == 0.0 {
        return 0.0;
    }
    let cross = d1[0] * d2[1] - d1[1] * d2[0];
    let dot = d1[0] * d2[0] + d1[1] * d2[1];
    cross.atan2(dot).abs().to_degrees()
}

/// Steps after `step` (1-based) on which `path` stays on the node of `step`.
fn stay(path: &[u32], step: usize) -> usize {
    let v = path[step - 1];
    path[step..].iter().take_while(|&&u| u == v).count()
}

fn check_settings(s: &MissionSettings, uavs: usize) -> Result<(), MissionError> {
    for (what, value) in [
        ("--altitude-step", s.altitude_step),
        ("--home-offset", s.home_offset),
        ("--turn-threshold", s.turn_threshold_deg),
    ] {
        if !(value.is_finite() && value >= 0.0) {
            return Err(MissionError::Setting { what, value });
        }
    }
    let ok = |a: f64| a.is_finite() && (MIN_ALTITUDE_M..=MAX_ALTITUDE_M).contains(&a);
    for m in [0, uavs.saturating_sub(1)] {
        let top = s.altitude + m as f64 * s.altitude_step;
        if !ok(top) {
            return Err(MissionError::Altitude {
                altitude: s.altitude,
                step: s.altitude_step,
                uav: m + 1,
                top,
            });
        }
    }
    let (min, max) = (s.min_speed, s.max_speed);
    if !(min.is_finite() && max.is_finite() && min > 0.0 && min <= max && max <= MAX_SPEED_M_S) {
        return Err(MissionError::SpeedBounds { min, max });
    }
    Ok(())
}

/// The median length of the plan's discretised edges over c: the speed the plan assumes.
fn nominal_speed(file: &PlanFile) -> Option<f64> {
    let mut v: Vec<f64> = file
        .edges
        .iter()
        .filter_map(|&[a, b]| {
            let (a, b) = (file.nodes.get(a as usize)?, file.nodes.get(b as usize)?);
            Some((a.x - b.x).hypot(a.y - b.y) / file.step_seconds)
        })
        .filter(|s| s.is_finite() && *s > 0.0)
        .collect();
    v.sort_by(f64::total_cmp);
    v.get(v.len() / 2).copied()
}

/// The missions of every UAV of a plan file. Call [`export::check_nodes`] first.
pub fn missions(file: &PlanFile, s: &MissionSettings) -> Result<Vec<Mission>, MissionError> {
    check_settings(s, file.uavs.len())?;
    let c = file.step_seconds;
    let label = |v: u32| {
        let n = &file.nodes[v as usize];
        match n.kind {
            NodeKind::Task => n.label.clone(),
            NodeKind::Virtual => format!("virtual {}", n.label),
        }
    };
    let nominal = nominal_speed(file)
        .unwrap_or(s.max_speed)
        .clamp(s.min_speed, s.max_speed);
    let count = file.uavs.len().max(1);
    let mut out = Vec::with_capacity(file.uavs.len());
    for (m, (uav, wps)) in export::plan_waypoints(file).into_iter().enumerate() {
        let path = &file.uavs[m].path;
        if wps.is_empty() {
            return Err(MissionError::Empty { uav });
        }
        let altitude = s.altitude + m as f64 * s.altitude_step;
        // Plan the legs: hold per waypoint, speed per leg, with error diffusion.
        let mut holds: Vec<f64> = wps.iter().map(|w| stay(path, w.step) as f64 * c).collect();
        let mut legs = Vec::with_capacity(wps.len().saturating_sub(1));
        // The implied time of leaving waypoint i.
        let mut t = holds[0];
        for i in 1..wps.len() {
            let (a, b) = (wps[i - 1], wps[i]);
            let due = (b.step - 1) as f64 * c;
            let length = (b.x - a.x).hypot(b.y - a.y);
            let left = due - t;
            if length < 1e-9 {
                // Coincident positions: waiting is all there is to do.
                holds[i - 1] += left;
                t = due + holds[i];
                continue;
            }
            let speed = round_speed(length / left);
            if !(speed.is_finite() && speed >= s.min_speed && speed <= s.max_speed) {
                return Err(MissionError::Speed {
                    uav,
                    from_step: a.step,
                    to_step: b.step,
                    length,
                    seconds: (b.step - a.step) as f64 * c,
                    speed: length / left,
                    min: s.min_speed,
                    max: s.max_speed,
                });
            }
            let arrival = t + length / speed;
            legs.push(Leg {
                from_step: a.step,
                to_step: b.step,
                length_m: length,
                speed,
                arrival_error_s: arrival - due,
            });
            t = arrival + holds[i];
        }
        let max_arrival_error_s = legs
            .iter()
            .map(|l| l.arrival_error_s.abs())
            .fold(0.0, f64::max);
        let sharp_turns = wps
            .windows(3)
            .filter_map(|w| {
                let angle = heading_change([w[0].x, w[0].y], [w[1].x, w[1].y], [w[2].x, w[2].y]);
                (angle > s.turn_threshold_deg).then(|| Turn {
                    step: w[1].step,
                    label: label(w[1].node),
                    angle_deg: angle,
                })
            })
            .collect();

        let theta = std::f64::consts::TAU * m as f64 / count as f64;
        let (hx, hy) = (
            wps[0].x + s.home_offset * theta.cos(),
            wps[0].y + s.home_offset * theta.sin(),
        );
        let home = s.origin.to_geo(hx, hy);
        let cruise = legs.first().map_or(nominal, |l| l.speed);
        let items = items(&wps, &holds, &legs, home, altitude, cruise, s);
        out.push(Mission {
            uav,
            items,
            home,
            cruise_speed: cruise,
            report: MissionReport {
                uav,
                altitude,
                waypoints: wps.len(),
                legs,
                sharp_turns,
                max_arrival_error_s,
            },
        });
    }
    Ok(out)
}

fn items(
    wps: &[Waypoint],
    holds: &[f64],
    legs: &[Leg],
    home: (f64, f64),
    altitude: f64,
    cruise: f64,
    s: &MissionSettings,
) -> Vec<WplItem> {
    let mut items: Vec<WplItem> = Vec::with_capacity(2 * wps.len() + 4);
    let mut push =
        |current: bool, frame: u8, command: u16, params: [f64; 4], at: (f64, f64, f64)| {
            items.push(WplItem {
                index: items.len(),
                current,
                frame,
                command,
                params,
                lat: at.0,
                lon: at.1,
                alt: at.2,
                autocontinue: true,
            });
        };
    let none = (0.0, 0.0, 0.0);
    // p1 of DO_CHANGE_SPEED: 1 = ground speed; p3 = -1: throttle unchanged.
    let speed_item = |v: f64| [1.0, v, -1.0, 0.0];
    push(
        true,
        wpl::FRAME_GLOBAL,
        wpl::NAV_WAYPOINT,
        [0.0; 4],
        (home.0, home.1, 0.0),
    );
    push(
        false,
        wpl::FRAME_GLOBAL_RELATIVE_ALT,
        NAV_TAKEOFF,
        [0.0; 4],
        (home.0, home.1, altitude),
    );
    push(
        false,
        FRAME_MISSION,
        DO_CHANGE_SPEED,
        speed_item(cruise),
        none,
    );
    let geo = |w: &Waypoint| {
        let (lat, lon) = s.origin.to_geo(w.x, w.y);
        (lat, lon, altitude)
    };
    push(
        false,
        wpl::FRAME_GLOBAL_RELATIVE_ALT,
        wpl::NAV_WAYPOINT,
        [holds[0], 0.0, 0.0, 0.0],
        geo(&wps[0]),
    );
    let mut current = cruise;
    let mut leg = legs.iter().peekable();
    for (i, w) in wps.iter().enumerate().skip(1) {
        // A leg exists unless the two positions coincide.
        if let Some(l) = leg.next_if(|l| l.to_step == w.step)
            && l.speed != current
        {
            push(
                false,
                FRAME_MISSION,
                DO_CHANGE_SPEED,
                speed_item(l.speed),
                none,
            );
            current = l.speed;
        }
        push(
            false,
            wpl::FRAME_GLOBAL_RELATIVE_ALT,
            wpl::NAV_WAYPOINT,
            [holds[i], 0.0, 0.0, 0.0],
            geo(w),
        );
    }
    match s.end {
        MissionEnd::Rtl => push(false, FRAME_MISSION, NAV_RTL, [0.0; 4], none),
        MissionEnd::Land => {
            let (lat, lon, _) = geo(wps.last().expect("non-empty"));
            push(
                false,
                wpl::FRAME_GLOBAL_RELATIVE_ALT,
                NAV_LAND,
                [0.0; 4],
                (lat, lon, 0.0),
            );
        }
        MissionEnd::Loop => push(
            false,
            FRAME_MISSION,
            DO_JUMP,
            [FIRST_WAYPOINT_ITEM as f64, -1.0, 0.0, 0.0],
            none,
        ),
    }
    items
}

/// The file name of UAV `id`'s QGroundControl plan in an export folder.
pub fn plan_file_name(id: usize) -> String {
    format!("uav-{id}.plan")
}

/// MAV_AUTOPILOT_ARDUPILOTMEGA: the firmware a `.plan` says it is for.
pub const FIRMWARE_ARDUPILOT: u8 = 3;
/// MAV_TYPE_QUADROTOR.
pub const VEHICLE_QUADROTOR: u8 = 2;

/// The QGroundControl `.plan` (JSON, file version 1, mission version 2) of one mission:
/// the items after home as `SimpleItem`s (params p1..p4, lat, lon, alt; `doJumpId` the
/// item's sequence number, which DO_JUMP's p1 names), home as `plannedHomePosition`,
/// empty geofence and rally points.
pub fn qgc_plan(mission: &Mission) -> serde_json::Value {
    use serde_json::json;
    let items: Vec<serde_json::Value> = mission.items[1..]
        .iter()
        .map(|it| {
            let mut o = json!({
                "type": "SimpleItem",
                "command": it.command,
                "frame": it.frame,
                "params": [it.params[0], it.params[1], it.params[2], it.params[3],
                           it.lat, it.lon, it.alt],
                "autoContinue": it.autocontinue,
                "doJumpId": it.index,
            });
            if it.frame != FRAME_MISSION {
                // What QGC writes for items with a position (altitude relative to home).
                o["Altitude"] = json!(it.alt);
                o["AltitudeMode"] = json!(1);
                o["AMSLAltAboveTerrain"] = serde_json::Value::Null;
            }
            o
        })
        .collect();
    json!({
        "fileType": "Plan",
        "version": 1,
        "groundStation": "omaco",
        "mission": {
            "version": 2,
            "firmwareType": FIRMWARE_ARDUPILOT,
            "vehicleType": VEHICLE_QUADROTOR,
            "cruiseSpeed": mission.cruise_speed,
            "hoverSpeed": mission.cruise_speed,
            "globalPlanAltitudeMode": 1,
            "plannedHomePosition": [mission.home.0, mission.home.1, 0.0],
            "items": items,
        },
        "geoFence": { "version": 2, "circles": [], "polygons": [] },
        "rallyPoints": { "version": 2, "points": [] },
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn heading_changes() {
        let (a, b) = ([0.0, 0.0], [1.0, 0.0]);
        assert!(heading_change(a, b, [2.0, 0.0]).abs() < 1e-9);
        assert!((heading_change(a, b, [1.0, 1.0]) - 90.0).abs() < 1e-9);
        assert!((heading_change(a, b, [0.0, 0.0]) - 180.0).abs() < 1e-9);
        assert!((heading_change(a, b, [0.0, 1.0]) - 135.0).abs() < 1e-9);
        assert_eq!(heading_change(a, a, [3.0, 3.0]), 0.0);
    }

    #[test]
    fn speeds_round_to_mm_per_s() {
        assert_eq!(round_speed(7.123_456), 7.123);
        assert_eq!(round_speed(8.0), 8.0);
    }

    #[test]
    fn stays_count_the_steps_after() {
        let p = [0, 3, 3, 3, 1, 1];
        assert_eq!(stay(&p, 1), 0);
        assert_eq!(stay(&p, 2), 2);
        assert_eq!(stay(&p, 5), 1);
    }
}
