//! Grounding G (an input to the physical states where it holds) and inverse
//! grounding G^-1 (a physical state to its input state), Section II-B. A
//! pose in no location or in two is reported, never resolved by a guess.

use crate::geometry::{distance, Aabb};
use crate::model::{InputState, Object, Region, Scenario, Shape};
use serde::{Deserialize, Serialize};
use std::collections::{BTreeMap, HashMap};
use std::fmt;

/// A physical state: a pose per object, the end effector's pose (when the
/// robot has one) and the user inputs' values.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Poses {
    #[serde(default)]
    /// Each object's pose.
    pub objects: BTreeMap<String, Vec<f64>>,
    #[serde(default)]
    /// The end effector's pose, if the robot has an end effector.
    pub ee: Option<Vec<f64>>,
    #[serde(default)]
    /// Each user input's value.
    pub user_inputs: BTreeMap<String, bool>,
}

/// G(pi) for one input.
#[derive(Clone, Debug, PartialEq)]
pub enum Grounding<'a> {
    /// `object`'s pose lies in the box.
    InBox {
        /// The object.
        object: &'a str,
        /// The location's box.
        aabb: &'a Aabb,
    },
    /// `object` is within `epsilon` of the end effector's pose.
    NearEndEffector {
        /// The object.
        object: &'a str,
        /// The distance below which it counts as held.
        epsilon: f64,
    },
    /// A user input: its value is given, not observed.
    UserInput {
        /// The user input.
        name: &'a str,
    },
}

#[derive(Clone, Debug, PartialEq)]
/// One reason a physical state has no input state.
pub enum GroundingProblem {
    /// An object without a pose.
    MissingPose {
        /// The object.
        object: String,
    },
    /// A pose for a name that is no object.
    UnknownObject {
        /// The name.
        object: String,
    },
    /// A user input without a value.
    MissingInput {
        /// The user input.
        input: String,
    },
    /// A value for a name that is no user input.
    UnknownInput {
        /// The name.
        input: String,
    },
    /// An object whose pose is in none of its locations.
    NoLocation {
        /// The object.
        object: String,
        /// Its pose.
        pose: Vec<f64>,
    },
    /// An object whose pose is in more than one of its locations.
    Ambiguous {
        /// The object.
        object: String,
        /// Its pose.
        pose: Vec<f64>,
        /// The locations containing the pose.
        locations: Vec<String>,
    },
    /// A pose with fewer coordinates than a location's box has dimensions.
    TooFewCoordinates {
        /// The object.
        object: String,
        /// The location.
        location: String,
        /// The box's dimensions.
        needed: usize,
        /// The pose's coordinates.
        given: usize,
    },
    /// A representative pose for an object in the end effector needs its pose.
    NoEndEffectorPose {
        /// The object.
        object: String,
    },
}

impl fmt::Display for GroundingProblem {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        use GroundingProblem::*;
        match self {
            MissingPose { object } => write!(f, "no pose given for object `{object}`"),
            UnknownObject { object } => write!(f, "a pose is given for `{object}`, which is not an object"),
            MissingInput { input } => write!(f, "no value given for user input `{input}`"),
            UnknownInput { input } => write!(f, "a value is given for `{input}`, which is not a user input"),
            NoLocation { object, pose } => write!(f, "`{object}` at {pose:?} is in none of its locations"),
            Ambiguous { object, pose, locations } => {
                write!(
                    f,
                    "`{object}` at {pose:?} is in {} locations at once: {}",
                    locations.len(),
                    locations.join(", ")
                )
            }
            TooFewCoordinates { object, location, needed, given } => write!(
                f,
                "the pose of `{object}` has {given} coordinates, location `{location}` needs at least {needed}"
            ),
            NoEndEffectorPose { object } => {
                write!(f, "`{object}` is in the end effector, but no end-effector pose is given")
            }
        }
    }
}

/// Every problem found, so one run reports them all.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub struct GroundingError {
    /// The problems, in the order found.
    pub problems: Vec<GroundingProblem>,
}

impl fmt::Display for GroundingError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let parts: Vec<String> = self.problems.iter().map(|p| p.to_string()).collect();
        f.write_str(&parts.join("; "))
    }
}

/// G(pi): how an input is grounded, `None` if it is not an input.
pub fn grounding<'a>(scen: &'a Scenario, input: &str) -> Option<Grounding<'a>> {
    if let Some(u) = scen.user_input(input) {
        return Some(Grounding::UserInput { name: &u.name });
    }
    let (object, location) = scen.locate(input)?;
    let region = scen.region(location)?;
    Some(match &region.shape {
        Shape::Box(aabb) => Grounding::InBox { object: &object.name, aabb },
        Shape::EndEffector => Grounding::NearEndEffector { object: &object.name, epsilon: scen.grounding.ee_epsilon },
    })
}

/// Locates objects in one scenario, its regions indexed by name once:
/// grounding a whole state asks for every object and location, and a
/// workspace has hundreds of regions. Build one per state (or keep one),
/// not one per object.
pub struct Locator<'a> {
    scen: &'a Scenario,
    regions: HashMap<&'a str, &'a Region>,
}

impl<'a> Locator<'a> {
    /// Indexes `scen`'s regions.
    pub fn new(scen: &'a Scenario) -> Self {
        Locator { scen, regions: scen.regions.iter().map(|r| (r.name.as_str(), r)).collect() }
    }

    /// Whether an object at `pose` is in `location` (`ee`: near the end effector).
    fn is_at(
        &self,
        object: &Object,
        location: &str,
        pose: &[f64],
        ee: Option<&[f64]>,
    ) -> Result<bool, GroundingProblem> {
        let Some(region) = self.regions.get(location) else {
            return Ok(false);
        };
        match &region.shape {
            Shape::Box(b) => b.contains(pose).ok_or_else(|| GroundingProblem::TooFewCoordinates {
                object: object.name.clone(),
                location: location.to_string(),
                needed: b.dims(),
                given: pose.len(),
            }),
            Shape::EndEffector => {
                Ok(ee.is_some_and(|e| e.len() == pose.len() && distance(e, pose) < self.scen.grounding.ee_epsilon))
            }
        }
    }

    /// The one location of an object at a pose.
    pub fn locate_object(&self, object: &Object, pose: &[f64], ee: Option<&[f64]>) -> Result<String, GroundingProblem> {
        let mut hits = Vec::new();
        for l in &object.locations {
            if self.is_at(object, l, pose, ee)? {
                hits.push(l.clone());
            }
        }
        match hits.len() {
            1 => Ok(hits.remove(0)),
            0 => Err(GroundingProblem::NoLocation { object: object.name.clone(), pose: pose.to_vec() }),
            _ => Err(GroundingProblem::Ambiguous { object: object.name.clone(), pose: pose.to_vec(), locations: hits }),
        }
    }
}

/// The one location of an object at a pose (for one object; a whole
/// state goes through one [`Locator`]).
pub fn locate_object(
    scen: &Scenario,
    object: &Object,
    pose: &[f64],
    ee: Option<&[f64]>,
) -> Result<String, GroundingProblem> {
    Locator::new(scen).locate_object(object, pose, ee)
}

/// G^-1: the input state of a physical state.
pub fn inverse_ground(scen: &Scenario, poses: &Poses) -> Result<InputState, GroundingError> {
    let mut problems = Vec::new();
    let mut state = InputState::new();
    let index = Locator::new(scen);
    for o in &scen.objects {
        match poses.objects.get(&o.name) {
            None => problems.push(GroundingProblem::MissingPose { object: o.name.clone() }),
            Some(p) => match index.locate_object(o, p, poses.ee.as_deref()) {
                Ok(l) => state.set(o.prop(&l), true),
                Err(e) => problems.push(e),
            },
        }
    }
    for name in poses.objects.keys() {
        if scen.object(name).is_none() {
            problems.push(GroundingProblem::UnknownObject { object: name.clone() });
        }
    }
    for u in &scen.user_inputs {
        match poses.user_inputs.get(&u.name) {
            Some(v) => state.set(u.name.clone(), *v),
            None => problems.push(GroundingProblem::MissingInput { input: u.name.clone() }),
        }
    }
    for name in poses.user_inputs.keys() {
        if scen.user_input(name).is_none() {
            problems.push(GroundingProblem::UnknownInput { input: name.clone() });
        }
    }
    if problems.is_empty() {
        Ok(state)
    } else {
        Err(GroundingError { problems })
    }
}

/// Whether a physical state lies in G(state): every input holds exactly
/// when its grounding contains the poses.
pub fn in_grounding(scen: &Scenario, state: &InputState, poses: &Poses) -> bool {
    let index = Locator::new(scen);
    for o in &scen.objects {
        let Some(p) = poses.objects.get(&o.name) else {
            return false;
        };
        for l in &o.locations {
            match index.is_at(o, l, p, poses.ee.as_deref()) {
                Ok(at) if at == state.is_true(&o.prop(l)) => {}
                _ => return false,
            }
        }
    }
    scen.user_inputs.iter().all(|u| poses.user_inputs.get(&u.name).copied() == Some(state.is_true(&u.name)))
}

/// One physical state in G(state): every object at the centre of its
/// location's box, objects in the end effector at `ee`. Fails when an object
/// is in no location or in several (the state is then not a placement).
pub fn representative(scen: &Scenario, state: &InputState, ee: Option<&[f64]>) -> Result<Poses, GroundingError> {
    let mut problems = Vec::new();
    let mut poses = Poses { ee: ee.map(<[f64]>::to_vec), ..Poses::default() };
    for o in &scen.objects {
        let at: Vec<&String> = o.locations.iter().filter(|l| state.is_true(&o.prop(l))).collect();
        let [l] = at.as_slice() else {
            problems.push(if at.is_empty() {
                GroundingProblem::NoLocation { object: o.name.clone(), pose: Vec::new() }
            } else {
                GroundingProblem::Ambiguous {
                    object: o.name.clone(),
                    pose: Vec::new(),
                    locations: at.iter().map(|s| s.to_string()).collect(),
                }
            });
            continue;
        };
        match scen.region(l).map(|r| &r.shape) {
            Some(Shape::Box(b)) => {
                poses.objects.insert(o.name.clone(), b.center());
            }
            _ => match ee {
                Some(e) => {
                    poses.objects.insert(o.name.clone(), e.to_vec());
                }
                None => problems.push(GroundingProblem::NoEndEffectorPose { object: o.name.clone() }),
            },
        }
    }
    for u in &scen.user_inputs {
        poses.user_inputs.insert(u.name.clone(), state.is_true(&u.name));
    }
    if problems.is_empty() {
        Ok(poses)
    } else {
        Err(GroundingError { problems })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use mend_test_support::scenarios::SHELF_ABOVE_THE_FLOOR;

    /// The shelf above the floor with a user input and a pick.
    fn scen_text() -> String {
        format!("{SHELF_ABOVE_THE_FLOOR}[inputs]\ngo = false\n[skills]\npick = \"pick box from shelf\"\n[task]\ngoals = [\"p_box_ee\"]\n")
    }

    fn scen() -> Scenario {
        crate::parse_scenario("g.toml", &scen_text()).unwrap()
    }

    fn poses(base: &[f64], boxp: &[f64], ee: Option<&[f64]>) -> Poses {
        Poses {
            objects: [("base".to_string(), base.to_vec()), ("box".to_string(), boxp.to_vec())].into(),
            ee: ee.map(<[f64]>::to_vec),
            user_inputs: [("go".to_string(), true)].into(),
        }
    }

    #[test]
    fn an_object_near_the_end_effector_is_in_ee() {
        let s = scen();
        let held = poses(&[1.5, 0.5], &[1.5, 0.5, 0.9], Some(&[1.5, 0.5, 0.92]));
        let st = inverse_ground(&s, &held).unwrap();
        assert_eq!(st, InputState::from_true(["p_base_b", "p_box_ee", "go"]));
        assert!(in_grounding(&s, &st, &held));
        // Farther than epsilon (0.05) from the end effector: in no location.
        let dropped = poses(&[1.5, 0.5], &[1.5, 0.5, 0.9], Some(&[1.5, 0.5, 1.0]));
        let e = inverse_ground(&s, &dropped).unwrap_err();
        assert_eq!(e.problems, vec![GroundingProblem::NoLocation { object: "box".into(), pose: vec![1.5, 0.5, 0.9] }]);
    }

    #[test]
    fn an_object_on_a_table_under_the_gripper_is_reported_not_guessed() {
        let s = scen();
        let both = poses(&[0.5, 0.5], &[0.5, 0.5, 1.2], Some(&[0.5, 0.5, 1.21]));
        let e = inverse_ground(&s, &both).unwrap_err();
        assert_eq!(e.to_string(), "`box` at [0.5, 0.5, 1.2] is in 2 locations at once: shelf, ee");
    }

    #[test]
    fn every_missing_or_unknown_piece_is_listed() {
        let s = scen();
        let mut p = poses(&[0.5, 0.5], &[0.5, 0.5], None);
        p.objects.remove("base");
        p.objects.insert("ghost".into(), vec![0.0]);
        p.user_inputs.clear();
        let e = inverse_ground(&s, &p).unwrap_err();
        assert_eq!(
            e.problems,
            vec![
                GroundingProblem::MissingPose { object: "base".into() },
                GroundingProblem::TooFewCoordinates {
                    object: "box".into(),
                    location: "shelf".into(),
                    needed: 3,
                    given: 2
                },
                GroundingProblem::UnknownObject { object: "ghost".into() },
                GroundingProblem::MissingInput { input: "go".into() },
            ]
        );
    }

    #[test]
    fn representatives_ground_back_to_their_state() {
        let s = scen();
        for st in
            [InputState::from_true(["p_base_a", "p_box_shelf"]), InputState::from_true(["p_base_b", "p_box_ee", "go"])]
        {
            let p = representative(&s, &st, Some(&[1.5, 0.5, 0.9])).unwrap();
            assert_eq!(inverse_ground(&s, &p).unwrap(), st);
            assert!(in_grounding(&s, &st, &p));
        }
        let not_a_placement = InputState::from_true(["p_base_a", "p_base_b", "p_box_shelf"]);
        assert!(representative(&s, &not_a_placement, None).is_err());
        assert!(representative(&s, &InputState::from_true(["p_base_a", "p_box_ee"]), None).is_err());
    }

    #[test]
    fn grounding_of_each_kind_of_input() {
        let s = scen();
        assert!(matches!(grounding(&s, "p_base_a"), Some(Grounding::InBox { object: "base", .. })));
        assert!(matches!(grounding(&s, "p_box_ee"), Some(Grounding::NearEndEffector { object: "box", .. })));
        assert_eq!(grounding(&s, "go"), Some(Grounding::UserInput { name: "go" }));
        assert_eq!(grounding(&s, "nothing"), None);
    }
}
