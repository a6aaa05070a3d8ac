//! `omaco view` in a real browser: the page is opened in headless Chromium at given steps
//! (`#step=K`), and what it renders into the DOM (`#status`, `#info`, the drawn nodes) is
//! compared with the plan file; a screenshot is taken as people would see it.
//!
//! Chromium is required: without it these tests FAIL (CI installs Debian's `chromium`, see
//! `.ci/run`). `OMACO_CHROMIUM` may name the binary.

use std::fs;
use std::path::{Path, PathBuf};
use std::process::Command as Process;

use assert_cmd::Command;
use omaco_model::PlanFile;
use serde_json::Value;
use tempfile::TempDir;

const COMPLETE: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../configs/scenarios/paper-complete-10.toml"
);

fn chromium() -> PathBuf {
    if let Some(p) = std::env::var_os("OMACO_CHROMIUM") {
        return PathBuf::from(p);
    }
    let path = std::env::var_os("PATH").unwrap_or_default();
    for dir in std::env::split_paths(&path) {
        for name in ["chromium", "chromium-browser", "google-chrome", "chrome"] {
            let p = dir.join(name);
            if p.is_file() {
                return p;
            }
        }
    }
    panic!(
        "Chromium is not installed, and the viewer's browser test needs it: install Debian's \
         `chromium` package (apt-get install -y chromium; .ci/run does), or set OMACO_CHROMIUM"
    );
}

/// Headless Chromium on `page` with `fragment`, its own profile in `dir`; returns stdout.
fn chromium_run(dir: &Path, page: &Path, fragment: &str, extra: &[&str]) -> String {
    let profile = TempDir::new_in(dir).unwrap();
    let url = format!(
        "file://{}{fragment}",
        page.canonicalize().unwrap().display()
    );
    let out = Process::new(chromium())
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--disable-dev-shm-usage",
            "--no-first-run",
            "--hide-scrollbars",
            "--virtual-time-budget=5000",
        ])
        .arg(format!("--user-data-dir={}", profile.path().display()))
        .args(extra)
        .arg(&url)
        .output()
        .expect("chromium runs");
    assert!(out.status.success(), "chromium failed on {url}: {out:?}");
    String::from_utf8(out.stdout).unwrap()
}

/// The text of the element `<tag id="id">` in a dumped DOM, entities undone.
fn element_text(dom: &str, tag: &str, id: &str) -> String {
    let open = format!("<{tag} id=\"{id}\">");
    let start = dom
        .find(&open)
        .unwrap_or_else(|| panic!("no {open} in the page"))
        + open.len();
    let end = start + dom[start..].find(&format!("</{tag}>")).unwrap();
    dom[start..end]
        .replace("&lt;", "<")
        .replace("&gt;", ">")
        .replace("&quot;", "\"")
        .replace("&amp;", "&")
}

fn omaco(dir: &Path, args: &[&str]) -> String {
    let out = Command::cargo_bin("omaco")
        .unwrap()
        .current_dir(dir)
        .args(args)
        .output()
        .unwrap();
    assert!(out.status.success(), "omaco {args:?}: {out:?}");
    String::from_utf8(out.stdout).unwrap()
}

/// A 15 x 14 grid: 210 task nodes 80 m apart.
fn grid_210(dir: &Path) -> PathBuf {
    use std::fmt::Write;
    let mut t = String::from(
        "name = \"grid-210\"\n[world]\nsegment_length = 40.0\nspeed = 8.0\n\
         [fleet]\nuavs = 4\nstarts = [\"n0_0\", \"n14_13\", \"n7_7\", \"n0_13\"]\n\
         [horizon]\nsteps = 400\n[cost]\nweight = 0.6\nreading = \"paper\"\n",
    );
    for i in 0..15 {
        for j in 0..14 {
            let _ = write!(
                t,
                "[[nodes]]\nid = \"n{i}_{j}\"\nx = {}\ny = {}\nperiod = 1800.0\n",
                i * 80,
                j * 80
            );
        }
    }
    for i in 0..15 {
        for j in 0..14 {
            if i + 1 < 15 {
                let _ = write!(
                    t,
                    "[[graph.edges]]\na = \"n{i}_{j}\"\nb = \"n{}_{j}\"\n",
                    i + 1
                );
            }
            if j + 1 < 14 {
                let _ = write!(
                    t,
                    "[[graph.edges]]\na = \"n{i}_{j}\"\nb = \"n{i}_{}\"\n",
                    j + 1
                );
            }
        }
    }
    let p = dir.join("grid-210.toml");
    fs::write(&p, t).unwrap();
    p
}

/// Solves `scenario`, writes the page and returns (page, plan file).
fn page_of(dir: &Path, scenario: &Path) -> (PathBuf, PlanFile) {
    let plan = dir.join("plan.json");
    let (sc, pl) = (scenario.to_str().unwrap(), plan.to_str().unwrap());
    omaco(
        dir,
        &[
            "solve",
            sc,
            "--seed",
            "4",
            "--ants",
            "3",
            "--iterations",
            "4",
            "--quiet",
            "--out",
            pl,
        ],
    );
    let page = dir.join("plan.html");
    let out = omaco(dir, &["view", pl, "--out", page.to_str().unwrap()]);
    assert!(out.contains("plan.html"), "{out}");
    (page, PlanFile::read(&plan).unwrap())
}

/// The waiting time of every task node at step k, computed here from the paths: seconds
/// since the last step <= k at which a UAV is on it (step 1 when none).
fn waiting(file: &PlanFile, k: usize) -> Vec<f64> {
    let tasks = file.metrics.per_node.len();
    (0..tasks)
        .map(|i| {
            let last = file
                .uavs
                .iter()
                .filter_map(|u| (1..=k).rev().find(|&j| u.path[j - 1] as usize == i))
                .max()
                .unwrap_or(1);
            (k - last) as f64 * file.step_seconds
        })
        .collect()
}

/// Opens the page at step k and checks every UAV's node and position and every waiting
/// time that it shows against the plan file.
fn check_step(dir: &Path, page: &Path, file: &PlanFile, k: usize) -> String {
    let dom = chromium_run(dir, page, &format!("#step={k}"), &["--dump-dom"]);
    let status: Value = serde_json::from_str(&element_text(&dom, "pre", "status"))
        .unwrap_or_else(|e| panic!("#status is not JSON ({e})"));
    assert_eq!(status["step"], k, "{status}");
    check_status(&status, &dom, file, k);
    dom
}

/// The state a page shows at step k against the plan file.
fn check_status(status: &Value, dom: &str, file: &PlanFile, k: usize) {
    assert_eq!(
        status["time_s"].as_f64().unwrap(),
        (k - 1) as f64 * file.step_seconds
    );
    let uavs = status["uavs"].as_array().unwrap();
    assert_eq!(uavs.len(), file.uavs.len());
    for (u, shown) in file.uavs.iter().zip(uavs) {
        let v = u.path[k - 1] as usize;
        let n = &file.nodes[v];
        assert_eq!(shown["id"], u.id);
        assert_eq!(shown["node"], v, "UAV {} at step {k}", u.id);
        assert_eq!(shown["label"], n.label.as_str());
        assert_eq!(shown["x"].as_f64().unwrap(), n.x);
        assert_eq!(shown["y"].as_f64().unwrap(), n.y);
    }
    let shown: Vec<f64> = status["waiting_s"]
        .as_array()
        .unwrap()
        .iter()
        .map(|w| w.as_f64().unwrap())
        .collect();
    assert_eq!(shown, waiting(file, k), "waiting times at step {k}");
    let over = shown
        .iter()
        .zip(file.nodes.iter().filter_map(|n| n.period))
        .filter(|(w, t)| *w > t)
        .count();
    assert_eq!(status["over_period"], over);
    // Every task node is drawn, filled by its waiting time.
    // (The script's own text holds the same markup, followed by a quote, not a digit.)
    let drawn = dom
        .match_indices("<circle class=\"task\" id=\"task")
        .filter(|(i, m)| dom[i + m.len()..].starts_with(|c: char| c.is_ascii_digit()))
        .count();
    assert_eq!(drawn, file.metrics.per_node.len());
    assert_eq!(
        dom.matches("fill=\"hsl(").count(),
        file.metrics.per_node.len()
    );
}

#[test]
fn the_viewer_plays_a_paper_plan_in_chromium() {
    let dir = TempDir::new().unwrap();
    let d = dir.path();
    let scenario = d.join("complete.toml");
    fs::copy(COMPLETE, &scenario).unwrap();
    let (page, file) = page_of(d, &scenario);
    let html = fs::read_to_string(&page).unwrap();
    // Self-contained: nothing to fetch.
    for needle in ["src=", "href=", "http:", "https:", "<link", "@import"] {
        assert!(!html.contains(needle), "the page refers to {needle}");
    }
    for k in [1, 120, file.horizon] {
        check_step(d, &page, &file, k);
    }
    // A fragment past the end shows the last step.
    let dom = chromium_run(
        d,
        &page,
        &format!("#step={}", file.horizon + 50),
        &["--dump-dom"],
    );
    let status: Value = serde_json::from_str(&element_text(&dom, "pre", "status")).unwrap();
    assert_eq!(status["step"], file.horizon);
    // Playing: the page's own timer moves the step on (Chromium runs 5 s of virtual
    // time, 10 steps a second), and what it shows is still the plan at that step.
    let dom = chromium_run(d, &page, "#step=100&play", &["--dump-dom"]);
    let status: Value = serde_json::from_str(&element_text(&dom, "pre", "status")).unwrap();
    let shown = status["step"].as_u64().unwrap() as usize;
    assert!(
        shown > 100 + 10 && shown <= file.horizon,
        "played to step {shown}"
    );
    check_status(&status, &dom, &file, shown);
    assert!(
        dom.contains(">Pause</button>"),
        "the button offers to pause while playing"
    );
    // A pinned node shows its visits, periods and entropy, as hovering does.
    let dom = chromium_run(d, &page, "#step=200&node=2", &["--dump-dom"]);
    let info = element_text(&dom, "div", "info");
    let stats = &file.metrics.per_node[2];
    assert!(
        info.contains(&format!("node {}", file.nodes[2].label)),
        "{info}"
    );
    assert!(info.contains(&format!("visits {}", stats.visits)), "{info}");
    assert!(
        info.contains(&format!("entropy {:.3}", stats.entropy)),
        "{info}"
    );
    if let Some(p) = stats.periods.first() {
        assert!(info.contains(&format!("periods (s) {p:.0}")), "{info}");
    }
}

#[test]
fn the_viewer_draws_a_210_node_plan_and_a_screenshot() {
    let dir = TempDir::new().unwrap();
    let d = dir.path();
    let (page, file) = page_of(d, &grid_210(d));
    assert_eq!(file.metrics.per_node.len(), 210);
    let dom = check_step(d, &page, &file, 250);
    // Labels of a big site are hidden until asked for.
    assert!(
        dom.contains("id=\"tlabels\" style=\"display: none;\""),
        "labels shown on a 210-node map"
    );
    let shot = d.join("viewer.png");
    chromium_run(
        d,
        &page,
        "#step=250",
        &[
            "--window-size=1400,900",
            &format!("--screenshot={}", shot.display()),
        ],
    );
    let png = fs::read(&shot).expect("a screenshot");
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
    assert!(
        png.len() > 20_000,
        "a near-empty screenshot: {} bytes",
        png.len()
    );
}

#[test]
fn view_refuses_bad_input_with_exit_2() {
    let dir = TempDir::new().unwrap();
    let d = dir.path();
    let run = |args: &[&str]| {
        let out = Command::cargo_bin("omaco")
            .unwrap()
            .current_dir(d)
            .args(args)
            .output()
            .unwrap();
        (
            out.status.code(),
            String::from_utf8(out.stderr)
                .unwrap()
                .trim_end()
                .to_string(),
        )
    };
    let (code, err) = run(&["view", "missing.json", "--out", "p.html"]);
    assert_eq!(code, Some(2));
    assert!(
        err.starts_with("omaco: error: ") && err.contains("missing.json"),
        "{err}"
    );
    fs::create_dir(d.join("adir")).unwrap();
    fs::write(d.join("plan.json"), "{}").unwrap();
    let (code, err) = run(&["view", "plan.json", "--out", "adir"]);
    assert_eq!(code, Some(2));
    assert!(err.contains("is a directory"), "{err}");
    let (code, err) = run(&["view", "plan.json", "--out", "p.html"]);
    assert_eq!(code, Some(2));
    assert!(err.contains("plan.json"), "{err}");
    assert!(!d.join("p.html").exists());
}
