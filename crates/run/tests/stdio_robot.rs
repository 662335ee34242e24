//! The JSON-lines robot: Example 1 driven end to end by a scripted robot on
//! the other end of a socket (Unix and TCP), and every way the robot side
//! can get the protocol wrong.

use mend_run::stdio_robot::MAX_LINE;
use mend_run::{run, Event, EventKind, ReadingError, Robot, RunOptions, RunStatus, SkillStatus, StdioRobot, TcpRobot};
use mend_world::{Scenario, State};
use serde_json::{json, Value};
use std::io::{BufRead, BufReader, Cursor, Write};
use std::net::TcpListener;
use std::os::unix::net::UnixStream;
use std::time::Duration;

mod fake_example1;
use fake_example1::{FakeExample1, Report, DT};

fn example1() -> Scenario {
    mend_world::load(&mend_test_support::example("example1.toml"), None).unwrap()
}

fn run_example1<R: BufRead, W: Write>(robot: &mut StdioRobot<R, W>) -> (mend_run::RunSummary, Vec<Event>) {
    let options = RunOptions { cycles: Some(1), until_time: 60.0, ..RunOptions::default() };
    let mut events = Vec::new();
    let summary = run(&example1(), robot, &options, &mut |t, kind| events.push(Event::new(t, kind))).unwrap();
    robot.bye("ok").unwrap();
    (summary, events)
}

fn executes(commands: &[Value]) -> Vec<(String, Vec<String>)> {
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
fn check_example1_story(summary: &mend_run::RunSummary, events: &[Event], commands: &[Value]) {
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

#[test]
fn example1_recovers_with_a_robot_reporting_poses_over_a_socket() {
    let (ours, theirs) = UnixStream::pair().unwrap();
    let fake = std::thread::spawn(move || {
        let reader = BufReader::new(theirs.try_clone().unwrap());
        FakeExample1::new(Report::Poses).serve(reader, theirs)
    });
    let mut robot = StdioRobot::new(&example1(), BufReader::new(ours.try_clone().unwrap()), ours);
    let (summary, events) = run_example1(&mut robot);
    drop(robot);
    let commands = fake.join().unwrap();
    check_example1_story(&summary, &events, &commands);
    // Repair asked the robot's planner; the aisle, where the obstacle now
    // is, was never proposed as feasible.
    let asked: Vec<&Value> = commands.iter().filter(|c| c["cmd"] == "feasible").collect();
    assert!(asked.iter().any(|c| c["object"] == "robot" && c["from"] == "assm" && c["to"] == "wlkwy"), "{asked:?}");
    // Poses are logged as the base changes regions.
    let base_regions: Vec<&str> = events
        .iter()
        .filter_map(|e| match &e.kind {
            EventKind::Pose { object, region, .. } if object == "robot" => region.as_deref(),
            _ => None,
        })
        .collect();
    assert!(base_regions.contains(&"wlkwy") && base_regions.contains(&"load"), "{base_regions:?}");
    assert!(!base_regions.contains(&"aisle"));
    assert!(events.iter().any(|e| matches!(&e.kind, EventKind::Pose { object, region: Some(r), .. }
        if object == "obs" && r == "aisle")));
}

#[test]
fn example1_recovers_with_a_robot_reporting_propositions_over_tcp() {
    let listener = TcpListener::bind("127.0.0.1:0").unwrap();
    let addr = listener.local_addr().unwrap().to_string();
    let fake = std::thread::spawn(move || {
        let (stream, _) = listener.accept().unwrap();
        let reader = BufReader::new(stream.try_clone().unwrap());
        FakeExample1::new(Report::Inputs).serve(reader, stream)
    });
    let mut robot = TcpRobot::connect(&example1(), &addr, Some(Duration::from_secs(10))).unwrap();
    let (summary, events) = run_example1(&mut robot);
    drop(robot);
    let commands = fake.join().unwrap();
    check_example1_story(&summary, &events, &commands);
}

#[test]
fn connecting_to_nobody_names_the_address() {
    let listener = TcpListener::bind("127.0.0.1:0").unwrap();
    let addr = listener.local_addr().unwrap().to_string();
    drop(listener);
    let Err(e) = TcpRobot::connect(&example1(), &addr, None) else { panic!("connected to a closed port") };
    assert!(e.to_string().contains(&format!("connecting to the robot at {addr}")), "{e}");
}

// ---- scripted replies: what mend makes of each kind of bad line ----

type Scripted = StdioRobot<Cursor<Vec<u8>>, Vec<u8>>;

fn scripted(replies: impl Into<Vec<u8>>) -> Scripted {
    StdioRobot::new(&example1(), Cursor::new(replies.into()), Vec::new())
}

/// A well-formed reading of Example 1's start.
fn good(time: f64, status: &str) -> String {
    format!(
        r#"{{"time": {time}, "poses": {{"objects": {{"robot": [5.0, 1.0], "obs": [3.8, 0.5]}}}}, "skill": {{"name": "move1", "status": "{status}"}}}}"#
    ) + "\n"
}

/// The commands mend wrote.
fn sent(robot: Scripted) -> Vec<Value> {
    let (_, written) = robot.into_inner();
    String::from_utf8(written).unwrap().lines().map(|l| serde_json::from_str(l).unwrap()).collect()
}

fn reading_error(robot: &mut Scripted) -> String {
    match robot.inputs() {
        Err(ReadingError::Ungroundable(m)) => m,
        other => panic!("expected a reading error, got {other:?}"),
    }
}

/// A reading that failed because the connection is gone for good.
fn lost_error(robot: &mut Scripted) -> String {
    match robot.inputs() {
        Err(ReadingError::Lost(m)) => m,
        other => panic!("expected a lost connection, got {other:?}"),
    }
}

fn move1() -> mend_world::Skill {
    example1().skill("move1").unwrap().clone()
}

#[test]
fn a_reading_is_grounded_from_poses_and_timed_by_the_robot() {
    let mut robot = scripted(good(0.0, "idle") + &good(2.5, "running"));
    let first = robot.inputs().unwrap();
    assert_eq!(first.to_string(), "{p_obs_wlkwy, p_robot_assm}");
    assert_eq!(robot.now(), 0.0);
    // Asking again does not read again: the reading stands until advance.
    assert_eq!(robot.inputs().unwrap(), first);
    robot.advance();
    assert_eq!(robot.now(), 2.5);
    assert_eq!(robot.finished(), SkillStatus::Running("move1".into()));
    assert_eq!(sent(robot), vec![json!({"cmd": "read", "id": 1}), json!({"cmd": "read", "id": 2})]);
}

#[test]
fn a_line_that_is_not_json_is_an_error_naming_it_and_the_next_reading_is_read() {
    let mut robot = scripted(format!("hello mend\n{}", good(1.0, "idle")));
    let e = reading_error(&mut robot);
    assert!(e.contains("robot line 1 (the reply to `read`)"), "{e}");
    assert!(e.contains("not JSON") && e.contains("`hello mend`"), "{e}");
    robot.advance();
    assert!(robot.inputs().is_ok());
    assert_eq!(robot.lines_received(), 2);
}

#[test]
fn misspelt_missing_and_mistyped_fields_say_what_was_expected() {
    let cases = [
        (r#"{"time": 1, "pose": {}, "skill": {"status": "idle"}}"#, "unknown field `pose`"),
        (r#"{"poses": {"objects": {}}, "skill": {"status": "idle"}}"#, "missing field `time`"),
        (r#"{"time": 1, "inputs": ["p_robot_assm", "p_obs_wlkwy"]}"#, "missing field `skill`"),
        (r#"{"time": 1, "inputs": [], "skill": {"status": "done"}}"#, "unknown variant `done`"),
        (r#"{"time": "now", "inputs": [], "skill": {"status": "idle"}}"#, "invalid type: string \"now\""),
        (r#"[1, 2]"#, "expected a reading"),
        (r#"{"time": 1, "inputs": [], "skill": {"status": "running"}}"#, "no `skill.name` is given"),
        (
            r#"{"time": 1, "inputs": [], "poses": {"objects": {}}, "skill": {"status": "idle"}}"#,
            "both `poses` and `inputs`",
        ),
    ];
    for (line, expected) in cases {
        let mut robot = scripted(format!("{line}\n"));
        let e = reading_error(&mut robot);
        assert!(e.contains("robot line 1") && e.contains(expected), "{line}\n  gave: {e}");
    }
}

#[test]
fn time_must_not_run_backwards() {
    let mut robot = scripted(good(2.0, "idle") + &good(1.5, "idle"));
    robot.inputs().unwrap();
    robot.advance();
    let e = reading_error(&mut robot);
    assert!(e.contains("robot line 2") && e.contains("from 2 s to 1.5 s"), "{e}");
    assert_eq!(robot.now(), 2.0);
}

#[test]
fn readings_that_do_not_ground_and_dropouts_are_told_apart() {
    // An object in no region: the reading contradicts the scenario.
    let mut robot = scripted(
        r#"{"time": 0, "poses": {"objects": {"robot": [9.0, 9.0], "obs": [3.8, 0.5]}}, "skill": {"status": "idle"}}"#
            .to_string()
            + "\n",
    );
    let e = reading_error(&mut robot);
    assert!(e.contains("robot line 1") && e.contains("`robot` at [9.0, 9.0] is in none of its locations"), "{e}");
    // An object the sensors lost: a dropout.
    let mut robot = scripted(
        r#"{"time": 0, "poses": {"objects": {"robot": [5.0, 1.0]}}, "skill": {"status": "idle"}}"#.to_string() + "\n",
    );
    assert_eq!(robot.inputs(), Err(ReadingError::Missing("obs".into())));
    let mut robot = scripted(r#"{"time": 0, "skill": {"status": "idle"}}"#.to_string() + "\n");
    assert!(matches!(robot.inputs(), Err(ReadingError::Missing(m)) if m.contains("neither `poses` nor `inputs`")));
    // Propositions: unknown ones and an object in two places.
    let mut robot = scripted(
        r#"{"time": 0, "inputs": ["p_robot_assm", "p_robot_load", "p_obs_wlkwy", "p_cat_sofa"], "skill": {"status": "idle"}}"#
            .to_string()
            + "\n",
    );
    let e = reading_error(&mut robot);
    assert!(e.contains("`p_cat_sofa` is not a proposition"), "{e}");
    assert!(e.contains("`robot` is in 2 locations at once: assm, load"), "{e}");
    // A robot that says it has no reading.
    let mut robot = scripted(r#"{"ok": false, "error": "camera down"}"#.to_string() + "\n");
    let e = reading_error(&mut robot);
    assert!(e.contains("robot line 1") && e.contains("camera down"), "{e}");
}

#[test]
fn the_skills_progress_is_logged_once_and_a_stopped_skill_stays_stopped() {
    let failed = r#"{"time": 2, "inputs": ["p_robot_assm", "p_obs_wlkwy"], "skill": {"status": "failed", "reason": "bumper hit"}}"#;
    let script = [
        good(0.0, "idle"),
        r#"{"ok": true}"#.to_string() + "\n",
        failed.to_string() + "\n",
        failed.to_string() + "\n",
        r#"{"ok": true}"#.to_string() + "\n",
        good(3.0, "failed"),
    ]
    .concat();
    let mut robot = scripted(script);
    robot.inputs().unwrap();
    robot.execute(&move1()).unwrap();
    let events = robot.advance();
    assert!(matches!(&events[0], EventKind::SkillStarted { skill, path, .. }
        if skill == "move1" && path == &["assm", "aisle", "load"]));
    // The status names no skill: it is about the one last started.
    assert!(events.contains(&EventKind::SkillFailed { skill: "move1".into(), reason: "bumper hit".into() }));
    assert_eq!(robot.finished(), SkillStatus::Failed { skill: "move1".into(), reason: "bumper hit".into() });
    assert!(robot.advance().is_empty());
    robot.stop();
    // The robot then calls the stopped skill failed: nothing new.
    let events = robot.advance();
    assert!(events.is_empty(), "{events:?}");
    assert_eq!(robot.finished(), SkillStatus::Idle);
}

#[test]
fn an_execute_command_spells_out_the_route_and_the_definition() {
    let mut robot = scripted(good(0.0, "idle") + r#"{"ok": true}"# + "\n");
    robot.inputs().unwrap();
    robot.execute(&move1()).unwrap();
    let commands = sent(robot);
    let execute = &commands[1];
    assert_eq!(execute["cmd"], "execute");
    assert_eq!(execute["skill"], "move1");
    assert_eq!(execute["primitive"], "move_base");
    assert_eq!(execute["regions"], json!(["assm", "aisle", "load"]));
    assert_eq!(execute["definition"]["initial"], json!([["p_robot_assm"]]));
    assert_eq!(
        execute["definition"]["steps"],
        json!([
            {"pre": ["p_robot_assm"], "posts": [["p_robot_aisle"]]},
            {"pre": ["p_robot_aisle"], "posts": [["p_robot_load"]]}
        ])
    );
    assert_eq!(execute["definition"]["finals"], json!([["p_robot_load"]]));
}

#[test]
fn a_bad_or_refused_reply_to_execute_is_a_robot_error() {
    let mut robot = scripted(good(0.0, "idle") + r#"{"ok": "yes"}"# + "\n");
    robot.inputs().unwrap();
    let e = robot.execute(&move1()).unwrap_err().to_string();
    assert!(e.contains("robot line 2 (the reply to `execute move1`)") && e.contains(r#"expected {"ok": true}"#), "{e}");
    let mut robot = scripted(good(0.0, "idle") + r#"{"ok": false, "error": "battery low"}"# + "\n");
    robot.inputs().unwrap();
    let e = robot.execute(&move1()).unwrap_err().to_string();
    assert_eq!(e, "the robot refused to execute `move1`: battery low");
    assert_eq!(robot.finished(), SkillStatus::Idle);
    // Without a reading, where the route starts is unknown: nothing is sent.
    let mut robot = scripted("");
    let e = robot.execute(&move1()).unwrap_err().to_string();
    assert!(e.contains("no usable reading"), "{e}");
    assert!(sent(robot).is_empty());
}

#[test]
fn a_refused_stop_is_logged() {
    let mut robot =
        scripted(good(0.0, "idle") + r#"{"ok": false, "error": "e-stop latched"}"# + "\n" + &good(1.0, "idle"));
    robot.inputs().unwrap();
    robot.stop();
    let events = robot.advance();
    assert!(
        events.contains(&EventKind::RobotSaid { text: "the robot did not stop: e-stop latched".into() }),
        "{events:?}"
    );
}

#[test]
fn eof_breaks_the_connection_for_good() {
    let mut robot = scripted(good(0.0, "idle"));
    robot.inputs().unwrap();
    let e = robot.execute(&move1()).unwrap_err().to_string();
    assert_eq!(e, "the robot closed the connection after 1 lines, while mend waited for the reply to `execute move1`");
    robot.advance();
    let e = lost_error(&mut robot);
    assert!(e.starts_with("the connection to the robot is unusable after an earlier error: the robot closed"), "{e}");
    robot.stop();
    assert!(robot.bye("error").is_err());
    // Nothing was sent after the connection broke.
    let cmds: Vec<String> = sent(robot).iter().map(|c| c["cmd"].as_str().unwrap_or("").to_string()).collect();
    assert_eq!(cmds, ["read", "execute"]);

    let mut robot = scripted("");
    let e = lost_error(&mut robot);
    assert_eq!(e, "the robot closed the connection after 0 lines, while mend waited for the reply to `read`");
}

#[test]
fn a_line_cut_short_too_long_or_not_utf8_is_named() {
    let mut robot = scripted(r#"{"time": 1"#);
    assert!(lost_error(&mut robot).contains("in the middle of line 1"));
    let mut robot = scripted(vec![b'x'; MAX_LINE + 10]);
    let e = lost_error(&mut robot);
    assert!(e.contains("robot line 1") && e.contains("longer than"), "{e}");
    let mut bytes = b"\n\n{\"time\": \xff}\n".to_vec();
    bytes.extend(good(1.0, "idle").into_bytes());
    let mut robot = scripted(bytes);
    let e = reading_error(&mut robot);
    // Blank lines are skipped but counted.
    assert!(e.contains("robot line 3") && e.contains("not UTF-8"), "{e}");
    robot.advance();
    assert!(robot.inputs().is_ok());
}

#[test]
fn run_ends_with_an_error_when_the_robot_goes_away() {
    let mut robot = scripted(good(0.0, "idle"));
    let options = RunOptions { cycles: Some(1), until_time: 60.0, ..RunOptions::default() };
    let e = run(&example1(), &mut robot, &options, &mut |_, _| {}).unwrap_err().to_string();
    assert!(e.contains("the robot closed the connection after 1 lines"), "{e}");
}

fn state(props: &[(&str, bool)]) -> State {
    let mut s = State::new();
    for (p, v) in props {
        s.set(*p, *v);
    }
    s
}

#[test]
fn feasibility_answers_and_non_answers() {
    let pre =
        state(&[("p_robot_assm", true), ("p_robot_wlkwy", false), ("p_robot_aisle", false), ("p_robot_load", false)]);
    let post =
        state(&[("p_robot_assm", false), ("p_robot_wlkwy", true), ("p_robot_aisle", false), ("p_robot_load", false)]);
    let script = [
        r#"{"feasible": false}"#,
        r#"{"feasible": true}"#,
        r#"{"feasible": null}"#,
        r#"{"ok": false, "error": "unknown command"}"#,
        r#"{"feasible": "maybe"}"#,
    ]
    .join("\n")
        + "\n"
        + &good(1.0, "idle");
    let mut robot = scripted(script);
    let answers: Vec<Option<bool>> = (0..5).map(|_| robot.transition_feasible(&pre, &post)).collect();
    assert_eq!(answers, [Some(false), Some(true), None, None, None]);
    // A transition that moves nothing is not asked about.
    assert_eq!(robot.transition_feasible(&pre, &pre), None);
    robot.inputs().unwrap();
    let said: Vec<String> = robot
        .advance()
        .into_iter()
        .filter_map(|e| match e {
            EventKind::RobotSaid { text } => Some(text),
            _ => None,
        })
        .collect();
    assert_eq!(said.len(), 1, "{said:?}");
    assert!(said[0].contains("robot line 5 (the reply to `feasible`)") && said[0].contains("geometry"), "{said:?}");
    let commands = sent(robot);
    assert_eq!(commands.iter().filter(|c| c["cmd"] == "feasible").count(), 5);
    assert_eq!(
        commands[0],
        json!({"cmd": "feasible", "object": "robot", "from": "assm", "to": "wlkwy",
               "pre": ["p_robot_assm"], "post": ["p_robot_wlkwy"], "id": 1})
    );
}

// ---- replies matched to their commands (ids), timeouts, holding ----

fn feasible_states(to: &str) -> (State, State) {
    let regions = ["assm", "wlkwy", "aisle", "load"];
    let at = |r: &str| {
        state(
            &regions
                .map(|q| (["p_robot_", q].concat(), q == r))
                .iter()
                .map(|(p, v)| (p.as_str(), *v))
                .collect::<Vec<_>>(),
        )
    };
    (at("assm"), at(to))
}

fn ignored_lines(events: &[EventKind]) -> Vec<u64> {
    events
        .iter()
        .filter_map(|e| if let EventKind::ReplyIgnored { line, .. } = e { Some(*line) } else { None })
        .collect()
}

#[test]
fn a_repeated_reply_with_an_id_goes_to_no_other_question() {
    // The robot answers question 1 twice; the second copy must not be
    // taken for the answer to question 2 (the shift the ids prevent).
    let script = [
        r#"{"feasible": false, "id": 1}"#,
        r#"{"feasible": false, "id": 1}"#,
        r#"{"feasible": true, "id": 2}"#,
        r#"{"feasible": false, "id": 3}"#,
    ]
    .join("\n")
        + "\n"
        + r#"{"time": 1.0, "inputs": ["p_robot_assm", "p_obs_wlkwy"], "skill": {"status": "idle"}, "id": 4}"#
        + "\n";
    let mut robot = scripted(script);
    let (pre, aisle) = feasible_states("aisle");
    let (_, wlkwy) = feasible_states("wlkwy");
    assert_eq!(robot.transition_feasible(&pre, &aisle), Some(false));
    assert_eq!(robot.transition_feasible(&pre, &wlkwy), Some(true));
    assert_eq!(robot.transition_feasible(&pre, &aisle), Some(false));
    robot.inputs().unwrap();
    let events = robot.advance();
    assert_eq!(ignored_lines(&events), [2], "{events:?}");
    let said = mend_run::format_timeline(&events.into_iter().map(|k| Event::new(0.0, k)).collect::<Vec<_>>());
    assert!(said.contains("robot line 2 passed over: it answers command 1, which was answered already"), "{said}");
}

#[test]
fn ids_from_the_future_or_missing_after_echoing_are_errors() {
    let mut robot = scripted(good(0.0, "idle").replace("}}\n", "}, \"id\": 5}\n"));
    let e = reading_error(&mut robot);
    assert!(e.contains("robot line 1") && e.contains("it answers command 5, which was not sent (this is 1)"), "{e}");
    let with_id = good(0.0, "idle").replacen("{", "{\"id\": 1, ", 1);
    let mut robot = scripted(with_id + &good(0.5, "idle"));
    robot.inputs().unwrap();
    robot.advance();
    let e = reading_error(&mut robot);
    assert!(
        e.contains("robot line 2") && e.contains("it has no `id`, which this robot echoes since its line 1"),
        "{e}"
    );
    let mut robot = scripted(good(0.0, "idle").replacen("{", "{\"id\": \"one\", ", 1));
    assert!(reading_error(&mut robot).contains(r#"`id` is "one""#));
}

#[test]
fn without_ids_a_reply_of_the_wrong_kind_is_passed_over_and_a_repeated_reading_confirms_nothing() {
    // A repeated `{"ok": true}` cannot answer `read`; a repeated reading
    // (same time) is not a new reading.
    let script = [
        good(0.0, "idle"),
        r#"{"ok": true}"#.to_string() + "\n",
        r#"{"ok": true}"#.to_string() + "\n",
        good(0.5, "running"),
        good(0.5, "running"),
        good(1.0, "running"),
    ]
    .concat();
    let mut robot = scripted(script);
    robot.inputs().unwrap();
    robot.execute(&move1()).unwrap();
    let events = robot.advance();
    assert_eq!(ignored_lines(&events), [3], "{events:?}");
    assert!(robot.inputs().is_ok());
    assert_eq!(robot.now(), 0.5);
    robot.advance();
    let e = reading_error(&mut robot);
    assert!(e.contains("robot line 5") && e.contains("a reading must be a new one, with a later time"), "{e}");
    robot.advance();
    assert!(robot.inputs().is_ok());
    assert_eq!(robot.now(), 1.0);
}

#[test]
fn a_flood_of_stale_lines_gives_the_connection_up() {
    let stale = r#"{"feasible": true, "id": 0}"#.to_string() + "\n";
    let mut robot = scripted(stale.repeat(150) + &good(1.0, "idle"));
    let e = lost_error(&mut robot);
    assert!(e.contains("robot line 101") && e.contains("more than 100 lines in a row answer no command sent"), "{e}");
    // Each line passed over is logged, up to a bound.
    let events = robot.advance();
    assert!(lost_error(&mut robot).contains("unusable after an earlier error"));
    assert!(ignored_lines(&events).len() <= 50, "{}", events.len());
}

#[test]
fn a_silent_robot_on_a_pipe_times_out_and_ends_the_run_with_one_event() {
    let (ours, theirs) = UnixStream::pair().unwrap();
    let mut robot = StdioRobot::timed(&example1(), ours.try_clone().unwrap(), ours, Some(Duration::from_millis(200)));
    let options = RunOptions { cycles: Some(1), until_time: 60.0, ..RunOptions::default() };
    let started = std::time::Instant::now();
    let mut events = Vec::new();
    let e = run(&example1(), &mut robot, &options, &mut |_, k| events.push(k)).unwrap_err().to_string();
    assert!(started.elapsed() < Duration::from_secs(10));
    assert!(e.contains("no reply from the robot within 0.2 s, while mend waited for the reply to `read`"), "{e}");
    assert!(!events.iter().any(|k| matches!(k, EventKind::ReadingSkipped { .. })), "{events:?}");
    assert!(
        matches!(&events[..], [.., EventKind::RunFailed { .. }, EventKind::RunFinished { status, .. }] if status == "error")
    );
    drop(theirs);
}

#[test]
fn run_ends_with_one_event_when_the_connection_breaks_mid_run() {
    let mut robot = scripted(good(0.0, "idle") + &good(0.5, "idle") + r#"{"ok": true}"# + "\n" + &good(1.0, "running"));
    let options = RunOptions { cycles: Some(1), until_time: 60.0, ..RunOptions::default() };
    let mut events = Vec::new();
    let e = run(&example1(), &mut robot, &options, &mut |_, k| events.push(k)).unwrap_err().to_string();
    assert!(e.contains("the robot closed the connection after 4 lines"), "{e}");
    let skipped = events.iter().filter(|k| matches!(k, EventKind::ReadingSkipped { .. })).count();
    assert_eq!(skipped, 0, "{events:?}");
    let failed: Vec<&EventKind> = events.iter().filter(|k| matches!(k, EventKind::RunFailed { .. })).collect();
    assert_eq!(failed.len(), 1, "{events:?}");
    assert!(matches!(events.last(), Some(EventKind::RunFinished { status, .. }) if status == "error"));
}

/// Example 1 over a socket with a fake robot set up by `setup`.
fn example1_over_a_socket(
    setup: impl FnOnce(&mut FakeExample1) + Send + 'static,
) -> (mend_run::RunSummary, Vec<Event>, Vec<Value>) {
    let (ours, theirs) = UnixStream::pair().unwrap();
    let fake = std::thread::spawn(move || {
        let mut fake = FakeExample1::new(Report::Poses);
        setup(&mut fake);
        let reader = BufReader::new(theirs.try_clone().unwrap());
        fake.serve(reader, theirs)
    });
    let mut robot = StdioRobot::timed(&example1(), ours.try_clone().unwrap(), ours, Some(Duration::from_secs(10)));
    let (summary, events) = run_example1(&mut robot);
    drop(robot);
    (summary, events, fake.join().unwrap())
}

#[test]
fn a_first_reading_that_fails_is_read_again() {
    let (summary, events, commands) = example1_over_a_socket(|f| f.dropouts_first = 3);
    check_example1_story(&summary, &events, &commands);
    let skipped = events
        .iter()
        .filter(|e| matches!(&e.kind, EventKind::ReadingSkipped { reason } if reason.contains("camera warming up")))
        .count();
    assert_eq!(skipped, 3);
}

#[test]
fn a_robot_that_echoes_ids_runs_example1() {
    let (summary, events, commands) = example1_over_a_socket(|f| f.echo_ids = true);
    check_example1_story(&summary, &events, &commands);
}

#[test]
fn the_robot_is_held_while_a_violation_waits_for_its_confirming_reading() {
    let (summary, events, commands) = example1_over_a_socket(|_| {});
    check_example1_story(&summary, &events, &commands);
    // The reading that showed the obstacle in the aisle came with the
    // robot's note; the next command stops the robot, before the reading
    // that confirms the change.
    let noted = events.iter().position(|e| matches!(&e.kind, EventKind::RobotSaid { .. })).unwrap();
    let t = events[noted].t;
    let reads_until = (t / DT).round() as usize;
    let reads: Vec<usize> = commands.iter().enumerate().filter(|(_, c)| c["cmd"] == "read").map(|(i, _)| i).collect();
    let after = reads[reads_until - 1] + 1;
    assert_eq!(commands[after]["cmd"], "stop", "{:?}", &commands[after - 1..after + 2]);
    assert_eq!(commands[after + 1]["cmd"], "read");
    // One stop: recovery does not stop a robot that is held already.
    let first_move2 = commands.iter().position(|c| c["skill"] == "move2").unwrap();
    assert_eq!(commands[..first_move2].iter().filter(|c| c["cmd"] == "stop").count(), 1);
}
