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
    /// A box or a point given to the planner is not usable.
    #[error(transparent)]
    Geometry(#[from] GeometryError),
    /// The workspace is a segment or a point.
    #[error("the workspace bounds {bounds:?} enclose no area")]
    DegenerateWorkspace {
        /// The workspace bounds as given.
        bounds: PlaneBox,
    },
    /// A free region is a segment or a point.
    #[error("free region {index} ({region:?}) encloses no area: the base cannot drive in it")]
    DegenerateRegion {
        /// Its position among the free regions.
        index: usize,
        /// The region as given.
        region: PlaneBox,
    },
    /// A free region is not inside the workspace.
    #[error("free region {index} ({region:?}) reaches outside the workspace bounds {bounds:?}")]
    OutsideWorkspace {
        /// Its position among the free regions.
        index: usize,
        /// The region as given.
        region: PlaneBox,
        /// The workspace bounds.
        bounds: PlaneBox,
    },
    /// A [`crate::PrmConfig`] setting out of range.
    #[error("planner setting `{name}`: {message}")]
    Config {
        /// The setting's field name.
        name: &'static str,
        /// What is wrong with its value.
        message: String,
    },
    /// A query without regions to stay in.
    #[error("no allowed regions were given")]
    NoAllowedRegions,
    /// A route query without regions.
    #[error("the route names no regions")]
    EmptyRoute,
    /// The start of a query is outside the free space.
    #[error("start {point:?} is not in the allowed free space (outside the allowed regions or inside an obstacle)")]
    StartNotFree {
        /// The start point.
        point: Point,
    },
    /// The goal of a query is outside the free space.
    #[error("goal {point:?} is not in the allowed free space (outside the allowed regions or inside an obstacle)")]
    GoalNotFree {
        /// The goal point.
        point: Point,
    },
    /// A query region the roadmap was not built over.
    #[error("region {region:?} is not covered by the roadmap's free regions, so the roadmap has no samples there")]
    NotInRoadmap {
        /// The region asked about.
        region: PlaneBox,
    },
}

/// A scenario, option or request the simulator cannot work with.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum SimError {
    /// A `[simulator]` setting or a [`crate::SimOptions`] field out of range.
    #[error("simulator setting `{name}`: {message}")]
    Setting {
        /// The setting.
        name: String,
        /// What is wrong with its value.
        message: String,
    },
    /// An object the simulator cannot place or the arm cannot hold.
    #[error("object `{object}`: {message}")]
    Object {
        /// The object's name.
        object: String,
        /// What is wrong with it.
        message: String,
    },
    /// A region name the scenario does not define.
    #[error("region `{0}` is not defined in the scenario")]
    UnknownRegion(String),
    /// An object name the scenario does not define.
    #[error("object `{0}` is not defined in the scenario")]
    UnknownObject(String),
    /// A user input the scenario does not define.
    #[error("user input `{0}` is not defined in the scenario")]
    UnknownInput(String),
    /// A region of the wrong kind for the request (a table to drive in, a
    /// floor region to pick from).
    #[error("region `{region}` cannot be used here: {message}")]
    WrongRegion {
        /// The region's name.
        region: String,
        /// Why it cannot be used.
        message: String,
    },
    /// A drive in a scenario without a robot base.
    #[error("the scenario has no robot base (one controllable mobile object), so nothing can drive")]
    NoRobot,
    /// A drive in a scenario without floor boxes.
    #[error("the scenario has no floor regions with a box, so the base has nowhere to drive")]
    NoFloor,
    /// A skill that cannot become an [`crate::Action`].
    #[error("skill `{skill}`: {message}")]
    Skill {
        /// The skill's name.
        skill: String,
        /// What is wrong with it.
        message: String,
    },
    /// A disturbance of the script that names what does not exist or has a
    /// condition that does not parse.
    #[error("disturbance `{disturbance}`: {message}")]
    Disturbance {
        /// The disturbance's name.
        disturbance: String,
        /// What is wrong with it.
        message: String,
    },
    /// The motion planner refused the scenario's floor.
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
    NotAtStart {
        /// The first region of the route.
        expected: String,
        /// The region the base was in, if exactly one.
        actual: Option<String>,
    },
    /// The planner found no collision-free path through the route.
    #[error("no collision-free path through {}{}", route.join(" -> "), detail.as_ref().map(|d| format!(" ({d})")).unwrap_or_default())]
    NoPath {
        /// The route's regions.
        route: Vec<String>,
        /// The planner's reason, when it refused rather than found nothing.
        detail: Option<String>,
    },
    /// An obstacle moved onto the rest of the path (or onto the base) and no
    /// other path through the remaining route exists.
    #[error("an obstacle blocks the rest of the route {}", route.join(" -> "))]
    Blocked {
        /// The regions of the route still to drive through.
        route: Vec<String>,
    },
    /// Something moved the base while it was driving.
    #[error("the base was moved while driving")]
    Displaced,
    /// The base is not in a region the arm reaches `region` from.
    #[error("table `{region}` is out of reach: the base is in {base:?}, the arm reaches it from {}", reach.join(", "))]
    OutOfReach {
        /// The table.
        region: String,
        /// The region the base is in, if exactly one.
        base: Option<String>,
        /// The floor regions the table can be reached from.
        reach: Vec<String>,
    },
    /// The object to pick is not on the table.
    #[error("`{object}` is not in `{region}`")]
    NotThere {
        /// The object.
        object: String,
        /// The table.
        region: String,
    },
    /// A pick while the gripper holds something.
    #[error("the gripper already holds `{holding}`")]
    GripperFull {
        /// The object held.
        holding: String,
    },
    /// A place of an object the gripper does not hold.
    #[error("the gripper does not hold `{object}`")]
    NotHeld {
        /// The object to place.
        object: String,
    },
    /// A place on a table where another object is.
    #[error("`{region}` is occupied by `{by}`")]
    Occupied {
        /// The table.
        region: String,
        /// The object on it.
        by: String,
    },
    /// A fault injected through [`crate::SimOptions::faults`].
    #[error("injected fault: the skill fails after {:.0}% of it", fraction * 100.0)]
    Injected {
        /// How much of the skill was done, in `[0, 1]`.
        fraction: f64,
    },
}
