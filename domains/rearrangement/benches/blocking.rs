//! The blocking query (disc vs tunnel, docs/MODEL.md, *Tunnels and tolerances*): tunnels tested per
//! second over random arrangements of 8 discs, with the hand-written fast path and with parry's
//! point distance.

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use rand::RngExt;
use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::SeedableRng;
use rearrangement::generate::paper_instance;
use rearrangement::geometry::{Point, TOL, Tunnel};
use std::hint::black_box;
use std::time::Duration;

/// Random 8-disc arrangements (the paper suite's starts) and, for each, one tunnel to a random
/// floor point per disc.
fn workload() -> Vec<(Vec<Point>, Vec<Tunnel>)> {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    (0..64)
        .map(|i| {
            let s = paper_instance(8, 1, i);
            let tunnels = (0..8)
                .map(|_| {
                    let p = Point::new(rng.random_range(1.0..19.0), rng.random_range(1.0..19.0));
                    Tunnel::new(s.home, p, 1.0, s.path_width)
                })
                .collect();
            (s.starts, tunnels)
        })
        .collect()
}

fn blocking(c: &mut Criterion) {
    let work = workload();
    let tunnels: u64 = work.iter().map(|(_, t)| t.len() as u64).sum();
    let mut group = c.benchmark_group("blocking");
    group.sample_size(10);
    group.warm_up_time(Duration::from_millis(300));
    group.measurement_time(Duration::from_secs(1));
    group.throughput(Throughput::Elements(tunnels));
    group.bench_function(BenchmarkId::new("fast", "8 discs"), |b| {
        b.iter(|| {
            let mut blocked = 0usize;
            for (discs, ts) in &work {
                for t in ts {
                    blocked += discs.iter().any(|&q| t.blocked_by(q, 1.0, TOL)) as usize;
                }
            }
            black_box(blocked)
        })
    });
    group.bench_function(BenchmarkId::new("parry", "8 discs"), |b| {
        b.iter(|| {
            let mut blocked = 0usize;
            for (discs, ts) in &work {
                for t in ts {
                    blocked += discs.iter().any(|&q| t.distance_parry(q) < 1.0 - TOL) as usize;
                }
            }
            black_box(blocked)
        })
    });
    group.finish();
}

criterion_group!(benches, blocking);
criterion_main!(benches);
