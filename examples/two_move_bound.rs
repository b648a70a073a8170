//! The two-move bound (`planners::fvs::two_move_bound`: the fewest steps when no object moves
//! more than twice, if buffers can always be found) beside the tight bound, per level, over a
//! directory of instance files.
//!
//! ```sh
//! cargo run --release --example two_move_bound -- authors
//! ```

use std::collections::BTreeMap;

use rearrangement::generate::level_of;
use rearrangement::planners::fvs::two_move_bound;
use rearrangement::scene::Scene;
use rearrangement::validate::lower_bounds;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let dir = std::env::args()
        .nth(1)
        .ok_or("usage: two_move_bound <directory of instance files>")?;
    let mut paths: Vec<_> = std::fs::read_dir(&dir)?
        .filter_map(Result::ok)
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|x| x == "json"))
        .collect();
    paths.sort();
    // level -> (instances, sum of tight bounds, sum of two-move bounds, instances above tight)
    let mut rows: BTreeMap<String, (usize, usize, usize, usize)> = BTreeMap::new();
    for path in &paths {
        let text = std::fs::read_to_string(path)?;
        let scene = Scene::from_json(&text).map_err(|e| format!("{}: {e}", path.display()))?;
        let Some(two) = two_move_bound(&scene) else {
            continue;
        };
        let tight = lower_bounds(&scene).steps_tight;
        let level = level_of(scene.len()).map_or("other", |l| l.as_str());
        let row = rows.entry(level.to_string()).or_default();
        row.0 += 1;
        row.1 += tight;
        row.2 += two;
        row.3 += usize::from(two > tight);
    }
    println!("| level | instances | tight bound | two-move bound | above tight |");
    println!("|---|---:|---:|---:|---:|");
    for (level, (n, tight, two, above)) in rows {
        println!(
            "| {level} | {n} | {:.3} | {:.3} | {above} |",
            tight as f64 / n as f64,
            two as f64 / n as f64
        );
    }
    Ok(())
}
