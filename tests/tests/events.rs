//! The builder's event loop takes the arrivals in step order, and the UAVs of one step in
//! index order, either by scanning every UAV's arrival (small fleets) or off a calendar
//! (fleets of `CALENDAR_FROM_UAVS` and more). Both must give the very same construction:
//! the same log, counts, costs to the bit and paths, on random scenarios (cold or from a
//! flown state with UAVs inside edges, once or as a loop, with and without the lock) and
//! on a site whose fleet and edges are long enough for the calendar's ring to span several
//! words.

use omaco_graph::Arc;
use omaco_model::{Problem, Scenario};
use omaco_solver::replan;
use omaco_solver::rules::{Builder, CALENDAR_FROM_UAVS, Decision, Linear, Policy};
use omaco_tests::{SplitMix64, config, scenario, scenario_and_walk};
use proptest::prelude::*;

mod common;

/// Scores `w (f + r)` per arc, through the builder's fused pass (`linear`) or, unfused,
/// through `score` (the general decision).
struct Weights {
    pairs: Vec<[f64; 2]>,
    fused: bool,
}

impl Weights {
    fn new(arcs: usize, seed: u64, fused: bool) -> Self {
        let mut g = SplitMix64::new(seed);
        let pairs = (0..arcs)
            .map(|_| [0.01 + 10.0 * g.unit(), 100.0 * g.unit()])
            .collect();
        Weights { pairs, fused }
    }
}

impl Policy for Weights {
    fn score(&mut self, d: &Decision<'_>, arc_index: usize, arc: &Arc) -> f64 {
        let [w, r] = self.pairs[arc_index];
        w * (d.waiting(arc.to) + r)
    }

    fn linear(&self, _uav: usize, base: usize, len: usize) -> Option<Linear<'_>> {
        self.fused
            .then(|| Linear::PairWr(&self.pairs[base..base + len]))
    }
}

/// Builds twice on each builder, one reading the calendar and one scanning, from the same
/// streams, with the fused and the unfused policy; panics on the first difference. Returns
/// the decisions of the last build.
fn same_both_ways(problem: &Problem, seed: u64, exclusion: bool) -> usize {
    let mut calendar = Builder::new(problem);
    let mut scan = Builder::new(problem);
    calendar.set_event_calendar(true);
    scan.set_event_calendar(false);
    let arcs = problem.graph.arc_count();
    for fused in [true, false] {
        let (mut pa, mut pb) = (
            Weights::new(arcs, seed, fused),
            Weights::new(arcs, seed, fused),
        );
        // Two constructions on each builder: the second reuses the first's calendar.
        for round in 0..2 {
            let what = format!(
                "{}, seed {seed}, round {round}, exclusion {exclusion}, fused {fused}",
                problem.instance.name
            );
            common::build_the_same(
                problem,
                (&mut calendar, &mut pa),
                (&mut scan, &mut pb),
                exclusion,
                (seed, round),
                &what,
            );
        }
    }
    calendar.stats().decisions
}

proptest! {
    #![proptest_config(config(160))]

    #[test]
    fn the_calendar_takes_the_events_the_scan_takes(
        sc in scenario(),
        seed in any::<u64>(),
        exclusion in any::<bool>(),
        looped in any::<bool>(),
    ) {
        same_both_ways(&sc.problem(looped), seed, exclusion);
    }

    /// From a flown state: the rest of a random walk after a random step, where UAVs may
    /// stand inside an edge (their first arrival is then before the end of a flight).
    #[test]
    fn the_calendar_takes_the_events_the_scan_takes_from_a_flown_state(
        (sc, plan) in scenario_and_walk(),
        at in any::<u64>(),
        seed in any::<u64>(),
        exclusion in any::<bool>(),
    ) {
        let problem = sc.problem(false);
        let k = problem.instance.horizon;
        let at = 2 + (at as usize) % (k - 2).max(1);
        let (_, rest, _) = replan::split(&problem, &plan, at.min(k), k + 20, &[])
            .expect("a walk splits at any step");
        prop_assert!(rest.instance.state.is_some());
        same_both_ways(&rest, seed, exclusion);
    }
}

/// A grid of 12 x 10 task nodes 200 m apart (5 segments an edge), two diagonals across it
/// of over 64 segments, and `uavs` UAVs: a calendar ring of 128 steps in two words of
/// steps, two words of UAVs a step, and a horizon that wraps the ring.
fn long_site(uavs: usize) -> Problem {
    let (cols, rows) = (12, 10);
    let id = |c: usize, r: usize| r * cols + c + 1;
    let mut text = String::from(
        "name = \"calendar-grid\"\n[world]\nsegment_length = 40.0\nspeed = 8.0\n\
         [horizon]\nsteps = 700\n[cost]\nweight = 0.6\nreading = \"paper\"\n[fleet]\n",
    );
    let starts: Vec<String> = (0..uavs)
        .map(|m| format!("\"{}\"", (m * 7) % (cols * rows) + 1))
        .collect();
    text += &format!(
        "uavs = {uavs}\nstarts = [{}]\n[graph]\nedges = [\n",
        starts.join(", ")
    );
    for r in 0..rows {
        for c in 0..cols {
            if c + 1 < cols {
                text += &format!("{{ a = \"{}\", b = \"{}\" }},\n", id(c, r), id(c + 1, r));
            }
            if r + 1 < rows {
                text += &format!("{{ a = \"{}\", b = \"{}\" }},\n", id(c, r), id(c, r + 1));
            }
        }
    }
    let (far_c, far_r) = (cols - 1, rows - 1);
    text += &format!(
        "{{ a = \"{}\", b = \"{}\" }},\n",
        id(0, 0),
        id(far_c, far_r)
    );
    text += &format!(
        "{{ a = \"{}\", b = \"{}\" }},\n]\n",
        id(far_c, 0),
        id(0, far_r)
    );
    for r in 0..rows {
        for c in 0..cols {
            text += &format!(
                "[[nodes]]\nid = \"{}\"\nx = {}.0\ny = {}.0\nperiod = {}.0\n",
                id(c, r),
                200 * c,
                200 * r,
                900 + 100 * ((c + r) % 5)
            );
        }
    }
    Scenario::from_toml_str(&text, "calendar-grid.toml")
        .expect("a valid scenario")
        .problem()
        .expect("a valid problem")
}

#[test]
fn the_calendar_takes_the_events_the_scan_takes_on_a_long_site() {
    let problem = long_site(70);
    let longest = problem.graph.edges().iter().map(|e| e.segments).max();
    assert!(
        longest > Some(64),
        "the diagonals need a ring over 64 steps"
    );
    assert!(
        Builder::new(&problem).event_calendar(),
        "{CALENDAR_FROM_UAVS} UAVs and more read the calendar"
    );
    for seed in 1..=3 {
        for exclusion in [true, false] {
            let decisions = same_both_ways(&problem, seed, exclusion);
            assert!(decisions > 70 * 20, "seed {seed}: {decisions} decisions");
        }
    }
    let mut looped = problem.clone();
    looped.instance.cost.mode = omaco_model::HorizonMode::Loop;
    same_both_ways(&looped, 4, true);
    // A small fleet scans by default.
    assert!(!Builder::new(&long_site(CALENDAR_FROM_UAVS - 1)).event_calendar());
}
