//! Repair's physical-feasibility hook at run time: a proposed transition of
//! a new skill must be something the robot can do. The scenario's geometry
//! decides what kind of move it is (the base between touching floor
//! regions; the arm moving one object between the end effector and a table
//! reachable from where the base stands); for base moves the robot's
//! motion planner then decides whether a collision-free path exists now.

use crate::robot::Robot;
use mend_recover::repair::{AllowedMoves, Feasibility, Move, NewSkill, State as RepairState, Step};
use mend_world::{Object, ObjectType, Scenario, State};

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

/// The steps the scenario allows a new skill, as repair's allowed-moves
/// relation: every base move between touching regions and every pick and
/// place at a table reachable from where the base stands, each confirmed
/// by [`Scenario::step_possible`] (so repair proposes only moves the
/// feasibility hook can confirm). Objects not involved in a step are put
/// anywhere: the rule does not look at them.
pub fn scenario_moves(scenario: &Scenario) -> AllowedMoves {
    let controllable: Vec<&Object> = scenario.objects.iter().filter(|o| o.controllable()).collect();
    let base = scenario.robot();
    let mut moves = Vec::new();
    for o in &controllable {
        // Where every other controllable object is while `o` moves.
        let others: Vec<(String, bool)> = controllable
            .iter()
            .filter(|p| p.name != o.name && base.is_none_or(|b| b.name != p.name))
            .filter_map(|p| p.locations.first().map(|l| (p.prop(l), true)))
            .collect();
        let base_spots: Vec<Option<String>> = match base {
            Some(b) if b.name != o.name => b.locations.iter().map(|l| Some(b.prop(l))).collect(),
            _ => vec![None],
        };
        for (from, to) in location_pairs(scenario, o) {
            for spot in &base_spots {
                let guard: Vec<(String, bool)> = spot.iter().map(|s| (s.clone(), true)).collect();
                let state = |at: &str| {
                    let mut s = others.clone();
                    s.extend(guard.iter().cloned());
                    s.push((o.prop(at), true));
                    s
                };
                if scenario.step_possible(&state(from), &state(to)) {
                    let (a, b) = (o.prop(from), o.prop(to));
                    moves.push(Move {
                        guard: guard.clone(),
                        from: vec![(a.clone(), true), (b.clone(), false)],
                        to: vec![(a, false), (b, true)],
                    });
                }
            }
        }
    }
    AllowedMoves { moves }
}

/// Pairs of `o`'s locations a step might move it between: for a mobile
/// object only regions whose boxes touch (the rest cannot pass
/// [`Scenario::step_possible`], and a grid of hundreds of regions has too
/// many pairs to ask about), else every pair.
fn location_pairs<'s>(scenario: &Scenario, o: &'s Object) -> Vec<(&'s str, &'s str)> {
    let boxes: Vec<Option<&mend_world::Aabb>> =
        o.locations.iter().map(|l| scenario.region(l).and_then(|r| r.aabb())).collect();
    let mut out = Vec::new();
    for (i, p) in o.locations.iter().enumerate() {
        for (j, q) in o.locations.iter().enumerate() {
            let touching = match (boxes[i], boxes[j]) {
                (Some(a), Some(b)) => a.adjacent(b),
                _ => true,
            };
            if i != j && (o.kind != ObjectType::Mobile || touching) {
                out.push((p.as_str(), q.as_str()));
            }
        }
    }
    out
}
