//! SVG pictures of a scene and of a plan step by step, written by hand (no dependency).
//!
//! The scene's Y axis grows away from the opening (toward the back wall); SVG's grows downward,
//! so Y is flipped: the back wall is at the top, the open front and the robot at the bottom.
//! Every object keeps one colour in every picture. Steps are numbered from 0, as in the
//! validator's reports; storyboard panel `k + 1` shows the arrangement after step `k`.

use std::fmt::Write as _;

use crate::geometry::{Point, Tunnel};
use crate::obstacles::ObstacleShape;
use crate::plan::Action;
use crate::scene::Scene;

/// Pixels per scene unit in a scene picture.
const SCALE: f64 = 22.0;
/// Pixels per scene unit in a storyboard panel.
const PANEL_SCALE: f64 = 15.0;
/// Margin around the floor, in scene units.
const MARGIN: f64 = 1.5;
/// Height of a panel's caption band, in pixels.
const CAPTION: f64 = 34.0;
/// Panels per storyboard row.
const COLUMNS: usize = 4;

/// The colour of object `i` (Tableau 10, then golden-angle hues).
pub fn colour(i: usize) -> String {
    const TAB10: [&str; 10] = [
        "#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f",
        "#bcbd22", "#17becf",
    ];
    match TAB10.get(i) {
        Some(c) => (*c).to_string(),
        None => format!("hsl({:.0}, 65%, 45%)", (i as f64 * 137.507_764) % 360.0),
    }
}

/// Escapes text for SVG content and attribute values.
fn esc(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            _ => out.push(c),
        }
    }
    out
}

/// A coordinate for a caption: at most 2 decimals.
fn c2(v: f64) -> String {
    let s = format!("{v:.2}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" { "0".into() } else { s.into() }
}

/// Maps scene coordinates to one panel's pixels.
#[derive(Debug, Clone, Copy)]
struct View {
    x_min: f64,
    y_max: f64,
    /// Pixels per scene unit.
    s: f64,
    /// Panel size in pixels (drawing area, without the caption).
    w: f64,
    h: f64,
}

impl View {
    fn new(scene: &Scene, s: f64) -> View {
        let r_max = scene.radii.iter().copied().fold(0.0, f64::max);
        let m = MARGIN + r_max;
        let x_min = scene.home.x.min(0.0) - m;
        let x_max = scene.home.x.max(scene.width) + m;
        let y_min = scene.home.y.min(0.0) - m;
        let y_max = scene.depth + m;
        View {
            x_min,
            y_max,
            s,
            w: (x_max - x_min) * s,
            h: (y_max - y_min) * s,
        }
    }
    fn x(&self, x: f64) -> f64 {
        (x - self.x_min) * self.s
    }
    fn y(&self, y: f64) -> f64 {
        (self.y_max - y) * self.s
    }
    fn p(&self, p: Point) -> (f64, f64) {
        (self.x(p.x), self.y(p.y))
    }
}

/// The floor, the walls (thick), the open front (dashed) and the robot home.
fn draw_shelf(out: &mut String, scene: &Scene, v: &View) {
    let (x0, y0) = v.p(Point::new(0.0, 0.0));
    let (x1, y1) = v.p(Point::new(scene.width, scene.depth));
    let _ = writeln!(
        out,
        r##"<rect x="{x0:.2}" y="{y1:.2}" width="{:.2}" height="{:.2}" fill="#f6f3ea"/>"##,
        x1 - x0,
        y0 - y1
    );
    let _ = writeln!(
        out,
        r##"<polyline points="{x0:.2},{y0:.2} {x0:.2},{y1:.2} {x1:.2},{y1:.2} {x1:.2},{y0:.2}" fill="none" stroke="#333" stroke-width="5" stroke-linejoin="miter"/>"##
    );
    let _ = writeln!(
        out,
        r##"<line x1="{x0:.2}" y1="{y0:.2}" x2="{x1:.2}" y2="{y0:.2}" stroke="#888" stroke-width="1.5" stroke-dasharray="6 4"/>"##
    );
    let (hx, hy) = v.p(scene.home);
    let s = 0.45 * v.s;
    let _ = writeln!(
        out,
        r##"<g class="home"><polygon points="{:.2},{:.2} {:.2},{:.2} {:.2},{:.2}" fill="#333"/><text x="{:.2}" y="{:.2}" font-size="11" fill="#333">home</text></g>"##,
        hx,
        hy - s,
        hx - s,
        hy + s,
        hx + s,
        hy + s,
        hx + s + 3.0,
        hy + 4.0
    );
    draw_obstacles(out, scene, v);
}

/// The static obstacles, hatched grey, each with its id.
fn draw_obstacles(out: &mut String, scene: &Scene, v: &View) {
    for o in scene.obstacles() {
        let (cx, cy) = v.p(o.center);
        match o.shape() {
            ObstacleShape::Disc { radius } => {
                let _ = writeln!(
                    out,
                    r##"<circle class="obstacle" cx="{cx:.2}" cy="{cy:.2}" r="{:.2}" fill="url(#hatch)" stroke="#555" stroke-width="1.5"/>"##,
                    radius * v.s
                );
            }
            ObstacleShape::Box { .. } => {
                let pts: Vec<String> = o
                    .rect()
                    .map(|r| r.corners().to_vec())
                    .unwrap_or_default()
                    .into_iter()
                    .map(|p| {
                        let (x, y) = v.p(p);
                        format!("{x:.2},{y:.2}")
                    })
                    .collect();
                let _ = writeln!(
                    out,
                    r##"<polygon class="obstacle" points="{}" fill="url(#hatch)" stroke="#555" stroke-width="1.5"/>"##,
                    pts.join(" ")
                );
            }
        }
        let _ = writeln!(
            out,
            r##"<text x="{cx:.2}" y="{:.2}" font-size="9" text-anchor="middle" fill="#222">{}</text>"##,
            cy + 3.0,
            esc(&o.id)
        );
    }
}

/// The corners of box `i` at pose `(p, angle)` as SVG points (`None` for a disc).
fn box_points(scene: &Scene, v: &View, i: usize, p: Point, angle: f64) -> Option<String> {
    let r = scene.body(i, p, angle).rect()?;
    let pts: Vec<String> = r
        .corners()
        .iter()
        .map(|&q| {
            let (x, y) = v.p(q);
            format!("{x:.2},{y:.2}")
        })
        .collect();
    Some(pts.join(" "))
}

/// A filled object (a disc, or a box at its angle) with its label.
fn draw_disc(
    out: &mut String,
    scene: &Scene,
    v: &View,
    i: usize,
    p: Point,
    angle: f64,
    highlight: bool,
) {
    let (cx, cy) = v.p(p);
    let r = scene.radii[i] * v.s;
    let (stroke, sw) = if highlight {
        ("#000", 3.0)
    } else {
        ("#fff", 1.0)
    };
    if let Some(pts) = box_points(scene, v, i, p, angle) {
        let _ = writeln!(
            out,
            r##"<polygon class="box" points="{pts}" fill="{}" stroke="{stroke}" stroke-width="{sw}"/>"##,
            colour(i)
        );
    } else {
        let _ = writeln!(
            out,
            r##"<circle cx="{cx:.2}" cy="{cy:.2}" r="{r:.2}" fill="{}" stroke="{stroke}" stroke-width="{sw}"/>"##,
            colour(i)
        );
    }
    let _ = writeln!(
        out,
        r##"<text x="{cx:.2}" y="{:.2}" font-size="{:.1}" text-anchor="middle" fill="#fff" font-weight="bold">{}</text>"##,
        cy + 4.0,
        (0.7 * r).clamp(8.0, 13.0),
        esc(&scene.ids[i])
    );
}

/// A dashed goal outline with a small label above it.
fn draw_goal(out: &mut String, scene: &Scene, v: &View, i: usize) {
    let (cx, cy) = v.p(scene.goals[i]);
    let r = scene.radii[i] * v.s;
    let c = colour(i);
    if let Some(pts) = box_points(scene, v, i, scene.goals[i], scene.goal_angles[i]) {
        let _ = writeln!(
            out,
            r##"<polygon class="box-goal" points="{pts}" fill="none" stroke="{c}" stroke-width="2" stroke-dasharray="4 3"/>"##
        );
    } else {
        let _ = writeln!(
            out,
            r##"<circle cx="{cx:.2}" cy="{cy:.2}" r="{r:.2}" fill="none" stroke="{c}" stroke-width="2" stroke-dasharray="4 3"/>"##
        );
    }
    let _ = writeln!(
        out,
        r##"<text x="{cx:.2}" y="{:.2}" font-size="9" text-anchor="middle" fill="{c}">{}*</text>"##,
        cy - r - 2.0,
        esc(&scene.ids[i])
    );
}

/// A tunnel as a translucent rectangle.
fn draw_tunnel(out: &mut String, v: &View, t: &Tunnel, fill: &str, dashed: bool, class: &str) {
    let pts: Vec<String> = t
        .corners()
        .iter()
        .map(|&p| {
            let (x, y) = v.p(p);
            format!("{x:.2},{y:.2}")
        })
        .collect();
    let dash = if dashed {
        r#" stroke-dasharray="5 3""#
    } else {
        ""
    };
    let _ = writeln!(
        out,
        r#"<polygon class="{class}" points="{}" fill="{fill}" fill-opacity="0.14" stroke="{fill}" stroke-opacity="0.6" stroke-width="1"{dash}/>"#,
        pts.join(" ")
    );
}

/// The executed motion of one action at reach `rho` (docs/MODEL.md, *Execution*): the retract
/// along the picking direction, the arc about the home at reach `rho`, the extend along the
/// placing direction, as one dark path with a dot where the turn starts.
fn draw_executed(out: &mut String, scene: &Scene, v: &View, a: &Action, rho: f64) {
    let w = crate::execution::waypoints(scene.home, a.from, a.to, rho);
    let (fx, fy) = v.p(w[1]);
    let (rx, ry) = v.p(w[2]);
    let (ex, ey) = v.p(w[3]);
    let (tx, ty) = v.p(w[4]);
    let uf = w[2] - scene.home;
    let ut = w[3] - scene.home;
    // Counter-clockwise in the scene is clockwise on the flipped screen: SVG's sweep flag 1.
    let sweep = u8::from(uf.perp_dot(ut) > 0.0);
    let arc = if rho > 0.0 {
        format!(
            "A {:.2} {:.2} 0 0 {sweep} {ex:.2} {ey:.2}",
            rho * v.s,
            rho * v.s
        )
    } else {
        format!("L {ex:.2} {ey:.2}")
    };
    let _ = writeln!(
        out,
        r##"<path class="executed" d="M {fx:.2} {fy:.2} L {rx:.2} {ry:.2} {arc} L {tx:.2} {ty:.2}" fill="none" stroke="#111" stroke-width="1.6" stroke-opacity="0.85"/>"##
    );
    let _ = writeln!(
        out,
        r##"<circle class="turn" cx="{rx:.2}" cy="{ry:.2}" r="2.5" fill="#111"/>"##
    );
}

/// The SVG header with an arrowhead marker.
fn header(out: &mut String, w: f64, h: f64) {
    let _ = writeln!(
        out,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w:.0}" height="{h:.0}" viewBox="0 0 {w:.2} {h:.2}" font-family="sans-serif">"#
    );
    let _ = writeln!(
        out,
        r##"<defs><marker id="arrow" viewBox="0 0 10 10" refX="9" refY="5" markerWidth="7" markerHeight="7" orient="auto-start-reverse"><path d="M 0 0 L 10 5 L 0 10 z" fill="#111"/></marker><pattern id="hatch" width="6" height="6" patternUnits="userSpaceOnUse" patternTransform="rotate(45)"><rect width="6" height="6" fill="#d4d4d4"/><line x1="0" y1="0" x2="0" y2="6" stroke="#777" stroke-width="2"/></pattern></defs>"##
    );
    let _ = writeln!(
        out,
        r##"<rect x="0" y="0" width="{w:.2}" height="{h:.2}" fill="#fff"/>"##
    );
}

/// A picture of the scene: floor, walls (the open front dashed), robot home, start discs filled
/// and labelled, goal outlines dashed in the same colour (labelled `id*`), title and legend.
pub fn scene_svg(scene: &Scene) -> String {
    let v = View::new(scene, SCALE);
    let legend_h = 18.0 * (scene.len().div_ceil(4) as f64) + 26.0;
    let title_h = 28.0;
    let width = v.w.max(360.0);
    let height = title_h + v.h + legend_h;
    let mut out = String::new();
    header(&mut out, width, height);
    let _ = writeln!(
        out,
        r##"<text x="8" y="19" font-size="15" font-weight="bold" fill="#111">Scene: {} objects, floor {} x {}, path width {}</text>"##,
        scene.len(),
        c2(scene.width),
        c2(scene.depth),
        c2(scene.path_width)
    );
    let _ = writeln!(
        out,
        r#"<g class="scene" transform="translate(0,{title_h})">"#
    );
    draw_shelf(&mut out, scene, &v);
    for i in 0..scene.len() {
        draw_goal(&mut out, scene, &v, i);
    }
    for i in 0..scene.len() {
        draw_disc(
            &mut out,
            scene,
            &v,
            i,
            scene.starts[i],
            scene.start_angles[i],
            false,
        );
    }
    out.push_str("</g>\n");
    // Legend.
    let ly = title_h + v.h + 6.0;
    let _ = writeln!(
        out,
        r##"<g class="legend"><text x="8" y="{:.2}" font-size="11" fill="#333">filled: start, dashed: goal (id*), thick: walls, dashed line: open front{}</text>"##,
        ly + 10.0,
        if scene.obstacles().is_empty() {
            ""
        } else {
            ", hatched grey: obstacles"
        }
    );
    for i in 0..scene.len() {
        let x = 8.0 + (i % 4) as f64 * 90.0;
        let y = ly + 22.0 + (i / 4) as f64 * 18.0;
        let _ = writeln!(
            out,
            r##"<rect x="{x:.2}" y="{:.2}" width="12" height="12" fill="{}"/><text x="{:.2}" y="{:.2}" font-size="11" fill="#111">{}</text>"##,
            y - 10.0,
            colour(i),
            x + 16.0,
            y,
            esc(&scene.ids[i])
        );
    }
    out.push_str("</g>\n</svg>\n");
    out
}

/// A storyboard of a plan: a grid of panels, the first the start arrangement, panel `k + 1` the
/// arrangement after step `k` with the moved object highlighted, its picking tunnel (solid edge)
/// and placing tunnel (dashed edge) as translucent rectangles, an arrow from the pick to the
/// place position, its goal outline, and the caption `step k: id (x, y) -> (x, y), d = ..`.
/// Actions naming an object the scene does not have are skipped. Each step also shows its
/// executed motion with minimal retrieval (retract, arc, extend) at the reach
/// [`crate::execution::execute`] finds.
pub fn storyboard_svg(scene: &Scene, actions: &[Action]) -> String {
    let reaches: Vec<f64> = crate::execution::execute(scene, actions)
        .iter()
        .map(|e| e.reach)
        .collect();
    storyboard_svg_with_reaches(scene, actions, &reaches)
}

/// [`storyboard_svg`] with the executed motion of action `i` drawn at `reaches[i]` (0 where
/// missing), e.g. the reaches a plan file gives. Positions are those the judge reads
/// ([`crate::plan::judged_actions`]), not the written ones.
pub fn storyboard_svg_with_reaches(scene: &Scene, actions: &[Action], reaches: &[f64]) -> String {
    let v = View::new(scene, PANEL_SCALE);
    // Drawn as the judge reads the plan: each pick where the object stands, a place within
    // `tol` of the object's goal at the goal.
    let judged = crate::plan::judged_actions(scene, actions);
    let actions: Vec<(&Action, f64)> = judged
        .iter()
        .enumerate()
        .filter(|(_, a)| a.object < scene.len())
        .map(|(i, a)| (a, reaches.get(i).copied().unwrap_or(0.0)))
        .collect();
    let panels = actions.len() + 1;
    let cols = panels.min(COLUMNS);
    let rows = panels.div_ceil(cols);
    let pw = v.w.max(280.0);
    let ph = v.h + CAPTION;
    let title_h = 28.0;
    let width = cols as f64 * pw;
    let height = title_h + rows as f64 * ph;
    let mut out = String::new();
    header(&mut out, width, height);
    let total: f64 = actions.iter().map(|(a, _)| a.distance()).sum();
    let _ = writeln!(
        out,
        r##"<text x="8" y="19" font-size="15" font-weight="bold" fill="#111">Plan: {} steps, relocation {}</text>"##,
        actions.len(),
        c2(total)
    );
    let mut arrangement = scene.starts.clone();
    let mut angles = scene.start_angles.clone();
    for panel in 0..panels {
        let ox = (panel % cols) as f64 * pw;
        let oy = title_h + (panel / cols) as f64 * ph;
        let _ = writeln!(
            out,
            r#"<g class="panel" transform="translate({ox:.2},{oy:.2})">"#
        );
        let _ = writeln!(
            out,
            r##"<rect x="1" y="1" width="{:.2}" height="{:.2}" fill="none" stroke="#ddd"/>"##,
            pw - 2.0,
            ph - 2.0
        );
        draw_shelf(&mut out, scene, &v);
        let caption;
        if panel == 0 {
            for i in 0..scene.len() {
                draw_goal(&mut out, scene, &v, i);
            }
            for (i, &p) in arrangement.iter().enumerate() {
                draw_disc(&mut out, scene, &v, i, p, angles[i], false);
            }
            caption = "start (dashed: goals)".to_string();
        } else {
            let step = panel - 1;
            let (a, rho) = actions[step];
            let k = a.object;
            arrangement[k] = a.to;
            angles[k] = a.to_angle;
            let c = colour(k);
            let pick = scene.tunnel_at(k, a.from, a.from_angle);
            let place = scene.tunnel_at(k, a.to, a.to_angle);
            draw_tunnel(&mut out, &v, &pick, &c, false, "pick");
            draw_tunnel(&mut out, &v, &place, &c, true, "place");
            draw_goal(&mut out, scene, &v, k);
            // Where it was picked: a faint outline.
            let (fx, fy) = v.p(a.from);
            if let Some(pts) = box_points(scene, &v, k, a.from, a.from_angle) {
                let _ = writeln!(
                    out,
                    r#"<polygon points="{pts}" fill="{c}" fill-opacity="0.2" stroke="{c}" stroke-width="1"/>"#
                );
            } else {
                let _ = writeln!(
                    out,
                    r#"<circle cx="{fx:.2}" cy="{fy:.2}" r="{:.2}" fill="{c}" fill-opacity="0.2" stroke="{c}" stroke-width="1"/>"#,
                    scene.radii[k] * v.s
                );
            }
            for (i, &p) in arrangement.iter().enumerate() {
                if i != k {
                    draw_disc(&mut out, scene, &v, i, p, angles[i], false);
                }
            }
            draw_disc(&mut out, scene, &v, k, a.to, a.to_angle, true);
            let (tx, ty) = v.p(a.to);
            let _ = writeln!(
                out,
                r##"<line x1="{fx:.2}" y1="{fy:.2}" x2="{tx:.2}" y2="{ty:.2}" stroke="#111" stroke-width="1.8" stroke-opacity="0.35" marker-end="url(#arrow)"/>"##
            );
            draw_executed(&mut out, scene, &v, a, rho);
            caption = format!(
                "step {step}: {} ({}, {}) -> ({}, {}), d = {}, turn at reach {}",
                scene.ids[k],
                c2(a.from.x),
                c2(a.from.y),
                c2(a.to.x),
                c2(a.to.y),
                c2(a.distance()),
                c2(rho)
            );
        }
        let _ = writeln!(
            out,
            r##"<text x="8" y="{:.2}" font-size="12" fill="#111">{}</text>"##,
            v.h + 20.0,
            esc(&caption)
        );
        out.push_str("</g>\n");
    }
    out.push_str("</svg>\n");
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_scenes::paper_floor;

    /// The two-disc swap of docs/MODEL.md, *File formats*, with an id that needs escaping and a
    /// smaller second disc.
    fn swap() -> Scene {
        paper_floor(
            r#"{"id": "a", "start": [5.0, 5.0], "goal": [15.0, 15.0]},
               {"id": "b<&>", "start": [15.0, 5.0], "goal": [5.0, 15.0], "radius": 0.9}"#,
        )
    }

    /// Tags open and close in order (a crude well-formedness check).
    fn balanced(svg: &str) -> bool {
        let mut stack: Vec<String> = Vec::new();
        let mut rest = svg;
        while let Some(i) = rest.find('<') {
            rest = &rest[i + 1..];
            let Some(end) = rest.find('>') else {
                return false;
            };
            let tag = &rest[..end];
            rest = &rest[end + 1..];
            if let Some(name) = tag.strip_prefix('/') {
                if stack.pop().as_deref() != Some(name.trim()) {
                    return false;
                }
            } else if !tag.ends_with('/') {
                let name = tag.split_whitespace().next().unwrap_or("");
                stack.push(name.to_string());
            }
        }
        stack.is_empty()
    }

    #[test]
    fn scene_picture() {
        let s = swap();
        let svg = scene_svg(&s);
        assert!(svg.starts_with("<svg"));
        assert!(svg.trim_end().ends_with("</svg>"));
        assert!(balanced(&svg));
        assert!(svg.contains(">a<"));
        assert!(svg.contains("b&lt;&amp;&gt;"));
        assert!(!svg.contains("b<&>"));
        assert!(svg.contains("home"));
    }

    #[test]
    fn storyboard_panels() {
        let s = swap();
        let p = |x, y| Point::new(x, y);
        let plan = [
            Action::new(0, p(5.0, 5.0), p(2.0, 8.0)),
            Action::new(1, p(15.0, 5.0), p(5.0, 15.0)),
            Action::new(0, p(2.0, 8.0), p(15.0, 15.0)),
        ];
        let svg = storyboard_svg(&s, &plan);
        assert!(svg.starts_with("<svg"));
        assert!(balanced(&svg));
        assert_eq!(svg.matches(r#"class="panel""#).count(), 4);
        assert_eq!(svg.matches(r#"class="pick""#).count(), 3);
        assert_eq!(svg.matches(r#"class="place""#).count(), 3);
        assert!(svg.contains("step 0: a (5, 5) -&gt; (2, 8), d = 4.24, turn at reach"));
        assert!(svg.contains("step 2: a (2, 8) -&gt; (15, 15), d = 14.76, turn at reach"));
        // Every step draws its executed motion: retract, arc (when the reach is positive),
        // extend.
        assert_eq!(svg.matches(r#"class="executed""#).count(), 3);
        let reaches: Vec<f64> = crate::execution::execute(&s, &plan)
            .iter()
            .map(|e| e.reach)
            .collect();
        let arcs = svg.matches(" A ").count();
        assert_eq!(arcs, reaches.iter().filter(|&&r| r > 0.0).count());
        assert!(arcs > 0, "{reaches:?}");
        for id in ["a", "b&lt;&amp;&gt;"] {
            assert!(svg.contains(id));
        }
        // An empty plan is one panel.
        assert_eq!(
            storyboard_svg(&s, &[]).matches(r#"class="panel""#).count(),
            1
        );
    }

    #[test]
    fn boxes_are_drawn_at_their_poses() {
        let s = paper_floor(
            r#"{"id": "a", "start": [5.0, 5.0], "goal": [5.0, 15.0]},
               {"id": "b", "shape": "box", "half_extents": [2.0, 0.5], "start": [15.0, 5.0],
                "goal": [15.0, 15.0], "goal_angle": 1.5707963267948966}"#,
        );
        let svg = scene_svg(&s);
        assert!(balanced(&svg));
        // The start filled, the goal dashed, each the box's four corners; the disc a circle.
        assert_eq!(svg.matches(r#"class="box""#).count(), 1);
        assert_eq!(svg.matches(r#"class="box-goal""#).count(), 1);
        let v = View::new(&s, SCALE);
        let corner = |x: f64, y: f64| {
            let (px, py) = v.p(Point::new(x, y));
            format!("{px:.2},{py:.2}")
        };
        // Lying at the start: x in [13, 17], y in [4.5, 5.5].
        assert!(svg.contains(&corner(13.0, 4.5)), "{svg}");
        assert!(svg.contains(&corner(17.0, 5.5)));
        let plan = [
            Action::new(0, Point::new(5.0, 5.0), Point::new(5.0, 15.0)),
            Action::posed(
                1,
                Point::new(15.0, 5.0),
                0.0,
                Point::new(15.0, 15.0),
                std::f64::consts::FRAC_PI_2,
            ),
        ];
        let board = storyboard_svg(&s, &plan);
        assert!(balanced(&board));
        // Upright at its goal in the last panel: x in [14.5, 15.5], y in [13, 17].
        let pv = View::new(&s, PANEL_SCALE);
        let (px, py) = pv.p(Point::new(14.5, 13.0));
        assert!(board.contains(&format!("{px:.2},{py:.2}")), "{board}");
        assert!(board.contains(r#"class="executed""#));
    }
}
