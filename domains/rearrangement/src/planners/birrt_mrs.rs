//! `birrt-mrs`: the BiRRT(mRS) baseline of the paper's Table I, as the paper's authors
//! implemented it (docs/MODEL.md, *The planners*).
//!
//! **mRS**, the local planner, is a strictly monotone order search: [`mono`]`(X, Y)` is a
//! depth-first search from `X` toward `Y` in which every object that differs moves once, straight
//! from `X_o` to `Y_o`, children in object order; nothing ever goes to an intermediate place.
//! The authors' `mRS_RSC(A, B)` searches in reverse time: it is `reverse(MONO(B, A))`
//! ([`mrs_rsc`]). Their search keeps no memo; this one remembers the sets of moved objects from
//! which the search failed, which returns the same plan (a failure depends only on that set)
//! in at most `2^n` instead of `n!` nodes.
//!
//! **The tree** (the authors' "BiRRT" never grows its goal tree, so it is a one-tree RRT from the
//! start in which each new node tries one full monotone connection to the goal):
//!
//! ```text
//! T := [start]
//! loop:
//!   q := SAMPLE()                    # per object: lattice + Gauss, redrawn inside the floor
//!   if sum_i |q_i - goal_i|^2 < 50: q := goal
//!   if two discs of q overlap: continue
//!   near := node of T minimising sum_i |q_i - near_i|^2 (the older node on a tie)
//!   if MONO(near, q) fails: continue
//!   add q to T (parent near, edge MONO(near, q))
//!   if mRS_RSC(q, goal) = reverse(MONO(goal, q)) succeeds: plan := path start -> q, then it
//! ```
//!
//! Every edge moves every object that differs; samples differ in all objects, so plans have at
//! least `2 n` moves unless a sample snaps onto the goal while the start is the nearest node.
//! The budget: `iterations` counts samples drawn; the tree holds at most [`NODE_CAP`] nodes.

use std::collections::HashSet;

use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::SeedableRng;
use smallvec::SmallVec;

use crate::geometry::{BUFFER_TOL, Point, discs_overlap};
use crate::plan::Action;
use crate::planner::{PlanFailure, PlanOptions, PlanStats, Planned, Planner};
use crate::planners::baselines::{Clock, Conflicts, Mask, Stop, admit, draw, drawable};
use crate::scene::Scene;

/// Most nodes the tree may hold (each holds one arrangement: about 150 MB at 8 objects).
pub const NODE_CAP: usize = 1_000_000;

/// Squared distance below which a sample snaps onto the goal (summed over objects, absolute
/// units on every floor).
pub const GOAL_SNAP: f64 = 50.0;

/// The order in which a monotone search moves objects (object indices).
pub type Order = SmallVec<[u8; 16]>;

/// Sets of moved objects from which the monotone search failed.
pub struct Memo {
    small: Vec<u64>,
    large: HashSet<Mask>,
}

impl Memo {
    /// An empty memo.
    pub fn new() -> Memo {
        Memo {
            small: Vec::new(),
            large: HashSet::new(),
        }
    }

    fn reset(&mut self, n: usize) {
        if n <= 16 {
            self.small.clear();
            self.small.resize((1usize << n).div_ceil(64), 0);
        } else {
            self.large.clear();
        }
    }

    #[inline]
    fn failed(&self, n: usize, m: Mask) -> bool {
        if n <= 16 {
            self.small[(m >> 6) as usize] >> (m & 63) & 1 == 1
        } else {
            self.large.contains(&m)
        }
    }

    #[inline]
    fn insert(&mut self, n: usize, m: Mask) {
        if n <= 16 {
            self.small[(m >> 6) as usize] |= 1 << (m & 63);
        } else {
            self.large.insert(m);
        }
    }
}

impl Default for Memo {
    fn default() -> Self {
        Memo::new()
    }
}

/// `MONO(X, Y)` on the conflicts of moving `X` to `Y`: the objects that differ, in the order
/// they move, or `None`. With `X == Y` the authors' first level still moves one object onto its
/// own place (a no-op whose tunnel must be clear): it succeeds, with no moves, when some object
/// may do so (or there is none).
pub fn mono(c: &Conflicts, memo: &mut Memo, clock: &mut Clock) -> Result<Option<Order>, Stop> {
    let n = c.from.len();
    if c.same == c.all {
        let ok = n == 0 || (0..n).any(|o| c.can_move(o, c.all));
        return Ok(ok.then(Order::new));
    }
    memo.reset(n);
    let mut order = Order::new();
    Ok(dfs(c, c.same, &mut order, memo, clock)?.then_some(order))
}

fn dfs(
    c: &Conflicts,
    moved: Mask,
    order: &mut Order,
    memo: &mut Memo,
    clock: &mut Clock,
) -> Result<bool, Stop> {
    clock.tick()?;
    let n = c.from.len();
    let mut rest = c.all & !moved;
    while rest != 0 {
        let j = rest.trailing_zeros() as usize;
        rest &= rest - 1;
        if !c.can_move(j, moved) {
            continue;
        }
        let next = moved | 1 << j;
        order.push(j as u8);
        if next == c.all {
            return Ok(true);
        }
        if !memo.failed(n, next) {
            if dfs(c, next, order, memo, clock)? {
                return Ok(true);
            }
            memo.insert(n, next);
        }
        order.pop();
    }
    Ok(false)
}

/// The authors' `mRS_RSC(A, B)`: `reverse(MONO(B, A))`, the order in which objects move from `a`
/// to `b`.
pub fn mrs_rsc(
    scene: &Scene,
    a: &[Point],
    b: &[Point],
    memo: &mut Memo,
    clock: &mut Clock,
) -> Result<Option<Order>, Stop> {
    let c = Conflicts::new(scene, b, a);
    Ok(mono(&c, memo, clock)?.map(|mut o| {
        o.reverse();
        o
    }))
}

/// The tree: arrangements stored flat (`n` points per node), each node's parent and the order of
/// its edge from the parent.
struct Tree {
    n: usize,
    pos: Vec<Point>,
    parent: Vec<u32>,
    edge: Vec<(u32, u8)>,
    orders: Vec<u8>,
}

impl Tree {
    fn len(&self) -> usize {
        self.parent.len()
    }

    fn node(&self, k: usize) -> &[Point] {
        &self.pos[k * self.n..(k + 1) * self.n]
    }

    fn push(&mut self, q: &[Point], parent: usize, order: &[u8]) {
        self.pos.extend_from_slice(q);
        self.parent.push(parent as u32);
        self.edge
            .push((self.orders.len() as u32, order.len() as u8));
        self.orders.extend_from_slice(order);
    }

    /// The node nearest to `q` (squared distance summed over objects; the older on a tie).
    fn nearest(&self, q: &[Point], clock: &mut Clock) -> Result<usize, Stop> {
        let mut best = (f64::INFINITY, 0);
        for (k, node) in self.pos.chunks_exact(self.n.max(1)).enumerate() {
            if k % 4096 == 4095 {
                clock.check()?;
            }
            let d: f64 = node
                .iter()
                .zip(q)
                .map(|(a, b)| (*a - *b).length_squared())
                .sum();
            if d < best.0 {
                best = (d, k);
            }
        }
        Ok(best.1)
    }
}

/// A plan of the tree search and its shape.
pub(crate) struct Found {
    /// The actions, in order.
    pub actions: Vec<Action>,
    /// Moves per edge along the path, the goal connection last (read by the tests).
    #[cfg_attr(not(test), allow(dead_code))]
    pub edges: Vec<usize>,
    /// Samples drawn.
    pub samples: u64,
    /// Monotone searches run.
    pub searches: u64,
}

/// The tree search of the module documentation.
pub(crate) fn search(
    scene: &Scene,
    options: &PlanOptions,
    seed: u64,
    clock: &mut Clock,
) -> Result<Found, PlanFailure> {
    let n = scene.len();
    let goal: &[Point] = &scene.goals;
    let mut tree = Tree {
        n,
        pos: Vec::new(),
        parent: Vec::new(),
        edge: Vec::new(),
        orders: Vec::new(),
    };
    tree.push(&scene.starts, 0, &[]);
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut memo = Memo::new();
    let (mut samples, mut searches) = (0u64, 0u64);
    let mut q: SmallVec<[Point; 8]> = SmallVec::from_elem(Point::ZERO, n);
    let work =
        |samples: u64, tree: &Tree| format!("{samples} samples drawn, {} tree nodes", tree.len());
    let fail = |s: Stop, samples: u64, tree: &Tree| s.failure(NODE_CAP, &work(samples, tree));
    loop {
        if options.iterations.is_some_and(|limit| samples >= limit) {
            return Err(PlanFailure::Budget(format!(
                "iteration budget used up: {}",
                work(samples, &tree)
            )));
        }
        clock.check().map_err(|s| fail(s, samples, &tree))?;
        for (i, qi) in q.iter_mut().enumerate() {
            *qi = draw(scene, i, &mut rng, clock).map_err(|s| fail(s, samples, &tree))?;
        }
        samples += 1;
        let to_goal: f64 = q
            .iter()
            .zip(goal)
            .map(|(a, b)| (*a - *b).length_squared())
            .sum();
        if to_goal < GOAL_SNAP {
            q.copy_from_slice(goal);
        } else if overlapping(scene, &q) {
            // MONO would reject it: the object placed second finds the first in its tunnel.
            continue;
        }
        let near = tree
            .nearest(&q, clock)
            .map_err(|s| fail(s, samples, &tree))?;
        searches += 1;
        let c = Conflicts::new(scene, tree.node(near), &q);
        let Some(order) = mono(&c, &mut memo, clock).map_err(|s| fail(s, samples, &tree))? else {
            continue;
        };
        if tree.len() >= NODE_CAP {
            return Err(fail(Stop::Nodes, samples, &tree));
        }
        tree.push(&q, near, &order);
        searches += 1;
        let connect =
            mrs_rsc(scene, &q, goal, &mut memo, clock).map_err(|s| fail(s, samples, &tree))?;
        if let Some(last) = connect {
            return Ok(path(scene, &tree, &last, samples, searches));
        }
    }
}

/// Whether two discs of the drawn arrangement `q` overlap (planner margin).
fn overlapping(scene: &Scene, q: &[Point]) -> bool {
    (0..q.len()).any(|i| {
        (0..i).any(|j| discs_overlap(q[i], scene.radii[i], q[j], scene.radii[j], BUFFER_TOL))
    })
}

/// The plan along the tree path from the start to the newest node, then the goal connection.
fn path(scene: &Scene, tree: &Tree, last: &[u8], samples: u64, searches: u64) -> Found {
    let mut nodes = vec![tree.len() - 1];
    while let Some(&k) = nodes.last() {
        if k == 0 {
            break;
        }
        nodes.push(tree.parent[k] as usize);
    }
    nodes.reverse();
    let mut actions = Vec::new();
    let mut edges = Vec::new();
    let mut moves = |from: &[Point], to: &[Point], order: &[u8], actions: &mut Vec<Action>| {
        for &o in order {
            let o = o as usize;
            actions.push(Action::new(o, from[o], to[o]));
        }
        edges.push(order.len());
    };
    for w in nodes.windows(2) {
        let (start, len) = tree.edge[w[1]];
        let order = &tree.orders[start as usize..start as usize + len as usize];
        moves(tree.node(w[0]), tree.node(w[1]), order, &mut actions);
    }
    moves(tree.node(tree.len() - 1), &scene.goals, last, &mut actions);
    Found {
        actions,
        edges,
        samples,
        searches,
    }
}

/// BiRRT(mRS) as a [`Planner`].
#[derive(Debug, Clone, Copy, Default)]
pub struct BirrtMrs;

impl Planner for BirrtMrs {
    fn name(&self) -> &str {
        "birrt-mrs"
    }

    fn refuses(&self, scene: &Scene) -> Option<String> {
        crate::planners::baselines::refuse_boxes(scene, self.name())
    }

    fn plan(
        &self,
        scene: &Scene,
        options: &PlanOptions,
        seed: u64,
    ) -> Result<Planned, PlanFailure> {
        admit(scene, options, self.name())?;
        let mut clock = Clock::new(options);
        if scene.starts == scene.goals {
            return Ok(Planned {
                actions: Vec::new(),
                stats: PlanStats {
                    elapsed: clock.elapsed(),
                    ..PlanStats::default()
                },
            });
        }
        if !drawable(scene) {
            return Err(PlanFailure::Unsupported(
                "the floor is too small to draw a sample for some object".into(),
            ));
        }
        let found = search(scene, options, seed, &mut clock)?;
        Ok(Planned {
            actions: found.actions,
            stats: PlanStats {
                iterations: found.samples,
                searches: found.searches,
                critical_iterations: found.samples,
                elapsed: clock.elapsed(),
                optimality: None,
            },
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::generate::paper_instance;
    use crate::test_scenes::{MONOTONE, NESTED_SWAP, SWAP, authors_floor, paper_floor};
    use crate::validate::validate;

    /// Plans with seeds `0..seeds`; every plan is validated. Returns the step counts.
    fn steps(scene: &Scene, seeds: u64) -> Vec<usize> {
        (0..seeds)
            .map(|seed| {
                let p = BirrtMrs
                    .plan(scene, &PlanOptions::iterations(20_000), seed)
                    .unwrap_or_else(|e| panic!("seed {seed}: {e}"));
                let m = validate(scene, &p.actions)
                    .unwrap_or_else(|v| panic!("seed {seed}: invalid plan: {v:?}"));
                m.steps
            })
            .collect()
    }

    #[test]
    fn mrs_searches_in_reverse_time() {
        let scene = authors_floor(MONOTONE);
        let options = PlanOptions::iterations(1);
        let mut clock = Clock::new(&options);
        let mut memo = Memo::new();
        let c = Conflicts::new(&scene, &scene.starts, &scene.goals);
        let forward = mono(&c, &mut memo, &mut clock).unwrap();
        assert_eq!(
            forward.as_deref(),
            Some(&[0u8, 1][..]),
            "MONO(start, goal) = [r, g]"
        );
        let rsc = mrs_rsc(&scene, &scene.starts, &scene.goals, &mut memo, &mut clock).unwrap();
        assert_eq!(
            rsc.as_deref(),
            Some(&[1u8, 0][..]),
            "mRS_RSC(start, goal) = [g, r]"
        );
    }

    #[test]
    fn mono_fails_on_the_swap_and_succeeds_through_a_free_arrangement() {
        let scene = paper_floor(SWAP);
        let options = PlanOptions::iterations(1);
        let mut clock = Clock::new(&options);
        let mut memo = Memo::new();
        let c = Conflicts::new(&scene, &scene.starts, &scene.goals);
        assert_eq!(mono(&c, &mut memo, &mut clock).unwrap(), None);
        // Through the front corners: a to (2, 2) first (b stays clear of its tunnels), then b.
        let mid = [Point::new(2.0, 2.0), Point::new(18.0, 2.0)];
        let c = Conflicts::new(&scene, &scene.starts, &mid);
        assert!(mono(&c, &mut memo, &mut clock).unwrap().is_some());
        // Equal arrangements: no moves (the authors' no-op first level).
        let c = Conflicts::new(&scene, &scene.goals, &scene.goals);
        assert_eq!(mono(&c, &mut memo, &mut clock).unwrap(), Some(Order::new()));
    }

    #[test]
    fn swap_takes_an_even_number_of_moves_never_three() {
        let s = steps(&paper_floor(SWAP), 20);
        assert!(s.iter().all(|&k| k >= 4 && k % 2 == 0), "{s:?}");
        assert!(s.contains(&4), "{s:?}");
    }

    #[test]
    fn nested_swap_takes_four_moves_or_more() {
        let s = steps(&authors_floor(NESTED_SWAP), 20);
        assert!(s.iter().all(|&k| k >= 4 && k % 2 == 0), "{s:?}");
        assert!(s.contains(&4), "{s:?}");
    }

    #[test]
    fn monotone_takes_four_moves_unless_the_first_sample_snaps() {
        let scene = authors_floor(MONOTONE);
        for seed in 0..20 {
            let options = PlanOptions::iterations(20_000);
            let found = search(&scene, &options, seed, &mut Clock::new(&options)).unwrap();
            validate(&scene, &found.actions).unwrap();
            let snapped = found.edges == [2, 0];
            assert!(
                snapped || found.actions.len() >= 4,
                "seed {seed}: {:?}",
                found.edges
            );
        }
    }

    /// Every edge moves every object that differs: `n` per tree edge, `n` or none (a sample
    /// snapped onto the goal) for the connection; so at least `2 n` unless the first extension
    /// snapped onto the goal.
    #[test]
    fn plans_have_at_least_two_n_moves_unless_a_sample_snaps_from_the_start() {
        let mut unsnapped = 0;
        for i in 0..6 {
            let scene = paper_instance(4, 0, i);
            let n = scene.len();
            for seed in 0..4 {
                let options = PlanOptions::iterations(50_000);
                let found = search(&scene, &options, seed, &mut Clock::new(&options))
                    .unwrap_or_else(|e| panic!("paper_instance(4, 0, {i}), seed {seed}: {e}"));
                validate(&scene, &found.actions).unwrap();
                let (last, tree) = found.edges.split_last().unwrap();
                assert!(tree.iter().all(|&k| k == n), "{:?}", found.edges);
                assert!(*last == n || *last == 0, "{:?}", found.edges);
                assert_eq!(found.edges.iter().sum::<usize>(), found.actions.len());
                if found.edges != [n, 0] {
                    unsnapped += 1;
                    assert!(found.actions.len() >= 2 * n, "{:?}", found.edges);
                }
            }
        }
        assert!(unsnapped > 0);
    }

    #[test]
    fn budgets_end_the_search() {
        // The swap with one sample: not enough.
        let scene = paper_floor(SWAP);
        match BirrtMrs.plan(&scene, &PlanOptions::iterations(1), 0) {
            Err(PlanFailure::Budget(reason)) => {
                assert!(reason.contains("1 samples drawn"), "{reason}")
            }
            other => panic!("{other:?}"),
        }
        let cancel = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(true));
        let options = PlanOptions {
            cancel: Some(cancel),
            ..PlanOptions::iterations(1_000_000)
        };
        match BirrtMrs.plan(&scene, &options, 0) {
            Err(PlanFailure::Budget(reason)) => assert!(reason.contains("cancelled"), "{reason}"),
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn same_seed_same_plan() {
        let scene = paper_instance(5, 0, 3);
        let a = BirrtMrs
            .plan(&scene, &PlanOptions::iterations(20_000), 9)
            .unwrap();
        let b = BirrtMrs
            .plan(&scene, &PlanOptions::iterations(20_000), 9)
            .unwrap();
        assert_eq!(a.actions, b.actions);
        assert_eq!(a.stats.iterations, b.stats.iterations);
    }
}
