//! The search's heuristic: a lower bound on the steps from an arrangement to the goal (objects
//! off their goal, the minimum feedback vertex set of their precedence graph, two for every
//! object at its goal in the way), its incremental form after a move, and the lower bound on the
//! distances still to come.

use super::candidates::GOAL;
use super::cost::{Cost, move_lower_bound};
use super::feedback::{has_fvs, min_fvs};
use super::rules::{BLOCKED, BLOCKS, Heuristic, MAX_SEARCH_OBJECTS, State};

impl Heuristic<'_> {
    /// A lower bound on the steps of any plan, over the same moves, from `st` to the goal:
    /// `off + fvs + 2 * blocking`.
    ///
    /// *Off.* Every object away from its goal moves at least once.
    ///
    /// *Fvs* (the tight bound, with current positions in place of the starts). Edge `i -> j`
    /// between two objects away from their goal when `i` where it stands now blocks `j`'s
    /// tunnel where `j` stands now, blocks `T(g_j)` or overlaps `g_j`, or `g_j` blocks the
    /// tunnel of `i` where it stands now or `T(g_i)`. If both move only once (from here to their
    /// goal), `i` must move before `j`: `j`'s pick (or its placing at `g_j`) needs `i` gone from
    /// where it stands, and `i`'s pick (or placing) needs `g_j` still free. So the objects that
    /// move once induce an acyclic subgraph, and the others, a feedback vertex set, move at
    /// least twice: one more step each. The predicates are the move rules' own (the judge's
    /// tolerance between fixed positions, the buffer margin where a buffer is involved), so an
    /// edge means the move really is refused.
    ///
    /// *Blocking.* An object `k` at its goal that blocks the tunnel of an object `j` away from
    /// its goal, where `j` stands now or at `g_j`, must be away from its goal when `j` is picked
    /// (first move of `j`) or placed at its goal (last move of `j`), and is back at its goal at
    /// the end: it moves at least twice. These objects are not in the graph (they are at their
    /// goal), so their moves add to the other two terms.
    pub(super) fn estimate(&self, st: &State) -> usize {
        let p = self.parts(st);
        let blocking = p.goal_block | p.pick_block.iter().fold(0, |m, b| m | b);
        p.off.count_ones() as usize
            + min_fvs(&p.out[..self.n], p.off)
            + 2 * blocking.count_ones() as usize
    }

    /// The terms of [`Heuristic::estimate`]: objects off their goal, the precedence graph among
    /// them, and the objects at their goal in the way of a pick (per object picked) or of a
    /// placing at a goal.
    pub(super) fn parts(&self, st: &State) -> Parts {
        let all = (1u64 << self.n) - 1;
        let off = all & !st.at_goal;
        let mut parts = Parts {
            off,
            out: [0; MAX_SEARCH_OBJECTS],
            pick_block: [0; MAX_SEARCH_OBJECTS],
            goal_block: 0,
            at_goal: st.at_goal,
        };
        let mut bits = off;
        while bits != 0 {
            let i = bits.trailing_zeros() as usize;
            bits &= bits - 1;
            let p = st.slot[i];
            let s = self.slot(i, p);
            let g = self.slot(i, GOAL);
            let mut row = (s.blk_g | s.ov_g | s.by_g | g.by_g) & off;
            row |= s.blk_s & off & st.at_start;
            let mut buf = off & st.in_buffer & !(1 << i);
            while buf != 0 {
                let j = buf.trailing_zeros() as usize;
                buf &= buf - 1;
                if row >> j & 1 == 0 && self.rel(BLOCKED, j, st.slot[j], i, p) {
                    row |= 1 << j;
                }
            }
            parts.out[i] = row & !(1 << i);
            parts.pick_block[i] = s.by_g & st.at_goal;
            parts.goal_block |= g.by_g & st.at_goal;
        }
        parts
    }

    /// A lower bound on [`Heuristic::estimate`] after any move of object `i` that does not take
    /// it to its goal, from the terms at `st`. If `i` is off its goal it stays off, and the
    /// graph afterwards contains the graph without `i` (the other objects' edges do not depend
    /// on `i`), and every object that blocks a pick of another object or a placing at a goal
    /// still does. If `i` is at its goal it becomes off: one more object off, a graph that
    /// contains the present one, and the blocking objects other than `i` still blocking.
    ///
    /// Returned as its terms ([`Leaving`], the bound [`Leaving::bound`]). When `i` is at its
    /// goal, its own goal's blockers join `blocking`: it is off its goal afterwards, and its
    /// goal blocks what it blocks.
    pub(super) fn leaving(&self, p: &Parts, i: usize) -> Leaving {
        let bit = 1u64 << i;
        if p.off & bit != 0 {
            let mut blocking = p.goal_block;
            for (j, b) in p.pick_block[..self.n].iter().enumerate() {
                if j != i {
                    blocking |= b;
                }
            }
            Leaving {
                off: p.off.count_ones() as usize,
                fvs: min_fvs(&p.out[..self.n], p.off & !bit),
                blocking,
            }
        } else {
            let own_goal = self.slot(i, GOAL).by_g & p.at_goal;
            let blocking =
                (p.goal_block | p.pick_block.iter().fold(0, |m, b| m | b) | own_goal) & !bit;
            Leaving {
                off: p.off.count_ones() as usize + 1,
                fvs: min_fvs(&p.out[..self.n], p.off),
                blocking,
            }
        }
    }

    /// A lower bound on [`Heuristic::estimate`] after the move of object `i` to slot `q` (not
    /// its goal), from `l = self.leaving(p, i)`: the terms of [`Heuristic::leaving`], and
    /// in addition the objects at their goal (after the move) whose position blocks the tunnel
    /// of `i` at `q` (they block its next pick, and count two each in the estimate afterwards).
    /// Every other term of the estimate afterwards is the same as in `l` except the feedback
    /// vertex set term, which is `l.fvs` or one more (the edges among the other objects do not
    /// depend on where `i` stands, so the graph afterwards is the graph without `i`, that `l.fvs`
    /// is the term of, plus `i`; the search settles which with [`fvs_grows`]).
    pub(super) fn after_move(&self, p: &Parts, i: usize, l: &Leaving, q: u16) -> usize {
        let at_goal = p.at_goal & !(1u64 << i);
        let blocking = l.blocking | (self.slot(i, q).by_g & at_goal);
        l.off + l.fvs + 2 * blocking.count_ones() as usize
    }

    /// The edges of `i` in the precedence graph of [`Heuristic::parts`] at `st` (object `i` off
    /// its goal there): `(out, in)`, the objects `i` has an edge to and those with an edge to
    /// `i`, among the objects off their goal.
    pub(super) fn edges_of(&self, st: &State, i: usize) -> (u64, u64) {
        let all = (1u64 << self.n) - 1;
        let off = all & !st.at_goal;
        let bit = 1u64 << i;
        let q = st.slot[i];
        let s = self.slot(i, q);
        let g = self.slot(i, GOAL);
        let mut row = (s.blk_g | s.ov_g | s.by_g | g.by_g) & off;
        row |= s.blk_s & off & st.at_start;
        let in_buffer = st.in_buffer & bit != 0;
        let at_start = st.at_start & bit != 0;
        let mut col = 0u64;
        let mut bits = off & !bit;
        while bits != 0 {
            let j = bits.trailing_zeros() as usize;
            bits &= bits - 1;
            let pj = st.slot[j];
            if st.in_buffer >> j & 1 == 1 && row >> j & 1 == 0 && self.rel(BLOCKED, j, pj, i, q) {
                row |= 1 << j;
            }
            let sj = self.slot(j, pj);
            let gj = self.slot(j, GOAL);
            let fixed = (sj.blk_g | sj.ov_g | sj.by_g | gj.by_g) & bit != 0;
            if fixed
                || (at_start && sj.blk_s & bit != 0)
                || (in_buffer && self.rel(BLOCKS, j, pj, i, q))
            {
                col |= 1 << j;
            }
        }
        (row & !bit, col)
    }
}

/// The terms of [`Heuristic::leaving`] for one object: the bound
/// `off + fvs + 2 |blocking|`.
#[derive(Debug, Clone, Copy)]
pub(super) struct Leaving {
    /// Objects off their goal after the move.
    pub(super) off: usize,
    /// The minimum feedback vertex set of the graph among the objects off their goal, without
    /// the moved object.
    pub(super) fvs: usize,
    /// Objects at their goal after the move certain to block a pick or a placing at a goal,
    /// whatever the target.
    pub(super) blocking: u64,
}

impl Leaving {
    pub(super) fn bound(&self) -> usize {
        self.off + self.fvs + 2 * self.blocking.count_ones() as usize
    }
}

/// The terms of the heuristic at one arrangement (see [`Heuristic::parts`]).
pub(super) struct Parts {
    pub(super) off: u64,
    pub(super) out: [u64; MAX_SEARCH_OBJECTS],
    pub(super) pick_block: [u64; MAX_SEARCH_OBJECTS],
    pub(super) goal_block: u64,
    /// The objects at their goal.
    pub(super) at_goal: u64,
}

/// A lower bound on the distances still to come from `st` ([`Cost`]). Every object away from
/// its goal moves at least once more, ending at its goal.
///
/// *Relocation:* it travels at least from where it stands to its goal (triangle inequality over
/// its moves).
///
/// *Executed:* its remaining actions cost at least [`move_lower_bound`] from where it stands to
/// its goal. With one action that is the bound itself. With two or more, the first starts where
/// it stands and the last ends at the goal, and every motion is at least twice the farther of
/// its two distances from the home (`2 max(d_f, d_t) + min(d_f, d_t) dtheta` at full reach, or
/// `2 (d_f + d_t)`), so together at least `2 (d_p + d_g)`, which is at least the one-action
/// bound (`2 max + min dtheta <= 2 (d_p + d_g)` for `dtheta < 2`). Actions of different objects
/// are different actions, so the bounds add up.
pub(super) fn distance_lower_bound(h: &Heuristic<'_>, st: &State) -> Cost {
    let mut c = Cost::default();
    for i in 0..h.n {
        if st.slot[i] != GOAL {
            let (p, g) = (h.slot(i, st.slot[i]).point, h.slot(i, GOAL).point);
            c.relocation += (p - g).length();
            c.executed += move_lower_bound(h.scene, p, g);
        }
    }
    c
}

/// Whether the minimum feedback vertex set grows past `k` (the term of the graph of `p`
/// without `i`) when `i`, off its goal, has the edges `(out, in)` instead of those in `p`.
pub(super) fn fvs_grows(p: &Parts, i: usize, edges: (u64, u64), k: usize) -> bool {
    let bit = 1u64 << i;
    let (row, col) = edges;
    if row == 0 || col == 0 {
        return false;
    }
    let mut out = p.out;
    for (j, r) in out.iter_mut().enumerate() {
        *r &= !bit;
        if col >> j & 1 == 1 {
            *r |= bit;
        }
    }
    out[i] = row;
    let n = out.len();
    !has_fvs(&out[..n], p.off | bit, k)
}
