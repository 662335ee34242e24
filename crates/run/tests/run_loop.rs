//! Algorithm 1 end to end on the simulator: the paper's two examples, an
//! unrecoverable disturbance, and injected faults.

use mend_run::{run, Event, EventKind, RunOptions, RunStatus, SimRobot};
use mend_sim::{Fault, SimOptions};
use mend_world::Scenario;

fn scenario(rel: &str) -> Scenario {
    mend_world::load(&mend_test_support::repo(rel), None).unwrap()
}

fn run_scenario(scen: &Scenario, sim: SimOptions, options: RunOptions) -> (mend_run::RunSummary, Vec<Event>) {
    let mut robot = SimRobot::new(scen, sim).unwrap();
    let mut events = Vec::new();
    let summary = run(scen, &mut robot, &options, &mut |t, kind| events.push(Event::new(t, kind))).unwrap();
    (summary, events)
}

fn started(events: &[Event]) -> Vec<(String, Vec<String>, Option<String>)> {
    events
        .iter()
        .filter_map(|e| match &e.kind {
            EventKind::SkillStarted { skill, path, target, .. } => Some((skill.clone(), path.clone(), target.clone())),
            _ => None,
        })
        .collect()
}

fn violation_positions(events: &[Event]) -> Vec<usize> {
    events.iter().enumerate().filter(|(_, e)| matches!(e.kind, EventKind::Violation { .. })).map(|(i, _)| i).collect()
}

#[test]
fn the_factory_run_tells_the_papers_story() {
    let scen = scenario("examples/factory.toml");
    let options = RunOptions { cycles: Some(4), ..RunOptions::default() };
    let (summary, events) = run_scenario(&scen, SimOptions::default(), options);
    assert_eq!(summary.status, RunStatus::Done);
    assert_eq!(summary.cycles, 4);

    // Three violations, each naming exactly the paper's assumption.
    let named: Vec<Vec<String>> = events
        .iter()
        .filter_map(|e| match &e.kind {
            EventKind::Violation { violated, .. } => Some(violated.iter().map(|v| v.text.clone()).collect()),
            _ => None,
        })
        .collect();
    assert_eq!(
        named,
        vec![vec!["p_stone_t0 -> p_stone_t0'"], vec!["!empty & empty' -> p_cup_t4"], vec!["p_cone_x3 -> p_cone_x3'"]]
    );

    // The repairs add the skills of the repair issue.
    let repairs: Vec<Vec<Vec<String>>> = events
        .iter()
        .filter_map(|e| match &e.kind {
            EventKind::Repair { new_skills, .. } => Some(new_skills.iter().map(|s| s.path.clone()).collect()),
            _ => None,
        })
        .collect();
    assert_eq!(repairs.len(), 3, "{repairs:?}");
    assert_eq!(repairs[0], vec![vec!["block: ee -> t0".to_string()]]);
    assert_eq!(repairs[1], vec![vec!["base: x2 -> x4".to_string()]]);
    assert_eq!(
        repairs[2],
        vec![
            vec!["base: x4 -> x1".to_string(), "base: x1 -> x0".into()],
            vec!["base: x0 -> x3".into(), "base: x3 -> x4".into()]
        ],
    );

    let v = violation_positions(&events);
    // After Violation 1: pick3 again, then the new place4 (block to t0).
    let after1 = started(&events[v[0]..v[1]]);
    assert_eq!(after1[0].0, "pick3");
    assert_eq!(after1[1].0, "place4");
    assert_eq!(after1[1].2.as_deref(), Some("t0"));
    // After Violation 2: back to x4 with the new move3, then the cup on t2.
    let after2 = started(&events[v[1]..v[2]]);
    assert_eq!(after2[0].1, ["x2", "x4"]);
    assert_eq!(after2[1].2.as_deref(), Some("t2"));
    // After Violation 3: to x0 through x1, back to x4 through x3, every time.
    let after3 = started(&events[v[2]..]);
    let drives: Vec<&Vec<String>> = after3.iter().map(|s| &s.1).filter(|p| !p.is_empty()).collect();
    assert!(drives.len() >= 4, "{drives:?}");
    for (k, d) in drives.iter().enumerate() {
        let want: &[&str] = if k % 2 == 0 { &["x4", "x1", "x0"] } else { &["x0", "x3", "x4"] };
        assert_eq!(d.as_slice(), want, "{drives:?}");
    }
    // At least two full cycles after the last violation: the cup reaches
    // t4 and comes back to t2 twice, with no further violation.
    let placed = |t: &str| after3.iter().filter(|s| s.2.as_deref() == Some(t) && s.0.starts_with("place")).count();
    assert!(placed("t4") >= 2 && placed("t2") >= 2, "{after3:?}");
    assert_eq!(summary.violations, 3);
}

#[test]
fn example1_reaches_load_through_the_walkway() {
    let scen = scenario("examples/example1.toml");
    let options = RunOptions { cycles: Some(1), ..RunOptions::default() };
    let (summary, events) = run_scenario(&scen, SimOptions::default(), options);
    assert_eq!(summary.status, RunStatus::Done);
    let s = started(&events);
    let last = s.last().unwrap();
    assert_eq!(last.1, ["assm", "wlkwy", "load"], "{s:?}");
    // It gets there (the run stops at the goal).
    let there = events.iter().any(
        |e| matches!(&e.kind, EventKind::StepObserved { inputs, .. } if inputs.iter().any(|i| i == "p_robot_load")),
    );
    assert!(there, "{}", mend_run::format_timeline(&events));
}

#[test]
fn an_obstacle_in_the_robots_own_region_is_unrecoverable() {
    let scen = scenario("tests/data/run/example1_unrecoverable.toml");
    let (summary, events) = run_scenario(&scen, SimOptions::default(), RunOptions::default());
    let RunStatus::Unrecoverable(reason) = &summary.status else { panic!("{:?}", summary.status) };
    assert!(reason.contains("already violates"), "{reason}");
    assert!(events.iter().any(|e| matches!(&e.kind, EventKind::Unrecoverable { .. })));
    assert!(events
        .iter()
        .any(|e| matches!(&e.kind, EventKind::RunFinished { status, .. } if status == "unrecoverable")));
}

/// Example 1 without its disturbance, for the fault tests.
fn calm_example1() -> Scenario {
    let mut scen = scenario("examples/example1.toml");
    scen.disturbances.clear();
    scen
}

#[test]
fn a_skill_failing_half_way_is_retried() {
    let scen = calm_example1();
    let sim = SimOptions {
        faults: vec![Fault::FailSkill { skill: "move1".into(), occurrence: 1, fraction: 0.5 }],
        ..SimOptions::default()
    };
    let (summary, events) = run_scenario(&scen, sim, RunOptions { cycles: Some(1), ..RunOptions::default() });
    assert_eq!(summary.status, RunStatus::Done);
    assert!(events.iter().any(|e| matches!(&e.kind, EventKind::SkillFailed { skill, .. } if skill == "move1")));
    assert!(events
        .iter()
        .any(|e| matches!(&e.kind, EventKind::ReadingSkipped { reason } if reason.contains("retrying move1"))));
    assert_eq!(summary.violations, 0);
}

#[test]
fn a_dropped_reading_is_logged_and_read_again() {
    let scen = calm_example1();
    let sim =
        SimOptions { faults: vec![Fault::DropReading { reading: "obs".into(), at: 1.0 }], ..SimOptions::default() };
    let (summary, events) = run_scenario(&scen, sim, RunOptions { cycles: Some(1), ..RunOptions::default() });
    assert_eq!(summary.status, RunStatus::Done, "{events:?}");
    assert_eq!(summary.violations, 0);
    let skipped: Vec<&str> = events
        .iter()
        .filter_map(|e| match &e.kind {
            EventKind::ReadingSkipped { reason } => Some(reason.as_str()),
            _ => None,
        })
        .collect();
    assert!(skipped.iter().any(|r| r.contains("no reading for obs")), "{skipped:?}");
}

#[test]
fn a_one_step_flicker_of_an_input_does_not_set_off_a_recovery() {
    let mut scen = scenario("examples/factory.toml");
    // Only the user's own filling and emptying of the cup.
    scen.disturbances.retain(|d| d.name.starts_with("the user"));
    let sim =
        SimOptions { faults: vec![Fault::FlickerInput { input: "empty".into(), at: 10.5 }], ..SimOptions::default() };
    let (summary, events) = run_scenario(&scen, sim, RunOptions { cycles: Some(1), ..RunOptions::default() });
    assert_eq!(summary.status, RunStatus::Done);
    let timeline = mend_run::format_timeline(&events);
    assert_eq!(summary.violations, 0, "{timeline}");
    assert!(
        events.iter().any(|e| matches!(&e.kind, EventKind::ReadingSkipped { reason } if reason.contains("reverted"))),
        "{timeline}"
    );
}
