//! `omaco plot`: the graph, paths, periods and timeline figures of a plan file, SVG and PNG.

use std::fmt::Write;
use std::process::ExitCode;

use anyhow::Error;
use omaco_repro::figures;

use crate::args::PlotArgs;
use crate::common;
use crate::errors;

pub fn run(a: PlotArgs) -> Result<ExitCode, Error> {
    let (file, instance) = common::read_plan(&a.plan)?;
    let plan = file.plan();
    omaco_cli::export::check_nodes(&file)
        .map_err(|e| anyhow::anyhow!("{}: {e}", a.plan.display()))?;
    let eval = omaco_model::evaluate(&instance, &plan);
    let what = format!(
        "{}, {} seed {}",
        file.scenario, file.planner.name, file.planner.seed
    );
    let written = common::write_folder(&a.out, |stage| {
        let mut names = Vec::new();
        let mut add = |w: figures::Written| {
            for p in [w.svg, w.png] {
                if let Some(n) = p.file_name() {
                    names.push(n.to_string_lossy().into_owned());
                }
            }
        };
        add(
            figures::graph(&instance, &format!("Graph: {what}"), &stage.join("graph"))
                .map_err(errors::figure)?,
        );
        add(figures::paths(
            &instance,
            &plan,
            &format!("Paths: {what}"),
            &stage.join("paths"),
        )
        .map_err(errors::figure)?);
        add(figures::periods(
            &instance,
            &eval,
            &format!("Periods: {what}"),
            &stage.join("periods"),
        )
        .map_err(errors::figure)?);
        add(figures::timeline(
            &instance,
            &plan,
            &format!("Timeline: {what}"),
            &stage.join("timeline"),
        )
        .map_err(errors::figure)?);
        Ok(names)
    })?;
    let mut s = String::new();
    for p in &written {
        let _ = writeln!(s, "{}", p.display());
    }
    common::print(&s)?;
    Ok(ExitCode::SUCCESS)
}
