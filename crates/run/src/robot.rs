//! The adapter point between the execution loop and a robot: the loop only
//! reads inputs, starts and stops skills, and lets time pass. The simulator
//! implements it ([`crate::SimRobot`]); a real robot implements it over its
//! own middleware (or speaks the JSON-lines protocol of `mend run --robot`).

use crate::events::EventKind;
use mend_world::{InputState, Skill, State};

/// Where the robot's current skill stands.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum SkillStatus {
    /// No skill was started, or the last one was stopped.
    Idle,
    /// The named skill is being executed.
    Running(String),
    /// The named skill completed.
    Finished(String),
    /// A started skill could not be carried out.
    Failed {
        /// The skill's name.
        skill: String,
        /// Why, in the robot's words.
        reason: String,
    },
}

/// A sensor reading that could not be turned into an input state.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum ReadingError {
    /// Some readings are missing this step (a dropout).
    #[error("no reading for {0}")]
    Missing(String),
    /// The poses do not ground to one input state (an object in no region
    /// or in two).
    #[error("{0}")]
    Ungroundable(String),
    /// The sensors are gone for good (the robot's connection broke): no
    /// later reading can succeed.
    #[error("{0}")]
    Lost(String),
}

/// The robot could not be asked to do something (not a physical failure:
/// those are reported through [`SkillStatus::Failed`]).
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("{0}")]
pub struct RobotError(pub String);

/// What the loop needs of a robot: sensors, skills, a clock, and
/// optionally a motion planner's judgement of new transitions.
pub trait Robot {
    /// The input state the sensors give now (inverse grounding).
    fn inputs(&mut self) -> Result<InputState, ReadingError>;
    /// Starts `skill` (a scenario skill or one added by repair), stopping
    /// whatever runs.
    fn execute(&mut self, skill: &Skill) -> Result<(), RobotError>;
    /// The state of the current skill.
    fn finished(&self) -> SkillStatus;
    /// Stops the current skill where it is.
    fn stop(&mut self);
    /// Lets time pass until the next reading (one simulator step; a real
    /// robot waits for its sensors). Returns what happened, for the log.
    fn advance(&mut self) -> Vec<EventKind>;
    /// Seconds since the run started.
    fn now(&self) -> f64;
    /// Whether the transition `pre -> post` of a proposed new skill is
    /// physically possible now (a motion planner's answer); `None` when the
    /// robot cannot tell, and the loop falls back to the scenario's geometry.
    fn transition_feasible(&mut self, _pre: &State, _post: &State) -> Option<bool> {
        None
    }
}
