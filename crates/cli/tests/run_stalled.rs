//! `mend run` on a run that stops moving (issue 15 item 16): it says so and
//! exits 3, and `--progress-timeout` sets how long it waits.

mod common;

use common::{mend_at_root, stderr, stdout};

#[test]
fn a_run_that_stops_moving_says_so_and_exits_3() {
    let o = mend_at_root(&["run", "tests/data/run/door_never_opens.toml"]);
    let out = stdout(&o);
    assert_eq!(o.status.code(), Some(3), "{out}\n{}", stderr(&o));
    assert!(out.contains("STALLED: no input changed and no goal was met for 11."), "{out}");
    assert!(out.contains("it asks for no skill (robot: finished ab); it waits for +open"), "{out}");
    assert!(out.contains("run finished: stalled, 0 cycles completed"), "{out}");
    let o = mend_at_root(&["run", "tests/data/run/door_never_opens.toml", "--progress-timeout", "40"]);
    assert_eq!(o.status.code(), Some(3));
    assert!(stdout(&o).contains("no goal was met for 40."), "{}", stdout(&o));
    for bad in ["0", "nan", "-3"] {
        let o = mend_at_root(&["run", "tests/data/run/door_never_opens.toml", "--progress-timeout", bad]);
        assert_eq!(o.status.code(), Some(64), "{bad}");
    }
}

#[test]
fn the_exit_code_of_a_stall_is_documented() {
    let help = stdout(&mend_at_root(&["--help"]));
    assert!(help.contains("3 `mend run`: stalled"), "{help}");
    let help = stdout(&mend_at_root(&["run", "--help"]));
    assert!(help.contains("--progress-timeout"), "{help}");
}

#[test]
fn a_dropped_mug_is_carried_on_by_the_one_skill_repair_adds() {
    let o = mend_at_root(&["run", "tests/data/run/dropped_mug.toml", "--cycles", "1"]);
    let out = stdout(&o);
    assert!(o.status.success(), "{out}");
    assert!(out.contains("skill grab_a1 started: pick mug from td"), "{out}");
    assert!(out.contains("skill grab_a1 started: place mug on tl"), "{out}");
    assert!(out.contains("run finished: ok, 1 cycle completed"), "{out}");
}
