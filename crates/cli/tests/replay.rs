//! `mend replay` end to end on the logs in `tests/data/run/`.

mod common;

use common::{arg, mend_at_root, mend_in, stderr, stdout, tmp};
use mend_test_support::{data, example};

#[test]
fn replay_prints_the_timeline_and_rebuilds_the_report() {
    let report = tmp("factory.html");
    // From the repository root the scenario recorded in the log is found.
    let o = mend_at_root(&["replay", "tests/data/run/factory.jsonl", "--report", arg(&report)]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let text = stdout(&o);
    assert!(text.starts_with("   0.0 s  run started: scenario factory"), "{text}");
    assert!(text.contains("   3.2 s  skill pick3 started: pick block from t1\n"), "{text}");
    assert!(text.contains("   3.3 s  VIOLATION: p_stone_t0 -> p_stone_t0' (ENV_TRANS_HARD line 57;"), "{text}");
    assert!(text.contains("          repaired in 160 ms: new skill place4: block: ee -> t0\n"), "{text}");
    assert!(text.contains("              new skill move5: base: x4 -> x1 -> x0\n"), "{text}");
    assert!(text.ends_with("  40.0 s  run finished: ok, 1 cycle completed\n"), "{text}");
    assert_eq!(text.matches("VIOLATION").count(), 3);
    assert!(!text.contains("step 1:"), "steps only with --verbose");
    assert!(stderr(&o).contains(&format!("wrote {}", report.display())), "{}", stderr(&o));
    let html = std::fs::read_to_string(&report).unwrap();
    assert!(html.starts_with("<!DOCTYPE html>"));
    assert!(html.contains(r#"<svg class="workspace""#) && html.contains(r#"<svg class="timeline""#));
    assert!(html.contains(r#"<table class="recoveries">"#));

    let o = mend_at_root(&["replay", "tests/data/run/factory.jsonl", "--verbose"]);
    assert!(stdout(&o).contains("   0.1 s  step 1: node 0, inputs {p_base_x4,"), "{}", stdout(&o));
    assert!(stdout(&o).contains("   0.1 s  base at (-0.95, -0.05) in x4\n"), "{}", stdout(&o));
}

#[test]
fn the_scenario_can_be_named_and_must_be_found() {
    let elsewhere = std::env::temp_dir();
    let log = data("run/factory.jsonl");
    // Elsewhere the recorded relative path does not resolve...
    let report = tmp("named.html");
    let o = mend_in(&elsewhere, &["replay", arg(&log), "--report", arg(&report)]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("cannot load the scenario examples/factory.toml"), "{}", stderr(&o));
    assert!(!report.exists());
    // ...so it is named.
    let scenario = example("factory.toml");
    let o = mend_in(&elsewhere, &["replay", arg(&log), "--scenario", arg(&scenario), "--report", arg(&report)]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(std::fs::read_to_string(&report).unwrap().contains("mend run: factory"));
    // Without --report no scenario is needed.
    let o = mend_in(&elsewhere, &["replay", arg(&log)]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
}

#[test]
fn a_truncated_log_replays_with_a_warning() {
    let o = mend_at_root(&["replay", "tests/data/run/truncated.jsonl"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("warning: tests/data/run/truncated.jsonl:11: the last line is incomplete"),
        "{}",
        stderr(&o)
    );
    assert!(stdout(&o).contains("repaired in 160 ms"), "{}", stdout(&o));
    assert!(!stdout(&o).contains("resynthesized"), "the cut event is left out");
}

#[test]
fn a_damaged_log_replays_what_comes_before_the_damage_and_names_the_line() {
    let o = mend_at_root(&["replay", "tests/data/run/malformed.jsonl"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("tests/data/run/malformed.jsonl:4: not an event"), "{}", stderr(&o));
    assert!(stdout(&o).contains("run started"), "the events before the damage: {}", stdout(&o));
    assert!(!stdout(&o).contains("skill pick3 started"), "nothing after it: {}", stdout(&o));
    let o = mend_at_root(&["replay", "tests/data/run/no-such.jsonl"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("no-such.jsonl"), "{}", stderr(&o));
}

#[test]
fn an_empty_log_is_an_error() {
    let dir = common::temp_dir("replay-empty");
    let log = dir.join("empty.jsonl");
    std::fs::write(&log, "").unwrap();
    let o = mend_at_root(&["replay", log.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("the log holds no events"), "{}", stderr(&o));
    let _ = std::fs::remove_dir_all(&dir);
}
