//! Prints the scenario file of a generated geometric site, for profiling the scale cases
//! without regenerating them (the derivation of periods takes most of a minute at 10,000
//! nodes): `cargo run --release -p omaco-repro --example dump_site N M K > site.toml`.

use omaco_repro::generate::{Kind, Spec, generate};

fn main() {
    let args: Vec<usize> = std::env::args()
        .skip(1)
        .map(|s| s.parse().expect("N M K: whole numbers"))
        .collect();
    let [n, m, k] = args[..] else {
        eprintln!("usage: dump_site N M K");
        std::process::exit(2);
    };
    let s = generate(&Spec::new(Kind::Geometric, n, m, k, 1)).expect("a valid site");
    print!("{}", s.to_toml_string());
}
