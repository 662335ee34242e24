//! [`Robot`] over newline-delimited JSON, so a robot written in any language
//! (a ROS node in Python, a test script) can be driven by mend: over any
//! [`BufRead`] + [`Write`] pair ([`StdioRobot::new`]), mend's own stdin and
//! stdout ([`StdioRobot::stdio`]) or a TCP connection ([`TcpRobot::connect`]).
//!
//! # The protocol
//!
//! One JSON object per line, UTF-8, `\n`-terminated, in both directions.
//! mend sends a command and waits for exactly one reply line (blank lines
//! from the robot are skipped); the robot never speaks unasked. mend
//! numbers the lines it receives from 1, and every error names the line.
//!
//! Every command carries an `"id"`, 1, 2, 3, ... in the order sent, which
//! the robot should echo in its reply. A reply with an older id (sent
//! twice, or late) is passed over and logged as
//! [`EventKind::ReplyIgnored`]; one with an id not yet sent is an error.
//! A robot that never echoes ids works one command at a time: a line that
//! cannot answer the command (an acknowledgement where a reading is due,
//! a reading where an acknowledgement or a feasibility answer is due) is
//! passed over, but a repeated feasibility answer, or a reply after a line
//! mend could not read, cannot be told from the next command's answer.
//! Once the robot has echoed an id, every reply must.
//!
//! ## Commands (mend -> robot)
//!
//! * `{"cmd": "read"}`: give the next sensor reading. The robot replies
//!   when a new reading is available (after its next sensor update, e.g.
//!   10 Hz), not at once with the old one; mend's loop runs one step per
//!   reading.
//! * `{"cmd": "execute", "skill": "move2", "primitive": "move_base",
//!   "regions": ["assm", "wlkwy", "load"], "definition": {...}}`: start the
//!   skill, stopping whatever runs. What to do is spelled out from where the
//!   robot is now:
//!   * `"primitive": "move_base"`: `"regions"`, the floor regions to drive
//!     through in order, the first being where the base is;
//!   * `"primitive": "pick"`: `"object"` and `"from"` (the table it is on);
//!   * `"primitive": "place"`: `"object"` (held) and `"on"` (a table).
//!
//!   `"definition"` is the skill's symbolic definition, for skills repair
//!   creates at run time that the robot has never seen: `"initial"` (list of
//!   states the skill may start in), `"steps"` (list of `{"pre": state,
//!   "posts": [state, ...]}`) and `"finals"` (list of states). A state is the
//!   list of propositions it makes true (`["p_robot_wlkwy"]`); every other
//!   location of the same object is false in it.
//! * `{"cmd": "stop"}`: stop the current skill where it is.
//! * `{"cmd": "feasible", "object": "robot", "from": "assm", "to": "wlkwy",
//!   "pre": [...], "post": [...]}`: while repairing, could `object` move from
//!   `from` to `to` now (a motion planner's answer)? `pre`/`post` are the
//!   whole transition as states. Only asked for transitions that move one
//!   object and that the scenario's geometry allows.
//! * `{"cmd": "bye", "status": "ok"}`: the run is over (`status` is `ok`,
//!   `timeout`, `unrecoverable`, `stalled` or `error`). No reply; mend
//!   closes its end.
//!
//! ## Replies (robot -> mend)
//!
//! * to `execute` and `stop`: `{"ok": true}`, or `{"ok": false, "error":
//!   "why"}` when the robot cannot do it (a refused `execute` ends the run
//!   with that error; a refused `stop` is logged).
//! * to `feasible`: `{"feasible": true}`, `{"feasible": false}`, or
//!   `{"feasible": null}` when the robot cannot tell; mend then judges from
//!   the scenario's geometry alone. `{"ok": false, ...}` counts as `null`, so
//!   a robot may answer every command it does not implement that way.
//! * to `read`, a reading:
//!
//!   ```json
//!   {"time": 12.3,
//!    "poses": {"objects": {"robot": [4.6, 0.9], "obs": [3.0, 1.5]}, "ee": [4.6, 0.9, 0.8], "user_inputs": {"empty": true}},
//!    "skill": {"name": "move1", "status": "running"},
//!    "events": ["free text for the log"]}
//!   ```
//!
//!   * `time` (required): seconds since the run started, later in every
//!     reading; it is mend's clock ([`Robot::now`]). A reading with the
//!     last one's time is not new (a repeated line) and is a
//!     [`ReadingError`], so it never confirms a change.
//!   * `poses`: every object's position (`objects`; boxes ground the first
//!     coordinates they have), the end effector's (`ee`, when the scenario
//!     has one) and every user input's value. mend grounds them into
//!     propositions itself ([`mend_world::inverse_ground`]), so the robot
//!     reports physics, not symbols. Instead of `poses` the robot may send
//!     `"inputs": ["p_robot_assm", "p_obs_wlkwy", ...]`, the true
//!     propositions (each object in exactly one location). With neither,
//!     the reading counts as a sensor dropout. Not both.
//!   * `skill` (required): `status` is `idle` (nothing running, or stopped),
//!     `running`, `finished` or `failed` (then `reason` says why; mend
//!     restarts a failed skill a few times). `name` is the skill the status
//!     is about, by default the one last sent in `execute`.
//!   * `events` (optional): free text, logged as
//!     [`EventKind::RobotSaid`].
//!
//!   A robot that cannot read its sensors this time replies `{"ok": false,
//!   "error": "why"}`; mend logs it and asks again.
//!
//! Unknown fields are errors, so a misspelt field is reported instead of
//! silently ignored. A malformed reply, a reading that does not ground (an
//! object in no region or in two) or a dropout is a [`ReadingError`] (the
//! loop logs it and reads again, giving up after
//! [`crate::RunOptions::max_bad_readings`] in a row) or a [`RobotError`]
//! (which ends the run). When the robot closes the connection, a read or
//! write fails, a reply times out, a line exceeds 1 MiB or more than 100
//! lines in a row answer no command, the connection is broken for good:
//! every later command fails at once with the first error, and a reading
//! fails with [`ReadingError::Lost`], which ends the run.

mod chatter;
mod protocol;
mod reading;
mod timed;
mod transport;

pub use timed::TimedReader;

use crate::events::EventKind;
use crate::robot::{ReadingError, Robot, RobotError, SkillStatus};
use mend_sim::Action;
use mend_world::{InputState, Scenario, Skill, State};
use protocol::{execute_command, feasible_reply, true_props, Command, Expect, Numbered};
use std::collections::BTreeMap;
use std::io::{BufRead, BufReader, Stdout, Write};
use std::net::TcpStream;
use std::time::Duration;
use transport::quote;

/// Longest line accepted from the robot: a robot that never sends a newline
/// must not make mend buffer without bound.
pub const MAX_LINE: usize = 1 << 20;

/// The base's pose is logged on every region change and at least this often
/// (in readings) while a skill runs, as the simulator does, so the report
/// can draw the path.
const POSE_EVERY: u64 = 5;

/// How much of an offending line an error quotes.
const QUOTE: usize = 160;

/// Why talking to the robot failed.
#[derive(Debug, thiserror::Error)]
pub enum StdioError {
    /// The robot closed the connection between lines.
    #[error("the robot closed the connection after {lines} lines, while mend waited for {waiting}")]
    Closed {
        /// Lines received before.
        lines: u64,
        /// What mend waited for.
        waiting: String,
    },
    /// The robot closed the connection within a line.
    #[error("the robot closed the connection in the middle of line {line}, while mend waited for {waiting}")]
    CutShort {
        /// The line cut short, from 1.
        line: u64,
        /// What mend waited for.
        waiting: String,
    },
    /// No reply within the reply timeout.
    #[error("no reply from the robot within {seconds} s, while mend waited for {waiting}")]
    Timeout {
        /// The timeout, seconds.
        seconds: f64,
        /// What mend waited for.
        waiting: String,
    },
    /// A line longer than [`MAX_LINE`].
    #[error("robot line {line} ({waiting}) is longer than {MAX_LINE} bytes")]
    TooLong {
        /// The line, from 1.
        line: u64,
        /// What mend waited for.
        waiting: String,
    },
    /// Reading, writing or connecting failed.
    #[error("{doing}: {source}")]
    Io {
        /// What mend was doing.
        doing: String,
        /// What the system said.
        #[source]
        source: std::io::Error,
    },
    /// A line that is not the reply expected; the connection stays usable.
    #[error("robot line {line} ({waiting}): {message}; the line was `{quoted}`")]
    Malformed {
        /// The line, from 1.
        line: u64,
        /// What mend waited for.
        waiting: String,
        /// What is wrong with it.
        message: String,
        /// The start of the line.
        quoted: String,
    },
    /// Too many lines in a row answered no command sent: where the reply
    /// is, if it comes, cannot be told.
    #[error(
        "robot line {line} ({waiting}): more than {limit} lines in a row answer no command sent; the last: {last}"
    )]
    Unmatched {
        /// The last line read, from 1.
        line: u64,
        /// What mend waited for.
        waiting: String,
        /// Lines passed over before giving up.
        limit: u32,
        /// Why the last one answers no command.
        last: String,
    },
    /// An earlier error (the payload) left replies unmatched to commands.
    #[error("the connection to the robot is unusable after an earlier error: {0}")]
    Broken(String),
}

/// The JSON-lines robot over a TCP connection.
pub type TcpRobot = StdioRobot<BufReader<TcpStream>, TcpStream>;

/// A [`Robot`] on the other end of a JSON-lines connection (see the module
/// documentation for the protocol).
pub struct StdioRobot<R, W> {
    /// The scenario's geometry grounds the reported poses and spells out
    /// skills as regions to drive through.
    scenario: Scenario,
    reader: R,
    writer: W,
    /// Lines received so far.
    lines: u64,
    reply_timeout: Option<Duration>,
    /// Set by the first error after which replies can no longer be matched
    /// to commands.
    broken: Option<String>,
    time: f64,
    /// The last reading; `None` until the first `read`.
    reading: Option<Result<InputState, ReadingError>>,
    /// The last reading that grounded: where a skill starts from.
    last_good: Option<InputState>,
    status: SkillStatus,
    /// The skill last sent in `execute`, which a reading's status is about
    /// unless it names another.
    executing: Option<String>,
    /// A skill mend stopped: the robot reporting it failed or finished
    /// afterwards says nothing new.
    stopped: Option<String>,
    /// Each object's region when its pose was last seen.
    regions: BTreeMap<String, Option<String>>,
    since_pose: u64,
    /// Events of `execute`, `stop` and `transition_feasible` (which cannot
    /// return events), reported with the next `advance`.
    pending: Vec<EventKind>,
    /// The robot's own events kept so far (bounded).
    chatter: chatter::Chatter,
    /// The id of the last command sent.
    next_id: u64,
    /// The first line that echoed an id: from then on every reply must.
    echoes_ids: Option<u64>,
    /// Lines passed over as answering no command sent.
    ignored_lines: u64,
    /// The time of the last reading, which the next must be later than.
    last_time: Option<f64>,
}

impl<R: BufRead, W: Write> StdioRobot<R, W> {
    /// The robot that reads the robot's replies from `reader` and writes
    /// commands to `writer`. Nothing is sent until the loop asks.
    pub fn new(scenario: &Scenario, reader: R, writer: W) -> StdioRobot<R, W> {
        StdioRobot {
            scenario: scenario.clone(),
            reader,
            writer,
            lines: 0,
            reply_timeout: None,
            broken: None,
            time: 0.0,
            reading: None,
            last_good: None,
            status: SkillStatus::Idle,
            executing: None,
            stopped: None,
            regions: BTreeMap::new(),
            since_pose: 0,
            pending: Vec::new(),
            chatter: chatter::Chatter::default(),
            next_id: 0,
            echoes_ids: None,
            ignored_lines: 0,
            last_time: None,
        }
    }

    /// Ends the session: sends `{"cmd": "bye", "status": status}` and waits
    /// for no reply. `status` names how the run ended (`ok`, `timeout`,
    /// `unrecoverable`, `stalled`, `error`); the caller sends it after [`crate::run`]
    /// returns, because the [`Robot`] trait has no end of its own.
    pub fn bye(&mut self, status: &str) -> Result<(), RobotError> {
        self.next_id += 1;
        let command = Numbered { command: &Command::Bye { status }, id: self.next_id };
        self.send(&command, "bye").map_err(|e| RobotError(e.to_string()))
    }

    /// The reader and writer, e.g. to close a connection explicitly.
    pub fn into_inner(self) -> (R, W) {
        (self.reader, self.writer)
    }

    /// The number of lines received from the robot so far.
    pub fn lines_received(&self) -> u64 {
        self.lines
    }
}

impl StdioRobot<BufReader<TimedReader>, Stdout> {
    /// The robot on mend's own stdin (replies) and stdout (commands), for a
    /// robot program that starts mend as its child. Nothing else may then
    /// write to stdout. With `reply_timeout`, a reply that takes longer
    /// breaks the connection, as for [`TcpRobot::connect`].
    pub fn stdio(scenario: &Scenario, reply_timeout: Option<Duration>) -> Self {
        Self::timed(scenario, std::io::stdin(), std::io::stdout(), reply_timeout)
    }
}

impl<W: Write> StdioRobot<BufReader<TimedReader>, W> {
    /// The robot whose replies come from `reader` (a pipe, a socket without
    /// a timeout of its own), each waited for at most `reply_timeout`.
    pub fn timed(
        scenario: &Scenario,
        reader: impl std::io::Read + Send + 'static,
        writer: W,
        reply_timeout: Option<Duration>,
    ) -> Self {
        let mut robot = StdioRobot::new(scenario, BufReader::new(TimedReader::spawn(reader, reply_timeout)), writer);
        robot.reply_timeout = reply_timeout;
        robot
    }
}

impl TcpRobot {
    /// Connects to a robot listening at `addr` (`HOST:PORT`). With
    /// `reply_timeout`, a reply that takes longer breaks the connection
    /// (see the module documentation); a robot's `read` reply waits for its
    /// sensors, so the timeout must exceed its sensor period.
    pub fn connect(scenario: &Scenario, addr: &str, reply_timeout: Option<Duration>) -> Result<TcpRobot, StdioError> {
        let io = |doing: &str| {
            let doing = format!("{doing} {addr}");
            move |source| StdioError::Io { doing, source }
        };
        let stream = TcpStream::connect(addr).map_err(io("connecting to the robot at"))?;
        // One short line each way per step: Nagle's algorithm would hold
        // every command back waiting for the previous reply's ACK.
        stream.set_nodelay(true).map_err(io("configuring the connection to"))?;
        stream.set_read_timeout(reply_timeout).map_err(io("configuring the connection to"))?;
        // A robot that stops reading must not block a command forever either.
        stream.set_write_timeout(reply_timeout).map_err(io("configuring the connection to"))?;
        let reader = BufReader::new(stream.try_clone().map_err(io("configuring the connection to"))?);
        let mut robot = StdioRobot::new(scenario, reader, stream);
        robot.reply_timeout = reply_timeout;
        Ok(robot)
    }
}

impl<R: BufRead, W: Write> Robot for StdioRobot<R, W> {
    fn inputs(&mut self) -> Result<InputState, ReadingError> {
        if self.reading.is_none() {
            // The loop reads the sensors once before its first advance.
            let events = self.read_next();
            self.pending.extend(events);
        }
        match &self.reading {
            Some(r) => r.clone(),
            None => Err(ReadingError::Missing("the robot's first reading".into())),
        }
    }

    fn execute(&mut self, skill: &Skill) -> Result<(), RobotError> {
        let Some(current) = &self.last_good else {
            return Err(RobotError(format!(
                "cannot start `{}`: no usable reading from the robot yet, so where it starts is unknown",
                skill.name
            )));
        };
        let action = Action::from_skill(&self.scenario, skill, current).map_err(|e| RobotError(e.to_string()))?;
        let name = format!("execute {}", skill.name);
        let command = execute_command(skill, &action);
        match self.acknowledge(&command, &name) {
            Ok(Ok(())) => {}
            Ok(Err(why)) => return Err(RobotError(format!("the robot refused to execute `{}`: {why}", skill.name))),
            Err(e) => return Err(RobotError(e.to_string())),
        }
        if let SkillStatus::Running(old) = &self.status {
            self.pending.push(EventKind::SkillStopped { skill: old.clone() });
        }
        let (primitive, path, object, target) = match action {
            Action::Drive { regions } => ("move_base", regions, None, None),
            Action::Pick { object, from } => ("pick", Vec::new(), Some(object), Some(from)),
            Action::Place { object, on } => ("place", Vec::new(), Some(object), Some(on)),
        };
        self.pending.push(EventKind::SkillStarted {
            skill: skill.name.clone(),
            primitive: primitive.into(),
            path,
            object,
            target,
        });
        self.status = SkillStatus::Running(skill.name.clone());
        self.executing = Some(skill.name.clone());
        self.stopped = None;
        self.since_pose = 0;
        Ok(())
    }

    fn finished(&self) -> SkillStatus {
        self.status.clone()
    }

    fn stop(&mut self) {
        match self.acknowledge(&Command::Stop, "stop") {
            Ok(Ok(())) => {
                if let SkillStatus::Running(skill) = &self.status {
                    self.pending.push(EventKind::SkillStopped { skill: skill.clone() });
                }
                self.stopped = self.executing.clone();
                self.status = SkillStatus::Idle;
            }
            Ok(Err(why)) => self.pending.push(EventKind::RobotSaid { text: format!("the robot did not stop: {why}") }),
            // A broken connection also fails the next reading, which the
            // loop acts on; this only logs it.
            Err(e) => self.pending.push(EventKind::RobotSaid { text: format!("stop failed: {e}") }),
        }
    }

    fn advance(&mut self) -> Vec<EventKind> {
        let events = self.read_next();
        let mut out = std::mem::take(&mut self.pending);
        out.extend(events);
        out
    }

    fn now(&self) -> f64 {
        self.time
    }

    fn transition_feasible(&mut self, pre: &State, post: &State) -> Option<bool> {
        let (object, from, to) = single_move(&self.scenario, pre, post)?;
        let (pre, post) = (true_props(pre), true_props(post));
        let command = Command::Feasible { object: &object, from: &from, to: &to, pre, post };
        let name = "feasible";
        let (line, text, value) = match self.request(&command, name, Expect::Feasible) {
            Ok(r) => r,
            Err(e) => {
                self.pending.push(EventKind::RobotSaid { text: format!("feasibility query failed: {e}") });
                return None;
            }
        };
        match feasible_reply(&value) {
            Ok(answer) => answer,
            Err(message) => {
                let e = StdioError::Malformed {
                    line,
                    waiting: "the reply to `feasible`".into(),
                    message: format!("expected {{\"feasible\": true | false | null}}: {message}"),
                    quoted: quote(&text),
                };
                self.pending.push(EventKind::RobotSaid { text: format!("{e}; judged from the geometry instead") });
                None
            }
        }
    }
}

/// The one object a transition moves, with where from and where to.
fn single_move(scenario: &Scenario, pre: &State, post: &State) -> Option<(String, String, String)> {
    let at = |o: &mend_world::Object, s: &State| {
        let mut it = o.locations.iter().filter(|l| s.get(&o.prop(l)) == Some(true));
        match (it.next(), it.next()) {
            (Some(l), None) => Some(l.clone()),
            _ => None,
        }
    };
    let mut moves = scenario.objects.iter().filter_map(|o| {
        let (a, b) = (at(o, pre)?, at(o, post)?);
        (a != b).then(|| (o.name.clone(), a, b))
    });
    match (moves.next(), moves.next()) {
        (Some(m), None) => Some(m),
        _ => None,
    }
}
