//! Proof of reuse: a grid path problem with cell costs, unrelated to rearrangement planning.
//! Dijkstra computes the optimum; the engine (Anytime mode, fixed seeds) must find it.
//!
//! The agent walks from the top-left to the bottom-right corner of a `W x H` grid, entering
//! a cell costs its cost (reward `-cost`), and cells may not be revisited (the state keeps a
//! visited mask), so self-trapping walks are dead ends. With positive costs the cheapest
//! walk is a simple path, so the Dijkstra optimum is reachable.

use std::collections::BinaryHeap;

use mcts::{
    Budget, Domain, ExpandTiming, MaxBackup, ParallelSearch, Search, SearchConfig, SearchRng,
    StopMode,
};

#[derive(Clone)]
struct Grid {
    w: usize,
    h: usize,
    cost: Vec<u32>,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct Walk {
    cell: usize,
    visited: u64,
}

impl Grid {
    fn new(w: usize, h: usize, seed: u64) -> Self {
        let mut x = seed;
        let cost = (0..w * h)
            .map(|_| {
                x = mcts::testing::splitmix64(x);
                1 + (x % 9) as u32
            })
            .collect();
        Grid { w, h, cost }
    }

    fn start(&self) -> Walk {
        Walk {
            cell: 0,
            visited: 1,
        }
    }

    fn neighbours(&self, c: usize) -> impl Iterator<Item = usize> + '_ {
        let (x, y) = (c % self.w, c / self.w);
        [(0i64, 1i64), (1, 0), (0, -1), (-1, 0)]
            .into_iter()
            .filter_map(move |(dx, dy)| {
                let (nx, ny) = (x as i64 + dx, y as i64 + dy);
                (nx >= 0 && ny >= 0 && (nx as usize) < self.w && (ny as usize) < self.h)
                    .then(|| ny as usize * self.w + nx as usize)
            })
    }

    fn dijkstra(&self) -> u32 {
        let mut dist = vec![u32::MAX; self.w * self.h];
        let mut heap = BinaryHeap::new();
        dist[0] = 0;
        heap.push(std::cmp::Reverse((0u32, 0usize)));
        while let Some(std::cmp::Reverse((d, c))) = heap.pop() {
            if d > dist[c] {
                continue;
            }
            for n in self.neighbours(c) {
                let nd = d + self.cost[n];
                if nd < dist[n] {
                    dist[n] = nd;
                    heap.push(std::cmp::Reverse((nd, n)));
                }
            }
        }
        dist[self.w * self.h - 1]
    }
}

impl Domain for Grid {
    type State = Walk;
    type Action = usize;

    fn expand(&mut self, s: &Walk, _depth: usize, _rng: &mut SearchRng, out: &mut Vec<usize>) {
        out.extend(
            self.neighbours(s.cell)
                .filter(|&n| s.visited & (1 << n) == 0),
        );
    }

    fn apply(&self, s: &Walk, a: &usize) -> Walk {
        Walk {
            cell: *a,
            visited: s.visited | (1 << a),
        }
    }

    fn reward(&self, _s: &Walk, a: &usize) -> f64 {
        -(self.cost[*a] as f64)
    }

    fn is_goal(&self, s: &Walk) -> bool {
        s.cell == self.w * self.h - 1
    }

    fn dead_end_penalty(&self) -> Option<f64> {
        Some(10.0)
    }
}

fn config(iterations: u64) -> SearchConfig {
    SearchConfig {
        budget: Budget {
            iterations: Some(iterations),
            time: None,
            nodes: None,
            cancel: None,
        },
        stop: StopMode::Anytime,
        max_rollout_depth: 40,
        ..SearchConfig::default()
    }
}

fn check_solution(g: &Grid, actions: &[usize], reward: f64) {
    let mut s = g.start();
    let mut total = 0.0;
    for a in actions {
        assert!(g.neighbours(s.cell).any(|n| n == *a));
        total += g.reward(&s, a);
        s = g.apply(&s, a);
    }
    assert!(g.is_goal(&s));
    assert_eq!(total, reward);
}

/// 4x4 grids: optimum within 20,000 iterations with the default policies (UCB1-Tuned,
/// mean backup, expansion when visited) for each fixed seed.
#[test]
fn finds_dijkstra_optimum_4x4() {
    for instance in 0..4 {
        let g = Grid::new(4, 4, instance);
        let opt = g.dijkstra() as f64;
        for seed in [1, 2] {
            let mut search = Search::new(g.clone(), g.start(), config(20_000), seed);
            let r = search.run();
            let sol = r.solution.expect("a solution");
            check_solution(&g, &sol.actions, sol.reward);
            assert_eq!(-sol.reward, opt, "instance {instance} seed {seed}");
        }
    }
}

/// 5x5 grids: optimum within 50,000 iterations with max backup and expansion on first visit.
#[test]
fn finds_dijkstra_optimum_5x5_max_backup() {
    for instance in 0..3 {
        let g = Grid::new(5, 5, 100 + instance);
        let opt = g.dijkstra() as f64;
        let cfg = SearchConfig {
            expand: ExpandTiming::FirstVisit,
            ..config(50_000)
        };
        let mut search = Search::new(g.clone(), g.start(), cfg, 7).with_backup(MaxBackup);
        let r = search.run();
        let sol = r.solution.expect("a solution");
        check_solution(&g, &sol.actions, sol.reward);
        assert_eq!(-sol.reward, opt, "instance {instance}");
    }
}

/// Root-parallel: four trees of 10,000 iterations find the 5x5 optimum.
#[test]
fn parallel_finds_optimum_5x5() {
    let g = Grid::new(5, 5, 100);
    let opt = g.dijkstra() as f64;
    let r = ParallelSearch::new(g.clone(), g.start(), config(10_000), 3, 4)
        .with_backup(MaxBackup)
        .run();
    let sol = r.result.solution.expect("a solution");
    check_solution(&g, &sol.actions, sol.reward);
    assert_eq!(-sol.reward, opt);
    assert_eq!(r.result.stats.iterations, 40_000);
}
