//! What every run of Example 1 against a JSON-lines robot must show, and
//! robots that reply from a script: shared by the protocol tests.

#![allow(dead_code)]

use mend_run::{run, Event, EventKind, ReadingError, Robot, RunOptions, RunStatus, StdioRobot};
use mend_world::{Scenario, State};
use serde_json::{json, Value};
use std::io::{BufRead, Cursor, Write};

pub const DT: f64 = super::fake_example1::DT;

pub fn example1() -> Scenario {
    mend_world::load(&mend_test_support::example("example1.toml"), None).unwrap()
}

pub fn run_example1<R: BufRead, W: Write>(robot: &mut StdioRobot<R, W>) -> (mend_run::RunSummary, Vec<Event>) {
    let options = RunOptions { cycles: Some(1), until_time: 60.0, ..RunOptions::default() };
    let mut events = Vec::new();
    let summary = run(&example1(), robot, &options, &mut |t, kind| events.push(Event::new(t, kind))).unwrap();
    robot.bye("ok").unwrap();
    (summary, events)
}

pub fn executes(commands: &[Value]) -> Vec<(String, Vec<String>)> {
    commands
        .iter()
        .filter(|c| c["cmd"] == "execute")
        .map(|c| {
            let regions = c["regions"]
                .as_array()
                .map_or(Vec::new(), |r| r.iter().filter_map(Value::as_str).map(str::to_string).collect());
            (c["skill"].as_str().unwrap_or("").to_string(), regions)
        })
        .collect()
}

/// What both transports must show: the violation, the repaired route sent
/// as a new skill with its definition, the robot reaching load.
pub fn check_example1_story(summary: &mend_run::RunSummary, events: &[Event], commands: &[Value]) {
    let timeline = mend_run::format_timeline(events);
    assert_eq!(summary.status, RunStatus::Done, "{timeline}");
    assert_eq!(summary.violations, 1, "{timeline}");
    assert!(timeline.contains("robot: the obstacle moved into the aisle"), "{timeline}");
    let route = |r: &[&str]| r.iter().map(|s| s.to_string()).collect::<Vec<_>>();
    assert_eq!(
        executes(commands),
        vec![("move1".into(), route(&["assm", "aisle", "load"])), ("move2".into(), route(&["assm", "wlkwy", "load"]))],
        "{timeline}"
    );
    // move2 exists only since the repair: the robot gets its definition.
    let move2 = commands.iter().find(|c| c["cmd"] == "execute" && c["skill"] == "move2").unwrap();
    assert_eq!(move2["primitive"], "move_base");
    let steps = move2["definition"]["steps"].as_array().unwrap();
    assert!(
        steps.iter().any(|s| s["pre"] == json!(["p_robot_assm"]) && s["posts"] == json!([["p_robot_wlkwy"]])),
        "{move2}"
    );
    assert!(steps.iter().any(|s| s["pre"] == json!(["p_robot_wlkwy"]) && s["posts"] == json!([["p_robot_load"]])));
    assert_eq!(move2["definition"]["finals"], json!([["p_robot_load"]]));
    // The robot was stopped before the new route was sent, and told goodbye.
    let first = |cmd: &str| commands.iter().position(|c| c["cmd"] == cmd);
    let move2_at = commands.iter().position(|c| c["skill"] == "move2").unwrap();
    assert!(first("stop").unwrap() < move2_at);
    let last = commands.last().unwrap();
    assert_eq!((&last["cmd"], &last["status"]), (&json!("bye"), &json!("ok")));
    // Every command carries the next id, for the robot to echo.
    let ids: Vec<u64> = commands.iter().filter_map(|c| c["id"].as_u64()).collect();
    assert_eq!(ids, (1..=commands.len() as u64).collect::<Vec<_>>());

    let violated: Vec<&str> = events
        .iter()
        .filter_map(|e| match &e.kind {
            EventKind::Violation { violated, .. } => Some(violated.iter().map(|v| v.text.as_str())),
            _ => None,
        })
        .flatten()
        .collect();
    assert!(violated.iter().any(|v| v.contains("p_obs_wlkwy")), "{violated:?}");
    assert!(events.iter().any(|e| matches!(&e.kind, EventKind::StepObserved { inputs, .. }
        if inputs.iter().any(|i| i == "p_robot_load"))));
    assert!(events.iter().any(|e| matches!(&e.kind, EventKind::SkillStarted { skill, path, .. }
        if skill == "move2" && path == &["assm", "wlkwy", "load"])));
    assert!(events.iter().any(|e| matches!(&e.kind, EventKind::SkillStopped { skill } if skill == "move1")));
    assert!(events.iter().any(|e| matches!(&e.kind, EventKind::SkillFinished { skill } if skill == "move2")));
    assert!(events.iter().any(|e| matches!(&e.kind, EventKind::RobotSaid { text }
        if text == "the obstacle moved into the aisle")));
    // The clock is the robot's: its readings come every DT seconds.
    let last = events.last().unwrap();
    assert!(matches!(last.kind, EventKind::RunFinished { .. }));
    assert!(last.t > 5.0 && (last.t / DT).fract().abs() < 1e-9, "{}", last.t);
    assert!(events.windows(2).all(|w| w[0].t <= w[1].t));
}

pub type Scripted = StdioRobot<Cursor<Vec<u8>>, Vec<u8>>;

pub fn scripted(replies: impl Into<Vec<u8>>) -> Scripted {
    StdioRobot::new(&example1(), Cursor::new(replies.into()), Vec::new())
}

/// A well-formed reading of Example 1's start.
pub fn good(time: f64, status: &str) -> String {
    format!(
        r#"{{"time": {time}, "poses": {{"objects": {{"robot": [5.0, 1.0], "obs": [3.8, 0.5]}}}}, "skill": {{"name": "move1", "status": "{status}"}}}}"#
    ) + "\n"
}

/// The commands mend wrote.
pub fn sent(robot: Scripted) -> Vec<Value> {
    let (_, written) = robot.into_inner();
    String::from_utf8(written).unwrap().lines().map(|l| serde_json::from_str(l).unwrap()).collect()
}

pub fn reading_error(robot: &mut Scripted) -> String {
    match robot.inputs() {
        Err(ReadingError::Ungroundable(m)) => m,
        other => panic!("expected a reading error, got {other:?}"),
    }
}

/// A reading that failed because the connection is gone for good.
pub fn lost_error(robot: &mut Scripted) -> String {
    match robot.inputs() {
        Err(ReadingError::Lost(m)) => m,
        other => panic!("expected a lost connection, got {other:?}"),
    }
}

pub fn move1() -> mend_world::Skill {
    example1().skill("move1").unwrap().clone()
}

pub fn state(props: &[(&str, bool)]) -> State {
    let mut s = State::new();
    for (p, v) in props {
        s.set(*p, *v);
    }
    s
}
