//! `omaco import-graph`: a scenario file from a patrolling_sim `.graph` map.

use std::fmt::Write;
use std::process::ExitCode;

use anyhow::Error;
use omaco_model::planfile::write_atomic;
use omaco_model::scenario::import::{
    Derivation, ImportSettings, MIN_AUTO_STEPS, MIN_MEAN_SEGMENTS, MIN_PERIODS, PeriodRule,
    import_patrolling_sim,
};

use crate::args::{ImportArgs, PeriodArg};
use crate::common;
use crate::errors;

pub fn run(a: ImportArgs) -> Result<ExitCode, Error> {
    errors::writable_file(&a.out, "--out")?;
    errors::not_an_input(&a.out, "--out", &[(&a.map, "map")])?;
    errors::expect_file(&a.map, "patrolling_sim map")?;
    let rule = match a.period {
        PeriodArg::Auto => PeriodRule::Auto,
        PeriodArg::Seconds(s) => PeriodRule::Fixed(s),
    };
    let settings = ImportSettings {
        scale: a.scale,
        periods: rule,
        uavs: a.uavs,
        steps: a.steps,
    };
    let imported = import_patrolling_sim(&a.map, &settings).map_err(errors::map)?;
    let (scenario, how) = (&imported.scenario, &imported.derivation);
    let period = match a.period {
        PeriodArg::Auto => "auto".to_string(),
        PeriodArg::Seconds(s) => s.to_string(),
    };
    let mut text = String::new();
    // The first line repeats the import with every value fixed, so it can be rerun as is.
    let _ = writeln!(
        text,
        "# Imported from {} by omaco import-graph --scale {} --period {period} --uavs {} \
         --steps {}",
        a.map.display(),
        omaco_graph::number(how.scale),
        a.uavs,
        scenario.steps
    );
    text.push_str(&header(how, scenario.uav_count(), a.period));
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
        "{}: scenario {:?}, {} task nodes, {} edges, {} UAVs starting at {}, K = {}, period {} s, \
         scale {}",
        a.out.display(),
        scenario.name,
        scenario.topology.node_count(),
        scenario.topology.edges().len(),
        scenario.uav_count(),
        starts.join(", "),
        scenario.steps,
        common::secs(scenario.periods.first().copied().unwrap_or(0.0)),
        omaco_graph::number(how.scale)
    );
    common::print(&s)?;
    for w in &how.warnings {
        crate::errors::say!("omaco: warning: {w}");
    }
    Ok(ExitCode::SUCCESS)
}

/// The comment lines that say how scale, periods and horizon were chosen.
fn header(how: &Derivation, uavs: usize, period: PeriodArg) -> String {
    let c = omaco_model::scenario::import::DEFAULT_SEGMENT_LENGTH
        / omaco_model::scenario::import::DEFAULT_SPEED;
    let mut t = String::new();
    let _ = writeln!(
        t,
        "# δ = {} m, v = {} m/s (one step = {} s); scale {}{}: mean edge {:.1} m",
        omaco_model::scenario::import::DEFAULT_SEGMENT_LENGTH,
        omaco_model::scenario::import::DEFAULT_SPEED,
        common::secs(c),
        omaco_graph::number(how.scale),
        if how.scale_auto {
            format!(
                " (auto: the smallest whole factor with a mean edge of at least \
                 {MIN_MEAN_SEGMENTS} segments)"
            )
        } else {
            String::new()
        },
        how.mean_edge
    );
    let _ = writeln!(
        t,
        "# L = {} steps: a closed walk through every node (nearest neighbour over shortest \
         paths, then 2-opt); M = {uavs} UAVs spread evenly on it revisit each node every \
         ⌈L / M⌉ = {} steps",
        how.walk_steps,
        how.walk_steps.div_ceil(uavs.max(1) as u64)
    );
    let _ = writeln!(
        t,
        "# C = {} steps: a plan that cuts that walk into M pieces, each flown by one UAV after \
         a shortest path from its start, visits every node within C steps",
        how.cover_steps
    );
    let _ = writeln!(
        t,
        "# R = ⌈Σ m_i / M⌉ = {} steps (m_i: the shortest edge at node i; every visit leaves \
         over one, and the fleet flies M segments a step): no plan keeps every period under R",
        how.rate_bound_steps
    );
    if how.dead_ends {
        let _ = writeln!(
            t,
            "# dead ends: UAVs spread on one walk would meet head-on in them, so T is also at \
             least 2 P = {} steps, P the longest piece of that cut, shuttled by its own UAV",
            2 * how.piece_steps
        );
    }
    let _ = match period {
        PeriodArg::Auto => writeln!(
            t,
            "# periods: auto, T = max(⌈1.5 L / M⌉, C - 1{}) = {} steps = {} s for every node",
            if how.dead_ends { ", 2 P" } else { "" },
            how.auto_period_steps,
            common::secs(how.auto_period_steps as f64 * c)
        ),
        PeriodArg::Seconds(s) => writeln!(
            t,
            "# periods: {} s ({} steps) for every node, as given (auto would be {} steps)",
            common::secs(s),
            common::secs(how.period_steps),
            how.auto_period_steps
        ),
    };
    let _ = writeln!(
        t,
        "# horizon: {}; any plan that visits every node needs at least {} steps",
        if how.steps_auto {
            format!("auto, K = max({MIN_AUTO_STEPS}, {MIN_PERIODS} T + 1, C)")
        } else {
            "as given".to_string()
        },
        how.cover_lower
    );
    for w in &how.warnings {
        let _ = writeln!(t, "# warning: {w}");
    }
    t
}
