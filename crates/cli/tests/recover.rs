//! `mend recover` end to end.

mod common;

use common::{command, tmp};
use mend_test_support::{example, repo};

#[test]
fn recover_prints_the_stages_and_writes_spec_and_strategy() {
    let spec_out = tmp("recovered.structuredslugsplus");
    let strat_out = tmp("recovered.json");
    let r = command()
        .arg("recover")
        .arg(repo("tests/data/recover/example1.structuredslugsplus"))
        .arg("--triplet")
        .arg(repo("tests/data/recover/example1_violation.json"))
        .arg("--feasible-transitions")
        .arg(repo("tests/data/repair/example1/feasible_transitions.txt"))
        .arg("-o")
        .arg(&spec_out)
        .arg("--strategy-out")
        .arg(&strat_out)
        .arg("--timings")
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&r.stdout);
    assert!(r.status.success(), "{stdout}\n{}", String::from_utf8_lossy(&r.stderr));
    assert!(stdout.contains("violated: p_obs_wlkwy -> p_obs_wlkwy'"), "{stdout}");
    assert!(stdout.contains("relaxed in"), "{stdout}");
    assert!(stdout.contains("repaired in") && stdout.contains("assm -> wlkwy; robot: wlkwy -> load"), "{stdout}");
    assert!(stdout.contains("resynthesized in") && stdout.contains("timings:"), "{stdout}");
    // The written strategy wins the written spec.
    let v = command().arg("verify").arg(&spec_out).arg(&strat_out).output().unwrap();
    assert!(v.status.success(), "{}", String::from_utf8_lossy(&v.stderr));
}

#[test]
fn recover_exits_2_when_unrecoverable() {
    let spec = tmp("factory.structuredslugsplus");
    let c = command().arg("compile").arg(example("factory.toml")).arg("-o").arg(&spec).output().unwrap();
    assert!(c.status.success(), "{}", String::from_utf8_lossy(&c.stderr));
    let r = command()
        .arg("recover")
        .arg(&spec)
        .arg("--triplet")
        .arg(repo("tests/data/repair/factory_cone_into_base.json"))
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&r.stdout);
    assert_eq!(r.status.code(), Some(2), "{stdout}\n{}", String::from_utf8_lossy(&r.stderr));
    assert!(stdout.contains("unrecoverable:") && stdout.contains("p_cone_x4"), "{stdout}");
}

#[test]
fn recover_reports_errors_with_exit_1() {
    let r = command()
        .arg("recover")
        .arg(repo("tests/data/recover/example1.structuredslugsplus"))
        .arg("--triplet")
        .arg(repo("tests/data/recover/does_not_exist.json"))
        .output()
        .unwrap();
    assert_eq!(r.status.code(), Some(1));
}
