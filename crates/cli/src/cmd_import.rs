//! `omaco import-graph`: a scenario file from a patrolling_sim `.graph` map.

use std::fmt::Write;
use std::process::ExitCode;

use anyhow::Error;
use omaco_model::planfile::write_atomic;
use omaco_model::scenario::import::{PeriodRule, from_patrolling_sim};

use crate::args::{ImportArgs, PeriodArg};
use crate::common;
use crate::errors;

pub fn run(a: ImportArgs) -> Result<ExitCode, Error> {
    errors::writable_file(&a.out, "--out")?;
    errors::expect_file(&a.map, "patrolling_sim map")?;
    let rule = match a.period {
        PeriodArg::Auto => PeriodRule::Auto,
        PeriodArg::Seconds(s) => PeriodRule::Fixed(s),
    };
    let scenario =
        from_patrolling_sim(&a.map, a.scale, rule, a.uavs, a.steps).map_err(errors::map)?;
    let period = match a.period {
        PeriodArg::Auto => "auto".to_string(),
        PeriodArg::Seconds(s) => s.to_string(),
    };
    let mut text = String::new();
    let _ = writeln!(
        text,
        "# Imported from {} by omaco import-graph --scale {} --period {period} --uavs {} \
         --steps {}",
        a.map.display(),
        a.scale,
        a.uavs,
        a.steps
    );
    let _ = writeln!(
        text,
        "# δ = {} m, v = {} m/s; periods: {}",
        scenario.segment_length,
        scenario.speed,
        match a.period {
            PeriodArg::Auto => format!(
                "auto, {} s for every node (1.5 x closed walk / M)",
                common::secs(scenario.periods.first().copied().unwrap_or(0.0))
            ),
            PeriodArg::Seconds(s) => format!("{} s for every node", common::secs(s)),
        }
    );
    text.push_str(&scenario.to_toml_string());
    write_atomic(&a.out, text.as_bytes()).map_err(|e| errors::write(&a.out, &e))?;
    let starts: Vec<&str> = scenario
        .starts
        .iter()
        .map(|&s| scenario.topology.nodes()[s].id.as_str())
        .collect();
    let mut s = String::new();
    let _ = writeln!(
        s,
        "{}: scenario {:?}, {} task nodes, {} edges, {} UAVs starting at {}, K = {}, period {} s",
        a.out.display(),
        scenario.name,
        scenario.topology.node_count(),
        scenario.topology.edges().len(),
        scenario.uav_count(),
        starts.join(", "),
        scenario.steps,
        common::secs(scenario.periods.first().copied().unwrap_or(0.0))
    );
    common::print(&s)?;
    // Indoor maps at scale 1 have edges shorter than one segment: every edge becomes a
    // single step and the site is far from the UAV world the planners are made for.
    let edges = scenario.topology.edges();
    let mean = edges.iter().map(|e| e.length).sum::<f64>() / edges.len().max(1) as f64;
    if mean < 2.0 * scenario.segment_length {
        eprintln!(
            "omaco: warning: the mean edge is {mean:.1} m, under two segments of {} m; \
             a larger --scale (e.g. {:.0}) gives the planners room",
            scenario.segment_length,
            (300.0 * a.scale / mean.max(1e-9)).ceil()
        );
    }
    Ok(ExitCode::SUCCESS)
}
