//! `omaco export`: a plan's waypoints as GeoJSON, QGroundControl WPL 110 or CSV.

use std::fmt::Write;
use std::process::ExitCode;

use anyhow::{Error, anyhow};
use omaco_cli::export;
use omaco_cli::wpl;
use omaco_model::planfile::write_atomic;

use crate::args::{ExportArgs, ExportFormat};
use crate::common;
use crate::errors;

pub fn run(a: ExportArgs) -> Result<ExitCode, Error> {
    let (file, instance) = common::read_plan(&a.plan)?;
    export::check_nodes(&file).map_err(|e| anyhow!("{}: {e}", a.plan.display()))?;
    let violations = omaco_model::check(&instance, &file.plan()).violations.len();
    if violations > 0 {
        eprintln!(
            "omaco: warning: the plan breaks {violations} constraint(s); see omaco verify {}",
            a.plan.display()
        );
    }
    let origin = a.origin.unwrap_or_default();
    let mut s = String::new();
    match a.format {
        ExportFormat::Geojson => {
            errors::writable_file(&a.out, "--out")?;
            let mut text = serde_json::to_string_pretty(&export::geojson(&file, origin))?;
            text.push('\n');
            write_atomic(&a.out, text.as_bytes()).map_err(|e| errors::write(&a.out, &e))?;
            let _ = writeln!(
                s,
                "{} ({} UAVs, origin {origin})",
                a.out.display(),
                file.uavs.len()
            );
        }
        ExportFormat::Csv => {
            errors::writable_file(&a.out, "--out")?;
            let text = export::csv(&file);
            write_atomic(&a.out, text.as_bytes()).map_err(|e| errors::write(&a.out, &e))?;
            let _ = writeln!(
                s,
                "{} ({} UAVs x {} steps)",
                a.out.display(),
                file.uavs.len(),
                file.horizon
            );
        }
        ExportFormat::QgcWpl => {
            let missions = export::plan_waypoints(&file);
            let written = common::write_folder(&a.out, |stage| {
                let mut names = Vec::new();
                for (id, wps) in &missions {
                    let name = export::wpl_file_name(*id);
                    // Never two missions under one name (the reader refuses twin ids; this
                    // holds whatever built the file).
                    if names.contains(&name) {
                        return Err(anyhow::anyhow!(
                            "{}: two UAVs would both be written as {name}",
                            a.plan.display()
                        ));
                    }
                    let text = wpl::write(&export::mission(wps, origin, a.altitude));
                    std::fs::write(stage.join(&name), text)
                        .map_err(|e| errors::write(&a.out.join(&name), &e))?;
                    names.push(name);
                }
                Ok(names)
            })?;
            for (p, (_, wps)) in written.iter().zip(&missions) {
                let _ = writeln!(
                    s,
                    "{} ({} waypoints, origin {origin}, altitude {} m)",
                    p.display(),
                    wps.len(),
                    a.altitude
                );
            }
        }
    }
    common::print(&s)?;
    Ok(ExitCode::SUCCESS)
}
