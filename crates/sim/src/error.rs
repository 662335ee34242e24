//! Errors of the geometry and the motion planner. Every input a caller can
//! get wrong (a box, a point, a route, a setting) is reported here instead
//! of panicking, so a scenario with a typo cannot bring the run loop down.

use crate::geometry::{Aabb, Point};

/// A box or a point that is not usable as geometry.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum GeometryError {
    #[error("{what}: coordinates must be finite numbers, got {value:?}")]
    NotFinite { what: String, value: Vec<f64> },
    #[error("{what}: lower corner {min:?} is above upper corner {max:?}")]
    Inverted { what: String, min: Point, max: Point },
    #[error("{what}: a box has 1 to 3 dimensions, this one has {dims}")]
    Dimensions { what: String, dims: usize },
    #[error("a path needs at least one point")]
    EmptyPath,
}

/// Why the planner refused a request. "No path exists" is not an error: the
/// queries answer `None` (or an infeasible [`crate::planner::Feasibility`]).
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum PlanError {
    #[error(transparent)]
    Geometry(#[from] GeometryError),
    #[error("the workspace bounds {bounds:?} enclose no area")]
    DegenerateWorkspace { bounds: Aabb },
    #[error("free region {index} ({region:?}) encloses no area: the base cannot drive in it")]
    DegenerateRegion { index: usize, region: Aabb },
    #[error("free region {index} ({region:?}) reaches outside the workspace bounds {bounds:?}")]
    OutsideWorkspace { index: usize, region: Aabb, bounds: Aabb },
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
    NotInRoadmap { region: Aabb },
}
