//! The literal evaluator: equations (1)-(16) of the paper, term by term, on dense faer
//! matrices, as `shared/spec/model.md` reads them.
//!
//! **This is the test oracle.** It builds Y^m (K x |V'|, one per UAV), X (K x |V'|),
//! F and P (K x N over the task nodes) and, for the constraint checks, a dense |V'| x |V'|
//! adjacency matrix: O(K·|V'|·M + |V'|²) memory and O(K·|V'|²·M) time. It is never used by
//! planners; the fast [`crate::Evaluator`] and [`crate::check`] must agree with it, and the
//! property tests of `omaco-tests` hold them to that.
//!
//! Indices: row `k - 1` of every matrix is step k (k = 1..K); column `i` is generalised
//! node i (task nodes first).

use std::collections::BTreeMap;

use faer::{Col, Mat, Row};

use crate::{Constraint, Instance, Plan, Violation};

/// Everything the literal evaluation computes.
#[derive(Debug, Clone)]
pub struct DenseEvaluation {
    /// Y^m, one K x |V'| 0/1 matrix per path of the plan: y^m_{k,i} = 1 iff UAV m is at
    /// node i at step k. Positions outside the graph or beyond K are left out.
    pub y: Vec<Mat<f64>>,
    /// sum_m Y^m (K x |V'|): how many UAVs are at node i at step k.
    pub occupancy: Mat<f64>,
    /// X by (1), K x |V'|: x_{k,i} = 1 iff sum_m y^m_{k,i} >= 1.
    pub x: Mat<f64>,
    /// F by (7), K x N: waiting times of the task nodes, seconds.
    pub f: Mat<f64>,
    /// P by (9), K x N: periods, seconds (0 where no period ends).
    pub p: Mat<f64>,
    /// J1 (12), reading "paper": completed periods only.
    pub j1_paper: f64,
    /// J1 (12), reading "with-tail": f_{K,i} compared with T_i as well.
    pub j1_with_tail: f64,
    /// J1 under the instance's reading.
    pub j1: f64,
    /// min_i H_i.
    pub min_entropy: f64,
    /// J2 (15) = 1 / min_i H_i; +infinity when min_i H_i = 0.
    pub j2: f64,
    /// J (16) = w J1 + (1 - w) J2 under the instance's reading (w = 1: J1 alone).
    pub j: f64,
    /// H_i (13), natural logarithm, one per task node.
    pub entropies: Vec<f64>,
    /// p~_i: the entries p_{k,i} > 0 in order of k, one vector per task node.
    pub periods: Vec<Vec<f64>>,
    /// sum_k x_{k,i} per task node (k = 1 included).
    pub visits: Vec<u32>,
    /// f_{K,i} per task node (0 when K = 0).
    pub tails: Vec<f64>,
}

/// Y^m of every path of `plan`, K x |V'| with K = `instance.horizon`.
pub fn y_matrices(instance: &Instance, plan: &Plan) -> Vec<Mat<f64>> {
    let k_max = instance.horizon;
    let n = instance.node_count();
    plan.paths
        .iter()
        .enumerate()
        .map(|(m, path)| {
            let mut y = Mat::<f64>::zeros(k_max, n);
            // Row `first + t` holds path[t]: a UAV that joins or leaves has zero rows
            // outside its span.
            let (first, len) = instance.span(m);
            for (t, &v) in path.iter().enumerate().take(len) {
                if (v as usize) < n && first + t < k_max {
                    y[(first + t, v as usize)] = 1.0;
                }
            }
            y
        })
        .collect()
}

/// sum_m Y^m.
fn occupancy(instance: &Instance, y: &[Mat<f64>]) -> Mat<f64> {
    let mut sum = Mat::<f64>::zeros(instance.horizon, instance.node_count());
    for ym in y {
        sum = &sum + ym;
    }
    sum
}

/// The literal evaluation of `plan` on `instance`.
pub fn evaluate_dense(instance: &Instance, plan: &Plan) -> DenseEvaluation {
    if instance.is_loop() {
        return evaluate_dense_loop(instance, plan);
    }
    let (y, occ, x, f, p) = recursions(instance, plan);
    // f at each node's last step: K, or the step it was removed.
    let tails = (0..instance.task_count)
        .map(|i| match instance.task_span(i).1 {
            0 => 0.0,
            hi => f[(hi - 1, i)],
        })
        .collect();
    from_matrices(instance, y, occ, x, f, p, tails)
}

/// f_{K,i} per task node (0 when K = 0).
fn last_row(f: &Mat<f64>) -> Vec<f64> {
    let k = f.nrows();
    (0..f.ncols())
        .map(|i| if k == 0 { 0.0 } else { f[(k - 1, i)] })
        .collect()
}

/// A loop plan, literally: the lap flown twice from a cold start, (7) and (9) run over
/// both laps, and the second lap's F and P are the loop's (its first period of a node is
/// the one across the wrap, from its last visit of the first lap). Y and X are the lap's.
fn evaluate_dense_loop(instance: &Instance, plan: &Plan) -> DenseEvaluation {
    let k_max = instance.horizon;
    let mut twice = instance.clone();
    twice.horizon = 2 * k_max;
    twice.cost.mode = crate::HorizonMode::Once;
    let doubled = Plan::new(
        plan.paths
            .iter()
            .map(|p| {
                // Steps 1..=K only; a short path leaves its missing rows empty in both laps.
                (0..2 * k_max)
                    .map(|t| p.get(t % k_max).copied().unwrap_or(u32::MAX))
                    .collect()
            })
            .collect(),
    );
    let (y2, occ2, x2, f2, p2) = recursions(&twice, &doubled);
    let lap =
        |m: &Mat<f64>, from: usize| Mat::<f64>::from_fn(k_max, m.ncols(), |k, i| m[(from + k, i)]);
    let y = y2.iter().map(|ym| lap(ym, 0)).collect();
    // The open interval after a node's last visit of the lap: the first lap's f_K (the
    // second's would count a never-visited node from the first lap's step 1).
    let tails = last_row(&lap(&f2, 0));
    from_matrices(
        instance,
        y,
        lap(&occ2, 0),
        lap(&x2, 0),
        lap(&f2, k_max),
        lap(&p2, k_max),
        tails,
    )
}

/// S (K x N): s_{k,i} = 1 iff task node i counts at step k (`Instance::task_span`).
pub fn span_mask(instance: &Instance) -> Mat<f64> {
    Mat::<f64>::from_fn(instance.horizon, instance.task_count, |k, i| {
        let (lo, hi) = instance.task_span(i);
        if (lo..hi).contains(&k) { 1.0 } else { 0.0 }
    })
}

type Matrices = (Vec<Mat<f64>>, Mat<f64>, Mat<f64>, Mat<f64>, Mat<f64>);

/// Y, the occupancy, X by (1), F by (7) and P by (9).
fn recursions(instance: &Instance, plan: &Plan) -> Matrices {
    let k_max = instance.horizon;
    let n_all = instance.node_count();
    let n = instance.task_count;
    let c = instance.step_seconds;

    let y = y_matrices(instance, plan);
    let occ = occupancy(instance, &y);

    // (1): x_{k,i} = 1 iff sum_m y^m_{k,i} >= 1.
    let x = Mat::<f64>::from_fn(
        k_max,
        n_all,
        |k, i| {
            if occ[(k, i)] >= 1.0 { 1.0 } else { 0.0 }
        },
    );

    // (7) and (9), term by term over the task nodes, on each node's span: s_{k,i} = 1
    // on the steps node i counts, b_{k,i} = 1 at its first one, where f starts as at
    // a cold start (f_{1,i} = 0, or (1 - x_{1,i}) times its waiting from a state) and
    // no period ends. A cold start's span is every step, b its first row.
    let s = span_mask(instance);
    let b = Mat::<f64>::from_fn(k_max, n, |k, i| {
        if k == instance.task_span(i).0 {
            1.0
        } else {
            0.0
        }
    });
    let mut f = Mat::<f64>::zeros(k_max, n);
    let mut p = Mat::<f64>::zeros(k_max, n);
    for k in 0..k_max {
        for i in 0..n {
            let f0 = instance.initial_waiting(i) as f64 * c;
            let before = if k > 0 { f[(k - 1, i)] + c } else { 0.0 };
            f[(k, i)] =
                s[(k, i)] * (1.0 - x[(k, i)]) * (b[(k, i)] * f0 + (1.0 - b[(k, i)]) * before);
            p[(k, i)] = s[(k, i)] * (1.0 - b[(k, i)]) * x[(k, i)] * before;
        }
    }
    (y, occ, x, f, p)
}

/// (12)-(16) from the matrices.
fn from_matrices(
    instance: &Instance,
    y: Vec<Mat<f64>>,
    occ: Mat<f64>,
    x: Mat<f64>,
    f: Mat<f64>,
    p: Mat<f64>,
    tails: Vec<f64>,
) -> DenseEvaluation {
    let k_max = instance.horizon;
    let n = instance.task_count;
    let c = instance.step_seconds;

    // sum_k s_{k,i} x_{k,i}: a row of ones times X on the task spans.
    let s = span_mask(instance);
    let xs = Mat::<f64>::from_fn(k_max, n, |k, i| x[(k, i)] * s[(k, i)]);
    let col_sums = Row::<f64>::ones(k_max) * &xs;
    let visits: Vec<u32> = (0..n).map(|i| col_sums[i].round() as u32).collect();

    let periods: Vec<Vec<f64>> = (0..n)
        .map(|i| (0..k_max).map(|k| p[(k, i)]).filter(|&v| v > 0.0).collect())
        .collect();

    // (12) under both readings.
    let mut j1_paper = 0.0f64;
    let mut j1_with_tail = 0.0f64;
    for i in 0..n {
        let t = instance.periods[i];
        let max_p = (0..k_max).map(|k| p[(k, i)]).fold(0.0, f64::max);
        j1_paper = j1_paper.max((max_p - t).max(0.0) / t);
        j1_with_tail = j1_with_tail.max((max_p.max(tails[i]) - t).max(0.0) / t);
    }
    let j1 = match instance.cost.reading {
        crate::Reading::Paper => j1_paper,
        crate::Reading::WithTail => j1_with_tail,
    };

    // (13): Shannon entropy of the distinct values of p~_i.
    let entropies: Vec<f64> = periods.iter().map(|pi| entropy(pi, c)).collect();
    let min_entropy = entropies.iter().copied().fold(f64::INFINITY, f64::min);
    let min_entropy = if min_entropy.is_finite() {
        min_entropy
    } else {
        0.0
    };
    // (15)
    let j2 = if min_entropy > 0.0 {
        1.0 / min_entropy
    } else {
        f64::INFINITY
    };
    // (16); w = 1 means J1 alone, even when J2 is infinite.
    let w = instance.cost.weight;
    let j = if w >= 1.0 {
        j1
    } else {
        w * j1 + (1.0 - w) * j2
    };

    DenseEvaluation {
        y,
        occupancy: occ,
        x,
        f,
        p,
        j1_paper,
        j1_with_tail,
        j1,
        min_entropy,
        j2,
        j,
        entropies,
        periods,
        visits,
        tails,
    }
}

/// H of (13) for one p~_i, natural logarithm.
///
/// Periods are whole multiples of c, but P is built from F by repeated additions of c, so
/// a period of s steps is the f64 sum 0 + c + ... + c, not s·c, and a different way of
/// forming it (a product, a sum from another start) could differ in the last bits when c
/// is not dyadic (e.g. c = 41.3 / 8). To be robust, values are compared by
/// round(p / c), the period in whole steps, never as raw f64.
fn entropy(periods: &[f64], c: f64) -> f64 {
    if periods.len() < 2 {
        return 0.0;
    }
    let mut counts: BTreeMap<i64, usize> = BTreeMap::new();
    for &v in periods {
        *counts.entry((v / c).round() as i64).or_insert(0) += 1;
    }
    if counts.len() < 2 {
        return 0.0;
    }
    let len = periods.len() as f64;
    let mut h = 0.0;
    for &count in counts.values() {
        let q = count as f64 / len;
        h -= q * q.ln();
    }
    h.max(0.0)
}

/// The dense adjacency matrix A of the generalised graph (|V'| x |V'|, zero diagonal).
pub fn adjacency_matrix(instance: &Instance) -> Mat<f64> {
    let n = instance.node_count();
    let mut a = Mat::<f64>::zeros(n, n);
    for (u, v) in instance.adjacency.pairs() {
        if (u as usize) < n && (v as usize) < n && u != v {
            a[(u as usize, v as usize)] = 1.0;
            a[(v as usize, u as usize)] = 1.0;
        }
    }
    a
}

/// Row k (0-based) of `m` as a row vector dotted with row `l` of `b`.
fn row_dot(m: &Mat<f64>, k: usize, b: &Mat<f64>, l: usize) -> f64 {
    (0..m.ncols()).map(|i| m[(k, i)] * b[(l, i)]).sum()
}

/// The column index of the single 1 of row k of a 0/1 matrix (when the row sums to 1).
fn position(y: &Mat<f64>, k: usize) -> Option<usize> {
    (0..y.ncols()).find(|&i| y[(k, i)] == 1.0)
}

/// The constraints in their literal matrix form, with 1-based steps and UAVs:
///
/// - (2): every column of row k of sum_m Y^m is <= 1; at k = 1 a column may exceed 1 when
///   every UAV there has it as its start. One violation per (step, node), `uav` unset.
/// - (3): every column of X over the task nodes sums to >= 1. One per task node.
/// - (4): every row of Y^m sums to 1 (Y^m · 1 = 1): one violation per (step, UAV) where it
///   does not (a missing or out-of-graph position); a path longer than K and a plan with
///   another number of UAVs than the instance give one violation each, `step` unset.
/// - (5): y^m_{1,S_m} = 1 and S_m is a task node. One per UAV.
/// - (6): for rows k-1, k that both sum to 1, (Y^m A)_{k-1} · Y^m_k = 1 (adjacent, which
///   excludes a stay since A has a zero diagonal), and where the node at k-1 is virtual,
///   Y^m_{k-2} · Y^m_k = 0 (no turn). One per (step, UAV), at the step of arrival.
pub fn dense_violations(instance: &Instance, plan: &Plan) -> Vec<Violation> {
    let k_max = instance.horizon;
    let n_all = instance.node_count();
    let n = instance.task_count;
    let y = y_matrices(instance, plan);
    let occ = occupancy(instance, &y);
    let mut out = Vec::new();
    let mut push = |constraint, step, uav, detail: String| {
        out.push(Violation {
            constraint,
            step,
            uav,
            detail,
        })
    };

    // (4)
    if plan.paths.len() != instance.uav_count() {
        push(
            Constraint::OnePosition,
            None,
            None,
            format!(
                "{} paths for {} UAVs",
                plan.paths.len(),
                instance.uav_count()
            ),
        );
    }
    let ones = Col::<f64>::ones(n_all);
    for (m, ym) in y.iter().enumerate() {
        let row_sums = ym * &ones;
        let (first, len) = instance.span(m);
        for k in first..(first + len).min(k_max) {
            if row_sums[k] != 1.0 {
                push(
                    Constraint::OnePosition,
                    Some(k + 1),
                    Some(m + 1),
                    format!("row {} of Y^{} sums to {}", k + 1, m + 1, row_sums[k]),
                );
            }
        }
        if plan.paths[m].len() > len {
            push(
                Constraint::OnePosition,
                None,
                Some(m + 1),
                format!("{} positions for {len} steps", plan.paths[m].len()),
            );
        }
    }

    // (2)
    for k in 0..k_max {
        for i in 0..n_all {
            if occ[(k, i)] <= 1.0 {
                continue;
            }
            let shared_base = k == 0
                && instance.state.is_none()
                && !instance.is_loop()
                && y.iter()
                    .enumerate()
                    .filter(|(_, ym)| ym[(0, i)] == 1.0)
                    .all(|(m, _)| instance.starts.get(m).map(|&s| s as usize) == Some(i));
            if !shared_base {
                push(
                    Constraint::OneUavPerNode,
                    Some(k + 1),
                    None,
                    format!("{} UAVs at node {i}", occ[(k, i)]),
                );
            }
        }
    }

    // (3)
    let x = Mat::<f64>::from_fn(
        k_max,
        n_all,
        |k, i| {
            if occ[(k, i)] >= 1.0 { 1.0 } else { 0.0 }
        },
    );
    // On each node's span; a node removed before step K needs no visit.
    let s = span_mask(instance);
    let xs = Mat::<f64>::from_fn(k_max, n, |k, i| x[(k, i)] * s[(k, i)]);
    let col_sums = Row::<f64>::ones(k_max) * &xs;
    for i in 0..n {
        if col_sums[i] < 1.0 && instance.needs_visit(i) {
            push(
                Constraint::Coverage,
                None,
                None,
                format!("column {i} of X sums to 0"),
            );
        }
    }

    // (5)
    for (m, ym) in y.iter().enumerate() {
        let Some(&s) = instance.starts.get(m) else {
            continue;
        };
        let s = s as usize;
        let (first, _) = instance.span(m);
        let previous = if first == 0 {
            instance.state.as_ref().and_then(|st| st.previous(m))
        } else {
            None
        };
        let at_start = first < k_max && s < n_all && ym[(first, s)] == 1.0;
        // From a state, S_m may be virtual when the node before step 1 is given.
        if (s >= n && previous.is_none()) || !at_start {
            push(
                Constraint::Start,
                Some(first + 1),
                Some(m + 1),
                format!(
                    "y^{}_({},{s}) is not 1 or {s} is not a task node",
                    m + 1,
                    first + 1
                ),
            );
        }
        if let Some(q) = previous {
            let q = q as usize;
            let a = adjacency_matrix(instance);
            if q >= n_all || s >= n_all || a[(q, s)] != 1.0 {
                push(
                    Constraint::Start,
                    Some(1),
                    Some(m + 1),
                    format!("the node {q} before step 1 is not adjacent to S_m = {s}"),
                );
            } else if s >= n && k_max > 1 && ym[(1, q)] == 1.0 {
                push(
                    Constraint::Motion,
                    Some(2),
                    Some(m + 1),
                    format!("Y^{} turns back on a virtual node at step 1", m + 1),
                );
            }
        }
    }

    // (6)
    let a = adjacency_matrix(instance);
    for (m, ym) in y.iter().enumerate() {
        let ya = ym * &a;
        let row_sums = ym * &ones;
        let (first, len) = instance.span(m);
        for k in (first + 1)..(first + len).min(k_max) {
            if row_sums[k - 1] != 1.0 || row_sums[k] != 1.0 {
                continue;
            }
            if row_dot(&ya, k - 1, ym, k) != 1.0 {
                push(
                    Constraint::Motion,
                    Some(k + 1),
                    Some(m + 1),
                    format!("rows {} and {} of Y^{} are not adjacent", k, k + 1, m + 1),
                );
            } else if k >= first + 2
                && position(ym, k - 1).is_some_and(|v| v >= n)
                && row_dot(ym, k - 2, ym, k) == 1.0
            {
                push(
                    Constraint::Motion,
                    Some(k + 1),
                    Some(m + 1),
                    format!("Y^{} turns back on a virtual node at step {k}", m + 1),
                );
            }
        }
    }
    // A loop's wrap: row K to row 1 (step K + 1 is step 1 of the next lap), as (6).
    if instance.is_loop() && k_max > 0 {
        if instance.state.is_some() || instance.spans.is_some() {
            push(
                Constraint::OnePosition,
                None,
                None,
                "a loop plan with a state or spans".into(),
            );
        } else {
            for (m, ym) in y.iter().enumerate() {
                let ya = ym * &a;
                let row_sums = ym * &ones;
                if row_sums[k_max - 1] != 1.0 || row_sums[0] != 1.0 {
                    continue;
                }
                if row_dot(&ya, k_max - 1, ym, 0) != 1.0 {
                    push(
                        Constraint::Motion,
                        Some(k_max + 1),
                        Some(m + 1),
                        format!("rows {k_max} and 1 of Y^{} are not adjacent", m + 1),
                    );
                } else if k_max >= 2
                    && position(ym, k_max - 1).is_some_and(|v| v >= n)
                    && row_dot(ym, k_max - 2, ym, 0) == 1.0
                {
                    push(
                        Constraint::Motion,
                        Some(k_max + 1),
                        Some(m + 1),
                        format!("Y^{} turns back on a virtual node across the wrap", m + 1),
                    );
                }
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use omaco_graph::{Discretised, EdgeInput, Node, Topology};

    use super::*;
    use crate::{CostSettings, Reading};

    fn node(id: &str, x: f64) -> Node {
        Node {
            id: id.into(),
            x,
            y: 0.0,
        }
    }

    /// A - B - C on a line, 40 m apart, δ = 40: one segment per edge, no virtual node.
    fn line3(horizon: usize, starts: Vec<u32>, reading: Reading) -> Instance {
        let nodes = vec![node("A", 0.0), node("B", 40.0), node("C", 80.0)];
        let e = |a, b| EdgeInput { a, b, length: None };
        let topo = Topology::new(nodes, &[e(0, 1), e(1, 2)]).unwrap();
        let d = Discretised::new(&topo, 40.0).unwrap();
        Instance::from_discretised(
            "line3",
            &d,
            vec!["A".into(), "B".into(), "C".into()],
            vec![20.0, 12.0, 25.0],
            5.0,
            horizon,
            starts,
            CostSettings {
                mode: crate::HorizonMode::Once,
                weight: 0.6,
                reading,
            },
        )
    }

    const A: u32 = 0;
    const B: u32 = 1;
    const C: u32 = 2;

    fn hand_plan() -> Plan {
        Plan::new(vec![vec![A, B, A, B, C, B, A, B, C, B, C, B]])
    }

    fn h(qs: &[f64]) -> f64 {
        -qs.iter().map(|q| q * q.ln()).sum::<f64>()
    }

    #[test]
    fn hand_computed_line() {
        let inst = line3(12, vec![A], Reading::Paper);
        let d = evaluate_dense(&inst, &hand_plan());
        assert_eq!(d.y.len(), 1);
        assert_eq!((d.x.nrows(), d.x.ncols()), (12, 3));
        assert_eq!((d.f.nrows(), d.f.ncols()), (12, 3));
        // Waiting times of A by (7), steps 1..12 (A at 1, 3, 7).
        let fa: Vec<f64> = (0..12).map(|k| d.f[(k, 0)]).collect();
        assert_eq!(
            fa,
            vec![0., 5., 0., 5., 10., 15., 0., 5., 10., 15., 20., 25.]
        );
        // Periods of B by (9) (B at 2, 4, 6, 8, 10, 12).
        let pb: Vec<f64> = (0..12).map(|k| d.p[(k, 1)]).collect();
        assert_eq!(
            pb,
            vec![0., 5., 0., 10., 0., 10., 0., 10., 0., 10., 0., 10.]
        );
        assert_eq!(d.periods[0], vec![10.0, 20.0]);
        assert_eq!(d.periods[1], vec![5.0, 10.0, 10.0, 10.0, 10.0, 10.0]);
        assert_eq!(d.periods[2], vec![20.0, 20.0, 10.0]);
        assert_eq!(d.visits, vec![3, 6, 3]);
        assert_eq!(d.tails, vec![25.0, 0.0, 5.0]);
        let ha = h(&[0.5, 0.5]);
        let hb = h(&[1.0 / 6.0, 5.0 / 6.0]);
        let hc = h(&[2.0 / 3.0, 1.0 / 3.0]);
        for (got, want) in d.entropies.iter().zip([ha, hb, hc]) {
            assert!((got - want).abs() < 1e-15, "{got} vs {want}");
        }
        assert!((ha - std::f64::consts::LN_2).abs() < 1e-15);
        assert_eq!(d.min_entropy, d.entropies[1]);
        // T = 20, 12, 25: no completed period is late; A's open tail (25 s) is 5 s late.
        assert_eq!(d.j1_paper, 0.0);
        assert_eq!(d.j1_with_tail, 0.25);
        assert_eq!(d.j1, 0.0);
        assert!((d.j2 - 1.0 / hb).abs() < 1e-12);
        assert!((d.j - 0.4 / hb).abs() < 1e-12);
        assert!(dense_violations(&inst, &hand_plan()).is_empty());

        let tail = line3(12, vec![A], Reading::WithTail);
        let d = evaluate_dense(&tail, &hand_plan());
        assert_eq!(d.j1, 0.25);
        assert!((d.j - (0.6 * 0.25 + 0.4 / hb)).abs() < 1e-12);
    }

    #[test]
    fn periodic_node_gives_infinite_j2_unless_w_is_one() {
        let mut inst = line3(5, vec![A], Reading::Paper);
        // A and C have one period each: H = 0.
        let plan = Plan::new(vec![vec![A, B, C, B, A]]);
        let d = evaluate_dense(&inst, &plan);
        assert_eq!(d.periods[1], vec![5.0, 10.0]);
        assert_eq!(d.periods[0], vec![20.0]);
        assert_eq!(d.entropies[0], 0.0);
        assert_eq!(d.min_entropy, 0.0);
        assert_eq!(d.j2, f64::INFINITY);
        assert_eq!(d.j, f64::INFINITY);
        inst.cost.weight = 1.0;
        let d = evaluate_dense(&inst, &plan);
        assert_eq!(d.j, d.j1);
        assert_eq!(d.j1, 0.0);
        // A at k = 1 only counts as a visit but ends no period.
        let plan = Plan::new(vec![vec![A, B, C, B, C]]);
        let d = evaluate_dense(&inst, &plan);
        assert_eq!(d.visits[0], 1);
        assert!(d.periods[0].is_empty());
        assert_eq!(d.tails[0], 20.0);
    }

    #[test]
    fn constraints_in_matrix_form() {
        let inst = line3(4, vec![A, C], Reading::Paper);
        // UAV 2 jumps C -> A (not adjacent) at step 2, UAV 1 stays at step 4; no meeting.
        let plan = Plan::new(vec![vec![A, B, A, A], vec![C, A, B, C]]);
        let v = dense_violations(&inst, &plan);
        let keys: Vec<(&str, Option<usize>, Option<usize>)> = v
            .iter()
            .map(|v| (v.constraint.number(), v.step, v.uav))
            .collect();
        assert!(keys.contains(&("6", Some(2), Some(2))), "{keys:?}");
        assert!(keys.contains(&("6", Some(4), Some(1))), "{keys:?}");
        assert!(!keys.contains(&("2", Some(2), None)), "{keys:?}");
        // Both at B at steps 2 and 4.
        let plan = Plan::new(vec![vec![A, B, C, B], vec![C, B, A, B]]);
        let v = dense_violations(&inst, &plan);
        let twos: Vec<_> = v
            .iter()
            .filter(|v| v.constraint == Constraint::OneUavPerNode)
            .map(|v| v.step)
            .collect();
        assert_eq!(twos, vec![Some(2), Some(4)]);
        // A short path, an unknown node, a wrong start; C never visited.
        let plan = Plan::new(vec![vec![B, A, 9], vec![A, B, A, B]]);
        let v = dense_violations(&inst, &plan);
        let keys: Vec<(&str, Option<usize>, Option<usize>)> = v
            .iter()
            .map(|v| (v.constraint.number(), v.step, v.uav))
            .collect();
        assert!(keys.contains(&("4", Some(3), Some(1))), "{keys:?}");
        assert!(keys.contains(&("4", Some(4), Some(1))), "{keys:?}");
        assert!(keys.contains(&("5", Some(1), Some(1))), "{keys:?}");
        assert!(keys.contains(&("5", Some(1), Some(2))), "{keys:?}");
        assert!(keys.contains(&("3", None, None)), "{keys:?}");
        // Shared base at k = 1 is allowed.
        let inst = line3(3, vec![B, B], Reading::Paper);
        let plan = Plan::new(vec![vec![B, A, B], vec![B, C, B]]);
        let v = dense_violations(&inst, &plan);
        let keys: Vec<_> = v.iter().map(|v| (v.constraint.number(), v.step)).collect();
        assert_eq!(keys, vec![("2", Some(3))]);
    }

    #[test]
    fn turning_on_a_virtual_node_is_caught() {
        // A - B, 80 m with δ = 40: one virtual node (index 2).
        let topo = Topology::new(
            vec![node("A", 0.0), node("B", 80.0)],
            &[EdgeInput {
                a: 0,
                b: 1,
                length: None,
            }],
        )
        .unwrap();
        let d = Discretised::new(&topo, 40.0).unwrap();
        let inst = Instance::from_discretised(
            "ab",
            &d,
            vec!["A".into(), "B".into()],
            vec![10.0, 10.0],
            5.0,
            5,
            vec![0],
            CostSettings::default(),
        );
        let ok = Plan::new(vec![vec![0, 2, 1, 2, 0]]);
        assert!(dense_violations(&inst, &ok).is_empty());
        let turn = Plan::new(vec![vec![0, 2, 0, 2, 1]]);
        let v = dense_violations(&inst, &turn);
        assert_eq!(v.len(), 1, "{v:?}");
        assert_eq!(
            (v[0].constraint, v[0].step, v[0].uav),
            (Constraint::Motion, Some(3), Some(1))
        );
        let e = evaluate_dense(&inst, &ok);
        // The virtual node is in X but not in F.
        assert_eq!(e.x[(1, 2)], 1.0);
        assert_eq!(e.f.ncols(), 2);
        assert_eq!(e.periods[1], vec![10.0]);
        assert_eq!(e.periods[0], vec![20.0]);
        assert_eq!(e.j1, 1.0);
    }
}
