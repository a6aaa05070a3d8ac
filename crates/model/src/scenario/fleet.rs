//! The same site with another number of UAVs, for fleet sizing (`docs/sizing.md`).
//!
//! Starts are derived deterministically: the first UAVs keep the scenario's starts; a
//! common base keeps every UAV while its edges let them leave on distinct edges; further
//! UAVs start on the task node farthest (in steps) from every start chosen so far, ties to
//! the lowest index. Every derived scenario goes through the file checks again (shared
//! starts against degrees, twin dead ends, the horizon), and a candidate those refuse is
//! skipped for the next farthest one.

use super::Scenario;
use crate::Error;
use crate::bounds;

impl Scenario {
    /// This scenario with `uavs` UAVs (module docs). Errors are those of the scenario file
    /// checks, e.g. more UAVs than task nodes, or no start left that the checks accept.
    pub fn with_fleet(&self, uavs: usize) -> Result<Scenario, Error> {
        let file = format!("{} with {uavs} UAVs", self.name);
        let build = |starts: Vec<usize>, shared: bool| -> Result<Scenario, Error> {
            let mut s = self.clone();
            s.shared_start = shared && starts.iter().all(|&t| t == starts[0]);
            s.starts = starts;
            // The text round trip runs every check of a scenario file on the new fleet.
            Ok(Scenario::from_toml_str(&s.to_toml_string(), &file)?)
        };
        if uavs == 0 || uavs > self.topology.node_count() {
            // The file checks word the refusal (fleet.uavs and its limit).
            let mut s = self.clone();
            s.shared_start = false;
            s.starts = (0..uavs).map(|m| m % self.topology.node_count()).collect();
            return Ok(Scenario::from_toml_str(&s.to_toml_string(), &file)?);
        }
        let n = self.topology.node_count();
        let base = self.starts.first().copied();
        if self.shared_start
            && let Some(b) = base
            && self.topology.degree(b) >= uavs
        {
            return build(vec![b; uavs], true);
        }
        let mut starts: Vec<usize> = self.starts.iter().copied().take(uavs).collect();
        if starts.len() == uavs {
            return build(starts, self.shared_start);
        }
        let problem = self.problem()?;
        let inst = &problem.instance;
        let dist: Vec<Vec<Option<u64>>> = (0..n as u32)
            .map(|i| bounds::step_distances(inst, i))
            .collect();
        while starts.len() < uavs {
            // Candidates: task nodes not yet a start, farthest from the chosen starts first.
            let mut candidates: Vec<(u64, usize)> = (0..n)
                .filter(|i| !starts.contains(i))
                .map(|i| {
                    let near = starts
                        .iter()
                        .map(|&s| dist[s][i].unwrap_or(u64::MAX))
                        .min()
                        .unwrap_or(u64::MAX);
                    (near, i)
                })
                .collect();
            candidates.sort_by_key(|&(d, i)| (std::cmp::Reverse(d), i));
            let mut last_err = None;
            let mut chosen = None;
            for &(_, i) in &candidates {
                let mut trial = starts.clone();
                trial.push(i);
                // The fleet so far plus this start must pass the file checks.
                let mut probe = self.clone();
                probe.shared_start = false;
                probe.starts = trial.clone();
                match Scenario::from_toml_str(&probe.to_toml_string(), &file) {
                    Ok(_) => {
                        chosen = Some(i);
                        break;
                    }
                    Err(e) => last_err = Some(e),
                }
            }
            match (chosen, last_err) {
                (Some(i), _) => starts.push(i),
                (None, Some(e)) => return Err(e.into()),
                // No candidate at all: let the file checks word the refusal.
                (None, None) => starts.push(starts.first().copied().unwrap_or(0)),
            }
        }
        build(starts, false)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn base_kept_then_spread() {
        let s = Scenario::builtin("paper-incomplete-15").unwrap();
        for m in 1..=6 {
            let f = s.with_fleet(m).unwrap();
            assert_eq!(f.uav_count(), m);
            // The first UAVs keep the scenario's starts.
            let keep = m.min(s.uav_count());
            assert_eq!(&f.starts[..keep], &s.starts[..keep]);
            // Deterministic.
            assert_eq!(f.starts, s.with_fleet(m).unwrap().starts);
        }
        let c = Scenario::builtin("paper-complete-10").unwrap();
        // The complete graph's base has 9 edges: 9 UAVs can share it, the 10th cannot.
        assert!(
            c.with_fleet(9)
                .unwrap()
                .starts
                .iter()
                .all(|&t| t == c.starts[0])
        );
        let ten = c.with_fleet(10).unwrap();
        let mut d = ten.starts.clone();
        d.sort_unstable();
        d.dedup();
        // Three keep the base, seven spread over the other nodes.
        assert_eq!(d.len(), 8);
        assert!(c.with_fleet(11).is_err());
        assert!(c.with_fleet(0).is_err());
    }
}
