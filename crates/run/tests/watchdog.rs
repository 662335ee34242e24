//! The progress watchdog (issue 15 items 9 and 16): a robot whose word
//! does not match the world fails its skill, a skill that picks and then
//! places runs both legs, and a run in which nothing moves ends stalled.

use mend_run::{run, Event, EventKind, RunOptions, RunStatus, RunSummary, SimRobot, StdioRobot};
use mend_sim::SimOptions;
use mend_world::Scenario;
use serde_json::{json, Value};
use std::io::{BufRead, BufReader, Write};
use std::os::unix::net::UnixStream;

fn scenario(rel: &str) -> Scenario {
    mend_world::load(&mend_test_support::repo(rel), None).unwrap()
}

fn on_the_simulator(scen: &Scenario, options: RunOptions) -> (RunSummary, Vec<Event>) {
    let mut robot = SimRobot::new(scen, SimOptions::default()).unwrap();
    let mut events = Vec::new();
    let summary = run(scen, &mut robot, &options, &mut |t, kind| events.push(Event::new(t, kind))).unwrap();
    (summary, events)
}

fn retries(events: &[Event]) -> Vec<&str> {
    events
        .iter()
        .filter_map(|e| match &e.kind {
            EventKind::ReadingSkipped { reason } if reason.starts_with("retrying") => Some(reason.as_str()),
            _ => None,
        })
        .collect()
}

#[test]
fn a_mug_dropped_on_a_free_table_is_picked_from_there_and_placed_on_its_goal() {
    let scen = scenario("tests/data/run/dropped_mug.toml");
    let (summary, events) = on_the_simulator(&scen, RunOptions { cycles: Some(2), ..RunOptions::default() });
    let timeline = mend_run::format_timeline(&events);
    assert_eq!(summary.status, RunStatus::Done, "{timeline}");
    assert_eq!((summary.violations, summary.cycles), (1, 2), "{timeline}");
    assert!(timeline.contains("new skill grab_a1: mug: td -> ee, mug: ee -> tl"), "{timeline}");
    // The one new skill runs as a pick and then a place.
    let legs: Vec<(&str, Option<&str>)> = events
        .iter()
        .filter_map(|e| match &e.kind {
            EventKind::SkillStarted { skill, primitive, target, .. } if skill == "grab_a1" => {
                Some((primitive.as_str(), target.as_deref()))
            }
            _ => None,
        })
        .collect();
    assert_eq!(legs, [("pick", Some("td")), ("place", Some("tl"))], "{timeline}");
    assert!(retries(&events).is_empty(), "{timeline}");
    assert!(summary.recovery_seconds.len() == 1 && events.last().unwrap().t < 60.0, "{timeline}");
}

#[test]
fn a_strategy_waiting_for_what_never_comes_ends_the_run_stalled() {
    let scen = scenario("tests/data/run/door_never_opens.toml");
    let (summary, events) = on_the_simulator(&scen, RunOptions::default());
    let timeline = mend_run::format_timeline(&events);
    let RunStatus::Stalled(reason) = &summary.status else { panic!("{:?}\n{timeline}", summary.status) };
    assert!(reason.contains("+open"), "{reason}");
    let stall = events.iter().find_map(|e| match &e.kind {
        EventKind::Stalled { skill, waiting_for, seconds, .. } => Some((e.t, skill, waiting_for, *seconds)),
        _ => None,
    });
    let (t, skill, waiting_for, seconds) = stall.expect("a stalled event");
    assert_eq!(skill, &None, "{timeline}");
    assert_eq!(waiting_for, &["+open"], "{timeline}");
    // The slowest skill drives 1 m at 0.5 m/s: 3 x 2 s + 5 s.
    let slowest = 3.0 * 2.0 + 5.0;
    assert!(seconds > slowest && seconds < slowest + 0.5, "{seconds}");
    assert!(t < 20.0, "long before max_time: {t}");
    assert!(timeline.contains("STALLED") && timeline.contains("run finished: stalled"), "{timeline}");
    // A flag sets the time.
    let options = RunOptions { progress_timeout: Some(30.0), ..RunOptions::default() };
    let (summary, events) = on_the_simulator(&scen, options);
    assert!(matches!(summary.status, RunStatus::Stalled(_)));
    let t = events.iter().find(|e| matches!(e.kind, EventKind::Stalled { .. })).unwrap().t;
    assert!(t > 30.0 && t < 35.0, "{t}");
}

#[test]
fn a_robot_whose_every_goal_holds_waits_without_stalling() {
    // Example 1's only goal is the load area: there the robot waits for the
    // world, up to the time limit, as before.
    let mut scen = scenario("examples/example1.toml");
    scen.disturbances.clear();
    let (summary, events) = on_the_simulator(&scen, RunOptions { until_time: 100.0, ..RunOptions::default() });
    assert_eq!(summary.status, RunStatus::TimeLimit, "{}", mend_run::format_timeline(&events));
}

#[test]
fn a_simulated_skill_that_hangs_is_restarted_after_its_time() {
    let mut scen = scenario("examples/example1.toml");
    scen.disturbances.clear();
    let sim = SimOptions {
        faults: vec![mend_sim::Fault::HangSkill { skill: "move1".into(), occurrence: 1 }],
        ..SimOptions::default()
    };
    let mut robot = SimRobot::new(&scen, sim).unwrap();
    let mut events = Vec::new();
    let options = RunOptions { cycles: Some(1), ..RunOptions::default() };
    let summary = run(&scen, &mut robot, &options, &mut |t, kind| events.push(Event::new(t, kind))).unwrap();
    let timeline = mend_run::format_timeline(&events);
    assert_eq!(summary.status, RunStatus::Done, "{timeline}");
    assert_eq!(summary.violations, 0, "{timeline}");
    let budget = 3.0 * mend_run::runner::expected_seconds(&scen, scen.skill("move1").unwrap()) + 5.0;
    assert_eq!(retries(&events), [format!("retrying move1 (1): no progress in {budget:.1} s")], "{timeline}");
    let retried_at = events.iter().find(|e| matches!(&e.kind, EventKind::ReadingSkipped { .. })).unwrap().t;
    assert!(retried_at > budget && retried_at < budget + 1.0, "{retried_at}\n{timeline}");
}

/// How a misbehaving robot answers `execute`.
#[derive(Clone, Copy)]
enum Lie {
    /// It says `finished` at once and moves nothing.
    Finished,
    /// It acknowledges and stays `idle`.
    Idle,
}

/// Example 1's robot that never moves, whatever it says.
fn serve(lie: Lie, reader: impl BufRead, mut writer: impl Write) -> Vec<Value> {
    let (mut time, mut skill, mut status) = (0.0, String::new(), "idle");
    let mut received = Vec::new();
    for line in reader.lines() {
        let Ok(line) = line else { break };
        let command: Value = serde_json::from_str(&line).unwrap();
        received.push(command.clone());
        let mut reply = match command["cmd"].as_str() {
            Some("read") => {
                time += 0.5;
                json!({"time": time, "poses": {"objects": {"robot": [5.0, 1.0], "obs": [3.8, 0.5]}},
                       "skill": {"name": skill, "status": status}})
            }
            Some("execute") => {
                skill = command["skill"].as_str().unwrap_or_default().to_string();
                status = match lie {
                    Lie::Finished => "finished",
                    Lie::Idle => "idle",
                };
                json!({"ok": true})
            }
            Some("stop") => json!({"ok": true}),
            Some("feasible") => json!({"feasible": null}),
            _ => break,
        };
        // A protocol that numbers its commands gets its numbers back.
        if let Some(id) = command.get("id") {
            reply["id"] = id.clone();
        }
        if writer.write_all(format!("{reply}\n").as_bytes()).is_err() {
            break;
        }
    }
    received
}

fn with_lying_robot(lie: Lie, options: RunOptions) -> (Result<RunSummary, mend_run::RunError>, Vec<Event>, Vec<Value>) {
    let scen = scenario("examples/example1.toml");
    let (ours, theirs) = UnixStream::pair().unwrap();
    let fake = std::thread::spawn(move || serve(lie, BufReader::new(theirs.try_clone().unwrap()), theirs));
    let mut robot = StdioRobot::new(&scen, BufReader::new(ours.try_clone().unwrap()), ours);
    let mut events = Vec::new();
    let summary = run(&scen, &mut robot, &options, &mut |t, kind| events.push(Event::new(t, kind)));
    let status = match &summary {
        Ok(s) if matches!(s.status, RunStatus::Stalled(_)) => "stalled",
        _ => "other",
    };
    let _ = robot.bye(status);
    drop(robot);
    (summary, events, fake.join().unwrap())
}

/// What both lies must show: move1 retried for the watchdog's reason, then
/// its failure taken as a violation, and the run ending stalled (repair's
/// new routes fail alike: the robot never moves) long before its time
/// limit.
fn check_caught(lie: Lie, options: RunOptions, why: &str) {
    let until = options.until_time;
    let (summary, events, commands) = with_lying_robot(lie, options);
    let timeline = mend_run::format_timeline(&events);
    let r = retries(&events);
    assert!(r.len() >= 2, "{timeline}");
    assert_eq!(r[0], format!("retrying move1 (1): {why}"), "{timeline}");
    assert_eq!(r[1], format!("retrying move1 (2): {why}"), "{timeline}");
    let executes = commands.iter().filter(|c| c["cmd"] == "execute" && c["skill"] == "move1").count();
    assert!(executes >= 3, "started and retried twice: {commands:?}");
    let violation = events.iter().position(|e| matches!(e.kind, EventKind::Violation { .. }));
    let second_retry =
        events.iter().position(|e| matches!(&e.kind, EventKind::ReadingSkipped { reason } if reason == r[1]));
    assert!(violation > second_retry, "the retries give up into a violation: {timeline}");
    let last = events.last().unwrap().t;
    assert!(last < until / 2.0, "no waiting for the time limit: {last}\n{timeline}");
    let summary = summary.unwrap();
    assert!(matches!(summary.status, RunStatus::Stalled(_)), "{:?}\n{timeline}", summary.status);
    assert!(violation < events.iter().position(|e| matches!(e.kind, EventKind::Stalled { .. })), "{timeline}");
    let bye = commands.last().unwrap();
    assert_eq!((&bye["cmd"], &bye["status"]), (&json!("bye"), &json!("stalled")));
}

#[test]
fn a_robot_saying_finished_without_the_postcondition_has_failed_its_skill() {
    // Five seconds without progress: the stall comes after a few rounds of
    // retries and recoveries.
    let options = RunOptions { progress_timeout: Some(5.0), until_time: 600.0, ..RunOptions::default() };
    check_caught(Lie::Finished, options, "the robot said it finished, but none of its final states holds");
}

#[test]
fn a_robot_that_acknowledges_and_stays_idle_has_failed_its_skill() {
    // move1 drives assm -> aisle -> load: centres 2 m apart at 0.3 m/s.
    let scen = scenario("examples/example1.toml");
    let budget = 3.0 * mend_run::runner::expected_seconds(&scen, scen.skill("move1").unwrap()) + 5.0;
    let options = RunOptions { until_time: 1200.0, ..RunOptions::default() };
    check_caught(Lie::Idle, options, &format!("no progress in {budget:.1} s, the robot idle"));
}

#[test]
fn a_robot_is_sent_each_leg_of_a_pick_and_place_skill_as_what_it_does() {
    use mend_world::{Primitive, Skill, State, Step};
    use std::io::Cursor;
    let scen = scenario("tests/data/run/dropped_mug.toml");
    let mug = scen.object("mug").unwrap();
    let at = |r: &str| {
        let mut s = State::new();
        s.place(mug, r);
        s
    };
    // What repair made of the dropped mug: from td into the gripper, then on tl.
    let grab = Skill {
        name: "grab_a1".into(),
        kind: Primitive::Pick.skill_type(),
        primitive: Primitive::Pick,
        initial: vec![at("td")],
        steps: vec![Step { pre: at("td"), posts: vec![at("ee")] }, Step { pre: at("ee"), posts: vec![at("tl")] }],
        finals: vec![at("tl")],
        source: None,
    };
    let replies = concat!(
        r#"{"time": 1.0, "inputs": ["p_base_c", "p_mug_ee"], "skill": {"name": "grab_a1", "status": "finished"}}"#,
        "\n",
        r#"{"ok": true}"#,
        "\n"
    );
    let mut robot = StdioRobot::new(&scen, Cursor::new(replies.as_bytes().to_vec()), Vec::new());
    mend_run::Robot::inputs(&mut robot).unwrap();
    mend_run::Robot::execute(&mut robot, &grab).unwrap();
    let (_, written) = robot.into_inner();
    let sent: Vec<Value> =
        String::from_utf8(written).unwrap().lines().map(|l| serde_json::from_str(l).unwrap()).collect();
    let execute = sent.iter().find(|c| c["cmd"] == "execute").unwrap();
    assert_eq!(
        (&execute["primitive"], &execute["object"], &execute["on"]),
        (&json!("place"), &json!("mug"), &json!("tl"))
    );
    assert!(execute.get("from").is_none(), "{execute}");
}
