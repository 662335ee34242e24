//! Which inputs the robot controls and which skills are of which type.
//!
//! env_repair's generator does not declare these in the spec; it writes them
//! into the frame axioms of `[ENV_TRANS_HARD]`: "no skill of this type is
//! active => these symbols keep their value". Reading those lines back gives
//! the controllable inputs (the symbols framed when no skill at all is
//! active) and one type per proper subset of skills. Anything not expressed
//! that way must come in through [`SkillContext`] explicitly.

use super::RepairError;
use mend_logic::{BinOp, Formula, Lit, Node, Section, Spec, VarId, VarKind};
use std::collections::BTreeSet;

/// A skill type (mobile, manipulation, ...): the skills of the type and the
/// controllable symbols they move.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SkillType {
    /// `mobile`, `manipulation` (derived for two types, one moving the end
    /// effector), `type{k}` otherwise, `any` for a single type.
    pub name: String,
    /// Its skills (outputs), in declaration order.
    pub skills: Vec<VarId>,
    /// The controllable inputs its skills may change.
    pub symbols: Vec<VarId>,
}

/// What repair needs to know beyond the formulas.
///
/// * `controllable`: inputs the robot's skills change (`X_c` of the paper);
///   every other input is uncontrollable (reactive): repair never edits it
///   and every edit holds for all of its values.
/// * `types`: a partition of the skills. A repair of type `t` may only
///   change `t`'s symbols; the other controllable symbols stay.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SkillContext {
    /// The controllable inputs, in declaration order.
    pub controllable: Vec<VarId>,
    /// The skill types.
    pub types: Vec<SkillType>,
}

/// `(!s1 & !s2 & ...) -> ((a <-> a') & (b <-> b') & ...)`: skills and symbols.
pub(crate) fn frame_axiom(f: &Formula) -> Option<(BTreeSet<VarId>, BTreeSet<VarId>)> {
    let Node::Bin(BinOp::Implies, a, b) = f.node() else { return None };
    let mut skills = BTreeSet::new();
    for l in conjuncts(a) {
        match l.node() {
            Node::Not(v) => match v.node() {
                Node::Var(Lit { var, primes: 0 }) => {
                    skills.insert(*var);
                }
                _ => return None,
            },
            _ => return None,
        }
    }
    let symbols = stay_set(b)?;
    Some((skills, symbols))
}

/// `(a <-> a') & (b <-> b') & ...`: the symbols that stay.
pub(crate) fn stay_set(f: &Formula) -> Option<BTreeSet<VarId>> {
    let mut out = BTreeSet::new();
    for c in conjuncts(f) {
        let Node::Bin(BinOp::Iff, x, y) = c.node() else { return None };
        match (x.node(), y.node()) {
            (Node::Var(Lit { var: v, primes: 0 }), Node::Var(Lit { var: w, primes: 1 })) if v == w => {
                out.insert(*v);
            }
            _ => return None,
        }
    }
    Some(out)
}

/// The operands of a chain of `op`s (`a & (b & c)`: `a`, `b`, `c`), left
/// to right; a formula without `op` at the top is its own only operand.
fn operands(f: &Formula, op: BinOp) -> Vec<Formula> {
    let mut out = Vec::new();
    let mut stack = vec![f.clone()];
    while let Some(g) = stack.pop() {
        match g.node() {
            Node::Bin(o, a, b) if *o == op => {
                stack.push(b.clone());
                stack.push(a.clone());
            }
            _ => out.push(g),
        }
    }
    out
}

/// The conjuncts of `f` (see [`operands`]).
pub(crate) fn conjuncts(f: &Formula) -> Vec<Formula> {
    operands(f, BinOp::And)
}

/// The disjuncts of `f` (see [`operands`]).
pub(crate) fn disjuncts(f: &Formula) -> Vec<Formula> {
    operands(f, BinOp::Or)
}

impl SkillContext {
    /// Reads the context from the frame axioms (see the module comment).
    /// Without any frame axiom every input counts as controllable and all
    /// skills form one type.
    pub fn derive(spec: &Spec) -> Result<SkillContext, RepairError> {
        let outputs = spec.vars.of_kind(VarKind::Output);
        let inputs = spec.vars.of_kind(VarKind::Input);
        let all: BTreeSet<VarId> = outputs.iter().copied().collect();
        let mut controllable: Option<BTreeSet<VarId>> = None;
        let mut groups: Vec<(BTreeSet<VarId>, BTreeSet<VarId>)> = Vec::new();
        for f in spec.formulas(Section::EnvTransHard) {
            let Some((skills, symbols)) = frame_axiom(&f.formula) else { continue };
            if skills.is_empty() || !skills.iter().all(|s| all.contains(s)) {
                continue;
            }
            if skills == all {
                controllable.get_or_insert_with(BTreeSet::new).extend(symbols);
            } else {
                groups.push((skills, symbols));
            }
        }
        let controllable: BTreeSet<VarId> = match controllable {
            Some(c) => c,
            None if groups.is_empty() => inputs.iter().copied().collect(),
            None => groups.iter().flat_map(|(_, s)| s.iter().copied()).collect(),
        };
        // Groups must partition the skills; otherwise the spec does not say
        // which type a skill has and one type holds them all.
        let mut seen = BTreeSet::new();
        let partition = groups.iter().all(|(s, _)| s.iter().all(|v| seen.insert(*v))) && seen == all;
        let types = if partition && groups.len() > 1 {
            let names = type_names(spec, &groups);
            groups
                .into_iter()
                .zip(names)
                .map(|((skills, symbols), name)| SkillType {
                    name,
                    skills: skills.into_iter().collect(),
                    symbols: symbols.into_iter().filter(|v| controllable.contains(v)).collect(),
                })
                .collect()
        } else {
            vec![SkillType {
                name: "any".into(),
                skills: outputs.clone(),
                symbols: controllable.iter().copied().collect(),
            }]
        };
        let ctx = SkillContext { controllable: controllable.into_iter().collect(), types };
        ctx.check(spec)?;
        Ok(ctx)
    }

    /// Builds a context from names (for callers that know the abstraction).
    pub fn from_names(
        spec: &Spec,
        controllable: &[&str],
        types: &[(&str, &[&str], &[&str])],
    ) -> Result<SkillContext, RepairError> {
        let id = |n: &str| match spec.vars.lookup(n) {
            Some(mend_logic::Symbol::Bool(v)) => Ok(v),
            _ => Err(RepairError::Context(format!("`{n}` is not a Boolean variable of the spec"))),
        };
        let controllable = controllable.iter().map(|n| id(n)).collect::<Result<Vec<_>, _>>()?;
        let mut out = Vec::new();
        for (name, skills, symbols) in types {
            out.push(SkillType {
                name: name.to_string(),
                skills: skills.iter().map(|n| id(n)).collect::<Result<_, _>>()?,
                symbols: symbols.iter().map(|n| id(n)).collect::<Result<_, _>>()?,
            });
        }
        let ctx = SkillContext { controllable, types: out };
        ctx.check(spec)?;
        Ok(ctx)
    }

    fn check(&self, spec: &Spec) -> Result<(), RepairError> {
        for v in &self.controllable {
            if spec.vars.kind(*v) != VarKind::Input {
                return Err(RepairError::Context(format!("controllable `{}` is not an input", spec.vars.name(*v))));
            }
        }
        let mut seen = BTreeSet::new();
        for t in &self.types {
            for s in &t.skills {
                if spec.vars.kind(*s) != VarKind::Output {
                    return Err(RepairError::Context(format!("skill `{}` is not an output", spec.vars.name(*s))));
                }
                if !seen.insert(*s) {
                    return Err(RepairError::Context(format!("skill `{}` has two types", spec.vars.name(*s))));
                }
            }
            for v in &t.symbols {
                if !self.controllable.contains(v) {
                    return Err(RepairError::Context(format!(
                        "symbol `{}` of type `{}` is not controllable",
                        spec.vars.name(*v),
                        t.name
                    )));
                }
            }
        }
        for s in spec.vars.of_kind(VarKind::Output) {
            if !seen.contains(&s) {
                return Err(RepairError::Context(format!("skill `{}` has no type", spec.vars.name(s))));
            }
        }
        if self.controllable.is_empty() {
            return Err(RepairError::Context("no controllable inputs: nothing a new skill could change".into()));
        }
        Ok(())
    }

    /// The index of the type `skill` belongs to, if any.
    pub fn type_of(&self, skill: VarId) -> Option<usize> {
        self.types.iter().position(|t| t.skills.contains(&skill))
    }

    /// The index of the type called `name`, if any.
    pub fn type_index(&self, name: &str) -> Option<usize> {
        self.types.iter().position(|t| t.name == name)
    }
}

/// env_repair's objects have an `ee` location exactly when the robot can
/// hold them, so the group framing `*_ee` symbols is the manipulation type.
fn type_names(spec: &Spec, groups: &[(BTreeSet<VarId>, BTreeSet<VarId>)]) -> Vec<String> {
    let manip: Vec<bool> =
        groups.iter().map(|(_, syms)| syms.iter().any(|v| spec.vars.name(*v).ends_with("_ee"))).collect();
    let n_manip = manip.iter().filter(|m| **m).count();
    groups
        .iter()
        .enumerate()
        .map(|(i, _)| match (groups.len(), n_manip, manip[i]) {
            (2, 1, true) => "manipulation".to_string(),
            (2, 1, false) => "mobile".to_string(),
            _ => format!("type{i}"),
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    const FIXTURE: &str =
        include_str!("../../../../tests/data/fixtures/env_repair/three_violations/spec.structuredslugsplus");

    #[test]
    fn fixture_context_matches_files_json() {
        let spec = mend_logic::parse_str("f", FIXTURE, mend_logic::Format::StructuredSlugsPlus).unwrap();
        let ctx = SkillContext::derive(&spec).unwrap();
        let names = |v: &[VarId]| v.iter().map(|x| spec.vars.name(*x).to_string()).collect::<BTreeSet<_>>();
        assert_eq!(ctx.controllable.len(), 17);
        assert!(!names(&ctx.controllable).contains("empty"));
        assert!(!names(&ctx.controllable).contains("p_cone_x2"));
        assert_eq!(ctx.types.len(), 2);
        let mobile = &ctx.types[ctx.type_index("mobile").unwrap()];
        assert_eq!(names(&mobile.skills), ["skill0", "skill1"].map(String::from).into());
        assert_eq!(mobile.symbols.len(), 5);
        let manip = &ctx.types[ctx.type_index("manipulation").unwrap()];
        assert_eq!(manip.skills.len(), 6);
        assert_eq!(manip.symbols.len(), 12);
    }
}
