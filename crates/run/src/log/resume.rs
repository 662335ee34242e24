//! Where a logged run stopped, for `mend run --resume` (see the parent
//! module's documentation on resuming).

use crate::events::{Event, EventKind};

/// The last observed step.
#[derive(Clone, Debug, PartialEq)]
pub struct LastStep {
    /// Run time of the step, seconds.
    pub t: f64,
    /// The step's number.
    pub step: u64,
    /// The inputs true after it (after a recovery that committed later:
    /// the state the recovery went on from).
    pub inputs: Vec<String>,
    /// The outputs true after it.
    pub outputs: Vec<String>,
    /// `None` when the step had none or a recovery committed after it (the
    /// run then starts the new strategy from `inputs`).
    pub node: Option<u64>,
}

/// A violation the log holds whose recovery did not commit: the resumed
/// run confirms it at once and recovers from it again.
#[derive(Clone, Debug, PartialEq)]
pub struct CutRecovery {
    /// The inputs after the violating step.
    pub x_next: Vec<String>,
}

/// Where a logged run stopped (see the module documentation).
#[derive(Clone, Debug, PartialEq)]
pub struct ResumePoint {
    /// The scenario's name.
    pub scenario: String,
    /// The scenario's file, when the run was started from one.
    pub scenario_file: Option<String>,
    /// The digest of the scenario file's bytes, when the log records it.
    pub scenario_hash: Option<String>,
    /// The simulator's seed.
    pub seed: u64,
    /// The spec to load: the last one a committed recovery wrote, else the
    /// `spec` of `run_started`.
    pub spec: String,
    /// Whether `spec` comes from a `spec_written` (a repaired spec).
    pub repaired: bool,
    /// The last observed step, if any.
    pub last_step: Option<LastStep>,
    /// The inputs and outputs of every state the run went through, in order:
    /// each observed step, and the state each committed recovery went on
    /// from (the resumed run counts the goals met and cycles on them).
    pub states: Vec<(Vec<String>, Vec<String>)>,
    /// Run time of the last event.
    pub t: f64,
    /// Committed recoveries so far (one per violation).
    pub recoveries: usize,
    /// Names of every skill added by a committed repair so far.
    pub new_skills: Vec<String>,
    /// The skill the run last started since its last recovery.
    pub started: Option<String>,
    /// A recovery committed after the last skill command: the robot is to
    /// be stopped (the recovery stopped it; its `skill_stopped` may be lost).
    pub stop_first: bool,
    /// A violation whose recovery was cut off.
    pub cut: Option<CutRecovery>,
    /// Every `skill_started` and `skill_stopped` event, in order: the
    /// commands the robot was given, from which a simulated world is
    /// rebuilt.
    pub commands: Vec<Event>,
    /// The names of the disturbances logged, in order.
    pub disturbances: Vec<String>,
    /// `Some(status)` when the log ends with `run_finished`.
    pub finished: Option<String>,
}

/// Why a log is no place to resume from.
#[derive(Debug, PartialEq, Eq, thiserror::Error)]
pub enum ResumeError {
    /// The log does not say which run it is of.
    #[error("the log has no run_started event")]
    NoRunStarted,
    /// The log holds several runs; the payload is the event index of the
    /// second `run_started`.
    #[error("the log holds more than one run (a second run_started at event {0})")]
    SeveralRuns(usize),
}

/// A recovery between its violation and its commit: a repair commits at
/// its `repair` event (its spec is written and logged before it), a
/// relaxation without repair at its `spec_written`.
#[derive(Default)]
struct Open {
    x_next: Vec<String>,
    y: Vec<String>,
    realizable: Option<bool>,
    spec: Option<String>,
}

impl ResumePoint {
    fn started(e: &Event) -> Option<ResumePoint> {
        let EventKind::RunStarted { scenario, scenario_file, spec, seed, scenario_hash, .. } = &e.kind else {
            return None;
        };
        Some(ResumePoint {
            scenario: scenario.clone(),
            scenario_file: scenario_file.clone(),
            scenario_hash: scenario_hash.clone(),
            seed: *seed,
            spec: spec.clone(),
            repaired: false,
            last_step: None,
            states: Vec::new(),
            t: e.t,
            recoveries: 0,
            new_skills: Vec::new(),
            started: None,
            stop_first: false,
            cut: None,
            commands: Vec::new(),
            disturbances: Vec::new(),
            finished: None,
        })
    }

    /// Where the run the events log stopped.
    pub fn from_events(events: &[Event]) -> Result<ResumePoint, ResumeError> {
        let mut point: Option<ResumePoint> = None;
        let mut open: Option<Open> = None;
        for (i, e) in events.iter().enumerate() {
            if let Some(p) = ResumePoint::started(e) {
                if point.is_some() {
                    return Err(ResumeError::SeveralRuns(i + 1));
                }
                point = Some(p);
                continue;
            }
            let Some(p) = point.as_mut() else { return Err(ResumeError::NoRunStarted) };
            p.t = e.t;
            p.take(e, &mut open);
        }
        let mut p = point.ok_or(ResumeError::NoRunStarted)?;
        p.cut = open.map(|o| CutRecovery { x_next: o.x_next });
        Ok(p)
    }

    /// Takes in one event after `run_started`.
    fn take(&mut self, e: &Event, open: &mut Option<Open>) {
        match &e.kind {
            EventKind::StepObserved { step, inputs, outputs, node } => {
                self.last_step = Some(LastStep {
                    t: e.t,
                    step: *step,
                    inputs: inputs.clone(),
                    outputs: outputs.clone(),
                    node: *node,
                });
                self.states.push((inputs.clone(), outputs.clone()));
            }
            EventKind::SkillStarted { skill, .. } => {
                self.started = Some(skill.clone());
                self.stop_first = false;
                self.commands.push(e.clone());
            }
            EventKind::SkillStopped { .. } => {
                self.stop_first = false;
                self.commands.push(e.clone());
            }
            EventKind::Disturbance { name, .. } => self.disturbances.push(name.clone()),
            EventKind::Violation { x_next, y, .. } => {
                *open = Some(Open { x_next: x_next.clone(), y: y.clone(), ..Open::default() });
            }
            EventKind::Realizability { realizable, .. } => {
                if let Some(o) = open.as_mut() {
                    o.realizable = Some(*realizable);
                }
            }
            EventKind::SpecWritten { path } => match open.as_mut() {
                Some(o) if o.realizable == Some(true) => {
                    o.spec = Some(path.clone());
                    self.commit(open.take(), &[]);
                }
                Some(o) => o.spec = Some(path.clone()),
                // Logs of earlier versions wrote the spec after the repair.
                None => {
                    self.spec = path.clone();
                    self.repaired = true;
                }
            },
            EventKind::Repair { new_skills, .. } => {
                let names: Vec<String> = new_skills.iter().map(|s| s.name.clone()).collect();
                self.commit(open.take(), &names);
            }
            // The cut recovery before it is done again after it; a run that
            // ended on an error goes on.
            EventKind::Resumed { .. } => {
                *open = None;
                self.finished = None;
            }
            EventKind::RunFinished { status, .. } => self.finished = Some(status.clone()),
            _ => {}
        }
    }

    /// A recovery committed: its spec and skills count, and the run goes on
    /// from the state it reached with a new strategy.
    fn commit(&mut self, open: Option<Open>, new_skills: &[String]) {
        let o = open.unwrap_or_default();
        self.recoveries += 1;
        self.new_skills.extend(new_skills.iter().cloned());
        if let Some(spec) = o.spec {
            self.spec = spec;
            self.repaired = true;
        }
        self.started = None;
        self.stop_first = true;
        if let Some(s) = self.last_step.as_mut() {
            s.node = None;
            if !o.x_next.is_empty() {
                s.inputs = o.x_next.clone();
                s.outputs = o.y.clone();
            }
        }
        if !o.x_next.is_empty() {
            self.states.push((o.x_next, o.y));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::log::tests::sample;

    /// The events of one repaired recovery, in the order a run logs them.
    fn recovery(t: f64, n: usize, skill: &str) -> Vec<Event> {
        let mut r = sample()[3..5].to_vec();
        for e in &mut r {
            e.t = t;
        }
        if let EventKind::Repair { new_skills, .. } = &mut r[1].kind {
            new_skills[0].name = skill.into();
        }
        let spec = Event::new(t, EventKind::SpecWritten { path: format!("run.spec.{n}.structuredslugsplus") });
        let realizability = Event::new(t, EventKind::Realizability { realizable: false, ms: 1.0 });
        vec![r[0].clone(), realizability, spec, r[1].clone()]
    }

    #[test]
    fn a_recovery_counts_once_it_commits() {
        let start = sample()[..2].to_vec();
        let whole = [start.clone(), recovery(3.0, 1, "place4")].concat();
        // Cut between spec_written and repair: the violation is recovered again.
        let p = ResumePoint::from_events(&whole[..whole.len() - 1]).unwrap();
        assert_eq!((p.recoveries, p.repaired, p.new_skills.len()), (0, false, 0));
        assert_eq!(p.cut.as_ref().map(|c| c.x_next.clone()), Some(vec!["p_stone_t3".to_string()]));
        assert_eq!(p.last_step.as_ref().and_then(|s| s.node), Some(7), "the step before the violation");
        // Committed at the repair: its spec, its skill, the state it reached.
        let p = ResumePoint::from_events(&whole).unwrap();
        assert_eq!((p.recoveries, p.spec.as_str(), p.cut.is_none()), (1, "run.spec.1.structuredslugsplus", true));
        assert_eq!(p.new_skills, ["place4"]);
        assert!(p.stop_first);
        let step = p.last_step.unwrap();
        assert_eq!((step.node, step.inputs), (None, vec!["p_stone_t3".to_string()]));
        // A relaxation without repair commits at spec_written.
        let mut relaxed = recovery(3.0, 1, "x");
        relaxed.truncate(3);
        relaxed[1] = Event::new(3.0, EventKind::Realizability { realizable: true, ms: 1.0 });
        let p = ResumePoint::from_events(&[start.clone(), relaxed.clone()].concat()).unwrap();
        assert_eq!((p.recoveries, p.repaired, p.cut), (1, true, None));
        // A resumed run that did the cut recovery again: counted once.
        let resumed = Event::new(3.0, EventKind::Resumed { step: 1, recoveries: 0, cycles: 0, spec: None });
        let again = [whole[..whole.len() - 1].to_vec(), vec![resumed], recovery(3.1, 1, "place4")].concat();
        let p = ResumePoint::from_events(&again).unwrap();
        assert_eq!((p.recoveries, p.new_skills.len()), (1, 1));
        assert_eq!(p.states.len(), 2, "step 1 and the state the recovery went on from");
    }

    #[test]
    fn the_resume_point_is_the_last_spec_and_step() {
        let p = ResumePoint::from_events(&sample()).unwrap();
        assert_eq!(p.spec, "run/factory.1.structuredslugsplus");
        assert!(p.repaired);
        assert_eq!(p.scenario_file.as_deref(), Some("examples/factory.toml"));
        let step = p.last_step.unwrap();
        assert_eq!(step.step, 1);
        assert_eq!(step.node, None, "node of the old strategy dropped after spec_written");
        assert_eq!(p.recoveries, 1);
        assert_eq!(p.new_skills, ["place4"]);
        assert_eq!(p.finished.as_deref(), Some("ok"));
        assert_eq!(p.t, 20.0);
        // Before any recovery: the original spec and the node are kept.
        let p = ResumePoint::from_events(&sample()[..3]).unwrap();
        assert_eq!(p.spec, "run/factory.structuredslugsplus");
        assert!(!p.repaired);
        assert_eq!(p.last_step.and_then(|s| s.node), Some(7));
        assert_eq!(ResumePoint::from_events(&sample()[1..]), Err(ResumeError::NoRunStarted));
        let twice = [sample(), sample()].concat();
        assert_eq!(ResumePoint::from_events(&twice), Err(ResumeError::SeveralRuns(8)));
    }
}
