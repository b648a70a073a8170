//! `perts-cirs`: the PERTS(CIRS) baseline of the paper's Table I, as the paper's authors
//! implemented it (docs/MODEL.md, *The planners*).
//!
//! **CIRS** from an arrangement `S` is a forward depth-first search in object order: an object
//! not at its goal moves straight to its goal when no other object, where it stands, blocks its
//! two tunnels (objects not yet moved stand at `S`, the others at their goals). No memo: equal
//! arrangements reached in different orders are all explored, and every node stays in the tree.
//!
//! **The perturbation search**:
//!
//! ```text
//! tree := CIRS(start), rooted at the start
//! loop until a goal node exists:
//!   L := a uniformly random leaf of the whole tree
//!   o := a uniformly random object (any, also one at its goal) whose picking tunnel is clear
//!   b := a drawn position (lattice + Gauss, inside the floor) whose placing tunnel is clear,
//!        else choose o again
//!   hang the node "o at b" under L, and CIRS from it under that node
//! plan := every move on the path from the root to the goal node
//! ```
//!
//! Each tree edge is one move, so plans keep the CIRS moves of dead-end branches and the
//! perturbations that take objects off their goals. Some instances make it loop for ever (an
//! object whose goal lies in front of the home, inside every other tunnel, is put back first by
//! every CIRS): the budget ends those. `iterations` counts perturbation rounds; the tree holds at
//! most [`NODE_CAP`] nodes.

use std::collections::HashMap;

use rand::RngExt;
use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::SeedableRng;
use smallvec::SmallVec;

use crate::geometry::{BUFFER_TOL, Point, TOL, discs_overlap};
use crate::plan::Action;
use crate::planner::{PlanFailure, PlanOptions, PlanStats, Planned, Planner};
use crate::planners::baselines::{
    Clock, Conflicts, Mask, Stop, admit, draw, drawable, fixed, full_mask,
};
use crate::scene::Scene;

/// Most nodes the tree may hold (about 30 bytes each).
pub const NODE_CAP: usize = 5_000_000;

/// Draws of an object and a position within one perturbation round before the round is given
/// up (the authors retry without end; only a scene in which no object can go anywhere reaches
/// it).
pub const PERTURB_TRIES: u32 = 1_000_000;

/// Marks the root (it moves no object) and nodes that are not leaves.
const NONE: u32 = u32::MAX;

/// Depth interval of the stored arrangements that bound the walk of [`Tree::arrangement`].
const SNAPSHOT_EVERY: u32 = 64;

/// The tree, one entry per node: parent, moved object and where it went; and the leaves.
/// Every node at a depth divisible by [`SNAPSHOT_EVERY`] also stores its whole arrangement, so
/// that rebuilding one walks at most that many nodes (the loops of the module documentation
/// grow chains of tens of thousands of nodes).
struct Tree {
    parent: Vec<u32>,
    object: Vec<u16>,
    pos: Vec<Point>,
    depth: Vec<u32>,
    /// Index of the node in `leaves`, or [`NONE`].
    leaf_slot: Vec<u32>,
    leaves: Vec<u32>,
    /// Node -> index of its stored arrangement in `snapshots` (`n` points each).
    snapshot_of: HashMap<u32, u32>,
    snapshots: Vec<Point>,
}

impl Tree {
    fn new() -> Tree {
        Tree {
            parent: vec![NONE],
            object: vec![u16::MAX],
            pos: vec![Point::ZERO],
            depth: vec![0],
            leaf_slot: vec![0],
            leaves: vec![0],
            snapshot_of: HashMap::new(),
            snapshots: Vec::new(),
        }
    }

    fn len(&self) -> usize {
        self.parent.len()
    }

    /// A new leaf under `parent`: object `o` moved to `p`.
    fn push(&mut self, scene: &Scene, parent: usize, o: usize, p: Point) -> Result<usize, Stop> {
        let k = self.push_node(parent, o, p)?;
        let depth = self.depth[parent] + 1;
        self.depth.push(depth);
        if depth % SNAPSHOT_EVERY == 0 {
            let n = scene.len();
            let mut z: SmallVec<[Point; 8]> = SmallVec::from_elem(Point::ZERO, n);
            self.arrangement(scene, k, &mut z);
            let index = self.snapshot_of.len() as u32;
            self.snapshots.extend_from_slice(&z);
            self.snapshot_of.insert(k as u32, index);
        }
        Ok(k)
    }

    fn push_node(&mut self, parent: usize, o: usize, p: Point) -> Result<usize, Stop> {
        if self.len() >= NODE_CAP {
            return Err(Stop::Nodes);
        }
        let k = self.len();
        let slot = self.leaf_slot[parent];
        if slot != NONE {
            // The parent is a leaf no more: swap-remove it from the list.
            let last = self.leaves.pop().unwrap_or(NONE);
            if last != parent as u32 {
                self.leaves[slot as usize] = last;
                self.leaf_slot[last as usize] = slot;
            }
            self.leaf_slot[parent] = NONE;
        }
        self.parent.push(parent as u32);
        self.object.push(o as u16);
        self.pos.push(p);
        self.leaf_slot.push(self.leaves.len() as u32);
        self.leaves.push(k as u32);
        Ok(k)
    }

    /// The arrangement at node `k`: the latest position of every object on the path from the
    /// root, the start for objects that never moved (read from the nearest stored arrangement
    /// above `k` when there is one).
    fn arrangement(&self, scene: &Scene, mut k: usize, out: &mut [Point]) {
        let n = scene.len();
        let all = full_mask(n);
        let mut seen: Mask = 0;
        let mut base: &[Point] = &scene.starts;
        while k != 0 && seen != all {
            if let Some(&s) = self.snapshot_of.get(&(k as u32)) {
                let s = s as usize * n;
                base = &self.snapshots[s..s + n];
                break;
            }
            let o = self.object[k] as usize;
            if seen >> o & 1 == 0 {
                out[o] = self.pos[k];
                seen |= 1 << o;
            }
            k = self.parent[k] as usize;
        }
        for (i, p) in out.iter_mut().enumerate() {
            if seen >> i & 1 == 0 {
                *p = base[i];
            }
        }
    }

    /// The nodes from the root (excluded) down to `k`.
    fn path(&self, mut k: usize) -> Vec<usize> {
        let mut nodes = Vec::new();
        while k != 0 {
            nodes.push(k);
            k = self.parent[k] as usize;
        }
        nodes.reverse();
        nodes
    }
}

/// CIRS from arrangement `z` at tree node `node`: the goal node, or `None` when the search is
/// stuck (its nodes stay in the tree either way).
fn cirs(
    scene: &Scene,
    tree: &mut Tree,
    node: usize,
    z: &[Point],
    clock: &mut Clock,
) -> Result<Option<usize>, Stop> {
    let n = scene.len();
    let pending: Mask = (0..n)
        .filter(|&i| z[i] != scene.goals[i])
        .fold(0, |m, i| m | 1 << i);
    if pending == 0 {
        return Ok(Some(node));
    }
    let c = Conflicts::new(scene, z, &scene.goals);
    dfs(scene, &c, tree, node, pending, clock)
}

fn dfs(
    scene: &Scene,
    c: &Conflicts,
    tree: &mut Tree,
    node: usize,
    pending: Mask,
    clock: &mut Clock,
) -> Result<Option<usize>, Stop> {
    clock.tick()?;
    let mut rest = pending;
    while rest != 0 {
        let i = rest.trailing_zeros() as usize;
        rest &= rest - 1;
        // Objects of `pending` stand at the round's start, the others at their goals.
        if !c.can_move(i, c.all & !pending) {
            continue;
        }
        let child = tree.push(scene, node, i, scene.goals[i])?;
        let next = pending & !(1 << i);
        if next == 0 {
            return Ok(Some(child));
        }
        if let Some(g) = dfs(scene, c, tree, child, next, clock)? {
            return Ok(Some(g));
        }
    }
    Ok(None)
}

/// One perturbation of arrangement `z`: a random object whose picking tunnel is clear (of the
/// other objects, the walls when checked, and the static obstacles), to a drawn position whose
/// placing tunnel is clear; `None` when no object can be picked at all or
/// [`PERTURB_TRIES`] draws found nothing.
fn perturb(
    scene: &Scene,
    z: &[Point],
    rng: &mut ChaCha8Rng,
    clock: &mut Clock,
) -> Result<Option<(usize, Point)>, Stop> {
    let n = scene.len();
    let fz: SmallVec<[bool; 8]> = (0..n).map(|i| fixed(scene, i, z[i])).collect();
    let reachable: Mask = (0..n)
        .filter(|&o| {
            let t = scene.tunnel(z[o], o);
            let tol_o = if fz[o] { TOL } else { BUFFER_TOL };
            scene.tunnel_clear_of_walls(&t, tol_o)
                && scene.tunnel_clear_of_obstacles(&t, tol_o)
                && (0..n).all(|j| {
                    let tol = if fz[o] && fz[j] { TOL } else { BUFFER_TOL };
                    j == o || !scene.blocks(&t, j, z[j], tol)
                })
        })
        .fold(0, |m, o| m | 1 << o);
    if reachable == 0 {
        return Ok(None);
    }
    for _ in 0..PERTURB_TRIES {
        clock.tick()?;
        let o = rng.random_range(0..n);
        if reachable >> o & 1 == 0 {
            continue;
        }
        let b = draw(scene, o, rng, clock)?;
        let t = scene.tunnel(b, o);
        let r = scene.radii[o];
        let clear = scene.tunnel_clear_of_walls(&t, BUFFER_TOL)
            && scene.tunnel_clear_of_obstacles(&t, BUFFER_TOL)
            && (0..n).all(|j| {
                j == o
                    || !(scene.blocks(&t, j, z[j], BUFFER_TOL)
                        || discs_overlap(b, r, z[j], scene.radii[j], BUFFER_TOL))
            });
        if clear {
            return Ok(Some((o, b)));
        }
    }
    Ok(None)
}

/// The plan along the tree path from the root to `goal`.
fn plan_to(scene: &Scene, tree: &Tree, goal: usize) -> Vec<Action> {
    let mut at = scene.starts.clone();
    let mut actions = Vec::new();
    for k in tree.path(goal) {
        let o = tree.object[k] as usize;
        let to = tree.pos[k];
        if at[o] != to {
            actions.push(Action::new(o, at[o], to));
            at[o] = to;
        }
    }
    actions
}

/// PERTS(CIRS) as a [`Planner`].
#[derive(Debug, Clone, Copy, Default)]
pub struct PertsCirs;

/// What one search did, for failure messages and statistics.
struct Work {
    rounds: u64,
    searches: u64,
}

fn search(
    scene: &Scene,
    options: &PlanOptions,
    seed: u64,
    clock: &mut Clock,
    work: &mut Work,
) -> Result<Vec<Action>, PlanFailure> {
    let mut tree = Tree::new();
    let describe = |w: &Work, tree: &Tree| {
        format!(
            "{} perturbation rounds, {} tree nodes",
            w.rounds,
            tree.len()
        )
    };
    let fail = |s: Stop, w: &Work, tree: &Tree| s.failure(NODE_CAP, &describe(w, tree));
    work.searches += 1;
    let first = cirs(scene, &mut tree, 0, &scene.starts, clock);
    if let Some(goal) = first.map_err(|s| fail(s, work, &tree))? {
        return Ok(plan_to(scene, &tree, goal));
    }
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut z = scene.starts.clone();
    loop {
        if options.iterations.is_some_and(|limit| work.rounds >= limit) {
            return Err(PlanFailure::Budget(format!(
                "iteration budget used up: {}",
                describe(work, &tree)
            )));
        }
        clock.check().map_err(|s| fail(s, work, &tree))?;
        let leaf = tree.leaves[rng.random_range(0..tree.leaves.len())] as usize;
        tree.arrangement(scene, leaf, &mut z);
        let moved = perturb(scene, &z, &mut rng, clock).map_err(|s| fail(s, work, &tree))?;
        work.rounds += 1;
        let Some((o, b)) = moved else {
            continue;
        };
        let node = tree
            .push(scene, leaf, o, b)
            .map_err(|s| fail(s, work, &tree))?;
        z[o] = b;
        work.searches += 1;
        let found = cirs(scene, &mut tree, node, &z, clock).map_err(|s| fail(s, work, &tree))?;
        if let Some(goal) = found {
            return Ok(plan_to(scene, &tree, goal));
        }
    }
}

impl Planner for PertsCirs {
    fn name(&self) -> &str {
        "perts-cirs"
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
        let mut work = Work {
            rounds: 0,
            searches: 0,
        };
        if scene.starts != scene.goals && !drawable(scene) {
            return Err(PlanFailure::Unsupported(
                "the floor is too small to draw a buffer for some object".into(),
            ));
        }
        let actions = search(scene, options, seed, &mut clock, &mut work)?;
        Ok(Planned {
            actions,
            stats: PlanStats {
                iterations: work.rounds,
                searches: work.searches,
                critical_iterations: work.rounds,
                elapsed: clock.elapsed(),
                optimality: None,
            },
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_scenes::{MONOTONE, NESTED_SWAP, SWAP, authors_floor, paper_floor};
    use crate::validate::validate;

    /// Plans with seeds `0..seeds`; every plan is validated. Returns the step counts.
    fn steps(scene: &Scene, seeds: u64) -> Vec<usize> {
        (0..seeds)
            .map(|seed| {
                let p = PertsCirs
                    .plan(scene, &PlanOptions::iterations(20_000), seed)
                    .unwrap_or_else(|e| panic!("seed {seed}: {e}"));
                validate(scene, &p.actions)
                    .unwrap_or_else(|v| panic!("seed {seed}: invalid plan: {v:?}"))
                    .steps
            })
            .collect()
    }

    #[test]
    fn swap_needs_one_perturbation_at_least() {
        let s = steps(&paper_floor(SWAP), 20);
        assert!(s.iter().all(|&k| k >= 3), "{s:?}");
        assert!(
            s.contains(&3),
            "the optimum with a good first buffer: {s:?}"
        );
    }

    #[test]
    fn nested_swap_takes_five_moves_or_more() {
        // CIRS greedily puts g at (11, 6) first, in r's goal tunnel: g must move again.
        let s = steps(&authors_floor(NESTED_SWAP), 20);
        assert!(s.iter().all(|&k| k >= 5), "{s:?}");
    }

    #[test]
    fn monotone_is_solved_by_the_first_cirs() {
        let scene = authors_floor(MONOTONE);
        for seed in 0..5 {
            let p = PertsCirs
                .plan(&scene, &PlanOptions::iterations(10), seed)
                .unwrap();
            let order: Vec<usize> = p.actions.iter().map(|a| a.object).collect();
            assert_eq!(order, [0, 1], "[r, g]");
            assert_eq!(p.stats.iterations, 0, "no perturbation");
            validate(&scene, &p.actions).unwrap();
        }
    }

    /// The shape of the authors' `test_4`: `blue`'s goal lies straight in front of the home,
    /// inside the picking tunnels of the others, which swap sides behind it (neither can go
    /// first). Every CIRS puts `blue` on its goal first and is stuck; then `blue` is the only
    /// object that can be picked, so every round perturbs it and CIRS puts it straight back.
    /// The instance is solvable (a to a buffer, c, a, blue): only the budget ends PERTS.
    #[test]
    fn goal_in_front_of_every_tunnel_loops_until_the_budget() {
        let scene = paper_floor(
            r#"{"id": "blue", "start": [10.0, 12.0], "goal": [10.0, 2.0]},
               {"id": "a", "start": [5.0, 5.0], "goal": [15.0, 15.0]},
               {"id": "c", "start": [15.0, 5.0], "goal": [5.0, 15.0]}"#,
        );
        match PertsCirs.plan(&scene, &PlanOptions::iterations(300), 4) {
            Err(PlanFailure::Budget(reason)) => {
                assert!(reason.contains("300 perturbation rounds"), "{reason}")
            }
            other => panic!("{:?}", other.map(|p| p.actions)),
        }
        let timed = PlanOptions {
            time_limit: Some(std::time::Duration::from_millis(50)),
            iterations: None,
            anytime: false,
            cancel: None,
        };
        match PertsCirs.plan(&scene, &timed, 4) {
            Err(PlanFailure::Budget(reason)) => assert!(reason.contains("time limit"), "{reason}"),
            other => panic!("{:?}", other.map(|p| p.actions)),
        }
        let planned = crate::registry::planner_by_name("ms-mcts")
            .unwrap()
            .plan(&scene, &PlanOptions::iterations(20_000), 0)
            .expect("solvable");
        validate(&scene, &planned.actions).unwrap();
    }

    #[test]
    fn leaves_are_the_nodes_without_children() {
        let scene = paper_floor(SWAP);
        let mut t = Tree::new();
        let p = Point::ZERO;
        let a = t.push(&scene, 0, 0, p).unwrap();
        let b = t.push(&scene, 0, 1, p).unwrap();
        let c = t.push(&scene, a, 1, p).unwrap();
        let d = t.push(&scene, c, 0, p).unwrap();
        let mut leaves = t.leaves.clone();
        leaves.sort();
        assert_eq!(leaves, [b as u32, d as u32]);
        for (slot, &k) in t.leaves.iter().enumerate() {
            assert_eq!(t.leaf_slot[k as usize], slot as u32);
        }
        assert_eq!(t.path(d), [a, c, d]);
    }

    /// Arrangements rebuilt through stored snapshots equal those rebuilt from the root.
    #[test]
    fn arrangements_through_snapshots() {
        let scene = paper_floor(SWAP);
        let mut t = Tree::new();
        let mut k = 0;
        let mut expect = scene.starts.clone();
        for step in 0..300 {
            let o = step % 2;
            let p = Point::new(step as f64, 1.0);
            k = t.push(&scene, k, o, p).unwrap();
            expect[o] = p;
            if step == 0 {
                // Object 1 has not moved yet.
                k = t.push(&scene, k, 0, p).unwrap();
            }
        }
        assert!(!t.snapshot_of.is_empty());
        let mut z = vec![Point::ZERO; 2];
        t.arrangement(&scene, k, &mut z);
        assert_eq!(z, expect);
        // A node below a snapshot where only object 0 moves since.
        let j = t.push(&scene, k, 0, Point::new(-1.0, -1.0)).unwrap();
        t.arrangement(&scene, j, &mut z);
        assert_eq!(z, [Point::new(-1.0, -1.0), expect[1]]);
    }

    #[test]
    fn same_seed_same_plan() {
        let scene = paper_floor(SWAP);
        let a = PertsCirs
            .plan(&scene, &PlanOptions::iterations(20_000), 5)
            .unwrap();
        let b = PertsCirs
            .plan(&scene, &PlanOptions::iterations(20_000), 5)
            .unwrap();
        assert_eq!(a.actions, b.actions);
    }
}
