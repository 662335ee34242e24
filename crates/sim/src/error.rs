//! What can go wrong in the crate. Every input a caller can get wrong (a
//! box, a point, a route, a setting, a name) is reported instead of
//! panicking, so a scenario with a typo cannot bring the run loop down:
//! [`PlanError`] for the motion planner, [`SimError`] for requests that make
//! no sense for the scenario (a region that does not exist, a setting that
//! is not a number), and [`FailReason`] for skills that were started but
//! could not be carried out physically, which is an event of the run, not an
//! error of the caller. The geometry's own [`GeometryError`] lives with the
//! geometry it checks.

use serde::Serialize;

pub use crate::geometry::GeometryError;
use crate::geometry::{PlaneBox, Point};

/// Why the planner refused a request. "No path exists" is not an error: the
/// queries answer `None` (or an infeasible [`crate::planner::TransitionVerdict`]).
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum PlanError {
    #[error(transparent)]
    Geometry(#[from] GeometryError),
    #[error("the workspace bounds {bounds:?} enclose no area")]
    DegenerateWorkspace { bounds: PlaneBox },
    #[error("free region {index} ({region:?}) encloses no area: the base cannot drive in it")]
    DegenerateRegion { index: usize, region: PlaneBox },
    #[error("free region {index} ({region:?}) reaches outside the workspace bounds {bounds:?}")]
    OutsideWorkspace { index: usize, region: PlaneBox, bounds: PlaneBox },
    #[error("planner setting `{name}`: {message}")]
    Config { name: &'static str, message: String },
    #[error("no allowed regions were given")]
    NoAllowedRegions,
    #[error("the route names no regions")]
    EmptyRoute,
    #[error("start {point:?} is not in the allowed free space (outside the allowed regions or inside an obstacle)")]
    StartNotFree { point: Point },
    #[error("goal {point:?} is not in the allowed free space (outside the allowed regions or inside an obstacle)")]
    GoalNotFree { point: Point },
    #[error("region {region:?} is not covered by the roadmap's free regions, so the roadmap has no samples there")]
    NotInRoadmap { region: PlaneBox },
}

/// A scenario, option or request the simulator cannot work with.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum SimError {
    #[error("simulator setting `{name}`: {message}")]
    Setting { name: String, message: String },
    #[error("object `{object}`: {message}")]
    Object { object: String, message: String },
    #[error("region `{0}` is not defined in the scenario")]
    UnknownRegion(String),
    #[error("object `{0}` is not defined in the scenario")]
    UnknownObject(String),
    #[error("user input `{0}` is not defined in the scenario")]
    UnknownInput(String),
    #[error("region `{region}` cannot be used here: {message}")]
    WrongRegion { region: String, message: String },
    #[error("the scenario has no robot base (one controllable mobile object), so nothing can drive")]
    NoRobot,
    #[error("the scenario has no floor regions with a box, so the base has nowhere to drive")]
    NoFloor,
    #[error("skill `{skill}`: {message}")]
    Skill { skill: String, message: String },
    #[error("disturbance `{disturbance}`: {message}")]
    Disturbance { disturbance: String, message: String },
    #[error("motion planner: {0}")]
    Planner(#[from] PlanError),
}

/// Why a started skill failed.
#[derive(Clone, Debug, PartialEq, Serialize, thiserror::Error)]
#[serde(tag = "reason", rename_all = "snake_case")]
pub enum FailReason {
    /// The base was not in the first region of the route when the drive
    /// started.
    #[error("the base is in {actual:?}, not in `{expected}` where the route starts")]
    NotAtStart { expected: String, actual: Option<String> },
    /// The planner found no collision-free path through the route.
    #[error("no collision-free path through {}{}", route.join(" -> "), detail.as_ref().map(|d| format!(" ({d})")).unwrap_or_default())]
    NoPath { route: Vec<String>, detail: Option<String> },
    /// An obstacle moved onto the rest of the path (or onto the base) and no
    /// other path through the remaining route exists.
    #[error("an obstacle blocks the rest of the route {}", route.join(" -> "))]
    Blocked { route: Vec<String> },
    /// Something moved the base while it was driving.
    #[error("the base was moved while driving")]
    Displaced,
    /// The base is not in a region the arm reaches `region` from.
    #[error("table `{region}` is out of reach: the base is in {base:?}, the arm reaches it from {}", reach.join(", "))]
    OutOfReach { region: String, base: Option<String>, reach: Vec<String> },
    #[error("`{object}` is not in `{region}`")]
    NotThere { object: String, region: String },
    #[error("the gripper already holds `{holding}`")]
    GripperFull { holding: String },
    #[error("the gripper does not hold `{object}`")]
    NotHeld { object: String },
    #[error("`{region}` is occupied by `{by}`")]
    Occupied { region: String, by: String },
    /// A fault injected through [`crate::SimOptions::faults`].
    #[error("injected fault: the skill fails after {:.0}% of it", fraction * 100.0)]
    Injected { fraction: f64 },
}
