//! The timeline chart: skills as bars on a base lane and an arm lane,
//! disturbances, violations and recoveries as numbered marks, over run time.

use super::esc;
use super::model::Model;
use crate::timeline::format_ms;
use std::fmt::Write;

const WIDTH: f64 = 900.0;
const LEFT: f64 = 96.0;
const RIGHT: f64 = 16.0;
const LANE: f64 = 30.0;
const TOP: f64 = 8.0;
const LANES: [&str; 5] = ["base", "arm", "disturbances", "violations", "recoveries"];

/// A tick step of 1, 2 or 5 times a power of ten giving about `n` ticks.
fn tick_step(span: f64, n: f64) -> f64 {
    let raw = span / n;
    let mag = 10f64.powf(raw.log10().floor());
    [1.0, 2.0, 5.0, 10.0].into_iter().map(|k| k * mag).find(|s| *s >= raw).unwrap_or(10.0 * mag)
}

fn lane_y(lane: usize) -> f64 {
    TOP + lane as f64 * LANE
}

/// Maps run time to the chart's x pixels.
struct TimeScale {
    t0: f64,
    t1: f64,
}

impl TimeScale {
    fn x(&self, t: f64) -> f64 {
        LEFT + (t - self.t0) / (self.t1 - self.t0) * (WIDTH - LEFT - RIGHT)
    }
}

/// The `<svg>` element of the timeline.
pub fn timeline_chart(m: &Model) -> String {
    let (t0, mut t1) = m.span;
    if t1 - t0 < 1e-9 {
        t1 = t0 + 1.0;
    }
    let scale = TimeScale { t0, t1 };
    let axis_y = lane_y(LANES.len()) + 4.0;
    let height = axis_y + 28.0;
    let mut out = String::new();
    let _ = write!(
        out,
        r#"<svg class="timeline" viewBox="0 0 {WIDTH:.0} {height:.0}" width="{WIDTH:.0}" height="{height:.0}" role="img" aria-label="timeline of the run">"#
    );
    lane_backgrounds(&mut out);
    time_axis(&mut out, &scale, axis_y);
    skill_bars(&mut out, m, &scale);
    disturbance_marks(&mut out, m, &scale);
    violation_marks(&mut out, m, &scale, axis_y);
    recovery_marks(&mut out, m, &scale);
    out.push_str("</svg>");
    out
}

/// The lanes' alternating backgrounds and their labels.
fn lane_backgrounds(out: &mut String) {
    for (i, name) in LANES.iter().enumerate() {
        let y = lane_y(i);
        let _ = write!(
            out,
            r#"<rect class="lane lane-{}" x="{LEFT:.0}" y="{y:.1}" width="{:.1}" height="{LANE:.0}"/><text class="lane-label" x="{:.0}" y="{:.1}" text-anchor="end">{name}</text>"#,
            i % 2,
            WIDTH - LEFT - RIGHT,
            LEFT - 8.0,
            y + LANE / 2.0 + 4.0
        );
    }
}

/// The time axis below the lanes, with round ticks in seconds.
fn time_axis(out: &mut String, scale: &TimeScale, axis_y: f64) {
    let step = tick_step(scale.t1 - scale.t0, 8.0);
    let _ = write!(
        out,
        r#"<line class="axis" x1="{LEFT:.0}" y1="{axis_y:.1}" x2="{:.1}" y2="{axis_y:.1}"/>"#,
        WIDTH - RIGHT
    );
    let mut k = (scale.t0 / step).ceil();
    while k * step <= scale.t1 + 1e-9 {
        let x = scale.x(k * step);
        let label = if step >= 1.0 { format!("{:.0}", k * step) } else { format!("{:.1}", k * step) };
        let _ = write!(
            out,
            r#"<line class="tick" x1="{x:.1}" y1="{axis_y:.1}" x2="{x:.1}" y2="{:.1}"/><text class="tick-label" x="{x:.1}" y="{:.1}" text-anchor="middle">{label}</text>"#,
            axis_y + 5.0,
            axis_y + 18.0
        );
        k += 1.0;
    }
    let _ = write!(
        out,
        r#"<text class="tick-label" x="{:.0}" y="{:.1}" text-anchor="end">s</text>"#,
        WIDTH - 2.0,
        axis_y + 18.0
    );
}

/// Each skill as a bar on the base or the arm lane, named where it fits.
fn skill_bars(out: &mut String, m: &Model, scale: &TimeScale) {
    for s in &m.skills {
        let lane = if s.primitive == "move_base" { 0 } else { 1 };
        let (x, w) = (scale.x(s.start), (scale.x(s.end) - scale.x(s.start)).max(2.0));
        let y = lane_y(lane) + 5.0;
        let state = if s.failed {
            "failed"
        } else if s.finished {
            "finished"
        } else {
            "unfinished"
        };
        let class = if lane == 0 { "skill skill-base" } else { "skill skill-arm" };
        let title = format!("{} ({}): {:.1} s to {:.1} s, {state}", s.name, s.primitive, s.start, s.end);
        let _ = write!(
            out,
            r#"<g class="{class} {state}"><title>{}</title><rect x="{x:.1}" y="{y:.1}" width="{w:.1}" height="{:.0}" rx="3"/>"#,
            esc(&title),
            LANE - 10.0
        );
        // Names only where they fit (about 7 px a character).
        if w > 7.0 * s.name.chars().count() as f64 + 6.0 {
            let _ = write!(out, r#"<text x="{:.1}" y="{:.1}">{}</text>"#, x + 4.0, y + 14.0, esc(&s.name));
        }
        out.push_str("</g>");
    }
}

/// The disturbances as triangles.
fn disturbance_marks(out: &mut String, m: &Model, scale: &TimeScale) {
    for (t, name) in &m.disturbances {
        let (x, y) = (scale.x(*t), lane_y(2) + LANE / 2.0);
        let _ = write!(
            out,
            r#"<path class="disturbance" d="M{x:.1},{:.1} l6,11 l-12,0 z"><title>{:.1} s: {}</title></path>"#,
            y - 6.0,
            t,
            esc(name)
        );
    }
}

/// The violations as numbered badges with a line across the lanes.
fn violation_marks(out: &mut String, m: &Model, scale: &TimeScale, axis_y: f64) {
    for v in &m.violations {
        let x = scale.x(v.t);
        let title = format!("violation {} at {:.1} s: {}", v.number, v.t, v.assumptions.join("; "));
        let _ = write!(
            out,
            r#"<line class="violation-time" x1="{x:.1}" y1="{TOP:.0}" x2="{x:.1}" y2="{axis_y:.1}"/><g class="badge badge-red"><title>{}</title><circle cx="{x:.1}" cy="{:.1}" r="9"/><text x="{x:.1}" y="{:.1}">{}</text></g>"#,
            esc(&title),
            lane_y(3) + LANE / 2.0,
            lane_y(3) + LANE / 2.0 + 4.0,
            v.number
        );
    }
}

/// The recoveries as numbered diamonds.
fn recovery_marks(out: &mut String, m: &Model, scale: &TimeScale) {
    for r in &m.recoveries {
        let (x, y) = (scale.x(r.t), lane_y(4) + LANE / 2.0);
        let outcome = match (&r.unrecoverable, r.new_skills.is_empty()) {
            (Some(reason), _) => format!("unrecoverable: {reason}"),
            (None, true) => "relaxed, no new skill".to_string(),
            (None, false) => format!("new skills {}", r.new_skills.join(", ")),
        };
        let title = format!("recovery {} in {}: {outcome}", r.number, format_ms(r.total_ms()));
        let class = if r.unrecoverable.is_some() { "recovery failed" } else { "recovery" };
        let _ = write!(
            out,
            r#"<g class="{class}"><title>{}</title><path d="M{x:.1},{:.1} l10,10 l-10,10 l-10,-10 z"/><text x="{x:.1}" y="{:.1}">{}</text></g>"#,
            esc(&title),
            y - 10.0,
            y + 4.0,
            r.number
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_are_round_numbers() {
        assert_eq!(tick_step(100.0, 8.0), 20.0);
        assert_eq!(tick_step(8.0, 8.0), 1.0);
        assert!((tick_step(0.3, 8.0) - 0.05).abs() < 1e-12);
        assert_eq!(tick_step(900.0, 8.0), 200.0);
    }
}
