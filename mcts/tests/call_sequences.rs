//! No sequence of public calls panics: random interleavings of `run`, `step`, `advance`,
//! `advance_to`, `with_selection` (switching between UCB1-Tuned, UCB1 and PUCT variants),
//! `set_config` and the final-choice queries on random synthetic domains.

mod common;

use common::Synthetic;
use mcts::{
    Budget, ChildStats, DirichletNoise, Domain, ExpandTiming, FinalChoice, Fpu, NodeId,
    ProgressiveWidening, Puct, Search, SearchConfig, SearchRng, SelectContext, Selection, StopMode,
    Ucb1, Ucb1Tuned, UnvisitedChild,
};
use proptest::prelude::*;

/// One policy type for every switch (`with_selection` changes the search's type).
#[derive(Debug, Clone, Copy)]
enum AnySelection {
    Tuned(Ucb1Tuned),
    Ucb(Ucb1),
    Puct(Puct),
}

impl Selection for AnySelection {
    fn score(&self, ctx: &SelectContext, child: &ChildStats) -> f64 {
        match self {
            AnySelection::Tuned(s) => s.score(ctx, child),
            AnySelection::Ucb(s) => s.score(ctx, child),
            AnySelection::Puct(s) => s.score(ctx, child),
        }
    }
    fn uses_priors(&self) -> bool {
        matches!(self, AnySelection::Puct(_))
    }
    fn scores_unvisited(&self) -> bool {
        matches!(self, AnySelection::Puct(_))
    }
    fn unvisited_score(&self, ctx: &SelectContext, child: &UnvisitedChild) -> f64 {
        match self {
            AnySelection::Puct(s) => s.unvisited_score(ctx, child),
            _ => f64::INFINITY,
        }
    }
    fn root_noise(&self) -> Option<DirichletNoise> {
        match self {
            AnySelection::Puct(s) => s.root_noise(),
            _ => None,
        }
    }
}

/// The synthetic domain with hashed, unnormalised priors (some zero).
#[derive(Clone, Debug)]
struct WithPriors(Synthetic);

impl Domain for WithPriors {
    type State = <Synthetic as Domain>::State;
    type Action = u64;
    fn expand(&mut self, s: &Self::State, d: usize, rng: &mut SearchRng, out: &mut Vec<u64>) {
        self.0.expand(s, d, rng, out)
    }
    fn apply(&self, s: &Self::State, a: &u64) -> Self::State {
        self.0.apply(s, a)
    }
    fn reward(&self, s: &Self::State, a: &u64) -> f64 {
        self.0.reward(s, a)
    }
    fn terminal_reward(&self, s: &Self::State) -> f64 {
        self.0.terminal_reward(s)
    }
    fn is_goal(&self, s: &Self::State) -> bool {
        self.0.is_goal(s)
    }
    fn is_terminal(&self, s: &Self::State) -> bool {
        self.0.is_terminal(s)
    }
    fn dead_end_penalty(&self) -> Option<f64> {
        self.0.dead_end_penalty()
    }
    fn priors(&mut self, s: &Self::State, actions: &[u64], out: &mut Vec<f64>) {
        out.extend(actions.iter().map(|a| ((s.hash ^ a) % 4) as f64 / 3.0));
    }
}

#[derive(Debug, Clone)]
enum Call {
    Run(u64),
    Step,
    Advance(usize),
    AdvanceTo(u32),
    Select(AnySelection),
    SetConfig(SearchConfig),
    Final(FinalChoice),
}

fn final_choice() -> impl Strategy<Value = FinalChoice> {
    prop_oneof![
        Just(FinalChoice::Solution),
        Just(FinalChoice::MostVisits),
        Just(FinalChoice::BestValue),
        Just(FinalChoice::ProvenBest),
    ]
}

fn selection() -> impl Strategy<Value = AnySelection> {
    prop_oneof![
        Just(AnySelection::Tuned(Ucb1Tuned::default())),
        Just(AnySelection::Ucb(Ucb1::default())),
        Just(AnySelection::Puct(Puct::default())),
        (0.0f64..3.0, 0.0f64..1.0, 0.0f64..2.0, -0.5f64..1.5).prop_map(|(c, fpu, alpha, eps)| {
            AnySelection::Puct(
                Puct::new(c)
                    .with_fpu(Fpu::Constant(fpu))
                    .with_noise(alpha, eps),
            )
        }),
        (0.0f64..3.0, 0.0f64..1.0).prop_map(|(c, r)| {
            AnySelection::Puct(
                Puct::new(c)
                    .with_fpu(Fpu::Reduction(r))
                    .with_noise(0.03, 0.25),
            )
        }),
        Just(AnySelection::Puct(
            Puct::new(f64::NAN).with_noise(f64::NAN, 0.5)
        )),
    ]
}

fn config() -> impl Strategy<Value = SearchConfig> {
    (
        1u64..60,
        any::<bool>(),
        any::<bool>(),
        prop::option::of((0.1f64..3.0, 0.0f64..1.0)),
        any::<bool>(),
        0usize..6,
        final_choice(),
    )
        .prop_map(
            |(iters, first_goal, first_visit, widen, prune, depth, final_choice)| SearchConfig {
                budget: Budget::iterations(iters),
                stop: if first_goal {
                    StopMode::FirstGoal
                } else {
                    StopMode::Anytime
                },
                max_rollout_depth: depth,
                expand: if first_visit {
                    ExpandTiming::FirstVisit
                } else {
                    ExpandTiming::WhenVisited
                },
                widening: widen.map(|(k, alpha)| ProgressiveWidening { k, alpha }),
                prune_exhausted: prune,
                final_choice,
                ..SearchConfig::default()
            },
        )
}

fn call() -> impl Strategy<Value = Call> {
    prop_oneof![
        (1u64..40).prop_map(Call::Run),
        Just(Call::Step),
        (0usize..6).prop_map(Call::Advance),
        (0u32..80).prop_map(Call::AdvanceTo),
        selection().prop_map(Call::Select),
        config().prop_map(Call::SetConfig),
        final_choice().prop_map(Call::Final),
    ]
}

fn domain() -> impl Strategy<Value = WithPriors> {
    (any::<u64>(), 1u32..7, 1u64..5, 3u64..30, any::<bool>()).prop_map(
        |(seed, max_depth, max_branching, goal_mod, random_expand)| {
            WithPriors(Synthetic {
                seed,
                max_depth,
                max_branching,
                goal_mod,
                penalty: Some(1.0),
                random_expand,
            })
        },
    )
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]

    #[test]
    fn no_call_sequence_panics(
        d in domain(),
        cfg in config(),
        calls in prop::collection::vec(call(), 1..25),
        seed in any::<u64>(),
    ) {
        let start = d.0.start();
        let mut search = Search::new(d, start, cfg, seed)
            .with_selection(AnySelection::Tuned(Ucb1Tuned::default()));
        // Whether the current policy uses priors.
        let mut uses = false;
        for c in calls {
            match c {
                Call::Run(n) => {
                    let mut cfg = search.config().clone();
                    cfg.budget = Budget::iterations(n);
                    search.set_config(cfg);
                    let r = search.run();
                    // The default final choice agrees with the solution.
                    if search.config().final_choice == FinalChoice::Solution
                        && let Some(s) = &r.solution
                        && let Some(first) = s.actions.first()
                    {
                        prop_assert_eq!(r.best_action, Some(*first));
                    }
                }
                Call::Step => {
                    search.step();
                }
                Call::Advance(i) => {
                    search.advance(i);
                }
                Call::AdvanceTo(id) => {
                    search.advance_to(NodeId(id));
                }
                Call::Select(s) => {
                    uses = s.uses_priors();
                    search = search.with_selection(s);
                }
                Call::SetConfig(cfg) => search.set_config(cfg),
                Call::Final(rule) => {
                    let a = search.final_action(rule);
                    let c = search.final_child(rule);
                    if rule != FinalChoice::Solution {
                        prop_assert_eq!(a, c.and_then(|c| search.tree().action(c).copied()));
                    }
                }
            }
            let tree = search.tree();
            // Priors are kept for every edge or for none, and for every edge while the policy
            // uses them.
            let with_prior = tree.ids().skip(1).filter(|&id| tree.prior(id).is_some()).count();
            prop_assert!(with_prior == 0 || with_prior == tree.len() - 1);
            if uses {
                prop_assert_eq!(with_prior, tree.len() - 1);
            }
        }
    }
}
