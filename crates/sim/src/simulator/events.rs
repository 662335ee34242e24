//! What the simulator reports: the events of a step and the state of the
//! last started skill.

use serde::Serialize;

use crate::action::Action;
use crate::error::FailReason;

/// Something that happened, at simulated time `time` (seconds).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SimEvent {
    /// Simulated seconds since the start.
    pub time: f64,
    /// What happened.
    #[serde(flatten)]
    pub kind: SimEventKind,
}

/// What a [`SimEvent`] reports.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(tag = "event", rename_all = "snake_case")]
pub enum SimEventKind {
    /// A skill started executing `action`.
    SkillStarted {
        /// The skill's name.
        skill: String,
        /// What it does, spelled out from where the robot was.
        action: Action,
    },
    /// A skill completed its motion.
    SkillFinished {
        /// The skill's name.
        skill: String,
    },
    /// A started skill could not be carried out.
    SkillFailed {
        /// The skill's name.
        skill: String,
        /// Why.
        reason: FailReason,
    },
    /// Stopped by [`crate::Simulator::stop`], or by starting another skill.
    SkillStopped {
        /// The skill's name.
        skill: String,
    },
    /// An obstacle moved onto the planned path and a new path was found.
    Replanned {
        /// The drive's skill name.
        skill: String,
    },
    /// The base left a floor region.
    BaseLeft {
        /// The region left.
        region: String,
    },
    /// The base entered a floor region.
    BaseEntered {
        /// The region entered.
        region: String,
    },
    /// The arm picked an object.
    Picked {
        /// The object now held.
        object: String,
        /// The table it was on.
        from: String,
    },
    /// The arm placed the object it held.
    Placed {
        /// The object placed.
        object: String,
        /// The table it is on now.
        on: String,
    },
    /// Disturbance number `index` of the script fired.
    DisturbanceFired {
        /// The disturbance's name.
        name: String,
        /// Its position in the scenario's script.
        index: usize,
        /// What it did.
        effects: Vec<Applied>,
    },
    /// Simulated time reached the scenario's `max_time` (the simulator
    /// keeps going if asked).
    TimeLimit,
}

/// One effect of a disturbance, as carried out.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(tag = "effect", rename_all = "snake_case")]
pub enum Applied {
    /// An object was put somewhere.
    Moved {
        /// The object.
        object: String,
        /// Its new pose.
        pose: Vec<f64>,
        /// The region it was put in, when the script named one (rather
        /// than a pose).
        region: Option<String>,
    },
    /// A user input was set.
    Set {
        /// The input.
        input: String,
        /// Its new value.
        value: bool,
    },
}

/// The last started skill and how it is doing.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(tag = "state", rename_all = "snake_case")]
pub enum SkillState {
    /// No skill was started yet.
    Idle,
    /// The skill is being executed.
    Running {
        /// The skill's name.
        skill: String,
    },
    /// The skill completed.
    Finished {
        /// The skill's name.
        skill: String,
    },
    /// The skill failed.
    Failed {
        /// The skill's name.
        skill: String,
        /// Why.
        reason: FailReason,
    },
    /// The skill was stopped before it completed.
    Stopped {
        /// The skill's name.
        skill: String,
    },
}
