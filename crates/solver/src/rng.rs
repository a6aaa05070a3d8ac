//! Random streams. Every unit of parallel work gets its own generator derived from
//! (seed, iteration, ant), so the number of threads never changes a result.

use rand_pcg::Pcg64Mcg;

/// The generator every planner uses.
pub type Rng = Pcg64Mcg;

fn splitmix(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// The stream of ant `ant` in iteration `iteration` of a run seeded with `seed`.
pub fn stream(seed: u64, iteration: u64, ant: u64) -> Rng {
    let a = splitmix(seed ^ splitmix(iteration ^ splitmix(ant)));
    let b = splitmix(a ^ 0x6a09_e667_f3bc_c909);
    Pcg64Mcg::new(((a as u128) << 64) | b as u128 | 1)
}

#[cfg(test)]
mod tests {
    use rand::Rng as _;

    #[test]
    fn streams_differ_and_repeat() {
        let x: u64 = super::stream(1, 2, 3).random();
        let y: u64 = super::stream(1, 2, 3).random();
        let z: u64 = super::stream(1, 3, 2).random();
        assert_eq!(x, y);
        assert_ne!(x, z);
    }
}
