//! The single-stage search (paper section IV-C) as an engine [`Domain`]: nodes are arrangements,
//! edges single relocations of objects not yet placed, children from the subgoal-focused
//! expansion of Algorithm 2, rollouts over the same proposals, reward minus the relocation
//! distance.

use mcts::{Domain, SearchRng};
use smallvec::SmallVec;

use crate::body::Body;
use crate::geometry::{BUFFER_TOL, Point, TOL, Tunnel};
use crate::planners::ms_mcts::buffers::{BufferProposer, Constraints, admissible, admissible_at};
use crate::scene::Scene;
use rand::Rng;

/// Poses of all objects, and which of them stand at a pose the planner chose.
#[derive(Debug, Clone, PartialEq)]
pub struct Arrangement {
    /// Centre of every object, by scene index.
    pub pos: SmallVec<[Point; 8]>,
    /// Angle of every object (0 for a disc; docs/MODEL.md, *Movable boxes*).
    pub ang: SmallVec<[f64; 8]>,
    /// Bit `i` is set when object `i` stands in a buffer (a planner-chosen position); such
    /// positions are checked with the stricter [`BUFFER_TOL`].
    pub buffered: u64,
}

impl Arrangement {
    /// The start arrangement of `scene`.
    pub fn start(scene: &Scene) -> Self {
        Arrangement {
            pos: scene.starts.iter().copied().collect(),
            ang: (0..scene.len()).map(|i| start_angle(scene, i)).collect(),
            buffered: 0,
        }
    }

    fn is_buffered(&self, i: usize) -> bool {
        self.buffered >> i & 1 == 1
    }

    /// The arrangement after `m`.
    pub fn apply(&mut self, m: &Move) {
        self.pos[m.object] = m.to;
        self.ang[m.object] = m.angle;
        if m.buffer {
            self.buffered |= 1 << m.object;
        } else {
            self.buffered &= !(1 << m.object);
        }
    }
}

/// One relocation in the search.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Move {
    /// Object index.
    pub object: usize,
    /// Where it goes.
    pub to: Point,
    /// The angle it gets there (0 for a disc; a box's goal angle at its goal).
    pub angle: f64,
    /// Whether `to` is a buffer (planner-chosen) rather than the object's goal.
    pub buffer: bool,
}

/// Knobs of the single-stage search beyond the buffer layout.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StageParams {
    /// Depth after which expansion falls back to every feasible object (`2 n`: docs/MODEL.md, *The
    /// planners*).
    pub fallback_depth: usize,
    /// Cost added to every move on top of its relocation distance (the paper: 0, the reward is
    /// minus the relocation distance only).
    pub step_cost: f64,
    /// Whether a blocker's own goal is offered before its buffers when it is admissible
    /// (a variant: the paper offers buffers only).
    pub goal_first: bool,
    /// Propose buffers for an accessible object once per blocked object it stands in the way
    /// of, keeping that one's picking tunnel free (Algorithm 2's (blocking, blocked) pairs),
    /// instead of once per expansion.
    pub pair_proposals: bool,
    /// Score a rollout that ends at the depth cap away from the stage goal as its path minus
    /// `n * max(W, D)` (otherwise: its path only).
    pub cap_penalty: bool,
    /// Rollouts visit the objects blocking a blocker's picking tunnel in random order (else in
    /// index order).
    pub shuffle_pick_blockers: bool,
}

/// The search for one stage: bring `o_k = order[k]` to its goal, moving only objects not yet
/// placed (`order[k..]`), and leave every other unplaced object reachable.
///
/// A search owns its domain value: the buffer proposer's caches and the scratch vectors are
/// plain fields, so the domain is `Clone + Send + Sync` and a root-parallel search gives every
/// tree its own clone.
#[derive(Debug, Clone)]
pub struct StageDomain<'a> {
    stage: Stage<'a>,
    proposer: BufferProposer,
    scratch: Scratch,
}

/// The read-only part of a stage: which object, which are placed, the knobs.
#[derive(Debug, Clone)]
pub struct Stage<'a> {
    scene: &'a Scene,
    order: &'a [usize],
    rank: SmallVec<[usize; 8]>,
    k: usize,
    ok: usize,
    params: StageParams,
    penalty: f64,
    /// Whether the scene has boxes: buffers are then poses, proposed with the pose-aware
    /// predicates (a scene of discs takes the disc fast paths, exactly as before boxes).
    posed: bool,
}

impl<'a> std::ops::Deref for StageDomain<'a> {
    type Target = Stage<'a>;
    fn deref(&self) -> &Stage<'a> {
        &self.stage
    }
}

#[derive(Debug, Clone, Default)]
struct Scratch {
    keep: Vec<Tunnel>,
    points: Vec<Point>,
    poses: Vec<(Point, f64)>,
}

impl<'a> StageDomain<'a> {
    /// The stage of `order[k]`; `order[..k]` are placed and static.
    pub fn new(
        scene: &'a Scene,
        order: &'a [usize],
        k: usize,
        proposer: BufferProposer,
        params: StageParams,
    ) -> Self {
        let mut rank: SmallVec<[usize; 8]> = SmallVec::from_elem(0, scene.len());
        for (r, &o) in order.iter().enumerate() {
            rank[o] = r;
        }
        let n = scene.len() as f64;
        StageDomain {
            stage: Stage {
                scene,
                order,
                rank,
                k,
                ok: order[k],
                params,
                penalty: n * scene.width.max(scene.depth),
                posed: scene.has_boxes(),
            },
            proposer,
            scratch: Scratch::default(),
        }
    }

    /// The object of interest.
    pub fn object(&self) -> usize {
        self.ok
    }

    /// The rollout candidate sets drawn for object `i` so far (see
    /// [`BufferProposer::pooled`]), copied.
    pub fn pooled_candidates(&self, i: usize) -> Vec<Vec<Point>> {
        self.proposer
            .pooled(i)
            .into_iter()
            .map(<[Point]>::to_vec)
            .collect()
    }
}

impl Stage<'_> {
    fn is_static(&self, i: usize) -> bool {
        self.rank[i] < self.k
    }

    /// The tolerance for disc `j` against a tunnel whose target is fixed (`fixed`) or not.
    fn tol(&self, s: &Arrangement, fixed: bool, j: usize) -> f64 {
        if fixed && !s.is_buffered(j) {
            TOL
        } else {
            BUFFER_TOL
        }
    }

    /// Whether the tunnel to `target` for object `mover` is blocked by any object but `mover`
    /// (or by an obstacle, or crosses a checked wall).
    fn tunnel_blocked(&self, s: &Arrangement, t: &Tunnel, fixed: bool, mover: usize) -> bool {
        !self.scene.tunnel_clear_of_walls(t, TOL)
            || !self.scene.tunnel_clear_of_obstacles(t, TOL)
            || (0..s.pos.len()).any(|j| {
                j != mover
                    && self
                        .scene
                        .blocks_at(t, j, s.pos[j], s.ang[j], self.tol(s, fixed, j))
            })
    }

    fn pick_tunnel(&self, s: &Arrangement, i: usize) -> Tunnel {
        self.scene.tunnel_at(i, s.pos[i], s.ang[i])
    }

    /// The placing tunnel of `o_k`'s goal pose.
    fn goal_tunnel(&self) -> Tunnel {
        let (sc, ok) = (self.scene, self.ok);
        sc.tunnel_at(ok, sc.goals[ok], goal_angle(sc, ok))
    }

    /// Objects not yet placed (other than `o_k`) that stand in `o_k`'s picking or placing
    /// tunnel or on its goal, or whose picking tunnel `o_k` would block once at its goal
    /// (Algorithm 2, line 1). An object on the goal is in the placing tunnel too when the path
    /// width is at least `2 r`, but the scene accepts widths down to `2 r - TOL`, where a disc
    /// can overlap the goal beside a tunnel that it does not block: so the overlap is checked.
    fn blocking_objects(&self, s: &Arrangement) -> SmallVec<[usize; 8]> {
        let sc = self.scene;
        let ok = self.ok;
        let pick = self.pick_tunnel(s, ok);
        let place = self.goal_tunnel();
        let pick_fixed = !s.is_buffered(ok);
        let mut out: SmallVec<[usize; 8]> = SmallVec::new();
        for &j in &self.order[self.k + 1..] {
            let (q, a) = (s.pos[j], s.ang[j]);
            let in_pick = sc.blocks_at(&pick, j, q, a, self.tol(s, pick_fixed, j));
            let in_place = sc.blocks_at(&place, j, q, a, self.tol(s, true, j));
            let on_goal = self.on_goal(s, j);
            let cut_off = self.cut_off(s, j);
            if in_pick || in_place || on_goal || cut_off {
                out.push(j);
            }
        }
        out
    }

    /// Whether object `j` where it stands overlaps `o_k`'s goal disc (rule 2 of the move of
    /// `o_k` to its goal).
    fn on_goal(&self, s: &Arrangement, j: usize) -> bool {
        let (sc, ok) = (self.scene, self.ok);
        sc.overlap_at(
            ok,
            sc.goals[ok],
            goal_angle(sc, ok),
            j,
            s.pos[j],
            s.ang[j],
            self.tol(s, true, j),
        )
    }

    /// Whether `o_k` at its goal would block the picking tunnel of object `j` where it stands.
    fn cut_off(&self, s: &Arrangement, j: usize) -> bool {
        let (sc, ok) = (self.scene, self.ok);
        let tol = if s.is_buffered(j) { BUFFER_TOL } else { TOL };
        sc.blocks_at(
            &self.pick_tunnel(s, j),
            ok,
            sc.goals[ok],
            goal_angle(sc, ok),
            tol,
        )
    }

    /// Whether `o_k` stands at its goal and leaves every unplaced object reachable.
    fn stage_done(&self, s: &Arrangement) -> bool {
        let ok = self.ok;
        if !self.scene.at_goal_pose(ok, s.pos[ok], s.ang[ok]) {
            return false;
        }
        self.order[self.k + 1..]
            .iter()
            .all(|&j| !self.cut_off(s, j))
    }
}

impl StageDomain<'_> {
    /// Pushes buffer moves for object `i`: the dependency objects' picking tunnels
    /// (`order[k+1..=q]` plus `extra`) are kept free, trying the largest set first and dropping
    /// the last one at a time (Algorithm 2, lines 9-10 and 17-18). Returns whether any was found.
    /// In a rollout (`rollout`) the candidates come from the per-object pools.
    fn propose_for(
        &mut self,
        s: &Arrangement,
        i: usize,
        extra: Option<usize>,
        rollout: bool,
        rng: &mut SearchRng,
        out: &mut Vec<Move>,
    ) -> bool {
        let StageDomain {
            stage: st,
            proposer,
            scratch:
                Scratch {
                    keep,
                    points,
                    poses,
                },
        } = self;
        let sc = st.scene;
        let ok = st.ok;
        let posed = st.posed;
        let goal_disc = [(sc.goals[ok], sc.radii[ok])];
        let shadow: &[(Point, f64)] = if i == ok || posed { &[] } else { &goal_disc };
        let goal_body = [sc.body(ok, sc.goals[ok], goal_angle(sc, ok))];
        let shadow_bodies: &[Body] = if i == ok || !posed { &[] } else { &goal_body };
        if posed {
            // A scene with boxes: candidates are poses (docs/MODEL.md, *Movable boxes*), judged
            // with the pose-aware predicates.
            proposer.prepare_posed(sc, &s.pos, &s.ang, i, shadow_bodies, rollout, rng);
        } else if rollout {
            // Rollouts pick one of a few candidate sets drawn per object instead of drawing a
            // fresh one, which makes them several times cheaper (expansion always draws fresh
            // candidates, as Algorithm 1 does).
            proposer.prepare_pooled(sc, &s.pos, i, shadow, rng);
        } else {
            proposer.prepare(sc, &s.pos, i, shadow, rng);
        }
        // The tunnels to keep free, ordered so that every dependency level of Algorithm 2
        // (lines 9-10 and 17-18: `order[k+1..=q]`, dropping the last one at a time) is a
        // prefix: the object of interest's tunnels, the extra object's picking tunnel, then the
        // dependency objects in stage order.
        keep.clear();
        if i != ok {
            keep.push(st.pick_tunnel(s, ok));
            keep.push(st.goal_tunnel());
        }
        if let Some(e) = extra
            && e != i
        {
            keep.push(st.pick_tunnel(s, e));
        }
        let base = keep.len();
        // q runs from rank(i) - 1 down to k; q = k means no ordered dependency objects.
        let hi = st.rank[i].max(st.k + 1);
        let mut level_len = Vec::with_capacity(hi - st.k);
        for &d in &st.order[st.k + 1..hi] {
            if d != i {
                keep.push(st.pick_tunnel(s, d));
            }
            level_len.push(keep.len());
        }
        level_len.reverse();
        level_len.push(base);
        for &len in &level_len {
            let mut found = false;
            if st.params.goal_first && i != ok && !sc.at_goal_pose(i, s.pos[i], s.ang[i]) {
                let (g, ga) = (sc.goals[i], goal_angle(sc, i));
                let fits = if posed {
                    admissible_at(sc, &s.pos, &s.ang, i, g, ga, &keep[..len], shadow_bodies)
                } else {
                    admissible(
                        sc,
                        &s.pos,
                        i,
                        g,
                        Constraints {
                            keep_free: &keep[..len],
                            shadow,
                        },
                    )
                };
                if fits {
                    out.push(Move {
                        object: i,
                        to: g,
                        angle: ga,
                        buffer: false,
                    });
                    found = true;
                }
            }
            if posed {
                poses.clear();
                proposer.scan_posed(sc, keep, len, poses);
                if found || !poses.is_empty() {
                    out.extend(poses.iter().map(|&(p, a)| Move {
                        object: i,
                        to: p,
                        angle: a,
                        buffer: true,
                    }));
                    return true;
                }
                continue;
            }
            points.clear();
            proposer.scan_prefix(sc, keep, len, points);
            if found || !points.is_empty() {
                out.extend(points.iter().map(|&p| Move {
                    object: i,
                    to: p,
                    angle: 0.0,
                    buffer: true,
                }));
                return true;
            }
        }
        false
    }

    /// Children of a node (Algorithm 2).
    /// Children of a node, or (`rollout`) the moves a rollout draws one from.
    fn expand_into(
        &mut self,
        s: &Arrangement,
        depth: usize,
        rollout: bool,
        rng: &mut SearchRng,
        out: &mut Vec<Move>,
    ) {
        if self.stage_done(s) {
            return;
        }
        let sc = self.scene;
        let ok = self.ok;
        let blockers = self.blocking_objects(s);
        if blockers.is_empty() {
            // Line 29: the subgoal is reachable in one move.
            let pick = self.pick_tunnel(s, ok);
            let place = self.goal_tunnel();
            // Rule 2 as well as rules 3 and 4: no object (static ones included) on the goal.
            if !self.tunnel_blocked(s, &pick, !s.is_buffered(ok), ok)
                && !self.tunnel_blocked(s, &place, true, ok)
                && !(0..s.pos.len()).any(|j| j != ok && self.on_goal(s, j))
            {
                out.push(Move {
                    object: ok,
                    to: sc.goals[ok],
                    angle: goal_angle(sc, ok),
                    buffer: false,
                });
            }
            return;
        }
        if depth >= self.params.fallback_depth {
            self.expand_all_feasible(s, rollout, rng, out);
            return;
        }
        self.expand_blockers(s, blockers, rollout, rng, out);
        if out.is_empty() {
            // The hierarchical chase found no move (every blocker is boxed in): fall back to
            // every feasible object at once rather than declare a dead end.
            self.expand_all_feasible(s, rollout, rng, out);
        }
    }

    /// The fall-back: buffers for every unplaced object whose picking tunnel is free. A
    /// rollout needs one random move only, so there the objects are tried in a random order
    /// and the first that has buffers gives them (the expensive part, proposals for every
    /// object, is skipped).
    fn expand_all_feasible(
        &mut self,
        s: &Arrangement,
        rollout: bool,
        rng: &mut SearchRng,
        out: &mut Vec<Move>,
    ) {
        let mut feasible: SmallVec<[usize; 8]> = self.order[self.k..]
            .iter()
            .copied()
            .filter(|&i| {
                let t = self.pick_tunnel(s, i);
                !self.tunnel_blocked(s, &t, !s.is_buffered(i), i)
            })
            .collect();
        if rollout {
            shuffle(&mut feasible, rng);
            for &i in &feasible {
                if self.propose_for(s, i, None, true, rng, out) {
                    return;
                }
            }
            return;
        }
        for &i in &feasible {
            self.propose_for(s, i, None, false, rng, out);
        }
    }

    /// The hierarchical chase of Algorithm 2, lines 3-28: move the blockers whose picking
    /// tunnel is free; for the others, move what blocks their picking tunnel, level by level.
    fn expand_blockers(
        &mut self,
        s: &Arrangement,
        blockers: SmallVec<[usize; 8]>,
        rollout: bool,
        rng: &mut SearchRng,
        out: &mut Vec<Move>,
    ) {
        let sc = self.scene;
        // A rollout needs one random move: it visits the blockers in a random order and takes
        // the first that has buffers (a random object, then a random buffer of its proposals;
        // the paper: "the relocation region for the object is randomly selected").
        // Objects proposed for in this expansion without an extra tunnel kept free, and the
        // (object, blocked object) pairs proposed for with one.
        let mut proposed: u64 = 0;
        let mut proposed_pairs: SmallVec<[(usize, usize); 8]> = SmallVec::new();
        let mut current = blockers;
        let mut seen: u64 = current.iter().fold(0, |m, &i| m | 1 << i);
        loop {
            let mut next: SmallVec<[usize; 8]> = SmallVec::new();
            if rollout {
                shuffle(&mut current, rng);
            }
            for &i in &current {
                if rollout && !out.is_empty() {
                    return;
                }
                let t = self.pick_tunnel(s, i);
                let fixed = !s.is_buffered(i);
                let mut pick_blockers: SmallVec<[usize; 8]> = (0..s.pos.len())
                    .filter(|&j| {
                        j != i && sc.blocks_at(&t, j, s.pos[j], s.ang[j], self.tol(s, fixed, j))
                    })
                    .collect();
                if rollout && self.params.shuffle_pick_blockers {
                    shuffle(&mut pick_blockers, rng);
                }
                if pick_blockers.is_empty() {
                    if proposed >> i & 1 == 0
                        && sc.tunnel_clear_of_walls(&t, TOL)
                        && sc.tunnel_clear_of_obstacles(&t, TOL)
                    {
                        proposed |= 1 << i;
                        self.propose_for(s, i, None, rollout, rng, out);
                    }
                    continue;
                }
                for &j in &pick_blockers {
                    if self.is_static(j) || (rollout && !out.is_empty()) {
                        continue;
                    }
                    let tj = self.pick_tunnel(s, j);
                    if !self.tunnel_blocked(s, &tj, !s.is_buffered(j), j) {
                        if self.params.pair_proposals {
                            if !proposed_pairs.contains(&(j, i)) {
                                proposed_pairs.push((j, i));
                                self.propose_for(s, j, Some(i), rollout, rng, out);
                            }
                        } else if proposed >> j & 1 == 0 {
                            proposed |= 1 << j;
                            self.propose_for(s, j, Some(i), rollout, rng, out);
                        }
                    } else if seen >> j & 1 == 0 {
                        seen |= 1 << j;
                        next.push(j);
                    }
                }
            }
            // Halting condition: stop once children exist, or when nothing new is blocked.
            if !out.is_empty() || next.is_empty() {
                return;
            }
            current = next;
        }
    }
}

/// A uniform random permutation (Fisher-Yates) drawn from `rng`.
pub(crate) fn shuffle(items: &mut [usize], rng: &mut SearchRng) {
    for j in (1..items.len()).rev() {
        let r = (rng.next_u64() % (j as u64 + 1)) as usize;
        items.swap(j, r);
    }
}

impl Domain for StageDomain<'_> {
    type State = Arrangement;
    type Action = Move;

    fn expand(
        &mut self,
        state: &Arrangement,
        depth: usize,
        rng: &mut SearchRng,
        out: &mut Vec<Move>,
    ) {
        self.expand_into(state, depth, false, rng, out);
    }

    /// The moves of a rollout step: a rollout needs one random move, so the hierarchical
    /// chase stops at the first object (in random order) that has buffers, whose candidates
    /// come from the per-object pools.
    fn rollout_actions(
        &mut self,
        state: &Arrangement,
        depth: usize,
        rng: &mut SearchRng,
        out: &mut Vec<Move>,
    ) {
        self.expand_into(state, depth, true, rng, out);
    }

    fn apply(&self, state: &Arrangement, action: &Move) -> Arrangement {
        let mut s = state.clone();
        s.apply(action);
        s
    }

    fn reward(&self, state: &Arrangement, action: &Move) -> f64 {
        -(action.to - state.pos[action.object]).length() - self.params.step_cost
    }

    /// 0 at the stage goal; elsewhere (a rollout stopped at the depth cap, or a dead end, which
    /// the engine scores below the worst return anyway) minus `n * max(W, D)` with
    /// [`StageParams::cap_penalty`], else 0.
    fn terminal_reward(&self, state: &Arrangement) -> f64 {
        if !self.params.cap_penalty || self.stage_done(state) {
            0.0
        } else {
            -self.penalty
        }
    }

    fn is_goal(&self, state: &Arrangement) -> bool {
        self.stage_done(state)
    }

    fn dead_end_penalty(&self) -> Option<f64> {
        Some(self.penalty)
    }
}

/// Whether a static (placed) object blocks the goal tunnel of `o_k`: then no search can finish
/// the stage (it happens only with stage orders that break the goal dependency graph).
pub fn goal_blocked_by_static(
    scene: &Scene,
    order: &[usize],
    k: usize,
    s: &Arrangement,
) -> Option<usize> {
    let ok = order[k];
    let t = scene.tunnel_at(ok, scene.goals[ok], goal_angle(scene, ok));
    order[..k]
        .iter()
        .copied()
        .find(|&j| scene.blocks_at(&t, j, s.pos[j], s.ang[j], TOL))
}

/// An object's start and goal angles (0 for a disc), as the model's bounds read them.
pub(crate) use crate::bounds::{goal_angle, start_angle};
