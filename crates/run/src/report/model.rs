//! What the report draws, worked out from the scenario and the events: the
//! workspace projected to the plane, where things were, the robot's path,
//! the violations and new skills as arrows, the skill intervals and the
//! recoveries.

use crate::events::{Event, EventKind, NewSkillRecord, ViolatedAssumption};
use crate::timeline::{describe_assumption, input_changes};
use mend_world::{Placement, RegionType, Scenario, Shape};

/// A point of the top view (world x, y).
pub type Pt = (f64, f64);

/// A region's box in the plane.
pub struct RegionView {
    pub name: String,
    pub table: bool,
    /// (x0, y0, x1, y1), x0 <= x1, y0 <= y1.
    pub rect: (f64, f64, f64, f64),
}

pub struct ObjectView {
    pub name: String,
    pub mobile: bool,
    pub controllable: bool,
    pub initial: Option<Pt>,
    pub last: Option<Pt>,
}

/// A violation: arrows from where objects were to where they were seen,
/// and markers for changes that are not motions (a user input, an object
/// that vanished).
pub struct ViolationView {
    pub number: usize,
    pub t: f64,
    pub arrows: Vec<(String, Pt, Pt)>,
    pub markers: Vec<(String, Pt)>,
    pub assumptions: Vec<String>,
    pub changes: Vec<String>,
}

pub struct NewSkillView {
    pub number: usize,
    pub t: f64,
    /// The recovery that added it.
    pub recovery: Option<usize>,
    pub record: NewSkillRecord,
    /// Centres of the locations it goes through.
    pub points: Vec<Pt>,
}

pub struct SkillInterval {
    pub name: String,
    pub primitive: String,
    pub start: f64,
    pub end: f64,
    /// Failed, or cut short by a violation.
    pub failed: bool,
    pub finished: bool,
}

#[derive(Default)]
pub struct RecoveryView {
    pub number: usize,
    pub t: f64,
    pub assumptions: Vec<String>,
    pub relax_ms: Option<f64>,
    pub realizability_ms: Option<f64>,
    pub realizable: Option<bool>,
    pub repair_ms: Option<f64>,
    pub resynthesis_ms: Option<f64>,
    pub verify_ms: Option<f64>,
    pub new_skills: Vec<String>,
    pub unrecoverable: Option<String>,
    pub spec: Option<String>,
}

impl RecoveryView {
    pub fn total_ms(&self) -> f64 {
        [self.relax_ms, self.realizability_ms, self.repair_ms, self.resynthesis_ms, self.verify_ms]
            .iter()
            .flatten()
            .sum()
    }
}

pub struct Model {
    pub regions: Vec<RegionView>,
    pub objects: Vec<ObjectView>,
    pub robot: Option<String>,
    pub path: Vec<Pt>,
    pub violations: Vec<ViolationView>,
    pub new_skills: Vec<NewSkillView>,
    pub skills: Vec<SkillInterval>,
    pub recoveries: Vec<RecoveryView>,
    pub disturbances: Vec<(f64, String)>,
    /// Run time of the first and last event.
    pub span: (f64, f64),
    pub finished: Option<(String, u64)>,
    /// The height given to one-dimensional boxes, which have none.
    band: f64,
}

impl Model {
    pub fn new(scenario: &Scenario, events: &[Event]) -> Model {
        let band = band_height(scenario);
        let regions = scenario
            .regions
            .iter()
            .filter_map(|r| {
                let Shape::Box(b) = &r.shape else { return None };
                let (x0, x1) = b.bounds.first().copied()?;
                let (y0, y1) = b.bounds.get(1).copied().unwrap_or((0.0, band));
                Some(RegionView {
                    name: r.name.clone(),
                    table: r.kind == RegionType::Manipulation,
                    rect: (x0, y0, x1, y1),
                })
            })
            .collect();
        let robot = scenario.robot().map(|o| o.name.clone());
        let mut m = Model {
            regions,
            objects: Vec::new(),
            robot,
            path: Vec::new(),
            violations: Vec::new(),
            new_skills: Vec::new(),
            skills: Vec::new(),
            recoveries: Vec::new(),
            disturbances: Vec::new(),
            span: (
                events.first().map_or(0.0, |e| e.t),
                events.iter().map(|e| e.t).fold(events.first().map_or(0.0, |e| e.t), f64::max),
            ),
            finished: None,
            band,
        };
        m.objects = scenario
            .objects
            .iter()
            .map(|o| {
                let initial = match &o.initial {
                    Some(Placement::Pose(p)) => m.project(p),
                    Some(Placement::Location(l)) => m.center(scenario, l),
                    None => None,
                };
                ObjectView {
                    name: o.name.clone(),
                    mobile: o.kind == RegionType::Mobile,
                    controllable: o.controllable(),
                    initial,
                    last: initial,
                }
            })
            .collect();
        m.walk(scenario, events);
        m
    }

    /// A pose in the plane; `None` for an empty one or one off the map (a
    /// non-finite coordinate would be an SVG error in the browser).
    pub fn project(&self, p: &[f64]) -> Option<Pt> {
        let x = *p.first()?;
        let y = p.get(1).copied().unwrap_or(self.band / 2.0);
        (x.is_finite() && y.is_finite()).then_some((x, y))
    }

    fn center(&self, scenario: &Scenario, location: &str) -> Option<Pt> {
        self.project(&scenario.region(location)?.aabb()?.center())
    }

    fn robot_at(&self) -> Option<Pt> {
        let robot = self.robot.as_deref()?;
        self.objects.iter().find(|o| o.name == robot)?.last
    }

    /// Where a location is now: a region's centre, or the robot's position
    /// for the end effector (slightly off it, so the two stay apart).
    fn location(&self, scenario: &Scenario, location: &str) -> Option<Pt> {
        match scenario.region(location).map(|r| &r.shape) {
            Some(Shape::EndEffector) => self.robot_at().map(|(x, y)| (x + self.band * 0.04, y + self.band * 0.04)),
            _ => self.center(scenario, location),
        }
    }

    fn set_last(&mut self, object: &str, p: Pt) {
        if let Some(o) = self.objects.iter_mut().find(|o| o.name == object) {
            o.last = Some(p);
        }
        if self.robot.as_deref() == Some(object) && self.path.last() != Some(&p) {
            self.path.push(p);
        }
    }

    fn walk(&mut self, scenario: &Scenario, events: &[Event]) {
        if let Some(p) = self.robot_at() {
            self.path.push(p);
        }
        // Poses are exact; the grounded locations of observed steps only
        // stand in for objects (or a robot) that have no pose samples.
        let posed: Vec<String> = events
            .iter()
            .filter_map(|e| match &e.kind {
                EventKind::Pose { object, .. } => Some(object.clone()),
                _ => None,
            })
            .collect();
        let mut open: Vec<usize> = Vec::new();
        for e in events {
            match &e.kind {
                EventKind::Pose { object, position, .. } => {
                    if let Some(p) = self.project(position) {
                        self.set_last(object, p);
                    }
                }
                EventKind::StepObserved { inputs, .. } => self.observe(scenario, inputs, &posed),
                EventKind::SkillStarted { skill, primitive, .. } => {
                    open.push(self.skills.len());
                    self.skills.push(SkillInterval {
                        name: skill.clone(),
                        primitive: primitive.clone(),
                        start: e.t,
                        end: e.t,
                        failed: false,
                        finished: false,
                    });
                }
                EventKind::SkillFinished { skill } | EventKind::SkillFailed { skill, .. } => {
                    let failed = matches!(e.kind, EventKind::SkillFailed { .. });
                    if let Some(s) = self.close_skill(&mut open, skill, e.t) {
                        s.failed = failed;
                        s.finished = !failed;
                    }
                }
                EventKind::SkillStopped { skill } => {
                    self.close_skill(&mut open, skill, e.t);
                }
                EventKind::Disturbance { name, .. } => self.disturbances.push((e.t, name.clone())),
                EventKind::Violation { x, x_next, violated, interrupted, .. } => {
                    if let Some(skill) = interrupted {
                        if let Some(s) = self.close_skill(&mut open, skill, e.t) {
                            s.failed = true;
                        }
                    }
                    self.take_violation(scenario, e.t, x, x_next, violated, &posed);
                }
                EventKind::Repair { new_skills, ms } => self.take_repair(scenario, e.t, new_skills, *ms),
                EventKind::RunFinished { status, cycles } => self.finished = Some((status.clone(), *cycles)),
                // A recovery the crash cut off is done again after it.
                EventKind::Resumed { recoveries, .. } => {
                    self.recoveries.truncate(*recoveries);
                    self.violations.truncate(*recoveries);
                }
                _ => {}
            }
            self.take_recovery_stage(&e.kind);
        }
        for i in open {
            self.skills[i].end = self.span.1;
        }
    }

    /// Ends the open interval of `skill` at time `t`, if one is open.
    fn close_skill(&mut self, open: &mut Vec<usize>, skill: &str, t: f64) -> Option<&mut SkillInterval> {
        let k = open.iter().rposition(|&i| self.skills[i].name == *skill)?;
        let s = &mut self.skills[open.remove(k)];
        s.end = t;
        Some(s)
    }

    /// A violation: its arrows, the state it reached, and the recovery it
    /// starts.
    fn take_violation(
        &mut self,
        scenario: &Scenario,
        t: f64,
        x: &[String],
        x_next: &[String],
        violated: &[ViolatedAssumption],
        posed: &[String],
    ) {
        let view = self.violation(scenario, t, x, x_next, violated.iter().map(describe_assumption));
        // The state after the violation was observed too.
        self.observe(scenario, x_next, posed);
        self.recoveries.push(RecoveryView {
            number: view.number,
            t,
            assumptions: view.assumptions.clone(),
            ..RecoveryView::default()
        });
        self.violations.push(view);
    }

    /// The new skills of a repair, credited to the latest recovery.
    fn take_repair(&mut self, scenario: &Scenario, t: f64, new_skills: &[NewSkillRecord], ms: f64) {
        for s in new_skills {
            let points = self.skill_points(scenario, s);
            let number = self.new_skills.len() + 1;
            let recovery = self.recoveries.last().map(|r| r.number);
            self.new_skills.push(NewSkillView { number, t, recovery, record: s.clone(), points });
        }
        if let Some(r) = self.recoveries.last_mut() {
            r.repair_ms = Some(ms);
            r.new_skills.extend(new_skills.iter().map(|s| s.name.clone()));
        }
    }

    /// A stage of the latest recovery (its timings, its outcome, the spec
    /// it wrote).
    fn take_recovery_stage(&mut self, kind: &EventKind) {
        if let Some(r) = self.recoveries.last_mut() {
            match kind {
                EventKind::Relaxation { ms, .. } => r.relax_ms = Some(*ms),
                EventKind::Realizability { realizable, ms } => {
                    r.realizable = Some(*realizable);
                    r.realizability_ms = Some(*ms);
                }
                EventKind::Resynthesis { ms, .. } => r.resynthesis_ms = Some(*ms),
                // The summary of the loop is authoritative over the
                // stage events it summarizes.
                EventKind::RecoveryTimings { relax_ms, realizability_ms, repair_ms, resynthesis_ms, verify_ms } => {
                    r.relax_ms = relax_ms.or(r.relax_ms);
                    r.realizability_ms = realizability_ms.or(r.realizability_ms);
                    r.repair_ms = repair_ms.or(r.repair_ms);
                    r.resynthesis_ms = resynthesis_ms.or(r.resynthesis_ms);
                    r.verify_ms = verify_ms.or(r.verify_ms);
                }
                EventKind::Unrecoverable { reason } => r.unrecoverable = Some(reason.clone()),
                EventKind::SpecWritten { path } => r.spec = Some(path.clone()),
                _ => {}
            }
        }
    }

    /// Moves the objects without pose samples to the locations an observed
    /// input state puts them in.
    fn observe(&mut self, scenario: &Scenario, inputs: &[String], posed: &[String]) {
        for (object, location) in inputs.iter().filter_map(|i| scenario.locate(i)) {
            if posed.contains(&object.name) {
                continue;
            }
            let previous = self.objects.iter().find(|o| o.name == object.name).and_then(|o| o.last);
            if let Some(p) = self.location(scenario, location).filter(|p| Some(*p) != previous) {
                self.set_last(&object.name, p);
            }
        }
    }

    fn violation(
        &self,
        scenario: &Scenario,
        t: f64,
        x: &[String],
        x_next: &[String],
        assumptions: impl Iterator<Item = String>,
    ) -> ViolationView {
        let located = |inputs: &[String], object: &str| {
            inputs.iter().filter_map(|i| scenario.locate(i)).find(|(o, _)| o.name == object).map(|(_, l)| l.to_string())
        };
        let mut arrows = Vec::new();
        let mut markers = Vec::new();
        for o in &scenario.objects {
            let (before, after) = (located(x, &o.name), located(x_next, &o.name));
            if before == after {
                continue;
            }
            let from = before.as_deref().and_then(|l| self.location(scenario, l));
            let to = after.as_deref().and_then(|l| self.location(scenario, l));
            let label = format!(
                "{}: {} -> {}",
                o.name,
                before.as_deref().unwrap_or("nowhere"),
                after.as_deref().unwrap_or("nowhere")
            );
            match (from, to) {
                (Some(a), Some(b)) => arrows.push((label, a, b)),
                (Some(p), None) | (None, Some(p)) => markers.push((label, p)),
                (None, None) => {}
            }
        }
        let changes = input_changes(x, x_next);
        let user: Vec<&String> =
            changes.iter().filter(|c| c.get(1..).is_some_and(|name| scenario.locate(name).is_none())).collect();
        if !user.is_empty() {
            if let Some(p) = self.robot_at().or_else(|| self.regions.first().map(|r| mid(r.rect))) {
                let label = user.iter().map(|c| c.as_str()).collect::<Vec<_>>().join(" ");
                markers.push((label, p));
            }
        }
        ViolationView {
            number: self.violations.len() + 1,
            t,
            arrows,
            markers,
            assumptions: assumptions.collect(),
            changes,
        }
    }

    /// The centres of the locations a new skill's steps go through, in
    /// order: `base: x4 -> x1 -> x0` gives x4, x1, x0.
    fn skill_points(&self, scenario: &Scenario, s: &NewSkillRecord) -> Vec<Pt> {
        let mut points: Vec<Pt> = Vec::new();
        for step in &s.path {
            let route = step.split_once(':').map_or(step.as_str(), |(_, r)| r);
            for location in route.split("->").map(str::trim) {
                if let Some(p) = self.location(scenario, location) {
                    if points.last() != Some(&p) {
                        points.push(p);
                    }
                }
            }
        }
        points
    }

    /// Every point the top view must show, for its extent.
    pub fn extent(&self) -> (f64, f64, f64, f64) {
        let mut xs: Vec<f64> = Vec::new();
        let mut ys: Vec<f64> = Vec::new();
        for r in &self.regions {
            xs.extend([r.rect.0, r.rect.2]);
            ys.extend([r.rect.1, r.rect.3]);
        }
        let points = self.path.iter().chain(self.objects.iter().flat_map(|o| o.initial.iter().chain(o.last.iter())));
        for p in points {
            xs.push(p.0);
            ys.push(p.1);
        }
        let lo = |v: &[f64]| v.iter().copied().filter(|x| x.is_finite()).fold(f64::INFINITY, f64::min);
        let hi = |v: &[f64]| v.iter().copied().filter(|x| x.is_finite()).fold(f64::NEG_INFINITY, f64::max);
        let (x0, x1, y0, y1) = (lo(&xs), hi(&xs), lo(&ys), hi(&ys));
        if !(x0.is_finite() && x1.is_finite() && y0.is_finite() && y1.is_finite()) {
            return (0.0, 0.0, 1.0, 1.0);
        }
        (x0, y0, x1.max(x0 + 1e-6), y1.max(y0 + 1e-6))
    }
}

pub fn mid(rect: (f64, f64, f64, f64)) -> Pt {
    ((rect.0 + rect.2) / 2.0, (rect.1 + rect.3) / 2.0)
}

/// One-dimensional boxes are drawn as strips this high: a fifth of the
/// width of the workspace, so they read as a corridor.
fn band_height(scenario: &Scenario) -> f64 {
    let xs: Vec<f64> = scenario
        .regions
        .iter()
        .filter_map(|r| r.aabb())
        .filter_map(|b| b.bounds.first())
        .flat_map(|(lo, hi)| [*lo, *hi])
        .collect();
    let width = xs.iter().copied().fold(f64::NEG_INFINITY, f64::max) - xs.iter().copied().fold(f64::INFINITY, f64::min);
    if width.is_finite() && width > 0.0 {
        width / 5.0
    } else {
        1.0
    }
}
