//! The tight step bound on the scaled suite at tens of objects: per instance (seed 0), the
//! objects away from their goal, the feedback vertex set bound the search proves within a node
//! budget (default: the validator's), whether it is exact, its time, and the fewest search nodes
//! with which it is exact.
//!
//! ```sh
//! cargo run --release --example tight_bound_scale -- 60 8 20   # objects, density, instances [nodes]
//! ```

use std::time::Instant;

use rearrangement::generate::{SuiteParams, try_instance};
use rearrangement::validate::{TIGHT_BOUND_SEARCH_NODES, feedback_vertex_bounds, precedence_graph};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let usage = "usage: tight_bound_scale OBJECTS DENSITY COUNT [NODES]";
    let objects: usize = args.next().ok_or(usage)?.parse()?;
    let density: f64 = args.next().ok_or(usage)?.parse()?;
    let count: usize = args.next().ok_or(usage)?.parse()?;
    let budget: u64 = match args.next() {
        Some(s) => s.parse()?,
        None => TIGHT_BOUND_SEARCH_NODES,
    };
    let params = SuiteParams::scaled_density(objects, density);
    println!("instance,off_goal,root_lower,lower,set,exact,ms,nodes_needed");
    for i in 0..count {
        let scene = try_instance(&params, objects, 0, i)?;
        let g = precedence_graph(&scene);
        let off = g.iter().filter(|a| !a.is_empty()).count();
        let root = feedback_vertex_bounds(&g, 0).lower;
        let t = Instant::now();
        let b = feedback_vertex_bounds(&g, budget);
        let ms = t.elapsed().as_secs_f64() * 1e3;
        // The search is deterministic, and one that finishes within a budget finishes within
        // any larger one.
        let needed = if b.exact {
            let (mut lo, mut hi) = (0, budget);
            while lo < hi {
                let mid = lo + (hi - lo) / 2;
                if feedback_vertex_bounds(&g, mid).exact {
                    hi = mid;
                } else {
                    lo = mid + 1;
                }
            }
            lo.to_string()
        } else {
            format!(">{budget}")
        };
        println!(
            "{i},{off},{root},{},{},{},{ms:.1},{needed}",
            b.lower,
            b.set.len(),
            b.exact
        );
    }
    Ok(())
}
