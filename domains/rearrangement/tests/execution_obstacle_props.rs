//! The turn of minimal retrieval against static obstacles: the two predicates against a
//! brute-force reference over `theta` that measures every sampled rectangle `R(theta, rho + r)`
//! with parry's contact query, and every plan of `ms-mcts-fvs` on random scenes with obstacles
//! validated with its reaches.

use std::time::Duration;

use proptest::prelude::*;
use rearrangement::execution::{Judge, Turn, TurnCase, execute};
use rearrangement::generate::{SuiteParams, try_instance_with_obstacles};
use rearrangement::geometry::{Point, TOL};
use rearrangement::obstacles::{Obstacle, obstacle_blocks_tunnel_parry};
use rearrangement::planner::{PlanFailure, PlanOptions};
use rearrangement::registry::planner_by_name;
use rearrangement::scene::Scene;
use rearrangement::validate::validate_with_motions;

/// A home in front of a 20 x 20 floor, one disc moved from `from` to `to`, and obstacles
/// anywhere (the predicates need no valid scene).
#[derive(Debug, Clone)]
struct Setup {
    scene: Scene,
    from: Point,
    to: Point,
}

fn obstacle() -> impl Strategy<Value = Obstacle> {
    (
        (0.0..20.0f64, 0.0..20.0f64),
        any::<bool>(),
        (0.1..1.5f64, 0.1..2.0f64, 0.0..std::f64::consts::PI),
    )
        .prop_map(|((x, y), disc, (a, b, angle))| {
            if disc {
                Obstacle::disc("p", Point::new(x, y), a)
            } else {
                Obstacle::boxed("b", Point::new(x, y), [a, b], angle)
            }
        })
}

fn setup() -> impl Strategy<Value = Setup> {
    (
        (2.0..18.0f64, -4.0..-0.3f64, 0.4..1.5f64, 0.0..2.0f64),
        (1.5..18.5f64, 1.5..18.5f64, 1.5..18.5f64, 1.5..18.5f64),
        prop::collection::vec(obstacle(), 1..5),
    )
        .prop_map(|((hx, hy, r, extra), (fx, fy, tx, ty), obstacles)| Setup {
            scene: Scene {
                width: 20.0,
                depth: 20.0,
                home: Point::new(hx, hy),
                path_width: 2.0 * r + extra,
                ids: vec!["o0".into()],
                radii: vec![r],
                shapes: vec![Default::default()],
                start_angles: vec![0.0],
                goal_angles: vec![0.0],
                starts: vec![Point::new(fx, fy)],
                goals: vec![Point::new(tx, ty)],
                check_walls: false,
                obstacles,
                heights: Default::default(),
            },
            from: Point::new(fx, fy),
            to: Point::new(tx, ty),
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

    fn length(&self, rho: f64) -> f64 {
        rho + self.scene.radii[0]
    }

    /// Whether parry finds an obstacle penetrating `R(theta, rho + r)` deeper than `tol`.
    fn parry_blocked_at(&self, turn: &Turn, theta: f64, rho: f64, tol: f64) -> bool {
        let t = turn.rectangle(theta, self.length(rho));
        self.scene
            .obstacles
            .iter()
            .any(|o| obstacle_blocks_tunnel_parry(o, &t, tol))
    }

    /// The brute force: some of `samples + 1` angles (ends included) where parry finds a
    /// penetration deeper than `tol`. A `true` is certain: that rectangle is part of the volume.
    /// Reach 0, the turn at home, is always free (docs/MODEL.md, *Execution*).
    fn sampled_blocked(&self, rho: f64, tol: f64, samples: usize) -> bool {
        if rho <= 0.0 {
            return false;
        }
        let turn = self.case().turn();
        (0..=samples).any(|i| {
            let theta = turn.theta_lo + turn.span * i as f64 / samples as f64;
            self.parry_blocked_at(&turn, theta, rho, tol)
        })
    }

    /// Whether the turn at `rho` is certainly blocked deeper than `tol / 2` somewhere, and
    /// found so wherever some angle is blocked deeper than `tol`: coarse samples, then a fine
    /// pass (rectangles moving at most `tol / 2`) around every coarse sample within the coarse
    /// error of `tol` (the depth changes by at most `sqrt(L^2 + h^2) dtheta`).
    fn certainly_blocked(&self, rho: f64) -> bool {
        let turn = self.case().turn();
        let length = self.length(rho);
        let radius = (length * length + turn.half_width * turn.half_width).sqrt();
        let coarse = 1024;
        let step = turn.span / coarse as f64;
        let err = radius * step / 2.0;
        let fine = ((radius * step / TOL).ceil() as usize).max(1);
        (0..=coarse).any(|i| {
            let theta = turn.theta_lo + step * i as f64;
            if !self.parry_blocked_at(&turn, theta, rho, TOL - err) {
                return false;
            }
            (0..=fine).any(|j| {
                let t = theta - 0.5 * step + step * j as f64 / fine as f64;
                turn.contains_angle(t) && self.parry_blocked_at(&turn, t, rho, 0.5 * TOL)
            })
        })
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    /// The planner's predicate never calls a blocked turn free: wherever it says free, parry
    /// finds no sampled rectangle penetrated deeper than tol; nor at its free reach.
    #[test]
    fn planner_never_calls_an_obstacle_blocked_turn_free(st in setup(), rho_frac in 0.0..1.0f64) {
        let c = st.case();
        let rho = rho_frac * c.max_reach();
        if c.turn_free(rho, Judge::Planner) {
            prop_assert!(!st.sampled_blocked(rho, TOL, 4096), "planner: free at {rho}");
        }
        let planner = c.free_reach(Judge::Planner);
        prop_assert!(!st.sampled_blocked(planner, TOL, 4096), "planner reach {planner} blocked");
        prop_assert!(c.turn_free(planner, Judge::Validator), "judge rejects the planner's reach");
    }

    /// The judge never calls a free turn blocked beyond tol: where it says blocked, parry finds a
    /// rectangle penetrated deeper than tol / 2 (and the obstacles it names block alone).
    #[test]
    fn judge_never_calls_an_obstacle_free_turn_blocked(st in setup(), rho_frac in 0.0..1.0f64) {
        let c = st.case();
        let rho = rho_frac * c.max_reach();
        if !c.turn_free(rho, Judge::Validator) {
            prop_assert!(st.certainly_blocked(rho), "judge: blocked at {rho}, parry finds it free");
            prop_assert!(!c.blocking_obstacles(rho, Judge::Validator).is_empty());
        } else {
            prop_assert!(c.blocking_obstacles(rho, Judge::Validator).is_empty());
        }
    }

    /// The judge's and the planner's free reaches: the planner's never above.
    #[test]
    fn planner_reach_not_above_the_judges(st in setup()) {
        let c = st.case();
        let judge = c.free_reach(Judge::Validator);
        let planner = c.free_reach(Judge::Planner);
        prop_assert!(planner <= judge + 1e-12, "{planner} > {judge}");
        prop_assert!((0.0..=c.max_reach()).contains(&planner));
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(8))]

    /// Every plan of `ms-mcts-fvs` on random generated scenes with obstacles validates with the
    /// reaches and waypoints `execute` gives it (as `msmcts plan` writes them).
    #[test]
    fn fvs_plans_validate_with_their_reaches(
        n in 3usize..=6,
        seed in 0u64..1000,
        index in 0usize..50,
        k in 1usize..=4,
    ) {
        let scene = try_instance_with_obstacles(&SuiteParams::paper(), n, seed, index, k)
            .expect("instance");
        let options = PlanOptions {
            time_limit: Some(Duration::from_secs(20)),
            iterations: Some(40_000),
            anytime: false,
            cancel: None,
        };
        let planner = planner_by_name("ms-mcts-fvs").expect("ms-mcts-fvs");
        match planner.plan(&scene, &options, seed) {
            Ok(planned) => {
                let e = execute(&scene, &planned.actions);
                let motions: Vec<_> = e.iter().map(|x| x.motion()).collect();
                let verdict = validate_with_motions(&scene, &planned.actions, &motions);
                prop_assert!(verdict.is_ok(), "{:?}", verdict.err());
            }
            Err(PlanFailure::Budget(_)) => prop_assert!(false, "ms-mcts-fvs missed"),
            Err(e) => prop_assert!(false, "{}", e),
        }
    }
}
