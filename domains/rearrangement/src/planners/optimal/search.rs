//! The iterative-deepening search over arrangements: the depth-first search below a bound, with
//! its budget and transposition table, and [`search`], which raises the bound until a plan is
//! found and then settles the tie-break.

use std::collections::HashMap;
use std::time::Instant;

use crate::execution::execute_action;
use crate::geometry::Point;
use crate::plan::Action;
use crate::planner::PlanOptions;
use crate::scene::Scene;

use super::candidates::{Candidates, GOAL, START};
use super::cost::{COST_EPS, Cost, PlanCost, move_lower_bound, plan_cost};
use super::heuristic::{distance_lower_bound, fvs_grows};
use super::rules::{Heuristic, Key, State, bit_of};

/// A fast hasher for arrangements (multiply-rotate over 8-byte words; the keys are small
/// integers, not adversarial input).
#[derive(Default, Clone, Copy)]
struct KeyHasher(u64);

impl std::hash::Hasher for KeyHasher {
    fn finish(&self) -> u64 {
        self.0
    }
    fn write(&mut self, bytes: &[u8]) {
        for chunk in bytes.chunks(8) {
            let mut w = [0u8; 8];
            w[..chunk.len()].copy_from_slice(chunk);
            self.0 = (self.0.rotate_left(23) ^ u64::from_le_bytes(w))
                .wrapping_mul(0x9E37_79B9_7F4A_7C15);
        }
    }
}

/// A map keyed by arrangements.
type KeyMap<V> = HashMap<Key, V, std::hash::BuildHasherDefault<KeyHasher>>;

/// Entries each table of the search holds at most (allocated once, so that no table grows, and
/// rehashes, while the clock runs); past it, arrangements are no longer remembered, which costs
/// time but not exactness.
const TABLE_ENTRIES: usize = 1 << 20;

/// One move of the search: object, from slot, to slot.
pub(super) type Move = (u8, u16, u16);

/// The depth-first search with its budget and transposition table.
struct Search<'a> {
    h: Heuristic<'a>,
    options: &'a PlanOptions,
    deadline: Option<Instant>,
    nodes: u64,
    /// Heuristic evaluations (the clock is read every 512).
    estimates: u64,
    /// Executed lengths computed (the clock is read every 64).
    executions: u64,
    table: KeyMap<(u16, Cost)>,
    hcache: KeyMap<u16>,
    path: Vec<Move>,
    /// The best plan found by the current phase and its distances.
    found: Option<(Vec<Move>, Cost)>,
    /// Where every object stands (the points of its slots; the starts at first, as
    /// [`execute`] replays a plan).
    arrangement: Vec<Point>,
    /// The angle of every object (its slot's; 0 for a disc).
    angles: Vec<f64>,
    stopped: bool,
    /// Distance phase: prune by distance against `found`.
    by_distance: bool,
}

impl Search<'_> {
    /// Counts a node; false once the budget has ended (checked every 32 nodes for the clock and
    /// the cancel flag).
    fn tick(&mut self) -> bool {
        if self.stopped {
            return false;
        }
        self.nodes += 1;
        if self.options.iterations.is_some_and(|n| self.nodes > n)
            || (self.nodes % 32 == 0 && self.out_of_time())
        {
            self.stopped = true;
        }
        !self.stopped
    }

    /// Whether the deadline has passed or a stop was requested.
    fn out_of_time(&self) -> bool {
        self.options.cancelled() || self.deadline.is_some_and(|d| Instant::now() >= d)
    }

    fn estimate(&mut self, st: &State) -> usize {
        if let Some(&v) = self.hcache.get(&st.slot) {
            return v as usize;
        }
        let v = self.h.estimate(st);
        self.estimates += 1;
        if self.estimates % 512 == 0 && !self.stopped && self.out_of_time() {
            self.stopped = true;
        }
        if self.hcache.len() < TABLE_ENTRIES {
            self.hcache.insert(st.slot, v as u16);
        }
        v
    }

    /// The distances of the move of object `i` from slot `from` to slot `to` (`st` is the
    /// arrangement after it, `self.arrangement` the one before), or `None` when a plan through
    /// it cannot beat the best found (`so_far`: the distances up to here): first with
    /// [`move_lower_bound`], then with the executed length itself (the free reach in this
    /// arrangement, as [`execute`] computes it for the plan).
    fn move_cost(
        &mut self,
        st: &State,
        i: usize,
        from: u16,
        to: u16,
        so_far: &Cost,
    ) -> Option<Cost> {
        let (sa, sb) = (self.h.slot(i, from), self.h.slot(i, to));
        let (a, b) = (sa.point, sb.point);
        let relocation = (b - a).length();
        let rest = distance_lower_bound(&self.h, st);
        let best = self.found.as_ref().map(|(_, c)| *c);
        let mut c = Cost {
            executed: move_lower_bound(self.h.scene, a, b),
            relocation,
        };
        if best.is_some_and(|best| so_far.plus(&c).plus(&rest).cannot_beat(&best)) {
            return None;
        }
        let action = if self.h.cand.halves[i].is_some() {
            Action::posed(i, a, sa.angle, b, sb.angle)
        } else {
            Action::new(i, a, b)
        };
        c.executed = execute_action(self.h.scene, &self.arrangement, &self.angles, &action).length;
        // Executions cost up to a few tens of microseconds each: the clock is read every 64.
        self.executions += 1;
        if self.executions % 64 == 0 && !self.stopped && self.out_of_time() {
            self.stopped = true;
        }
        if best.is_some_and(|best| so_far.plus(&c).plus(&rest).cannot_beat(&best)) {
            return None;
        }
        Some(c)
    }

    /// Depth-first below `bound` steps from `st` at depth `g` (distances `cost` so far), the
    /// last move by object `last` (`u8::MAX`: none). In the step phase it stops at the first
    /// plan; in the distance phase it keeps the plan of least distance.
    fn dfs(
        &mut self,
        st: &mut State,
        g: usize,
        cost: Cost,
        last: u8,
        bound: usize,
        hint: Option<usize>,
    ) -> bool {
        let hv = match hint {
            Some(h) => {
                debug_assert_eq!(h, self.h.estimate(st), "the exact estimate after a move");
                h
            }
            None => self.estimate(st),
        };
        if self.stopped || g + hv > bound {
            return false;
        }
        if self.by_distance
            && let Some((_, best)) = &self.found
            && cost
                .plus(&distance_lower_bound(&self.h, st))
                .cannot_beat(best)
        {
            return false;
        }
        if hv == 0 && st.at_goal.count_ones() as usize == self.h.n {
            let better = self.found.as_ref().is_none_or(|(_, d)| cost.better_than(d));
            if better {
                self.found = Some((self.path.clone(), cost));
            }
            return !self.by_distance;
        }
        let key = st.slot;
        if let Some(&(g0, c0)) = self.table.get(&key)
            && g0 as usize <= g
            && (!self.by_distance
                || (c0.executed <= cost.executed + COST_EPS
                    && c0.relocation <= cost.relocation + COST_EPS))
        {
            return false;
        }
        if self.table.len() < TABLE_ENTRIES || self.table.contains_key(&key) {
            self.table.insert(key, (g as u16, cost));
        }
        if !self.tick() {
            return false;
        }
        let n = self.h.n;
        let parts = self.h.parts(st);
        let mut memo: Vec<((u64, u64), bool)> = Vec::new();
        // Goal moves first, then the others.
        for pass in 0..2 {
            for i in 0..n {
                if i as u8 == last || !self.h.can_pick(st, i) {
                    continue;
                }
                let leaving = if pass == 1 {
                    let l = self.h.leaving(&parts, i);
                    if g + 1 + l.bound() > bound {
                        continue;
                    }
                    Some(l)
                } else {
                    None
                };
                memo.clear();
                let refused = self.h.refused_by_buffers(st, i);
                let from = st.slot[i];
                let home = self.h.home >> i & 1 == 1;
                let targets: Box<dyn Iterator<Item = u16>> = if pass == 0 {
                    Box::new(std::iter::once(GOAL))
                } else {
                    Box::new(
                        std::iter::once(START)
                            .filter(move |_| !home)
                            .chain(2..self.h.cand.len(i) as u16),
                    )
                };
                for to in targets {
                    if to == from {
                        continue;
                    }
                    let lb = leaving
                        .as_ref()
                        .map(|l| (l, self.h.after_move(&parts, i, l, to)));
                    if lb.is_some_and(|(_, b)| g + 1 + b > bound)
                        || bit_of(&refused, to)
                        || !self.h.can_place_fixed(st, i, to)
                    {
                        continue;
                    }
                    st.set(i, to);
                    // Away from the goal, the estimate afterwards is the bound or one more:
                    // settled here with one feedback-vertex-set test per distinct set of
                    // edges of `i` (many targets share them).
                    let hint = lb.map(|(l, b)| {
                        let edges = self.h.edges_of(st, i);
                        let grows = match memo.iter().find(|m| m.0 == edges) {
                            Some(m) => m.1,
                            None => {
                                let grows = fvs_grows(&parts, i, edges, l.fvs);
                                memo.push((edges, grows));
                                grows
                            }
                        };
                        b + usize::from(grows)
                    });
                    if hint.is_some_and(|h| g + 1 + h > bound) {
                        st.set(i, from);
                        continue;
                    }
                    let step = if self.by_distance {
                        match self.move_cost(st, i, from, to, &cost) {
                            Some(c) => c,
                            None => {
                                st.set(i, from);
                                continue;
                            }
                        }
                    } else {
                        Cost::default()
                    };
                    self.path.push((i as u8, from, to));
                    self.arrangement[i] = self.h.slot(i, to).point;
                    self.angles[i] = self.h.slot(i, to).angle;
                    let done = self.dfs(st, g + 1, cost.plus(&step), i as u8, bound, hint);
                    self.arrangement[i] = self.h.slot(i, from).point;
                    self.angles[i] = self.h.slot(i, from).angle;
                    self.path.pop();
                    st.set(i, from);
                    if done {
                        return true;
                    }
                    if self.stopped {
                        return false;
                    }
                }
            }
        }
        false
    }
}

/// The actions of a move list (a box's with the angles of its slots).
pub(super) fn actions_of(cand: &Candidates, moves: &[Move]) -> Vec<Action> {
    moves
        .iter()
        .map(|&(i, from, to)| {
            let i = i as usize;
            let (a, b) = (&cand.slots[i][from as usize], &cand.slots[i][to as usize]);
            if cand.halves[i].is_some() {
                Action::posed(i, a.point, a.angle, b.point, b.angle)
            } else {
                Action::new(i, a.point, b.point)
            }
        })
        .collect()
}

/// What [`search`] does.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mode {
    /// Only the fewest steps (below the upper bound).
    Steps,
    /// The fewest steps, then the tie-break at that depth.
    StepsThenTieBreak,
    /// Only the tie-break at the upper bound's steps (known to be the fewest over the set).
    TieBreak,
}

/// What a search over the candidate set found.
#[derive(Debug, Clone, PartialEq)]
pub struct SearchResult {
    /// The plan with the fewest steps (then least distance) found, if any beat the upper bound.
    pub actions: Option<Vec<Action>>,
    /// No plan over the candidates has fewer steps than this.
    pub lower: usize,
    /// Whether the search settled the fewest steps (exhausted every shorter length).
    pub steps_settled: bool,
    /// Whether the distance tie-break was searched to the end.
    pub distance_settled: bool,
    /// The heuristic at the start (a bound for every plan, not only over the candidates).
    pub root: usize,
    /// Nodes expanded.
    pub nodes: u64,
}

/// IDA* over the candidate set of `scene`, for a plan of fewer steps than `upper` (a plan of
/// `upper` steps and distance `upper_distance` is known); then, at the fewest steps, the plan of
/// least distance (below `upper_distance` when the known plan has as many steps).
pub fn search(
    scene: &Scene,
    cand: &Candidates,
    upper: Option<PlanCost>,
    options: &PlanOptions,
    deadline: Option<Instant>,
    mode: Mode,
) -> SearchResult {
    let h = Heuristic::new(scene, cand);
    let mut s = Search {
        h,
        options,
        deadline,
        nodes: 0,
        estimates: 0,
        executions: 0,
        table: KeyMap::with_capacity_and_hasher(TABLE_ENTRIES, Default::default()),
        hcache: KeyMap::with_capacity_and_hasher(TABLE_ENTRIES, Default::default()),
        path: Vec::new(),
        found: None,
        arrangement: scene.starts.clone(),
        angles: (0..scene.len())
            .map(|i| super::candidates::start_angle(scene, i))
            .collect(),
        stopped: false,
        by_distance: false,
    };
    let mut st = State::start(scene);
    let root = s.estimate(&st);
    let (ub, ub_cost) = upper.map_or(
        (
            usize::MAX,
            Cost {
                executed: f64::INFINITY,
                relocation: f64::INFINITY,
            },
        ),
        |u| (u.steps, u.cost),
    );
    let mut lower = root;
    let mut best: Option<(Vec<Move>, Cost)> = None;
    let mut settled = false;
    if mode == Mode::TieBreak {
        // The fewest steps are `ub`, settled by an earlier search over this set.
        lower = ub;
        settled = ub != usize::MAX;
    }
    // Steps: every bound from the root estimate up, each exhausted before the next.
    let mut bound = root;
    while mode != Mode::TieBreak && bound < ub {
        s.table.clear();
        s.found = None;
        s.dfs(&mut st, 0, Cost::default(), u8::MAX, bound, None);
        if let Some((m, _)) = s.found.take() {
            // The step phase does not add up distances: the plan's own.
            let c = plan_cost(scene, &actions_of(cand, &m)).cost;
            best = Some((m, c));
            // Every shorter length was exhausted before this one.
            lower = bound;
            settled = true;
            break;
        }
        if s.stopped {
            break;
        }
        lower = bound + 1;
        bound += 1;
    }
    if best.is_none() && !s.stopped && lower >= ub {
        settled = true;
    }
    // Distance at the fewest steps.
    let mut distance_settled = false;
    if mode != Mode::Steps && settled && !s.stopped {
        let steps = lower;
        let incumbent = match &best {
            Some((m, d)) => Some((m.clone(), *d)),
            None if steps == ub => Some((Vec::new(), ub_cost)),
            None => None,
        };
        s.by_distance = true;
        s.table.clear();
        s.found = incumbent;
        s.dfs(&mut st, 0, Cost::default(), u8::MAX, steps, None);
        distance_settled = !s.stopped;
        if let Some((m, d)) = s.found.take()
            && (!m.is_empty() || steps == 0)
            && best.as_ref().is_none_or(|(_, bd)| d.better_than(bd))
        {
            best = Some((m, d));
        }
    }
    SearchResult {
        actions: best.map(|(m, _)| actions_of(cand, &m)),
        lower,
        steps_settled: settled,
        distance_settled,
        root,
        nodes: s.nodes,
    }
}
