//! The plan: one sequence of K generalised nodes per UAV (Y^m of the paper, stored as a
//! sequence rather than a dense K x |V'| matrix).

/// `paths[m][k - 1]` is the node of UAV m at step k.
#[derive(Debug, Clone, PartialEq, Eq, Hash, Default)]
pub struct Plan {
    pub paths: Vec<Vec<u32>>,
}

impl Plan {
    pub fn new(paths: Vec<Vec<u32>>) -> Self {
        Plan { paths }
    }

    pub fn uav_count(&self) -> usize {
        self.paths.len()
    }

    /// Steps of the shortest path (all are K in a valid plan).
    pub fn horizon(&self) -> usize {
        self.paths.iter().map(Vec::len).min().unwrap_or(0)
    }

    /// A stable 64-bit FNV-1a hash of the paths, for pinning plans in tests.
    pub fn fingerprint(&self) -> u64 {
        let mut h: u64 = 0xcbf2_9ce4_8422_2325;
        let mut eat = |x: u32| {
            for b in x.to_le_bytes() {
                h ^= b as u64;
                h = h.wrapping_mul(0x0100_0000_01b3);
            }
        };
        for p in &self.paths {
            eat(p.len() as u32);
            for &v in p {
                eat(v);
            }
        }
        h
    }
}
