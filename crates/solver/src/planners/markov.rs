//! Markov-chain planners: at a task node a UAV draws its next neighbour from a fixed
//! transition matrix P on the task graph (roulette with score P_ij; the builder's taboo,
//! feasibility and fallback rules still apply, so the flown walk is P conditioned on
//! the allowed set). The maths: `docs/planners.md`.

use faer::{Mat, Side};
use omaco_graph::{Arc, Discretised};
use omaco_model::Problem;
use serde_json::{Value, json};

use super::{Rollout, Rollouts};
use crate::rules::{Decision, Linear, Policy, Selection};
use crate::{Error, Outcome};

/// Which chain.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Chain {
    /// `markov`: the maximal-entropy random walk (MERW) of a weighted adjacency A:
    /// P_ij = A_ij ψ_j / (λ ψ_i), ψ the principal eigenvector, λ its eigenvalue.
    MaxEntropy,
    /// `markov-rate`: a reversible chain without stays whose stationary visit rates are
    /// π_i ∝ 1/T_i (symmetric edge weights y_i y_j scaled by Sinkhorn–Knopp), as near as
    /// the graph allows.
    Rate,
}

/// The adjacency weighting of [`Chain::MaxEntropy`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Weighting {
    /// A_ij = 1 on every edge: the textbook MERW (maximal entropy per decision). On a
    /// complete graph it is the uniform random walk.
    Unit,
    /// A_ij = exp(-h s_ij) with s_ij the edge's steps and h the unique value giving λ = 1:
    /// the walk of maximal entropy per step of time (h nats per step).
    Time,
}

/// `markov` / `markov-rate`.
#[derive(Debug, Clone, PartialEq)]
pub struct Markov {
    pub chain: Chain,
    pub weighting: Weighting,
    pub rollouts: usize,
    /// Off by default: a Markov chain has no memory of other UAVs' targets.
    pub exclusion: bool,
}

impl Markov {
    pub fn new(chain: Chain, rollouts: usize) -> Self {
        Markov {
            chain,
            weighting: Weighting::Unit,
            rollouts,
            exclusion: false,
        }
    }
}

/// Scores arc `a` by its transition probability.
#[derive(Debug)]
struct Transition<'a> {
    p: &'a [f64],
}

impl Policy for Transition<'_> {
    fn selection(&self) -> Selection {
        Selection::Roulette
    }

    #[inline]
    fn score(&mut self, _d: &Decision<'_>, arc_index: usize, _arc: &Arc) -> f64 {
        self.p[arc_index]
    }

    /// The probabilities are a per-arc table: scored in the builder's pass.
    fn linear(&self, _uav: usize, base: usize, len: usize) -> Option<Linear<'_>> {
        Some(Linear::W(&self.p[base..base + len]))
    }
}

impl Markov {
    /// The chain this planner flies on `problem`.
    pub fn transition(&self, problem: &Problem) -> Result<TransitionMatrix, Error> {
        Ok(match self.chain {
            Chain::MaxEntropy => merw(&problem.graph, self.weighting)?,
            Chain::Rate => rate_chain(&problem.graph, &problem.instance.periods),
        })
    }
}

impl Rollout for Markov {
    fn label(&self) -> &str {
        match self.chain {
            Chain::MaxEntropy => "markov",
            Chain::Rate => "markov-rate",
        }
    }

    fn extra_params(&self) -> Value {
        match self.chain {
            Chain::MaxEntropy => json!({
                "chain": "max-entropy",
                "weighting": match self.weighting { Weighting::Unit => "unit", Weighting::Time => "time" },
            }),
            Chain::Rate => json!({ "chain": "reversible-scaling", "target": "1/T" }),
        }
    }

    fn plan_rollouts(&self, run: Rollouts<'_>) -> Result<Outcome, Error> {
        run.check()?;
        let p = self.transition(run.problem)?.p;
        run.fly(|| Transition { p: &p })
    }
}

/// A chain on the task graph: per-arc probabilities (flat arc order of the discretised
/// graph) and its stationary distribution over task nodes (of the chain itself, before
/// the builder's taboo and feasibility rules).
#[derive(Debug, Clone, PartialEq)]
pub struct TransitionMatrix {
    pub p: Vec<f64>,
    pub stationary: Vec<f64>,
    /// MERW: λ of the weighting used; rate chain: the largest relative error of the
    /// stationary distribution against the target.
    pub lambda_or_error: f64,
    /// MERW with time weighting: h; otherwise 0.
    pub h: f64,
}

/// Largest eigenvalue and its eigenvector (made non-negative) of a symmetric matrix.
fn principal(a: &Mat<f64>) -> Result<(f64, Vec<f64>), Error> {
    let n = a.nrows();
    let evd = a
        .self_adjoint_eigen(Side::Lower)
        .map_err(|e| Error::Problem(format!("eigendecomposition did not converge: {e:?}")))?;
    let lambda = evd.S().column_vector()[n - 1];
    let u = evd.U();
    let sign = if (0..n).map(|i| u[(i, n - 1)]).sum::<f64>() < 0.0 {
        -1.0
    } else {
        1.0
    };
    Ok((
        lambda,
        (0..n).map(|i| (sign * u[(i, n - 1)]).max(0.0)).collect(),
    ))
}

fn largest_eigenvalue(a: &Mat<f64>) -> Result<f64, Error> {
    let ev = a
        .self_adjoint_eigenvalues(Side::Lower)
        .map_err(|e| Error::Problem(format!("eigendecomposition did not converge: {e:?}")))?;
    Ok(*ev.last().expect("a non-empty matrix"))
}

/// The maximal-entropy random walk of `graph` under `weighting`.
pub(crate) fn merw(graph: &Discretised, weighting: Weighting) -> Result<TransitionMatrix, Error> {
    let n = graph.task_count();
    let adjacency = |h: f64| {
        let mut a = Mat::<f64>::zeros(n, n);
        for i in 0..n as u32 {
            for arc in graph.arcs(i) {
                a[(i as usize, arc.to as usize)] = (-h * arc.segments as f64).exp();
            }
        }
        a
    };
    let h = match weighting {
        Weighting::Unit => 0.0,
        Weighting::Time => {
            // λ(h) decreases strictly from λ(0) >= 1 to 0; λ(h) <= max row sum
            // <= deg_max e^{-h s_min}, so h_hi = ln(deg_max) / s_min gives λ <= 1.
            let deg_max = (0..n as u32)
                .map(|i| graph.arcs(i).len())
                .max()
                .unwrap_or(1);
            let s_min = graph.edges().iter().map(|e| e.segments).min().unwrap_or(1);
            let (mut lo, mut hi) = (0.0f64, (deg_max as f64).ln() / s_min as f64 + 1e-12);
            if largest_eigenvalue(&adjacency(0.0))? <= 1.0 {
                hi = 0.0;
            }
            for _ in 0..60 {
                if hi - lo <= 1e-13 * hi.max(1.0) {
                    break;
                }
                let mid = 0.5 * (lo + hi);
                if largest_eigenvalue(&adjacency(mid))? > 1.0 {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            0.5 * (lo + hi)
        }
    };
    let a = adjacency(h);
    let (lambda, psi) = principal(&a)?;
    let mut p = vec![0.0; graph.arc_count()];
    for i in 0..n as u32 {
        let base = graph.arc_offset(i);
        let arcs = graph.arcs(i);
        let pi = psi[i as usize];
        for (l, arc) in arcs.iter().enumerate() {
            let w = a[(i as usize, arc.to as usize)];
            p[base + l] = if pi > 0.0 {
                w * psi[arc.to as usize] / (lambda * pi)
            } else {
                1.0
            };
        }
        normalise(&mut p[base..base + arcs.len()]);
    }
    let total: f64 = psi.iter().map(|x| x * x).sum();
    Ok(TransitionMatrix {
        p,
        stationary: psi.iter().map(|x| x * x / total).collect(),
        lambda_or_error: lambda,
        h,
    })
}

fn normalise(row: &mut [f64]) {
    let s: f64 = row.iter().sum();
    if s > 0.0 && s.is_finite() {
        row.iter_mut().for_each(|x| *x /= s);
    } else {
        let u = 1.0 / row.len() as f64;
        row.iter_mut().for_each(|x| *x = u);
    }
}

/// The chain of `markov-rate`: the reversible chain P_ij = w_ij / W_i on symmetric edge
/// weights w_ij = y_i y_j (no loops: a UAV cannot stay), whose stationary distribution is
/// W_i / sum W with W_i = y_i sum_j y_j. The scaling y is found by the symmetric
/// Sinkhorn–Knopp iteration y_i <- sqrt(y_i b_i / sum_{j~i} y_j) so that W ∝ b = 1/T.
/// Some targets cannot be met by any chain that never stays (on a bipartite graph each
/// side holds half the mass; a node cannot outweigh its neighbours together): the
/// iteration then keeps its best round, and `lambda_or_error` says how far it is.
pub(crate) fn rate_chain(graph: &Discretised, periods: &[f64]) -> TransitionMatrix {
    let n = graph.task_count();
    let mut b: Vec<f64> = periods[..n].iter().map(|t| 1.0 / t).collect();
    let bs: f64 = b.iter().sum();
    b.iter_mut().for_each(|x| *x /= bs);
    let mut y: Vec<f64> = b.iter().map(|x| x.sqrt()).collect();
    let mut sums = vec![0.0; n];
    let sides = two_colouring(graph);
    // About 2e8 arc visits at most, and never fewer than 200 rounds.
    let rounds = (200_000_000 / graph.arc_count().max(1)).clamp(200, 20_000);
    let mut best: Option<(f64, Vec<f64>)> = None;
    for _ in 0..rounds {
        for i in 0..n as u32 {
            sums[i as usize] = graph.arcs(i).iter().map(|a| y[a.to as usize]).sum();
        }
        let total: f64 = y.iter().zip(&sums).map(|(y, s)| y * s).sum();
        let err = (0..n)
            .map(|i| (y[i] * sums[i] / total / b[i] - 1.0).abs())
            .fold(0.0, f64::max);
        if best.as_ref().is_none_or(|(e, _)| err < *e) {
            best = Some((err, y.clone()));
        }
        if err.is_nan() || err < 1e-13 {
            break;
        }
        for i in 0..n {
            y[i] = (y[i] * b[i] / sums[i]).sqrt();
        }
        // P does not change when y is scaled, nor, on a bipartite graph, when one side is
        // scaled by c and the other by 1/c: pin both, or an unreachable target drifts
        // the numbers out of range.
        match &sides {
            Some(side) => {
                let mut logs = [(0.0, 0usize); 2];
                for (x, &sd) in y.iter().zip(side) {
                    logs[sd as usize].0 += x.ln();
                    logs[sd as usize].1 += 1;
                }
                let mean = |(s, k): (f64, usize)| if k > 0 { s / k as f64 } else { 0.0 };
                let shift = [mean(logs[0]).exp(), mean(logs[1]).exp()];
                for (x, &sd) in y.iter_mut().zip(side) {
                    *x /= shift[sd as usize];
                }
            }
            None => {
                let s: f64 = y.iter().sum::<f64>() / n as f64;
                y.iter_mut().for_each(|x| *x /= s);
            }
        }
        if !y.iter().all(|x| x.is_finite() && *x > 0.0) {
            break;
        }
    }
    let (err, y) = best.expect("at least one round");
    let mut p = vec![0.0; graph.arc_count()];
    let mut w = vec![0.0; n];
    for i in 0..n as u32 {
        let base = graph.arc_offset(i);
        let arcs = graph.arcs(i);
        for (l, a) in arcs.iter().enumerate() {
            p[base + l] = y[i as usize] * y[a.to as usize];
        }
        w[i as usize] = p[base..base + arcs.len()].iter().sum();
        normalise(&mut p[base..base + arcs.len()]);
    }
    let ws: f64 = w.iter().sum();
    TransitionMatrix {
        p,
        stationary: w.iter().map(|x| x / ws).collect(),
        lambda_or_error: err,
        h: 0.0,
    }
}

/// The two sides of a bipartite task graph (0 or 1 per node), or `None`.
fn two_colouring(graph: &Discretised) -> Option<Vec<u8>> {
    let n = graph.task_count();
    let mut side = vec![u8::MAX; n];
    let mut stack = Vec::new();
    for s in 0..n {
        if side[s] != u8::MAX {
            continue;
        }
        side[s] = 0;
        stack.push(s as u32);
        while let Some(v) = stack.pop() {
            for a in graph.arcs(v) {
                let (sv, sw) = (side[v as usize], &mut side[a.to as usize]);
                if *sw == u8::MAX {
                    *sw = 1 - sv;
                    stack.push(a.to);
                } else if *sw == sv {
                    return None;
                }
            }
        }
    }
    Some(side)
}

#[cfg(test)]
mod tests {
    use super::*;
    use omaco_graph::{EdgeInput, Node, Topology};

    fn nodes(xy: &[(f64, f64)]) -> Vec<Node> {
        xy.iter()
            .enumerate()
            .map(|(i, &(x, y))| Node {
                id: format!("{i}"),
                x,
                y,
            })
            .collect()
    }

    /// A non-bipartite sparse graph: a 6-ring with two chords and a pendant triangle.
    fn sparse() -> Discretised {
        let n = nodes(&[
            (0.0, 0.0),
            (300.0, 0.0),
            (500.0, 250.0),
            (300.0, 500.0),
            (0.0, 500.0),
            (-200.0, 250.0),
            (800.0, 300.0),
        ]);
        let e = |a, b| EdgeInput { a, b, length: None };
        let t = Topology::new(
            n,
            &[
                e(0, 1),
                e(1, 2),
                e(2, 3),
                e(3, 4),
                e(4, 5),
                e(5, 0),
                e(0, 3),
                e(1, 4),
                e(2, 6),
                e(3, 6),
            ],
        )
        .unwrap();
        Discretised::new(&t, 40.0).unwrap()
    }

    /// π P for per-arc P.
    fn step(g: &Discretised, p: &[f64], pi: &[f64]) -> Vec<f64> {
        let mut out = vec![0.0; g.task_count()];
        for i in 0..g.task_count() as u32 {
            for (l, a) in g.arcs(i).iter().enumerate() {
                out[a.to as usize] += pi[i as usize] * p[g.arc_offset(i) + l];
            }
        }
        out
    }

    fn assert_stochastic_and_stationary(g: &Discretised, c: &TransitionMatrix) {
        for i in 0..g.task_count() as u32 {
            let b = g.arc_offset(i);
            let s: f64 = c.p[b..b + g.arcs(i).len()].iter().sum();
            assert!((s - 1.0).abs() < 1e-12, "row {i} sums to {s}");
        }
        let next = step(g, &c.p, &c.stationary);
        for (a, b) in next.iter().zip(&c.stationary) {
            assert!((a - b).abs() < 1e-10, "{next:?} vs {:?}", c.stationary);
        }
    }

    #[test]
    fn merw_is_stochastic_with_psi_squared_stationary() {
        let g = sparse();
        for w in [Weighting::Unit, Weighting::Time] {
            let c = merw(&g, w).unwrap();
            assert_stochastic_and_stationary(&g, &c);
            if w == Weighting::Time {
                assert!(
                    (c.lambda_or_error - 1.0).abs() < 1e-9,
                    "{}",
                    c.lambda_or_error
                );
                assert!(c.h > 0.0);
            }
        }
    }

    #[test]
    fn merw_on_a_complete_graph_is_uniform() {
        let t = Topology::complete(nodes(&[
            (0.0, 0.0),
            (400.0, 0.0),
            (0.0, 300.0),
            (500.0, 500.0),
        ]))
        .unwrap();
        let g = Discretised::new(&t, 40.0).unwrap();
        let c = merw(&g, Weighting::Unit).unwrap();
        for x in &c.p {
            assert!((x - 1.0 / 3.0).abs() < 1e-12);
        }
        assert!((c.lambda_or_error - 3.0).abs() < 1e-12);
    }

    #[test]
    fn rate_chain_visits_in_proportion_to_one_over_t() {
        let g = sparse();
        let periods = [300.0, 400.0, 350.0, 500.0, 450.0, 320.0, 600.0];
        let c = rate_chain(&g, &periods);
        assert_stochastic_and_stationary(&g, &c);
        assert!(c.lambda_or_error < 1e-9, "error {}", c.lambda_or_error);
        let s: f64 = periods.iter().map(|t| 1.0 / t).sum();
        for (q, t) in c.stationary.iter().zip(periods) {
            assert!((q - 1.0 / t / s).abs() < 1e-9);
        }
    }

    #[test]
    fn rate_chain_on_a_bipartite_graph_is_a_valid_compromise() {
        // A 6-ring is bipartite: any chain that never stays puts half its mass on each
        // side, so unequal sides cannot get π ∝ 1/T; the chain is still reversible.
        let xy: Vec<(f64, f64)> = (0..6)
            .map(|i| {
                let a = i as f64 * std::f64::consts::TAU / 6.0;
                (300.0 * a.cos(), 300.0 * a.sin())
            })
            .collect();
        let e: Vec<EdgeInput> = (0..6)
            .map(|i| EdgeInput {
                a: i,
                b: (i + 1) % 6,
                length: None,
            })
            .collect();
        let g = Discretised::new(&Topology::new(nodes(&xy), &e).unwrap(), 40.0).unwrap();
        let c = rate_chain(&g, &[100.0, 400.0, 100.0, 400.0, 100.0, 400.0]);
        assert_stochastic_and_stationary(&g, &c);
        assert!(c.lambda_or_error > 0.1, "error {}", c.lambda_or_error);
        let even: f64 = c.stationary.iter().step_by(2).sum();
        assert!((even - 0.5).abs() < 1e-9);
    }
}
