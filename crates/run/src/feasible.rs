//! Repair's physical-feasibility hook at run time: a proposed transition of
//! a new skill must be something the robot can do. The scenario's geometry
//! decides what kind of move it is (the base between touching floor
//! regions; the arm moving one object between the end effector and a table
//! reachable from where the base stands); for base moves the robot's
//! motion planner then decides whether a collision-free path exists now.

use crate::robot::Robot;
use mend_recover::repair::{Feasibility, NewSkill, State as RepairState, Step};
use mend_world::{Scenario, State};

/// A repair step as a world state (the props it sets, true or false).
pub fn world_state(s: &RepairState) -> State {
    let mut out = State::new();
    for (name, value) in &s.0 {
        out.set(name.clone(), *value);
    }
    out
}

/// Whether the scenario's geometry allows the step at all
/// ([`Scenario::step_possible`]).
pub fn geometrically_possible(scenario: &Scenario, step: &Step) -> bool {
    scenario.step_possible(&step.pre.0, &step.post.0)
}

/// The hook handed to repair during a run.
pub struct RobotFeasibility<'a, R: Robot> {
    /// The scenario whose geometry judges what the robot cannot.
    pub scenario: &'a Scenario,
    /// The robot asked first ([`Robot::transition_feasible`]).
    pub robot: &'a mut R,
    /// Every transition judged, with the answer (for the log).
    pub judged: Vec<(String, bool)>,
}

impl<R: Robot> Feasibility for RobotFeasibility<'_, R> {
    fn feasible(&mut self, _: &NewSkill, step: &Step) -> bool {
        let ok = geometrically_possible(self.scenario, step)
            && self.robot.transition_feasible(&world_state(&step.pre), &world_state(&step.post)).unwrap_or(true);
        self.judged.push((step.description.clone(), ok));
        ok
    }
}
