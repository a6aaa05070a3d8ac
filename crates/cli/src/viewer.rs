//! The page of `omaco view`: one self-contained HTML file that plays a plan.
//!
//! The template (`viewer.html`, with its CSS and JavaScript inline) is compiled in; the
//! plan goes in as inline JSON. Nothing is fetched: no network, no CDN, no fonts. The page
//! renders its state into the DOM — `#status` holds a JSON object with the current step,
//! each UAV's node and position and each task node's waiting time — so that a test (or a
//! user) can read what it shows; `#step=K` in the URL opens it at step K.
//!
//! Waiting time of task node i at step k (seconds): (k - j) c where j is the last step
//! <= k at which a UAV is on i, or j = 1 when none is (the horizon's start counts as a
//! visit, as periods do in `model.md`).

use omaco_model::PlanFile;
use omaco_model::planfile::NodeKind;
use serde_json::{Value, json};

/// The template; `/*OMACO_DATA*/null` is replaced by the plan's JSON.
const TEMPLATE: &str = include_str!("viewer.html");
const SLOT: &str = "/*OMACO_DATA*/null";

/// The data the page reads: positions, edges, task nodes with periods, paths, and each
/// task node's statistics from the plan file.
pub fn page_data(file: &PlanFile) -> Value {
    let tasks: Vec<_> = file
        .nodes
        .iter()
        .filter(|n| n.kind == NodeKind::Task)
        .collect();
    let stats: Vec<Value> = tasks
        .iter()
        .map(|n| {
            let s = file.metrics.per_node.iter().find(|s| s.index == n.index);
            json!({
                "index": n.index,
                "label": n.label,
                "period": n.period,
                "visits": s.map(|s| s.visits),
                "periods": s.map(|s| s.periods.clone()),
                "entropy": s.map(|s| s.entropy),
                "max_period": s.map(|s| s.max_period),
            })
        })
        .collect();
    json!({
        "scenario": file.scenario,
        "planner": file.planner.name,
        "seed": file.planner.seed,
        "step_seconds": file.step_seconds,
        "horizon": file.horizon,
        "task_count": tasks.len(),
        "positions": file.nodes.iter().map(|n| [n.x, n.y]).collect::<Vec<_>>(),
        "labels": file.nodes.iter().map(|n| n.label.clone()).collect::<Vec<_>>(),
        "edges": file.edges,
        "tasks": stats,
        "uavs": file.uavs.iter().map(|u| json!({ "id": u.id, "path": u.path })).collect::<Vec<_>>(),
        "metrics": {
            "j1": file.metrics.j1,
            "j2": file.metrics.j2,
            "j": file.metrics.j,
            "min_entropy": file.metrics.min_entropy,
        },
    })
}

/// The whole page of a plan file.
pub fn page(file: &PlanFile) -> String {
    // `</` inside a script would end it; JSON allows `\/` for `/`.
    let data = page_data(file).to_string().replace("</", "<\\/");
    TEMPLATE.replacen(SLOT, &data, 1)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_template_has_one_slot_and_fetches_nothing() {
        assert_eq!(TEMPLATE.matches(SLOT).count(), 1);
        for needle in [
            "src=",
            "href=",
            "<link",
            "url(",
            "@import",
            "fetch(",
            "XMLHttpRequest",
            "http",
        ] {
            assert!(!TEMPLATE.contains(needle), "{needle}");
        }
        for id in [
            "id=\"status\"",
            "id=\"slider\"",
            "id=\"play\"",
            "id=\"info\"",
        ] {
            assert!(TEMPLATE.contains(id), "{id}");
        }
    }
}
