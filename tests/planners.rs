//! Every registered planner against the judge (docs/MODEL.md, *Actions and plans* to *The
//! planners*), through public APIs only: plans are valid, deterministic for a fixed seed and
//! iteration budget, budgets are honoured, and the corner cases (empty scene, everything at its
//! goal, a cyclic goal dependency graph) give the answers docs/MODEL.md, *Exit statuses*,
//! prescribes.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use proptest::prelude::*;
use rearrangement::generate::{SuiteParams, instance, paper_instance};
use rearrangement::plan::Action;
use rearrangement::planner::{PlanFailure, PlanOptions, Planned};
use rearrangement::registry::{
    BASELINE_PLANNERS, BENCH_DEFAULT_PLANNERS, DEFAULT_PLANNER, PLANNER_NAMES, planner_by_name,
};
use rearrangement::scene::Scene;
use rearrangement::validate::{lower_bounds, validate};

/// An iteration budget only: deterministic on every machine.
/// Plans `scene` with the planner called `name`.
fn plan(
    name: &str,
    scene: &Scene,
    options: &PlanOptions,
    seed: u64,
) -> Result<Planned, PlanFailure> {
    let planner = planner_by_name(name).unwrap_or_else(|| panic!("unknown planner {name:?}"));
    assert_eq!(planner.name(), name);
    planner.plan(scene, options, seed)
}

/// A short description of an instance for failure messages.
fn describe(scene: &Scene) -> String {
    serde_json::to_string(&scene.to_instance()).expect("an instance serialises")
}

/// Asserts that `actions` is a valid plan of `scene` (docs/MODEL.md, *Actions and plans*) and
/// returns its steps.
fn assert_valid(name: &str, what: &str, scene: &Scene, seed: u64, actions: &[Action]) -> usize {
    match validate(scene, actions) {
        Ok(m) => {
            assert_eq!(m.steps, actions.len());
            let lb = lower_bounds(scene);
            assert!(
                m.steps >= lb.steps_tight && lb.steps_tight >= lb.steps,
                "{name} on {what} (seed {seed}): {} steps against bounds {} / tight {}",
                m.steps,
                lb.steps,
                lb.steps_tight
            );
            assert!(m.relocation_distance >= lb.relocation - 1e-6);
            m.steps
        }
        Err(v) => panic!(
            "{name} returned an invalid plan on {what} (seed {seed}): step {}, rule {}: {}\n\
             instance: {}\nactions: {actions:?}",
            v.step,
            v.rule,
            v.message,
            describe(scene)
        ),
    }
}

/// A scene from instance JSON.
fn scene(json: serde_json::Value) -> Scene {
    Scene::from_json(&json.to_string()).expect("a valid instance")
}

/// An instance on the paper's floor (20 x 20, home (10, -2), path width 4, radius 1).
fn paper_floor(objects: serde_json::Value) -> Scene {
    scene(serde_json::json!({
        "workspace": {"width": 20.0, "depth": 20.0},
        "robot": {"home": [10.0, -2.0], "path_width": 4.0},
        "object_radius": 1.0,
        "objects": objects,
    }))
}

/// The two-disc swap of docs/MODEL.md, *File formats* (here with equal radii): `a` and `b` each
/// block the other's goal tunnel from the start.
fn swap_instance() -> Scene {
    paper_floor(serde_json::json!([
        {"id": "a", "start": [5.0, 5.0], "goal": [15.0, 15.0]},
        {"id": "b", "start": [15.0, 5.0], "goal": [5.0, 15.0]},
    ]))
}

/// Plans `scene` twice with the same seed and budget: a returned plan is valid and both answers
/// are the same plan or the same budget failure.
fn valid_and_deterministic(
    name: &str,
    scene: &Scene,
    what: &str,
    options: &PlanOptions,
    seed: u64,
) -> Result<(), TestCaseError> {
    let first = plan(name, scene, options, seed);
    let second = plan(name, scene, options, seed);
    match (&first, &second) {
        (Ok(a), Ok(b)) => {
            assert_valid(name, what, scene, seed, &a.actions);
            prop_assert_eq!(
                &a.actions,
                &b.actions,
                "{} is not deterministic on {} (seed {})",
                name,
                what,
                seed
            );
            prop_assert_eq!(a.stats.iterations, b.stats.iterations);
        }
        (Err(a @ (PlanFailure::Budget(_) | PlanFailure::Stuck { .. })), Err(b)) => {
            prop_assert_eq!(a, b);
            if let PlanFailure::Stuck { .. } = a {
                prop_assert_eq!(name, "ms-mcts-random-permutation");
            }
        }
        _ => prop_assert!(
            false,
            "{} on {} (seed {}): not deterministic or not a budget failure: {:?} then {:?}",
            name,
            what,
            seed,
            first.as_ref().map(|p| p.actions.len()),
            second.as_ref().map(|p| p.actions.len())
        ),
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]

    /// Every planner of the MS-MCTS family, on the paper's suite: a returned plan is valid, and
    /// the same seed and iteration budget give the same answer.
    #[test]
    fn every_planner_valid_and_deterministic_on_paper_suite(
        objects in 4usize..=8,
        suite_seed in 0u64..1000,
        index in 0usize..80,
        seed in any::<u64>(),
    ) {
        let scene = paper_instance(objects, suite_seed, index);
        let what = format!("paper_instance({objects}, {suite_seed}, {index})");
        let options = PlanOptions::iterations(3000);
        for &name in PLANNER_NAMES {
            if BASELINE_PLANNERS.contains(&name) {
                continue;
            }
            valid_and_deterministic(name, &scene, &what, &options, seed)?;
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 8, ..ProptestConfig::default() })]

    /// The baselines on the paper's suite, with fewer cases and a smaller budget (a failed
    /// PERTS round can add thousands of tree nodes): plans valid, answers deterministic.
    #[test]
    fn baselines_valid_and_deterministic_on_paper_suite(
        objects in 4usize..=8,
        suite_seed in 0u64..1000,
        index in 0usize..80,
        seed in any::<u64>(),
    ) {
        let scene = paper_instance(objects, suite_seed, index);
        let what = format!("paper_instance({objects}, {suite_seed}, {index})");
        for &name in BASELINE_PLANNERS {
            valid_and_deterministic(name, &scene, &what, &PlanOptions::iterations(300), seed)?;
        }
    }
}

/// The benchmark's default list is the MS-MCTS family; with the baselines it is every planner.
#[test]
fn bench_default_is_the_ms_mcts_family() {
    assert!(
        BENCH_DEFAULT_PLANNERS
            .iter()
            .all(|n| n.starts_with("ms-mcts"))
    );
    // Every registered planner is in the default list, a baseline, or the literal random
    // permutation (kept out of the default list on purpose).
    let mut all: Vec<&str> = BENCH_DEFAULT_PLANNERS.to_vec();
    all.push("ms-mcts-random-permutation");
    all.push("optimal");
    all.extend_from_slice(BASELINE_PLANNERS);
    assert_eq!(all, PLANNER_NAMES);
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 6, ..ProptestConfig::default() })]

    /// The scaled suite (larger floors, 9 to 20 objects, so past the default planner's set
    /// enumeration at 16): plans of the default planner and of `ms-mcts` are valid.
    #[test]
    fn plans_valid_on_scaled_suite(
        objects in 9usize..=20,
        suite_seed in 0u64..1000,
        index in 0usize..80,
        seed in any::<u64>(),
    ) {
        let scene = instance(&SuiteParams::scaled(objects), objects, suite_seed, index);
        let what = format!("instance(&SuiteParams::scaled({objects}), {objects}, {suite_seed}, {index})");
        let mut names = vec![DEFAULT_PLANNER];
        if DEFAULT_PLANNER != "ms-mcts" {
            names.push("ms-mcts");
        }
        for name in names {
            match plan(name, &scene, &PlanOptions::iterations(3000), seed) {
                Ok(p) => {
                    assert_valid(name, &what, &scene, seed, &p.actions);
                }
                Err(PlanFailure::Budget(_)) => {}
                Err(e) => prop_assert!(false, "{} on {}: {}", name, what, e),
            }
        }
    }
}

/// `ms-mcts` solves the first six instances of every object count of suite seed 0.
#[test]
fn ms_mcts_solves_paper_suite_seed_0() {
    for n in 4..=8 {
        for i in 0..6 {
            let scene = paper_instance(n, 0, i);
            let what = format!("paper_instance({n}, 0, {i})");
            match plan("ms-mcts", &scene, &PlanOptions::iterations(20_000), 0) {
                Ok(p) => {
                    assert_valid("ms-mcts", &what, &scene, 0, &p.actions);
                }
                Err(e) => panic!("ms-mcts failed on {what} (seed 0): {e}"),
            }
        }
    }
}

/// The two-disc swap is solved by every planner that follows the topology; the FVS variant meets
/// the tight bound of 3 steps.
#[test]
fn swap_instance_solved() {
    let scene = swap_instance();
    assert_eq!(lower_bounds(&scene).steps_tight, 3);
    for &name in PLANNER_NAMES {
        if name == "ms-mcts-random-permutation" {
            continue;
        }
        let p = plan(name, &scene, &PlanOptions::iterations(20_000), 1)
            .unwrap_or_else(|e| panic!("{name} failed on the swap instance: {e}"));
        let steps = assert_valid(name, "the swap instance", &scene, 1, &p.actions);
        if name == "ms-mcts-fvs" {
            assert_eq!(steps, 3, "{name}: {:?}", p.actions);
        }
    }
}

/// Two goals side by side at the same depth, 2.5 apart: each blocks the other's goal tunnel,
/// so no stage order exists and no plan does.
#[test]
fn cyclic_goal_dependency_is_unsolvable() {
    let scene = paper_floor(serde_json::json!([
        {"id": "left", "start": [3.0, 3.0], "goal": [9.0, 10.0]},
        {"id": "right", "start": [17.0, 3.0], "goal": [11.5, 10.0]},
    ]));
    for name in ["ms-mcts", DEFAULT_PLANNER] {
        match plan(name, &scene, &PlanOptions::iterations(3000), 0) {
            Err(PlanFailure::Unsolvable(msg)) => {
                assert!(
                    msg.contains("left") && msg.contains("right"),
                    "{name}: message names both objects: {msg}"
                );
            }
            other => panic!(
                "{name}: expected Unsolvable, got {:?}",
                other.map(|p| p.actions)
            ),
        }
    }
}

/// `"objects": []` is a valid instance and its plan is empty.
#[test]
fn empty_instance_gives_empty_plan() {
    let scene = paper_floor(serde_json::json!([]));
    assert!(scene.is_empty());
    for &name in PLANNER_NAMES {
        let p = plan(name, &scene, &PlanOptions::iterations(3000), 0)
            .unwrap_or_else(|e| panic!("{name} on the empty instance: {e}"));
        assert!(p.actions.is_empty(), "{name}: {:?}", p.actions);
        assert_valid(name, "the empty instance", &scene, 0, &p.actions);
    }
}

/// Every object already at its goal, blocking nobody: nothing to do.
#[test]
fn everything_at_goal_gives_empty_plan() {
    let scene = paper_floor(serde_json::json!([
        {"id": "a", "start": [4.0, 16.0], "goal": [4.0, 16.0]},
        {"id": "b", "start": [10.0, 16.0], "goal": [10.0, 16.0]},
        {"id": "c", "start": [16.0, 16.0], "goal": [16.0, 16.0]},
        {"id": "d", "start": [3.0, 5.0], "goal": [3.0, 5.0]},
    ]));
    assert_eq!(lower_bounds(&scene).steps, 0);
    for &name in PLANNER_NAMES {
        let p = plan(name, &scene, &PlanOptions::iterations(3000), 0)
            .unwrap_or_else(|e| panic!("{name} on the solved instance: {e}"));
        assert!(p.actions.is_empty(), "{name}: {:?}", p.actions);
    }
}

/// A 1 ms limit on a hard instance is honoured (this checks the budget, not the speed).
#[test]
fn tiny_time_limit_is_honoured() {
    let options = PlanOptions {
        time_limit: Some(Duration::from_millis(1)),
        iterations: None,
        anytime: false,
        cancel: None,
    };
    for i in 0..3 {
        let scene = paper_instance(8, 0, i);
        for name in [
            "ms-mcts",
            DEFAULT_PLANNER,
            "ms-mcts-restarts",
            "birrt-mrs",
            "perts-cirs",
            "optimal",
        ] {
            let started = Instant::now();
            let result = plan(name, &scene, &options, 3);
            let elapsed = started.elapsed();
            assert!(
                elapsed < Duration::from_millis(1500),
                "{name} on paper_instance(8, 0, {i}) took {elapsed:?} with a 1 ms limit"
            );
            match result {
                Ok(p) => {
                    assert_valid(name, "a 1 ms plan", &scene, 3, &p.actions);
                }
                Err(PlanFailure::Budget(_)) => {}
                Err(e) => panic!("{name} on paper_instance(8, 0, {i}): {e}"),
            }
        }
    }
}

/// `--anytime` keeps the best plan by (steps, relocation): never more steps than the first plan
/// of the same seed.
#[test]
fn anytime_never_worse_in_steps() {
    let first = PlanOptions::iterations(20_000);
    let anytime = PlanOptions {
        anytime: true,
        cancel: None,
        ..first
    };
    for name in ["ms-mcts", "ms-mcts-fvs"] {
        for (n, i, seed) in [(8, 0, 0), (8, 1, 5), (7, 2, 11), (8, 3, 42)] {
            let scene = paper_instance(n, 0, i);
            let what = format!("paper_instance({n}, 0, {i})");
            let a = plan(name, &scene, &first, seed)
                .unwrap_or_else(|e| panic!("{name} on {what} (seed {seed}): {e}"));
            let b = plan(name, &scene, &anytime, seed)
                .unwrap_or_else(|e| panic!("{name} --anytime on {what} (seed {seed}): {e}"));
            let sa = assert_valid(name, &what, &scene, seed, &a.actions);
            let sb = assert_valid(name, &what, &scene, seed, &b.actions);
            assert!(
                sb <= sa,
                "{name} --anytime on {what} (seed {seed}): {sb} steps, first plan {sa}"
            );
        }
    }
}

/// Options with no time limit, no iteration budget and no cancel flag could retry a stage for
/// ever: every planner refuses them, with or without anytime, even on a scene with nothing to do.
#[test]
fn options_without_any_bound_are_refused() {
    let empty = Scene::from_json(
        r#"{"workspace": {"width": 20.0, "depth": 20.0},
            "robot": {"home": [10.0, -2.0], "path_width": 4.0},
            "object_radius": 1.0, "objects": []}"#,
    )
    .unwrap();
    for anytime in [false, true] {
        let unbounded = PlanOptions {
            time_limit: None,
            iterations: None,
            anytime,
            cancel: None,
        };
        for name in PLANNER_NAMES {
            for scene in [&empty, &paper_instance(6, 0, 1)] {
                match plan(name, scene, &unbounded, 0) {
                    Err(PlanFailure::Unbounded) => {}
                    other => panic!("{name}: expected Unbounded, got {other:?}"),
                }
            }
        }
    }
    // A cancel flag alone bounds the call: the caller can stop it.
    let flag_only = PlanOptions {
        time_limit: None,
        iterations: None,
        anytime: false,
        cancel: Some(Arc::new(AtomicBool::new(false))),
    };
    let scene = paper_instance(6, 0, 1);
    let p = plan("ms-mcts-fvs", &scene, &flag_only, 3).unwrap();
    assert_valid(
        "ms-mcts-fvs",
        "paper_instance(6, 0, 1)",
        &scene,
        3,
        &p.actions,
    );
}

/// Every registered planner, asked to stop from another thread while it keeps improving a hard
/// plan (anytime, a 60 s limit, and once with no limit but the flag), returns soon after: with
/// its best plan so far, valid, or a budget failure. The latency is printed, not asserted
/// tightly (CI shares cores).
#[test]
fn every_planner_stops_when_cancelled() {
    let scene = paper_instance(8, 0, 0);
    for &name in PLANNER_NAMES {
        for time_limit in [Some(Duration::from_secs(60)), None] {
            let flag = Arc::new(AtomicBool::new(false));
            let options = PlanOptions {
                time_limit,
                iterations: None,
                anytime: true,
                cancel: Some(Arc::clone(&flag)),
            };
            let setter = {
                let flag = Arc::clone(&flag);
                std::thread::spawn(move || {
                    std::thread::sleep(Duration::from_millis(200));
                    flag.store(true, Ordering::Relaxed);
                    Instant::now()
                })
            };
            let started = Instant::now();
            let result = plan(name, &scene, &options, 1);
            let returned = Instant::now();
            let set = setter.join().expect("the setter thread");
            let latency = returned.saturating_duration_since(set);
            eprintln!(
                "{name} (time limit {time_limit:?}): returned {latency:?} after the stop request \
                 ({:?} in all)",
                returned - started
            );
            assert!(
                latency < Duration::from_secs(2),
                "{name}: {latency:?} after the stop request"
            );
            match result {
                Ok(p) => {
                    assert_valid(name, "paper_instance(8, 0, 0)", &scene, 1, &p.actions);
                }
                Err(PlanFailure::Budget(_) | PlanFailure::Stuck { .. }) => {}
                Err(e) => panic!("{name} cancelled: {e}"),
            }
        }
    }
}

/// A stage order that breaks the goal dependency graph (the random permutation placing the
/// nearer of two goals in a column first) is reported as stuck, with both ids, not as a budget
/// failure.
#[test]
fn a_goal_behind_a_placed_object_is_reported_stuck() {
    let scene = paper_floor(serde_json::json!([
        {"id": "near", "start": [3.0, 3.0], "goal": [10.0, 6.0]},
        {"id": "far", "start": [17.0, 3.0], "goal": [10.0, 16.0]},
    ]));
    let mut stuck = 0;
    for seed in 0..16 {
        match plan(
            "ms-mcts-random-permutation",
            &scene,
            &PlanOptions::iterations(3000),
            seed,
        ) {
            Ok(p) => {
                assert_valid(
                    "ms-mcts-random-permutation",
                    "the column",
                    &scene,
                    seed,
                    &p.actions,
                );
            }
            Err(PlanFailure::Stuck { object, blocked_by }) => {
                assert_eq!((object.as_str(), blocked_by.as_str()), ("far", "near"));
                stuck += 1;
            }
            Err(e) => panic!("seed {seed}: {e}"),
        }
    }
    assert!(stuck > 0, "no seed drew the order that breaks the graph");
    // The graph-respecting random order never gets stuck.
    for seed in 0..16 {
        let p = plan(
            "ms-mcts-random-order",
            &scene,
            &PlanOptions::iterations(3000),
            seed,
        )
        .unwrap_or_else(|e| panic!("seed {seed}: {e}"));
        assert_valid(
            "ms-mcts-random-order",
            "the column",
            &scene,
            seed,
            &p.actions,
        );
    }
}

/// A scene beyond the planner's object limit is refused with a reason, not a panic.
#[test]
fn too_many_objects_is_unsupported() {
    let objects: Vec<String> = (0..65)
        .map(|i| {
            let (x, y) = (1.5 + 3.0 * (i % 13) as f64, 1.5 + 3.0 * (i / 13) as f64);
            format!(r#"{{"id": "o{i}", "start": [{x}, {y}], "goal": [{x}, {y}]}}"#)
        })
        .collect();
    let scene = Scene::from_json(&format!(
        r#"{{"workspace": {{"width": 40.0, "depth": 16.0}},
            "robot": {{"home": [20.0, -2.0], "path_width": 2.0}},
            "object_radius": 1.0, "objects": [{}]}}"#,
        objects.join(",")
    ))
    .unwrap();
    for name in PLANNER_NAMES {
        match plan(name, &scene, &PlanOptions::iterations(100), 0) {
            Err(PlanFailure::Unsupported(reason)) => assert!(reason.contains("65"), "{reason}"),
            other => panic!("{name}: expected Unsupported, got {other:?}"),
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 12, ..ProptestConfig::default() })]

    /// Post-optimisation (docs/MODEL.md, *The planners*) of an unoptimised `ms-mcts` plan is valid,
    /// never longer and never moves farther; and it is idempotent.
    #[test]
    fn post_optimisation_keeps_plans_valid_and_never_worse(
        objects in 4usize..=8,
        suite_seed in 0u64..1000,
        index in 0usize..80,
        seed in any::<u64>(),
    ) {
        use rearrangement::planners::ms_mcts::postopt::post_optimise;
        let scene = paper_instance(objects, suite_seed, index);
        let what = format!("paper_instance({objects}, {suite_seed}, {index})");
        let raw = plan("ms-mcts-no-postopt", &scene, &PlanOptions::iterations(20_000), seed)
            .unwrap_or_else(|e| panic!("{what}: {e}"));
        let before = validate(&scene, &raw.actions).expect("the raw plan is valid");
        let optimised = post_optimise(&scene, &raw.actions, &|| false);
        let steps = assert_valid("post_optimise", &what, &scene, seed, &optimised);
        let after = validate(&scene, &optimised).expect("valid");
        prop_assert!(steps <= before.steps);
        prop_assert!(after.relocation_distance <= before.relocation_distance + 1e-9);
        prop_assert_eq!(post_optimise(&scene, &optimised, &|| false), optimised);
    }
}

/// `ms-mcts-fvs-exec` builds the default's constructive plan first and more realisations after
/// it, keeping the best by (steps, executed distance, relocation): it is never worse than
/// `ms-mcts-fvs` in steps, nor, at equal steps, in executed distance; and its plans execute
/// validly with their reaches.
#[test]
fn fvs_exec_never_worse_than_fvs() {
    use rearrangement::execution::{Execution, execute, totals};
    use rearrangement::validate::validate_with_motions;
    for (n, i, seed) in [(8, 0, 0), (8, 1, 5), (7, 2, 11), (8, 3, 42), (6, 4, 1)] {
        let scene = paper_instance(n, 0, i);
        let what = format!("paper_instance({n}, 0, {i})");
        let a = plan(
            "ms-mcts-fvs",
            &scene,
            &PlanOptions::iterations(20_000),
            seed,
        )
        .expect("fvs");
        let b = plan(
            "ms-mcts-fvs-exec",
            &scene,
            &PlanOptions::iterations(20_000),
            seed,
        )
        .expect("fvs-exec");
        let sa = assert_valid("ms-mcts-fvs", &what, &scene, seed, &a.actions);
        let sb = assert_valid("ms-mcts-fvs-exec", &what, &scene, seed, &b.actions);
        let (ea, eb) = (execute(&scene, &a.actions), execute(&scene, &b.actions));
        let motions: Vec<_> = eb.iter().map(Execution::motion).collect();
        let m = validate_with_motions(&scene, &b.actions, &motions)
            .unwrap_or_else(|v| panic!("{what}: {v}"));
        let (xa, xb) = (totals(&ea).executed, totals(&eb).executed);
        let judged = m
            .executed_gripper_distance
            .expect("every action has a reach");
        assert!((judged - xb).abs() < 1e-9, "{what}: {judged} vs {xb}");
        assert!(
            sb < sa || (sb == sa && xb <= xa + 1e-9),
            "{what}: fvs-exec {sb} steps {xb:.3}, fvs {sa} steps {xa:.3}"
        );
    }
}
