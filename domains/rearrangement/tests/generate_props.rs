//! The paper suite generator: valid, deterministic, and instance `i` independent of the others.

use proptest::prelude::*;
use rearrangement::generate::{
    SuiteParams, find_cycle, goal_dependency_graph, instance, instance_name, paper_instance,
    try_instance,
};
use rearrangement::scene::Scene;

fn check_valid(scene: &Scene, params: &SuiteParams, objects: usize) -> Result<(), TestCaseError> {
    prop_assert_eq!(scene.len(), objects);
    let back = Scene::from_instance(&scene.to_instance());
    prop_assert_eq!(back.as_ref(), Ok(scene));
    for pts in [&scene.starts, &scene.goals] {
        for i in 0..objects {
            let p = pts[i];
            let r = params.radius;
            prop_assert!(
                p.x >= r && p.x <= params.width - r && p.y >= r && p.y <= params.depth - r
            );
            for q in &pts[..i] {
                prop_assert!((p - *q).length() >= params.spacing);
            }
        }
    }
    prop_assert_eq!(find_cycle(&goal_dependency_graph(scene)), None);
    for (i, id) in scene.ids.iter().enumerate() {
        prop_assert_eq!(id, &format!("o{i}"));
    }
    prop_assert_eq!(scene.home.x, params.home[0]);
    prop_assert_eq!(scene.home.y, params.home[1]);
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    #[test]
    fn paper_instances_are_valid_and_deterministic(
        seed in any::<u64>(),
        objects in 0usize..=8,
        index in 0usize..200,
    ) {
        let params = SuiteParams::paper();
        let a = paper_instance(objects, seed, index);
        check_valid(&a, &params, objects)?;
        let b = instance(&params, objects, seed, index);
        prop_assert_eq!(&a, &b);
        // A neighbour differs (continuous coordinates never coincide).
        if objects > 0 {
            prop_assert_ne!(&a, &paper_instance(objects, seed, index + 1));
            prop_assert_ne!(&a, &paper_instance(objects, seed.wrapping_add(1), index));
        }
    }

    #[test]
    fn scaled_instances_are_valid(seed in any::<u64>(), objects in 9usize..=14, index in 0usize..20) {
        let params = SuiteParams::scaled(objects);
        let s = instance(&params, objects, seed, index);
        check_valid(&s, &params, objects)?;
    }
}

#[test]
fn instance_does_not_depend_on_the_earlier_ones() {
    let later = paper_instance(7, 99, 5);
    let all: Vec<Scene> = (0..6).map(|i| paper_instance(7, 99, i)).collect();
    assert_eq!(all[5], later);
    // Generating other counts in between changes nothing either.
    let _ = paper_instance(8, 99, 5);
    assert_eq!(paper_instance(7, 99, 5), later);
}

#[test]
fn too_crowded_is_an_error_not_a_hang() {
    let e = try_instance(&SuiteParams::paper(), 40, 1, 0);
    assert!(e.is_err());
    let tiny = SuiteParams {
        width: 1.0,
        ..SuiteParams::paper()
    };
    assert!(try_instance(&tiny, 1, 1, 0).is_err());
}

#[test]
fn names() {
    assert_eq!(instance_name(4, 0, 0), "paper-n4-s0-0");
}

/// The suite is pinned: the same seed gives the same instance on every machine and version.
#[test]
fn golden_instance() {
    let s = paper_instance(4, 1, 0);
    let got: Vec<String> = s
        .starts
        .iter()
        .chain(&s.goals)
        .map(|p| format!("{:.9},{:.9}", p.x, p.y))
        .collect();
    assert_eq!(got, GOLDEN);
}

const GOLDEN: [&str; 8] = [
    "12.812791836,14.715399693",
    "5.260319243,16.584994158",
    "8.033335650,11.825656661",
    "11.246611281,6.056137642",
    "17.803930177,1.885333239",
    "7.794834744,9.350710050",
    "10.688010034,14.206777489",
    "13.553691504,4.996414259",
];
