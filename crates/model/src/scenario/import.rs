//! A scenario from a patrolling_sim `.graph` map (`configs/maps/patrolling_sim/SOURCE.md`),
//! with defaults chosen for UAVs; used by `omaco import-graph`, which writes the result with
//! [`Scenario::to_toml_string`].
//!
//! Defaults: δ = [`DEFAULT_SEGMENT_LENGTH`], v = [`DEFAULT_SPEED`], the paper's cost
//! (w = 0.6, reading "paper"), no `[solver]` table. All UAVs start at node "0" when its
//! degree lets them leave on distinct edges (constraint (5)); otherwise they start on
//! distinct nodes of highest degree (ties: lowest index).
//!
//! [`PeriodRule::Auto`] gives every node the same period, tight but feasible for the fleet:
//! a closed walk through every node is estimated (nearest neighbour over shortest paths in
//! steps, then 2-opt), of L steps; M UAVs spread evenly along it would revisit each node
//! every L / M steps, and the period is [`AUTO_PERIOD_FACTOR`] × L / M rounded up to whole
//! steps, in seconds.

use std::path::Path;

use omaco_graph::Topology;

use super::Scenario;
use super::file::{Location, ScenarioError, Spots, check_fineness, check_whole, step_distances};
use crate::CostSettings;

/// δ of an imported scenario, metres (the paper's).
pub const DEFAULT_SEGMENT_LENGTH: f64 = 40.0;
/// v of an imported scenario, m/s (the paper's).
pub const DEFAULT_SPEED: f64 = 8.0;
/// Slack of [`PeriodRule::Auto`] over an even spread of the fleet on one closed walk.
pub const AUTO_PERIOD_FACTOR: f64 = 1.5;

/// How an import sets the expected periods T_i.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PeriodRule {
    /// The same period for every node, from a closed-walk estimate (see the module docs).
    Auto,
    /// The same given period for every node, seconds.
    Fixed(f64),
}

/// Reads a patrolling_sim map and makes a validated scenario of it. `scale` multiplies
/// every length (indoor maps are small for UAVs); `uavs` and `steps` are M and K.
pub fn from_patrolling_sim(
    path: &Path,
    scale: f64,
    periods: PeriodRule,
    uavs: usize,
    steps: usize,
) -> Result<Scenario, ScenarioError> {
    let file = path.display().to_string();
    let text = omaco_graph::input::read_text(path, omaco_graph::input::MAX_TEXT_BYTES).map_err(
        |source| ScenarioError::Io {
            path: file.clone(),
            source,
        },
    )?;
    from_patrolling_sim_str(&text, &file, scale, periods, uavs, steps)
}

/// [`from_patrolling_sim`] on the text of a map; `name` (a path or a bare name) is used in
/// error messages, and its file stem names the scenario.
pub fn from_patrolling_sim_str(
    text: &str,
    name: &str,
    scale: f64,
    periods: PeriodRule,
    uavs: usize,
    steps: usize,
) -> Result<Scenario, ScenarioError> {
    let topology = omaco_graph::patrolling_sim::parse(text, name, scale).map_err(|e| match e {
        omaco_graph::Error::MapFile { path, message } => ScenarioError::Map { path, message },
        other => ScenarioError::Map {
            path: name.to_string(),
            message: other.to_string(),
        },
    })?;
    let at = |key: &str| Location {
        file: name.to_string(),
        line: None,
        key: key.to_string(),
    };
    let n = topology.node_count();
    if uavs == 0 {
        return Err(ScenarioError::NoUavs {
            at: at("fleet.uavs"),
            value: 0,
        });
    }
    if uavs > n {
        return Err(ScenarioError::TooManyUavs {
            at: at("fleet.uavs"),
            uavs,
            nodes: n,
        });
    }
    if !(1..=super::file::MAX_STEPS).contains(&steps) {
        return Err(ScenarioError::BadSteps {
            at: at("horizon.steps"),
            value: i64::try_from(steps).unwrap_or(i64::MAX),
        });
    }
    let (starts, shared_start) = default_starts(&topology, uavs);
    let spots = Spots::unlocated(name, uavs, shared_start);
    check_fineness(&topology, DEFAULT_SEGMENT_LENGTH, &spots)?;
    let period = match periods {
        PeriodRule::Fixed(p) => {
            if !(p.is_finite() && p > 0.0) {
                return Err(ScenarioError::BadPeriod {
                    at: at("periods"),
                    value: p,
                });
            }
            // The same bounds as a scenario file's periods (costs stay representable).
            if !(super::file::MIN_SECONDS..=super::file::MAX_SECONDS).contains(&p) {
                return Err(ScenarioError::BadValue {
                    at: at("periods"),
                    message: format!(
                        "period {} s is out of the range the costs can be computed in, \
                         [{}, {}] s",
                        omaco_graph::number(p),
                        omaco_graph::number(super::file::MIN_SECONDS),
                        omaco_graph::number(super::file::MAX_SECONDS)
                    ),
                });
            }
            p
        }
        PeriodRule::Auto => auto_period(&topology, DEFAULT_SEGMENT_LENGTH, DEFAULT_SPEED, uavs),
    };
    check_whole(&topology, DEFAULT_SEGMENT_LENGTH, &starts, steps, &spots)?;
    let stem = Path::new(name)
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .filter(|s| !s.is_empty())
        .unwrap_or_else(|| "imported".to_string());
    Ok(Scenario {
        name: stem,
        periods: vec![period; n],
        topology,
        complete: false,
        segment_length: DEFAULT_SEGMENT_LENGTH,
        speed: DEFAULT_SPEED,
        starts,
        shared_start,
        steps,
        cost: CostSettings::default(),
        solver: Default::default(),
    })
}

/// Node "0" for all UAVs if its degree allows, else distinct nodes of highest degree.
fn default_starts(topology: &Topology, uavs: usize) -> (Vec<usize>, bool) {
    if let Some(base) = topology.index_of("0")
        && topology.degree(base) >= uavs
    {
        return (vec![base; uavs], true);
    }
    let mut order: Vec<usize> = (0..topology.node_count()).collect();
    order.sort_by_key(|&i| (std::cmp::Reverse(topology.degree(i)), i));
    order.truncate(uavs);
    (order, false)
}

/// Shortest distances in steps between all task nodes, row-major n × n.
fn step_matrix(topology: &Topology, segment_length: f64) -> Vec<u64> {
    let segments = super::file::edge_segments(topology, segment_length);
    let n = topology.node_count();
    let mut out = Vec::with_capacity(n * n);
    for s in 0..n {
        out.extend(step_distances(topology, &segments, &[s]));
    }
    out
}

/// Length in steps of a closed walk through every task node: a nearest-neighbour tour over
/// the shortest paths (from node 0), improved by 2-opt until no move shortens it.
pub fn closed_walk_steps(topology: &Topology, segment_length: f64) -> u64 {
    let n = topology.node_count();
    if n < 2 {
        return 0;
    }
    let d = step_matrix(topology, segment_length);
    let at = |a: usize, b: usize| d[a * n + b];
    // Nearest neighbour.
    let mut tour = Vec::with_capacity(n);
    let mut used = vec![false; n];
    let mut cur = 0;
    used[0] = true;
    tour.push(0);
    for _ in 1..n {
        let next = (0..n)
            .filter(|&j| !used[j])
            .min_by_key(|&j| (at(cur, j), j))
            .unwrap_or(0);
        used[next] = true;
        tour.push(next);
        cur = next;
    }
    // 2-opt on the closed tour: reverse tour[i+1..=j] when it shortens the walk.
    let mut improved = true;
    let mut passes = 0;
    while improved && passes < 100 {
        improved = false;
        passes += 1;
        for i in 0..n - 1 {
            for j in i + 2..n {
                let (a, b) = (tour[i], tour[i + 1]);
                let (c, e) = (tour[j], tour[(j + 1) % n]);
                if a == e {
                    continue;
                }
                let before = at(a, b).saturating_add(at(c, e));
                let after = at(a, c).saturating_add(at(b, e));
                if after < before {
                    tour[i + 1..=j].reverse();
                    improved = true;
                }
            }
        }
    }
    (0..n).fold(0u64, |acc, i| {
        acc.saturating_add(at(tour[i], tour[(i + 1) % n]))
    })
}

/// The period of [`PeriodRule::Auto`], seconds: [`AUTO_PERIOD_FACTOR`] × L / M with L the
/// [`closed_walk_steps`], rounded up to whole steps (at least one).
pub fn auto_period(topology: &Topology, segment_length: f64, speed: f64, uavs: usize) -> f64 {
    let walk = closed_walk_steps(topology, segment_length) as f64;
    let steps = (AUTO_PERIOD_FACTOR * walk / uavs.max(1) as f64)
        .ceil()
        .max(1.0);
    steps * (segment_length / speed)
}

#[cfg(test)]
mod tests {
    use super::*;

    macro_rules! map {
        ($name:literal) => {
            concat!(
                env!("CARGO_MANIFEST_DIR"),
                "/../../configs/maps/patrolling_sim/",
                $name
            )
        };
    }

    /// Imports `file` and checks that the scenario validates, round-trips through TOML and
    /// discretises.
    #[track_caller]
    fn check(file: &str, scale: f64, uavs: usize) -> Scenario {
        let s = from_patrolling_sim(Path::new(file), scale, PeriodRule::Auto, uavs, 500)
            .unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(s.uav_count(), uavs);
        let c = s.step_seconds();
        for &p in &s.periods {
            assert!(p > 0.0 && (p / c).fract() == 0.0, "period {p}");
        }
        let text = s.to_toml_string();
        let back = Scenario::from_toml_str(&text, "import.toml").unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(back.to_toml_string(), text);
        assert_eq!(back.topology.edges(), s.topology.edges());
        let problem = s.problem().unwrap();
        assert_eq!(problem.instance.task_count, s.topology.node_count());
        s
    }

    #[test]
    fn all_four_maps_import() {
        let grid = check(map!("grid.graph"), 100.0, 3);
        assert_eq!(grid.name, "grid");
        assert_eq!(grid.topology.node_count(), 25);
        let example = check(map!("example.graph"), 30.0, 3);
        assert_eq!(example.topology.node_count(), 29);
        let cumberland = check(map!("cumberland.graph"), 50.0, 4);
        assert_eq!(cumberland.topology.node_count(), 40);
        let tree = check(map!("1r5.graph"), 80.0, 2);
        assert_eq!(tree.topology.node_count(), 12);
    }

    #[test]
    fn starts_shared_at_zero_or_spread() {
        // grid node 0 is a corner of the 5x5 lattice: degree 2.
        let two = check(map!("grid.graph"), 100.0, 2);
        assert!(two.shared_start);
        assert_eq!(two.starts, vec![0, 0]);
        let three = check(map!("grid.graph"), 100.0, 3);
        assert!(!three.shared_start);
        let mut distinct = three.starts.clone();
        distinct.dedup();
        assert_eq!(distinct.len(), 3);
        for &s in &three.starts {
            assert_eq!(three.topology.degree(s), 4);
        }
    }

    #[test]
    fn auto_period_on_the_grid() {
        // 25 nodes 570 m apart (76 px * 0.075 m/px * 100): 14 segments an edge, and a
        // closed walk of the 5x5 lattice needs at least 26 edges.
        let s = check(map!("grid.graph"), 100.0, 3);
        let walk = closed_walk_steps(&s.topology, 40.0);
        assert!(walk >= 26 * 14, "{walk}");
        assert!(walk <= 30 * 14, "{walk}");
        let expect = (1.5 * walk as f64 / 3.0).ceil() * 5.0;
        assert_eq!(s.periods[0], expect);
        assert!(s.periods.iter().all(|&p| p == expect));
    }

    #[test]
    fn fixed_periods_and_errors() {
        let text = std::fs::read_to_string(map!("grid.graph")).unwrap();
        let s = from_patrolling_sim_str(&text, "grid", 100.0, PeriodRule::Fixed(600.0), 3, 500)
            .unwrap();
        assert!(s.periods.iter().all(|&p| p == 600.0));
        let tiny = from_patrolling_sim_str(&text, "grid", 100.0, PeriodRule::Fixed(5e-324), 3, 500)
            .unwrap_err()
            .to_string();
        assert!(
            tiny.contains("period 5e-324 s is out of the range"),
            "{tiny}"
        );
        let err = from_patrolling_sim_str(&text, "grid", 100.0, PeriodRule::Fixed(-1.0), 3, 500)
            .unwrap_err();
        assert!(matches!(err, ScenarioError::BadPeriod { .. }), "{err}");
        assert!(err.to_string().contains("periods"), "{err}");
        let err =
            from_patrolling_sim_str(&text, "grid", 100.0, PeriodRule::Auto, 0, 500).unwrap_err();
        assert!(matches!(err, ScenarioError::NoUavs { .. }), "{err}");
        let err =
            from_patrolling_sim_str(&text, "grid", 100.0, PeriodRule::Auto, 26, 500).unwrap_err();
        assert!(matches!(err, ScenarioError::TooManyUavs { .. }), "{err}");
        let err =
            from_patrolling_sim_str(&text, "grid", 100.0, PeriodRule::Auto, 3, 5).unwrap_err();
        assert!(
            matches!(err, ScenarioError::HorizonTooShort { .. }),
            "{err}"
        );
        assert!(
            err.to_string().starts_with("grid: horizon.steps: "),
            "{err}"
        );
        let err =
            from_patrolling_sim_str(&text, "grid", 100.0, PeriodRule::Auto, 3, 0).unwrap_err();
        assert!(matches!(err, ScenarioError::BadSteps { .. }), "{err}");
        let err = from_patrolling_sim_str(&text[..30], "grid", 1.0, PeriodRule::Auto, 3, 500)
            .unwrap_err();
        assert!(matches!(err, ScenarioError::Map { .. }), "{err}");
        let err = from_patrolling_sim(Path::new("/nonexistent.graph"), 1.0, PeriodRule::Auto, 1, 9)
            .unwrap_err();
        assert!(matches!(err, ScenarioError::Io { .. }), "{err}");
        let err =
            from_patrolling_sim_str(&text, "grid", 1e7, PeriodRule::Auto, 3, 500).unwrap_err();
        assert!(matches!(err, ScenarioError::TooFine { .. }), "{err}");
    }
}
