//! What the simulator executes: a primitive with its physical arguments.
//!
//! A skill of the abstraction is a set of symbolic transitions; the
//! simulator needs the region sequence to drive through, or the object and
//! table the arm works on. [`Action::from_skill`] and
//! [`Action::from_transitions`] read that off the transitions, so a skill
//! created by repair at runtime (given only as pre/post states) is executed
//! the same way as one written in the scenario.

use mend_world::{InputState, Primitive, RegionType, Scenario, Shape, Skill, State};
use serde::Serialize;

use crate::error::SimError;

/// A primitive and its arguments.
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
#[serde(tag = "primitive", rename_all = "snake_case")]
pub enum Action {
    /// Drive the base through floor regions in order; the first one is
    /// where the base is.
    Drive {
        /// The floor regions to drive through, in order.
        regions: Vec<String>,
    },
    /// Pick `object` from table `from` into the end effector.
    Pick {
        /// The object to pick.
        object: String,
        /// The table it is on.
        from: String,
    },
    /// Place the held `object` on table `on`.
    Place {
        /// The object in the end effector.
        object: String,
        /// The table to put it on.
        on: String,
    },
}

impl Action {
    /// The robot primitive that carries the action out.
    pub fn primitive(&self) -> Primitive {
        match self {
            Action::Drive { .. } => Primitive::MoveBase,
            Action::Pick { .. } => Primitive::Pick,
            Action::Place { .. } => Primitive::Place,
        }
    }

    /// The action a primitive's name and its arguments spell, as the
    /// JSON-lines protocol's `execute` and the log's `skill_started` write
    /// them: `regions` to drive through for `move_base`; for `pick` and
    /// `place`, the `object` and the `table` (where it is picked from, or
    /// put on). `None` for another name or a missing argument.
    pub fn from_parts(
        primitive: &str,
        regions: Option<&[String]>,
        object: Option<&str>,
        table: Option<&str>,
    ) -> Option<Action> {
        let arm = || Some((object?.to_string(), table?.to_string()));
        Some(match primitive {
            "move_base" => Action::Drive { regions: regions?.to_vec() },
            "pick" => arm().map(|(object, from)| Action::Pick { object, from })?,
            "place" => arm().map(|(object, on)| Action::Place { object, on })?,
            _ => return None,
        })
    }

    /// The action of a scenario skill from the input state `current` (which
    /// decides where a skill with several starting points starts).
    pub fn from_skill(scen: &Scenario, skill: &Skill, current: &InputState) -> Result<Action, SimError> {
        let transitions: Vec<(&State, &State)> =
            skill.steps.iter().flat_map(|st| st.posts.iter().map(move |p| (&st.pre, p))).collect();
        Action::from_transitions(scen, &skill.name, skill.primitive, &transitions, current)
    }

    /// The action of symbolic transitions `(pre, post)` executed with
    /// `primitive` (for new skills from repair). `name` only names the skill
    /// in errors.
    ///
    /// - `MoveBase`: starting from the base's region in `current`, follow
    ///   the transitions that move the base (preferring, where several leave
    ///   a region, the first whose precondition holds in `current`) until
    ///   none leads on or a region would be visited twice.
    /// - `Pick` / `Place`: the manipulation object that goes from a table to
    ///   the end effector (a pick) or back (a place) in the first transition
    ///   whose precondition holds in `current` (else the first transition).
    ///   One skill may do both, one transition per execution: repair derives
    ///   from a pick a skill that picks an object from where it fell and
    ///   places it on its goal. A skill none of whose transitions is its
    ///   primitive is an error.
    pub fn from_transitions(
        scen: &Scenario,
        name: &str,
        primitive: Primitive,
        transitions: &[(&State, &State)],
        current: &InputState,
    ) -> Result<Action, SimError> {
        let bad = |message: String| SimError::Skill { skill: name.to_string(), message };
        if transitions.is_empty() {
            return Err(bad("it has no transitions".into()));
        }
        match primitive {
            Primitive::MoveBase => drive(scen, transitions, current).map_err(bad),
            Primitive::Pick | Primitive::Place => arm(scen, primitive, transitions, current).map_err(bad),
        }
    }
}

/// The one location of `object` a (partial) state puts it in.
fn location_in<'a>(scen: &'a Scenario, object: &str, state: &State) -> Option<&'a str> {
    let o = scen.object(object)?;
    let mut it = o.locations.iter().filter(|l| state.get(&o.prop(l)) == Some(true));
    match (it.next(), it.next()) {
        (Some(l), None) => Some(l.as_str()),
        _ => None,
    }
}

fn current_location<'a>(scen: &'a Scenario, object: &str, current: &InputState) -> Option<&'a str> {
    let o = scen.object(object)?;
    o.locations.iter().find(|l| current.is_true(&o.prop(l))).map(String::as_str)
}

fn drive(scen: &Scenario, transitions: &[(&State, &State)], current: &InputState) -> Result<Action, String> {
    let robot = scen.robot().ok_or("a move skill needs a robot base")?;
    let moves: Vec<(&str, &str, bool)> = transitions
        .iter()
        .filter_map(|(pre, post)| {
            let a = location_in(scen, &robot.name, pre)?;
            let b = location_in(scen, &robot.name, post)?;
            (a != b).then_some((a, b, pre.holds_in(current)))
        })
        .collect();
    if moves.is_empty() {
        return Err(format!("no transition moves the base `{}`", robot.name));
    }
    let start = current_location(scen, &robot.name, current)
        .ok_or_else(|| format!("the base `{}` is in no region in the current state", robot.name))?;
    let mut regions = vec![start.to_string()];
    let mut here = start;
    loop {
        let leaving = moves.iter().filter(|m| m.0 == here);
        let next = leaving.clone().find(|m| m.2).or_else(|| leaving.clone().next()).map(|m| m.1);
        match next {
            Some(n) if !regions.iter().any(|r| r == n) => {
                regions.push(n.to_string());
                here = n;
            }
            _ => break,
        }
    }
    if regions.len() < 2 {
        return Err(format!("no transition moves the base out of `{start}`, where it is"));
    }
    Ok(Action::Drive { regions })
}

fn is_ee(scen: &Scenario, location: &str) -> bool {
    scen.region(location).is_some_and(|r| matches!(r.shape, Shape::EndEffector))
}

fn arm(
    scen: &Scenario,
    primitive: Primitive,
    transitions: &[(&State, &State)],
    current: &InputState,
) -> Result<Action, String> {
    let chosen = transitions.iter().find(|(pre, _)| pre.holds_in(current)).unwrap_or(&transitions[0]);
    let Some((object, from, to)) = arm_move(scen, chosen.0, chosen.1) else {
        return Err("no transition moves a manipulation object between a table and the end effector".into());
    };
    // A pick goes to the end effector, a place leaves it.
    let leg = if is_ee(scen, to) { Primitive::Pick } else { Primitive::Place };
    let primitive_somewhere = transitions.iter().filter_map(|(p, q)| arm_move(scen, p, q)).any(|(_, _, b)| {
        let pick = is_ee(scen, b);
        (primitive == Primitive::Pick) == pick
    });
    if leg != primitive && !primitive_somewhere {
        return Err(format!("it moves `{object}` from `{from}` to `{to}`, which is not a {}", primitive.name()));
    }
    Ok(match leg {
        Primitive::Pick => Action::Pick { object, from: from.to_string() },
        _ => Action::Place { object, on: to.to_string() },
    })
}

/// The manipulation object that `pre -> post` moves between a table and
/// the end effector, with where from and where to.
fn arm_move<'a>(scen: &'a Scenario, pre: &State, post: &State) -> Option<(String, &'a str, &'a str)> {
    scen.objects.iter().filter(|o| o.kind == RegionType::Manipulation).find_map(|o| {
        let a = location_in(scen, &o.name, pre)?;
        let b = location_in(scen, &o.name, post)?;
        (a != b && is_ee(scen, a) != is_ee(scen, b)).then(|| (o.name.clone(), a, b))
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use mend_test_support::scenarios::CORRIDOR_WITH_DESK;

    /// The corridor with a desk and skills of every primitive.
    fn scen_text() -> String {
        format!(
            r#"{CORRIDOR_WITH_DESK}[skills]
go = "a -> b -> c"
back = "c -> b -> a"
pick = "pick cup from shelf"
place = "place cup on desk"
hop = {{ primitive = "move_base", steps = ["base in a -> base in b", "base in b -> base in c | base in a"], initial = ["base in a"] }}
[task]
goals = ["p_base_c"]
"#
        )
    }

    fn scen() -> Scenario {
        mend_world::parse_scenario("a.toml", &scen_text()).unwrap()
    }

    fn state(s: &[&str]) -> InputState {
        InputState::from_true(s.iter().copied())
    }

    #[test]
    fn a_path_skill_drives_its_regions_in_order() {
        let s = scen();
        let go = s.skill("go").unwrap();
        let a = Action::from_skill(&s, go, &state(&["p_base_a", "p_cup_shelf"])).unwrap();
        assert_eq!(a, Action::Drive { regions: vec!["a".into(), "b".into(), "c".into()] });
        // Started half-way, the rest of the route.
        let a = Action::from_skill(&s, go, &state(&["p_base_b", "p_cup_shelf"])).unwrap();
        assert_eq!(a, Action::Drive { regions: vec!["b".into(), "c".into()] });
        let e = Action::from_skill(&s, go, &state(&["p_base_c"])).unwrap_err();
        assert!(e.to_string().contains("out of `c`"), "{e}");
    }

    #[test]
    fn branching_takes_the_first_post_and_never_loops() {
        let s = scen();
        let hop = s.skill("hop").unwrap();
        let a = Action::from_skill(&s, hop, &state(&["p_base_a"])).unwrap();
        assert_eq!(a, Action::Drive { regions: vec!["a".into(), "b".into(), "c".into()] });
        let base = s.object("base").unwrap();
        let at = |r: &str| {
            let mut st = State::new();
            st.place(base, r);
            st
        };
        let (a_, b_) = (at("a"), at("b"));
        let cycle = [(&a_, &b_), (&b_, &a_)];
        let act = Action::from_transitions(&s, "new", Primitive::MoveBase, &cycle, &state(&["p_base_a"])).unwrap();
        assert_eq!(act, Action::Drive { regions: vec!["a".into(), "b".into()] });
    }

    #[test]
    fn pick_and_place_name_object_and_table() {
        let s = scen();
        let cur = state(&["p_base_b", "p_cup_shelf"]);
        assert_eq!(
            Action::from_skill(&s, s.skill("pick").unwrap(), &cur).unwrap(),
            Action::Pick { object: "cup".into(), from: "shelf".into() }
        );
        assert_eq!(
            Action::from_skill(&s, s.skill("place").unwrap(), &cur).unwrap(),
            Action::Place { object: "cup".into(), on: "desk".into() }
        );
    }

    #[test]
    fn a_skill_that_picks_and_then_places_does_one_leg_per_execution() {
        // What repair derives from a pick when a held cup fell on the shelf:
        // back into the gripper, then onto the desk, as one skill.
        let s = scen();
        let cup = s.object("cup").unwrap();
        let at = |r: &str| {
            let mut st = State::new();
            st.place(cup, r);
            st
        };
        let (shelf, ee, desk) = (at("shelf"), at("ee"), at("desk"));
        let legs = [(&shelf, &ee), (&ee, &desk)];
        let from = |held: &str| state(&["p_base_b", held]);
        let pick = Action::from_transitions(&s, "pick4", Primitive::Pick, &legs, &from("p_cup_shelf")).unwrap();
        assert_eq!(pick, Action::Pick { object: "cup".into(), from: "shelf".into() });
        let place = Action::from_transitions(&s, "pick4", Primitive::Pick, &legs, &from("p_cup_ee")).unwrap();
        assert_eq!(place, Action::Place { object: "cup".into(), on: "desk".into() });
        assert_eq!(place.primitive(), Primitive::Place, "the robot is told what the leg does");
    }

    #[test]
    fn a_primitive_that_does_not_match_its_transitions_is_an_error() {
        let s = scen();
        let pick = s.skill("pick").unwrap();
        let t: Vec<(&State, &State)> = pick.steps.iter().map(|st| (&st.pre, &st.posts[0])).collect();
        let e = Action::from_transitions(&s, "odd", Primitive::Place, &t, &InputState::new()).unwrap_err();
        assert!(matches!(&e, SimError::Skill { skill, .. } if skill == "odd"), "{e}");
        assert!(Action::from_transitions(&s, "none", Primitive::Pick, &[], &InputState::new()).is_err());
        let go = s.skill("go").unwrap();
        assert!(Action::from_skill(&s, go, &InputState::new()).is_err(), "the base is nowhere");
    }
}
