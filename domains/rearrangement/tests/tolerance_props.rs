//! The tolerance gives no shortcut (docs/MODEL.md, *Tunnels and tolerances*): scenes built to sit
//! at the judge's tolerance, and plans that write their positions up to `tol` off, never buy a
//! plan shorter than the truth. The judge reads `from` where the object stands, a `to` within
//! `tol` of the object's goal as the goal, and a start within `tol` of its goal as the goal; so
//! no plan it accepts is shorter than the tight lower bound or than `optimal`'s `proven` length.

use std::f64::consts::TAU;

use proptest::prelude::*;
use rearrangement::geometry::{Point, TOL, Tunnel, same_position};
use rearrangement::plan::{Action, judged_actions};
use rearrangement::planner::{Optimality, PlanOptions};
use rearrangement::registry::{PLANNER_NAMES, planner_by_name};
use rearrangement::render::storyboard_svg;
use rearrangement::scene::{Instance, Scene};
use rearrangement::validate::{Rule, check_action, lower_bounds, validate};
use serde_json::json;

/// How deep the blocker reaches into the tunnel: just past the tolerance.
const DEPTH: f64 = TOL + 1e-5;

/// The largest shift a test writes: within `tol` by a rounding-proof margin.
const SHIFT: f64 = 0.99 * TOL;

fn p(x: f64, y: f64) -> Point {
    Point::new(x, y)
}

fn act(object: usize, from: Point, to: Point) -> Action {
    Action::new(object, from, to)
}

/// The paper's floor (20 x 20, home (10, -2), path width 4, radius 1) with two objects `a` and
/// `b`, loaded as a file would be (`None` when the loader refuses the positions).
fn two_objects(sa: Point, ga: Point, sb: Point, gb: Point) -> Option<Scene> {
    let v = json!({
        "workspace": {"width": 20.0, "depth": 20.0},
        "robot": {"home": [10.0, -2.0], "path_width": 4.0},
        "object_radius": 1.0,
        "objects": [
            {"id": "a", "start": [sa.x, sa.y], "goal": [ga.x, ga.y]},
            {"id": "b", "start": [sb.x, sb.y], "goal": [gb.x, gb.y]}
        ]
    });
    Scene::from_instance(&Instance::from_value(v).ok()?).ok()
}

/// The centre of a disc of radius `rb` that reaches `depth` into the tunnel `T(target)` of an
/// object of radius 1, on side `side` (+1 left of the centre line, -1 right), `frac` of the way
/// along it.
fn blocker(target: Point, frac: f64, side: f64, rb: f64, depth: f64) -> Point {
    let t = Tunnel::new(p(10.0, -2.0), target, 1.0, 4.0);
    let n = p(-t.dir.y, t.dir.x) * side;
    t.origin + t.dir * (frac * t.length) + n * (t.half_width + rb - depth)
}

/// A shift of length `SHIFT` at angle `angle`.
fn shift(angle: f64) -> Point {
    p(angle.cos(), angle.sin()) * SHIFT
}

/// The unit vector across tunnel `T(target)` pointing from its centre line to side `side`.
fn across(target: Point, side: f64) -> Point {
    let t = Tunnel::new(p(10.0, -2.0), target, 1.0, 4.0);
    p(-t.dir.y, t.dir.x) * side
}

/// `optimal`'s plan and whether its length is `proven` (for every plan).
fn optimal(scene: &Scene) -> Option<(Vec<Action>, bool)> {
    let planner = planner_by_name("optimal").expect("registered");
    let planned = planner
        .plan(scene, &PlanOptions::iterations(20_000), 1)
        .ok()?;
    let proven = planned
        .stats
        .optimality
        .is_some_and(|c| c.level == Optimality::Proven);
    Some((planned.actions, proven))
}

/// Whatever the judge accepts is no shorter than the tight bound, nor than `optimal`'s proven
/// length; `optimal`'s own plan is accepted.
fn assert_no_shortcut(scene: &Scene, accepted: &[Vec<Action>]) -> Result<(), TestCaseError> {
    let tight = lower_bounds(scene).steps_tight;
    let best = optimal(scene);
    if let Some((plan, _)) = &best {
        prop_assert!(
            validate(scene, plan).is_ok(),
            "optimal's plan is rejected: {:?}",
            validate(scene, plan).err()
        );
        prop_assert!(plan.len() >= tight);
    }
    for plan in accepted {
        if validate(scene, plan).is_ok() {
            prop_assert!(
                plan.len() >= tight,
                "{} steps below the tight bound {tight}",
                plan.len()
            );
            if let Some((o, true)) = &best {
                prop_assert!(
                    plan.len() >= o.len(),
                    "{} steps below proven {}",
                    plan.len(),
                    o.len()
                );
            }
        }
    }
    Ok(())
}

/// The example: `b` starts `0.9e-4` off its goal, and its goal reaches `1.5e-4` into the
/// placing tunnel of `a`. `optimal` proves 3 steps (b aside, a, b back); the judge used to
/// accept the one step of `a` alone (with `b` at its written start, outside the tunnel).
#[test]
fn a_start_within_tol_of_its_goal_is_the_goal_and_stays_in_the_way() {
    let ga = p(10.0, 15.0); // T(ga): x in [8, 12], y up to 16
    let gb = p(13.0 - 1.5e-4, 8.0);
    let sb = gb + p(0.9e-4, 0.0);
    let sa = p(4.0, 5.0);
    let scene = two_objects(sa, ga, sb, gb).expect("a valid instance");
    assert_eq!(
        scene.starts[1], gb,
        "the start within tol of the goal is the goal"
    );
    let shortcut = vec![act(0, sa, ga)];
    let v = validate(&scene, &shortcut).expect_err("b stands in the placing tunnel");
    assert_eq!((v.step, v.rule), (0, Rule::PlaceTunnel), "{v}");
    let (plan, proven) = optimal(&scene).expect("optimal plans the scene");
    assert!(proven);
    assert_eq!(plan.len(), 3);
    validate(&scene, &plan).expect("optimal's plan is valid");
    assert_eq!(lower_bounds(&scene).steps, 1);
}

/// The mirror image: `b` starts `1.5e-4` deep in the placing tunnel of `a`, its goal `0.9e-4`
/// away only `0.6e-4` deep. `b` is at its goal from the start and out of the way: `optimal`
/// proves one step and the judge accepts it, written exactly or up to `tol` off (`optimal`
/// used to return an invalid one-step plan here, and the judge to accept only the step written
/// off the goal).
#[test]
fn a_start_within_tol_of_its_goal_is_out_of_the_way_when_the_goal_is() {
    let ga = p(10.0, 15.0);
    let gb = p(13.0 - 0.6e-4, 8.0);
    let sb = gb - p(0.9e-4, 0.0);
    let sa = p(4.0, 5.0);
    let scene = two_objects(sa, ga, sb, gb).expect("a valid instance");
    assert_eq!(scene.starts[1], gb);
    let (plan, proven) = optimal(&scene).expect("optimal plans the scene");
    assert!(proven);
    assert_eq!(plan, vec![act(0, sa, ga)]);
    validate(&scene, &plan).expect("valid");
    validate(&scene, &[act(0, sa + p(0.0, SHIFT), ga - p(SHIFT, 0.0))]).expect("valid");
}

/// A `from` written `0.99 tol` across the picking tunnel, away from a disc reaching `tol + 1e-5`
/// into it, used to slip past it: the picking tunnel is that of where the object stands.
#[test]
fn a_shifted_from_moves_no_tunnel() {
    let sa = p(10.0, 15.0);
    let sb = blocker(sa, 0.8, -1.0, 1.0, DEPTH);
    let ga = p(3.0, 5.0);
    let scene = two_objects(sa, ga, sb, sb).expect("a valid instance");
    let from = sa + across(sa, 1.0) * SHIFT;
    assert!(!Tunnel::new(scene.home, from, 1.0, 4.0).blocked_by(sb, 1.0, TOL));
    let v = validate(&scene, &[act(0, from, ga)]).expect_err("b is in the picking tunnel");
    assert_eq!((v.step, v.rule), (0, Rule::PickTunnel), "{v}");
    // Rule 1 still reads the written `from`: `2 tol` off is another position.
    let v = validate(&scene, &[act(0, sa + p(2.0 * TOL, 0.0), ga)]).unwrap_err();
    assert_eq!(v.rule, Rule::From);
}

/// A goal written `0.99 tol` off, out of a tunnel that the true goal reaches into, still blocks
/// it afterwards; and the object counts as at its goal, exactly there.
#[test]
fn a_goal_written_off_is_the_goal() {
    // b's goal reaches into a's placing tunnel T(10, 15); b first moves there, then a.
    let ga = p(10.0, 15.0);
    let gb = blocker(ga, 0.5, 1.0, 1.0, DEPTH);
    let sb = p(17.0, 3.0);
    let sa = p(3.0, 4.0);
    let scene = two_objects(sa, ga, sb, gb).expect("a valid instance");
    let written = gb + across(ga, 1.0) * SHIFT;
    assert!(!Tunnel::new(scene.home, ga, 1.0, 4.0).blocked_by(written, 1.0, TOL));
    check_action(
        &scene,
        &scene.starts,
        &scene.start_angles,
        0,
        &act(1, sb, gb),
    )
    .expect("b's move is valid");
    let plan = vec![act(1, sb, written), act(0, sa, ga)];
    let v = validate(&scene, &plan).expect_err("b at its goal blocks a's placing tunnel");
    assert_eq!((v.step, v.rule), (1, Rule::PlaceTunnel), "{v}");
    // The metrics and the pictures read the plan the same way: b went exactly to its goal.
    let judged = judged_actions(&scene, &plan);
    assert_eq!(judged[0].to, gb);
    let other_order = vec![
        act(0, sa, ga + p(0.0, SHIFT)),
        act(1, sb + p(SHIFT, 0.0), written),
    ];
    let m = validate(&scene, &other_order).expect("a first, then b: valid");
    let exact_order = [act(0, sa, ga), act(1, sb, gb)];
    let exact = validate(&scene, &exact_order).expect("valid");
    assert_eq!(
        m, exact,
        "the same plan, written up to tol off, has the same metrics"
    );
    assert_eq!(
        storyboard_svg(&scene, &other_order),
        storyboard_svg(&scene, &exact_order),
        "and the same pictures"
    );
}

fn point_in_shelf() -> impl Strategy<Value = Point> {
    (1.5f64..18.5, 1.5f64..18.5).prop_map(|(x, y)| p(x, y))
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, .. ProptestConfig::default() })]

    /// A disc standing at its goal (its start written up to `tol` off it) reaches `tol + 1e-5`
    /// into the picking or the placing tunnel of `a`, from either side, part way along; the one
    /// step of `a`, its `from` and `to` written up to `tol` off (across the tunnel, away from the
    /// disc, or any way), is rejected, and whatever the judge accepts is no shorter than the
    /// tight bound or `optimal`'s proven length.
    #[test]
    fn a_disc_just_past_tol_in_a_tunnel_cannot_be_slipped_past(
        sa in point_in_shelf(),
        ga in point_in_shelf(),
        in_pick in any::<bool>(),
        side in prop_oneof![Just(-1.0), Just(1.0)],
        frac in 0.25f64..0.95,
        away in any::<bool>(),
        angles in (0.0f64..TAU, 0.0f64..TAU, 0.0f64..TAU),
    ) {
        prop_assume!((sa - ga).length() > 2.0);
        let target = if in_pick { sa } else { ga };
        let gb = blocker(target, frac, side, 1.0, DEPTH);
        let sb = gb + shift(angles.2);
        let scene = two_objects(sa, ga, sb, gb);
        prop_assume!(scene.is_some());
        let scene = scene.unwrap();
        prop_assume!(scene.inside(1, gb, -1e-3));
        prop_assert_eq!(scene.starts[1], gb);
        let (df, dt) = if away {
            (across(sa, -side) * SHIFT, across(ga, -side) * SHIFT)
        } else {
            (shift(angles.0), shift(angles.1))
        };
        let shortcut = vec![act(0, sa + df, ga + dt)];
        let v = validate(&scene, &shortcut);
        prop_assert!(v.is_err(), "the judge accepted a step past a disc {DEPTH} deep");
        let v = v.unwrap_err();
        prop_assert!(
            matches!(v.rule, Rule::PickTunnel | Rule::PlaceTunnel),
            "{}", v
        );
        assert_no_shortcut(&scene, &[shortcut])?;
    }

    /// `b` is placed at a goal that reaches `tol + 1e-5` into a tunnel of `a`, its `to` written
    /// up to `tol` off (out of the tunnel, or any way); `a` then moves through that tunnel. The
    /// judge puts `b` exactly at its goal, so the second step is rejected.
    #[test]
    fn a_goal_written_off_still_blocks_a_later_tunnel(
        sa in point_in_shelf(),
        ga in point_in_shelf(),
        sb in point_in_shelf(),
        in_pick in any::<bool>(),
        side in prop_oneof![Just(-1.0), Just(1.0)],
        frac in 0.25f64..0.95,
        away in any::<bool>(),
        angle in 0.0f64..TAU,
    ) {
        prop_assume!((sa - ga).length() > 2.0 && (sb - sa).length() > 2.0);
        let target = if in_pick { sa } else { ga };
        let gb = blocker(target, frac, side, 1.0, DEPTH);
        let scene = two_objects(sa, ga, sb, gb);
        prop_assume!(scene.is_some());
        let scene = scene.unwrap();
        prop_assume!(scene.inside(1, gb, -1e-3) && (sb - gb).length() > 2.0);
        // b's own move must be valid, with a at its start.
        prop_assume!(check_action(&scene, &scene.starts, &scene.start_angles, 0, &act(1, sb, gb)).is_ok());
        let written = gb + if away { across(target, side) * SHIFT } else { shift(angle) };
        let plan = vec![act(1, sb, written), act(0, sa, ga)];
        let v = validate(&scene, &plan);
        prop_assert!(v.is_err(), "the judge accepted a goal written off as out of the way");
        let v = v.unwrap_err();
        prop_assert!(
            v.step == 1 && matches!(v.rule, Rule::PickTunnel | Rule::PlaceTunnel),
            "{}", v
        );
        assert_no_shortcut(&scene, &[plan])?;
    }

    /// Every planner, on scenes whose starts lie up to `tol` off their goals and whose other
    /// positions sit up to `tol` from each other's tunnels, writes each goal exactly when it
    /// places an object there, each `from` exactly where the object stands, and a plan the judge
    /// accepts (when it finds one) no shorter than the tight bound.
    #[test]
    fn planners_write_exact_positions(
        sa in point_in_shelf(),
        ga in point_in_shelf(),
        frac in 0.25f64..0.95,
        side in prop_oneof![Just(-1.0), Just(1.0)],
        angle in 0.0f64..TAU,
        deep in any::<bool>(),
    ) {
        prop_assume!((sa - ga).length() > 2.0);
        let depth = if deep { DEPTH } else { TOL - 1e-5 };
        let gb = blocker(ga, frac, side, 1.0, depth);
        let scene = two_objects(sa, ga, gb + shift(angle), gb);
        prop_assume!(scene.is_some());
        let scene = scene.unwrap();
        prop_assume!(scene.inside(1, gb, -1e-3));
        let tight = lower_bounds(&scene).steps_tight;
        for name in PLANNER_NAMES {
            let planner = planner_by_name(name).expect("registered");
            let Ok(planned) = planner.plan(&scene, &PlanOptions::iterations(2_000), 3) else {
                continue;
            };
            let plan = planned.actions;
            let verdict = validate(&scene, &plan);
            prop_assert!(verdict.is_ok(), "{name}: {:?}", verdict.err());
            prop_assert!(plan.len() >= tight, "{name}: {} < {tight}", plan.len());
            let mut at = scene.starts.clone();
            for a in &plan {
                prop_assert_eq!(a.from, at[a.object], "{}: from not exact", name);
                if same_position(a.to, scene.goals[a.object], TOL) {
                    prop_assert_eq!(a.to, scene.goals[a.object], "{}: goal not exact", name);
                }
                at[a.object] = a.to;
            }
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 32, .. ProptestConfig::default() })]

    /// Starts written up to `tol` off their goals load as the goals themselves: the scene, and so
    /// its lower bounds, its precedence graph and every planner's view of it, is exactly that of
    /// the instance with those starts at their goals.
    #[test]
    fn starts_written_off_their_goals_load_as_the_goals(
        index in 0usize..40,
        which in proptest::collection::vec(any::<bool>(), 6),
        angles in proptest::collection::vec(0.0f64..TAU, 6),
    ) {
        let base = rearrangement::generate::paper_instance(6, 0, index).to_instance();
        let mut exact = base.clone();
        let mut shifted = base;
        for i in 0..6 {
            if which[i] {
                let g = exact.objects[i].goal;
                exact.objects[i].start = g;
                let d = shift(angles[i]);
                shifted.objects[i].start = [g[0] + d.x, g[1] + d.y];
            }
        }
        // Moving a start onto its goal may make it overlap another start: not this test's case.
        let Ok(exact) = Scene::from_instance(&exact) else { return Ok(()) };
        let Ok(shifted) = Scene::from_instance(&shifted) else { return Ok(()) };
        prop_assert_eq!(&shifted, &exact);
        prop_assert_eq!(lower_bounds(&shifted), lower_bounds(&exact));
        prop_assert_eq!(
            rearrangement::validate::precedence_graph(&shifted),
            rearrangement::validate::precedence_graph(&exact)
        );
    }
}
