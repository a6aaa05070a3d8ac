//! The rules of `model.md` that every planner obeys, as one construction engine.
//!
//! A [`Builder`] flies the whole fleet over the horizon. UAVs decide only when they stand
//! on a task node, pick a task neighbour, and then fly that edge's virtual nodes to its
//! other end. A [`Policy`] scores the candidates; the builder alone decides which
//! candidates are allowed:
//!
//! 1. taboo: not the node just left;
//! 2. lock (target exclusion, optional): not a node another UAV is flying to;
//! 3. feasibility: no arrival at a task node at the step another UAV arrives there, and no
//!    flight on an edge another UAV is flying in the opposite direction (or in the same
//!    direction from the same step, as UAVs leaving a shared base would);
//! 4. look-ahead at dead ends: not into a dead-end corridor (a chain of degree-2 task
//!    nodes ending at a node of degree 1) that another UAV is inside, since one of the two
//!    would have to come back head-on. A UAV entering a corridor cannot turn inside it, so
//!    its return to the corridor's mouth is known at once: it is reserved, and other UAVs
//!    treat it as an arrival.
//!
//! Conflicts that would happen only after the horizon are not conflicts.
//!
//! When nothing is allowed the taboo is dropped first, then the lock, then the dead-end
//! look-ahead; a UAV that still has no feasible move takes the least conflicting one and
//! the move is counted as forced.
//! UAVs deciding at one step decide in index order, each seeing the earlier ones' choices.
//!
//! Waiting times are never stored per step: f_{k,j} is (k - last visit of j) · c.
//! After warm-up the builder allocates nothing: all buffers live in it and are reused.

use omaco_graph::{Arc, DiscreteEdge};
use omaco_model::{Costs, Evaluator, Problem};
use prefetch_index::prefetch_index;
use rand::Rng as _;

use crate::Rng;
use crate::home::Home;

const NONE: u32 = u32::MAX;

/// Candidate flag: locked, and its conflicts not counted yet (see `Builder::settle`).
const PENDING: u8 = 16;

/// Candidate flag: a loop plan's UAV could no longer be home at step K + 1 (`crate::home`).
/// Never taken while another candidate keeps home reachable.
const AWAY: u8 = 32;

/// Candidate flag: its traffic is still to be counted (`Builder::check_listed`).
const UNCHECKED: u8 = 64;

/// How a policy's scores turn into a choice.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Selection {
    /// Probability proportional to score (roulette wheel).
    Roulette,
    /// The highest score; ties broken uniformly by the random stream.
    Max,
}

/// What a policy may know when UAV `uav` decides at task node `from`.
#[derive(Debug)]
pub struct Decision<'a> {
    pub uav: usize,
    pub from: u32,
    /// 0-based step (k - 1).
    pub step: u32,
    /// The task node the UAV came from, if any.
    pub previous: Option<u32>,
    /// Per task node: the step of its last visit (0: none since k = 1), as an exact float.
    nodes: &'a [NodeCell],
    now: f64,
    step_seconds: f64,
}

impl<'a> Decision<'a> {
    /// UAV `m` deciding at task node `from` at 0-based step `k0`.
    fn at(
        nodes: &'a [NodeCell],
        problem: &Problem,
        m: usize,
        k0: u32,
        from: u32,
        previous: Option<u32>,
    ) -> Self {
        Decision {
            uav: m,
            from,
            step: k0,
            previous,
            nodes,
            now: k0 as f64,
            step_seconds: problem.instance.step_seconds,
        }
    }

    /// The step of task node `j`'s last visit (0 when none since k = 1), as an exact
    /// float: f_{k,j} = (now - last) c.
    #[inline]
    pub fn last(&self, j: u32) -> f64 {
        self.nodes[j as usize].last
    }

    /// The current step (k - 1), as an exact float.
    #[inline]
    pub fn now(&self) -> f64 {
        self.now
    }

    /// f_{k,j}: seconds since task node `j` was last visited (or since k = 1).
    #[inline]
    pub fn waiting(&self, j: u32) -> f64 {
        (self.now - self.last(j)) * self.step_seconds
    }

    /// Step seconds c.
    #[inline]
    pub fn step_seconds(&self) -> f64 {
        self.step_seconds
    }
}

/// Scores the moves of a planner. `arc_index` indexes the flat arc list of the
/// discretised graph (`Discretised::arc_offset(from) + position`), for per-arc tables.
pub trait Policy {
    fn selection(&self) -> Selection {
        Selection::Roulette
    }

    /// A non-negative score of flying `arc` from `d.from`.
    fn score(&mut self, d: &Decision<'_>, arc_index: usize, arc: &Arc) -> f64;

    /// Scores of all `arcs` of `d.from` (their flat indices start at `base`) into `out`, in
    /// order. The default calls [`Policy::score`] per arc; a policy may do it in one tight
    /// loop, as long as the values are the same.
    fn score_all(&mut self, d: &Decision<'_>, base: usize, arcs: &[Arc], out: &mut [f64]) {
        for (l, (a, o)) in arcs.iter().zip(out.iter_mut()).enumerate() {
            *o = self.score(d, base + l, a);
        }
    }

    /// Scores of the arcs at positions `locals` (increasing) of `arcs` into `out`, one per
    /// local, with the very values [`Policy::score_all`] gives them; returns false when the
    /// policy cannot score a subset (the default), and the builder then scores every arc. A
    /// policy whose scores have no side effect may say yes: the builder scores only the
    /// candidates it may take, and all of them only when it must rank every one.
    fn score_some(
        &mut self,
        _d: &Decision<'_>,
        _base: usize,
        _arcs: &[Arc],
        _locals: &[u32],
        _out: &mut [f64],
    ) -> bool {
        false
    }

    /// The scores of UAV `uav`'s decision at the node whose arcs start at flat index `base`
    /// (`len` of them) as one expression over per-arc tables, for the builder to compute
    /// in its pass over the candidates: `w[l] * ((now - last(to)) * c + r[l])`, or `w[l]`
    /// ([`Linear`]; `now` and `last` as [`Decision::now`] and [`Decision::last`], c the
    /// step seconds). The values must be those of [`Policy::score`], bit for bit,
    /// and the policy's scores must have no side effect. `None` (the default): the
    /// builder asks [`Policy::score_some`] or [`Policy::score_all`].
    fn linear(&self, _uav: usize, _base: usize, _len: usize) -> Option<Linear<'_>> {
        None
    }

    /// Told of every move taken, so that stateful policies (tours) can follow.
    fn chosen(&mut self, _d: &Decision<'_>, _arc_index: usize, _arc: &Arc) {}

    /// Called before each construction.
    fn reset(&mut self, _uavs: usize) {}

    /// Whether the taboo applies (not back to the node just left). OMACO's transition rule
    /// has it (`model.md`, (19)); constraint (6) does not forbid turning back at a task
    /// node, so a policy that aims beyond the neighbours may go without it.
    fn taboo(&self) -> bool {
        true
    }
}

/// The per-arc tables of a decision's scores ([`Policy::linear`]), `len` entries each, by
/// the position of the arc at its node: `w[l]`, or from pairs `[w, r]` of one table
/// (one cache line holds both terms of four arcs) `w` alone or `w * ((now - last(to)) *
/// c + r)`.
#[derive(Debug, Clone, Copy)]
pub enum Linear<'a> {
    W(&'a [f64]),
    PairW(&'a [[f64; 2]]),
    PairWr(&'a [[f64; 2]]),
}

impl Linear<'_> {
    fn len(&self) -> usize {
        match self {
            Linear::W(w) => w.len(),
            Linear::PairW(p) | Linear::PairWr(p) => p.len(),
        }
    }

    /// Hints the cache lines of the table's first and last entry: every line of a row of
    /// up to 64 bytes (four pairs, eight weights; most rows of a geometric site), the
    /// ends of a longer one.
    #[inline(always)]
    fn prefetch(&self) {
        match self {
            Linear::W(w) => {
                prefetch_index(w, 0);
                prefetch_index(w, w.len().saturating_sub(1));
            }
            Linear::PairW(p) | Linear::PairWr(p) => {
                prefetch_index(p, 0);
                prefetch_index(p, p.len().saturating_sub(1));
            }
        }
    }
}

/// Counts of one construction.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct BuildStats {
    /// Decisions taken.
    pub decisions: usize,
    /// Moves taken although no candidate was feasible.
    pub forced: usize,
    /// Decisions where the taboo had to be dropped (dead ends included).
    pub taboo_released: usize,
    /// Decisions where the lock had to be dropped.
    pub lock_released: usize,
    /// Decisions that entered a dead-end corridor another UAV was inside (the look-ahead
    /// dropped): a head-on meeting follows unless the horizon ends first.
    pub lookahead_released: usize,
    /// Task nodes never visited over the horizon (constraint (3)).
    pub uncovered: usize,
    /// Repair attempts made (reconstructions from an earlier step) to avoid a forced move
    /// or a dropped look-ahead.
    pub repairs: usize,
}

impl BuildStats {
    /// Neither a forced move nor an unvisited task node: nothing that may break a
    /// constraint.
    pub fn clean(&self) -> bool {
        self.forced == 0 && self.uncovered == 0
    }

    /// Moves that break or will break a constraint: forced moves and dropped look-aheads.
    pub fn unsafe_moves(&self) -> usize {
        self.forced + self.lookahead_released
    }
}

/// One decision of a construction: UAV `uav` at step `step` (0-based) flew arc `local` of
/// the task node it stood on. A construction is a function of its decisions, so a log
/// replays it exactly ([`Builder::build_from`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Logged {
    pub step: u32,
    pub uav: u32,
    pub local: u32,
}

/// Most reconstructions one build makes to repair forced moves (`model.md`: repair before
/// a forced move). Each costs about one construction.
const MAX_REPAIRS: usize = 64;

/// Sites of this many arcs or more have their decisions' first rows hinted to the cache
/// ([`Builder::prefetch_rows`]): 16,384 arcs are 512 KiB of hops and of the colony's
/// pairs (16 bytes an arc each), the second-level cache of the smaller machines of its
/// kind. Measured (`examples/constructions`, interleaved): 10,000 nodes (37,000 arcs)
/// 3 to 6% faster a decision, 1,000 nodes (3,700 arcs) 1 to 2% slower.
pub const PREFETCH_FROM_ARCS: usize = 16_384;

/// How a decision is taken.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Mode {
    /// The policy's choice under the rules.
    Policy,
    /// Uniform among the candidates allowed without releasing a rule: a repair trying
    /// another branch.
    Explore,
}

#[derive(Debug, Clone, Copy)]
struct Candidate {
    local: u32,
    score: f64,
    conflicts: u32,
    locked: bool,
    /// Flying into a dead-end corridor that another UAV is inside: whoever is deeper
    /// must come back along it, head-on.
    trap: bool,
    /// Allowed without releasing anything.
    free: bool,
}

impl Candidate {
    #[inline]
    fn is_free(&self) -> bool {
        self.free
    }
}

/// The [`Traffic`] of a builder, borrowing only the fields it reads (a macro, so that the
/// candidate buffers can be borrowed mutably beside it).
macro_rules! traffic {
    ($b:expr) => {
        Traffic {
            nodes: &$b.nodes,
            edge_head: &$b.edge_head,
            arrive: &$b.arrive,
            fleet: &$b.fleet,
            corridors: &$b.corridors,
            horizon: $b.reach,
        }
    };
}

/// The [`Pass`] of a decision at the node whose arcs start at `base` (`len` of them),
/// borrowing only the fields it reads (a macro, as `traffic!`).
macro_rules! pass {
    ($b:expr, $base:expr, $len:expr, $prev:expr, $lock_bits:expr, $edges_clear:expr) => {
        Pass {
            hops: &$b.hops[$base..$base + $len],
            nodes: &$b.nodes,
            edge_head: &$b.edge_head,
            prev: $prev,
            lock_bits: $lock_bits,
            edges_clear: $edges_clear,
            corridors: $b.corridors.any,
        }
    };
}

/// What a builder records of the moves of a construction ([`Builder::moves`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Moves {
    /// Nothing: no reader (every planner but the colony).
    Nothing,
    /// Each edge used, once, in the order of first use.
    Edges,
    /// (uav, edge) of every move, in order.
    All,
}

/// What a decision reads of each task node of its candidates, in one place: the step of
/// its last visit as an exact float (f_{k,j} = (k - last) c, equal gaps give equal waits),
/// and the heads of the intrusive lists of the UAVs flying to it and of those that
/// reserved their return to it.
#[derive(Debug, Clone, Copy)]
struct NodeCell {
    last: f64,
    head: u32,
    res: u32,
}

impl NodeCell {
    const EMPTY: NodeCell = NodeCell {
        last: 0.0,
        head: NONE,
        res: NONE,
    };
}

/// What a decision reads of an arc, in one record: its task node, and `open`, which its
/// first pass ([`Pass`]) ANDs into the heads it tests: NONE (all ones), or 0 for an arc
/// whose check is never skipped (it enters a corridor or reserves a return), which makes
/// the AND never NONE; then what `commit` reads of the one taken, its edge and steps (in
/// cache after the pass: on a large site the arc itself would be a miss).
#[derive(Debug, Clone, Copy)]
struct Hop {
    to: u32,
    open: u32,
    edge: u32,
    segments: u32,
}

/// One UAV's flight in a construction.
#[derive(Debug, Clone, Copy)]
struct Flight {
    /// The task node it stands on or flies to.
    target: u32,
    /// The task node it came from (NONE: none yet).
    prev: u32,
    /// The edge it flies (NONE: none).
    edge: u32,
    /// The task node its flight left, and the step it left (wraps below 0 for a flight
    /// begun before step 1).
    from: u32,
    depart: u32,
    /// Inside a corridor: the mouth it will be back at (NONE: none), and the step.
    res_node: u32,
    res_step: u32,
    /// Its links in the intrusive lists of the UAVs flying its edge, flying to its target,
    /// and holding a reservation at its mouth (NONE: the last). Kept in the flight, which a
    /// commit and an arrival write anyway, rather than in three arrays of their own.
    edge_next: u32,
    node_next: u32,
    res_next: u32,
}

impl Default for Flight {
    fn default() -> Self {
        Flight {
            target: 0,
            prev: NONE,
            edge: NONE,
            from: 0,
            depart: 0,
            res_node: NONE,
            res_step: 0,
            edge_next: NONE,
            node_next: NONE,
            res_next: NONE,
        }
    }
}

/// The construction engine; one per worker, reused across constructions.
#[derive(Debug, Clone)]
pub struct Builder {
    horizon: usize,
    uavs: usize,
    /// Flat paths, row m holds UAV m's K positions.
    paths: Vec<u32>,
    /// Paths left out of the constructions (`defer_paths`), and the last one's not
    /// written yet; `first` holds each UAV's first decision node until they are.
    defer_paths: bool,
    paths_pending: bool,
    first: Vec<u32>,
    /// Each UAV's flight, one record per UAV: a decision reads and writes most of it.
    fleet: Vec<Flight>,
    /// Each UAV's arrival step at `target`, apart: the event loop of a small fleet scans
    /// it, and the traffic checks read it.
    arrive: Vec<u32>,
    /// A fleet of [`CALENDAR_FROM_UAVS`] or more (`use_calendar`): the arrivals before the
    /// horizon, by step ([`Calendar`]), which the event loop reads instead; sized for
    /// flights of `longest` steps at most (the longest edge's).
    calendar: Calendar,
    use_calendar: bool,
    longest: u32,
    /// The UAVs arriving at the current event, in index order.
    due: Vec<u32>,
    /// Intrusive lists: UAVs flying each edge (the lists of UAVs flying to each task node
    /// and of reservations have their heads in `nodes`).
    edge_head: Vec<u32>,
    /// Per task node: its last visit and the heads of its two lists ([`NodeCell`]).
    nodes: Vec<NodeCell>,
    /// Step of each task node's last visit as an exact float: f_{k,j} = (k - last) c with
    /// no conversion per candidate, and equal gaps give equal waits (ties stay ties).
    corridors: Corridors,
    /// Per arc (flat index): what the first pass of a decision reads ([`Hop`]).
    hops: Vec<Hop>,
    /// Per candidate of the current decision: score, flags (taboo 1, locked 2, trap 4,
    /// conflict 8) and conflict count; full `Candidate`s only when the fast path fails.
    scores: Vec<f64>,
    flags: Vec<u8>,
    conflicts: Vec<u32>,
    /// The free candidates of the current decision, packed in arc order, and their scores.
    free_local: Vec<u32>,
    free_score: Vec<f64>,
    /// The candidates of the current decision whose traffic is counted (`check_listed`).
    check: Vec<u32>,
    candidates: Vec<Candidate>,
    /// What a colony's deposit reads of the moves (`Moves`), and the list kept: (uav,
    /// edge) of every move in order, or (0, edge) of each edge on its first use; `seen`
    /// has a bit per edge, set once the construction used it (a bit, not a stamp per edge:
    /// on a large site the stamps are a cache miss per decision, the bits stay in cache).
    record: Moves,
    moves: Vec<(u32, u32)>,
    /// With `Moves::Edges`, the edges used so far: `moves` holds a slot for every edge and
    /// one more.
    first_uses: usize,
    seen: Vec<u64>,
    /// Metres flown per UAV, kept only where asked (`track_flown`: a deposit by path
    /// length); the lengths are a read per decision that nothing else needs.
    flown: Vec<f64>,
    track_flown: bool,
    evaluator: Evaluator,
    stats: BuildStats,
    /// Decisions of the current construction, and the step of its first unsafe one.
    log: Vec<Logged>,
    first_unsafe: Option<u32>,
    /// The log being replayed, each UAV's cursor in it (its next entry is at or after
    /// it), and the accepted log of a repair.
    replay: Vec<Logged>,
    cursor: Vec<usize>,
    /// Per UAV: still following `replay`; after `until` only UAVs marked `keep` do, and
    /// only while their logged move is still allowed.
    following: Vec<bool>,
    keep: Vec<bool>,
    accepted: Vec<Logged>,
    /// Replay `replay` for decisions before `until`; explore before `explore_until`.
    until: u32,
    explore_until: u32,
    /// Steps a repair first goes back: twice the longest edge.
    repair_window: u32,
    /// The first 0-based step past what the rules look at: K, or for a loop plan K + 1,
    /// its homecoming (decisions at K - 1 and conflicts up to the wrap count then).
    reach: usize,
    /// A loop plan's way home (`crate::home`); `None` for the paper's once.
    home: Option<Box<Home>>,
    /// Whether each arrival hints the rows its decision reads first
    /// ([`Builder::prefetch_rows`]): only on a site of [`PREFETCH_FROM_ARCS`] arcs or more.
    prefetch: bool,
}

impl Builder {
    pub fn new(problem: &Problem) -> Self {
        let m = problem.instance.uav_count();
        let k = problem.instance.horizon;
        let n = problem.graph.task_count();
        let max_degree = (0..n as u32)
            .map(|i| problem.graph.arcs(i).len())
            .max()
            .unwrap_or(0);
        let max_segments = problem
            .graph
            .edges()
            .iter()
            .map(|e| e.segments)
            .max()
            .unwrap_or(1);
        let corridors = Corridors::new(&problem.graph);
        let hops = (0..n as u32)
            .flat_map(|i| problem.graph.arcs(i))
            .zip(&corridors.special)
            .map(|(a, &special)| Hop {
                to: a.to,
                open: if special { 0 } else { NONE },
                edge: a.edge,
                segments: a.segments,
            })
            .collect();
        Builder {
            horizon: k,
            uavs: m,
            paths: vec![0; m * k],
            defer_paths: false,
            paths_pending: false,
            first: vec![0; m],
            fleet: vec![Flight::default(); m],
            arrive: vec![0; m],
            calendar: if m >= CALENDAR_FROM_UAVS {
                Calendar::new(m, k, max_segments)
            } else {
                Calendar::new(0, 0, 0)
            },
            use_calendar: m >= CALENDAR_FROM_UAVS,
            longest: max_segments,
            due: vec![0; m],
            edge_head: vec![NONE; problem.graph.edges().len()],
            nodes: vec![NodeCell::EMPTY; n],
            hops,
            corridors,
            scores: vec![0.0; max_degree + 1],
            flags: vec![0; max_degree],
            conflicts: vec![0; max_degree],
            free_local: vec![0; max_degree],
            free_score: vec![0.0; max_degree],
            check: vec![0; max_degree],
            candidates: Vec::with_capacity(max_degree),
            record: Moves::Nothing,
            moves: Vec::new(),
            first_uses: 0,
            seen: Vec::new(),
            flown: vec![0.0; m],
            track_flown: false,
            evaluator: Evaluator::new(&problem.instance),
            stats: BuildStats::default(),
            log: Vec::with_capacity(k * m / 2 + 16),
            first_unsafe: None,
            replay: Vec::new(),
            cursor: vec![0; m],
            following: vec![false; m],
            keep: vec![false; m],
            accepted: Vec::new(),
            until: 0,
            explore_until: 0,
            repair_window: 2 * max_segments.max(1),
            reach: k + problem.instance.is_loop() as usize,
            home: Home::new(problem),
            prefetch: problem.graph.arc_count() >= PREFETCH_FROM_ARCS,
        }
    }

    /// Whether the event loop reads the arrivals off a calendar (true from
    /// [`CALENDAR_FROM_UAVS`] UAVs) or scans them; both take the same events in the same
    /// order, so the constructions are the same. For tests and benches, which set it
    /// either way on any site.
    pub fn event_calendar(&self) -> bool {
        self.use_calendar
    }

    /// Sets [`Builder::event_calendar`].
    pub fn set_event_calendar(&mut self, on: bool) {
        if on && self.calendar.per_step != self.uavs.div_ceil(64) {
            self.calendar = Calendar::new(self.uavs, self.horizon, self.longest);
        }
        self.use_calendar = on;
    }

    /// Path of UAV `m` of the last construction.
    pub fn path(&self, m: usize) -> &[u32] {
        &self.paths[m * self.horizon..(m + 1) * self.horizon]
    }

    /// All paths of the last construction, row by row.
    pub fn flat_paths(&self) -> &[u32] {
        &self.paths
    }

    /// What the last construction recorded of its moves ([`Builder::record_moves`]): (uav,
    /// edge of G) of every move in decision order, or (0, edge) of every edge it used, in
    /// the order of first use; nothing unless asked.
    pub fn moves(&self) -> &[(u32, u32)] {
        match self.record {
            Moves::Edges => &self.moves[..self.first_uses],
            Moves::Nothing | Moves::All => &self.moves,
        }
    }

    /// Records the moves of every construction from now on as `record` says: the deposit
    /// of a shared pheromone needs only the edges used, a per-UAV one every (uav, edge).
    pub(crate) fn record_moves(&mut self, problem: &Problem, record: Moves) {
        self.record = record;
        let k = self.horizon;
        match record {
            Moves::Nothing => {}
            Moves::Edges => {
                let edges = problem.graph.edges().len();
                self.seen = vec![0; edges.div_ceil(64)];
                // Every edge once, and the slot a move along a used one writes.
                self.moves = vec![(0, 0); edges + 1];
                self.first_uses = 0;
            }
            Moves::All => self.moves.reserve(k * self.uavs / 2 + 16),
        }
    }

    /// Metres flown by each UAV in the last construction (whole edges, as decided), if
    /// asked ([`Builder::track_flown`]); zeros otherwise.
    pub fn flown(&self) -> &[f64] {
        &self.flown
    }

    /// Keeps the metres flown by each UAV ([`Builder::flown`]) from now on.
    pub fn track_flown(&mut self) {
        self.track_flown = true;
    }

    pub fn stats(&self) -> BuildStats {
        self.stats
    }

    /// H_i of every task node in the last construction.
    pub fn entropies(&self) -> &[f64] {
        self.evaluator.entropies()
    }

    /// The decisions of the last construction, in order.
    pub fn log(&self) -> &[Logged] {
        &self.log
    }

    /// Flies the fleet over the horizon with `policy`; returns the plan's costs by the
    /// model's evaluator. A construction that would force a move (or drop the dead-end
    /// look-ahead) is repaired: rebuilt from an earlier step with other branches
    /// ([`MAX_REPAIRS`] at most); only what no repair avoids stays, counted.
    pub fn build<P: Policy + ?Sized>(
        &mut self,
        problem: &Problem,
        policy: &mut P,
        exclusion: bool,
        rng: &mut Rng,
    ) -> Costs {
        self.replay.clear();
        self.keep.fill(false);
        self.build_from(problem, policy, exclusion, rng, 0)
    }

    /// Replays the decisions of `log` taken before step `until` (0-based), then flies on with
    /// `policy`, repairing as [`Builder::build`] does. With the log of an earlier
    /// construction of the same problem, the prefix is that construction's, exactly. With
    /// `reroute = Some(m)`, only UAV m leaves the log at `until`: the others go on with
    /// their logged moves for as long as the rules still allow them.
    #[allow(clippy::too_many_arguments)]
    pub fn build_replay<P: Policy + ?Sized>(
        &mut self,
        problem: &Problem,
        policy: &mut P,
        exclusion: bool,
        rng: &mut Rng,
        log: &[Logged],
        until: u32,
        reroute: Option<usize>,
    ) -> Costs {
        self.replay.clear();
        self.replay.extend_from_slice(log);
        if let Some(m) = reroute {
            self.keep.fill(true);
            if let Some(k) = self.keep.get_mut(m) {
                *k = false;
            }
        }
        let costs = self.build_from(problem, policy, exclusion, rng, until);
        self.keep.fill(false);
        costs
    }

    fn build_from<P: Policy + ?Sized>(
        &mut self,
        problem: &Problem,
        policy: &mut P,
        exclusion: bool,
        rng: &mut Rng,
        until: u32,
    ) -> Costs {
        self.until = until;
        self.explore_until = 0;
        let mut costs = self.construct(problem, policy, exclusion, rng);
        let Some(mut failed_at) = self.first_unsafe else {
            return costs;
        };
        // Repair: replay the accepted construction up to `window` steps before its first
        // unsafe decision, explore other branches until `window` steps after it, then let
        // the policy go on. A later first unsafe decision without more unsafe moves is progress; no
        // progress doubles the window.
        self.accepted.clear();
        self.accepted.extend_from_slice(&self.log);
        let mut accepted_unsafe = self.stats.unsafe_moves();
        let mut accepted_costs = costs;
        let mut window = self.repair_window;
        let mut at_zero = 0;
        let mut repairs = 0;
        let mut current_is_accepted = true;
        while repairs < MAX_REPAIRS && at_zero < 8 {
            repairs += 1;
            let start = failed_at.saturating_sub(window);
            if start == 0 {
                at_zero += 1;
            }
            std::mem::swap(&mut self.replay, &mut self.accepted);
            self.keep.fill(false);
            self.until = start;
            // Explore as far after the failure as before it: the way out may lie later.
            self.explore_until = failed_at.saturating_add(window).max(failed_at + 1);
            costs = self.construct(problem, policy, exclusion, rng);
            std::mem::swap(&mut self.replay, &mut self.accepted);
            let unsafe_now = self.stats.unsafe_moves();
            let progress = match self.first_unsafe {
                None => true,
                Some(f) => f > failed_at && unsafe_now <= accepted_unsafe,
            } || unsafe_now < accepted_unsafe;
            if progress {
                self.accepted.clear();
                self.accepted.extend_from_slice(&self.log);
                accepted_unsafe = unsafe_now;
                accepted_costs = costs;
                current_is_accepted = true;
                window = self.repair_window;
                at_zero = 0;
                match self.first_unsafe {
                    None => break,
                    Some(f) => failed_at = f,
                }
            } else {
                current_is_accepted = false;
                window = window.saturating_mul(2);
            }
        }
        if !current_is_accepted {
            // Fly the accepted construction again so that paths and stats are its own.
            std::mem::swap(&mut self.replay, &mut self.accepted);
            self.until = u32::MAX;
            self.explore_until = 0;
            costs = self.construct(problem, policy, exclusion, rng);
            std::mem::swap(&mut self.replay, &mut self.accepted);
            debug_assert_eq!(costs, accepted_costs);
        }
        self.stats.repairs = repairs;
        costs
    }

    /// One construction: `replay` before `until`, exploration before `explore_until`, the
    /// policy after.
    fn construct<P: Policy + ?Sized>(
        &mut self,
        problem: &Problem,
        policy: &mut P,
        exclusion: bool,
        rng: &mut Rng,
    ) -> Costs {
        let inst = &problem.instance;
        self.log.clear();
        self.first_unsafe = None;
        self.cursor.fill(0);
        self.following.fill(!self.replay.is_empty());
        let k = self.horizon;
        self.evaluator.reset_for(inst);
        self.edge_head.fill(NONE);
        self.nodes.fill(NodeCell::EMPTY);
        if self.record != Moves::Edges {
            self.moves.clear();
        }
        self.first_uses = 0;
        self.seen.fill(0);
        self.flown.fill(0.0);
        self.stats = BuildStats::default();
        policy.reset(self.uavs);
        for m in 0..self.uavs {
            let s = inst.starts[m];
            self.fleet[m] = Flight {
                target: s,
                ..Flight::default()
            };
            self.arrive[m] = 0;
            if k > 0 {
                self.paths[m * k] = s;
            }
        }
        if inst.state.is_some() {
            self.start_from_state(problem);
        }
        // Where each UAV makes its first decision, for `write_paths` (after a flown
        // state's committed edge: its end).
        for (first, f) in self.first.iter_mut().zip(&self.fleet) {
            *first = f.target;
        }
        self.paths_pending = self.defer_paths;
        // Whether a decision may take the usual path (`decide_usual`): nothing replayed,
        // explored or bound for home, under the lock.
        let plain =
            exclusion && self.replay.is_empty() && self.explore_until == 0 && self.home.is_none();
        if self.use_calendar {
            self.events::<true, P>(problem, policy, exclusion, plain, rng);
        } else {
            self.events::<false, P>(problem, policy, exclusion, plain, rng);
        }
        self.stats.uncovered = (0..inst.task_count)
            .filter(|&i| self.evaluator.visits(i) == 0)
            .count();
        self.evaluator.finish(inst)
    }

    /// The event loop of [`Builder::construct`], with the arrivals read off the calendar
    /// (`CALENDAR`) or scanned ([`next_arrival`]): one loop, compiled for each.
    #[inline(always)]
    fn events<const CALENDAR: bool, P: Policy + ?Sized>(
        &mut self,
        problem: &Problem,
        policy: &mut P,
        exclusion: bool,
        plain: bool,
        rng: &mut Rng,
    ) {
        let k = self.horizon;
        if CALENDAR {
            self.calendar.clear();
            for (m, &at) in self.arrive.iter().enumerate() {
                self.calendar.schedule(m, at);
            }
        }
        // Event-driven: only steps at which some UAV arrives at a task node matter, each
        // with the UAVs arriving then in index order (in `due`), the first of them kept in
        // a register too (`first`): the arrival reads it then without waiting for the
        // list's store.
        let mut step = 0;
        loop {
            let event = if CALENDAR {
                self.calendar.next(&mut step, &mut self.due)
            } else {
                next_arrival(&self.arrive, &mut self.due, k)
            };
            let Some((k0, n, first)) = event else {
                break;
            };
            debug_assert!((k0 as usize) < k);
            // Arrivals first, so that every decision of this step sees every visit of it.
            for d in 0..n {
                let m = if d == 0 { first } else { self.due[d] as usize };
                let j = self.fleet[m].target;
                self.evaluator.visit(j, k0);
                self.nodes[j as usize].last = k0 as f64;
                let e = self.fleet[m].edge;
                if e != NONE {
                    unlink(&mut self.edge_head[e as usize], &mut self.fleet, m, |f| {
                        &mut f.edge_next
                    });
                    unlink(&mut self.nodes[j as usize].head, &mut self.fleet, m, |f| {
                        &mut f.node_next
                    });
                    self.fleet[m].edge = NONE;
                }
                if self.prefetch {
                    self.prefetch_rows(problem, policy, m, j);
                }
            }
            if k0 as usize + 1 >= self.reach {
                break;
            }
            for d in 0..n {
                let m = if d == 0 { first } else { self.due[d] as usize };
                if !(plain && self.decide_usual(problem, policy, rng, m, k0)) {
                    self.decide(problem, policy, exclusion, rng, m, k0);
                }
                // Every decision commits a move, which sets the arrival.
                if CALENDAR {
                    self.calendar.schedule(m, self.arrive[m]);
                }
            }
        }
    }

    /// Hints the rows that the decision of UAV `m` at node `i` reads first, its hops and
    /// the policy's per-arc table, at its arrival: the step's other arrivals and the
    /// decisions before its own then run while they come. On a large site each is a miss
    /// of the first two levels (`docs/performance.md`, round ten); on a small one they are
    /// in cache and the hints cost more than they save.
    #[inline(always)]
    fn prefetch_rows<P: Policy + ?Sized>(&self, problem: &Problem, policy: &P, m: usize, i: u32) {
        let graph = &problem.graph;
        let base = graph.arc_offset(i);
        let len = graph.arcs(i).len();
        if len > 0 {
            prefetch_index(&self.hops, base);
            prefetch_index(&self.hops, base + len - 1);
            if let Some(lin) = policy.linear(m, base, len) {
                lin.prefetch();
            }
        }
    }

    /// The usual decision, apart from [`Builder::decide`] so that its few live values stay
    /// in registers: a policy scored in the pass (`Policy::linear`) under the lock, by
    /// roulette, with some free candidate, none to check, and a finite positive total.
    /// Takes it as `decide` would (the same pass, draw and commit) and returns true;
    /// returns false, having drawn nothing and changed only scratch, when it is not the
    /// usual case: `decide` then takes it from the start.
    #[inline(always)]
    fn decide_usual<P: Policy + ?Sized>(
        &mut self,
        problem: &Problem,
        policy: &mut P,
        rng: &mut Rng,
        m: usize,
        k0: u32,
    ) -> bool {
        if policy.selection() != Selection::Roulette {
            return false;
        }
        let graph = &problem.graph;
        let f = self.fleet[m];
        let i = f.target;
        let arcs = graph.arcs(i);
        let base = graph.arc_offset(i);
        let len = arcs.len();
        let Some(lin) = policy.linear(m, base, len) else {
            return false;
        };
        let prev = if policy.taboo() { f.prev } else { NONE };
        let edges_clear = self.nodes[i as usize].head == NONE;
        let pass = pass!(self, base, len, prev, 2 | PENDING, edges_clear);
        let c = problem.instance.step_seconds;
        let now = k0 as f64;
        // The totals after a floor, for `prefix_pick`.
        let floored = &mut self.scores[..len + 1];
        floored[0] = f64::NEG_INFINITY;
        let (total, _, listed_any) = pass.linear_masked::<true>(&mut floored[1..], lin, now, c);
        // No free candidate leaves the total 0: not the usual case either.
        if listed_any || !(total > 0.0 && total <= f64::MAX) {
            return false;
        }
        let r = rng.random::<f64>() * total;
        // `decide`'s roulette, draw for draw, read off the running totals where they leave
        // no doubt (always at a candidate: the pass need not find the last free one), else
        // run (the scores again, from the same pass).
        let pick = match prefix_pick(floored, r, total) {
            Some(j) => j,
            None => self.chain_pick((base, len), (prev, edges_clear), lin, (now, c), r),
        };
        let previous = (f.prev != NONE).then_some(f.prev);
        self.commit(problem, policy, m, k0, (i, previous), (pick, false));
        true
    }

    /// The usual decision's draw `r` where [`prefix_pick`] leaves it: the same pass again
    /// for the scores, and `decide`'s chain of subtractions. Out of line, and cold: it comes
    /// about twice in 10^14 draws, and inline it kept the pass's fields in memory.
    #[cold]
    #[inline(never)]
    fn chain_pick(
        &mut self,
        (base, len): (usize, usize),
        (prev, edges_clear): (u32, bool),
        lin: Linear<'_>,
        (now, c): (f64, f64),
        r: f64,
    ) -> usize {
        let pass = pass!(self, base, len, prev, 2 | PENDING, edges_clear);
        let masked = &mut self.free_score[..len];
        let (_, last_free, _) = pass.linear_masked::<false>(masked, lin, now, c);
        let j = roulette_masked(masked, r);
        if j < len { j } else { last_free }
    }

    #[inline(never)]
    fn decide<P: Policy + ?Sized>(
        &mut self,
        problem: &Problem,
        policy: &mut P,
        exclusion: bool,
        rng: &mut Rng,
        m: usize,
        k0: u32,
    ) {
        let graph = &problem.graph;
        let i = self.fleet[m].target;
        let arcs = graph.arcs(i);
        let base = graph.arc_offset(i);
        let previous = (self.fleet[m].prev != NONE).then_some(self.fleet[m].prev);
        let len = arcs.len();
        let prev = if policy.taboo() {
            self.fleet[m].prev
        } else {
            NONE
        };
        // The usual case: candidates that are neither taboo nor locked nor a trap nor in
        // conflict, and their total score for the roulette, from one pass with no
        // data-dependent branch (which candidate is locked or meets someone is a coin toss
        // the predictor loses). A candidate someone flies to, reserves or flies the edge
        // of, or that enters a corridor (NONE is all ones, so the AND of the three heads
        // is NONE only if all are), is not free; one of them that is not locked must have
        // its traffic counted (`check_listed`, rarely), and the free ones are taken again
        // then. A locked one is not free whatever its conflicts: counted only if a
        // fallback or a replay needs them (`settle`).
        //
        // A policy whose scores are one expression over per-arc tables
        // (`Policy::linear`: the colony's, markov's) is scored in that pass. Under the lock
        // the pass writes no flags: the free ones packed with their scores are all the
        // usual decision reads, and the flags of every candidate (`Builder::flag_all`) are
        // made only for the paths that read them (`flagged`). Other policies get the flags
        // and the free ones packed, and score them after.
        let lock_bits = if exclusion { 2 | PENDING } else { 0 };
        let linear = policy.linear(m, base, len);
        let scored = linear.is_some();
        let edges_clear = self.nodes[i as usize].head == NONE;
        let pass = pass!(self, base, len, prev, lock_bits, edges_clear);
        // Without the lock, a candidate someone flies to must be checked: most decisions
        // check one, so the pass makes the flags and keeps every score for them.
        let flagging = !scored || !exclusion;
        let (count, listed_any) = if let Some(lin) = linear {
            let c = problem.instance.step_seconds;
            let now = k0 as f64;
            debug_assert!(lin.len() == len);
            let out = (
                &mut self.free_local[..len],
                &mut self.free_score[..len],
                flagging.then(|| (&mut self.flags[..len], &mut self.scores[..len])),
            );
            pass.linear(out, lin, now, c)
        } else {
            pass.packed(&mut self.flags[..len], &mut self.free_local[..len])
        };
        // Whether `flags` holds this decision's flags, and `scores` every candidate's
        // score, non-negative.
        let mut flagged = flagging;
        let mut every = scored && flagging;
        let count = if listed_any {
            if !flagged {
                self.flag_all(base, len, prev, lock_bits);
                flagged = true;
            }
            self.check_listed(arcs, base, i, k0, m);
            if scored && !every {
                // The pass packed the scores of the free ones only: those of the checked
                // ones that are free after all come from the policy (the same bits).
                let d = Decision::at(&self.nodes, problem, m, k0, i, previous);
                score_every(policy, &d, base, arcs, &mut self.scores[..len], &mut every);
            }
            self.pack_free(len, scored)
        } else {
            count
        };
        let d = Decision::at(&self.nodes, problem, m, k0, i, previous);
        let free_score = &mut self.free_score[..count];
        let mut total = 0.0;
        if scored {
            for &s in free_score.iter() {
                total += s;
            }
        } else if policy.score_some(&d, base, arcs, &self.free_local[..count], free_score) {
            // The scores: of the free candidates alone where the policy can (the others
            // are scored only if the rare path below ranks them), else of all, packed as
            // the free ones are; negative scores count as 0.
            for s in free_score.iter_mut() {
                *s = s.max(0.0);
                total += *s;
            }
        } else {
            // All scored: made non-negative and the free ones packed in one pass, as
            // the free ones were packed above (always written, kept by advancing `c`).
            let scores = &mut self.scores[..len];
            policy.score_all(&d, base, arcs, scores);
            let free_score = &mut self.free_score[..len];
            let mut c = 0;
            for (s, &f) in scores.iter_mut().zip(&self.flags[..len]) {
                *s = s.max(0.0);
                free_score[c] = *s;
                c += (f == 0) as usize;
            }
            for &s in &free_score[..count] {
                total += s;
            }
            every = true;
        }
        let mut count = count as u32;
        if let Some(home) = &self.home
            && home.binds(k0)
        {
            if !flagged {
                self.flag_all(base, len, prev, lock_bits);
                flagged = true;
            }
            let d = Decision::at(&self.nodes, problem, m, k0, i, previous);
            score_every(policy, &d, base, arcs, &mut self.scores[..len], &mut every);
            (total, count) = self.keep_home(m, k0, arcs);
        }
        let selection = policy.selection();
        // A replayed decision: the log's, while it matches (same problem, same prefix) and,
        // after `until`, while the rules still allow it.
        // (No replay, no lookup: the usual construction.)
        if !self.replay.is_empty() && self.following[m] && (k0 < self.until || self.keep[m]) {
            if !flagged {
                self.flag_all(base, len, prev, lock_bits);
                flagged = true;
            }
            let mut c = self.cursor[m];
            while c < self.replay.len() && self.replay[c].uav as usize != m {
                c += 1;
            }
            self.cursor[m] = c + 1;
            let ok = self.replay.get(c).is_some_and(|l| {
                let local = l.local as usize;
                l.step == k0 && local < len && (k0 < self.until || self.flags[local] & !1 == 0)
            });
            if ok {
                let pick = self.replay[c].local as usize;
                self.commit(problem, policy, m, k0, (i, previous), (pick, true));
                return;
            }
            // The log no longer applies to this UAV: the policy takes over.
            self.following[m] = false;
        }
        let mode = if k0 < self.explore_until {
            Mode::Explore
        } else {
            Mode::Policy
        };
        let explore = (mode == Mode::Explore && count > 0)
            .then(|| self.free_local[rng.random_range(0..count) as usize] as usize);
        let fast = explore.or_else(|| {
            // `total <= MAX`, not `is_finite`: the same for a positive total, and two float
            // compares where `is_finite` became some twenty integer instructions.
            (selection == Selection::Roulette && count > 0 && total > 0.0 && total <= f64::MAX)
                .then(|| {
                    let mut r = rng.random::<f64>() * total;
                    let free = &self.free_score[..count as usize];
                    // The first candidate that takes r below 0, without a branch on where
                    // it lies: the scores are finite and >= 0, so r stays below 0 once it
                    // is, and the count of steps that leave it >= 0 is that index. The
                    // last free candidate when rounding leaves r >= 0 to the end.
                    let mut j = 0;
                    for &sc in free {
                        r -= sc;
                        j += (r >= 0.0) as usize;
                    }
                    self.free_local[j.min(free.len() - 1)] as usize
                })
        });
        // The rare cases work on full candidates.
        if fast.is_none() {
            if !flagged {
                self.flag_all(base, len, prev, lock_bits);
                flagged = true;
            }
            let d = Decision::at(&self.nodes, problem, m, k0, i, previous);
            score_every(policy, &d, base, arcs, &mut self.scores[..len], &mut every);
            self.settle_all(problem, i, k0, m);
            self.candidates.clear();
            // A loop's moves that lose the way home are no candidates while one keeps it.
            let homeward = self.home.is_some() && self.flags[..len].iter().any(|f| f & AWAY == 0);
            for l in 0..len {
                let fl = self.flags[l];
                if homeward && fl & AWAY != 0 {
                    continue;
                }
                self.candidates.push(Candidate {
                    local: l as u32,
                    score: self.scores[l],
                    // Counted only where the flag says some (`check_listed`, `settle`).
                    conflicts: if fl & 8 != 0 { self.conflicts[l] } else { 0 },
                    locked: fl & 2 != 0,
                    trap: fl & 4 != 0,
                    free: fl == 0,
                });
            }
        }
        let cands = &self.candidates[..];
        let pick = if let Some(c) = fast {
            c
        } else if let Some(c) = choose(cands, selection, rng, Candidate::is_free) {
            c
        } else if let Some(c) = choose(cands, selection, rng, |c| {
            !c.locked && !c.trap && c.conflicts == 0
        }) {
            c
        } else if let Some(c) = choose(cands, selection, rng, |c| !c.trap && c.conflicts == 0) {
            c
        } else if let Some(c) = choose(cands, selection, rng, |c| c.conflicts == 0) {
            c
        } else {
            let least = cands.iter().map(|c| c.conflicts).min().unwrap_or(0);
            choose(cands, selection, rng, |c| c.conflicts == least)
                .expect("a task node has at least one edge in a connected graph")
        };
        // Unflagged, the pick is one of the free ones (the roulette's or exploration's).
        self.commit(problem, policy, m, k0, (i, previous), (pick, flagged));
    }

    /// Every candidate's flags into `flags`, as [`Pass::packed`] makes them, for the
    /// paths of a decision that read them.
    #[cold]
    fn flag_all(&mut self, base: usize, len: usize, prev: u32, lock_bits: u8) {
        // (`edges_clear` is read only by the pass without flags.)
        let pass = pass!(self, base, len, prev, lock_bits, false);
        for (l, f) in self.flags[..len].iter_mut().enumerate() {
            *f = pass.flag(l).0;
        }
    }

    /// Counts the conflicts of candidate `l` if they were left pending (a locked one), so
    /// that its flags are those of the full check.
    #[cold]
    fn settle(&mut self, problem: &Problem, i: u32, k0: u32, m: usize, l: usize) {
        if self.flags[l] & PENDING == 0 {
            return;
        }
        let graph = &problem.graph;
        let arc = graph.arc_offset(i) + l;
        let (c, trap) = traffic!(self).conflicts(&graph.arcs(i)[l], arc, i, k0, m);
        self.conflicts[l] = c;
        self.flags[l] = (self.flags[l] & !PENDING) | (trap as u8) << 2 | ((c > 0) as u8) << 3;
    }

    /// [`Builder::settle`] for every candidate: the fallback ranks them all.
    fn settle_all(&mut self, problem: &Problem, i: u32, k0: u32, m: usize) {
        for l in 0..problem.graph.arcs(i).len() {
            self.settle(problem, i, k0, m, l);
        }
    }

    /// Counts the traffic of the candidates flagged UNCHECKED (someone flies to, reserves
    /// or flies the edge of their target, or they enter a corridor), and clears the flag.
    /// They are listed first without a branch per candidate: planners without the lock
    /// (random walks) have many, at coin-toss positions.
    #[inline(never)]
    fn check_listed(&mut self, arcs: &[Arc], base: usize, i: u32, k0: u32, m: usize) {
        let len = arcs.len();
        let check = &mut self.check[..len];
        let mut n = 0;
        for (l, &f) in self.flags[..len].iter().enumerate() {
            check[n] = l as u32;
            n += (f & UNCHECKED != 0) as usize;
        }
        let traffic = traffic!(self);
        for &l in &self.check[..n] {
            let l = l as usize;
            let (c, trap) = traffic.conflicts(&arcs[l], base + l, i, k0, m);
            self.conflicts[l] = c;
            self.flags[l] = (self.flags[l] & !UNCHECKED) | (trap as u8) << 2 | ((c > 0) as u8) << 3;
        }
    }

    /// Packs the free candidates of the current decision into `free_local` again, in arc
    /// order, and their scores into `free_score` where `scores` holds them; returns their
    /// count.
    fn pack_free(&mut self, len: usize, with_scores: bool) -> usize {
        let mut count = 0;
        let free_local = &mut self.free_local[..len];
        let free_score = &mut self.free_score[..len];
        for (l, &f) in self.flags[..len].iter().enumerate() {
            free_local[count] = l as u32;
            if with_scores {
                free_score[count] = self.scores[l];
            }
            count += (f == 0) as usize;
        }
        count
    }

    /// Takes decision `pick` (an index into the arcs of the UAV's node): counts the rules it
    /// drops from its own flags (`flagged`: they are made; else the pick is free), logs
    /// it, and commits the flight. Inlined into both callers: out of line, the call and
    /// the reload of the builder's buffers cost about 5% of a Table 1 run.
    #[inline(always)]
    fn commit<P: Policy + ?Sized>(
        &mut self,
        problem: &Problem,
        policy: &mut P,
        m: usize,
        k0: u32,
        (i, previous): (u32, Option<u32>),
        (pick, flagged): (usize, bool),
    ) {
        // Without flags the pick is free: it releases nothing.
        if flagged {
            if self.flags[pick] & PENDING != 0 {
                self.settle(problem, i, k0, m, pick);
            }
            let fl = self.flags[pick];
            self.stats.taboo_released += (fl & 1 != 0) as usize;
            self.stats.lock_released += (fl & 2 != 0) as usize;
            let trap = fl & 4 != 0;
            let forced = fl & 8 != 0;
            self.stats.lookahead_released += trap as usize;
            self.stats.forced += forced as usize;
            if (trap || forced) && self.first_unsafe.is_none() {
                self.first_unsafe = Some(k0);
            }
        }
        let graph = &problem.graph;
        let base = graph.arc_offset(i);
        self.log.push(Logged {
            step: k0,
            uav: m as u32,
            local: pick as u32,
        });
        // The arc itself only where it is read (`get`, not an index: nothing is left to
        // do for a policy that does not follow its moves).
        if let Some(a) = graph.arcs(i).get(pick) {
            let d = Decision::at(&self.nodes, problem, m, k0, i, previous);
            policy.chosen(&d, base + pick, a);
        }
        self.stats.decisions += 1;
        // Commit: the flight, the lists other UAVs check, and the positions. The fields
        // are borrowed apart, so that a store into one is known not to move another's
        // buffer (no reload of their pointers between the stores).
        let Builder {
            fleet,
            arrive,
            edge_head,
            nodes,
            moves,
            flown,
            corridors,
            hops,
            ..
        } = self;
        let h = hops[base + pick];
        let f = &mut fleet[m];
        f.prev = i;
        f.from = i;
        f.target = h.to;
        f.edge = h.edge;
        f.depart = k0;
        arrive[m] = k0 + h.segments;
        f.edge_next = edge_head[h.edge as usize];
        edge_head[h.edge as usize] = m as u32;
        f.node_next = nodes[h.to as usize].head;
        nodes[h.to as usize].head = m as u32;
        // The return to a corridor's mouth: released when made, reserved when entering.
        if f.res_node != NONE && f.res_node == h.to {
            f.res_node = NONE;
            unlink(&mut nodes[h.to as usize].res, fleet, m, |f| &mut f.res_next);
        }
        let f = &mut fleet[m];
        // Only an arc that enters a corridor (`open` 0) reserves a return.
        let trip = if h.open == 0 {
            corridors.round_trip[base + pick]
        } else {
            0
        };
        if trip > 0 && ((k0 + trip) as usize) < self.horizon {
            f.res_node = i;
            f.res_step = k0 + trip;
            f.res_next = nodes[i as usize].res;
            nodes[i as usize].res = m as u32;
        }
        match self.record {
            Moves::Nothing => {}
            Moves::Edges => {
                // Written always, kept by advancing the count: whether an edge is used for
                // the first time is a coin toss the predictor loses as a branch.
                let (word, bit) = (h.edge as usize / 64, 1u64 << (h.edge % 64));
                let seen = &mut self.seen[word];
                let first = *seen & bit == 0;
                *seen |= bit;
                moves[self.first_uses] = (0, h.edge);
                self.first_uses += first as usize;
            }
            Moves::All => moves.push((m as u32, h.edge)),
        }
        if self.track_flown {
            flown[m] += graph.arcs(i)[pick].length;
        }
        if !self.defer_paths {
            let a = &graph.arcs(i)[pick];
            fly(
                &mut self.paths,
                self.horizon,
                m,
                k0,
                i,
                a,
                graph.edge(a.edge),
            );
        }
    }

    /// Leaves the paths out of every construction until [`Builder::write_paths`] asks for
    /// them: a colony needs the paths of its best ant only, and skipping the others saves
    /// the writes (K · M per construction) and, on large problems, the memory they touch.
    pub(crate) fn defer_paths(&mut self) {
        self.defer_paths = true;
    }

    /// Writes the paths of the last construction from its log, if they were deferred.
    pub(crate) fn write_paths(&mut self, problem: &Problem) {
        if !self.paths_pending {
            return;
        }
        self.paths_pending = false;
        let graph = &problem.graph;
        // Each UAV decides where it stands: its first node, then each move's end.
        for l in &self.log {
            let m = l.uav as usize;
            let i = self.first[m];
            let a = &graph.arcs(i)[l.local as usize];
            fly(
                &mut self.paths,
                self.horizon,
                m,
                l.step,
                i,
                a,
                graph.edge(a.edge),
            );
            self.first[m] = a.to;
        }
    }
}

/// What [`Pass::scored`] writes: the free candidates and their scores, packed, and where
/// it makes them, every candidate's flags and score.
type PassOut<'a> = (
    &'a mut [u32],
    &'a mut [f64],
    Option<(&'a mut [u8], &'a mut [f64])>,
);

/// The first pass of a decision over its candidates ([`Builder::decide`]): what it reads.
struct Pass<'a> {
    hops: &'a [Hop],
    nodes: &'a [NodeCell],
    edge_head: &'a [u32],
    /// The taboo node (NONE: none), and the lock's flags (none without exclusion).
    prev: u32,
    lock_bits: u8,
    /// Nobody flies to the deciding UAV's node ([`Pass::scored`] reads no edge then).
    edges_clear: bool,
    /// The site has a dead-end corridor: without one no arc is special (`Hop.open` is
    /// NONE) and nobody holds a reservation, so the usual pass ([`Pass::masked`]) reads
    /// neither.
    corridors: bool,
}

/// Calls `$pass(terms, score)` with the terms of a [`Linear`] table and its score at step
/// `now` (c the step seconds): the expression of the policy's `score`, term for term (the
/// same bits), written once for both passes; a macro, as each arm's closure has its own
/// type.
macro_rules! per_linear {
    ($lin:expr, $now:expr, $c:expr, |$terms:ident, $score:ident| $pass:expr) => {
        match $lin {
            Linear::PairWr(p) => {
                let ($terms, $score) = (p.iter(), |&[w, r]: &[f64; 2], last: f64| {
                    w * (($now - last) * $c + r)
                });
                $pass
            }
            Linear::PairW(p) => {
                let ($terms, $score) = (p.iter(), |&[w, _]: &[f64; 2], _: f64| w);
                $pass
            }
            Linear::W(w) => {
                let ($terms, $score) = (w.iter(), |w: &f64, _: f64| *w);
                $pass
            }
        }
    };
}
impl Pass<'_> {
    /// Candidate `l`'s flags (taboo, lock, UNCHECKED), and its node's last visit.
    #[inline(always)]
    fn flag(&self, l: usize) -> (u8, f64) {
        let a = self.hops[l];
        let cell = &self.nodes[a.to as usize];
        let on = cell.head;
        let locked = (on != NONE) as u8 * self.lock_bits;
        let busy = on & cell.res & a.open & self.edge_head[a.edge as usize] != NONE;
        let listed = busy & (locked == 0);
        let fl = (self.prev == a.to) as u8 | locked | ((listed as u8) * UNCHECKED);
        (fl, cell.last)
    }

    /// Flags every candidate and packs the free ones into `free_local` in arc order (always
    /// written, kept by advancing the count); returns their count and whether any is
    /// UNCHECKED.
    #[inline(always)]
    fn packed(&self, flags: &mut [u8], free_local: &mut [u32]) -> (usize, bool) {
        let mut count = 0;
        let mut listed = 0;
        for (l, f) in flags.iter_mut().enumerate() {
            let (fl, _) = self.flag(l);
            *f = fl;
            listed |= fl;
            free_local[count] = l as u32;
            count += (fl == 0) as usize;
        }
        (count, listed & UNCHECKED != 0)
    }

    /// [`Pass::scored`] with the scores of a policy's per-arc tables ([`Linear`]) at step
    /// `now` (c the step seconds), in one place for every caller: the same bits.
    #[inline(always)]
    fn linear(&self, out: PassOut<'_>, lin: Linear<'_>, now: f64, c: f64) -> (usize, bool) {
        per_linear!(lin, now, c, |terms, score| self.scored(out, terms, score))
    }

    /// [`Pass::masked`] with the scores of a policy's per-arc tables, as [`Pass::linear`].
    #[inline(always)]
    fn linear_masked<const TOTALS: bool>(
        &self,
        masked: &mut [f64],
        lin: Linear<'_>,
        now: f64,
        c: f64,
    ) -> (f64, usize, bool) {
        per_linear!(lin, now, c, |terms, score| self
            .masked::<TOTALS, _, _>(masked, terms, score))
    }

    /// The usual decision's pass, under the lock and without flags: every candidate's
    /// score if it is free (negative counted as 0), else 0, in arc order, into `masked`,
    /// or with `TOTALS` the running total after it (for [`prefix_pick`]); returns the
    /// total of the free scores (summed in arc order: adding 0 leaves the sum as a sum of
    /// the free ones alone would be, bit for bit), the last free candidate (0: none), and
    /// whether any candidate is UNCHECKED, as [`Pass::scored`] finds them.
    #[inline(always)]
    fn masked<const TOTALS: bool, T, F: Fn(T, f64) -> f64>(
        &self,
        masked: &mut [f64],
        terms: impl Iterator<Item = T>,
        score: F,
    ) -> (f64, usize, bool) {
        debug_assert!(self.lock_bits != 0);
        match (self.edges_clear, self.corridors) {
            (true, false) => self.masked_as::<TOTALS, true, false, T, F>(masked, terms, score),
            (true, true) => self.masked_as::<TOTALS, true, true, T, F>(masked, terms, score),
            (false, false) => self.masked_as::<TOTALS, false, false, T, F>(masked, terms, score),
            (false, true) => self.masked_as::<TOTALS, false, true, T, F>(masked, terms, score),
        }
    }

    /// [`Pass::masked`] for a pass that knows whether nobody flies to the deciding UAV's
    /// node (`CLEAR`: no edge read, as in [`Pass::scored`]) and whether the site has a
    /// corridor (without, neither `open` nor the reservations read: the AND of the heads
    /// is the head alone, and with `CLEAR` no candidate is UNCHECKED).
    #[inline(always)]
    fn masked_as<
        const TOTALS: bool,
        const CLEAR: bool,
        const CORRIDORS: bool,
        T,
        F: Fn(T, f64) -> f64,
    >(
        &self,
        masked: &mut [f64],
        terms: impl Iterator<Item = T>,
        score: F,
    ) -> (f64, usize, bool) {
        let (mut total, mut last_free, mut listed) = (0.0, 0, false);
        for (((l, a), t), out) in self.hops.iter().enumerate().zip(terms).zip(masked) {
            let cell = &self.nodes[a.to as usize];
            let mut busy = cell.head;
            if CORRIDORS {
                busy &= cell.res & a.open;
            }
            if !CLEAR {
                busy &= self.edge_head[a.edge as usize];
            }
            let meets = busy != NONE;
            listed |= meets & (cell.head == NONE);
            let free = !meets & (a.to != self.prev);
            // Times 1 or 0, not a select: LLVM makes a select (or a mask) a branch, a coin
            // toss here. Exact for a free one; 0 (or NaN from an infinite score, which the
            // caller's check of the total sends to `decide`) for the others.
            let sc = score(t, cell.last).max(0.0) * (free as u8 as f64);
            total += sc;
            *out = if TOTALS { total } else { sc };
            // Unused with `TOTALS` ([`prefix_pick`] picks a candidate), and left out then.
            last_free = if free { l } else { last_free };
        }
        (total, last_free, listed)
    }

    /// Scores every candidate and packs the free ones into `free_local` and `free_score`
    /// (their scores, negative counted as 0) in arc order (always written, kept by
    /// advancing the count). Returns their count and whether any candidate is UNCHECKED
    /// (meets someone, unlocked), as [`Pass::flag`] would flag it. With `flagged`, every
    /// candidate's flags and score are kept too; without, free is neither taboo nor
    /// meeting anyone (which leaves it unlocked too), and no flag is written. `terms`
    /// gives each arc's terms of its score, in order (zipped, not indexed: no bounds check
    /// per candidate).
    #[inline(always)]
    fn scored<T, F: Fn(T, f64) -> f64>(
        &self,
        (free_local, free_score, flagged): PassOut<'_>,
        terms: impl Iterator<Item = T>,
        score: F,
    ) -> (usize, bool) {
        let (mut count, mut listed) = (0, false);
        if let Some((flags, scores)) = flagged {
            for (((l, f), s), t) in flags
                .iter_mut()
                .enumerate()
                .zip(scores.iter_mut())
                .zip(terms)
            {
                let (fl, last) = self.flag(l);
                *f = fl;
                listed |= fl & UNCHECKED != 0;
                let sc = score(t, last).max(0.0);
                *s = sc;
                free_local[count] = l as u32;
                free_score[count] = sc;
                count += (fl == 0) as usize;
            }
            return (count, listed);
        }
        // Without flags only under the lock (`Builder::decide`): a candidate someone flies
        // to is locked, so only one that meets someone else is UNCHECKED.
        debug_assert!(self.lock_bits != 0);
        if self.edges_clear {
            // Nobody flies to this node, so whoever flies one of its edges flies to the
            // other end and is in that node's list: the edge need not be read (on a large
            // site, a miss per candidate). An arc whose check is never skipped has `open`
            // 0.
            for ((l, a), t) in self.hops.iter().enumerate().zip(terms) {
                let cell = &self.nodes[a.to as usize];
                let meets = cell.head & cell.res & a.open != NONE;
                listed |= meets & (cell.head == NONE);
                free_local[count] = l as u32;
                free_score[count] = score(t, cell.last).max(0.0);
                count += (!meets & (a.to != self.prev)) as usize;
            }
            return (count, listed);
        }
        for ((l, a), t) in self.hops.iter().enumerate().zip(terms) {
            let cell = &self.nodes[a.to as usize];
            let meets = cell.head & cell.res & a.open & self.edge_head[a.edge as usize] != NONE;
            listed |= meets & (cell.head == NONE);
            free_local[count] = l as u32;
            free_score[count] = score(t, cell.last).max(0.0);
            count += (!meets & (a.to != self.prev)) as usize;
        }
        (count, listed)
    }
}

/// `decide`'s roulette over every candidate, with 0 for those not free: r - 0 is r, so r
/// takes the same values at the free ones, and the count of steps that leave it >= 0 is
/// the index of the first free one that takes it below (`len`, for the caller's last free
/// one, when rounding leaves r >= 0 to the end). One trip count, the pass's: a loop over
/// the free ones ends at a count the predictor cannot know.
#[inline(always)]
fn roulette_masked(masked: &[f64], mut r: f64) -> usize {
    let mut j = 0;
    for &sc in masked {
        r -= sc;
        j += (r >= 0.0) as usize;
    }
    j
}

/// [`roulette_masked`]'s count, from the running totals of the same scores (`totals`,
/// summed in arc order from 0, `total` the last), where the totals decide it, and it is
/// then a candidate (below `len`); `None` where a total lies too near r (then only the
/// chain itself tells).
///
/// Why: the roulette subtracts the scores one after the other from r, a chain of
/// dependent subtractions each decision waits for; the totals' comparisons with r do not
/// depend on each other. They may disagree with the chain only by rounding: after i + 1
/// steps the chain holds r - S_i within (i + 1) u T and the running total is S_i within
/// i u T (S_i the exact sum, T the total, u = 2^-53; every value the two meet is at most
/// about T), so a total further than 4 L u T from r (L candidates) is on the side of r
/// the chain's value is. The totals never fall, so those on either side of r are a prefix
/// and the rest, and only the two either side of r need the margin; it is taken as 8 L u
/// T, twice that, for the rounding of the margin and of the differences: a draw falls
/// inside it with a chance of about 16 L u (2 10^-14 for nine candidates; estimated, not
/// counted).
///
/// `floored` holds a floor first, -inf, then the totals: the total below r is then read
/// without a branch on whether there is one (r falls below the first total about one
/// decision in eight on the paper's site, at random: a branch the predictor loses).
#[inline(always)]
fn prefix_pick(floored: &[f64], r: f64, total: f64) -> Option<usize> {
    let totals = floored.get(1..)?;
    let mut j = 0;
    for &p in totals {
        j += (p <= r) as usize;
    }
    let margin = total * (totals.len() as f64 * PICK_MARGIN);
    let below = r - floored[j];
    let above = floored.get(j + 1)? - r;
    // A margin below the normal range would lose its relative precision.
    (below > margin && above > margin && margin >= f64::MIN_POSITIVE).then_some(j)
}

/// 8 u = 2^-50, [`prefix_pick`]'s margin a candidate, as a fraction of the total.
const PICK_MARGIN: f64 = 1.0 / (1u64 << 50) as f64;

/// Every candidate's score into `scores`, non-negative, unless `every` says they are there
/// already: for the rare paths that rank all candidates, not only the free ones.
fn score_every<P: Policy + ?Sized>(
    policy: &mut P,
    d: &Decision<'_>,
    base: usize,
    arcs: &[Arc],
    scores: &mut [f64],
    every: &mut bool,
) {
    if !*every {
        policy.score_all(d, base, arcs, scores);
        for s in scores.iter_mut() {
            *s = s.max(0.0);
        }
        *every = true;
    }
}

/// Writes into `paths` (rows of `k` steps) the flight of UAV `m` from task node `i` along
/// `a` (edge `e`) decided at step `k0`: its virtual nodes, then its end, up to the horizon.
fn fly(paths: &mut [u32], k: usize, m: usize, k0: u32, i: u32, a: &Arc, e: &DiscreteEdge) {
    let row = &mut paths[m * k..(m + 1) * k];
    let end = (k0 as usize + a.segments as usize).min(k - 1);
    let span = &mut row[k0 as usize + 1..=end];
    // Virtual nodes are numbered from end `a` towards `b` (`DiscreteEdge::node_at`).
    let inner = a.segments as usize - 1;
    let (virt, tail) = span.split_at_mut(inner.min(span.len()));
    if i == e.a {
        for (t, slot) in virt.iter_mut().enumerate() {
            *slot = e.first_virtual + t as u32;
        }
    } else {
        for (t, slot) in virt.iter_mut().enumerate() {
            *slot = e.first_virtual + (inner - 1 - t) as u32;
        }
    }
    if let Some(slot) = tail.first_mut() {
        *slot = a.to;
    }
}

/// What the feasibility check of a candidate reads: the other UAVs' flights and the
/// reservations, borrowed from the builder for one decision.
struct Traffic<'a> {
    nodes: &'a [NodeCell],
    edge_head: &'a [u32],
    arrive: &'a [u32],
    fleet: &'a [Flight],
    corridors: &'a Corridors,
    horizon: usize,
}

impl Traffic<'_> {
    /// Conflicts of UAV `m` at task node `i` flying `a` (flat index `arc`) at step `k0`, and
    /// whether it enters an occupied dead-end corridor. Out of line: most candidates meet
    /// nobody and never come here, which keeps the candidate loop small.
    #[inline(never)]
    fn conflicts(&self, a: &Arc, arc: usize, i: u32, k0: u32, m: usize) -> (u32, bool) {
        let horizon = self.horizon;
        let arrival = k0 + a.segments;
        let mut conflicts = 0;
        // Conflicts after the horizon are no conflicts: the plan ends before them.
        if (arrival as usize) < horizon {
            conflicts += self.arrivals(a.to, arrival, m);
        }
        let mut o = self.edge_head[a.edge as usize];
        while o != NONE {
            let ou = o as usize;
            let other = &self.fleet[ou];
            let meets_in_time = if other.from != i {
                // Opposite directions meet at step (s + k0 + d') / 2, on a node when the
                // sum is even, on a segment when it is odd; both count up to step K.
                // (`depart` wraps below 0 for a flight begun before step 1.)
                (a.segments.wrapping_add(k0).wrapping_add(other.depart) as usize)
                    <= 2 * (horizon - 1)
            } else {
                other.depart == k0
            };
            if meets_in_time {
                conflicts += 1;
            }
            o = other.edge_next;
        }
        // Into a corridor from its mouth: the return to the mouth is already fixed.
        let trip = self.corridors.round_trip[arc];
        if trip > 0 && ((k0 + trip) as usize) < horizon {
            conflicts += self.arrivals(i, k0 + trip, m);
        }
        let corridor = self.corridors.arc[arc];
        let trap = corridor != NONE && self.corridors.occupied(self.fleet, corridor, m);
        (conflicts, trap)
    }

    /// UAVs other than `m` arriving at `node` at `step`, reservations included.
    fn arrivals(&self, node: u32, step: u32, m: usize) -> u32 {
        let mut n = 0;
        let cell = &self.nodes[node as usize];
        let mut o = cell.head;
        while o != NONE {
            if self.arrive[o as usize] == step {
                n += 1;
            }
            o = self.fleet[o as usize].node_next;
        }
        n + reserved(cell.res, self.fleet, step, m)
    }
}

// A loop plan's homecoming (`crate::home`). Kept apart from the candidate loop: it runs
// only in the last steps of a loop plan.
impl Builder {
    /// Flags the candidates of UAV `m` at step `k0` that would lose its way home, and packs
    /// the free ones again; returns their total score and count.
    #[cold]
    #[inline(never)]
    fn keep_home(&mut self, m: usize, k0: u32, arcs: &[Arc]) -> (f64, u32) {
        let Some(home) = &self.home else {
            return (0.0, 0);
        };
        let (mut total, mut count) = (0.0, 0u32);
        for (l, a) in arcs.iter().enumerate() {
            if !home.allows(m, k0, a.to, a.segments) {
                self.flags[l] |= AWAY;
            }
            if self.flags[l] == 0 {
                self.free_local[count as usize] = l as u32;
                self.free_score[count as usize] = self.scores[l];
                total += self.scores[l];
                count += 1;
            }
        }
        (total, count)
    }
}

// Starting from a state (`Instance::state`: continuing or replanning a flown plan). Kept
// apart from the construction loop: it only sets the builder up before the first step.
impl Builder {
    /// Carries each task node's waiting over (its last visit lies before step 1), and sends
    /// a UAV that stands on a virtual node at step 1 on to the end of its edge: that flight
    /// is committed, not a decision, and other UAVs see it as any flight.
    fn start_from_state(&mut self, problem: &Problem) {
        let inst = &problem.instance;
        let Some(state) = inst.state.as_ref() else {
            return;
        };
        for (j, cell) in self.nodes.iter_mut().enumerate() {
            cell.last = -(inst.initial_waiting(j) as f64);
        }
        let k = self.horizon;
        for m in 0..self.uavs {
            let s = inst.starts[m];
            let q = state.previous(m);
            if inst.is_task(s) {
                if let Some(q) = q.filter(|&q| inst.is_task(q)) {
                    self.fleet[m].prev = q;
                }
                continue;
            }
            // `check_problem` refuses a virtual start without the node before it.
            let (Some(q), Some(e_idx)) = (q, problem.graph.edge_of_virtual(s)) else {
                continue;
            };
            let e = problem.graph.edge(e_idx);
            let off_a = s - e.first_virtual + 1;
            let (from, done) = if e.node_at(e.a, off_a - 1) == q {
                (e.a, off_a)
            } else {
                (e.b, e.segments - off_a)
            };
            let to = e.other(from);
            let left = e.segments - done;
            let row = &mut self.paths[m * k..(m + 1) * k];
            let end = (left as usize).min(k.saturating_sub(1));
            for (t, slot) in row.iter_mut().enumerate().take(end + 1).skip(1) {
                *slot = e.node_at(from, done + t as u32);
            }
            self.fleet[m] = Flight {
                prev: from,
                from,
                target: to,
                edge: e_idx,
                depart: 0u32.wrapping_sub(done),
                ..Flight::default()
            };
            self.arrive[m] = left;
            self.fleet[m].edge_next = self.edge_head[e_idx as usize];
            self.edge_head[e_idx as usize] = m as u32;
            self.fleet[m].node_next = self.nodes[to as usize].head;
            self.nodes[to as usize].head = m as u32;
        }
    }
}

impl Corridors {
    /// Whether a UAV other than `m` is inside corridor `c`: standing on or flying to one of
    /// its nodes (`target`), or flying one of its edges (`edge`). O(M), and only for arcs
    /// that enter a corridor.
    fn occupied(&self, fleet: &[Flight], c: u32, m: usize) -> bool {
        fleet.iter().enumerate().any(|(o, f)| {
            o != m
                && (self.node[f.target as usize] == c
                    || (f.edge != NONE && self.edge[f.edge as usize] == c))
        })
    }
}

/// Dead-end corridors of G: from every node of degree 1, the chain of degree-2 nodes up
/// to the first node of degree 3 or more. A graph that is one path has none longer than
/// its end edges (two ends would claim the same chain).
#[derive(Debug, Clone)]
struct Corridors {
    /// Per task node: the corridor it lies in (the branch node at its mouth excluded).
    node: Vec<u32>,
    /// Per edge of G: the corridor it belongs to.
    edge: Vec<u32>,
    /// Per arc: the corridor it flies into, towards the dead end.
    arc: Vec<u32>,
    /// Per arc from a corridor's mouth into it: the steps of the round trip to the dead end
    /// and back (a UAV inside cannot turn, nobody else may enter); 0 for other arcs.
    round_trip: Vec<u32>,
    /// Per arc: it enters a corridor or reserves a return, so its check is never skipped.
    special: Vec<bool>,
    /// Some arc is special: the site has a corridor.
    any: bool,
}

impl Corridors {
    fn new(g: &omaco_graph::Discretised) -> Self {
        let n = g.task_count();
        let mut c = Corridors {
            node: vec![NONE; n],
            edge: vec![NONE; g.edges().len()],
            arc: vec![NONE; g.arc_count()],
            round_trip: vec![0; g.arc_count()],
            special: Vec::new(),
            any: false,
        };
        let mut id = 0u32;
        for leaf in (0..n as u32).filter(|&v| g.arcs(v).len() == 1) {
            // Walk inwards: (node, arc from the node further in towards it).
            let mut chain = vec![leaf];
            let mut prev = leaf;
            let mut cur = g.arcs(leaf)[0].to;
            while g.arcs(cur).len() == 2 && cur != leaf {
                chain.push(cur);
                let next = g
                    .arcs(cur)
                    .iter()
                    .find(|a| a.to != prev)
                    .map_or(prev, |a| a.to);
                prev = cur;
                cur = next;
            }
            if g.arcs(cur).len() == 1 {
                // A path graph: keep only the end edge.
                chain.truncate(1);
                cur = g.arcs(leaf)[0].to;
            }
            if chain.iter().any(|&v| c.node[v as usize] != NONE) {
                continue;
            }
            // chain[0] is the dead end; chain[t + 1] (or the mouth `cur`) leads into chain[t].
            let mut segments = 0;
            let mut mouth_arc = None;
            for (t, &v) in chain.iter().enumerate() {
                c.node[v as usize] = id;
                let outer = chain.get(t + 1).copied().unwrap_or(cur);
                let base = g.arc_offset(outer);
                if let Some(l) = g.arcs(outer).iter().position(|a| a.to == v) {
                    c.arc[base + l] = id;
                    c.edge[g.arcs(outer)[l].edge as usize] = id;
                    segments += g.arcs(outer)[l].segments;
                    mouth_arc = Some(base + l);
                }
            }
            if let Some(a) = mouth_arc {
                c.round_trip[a] = 2 * segments;
            }
            id += 1;
        }
        c.special = c
            .arc
            .iter()
            .zip(&c.round_trip)
            .map(|(&corridor, &trip)| corridor != NONE || trip > 0)
            .collect();
        c.any = c.special.contains(&true);
        c
    }
}

/// Reservations at `node` for step `step` held by UAVs other than `m`.
fn reserved(head: u32, fleet: &[Flight], step: u32, m: usize) -> u32 {
    let mut n = 0;
    let mut o = head;
    while o != NONE {
        let f = &fleet[o as usize];
        if f.res_step == step && o as usize != m {
            n += 1;
        }
        o = f.res_next;
    }
    n
}

/// The fleets from which the event loop reads a [`Calendar`] rather than scanning every
/// UAV's arrival per event: below it the scan, without a branch, is the cheaper (the
/// paper's ten UAVs: 22.7 against 27.0 ms a Table 1 run), above it the calendar (fifty
/// UAVs: a seventh fewer instructions a construction, and 6 to 9 % off a run on one
/// thread; `docs/performance.md`, round twelve).
pub const CALENDAR_FROM_UAVS: usize = 32;

/// The next event of a construction of horizon `k` from every UAV's arrival step: its
/// step, the count of UAVs arriving then, written into `due` in index order, and the first
/// of them; `None` when none comes before the horizon. One pass without a branch per UAV:
/// an earlier step than the least so far starts the list again, the same step extends it.
#[inline(always)]
fn next_arrival(arrive: &[u32], due: &mut [u32], k: usize) -> Option<(u32, usize, usize)> {
    let mut k0 = u32::MAX;
    let mut n = 0;
    let mut first = 0;
    for (m, &a) in arrive.iter().enumerate() {
        n = if a < k0 { 0 } else { n };
        first = if a < k0 { m } else { first };
        due[n] = m as u32;
        n += (a <= k0) as usize;
        k0 = k0.min(a);
    }
    ((k0 as usize) < k).then_some((k0, n, first))
}

/// The arrivals of a construction before its horizon, by step: a ring of `mask + 1` steps
/// (64 at least) of `per_step` words, a bit per UAV, and a bit per step of the ring that
/// has any (`steps`). The next event is the next step whose bit is set, found a word at a
/// time, and its UAVs in index order are their bits in order. A flight lasts at most the
/// longest edge's steps, fewer than the ring's, so no two steps pending share a slot.
/// Against [`next_arrival`]'s scan of every UAV, O(fleet) an event, it costs O(due), plus a
/// word of the ring per 64 steps.
#[derive(Debug, Clone)]
struct Calendar {
    bits: Vec<u64>,
    steps: Vec<u64>,
    per_step: usize,
    mask: usize,
    horizon: usize,
    /// Arrivals in the ring.
    pending: usize,
}

impl Calendar {
    /// For `uavs` UAVs, a horizon of `horizon` steps and flights of at most `longest`.
    fn new(uavs: usize, horizon: usize, longest: u32) -> Self {
        // More steps than any flight that ends before the horizon takes.
        let steps = ((longest.max(1) as usize).min(horizon.max(1)) + 1)
            .next_power_of_two()
            .max(64);
        let per_step = uavs.div_ceil(64);
        Calendar {
            bits: vec![0; steps * per_step],
            steps: vec![0; steps / 64],
            per_step,
            mask: steps - 1,
            horizon,
            pending: 0,
        }
    }

    fn clear(&mut self) {
        self.bits.fill(0);
        self.steps.fill(0);
        self.pending = 0;
    }

    /// UAV `m` arrives at step `at`: an event if before the horizon (past it none is
    /// taken). At most one arrival a UAV is pending.
    #[inline(always)]
    fn schedule(&mut self, m: usize, at: u32) {
        if (at as usize) < self.horizon {
            let p = at as usize & self.mask;
            let slot = p * self.per_step + m / 64;
            debug_assert!(self.bits[slot] & (1 << (m % 64)) == 0);
            self.bits[slot] |= 1 << (m % 64);
            self.steps[p / 64] |= 1 << (p % 64);
            self.pending += 1;
        }
    }

    /// The next event at or after `step`: its step, the count of UAVs due then, written
    /// into `due` in index order and taken out of the ring, and the first of them; `step`
    /// left past it. `None` once nothing is pending.
    #[inline(always)]
    fn next(&mut self, step: &mut usize, due: &mut [u32]) -> Option<(u32, usize, usize)> {
        if self.pending == 0 {
            return None;
        }
        // The first step set at or after `step` in the ring's order, which is time order:
        // every pending step lies within a ring's length after it.
        // Bounded by the ring's words and one more (the first's bits before `from`): a ring
        // that had lost its count would end the construction, not spin.
        let from = *step & self.mask;
        let mut p = from;
        let mut words = self.steps.len() + 1;
        loop {
            let later = self.steps[p / 64] >> (p % 64);
            if later != 0 {
                p += later.trailing_zeros() as usize;
                break;
            }
            words -= 1;
            if words == 0 {
                debug_assert!(false, "{} arrivals pending, none in the ring", self.pending);
                return None;
            }
            p = ((p / 64 + 1) * 64) & self.mask;
        }
        self.steps[p / 64] &= !(1 << (p % 64));
        let k0 = (*step + (p.wrapping_sub(from) & self.mask)) as u32;
        *step = k0 as usize + 1;
        let slot = p * self.per_step;
        let mut n = 0;
        for (w, word) in self.bits[slot..slot + self.per_step].iter_mut().enumerate() {
            let mut bits = std::mem::take(word);
            while bits != 0 {
                due[n] = (w * 64) as u32 + bits.trailing_zeros();
                n += 1;
                bits &= bits - 1;
            }
        }
        self.pending -= n;
        Some((k0, n, due[0] as usize))
    }
}

/// Removes UAV `m` from the list starting at `head`, linked by the field `next` of each
/// flight.
#[inline(always)]
fn unlink(head: &mut u32, fleet: &mut [Flight], m: usize, next: impl Fn(&mut Flight) -> &mut u32) {
    let mut cur = *head;
    if cur == m as u32 {
        let own = next(&mut fleet[m]);
        *head = *own;
        *own = NONE;
        return;
    }
    while cur != NONE {
        let n = *next(&mut fleet[cur as usize]);
        if n == m as u32 {
            let own = std::mem::replace(next(&mut fleet[m]), NONE);
            *next(&mut fleet[cur as usize]) = own;
            return;
        }
        cur = n;
    }
}

/// Picks among the candidates that pass `ok`; `None` when none does. A zero or
/// non-finite total score falls back to a uniform choice, so a choice always exists.
fn choose(
    cands: &[Candidate],
    selection: Selection,
    rng: &mut Rng,
    ok: impl Fn(&Candidate) -> bool,
) -> Option<usize> {
    let mut count = 0u32;
    let mut total = 0.0;
    let mut best = f64::NEG_INFINITY;
    for c in cands.iter().filter(|c| ok(c)) {
        count += 1;
        total += c.score;
        best = best.max(c.score);
    }
    if count == 0 {
        return None;
    }
    let uniform = |rng: &mut Rng, pred: &dyn Fn(&Candidate) -> bool, n: u32| {
        let mut r = rng.random_range(0..n);
        for c in cands.iter().filter(|c| pred(c)) {
            if r == 0 {
                return c.local as usize;
            }
            r -= 1;
        }
        unreachable!("r < number of matching candidates")
    };
    match selection {
        Selection::Roulette if total > 0.0 && total.is_finite() => {
            let mut r = rng.random::<f64>() * total;
            let mut last = 0;
            for c in cands.iter().filter(|c| ok(c)) {
                last = c.local as usize;
                r -= c.score;
                if r < 0.0 {
                    return Some(last);
                }
            }
            Some(last)
        }
        Selection::Max => {
            let ties = cands.iter().filter(|c| ok(c) && c.score == best).count() as u32;
            Some(uniform(rng, &|c| ok(c) && c.score == best, ties))
        }
        Selection::Roulette => Some(uniform(rng, &|c| ok(c), count)),
    }
}

#[cfg(test)]
mod tests {
    use omaco_graph::{Discretised, EdgeInput, Node, Topology};

    use super::{Corridors, Flight, NONE};

    /// A triangle 0-1-2 with an arm 2-3-4 (4 a dead end) and a leaf 5 on node 0.
    fn graph() -> Discretised {
        let nodes = (0..6)
            .map(|i| Node {
                id: i.to_string(),
                x: (i * 100) as f64,
                y: ((i * 37) % 5 * 60) as f64,
            })
            .collect();
        let e = |a, b| EdgeInput { a, b, length: None };
        let t = Topology::new(
            nodes,
            &[e(0, 1), e(1, 2), e(0, 2), e(2, 3), e(3, 4), e(0, 5)],
        )
        .unwrap();
        Discretised::new(&t, 40.0).unwrap()
    }

    #[test]
    fn corridors_run_from_dead_ends_to_the_first_branch() {
        let g = graph();
        let c = Corridors::new(&g);
        let arc = |from: u32, to: u32| {
            let l = g.arcs(from).iter().position(|a| a.to == to).unwrap();
            c.arc[g.arc_offset(from) + l]
        };
        // Arm 2-3-4: nodes 3 and 4 are inside, 2 is the mouth.
        assert_ne!(c.node[4], NONE);
        assert_eq!(c.node[3], c.node[4]);
        assert_eq!(c.node[2], NONE);
        assert_eq!(arc(2, 3), c.node[4]);
        assert_eq!(arc(3, 4), c.node[4]);
        assert_eq!(arc(3, 2), NONE, "leaving a corridor is never a trap");
        // Leaf 5 on node 0 is a corridor of its own.
        assert_ne!(c.node[5], NONE);
        assert_ne!(c.node[5], c.node[4]);
        assert_eq!(arc(0, 5), c.node[5]);
        // The triangle is not a dead end.
        assert_eq!(arc(0, 1), NONE);
        assert_eq!(arc(1, 2), NONE);
        // Occupancy: a UAV flying to node 3 is inside the arm; one at node 1 is not.
        let edge_23 = g.arcs(2).iter().find(|a| a.to == 3).unwrap().edge;
        let fleet = |uavs: [(u32, u32); 2]| {
            uavs.map(|(target, edge)| Flight {
                target,
                edge,
                ..Flight::default()
            })
        };
        assert!(c.occupied(&fleet([(0, NONE), (3, edge_23)]), c.node[4], 0));
        assert!(!c.occupied(&fleet([(0, NONE), (1, NONE)]), c.node[4], 0));
        assert!(
            !c.occupied(&fleet([(3, edge_23), (1, NONE)]), c.node[4], 0),
            "itself does not count"
        );
    }

    #[test]
    fn a_path_graph_keeps_only_its_end_edges() {
        let nodes = (0..4)
            .map(|i| Node {
                id: i.to_string(),
                x: (i * 100) as f64,
                y: 0.0,
            })
            .collect();
        let e = |a, b| EdgeInput { a, b, length: None };
        let t = Topology::new(nodes, &[e(0, 1), e(1, 2), e(2, 3)]).unwrap();
        let g = Discretised::new(&t, 40.0).unwrap();
        let c = Corridors::new(&g);
        assert_ne!(c.node[0], NONE);
        assert_ne!(c.node[3], NONE);
        assert_eq!(c.node[1], NONE);
        assert_eq!(c.node[2], NONE);
    }
}

#[cfg(test)]
mod record_tests {
    use omaco_model::Scenario;

    use super::{Builder, Moves};
    use crate::rng;

    /// A policy that likes every move the same: the roulette picks uniformly.
    struct Flat;

    impl super::Policy for Flat {
        fn score(&mut self, _: &super::Decision<'_>, _: usize, _: &omaco_graph::Arc) -> f64 {
            1.0
        }
    }

    fn incomplete15() -> omaco_model::Problem {
        Scenario::builtin("paper-incomplete-15")
            .unwrap()
            .problem()
            .unwrap()
    }

    /// A weight per arc, scored in the builder's pass ([`super::Linear::W`]).
    struct Table(Vec<f64>);

    impl super::Policy for Table {
        fn score(
            &mut self,
            _: &super::Decision<'_>,
            arc_index: usize,
            _: &omaco_graph::Arc,
        ) -> f64 {
            self.0[arc_index]
        }

        fn linear(&self, _: usize, base: usize, len: usize) -> Option<super::Linear<'_>> {
            Some(super::Linear::W(&self.0[base..base + len]))
        }
    }

    /// The edges of every move of the last construction, from its log.
    fn flown_edges(b: &Builder, problem: &omaco_model::Problem) -> Vec<(u32, u32)> {
        let mut at: Vec<u32> = problem.instance.starts.clone();
        b.log()
            .iter()
            .map(|l| {
                let a = problem.graph.arcs(at[l.uav as usize])[l.local as usize];
                at[l.uav as usize] = a.to;
                (l.uav, a.edge)
            })
            .collect()
    }

    /// The hints of large sites (`prefetch`) read nothing back: the same construction
    /// with them forced on a small site, where they never run otherwise.
    #[test]
    fn prefetch_hints_leave_the_construction_as_it_is() {
        let problem = incomplete15();
        let mut b = Builder::new(&problem);
        assert!(!b.prefetch, "a small site is below the gate");
        // Flat has no per-arc table; Table's row is hinted too.
        let arcs = problem.graph.arc_count();
        let mut table = Table((0..arcs).map(|a| 1.0 + (a % 7) as f64).collect());
        let policies: [&mut dyn super::Policy; 2] = [&mut Flat, &mut table];
        for policy in policies {
            let mut logs = Vec::new();
            for prefetch in [false, true] {
                b.prefetch = prefetch;
                b.build(&problem, &mut *policy, true, &mut rng::stream(7, 0, 0));
                logs.push(b.log().to_vec());
            }
            assert!(!logs[0].is_empty());
            assert_eq!(logs[0], logs[1]);
        }
    }

    #[test]
    fn moves_are_recorded_as_asked() {
        let problem = incomplete15();
        let mut b = Builder::new(&problem);
        for record in [Moves::All, Moves::Edges, Moves::Nothing] {
            b.record_moves(&problem, record);
            // Two constructions each: the second must not see the first's edges as used.
            for seed in 1..=2 {
                b.build(&problem, &mut Flat, true, &mut rng::stream(seed, 0, 0));
                let every = flown_edges(&b, &problem);
                let want: Vec<(u32, u32)> = match record {
                    Moves::All => every,
                    Moves::Edges => {
                        let mut seen = std::collections::HashSet::new();
                        every
                            .iter()
                            .filter(|&&(_, e)| seen.insert(e))
                            .map(|&(_, e)| (0, e))
                            .collect()
                    }
                    Moves::Nothing => Vec::new(),
                };
                assert!(record == Moves::Nothing || !want.is_empty());
                assert_eq!(b.moves(), &want[..], "{record:?}, seed {seed}");
            }
        }
    }
}

#[cfg(test)]
mod pick_tests {
    use proptest::prelude::*;

    use super::{prefix_pick, roulette_masked};

    /// The running totals of `scores`, summed as the pass sums them, after the floor
    /// `prefix_pick` reads first.
    fn totals(scores: &[f64]) -> Vec<f64> {
        let mut t = 0.0;
        [f64::NEG_INFINITY]
            .into_iter()
            .chain(scores.iter().map(|&s| {
                t += s;
                t
            }))
            .collect()
    }

    /// A score as a decision meets them: 0 for a candidate not free, else across many
    /// scales, with ties.
    fn score() -> impl Strategy<Value = f64> {
        prop_oneof![
            Just(0.0),
            Just(1.0),
            (1e-12f64..1e12),
            (-300i32..300).prop_map(|e| 2f64.powi(e)),
            (0.0f64..1.0).prop_map(|x| x * 1e-300),
        ]
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(4096))]
        /// Wherever the totals decide, they pick what the chain of subtractions picks: for
        /// a draw anywhere, and for draws on a total or a rounding step beside one, where
        /// only the chain may decide.
        #[test]
        fn the_totals_pick_what_the_chain_picks(
            scores in prop::collection::vec(score(), 1..12),
            u in 0.0f64..1.0,
            at in 0usize..12,
            nudge in -12i32..=12,
        ) {
            // Some free candidate: a total above 0.
            let scores: Vec<f64> = scores.iter().copied().chain([1e-9]).collect();
            let t = totals(&scores);
            let total = *t.last().unwrap();
            // A few of the total's rounding steps from a total: where the two may disagree.
            let near = t[1 + at % (t.len() - 1)] + nudge as f64 * total * 2f64.powi(-54);
            for r in [u * total, near.clamp(0.0, total)] {
                if let Some(j) = prefix_pick(&t, r, total) {
                    prop_assert_eq!(j, roulette_masked(&scores, r), "r {} totals {:?}", r, t);
                }
            }
        }
    }

    /// The totals decide almost every draw (else the shortcut would be a second chain),
    /// and refuse one on a total.
    #[test]
    fn the_totals_decide_all_but_draws_at_a_total() {
        let scores = [0.3, 0.0, 1.7, 2.2, 0.0, 0.9, 4.1, 0.25, 1.0];
        let t = totals(&scores);
        let total = t[t.len() - 1];
        let mut decided = 0;
        for k in 0..10_000 {
            let r = (k as f64 + 0.5) / 10_000.0 * total;
            if let Some(j) = prefix_pick(&t, r, total) {
                assert_eq!(j, roulette_masked(&scores, r));
                decided += 1;
            }
        }
        assert_eq!(decided, 10_000);
        assert_eq!(prefix_pick(&t, t[3], total), None);
        assert_eq!(prefix_pick(&t, total, total), None);
        assert_eq!(
            prefix_pick(&[f64::NEG_INFINITY, 1e-310], 5e-311, 1e-310),
            None
        );
        assert_eq!(prefix_pick(&[f64::NEG_INFINITY], 0.0, 1.0), None);
    }
}
