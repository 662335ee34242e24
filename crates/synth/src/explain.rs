//! Plain-words explanations of unrealizability: which system goal the
//! environment can keep the system from, from which initial states, and the
//! formulas in the way.

use crate::encode::Encoding;
use crate::{Semantics, SynthError};
use mend_bdd::BddManager;
use mend_logic::print::formula_to_structured;
use mend_logic::{Origin, Section, Spec, Symbol, VarId, VarKind};
use std::collections::HashMap;
use std::fmt::{self, Write};

/// A valuation of the unprimed variables, integers shown as numbers.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Valuation {
    pub inputs: Vec<(String, u64)>,
    pub outputs: Vec<(String, u64)>,
}

impl Valuation {
    /// `a=1, b=0, x=0`: inputs, then outputs.
    pub fn assignments(&self) -> String {
        self.inputs.iter().chain(&self.outputs).map(|(n, x)| format!("{n}={x}")).collect::<Vec<_>>().join(", ")
    }
}

impl fmt::Display for Valuation {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let list = |v: &[(String, u64)]| v.iter().map(|(n, x)| format!("{n}={x}")).collect::<Vec<_>>().join(", ");
        match (self.inputs.is_empty(), self.outputs.is_empty()) {
            (false, false) => write!(f, "inputs {}; outputs {}", list(&self.inputs), list(&self.outputs)),
            (false, true) => write!(f, "inputs {}", list(&self.inputs)),
            (true, false) => write!(f, "outputs {}", list(&self.outputs)),
            (true, true) => f.write_str("no variables"),
        }
    }
}

/// A formula of the spec, as written.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct FormulaRef {
    /// The section it is in (as Slugs sees it: hard transition sections
    /// count as `[ENV_TRANS]` / `[SYS_TRANS]`).
    pub section: Section,
    /// Position in the section.
    pub index: usize,
    /// 1-based source line, when it was read from a file.
    pub line: Option<u32>,
    /// Its source text (or the formula, when it has none).
    pub text: String,
}

impl FormulaRef {
    fn new(spec: &Spec, section: Section, index: usize, f: &mend_logic::SpecFormula) -> FormulaRef {
        let (line, text) = match &f.origin {
            Origin::Source { line, text } => (Some(*line), text.trim().to_string()),
            // Range limits of integers and generated formulas: the formula.
            _ => (None, formula_to_structured(&f.formula, &spec.vars)),
        };
        FormulaRef { section, index, line, text }
    }
}

impl fmt::Display for FormulaRef {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.line {
            Some(l) => write!(f, "line {l} (`{}`)", self.text),
            None => write!(f, "{} formula {} (`{}`)", self.section, self.index + 1, self.text),
        }
    }
}

/// A system liveness guarantee.
pub type GoalRef = FormulaRef;

/// What makes a spec unrealizable.
#[derive(Clone, Debug, PartialEq)]
pub enum Cause {
    /// For some initial input allowed by `[ENV_INIT]` no output values
    /// satisfy `[SYS_INIT]` (standard semantics).
    InitialCondition {
        /// A few such inputs.
        inputs: Vec<Valuation>,
        /// How many there are.
        count: f64,
    },
    /// The environment can force the system into a state where some legal
    /// next input leaves it no move allowed by `[SYS_TRANS]`.
    Safety {
        /// A play the environment forces from the first start shown: the
        /// states visited, the last one being where the deadlock happens.
        trace: Vec<Valuation>,
        /// The next inputs that leave the system stuck after the last state.
        deadlock_inputs: Valuation,
        /// A smallest set of `[SYS_TRANS]` formulas that together leave the
        /// system no move there (no formula can be dropped from it).
        conflict: Vec<FormulaRef>,
    },
    /// The system can stay safe, but the environment can keep it from a
    /// liveness goal forever while meeting its own assumptions.
    Liveness {
        /// The goal the environment blocks.
        goal: GoalRef,
        /// Whether this goal cannot be reached even on its own (the other
        /// goals dropped); if not, the goals cannot all be met together.
        alone: bool,
        /// Other goals that cannot be reached on their own either.
        others: Vec<GoalRef>,
        /// Number of environment liveness assumptions written in the spec.
        env_assumptions: usize,
    },
}

/// Why a spec is unrealizable, for robotics users. `Display` gives a short
/// paragraph.
#[derive(Clone, Debug, PartialEq)]
pub struct Explanation {
    pub semantics: Semantics,
    pub cause: Cause,
    /// A few of the losing initial states (for the initial-condition cause:
    /// empty).
    pub starts: Vec<Valuation>,
    /// Number of losing initial states.
    pub losing_starts: f64,
    /// Number of initial states allowed by both initial conditions.
    pub admissible_starts: f64,
    /// Whether any admissible initial state is winning for the system.
    pub any_winning_start: bool,
}

/// How many examples an explanation shows.
const EXAMPLES: usize = 3;

fn count_text(x: f64) -> String {
    if x < 9.0e15 {
        format!("{}", x as u64)
    } else {
        format!("{x:.3e}")
    }
}

fn plural(x: f64, one: &str, many: &str) -> String {
    format!("{} {}", count_text(x), if x == 1.0 { one } else { many })
}

impl Explanation {
    /// "all 4 initial states allowed by ...", "3 of the 8 ...", with examples.
    fn starts_phrase(&self) -> String {
        let mut out = if self.losing_starts == self.admissible_starts {
            if self.admissible_starts == 1.0 {
                "the only initial state allowed by [ENV_INIT] and [SYS_INIT]".to_string()
            } else if self.admissible_starts == 2.0 {
                "both initial states allowed by [ENV_INIT] and [SYS_INIT]".to_string()
            } else {
                format!(
                    "all {} initial states allowed by [ENV_INIT] and [SYS_INIT]",
                    count_text(self.admissible_starts)
                )
            }
        } else {
            format!(
                "{} of the {} allowed by [ENV_INIT] and [SYS_INIT]",
                count_text(self.losing_starts),
                plural(self.admissible_starts, "initial state", "initial states")
            )
        };
        out.push_str(if self.losing_starts == 1.0 { ": " } else { ", e.g. " });
        out.push_str(&examples_text(&self.starts, self.losing_starts));
        out
    }
}

fn examples_text(list: &[Valuation], total: f64) -> String {
    if list.len() == 1 && total == 1.0 {
        return list[0].to_string();
    }
    let mut out = list.iter().map(|v| format!("({v})")).collect::<Vec<_>>().join(", ");
    if total > list.len() as f64 {
        let _ = write!(out, " and {} more", count_text(total - list.len() as f64));
    }
    out
}

impl fmt::Display for Explanation {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let robotics = if self.semantics == Semantics::Robotics {
            " under the robotics semantics (every allowed initial state must be winning)"
        } else {
            ""
        };
        // Under the standard semantics the environment picks the initial
        // inputs and the system the outputs.
        let inputs_note = if self.semantics == Semantics::Standard && self.losing_starts < self.admissible_starts {
            " There the environment chooses the initial inputs, and no initial output allowed with them saves the \
             system."
        } else {
            ""
        };
        match &self.cause {
            Cause::InitialCondition { inputs, count } => {
                write!(
                    f,
                    "The specification is unrealizable because of its initial condition: for {} allowed by \
                     [ENV_INIT], {}, no output values satisfy [SYS_INIT].",
                    plural(*count, "initial input", "initial inputs"),
                    examples_text(inputs, *count)
                )?;
                if self.admissible_starts == 0.0 {
                    f.write_str(" No initial state satisfies both [ENV_INIT] and [SYS_INIT].")?;
                }
            }
            Cause::Safety { trace, deadlock_inputs, conflict } => {
                write!(
                    f,
                    "The specification is unrealizable{robotics} because of a safety problem: the environment can \
                     force a deadlock, a state where one of its legal moves leaves the system no move allowed by \
                     [SYS_TRANS], whatever the system does (so the liveness goals do not matter). It can do so from \
                     {}.{inputs_note}",
                    self.starts_phrase()
                )?;
                if let (Some(last), false) = (trace.last(), deadlock_inputs.inputs.is_empty()) {
                    let sets = deadlock_inputs.assignments();
                    match trace.len() - 1 {
                        0 => write!(f, " For instance, at ({last}) it can set {sets} next")?,
                        k => write!(
                            f,
                            " For instance, from the first one it reaches ({last}) in {}; there it sets {sets} next",
                            plural(k as f64, "step", "steps")
                        )?,
                    }
                    match conflict.len() {
                        0 => f.write_str(", and no output satisfies [SYS_TRANS].")?,
                        1 => write!(f, ", and then {} allows no output at all.", conflict[0])?,
                        _ => {
                            let list = conflict.iter().map(|c| c.to_string()).collect::<Vec<_>>();
                            let (last, rest) = list.split_last().expect("two or more");
                            write!(f, ", and then no output satisfies {} and {last} together.", rest.join(", "))?
                        }
                    }
                }
            }
            Cause::Liveness { goal, alone, others, env_assumptions } => {
                let keeping = if *env_assumptions == 0 {
                    "without violating its safety assumptions (it has no liveness assumptions)".to_string()
                } else {
                    format!(
                        "while satisfying its safety assumptions and its {}",
                        plural(*env_assumptions as f64, "liveness assumption", "liveness assumptions")
                    )
                };
                if *alone {
                    write!(
                        f,
                        "The specification is unrealizable{robotics}: the system cannot be sure to reach its goal on {goal}. This \
                         is a liveness problem, not a safety one: the system can always avoid getting stuck, but the \
                         environment can keep it from this goal forever, {keeping}."
                    )?;
                } else {
                    write!(
                        f,
                        "The specification is unrealizable{robotics}: the system cannot reach all its goals again and \
                         again, although it can reach each one on its own. This is a liveness problem, not a safety \
                         one: the system can always avoid getting stuck, but the environment can keep it from the goal on {goal} \
                         whenever it pursues the others, {keeping}."
                    )?;
                }
                if !others.is_empty() {
                    let list = others.iter().map(|g| g.to_string()).collect::<Vec<_>>().join("; ");
                    write!(f, " The same holds for the goals on {list}.")?;
                }
                write!(f, " This happens from {}.{inputs_note}", self.starts_phrase())?;
            }
        }
        if !self.any_winning_start && self.admissible_starts > 0.0 && self.losing_starts < self.admissible_starts {
            f.write_str(" No initial state allowed by [ENV_INIT] and [SYS_INIT] is winning for the system.")?;
        }
        Ok(())
    }
}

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
    fn count_over(&self, f: &M::Bdd, vars: usize) -> f64 {
        let total = self.mgr.num_vars();
        self.mgr.sat_count(f, total) / 2f64.powi(total as i32 - vars as i32)
    }

    /// Up to `k` smallest cubes of `f` over `vars`, as values by position.
    fn examples(&self, f: &M::Bdd, vars: &[u32], k: usize) -> Result<Vec<Vec<Option<bool>>>, SynthError> {
        let m = &self.mgr;
        let mut rest = f.clone();
        let mut out = Vec::new();
        while out.len() < k && !m.is_false(&rest) {
            let values = self.counter_values(&m.pick_min_cube(&rest, vars)?, vars)?;
            let literals: Vec<(u32, bool)> = vars.iter().copied().zip(values.iter().copied()).collect();
            rest = m.and(&rest, &m.not(&m.cube(&literals)?)?)?;
            out.push(self.by_position_values(vars, &values));
        }
        Ok(out)
    }

    /// The values of a cube over some copies (`vars`, pre or post, in
    /// declaration order) by encoding position; missing variables `None`.
    fn by_position(&self, cube: &M::Bdd, vars: &[u32]) -> Result<Vec<Option<bool>>, SynthError> {
        let values = self.counter_values(cube, vars)?;
        Ok(self.by_position_values(vars, &values))
    }

    fn by_position_values(&self, vars: &[u32], values: &[bool]) -> Vec<Option<bool>> {
        let mut out = vec![None; self.num_vars()];
        for (v, b) in vars.iter().zip(values) {
            out[(*v / crate::encode::COPIES) as usize] = Some(*b);
        }
        out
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
    let m = &enc.mgr;
    let render = Renderer::new(spec, enc);
    let pre_in_vars = enc.kind_vars(&enc.pre_vars, VarKind::Input);
    let post_in_vars = enc.kind_vars(&enc.post_vars, VarKind::Input);
    let post_out_vars = enc.kind_vars(&enc.post_vars, VarKind::Output);
    let n_in = pre_in_vars.len();
    let n = enc.num_vars();

    // The layers are only needed to name the goal when no goal is blocked
    // on its own.
    let sol = enc.env_fixpoint(&enc.sys_goals, enc.sys_goals.len() > 1)?;
    if !enc.env_wins_initially(&sol.winning, semantics)? {
        return Ok(None);
    }
    let init = m.and(&enc.init_env, &enc.init_sys)?;
    let admissible_starts = enc.count_over(&init, n);
    let any_winning_start = !m.is_false(&m.and(&init, &m.not(&sol.winning)?)?);
    let losing = enc.losing_starts(&sol.winning, semantics)?;
    let losing_starts = enc.count_over(&losing, n);
    let starts: Vec<Valuation> =
        enc.examples(&losing, &enc.pre_vars, EXAMPLES)?.iter().map(|v| render.render(v)).collect();
    let placeholder = Cause::Liveness { goal: goal_ref(spec, 0), alone: true, others: vec![], env_assumptions: 0 };
    let mut explanation =
        Explanation { semantics, cause: placeholder, starts, losing_starts, admissible_starts, any_winning_start };

    // The initial condition: inputs without any allowed initial output.
    if semantics == Semantics::Standard {
        let no_output = m.and(&enc.init_env, &m.not(&m.exists(&enc.init_sys, &enc.pre_out)?)?)?;
        if !m.is_false(&no_output) {
            let inputs = enc.examples(&no_output, &pre_in_vars, EXAMPLES)?.iter().map(|v| render.render(v)).collect();
            explanation.cause = Cause::InitialCondition { inputs, count: enc.count_over(&no_output, n_in) };
            explanation.starts.clear();
            return Ok(Some(explanation));
        }
    }

    // Safety: the environment can force a deadlock.
    let layers = enc.deadlock_layers()?;
    if let Some(attractor) = layers.last() {
        if enc.env_wins_initially(attractor, semantics)? {
            let start_set = enc.losing_starts(attractor, semantics)?;
            explanation.losing_starts = enc.count_over(&start_set, n);
            explanation.starts =
                enc.examples(&start_set, &enc.pre_vars, EXAMPLES)?.iter().map(|v| render.render(v)).collect();
            let (trace, deadlock, at) = deadlock_trace(enc, &layers, &start_set, &post_in_vars, &post_out_vars)?;
            explanation.cause = Cause::Safety {
                trace: trace.iter().map(|v| render.render(v)).collect(),
                deadlock_inputs: render.render(&deadlock),
                conflict: conflict(spec, enc, &at)?,
            };
            return Ok(Some(explanation));
        }
    }

    // Liveness: which goals the environment can block on their own.
    let mut blocked = Vec::new();
    if enc.sys_goals.len() == 1 {
        blocked.push(0);
    } else {
        for (j, g) in enc.sys_goals.iter().enumerate() {
            let alone = enc.env_fixpoint(std::slice::from_ref(g), false)?;
            if enc.env_wins_initially(&alone.winning, semantics)? {
                blocked.push(j);
            }
        }
    }
    let env_assumptions = spec.count(Section::EnvLiveness);
    let (goal, alone) = if let Some(&j) = blocked.first() {
        let region = if enc.sys_goals.len() == 1 {
            sol.winning.clone()
        } else {
            enc.env_fixpoint(std::slice::from_ref(&enc.sys_goals[j]), false)?.winning
        };
        let start_set = enc.losing_starts(&region, semantics)?;
        explanation.losing_starts = enc.count_over(&start_set, n);
        explanation.starts =
            enc.examples(&start_set, &enc.pre_vars, EXAMPLES)?.iter().map(|v| render.render(v)).collect();
        (j, true)
    } else {
        // Every goal is reachable on its own: report the goal the
        // counterstrategy starts by blocking from the first losing start.
        let strategies = enc.counter_layers(&sol)?;
        let first = m.pick_min_cube(&losing, &enc.pre_vars)?;
        let mut j0 = 0;
        for (j, s) in strategies.first().into_iter().flatten().enumerate() {
            if !m.is_false(&m.and(&first, s)?) {
                j0 = j;
                break;
            }
        }
        (j0, false)
    };
    let others = blocked.iter().skip(1).map(|j| goal_ref(spec, *j)).collect();
    explanation.cause = Cause::Liveness { goal: goal_ref(spec, goal), alone, others, env_assumptions };
    Ok(Some(explanation))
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
    let mut memo = HashMap::new();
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
        let here = m.and(&state, &enc.safety_env)?;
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
