//! The benchmark's outputs: the markdown table on stdout, `instances.csv` and `summary.json`
//! (docs/MODEL.md, *Command line*).

use std::fmt::Write;

use super::stats::{Record, Summary};

/// The exact header of `instances.csv` (docs/MODEL.md, *Command line*): the required columns,
/// then the execution columns, then `optimality`, a certifying planner's verdict (`proven`,
/// `proven-on-candidates`, `best-found`), empty for other planners.
pub const CSV_HEADER: &str = "planner,instance,objects,level,solved,valid,time_s,steps,relocation,gripper,lb_steps,lb_relocation,executed_gripper,full_retrieval_gripper,turns_inside,optimality";

/// `mean ± std` with `digits` decimals; `-` where there is no data.
pub fn mean_std(mean: Option<f64>, std: Option<f64>, digits: usize) -> String {
    match (mean, std) {
        (None, _) => "-".to_string(),
        (Some(m), None) => format!("{m:.digits$}"),
        (Some(m), Some(s)) => format!("{m:.digits$} ± {s:.digits$}"),
    }
}

/// A number with `digits` decimals, `-` for none.
pub fn opt(x: Option<f64>, digits: usize) -> String {
    x.map_or_else(|| "-".to_string(), |x| format!("{x:.digits$}"))
}

/// The paper's Table I as markdown, one row per planner and level.
pub fn markdown(summaries: &[Summary], header: &str) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "{header}\n");
    let _ = writeln!(
        s,
        "| planner | level | instances | success % | time s | steps | relocation | gripper | steps/LB | relocation/LB | steps/tight LB | optimal in steps | executed gripper | saving % | turns inside % |"
    );
    let _ = writeln!(
        s,
        "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"
    );
    for m in summaries {
        let _ = writeln!(
            s,
            "| {} | {} | {} | {:.2} | {} | {} | {} | {} | {} | {} | {} | {}/{} | {} | {} | {} |",
            m.planner,
            m.level,
            m.instances,
            m.success_rate,
            mean_std(m.time_mean, m.time_std, 3),
            mean_std(m.steps_mean, m.steps_std, 2),
            mean_std(m.relocation_mean, m.relocation_std, 2),
            mean_std(m.gripper_mean, m.gripper_std, 2),
            opt(m.steps_lb_ratio, 3),
            opt(m.relocation_lb_ratio, 3),
            opt(m.steps_tight_lb_ratio, 3),
            m.optimal_steps,
            m.solved,
            mean_std(m.executed_mean, m.executed_std, 2),
            opt(m.execution_saving_pct, 1),
            opt(m.turns_inside_pct, 1),
        );
    }
    let certified: Vec<&Summary> = summaries
        .iter()
        .filter(|m| m.optimality.is_some())
        .collect();
    if !certified.is_empty() {
        let _ = writeln!(
            s,
            "\n| planner | level | solved | proven | proven-on-candidates | best-found |"
        );
        let _ = writeln!(s, "|---|---|---:|---:|---:|---:|");
        for m in certified {
            if let Some(c) = m.optimality {
                let _ = writeln!(
                    s,
                    "| {} | {} | {} | {} | {} | {} |",
                    m.planner, m.level, m.solved, c.proven, c.proven_on_candidates, c.best_found
                );
            }
        }
    }
    s
}

/// A CSV cell: quoted when it holds a comma, a quote or a line break.
fn cell(text: &str) -> String {
    if text.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", text.replace('"', "\"\""))
    } else {
        text.to_string()
    }
}

/// `instances.csv`: the header, then one row per record; empty cells where there is no plan.
pub fn instances_csv(records: &[Record]) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "{CSV_HEADER}");
    for r in records {
        let (steps, relocation, gripper) = match &r.plan {
            Some(p) => (
                p.steps.to_string(),
                format!("{}", p.relocation),
                format!("{}", p.gripper),
            ),
            None => (String::new(), String::new(), String::new()),
        };
        let (executed, full, inside) = match &r.plan {
            Some(p) => (
                format!("{}", p.executed),
                format!("{}", p.full_retrieval),
                p.turns_inside.to_string(),
            ),
            None => (String::new(), String::new(), String::new()),
        };
        let _ = writeln!(
            s,
            "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
            cell(&r.planner),
            cell(&r.instance),
            r.objects,
            cell(&r.level),
            r.solved,
            r.valid.map_or(String::new(), |v| v.to_string()),
            r.time_s,
            steps,
            relocation,
            gripper,
            r.lb_steps,
            r.lb_relocation,
            executed,
            full,
            inside,
            r.optimality.as_deref().map_or_else(String::new, cell),
        );
    }
    s
}

/// `summary.json`: the list of summaries.
pub fn summary_json(summaries: &[Summary]) -> String {
    serde_json::to_string_pretty(summaries).unwrap_or_else(|_| "[]".to_string())
}

#[cfg(test)]
mod tests {
    use super::super::stats::PlanFigures;
    use super::*;

    #[test]
    fn csv_has_the_exact_header_and_empty_cells_without_a_plan() {
        let r = Record {
            planner: "ms-mcts".into(),
            instance: "paper-n4-s0-0".into(),
            objects: 4,
            level: "easy".into(),
            solved: false,
            valid: None,
            time_s: 10.5,
            plan: None,
            lb_steps: 4,
            lb_relocation: 30.25,
            lb_steps_tight: 5,
            optimality: None,
        };
        let mut solved = r.clone();
        solved.solved = true;
        solved.valid = Some(true);
        solved.plan = Some(PlanFigures {
            steps: 5,
            relocation: 40.5,
            gripper: 99.0,
            executed: 150.5,
            full_retrieval: 198.0,
            turns_inside: 3,
        });
        let csv = instances_csv(&[r, solved.clone()]);
        let lines: Vec<&str> = csv.lines().collect();
        assert_eq!(lines[0], CSV_HEADER);
        assert_eq!(
            lines[1],
            "ms-mcts,paper-n4-s0-0,4,easy,false,,10.5,,,,4,30.25,,,,"
        );
        assert_eq!(
            lines[2],
            "ms-mcts,paper-n4-s0-0,4,easy,true,true,10.5,5,40.5,99,4,30.25,150.5,198,3,"
        );
        let mut certified = solved.clone();
        certified.optimality = Some("proven-on-candidates".into());
        let csv = instances_csv(&[certified]);
        assert_eq!(
            csv.lines().nth(1),
            Some(
                "ms-mcts,paper-n4-s0-0,4,easy,true,true,10.5,5,40.5,99,4,30.25,150.5,198,3,proven-on-candidates"
            )
        );
    }

    #[test]
    fn mean_std_formats() {
        assert_eq!(mean_std(None, None, 2), "-");
        assert_eq!(mean_std(Some(1.0), None, 2), "1.00");
        assert_eq!(mean_std(Some(1.0), Some(0.5), 2), "1.00 ± 0.50");
    }
}
