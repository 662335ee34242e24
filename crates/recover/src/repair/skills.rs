//! Skills as explicit graphs over controllable states, their formulas in
//! env_repair's encoding, and adding them to a spec as new outputs.

use super::context::{conjuncts, disjuncts, frame_axiom, SkillContext};
use super::RepairError;
use mend_logic::{BinOp, Formula, Lit, Node, Origin, Section, Spec, SpecFormula, VarId, VarKind};
use std::collections::{BTreeMap, BTreeSet};

/// A full assignment of the controllable inputs, in [`SkillContext::controllable`] order.
#[derive(Clone, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct CState(pub Vec<bool>);

/// A skill: where it may start, and for each state it passes through, where
/// it may go next. States without outgoing steps are final postconditions.
#[derive(Clone, Debug, Default, PartialEq, Eq, Hash)]
pub struct Shape {
    /// The initial preconditions: where the skill may be started.
    pub init: BTreeSet<CState>,
    /// For each waypoint, the states the skill may reach from it in one step.
    pub trans: BTreeMap<CState, BTreeSet<CState>>,
}

impl Shape {
    /// Every step `(from, to)`, by waypoint.
    pub fn transitions(&self) -> impl Iterator<Item = (&CState, &CState)> {
        self.trans.iter().flat_map(|(p, qs)| qs.iter().map(move |q| (p, q)))
    }

    /// How many steps the skill has.
    pub fn num_transitions(&self) -> usize {
        self.trans.values().map(BTreeSet::len).sum()
    }

    /// Whether the skill has no step at all.
    pub fn is_empty(&self) -> bool {
        self.num_transitions() == 0
    }

    /// States the skill starts in, passes through or ends in.
    pub fn used(&self) -> BTreeSet<CState> {
        let mut s: BTreeSet<CState> = self.init.clone();
        for (p, qs) in &self.trans {
            s.insert(p.clone());
            s.extend(qs.iter().cloned());
        }
        s
    }

    /// The final postconditions: states a step reaches that are no
    /// waypoint, or that a step stays in.
    pub fn finals(&self) -> BTreeSet<CState> {
        let mut out = BTreeSet::new();
        for (p, q) in self.transitions() {
            if !self.trans.contains_key(q) || q == p {
                out.insert(q.clone());
            }
        }
        out
    }

    /// Drops what cannot be reached from an initial precondition, so edits
    /// never leave dead waypoints behind.
    pub fn prune(&mut self) {
        let mut reach: BTreeSet<CState> = BTreeSet::new();
        let mut stack: Vec<CState> = self.init.iter().cloned().collect();
        while let Some(s) = stack.pop() {
            if !reach.insert(s.clone()) {
                continue;
            }
            if let Some(qs) = self.trans.get(&s) {
                stack.extend(qs.iter().cloned());
            }
        }
        self.trans.retain(|p, qs| reach.contains(p) && !qs.is_empty());
        self.init.retain(|p| self.trans.contains_key(p));
    }

    /// The part of the skill connected to `state` (a template may hold one
    /// chain per value of the symbols it does not move; a new skill copies
    /// only the chain it edits).
    pub fn component(&self, state: &CState) -> Shape {
        let mut adj: BTreeMap<&CState, Vec<&CState>> = BTreeMap::new();
        for (p, q) in self.transitions() {
            adj.entry(p).or_default().push(q);
            adj.entry(q).or_default().push(p);
        }
        let mut seen: BTreeSet<&CState> = BTreeSet::new();
        let mut stack = vec![state];
        while let Some(s) = stack.pop() {
            if seen.insert(s) {
                stack.extend(adj.get(s).into_iter().flatten().copied());
            }
        }
        Shape {
            init: self.init.iter().filter(|s| seen.contains(s)).cloned().collect(),
            trans: self.trans.iter().filter(|(p, _)| seen.contains(p)).map(|(p, q)| (p.clone(), q.clone())).collect(),
        }
    }
}

/// The conjunction of literals fixing the controllable inputs to `s`.
pub fn cube(ctx: &SkillContext, s: &CState, primes: u8) -> Formula {
    Formula::and_all(ctx.controllable.iter().zip(&s.0).map(|(v, b)| {
        let l = Formula::lit(*v, primes);
        if *b {
            l
        } else {
            Formula::not(l)
        }
    }))
}

/// Skill assumptions: `s & pre -> post1' | post2' ...` per waypoint.
pub fn env_lines(ctx: &SkillContext, skill: VarId, shape: &Shape) -> Vec<Formula> {
    shape
        .trans
        .iter()
        .map(|(p, qs)| {
            Formula::implies(
                Formula::and(Formula::lit(skill, 0), cube(ctx, p, 0)),
                Formula::or_all(qs.iter().map(|q| cube(ctx, q, 1))),
            )
        })
        .collect()
}

/// System lines: the skill may be selected only at an initial precondition
/// or to continue a step towards a waypoint, and must continue until a
/// final postcondition.
pub fn sys_lines(ctx: &SkillContext, skill: VarId, shape: &Shape) -> Vec<Formula> {
    let s = Formula::lit(skill, 0);
    let mut allowed = Vec::new();
    let mut cont = Vec::new();
    for (p, q) in shape.transitions() {
        if shape.trans.contains_key(q) && q != p {
            let step = Formula::and(Formula::and(cube(ctx, p, 0), s.clone()), cube(ctx, q, 1));
            allowed.push(step.clone());
            cont.push(Formula::implies(step, Formula::lit(skill, 1)));
        }
    }
    allowed.extend(shape.init.iter().map(|i| cube(ctx, i, 1)));
    let mut out = vec![Formula::implies(Formula::not(Formula::or_all(allowed)), Formula::not(Formula::lit(skill, 1)))];
    out.extend(cont);
    out
}

/// A skill to add: its name, shape and the existing skill whose frame
/// axioms it shares.
pub struct Addition<'a> {
    /// The new output's name.
    pub name: &'a str,
    /// The existing skill it is copied from.
    pub template: VarId,
    /// What the new skill does.
    pub shape: &'a Shape,
}

/// `(s0 & !s1 & ...) | ... | (!s0 & !s1 & ...)` over all outputs with one
/// number of primes: the skills' mutual exclusion.
fn mutex_primes(f: &Formula, outputs: &BTreeSet<VarId>) -> Option<u8> {
    let mut primes = None;
    let mut shapes = BTreeSet::new();
    for d in disjuncts(f) {
        let mut vars = BTreeSet::new();
        let mut pos = 0;
        for c in conjuncts(&d) {
            let (lit, neg) = match c.node() {
                Node::Var(l) => (*l, false),
                Node::Not(a) => match a.node() {
                    Node::Var(l) => (*l, true),
                    _ => return None,
                },
                _ => return None,
            };
            if !outputs.contains(&lit.var) || *primes.get_or_insert(lit.primes) != lit.primes {
                return None;
            }
            vars.insert(lit.var);
            pos += usize::from(!neg);
        }
        if &vars != outputs || pos > 1 {
            return None;
        }
        shapes.insert(pos);
    }
    primes
}

fn mutex(outputs: &[VarId], primes: u8) -> Formula {
    let cube_with = |on: Option<VarId>| {
        Formula::and_all(outputs.iter().map(|o| {
            let l = Formula::lit(*o, primes);
            if Some(*o) == on {
                l
            } else {
                Formula::not(l)
            }
        }))
    };
    Formula::or_all(outputs.iter().map(|o| cube_with(Some(*o))).chain(std::iter::once(cube_with(None))))
}

/// The spec with the skills added as new outputs: skill assumptions,
/// selection and continuation lines, `!s` initially, the frame axioms of
/// each template extended to the new skill, the mutual exclusion
/// regenerated. Returns the new variables too.
pub fn add_skills(spec: &Spec, ctx: &SkillContext, skills: &[Addition]) -> Result<(Spec, Vec<VarId>), RepairError> {
    let mut out = spec.clone();
    let mut vars = Vec::new();
    for a in skills {
        let v = out
            .vars
            .add_bool(a.name, VarKind::Output, 0)
            .map_err(|d| RepairError::Context(format!("cannot add skill `{}`: the name is taken", d.0)))?;
        vars.push(v);
    }
    let old_outputs: BTreeSet<VarId> = spec.vars.of_kind(VarKind::Output).into_iter().collect();
    let all_outputs = out.vars.of_kind(VarKind::Output);
    for sec in [Section::EnvTransHard, Section::SysTransHard] {
        for e in out.entries_mut(sec).iter_mut() {
            let mend_logic::Entry::Formula(SpecFormula { formula, origin }) = e else { continue };
            if let Some(p) = mutex_primes(formula, &old_outputs) {
                *formula = mutex(&all_outputs, p);
                *origin = Origin::Generated("skills mutual exclusion (repair added skills)".into());
                continue;
            }
            if let Some((frame_skills, _)) = frame_axiom(formula) {
                let Node::Bin(BinOp::Implies, a, b) = formula.node() else { continue };
                let extra: Vec<Formula> = skills
                    .iter()
                    .zip(&vars)
                    .filter(|(s, _)| frame_skills.contains(&s.template))
                    .map(|(_, v)| Formula::not(Formula::lit(*v, 0)))
                    .collect();
                if !extra.is_empty() {
                    let ante = Formula::and_all(std::iter::once(a.clone()).chain(extra));
                    *formula = Formula::implies(ante, b.clone());
                }
            }
        }
    }
    for (a, v) in skills.iter().zip(&vars) {
        let why = |what: &str| Origin::Generated(format!("repair: {what} of new skill {}", a.name));
        out.push(Section::SysInit, Formula::not(Formula::lit(*v, 0)), why("initially off"));
        for f in env_lines(ctx, *v, a.shape) {
            out.push(Section::EnvTrans, f, why("postcondition"));
        }
        for f in sys_lines(ctx, *v, a.shape) {
            out.push(Section::SysTrans, f, why("precondition"));
        }
    }
    Ok((out, vars))
}

/// `p_<object>_<location>` names, as env_repair writes them.
fn object_location(name: &str) -> Option<(&str, &str)> {
    let rest = name.strip_prefix("p_")?;
    let (obj, loc) = rest.split_once('_')?;
    (!obj.is_empty() && !loc.is_empty()).then_some((obj, loc))
}

/// One step in words: `base: x2 -> x4`, `block: ee -> k0`; for inputs not
/// named after objects, the true symbols before and after.
pub fn describe_step(spec: &Spec, ctx: &SkillContext, from: &CState, to: &CState) -> String {
    let mut objects: BTreeMap<&str, (Vec<&str>, Vec<&str>)> = BTreeMap::new();
    let mut plain_changed = false;
    for (i, v) in ctx.controllable.iter().enumerate() {
        let name = spec.vars.name(*v);
        match object_location(name) {
            Some((obj, loc)) => {
                if from.0[i] != to.0[i] {
                    let e = objects.entry(obj).or_default();
                    if from.0[i] {
                        e.0.push(loc);
                    } else {
                        e.1.push(loc);
                    }
                }
            }
            None => plain_changed |= from.0[i] != to.0[i],
        }
    }
    let mut parts: Vec<String> = objects
        .into_iter()
        .map(|(obj, (a, b))| {
            let side = |s: Vec<&str>| if s.is_empty() { "-".to_string() } else { s.join("&") };
            format!("{obj}: {} -> {}", side(a), side(b))
        })
        .collect();
    if plain_changed {
        let trues = |s: &CState| {
            let t: Vec<&str> = ctx
                .controllable
                .iter()
                .zip(&s.0)
                .filter(|(v, b)| **b && object_location(spec.vars.name(**v)).is_none())
                .map(|(v, _)| spec.vars.name(*v))
                .collect();
            if t.is_empty() {
                "-".to_string()
            } else {
                t.join("&")
            }
        };
        parts.push(format!("{} -> {}", trues(from), trues(to)));
    }
    if parts.is_empty() {
        "no change".into()
    } else {
        parts.join(", ")
    }
}

/// What the low-level controller has to do, from what the skill changes:
/// an object entering the end effector is a pickup, one leaving it a
/// drop-off; a moving robot base is a base move.
pub fn primitive(spec: &Spec, ctx: &SkillContext, shape: &Shape, type_name: &str) -> String {
    let mut kinds = BTreeSet::new();
    for (p, q) in shape.transitions() {
        for (i, v) in ctx.controllable.iter().enumerate() {
            if p.0[i] == q.0[i] {
                continue;
            }
            let name = spec.vars.name(*v);
            match object_location(name) {
                Some((_, "ee")) => {
                    kinds.insert(if q.0[i] { "pickup" } else { "dropoff" });
                }
                _ if type_name == "mobile" => {
                    kinds.insert("movebase");
                }
                _ => {}
            }
        }
    }
    if kinds.is_empty() {
        kinds.insert(if type_name == "mobile" { "movebase" } else { "move" });
    }
    kinds.into_iter().collect::<Vec<_>>().join("+")
}

/// Literal names of a state, `name` or `!name`.
pub fn state_literals(spec: &Spec, ctx: &SkillContext, s: &CState) -> Vec<(String, bool)> {
    ctx.controllable.iter().zip(&s.0).map(|(v, b)| (spec.vars.name(*v).to_string(), *b)).collect()
}

/// `!(pre & post')` over the controllable inputs: the repair constraint
/// forbidding a transition.
pub fn forbid(ctx: &SkillContext, pre: &CState, post: &CState) -> Formula {
    Formula::not(Formula::and(cube(ctx, pre, 0), cube(ctx, post, 1)))
}

/// Whether a formula only mentions inputs, up to `max` primes.
pub fn inputs_only(spec: &Spec, f: &Formula, max: u8) -> bool {
    f.lits(&spec.vars).iter().all(|Lit { var, primes }| spec.vars.kind(*var) == VarKind::Input && *primes <= max)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn st(bits: &[u8]) -> CState {
        CState(bits.iter().map(|b| *b == 1).collect())
    }

    #[test]
    fn prune_drops_unreachable_waypoints() {
        let mut s = Shape::default();
        s.init.insert(st(&[1, 0, 0]));
        s.trans.entry(st(&[1, 0, 0])).or_default().insert(st(&[0, 1, 0]));
        s.trans.entry(st(&[0, 0, 1])).or_default().insert(st(&[0, 1, 0]));
        s.prune();
        assert_eq!(s.num_transitions(), 1);
        assert_eq!(s.finals(), [st(&[0, 1, 0])].into());
    }

    #[test]
    fn component_keeps_only_the_connected_chain() {
        let mut s = Shape::default();
        for (a, b) in [([1, 0, 0, 0], [0, 1, 0, 0]), ([0, 1, 0, 0], [0, 0, 1, 0]), ([1, 0, 0, 1], [0, 1, 0, 1])] {
            s.trans.entry(st(&a)).or_default().insert(st(&b));
        }
        s.init.insert(st(&[1, 0, 0, 0]));
        s.init.insert(st(&[1, 0, 0, 1]));
        let c = s.component(&st(&[0, 0, 1, 0]));
        assert_eq!(c.num_transitions(), 2);
        assert_eq!(c.init, [st(&[1, 0, 0, 0])].into());
    }
}
