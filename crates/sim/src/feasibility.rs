//! Repair's physical-feasibility hook (Section IV of the paper): a new
//! transition of the base between two regions is feasible when a
//! collision-free path exists that stays within the two regions. The
//! repair trait lives in `mend-recover`; this is the plain check the runtime
//! wraps in it.

use mend_world::{InputState, Object, RegionType, Scenario, State};

use crate::error::SimError;
use crate::geometry::PlaneBox;
use crate::planner::{Prm, PrmConfig, TransitionVerdict};
use crate::scene::Scene;

/// Answers "can the base go from region A to region B now?" over a roadmap
/// of the scenario's floor regions, avoiding the regions that hold
/// uncontrollable mobile objects.
#[derive(Clone, Debug)]
pub struct TransitionChecker {
    prm: Prm,
    floors: Vec<(String, PlaneBox)>,
    robot: Option<Object>,
    /// The uncontrollable mobile objects' propositions and the box each
    /// stands for.
    obstacle_props: Vec<(String, PlaneBox)>,
    obstacles: Vec<PlaneBox>,
}

impl TransitionChecker {
    /// A checker for a scenario, with the obstacles where the scenario
    /// initially puts them.
    pub fn new(scen: &Scenario, config: PrmConfig) -> Result<TransitionChecker, SimError> {
        let scene = Scene::new(scen)?;
        let prm = scene.planner(config)?.ok_or(SimError::NoFloor)?;
        Ok(TransitionChecker::from_parts(&scene, prm))
    }

    pub(crate) fn from_parts(scene: &Scene, prm: Prm) -> TransitionChecker {
        let floors: Vec<(String, PlaneBox)> = scene.floors.iter().map(|f| (f.name.clone(), f.plane)).collect();
        let mut obstacle_props = Vec::new();
        for (i, o) in scene.scen.objects.iter().enumerate() {
            if o.controllable() || o.kind != RegionType::Mobile || Some(i) == scene.robot {
                continue;
            }
            for (name, b) in &floors {
                if o.locations.contains(name) {
                    obstacle_props.push((o.prop(name), *b));
                }
            }
        }
        TransitionChecker {
            prm,
            floors,
            robot: scene.robot.map(|i| scene.scen.objects[i].clone()),
            obstacle_props,
            obstacles: scene.obstacles(),
        }
    }

    /// The boxes every check avoids.
    pub fn obstacles(&self) -> &[PlaneBox] {
        &self.obstacles
    }

    /// Avoid these floor regions.
    pub fn set_obstacle_regions(&mut self, regions: &[&str]) -> Result<(), SimError> {
        self.obstacles = regions.iter().map(|r| self.floor(r)).collect::<Result<_, _>>()?;
        Ok(())
    }

    /// Avoid the floor regions where `state` puts an uncontrollable mobile
    /// object (after a violation, the state the robot now observes).
    pub fn set_obstacles_from_state(&mut self, state: &InputState) {
        self.obstacles = self.obstacle_props.iter().filter(|(p, _)| state.is_true(p)).map(|(_, b)| *b).collect();
    }

    fn floor(&self, name: &str) -> Result<PlaneBox, SimError> {
        self.floors.iter().find(|(n, _)| n == name).map(|(_, b)| *b).ok_or_else(|| SimError::WrongRegion {
            region: name.into(),
            message: "not a floor region with a box".into(),
        })
    }

    /// Whether the base can go from floor region `from` to floor region
    /// `to` without leaving their union or touching an obstacle.
    pub fn check(&self, from: &str, to: &str) -> Result<TransitionVerdict, SimError> {
        let (a, b) = (self.floor(from)?, self.floor(to)?);
        Ok(self.prm.feasible(&a, &b, &self.obstacles)?)
    }

    /// The check of one symbolic transition: `None` when it does not move
    /// the base (nothing to drive), else [`TransitionChecker::check`]
    /// between the base's regions in `pre` and `post`.
    pub fn check_step(&self, pre: &State, post: &State) -> Result<Option<TransitionVerdict>, SimError> {
        let Some(robot) = &self.robot else { return Ok(None) };
        let at = |s: &State| -> Option<String> {
            let mut it = robot.locations.iter().filter(|l| s.get(&robot.prop(l)) == Some(true));
            match (it.next(), it.next()) {
                (Some(l), None) => Some(l.clone()),
                _ => None,
            }
        };
        match (at(pre), at(post)) {
            (Some(a), Some(b)) if a != b => self.check(&a, &b).map(Some),
            _ => Ok(None),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::planner::Reason;
    use mend_test_support::scenarios::FOUR_ROOMS;

    /// Four rooms with a cone in `c`, and a drive to make it a scenario.
    fn scen_text() -> String {
        format!("{FOUR_ROOMS}[skills]\ngo = \"a -> b\"\n[task]\ngoals = [\"p_base_b\"]\n")
    }

    fn checker() -> TransitionChecker {
        let s = mend_world::parse_scenario("f.toml", &scen_text()).unwrap();
        TransitionChecker::new(&s, PrmConfig { seed: 3, ..PrmConfig::default() }).unwrap()
    }

    #[test]
    fn neighbours_are_feasible_corners_and_occupied_regions_are_not() {
        let mut c = checker();
        assert!(c.check("a", "b").unwrap().feasible);
        assert_eq!(c.check("a", "c").unwrap().reason, Reason::CornerOnly);
        assert_eq!(c.check("b", "c").unwrap().reason, Reason::GoalBlocked, "the cone is in c");
        c.set_obstacles_from_state(&InputState::from_true(["p_cone_d"]));
        assert!(c.check("b", "c").unwrap().feasible);
        assert_eq!(c.check("a", "d").unwrap().reason, Reason::GoalBlocked);
        c.set_obstacle_regions(&[]).unwrap();
        assert!(c.check("a", "d").unwrap().feasible);
        assert!(c.check("a", "nowhere").is_err());
        assert!(c.set_obstacle_regions(&["nowhere"]).is_err());
    }

    #[test]
    fn a_step_that_does_not_move_the_base_needs_no_path() {
        let s = mend_world::parse_scenario("f.toml", &scen_text()).unwrap();
        let c = checker();
        let base = s.object("base").unwrap();
        let (mut pre, mut post) = (State::new(), State::new());
        pre.place(base, "a");
        post.place(base, "a");
        assert_eq!(c.check_step(&pre, &post).unwrap(), None);
        post.place(base, "b");
        assert!(c.check_step(&pre, &post).unwrap().is_some_and(|f| f.feasible));
    }
}
