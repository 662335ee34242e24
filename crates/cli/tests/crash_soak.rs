//! The crash soak of issue 15: the paper's factory run is crashed at points
//! spread evenly over its log (by line count) and at the points between the
//! events of each recovery, resumed, and must end as the uninterrupted run
//! does: the same violations, the same new skills, the same cycle count,
//! and no skill name defined twice.
//!
//! The crash is real: `MEND_ABORT_AFTER_LINES=N` makes `mend run` abort
//! (SIGABRT, no destructors, nothing more written) right after the log's
//! N-th line, which lands between any two events, as `kill -9` there would.
//! `MEND_SOAK_POINTS` sets how many evenly spread points are tried (30 by
//! default).

mod common;

use common::{arg, command, temp_dir};
use mend_run::{Event, EventKind};
use mend_test_support::repo;
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

/// A violation as the soak compares it: the step (x, y, x') and the
/// assumptions it broke.
type Violation = (Vec<String>, Vec<String>, Vec<String>, Vec<String>);

/// What two runs must agree on.
#[derive(Debug, PartialEq)]
struct Outcome {
    /// Each violation that set off a recovery the run counts: the step and
    /// the assumptions it broke.
    violations: Vec<Violation>,
    /// Each new skill with its transitions, in order.
    skills: Vec<(String, Vec<String>)>,
    cycles: Option<u64>,
    status: Option<String>,
}

/// The outcome a log records. A recovery cut off by the crash is done again
/// after `resumed`, which says how many of the violations before it count.
fn outcome(events: &[Event]) -> Outcome {
    let mut o = Outcome { violations: Vec::new(), skills: Vec::new(), cycles: None, status: None };
    for e in events {
        match &e.kind {
            EventKind::Violation { x, y, x_next, violated, .. } => o.violations.push((
                x.clone(),
                y.clone(),
                x_next.clone(),
                violated.iter().map(|v| v.text.clone()).collect(),
            )),
            EventKind::Resumed { recoveries, .. } => o.violations.truncate(*recoveries),
            EventKind::Repair { new_skills, .. } => {
                o.skills.extend(new_skills.iter().map(|s| (s.name.clone(), s.path.clone())))
            }
            EventKind::RunFinished { status, cycles } => {
                o.cycles = Some(*cycles);
                o.status = Some(status.clone());
            }
            _ => {}
        }
    }
    o
}

fn factory() -> PathBuf {
    repo("examples/factory.toml")
}

/// `mend run factory --log LOG` from the repository root, crashed after
/// the log's `abort_after`-th line if given.
fn run_factory(log: &Path, abort_after: Option<usize>) -> std::process::Output {
    let mut cmd = command();
    cmd.args(["run", arg(&factory()), "--log", arg(log)]).current_dir(repo(""));
    if let Some(n) = abort_after {
        cmd.env("MEND_ABORT_AFTER_LINES", n.to_string());
    }
    cmd.output().expect("mend runs")
}

fn events(log: &Path) -> Vec<Event> {
    let contents = mend_run::read_log(log).unwrap();
    assert!(contents.damaged.is_none(), "{}: {:?}", log.display(), contents.damaged);
    contents.events
}

/// Crashes the run after line `n`, resumes it from another folder than the
/// one it was started from (the log's paths resolve against the log's
/// folder), and returns the whole log's outcome.
fn crash_and_resume(dir: &Path, n: usize) -> Outcome {
    let log = dir.join(format!("cut{n}/factory.jsonl"));
    std::fs::create_dir_all(log.parent().unwrap()).unwrap();
    let crashed = run_factory(&log, Some(n));
    assert!(!crashed.status.success(), "the run after line {n} was to crash");
    let lines = std::fs::read_to_string(&log).unwrap().lines().count();
    assert_eq!(lines, n, "the crash comes right after line {n}");
    let o = command().args(["run", "--resume", "factory.jsonl"]).current_dir(log.parent().unwrap()).output().unwrap();
    assert!(
        o.status.success(),
        "resuming after line {n}: {}\n{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
    let events = events(&log);
    let resumed = events.iter().filter(|e| matches!(e.kind, EventKind::Resumed { .. })).count();
    assert_eq!(resumed, 1, "after line {n}: one resumed event");
    let got = outcome(&events);
    let names: Vec<&String> = got.skills.iter().map(|(name, _)| name).collect();
    let unique: BTreeSet<&String> = names.iter().copied().collect();
    assert_eq!(unique.len(), names.len(), "after line {n}: a skill name defined twice: {names:?}");
    got
}

/// The soak's points: `count` spread evenly over the log's lines; the lines
/// of each recovery from its violation to its commit, where a cut must not
/// lose or repeat what the recovery made; and just before the first firing
/// of each disturbance, where the world has moved on and the log has not.
fn points(events: &[Event], count: usize) -> BTreeSet<usize> {
    let total = events.len();
    let mut out: BTreeSet<usize> = (1..=count).map(|i| (i * total / (count + 1)).max(1)).collect();
    let mut disturbances = BTreeSet::new();
    for (i, e) in events.iter().enumerate() {
        // Line i + 1 is this event: cut just before and just after it.
        match &e.kind {
            EventKind::Violation { .. } | EventKind::SpecWritten { .. } | EventKind::Repair { .. } => {
                out.extend([i, i + 1])
            }
            EventKind::Disturbance { name, .. } if disturbances.insert(name.clone()) => {
                out.insert(i);
            }
            _ => {}
        }
    }
    out.retain(|&n| n >= 1 && n < total);
    out
}

#[test]
fn a_factory_run_crashed_anywhere_resumes_to_the_same_end() {
    let count = std::env::var("MEND_SOAK_POINTS").ok().and_then(|v| v.parse().ok()).unwrap_or(30);
    let dir = temp_dir("crash-soak");
    let full_log = dir.join("full.jsonl");
    let full = run_factory(&full_log, None);
    assert!(full.status.success(), "{}", String::from_utf8_lossy(&full.stderr));
    let full_events = events(&full_log);
    let expected = outcome(&full_events);
    assert_eq!(expected.violations.len(), 3, "the paper's three violations: {expected:?}");
    assert_eq!(expected.status.as_deref(), Some("timeout"));
    let points = points(&full_events, count);
    let started = std::time::Instant::now();
    // A few at a time: each point is a run and its resumption.
    let threads = std::thread::available_parallelism().map_or(2, |n| n.get().clamp(1, 4));
    let points: Vec<usize> = points.into_iter().collect();
    std::thread::scope(|s| {
        for share in points.chunks(points.len().div_ceil(threads).max(1)) {
            let (dir, expected) = (&dir, &expected);
            s.spawn(move || {
                for &n in share {
                    assert_eq!(&crash_and_resume(dir, n), expected, "the run crashed after line {n}");
                }
            });
        }
    });
    eprintln!(
        "crash soak: {} points ({count} spread over {} lines, the rest around the recoveries and disturbances) in \
         {:.1} s on {threads} threads",
        points.len(),
        full_events.len(),
        started.elapsed().as_secs_f64()
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_run_crashed_before_its_first_recovery_resumes_from_the_scenario() {
    let dir = temp_dir("crash-early");
    let log = dir.join("early.jsonl");
    // Cut after the stone was moved (line 8, its pose line 9) and before
    // the violation it makes is judged.
    let o = run_factory(&log, Some(9));
    assert!(!o.status.success());
    let text = std::fs::read_to_string(&log).unwrap();
    assert!(text.lines().last().unwrap().contains("\"object\":\"stone\""), "{text}");
    let o = command().args(["run", "--resume", arg(&log), "--cycles", "1"]).output().unwrap();
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{out}\n{}", String::from_utf8_lossy(&o.stderr));
    assert!(
        out.contains("run resumed after step 2: 0 recoveries and 0 cycles so far, from the scenario's spec"),
        "{out}"
    );
    // The world is the logged one: the stone is in t3 and is not moved again.
    assert!(out.contains("VIOLATION: p_stone_t0 -> p_stone_t0'"), "{out}");
    assert!(!out.contains("the stone is moved"), "{out}");
    assert!(out.contains("new skill place4: block: ee -> t0"), "{out}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn resuming_with_another_scenario_says_that_it_does_not_match_the_log() {
    let dir = temp_dir("crash-mismatch");
    let log = dir.join("m.jsonl");
    let o = run_factory(&log, Some(40));
    assert!(!o.status.success());
    let o = command()
        .args(["run", arg(&repo("examples/example1.toml")), "--resume", arg(&log)])
        .env("NO_COLOR", "1")
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(1));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("the scenario does not match the log"), "{err}");
    assert!(err.contains("`factory`") && err.contains("example1.toml"), "both are named: {err}");
    assert!(!err.contains("unrealizable"), "{err}");
    // The same scenario under another name, edited: the digest tells.
    let edited = dir.join("factory.toml");
    let text = std::fs::read_to_string(factory()).unwrap().replace("max_time = 900.0", "max_time = 901.0");
    std::fs::write(&edited, text).unwrap();
    let o = command().args(["run", arg(&edited), "--resume", arg(&log)]).output().unwrap();
    assert!(String::from_utf8_lossy(&o.stderr).contains("the scenario does not match the log"));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_resumed_run_crashed_again_resumes_to_the_same_end() {
    let dir = temp_dir("crash-twice");
    let full_log = dir.join("full.jsonl");
    assert!(run_factory(&full_log, None).status.success());
    let expected = outcome(&events(&full_log));
    let log = dir.join("twice.jsonl");
    // Cut between the first recovery's spec_written and its repair, then
    // again after the second recovery, then run to the end.
    let first = run_factory(&log, Some(13));
    assert!(!first.status.success());
    for abort in [Some(60), None] {
        let mut cmd = command();
        cmd.args(["run", "--resume", arg(&log)]);
        if let Some(n) = abort {
            cmd.env("MEND_ABORT_AFTER_LINES", n.to_string());
        }
        let o = cmd.output().unwrap();
        assert_eq!(o.status.success(), abort.is_none(), "{}", String::from_utf8_lossy(&o.stderr));
    }
    let events = events(&log);
    assert_eq!(events.iter().filter(|e| matches!(e.kind, EventKind::Resumed { .. })).count(), 2);
    assert_eq!(outcome(&events), expected);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_run_that_ended_on_an_error_resumes_to_the_same_end() {
    let dir = temp_dir("crash-error");
    let full_log = dir.join("full.jsonl");
    assert!(run_factory(&full_log, None).status.success());
    let expected = outcome(&events(&full_log));
    // The log of a run whose robot went away at line 500: it ends, as
    // every failed run's log does, with run_failed and run_finished(error).
    let log = dir.join("error.jsonl");
    assert!(!run_factory(&log, Some(500)).status.success());
    let t = events(&log).last().unwrap().t;
    let mut text = std::fs::read_to_string(&log).unwrap();
    for kind in [
        EventKind::RunFailed { reason: "the robot: the robot closed the connection".into() },
        EventKind::RunFinished { status: "error".into(), cycles: 0 },
    ] {
        text += &(serde_json::to_string(&Event::new(t, kind)).unwrap() + "\n");
    }
    std::fs::write(&log, text).unwrap();
    let o = command().args(["run", "--resume", arg(&log)]).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(outcome(&events(&log)), expected);
    let _ = std::fs::remove_dir_all(&dir);
}
