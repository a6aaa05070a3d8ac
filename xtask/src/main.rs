//! Project tasks: `cargo xtask <task>` (aliased in `.cargo/config.toml`).
//!
//! - `reproduce-paper [--out DIR] [--seeds N] [--quick] [--publish]`: every table and
//!   figure of the paper (`omaco_repro::reproduce`); `--publish` also copies the report
//!   into `docs/reproduction.md`, `docs/privacy.md` and `docs/figures/`.
//! - `bench [--quick] [--no-doc]`: the performance targets, measured, written to
//!   `docs/performance.md`.
//! - `docs`: rewrites every command session of `README.md` and `docs/*.md` from real runs
//!   (`UPDATE_DOCS=1` on `crates/cli/tests/docs.rs`, which fails on drift without it).
//! - `sizing [--check] [-- FLAGS]`: `omaco size` on every shipped scenario and map, into
//!   `docs/sizing.md`.
//! - `quality [--seeds N] [--planners a,b] [--candidate NAME] [--quick] [--out DIR]`:
//!   every planner on maps, paper scenarios and generated sites, written to
//!   `docs/quality.md` (`omaco_repro::quality`).
//! - `operations [--quick] [--loops]`: the fault-injection suite (replanning) and the
//!   loop table (`--loops`: that table alone), into
//!   `docs/operations.md`.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};

mod bench;
mod operations;
mod quality;
mod reproduce;
mod sizing;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("xtask sits in the workspace root")
        .to_path_buf()
}

fn usage() -> &'static str {
    "usage: cargo xtask <task>\n\
     tasks:\n  \
     reproduce-paper [--out DIR] [--seeds N] [--quick] [--publish]\n  \
     bench [--quick] [--no-doc]\n  \
     docs\n  \
     sizing [--check] [-- FLAGS]\n  \
     quality [--seeds N] [--planners a,b] [--candidate NAME] [--quick] [--out DIR]\n  \
     operations [--quick] [--loops]\n"
}

fn main() -> Result<()> {
    let mut args = std::env::args().skip(1);
    let Some(task) = args.next() else {
        eprint!("{}", usage());
        std::process::exit(2);
    };
    let rest: Vec<String> = args.collect();
    match task.as_str() {
        "reproduce-paper" => reproduce::run(&root(), &rest),
        "bench" => bench::run(&root(), &rest),
        "bench-child" => bench::child(&rest),
        "docs" => docs(&root()),
        "sizing" => sizing::run(&root(), &rest),
        "quality" => quality::run(&root(), &rest),
        "operations" => operations::run(&root(), &rest),
        "-h" | "--help" | "help" => {
            print!("{}", usage());
            Ok(())
        }
        other => bail!("unknown task {other:?}\n{}", usage()),
    }
}

/// The value after flag `name` in `args`.
pub(crate) fn value<'a>(args: &'a [String], i: &mut usize, name: &str) -> Result<&'a str> {
    *i += 1;
    args.get(*i)
        .map(String::as_str)
        .with_context(|| format!("{name} needs a value"))
}

/// `cargo xtask docs`: the documented sessions rewritten by the test that checks them.
fn docs(root: &Path) -> Result<()> {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let status = std::process::Command::new(cargo)
        .args(["test", "-p", "omaco-cli", "--test", "docs"])
        .env("UPDATE_DOCS", "1")
        .current_dir(root)
        .status()
        .context("cannot run cargo test")?;
    if !status.success() {
        bail!("the docs test failed while rewriting: {status}");
    }
    println!("rewrote the command sessions of README.md and docs/; review `git diff`");
    Ok(())
}
