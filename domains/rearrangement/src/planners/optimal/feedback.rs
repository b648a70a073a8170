//! Minimum feedback vertex sets of small graphs held as bit masks (one word per node), for the
//! heuristic: cycles are cut by branching on the nodes of a shortest one.

/// Nodes of `alive` that lie on no cycle removed, repeatedly (no edge in, or no edge out).
fn reduce(out: &[u64], mut alive: u64) -> u64 {
    loop {
        let mut next = alive;
        let mut inn = 0u64;
        let mut bits = alive;
        while bits != 0 {
            let v = bits.trailing_zeros() as usize;
            bits &= bits - 1;
            inn |= out[v] & alive;
        }
        let mut bits = alive;
        while bits != 0 {
            let v = bits.trailing_zeros() as usize;
            bits &= bits - 1;
            if out[v] & alive == 0 || inn >> v & 1 == 0 {
                next &= !(1 << v);
            }
        }
        if next == alive {
            return alive;
        }
        alive = next;
    }
}

/// The nodes of a shortest cycle among `alive` (non-empty: `alive` is reduced and so has one).
fn shortest_cycle(out: &[u64], alive: u64) -> u64 {
    let mut best = 0u64;
    let mut best_len = usize::MAX;
    let mut bits = alive;
    while bits != 0 {
        let s = bits.trailing_zeros() as usize;
        bits &= bits - 1;
        // Breadth-first from s until an edge returns to s.
        let mut parent = [u8::MAX; 64];
        let mut seen = 1u64 << s;
        let mut frontier = 1u64 << s;
        let mut depth = 0;
        'bfs: while frontier != 0 && depth + 1 < best_len {
            depth += 1;
            let mut next = 0u64;
            let mut f = frontier;
            while f != 0 {
                let v = f.trailing_zeros() as usize;
                f &= f - 1;
                if out[v] >> s & 1 == 1 {
                    let mut cycle = 1u64 << v | 1 << s;
                    let mut u = v;
                    while u != s {
                        u = parent[u] as usize;
                        cycle |= 1 << u;
                    }
                    best = cycle;
                    best_len = depth;
                    break 'bfs;
                }
                let mut w = out[v] & alive & !seen;
                while w != 0 {
                    let x = w.trailing_zeros() as usize;
                    w &= w - 1;
                    parent[x] = v as u8;
                    seen |= 1 << x;
                    next |= 1 << x;
                }
            }
            frontier = next;
        }
        if best_len == 1 {
            break;
        }
    }
    best
}

/// Whether removing at most `k` nodes of `alive` leaves no cycle.
pub(super) fn has_fvs(out: &[u64], alive: u64, k: usize) -> bool {
    let alive = reduce(out, alive);
    if alive == 0 {
        return true;
    }
    if k == 0 {
        return false;
    }
    let mut cycle = shortest_cycle(out, alive);
    while cycle != 0 {
        let v = cycle.trailing_zeros() as usize;
        cycle &= cycle - 1;
        if has_fvs(out, alive & !(1 << v), k - 1) {
            return true;
        }
    }
    false
}

/// The size of a minimum feedback vertex set of the graph `out` (bit masks) among `alive`.
pub fn min_fvs(out: &[u64], alive: u64) -> usize {
    let alive = reduce(out, alive);
    (0..).find(|&k| has_fvs(out, alive, k)).unwrap_or(0)
}
