//! `mend replay` end to end on the logs in `tests/data/run/`.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn repo(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..").join(rel)
}

fn mend_in(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_mend"))
        .args(args)
        .current_dir(dir)
        .env("NO_COLOR", "1")
        .output()
        .expect("mend runs")
}

fn err(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn out(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn tmp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("mend-replay-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

fn p(path: &Path) -> &str {
    path.to_str().unwrap()
}

#[test]
fn replay_prints_the_timeline_and_rebuilds_the_report() {
    let report = tmp("factory.html");
    // From the repository root the scenario recorded in the log is found.
    let o = mend_in(&repo(""), &["replay", "tests/data/run/factory.jsonl", "--report", p(&report)]);
    assert_eq!(o.status.code(), Some(0), "{}", err(&o));
    let text = out(&o);
    assert!(text.starts_with("   0.0 s  run started: scenario factory"), "{text}");
    assert!(text.contains("   3.2 s  skill pick3 started: pick block from t1\n"), "{text}");
    assert!(text.contains("   3.3 s  VIOLATION: p_stone_t0 -> p_stone_t0' (ENV_TRANS_HARD line 57;"), "{text}");
    assert!(text.contains("          repaired in 160 ms: new skill place4: block: ee -> t0\n"), "{text}");
    assert!(text.contains("              new skill move5: base: x4 -> x1 -> x0\n"), "{text}");
    assert!(text.ends_with("  40.0 s  run finished: ok, 1 cycle completed\n"), "{text}");
    assert_eq!(text.matches("VIOLATION").count(), 3);
    assert!(!text.contains("step 1:"), "steps only with --verbose");
    assert!(err(&o).contains(&format!("wrote {}", report.display())), "{}", err(&o));
    let html = std::fs::read_to_string(&report).unwrap();
    assert!(html.starts_with("<!DOCTYPE html>"));
    assert!(html.contains(r#"<svg class="workspace""#) && html.contains(r#"<svg class="timeline""#));
    assert!(html.contains(r#"<table class="recoveries">"#));

    let o = mend_in(&repo(""), &["replay", "tests/data/run/factory.jsonl", "--verbose"]);
    assert!(out(&o).contains("   0.1 s  step 1: node 0, inputs {p_base_x4,"), "{}", out(&o));
    assert!(out(&o).contains("   0.1 s  base at (-0.95, -0.05) in x4\n"), "{}", out(&o));
}

#[test]
fn the_scenario_can_be_named_and_must_be_found() {
    let elsewhere = std::env::temp_dir();
    let log = repo("tests/data/run/factory.jsonl");
    // Elsewhere the recorded relative path does not resolve...
    let report = tmp("named.html");
    let o = mend_in(&elsewhere, &["replay", p(&log), "--report", p(&report)]);
    assert_eq!(o.status.code(), Some(1));
    assert!(err(&o).contains("cannot load the scenario examples/factory.toml"), "{}", err(&o));
    assert!(!report.exists());
    // ...so it is named.
    let scenario = repo("examples/factory.toml");
    let o = mend_in(&elsewhere, &["replay", p(&log), "--scenario", p(&scenario), "--report", p(&report)]);
    assert_eq!(o.status.code(), Some(0), "{}", err(&o));
    assert!(std::fs::read_to_string(&report).unwrap().contains("mend run: factory"));
    // Without --report no scenario is needed.
    let o = mend_in(&elsewhere, &["replay", p(&log)]);
    assert_eq!(o.status.code(), Some(0), "{}", err(&o));
}

#[test]
fn a_truncated_log_replays_with_a_warning() {
    let o = mend_in(&repo(""), &["replay", "tests/data/run/truncated.jsonl"]);
    assert_eq!(o.status.code(), Some(0), "{}", err(&o));
    assert!(err(&o).contains("warning: tests/data/run/truncated.jsonl:11: the last line is incomplete"), "{}", err(&o));
    assert!(out(&o).contains("repaired in 160 ms"), "{}", out(&o));
    assert!(!out(&o).contains("resynthesized"), "the cut event is left out");
}

#[test]
fn a_malformed_log_is_an_error_naming_the_line() {
    let o = mend_in(&repo(""), &["replay", "tests/data/run/malformed.jsonl"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(err(&o).contains("tests/data/run/malformed.jsonl:4: "), "{}", err(&o));
    assert!(out(&o).is_empty(), "nothing printed from a broken log: {}", out(&o));
    let o = mend_in(&repo(""), &["replay", "tests/data/run/no-such.jsonl"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(err(&o).contains("no-such.jsonl"), "{}", err(&o));
}
