//! The summary table of `omaco compare`: one row per planner over its runs.
//!
//! Means and sample standard deviations (n - 1; 0 for one run) are taken over the finite
//! values; an infinite J2 or J (a node with zero entropy) is counted apart, never averaged.

use std::fmt::Write;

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
    pub millis: f64,
}

/// Mean, sample standard deviation and count of the finite values, and the count of the
/// infinite ones.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Moments {
    pub mean: f64,
    pub sd: f64,
    pub finite: usize,
    pub infinite: usize,
}

impl Moments {
    pub fn of(values: impl IntoIterator<Item = f64>) -> Self {
        let mut finite = Vec::new();
        let mut infinite = 0;
        for v in values {
            if v.is_finite() {
                finite.push(v);
            } else {
                infinite += 1;
            }
        }
        let n = finite.len();
        if n == 0 {
            return Moments {
                mean: f64::NAN,
                sd: f64::NAN,
                finite: 0,
                infinite,
            };
        }
        let mean = finite.iter().sum::<f64>() / n as f64;
        let sd = if n > 1 {
            (finite.iter().map(|x| (x - mean) * (x - mean)).sum::<f64>() / (n - 1) as f64).sqrt()
        } else {
            0.0
        };
        Moments {
            mean,
            sd,
            finite: n,
            infinite,
        }
    }
}

/// One planner's row.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    pub planner: String,
    pub runs: usize,
    pub j1: Moments,
    pub j2: Moments,
    pub j: Moments,
    pub worst_mean: f64,
    pub worst_max: f64,
    /// Share of runs with J1 = 0, in [0, 1].
    pub j1_zero: f64,
    /// Runs whose plan breaks a constraint.
    pub infeasible: usize,
    pub millis: f64,
}

impl Row {
    pub fn new(planner: &str, runs: &[Run]) -> Row {
        let n = runs.len();
        let share = |c: usize| if n == 0 { 0.0 } else { c as f64 / n as f64 };
        Row {
            planner: planner.to_string(),
            runs: n,
            j1: Moments::of(runs.iter().map(|r| r.j1)),
            j2: Moments::of(runs.iter().map(|r| r.j2)),
            j: Moments::of(runs.iter().map(|r| r.j)),
            worst_mean: Moments::of(runs.iter().map(|r| r.worst_normalised)).mean,
            worst_max: runs
                .iter()
                .map(|r| r.worst_normalised)
                .fold(f64::NAN, f64::max),
            j1_zero: share(runs.iter().filter(|r| r.j1 == 0.0).count()),
            infeasible: runs.iter().filter(|r| r.violations > 0).count(),
            millis: Moments::of(runs.iter().map(|r| r.millis)).mean,
        }
    }
}

fn num(x: f64) -> String {
    if x.is_nan() {
        "-".into()
    } else if x.is_infinite() {
        "inf".into()
    } else {
        format!("{x:.4}")
    }
}

fn pm(m: &Moments) -> String {
    let mut s = if m.finite == 0 {
        "inf".to_string()
    } else {
        format!("{} ± {}", num(m.mean), num(m.sd))
    };
    if m.infinite > 0 && m.finite > 0 {
        let _ = write!(s, " ({} inf)", m.infinite);
    }
    s
}

/// The Markdown table.
pub fn markdown(rows: &[Row]) -> String {
    let mut out = String::from(
        "| planner | runs | J1 | J2 | J | worst p/T mean | worst p/T max | J1 = 0 | infeasible | ms/run |\n\
         |---|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n",
    );
    for r in rows {
        let _ = writeln!(
            out,
            "| {} | {} | {} | {} | {} | {} | {} | {:.0} % | {} | {:.1} |",
            r.planner,
            r.runs,
            pm(&r.j1),
            pm(&r.j2),
            pm(&r.j),
            num(r.worst_mean),
            num(r.worst_max),
            100.0 * r.j1_zero,
            r.infeasible,
            r.millis
        );
    }
    out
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
pub fn csv(rows: &[Row]) -> String {
    let mut out = String::from(
        "planner,runs,j1_mean,j1_sd,j2_mean,j2_sd,j2_infinite,j_mean,j_sd,j_infinite,\
         worst_normalised_mean,worst_normalised_max,j1_zero_share,infeasible,ms_per_run\n",
    );
    for r in rows {
        let _ = writeln!(
            out,
            "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
            crate::export::csv_field(&r.planner),
            r.runs,
            csv_num(r.j1.mean),
            csv_num(r.j1.sd),
            csv_num(r.j2.mean),
            csv_num(r.j2.sd),
            r.j2.infinite,
            csv_num(r.j.mean),
            csv_num(r.j.sd),
            r.j.infinite,
            csv_num(r.worst_mean),
            csv_num(r.worst_max),
            csv_num(r.j1_zero),
            r.infeasible,
            csv_num(r.millis)
        );
    }
    out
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
            millis: 10.0,
        }
    }

    #[test]
    fn moments_count_infinities_apart() {
        let m = Moments::of([1.0, 3.0, f64::INFINITY]);
        assert_eq!(
            (m.mean, m.sd, m.finite, m.infinite),
            (2.0, 2f64.sqrt(), 2, 1)
        );
        let one = Moments::of([5.0]);
        assert_eq!((one.mean, one.sd), (5.0, 0.0));
        assert!(Moments::of([]).mean.is_nan());
    }

    #[test]
    fn rows_and_tables() {
        let r = Row::new("omaco", &[run(0.0, 0.5), run(0.2, f64::INFINITY)]);
        assert_eq!(r.j1_zero, 0.5);
        assert_eq!(r.j2.infinite, 1);
        assert!((r.worst_max - 1.2).abs() < 1e-12);
        let md = markdown(std::slice::from_ref(&r));
        assert!(
            md.contains("| omaco | 2 | 0.1000 ± 0.1414 | 0.5000 ± 0.0000 (1 inf) |"),
            "{md}"
        );
        let c = csv(&[r]);
        assert_eq!(c.lines().count(), 2);
        assert_eq!(c.lines().nth(1).unwrap().split(',').count(), 15);
    }
}
