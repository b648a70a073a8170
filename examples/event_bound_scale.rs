//! The event bound on the scaled suite at tens of objects: per instance (seed 0), the feedback
//! vertex set bound, the event bound the search proves within a node budget (default: the
//! validator's) and the one it proves with no budget, whether each is exact, the nodes used and
//! the time; then the means.
//!
//! ```sh
//! cargo run --release --example event_bound_scale -- 60 8 20   # objects, density, instances [nodes]
//! ```

use std::time::Instant;

use rearrangement::bounds::{EVENT_BOUND_SEARCH_NODES, event_set_bounds};
use rearrangement::generate::{SuiteParams, try_instance};
use rearrangement::validate::{TIGHT_BOUND_SEARCH_NODES, feedback_vertex_bounds, precedence_graph};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let usage = "usage: event_bound_scale OBJECTS DENSITY COUNT [NODES]";
    let objects: usize = args.next().ok_or(usage)?.parse()?;
    let density: f64 = args.next().ok_or(usage)?.parse()?;
    let count: usize = args.next().ok_or(usage)?.parse()?;
    let budget: u64 = match args.next() {
        Some(s) => s.parse()?,
        None => EVENT_BOUND_SEARCH_NODES,
    };
    let params = SuiteParams::scaled_density(objects, density);
    println!("instance,fvs,events,exact,nodes,ms,events_unbounded,nodes_unbounded");
    let (mut sum_fvs, mut sum_cut, mut sum_full) = (0, 0, 0);
    for i in 0..count {
        let scene = try_instance(&params, objects, 0, i)?;
        let fvs = feedback_vertex_bounds(&precedence_graph(&scene), TIGHT_BOUND_SEARCH_NODES).lower;
        let t = Instant::now();
        let cut = event_set_bounds(&scene, fvs, budget).ok_or("more than 64 objects")?;
        let ms = t.elapsed().as_secs_f64() * 1e3;
        let full = if cut.exact {
            cut.clone()
        } else {
            event_set_bounds(&scene, cut.lower, u64::MAX).ok_or("more than 64 objects")?
        };
        println!(
            "{i},{fvs},{},{},{},{ms:.0},{},{}",
            cut.lower, cut.exact, cut.nodes, full.lower, full.nodes
        );
        sum_fvs += fvs;
        sum_cut += cut.lower;
        sum_full += full.lower;
    }
    let mean = |s: usize| s as f64 / count.max(1) as f64;
    println!(
        "mean: feedback vertex set {:.2}, event bound {:.2} (with no node budget {:.2})",
        mean(sum_fvs),
        mean(sum_cut),
        mean(sum_full)
    );
    Ok(())
}
