//! The text timeline of a run, as `mend run` and `mend replay` print it:
//!
//! ```text
//!   12.3 s  skill pick3 started: pick block from t1
//!   14.0 s  VIOLATION: p_stone_t0 -> p_stone_t0' (ENV_TRANS_HARD line 57)
//!           observed: -p_stone_t0 +p_stone_t3 during {pick3}
//!           relaxed in 0.4 ms
//!           repaired in 12 ms: new skill place4: block: ee -> t0
//! ```
//!
//! Recovery stages carry no time of their own: they happen at the
//! violation's run time and their durations are wall-clock.

use crate::events::{Event, EventKind, NewSkillRecord, ViolatedAssumption};
use std::fmt::Write;

/// What to include beyond skills, disturbances, violations and recoveries.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct TimelineOptions {
    /// Every observed step.
    pub steps: bool,
    /// Every pose sample.
    pub poses: bool,
}

/// The timeline of skills, disturbances, violations and recoveries.
pub fn format_timeline(events: &[Event]) -> String {
    format_timeline_with(events, TimelineOptions::default())
}

/// The timeline, with the per-step and pose lines `options` asks for.
pub fn format_timeline_with(events: &[Event], options: TimelineOptions) -> String {
    let mut out = String::new();
    for e in events {
        let shown = match &e.kind {
            EventKind::StepObserved { .. } => options.steps,
            EventKind::Pose { .. } => options.poses,
            _ => true,
        };
        if !shown {
            continue;
        }
        for (i, line) in describe(e).iter().enumerate() {
            // Robot text (events, failure reasons) is printed here: a
            // newline or an ANSI escape in it must not forge a line.
            let line = printable(line);
            if i == 0 && !e.kind.is_recovery_stage() {
                let _ = writeln!(out, "{}  {line}", time_column(e.t));
            } else {
                let _ = writeln!(out, "{}  {line}", " ".repeat(time_column(e.t).len()));
            }
        }
    }
    out
}

/// `text` with every control character spelled as an escape (`\u{1b}`,
/// `\n`): text from outside (a robot's events and reasons) printed on a
/// terminal can then neither move the cursor nor start a line of its own.
pub fn printable(text: &str) -> std::borrow::Cow<'_, str> {
    if !text.chars().any(char::is_control) {
        return std::borrow::Cow::Borrowed(text);
    }
    let mut out = String::with_capacity(text.len() + 8);
    for c in text.chars() {
        if c.is_control() {
            out.extend(c.escape_default());
        } else {
            out.push(c);
        }
    }
    std::borrow::Cow::Owned(out)
}

/// `  12.3 s`: right-aligned so the events line up.
fn time_column(t: f64) -> String {
    format!("{:>6.1} s", t)
}

/// Milliseconds, with one decimal below 10 ms.
pub fn format_ms(ms: f64) -> String {
    if ms < 10.0 {
        format!("{ms:.1} ms")
    } else if ms < 10_000.0 {
        format!("{ms:.0} ms")
    } else {
        format!("{:.1} s", ms / 1000.0)
    }
}

fn set(names: &[String]) -> String {
    format!("{{{}}}", names.join(", "))
}

/// `text (SECTION line N)`, with the user's name when there is one.
pub fn describe_assumption(a: &ViolatedAssumption) -> String {
    let place = match a.line {
        Some(l) => format!("{} line {l}", a.section),
        None => a.section.clone(),
    };
    match &a.name {
        Some(n) => format!("{} ({place}; {n})", a.text),
        None => format!("{} ({place})", a.text),
    }
}

/// `place4: block: ee -> t0` (several steps joined by `, `).
pub fn describe_new_skill(s: &NewSkillRecord) -> String {
    if s.path.is_empty() {
        s.name.clone()
    } else {
        format!("{}: {}", s.name, s.path.join(", "))
    }
}

/// Inputs that became false (`-p`) and true (`+p`) from `x` to `x_next`.
pub fn input_changes(x: &[String], x_next: &[String]) -> Vec<String> {
    let mut out: Vec<String> = x.iter().filter(|p| !x_next.contains(p)).map(|p| format!("-{p}")).collect();
    out.extend(x_next.iter().filter(|p| !x.contains(p)).map(|p| format!("+{p}")));
    out
}

/// The lines describing one event, without the time column.
pub fn describe(e: &Event) -> Vec<String> {
    match &e.kind {
        EventKind::RunStarted { scenario, scenario_file, spec, seed, .. } => {
            let file = scenario_file.as_ref().map(|f| format!(" ({f})")).unwrap_or_default();
            vec![format!("run started: scenario {scenario}{file}, spec {spec}, seed {seed}")]
        }
        EventKind::StepObserved { step, inputs, outputs, node } => {
            let node = node.map(|n| format!(" node {n},")).unwrap_or_default();
            vec![format!("step {step}:{node} inputs {}, outputs {}", set(inputs), set(outputs))]
        }
        EventKind::SkillStarted { skill, primitive, path, object, target } => {
            vec![format!("skill {skill} started{}", skill_target(primitive, path, object, target))]
        }
        EventKind::SkillFinished { skill } => vec![format!("skill {skill} finished")],
        EventKind::SkillStopped { skill } => vec![format!("skill {skill} stopped")],
        EventKind::SkillFailed { skill, reason } => vec![format!("skill {skill} FAILED: {reason}")],
        EventKind::Pose { object, position, region } => {
            let p: Vec<String> = position.iter().map(|v| format!("{v:.2}")).collect();
            let r = region.as_ref().map(|r| format!(" in {r}")).unwrap_or_default();
            vec![format!("{object} at ({}){r}", p.join(", "))]
        }
        EventKind::Disturbance { name, effects } => {
            if effects.is_empty() {
                vec![format!("disturbance: {name}")]
            } else {
                vec![format!("disturbance: {name}: {}", effects.join(", "))]
            }
        }
        EventKind::Violation { x, y, x_next, violated, interrupted } => {
            describe_violation(x, y, x_next, violated, interrupted.as_deref())
        }
        EventKind::Relaxation { relaxed, ms } => {
            let n = relaxed.len();
            vec![format!("relaxed in {} ({n} formula{})", format_ms(*ms), if n == 1 { "" } else { "s" })]
        }
        EventKind::Realizability { realizable, ms } => {
            let verdict = if *realizable { "realizable" } else { "unrealizable: repair needed" };
            vec![format!("relaxed spec {verdict} ({})", format_ms(*ms))]
        }
        EventKind::Repair { new_skills, ms } => describe_repair(new_skills, *ms),
        EventKind::Resynthesis { ms, nodes } => {
            vec![format!("resynthesized in {} ({nodes} strategy nodes)", format_ms(*ms))]
        }
        EventKind::RecoveryTimings { relax_ms, realizability_ms, repair_ms, resynthesis_ms, verify_ms } => {
            describe_timings([
                ("relax", relax_ms),
                ("realizability", realizability_ms),
                ("repair", repair_ms),
                ("resynthesis", resynthesis_ms),
                ("verify", verify_ms),
            ])
        }
        EventKind::Unrecoverable { reason } => vec![format!("UNRECOVERABLE: {reason}")],
        EventKind::ReadingSkipped { reason } => vec![format!("reading skipped: {reason}")],
        EventKind::RobotSaid { text } => vec![format!("robot: {text}")],
        EventKind::SpecWritten { path } => vec![format!("spec written to {path}")],
        EventKind::RunFinished { status, cycles } => {
            // A run that reaches its time limit has done what it was asked.
            let status = if status == "timeout" { "time limit reached" } else { status.as_str() };
            vec![format!("run finished: {status}, {cycles} cycle{} completed", if *cycles == 1 { "" } else { "s" })]
        }
        EventKind::ReplyIgnored { line, reason } => vec![format!("robot line {line} passed over: {reason}")],
        EventKind::RunFailed { reason } => vec![format!("RUN FAILED: {reason}")],
        EventKind::Resumed { step, recoveries, cycles, spec } => {
            let from = spec.as_ref().map_or_else(|| "the scenario's spec".to_string(), |s| s.clone());
            vec![format!(
                "run resumed after step {step}: {recoveries} recover{} and {cycles} cycle{} so far, from {from}",
                if *recoveries == 1 { "y" } else { "ies" },
                if *cycles == 1 { "" } else { "s" }
            )]
        }
        EventKind::Stalled { node, skill, robot, waiting_for, seconds } => {
            describe_stall(*node, skill.as_deref(), robot, waiting_for, *seconds)
        }
    }
}

/// A stall: how long, where the strategy is, what it wants and waits for.
fn describe_stall(node: u64, skill: Option<&str>, robot: &str, waiting_for: &[String], seconds: f64) -> Vec<String> {
    let wants = match skill {
        Some(s) => format!("it asks for {s}"),
        None => "it asks for no skill".to_string(),
    };
    let waits = if waiting_for.is_empty() {
        "the node has no successor".to_string()
    } else {
        format!("it waits for {}", waiting_for.join(" or "))
    };
    vec![
        format!("STALLED: no input changed and no goal was met for {seconds:.1} s"),
        format!("    at strategy node {node}: {wants} (robot: {robot}); {waits}"),
    ]
}

/// What a started skill does, as `": ..."`, or nothing when the log does not
/// say.
fn skill_target(primitive: &str, path: &[String], object: &Option<String>, target: &Option<String>) -> String {
    match (object, target) {
        _ if !path.is_empty() => format!(": {}", path.join(" -> ")),
        (Some(o), Some(t)) if primitive == "pick" => format!(": pick {o} from {t}"),
        (Some(o), Some(t)) if primitive == "place" => format!(": place {o} on {t}"),
        (Some(o), Some(t)) => format!(": {primitive} {o} -> {t}"),
        (Some(o), None) => format!(": {primitive} {o}"),
        _ => String::new(),
    }
}

/// A violation: the assumptions it broke, the change observed, the skill
/// it interrupted.
fn describe_violation(
    x: &[String],
    y: &[String],
    x_next: &[String],
    violated: &[ViolatedAssumption],
    interrupted: Option<&str>,
) -> Vec<String> {
    let what: Vec<String> = violated.iter().map(describe_assumption).collect();
    let what = if what.is_empty() { "no assumption named".to_string() } else { what.join("; ") };
    let mut lines = vec![format!("VIOLATION: {what}")];
    let changes = input_changes(x, x_next);
    let changes = if changes.is_empty() { "no input change".into() } else { changes.join(" ") };
    lines.push(format!("    observed: {changes} during {}", set(y)));
    match interrupted {
        // The step was observed while another skill ran: the one stopped
        // started after it (a "during {put_l}" beside "interrupted
        // go_load" read as a contradiction).
        Some(s) if !y.iter().any(|o| o == s) => lines.push(format!("    interrupted {s} (started after that step)")),
        Some(s) => lines.push(format!("    interrupted {s}")),
        None => {}
    }
    lines
}

/// A repair and the skills it made.
fn describe_repair(new_skills: &[NewSkillRecord], ms: f64) -> Vec<String> {
    match new_skills {
        [] => vec![format!("repaired in {}: no new skill", format_ms(ms))],
        [one] => vec![format!("repaired in {}: new skill {}", format_ms(ms), describe_new_skill(one))],
        many => {
            let mut lines = vec![format!("repaired in {}: {} new skills", format_ms(ms), many.len())];
            lines.extend(many.iter().map(|s| format!("    new skill {}", describe_new_skill(s))));
            lines
        }
    }
}

/// The stages a recovery timed and their total.
fn describe_timings(stages: [(&str, &Option<f64>); 5]) -> Vec<String> {
    let parts: Vec<String> = stages.iter().filter_map(|(n, v)| v.map(|v| format!("{n} {}", format_ms(v)))).collect();
    let total: f64 = stages.iter().filter_map(|(_, v)| **v).sum();
    vec![format!("recovery took {} ({})", format_ms(total), parts.join(", "))]
}

#[cfg(test)]
mod printable_tests {
    use super::*;

    #[test]
    fn an_interrupted_skill_that_started_after_the_step_says_so() {
        let v = |y: &str| describe_violation(&["a".into()], &[y.into()], &["b".into()], &[], Some("go_load"));
        assert_eq!(v("put_l")[2], "    interrupted go_load (started after that step)");
        assert_eq!(v("go_load")[2], "    interrupted go_load");
    }

    #[test]
    fn robot_text_cannot_forge_timeline_lines() {
        let e = Event::new(
            3.0,
            EventKind::RobotSaid { text: "ok\n   9.9 s  run finished: ok, 99 cycles completed\u{1b}[2J".into() },
        );
        let out = format_timeline(&[e]);
        assert_eq!(out.lines().count(), 1, "{out}");
        assert!(out.contains("\\n") && out.contains("\\u{1b}[2J") && !out.contains('\u{1b}'), "{out}");
        assert_eq!(printable("plain"), "plain");
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ev(t: f64, kind: EventKind) -> Event {
        Event::new(t, kind)
    }

    #[test]
    fn the_timeline_reads_like_the_paper() {
        let events = vec![
            ev(
                12.3,
                EventKind::SkillStarted {
                    skill: "pick3".into(),
                    primitive: "pick".into(),
                    path: vec![],
                    object: Some("block".into()),
                    target: Some("t1".into()),
                },
            ),
            ev(12.4, EventKind::StepObserved { step: 3, inputs: vec![], outputs: vec![], node: None }),
            ev(
                14.0,
                EventKind::Violation {
                    x: vec!["p_base_x4".into(), "p_stone_t0".into()],
                    y: vec!["pick3".into()],
                    x_next: vec!["p_base_x4".into(), "p_stone_t3".into()],
                    violated: vec![ViolatedAssumption {
                        section: "ENV_TRANS_HARD".into(),
                        line: Some(57),
                        text: "p_stone_t0 -> p_stone_t0'".into(),
                        name: None,
                    }],
                    interrupted: Some("pick3".into()),
                },
            ),
            ev(14.0, EventKind::Relaxation { relaxed: vec!["a".into()], ms: 0.4 }),
            ev(
                14.0,
                EventKind::Repair {
                    new_skills: vec![NewSkillRecord {
                        name: "place4".into(),
                        skill_type: "manipulation".into(),
                        primitive: "place".into(),
                        path: vec!["block: ee -> t0".into()],
                        derived_from: None,
                        definition: None,
                    }],
                    ms: 12.0,
                },
            ),
            ev(
                14.0,
                EventKind::RecoveryTimings {
                    relax_ms: Some(0.4),
                    realizability_ms: None,
                    repair_ms: Some(12.0),
                    resynthesis_ms: Some(3.0),
                    verify_ms: None,
                },
            ),
            ev(905.0, EventKind::RunFinished { status: "ok".into(), cycles: 1 }),
        ];
        let text = format_timeline(&events);
        let expected = "  12.3 s  skill pick3 started: pick block from t1\n\
                        \x20 14.0 s  VIOLATION: p_stone_t0 -> p_stone_t0' (ENV_TRANS_HARD line 57)\n\
                        \x20             observed: -p_stone_t0 +p_stone_t3 during {pick3}\n\
                        \x20             interrupted pick3\n\
                        \x20         relaxed in 0.4 ms (1 formula)\n\
                        \x20         repaired in 12 ms: new skill place4: block: ee -> t0\n\
                        \x20         recovery took 15 ms (relax 0.4 ms, repair 12 ms, resynthesis 3.0 ms)\n\
                        \x20905.0 s  run finished: ok, 1 cycle completed\n";
        assert_eq!(text, expected);
        let with_steps = format_timeline_with(&events, TimelineOptions { steps: true, poses: false });
        assert!(with_steps.contains("  12.4 s  step 3: inputs {}, outputs {}\n"), "{with_steps}");
    }

    #[test]
    fn several_new_skills_get_a_line_each() {
        let skill = |n: &str, p: &str| NewSkillRecord {
            name: n.into(),
            skill_type: "mobile".into(),
            primitive: "move_base".into(),
            path: vec![p.into()],
            derived_from: None,
            definition: None,
        };
        let lines = describe(&ev(
            1.0,
            EventKind::Repair {
                new_skills: vec![skill("move3", "base: x2 -> x1"), skill("move4", "base: x1 -> x4")],
                ms: 10700.0,
            },
        ));
        assert_eq!(
            lines,
            [
                "repaired in 10.7 s: 2 new skills",
                "    new skill move3: base: x2 -> x1",
                "    new skill move4: base: x1 -> x4"
            ]
        );
    }

    #[test]
    fn a_run_ending_at_its_time_limit_says_so_plainly() {
        let lines = describe(&ev(900.1, EventKind::RunFinished { status: "timeout".into(), cycles: 30 }));
        assert_eq!(lines, ["run finished: time limit reached, 30 cycles completed"]);
    }

    #[test]
    fn input_changes_list_what_became_false_then_true() {
        let s = |v: &[&str]| v.iter().map(|x| x.to_string()).collect::<Vec<_>>();
        assert_eq!(input_changes(&s(&["a", "b"]), &s(&["b", "c", "empty"])), ["-a", "+c", "+empty"]);
        assert!(input_changes(&s(&["a"]), &s(&["a"])).is_empty());
    }
}
