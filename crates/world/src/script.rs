//! Simulator settings and the disturbance script: what the simulator (a
//! later stage) does to the world behind the robot's back, and when.

use crate::error::SourceRef;

/// Settings of the kinematic simulator.
#[derive(Clone, Debug, PartialEq)]
pub struct SimSettings {
    /// Simulation time step, seconds.
    pub dt: f64,
    /// Base speed, metres per second.
    pub base_speed: f64,
    /// Duration of one pick or place, seconds.
    pub arm_duration: f64,
    /// Stop a run after this much simulated time, seconds.
    pub max_time: f64,
    /// Seed of every random choice (motion planner samples).
    pub seed: u64,
    /// Where the end effector is relative to the base when holding an
    /// object (added to the base pose).
    pub ee_offset: Vec<f64>,
}

impl Default for SimSettings {
    fn default() -> Self {
        SimSettings { dt: 0.1, base_speed: 0.3, arm_duration: 2.0, max_time: 600.0, seed: 0, ee_offset: Vec::new() }
    }
}

/// When a disturbance fires: every given condition must hold; it fires on
/// the `occurrence`-th time they start holding together (and again on each
/// later time if `repeat`), `delay` seconds after that.
#[derive(Clone, Debug, PartialEq)]
pub struct Trigger {
    /// A skill being executed.
    pub skill: Option<String>,
    /// Only at the step the skill starts (else anywhere during it).
    pub at_start: bool,
    /// The robot base is in this region.
    pub robot_in: Option<String>,
    /// A structuredslugs formula over the current inputs.
    pub condition: Option<String>,
    /// Fire on this time the conditions start holding together (1: the first).
    pub occurrence: u32,
    /// Seconds between the conditions holding and the effects.
    pub delay: f64,
}

impl Default for Trigger {
    fn default() -> Self {
        Trigger { skill: None, at_start: false, robot_in: None, condition: None, occurrence: 1, delay: 0.0 }
    }
}

/// Where a moved object goes.
#[derive(Clone, Debug, PartialEq)]
pub enum Target {
    /// The centre of a region.
    Region(String),
    /// A pose.
    Pose(Vec<f64>),
}

#[derive(Clone, Debug, PartialEq)]
/// What a disturbance does.
pub enum Effect {
    /// Puts an object somewhere else.
    Move {
        /// The object.
        object: String,
        /// Where it goes.
        to: Target,
    },
    /// Sets a user input.
    Set {
        /// The user input.
        input: String,
        /// Its new value.
        value: bool,
    },
}

#[derive(Clone, Debug, PartialEq)]
/// Something that happens to the world behind the robot's back, when its
/// trigger holds.
pub struct Disturbance {
    /// The name, for reports.
    pub name: String,
    /// When it fires.
    pub trigger: Trigger,
    /// What it does, in order.
    pub effects: Vec<Effect>,
    /// Fire every time the trigger holds again (a user who keeps filling
    /// the cup), not only once.
    pub repeat: bool,
    /// Where it was written.
    pub source: Option<SourceRef>,
}
