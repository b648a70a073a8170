//! Planner benchmarks, from the innermost query to whole plans: the disc-vs-tunnel blocking
//! test, one buffer proposal (Algorithm 1), one single-stage search (section IV-C) and one whole
//! plan per difficulty level. Run with `cargo bench --bench planner` (about two minutes).

use std::hint::black_box;
use std::time::Duration;

use criterion::{
    BenchmarkId, Criterion, SamplingMode, Throughput, criterion_group, criterion_main,
};
use mcts::{Budget, Search, SearchConfig, StopMode};
use rand::RngExt;
use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::SeedableRng;
use rearrangement::generate::paper_instance;
use rearrangement::geometry::{Point, TOL, Tunnel};
use rearrangement::planner::PlanOptions;
use rearrangement::planners::ms_mcts::buffers::{BufferParams, BufferProposer, Constraints};
use rearrangement::planners::ms_mcts::stage::{Arrangement, StageDomain, StageParams};
use rearrangement::planners::ms_mcts::topology::stage_order;
use rearrangement::registry::{DEFAULT_PLANNER, planner_by_name};
use rearrangement::scene::Scene;

/// The fixed hard instance of the proposal and stage benchmarks.
fn hard() -> Scene {
    paper_instance(8, 0, 0)
}

/// (a) `Tunnel::blocked_by` over 8 random discs on the paper's floor.
fn blocking(c: &mut Criterion) {
    let mut rng = ChaCha8Rng::seed_from_u64(17);
    let home = Point::new(10.0, -2.0);
    let tunnel = Tunnel::new(home, Point::new(12.0, 15.0), 1.0, 4.0);
    let discs: Vec<Point> = (0..8)
        .map(|_| Point::new(rng.random_range(1.0..19.0), rng.random_range(1.0..19.0)))
        .collect();
    let mut g = c.benchmark_group("planner/blocking");
    g.sample_size(10)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(2));
    g.throughput(Throughput::Elements(discs.len() as u64));
    g.bench_function("tunnel_blocked_by_8_discs", |b| {
        b.iter(|| {
            let t = black_box(&tunnel);
            black_box(&discs)
                .iter()
                .filter(|&&q| t.blocked_by(q, 1.0, TOL))
                .count()
        })
    });
    g.finish();
}

/// (b) One buffer proposal for a blocker of the first stage of the hard instance, keeping the
/// object of interest's picking and placing tunnels free.
fn buffers(c: &mut Criterion) {
    let scene = hard();
    let order = stage_order(&scene).expect("a generated instance is acyclic");
    let ok = order[0];
    let keep = [
        scene.tunnel(scene.starts[ok], ok),
        scene.tunnel(scene.goals[ok], ok),
    ];
    let shadow = [(scene.goals[ok], scene.radii[ok])];
    // The object to buffer: one blocking a tunnel of `o_k` if there is one, else the next stage.
    let i = (0..scene.len())
        .find(|&j| {
            j != ok
                && keep
                    .iter()
                    .any(|t| scene.blocks(t, j, scene.starts[j], TOL))
        })
        .unwrap_or(order[1]);
    let positions = scene.starts.clone();
    let mut proposer = BufferProposer::new(BufferParams::default());
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let mut out = Vec::with_capacity(8);
    let mut g = c.benchmark_group("planner/buffers");
    g.sample_size(10)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(2));
    g.bench_function("propose_hard_8", |b| {
        b.iter(|| {
            out.clear();
            proposer.propose(
                &scene,
                black_box(&positions),
                i,
                Constraints {
                    keep_free: &keep,
                    shadow: &shadow,
                },
                &mut rng,
                &mut out,
            );
            out.len()
        })
    });
    g.finish();
}

/// (c) One single-stage search (stage 0 of the hard instance), first goal or 2000 iterations.
fn stage(c: &mut Criterion) {
    let scene = hard();
    let order = stage_order(&scene).expect("a generated instance is acyclic");
    let n = scene.len();
    let domain = StageDomain::new(
        &scene,
        &order,
        0,
        BufferProposer::new(BufferParams::default()),
        StageParams {
            fallback_depth: 2 * n,
            step_cost: 0.0,
            goal_first: false,
            pair_proposals: true,
            cap_penalty: false,
            shuffle_pick_blockers: false,
        },
    );
    let config = SearchConfig {
        budget: Budget::iterations(2000),
        stop: StopMode::FirstGoal,
        max_rollout_depth: 3 * n,
        ..SearchConfig::default()
    };
    let mut g = c.benchmark_group("planner/stage");
    g.sample_size(10)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(3));
    let mut seed = 0u64;
    g.bench_function("stage0_hard_8", |b| {
        b.iter(|| {
            seed += 1;
            let mut search = Search::new(
                domain.clone(),
                Arrangement::start(&scene),
                config.clone(),
                seed,
            );
            search.run().stats.iterations
        })
    });
    g.finish();
}

/// (d) One whole plan per level (easy: 4 objects, medium: 6, hard: 8) for `ms-mcts` and the
/// default planner, with a machine-independent budget of 100,000 iterations.
fn whole_plans(c: &mut Criterion) {
    let options = PlanOptions::iterations(100_000);
    let mut names = vec!["ms-mcts"];
    if DEFAULT_PLANNER != "ms-mcts" {
        names.push(DEFAULT_PLANNER);
    }
    let mut g = c.benchmark_group("planner/plan");
    g.sample_size(10)
        .sampling_mode(SamplingMode::Flat)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(3));
    for (level, objects) in [("easy", 4), ("medium", 6), ("hard", 8)] {
        let scene = paper_instance(objects, 0, 0);
        for &name in &names {
            let planner = planner_by_name(name).expect("a registered planner");
            g.bench_with_input(
                BenchmarkId::new(name, format!("{level}-n{objects}")),
                &scene,
                |b, scene| {
                    b.iter(|| {
                        planner
                            .plan(scene, &options, 0)
                            .map(|p| p.actions.len())
                            .unwrap_or(0)
                    })
                },
            );
        }
    }
    g.finish();
}

criterion_group!(benches, blocking, buffers, stage, whole_plans);
criterion_main!(benches);
