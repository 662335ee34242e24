//! Advancing the running skill by one step: the base along its path, the
//! arm through its pick or place, and the base's region as it changes.

use super::{Motion, SimEvent, SimEventKind, Simulator, Task};
use crate::error::FailReason;
use crate::geometry::{PlaneBox, Point};
use crate::polyline::Polyline;

impl Simulator {
    pub(super) fn advance(&mut self, mut task: Task, events: &mut Vec<SimEvent>) {
        if task.hangs {
            self.task = Some(task);
            return;
        }
        let tol = self.tolerance();
        match &mut task.motion {
            Motion::Drive { boxes, path, s, stage, travelled, .. } => {
                let len = path.length();
                let mut ds = self.speed * self.dt;
                let mut failing = false;
                if let Some(f) = task.fail_at {
                    // Of the whole drive: what was driven plus what is left of the
                    // current path (which a replan may have changed).
                    let limit = f * (*travelled + len - *s);
                    if *travelled + ds >= limit {
                        ds = (limit - *travelled).max(0.0);
                        failing = true;
                    }
                }
                let mut next = (*s + ds).min(len);
                if !failing {
                    next = self.off_face(path, next);
                }
                *travelled += next - *s;
                *s = next;
                let q = self.inside(path.point_at(next), &boxes[*stage..(*stage + 2).min(boxes.len())]);
                self.scene.set_base_point(q);
                while *stage + 1 < boxes.len()
                    && boxes[*stage + 1].contains_eps(q, 1e-9)
                    && !boxes[*stage].contains_eps(q, 1e-9)
                {
                    *stage += 1;
                }
                let done = next >= len;
                let skill = task.skill.clone();
                if failing {
                    let fraction = task.fail_at.unwrap_or(0.0);
                    events.push(self.end_of_step(|sim, t| sim.fail_at(&skill, FailReason::Injected { fraction }, t)));
                } else if done {
                    events.push(self.end_of_step(|sim, t| sim.finish_at(&skill, t)));
                } else {
                    self.task = Some(task);
                }
            }
            Motion::Arm { pick, object, region, elapsed } => {
                *elapsed += self.dt;
                let skill = task.skill.clone();
                if let Some(f) = task.fail_at.filter(|f| *elapsed >= f * self.arm_duration - tol) {
                    events
                        .push(self.end_of_step(|sim, t| sim.fail_at(&skill, FailReason::Injected { fraction: f }, t)));
                    return;
                }
                if *elapsed < self.arm_duration - tol {
                    self.task = Some(task);
                    return;
                }
                let (pick, object, region) = (*pick, *object, region.clone());
                if let Err(reason) = self.arm_ready(pick, object, &region) {
                    events.push(self.end_of_step(|sim, t| sim.fail_at(&skill, reason, t)));
                    return;
                }
                let name = self.scene.scen.objects[object].name.clone();
                let t = self.time() + self.dt;
                if pick {
                    self.scene.held = Some(object);
                    self.scene.carry();
                    events.push(SimEvent { time: t, kind: SimEventKind::Picked { object: name, from: region } });
                } else {
                    if let Some(p) = self.scene.representative(&region) {
                        self.scene.poses[object] = p;
                    }
                    self.scene.held = None;
                    events.push(SimEvent { time: t, kind: SimEventKind::Placed { object: name, on: region } });
                }
                events.push(self.end_of_step(|sim, t| sim.finish_at(&skill, t)));
            }
        }
    }

    /// A base resting exactly on a face between two regions grounds to
    /// both (an error of inverse grounding); move it on by at most a
    /// millimetre so that it is in one.
    pub(super) fn off_face(&self, path: &Polyline, s: f64) -> f64 {
        let len = path.length();
        let mut t = s;
        for _ in 0..1000 {
            if t >= len || self.scene.base_regions_at(path.point_at(t)).len() <= 1 {
                return t;
            }
            t = (t + 1e-6).min(len);
        }
        t
    }

    /// A point of a path that runs along a face between two regions stays
    /// on it however far it goes on; such a point is pulled a micrometre
    /// towards the centre of the route region it is in, so that it grounds
    /// to one region.
    pub(super) fn inside(&self, q: Point, route: &[PlaneBox]) -> Point {
        if self.scene.base_regions_at(q).len() <= 1 {
            return q;
        }
        for b in route.iter().filter(|b| b.contains_eps(q, 1e-9)) {
            let c = b.center();
            let d = crate::geometry::distance(q, c);
            if d > 0.0 {
                let p = crate::geometry::lerp(q, c, (1e-6 / d).min(1.0));
                if self.scene.base_regions_at(p).len() == 1 {
                    return p;
                }
            }
        }
        q
    }

    /// Emits `BaseLeft` / `BaseEntered` when the base's region changed.
    pub(super) fn track_base(&mut self, events: &mut Vec<SimEvent>) {
        let Some(now) = self.scene.base_region().map(str::to_string) else { return };
        if self.base_at.as_deref() == Some(now.as_str()) {
            return;
        }
        let t = self.time();
        if let Some(old) = self.base_at.take() {
            events.push(SimEvent { time: t, kind: SimEventKind::BaseLeft { region: old } });
        }
        events.push(SimEvent { time: t, kind: SimEventKind::BaseEntered { region: now.clone() } });
        self.base_at = Some(now);
    }
}
