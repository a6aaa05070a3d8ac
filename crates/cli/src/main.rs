//! `omaco`: plan, check, evaluate, compare, draw and export multi-UAV persistent-monitoring
//! plans (user guide: `docs/cli.md`).
//!
//! Exit codes: 0 success; 1 `verify` found violations or claims that do not hold; 2 bad
//! input of any kind (one line on stderr, `omaco: error: ...`); 3 the plan that `solve`,
//! `replan` or `continue` wrote breaks a constraint; 130 / 143 interrupted by
//! SIGINT / SIGTERM (temporary files removed, outputs untouched). Library errors become
//! messages in one place, [`errors`].

mod args;
mod cleanup;
mod cmd_compare;
mod cmd_evaluate;
mod cmd_export;
mod cmd_import;
mod cmd_ops;
mod cmd_plot;
mod cmd_size;
mod cmd_solve;
mod cmd_verify;
mod cmd_view;
mod common;
mod errors;

use std::process::ExitCode;

use clap::Parser;

use args::{Cli, Command};

fn main() -> ExitCode {
    let _ = common::STARTED.set(std::time::Instant::now());
    errors::install_panic_hook();
    cleanup::install();
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => return errors::clap_exit(e),
    };
    let result = match cli.command {
        Command::Solve(a) => cmd_solve::run(a),
        Command::Verify(a) => cmd_verify::run(a),
        Command::Evaluate(a) => cmd_evaluate::run(a),
        Command::Compare(a) => cmd_compare::run(a),
        Command::Plot(a) => cmd_plot::run(a),
        Command::Export(a) => cmd_export::run(a),
        Command::ImportGraph(a) => cmd_import::run(a),
        Command::View(a) => cmd_view::run(a),
        Command::Size(a) => cmd_size::run(a),
        Command::Replan(a) => cmd_ops::replan(a),
        Command::Continue(a) => cmd_ops::cont(a),
    };
    match result {
        Ok(code) => code,
        Err(e) => errors::report(&e),
    }
}
