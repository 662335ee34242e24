//! A reader that goes away (`mend ... | head`) never makes mend panic:
//! commands end quietly, and `mend run` keeps running to its end.

mod common;

use common::{arg, command, mend, temp_dir};
use std::io::{BufRead, BufReader, Read};
use std::process::{Child, Stdio};

/// Starts mend at the repository root with stdout piped, stderr captured.
fn spawn(args: &[&str]) -> Child {
    let root = mend_test_support::repo("");
    command().args(args).current_dir(root).stdout(Stdio::piped()).stderr(Stdio::piped()).spawn().expect("mend starts")
}

/// Waits for `child` and returns its exit code and stderr.
fn finish(child: Child) -> (Option<i32>, String) {
    let out = child.wait_with_output().expect("mend ends");
    (out.status.code(), String::from_utf8_lossy(&out.stderr).into_owned())
}

#[test]
fn a_command_whose_reader_goes_away_ends_quietly() {
    let dir = temp_dir("closed-stdout");
    let (scenario, spec) = (dir.join("w.toml"), dir.join("w.structuredslugsplus"));
    assert!(mend(&["gen", "--width", "10", "--height", "10", "-o", arg(&scenario)]).status.success());
    assert!(mend(&["compile", arg(&scenario), "-o", arg(&spec)]).status.success());
    // Hundreds of kilobytes: far more than a pipe holds.
    let mut child = spawn(&["convert", arg(&spec), "--to", "slugsin"]);
    let mut head = [0u8; 10];
    child.stdout.take().expect("piped").read_exact(&mut head).expect("the first bytes");
    let (code, err) = finish(child);
    assert_eq!(code, Some(0), "{err}");
    assert!(!err.contains("panicked") && !err.contains("Broken pipe"), "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_run_whose_reader_goes_away_runs_to_its_end() {
    let dir = temp_dir("closed-stdout-run");
    let log = dir.join("run.jsonl");
    let mut child = spawn(&["run", "examples/example1.toml", "--cycles", "1", "--log", arg(&log)]);
    let mut first = String::new();
    BufReader::new(child.stdout.take().expect("piped")).read_line(&mut first).expect("the first line");
    assert!(first.contains("run started"), "{first}");
    let (code, err) = finish(child);
    assert_eq!(code, Some(0), "{err}");
    assert!(!err.contains("panicked"), "{err}");
    assert!(err.contains("1 task cycle(s)"), "the run went on to its end: {err}");
    let contents = mend_run::read_log(&log).expect("a readable log");
    assert!(
        contents.events.iter().any(|e| matches!(e.kind, mend_run::EventKind::RunFinished { .. })),
        "the log ends with run_finished"
    );
    let _ = std::fs::remove_dir_all(&dir);
}
