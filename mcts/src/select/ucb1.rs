use super::{ChildStats, SelectContext, Selection};

/// UCB1 (Auer et al. 2002): `Q + c * sqrt(ln N / n)`.
///
/// `Q` is the child's value normalised to `[0, 1]` by the range of returns the search has
/// observed ([`Ucb1::new`]), or the raw value ([`Ucb1::unnormalized`], for domains whose
/// returns already lie in `[0, 1]`, e.g. plain UCT benchmarks).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ucb1 {
    /// The exploration constant `c`.
    pub c: f64,
    /// Whether values are normalised by the observed return range.
    pub normalize: bool,
}

impl Ucb1 {
    /// UCB1 with exploration constant `c` on range-normalised values.
    pub fn new(c: f64) -> Self {
        Ucb1 { c, normalize: true }
    }

    /// UCB1 with exploration constant `c` on raw values (plain UCT).
    pub fn unnormalized(c: f64) -> Self {
        Ucb1 {
            c,
            normalize: false,
        }
    }
}

impl Default for Ucb1 {
    /// `c = sqrt(2)`, normalised.
    fn default() -> Self {
        Ucb1::new(std::f64::consts::SQRT_2)
    }
}

impl Selection for Ucb1 {
    #[inline]
    fn score(&self, ctx: &SelectContext, child: &ChildStats) -> f64 {
        let q = if self.normalize {
            ctx.normalize(child.value)
        } else {
            child.value
        };
        q + self.c * (ctx.ln_parent_visits / child.visits as f64).sqrt()
    }
}
