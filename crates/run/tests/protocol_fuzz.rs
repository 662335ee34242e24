//! The robot protocol under fire: a fake Example 1 robot whose replies are
//! repeated, answered late or not at all, delayed, or mixed with junk. mend
//! must never panic, never wait past its reply timeout, never take an
//! answer for another question and always leave a log that reads back.
//!
//! Sizes: `MEND_FUZZ_CASES` question sessions (default 24) and
//! `MEND_FUZZ_RUNS` whole runs (default 12); the seeds are the case numbers,
//! so a failure names the case that reproduces it.

mod fake_example1;

use fake_example1::{region_of, robot_at, FakeExample1, Report};
use mend_run::{Event, EventKind, EventLog, Robot, RunOptions, StdioRobot};
use mend_world::Scenario;
use serde_json::Value;
use std::collections::BTreeMap;
use std::io::BufReader;
use std::os::unix::net::UnixStream;
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

const TIMEOUT: Duration = Duration::from_millis(250);
const REGIONS: [&str; 4] = ["assm", "wlkwy", "aisle", "load"];

fn example1() -> Scenario {
    mend_world::load(&mend_test_support::example("example1.toml"), None).unwrap()
}

fn size(var: &str, default: u64) -> u64 {
    std::env::var(var).ok().and_then(|v| v.parse().ok()).unwrap_or(default)
}

/// xorshift64*: deterministic per seed, no dependency.
struct Rng(u64);

impl Rng {
    fn new(seed: u64) -> Rng {
        Rng(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1)
    }
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }
    fn chance(&mut self, p: f64) -> bool {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64 <= p
    }
    fn pick<'a, T>(&mut self, items: &'a [T]) -> &'a T {
        &items[(self.next() % items.len() as u64) as usize]
    }
}

/// What the fake robot really saw at each reading time (milliseconds):
/// the true propositions, sorted.
type Truth = Arc<Mutex<BTreeMap<u64, Vec<String>>>>;

fn ms(t: f64) -> u64 {
    (t * 1e3).round() as u64
}

/// The robot side's mischief, on the lines it writes for each reply.
struct Chaos {
    rng: Rng,
    /// Whether the robot echoes ids. Without them a repeated answer to
    /// `feasible`, or any reply after a line mend could not read, can be
    /// taken for the answer to the next command (the protocol says so):
    /// that robot writes no junk and repeats only other replies.
    ids: bool,
    last: Option<Vec<u8>>,
    truth: Truth,
}

const JUNK: [&[u8]; 5] = [b"garbage\n", b"{\"hello\": 1}\n", b"[]\n", b"\xff\xfe\n", b"\x1b[2J{\"ok\":\n"];

impl Chaos {
    fn mangle(&mut self, command: &Value, reply: &Value) -> Vec<Vec<u8>> {
        if let (Some(t), Some(objects)) = (reply["time"].as_f64(), reply["poses"]["objects"].as_object()) {
            let at = |o: &str| objects[o].as_array().map(|p| [p[0].as_f64().unwrap(), p[1].as_f64().unwrap()]);
            let mut props = vec![
                format!("p_obs_{}", region_of(at("obs").unwrap())),
                format!("p_robot_{}", region_of(at("robot").unwrap())),
            ];
            props.sort();
            self.truth.lock().unwrap().insert(ms(t), props);
        }
        let line = format!("{reply}\n").into_bytes();
        let safe = self.ids || command["cmd"] != "feasible";
        let mut out = Vec::new();
        if self.ids && self.rng.chance(0.05) {
            out.push(self.rng.pick(&JUNK).to_vec());
        }
        if safe && self.rng.chance(0.06) {
            out.extend(self.last.clone());
        }
        if self.rng.chance(0.05) {
            std::thread::sleep(TIMEOUT / 8);
        }
        let dropped = self.rng.chance(0.01);
        if !dropped {
            out.push(line.clone());
        }
        if safe && self.rng.chance(0.06) {
            out.push(line.clone());
        }
        self.last = Some(line);
        out
    }
}

/// The fake robot's thread and how to end its session.
struct Fake {
    thread: std::thread::JoinHandle<Vec<Value>>,
    close: Box<dyn FnOnce()>,
}

impl Fake {
    fn end(self) {
        (self.close)();
        self.thread.join().unwrap();
    }
}

/// mend's side of a connection to a chaotic fake robot, and the fake.
fn connect(
    seed: u64,
    ids: bool,
) -> (StdioRobot<BufReader<mend_run::stdio_robot::TimedReader>, UnixStream>, Truth, Fake) {
    let (ours, theirs) = UnixStream::pair().unwrap();
    let truth = Truth::default();
    let mut chaos = Chaos { rng: Rng::new(seed), ids, last: None, truth: truth.clone() };
    let fake = std::thread::spawn(move || {
        let mut fake = FakeExample1::new(Report::Poses);
        fake.echo_ids = ids;
        let reader = BufReader::new(theirs.try_clone().unwrap());
        fake.serve_with(reader, theirs, |c, r| chaos.mangle(c, r))
    });
    let robot = StdioRobot::timed(&example1(), ours.try_clone().unwrap(), ours.try_clone().unwrap(), Some(TIMEOUT));
    // mend's reader thread keeps its end open; closing it for good is what
    // tells the fake robot the session is over when `bye` could not.
    let close = move || {
        let _ = ours.shutdown(std::net::Shutdown::Both);
    };
    (robot, truth, Fake { thread: fake, close: Box::new(close) })
}

/// A reading mend took must be the robot's reading at that time.
fn check_reading(robot: &mut impl Robot, truth: &Truth, case: u64) {
    if let Ok(state) = robot.inputs() {
        let seen: Vec<String> = state.to_string().trim_matches(['{', '}']).split(", ").map(str::to_string).collect();
        let t = robot.now();
        assert_eq!(truth.lock().unwrap().get(&ms(t)), Some(&seen), "case {case}: the reading mend took at {t} s");
    }
}

#[test]
fn feasibility_answers_and_readings_always_go_to_their_own_question() {
    let (mut asked_total, mut answered_total) = (0, 0);
    for case in 0..size("MEND_FUZZ_CASES", 24) {
        let ids = case % 3 != 2;
        let (mut robot, truth, fake) = connect(case, ids);
        let mut rng = Rng::new(case ^ 0xfeed);
        let started = Instant::now();
        let (mut asked_here, mut answered) = (0, 0);
        check_reading(&mut robot, &truth, case);
        for _ in 0..40 {
            if rng.chance(0.6) {
                let to = *rng.pick(&REGIONS[1..]);
                let asked = Instant::now();
                asked_here += 1;
                let answer = robot.transition_feasible(&robot_at("assm"), &robot_at(to));
                assert!(asked.elapsed() < TIMEOUT * 4, "case {case}: a question took {:?}", asked.elapsed());
                // The fake's planner refuses the obstacle's region, wlkwy.
                if let Some(feasible) = answer {
                    assert_eq!(feasible, to != "wlkwy", "case {case}: the answer for assm -> {to}");
                    answered += 1;
                }
            } else {
                robot.advance();
                check_reading(&mut robot, &truth, case);
            }
        }
        drop(robot);
        fake.end();
        assert!(started.elapsed() < Duration::from_secs(30), "case {case}");
        asked_total += asked_here;
        answered_total += answered;
    }
    // Mischief is rare enough that most questions get their answer (the
    // rest met a dropped reply, junk in its place, or a broken connection):
    // the checks above did check something.
    assert!(answered_total * 2 > asked_total, "{answered_total} of {asked_total} answered");
}

#[test]
fn whole_runs_under_fire_end_cleanly_with_a_readable_log() {
    let dir = std::env::temp_dir().join(format!("mend-fuzz-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mut outcomes = BTreeMap::new();
    for case in 0..size("MEND_FUZZ_RUNS", 12) {
        let (mut robot, truth, fake) = connect(1000 + case, true);
        let path = dir.join(format!("run{case}.jsonl"));
        let mut log = EventLog::create(&path).unwrap();
        let mut events = Vec::new();
        let options = RunOptions { cycles: Some(1), until_time: 60.0, ..RunOptions::default() };
        let started = Instant::now();
        let result = mend_run::run(&example1(), &mut robot, &options, &mut |t, kind| {
            let e = Event::new(t, kind);
            log.write(&e).unwrap();
            events.push(e);
        });
        let status = match &result {
            Ok(s) => format!("{:?}", s.status),
            Err(_) => "error".to_string(),
        };
        let _ = robot.bye(if result.is_ok() { "ok" } else { "error" });
        drop(robot);
        fake.end();
        assert!(started.elapsed() < Duration::from_secs(60), "case {case}: {:?}", started.elapsed());
        drop(log);
        let read = mend_run::read_log(&path).unwrap();
        assert!(read.truncated.is_none() && read.damaged.is_none(), "case {case}");
        assert_eq!(read.events.len(), events.len(), "case {case}");
        assert!(matches!(read.events.last().map(|e| &e.kind), Some(EventKind::RunFinished { .. })), "case {case}");
        // Every step mend acted on is what the robot saw then.
        let truth = truth.lock().unwrap();
        for e in &events {
            if let EventKind::StepObserved { inputs, .. } = &e.kind {
                let mut seen = inputs.clone();
                seen.sort();
                assert_eq!(truth.get(&ms(e.t)), Some(&seen), "case {case}: the step at {} s", e.t);
            }
        }
        *outcomes.entry(status).or_insert(0) += 1;
    }
    std::fs::remove_dir_all(&dir).ok();
    eprintln!("outcomes: {outcomes:?}");
}
