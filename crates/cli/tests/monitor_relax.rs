//! End-to-end runs of `mend monitor` and `mend relax`.

mod common;

use common::{arg, mend, stderr, stdout, temp_dir};
use mend_test_support::data;

const EXAMPLE1: &str = "recover/example1.structuredslugsplus";
const VIOLATION: &str = "recover/example1_violation.json";

#[test]
fn monitor_names_the_violated_assumption_and_its_line() {
    let o = mend(&["monitor", arg(&data(EXAMPLE1)), "--triplet", arg(&data(VIOLATION))]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = stdout(&o);
    assert!(out.contains("violated: 1\n  [ENV_TRANS_HARD] line 42: p_obs_wlkwy -> p_obs_wlkwy'\n"), "{out}");
    assert!(out.contains("the hard assumptions only"), "{out}");
    let o = mend(&["monitor", arg(&data(EXAMPLE1)), "--triplet", arg(&data(VIOLATION)), "--skill-finished"]);
    let out = stdout(&o);
    assert!(out.contains("violated: 2\n  [ENV_TRANS] line 35: move1 & p_robot_assm"), "{out}");
}

#[test]
fn relax_writes_a_spec_that_admits_the_step() {
    let dir = temp_dir("relax");
    let out = dir.join("relaxed.structuredslugsplus");
    let o = mend(&["relax", arg(&data(EXAMPLE1)), "--triplet", arg(&data(VIOLATION)), "-o", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("relaxed [ENV_TRANS_HARD] line 42 (Formula 2): p_obs_wlkwy -> p_obs_wlkwy'"));
    let text = std::fs::read_to_string(&out).unwrap();
    assert!(text.contains("(p_obs_wlkwy -> p_obs_wlkwy') | p_robot_assm & !p_robot_aisle"), "{text}");
    let o = mend(&["monitor", out.to_str().unwrap(), "--triplet", arg(&data(VIOLATION))]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stdout(&o).contains("violated: none"), "{}", stdout(&o));
    let o = mend(&["synth", out.to_str().unwrap(), "--cooperativeGR1Strategy"]);
    assert!(stderr(&o).contains("unrealizable"), "{}", stderr(&o));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn monitor_follows_a_strategy() {
    let dir = temp_dir("strategy");
    let strategy = dir.join("s.json");
    let o = mend(&[
        "synth",
        arg(&data(EXAMPLE1)),
        "--cooperativeGR1Strategy",
        "--explicitStrategy",
        "--jsonOutput",
        strategy.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    // Node 1 runs move1 in assm (Slugs' numbering is deterministic).
    let (spec, violation) = (data(EXAMPLE1), data(VIOLATION));
    let args = ["monitor", arg(&spec), "--triplet", arg(&violation), "--strategy", strategy.to_str().unwrap()];
    let o = mend(&[&args[..], &["--node", "1"]].concat());
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stdout(&o).contains("X' leaves the strategy (node 1 has no successor for it)"), "{}", stdout(&o));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn bad_triplets_are_errors() {
    let dir = temp_dir("bad");
    let t = dir.join("t.json");
    std::fs::write(&t, r#"{"x": ["p_robot_nowhere"], "y": [], "x_next": []}"#).unwrap();
    let o = mend(&["monitor", arg(&data(EXAMPLE1)), "--triplet", t.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("`p_robot_nowhere` in \"x\" is not declared in the spec"), "{}", stderr(&o));
    std::fs::remove_dir_all(&dir).ok();
}
