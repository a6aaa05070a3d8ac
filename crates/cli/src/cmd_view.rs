//! `omaco view`: a self-contained HTML page that plays a plan (`omaco_cli::viewer`).

use std::fmt::Write;
use std::process::ExitCode;

use anyhow::{Error, anyhow};
use omaco_cli::viewer;
use omaco_model::planfile::write_atomic;

use crate::args::ViewArgs;
use crate::common;
use crate::errors;

pub fn run(a: ViewArgs) -> Result<ExitCode, Error> {
    errors::writable_file(&a.out, "--out")?;
    errors::not_an_input(&a.out, "--out", &[(&a.plan, "plan file")])?;
    let (file, _instance) = common::read_plan(&a.plan)?;
    omaco_cli::export::check_nodes(&file).map_err(|e| anyhow!("{}: {e}", a.plan.display()))?;
    let page = viewer::page(&file);
    write_atomic(&a.out, page.as_bytes()).map_err(|e| errors::write(&a.out, &e))?;
    let mut s = String::new();
    let _ = writeln!(
        s,
        "{} ({} task nodes, {} UAVs, {} steps; open it in a browser, #step=K opens step K)",
        a.out.display(),
        file.metrics.per_node.len(),
        file.uavs.len(),
        file.horizon
    );
    common::print(&s)?;
    Ok(ExitCode::SUCCESS)
}
