//! Root-parallel search: `k` independent trees, the best result wins.
//!
//! Two modes: [`ParallelSearch::run`] runs every tree to its own budget and compares them at the
//! end; [`ParallelSearch::run_until_goal`] advances the trees in lockstep rounds of a fixed
//! number of iterations and ends after the first round in which a tree reached a goal node, so
//! that a first-goal search ([`StopMode::FirstGoal`](crate::StopMode::FirstGoal)) can end
//! sooner with more trees, while staying deterministic. `run` uses the current rayon pool;
//! `run_until_goal` runs tree 0 on the calling thread and every other tree on a scoped thread
//! of its own, synchronised by a spinning barrier (rounds are too short to wake pool threads
//! for each).

use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::time::{Duration, Instant};

use rayon::prelude::*;

use crate::Domain;
use crate::backup::{Backup, MeanBackup};
use crate::rollout::{Rollout, UniformRollout};
use crate::search::{Budget, Search, SearchConfig, SearchResult, SearchStats, StopReason};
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
    /// Each tree's own statistics, by tree index (with [`ParallelSearch::run_until_goal`]:
    /// iterations and elapsed time summed over the rounds, the rest as after the last round).
    pub per_tree: Vec<SearchStats>,
    /// Rounds run: 1 for [`ParallelSearch::run`], the number of lockstep rounds for
    /// [`ParallelSearch::run_until_goal`].
    pub rounds: u64,
}

/// The winner among the trees' results: the best solution return (trees without a solution
/// lose); if no tree has one, the highest root value. Ties go to the lowest index.
fn winner<A>(results: &[SearchResult<A>]) -> usize {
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
    winner
}

/// The combined result: the winner's result, its statistics replaced by totals over the trees.
fn combine<A>(
    results: Vec<SearchResult<A>>,
    per_tree: Vec<SearchStats>,
    elapsed: Duration,
    stop_reason: Option<StopReason>,
    rounds: u64,
) -> ParallelResult<A> {
    let winner = winner(&results);
    let mut result = results.into_iter().nth(winner).expect("at least one tree");
    let s = &mut result.stats;
    s.iterations = per_tree.iter().map(|t| t.iterations).sum();
    s.nodes = per_tree.iter().map(|t| t.nodes).sum();
    s.max_depth = per_tree.iter().map(|t| t.max_depth).max().unwrap_or(0);
    s.goals_found = per_tree.iter().map(|t| t.goals_found).sum();
    s.dead_ends = per_tree.iter().map(|t| t.dead_ends).sum();
    s.expansions = per_tree.iter().map(|t| t.expansions).sum();
    s.elapsed = elapsed;
    if let Some(reason) = stop_reason {
        s.stop_reason = reason;
    }
    ParallelResult {
        result,
        winner,
        per_tree,
        rounds,
    }
}

/// The share of tree `index` when `total` iterations are split evenly over `trees` trees: `total
/// / trees`, one more for the first `total % trees` trees.
pub fn iteration_share(total: u64, trees: usize, index: usize) -> u64 {
    let trees = trees.max(1) as u64;
    total / trees + u64::from((index as u64) < total % trees)
}

/// Whether a tree that stopped for `reason` can make no more progress in later rounds.
fn finished(reason: StopReason) -> bool {
    matches!(
        reason,
        StopReason::Goal
            | StopReason::Exhausted
            | StopReason::Proven
            | StopReason::RootTerminal
            | StopReason::Nodes
    )
}

/// One tree of a lockstep search.
struct Lane<D: Domain, S, R, B> {
    search: Search<D, S, R, B>,
    /// Iterations left of the tree's share (`None`: no iteration budget).
    left: Option<u64>,
    iterations: u64,
    elapsed: Duration,
    last: Option<SearchResult<D::Action>>,
}

impl<D: Domain, S, R, B> Lane<D, S, R, B> {
    fn done(&self) -> bool {
        self.left == Some(0)
            || self
                .last
                .as_ref()
                .is_some_and(|r| finished(r.stats.stop_reason))
    }

    /// Whether the lane's last round ends the lockstep search for every lane: it stopped at a
    /// goal, at the root, on the time limit or on a stop request.
    fn ends_rounds(&self) -> bool {
        self.last.as_ref().is_some_and(|r| {
            matches!(
                r.stats.stop_reason,
                StopReason::Goal
                    | StopReason::RootTerminal
                    | StopReason::Time
                    | StopReason::Cancelled
            )
        })
    }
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
    D: Domain + Clone + Send,
    D::State: Send,
    D::Action: Send,
    S: Selection + Clone + Send,
    R: Rollout<D> + Clone + Send,
    B: Backup + Clone + Send,
{
    /// Runs every tree's search once and returns each tree's result, by tree index. The
    /// trees (clones of the domain, the root and the policies) are made on the calling thread,
    /// so nothing here needs to be `Sync`; a panic in one tree's search reaches the caller.
    pub fn run_all(&self) -> Vec<SearchResult<D::Action>> {
        let searches: Vec<Search<D, S, R, B>> = (0..self.trees).map(|i| self.tree(i)).collect();
        searches
            .into_par_iter()
            .map(|mut search| search.run())
            .collect()
    }

    /// The search of tree `i`: its own clone of the domain, the root and the policies, seeded
    /// with [`tree_seed`]`(seed, i)`.
    fn tree(&self, i: usize) -> Search<D, S, R, B> {
        Search::new(
            self.domain.clone(),
            self.root.clone(),
            self.config.clone(),
            tree_seed(self.seed, i),
        )
        .with_selection(self.selection.clone())
        .with_rollout(self.rollout.clone())
        .with_backup(self.backup.clone())
    }

    /// Runs all trees and picks the winner (see [`ParallelSearch`]).
    pub fn run(&self) -> ParallelResult<D::Action> {
        let start = Instant::now();
        let results = self.run_all();
        let elapsed = start.elapsed();
        let per_tree: Vec<SearchStats> = results.iter().map(|r| r.stats).collect();
        combine(results, per_tree, elapsed, None, 1)
    }

    /// Runs the trees in lockstep rounds until one reaches a goal node: in every round each tree
    /// runs up to `round` more iterations of its own search (at least 1), the trees in parallel
    /// (tree 0 on the calling thread, each other tree on a scoped thread of its own, whatever
    /// the rayon pool; a spinning barrier between rounds); after the round, the search ends if some tree stopped at a
    /// goal ([`StopReason::Goal`]), if every tree is finished (exhausted, out of iterations or
    /// at its node budget), or on the time limit or a stop request. The winner is then chosen
    /// among all trees as in [`ParallelSearch::run`]: the best solution return (a rollout's goal
    /// path counts too, when recorded), then the lowest index.
    ///
    /// Budgets: `config.budget.iterations` is the **total** over all trees, split evenly (tree
    /// `i` gets [`iteration_share`]`(total, trees, i)`), so that a budget costs the same work
    /// whatever the number of trees; the node budget applies to each tree; the time limit and
    /// the cancel flag to the whole search. With an iteration or node budget the result does
    /// not depend on the pool's number of threads or on timing: a tree's search within a
    /// round depends only on its seed and the iterations it was given, and the round in which
    /// the search ends only on what the trees found. A tree that reaches a goal in the middle
    /// of a round stops there; the others finish the round, so the search does up to
    /// `trees * round` iterations more than the first goal needed (choose `round` small against
    /// the iterations a goal takes, and large against the cost of one synchronisation).
    ///
    /// The result's `stats` are totals over the trees (as for [`ParallelSearch::run`]); its
    /// stop reason says why the rounds ended: [`StopReason::Goal`] when a tree reached a goal
    /// node, else [`StopReason::Cancelled`], [`StopReason::Time`], [`StopReason::Exhausted`]
    /// (every tree exhausted), [`StopReason::Iterations`] or [`StopReason::Nodes`].
    pub fn run_until_goal(&self, round: u64) -> ParallelResult<D::Action> {
        let start = Instant::now();
        let round = round.max(1);
        let budget = &self.config.budget;
        let deadline = budget.time.map(|t| start + t);
        let mut lanes: Vec<Lane<D, S, R, B>> = (0..self.trees)
            .map(|i| Lane {
                search: self.tree(i),
                left: budget.iterations.map(|t| iteration_share(t, self.trees, i)),
                iterations: 0,
                elapsed: Duration::ZERO,
                last: None,
            })
            .collect();
        let base = &self.config;
        let rounds = lockstep(&mut lanes, |lane: &mut Lane<D, S, R, B>| {
            if lane.done() {
                return;
            }
            let mut config = base.clone();
            config.budget = Budget {
                iterations: Some(lane.left.map_or(round, |l| l.min(round))),
                time: deadline.map(|d| d.saturating_duration_since(Instant::now())),
                nodes: budget.nodes,
                cancel: budget.cancel.clone(),
            };
            lane.search.set_config(config);
            let r = lane.search.run();
            lane.iterations += r.stats.iterations;
            lane.elapsed += r.stats.elapsed;
            if let Some(left) = lane.left.as_mut() {
                *left = left.saturating_sub(r.stats.iterations);
            }
            lane.last = Some(r);
        });
        // A tree whose share was 0 never ran: its (empty) result.
        for lane in &mut lanes {
            if lane.last.is_none() {
                let mut config = self.config.clone();
                config.budget = Budget {
                    iterations: Some(0),
                    ..budget.clone()
                };
                lane.search.set_config(config);
                lane.last = Some(lane.search.run());
            }
        }
        let elapsed = start.elapsed();
        let mut results = Vec::with_capacity(lanes.len());
        let mut per_tree = Vec::with_capacity(lanes.len());
        for lane in lanes {
            let r = lane.last.expect("every tree has a result");
            per_tree.push(SearchStats {
                iterations: lane.iterations,
                elapsed: lane.elapsed,
                ..r.stats
            });
            results.push(r);
        }
        let reason = lockstep_reason(&results, &per_tree, budget);
        combine(results, per_tree, elapsed, Some(reason), rounds)
    }
}

/// Runs `round` on every lane in lockstep: lane 0 on the calling thread, every other lane on a
/// scoped thread of its own, a barrier after every round. The rounds end after the first in
/// which a lane's search ended at a goal, at the root, on the time limit or on a stop request,
/// or once every lane is done; every thread takes that decision from the same published
/// statuses, so all stop after the same round. Returns the number of rounds.
///
/// Dedicated threads and a spinning barrier, not rayon tasks: a round is a few iterations
/// (tens of microseconds), and waking a parked pool thread for each would cost as much as the
/// round itself.
///
/// A panic in a lane's round (the domain's code) is caught, ends the rounds for every lane
/// after that round's barrier (so no thread waits for ever), and is resumed on the calling
/// thread once every thread has stopped.
fn lockstep<D: Domain, S, R, B, F>(lanes: &mut [Lane<D, S, R, B>], round: F) -> u64
where
    F: Fn(&mut Lane<D, S, R, B>) + Sync,
    Lane<D, S, R, B>: Send,
{
    if lanes.iter().all(Lane::done) {
        return 0;
    }
    let n = lanes.len();
    // Statuses of the round, double-buffered by the round's parity: a thread writes the next
    // round's slot only after the barrier that every thread passes after reading this one.
    let ended: Vec<[AtomicBool; 2]> = (0..n).map(|_| Default::default()).collect();
    let done: Vec<[AtomicBool; 2]> = (0..n).map(|_| Default::default()).collect();
    let barrier = SpinBarrier::new(n);
    let panicked: Mutex<Option<Box<dyn std::any::Any + Send>>> = Mutex::new(None);
    let worker = |i: usize, lane: &mut Lane<D, S, R, B>| -> u64 {
        let mut rounds = 0u64;
        let mut parity = 0usize;
        loop {
            rounds += 1;
            let mut failed = false;
            if !lane.done()
                && let Err(payload) =
                    std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| round(lane)))
            {
                failed = true;
                let mut slot = panicked.lock().unwrap_or_else(|e| e.into_inner());
                slot.get_or_insert(payload);
            }
            ended[i][parity].store(failed || lane.ends_rounds(), Ordering::Relaxed);
            done[i][parity].store(lane.done(), Ordering::Relaxed);
            barrier.wait();
            let stop = ended.iter().any(|e| e[parity].load(Ordering::Relaxed))
                || done.iter().all(|d| d[parity].load(Ordering::Relaxed));
            if stop {
                return rounds;
            }
            parity ^= 1;
        }
    };
    let rounds = std::thread::scope(|scope| {
        let (first, rest) = lanes.split_first_mut().expect("at least one lane");
        for (k, lane) in rest.iter_mut().enumerate() {
            let worker = &worker;
            scope.spawn(move || worker(k + 1, lane));
        }
        worker(0, first)
    });
    if let Some(payload) = panicked.into_inner().unwrap_or_else(|e| e.into_inner()) {
        std::panic::resume_unwind(payload);
    }
    rounds
}

/// A reusable barrier for `n` threads that spins (then yields) instead of parking: the last
/// thread to arrive resets the count and bumps the generation the others wait on.
struct SpinBarrier {
    n: usize,
    count: AtomicUsize,
    generation: AtomicUsize,
}

impl SpinBarrier {
    fn new(n: usize) -> Self {
        SpinBarrier {
            n,
            count: AtomicUsize::new(0),
            generation: AtomicUsize::new(0),
        }
    }

    fn wait(&self) {
        let generation = self.generation.load(Ordering::Acquire);
        if self.count.fetch_add(1, Ordering::AcqRel) + 1 == self.n {
            self.count.store(0, Ordering::Relaxed);
            self.generation.fetch_add(1, Ordering::Release);
            return;
        }
        let mut spins = 0u32;
        while self.generation.load(Ordering::Acquire) == generation {
            if spins < 1 << 12 {
                std::hint::spin_loop();
                spins += 1;
            } else {
                std::thread::yield_now();
            }
        }
    }
}

/// Why a lockstep search ended (see [`ParallelSearch::run_until_goal`]).
fn lockstep_reason<A>(
    results: &[SearchResult<A>],
    per_tree: &[SearchStats],
    budget: &Budget,
) -> StopReason {
    let any = |reason: StopReason| results.iter().any(|r| r.stats.stop_reason == reason);
    for reason in [
        StopReason::Goal,
        StopReason::RootTerminal,
        StopReason::Cancelled,
        StopReason::Time,
    ] {
        if any(reason) {
            return reason;
        }
    }
    if results
        .iter()
        .all(|r| r.stats.stop_reason == StopReason::Exhausted)
    {
        return StopReason::Exhausted;
    }
    let spent = budget
        .iterations
        .is_some_and(|total| per_tree.iter().map(|t| t.iterations).sum::<u64>() >= total);
    if spent || !any(StopReason::Nodes) {
        StopReason::Iterations
    } else {
        StopReason::Nodes
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testing::PathGame;
    use crate::{SearchRng, StopMode, Ucb1};
    use std::sync::Arc;
    use std::sync::atomic::AtomicBool;

    /// States `(depth, sum)`; below depth 4 a node's children are 3 digits drawn from the tree
    /// RNG, so every tree grows a different tree; the goal is a sum of at least 30 at depth 4.
    #[derive(Debug, Clone)]
    struct Digits;

    impl Domain for Digits {
        type State = (u32, u32);
        type Action = u32;
        fn expand(&mut self, s: &(u32, u32), _: usize, rng: &mut SearchRng, out: &mut Vec<u32>) {
            if s.0 < 4 {
                out.extend((0..3).map(|_| (rand::Rng::next_u64(rng) % 10) as u32));
            }
        }
        fn apply(&self, s: &(u32, u32), a: &u32) -> (u32, u32) {
            (s.0 + 1, s.1 + a)
        }
        fn reward(&self, _: &(u32, u32), a: &u32) -> f64 {
            *a as f64 / 10.0
        }
        fn is_goal(&self, s: &(u32, u32)) -> bool {
            s.0 == 4 && s.1 >= 30
        }
        fn is_terminal(&self, s: &(u32, u32)) -> bool {
            s.0 >= 4
        }
    }

    fn first_goal(iterations: u64) -> SearchConfig {
        SearchConfig {
            budget: Budget::iterations(iterations),
            stop: StopMode::FirstGoal,
            max_rollout_depth: 10,
            record_rollout_goals: false,
            ..SearchConfig::default()
        }
    }

    fn in_pool<T: Send>(threads: usize, f: impl FnOnce() -> T + Send) -> T {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(f)
    }

    /// Iterations tree `i` of `seed` needs for its first goal node alone, if it finds one.
    fn serial_goal(seed: u64, i: usize, budget: u64) -> (Option<u64>, SearchResult<u32>) {
        let r = Search::new(Digits, (0, 0), first_goal(budget), tree_seed(seed, i)).run();
        let t = (r.stats.stop_reason == StopReason::Goal).then_some(r.stats.iterations);
        (t, r)
    }

    #[test]
    fn shares_split_the_total_evenly() {
        let shares: Vec<u64> = (0..3).map(|i| iteration_share(10, 3, i)).collect();
        assert_eq!(shares, vec![4, 3, 3]);
        let shares: Vec<u64> = (0..4).map(|i| iteration_share(2, 4, i)).collect();
        assert_eq!(shares, vec![1, 1, 0, 0]);
        assert_eq!(iteration_share(7, 1, 0), 7);
    }

    #[test]
    fn a_goal_found_by_tree_1_ends_the_search_of_every_tree() {
        let (trees, round, budget) = (3usize, 4u64, 3000u64);
        let share = budget / trees as u64;
        let rounds_for = |t: Option<u64>| t.map_or(u64::MAX, |t| t.div_ceil(round));
        // A seed whose tree 1 finds a goal node in an earlier round than trees 0 and 2, late
        // enough that the other trees ran a few rounds.
        let seed = (0..2000u64)
            .find(|&seed| {
                let r: Vec<u64> = (0..trees)
                    .map(|i| rounds_for(serial_goal(seed, i, share).0))
                    .collect();
                r[1] >= 3 && r[1] < r[0] && r[1] < r[2]
            })
            .expect("a seed where tree 1 wins");
        let (t1, alone) = serial_goal(seed, 1, share);
        let t1 = t1.unwrap();
        let result = ParallelSearch::new(Digits, (0, 0), first_goal(budget), seed, trees)
            .run_until_goal(round);
        let rounds = t1.div_ceil(round);
        assert_eq!(result.winner, 1);
        assert_eq!(result.rounds, rounds);
        assert_eq!(result.result.stats.stop_reason, StopReason::Goal);
        // Tree 1 stopped at its goal, the others ran the whole rounds, then stopped too.
        let iterations: Vec<u64> = result.per_tree.iter().map(|s| s.iterations).collect();
        assert_eq!(iterations, vec![rounds * round, t1, rounds * round]);
        assert_eq!(result.result.stats.iterations, 2 * rounds * round + t1);
        assert_eq!(result.per_tree[1].stop_reason, StopReason::Goal);
        assert_eq!(result.per_tree[0].stop_reason, StopReason::Iterations);
        // The winner's solution is the one tree 1 finds alone.
        assert_eq!(result.result.solution, alone.solution);
        assert!(result.result.solution.unwrap().in_tree);
    }

    #[test]
    fn lockstep_results_do_not_depend_on_the_pool_size() {
        for seed in 0..12u64 {
            for trees in 1..=4usize {
                for round in [1u64, 3, 16] {
                    let run = |threads| {
                        in_pool(threads, || {
                            ParallelSearch::new(Digits, (0, 0), first_goal(400), seed, trees)
                                .run_until_goal(round)
                        })
                    };
                    let a = run(1);
                    for b in [run(2), run(3)] {
                        assert_eq!(a.result.solution, b.result.solution);
                        assert_eq!(a.winner, b.winner);
                        assert_eq!(a.rounds, b.rounds);
                        assert_eq!(a.result.stats.stop_reason, b.result.stats.stop_reason);
                        let key = |r: &ParallelResult<u32>| {
                            r.per_tree
                                .iter()
                                .map(|s| (s.iterations, s.nodes, s.stop_reason))
                                .collect::<Vec<_>>()
                        };
                        assert_eq!(
                            key(&a),
                            key(&b),
                            "seed {seed}, {trees} trees, round {round}"
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn one_tree_in_rounds_is_the_serial_search_of_its_seed() {
        for seed in 0..20u64 {
            for stop in [StopMode::FirstGoal, StopMode::Anytime] {
                let config = SearchConfig {
                    stop,
                    ..first_goal(300)
                };
                let serial = Search::new(Digits, (0, 0), config.clone(), tree_seed(seed, 0)).run();
                let rounds = ParallelSearch::new(Digits, (0, 0), config, seed, 1).run_until_goal(7);
                assert_eq!(rounds.result.solution, serial.solution, "seed {seed}");
                assert_eq!(rounds.result.stats.iterations, serial.stats.iterations);
                assert_eq!(rounds.result.stats.nodes, serial.stats.nodes);
                assert_eq!(rounds.result.stats.stop_reason, serial.stats.stop_reason);
                assert_eq!(rounds.result.best_action, serial.best_action);
            }
        }
    }

    #[test]
    fn an_iteration_budget_is_the_total_over_the_trees() {
        let config = SearchConfig {
            max_rollout_depth: 30,
            expand: crate::ExpandTiming::FirstVisit,
            ..SearchConfig {
                budget: Budget::iterations(10),
                ..SearchConfig::default()
            }
        };
        let search = ParallelSearch::new(PathGame, PathGame::start(), config, 5, 3)
            .with_selection(Ucb1::unnormalized(2f64.sqrt()));
        let r = search.run_until_goal(2);
        let iterations: Vec<u64> = r.per_tree.iter().map(|s| s.iterations).collect();
        assert_eq!(iterations, vec![4, 3, 3]);
        assert_eq!(r.result.stats.iterations, 10);
        assert_eq!(r.rounds, 2);
        assert_eq!(r.result.stats.stop_reason, StopReason::Iterations);
        assert!(r.result.solution.is_none());
        // Fewer iterations than trees: the last trees never run.
        let r =
            ParallelSearch::new(PathGame, PathGame::start(), first_goal(2), 5, 4).run_until_goal(8);
        let iterations: Vec<u64> = r.per_tree.iter().map(|s| s.iterations).collect();
        assert_eq!(iterations, vec![1, 1, 0, 0]);
        assert_eq!(r.rounds, 1);
    }

    #[test]
    fn exhausted_trees_end_the_rounds_and_a_stop_request_ends_them_at_once() {
        // Two moves of +1 or +2 from 0: a tree of 7 nodes, enumerated in a few iterations.
        #[derive(Clone)]
        struct Small;
        impl Domain for Small {
            type State = (u8, u8);
            type Action = u8;
            fn expand(&mut self, s: &(u8, u8), _: usize, _: &mut SearchRng, out: &mut Vec<u8>) {
                if s.0 < 2 {
                    out.extend([1, 2]);
                }
            }
            fn apply(&self, s: &(u8, u8), a: &u8) -> (u8, u8) {
                (s.0 + 1, s.1 + a)
            }
            fn reward(&self, _: &(u8, u8), a: &u8) -> f64 {
                f64::from(*a)
            }
            fn is_goal(&self, s: &(u8, u8)) -> bool {
                s.0 == 2
            }
        }
        let anytime = SearchConfig {
            stop: StopMode::Anytime,
            ..first_goal(1_000_000)
        };
        let r = ParallelSearch::new(Small, (0, 0), anytime.clone(), 1, 2).run_until_goal(4);
        assert_eq!(r.result.stats.stop_reason, StopReason::Exhausted);
        assert!(
            r.result.stats.iterations < 40,
            "{}",
            r.result.stats.iterations
        );
        assert_eq!(r.result.solution.unwrap().reward, 4.0);

        let cancel = Arc::new(AtomicBool::new(true));
        let mut cancelled = anytime;
        cancelled.budget.cancel = Some(cancel);
        let r = ParallelSearch::new(Small, (0, 0), cancelled, 1, 2).run_until_goal(4);
        assert_eq!(r.result.stats.stop_reason, StopReason::Cancelled);
        assert_eq!(r.result.stats.iterations, 0);
        assert_eq!(r.rounds, 1);
    }
}
