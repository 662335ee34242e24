//! mend-sim: a deterministic kinematic simulator of a workspace and the
//! probabilistic-roadmap motion planner that decides whether a new symbolic
//! skill is physically feasible and produces its path.
//!
//! So far the planner is here ([`planner`]); the simulator follows with the
//! execution-loop issue. The geometry is the crate's own and 2-D (the base
//! drives in the plane): regions of the abstraction, axis-aligned boxes of 1
//! to 3 dimensions, are projected with [`Aabb::from_bounds`] (a 3-D region
//! keeps its footprint, a 1-D one spans the workspace along y).

pub mod error;
pub mod geometry;
pub mod path;
pub mod planner;

pub use error::{GeometryError, PlanError};
pub use geometry::{Aabb, Point};
pub use path::Path;
pub use planner::{check_transition, Feasibility, Prm, PrmConfig, Reason, Workspace};
