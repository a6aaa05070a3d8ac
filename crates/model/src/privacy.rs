//! Predictability of a plan: how much an observer can learn from it (`docs/metrics.md`).
//!
//! Everything works in steps; k0 = k - 1 is the 0-based step, K = `instance.horizon`. As
//! the evaluator reads a plan, a path shorter than K counts as far as it goes and positions
//! past K are not part of the plan. Nodes out of range and virtual nodes are skipped.
//!
//! - **Task sequence** of a UAV: the task nodes of its path in step order, a run of equal
//!   entries (a UAV that stayed, or turned back on a virtual node) merged into one. Each
//!   entry is an *arrival*, at the step at which the UAV first stood there.
//! - **Longest repeated run** (a): the longest substring of a UAV's task sequence that
//!   occurs at least twice, the occurrences *allowed to overlap* (the classic longest
//!   repeated substring: in a sequence of period p and length n it has length n - p).
//!   Suffix array by prefix doubling with counting sorts, O(n log n), and Kasai's LCP,
//!   O(n); n is the UAV's number of arrivals. Reported with its earliest occurrence.
//! - **Following** (b): an arrival of UAV a at task node j at step k, coming from task
//!   node i (the previous entry of a's sequence), *follows* UAV b ≠ a when b has an arrival
//!   at j at a step k' with k - L <= k' <= k - 1 that also came from i: a retraces a hop
//!   i -> j that b flew at most L steps before. An arrival counts once however many UAVs it
//!   follows; the pair table counts it once per leader. L is
//!   [`PrivacySettings::follow_lag`] (default 20 steps).
//! - **Conditional entropy** (c): H(X_{t+1} | X_{t-h+1..t}) of a UAV's task sequence, the
//!   plug-in estimate over its n - h windows of h + 1 consecutive entries, natural log:
//!   -Σ (n(ctx, x) / (n - h)) ln(n(ctx, x) / n(ctx)). 0 when n <= h (`samples` = 0). The
//!   fleet mean is over the UAVs with samples.
//! - **Intruder** (d), see [`Intruder`]: it needs tau_i = f T_i seconds alone at task node
//!   i, tau_steps = ceil(tau_i / c) whole steps.
//!   - A *visit* of node i is a step at which some UAV is at i (x_{k,i} = 1).
//!   - A *departure* from i is a visit at step a such that a + 1 < K and i is not visited
//!     at a + 1 (a UAV leaves and none replaces it). It happens at step a.
//!   - The attack with delay d >= 1 after a departure at a uses the *window* of steps
//!     [a + d, a + d + tau_steps), i.e. a + d ..= a + d + tau_steps - 1; it *succeeds* when
//!     no step of the window is a visit of i. So right after a departure (d = 1) it succeeds
//!     exactly when the next visit comes more than tau_steps steps after a.
//!   - Learning: the first half is steps k0 < H = K / 2 (k = 1..K/2). For each node and
//!     delay d in 1..=H, the intruder counts the first-half departures whose window lies
//!     in the first half (ends before H), `samples`, and those of them whose window held
//!     no visit, `free_windows`: the node's first-half return-time record (the survival
//!     function P(return > d + tau_steps - 1) when the window ends before the next return,
//!     the same record read across returns otherwise). Its estimated chance is
//!     [`Estimate::Laplace`] (free + 1) / (samples + 2) by default, or the plain share
//!     free / samples ([`Estimate::PlugIn`]), which with few samples chases flukes (a long
//!     delay that only the first departure reaches, free once, scores 1).
//!   - Choice: per node, the delay with the highest estimate (ties: more samples, then the
//!     smaller delay); over nodes, the same order, then the lower index. Estimates compare
//!     exactly as fractions of counts.
//!   - Measure: after every departure at a >= H whose window ends before K (a + d +
//!     tau_steps - 1 <= K - 1), one attempt; success as above. Success rate = successes /
//!     attempts, 0 when there is no attempt.

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::{Instance, Plan};

/// The tau fraction whose intruder success is the headline figure.
pub const HEADLINE_TAU_FRACTION: f64 = 0.5;

/// How the intruder turns its first-half record of a (node, delay), `free` free windows
/// out of `samples` departures, into the chance it maximises.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Estimate {
    /// free / samples: the plain empirical share. With few samples it favours flukes (a
    /// long delay that only the first departure reaches, free once: 1/1).
    PlugIn,
    /// (free + 1) / (samples + 2), Laplace's rule of succession (the posterior mean under a
    /// uniform prior): the same ranking for many samples, and evidence counts for few.
    #[default]
    Laplace,
}

impl Estimate {
    /// (numerator, denominator) of the chance.
    fn fraction(self, free: usize, samples: usize) -> (u64, u64) {
        // Counts of steps (at most K, far below 2^63): the + 2 cannot wrap.
        let (free, samples) = (free as u64, samples as u64);
        match self {
            Estimate::PlugIn => (free, samples),
            Estimate::Laplace => (free + 1, samples + 2),
        }
    }

    /// The chance of `free` free windows out of `samples`; 0 for a plug-in of no sample.
    pub fn chance(self, free: usize, samples: usize) -> f64 {
        let (a, b) = self.fraction(free, samples);
        if b == 0 { 0.0 } else { a as f64 / b as f64 }
    }
}

/// Parameters of [`privacy`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PrivacySettings {
    /// L of the following measure, steps.
    pub follow_lag: usize,
    /// Intruder time needs, each a fraction f of every node's T_i.
    pub tau_fractions: Vec<f64>,
    /// The history lengths h of the conditional entropies.
    pub history: Vec<usize>,
    /// The intruder's estimate of a (node, delay) from its first-half record.
    #[serde(default)]
    pub estimate: Estimate,
}

impl Default for PrivacySettings {
    fn default() -> Self {
        PrivacySettings {
            follow_lag: 20,
            tau_fractions: vec![0.25, 0.5, 0.75, 1.0],
            history: vec![1, 2, 3],
            estimate: Estimate::Laplace,
        }
    }
}

/// The longest run of a UAV's task sequence that occurs at least twice (overlaps allowed).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Repeat {
    /// Its length in task nodes; 0 when no task node occurs twice.
    pub length: usize,
    /// Position (0-based, in the task sequence) of its earliest occurrence.
    pub first: usize,
    /// Position of its next occurrence.
    pub again: usize,
    /// The run, as task-node labels.
    pub run: Vec<String>,
}

/// H(next | last `history` task nodes) of one UAV.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ConditionalEntropy {
    pub history: usize,
    /// Natural log; 0 when there is no sample.
    pub value: f64,
    /// Windows of history + 1 consecutive entries: max(0, n - history).
    pub samples: usize,
}

/// Fleet mean of a conditional entropy.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct EntropyMean {
    pub history: usize,
    /// Over the UAVs with samples; 0 when none has any.
    pub mean: f64,
    pub uavs: usize,
}

/// Predictability of one UAV.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct UavPrivacy {
    /// 1-based, as `uavs[*].id` of the plan file.
    pub uav: usize,
    /// Length n of its task sequence (arrivals, the start included).
    pub arrivals: usize,
    pub repeat: Repeat,
    pub entropy: Vec<ConditionalEntropy>,
}

/// Arrivals of `follower` that follow `leader` (1-based ids).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct FollowPair {
    pub follower: usize,
    pub leader: usize,
    pub events: usize,
}

/// UAV following over the fleet.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Following {
    /// L, steps.
    pub lag_steps: usize,
    /// Arrivals that follow some other UAV.
    pub events: usize,
    /// Arrivals that have a previous task node (all but each UAV's first).
    pub arrivals: usize,
    /// events / arrivals, 0 when there is no arrival.
    pub rate: f64,
    /// Pairs with at least one event, by follower then leader.
    pub pairs: Vec<FollowPair>,
}

/// The intruder's best attack at one node, with its estimate and measured outcome.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Attack {
    pub index: usize,
    pub label: String,
    /// tau_i = f T_i, seconds.
    pub tau_seconds: f64,
    /// ceil(tau_i / c), at least 1.
    pub tau_steps: usize,
    /// d, steps after the departure step.
    pub delay_steps: usize,
    pub delay_seconds: f64,
    /// First-half estimate of the success chance, by [`PrivacySettings::estimate`].
    pub estimated: f64,
    /// First-half departures it rests on (their windows inside the first half).
    pub samples: usize,
    /// Of those, the ones whose window held no visit (`free_windows / samples` is the
    /// plain first-half share).
    pub free_windows: usize,
    /// Second-half attacks made (one per departure whose window ends before K).
    pub attempts: usize,
    pub successes: usize,
    /// successes / attempts, 0 when there is no attempt.
    pub success_rate: f64,
}

/// The intruder at one tau fraction.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Intruder {
    /// f: every node's tau is f T_i.
    pub tau_fraction: f64,
    /// H: steps k0 < H are watched, the others attacked.
    pub learn_steps: usize,
    /// Measured on the second half at the chosen target; 0 without a target or attempt.
    pub success_rate: f64,
    pub attempts: usize,
    pub successes: usize,
    /// The chosen (node, delay); `None` when no node has a first-half sample.
    pub target: Option<Attack>,
    /// Each node's best attack, for the nodes with a first-half sample, in index order.
    pub per_node: Vec<Attack>,
}

impl Intruder {
    /// The intruder at `fraction` from each node's best attack and the chosen one
    /// (`best`: its index in `per_node`), for the fast count and its oracle alike.
    fn of(
        fraction: f64,
        half: usize,
        per_node: Vec<Attack>,
        best: Option<(usize, usize, usize)>,
    ) -> Self {
        let target = best.map(|(_, _, p)| per_node[p].clone());
        Intruder {
            tau_fraction: fraction,
            learn_steps: half,
            success_rate: target.as_ref().map_or(0.0, |t| t.success_rate),
            attempts: target.as_ref().map_or(0, |t| t.attempts),
            successes: target.as_ref().map_or(0, |t| t.successes),
            target,
            per_node,
        }
    }
}

/// Predictability of a plan.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Privacy {
    pub settings: PrivacySettings,
    pub uavs: Vec<UavPrivacy>,
    /// Longest repeated run over all UAVs.
    pub longest_repeat: usize,
    /// Fleet mean of each conditional entropy, in the order of `settings.history`.
    pub entropy: Vec<EntropyMean>,
    pub following: Following,
    /// One per `settings.tau_fractions`, in that order.
    pub intruder: Vec<Intruder>,
}

impl Privacy {
    /// Measured intruder success at tau = `fraction` T_i, when that fraction was evaluated.
    pub fn intruder_success(&self, fraction: f64) -> Option<f64> {
        self.intruder
            .iter()
            .find(|r| (r.tau_fraction - fraction).abs() < 1e-9)
            .map(|r| r.success_rate)
    }

    /// The headline figure: intruder success at tau = 0.5 T_i.
    pub fn headline_intruder_success(&self) -> Option<f64> {
        self.intruder_success(HEADLINE_TAU_FRACTION)
    }

    /// Fleet mean conditional entropy for history `h`, when evaluated.
    pub fn entropy_mean(&self, h: usize) -> Option<f64> {
        self.entropy.iter().find(|e| e.history == h).map(|e| e.mean)
    }
}

/// One entry of a task sequence.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct Arrival {
    node: u32,
    step: usize,
}

fn task_sequence(task_count: usize, path: &[u32]) -> Vec<Arrival> {
    let mut out: Vec<Arrival> = Vec::new();
    for (k0, &v) in path.iter().enumerate() {
        if (v as usize) < task_count && out.last().is_none_or(|a| a.node != v) {
            out.push(Arrival { node: v, step: k0 });
        }
    }
    out
}

/// Predictability measures of `plan` on `instance` (module docs).
pub fn privacy(instance: &Instance, plan: &Plan, settings: &PrivacySettings) -> Privacy {
    let n = instance.task_count;
    let k_len = instance.horizon;
    let label = |i: u32| instance.labels.get(i as usize).cloned().unwrap_or_default();
    let seqs: Vec<Vec<Arrival>> = plan
        .paths
        .iter()
        .map(|p| task_sequence(n, &p[..p.len().min(k_len)]))
        .collect();

    let mut uavs = Vec::with_capacity(seqs.len());
    for (m, seq) in seqs.iter().enumerate() {
        let nodes: Vec<u32> = seq.iter().map(|a| a.node).collect();
        let (length, first, again) = longest_repeat(&nodes);
        let repeat = Repeat {
            length,
            first,
            again,
            run: nodes[first..first + length]
                .iter()
                .map(|&v| label(v))
                .collect(),
        };
        let entropy = settings
            .history
            .iter()
            .map(|&h| {
                let (value, samples) = conditional_entropy(&nodes, h);
                ConditionalEntropy {
                    history: h,
                    value,
                    samples,
                }
            })
            .collect();
        uavs.push(UavPrivacy {
            uav: m + 1,
            arrivals: nodes.len(),
            repeat,
            entropy,
        });
    }
    let entropy = settings
        .history
        .iter()
        .enumerate()
        .map(|(t, &h)| {
            let with: Vec<f64> = uavs
                .iter()
                .filter(|u| u.entropy[t].samples > 0)
                .map(|u| u.entropy[t].value)
                .collect();
            EntropyMean {
                history: h,
                mean: if with.is_empty() {
                    0.0
                } else {
                    with.iter().sum::<f64>() / with.len() as f64
                },
                uavs: with.len(),
            }
        })
        .collect();

    let visits = visit_steps(n, plan, k_len);
    let intruder = intruders(
        instance,
        &visits,
        k_len,
        &settings.tau_fractions,
        settings.estimate,
        None,
    );

    Privacy {
        settings: settings.clone(),
        longest_repeat: uavs.iter().map(|u| u.repeat.length).max().unwrap_or(0),
        uavs,
        entropy,
        following: following(n, &seqs, settings.follow_lag),
        intruder,
    }
}

/// The work and memory of every metric a plan file carries (costs, checker, idleness,
/// privacy with `settings`), estimated before doing it: [`metrics_cost`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MetricsCost {
    /// CPU seconds on one thread of the development machine (release build).
    pub cpu_seconds: f64,
    /// Of those, the intruder's, spread over the task nodes (they run in parallel).
    pub intruder_seconds: f64,
    /// Task nodes the intruder works on: the most threads its share can use.
    pub intruder_nodes: usize,
    /// Peak bytes, on `threads` threads (each intruder thread holds its own buffers).
    pub bytes: f64,
    /// The following measure's scans: arrivals × the arrivals before them within L steps
    /// at the same node (a hostile plan makes this M × L per arrival).
    pub following_scans: f64,
}

impl MetricsCost {
    /// Wall seconds on `threads` threads.
    pub fn seconds(&self, threads: usize) -> f64 {
        let width = threads.clamp(1, self.intruder_nodes.max(1)) as f64;
        self.cpu_seconds - self.intruder_seconds + self.intruder_seconds / width
    }
}

/// Nanoseconds per UAV-step of everything linear in the plan (reading the paths, the
/// checker, the costs, idleness, the task sequences, suffix arrays and entropy sorts),
/// measured with `examples/metrics_scale.rs` (release; the log factor of the sorts is in
/// it at K = 10⁶).
const NS_PER_UAV_STEP: f64 = 40.0;
/// Nanoseconds per butterfly of the intruder's counts ([`Count::cheapest`]'s unit).
const NS_PER_BUTTERFLY: f64 = 0.8;
/// Nanoseconds per step of the following measure's backward scan.
const NS_PER_FOLLOW_SCAN: f64 = 2.0;

/// Estimates the work of [`crate::evaluate`], [`crate::check`],
/// [`crate::idleness::idleness`] and [`privacy`] on `plan` before doing any of them: from
/// K, M, N and the visits, in O(K·M + V log V) for V visits. The intruder's part is its own
/// cost rule applied node by node (the very choice [`privacy`] makes), so a plan whose
/// counts need an FFT at every node is priced as such; the following measure's part counts
/// the scans it will make. Within a factor of 2 on the machine it was measured on.
pub fn metrics_cost(
    instance: &Instance,
    plan: &Plan,
    settings: &PrivacySettings,
    threads: usize,
) -> MetricsCost {
    let n = instance.task_count;
    let k_len = instance.horizon;
    let uav_steps: f64 = plan.paths.iter().map(|p| p.len().min(k_len) as f64).sum();
    let half = k_len / 2;
    let size = (2 * half + 2).next_power_of_two();
    let visits = visit_steps(n, plan, k_len);
    let log = |x: usize| f64::from(usize::BITS - x.leading_zeros());
    let mut butterflies = 0.0;
    let mut nodes = 0;
    let mut peak_node_bytes: f64 = 0.0;
    let mut any_fft = false;
    for (i, v) in visits.iter().enumerate() {
        let Some((deps, _, todo)) =
            node_todo(instance, i, v, k_len, &settings.tau_fractions, None, size)
        else {
            continue;
        };
        nodes += 1;
        let fft = todo.iter().any(|t| t.count == Count::Fft);
        any_fft |= fft;
        // The departure spectrum, then each way's own cost; the second-half measure is a
        // binary search per departure and fraction.
        butterflies += if fft { (size as f64) * log(size) } else { 0.0 };
        butterflies += todo.iter().map(|t| t.cost as f64).sum::<f64>();
        butterflies += (todo.len() * deps.len()) as f64 * log(v.len());
        let dense = todo.len() as f64 * 8.0 * (half as f64 + 2.0);
        let events: f64 = todo
            .iter()
            .filter(|t| t.count == Count::Events)
            .map(|t| 16.0 * (t.cost as f64 / (2.0 * log(t.cost.max(2)))))
            .sum();
        peak_node_bytes = peak_node_bytes.max(dense + events);
    }
    let width = threads.clamp(1, nodes.max(1)) as f64;
    // Per thread: its buffers (three of S complex numbers) when some node needs an FFT,
    // and one node's counts; once: the plan of the transform (about S complex numbers).
    let fft_bytes = if any_fft {
        width * 48.0 * size as f64 + 16.0 * size as f64
    } else {
        0.0
    };
    let following_scans = follow_scans(n, plan, k_len, settings.follow_lag);
    let intruder_seconds = butterflies * NS_PER_BUTTERFLY * 1e-9;
    let cpu_seconds = uav_steps * NS_PER_UAV_STEP * 1e-9
        + following_scans * NS_PER_FOLLOW_SCAN * 1e-9
        + intruder_seconds;
    // The paths and their task sequences and visits, the suffix arrays (a few words per
    // arrival), the plan file's own text and tree are the caller's.
    let bytes = uav_steps * 64.0 + width * peak_node_bytes + fft_bytes;
    MetricsCost {
        cpu_seconds,
        intruder_seconds,
        intruder_nodes: nodes,
        bytes,
        following_scans,
    }
}

/// The steps [`following`] will scan: per arrival, the arrivals at its node in the L steps
/// before it (a two-pointer count over each node's arrivals in step order).
fn follow_scans(task_count: usize, plan: &Plan, k_len: usize, lag: usize) -> f64 {
    let mut at: Vec<Vec<usize>> = vec![Vec::new(); task_count];
    for p in &plan.paths {
        let seq = task_sequence(task_count, &p[..p.len().min(k_len)]);
        for w in seq.windows(2) {
            at[w[1].node as usize].push(w[1].step);
        }
    }
    let mut scans = 0.0;
    for list in &mut at {
        list.sort_unstable();
        let mut lo = 0;
        for (p, &step) in list.iter().enumerate() {
            while list[lo] + lag < step {
                lo += 1;
            }
            // The scan walks back from p - 1 to the first entry past the lag, one more.
            scans += (p - lo + 1) as f64;
        }
    }
    scans
}

/// Suffix array of `s` by prefix doubling with counting sorts: O(n log n).
fn suffix_array(s: &[u32]) -> Vec<usize> {
    let n = s.len();
    let mut sa: Vec<usize> = (0..n).collect();
    if n <= 1 {
        return sa;
    }
    sa.sort_unstable_by_key(|&i| (s[i], i));
    let mut rank = vec![0usize; n];
    for t in 1..n {
        rank[sa[t]] = rank[sa[t - 1]] + usize::from(s[sa[t]] != s[sa[t - 1]]);
    }
    let mut by_second = vec![0usize; n];
    let mut next_rank = vec![0usize; n];
    let mut count = vec![0usize; n];
    let mut k = 1;
    while k < n && rank[sa[n - 1]] < n - 1 {
        // Order by the second key (rank of i + k, none first), then stably by the first.
        let mut p = 0;
        for i in n - k..n {
            by_second[p] = i;
            p += 1;
        }
        for &i in &sa {
            if i >= k {
                by_second[p] = i - k;
                p += 1;
            }
        }
        count.iter_mut().for_each(|c| *c = 0);
        for &i in &by_second {
            count[rank[i]] += 1;
        }
        let mut sum = 0;
        for c in count.iter_mut() {
            let here = *c;
            *c = sum;
            sum += here;
        }
        for &i in &by_second {
            sa[count[rank[i]]] = i;
            count[rank[i]] += 1;
        }
        let second = |i: usize| if i + k < n { Some(rank[i + k]) } else { None };
        next_rank[sa[0]] = 0;
        for t in 1..n {
            let (a, b) = (sa[t - 1], sa[t]);
            let differ = rank[a] != rank[b] || second(a) != second(b);
            next_rank[b] = next_rank[a] + usize::from(differ);
        }
        std::mem::swap(&mut rank, &mut next_rank);
        k *= 2;
    }
    sa
}

/// Kasai: `lcp[t]` = longest common prefix of suffixes `sa[t - 1]` and `sa[t]`, lcp[0] = 0.
fn lcp_array(s: &[u32], sa: &[usize]) -> Vec<usize> {
    let n = s.len();
    let mut rank = vec![0usize; n];
    for (t, &i) in sa.iter().enumerate() {
        rank[i] = t;
    }
    let mut lcp = vec![0usize; n];
    let mut h = 0usize;
    for i in 0..n {
        if rank[i] == 0 {
            h = 0;
            continue;
        }
        let j = sa[rank[i] - 1];
        while i + h < n && j + h < n && s[i + h] == s[j + h] {
            h += 1;
        }
        lcp[rank[i]] = h;
        h = h.saturating_sub(1);
    }
    lcp
}

/// (length, earliest occurrence, next occurrence) of the longest substring of `s` that
/// occurs twice, overlaps allowed; (0, 0, 0) when there is none. O(n log n).
fn longest_repeat(s: &[u32]) -> (usize, usize, usize) {
    let n = s.len();
    if n < 2 {
        return (0, 0, 0);
    }
    let sa = suffix_array(s);
    let lcp = lcp_array(s, &sa);
    let best = lcp.iter().copied().max().unwrap_or(0);
    if best == 0 {
        return (0, 0, 0);
    }
    // The pair with the earliest start among those of longest common prefix.
    let mut at = 0;
    let mut earliest = usize::MAX;
    for t in 1..n {
        if lcp[t] == best && sa[t].min(sa[t - 1]) < earliest {
            earliest = sa[t].min(sa[t - 1]);
            at = t;
        }
    }
    // All occurrences of that run are the block of suffixes around it sharing `best`.
    let mut lo = at - 1;
    while lo > 0 && lcp[lo] >= best {
        lo -= 1;
    }
    let mut hi = at;
    while hi + 1 < n && lcp[hi + 1] >= best {
        hi += 1;
    }
    let mut starts: Vec<usize> = sa[lo..=hi].to_vec();
    starts.sort_unstable();
    (best, starts[0], starts[1])
}

/// Plug-in H(next | previous h) of `s`, natural log, and its sample count n - h.
fn conditional_entropy(s: &[u32], h: usize) -> (f64, usize) {
    if s.len() <= h {
        return (0.0, 0);
    }
    let total = s.len() - h;
    if h < 4 {
        // Up to four entries pack into one u128, most significant first: sorting the keys
        // orders the windows as the slices would (the same groups in the same order, so
        // the same sum), without a slice comparison per step of the sort.
        let mut keys: Vec<u128> = (0..total)
            .map(|a| {
                s[a..=a + h]
                    .iter()
                    .fold(0u128, |k, &x| (k << 32) | u128::from(x))
            })
            .collect();
        keys.sort_unstable();
        return (
            entropy_of_sorted(
                total,
                |p, q| keys[p] >> 32 == keys[q] >> 32,
                |p, q| keys[p] == keys[q],
            ),
            total,
        );
    }
    let mut idx: Vec<usize> = (0..total).collect();
    idx.sort_unstable_by(|&a, &b| s[a..=a + h].cmp(&s[b..=b + h]).then(a.cmp(&b)));
    let value = entropy_of_sorted(
        total,
        |p, q| s[idx[p]..idx[p] + h] == s[idx[q]..idx[q] + h],
        |p, q| s[idx[p]..=idx[p] + h] == s[idx[q]..=idx[q] + h],
    );
    (value, total)
}

/// The plug-in conditional entropy of `total` windows in sorted order, `same_context` and
/// `same_window` comparing two of them by position.
fn entropy_of_sorted(
    total: usize,
    same_context: impl Fn(usize, usize) -> bool,
    same_window: impl Fn(usize, usize) -> bool,
) -> f64 {
    let nf = total as f64;
    let mut value = 0.0;
    let mut g = 0;
    while g < total {
        let mut g_end = g;
        while g_end < total && same_context(g_end, g) {
            g_end += 1;
        }
        let n_ctx = (g_end - g) as f64;
        let mut f = g;
        while f < g_end {
            let mut f_end = f;
            while f_end < g_end && same_window(f_end, f) {
                f_end += 1;
            }
            let cnt = (f_end - f) as f64;
            value -= cnt / nf * (cnt / n_ctx).ln();
            f = f_end;
        }
        g = g_end;
    }
    value.max(0.0)
}

/// The following measure over all UAVs' task sequences.
fn following(task_count: usize, seqs: &[Vec<Arrival>], lag: usize) -> Following {
    let m_count = seqs.len();
    // Per task node: (step, uav, previous task node) of every arrival that has one.
    let mut at: Vec<Vec<(usize, usize, u32)>> = vec![Vec::new(); task_count];
    let mut arrivals = 0;
    for (m, seq) in seqs.iter().enumerate() {
        for w in seq.windows(2) {
            at[w[1].node as usize].push((w[1].step, m, w[0].node));
            arrivals += 1;
        }
    }
    let mut pair_counts = vec![0usize; m_count * m_count];
    let mut seen = vec![usize::MAX; m_count];
    let mut stamp = 0usize;
    let mut events = 0;
    for list in &mut at {
        list.sort_unstable();
        for p in 0..list.len() {
            let (step, a, prev) = list[p];
            stamp += 1;
            let mut followed = false;
            let mut q = p;
            while q > 0 {
                q -= 1;
                let (s2, b, prev2) = list[q];
                if s2 + lag < step {
                    break;
                }
                if s2 < step && b != a && prev2 == prev && seen[b] != stamp {
                    seen[b] = stamp;
                    pair_counts[a * m_count + b] += 1;
                    followed = true;
                }
            }
            events += usize::from(followed);
        }
    }
    let mut pairs = Vec::new();
    for a in 0..m_count {
        for b in 0..m_count {
            let e = pair_counts[a * m_count + b];
            if e > 0 {
                pairs.push(FollowPair {
                    follower: a + 1,
                    leader: b + 1,
                    events: e,
                });
            }
        }
    }
    Following {
        lag_steps: lag,
        events,
        arrivals,
        rate: if arrivals == 0 {
            0.0
        } else {
            events as f64 / arrivals as f64
        },
        pairs,
    }
}

/// Sorted, distinct 0-based steps at which each task node is visited (x_{k,i} = 1).
fn visit_steps(task_count: usize, plan: &Plan, k_len: usize) -> Vec<Vec<usize>> {
    let mut out: Vec<Vec<usize>> = vec![Vec::new(); task_count];
    for k0 in 0..k_len {
        for p in &plan.paths {
            let Some(&v) = p.get(k0) else { continue };
            let i = v as usize;
            if i < task_count && out[i].last() != Some(&k0) {
                out[i].push(k0);
            }
        }
    }
    out
}

/// ceil(f T / c) with a little slack against rounding, at least 1; `None` for a bad T.
fn tau_steps(fraction: f64, period: f64, step: f64) -> Option<usize> {
    let x = fraction * period / step;
    if !x.is_finite() || x < 0.0 {
        return None;
    }
    Some(((x - 1e-9).ceil().max(1.0)).min(usize::MAX as f64 / 4.0) as usize)
}

/// Is `a` a departure: a visit with a step after it, not itself a visit?
fn departures(v: &[usize], k_len: usize) -> Vec<usize> {
    (0..v.len())
        .filter(|&t| v[t] + 1 < k_len && v.get(t + 1) != Some(&(v[t] + 1)))
        .map(|t| v[t])
        .collect()
}

/// Does the window [s, s + tau) hold no visit of `v`?
fn free(v: &[usize], s: usize, tau: usize) -> bool {
    let first = v.partition_point(|&x| x < s);
    first == v.len() || v[first] >= s + tau
}

/// (free, fit) better than (best_free, best_fit): a higher chance, then more samples.
fn better(est: Estimate, free: usize, fit: usize, best_free: usize, best_fit: usize) -> bool {
    let (a, b) = est.fraction(free, fit);
    let (c, d) = est.fraction(best_free, best_fit);
    // Exact: a 64 × 64-bit product widened, one multiplication each (this is the inner
    // step of `scan_dense`, once per delay of every node).
    let (l, r) = (u128::from(a) * u128::from(d), u128::from(c) * u128::from(b));
    l > r || (l == r && fit > best_fit)
}

/// How the free-window counts of one (node, tau) are made. All three give the same counts;
/// they differ in cost only (P = pairs of a first-half departure and a later window gap,
/// H = K / 2, S = the FFT size, a power of two above 2H).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Count {
    /// The pairs' interval ends sorted and swept: O(P log P), no O(H) array.
    Events,
    /// A difference array over the pairs: O(P + H).
    Walk,
    /// One correlation by FFT: O(S log S) whatever P is.
    Fft,
}

impl Count {
    /// The cheapest way for `pairs` pairs and `departures` departures, and its cost in
    /// butterflies (the unit of [`metrics_cost`]).
    fn cheapest(pairs: usize, departures: usize, half: usize, size: usize) -> (Count, usize) {
        let events = 2 * pairs + departures + 1;
        let log = |n: usize| (usize::BITS - n.leading_zeros()) as usize;
        // Weights measured with `examples/metrics_scale.rs` (release): a pair of the walk
        // is a cache miss in an array of H counts (about 5 butterflies); a fraction's
        // share of the FFTs is about one transform of S points, S log S butterflies.
        let events_cost = events.saturating_mul(2 * log(events));
        let walk_cost = pairs.saturating_mul(5).saturating_add(half);
        let fft_cost = size * log(size);
        if events_cost <= walk_cost && events_cost <= fft_cost {
            (Count::Events, events_cost)
        } else if walk_cost <= fft_cost {
            (Count::Walk, walk_cost)
        } else {
            (Count::Fft, fft_cost)
        }
    }
}

/// One tau fraction of one node, before its free-window counts exist.
struct NodeTau {
    fraction: usize,
    tau: usize,
    /// (first window start, last window start) of each first-half gap long enough.
    gaps: Vec<(usize, usize)>,
    count: Count,
    /// Of `count`, in butterflies.
    cost: usize,
}

#[cfg(test)]
fn intrude(
    instance: &Instance,
    visits: &[Vec<usize>],
    k_len: usize,
    fraction: f64,
    est: Estimate,
) -> Intruder {
    intruders(instance, visits, k_len, &[fraction], est, None).remove(0)
}

/// The intruder at every fraction of `fractions`, in that order. Each node's departures,
/// and when an FFT is needed its departure spectrum, are made once for all fractions.
/// `force` fixes the way of counting (tests); `None` takes the cheapest.
///
/// Cost per node and fraction: O(V log V) for its V visits, plus the cheapest of the
/// three counts above, i.e. O(min(P log P, P + H, S log S)); memory O(V + P) or O(S).
/// An exact count cannot in general avoid a correlation: visits spaced so that every gap
/// holds one window start make the counts the histogram of differences of the visit set,
/// for which nothing faster than an FFT (or than the P pairs when sparse) is known.
fn intruders(
    instance: &Instance,
    visits: &[Vec<usize>],
    k_len: usize,
    fractions: &[f64],
    est: Estimate,
    force: Option<Count>,
) -> Vec<Intruder> {
    let half = k_len / 2;
    let mut per_node: Vec<Vec<Attack>> = vec![Vec::new(); fractions.len()];
    // Per fraction, (free, fit, position in per_node) of the best so far.
    let mut best: Vec<Option<(usize, usize, usize)>> = vec![None; fractions.len()];
    // Nodes are independent: each is attacked on its own threads (with its own FFT plans),
    // and the results are gathered in node order, so the figures do not depend on the
    // number of threads.
    // One FFT plan per call, made the first time a node needs it and shared by the
    // threads (planning a 2^20-point transform costs about as much as running it), and
    // one set of buffers per thread at work, returned to the pool after each node.
    let plan = std::sync::OnceLock::new();
    let pool = std::sync::Mutex::new(Vec::new());
    let shared = Shared {
        size: (2 * half + 2).next_power_of_two(),
        plan: &plan,
        pool: &pool,
    };
    let attacks: Vec<Vec<(usize, Attack, usize, usize)>> = visits
        .par_iter()
        .enumerate()
        .map(|(i, v)| node_attacks(instance, i, v, k_len, fractions, est, force, &shared))
        .collect();
    for list in attacks {
        for (f, attack, free_count, fit) in list {
            let list = &mut per_node[f];
            let b = &mut best[f];
            if b.is_none_or(|(bf, bt, _)| better(est, free_count, fit, bf, bt)) {
                *b = Some((free_count, fit, list.len()));
            }
            list.push(attack);
        }
    }
    fractions
        .iter()
        .zip(per_node)
        .zip(best)
        .map(|((&fraction, per_node), best)| Intruder::of(fraction, half, per_node, best))
        .collect()
}

/// Task node `i`'s departures, its first-half ones, and what is to be counted for each
/// fraction it can be attacked at, with the way of counting and its cost; `None` when it
/// has no first-half departure. `size` is the FFT size of the call.
#[allow(clippy::type_complexity)]
fn node_todo(
    instance: &Instance,
    i: usize,
    v: &[usize],
    k_len: usize,
    fractions: &[f64],
    force: Option<Count>,
    size: usize,
) -> Option<(Vec<usize>, Vec<usize>, Vec<NodeTau>)> {
    let c = instance.step_seconds;
    let half = k_len / 2;
    let period = instance.periods.get(i).copied().unwrap_or(f64::NAN);
    let deps = departures(v, k_len);
    let first_deps: Vec<usize> = deps.iter().copied().filter(|&a| a < half).collect();
    if first_deps.is_empty() {
        return None;
    }
    let first_end = v.partition_point(|&x| x < half);
    let mut todo: Vec<NodeTau> = Vec::new();
    for (f, &fraction) in fractions.iter().enumerate() {
        let Some(tau) = tau_steps(fraction, period, c) else {
            continue;
        };
        if tau + 1 > half {
            continue; // no window of a first-half departure fits in the first half
        }
        // The gaps after first-half visits long enough for a window, with the range
        // of window starts they hold: (first, last).
        let mut gaps: Vec<(usize, usize)> = Vec::new();
        for u in 0..first_end {
            let b = if u + 1 < first_end { v[u + 1] } else { half };
            if b >= v[u] + 1 + tau {
                gaps.push((v[u] + 1, b - tau));
            }
        }
        // A window start after a departure a lies in a gap that begins at or after
        // a (a is itself a visit), so each departure pairs with the gaps from its own.
        let pairs: usize = first_deps
            .iter()
            .map(|&a| gaps.len() - gaps.partition_point(|g| g.0 <= a))
            .sum();
        let (cheapest, cost) = Count::cheapest(pairs, first_deps.len(), half, size);
        let count = force.unwrap_or(cheapest);
        todo.push(NodeTau {
            fraction: f,
            tau,
            gaps,
            count,
            cost,
        });
    }
    Some((deps, first_deps, todo))
}

/// The intruder's attacks on task node `i` (visit steps `v`), one per fraction it can
/// attack: (fraction index, attack, free windows, samples).
#[allow(clippy::too_many_arguments)]
fn node_attacks(
    instance: &Instance,
    i: usize,
    v: &[usize],
    k_len: usize,
    fractions: &[f64],
    est: Estimate,
    force: Option<Count>,
    shared: &Shared<'_>,
) -> Vec<(usize, Attack, usize, usize)> {
    let half = k_len / 2;
    let mut out = Vec::new();
    {
        let Some((deps, first_deps, todo)) =
            node_todo(instance, i, v, k_len, fractions, force, shared.size)
        else {
            return out;
        };
        let first_end = v.partition_point(|&x| x < half);
        // free[t][d] for the fractions counted densely (Walk, Fft); `None` for Events.
        let mut dense: Vec<Option<Vec<usize>>> = todo.iter().map(|_| None).collect();
        let fft_of: Vec<usize> = (0..todo.len())
            .filter(|&t| todo[t].count == Count::Fft)
            .collect();
        if !fft_of.is_empty() {
            let forward = shared
                .plan
                .get_or_init(|| rustfft::FftPlanner::<f64>::new().plan_fft_forward(shared.size));
            let taken = shared.pool.lock().ok().and_then(|mut p| p.pop());
            let mut buffers = taken.unwrap_or_else(|| Buffers::new(forward.as_ref()));
            let spectra = correlate_windows(
                forward.as_ref(),
                &mut buffers,
                &v[..first_end],
                &first_deps,
                &todo,
                &fft_of,
                half,
            );
            if let Ok(mut p) = shared.pool.lock() {
                p.push(buffers);
            }
            for (t, counts) in fft_of.iter().zip(spectra) {
                dense[*t] = Some(counts.unwrap_or_else(|| walk(&first_deps, &todo[*t], half)));
            }
        }
        for (t, item) in todo.iter().enumerate() {
            let node_best = match item.count {
                Count::Events => scan_events(&first_deps, item, half, est),
                Count::Walk => {
                    let diffs = walk_diffs(&first_deps, item, half);
                    scan_walk(&first_deps, &diffs, item.tau, half, est)
                }
                Count::Fft => {
                    let free = dense[t]
                        .take()
                        .unwrap_or_else(|| walk(&first_deps, item, half));
                    scan_dense(&first_deps, &free, item.tau, half, est)
                }
            };
            let Some((free_count, fit, d)) = node_best else {
                continue;
            };
            let seen = Seen {
                free_count,
                fit,
                delay: d,
                tau: item.tau,
            };
            let attack = measured(
                instance,
                k_len,
                i,
                v,
                &deps,
                fractions[item.fraction],
                seen,
                est,
            );
            out.push((item.fraction, attack, free_count, fit));
        }
    }
    out
}

/// What the intruder learnt of one node in the first half: the best delay after a
/// departure, the free windows it saw there out of `fit` samples, for windows of `tau`.
#[derive(Debug, Clone, Copy)]
struct Seen {
    free_count: usize,
    fit: usize,
    delay: usize,
    tau: usize,
}

/// The attack on node `i` (visit steps `v`, departures `deps`) that `seen` suggests,
/// measured on the second half of the horizon.
#[allow(clippy::too_many_arguments)]
fn measured(
    instance: &Instance,
    k_len: usize,
    i: usize,
    v: &[usize],
    deps: &[usize],
    fraction: f64,
    seen: Seen,
    est: Estimate,
) -> Attack {
    let c = instance.step_seconds;
    let half = k_len / 2;
    let period = instance.periods.get(i).copied().unwrap_or(f64::NAN);
    let Seen {
        free_count,
        fit,
        delay: d,
        tau,
    } = seen;
    let (mut attempts, mut successes) = (0, 0);
    for &a in deps.iter().filter(|&&a| a >= half) {
        let s = a + d;
        if s + tau > k_len {
            continue;
        }
        attempts += 1;
        successes += usize::from(free(v, s, tau));
    }
    Attack {
        index: i,
        label: instance.labels.get(i).cloned().unwrap_or_default(),
        tau_seconds: fraction * period,
        tau_steps: tau,
        delay_steps: d,
        delay_seconds: d as f64 * c,
        estimated: est.chance(free_count, fit),
        samples: fit,
        free_windows: free_count,
        attempts,
        successes,
        success_rate: if attempts == 0 {
            0.0
        } else {
            successes as f64 / attempts as f64
        },
    }
}

/// free[d], d in 0..=half: the first-half departures whose window at delay d is free (and
/// ends before `half`), by a difference array over each (departure, later gap) pair.
fn walk(first_deps: &[usize], item: &NodeTau, half: usize) -> Vec<usize> {
    let mut free = walk_diffs(first_deps, item, half);
    free.truncate(half + 1);
    let mut running = 0usize;
    for f in &mut free {
        running = running.wrapping_add(*f);
        *f = running;
    }
    free
}

/// The difference array of [`walk`]'s counts (half + 2 entries): free[d] is the sum of
/// entries 0..=d. A running sum counts the pairs that cover d, never below 0, so the
/// wrapping arithmetic of the differences leaves it exact.
fn walk_diffs(first_deps: &[usize], item: &NodeTau, half: usize) -> Vec<usize> {
    let mut diff = vec![0usize; half + 2];
    // Gaps are in step order; a gap's first window start is one past its visit.
    for &a in first_deps {
        let from = item.gaps.partition_point(|g| g.0 <= a);
        for &(lo, hi) in &item.gaps[from..] {
            diff[lo - a] = diff[lo - a].wrapping_add(1);
            diff[hi + 1 - a] = diff[hi + 1 - a].wrapping_sub(1);
        }
    }
    diff
}

/// [`scan_dense`] of [`walk`]'s counts, read from their differences `diff`: only the
/// delays at which the count or the fit changes are compared (elsewhere the record is the
/// one before, which cannot beat the best, as in `scan_events`); the runs of zero
/// differences between them are skipped eight at a time.
fn scan_walk(
    first_deps: &[usize],
    diff: &[usize],
    tau: usize,
    half: usize,
    est: Estimate,
) -> Option<(usize, usize, usize)> {
    let mut node_best: Option<(usize, usize, usize)> = None;
    let mut fit = first_deps.len();
    let mut running = diff[0];
    let mut d = 1;
    while d <= half {
        running = running.wrapping_add(diff[d]);
        // Departures a with a + d + tau - 1 <= half - 1.
        let Some(limit) = half.checked_sub(tau + d) else {
            break;
        };
        while fit > 0 && first_deps[fit - 1] > limit {
            fit -= 1;
        }
        if fit == 0 {
            break;
        }
        if node_best.is_none_or(|(bf, bt, _)| better(est, running, fit, bf, bt)) {
            node_best = Some((running, fit, d));
        }
        // The next change: the fit drops once a + d + tau - 1 passes half - 1 for the
        // last departure that fits, at d = limit - a + 1 past this one.
        let fit_change = d + (limit - first_deps[fit - 1]) + 1;
        let end = fit_change.min(half + 1);
        let mut next = d + 1;
        while next + 8 <= end && diff[next..next + 8].iter().fold(0, |x, &y| x | y) == 0 {
            next += 8;
        }
        while next < end && diff[next] == 0 {
            next += 1;
        }
        // Delays skipped had no difference: the running sum is unchanged.
        d = next;
    }
    node_best
}

/// The best (free, fit, d) of one node from dense counts: d = 1, 2, ... while some
/// departure's window still fits in the first half.
fn scan_dense(
    first_deps: &[usize],
    free: &[usize],
    tau: usize,
    half: usize,
    est: Estimate,
) -> Option<(usize, usize, usize)> {
    let mut node_best: Option<(usize, usize, usize)> = None;
    // The departures that fit only shrink as d grows: a pointer, not a search.
    let mut fit = first_deps.len();
    // The record of the delay before: where it repeats (most delays: the counts change
    // only at the ends of the pairs' intervals), it cannot be better than the best, which
    // it either is or did not beat (as in `scan_events`), and the comparison is skipped.
    let mut last = (usize::MAX, 0);
    for (d, &free_count) in free.iter().enumerate().take(half + 1).skip(1) {
        // Departures a with a + d + tau - 1 <= half - 1.
        let Some(limit) = half.checked_sub(tau + d) else {
            break;
        };
        while fit > 0 && first_deps[fit - 1] > limit {
            fit -= 1;
        }
        if fit == 0 {
            break;
        }
        if (free_count, fit) == last {
            continue;
        }
        last = (free_count, fit);
        if node_best.is_none_or(|(bf, bt, _)| better(est, free_count, fit, bf, bt)) {
            node_best = Some((free_count, fit, d));
        }
    }
    node_best
}

/// [`scan_dense`] on the pairs' interval ends alone. Between two delays at which a count
/// or the fit changes nothing changes, and an equal record never replaces the best (ties
/// go to the smaller delay), so only those delays need looking at.
fn scan_events(
    first_deps: &[usize],
    item: &NodeTau,
    half: usize,
    est: Estimate,
) -> Option<(usize, usize, usize)> {
    let tau = item.tau;
    let mut ev: Vec<(usize, isize)> = vec![(1, 0)];
    for &a in first_deps {
        let from = item.gaps.partition_point(|g| g.0 <= a);
        for &(lo, hi) in &item.gaps[from..] {
            ev.push((lo - a, 1));
            ev.push((hi + 1 - a, -1));
        }
        // Departure a stops fitting at d = half - tau - a + 1.
        if let Some(last) = half.checked_sub(tau + a) {
            ev.push((last + 1, 0));
        }
    }
    ev.sort_unstable();
    let mut node_best: Option<(usize, usize, usize)> = None;
    let mut fit = first_deps.len();
    let mut running = 0isize;
    let mut t = 0;
    while t < ev.len() {
        let d = ev[t].0;
        while t < ev.len() && ev[t].0 == d {
            running += ev[t].1;
            t += 1;
        }
        if d > half {
            break;
        }
        let Some(limit) = half.checked_sub(tau + d) else {
            break;
        };
        while fit > 0 && first_deps[fit - 1] > limit {
            fit -= 1;
        }
        if fit == 0 {
            break;
        }
        let free_count = running.max(0) as usize;
        if node_best.is_none_or(|(bf, bt, _)| better(est, free_count, fit, bf, bt)) {
            node_best = Some((free_count, fit, d));
        }
    }
    node_best
}

use rustfft::num_complex::Complex;

/// What the nodes of one [`intruders`] call share: the transform size, its plan (made
/// by the first node that needs it) and the pool of buffers.
struct Shared<'a> {
    size: usize,
    plan: &'a std::sync::OnceLock<std::sync::Arc<dyn rustfft::Fft<f64>>>,
    pool: &'a std::sync::Mutex<Vec<Buffers>>,
}

/// The buffers of one thread's correlations (16 bytes per point each).
struct Buffers {
    scratch: Vec<Complex<f64>>,
    dep: Vec<Complex<f64>>,
    buf: Vec<Complex<f64>>,
}

impl Buffers {
    fn new(forward: &dyn rustfft::Fft<f64>) -> Buffers {
        let size = forward.len();
        Buffers {
            scratch: vec![Complex::default(); forward.get_inplace_scratch_len()],
            dep: vec![Complex::default(); size],
            buf: vec![Complex::default(); size],
        }
    }
}

/// The free-window counts of the fractions `which` of `todo` by correlation:
/// free[d] = Σ over departures a of F(a + d), F the indicator of the window starts (the
/// union of the gaps' ranges). Pairs with a start before the departure land on lags ≤ 0,
/// which the size (above 2H) keeps apart from the lags 1..=H read.
///
/// Few transforms: the departure spectrum is made once per node; the fractions' F are
/// packed as digits of base B > D (D departures bound every count) into real channels,
/// as many digits as the rounding error allows, and two channels share one complex
/// transform (ch1 + i ch2; the product with the departures' conjugate spectrum inverts to
/// corr1 + i corr2). Exact: the error bound keeps every packed count within 0.05 of its
/// integer; a count that comes out further than 0.25 from one is `None`, and is then
/// walked instead.
fn correlate_windows(
    forward: &dyn rustfft::Fft<f64>,
    buffers: &mut Buffers,
    first_visits: &[usize],
    first_deps: &[usize],
    todo: &[NodeTau],
    which: &[usize],
    half: usize,
) -> Vec<Option<Vec<usize>>> {
    let Buffers { scratch, dep, buf } = buffers;
    let size = buf.len();
    dep.iter_mut().for_each(|z| *z = Complex::default());
    for &a in first_deps {
        dep[a].re = 1.0;
    }
    forward.process_with_scratch(dep, scratch);
    // Digits per channel: the packed F is below B^(digits - 1) (1 + 1/B), and the
    // correlation's error about 2.2e-16 log2(S) |Dep| |F| (norms 2).
    let base = (first_deps.len() + 1).next_power_of_two() as f64;
    let log = f64::from(size.trailing_zeros());
    let error = |digits: i32| {
        2.2e-16
            * log
            * (first_deps.len() as f64).sqrt()
            * base.powi(digits - 1)
            * 1.01
            * (half as f64).sqrt()
    };
    let digits = (1..=3).rev().find(|&g| error(g) < 0.05).unwrap_or(1) as usize;
    let channels: Vec<&[usize]> = which.chunks(digits).collect();
    let mut out: Vec<Option<Vec<usize>>> = vec![None; todo.len()];
    let n = size as f64;
    for pair in channels.chunks(2) {
        buf.iter_mut().for_each(|z| *z = Complex::default());
        // (tau, digit weight) of each fraction of the two channels.
        let digits_of = |part: usize| -> Vec<(usize, f64)> {
            pair.get(part).map_or(Vec::new(), |channel| {
                (0..channel.len())
                    .map(|g| (todo[channel[g]].tau, base.powi(g as i32)))
                    .collect()
            })
        };
        let (re, im) = (digits_of(0), digits_of(1));
        // One pass over the first half: a step s between two visits (past the first) is a
        // window start of a fraction when its next visit, or H, is at least tau away, as
        // the gaps' ranges [v + 1, b - tau] say.
        for (u, &at) in first_visits.iter().enumerate() {
            let b = first_visits.get(u + 1).copied().unwrap_or(half);
            for (z, s) in buf[at + 1..b].iter_mut().zip(at + 1..) {
                let room = b - s;
                for &(tau, w) in &re {
                    if room >= tau {
                        z.re += w;
                    }
                }
                for &(tau, w) in &im {
                    if room >= tau {
                        z.im += w;
                    }
                }
            }
        }
        forward.process_with_scratch(buf, scratch);
        // The inverse by the forward plan: ifft(Z conj(D)) = conj(fft(conj(Z) D)) / S, so
        // one plan serves (its twiddles are half the planning); the real part is read as
        // it is, the imaginary one negated.
        for (z, d) in buf.iter_mut().zip(dep.iter()) {
            *z = z.conj() * d;
        }
        forward.process_with_scratch(buf, scratch);
        let (shift, mask) = (base.log2() as u32, base as u64 - 1);
        let scale = 1.0 / n; // a power of two: exact
        // Both channels in one pass over the buffer (it is read from memory once).
        let mut counts: Vec<Vec<Vec<usize>>> = pair
            .iter()
            .map(|channel| vec![vec![0; half + 1]; channel.len()])
            .collect();
        let mut exact = [true; 2];
        // Lags past the last window start hold 0, read like the others (size > 2H).
        for (d, z) in buf[..=half].iter().enumerate() {
            for (part, digits) in counts.iter_mut().enumerate() {
                let x = if part == 0 { z.re } else { -z.im } * scale;
                // The nearest integer of x >= -0.5 by truncation (no libm call); a more
                // negative x becomes 0 and fails the test below, as a wrong count must.
                let mut packed = (x + 0.5).max(0.0) as u64;
                exact[part] &= (x - packed as f64).abs() < 0.25;
                for c in digits.iter_mut() {
                    c[d] = (packed & mask) as usize;
                    packed >>= shift;
                }
                exact[part] &= packed == 0;
            }
        }
        for ((channel, digits), exact) in pair.iter().zip(counts).zip(exact) {
            for (&t, mut c) in channel.iter().zip(digits) {
                c[0] = 0;
                out[t] = exact.then_some(c);
            }
        }
    }
    which.iter().map(|&t| out[t].take()).collect()
}

/// The first form of [`intrude`], one walk over every later gap per departure and a
/// binary search per delay: the oracle of the faster one.
#[cfg(test)]
fn intrude_reference(
    instance: &Instance,
    visits: &[Vec<usize>],
    k_len: usize,
    fraction: f64,
    est: Estimate,
) -> Intruder {
    let c = instance.step_seconds;
    let half = k_len / 2;
    let mut per_node = Vec::new();
    // (free, fit, position in per_node) of the best so far.
    let mut best: Option<(usize, usize, usize)> = None;
    for (i, v) in visits.iter().enumerate() {
        let period = instance.periods.get(i).copied().unwrap_or(f64::NAN);
        let Some(tau) = tau_steps(fraction, period, c) else {
            continue;
        };
        if tau + 1 > half {
            continue; // no window of a first-half departure fits in the first half
        }
        let deps = departures(v, k_len);
        let first_deps: Vec<usize> = deps.iter().copied().filter(|&a| a < half).collect();
        if first_deps.is_empty() {
            continue;
        }
        // free_count[d]: first-half departures whose window at delay d is free and ends
        // before `half`, by a difference array over each gap after the departure.
        let mut diff = vec![0isize; half + 2];
        let first_end = v.partition_point(|&x| x < half);
        for &a in &first_deps {
            let mut u = v.partition_point(|&x| x < a);
            while u < first_end {
                let b = if u + 1 < first_end { v[u + 1] } else { half };
                // Window starts s in [v[u] + 1, b - tau] lie in this gap.
                if b >= v[u] + 1 + tau {
                    let lo = v[u] + 1 - a;
                    let hi = b - tau - a;
                    diff[lo] += 1;
                    diff[hi + 1] -= 1;
                }
                if b == half {
                    break;
                }
                u += 1;
            }
        }
        let mut node_best: Option<(usize, usize, usize)> = None; // (free, fit, d)
        let mut running = 0isize;
        running += diff[0];
        for (d, &dd) in diff.iter().enumerate().take(half + 1).skip(1) {
            running += dd;
            // Departures a with a + d + tau - 1 <= half - 1.
            let Some(limit) = half.checked_sub(tau + d) else {
                break;
            };
            let fit = first_deps.partition_point(|&a| a <= limit);
            if fit == 0 {
                break;
            }
            let free_count = running.max(0) as usize;
            if node_best.is_none_or(|(bf, bt, _)| better(est, free_count, fit, bf, bt)) {
                node_best = Some((free_count, fit, d));
            }
        }
        let Some((free_count, fit, d)) = node_best else {
            continue;
        };
        let seen = Seen {
            free_count,
            fit,
            delay: d,
            tau,
        };
        let attack = measured(instance, k_len, i, v, &deps, fraction, seen, est);
        if best.is_none_or(|(bf, bt, _)| better(est, free_count, fit, bf, bt)) {
            best = Some((free_count, fit, per_node.len()));
        }
        per_node.push(attack);
    }
    Intruder::of(fraction, half, per_node, best)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::idleness::test_util::line;

    /// One UAV back and forth on the line: node 0 every 8 steps, node 1 every 4.
    fn shuttle(horizon: usize) -> Vec<u32> {
        [0, 3, 1, 4, 2, 4, 1, 3]
            .iter()
            .cycle()
            .take(horizon)
            .copied()
            .collect()
    }

    fn only(f: f64) -> PrivacySettings {
        PrivacySettings {
            tau_fractions: vec![f],
            ..PrivacySettings::default()
        }
    }

    /// Tiny deterministic generator for the brute-force comparisons.
    fn lcg(seed: &mut u64) -> u64 {
        *seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        *seed >> 33
    }

    #[test]
    fn intruder_wins_every_time_on_long_periodic_gaps() {
        // Node 0 (T = 40 s = 8 steps) is revisited every 8 steps; tau = 0.5 T = 4 steps.
        let inst = line(200, vec![40.0, 20.0, 40.0], vec![0]);
        let plan = Plan::new(vec![shuttle(200)]);
        let out = privacy(&inst, &plan, &only(0.5));
        let r = &out.intruder[0];
        assert_eq!(r.learn_steps, 100);
        let t = r.target.as_ref().unwrap();
        assert!(r.attempts > 0);
        assert_eq!(r.successes, r.attempts);
        assert_eq!(r.success_rate, 1.0);
        assert!(t.samples > 0);
        assert_eq!(
            t.free_windows, t.samples,
            "every first-half window was free"
        );
        assert_eq!(t.delay_steps, 1, "it attacks right after a departure");
        let a = r.per_node.iter().find(|a| a.index == 0).unwrap();
        assert_eq!((a.tau_steps, a.delay_steps), (4, 1));
        // Departures at k0 = 0, 8, ..., 88 have their window inside the first half.
        assert_eq!((a.free_windows, a.samples), (12, 12));
        assert_eq!(a.estimated, 13.0 / 14.0);
        assert!(a.attempts > 0);
        assert_eq!(a.success_rate, 1.0);
        assert_eq!(out.headline_intruder_success(), Some(1.0));
        assert_eq!(out.intruder_success(0.25), None);
    }

    #[test]
    fn intruder_never_wins_when_every_gap_is_shorter_than_tau() {
        // Gaps are at most 8 steps; tau = 0.25 * 400 s = 20 steps at every node.
        let inst = line(200, vec![400.0; 3], vec![0]);
        let plan = Plan::new(vec![shuttle(200)]);
        let out = privacy(&inst, &plan, &only(0.25));
        let r = &out.intruder[0];
        assert_eq!(r.successes, 0);
        assert_eq!(r.success_rate, 0.0);
        assert!(r.target.is_some());
        for a in &r.per_node {
            assert_eq!(a.tau_steps, 20);
            assert_eq!(a.free_windows, 0);
            assert_eq!(a.successes, 0);
        }
    }

    #[test]
    fn a_gap_equal_to_tau_is_not_enough() {
        // Node 0: gap 8 steps, tau = 1.0 T = 8 steps: only 7 free steps between visits.
        let inst = line(200, vec![40.0, 1000.0, 40.0], vec![0]);
        let plan = Plan::new(vec![shuttle(200)]);
        let out = privacy(&inst, &plan, &only(1.0));
        let r = &out.intruder[0];
        let a = r.per_node.iter().find(|a| a.index == 0).unwrap();
        assert_eq!(a.tau_steps, 8);
        assert_eq!(a.free_windows, 0);
        assert_eq!(a.successes, 0);
        assert_eq!(r.successes, 0);
    }

    #[test]
    fn the_intruder_is_the_same_on_one_and_two_threads() {
        let mut seed = 7u64;
        let k = 400;
        let inst = line(k, vec![40.0, 20.0, 60.0], vec![0, 2]);
        // Two UAVs wandering the line 0-3-1-4-2 at random, turning only on task nodes.
        const CHAIN: [u32; 5] = [0, 3, 1, 4, 2];
        let walk = |seed: &mut u64, start: usize| -> Vec<u32> {
            let (mut at, mut up) = (start, start == 0);
            (0..k)
                .map(|_| {
                    let here = CHAIN[at];
                    if at % 2 == 0 {
                        up = at == 0 || (at < 4 && lcg(seed).is_multiple_of(2));
                    }
                    at = if up { at + 1 } else { at - 1 };
                    here
                })
                .collect()
        };
        let plan = Plan::new(vec![walk(&mut seed, 0), walk(&mut seed, 4)]);
        let settings = PrivacySettings::default();
        let run = |threads| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap()
                .install(|| privacy(&inst, &plan, &settings))
        };
        let one = run(1);
        assert!(one.intruder.iter().any(|r| !r.per_node.is_empty()));
        assert_eq!(one, run(2));
    }

    #[test]
    fn intruder_measures_what_it_estimated_on_a_changing_plan() {
        // First half: node 0 every 8 steps; second half: a second UAV halves its gaps.
        let k = 160;
        let inst = line(k, vec![40.0, 20.0, 40.0], vec![0, 2]);
        let a = shuttle(k);
        let b: Vec<u32> = (0..k)
            .map(|k0| {
                if k0 < 80 {
                    [2, 4][k0 % 2]
                } else {
                    [2, 4, 1, 3, 0, 3, 1, 4][k0 % 8]
                }
            })
            .collect();
        let plan = Plan::new(vec![a, b]);
        let out = privacy(&inst, &plan, &only(0.5));
        let r = &out.intruder[0];
        let n0 = r.per_node.iter().find(|a| a.index == 0).unwrap();
        assert_eq!(n0.free_windows, n0.samples);
        assert!(n0.attempts > 0);
        assert_eq!(n0.successes, 0, "node 0 is now revisited every 4 steps");
    }

    #[test]
    fn laplace_weighs_evidence_where_the_plug_in_takes_a_fluke() {
        // Node 0 only (the others need more than the first half); tau = 2 steps, K = 100.
        // First half: visits every 3 steps with two gaps of 2, then nothing from 41 on.
        let first = [0, 3, 6, 8, 11, 14, 17, 20, 23, 26, 29, 32, 35, 38, 40];
        let mut v: Vec<usize> = first.to_vec();
        v.extend([
            50, 52, 55, 58, 61, 64, 67, 70, 73, 76, 79, 82, 85, 88, 91, 94, 97,
        ]);
        let visits = vec![v, Vec::new(), Vec::new()];
        let inst = line(100, vec![10.0, 1e6, 1e6], vec![0]);
        let plug = intrude(&inst, &visits, 100, 1.0, Estimate::PlugIn);
        let lap = intrude(&inst, &visits, 100, 1.0, Estimate::Laplace);
        let (p, l) = (plug.target.unwrap(), lap.target.unwrap());
        assert_eq!(p.tau_steps, 2);
        // Plug-in: a delay only the earliest departures reach, all free: 3/3 = 1.
        assert_eq!((p.free_windows, p.samples, p.estimated), (3, 3, 1.0));
        assert_eq!(p.delay_steps, 41);
        // Laplace: 13 of 15 right after a departure, (13 + 1) / (15 + 2) > (3 + 1) / (3 + 2).
        assert_eq!((l.delay_steps, l.free_windows, l.samples), (1, 13, 15));
        assert_eq!(l.estimated, 14.0 / 17.0);
        // Measured on the second half: 17 departures, each with a window before K; the one
        // gap of 2 (50 -> 52) fails.
        assert_eq!((l.attempts, l.successes), (17, 16));
        assert_eq!(p.attempts, 3);
    }

    #[test]
    fn odd_plans_do_not_panic() {
        let s = PrivacySettings::default();
        for k in [1, 2, 3] {
            let inst = line(k, vec![40.0, 20.0, 40.0], vec![0]);
            let out = privacy(&inst, &Plan::default(), &s);
            assert_eq!(out.uavs.len(), 0);
            assert_eq!(out.headline_intruder_success(), Some(0.0));
            let out = privacy(&inst, &Plan::new(vec![shuttle(k)]), &s);
            assert_eq!(out.intruder.len(), 4);
            let bad = vec![7, u32::MAX, 0, 0, 1][..k].to_vec();
            let _ = privacy(&inst, &Plan::new(vec![bad.clone(), vec![]]), &s);
            let _ = privacy(&inst, &Plan::new(vec![bad.clone(), bad]), &s);
        }
        let mut inst = line(50, vec![0.0, f64::NAN, -1.0], vec![0]);
        inst.labels.clear();
        let out = privacy(&inst, &Plan::new(vec![shuttle(50)]), &s);
        let v = serde_json::to_value(&out).unwrap();
        let back: Privacy = serde_json::from_value(v).unwrap();
        assert_eq!(back, out);
    }

    #[test]
    fn periodic_cycle_has_zero_conditional_entropy() {
        let inst = line(400, vec![40.0, 20.0, 40.0], vec![0]);
        let out = privacy(
            &inst,
            &Plan::new(vec![shuttle(400)]),
            &PrivacySettings::default(),
        );
        // Task sequence 0 1 2 1 0 1 2 1 ...: after one node (h = 1) node 1 is ambiguous.
        let u = &out.uavs[0];
        assert_eq!(u.arrivals, 200);
        assert!(u.entropy[0].value > 0.0);
        assert!(u.entropy[1].value.abs() < 1e-12);
        assert!(u.entropy[2].value.abs() < 1e-12);
        // A cycle of distinct nodes is known after one.
        let cyc: Vec<u32> = [0, 1, 2].iter().cycle().take(90).copied().collect();
        for h in 1..=3 {
            let (value, samples) = conditional_entropy(&cyc, h);
            assert_eq!(value, 0.0);
            assert_eq!(samples, 90 - h);
        }
        // A fair coin after any history of an i.i.d.-like sequence: ln 2 by hand.
        let s = [0, 0, 0, 1, 1, 0, 1, 1, 0];
        let (value, samples) = conditional_entropy(&s, 1);
        // Pairs: 00 00 01 11 10 01 11 10: after 0: 0,0,1,1 -> ln 2; after 1: 1,0,1,0 -> ln 2.
        assert_eq!(samples, 8);
        assert!((value - std::f64::consts::LN_2).abs() < 1e-12);
        assert_eq!(conditional_entropy(&s, 9), (0.0, 0));
        assert_eq!(out.entropy_mean(2), Some(u.entropy[1].value));
    }

    #[test]
    fn periodic_sequence_has_a_long_repeat() {
        let cyc: Vec<u32> = [0, 1, 2, 3, 4].iter().cycle().take(100).copied().collect();
        assert_eq!(longest_repeat(&cyc), (95, 0, 5));
        let inst = line(400, vec![40.0, 20.0, 40.0], vec![0]);
        let out = privacy(
            &inst,
            &Plan::new(vec![shuttle(400)]),
            &PrivacySettings::default(),
        );
        let r = &out.uavs[0].repeat;
        assert_eq!((r.length, r.first, r.again), (196, 0, 4));
        assert_eq!(&r.run[..5], &["a", "b", "c", "b", "a"]);
        assert_eq!(out.longest_repeat, 196);
        assert_eq!(longest_repeat(&[3, 1, 2]), (0, 0, 0));
        assert_eq!(longest_repeat(&[]), (0, 0, 0));
        assert_eq!(longest_repeat(&[1, 2, 1, 2, 1]), (3, 0, 2));
    }

    #[test]
    fn longest_repeat_matches_brute_force() {
        let mut seed = 12345u64;
        for case in 0..300 {
            let n = (lcg(&mut seed) % 40) as usize;
            let alpha = 1 + (case % 4) as u64;
            let s: Vec<u32> = (0..n).map(|_| (lcg(&mut seed) % alpha) as u32).collect();
            // Brute force: longest length with two distinct starts; earliest first start.
            let mut want = (0, 0, 0);
            'len: for len in (1..n).rev() {
                for i in 0..n - len + 1 {
                    if let Some(j) = (i + 1..n - len + 1).find(|&j| s[j..j + len] == s[i..i + len])
                    {
                        want = (len, i, j);
                        break 'len;
                    }
                }
            }
            assert_eq!(longest_repeat(&s), want, "{s:?}");
            let sa = suffix_array(&s);
            for t in 1..sa.len() {
                assert!(s[sa[t - 1]..] < s[sa[t]..], "{s:?}");
            }
        }
    }

    #[test]
    fn intruder_estimates_match_a_direct_count() {
        let mut seed = 99u64;
        let mut telling = 0;
        for case in 0..200 {
            let k = 2 + (lcg(&mut seed) % 120) as usize;
            let m = 1 + (case % 3);
            let paths: Vec<Vec<u32>> = (0..m)
                .map(|_| (0..k).map(|_| (lcg(&mut seed) % 9) as u32).collect())
                .collect();
            let periods = vec![10.0 + (case % 7) as f64 * 5.0, 20.0, 35.0];
            let inst = line(k, periods, vec![0; m]);
            let plan = Plan::new(paths);
            let f = [0.25, 0.5, 1.0][case % 3];
            let got = &privacy(&inst, &plan, &only(f)).intruder[0];
            let visits = visit_steps(3, &plan, k);
            let half = k / 2;
            let mut want = Vec::new();
            for (i, v) in visits.iter().enumerate() {
                let tau = tau_steps(f, inst.periods[i], 5.0).unwrap();
                let deps = departures(v, k);
                let mut node_best: Option<(usize, usize, usize)> = None;
                for d in 1..=half {
                    let fit: Vec<usize> = deps
                        .iter()
                        .copied()
                        .filter(|&a| a < half && a + d + tau <= half)
                        .collect();
                    if fit.is_empty() {
                        continue;
                    }
                    let ok = fit.iter().filter(|&&a| free(v, a + d, tau)).count();
                    if node_best
                        .is_none_or(|(bf, bt, _)| better(Estimate::Laplace, ok, fit.len(), bf, bt))
                    {
                        node_best = Some((ok, fit.len(), d));
                    }
                }
                if let Some((ok, fit, d)) = node_best {
                    let tries: Vec<usize> = deps
                        .iter()
                        .copied()
                        .filter(|&a| a >= half && a + d + tau <= k)
                        .collect();
                    let wins = tries.iter().filter(|&&a| free(v, a + d, tau)).count();
                    want.push((i, d, ok, fit, tries.len(), wins));
                }
            }
            let have: Vec<_> = got
                .per_node
                .iter()
                .map(|a| {
                    let (ok, fit) = (a.free_windows, a.samples);
                    assert_eq!(a.estimated, (ok + 1) as f64 / (fit + 2) as f64);
                    (a.index, a.delay_steps, ok, fit, a.attempts, a.successes)
                })
                .collect();
            assert_eq!(have, want, "case {case}");
            telling += want
                .iter()
                .filter(|w| w.2 > 0 && w.2 < w.3 && w.5 > 0)
                .count();
        }
        assert!(telling > 20, "{telling}");
    }

    #[test]
    fn intruder_equals_its_first_form() {
        let mut seed = 4242u64;
        for case in 0..300 {
            let k = 2 + (lcg(&mut seed) % 300) as usize;
            let m = 1 + (case % 4);
            // Few distinct nodes for dense visits, many for sparse ones.
            let alpha = [4, 9, 30][case % 3];
            let paths: Vec<Vec<u32>> = (0..m)
                .map(|_| (0..k).map(|_| (lcg(&mut seed) % alpha) as u32).collect())
                .collect();
            let periods = vec![5.0 + (case % 11) as f64 * 5.0, 20.0, 60.0];
            let inst = line(k, periods, vec![0; m]);
            let plan = Plan::new(paths);
            let visits = visit_steps(3, &plan, k);
            for f in [0.1, 0.25, 0.5, 1.0] {
                for est in [Estimate::Laplace, Estimate::PlugIn] {
                    let want = intrude_reference(&inst, &visits, k, f, est);
                    assert_eq!(
                        intrude(&inst, &visits, k, f, est),
                        want,
                        "case {case} f {f}"
                    );
                }
            }
            // All fractions at once (the FFT packs them as digits, two channels a
            // transform), by every way of counting, whatever the cost rule picks.
            let fractions = [0.1, 0.25, 0.5, 1.0, 0.05, 0.75, 2.0][..1 + case % 7].to_vec();
            for est in [Estimate::Laplace, Estimate::PlugIn] {
                let want: Vec<Intruder> = fractions
                    .iter()
                    .map(|&f| intrude_reference(&inst, &visits, k, f, est))
                    .collect();
                for how in [
                    None,
                    Some(Count::Events),
                    Some(Count::Walk),
                    Some(Count::Fft),
                ] {
                    let got = intruders(&inst, &visits, k, &fractions, est, how);
                    assert_eq!(got, want, "case {case} {how:?}");
                }
            }
        }
    }

    #[test]
    fn the_walk_skips_to_the_same_attack_on_long_sparse_plans() {
        // Long runs of delays without a change (what `scan_walk` skips eight at a time),
        // against the other two ways of counting.
        let mut seed = 99u64;
        for case in 0..40 {
            let k = 2_000 + (lcg(&mut seed) % 6_000) as usize;
            let m = 1 + case % 3;
            let paths: Vec<Vec<u32>> = (0..m)
                .map(|_| {
                    (0..k)
                        .map(|_| match lcg(&mut seed) % 97 {
                            0 => 0,
                            1 => 1,
                            2 => 2,
                            _ => 3,
                        })
                        .collect()
                })
                .collect();
            let inst = line(k, vec![20.0, 100.0 + case as f64, 400.0], vec![0; m]);
            let visits = visit_steps(3, &Plan::new(paths), k);
            let fractions = [0.1, 0.25, 0.5, 1.0];
            for est in [Estimate::Laplace, Estimate::PlugIn] {
                let walk = intruders(&inst, &visits, k, &fractions, est, Some(Count::Walk));
                for how in [Count::Events, Count::Fft] {
                    let other = intruders(&inst, &visits, k, &fractions, est, Some(how));
                    assert_eq!(walk, other, "case {case} {how:?}");
                }
            }
        }
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(64))]
        /// The intruder equals its first form on random plans: long ones too, where the
        /// cost rule picks the FFT by itself, and with many fractions packed at once.
        #[test]
        fn intruder_equals_its_first_form_on_random_plans(
            k in 2usize..3000,
            m in 1usize..4,
            alpha in 3u32..40,
            seed in proptest::prelude::any::<u64>(),
            periods in proptest::collection::vec(1.0f64..400.0, 3),
            fractions in proptest::collection::vec(0.01f64..2.0, 1..7),
            plug_in in proptest::prelude::any::<bool>(),
        ) {
            let mut seed = seed;
            let paths: Vec<Vec<u32>> = (0..m)
                .map(|_| (0..k).map(|_| (lcg(&mut seed) % u64::from(alpha)) as u32).collect())
                .collect();
            let inst = line(k, periods, vec![0; m]);
            let plan = Plan::new(paths);
            let visits = visit_steps(3, &plan, k);
            let est = if plug_in { Estimate::PlugIn } else { Estimate::Laplace };
            let want: Vec<Intruder> = fractions
                .iter()
                .map(|&f| intrude_reference(&inst, &visits, k, f, est))
                .collect();
            for how in [None, Some(Count::Events), Some(Count::Walk), Some(Count::Fft)] {
                let got = intruders(&inst, &visits, k, &fractions, est, how);
                proptest::prop_assert_eq!(&got, &want, "{:?}", how);
            }
        }
    }

    #[test]
    fn metrics_cost_counts_the_scans_and_prices_hostile_plans_higher() {
        // The two-pointer count of following's scans equals a brute-force count.
        let mut seed = 5u64;
        for case in 0..50 {
            let k = 2 + (lcg(&mut seed) % 200) as usize;
            let m = 1 + case % 5;
            let paths: Vec<Vec<u32>> = (0..m)
                .map(|_| (0..k).map(|_| (lcg(&mut seed) % 6) as u32).collect())
                .collect();
            let plan = Plan::new(paths);
            let lag = 1 + case % 25;
            let mut want = 0.0;
            let mut at: Vec<Vec<usize>> = vec![Vec::new(); 3];
            for p in &plan.paths {
                for w in task_sequence(3, p).windows(2) {
                    at[w[1].node as usize].push(w[1].step);
                }
            }
            for list in &mut at {
                list.sort_unstable();
                for p in 0..list.len() {
                    let mut q = p;
                    want += 1.0;
                    while q > 0 && list[q - 1] + lag >= list[p] {
                        q -= 1;
                        want += 1.0;
                    }
                }
            }
            assert_eq!(follow_scans(3, &plan, k, lag), want, "case {case}");
        }
        // Many UAVs shuttling together between nodes 0 and 1 (an arrival every 2 steps):
        // every arrival scans the 50 UAVs' arrivals of its last L = 20 steps.
        let k = 2000;
        let inst = line(k, vec![40.0, 20.0, 40.0], vec![0; 50]);
        let shuttle: Vec<u32> = (0..k).map(|k0| [0, 3, 1, 3][k0 % 4]).collect();
        let herd = Plan::new(vec![shuttle.clone(); 50]);
        let one = Plan::new(vec![shuttle]);
        let s = PrivacySettings::default();
        let (h, o) = (
            metrics_cost(&inst, &herd, &s, 1),
            metrics_cost(&inst, &one, &s, 1),
        );
        assert!(h.following_scans > 50.0 * 1000.0 * 5.0 * 50.0, "{h:?}");
        assert!(o.following_scans < 1000.0 * 12.0, "{o:?}");
        assert!(h.cpu_seconds > 10.0 * o.cpu_seconds);
        assert!(h.seconds(4) <= h.cpu_seconds && h.bytes > o.bytes);
        assert_eq!(
            o.intruder_nodes, 2,
            "nodes 0 and 1 are left, node 2 never visited"
        );
    }

    #[test]
    fn following_is_counted() {
        // Task nodes 0 and 2 joined through 1 (s = 2 segments each side).
        // UAV 1: 0 v 1 v 2 ...; UAV 2 does the same 2 steps later: it retraces 0 -> 1 and
        // 1 -> 2 of UAV 1 within L = 20 steps (UAV 2 stands on node 0 at k0 = 2).
        let inst = line(9, vec![40.0, 20.0, 40.0], vec![0, 0]);
        let a = vec![0, 3, 1, 4, 2, 4, 1, 3, 0];
        let b = vec![3, 3, 0, 3, 1, 4, 2, 4, 1];
        let plan = Plan::new(vec![a, b]);
        let mut s = PrivacySettings::default();
        let out = privacy(&inst, &plan, &s);
        let f = &out.following;
        // UAV 1 arrivals with a previous node: 1, 2, 1, 0 (4); UAV 2: 1, 2, 1 (3).
        assert_eq!(f.arrivals, 7);
        // UAV 2 follows at its arrivals at 1 (0 -> 1), 2 (1 -> 2) and 1 (2 -> 1).
        assert_eq!(f.events, 3);
        assert_eq!(
            f.pairs,
            vec![FollowPair {
                follower: 2,
                leader: 1,
                events: 3
            }]
        );
        assert!((f.rate - 3.0 / 7.0).abs() < 1e-12);
        // Lag 1: UAV 2 is 2 steps behind: nothing.
        s.follow_lag = 1;
        assert_eq!(privacy(&inst, &plan, &s).following.events, 0);
        s.follow_lag = 2;
        assert_eq!(privacy(&inst, &plan, &s).following.events, 3);
        // Crossing in opposite directions is not following...
        let short = line(5, vec![40.0, 20.0, 40.0], vec![0, 2]);
        let plan = Plan::new(vec![vec![0, 3, 1, 4, 2], vec![2, 4, 1, 3, 0]]);
        let out = privacy(&short, &plan, &PrivacySettings::default());
        assert_eq!(out.following.arrivals, 4);
        assert_eq!(out.following.events, 0);
        // ... but once both turn back, each retraces hops the other flew 4 steps before:
        // UAV 1 flies 2 -> 1 at k0 = 6 and 1 -> 0 at k0 = 8 after UAV 2 did at k0 = 2, 4;
        // UAV 2 flies 0 -> 1 and 1 -> 2 after UAV 1 likewise.
        let plan = Plan::new(vec![
            vec![0, 3, 1, 4, 2, 4, 1, 3, 0],
            vec![2, 4, 1, 3, 0, 3, 1, 4, 2],
        ]);
        let out = privacy(&inst, &plan, &PrivacySettings::default());
        assert_eq!(out.following.events, 4);
        let pair = |follower, leader| FollowPair {
            follower,
            leader,
            events: 2,
        };
        assert_eq!(out.following.pairs, vec![pair(1, 2), pair(2, 1)]);
    }
}
