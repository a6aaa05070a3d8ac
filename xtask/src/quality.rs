//! `cargo xtask quality`: the quality benchmark (`omaco_repro::quality`), written to
//! `docs/quality.md` and `docs/figures/quality.{svg,png}` unless `--out` says otherwise.

use std::path::Path;

use anyhow::{Context, Result, bail};
use omaco_repro::quality::{Options, run as run_quality};

use crate::value;

pub fn run(root: &Path, args: &[String]) -> Result<()> {
    let mut opts = Options {
        out: root.join("docs"),
        maps: root.join("configs").join("maps").join("patrolling_sim"),
        seeds: 30,
        planners: None,
        candidate: None,
        quick: false,
        commit: crate::reproduce::commit(root),
    };
    let mut seeds_given = false;
    let mut i = 0;
    while i < args.len() {
        match args[i].as_str() {
            "--out" => opts.out = value(args, &mut i, "--out")?.into(),
            "--seeds" => {
                let v = value(args, &mut i, "--seeds")?;
                opts.seeds = v
                    .parse()
                    .with_context(|| format!("--seeds {v:?} is not a number"))?;
                if opts.seeds == 0 {
                    bail!("--seeds must be at least 1");
                }
                seeds_given = true;
            }
            "--planners" => {
                let v = value(args, &mut i, "--planners")?;
                let list: Vec<String> = v
                    .split(',')
                    .map(str::trim)
                    .filter(|s| !s.is_empty())
                    .map(String::from)
                    .collect();
                if list.is_empty() {
                    bail!("--planners needs at least one name");
                }
                opts.planners = Some(list);
            }
            "--candidate" => opts.candidate = Some(value(args, &mut i, "--candidate")?.into()),
            "--quick" => opts.quick = true,
            other => bail!("unknown flag {other:?} for quality"),
        }
        i += 1;
    }
    if opts.quick && !seeds_given {
        opts.seeds = 3;
    }
    eprintln!(
        "quality: {} seeds{}, output in {}",
        opts.seeds,
        if opts.quick { " (quick)" } else { "" },
        opts.out.display()
    );
    let out = run_quality(&opts, &mut |line| eprintln!("  {line}"))?;
    println!(
        "candidate {}: {} of {} instances pass; {} plans checked, {} infeasible; {:.1} s",
        out.candidate,
        out.passed,
        out.instances,
        out.plans_checked,
        out.plans_infeasible,
        out.seconds
    );
    println!("report: {}", out.report.display());
    Ok(())
}
