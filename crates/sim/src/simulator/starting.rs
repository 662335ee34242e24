//! Starting a skill: the checks of the request against the scenario, and
//! the physical checks that decide whether it can begin (the base at the
//! start of the route, a path, the arm within reach, the gripper ready).

use mend_world::{RegionType, Shape};

use super::{Motion, Simulator};
use crate::action::Action;
use crate::error::{FailReason, SimError};
use crate::geometry::PlaneBox;

impl Simulator {
    pub(super) fn check_action(&self, action: &Action) -> Result<(), SimError> {
        let scen = &self.scene.scen;
        let table = |name: &str| -> Result<(), SimError> {
            let r = scen.region(name).ok_or_else(|| SimError::UnknownRegion(name.into()))?;
            if r.kind != RegionType::Manipulation || !matches!(r.shape, Shape::Box(_)) {
                return Err(SimError::WrongRegion { region: name.into(), message: "not a table".into() });
            }
            Ok(())
        };
        let holdable = |object: &str| -> Result<(), SimError> {
            let o = scen.object(object).ok_or_else(|| SimError::UnknownObject(object.into()))?;
            if o.kind != RegionType::Manipulation || self.scene.ee_region.is_none() || self.scene.robot.is_none() {
                return Err(SimError::Object { object: object.into(), message: "the arm cannot hold it".into() });
            }
            Ok(())
        };
        match action {
            Action::Drive { regions } => {
                if self.scene.robot.is_none() {
                    return Err(SimError::NoRobot);
                }
                if self.prm.is_none() {
                    return Err(SimError::NoFloor);
                }
                if regions.is_empty() {
                    return Err(SimError::Skill {
                        skill: "drive".into(),
                        message: "the route names no regions".into(),
                    });
                }
                for r in regions {
                    if self.scene.floor(r).is_none() {
                        return Err(match scen.region(r) {
                            None => SimError::UnknownRegion(r.clone()),
                            Some(_) => SimError::WrongRegion { region: r.clone(), message: "not a floor box".into() },
                        });
                    }
                }
                Ok(())
            }
            Action::Pick { object, from: region } | Action::Place { object, on: region } => {
                holdable(object)?;
                table(region)
            }
        }
    }

    /// The physical checks at the start of a skill, and its motion.
    pub(super) fn prepare(&mut self, action: &Action) -> Result<Motion, FailReason> {
        match action {
            Action::Drive { regions } => self.plan_drive(regions),
            Action::Pick { object, from } => self.prepare_arm(true, object, from),
            Action::Place { object, on } => self.prepare_arm(false, object, on),
        }
    }

    pub(super) fn plan_drive(&mut self, route: &[String]) -> Result<Motion, FailReason> {
        let boxes: Vec<PlaneBox> = route.iter().filter_map(|r| self.scene.floor(r)).map(|f| f.plane).collect();
        let (Some(q), Some(first), Some(prm)) = (self.scene.base_point(), boxes.first(), self.prm.as_mut()) else {
            return Err(FailReason::NoPath { route: route.to_vec(), detail: Some("no base or no roadmap".into()) });
        };
        if !first.contains_eps(q, 1e-9) {
            return Err(FailReason::NotAtStart {
                expected: route[0].clone(),
                actual: self.scene.base_region().map(str::to_string),
            });
        }
        let no_path = |detail: Option<String>| FailReason::NoPath { route: route.to_vec(), detail };
        prm.set_obstacles(self.scene.obstacles()).map_err(|e| no_path(Some(e.to_string())))?;
        match prm.path_through(q, &boxes, None) {
            Ok(Some(path)) => {
                Ok(Motion::Drive { route: route.to_vec(), boxes, path, s: 0.0, stage: 0, travelled: 0.0 })
            }
            Ok(None) => Err(no_path(None)),
            Err(e) => Err(no_path(Some(e.to_string()))),
        }
    }

    /// Whether the arm can work on `object` at `region` now.
    pub(super) fn arm_ready(&self, pick: bool, object: usize, region: &str) -> Result<(), FailReason> {
        let name = |i: usize| self.scene.scen.objects[i].name.clone();
        if pick {
            if let Some(h) = self.scene.held {
                return Err(FailReason::GripperFull { holding: name(h) });
            }
            if !self.scene.object_in(object, region) {
                return Err(FailReason::NotThere { object: name(object), region: region.into() });
            }
        } else {
            if self.scene.held != Some(object) {
                return Err(FailReason::NotHeld { object: name(object) });
            }
            if let Some(o) = self.scene.occupant(region, object) {
                return Err(FailReason::Occupied { region: region.into(), by: name(o) });
            }
        }
        Ok(())
    }

    pub(super) fn prepare_arm(&mut self, pick: bool, object: &str, region: &str) -> Result<Motion, FailReason> {
        let Some(i) = self.scene.object_index(object) else {
            return Err(FailReason::NotThere { object: object.into(), region: region.into() });
        };
        let reach = self.scene.scen.region(region).map(|r| r.reach.clone()).unwrap_or_default();
        if self.options.check_reach
            && !reach.is_empty()
            && !self.scene.base_regions().iter().any(|b| reach.iter().any(|r| r == b))
        {
            return Err(FailReason::OutOfReach {
                region: region.into(),
                base: self.scene.base_region().map(str::to_string),
                reach,
            });
        }
        self.arm_ready(pick, i, region)?;
        Ok(Motion::Arm { pick, object: i, region: region.into(), elapsed: 0.0 })
    }
}
