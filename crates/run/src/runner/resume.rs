//! Going on with a run from its log (`mend run --resume`): the strategy,
//! node, counts and numbering where the log stopped, and the reading the
//! cut-off run had not judged yet.

use super::control::{
    bits, count_goals, goals_met, initial_node, observed, starting_at, synthesize, tracker, wanted, Control,
};
use super::{Loop, Resume, RunError, RunOptions, RunStatus};
use crate::events::EventKind;
use crate::robot::Robot;
use mend_logic::{Spec, VarKind};
use mend_recover::{Monitor, StrategyTracker};
use mend_synth::Strategy;
use mend_world::{InputState, Scenario, Skill};
use std::collections::BTreeMap;

/// `names` as the spec's bits of `kind` (declaration order).
fn named_bits(spec: &Spec, kind: VarKind, names: &[String]) -> Vec<bool> {
    spec.vars.of_kind(kind).into_iter().map(|v| names.iter().any(|n| n == spec.vars.name(v))).collect()
}

impl<'a, R: Robot> Loop<'a, R> {
    /// The loop of the run `r` resumes, at its last logged state: the spec
    /// of its last committed recovery (or the scenario's, compiled at the
    /// run's first state, so the strategy is the one the log's node numbers
    /// are of), the logged node, the skill it had started, the goals it had
    /// met and cycles done, its step and recovery numbering.
    pub(super) fn resumed(
        scenario: &'a Scenario,
        robot: &'a mut R,
        options: &'a RunOptions,
        emit: &'a mut dyn FnMut(f64, EventKind),
        mut skills: BTreeMap<String, Skill>,
        r: &Resume,
        first: &InputState,
    ) -> Result<Self, RunError> {
        skills.extend(r.skills.iter().map(|s| (s.name.clone(), s.clone())));
        let p = &r.point;
        let state = p.last_step.as_ref().map_or_else(|| first.clone(), |s| InputState::from_true(s.inputs.iter()));
        let spec = match &r.spec {
            Some(spec) => spec.clone(),
            None => {
                let start = p.states.first().map_or_else(|| first.clone(), |s| InputState::from_true(s.0.iter()));
                mend_world::compile_at(scenario, &start)?.spec
            }
        };
        let logged_node = p.last_step.as_ref().and_then(|s| s.node);
        let (spec, strategy, node) = strategy_at(spec, &state, logged_node, options)?;
        let x = bits(&spec, &state);
        let monitor = Monitor::new(&spec);
        let mut c = Control::new(spec, strategy, monitor, node, x)?;
        if p.states.is_empty() {
            // Cut before its first step was logged: it starts as a new run.
            let y0 = tracker(&c).outputs(c.node)?;
            let x0 = c.x.clone();
            c.goals_holding = goals_met(&c, &y0, &x0, &y0).into_iter().collect();
        }
        count_logged_goals(&mut c, &p.states)?;
        c.started.clone_from(&p.started);
        c.pending = p.cut.as_ref().map(|cut| named_bits(&c.spec, VarKind::Input, &cut.x_next));
        if p.stop_first {
            // The recovery stopped the robot; its skill_stopped may be lost.
            robot.stop();
        }
        let step = p.last_step.as_ref().map_or(0, |s| s.step);
        let spec_name = p.repaired.then(|| p.spec.clone());
        let resumed = EventKind::Resumed { step, recoveries: p.recoveries, cycles: c.cycles, spec: spec_name };
        emit(robot.now(), resumed);
        if p.states.is_empty() {
            emit(robot.now(), observed(&c, 0));
        }
        let last_reading = bits(&c.spec, first);
        Ok(Loop {
            scenario,
            robot,
            options,
            emit,
            c,
            skills,
            violations: p.recoveries,
            recovery_seconds: Vec::new(),
            bad_readings: 0,
            last_reading,
            step,
            offset: 0.0,
        })
    }

    /// Judges the first reading of a resumed run as the cut-off run would
    /// have judged it (it may have been cut off before it could): a change
    /// since the last logged step is a step, a violation to confirm, or the
    /// confirmation of the violation whose recovery was cut off.
    pub(super) fn catch_up(&mut self) -> Result<Option<RunStatus>, RunError> {
        if self.options.resume.is_none() {
            return Ok(None);
        }
        let x_next = self.last_reading.clone();
        if x_next == self.c.x && self.c.pending.is_none() {
            return Ok(None);
        }
        if !self.confirmed(&x_next)? {
            return Ok(None);
        }
        let idle = wanted(&self.c)?.is_none();
        let t = tracker(&self.c);
        let obs = self.c.monitor.observe(&t, self.c.node, &x_next, None)?;
        drop(t);
        self.monitor(obs, &x_next, idle)
    }
}

/// The strategy of `spec` and the node to go on from in `state`: the logged
/// node when the strategy is the logged run's (it is synthesized from the
/// same spec), else a node that starts in `state`; a spec none of whose
/// initial states is `state` is started there, as a new run would be.
fn strategy_at(
    spec: Spec,
    state: &InputState,
    logged: Option<u64>,
    options: &RunOptions,
) -> Result<(Spec, Strategy, usize), RunError> {
    let strategy = synthesize(&spec, &options.recovery)?;
    let x = bits(&spec, state);
    if let Some(n) = logged.and_then(|n| usize::try_from(n).ok()) {
        let t = StrategyTracker::new(&spec.vars, &strategy)?;
        if n < strategy.nodes.len() && t.inputs(n)? == x {
            return Ok((spec, strategy, n));
        }
    }
    if let Ok(node) = initial_node(&spec, &strategy, &x) {
        return Ok((spec, strategy, node));
    }
    let spec = starting_at(&spec, state);
    let strategy = synthesize(&spec, &options.recovery)?;
    let node = initial_node(&spec, &strategy, &x)?;
    Ok((spec, strategy, node))
}

/// Counts the goals met and cycles completed along the logged states, as
/// the run counted them step by step.
fn count_logged_goals(c: &mut Control, states: &[(Vec<String>, Vec<String>)]) -> Result<(), RunError> {
    let x_now = c.x.clone();
    let as_bits = |c: &Control, (i, o): &(Vec<String>, Vec<String>)| {
        (named_bits(&c.spec, VarKind::Input, i), named_bits(&c.spec, VarKind::Output, o))
    };
    if let Some(first) = states.first() {
        let (x0, y0) = as_bits(c, first);
        c.x.clone_from(&x0);
        c.goals_holding = goals_met(c, &y0, &x0, &y0).into_iter().collect();
        let mut y = y0;
        for s in &states[1..] {
            let (x_next, y_next) = as_bits(c, s);
            count_goals(c, &y, &x_next, &y_next);
            c.x = x_next;
            y = y_next;
        }
    }
    c.x = x_now;
    Ok(())
}
