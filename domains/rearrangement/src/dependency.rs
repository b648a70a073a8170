//! The goal dependency graph (docs/MODEL.md, *The planners*; paper section IV-B): which objects,
//! standing at their goal, block the placing tunnel of another object's goal. Part of the model:
//! the generator keeps its instances acyclic with it, and planners order their stages by it.

use crate::geometry::TOL;
use crate::scene::Scene;

/// The goal dependency graph: `graph[j]` lists every `i` such that `o_i` standing at its goal
/// (pose, for a box: docs/MODEL.md, *Movable boxes*) blocks the placing tunnel `T(goal_j)` at
/// the goal pose of `o_j`, so `o_j` must be placed before `o_i`.
pub fn goal_dependency_graph(scene: &Scene) -> Vec<Vec<usize>> {
    let n = scene.len();
    (0..n)
        .map(|j| {
            let t = scene.tunnel_at(j, scene.goals[j], scene.goal_angles[j]);
            (0..n)
                .filter(|&i| {
                    i != j && scene.blocks_at(&t, i, scene.goals[i], scene.goal_angles[i], TOL)
                })
                .collect()
        })
        .collect()
}

/// A directed cycle of `graph` (its nodes in order, each with an edge to the next and the last
/// to the first), or `None` when the graph is acyclic. Edges to nodes outside the graph are
/// ignored.
pub fn find_cycle(graph: &[Vec<usize>]) -> Option<Vec<usize>> {
    // Iterative depth-first search with colours: 0 = new, 1 = on the stack, 2 = done.
    let n = graph.len();
    let mut colour = vec![0u8; n];
    let mut parent = vec![usize::MAX; n];
    for root in 0..n {
        if colour[root] != 0 {
            continue;
        }
        let mut stack = vec![(root, 0usize)];
        colour[root] = 1;
        while let Some(&mut (v, ref mut next)) = stack.last_mut() {
            if let Some(&w) = graph[v].get(*next) {
                *next += 1;
                if w >= n {
                    continue;
                }
                match colour[w] {
                    0 => {
                        colour[w] = 1;
                        parent[w] = v;
                        stack.push((w, 0));
                    }
                    1 => {
                        let mut cycle = vec![v];
                        let mut u = v;
                        while u != w {
                            u = parent[u];
                            cycle.push(u);
                        }
                        cycle.reverse();
                        return Some(cycle);
                    }
                    _ => {}
                }
            } else {
                colour[v] = 2;
                stack.pop();
            }
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cycle_is_named() {
        let g = vec![vec![1], vec![2], vec![0], vec![]];
        let c = find_cycle(&g).unwrap();
        assert_eq!(c.len(), 3);
        for k in 0..3 {
            assert!(g[c[k]].contains(&c[(k + 1) % 3]));
        }
        assert_eq!(find_cycle(&[vec![1], vec![], vec![0, 1]]), None);
    }
}
