//! End-to-end runs of the `mend` binary.

mod common;

use common::{mend, stderr, stdout, temp_dir, tmp};
use mend_test_support::data;

const FIXTURE: &str = "fixtures/env_repair/three_violations/spec.structuredslugsplus";

#[test]
fn check_prints_the_fixture_summary() {
    let o = mend(&["check", data(FIXTURE).to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = stdout(&o);
    assert!(out.contains("inputs: 29\n"), "{out}");
    assert!(out.contains("outputs: 8\n"), "{out}");
    assert!(out.contains("[ENV_TRANS_HARD]      167"), "{out}");
    assert!(out.contains("[SYS_LIVENESS]        2"), "{out}");
}

#[test]
fn convert_to_slugsin_and_back() {
    let dir = temp_dir("convert");
    let out = dir.join("fixture.slugsin");
    let o = mend(&["convert", data(FIXTURE).to_str().unwrap(), "--to", "slugsin", "-o", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let o = mend(&["check", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let summary = stdout(&o);
    assert!(summary.contains("inputs: 29\n") && summary.contains("[ENV_TRANS]           177"), "{summary}");
    // Integers survive a structuredslugs -> slugsin -> structuredslugs trip.
    let src = data("benchmarks/slugs-examples/water_reservoir.structuredslugs");
    let s = mend(&["convert", src.to_str().unwrap(), "--to", "slugsin", "-o", out.to_str().unwrap()]);
    assert!(s.status.success(), "{}", stderr(&s));
    let back = mend(&["convert", out.to_str().unwrap(), "--to", "structuredslugs"]);
    assert!(back.status.success(), "{}", stderr(&back));
    let text = stdout(&back);
    assert!(text.contains("...") && text.starts_with("[INPUT]"), "{text}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn parse_errors_name_file_line_and_column_and_exit_1() {
    let dir = temp_dir("err");
    let bad = dir.join("bad.structuredslugs");
    std::fs::write(&bad, "[INPUT]\na\n[ENV_INIT]\na'\n").unwrap();
    let o = mend(&["check", bad.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1));
    let err = stderr(&o);
    assert!(err.contains("bad.structuredslugs:4:1:"), "{err}");
    assert!(err.contains("not allowed in [ENV_INIT]"), "{err}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn unreadable_and_unknown_files_are_clear_errors() {
    let o = mend(&["check", "/nonexistent/spec.slugsin"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("cannot read /nonexistent/spec.slugsin"), "{}", stderr(&o));
    let o = mend(&["check", "/etc/hostname"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("--format"), "{}", stderr(&o));
}

#[test]
fn format_override() {
    let o = mend(&["check", data(FIXTURE).to_str().unwrap(), "--format", "slugsin"]);
    assert_eq!(o.status.code(), Some(1), "a structured file read as slugsin must fail");
    let o = mend(&["check", data(FIXTURE).to_str().unwrap(), "--format", "structuredslugsplus"]);
    assert!(o.status.success());
}

#[test]
fn plus_holds_integers() {
    let src = data("benchmarks/slugs-examples/water_reservoir.structuredslugs");
    let o = mend(&["convert", src.to_str().unwrap(), "--to", "structuredslugsplus"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = tmp("water_reservoir.structuredslugsplus");
    std::fs::write(&out, &o.stdout).unwrap();
    let o = mend(&["check", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    std::fs::remove_file(&out).ok();
}

/// Durations on the command line are finite and above 0 (`--timeout inf`
/// panicked, `nan` meant 0, a NaN `--until-time` never ended).
#[test]
fn durations_on_the_command_line_are_checked() {
    for (args, flag) in [
        (vec!["bench", "--timeout", "inf", "."], "--timeout"),
        (vec!["bench", "--timeout", "nan", "."], "--timeout"),
        (vec!["bench", "scale", "--timeout=-1"], "--timeout"),
        (vec!["run", "x.toml", "--until-time", "nan"], "--until-time"),
        (vec!["run", "x.toml", "--until-time=-3"], "--until-time"),
    ] {
        let o = mend(&args);
        assert_eq!(o.status.code(), Some(64), "{args:?}: {}", stderr(&o));
        assert!(stderr(&o).contains(flag) && stderr(&o).contains("expected seconds above 0"), "{}", stderr(&o));
    }
}
