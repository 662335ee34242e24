//! Recovering from a violation (Algorithm 1's recovery: relax, repair,
//! resynthesize) and taking in what it made: the new skills, the repaired
//! spec and its strategy.

use super::control::{initial_node, names};
use super::{Loop, RunError};
use crate::events::{EventKind, NewSkillRecord, SkillDefinition, ViolatedAssumption};
use crate::feasible::{scenario_moves, world_state, RobotFeasibility};
use crate::robot::Robot;
use mend_logic::{Spec, VarKind};
use mend_recover::repair::{NewSkill, NoProgress};
use mend_recover::{AssumptionId, Monitor, Recovered, Recovery, RecoveryOutcome, Triplet};
use mend_synth::Strategy;
use mend_world::{Primitive, Skill, Step};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// Milliseconds of a duration, as the log records them.
fn ms(d: std::time::Duration) -> f64 {
    d.as_secs_f64() * 1e3
}

impl<R: Robot> Loop<'_, R> {
    /// One recovery from the violation of `violated` by `triplet`;
    /// `Ok(Err(reason))` when there is none, else the wall time it took.
    pub(super) fn recover(
        &mut self,
        triplet: &Triplet,
        rank: usize,
        violated: &[AssumptionId],
    ) -> Result<Result<f64, String>, RunError> {
        let interrupted = self.c.started.clone();
        if !std::mem::take(&mut self.c.held) {
            self.robot.stop();
        }
        let now = self.robot.now();
        let violation = self.violation(triplet, violated, interrupted);
        (self.emit)(now, violation);
        let start = std::time::Instant::now();
        let mut config = self.options.recovery.clone();
        // New skills move only as the workspace allows.
        if config.repair.moves.is_none() {
            config.repair.moves = Some(scenario_moves(self.scenario));
        }
        let recovery = Recovery::new(config);
        let mut hook = RobotFeasibility { scenario: self.scenario, robot: &mut *self.robot, judged: Vec::new() };
        let r = recovery.recover(&self.c.spec, triplet, Some(rank), Some(violated), &mut hook, &mut NoProgress)?;
        let seconds = start.elapsed().as_secs_f64();
        let timings = self.report_relaxation(now, &r);
        let new = match &r.outcome {
            RecoveryOutcome::Unrecoverable { reason, .. } => {
                (self.emit)(now, timings);
                let reason = reason.to_string();
                (self.emit)(now, EventKind::Unrecoverable { reason: reason.clone() });
                return Ok(Err(reason));
            }
            RecoveryOutcome::Relaxed => Vec::new(),
            RecoveryOutcome::Repaired { skills: new, .. } => new.clone(),
        };
        let made: Vec<Skill> = new.iter().map(|s| world_skill(&self.skills, s)).collect();
        let (Some(spec), Some(strategy)) = (r.spec, r.strategy) else {
            return Err(RunError::Other("recovery returned no spec".into()));
        };
        // The spec is on disk before the event that commits the recovery
        // (the repair, else spec_written itself): a log cut anywhere
        // resumes from a spec that holds every skill it names.
        self.write_spec(now, &spec)?;
        if !new.is_empty() {
            let records = new.iter().zip(&made).map(|(n, w)| record(n, w)).collect();
            (self.emit)(now, EventKind::Repair { new_skills: records, ms: ms(r.timings.repair) });
        }
        (self.emit)(now, EventKind::Resynthesis { ms: ms(r.timings.resynthesis), nodes: strategy.nodes.len() as u64 });
        (self.emit)(now, timings);
        self.adopt(triplet, made, spec, strategy)?;
        Ok(Ok(seconds))
    }

    /// The event of a violation: the step and the assumptions it broke.
    fn violation(&self, triplet: &Triplet, violated: &[AssumptionId], interrupted: Option<String>) -> EventKind {
        let c = &self.c;
        EventKind::Violation {
            x: names(&c.spec, VarKind::Input, &triplet.x),
            y: names(&c.spec, VarKind::Output, &triplet.y),
            x_next: names(&c.spec, VarKind::Input, &triplet.x_next),
            violated: violated
                .iter()
                .filter_map(|id| c.monitor.assumption(*id))
                .map(|a| ViolatedAssumption {
                    section: a.id.section.header().trim_matches(|c| c == '[' || c == ']').to_string(),
                    line: a.line,
                    text: a.text.clone(),
                    name: None,
                })
                .collect(),
            interrupted,
        }
    }

    /// Reports the relaxation and the realizability check; returns the
    /// timings event, which is reported once recovery is over.
    fn report_relaxation(&mut self, now: f64, r: &Recovered) -> EventKind {
        let relaxed = r
            .relaxation
            .relaxed
            .iter()
            .map(|x| mend_logic::print::formula_to_structured(&x.disjunct, &self.c.spec.vars))
            .collect();
        (self.emit)(now, EventKind::Relaxation { relaxed, ms: ms(r.timings.relax) });
        let realizable = matches!(r.outcome, RecoveryOutcome::Relaxed);
        (self.emit)(now, EventKind::Realizability { realizable, ms: ms(r.timings.realizability) });
        EventKind::RecoveryTimings {
            relax_ms: Some(ms(r.timings.relax)),
            realizability_ms: Some(ms(r.timings.realizability)),
            repair_ms: (!realizable).then(|| ms(r.timings.repair)),
            resynthesis_ms: r.strategy.as_ref().map(|_| ms(r.timings.resynthesis)),
            verify_ms: r.strategy.as_ref().map(|_| ms(r.timings.verify)),
        }
    }

    /// Writes the recovered spec to this recovery's own file (when asked
    /// to: [`super::RunOptions::spec_out`], numbered) and logs it.
    fn write_spec(&mut self, now: f64, spec: &Spec) -> Result<(), RunError> {
        let Some(out) = &self.options.spec_out else { return Ok(()) };
        let path = numbered(out, self.violations);
        let text = mend_logic::print(spec, mend_logic::Format::StructuredSlugsPlus)
            .map_err(|e| RunError::Other(format!("printing the repaired spec: {e}")))?;
        crate::log::write_atomically(&path, &text)?;
        let recorded = match &self.options.log_dir {
            Some(dir) => path.strip_prefix(dir).unwrap_or(&path),
            None => &path,
        };
        (self.emit)(now, EventKind::SpecWritten { path: recorded.display().to_string() });
        Ok(())
    }

    /// Goes on with the recovered `spec` and `strategy` from the state the
    /// violation reached, with the new skills `made`.
    fn adopt(&mut self, triplet: &Triplet, made: Vec<Skill>, spec: Spec, strategy: Strategy) -> Result<(), RunError> {
        for s in made {
            self.skills.insert(s.name.clone(), s);
        }
        let c = &mut self.c;
        c.x = triplet.x_next.clone();
        c.node = initial_node(&spec, &strategy, &c.x)?;
        c.monitor = Monitor::new(&spec);
        c.columns = mend_recover::Columns::new(&spec.vars, &strategy)?;
        c.spec = spec;
        c.strategy = strategy;
        c.started = None;
        c.retries = 0;
        c.pending = None;
        Ok(())
    }
}

/// The file of the `n`-th recovery's spec: `n` before the extension of
/// `path` (`run.spec.structuredslugsplus` -> `run.spec.2.structuredslugsplus`),
/// so no recovery overwrites the spec an earlier one left.
pub fn numbered(path: &Path, n: usize) -> PathBuf {
    let name = match (path.file_stem(), path.extension()) {
        (Some(stem), Some(ext)) => format!("{}.{n}.{}", stem.to_string_lossy(), ext.to_string_lossy()),
        _ => format!("{}.{n}", path.file_name().map(|f| f.to_string_lossy()).unwrap_or_default()),
    };
    path.with_file_name(name)
}

fn record(s: &NewSkill, skill: &Skill) -> NewSkillRecord {
    NewSkillRecord {
        name: s.name.clone(),
        skill_type: s.skill_type.clone(),
        primitive: s.primitive.clone(),
        path: s.path().into_iter().map(str::to_string).collect(),
        derived_from: Some(s.derived_from.clone()),
        definition: Some(definition(skill)),
    }
}

fn definition(skill: &Skill) -> SkillDefinition {
    let map = |st: &mend_world::State| st.0.clone();
    SkillDefinition {
        primitive: skill.primitive.name().to_string(),
        skill_type: skill.kind.name().to_string(),
        initial: skill.initial.iter().map(map).collect(),
        steps: skill.steps.iter().map(|s| (map(&s.pre), s.posts.iter().map(map).collect())).collect(),
        finals: skill.finals.iter().map(map).collect(),
    }
}

/// The skill a logged definition describes (for `--resume`).
pub fn skill_from_record(r: &NewSkillRecord) -> Option<Skill> {
    let d = r.definition.as_ref()?;
    let state = |m: &std::collections::BTreeMap<String, bool>| mend_world::State(m.clone());
    let primitive = Primitive::from_name(&d.primitive)?;
    Some(Skill {
        name: r.name.clone(),
        kind: primitive.skill_type(),
        primitive,
        initial: d.initial.iter().map(state).collect(),
        steps: d
            .steps
            .iter()
            .map(|(pre, posts)| Step { pre: state(pre), posts: posts.iter().map(state).collect() })
            .collect(),
        finals: d.finals.iter().map(state).collect(),
        source: None,
    })
}

/// A new skill as the robot executes it: the primitive of the skill it
/// derives from (repair copies a skill of the same type), its transitions.
fn world_skill(skills: &BTreeMap<String, Skill>, s: &NewSkill) -> Skill {
    let base = skills.get(&s.derived_from);
    let primitive =
        base.map(|b| b.primitive).or_else(|| Primitive::from_name(&s.primitive)).unwrap_or(Primitive::MoveBase);
    let kind = base.map(|b| b.kind).unwrap_or_else(|| primitive.skill_type());
    let steps = s
        .intermediate_states
        .iter()
        .map(|(pre, posts)| Step { pre: world_state(pre), posts: posts.iter().map(world_state).collect() })
        .collect();
    Skill {
        name: s.name.clone(),
        kind,
        primitive,
        initial: s.initial_preconditions.iter().map(world_state).collect(),
        steps,
        finals: s.final_postconditions.iter().map(world_state).collect(),
        source: None,
    }
}

#[cfg(test)]
mod tests {
    use super::numbered;
    use std::path::Path;

    #[test]
    fn each_recovery_has_its_own_spec_file() {
        let p = Path::new("out/run.spec.structuredslugsplus");
        assert_eq!(numbered(p, 2), Path::new("out/run.spec.2.structuredslugsplus"));
        assert_eq!(numbered(Path::new("spec"), 1), Path::new("spec.1"));
    }
}
