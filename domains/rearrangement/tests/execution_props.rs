//! The turn's swept volume and its two predicates against a dense brute-force reference: the
//! rectangles `R(theta, rho + r)` sampled finely in `theta`, each measured with the tunnel's own
//! disc-vs-rectangle distance.

use proptest::prelude::*;
use rearrangement::execution::{Judge, Turn, TurnCase, execute, motion_length, waypoints};
use rearrangement::geometry::{Point, TOL};
use rearrangement::plan::Action;
use rearrangement::scene::Scene;
use rearrangement::validate::validate_with_motions;

/// A home in front of a 20 x 20 floor, a moved disc `0` from `from` to `to`, and other discs
/// anywhere (the geometry needs no valid arrangement).
#[derive(Debug, Clone)]
struct Setup {
    scene: Scene,
    from: Point,
    to: Point,
}

fn setup() -> impl Strategy<Value = Setup> {
    (
        (2.0..18.0f64, -4.0..-0.3f64, 0.4..1.5f64, 0.0..2.0f64),
        (1.5..18.5f64, 1.5..18.5f64, 1.5..18.5f64, 1.5..18.5f64),
        prop::collection::vec((0.0..20.0f64, 0.0..20.0f64, 0.1..1.5f64), 1..7),
        any::<bool>(),
    )
        .prop_map(|((hx, hy, r, extra), (fx, fy, tx, ty), others, walls)| {
            let mut radii = vec![r];
            let mut starts = vec![Point::new(fx, fy)];
            for &(x, y, rr) in &others {
                radii.push(rr);
                starts.push(Point::new(x, y));
            }
            let r_max = radii.iter().copied().fold(0.0, f64::max);
            let n = radii.len();
            Setup {
                scene: Scene {
                    width: 20.0,
                    depth: 20.0,
                    home: Point::new(hx, hy),
                    path_width: 2.0 * r_max + extra,
                    ids: (0..n).map(|i| format!("o{i}")).collect(),
                    radii,
                    shapes: vec![Default::default(); n],
                    start_angles: vec![0.0; n],
                    goal_angles: vec![0.0; n],
                    goals: starts.clone(),
                    starts,
                    check_walls: walls,
                    obstacles: Vec::new(),
                    heights: Default::default(),
                },
                from: Point::new(fx, fy),
                to: Point::new(tx, ty),
            }
        })
}

impl Setup {
    fn case(&self) -> TurnCase<'_> {
        TurnCase {
            scene: &self.scene,
            arrangement: &self.scene.starts,
            angles: &[],
            object: 0,
            from: self.from,
            from_angle: 0.0,
            to: self.to,
            to_angle: 0.0,
        }
    }

    /// The brute-force reference: is the turn at `rho` blocked at some of `samples + 1` angles
    /// (a disc closer than `r - tol`, or, with walls checked, a rectangle crossing a wall by more
    /// than `tol`)? A `true` is certain: that sampled rectangle is part of the volume.
    fn sampled_blocked(&self, rho: f64, tol: f64, samples: usize) -> bool {
        if rho <= 0.0 {
            return false;
        }
        let s = &self.scene;
        let turn = self.case().turn();
        let length = rho + s.radii[0];
        (0..=samples).any(|i| {
            let theta = turn.theta_lo + turn.span * i as f64 / samples as f64;
            let rect = turn.rectangle(theta, length);
            (1..s.len()).any(|j| rect.distance(s.starts[j]) < s.radii[j] - tol)
                || (s.check_walls && rect.hits_walls(s.width, s.depth, tol))
        })
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    /// The closed form is the minimum over theta: never above the sampled minimum, and never
    /// below it by more than the sampling error `sqrt(L^2 + h^2) span / (2 n)`.
    #[test]
    fn exact_distance_matches_dense_sampling(
        st in setup(),
        q in (-2.0..22.0f64, -4.0..22.0f64),
        rho_frac in 0.0..1.0f64,
    ) {
        let c = st.case();
        let turn = c.turn();
        let length = rho_frac * c.max_reach() + st.scene.radii[0];
        let q = Point::new(q.0, q.1);
        let exact = turn.distance(q, length);
        let n = 20_000;
        let sampled = turn.distance_sampled(q, length, n);
        let err = (length * length + turn.half_width * turn.half_width).sqrt() * turn.span
            / (2.0 * n as f64);
        prop_assert!(exact <= sampled + 1e-9, "exact {exact} above sampled {sampled}");
        prop_assert!(sampled <= exact + err + 1e-9, "exact {exact} too low: sampled {sampled}, err {err}");
    }

    /// The planner's predicate never calls a blocked turn free: wherever it says free, no
    /// sampled rectangle meets a disc (or a wall) at the judge's tolerance.
    #[test]
    fn planner_never_calls_a_blocked_turn_free(st in setup(), rho_frac in 0.0..1.0f64) {
        let c = st.case();
        let rho = rho_frac * c.max_reach();
        if c.turn_free(rho, Judge::Planner) {
            prop_assert!(!st.sampled_blocked(rho, TOL, 4096), "planner: free at {rho}");
        }
        let planner = c.free_reach(Judge::Planner);
        prop_assert!(!st.sampled_blocked(planner, TOL, 4096), "planner reach {planner} blocked");
    }

    /// The judge never calls a free turn blocked beyond `tol`: where it says a disc blocks, a
    /// rectangle sampled densely enough (error at most tol / 2) lies within `r - tol / 2` of it.
    #[test]
    fn judge_never_calls_a_free_turn_blocked(st in setup(), rho_frac in 0.0..1.0f64) {
        let mut st = st;
        st.scene.check_walls = false;
        let c = st.case();
        let rho = rho_frac * c.max_reach();
        if !c.turn_free(rho, Judge::Validator) {
            let turn = c.turn();
            let length = rho + st.scene.radii[0];
            let radius = (length * length + turn.half_width * turn.half_width).sqrt();
            let n = ((radius * turn.span / TOL).ceil() as usize).max(1);
            let s = &st.scene;
            let hit = (1..s.len()).any(|j| {
                turn.distance_sampled(s.starts[j], length, n) < s.radii[j] - 0.5 * TOL
            });
            prop_assert!(hit, "judge: blocked at {rho}, brute force finds it free");
        }
    }

    /// The reach a planner writes lies in `[rho_free - 1e-3, rho_free]` (against discs; with
    /// walls checked, the planner's wall margin is on the distance, so only the upper end
    /// holds), and the judge accepts the turn there.
    #[test]
    fn planner_reach_within_a_millimetre_below_the_free_reach(st in setup()) {
        let c = st.case();
        let judge = c.free_reach(Judge::Validator);
        let planner = c.free_reach(Judge::Planner);
        prop_assert!(planner <= judge + 1e-12, "{planner} > {judge}");
        if !st.scene.check_walls {
            prop_assert!(planner >= judge - 1e-3, "{planner} < {judge} - 1e-3");
        }
        prop_assert!(c.turn_free(planner, Judge::Validator));
        prop_assert!((0.0..=c.max_reach()).contains(&planner));
    }

    /// Waypoints and length agree: the six points' segments plus the arc sum to the formula.
    #[test]
    fn length_is_the_sum_of_the_pieces(st in setup(), rho_frac in 0.0..1.0f64) {
        let c = st.case();
        let rho = rho_frac * c.max_reach();
        let h = st.scene.home;
        let w = waypoints(h, st.from, st.to, rho);
        let span = Turn::new(h, st.from, st.to, 1.0).span;
        let pieces = (w[1] - w[0]).length() + (w[2] - w[1]).length() + rho * span
            + (w[4] - w[3]).length() + (w[5] - w[4]).length();
        prop_assert!((pieces - motion_length(h, st.from, st.to, rho)).abs() < 1e-9);
    }

    /// Every execution of a one-action plan validates with its reach and waypoints.
    #[test]
    fn executions_validate(st in setup()) {
        let mut scene = st.scene.clone();
        // One object alone, moved to a free spot: the plan is valid without the others.
        scene.ids.truncate(1);
        scene.radii.truncate(1);
        scene.starts.truncate(1);
        scene.shapes.truncate(1);
        scene.start_angles.truncate(1);
        scene.goal_angles.truncate(1);
        scene.goals = vec![st.to];
        let actions = [Action::new(0, st.from, st.to)];
        let e = execute(&scene, &actions);
        let motions: Vec<_> = e.iter().map(|x| x.motion()).collect();
        if scene.inside(0, st.to, TOL) && rearrangement::validate::validate(&scene, &actions).is_ok() {
            let m = validate_with_motions(&scene, &actions, &motions);
            prop_assert!(m.is_ok(), "{m:?}");
        }
    }
}
