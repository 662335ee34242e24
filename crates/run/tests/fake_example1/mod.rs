//! Example 1 as a robot outside mend knows it, answering mend's JSON-lines
//! commands: shared by the protocol tests and the protocol fuzz test.

#![allow(dead_code)]

use serde_json::{json, Value};
use std::io::{BufRead, Write};

/// How the fake robot reports where things are.
#[derive(Clone, Copy, PartialEq)]
pub enum Report {
    Poses,
    Inputs,
}

/// Example 1 as a robot outside mend knows it: its own map of the floor,
/// a base that drives at 0.6 m/s between region centres, an obstacle that
/// moves from the walkway into the aisle as soon as move1 starts (the
/// paper's violation), a motion planner that refuses the obstacle's region.
pub struct FakeExample1 {
    report: Report,
    pub time: f64,
    pub base: [f64; 2],
    pub obs: [f64; 2],
    route: Vec<[f64; 2]>,
    goal: Option<String>,
    skill: Option<String>,
    status: &'static str,
    disturbed: bool,
    said: Vec<String>,
    /// Whether replies echo the command's `id`.
    pub echo_ids: bool,
    /// Reads answered "no reading yet" before the first real one.
    pub dropouts_first: u32,
}

const REGIONS: [(&str, [f64; 4]); 4] = [
    ("assm", [4.0, 6.0, 0.0, 2.0]),
    ("aisle", [2.0, 4.0, 1.0, 2.0]),
    ("wlkwy", [2.0, 4.0, 0.0, 1.0]),
    ("load", [0.0, 2.0, 0.0, 2.0]),
];
pub const DT: f64 = 0.5;
const SPEED: f64 = 0.6;

/// The state with the robot in `region` and in no other floor region.
pub fn robot_at(region: &str) -> mend_world::State {
    let mut s = mend_world::State::new();
    for (r, _) in REGIONS {
        s.set(format!("p_robot_{r}"), r == region);
    }
    s
}

pub fn centre(region: &str) -> Option<[f64; 2]> {
    REGIONS.iter().find(|(n, _)| *n == region).map(|(_, b)| [(b[0] + b[1]) / 2.0, (b[2] + b[3]) / 2.0])
}

pub fn region_of(p: [f64; 2]) -> &'static str {
    REGIONS.iter().find(|(_, b)| p[0] > b[0] && p[0] < b[1] && p[1] > b[2] && p[1] < b[3]).map_or("nowhere", |(n, _)| n)
}

impl FakeExample1 {
    pub fn new(report: Report) -> Self {
        FakeExample1 {
            report,
            time: 0.0,
            base: [5.0, 1.0],
            obs: [3.8, 0.5],
            route: Vec::new(),
            goal: None,
            skill: None,
            status: "idle",
            disturbed: false,
            said: Vec::new(),
            echo_ids: false,
            dropouts_first: 0,
        }
    }

    fn step(&mut self) {
        self.time += DT;
        if self.status == "running" {
            let mut budget = SPEED * DT;
            while budget > 0.0 && !self.route.is_empty() {
                let to = self.route[0];
                let (dx, dy) = (to[0] - self.base[0], to[1] - self.base[1]);
                let d = (dx * dx + dy * dy).sqrt();
                if d <= budget {
                    self.base = to;
                    self.route.remove(0);
                    budget -= d;
                } else {
                    self.base = [self.base[0] + dx / d * budget, self.base[1] + dy / d * budget];
                    budget = 0.0;
                }
            }
            // A move is done on arrival in its last region; the rest of
            // the way to the centre is the robot's own business.
            if self.goal.as_deref().is_some_and(|g| g == region_of(self.base)) {
                self.route.clear();
                self.status = "finished";
            }
        }
        if !self.disturbed && self.skill.as_deref() == Some("move1") && region_of(self.base) == "assm" {
            self.obs = centre("aisle").unwrap();
            self.disturbed = true;
            self.said.push("the obstacle moved into the aisle".into());
        }
    }

    fn reading(&mut self) -> Value {
        let mut r = json!({
            "time": self.time,
            "skill": {"name": self.skill, "status": self.status},
            "events": std::mem::take(&mut self.said),
        });
        match self.report {
            Report::Poses => r["poses"] = json!({"objects": {"robot": self.base, "obs": self.obs}}),
            Report::Inputs => {
                r["inputs"] =
                    json!([format!("p_robot_{}", region_of(self.base)), format!("p_obs_{}", region_of(self.obs))])
            }
        }
        r
    }

    pub fn reply(&mut self, command: &Value) -> Option<Value> {
        let mut reply = self.answer(command)?;
        if self.echo_ids {
            reply["id"] = command["id"].clone();
        }
        Some(reply)
    }

    fn answer(&mut self, command: &Value) -> Option<Value> {
        match command["cmd"].as_str() {
            Some("read") if self.dropouts_first > 0 => {
                self.dropouts_first -= 1;
                Some(json!({"ok": false, "error": "camera warming up"}))
            }
            Some("read") => {
                self.step();
                Some(self.reading())
            }
            Some("execute") => {
                let regions: Vec<&str> = command["regions"].as_array()?.iter().filter_map(Value::as_str).collect();
                if regions.first() != Some(&region_of(self.base)) {
                    return Some(json!({"ok": false, "error": "the route does not start where I am"}));
                }
                self.route = regions[1..].iter().filter_map(|r| centre(r)).collect();
                self.goal = regions.last().map(|r| r.to_string());
                self.skill = command["skill"].as_str().map(str::to_string);
                self.status = "running";
                Some(json!({"ok": true}))
            }
            Some("stop") => {
                self.route.clear();
                self.status = "idle";
                Some(json!({"ok": true}))
            }
            Some("feasible") => Some(json!({"feasible": command["to"].as_str() != Some(region_of(self.obs))})),
            Some("bye") => None,
            _ => Some(json!({"ok": false, "error": "unknown command"})),
        }
    }

    /// Answers until `bye` or the end of the connection; every command received.
    pub fn serve(self, reader: impl BufRead, writer: impl Write) -> Vec<Value> {
        self.serve_with(reader, writer, |_, reply| vec![format!("{reply}\n").into_bytes()])
    }

    /// Answers as [`FakeExample1::serve`] does, writing for each command
    /// the lines `mangle` makes of its reply (none, the reply twice, junk
    /// before it, ...).
    pub fn serve_with(
        mut self,
        reader: impl BufRead,
        mut writer: impl Write,
        mut mangle: impl FnMut(&Value, &Value) -> Vec<Vec<u8>>,
    ) -> Vec<Value> {
        let mut received = Vec::new();
        for line in reader.lines() {
            let Ok(line) = line else { break };
            let command: Value = serde_json::from_str(&line).unwrap();
            let reply = self.reply(&command);
            let Some(reply) = reply else {
                received.push(command);
                break;
            };
            // One write per reply: a line split over two TCP segments
            // would wait for a delayed ACK.
            let bytes = mangle(&command, &reply).concat();
            received.push(command);
            if writer.write_all(&bytes).and_then(|()| writer.flush()).is_err() {
                break;
            }
        }
        received
    }
}
