//! Drafts in words: the repaired spec with the new skills as outputs,
//! their names, and each skill as a [`NewSkill`].

use super::context::SkillContext;
use super::game::{Draft, Drafts};
use super::outcome::{NewSkill, RepairError, State, Step};
use super::skills::{self, CState, Shape};
use mend_logic::Spec;
use std::collections::{BTreeSet, VecDeque};

/// The repaired spec and the skills in words. A new skill is named after
/// the skill it derives from with the next free number (`place3` gives
/// `place4`, as in the paper), so names never collide with existing
/// outputs, including the new skills of earlier recoveries.
pub(super) fn finish(spec: &Spec, ctx: &SkillContext, drafts: &Drafts) -> Result<(Vec<NewSkill>, Spec), RepairError> {
    let mut names: Vec<String> = Vec::new();
    let ds: Vec<&Draft> = drafts.iter().flatten().collect();
    for d in &ds {
        names.push(fresh_name(spec, spec.vars.name(d.template), &names));
    }
    let adds: Vec<skills::Addition> = ds
        .iter()
        .zip(&names)
        .map(|(d, n)| skills::Addition { name: n, template: d.template, shape: &d.shape })
        .collect();
    let (out, _) = skills::add_skills(spec, ctx, &adds)?;
    let result = ds.iter().zip(&names).map(|(d, name)| describe_skill(spec, ctx, name, d)).collect();
    Ok((result, out))
}

/// `stem{k}` for the template's stem (its name without trailing digits,
/// `skill` if nothing is left), k the smallest number above every used one
/// of that stem.
fn fresh_name(spec: &Spec, template: &str, taken: &[String]) -> String {
    let stem = template.trim_end_matches(|c: char| c.is_ascii_digit());
    let stem =
        if stem.is_empty() || !stem.chars().all(|c| c.is_ascii_alphanumeric() || c == '_') { "skill" } else { stem };
    let number = |n: &str| n.strip_prefix(stem).and_then(|k| k.parse::<u64>().ok());
    let used = spec
        .vars
        .bools()
        .map(|(id, _)| spec.vars.name(id).to_string())
        .chain(taken.iter().cloned())
        .filter_map(|n| number(&n))
        .max();
    let mut k = used.map_or(1, |k| k + 1);
    while spec.vars.lookup(&format!("{stem}{k}")).is_some() || taken.contains(&format!("{stem}{k}")) {
        k += 1;
    }
    format!("{stem}{k}")
}

/// A draft in words.
pub(super) fn describe_skill(spec: &Spec, ctx: &SkillContext, name: &str, d: &Draft) -> NewSkill {
    let type_name = ctx.type_of(d.template).map_or("any", |t| ctx.types[t].name.as_str()).to_string();
    let st = |s: &CState| State(skills::state_literals(spec, ctx, s));
    let steps = path_order(&d.shape)
        .into_iter()
        .map(|(p, q)| Step { pre: st(p), post: st(q), description: skills::describe_step(spec, ctx, p, q) })
        .collect();
    NewSkill {
        name: name.to_string(),
        primitive: skills::primitive(spec, ctx, &d.shape, &type_name),
        skill_type: type_name,
        derived_from: spec.vars.name(d.template).to_string(),
        initial_preconditions: d.shape.init.iter().map(st).collect(),
        intermediate_states: d.shape.trans.iter().map(|(p, qs)| (st(p), qs.iter().map(st).collect())).collect(),
        final_postconditions: d.shape.finals().iter().map(st).collect(),
        steps,
        shape: d.shape.clone(),
    }
}

/// The transitions from the initial preconditions on, breadth first, so a
/// path reads in the order the robot moves.
pub(super) fn path_order(shape: &Shape) -> Vec<(&CState, &CState)> {
    let mut out = Vec::new();
    let mut seen = BTreeSet::new();
    let mut queue: VecDeque<&CState> = shape.init.iter().collect();
    while let Some(p) = queue.pop_front() {
        if !seen.insert(p) {
            continue;
        }
        for q in shape.trans.get(p).into_iter().flatten() {
            out.push((p, q));
            queue.push_back(q);
        }
    }
    for (p, q) in shape.transitions() {
        if !seen.contains(p) {
            out.push((p, q));
        }
    }
    out
}
