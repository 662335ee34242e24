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

mod disturbing;
mod events;
mod moving;
mod starting;

use std::collections::BTreeMap;

use mend_world::{InputState, Poses, Scenario, Skill};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

pub use self::events::{Applied, SimEvent, SimEventKind, SkillState};
use crate::action::Action;
use crate::error::{FailReason, SimError};
use crate::feasibility::TransitionChecker;
use crate::geometry::{PlaneBox, Point};
use crate::planner::{Prm, PrmConfig};
use crate::polyline::Polyline;
use crate::scene::Scene;
use crate::script::Script;
use crate::sensing::{read, Fault, Reading, SimOptions};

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
    /// An injected hang: it runs and never moves.
    hangs: bool,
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

    /// The scenario simulated.
    pub fn scenario(&self) -> &Scenario {
        &self.scene.scen
    }

    /// Simulated seconds since the start.
    pub fn time(&self) -> f64 {
        self.steps as f64 * self.dt
    }

    /// The length of a step, seconds.
    pub fn dt(&self) -> f64 {
        self.dt
    }

    /// Steps taken since the start.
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

    /// The last started skill and how it is doing.
    pub fn skill_state(&self) -> &SkillState {
        &self.state
    }

    /// The skill being executed.
    pub fn active_skill(&self) -> Option<&str> {
        self.task.as_ref().map(|t| t.skill.as_str())
    }

    /// Whether a skill is being executed.
    pub fn is_running(&self) -> bool {
        self.task.is_some()
    }

    /// Where the robot base is in the plane, if the scenario has one.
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
        let hangs = self
            .options
            .faults
            .iter()
            .any(|f| matches!(f, Fault::HangSkill { skill: s, occurrence } if s == skill && *occurrence == count));
        events.push(SimEvent {
            time: now,
            kind: SimEventKind::SkillStarted { skill: skill.into(), action: action.clone() },
        });
        match self.prepare(&action) {
            Ok(motion) => {
                self.task = Some(Task { skill: skill.into(), motion, fresh: true, fail_at, hangs });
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
}

#[cfg(test)]
mod tests;
