//! The JSON-lines robot: Example 1 driven end to end by a scripted robot on
//! the other end of a socket (Unix and TCP), and every way the robot side
//! can get the protocol wrong.

use mend_run::stdio_robot::MAX_LINE;
use mend_run::{run, EventKind, ReadingError, Robot, RunOptions, SkillStatus, StdioRobot, TcpRobot};
use serde_json::{json, Value};
use std::io::BufReader;
use std::net::TcpListener;
use std::os::unix::net::UnixStream;
use std::time::Duration;

mod example1_story;
mod fake_example1;
use example1_story::*;
use fake_example1::{FakeExample1, Report};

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
