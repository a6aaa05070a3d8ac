//! The ant-colony family of section 3, as swappable parts.
//!
//! OMACO and classic ACO are two named [`ColonyConfig`]s; every combination of the parts
//! runs, so an ablation is a loop over configurations.

use std::sync::{Mutex, MutexGuard, PoisonError, RwLock};

use omaco_graph::Arc;
use omaco_model::{Costs, Pheromone, Plan, Problem, SolverTable};
use rayon::prelude::*;
use serde_json::{Map, Value, json};

use crate::locality::{LOCALITY_FROM, Renumbered};
use crate::rules::{BuildStats, Builder, Decision, Linear, Moves, Policy};
use crate::{Error, History, Observer, Outcome, Planner, rng};

/// The heuristic η of the transition rule.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Heuristic {
    /// (17): η_ij = 1 / (T_j d_ij).
    PeriodDistance,
    /// Classic: η_ij = 1 / d_ij.
    Distance,
}

/// What an ant lays on the edges it used.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Deposit {
    /// (21): Q / J_z.
    InverseCost,
    /// Classic: Q / L, L the metres flown (by the UAV for per-UAV matrices, by the fleet
    /// for a shared one).
    PathLength,
}

/// One pheromone matrix per UAV (multi-colony) or one for the fleet: the two readings
/// of `model.md`, `pheromone = "per-uav"` and `"shared"` (the default).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Layout {
    PerUav,
    Shared,
}

impl From<Pheromone> for Layout {
    fn from(p: Pheromone) -> Self {
        match p {
            Pheromone::Shared => Layout::Shared,
            Pheromone::PerUav => Layout::PerUav,
        }
    }
}

/// Lower bound of the pheromone after evaporation (see `ColonyRun::deposit`).
const TAU_FLOOR: f64 = 1e-150;

/// Most ants a colony accepts.
pub const MAX_ANTS: usize = 10_000;
/// Most iterations a colony accepts.
pub const MAX_ITERATIONS: usize = 10_000_000;

/// Numbers of Table 1 that the colony uses.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ColonyParams {
    /// Z.
    pub ants: usize,
    /// N_c.
    pub iterations: usize,
    pub alpha: f64,
    pub beta: f64,
    pub rho: f64,
    pub q: f64,
    /// Initial pheromone on every edge.
    pub tau0: f64,
}

impl Default for ColonyParams {
    fn default() -> Self {
        ColonyParams {
            ants: 15,
            iterations: 200,
            alpha: 1.2,
            beta: 4.0,
            rho: 0.3,
            q: 10.0,
            tau0: 1.0,
        }
    }
}

impl ColonyParams {
    /// Table 1 with the scenario's `[solver]` values over it.
    pub fn from_table(t: &SolverTable) -> Self {
        let d = ColonyParams::default();
        ColonyParams {
            ants: t.ants.unwrap_or(d.ants),
            iterations: t.iterations.unwrap_or(d.iterations),
            alpha: t.alpha.unwrap_or(d.alpha),
            beta: t.beta.unwrap_or(d.beta),
            rho: t.rho.unwrap_or(d.rho),
            q: t.q.unwrap_or(d.q),
            tau0: d.tau0,
        }
    }

    fn validate(&self) -> Result<(), Error> {
        let bad = |what: &str, v: String| Err(Error::Parameter(format!("{what} = {v}")));
        if self.ants == 0 {
            return bad("ants", "0 (must be >= 1)".into());
        }
        if self.iterations == 0 {
            return bad("iterations", "0 (must be >= 1)".into());
        }
        // Bounds that keep a typo from exhausting memory (one plan buffer per ant).
        if self.ants > MAX_ANTS {
            return bad("ants", format!("{} (at most {MAX_ANTS})", self.ants));
        }
        if self.iterations > MAX_ITERATIONS {
            return bad(
                "iterations",
                format!("{} (at most {MAX_ITERATIONS})", self.iterations),
            );
        }
        if !(self.rho > 0.0 && self.rho <= 1.0) {
            return bad("rho", format!("{} (must lie in (0, 1])", self.rho));
        }
        for (n, v) in [
            ("alpha", self.alpha),
            ("beta", self.beta),
            ("q", self.q),
            ("tau0", self.tau0),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return bad(n, format!("{v} (must be finite and >= 0)"));
            }
        }
        Ok(())
    }
}

/// A colony: which part goes where, and the numbers.
#[derive(Debug, Clone, PartialEq)]
pub struct ColonyConfig {
    pub name: String,
    pub heuristic: Heuristic,
    /// The pseudo-overdue factor R_j of (18) in the transition rule (19).
    pub greedy: bool,
    /// Target exclusion (section 3.2).
    pub exclusion: bool,
    pub deposit: Deposit,
    pub layout: Layout,
    pub params: ColonyParams,
}

impl ColonyConfig {
    /// OMACO: (17), R_j, target exclusion, Q/J, one matrix shared by the fleet (the
    /// literal reading of (19)–(21), `model.md`'s default).
    pub fn omaco() -> Self {
        ColonyConfig {
            name: "omaco".into(),
            heuristic: Heuristic::PeriodDistance,
            greedy: true,
            exclusion: true,
            deposit: Deposit::InverseCost,
            layout: Layout::Shared,
            params: ColonyParams::default(),
        }
    }

    /// Classic ACO (section 4.2, `model.md`): same numbers, η = 1/d, no R_j, no exclusion,
    /// the same J-based deposit. `model.md` lists no other difference, so the pheromone
    /// layout is OMACO's (shared by default, per UAV as an option).
    pub fn aco() -> Self {
        ColonyConfig {
            name: "aco".into(),
            heuristic: Heuristic::Distance,
            greedy: false,
            exclusion: false,
            deposit: Deposit::InverseCost,
            layout: Layout::Shared,
            params: ColonyParams::default(),
        }
    }

    pub fn with_params(mut self, params: ColonyParams) -> Self {
        self.params = params;
        self
    }

    pub fn with_layout(mut self, layout: Layout) -> Self {
        self.layout = layout;
        self
    }

    /// The numbers and the pheromone layout of a scenario's `[solver]` table over this
    /// configuration.
    pub fn with_table(self, table: &SolverTable) -> Self {
        let layout = table.pheromone.map_or(self.layout, Layout::from);
        self.with_params(ColonyParams::from_table(table))
            .with_layout(layout)
    }

    /// The parameters as the plan file records them.
    pub fn params_json(&self) -> Map<String, Value> {
        let p = &self.params;
        let v = json!({
            "ants": p.ants, "iterations": p.iterations, "alpha": p.alpha, "beta": p.beta,
            "rho": p.rho, "q": p.q, "tau0": p.tau0,
            "heuristic": match self.heuristic { Heuristic::PeriodDistance => "period-distance", Heuristic::Distance => "distance" },
            "greedy": self.greedy, "exclusion": self.exclusion,
            "deposit": match self.deposit { Deposit::InverseCost => "inverse-cost", Deposit::PathLength => "path-length" },
            "layout": match self.layout { Layout::PerUav => "per-uav", Layout::Shared => "shared" },
        });
        match v {
            Value::Object(m) => m,
            _ => unreachable!(),
        }
    }
}

/// The transition rule (19) with per-iteration cached τ^α η^β.
struct ColonyPolicy<'a> {
    /// Per layer and arc: τ^α η^β, and c - T_j + T0 so that R_j is one addition per
    /// candidate; side by side, as a decision reads both.
    weights: &'a [[f64; 2]],
    arcs: usize,
    per_uav: bool,
    greedy: bool,
}

impl<'a> ColonyPolicy<'a> {
    fn new(weights: &'a [[f64; 2]], arcs: usize, layers: usize, greedy: bool) -> Self {
        ColonyPolicy {
            weights,
            arcs,
            per_uav: layers > 1,
            greedy,
        }
    }
}

impl Policy for ColonyPolicy<'_> {
    #[inline]
    fn score(&mut self, d: &Decision<'_>, arc_index: usize, arc: &Arc) -> f64 {
        let layer = if self.per_uav { d.uav } else { 0 };
        let [w, r] = self.weights[layer * self.arcs + arc_index];
        if self.greedy {
            // (18): R_j = f_{k,j} + c - T_j + T0 > 0 since T0 = max T.
            w * (d.waiting(arc.to) + r)
        } else {
            w
        }
    }

    #[inline]
    fn linear(&self, uav: usize, base: usize, len: usize) -> Option<Linear<'_>> {
        let layer = if self.per_uav { uav } else { 0 };
        let start = layer * self.arcs + base;
        let pairs = &self.weights[start..start + len];
        // `score`'s expression: w (f + c - T_j + T0), f = (now - last) c.
        Some(if self.greedy {
            Linear::PairWr(pairs)
        } else {
            Linear::PairW(pairs)
        })
    }

    #[inline]
    fn score_some(
        &mut self,
        d: &Decision<'_>,
        base: usize,
        arcs: &[Arc],
        locals: &[u32],
        out: &mut [f64],
    ) -> bool {
        let layer = if self.per_uav { d.uav } else { 0 };
        let start = layer * self.arcs + base;
        let w = &self.weights[start..start + arcs.len()];
        if self.greedy {
            let now = d.now();
            let c = d.step_seconds();
            for (o, &l) in out.iter_mut().zip(locals) {
                let l = l as usize;
                // The expression of `score`, term for term: the same bits (the rare paths
                // that score every arc go through `score`).
                *o = w[l][0] * ((now - d.last(arcs[l].to)) * c + w[l][1]);
            }
        } else {
            for (o, &l) in out.iter_mut().zip(locals) {
                *o = w[l as usize][0];
            }
        }
        true
    }
}

/// One ant's reusable slot: its builder and its last result.
struct Slot {
    builder: Builder,
    costs: Costs,
}

/// A slot behind its lock: the ants of an iteration share the run (`&self`), each locks
/// its own slot (uncontended: about 20 instructions a construction); the sequential parts
/// reach the slots through `&mut` without locking.
type AntSlot = Mutex<Slot>;

fn slot_mut(slot: &mut AntSlot) -> &mut Slot {
    // A poisoned slot only follows a panic in a construction, which reaches the caller.
    slot.get_mut().unwrap_or_else(PoisonError::into_inner)
}

fn lock(slot: &AntSlot) -> MutexGuard<'_, Slot> {
    slot.lock().unwrap_or_else(PoisonError::into_inner)
}

/// Orders results: plans whose construction neither forced a move nor left a task node
/// unvisited (either may break a constraint) first, then lower J, then lower J1;
/// infinities compare equal among themselves.
pub(crate) fn better(a: &Costs, a_stats: &BuildStats, b: &Costs, b_stats: &BuildStats) -> bool {
    let (fa, fb) = (!a_stats.clean(), !b_stats.clean());
    (!fa && fb) || (fa == fb && (a.j < b.j || (a.j == b.j && a.j1 < b.j1)))
}

/// A colony planner (OMACO, ACO, or any mixture of parts).
#[derive(Debug, Clone)]
pub struct Colony {
    pub config: ColonyConfig,
}

impl Colony {
    pub fn new(config: ColonyConfig) -> Self {
        Colony { config }
    }

    /// [`Planner::plan`] with the task nodes numbered `new_of` inside the run (`None`: as
    /// given; see [`crate::locality`]). The plan is the same whatever the numbering, in
    /// the problem's own; only where the run's tables lie in memory differs. `plan` takes
    /// the locality order on sites of [`LOCALITY_FROM`] task nodes or more.
    pub fn plan_numbered(
        &self,
        problem: &Problem,
        new_of: Option<&[u32]>,
        seed: u64,
        observer: &mut dyn Observer,
    ) -> Result<Outcome, Error> {
        // Checked once, on the problem itself: errors name its nodes in its numbering.
        self.config.params.validate()?;
        crate::check_problem(problem)?;
        match new_of.and_then(|order| Renumbered::new(problem, order)) {
            Some(copy) => {
                let mut out = self.run(&copy.problem, seed, observer)?;
                out.plan = copy.restore(out.plan);
                Ok(out)
            }
            None => self.run(problem, seed, observer),
        }
    }

    fn run(
        &self,
        problem: &Problem,
        seed: u64,
        observer: &mut dyn Observer,
    ) -> Result<Outcome, Error> {
        let mut run = ColonyRun::checked(self, problem, seed);
        let total = self.config.params.iterations;
        let ants = run.slots.len();
        let threads = rayon::current_num_threads().min(ants);
        if threads <= 1 {
            for it in 0..total {
                let best_j = run.iterate();
                observer.on_iteration(it + 1, total, best_j);
            }
            return Ok(run.finish());
        }
        // One crew for the whole run rather than a fork-join per iteration (`crew.rs`):
        // the ants of an iteration read the run under a shared lock; the sequential parts
        // take it alone, between rounds, on this thread (the observer is not `Send`).
        let run = RwLock::new(run);
        let write = || run.write().unwrap_or_else(PoisonError::into_inner);
        let work = |z| {
            run.read()
                .unwrap_or_else(PoisonError::into_inner)
                .construct(z)
        };
        crate::crew::with_crew(threads, ants, work, |crew| {
            for it in 0..total {
                write().refresh_weights();
                crew.run();
                let best_j = write().rank_and_deposit();
                observer.on_iteration(it + 1, total, best_j);
            }
        });
        Ok(run
            .into_inner()
            .unwrap_or_else(PoisonError::into_inner)
            .finish())
    }
}

impl Planner for Colony {
    fn name(&self) -> &str {
        &self.config.name
    }

    fn params(&self) -> Map<String, Value> {
        self.config.params_json()
    }

    fn plan(
        &self,
        problem: &Problem,
        seed: u64,
        observer: &mut dyn Observer,
    ) -> Result<Outcome, Error> {
        let order =
            (problem.graph.task_count() >= LOCALITY_FROM).then(|| problem.graph.locality_order());
        self.plan_numbered(problem, order.as_deref(), seed, observer)
    }
}

/// A colony run in progress: the pheromone, the cached transition weights, the ants'
/// slots and the best plan so far. [`Colony::plan`] is `new`, `iterate` N_c times,
/// `finish`; the benchmarks drive the pieces one by one.
pub struct ColonyRun<'p> {
    problem: &'p Problem,
    config: ColonyConfig,
    seed: u64,
    iteration: usize,
    layers: usize,
    arcs: usize,
    edges: usize,
    eta_beta: Vec<f64>,
    arc_edge: Vec<u32>,
    tau: Vec<f64>,
    tau_alpha: Vec<f64>,
    /// Per layer and arc: [τ^α η^β, c - T_j + T0] ([`ColonyPolicy`]).
    weights: Vec<[f64; 2]>,
    slots: Vec<AntSlot>,
    stamp: Vec<u64>,
    best: Option<(Costs, BuildStats)>,
    /// The builder of the best construction so far, swapped out of its slot (its paths
    /// are written once, at the end, from its log), and a spare for that slot.
    best_builder: Builder,
    history: History,
}

impl std::fmt::Debug for ColonyRun<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ColonyRun")
            .field("config", &self.config)
            .field("iteration", &self.iteration)
            .finish_non_exhaustive()
    }
}

impl<'p> ColonyRun<'p> {
    pub fn new(colony: &Colony, problem: &'p Problem, seed: u64) -> Result<Self, Error> {
        colony.config.params.validate()?;
        crate::check_problem(problem)?;
        Ok(Self::checked(colony, problem, seed))
    }

    /// [`ColonyRun::new`] of a colony and a problem already checked.
    fn checked(colony: &Colony, problem: &'p Problem, seed: u64) -> Self {
        let cfg = colony.config.clone();
        let p = cfg.params;
        let graph = &problem.graph;
        let inst = &problem.instance;
        let arcs = graph.arc_count();
        let edges = graph.edges().len();
        let layers = match cfg.layout {
            Layout::PerUav => inst.uav_count(),
            Layout::Shared => 1,
        };
        // η^β per arc, scaled by the largest η: the roulette is scale-free, and the
        // scaling keeps η^β far from underflow on long edges.
        let mut eta = vec![0.0; arcs];
        let mut arc_edge = vec![0u32; arcs];
        let mut r_offset = vec![0.0; arcs];
        let t0 = inst.periods.iter().copied().fold(0.0, f64::max);
        for i in 0..graph.task_count() as u32 {
            let base = graph.arc_offset(i);
            for (l, a) in graph.arcs(i).iter().enumerate() {
                eta[base + l] = match cfg.heuristic {
                    Heuristic::PeriodDistance => 1.0 / (inst.periods[a.to as usize] * a.length),
                    Heuristic::Distance => 1.0 / a.length,
                };
                arc_edge[base + l] = a.edge;
                r_offset[base + l] = inst.step_seconds - inst.periods[a.to as usize] + t0;
            }
        }
        let eta_max = eta.iter().copied().fold(0.0, f64::max);
        let eta_beta = eta.iter().map(|e| (e / eta_max).powf(p.beta)).collect();
        // Only the best ant's paths are ever read: the others are never written.
        // The deposit reads each ant's edges (once each for a shared matrix, per UAV for
        // per-UAV ones).
        let record = match layers {
            1 => Moves::Edges,
            _ => Moves::All,
        };
        let by_length = cfg.deposit == Deposit::PathLength;
        let deferred = || {
            let mut builder = Builder::new(problem);
            builder.defer_paths();
            builder.record_moves(problem, record);
            // Only a deposit by path length reads the metres flown.
            if by_length {
                builder.track_flown();
            }
            builder
        };
        let slots = (0..p.ants)
            .map(|_| {
                Mutex::new(Slot {
                    builder: deferred(),
                    costs: Costs::combine(0.0, 0.0, 1.0),
                })
            })
            .collect();
        ColonyRun {
            problem,
            seed,
            iteration: 0,
            layers,
            arcs,
            edges,
            eta_beta,
            arc_edge,
            tau: vec![p.tau0; layers * edges],
            tau_alpha: vec![0.0; layers * edges],
            weights: (0..layers)
                .flat_map(|_| &r_offset)
                .map(|&r| [0.0, r])
                .collect(),
            slots,
            stamp: vec![u64::MAX; layers * edges],
            best: None,
            best_builder: deferred(),
            history: History::default(),
            config: cfg,
        }
        .with_weights()
    }

    fn with_weights(mut self) -> Self {
        self.refresh_weights();
        self
    }

    /// τ^α η^β of every arc and layer, once per iteration rather than per decision.
    fn refresh_weights(&mut self) {
        let alpha = self.config.params.alpha;
        // τ^α once per edge (two arcs share it), then one product per arc.
        for (ta, t) in self.tau_alpha.iter_mut().zip(&self.tau) {
            *ta = t.powf(alpha);
        }
        for l in 0..self.layers {
            let tau_alpha = &self.tau_alpha[l * self.edges..(l + 1) * self.edges];
            let w = &mut self.weights[l * self.arcs..(l + 1) * self.arcs];
            for ((w, &e), &eb) in w.iter_mut().zip(&self.arc_edge).zip(&self.eta_beta) {
                w[0] = tau_alpha[e as usize] * eb;
            }
        }
    }

    /// Ant `z` of the current iteration (its own random stream) with `slot`'s builder.
    fn build(&self, z: usize, slot: &mut Slot) -> Costs {
        let mut rng = rng::stream(self.seed, self.iteration as u64, z as u64);
        let mut pol = ColonyPolicy::new(&self.weights, self.arcs, self.layers, self.config.greedy);
        slot.costs = slot
            .builder
            .build(self.problem, &mut pol, self.config.exclusion, &mut rng);
        slot.costs
    }

    /// Ant `z` of the current iteration in its slot, through the slot's lock: the ants
    /// of an iteration share `&self`.
    fn construct(&self, z: usize) {
        self.build(z, &mut lock(&self.slots[z]));
    }

    /// Builds ant `z` of the current iteration alone (for benchmarks).
    pub fn construct_one(&mut self, z: usize) -> Costs {
        // Slot z's warm builder, as in an iteration: this measures one construction alone.
        let n = self.slots.len();
        self.build(z, &mut lock(&self.slots[z % n]))
    }

    /// The warm builder of slot `z` (the plan and counts of its last construction).
    pub fn builder(&mut self, z: usize) -> &Builder {
        let n = self.slots.len();
        let builder = &mut slot_mut(&mut self.slots[z % n]).builder;
        builder.write_paths(self.problem);
        builder
    }

    /// One iteration: Z ants in parallel (a rayon fork-join), then ranking, evaporation
    /// (20) and deposit (21) in ant order. Returns the best J so far.
    pub fn iterate(&mut self) -> f64 {
        self.refresh_weights();
        let run = &*self;
        (0..self.slots.len())
            .into_par_iter()
            .for_each(|z| run.construct(z));
        self.rank_and_deposit()
    }

    /// The sequential end of an iteration whose ants are built: ranking, evaporation
    /// (20) and deposit (21). Returns the best J so far.
    fn rank_and_deposit(&mut self) -> f64 {
        // Sequential, in ant order: the result never depends on the thread count.
        let mut winner = None;
        for (z, slot) in self.slots.iter_mut().enumerate() {
            let slot = slot_mut(slot);
            let s = slot.builder.stats();
            self.history.forced_total += s.forced;
            self.history.constructions += 1;
            if self
                .best
                .as_ref()
                .is_none_or(|(c, bs)| better(&slot.costs, &s, c, bs))
            {
                self.best = Some((slot.costs, s));
                winner = Some(z);
            }
        }
        self.iteration += 1;
        self.deposit();
        if let Some(z) = winner {
            // The new best keeps its builder (no copy of its plan: K · M positions); the
            // slot flies its next ant with the old best's buffers.
            std::mem::swap(
                &mut slot_mut(&mut self.slots[z]).builder,
                &mut self.best_builder,
            );
        }
        let best_j = self.best.as_ref().map_or(f64::INFINITY, |b| b.0.j);
        self.history.best_per_iteration.push(best_j);
        best_j
    }

    fn deposit(&mut self) {
        let p = self.config.params;
        for t in self.tau.iter_mut() {
            // A floor far below anything N_c <= 1,000 iterations can reach keeps τ^α from
            // underflowing to 0 on long runs, where the roulette would turn uniform.
            *t = (*t * (1.0 - p.rho)).max(TAU_FLOOR);
        }
        let (layers, edges) = (self.layers, self.edges);
        for (z, slot) in self.slots.iter_mut().enumerate() {
            let slot = slot_mut(slot);
            let flown = slot.builder.flown();
            let total: f64 = flown.iter().sum();
            let amount = |l: usize| match self.config.deposit {
                Deposit::InverseCost => p.q / slot.costs.j.max(1e-9),
                Deposit::PathLength if layers == 1 => p.q / total.max(1e-9),
                Deposit::PathLength => p.q / flown[l].max(1e-9),
            };
            // Ants with J = +infinity deposit nothing (`model.md`).
            if self.config.deposit == Deposit::InverseCost && !slot.costs.j.is_finite() {
                continue;
            }
            // Once per edge used by the ant (per UAV for per-UAV matrices), as (21).
            let mark = ((self.iteration - 1) * p.ants + z) as u64;
            for &(m, e) in slot.builder.moves() {
                let l = if layers > 1 { m as usize } else { 0 };
                let idx = l * edges + e as usize;
                if self.stamp[idx] != mark {
                    self.stamp[idx] = mark;
                    self.tau[idx] += amount(l);
                }
            }
        }
    }

    /// The best plan found and the run's history.
    pub fn finish(mut self) -> Outcome {
        let k = self.problem.instance.horizon;
        self.best_builder.write_paths(self.problem);
        let (costs, stats) = self.best.expect("finish after at least one iteration");
        let mut history = self.history;
        history.best_iteration = History::iteration_of_best(&history.best_per_iteration, costs.j);
        history.forced_in_plan = stats.forced;
        history.uncovered_in_plan = stats.uncovered;
        history.taboo_released = stats.taboo_released;
        history.lock_released = stats.lock_released;
        Outcome {
            plan: Plan::new(
                self.best_builder
                    .flat_paths()
                    .chunks(k)
                    .map(<[u32]>::to_vec)
                    .collect(),
            ),
            costs,
            history,
        }
    }
}

/// A colony run's last transition rule, owned: `omaco-ls` continues plans with it.
#[derive(Debug, Clone)]
pub(crate) struct Transition {
    weights: Vec<[f64; 2]>,
    arcs: usize,
    layers: usize,
    greedy: bool,
}

impl Transition {
    pub(crate) fn policy(&self) -> impl Policy + '_ {
        ColonyPolicy::new(&self.weights, self.arcs, self.layers, self.greedy)
    }
}

impl ColonyRun<'_> {
    /// [`ColonyRun::finish`], and the transition rule with the final pheromone.
    pub(crate) fn finish_with_transition(mut self) -> (Outcome, Transition) {
        self.refresh_weights();
        let t = Transition {
            weights: std::mem::take(&mut self.weights),
            arcs: self.arcs,
            layers: self.layers,
            greedy: self.config.greedy,
        };
        (self.finish(), t)
    }
}
