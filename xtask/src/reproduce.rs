//! `cargo xtask reproduce-paper`.

use std::path::Path;

use anyhow::{Context, Result, bail};
use omaco_repro::reproduce::{Options, reproduce};

use crate::value;

pub fn run(root: &Path, args: &[String]) -> Result<()> {
    let mut opts = Options {
        out: root.join("target").join("repro"),
        seeds: 30,
        quick: false,
        commit: commit(root),
        layout_seeds: 10,
    };
    let mut publish = false;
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
            "--quick" => opts.quick = true,
            "--publish" => publish = true,
            other => bail!("unknown flag {other:?} for reproduce-paper"),
        }
        i += 1;
    }
    if opts.quick && !seeds_given {
        opts.seeds = 3;
    }
    // Fewer seeds on each of the 20 generated layouts than on the hand-made ones (the
    // report says how many), so that the whole run stays within minutes.
    opts.layout_seeds = opts.layout_seeds.min(opts.seeds);
    eprintln!(
        "reproduce-paper: {} seeds{}, output in {}",
        opts.seeds,
        if opts.quick { " (quick)" } else { "" },
        opts.out.display()
    );
    let summary = reproduce(&opts, &mut |line| eprintln!("  {line}"))?;
    println!(
        "wrote {} files in {:.1} s; report: {}",
        summary.files.len(),
        summary.seconds,
        summary.report.display()
    );
    println!(
        "{} plans checked by the model's checker, {} with a violation",
        summary.plans_checked, summary.plans_with_violations
    );
    if publish {
        let docs = root.join("docs");
        let figures = docs.join("figures");
        std::fs::create_dir_all(&figures)?;
        std::fs::copy(opts.out.join("REPORT.md"), docs.join("reproduction.md"))?;
        std::fs::copy(opts.out.join("privacy.md"), docs.join("privacy.md"))?;
        for entry in std::fs::read_dir(opts.out.join("figures"))? {
            let entry = entry?;
            std::fs::copy(entry.path(), figures.join(entry.file_name()))?;
        }
        println!("published to {}", docs.display());
    }
    Ok(())
}

/// The commit the outputs come from, when git can tell.
pub(crate) fn commit(root: &Path) -> Option<String> {
    let out = std::process::Command::new("git")
        .args(["rev-parse", "--short", "HEAD"])
        .current_dir(root)
        .output()
        .ok()?;
    let s = String::from_utf8(out.stdout).ok()?.trim().to_string();
    let dirty = std::process::Command::new("git")
        .args(["status", "--porcelain", "--untracked-files=no"])
        .current_dir(root)
        .output()
        .ok()
        .is_some_and(|o| !o.stdout.is_empty());
    (!s.is_empty()).then(|| if dirty { format!("{s}+changes") } else { s })
}
