//! Lower bounds on the steps and distance of any valid plan of a scene (docs/MODEL.md, *Metrics
//! and lower bounds*): objects away from their goal, the precedence graph among them and its
//! minimum feedback vertex set, and the event bound that follows each object's first and last
//! move (together, the tight step bound). Part of the model: the judge reports these
//! bounds with a plan's metrics, and the planners aim at them.

use smallvec::SmallVec;

use crate::geometry::{Point, TOL, discs_overlap, same_position};
use crate::scene::Scene;

/// Lower bounds on any valid plan of a scene (docs/MODEL.md, *Metrics and lower bounds*).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LowerBounds {
    /// Objects whose start differs from their goal.
    pub steps: usize,
    /// `sum |start_i - goal_i|`.
    pub relocation: f64,
    /// `steps` plus the minimum feedback vertex set of the [`precedence_graph`] (when
    /// `steps_tight_exact`; otherwise plus the lower bound on it that the search proved within
    /// [`TIGHT_BOUND_SEARCH_NODES`], still a valid bound).
    pub steps_tight: usize,
    /// Whether the feedback vertex set search finished within [`TIGHT_BOUND_SEARCH_NODES`].
    pub steps_tight_exact: bool,
}

/// Search nodes the exact tight bound may take (deterministic). Enough for every instance of the
/// paper's suite and of the scaled suite up to 32 objects by far, and for every one of the first
/// 20 instances (seed 0) at 40 and 60 objects, density 6 and 8 (the most, 20,525 nodes, took
/// 0.77 billion instructions, about 0.6 s on a heavily loaded machine). A scene that needs more gets the bound proven so far: no
/// smaller feedback vertex set exists than the size being searched when the budget ran out.
pub const TIGHT_BOUND_SEARCH_NODES: u64 = 30_000;

/// Whether object `i` is away from its goal at the start (its goal pose, for a box: a box at its
/// goal position with another angle must move too).
pub(crate) fn off_goal(scene: &Scene, i: usize) -> bool {
    if scene.is_box(i) {
        !scene.at_goal_pose(i, scene.starts[i], scene.start_angles[i])
    } else {
        !same_position(scene.starts[i], scene.goals[i], TOL)
    }
}

/// Objects away from their goal at the start: the plain step bound.
pub fn off_goal_count(scene: &Scene) -> usize {
    (0..scene.len()).filter(|&i| off_goal(scene, i)).count()
}

/// The lower bounds of docs/MODEL.md, *Metrics and lower bounds*.
pub fn lower_bounds(scene: &Scene) -> LowerBounds {
    let steps = off_goal_count(scene);
    let relocation = (0..scene.len())
        .map(|i| (scene.goals[i] - scene.starts[i]).length())
        .sum();
    let fvs = feedback_vertex_bounds(&precedence_graph(scene), TIGHT_BOUND_SEARCH_NODES);
    let (extra, exact) = match event_set_bounds(scene, fvs.lower, EVENT_BOUND_SEARCH_NODES) {
        Some(events) => (events.lower.max(fvs.lower), events.exact),
        None => (fvs.lower, fvs.exact),
    };
    LowerBounds {
        steps,
        relocation,
        steps_tight: steps + extra,
        steps_tight_exact: exact,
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
    /// No feedback vertex set is smaller (what the search proved within its budget, or the
    /// exact minimum when `exact`).
    pub lower: usize,
    /// The smallest feedback vertex set found (sorted); minimum when `exact`.
    pub set: Vec<usize>,
    /// Whether the search finished, so that `lower == set.len()` is the minimum.
    pub exact: bool,
}

/// The most search nodes [`cycle_branch_bounds`] may take (each is slow on a large graph).
const LARGE_GRAPH_SEARCH_NODES: u64 = 3_000;

/// The search [`feedback_vertex_bounds`] uses for graphs of more than 128 nodes: branch and
/// bound over shortest cycles with a disjoint-cycle lower bound, giving up after `max_nodes`
/// search nodes: then the bounds are the greedy set found and the disjoint-cycle packing.
fn cycle_branch_bounds(graph: &[Vec<usize>], max_nodes: u64) -> FeedbackVertexBounds {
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
/// graph are ignored), found exactly by the search of [`feedback_vertex_bounds`] without a node
/// budget. Exponential in the worst case; fast at the sizes of the project's suites. Sorted.
pub fn min_feedback_vertex_set(graph: &[Vec<usize>]) -> Vec<usize> {
    feedback_vertex_bounds(graph, u64::MAX).set
}

/// Node sets of the bit-mask search of [`feedback_vertex_bounds`]: one bit per node.
type Mask = u128;

/// The most nodes [`feedback_vertex_bounds`] searches with bit masks; larger graphs get
/// [`cycle_branch_bounds`].
const MASK_NODES: usize = Mask::BITS as usize;

fn bit(v: usize) -> Mask {
    1 << v
}

/// The nodes of a mask, lowest first.
fn nodes(mut m: Mask) -> impl Iterator<Item = usize> {
    std::iter::from_fn(move || {
        (m != 0).then(|| {
            let v = m.trailing_zeros() as usize;
            m &= m - 1;
            v
        })
    })
}

/// A graph as bit masks, shrinking as the search decides nodes: a node taken into the set is
/// removed; a node kept out of it is bypassed (every edge into it joined to every edge out of it,
/// so that the cycles through it remain, shortened). Masks may hold nodes no longer `alive`.
#[derive(Clone)]
struct MaskGraph {
    out: Vec<Mask>,
    inn: Vec<Mask>,
    alive: Mask,
}

impl MaskGraph {
    fn new(graph: &[Vec<usize>]) -> Self {
        let n = graph.len();
        let mut out = vec![0; n];
        let mut inn = vec![0; n];
        for (v, adj) in graph.iter().enumerate() {
            for &w in adj.iter().filter(|&&w| w < n) {
                out[v] |= bit(w);
                inn[w] |= bit(v);
            }
        }
        let alive = if n == MASK_NODES {
            Mask::MAX
        } else {
            bit(n) - 1
        };
        MaskGraph { out, inn, alive }
    }

    fn out(&self, v: usize) -> Mask {
        self.out[v] & self.alive
    }

    fn inn(&self, v: usize) -> Mask {
        self.inn[v] & self.alive
    }

    /// `v` kept out of the set: its cycles now run through the edges that bypass it.
    fn bypass(&mut self, v: usize) {
        let o = self.out(v) & !bit(v);
        let i = self.inn(v) & !bit(v);
        for u in nodes(i) {
            self.out[u] |= o;
        }
        for w in nodes(o) {
            self.inn[w] |= i;
        }
        self.alive &= !bit(v);
    }

    /// The classic safe reductions, to a fixed point: a node with a loop is in every feedback
    /// vertex set (taken, returned); a node with no edge in or none out lies on no cycle
    /// (removed); a node with a single edge in (or out) lies only on cycles through that
    /// neighbour, which may stand in for it (bypassed).
    fn reduce(&mut self) -> Mask {
        let mut taken = 0;
        loop {
            let mut changed = false;
            for v in nodes(self.alive) {
                if self.alive & bit(v) == 0 {
                    continue;
                }
                let (o, i) = (self.out(v), self.inn(v));
                if o & bit(v) != 0 {
                    taken |= bit(v);
                    self.alive &= !bit(v);
                } else if o == 0 || i == 0 {
                    self.alive &= !bit(v);
                } else if o.count_ones() == 1 || i.count_ones() == 1 {
                    self.bypass(v);
                } else {
                    continue;
                }
                changed = true;
            }
            if !changed {
                return taken;
            }
        }
    }

    /// A shortest cycle among the nodes of `within` (a mask), or 0; none is shorter than
    /// `shortest` (the search stops at the first cycle of that length).
    fn shortest_cycle(&self, within: Mask, shortest: usize) -> Mask {
        let mut best = 0;
        let mut best_len = usize::MAX;
        let mut parent = [0u8; MASK_NODES];
        for s in nodes(within) {
            let mut seen = bit(s);
            let mut frontier = bit(s);
            let mut depth = 0;
            'bfs: while frontier != 0 && depth + 1 < best_len {
                depth += 1;
                let mut next = 0;
                for v in nodes(frontier) {
                    let o = self.out[v] & within;
                    if o & bit(s) != 0 {
                        let mut cycle = bit(v) | bit(s);
                        let mut u = v;
                        while u != s {
                            u = parent[u] as usize;
                            cycle |= bit(u);
                        }
                        best = cycle;
                        best_len = depth;
                        break 'bfs;
                    }
                    for x in nodes(o & !seen) {
                        parent[x] = v as u8;
                        seen |= bit(x);
                        next |= bit(x);
                    }
                }
                frontier = next;
            }
            if best_len <= shortest {
                break;
            }
        }
        best
    }

    /// A packing of vertex-disjoint cycles among `within`: two-cycles first (a greedy matching
    /// of the nodes joined both ways, `both`, fewest such neighbours first), then shortest
    /// cycles. The number of cycles, counted up to `enough` (it stops there).
    fn cycle_packing(&self, both: &[Mask], mut within: Mask, enough: usize) -> usize {
        let mut count = 0;
        while count < enough {
            let degree = |v: usize| (both[v] & within).count_ones();
            let Some(v) = nodes(within)
                .filter(|&v| both[v] & within != 0)
                .min_by_key(|&v| degree(v))
            else {
                break;
            };
            let w = nodes(both[v] & within)
                .min_by_key(|&w| degree(w))
                .unwrap_or(v);
            within &= !(bit(v) | bit(w));
            count += 1;
        }
        while count < enough {
            // No two-cycle is left.
            let c = self.shortest_cycle(within, 3);
            if c == 0 {
                break;
            }
            within &= !c;
            count += 1;
        }
        count
    }

    /// A lower bound on the feedback vertex set of the graph: a packing of vertex-disjoint
    /// subgraphs, each with a known minimum feedback vertex set. Nodes joined both ways form
    /// two-cycles; a set of `c` nodes all joined both ways needs `c - 1` of them. The greater of
    /// a packing of cycles and a packing of such cliques completed with cycles; once the bound
    /// exceeds `limit` it stops counting (the caller prunes).
    fn lower_bound(&self, limit: usize) -> usize {
        let alive = self.alive;
        let both: Vec<Mask> = (0..self.out.len())
            .map(|v| self.out[v] & self.inn[v] & alive)
            .collect();
        let mut free = alive;
        let mut cliques = 0;
        // The free node with the most free two-way neighbours starts a clique.
        while let Some(v) = nodes(free)
            .filter(|&v| both[v] & free != 0)
            .max_by_key(|&v| (both[v] & free).count_ones())
        {
            let mut clique = bit(v);
            let mut candidates = both[v] & free;
            while candidates != 0 {
                let w = nodes(candidates)
                    .max_by_key(|&w| (both[w] & candidates).count_ones())
                    .unwrap_or(0);
                clique |= bit(w);
                candidates &= both[w];
            }
            cliques += clique.count_ones() as usize - 1;
            free &= !clique;
        }
        let enough = limit.saturating_add(1);
        let mixed = cliques + self.cycle_packing(&both, free, enough.saturating_sub(cliques));
        if mixed >= enough {
            return mixed;
        }
        mixed.max(self.cycle_packing(&both, alive, enough))
    }

    /// The node to branch on: the most edges in times edges out, two-way neighbours first.
    fn branch_node(&self) -> usize {
        nodes(self.alive)
            .max_by_key(|&v| {
                let (o, i) = (self.out(v), self.inn(v));
                (
                    (o & i).count_ones(),
                    o.count_ones() * i.count_ones(),
                    usize::MAX - v,
                )
            })
            .unwrap_or(0)
    }

    /// A feedback vertex set by the reductions and, while cycles remain, the branch node taken.
    fn greedy(&self) -> Mask {
        let mut g = self.clone();
        let mut set = 0;
        loop {
            set |= g.reduce();
            if g.alive == 0 {
                return set;
            }
            let v = g.branch_node();
            set |= bit(v);
            g.alive &= !bit(v);
        }
    }
}

/// What one depth-bounded search of [`feedback_vertex_bounds`] found.
enum Decision {
    /// A feedback vertex set within the size asked.
    Found(Mask),
    /// None within the size asked.
    None,
    /// The node budget ran out.
    GaveUp,
}

/// Whether `g` has a feedback vertex set of at most `k` nodes: reduce, bound, and branch on one
/// node (in the set, or kept out of it and bypassed).
fn fvs_within(mut g: MaskGraph, k: usize, taken: Mask, budget: &mut u64) -> Decision {
    if *budget == 0 {
        return Decision::GaveUp;
    }
    *budget -= 1;
    let forced = g.reduce();
    let Some(k) = k.checked_sub(forced.count_ones() as usize) else {
        return Decision::None;
    };
    let taken = taken | forced;
    if g.alive == 0 {
        return Decision::Found(taken);
    }
    // A reduced non-empty graph has a cycle (every node has an edge in and one out).
    if k == 0 || g.lower_bound(k) > k {
        return Decision::None;
    }
    let v = g.branch_node();
    let mut with = g.clone();
    with.alive &= !bit(v);
    match fvs_within(with, k - 1, taken | bit(v), budget) {
        Decision::None => {}
        found => return found,
    }
    g.bypass(v);
    fvs_within(g, k, taken, budget)
}

/// The minimum feedback vertex set of a directed graph (adjacency lists; edges to nodes outside
/// the graph are ignored), or the best lower bound the search proves within `max_nodes` search
/// nodes, beside the smallest set found. It asks whether a set of `k` nodes exists
/// for `k` = a packing bound, then one more, and so on (branch and bound on one node at a time,
/// with loop, source, sink and single-edge reductions and a packing of disjoint cycles and
/// two-way cliques as the bound): every `k` refuted is proven, so when the budget runs out the
/// lower bound is the `k` being searched. Deterministic (the budget counts nodes, not time).
/// Graphs of more than 128 nodes get a plainer search (branching on the nodes of a shortest
/// cycle, bounded by a packing of disjoint cycles; when it gives up, the bound is that packing).
pub fn feedback_vertex_bounds(graph: &[Vec<usize>], max_nodes: u64) -> FeedbackVertexBounds {
    if graph.len() > MASK_NODES {
        return cycle_branch_bounds(graph, max_nodes.min(LARGE_GRAPH_SEARCH_NODES));
    }
    let g = MaskGraph::new(graph);
    let greedy = g.greedy();
    let mut root = g.clone();
    let forced = root.reduce();
    let mut k = forced.count_ones() as usize
        + if root.alive == 0 {
            0
        } else {
            root.lower_bound(usize::MAX).max(1)
        };
    let mut budget = max_nodes;
    let (lower, set, exact) = loop {
        if k >= greedy.count_ones() as usize {
            break (k, greedy, true);
        }
        match fvs_within(g.clone(), k, 0, &mut budget) {
            Decision::Found(set) => break (k, set, true),
            Decision::None => k += 1,
            Decision::GaveUp => break (k, greedy, false),
        }
    };
    FeedbackVertexBounds {
        lower,
        set: nodes(set).collect(),
        exact,
    }
}

/// Whether object `i` at pose `(p, a)` is in the way of the tunnel to pose `(to, ta)` for
/// object `j`, or of `j`'s shape there.
#[allow(clippy::too_many_arguments)]
fn in_way(
    scene: &Scene,
    i: usize,
    p: Point,
    a: f64,
    j: usize,
    to: Point,
    ta: f64,
    tol: f64,
) -> bool {
    scene.blocks_at(&scene.tunnel_at(j, to, ta), i, p, a, tol)
        || scene.overlap_at(i, p, a, j, to, ta, tol)
}

/// Object `i`'s start angle (0 for a disc).
#[inline]
pub(crate) fn start_angle(scene: &Scene, i: usize) -> f64 {
    scene.start_angles.get(i).copied().unwrap_or(0.0)
}

/// Object `i`'s goal angle (0 for a disc).
#[inline]
pub(crate) fn goal_angle(scene: &Scene, i: usize) -> f64 {
    scene.goal_angles.get(i).copied().unwrap_or(0.0)
}

/// The most objects the event bound (and the constructive planner's event graph) handles: one
/// bit per object.
pub const EVENT_OBJECTS: usize = 64;

/// Which fixed positions are in the way of which moves, for every pair of objects (scenes of at
/// most [`EVENT_OBJECTS`] objects): what the event graph of any set is made of, computed once
/// per scene (bit `i` of row `j`), with the predicates and tolerance of the precedence graph.
pub(crate) struct Conflicts {
    /// Objects away from their goal.
    pub(crate) off: Vec<bool>,
    /// `s_i` blocks `T(s_j)`.
    start_in_pick: Vec<u64>,
    /// `s_i` blocks `T(g_j)` or overlaps `g_j`.
    start_in_place: Vec<u64>,
    /// `g_i` blocks `T(s_j)`.
    goal_in_pick: Vec<u64>,
    /// `g_i` blocks `T(g_j)` or overlaps `g_j`.
    goal_in_place: Vec<u64>,
}

impl Conflicts {
    /// The conflicts of `scene` (at most [`EVENT_OBJECTS`] objects).
    pub(crate) fn new(scene: &Scene) -> Conflicts {
        let n = scene.len();
        debug_assert!(n <= EVENT_OBJECTS);
        let mut c = Conflicts {
            off: (0..n).map(|i| off_goal(scene, i)).collect(),
            start_in_pick: vec![0; n],
            start_in_place: vec![0; n],
            goal_in_pick: vec![0; n],
            goal_in_place: vec![0; n],
        };
        for j in 0..n {
            let pick = scene.tunnel_at(j, scene.starts[j], start_angle(scene, j));
            let (gj, gaj) = (scene.goals[j], goal_angle(scene, j));
            for i in (0..n).filter(|&i| i != j) {
                let (s, sa) = (scene.starts[i], start_angle(scene, i));
                let (g, ga) = (scene.goals[i], goal_angle(scene, i));
                let bit = 1u64 << i;
                if scene.blocks_at(&pick, i, s, sa, TOL) {
                    c.start_in_pick[j] |= bit;
                }
                if in_way(scene, i, s, sa, j, gj, gaj, TOL) {
                    c.start_in_place[j] |= bit;
                }
                if scene.blocks_at(&pick, i, g, ga, TOL) {
                    c.goal_in_pick[j] |= bit;
                }
                if in_way(scene, i, g, ga, j, gj, gaj, TOL) {
                    c.goal_in_place[j] |= bit;
                }
            }
        }
        c
    }

    /// The objects whose starts and whose goals (two bit sets) are in the way of a move of
    /// object `j` that `leaves` its start (the picking tunnel there) and that `takes` its goal
    /// (the placing tunnel and the disc there); buffers are nobody's way.
    pub(crate) fn in_the_way(&self, j: usize, leaves: bool, takes: bool) -> (u64, u64) {
        let (mut starts, mut goals) = (0, 0);
        if leaves {
            starts |= self.start_in_pick[j];
            goals |= self.goal_in_pick[j];
        }
        if takes {
            starts |= self.start_in_place[j];
            goals |= self.goal_in_place[j];
        }
        (starts, goals)
    }

    /// The event graph of the set `twice` as bit sets over event slots: slot `2 i` is object
    /// `i`'s first move (its only move when it moves once), slot `2 i + 1` its last move when
    /// it is in `twice`. `Err(i)`: object `i` never moves (it starts at its goal and is not in
    /// `twice`) but is in the way of an event.
    fn event_bits(&self, twice: u64) -> Result<EventBits, usize> {
        let n = self.off.len();
        let moves = |i: usize| twice >> i & 1 == 1 || self.off[i];
        let mut g = EventBits {
            alive: 0,
            out: vec![0; 2 * n],
        };
        for i in 0..n {
            if twice >> i & 1 == 1 {
                g.alive |= 3 << (2 * i);
                g.out[2 * i] |= 1 << (2 * i + 1);
            } else if self.off[i] {
                g.alive |= 1 << (2 * i);
            }
        }
        for j in (0..n).filter(|&j| moves(j)) {
            // (slot, whether it leaves the start, whether it takes the goal)
            let events: &[(usize, bool, bool)] = if twice >> j & 1 == 1 {
                &[(2 * j, true, false), (2 * j + 1, false, true)]
            } else {
                &[(2 * j, true, true)]
            };
            for &(x, leaves, takes) in events {
                let (starts, goals) = self.in_the_way(j, leaves, takes);
                for i in nodes(Mask::from(starts)) {
                    if !moves(i) {
                        return Err(i);
                    }
                    g.out[2 * i] |= 1 << x;
                }
                for i in nodes(Mask::from(goals)).filter(|&i| moves(i)) {
                    let last = if twice >> i & 1 == 1 {
                        2 * i + 1
                    } else {
                        2 * i
                    };
                    g.out[x] |= 1 << last;
                }
            }
        }
        Ok(g)
    }
}

/// An event graph over slots (see [`Conflicts::event_bits`]): the slots in use and each slot's
/// successors.
struct EventBits {
    alive: u128,
    out: Vec<u128>,
}

impl EventBits {
    /// A cycle among the slots of `alive` (a subset of the graph's) through a slot of `sources`:
    /// of the shortest cycles through each source (found breadth-first on bit sets), one with
    /// the fewest sources on it, then the fewest slots; as a slot set, `None` when there is none.
    fn cycle(&self, alive: u128, sources: u128) -> Option<u128> {
        let mut best: Option<(u32, usize, u128)> = None;
        let mut parent = [0u8; MASK_NODES];
        for s in nodes(alive & sources) {
            let mut seen = 1u128 << s;
            let mut frontier = seen;
            let mut depth = 0;
            'bfs: while frontier != 0 && best.is_none_or(|b| depth < b.1) {
                depth += 1;
                let mut next = 0;
                for v in nodes(frontier) {
                    let o = self.out[v] & alive;
                    if o >> s & 1 == 1 {
                        let mut cycle = 1u128 << v | 1 << s;
                        let mut u = v;
                        while u != s {
                            u = usize::from(parent[u]);
                            cycle |= 1 << u;
                        }
                        let key = ((cycle & sources).count_ones(), depth, cycle);
                        if best.is_none_or(|b| (key.0, key.1) < (b.0, b.1)) {
                            best = Some(key);
                        }
                        break 'bfs;
                    }
                    for x in nodes(o & !seen) {
                        parent[x] = v as u8;
                        seen |= 1 << x;
                        next |= 1 << x;
                    }
                }
                frontier = next;
            }
            if best.is_some_and(|b| b.0 <= 1 && b.1 <= 2) {
                break;
            }
        }
        best.map(|b| b.2)
    }

    /// Whether the slots of `alive` induce a cycle: the slots with no successor among them are
    /// peeled off until none is left (acyclic) or every one left has one (a cycle).
    fn has_cycle(&self, mut alive: u128) -> bool {
        loop {
            let sinks = nodes(alive).fold(0, |acc, v| {
                if self.out[v] & alive == 0 {
                    acc | 1 << v
                } else {
                    acc
                }
            });
            if sinks == 0 {
                return alive != 0;
            }
            alive &= !sinks;
        }
    }
}

/// What [`event_set_bounds`] found.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct EventSetBounds {
    /// No set of objects moving twice or more costs less (the moves beyond one it adds: one
    /// per object away from its goal, two per object at it): what the search proved within its
    /// budget, or the exact minimum when `exact`.
    pub lower: usize,
    /// A cheapest set found (sorted object indices) when `exact`.
    pub set: Option<Vec<usize>>,
    /// Whether the search finished.
    pub exact: bool,
    /// Search nodes used.
    pub nodes: u64,
}

/// Search nodes the event bound may take (deterministic): see [`event_set_bounds`].
pub const EVENT_BOUND_SEARCH_NODES: u64 = 20_000;

/// The event bound of docs/MODEL.md, *Metrics and lower bounds*. In any valid plan, let `F` be
/// the objects that move twice or more; give each object its first move (leaving its start) and
/// its last (taking its goal), one event for an object that moves once. Whatever stands at a
/// start until that object's first move, and at a goal from that object's last move on, so the
/// plan orders its events along every edge of the *event graph* of `F` (an object's start in
/// the way of an event: its first move comes before; its goal in the way: the event comes
/// before its last move), which is therefore acyclic; and an object that never moves is in the
/// way of no event. Such a plan has at least `steps` (objects away from their goal) plus
/// `cost(F)` moves, `cost` counting one per member away from its goal and two per member at it.
/// This returns the least `cost(F)` over the sets `F` with an acyclic event graph, or a lower
/// bound on it: iterative deepening on the cost from `from` (which must not exceed it; the
/// feedback vertex set bound does not), each level a branch and bound that branches on the
/// once-moving objects of a shortest cycle and prunes by a packing of cycles with disjoint
/// such objects, until a set is found or `max_nodes` search nodes are used (then the cost being
/// searched is proven). `None` for scenes of more than [`EVENT_OBJECTS`] objects.
pub fn event_set_bounds(scene: &Scene, from: usize, max_nodes: u64) -> Option<EventSetBounds> {
    if scene.len() > EVENT_OBJECTS {
        return None;
    }
    let found = Conflicts::new(scene).cheapest_set(from, max_nodes, &|| false);
    Some(EventSetBounds {
        lower: found.lower,
        set: found.set.map(|set| nodes(Mask::from(set)).collect()),
        exact: found.exact,
        nodes: found.nodes,
    })
}

/// What [`Conflicts::cheapest_set`] found: [`EventSetBounds`] with the set as a bit set.
pub(crate) struct CheapestSet {
    pub(crate) lower: usize,
    pub(crate) set: Option<u64>,
    pub(crate) exact: bool,
    pub(crate) nodes: u64,
}

impl Conflicts {
    /// The search of [`event_set_bounds`] on these conflicts, also giving up (as when the nodes
    /// run out) once `stop` says so (asked every [`STOP_EVERY`] nodes): planners search with
    /// their deadline.
    pub(crate) fn cheapest_set(
        &self,
        from: usize,
        max_nodes: u64,
        stop: &dyn Fn() -> bool,
    ) -> CheapestSet {
        let mut search = EventSearch {
            c: self,
            nodes: 0,
            max_nodes,
            gave_up: false,
            stop,
        };
        let most: usize = (0..self.off.len()).map(|i| search.cost_of(i)).sum();
        let mut k = from;
        // Past `most` no set works, not even all objects: no plan exists; the bound stays valid.
        let (set, exact) = loop {
            if k > most {
                break (None, true);
            }
            if let Some(set) = search.within(0, 0, k) {
                break (Some(set), true);
            }
            if search.gave_up {
                break (None, false);
            }
            k += 1;
        };
        CheapestSet {
            lower: k,
            set,
            exact,
            nodes: search.nodes,
        }
    }
}

/// The branch and bound of [`event_set_bounds`].
struct EventSearch<'a> {
    c: &'a Conflicts,
    nodes: u64,
    max_nodes: u64,
    gave_up: bool,
    stop: &'a dyn Fn() -> bool,
}

/// Search nodes between two questions to the `stop` of [`Conflicts::cheapest_set`].
const STOP_EVERY: u64 = 64;

impl EventSearch<'_> {
    /// What object `i` adds to a plan's moves by moving twice or more.
    fn cost_of(&self, i: usize) -> usize {
        if self.c.off[i] { 1 } else { 2 }
    }

    fn cost(&self, set: u64) -> usize {
        nodes(Mask::from(set)).map(|i| self.cost_of(i)).sum()
    }

    /// Cycles of `g` whose candidate objects (once-moving, not `excluded`) are disjoint, found
    /// shortest first: each needs a member of its own. `None` when one has no candidate (no
    /// superset of the set avoiding `excluded` works); else their number and the candidates of
    /// the first.
    fn packing(g: &EventBits, excluded: u64) -> Option<(usize, SmallVec<[usize; 8]>)> {
        // The slots of candidates: once-moving objects (first slot only) not excluded.
        let mut sources = 0u128;
        for o in nodes(Mask::from(!excluded)).take_while(|&o| 2 * o < g.out.len()) {
            if g.alive >> (2 * o) & 3 == 1 {
                sources |= 1 << (2 * o);
            }
        }
        // A cycle through no candidate stays in every superset.
        if g.has_cycle(g.alive & !sources) {
            return None;
        }
        let mut alive = g.alive;
        let mut count = 0;
        let mut first = SmallVec::new();
        while let Some(cycle) = g.cycle(alive, sources) {
            let cands = cycle & sources;
            if cands == 0 {
                return None;
            }
            alive &= !cands;
            if count == 0 {
                first = nodes(cands).map(|x| x / 2).collect();
            }
            count += 1;
        }
        Some((count, first))
    }

    /// A set of cost at most `k` that contains `inside` and avoids `excluded`, with an acyclic
    /// event graph; `None` when there is none or the budget ran out (`gave_up`).
    fn within(&mut self, mut inside: u64, excluded: u64, k: usize) -> Option<u64> {
        if self.nodes >= self.max_nodes || (self.nodes % STOP_EVERY == 0 && (self.stop)()) {
            self.gave_up = true;
            return None;
        }
        self.nodes += 1;
        let g = loop {
            match self.c.event_bits(inside) {
                Ok(g) => break g,
                // An object that never moves is in the way: it must move.
                Err(i) if (inside | excluded) >> i & 1 == 0 => inside |= 1 << i,
                Err(_) => return None,
            }
        };
        let base = self.cost(inside);
        if base > k {
            return None;
        }
        let (need, cands) = Self::packing(&g, excluded)?;
        if need == 0 {
            return Some(inside);
        }
        if base + need > k {
            return None;
        }
        // One of the first cycle's candidates moves twice: each in turn, the ones before it
        // excluded.
        let mut excluded = excluded;
        for o in cands {
            if let Some(set) = self.within(inside | 1 << o, excluded, k) {
                return Some(set);
            }
            if self.gave_up {
                return None;
            }
            excluded |= 1 << o;
        }
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tight_bound_search_is_bounded_and_says_so() {
        // Scaled suite, 60 objects, density 6, instance 19: the search needs 20,525 nodes to
        // prove the minimum, 28 (the root packing proves 22).
        let scene = crate::generate::try_instance(
            &crate::generate::SuiteParams::scaled_density(60, 6.0),
            60,
            0,
            19,
        )
        .expect("the suite generates");
        let g = precedence_graph(&scene);
        let full = feedback_vertex_bounds(&g, TIGHT_BOUND_SEARCH_NODES);
        assert!(full.exact);
        assert_eq!((full.lower, full.set.len()), (28, 28));
        let root = feedback_vertex_bounds(&g, 0);
        let cut = feedback_vertex_bounds(&g, 2_000);
        assert!(!root.exact && !cut.exact);
        // The cut search proves more than the root bound, never more than the minimum.
        assert!(root.lower < cut.lower && cut.lower < 28, "{root:?} {cut:?}");
        assert!(cut.set.len() >= 28);
        // The complete digraph: every two nodes are joined both ways, and a clique of `c` such
        // nodes needs `c - 1` of them, proven without a search node.
        let k: Vec<Vec<usize>> = (0..12)
            .map(|v| (0..12).filter(|&w| w != v).collect())
            .collect();
        let clique = feedback_vertex_bounds(&k, 0);
        assert!(clique.exact);
        assert_eq!((clique.lower, clique.set.len()), (11, 11));
    }

    #[test]
    fn graphs_beyond_the_masks_get_the_plainer_search() {
        // 130 nodes in 65 two-cycles: 65 nodes, proven by the packing.
        let g: Vec<Vec<usize>> = (0..130).map(|v| vec![v ^ 1]).collect();
        let b = feedback_vertex_bounds(&g, TIGHT_BOUND_SEARCH_NODES);
        assert!(b.exact);
        assert_eq!((b.lower, b.set.len()), (65, 65));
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
