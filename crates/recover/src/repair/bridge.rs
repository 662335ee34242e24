//! Shortest single-skill repairs, found breadth first.
//!
//! Modify-Pre/Post edit copies of existing skills, so they only find new
//! skills that look like an existing one with a state moved; and their
//! choices are random, so a small answer may be missed (the paper's
//! Violation 2 run returned two skills where one does). Before those
//! attempts, repair tries every new skill that is one simple path of
//! controllable states — first of one transition, then two, ... — starting
//! in a state the robot can get to with its existing skills, with each step
//! allowed by the hard assumptions (a skill of the type active, so the frame
//! axioms hold), by `[NOT_ALLOWED_REPAIR]` and by the feasibility hook. The
//! first path that makes the spec realizable is the answer: one skill, and
//! no one-skill path with fewer transitions from those states exists.
//! Paths are tried in a fixed order (lengths, then starts in breadth-first
//! order from the initial states, then successors in variable order), so
//! the answer is deterministic.

use super::game::{Draft, Drafts, Game};
use super::skills::{CState, Shape};
use super::{minimize, Feasibility, RepairError};
use mend_bdd::BddManager;
use mend_logic::VarId;
use std::collections::{BTreeMap, BTreeSet, VecDeque};

/// Search limits.
pub(crate) struct Limits {
    pub max_len: usize,
    pub max_checks: usize,
    /// States the starts are drawn from, at most.
    pub max_starts: usize,
}

/// Tells whether a step of a would-be skill is feasible (the search
/// memoizes the answers, so the hook sees each step once per search).
/// Whether a set of drafts is good enough to stop at.
type Accept<'a, M> = dyn FnMut(&mut Game<M>, &Drafts) -> Result<bool, RepairError> + 'a;

pub(crate) type StepCheck<'a> = dyn FnMut(VarId, &Shape, &CState, &CState) -> bool + 'a;

/// The shortest one-path additions to `base` (one free slot filled) that
/// `accept` takes, or `None`.
#[allow(clippy::too_many_arguments)]
fn first_path<M: BddManager>(
    game: &mut Game<M>,
    types: &[usize],
    limits: &Limits,
    starts: &[CState],
    feasible: &mut StepCheck<'_>,
    budget: &mut usize,
    base: &Drafts,
    accept: &mut Accept<'_, M>,
) -> Result<Option<Drafts>, RepairError> {
    let mut succ_cache: BTreeMap<(usize, CState), Vec<CState>> = BTreeMap::new();
    let mut step_ok: BTreeMap<(usize, CState, CState), bool> = BTreeMap::new();
    // Paths per type of the current length; extended one step per level.
    let mut frontier: Vec<Vec<Vec<CState>>> =
        types.iter().map(|_| starts.iter().map(|s| vec![s.clone()]).collect()).collect();
    for _len in 1..=limits.max_len {
        for (ti, &t) in types.iter().enumerate() {
            let free = game.slots.iter().zip(base).position(|(s, d)| s.type_idx == t && d.is_none());
            let Some(slot) = free else { continue };
            let rel = step_relation(game, slot)?;
            let mut next = Vec::new();
            for path in &frontier[ti] {
                let Some(last) = path.last() else { continue };
                let key = (t, last.clone());
                if !succ_cache.contains_key(&key) {
                    let s = successors(game, &rel, last)?;
                    succ_cache.insert(key.clone(), s);
                }
                for q in succ_cache.get(&key).into_iter().flatten() {
                    if path.contains(q) {
                        continue;
                    }
                    let shape = path_shape(path, q);
                    let first = template_for(game, t, &path[0], path.get(1).unwrap_or(q));
                    let ok = *step_ok
                        .entry((t, last.clone(), q.clone()))
                        .or_insert_with(|| feasible(first, &shape, last, q));
                    if !ok {
                        continue;
                    }
                    if *budget == 0 {
                        return Ok(None);
                    }
                    *budget -= 1;
                    let mut drafts = base.clone();
                    drafts[slot] = Some(Draft { template: first, shape });
                    if accept(game, &drafts)? {
                        return Ok(Some(drafts));
                    }
                    let mut p = path.clone();
                    p.push(q.clone());
                    next.push(p);
                }
            }
            frontier[ti] = next;
        }
    }
    Ok(None)
}

/// The smallest path skills found greedily: one path that makes the spec
/// realizable if there is one; otherwise the shortest path that lets the
/// initial states force their way to more system goals, kept, and the same
/// again for the next skill, up to `max_skills`.
pub(crate) fn shortest_paths<M: BddManager>(
    game: &mut Game<M>,
    types: &[usize],
    limits: &Limits,
    max_skills: usize,
    feasible: &mut StepCheck<'_>,
    checks: &mut usize,
) -> Result<Option<Drafts>, RepairError> {
    let starts = reachable_states(game, limits.max_starts)?;
    let mut budget = limits.max_checks;
    let mut base: Drafts = vec![None; game.slots.len()];
    for _ in 0..max_skills.max(1) {
        let mut realizable = |g: &mut Game<M>, d: &Drafts| {
            *checks += 1;
            minimize::realizable(g, d)
        };
        if let Some(d) = first_path(game, types, limits, &starts, feasible, &mut budget, &base, &mut realizable)? {
            return Ok(Some(d));
        }
        let before = goals_forced(game, &base)?;
        let mut better = |g: &mut Game<M>, d: &Drafts| Ok(goals_forced(g, d)? > before);
        match first_path(game, types, limits, &starts, feasible, &mut budget, &base, &mut better)? {
            Some(d) => base = d,
            None => return Ok(None),
        }
    }
    Ok(None)
}

/// How many system goals the initial states can force a visit to.
fn goals_forced<M: BddManager>(game: &Game<M>, drafts: &Drafts) -> Result<usize, RepairError> {
    let (tenv, tsys) = game.transitions(drafts)?;
    let m = game.m();
    let mut n = 0;
    for goal in &game.goals {
        let reach = game.attractor(&tenv, &tsys, goal)?;
        if m.is_false(&m.and(&game.init, &m.not(&reach)?)?) {
            n += 1;
        }
    }
    Ok(n)
}

/// `path` followed by `q`, as a skill starting at the path's first state.
fn path_shape(path: &[CState], q: &CState) -> Shape {
    let mut shape = Shape::default();
    let mut states: Vec<&CState> = path.iter().collect();
    states.push(q);
    if let Some(first) = states.first() {
        shape.init.insert((*first).clone());
    }
    for w in states.windows(2) {
        shape.trans.entry(w[0].clone()).or_default().insert(w[1].clone());
    }
    shape
}

/// Controllable states the robot can be in: the initial ones, then what the
/// existing skills lead to, breadth first.
fn reachable_states<M: BddManager>(game: &Game<M>, cap: usize) -> Result<Vec<CState>, RepairError> {
    let init = game.project(&game.init, &game.c[0])?;
    let mut queue: VecDeque<CState> = game.minterms(&init, &game.c[0], cap)?.into_iter().map(CState).collect();
    let mut seen: BTreeSet<CState> = BTreeSet::new();
    let mut out = Vec::new();
    while let Some(s) = queue.pop_front() {
        if out.len() >= cap {
            break;
        }
        if !seen.insert(s.clone()) {
            continue;
        }
        for shape in &game.original_shapes {
            queue.extend(shape.trans.get(&s).into_iter().flatten().cloned());
        }
        out.push(s);
    }
    Ok(out)
}

/// (x, x') over the controllable inputs: a step a new skill in `slot` may
/// take under the hard assumptions and the repair constraints.
fn step_relation<M: BddManager>(game: &Game<M>, slot: usize) -> Result<M::Bdd, RepairError> {
    let m = game.m();
    let var = game.slots[slot].var;
    let mut f = m.and(&game.env_hard, &game.only(var, 0)?)?;
    f = m.and(&f, &game.nar)?;
    f = m.and(&f, &m.not(&game.stays(None, 0, 1)?)?)?;
    let keep: Vec<u32> = game.c[0].iter().chain(&game.c[1]).copied().collect();
    game.project(&f, &keep)
}

fn successors<M: BddManager>(game: &Game<M>, rel: &M::Bdd, s: &CState) -> Result<Vec<CState>, RepairError> {
    let m = game.m();
    let from = m.and(rel, &game.cstate(s, 0)?)?;
    let proj = game.project(&from, &game.c[1])?;
    Ok(game.minterms(&proj, &game.c[1], 256)?.into_iter().map(CState).collect())
}

/// The existing skill of type `t` whose steps change the same symbols the
/// same way as `p -> q` (so the new skill reads as a variant of it: a new
/// place, a new move); the type's first skill if none does.
fn template_for<M: BddManager>(game: &Game<M>, t: usize, p: &CState, q: &CState) -> VarId {
    let changes = |a: &CState, b: &CState| -> BTreeSet<(usize, bool)> {
        a.0.iter().zip(&b.0).enumerate().filter(|(_, (x, y))| x != y).map(|(i, (_, y))| (i, *y)).collect()
    };
    let want = changes(p, q);
    let mut best: Option<(usize, VarId)> = None;
    for (o, shape) in game.originals.iter().zip(&game.original_shapes) {
        if game.ctx.type_of(*o) != Some(t) {
            continue;
        }
        let score = shape.transitions().map(|(a, b)| changes(a, b).intersection(&want).count()).max().unwrap_or(0);
        if best.is_none_or(|(s, _)| score > s) {
            best = Some((score, *o));
        }
    }
    best.map(|(_, o)| o).or_else(|| game.ctx.types[t].skills.first().copied()).unwrap_or(game.slots[0].var)
}

/// Adapts a [`Feasibility`] hook to [`StepCheck`] through a function that
/// describes a would-be skill.
pub(crate) fn hook_check<'a>(
    feasibility: &'a mut dyn Feasibility,
    describe: impl Fn(VarId, &Shape) -> super::NewSkill + 'a,
) -> impl FnMut(VarId, &Shape, &CState, &CState) -> bool + 'a {
    move |template, shape, p, q| {
        let skill = describe(template, shape);
        let idx = super::path_order(shape).iter().position(|(a, b)| *a == p && *b == q);
        match idx.and_then(|i| skill.steps.get(i)) {
            Some(step) => feasibility.feasible(&skill, step),
            None => false,
        }
    }
}
