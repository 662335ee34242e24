//! Shortest single-skill repairs, found breadth first.
//!
//! Modify-Pre/Post edit copies of existing skills, so they only find new
//! skills that look like an existing one with a state moved; and their
//! choices are random, so a small answer may be missed (the paper's
//! Violation 2 run returned two skills where one does). Before those
//! attempts, repair tries every new skill that is one simple path of
//! controllable states — first of one transition, then two, ... — starting
//! in a state the robot can get to with its existing skills (symbolic
//! reachability in the game, so a route the cone now blocks does not
//! count), with each step allowed by the hard assumptions and constraints
//! from the input states the robot can be in at that point of the path (a
//! skill of the type active, so the frame axioms hold), by
//! `[NOT_ALLOWED_REPAIR]` and by the feasibility hook. A path that fails
//! these can never run, so skipping it loses no answer: Violation 3 of the
//! paper went from 295 realizability checks to 45. The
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
use std::collections::{BTreeMap, BTreeSet};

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

/// A path under construction and the input states (over x) the robot can
/// be in at its last state: what the hard constraints allow after the
/// steps so far, from the states the robot can be in when it starts.
struct Partial<B> {
    path: Vec<CState>,
    inputs: B,
}

/// The shortest one-path additions to `base` (one free slot filled) that
/// `accept` takes, or `None`.
#[allow(clippy::too_many_arguments)]
fn first_path<M: BddManager>(
    game: &mut Game<M>,
    types: &[usize],
    limits: &Limits,
    starts: &Starts<M::Bdd>,
    feasible: &mut StepCheck<'_>,
    budget: &mut usize,
    base: &Drafts,
    accept: &mut Accept<'_, M>,
) -> Result<Option<Drafts>, RepairError> {
    let mut step_ok: BTreeMap<(usize, CState, CState), bool> = BTreeMap::new();
    // Paths per type of the current length; extended one step per level.
    let mut frontier: Vec<Vec<Partial<M::Bdd>>> = Vec::new();
    for _ in types {
        let mut level = Vec::new();
        for s in &starts.states {
            let inputs = game.m().and(&starts.inputs, &game.cstate(s, 0)?)?;
            level.push(Partial { path: vec![s.clone()], inputs });
        }
        frontier.push(level);
    }
    for _len in 1..=limits.max_len {
        for (ti, &t) in types.iter().enumerate() {
            let free = game.slots.iter().zip(base).position(|(s, d)| s.type_idx == t && d.is_none());
            let Some(slot) = free else { continue };
            let rel = step_relation(game, slot)?;
            // Every path one step longer, in the fixed order...
            let mut next = Vec::new();
            let mut candidates = Vec::new();
            for partial in &frontier[ti] {
                let path = &partial.path;
                let Some(last) = path.last() else { continue };
                for (q, inputs) in successors(game, &rel, &partial.inputs)? {
                    if path.contains(&q) {
                        continue;
                    }
                    let shape = path_shape(path, &q);
                    let first = template_for(game, t, &path[0], path.get(1).unwrap_or(&q));
                    let ok = *step_ok
                        .entry((t, last.clone(), q.clone()))
                        .or_insert_with(|| feasible(first, &shape, last, &q));
                    if !ok {
                        continue;
                    }
                    let mut p = path.clone();
                    p.push(q);
                    if !is_restriction(game, base, &shape) {
                        candidates.push((novelty(base, &p), next.len(), first, shape));
                    }
                    next.push(Partial { path: p, inputs });
                }
            }
            // ...checked with the paths through states no other new skill
            // visits first: of equally short answers the one whose routes
            // share the fewest places, so one more obstacle cannot cut
            // them all (Violation 3: out through x1, back through x3).
            candidates.sort_by_key(|(new_states, index, _, _)| (std::cmp::Reverse(*new_states), *index));
            for (_, _, first, shape) in candidates {
                if *budget == 0 {
                    return Ok(None);
                }
                *budget -= 1;
                let mut drafts = base.clone();
                drafts[slot] = Some(Draft { template: first, shape });
                if accept(game, &drafts)? {
                    return Ok(Some(drafts));
                }
            }
            frontier[ti] = next;
        }
    }
    Ok(None)
}

/// States of `path` that no skill in `base` passes through.
pub(crate) fn novelty(base: &Drafts, path: &[CState]) -> usize {
    let used: BTreeSet<&CState> =
        base.iter().flatten().flat_map(|d| d.shape.transitions().flat_map(|(p, q)| [p, q])).collect();
    path.iter().filter(|s| !used.contains(s)).count()
}

/// Whether `shape` only does what an existing skill (or a skill of `base`)
/// already does from the same states, stopping where it stops: adding it
/// gives the robot nothing new (a `place` the robot already has, started
/// from one of its preconditions).
pub(crate) fn is_restriction<M: BddManager>(game: &Game<M>, base: &Drafts, shape: &Shape) -> bool {
    let existing = game.original_shapes.iter().chain(base.iter().flatten().map(|d| &d.shape));
    existing.into_iter().any(|s| {
        shape.init.iter().all(|i| s.init.contains(i))
            && shape.trans.iter().all(|(p, qs)| s.trans.get(p) == Some(qs))
            && shape.finals().iter().all(|f| !s.trans.contains_key(f))
    })
}

/// The smallest path skills found greedily: one path that makes the spec
/// realizable if there is one; otherwise the shortest path that lets the
/// initial states force their way to more system goals, kept, and the same
/// again for the next skill, up to `max_skills`.
pub(crate) fn shortest_paths<M: BddManager>(
    game: &mut Game<M>,
    types: &[usize],
    limits: &Limits,
    warm_start: bool,
    max_skills: usize,
    feasible: &mut StepCheck<'_>,
    checks: &mut usize,
) -> Result<Option<Drafts>, RepairError> {
    let mut budget = limits.max_checks;
    let mut base: Drafts = vec![None; game.slots.len()];
    for _ in 0..max_skills.max(1) {
        let starts = reachable_states(game, &base, limits.max_starts)?;
        // Every candidate adds to `base`: its checks start from base's iterates.
        let below = if warm_start && base.iter().any(Option::is_some) {
            *checks += 1;
            Some(game.iterates(&base)?)
        } else {
            None
        };
        let mut realizable = |g: &mut Game<M>, d: &Drafts| {
            *checks += 1;
            match &below {
                Some(b) => g.realizable_above(d, Some(b), None),
                None => minimize::realizable(g, d),
            }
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
pub(crate) fn goals_forced<M: BddManager>(game: &Game<M>, drafts: &Drafts) -> Result<usize, RepairError> {
    let m = game.m();
    let mut n = 0;
    for reach in game.goal_attractors(drafts)? {
        if m.is_false(&m.and(&game.init, &m.not(&reach)?)?) {
            n += 1;
        }
    }
    Ok(n)
}

/// `path` followed by `q`, as a skill starting at the path's first state.
pub(crate) fn path_shape(path: &[CState], q: &CState) -> Shape {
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

/// Where new skills may start: controllable states the robot can be in
/// with the skills it has (and `drafts`), breadth first from the initial
/// states, and the input states (over x) it can be in at all.
pub(crate) struct Starts<B> {
    pub states: Vec<CState>,
    pub inputs: B,
    /// Every state (over x and y) reachable so.
    pub seen: B,
}

/// A new skill is selected only where the controllable inputs already are
/// one of its initial preconditions, so one that starts anywhere else is
/// never used and cannot change the verdict. Reachability is symbolic,
/// under the whole game, so a skill blocked by a hard constraint (a route
/// through the cone's new region) does not count.
pub(crate) fn reachable_states<M: BddManager>(
    game: &Game<M>,
    drafts: &Drafts,
    cap: usize,
) -> Result<Starts<M::Bdd>, RepairError> {
    let parts = game.transitions_parts(drafts)?;
    let trans = game.m().and(&parts.env, &parts.step)?;
    let mut listed: BTreeSet<CState> = BTreeSet::new();
    let mut states = Vec::new();
    let seen = game.enc.reach_forward(&game.init, &parts.now, &trans, usize::MAX, |frontier| {
        for v in game.cstates(frontier, 0, cap)? {
            if states.len() < cap && listed.insert(v.clone()) {
                states.push(v);
            }
        }
        Ok::<_, RepairError>(states.len() < cap)
    })?;
    let seen = seen.ok_or_else(|| RepairError::Internal("unbounded reachability gave up".into()))?;
    let inputs = game.project(&seen, &game.inputs(0))?;
    Ok(Starts { states, inputs, seen })
}

/// (x, x') over all inputs: a step a new skill in `slot` may take under
/// the hard assumptions and constraints and the repair constraints, moving
/// at least one controllable input.
pub(crate) fn step_relation<M: BddManager>(game: &Game<M>, slot: usize) -> Result<M::Bdd, RepairError> {
    let m = game.m();
    let var = game.slots[slot].var;
    let mut f = m.and(&game.env_hard, &game.only(var, 0)?)?;
    f = m.and(&f, &game.sys_hard)?;
    f = m.and(&f, &game.nar)?;
    f = m.and(&f, &m.not(&game.stays(None, 0, 1)?)?)?;
    let keep: Vec<u32> = game.inputs(0).into_iter().chain(game.inputs(1)).collect();
    game.project(&f, &keep)
}

/// The controllable states one step from the input states `from` (over x),
/// each with the input states (over x) the step can end in.
pub(crate) fn successors<M: BddManager>(
    game: &Game<M>,
    rel: &M::Bdd,
    from: &M::Bdd,
) -> Result<Vec<(CState, M::Bdd)>, RepairError> {
    let m = game.m();
    let image = m.and_exists(from, rel, &game.enc.pre)?;
    let mut out = Vec::new();
    let mut states = game.cstates(&image, 1, 256)?;
    // The state whose first newly true input comes first in the
    // declaration order goes first (`x1` before `x3`), as a user reads them.
    states.sort_by_key(|q| q.0.iter().map(|b| !b).collect::<Vec<bool>>());
    for q in states {
        let there = game.enc.swap(&m.and(&image, &game.cstate(&q, 1)?)?)?;
        out.push((q, there));
    }
    Ok(out)
}

/// The existing skill of type `t` whose steps change the same symbols the
/// same way as `p -> q` (so the new skill reads as a variant of it: a new
/// place, a new move); the type's first skill if none does.
pub(crate) fn template_for<M: BddManager>(game: &Game<M>, t: usize, p: &CState, q: &CState) -> VarId {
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
