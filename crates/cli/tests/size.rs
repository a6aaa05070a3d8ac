//! `omaco size`: the smallest fleet, the period factor, the files it writes, and bad input.

use std::fs;

use omaco_model::PlanFile;
use tempfile::TempDir;

mod common;
use common::run;

/// A fast planner and few seeds keep the suite quick in a debug build.
const FAST: &[&str] = &[
    "--planner",
    "greedy-overdue",
    "--rollouts",
    "10",
    "--seeds",
    "2",
    "--quiet",
];

/// The number after `prefix` on the line that starts with `line`.
fn number_after(text: &str, line: &str, prefix: &str) -> Option<f64> {
    let l = text.lines().find(|l| l.starts_with(line))?;
    let rest = &l[l.find(prefix)? + prefix.len()..];
    let num: String = rest
        .trim_start()
        .chars()
        .take_while(|c| c.is_ascii_digit() || *c == '.')
        .collect();
    num.parse().ok()
}

#[test]
fn size_finds_a_fleet_at_or_above_the_bound_and_writes_it() {
    let dir = TempDir::new().unwrap();
    let mut args = vec!["size", "paper-complete-10"];
    args.extend_from_slice(FAST);
    let out = run(dir.path(), &args);
    assert_eq!(out.code, 0, "{out:?}");
    let bound = number_after(&out.stdout, "bound", "M ≥").expect("bound line") as usize;
    let smallest = number_after(&out.stdout, "smallest", "M =").expect("smallest line") as usize;
    assert!(bound >= 1 && smallest >= bound, "{}", out.stdout);
    // The table has a row for the answer and one for the answer + 1.
    assert!(
        out.stdout.contains(&format!("| {smallest} | ")),
        "{}",
        out.stdout
    );
    assert!(
        out.stdout.contains(&format!("| {} | ", smallest + 1)),
        "{}",
        out.stdout
    );
    // The plan file has that many UAVs, and the checker passes it with J1 = 0.
    let plan = dir.path().join("paper-complete-10.size.plan.json");
    let file = PlanFile::read(&plan).unwrap();
    assert_eq!(file.plan().paths.len(), smallest);
    assert_eq!(file.metrics.j1, 0.0);
    let verify = run(dir.path(), &["verify", "paper-complete-10.size.plan.json"]);
    assert_eq!(verify.code, 0, "{verify:?}");
    for ext in ["svg", "png"] {
        let f = dir.path().join(format!("paper-complete-10.size.{ext}"));
        assert!(fs::metadata(&f).unwrap().len() > 100, "{f:?}");
    }
    // Nothing on stderr with --quiet; the same answer again (seeds are explicit).
    assert!(out.stderr.is_empty(), "{}", out.stderr);
    let again = run(dir.path(), &args);
    assert_eq!(again.stdout, out.stdout);
}

#[test]
fn progress_goes_to_stderr() {
    let dir = TempDir::new().unwrap();
    let out = run(
        dir.path(),
        &[
            "size",
            "paper-complete-10",
            "--planner",
            "greedy-overdue",
            "--seeds",
            "1",
            "--out",
            "p.json",
            "--figure",
            "fig",
        ],
    );
    assert_eq!(out.code, 0, "{out:?}");
    assert!(out.stderr.contains("omaco: size: M = "), "{}", out.stderr);
    assert!(!out.stdout.contains("omaco: size:"), "{}", out.stdout);
    assert!(dir.path().join("p.json").exists() && dir.path().join("fig.svg").exists());
}

#[test]
fn scale_periods_bisects_above_the_bound() {
    let dir = TempDir::new().unwrap();
    let mut args = vec!["size", "paper-incomplete-15", "--scale-periods"];
    args.extend_from_slice(FAST);
    let out = run(dir.path(), &args);
    assert_eq!(out.code, 0, "{out:?}");
    let bound = number_after(&out.stdout, "bound", "periods × ≥").expect("bound");
    let tight = number_after(&out.stdout, "tightest", "periods ×").expect("tightest");
    assert!(bound > 0.0 && tight + 1e-4 >= bound, "{}", out.stdout);
    let plan = dir.path().join("paper-incomplete-15.size.plan.json");
    let file = PlanFile::read(&plan).unwrap();
    // The fleet is the scenario's, the periods the scaled ones.
    assert_eq!(file.plan().paths.len(), 3);
    assert_eq!(file.metrics.j1, 0.0);
    assert_eq!(
        run(
            dir.path(),
            &["verify", "paper-incomplete-15.size.plan.json"]
        )
        .code,
        0
    );
}

#[test]
fn impossible_periods_say_so_and_write_no_plan() {
    let dir = TempDir::new().unwrap();
    let text = fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../configs/scenarios/paper-complete-10.toml"
    ))
    .unwrap();
    // One period shorter than a step (5 s): no fleet meets it with the tail counted.
    let text = text.replacen("period = ", "period = 4.0 # ", 1);
    let toml = dir.path().join("tight.toml");
    fs::write(&toml, text).unwrap();
    let mut args = vec!["size", toml.to_str().unwrap()];
    args.extend_from_slice(FAST);
    let out = run(dir.path(), &args);
    assert_eq!(out.code, 0, "{out:?}");
    assert!(
        out.stdout.contains("no fleet of any size"),
        "{}",
        out.stdout
    );
    assert!(out.stdout.contains("none written"), "{}", out.stdout);
    assert!(!dir.path().join("paper-complete-10.size.plan.json").exists());
}

#[test]
fn bad_input_gives_exit_2_and_one_line() {
    let dir = TempDir::new().unwrap();
    for (args, needle) in [
        (vec!["size", "nowhere.toml"], "nowhere.toml"),
        (vec!["size", "--max-uavs", "100000"], "at most 64"),
        (vec!["size", "--max-uavs", "0"], "at least 1"),
        (vec!["size", "--share", "0"], "(0, 1]"),
        (vec!["size", "--share", "1.5"], "(0, 1]"),
        (vec!["size", "--seeds", "0"], "at least 1"),
        (vec!["size", "--seeds", "5000"], "at most 1000"),
        (vec!["size", "--planner", "nope"], "unknown planner"),
        (
            vec!["size", "--out", "missing/dir/p.json"],
            "does not exist",
        ),
        (vec!["size", "--reading", "sideways"], "sideways"),
    ] {
        let out = run(dir.path(), &args);
        assert_eq!(out.code, 2, "{args:?}: {out:?}");
        assert!(
            out.stderr.starts_with("omaco: error: "),
            "{args:?}: {}",
            out.stderr
        );
        assert_eq!(
            out.stderr.trim_end().lines().count(),
            1,
            "{args:?}: {}",
            out.stderr
        );
        assert!(out.stderr.contains(needle), "{args:?}: {}", out.stderr);
        assert!(out.stdout.is_empty(), "{args:?}");
    }
    // Nothing was written by any refused run.
    assert_eq!(fs::read_dir(dir.path()).unwrap().count(), 0);
}
