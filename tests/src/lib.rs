//! Shared generators of the cross-crate tests (the tests themselves live in `tests/tests/`).
//!
//! Everything random is built from a `u64` seed with [`SplitMix64`], so a proptest
//! strategy only draws seeds: shrinking a seed never produces an invalid scenario, and a
//! failing case is reproduced by its seed alone.
//!
//! - [`RandomScenario::from_seed`]: a small random scenario (2-7 task nodes, a connected
//!   random edge set, 1-3 UAVs, horizon 5-80) with its [`Topology`], [`Discretised`]
//!   graph and [`Instance`].
//! - [`random_walk`]: a plan whose UAVs each obey the motion rules (start, no stay,
//!   adjacent moves, no turn on a virtual node), independently of each other, so (2) and
//!   (3) may be broken.
//! - Strategies: [`scenario`], [`scenario_and_walk`]; the shared [`config`].

use std::fmt;

use omaco_graph::{Discretised, EdgeInput, Node, Topology};
use omaco_model::{
    CostSettings, HorizonMode, Instance, Plan, Problem, Reading, Scenario, SolverTable,
};
use proptest::prelude::*;

/// The speed of every generated scenario, m/s (the paper's v).
pub const SPEED: f64 = 8.0;

/// A small deterministic RNG (splitmix64), good enough for test data.
#[derive(Debug, Clone)]
pub struct SplitMix64(u64);

impl SplitMix64 {
    pub fn new(seed: u64) -> Self {
        SplitMix64(seed)
    }

    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    /// Uniform in 0..n (n > 0).
    pub fn below(&mut self, n: usize) -> usize {
        assert!(n > 0, "below(0)");
        (self.next_u64() % n as u64) as usize
    }

    /// Uniform in lo..=hi.
    pub fn between(&mut self, lo: usize, hi: usize) -> usize {
        lo + self.below(hi - lo + 1)
    }

    /// Uniform in [0, 1).
    pub fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }

    /// True with probability `p`.
    pub fn chance(&mut self, p: f64) -> bool {
        self.unit() < p
    }

    /// A uniformly chosen element.
    pub fn pick<'a, T>(&mut self, items: &'a [T]) -> &'a T {
        &items[self.below(items.len())]
    }

    /// Fisher-Yates shuffle.
    pub fn shuffle<T>(&mut self, items: &mut [T]) {
        for i in (1..items.len()).rev() {
            let j = self.below(i + 1);
            items.swap(i, j);
        }
    }
}

/// A small random scenario with everything the model needs.
#[derive(Clone)]
pub struct RandomScenario {
    pub seed: u64,
    pub topology: Topology,
    pub graph: Discretised,
    pub instance: Instance,
    /// δ, metres (an integer or not, at random).
    pub segment_length: f64,
    /// Whether all UAVs share one start (a base).
    pub shared_start: bool,
}

impl fmt::Debug for RandomScenario {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let i = &self.instance;
        let edges: Vec<(usize, usize, u32)> = self
            .graph
            .edges()
            .iter()
            .map(|e| (e.a as usize, e.b as usize, e.segments))
            .collect();
        f.debug_struct("RandomScenario")
            .field("seed", &self.seed)
            .field("tasks", &i.task_count)
            .field("nodes", &i.node_count())
            .field("edges(a,b,segments)", &edges)
            .field("delta", &self.segment_length)
            .field("c", &i.step_seconds)
            .field("periods", &i.periods)
            .field("starts", &i.starts)
            .field("horizon", &i.horizon)
            .field("cost", &i.cost)
            .finish()
    }
}

/// Labels with characters that JSON must escape, to exercise the plan file.
const LABEL_STEMS: [&str; 6] = ["t", "site \"q\"", "ü-nord", "a\\b", "tab\t", "日本"];

impl RandomScenario {
    /// The scenario of a seed:
    /// 2-7 task nodes at distinct integer positions in a 0..400 m box; a random spanning
    /// tree plus random extra edges; δ in 40..120 m (half the time an integer, so that c is
    /// dyadic, half the time not); v = 8 m/s, c = δ / v; 1-3 UAVs on distinct task nodes or
    /// on a shared start with at least as many edges as UAVs; periods 20..400 s (integers
    /// or not); horizon 5..80; weight in (0, 1); reading at random.
    pub fn from_seed(seed: u64) -> Self {
        let mut rng = SplitMix64::new(seed);
        let n = rng.between(2, 7);
        let mut taken = std::collections::HashSet::new();
        let mut nodes = Vec::with_capacity(n);
        while nodes.len() < n {
            let (x, y) = (rng.below(400) as i64, rng.below(400) as i64);
            if taken.insert((x, y)) {
                let i = nodes.len();
                let stem = if rng.chance(0.3) {
                    *rng.pick(&LABEL_STEMS)
                } else {
                    "t"
                };
                nodes.push(Node {
                    id: format!("{stem}{i}"),
                    x: x as f64,
                    y: y as f64,
                });
            }
        }
        // A random spanning tree over a random order, then extra edges.
        let mut order: Vec<usize> = (0..n).collect();
        rng.shuffle(&mut order);
        let mut pairs = std::collections::BTreeSet::new();
        for t in 1..n {
            let a = order[t];
            let b = order[rng.below(t)];
            pairs.insert((a.min(b), a.max(b)));
        }
        let extra = *rng.pick(&[0.0, 0.25, 0.5, 1.0]);
        for a in 0..n {
            for b in a + 1..n {
                if rng.chance(extra) {
                    pairs.insert((a, b));
                }
            }
        }
        let mut edges: Vec<EdgeInput> = pairs
            .into_iter()
            .map(|(a, b)| EdgeInput { a, b, length: None })
            .collect();
        rng.shuffle(&mut edges);
        for e in &mut edges {
            if rng.chance(0.5) {
                std::mem::swap(&mut e.a, &mut e.b);
            }
        }
        let topology = Topology::new(nodes, &edges).expect("generated topology is valid");

        let segment_length = if rng.chance(0.5) {
            rng.between(40, 120) as f64
        } else {
            40.0 + 80.0 * rng.unit()
        };
        let graph = Discretised::new(&topology, segment_length).expect("δ is positive");
        let step_seconds = segment_length / SPEED;

        let m = rng.between(1, 3);
        let base_candidates: Vec<usize> = (0..n).filter(|&i| topology.degree(i) >= m).collect();
        let shared_start = (m > n || rng.chance(0.3)) && !base_candidates.is_empty();
        let starts: Vec<u32> = if shared_start {
            vec![*rng.pick(&base_candidates) as u32; m]
        } else {
            let mut all: Vec<u32> = (0..n as u32).collect();
            rng.shuffle(&mut all);
            all.truncate(m.min(n));
            all
        };

        let periods: Vec<f64> = (0..n)
            .map(|_| {
                if rng.chance(0.5) {
                    rng.between(20, 400) as f64
                } else {
                    20.0 + 380.0 * rng.unit()
                }
            })
            .collect();
        let horizon = rng.between(5, 80);
        // (0, 1): never exactly 0.
        let weight = (rng.unit() + f64::EPSILON).min(1.0 - f64::EPSILON);
        let reading = if rng.chance(0.5) {
            Reading::Paper
        } else {
            Reading::WithTail
        };
        let labels = topology.nodes().iter().map(|v| v.id.clone()).collect();
        let instance = Instance::from_discretised(
            &format!("random-{seed:016x}"),
            &graph,
            labels,
            periods,
            step_seconds,
            horizon,
            starts,
            CostSettings {
                weight,
                reading,
                ..CostSettings::default()
            },
        );
        RandomScenario {
            seed,
            topology,
            graph,
            instance,
            segment_length,
            shared_start,
        }
    }

    /// The scenario as a planner takes it, its horizon once or (`looped`) as a loop.
    pub fn problem(&self, looped: bool) -> Problem {
        let mut instance = self.instance.clone();
        if looped {
            instance.cost.mode = HorizonMode::Loop;
        }
        let scenario = Scenario {
            name: instance.name.clone(),
            topology: self.topology.clone(),
            complete: false,
            periods: instance.periods.clone(),
            segment_length: self.segment_length,
            speed: self.segment_length / instance.step_seconds,
            starts: instance.starts.iter().map(|&s| s as usize).collect(),
            shared_start: self.shared_start,
            steps: instance.horizon,
            cost: instance.cost,
            solver: SolverTable::default(),
        };
        Problem {
            scenario,
            graph: self.graph.clone(),
            instance,
        }
    }

    /// The instance under another reading of J1.
    pub fn instance_with(&self, reading: Reading) -> Instance {
        with_reading(&self.instance, reading)
    }
}

/// A copy of `instance` with another reading of J1.
pub fn with_reading(instance: &Instance, reading: Reading) -> Instance {
    let mut i = instance.clone();
    i.cost.reading = reading;
    i
}

/// A random plan that obeys the motion rules for every UAV on its own: each starts at its
/// start, picks a random incident edge at every task node (mostly not the edge it just
/// flew, when there is another), and flies all of that edge's segments; K positions each.
/// UAVs ignore each other, so (2) and (3) may be broken.
pub fn random_walk(scenario: &RandomScenario, seed: u64) -> Plan {
    let mut rng = SplitMix64::new(seed ^ 0x5eed_0fa1_7e57_0001);
    let graph = &scenario.graph;
    let k = scenario.instance.horizon;
    let paths = scenario
        .instance
        .starts
        .iter()
        .map(|&start| {
            let mut path = Vec::with_capacity(k);
            path.push(start);
            let mut at = start;
            let mut last_edge: Option<u32> = None;
            while path.len() < k {
                let arcs = graph.arcs(at);
                let mut arc = *rng.pick(arcs);
                if arcs.len() > 1 && Some(arc.edge) == last_edge && rng.chance(0.8) {
                    let others: Vec<_> =
                        arcs.iter().filter(|a| Some(a.edge) != last_edge).collect();
                    arc = **rng.pick(&others);
                }
                let edge = graph.edge(arc.edge);
                for offset in 1..=edge.segments {
                    if path.len() == k {
                        break;
                    }
                    path.push(edge.node_at(at, offset));
                }
                at = arc.to;
                last_edge = Some(arc.edge);
            }
            path
        })
        .collect();
    Plan::new(paths)
}

/// The proptest configuration of the tests: `cases` cases (`PROPTEST_CASES` overrides
/// it), no regression files written into the source tree (a failing case prints its seeds,
/// which reproduce it).
pub fn config(cases: u32) -> ProptestConfig {
    ProptestConfig {
        cases,
        failure_persistence: None,
        // Mutation tests skip cases without the feature they mutate (a virtual node, two
        // UAVs); allow that at any case count.
        max_global_rejects: 1_000_000,
        ..ProptestConfig::default()
    }
}

/// Strategy: a random small scenario from a random seed.
pub fn scenario() -> impl Strategy<Value = RandomScenario> {
    any::<u64>().prop_map(RandomScenario::from_seed)
}

/// Strategy: a random scenario and a random walk on it.
pub fn scenario_and_walk() -> impl Strategy<Value = (RandomScenario, Plan)> {
    (any::<u64>(), any::<u64>()).prop_map(|(s, w)| {
        let sc = RandomScenario::from_seed(s);
        let plan = random_walk(&sc, w);
        (sc, plan)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn seeds_are_reproducible_and_varied() {
        let a = RandomScenario::from_seed(42);
        let b = RandomScenario::from_seed(42);
        assert_eq!(format!("{a:?}"), format!("{b:?}"));
        assert_eq!(random_walk(&a, 1), random_walk(&b, 1));
        let mut shared = 0;
        let mut virtuals = 0;
        let mut multi = 0;
        for seed in 0..300 {
            let s = RandomScenario::from_seed(seed);
            let i = &s.instance;
            assert!((2..=7).contains(&i.task_count));
            assert!((5..=80).contains(&i.horizon));
            assert!((1..=3).contains(&i.uav_count()));
            assert!(i.cost.weight > 0.0 && i.cost.weight < 1.0);
            if s.shared_start {
                shared += 1;
                assert!(s.topology.degree(i.starts[0] as usize) >= i.uav_count());
            } else {
                let mut st = i.starts.clone();
                st.sort_unstable();
                st.dedup();
                assert_eq!(st.len(), i.uav_count());
            }
            virtuals += usize::from(i.node_count() > i.task_count);
            multi += usize::from(i.uav_count() > 1);
            let plan = random_walk(&s, seed);
            assert!(plan.paths.iter().all(|p| p.len() == i.horizon));
        }
        assert!(
            shared > 20 && virtuals > 200 && multi > 100,
            "{shared} {virtuals} {multi}"
        );
    }
}
