//! Detours: new skills of any length, found as shortest paths over the
//! steps a new skill may take (the allowed moves when the caller gives
//! them, else every step the hard constraints allow).
//!
//! The bridge search (`bridge`) enumerates every simple path of up to a
//! few steps and asks the game about each; a workspace of tens of regions
//! needs detours of five steps and more, which that cannot reach. Here the
//! game says where a path must start and end instead: for the first
//! system goal that some state the robot can reach cannot force a visit
//! to, the sources are those stuck states and the targets the controllable
//! states from which the goal can be forced (its attractor). A search
//! breadth first from all sources at once (Dijkstra on lengths, then on
//! how many states the path shares with the new skills before it, so two
//! routes share the fewest regions) lists paths to targets shortest first;
//! the first that makes the spec realizable is the answer, else the
//! shortest that lets more reachable states force the goal is kept and
//! the next skill is searched for the same way (a strip blocked in the
//! middle needs one detour out and one back). Every step of every path is
//! an allowed move, so with the workspace's moves the first proposal is
//! physically possible and the feasibility hook is asked only to confirm.
//! The order is fixed (costs, then discovery in variable order), so the
//! answer is deterministic.

use super::bridge::{is_restriction, path_shape, reachable_states, step_relation, successors, template_for, StepCheck};
use super::game::{Draft, Drafts, Game};
use super::skills::CState;
use super::{minimize, RepairError};
use mend_bdd::BddManager;
use mend_synth::decide::Iterates;
use std::cmp::Reverse;
use std::collections::{BTreeMap, BTreeSet, BinaryHeap};

/// Search limits.
pub(crate) struct Limits {
    /// Paths listed per goal and skill type.
    pub max_candidates: usize,
    /// Realizability checks the search may spend.
    pub max_checks: usize,
    /// Reachable controllable states listed at most.
    pub max_starts: usize,
}

/// What the search needs besides the game.
pub(crate) struct Detours<'a, 'b> {
    pub types: &'a [usize],
    pub limits: Limits,
    pub warm_start: bool,
    pub max_skills: usize,
    /// The hook, asked per step while searching (only without explicit
    /// moves: with them the proposal is confirmed afterwards).
    pub feasible: Option<&'a mut StepCheck<'b>>,
    pub checks: &'a mut usize,
}

/// A path in the search, with the input states (over x) the robot can be
/// in at its last state.
struct Node<B> {
    source: usize,
    path: Vec<CState>,
    inputs: B,
}

/// What one goal's search gives: an answer, or the addition to keep.
enum Found {
    Realizable(Drafts),
    Better(Drafts),
    Nothing,
}

impl Detours<'_, '_> {
    /// The new skills, or `None` when no detour helps. `moves` is the
    /// allowed-moves relation (over x and the controllable x').
    pub(crate) fn search<M: BddManager>(
        &mut self,
        game: &mut Game<M>,
        moves: Option<&M::Bdd>,
    ) -> Result<Option<Drafts>, RepairError> {
        let mut base: Drafts = vec![None; game.slots.len()];
        let mut budget = self.limits.max_checks;
        for _ in 0..self.max_skills.max(1) {
            match self.next_skill(game, moves, &base, &mut budget)? {
                Found::Realizable(d) => return Ok(Some(d)),
                Found::Better(d) => base = d,
                Found::Nothing => return Ok(None),
            }
        }
        Ok(None)
    }

    /// One more skill on top of `base`, for the first goal that helps.
    ///
    /// A new skill starts where no skill runs, so the states stuck for a
    /// goal while the robot stands idle are searched from first, for every
    /// goal, before the others. The states half way along an existing
    /// skill's route are stuck too and give the shortest paths, but no
    /// skill can start there: searched first they used up the candidates
    /// before any path from where the robot stands idle (a 20 x 2 strip
    /// ended unrecoverable), and on a 10 x 10 grid they cost 17 checks
    /// before the next goal's idle states gave the answer.
    fn next_skill<M: BddManager>(
        &mut self,
        game: &mut Game<M>,
        moves: Option<&M::Bdd>,
        base: &Drafts,
        budget: &mut usize,
    ) -> Result<Found, RepairError> {
        let starts = reachable_states(game, base, self.limits.max_starts)?;
        let below = if self.warm_start && base.iter().any(Option::is_some) {
            *self.checks += 1;
            Some(game.iterates(base)?)
        } else {
            None
        };
        // Goal by goal, so that only the goals up to the first a detour
        // helps have their attractor computed (each is a fixpoint).
        let mut views: Vec<Option<GoalView<M::Bdd>>> = (0..game.goals.len()).map(|_| None).collect();
        for idle_only in [true, false] {
            for (j, slot) in views.iter_mut().enumerate() {
                if slot.is_none() {
                    *slot = Some(goal_view(game, base, &starts.seen, j)?);
                }
                let Some(view) = slot.as_ref() else { continue };
                let m = game.m();
                if m.is_false(&view.stuck) {
                    continue;
                }
                let from = match (idle_only, m.is_false(&view.idle)) {
                    (true, true) => continue,
                    (true, false) => &view.idle,
                    (false, false) if view.idle == view.stuck => continue,
                    (false, _) => &view.stuck,
                };
                let sources = stuck_sources(game, &starts.states, from)?;
                let ctx = GoalSearch { j, view, sources: &sources, seen: &starts.seen, below: below.as_ref() };
                match self.search_sources(game, moves, base, budget, &ctx)? {
                    Found::Nothing => {}
                    found => return Ok(found),
                }
            }
        }
        Ok(Found::Nothing)
    }

    /// Paths of each type from `ctx.sources` to goal `ctx.j`'s attractor,
    /// shortest first: the first that makes the spec realizable, else the
    /// one that lets the most reachable states force the goal (the
    /// shortest of those).
    fn search_sources<M: BddManager>(
        &mut self,
        game: &mut Game<M>,
        moves: Option<&M::Bdd>,
        base: &Drafts,
        budget: &mut usize,
        ctx: &GoalSearch<'_, M::Bdd>,
    ) -> Result<Found, RepairError> {
        for &t in self.types {
            let free = game.slots.iter().zip(base).position(|(s, d)| s.type_idx == t && d.is_none());
            let Some(slot) = free else { continue };
            let mut rel = step_relation(game, slot)?;
            if let Some(mv) = moves {
                rel = game.m().and(&rel, mv)?;
            }
            let paths = self.paths(game, t, &rel, ctx.sources, &ctx.view.targets, base)?;
            // The addition kept is the one that lets the most reachable
            // states force the goal, the shortest among those: shortest
            // alone, a one-step skill home from where the robot was
            // stopped beat the route back from the far end, which also
            // serves that state, and the slots ran out (a 10 x 10 grid).
            let mut better: Option<(f64, Drafts)> = None;
            for path in paths {
                if *budget == 0 {
                    break;
                }
                *budget -= 1;
                let Some((last, rest)) = path.split_last() else { continue };
                let shape = path_shape(rest, last);
                let template = template_for(game, t, &path[0], &path[1]);
                let mut drafts = base.clone();
                drafts[slot] = Some(Draft { template, shape });
                *self.checks += 1;
                let ok = match ctx.below {
                    Some(b) => game.realizable_above(&drafts, Some(b), None)?,
                    None => minimize::realizable(game, &drafts)?,
                };
                if ok {
                    return Ok(Found::Realizable(drafts));
                }
                let a_new = &game.goal_attractor(&drafts, ctx.j)?;
                let m = game.m();
                let forced = m.and(ctx.seen, a_new)?;
                let before = &ctx.view.forced;
                if forced != *before && m.is_false(&m.and(before, &m.not(&forced)?)?) {
                    let count = game.enc.count_states(&forced)?;
                    if better.as_ref().is_none_or(|(c, _)| count > *c) {
                        better = Some((count, drafts));
                    }
                }
            }
            if let Some((_, d)) = better {
                return Ok(Found::Better(d));
            }
        }
        Ok(Found::Nothing)
    }

    /// Paths of type `t` from `sources` to a state of `targets` (over the
    /// controllable x), shortest first, at most `max_candidates`.
    fn paths<M: BddManager>(
        &mut self,
        game: &Game<M>,
        t: usize,
        rel: &M::Bdd,
        sources: &[(CState, M::Bdd)],
        targets: &M::Bdd,
        base: &Drafts,
    ) -> Result<Vec<Vec<CState>>, RepairError> {
        let m = game.m();
        let used: BTreeSet<CState> = base
            .iter()
            .flatten()
            .flat_map(|d| d.shape.transitions().flat_map(|(p, q)| [p.clone(), q.clone()]))
            .collect();
        let mut nodes: Vec<Node<M::Bdd>> = Vec::new();
        let mut heap = BinaryHeap::new();
        for (k, (s, inputs)) in sources.iter().enumerate() {
            heap.push(Reverse((0usize, usize::from(used.contains(s)), nodes.len())));
            nodes.push(Node { source: k, path: vec![s.clone()], inputs: inputs.clone() });
        }
        // Each source searches on its own (a state one source reaches first
        // may still start or continue another's best path), all in one
        // queue so that paths come out shortest first across sources.
        let mut done: BTreeSet<(usize, CState)> = BTreeSet::new();
        let mut step_ok: BTreeMap<(CState, CState), bool> = BTreeMap::new();
        let mut out = Vec::new();
        while let Some(Reverse((len, shared, i))) = heap.pop() {
            let Some(last) = nodes[i].path.last().cloned() else { continue };
            let source = nodes[i].source;
            if !done.insert((source, last.clone())) {
                continue;
            }
            if len > 0 && !m.is_false(&m.and(targets, &game.cstate(&last, 0)?)?) {
                let (end, rest) = nodes[i].path.split_last().unwrap_or((&last, &[]));
                if !is_restriction(game, base, &path_shape(rest, end)) {
                    out.push(nodes[i].path.clone());
                    if out.len() >= self.limits.max_candidates {
                        break;
                    }
                }
            }
            for (q, inputs) in successors(game, rel, &nodes[i].inputs)? {
                if done.contains(&(source, q.clone())) {
                    continue;
                }
                let path = &nodes[i].path;
                if let Some(check) = self.feasible.as_deref_mut() {
                    let shape = path_shape(path, &q);
                    let template = template_for(game, t, &path[0], path.get(1).unwrap_or(&q));
                    let ok =
                        *step_ok.entry((last.clone(), q.clone())).or_insert_with(|| check(template, &shape, &last, &q));
                    if !ok {
                        continue;
                    }
                }
                let mut p = path.clone();
                p.push(q.clone());
                heap.push(Reverse((len + 1, shared + usize::from(used.contains(&q)), nodes.len())));
                nodes.push(Node { source, path: p, inputs });
            }
        }
        Ok(out)
    }
}

/// What the search needs to know of one system goal under the drafts so
/// far, over the reachable states.
struct GoalView<B> {
    /// Reachable states that force a visit to the goal.
    forced: B,
    /// Reachable states that cannot.
    stuck: B,
    /// The stuck states where no skill runs.
    idle: B,
    /// The controllable states (over x) where a new skill may end: the
    /// goal's attractor where no skill runs. A state half way along an
    /// existing skill's route forces the goal only while that skill runs,
    /// and no skill can be resumed there (on a 10 x 10 grid, 64 paths to
    /// such states were checked before one that reaches the goal's table).
    targets: B,
}

/// One goal's search from one set of stuck states.
struct GoalSearch<'a, B> {
    j: usize,
    view: &'a GoalView<B>,
    sources: &'a [(CState, B)],
    seen: &'a B,
    /// The iterates of the game with the drafts so far, to start checks from.
    below: Option<&'a Iterates<B>>,
}

/// Goal `j`'s view under `base` (`seen`: the reachable states).
fn goal_view<M: BddManager>(
    game: &Game<M>,
    base: &Drafts,
    seen: &M::Bdd,
    j: usize,
) -> Result<GoalView<M::Bdd>, RepairError> {
    let a = game.goal_attractor(base, j)?;
    let m = game.m();
    let idle_now = game.none_active(0)?;
    let stuck = m.and(seen, &m.not(&a)?)?;
    Ok(GoalView {
        forced: m.and(seen, &a)?,
        idle: m.and(&stuck, &idle_now)?,
        targets: game.project(&m.and(&a, &idle_now)?, game.c(0))?,
        stuck,
    })
}

/// The listed reachable states in `stuck` (over x and y), each with the
/// input states (over x) the robot can be stuck in there.
fn stuck_sources<M: BddManager>(
    game: &Game<M>,
    states: &[CState],
    stuck: &M::Bdd,
) -> Result<Vec<(CState, M::Bdd)>, RepairError> {
    let m = game.m();
    let mut out = Vec::new();
    for s in states {
        let here = m.and(stuck, &game.cstate(s, 0)?)?;
        if !m.is_false(&here) {
            out.push((s.clone(), game.project(&here, &game.inputs(0))?));
        }
    }
    Ok(out)
}
