//! Taking in a reading: the robot's time, the status of its skill, and its
//! poses grounded (or its propositions checked) into an input state, with
//! the pose events the report draws the path from.

use super::protocol::{parse, Ack, Command, Expect, ReadingMsg, Reported, SkillReport};
use super::transport::quote;
use super::{StdioError, StdioRobot, POSE_EVERY};
use crate::events::EventKind;
use crate::robot::{ReadingError, SkillStatus};
use mend_world::{inverse_ground, GroundingProblem, InputState, Poses};
use std::collections::BTreeSet;
use std::io::{BufRead, Write};

impl<R: BufRead, W: Write> StdioRobot<R, W> {
    /// Asks for the next reading and takes it in: time, status, inputs.
    pub(super) fn read_next(&mut self) -> Vec<EventKind> {
        let mut events = Vec::new();
        let result = self.take_reading(&mut events);
        if let Ok(inputs) = &result {
            self.last_good = Some(inputs.clone());
        }
        self.reading = Some(result);
        events
    }

    pub(super) fn take_reading(&mut self, events: &mut Vec<EventKind>) -> Result<InputState, ReadingError> {
        // A bad line is a bad reading; a connection that failed gives no
        // reading ever again.
        let bad = |e: StdioError| match e {
            StdioError::Malformed { .. } => ReadingError::Ungroundable(e.to_string()),
            _ => ReadingError::Lost(e.to_string()),
        };
        let (line, text, value) = self.request(&Command::Read, "read", Expect::Reading).map_err(bad)?;
        let waiting = "the reply to `read`";
        let malformed = |message: String| {
            bad(StdioError::Malformed { line, waiting: waiting.into(), message, quoted: quote(&text) })
        };
        if value.get("ok").is_some() && value.get("time").is_none() {
            let ack: Ack =
                parse(&value).map_err(|m| malformed(format!("expected a reading or {{\"ok\": false, ...}}: {m}")))?;
            let why = ack.error.unwrap_or_else(|| "no reason given".into());
            return Err(ReadingError::Ungroundable(format!("robot line {line}: the robot has no reading: {why}")));
        }
        let reading: ReadingMsg = serde_json::from_value(value).map_err(|e| {
            malformed(format!(
                "expected a reading {{\"time\": seconds, \"poses\" or \"inputs\": ..., \"skill\": {{\"status\": ...}}}}: {e}"
            ))
        })?;
        if !reading.time.is_finite() || reading.time < self.time {
            return Err(malformed(format!(
                "the time went from {} s to {} s; it must not decrease",
                self.time, reading.time
            )));
        }
        if self.last_time == Some(reading.time) {
            // A repeated line, or a reading the robot had sent before: it
            // must not count as the new reading that confirms a change.
            return Err(malformed(format!(
                "its time, {} s, is the last reading's: a reading must be a new one, with a later time",
                reading.time
            )));
        }
        self.last_time = Some(reading.time);
        let status = self.reported_status(&reading.skill).map_err(malformed)?;
        let grounded = match (&reading.poses, &reading.inputs) {
            (Some(_), Some(_)) => return Err(malformed("it has both `poses` and `inputs`; send one".into())),
            (Some(p), None) => self.ground_poses(p),
            (None, Some(i)) => self.check_inputs(i),
            (None, None) => {
                Err(ReadingError::Missing(format!("any object (robot line {line} has neither `poses` nor `inputs`)")))
            }
        };
        // The time and the skill's progress are news even when the poses
        // are not usable.
        self.time = reading.time;
        if status != self.status {
            match &status {
                SkillStatus::Finished(skill) => events.push(EventKind::SkillFinished { skill: skill.clone() }),
                SkillStatus::Failed { skill, reason } => {
                    events.push(EventKind::SkillFailed { skill: skill.clone(), reason: reason.clone() })
                }
                SkillStatus::Idle | SkillStatus::Running(_) => {}
            }
        }
        let running = matches!(status, SkillStatus::Running(_));
        self.status = status;
        self.chatter.keep(reading.events, events);
        let inputs = grounded.map_err(|e| match e {
            ReadingError::Missing(m) => ReadingError::Missing(m),
            ReadingError::Ungroundable(m) => ReadingError::Ungroundable(format!("robot line {line}: {m}")),
            lost @ ReadingError::Lost(_) => lost,
        })?;
        if let Some(poses) = &reading.poses {
            self.pose_events(poses, &inputs, running, events);
        }
        Ok(inputs)
    }

    pub(super) fn reported_status(&self, report: &SkillReport) -> Result<SkillStatus, String> {
        let name = || {
            report.name.clone().or_else(|| self.executing.clone()).ok_or_else(|| {
                format!(
                    "`skill.status` is `{}` but no `skill.name` is given and no skill was started",
                    report.status.name()
                )
            })
        };
        let status = match report.status {
            Reported::Idle => SkillStatus::Idle,
            Reported::Running => SkillStatus::Running(name()?),
            Reported::Finished => SkillStatus::Finished(name()?),
            Reported::Failed => SkillStatus::Failed {
                skill: name()?,
                reason: report.reason.clone().unwrap_or_else(|| "no reason given".into()),
            },
        };
        // The end of a skill mend stopped itself was logged then.
        Ok(match &status {
            SkillStatus::Finished(s) | SkillStatus::Failed { skill: s, .. } if self.stopped.as_deref() == Some(s) => {
                SkillStatus::Idle
            }
            _ => status,
        })
    }

    pub(super) fn ground_poses(&self, poses: &Poses) -> Result<InputState, ReadingError> {
        inverse_ground(&self.scenario, poses).map_err(|e| {
            let missing: Vec<&str> = e
                .problems
                .iter()
                .filter_map(|p| match p {
                    GroundingProblem::MissingPose { object } => Some(object.as_str()),
                    GroundingProblem::MissingInput { input } => Some(input.as_str()),
                    _ => None,
                })
                .collect();
            // Only absent readings: a dropout, which the loop treats as
            // such; anything else is a reading that contradicts the scenario.
            if missing.len() == e.problems.len() {
                ReadingError::Missing(missing.join(", "))
            } else {
                ReadingError::Ungroundable(e.to_string())
            }
        })
    }

    pub(super) fn check_inputs(&self, inputs: &[String]) -> Result<InputState, ReadingError> {
        let known: BTreeSet<String> = self.scenario.propositions().into_iter().map(|p| p.name).collect();
        let mut problems = Vec::new();
        for i in inputs.iter().filter(|i| !known.contains(*i)) {
            problems.push(format!("`{i}` is not a proposition of the scenario"));
        }
        let state = InputState::from_true(inputs.iter().cloned());
        for o in &self.scenario.objects {
            let at: Vec<&str> = o.locations.iter().filter(|l| state.is_true(&o.prop(l))).map(String::as_str).collect();
            match at.len() {
                1 => {}
                0 => problems.push(format!("`{}` is in none of its locations", o.name)),
                _ => problems.push(format!("`{}` is in {} locations at once: {}", o.name, at.len(), at.join(", "))),
            }
        }
        if problems.is_empty() {
            Ok(state)
        } else {
            Err(ReadingError::Ungroundable(problems.join("; ")))
        }
    }

    pub(super) fn pose_events(
        &mut self,
        poses: &Poses,
        inputs: &InputState,
        running: bool,
        events: &mut Vec<EventKind>,
    ) {
        let base = self.scenario.robot().map(|o| o.name.clone());
        let first = self.regions.is_empty();
        self.since_pose += 1;
        let base_due = running && self.since_pose >= POSE_EVERY;
        for o in &self.scenario.objects {
            let Some(position) = poses.objects.get(&o.name) else { continue };
            let region = o.locations.iter().find(|l| inputs.is_true(&o.prop(l))).cloned();
            let moved = self.regions.insert(o.name.clone(), region.clone()) != Some(region.clone());
            let is_base = base.as_deref() == Some(o.name.as_str());
            // The starting positions are the scenario's business; only
            // changes are logged, as the simulator does.
            if !first && (moved || (is_base && base_due)) {
                if is_base {
                    self.since_pose = 0;
                }
                events.push(EventKind::Pose { object: o.name.clone(), position: position.clone(), region });
            }
        }
    }
}
