//! Pins the plans of three seeds on both paper scenarios, for OMACO and classic ACO: their
//! J (to the last bit) and a hash of their paths. An optimisation that changes behaviour
//! fails here; a deliberate change of behaviour updates the table and says why in its
//! commit.
//!
//! The runs use 15 ants and 20 iterations (Table 1 has 200) to keep the test quick; the
//! code paths are the same.
//!
//! `PINNED` is the default, shared pheromone (`model.md`). `PINNED_PER_UAV` holds the pins
//! from before the default changed, when the colonies kept one layer per UAV: the per-uav
//! option still gives them bit for bit, which shows that the change of default changed
//! nothing else.

use omaco_model::{Pheromone, Scenario, SolverTable};
use omaco_solver::{Silent, by_name};

/// (scenario, planner, seed, J as f64 bits, plan fingerprint)
const PINNED_PER_UAV: &[(&str, &str, u64, u64, u64)] = &[
    (
        "paper-complete-10",
        "omaco",
        1,
        0x3fcb226f0951fc5f,
        0xfaf14d48126ef6aa,
    ), // J = 0.21198833422747307
    (
        "paper-complete-10",
        "omaco",
        2,
        0x3fcac23e7fb459c4,
        0x034ca394f7ecaec6,
    ), // J = 0.20905286059924155
    (
        "paper-complete-10",
        "omaco",
        3,
        0x3fc8fa700d81420e,
        0x652216ba60b24859,
    ), // J = 0.1951427522603954
    (
        "paper-complete-10",
        "aco",
        1,
        0x3fda69f87c249a37,
        0x02458d2da68f3e12,
    ), // J = 0.4127179348310252
    (
        "paper-complete-10",
        "aco",
        2,
        0x3fde36c78128b780,
        0x30ac6319aa261cab,
    ), // J = 0.4720934640234802
    (
        "paper-complete-10",
        "aco",
        3,
        0x3fd697202d7c5d0a,
        0x2ee334dd5b162a34,
    ), // J = 0.35297398035022864
    (
        "paper-incomplete-15",
        "omaco",
        1,
        0x3fd0671d081cf222,
        0xe58e45e9c2c19011,
    ), // J = 0.25629354278842886
    (
        "paper-incomplete-15",
        "omaco",
        2,
        0x3fd2776c50ef9bff,
        0x93264cee9968b15a,
    ), // J = 0.2885390081777927
    (
        "paper-incomplete-15",
        "omaco",
        3,
        0x3fd2776c50ef9bff,
        0xd91a956f66f16b30,
    ), // J = 0.2885390081777927
    (
        "paper-incomplete-15",
        "aco",
        1,
        0x3fd2d3fb13f84c23,
        0xc90fa44e99adf0a2,
    ), // J = 0.2941882796305341
    (
        "paper-incomplete-15",
        "aco",
        2,
        0x3fd2776c50ef9bff,
        0x68d60116099bb1e7,
    ), // J = 0.2885390081777927
    (
        "paper-incomplete-15",
        "aco",
        3,
        0x3fd46c7f8ee5b0e4,
        0x1d7c5de577449f7e,
    ), // J = 0.3191222091179624
];

fn run(scenario: &str, planner: &str, seed: u64, pheromone: Option<Pheromone>) -> (f64, u64) {
    let s = Scenario::builtin(scenario).expect("built-in scenario");
    let problem = s.problem().expect("valid");
    let table = SolverTable {
        ants: Some(15),
        iterations: Some(20),
        pheromone,
        ..s.solver.clone()
    };
    let p = by_name(planner, &table).expect("known planner");
    let out = p.plan(&problem, seed, &mut Silent).expect("plans");
    (out.costs.j, out.plan.fingerprint())
}

/// Runs every pinned case with `pheromone` and compares with `pinned`.
fn check(pinned: &[(&str, &str, u64, u64, u64)], pheromone: Option<Pheromone>) {
    let mut fresh = String::new();
    let mut wrong = Vec::new();
    for scenario in ["paper-complete-10", "paper-incomplete-15"] {
        for planner in ["omaco", "aco"] {
            for seed in 1..=3 {
                let (j, hash) = run(scenario, planner, seed, pheromone);
                fresh.push_str(&format!(
                    "    (\"{scenario}\", \"{planner}\", {seed}, 0x{:016x}, 0x{hash:016x}), // J = {j}\n",
                    j.to_bits()
                ));
                match pinned
                    .iter()
                    .find(|p| p.0 == scenario && p.1 == planner && p.2 == seed)
                {
                    Some(&(_, _, _, bits, h)) if bits == j.to_bits() && h == hash => {}
                    _ => wrong.push(format!("{scenario} {planner} seed {seed}")),
                }
            }
        }
    }
    assert!(
        wrong.is_empty(),
        "plans changed for {wrong:?}; if the change is intended, the new table is:\n{fresh}"
    );
}

#[test]
fn plans_of_three_seeds_are_pinned() {
    check(PINNED, None);
    // The default is the shared reading: naming it changes nothing.
    check(PINNED, Some(Pheromone::Shared));
}

#[test]
fn the_per_uav_reading_still_gives_the_old_pins() {
    check(PINNED_PER_UAV, Some(Pheromone::PerUav));
}

/// (scenario, planner, seed, J as f64 bits, plan fingerprint), shared pheromone.
const PINNED: &[(&str, &str, u64, u64, u64)] = &[
    (
        "paper-complete-10",
        "omaco",
        1,
        0x3fcb1a1cf621fa18,
        0xd8948d963b314373,
    ), // J = 0.21173440950583777
    (
        "paper-complete-10",
        "omaco",
        2,
        0x3fc96f7a251f8997,
        0x0a82a514541547bc,
    ), // J = 0.19871451199203413
    (
        "paper-complete-10",
        "omaco",
        3,
        0x3fcf6979c329a58c,
        0x1e269f05a958c495,
    ), // J = 0.24540636090686652
    (
        "paper-complete-10",
        "aco",
        1,
        0x3fdeb7292cfb6351,
        0x8ba3031ab986dc92,
    ), // J = 0.4799292506482305
    (
        "paper-complete-10",
        "aco",
        2,
        0x3fddf4aab939bd0d,
        0x9a8acf8d7956cfe0,
    ), // J = 0.46805828178817493
    (
        "paper-complete-10",
        "aco",
        3,
        0x3fddc139fcd7724e,
        0xb8f9d0258e1a3e85,
    ), // J = 0.4649186104923374
    (
        "paper-incomplete-15",
        "omaco",
        1,
        0x3fd2776c50ef9bff,
        0x2150f6e9d1fe6b8f,
    ), // J = 0.2885390081777927
    (
        "paper-incomplete-15",
        "omaco",
        2,
        0x3fd2776c50ef9bff,
        0xff0500369cfe0438,
    ), // J = 0.2885390081777927
    (
        "paper-incomplete-15",
        "omaco",
        3,
        0x3fd2776c50ef9bff,
        0x9bfb9ae7188dc51b,
    ), // J = 0.2885390081777927
    (
        "paper-incomplete-15",
        "aco",
        1,
        0x3fd47fdb262b3e07,
        0x012b1027d294e5d7,
    ), // J = 0.32030371406014563
    (
        "paper-incomplete-15",
        "aco",
        2,
        0x3fd93e3317b662c6,
        0xb4c9562ba9306392,
    ), // J = 0.3944213611189692
    (
        "paper-incomplete-15",
        "aco",
        3,
        0x3fd32548eadb1e05,
        0xd93f3bc876d3184a,
    ), // J = 0.29915068564557173
];
