//! How an explanation is found: the environment's regions, the cause in
//! order of precedence, and the valuations shown.

use super::{Cause, Explanation, FormulaRef, GoalRef, Valuation, EXAMPLES};
use crate::counter::EnvSolution;
use crate::encode::Encoding;
use crate::{Semantics, SynthError};
use mend_bdd::BddManager;
use mend_logic::{Section, Spec, Symbol, VarId, VarKind};
use std::collections::HashMap;

/// Renders BDD values (by encoding position) as spec-level valuations.
struct Renderer {
    /// For each declaration: name, kind, encoding positions of its bits (LSB
    /// first), and the integer offset (`None` for a Boolean).
    decls: Vec<(String, VarKind, Vec<usize>, Option<u64>)>,
}

impl Renderer {
    fn new<M: BddManager>(spec: &Spec, enc: &Encoding<M>) -> Renderer {
        let pos: HashMap<VarId, usize> = enc.order.iter().enumerate().map(|(k, v)| (*v, k)).collect();
        let mut decls = Vec::new();
        let matches = enc
            .order
            .iter()
            .enumerate()
            .all(|(k, v)| (v.0 as usize) < spec.vars.len() && spec.vars.name(*v) == enc.names[k].as_str());
        if matches {
            for d in spec.vars.declarations() {
                match d {
                    Symbol::Bool(id) => {
                        if let Some(&k) = pos.get(id) {
                            decls.push((spec.vars.name(*id).to_string(), spec.vars.kind(*id), vec![k], None));
                        }
                    }
                    Symbol::Int(iid) => {
                        let iv = spec.vars.int_var(*iid);
                        let bits: Option<Vec<usize>> = iv.bits.iter().map(|b| pos.get(b).copied()).collect();
                        if let Some(bits) = bits {
                            decls.push((iv.name.clone(), iv.kind, bits, Some(iv.min)));
                        }
                    }
                }
            }
        }
        if decls.is_empty() {
            for (k, name) in enc.names.iter().enumerate() {
                decls.push((name.clone(), enc.kinds[k], vec![k], None));
            }
        }
        Renderer { decls }
    }

    /// `values[k]`: the value of the variable at encoding position `k`, if
    /// known; declarations with unknown bits are left out.
    fn render(&self, values: &[Option<bool>]) -> Valuation {
        let mut v = Valuation { inputs: Vec::new(), outputs: Vec::new() };
        for (name, kind, bits, offset) in &self.decls {
            let mut x = 0u64;
            let mut known = true;
            for (b, k) in bits.iter().enumerate() {
                match values.get(*k).copied().flatten() {
                    Some(true) => x |= 1 << b,
                    Some(false) => {}
                    None => known = false,
                }
            }
            if !known {
                continue;
            }
            let x = x + offset.unwrap_or(0);
            match kind {
                VarKind::Input => v.inputs.push((name.clone(), x)),
                VarKind::Output => v.outputs.push((name.clone(), x)),
            }
        }
        v
    }
}

impl<M: BddManager> Encoding<M> {
    /// Valuations of `vars` (slots) in `f`, valid codes only.
    fn count_over(&self, f: &M::Bdd, vars: usize) -> Result<f64, SynthError> {
        let total = self.mgr.num_vars();
        let f = self.mgr.and(f, &self.valid)?;
        Ok(self.mgr.sat_count(&f, total) / 2f64.powi(total as i32 - vars as i32))
    }

    /// Up to `k` smallest cubes of `f` over `vars`, as values by position.
    fn examples(&self, f: &M::Bdd, vars: &[u32], k: usize) -> Result<Vec<Vec<Option<bool>>>, SynthError> {
        let m = &self.mgr;
        let mut rest = m.and(f, &self.valid)?;
        let mut out = Vec::new();
        while out.len() < k && !m.is_false(&rest) {
            let values = self.slot_values(&m.pick_min_cube(&rest, vars)?, vars)?;
            let literals: Vec<(u32, bool)> = vars.iter().copied().zip(values.iter().copied()).collect();
            rest = m.and(&rest, &m.not(&m.cube(&literals)?)?)?;
            out.push(self.decode(vars, &values));
        }
        Ok(out)
    }

    /// The values of a cube over some copies (`vars`, pre or post, by
    /// slot) by spec position; missing variables `None`.
    fn by_position(&self, cube: &M::Bdd, vars: &[u32]) -> Result<Vec<Option<bool>>, SynthError> {
        let values = self.slot_values(cube, vars)?;
        Ok(self.decode(vars, &values))
    }
}

/// Why `spec` (encoded as `enc`) is unrealizable under `semantics`; `None`
/// when it is realizable.
///
/// The cause is, in this order of precedence: the initial condition (some
/// admissible initial input has no initial output at all), safety (the
/// environment can force a deadlock, whatever the liveness goals), or
/// liveness (the first system goal the environment can block on its own,
/// or, if every goal can be reached on its own, the goal Slugs'
/// counterstrategy starts by blocking).
pub fn explain_unrealizability<M: BddManager>(
    spec: &Spec,
    enc: &Encoding<M>,
    semantics: Semantics,
) -> Result<Option<Explanation>, SynthError> {
    // The layers are only needed to name the goal when no goal is blocked
    // on its own.
    let sol = enc.env_fixpoint(&enc.sys_goals, enc.sys_goals.len() > 1)?;
    if !enc.env_wins_initially(&sol.winning, semantics)? {
        return Ok(None);
    }
    let explainer = Explainer { spec, enc, render: Renderer::new(spec, enc), semantics };
    let mut explanation = explainer.losing_region(&sol.winning)?;
    if let Some(cause) = explainer.initial_condition_cause()? {
        explanation.cause = cause;
        explanation.starts.clear();
    } else if !explainer.safety_cause(&mut explanation)? {
        explainer.liveness_cause(&sol, &mut explanation)?;
    }
    Ok(Some(explanation))
}

/// What every step of an explanation reads.
struct Explainer<'a, M: BddManager> {
    spec: &'a Spec,
    enc: &'a Encoding<M>,
    render: Renderer,
    semantics: Semantics,
}

impl<M: BddManager> Explainer<'_, M> {
    /// The explanation's counts and example starts for the environment's
    /// region `env_winning`, with a placeholder cause.
    fn losing_region(&self, env_winning: &M::Bdd) -> Result<Explanation, SynthError> {
        let enc = self.enc;
        let m = &enc.mgr;
        let init = m.and(&enc.init_env, &enc.init_sys)?;
        let placeholder =
            Cause::Liveness { goal: goal_ref(self.spec, 0), alone: true, others: vec![], env_assumptions: 0 };
        let mut explanation = Explanation {
            semantics: self.semantics,
            cause: placeholder,
            starts: Vec::new(),
            losing_starts: 0.0,
            admissible_starts: enc.count_over(&init, enc.num_slots())?,
            any_winning_start: !m.is_false(&m.and(&init, &m.not(env_winning)?)?),
        };
        self.show_starts(&mut explanation, env_winning)?;
        Ok(explanation)
    }

    /// Sets the explanation's losing starts to those of the region
    /// `env_winning`.
    fn show_starts(&self, explanation: &mut Explanation, env_winning: &M::Bdd) -> Result<(), SynthError> {
        let enc = self.enc;
        let start_set = enc.losing_starts(env_winning, self.semantics)?;
        explanation.losing_starts = enc.count_over(&start_set, enc.num_slots())?;
        explanation.starts =
            enc.examples(&start_set, &enc.pre_vars, EXAMPLES)?.iter().map(|v| self.render.render(v)).collect();
        Ok(())
    }

    /// The initial condition: inputs without any allowed initial output
    /// (standard semantics only).
    fn initial_condition_cause(&self) -> Result<Option<Cause>, SynthError> {
        let enc = self.enc;
        let m = &enc.mgr;
        if self.semantics != Semantics::Standard {
            return Ok(None);
        }
        let no_output = m.and(&enc.init_env, &m.not(&m.exists(&enc.init_sys, &enc.pre_out)?)?)?;
        if m.is_false(&no_output) {
            return Ok(None);
        }
        let pre_in_vars = enc.kind_vars(&enc.pre_vars, VarKind::Input);
        let inputs = enc.examples(&no_output, &pre_in_vars, EXAMPLES)?.iter().map(|v| self.render.render(v)).collect();
        Ok(Some(Cause::InitialCondition { inputs, count: enc.count_over(&no_output, pre_in_vars.len())? }))
    }

    /// Safety: whether the environment can force a deadlock from the
    /// start; if so, the explanation says how.
    fn safety_cause(&self, explanation: &mut Explanation) -> Result<bool, SynthError> {
        let enc = self.enc;
        let layers = enc.deadlock_layers()?;
        let Some(attractor) = layers.last() else { return Ok(false) };
        if !enc.env_wins_initially(attractor, self.semantics)? {
            return Ok(false);
        }
        self.show_starts(explanation, attractor)?;
        let start_set = enc.losing_starts(attractor, self.semantics)?;
        let post_in_vars = enc.kind_vars(&enc.post_vars, VarKind::Input);
        let post_out_vars = enc.kind_vars(&enc.post_vars, VarKind::Output);
        let (trace, deadlock, at) = deadlock_trace(enc, &layers, &start_set, &post_in_vars, &post_out_vars)?;
        explanation.cause = Cause::Safety {
            trace: trace.iter().map(|v| self.render.render(v)).collect(),
            deadlock_inputs: self.render.render(&deadlock),
            conflict: conflict(self.spec, enc, &at)?,
        };
        Ok(true)
    }

    /// Liveness: the first goal the environment can block on its own, or
    /// the one its counterstrategy blocks first.
    fn liveness_cause(&self, sol: &EnvSolution<M::Bdd>, explanation: &mut Explanation) -> Result<(), SynthError> {
        let enc = self.enc;
        let m = &enc.mgr;
        let blocked = self.goals_blocked_alone()?;
        let (goal, alone) = if let Some(&j) = blocked.first() {
            let region = if enc.sys_goals.len() == 1 {
                sol.winning.clone()
            } else {
                enc.env_fixpoint(std::slice::from_ref(&enc.sys_goals[j]), false)?.winning
            };
            self.show_starts(explanation, &region)?;
            (j, true)
        } else {
            // Every goal is reachable on its own: report the goal the
            // counterstrategy starts by blocking from the first losing start.
            let strategies = enc.counter_layers(sol)?;
            let losing = enc.losing_starts(&sol.winning, self.semantics)?;
            let first = m.pick_min_cube(&losing, &enc.pre_vars)?;
            (enc.first_blocked_goal(&strategies, &first)?, false)
        };
        let others = blocked.iter().skip(1).map(|j| goal_ref(self.spec, *j)).collect();
        let env_assumptions = self.spec.count(Section::EnvLiveness);
        explanation.cause = Cause::Liveness { goal: goal_ref(self.spec, goal), alone, others, env_assumptions };
        Ok(())
    }

    /// The system goals the environment can block on their own.
    fn goals_blocked_alone(&self) -> Result<Vec<usize>, SynthError> {
        let enc = self.enc;
        if enc.sys_goals.len() == 1 {
            return Ok(vec![0]);
        }
        let mut blocked = Vec::new();
        for (j, g) in enc.sys_goals.iter().enumerate() {
            let alone = enc.env_fixpoint(std::slice::from_ref(g), false)?;
            if enc.env_wins_initially(&alone.winning, self.semantics)? {
                blocked.push(j);
            }
        }
        Ok(blocked)
    }
}

fn goal_ref(spec: &Spec, j: usize) -> GoalRef {
    match spec.formulas(Section::SysLiveness).nth(j) {
        Some(f) => FormulaRef::new(spec, Section::SysLiveness, j, f),
        None => FormulaRef { section: Section::SysLiveness, index: j, line: None, text: "TRUE".into() },
    }
}

/// A minimal set of `[SYS_TRANS]` formulas (hard ones included) that leave
/// the system no move at `at` (a state and next inputs): formulas are
/// dropped one by one, in order, while the rest still conflict.
fn conflict<M: BddManager>(spec: &Spec, enc: &Encoding<M>, at: &M::Bdd) -> Result<Vec<FormulaRef>, SynthError> {
    let m = &enc.mgr;
    let lowered = spec.lowered();
    let view = lowered.slugs_view(Section::SysTrans);
    let original = spec.slugs_view(Section::SysTrans);
    if view.len() != original.len() {
        return Ok(Vec::new());
    }
    let mut memo = mend_logic::NodeMap::default();
    let mut parts = Vec::with_capacity(view.len());
    for f in &view {
        parts.push(m.and(at, &enc.formula(&f.formula, &mut memo)?)?);
    }
    let mut keep: Vec<usize> = (0..parts.len()).collect();
    let mut k = 0;
    while k < keep.len() {
        let mut acc = at.clone();
        for (pos, idx) in keep.iter().enumerate() {
            if pos != k {
                acc = m.and(&acc, &parts[*idx])?;
            }
        }
        if m.is_false(&acc) {
            keep.remove(k);
        } else {
            k += 1;
        }
    }
    Ok(keep.into_iter().map(|i| FormulaRef::new(spec, Section::SysTrans, i, original[i])).collect())
}

/// A play the environment forces into a deadlock from the smallest state of
/// `starts`, the system answering with its smallest legal outputs: the
/// states visited, the next inputs that leave the system stuck, and the last
/// state with those inputs (a cube over x, y, x').
type Trace<B> = (Vec<Vec<Option<bool>>>, Vec<Option<bool>>, B);

fn deadlock_trace<M: BddManager>(
    enc: &Encoding<M>,
    layers: &[M::Bdd],
    starts: &M::Bdd,
    post_in_vars: &[u32],
    post_out_vars: &[u32],
) -> Result<Trace<M::Bdd>, SynthError> {
    let m = &enc.mgr;
    let safety_sys = enc.safety_sys()?;
    let mut state = m.pick_min_cube(starts, &enc.pre_vars)?;
    let mut trace = Vec::new();
    let mut guard = 0;
    loop {
        trace.push(enc.by_position(&state, &enc.pre_vars)?);
        let mut k = None;
        for (at, layer) in layers.iter().enumerate() {
            if !m.is_false(&m.and(layer, &state)?) {
                k = Some(at);
                break;
            }
        }
        let Some(k) = k else {
            return Err(SynthError::Internal("deadlock trace left the attractor".into()));
        };
        let here = enc.env.and(m, &state)?;
        if k == 0 {
            let stuck = m.forall(&m.not(&safety_sys)?, &enc.post_out)?;
            let pick = m.pick_min_cube(&m.and(&here, &stuck)?, post_in_vars)?;
            let inputs = enc.by_position(&pick, post_in_vars)?;
            return Ok((trace, inputs, pick));
        }
        let below = enc.swap(&layers[k - 1])?;
        let forced = m.and(&here, &m.imp_forall(&safety_sys, &below, &enc.post_out)?)?;
        let input = m.pick_min_cube(&forced, post_in_vars)?;
        let step = m.pick_min_cube(&m.and(&input, &safety_sys)?, post_out_vars)?;
        state = enc.swap(&m.exists(&step, &enc.pre)?)?;
        guard += 1;
        if guard > layers.len() {
            return Err(SynthError::Internal("deadlock trace did not terminate".into()));
        }
    }
}
