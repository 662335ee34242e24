//! [`Robot`] over mend-sim's kinematic simulator: what `mend run` drives by
//! default, and the model of what a real robot adapter must do.

use crate::events::{Event, EventKind};
use crate::robot::{ReadingError, Robot, RobotError, SkillStatus};
use mend_sim::{Action, Applied, SimEvent, SimOptions, Simulator, SkillState, TransitionChecker};
use mend_world::{inverse_ground, InputState, Scenario, Skill, State};

/// A [`Robot`] over mend-sim's [`Simulator`]: one simulator step per reading,
/// its events translated into the log's, its roadmap judging repair's new
/// transitions.
pub struct SimRobot {
    sim: Simulator,
    checker: Option<TransitionChecker>,
    /// The base's pose is logged on every region change and at least this
    /// often while it moves, so the report can draw the path.
    pose_every: u64,
    since_pose: u64,
    /// Simulator events of `execute`/`stop`, reported with the next advance.
    pending: Vec<SimEvent>,
}

impl SimRobot {
    /// The simulated robot at the scenario's initial placement; errors as
    /// [`Simulator::new`] does.
    pub fn new(scenario: &Scenario, options: SimOptions) -> Result<SimRobot, mend_sim::SimError> {
        let sim = Simulator::new(scenario, options)?;
        // Without floor regions there is nothing to plan; the loop then
        // judges transitions from the scenario's geometry alone.
        let checker = sim.transition_checker().ok();
        Ok(SimRobot { sim, checker, pose_every: 5, since_pose: 0, pending: Vec::new() })
    }

    /// The simulated robot of a run that a log records, as it was at the
    /// log's last event (run time `until`): the scenario's simulator given
    /// the logged `commands` (the `skill_started` and `skill_stopped`
    /// events, in order) at the times they were given. The simulator is
    /// deterministic, so this is the world of the logged run, with the
    /// disturbances that fired already done (they are checked against the
    /// `disturbances` the log names, which tells a different scenario or
    /// seed apart) and the rest of its script still to come.
    pub fn resumed(
        scenario: &Scenario,
        options: SimOptions,
        commands: &[Event],
        disturbances: &[String],
        until: f64,
    ) -> Result<SimRobot, ReplayError> {
        let mut robot = SimRobot::new(scenario, options)?;
        let dt = robot.sim.dt();
        // A command given at step k is logged with the events of the step
        // after it, at time (k + 1) dt.
        let step_of = |t: f64| ((t / dt).round() as u64).saturating_sub(1);
        let mut fired = Vec::new();
        for e in commands {
            robot.replay_until(step_of(e.t), &mut fired);
            match &e.kind {
                EventKind::SkillStarted { skill, primitive, path, object, target } => {
                    let action = Action::from_parts(primitive, Some(path), object.as_deref(), target.as_deref())
                        .ok_or_else(|| ReplayError::Command { t: e.t, skill: skill.clone() })?;
                    robot.sim.start(skill, action)?;
                }
                EventKind::SkillStopped { .. } => {
                    robot.sim.stop();
                }
                _ => {}
            }
        }
        let last = (until / dt).round() as u64;
        robot.replay_until(last, &mut fired);
        // The log may have been cut after the first events of its last step:
        // what fired in that step and is not logged is reported again with
        // the next step (the world has it already).
        let names: Vec<&str> = fired.iter().map(|(_, e)| e.0.as_str()).collect();
        let logged: Vec<&str> = disturbances.iter().map(String::as_str).collect();
        let lost_in_last_step = fired.iter().skip(logged.len()).all(|(step, _)| *step == last);
        if !names.starts_with(&logged) || !lost_in_last_step {
            let replayed = names.iter().map(|n| n.to_string()).collect();
            return Err(ReplayError::Disturbances { logged: disturbances.to_vec(), replayed });
        }
        robot.pending = fired.into_iter().skip(logged.len()).map(|(_, (_, e))| e).collect();
        Ok(robot)
    }

    /// Steps the simulator until it has taken `steps` steps, noting the
    /// disturbances that fire and counting towards the next logged pose as
    /// [`Robot::advance`] does (so the resumed log goes on as the cut one
    /// would have).
    fn replay_until(&mut self, steps: u64, fired: &mut Vec<Fired>) {
        while self.sim.steps() < steps {
            for e in self.sim.step() {
                match &e.kind {
                    mend_sim::SimEventKind::DisturbanceFired { name, .. } => {
                        fired.push((self.sim.steps(), (name.clone(), e)));
                    }
                    mend_sim::SimEventKind::BaseEntered { .. } => self.since_pose = 0,
                    _ => {}
                }
            }
            self.count_pose_step();
        }
    }

    /// One more step towards the next periodic pose; `true` when it is due.
    fn count_pose_step(&mut self) -> bool {
        if !self.sim.is_running() {
            return false;
        }
        self.since_pose += 1;
        if self.since_pose < self.pose_every {
            return false;
        }
        self.since_pose = 0;
        true
    }

    /// Starts one leg of a skill as the JSON-lines protocol's `execute`
    /// spells it (the action, not the skill's definition): what a robot
    /// program built on the simulator does with the command it is sent.
    pub fn start_action(&mut self, skill: &str, action: Action) -> Result<(), RobotError> {
        let events = self.sim.start(skill, action).map_err(|e| RobotError(e.to_string()))?;
        self.pending.extend(events);
        Ok(())
    }

    /// The simulator, to look at its state.
    pub fn simulator(&self) -> &Simulator {
        &self.sim
    }

    /// The simulator, e.g. to set user inputs from outside.
    pub fn simulator_mut(&mut self) -> &mut Simulator {
        &mut self.sim
    }

    /// The base's current pose as a log event.
    pub fn base_pose(&self) -> Option<EventKind> {
        let robot = self.sim.scenario().robot()?;
        let p = self.sim.base_point()?;
        Some(EventKind::Pose {
            object: robot.name.clone(),
            position: vec![p[0], p[1]],
            region: self.sim.base_region().map(str::to_string),
        })
    }

    fn convert(&mut self, events: Vec<SimEvent>) -> Vec<EventKind> {
        let mut out = Vec::new();
        for e in events {
            match e.kind {
                mend_sim::SimEventKind::SkillStarted { skill, action } => {
                    let (primitive, path, object, target) = match action {
                        Action::Drive { regions } => ("move_base", regions, None, None),
                        Action::Pick { object, from } => ("pick", Vec::new(), Some(object), Some(from)),
                        Action::Place { object, on } => ("place", Vec::new(), Some(object), Some(on)),
                    };
                    out.push(EventKind::SkillStarted { skill, primitive: primitive.into(), path, object, target });
                }
                mend_sim::SimEventKind::SkillFinished { skill } => out.push(EventKind::SkillFinished { skill }),
                mend_sim::SimEventKind::SkillFailed { skill, reason } => {
                    out.push(EventKind::SkillFailed { skill, reason: reason.to_string() })
                }
                mend_sim::SimEventKind::SkillStopped { skill } => out.push(EventKind::SkillStopped { skill }),
                mend_sim::SimEventKind::BaseEntered { .. } => {
                    self.since_pose = 0;
                    out.extend(self.base_pose());
                }
                mend_sim::SimEventKind::DisturbanceFired { name, effects, .. } => {
                    let mut moved = Vec::new();
                    let effects = effects
                        .into_iter()
                        .map(|a| match a {
                            Applied::Moved { object, pose, region } => {
                                let text = format!("move {object} -> {}", region.as_deref().unwrap_or("?"));
                                moved.push(EventKind::Pose { object, position: pose, region });
                                text
                            }
                            Applied::Set { input, value } => format!("set {input} = {value}"),
                        })
                        .collect();
                    out.push(EventKind::Disturbance { name, effects });
                    out.extend(moved);
                }
                mend_sim::SimEventKind::Picked { .. }
                | mend_sim::SimEventKind::Placed { .. }
                | mend_sim::SimEventKind::BaseLeft { .. }
                | mend_sim::SimEventKind::Replanned { .. }
                | mend_sim::SimEventKind::TimeLimit => {}
            }
        }
        out
    }
}

/// A disturbance fired while a world is rebuilt: the number of the step
/// it ended, its name and its event.
type Fired = (u64, (String, SimEvent));

/// Why the simulated world of a log could not be rebuilt
/// ([`SimRobot::resumed`]).
#[derive(Debug, thiserror::Error)]
pub enum ReplayError {
    /// The simulator refused the scenario or a logged command.
    #[error(transparent)]
    Sim(#[from] mend_sim::SimError),
    /// A `skill_started` event does not say what the skill did.
    #[error("the skill_started of `{skill}` at {t} s does not say what the skill does")]
    Command {
        /// Its time.
        t: f64,
        /// The skill.
        skill: String,
    },
    /// The world given the logged commands does not do what the log says
    /// it did: the scenario or the seed is not the run's.
    #[error(
        "the simulated world does not go as logged (the scenario or the seed is not the logged run's): the log has \
         the disturbances [{}], the scenario fires [{}]",
        .logged.join("; "),
        .replayed.join("; ")
    )]
    Disturbances {
        /// The names the log holds, in order.
        logged: Vec<String>,
        /// The names the scenario fired given the same commands.
        replayed: Vec<String>,
    },
}

impl Robot for SimRobot {
    fn inputs(&mut self) -> Result<InputState, ReadingError> {
        if let Some(first) = self.sim.missing().first() {
            return Err(ReadingError::Missing(first.clone()));
        }
        inverse_ground(self.sim.scenario(), self.sim.poses()).map_err(|e| ReadingError::Ungroundable(e.to_string()))
    }

    fn execute(&mut self, skill: &Skill) -> Result<(), RobotError> {
        let events = self.sim.start_skill(skill).map_err(|e| RobotError(e.to_string()))?;
        // Start events are reported with the next advance; a skill that
        // cannot start fails at once and shows up in `finished()`.
        self.pending.extend(events);
        Ok(())
    }

    fn finished(&self) -> SkillStatus {
        match self.sim.skill_state() {
            SkillState::Idle | SkillState::Stopped { .. } => SkillStatus::Idle,
            SkillState::Running { skill } => SkillStatus::Running(skill.clone()),
            SkillState::Finished { skill } => SkillStatus::Finished(skill.clone()),
            SkillState::Failed { skill, reason } => {
                SkillStatus::Failed { skill: skill.clone(), reason: reason.to_string() }
            }
        }
    }

    fn stop(&mut self) {
        let e = self.sim.stop();
        self.pending.extend(e);
    }

    fn advance(&mut self) -> Vec<EventKind> {
        let mut events = std::mem::take(&mut self.pending);
        events.extend(self.sim.step());
        let mut out = self.convert(events);
        if self.count_pose_step() {
            out.extend(self.base_pose());
        }
        out
    }

    fn now(&self) -> f64 {
        self.sim.time()
    }

    fn transition_feasible(&mut self, pre: &State, post: &State) -> Option<bool> {
        let checker = self.checker.as_mut()?;
        let now = self.sim.grounded();
        checker.set_obstacles_from_state(&now);
        match checker.check_step(pre, post) {
            Ok(Some(f)) => Some(f.feasible),
            // Not a base move: the planner has nothing to say.
            Ok(None) => None,
            Err(_) => Some(false),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn factory() -> Scenario {
        mend_world::load_scenario(&mend_test_support::repo("examples/factory.toml")).unwrap()
    }

    /// Drives `robot` as the run loop does: a command before a step, its
    /// events logged with the robot's time after it.
    fn drive(robot: &mut SimRobot, scen: &Scenario, plan: &[(usize, Option<&str>)]) -> Vec<Event> {
        let mut log = Vec::new();
        for &(steps, command) in plan {
            match command {
                Some(name) => robot.execute(scen.skills.iter().find(|s| s.name == name).unwrap()).unwrap(),
                None => robot.stop(),
            }
            for _ in 0..steps {
                let events = robot.advance();
                log.extend(events.into_iter().map(|k| Event::new(robot.now(), k)));
            }
        }
        log
    }

    #[test]
    fn the_world_of_a_log_is_rebuilt_from_its_commands() {
        let scen = factory();
        let mut robot = SimRobot::new(&scen, SimOptions::default()).unwrap();
        // pick3 moves the stone (a disturbance), is stopped half-way and
        // started again, then the cup is picked and the base drives off.
        let plan = [(10, Some("pick3")), (3, None), (25, Some("pick3")), (25, Some("place3")), (40, Some("pick1"))];
        let log = drive(&mut robot, &scen, &plan);
        let plan_more = [(17, Some("move2"))];
        let more = drive(&mut robot, &scen, &plan_more);
        let commands: Vec<Event> = [&log[..], &more[..]]
            .concat()
            .into_iter()
            .filter(|e| matches!(e.kind, EventKind::SkillStarted { .. } | EventKind::SkillStopped { .. }))
            .collect();
        let fired: Vec<String> = [&log[..], &more[..]]
            .concat()
            .iter()
            .filter_map(|e| match &e.kind {
                EventKind::Disturbance { name, .. } => Some(name.clone()),
                _ => None,
            })
            .collect();
        assert!(fired.iter().any(|f| f.contains("stone")), "{fired:?}");
        let rebuilt = SimRobot::resumed(&scen, SimOptions::default(), &commands, &fired, robot.now()).unwrap();
        assert_eq!(rebuilt.now(), robot.now());
        assert_eq!(rebuilt.sim.truth(), robot.sim.truth(), "every object where it was");
        assert_eq!(rebuilt.sim.held(), robot.sim.held());
        assert_eq!(rebuilt.sim.active_skill(), Some("move2"), "the drive goes on");
        assert_eq!(rebuilt.sim.planned_path(), robot.sim.planned_path());
        // Another world (a disturbance the log does not have) is refused.
        let other = SimRobot::resumed(&scen, SimOptions::default(), &commands, &fired[1..], robot.now());
        assert!(matches!(other, Err(ReplayError::Disturbances { .. })));
    }
}
