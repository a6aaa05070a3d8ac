//! `cargo xtask operations [--quick]`: the fault-injection suite of `docs/operations.md`.
//! On both paper scenarios and a generated site: lose each UAV at three steps, add a UAV,
//! tighten a period; replan with omaco-ls, omaco and a reactive planner; report J1 and J
//! over the whole horizon, the worst wait across the fault, the replanning time, whether
//! the prefix is unchanged and the seam clean; beside two references: the survivors
//! keeping their old paths, and a cold start for the post-event fleet.

use std::fmt::Write as _;
use std::path::Path;
use std::time::Instant;

use anyhow::{Context, Result};
use omaco_graph::{EdgeInput, Node, Topology};
use omaco_model::{
    HorizonMode, Plan, Problem, Scenario, SolverTable, check, evaluate, looping, state_at,
};
use omaco_repro::generate::{Kind, Spec, generate};
use omaco_solver::replan::{self, Event};
use omaco_solver::resite;
use omaco_solver::{Silent, by_name};

const BEGIN: &str = "<!-- operations:begin (cargo xtask operations) -->";
const END: &str = "<!-- operations:end -->";

/// The planners of the table: the default, the paper's, and a reactive one.
const PLANNERS: &[&str] = &["omaco-ls", "omaco", "greedy-overdue"];

/// A moderate effort, the same for the parent, the replan and the cold start: 10 ants x
/// 20 iterations for omaco, 200 constructions for omaco-ls.
fn table() -> SolverTable {
    SolverTable {
        ants: Some(10),
        iterations: Some(20),
        ..SolverTable::default()
    }
}

struct Row {
    site: String,
    event: String,
    planner: &'static str,
    j1: f64,
    j: f64,
    worst_wait: f64,
    ms: f64,
    prefix: bool,
    seam: bool,
    keep_j: Option<f64>,
    cold_j: f64,
}

fn solve(p: &Problem, name: &str, seed: u64) -> Result<Plan> {
    Ok(by_name(name, &table())?.plan(p, seed, &mut Silent)?.plan)
}

/// The longest wait of a task node across step `at`, over its expected period: from its
/// last visit at or before `at` to its first visit after it (or the horizon's end).
fn worst_wait(p: &Problem, plan: &Plan, at: usize) -> f64 {
    let inst = &p.instance;
    let Some(flown) = state_at(inst, plan, at) else {
        return f64::NAN;
    };
    let mut worst = 0.0f64;
    for i in 0..inst.task_count {
        // A node removed at the event waits for nothing after it.
        if inst.task_span(i).1 <= at {
            continue;
        }
        let w = flown.state.waiting(i) as usize;
        let next = (at..inst.horizon).find(|&k0| {
            (0..plan.paths.len()).any(|m| inst.at(&plan.paths[m], m, k0) == Some(i as u32))
        });
        let gap = w + next.map_or(inst.horizon - at, |k0| k0 + 1 - at);
        worst = worst.max(gap as f64 * inst.step_seconds / inst.periods[i]);
    }
    worst
}

/// The id of the node the table adds.
const NEW_NODE: &str = "new";

/// The site with one more task node at the centroid of the others (its period their
/// mean), joined to every node on a complete site, else to its two nearest.
fn with_node(s: &Scenario) -> Result<Scenario> {
    let nodes = s.topology.nodes();
    let n = nodes.len() as f64;
    let (cx, cy) = nodes
        .iter()
        .fold((0.0, 0.0), |(x, y), v| (x + v.x / n, y + v.y / n));
    let mut all = nodes.to_vec();
    all.push(Node {
        id: NEW_NODE.into(),
        x: cx.round() + 7.0,
        y: cy.round() + 3.0,
    });
    let topology = if s.complete {
        Topology::complete(all)?
    } else {
        let mut edges: Vec<EdgeInput> = s.topology.edges().iter().map(EdgeInput::from).collect();
        let mut near: Vec<usize> = (0..nodes.len()).collect();
        let d = |i: usize| (nodes[i].x - cx).hypot(nodes[i].y - cy);
        near.sort_by(|&a, &b| d(a).total_cmp(&d(b)));
        for &i in &near[..2] {
            edges.push(EdgeInput {
                a: i,
                b: nodes.len(),
                length: None,
            });
        }
        Topology::new(all, &edges)?
    };
    let mut out = s.clone();
    out.topology = topology;
    out.periods.push(s.periods.iter().sum::<f64>() / n);
    Ok(out)
}

/// The site without its last task node that starts no UAV (indices after it shift
/// down), if it stays connected.
fn without_last(s: &Scenario) -> Option<(usize, Scenario)> {
    let r = (0..s.topology.node_count())
        .rev()
        .find(|i| !s.starts.contains(i))?;
    let shift = |i: usize| if i > r { i - 1 } else { i };
    let mut nodes = s.topology.nodes().to_vec();
    nodes.remove(r);
    let topology = if s.complete {
        Topology::complete(nodes).ok()?
    } else {
        let edges: Vec<EdgeInput> = s
            .topology
            .edges()
            .iter()
            .filter(|e| e.a != r && e.b != r)
            .map(|e| EdgeInput {
                a: shift(e.a),
                b: shift(e.b),
                ..e.into()
            })
            .collect();
        Topology::new(nodes, &edges).ok()?
    };
    let mut out = s.clone();
    out.topology = topology;
    out.periods.remove(r);
    out.starts = s.starts.iter().map(|&i| shift(i)).collect();
    Some((r, out))
}

fn j_of(p: &Problem, plan: &Plan) -> (f64, f64) {
    let e = evaluate(&p.instance, plan);
    (e.costs.j1, e.costs.j)
}

fn sites(quick: bool) -> Result<Vec<(String, Scenario)>> {
    let steps = if quick { 200 } else { 500 };
    let mut c10 = Scenario::builtin("paper-complete-10")
        .context("builtin")?
        .with_fleet(4)?;
    c10.steps = steps;
    let mut i15 = Scenario::builtin("paper-incomplete-15").context("builtin")?;
    i15.steps = steps;
    let geo = generate(&Spec::new(Kind::Geometric, 20, 4, steps, 7))?;
    Ok(vec![
        ("paper-complete-10, 4 UAVs".into(), c10),
        (
            format!("paper-incomplete-15, {} UAVs", i15.uav_count()),
            i15,
        ),
        ("geometric-20 (seed 7), 4 UAVs".into(), geo),
    ])
}

pub fn run(root: &Path, args: &[String]) -> Result<()> {
    let quick = args.iter().any(|a| a == "--quick");
    loops(root, quick)?;
    if args.iter().any(|a| a == "--loops") {
        return Ok(());
    }
    let started = Instant::now();
    let mut rows = Vec::new();
    for (site, scenario) in sites(quick)? {
        let p = scenario.problem()?;
        let k = p.instance.horizon;
        let m = p.instance.uav_count();
        for &planner in PLANNERS {
            let parent = solve(&p, planner, 1)?;
            // (what, step, events, the scenario after the event, a new site).
            type Case = (String, usize, Vec<Event>, Scenario, Option<Scenario>);
            let mut events: Vec<Case> = Vec::new();
            for at in [k / 4, k / 2, 3 * k / 4] {
                for lost in 0..m {
                    let mut after = scenario.clone();
                    let mut starts = after.starts.clone();
                    starts.remove(lost);
                    after.starts = starts;
                    after.shared_start = false;
                    events.push((
                        format!("lose UAV {} at {at}", lost + 1),
                        at,
                        vec![Event::Lose(lost)],
                        after,
                        None,
                    ));
                }
            }
            let at = k / 2;
            let taken: Vec<u32> = parent.paths.iter().map(|q| q[at - 1]).collect();
            if let Some(node) = (0..p.instance.task_count as u32).find(|v| !taken.contains(v)) {
                let mut after = scenario.clone();
                after.starts.push(node as usize);
                after.shared_start = false;
                events.push((
                    format!("add a UAV at {} at {at}", p.instance.labels[node as usize]),
                    at,
                    vec![Event::AddUav(node)],
                    after,
                    None,
                ));
            }
            // Tighten the longest period by a third.
            let (node, t) = p
                .instance
                .periods
                .iter()
                .copied()
                .enumerate()
                .fold((0, 0.0), |b, (i, t)| if t > b.1 { (i, t) } else { b });
            let seconds =
                (t * 2.0 / 3.0 / p.instance.step_seconds).round() * p.instance.step_seconds;
            let mut after = scenario.clone();
            after.periods[node] = seconds;
            events.push((
                format!(
                    "period of {} {t} -> {seconds} s at {at}",
                    p.instance.labels[node]
                ),
                at,
                vec![Event::Period { node, seconds }],
                after,
                None,
            ));
            // A node added at the centre, and the last node removed, at the first step
            // from K/2 at which no UAV is on an edge of it (`resite`'s refusal otherwise).
            let added = with_node(&scenario)?;
            events.push((
                format!("add node {} at {at}", NEW_NODE),
                at,
                Vec::new(),
                added.clone(),
                Some(added),
            ));
            if let Some((r, removed)) = without_last(&scenario) {
                let n = r as u32;
                let on = |v: u32| {
                    v == n
                        || p.graph
                            .edge_of_virtual(v)
                            .is_some_and(|e| p.graph.edge(e).a == n || p.graph.edge(e).b == n)
                };
                if let Some(at) = (at..k - 1).find(|&s| parent.paths.iter().all(|q| !on(q[s - 1])))
                {
                    events.push((
                        format!("remove node {} at {at}", p.instance.labels[n as usize]),
                        at,
                        Vec::new(),
                        removed.clone(),
                        Some(removed),
                    ));
                }
            }
            let planner_box = by_name(planner, &table())?;
            for (what, at, evs, after, new_site) in events {
                let t0 = Instant::now();
                let r = match &new_site {
                    None => replan::replan(
                        &p,
                        &parent,
                        at,
                        k,
                        &evs,
                        planner_box.as_ref(),
                        2,
                        &mut Silent,
                    )?,
                    Some(new_site) => {
                        resite::replan_site(
                            &p,
                            &parent,
                            at,
                            new_site,
                            &evs,
                            planner_box.as_ref(),
                            2,
                            &mut Silent,
                        )?
                        .0
                    }
                };
                let ms = t0.elapsed().as_secs_f64() * 1e3;
                let report = check(&r.problem.instance, &r.plan);
                // Node for node by position: a new site renumbers the virtual nodes.
                let (old, new) = (&p.instance.positions, &r.problem.instance.positions);
                let prefix = parent.paths.iter().zip(&r.plan.paths).all(|(a, b)| {
                    a[..at]
                        .iter()
                        .zip(&b[..at])
                        .all(|(&v, &w)| old[v as usize] == new[w as usize])
                });
                let (j1, j) = j_of(&r.problem, &r.plan);
                let lost: Vec<usize> = evs
                    .iter()
                    .filter_map(|e| match e {
                        Event::Lose(m) => Some(*m),
                        _ => None,
                    })
                    .collect();
                let keep_j = if lost.is_empty() {
                    None
                } else {
                    let (kp, kplan) = replan::keep_old_paths(&p, &parent, at, &lost)?;
                    Some(j_of(&kp, &kplan).1)
                };
                let cold = after.problem()?;
                let cold_plan = solve(&cold, planner, 1)?;
                rows.push(Row {
                    site: site.clone(),
                    event: what,
                    planner,
                    j1,
                    j,
                    worst_wait: worst_wait(&r.problem, &r.plan, at),
                    ms,
                    prefix,
                    seam: report.violations.is_empty() && report.swaps.is_empty(),
                    keep_j,
                    cold_j: j_of(&cold, &cold_plan).1,
                });
            }
        }
    }
    let page = render(&rows, quick, started.elapsed().as_secs_f64());
    let path = root.join("docs").join("operations.md");
    let text = std::fs::read_to_string(&path).with_context(|| format!("{}", path.display()))?;
    let (Some(b), Some(e)) = (text.find(BEGIN), text.find(END)) else {
        anyhow::bail!("{}: markers {BEGIN} / {END} not found", path.display());
    };
    let new = format!("{}{BEGIN}\n{page}{}", &text[..b], &text[e..]);
    std::fs::write(&path, new).with_context(|| format!("{}", path.display()))?;
    println!("wrote {} ({} rows)", path.display(), rows.len());
    Ok(())
}

fn f(x: f64) -> String {
    if x.is_finite() {
        format!("{x:.3}")
    } else {
        "inf".into()
    }
}

fn render(rows: &[Row], quick: bool, secs: f64) -> String {
    let mut s = String::new();
    let profile = if cfg!(debug_assertions) {
        "dev profile (opt-level 1, dependencies 2)"
    } else {
        "release build"
    };
    let _ = writeln!(
        s,
        "\nGenerated by `cargo xtask operations{}` ({profile}, {secs:.0} s in all, on a \
         machine shared with other builds: times are upper bounds).\n",
        if quick { " --quick" } else { "" }
    );
    // The targets, on paper-complete-10 with four UAVs, one lost at mid-horizon.
    let mid: Vec<&Row> = rows
        .iter()
        .filter(|r| {
            r.site.starts_with("paper-complete-10")
                && r.planner == "omaco-ls"
                && r.event.starts_with("lose")
                && r.event
                    .ends_with(&format!(" at {}", if quick { 100 } else { 250 }))
        })
        .collect();
    let better = mid
        .iter()
        .filter(|r| r.keep_j.is_some_and(|k| r.j < k))
        .count();
    let within = mid.iter().filter(|r| r.j <= 1.1 * r.cold_j).count();
    let fast = mid.iter().filter(|r| r.ms < 100.0).count();
    let clean = rows.iter().filter(|r| r.prefix && r.seam).count();
    let _ = writeln!(
        s,
        "**Targets** (paper-complete-10, four UAVs, one lost at mid-horizon, omaco-ls):\n"
    );
    let _ = writeln!(
        s,
        "- replanned J below the survivors keeping their old paths: {better} of {} losses — {}",
        mid.len(),
        if better == mid.len() {
            "holds"
        } else {
            "does not hold for every UAV"
        }
    );
    let _ = writeln!(
        s,
        "- replanned J within 10 % of a cold start for three UAVs: {within} of {} — {}",
        mid.len(),
        if within == mid.len() {
            "holds"
        } else {
            "does not hold for every UAV"
        }
    );
    let _ = writeln!(
        s,
        "- replanning under 100 ms: {fast} of {} — {}",
        mid.len(),
        if fast == mid.len() {
            "holds"
        } else {
            "does not hold"
        }
    );
    let _ = writeln!(
        s,
        "- every row: prefix unchanged and seam collision-free (checker: no violation, no swap): {clean} of {}\n",
        rows.len()
    );
    let _ = writeln!(
        s,
        "| site | event | planner | J1 | J | worst wait / T across the fault | replan ms | prefix kept | seam clean | J, survivors keep paths | J, cold start after the event |"
    );
    let _ = writeln!(s, "|---|---|---|---:|---:|---:|---:|---|---|---:|---:|");
    for r in rows {
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | {} | {:.1} | {} | {} | {} | {} |",
            r.site,
            r.event,
            r.planner,
            f(r.j1),
            f(r.j),
            f(r.worst_wait),
            r.ms,
            if r.prefix { "yes" } else { "NO" },
            if r.seam { "yes" } else { "NO" },
            r.keep_j.map_or("-".into(), f),
            f(r.cold_j)
        );
    }
    s
}

const LOOPS_BEGIN: &str = "<!-- loops:begin (cargo xtask operations) -->";
const LOOPS_END: &str = "<!-- loops:end -->";

/// Seeds of the loop table.
const LOOP_SEEDS: u64 = 10;

/// `site` as a loop (`[horizon] mode = "loop"`): a loop has no common base, so UAV 1 keeps
/// the scenario's first start and the others start where `with_fleet` puts them; the
/// horizon is the first from `steps` on that a closed walk of every start takes.
fn loop_site(site: &Scenario, steps: usize) -> Result<Scenario> {
    let mut one = site.clone();
    one.starts.truncate(1);
    one.shared_start = false;
    let mut s = one.with_fleet(site.uav_count())?;
    s.cost.mode = HorizonMode::Loop;
    let p = s.problem()?;
    let g = &p.graph;
    let arcs = omaco_model::looping::task_arcs(g);
    s.steps = (steps..steps + 64)
        .find(|&k| {
            s.starts
                .iter()
                .all(|&st| looping::closed_walk(&arcs, st, k).is_ok())
        })
        .context("no loop length near the horizon")?;
    // The file checks of a loop scenario (distinct starts, closed walks) once more.
    Ok(Scenario::from_toml_str(&s.to_toml_string(), &s.name)?)
}

struct LoopRow {
    site: String,
    planner: &'static str,
    k: usize,
    /// Per seed: J1 and J of one lap (cyclic reading), of three laps read once from a
    /// cold start, of three laps with the wrap; whether the three laps pass the checker.
    lap: Vec<(f64, f64)>,
    three_once: Vec<(f64, f64)>,
    three_loop: Vec<(f64, f64)>,
    clean: usize,
}

/// The loop table of `docs/operations.md`: per site and planner, over seeds, J1 and J of
/// one lap and of three laps flown back to back (read once from a cold start, and with the
/// wrap), and the share of seeds whose three laps have J1 = 0 across both seams.
fn loops(root: &Path, quick: bool) -> Result<()> {
    let started = Instant::now();
    let steps = if quick { 200 } else { 500 };
    let seeds = if quick { 3 } else { LOOP_SEEDS };
    let c10 = Scenario::builtin("paper-complete-10").context("builtin")?;
    let i15 = Scenario::builtin("paper-incomplete-15").context("builtin")?;
    let geo = generate(&Spec::new(Kind::Geometric, 20, 4, steps, 7))?;
    let mut rows = Vec::new();
    for (name, site) in [
        ("paper-complete-10", c10),
        ("paper-incomplete-15", i15),
        ("geometric-20 (seed 7)", geo),
    ] {
        let s = loop_site(&site, steps)?;
        let p = s.problem()?;
        let k = p.instance.horizon;
        let labels: Vec<&str> = s
            .starts
            .iter()
            .map(|&i| p.instance.labels[i].as_str())
            .collect();
        let site = format!("{name}, {} UAVs from {}", s.uav_count(), labels.join(", "));
        for &planner in PLANNERS {
            let mut row = LoopRow {
                site: site.clone(),
                planner,
                k,
                lap: Vec::new(),
                three_once: Vec::new(),
                three_loop: Vec::new(),
                clean: 0,
            };
            let planner_box = by_name(planner, &SolverTable::default())?;
            for seed in 1..=seeds {
                let plan = planner_box.plan(&p, seed, &mut Silent)?.plan;
                row.lap.push(j_of(&p, &plan));
                let (three, laps) = replan::lap(&p, &plan, 3).context("a loop plan")?;
                row.three_loop.push(j_of(&three, &laps));
                let mut once = three.clone();
                once.instance.cost.mode = HorizonMode::Once;
                row.three_once.push(j_of(&once, &laps));
                let r = check(&three.instance, &laps);
                let r_once = check(&once.instance, &laps);
                if r.violations.is_empty()
                    && r.swaps.is_empty()
                    && r_once.violations.is_empty()
                    && r_once.swaps.is_empty()
                {
                    row.clean += 1;
                }
            }
            rows.push(row);
        }
    }
    let page = render_loops(&rows, quick, started.elapsed().as_secs_f64());
    let path = root.join("docs").join("operations.md");
    let text = std::fs::read_to_string(&path).with_context(|| format!("{}", path.display()))?;
    let (Some(b), Some(e)) = (text.find(LOOPS_BEGIN), text.find(LOOPS_END)) else {
        anyhow::bail!(
            "{}: markers {LOOPS_BEGIN} / {LOOPS_END} not found",
            path.display()
        );
    };
    let new = format!("{}{LOOPS_BEGIN}\n{page}{}", &text[..b], &text[e..]);
    std::fs::write(&path, new).with_context(|| format!("{}", path.display()))?;
    println!("wrote {} ({} loop rows)", path.display(), rows.len());
    Ok(())
}

fn mean(v: &[(f64, f64)], pick: impl Fn(&(f64, f64)) -> f64) -> f64 {
    v.iter().map(pick).sum::<f64>() / v.len().max(1) as f64
}

fn render_loops(rows: &[LoopRow], quick: bool, secs: f64) -> String {
    let mut s = String::new();
    let seeds = rows.first().map_or(0, |r| r.lap.len());
    let _ = writeln!(
        s,
        "\nGenerated by `cargo xtask operations{}` ({secs:.0} s; seeds 1..={seeds}; each \
         planner at its default effort: omaco and omaco-ls 15 ants x 200 iterations or as \
         many constructions, as `omaco solve` runs them). Means over the seeds; J is +inf where a node's \
         periods are all equal (J2 infinite), and a mean with one such seed is inf.\n",
        if quick { " --quick" } else { "" }
    );
    let target: Vec<&LoopRow> = rows
        .iter()
        .filter(|r| r.site.starts_with("paper-complete-10"))
        .collect();
    let _ = writeln!(
        s,
        "**Target** (a loop plan of paper-complete-10 flown three laps has J1 = 0 across both \
         seams in most seeds):\n"
    );
    for r in &target {
        let zero = r.three_once.iter().filter(|c| c.0 == 0.0).count();
        let _ = writeln!(
            s,
            "- {}: {zero} of {} seeds — {}",
            r.planner,
            r.three_once.len(),
            if 2 * zero > r.three_once.len() {
                "holds"
            } else {
                "does not hold"
            }
        );
    }
    let _ = writeln!(
        s,
        "\n| site | planner | K | J1, one lap | J, one lap | J1, 3 laps read once | J, 3 laps read once | J1, 3 laps with the wrap | J, 3 laps with the wrap | seeds with J1 = 0 across both seams | 3 laps clean |"
    );
    let _ = writeln!(s, "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|");
    for r in rows {
        let zero = r.three_once.iter().filter(|c| c.0 == 0.0).count();
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {zero} of {} | {} of {} |",
            r.site,
            r.planner,
            r.k,
            f(mean(&r.lap, |c| c.0)),
            f(mean(&r.lap, |c| c.1)),
            f(mean(&r.three_once, |c| c.0)),
            f(mean(&r.three_once, |c| c.1)),
            f(mean(&r.three_loop, |c| c.0)),
            f(mean(&r.three_loop, |c| c.1)),
            r.three_once.len(),
            r.clean,
            r.lap.len()
        );
    }
    s
}
