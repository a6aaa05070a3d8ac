//! Structured mutations of valid plan files (issue 12): any field replaced by a value of
//! another type or range, removed, duplicated or swapped with another. The reader either
//! refuses the file with an error or hands on a file whose instance, check, evaluation and
//! claim comparison never panic.

use omaco_model::{PlanFile, PlannerInfo, check, evaluate, idleness, privacy};
use omaco_tests::{RandomScenario, SplitMix64, random_walk};
use proptest::prelude::*;
use serde_json::{Map, Value, json};

fn valid_file(seed: u64, pseed: u64) -> Value {
    let sc = RandomScenario::from_seed(seed);
    let plan = random_walk(&sc, pseed);
    let info = PlannerInfo {
        name: "walk".into(),
        seed: pseed,
        params: Map::new(),
    };
    serde_json::to_value(PlanFile::new(&sc.instance, &plan, info, 0)).unwrap()
}

/// Every path (object keys and array indices) of `v`, depth first.
fn paths(v: &Value, at: &mut Vec<Value>, out: &mut Vec<Vec<Value>>) {
    out.push(at.clone());
    match v {
        Value::Object(m) => {
            for (k, w) in m {
                at.push(json!(k));
                paths(w, at, out);
                at.pop();
            }
        }
        Value::Array(a) => {
            // Long arrays (paths) are sampled, not listed whole.
            for (i, w) in a.iter().enumerate().take(12) {
                at.push(json!(i));
                paths(w, at, out);
                at.pop();
            }
        }
        _ => {}
    }
}

fn get_mut<'a>(v: &'a mut Value, path: &[Value]) -> Option<&'a mut Value> {
    let mut cur = v;
    for p in path {
        cur = match p {
            Value::String(k) => cur.get_mut(k.as_str())?,
            Value::Number(i) => cur.get_mut(i.as_u64()? as usize)?,
            _ => return None,
        };
    }
    Some(cur)
}

fn replacement(rng: &mut SplitMix64, donor: &Value) -> Value {
    match rng.below(14) {
        0 => Value::Null,
        1 => json!(-1),
        2 => json!(0),
        3 => json!(1),
        4 => json!(2),
        5 => json!(501),
        6 => json!(4_294_967_296u64),
        7 => json!(1e300),
        8 => json!(-0.5),
        9 => json!("x"),
        10 => json!([]),
        11 => json!({}),
        12 => json!(true),
        _ => donor.clone(),
    }
}

/// Applies one mutation chosen by `rng`.
fn mutate(v: &mut Value, rng: &mut SplitMix64) {
    let mut all = Vec::new();
    paths(v, &mut Vec::new(), &mut all);
    let target = all[rng.below(all.len())].clone();
    let donor_path = all[rng.below(all.len())].clone();
    let donor = get_mut(v, &donor_path)
        .map(|d| d.clone())
        .unwrap_or(Value::Null);
    let Some((last, parent_path)) = target.split_last() else {
        return;
    };
    let Some(parent) = get_mut(v, parent_path) else {
        return;
    };
    match (rng.below(4), parent) {
        // Remove the field or entry.
        (0, Value::Object(m)) => {
            m.remove(last.as_str().unwrap_or(""));
        }
        (0, Value::Array(a)) => {
            let i = last.as_u64().unwrap_or(0) as usize;
            if i < a.len() {
                a.remove(i);
            }
        }
        // Duplicate an array entry (two UAVs, edges or nodes alike).
        (1, Value::Array(a)) => {
            let i = last.as_u64().unwrap_or(0) as usize;
            if let Some(e) = a.get(i).cloned() {
                a.push(e);
            }
        }
        (_, parent) => {
            let new = replacement(rng, &donor);
            match parent {
                Value::Object(m) => {
                    m.insert(last.as_str().unwrap_or("").to_string(), new);
                }
                Value::Array(a) => {
                    let i = last.as_u64().unwrap_or(0) as usize;
                    if i < a.len() {
                        a[i] = new;
                    }
                }
                _ => {}
            }
        }
    }
}

proptest! {
    #![proptest_config(omaco_tests::config(256))]

    #[test]
    fn mutated_plan_files_are_refused_or_handled(
        seed in any::<u64>(),
        pseed in any::<u64>(),
        mseed in any::<u64>(),
        count in 1usize..4,
    ) {
        let mut v = valid_file(seed, pseed);
        let mut rng = SplitMix64::new(mseed);
        for _ in 0..count {
            mutate(&mut v, &mut rng);
        }
        let text = serde_json::to_string(&v).unwrap();
        let Ok(file) = PlanFile::from_json_str(&text, "m.json") else {
            return Ok(());
        };
        let Ok(inst) = file.instance("m.json") else {
            return Ok(());
        };
        // What was accepted is consistent: no path longer than the horizon, unique ids.
        prop_assert!(file.uavs.iter().all(|u| u.path.len() <= file.horizon));
        let mut ids: Vec<usize> = file.uavs.iter().map(|u| u.id).collect();
        ids.sort_unstable();
        ids.dedup();
        prop_assert_eq!(ids.len(), file.uavs.len());
        let plan = file.plan();
        let _ = check(&inst, &plan);
        let _ = evaluate(&inst, &plan);
        let _ = idleness::idleness(&inst, &plan);
        let _ = privacy::privacy(&inst, &plan, &privacy::PrivacySettings::default());
        let _ = file.mismatches(&inst);
        prop_assert!(!file.unchecked().is_empty());
    }

    #[test]
    fn unmutated_files_have_no_mismatch(seed in any::<u64>(), pseed in any::<u64>()) {
        let v = valid_file(seed, pseed);
        let file = PlanFile::from_json_str(&v.to_string(), "v.json").unwrap();
        let inst = file.instance("v.json").unwrap();
        prop_assert_eq!(file.mismatches(&inst), Vec::<String>::new());
    }
}
