//! Replanning after the site changed: task nodes added or removed, edges added or dropped
//! (`omaco replan --site`, `--add-node`, `--remove-node`; `docs/operations.md`).
//!
//! The new site is a scenario; it is compared with the plan's graph by node id. The whole
//! plan lives on the union of both: every node of the plan stays (a removed one with its
//! edges, as a node that no longer needs visiting; its task span ends at the event), the
//! new nodes are appended (their span begins at the event), a dropped edge between kept
//! nodes leaves the graph (refused if the kept prefix or a committed edge flies it). The
//! rest is planned on the new site alone, from the state at the event (a new node never
//! visited), and mapped back onto the union to be glued to the prefix.

use std::collections::HashMap;

use omaco_graph::{Discretised, EdgeInput, Node, Topology};
use omaco_model::{Plan, Problem, Scenario, SolverTable, Span, State};

use crate::replan::{Event, ReplanError, Replanned, glue, split};
use crate::{Observer, Planner};

/// What the new site changes, by node id.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SiteChange {
    pub added: Vec<String>,
    pub removed: Vec<String>,
    pub added_edges: Vec<(String, String)>,
    pub removed_edges: Vec<(String, String)>,
    /// Kept nodes whose period the site changes: (id, old, new seconds).
    pub periods: Vec<(String, f64, f64)>,
}

impl SiteChange {
    /// The change as events, one phrase each (recorded in the plan file); a new node's
    /// edges are counted with it.
    pub fn phrases(&self) -> Vec<String> {
        let mut out = Vec::new();
        let new = |n: &String| self.added.contains(n);
        for n in &self.added {
            let edges = self
                .added_edges
                .iter()
                .filter(|(a, b)| a == n || b == n)
                .count();
            out.push(format!("add node {n} ({edges} edge(s))"));
        }
        out.extend(self.removed.iter().map(|n| format!("remove node {n}")));
        out.extend(
            self.added_edges
                .iter()
                .filter(|(a, b)| !new(a) && !new(b))
                .map(|(a, b)| format!("add edge {a}-{b}")),
        );
        out.extend(
            self.removed_edges
                .iter()
                .map(|(a, b)| format!("remove edge {a}-{b}")),
        );
        out.extend(
            self.periods
                .iter()
                .map(|(n, _, t)| format!("period of {n} = {} s", omaco_graph::number(*t))),
        );
        out
    }
}

/// The comparison of a plan's site with a new one, and the union graph both live on.
struct Union {
    change: SiteChange,
    /// The parent's problem lifted onto the union (task spans of the whole plan set).
    lifted: Problem,
    /// The new site's problem.
    site: Problem,
    /// Per task node of the new site, its index in the union.
    union_of_site: Vec<u32>,
    /// Per node of the parent's graph, its node in the union (`None` on a dropped edge).
    union_of_old: Vec<Option<u32>>,
    /// Period events (kept nodes whose period the site changes).
    periods: Vec<Event>,
}

/// Where the nodes of `from` are in `to`: task nodes by `task`, the inner nodes of an edge
/// by their offset from its ends (an edge of `to` with the same ends and segments).
fn node_map(from: &Discretised, to: &Discretised, task: &[Option<u32>]) -> Vec<Option<u32>> {
    let mut by_ends = HashMap::with_capacity(to.edges().len());
    for (e, d) in to.edges().iter().enumerate() {
        by_ends.insert((d.a.min(d.b), d.a.max(d.b)), e as u32);
    }
    let mut out = vec![None; from.node_count()];
    out[..from.task_count()].copy_from_slice(&task[..from.task_count()]);
    for d in from.edges() {
        let (Some(a), Some(b)) = (task[d.a as usize], task[d.b as usize]) else {
            continue;
        };
        let Some(&e) = by_ends.get(&(a.min(b), a.max(b))) else {
            continue;
        };
        let t = to.edge(e);
        if t.segments != d.segments {
            continue;
        }
        for o in 1..d.segments {
            out[d.node_at(d.a, o) as usize] = Some(t.node_at(a, o));
        }
    }
    out
}

/// Compares the plan's site with `site` and builds the union, refusing what cannot be
/// done at step `at`.
fn union(problem: &Problem, plan: &Plan, at: usize, site: &Scenario) -> Result<Union, ReplanError> {
    let inst = &problem.instance;
    let k = inst.horizon;
    if at == 0 || at > k {
        return Err(ReplanError::Step { at, max: k });
    }
    let (c_old, c_new) = (inst.step_seconds, site.step_seconds());
    if (c_old - c_new).abs() > 1e-9 * c_old.max(c_new) {
        return Err(ReplanError::SiteStep {
            plan: c_old,
            site: c_new,
        });
    }
    let site_problem = site
        .problem()
        .map_err(|e| ReplanError::Site(e.to_string()))?;
    let n_old = inst.task_count;
    let labels = &inst.labels;
    let nodes = site.topology.nodes();
    let mut change = SiteChange::default();
    let mut periods = Vec::new();
    // Task nodes: the old ones keep their index, new ones follow.
    let mut union_of_site = Vec::with_capacity(nodes.len());
    let mut present = vec![false; n_old];
    let mut added_nodes = Vec::new();
    for (j, node) in nodes.iter().enumerate() {
        match labels.iter().position(|l| *l == node.id) {
            Some(i) => {
                let [x, y] = inst.positions[i];
                let tol = 1e-6 * x.abs().max(y.abs()).max(1.0);
                if (x - node.x).abs() > tol || (y - node.y).abs() > tol {
                    return Err(ReplanError::SiteMoved {
                        node: node.id.clone(),
                        from: [x, y],
                        to: [node.x, node.y],
                    });
                }
                let (_, hi) = inst.task_span(i);
                if hi < k {
                    return Err(ReplanError::SiteReadded {
                        node: node.id.clone(),
                        last: hi,
                    });
                }
                present[i] = true;
                let t = site.periods[j];
                if t != inst.periods[i] {
                    change.periods.push((node.id.clone(), inst.periods[i], t));
                    periods.push(Event::Period {
                        node: i,
                        seconds: t,
                    });
                }
                union_of_site.push(i as u32);
            }
            None => {
                change.added.push(node.id.clone());
                union_of_site.push((n_old + added_nodes.len()) as u32);
                added_nodes.push(j);
            }
        }
    }
    // Nodes that were still tasks at the event and are not in the site: removed now.
    let removed: Vec<usize> = (0..n_old)
        .filter(|&i| !present[i] && inst.task_span(i).1 >= k)
        .collect();
    change.removed = removed.iter().map(|&i| labels[i].clone()).collect();

    // Edges, by the union indices of their ends.
    let old_graph = &problem.graph;
    let new_graph = &site_problem.graph;
    let key = |a: u32, b: u32| (a.min(b), a.max(b));
    let new_edges: HashMap<(u32, u32), u32> = new_graph
        .edges()
        .iter()
        .map(|d| {
            (
                key(union_of_site[d.a as usize], union_of_site[d.b as usize]),
                d.segments,
            )
        })
        .collect();
    let label_of = |u: u32| -> String {
        let u = u as usize;
        if u < n_old {
            labels[u].clone()
        } else {
            nodes[added_nodes[u - n_old]].id.clone()
        }
    };
    let mut union_edges: Vec<(u32, u32, u32)> = Vec::new();
    let mut old_keys = std::collections::HashSet::new();
    for d in old_graph.edges() {
        let kk = key(d.a, d.b);
        old_keys.insert(kk);
        let both_kept = present[d.a as usize] && present[d.b as usize];
        match new_edges.get(&kk) {
            Some(&s) if s != d.segments => {
                return Err(ReplanError::SiteSegments {
                    a: label_of(d.a),
                    b: label_of(d.b),
                    plan: d.segments,
                    site: s,
                });
            }
            Some(_) => union_edges.push((d.a, d.b, d.segments)),
            // An edge of a removed node stays with it (the prefix may have flown it).
            None if !both_kept => union_edges.push((d.a, d.b, d.segments)),
            None => {
                if let Some((step, uav)) = flies(problem, plan, at, d) {
                    return Err(ReplanError::SiteEdgeFlown {
                        a: label_of(d.a),
                        b: label_of(d.b),
                        step,
                        uav,
                    });
                }
                change.removed_edges.push((label_of(d.a), label_of(d.b)));
            }
        }
    }
    for d in new_graph.edges() {
        let (a, b) = (union_of_site[d.a as usize], union_of_site[d.b as usize]);
        if !old_keys.contains(&key(a, b)) {
            change.added_edges.push((label_of(a), label_of(b)));
            union_edges.push((a, b, d.segments));
        }
    }
    if change.added.is_empty()
        && change.removed.is_empty()
        && change.added_edges.is_empty()
        && change.removed_edges.is_empty()
    {
        return Err(ReplanError::SiteUnchanged);
    }

    // The union: the plan's nodes (their positions), then the new ones.
    let delta = site.segment_length;
    let mut union_nodes: Vec<Node> = (0..n_old)
        .map(|i| Node {
            id: labels[i].clone(),
            x: inst.positions[i][0],
            y: inst.positions[i][1],
        })
        .collect();
    let mut union_periods = inst.periods.clone();
    for &j in &added_nodes {
        union_nodes.push(nodes[j].clone());
        union_periods.push(site.periods[j]);
    }
    // Lengths as whole segments of δ: discretising keeps every edge's segments.
    let inputs: Vec<EdgeInput> = union_edges
        .iter()
        .map(|&(a, b, s)| EdgeInput {
            a: a as usize,
            b: b as usize,
            length: Some(s as f64 * delta),
        })
        .collect();
    let topology =
        Topology::new(union_nodes, &inputs).map_err(|e| ReplanError::Site(e.to_string()))?;
    let scenario = Scenario {
        name: inst.name.clone(),
        topology,
        complete: false,
        periods: union_periods,
        segment_length: delta,
        speed: delta / c_old,
        starts: problem.scenario.starts.clone(),
        shared_start: false,
        steps: k,
        cost: inst.cost,
        solver: SolverTable::default(),
    };
    let mut lifted = scenario
        .problem()
        .map_err(|e| ReplanError::Site(e.to_string()))?;
    let task: Vec<Option<u32>> = (0..n_old as u32).map(Some).collect();
    let union_of_old = node_map(old_graph, &lifted.graph, &task);
    let n_union = lifted.instance.task_count;
    let li = &mut lifted.instance;
    li.starts = inst
        .starts
        .iter()
        .map(|&s| union_of_old[s as usize].unwrap_or(u32::MAX))
        .collect();
    li.spans = inst.spans.clone();
    li.state = inst.state.as_ref().map(|st| State {
        waiting_steps: (0..n_union)
            .map(|i| st.waiting_steps.get(i).copied().flatten())
            .collect(),
        previous: st
            .previous
            .iter()
            .map(|q| q.and_then(|q| union_of_old[q as usize]))
            .collect(),
    });
    li.task_spans = Some(
        (0..n_union)
            .map(|i| {
                if i >= n_old {
                    Span { first: at, last: k }
                } else {
                    let (lo, hi) = inst.task_span(i);
                    let last = if removed.contains(&i) { at } else { hi };
                    Span {
                        first: lo + 1,
                        last,
                    }
                }
            })
            .collect(),
    );
    let union_of_site: Vec<u32> = union_of_site;
    Ok(Union {
        change,
        lifted,
        site: site_problem,
        union_of_site,
        union_of_old,
        periods,
    })
}

/// The first (step, UAV), both 1-based, at which `plan` flies edge `d` in steps 1..=`at`.
fn flies(
    problem: &Problem,
    plan: &Plan,
    at: usize,
    d: &omaco_graph::DiscreteEdge,
) -> Option<(usize, usize)> {
    let inner = d.first_virtual..d.first_virtual + d.segments - 1;
    for k0 in 0..at {
        for (m, p) in plan.paths.iter().enumerate() {
            let Some(v) = problem.instance.at(p, m, k0) else {
                continue;
            };
            if inner.contains(&v) {
                return Some((k0 + 1, m + 1));
            }
            let next = (k0 + 1 < at)
                .then(|| problem.instance.at(p, m, k0 + 1))
                .flatten();
            if d.segments == 1 && next.is_some_and(|w| (v, w) == (d.a, d.b) || (v, w) == (d.b, d.a))
            {
                return Some((k0 + 2, m + 1));
            }
        }
    }
    None
}

/// What `site` changes in the plan's site, without planning (for a caller that checks
/// the direction of the change first).
pub fn diff(
    problem: &Problem,
    plan: &Plan,
    at: usize,
    site: &Scenario,
) -> Result<SiteChange, ReplanError> {
    union(problem, plan, at, site).map(|u| u.change)
}

/// Replans `plan` (made on `problem`) at step `at` on the new site `site`, with the other
/// `events` (lose or add a UAV, a period) at the same step.
#[allow(clippy::too_many_arguments)]
pub fn replan_site(
    problem: &Problem,
    plan: &Plan,
    at: usize,
    site: &Scenario,
    events: &[Event],
    planner: &dyn Planner,
    seed: u64,
    observer: &mut dyn Observer,
) -> Result<(Replanned, SiteChange), ReplanError> {
    let u = union(problem, plan, at, site)?;
    let k = problem.instance.horizon;
    // The prefix on the union (steps 1..=at: the rest is replanned).
    let lifted_plan = Plan::new(
        plan.paths
            .iter()
            .enumerate()
            .map(|(m, p)| {
                let (first, _) = problem.instance.span(m);
                let keep = at.saturating_sub(first).min(p.len());
                p[..keep]
                    .iter()
                    .map(|&v| u.union_of_old[v as usize].unwrap_or(u32::MAX))
                    .collect()
            })
            .collect(),
    );
    let mut all = events.to_vec();
    all.extend(u.periods.iter().cloned());
    let (whole, rest_union, rest_uavs) = split(&u.lifted, &lifted_plan, at, k, &all)?;
    // The rest on the new site alone: its graph, its nodes' waiting, UAVs mapped over.
    let n_union = whole.instance.task_count;
    let mut site_of_union_task = vec![None; n_union];
    for (j, &w) in u.union_of_site.iter().enumerate() {
        site_of_union_task[w as usize] = Some(j as u32);
    }
    let to_site = node_map(&whole.graph, &u.site.graph, &site_of_union_task);
    let to_union = node_map(
        &u.site.graph,
        &whole.graph,
        &u.union_of_site.iter().map(|&w| Some(w)).collect::<Vec<_>>(),
    );
    let ru = &rest_union.instance;
    let state = ru.state.as_ref().expect("a rest starts from a state");
    let mut starts = Vec::with_capacity(ru.starts.len());
    for (r, &s) in ru.starts.iter().enumerate() {
        match to_site[s as usize] {
            Some(v) => starts.push(v),
            None => {
                let m = rest_uavs[r];
                // The next step the parent plan has no UAV there: a step that may work.
                let pi = &problem.instance;
                let clear = |k0: usize| {
                    plan.paths.iter().enumerate().all(|(m, p)| {
                        pi.at(p, m, k0).is_none_or(|v| {
                            u.union_of_old[v as usize]
                                .is_some_and(|w| to_site[w as usize].is_some())
                        })
                    })
                };
                let next = (at..pi.horizon.saturating_sub(1)).find(|&k0| clear(k0));
                return Err(ReplanError::SiteStranded {
                    uav: m + 1,
                    at,
                    node: describe(&whole, s),
                    hint: next.map_or_else(
                        || "no later step of the parent has every UAV on the new site".into(),
                        |k0| {
                            format!(
                                "at step {} every UAV of the parent is on the new site",
                                k0 + 1
                            )
                        },
                    ),
                });
            }
        }
    }
    let mut rest = u.site.clone();
    let sc = site.topology.nodes().len();
    {
        let ri = &mut rest.instance;
        ri.horizon = ru.horizon;
        ri.cost = ru.cost;
        ri.periods = (0..sc)
            .map(|j| ru.periods[u.union_of_site[j] as usize])
            .collect();
        ri.state = Some(State {
            // A new node was never visited: measured from the event as at a cold start.
            waiting_steps: (0..sc)
                .map(|j| {
                    let w = u.union_of_site[j] as usize;
                    if w < problem.instance.task_count {
                        state.waiting_steps[w]
                    } else {
                        None
                    }
                })
                .collect(),
            previous: state
                .previous
                .iter()
                .zip(&starts)
                .map(|(q, &s)| {
                    let q = q.and_then(|q| to_site[q as usize]);
                    // On a task node the previous position only has to be adjacent.
                    q.filter(|&q| u.site.instance.adjacency.contains(q, s))
                })
                .collect(),
        });
        ri.starts = starts.clone();
        ri.spans = None;
        ri.task_spans = None;
    }
    rest.scenario.steps = rest.instance.horizon;
    rest.scenario.periods = rest.instance.periods.clone();
    rest.scenario.cost = rest.instance.cost;
    rest.scenario.starts = starts
        .iter()
        .map(|&s| {
            if (s as usize) < sc {
                s as usize
            } else {
                let e = rest.graph.edge_of_virtual(s).expect("virtual");
                rest.graph.edge(e).b as usize
            }
        })
        .collect();
    let outcome = planner.plan(&rest, seed, observer)?;
    let rest_on_union = Plan::new(
        outcome
            .plan
            .paths
            .iter()
            .map(|p| {
                p.iter()
                    .map(|&v| to_union[v as usize].unwrap_or(u32::MAX))
                    .collect()
            })
            .collect(),
    );
    let plan = glue(
        &u.lifted,
        &lifted_plan,
        &whole,
        at,
        &rest_uavs,
        &rest_on_union,
    );
    Ok((
        Replanned {
            problem: whole,
            plan,
            rest,
            outcome,
            kept: at,
            rest_uavs,
        },
        u.change,
    ))
}

/// A node of the union for a message: a task node's id, or the edge a virtual one is on.
fn describe(problem: &Problem, v: u32) -> String {
    let inst = &problem.instance;
    if inst.is_task(v) {
        return format!("node {}", inst.labels[v as usize]);
    }
    match problem.graph.edge_of_virtual(v) {
        Some(e) => {
            let d = problem.graph.edge(e);
            format!(
                "edge {}-{}",
                inst.labels[d.a as usize], inst.labels[d.b as usize]
            )
        }
        None => format!("node {v}"),
    }
}
