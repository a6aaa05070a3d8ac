//! Every command session shown in `README.md` and `docs/*.md` is run here and compared
//! with what the page shows, so a changed number fails the test instead of going stale.
//!
//! A session is a fenced ```` ```console ```` block, or a ```` ```text ```` block whose first
//! line starts with `$ `: lines starting with `$ ` are shell commands (`omaco` is this
//! build's binary), the lines after each are its output (stdout and stderr together). The
//! sessions of one page run in order in one fresh folder holding a copy of `configs/`, so
//! a later block may read the plan an earlier one wrote. A line `...` stands for any
//! number of lines. Only wall-clock figures are normalised: the `time` line of
//! `omaco solve` and the `ms/run` column of `omaco compare`.
//!
//! After a deliberate change, rewrite the blocks from real runs with
//! `UPDATE_DOCS=1 cargo test -p omaco-cli --test docs` (or `cargo xtask docs`) and review
//! the diff.

use std::path::{Path, PathBuf};
use std::process::Command;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// One `$ command` and the lines shown after it.
#[derive(Debug, Clone)]
struct Step {
    command: String,
    output: Vec<String>,
}

/// A session block: where its body lies in the page's lines, and its steps.
#[derive(Debug, Clone)]
struct Session {
    /// Index of the first body line (after the fence) and one past the last.
    body: (usize, usize),
    steps: Vec<Step>,
    /// Whether a blank line separates one step's output from the next command.
    spaced: bool,
}

fn sessions(lines: &[&str]) -> Vec<Session> {
    let mut out = Vec::new();
    let mut i = 0;
    while i < lines.len() {
        let fence = lines[i].trim_end();
        if fence == "```console" || fence == "```text" {
            let start = i + 1;
            let mut end = start;
            while end < lines.len() && lines[end].trim_end() != "```" {
                end += 1;
            }
            let body = &lines[start..end];
            if body.first().is_some_and(|l| l.starts_with("$ ")) {
                let mut steps: Vec<Step> = Vec::new();
                for l in body {
                    if let Some(cmd) = l.strip_prefix("$ ") {
                        steps.push(Step {
                            command: cmd.to_string(),
                            output: Vec::new(),
                        });
                    } else if let Some(s) = steps.last_mut() {
                        s.output.push(l.to_string());
                    }
                }
                let spaced = steps.len() > 1
                    && steps[..steps.len() - 1]
                        .iter()
                        .all(|s| s.output.last().is_some_and(|l| l.is_empty()));
                for s in &mut steps {
                    while s.output.last().is_some_and(|l| l.is_empty()) {
                        s.output.pop();
                    }
                }
                out.push(Session {
                    body: (start, end),
                    steps,
                    spaced,
                });
            }
            i = end + 1;
        } else {
            i += 1;
        }
    }
    out
}

fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap() {
        let e = e.unwrap();
        let target = to.join(e.file_name());
        if e.file_type().unwrap().is_dir() {
            copy_dir(&e.path(), &target);
        } else {
            std::fs::copy(e.path(), target).unwrap();
        }
    }
}

/// Runs `command` with `sh` in `dir`, `$?` set to `last_rc`; returns its output lines
/// (trailing blank lines dropped) and exit code.
fn run(dir: &Path, command: &str, last_rc: i32) -> (Vec<String>, i32) {
    let bin = PathBuf::from(env!("CARGO_BIN_EXE_omaco"));
    let bin_dir = bin.parent().unwrap();
    let path = format!(
        "{}:{}",
        bin_dir.display(),
        std::env::var("PATH").unwrap_or_default()
    );
    let script = format!("(exit {last_rc}); {{ {command}\n}} 2>&1");
    let out = Command::new("sh")
        .arg("-c")
        .arg(&script)
        .current_dir(dir)
        .env("PATH", path)
        .env_remove("RAYON_NUM_THREADS")
        .output()
        .expect("sh runs");
    let text = String::from_utf8_lossy(&out.stdout);
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    while lines.last().is_some_and(|l| l.is_empty()) {
        lines.pop();
    }
    (lines, out.status.code().unwrap_or(-1))
}

/// Wall-clock figures replaced by `<t>`: `time  0.06 s (...)` and the last cell of a
/// table whose header ends in `ms/run`.
fn normalise(lines: &[String]) -> Vec<String> {
    let timed_table = lines.iter().any(|l| l.trim_end().ends_with("| ms/run |"));
    lines
        .iter()
        .map(|l| {
            if let Some(rest) = l.strip_prefix("time ") {
                let trimmed = rest.trim_start();
                let pad = rest.len() - trimmed.len();
                if let Some((num, tail)) = trimmed.split_once(' ')
                    && num.parse::<f64>().is_ok()
                {
                    return format!("time {}<t> {tail}", " ".repeat(pad));
                }
            }
            if timed_table
                && l.starts_with('|')
                && let Some(body) = l.trim_end().strip_suffix(" |")
                && let Some((head, last)) = body.rsplit_once("| ")
                && last.trim().parse::<f64>().is_ok()
            {
                return format!("{head}| <t> |");
            }
            l.clone()
        })
        .collect()
}

/// Whether `actual` matches `expected`, where an expected line `...` matches any run of
/// lines (shortest first).
fn matches(expected: &[String], actual: &[String]) -> bool {
    match expected.split_first() {
        None => actual.is_empty(),
        Some((e, rest)) if e == "..." => (0..=actual.len()).any(|k| matches(rest, &actual[k..])),
        Some((e, rest)) => actual
            .split_first()
            .is_some_and(|(a, arest)| a == e && matches(rest, arest)),
    }
}

/// The output to write back for `expected`'s shape: all of `actual`, or, where the page
/// elides with one `...`, as many leading and trailing lines as it showed.
fn rewrite(expected: &[String], actual: &[String]) -> Vec<String> {
    match expected.iter().position(|l| l == "...") {
        Some(at) if expected.iter().filter(|l| *l == "...").count() == 1 => {
            let tail = expected.len() - at - 1;
            if at + tail >= actual.len() {
                return actual.to_vec();
            }
            let mut v = actual[..at].to_vec();
            v.push("...".into());
            v.extend_from_slice(&actual[actual.len() - tail..]);
            v
        }
        _ => actual.to_vec(),
    }
}

fn pages() -> Vec<PathBuf> {
    let root = root();
    let mut v = vec![root.join("README.md")];
    let mut docs: Vec<PathBuf> = std::fs::read_dir(root.join("docs"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "md"))
        .collect();
    docs.sort();
    v.extend(docs);
    v
}

#[test]
fn documented_sessions_are_what_the_commands_print() {
    let update = std::env::var_os("UPDATE_DOCS").is_some_and(|v| v == "1");
    let mut drift = Vec::new();
    let mut checked = 0;
    for page in pages() {
        let text = std::fs::read_to_string(&page).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        let found = sessions(&lines);
        if found.is_empty() {
            continue;
        }
        let dir = tempfile::tempdir().unwrap();
        copy_dir(&root().join("configs"), &dir.path().join("configs"));
        let mut rc = 0;
        let mut rewritten: Vec<(usize, usize, Vec<String>)> = Vec::new();
        for session in &found {
            let mut body = Vec::new();
            for (n, step) in session.steps.iter().enumerate() {
                let (actual, code) = run(dir.path(), &step.command, rc);
                rc = code;
                checked += 1;
                if !matches(&normalise(&step.output), &normalise(&actual)) {
                    drift.push(format!(
                        "{}: `$ {}`\n--- shown\n{}\n--- printed\n{}\n",
                        page.strip_prefix(root()).unwrap_or(&page).display(),
                        step.command,
                        step.output.join("\n"),
                        actual.join("\n")
                    ));
                }
                if n > 0 && session.spaced {
                    body.push(String::new());
                }
                body.push(format!("$ {}", step.command));
                body.extend(rewrite(&step.output, &actual));
            }
            rewritten.push((session.body.0, session.body.1, body));
        }
        if update {
            let mut out: Vec<String> = Vec::new();
            let mut at = 0;
            for (start, end, body) in rewritten {
                out.extend(lines[at..start].iter().map(|l| l.to_string()));
                out.extend(body);
                at = end;
            }
            out.extend(lines[at..].iter().map(|l| l.to_string()));
            let mut new = out.join("\n");
            if text.ends_with('\n') {
                new.push('\n');
            }
            if new != text {
                std::fs::write(&page, new).unwrap();
            }
        }
    }
    assert!(
        checked >= 10,
        "only {checked} documented commands were found"
    );
    if update {
        return;
    }
    assert!(
        drift.is_empty(),
        "{} documented command output(s) differ from what the commands print; after a \
         deliberate change run `UPDATE_DOCS=1 cargo test -p omaco-cli --test docs` and review \
         the diff:\n\n{}",
        drift.len(),
        drift.join("\n")
    );
}

#[test]
fn the_matcher_is_strict_outside_ellipses_and_timings() {
    let s = |v: &[&str]| v.iter().map(|x| x.to_string()).collect::<Vec<_>>();
    assert!(matches(&s(&["a", "...", "z"]), &s(&["a", "b", "c", "z"])));
    assert!(matches(&s(&["a", "...", "z"]), &s(&["a", "z"])));
    assert!(!matches(&s(&["a", "...", "z"]), &s(&["a", "b"])));
    assert!(!matches(&s(&["a", "b"]), &s(&["a", "b", "c"])));
    assert_eq!(
        normalise(&s(&["time          0.06 s (best found at iteration 43)"])),
        normalise(&s(&["time          12.50 s (best found at iteration 43)"]))
    );
    assert_ne!(
        normalise(&s(&["time          0.06 s (best found at iteration 43)"])),
        normalise(&s(&["time          0.06 s (best found at iteration 44)"]))
    );
    let table = |j: &str, ms: &str| {
        s(&[
            "| planner | J | ms/run |",
            &format!("| omaco | {j} | {ms} |"),
        ])
    };
    assert_eq!(
        normalise(&table("0.18", "89.7")),
        normalise(&table("0.18", "3.1"))
    );
    assert_ne!(
        normalise(&table("0.18", "89.7")),
        normalise(&table("0.19", "89.7"))
    );
    assert_eq!(
        rewrite(
            &s(&["h", "1", "...", "9"]),
            &s(&["h", "1", "2", "3", "8", "9"])
        ),
        s(&["h", "1", "...", "9"])
    );
}
