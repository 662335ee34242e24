//! The HTML report of a run: one self-contained file (inline SVG and CSS, no
//! script, no external resource) with the top view of the workspace, the
//! violations and new skills, a timeline and the recovery stage times.
//!
//! The page is also well-formed XML (every element closed, only the five
//! XML entities), so tools and tests can parse it as XHTML.

mod model;
mod timeline_svg;
mod workspace;

use crate::events::Event;
use crate::timeline::{describe, format_ms};
use mend_world::Scenario;
use model::{Model, RecoveryView};
use std::fmt::Write;

/// Escapes text for HTML and XML content and attribute values (names come
/// from user files).
pub fn esc(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            // Control characters are not allowed in XML 1.0 at all.
            c if (c as u32) < 0x20 && !matches!(c, '\n' | '\t' | '\r') => out.push('\u{fffd}'),
            c => out.push(c),
        }
    }
    out
}

const CSS: &str = "
body { font-family: system-ui, -apple-system, 'Segoe UI', Roboto, sans-serif; margin: 0 auto; max-width: 940px;
  padding: 12px 20px 40px; color: #212529; background: #fff; line-height: 1.4; }
h1 { font-size: 1.5em; margin: 0.4em 0 0.2em; }
h2 { font-size: 1.15em; margin: 1.4em 0 0.5em; border-bottom: 1px solid #dee2e6; padding-bottom: 0.2em; }
.summary { color: #495057; margin: 0.2em 0; }
.status-ok { color: #2b8a3e; font-weight: 600; }
.status-bad { color: #c92a2a; font-weight: 600; }
svg { display: block; max-width: 100%; height: auto; font-size: 12px; }
svg text { font-family: inherit; }
rect.floor { fill: #f1f3f5; stroke: #868e96; stroke-width: 1.2; }
rect.table { fill: #f3e3c3; stroke: #8d6e3f; stroke-width: 1.2; }
.region-label { fill: #495057; font-weight: 600; }
.table-label { fill: #6b4f1d; font-size: 11px; }
.robot-path { fill: none; stroke: #2b8a3e; stroke-width: 2.5; stroke-opacity: 0.55; stroke-linejoin: round; }
.object-initial { fill: none; stroke-width: 1.5; stroke-dasharray: 2 2; }
.object-label { font-size: 11px; fill: #212529; paint-order: stroke; stroke: #fff; stroke-width: 3px; }
line.violation { stroke: #e03131; stroke-width: 2.5; stroke-dasharray: 7 4; }
circle.violation { fill: none; stroke: #e03131; stroke-width: 2.5; stroke-dasharray: 7 4; }
.violation-label { fill: #c92a2a; font-size: 11px; font-weight: 600; }
polyline.new-skill { fill: none; stroke: #1c7ed6; stroke-width: 2.5; stroke-linejoin: round; }
circle.new-skill { fill: none; stroke: #1c7ed6; stroke-width: 2.5; }
.badge text { fill: #fff; font-size: 11px; font-weight: 700; text-anchor: middle; }
.badge-red circle { fill: #e03131; }
.badge-blue circle { fill: #1c7ed6; }
.lane-0 { fill: #f8f9fa; }
.lane-1 { fill: #f1f3f5; }
.lane-label, .tick-label { fill: #495057; font-size: 11px; }
.axis, .tick { stroke: #868e96; }
.skill rect { stroke: #343a40; stroke-width: 0.6; }
.skill-base rect { fill: #8ce99a; }
.skill-arm rect { fill: #ffd8a8; }
.skill.failed rect { stroke: #e03131; stroke-width: 2; }
.skill.unfinished rect { stroke-dasharray: 3 2; }
.skill text { font-size: 11px; fill: #212529; }
.disturbance { fill: #f08c00; }
.violation-time { stroke: #e03131; stroke-width: 1; stroke-dasharray: 4 3; }
.recovery path { fill: #1c7ed6; }
.recovery.failed path { fill: #495057; }
.recovery text { fill: #fff; font-size: 10px; font-weight: 700; text-anchor: middle; }
table { border-collapse: collapse; font-size: 0.92em; width: 100%; }
th, td { border: 1px solid #dee2e6; padding: 3px 7px; text-align: left; vertical-align: top; }
th { background: #f1f3f5; }
td.num { text-align: right; font-variant-numeric: tabular-nums; white-space: nowrap; }
code { font-size: 0.95em; }
ul.legend { list-style: none; padding: 0; display: flex; flex-wrap: wrap; gap: 4px 18px; margin: 0.6em 0; }
ul.legend li { display: flex; align-items: center; gap: 6px; }
ul.legend svg { display: inline; }
ol.numbered li { margin: 0.2em 0; }
details { margin-top: 0.8em; }
footer { margin-top: 2em; color: #868e96; font-size: 0.85em; }
";

fn swatch(body: &str) -> String {
    format!(r#"<svg width="34" height="16" viewBox="0 0 34 16">{body}</svg>"#)
}

fn legend() -> String {
    let items = [
        (swatch(r##"<rect x="2" y="2" width="30" height="12" fill="#f1f3f5" stroke="#868e96"/>"##), "floor region"),
        (swatch(r##"<rect x="2" y="2" width="30" height="12" fill="#f3e3c3" stroke="#8d6e3f"/>"##), "table"),
        (
            swatch(
                r##"<line x1="2" y1="8" x2="32" y2="8" stroke="#2b8a3e" stroke-width="2.5" stroke-opacity="0.55"/>"##,
            ),
            "robot path",
        ),
        (swatch(r##"<rect x="11" y="2" width="12" height="12" fill="#2b8a3e"/>"##), "robot base (last seen)"),
        (
            swatch(
                r##"<circle cx="10" cy="8" r="5" fill="#f08c00"/><path d="M24,1 l7,7 l-7,7 l-7,-7 z" fill="#6c757d"/>"##,
            ),
            "object on a table / on the floor (last seen)",
        ),
        (
            swatch(r##"<circle cx="17" cy="8" r="6" fill="none" stroke="#6c757d" stroke-dasharray="2 2"/>"##),
            "object at the start",
        ),
        (
            swatch(
                r##"<line x1="2" y1="8" x2="32" y2="8" stroke="#e03131" stroke-width="2.5" stroke-dasharray="7 4"/>"##,
            ),
            "violation (numbered)",
        ),
        (
            swatch(r##"<line x1="2" y1="8" x2="32" y2="8" stroke="#1c7ed6" stroke-width="2.5"/>"##),
            "new skill (numbered)",
        ),
    ];
    let mut out = String::from(r#"<ul class="legend">"#);
    for (svg, text) in items {
        let _ = write!(out, "<li>{svg}<span>{text}</span></li>");
    }
    out.push_str("</ul>");
    out
}

fn ms_cell(v: Option<f64>) -> String {
    match v {
        Some(ms) => format!(r#"<td class="num">{}</td>"#, format_ms(ms)),
        None => r#"<td class="num">-</td>"#.to_string(),
    }
}

fn recovery_table(recoveries: &[RecoveryView]) -> String {
    if recoveries.is_empty() {
        return "<p>No violation, so no recovery.</p>".into();
    }
    let mut out = String::from(concat!(
        r#"<table class="recoveries"><thead><tr><th>#</th><th>t (s)</th><th>violated</th>"#,
        "<th>relax</th><th>realizability</th><th>repair</th><th>resynthesis</th><th>verify</th><th>total</th>",
        "<th>result</th></tr></thead><tbody>"
    ));
    for r in recoveries {
        let result = match (&r.unrecoverable, r.new_skills.is_empty(), r.realizable) {
            (Some(reason), _, _) => format!(r#"<span class="status-bad">unrecoverable</span>: {}"#, esc(reason)),
            (None, false, _) => format!("new skills: {}", esc(&r.new_skills.join(", "))),
            (None, true, Some(true)) => "realizable after relaxation".into(),
            (None, true, _) => "no new skill".into(),
        };
        let violated: Vec<String> = r.assumptions.iter().map(|a| format!("<code>{}</code>", esc(a))).collect();
        let _ = write!(
            out,
            r#"<tr><td class="num">{}</td><td class="num">{:.1}</td><td>{}</td>{}{}{}{}{}<td class="num">{}</td><td>{result}</td></tr>"#,
            r.number,
            r.t,
            violated.join("<br/>"),
            ms_cell(r.relax_ms),
            ms_cell(r.realizability_ms),
            ms_cell(r.repair_ms),
            ms_cell(r.resynthesis_ms),
            ms_cell(r.verify_ms),
            format_ms(r.total_ms())
        );
    }
    out.push_str("</tbody></table>");
    out
}

fn numbered_lists(m: &Model) -> String {
    let mut out = String::new();
    if m.violations.is_empty() && m.new_skills.is_empty() {
        return "<p>No violation was observed.</p>".into();
    }
    out.push_str(r#"<div class="lists"><h3>Violations (red)</h3><ol class="numbered violations">"#);
    for v in &m.violations {
        let moved: Vec<String> =
            v.arrows.iter().map(|(l, _, _)| l.clone()).chain(v.markers.iter().map(|(l, _)| l.clone())).collect();
        let _ = write!(
            out,
            "<li>{:.1} s: {} violates {}</li>",
            v.t,
            esc(&if moved.is_empty() { v.changes.join(" ") } else { moved.join(", ") }),
            esc(&v.assumptions.join("; "))
        );
    }
    out.push_str(r#"</ol><h3>New skills (blue)</h3><ol class="numbered new-skills">"#);
    for s in &m.new_skills {
        let from = s.recovery.map(|r| format!(", added by recovery {r}")).unwrap_or_default();
        let _ = write!(
            out,
            "<li><b>{}</b> ({}, {}{}, at {:.1} s): {}</li>",
            esc(&s.record.name),
            esc(&s.record.primitive),
            esc(&s.record.skill_type),
            esc(&from),
            s.t,
            esc(&s.record.path.join(", "))
        );
    }
    out.push_str("</ol></div>");
    out
}

fn events_table(events: &[Event]) -> String {
    let mut out = String::from(
        r#"<table class="events"><thead><tr><th>t (s)</th><th>event</th><th>details</th></tr></thead><tbody>"#,
    );
    let mut hidden = 0usize;
    for e in events {
        if matches!(e.kind, crate::events::EventKind::StepObserved { .. } | crate::events::EventKind::Pose { .. }) {
            hidden += 1;
            continue;
        }
        let lines: Vec<String> = describe(e).iter().map(|l| esc(l.trim_start())).collect();
        let _ = write!(
            out,
            r#"<tr><td class="num">{:.1}</td><td>{}</td><td>{}</td></tr>"#,
            e.t,
            e.name(),
            lines.join("<br/>")
        );
    }
    out.push_str("</tbody></table>");
    if hidden > 0 {
        let _ = write!(out, "<p>{hidden} observed steps and pose samples are not listed.</p>");
    }
    out
}

/// The report of a run of `scenario` that logged `events`.
pub fn render_report(scenario: &Scenario, events: &[Event]) -> String {
    let m = Model::new(scenario, events);
    let mut out = String::new();
    out.push_str("<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"/>");
    out.push_str(r#"<meta name="viewport" content="width=device-width, initial-scale=1"/>"#);
    let _ = write!(out, "<title>mend run: {}</title><style>{CSS}</style></head><body>", esc(&scenario.name));
    let _ = write!(out, "<header><h1>mend run: {}</h1>", esc(&scenario.name));
    if let Some(d) = &scenario.description {
        let _ = write!(out, r#"<p class="summary">{}</p>"#, esc(d));
    }
    let status = match &m.finished {
        Some((s, cycles)) => {
            let class = if s == "ok" { "status-ok" } else { "status-bad" };
            format!(r#"finished <span class="{class}">{}</span> after {cycles} completed cycles"#, esc(s))
        }
        None => r#"<span class="status-bad">no run_finished event</span> (the run was cut off)"#.to_string(),
    };
    let _ = write!(
        out,
        r#"<p class="summary">{:.1} s of run time, {} skills executed, {} violations, {} new skills; {status}.</p></header>"#,
        m.span.1 - m.span.0,
        m.skills.len(),
        m.violations.len(),
        m.new_skills.len()
    );
    out.push_str(r#"<section id="workspace"><h2>Workspace (top view)</h2>"#);
    out.push_str(&workspace::top_view(&m));
    out.push_str(&legend());
    out.push_str(&numbered_lists(&m));
    out.push_str("</section>");
    out.push_str(r#"<section id="timeline"><h2>Timeline</h2>"#);
    out.push_str(&timeline_svg::timeline_chart(&m));
    out.push_str("<details><summary>All events</summary>");
    out.push_str(&events_table(events));
    out.push_str("</details></section>");
    out.push_str(r#"<section id="recoveries"><h2>Recovery stage times</h2>"#);
    out.push_str(&recovery_table(&m.recoveries));
    out.push_str("</section>");
    let _ = writeln!(
        out,
        "<footer>Written by mend {} from {} events.</footer></body></html>",
        env!("CARGO_PKG_VERSION"),
        events.len()
    );
    out
}

#[cfg(test)]
mod tests;
