//! Summary statistics of the benchmark (docs/MODEL.md, *Command line*): pure functions over
//! per-instance records, pinned by hand-computed tests.
//!
//! Means, sample standard deviations and medians are over solved instances; a ratio to a lower
//! bound is the mean of per-instance ratios, leaving out instances whose bound is 0; `None`
//! (JSON `null`) wherever there is no data. A sample standard deviation needs two values, so one
//! solved instance gives `None` for the std.

use serde::Serialize;

/// The outcome of one planner on one instance.
#[derive(Debug, Clone, PartialEq)]
pub struct Record {
    /// Planner name.
    pub planner: String,
    /// Instance name (the generated name, or the file name).
    pub instance: String,
    /// Number of objects.
    pub objects: usize,
    /// `easy`, `medium`, `hard`, or `other` for counts outside the paper's levels.
    pub level: String,
    /// A plan was found within the budget and the validator accepted it.
    pub solved: bool,
    /// Whether the returned plan was valid; `None` when no plan came back.
    pub valid: Option<bool>,
    /// Wall-clock planning time in seconds.
    pub time_s: f64,
    /// Steps, relocation and gripper distance of a valid plan.
    pub plan: Option<PlanFigures>,
    /// `steps >= lb_steps` (objects off their goal).
    pub lb_steps: usize,
    /// `relocation >= lb_relocation`.
    pub lb_relocation: f64,
    /// The tight step bound of docs/MODEL.md, *Metrics and lower bounds*.
    pub lb_steps_tight: usize,
    /// A certifying planner's verdict on the plan's steps (`proven`, `proven-on-candidates`,
    /// `best-found`); `None` for other planners.
    pub optimality: Option<String>,
}

impl Record {
    /// `steps - lb_steps_tight` of the valid plan (how many steps the plan may be above the
    /// optimum; 0 proves it optimal in steps), `None` without one.
    pub fn optimality_gap(&self) -> Option<i64> {
        self.plan
            .map(|p| p.steps as i64 - self.lb_steps_tight as i64)
    }
}

/// The figures of a valid plan.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlanFigures {
    /// Number of actions.
    pub steps: usize,
    /// Relocation distance.
    pub relocation: f64,
    /// Gripper distance.
    pub gripper: f64,
    /// Executed gripper distance with minimal retrieval (docs/MODEL.md, *Execution*).
    pub executed: f64,
    /// The same motions with full retrieval (`sum 2 (d_f + d_t)`).
    pub full_retrieval: f64,
    /// Actions that turn inside the shelf.
    pub turns_inside: usize,
}

/// One row of `summary.json`: a planner on a level (or on an object count, in scaling mode).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Summary {
    /// Planner name.
    pub planner: String,
    /// `easy`, `medium`, `hard`, `easy+medium`, `other`, or an object count.
    pub level: String,
    /// Instances attempted.
    pub instances: usize,
    /// Plans found and valid.
    pub solved: usize,
    /// `100 * solved / instances`.
    pub success_rate: f64,
    /// Planning time over solved instances (seconds).
    pub time_mean: Option<f64>,
    /// Sample standard deviation of the planning time.
    pub time_std: Option<f64>,
    /// Median planning time over solved instances.
    pub time_median: Option<f64>,
    /// Steps.
    pub steps_mean: Option<f64>,
    /// Sample std of steps.
    pub steps_std: Option<f64>,
    /// Relocation distance.
    pub relocation_mean: Option<f64>,
    /// Sample std of the relocation distance.
    pub relocation_std: Option<f64>,
    /// Gripper distance.
    pub gripper_mean: Option<f64>,
    /// Sample std of the gripper distance.
    pub gripper_std: Option<f64>,
    /// Mean of `steps / lb_steps`.
    pub steps_lb_ratio: Option<f64>,
    /// Mean of `relocation / lb_relocation`.
    pub relocation_lb_ratio: Option<f64>,
    /// Mean of `steps / lb_steps_tight`.
    pub steps_tight_lb_ratio: Option<f64>,
    /// Solved instances whose plan meets the tight step bound.
    pub optimal_steps: usize,
    /// Mean of `optimality_gap = steps - lb_steps_tight` over solved instances.
    pub optimality_gap_mean: Option<f64>,
    /// Executed gripper distance with minimal retrieval.
    pub executed_mean: Option<f64>,
    /// Sample std of the executed gripper distance.
    pub executed_std: Option<f64>,
    /// Gripper distance of the same motions with full retrieval.
    pub full_retrieval_mean: Option<f64>,
    /// `100 (1 - executed_mean / full_retrieval_mean)`: what minimal retrieval saves.
    pub execution_saving_pct: Option<f64>,
    /// Percentage of all actions of the solved plans that turn inside the shelf.
    pub turns_inside_pct: Option<f64>,
    /// Solved instances certified `proven`, `proven-on-candidates` and `best-found` (only for a
    /// certifying planner such as `optimal`; absent otherwise).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub optimality: Option<OptimalityCounts>,
}

/// How many solved instances a certifying planner ended at each level.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
pub struct OptimalityCounts {
    /// `proven`: the plan meets a bound every plan obeys.
    pub proven: usize,
    /// `proven-on-candidates`: no shorter plan over the candidate set.
    pub proven_on_candidates: usize,
    /// `best-found`: the budget ended first.
    pub best_found: usize,
}

/// Arithmetic mean; `None` for no values.
pub fn mean(xs: &[f64]) -> Option<f64> {
    if xs.is_empty() {
        None
    } else {
        Some(xs.iter().sum::<f64>() / xs.len() as f64)
    }
}

/// Sample standard deviation (divisor `n - 1`); `None` for fewer than two values.
pub fn sample_std(xs: &[f64]) -> Option<f64> {
    if xs.len() < 2 {
        return None;
    }
    let m = mean(xs)?;
    let ss: f64 = xs.iter().map(|x| (x - m) * (x - m)).sum();
    Some((ss / (xs.len() - 1) as f64).sqrt())
}

/// Median (mean of the two middle values for an even count); `None` for no values.
pub fn median(xs: &[f64]) -> Option<f64> {
    if xs.is_empty() {
        return None;
    }
    let mut v = xs.to_vec();
    v.sort_by(f64::total_cmp);
    let k = v.len() / 2;
    Some(if v.len() % 2 == 1 {
        v[k]
    } else {
        (v[k - 1] + v[k]) / 2.0
    })
}

/// Mean of `value / bound` over the pairs whose bound is positive; `None` if there are none.
pub fn ratio_mean(pairs: &[(f64, f64)]) -> Option<f64> {
    let ratios: Vec<f64> = pairs
        .iter()
        .filter(|&&(_, bound)| bound > 0.0)
        .map(|&(value, bound)| value / bound)
        .collect();
    mean(&ratios)
}

/// The summary of `records` (all of one planner and one group) under the label `level`.
pub fn summarise<'a>(
    planner: &str,
    level: &str,
    records: impl IntoIterator<Item = &'a Record>,
) -> Summary {
    let records: Vec<&Record> = records.into_iter().collect();
    let solved: Vec<(&Record, PlanFigures)> = records
        .iter()
        .filter(|r| r.solved)
        .filter_map(|r| r.plan.map(|p| (*r, p)))
        .collect();
    let col = |f: &dyn Fn(&Record, &PlanFigures) -> f64| -> Vec<f64> {
        solved.iter().map(|(r, p)| f(r, p)).collect()
    };
    let time = col(&|r, _| r.time_s);
    let steps = col(&|_, p| p.steps as f64);
    let relocation = col(&|_, p| p.relocation);
    let gripper = col(&|_, p| p.gripper);
    let executed = col(&|_, p| p.executed);
    let full_retrieval = col(&|_, p| p.full_retrieval);
    let actions: usize = solved.iter().map(|(_, p)| p.steps).sum();
    let inside: usize = solved.iter().map(|(_, p)| p.turns_inside).sum();
    let pairs = |f: &dyn Fn(&Record, &PlanFigures) -> (f64, f64)| -> Vec<(f64, f64)> {
        solved.iter().map(|(r, p)| f(r, p)).collect()
    };
    let instances = records.len();
    Summary {
        planner: planner.to_string(),
        level: level.to_string(),
        instances,
        solved: solved.len(),
        success_rate: if instances == 0 {
            0.0
        } else {
            100.0 * solved.len() as f64 / instances as f64
        },
        time_mean: mean(&time),
        time_std: sample_std(&time),
        time_median: median(&time),
        steps_mean: mean(&steps),
        steps_std: sample_std(&steps),
        relocation_mean: mean(&relocation),
        relocation_std: sample_std(&relocation),
        gripper_mean: mean(&gripper),
        gripper_std: sample_std(&gripper),
        steps_lb_ratio: ratio_mean(&pairs(&|r, p| (p.steps as f64, r.lb_steps as f64))),
        relocation_lb_ratio: ratio_mean(&pairs(&|r, p| (p.relocation, r.lb_relocation))),
        steps_tight_lb_ratio: ratio_mean(&pairs(&|r, p| (p.steps as f64, r.lb_steps_tight as f64))),
        optimal_steps: solved
            .iter()
            .filter(|(r, p)| p.steps == r.lb_steps_tight)
            .count(),
        optimality_gap_mean: mean(&col(&|r, p| p.steps as f64 - r.lb_steps_tight as f64)),
        executed_mean: mean(&executed),
        executed_std: sample_std(&executed),
        full_retrieval_mean: mean(&full_retrieval),
        execution_saving_pct: match (mean(&executed), mean(&full_retrieval)) {
            (Some(e), Some(f)) if f > 0.0 => Some(100.0 * (1.0 - e / f)),
            _ => None,
        },
        turns_inside_pct: (actions > 0).then(|| 100.0 * inside as f64 / actions as f64),
        optimality: optimality_counts(solved.iter().map(|(r, _)| *r)),
    }
}

/// The certificate counts of solved records, `None` when none of them carries one.
pub fn optimality_counts<'a>(
    records: impl IntoIterator<Item = &'a Record>,
) -> Option<OptimalityCounts> {
    let mut counts = OptimalityCounts::default();
    let mut any = false;
    for r in records {
        let Some(level) = &r.optimality else {
            continue;
        };
        any = true;
        match level.as_str() {
            "proven" => counts.proven += 1,
            "proven-on-candidates" => counts.proven_on_candidates += 1,
            _ => counts.best_found += 1,
        }
    }
    any.then_some(counts)
}

/// The paper's levels a record counts under: its own level, and `easy+medium` for easy and
/// medium instances. `other` is in no paper level.
pub fn in_level(record: &Record, level: &str) -> bool {
    match level {
        "easy+medium" => record.level == "easy" || record.level == "medium",
        l => record.level == l,
    }
}

/// The level rows of the table, in order: `easy`, `medium`, `hard`, `easy+medium`, `other`.
pub const LEVELS: [&str; 5] = ["easy", "medium", "hard", "easy+medium", "other"];

/// One summary per planner (in the given order) and level that has at least one instance.
pub fn summaries(planners: &[String], records: &[Record]) -> Vec<Summary> {
    let mut out = Vec::new();
    for p in planners {
        for level in LEVELS {
            let group: Vec<&Record> = records
                .iter()
                .filter(|r| &r.planner == p && in_level(r, level))
                .collect();
            if !group.is_empty() {
                out.push(summarise(p, level, group));
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: Option<f64>, b: f64) -> bool {
        a.is_some_and(|a| (a - b).abs() < 1e-9)
    }

    fn record(
        level: &str,
        solved: bool,
        time: f64,
        steps: usize,
        lb: usize,
        tight: usize,
    ) -> Record {
        Record {
            planner: "p".into(),
            instance: "i".into(),
            objects: 4,
            level: level.into(),
            solved,
            valid: Some(solved),
            time_s: time,
            plan: solved.then_some(PlanFigures {
                steps,
                relocation: 2.0 * steps as f64,
                gripper: 10.0 * steps as f64,
                executed: 15.0 * steps as f64,
                full_retrieval: 20.0 * steps as f64,
                turns_inside: steps / 2,
            }),
            lb_steps: lb,
            lb_relocation: lb as f64,
            lb_steps_tight: tight,
            optimality: None,
        }
    }

    #[test]
    fn certificate_counts_over_solved_instances_only() {
        let mut rs = vec![
            record("hard", true, 1.0, 9, 7, 9),
            record("hard", true, 1.0, 10, 7, 9),
            record("hard", true, 1.0, 11, 7, 9),
            record("hard", false, 1.0, 0, 7, 9),
        ];
        for (r, level) in
            rs.iter_mut()
                .zip(["proven", "proven-on-candidates", "best-found", "proven"])
        {
            r.optimality = Some(level.to_string());
        }
        let s = summarise("optimal", "hard", &rs);
        assert_eq!(
            s.optimality,
            Some(OptimalityCounts {
                proven: 1,
                proven_on_candidates: 1,
                best_found: 1
            })
        );
        // Planners that certify nothing report nothing.
        let plain = vec![record("hard", true, 1.0, 9, 7, 9)];
        assert_eq!(summarise("p", "hard", &plain).optimality, None);
    }

    #[test]
    fn mean_std_median_by_hand() {
        // 2, 4, 4, 4, 5, 5, 7, 9: mean 5, sum of squares 32, sample variance 32/7.
        let xs = [2.0, 4.0, 4.0, 4.0, 5.0, 5.0, 7.0, 9.0];
        assert!(close(mean(&xs), 5.0));
        assert!(close(sample_std(&xs), (32.0f64 / 7.0).sqrt()));
        assert!(close(median(&xs), 4.5));
        assert!(close(median(&[3.0, 1.0, 2.0]), 2.0));
        assert!(close(sample_std(&[1.0, 3.0]), 2.0f64.sqrt()));
    }

    #[test]
    fn no_data_is_none() {
        assert_eq!(mean(&[]), None);
        assert_eq!(median(&[]), None);
        assert_eq!(sample_std(&[]), None);
        assert_eq!(sample_std(&[1.0]), None);
        assert_eq!(ratio_mean(&[]), None);
        assert_eq!(ratio_mean(&[(3.0, 0.0)]), None);
    }

    #[test]
    fn ratio_leaves_out_zero_bounds() {
        // 6/3 = 2 and 5/2 = 2.5; the pair with bound 0 is left out: mean 2.25 (not 4.5/5 = 0.9).
        assert!(close(
            ratio_mean(&[(6.0, 3.0), (1.0, 0.0), (5.0, 2.0)]),
            2.25
        ));
    }

    #[test]
    fn summary_over_solved_instances() {
        let rs = vec![
            record("easy", true, 1.0, 6, 4, 5),
            record("easy", true, 3.0, 5, 4, 5),
            record("easy", false, 9.0, 0, 4, 4),
            record("easy", true, 2.0, 0, 0, 0),
        ];
        let s = summarise("p", "easy", &rs);
        assert_eq!((s.instances, s.solved), (4, 3));
        assert!((s.success_rate - 75.0).abs() < 1e-9);
        // Times 1, 3, 2 (the unsolved 9 s is out): mean 2, sample std 1, median 2.
        assert!(close(s.time_mean, 2.0));
        assert!(close(s.time_std, 1.0));
        assert!(close(s.time_median, 2.0));
        // Steps 6, 5, 0: mean 11/3; relocation is twice the steps, gripper ten times.
        assert!(close(s.steps_mean, 11.0 / 3.0));
        assert!(close(s.relocation_mean, 22.0 / 3.0));
        assert!(close(s.gripper_mean, 110.0 / 3.0));
        // Steps / LB: 6/4 and 5/4 (the bound-0 instance is left out) = 1.375.
        assert!(close(s.steps_lb_ratio, 1.375));
        // Relocation / LB: 12/4 and 10/4 = 2.75.
        assert!(close(s.relocation_lb_ratio, 2.75));
        // Steps / tight LB: 6/5 and 5/5 = 1.1; optimal: the 5-step plan and the empty plan.
        assert!(close(s.steps_tight_lb_ratio, 1.1));
        assert_eq!(s.optimal_steps, 2);
        // Gaps 6 - 5, 5 - 5 and 0 - 0: mean 1/3.
        assert!(close(s.optimality_gap_mean, 1.0 / 3.0));
        assert_eq!(rs[0].optimality_gap(), Some(1));
        assert_eq!(rs[2].optimality_gap(), None);
        // Executed 15 per step against 20 per step at full retrieval: a 25 % saving; the
        // turns inside the shelf are 3 of 6 and 2 of 5 actions: 5 of 11.
        assert!(close(s.executed_mean, 55.0));
        assert!(close(s.full_retrieval_mean, 220.0 / 3.0));
        assert!(close(s.execution_saving_pct, 25.0));
        assert!(close(s.turns_inside_pct, 100.0 * 5.0 / 11.0));
    }

    #[test]
    fn nothing_solved_gives_nulls() {
        let rs = vec![record("hard", false, 10.0, 0, 7, 8)];
        let s = summarise("p", "hard", &rs);
        assert_eq!(s.solved, 0);
        assert_eq!(s.success_rate, 0.0);
        assert_eq!(s.time_mean, None);
        assert_eq!(s.steps_std, None);
        assert_eq!(s.steps_lb_ratio, None);
        let json = serde_json::to_value(&s).unwrap();
        assert!(json["time_mean"].is_null());
        assert!(json["relocation_lb_ratio"].is_null());
    }

    #[test]
    fn levels_group_easy_and_medium_but_not_other() {
        let rs = vec![
            record("easy", true, 1.0, 4, 4, 4),
            record("medium", true, 1.0, 5, 5, 5),
            record("hard", false, 1.0, 0, 7, 8),
            record("other", true, 1.0, 3, 3, 3),
        ];
        let ss = summaries(&["p".to_string()], &rs);
        let levels: Vec<(&str, usize)> =
            ss.iter().map(|s| (s.level.as_str(), s.instances)).collect();
        assert_eq!(
            levels,
            vec![
                ("easy", 1),
                ("medium", 1),
                ("hard", 1),
                ("easy+medium", 2),
                ("other", 1)
            ]
        );
    }
}
