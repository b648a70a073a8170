//! The plan judge: known valid plans are accepted, and every mutation is rejected with the right
//! rule at the right step.

use proptest::prelude::*;
use rand::RngExt;
use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::SeedableRng;
use rearrangement::generate::{find_cycle, paper_instance};
use rearrangement::geometry::{Point, TOL, discs_overlap};
use rearrangement::plan::{Action, PlanFile};
use rearrangement::scene::Scene;
use rearrangement::validate::{
    Rule, check_action, feedback_vertex_bounds, lower_bounds, metrics, min_feedback_vertex_set,
    precedence_graph, validate, validate_plan_file,
};

fn p(x: f64, y: f64) -> Point {
    Point::new(x, y)
}

fn act(object: usize, from: Point, to: Point) -> Action {
    Action::new(object, from, to)
}

fn swap_scene() -> Scene {
    Scene::from_json(
        r#"{"workspace": {"width": 20.0, "depth": 20.0},
            "robot": {"home": [10.0, -2.0], "path_width": 4.0},
            "object_radius": 1.0,
            "objects": [
              {"id": "a", "start": [5.0, 5.0], "goal": [15.0, 15.0]},
              {"id": "b", "start": [15.0, 5.0], "goal": [5.0, 15.0], "radius": 0.9}]}"#,
    )
    .expect("valid instance")
}

fn swap_plan() -> Vec<Action> {
    vec![
        act(0, p(5.0, 5.0), p(2.0, 8.0)),
        act(1, p(15.0, 5.0), p(5.0, 15.0)),
        act(0, p(2.0, 8.0), p(15.0, 15.0)),
    ]
}

#[test]
fn swap_plan_metrics() {
    let s = swap_scene();
    let m = validate(&s, &swap_plan()).expect("the hand plan of the swap is valid");
    assert_eq!(m.steps, 3);
    assert!((m.relocation_distance - 33.1496).abs() < 1e-4);
    assert!((m.gripper_distance - 78.2572).abs() < 1e-4);
    assert_eq!(m.lower_bound_steps, 2);
    assert!((m.lower_bound_relocation - 28.2843).abs() < 1e-4);
    assert_eq!(m.lower_bound_steps_tight, Some(3));
    assert_eq!(m.planning_time_s, None);
    assert_eq!(metrics(&s, &swap_plan()), m);
    let lb = lower_bounds(&s);
    assert_eq!((lb.steps, lb.steps_tight), (2, 3));
    let g = precedence_graph(&s);
    assert_eq!(g, vec![vec![1], vec![0]]);
}

#[test]
fn swap_straight_is_blocked() {
    let s = swap_scene();
    let e = validate(&s, &[act(0, p(5.0, 5.0), p(15.0, 15.0))]).unwrap_err();
    assert_eq!((e.step, e.rule), (0, Rule::PlaceTunnel));
    assert_eq!(e.objects, vec![0, 1]);
    assert_eq!(
        e.message,
        "step 0: placing tunnel of \"a\" to (15, 15) is blocked by \"b\" at (15, 5)"
    );
    assert_eq!(e.to_string(), e.message);
    let j = e.to_json();
    assert_eq!(j["valid"], false);
    assert_eq!(j["rule"], "place-tunnel");
    assert_eq!(j["step"], 0);
}

#[test]
fn swap_mutations() {
    let s = swap_scene();
    // Moved `from`.
    let mut plan = swap_plan();
    plan[1].from = p(15.0, 5.5);
    let e = validate(&s, &plan).unwrap_err();
    assert_eq!(
        (e.step, e.rule, e.objects.clone()),
        (1, Rule::From, vec![1])
    );
    assert_eq!(e.message, "step 1: \"b\" is at (15, 5), not at (15, 5.5)");
    // Within the tolerance is fine.
    let mut plan = swap_plan();
    plan[1].from = p(15.0, 5.0 + 0.5 * TOL);
    assert!(validate(&s, &plan).is_ok());
    // `to` overlapping another object.
    let mut plan = swap_plan();
    plan[0].to = p(14.0, 5.5);
    let e = validate(&s, &plan).unwrap_err();
    assert_eq!(
        (e.step, e.rule, e.objects.clone()),
        (0, Rule::To, vec![0, 1])
    );
    assert!(
        e.message.contains("overlaps \"b\" at (15, 5)"),
        "{}",
        e.message
    );
    // `to` outside the floor.
    let mut plan = swap_plan();
    plan[0].to = p(0.5, 8.0);
    let e = validate(&s, &plan).unwrap_err();
    assert_eq!((e.step, e.rule), (0, Rule::To));
    assert!(e.message.contains("outside the floor"));
    // Not a number anywhere is a violation, never a panic.
    let mut plan = swap_plan();
    plan[2].to = p(f64::NAN, 8.0);
    assert_eq!(validate(&s, &plan).unwrap_err().rule, Rule::To);
    let mut plan = swap_plan();
    plan[2].from = p(f64::INFINITY, 8.0);
    assert_eq!(validate(&s, &plan).unwrap_err().rule, Rule::From);
    // Missing last step.
    let plan = &swap_plan()[..2];
    let e = validate(&s, plan).unwrap_err();
    assert_eq!(
        (e.step, e.rule, e.objects.clone()),
        (2, Rule::Goal, vec![0])
    );
    assert!(
        e.message
            .contains("\"a\" is at (2, 8), not at its goal (15, 15)")
    );
    // The empty plan leaves both away.
    let e = validate(&s, &[]).unwrap_err();
    assert_eq!(
        (e.step, e.rule, e.objects.clone()),
        (0, Rule::Goal, vec![0, 1])
    );
    // An object index the scene lacks.
    let mut plan = swap_plan();
    plan[1].object = 5;
    assert_eq!(validate(&s, &plan).unwrap_err().rule, Rule::UnknownObject);
    // An unknown id in a plan file.
    let m = validate(&s, &swap_plan()).unwrap();
    let mut file = PlanFile::solved(&s, &swap_plan(), m, "test");
    assert_eq!(validate_plan_file(&s, &file), Ok(m));
    file.actions[2].object = "zz".into();
    let e = validate_plan_file(&s, &file).unwrap_err();
    assert_eq!((e.step, e.rule), (2, Rule::UnknownObject));
    assert_eq!(e.rule.as_str(), "unknown-object");
    assert!(e.message.contains("zz"));
}

fn two_in_a_row() -> Scene {
    Scene::from_json(
        r#"{"workspace": {"width": 20.0, "depth": 20.0},
            "robot": {"home": [10.0, -2.0], "path_width": 4.0},
            "object_radius": 1.0,
            "objects": [
              {"id": "a", "start": [10.0, 5.0], "goal": [10.0, 5.0]},
              {"id": "b", "start": [10.0, 12.0], "goal": [16.0, 16.0]}]}"#,
    )
    .expect("valid instance")
}

#[test]
fn picking_tunnel_blocked() {
    let s = two_in_a_row();
    let e = validate(&s, &[act(1, p(10.0, 12.0), p(16.0, 16.0))]).unwrap_err();
    assert_eq!(
        (e.step, e.rule, e.objects.clone()),
        (0, Rule::PickTunnel, vec![1, 0])
    );
    assert_eq!(
        e.message,
        "step 0: picking tunnel of \"b\" from (10, 12) is blocked by \"a\" at (10, 5)"
    );
    // Moving a out of the way first, then back, is valid; a's own tunnels pass over itself.
    let plan = [
        act(0, p(10.0, 5.0), p(3.0, 3.0)),
        act(1, p(10.0, 12.0), p(16.0, 16.0)),
        act(0, p(3.0, 3.0), p(10.0, 5.0)),
    ];
    let m = validate(&s, &plan).expect("valid");
    assert_eq!((m.steps, m.lower_bound_steps), (3, 1));
    // a stands at its goal in b's way: it must leave and come back (the event bound), so the
    // plan has the fewest steps possible.
    assert_eq!(m.lower_bound_steps_tight, Some(3));
    // Self-blocking is not a violation: a moves along its own tunnel.
    let s2 = Scene {
        goals: vec![p(10.0, 9.0), p(16.0, 16.0)],
        ..two_in_a_row()
    };
    let plan = [act(0, p(10.0, 5.0), p(10.0, 9.0))];
    assert!(check_action(&s2, &s2.starts, &s2.start_angles, 0, &plan[0]).is_ok());
}

#[test]
fn walls_when_asked() {
    let mut s = Scene::from_json(
        r#"{"workspace": {"width": 20.0, "depth": 20.0},
            "robot": {"home": [10.0, -2.0], "path_width": 4.0},
            "object_radius": 1.0,
            "objects": [{"id": "a", "start": [10.0, 10.0], "goal": [1.0, 19.0]}]}"#,
    )
    .expect("valid instance");
    let plan = [act(0, p(10.0, 10.0), p(1.0, 19.0))];
    assert!(validate(&s, &plan).is_ok());
    s.check_walls = true;
    let e = validate(&s, &plan).unwrap_err();
    assert_eq!((e.step, e.rule), (0, Rule::PlaceTunnel));
    assert!(
        e.message.contains("crosses the back wall of the shelf"),
        "{}",
        e.message
    );
}

#[test]
fn empty_instance_empty_plan() {
    let s = Scene::from_json(
        r#"{"workspace": {"width": 20.0, "depth": 20.0},
            "robot": {"home": [10.0, -2.0], "path_width": 4.0},
            "object_radius": 1.0, "objects": []}"#,
    )
    .expect("valid instance");
    let m = validate(&s, &[]).expect("valid");
    assert_eq!(
        (m.steps, m.lower_bound_steps, m.lower_bound_steps_tight),
        (0, 0, Some(0))
    );
}

#[test]
fn fvs_by_hand() {
    // Two disjoint 2-cycles.
    assert_eq!(
        min_feedback_vertex_set(&[vec![1], vec![0], vec![3], vec![2]]).len(),
        2
    );
    // A triangle.
    assert_eq!(
        min_feedback_vertex_set(&[vec![1], vec![2], vec![0]]).len(),
        1
    );
    // A DAG.
    assert!(min_feedback_vertex_set(&[vec![1, 2], vec![2], vec![]]).is_empty());
    // Two triangles sharing node 0: one node suffices.
    assert_eq!(
        min_feedback_vertex_set(&[vec![1, 3], vec![2], vec![0], vec![4], vec![0]]),
        vec![0]
    );
    // The complete digraph on 4 nodes needs 3.
    let k4: Vec<Vec<usize>> = (0..4)
        .map(|i| (0..4).filter(|&j| j != i).collect())
        .collect();
    assert_eq!(min_feedback_vertex_set(&k4).len(), 3);
}

/// The smallest feedback vertex set by enumerating subsets by size.
fn brute_fvs(graph: &[Vec<usize>]) -> usize {
    let n = graph.len();
    (0..=n)
        .find(|&size| {
            (0u32..1 << n)
                .filter(|m| m.count_ones() as usize == size)
                .any(|mask| {
                    let keep = |v: usize| mask & (1 << v) == 0;
                    let sub: Vec<Vec<usize>> = (0..n)
                        .map(|v| {
                            if keep(v) {
                                graph[v].iter().copied().filter(|&w| keep(w)).collect()
                            } else {
                                Vec::new()
                            }
                        })
                        .collect();
                    find_cycle(&sub).is_none()
                })
        })
        .unwrap_or(n)
}

/// A random valid plan by construction: from the starts of a generated scene, random actions
/// that the judge's own single-action check accepts; their final arrangement becomes the goals.
fn random_walk(seed: u64, objects: usize, steps: usize) -> (Scene, Vec<Action>) {
    let mut scene = paper_instance(objects, seed, 0);
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x5eed);
    let mut arr = scene.starts.clone();
    let mut actions = Vec::new();
    'steps: for step in 0..steps {
        for _ in 0..400 {
            let k = rng.random_range(0..objects);
            let r = scene.radii[k];
            let to = p(rng.random_range(r..20.0 - r), rng.random_range(r..20.0 - r));
            let a = act(k, arr[k], to);
            if check_action(&scene, &arr, &scene.start_angles, step, &a).is_ok() {
                arr[k] = to;
                actions.push(a);
                continue 'steps;
            }
        }
        break;
    }
    scene.goals = arr;
    (scene, actions)
}

fn arrangement_before(scene: &Scene, actions: &[Action], step: usize) -> Vec<Point> {
    let mut arr = scene.starts.clone();
    for a in &actions[..step] {
        arr[a.object] = a.to;
    }
    arr
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn fvs_matches_brute_force(
        n in 0usize..9,
        edges in proptest::collection::vec((0usize..9, 0usize..9), 0..24),
    ) {
        let mut g = vec![Vec::new(); n];
        for (a, b) in edges {
            if a < n && b < n && !g[a].contains(&b) {
                g[a].push(b);
            }
        }
        let fvs = min_feedback_vertex_set(&g);
        prop_assert_eq!(fvs.len(), brute_fvs(&g));
        // It is a feedback vertex set.
        let sub: Vec<Vec<usize>> = (0..n)
            .map(|v| if fvs.contains(&v) { Vec::new() } else {
                g[v].iter().copied().filter(|w| !fvs.contains(w)).collect()
            })
            .collect();
        prop_assert!(find_cycle(&sub).is_none());
    }

    /// With any node budget the bounds bracket the true minimum, the set found is a feedback
    /// vertex set, and a search that says it finished is exact.
    #[test]
    fn bounded_fvs_search_brackets_the_minimum(
        n in 0usize..9,
        edges in proptest::collection::vec((0usize..9, 0usize..9), 0..40),
        budget in 0u64..12,
    ) {
        let mut g = vec![Vec::new(); n];
        for (a, b) in edges {
            if a < n && b < n && !g[a].contains(&b) {
                g[a].push(b);
            }
        }
        let exact = brute_fvs(&g);
        let found = feedback_vertex_bounds(&g, budget);
        prop_assert!(found.lower <= exact && exact <= found.set.len(), "{:?} vs {}", found, exact);
        if found.exact {
            prop_assert_eq!(found.lower, exact);
            prop_assert_eq!(found.set.len(), exact);
        }
        let sub: Vec<Vec<usize>> = (0..n)
            .map(|v| if found.set.contains(&v) { Vec::new() } else {
                g[v].iter().copied().filter(|w| !found.set.contains(w)).collect()
            })
            .collect();
        prop_assert!(find_cycle(&sub).is_none());
        prop_assert_eq!(feedback_vertex_bounds(&g, u64::MAX).set.len(), exact);
    }

    #[test]
    fn valid_plans_are_accepted_and_mutations_rejected(
        seed in any::<u64>(),
        objects in 1usize..=7,
        steps in 1usize..=10,
        pick in any::<u64>(),
    ) {
        let (scene, actions) = random_walk(seed, objects, steps);
        prop_assume!(!actions.is_empty());
        // Accepted, with consistent metrics and sound lower bounds.
        let m = validate(&scene, &actions);
        prop_assert!(m.is_ok(), "{:?}", m);
        let m = m.unwrap();
        prop_assert_eq!(m.steps, actions.len());
        let reloc: f64 = actions.iter().map(|a| (a.to - a.from).length()).sum();
        prop_assert!((m.relocation_distance - reloc).abs() < 1e-9);
        prop_assert!(m.lower_bound_steps <= m.steps);
        let tight = m.lower_bound_steps_tight.unwrap_or(usize::MAX);
        prop_assert!(m.lower_bound_steps <= tight && tight <= m.steps);
        prop_assert!(m.lower_bound_relocation <= m.relocation_distance + 1e-9);
        // The plan file round-trips through JSON and is still valid (serde_json's default
        // float parser may be one ulp off, hence the tolerance).
        let file = PlanFile::solved(&scene, &actions, m, "walk");
        prop_assert_eq!(validate_plan_file(&scene, &file), Ok(m));
        let back = PlanFile::from_json(&file.to_json()).expect("parses");
        let mb = validate_plan_file(&scene, &back);
        prop_assert!(mb.is_ok(), "{:?}", mb);
        let mb = mb.unwrap();
        prop_assert_eq!(mb.steps, m.steps);
        prop_assert!((mb.relocation_distance - m.relocation_distance).abs() < 1e-9);
        prop_assert!((mb.gripper_distance - m.gripper_distance).abs() < 1e-9);

        let mut rng = ChaCha8Rng::seed_from_u64(pick);
        let s = rng.random_range(0..actions.len());
        let k = actions[s].object;
        let arr = arrangement_before(&scene, &actions, s);

        // Moved `from`.
        let mut bad = actions.clone();
        bad[s].from += p(0.5, 0.0);
        let e = validate(&scene, &bad).unwrap_err();
        prop_assert_eq!((e.step, e.rule), (s, Rule::From));

        // A `to` on top of another object.
        if objects >= 2 {
            let j = (k + 1 + rng.random_range(0..objects - 1)) % objects;
            let mut bad = actions.clone();
            bad[s].to = arr[j] + p(0.3, -0.2);
            let e = validate(&scene, &bad).unwrap_err();
            prop_assert_eq!((e.step, e.rule), (s, Rule::To));
        }

        // A placing tunnel through another object (searched with the geometric predicates).
        if objects >= 2 {
            for _ in 0..300 {
                let r = scene.radii[k];
                let to = p(rng.random_range(r..20.0 - r), rng.random_range(r..20.0 - r));
                let free = (0..objects)
                    .all(|j| j == k || !discs_overlap(to, r, arr[j], scene.radii[j], TOL));
                let t = scene.tunnel(to, k);
                if free && scene.blockers(&t, &arr, Some(k), TOL).next().is_some() {
                    let mut bad = actions.clone();
                    bad[s].to = to;
                    let e = validate(&scene, &bad).unwrap_err();
                    prop_assert_eq!((e.step, e.rule), (s, Rule::PlaceTunnel));
                    prop_assert_eq!(e.objects[0], k);
                    break;
                }
            }
        }

        // The last step missing.
        let e = validate(&scene, &actions[..actions.len() - 1]).unwrap_err();
        prop_assert_eq!((e.step, e.rule), (actions.len() - 1, Rule::Goal));

        // An unknown id.
        let mut bad = file.clone();
        bad.actions[s].object = "no-such-object".into();
        let e = validate_plan_file(&scene, &bad).unwrap_err();
        prop_assert_eq!((e.step, e.rule), (s, Rule::UnknownObject));
    }

    #[test]
    fn tight_bound_on_the_suite(seed in any::<u64>(), objects in 4usize..=8) {
        let scene = paper_instance(objects, seed, 0);
        let lb = lower_bounds(&scene);
        prop_assert!(lb.steps <= lb.steps_tight && lb.steps_tight <= 2 * lb.steps);
    }
}
