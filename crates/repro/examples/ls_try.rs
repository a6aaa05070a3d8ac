//! Scratch: planners on several instances, median J over seeds.
use std::time::Instant;

use omaco_model::{Scenario, check};
use omaco_repro::generate::{Kind, Spec, generate};
use omaco_solver::{Silent, by_name};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let seeds: u64 = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(5);
    let planners: Vec<String> = args
        .get(2)
        .map(|s| s.split(',').map(String::from).collect())
        .unwrap_or_else(|| {
            [
                "omaco",
                "cyclic",
                "conscientious",
                "greedy-overdue",
                "omaco-ls",
            ]
            .map(String::from)
            .to_vec()
        });
    let only: Option<String> = args.get(3).cloned();
    let mut scen: Vec<Scenario> = Scenario::builtin_names()
        .iter()
        .map(|n| Scenario::builtin(n).unwrap())
        .collect();
    scen.extend(omaco_repro::reproduce::map_scenarios().unwrap());
    for (kind, n, m) in [
        (Kind::Geometric, 40, 3),
        (Kind::Grid, 36, 4),
        (Kind::Ring, 24, 2),
    ] {
        let mut s = generate(&Spec::new(kind, n, m, 600, 7)).unwrap();
        s.name = format!("{}-{n}-{m}", kind.as_str());
        scen.push(s);
    }
    for s in &scen {
        if let Some(o) = &only {
            if !s.name.contains(o.as_str()) {
                continue;
            }
        }
        let p = s.problem().unwrap();
        if std::env::var("DETAIL").is_ok() {
            for name in &planners {
                let out = by_name(name, &s.solver)
                    .unwrap()
                    .plan(&p, 1, &mut Silent)
                    .unwrap();
                println!(
                    "{name} J {:.4} minH {:.3} hist {:?}",
                    out.costs.j,
                    out.costs.min_entropy,
                    out.history
                        .best_per_iteration
                        .iter()
                        .step_by(20)
                        .map(|j| (j * 1000.0).round() / 1000.0)
                        .collect::<Vec<_>>()
                );
                detail(&p, &out.plan);
            }
            continue;
        }
        print!("{:<22}", s.name);
        for name in &planners {
            let pl = by_name(name, &s.solver).unwrap();
            let mut js = vec![];
            let mut j1s = vec![];
            let mut bad = 0;
            let t = Instant::now();
            for seed in 1..=seeds {
                let out = pl.plan(&p, seed, &mut Silent).unwrap();
                let r = check(&p.instance, &out.plan);
                if !r.violations.is_empty() {
                    bad += 1;
                }
                js.push(out.costs.j);
                j1s.push(out.costs.j1);
            }
            js.sort_by(f64::total_cmp);
            if std::env::var("ALLJ").is_ok() {
                eprintln!(
                    "{name} {:?}",
                    js.iter()
                        .map(|j| (j * 10000.0).round() / 10000.0)
                        .collect::<Vec<_>>()
                );
            }
            j1s.sort_by(f64::total_cmp);
            let ms = t.elapsed().as_secs_f64() * 1000.0 / seeds as f64;
            print!(
                " | {name} {:.3} (J1 {:.2}{}) {:.0}ms",
                js[js.len() / 2],
                j1s[j1s.len() / 2],
                if bad > 0 {
                    format!(", {bad} bad")
                } else {
                    String::new()
                },
                ms
            );
        }
        println!();
    }
}

#[allow(dead_code)]
pub fn detail(p: &omaco_model::Problem, plan: &omaco_model::Plan) {
    let e = omaco_model::evaluate(&p.instance, plan);
    for s in &e.per_node {
        let mut d = s.periods.clone();
        d.sort_by(f64::total_cmp);
        d.dedup();
        println!(
            "  node {} T {} visits {} distinct {} H {:.3} ln(v) {:.3} maxp {}",
            s.index,
            p.instance.periods[s.index],
            s.visits,
            d.len(),
            s.entropy,
            (s.periods.len() as f64).ln(),
            s.max_period
        );
    }
}
