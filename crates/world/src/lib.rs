//! mend-world: the robot abstraction of Section II-B of the paper.
//!
//! A [`Scenario`] holds what a robotics user knows: regions (boxes of a
//! type, plus robot-attached locations such as the end effector), objects
//! (controllable or not, mobile or manipulation, an initial placement), user
//! inputs, skills (initial preconditions, intermediate states, final
//! postconditions, and the primitive the runtime executes), the task, and
//! the settings of repair, grounding, the simulator and its disturbance
//! script. Scenarios come from the TOML format ([`load_scenario`]), from
//! env_repair's `files.json` folders ([`import_files_json`]) or from code.
//!
//! [`compile`] / [`compile_at`] generate the structuredslugsplus spec (the
//! encoding env_repair uses), and [`grounding`] maps poses to input states
//! and back.

#![warn(missing_docs)]

pub mod env_repair;
pub mod error;
pub mod generate;
pub mod geometry;
pub mod grounding;
pub mod model;
mod moves;
pub mod script;
pub mod spec_gen;
mod toml_format;
mod validate;

pub use env_repair::import_files_json;
pub use error::{ErrorKind, SourceRef, WorldError};
pub use geometry::Aabb;
pub use grounding::{inverse_ground, Grounding, GroundingError, GroundingProblem, Poses};
pub use model::{
    Category, GroundingSettings, InputState, Object, ObjectType, Placement, Primitive, Prop, Region, RegionType,
    RepairSettings, Scenario, Shape, Skill, SkillType, State, Step, Task, UserFormula, UserInput,
};
pub use script::{Disturbance, Effect, SimSettings, Target, Trigger};
pub use spec_gen::{compile, compile_at, CompiledSpec};
pub use toml_format::{load_scenario, parse_scenario};

use std::path::Path;

/// Loads a scenario: a `*.toml` scenario, or an env_repair `files.json`
/// (any `*.json`), whose relative paths are resolved under `base_dir`.
pub fn load(path: &Path, base_dir: Option<&Path>) -> Result<Scenario, WorldError> {
    match path.extension().and_then(|e| e.to_str()) {
        Some("json") => import_files_json(path, base_dir),
        _ => load_scenario(path),
    }
}
