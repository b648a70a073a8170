//! Root-parallel search: `k` independent trees on rayon, the best result wins.

use std::time::Instant;

use rayon::prelude::*;

use crate::Domain;
use crate::backup::{Backup, MeanBackup};
use crate::rollout::{Rollout, UniformRollout};
use crate::search::{Search, SearchConfig, SearchResult, SearchStats};
use crate::select::{Selection, Ucb1Tuned};
use crate::testing::splitmix64;

/// The seed of tree `index` of a root-parallel search with base seed `seed`:
/// `splitmix64(seed ^ splitmix64(index))`. Tree 0 does not reuse `seed` itself.
pub fn tree_seed(seed: u64, index: usize) -> u64 {
    splitmix64(seed ^ splitmix64(index as u64))
}

/// The outcome of a root-parallel search.
#[derive(Debug, Clone, PartialEq)]
pub struct ParallelResult<A> {
    /// The winning tree's result, with its `stats` replaced by totals over all trees
    /// (iterations, nodes, goals, dead ends and expansions summed; depth the maximum;
    /// elapsed the wall-clock time of the whole parallel run; stop reason the winner's).
    pub result: SearchResult<A>,
    /// Index of the winning tree.
    pub winner: usize,
    /// Each tree's own statistics, by tree index.
    pub per_tree: Vec<SearchStats>,
}

/// Root-parallel MCTS: `trees` independent searches from the same root, tree `i` seeded with
/// [`tree_seed`]`(seed, i)`, run on the current rayon pool. The winner is the tree with the
/// best solution return (trees without a solution lose); if no tree has one, the tree with
/// the highest root value wins. Ties go to the lowest index, so the answer for a seed does
/// not depend on the number of rayon threads (with iteration or node budgets; a time budget
/// is inherently nondeterministic).
pub struct ParallelSearch<D: Domain, S = Ucb1Tuned, R = UniformRollout, B = MeanBackup> {
    domain: D,
    root: D::State,
    config: SearchConfig,
    seed: u64,
    trees: usize,
    selection: S,
    rollout: R,
    backup: B,
}

impl<D: Domain> ParallelSearch<D> {
    /// A root-parallel search of `trees` trees (at least 1) with the default policies. Every
    /// tree searches its own clone of `domain`.
    pub fn new(domain: D, root: D::State, config: SearchConfig, seed: u64, trees: usize) -> Self {
        let exploration = config.exploration;
        ParallelSearch {
            domain,
            root,
            config,
            seed,
            trees: trees.max(1),
            selection: Ucb1Tuned::new(exploration),
            rollout: UniformRollout,
            backup: MeanBackup,
        }
    }
}

impl<D: Domain, S, R, B> ParallelSearch<D, S, R, B> {
    /// Replaces the selection policy (cloned into each tree).
    pub fn with_selection<S2>(self, selection: S2) -> ParallelSearch<D, S2, R, B> {
        self.map_policies(|_, rollout, backup| (selection, rollout, backup))
    }

    /// Replaces the rollout policy (cloned into each tree).
    pub fn with_rollout<R2>(self, rollout: R2) -> ParallelSearch<D, S, R2, B> {
        self.map_policies(|selection, _, backup| (selection, rollout, backup))
    }

    /// Replaces the backup policy (cloned into each tree).
    pub fn with_backup<B2>(self, backup: B2) -> ParallelSearch<D, S, R, B2> {
        self.map_policies(|selection, rollout, _| (selection, rollout, backup))
    }

    /// The same search with its policies replaced by `f(selection, rollout, backup)` (the one
    /// place that moves every field, as in [`Search`]).
    fn map_policies<S2, R2, B2>(
        self,
        f: impl FnOnce(S, R, B) -> (S2, R2, B2),
    ) -> ParallelSearch<D, S2, R2, B2> {
        let (selection, rollout, backup) = f(self.selection, self.rollout, self.backup);
        ParallelSearch {
            domain: self.domain,
            root: self.root,
            config: self.config,
            seed: self.seed,
            trees: self.trees,
            selection,
            rollout,
            backup,
        }
    }

    /// Number of trees.
    pub fn trees(&self) -> usize {
        self.trees
    }
}

impl<D, S, R, B> ParallelSearch<D, S, R, B>
where
    D: Domain + Clone + Send + Sync,
    D::State: Send + Sync,
    D::Action: Send,
    S: Selection + Clone + Send + Sync,
    R: Rollout<D> + Clone + Send + Sync,
    B: Backup + Clone + Send + Sync,
{
    /// Runs every tree's search once and returns each tree's result, by tree index.
    pub fn run_all(&self) -> Vec<SearchResult<D::Action>> {
        (0..self.trees)
            .into_par_iter()
            .map(|i| {
                Search::new(
                    self.domain.clone(),
                    self.root.clone(),
                    self.config.clone(),
                    tree_seed(self.seed, i),
                )
                .with_selection(self.selection.clone())
                .with_rollout(self.rollout.clone())
                .with_backup(self.backup.clone())
                .run()
            })
            .collect()
    }

    /// Runs all trees and picks the winner (see [`ParallelSearch`]).
    pub fn run(&self) -> ParallelResult<D::Action> {
        let start = Instant::now();
        let results = self.run_all();
        let elapsed = start.elapsed();
        let mut winner = 0;
        for (i, r) in results.iter().enumerate().skip(1) {
            let w = &results[winner];
            let better = match (&r.solution, &w.solution) {
                (Some(a), Some(b)) => a.reward > b.reward,
                (Some(_), None) => true,
                (None, Some(_)) => false,
                (None, None) => r.root_value > w.root_value,
            };
            if better {
                winner = i;
            }
        }
        let per_tree: Vec<SearchStats> = results.iter().map(|r| r.stats).collect();
        let mut result = results.into_iter().nth(winner).expect("at least one tree");
        let s = &mut result.stats;
        s.iterations = per_tree.iter().map(|t| t.iterations).sum();
        s.nodes = per_tree.iter().map(|t| t.nodes).sum();
        s.max_depth = per_tree.iter().map(|t| t.max_depth).max().unwrap_or(0);
        s.goals_found = per_tree.iter().map(|t| t.goals_found).sum();
        s.dead_ends = per_tree.iter().map(|t| t.dead_ends).sum();
        s.expansions = per_tree.iter().map(|t| t.expansions).sum();
        s.elapsed = elapsed;
        ParallelResult {
            result,
            winner,
            per_tree,
        }
    }
}
