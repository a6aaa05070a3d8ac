//! The problem of a plan file, rebuilt from the file alone, so that a plan can be replanned
//! or continued without its scenario (`omaco replan`, `omaco continue`).
//!
//! The file holds the discretised graph; the graph G is recovered by walking every chain
//! of virtual nodes from one task node to the next. Edges keep the order of their virtual
//! nodes, so that discretising again numbers the nodes as the file does; the rebuilt
//! adjacency is compared with the file's and a file that does not rebuild is refused.

use omaco_graph::{EdgeInput, Node, Topology};

use crate::planfile::PlanFileError;
use crate::{PlanFile, Problem, Scenario, SolverTable};

impl PlanFile {
    /// The problem the file's plan was made on: its graph, periods, fleet, horizon, costs,
    /// initial state and spans. `path` names the file in errors.
    pub fn problem(&self, path: &str) -> Result<Problem, PlanFileError> {
        let instance = self.instance(path)?;
        let bad = |message: String| PlanFileError::Invalid {
            path: path.to_string(),
            key: "edges".into(),
            message,
        };
        let n = instance.task_count;
        let adj = &instance.adjacency;
        // Every edge of G: (first virtual node or none, end next to it, other end, segments).
        let mut found: Vec<(u32, usize, usize, u32)> = Vec::new();
        let mut direct = Vec::new();
        for a in 0..n as u32 {
            for &next in adj.neighbours(a) {
                if (next as usize) < n {
                    if a < next {
                        direct.push((a as usize, next as usize));
                    }
                    continue;
                }
                let (mut prev, mut cur, mut segments, mut lowest) = (a, next, 1u32, next);
                while cur as usize >= n {
                    let nb = adj.neighbours(cur);
                    let Some(&step) = nb.iter().find(|&&v| v != prev) else {
                        return Err(bad(format!("virtual node {cur} leads nowhere")));
                    };
                    lowest = lowest.min(cur);
                    prev = cur;
                    cur = step;
                    segments += 1;
                    if segments as usize > instance.node_count() {
                        return Err(bad("a chain of virtual nodes closes on itself".into()));
                    }
                }
                // Each chain is met from both ends; keep the walk from the end next to its
                // lowest virtual node (virtual nodes are numbered from end `a`).
                if next == lowest {
                    found.push((lowest, a as usize, cur as usize, segments));
                }
            }
        }
        found.sort_unstable();
        // Lengths as whole segments of one δ: discretising again gives the same segments.
        let delta = {
            let mut sum = 0.0;
            let mut count = 0.0;
            for &(_, a, b, s) in &found {
                let (p, q) = (instance.positions[a], instance.positions[b]);
                sum += (p[0] - q[0]).hypot(p[1] - q[1]) / s as f64;
                count += 1.0;
            }
            if count > 0.0 && sum > 0.0 {
                sum / count
            } else {
                40.0
            }
        };
        let mut edges: Vec<EdgeInput> = found
            .iter()
            .map(|&(_, a, b, s)| EdgeInput {
                a,
                b,
                length: Some(s as f64 * delta),
            })
            .collect();
        edges.extend(direct.iter().map(|&(a, b)| EdgeInput {
            a,
            b,
            length: Some(delta),
        }));
        let nodes = (0..n)
            .map(|i| Node {
                id: instance.labels[i].clone(),
                x: instance.positions[i][0],
                y: instance.positions[i][1],
            })
            .collect();
        let topology = Topology::new(nodes, &edges).map_err(|e| bad(e.to_string()))?;
        let scenario = Scenario {
            name: instance.name.clone(),
            topology,
            complete: false,
            periods: instance.periods.clone(),
            segment_length: delta,
            speed: delta / instance.step_seconds,
            // A scenario's starts are task nodes; the instance keeps the true ones.
            starts: instance
                .starts
                .iter()
                .map(|&s| (s as usize).min(n - 1))
                .collect(),
            shared_start: false,
            steps: instance.horizon,
            cost: instance.cost,
            solver: SolverTable::default(),
        };
        let mut problem = scenario.problem().map_err(|e| bad(e.to_string()))?;
        if problem.instance.adjacency.pairs() != instance.adjacency.pairs() {
            return Err(bad(
                "the graph does not rebuild with the file's numbering of virtual nodes".into(),
            ));
        }
        // The file's own positions, step length and fleet are the truth.
        problem.instance = instance;
        Ok(problem)
    }
}
