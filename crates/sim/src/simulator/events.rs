//! What the simulator reports: the events of a step and the state of the
//! last started skill.

use serde::Serialize;

use crate::action::Action;
use crate::error::FailReason;

/// Something that happened, at simulated time `time` (seconds).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SimEvent {
    pub time: f64,
    #[serde(flatten)]
    pub kind: SimEventKind,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(tag = "event", rename_all = "snake_case")]
pub enum SimEventKind {
    SkillStarted {
        skill: String,
        action: Action,
    },
    SkillFinished {
        skill: String,
    },
    SkillFailed {
        skill: String,
        reason: FailReason,
    },
    /// Stopped by [`Simulator::stop`], or by starting another skill.
    SkillStopped {
        skill: String,
    },
    /// An obstacle moved onto the planned path and a new path was found.
    Replanned {
        skill: String,
    },
    BaseLeft {
        region: String,
    },
    BaseEntered {
        region: String,
    },
    Picked {
        object: String,
        from: String,
    },
    Placed {
        object: String,
        on: String,
    },
    /// Disturbance number `index` of the script fired.
    DisturbanceFired {
        name: String,
        index: usize,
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
    Moved { object: String, pose: Vec<f64>, region: Option<String> },
    Set { input: String, value: bool },
}

/// The last started skill and how it is doing.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(tag = "state", rename_all = "snake_case")]
pub enum SkillState {
    Idle,
    Running { skill: String },
    Finished { skill: String },
    Failed { skill: String, reason: FailReason },
    Stopped { skill: String },
}
