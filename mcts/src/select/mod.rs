//! Selection policies: how the tree walk picks a child among those already visited.
//!
//! By default unvisited children are tried first, in the order expansion gave them; a policy
//! then only scores visited children and the engine takes the highest score (exact ties are
//! broken uniformly with the seeded tree RNG). A policy that
//! [scores unvisited children](Selection::scores_unvisited) (first-play urgency, as [`Puct`]
//! does) is instead asked for a score of every child, visited or not, and the engine walks into
//! the best one, creating it if needed. Three policies ship: [`Ucb1Tuned`] (the default),
//! [`Ucb1`] (both try unvisited children first) and [`Puct`] (first-play urgency).

mod puct;
mod ucb1;
mod ucb1_tuned;

pub use puct::{DirichletNoise, Fpu, Puct};
pub use ucb1::Ucb1;
pub use ucb1_tuned::Ucb1Tuned;

/// What a selection policy knows about the parent node and the whole search.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SelectContext {
    /// Visits of the parent, `N`.
    pub parent_visits: u64,
    /// `ln N`.
    pub ln_parent_visits: f64,
    /// `sqrt N`.
    pub sqrt_parent_visits: f64,
    /// Lowest return backed up so far in the search.
    pub min_return: f64,
    /// Highest return backed up so far in the search.
    pub max_return: f64,
}

impl SelectContext {
    /// A context for a parent with `parent_visits` visits and the observed return range
    /// `[min_return, max_return]`.
    pub fn new(parent_visits: u64, min_return: f64, max_return: f64) -> Self {
        let n = parent_visits as f64;
        SelectContext {
            parent_visits,
            ln_parent_visits: n.ln(),
            sqrt_parent_visits: n.sqrt(),
            min_return,
            max_return,
        }
    }

    /// Maps a return onto `[0, 1]` by the observed range (0.5 while the range is empty).
    #[inline]
    pub fn normalize(&self, x: f64) -> f64 {
        let r = self.max_return - self.min_return;
        if r > 0.0 && r.is_finite() {
            (x - self.min_return) / r
        } else {
            0.5
        }
    }

    /// The factor by which a variance of raw returns is scaled into normalised units
    /// (`1 / range^2`; 0 while the range is empty).
    #[inline]
    pub fn variance_scale(&self) -> f64 {
        let r = self.max_return - self.min_return;
        if r > 0.0 && r.is_finite() {
            1.0 / (r * r)
        } else {
            0.0
        }
    }
}

/// What a selection policy knows about one visited child.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ChildStats {
    /// Visits of the child, `n` (at least 1).
    pub visits: u64,
    /// The child's value according to the backup policy (mean for
    /// [`MeanBackup`](crate::MeanBackup), best for [`MaxBackup`](crate::MaxBackup)).
    pub value: f64,
    /// Mean of the returns backed up through the child.
    pub mean: f64,
    /// Mean of the squared returns backed up through the child.
    pub mean_sq: f64,
    /// Prior probability of the child's action (uniform unless the policy
    /// [uses priors](Selection::uses_priors) and the domain gives them).
    pub prior: f64,
}

/// What a selection policy knows about an unvisited child and its parent (for policies that
/// [score unvisited children](Selection::scores_unvisited)).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct UnvisitedChild {
    /// Prior probability of the child's action (uniform unless priors are stored).
    pub prior: f64,
    /// The parent's value under the backup policy (raw, not normalised; 0 while the parent has
    /// no visits).
    pub parent_value: f64,
    /// Sum of the priors of the parent's visited children.
    pub visited_prior: f64,
}

/// A selection policy: scores children; the highest score is walked into.
pub trait Selection {
    /// The score of the visited `child` under a parent described by `ctx`.
    fn score(&self, ctx: &SelectContext, child: &ChildStats) -> f64;

    /// Whether the policy needs [`Domain::priors`](crate::Domain::priors) (default: no,
    /// which saves computing and storing them).
    fn uses_priors(&self) -> bool {
        false
    }

    /// Whether unvisited children compete with visited ones by
    /// [`Selection::unvisited_score`] (first-play urgency). Default `false`: every unvisited
    /// child is tried first, in the order expansion gave them.
    fn scores_unvisited(&self) -> bool {
        false
    }

    /// The score of an unvisited child (only asked when [`Selection::scores_unvisited`]).
    /// Default: `+inf` (unvisited first).
    fn unvisited_score(&self, _ctx: &SelectContext, _child: &UnvisitedChild) -> f64 {
        f64::INFINITY
    }

    /// Dirichlet noise mixed into the root's priors (default none). The engine draws it from
    /// the seeded tree RNG once the root is expanded, and again after every
    /// [`Search::advance`](crate::Search::advance) or policy change.
    fn root_noise(&self) -> Option<DirichletNoise> {
        None
    }
}
