//! A policy whose scores are one expression over per-arc tables (`Policy::linear`, the
//! colony's) is scored inside the builder's first pass over the candidates, which then
//! writes no flags; other policies go through `score` and the flags. Both must take the
//! very same decisions: the same log, the same costs to the bit, the same counts, on
//! random scenarios (trees with dead ends, conflicts, repairs, shared bases), with and
//! without the lock, the greedy term and a loop horizon, and with scores that are
//! negative, zero or infinite.

use omaco_graph::Arc;
use omaco_model::{Problem, Scenario};
use omaco_solver::rules::{Builder, Decision, Linear, Policy};
use omaco_tests::{SplitMix64, config, scenario};
use proptest::prelude::*;

mod common;

/// Scores `w (f + r)` (greedy) or `w` per arc, from tables; `fused` says whether the
/// builder is told so (`linear`) or asks `score`. The fused tables come as pairs `[w, r]`
/// (`Linear::PairWr`, `Linear::PairW`: the colony's) or, for `w` alone on even seeds, as
/// a table of their own (`Linear::W`: markov's).
struct Table {
    w: Vec<f64>,
    r: Vec<f64>,
    pairs: Vec<[f64; 2]>,
    greedy: bool,
    fused: bool,
    plain_w: bool,
}

impl Policy for Table {
    fn score(&mut self, d: &Decision<'_>, arc_index: usize, arc: &Arc) -> f64 {
        if self.greedy {
            self.w[arc_index] * (d.waiting(arc.to) + self.r[arc_index])
        } else {
            self.w[arc_index]
        }
    }

    fn linear(&self, _uav: usize, base: usize, len: usize) -> Option<Linear<'_>> {
        let pairs = &self.pairs[base..base + len];
        self.fused.then(|| match (self.greedy, self.plain_w) {
            (true, _) => Linear::PairWr(pairs),
            (false, false) => Linear::PairW(pairs),
            (false, true) => Linear::W(&self.w[base..base + len]),
        })
    }
}

/// Per-arc tables: mostly ordinary positive weights and offsets, sometimes a zero, a
/// negative score, or a weight large enough to make a score infinite.
fn tables(arcs: usize, seed: u64) -> (Vec<f64>, Vec<f64>) {
    let mut g = SplitMix64::new(seed);
    let w = (0..arcs)
        .map(|_| match g.below(20) {
            0 => 0.0,
            1 => 1e308,
            2 => -1.0,
            _ => 0.01 + 10.0 * g.unit(),
        })
        .collect();
    let r = (0..arcs)
        .map(|_| {
            if g.chance(0.1) {
                -1e4
            } else {
                100.0 * g.unit()
            }
        })
        .collect();
    (w, r)
}

/// Builds with the fused and the unfused policy from the same stream; panics on the
/// first difference.
fn same_both_ways(problem: &Problem, seed: u64, exclusion: bool, greedy: bool) {
    let (w, r) = tables(problem.graph.arc_count(), seed);
    let pairs: Vec<[f64; 2]> = w.iter().zip(&r).map(|(&w, &r)| [w, r]).collect();
    let mut fused = Table {
        w: w.clone(),
        r: r.clone(),
        pairs: pairs.clone(),
        greedy,
        fused: true,
        plain_w: seed & 1 == 0,
    };
    let mut plain = Table {
        w,
        r,
        pairs,
        greedy,
        fused: false,
        plain_w: false,
    };
    let mut a = Builder::new(problem);
    let mut b = Builder::new(problem);
    // Two constructions on each builder: the second reuses the first's buffers.
    for round in 0..2 {
        let what = format!(
            "{}, seed {seed}, round {round}, exclusion {exclusion}, greedy {greedy}",
            problem.instance.name
        );
        common::build_the_same(
            problem,
            (&mut a, &mut fused),
            (&mut b, &mut plain),
            exclusion,
            (seed, round),
            &what,
        );
    }
}

proptest! {
    #![proptest_config(config(192))]

    #[test]
    fn the_fused_pass_decides_as_the_policy_scores(
        sc in scenario(),
        seed in any::<u64>(),
        exclusion in any::<bool>(),
        greedy in any::<bool>(),
        looped in any::<bool>(),
    ) {
        same_both_ways(&sc.problem(looped), seed, exclusion, greedy);
    }
}

#[test]
fn the_fused_pass_decides_as_the_policy_scores_on_the_paper_scenarios() {
    for name in ["paper-complete-10", "paper-incomplete-15"] {
        let problem = Scenario::builtin(name).unwrap().problem().unwrap();
        for seed in 1..=4 {
            same_both_ways(&problem, seed, true, true);
            same_both_ways(&problem, seed, false, seed % 2 == 0);
        }
    }
}
