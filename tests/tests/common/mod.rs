//! What the builder's integration tests share.

use omaco_model::Problem;
use omaco_solver::rng;
use omaco_solver::rules::{Builder, Policy};

/// Builds on `a` with `pa` and on `b` with `pb`, from the same stream (`seed`, `round`), and
/// panics, naming `what`, unless the two constructions are the same: the same decisions,
/// counts, costs to the bit and paths.
pub fn build_the_same(
    problem: &Problem,
    (a, pa): (&mut Builder, &mut dyn Policy),
    (b, pb): (&mut Builder, &mut dyn Policy),
    exclusion: bool,
    (seed, round): (u64, u64),
    what: &str,
) {
    let ca = a.build(problem, pa, exclusion, &mut rng::stream(seed, round, 0));
    let cb = b.build(problem, pb, exclusion, &mut rng::stream(seed, round, 0));
    assert_eq!(a.log(), b.log(), "{what}: the decisions differ");
    assert_eq!(a.stats(), b.stats(), "{what}: the counts differ");
    assert_eq!(ca.j.to_bits(), cb.j.to_bits(), "{what}: J differs");
    assert_eq!(ca.j1.to_bits(), cb.j1.to_bits(), "{what}: J1 differs");
    assert_eq!(a.flat_paths(), b.flat_paths(), "{what}: the paths differ");
}
