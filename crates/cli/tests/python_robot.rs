//! The README's Python robot sketch, run as written: its code block with a
//! toy Example 1 robot appended (`tests/data/run/toy_example1_robot.py`)
//! listens on TCP, and `mend run --robot tcp:...` drives it through the
//! paper's violation and repair.

mod common;

use common::{arg, command, temp_dir};
use std::io::{BufRead, BufReader};
use std::process::{Command, Stdio};
use std::time::Duration;

/// The code block under README's "A robot side in Python".
fn readme_sketch() -> String {
    let readme = std::fs::read_to_string(mend_test_support::repo("README.md")).expect("README");
    let section = readme.split("### A robot side in Python").nth(1).expect("the Python section");
    let code = section.split("```python\n").nth(1).expect("a python block");
    code.split("```").next().expect("the block's end").to_string()
}

fn free_port() -> u16 {
    std::net::TcpListener::bind("127.0.0.1:0").and_then(|l| l.local_addr()).map(|a| a.port()).expect("a free port")
}

#[test]
fn the_readme_python_robot_recovers_example1_over_tcp() {
    if Command::new("python3").arg("--version").output().is_err() {
        eprintln!("skipped: python3 is not installed (.ci/run installs it)");
        return;
    }
    let dir = temp_dir("python-robot");
    let toy = std::fs::read_to_string(mend_test_support::repo("tests/data/run/toy_example1_robot.py")).expect("toy");
    let script = dir.join("robot.py");
    std::fs::write(&script, readme_sketch() + "\n" + &toy).expect("script");
    let port = free_port().to_string();
    let mut python = Command::new("python3")
        .args([arg(&script), &port])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("python starts");
    let mut said = BufReader::new(python.stdout.take().expect("piped")).lines();
    assert_eq!(said.next().and_then(Result::ok).as_deref(), Some("ready"));
    // `ready` comes just before the server listens: try a few times.
    let log = dir.join("run.jsonl");
    let mut run = None;
    for _ in 0..50 {
        let out = command()
            .current_dir(mend_test_support::repo(""))
            .args(["run", "examples/example1.toml", "--cycles", "1", "--robot", &format!("tcp:127.0.0.1:{port}")])
            .args(["--robot-timeout", "10", "--log", arg(&log)])
            .output()
            .expect("mend runs");
        let err = String::from_utf8_lossy(&out.stderr).into_owned();
        if err.contains("Connection refused") {
            std::thread::sleep(Duration::from_millis(100));
            continue;
        }
        run = Some((out.status.code(), String::from_utf8_lossy(&out.stdout).into_owned(), err));
        break;
    }
    let (code, timeline, err) = run.expect("mend connected to the Python robot");
    let bye = said.next().and_then(Result::ok);
    let _ = python.wait();
    assert_eq!(code, Some(0), "{timeline}\n{err}");
    assert_eq!(bye.as_deref(), Some("ok"), "the robot's last word");
    assert!(timeline.contains("robot: the obstacle moved into the aisle"), "{timeline}");
    assert!(timeline.contains("VIOLATION"), "{timeline}");
    assert!(timeline.contains("new skill move2"), "{timeline}");
    assert!(timeline.contains("run finished: ok, 1 cycle completed"), "{timeline}");
    let _ = std::fs::remove_dir_all(&dir);
}
