//! `cargo xtask sizing [--check] [-- FLAGS]`: runs `omaco size` on every shipped scenario
//! and map (the maps through `omaco import-graph`, with the scales of `docs/scenarios.md`)
//! and writes what it prints into `docs/sizing.md`, between the markers. The command is
//! the binary itself, so the page shows exactly what a user gets.
//! `--check` fails when the page differs from a fresh run instead of writing it.

use std::path::Path;
use std::process::Command;
use std::time::Instant;

use anyhow::{Context, Result, bail};

const BEGIN: &str = "<!-- sizing:begin (cargo xtask sizing) -->";
const END: &str = "<!-- sizing:end -->";

/// The shipped maps with the import settings of `docs/scenarios.md`: scale and UAVs.
const MAPS: &[(&str, &str, &str)] = &[
    ("grid", "100", "3"),
    ("example", "30", "3"),
    ("cumberland", "50", "4"),
    ("1r5", "80", "2"),
];

fn omaco(root: &Path, args: &[&str]) -> Result<String> {
    // The binary in the profile xtask itself was built in: release through the alias,
    // the dev profile with `cargo run -p xtask -- sizing` (no release build needed).
    let profile: &[&str] = if cfg!(debug_assertions) {
        &[]
    } else {
        &["--release"]
    };
    let out = Command::new(env!("CARGO"))
        .current_dir(root)
        .arg("run")
        .args(profile)
        .args(["--quiet", "-p", "omaco-cli", "--bin", "omaco", "--"])
        .args(args)
        .output()
        .context("cannot run cargo")?;
    if !out.status.success() {
        bail!(
            "omaco {}: {}",
            args.join(" "),
            String::from_utf8_lossy(&out.stderr).trim()
        );
    }
    Ok(String::from_utf8_lossy(&out.stdout).into_owned())
}

pub fn run(root: &Path, args: &[String]) -> Result<()> {
    let check = args.iter().any(|a| a == "--check");
    let extra: Vec<&str> = args
        .iter()
        .skip_while(|a| *a != "--")
        .skip(1)
        .map(String::as_str)
        .collect();
    let work = root.join("target").join("sizing");
    std::fs::create_dir_all(&work).with_context(|| format!("cannot create {}", work.display()))?;
    let mut cases: Vec<(String, String)> = Vec::new();
    let scenarios = root.join("configs").join("scenarios");
    let mut files: Vec<_> = std::fs::read_dir(&scenarios)
        .with_context(|| format!("cannot read {}", scenarios.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    files.sort();
    for f in files {
        let rel = f.strip_prefix(root).unwrap_or(&f).display().to_string();
        cases.push((rel.clone(), rel));
    }
    for (map, scale, uavs) in MAPS {
        let graph = format!("configs/maps/patrolling_sim/{map}.graph");
        let toml = work.join(format!("{map}.toml"));
        let toml_s = toml.display().to_string();
        omaco(
            root,
            &[
                "import-graph",
                &graph,
                "--scale",
                scale,
                "--uavs",
                uavs,
                "--out",
                &toml_s,
            ],
        )?;
        cases.push((
            format!("{graph} (import-graph --scale {scale} --uavs {uavs})"),
            toml_s,
        ));
    }
    let mut body = String::new();
    for (title, path) in &cases {
        let stem = Path::new(path)
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default();
        let plan = work
            .join(format!("{stem}.size.plan.json"))
            .display()
            .to_string();
        let figure = work.join(format!("{stem}.size")).display().to_string();
        let mut a = vec![
            "size",
            path.as_str(),
            "--quiet",
            "--out",
            &plan,
            "--figure",
            &figure,
        ];
        a.extend(extra.iter().copied());
        eprintln!("sizing: {title}");
        let started = Instant::now();
        let text = omaco(root, &a)?;
        let secs = started.elapsed().as_secs_f64();
        // Paths of this machine's work folder say nothing on the page.
        let text = text.replace(&format!("{}/", work.display()), "");
        body.push_str(&format!("\n### {title}\n\n```text\n{}```\n", text));
        body.push_str(&format!(
            "\n(wall time {secs:.1} s on the machine that wrote this page)\n"
        ));
        eprintln!("  {secs:.1} s");
    }
    let page = root.join("docs").join("sizing.md");
    let old = std::fs::read_to_string(&page)
        .with_context(|| format!("cannot read {}", page.display()))?;
    let (Some(b), Some(e)) = (old.find(BEGIN), old.find(END)) else {
        bail!(
            "{}: the markers {BEGIN:?} and {END:?} are missing",
            page.display()
        );
    };
    let new = format!("{}{BEGIN}\n{body}\n{}", &old[..b], &old[e..]);
    if check {
        // Wall times differ from run to run; compare the rest.
        let strip = |s: &str| {
            s.lines()
                .filter(|l| !l.starts_with("(wall time"))
                .collect::<Vec<_>>()
                .join("\n")
        };
        if strip(&new) != strip(&old) {
            bail!("docs/sizing.md is stale: run `cargo xtask sizing`");
        }
        println!("docs/sizing.md is up to date");
    } else {
        std::fs::write(&page, new).with_context(|| format!("cannot write {}", page.display()))?;
        println!(
            "wrote {} ({} scenarios and maps)",
            page.display(),
            cases.len()
        );
    }
    Ok(())
}
