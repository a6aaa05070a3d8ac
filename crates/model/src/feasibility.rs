//! What a summary must say first about a plan: whether it breaks a constraint, and how.
//!
//! J1 of a plan with unvisited task nodes can be 0 (a node with no period has no overdue
//! period under the paper's reading), so no summary may show J1 without this beside it.

use crate::{Constraint, Evaluation, Report};

/// The infeasibility of a plan, counted from the checker's report.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct Feasibility {
    /// |V|.
    pub task_nodes: usize,
    /// Task nodes never visited (constraint (3)), in index order.
    pub unvisited: Vec<usize>,
    /// Violations of (2): two UAVs on one node at one step.
    pub collisions: usize,
    /// Violations of (4), (5) and (6).
    pub other: usize,
    /// Edge swaps (reported beside the constraints, not one of them).
    pub swaps: usize,
}

impl Feasibility {
    /// Counts from a checker report and an evaluation of the same plan.
    pub fn of(report: &Report, eval: &Evaluation) -> Self {
        Feasibility {
            task_nodes: eval.per_node.len(),
            unvisited: eval.unvisited(),
            collisions: report.count(Constraint::OneUavPerNode),
            other: report.count(Constraint::OnePosition)
                + report.count(Constraint::Start)
                + report.count(Constraint::Motion),
            swaps: report.swap_count(),
        }
    }

    /// True when the plan breaks none of (2)-(6).
    pub fn is_feasible(&self) -> bool {
        self.unvisited.is_empty() && self.collisions == 0 && self.other == 0
    }

    /// One line that leads a summary: `INFEASIBLE: 92 of 163 task nodes never visited;
    /// 0 collisions`, or `feasible: ...` when nothing is broken.
    pub fn headline(&self) -> String {
        let plural =
            |n: usize, one: &str, many: &str| format!("{n} {}", if n == 1 { one } else { many });
        let mut s = if self.is_feasible() {
            format!(
                "feasible: all {} task nodes visited; 0 collisions",
                self.task_nodes
            )
        } else {
            format!(
                "INFEASIBLE: {} of {} task nodes never visited; {}",
                self.unvisited.len(),
                self.task_nodes,
                plural(self.collisions, "collision", "collisions")
            )
        };
        if self.other > 0 {
            s.push_str(&format!(
                "; {}",
                plural(self.other, "other violation", "other violations")
            ));
        }
        if self.swaps > 0 {
            s.push_str(&format!(
                "; {}",
                plural(self.swaps, "edge swap", "edge swaps")
            ));
        }
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::idleness::test_util::line;
    use crate::{Plan, check, evaluate};

    #[test]
    fn unvisited_nodes_lead_and_are_the_worst() {
        // K = 3: the UAV reaches node 1 only; node 2 (T = 40 s) and nothing else unvisited.
        let inst = line(3, vec![40.0, 20.0, 400.0], vec![0]);
        let plan = Plan::new(vec![vec![0, 3, 1]]);
        let eval = evaluate(&inst, &plan);
        let f = Feasibility::of(&check(&inst, &plan), &eval);
        assert_eq!(f.unvisited, vec![2]);
        assert_eq!(eval.unvisited(), vec![2]);
        assert!(!f.is_feasible());
        assert_eq!(
            f.headline(),
            "INFEASIBLE: 1 of 3 task nodes never visited; 0 collisions"
        );
        // J1 is 0 (no overdue period), yet the unvisited node is the worst one.
        assert_eq!(eval.costs.j1, 0.0);
        assert_eq!(eval.worst_node(&inst), 2);
    }

    #[test]
    fn among_unvisited_the_shortest_period_is_worst_and_overdue_loses() {
        let inst = line(3, vec![1.0, 400.0, 40.0], vec![0]);
        let plan = Plan::new(vec![vec![0, 3, 0]]);
        let eval = evaluate(&inst, &plan);
        // Node 0 is overdue (period 10 s vs T = 1 s), nodes 1 and 2 are never visited.
        assert!(eval.per_node[0].overdue > 0.0);
        assert_eq!(eval.worst_node(&inst), 2);
        let f = Feasibility::of(&check(&inst, &plan), &eval);
        // (6): a turn back on a virtual node; (3) twice.
        assert_eq!(f.unvisited, vec![1, 2]);
        assert_eq!(f.other, 1);
        assert_eq!(
            f.headline(),
            "INFEASIBLE: 2 of 3 task nodes never visited; 0 collisions; 1 other violation"
        );
    }

    #[test]
    fn collisions_are_counted_and_clean_plans_say_so() {
        let inst = line(9, vec![40.0, 20.0, 40.0], vec![0, 2]);
        let a = vec![0, 3, 1, 4, 2, 4, 1, 3, 0];
        let b = vec![2, 4, 1, 3, 0, 3, 1, 4, 2];
        let plan = Plan::new(vec![a.clone(), b]);
        let eval = evaluate(&inst, &plan);
        let f = Feasibility::of(&check(&inst, &plan), &eval);
        // Both stand on node 1 at steps 3 and 7.
        assert_eq!(f.collisions, 2);
        assert!(
            f.headline()
                .starts_with("INFEASIBLE: 0 of 3 task nodes never visited; 2 collisions")
        );
        let one = line(9, vec![40.0, 20.0, 40.0], vec![0]);
        let plan = Plan::new(vec![a]);
        let f = Feasibility::of(&check(&one, &plan), &evaluate(&one, &plan));
        assert!(f.is_feasible());
        assert_eq!(
            f.headline(),
            "feasible: all 3 task nodes visited; 0 collisions"
        );
    }
}
