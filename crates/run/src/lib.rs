//! mend-run: the execution loop (Algorithm 1) against a `Robot` trait, the
//! JSON-lines event log and the HTML report.
//!
//! * [`events`]: the [`Event`]s of a run, plain data so a log does not
//!   depend on other crates' types;
//! * [`log`]: writing a log ([`EventLog`], one flushed line per event),
//!   reading it back ([`read_log`], tolerating a line cut short by a crash),
//!   [`write_atomically`] for the repaired spec, and what `--resume` needs
//!   ([`ResumePoint`]);
//! * [`timeline`]: the text timeline `mend run` and `mend replay` print;
//! * [`report`]: the self-contained HTML report ([`render_report`]);
//! * [`runner`]: the loop itself ([`run`]) against a [`Robot`], with
//!   [`SimRobot`] over the simulator, [`StdioRobot`] for a robot speaking
//!   JSON lines ([`stdio_robot`]) and [`feasible`] for repair's
//!   physical-feasibility hook.

#![warn(missing_docs)]

pub mod atomic;
pub mod events;
pub mod feasible;
pub mod log;
pub mod report;
pub mod robot;
pub mod runner;
pub mod sim_robot;
pub mod stdio_robot;
pub mod timeline;

pub use events::{Event, EventKind, NewSkillRecord, SkillDefinition, ViolatedAssumption, LOG_FORMAT};
pub use log::{
    content_hash, parse_log, read_log, recorded_path, write_atomically, CutRecovery, EventLog, LastStep, LogContents,
    LogError, ParseError, Recorder, ResumeError, ResumePoint,
};
pub use report::render_report;
pub use robot::{ReadingError, Robot, RobotError, SkillStatus};
pub use runner::{run, skill_from_record, Resume, RunError, RunOptions, RunStatus, RunSummary};
pub use sim_robot::{ReplayError, SimRobot};
pub use stdio_robot::{StdioError, StdioRobot, TcpRobot};
pub use timeline::{format_timeline, format_timeline_with, printable, TimelineOptions};
