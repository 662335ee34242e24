//! The events of a run, as written to the JSON-lines log.
//!
//! Every line is one [`Event`]: the run's clock `t` (seconds of simulated or
//! robot time since the run started) and an `event` tag naming one of the
//! [`EventKind`] variants, with that variant's fields beside them:
//!
//! ```json
//! {"t":14.0,"event":"violation","x":["p_base_x4"],"y":["pick3"],"x_next":["p_base_x4"],"violated":[...]}
//! ```
//!
//! Fields are plain strings, numbers and lists, so a log stays readable by
//! later versions of mend and by other tools whatever the other crates'
//! types become; the execution loop converts its own types into them.
//! Recovery stage times (`ms`) are wall-clock milliseconds, unlike `t`.

use serde::{Deserialize, Serialize};

/// The version of the log format written into `run_started`; bump it when
/// a field changes meaning.
pub const LOG_FORMAT: u32 = 1;

/// One line of the log.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Event {
    /// Run time in seconds.
    pub t: f64,
    /// What happened.
    #[serde(flatten)]
    pub kind: EventKind,
}

impl Event {
    /// The event `kind` at run time `t`.
    pub fn new(t: f64, kind: EventKind) -> Event {
        Event { t, kind }
    }

    /// The `event` tag of this event's kind.
    pub fn name(&self) -> &'static str {
        self.kind.name()
    }
}

/// An environment safety assumption the monitor found violated.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ViolatedAssumption {
    /// The spec section, as written in the spec file (`ENV_TRANS_HARD`).
    pub section: String,
    /// The line in the spec file, when the formula came from one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub line: Option<u32>,
    /// The formula as written.
    pub text: String,
    /// The user's name for it, when the scenario gives one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
}

/// A skill repair added.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct NewSkillRecord {
    /// The skill's name (an output of the repaired spec).
    pub name: String,
    /// `mobile` or `manipulation`.
    pub skill_type: String,
    /// `move_base`, `pick`, `place`.
    pub primitive: String,
    /// One readable step per transition: `base: x2 -> x4`, `block: ee -> t0`.
    pub path: Vec<String>,
    /// The existing skill it was derived from.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub derived_from: Option<String>,
    /// Its full symbolic definition, so `mend run --resume` (or a robot
    /// adapter) can execute it without the repair that made it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub definition: Option<SkillDefinition>,
}

/// A partial assignment of inputs, `{"p_base_x2": true, "p_base_x4": false}`.
pub type PartialState = std::collections::BTreeMap<String, bool>;

/// A skill's states as partial assignments of inputs.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SkillDefinition {
    /// `move_base`, `pick` or `place`: how the robot executes it.
    pub primitive: String,
    /// `mobile` or `manipulation`.
    pub skill_type: String,
    /// The states it may start in.
    pub initial: Vec<PartialState>,
    /// Each intermediate state and the states it may lead to.
    pub steps: Vec<(PartialState, Vec<PartialState>)>,
    /// The states it ends in.
    pub finals: Vec<PartialState>,
}

/// What happened. The serialized tag is the variant's name in snake case.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "event", rename_all = "snake_case")]
pub enum EventKind {
    /// The first event of a run.
    RunStarted {
        /// The scenario's name.
        scenario: String,
        /// The scenario file, as given on the command line (replay loads
        /// it from there when no other is named).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        scenario_file: Option<String>,
        /// The spec the run starts from.
        spec: String,
        /// The simulator's seed.
        seed: u64,
        /// [`LOG_FORMAT`] of the writer.
        #[serde(default = "default_format")]
        format: u32,
        /// A digest of the scenario file's bytes (FNV-1a, 64 bits, hex), so
        /// `--resume` can tell that it is given the scenario of the log.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        scenario_hash: Option<String>,
    },
    /// One observed step of Algorithm 1: the inputs that are true after it,
    /// the outputs (skills) the strategy chose, and the strategy node.
    StepObserved {
        /// The step's number, from 1 (0 is the initial state).
        step: u64,
        /// The inputs true after it.
        inputs: Vec<String>,
        /// The outputs the strategy chose.
        outputs: Vec<String>,
        /// The strategy node reached.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        node: Option<u64>,
    },
    /// The robot was asked to execute a skill.
    SkillStarted {
        /// The skill's name.
        skill: String,
        /// `move_base`, `pick` or `place`.
        primitive: String,
        /// For a base move: the regions it goes through, in order.
        #[serde(default, skip_serializing_if = "Vec::is_empty")]
        path: Vec<String>,
        /// For a pick or place: the object and where it goes.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        object: Option<String>,
        /// For a pick or place: the table it is picked from or placed on.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        target: Option<String>,
    },
    /// The robot completed a skill.
    SkillFinished {
        /// The skill's name.
        skill: String,
    },
    /// mend stopped a skill on purpose (to start another, or for a
    /// recovery): not a failure.
    SkillStopped {
        /// The skill's name.
        skill: String,
    },
    /// The robot could not carry a skill out.
    SkillFailed {
        /// The skill's name.
        skill: String,
        /// Why, in the robot's words.
        reason: String,
    },
    /// Where an object is. The loop writes one for the robot base when it
    /// enters a region and at least every few steps while it moves (the
    /// report joins them into the robot's path), and one for any other
    /// object when it moves; nothing while everything stands still.
    Pose {
        /// The object.
        object: String,
        /// Its coordinates.
        position: Vec<f64>,
        /// The region the position grounds to, when it grounds to one.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        region: Option<String>,
    },
    /// A scripted disturbance fired.
    Disturbance {
        /// The disturbance's name in the scenario.
        name: String,
        /// Readable effects: `move stone -> t3`, `set empty = true`.
        effects: Vec<String>,
    },
    /// The monitor found the triplet `(x, y, x_next)` violating assumptions.
    Violation {
        /// The inputs true before the step.
        x: Vec<String>,
        /// The outputs true during it.
        y: Vec<String>,
        /// The inputs true after it.
        x_next: Vec<String>,
        /// The assumptions it violated.
        violated: Vec<ViolatedAssumption>,
        /// The skill whose execution it interrupted.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        interrupted: Option<String>,
    },
    /// Recovery relaxed the violated assumptions.
    Relaxation {
        /// The relaxed formulas, as printed back.
        relaxed: Vec<String>,
        /// Wall time, milliseconds.
        ms: f64,
    },
    /// The realizability check of the relaxed spec.
    Realizability {
        /// Whether the relaxed spec is realizable without new skills.
        realizable: bool,
        /// Wall time, milliseconds.
        ms: f64,
    },
    /// Repair added skills to make the relaxed spec realizable.
    Repair {
        /// The skills it added.
        new_skills: Vec<NewSkillRecord>,
        /// Wall time, milliseconds.
        ms: f64,
    },
    /// The strategy was synthesized anew from the recovered spec.
    Resynthesis {
        /// Wall time, milliseconds.
        ms: f64,
        /// Nodes of the new explicit strategy.
        nodes: u64,
    },
    /// The wall time of each stage of one recovery; a stage that did not run
    /// (no repair needed) is absent.
    RecoveryTimings {
        /// Relaxing the violated assumptions, milliseconds.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        relax_ms: Option<f64>,
        /// Checking the relaxed spec's realizability, milliseconds.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        realizability_ms: Option<f64>,
        /// Repairing it with new skills, milliseconds.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        repair_ms: Option<f64>,
        /// Synthesizing the new strategy, milliseconds.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        resynthesis_ms: Option<f64>,
        /// Verifying the new strategy, milliseconds.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        verify_ms: Option<f64>,
    },
    /// No relaxation or repair recovers from the violation: the run ends.
    Unrecoverable {
        /// Why.
        reason: String,
    },
    /// A reading the loop did not act on (a sensor dropout, a one-step
    /// flicker, a failed skill being retried): logged so a run can be
    /// understood, not acted on.
    ReadingSkipped {
        /// Why it was skipped.
        reason: String,
    },
    /// Free text from the robot (the `events` of a JSON-lines robot's
    /// reading), or a problem talking to it that no reading or command
    /// result could carry (a refused stop): logged, not acted on.
    RobotSaid {
        /// The text.
        text: String,
    },
    /// The current spec (with every repair so far) was written atomically;
    /// `mend run --resume` starts from the last one.
    SpecWritten {
        /// The file written.
        path: String,
    },
    /// The last event of a run.
    RunFinished {
        /// `ok`, `unrecoverable`, `timeout`, `stalled`, `error`, `interrupted`.
        status: String,
        /// Completed cycles of the task (every system goal met once).
        cycles: u64,
    },
    /// A line from a JSON-lines robot that answers no command sent (a
    /// repeated or late reply), passed over.
    ReplyIgnored {
        /// The robot's line, numbered from 1.
        line: u64,
        /// Why it answers no command.
        reason: String,
    },
    /// The run stopped on an error (the robot gone, a strategy that broke);
    /// `run_finished` with status `error` follows.
    RunFailed {
        /// The error.
        reason: String,
    },
    /// `mend run --resume` goes on with the run from here: what it
    /// continues from. A recovery whose violation the log holds but that
    /// was cut off before it committed (see [`crate::ResumePoint`]) is done
    /// again after this event.
    Resumed {
        /// The number of the last step observed before the cut.
        step: u64,
        /// Recoveries the run had completed (those logged before this
        /// event that count; a cut-off one is not among them).
        recoveries: usize,
        /// Task cycles completed before the cut.
        cycles: u64,
        /// The spec the run goes on with (as the log names it), `None`
        /// for the scenario's own.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        spec: Option<String>,
    },
    /// No input changed and no goal was met for longer than the slowest skill
    /// takes: the run ends (`stalled`) instead of idling to its time limit.
    Stalled {
        /// The strategy node the run stands at.
        node: u64,
        /// The skill that node asks for, if any.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        skill: Option<String>,
        /// What the robot last said of its skill: `idle`, `running S`,
        /// `finished S`, `failed S: why`.
        robot: String,
        /// The input changes the strategy waits for, one per successor of
        /// the node (`+p_cup_t4 -p_cup_ee`); empty when it has none.
        waiting_for: Vec<String>,
        /// How long nothing moved, seconds of robot time.
        seconds: f64,
    },
}

fn default_format() -> u32 {
    LOG_FORMAT
}

impl EventKind {
    /// The `event` tag.
    pub fn name(&self) -> &'static str {
        match self {
            EventKind::RunStarted { .. } => "run_started",
            EventKind::StepObserved { .. } => "step_observed",
            EventKind::SkillStarted { .. } => "skill_started",
            EventKind::SkillFinished { .. } => "skill_finished",
            EventKind::SkillStopped { .. } => "skill_stopped",
            EventKind::SkillFailed { .. } => "skill_failed",
            EventKind::Pose { .. } => "pose",
            EventKind::Disturbance { .. } => "disturbance",
            EventKind::Violation { .. } => "violation",
            EventKind::Relaxation { .. } => "relaxation",
            EventKind::Realizability { .. } => "realizability",
            EventKind::Repair { .. } => "repair",
            EventKind::Resynthesis { .. } => "resynthesis",
            EventKind::RecoveryTimings { .. } => "recovery_timings",
            EventKind::Unrecoverable { .. } => "unrecoverable",
            EventKind::ReadingSkipped { .. } => "reading_skipped",
            EventKind::RobotSaid { .. } => "robot_said",
            EventKind::SpecWritten { .. } => "spec_written",
            EventKind::RunFinished { .. } => "run_finished",
            EventKind::ReplyIgnored { .. } => "reply_ignored",
            EventKind::RunFailed { .. } => "run_failed",
            EventKind::Resumed { .. } => "resumed",
            EventKind::Stalled { .. } => "stalled",
        }
    }

    /// Whether this event is one stage of a recovery (it follows a
    /// violation and belongs to it).
    pub fn is_recovery_stage(&self) -> bool {
        matches!(
            self,
            EventKind::Relaxation { .. }
                | EventKind::Realizability { .. }
                | EventKind::Repair { .. }
                | EventKind::Resynthesis { .. }
                | EventKind::RecoveryTimings { .. }
                | EventKind::Unrecoverable { .. }
                | EventKind::SpecWritten { .. }
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_tag_and_time_sit_beside_the_fields() {
        let e = Event::new(
            12.5,
            EventKind::SkillStarted {
                skill: "move2".into(),
                primitive: "move_base".into(),
                path: vec!["x4".into(), "x2".into(), "x0".into()],
                object: None,
                target: None,
            },
        );
        let json = serde_json::to_string(&e).unwrap();
        assert_eq!(
            json,
            r#"{"t":12.5,"event":"skill_started","skill":"move2","primitive":"move_base","path":["x4","x2","x0"]}"#
        );
        assert_eq!(serde_json::from_str::<Event>(&json).unwrap(), e);
        assert_eq!(e.name(), "skill_started");
    }

    #[test]
    fn optional_fields_may_be_left_out_when_reading() {
        let e: Event =
            serde_json::from_str(r#"{"t":0,"event":"run_started","scenario":"f","spec":"f.s","seed":3}"#).unwrap();
        assert_eq!(
            e.kind,
            EventKind::RunStarted {
                scenario: "f".into(),
                scenario_file: None,
                spec: "f.s".into(),
                seed: 3,
                format: LOG_FORMAT,
                scenario_hash: None,
            }
        );
        let e: Event = serde_json::from_str(r#"{"t":1,"event":"recovery_timings","relax_ms":0.4}"#).unwrap();
        assert!(matches!(e.kind, EventKind::RecoveryTimings { relax_ms: Some(_), repair_ms: None, .. }));
    }

    #[test]
    fn unknown_tags_and_missing_fields_are_rejected() {
        assert!(serde_json::from_str::<Event>(r#"{"t":1,"event":"teleport"}"#).is_err());
        assert!(serde_json::from_str::<Event>(r#"{"t":1,"event":"skill_finished"}"#).is_err());
        assert!(serde_json::from_str::<Event>(r#"{"event":"skill_finished","skill":"a"}"#).is_err());
    }

    #[test]
    fn recovery_stages_are_the_events_after_a_violation() {
        assert!(EventKind::Relaxation { relaxed: vec![], ms: 0.1 }.is_recovery_stage());
        assert!(EventKind::SpecWritten { path: "s".into() }.is_recovery_stage());
        assert!(!EventKind::SkillFinished { skill: "a".into() }.is_recovery_stage());
    }
}
