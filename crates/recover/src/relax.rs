//! Relaxation of violated assumptions (Formulas 2-4 of the paper).
//!
//! Every violated assumption `□ψ` becomes `□(ψ ∨ ψ_r)`, where `ψ_r` is the
//! observed step written as a conjunction of literals: over every input and
//! output for a hard assumption (Formula 2), over the controllable inputs
//! and the outputs for a skill assumption (Formula 3, since skills are
//! described over controllable inputs only). `[ENV_INIT]` becomes the
//! observed X' (Formula 4) and the system goals are rotated so that the goal
//! the strategy was pursuing comes first. The result is a new [`Spec`]; the
//! input is not touched.

use crate::monitor::{AssumptionId, Kind};
use crate::triplet::{has_skill_assumptions, Controllable, Triplet, TripletError};
use mend_logic::{Assignment, CmpOp, Entry, Formula, IntExpr, Origin, Section, Spec, Symbol, VarId, VarKind, VarTable};

/// How a relaxed formula's origin starts: the formula is then
/// `original | disjunct` (the monitor prints the original).
pub(crate) const RELAXED_BY: &str = "relaxed by Formula ";

/// How a relaxation reorders the goals.
#[derive(Clone, Debug, Default)]
pub struct RelaxOptions {
    /// The rank of the strategy node at the violation: the index of the
    /// system goal it was pursuing. `None` keeps the goal order.
    pub rank: Option<usize>,
}

/// One assumption that was relaxed.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Relaxed {
    /// The assumption.
    pub id: AssumptionId,
    /// Its kind, which decides the disjunct: the whole triplet (hard,
    /// Formula 2) or its controllable part (skill, Formula 3).
    pub kind: Kind,
    /// The observed step added as a disjunct (ψ_r).
    pub disjunct: Formula,
}

/// The relaxed spec and what was done to get it.
#[derive(Clone, Debug)]
pub struct Relaxation {
    /// The spec with the violated assumptions relaxed and the goals rotated.
    pub spec: Spec,
    /// The assumptions that got a disjunct, in the order of I.
    pub relaxed: Vec<Relaxed>,
    /// Assumptions in I that the triplet already satisfies, left as they
    /// were (a second disjunct would only repeat the first).
    pub unchanged: Vec<AssumptionId>,
    /// How far the system goals were rotated (0: not at all).
    pub rotation: usize,
}

/// Why a relaxation could not be made.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum RelaxError {
    /// The triplet does not fit the spec.
    #[error(transparent)]
    Triplet(#[from] TripletError),
    /// An assumption id names a section other than the environment safety.
    #[error("{} holds no environment safety assumptions: only [ENV_TRANS] and [ENV_TRANS_HARD] can be relaxed", .0.header())]
    NotEnvSafety(Section),
    /// An assumption id past its section's formulas.
    #[error("{} has no formula number {index} (it has {count})", section.header())]
    NoSuchFormula {
        /// The section.
        section: Section,
        /// The position asked for.
        index: usize,
        /// How many formulas the section has.
        count: usize,
    },
}

/// Relaxes the assumptions `violated` (the set I of the monitor) with the
/// triplet. `controllable` says which inputs the skill-assumption disjunct
/// (Formula 3) keeps.
pub fn relax(
    spec: &Spec,
    violated: &[AssumptionId],
    triplet: &Triplet,
    controllable: &Controllable,
    opts: &RelaxOptions,
) -> Result<Relaxation, RelaxError> {
    triplet.check_shape(&spec.vars)?;
    let vars = &spec.vars;
    let mut out = spec.clone();
    let assignment = assignment(vars, triplet);
    let mut ids = violated.to_vec();
    ids.sort();
    ids.dedup();
    let mut relaxed = Vec::new();
    let mut unchanged = Vec::new();
    for id in ids {
        let kind = match id.section {
            Section::EnvTrans if has_skill_assumptions(spec) => Kind::Skill,
            Section::EnvTrans | Section::EnvTransHard => Kind::Hard,
            other => return Err(RelaxError::NotEnvSafety(other)),
        };
        let disjunct = match kind {
            Kind::Hard => step_cube(vars, triplet, |_| true),
            Kind::Skill => step_cube(vars, triplet, |v| controllable.contains(v)),
        };
        let entries = out.entries_mut(id.section);
        let count = entries.iter().filter(|e| matches!(e, Entry::Formula(_))).count();
        let pos = entries
            .iter()
            .enumerate()
            .filter(|(_, e)| matches!(e, Entry::Formula(_)))
            .nth(id.index)
            .map(|(p, _)| p)
            .ok_or(RelaxError::NoSuchFormula { section: id.section, index: id.index, count })?;
        let Entry::Formula(f) = &mut entries[pos] else {
            return Err(RelaxError::NoSuchFormula { section: id.section, index: id.index, count });
        };
        if mend_logic::eval::eval(&f.formula, vars, &assignment) {
            unchanged.push(id);
            continue;
        }
        let was = match &f.origin {
            Origin::Source { line, text } => format!("line {line}: {text}"),
            Origin::Generated(why) => why.clone(),
            Origin::RangeLimit { name, .. } => format!("the range of {name}"),
        };
        let formula_no = if kind == Kind::Hard { 2 } else { 3 };
        f.formula = Formula::or(f.formula.clone(), disjunct.clone());
        f.origin = Origin::Generated(format!("{RELAXED_BY}{formula_no} ({was})"));
        entries.insert(pos, Entry::Comment(format!("# relaxed (Formula {formula_no}): admits the observed step")));
        relaxed.push(Relaxed { id, kind, disjunct });
    }
    set_initial_inputs(&mut out, &triplet.x_next);
    let rotation = rotate_goals(&mut out, opts.rank);
    Ok(Relaxation { spec: out, relaxed, unchanged, rotation })
}

/// The triplet as an assignment (x, y at time 0; x' at time 1).
pub(crate) fn assignment(vars: &VarTable, t: &Triplet) -> Assignment {
    let mut a = Assignment::new(vars.len());
    for (i, v) in vars.of_kind(VarKind::Input).into_iter().enumerate() {
        a.set_var(v, 0, t.x.get(i).copied().unwrap_or(false));
        a.set_var(v, 1, t.x_next.get(i).copied().unwrap_or(false));
    }
    for (i, v) in vars.of_kind(VarKind::Output).into_iter().enumerate() {
        a.set_var(v, 0, t.y.get(i).copied().unwrap_or(false));
    }
    a
}

/// Literals fixing the variables of one kind that `keep` selects to the
/// values in `values` (indexed like [`VarTable::of_kind`]), at `primes`.
/// An integer whose bits are all kept is written `x = v`, which prints in
/// structuredslugs where its bit names cannot.
fn literals(
    vars: &VarTable,
    kind: VarKind,
    values: &[bool],
    primes: u8,
    keep: &impl Fn(VarId) -> bool,
) -> Vec<Formula> {
    let pos = vars.kind_positions();
    let value = |v: VarId| values.get(pos[v.0 as usize]).copied().unwrap_or(false);
    let bit = |v: VarId| if value(v) { Formula::lit(v, primes) } else { Formula::not(Formula::lit(v, primes)) };
    let mut out = Vec::new();
    for d in vars.declarations() {
        match *d {
            Symbol::Bool(v) if vars.kind(v) == kind && keep(v) => out.push(bit(v)),
            Symbol::Int(int) if vars.int_var(int).kind == kind => {
                let iv = vars.int_var(int);
                if !iv.bits.is_empty() && iv.bits.iter().all(|b| keep(*b)) {
                    let raw = iv.bits.iter().enumerate().fold(0u64, |acc, (i, b)| acc | (u64::from(value(*b)) << i));
                    let expr = IntExpr::Var { int, primes };
                    out.push(Formula::cmp(CmpOp::Eq, expr, IntExpr::Lit(raw.saturating_add(iv.min))));
                } else {
                    out.extend(iv.bits.iter().filter(|b| keep(**b)).map(|b| bit(*b)));
                }
            }
            _ => {}
        }
    }
    out
}

/// ψ_r: X ∧ Y ∧ X' over the inputs `keep` selects and every output.
fn step_cube(vars: &VarTable, t: &Triplet, keep: impl Fn(VarId) -> bool) -> Formula {
    let mut lits = literals(vars, VarKind::Input, &t.x, 0, &keep);
    lits.extend(literals(vars, VarKind::Output, &t.y, 0, &|_| true));
    lits.extend(literals(vars, VarKind::Input, &t.x_next, 1, &keep));
    Formula::and_all(lits)
}

/// Formula 4: `[ENV_INIT]` is exactly the observed input state, one literal
/// per line as env_repair writes it. Integer range limits stay.
fn set_initial_inputs(spec: &mut Spec, x_next: &[bool]) {
    let lits = literals(&spec.vars, VarKind::Input, x_next, 0, &|_| true);
    let entries = spec.entries_mut(Section::EnvInit);
    let limits: Vec<Entry> = entries
        .drain(..)
        .filter(|e| matches!(e, Entry::Formula(f) if matches!(f.origin, Origin::RangeLimit { .. })))
        .collect();
    entries.push(Entry::Comment("# the observed input state X' (relaxation, Formula 4)".into()));
    for l in lits {
        entries.push(Entry::Formula(mend_logic::SpecFormula {
            formula: l,
            origin: Origin::Generated("the observed input state".into()),
        }));
    }
    entries.extend(limits);
}

/// Moves goals `rank..` to the front (each goal with the comments above
/// it). Ranks past the system goals belong to the environment goals that
/// cooperative strategies append; after them a strategy starts again from
/// the first system goal, so the order stays.
fn rotate_goals(spec: &mut Spec, rank: Option<usize>) -> usize {
    let entries = spec.entries_mut(Section::SysLiveness);
    let goals = entries.iter().filter(|e| matches!(e, Entry::Formula(_))).count();
    let r = match rank {
        Some(r) if r > 0 && r < goals => r,
        _ => return 0,
    };
    let mut groups: Vec<Vec<Entry>> = Vec::new();
    let mut pending = Vec::new();
    for e in entries.drain(..) {
        let is_formula = matches!(e, Entry::Formula(_));
        pending.push(e);
        if is_formula {
            groups.push(std::mem::take(&mut pending));
        }
    }
    groups.rotate_left(r);
    entries.extend(groups.into_iter().flatten());
    entries.extend(pending);
    r
}

#[cfg(test)]
mod tests {
    use super::*;
    use mend_logic::Format;

    const SPEC: &str = "[INPUT]\na\nb\nc\n[OUTPUT]\ns\n[ENV_INIT]\na\n[ENV_TRANS]\ns & a -> b'\n\
        [ENV_TRANS_HARD]\nc -> c'\n[SYS_LIVENESS]\n# first\na\n# second\nb\nc\n";

    fn spec() -> Spec {
        mend_logic::parse_str("t", SPEC, Format::StructuredSlugsPlus).unwrap()
    }

    #[test]
    fn hard_and_skill_disjuncts_follow_formulas_2_and_3() {
        let s = spec();
        let t = Triplet::from_true_names(&s.vars, &["a", "c"], &["s"], &["a"]).unwrap();
        let ctrl = Controllable::infer(&s);
        let ids = [
            AssumptionId { section: Section::EnvTrans, index: 0 },
            AssumptionId { section: Section::EnvTransHard, index: 0 },
        ];
        let r = relax(&s, &ids, &t, &ctrl, &RelaxOptions::default()).unwrap();
        let text = mend_logic::print(&r.spec, Format::StructuredSlugsPlus).unwrap();
        assert!(text.contains("(s & a -> b') | a & !b & s & a' & !b'\n"), "{text}");
        assert!(text.contains("(c -> c') | a & !b & c & s & a' & !b' & !c'\n"), "{text}");
        assert!(
            text.contains("[ENV_INIT]\n# the observed input state X' (relaxation, Formula 4)\na\n!b\n!c\n"),
            "{text}"
        );
        assert_eq!(r.relaxed.len(), 2);
        assert_eq!(s, spec(), "the input spec is untouched");
    }

    #[test]
    fn goals_rotate_with_their_comments() {
        let s = spec();
        let t = Triplet::from_true_names(&s.vars, &["a"], &[], &["a"]).unwrap();
        let r = relax(&s, &[], &t, &Controllable::infer(&s), &RelaxOptions { rank: Some(1) }).unwrap();
        assert_eq!(r.rotation, 1);
        let text = mend_logic::print(&r.spec, Format::StructuredSlugsPlus).unwrap();
        assert!(text.contains("[SYS_LIVENESS]\n# second\nb\nc\n# first\na\n"), "{text}");
        for rank in [None, Some(0), Some(3), Some(7)] {
            let r = relax(&s, &[], &t, &Controllable::infer(&s), &RelaxOptions { rank }).unwrap();
            assert_eq!(r.rotation, 0);
            assert_eq!(r.spec.entries(Section::SysLiveness), s.entries(Section::SysLiveness));
        }
    }

    #[test]
    fn only_environment_safety_can_be_relaxed() {
        let s = spec();
        let t = Triplet::empty(&s.vars);
        let c = Controllable::infer(&s);
        let bad = [AssumptionId { section: Section::SysLiveness, index: 0 }];
        assert!(matches!(relax(&s, &bad, &t, &c, &RelaxOptions::default()), Err(RelaxError::NotEnvSafety(_))));
        let missing = [AssumptionId { section: Section::EnvTransHard, index: 5 }];
        assert!(matches!(
            relax(&s, &missing, &t, &c, &RelaxOptions::default()),
            Err(RelaxError::NoSuchFormula { count: 1, .. })
        ));
    }

    #[test]
    fn integers_are_written_as_values() {
        let text = "[INPUT]\nx:0...5\n[OUTPUT]\ny\n[ENV_TRANS]\nx' = x\n";
        let s = mend_logic::parse_str("t", text, Format::StructuredSlugs).unwrap();
        let t = Triplet::from_json(&s.vars, r#"{"x": {"x": 2}, "y": ["y"], "x_next": {"x": 3}}"#).unwrap();
        let id = AssumptionId { section: Section::EnvTrans, index: 0 };
        let r = relax(&s, &[id], &t, &Controllable::infer(&s), &RelaxOptions::default()).unwrap();
        let out = mend_logic::print(&r.spec, Format::StructuredSlugs).unwrap();
        assert!(out.contains("x' = x | x = 2 & y & x' = 3\n"), "{out}");
        assert!(out.contains("[ENV_INIT]\n# the observed input state X' (relaxation, Formula 4)\nx = 3\n"), "{out}");
    }
}
