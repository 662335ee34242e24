//! The monitor of environment safety assumptions (Formula 1 of the paper).
//!
//! Each assumption `□ψ` of `[ENV_TRANS]` (skill assumptions) and
//! `[ENV_TRANS_HARD]` (hard assumptions) is compiled once; a check packs the
//! triplet (X, Y, X') into a few words and evaluates every ψ on it directly,
//! which decides Definition 2 exactly (a triplet fixes every variable ψ may
//! read, so "ψ ∧ X ∧ Y ∧ X' is unsatisfiable" is just "ψ is false here").

mod compiled;

use crate::program::{Layout, Program, Region};
use crate::track::{StrategyTracker, TrackError};
use crate::triplet::{has_skill_assumptions, Controllable, Triplet, TripletError};
use compiled::{Eval, Group};
use mend_logic::{Assignment, Compiled, Formula, Origin, Section, Spec, VarId, VarKind, VarTable};

/// Which part of the environment safety an assumption belongs to.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Kind {
    /// A skill assumption (`[ENV_TRANS]` of structuredslugsplus): a skill's
    /// postcondition; relaxed over controllable inputs (Formula 3).
    Skill,
    /// A hard assumption (`[ENV_TRANS_HARD]`, and all of `[ENV_TRANS]` in
    /// Slugs' own formats); relaxed over the whole triplet (Formula 2).
    Hard,
}

/// An assumption's place in a spec: its section and its position among
/// that section's formulas (comments not counted).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct AssumptionId {
    /// `[ENV_TRANS]` or `[ENV_TRANS_HARD]`.
    pub section: Section,
    /// The position among the section's formulas, 0 first.
    pub index: usize,
}

/// One environment safety assumption `□ψ`.
#[derive(Clone, Debug)]
pub struct Assumption {
    /// Where it is in the spec.
    pub id: AssumptionId,
    /// Skill or hard assumption.
    pub kind: Kind,
    /// The source line, for formulas read from a file.
    pub line: Option<u32>,
    /// As written, or printed back for generated formulas.
    pub text: String,
    /// ψ.
    pub formula: Formula,
}

/// Which assumptions a check looks at.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Scope {
    /// All of them.
    Full,
    /// Hard assumptions only. A skill assumption states where a skill
    /// step ends; while no controllable input has changed yet, the skill is
    /// still on its way (the paper's execution loop stops waiting because an
    /// uncontrollable input changed), so it has not broken its postcondition.
    HardOnly,
}

/// Why a check could not be made.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum MonitorError {
    /// The triplet does not fit the spec.
    #[error(transparent)]
    Triplet(#[from] TripletError),
    /// The strategy node or next inputs do not fit the strategy.
    #[error(transparent)]
    Track(#[from] TrackError),
}

/// The environment safety assumptions of every spec section that holds
/// them, with their kind, in spec order.
pub fn env_safety(spec: &Spec) -> Vec<Assumption> {
    let skill_kind = if has_skill_assumptions(spec) { Kind::Skill } else { Kind::Hard };
    let mut out = Vec::new();
    for (section, kind) in [(Section::EnvTrans, skill_kind), (Section::EnvTransHard, Kind::Hard)] {
        for (index, f) in spec.formulas(section).enumerate() {
            let print = |g: &Formula| mend_logic::print::formula_to_structured(g, &spec.vars);
            let text = match (&f.origin, f.formula.node()) {
                (Origin::Source { text, .. }, _) => text.clone(),
                // A relaxed assumption is its original or a disjunct that
                // spells a whole observed state (a kilobyte on a grid): the
                // original says what was assumed.
                (Origin::Generated(why), mend_logic::Node::Bin(mend_logic::BinOp::Or, original, _))
                    if why.starts_with(crate::relax::RELAXED_BY) =>
                {
                    format!("{} (relaxed)", print(original))
                }
                _ => print(&f.formula),
            };
            out.push(Assumption {
                id: AssumptionId { section, index },
                kind,
                line: f.line(),
                text,
                formula: f.formula.clone(),
            });
        }
    }
    out
}

/// Where one variable's values are read from in a triplet.
#[derive(Clone, Copy, Debug)]
enum Source {
    Input(usize),
    Output(usize),
}

/// What one observed step tells: the violated assumptions (the set I), the
/// strategy node it leads to (none: it leaves the strategy), and the hard
/// assumptions X' breaks on its own.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Observation {
    /// The step: the node's inputs and outputs and the observed inputs.
    pub triplet: Triplet,
    /// The scope the check used.
    pub scope: Scope,
    /// The set I, in spec order.
    pub violated: Vec<AssumptionId>,
    /// The strategy node the step leads to; `None`: it leaves the strategy.
    pub successor: Option<usize>,
    /// The hard assumptions X' violates by itself ([`Monitor::impossible`]).
    pub impossible: Vec<AssumptionId>,
    /// The rank of the node the step started from (the goal pursued).
    pub rank: usize,
}

/// The compiled monitor of one spec.
pub struct Monitor {
    vars: VarTable,
    inputs: Vec<VarId>,
    outputs: Vec<VarId>,
    layout: Layout,
    /// Where each variable's values come from, in variable order (the
    /// order of the packed state).
    sources: Vec<Source>,
    program: Program,
    assumptions: Vec<Assumption>,
    evals: Vec<Eval>,
    hard: Group,
    skill: Group,
    /// Hard assumptions over inputs at one time point only: invariants of a
    /// single input state.
    invariants: Vec<u32>,
    /// Controllable inputs, as a mask over the changed region.
    controllable_mask: Vec<u64>,
    controllable: Controllable,
    any_slow: bool,
}

/// Packed states of up to this many words (128 variables) live on the
/// stack.
const STACK_WORDS: usize = 8;

impl Monitor {
    /// Compiles a spec's environment safety assumptions, with the
    /// controllable inputs inferred ([`Controllable::infer`]).
    pub fn new(spec: &Spec) -> Self {
        Self::with_controllable(spec, Controllable::infer(spec))
    }

    /// Compiles a spec's environment safety assumptions, with the given
    /// controllable inputs (they decide the scope of a check).
    pub fn with_controllable(spec: &Spec, controllable: Controllable) -> Self {
        let layout = Layout::new(spec.vars.len());
        let assumptions = env_safety(spec);
        let mut program = Program::default();
        let mut evals = Vec::with_capacity(assumptions.len());
        let (mut hard, mut skill) = (Group::default(), Group::default());
        let mut invariants = Vec::new();
        let mut any_slow = false;
        for (i, a) in assumptions.iter().enumerate() {
            let i = i as u32;
            let lowered = if a.formula.has_int() { a.formula.lower(&spec.vars) } else { a.formula.clone() };
            let eval = match program.compile(&lowered, layout) {
                Some(root) => Eval::Fast(root),
                None => {
                    any_slow = true;
                    Eval::Slow(Compiled::new(&a.formula))
                }
            };
            let group = if a.kind == Kind::Hard { &mut hard } else { &mut skill };
            group.add(&eval, i);
            evals.push(eval);
            if a.kind == Kind::Hard && is_state_invariant(&a.formula, &spec.vars) {
                invariants.push(i);
            }
        }
        hard.finish();
        skill.finish();
        let mut controllable_mask = vec![0u64; layout.total_words()];
        for v in controllable.vars() {
            if (v.0 as usize) < spec.vars.len() {
                let (w, bit) = layout.position(Region::Changed, v.0);
                controllable_mask[w] |= 1 << bit;
            }
        }
        let inputs = spec.vars.of_kind(VarKind::Input);
        let outputs = spec.vars.of_kind(VarKind::Output);
        let pos = spec.vars.kind_positions();
        let sources = spec
            .vars
            .bools()
            .map(|(id, v)| match v.kind {
                VarKind::Input => Source::Input(pos[id.0 as usize]),
                VarKind::Output => Source::Output(pos[id.0 as usize]),
            })
            .collect();
        Monitor {
            vars: spec.vars.clone(),
            sources,
            inputs,
            outputs,
            layout,
            program,
            assumptions,
            evals,
            hard,
            skill,
            invariants,
            controllable_mask,
            controllable,
            any_slow,
        }
    }

    /// The spec's variables.
    pub fn vars(&self) -> &VarTable {
        &self.vars
    }

    /// The controllable inputs the monitor was compiled with.
    pub fn controllable(&self) -> &Controllable {
        &self.controllable
    }

    /// Every monitored assumption, in spec order.
    pub fn assumptions(&self) -> &[Assumption] {
        &self.assumptions
    }

    /// The assumption with this id, if the spec has one.
    pub fn assumption(&self, id: AssumptionId) -> Option<&Assumption> {
        self.assumptions.binary_search_by_key(&id, |a| a.id).ok().map(|i| &self.assumptions[i])
    }

    /// [`Scope::HardOnly`] when no controllable input changed from X to X'.
    pub fn scope_for(&self, t: &Triplet) -> Scope {
        let changed = self
            .inputs
            .iter()
            .enumerate()
            .any(|(i, v)| self.controllable.contains(*v) && t.x.get(i) != t.x_next.get(i));
        if changed {
            Scope::Full
        } else {
            Scope::HardOnly
        }
    }

    /// The set I of Formula 1: the assumptions the triplet violates, in spec
    /// order, under the scope the triplet implies ([`Monitor::scope_for`]).
    pub fn check(&self, t: &Triplet) -> Result<Vec<AssumptionId>, MonitorError> {
        let mut out = Vec::new();
        self.check_into(t, None, &mut out)?;
        Ok(out)
    }

    /// [`Monitor::check`] under a scope the caller chooses.
    pub fn check_scope(&self, t: &Triplet, scope: Scope) -> Result<Vec<AssumptionId>, MonitorError> {
        let mut out = Vec::new();
        self.check_into(t, Some(scope), &mut out)?;
        Ok(out)
    }

    /// The allocation-free check: clears `out` and fills it with I. `None`
    /// picks the scope from the triplet. Returns the scope used.
    pub fn check_into(
        &self,
        t: &Triplet,
        scope: Option<Scope>,
        out: &mut Vec<AssumptionId>,
    ) -> Result<Scope, MonitorError> {
        t.check_shape_fast(self.inputs.len(), self.outputs.len())?;
        out.clear();
        let n = self.layout.total_words();
        let mut stack = [0u64; STACK_WORDS];
        let mut heap = Vec::new();
        let s: &mut [u64] = if n <= STACK_WORDS {
            &mut stack[..n]
        } else {
            heap.resize(n, 0);
            &mut heap
        };
        self.pack(&t.x, &t.y, &t.x_next, s);
        let scope = scope.unwrap_or_else(|| {
            let changed = s.iter().zip(&self.controllable_mask).any(|(w, m)| w & m != 0);
            if changed {
                Scope::Full
            } else {
                Scope::HardOnly
            }
        });
        let assignment = if self.any_slow { Some(self.assignment(&t.x, &t.y, &t.x_next)) } else { None };
        self.run_group(&self.hard, s, assignment.as_ref(), out);
        if scope == Scope::Full {
            self.run_group(&self.skill, s, assignment.as_ref(), out);
        }
        if out.len() > 1 {
            out.sort_unstable();
        }
        Ok(scope)
    }

    /// The hard assumptions that X' violates by itself: invariants of one
    /// input state (an object in two places, two objects in the end
    /// effector, ...), whatever X and Y were. Such an X' is one the
    /// abstraction calls impossible, which hints at a sensing or grounding
    /// fault rather than a surprising environment.
    pub fn impossible(&self, x_next: &[bool]) -> Result<Vec<AssumptionId>, MonitorError> {
        let t = Triplet { x: x_next.to_vec(), y: vec![false; self.outputs.len()], x_next: x_next.to_vec() };
        t.check_shape_fast(self.inputs.len(), self.outputs.len())?;
        let mut s = vec![0u64; self.layout.total_words()];
        self.pack(&t.x, &t.y, &t.x_next, &mut s);
        let assignment = if self.any_slow { Some(self.assignment(&t.x, &t.y, &t.x_next)) } else { None };
        Ok(self
            .invariants
            .iter()
            .filter(|&&i| !self.holds(i, &s, assignment.as_ref()))
            .map(|&i| self.assumptions[i as usize].id)
            .collect())
    }

    /// Everything one step at a strategy node tells (see [`Observation`]).
    /// `scope: None` picks it from the triplet.
    pub fn observe(
        &self,
        tracker: &StrategyTracker<'_>,
        node: usize,
        x_next: &[bool],
        scope: Option<Scope>,
    ) -> Result<Observation, MonitorError> {
        let triplet = tracker.triplet(node, x_next)?;
        let mut violated = Vec::new();
        let scope = self.check_into(&triplet, scope, &mut violated)?;
        Ok(Observation {
            successor: tracker.successor(node, x_next)?,
            impossible: self.impossible(x_next)?,
            rank: tracker.rank(node)?,
            triplet,
            scope,
            violated,
        })
    }

    fn run_group(&self, g: &Group, s: &[u64], a: Option<&Assignment>, out: &mut Vec<AssumptionId>) {
        g.violations(s, &self.program, |i| self.holds(i, s, a), |i| out.push(self.assumptions[i as usize].id));
    }

    fn holds(&self, i: u32, s: &[u64], a: Option<&Assignment>) -> bool {
        match &self.evals[i as usize] {
            Eval::Fast(root) => self.program.eval_root(*root, s),
            // `any_slow` guarantees the assignment is there; without it the
            // formula cannot be evaluated, and "holds" keeps I free of
            // guesses.
            Eval::Slow(c) => a.is_none_or(|a| c.eval(&self.vars, a)),
        }
    }

    /// The triplet in the layout's order, sixteen variables per word,
    /// accumulated in a register (the shapes were checked by the caller).
    fn pack(&self, x: &[bool], y: &[bool], x_next: &[bool], s: &mut [u64]) {
        s.fill(0);
        for (w, chunk) in s.iter_mut().zip(self.sources.chunks(16)) {
            let mut acc = 0u64;
            for (j, src) in chunk.iter().enumerate() {
                let slot = match *src {
                    Source::Input(i) => u64::from(x[i]) | u64::from(x_next[i]) << 1,
                    Source::Output(i) => u64::from(y[i]),
                };
                acc |= slot << (4 * j);
            }
            *w = acc;
        }
        Layout::fill_changed(s);
    }

    fn assignment(&self, x: &[bool], y: &[bool], x_next: &[bool]) -> Assignment {
        let mut a = Assignment::new(self.vars.len());
        for (i, &v) in self.inputs.iter().enumerate() {
            a.set_var(v, 0, x[i]);
            a.set_var(v, 1, x_next[i]);
        }
        for (i, &v) in self.outputs.iter().enumerate() {
            a.set_var(v, 0, y[i]);
        }
        a
    }
}

/// A formula over inputs at a single time point (all unprimed or all
/// primed): a property of one input state.
fn is_state_invariant(f: &Formula, vars: &VarTable) -> bool {
    let lits = f.lits(vars);
    !lits.is_empty()
        && lits.iter().all(|l| vars.kind(l.var) == VarKind::Input)
        && lits.iter().all(|l| l.primes == lits[0].primes)
}

impl Triplet {
    #[inline]
    fn check_shape_fast(&self, ni: usize, no: usize) -> Result<(), TripletError> {
        if self.x.len() != ni {
            return Err(TripletError::Length { what: "inputs in x", got: self.x.len(), expected: ni });
        }
        if self.y.len() != no {
            return Err(TripletError::Length { what: "outputs in y", got: self.y.len(), expected: no });
        }
        if self.x_next.len() != ni {
            return Err(TripletError::Length { what: "inputs in x_next", got: self.x_next.len(), expected: ni });
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests;
