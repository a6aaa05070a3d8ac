//! `omaco evaluate`: per-node periods, entropies and overdue, and the costs of a plan file.

use std::fmt::Write;
use std::process::ExitCode;

use anyhow::Error;
use omaco_model::idleness::{Idleness, idleness};
use omaco_model::privacy::{HEADLINE_TAU_FRACTION, Privacy, PrivacySettings, privacy};
use omaco_model::{Evaluation, Instance, PlanFile, Reading};
use serde_json::{Value, json};

use crate::args::{EvaluateArgs, ReadingArg};
use crate::common::{self, cost, json_num, secs};

pub fn run(a: EvaluateArgs) -> Result<ExitCode, Error> {
    let (file, mut instance) = common::read_plan(&a.plan)?;
    if let Some(r) = a.reading {
        instance.cost.reading = match r {
            ReadingArg::Paper => Reading::Paper,
            ReadingArg::WithTail => Reading::WithTail,
        };
    }
    let plan = file.plan();
    common::check_metrics_budget(
        &a.plan,
        &instance,
        &plan,
        &[PrivacySettings::default()],
        a.allow_long,
    )?;
    let eval = omaco_model::evaluate(&instance, &plan);
    let report = omaco_model::check(&instance, &plan);
    let violations = report.violations.len();
    let feasibility = omaco_model::Feasibility::of(&report, &eval);
    let extra = extras(&file, &instance, &plan);
    let text = if a.json {
        let mut v = to_json(&file, &instance, &eval, violations, &extra);
        if let Value::Object(m) = &mut v {
            m.insert("source".into(), json!(a.plan.display().to_string()));
            m.insert(
                "feasibility".into(),
                json!({
                    "feasible": feasibility.is_feasible(),
                    "summary": feasibility.headline(),
                    "unvisited": feasibility
                        .unvisited
                        .iter()
                        .map(|&i| instance.labels[i].clone())
                        .collect::<Vec<_>>(),
                    "collisions": feasibility.collisions,
                    "other_violations": feasibility.other,
                    "swaps": feasibility.swaps,
                }),
            );
        }
        let mut s = serde_json::to_string_pretty(&v)?;
        s.push('\n');
        s
    } else {
        // The verdict leads, so that J1 = 0 of an infeasible plan never reads as good.
        format!(
            "{}\n{}",
            feasibility.headline(),
            table(&file, &instance, &eval, violations, &extra)
        )
    };
    common::print(&text)?;
    Ok(ExitCode::SUCCESS)
}

/// Privacy and idleness measures of the plan (`docs/metrics.md`), computed by the model
/// with its default settings; `omaco evaluate --json` carries them whole.
#[derive(Debug)]
struct Extras {
    privacy: Privacy,
    idleness: Idleness,
}

fn extras(_file: &PlanFile, instance: &Instance, plan: &omaco_model::Plan) -> Extras {
    Extras {
        privacy: privacy(instance, plan, &PrivacySettings::default()),
        idleness: idleness(instance, plan),
    }
}

/// Headline numbers of the extra measures, as (label, value) lines.
fn headlines(extra: &Extras) -> Vec<(String, String)> {
    let p = &extra.privacy;
    let i = &extra.idleness;
    let mut out = Vec::new();
    if let Some(x) = p.headline_intruder_success() {
        out.push((
            format!("intruder success (tau = {HEADLINE_TAU_FRACTION} T_i)"),
            format!("{:.4}", x),
        ));
    }
    if let Some(x) = p.entropy_mean(1) {
        out.push(("next-node entropy (h = 1)".into(), format!("{x:.4}")));
    }
    out.push((
        "longest repeated run".into(),
        format!("{} task nodes", p.longest_repeat),
    ));
    out.push((
        "following rate".into(),
        format!(
            "{:.4} ({} of {} arrivals, lag {} steps)",
            p.following.rate, p.following.events, p.following.arrivals, p.following.lag_steps
        ),
    ));
    out.push((
        "idleness".into(),
        format!(
            "mean {} s, worst node mean {} s, longest interval {} s",
            secs(i.graph.mean),
            secs(i.graph.worst),
            secs(i.max_interval)
        ),
    ));
    out.push(("patrol cycles".into(), i.cycles.to_string()));
    out
}

fn table(
    file: &PlanFile,
    instance: &Instance,
    eval: &Evaluation,
    violations: usize,
    extra: &Extras,
) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "{} (planner {} seed {}), reading {}, {} steps of {} s",
        file.scenario,
        file.planner.name,
        file.planner.seed,
        eval.reading.as_str(),
        instance.horizon,
        secs(instance.step_seconds)
    );
    let label_w = instance
        .labels
        .iter()
        .map(|l| l.chars().count())
        .max()
        .unwrap_or(0)
        .max(4);
    let _ = writeln!(
        s,
        "{:<label_w$}  {:>6}  {:>7}  {:>8}  {:>8}  {:>7}  {:>11}  {:>7}",
        "node", "visits", "periods", "max (s)", "mean (s)", "entropy", "overdue (s)", "T (s)"
    );
    for n in &eval.per_node {
        if n.visits == 0 {
            let _ = writeln!(
                s,
                "{:<label_w$}  {:>6}  {:>7}  {:>8}  {:>8}  {:>7}  {:>11}  {:>7}",
                instance.labels[n.index],
                0,
                0,
                "never",
                "-",
                "-",
                // A node removed before K needs no visit (`docs/operations.md`).
                if eval.retired.contains(&n.index) {
                    "removed"
                } else {
                    "unvisited"
                },
                secs(instance.periods[n.index])
            );
            continue;
        }
        let _ = writeln!(
            s,
            "{:<label_w$}  {:>6}  {:>7}  {:>8}  {:>8.1}  {:>7.4}  {:>11}  {:>7}",
            instance.labels[n.index],
            n.visits,
            n.periods.len(),
            secs(n.max_period),
            n.mean_period,
            n.entropy,
            secs(n.overdue),
            secs(instance.periods[n.index])
        );
    }
    let c = &eval.costs;
    let w = eval.worst_node(instance);
    let wn = &eval.per_node[w];
    let _ = writeln!(s);
    let _ = writeln!(s, "J1            {}", cost(c.j1));
    let _ = writeln!(s, "J2            {}", cost(c.j2));
    let _ = writeln!(
        s,
        "J             {}  (w = {})",
        cost(c.j),
        instance.cost.weight
    );
    let _ = writeln!(s, "min entropy   {:.4}", c.min_entropy);
    if wn.visits == 0 {
        let _ = writeln!(
            s,
            "worst node    {}: never visited (T = {} s)",
            instance.labels[wn.index],
            secs(instance.periods[wn.index])
        );
    } else {
        let _ = writeln!(
            s,
            "worst node    {}: max period {} s vs T = {} s (overdue {} s)",
            instance.labels[wn.index],
            secs(wn.max_period),
            secs(instance.periods[wn.index]),
            secs(wn.overdue)
        );
    }
    let _ = writeln!(
        s,
        "violations    {violations}{}",
        if violations > 0 {
            " (see omaco verify)"
        } else {
            ""
        }
    );
    let _ = writeln!(s);
    let lines = headlines(extra);
    let key_w = lines
        .iter()
        .map(|(k, _)| k.chars().count())
        .max()
        .unwrap_or(0);
    for (k, v) in lines {
        let _ = writeln!(s, "{k:<key_w$}  {v}");
    }
    s
}

fn to_json(
    file: &PlanFile,
    instance: &Instance,
    eval: &Evaluation,
    violations: usize,
    extra: &Extras,
) -> Value {
    let per_node: Vec<Value> = eval
        .per_node
        .iter()
        .map(|n| {
            json!({
                "index": n.index,
                "label": instance.labels[n.index],
                "visits": n.visits,
                "periods": n.periods,
                "period_count": n.periods.len(),
                "max_period": n.max_period,
                "mean_period": n.mean_period,
                "entropy": n.entropy,
                "overdue": n.overdue,
                "tail": n.tail,
                "period": instance.periods[n.index],
            })
        })
        .collect();
    let c = &eval.costs;
    let w = &eval.per_node[eval.worst_node(instance)];
    let t = instance.periods[w.index];
    json!({
        "scenario": file.scenario,
        "planner": file.planner,
        "reading": eval.reading.as_str(),
        "weight": instance.cost.weight,
        "step_seconds": instance.step_seconds,
        "horizon": instance.horizon,
        "per_node": per_node,
        "totals": {
            "j1": c.j1,
            "j2": json_num(c.j2),
            "j": json_num(c.j),
            "min_entropy": c.min_entropy,
            "worst_node": {
                "index": w.index,
                "label": instance.labels[w.index],
                "visited": w.visits > 0,
                "max_period": w.max_period,
                "period": t,
                "overdue": w.overdue,
            },
            "violations": violations,
        },
        "privacy": extra.privacy,
        "idleness": extra.idleness,
        "headlines": {
            "intruder_success": extra.privacy.headline_intruder_success().map(json_num),
            "intruder_tau_fraction": HEADLINE_TAU_FRACTION,
            "conditional_entropy_h1": extra.privacy.entropy_mean(1).map(json_num),
            "longest_repeat": extra.privacy.longest_repeat,
            "following_rate": json_num(extra.privacy.following.rate),
            "idleness_mean": json_num(extra.idleness.graph.mean),
            "idleness_worst": json_num(extra.idleness.graph.worst),
            "max_interval": json_num(extra.idleness.max_interval),
            "cycles": extra.idleness.cycles,
        },
    })
}
