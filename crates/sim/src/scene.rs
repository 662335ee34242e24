//! The physical state the simulator keeps: a pose per object, which object
//! the end effector holds, the user inputs' values, and the scenario's
//! geometry in the form the planner and the grounding want it.

use std::collections::{BTreeMap, HashMap};

use mend_world::grounding::Locator;
use mend_world::{Aabb, InputState, Placement, RegionType, Scenario, Shape};

use crate::error::SimError;
use crate::geometry::{PlaneBox, Point};
use crate::planner::{Prm, PrmConfig, Workspace};

/// A floor region as the planner sees it.
#[derive(Clone, Debug)]
pub(crate) struct Floor {
    pub name: String,
    pub plane: PlaneBox,
    /// The region's own box (1 to 3 axes), for poses of any dimension.
    pub bounds: Aabb,
    /// Whether the robot base can be in it (one of the robot's locations).
    pub base: bool,
}

#[derive(Clone, Debug)]
pub(crate) struct Scene {
    pub scen: Scenario,
    /// Floor regions with a box, in scenario order, projected to the plane.
    pub floors: Vec<Floor>,
    /// Index into `floors` by region name: the simulator asks per step, and
    /// a workspace has hundreds of regions.
    floor_index: HashMap<String, usize>,
    /// The bounding box of the floor regions.
    pub plane: Option<PlaneBox>,
    /// Index of the robot base in `scen.objects`.
    pub robot: Option<usize>,
    /// Name of the end-effector location, when objects can be held.
    pub ee_region: Option<String>,
    /// Poses in `scen.objects` order.
    pub poses: Vec<Vec<f64>>,
    /// The object in the end effector; its pose follows the base.
    pub held: Option<usize>,
    pub inputs: BTreeMap<String, bool>,
    ee_offset: Vec<f64>,
}

impl Scene {
    pub fn new(scen: &Scenario) -> Result<Scene, SimError> {
        let mut floors = Vec::new();
        let flat: Vec<&mend_world::Region> =
            scen.regions.iter().filter(|r| r.kind == RegionType::Mobile && matches!(r.shape, Shape::Box(_))).collect();
        // 1-D regions take their y extent from the 2-D ones (or a unit strip).
        let mut y = (f64::INFINITY, f64::NEG_INFINITY);
        for r in &flat {
            if let Some(b) = r.aabb().filter(|b| b.dims() >= 2) {
                y = (y.0.min(b.bounds[1].0), y.1.max(b.bounds[1].1));
            }
        }
        if y.0 > y.1 {
            y = (0.0, 1.0);
        }
        let strip = PlaneBox { min: [f64::NEG_INFINITY, y.0], max: [f64::INFINITY, y.1] };
        let robot = scen.robot().and_then(|r| scen.objects.iter().position(|o| o.name == r.name));
        let base_locations: std::collections::HashSet<&str> =
            robot.iter().flat_map(|&r| scen.objects[r].locations.iter().map(String::as_str)).collect();
        for r in flat {
            if let Some(b) = r.aabb() {
                let plane = PlaneBox::from_bounds(&b.bounds, &strip).map_err(crate::PlanError::from)?;
                let base = base_locations.contains(r.name.as_str());
                floors.push(Floor { name: r.name.clone(), plane, bounds: b.clone(), base });
            }
        }
        let floor_index = floors.iter().enumerate().map(|(i, f)| (f.name.clone(), i)).collect();
        let plane = floors.iter().map(|f| f.plane).reduce(|a, b| PlaneBox {
            min: [a.min[0].min(b.min[0]), a.min[1].min(b.min[1])],
            max: [a.max[0].max(b.max[0]), a.max[1].max(b.max[1])],
        });
        let ee_region = scen.regions.iter().find(|r| r.is_end_effector()).map(|r| r.name.clone());
        let mut scene = Scene {
            scen: scen.clone(),
            floors,
            floor_index,
            plane,
            robot,
            ee_region,
            poses: Vec::new(),
            held: None,
            inputs: scen.user_inputs.iter().map(|u| (u.name.clone(), u.initial)).collect(),
            ee_offset: scen.simulator.ee_offset.clone(),
        };
        scene.place_initially()?;
        Ok(scene)
    }

    /// Initial poses: the robot first, so that objects starting in the end
    /// effector can be put at its pose.
    fn place_initially(&mut self) -> Result<(), SimError> {
        let n = self.scen.objects.len();
        self.poses = vec![Vec::new(); n];
        let order: Vec<usize> = self.robot.into_iter().chain((0..n).filter(|i| Some(*i) != self.robot)).collect();
        for i in order {
            let o = &self.scen.objects[i];
            let bad = |message: &str| SimError::Object { object: o.name.clone(), message: message.to_string() };
            let pose = match &o.initial {
                None => return Err(bad("has no initial placement")),
                Some(Placement::Pose(p)) => p.clone(),
                Some(Placement::Location(l)) => match self.scen.region(l).map(|r| &r.shape) {
                    None => return Err(SimError::UnknownRegion(l.clone())),
                    Some(Shape::Box(b)) => b.center(),
                    Some(Shape::EndEffector) => {
                        if self.held.is_some() {
                            return Err(bad("starts in the end effector, which already holds another object"));
                        }
                        self.held = Some(i);
                        self.ee_pose().ok_or_else(|| bad("starts in the end effector, but there is no robot base"))?
                    }
                },
            };
            if pose.is_empty() || pose.iter().any(|c| !c.is_finite()) {
                return Err(bad("its pose must be finite coordinates"));
            }
            if Some(i) == self.robot && pose.len() > 3 {
                return Err(bad("a base pose has 1 to 3 coordinates"));
            }
            self.poses[i] = pose;
        }
        Ok(())
    }

    pub fn object_index(&self, name: &str) -> Option<usize> {
        self.scen.objects.iter().position(|o| o.name == name)
    }

    pub fn floor(&self, name: &str) -> Option<&Floor> {
        self.floor_index.get(name).map(|&i| &self.floors[i])
    }

    /// The base's position in the plane (a 1-D pose sits on the middle of
    /// the strip).
    pub fn base_point(&self) -> Option<Point> {
        let p = &self.poses[self.robot?];
        let y = p.get(1).copied().or(self.plane.map(|b| b.center()[1])).unwrap_or(0.0);
        Some([p[0], y])
    }

    pub fn set_base_point(&mut self, q: Point) {
        let Some(r) = self.robot else { return };
        let p = &mut self.poses[r];
        p[0] = q[0];
        if p.len() > 1 {
            p[1] = q[1];
        }
        self.carry();
    }

    /// Base pose plus the offset, padded with zeros to the longer of the two.
    pub fn ee_pose(&self) -> Option<Vec<f64>> {
        self.ee_region.as_ref()?;
        let base = &self.poses.get(self.robot?)?;
        let n = base.len().max(self.ee_offset.len());
        Some((0..n).map(|i| base.get(i).unwrap_or(&0.0) + self.ee_offset.get(i).unwrap_or(&0.0)).collect())
    }

    /// The held object follows the end effector.
    pub fn carry(&mut self) {
        if let (Some(h), Some(ee)) = (self.held, self.ee_pose()) {
            self.poses[h] = ee;
        }
    }

    /// The floor regions (of the robot's locations) the base is in.
    pub fn base_regions(&self) -> Vec<&str> {
        match self.base_point() {
            Some(q) => self.base_regions_at(q),
            None => Vec::new(),
        }
    }

    /// The floor regions (of the robot's locations) a base at `q` would be
    /// in, with the tolerance grounding uses.
    pub fn base_regions_at(&self, q: Point) -> Vec<&str> {
        self.floors.iter().filter(|f| f.base && f.plane.contains_eps(q, 1e-9)).map(|f| f.name.as_str()).collect()
    }

    /// A roadmap over the floor regions (none without floor regions).
    pub fn planner(&self, config: PrmConfig) -> Result<Option<Prm>, SimError> {
        let Some(bounds) = self.plane else { return Ok(None) };
        let ws = Workspace { bounds, regions: self.floors.iter().map(|f| f.plane).collect(), obstacles: Vec::new() };
        Ok(Some(Prm::build(ws, config)?))
    }

    /// The one floor region the base is in (none when it is in none or on a
    /// face between two).
    pub fn base_region(&self) -> Option<&str> {
        match self.base_regions().as_slice() {
            [one] => Some(one),
            _ => None,
        }
    }

    /// Whether an object's pose lies in a region's box (full dimensions,
    /// as grounding tests it).
    pub fn object_in(&self, object: usize, region: &str) -> bool {
        match self.scen.region(region).map(|r| &r.shape) {
            Some(Shape::Box(b)) => b.contains(&self.poses[object]) == Some(true),
            Some(Shape::EndEffector) => self.held == Some(object),
            None => false,
        }
    }

    /// The first object other than `except` whose pose lies in the region.
    pub fn occupant(&self, region: &str, except: usize) -> Option<usize> {
        (0..self.poses.len()).find(|&i| i != except && self.object_in(i, region))
    }

    /// The floor boxes the base must avoid now: those holding an
    /// uncontrollable mobile object.
    pub fn obstacles(&self) -> Vec<PlaneBox> {
        let mut out = Vec::new();
        for (i, o) in self.scen.objects.iter().enumerate() {
            if o.controllable() || o.kind != RegionType::Mobile || Some(i) == self.robot {
                continue;
            }
            // In scenario order, as the planner has always seen them.
            let mut mine: Vec<usize> = o.locations.iter().filter_map(|l| self.floor_index.get(l).copied()).collect();
            mine.sort_unstable();
            for f in mine.into_iter().map(|k| &self.floors[k]) {
                if f.bounds.contains(&self.poses[i]) == Some(true) && !out.contains(&f.plane) {
                    out.push(f.plane);
                }
            }
        }
        out
    }

    /// The ground-truth physical state, what perfect sensors would read.
    pub fn truth(&self) -> mend_world::Poses {
        mend_world::Poses {
            objects: self.scen.objects.iter().zip(&self.poses).map(|(o, p)| (o.name.clone(), p.clone())).collect(),
            ee: self.ee_pose(),
            user_inputs: self.inputs.clone(),
        }
    }

    /// G^-1 of the true state, object by object: an object in no location
    /// or on a boundary between two makes none of its propositions true
    /// (the disturbance conditions are evaluated on this, and must not stop
    /// because one object is between regions).
    pub fn grounded(&self) -> InputState {
        let mut st = InputState::new();
        let ee = self.ee_pose();
        let locator = Locator::new(&self.scen);
        for (o, p) in self.scen.objects.iter().zip(&self.poses) {
            if let Ok(l) = locator.locate_object(o, p, ee.as_deref()) {
                st.set(o.prop(&l), true);
            }
        }
        for (name, v) in &self.inputs {
            st.set(name.clone(), *v);
        }
        st
    }

    /// The representative point of a region for an object put there: its
    /// box centre, or the end effector.
    pub fn representative(&self, region: &str) -> Option<Vec<f64>> {
        match &self.scen.region(region)?.shape {
            Shape::Box(b) => Some(b.center()),
            Shape::EndEffector => self.ee_pose(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use mend_test_support::scenarios::CORRIDOR_REGIONS;

    /// The corridor's rooms with a cone in `b` (an obstacle) and the cup
    /// in the gripper, held 2 m above the base.
    fn scen_text() -> String {
        format!(
            r#"{CORRIDOR_REGIONS}[objects]
base = {{ category = "controllable", type = "mobile", at = "a" }}
cone = {{ category = "uncontrollable", type = "mobile", at = "b" }}
cup = {{ category = "controllable", type = "manipulation", at = "ee" }}
[skills]
go = "a -> b"
[task]
goals = ["p_base_b"]
[simulator]
ee_offset = [0.0, 0.0, 2.0]
"#
        )
    }

    #[test]
    fn initial_placement_holds_the_cup_above_the_base() {
        let s = Scene::new(&mend_world::parse_scenario("s.toml", &scen_text()).unwrap()).unwrap();
        assert_eq!(s.base_point(), Some([0.5, 0.5]));
        assert_eq!(s.ee_pose(), Some(vec![0.5, 0.5, 2.0]));
        assert_eq!(s.held, s.object_index("cup"));
        assert_eq!(s.base_region(), Some("a"));
        assert_eq!(s.obstacles(), vec![PlaneBox { min: [1.0, 0.0], max: [2.0, 1.0] }]);
        assert_eq!(s.grounded(), InputState::from_true(["p_base_a", "p_cone_b", "p_cup_ee"]));
        let truth = s.truth();
        assert_eq!(mend_world::inverse_ground(&s.scen, &truth).unwrap(), s.grounded());
    }

    #[test]
    fn the_base_on_a_shared_face_is_in_both_regions_and_in_no_single_one() {
        let mut s = Scene::new(&mend_world::parse_scenario("s.toml", &scen_text()).unwrap()).unwrap();
        s.set_base_point([1.0, 0.5]);
        assert_eq!(s.base_regions(), vec!["a", "b"]);
        assert_eq!(s.base_region(), None);
        assert_eq!(s.poses[2], vec![1.0, 0.5, 2.0], "the held cup moves with the base");
    }

    #[test]
    fn an_object_without_placement_is_an_error() {
        let mut scen = mend_world::parse_scenario("s.toml", &scen_text()).unwrap();
        scen.objects[1].initial = None;
        assert!(matches!(Scene::new(&scen), Err(SimError::Object { object, .. }) if object == "cone"));
        scen.objects[1].initial = Some(Placement::Pose(vec![f64::NAN, 0.0]));
        assert!(Scene::new(&scen).is_err());
    }
}
