//! The disturbance script acting on the world at the start of a step, and
//! what it does to a drive in progress (displaced, replanned or blocked).

use mend_world::{RegionType, Target};

use super::{Applied, Motion, SimEvent, SimEventKind, Simulator};
use crate::error::FailReason;
use crate::geometry::{segment_hits_any, Point};
use crate::polyline::Polyline;
use crate::script::Moment;

impl Simulator {
    /// Fires the disturbances due at the start of this step.
    pub(super) fn disturb(&mut self, events: &mut Vec<SimEvent>) {
        let now = self.time();
        let tol = self.tolerance();
        let state = self.scene.grounded();
        let base_in: Vec<String> = self.scene.base_regions().into_iter().map(str::to_string).collect();
        let base_in: Vec<&str> = base_in.iter().map(String::as_str).collect();
        let (running, fresh) = match &self.task {
            Some(t) => (Some(t.skill.clone()), t.fresh),
            None => (None, false),
        };
        let moment =
            Moment { running: running.as_deref(), fresh, execution: self.executions, base_in: &base_in, state: &state };
        let due = self.script.due(&self.scene.scen, now, &moment, tol);
        let (mut obstacles_moved, mut base_moved) = (false, false);
        for i in due {
            let d = self.scene.scen.disturbances[i].clone();
            let mut applied = Vec::new();
            for e in &d.effects {
                match e {
                    mend_world::Effect::Move { object, to } => {
                        let Some(k) = self.scene.object_index(object) else { continue };
                        let (pose, region) = match to {
                            Target::Region(r) => (self.scene.representative(r), Some(r.clone())),
                            Target::Pose(p) => (Some(p.clone()), None),
                        };
                        let Some(pose) = pose else { continue };
                        let into_ee = region.is_some() && region == self.scene.ee_region;
                        if into_ee {
                            self.scene.held = Some(k);
                        } else if self.scene.held == Some(k) {
                            self.scene.held = None;
                        }
                        self.scene.poses[k] = pose.clone();
                        let o = &self.scene.scen.objects[k];
                        if Some(k) == self.scene.robot {
                            base_moved = true;
                            self.scene.carry();
                        } else if !o.controllable() && o.kind == RegionType::Mobile {
                            obstacles_moved = true;
                        }
                        applied.push(Applied::Moved { object: object.clone(), pose, region });
                    }
                    mend_world::Effect::Set { input, value } => {
                        self.scene.inputs.insert(input.clone(), *value);
                        applied.push(Applied::Set { input: input.clone(), value: *value });
                    }
                }
            }
            events.push(SimEvent {
                time: now,
                kind: SimEventKind::DisturbanceFired { name: d.name.clone(), index: i, effects: applied },
            });
        }
        let Some(task) = self.task.as_mut() else { return };
        task.fresh = false;
        if !matches!(task.motion, Motion::Drive { .. }) {
            return;
        }
        let skill = task.skill.clone();
        if base_moved {
            events.push(self.fail(&skill, FailReason::Displaced));
        } else if obstacles_moved {
            match self.recheck() {
                Ok(false) => {}
                Ok(true) => events.push(SimEvent { time: now, kind: SimEventKind::Replanned { skill } }),
                Err(reason) => events.push(self.fail(&skill, reason)),
            }
        }
    }

    /// After obstacles moved: keeps the path if it is still clear, else
    /// plans anew from where the base is through the rest of the route.
    /// `Ok(true)` when it replanned.
    pub(super) fn recheck(&mut self) -> Result<bool, FailReason> {
        let obstacles = self.scene.obstacles();
        let q = self.scene.base_point();
        let (Some(task), Some(prm), Some(q)) = (self.task.as_mut(), self.prm.as_mut(), q) else { return Ok(false) };
        let Motion::Drive { route, boxes, path, s, stage, .. } = &mut task.motion else { return Ok(false) };
        let blocked = || FailReason::Blocked { route: route[*stage..].to_vec() };
        if obstacles.iter().any(|o| o.contains(q)) {
            return Err(blocked());
        }
        let rest = remaining(path, *s, q);
        if !rest.windows(2).any(|w| segment_hits_any(w[0], w[1], &obstacles)) {
            return Ok(false);
        }
        prm.set_obstacles(obstacles).map_err(|_| blocked())?;
        match prm.path_through(q, &boxes[*stage..], None) {
            Ok(Some(p)) => {
                *path = p;
                *s = 0.0;
                Ok(true)
            }
            _ => Err(blocked()),
        }
    }
}

/// The rest of a path from distance `s`, where the base is at `q`.
pub(super) fn remaining(path: &Polyline, s: f64, q: Point) -> Vec<Point> {
    let mut out = vec![q];
    let mut acc = 0.0;
    let pts = path.points();
    for w in pts.windows(2) {
        acc += crate::geometry::distance(w[0], w[1]);
        if acc > s {
            out.push(w[1]);
        }
    }
    out
}
