//! How much work and memory a planner run will take, estimated before it starts, so that a
//! run a laptop cannot finish in minutes is refused up front rather than left running (or
//! aborted by the allocator hours later).
//!
//! The estimate is a pure function of the problem's sizes (K, M, |V'|, edges, arcs, the
//! degrees of the task nodes) and the planner's recorded parameters (`ants` × `iterations`,
//! or `rollouts`; the pheromone `layout`). It is meant to be right within a small factor,
//! not exact: the limits it is compared with are an order of magnitude away from the runs
//! people do.
//!
//! Model of one construction (one ant, or one rollout):
//! - every UAV step costs [`NS_PER_UAV_STEP`] (moving, evaluating the visits);
//! - a UAV decides at every arrival at a task node, about K·M / s̄ times, s̄ the mean
//!   number of segments of an edge;
//! - a decision scores the arcs of its node, on average Σd² / Σd of them (a walk stands on
//!   a node about as often as its degree d), [`NS_PER_CANDIDATE`] each;
//! - a candidate that enters a dead-end corridor is checked against every other UAV (the
//!   look-ahead: no entry while another is inside), [`NS_PER_DEAD_END_UAV`] per UAV; on
//!   average Σ d·e / Σd such candidates, e the dead-end arcs of a node.
//!
//! Planners that build a dense table over the N task nodes once per run (`cyclic`'s
//! all-pairs shortest paths by Floyd–Warshall, `markov`'s eigendecompositions; `omaco-ls`
//! through its `cyclic` seed) add N³ [`NS_PER_DENSE_CUBE`] and N² [`BYTES_PER_DENSE_SQUARE`].
//!
//! Planners that fly `cyclic`'s walk (`cyclic` itself, `omaco-ls` through its plain and
//! rocking walk seeds) also search the ways onto the walk, layer by layer over the steps
//! (`cyclic`'s timed entry search): once per UAV at the start, up to the steps in which
//! every phase has a way (about [`ENTRY_LAYERS_PER_DIAMETER`] times √N · s̄, at most one
//! round S ≈ [`WALK_STEPS_PER_NODE`] · N · s̄), and at each re-join (a share
//! [`REJOINS_PER_DECISION`] of the decisions of each walk construction), up to S / M steps;
//! a layer costs at most [`NS_PER_ENTRY_NODE`] per task node.
//!
//! A colony iteration also refreshes τ^α η^β over every layer: [`NS_PER_LAYER_ARC`] per
//! arc and layer. Memory: the pheromone (per-UAV layers hold M × (3 × edges + arcs) f64s —
//! what aborted a 300 × 300 grid with 1,000 UAVs), one builder per parallel slot (its M × K
//! path and per-node tables), the best plan, and the plan file written afterwards.
//!
//! Calibration (the debug-profile build the tests use — workspace crates at opt-level 1,
//! dependencies at 2 — on one core of the shared, busy 2-core development machine,
//! December 2026; measured, then estimated, for single-thread runs at K = 500): `omaco`
//! with 15 ants × 10 iterations on `paper-complete-10` 0.03 s (0.024 s), a 30 × 30 grid
//! with 30 UAVs 0.5-0.7 s (0.45 s), a 15 × 15 grid with 5 UAVs 0.07-0.16 s (0.07 s), a
//! 200-leaf star with 20 UAVs 9-10 s (13 s); 1 ant × 1 iteration on a 1,000-leaf star with
//! 100 UAVs 10 s (8.8 s); `random` × 100 rollouts on the 30 × 30 grid 0.4 s (0.3 s). So
//! within a factor of 2 or 3; a release build is faster, so the estimate errs on the
//! safe side.

use omaco_model::Problem;
use serde_json::{Map, Value};

/// Nanoseconds per UAV and step of one construction.
pub const NS_PER_UAV_STEP: f64 = 80.0;
/// Nanoseconds per candidate arc of a decision.
pub const NS_PER_CANDIDATE: f64 = 60.0;
/// Nanoseconds per dead-end candidate of a decision and per UAV it is checked against.
pub const NS_PER_DEAD_END_UAV: f64 = 10.0;
/// Nanoseconds per arc and pheromone layer of a colony iteration (refresh and deposit).
pub const NS_PER_LAYER_ARC: f64 = 6.0;

/// Nanoseconds per task node and step of `cyclic`'s timed entry search (the node's arcs
/// and the walk positions on it; calibrated on a 1,000-node geometric site, release).
pub const NS_PER_ENTRY_NODE: f64 = 1.0;
/// Steps of one round of `cyclic`'s walk per task node and mean segments of an edge (a
/// 1,000-node geometric site: 14,131 steps at s̄ 4.7, about 3).
pub const WALK_STEPS_PER_NODE: f64 = 3.0;
/// The steps of the start's entry search, per √N · s̄ (the site's diameter, about): 800
/// steps on the 1,000-node geometric site, where √N · s̄ = 149.
pub const ENTRY_LAYERS_PER_DIAMETER: f64 = 6.0;
/// Re-joins (a refused arc: a new entry search) per decision of a walk construction
/// (about 1,500 of 530,000 decisions on the 1,000-node site; counted with a margin).
pub const REJOINS_PER_DECISION: f64 = 0.005;

/// Default limit on the estimated wall time, seconds (ten minutes).
pub const DEFAULT_MAX_SECONDS: f64 = 600.0;
/// Default limit on the estimated peak memory, bytes (4 GiB).
pub const DEFAULT_MAX_BYTES: f64 = 4.0 * 1024.0 * 1024.0 * 1024.0;

/// Nanoseconds per N³ of the dense tables over the N task nodes that some planners build
/// once per run: `cyclic`'s Floyd–Warshall (one min-plus step per unit), `markov`'s
/// eigendecompositions (several, for its bisection on the time weighting).
pub const NS_PER_DENSE_CUBE: f64 = 2.0;
/// Bytes per N² of those tables at their peak (16 for the all-pairs (steps, length)
/// table; the eigendecomposition holds a few N × N f64 matrices).
pub const BYTES_PER_DENSE_SQUARE: f64 = 32.0;

/// Planners that build a dense N × N table over the task nodes (an N = 90,000 grid asked
/// 130 GB of `cyclic` before it was counted here).
const DENSE_PLANNERS: [&str; 3] = ["cyclic", "markov", "markov-rate"];

/// Rollouts of the non-colony planners run this many at a time (`planners::run_rollouts`).
const ROLLOUT_SLOTS: f64 = 32.0;

/// The sizes a run's cost depends on, all as f64 so that absurd inputs (10¹² rollouts)
/// never overflow.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Work {
    /// K.
    pub horizon: f64,
    /// M.
    pub uavs: f64,
    /// |V'|.
    pub nodes: f64,
    pub edges: f64,
    pub arcs: f64,
    /// Mean segments per edge (steps between two decisions of a UAV).
    pub mean_segments: f64,
    /// Mean number of candidates of a decision, Σd² / Σd over the task nodes.
    pub candidates: f64,
    /// Mean number of those that enter a dead end (a task node of degree 1), Σd·e / Σd.
    pub dead_ends: f64,
    /// Constructions in all: ants × iterations, or rollouts.
    pub constructions: f64,
    /// Colony iterations (0 for rollout planners).
    pub iterations: f64,
    /// Builders held at once (ants, or up to 32 rollouts).
    pub slots: f64,
    /// Pheromone layers (M per-UAV, 1 shared, 0 without pheromone).
    pub layers: f64,
    /// N when the run builds a dense N × N table over the task nodes (the planner, or
    /// one of the planners it seeds from, is one of `cyclic`, `markov`, `markov-rate`),
    /// else 0.
    pub dense: f64,
    /// Runs (a comparison's seeds): the dense table is built once per run.
    pub runs: f64,
    /// N when the run flies `cyclic`'s walk (`cyclic`, or `omaco-ls` through its walk
    /// seeds), else 0.
    pub walk_nodes: f64,
    /// Constructions of each run that fly the walk (their re-joins search entries).
    pub walks: f64,
}

impl Work {
    /// The work of the planner `name` (by its recorded parameters) on `problem`, run once.
    pub fn of(problem: &Problem, name: &str, params: &Map<String, Value>) -> Work {
        let g = &problem.graph;
        let inst = &problem.instance;
        let num = |key: &str| params.get(key).and_then(Value::as_f64);
        let uavs = inst.uav_count() as f64;
        let (constructions, iterations, slots, layers) = match (num("ants"), num("iterations")) {
            (Some(ants), Some(iterations)) => {
                let layers = match params.get("layout").and_then(Value::as_str) {
                    Some("shared") => 1.0,
                    _ => uavs,
                };
                (ants * iterations, iterations, ants, layers)
            }
            // omaco-ls: `effort` constructions in rounds of `batch` (its colony part uses a
            // shared layer).
            _ if num("effort").is_some() => {
                let e = num("effort").unwrap_or(1.0);
                let batch = num("batch").unwrap_or(16.0).max(1.0);
                (e, e / batch, batch.min(e), 1.0)
            }
            _ => {
                let r = num("rollouts").unwrap_or(1.0);
                (r, 0.0, r.min(ROLLOUT_SLOTS), 0.0)
            }
        };
        let seeds = params.get("seeds").and_then(Value::as_array);
        let seeded = |names: &[&str]| {
            seeds.is_some_and(|s| {
                s.iter()
                    .any(|n| n.as_str().is_some_and(|n| names.contains(&n)))
            })
        };
        let dense = DENSE_PLANNERS.contains(&name) || seeded(&DENSE_PLANNERS);
        // `cyclic` flies its walk in every rollout; `omaco-ls` flies the plain walk and
        // its six rocking walks once each (`ls::ROCKING`).
        let walks = if name == "cyclic" {
            constructions
        } else if seeded(&["cyclic"]) {
            7.0
        } else {
            0.0
        };
        let edges = g.edges();
        let segments: f64 = edges.iter().map(|e| f64::from(e.segments)).sum();
        let (mut sum_d, mut sum_d2, mut sum_de) = (0.0, 0.0, 0.0);
        for i in 0..g.task_count() as u32 {
            let arcs = g.arcs(i);
            let d = arcs.len() as f64;
            let e = arcs.iter().filter(|a| g.arcs(a.to).len() == 1).count() as f64;
            sum_d += d;
            sum_d2 += d * d;
            sum_de += d * e;
        }
        Work {
            horizon: inst.horizon as f64,
            uavs,
            nodes: g.node_count() as f64,
            edges: edges.len() as f64,
            arcs: g.arc_count() as f64,
            mean_segments: if edges.is_empty() {
                1.0
            } else {
                (segments / edges.len() as f64).max(1.0)
            },
            candidates: if sum_d > 0.0 { sum_d2 / sum_d } else { 0.0 },
            dead_ends: if sum_d > 0.0 { sum_de / sum_d } else { 0.0 },
            constructions,
            iterations,
            slots,
            layers,
            dense: if dense { g.task_count() as f64 } else { 0.0 },
            runs: 1.0,
            walk_nodes: if walks > 0.0 {
                g.task_count() as f64
            } else {
                0.0
            },
            walks,
        }
    }

    /// This work done `runs` times (the seeds of a comparison), each run alone.
    pub fn times(self, runs: f64) -> Work {
        Work {
            constructions: self.constructions * runs,
            iterations: self.iterations * runs,
            runs: self.runs * runs,
            ..self
        }
    }
}

/// Estimated cost of a run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Estimate {
    /// CPU seconds on one core.
    pub cpu_seconds: f64,
    /// Units of work that can run at once (ants, rollouts in a chunk, runs).
    pub parallel: f64,
    /// Peak bytes held at once.
    pub bytes: f64,
}

impl Estimate {
    /// Wall seconds on `threads` threads (no better than the parallel width allows).
    pub fn seconds(&self, threads: usize) -> f64 {
        self.cpu_seconds / (threads.max(1) as f64).min(self.parallel.max(1.0))
    }

    /// Why this run is over `limits` on `threads` threads, in words, or `None`.
    pub fn over(&self, limits: &Limits, threads: usize) -> Option<String> {
        let secs = self.seconds(threads);
        let mut why = Vec::new();
        // NaN counts as over: an estimate that cannot be computed is not a small one.
        if secs.is_nan() || secs > limits.seconds {
            why.push(format!(
                "about {} of computing on {threads} thread(s) (limit {})",
                duration(secs),
                duration(limits.seconds)
            ));
        }
        if self.bytes.is_nan() || self.bytes > limits.bytes {
            why.push(format!(
                "about {} of memory (limit {})",
                bytes(self.bytes),
                bytes(limits.bytes)
            ));
        }
        (!why.is_empty()).then(|| why.join(" and "))
    }
}

/// The most a run may be estimated to take before it is refused.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Limits {
    pub seconds: f64,
    pub bytes: f64,
}

impl Default for Limits {
    fn default() -> Self {
        Limits {
            seconds: DEFAULT_MAX_SECONDS,
            bytes: DEFAULT_MAX_BYTES,
        }
    }
}

/// The estimate of `work` (see the module docs for the model).
pub fn estimate(work: &Work) -> Estimate {
    let w = work;
    let steps = w.horizon * w.uavs;
    let decisions = steps / w.mean_segments;
    let per_decision = w.candidates * NS_PER_CANDIDATE + w.dead_ends * w.uavs * NS_PER_DEAD_END_UAV;
    let construction_ns = steps * NS_PER_UAV_STEP + decisions * per_decision;
    let iteration_ns = w.layers * w.arcs * NS_PER_LAYER_ARC;
    let dense_ns = w.runs * w.dense.powi(3) * NS_PER_DENSE_CUBE;
    let cpu_seconds = (w.constructions * construction_ns
        + w.iterations * iteration_ns
        + dense_ns
        + w.runs * entry_ns(w))
        * 1e-9;

    // A builder: its M × K path (u32), per-UAV and per-node tables.
    let builder = 4.0 * steps + 64.0 * w.uavs + 48.0 * w.nodes + 16.0 * w.edges;
    // Pheromone τ, τ^α and stamps per edge and layer, weights with R_j's offset per arc
    // and layer, plus η^β and the arc's edge once.
    let pheromone = 24.0 * w.layers * w.edges + 16.0 * w.layers * w.arcs + 12.0 * w.arcs;
    // The best plan, the returned plan, and the plan file's text (pretty JSON, about 16
    // bytes an entry) with its parsed value while it is written.
    let plan = 4.0 * steps * 2.0 + 16.0 * steps + 8.0 * steps;
    // The problem itself: positions, adjacency, arcs; twice, as a colony plans a large
    // site on a renumbered copy (`crate::locality`).
    let problem = 2.0 * (40.0 * w.nodes + 48.0 * w.arcs + 32.0 * w.edges);
    let dense = BYTES_PER_DENSE_SQUARE * w.dense * w.dense;
    let bytes = w.slots * builder + pheromone + plan + problem + dense;
    Estimate {
        cpu_seconds,
        parallel: w.slots.max(1.0),
        bytes,
    }
}

/// Nanoseconds of `cyclic`'s entry searches in one run (module docs).
fn entry_ns(w: &Work) -> f64 {
    let n = w.walk_nodes;
    if n == 0.0 {
        return 0.0;
    }
    let round = WALK_STEPS_PER_NODE * n * w.mean_segments;
    let start = round.min(ENTRY_LAYERS_PER_DIAMETER * n.sqrt() * w.mean_segments);
    let rejoin = round / w.uavs.max(1.0);
    let decisions = w.horizon * w.uavs / w.mean_segments;
    let layers = w.uavs * start + w.walks * REJOINS_PER_DECISION * decisions * rejoin;
    layers * n * NS_PER_ENTRY_NODE
}

/// Seconds in the largest unit that reads well: `40 s`, `12 min`, `3.5 h`, `2e9 years`.
pub fn duration(secs: f64) -> String {
    if !secs.is_finite() {
        return "forever".into();
    }
    if secs < 60.0 {
        format!("{secs:.0} s")
    } else if secs < 3600.0 {
        format!("{:.0} min", secs / 60.0)
    } else if secs < 86400.0 * 2.0 {
        format!("{:.1} h", secs / 3600.0)
    } else if secs < 86400.0 * 365.0 {
        format!("{:.0} days", secs / 86400.0)
    } else {
        let years = secs / (86400.0 * 365.0);
        if years < 1e4 {
            format!("{years:.0} years")
        } else {
            format!("{years:.1e} years")
        }
    }
}

/// Bytes in binary units: `512 MiB`, `2.7 GiB`, `3.1e6 TiB`.
pub use omaco_graph::input::size_approx as bytes;

#[cfg(test)]
mod tests {
    use super::*;

    fn work() -> Work {
        // The paper's complete 10-node case: K = 500, M = 3, 45 edges of ~4 segments.
        Work {
            horizon: 500.0,
            uavs: 3.0,
            nodes: 10.0 + 45.0 * 3.0,
            edges: 45.0,
            arcs: 90.0,
            mean_segments: 4.0,
            candidates: 9.0,
            dead_ends: 0.0,
            constructions: 15.0 * 200.0,
            iterations: 200.0,
            slots: 15.0,
            layers: 3.0,
            dense: 0.0,
            runs: 1.0,
            walk_nodes: 0.0,
            walks: 0.0,
        }
    }

    #[test]
    fn the_paper_case_is_well_within_the_limits() {
        let e = estimate(&work());
        assert!(e.cpu_seconds < 10.0, "{e:?}");
        assert!(e.bytes < 64e6, "{e:?}");
        assert_eq!(e.over(&Limits::default(), 1), None);
    }

    #[test]
    fn work_grows_with_every_size() {
        let base = estimate(&work());
        let bigger = [
            Work {
                horizon: 5000.0,
                ..work()
            },
            Work {
                uavs: 30.0,
                ..work()
            },
            Work {
                constructions: 15.0 * 2000.0,
                iterations: 2000.0,
                ..work()
            },
            Work {
                candidates: 90.0,
                ..work()
            },
            Work {
                dead_ends: 10.0,
                uavs: 30.0,
                ..work()
            },
        ];
        for w in bigger {
            let e = estimate(&w);
            assert!(e.cpu_seconds > 5.0 * base.cpu_seconds, "{w:?}: {e:?}");
        }
        let layered = estimate(&Work {
            layers: 3000.0,
            arcs: 1e6,
            edges: 5e5,
            ..work()
        });
        assert!(layered.bytes > 100.0 * base.bytes);
    }

    #[test]
    fn absurd_effort_is_refused_and_says_why() {
        // --rollouts 10^12: finite, astronomically over, and parallel threads don't save it.
        let e = estimate(&Work {
            constructions: 1e12,
            iterations: 0.0,
            slots: 32.0,
            layers: 0.0,
            ..work()
        });
        assert!(e.cpu_seconds.is_finite());
        let why = e.over(&Limits::default(), 16).expect("over the limit");
        assert!(why.contains("of computing on 16 thread(s)"), "{why}");
        // Per-UAV pheromone for 1,000 UAVs on a 300 × 300 grid (~180,000 edges).
        let e = estimate(&Work {
            uavs: 1000.0,
            layers: 1000.0,
            edges: 179_400.0,
            arcs: 358_800.0,
            ..work()
        });
        let why = e.over(&Limits::default(), 1).expect("over the limit");
        assert!(why.contains("of memory"), "{why}");
        assert!(e.bytes > 2.87e9, "{e:?}");
    }

    #[test]
    fn dense_tables_count_with_the_cube_and_the_square_of_the_task_nodes() {
        // The paper case's 10 task nodes: nothing to speak of.
        let small = estimate(&Work {
            dense: 10.0,
            ..work()
        });
        assert!(small.cpu_seconds < estimate(&work()).cpu_seconds + 1e-3);
        // A 300 x 300 grid: 90,000 task nodes, an all-pairs table of 130 GB.
        let e = estimate(&Work {
            dense: 90_000.0,
            ..work()
        });
        let why = e.over(&Limits::default(), 16).expect("over the limit");
        assert!(
            why.contains("of computing") && why.contains("of memory"),
            "{why}"
        );
        // Runs of a comparison each build it.
        let twice = estimate(
            &Work {
                dense: 1000.0,
                ..work()
            }
            .times(2.0),
        );
        let once = estimate(&Work {
            dense: 1000.0,
            ..work()
        });
        assert!(twice.cpu_seconds > 1.9 * once.cpu_seconds);
    }

    #[test]
    fn walk_entry_searches_count_and_grow_with_the_site() {
        // omaco-ls on the 1,000-node geometric case of `docs/performance.md`: 1,000 task
        // nodes, 50 UAVs, K 50,000, s̄ 4.7, 7 walk constructions.
        let site = |n: f64, uavs: f64, horizon: f64| Work {
            horizon,
            uavs,
            nodes: n * 4.0,
            edges: 1.5 * n,
            arcs: 3.0 * n,
            mean_segments: 4.7,
            candidates: 3.3,
            dense: n,
            walk_nodes: n,
            walks: 7.0,
            constructions: 160.0,
            iterations: 10.0,
            slots: 16.0,
            layers: 1.0,
            ..work()
        };
        let w = site(1000.0, 50.0, 50_000.0);
        let entries = entry_ns(&w) * 1e-9;
        assert!(entries > 0.1 && entries < 10.0, "{entries} s");
        let e = estimate(&w);
        assert!(e.cpu_seconds > entries);
        assert_eq!(e.over(&Limits::default(), 2), None, "{e:?}");
        // Without a walk, nothing is counted.
        assert_eq!(entry_ns(&work()), 0.0);
        // Ten times the nodes and four times the UAVs: far more searching.
        assert!(entry_ns(&site(10_000.0, 200.0, 100_000.0)) > 20.0 * entry_ns(&w));
    }

    #[test]
    fn threads_help_only_as_far_as_the_parallel_width() {
        let e = estimate(&work());
        assert!((e.seconds(4) - e.cpu_seconds / 4.0).abs() < 1e-12);
        assert!((e.seconds(64) - e.cpu_seconds / 15.0).abs() < 1e-12);
        assert_eq!(e.seconds(0), e.cpu_seconds);
    }

    #[test]
    fn units_read_well() {
        assert_eq!(duration(40.0), "40 s");
        assert_eq!(duration(720.0), "12 min");
        assert_eq!(duration(3.0 * 3600.0), "3.0 h");
        assert_eq!(duration(f64::INFINITY), "forever");
        assert!(duration(1e20).ends_with("years"));
        assert_eq!(bytes(512.0), "512 B");
        assert_eq!(bytes(2.7 * 1024.0 * 1024.0 * 1024.0), "2.7 GiB");
        assert_eq!(bytes(64.0 * 1024.0 * 1024.0), "64 MiB");
    }
}
