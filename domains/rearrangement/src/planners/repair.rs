//! Rip-up and re-route repair of a complete plan (variant `ms-mcts-fvs`, docs/MODEL.md, *The
//! planners*): a large-neighbourhood step whose neighbourhood is one object's whole route.
//!
//! For one object `o` every action of `o` is taken out of the plan; the other objects' actions
//! stay exactly as they were, in their order, so the arrangement of the others before each of
//! their actions (a *slot*) is known. `o` is then put back with the fewest moves the slots
//! allow: one move start to goal at a slot where its start is in the way of nothing before and
//! its goal in the way of nothing after, else (when it moved three times or more) two moves
//! through one buffer that is in the way of nothing in between. A route is kept only when it
//! is shorter than the old one and the whole new plan passes the planners' own check
//! ([`plan_ok`], with the planner margins). The long chains of the constructive plan (an object
//! shifting from buffer to buffer because no buffer served its whole wait at the time it was
//! chosen) are what this removes: once the plan is fixed, a buffer that serves the whole wait
//! often exists.
//!
//! With `--anytime`, [`lns`] searches the same neighbourhood more widely (ruin and recreate):
//! every slot a buffer allows, the object's old buffers first, chains of buffers, and plans of
//! equal length kept so that the search crosses plateaus; it can take out the routes of
//! neighbours too ([`LNS_MAX_OBJECTS`], measured worse so far).
//!
//! The work is counted in candidate checks ([`Budget`]), never in seconds, so that a capped
//! repair gives the same plan on every machine.

use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use rand::Rng;
use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::SeedableRng;

use crate::bounds::{
    Conflicts, TIGHT_BOUND_SEARCH_NODES, feedback_vertex_bounds, precedence_graph,
};
use crate::geometry::{BUFFER_TOL, Point, TOL, Tunnel, discs_overlap, same_position};
use crate::plan::Action;
use crate::planners::check::{action_ok, chosen_position, plan_ok};
use crate::planners::fvs::{
    Choice, ENUMERATE_SETS_UP_TO, FIXED_SCHEDULES, GridCache, Origin, Progress, event_graph,
    greedy_set, prune, realise, schedule, style, tight_plan_varied,
};
use crate::planners::ms_mcts::buffers::{BufferParams, jittered_grid};
use crate::planners::ms_mcts::postopt::post_optimise;
use crate::planners::seeds::derive_seed;
use crate::scene::Scene;

/// Candidate checks of the repair pass that runs without `--anytime` (deterministic; about
/// 0.1-0.3 s on 40 objects).
pub const REPAIR_CHECKS: u64 = 400_000;

/// Slots tried on either side of the tightest wait when a route goes through a buffer.
const SLOT_SPREAD: usize = 4;

/// What a repair may still spend, and when it must stop regardless.
pub struct Budget<'a> {
    /// Candidate checks left (one per slot or buffer examined).
    pub checks: u64,
    /// Wall-clock end (only with `--anytime`, whose budget is the time limit).
    pub deadline: Option<Instant>,
    /// The caller's stop request.
    pub cancel: Option<&'a AtomicBool>,
}

impl Budget<'_> {
    fn spend(&mut self, n: u64) -> bool {
        if self.checks < n {
            self.checks = 0;
            return false;
        }
        self.checks -= n;
        true
    }
    fn over(&self) -> bool {
        self.checks == 0 || self.out_of_time()
    }
    /// The deadline has passed or a stop was requested (the checks left aside).
    fn out_of_time(&self) -> bool {
        self.deadline.is_some_and(|d| Instant::now() >= d)
            || self.cancel.is_some_and(|c| c.load(Ordering::Relaxed))
    }
}

/// The tolerance of a predicate between two positions, as [`action_ok`] takes it.
fn tol(chosen_a: bool, chosen_b: bool) -> f64 {
    if chosen_a || chosen_b {
        BUFFER_TOL
    } else {
        TOL
    }
}

/// One action of the plan as the judge reads it, with its tunnels and which of its positions
/// the planner chose.
struct Judged {
    object: usize,
    to: Point,
    pick: Tunnel,
    place: Tunnel,
    from_chosen: bool,
    to_chosen: bool,
}

impl Judged {
    /// Whether object `o`'s disc at `p` is in the way of this action: overlapping its target
    /// or blocking one of its tunnels (the predicates of [`action_ok`], with its tolerances).
    fn blocked_by(&self, scene: &Scene, o: usize, p: Point, p_chosen: bool) -> bool {
        let r = scene.radii[o];
        discs_overlap(
            self.to,
            scene.radii[self.object],
            p,
            r,
            tol(self.to_chosen, p_chosen),
        ) || self.pick.blocked_by(p, r, tol(self.from_chosen, p_chosen))
            || self.place.blocked_by(p, r, tol(self.to_chosen, p_chosen))
    }
}

fn judge(scene: &Scene, plan: &[Action]) -> Vec<Judged> {
    let mut pos = scene.starts.clone();
    // Discs only (the repair leaves plans of scenes with boxes as they are): every angle is 0.
    let angles = vec![0.0; scene.len()];
    let mut chosen = vec![false; scene.len()];
    plan.iter()
        .map(|a| {
            let j = a.judged(scene, &pos, &angles);
            let o = j.object;
            let to_chosen = chosen_position(scene, o, j.to);
            let judged = Judged {
                object: o,
                to: j.to,
                pick: scene.tunnel(j.from, o),
                place: scene.tunnel(j.to, o),
                from_chosen: chosen[o],
                to_chosen,
            };
            pos[o] = j.to;
            chosen[o] = to_chosen;
            judged
        })
        .collect()
}

/// The plan without object `o`'s actions, and the arrangement (and chosen flags) before each
/// remaining action and after the last: `o`'s own entry is left at its start.
struct Others {
    /// Indices into the plan of the other objects' actions.
    index: Vec<usize>,
    pos: Vec<Vec<Point>>,
    chosen: Vec<Vec<bool>>,
    /// Every object's angle: 0 (the repair re-routes discs only).
    angles: Vec<f64>,
}

impl Others {
    fn new(scene: &Scene, judged: &[Judged], o: usize) -> Others {
        let mut pos = scene.starts.clone();
        let mut chosen = vec![false; scene.len()];
        let mut out = Others {
            index: Vec::new(),
            pos: Vec::new(),
            chosen: Vec::new(),
            angles: vec![0.0; scene.len()],
        };
        for (k, j) in judged.iter().enumerate() {
            if j.object == o {
                continue;
            }
            out.index.push(k);
            out.pos.push(pos.clone());
            out.chosen.push(chosen.clone());
            pos[j.object] = j.to;
            chosen[j.object] = j.to_chosen;
        }
        out.pos.push(pos);
        out.chosen.push(chosen);
        out
    }

    fn slots(&self) -> usize {
        self.index.len()
    }

    /// Whether `o` may move from `from` to `to` at slot `t` (before the `t`-th other action).
    fn move_ok(&self, scene: &Scene, o: usize, t: usize, from: Point, to: Point) -> bool {
        let mut pos = self.pos[t].clone();
        let mut chosen = self.chosen[t].clone();
        pos[o] = from;
        chosen[o] = chosen_position(scene, o, from);
        let action = Action::new(o, from, to);
        action_ok(
            scene,
            &pos,
            &self.angles,
            &chosen,
            &action,
            chosen_position(scene, o, to),
        )
    }
}

/// `o`'s new route: moves `(slot, from, to)`, slots in increasing order.
type Route = Vec<(usize, Point, Point)>;

/// The plan with `o`'s actions replaced by `route` (each new action copied from `o`'s first
/// action, with the new positions).
fn splice(plan: &[Action], others: &Others, o: usize, route: &Route) -> Vec<Action> {
    let template = plan
        .iter()
        .copied()
        .find(|a| a.object == o)
        .expect("o moves in the plan");
    let mut out = Vec::with_capacity(others.slots() + route.len());
    let mut r = route.iter().peekable();
    for t in 0..=others.slots() {
        while let Some(&&(slot, from, to)) = r.peek() {
            if slot != t {
                break;
            }
            let mut a = template;
            a.from = from;
            a.to = to;
            out.push(a);
            r.next();
        }
        if t < others.slots() {
            out.push(plan[others.index[t]]);
        }
    }
    out
}

/// Tries to re-route object `o` with fewer moves than `moves`; returns the new plan.
#[allow(clippy::too_many_arguments)]
fn reroute<R: Rng + ?Sized>(
    scene: &Scene,
    plan: &[Action],
    judged: &[Judged],
    o: usize,
    moves: usize,
    buffers: &BufferParams,
    rng: &mut R,
    budget: &mut Budget,
) -> Option<Vec<Action>> {
    let others = Others::new(scene, judged, o);
    let m = others.slots();
    let (s, g) = (scene.starts[o], scene.goals[o]);
    let other = |t: usize| &judged[others.index[t]];
    // `o` must have left its start before the first action its start is in the way of, and
    // may take its goal only after the last action its goal is in the way of.
    let leave_by = (0..m)
        .find(|&t| other(t).blocked_by(scene, o, s, false))
        .unwrap_or(m);
    let arrive_from = (0..m)
        .rev()
        .find(|&t| other(t).blocked_by(scene, o, g, false))
        .map_or(0, |t| t + 1);
    if !budget.spend(m as u64) {
        return None;
    }
    let accept = |route: Route| {
        let candidate = splice(plan, &others, o, &route);
        (candidate.len() < plan.len() && plan_ok(scene, &candidate)).then_some(candidate)
    };
    if same_position(s, g, TOL) {
        if leave_by == m && arrive_from == 0 {
            return accept(Vec::new());
        }
    } else if arrive_from <= leave_by {
        for t in arrive_from..=leave_by {
            if !budget.spend(1) {
                return None;
            }
            if others.move_ok(scene, o, t, s, g)
                && let Some(p) = accept(vec![(t, s, g)])
            {
                return Some(p);
            }
        }
    }
    if moves < 3 {
        return None;
    }
    // Two moves through one buffer `b`: leave at slot `t1 <= leave_by`, arrive at slot
    // `t2 >= arrive_from`, `t1 < t2`, with `b` in the way of no action in between.
    let candidates = buffer_candidates(scene, o, buffers, rng);
    let lows: Vec<usize> = (0..=leave_by.min(m)).rev().take(SLOT_SPREAD + 1).collect();
    for b in candidates {
        if budget.over() {
            return None;
        }
        for &t1 in &lows {
            if !budget.spend(1) {
                return None;
            }
            if !others.move_ok(scene, o, t1, s, b) {
                continue;
            }
            let first = arrive_from.max(t1 + 1);
            // `b` must be in the way of nothing in `t1..first`, then of nothing up to `t2`.
            if first > m || (t1..first).any(|t| other(t).blocked_by(scene, o, b, true)) {
                continue;
            }
            let mut t2 = first;
            while t2 <= m && t2 <= first + SLOT_SPREAD {
                if !budget.spend(1) {
                    return None;
                }
                if others.move_ok(scene, o, t2, b, g) {
                    if let Some(p) = accept(vec![(t1, s, b), (t2, b, g)]) {
                        return Some(p);
                    }
                    break;
                }
                if t2 == m || other(t2).blocked_by(scene, o, b, true) {
                    break;
                }
                t2 += 1;
            }
        }
    }
    None
}

/// The plan repaired: objects re-routed with fewer moves (those that move most first), passes
/// until one changes nothing or `budget` ends, then post-optimised again. `plan` must be a
/// complete plan that passes [`plan_ok`]; the result is never longer and passes it too (and,
/// as a last guard, the validator: a result it refuses is replaced by `plan`).
pub fn repair<R: Rng + ?Sized>(
    scene: &Scene,
    plan: &[Action],
    buffers: &BufferParams,
    rng: &mut R,
    budget: &mut Budget,
) -> Vec<Action> {
    // Routes are re-planned for discs; a plan of a scene with boxes is left as it is (and so
    // is every plan once the budget is over: its checks alone take a while at 60 objects).
    if plan.is_empty() || scene.has_boxes() || budget.over() || !plan_ok(scene, plan) {
        return plan.to_vec();
    }
    let n = scene.len();
    let mut best = plan.to_vec();
    loop {
        let mut moves = vec![0usize; n];
        for a in &best {
            moves[a.object] += 1;
        }
        let mut objects: Vec<usize> = (0..n).filter(|&o| moves[o] >= 2).collect();
        objects.sort_by_key(|&o| (usize::MAX - moves[o], o));
        let mut changed = false;
        for o in objects {
            if budget.over() {
                break;
            }
            let judged = judge(scene, &best);
            if let Some(p) = reroute(scene, &best, &judged, o, moves[o], buffers, rng, budget) {
                best = p;
                changed = true;
                // Counts changed: recount before the next object.
                moves.fill(0);
                for a in &best {
                    moves[a.object] += 1;
                }
            }
        }
        if !changed || budget.over() {
            break;
        }
    }
    let stop = || budget.over();
    let best = post_optimise(scene, &best, &stop);
    if best == plan {
        return best;
    }
    if best.len() <= plan.len() && crate::validate::check_plan(scene, &best).is_ok() {
        best
    } else {
        plan.to_vec()
    }
}

/// The bounded repair pass every complete constructive plan gets (with or without
/// `--anytime`): [`repair`] with [`REPAIR_CHECKS`] checks and buffers drawn from `seed`, ended
/// early by the time limit's `deadline` (the wall clock only stops it sooner: without one the
/// pass is the same on every machine); the repaired plan when `better` ranks it first, else
/// `plan`.
pub fn repair_if_better(
    scene: &Scene,
    plan: Vec<Action>,
    seed: u64,
    deadline: Option<Instant>,
    cancel: Option<&AtomicBool>,
    better: &dyn Fn(&[Action], &[Action]) -> bool,
) -> Vec<Action> {
    let mut rng = ChaCha8Rng::seed_from_u64(derive_seed(seed, u64::MAX - 4, 0));
    let mut budget = Budget {
        checks: REPAIR_CHECKS,
        deadline,
        cancel,
    };
    let repaired = repair(
        scene,
        &plan,
        &BufferParams::default(),
        &mut rng,
        &mut budget,
    );
    if better(&repaired, &plan) {
        repaired
    } else {
        plan
    }
}

/// Pulls buffers in (discs; `--anytime`): every object that moves twice or more is taken out of
/// the plan in turn and put back with its fewest-move route ([`insert_route`], no more moves than
/// it had) through the buffers of a fresh jittered grid, those with the shortest detour (start to
/// buffer to goal) first; the new plan is kept when it is no longer, its relocation shorter and
/// it passes the planners' own check. Deep buffers serve long waits but cost relocation; once the
/// plan is built, many waits fit nearer. Returns the plan (the same one when nothing was
/// kept or the validator disagrees).
pub fn pull_in<R: Rng + ?Sized>(
    scene: &Scene,
    plan: &[Action],
    buffers: &BufferParams,
    rng: &mut R,
    budget: &mut Budget,
) -> Vec<Action> {
    if plan.is_empty() || scene.has_boxes() || budget.over() {
        return plan.to_vec();
    }
    let n = scene.len();
    let relocation = |p: &[Action]| p.iter().map(Action::distance).sum::<f64>();
    let mut best = plan.to_vec();
    let mut best_relocation = relocation(&best);
    let mut moves = vec![0usize; n];
    for a in plan {
        moves[a.object] += 1;
    }
    for o in (0..n).filter(|&o| moves[o] >= 2) {
        if budget.over() {
            break;
        }
        let without: Vec<Action> = best.iter().copied().filter(|a| a.object != o).collect();
        let grid = buffer_candidates(scene, o, buffers, rng);
        let judged = judge(scene, &without);
        let others = Others::new(scene, &judged, o);
        let Some(route) = insert_route(scene, &judged, &others, o, &grid, 0, moves[o], budget)
        else {
            continue;
        };
        let new = splice_new(&without, &others, o, &route);
        let new_relocation = relocation(&new);
        if new.len() <= best.len()
            && new_relocation < best_relocation
            && budget.spend(new.len() as u64)
            && plan_ok(scene, &new)
        {
            best = new;
            best_relocation = new_relocation;
        }
    }
    if best != plan && crate::validate::check_plan(scene, &best).is_ok() {
        best
    } else {
        plan.to_vec()
    }
}

/// Candidate checks of one [`pull_in`] pass of [`improve`].
pub const PULL_IN_CHECKS: u64 = 400_000;

/// Slot choices tried per buffer by [`insert_route`] on either leg of a wait.
const INSERT_TRIES: usize = 6;

/// Object `o`'s buffer candidates for [`insert_route`]: the jittered grid, kept where a buffer
/// may stand (clear of obstacles, with its tunnel), nearest detour first.
fn buffer_candidates<R: Rng + ?Sized>(
    scene: &Scene,
    o: usize,
    buffers: &BufferParams,
    rng: &mut R,
) -> Vec<Point> {
    let mut grid = Vec::new();
    jittered_grid(scene, o, buffers, rng, &mut grid);
    let (s, g, r) = (scene.starts[o], scene.goals[o], scene.radii[o]);
    grid.retain(|&p| {
        chosen_position(scene, o, p)
            && (scene.obstacles().is_empty()
                || (scene.disc_clear_of_obstacles(p, r, BUFFER_TOL)
                    && scene.tunnel_clear_of_obstacles(&scene.tunnel(p, o), BUFFER_TOL)))
    });
    let mut keyed: Vec<(u64, Point)> = grid
        .iter()
        .map(|&p| (((p - s).length() + (g - p).length()).to_bits(), p))
        .collect();
    keyed.sort_by_key(|&(k, _)| k);
    keyed.into_iter().map(|(_, p)| p).collect()
}

/// The fewest-move route that puts object `o` back into a plan that does not move it
/// (`judged`, `others` of that plan): one move at a slot where its start is in the way of
/// nothing before and its goal of nothing after; else two, start to a buffer of `grid` at a
/// slot `t1`, buffer to goal at a slot `t2 > t1`, the buffer in the way of nothing in between;
/// else three, through the buffers that serve longest first and then a second buffer. Unlike
/// [`reroute`] every slot a buffer allows is a candidate (a few tries per buffer and leg).
/// Routes of more than `max_moves` moves are not searched (`max_moves` below two: the direct
/// move only). `None` when the budget ends or nothing fits.
#[allow(clippy::too_many_arguments)]
fn insert_route(
    scene: &Scene,
    judged: &[Judged],
    others: &Others,
    o: usize,
    grid: &[Point],
    preferred: usize,
    max_moves: usize,
    budget: &mut Budget,
) -> Option<Route> {
    let m = others.slots();
    let (s, g) = (scene.starts[o], scene.goals[o]);
    let other = |t: usize| &judged[others.index[t]];
    if !budget.spend(m as u64 / 4 + 1) {
        return None;
    }
    let leave_by = (0..m)
        .find(|&t| other(t).blocked_by(scene, o, s, false))
        .unwrap_or(m);
    let arrive_from = (0..m)
        .rev()
        .find(|&t| other(t).blocked_by(scene, o, g, false))
        .map_or(0, |t| t + 1);
    if same_position(s, g, TOL) {
        if leave_by == m && arrive_from == 0 {
            return Some(Vec::new());
        }
    } else if arrive_from <= leave_by {
        for t in arrive_from..=leave_by {
            if !budget.spend(1) {
                return None;
            }
            if others.move_ok(scene, o, t, s, g) {
                return Some(vec![(t, s, g)]);
            }
        }
    }
    if m == 0 {
        return None;
    }
    let leg = Leg {
        scene,
        judged,
        others,
        o,
        arrive_from,
        grid,
        preferred,
    };
    // At most `max_moves` moves: start to a buffer, `shifts` buffer to buffer, to the goal (a
    // longer route would be refused anyway; the chain search spends its checks on routes that
    // can be kept instead of returning the first longer one it finds).
    if max_moves < 2 {
        return None;
    }
    leg.chain(
        s,
        0,
        leave_by.min(m - 1),
        CHAIN_SHIFTS.min(max_moves - 2),
        budget,
    )
}

/// Buffers that serve longest tried as the first of a longer chain, per shift.
const CHAIN_FIRSTS: usize = 3;

/// Shifts (buffer to buffer) a route of [`insert_route`] may make at most.
const CHAIN_SHIFTS: usize = 2;

/// The plan an object is put back into, for the legs of its route through buffers.
struct Leg<'a> {
    scene: &'a Scene,
    judged: &'a [Judged],
    others: &'a Others,
    o: usize,
    /// The first slot at which the object may take its goal.
    arrive_from: usize,
    grid: &'a [Point],
    /// How many buffers at the head of the grid get every slot tried (the object's old ones).
    preferred: usize,
}

impl Leg<'_> {
    /// A route from `from` (left at a slot in `lo..=hi`) to the goal through one buffer, else
    /// through up to `shifts` more: the buffers that serve longest first.
    fn chain(
        &self,
        from: Point,
        lo: usize,
        hi: usize,
        shifts: usize,
        budget: &mut Budget,
    ) -> Option<Route> {
        let m = self.others.slots();
        let mut serving = Vec::new();
        if let Some(route) = self.via_buffer(from, lo, hi, budget, &mut serving)? {
            return Some(route);
        }
        if shifts == 0 {
            return None;
        }
        serving.sort_by_key(|&(e, k, _, _)| (usize::MAX - e, k));
        for &(e1, _, t1, b1) in serving.iter().take(CHAIN_FIRSTS) {
            if t1 + 1 > e1.min(m - 1) {
                continue;
            }
            if let Some(rest) = self.chain(b1, t1 + 1, e1.min(m - 1), shifts - 1, budget) {
                let mut route = vec![(t1, from, b1)];
                route.extend(rest);
                return Some(route);
            }
            if budget.over() {
                return None;
            }
        }
        None
    }

    /// From `from` to a buffer `b` of the grid at a slot `t1` in `lo..=hi` (latest first), then
    /// to the goal at a slot `t2 > t1`, `t2 >= arrive_from`, `b` in the way of nothing in
    /// `t1..t2`. `Some(None)` when nothing fits (with `serving` holding, per buffer entered, the
    /// first slot it is in the way of, its grid index, the slot and the buffer), `None` when
    /// the budget ends.
    fn via_buffer(
        &self,
        from: Point,
        lo: usize,
        hi: usize,
        budget: &mut Budget,
        serving: &mut Vec<(usize, usize, usize, Point)>,
    ) -> Option<Option<Route>> {
        let Leg {
            scene,
            judged,
            others,
            o,
            arrive_from,
            grid,
            preferred,
        } = *self;
        let m = others.slots();
        let g = scene.goals[o];
        let other = |t: usize| &judged[others.index[t]];
        for (k, &b) in grid.iter().enumerate() {
            if budget.over() || !budget.spend(1) {
                return None;
            }
            let blocked = |t: usize| other(t).blocked_by(scene, o, b, true);
            // The object's old buffers get every slot and every stretch tried; the grid's
            // points a few slots of the latest stretch.
            let limit = if k < preferred {
                usize::MAX
            } else {
                INSERT_TRIES
            };
            // Stretches of slots `b` is in the way of nothing at, latest first; `next_blocked`
            // is the first slot after the stretch whose action `b` is in the way of (or `m`):
            // the latest arrival for every departure in the stretch.
            let mut top = hi;
            while top > lo && blocked(top) {
                top -= 1;
            }
            if blocked(top) {
                continue;
            }
            let mut next_blocked = (top + 1..m).find(|&t| blocked(t)).unwrap_or(m);
            let mut entered = false;
            loop {
                let mut tries = 0;
                let mut t1 = top;
                let bottom = loop {
                    let lo2 = arrive_from.max(t1 + 1);
                    tries += 1;
                    if !budget.spend(1) {
                        return None;
                    }
                    if others.move_ok(scene, o, t1, from, b) {
                        if !entered {
                            serving.push((next_blocked, k, t1, b));
                            entered = true;
                        }
                        for t2 in (lo2..=next_blocked).take(limit) {
                            if !budget.spend(1) {
                                return None;
                            }
                            if others.move_ok(scene, o, t2, b, g) {
                                return Some(Some(vec![(t1, from, b), (t2, b, g)]));
                            }
                        }
                    }
                    if tries >= limit || t1 <= lo || blocked(t1 - 1) {
                        break t1;
                    }
                    t1 -= 1;
                };
                // The next stretch below (old buffers only).
                if k >= preferred || bottom <= lo + 1 || !blocked(bottom - 1) {
                    break;
                }
                next_blocked = bottom - 1;
                top = bottom - 1;
                while top > lo && blocked(top) {
                    top -= 1;
                }
                if blocked(top) {
                    break;
                }
            }
        }
        Some(None)
    }
}

/// [`splice`] for an object the plan does not move: its new actions made afresh (discs).
fn splice_new(plan: &[Action], others: &Others, o: usize, route: &Route) -> Vec<Action> {
    let mut out = Vec::with_capacity(others.slots() + route.len());
    let mut r = route.iter().peekable();
    for t in 0..=others.slots() {
        while let Some(&&(slot, from, to)) = r.peek() {
            if slot != t {
                break;
            }
            out.push(Action::new(o, from, to));
            r.next();
        }
        if t < others.slots() {
            out.push(plan[others.index[t]]);
        }
    }
    out
}

/// What [`lns`] did: moves tried, moves whose every object found a route, moves kept (no
/// longer, passing the check), and moves that shortened the plan.
#[derive(Debug, Default, Clone, Copy, PartialEq, Eq)]
pub struct LnsStats {
    /// Ruin-and-recreate moves tried.
    pub tried: u64,
    /// Moves whose objects all found a route again.
    pub rebuilt: u64,
    /// Moves kept (the plan no longer and passing [`plan_ok`]).
    pub kept: u64,
    /// Moves that made the plan shorter.
    pub shorter: u64,
    /// Failed insertions by the object's move count before (1, 2, 3, 4+).
    pub failed: [u64; 5],
}

/// Objects taken out together by one [`lns`] move, at most (the first object and up to this
/// less one of its neighbours). Measured (40 objects, density 8, four scenes, first plans of
/// 78, 91, 69, 90 steps, 2,000,000 checks): one object alone 73, 89, 68, 82; two to four half
/// the time 78, 91, 69, 90 (before the stretch search of old buffers) and 78, 91, 68, 83 a
/// quarter of the time; one in eight 76, 90, 69, 84. Larger groups fail to go back far more
/// often than they find a shorter plan.
const LNS_MAX_OBJECTS: u64 = 1;

/// Moves in a row without a shorter plan after which [`lns`] stops (small scenes run out of
/// new moves long before the checks end).
const LNS_STALL: u64 = 150;

/// Nearest objects among which the partners of a move's first object are drawn.
const LNS_NEIGHBOURS: usize = 8;

/// Ruin and recreate over whole routes (discs; variant `ms-mcts-fvs --anytime`): each move takes
/// out the routes of one object that moves twice or more (three times or more preferred) and of
/// up to [`LNS_MAX_OBJECTS`] less one objects standing near it, puts them back one after the other in a random order,
/// each with its fewest-move route in the plan as it is then ([`insert_route`]), and keeps the
/// new plan when it is no longer and passes the planners' own check ([`plan_ok`]). Equal plans
/// are kept too, so that the search walks across plateaus. Runs until `budget` ends or
/// [`LNS_STALL`] moves in a row found nothing shorter; returns
/// the shortest plan seen, post-optimised, when the validator accepts it, else `plan`.
pub fn lns<R: Rng + ?Sized>(
    scene: &Scene,
    plan: &[Action],
    buffers: &BufferParams,
    rng: &mut R,
    budget: &mut Budget,
    stats: &mut LnsStats,
) -> Vec<Action> {
    if plan.is_empty() || scene.has_boxes() || !plan_ok(scene, plan) {
        return plan.to_vec();
    }
    let n = scene.len();
    let mut best = plan.to_vec();
    let mut current = plan.to_vec();
    let mut moves = vec![0usize; n];
    let mut stall = 0u64;
    while !budget.over() && stall < LNS_STALL {
        stall += 1;
        moves.fill(0);
        for a in &current {
            moves[a.object] += 1;
        }
        let heavy: Vec<usize> = (0..n).filter(|&o| moves[o] >= 3).collect();
        let twice: Vec<usize> = (0..n).filter(|&o| moves[o] >= 2).collect();
        if twice.is_empty() {
            break;
        }
        let draw = rng.next_u64();
        let o = if !heavy.is_empty() && draw % 4 != 0 {
            heavy[(rng.next_u64() % heavy.len() as u64) as usize]
        } else {
            twice[(rng.next_u64() % twice.len() as u64) as usize]
        };
        let draw = rng.next_u64();
        let k = match LNS_MAX_OBJECTS {
            0 | 1 => 1,
            max => 1 + (draw % max) as usize,
        };
        // Partners: among the objects whose start or goal is nearest `o`'s start or goal.
        let near = |j: usize| {
            let (a, b) = (scene.starts[o], scene.goals[o]);
            [scene.starts[j], scene.goals[j]]
                .iter()
                .flat_map(|&q| [(q - a).length(), (q - b).length()])
                .fold(f64::INFINITY, f64::min)
        };
        let mut pool: Vec<(u64, usize)> = (0..n)
            .filter(|&j| j != o)
            .map(|j| (near(j).to_bits(), j))
            .collect();
        pool.sort_unstable();
        pool.truncate(LNS_NEIGHBOURS);
        let mut taken = vec![o];
        while taken.len() < k && !pool.is_empty() {
            let i = (rng.next_u64() % pool.len() as u64) as usize;
            taken.push(pool.swap_remove(i).1);
        }
        // A random order of putting back.
        for i in (1..taken.len()).rev() {
            let j = (rng.next_u64() % (i as u64 + 1)) as usize;
            taken.swap(i, j);
        }
        stats.tried += 1;
        let mut candidate: Vec<Action> = current
            .iter()
            .copied()
            .filter(|a| !taken.contains(&a.object))
            .collect();
        let mut rebuilt = true;
        for &x in &taken {
            // The buffers `x` used before first, then the grid.
            let mut grid: Vec<Point> = current
                .iter()
                .filter(|a| a.object == x && chosen_position(scene, x, a.to))
                .map(|a| a.to)
                .collect();
            let preferred = grid.len();
            grid.extend(buffer_candidates(scene, x, buffers, rng));
            let judged = judge(scene, &candidate);
            let others = Others::new(scene, &judged, x);
            // No route longer than the plan can spare: the move is kept only when the plan is
            // no longer.
            let max_moves = current.len().saturating_sub(candidate.len());
            match insert_route(
                scene, &judged, &others, x, &grid, preferred, max_moves, budget,
            ) {
                Some(route) => candidate = splice_new(&candidate, &others, x, &route),
                None => {
                    stats.failed[moves[x].min(4)] += 1;
                    rebuilt = false;
                    break;
                }
            }
        }
        if !rebuilt || candidate.len() > current.len() {
            continue;
        }
        stats.rebuilt += 1;
        if !budget.spend(candidate.len() as u64) || !plan_ok(scene, &candidate) {
            continue;
        }
        stats.kept += 1;
        if candidate.len() < best.len() {
            stats.shorter += 1;
            stall = 0;
            best = candidate.clone();
        }
        current = candidate;
    }
    // Post-optimisation runs to its end unless the time limit or a stop request ends it (the
    // checks spent do not: the same plan under the same iteration budget).
    let stop = || budget.out_of_time();
    let best = post_optimise(scene, &best, &stop);
    if best.len() <= plan.len() && crate::validate::check_plan(scene, &best).is_ok() {
        best
    } else {
        plan.to_vec()
    }
}

/// How a realised order ranks: complete first, then more objects placed, fewer steps, less
/// relocation (smaller is better).
fn rank(p: &Progress) -> (bool, usize, usize, u64) {
    let placed = p.placed.iter().filter(|&&x| x).count();
    let relocation: f64 = p.actions.iter().map(Action::distance).sum();
    (
        !p.complete(),
        usize::MAX - placed,
        p.actions.len(),
        relocation.to_bits(),
    )
}

/// A local search over event orders of the constructive plan (scenes of more than
/// [`ENUMERATE_SETS_UP_TO`] objects): the set of twice-moving objects is built greedily
/// (`varied` as in [`tight_plan_varied`]), the best of the fixed-style orders (each with near
/// and with deep buffers) is realised, and then, `moves.steps` times, one event moves to another
/// place its precedences allow: one time in `moves.guided_every` on average (never when 0) one
/// that a shift of the current realisation names (the event a buffer was in the way of, to just
/// after the waiting object's arrival, or the arrival to just before that event), else one drawn
/// at random to a place drawn at random. The new order is kept when its realisation ranks no
/// worse (waits end sooner, fewer shifts).
/// `start` (the schedule of the first plan) is a start too when it is of the same set.
/// Returns the best complete plan found (as realised, before post-optimisation).
pub(crate) fn order_search<R: Rng + ?Sized>(
    scene: &Scene,
    buffers: &BufferParams,
    varied: bool,
    moves: OrderMoves,
    start: Option<&Origin>,
    stop: &dyn Fn() -> bool,
    rng: &mut R,
) -> Option<Vec<Action>> {
    let n = scene.len();
    // Disc scenes only (buffers are positions here, not poses).
    if n <= ENUMERATE_SETS_UP_TO || scene.has_boxes() {
        return None;
    }
    let conflicts = Conflicts::new(scene);
    let mut seed_set =
        feedback_vertex_bounds(&precedence_graph(scene), TIGHT_BOUND_SEARCH_NODES).set;
    if varied && !seed_set.is_empty() {
        seed_set.remove((rng.next_u64() % seed_set.len() as u64) as usize);
    }
    let twice = prune(
        &conflicts,
        greedy_set(&conflicts, &seed_set, varied, &mut || rng.next_u64())?,
    );
    let (events, graph) = event_graph(&conflicts, twice)?;
    let m = events.len();
    let mut preds: Vec<Vec<usize>> = vec![Vec::new(); m];
    for (x, targets) in graph.iter().enumerate() {
        for &y in targets {
            preds[y].push(x);
        }
    }
    let mut grids = GridCache::new(n);
    let mut starts: Vec<(Vec<usize>, Choice)> = Vec::new();
    for (fixed, prefer) in (0..FIXED_SCHEDULES).map(style) {
        let order = schedule(scene, &events, &graph, fixed, &mut || 0)?;
        let choice = Choice {
            prefer,
            spread: false,
        };
        starts.push((order, choice));
    }
    // The first plan's own order, its buffers drawn anew and chosen without the random spread.
    if let Some(o) = start.filter(|o| o.twice == twice && o.order.len() == m) {
        let choice = Choice {
            spread: false,
            ..o.choice
        };
        starts.push((o.order.clone(), choice));
    }
    let mut current: Option<(Vec<usize>, Choice, Progress)> = None;
    for (order, choice) in starts {
        // Each start is a whole realisation (tens of ms at 60 objects): `stop` is asked before
        // each, so that a search begun just before the deadline ends within the time limit.
        if stop() {
            break;
        }
        let p = realise(scene, &events, &order, buffers, rng, &mut grids, choice);
        if current.as_ref().is_none_or(|(_, _, c)| rank(&p) < rank(c)) {
            current = Some((order, choice, p));
        }
    }
    // The search keeps the buffers of the best start.
    let (mut order, choice, mut progress) = current?;
    let mut at = vec![0usize; m];
    for _ in 0..moves.steps {
        if stop() || m < 2 {
            break;
        }
        for (k, &x) in order.iter().enumerate() {
            at[x] = k;
        }
        // A guided move takes on one shift of the realisation, as `(from, target)`.
        let shifts = &progress.shifts;
        let every = moves.guided_every;
        let guided = if every > 0 && !shifts.is_empty() && rng.next_u64() % every == 0 {
            let (k, _, t2) = shifts[(rng.next_u64() % shifts.len() as u64) as usize];
            Some(if k < t2 && rng.next_u64() % 2 == 0 {
                (k, t2)
            } else if k < t2 {
                (t2, k)
            } else {
                // Its own tunnel was closed at the arrival: arrive one event sooner.
                (t2, t2.saturating_sub(1))
            })
        } else {
            None
        };
        let from = match guided {
            Some((from, _)) => from,
            None => (rng.next_u64() % m as u64) as usize,
        };
        let x = order[from];
        // Where `x` may go: after its last predecessor, before its first successor (indices
        // in the order with `x` taken out).
        let lo = preds[x].iter().map(|&p| at[p]).filter(|&k| k < from).max();
        let hi = graph[x].iter().map(|&q| at[q]).filter(|&k| k > from).min();
        let lo = lo.map_or(0, |k| k + 1);
        let hi = hi.map_or(m - 1, |k| k - 1);
        if hi <= lo {
            continue;
        }
        let to = match guided {
            Some((_, target)) => target.clamp(lo, hi),
            None => lo + (rng.next_u64() % (hi - lo + 1) as u64) as usize,
        };
        if to == from {
            continue;
        }
        let mut candidate = order.clone();
        candidate.remove(from);
        candidate.insert(to, x);
        let p = realise(scene, &events, &candidate, buffers, rng, &mut grids, choice);
        if rank(&p) <= rank(&progress) {
            order = candidate;
            progress = p;
        }
    }
    progress.complete().then_some(progress.actions)
}

/// Iterations of an iteration budget one restart of [`improve`] stands for, so that
/// `--anytime --iterations N` makes a fixed number of restarts (same seed, same plan).
pub const RESTART_ITERATIONS: u64 = 2_000;

/// Candidate checks of the [`lns`] round that precedes each restart of [`improve`].
pub const LNS_CHECKS: u64 = 2_000_000;

/// Moves of one [`order_search`] restart of [`improve`].
const ORDER_STEPS: u64 = 150;

/// The moves of one [`order_search`]: how many, and one in how many (on average) is guided by
/// a shift (0: none).
#[derive(Debug, Clone, Copy)]
pub(crate) struct OrderMoves {
    pub(crate) steps: u64,
    pub(crate) guided_every: u64,
}

/// One in this many moves of [`order_search`] (on average) is guided by a shift. Six scenes
/// of 60 objects at density 8, `--anytime --time-limit 10`: steps / tight bound 1.313 with no
/// guided moves, 1.294 with one in two, 1.290 with all; six of 32 objects: 1.129, 1.129, 1.137.
const ORDER_GUIDED_EVERY: u64 = 2;

/// What [`improve`] may spend: the wall-clock end, the caller's stop request, and restarts.
pub struct Allowance<'a> {
    /// Wall-clock end.
    pub deadline: Option<Instant>,
    /// The caller's stop request.
    pub cancel: Option<&'a AtomicBool>,
    /// Restarts at most (`None`: until the deadline or the stop request).
    pub restarts: Option<u64>,
}

impl<'a> Allowance<'a> {
    /// A budget of `checks` candidate checks that also ends at the deadline or on request.
    fn budget(&self, checks: u64) -> Budget<'a> {
        Budget {
            checks,
            deadline: self.deadline,
            cancel: self.cancel,
        }
    }
}

/// The anytime improvement of `ms-mcts-fvs`: rounds of an [`lns`] pass on the best plan so far
/// ([`LNS_CHECKS`] checks, discs only; round `k` draws from `derive_seed(seed, u64::MAX - 5,
/// k)`), each followed by a restart of the constructive plan
/// ([`tight_plan_varied`], other greedy sets beyond 16 objects, fresh random schedules and
/// buffers), each post-optimised and [`repair`]ed, until the allowance ends; returns the plan
/// `better` ranks first among `first` and every complete restart (so never worse than
/// `first`). Restart `k` draws from `derive_seed(seed, u64::MAX - 3, k)`. Every new best plan,
/// `first` included, has its buffers pulled in ([`pull_in`], [`PULL_IN_CHECKS`] checks). Every
/// plan it returns other than `first` has passed the validator. `origin`, the schedule `first`
/// was realised from, is one of the starts of the first event-order search.
#[allow(clippy::too_many_arguments)]
pub fn improve(
    scene: &Scene,
    first: Vec<Action>,
    origin: Option<&Origin>,
    tight: &BufferParams,
    max_sets: usize,
    seed: u64,
    allowance: &Allowance,
    better: &dyn Fn(&[Action], &[Action]) -> bool,
) -> (Vec<Action>, u64) {
    let mut k = 0u64;
    // The deadline has passed or a stop was requested (a budget's checks are left aside).
    let over = || allowance.budget(0).out_of_time();
    // Without any budget there is nothing to spend.
    if allowance.deadline.is_none() && allowance.cancel.is_none() && allowance.restarts.is_none() {
        return (first, 0);
    }
    // Every new best plan has its buffers pulled in ([`pull_in`], discs only; pass `j` draws
    // from `derive_seed(seed, u64::MAX - 6, j)`).
    let mut pulls = 0u64;
    let mut pulled = |plan: Vec<Action>| -> Vec<Action> {
        if scene.has_boxes() || over() {
            return plan;
        }
        pulls += 1;
        let mut rng = ChaCha8Rng::seed_from_u64(derive_seed(seed, u64::MAX - 6, pulls));
        let mut budget = allowance.budget(PULL_IN_CHECKS);
        let new = pull_in(
            scene,
            &plan,
            &BufferParams::default(),
            &mut rng,
            &mut budget,
        );
        if better(&new, &plan) { new } else { plan }
    };
    let mut best = pulled(first);
    while allowance.restarts.is_none_or(|r| k < r) && !over() {
        k += 1;
        // First the incumbent improved by ruin and recreate ([`lns`], discs only), then a
        // restart.
        if !scene.has_boxes() {
            let mut rng = ChaCha8Rng::seed_from_u64(derive_seed(seed, u64::MAX - 5, k));
            let mut budget = allowance.budget(LNS_CHECKS);
            let mut stats = LnsStats::default();
            let improved = lns(
                scene,
                &best,
                &BufferParams::default(),
                &mut rng,
                &mut budget,
                &mut stats,
            );
            if better(&improved, &best) {
                best = pulled(improved);
            }
            if over() {
                break;
            }
        }
        let mut rng = ChaCha8Rng::seed_from_u64(derive_seed(seed, u64::MAX - 3, k));
        let stop = || over();
        // Beyond 16 objects every other restart searches event orders (the first one for
        // the first plan's own set and order), the others redraw the constructive plan. (Every
        // restart an order search above 24 objects was better before the deep buffers; with
        // them, redrawing is: 26 objects at density 8, instances 8-23, two restarts: shorter on
        // 6 scenes, longer on 1; 32 and 40 objects, six scenes each, 10 s: 1.175 -> 1.169 of
        // the tight bound.)
        let actions = if scene.len() > ENUMERATE_SETS_UP_TO && k % 2 == 1 {
            let moves = OrderMoves {
                steps: ORDER_STEPS,
                guided_every: ORDER_GUIDED_EVERY,
            };
            order_search(scene, tight, k > 1, moves, origin, &stop, &mut rng)
        } else {
            tight_plan_varied(
                scene,
                tight,
                max_sets,
                allowance.deadline,
                allowance.cancel,
                true,
                &mut rng,
            )
            .filter(Progress::complete)
            .map(|p| p.actions)
        };
        let Some(actions) = actions else {
            continue;
        };
        let actions = post_optimise(scene, &actions, &stop);
        let mut budget = allowance.budget(REPAIR_CHECKS);
        let actions = repair(
            scene,
            &actions,
            &BufferParams::default(),
            &mut rng,
            &mut budget,
        );
        if better(&actions, &best) && crate::validate::check_plan(scene, &actions).is_ok() {
            best = pulled(actions);
        }
    }
    (best, k)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::generate::paper_instance;
    use crate::planner::{PlanOptions, Planner};
    use crate::planners::ms_mcts::{MsMcts, MsMctsConfig};
    use crate::test_scenes::{SWAP, paper_floor};
    use crate::validate::validate;
    use proptest::prelude::*;

    fn moves(steps: u64, guided_every: u64) -> OrderMoves {
        OrderMoves {
            steps,
            guided_every,
        }
    }

    fn budget(checks: u64) -> Budget<'static> {
        Budget {
            checks,
            deadline: None,
            cancel: None,
        }
    }

    fn act(object: usize, from: (f64, f64), to: (f64, f64)) -> Action {
        Action::new(object, Point::new(from.0, from.1), Point::new(to.0, to.1))
    }

    /// The two-disc swap in 5 valid steps: `b` to a needless buffer, `a` through two buffers
    /// (it needs one buffer: 3 steps).
    fn detouring_swap() -> [Action; 5] {
        [
            act(0, (5.0, 5.0), (18.0, 2.0)),
            act(1, (15.0, 5.0), (2.0, 2.0)),
            act(0, (18.0, 2.0), (18.0, 13.0)),
            act(1, (2.0, 2.0), (5.0, 15.0)),
            act(0, (18.0, 13.0), (15.0, 15.0)),
        ]
    }

    #[test]
    fn a_swap_with_needless_detours_is_repaired_to_three_steps() {
        // The two-disc swap needs one buffer (3 steps); this plan takes `b` to a needless
        // buffer and `a` through two buffers (5 steps, valid).
        let s = paper_floor(SWAP);
        let plan = detouring_swap();
        assert!(plan_ok(&s, &plan), "the input plan is valid");
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let out = repair(
            &s,
            &plan,
            &BufferParams::default(),
            &mut rng,
            &mut budget(10_000),
        );
        assert_eq!(validate(&s, &out).unwrap().steps, 3, "{out:?}");
        // No budget: the plan as it was.
        let none = repair(
            &s,
            &plan,
            &BufferParams::default(),
            &mut rng,
            &mut budget(0),
        );
        assert!(none.len() <= plan.len());
        validate(&s, &none).unwrap();
    }

    #[test]
    fn an_invalid_or_empty_plan_is_returned_unchanged() {
        let s = paper_floor(SWAP);
        let bad = [act(0, (5.0, 5.0), (15.0, 15.0))];
        let mut rng = ChaCha8Rng::seed_from_u64(0);
        let out = repair(
            &s,
            &bad,
            &BufferParams::default(),
            &mut rng,
            &mut budget(1000),
        );
        assert_eq!(out, bad.to_vec());
        assert!(
            repair(
                &s,
                &[],
                &BufferParams::default(),
                &mut rng,
                &mut budget(1000)
            )
            .is_empty()
        );
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 12, ..ProptestConfig::default() })]

        /// Repairing a plan of the paper's suite (MS-MCTS without post-optimisation: plans
        /// with detours) gives a plan the validator accepts, never longer, the same for the
        /// same seed.
        #[test]
        fn repairs_are_valid_never_longer_and_reproducible(
            objects in 3usize..=8,
            suite_seed in 0u64..1000,
            index in 0usize..80,
            seed in any::<u64>(),
        ) {
            let scene = paper_instance(objects, suite_seed, index);
            let config = MsMctsConfig { post_optimise: false, ..MsMctsConfig::paper() };
            let planner = MsMcts::new("ms-mcts-no-postopt", config);
            let plan = planner.plan(&scene, &PlanOptions::iterations(50_000), seed).unwrap();
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            let a = repair(&scene, &plan.actions, &BufferParams::default(), &mut rng, &mut budget(20_000));
            let m = validate(&scene, &a).map_err(|v| TestCaseError::fail(v.to_string()))?;
            prop_assert!(m.steps <= plan.actions.len());
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            let b = repair(&scene, &plan.actions, &BufferParams::default(), &mut rng, &mut budget(20_000));
            prop_assert_eq!(a, b);
        }
    }

    /// Scaled instance `index` of 24 objects at density 8 and its first `ms-mcts-fvs` plan.
    fn first_plan_at_density_8(index: usize) -> (Scene, Vec<Action>) {
        let scene = crate::generate::instance(
            &crate::generate::SuiteParams::scaled_density(24, 8.0),
            24,
            0,
            index,
        );
        let planner = crate::registry::planner_by_name("ms-mcts-fvs").unwrap();
        let first = planner
            .plan(&scene, &PlanOptions::iterations(8000), 0)
            .unwrap()
            .actions;
        (scene, first)
    }

    #[test]
    fn pull_in_shortens_relocation_without_adding_steps() {
        // The first plan of a scaled scene at density 8 waits in deep buffers; pulled in, some
        // waits fit nearer (measured: relocation 650.0 -> 624.8, same steps).
        let (scene, first) = first_plan_at_density_8(1);
        let relocation = |p: &[Action]| p.iter().map(Action::distance).sum::<f64>();
        let run = |checks| {
            let mut rng = ChaCha8Rng::seed_from_u64(2);
            pull_in(
                &scene,
                &first,
                &BufferParams::default(),
                &mut rng,
                &mut budget(checks),
            )
        };
        let out = run(PULL_IN_CHECKS);
        validate(&scene, &out).unwrap();
        assert!(out.len() <= first.len(), "{} vs {}", out.len(), first.len());
        assert!(
            relocation(&out) < 0.99 * relocation(&first),
            "{} vs {}",
            relocation(&out),
            relocation(&first)
        );
        assert_eq!(run(PULL_IN_CHECKS), out, "same seed, same plan");
        // No budget: the plan as it was.
        assert_eq!(run(0), first);
    }

    #[test]
    fn lns_shortens_a_first_plan_that_repair_leaves_as_it_is() {
        // A scaled scene at density 8 (measured): the first plan of ms-mcts-fvs has 42 steps
        // (tight bound 36); more repair keeps 42, ruin and recreate finds 39.
        let (scene, first) = first_plan_at_density_8(2);
        let params = BufferParams::default();
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let repaired = repair(&scene, &first, &params, &mut rng, &mut budget(300_000));
        assert_eq!(repaired.len(), first.len(), "repair finds nothing more");
        let run = || {
            let mut rng = ChaCha8Rng::seed_from_u64(1);
            let mut stats = LnsStats::default();
            let out = lns(
                &scene,
                &first,
                &params,
                &mut rng,
                &mut budget(2_000_000),
                &mut stats,
            );
            (out, stats)
        };
        let (out, stats) = run();
        validate(&scene, &out).unwrap();
        assert!(out.len() < first.len(), "{} vs {}", out.len(), first.len());
        assert!(
            stats.shorter >= 1 && stats.kept >= stats.shorter,
            "{stats:?}"
        );
        assert_eq!(run().0, out, "same seed, same plan");
        // No budget: the plan as it was.
        let mut stats = LnsStats::default();
        assert_eq!(
            lns(
                &scene,
                &first,
                &params,
                &mut rng,
                &mut budget(0),
                &mut stats
            ),
            first
        );
    }

    #[test]
    fn insert_route_keeps_within_the_moves_it_may_take() {
        // A scaled scene at density 8: in its first plan, objects moving three times taken
        // out and put back find three-move routes when uncapped; with a cap of two moves each
        // finds two moves or nothing, and with none, nothing.
        let (scene, first) = first_plan_at_density_8(2);
        let params = BufferParams::default();
        let mut moves = vec![0usize; scene.len()];
        for a in &first {
            moves[a.object] += 1;
        }
        let mut longer = 0;
        for o in (0..scene.len()).filter(|&o| moves[o] == 3) {
            let without: Vec<Action> = first.iter().copied().filter(|a| a.object != o).collect();
            let judged = judge(&scene, &without);
            let others = Others::new(&scene, &judged, o);
            let mut grid: Vec<Point> = first
                .iter()
                .filter(|a| a.object == o && chosen_position(&scene, o, a.to))
                .map(|a| a.to)
                .collect();
            let preferred = grid.len();
            let mut rng = ChaCha8Rng::seed_from_u64(o as u64);
            grid.extend(buffer_candidates(&scene, o, &params, &mut rng));
            let route = |cap: usize| {
                let mut b = budget(2_000_000);
                insert_route(&scene, &judged, &others, o, &grid, preferred, cap, &mut b)
            };
            let free = route(usize::MAX);
            if free.as_ref().is_some_and(|f| f.len() > 2) {
                longer += 1;
            }
            if let Some(r) = route(2) {
                assert!(r.len() <= 2, "{r:?}");
            }
            assert!(route(0).is_none_or(|r| r.is_empty()));
        }
        assert!(
            longer >= 1,
            "no object needing three moves: the cap is not exercised"
        );
    }

    #[test]
    fn lns_puts_a_detouring_swap_back_to_three_steps() {
        let s = paper_floor(SWAP);
        let plan = detouring_swap();
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let mut stats = LnsStats::default();
        let out = lns(
            &s,
            &plan,
            &BufferParams::default(),
            &mut rng,
            &mut budget(200_000),
            &mut stats,
        );
        assert_eq!(validate(&s, &out).unwrap().steps, 3, "{out:?} {stats:?}");
    }

    #[test]
    fn guided_moves_take_shifts_out_of_an_event_order() {
        // 40 objects at density 8 (measured, 150 moves each, no other start): 103 steps with
        // every move drawn at random, 98 with one in two guided by a shift. (Six such scenes:
        // 470 -> 467 steps in all; six of 60 objects: 736 -> 727.)
        let s = crate::generate::instance(
            &crate::generate::SuiteParams::scaled_density(40, 8.0),
            40,
            0,
            3,
        );
        let params = BufferParams {
            spacing: 0.5,
            ..BufferParams::default()
        };
        let run = |every| {
            let mut rng = ChaCha8Rng::seed_from_u64(5);
            order_search(
                &s,
                &params,
                false,
                moves(150, every),
                None,
                &|| false,
                &mut rng,
            )
            .expect("a complete plan (measured)")
        };
        let (random, guided) = (run(0), run(ORDER_GUIDED_EVERY));
        validate(&s, &guided).unwrap();
        assert!(
            guided.len() < random.len(),
            "{} vs {}",
            guided.len(),
            random.len()
        );
    }

    #[test]
    fn order_search_plans_are_valid_and_reproducible() {
        let s = crate::generate::instance(&crate::generate::SuiteParams::scaled(17), 17, 0, 1);
        let params = BufferParams {
            spacing: 0.5,
            ..BufferParams::default()
        };
        let run = || {
            let mut rng = ChaCha8Rng::seed_from_u64(5);
            order_search(&s, &params, true, moves(6, 2), None, &|| false, &mut rng)
        };
        let a = run().expect("a complete plan on this instance (measured)");
        validate(&s, &a).unwrap();
        assert_eq!(Some(a), run());
        // Up to 16 objects the sets are enumerated instead.
        let small = paper_instance(6, 0, 0);
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let none = order_search(
            &small,
            &params,
            false,
            moves(6, 2),
            None,
            &|| false,
            &mut rng,
        );
        assert!(none.is_none());
    }
}
