//! `mend run` end to end: the timeline, the log, the report, exit codes.

mod common;

use common::{command, mend_at_root, tmp};
use mend_test_support::repo;

#[test]
fn example1_runs_recovers_and_writes_log_report_and_spec() {
    let log = tmp("e1.jsonl");
    let report = tmp("e1.html");
    let o = mend_at_root(&[
        "run",
        "examples/example1.toml",
        "--cycles",
        "1",
        "--log",
        log.to_str().unwrap(),
        "--report",
        report.to_str().unwrap(),
    ]);
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{out}\n{}", String::from_utf8_lossy(&o.stderr));
    assert!(out.contains("VIOLATION: p_obs_wlkwy -> p_obs_wlkwy'"), "{out}");
    assert!(out.contains("new skill move2: robot: assm -> wlkwy, robot: wlkwy -> load"), "{out}");
    assert!(out.contains("run finished: ok, 1 cycle completed"), "{out}");
    // A skill mend stops at its goal has not failed.
    assert!(out.contains("skill move2 stopped") && !out.contains("FAILED: stopped"), "{out}");
    let contents = mend_run::read_log(&log).unwrap();
    assert!(contents.truncated.is_none());
    let spec = contents
        .events
        .iter()
        .find_map(|e| match &e.kind {
            // Paths in a log are relative to its folder.
            mend_run::EventKind::SpecWritten { path } => Some(log.parent().unwrap().join(path)),
            _ => None,
        })
        .expect("the repaired spec is written");
    let text = std::fs::read_to_string(spec).unwrap();
    assert!(text.contains("move2"), "the written spec holds the new skill");
    let html = std::fs::read_to_string(&report).unwrap();
    assert!(html.contains("<svg") && html.contains("move2"));
    // The log replays to the same story.
    let o = mend_at_root(&["replay", log.to_str().unwrap()]);
    assert!(o.status.success());
    assert!(String::from_utf8_lossy(&o.stdout).contains("VIOLATION: p_obs_wlkwy -> p_obs_wlkwy'"));
}

#[test]
fn an_unrecoverable_run_exits_with_2_and_says_why() {
    let o = mend_at_root(&["run", "tests/data/run/example1_unrecoverable.toml"]);
    assert_eq!(o.status.code(), Some(2));
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(out.contains("UNRECOVERABLE: the current state {p_robot_assm, p_obs_assm} already violates"), "{out}");
}

#[test]
fn a_missing_scenario_is_an_error() {
    let o = mend_at_root(&["run", "examples/no_such.toml"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("no_such.toml"));
}

#[test]
fn a_crashed_run_resumes_from_its_last_repaired_spec() {
    let log = tmp("crash.jsonl");
    let o = mend_at_root(&["run", "examples/example1.toml", "--cycles", "1", "--log", log.to_str().unwrap()]);
    assert!(o.status.success());
    // The crash: everything after the repaired spec was written is lost, the
    // last line half-written.
    let text = std::fs::read_to_string(&log).unwrap();
    let keep: Vec<&str> =
        text.lines().take_while(|l| !l.contains("\"skill_started\"") || !l.contains("move2")).collect();
    assert!(keep.iter().any(|l| l.contains("spec_written")), "{text}");
    std::fs::write(&log, format!("{}\n{{\"t\":1.0,\"event\":\"ski", keep.join("\n"))).unwrap();
    let o = mend_at_root(&["run", "--resume", log.to_str().unwrap(), "--cycles", "1"]);
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{out}\n{}", String::from_utf8_lossy(&o.stderr));
    assert!(String::from_utf8_lossy(&o.stderr).contains("cut short"));
    // The new skill of the earlier repair is known and used again.
    assert!(out.contains("skill move2 started: assm -> wlkwy -> load"), "{out}");
    assert!(out.contains("run finished: ok"), "{out}");
    let events = mend_run::read_log(&log).unwrap().events;
    assert_eq!(
        events.iter().filter(|e| matches!(e.kind, mend_run::EventKind::RunStarted { .. })).count(),
        1,
        "the resumed run appends to the same log"
    );
    // A finished run has nothing to resume.
    let o = mend_at_root(&["run", "--resume", log.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("nothing to resume"));
}

#[test]
fn robot_adapters_are_chosen_with_a_clear_error() {
    let o = mend_at_root(&["run", "examples/example1.toml", "--robot", "ros"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("expected `sim`, `stdio` or `tcp:HOST:PORT`"));
    // Nobody listens on a port just bound and released.
    let port = std::net::TcpListener::bind("127.0.0.1:0").unwrap().local_addr().unwrap().port();
    let o = mend_at_root(&["run", "examples/example1.toml", "--robot", &format!("tcp:127.0.0.1:{port}")]);
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains(&format!("127.0.0.1:{port}")));
}

#[test]
fn a_robot_on_stdio_drives_example1_to_its_goal() {
    use std::io::{BufRead, BufReader, Write};
    use std::process::Stdio;
    let mut child = command()
        .args(["run", "examples/example1.toml", "--robot", "stdio", "--cycles", "1"])
        .current_dir(repo(""))
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut to_mend = child.stdin.take().unwrap();
    let from_mend = BufReader::new(child.stdout.take().unwrap());
    // A toy robot: it teleports along the regions of each skill, one region
    // per reading; the obstacle stays in the walkway.
    let mut t = 0.0;
    let mut at = "assm".to_string();
    let mut route: Vec<String> = Vec::new();
    let mut skill: Option<String> = None;
    let mut executed = Vec::new();
    for line in from_mend.lines() {
        let line = line.unwrap();
        let cmd: serde_json::Value = serde_json::from_str(&line).unwrap();
        let reply = match cmd["cmd"].as_str().unwrap() {
            "read" => {
                t += 0.5;
                if !route.is_empty() {
                    at = route.remove(0);
                }
                let status = match (&skill, route.is_empty()) {
                    (None, _) => "idle",
                    (Some(_), false) => "running",
                    (Some(_), true) => "finished",
                };
                serde_json::json!({
                    "time": t,
                    "inputs": [format!("p_robot_{at}"), "p_obs_wlkwy".to_string()],
                    "skill": { "name": skill.clone().unwrap_or_default(), "status": status },
                })
            }
            "execute" => {
                let regions: Vec<String> =
                    cmd["regions"].as_array().unwrap().iter().map(|r| r.as_str().unwrap().to_string()).collect();
                route = regions.into_iter().skip(1).collect();
                skill = Some(cmd["skill"].as_str().unwrap().to_string());
                executed.push(skill.clone().unwrap());
                serde_json::json!({ "ok": true })
            }
            "stop" => {
                route.clear();
                skill = None;
                serde_json::json!({ "ok": true })
            }
            "feasible" => serde_json::json!({ "feasible": null }),
            "bye" => break,
            other => panic!("unexpected command {other}"),
        };
        writeln!(to_mend, "{reply}").unwrap();
    }
    let out = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{err}");
    assert_eq!(executed, ["move1"], "{err}");
    assert_eq!(at, "load");
    assert!(err.contains("run finished: ok"), "{err}");
}

#[test]
fn cycles_cut_short_by_the_time_limit_say_so() {
    let o = mend_at_root(&["run", "examples/example1.toml", "--cycles", "1000"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("note: stopped at the time limit, 120 s of simulated time"), "{err}");
    assert!(err.contains("of the 1000 cycles asked for"), "{err}");
    // A run that completes its cycles says nothing of the kind.
    let o = mend_at_root(&["run", "examples/example1.toml", "--cycles", "1"]);
    assert!(!String::from_utf8_lossy(&o.stderr).contains("note: stopped"));
}

#[test]
fn a_wrong_command_line_has_its_own_exit_code() {
    let o = mend_at_root(&["run", "examples/example1.toml", "--no-such-flag"]);
    assert_eq!(o.status.code(), Some(64), "usage errors are not 2, which means unrecoverable");
    assert!(String::from_utf8_lossy(&o.stderr).contains("--no-such-flag"));
    let o = mend_at_root(&["--help"]);
    assert!(o.status.success());
    let help = String::from_utf8_lossy(&o.stdout);
    assert!(help.contains("Exit codes") && help.contains("64"), "{help}");
}

#[test]
fn outputs_never_overwrite_the_inputs() {
    let dir = common::temp_dir("no-overwrite");
    let scenario = dir.join("e1.toml");
    std::fs::copy(repo("examples/example1.toml"), &scenario).unwrap();
    let before = std::fs::read_to_string(&scenario).unwrap();
    let s = scenario.to_str().unwrap();
    for args in [vec!["run", s, "--log", s], vec!["run", s, "--report", s], vec!["compile", s, "-o", s]] {
        let o = common::mend(&args);
        assert_eq!(o.status.code(), Some(1), "{args:?}");
        assert!(String::from_utf8_lossy(&o.stderr).contains("that is an input of this command"), "{args:?}");
    }
    let log = dir.join("run.jsonl");
    let o = common::mend(&["run", s, "--log", log.to_str().unwrap(), "--report", log.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("both name"), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(std::fs::read_to_string(&scenario).unwrap(), before, "the scenario is intact");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn two_runs_given_one_log_refuse_the_second() {
    let dir = common::temp_dir("one-log");
    let log = dir.join("run.jsonl");
    let l = log.to_str().unwrap();
    let mut first = command()
        .args(["run", "examples/factory.toml", "--log", l])
        .current_dir(repo(""))
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let start = std::time::Instant::now();
    while std::fs::metadata(&log).map_or(true, |m| m.len() == 0) {
        assert!(start.elapsed().as_secs() < 60, "the first run never wrote its log");
        std::thread::sleep(std::time::Duration::from_millis(10));
    }
    let second = mend_at_root(&["run", "examples/factory.toml", "--log", l]);
    let _ = first.kill();
    let _ = first.wait();
    assert_eq!(second.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&second.stderr).contains("another mend run is writing this log"));
    assert!(mend_run::read_log(&log).unwrap().damaged.is_none(), "the first run's log stays readable");
    let _ = std::fs::remove_dir_all(&dir);
}

/// A task that cannot be guaranteed from the start says why, as `mend
/// synth --explain` does: which goal, from which state.
#[test]
fn a_task_unrealizable_from_the_start_is_explained() {
    let dir = common::temp_dir("unrealizable-start");
    let scenario = dir.join("blocked.toml");
    let text = std::fs::read_to_string(repo("examples/example1.toml")).unwrap();
    let blocked = text.replace(
        "obs = { category = \"uncontrollable\", type = \"mobile\", pose = [3.8, 0.5] }",
        "obs = { category = \"uncontrollable\", type = \"mobile\", at = \"aisle\" }",
    );
    assert_ne!(blocked, text);
    std::fs::write(&scenario, blocked).unwrap();
    let o = common::mend(&["run", scenario.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("unrealizable"), "{err}");
    assert!(err.contains("cannot be sure to reach its goal") && err.contains("`p_robot_load`"), "{err}");
    assert!(err.contains("p_obs_aisle=1"), "the state it happens from: {err}");
    let _ = std::fs::remove_dir_all(&dir);
}
