use super::{ChildStats, SelectContext, Selection};

/// UCB1-Tuned (Auer et al. 2002), the engine's default selection policy:
///
/// `Q + c * sqrt((ln N / n) * min(1/4, V))` with
/// `V = mean(X^2) - mean(X)^2 + sqrt(2 ln N / n)`,
///
/// where returns `X` are normalised to `[0, 1]` by the range the search has observed
/// (planning returns are usually negative distances), `Q` is the normalised value given by the
/// backup policy and `n`, `N` are the child's and the parent's visits.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ucb1Tuned {
    /// The exploration constant `c` (1 in the original formula).
    pub c: f64,
}

impl Ucb1Tuned {
    /// UCB1-Tuned with exploration constant `c`.
    pub fn new(c: f64) -> Self {
        Ucb1Tuned { c }
    }
}

impl Default for Ucb1Tuned {
    /// `c = 1`.
    fn default() -> Self {
        Ucb1Tuned { c: 1.0 }
    }
}

impl Selection for Ucb1Tuned {
    #[inline]
    fn score(&self, ctx: &SelectContext, child: &ChildStats) -> f64 {
        let n = child.visits as f64;
        let ln_over_n = ctx.ln_parent_visits / n;
        let var = (child.mean_sq - child.mean * child.mean).max(0.0) * ctx.variance_scale();
        let v = var + (2.0 * ln_over_n).sqrt();
        ctx.normalize(child.value) + self.c * (ln_over_n * v.min(0.25)).sqrt()
    }
}
