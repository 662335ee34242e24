//! The JSON-lines robot's replies matched to their commands (ids, and the
//! kind of reply without them), reply timeouts, a lost connection, the
//! first reading retried, and the robot held while a violation waits for
//! its confirming reading.

use mend_run::{run, Event, EventKind, Robot, RunOptions, StdioRobot};
use serde_json::Value;
use std::io::BufReader;
use std::os::unix::net::UnixStream;
use std::time::Duration;

mod example1_story;
mod fake_example1;
use example1_story::*;
use fake_example1::{robot_at, FakeExample1, Report};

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
    let (pre, aisle, wlkwy) = (robot_at("assm"), robot_at("aisle"), robot_at("wlkwy"));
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
