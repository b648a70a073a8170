//! Object stage topology (paper section IV-B; docs/MODEL.md, *The planners*): the topological
//! sort of the goal dependency graph ([`crate::dependency`]) with the longitude heuristic (or, for the
//! `ms-mcts-random-order` ablation, with the next object drawn at random among the ready ones).

use rand::Rng;

use crate::scene::Scene;

/// The goal dependency graph is part of the model ([`crate::dependency`]); these paths stay.
pub use crate::dependency::{find_cycle, goal_dependency_graph};

/// Why a scene has no stage order.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("the goal dependency graph has a cycle: {}", .ids.join(" -> "))]
pub struct CyclicGoals {
    /// The objects of the cycle, by index, in order.
    pub cycle: Vec<usize>,
    /// Their ids, in the same order, the first repeated at the end.
    pub ids: Vec<String>,
}

/// The stage order: a topological sort of the goal dependency graph in which, among the objects
/// free to go next, the one whose goal lies farthest from the robot (largest `goal.y - p_m.y`,
/// the longitude heuristic) goes first; ties by index.
pub fn stage_order(scene: &Scene) -> Result<Vec<usize>, CyclicGoals> {
    let longitude = |i: usize| scene.goals[i].y - scene.home.y;
    kahn(scene, |ready| {
        // The largest longitude, the smallest index among equal ones.
        let mut best = ready[0];
        for &i in &ready[1..] {
            if longitude(i).total_cmp(&longitude(best)).is_gt() {
                best = i;
            }
        }
        best
    })
}

/// The stage order of the `ms-mcts-random-order` ablation: Kahn's algorithm on the goal
/// dependency graph like [`stage_order`], but the next object is drawn uniformly at random from
/// `rng` among those whose predecessors are all placed, instead of by the longitude heuristic.
/// The order always respects the graph; only the heuristic is lost.
pub fn random_stage_order(
    scene: &Scene,
    rng: &mut (impl Rng + ?Sized),
) -> Result<Vec<usize>, CyclicGoals> {
    kahn(scene, |ready| {
        ready[(rng.next_u64() % ready.len() as u64) as usize]
    })
}

/// Kahn's algorithm on the goal dependency graph: `pick` chooses the next object among the
/// ready ones (those whose predecessors are all in the order), given in increasing index order
/// and never empty.
fn kahn(scene: &Scene, mut pick: impl FnMut(&[usize]) -> usize) -> Result<Vec<usize>, CyclicGoals> {
    let graph = goal_dependency_graph(scene);
    let n = graph.len();
    let mut indegree = vec![0usize; n];
    for targets in &graph {
        for &i in targets {
            indegree[i] += 1;
        }
    }
    let mut order = Vec::with_capacity(n);
    let mut done = vec![false; n];
    let mut ready = Vec::with_capacity(n);
    for _ in 0..n {
        ready.clear();
        ready.extend((0..n).filter(|&i| !done[i] && indegree[i] == 0));
        if ready.is_empty() {
            let cycle = find_cycle(&graph).expect("a graph without a source has a cycle");
            let mut ids: Vec<String> = cycle.iter().map(|&i| scene.ids[i].clone()).collect();
            ids.push(scene.ids[cycle[0]].clone());
            return Err(CyclicGoals { cycle, ids });
        }
        let v = pick(&ready);
        done[v] = true;
        order.push(v);
        for &i in &graph[v] {
            indegree[i] -= 1;
        }
    }
    Ok(order)
}

/// Whether `order` respects the goal dependency graph: every object comes after all the objects
/// that must be placed before it.
pub fn respects_graph(scene: &Scene, order: &[usize]) -> bool {
    let graph = goal_dependency_graph(scene);
    let mut rank = vec![usize::MAX; graph.len()];
    for (r, &o) in order.iter().enumerate() {
        if o < rank.len() {
            rank[o] = r;
        }
    }
    graph
        .iter()
        .enumerate()
        .all(|(j, after)| after.iter().all(|&i| rank[j] < rank[i]))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::Scene;
    use crate::test_scenes::paper_floor;

    fn scene(goals: &[(f64, f64)]) -> Scene {
        let objects: Vec<String> = goals
            .iter()
            .enumerate()
            .map(|(i, g)| {
                format!(
                    r#"{{"id": "o{i}", "start": [{}, 2.0], "goal": [{}, {}]}}"#,
                    2.0 + 3.0 * i as f64,
                    g.0,
                    g.1
                )
            })
            .collect();
        paper_floor(&objects.join(","))
    }

    #[test]
    fn column_goes_back_to_front() {
        // Three goals straight in front of the home: each nearer one blocks the farther ones'
        // placing tunnels, so the farthest must be placed first.
        let s = scene(&[(10.0, 6.0), (10.0, 16.0), (10.0, 11.0)]);
        let g = goal_dependency_graph(&s);
        assert_eq!(g[1], vec![0, 2]);
        assert_eq!(g[2], vec![0]);
        assert!(g[0].is_empty());
        assert_eq!(stage_order(&s).unwrap(), vec![1, 2, 0]);
        assert_eq!(find_cycle(&g), None);
    }

    #[test]
    fn independent_goals_follow_longitude() {
        let s = scene(&[(3.0, 5.0), (17.0, 15.0), (10.0, 10.0)]);
        assert_eq!(stage_order(&s).unwrap(), vec![1, 2, 0]);
    }
}
