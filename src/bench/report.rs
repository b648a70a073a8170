//! The benchmark's outputs: the markdown table on stdout, `instances.csv` and `summary.json`
//! (docs/MODEL.md, *Command line*).

use std::fmt::Write;

use super::stats::{PlanFigures, Record, Summary};

/// The exact header of `instances.csv` (docs/MODEL.md, *Command line*): the required columns,
/// then the execution columns, then `optimality`, a certifying planner's verdict (`proven`,
/// `proven-on-candidates`, `best-found`), empty for other planners, then the tight step bound
/// `lb_steps_tight` and `optimality_gap = steps - lb_steps_tight` (empty without a plan).
pub const CSV_HEADER: &str = "planner,instance,objects,level,solved,valid,time_s,steps,relocation,gripper,lb_steps,lb_relocation,executed_gripper,full_retrieval_gripper,turns_inside,optimality,lb_steps_tight,optimality_gap";

/// The column of `instances.csv` that holds the timing (the only one a sharded run may change).
pub const TIME_COLUMN: usize = 6;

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
        let gap = r
            .optimality_gap()
            .map_or_else(String::new, |g| g.to_string());
        let _ = writeln!(
            s,
            "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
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
            r.lb_steps_tight,
            gap,
        );
    }
    s
}

/// The cells of a CSV text, row by row: cells split at commas, a quoted cell (`"..."`, a quote
/// doubled inside) may hold commas, quotes and line breaks; `\r\n` ends a row as `\n` does.
/// Each row comes with the line it starts on (1-based).
fn csv_rows(text: &str) -> Result<Vec<(usize, Vec<String>)>, String> {
    let mut rows = Vec::new();
    let mut chars = text.chars().peekable();
    let mut line = 1;
    while chars.peek().is_some() {
        let start = line;
        let mut row = Vec::new();
        let mut cell = String::new();
        loop {
            match chars.next() {
                None => {
                    row.push(std::mem::take(&mut cell));
                    break;
                }
                Some('"') if cell.is_empty() => loop {
                    match chars.next() {
                        None => return Err(format!("line {start}: an unclosed quote")),
                        Some('"') if chars.peek() == Some(&'"') => {
                            chars.next();
                            cell.push('"');
                        }
                        Some('"') => break,
                        Some(c) => {
                            line += (c == '\n') as usize;
                            cell.push(c);
                        }
                    }
                },
                Some(',') => row.push(std::mem::take(&mut cell)),
                Some('\r') if chars.peek() == Some(&'\n') => {}
                Some('\n') => {
                    line += 1;
                    row.push(std::mem::take(&mut cell));
                    break;
                }
                Some(c) => cell.push(c),
            }
        }
        rows.push((start, row));
    }
    Ok(rows)
}

/// The records of an `instances.csv` this version wrote (the inverse of [`instances_csv`]:
/// numbers are written as the shortest decimals that read back to the same values). An error
/// says the line, the column and the problem.
pub fn parse_instances_csv(text: &str) -> Result<Vec<Record>, String> {
    let rows = csv_rows(text)?;
    let Some((_, header)) = rows.first() else {
        return Err("empty file (no header)".to_string());
    };
    if header.join(",") != CSV_HEADER {
        return Err(format!(
            "line 1: the header is not this version's ({CSV_HEADER})"
        ));
    }
    let columns: Vec<&str> = CSV_HEADER.split(',').collect();
    rows[1..]
        .iter()
        .map(|(line, row)| {
            if row.len() != columns.len() {
                return Err(format!(
                    "line {line}: {} cells, expected {}",
                    row.len(),
                    columns.len()
                ));
            }
            let at = |c: usize| row[c].as_str();
            let bad = |c: usize, what: &str| {
                format!("line {line}: {}: {what}, got {:?}", columns[c], row[c])
            };
            let number = |c: usize| at(c).parse::<f64>().map_err(|_| bad(c, "not a number"));
            let count = |c: usize| {
                at(c)
                    .parse::<usize>()
                    .map_err(|_| bad(c, "not a whole number"))
            };
            let boolean = |c: usize| match at(c) {
                "true" => Ok(true),
                "false" => Ok(false),
                _ => Err(bad(c, "not true or false")),
            };
            let plan = if at(7).is_empty() {
                None
            } else {
                Some(PlanFigures {
                    steps: count(7)?,
                    relocation: number(8)?,
                    gripper: number(9)?,
                    executed: number(12)?,
                    full_retrieval: number(13)?,
                    turns_inside: count(14)?,
                })
            };
            let record = Record {
                planner: at(0).to_string(),
                instance: at(1).to_string(),
                objects: count(2)?,
                level: at(3).to_string(),
                solved: boolean(4)?,
                valid: if at(5).is_empty() {
                    None
                } else {
                    Some(boolean(5)?)
                },
                time_s: number(TIME_COLUMN)?,
                plan,
                lb_steps: count(10)?,
                lb_relocation: number(11)?,
                lb_steps_tight: count(16)?,
                optimality: (!at(15).is_empty()).then(|| at(15).to_string()),
            };
            let gap = record
                .optimality_gap()
                .map_or_else(String::new, |g| g.to_string());
            if gap != at(17) {
                return Err(bad(17, &format!("not steps - lb_steps_tight ({gap})")));
            }
            Ok(record)
        })
        .collect()
}

/// `summary.json`: the list of summaries.
pub fn summary_json(summaries: &[Summary]) -> String {
    serde_json::to_string_pretty(summaries).unwrap_or_else(|_| "[]".to_string())
}

#[cfg(test)]
mod tests {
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
            "ms-mcts,paper-n4-s0-0,4,easy,false,,10.5,,,,4,30.25,,,,,5,"
        );
        assert_eq!(
            lines[2],
            "ms-mcts,paper-n4-s0-0,4,easy,true,true,10.5,5,40.5,99,4,30.25,150.5,198,3,,5,0"
        );
        let mut certified = solved.clone();
        certified.optimality = Some("proven-on-candidates".into());
        let csv = instances_csv(&[certified]);
        assert_eq!(
            csv.lines().nth(1),
            Some(
                "ms-mcts,paper-n4-s0-0,4,easy,true,true,10.5,5,40.5,99,4,30.25,150.5,198,3,proven-on-candidates,5,0"
            )
        );
    }

    #[test]
    fn csv_reads_back_to_the_same_records() {
        let mut a = Record {
            planner: "ms-mcts".into(),
            instance: "a, \"quoted\"\nname.json".into(),
            objects: 12,
            level: "other".into(),
            solved: false,
            valid: Some(false),
            time_s: 0.1 + 0.2,
            plan: None,
            lb_steps: 11,
            lb_relocation: 1.0 / 3.0,
            lb_steps_tight: 13,
            optimality: None,
        };
        let mut b = a.clone();
        b.instance = "plain".into();
        b.solved = true;
        b.valid = Some(true);
        b.time_s = 1e-7;
        b.plan = Some(PlanFigures {
            steps: 15,
            relocation: 123.456_789_012_345_67,
            gripper: 2.0f64.sqrt() * 100.0,
            executed: 1e300,
            full_retrieval: 5e-324,
            turns_inside: 4,
        });
        b.optimality = Some("best-found".into());
        let mut c = a.clone();
        c.valid = None;
        a.plan = None;
        let records = vec![a, b, c];
        let csv = instances_csv(&records);
        assert!(
            csv.contains(",15,") && csv.contains(",best-found,13,2\n"),
            "{csv}"
        );
        assert_eq!(parse_instances_csv(&csv), Ok(records));
        assert_eq!(
            parse_instances_csv(&csv.replace('\n', "\r\n")).map(|r| r.len()),
            Ok(3)
        );
    }

    #[test]
    fn csv_errors_name_the_line_and_the_column() {
        assert!(parse_instances_csv("").is_err_and(|e| e.contains("no header")));
        assert!(
            parse_instances_csv("planner,instance\n").is_err_and(|e| e.starts_with("line 1: "))
        );
        let row = "p,i,4,easy,true,true,0.5,5,1,2,4,1,3,4,0,,5,0";
        assert_eq!(
            parse_instances_csv(&format!("{CSV_HEADER}\n{row}\n")).map(|r| r.len()),
            Ok(1)
        );
        let bad = |row: &str| parse_instances_csv(&format!("{CSV_HEADER}\n{row}\n")).unwrap_err();
        assert_eq!(bad("p,i,4"), "line 2: 3 cells, expected 18");
        assert_eq!(
            bad(&row.replace("true,true", "yes,true")),
            "line 2: solved: not true or false, got \"yes\""
        );
        assert_eq!(
            bad(&row.replace(",4,easy", ",four,easy")),
            "line 2: objects: not a whole number, got \"four\""
        );
        assert_eq!(
            bad(&row.replace(",5,0", ",5,1")),
            "line 2: optimality_gap: not steps - lb_steps_tight (0), got \"1\""
        );
        assert!(bad("\"unclosed,").starts_with("line 2: an unclosed quote"));
    }

    #[test]
    fn mean_std_formats() {
        assert_eq!(mean_std(None, None, 2), "-");
        assert_eq!(mean_std(Some(1.0), None, 2), "1.00");
        assert_eq!(mean_std(Some(1.0), Some(0.5), 2), "1.00 ± 0.50");
    }
}
