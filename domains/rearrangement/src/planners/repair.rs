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
//! The work is counted in candidate checks ([`Budget`]), never in seconds, so that a capped
//! repair gives the same plan on every machine.

use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use rand::Rng;
use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::SeedableRng;

use crate::bounds::{TIGHT_BOUND_SEARCH_NODES, feedback_vertex_bounds, precedence_graph};
use crate::geometry::{BUFFER_TOL, Point, TOL, Tunnel, discs_overlap, same_position};
use crate::plan::Action;
use crate::planners::check::{action_ok, chosen_position, plan_ok};
use crate::planners::fvs::{
    Conflicts, ENUMERATE_SETS_UP_TO, GridCache, Progress, Style, event_graph, greedy_set, prune,
    realise, schedule, tight_plan_varied,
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
        self.checks == 0
            || self.deadline.is_some_and(|d| Instant::now() >= d)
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
    let mut grid = Vec::new();
    jittered_grid(scene, o, buffers, rng, &mut grid);
    let r = scene.radii[o];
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
    let lows: Vec<usize> = (0..=leave_by.min(m)).rev().take(SLOT_SPREAD + 1).collect();
    for (_, b) in keyed {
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
    // Routes are re-planned for discs; a plan of a scene with boxes is left as it is.
    if plan.is_empty() || scene.has_boxes() || !plan_ok(scene, plan) {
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
    if best.len() <= plan.len() && crate::validate::validate(scene, &best).is_ok() {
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
/// (`varied` as in [`tight_plan_varied`]), the best of the fixed-style orders is realised, and
/// then, `steps` times, one event drawn at random moves to another place its precedences allow;
/// the new order is kept when its realisation ranks no worse (waits end sooner, fewer shifts).
/// Returns the best complete plan found (as realised, before post-optimisation).
pub fn order_search<R: Rng + ?Sized>(
    scene: &Scene,
    buffers: &BufferParams,
    varied: bool,
    steps: u64,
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
    let mut current: Option<(Vec<usize>, Progress)> = None;
    for style in [Style::ShortWaits, Style::LeaveLate, Style::LeaveEarly] {
        let order = schedule(scene, &events, &graph, style, &mut || 0)?;
        let p = realise(scene, &events, &order, buffers, rng, &mut grids, false);
        if current.as_ref().is_none_or(|(_, c)| rank(&p) < rank(c)) {
            current = Some((order, p));
        }
    }
    let (mut order, mut progress) = current?;
    let mut at = vec![0usize; m];
    for _ in 0..steps {
        if stop() || m < 2 {
            break;
        }
        for (k, &x) in order.iter().enumerate() {
            at[x] = k;
        }
        let from = (rng.next_u64() % m as u64) as usize;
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
        let to = lo + (rng.next_u64() % (hi - lo + 1) as u64) as usize;
        if to == from {
            continue;
        }
        let mut candidate = order.clone();
        candidate.remove(from);
        candidate.insert(to, x);
        let p = realise(scene, &events, &candidate, buffers, rng, &mut grids, false);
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

/// Moves of one [`order_search`] restart of [`improve`].
const ORDER_STEPS: u64 = 150;

/// What [`improve`] may spend: the wall-clock end, the caller's stop request, and restarts.
pub struct Allowance<'a> {
    /// Wall-clock end.
    pub deadline: Option<Instant>,
    /// The caller's stop request.
    pub cancel: Option<&'a AtomicBool>,
    /// Restarts at most (`None`: until the deadline or the stop request).
    pub restarts: Option<u64>,
}

/// The anytime improvement of `ms-mcts-fvs`: restarts of the constructive plan
/// ([`tight_plan_varied`], other greedy sets beyond 16 objects, fresh random schedules and
/// buffers), each post-optimised and [`repair`]ed, until the allowance ends; returns the plan
/// `better` ranks first among `first` and every complete restart (so never worse than
/// `first`). Restart `k` draws from `derive_seed(seed, u64::MAX - 3, k)`. Every plan it returns
/// other than `first` has passed the validator.
pub fn improve(
    scene: &Scene,
    first: Vec<Action>,
    tight: &BufferParams,
    max_sets: usize,
    seed: u64,
    allowance: &Allowance,
    better: &dyn Fn(&[Action], &[Action]) -> bool,
) -> (Vec<Action>, u64) {
    let mut best = first;
    let mut k = 0u64;
    let over = || {
        allowance.deadline.is_some_and(|d| Instant::now() >= d)
            || allowance.cancel.is_some_and(|c| c.load(Ordering::Relaxed))
    };
    // Without any budget there is nothing to spend.
    if allowance.deadline.is_none() && allowance.cancel.is_none() && allowance.restarts.is_none() {
        return (best, 0);
    }
    while allowance.restarts.is_none_or(|r| k < r) && !over() {
        k += 1;
        let mut rng = ChaCha8Rng::seed_from_u64(derive_seed(seed, u64::MAX - 3, k));
        let stop = || over();
        // Beyond 16 objects every other restart searches event orders (the first one for
        // the first plan's own set).
        let actions = if scene.len() > ENUMERATE_SETS_UP_TO && k % 2 == 1 {
            order_search(scene, tight, k > 1, ORDER_STEPS, &stop, &mut rng)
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
        let mut budget = Budget {
            checks: REPAIR_CHECKS,
            deadline: allowance.deadline,
            cancel: allowance.cancel,
        };
        let actions = repair(
            scene,
            &actions,
            &BufferParams::default(),
            &mut rng,
            &mut budget,
        );
        if better(&actions, &best) && crate::validate::validate(scene, &actions).is_ok() {
            best = actions;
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

    #[test]
    fn a_swap_with_needless_detours_is_repaired_to_three_steps() {
        // The two-disc swap needs one buffer (3 steps); this plan takes `b` to a needless
        // buffer and `a` through two buffers (5 steps, valid).
        let s = paper_floor(SWAP);
        let plan = [
            act(0, (5.0, 5.0), (18.0, 2.0)),
            act(1, (15.0, 5.0), (2.0, 2.0)),
            act(0, (18.0, 2.0), (18.0, 13.0)),
            act(1, (2.0, 2.0), (5.0, 15.0)),
            act(0, (18.0, 13.0), (15.0, 15.0)),
        ];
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

    #[test]
    fn order_search_plans_are_valid_and_reproducible() {
        let s = crate::generate::instance(&crate::generate::SuiteParams::scaled(17), 17, 0, 1);
        let params = BufferParams {
            spacing: 0.5,
            ..BufferParams::default()
        };
        let run = || {
            let mut rng = ChaCha8Rng::seed_from_u64(5);
            order_search(&s, &params, true, 6, &|| false, &mut rng)
        };
        let a = run().expect("a complete plan on this instance (measured)");
        validate(&s, &a).unwrap();
        assert_eq!(Some(a), run());
        // Up to 16 objects the sets are enumerated instead.
        let small = paper_instance(6, 0, 0);
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        assert!(order_search(&small, &params, false, 6, &|| false, &mut rng).is_none());
    }
}
