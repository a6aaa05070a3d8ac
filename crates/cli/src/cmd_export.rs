//! `omaco export`: a plan's waypoints as GeoJSON or CSV, or its missions as QGroundControl
//! WPL 110 or `.plan` files with a report per UAV.

use std::fmt::Write;
use std::process::ExitCode;

use anyhow::{Error, anyhow, bail};
use omaco_cli::export;
use omaco_cli::mission::{self, Mission, MissionEnd, MissionSettings};
use omaco_cli::wpl;
use omaco_model::planfile::write_atomic;

use crate::args::{EndArg, ExportArgs, ExportFormat};
use crate::common;
use crate::errors;

/// The flags that only missions use, as (name, given).
fn mission_flags(a: &ExportArgs) -> [(&'static str, bool); 7] {
    [
        ("--altitude", a.altitude.is_some()),
        ("--altitude-step", a.altitude_step.is_some()),
        ("--home-offset", a.home_offset.is_some()),
        ("--min-speed", a.min_speed.is_some()),
        ("--max-speed", a.max_speed.is_some()),
        ("--end", a.end.is_some()),
        ("--turn-threshold", a.turn_threshold.is_some()),
    ]
}

fn settings(a: &ExportArgs) -> MissionSettings {
    let d = MissionSettings::default();
    MissionSettings {
        origin: a.origin.unwrap_or_default(),
        altitude: a.altitude.unwrap_or(d.altitude),
        altitude_step: a.altitude_step.unwrap_or(d.altitude_step),
        home_offset: a.home_offset.unwrap_or(d.home_offset),
        min_speed: a.min_speed.unwrap_or(d.min_speed),
        max_speed: a.max_speed.unwrap_or(d.max_speed),
        end: match a.end {
            None | Some(EndArg::Rtl) => MissionEnd::Rtl,
            Some(EndArg::Land) => MissionEnd::Land,
            Some(EndArg::Loop) => MissionEnd::Loop,
        },
        turn_threshold_deg: a.turn_threshold.unwrap_or(d.turn_threshold_deg),
    }
}

pub fn run(a: ExportArgs) -> Result<ExitCode, Error> {
    let format_name = match a.format {
        ExportFormat::Geojson => "geojson",
        ExportFormat::Csv => "csv",
        ExportFormat::QgcWpl => "qgc-wpl",
        ExportFormat::QgcPlan => "qgc-plan",
    };
    let is_mission = matches!(a.format, ExportFormat::QgcWpl | ExportFormat::QgcPlan);
    if !is_mission && let Some((flag, _)) = mission_flags(&a).into_iter().find(|(_, given)| *given)
    {
        bail!("{flag} is not used by --format {format_name}; it sets missions (qgc-wpl, qgc-plan)");
    }
    let (file, instance) = common::read_plan(&a.plan)?;
    export::check_nodes(&file).map_err(|e| anyhow!("{}: {e}", a.plan.display()))?;
    if !matches!(a.format, ExportFormat::Csv) || a.origin.is_some() {
        export::check_geo(&file, a.origin.unwrap_or_default())
            .map_err(|e| anyhow!("{}: {e}", a.plan.display()))?;
    }
    let violations = omaco_model::check(&instance, &file.plan()).total();
    if violations > 0 {
        crate::errors::say!(
            "omaco: warning: the plan breaks {violations} constraint(s); see omaco verify {}",
            a.plan.display()
        );
    }
    let origin = a.origin.unwrap_or_default();
    let mut s = String::new();
    match a.format {
        ExportFormat::Geojson => {
            errors::writable_file(&a.out, "--out")?;
            errors::not_an_input(&a.out, "--out", &[(&a.plan, "plan file")])?;
            let mut text = serde_json::to_string_pretty(&export::geojson(&file, origin))?;
            text.push('\n');
            write_atomic(&a.out, text.as_bytes()).map_err(|e| errors::write(&a.out, &e))?;
            let _ = writeln!(
                s,
                "{} ({} UAVs, {} task nodes, origin {origin})",
                a.out.display(),
                file.uavs.len(),
                file.metrics.per_node.len()
            );
        }
        ExportFormat::Csv => {
            errors::writable_file(&a.out, "--out")?;
            errors::not_an_input(&a.out, "--out", &[(&a.plan, "plan file")])?;
            let text = export::csv(&file, a.origin);
            write_atomic(&a.out, text.as_bytes()).map_err(|e| errors::write(&a.out, &e))?;
            let _ = writeln!(
                s,
                "{} ({} UAVs x {} steps{})",
                a.out.display(),
                file.uavs.len(),
                file.horizon,
                a.origin
                    .map(|o| format!(", lat/lon around {o}"))
                    .unwrap_or_default()
            );
        }
        ExportFormat::QgcWpl | ExportFormat::QgcPlan => {
            let wpl_format = a.format == ExportFormat::QgcWpl;
            let settings = settings(&a);
            let missions = mission::missions(&file, &settings).map_err(|e| anyhow!("{e}"))?;
            let written = common::write_folder(&a.out, |stage| {
                let mut names = Vec::new();
                for m in &missions {
                    let (name, text) = if wpl_format {
                        (export::wpl_file_name(m.uav), wpl::write(&m.items))
                    } else {
                        let mut t = serde_json::to_string_pretty(&mission::qgc_plan(m))?;
                        t.push('\n');
                        (mission::plan_file_name(m.uav), t)
                    };
                    // Never two missions under one name (the reader refuses twin ids; this
                    // holds whatever built the file).
                    if names.contains(&name) {
                        return Err(anyhow::anyhow!(
                            "{}: two UAVs would both be written as {name}",
                            a.plan.display()
                        ));
                    }
                    std::fs::write(stage.join(&name), text)
                        .map_err(|e| errors::write(&a.out.join(&name), &e))?;
                    names.push(name);
                }
                Ok(names)
            })?;
            for (p, m) in written.iter().zip(&missions) {
                report(&mut s, &p.display().to_string(), m, &settings);
            }
        }
    }
    common::print(&s)?;
    Ok(ExitCode::SUCCESS)
}

/// The report of one mission: a summary line, then the legs, speeds, sharp turns and the
/// arrival error left.
fn report(s: &mut String, path: &str, m: &Mission, settings: &MissionSettings) {
    let r = &m.report;
    let _ = writeln!(
        s,
        "{path} ({} waypoints, {} items, origin {}, altitude {} m)",
        r.waypoints,
        m.items.len(),
        settings.origin,
        r.altitude
    );
    let speeds = r
        .speed_range()
        .map(|(lo, hi)| format!("{lo:.3}-{hi:.3} m/s"))
        .unwrap_or_else(|| "none".into());
    let _ = writeln!(
        s,
        "  UAV {}: {} legs, speeds {speeds}, max arrival error {:.3} s (tolerance {} s)",
        r.uav,
        r.legs.len(),
        r.max_arrival_error_s,
        mission::ARRIVAL_TOLERANCE_S
    );
    let shown: Vec<String> = r
        .sharp_turns
        .iter()
        .take(8)
        .map(|t| format!("step {} at {} ({:.0}°)", t.step, t.label, t.angle_deg))
        .collect();
    let more = r.sharp_turns.len().saturating_sub(shown.len());
    let _ = writeln!(
        s,
        "  {} turns sharper than {}°{}{}{}",
        r.sharp_turns.len(),
        settings.turn_threshold_deg,
        if shown.is_empty() { "" } else { ": " },
        shown.join(", "),
        if more > 0 {
            format!(", and {more} more")
        } else {
            String::new()
        }
    );
}
