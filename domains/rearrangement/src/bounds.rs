//! Lower bounds on the steps and distance of any valid plan of a scene (docs/MODEL.md, *Metrics
//! and lower bounds*): objects away from their goal, the precedence graph among them and its
//! minimum feedback vertex set (the tight step bound). Part of the model: the judge reports these
//! bounds with a plan's metrics, and the planners aim at them.

use crate::geometry::{TOL, discs_overlap, same_position};
use crate::scene::Scene;

/// Lower bounds on any valid plan of a scene (docs/MODEL.md, *Metrics and lower bounds*).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LowerBounds {
    /// Objects whose start differs from their goal.
    pub steps: usize,
    /// `sum |start_i - goal_i|`.
    pub relocation: f64,
    /// `steps` plus the minimum feedback vertex set of the [`precedence_graph`] (when
    /// `steps_tight_exact`; otherwise plus a packing of disjoint cycles, still a valid bound).
    pub steps_tight: usize,
    /// Whether the feedback vertex set search finished within [`TIGHT_BOUND_SEARCH_NODES`].
    pub steps_tight_exact: bool,
}

/// Search nodes the exact tight bound may take (deterministic). Enough for every instance of the
/// paper's suite and the scaled suite up to 32 objects by far; some scenes of 40 or more objects
/// need more, and get a weaker but still valid bound instead of an unbounded wait.
pub const TIGHT_BOUND_SEARCH_NODES: u64 = 3_000;

/// Whether object `i` is away from its goal at the start (its goal pose, for a box: a box at its
/// goal position with another angle must move too).
pub(crate) fn off_goal(scene: &Scene, i: usize) -> bool {
    if scene.is_box(i) {
        !scene.at_goal_pose(i, scene.starts[i], scene.start_angles[i])
    } else {
        !same_position(scene.starts[i], scene.goals[i], TOL)
    }
}

/// The lower bounds of docs/MODEL.md, *Metrics and lower bounds*.
pub fn lower_bounds(scene: &Scene) -> LowerBounds {
    let steps = (0..scene.len()).filter(|&i| off_goal(scene, i)).count();
    let relocation = (0..scene.len())
        .map(|i| (scene.goals[i] - scene.starts[i]).length())
        .sum();
    let fvs = feedback_vertex_bounds(&precedence_graph(scene), TIGHT_BOUND_SEARCH_NODES);
    LowerBounds {
        steps,
        relocation,
        steps_tight: steps + fvs.lower,
        steps_tight_exact: fvs.exact,
    }
}

/// The precedence graph of docs/MODEL.md, *Metrics and lower bounds*, as adjacency lists indexed by
/// object: an edge `i -> j` means that, if both move only once (start to goal), `i` must move
/// before `j`. That is the case when `s_i` blocks `T(s_j)` or `T(g_j)` or overlaps `g_j`, or when
/// `g_j` blocks `T(s_i)` or `T(g_i)`. Only objects away from their goal take part; the others have
/// no edges.
pub fn precedence_graph(scene: &Scene) -> Vec<Vec<usize>> {
    if scene.has_boxes() {
        precedence_graph_posed(scene)
    } else {
        precedence_graph_discs(scene)
    }
}

/// [`precedence_graph`] of a scene with boxes: the same edges with poses (the tunnels and bodies
/// of the start and goal poses, docs/MODEL.md, *Movable boxes*).
fn precedence_graph_posed(scene: &Scene) -> Vec<Vec<usize>> {
    let n = scene.len();
    let (s, g) = (&scene.starts, &scene.goals);
    let (sa, ga) = (&scene.start_angles, &scene.goal_angles);
    let tunnels_s: Vec<_> = (0..n).map(|i| scene.tunnel_at(i, s[i], sa[i])).collect();
    let tunnels_g: Vec<_> = (0..n).map(|i| scene.tunnel_at(i, g[i], ga[i])).collect();
    let moving: Vec<bool> = (0..n).map(|i| off_goal(scene, i)).collect();
    let mut graph = vec![Vec::new(); n];
    for i in 0..n {
        for j in 0..n {
            if i == j || !moving[i] || !moving[j] {
                continue;
            }
            let start_i_in_way = scene.blocks_at(&tunnels_s[j], i, s[i], sa[i], TOL)
                || scene.blocks_at(&tunnels_g[j], i, s[i], sa[i], TOL)
                || scene.overlap_at(i, s[i], sa[i], j, g[j], ga[j], TOL);
            let goal_j_in_way = scene.blocks_at(&tunnels_s[i], j, g[j], ga[j], TOL)
                || scene.blocks_at(&tunnels_g[i], j, g[j], ga[j], TOL);
            if start_i_in_way || goal_j_in_way {
                graph[i].push(j);
            }
        }
    }
    graph
}

/// [`precedence_graph`] of a scene of discs (the predicates of docs/MODEL.md, *Tunnels and
/// tolerances*, called directly).
fn precedence_graph_discs(scene: &Scene) -> Vec<Vec<usize>> {
    let n = scene.len();
    let tunnels_s: Vec<_> = (0..n).map(|i| scene.tunnel(scene.starts[i], i)).collect();
    let tunnels_g: Vec<_> = (0..n).map(|i| scene.tunnel(scene.goals[i], i)).collect();
    let moving: Vec<bool> = (0..n).map(|i| off_goal(scene, i)).collect();
    let mut graph = vec![Vec::new(); n];
    for i in 0..n {
        for j in 0..n {
            if i == j || !moving[i] || !moving[j] {
                continue;
            }
            let (si, gj, ri, rj) = (
                scene.starts[i],
                scene.goals[j],
                scene.radii[i],
                scene.radii[j],
            );
            let start_i_in_way = tunnels_s[j].blocked_by(si, ri, TOL)
                || tunnels_g[j].blocked_by(si, ri, TOL)
                || discs_overlap(si, ri, gj, rj, TOL);
            let goal_j_in_way =
                tunnels_s[i].blocked_by(gj, rj, TOL) || tunnels_g[i].blocked_by(gj, rj, TOL);
            if start_i_in_way || goal_j_in_way {
                graph[i].push(j);
            }
        }
    }
    graph
}

/// A shortest cycle of `graph` among the nodes not `removed`, as a node list, or `None`.
fn shortest_cycle(graph: &[Vec<usize>], removed: &[bool]) -> Option<Vec<usize>> {
    let n = graph.len();
    let mut best: Option<Vec<usize>> = None;
    let mut parent = vec![usize::MAX; n];
    let mut queue = std::collections::VecDeque::new();
    for s in 0..n {
        if removed[s] {
            continue;
        }
        parent.iter_mut().for_each(|p| *p = usize::MAX);
        queue.clear();
        queue.push_back(s);
        parent[s] = s;
        let mut dist = vec![0usize; n];
        'bfs: while let Some(v) = queue.pop_front() {
            if best.as_ref().is_some_and(|b| dist[v] + 1 >= b.len()) {
                break;
            }
            for &w in &graph[v] {
                if w >= n || removed[w] {
                    continue;
                }
                if w == s {
                    let mut cycle = vec![v];
                    let mut u = v;
                    while u != s {
                        u = parent[u];
                        cycle.push(u);
                    }
                    cycle.reverse();
                    if best.as_ref().is_none_or(|b| cycle.len() < b.len()) {
                        best = Some(cycle);
                    }
                    break 'bfs;
                }
                if parent[w] == usize::MAX {
                    parent[w] = v;
                    dist[w] = dist[v] + 1;
                    queue.push_back(w);
                }
            }
        }
        if best.as_ref().is_some_and(|b| b.len() == 1) {
            break;
        }
    }
    best
}

/// A lower bound on the feedback vertex set still needed: a greedy packing of vertex-disjoint
/// cycles.
fn disjoint_cycles(graph: &[Vec<usize>], removed: &[bool]) -> usize {
    let mut removed = removed.to_vec();
    let mut count = 0;
    while let Some(c) = shortest_cycle(graph, &removed) {
        for v in c {
            removed[v] = true;
        }
        count += 1;
    }
    count
}

/// Branch and bound: one node of any cycle must go; try each node of a shortest cycle in turn,
/// keeping (forbidding) the ones tried before so that no set is visited twice. Gives up (setting
/// `gave_up`) when it would visit more than `budget` search nodes.
fn fvs_search(
    graph: &[Vec<usize>],
    removed: &mut [bool],
    forbidden: &mut [bool],
    current: &mut Vec<usize>,
    best: &mut Vec<usize>,
    budget: &mut u64,
    gave_up: &mut bool,
) {
    if *budget == 0 {
        *gave_up = true;
        return;
    }
    *budget -= 1;
    let Some(cycle) = shortest_cycle(graph, removed) else {
        if current.len() < best.len() {
            *best = current.clone();
        }
        return;
    };
    if current.len() + disjoint_cycles(graph, removed).max(1) >= best.len() {
        return;
    }
    let mut newly_forbidden = Vec::new();
    for &v in &cycle {
        if forbidden[v] {
            continue;
        }
        removed[v] = true;
        current.push(v);
        fvs_search(graph, removed, forbidden, current, best, budget, gave_up);
        current.pop();
        removed[v] = false;
        forbidden[v] = true;
        newly_forbidden.push(v);
        if current.len() + 1 >= best.len() || *gave_up {
            break;
        }
    }
    for v in newly_forbidden {
        forbidden[v] = false;
    }
}

/// What [`feedback_vertex_bounds`] found.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FeedbackVertexBounds {
    /// No feedback vertex set is smaller (a packing of vertex-disjoint cycles, or the exact
    /// minimum when `exact`).
    pub lower: usize,
    /// The smallest feedback vertex set found (sorted); minimum when `exact`.
    pub set: Vec<usize>,
    /// Whether the search finished, so that `lower == set.len()` is the minimum.
    pub exact: bool,
}

/// The minimum feedback vertex set of a directed graph (adjacency lists; edges to nodes outside
/// the graph are ignored) by branch and bound over shortest cycles with a disjoint-cycle lower
/// bound, giving up after `max_nodes` search nodes: then the bounds are the greedy set found and
/// the disjoint-cycle packing. Deterministic (the budget counts nodes, not time).
pub fn feedback_vertex_bounds(graph: &[Vec<usize>], max_nodes: u64) -> FeedbackVertexBounds {
    let n = graph.len();
    let mut removed = vec![false; n];
    // Greedy upper bound: drop the node of a shortest cycle with the most edges.
    let mut greedy = Vec::new();
    {
        let mut indeg = vec![0usize; n];
        for adj in graph {
            for &w in adj {
                if w < n {
                    indeg[w] += 1;
                }
            }
        }
        let mut r = vec![false; n];
        while let Some(c) = shortest_cycle(graph, &r) {
            let v = c
                .iter()
                .copied()
                .max_by_key(|&v| (graph[v].len() * indeg[v], usize::MAX - v))
                .unwrap_or(c[0]);
            r[v] = true;
            greedy.push(v);
        }
    }
    let mut best = greedy;
    let mut exact = true;
    let mut lower = 0;
    if !best.is_empty() {
        lower = disjoint_cycles(graph, &removed);
        if lower < best.len() {
            let mut forbidden = vec![false; n];
            let mut current = Vec::new();
            let mut budget = max_nodes;
            let mut gave_up = false;
            fvs_search(
                graph,
                &mut removed,
                &mut forbidden,
                &mut current,
                &mut best,
                &mut budget,
                &mut gave_up,
            );
            exact = !gave_up;
        }
    }
    best.sort_unstable();
    FeedbackVertexBounds {
        lower: if exact { best.len() } else { lower },
        set: best,
        exact,
    }
}

/// A minimum feedback vertex set of a directed graph (adjacency lists; edges to nodes outside the
/// graph are ignored), found exactly by branch and bound over shortest cycles with a
/// disjoint-cycle lower bound. Exponential in the worst case; fast up to ~30 nodes (see
/// [`feedback_vertex_bounds`] for a bounded search). Sorted.
pub fn min_feedback_vertex_set(graph: &[Vec<usize>]) -> Vec<usize> {
    feedback_vertex_bounds(graph, u64::MAX).set
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tight_bound_search_is_bounded_and_says_so() {
        // The complete digraph on 12 nodes: the minimum feedback vertex set is 11 nodes, a
        // packing of disjoint 2-cycles proves only 6, and the search must visit many sets.
        let k: Vec<Vec<usize>> = (0..12)
            .map(|v| (0..12).filter(|&w| w != v).collect())
            .collect();
        let full = feedback_vertex_bounds(&k, u64::MAX);
        assert!(full.exact);
        assert_eq!((full.lower, full.set.len()), (11, 11));
        let cut = feedback_vertex_bounds(&k, 1);
        assert!(!cut.exact);
        assert_eq!(cut.lower, 6);
        assert!(cut.set.len() >= 11);
    }

    #[test]
    fn fvs_small_graphs() {
        assert!(min_feedback_vertex_set(&[]).is_empty());
        assert!(min_feedback_vertex_set(&[vec![1], vec![2], vec![]]).is_empty());
        assert_eq!(min_feedback_vertex_set(&[vec![0]]), vec![0]);
        assert_eq!(
            min_feedback_vertex_set(&[vec![1], vec![2], vec![0]]).len(),
            1
        );
        let two = [vec![1], vec![0], vec![3], vec![2]];
        assert_eq!(min_feedback_vertex_set(&two).len(), 2);
    }
}
