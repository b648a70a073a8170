//! The arrangements the search visits (an object's slot each) and the move rules over the
//! candidate set: which object may be picked, where it may be placed, from relations between
//! slots computed once per slot.

use crate::bounds::off_goal;
use crate::geometry::{BUFFER_TOL, TOL};
use crate::scene::Scene;

use super::candidates::{Candidates, GOAL, START, Slot};

/// Objects the search handles; larger scenes get the `ms-mcts-fvs` plan.
pub const MAX_SEARCH_OBJECTS: usize = 16;

/// An arrangement over the candidate set: the slot of every object.
pub type Key = [u16; MAX_SEARCH_OBJECTS];

/// An arrangement with the masks the move rules read.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(super) struct State {
    pub(super) slot: Key,
    pub(super) at_start: u64,
    pub(super) at_goal: u64,
    pub(super) in_buffer: u64,
}

impl State {
    pub(super) fn start(scene: &Scene) -> State {
        let mut s = State {
            slot: [GOAL; MAX_SEARCH_OBJECTS],
            at_start: 0,
            at_goal: 0,
            in_buffer: 0,
        };
        for i in 0..scene.len() {
            if off_goal(scene, i) {
                s.slot[i] = START;
                s.at_start |= 1 << i;
            } else {
                s.at_goal |= 1 << i;
            }
        }
        s
    }

    pub(super) fn set(&mut self, i: usize, to: u16) {
        let bit = 1u64 << i;
        self.at_start &= !bit;
        self.at_goal &= !bit;
        self.in_buffer &= !bit;
        match to {
            START => self.at_start |= bit,
            GOAL => self.at_goal |= bit,
            _ => self.in_buffer |= bit,
        }
        self.slot[i] = to;
    }
}

/// The move rules and the heuristic over one scene's candidate set.
pub(super) struct Heuristic<'a> {
    pub(super) scene: &'a Scene,
    pub(super) cand: &'a Candidates,
    pub(super) n: usize,
    /// Objects whose start is their goal (their start slot is never used).
    pub(super) home: u64,
    /// The first global index of each object's slots.
    pub(super) offset: Vec<usize>,
    /// Words of a bit row over all slots.
    pub(super) words: usize,
    /// Per slot (global index), its relations to every slot of the other objects, computed
    /// the first time an object stands there: [`BLOCKS`], [`BLOCKED`], [`OVERLAPS`].
    pub(super) rows: Vec<[std::cell::OnceCell<Box<[u64]>>; 3]>,
}

/// Row kind: this slot's disc blocks the other slot's tunnel.
pub(super) const BLOCKS: usize = 0;
/// Row kind: the other slot's disc blocks this slot's tunnel.
pub(super) const BLOCKED: usize = 1;
/// Row kind: the two discs overlap.
pub(super) const OVERLAPS: usize = 2;

impl<'a> Heuristic<'a> {
    /// The rules over `cand` for `scene` (at most [`MAX_SEARCH_OBJECTS`] objects).
    pub(super) fn new(scene: &'a Scene, cand: &'a Candidates) -> Self {
        let n = scene.len();
        let home = (0..n)
            .filter(|&i| !off_goal(scene, i))
            .fold(0, |m, i| m | 1 << i);
        let mut offset = Vec::with_capacity(n + 1);
        let mut total = 0;
        for i in 0..n {
            offset.push(total);
            // Each object's slots start a word of the rows (see `refused_by_buffers`).
            total += cand.len(i).div_ceil(64) * 64;
        }
        offset.push(total);
        Heuristic {
            scene,
            cand,
            n,
            home,
            offset,
            words: total.div_ceil(64),
            rows: (0..total).map(|_| Default::default()).collect(),
        }
    }

    /// The relation `kind` between object `i` at slot `p` (where it stands) and object `j` at
    /// slot `q`: the same value as [`Heuristic::blocks`] or [`Heuristic::overlaps`], from a
    /// row computed once per slot.
    pub(super) fn rel(&self, kind: usize, i: usize, p: u16, j: usize, q: u16) -> bool {
        let b = self.offset[j] + q as usize;
        self.row(kind, i, p)[b / 64] >> (b % 64) & 1 == 1
    }

    /// The row `kind` of object `i` at slot `p` (see [`Heuristic::rel`]).
    pub(super) fn row(&self, kind: usize, i: usize, p: u16) -> &[u64] {
        let a = self.offset[i] + p as usize;
        self.rows[a][kind].get_or_init(|| {
            let mut row = vec![0u64; self.words].into_boxed_slice();
            for k in (0..self.n).filter(|&k| k != i) {
                for r in 0..self.cand.len(k) as u16 {
                    let v = match kind {
                        BLOCKS => self.blocks(i, p, k, r),
                        BLOCKED => self.blocks(k, r, i, p),
                        _ => self.overlaps(i, p, k, r),
                    };
                    if v {
                        let b = self.offset[k] + r as usize;
                        row[b / 64] |= 1 << (b % 64);
                    }
                }
            }
            row
        })
    }

    pub(super) fn slot(&self, i: usize, k: u16) -> &Slot {
        &self.cand.slots[i][k as usize]
    }

    /// Whether object `i` at slot `p` blocks object `j`'s tunnel at slot `q` (with poses; for
    /// a disc exactly the disc predicate).
    pub(super) fn blocks(&self, i: usize, p: u16, j: usize, q: u16) -> bool {
        let (a, b) = (self.slot(i, p), self.slot(j, q));
        let tol = if a.fixed && b.fixed { TOL } else { BUFFER_TOL };
        self.scene.blocks_at(&b.tunnel, i, a.point, a.angle, tol)
    }

    /// Whether object `i` at slot `p` overlaps object `j` at slot `q` (with poses; for two
    /// discs exactly the disc predicate).
    pub(super) fn overlaps(&self, i: usize, p: u16, j: usize, q: u16) -> bool {
        let (a, b) = (self.slot(i, p), self.slot(j, q));
        let tol = if a.fixed && b.fixed { TOL } else { BUFFER_TOL };
        self.scene
            .overlap_at(i, a.point, a.angle, j, b.point, b.angle, tol)
    }

    /// Whether object `i` can be picked where it stands in `st`.
    pub(super) fn can_pick(&self, st: &State, i: usize) -> bool {
        let p = st.slot[i];
        let s = self.slot(i, p);
        if (s.by_s & st.at_start) | (s.by_g & st.at_goal) != 0 {
            return false;
        }
        // Buffer slots keep clear of walls and obstacles by construction; a start or goal
        // (fixed) is judged with the judge's tolerance.
        if !self.scene.tunnel_clear_of_walls(&s.tunnel, TOL)
            || !self.scene.tunnel_clear_of_obstacles(&s.tunnel, TOL)
        {
            return false;
        }
        let mut buf = st.in_buffer & !(1 << i);
        while buf != 0 {
            let j = buf.trailing_zeros() as usize;
            buf &= buf - 1;
            if self.rel(BLOCKS, j, st.slot[j], i, p) {
                return false;
            }
        }
        true
    }

    /// Whether object `i` can be placed at slot `q` in `st` (it has been picked).
    #[cfg(test)]
    pub(super) fn can_place(&self, st: &State, i: usize, q: u16) -> bool {
        self.can_place_fixed(st, i, q) && !bit_of(&self.refused_by_buffers(st, i), q)
    }

    /// The rules of [`Heuristic::can_place`] against the objects at their start or goal.
    pub(super) fn can_place_fixed(&self, st: &State, i: usize, q: u16) -> bool {
        let s = self.slot(i, q);
        let others = !(1u64 << i);
        if ((s.ov_s | s.by_s) & st.at_start & others) | ((s.ov_g | s.by_g) & st.at_goal & others)
            != 0
        {
            return false;
        }
        if s.fixed
            && (!self.scene.tunnel_clear_of_walls(&s.tunnel, TOL)
                || !self.scene.tunnel_clear_of_obstacles(&s.tunnel, TOL))
        {
            return false;
        }
        true
    }

    /// The slots of object `i` where the objects in a buffer in `st` refuse it (a disc there
    /// overlaps one of them, or one of them blocks its tunnel), as bits by slot index.
    pub(super) fn refused_by_buffers(&self, st: &State, i: usize) -> Vec<u64> {
        let (lo, hi) = (self.offset[i] / 64, self.offset[i + 1].div_ceil(64));
        let mut out = vec![0u64; hi - lo];
        let mut buf = st.in_buffer & !(1u64 << i);
        while buf != 0 {
            let j = buf.trailing_zeros() as usize;
            buf &= buf - 1;
            let pj = st.slot[j];
            let ov = self.row(OVERLAPS, j, pj);
            let bl = self.row(BLOCKS, j, pj);
            for (k, w) in out.iter_mut().enumerate() {
                *w |= ov[lo + k] | bl[lo + k];
            }
        }
        out
    }
}

/// Bit `q` of a bit row (slot indices of one object).
pub(super) fn bit_of(row: &[u64], q: u16) -> bool {
    row[q as usize / 64] >> (q % 64) & 1 == 1
}
