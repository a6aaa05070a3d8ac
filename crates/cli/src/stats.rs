//! The summary table of `omaco compare`: one row per planner over its runs.
//!
//! Means and sample standard deviations (n - 1; 0 for one run) are
//! [`omaco_repro::stats::Summary`]s of the finite values; an infinite J2 or J (a node with
//! zero entropy) is counted apart, never averaged. The tables are
//! [`omaco_repro::table::Table`]s.

use omaco_repro::stats::Summary;
use omaco_repro::table::{Table, num};

/// What one run gave.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Run {
    pub seed: u64,
    pub j1: f64,
    pub j2: f64,
    pub j: f64,
    /// Max over task nodes of max_period / T_i.
    pub worst_normalised: f64,
    pub violations: usize,
    /// Task nodes the plan never visits (constraint (3)).
    pub unvisited: usize,
    /// Violations of (2).
    pub collisions: usize,
    pub millis: f64,
}

/// A cost over the runs: the [`Summary`] of its finite values and the count of the others.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cost {
    pub finite: Summary,
    pub infinite: usize,
}

impl Cost {
    pub fn of(values: &[f64]) -> Self {
        Cost {
            finite: Summary::of(values),
            infinite: non_finite(values),
        }
    }
}

/// How many of `values` are not finite, i.e. left out of [`Summary::of`].
pub fn non_finite(values: &[f64]) -> usize {
    values.iter().filter(|v| !v.is_finite()).count()
}

/// One planner's row.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    pub planner: String,
    pub runs: usize,
    pub j1: Cost,
    pub j2: Cost,
    pub j: Cost,
    pub worst_mean: f64,
    pub worst_max: f64,
    /// Share of runs with J1 = 0 and a feasible plan, in [0, 1]: J1 = 0 of a plan that
    /// leaves nodes unvisited is no success.
    pub j1_zero: f64,
    /// Runs whose plan breaks a constraint.
    pub infeasible: usize,
    /// Runs whose plan leaves a task node unvisited, and the most nodes one leaves.
    pub unvisited_runs: usize,
    pub unvisited_max: usize,
    /// Runs whose plan has a collision (2).
    pub collision_runs: usize,
    pub millis: f64,
}

impl Row {
    pub fn new(planner: &str, runs: &[Run]) -> Row {
        let n = runs.len();
        let share = |c: usize| if n == 0 { 0.0 } else { c as f64 / n as f64 };
        let values = |f: fn(&Run) -> f64| runs.iter().map(f).collect::<Vec<f64>>();
        let worst = values(|r| r.worst_normalised);
        Row {
            planner: planner.to_string(),
            runs: n,
            j1: Cost::of(&values(|r| r.j1)),
            j2: Cost::of(&values(|r| r.j2)),
            j: Cost::of(&values(|r| r.j)),
            worst_mean: Summary::of(&worst).mean,
            worst_max: worst.iter().copied().fold(f64::NAN, f64::max),
            j1_zero: share(
                runs.iter()
                    .filter(|r| r.j1 == 0.0 && r.violations == 0)
                    .count(),
            ),
            infeasible: runs.iter().filter(|r| r.violations > 0).count(),
            unvisited_runs: runs.iter().filter(|r| r.unvisited > 0).count(),
            unvisited_max: runs.iter().map(|r| r.unvisited).max().unwrap_or(0),
            collision_runs: runs.iter().filter(|r| r.collisions > 0).count(),
            millis: Summary::of(&values(|r| r.millis)).mean,
        }
    }
}

/// Decimals of the Markdown table.
const DIGITS: usize = 4;

/// "mean ± sd" of the finite values, "(k inf)" after it when some were not; "inf" when
/// none was finite.
fn pm(c: &Cost) -> String {
    if c.finite.n == 0 {
        return "inf".into();
    }
    let s = c.finite.pm(DIGITS);
    if c.infinite > 0 {
        format!("{s} ({} inf)", c.infinite)
    } else {
        s
    }
}

/// The Markdown table.
pub fn markdown(rows: &[Row]) -> Table {
    let mut t = Table::new([
        "planner",
        "runs",
        "J1",
        "J2",
        "J",
        "worst p/T mean",
        "worst p/T max",
        "J1 = 0 (feasible)",
        "infeasible",
        "unvisited",
        "collisions",
        "ms/run",
    ]);
    for r in rows {
        t.row([
            r.planner.clone(),
            r.runs.to_string(),
            pm(&r.j1),
            pm(&r.j2),
            pm(&r.j),
            num(r.worst_mean, DIGITS),
            num(r.worst_max, DIGITS),
            format!("{:.0} %", 100.0 * r.j1_zero),
            r.infeasible.to_string(),
            if r.unvisited_runs == 0 {
                "0".to_string()
            } else {
                format!("{} runs, up to {} nodes", r.unvisited_runs, r.unvisited_max)
            },
            format!("{} runs", r.collision_runs),
            format!("{:.1}", r.millis),
        ]);
    }
    t
}

fn csv_num(x: f64) -> String {
    if x.is_nan() {
        String::new()
    } else if x.is_infinite() {
        "inf".into()
    } else {
        format!("{x}")
    }
}

/// The CSV table; an empty cell where a mean has no finite value.
pub fn csv(rows: &[Row]) -> Table {
    let mut t = Table::new(
        "planner,runs,j1_mean,j1_sd,j2_mean,j2_sd,j2_infinite,j_mean,j_sd,j_infinite,\
         worst_normalised_mean,worst_normalised_max,j1_zero_share,infeasible,ms_per_run,\
         unvisited_runs,unvisited_max,collision_runs"
            .split(','),
    );
    for r in rows {
        t.row([
            r.planner.clone(),
            r.runs.to_string(),
            csv_num(r.j1.finite.mean),
            csv_num(r.j1.finite.sd),
            csv_num(r.j2.finite.mean),
            csv_num(r.j2.finite.sd),
            r.j2.infinite.to_string(),
            csv_num(r.j.finite.mean),
            csv_num(r.j.finite.sd),
            r.j.infinite.to_string(),
            csv_num(r.worst_mean),
            csv_num(r.worst_max),
            csv_num(r.j1_zero),
            r.infeasible.to_string(),
            csv_num(r.millis),
            r.unvisited_runs.to_string(),
            r.unvisited_max.to_string(),
            r.collision_runs.to_string(),
        ]);
    }
    t
}

#[cfg(test)]
mod tests {
    use super::*;

    fn run(j1: f64, j2: f64) -> Run {
        Run {
            seed: 1,
            j1,
            j2,
            j: 0.6 * j1 + 0.4 * j2,
            worst_normalised: 1.0 + j1,
            violations: 0,
            unvisited: 0,
            collisions: 0,
            millis: 10.0,
        }
    }

    #[test]
    fn costs_count_infinities_apart() {
        let c = Cost::of(&[1.0, 3.0, f64::INFINITY]);
        assert_eq!(
            (c.finite.mean, c.finite.sd, c.finite.n, c.infinite),
            (2.0, 2f64.sqrt(), 2, 1)
        );
        let one = Cost::of(&[5.0]);
        assert_eq!((one.finite.mean, one.finite.sd), (5.0, 0.0));
        assert!(Cost::of(&[]).finite.mean.is_nan());
        assert_eq!(pm(&Cost::of(&[f64::INFINITY])), "inf");
    }

    #[test]
    fn rows_and_tables() {
        let r = Row::new("omaco", &[run(0.0, 0.5), run(0.2, f64::INFINITY)]);
        assert_eq!(r.j1_zero, 0.5);
        assert_eq!(r.j2.infinite, 1);
        assert!((r.worst_max - 1.2).abs() < 1e-12);
        let md = markdown(std::slice::from_ref(&r)).to_markdown();
        assert!(
            md.contains("| omaco | 2 | 0.1000 ± 0.1414 | 0.5000 ± 0.0000 (1 inf) |"),
            "{md}"
        );
        let c = csv(&[r]).to_csv();
        assert_eq!(c.lines().count(), 2);
        assert_eq!(c.lines().nth(1).unwrap().split(',').count(), 18);
    }

    #[test]
    fn j1_zero_counts_only_feasible_plans() {
        let mut bad = run(0.0, 0.5);
        bad.violations = 92;
        bad.unvisited = 92;
        let r = Row::new("greedy", &[bad, run(0.0, 0.5), run(0.1, 0.5)]);
        assert!((r.j1_zero - 1.0 / 3.0).abs() < 1e-12);
        assert_eq!(
            (r.infeasible, r.unvisited_runs, r.unvisited_max),
            (1, 1, 92)
        );
        let md = markdown(&[r]).to_markdown();
        assert!(
            md.contains("| 33 % | 1 | 1 runs, up to 92 nodes | 0 runs |"),
            "{md}"
        );
    }
}
