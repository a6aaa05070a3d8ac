//! The plan file `omaco-plan/1`: exact round trips, claims that are checked, errors that
//! say where, and no panic whatever the bytes.

use omaco_model::planfile::{FORMAT, PlanFileError};
use omaco_model::{Instance, Plan, PlanFile, PlannerInfo, check, evaluate};
use omaco_tests::{RandomScenario, SplitMix64, random_walk};
use proptest::prelude::*;
use serde_json::{Map, Value, json};

fn planner(seed: u64) -> PlannerInfo {
    let mut rng = SplitMix64::new(seed);
    let mut params = Map::new();
    params.insert("ants".into(), json!(rng.between(1, 40)));
    params.insert("alpha".into(), json!(rng.unit() * 3.0));
    params.insert("note".into(), json!("a \"quoted\" ü\n"));
    PlannerInfo {
        name: if rng.chance(0.5) {
            "omaco"
        } else {
            "classic-aco"
        }
        .into(),
        seed: rng.next_u64(),
        params,
    }
}

/// A scenario, a plan on it (a walk, or a walk with a few positions scrambled so that the
/// file carries violations) and its plan file.
fn sample(seed: u64, pseed: u64) -> (Instance, Plan, PlanFile) {
    let sc = RandomScenario::from_seed(seed);
    let mut plan = random_walk(&sc, pseed);
    let mut rng = SplitMix64::new(pseed.rotate_left(17));
    if rng.chance(0.5) {
        for _ in 0..rng.between(1, 4) {
            let m = rng.below(plan.paths.len());
            let k0 = rng.below(sc.instance.horizon);
            plan.paths[m][k0] = rng.below(sc.instance.node_count()) as u32;
        }
    }
    let file = PlanFile::new(&sc.instance, &plan, planner(pseed), rng.below(3));
    (sc.instance, plan, file)
}

fn edit(text: &str, f: impl FnOnce(&mut Value)) -> String {
    let mut v: Value = serde_json::from_str(text).unwrap();
    f(&mut v);
    serde_json::to_string_pretty(&v).unwrap()
}

proptest! {
    #![proptest_config(omaco_tests::config(128))]

    #[test]
    fn plan_files_round_trip_exactly(seed in any::<u64>(), pseed in any::<u64>()) {
        let (inst, plan, file) = sample(seed, pseed);
        prop_assert_eq!(&file.format, FORMAT);
        prop_assert_eq!(file.plan(), plan.clone());
        let text = file.to_json_string();
        let back = PlanFile::from_json_str(&text, "mem.json").unwrap();
        prop_assert_eq!(&back, &file);
        prop_assert_eq!(back.to_json_string(), text);

        let rebuilt = back.instance("mem.json").unwrap();
        prop_assert_eq!(rebuilt.task_count, inst.task_count);
        prop_assert_eq!(&rebuilt.labels, &inst.labels);
        prop_assert_eq!(&rebuilt.periods, &inst.periods);
        prop_assert_eq!(&rebuilt.positions, &inst.positions);
        prop_assert_eq!(&rebuilt.adjacency, &inst.adjacency);
        prop_assert_eq!(&rebuilt.starts, &inst.starts);
        prop_assert_eq!(rebuilt.step_seconds, inst.step_seconds);
        prop_assert_eq!(rebuilt.horizon, inst.horizon);
        prop_assert_eq!(rebuilt.cost, inst.cost);
        prop_assert_eq!(evaluate(&rebuilt, &back.plan()), evaluate(&inst, &plan));
        prop_assert_eq!(check(&rebuilt, &back.plan()), check(&inst, &plan));
        prop_assert!(back.mismatches(&rebuilt).is_empty(), "{:?}", back.mismatches(&rebuilt));
        prop_assert!(file.mismatches(&inst).is_empty());
    }

    #[test]
    fn edited_claims_are_mismatches(seed in any::<u64>(), pseed in any::<u64>()) {
        let (_, _, file) = sample(seed, pseed);
        let text = file.to_json_string();

        let j1 = edit(&text, |v| {
            let old = v["metrics"]["j1"].as_f64().unwrap();
            v["metrics"]["j1"] = json!(old + 0.5);
        });
        let f = PlanFile::from_json_str(&j1, "j1.json").unwrap();
        let inst = f.instance("j1.json").unwrap();
        let mm = f.mismatches(&inst);
        prop_assert!(mm.iter().any(|m| m.starts_with("j1")), "{:?}", mm);

        let c = file.step_seconds;
        let period = edit(&text, |v| {
            let nodes = v["metrics"]["per_node"].as_array_mut().unwrap();
            match nodes.iter_mut().find(|n| !n["periods"].as_array().unwrap().is_empty()) {
                Some(n) => {
                    let old = n["periods"][0].as_f64().unwrap();
                    n["periods"][0] = json!(old + c);
                }
                None => nodes[0]["periods"].as_array_mut().unwrap().push(json!(c)),
            }
        });
        let f = PlanFile::from_json_str(&period, "period.json").unwrap();
        let inst = f.instance("period.json").unwrap();
        let mm = f.mismatches(&inst);
        prop_assert!(mm.iter().any(|m| m.starts_with("per_node[")), "{:?}", mm);
    }

    #[test]
    fn truncated_json_is_a_json_error_with_its_line(seed in any::<u64>(), cut in 0.0f64..1.0) {
        let (_, _, file) = sample(seed, seed);
        let text = file.to_json_string();
        let mut at = (cut * text.len() as f64) as usize;
        while !text.is_char_boundary(at) {
            at -= 1;
        }
        let short = &text[..at];
        match PlanFile::from_json_str(short, "cut.json") {
            Err(PlanFileError::Json { path, line, column: _, message }) => {
                prop_assert_eq!(path, "cut.json");
                prop_assert!(line >= 1 && line <= short.matches('\n').count() + 1, "line {} of {:?}", line, short);
                prop_assert!(!message.is_empty());
            }
            other => prop_assert!(false, "cut at {}: {:?}", at, other.map(|_| ())),
        }
    }

    #[test]
    fn garbage_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..400)) {
        let text = String::from_utf8_lossy(&bytes);
        if let Ok(f) = PlanFile::from_json_str(&text, "garbage")
            && let Ok(inst) = f.instance("garbage")
        {
            let _ = f.mismatches(&inst);
        }
    }

    #[test]
    fn mangled_plan_files_never_panic(seed in any::<u64>(), edits in proptest::collection::vec((any::<u64>(), 0usize..24), 1..6)) {
        const ALPHABET: &[u8; 24] = b"0123456789-.eE{}[],:\"nt ";
        let (_, _, file) = sample(seed, seed);
        let mut bytes = file.to_json_string().into_bytes();
        for (pos, ch) in edits {
            let i = (pos % bytes.len() as u64) as usize;
            bytes[i] = ALPHABET[ch];
        }
        let text = String::from_utf8_lossy(&bytes);
        match PlanFile::from_json_str(&text, "mangled") {
            Ok(f) => {
                if let Ok(inst) = f.instance("mangled") {
                    let _ = f.mismatches(&inst);
                    let _ = check(&inst, &f.plan());
                    let _ = evaluate(&inst, &f.plan());
                }
            }
            Err(PlanFileError::Json { line, .. }) => prop_assert!(line >= 1),
            Err(PlanFileError::Format { .. }) => {}
            Err(e) => prop_assert!(false, "unexpected error {}", e),
        }
    }
}

#[test]
fn another_format_version_is_refused() {
    let (_, _, file) = sample(7, 8);
    let text = file
        .to_json_string()
        .replacen("\"omaco-plan/1\"", "\"omaco-plan/2\"", 1);
    match PlanFile::from_json_str(&text, "v2.json") {
        Err(PlanFileError::Format { path, found }) => {
            assert_eq!(path, "v2.json");
            assert_eq!(found, "omaco-plan/2");
        }
        other => panic!("{:?}", other.map(|_| ())),
    }
    // A non-string format is another format too.
    let text = edit(&file.to_json_string(), |v| v["format"] = json!(2));
    assert!(matches!(
        PlanFile::from_json_str(&text, "n.json"),
        Err(PlanFileError::Format { .. })
    ));
    // A struct edited in memory is refused when the instance is rebuilt.
    let mut other = file.clone();
    other.format = "omaco-plan/2".into();
    assert!(matches!(
        other.instance("mem"),
        Err(PlanFileError::Format { .. })
    ));
    // A missing format field is a JSON error naming the field.
    let text = edit(&file.to_json_string(), |v| {
        v.as_object_mut().unwrap().remove("format");
    });
    match PlanFile::from_json_str(&text, "nf.json") {
        Err(PlanFileError::Json { message, .. }) => {
            assert!(message.contains("format"), "{message}")
        }
        other => panic!("{:?}", other.map(|_| ())),
    }
}

#[test]
fn truncated_file_names_its_last_line() {
    let (_, _, file) = sample(3, 4);
    let text = file.to_json_string();
    let lines: Vec<&str> = text.lines().collect();
    let short = lines[..lines.len() / 2].join("\n");
    match PlanFile::from_json_str(&short, "half.json") {
        Err(e @ PlanFileError::Json { .. }) => {
            let PlanFileError::Json { line, .. } = &e else {
                unreachable!()
            };
            assert_eq!(*line, lines.len() / 2);
            assert!(
                e.to_string().starts_with(&format!("half.json:{line}:")),
                "{e}"
            );
        }
        other => panic!("{:?}", other.map(|_| ())),
    }
}

#[test]
fn infinite_costs_are_null_in_the_file() {
    // Find a plan with a node of zero entropy (J2 = +infinity): short horizons give many.
    let (inst, plan, file) = (0..200)
        .map(|s| sample(s, s))
        .find(|(_, _, f)| f.metrics.j2.is_none())
        .expect("some sample has J2 = +inf");
    assert!(evaluate(&inst, &plan).costs.j2.is_infinite());
    assert_eq!(file.metrics.j, None);
    assert_eq!(file.metrics.min_entropy, 0.0);
    let v: Value = serde_json::from_str(&file.to_json_string()).unwrap();
    assert!(v["metrics"]["j2"].is_null());
    assert!(v["metrics"]["j"].is_null());
    let back = PlanFile::from_json_str(&file.to_json_string(), "inf").unwrap();
    assert_eq!(back, file);
}

#[test]
fn write_and_read_through_a_file() {
    let (inst, _, file) = sample(11, 12);
    let dir = std::env::temp_dir().join(format!("omaco-tests-planfile-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("plan.json");
    file.write(&path).unwrap();
    let back = PlanFile::read(&path).unwrap();
    assert_eq!(back, file);
    assert!(back.mismatches(&inst).is_empty());
    std::fs::remove_dir_all(&dir).unwrap();
    assert!(matches!(
        PlanFile::read(&path),
        Err(PlanFileError::Io { .. })
    ));
}

/// BUG in `PlanFile::new` (crates/model/src/planfile.rs): `uavs[*].start` is taken as
/// `instance.starts[m]` for every path of the plan, so a plan with more paths than the
/// instance has UAVs panics (index out of bounds) instead of being written with its (4)
/// violation, which `check` reports without panicking ("never panics, whatever the plan
/// holds").
#[test]

fn plan_file_of_a_plan_with_an_extra_path_does_not_panic() {
    let sc = RandomScenario::from_seed(5);
    let mut plan = random_walk(&sc, 5);
    plan.paths.push(plan.paths[0].clone());
    assert!(
        check(&sc.instance, &plan)
            .violations
            .iter()
            .any(|v| v.constraint == omaco_model::Constraint::OnePosition)
    );
    let file = PlanFile::new(&sc.instance, &plan, planner(1), 0);
    assert_eq!(file.uavs.len(), plan.paths.len());
    assert!(!file.metrics.violations.is_empty());
}

/// Files written before task spans (operations version 2) existed still read, and their
/// claims hold under this build: a cold plan and a replanned one (operations version 1),
/// both written by the build of d1d3f0a (`tests/data/old-*.json`, pinned, never
/// regenerated).
#[test]
fn old_plan_files_still_read_and_their_claims_hold() {
    let data = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("data");
    for (name, version) in [("old-cold.json", None), ("old-replanned.json", Some(1))] {
        let f = omaco_model::PlanFile::read(&data.join(name)).unwrap();
        assert_eq!(f.operations.as_ref().map(|o| o.version), version, "{name}");
        let inst = f.instance(name).unwrap();
        assert!(inst.task_spans.is_none(), "{name}");
        assert_eq!(f.mismatches(&inst), Vec::<String>::new(), "{name}");
        let report = omaco_model::check(&inst, &f.plan());
        assert!(report.is_feasible(), "{name}: {:?}", report.violations);
        // No task spans: written again, nothing of version 2 appears.
        assert!(
            f.nodes
                .iter()
                .all(|n| n.first_step.is_none() && n.last_step.is_none()),
            "{name}"
        );
        let written = omaco_model::PlanFile::new(&inst, &f.plan(), f.planner.clone(), 0);
        assert_eq!(written.operations.map(|o| o.version), None, "{name}");
    }
}
