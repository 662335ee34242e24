//! `mend repair` end to end.

mod common;

use common::{command, temp_dir};
use mend_test_support::data;

#[test]
fn repair_prints_the_skill_and_writes_a_realizable_spec() {
    let dir = temp_dir("repair");
    let out = dir.join("repaired.structuredslugsplus");
    let r = command()
        .arg("repair")
        .arg(data("repair/example1/example1.structuredslugsplus"))
        .arg("-o")
        .arg(&out)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&r.stdout);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    assert!(stdout.contains("robot: assm -> wlkwy") && stdout.contains("robot: wlkwy -> load"), "{stdout}");
    let s = command().args(["synth", "--cooperativeGR1Strategy"]).arg(&out).output().unwrap();
    assert!(String::from_utf8_lossy(&s.stderr).contains("Specification is realizable"));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn feasible_transitions_file_restricts_the_moves() {
    let dir = temp_dir("feasible");
    let moves = dir.join("moves.txt");
    // Only the walkway route exists; without it there is no repair.
    std::fs::write(&moves, "# feasible\nrobot: assm -> wlkwy\nrobot: wlkwy -> load\n").unwrap();
    let ok = command()
        .arg("repair")
        .arg(data("repair/example1/example1.structuredslugsplus"))
        .arg("--feasible-transitions")
        .arg(&moves)
        .arg("--json")
        .output()
        .unwrap();
    assert!(ok.status.success(), "{}", String::from_utf8_lossy(&ok.stderr));
    let v: serde_json::Value = serde_json::from_slice(&ok.stdout).unwrap();
    assert_eq!(v.as_array().map(Vec::len), Some(1));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn unrecoverable_exits_with_2_and_says_why() {
    let r = command()
        .arg("repair")
        .arg(data("repair/example1/example1_robot_in_aisle.structuredslugsplus"))
        .output()
        .unwrap();
    assert_eq!(r.status.code(), Some(2));
    let err = String::from_utf8_lossy(&r.stderr);
    assert!(err.contains("unrecoverable") && err.contains("p_robot_aisle & p_obs_aisle"), "{err}");
}
