//! How much a richer candidate set shortens `optimal`'s plans: per instance file, the fewest
//! steps over the coarse set (below the `ms-mcts-fvs` plan), then below that over the coarse set
//! extended by each given layout (`spacing:per_class:offset_grid:contacts`, e.g. `0.5:4:0:0`),
//! each search with its own time limit. Prints one line per instance and the step totals.
//!
//! ```sh
//! ls authors/test_2[4-7]*.json authors/test_3[2-5]*.json > hard.txt
//! cargo run --release --example optimal_candidates -- hard.txt 5 0.5:4:0:0 0.5:2:1:0 0.5:2:0:1
//! ```

use std::time::{Duration, Instant};

use rearrangement::planner::PlanOptions;
use rearrangement::planners::optimal::{
    Candidates, Mode, OptimalParams, PlanCost, plan_cost, search,
};
use rearrangement::registry::planner_by_name;
use rearrangement::scene::Scene;

fn layout(text: &str) -> Result<OptimalParams, String> {
    let f: Vec<&str> = text.split(':').collect();
    let bad = || format!("layout {text}: expected spacing:per_class:offset_grid:contacts");
    if f.len() != 4 {
        return Err(bad());
    }
    Ok(OptimalParams {
        spacing: f[0].parse().map_err(|_| bad())?,
        per_class: f[1].parse().map_err(|_| bad())?,
        offset_grid: f[2] == "1",
        contacts: f[3] == "1",
    })
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    if args.len() < 3 {
        return Err(
            "usage: optimal_candidates <list of instance files> <seconds> [layout ...]".into(),
        );
    }
    let limit: f64 = args[2].parse()?;
    let layouts = args[3..]
        .iter()
        .map(|a| layout(a))
        .collect::<Result<Vec<_>, _>>()?;
    let files = std::fs::read_to_string(&args[1])?;
    let unbounded = PlanOptions {
        time_limit: None,
        iterations: None,
        anytime: false,
        cancel: None,
    };
    let fvs_options = PlanOptions {
        time_limit: Some(Duration::from_secs(10)),
        ..unbounded.clone()
    };
    let fvs = planner_by_name("ms-mcts-fvs").ok_or("ms-mcts-fvs is not registered")?;
    let mut totals = vec![0usize; layouts.len() + 1];
    for file in files.lines().filter(|l| !l.trim().is_empty()) {
        let scene = Scene::from_json(&std::fs::read_to_string(file)?)
            .map_err(|e| format!("{file}: {e}"))?;
        let upper = fvs
            .plan(&scene, &fvs_options, 0)
            .map_err(|e| format!("{file}: {e:?}"))?;
        let up = plan_cost(&scene, &upper.actions);
        let coarse = Candidates::new(&scene, &OptimalParams::default());
        let t = Instant::now();
        let deadline = Some(t + Duration::from_secs_f64(limit));
        let r = search(&scene, &coarse, Some(up), &unbounded, deadline, Mode::Steps);
        let steps = r.actions.as_ref().map_or(up.steps, Vec::len);
        totals[0] += steps;
        let mut line = format!(
            "{file}: fvs {} coarse {steps} ({}, {:.2} s, {} nodes)",
            up.steps,
            if r.steps_settled { "settled" } else { "budget" },
            t.elapsed().as_secs_f64(),
            r.nodes
        );
        let known = PlanCost {
            steps,
            cost: up.cost,
        };
        for (k, params) in layouts.iter().enumerate() {
            let set = Candidates::new(&scene, &OptimalParams::default())
                .extended(Candidates::new(&scene, params));
            let t = Instant::now();
            let deadline = Some(t + Duration::from_secs_f64(limit));
            let r = search(&scene, &set, Some(known), &unbounded, deadline, Mode::Steps);
            if let Some(a) = &r.actions {
                rearrangement::validate::validate(&scene, a)
                    .map_err(|v| format!("{file}: invalid plan: {}", v.message))?;
            }
            let s = r.actions.as_ref().map_or(steps, Vec::len);
            totals[k + 1] += s;
            line += &format!(
                " | layout {k}: {s} ({}, {:.2} s, {} buffers)",
                if r.steps_settled { "settled" } else { "budget" },
                t.elapsed().as_secs_f64(),
                set.total_buffers()
            );
        }
        println!("{line}");
    }
    println!("step totals (coarse, then each layout): {totals:?}");
    Ok(())
}
