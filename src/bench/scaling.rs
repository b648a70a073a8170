//! `msmcts bench --scaling`: planning time, success and plan quality against the object count,
//! on the scaled suite (`SuiteParams::scaled(n)`), as a markdown table, `scaling.csv` and a
//! `scaling.svg` plot.

use std::fmt::Write;

use plotters::prelude::*;

use super::report::opt;
use super::stats::Summary;

/// One point of the sweep: a planner at an object count.
#[derive(Debug, Clone, PartialEq)]
pub struct Point {
    /// The object count.
    pub objects: usize,
    /// The summary of that count's instances.
    pub summary: Summary,
}

/// The exact header of `scaling.csv`.
pub const CSV_HEADER: &str = "planner,objects,instances,solved,success_rate,time_mean_s,time_median_s,steps_lb_ratio,steps_tight_lb_ratio";

/// The sweep as markdown, one row per planner and count.
pub fn markdown(points: &[Point], header: &str) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "{header}\n");
    let _ = writeln!(
        s,
        "| planner | objects | instances | success % | time mean s | time median s | steps/LB | steps/tight LB |"
    );
    let _ = writeln!(s, "|---|---:|---:|---:|---:|---:|---:|---:|");
    for p in points {
        let m = &p.summary;
        let _ = writeln!(
            s,
            "| {} | {} | {} | {:.2} | {} | {} | {} | {} |",
            m.planner,
            p.objects,
            m.instances,
            m.success_rate,
            opt(m.time_mean, 3),
            opt(m.time_median, 3),
            opt(m.steps_lb_ratio, 3),
            opt(m.steps_tight_lb_ratio, 3),
        );
    }
    s
}

/// `scaling.csv`: one row per planner and count; empty cells where nothing was solved.
pub fn csv(points: &[Point]) -> String {
    let cell = |x: Option<f64>| x.map_or(String::new(), |x| x.to_string());
    let mut s = String::new();
    let _ = writeln!(s, "{CSV_HEADER}");
    for p in points {
        let m = &p.summary;
        let _ = writeln!(
            s,
            "{},{},{},{},{},{},{},{},{}",
            m.planner,
            p.objects,
            m.instances,
            m.solved,
            m.success_rate,
            cell(m.time_mean),
            cell(m.time_median),
            cell(m.steps_lb_ratio),
            cell(m.steps_tight_lb_ratio),
        );
    }
    s
}

/// The sweep as an SVG: median planning time (ms, log scale), success % and steps/LB against
/// the object count, one line per planner.
pub fn svg(points: &[Point], planners: &[String]) -> Result<String, String> {
    let mut out = String::new();
    {
        let root = SVGBackend::with_string(&mut out, (900, 960)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| e.to_string())?;
        let panels = root.split_evenly((3, 1));
        let (lo, hi) = points
            .iter()
            .map(|p| p.objects)
            .fold((usize::MAX, 0), |(a, b), n| (a.min(n), b.max(n)));
        if hi == 0 {
            return Err("no points to plot".to_string());
        }
        let x_range = (lo as f64 - 0.5)..(hi as f64 + 0.5);
        let series = |f: &dyn Fn(&Summary) -> Option<f64>| -> Vec<(String, Vec<(f64, f64)>)> {
            planners
                .iter()
                .map(|name| {
                    let pts = points
                        .iter()
                        .filter(|p| &p.summary.planner == name)
                        .filter_map(|p| f(&p.summary).map(|y| (p.objects as f64, y)))
                        .collect();
                    (name.clone(), pts)
                })
                .collect()
        };
        let times = series(&|m| m.time_median.map(|t| (t * 1000.0).max(1e-3)));
        let success = series(&|m| Some(m.success_rate));
        let ratio = series(&|m| m.steps_lb_ratio);
        let t_max = times
            .iter()
            .flat_map(|(_, v)| v.iter().map(|p| p.1))
            .fold(1.0f64, f64::max);
        let t_min = times
            .iter()
            .flat_map(|(_, v)| v.iter().map(|p| p.1))
            .fold(t_max, f64::min);
        let r_max = ratio
            .iter()
            .flat_map(|(_, v)| v.iter().map(|p| p.1))
            .fold(1.5f64, f64::max);
        let e = |e: DrawingAreaErrorKind<_>| e.to_string();

        let mut chart = ChartBuilder::on(&panels[0])
            .caption("median planning time (ms, log scale)", ("sans-serif", 20))
            .margin(12)
            .x_label_area_size(35)
            .y_label_area_size(60)
            .build_cartesian_2d(x_range.clone(), ((t_min / 2.0)..(t_max * 2.0)).log_scale())
            .map_err(e)?;
        chart
            .configure_mesh()
            .x_desc("objects")
            .y_desc("ms")
            .draw()
            .map_err(e)?;
        draw_lines(&mut chart, &times).map_err(e)?;

        let mut chart = ChartBuilder::on(&panels[1])
            .caption("success %", ("sans-serif", 20))
            .margin(12)
            .x_label_area_size(35)
            .y_label_area_size(60)
            .build_cartesian_2d(x_range.clone(), 0.0..105.0)
            .map_err(e)?;
        chart
            .configure_mesh()
            .x_desc("objects")
            .y_desc("%")
            .draw()
            .map_err(e)?;
        draw_lines(&mut chart, &success).map_err(e)?;

        let mut chart = ChartBuilder::on(&panels[2])
            .caption("steps / lower bound (solved instances)", ("sans-serif", 20))
            .margin(12)
            .x_label_area_size(35)
            .y_label_area_size(60)
            .build_cartesian_2d(x_range, 1.0..(r_max * 1.1))
            .map_err(e)?;
        chart
            .configure_mesh()
            .x_desc("objects")
            .y_desc("steps / LB")
            .draw()
            .map_err(e)?;
        draw_lines(&mut chart, &ratio).map_err(e)?;
        root.present().map_err(e)?;
    }
    Ok(out)
}

type Chart<'a, 'b, Y> =
    ChartContext<'a, SVGBackend<'b>, Cartesian2d<plotters::coord::types::RangedCoordf64, Y>>;

fn draw_lines<'a, 'b: 'a, Y>(
    chart: &mut Chart<'a, 'b, Y>,
    series: &[(String, Vec<(f64, f64)>)],
) -> Result<(), DrawingAreaErrorKind<std::io::Error>>
where
    Y: Ranged<ValueType = f64>,
{
    for (k, (name, pts)) in series.iter().enumerate() {
        let color = Palette99::pick(k).to_rgba();
        chart
            .draw_series(LineSeries::new(pts.iter().copied(), color.stroke_width(2)))?
            .label(name.clone())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], color));
        chart.draw_series(pts.iter().map(|&p| Circle::new(p, 3, color.filled())))?;
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()?;
    Ok(())
}
