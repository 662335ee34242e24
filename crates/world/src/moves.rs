//! Which single steps the workspace allows: the rule by which a new skill's
//! transition is physically possible at all, before a motion planner or the
//! robot is asked whether it is possible now. The base moves between
//! touching floor regions; the arm moves one object between the end
//! effector and a table reachable from where the base stands; one
//! controllable object moves per step.

use crate::model::{ObjectType, Scenario};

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
            let allowed = match (self.region(from), self.region(to)) {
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
            if !allowed {
                return false;
            }
        }
        moved == 1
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
