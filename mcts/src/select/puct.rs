use serde::{Deserialize, Serialize};

use super::{ChildStats, SelectContext, Selection, UnvisitedChild};

/// PUCT, the AlphaZero selection rule with Leela Zero's first-play urgency.
///
/// A child `a` of a parent with `N` visits scores
///
/// `Q(a) + c * P(a) * sqrt(max(N, 1)) / (1 + n(a))`
///
/// - `P(a)`: the prior of the child's action from [`Domain::priors`](crate::Domain::priors)
///   (uniform by default), used as the domain gives it (priors should sum to 1 per node).
/// - `n(a)`: the child's visits; `N`: the parent's visits (the AlphaZero form uses the sum of
///   the children's visits, which differs by the parent's own first visit in
///   [`ExpandTiming::WhenVisited`](crate::ExpandTiming::WhenVisited); `max(N, 1)` lets the
///   priors order the children of a root expanded before its first visit).
/// - `Q(a)` of a visited child: its value under the backup policy (mean for
///   [`MeanBackup`](crate::MeanBackup), best return for [`MaxBackup`](crate::MaxBackup)),
///   normalised to `[0, 1]` by the range of returns the whole search has observed (min-max
///   normalisation as in MuZero; 0.5 while that range is empty).
/// - `Q(a)` of an unvisited child, the first-play urgency ([`Fpu`]): by default
///   `Q(parent) - 0.25 * sqrt(sum of the priors of the visited children)` with `Q(parent)` the
///   parent's normalised value (Leela Zero's rule; Lc0 and KataGo use the same form). So an
///   unvisited child is tried when its prior bonus beats the visited ones, not merely because it
///   is unvisited: a strong prior is followed at once, a weak one waits.
///
/// Why a reduction rather than a constant by default: returns of a planning domain have no
/// natural scale, and a constant (in normalised units, 0 = the worst return seen, 1 = the best)
/// means something different in every part of the tree; the parent's value adapts to where the
/// node is, and the reduction grows as more of the prior mass has been visited, so the children
/// the priors favour are tried first and the rest only for a reason. `Fpu::Constant(1.0)`
/// values an unvisited child like the best return seen (with uniform priors: unvisited first),
/// and `Fpu::Constant(0.0)` like the worst (AlphaZero's pseudocode counts an unvisited child
/// as a loss).
///
/// Unvisited children are scored together with visited ones (ties among exactly equal scores
/// are broken with the seeded tree RNG); among the children not yet created the first one with
/// the highest prior competes, and when it wins the engine moves its action forward to the
/// first uncreated position (the other uncreated actions keep their order) and creates it, so
/// [`Tree::actions`](crate::Tree::actions) lists the created children first. Optional Dirichlet noise ([`DirichletNoise`]) is mixed into the
/// root's priors.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Puct {
    /// The exploration constant `c`.
    pub c: f64,
    /// The value of unvisited children.
    pub fpu: Fpu,
    /// Optional Dirichlet noise on the root's priors.
    pub noise: Option<DirichletNoise>,
}

/// First-play urgency: the value `Q` an unvisited child gets in [`Puct`], in normalised units.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum Fpu {
    /// `Q(parent) - r * sqrt(visited prior mass)`: the parent's normalised value minus `r`
    /// times the square root of the sum of the priors of the parent's visited children
    /// (Leela Zero, `r = 0.25`; the default).
    Reduction(f64),
    /// A constant `Q` (0 = the worst return seen, 1 = the best).
    Constant(f64),
}

impl Default for Fpu {
    /// `Fpu::Reduction(0.25)`.
    fn default() -> Self {
        Fpu::Reduction(0.25)
    }
}

/// Dirichlet noise on the root's priors (AlphaZero): `P'(a) = (1 - fraction) * P(a) +
/// fraction * eta(a)` with `eta ~ Dir(alpha, .., alpha)` over the root's actions, drawn from the
/// seeded tree RNG (same seed, same noise) once the root is expanded, again after every
/// [`Search::advance`](crate::Search::advance), and when the policy is set on a search whose
/// root is already expanded. AlphaZero used `alpha = 0.3` (chess) with
/// `fraction = 0.25`; a smaller `alpha` concentrates the noise on fewer actions. A non-positive
/// or non-finite `alpha`, or a `fraction` outside `(0, 1]`, adds no noise.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct DirichletNoise {
    /// The concentration `alpha` of the symmetric Dirichlet distribution.
    pub alpha: f64,
    /// The weight of the noise, `epsilon`.
    pub fraction: f64,
}

impl Puct {
    /// PUCT with exploration constant `c`, the default first-play urgency
    /// (`Fpu::Reduction(0.25)`) and no noise.
    pub fn new(c: f64) -> Self {
        Puct {
            c,
            fpu: Fpu::default(),
            noise: None,
        }
    }

    /// The same with first-play urgency `fpu`.
    pub fn with_fpu(self, fpu: Fpu) -> Self {
        Puct { fpu, ..self }
    }

    /// The same with Dirichlet noise of concentration `alpha` and weight `fraction` at the root.
    pub fn with_noise(self, alpha: f64, fraction: f64) -> Self {
        Puct {
            noise: Some(DirichletNoise { alpha, fraction }),
            ..self
        }
    }

    #[inline]
    fn bonus(&self, ctx: &SelectContext, prior: f64, visits: u64) -> f64 {
        self.c * prior * ctx.sqrt_parent_visits.max(1.0) / (1.0 + visits as f64)
    }
}

impl Default for Puct {
    /// `c = 1.5`, `Fpu::Reduction(0.25)`, no noise.
    fn default() -> Self {
        Puct::new(1.5)
    }
}

impl Selection for Puct {
    #[inline]
    fn score(&self, ctx: &SelectContext, child: &ChildStats) -> f64 {
        ctx.normalize(child.value) + self.bonus(ctx, child.prior, child.visits)
    }

    fn uses_priors(&self) -> bool {
        true
    }

    fn scores_unvisited(&self) -> bool {
        true
    }

    #[inline]
    fn unvisited_score(&self, ctx: &SelectContext, child: &UnvisitedChild) -> f64 {
        let q = match self.fpu {
            Fpu::Reduction(r) => {
                ctx.normalize(child.parent_value) - r * child.visited_prior.max(0.0).sqrt()
            }
            Fpu::Constant(v) => v,
        };
        q + self.bonus(ctx, child.prior, 0)
    }

    fn root_noise(&self) -> Option<DirichletNoise> {
        self.noise
    }
}
