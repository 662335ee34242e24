//! The strategy's side of the loop: where it is ([`Control`]), which skill
//! it wants, how a step advances it and counts the goals met. Starting (or
//! retrying) the wanted skill on the robot is the watchdog's
//! (`watchdog.rs`).

use super::watchdog::{Leg, Quiet};
use super::RunError;
use crate::events::EventKind;
use mend_logic::{Assignment, Entry, Formula, Origin, Section, Spec, SpecFormula, VarKind};
use mend_recover::{Columns, Monitor, RecoveryConfig, StrategyTracker, Triplet};
use mend_synth::Strategy;
use mend_world::InputState;
use std::collections::BTreeSet;

/// The state of the loop between steps.
pub(super) struct Control {
    pub(super) spec: Spec,
    pub(super) strategy: Strategy,
    /// `strategy` read against `spec`, once per strategy: steps then cost
    /// nothing that grows with the strategy.
    pub(super) columns: Columns,
    pub(super) monitor: Monitor,
    pub(super) node: usize,
    /// Inputs of the current node.
    pub(super) x: Vec<bool>,
    /// Skill last started and whether the strategy still asks for it.
    pub(super) started: Option<String>,
    /// How the skill last started is getting on.
    pub(super) leg: Leg,
    pub(super) retries: u32,
    /// A violating reading waits one more reading to be confirmed, so a one
    /// step flicker of a sensor does not set off a recovery.
    pub(super) pending: Option<Vec<bool>>,
    /// The started skill was stopped while `pending` waits for its
    /// confirmation.
    pub(super) held: bool,
    pub(super) goals_met: BTreeSet<String>,
    /// Goals that held on the last step: a goal that keeps holding (the
    /// robot waiting at its goal) is met once, not on every step.
    pub(super) goals_holding: BTreeSet<String>,
    pub(super) cycles: u64,
    /// When the run last moved, for the stall guard.
    pub(super) quiet: Quiet,
}

impl Control {
    /// At `node` of `strategy` with the inputs `x`, nothing started yet.
    pub(super) fn new(
        spec: Spec,
        strategy: Strategy,
        monitor: Monitor,
        node: usize,
        x: Vec<bool>,
    ) -> Result<Control, RunError> {
        let columns = Columns::new(&spec.vars, &strategy)?;
        Ok(Control {
            spec,
            strategy,
            columns,
            monitor,
            node,
            x,
            started: None,
            leg: Leg::default(),
            retries: 0,
            pending: None,
            held: false,
            goals_met: BTreeSet::new(),
            goals_holding: BTreeSet::new(),
            cycles: 0,
            quiet: Quiet::default(),
        })
    }
}

/// `spec` with `[ENV_INIT]` the observed state (the robot may have moved
/// since the spec was written).
pub(super) fn starting_at(spec: &Spec, state: &InputState) -> Spec {
    let mut spec = spec.clone();
    let lits: Vec<Entry> = spec
        .vars
        .of_kind(VarKind::Input)
        .into_iter()
        .map(|v| {
            let l = Formula::lit(v, 0);
            let formula = if state.is_true(spec.vars.name(v)) { l } else { Formula::not(l) };
            Entry::Formula(SpecFormula { formula, origin: Origin::Generated("the observed input state".into()) })
        })
        .collect();
    let entries = spec.entries_mut(Section::EnvInit);
    entries.retain(|e| matches!(e, Entry::Formula(f) if matches!(f.origin, Origin::RangeLimit { .. })));
    entries.insert(0, Entry::Comment("# the observed input state when the run resumed".into()));
    for (i, e) in lits.into_iter().enumerate() {
        entries.insert(i + 1, e);
    }
    spec
}

pub(super) fn synthesize(spec: &Spec, config: &RecoveryConfig) -> Result<Strategy, RunError> {
    let mut solved = mend_recover::recovery::synthesize(spec, config)?;
    if !solved.realizable {
        // Which goal cannot be reached, from where, because of what: the
        // explanation the solver computes for `mend synth --explain`.
        let why = solved.enc.explain(spec, config.synth.semantics).ok().flatten();
        return Err(RunError::Unrealizable(why.map(|w| w.to_string()).unwrap_or_default()));
    }
    Ok(solved.strategy()?)
}

/// The input state as the spec's input bits (declaration order).
pub(super) fn bits(spec: &Spec, s: &InputState) -> Vec<bool> {
    spec.vars.of_kind(VarKind::Input).into_iter().map(|v| s.is_true(spec.vars.name(v))).collect()
}

pub(super) fn names(spec: &Spec, kind: VarKind, values: &[bool]) -> Vec<String> {
    Triplet::true_names(&spec.vars, kind, values).into_iter().map(str::to_string).collect()
}

pub(super) fn initial_node(spec: &Spec, strategy: &Strategy, x: &[bool]) -> Result<usize, RunError> {
    let t = StrategyTracker::new(&spec.vars, strategy)?;
    t.initial(x).ok_or_else(|| RunError::NoInitialNode(format!("{{{}}}", names(spec, VarKind::Input, x).join(", "))))
}

pub(super) fn tracker(c: &Control) -> StrategyTracker<'_> {
    StrategyTracker::with_columns(&c.strategy, &c.columns)
}

pub(super) fn observed(c: &Control, step: u64) -> EventKind {
    let outputs = tracker(c).outputs(c.node).unwrap_or_default();
    EventKind::StepObserved {
        step,
        inputs: names(&c.spec, VarKind::Input, &c.x),
        outputs: names(&c.spec, VarKind::Output, &outputs),
        node: Some(c.node as u64),
    }
}

/// The skill the current node asks for.
pub(super) fn wanted(c: &Control) -> Result<Option<String>, RunError> {
    let y = tracker(c).outputs(c.node)?;
    Ok(names(&c.spec, VarKind::Output, &y).into_iter().next())
}

pub(super) fn changed_controllable(c: &Control, x_next: &[bool]) -> bool {
    controllable_differ(c, &c.x, x_next)
}

/// Whether the input states `x` and `y` differ in a controllable input.
pub(super) fn controllable_differ(c: &Control, x: &[bool], y: &[bool]) -> bool {
    let inputs = c.spec.vars.of_kind(VarKind::Input);
    let ctrl = c.monitor.controllable();
    x.len() != y.len() || inputs.iter().zip(x.iter().zip(y)).any(|(v, (a, b))| a != b && ctrl.contains(*v))
}

pub(super) fn advance_node(c: &mut Control, next: usize, x_next: &[bool]) -> Result<(), RunError> {
    let before = tracker(c).outputs(c.node)?;
    let after = tracker(c).outputs(next)?;
    count_goals(c, &before, x_next, &after);
    c.node = next;
    c.x = x_next.to_vec();
    c.retries = 0;
    Ok(())
}

/// Counts the goals the step from (`c.x`, `y`) to (`x_next`, `y_next`)
/// meets, and the cycle they complete.
pub(super) fn count_goals(c: &mut Control, y: &[bool], x_next: &[bool], y_next: &[bool]) {
    let goals: BTreeSet<String> = goals_met(c, y, x_next, y_next).into_iter().collect();
    c.goals_met.extend(goals.difference(&c.goals_holding).cloned());
    c.goals_holding = goals;
    let all: BTreeSet<String> = goal_texts(&c.spec).into_iter().collect();
    if !all.is_empty() && all.is_subset(&c.goals_met) {
        c.cycles += 1;
        c.goals_met.clear();
    }
}

pub(super) fn goal_texts(spec: &Spec) -> Vec<String> {
    spec.formulas(Section::SysLiveness)
        .map(|f| mend_logic::print::formula_to_structured(&f.formula, &spec.vars))
        .collect()
}

/// The system goals the step (x, y) -> (x', y') meets.
pub(super) fn goals_met(c: &Control, y: &[bool], x_next: &[bool], y_next: &[bool]) -> Vec<String> {
    let vars = &c.spec.vars;
    let mut a = Assignment::new(vars.len());
    for (kind, now, next) in [(VarKind::Input, &c.x[..], x_next), (VarKind::Output, y, y_next)] {
        for (v, (p, q)) in vars.of_kind(kind).into_iter().zip(now.iter().zip(next)) {
            a.set_var(v, 0, *p);
            a.set_var(v, 1, *q);
        }
    }
    c.spec
        .formulas(Section::SysLiveness)
        .filter(|f| mend_logic::eval::eval(&f.formula, vars, &a))
        .map(|f| mend_logic::print::formula_to_structured(&f.formula, vars))
        .collect()
}

#[derive(Debug, PartialEq, Eq)]
pub(super) enum Started {
    /// The wanted skill runs (or nothing is wanted).
    Fine,
    /// The wanted skill failed every retry.
    GaveUp,
}
