//! The top view of the workspace, like the paper's Fig. 5: floor regions and
//! tables, objects where they started and where they were last seen, the
//! robot's path, violations as red dashed arrows and new skills as blue
//! arrows, each numbered in order.

use super::esc;
use super::model::{mid, Model, Pt};
use std::fmt::Write;

/// Colours of the objects other than the robot, in scenario order (the
/// paper's Fig. 5 uses orange, grey and green).
const PALETTE: [&str; 6] = ["#f08c00", "#6c757d", "#7b2cbf", "#0b7285", "#a0522d", "#c2255c"];
pub const ROBOT_COLOUR: &str = "#2b8a3e";

/// Maps world coordinates to SVG pixels (y pointing up in the world).
struct Frame {
    x0: f64,
    y1: f64,
    scale: f64,
    width: f64,
    height: f64,
}

impl Frame {
    fn new(extent: (f64, f64, f64, f64)) -> Frame {
        let (x0, y0, x1, y1) = extent;
        let pad = 0.06 * (x1 - x0).max(y1 - y0);
        let (w, h) = (x1 - x0 + 2.0 * pad, y1 - y0 + 2.0 * pad);
        // Fit a laptop screen: at most 900 px wide and 600 px high.
        let scale = (900.0 / w).min(600.0 / h);
        Frame { x0: x0 - pad, y1: y1 + pad, scale, width: w * scale, height: h * scale }
    }

    fn p(&self, p: Pt) -> (f64, f64) {
        ((p.0 - self.x0) * self.scale, (self.y1 - p.1) * self.scale)
    }
}

fn badge(out: &mut String, class: &str, (x, y): (f64, f64), number: usize, title: &str) {
    let _ = write!(
        out,
        r#"<g class="badge {class}"><title>{}</title><circle cx="{x:.1}" cy="{y:.1}" r="9"/><text x="{x:.1}" y="{:.1}">{number}</text></g>"#,
        esc(title),
        y + 4.0
    );
}

fn points(frame: &Frame, pts: &[Pt], offset: f64) -> String {
    let v: Vec<String> = pts
        .iter()
        .map(|p| {
            let (x, y) = frame.p(*p);
            format!("{:.1},{:.1}", x + offset, y - offset)
        })
        .collect();
    v.join(" ")
}

/// The `<svg>` element of the top view.
pub fn top_view(m: &Model) -> String {
    let frame = Frame::new(m.extent());
    let mut out = String::new();
    open_svg(&mut out, &frame);
    regions_layer(&mut out, &frame, m);
    path_layer(&mut out, &frame, m);
    objects_layer(&mut out, &frame, m);
    new_skills_layer(&mut out, &frame, m);
    violations_layer(&mut out, &frame, m);
    out.push_str("</svg>");
    out
}

/// The `<svg>` start tag and the arrow heads the layers use.
fn open_svg(out: &mut String, frame: &Frame) {
    let _ = write!(
        out,
        r#"<svg class="workspace" viewBox="0 0 {w:.0} {h:.0}" width="{w:.0}" height="{h:.0}" role="img" aria-label="top view of the workspace">"#,
        w = frame.width,
        h = frame.height
    );
    out.push_str(concat!(
        "<defs>",
        r##"<marker id="arrow-red" viewBox="0 0 10 10" refX="9" refY="5" markerWidth="4" markerHeight="4" orient="auto-start-reverse"><path d="M0,0 L10,5 L0,10 z" fill="#e03131"/></marker>"##,
        r##"<marker id="arrow-blue" viewBox="0 0 10 10" refX="9" refY="5" markerWidth="4" markerHeight="4" orient="auto-start-reverse"><path d="M0,0 L10,5 L0,10 z" fill="#1c7ed6"/></marker>"##,
        "</defs>"
    ));
}

/// The floor regions, then the tables over them, each labelled.
fn regions_layer(out: &mut String, frame: &Frame, m: &Model) {
    out.push_str(r#"<g class="regions">"#);
    // Floor first, tables over it.
    for table in [false, true] {
        for r in m.regions.iter().filter(|r| r.table == table) {
            let (ax, ay) = frame.p((r.rect.0, r.rect.3));
            let (bx, by) = frame.p((r.rect.2, r.rect.1));
            let class = if r.table { "table" } else { "floor" };
            let _ = write!(
                out,
                r#"<rect class="{class}" x="{ax:.1}" y="{ay:.1}" width="{:.1}" height="{:.1}"><title>{} ({})</title></rect>"#,
                bx - ax,
                by - ay,
                esc(&r.name),
                if r.table { "table" } else { "floor" }
            );
            let (cx, cy) = frame.p(mid(r.rect));
            let label_y = if r.table { cy + 4.0 } else { ay + 15.0 };
            let label_x = if r.table { cx } else { ax + 5.0 };
            let anchor = if r.table { "middle" } else { "start" };
            let _ = write!(
                out,
                r#"<text class="region-label {class}-label" x="{label_x:.1}" y="{label_y:.1}" text-anchor="{anchor}">{}</text>"#,
                esc(&r.name)
            );
        }
    }
    out.push_str("</g>");
}

/// The robot's path, as logged.
fn path_layer(out: &mut String, frame: &Frame, m: &Model) {
    if m.path.len() > 1 {
        let _ = write!(
            out,
            r#"<polyline class="robot-path" points="{}"><title>robot path</title></polyline>"#,
            points(frame, &m.path, 0.0)
        );
    }
}

/// Every object where it started and where it was last seen.
fn objects_layer(out: &mut String, frame: &Frame, m: &Model) {
    out.push_str(r#"<g class="objects">"#);
    let mut colour = PALETTE.iter().cycle();
    for o in &m.objects {
        let is_robot = m.robot.as_deref() == Some(o.name.as_str());
        let c = if is_robot { ROBOT_COLOUR } else { colour.next().copied().unwrap_or("#000") };
        if let Some(p) = o.initial {
            let (x, y) = frame.p(p);
            let _ = write!(
                out,
                r#"<circle class="object-initial" cx="{x:.1}" cy="{y:.1}" r="8" stroke="{c}"><title>{} at the start</title></circle>"#,
                esc(&o.name)
            );
        }
        if let Some(p) = o.last {
            let (x, y) = frame.p(p);
            let title = format!(
                "{} ({}, {}), last seen here",
                o.name,
                if o.mobile { "mobile" } else { "manipulation" },
                if o.controllable { "controllable" } else { "uncontrollable" }
            );
            let shape = if is_robot {
                format!(r#"<rect x="{:.1}" y="{:.1}" width="12" height="12" fill="{c}"/>"#, x - 6.0, y - 6.0)
            } else if o.mobile {
                format!(r#"<path d="M{x:.1},{:.1} l7,7 l-7,7 l-7,-7 z" fill="{c}"/>"#, y - 7.0)
            } else {
                format!(r#"<circle cx="{x:.1}" cy="{y:.1}" r="5.5" fill="{c}"/>"#)
            };
            let _ = write!(
                out,
                r#"<g class="object"><title>{}</title>{shape}<text class="object-label" x="{:.1}" y="{:.1}">{}</text></g>"#,
                esc(&title),
                x + 9.0,
                y - 7.0,
                esc(&o.name)
            );
        }
    }
    out.push_str("</g>");
}

/// The new skills as numbered blue arrows (a circle for a skill that stays).
fn new_skills_layer(out: &mut String, frame: &Frame, m: &Model) {
    out.push_str(r#"<g class="new-skills">"#);
    for s in &m.new_skills {
        let offset = ((s.number % 3) as f64 - 1.0) * 4.0;
        let title = format!("new skill {} {}: {}", s.number, s.record.name, s.record.path.join(", "));
        match s.points.as_slice() {
            [] => {}
            [p] => {
                let (x, y) = frame.p(*p);
                let _ = write!(out, r#"<circle class="new-skill" cx="{x:.1}" cy="{y:.1}" r="14"/>"#);
                badge(out, "badge-blue", (x + 14.0, y - 14.0), s.number, &title);
            }
            pts => {
                let _ = write!(
                    out,
                    r#"<polyline class="new-skill" points="{}" marker-end="url(#arrow-blue)"><title>{}</title></polyline>"#,
                    points(frame, pts, offset),
                    esc(&title)
                );
                let (a, b) = (frame.p(pts[0]), frame.p(pts[1]));
                badge(out, "badge-blue", ((a.0 + b.0) / 2.0 + offset, (a.1 + b.1) / 2.0 - offset), s.number, &title);
            }
        }
    }
    out.push_str("</g>");
}

/// The violations as numbered red dashed arrows and circles.
fn violations_layer(out: &mut String, frame: &Frame, m: &Model) {
    out.push_str(r#"<g class="violations">"#);
    for v in &m.violations {
        let what = if v.assumptions.is_empty() { String::new() } else { format!(": {}", v.assumptions.join("; ")) };
        for (label, from, to) in &v.arrows {
            let (a, b) = (frame.p(*from), frame.p(*to));
            let title = format!("violation {} at {:.1} s, {label}{what}", v.number, v.t);
            let _ = write!(
                out,
                r#"<line class="violation" x1="{:.1}" y1="{:.1}" x2="{:.1}" y2="{:.1}" marker-end="url(#arrow-red)"><title>{}</title></line>"#,
                a.0,
                a.1,
                b.0,
                b.1,
                esc(&title)
            );
            badge(out, "badge-red", ((a.0 + b.0) / 2.0, (a.1 + b.1) / 2.0), v.number, &title);
        }
        for (label, p) in &v.markers {
            let (x, y) = frame.p(*p);
            let title = format!("violation {} at {:.1} s, {label}{what}", v.number, v.t);
            let _ = write!(
                out,
                r#"<circle class="violation" cx="{x:.1}" cy="{y:.1}" r="18"><title>{}</title></circle><text class="violation-label" x="{:.1}" y="{:.1}">{}</text>"#,
                esc(&title),
                x + 20.0,
                y + 18.0,
                esc(label)
            );
            badge(out, "badge-red", (x - 16.0, y - 16.0), v.number, &title);
        }
    }
    out.push_str("</g>");
}
