//! `omaco verify`: the model's checker and evaluator on a plan file, from the file alone.

use std::fmt::Write;
use std::process::ExitCode;

use anyhow::Error;

use crate::args::VerifyArgs;
use crate::common;
use crate::errors::CHECK_FAILED;

pub fn run(a: VerifyArgs) -> Result<ExitCode, Error> {
    let (file, instance) = common::read_plan(&a.plan)?;
    let plan = file.plan();
    // The checker and costs always; the privacy claims with the file's own settings.
    let settings: Vec<_> = file.recheck_settings().into_iter().collect();
    common::check_metrics_budget(&a.plan, &instance, &plan, &settings, a.allow_long)?;
    let report = omaco_model::check(&instance, &plan);
    let costs = omaco_model::costs(&instance, &plan);
    let mismatches = file.mismatches(&instance);

    let mut s = String::new();
    let _ = writeln!(
        s,
        "plan          {} (scenario {}, planner {} seed {}, {} UAVs, K = {})",
        a.plan.display(),
        file.scenario,
        file.planner.name,
        file.planner.seed,
        file.uavs.len(),
        file.horizon
    );
    // Plans that continue a flown state or were replanned say so (operations/1).
    if let Some(ops) = &file.operations {
        if instance.is_loop() {
            let _ = writeln!(
                s,
                "loop          every UAV back at its start at step {} (step 1 of the next lap); periods read across the wrap",
                file.horizon + 1
            );
        }
        if let Some(st) = &ops.state {
            let known = st.waiting_steps.iter().flatten().count();
            let _ = writeln!(
                s,
                "start state   waiting carried over for {known} of {} task nodes (checked from step 1)",
                st.waiting_steps.len()
            );
        }
        if let Some(p) = &ops.parent {
            let _ = writeln!(
                s,
                "parent        {}: steps 1..={} kept; {}",
                p.hash,
                p.kept,
                p.events.join("; ")
            );
        }
    }
    let _ = writeln!(
        s,
        "violations    {}{}",
        report.total(),
        listed(
            report.total(),
            report.violations.len(),
            " of each constraint"
        )
    );
    for v in &report.violations {
        let step = v.step.map(|k| k.to_string()).unwrap_or_else(|| "-".into());
        let uav = v.uav.map(|m| m.to_string()).unwrap_or_else(|| "-".into());
        let _ = writeln!(
            s,
            "  constraint ({}) step {step} UAV {uav}: {}",
            v.constraint, v.detail
        );
    }
    let _ = writeln!(
        s,
        "edge swaps    {}{}",
        report.swap_count(),
        listed(report.swap_count(), report.swaps.len(), "")
    );
    for w in &report.swaps {
        let _ = writeln!(
            s,
            "  step {}: UAVs {} and {} cross segment {}-{}",
            w.step, w.uavs[0], w.uavs[1], w.nodes[0], w.nodes[1]
        );
    }
    let _ = writeln!(
        s,
        "costs         J1 {}  J2 {}  J {}  min entropy {:.4}  (recomputed, reading {})",
        common::cost(costs.j1),
        common::cost(costs.j2),
        common::cost(costs.j),
        costs.min_entropy,
        instance.cost.reading.as_str()
    );
    let _ = writeln!(
        s,
        "forced moves  {} (as the file says; not recomputable from the paths)",
        file.metrics.forced_moves
    );
    let _ = writeln!(s, "claims        {} mismatch(es)", mismatches.len());
    for m in &mismatches {
        let _ = writeln!(s, "  {m}");
    }
    let unchecked = file.unchecked();
    let _ = writeln!(s, "not checked   {} field(s)", unchecked.len());
    for u in &unchecked {
        let _ = writeln!(s, "  {u}");
    }
    let ok = report.violations.is_empty() && mismatches.is_empty();
    let verdict = match (report.violations.is_empty(), mismatches.is_empty()) {
        (true, true) => "OK: the plan satisfies constraints (2)-(6) and every checked claim holds",
        (false, true) => "FAILED: the plan breaks constraints",
        (true, false) => "FAILED: the file's claims do not hold",
        (false, false) => "FAILED: the plan breaks constraints and the file's claims do not hold",
    };
    let _ = writeln!(s, "result        {verdict}");
    common::print(&s)?;
    Ok(if ok {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(CHECK_FAILED)
    })
}

/// ` (first 1000 of each constraint listed)` where the checker counted more than it listed.
fn listed(total: usize, shown: usize, per: &str) -> String {
    if total > shown {
        format!(" (first {}{per} listed)", omaco_model::LISTED)
    } else {
        String::new()
    }
}
