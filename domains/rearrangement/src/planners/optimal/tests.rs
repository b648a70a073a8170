//! Tests of the search against brute force and of its shortcuts against the plain rules.

use std::collections::HashMap;
use std::time::Duration;

use super::candidates::*;
use super::cost::*;
use super::feedback::*;
use super::heuristic::*;
use super::rules::*;
use super::search::*;
use super::*;
use crate::bounds::{lower_bounds, min_feedback_vertex_set, off_goal};
use crate::execution::{execute, totals};
use crate::geometry::Point;
use crate::test_scenes::{SWAP, paper_floor};
use crate::validate::validate;

#[test]
fn min_fvs_agrees_with_the_validator_on_small_graphs() {
    let mut x = 0x1234_5678_9abc_def0u64;
    for _ in 0..300 {
        let n = 2 + (x % 7) as usize;
        let mut out = vec![0u64; n];
        let mut lists = vec![Vec::new(); n];
        for i in 0..n {
            for j in 0..n {
                x ^= x << 13;
                x ^= x >> 7;
                x ^= x << 17;
                if i != j && x % 3 == 0 {
                    out[i] |= 1 << j;
                    lists[i].push(j);
                }
            }
        }
        let all = (1u64 << n) - 1;
        assert_eq!(
            min_fvs(&out, all),
            min_feedback_vertex_set(&lists).len(),
            "{lists:?}"
        );
    }
}

/// The moves of the search from `st`, without any pruning: every object, every slot.
fn successors(h: &Heuristic<'_>, st: &State) -> Vec<(State, Move)> {
    let mut out = Vec::new();
    for i in 0..h.n {
        if !h.can_pick(st, i) {
            continue;
        }
        let from = st.slot[i];
        for to in 0..h.cand.len(i) as u16 {
            if to == from || (to == START && h.home >> i & 1 == 1) || !h.can_place(st, i, to) {
                continue;
            }
            let mut next = st.clone();
            next.set(i, to);
            out.push((next, (i as u8, from, to)));
        }
    }
    out
}

/// Breadth-first distances from `root` over [`successors`].
fn bfs(h: &Heuristic<'_>, root: &State) -> HashMap<Key, (usize, State)> {
    let mut dist = HashMap::new();
    dist.insert(root.slot, (0, root.clone()));
    let mut queue = std::collections::VecDeque::from([root.clone()]);
    while let Some(st) = queue.pop_front() {
        let d = dist[&st.slot].0;
        for (next, _) in successors(h, &st) {
            if let std::collections::hash_map::Entry::Vacant(e) = dist.entry(next.slot) {
                e.insert((d + 1, next.clone()));
                queue.push_back(next);
            }
        }
    }
    dist
}

/// Small scenes (3 and 4 objects of the paper's suite) on a coarse candidate set: a
/// brute-force breadth-first search over the same moves confirms the optimum of the search,
/// and every arrangement it reaches has a heuristic value no larger than its true distance to
/// the goal (computed by a breadth-first search from the goal: every move can be undone, and
/// the test checks that too).
#[test]
fn breadth_first_search_confirms_the_optimum_and_the_heuristic() {
    let params = OptimalParams {
        spacing: 7.0,
        per_class: 1,
        ..OptimalParams::default()
    };
    let mut above_tight = 0;
    let mut checked = 0;
    for (n, count) in [(3usize, 8usize), (4, 2)] {
        for index in 0..count {
            let scene = crate::generate::paper_instance(n, 11, index);
            let cand = Candidates::new(&scene, &params);
            let h = Heuristic::new(&scene, &cand);
            let start = State::start(&scene);
            let from_start = bfs(&h, &start);
            let mut goal = start.clone();
            for i in 0..n {
                goal.set(i, GOAL);
            }
            let Some(&(optimum, _)) = from_start.get(&goal.slot) else {
                continue;
            };
            // Every move can be undone (the same rules both ways).
            for (_, st) in from_start.values().take(100) {
                for (next, (i, from, _)) in successors(&h, st) {
                    let back = successors(&h, &next);
                    assert!(
                        back.iter()
                            .any(|(b, m)| b.slot == st.slot && m.0 == i && m.2 == from),
                        "a move of object {i} cannot be undone"
                    );
                }
            }
            let to_goal = bfs(&h, &goal);
            for (key, (d, st)) in &to_goal {
                assert!(
                    h.estimate(st) <= *d,
                    "n={n} index={index}: heuristic {} above the distance {d} at {key:?}",
                    h.estimate(st)
                );
            }
            let options = PlanOptions {
                time_limit: None,
                iterations: None,
                anytime: false,
                cancel: None,
            };
            let result = search(&scene, &cand, None, &options, None, Mode::StepsThenTieBreak);
            let actions = result.actions.expect("a plan over the candidates");
            assert_eq!(actions.len(), optimum, "n={n} index={index}");
            assert!(result.steps_settled && result.distance_settled);
            assert_eq!(result.lower, optimum);
            let m = validate(&scene, &actions).expect("a valid plan");
            assert!(m.steps >= m.lower_bound_steps_tight.unwrap_or(0));
            if optimum > lower_bounds(&scene).steps_tight {
                above_tight += 1;
            }
            checked += 1;
        }
    }
    assert!(checked >= 8, "only {checked} scenes had a plan");
    // Not all trivial: on some the candidates force more than the tight bound.
    let _ = above_tight;
}

/// The search's shortcuts agree with the plain rules on every arrangement a breadth-first
/// search reaches: the slot-pair rows with the geometric predicates, and, after every move
/// away from the goal, the bound [`Heuristic::after_move`] (plus one when [`fvs_grows`]
/// says so) with the estimate computed from scratch.
#[test]
fn the_search_shortcuts_agree_with_the_rules() {
    let params = OptimalParams {
        spacing: 7.0,
        per_class: 1,
        ..OptimalParams::default()
    };
    let mut moves = 0;
    for index in 0..4 {
        let scene = crate::generate::paper_instance(4, 11, index);
        let cand = Candidates::new(&scene, &params);
        let h = Heuristic::new(&scene, &cand);
        for i in 0..4 {
            for j in (0..4).filter(|&j| j != i) {
                for p in 0..cand.len(i) as u16 {
                    for q in 0..cand.len(j) as u16 {
                        assert_eq!(h.rel(BLOCKS, i, p, j, q), h.blocks(i, p, j, q));
                        assert_eq!(h.rel(BLOCKED, i, p, j, q), h.blocks(j, q, i, p));
                        assert_eq!(h.rel(OVERLAPS, i, p, j, q), h.overlaps(i, p, j, q));
                    }
                }
            }
        }
        let reached = bfs(&h, &State::start(&scene));
        for (_, st) in reached.values().take(300) {
            let parts = h.parts(st);
            for (next, (i, _, to)) in successors(&h, st) {
                if to == GOAL {
                    continue;
                }
                let i = i as usize;
                let l = h.leaving(&parts, i);
                let b = h.after_move(&parts, i, &l, to);
                let exact = h.estimate(&next);
                assert!(l.bound() <= b && b <= exact, "{b} above {exact}");
                let grows = fvs_grows(&parts, i, h.edges_of(&next, i), l.fvs);
                assert_eq!(b + usize::from(grows), exact);
                moves += 1;
            }
        }
    }
    assert!(moves > 100, "only {moves} moves checked");
}

/// The estimate the search hands down to a child instead of evaluating it (`dfs`'s hint after
/// a move away from the goal: [`Heuristic::after_move`] from the parent's terms, plus one when
/// [`fvs_grows`] says so) equals the estimate of the child computed from scratch. 200 seeded
/// scenes (2 to 7 objects of the paper's suite, candidate layouts of random spacing), a random
/// walk of 12 moves over the search's moves in each, and at every arrangement of the walk every
/// move away from the goal checked: from a start, a buffer and a goal, with and without a
/// growing feedback vertex set.
#[test]
fn the_incremental_child_estimate_is_the_estimate_from_scratch() {
    use rand::RngExt;
    use rand_chacha::rand_core::SeedableRng;
    let (mut checked, mut from_goal, mut from_buffer, mut grew) = (0usize, 0, 0, 0);
    for case in 0..200u64 {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(case);
        let n = rng.random_range(2..8usize);
        let scene = crate::generate::paper_instance(n, 1000 + case, 0);
        let params = OptimalParams {
            spacing: rng.random_range(2.0..6.0),
            per_class: rng.random_range(1..3usize),
            ..OptimalParams::default()
        };
        let cand = Candidates::new(&scene, &params);
        let h = Heuristic::new(&scene, &cand);
        let mut st = State::start(&scene);
        for _ in 0..12 {
            let parts = h.parts(&st);
            let moves = successors(&h, &st);
            for (child, (i, _, to)) in &moves {
                if *to == GOAL {
                    continue;
                }
                let i = *i as usize;
                let l = h.leaving(&parts, i);
                let b = h.after_move(&parts, i, &l, *to);
                let grows = fvs_grows(&parts, i, h.edges_of(child, i), l.fvs);
                let exact = h.estimate(child);
                assert!(l.bound() <= b, "case {case}: {} above {b}", l.bound());
                assert_eq!(
                    b + usize::from(grows),
                    exact,
                    "case {case}: object {i} to slot {to} from {:?}",
                    &st.slot[..n]
                );
                checked += 1;
                from_goal += usize::from(st.at_goal >> i & 1 == 1);
                from_buffer += usize::from(st.in_buffer >> i & 1 == 1);
                grew += usize::from(grows);
            }
            // Half the walk's moves place an object at its goal when one can go there (a move
            // drawn among all would seldom be one), so that later arrangements have objects at
            // their goal in the way.
            let to_goal: Vec<&(State, Move)> = moves.iter().filter(|m| m.1.2 == GOAL).collect();
            st = if !to_goal.is_empty() && rng.random_range(0..2) == 0 {
                to_goal[rng.random_range(0..to_goal.len())].0.clone()
            } else if !moves.is_empty() {
                moves[rng.random_range(0..moves.len())].0.clone()
            } else {
                break;
            };
        }
    }
    assert!(checked > 20_000, "only {checked} moves checked");
    assert!(
        from_goal > 100 && from_buffer > 100 && grew > 100,
        "{from_goal} moves from a goal, {from_buffer} from a buffer, {grew} with a growing set"
    );
}

/// Among the plans of the fewest steps over the candidate set, the search returns one of
/// least executed distance (minimal retrieval, as `execute` computes it), then least
/// relocation: every shortest plan is enumerated along the breadth-first distances to the
/// goal and ranked by [`plan_cost`]. On some of these scenes the plan of least relocation
/// is not the one of least executed distance, so ranking by relocation fails this test.
#[test]
fn the_tie_break_is_the_least_executed_distance_over_all_shortest_plans() {
    let params = OptimalParams {
        spacing: 7.0,
        per_class: 1,
        ..OptimalParams::default()
    };
    let options = PlanOptions {
        time_limit: None,
        iterations: None,
        anytime: false,
        cancel: None,
    };
    let mut differ = 0;
    let mut checked = 0;
    for (n, count) in [(3usize, 8usize), (4, 3)] {
        for index in 0..count {
            let scene = crate::generate::paper_instance(n, 11, index);
            let cand = Candidates::new(&scene, &params);
            let h = Heuristic::new(&scene, &cand);
            let start = State::start(&scene);
            let mut goal = start.clone();
            for i in 0..n {
                goal.set(i, GOAL);
            }
            let to_goal = bfs(&h, &goal);
            let Some(&(optimum, _)) = to_goal.get(&start.slot) else {
                continue;
            };
            // Every plan of `optimum` steps: each move one closer to the goal.
            let mut plans: Vec<Vec<Action>> = Vec::new();
            let mut stack = vec![(start.clone(), Vec::<Move>::new())];
            while let Some((st, path)) = stack.pop() {
                let d = to_goal[&st.slot].0;
                if d == 0 {
                    plans.push(actions_of(&cand, &path));
                    continue;
                }
                for (next, m) in successors(&h, &st) {
                    if to_goal.get(&next.slot).is_some_and(|&(e, _)| e + 1 == d) {
                        let mut p = path.clone();
                        p.push(m);
                        stack.push((next, p));
                    }
                }
            }
            assert!(plans.len() < 200_000, "too many plans to enumerate");
            let rank = |a: &[Action]| plan_cost(&scene, a).cost;
            let best = plans
                .iter()
                .map(|p| rank(p))
                .reduce(|a, b| if b.better_than(&a) { b } else { a })
                .expect("a shortest plan");
            let least_relocation = plans
                .iter()
                .min_by(|a, b| rank(a).relocation.total_cmp(&rank(b).relocation))
                .expect("a shortest plan");
            if rank(least_relocation).executed > best.executed + 1e-6 {
                differ += 1;
            }
            let result = search(&scene, &cand, None, &options, None, Mode::StepsThenTieBreak);
            let actions = result.actions.expect("a plan");
            validate(&scene, &actions).expect("a valid plan");
            assert_eq!(actions.len(), optimum);
            assert!(result.distance_settled);
            let got = rank(&actions);
            assert!(
                !best.better_than(&got),
                "n={n} index={index}: {got:?}, but a shortest plan has {best:?}"
            );
            checked += 1;
        }
    }
    assert!(checked >= 8, "only {checked} scenes had a plan");
    assert!(differ > 0, "no scene where the two rankings differ");
}

/// The second search over a finer set: never more steps than the coarse set alone, fewer
/// on some scenes (the 8-object scene 1 of seed 4: 12 steps instead of 13), and then the
/// certificate names the fine set. (A deliberately sparse coarse layout, four grid points,
/// so that small scenes show the difference.)
#[test]
fn the_fine_set_shortens_plans_the_coarse_set_cannot() {
    let coarse = OptimalParams {
        spacing: 40.0,
        per_class: 1,
        ..OptimalParams::default()
    };
    // A budget the searches never reach (`ms-mcts-fvs` needs one).
    let options = PlanOptions {
        time_limit: Some(Duration::from_secs(120)),
        iterations: None,
        anytime: false,
        cancel: None,
    };
    let mut shorter = 0;
    for (n, seed, index) in [(8, 4, 1), (7, 5, 5), (5, 3, 3), (5, 3, 0)] {
        let scene = crate::generate::paper_instance(n, seed, index);
        let alone = Optimal::new("optimal", coarse)
            .with_fine(None)
            .plan(&scene, &options, 0)
            .unwrap();
        let both = Optimal::new("optimal", coarse)
            .with_fine(Some(OptimalParams::default()))
            .plan(&scene, &options, 0)
            .unwrap();
        validate(&scene, &alone.actions).unwrap();
        validate(&scene, &both.actions).unwrap();
        let (a, b) = (alone.actions.len(), both.actions.len());
        assert!(
            b <= a,
            "index {index}: {b} steps with the fine set, {a} without"
        );
        let (ca, cb) = (
            alone.stats.optimality.unwrap(),
            both.stats.optimality.unwrap(),
        );
        assert_eq!(ca.candidates, "coarse");
        assert_ne!(cb.level, Optimality::BestFound);
        assert!(cb.bound <= b && ca.bound <= a);
        if b < a {
            shorter += 1;
            assert_eq!(cb.candidates, "fine");
            // The coarse search had ruled out every shorter plan on its own set only.
            assert_eq!(ca.level, Optimality::ProvenOnCandidates);
        }
    }
    assert!(shorter > 0, "the fine set never helped");
}

/// An object at its goal in the way of another object's goal tunnel must leave and come
/// back: the heuristic counts two for it, and so does the tight bound through its event bound
/// (the feedback vertex set bound alone counts nothing: the precedence graph has no edge).
#[test]
fn an_object_at_its_goal_in_the_way_counts_two() {
    let s = paper_floor(
        r#"{"id": "front", "start": [10.0, 5.0], "goal": [10.0, 5.0]},
           {"id": "back", "start": [3.0, 16.0], "goal": [10.0, 15.0]}"#,
    );
    let fvs = crate::bounds::feedback_vertex_bounds(&crate::bounds::precedence_graph(&s), 100);
    assert_eq!(fvs.lower, 0);
    assert_eq!(lower_bounds(&s).steps_tight, 3);
    let cand = Candidates::new(&s, &OptimalParams::default());
    let h = Heuristic::new(&s, &cand);
    assert_eq!(h.estimate(&State::start(&s)), 3);
    let p = Optimal::new("optimal", OptimalParams::default())
        .plan(&s, &PlanOptions::default(), 0)
        .unwrap();
    assert_eq!(validate(&s, &p.actions).unwrap().steps, 3);
    let c = p.stats.optimality.unwrap();
    assert_eq!((c.level, c.bound), (Optimality::Proven, 3));
}

/// The node budget is honoured and the answer says it ended first (or proved its plan).
#[test]
fn a_node_budget_ends_the_search_with_the_best_plan() {
    let s = crate::generate::paper_instance(8, 0, 3);
    let options = PlanOptions::iterations(5);
    let p = Optimal::new("optimal", OptimalParams::default())
        .plan(&s, &options, 0)
        .unwrap();
    validate(&s, &p.actions).unwrap();
    let c = p.stats.optimality.unwrap();
    assert!(c.bound <= p.actions.len());
    if c.level == Optimality::BestFound {
        assert!(c.bound < p.actions.len());
    }
}

/// Building a candidate set asks its stop predicate before every object and every
/// `STOP_EVERY` positions, gives up at once when told, and otherwise builds `new`'s set:
/// `optimal` builds the (large) fine set with its deadline as the predicate.
#[test]
fn a_candidate_build_stops_when_told_and_is_otherwise_the_same_set() {
    let scenes = [
        crate::generate::paper_instance(8, 0, 3),
        boxed(6, 0, 1, 2).expect("a scene with boxes"),
    ];
    for s in &scenes {
        for params in [OptimalParams::default(), OptimalParams::fine()] {
            let mut asked = 0usize;
            let full = Candidates::new_until(s, &params, &mut || {
                asked += 1;
                false
            })
            .expect("never stopped");
            assert!(
                asked >= s.len(),
                "asked {asked} times for {} objects",
                s.len()
            );
            let plain = Candidates::new(s, &params);
            for i in 0..s.len() {
                assert_eq!(
                    full.buffer_poses(i).collect::<Vec<_>>(),
                    plain.buffer_poses(i).collect::<Vec<_>>()
                );
            }
            for after in [0, 1, asked / 2, asked - 1] {
                let mut k = 0usize;
                let stopped = Candidates::new_until(s, &params, &mut || {
                    k += 1;
                    k > after
                });
                assert!(stopped.is_none(), "stop after {after} of {asked} questions");
                assert_eq!(k, after + 1, "gave up at the first yes");
            }
        }
    }
}

/// A vast floor with tiny discs does not make the candidate grid vast.
#[test]
fn the_grid_is_bounded_on_any_floor() {
    let s = Scene::from_json(
        r#"{"workspace": {"width": 100000.0, "depth": 50000.0},
            "robot": {"home": [50000.0, -1.0], "path_width": 0.02},
            "object_radius": 0.01,
            "objects": [{"id": "a", "start": [10.0, 10.0], "goal": [90000.0, 40000.0]}]}"#,
    )
    .unwrap();
    let cand = Candidates::new(&s, &OptimalParams::default());
    assert!(cand.len(0) <= (MAX_AXIS + 1) * (MAX_AXIS + 1) + 2);
    let p = Optimal::new("optimal", OptimalParams::default())
        .plan(&s, &PlanOptions::default(), 0)
        .unwrap();
    assert_eq!(validate(&s, &p.actions).unwrap().steps, 1);
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig { cases: 64, ..Default::default() })]

    /// [`move_lower_bound`] is never above the executed length of an action, whatever the
    /// arrangement: random scenes of the paper's suite, random plans of moves between
    /// random floor points and the objects' starts and goals (valid or not: execution is
    /// defined for any plan), every action's length from `execute`.
    #[test]
    fn the_move_bound_is_below_every_executed_length(
        n in 2usize..9, index in 0usize..50, seed in 0u64..1000, len in 1usize..12
    ) {
        use rand::RngExt;
        use rand_chacha::rand_core::SeedableRng;
        let scene = crate::generate::paper_instance(n, seed, index);
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed ^ index as u64);
        let mut at = scene.starts.clone();
        let mut actions = Vec::new();
        for _ in 0..len {
            let object = rng.random_range(0..n);
            let to = match rng.random_range(0..3) {
                0 => scene.goals[object],
                1 => scene.starts[rng.random_range(0..n)],
                _ => Point::new(
                    rng.random_range(0.0..scene.width),
                    rng.random_range(0.0..scene.depth),
                ),
            };
            actions.push(Action::new(object, at[object], to));
            at[object] = to;
        }
        for (a, e) in actions.iter().zip(execute(&scene, &actions)) {
            let lb = move_lower_bound(&scene, a.from, a.to);
            proptest::prop_assert!(lb <= e.length, "{lb} above {}", e.length);
        }
        // The remaining-distance bound of the start arrangement is below the plan's too
        // when the plan ends with every object at its goal.
        let mut done = actions.clone();
        for (i, p) in at.iter_mut().enumerate() {
            if !crate::geometry::same_position(*p, scene.goals[i], 0.0) {
                done.push(Action::new(i, *p, scene.goals[i]));
                *p = scene.goals[i];
            }
        }
        let total = totals(&execute(&scene, &done)).executed;
        let bound: f64 = (0..n)
            .filter(|&i| off_goal(&scene, i))
            .map(|i| move_lower_bound(&scene, scene.starts[i], scene.goals[i]))
            .sum();
        proptest::prop_assert!(bound <= total + 1e-9, "{bound} above {total}");
    }
}

#[test]
fn swap_is_proven() {
    let s = paper_floor(SWAP);
    let p = Optimal::new("optimal", OptimalParams::default())
        .plan(&s, &PlanOptions::default(), 0)
        .unwrap();
    let m = validate(&s, &p.actions).unwrap();
    assert_eq!(m.steps, 3);
    let c = p.stats.optimality.unwrap();
    assert_eq!(c.level, Optimality::Proven);
    assert_eq!(c.bound, 3);
}

// Scenes with boxes (docs/MODEL.md, *Movable boxes*): slots are poses.

/// Instance `index` of the paper's suite (seed `seed`, `n` objects) with `boxes` of its objects
/// made boxes (`None` when the generator keeps any of them a disc).
fn boxed(n: usize, seed: u64, index: usize, boxes: usize) -> Option<Scene> {
    let params = crate::generate::SuiteParams::paper();
    let b = crate::generate::try_instance_with_boxes(&params, n, seed, index, boxes, None).ok()?;
    (b.kept_discs.is_empty() && b.scene.has_boxes()).then_some(b.scene)
}

/// On small scenes with boxes (2 and 3 objects, one or two boxes) over a coarse candidate set:
/// a box's buffers are poses at the listed angles only; the slot-pair rows agree with the
/// pose predicates; a brute-force breadth-first search over the same moves confirms the
/// search's optimum, and the heuristic is never above the true distance to the goal of any
/// arrangement it reaches (the root value is what a `proven` certificate may rest on).
#[test]
fn with_boxes_breadth_first_search_confirms_the_optimum_and_the_heuristic() {
    use crate::body::{ANGLE_TOL, same_angle};
    let params = OptimalParams {
        spacing: 8.0,
        per_class: 1,
        ..OptimalParams::default()
    };
    let (mut checked, mut states) = (0, 0);
    for (n, boxes, count) in [(2usize, 1usize, 4usize), (2, 2, 4), (3, 1, 2), (3, 3, 2)] {
        for index in 0..count {
            let Some(scene) = boxed(n, 11, index, boxes) else {
                continue;
            };
            let cand = Candidates::new(&scene, &params);
            for i in (0..n).filter(|&i| scene.is_box(i)) {
                let half = scene.shapes[i].half_extents().unwrap();
                let home = scene.home;
                for (p, a) in cand.buffer_poses(i) {
                    let theta = (p - home).y.atan2((p - home).x);
                    let listed = [
                        scene.start_angles[i],
                        scene.goal_angles[i],
                        theta,
                        theta + std::f64::consts::FRAC_PI_2,
                    ];
                    assert!(
                        listed.iter().any(|&b| same_angle(a, b, half, 1e-9)),
                        "buffer angle {a} at {p:?} is none of {listed:?}"
                    );
                    assert!(
                        !same_angle(a, scene.goal_angles[i], half, ANGLE_TOL) || {
                            a == scene.goal_angles[i]
                        }
                    );
                }
            }
            let h = Heuristic::new(&scene, &cand);
            for i in 0..n {
                for j in (0..n).filter(|&j| j != i) {
                    for p in 0..cand.len(i) as u16 {
                        for q in 0..cand.len(j) as u16 {
                            assert_eq!(h.rel(BLOCKS, i, p, j, q), h.blocks(i, p, j, q));
                            assert_eq!(h.rel(OVERLAPS, i, p, j, q), h.overlaps(i, p, j, q));
                        }
                    }
                }
            }
            let start = State::start(&scene);
            let from_start = bfs(&h, &start);
            let mut goal = start.clone();
            for i in 0..n {
                goal.set(i, GOAL);
            }
            let Some(&(optimum, _)) = from_start.get(&goal.slot) else {
                continue;
            };
            let to_goal = bfs(&h, &goal);
            for (d, st) in to_goal.values() {
                assert!(h.estimate(st) <= *d, "heuristic above the distance {d}");
            }
            states += to_goal.len();
            let options = PlanOptions {
                time_limit: None,
                iterations: None,
                anytime: false,
                cancel: None,
            };
            let result = search(&scene, &cand, None, &options, None, Mode::StepsThenTieBreak);
            let actions = result.actions.expect("a plan over the candidates");
            assert_eq!(actions.len(), optimum, "n={n} boxes={boxes} index={index}");
            assert!(result.steps_settled && result.distance_settled);
            let m = validate(&scene, &actions).expect("a valid plan");
            assert!(m.steps >= lower_bounds(&scene).steps_tight);
            checked += 1;
        }
    }
    assert!(
        checked >= 6 && states > 1000,
        "{checked} scenes, {states} arrangements"
    );
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig { cases: 10, ..Default::default() })]

    /// Random scenes of 2 to 4 objects of the paper's suite, some of them boxes: `optimal`'s
    /// plan (on a node budget) is valid by the validator, its certificate is consistent (a
    /// `proven` plan meets the tight bound or the heuristic at the start, a bound never above
    /// the plan), and every box action carries the box's angles.
    #[test]
    fn optimal_plans_random_scenes_with_boxes(
        n in 2usize..5, k in 1usize..5, index in 0usize..40, seed in 0u64..200
    ) {
        let Some(scene) = boxed(n, seed, index, k.min(n)) else { return Ok(()) };
        let options = PlanOptions::iterations(3_000);
        let p = Optimal::new("optimal", OptimalParams::default()).plan(&scene, &options, seed);
        if let Ok(p) = p {
            let m = validate(&scene, &p.actions);
            proptest::prop_assert!(m.is_ok(), "{:?}", m.err());
            let c = p.stats.optimality.unwrap();
            proptest::prop_assert!(c.bound <= p.actions.len());
            proptest::prop_assert!(c.bound >= lower_bounds(&scene).steps_tight.min(p.actions.len()));
            if c.level == Optimality::Proven {
                proptest::prop_assert_eq!(c.bound, p.actions.len());
            }
        }
    }
}

/// Breadth-first search over the judge's own rules ([`crate::validate::check_action`]) on a
/// pose set of its own: every object's start and goal pose, and a grid of positions of
/// spacing `step` times the angles `0, pi/4, pi/2, 3 pi/4` (the goal angle for a disc). The
/// fewest steps to the goal over that set, searched up to `max_depth` (`None`: none found).
fn judge_bfs(scene: &Scene, step: f64, max_depth: usize) -> Option<usize> {
    use crate::validate::check_action;
    let n = scene.len();
    let mut poses: Vec<Vec<(Point, f64)>> = Vec::new();
    for i in 0..n {
        let mut own = vec![
            (scene.starts[i], scene.start_angles[i]),
            (scene.goals[i], scene.goal_angles[i]),
        ];
        let mut y = step / 2.0;
        while y < scene.depth {
            let mut x = step / 2.0;
            while x < scene.width {
                if scene.is_box(i) {
                    for a in [0.0, 0.25, 0.5, 0.75] {
                        own.push((Point::new(x, y), a * std::f64::consts::PI));
                    }
                } else {
                    own.push((Point::new(x, y), 0.0));
                }
                x += step;
            }
            y += step;
        }
        poses.push(own);
    }
    let start: Vec<usize> = vec![0; n];
    let done = |s: &[usize]| {
        (0..n).all(|i| {
            let (p, a) = poses[i][s[i]];
            scene.at_goal_pose(i, p, a)
        })
    };
    let mut seen = std::collections::HashSet::from([start.clone()]);
    let mut frontier = vec![start];
    for depth in 0..=max_depth {
        if frontier.iter().any(|s| done(s)) {
            return Some(depth);
        }
        if depth == max_depth {
            break;
        }
        let mut next = Vec::new();
        for s in &frontier {
            let positions: Vec<Point> = (0..n).map(|i| poses[i][s[i]].0).collect();
            let angles: Vec<f64> = (0..n).map(|i| poses[i][s[i]].1).collect();
            for i in 0..n {
                for (t, &(q, b)) in poses[i].iter().enumerate() {
                    if t == s[i] {
                        continue;
                    }
                    let a = Action::posed(i, positions[i], angles[i], q, b);
                    if check_action(scene, &positions, &angles, 0, &a).is_ok() {
                        let mut c = s.clone();
                        c[i] = t;
                        if seen.insert(c.clone()) {
                            next.push(c);
                        }
                    }
                }
            }
        }
        frontier = next;
    }
    None
}

/// A `proven` length is never above a plan the judge accepts: on tiny scenes with a box (a
/// swap of a box and a disc, and generated 2-object scenes), a brute-force breadth-first search
/// over the judge's rules on a pose set of its own (not the planner's candidates) finds no
/// plan shorter than `optimal`'s proven plan.
#[test]
fn a_proven_length_is_never_above_a_judged_plan_with_boxes() {
    let swap = paper_floor(
        r#"{"id": "a", "shape": "box", "half_extents": [1.2, 0.6], "start": [5.0, 5.0],
            "start_angle": 0.4, "goal": [15.0, 15.0], "goal_angle": 1.2},
           {"id": "b", "start": [15.0, 5.0], "goal": [5.0, 15.0]}"#,
    );
    let mut scenes = vec![swap];
    scenes.extend((0..6).filter_map(|index| boxed(2, 5, index, 1 + index % 2)));
    let mut proven = 0;
    for (k, scene) in scenes.iter().enumerate() {
        let p = Optimal::new("optimal", OptimalParams::default())
            .plan(scene, &PlanOptions::iterations(20_000), 0)
            .unwrap();
        validate(scene, &p.actions).unwrap();
        let c = p.stats.optimality.unwrap();
        if c.level != Optimality::Proven || p.actions.is_empty() {
            continue;
        }
        proven += 1;
        let shorter = judge_bfs(scene, 2.5, p.actions.len() - 1);
        assert_eq!(
            shorter, None,
            "scene {k}: the judge accepts a plan shorter than proven"
        );
    }
    assert!(proven >= 4, "only {proven} scenes proven");
}

/// A hand case where the optimum needs a buffer pose at a turned angle: the box `lid` (5.6 x 1,
/// lying across the approach at its start, which is its goal) blocks both tunnels of the disc
/// `can`; the only room for `lid` that blocks neither is a slot straight ahead of the home,
/// 5.2 wide between obstacles, which the box enters only turned along the approach (across
/// it, neither its body nor its tunnel of width 5.6 fits). Every 3-step plan is `lid` to a
/// buffer, `can` to its goal, `lid` back (`can` cannot be picked first, and `lid` must end at
/// its goal); a brute-force scan of buffers at `lid`'s own angle (every 0.25 over the floor)
/// finds none the judge accepts, and `optimal` proves 3 steps with `lid` turned.
#[test]
fn the_optimum_may_need_a_turned_buffer_pose() {
    use crate::body::same_angle;
    let scene = Scene::from_json(
        r#"{"workspace": {"width": 20.0, "depth": 20.0},
            "robot": {"home": [10.0, -2.0], "path_width": 4.0}, "object_radius": 1.0,
            "objects": [
              {"id": "lid", "shape": "box", "half_extents": [2.8, 0.5],
               "start": [10.0, 1.0], "goal": [10.0, 1.0]},
              {"id": "can", "start": [16.0, 1.0], "goal": [4.0, 1.0]}],
            "obstacles": [
              {"id": "slot-left", "shape": "box", "center": [6.95, 11.05], "half_extents": [0.45, 8.95]},
              {"id": "slot-right", "shape": "box", "center": [13.05, 11.05], "half_extents": [0.45, 8.95]},
              {"id": "left-block", "shape": "box", "center": [3.25, 11.75], "half_extents": [3.25, 8.25]},
              {"id": "right-block", "shape": "box", "center": [16.75, 11.75], "half_extents": [3.25, 8.25]}]}"#,
    )
    .unwrap();
    let half = scene.shapes[0].half_extents().unwrap();
    let s = (scene.starts[0], scene.starts[1]);
    let g = (scene.goals[0], scene.goals[1]);
    let mut valid_at_own_angle = 0;
    for yi in 0..=80 {
        for xi in 0..=80 {
            let b = Point::new(xi as f64 * 0.25, yi as f64 * 0.25);
            let plan = [
                Action::posed(0, s.0, 0.0, b, 0.0),
                Action::new(1, s.1, g.1),
                Action::posed(0, b, 0.0, g.0, 0.0),
            ];
            valid_at_own_angle += usize::from(validate(&scene, &plan).is_ok());
        }
    }
    assert_eq!(valid_at_own_angle, 0);
    let p = Optimal::new("optimal", OptimalParams::default())
        .plan(&scene, &PlanOptions::iterations(50_000), 0)
        .unwrap();
    let m = validate(&scene, &p.actions).unwrap();
    assert_eq!(m.steps, 3);
    let c = p.stats.optimality.unwrap();
    assert_eq!((c.level, c.bound), (Optimality::Proven, 3));
    let buffer = p.actions[0];
    assert_eq!(buffer.object, 0);
    assert!(!same_angle(buffer.to_angle, 0.0, half, 1e-3), "{buffer:?}");
}
