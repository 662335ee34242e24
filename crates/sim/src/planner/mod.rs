//! The motion planner: a probabilistic roadmap (Kavraki et al., 1996) over
//! the free regions of the workspace, as the paper uses it to implement new
//! symbolic skills physically (Section IV, Repair).
//!
//! It serves two callers:
//! - the simulator, which drives the base along a skill's region sequence
//!   ([`Prm::path_through`]) or between two poses ([`Prm::path`]);
//! - repair, which asks whether a new transition `from -> to` is physically
//!   feasible ([`Prm::feasible`]): it is when a collision-free path exists
//!   that stays within the two regions it connects.
//!
//! The base is a point in the plane: the regions given to the planner are
//! where its reference point may be. To account for the base's footprint, a
//! caller grows the obstacles by the base's radius ([`PlaneBox::inflate`]).
//! Regions of other dimensions are projected with [`PlaneBox::from_bounds`].
//!
//! Obstacles come in three layers, all closed boxes a path may not touch:
//! those given at build time (samples inside them are never made), those of
//! the moment ([`Prm::set_obstacles`], e.g. regions an obstacle object
//! occupies now) and those of a single feasibility question. Only the first
//! are baked into the roadmap; the others are checked lazily during each
//! query, so moving an obstacle costs nothing until the next query.
//!
//! Everything is deterministic: the samples come from a `ChaCha8Rng` seeded
//! with [`PrmConfig::seed`], and all collections are vectors filled in a
//! fixed order, so the same inputs and seed give the same roadmap and paths.

mod roadmap;
mod search;

use std::fmt;

use serde::{Deserialize, Serialize};

use crate::error::PlanError;
use crate::geometry::{box_covered, validate_point, Contact, PlaneBox, Point, UnionTolerance};
use crate::polyline::Polyline;
use roadmap::{BuildInput, Roadmap};
use search::{solve, Problem, Stage, Target};

/// The plane the base drives in.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Workspace {
    /// The outer bounds; every free region must lie inside.
    pub bounds: PlaneBox,
    /// Boxes the base may drive in (the floor regions). Empty means the
    /// whole of `bounds` is free.
    pub regions: Vec<PlaneBox>,
    /// Boxes the base may never touch (e.g. a region holding an obstacle
    /// object that does not move).
    pub obstacles: Vec<PlaneBox>,
}

/// Settings of the roadmap. The defaults suit a handful of regions of
/// similar size; raise `samples` for large cluttered workspaces.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PrmConfig {
    /// Seed of the sampling: the same seed builds the same roadmap.
    pub seed: u64,
    /// Random samples over all free regions, shared out by area.
    pub samples: usize,
    /// Random samples every region gets at least, however small.
    pub min_samples_per_region: usize,
    /// Evenly spaced samples on each face two regions share (and random
    /// ones in each overlap): where narrow passages between regions are.
    pub face_samples: usize,
    /// Edges from each node to this many nearest nodes, in its own region
    /// and in each adjacent region.
    pub neighbors: usize,
    /// Half-width of the square around a point where an edge passes from one
    /// region into another that must lie in the allowed regions: no edge
    /// slips between regions meeting only at a corner, or through a shared
    /// face shorter than twice this. `None`: 1e-6 of the workspace diagonal.
    pub junction_margin: Option<f64>,
    /// Shortcut the found paths.
    pub smooth: bool,
}

impl Default for PrmConfig {
    fn default() -> Self {
        PrmConfig {
            seed: 0,
            samples: 400,
            min_samples_per_region: 30,
            face_samples: 9,
            neighbors: 10,
            junction_margin: None,
            smooth: true,
        }
    }
}

/// Why a transition is, or is not, feasible.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Reason {
    /// A path was found.
    PathFound,
    /// The two regions do not touch: no path can stay within them.
    Disjoint,
    /// The regions meet only at a corner, which the base cannot pass.
    CornerOnly,
    /// The start pose (or all of the source region) is inside an obstacle.
    StartBlocked,
    /// The part of the target region outside the source is covered by
    /// obstacles.
    GoalBlocked,
    /// The roadmap has no collision-free path within the two regions.
    NoPath,
}

impl fmt::Display for Reason {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Reason::PathFound => "a collision-free path within the two regions exists",
            Reason::Disjoint => "the regions do not touch",
            Reason::CornerOnly => "the regions meet only at a corner",
            Reason::StartBlocked => "the start is inside an obstacle",
            Reason::GoalBlocked => "the target region is covered by obstacles",
            Reason::NoPath => "no collision-free path stays within the two regions",
        })
    }
}

/// The planner's answer to repair's question about one new transition.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TransitionVerdict {
    /// Whether the base can drive from the source region into the target.
    pub feasible: bool,
    /// The path that makes it feasible, ending inside the target region
    /// and outside the source region.
    pub path: Option<Polyline>,
    /// Why it is feasible or not.
    pub reason: Reason,
}

impl TransitionVerdict {
    fn no(reason: Reason) -> TransitionVerdict {
        TransitionVerdict { feasible: false, path: None, reason }
    }
}

/// A probabilistic roadmap over a workspace's free regions.
#[derive(Clone, Debug)]
pub struct Prm {
    workspace: Workspace,
    config: PrmConfig,
    tol: UnionTolerance,
    /// How far off an obstacle's corners the extra nodes around it lie.
    clearance: f64,
    roadmap: Roadmap,
    current: Vec<PlaneBox>,
}

const MAX_SAMPLES: usize = 1_000_000;

fn check_config(c: &PrmConfig) -> Result<(), PlanError> {
    let bad = |name, message: &str| Err(PlanError::Config { name, message: message.to_string() });
    if c.neighbors == 0 {
        return bad("neighbors", "must be at least 1");
    }
    if c.samples > MAX_SAMPLES || c.min_samples_per_region > MAX_SAMPLES || c.face_samples > MAX_SAMPLES {
        return bad("samples", "sample counts are limited to 1000000");
    }
    if let Some(m) = c.junction_margin {
        if !(m.is_finite() && m > 0.0) {
            return bad("junction_margin", "must be a positive number");
        }
    }
    Ok(())
}

fn check_workspace(ws: &mut Workspace, eps: f64) -> Result<(), PlanError> {
    if ws.regions.is_empty() {
        ws.regions.push(ws.bounds);
    }
    for (index, r) in ws.regions.iter().enumerate() {
        r.validate(&format!("free region {index}"))?;
        if r.width() <= eps || r.height() <= eps {
            return Err(PlanError::DegenerateRegion { index, region: *r });
        }
        if !ws.bounds.contains_box(r, eps) {
            return Err(PlanError::OutsideWorkspace { index, region: *r, bounds: ws.bounds });
        }
    }
    for (index, o) in ws.obstacles.iter().enumerate() {
        o.validate(&format!("obstacle {index}"))?;
    }
    Ok(())
}

fn check_boxes(boxes: &[PlaneBox], what: &str) -> Result<(), PlanError> {
    for (i, b) in boxes.iter().enumerate() {
        b.validate(&format!("{what} {i}"))?;
    }
    Ok(())
}

impl Prm {
    /// Samples and connects the roadmap. Errors for malformed boxes, free
    /// regions without area or outside the bounds, and unusable settings.
    pub fn build(mut workspace: Workspace, config: PrmConfig) -> Result<Prm, PlanError> {
        check_config(&config)?;
        workspace.bounds.validate("workspace bounds")?;
        if workspace.bounds.width() <= 0.0 || workspace.bounds.height() <= 0.0 {
            return Err(PlanError::DegenerateWorkspace { bounds: workspace.bounds });
        }
        let diag = workspace.bounds.diagonal();
        let eps = 1e-9 * diag;
        check_workspace(&mut workspace, eps)?;
        // The margin must exceed the overlap that growing touching boxes by
        // eps creates, or crossings between them would go unchecked.
        let margin = config.junction_margin.unwrap_or(1e-6 * diag).max(8.0 * eps);
        let tol = UnionTolerance { eps, margin };
        let clearance = (10.0 * margin).max(1e-4 * diag);
        let roadmap = roadmap::build(&BuildInput {
            regions: &workspace.regions,
            obstacles: &workspace.obstacles,
            seed: config.seed,
            samples: config.samples,
            min_samples_per_region: config.min_samples_per_region,
            face_samples: config.face_samples,
            neighbors: config.neighbors,
            clearance,
            tol,
        });
        Ok(Prm { workspace, config, tol, clearance, roadmap, current: Vec::new() })
    }

    /// The workspace the roadmap was built over.
    pub fn workspace(&self) -> &Workspace {
        &self.workspace
    }

    /// The settings the roadmap was built with.
    pub fn config(&self) -> &PrmConfig {
        &self.config
    }

    /// The roadmap's nodes (for drawing it).
    pub fn nodes(&self) -> &[Point] {
        &self.roadmap.nodes
    }

    /// The roadmap's edges as segments (for drawing it).
    pub fn edges(&self) -> impl Iterator<Item = (Point, Point)> + '_ {
        self.roadmap.edges.iter().map(|&(a, b, _)| (self.roadmap.nodes[a as usize], self.roadmap.nodes[b as usize]))
    }

    /// The obstacles of the moment (see [`Prm::set_obstacles`]).
    pub fn obstacles(&self) -> &[PlaneBox] {
        &self.current
    }

    /// Replaces the obstacles of the moment, which every later query avoids
    /// in addition to the workspace's own. Cheap: nothing is rebuilt.
    pub fn set_obstacles(&mut self, obstacles: Vec<PlaneBox>) -> Result<(), PlanError> {
        check_boxes(&obstacles, "obstacle")?;
        self.current = obstacles;
        Ok(())
    }

    fn all_obstacles(&self, extra: &[PlaneBox]) -> Vec<PlaneBox> {
        let mut v = self.workspace.obstacles.clone();
        v.extend_from_slice(&self.current);
        v.extend_from_slice(extra);
        v
    }

    /// Whether `p` is a pose the base may take within `allowed`: inside one
    /// of those boxes and touching no obstacle.
    pub fn is_free(&self, p: Point, allowed: &[PlaneBox]) -> bool {
        self.free_among(p, allowed, &self.all_obstacles(&[]))
    }

    fn free_among(&self, p: Point, allowed: &[PlaneBox], obstacles: &[PlaneBox]) -> bool {
        p.iter().all(|c| c.is_finite())
            && allowed.iter().any(|a| a.contains_eps(p, self.tol.eps))
            && !obstacles.iter().any(|o| o.contains(p))
    }

    /// A query against `obstacles`, all of them, whose last ones (past the
    /// workspace's own) the roadmap was not built with.
    fn problem<'a>(
        &'a self,
        stages: Vec<Stage>,
        obstacles: &'a [PlaneBox],
        start: Point,
        target: Target,
    ) -> Problem<'a> {
        Problem {
            roadmap: &self.roadmap,
            stages,
            obstacles,
            start,
            target,
            new_obstacles: obstacles.get(self.workspace.obstacles.len()..).unwrap_or(&[]),
            regions: &self.workspace.regions,
            clearance: self.clearance,
            tol: self.tol,
            neighbors: self.config.neighbors,
            smooth: self.config.smooth,
        }
    }

    /// A collision-free path from `from` to `to` that stays within the union
    /// of `allowed`. The roadmap has samples only in the workspace's free
    /// regions, so `allowed` should be (a selection of) those. `Ok(None)`
    /// when the roadmap has no such path; an error when an end point is not
    /// a free pose within `allowed`.
    pub fn path(&self, from: Point, to: Point, allowed: &[PlaneBox]) -> Result<Option<Polyline>, PlanError> {
        validate_point(from, "start")?;
        validate_point(to, "goal")?;
        check_boxes(allowed, "allowed region")?;
        if allowed.is_empty() {
            return Err(PlanError::NoAllowedRegions);
        }
        let obstacles = self.all_obstacles(&[]);
        if !self.free_among(from, allowed, &obstacles) {
            return Err(PlanError::StartNotFree { point: from });
        }
        if !self.free_among(to, allowed, &obstacles) {
            return Err(PlanError::GoalNotFree { point: to });
        }
        let stages = vec![Stage { allowed: allowed.to_vec(), enter_next: None }];
        let pts = solve(&self.problem(stages, &obstacles, from, Target::Point(to)));
        Ok(pts.map(Polyline::new).transpose()?)
    }

    /// Drives a skill's region sequence `regions[0] -> regions[1] -> ...`:
    /// a path from `from` (in the first region) that enters the regions in
    /// order, staying while heading for `regions[i + 1]` within
    /// `regions[i] ∪ regions[i + 1]`, and ends at `goal` (in the last
    /// region) or, without one, at the last region's center, or, when that
    /// is blocked, at the first free point past the previous region.
    /// `Ok(None)` when no such path is found.
    pub fn path_through(
        &self,
        from: Point,
        regions: &[PlaneBox],
        goal: Option<Point>,
    ) -> Result<Option<Polyline>, PlanError> {
        validate_point(from, "start")?;
        check_boxes(regions, "route region")?;
        let (Some(first), Some(last)) = (regions.first(), regions.last()) else {
            return Err(PlanError::EmptyRoute);
        };
        let obstacles = self.all_obstacles(&[]);
        if !self.free_among(from, std::slice::from_ref(first), &obstacles) {
            return Err(PlanError::StartNotFree { point: from });
        }
        let target = match goal {
            Some(g) => {
                validate_point(g, "goal")?;
                if !self.free_among(g, std::slice::from_ref(last), &obstacles) {
                    return Err(PlanError::GoalNotFree { point: g });
                }
                Target::Point(g)
            }
            None if self.free_among(last.center(), std::slice::from_ref(last), &obstacles) => {
                Target::Point(last.center())
            }
            None => Target::Region { inside: *last, outside: regions.len().checked_sub(2).map(|i| regions[i]) },
        };
        let stages: Vec<Stage> = if regions.len() == 1 {
            vec![Stage { allowed: vec![*first], enter_next: None }]
        } else {
            (0..regions.len() - 1)
                .map(|i| Stage {
                    allowed: vec![regions[i], regions[i + 1]],
                    enter_next: (i + 2 < regions.len()).then_some(regions[i + 1]),
                })
                .collect()
        };
        let pts = solve(&self.problem(stages, &obstacles, from, target));
        Ok(pts.map(Polyline::new).transpose()?)
    }

    /// Repair's physical-feasibility hook: can the base go from region
    /// `from` to region `to` without leaving their union and without
    /// touching an obstacle (the workspace's, the current ones, and
    /// `obstacles`)? The path starts at the center of `from` (or, when that
    /// is blocked, at the free roadmap node of `from` nearest to it) and
    /// ends inside `to`, clear of `from`.
    pub fn feasible(
        &self,
        from: &PlaneBox,
        to: &PlaneBox,
        obstacles: &[PlaneBox],
    ) -> Result<TransitionVerdict, PlanError> {
        self.feasible_inner(None, from, to, obstacles)
    }

    /// As [`Prm::feasible`], from a given start pose inside `from`.
    pub fn feasible_from(
        &self,
        start: Point,
        from: &PlaneBox,
        to: &PlaneBox,
        obstacles: &[PlaneBox],
    ) -> Result<TransitionVerdict, PlanError> {
        validate_point(start, "start")?;
        if !from.contains_eps(start, self.tol.eps) {
            return Err(PlanError::StartNotFree { point: start });
        }
        self.feasible_inner(Some(start), from, to, obstacles)
    }

    fn feasible_inner(
        &self,
        start: Option<Point>,
        from: &PlaneBox,
        to: &PlaneBox,
        obstacles: &[PlaneBox],
    ) -> Result<TransitionVerdict, PlanError> {
        from.validate("source region")?;
        to.validate("target region")?;
        check_boxes(obstacles, "obstacle")?;
        let eps = self.tol.eps;
        for r in [from, to] {
            if !box_covered(r, &self.workspace.regions, eps) {
                return Err(PlanError::NotInRoadmap { region: *r });
            }
        }
        match from.contact(to, eps) {
            Contact::Disjoint => return Ok(TransitionVerdict::no(Reason::Disjoint)),
            Contact::Corner => return Ok(TransitionVerdict::no(Reason::CornerOnly)),
            Contact::Face(_) | Contact::Overlap(_) => {}
        }
        let all = self.all_obstacles(obstacles);
        let allowed = [*from, *to];
        let start = match start {
            Some(s) if self.free_among(s, &allowed, &all) => s,
            Some(_) => return Ok(TransitionVerdict::no(Reason::StartBlocked)),
            None => match self.start_in(from, &all) {
                Some(s) => s,
                None => return Ok(TransitionVerdict::no(Reason::StartBlocked)),
            },
        };
        // The base must really leave `from`, unless `to` lies within it.
        let outside = (!box_covered(to, std::slice::from_ref(from), eps)).then_some(*from);
        let goal_area: Vec<PlaneBox> = match outside {
            Some(f) => pieces_outside(to, &f),
            None => vec![*to],
        };
        if goal_area.iter().all(|g| box_covered(g, &all, 0.0)) {
            return Ok(TransitionVerdict::no(Reason::GoalBlocked));
        }
        let stages = vec![Stage { allowed: allowed.to_vec(), enter_next: None }];
        let target = Target::Region { inside: *to, outside };
        match solve(&self.problem(stages, &all, start, target)) {
            Some(pts) => {
                Ok(TransitionVerdict { feasible: true, path: Some(Polyline::new(pts)?), reason: Reason::PathFound })
            }
            None => Ok(TransitionVerdict::no(Reason::NoPath)),
        }
    }

    /// The center of `region` if free, else the free roadmap node of
    /// `region` nearest to it (ties by index).
    fn start_in(&self, region: &PlaneBox, obstacles: &[PlaneBox]) -> Option<Point> {
        let c = region.center();
        let one = std::slice::from_ref(region);
        if self.free_among(c, one, obstacles) {
            return Some(c);
        }
        self.roadmap
            .nodes
            .iter()
            .filter(|&&q| self.free_among(q, one, obstacles))
            .min_by(|a, b| crate::geometry::distance(**a, c).total_cmp(&crate::geometry::distance(**b, c)))
            .copied()
    }
}

/// The closed pieces of `to` outside `from` (up to four boxes).
fn pieces_outside(to: &PlaneBox, from: &PlaneBox) -> Vec<PlaneBox> {
    let mut out = Vec::new();
    if to.min[0] < from.min[0] {
        out.push(PlaneBox { min: to.min, max: [from.min[0].min(to.max[0]), to.max[1]] });
    }
    if to.max[0] > from.max[0] {
        out.push(PlaneBox { min: [from.max[0].max(to.min[0]), to.min[1]], max: to.max });
    }
    let x0 = to.min[0].max(from.min[0]);
    let x1 = to.max[0].min(from.max[0]);
    if x0 < x1 {
        if to.min[1] < from.min[1] {
            out.push(PlaneBox { min: [x0, to.min[1]], max: [x1, from.min[1].min(to.max[1])] });
        }
        if to.max[1] > from.max[1] {
            out.push(PlaneBox { min: [x0, from.max[1].max(to.min[1])], max: [x1, to.max[1]] });
        }
    }
    out
}

/// The verdict on a transition between two regions without a prebuilt
/// roadmap: a small roadmap over just the two regions, seeded from
/// `config`. For repair, which may ask about regions of any workspace.
pub fn check_transition(
    from: &PlaneBox,
    to: &PlaneBox,
    obstacles: &[PlaneBox],
    config: &PrmConfig,
) -> Result<TransitionVerdict, PlanError> {
    from.validate("source region")?;
    to.validate("target region")?;
    let bounds = PlaneBox {
        min: [from.min[0].min(to.min[0]), from.min[1].min(to.min[1])],
        max: [from.max[0].max(to.max[0]), from.max[1].max(to.max[1])],
    };
    let ws = Workspace { bounds, regions: vec![*from, *to], obstacles: Vec::new() };
    let prm = Prm::build(ws, config.clone())?;
    prm.feasible(from, to, obstacles)
}

#[cfg(test)]
mod tests;
