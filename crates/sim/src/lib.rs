//! mend-sim: a deterministic kinematic simulator of a `mend-world`
//! scenario and the probabilistic-roadmap motion planner that drives it and
//! decides whether a new symbolic skill is physically feasible.
//!
//! - [`Simulator`]: fixed time steps; the base drives along planned paths at
//!   the scenario's speed, the arm picks and places in a set time, objects
//!   sit in regions or in the end effector, user inputs change, and the
//!   scenario's disturbance script moves objects and sets inputs. What it
//!   executes is an [`Action`] (a primitive with its regions or object),
//!   derived from a scenario skill or from the transitions of a skill repair
//!   created at run time. Sensor noise, dropouts and injected faults are
//!   [`SimOptions`].
//! - [`TransitionChecker`]: repair's physical-feasibility hook.
//! - [`planner`]: the PRM. The geometry is the crate's own and 2-D (the base
//!   drives in the plane): regions of the abstraction, axis-aligned boxes of
//!   1 to 3 dimensions, are projected with [`PlaneBox::from_bounds`] (a 3-D
//!   region keeps its footprint, a 1-D one spans the workspace along y).

#![warn(missing_docs)]

pub mod action;
pub mod error;
pub mod feasibility;
pub mod geometry;
pub mod planner;
pub mod polyline;
mod scene;
mod script;
pub mod sensing;
pub mod simulator;

pub use action::Action;
pub use error::{FailReason, GeometryError, PlanError, SimError};
pub use feasibility::TransitionChecker;
pub use geometry::{PlaneBox, Point};
pub use planner::{check_transition, Prm, PrmConfig, Reason, TransitionVerdict, Workspace};
pub use polyline::Polyline;
pub use sensing::{Fault, Noise, SimOptions};
pub use simulator::{Applied, SimEvent, SimEventKind, Simulator, SkillState};
