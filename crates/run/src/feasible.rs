//! Repair's physical-feasibility hook at run time: a proposed transition of
//! a new skill must be something the robot can do. The scenario's geometry
//! decides what kind of move it is (the base between touching floor
//! regions; the arm moving one object between the end effector and a table
//! reachable from where the base stands); for base moves the robot's
//! motion planner then decides whether a collision-free path exists now.

use crate::robot::Robot;
use mend_recover::repair::{Feasibility, NewSkill, State as RepairState, Step};
use mend_world::{ObjectType, Scenario, State};

/// A repair step as a world state (the props it sets, true or false).
pub fn world_state(s: &RepairState) -> State {
    let mut out = State::new();
    for (name, value) in &s.0 {
        out.set(name.clone(), *value);
    }
    out
}

/// Where a (partial) state puts `object`, when it puts it in exactly one place.
fn location<'s>(scenario: &'s Scenario, s: &RepairState, object: &str) -> Option<&'s str> {
    let o = scenario.object(object)?;
    let mut at = o.locations.iter().filter(|l| s.0.iter().any(|(n, v)| *v && *n == o.prop(l)));
    match (at.next(), at.next()) {
        (Some(l), None) => Some(l.as_str()),
        _ => None,
    }
}

/// Whether the scenario's geometry allows the step at all.
pub fn geometrically_possible(scenario: &Scenario, step: &Step) -> bool {
    let Some(base) = scenario.robot() else { return true };
    let Some(base_at) = location(scenario, &step.pre, &base.name) else { return false };
    let mut moved = 0;
    for o in scenario.objects.iter().filter(|o| o.controllable()) {
        let (Some(a), Some(b)) = (location(scenario, &step.pre, &o.name), location(scenario, &step.post, &o.name))
        else {
            return false;
        };
        if a == b {
            continue;
        }
        moved += 1;
        let ok = match (scenario.region(a), scenario.region(b)) {
            (Some(p), Some(q)) if o.kind == ObjectType::Mobile => match (p.aabb(), q.aabb()) {
                (Some(p), Some(q)) => p.adjacent(q),
                _ => false,
            },
            (Some(p), Some(q)) if p.is_end_effector() != q.is_end_effector() => {
                let table = if p.is_end_effector() { q } else { p };
                table.reach.iter().any(|r| r == base_at)
            }
            _ => false,
        };
        if !ok {
            return false;
        }
    }
    moved == 1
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
