//! What the CLI test files share: running the `omaco` binary and reading its output.
// Each test file is its own crate and uses only some of these.
#![allow(dead_code)]

use std::path::Path;

use assert_cmd::Command;

pub const COMPLETE: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../configs/scenarios/paper-complete-10.toml"
);
pub const INCOMPLETE: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../configs/scenarios/paper-incomplete-15.toml"
);

/// What one run of the binary gave.
#[derive(Debug)]
pub struct Out {
    pub code: i32,
    pub stdout: String,
    pub stderr: String,
}

/// Runs `omaco ARGS` in `dir`.
#[track_caller]
pub fn run(dir: &Path, args: &[&str]) -> Out {
    let out = Command::cargo_bin("omaco")
        .unwrap()
        .current_dir(dir)
        .args(args)
        .output()
        .unwrap();
    Out {
        code: out.status.code().unwrap_or(-1),
        stdout: String::from_utf8(out.stdout).unwrap(),
        stderr: String::from_utf8(out.stderr).unwrap(),
    }
}

/// Runs and expects exit 0.
#[track_caller]
pub fn ok(dir: &Path, args: &[&str]) -> Out {
    let out = run(dir, args);
    assert_eq!(out.code, 0, "omaco {args:?} failed: {out:?}");
    out
}
