//! `omaco import-graph` with its derived defaults: scale, periods and horizon from the
//! graph, the header that says how, and the warnings and errors for values that cannot work.

use std::fs;

use omaco_model::{PlanFile, Scenario};
use tempfile::TempDir;

mod common;
use common::{ok, run};

const MAPS: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../configs/maps/patrolling_sim/"
);

fn map(name: &str) -> String {
    format!("{MAPS}{name}.graph")
}

/// The number after `key` in a header line such as "# L = 147 steps".
fn after(text: &str, key: &str) -> u64 {
    let i = text
        .find(key)
        .unwrap_or_else(|| panic!("{key:?} in {text}"))
        + key.len();
    text[i..]
        .chars()
        .take_while(char::is_ascii_digit)
        .collect::<String>()
        .parse()
        .unwrap_or_else(|_| panic!("{key:?} in {text}"))
}

#[test]
fn defaults_come_from_the_graph_and_the_header_says_how() {
    let dir = TempDir::new().unwrap();
    let d = dir.path();
    let out = ok(d, &["import-graph", &map("cumberland"), "--out", "c.toml"]);
    assert!(out.stderr.is_empty(), "no warning expected: {}", out.stderr);
    let text = fs::read_to_string(d.join("c.toml")).unwrap();
    let s = Scenario::from_toml_str(&text, "c.toml").unwrap();
    // Scale: the mean edge is at least two segments of 40 m.
    let mean =
        s.topology.edges().iter().map(|e| e.length).sum::<f64>() / s.topology.edges().len() as f64;
    assert!(mean >= 80.0, "{mean}");
    assert!(text.contains("(auto: the smallest whole factor"), "{text}");
    // Periods: the header gives L, C and R, and T follows from them.
    let (l, c, r) = (
        after(&text, "# L = "),
        after(&text, "# C = "),
        after(&text, "= ⌈Σ m_i / M⌉ = "),
    );
    let periods = text
        .lines()
        .find(|l| l.starts_with("# periods: auto"))
        .unwrap();
    let t = after(periods, ") = ");
    // cumberland has dead ends: each UAV may shuttle its own piece of the cut, 2 P.
    let shuttle = after(&text, "at least 2 P = ");
    assert_eq!(
        t,
        ((1.5 * l as f64 / 3.0).ceil() as u64)
            .max(c - 1)
            .max(shuttle),
        "{text}"
    );
    assert!(r <= t && r > 0, "{text}");
    assert_eq!(s.periods[0], t as f64 * 5.0);
    // Horizon: at least four periods, and the paper's 500.
    assert!(
        text.contains("horizon: auto, K = max(500, 4 T + 1, C)"),
        "{text}"
    );
    assert!(s.steps as u64 > 4 * t && s.steps >= 500, "K {}", s.steps);
    // The first line repeats the import with every value fixed: rerun, same file.
    let first = text.lines().next().unwrap();
    assert!(
        first.contains(&format!("--period auto --uavs 3 --steps {}", s.steps)),
        "{first}"
    );
    let m = map("cumberland");
    let mut again = vec!["import-graph", m.as_str()];
    again.extend(
        first
            .split(" by omaco import-graph ")
            .nth(1)
            .unwrap()
            .split_whitespace(),
    );
    assert_eq!(again[2], "--scale");
    assert_ne!(again[3], "1");
    again.extend(["--out", "again.toml"]);
    ok(d, &again);
    let back = fs::read_to_string(d.join("again.toml")).unwrap();
    let body = |t: &str| {
        t.lines()
            .filter(|l| !l.starts_with('#'))
            .collect::<Vec<_>>()
            .join("\n")
    };
    assert_eq!(body(&back), body(&text));
}

#[test]
fn the_automatic_periods_are_met_by_a_simple_planner() {
    // A closed walk flown by the fleet (cyclic), or the reactive rule of the patrolling
    // literature (markov-rate, a rate-matched random walk) on the tree, keeps every period: the periods are not a
    // target no plan can reach.
    let dir = TempDir::new().unwrap();
    let d = dir.path();
    for (name, planner) in [
        ("grid", "cyclic"),
        ("cumberland", "cyclic"),
        ("1r5", "markov-rate"),
    ] {
        let toml = format!("{name}.toml");
        let plan = format!("{name}.plan.json");
        ok(d, &["import-graph", &map(name), "--out", &toml]);
        ok(
            d,
            &[
                "solve",
                &toml,
                "--planner",
                planner,
                "--quiet",
                "--out",
                &plan,
            ],
        );
        ok(d, &["verify", &plan]);
        let file = PlanFile::read(&d.join(&plan)).unwrap();
        assert_eq!(file.metrics.j1, 0.0, "{name} with {planner}");
    }
}

#[test]
fn given_flags_are_kept() {
    let dir = TempDir::new().unwrap();
    let d = dir.path();
    let out = ok(
        d,
        &[
            "import-graph",
            &map("grid"),
            "--scale",
            "100",
            "--period",
            "900",
            "--uavs",
            "2",
            "--steps",
            "800",
            "--out",
            "g.toml",
        ],
    );
    assert!(
        out.stdout.contains("K = 800") && out.stdout.contains("scale 100"),
        "{}",
        out.stdout
    );
    let text = fs::read_to_string(d.join("g.toml")).unwrap();
    assert!(
        text.contains("--scale 100 --period 900 --uavs 2 --steps 800"),
        "{text}"
    );
    assert!(text.contains("# horizon: as given"), "{text}");
    assert!(text.contains("as given (auto would be"), "{text}");
    let s = Scenario::from_toml_str(&text, "g.toml").unwrap();
    assert_eq!((s.steps, s.uav_count()), (800, 2));
    assert!(s.periods.iter().all(|&p| p == 900.0));
    assert!(!text.contains("(auto: the smallest"), "{text}");
}

#[test]
fn values_that_hurt_are_warned_about_in_the_file_and_on_stderr() {
    let dir = TempDir::new().unwrap();
    let d = dir.path();
    let out = ok(
        d,
        &[
            "import-graph",
            &map("grid"),
            "--scale",
            "1",
            "--steps",
            "30",
            "--out",
            "g.toml",
        ],
    );
    assert!(
        out.stderr
            .contains("omaco: warning: the mean edge is 5.7 m"),
        "{}",
        out.stderr
    );
    assert!(out.stderr.contains("--scale 15"), "{}", out.stderr);
    assert!(out.stderr.contains("30 steps cover only"), "{}", out.stderr);
    let text = fs::read_to_string(d.join("g.toml")).unwrap();
    assert!(text.contains("# warning: the mean edge"), "{text}");
    // A period no fleet of three can keep (R for this grid is 117 steps = 585 s).
    let out = ok(
        d,
        &[
            "import-graph",
            &map("grid"),
            "--scale",
            "100",
            "--period",
            "100",
            "--out",
            "p.toml",
        ],
    );
    assert!(
        out.stderr.contains("under 117, the least that 3 UAVs"),
        "{}",
        out.stderr
    );
    // A horizon that passes the count of arrivals but not the constructed plan.
    let out = ok(
        d,
        &[
            "import-graph",
            &map("grid"),
            "--scale",
            "100",
            "--uavs",
            "1",
            "--steps",
            "340",
            "--out",
            "k.toml",
        ],
    );
    assert!(
        out.stderr
            .contains("may be too few to visit every task node"),
        "{}",
        out.stderr
    );
}

#[test]
fn a_horizon_no_plan_can_cover_is_refused_with_the_fix() {
    let dir = TempDir::new().unwrap();
    let d = dir.path();
    // One UAV, 24 arrivals over edges of 14 segments: 337 steps at least.
    let out = run(
        d,
        &[
            "import-graph",
            &map("grid"),
            "--scale",
            "100",
            "--uavs",
            "1",
            "--steps",
            "200",
            "--out",
            "x.toml",
        ],
    );
    assert_eq!(out.code, 2, "{out:?}");
    assert!(out.stderr.starts_with("omaco: error: "), "{}", out.stderr);
    for needle in [
        "--steps",
        "1 UAVs to visit all 25 task nodes",
        "at least 337 steps",
        "number of UAVs",
    ] {
        assert!(out.stderr.contains(needle), "{needle}: {}", out.stderr);
    }
    // A node out of reach: named, with the steps it needs.
    let out = run(
        d,
        &[
            "import-graph",
            &map("grid"),
            "--scale",
            "100",
            "--steps",
            "5",
            "--out",
            "x.toml",
        ],
    );
    assert_eq!(out.code, 2, "{out:?}");
    assert!(
        out.stderr.contains("--steps") && out.stderr.contains("needs at least"),
        "{}",
        out.stderr
    );
    assert!(!d.join("x.toml").exists());
}
