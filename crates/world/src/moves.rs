//! Which single steps the workspace allows: the rule by which a new skill's
//! transition is physically possible at all, before a motion planner or the
//! robot is asked whether it is possible now. The base moves between
//! touching floor regions; the arm moves one object between the end
//! effector and a table reachable from where the base stands; one
//! controllable object moves per step.

use crate::model::{Object, ObjectType, Scenario};

impl Scenario {
    /// Whether the workspace allows a step from `pre` to `post`, two
    /// (partial) states given as propositions with their values: exactly
    /// one controllable object changes place, each controllable object is
    /// in exactly one place in both, and the change is a base move between
    /// adjacent regions or a pick/place at a table reachable from the
    /// base's region. A scenario without a robot allows every step.
    pub fn step_possible(&self, pre: &[(String, bool)], post: &[(String, bool)]) -> bool {
        let Some(base) = self.robot() else { return true };
        let Some(base_at) = self.only_place(pre, &base.name) else { return false };
        let mut moved = 0;
        for o in self.objects.iter().filter(|o| o.controllable()) {
            let (Some(from), Some(to)) = (self.only_place(pre, &o.name), self.only_place(post, &o.name)) else {
                return false;
            };
            if from == to {
                continue;
            }
            moved += 1;
            if self.move_allowed(o, from, to, Some(base_at)).is_err() {
                return false;
            }
        }
        moved == 1
    }

    /// Whether the workspace lets `object` go from location `from` to `to`
    /// in one step, or why not: a floor object between regions whose boxes
    /// share a face; a table object between a table and the end effector,
    /// at a table reachable from `base_at` when the base's region is known.
    pub(crate) fn move_allowed<'s>(
        &'s self,
        o: &Object,
        from: &'s str,
        to: &'s str,
        base_at: Option<&'s str>,
    ) -> Result<(), MoveProblem<'s>> {
        let (Some(p), Some(q)) = (self.region(from), self.region(to)) else {
            return Err(MoveProblem::NotRegions(from, to));
        };
        if o.kind == ObjectType::Mobile {
            return match (p.aabb(), q.aabb()) {
                (Some(a), Some(b)) if a.adjacent(b) => Ok(()),
                _ => Err(MoveProblem::NotAdjacent(from, to)),
            };
        }
        if p.is_end_effector() == q.is_end_effector() {
            return Err(MoveProblem::NotThroughTheHand);
        }
        let table = if p.is_end_effector() { q } else { p };
        match base_at {
            Some(b) if !table.reach.iter().any(|r| r == b) => Err(MoveProblem::OutOfReach(table, b)),
            _ => Ok(()),
        }
    }

    /// Where `state` puts `object`, when it puts it in exactly one place.
    fn only_place<'s>(&'s self, state: &[(String, bool)], object: &str) -> Option<&'s str> {
        let o = self.object(object)?;
        // By the state's true propositions (a few), not by the object's
        // places (hundreds on a grid), and without spelling a name per
        // place: repair's moves ask this for every pair of places.
        let prefix = crate::model::prop_name(&o.name, "");
        let mut at = state
            .iter()
            .filter(|(_, v)| *v)
            .filter_map(|(n, _)| n.strip_prefix(prefix.as_str()))
            .filter_map(|rest| o.locations.iter().find(|l| *l == rest));
        match (at.next(), at.next()) {
            (Some(l), None) => Some(l.as_str()),
            _ => None,
        }
    }
}

/// Why a single step is not possible (spelled out only when shown:
/// repair asks about every pair of places and most are not possible).
#[derive(Debug)]
pub(crate) enum MoveProblem<'s> {
    /// A name that is not a region.
    NotRegions(&'s str, &'s str),
    /// Floor regions whose boxes share no face.
    NotAdjacent(&'s str, &'s str),
    /// Table to table or hand to hand.
    NotThroughTheHand,
    /// A table the arm does not reach from where the base stands.
    OutOfReach(&'s crate::model::Region, &'s str),
}

impl std::fmt::Display for MoveProblem<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            MoveProblem::NotRegions(a, b) => write!(f, "`{a}` or `{b}` is not a region"),
            MoveProblem::NotAdjacent(a, b) => {
                write!(f, "regions `{a}` and `{b}` are not adjacent (their boxes share no face)")
            }
            MoveProblem::NotThroughTheHand => {
                f.write_str("a table object only goes into the end effector or out of it")
            }
            MoveProblem::OutOfReach(t, b) => write!(
                f,
                "the arm does not reach table `{}` from `{b}` (its `reach`: {})",
                t.name,
                crate::error::names_list(&t.reach)
            ),
        }
    }
}

#[cfg(test)]
mod tests {
    use crate::Scenario;

    fn scenario() -> Scenario {
        let text = format!(
            "{}[skills]\ngo = \"a -> b\"\n[task]\ngoals = [\"p_base_b\"]\n",
            mend_test_support::scenarios::CORRIDOR
        );
        crate::parse_scenario("corridor.toml", &text).expect("the shared corridor parses")
    }

    /// The corridor's propositions.
    const ALL: [&str; 5] = ["p_base_a", "p_base_b", "p_base_c", "p_cup_shelf", "p_cup_ee"];

    /// A full state in which exactly `true_props` hold.
    fn state(true_props: &[&str]) -> Vec<(String, bool)> {
        ALL.iter().map(|p| (p.to_string(), true_props.contains(p))).collect()
    }

    /// The base in `base`, the cup in `cup`.
    fn at(base: &str, cup: &str) -> Vec<(String, bool)> {
        state(&[base, cup])
    }

    #[test]
    fn the_base_moves_only_between_touching_regions() {
        let s = scenario();
        assert!(s.step_possible(&at("p_base_a", "p_cup_shelf"), &at("p_base_b", "p_cup_shelf")));
        assert!(!s.step_possible(&at("p_base_a", "p_cup_shelf"), &at("p_base_c", "p_cup_shelf")));
        // Nothing moves, or the base is in two places: not a step.
        assert!(!s.step_possible(&at("p_base_a", "p_cup_shelf"), &at("p_base_a", "p_cup_shelf")));
        assert!(!s.step_possible(&state(&["p_base_a", "p_base_b", "p_cup_shelf"]), &at("p_base_b", "p_cup_shelf")));
    }

    #[test]
    fn the_arm_picks_only_from_a_table_reachable_where_the_base_stands() {
        let s = scenario();
        assert!(s.step_possible(&at("p_base_a", "p_cup_shelf"), &at("p_base_a", "p_cup_ee")));
        assert!(!s.step_possible(&at("p_base_c", "p_cup_shelf"), &at("p_base_c", "p_cup_ee")));
    }
}
