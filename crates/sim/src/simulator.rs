//! The kinematic simulator: fixed time steps, the base driving along
//! planned paths at a set speed, the arm picking and placing in a set time,
//! and the disturbance script acting on the world in between.
//!
//! Each [`Simulator::step`] does, in this order: fire the disturbances due
//! on the state at the start of the step (the state the runtime last
//! observed, so a disturbance triggered by the base entering a region is a
//! change of its own, after the entering); advance the running skill by
//! `dt`; take the sensor reading. A runtime maps onto it one to one:
//! `inputs()` is `inverse_ground(scenario, sim.poses())`, `execute(skill)`
//! is [`Simulator::start`], `finished()` looks at [`Simulator::skill_state`],
//! `stop()` is [`Simulator::stop`], and waiting is calling `step`.

use std::collections::BTreeMap;

use mend_world::{InputState, Poses, RegionType, Scenario, Shape, Skill, Target};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::Serialize;

use crate::action::Action;
use crate::error::{FailReason, SimError};
use crate::feasibility::TransitionChecker;
use crate::geometry::{segment_hits_any, PlaneBox, Point};
use crate::planner::{Prm, PrmConfig};
use crate::polyline::Polyline;
use crate::scene::Scene;
use crate::script::{Moment, Script};
use crate::sensing::{read, Fault, Reading, SimOptions};

/// Something that happened, at simulated time `time` (seconds).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SimEvent {
    pub time: f64,
    #[serde(flatten)]
    pub kind: SimEventKind,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(tag = "event", rename_all = "snake_case")]
pub enum SimEventKind {
    SkillStarted {
        skill: String,
        action: Action,
    },
    SkillFinished {
        skill: String,
    },
    SkillFailed {
        skill: String,
        reason: FailReason,
    },
    /// Stopped by [`Simulator::stop`], or by starting another skill.
    SkillStopped {
        skill: String,
    },
    /// An obstacle moved onto the planned path and a new path was found.
    Replanned {
        skill: String,
    },
    BaseLeft {
        region: String,
    },
    BaseEntered {
        region: String,
    },
    Picked {
        object: String,
        from: String,
    },
    Placed {
        object: String,
        on: String,
    },
    /// Disturbance number `index` of the script fired.
    DisturbanceFired {
        name: String,
        index: usize,
        effects: Vec<Applied>,
    },
    /// Simulated time reached the scenario's `max_time` (the simulator
    /// keeps going if asked).
    TimeLimit,
}

/// One effect of a disturbance, as carried out.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(tag = "effect", rename_all = "snake_case")]
pub enum Applied {
    Moved { object: String, pose: Vec<f64>, region: Option<String> },
    Set { input: String, value: bool },
}

/// The last started skill and how it is doing.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(tag = "state", rename_all = "snake_case")]
pub enum SkillState {
    Idle,
    Running { skill: String },
    Finished { skill: String },
    Failed { skill: String, reason: FailReason },
    Stopped { skill: String },
}

#[derive(Clone, Debug)]
enum Motion {
    Drive { route: Vec<String>, boxes: Vec<PlaneBox>, path: Polyline, s: f64, stage: usize, travelled: f64 },
    Arm { pick: bool, object: usize, region: String, elapsed: f64 },
}

#[derive(Clone, Debug)]
struct Task {
    skill: String,
    motion: Motion,
    /// Started since the last step (for `at = "start"` triggers).
    fresh: bool,
    /// An injected failure: the fraction of the skill after which it fails.
    fail_at: Option<f64>,
}

/// A deterministic simulation of one scenario.
#[derive(Clone, Debug)]
pub struct Simulator {
    scene: Scene,
    prm: Option<Prm>,
    dt: f64,
    speed: f64,
    arm_duration: f64,
    max_time: f64,
    options: SimOptions,
    rng: ChaCha8Rng,
    steps: u64,
    task: Option<Task>,
    state: SkillState,
    script: Script,
    reading: Reading,
    /// How often each skill name was started (for injected faults).
    starts: BTreeMap<String, u32>,
    /// Skill starts so far, the running one's number (for the triggers).
    executions: u64,
    time_up: bool,
    base_at: Option<String>,
}

fn positive(name: &str, v: f64) -> Result<f64, SimError> {
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(SimError::Setting { name: name.into(), message: format!("must be a positive number, got {v}") })
    }
}

impl Simulator {
    /// The scenario at its initial placement. Errors for settings that are
    /// not positive numbers, objects without a usable initial pose, a
    /// script naming what does not exist, a condition that does not parse,
    /// and unusable options.
    pub fn new(scen: &Scenario, options: SimOptions) -> Result<Simulator, SimError> {
        let set = &scen.simulator;
        let dt = positive("dt", set.dt)?;
        let speed = positive("base_speed", set.base_speed)?;
        let arm_duration = positive("arm_duration", set.arm_duration)?;
        let max_time = positive("max_time", set.max_time)?;
        if set.ee_offset.iter().any(|c| !c.is_finite()) {
            return Err(SimError::Setting { name: "ee_offset".into(), message: "must be finite numbers".into() });
        }
        options.validate(scen)?;
        let scene = Scene::new(scen)?;
        let config = options.planner.clone().unwrap_or(PrmConfig { seed: set.seed, ..PrmConfig::default() });
        let prm = scene.planner(config)?;
        let script = Script::new(scen)?;
        let rng = ChaCha8Rng::seed_from_u64(options.seed.unwrap_or(set.seed));
        let base_at = scene.base_region().map(str::to_string);
        let mut sim = Simulator {
            scene,
            prm,
            dt,
            speed,
            arm_duration,
            max_time,
            options,
            rng,
            steps: 0,
            task: None,
            state: SkillState::Idle,
            script,
            reading: Reading::default(),
            starts: BTreeMap::new(),
            executions: 0,
            time_up: false,
            base_at,
        };
        sim.take_reading();
        Ok(sim)
    }

    pub fn scenario(&self) -> &Scenario {
        &self.scene.scen
    }

    /// Simulated seconds since the start.
    pub fn time(&self) -> f64 {
        self.steps as f64 * self.dt
    }

    pub fn dt(&self) -> f64 {
        self.dt
    }

    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// The sensor reading of the current step: every object's pose (with
    /// noise, if asked for), the end effector's pose, the user inputs.
    /// Readings that dropped out are absent (see [`Simulator::missing`]).
    pub fn poses(&self) -> &Poses {
        &self.reading.poses
    }

    /// The objects and inputs missing from this step's reading.
    pub fn missing(&self) -> &[String] {
        &self.reading.missing
    }

    /// The true physical state, without noise or dropouts.
    pub fn truth(&self) -> Poses {
        self.scene.truth()
    }

    /// The input state of the true physical state.
    pub fn grounded(&self) -> InputState {
        self.scene.grounded()
    }

    pub fn skill_state(&self) -> &SkillState {
        &self.state
    }

    /// The skill being executed.
    pub fn active_skill(&self) -> Option<&str> {
        self.task.as_ref().map(|t| t.skill.as_str())
    }

    pub fn is_running(&self) -> bool {
        self.task.is_some()
    }

    pub fn base_point(&self) -> Option<Point> {
        self.scene.base_point()
    }

    /// The floor region the base is in, unless it is on a face between two.
    pub fn base_region(&self) -> Option<&str> {
        self.scene.base_region()
    }

    /// The object in the end effector.
    pub fn held(&self) -> Option<&str> {
        self.scene.held.map(|i| self.scene.scen.objects[i].name.as_str())
    }

    /// The path of the drive in progress.
    pub fn planned_path(&self) -> Option<&Polyline> {
        match &self.task.as_ref()?.motion {
            Motion::Drive { path, .. } => Some(path),
            Motion::Arm { .. } => None,
        }
    }

    /// The floor boxes the base must avoid now (regions holding an
    /// uncontrollable mobile object), in the planner's plane.
    pub fn obstacles(&self) -> Vec<PlaneBox> {
        self.scene.obstacles()
    }

    /// The action of a scenario skill from the current true state.
    pub fn action_for(&self, skill: &Skill) -> Result<Action, SimError> {
        Action::from_skill(&self.scene.scen, skill, &self.scene.grounded())
    }

    /// Starts a scenario skill (see [`Simulator::start`]).
    pub fn start_skill(&mut self, skill: &Skill) -> Result<Vec<SimEvent>, SimError> {
        let action = self.action_for(skill)?;
        self.start(&skill.name, action)
    }

    /// Repair's feasibility check over the same roadmap, with the
    /// obstacles of the moment.
    pub fn transition_checker(&self) -> Result<TransitionChecker, SimError> {
        let prm = self.prm.clone().ok_or(SimError::NoFloor)?;
        Ok(TransitionChecker::from_parts(&self.scene, prm))
    }

    /// Starts executing `action` under the name `skill` (which disturbance
    /// triggers and injected faults refer to), stopping the running skill
    /// first. Names the scenario does not have, or of the wrong kind, are
    /// errors; a skill that cannot be carried out physically (the base is
    /// elsewhere, no path, nothing to pick) starts and fails at once, in the
    /// returned events.
    pub fn start(&mut self, skill: &str, action: Action) -> Result<Vec<SimEvent>, SimError> {
        self.check_action(&action)?;
        let now = self.time();
        let mut events = Vec::new();
        if let Some(e) = self.stop() {
            events.push(e);
        }
        let count = self.starts.entry(skill.to_string()).or_insert(0);
        *count += 1;
        let count = *count;
        self.executions += 1;
        let fail_at = self.options.faults.iter().find_map(|f| match f {
            Fault::FailSkill { skill: s, occurrence, fraction } if s == skill && *occurrence == count => {
                Some(*fraction)
            }
            _ => None,
        });
        events.push(SimEvent {
            time: now,
            kind: SimEventKind::SkillStarted { skill: skill.into(), action: action.clone() },
        });
        match self.prepare(&action) {
            Ok(motion) => {
                self.task = Some(Task { skill: skill.into(), motion, fresh: true, fail_at });
                self.state = SkillState::Running { skill: skill.into() };
            }
            Err(reason) => events.push(self.fail(skill, reason)),
        }
        Ok(events)
    }

    /// Stops the running skill where it is: the base halts, an arm motion
    /// is abandoned with the object where it was.
    pub fn stop(&mut self) -> Option<SimEvent> {
        let t = self.task.take()?;
        self.state = SkillState::Stopped { skill: t.skill.clone() };
        Some(SimEvent { time: self.time(), kind: SimEventKind::SkillStopped { skill: t.skill } })
    }

    /// Sets a user input from outside (a keyboard). Like every change, the
    /// sensors see it in the reading taken at the end of the next step.
    pub fn set_input(&mut self, input: &str, value: bool) -> Result<(), SimError> {
        let v = self.scene.inputs.get_mut(input).ok_or_else(|| SimError::UnknownInput(input.into()))?;
        *v = value;
        Ok(())
    }

    /// Steps until no skill runs or `max_steps` steps have passed.
    pub fn run_while_busy(&mut self, max_steps: u64) -> Vec<SimEvent> {
        let mut events = Vec::new();
        for _ in 0..max_steps {
            if self.task.is_none() {
                break;
            }
            events.extend(self.step());
        }
        events
    }

    /// Advances the simulation by `dt`.
    pub fn step(&mut self) -> Vec<SimEvent> {
        let mut events = Vec::new();
        self.disturb(&mut events);
        if let Some(task) = self.task.take() {
            self.advance(task, &mut events);
        }
        self.steps += 1;
        self.track_base(&mut events);
        if !self.time_up && self.time() >= self.max_time - self.tolerance() {
            self.time_up = true;
            events.push(SimEvent { time: self.time(), kind: SimEventKind::TimeLimit });
        }
        self.take_reading();
        events
    }

    fn tolerance(&self) -> f64 {
        1e-6 * self.dt
    }

    fn take_reading(&mut self) {
        let truth = self.scene.truth();
        self.reading = read(&self.scene.scen, &truth, &self.options, &mut self.rng, self.steps, self.dt);
    }

    fn fail(&mut self, skill: &str, reason: FailReason) -> SimEvent {
        self.task = None;
        self.state = SkillState::Failed { skill: skill.into(), reason: reason.clone() };
        SimEvent { time: self.time(), kind: SimEventKind::SkillFailed { skill: skill.into(), reason } }
    }

    fn finish(&mut self, skill: &str) -> SimEvent {
        self.task = None;
        self.state = SkillState::Finished { skill: skill.into() };
        SimEvent { time: self.time(), kind: SimEventKind::SkillFinished { skill: skill.into() } }
    }

    fn check_action(&self, action: &Action) -> Result<(), SimError> {
        let scen = &self.scene.scen;
        let table = |name: &str| -> Result<(), SimError> {
            let r = scen.region(name).ok_or_else(|| SimError::UnknownRegion(name.into()))?;
            if r.kind != RegionType::Manipulation || !matches!(r.shape, Shape::Box(_)) {
                return Err(SimError::WrongRegion { region: name.into(), message: "not a table".into() });
            }
            Ok(())
        };
        let holdable = |object: &str| -> Result<(), SimError> {
            let o = scen.object(object).ok_or_else(|| SimError::UnknownObject(object.into()))?;
            if o.kind != RegionType::Manipulation || self.scene.ee_region.is_none() || self.scene.robot.is_none() {
                return Err(SimError::Object { object: object.into(), message: "the arm cannot hold it".into() });
            }
            Ok(())
        };
        match action {
            Action::Drive { regions } => {
                if self.scene.robot.is_none() {
                    return Err(SimError::NoRobot);
                }
                if self.prm.is_none() {
                    return Err(SimError::NoFloor);
                }
                if regions.is_empty() {
                    return Err(SimError::Skill {
                        skill: "drive".into(),
                        message: "the route names no regions".into(),
                    });
                }
                for r in regions {
                    if self.scene.floor(r).is_none() {
                        return Err(match scen.region(r) {
                            None => SimError::UnknownRegion(r.clone()),
                            Some(_) => SimError::WrongRegion { region: r.clone(), message: "not a floor box".into() },
                        });
                    }
                }
                Ok(())
            }
            Action::Pick { object, from: region } | Action::Place { object, on: region } => {
                holdable(object)?;
                table(region)
            }
        }
    }

    /// The physical checks at the start of a skill, and its motion.
    fn prepare(&mut self, action: &Action) -> Result<Motion, FailReason> {
        match action {
            Action::Drive { regions } => self.plan_drive(regions),
            Action::Pick { object, from } => self.prepare_arm(true, object, from),
            Action::Place { object, on } => self.prepare_arm(false, object, on),
        }
    }

    fn plan_drive(&mut self, route: &[String]) -> Result<Motion, FailReason> {
        let boxes: Vec<PlaneBox> = route.iter().filter_map(|r| self.scene.floor(r)).map(|f| f.plane).collect();
        let (Some(q), Some(first), Some(prm)) = (self.scene.base_point(), boxes.first(), self.prm.as_mut()) else {
            return Err(FailReason::NoPath { route: route.to_vec(), detail: Some("no base or no roadmap".into()) });
        };
        if !first.contains_eps(q, 1e-9) {
            return Err(FailReason::NotAtStart {
                expected: route[0].clone(),
                actual: self.scene.base_region().map(str::to_string),
            });
        }
        let no_path = |detail: Option<String>| FailReason::NoPath { route: route.to_vec(), detail };
        prm.set_obstacles(self.scene.obstacles()).map_err(|e| no_path(Some(e.to_string())))?;
        match prm.path_through(q, &boxes, None) {
            Ok(Some(path)) => {
                Ok(Motion::Drive { route: route.to_vec(), boxes, path, s: 0.0, stage: 0, travelled: 0.0 })
            }
            Ok(None) => Err(no_path(None)),
            Err(e) => Err(no_path(Some(e.to_string()))),
        }
    }

    /// Whether the arm can work on `object` at `region` now.
    fn arm_ready(&self, pick: bool, object: usize, region: &str) -> Result<(), FailReason> {
        let name = |i: usize| self.scene.scen.objects[i].name.clone();
        if pick {
            if let Some(h) = self.scene.held {
                return Err(FailReason::GripperFull { holding: name(h) });
            }
            if !self.scene.object_in(object, region) {
                return Err(FailReason::NotThere { object: name(object), region: region.into() });
            }
        } else {
            if self.scene.held != Some(object) {
                return Err(FailReason::NotHeld { object: name(object) });
            }
            if let Some(o) = self.scene.occupant(region, object) {
                return Err(FailReason::Occupied { region: region.into(), by: name(o) });
            }
        }
        Ok(())
    }

    fn prepare_arm(&mut self, pick: bool, object: &str, region: &str) -> Result<Motion, FailReason> {
        let Some(i) = self.scene.object_index(object) else {
            return Err(FailReason::NotThere { object: object.into(), region: region.into() });
        };
        let reach = self.scene.scen.region(region).map(|r| r.reach.clone()).unwrap_or_default();
        if self.options.check_reach
            && !reach.is_empty()
            && !self.scene.base_regions().iter().any(|b| reach.iter().any(|r| r == b))
        {
            return Err(FailReason::OutOfReach {
                region: region.into(),
                base: self.scene.base_region().map(str::to_string),
                reach,
            });
        }
        self.arm_ready(pick, i, region)?;
        Ok(Motion::Arm { pick, object: i, region: region.into(), elapsed: 0.0 })
    }

    /// Fires the disturbances due at the start of this step.
    fn disturb(&mut self, events: &mut Vec<SimEvent>) {
        let now = self.time();
        let tol = self.tolerance();
        let state = self.scene.grounded();
        let base_in: Vec<String> = self.scene.base_regions().into_iter().map(str::to_string).collect();
        let base_in: Vec<&str> = base_in.iter().map(String::as_str).collect();
        let (running, fresh) = match &self.task {
            Some(t) => (Some(t.skill.clone()), t.fresh),
            None => (None, false),
        };
        let moment =
            Moment { running: running.as_deref(), fresh, execution: self.executions, base_in: &base_in, state: &state };
        let due = self.script.due(&self.scene.scen, now, &moment, tol);
        let (mut obstacles_moved, mut base_moved) = (false, false);
        for i in due {
            let d = self.scene.scen.disturbances[i].clone();
            let mut applied = Vec::new();
            for e in &d.effects {
                match e {
                    mend_world::Effect::Move { object, to } => {
                        let Some(k) = self.scene.object_index(object) else { continue };
                        let (pose, region) = match to {
                            Target::Region(r) => (self.scene.representative(r), Some(r.clone())),
                            Target::Pose(p) => (Some(p.clone()), None),
                        };
                        let Some(pose) = pose else { continue };
                        let into_ee = region.is_some() && region == self.scene.ee_region;
                        if into_ee {
                            self.scene.held = Some(k);
                        } else if self.scene.held == Some(k) {
                            self.scene.held = None;
                        }
                        self.scene.poses[k] = pose.clone();
                        let o = &self.scene.scen.objects[k];
                        if Some(k) == self.scene.robot {
                            base_moved = true;
                            self.scene.carry();
                        } else if !o.controllable() && o.kind == RegionType::Mobile {
                            obstacles_moved = true;
                        }
                        applied.push(Applied::Moved { object: object.clone(), pose, region });
                    }
                    mend_world::Effect::Set { input, value } => {
                        self.scene.inputs.insert(input.clone(), *value);
                        applied.push(Applied::Set { input: input.clone(), value: *value });
                    }
                }
            }
            events.push(SimEvent {
                time: now,
                kind: SimEventKind::DisturbanceFired { name: d.name.clone(), index: i, effects: applied },
            });
        }
        let Some(task) = self.task.as_mut() else { return };
        task.fresh = false;
        if !matches!(task.motion, Motion::Drive { .. }) {
            return;
        }
        let skill = task.skill.clone();
        if base_moved {
            events.push(self.fail(&skill, FailReason::Displaced));
        } else if obstacles_moved {
            match self.recheck() {
                Ok(false) => {}
                Ok(true) => events.push(SimEvent { time: now, kind: SimEventKind::Replanned { skill } }),
                Err(reason) => events.push(self.fail(&skill, reason)),
            }
        }
    }

    /// After obstacles moved: keeps the path if it is still clear, else
    /// plans anew from where the base is through the rest of the route.
    /// `Ok(true)` when it replanned.
    fn recheck(&mut self) -> Result<bool, FailReason> {
        let obstacles = self.scene.obstacles();
        let q = self.scene.base_point();
        let (Some(task), Some(prm), Some(q)) = (self.task.as_mut(), self.prm.as_mut(), q) else { return Ok(false) };
        let Motion::Drive { route, boxes, path, s, stage, .. } = &mut task.motion else { return Ok(false) };
        let blocked = || FailReason::Blocked { route: route[*stage..].to_vec() };
        if obstacles.iter().any(|o| o.contains(q)) {
            return Err(blocked());
        }
        let rest = remaining(path, *s, q);
        if !rest.windows(2).any(|w| segment_hits_any(w[0], w[1], &obstacles)) {
            return Ok(false);
        }
        prm.set_obstacles(obstacles).map_err(|_| blocked())?;
        match prm.path_through(q, &boxes[*stage..], None) {
            Ok(Some(p)) => {
                *path = p;
                *s = 0.0;
                Ok(true)
            }
            _ => Err(blocked()),
        }
    }

    fn advance(&mut self, mut task: Task, events: &mut Vec<SimEvent>) {
        let tol = self.tolerance();
        match &mut task.motion {
            Motion::Drive { boxes, path, s, stage, travelled, .. } => {
                let len = path.length();
                let mut ds = self.speed * self.dt;
                let mut failing = false;
                if let Some(f) = task.fail_at {
                    // Of the whole drive: what was driven plus what is left of the
                    // current path (which a replan may have changed).
                    let limit = f * (*travelled + len - *s);
                    if *travelled + ds >= limit {
                        ds = (limit - *travelled).max(0.0);
                        failing = true;
                    }
                }
                let mut next = (*s + ds).min(len);
                if !failing {
                    next = self.off_face(path, next);
                }
                *travelled += next - *s;
                *s = next;
                let q = self.inside(path.point_at(next), &boxes[*stage..(*stage + 2).min(boxes.len())]);
                self.scene.set_base_point(q);
                while *stage + 1 < boxes.len()
                    && boxes[*stage + 1].contains_eps(q, 1e-9)
                    && !boxes[*stage].contains_eps(q, 1e-9)
                {
                    *stage += 1;
                }
                let done = next >= len;
                let skill = task.skill.clone();
                if failing {
                    let fraction = task.fail_at.unwrap_or(0.0);
                    events.push(self.end_of_step(|sim, t| sim.fail_at(&skill, FailReason::Injected { fraction }, t)));
                } else if done {
                    events.push(self.end_of_step(|sim, t| sim.finish_at(&skill, t)));
                } else {
                    self.task = Some(task);
                }
            }
            Motion::Arm { pick, object, region, elapsed } => {
                *elapsed += self.dt;
                let skill = task.skill.clone();
                if let Some(f) = task.fail_at.filter(|f| *elapsed >= f * self.arm_duration - tol) {
                    events
                        .push(self.end_of_step(|sim, t| sim.fail_at(&skill, FailReason::Injected { fraction: f }, t)));
                    return;
                }
                if *elapsed < self.arm_duration - tol {
                    self.task = Some(task);
                    return;
                }
                let (pick, object, region) = (*pick, *object, region.clone());
                if let Err(reason) = self.arm_ready(pick, object, &region) {
                    events.push(self.end_of_step(|sim, t| sim.fail_at(&skill, reason, t)));
                    return;
                }
                let name = self.scene.scen.objects[object].name.clone();
                let t = self.time() + self.dt;
                if pick {
                    self.scene.held = Some(object);
                    self.scene.carry();
                    events.push(SimEvent { time: t, kind: SimEventKind::Picked { object: name, from: region } });
                } else {
                    if let Some(p) = self.scene.representative(&region) {
                        self.scene.poses[object] = p;
                    }
                    self.scene.held = None;
                    events.push(SimEvent { time: t, kind: SimEventKind::Placed { object: name, on: region } });
                }
                events.push(self.end_of_step(|sim, t| sim.finish_at(&skill, t)));
            }
        }
    }

    /// An event stamped with the end of the step being taken.
    fn end_of_step(&mut self, f: impl FnOnce(&mut Self, f64) -> SimEvent) -> SimEvent {
        let t = self.time() + self.dt;
        f(self, t)
    }

    fn fail_at(&mut self, skill: &str, reason: FailReason, t: f64) -> SimEvent {
        let mut e = self.fail(skill, reason);
        e.time = t;
        e
    }

    fn finish_at(&mut self, skill: &str, t: f64) -> SimEvent {
        let mut e = self.finish(skill);
        e.time = t;
        e
    }

    /// A base resting exactly on a face between two regions grounds to
    /// both (an error of inverse grounding); move it on by at most a
    /// millimetre so that it is in one.
    fn off_face(&self, path: &Polyline, s: f64) -> f64 {
        let len = path.length();
        let mut t = s;
        for _ in 0..1000 {
            if t >= len || self.scene.base_regions_at(path.point_at(t)).len() <= 1 {
                return t;
            }
            t = (t + 1e-6).min(len);
        }
        t
    }

    /// A point of a path that runs along a face between two regions stays
    /// on it however far it goes on; such a point is pulled a micrometre
    /// towards the centre of the route region it is in, so that it grounds
    /// to one region.
    fn inside(&self, q: Point, route: &[PlaneBox]) -> Point {
        if self.scene.base_regions_at(q).len() <= 1 {
            return q;
        }
        for b in route.iter().filter(|b| b.contains_eps(q, 1e-9)) {
            let c = b.center();
            let d = crate::geometry::distance(q, c);
            if d > 0.0 {
                let p = crate::geometry::lerp(q, c, (1e-6 / d).min(1.0));
                if self.scene.base_regions_at(p).len() == 1 {
                    return p;
                }
            }
        }
        q
    }

    /// Emits `BaseLeft` / `BaseEntered` when the base's region changed.
    fn track_base(&mut self, events: &mut Vec<SimEvent>) {
        let Some(now) = self.scene.base_region().map(str::to_string) else { return };
        if self.base_at.as_deref() == Some(now.as_str()) {
            return;
        }
        let t = self.time();
        if let Some(old) = self.base_at.take() {
            events.push(SimEvent { time: t, kind: SimEventKind::BaseLeft { region: old } });
        }
        events.push(SimEvent { time: t, kind: SimEventKind::BaseEntered { region: now.clone() } });
        self.base_at = Some(now);
    }
}

/// The rest of a path from distance `s`, where the base is at `q`.
fn remaining(path: &Polyline, s: f64, q: Point) -> Vec<Point> {
    let mut out = vec![q];
    let mut acc = 0.0;
    let pts = path.points();
    for w in pts.windows(2) {
        acc += crate::geometry::distance(w[0], w[1]);
        if acc > s {
            out.push(w[1]);
        }
    }
    out
}

#[cfg(test)]
mod tests;
