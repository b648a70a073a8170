use super::{ChildStats, SelectContext, Selection};

/// PUCT (as in AlphaZero): `Q + c * P * sqrt(N) / (1 + n)`, with `P` the child's prior from
/// [`Domain::priors`](crate::Domain::priors) (uniform by default) and `Q` the child's value
/// normalised to `[0, 1]` by the observed return range.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Puct {
    /// The exploration constant `c`.
    pub c: f64,
}

impl Puct {
    /// PUCT with exploration constant `c`.
    pub fn new(c: f64) -> Self {
        Puct { c }
    }
}

impl Default for Puct {
    /// `c = 1.5`.
    fn default() -> Self {
        Puct { c: 1.5 }
    }
}

impl Selection for Puct {
    #[inline]
    fn score(&self, ctx: &SelectContext, child: &ChildStats) -> f64 {
        ctx.normalize(child.value)
            + self.c * child.prior * ctx.sqrt_parent_visits / (1.0 + child.visits as f64)
    }

    fn uses_priors(&self) -> bool {
        true
    }
}
