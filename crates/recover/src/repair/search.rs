//! One round of the repair search, phase by phase: encode the spec into
//! the repair game, decide the spec as given, try one-skill paths breadth
//! first, then (when they found nothing) the seeded edit attempts, and
//! finally write the best answer out or explain why there is none.

use super::context::{self, SkillContext};
use super::describe::{describe_skill, finish};
use super::game::{Draft, Drafts, Game};
use super::hooks::{Feasibility, Progress, ProgressEvent};
use super::modify::{Kind, Sets};
use super::options::{game_bdd_options, RepairOptions};
use super::outcome::{NewSkill, RepairError, RepairStats, Unrecoverable};
use super::{bridge, detour, minimize, moves};
use mend_bdd::BddManager;
use mend_logic::{Formula, Section, Spec, VarId};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::collections::BTreeSet;
use std::time::Instant;

/// What one round of the search ends with.
pub(super) enum Search {
    /// The new skills (none: realizable as given) and the spec with them.
    Done(Vec<NewSkill>, Spec),
    /// No repair exists within the search's reach.
    Unrecoverable(Unrecoverable),
}

/// A repair found, with the size it is ranked by.
struct Solution {
    drafts: Drafts,
    skills: usize,
    transitions: usize,
}

impl Solution {
    fn new(drafts: Drafts) -> Self {
        let skills = drafts.iter().flatten().count();
        let transitions = drafts.iter().flatten().map(|d| d.shape.num_transitions()).sum();
        Solution { drafts, skills, transitions }
    }

    /// Fewer new skills, then fewer transitions, than `best` (if any).
    fn beats(&self, best: Option<&Solution>) -> bool {
        best.is_none_or(|b| (self.skills, self.transitions) < (b.skills, b.transitions))
    }
}

/// Whether `deadline` is set and has passed, or the caller asked the
/// search to give up (`mend_synth::interrupt`).
fn past(deadline: Option<Instant>) -> bool {
    deadline.is_some_and(|d| Instant::now() > d) || mend_synth::interrupt::interrupted()
}

/// The state one round of the search shares between its phases.
struct Round<'a, M: BddManager> {
    spec: &'a Spec,
    ctx: &'a SkillContext,
    opts: &'a RepairOptions,
    progress: &'a mut dyn Progress,
    stats: &'a mut RepairStats,
    round: usize,
    game: Game<M>,
}

/// Searches for new skills that make `spec` realizable (round `round` of
/// the feasibility loop; `stats` accumulates over rounds).
pub(super) fn search<M: BddManager>(
    spec: &Spec,
    ctx: &SkillContext,
    opts: &RepairOptions,
    feasibility: &mut dyn Feasibility,
    progress: &mut dyn Progress,
    stats: &mut RepairStats,
    round: usize,
) -> Result<Search, RepairError> {
    let start = Instant::now();
    let game = encode::<M>(spec, ctx, opts)?;
    let mut r = Round { spec, ctx, opts, progress, stats, round, game };
    if let Some(answer) = r.decide_as_given(start)? {
        return Ok(answer);
    }
    let types = r.repair_types()?;
    // With the workspace's moves, detours over them are the answer: the
    // bridge's few-step paths are among them, and Modify's edits need
    // not be moves at all.
    let explicit = opts.moves.is_some();
    let mut best = if opts.shortest_path_len > 0 && !explicit { r.shortest_paths(&types, feasibility)? } else { None };
    if best.is_none() && opts.detour_candidates > 0 {
        best = r.detours(&types, feasibility)?;
    }
    // A one-skill path is as small as the edit search gets (it only finds
    // one-skill answers with at least as many transitions). Several paths
    // are chosen greedily, one goal at a time, and in practice the edit
    // attempts did not beat them (Violation 3 of the paper), so the
    // attempts run only when the paths found nothing.
    let attempts = if best.is_some() || explicit { 0 } else { opts.attempts.max(1) };
    r.edit_attempts(&types, attempts, &mut best)?;
    match best {
        Some(best) => r.write_out(&best),
        None => r.explain_failure(attempts),
    }
}

/// The repair game of `spec` with its repair constraints.
fn encode<M: BddManager>(spec: &Spec, ctx: &SkillContext, opts: &RepairOptions) -> Result<Game<M>, RepairError> {
    let cc = constraints(spec, ctx, Section::ChangeCons)?;
    let nar = constraints(spec, ctx, Section::NotAllowedRepair)?;
    let bdd = opts.bdd.clone().unwrap_or_else(|| game_bdd_options(spec));
    let mut game = Game::new(spec, ctx, opts.max_new_skills.max(1), &cc, &nar, &bdd, opts.binary_codes)?;
    game.cooperative = opts.cooperative;
    Ok(game)
}

/// The repair constraints of the spec, minus the lines that say which
/// symbols of a type stay: each repair type brings its own.
fn constraints(spec: &Spec, ctx: &SkillContext, s: Section) -> Result<Vec<Formula>, RepairError> {
    let type_sets: Vec<BTreeSet<VarId>> = ctx.types.iter().map(|t| t.symbols.iter().copied().collect()).collect();
    let mut out = Vec::new();
    for f in spec.lowered().formulas(s) {
        let text = || mend_logic::print::formula_to_structured(&f.formula, &spec.vars);
        if let Some(stay) = context::stay_set(&f.formula) {
            if type_sets.len() > 1 && type_sets.contains(&stay) {
                continue;
            }
        }
        if f.formula.max_primes() > 1 {
            return Err(RepairError::Constraint {
                section: s,
                text: text(),
                why: "double-primed variables in repair constraints are not supported".into(),
            });
        }
        out.push(f.formula.clone());
    }
    Ok(out)
}

impl<M: BddManager> Round<'_, M> {
    /// Decides the spec without new skills: `Some` when that already
    /// answers (realizable, or broken beyond repair in its current state).
    fn decide_as_given(&mut self, start: Instant) -> Result<Option<Search>, RepairError> {
        // A realizable spec needs no repair, whatever its current state: the
        // same answer a synthesis of the spec gives, so a caller may skip its
        // own realizability check and ask repair.
        self.stats.realizability_checks += 1;
        let realizable = if self.opts.warm_start {
            self.game.decide_floor()?
        } else {
            let empty: Drafts = vec![None; self.game.slots.len()];
            minimize::realizable(&mut self.game, &empty)?
        };
        if self.round == 0 {
            self.stats.first_check = start.elapsed();
        }
        if realizable {
            return Ok(Some(Search::Done(Vec::new(), self.spec.clone())));
        }
        let bad = self.violated_now()?;
        if bad.is_empty() {
            return Ok(None);
        }
        let game = &self.game;
        let state = game.example_states(&game.init, 1)?.into_iter().next().unwrap_or_default();
        Ok(Some(Search::Unrecoverable(Unrecoverable::ViolatesSafety { formulas: bad, state })))
    }

    /// Hard safety lines over the current state only that every initial
    /// state violates.
    fn violated_now(&self) -> Result<Vec<String>, RepairError> {
        let game = &self.game;
        let m = game.m();
        let mut out = Vec::new();
        let mut memo = mend_logic::NodeMap::default();
        for sec in [Section::SysTransHard, Section::EnvTransHard] {
            for f in self.spec.lowered().formulas(sec) {
                if f.formula.max_primes() > 0 {
                    continue;
                }
                let b = game.enc.formula(&f.formula, &mut memo)?;
                if m.is_false(&m.and(&game.init, &b)?) {
                    out.push(game.text(&f.formula));
                }
            }
        }
        Ok(out)
    }

    /// The skill types that have a skill to derive from, the preferred one
    /// first.
    fn repair_types(&self) -> Result<Vec<usize>, RepairError> {
        let slots = &self.game.slots;
        let mut types: Vec<usize> =
            (0..self.ctx.types.len()).filter(|t| slots.iter().any(|s| s.type_idx == *t)).collect();
        if let Some(p) = self.opts.prefer_type.as_deref().and_then(|n| self.ctx.type_index(n)) {
            types.sort_by_key(|t| *t != p);
        }
        if types.is_empty() {
            return Err(RepairError::Context("no skill type has a skill to derive new skills from".into()));
        }
        Ok(types)
    }

    /// The breadth-first search for one-skill paths, minimized.
    fn shortest_paths(
        &mut self,
        types: &[usize],
        feasibility: &mut dyn Feasibility,
    ) -> Result<Option<Solution>, RepairError> {
        let opts = self.opts;
        self.progress.event(&ProgressEvent::ShortestPaths { max_len: opts.shortest_path_len });
        let limits = bridge::Limits {
            max_len: opts.shortest_path_len,
            max_checks: opts.shortest_path_checks,
            max_starts: opts.candidate_cap,
        };
        let (spec, ctx) = (self.spec, self.ctx);
        let mut check = bridge::hook_check(feasibility, |template, shape| {
            let d = Draft { template, shape: shape.clone() };
            describe_skill(spec, ctx, "candidate", &d)
        });
        let checks = &mut self.stats.realizability_checks;
        let found = bridge::shortest_paths(
            &mut self.game,
            types,
            &limits,
            opts.warm_start,
            opts.max_new_skills,
            &mut check,
            checks,
        )?;
        let Some(found) = found else { return Ok(None) };
        let drafts = minimize::minimize(&mut self.game, found, checks)?;
        self.stats.successful_attempts += 1;
        Ok(Some(Solution::new(drafts)))
    }

    /// The detour search over the allowed moves, minimized.
    fn detours(&mut self, types: &[usize], feasibility: &mut dyn Feasibility) -> Result<Option<Solution>, RepairError> {
        let opts = self.opts;
        self.progress.event(&ProgressEvent::Detours);
        let moves = match &opts.moves {
            Some(mv) => Some(moves::relation(&self.game, mv)?),
            None => None,
        };
        let (spec, ctx) = (self.spec, self.ctx);
        let mut check = bridge::hook_check(feasibility, |template, shape| {
            let d = Draft { template, shape: shape.clone() };
            describe_skill(spec, ctx, "candidate", &d)
        });
        let checks = &mut self.stats.realizability_checks;
        let mut search = detour::Detours {
            types,
            limits: detour::Limits {
                max_candidates: opts.detour_candidates,
                max_checks: opts.shortest_path_checks,
                max_starts: opts.candidate_cap,
            },
            warm_start: opts.warm_start,
            max_skills: opts.max_new_skills,
            // With explicit moves the hook confirms the answer afterwards.
            feasible: if moves.is_some() { None } else { Some(&mut check) },
            checks,
        };
        let Some(found) = search.search(&mut self.game, moves.as_ref())? else { return Ok(None) };
        // Each detour is a shortest path already (a shorter one from any
        // stuck state was tried before it), so only whole skills are
        // dropped: shortening an end costs a check per step of a path of
        // tens of steps and finds nothing.
        let drafts = minimize::drop_unneeded(&mut self.game, found, &mut self.stats.realizability_checks)?;
        self.stats.successful_attempts += 1;
        Ok(Some(Solution::new(drafts)))
    }

    /// `attempts` seeded edit attempts, each minimized; `best` keeps the
    /// smallest answer.
    fn edit_attempts(
        &mut self,
        types: &[usize],
        attempts: usize,
        best: &mut Option<Solution>,
    ) -> Result<(), RepairError> {
        let opts = self.opts;
        for attempt in 0..attempts {
            if past(opts.deadline) {
                break;
            }
            self.progress.event(&ProgressEvent::Attempt { round: self.round, attempt, of: attempts });
            self.stats.attempts += 1;
            let t = if opts.switch_types { types[attempt % types.len()] } else { types[0] };
            let flip = (attempt / if opts.switch_types { types.len() } else { 1 }) % 2 == 1;
            let seed = opts.seed.wrapping_add(attempt as u64);
            let Some(found) = self.run_attempt(t, seed, opts.post_first ^ flip, attempt)? else {
                continue;
            };
            // Transitions copied from an existing skill are not edits, so a
            // repair constraint added later (an infeasible transition) may
            // still hold in them: such an answer is not one.
            let mut broken = false;
            for d in found.iter().flatten() {
                broken |= self.game.breaks_nar(&d.shape)?;
            }
            if broken {
                continue;
            }
            self.progress.event(&ProgressEvent::Minimizing { attempt });
            let drafts = minimize::minimize(&mut self.game, found, &mut self.stats.realizability_checks)?;
            self.stats.successful_attempts += 1;
            let solution = Solution::new(drafts);
            if solution.beats(best.as_ref()) {
                *best = Some(solution);
            }
        }
        Ok(())
    }

    /// One attempt: edits of skills of type `type_idx` until the game is
    /// won (the drafts then) or no edit applies (`None`).
    fn run_attempt(
        &mut self,
        type_idx: usize,
        seed: u64,
        mut post_first: bool,
        attempt: usize,
    ) -> Result<Option<Drafts>, RepairError> {
        let opts = self.opts;
        let game = &mut self.game;
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut drafts: Drafts = vec![None; game.slots.len()];
        for count in 0..=opts.max_modifications {
            let (tenv, tsys) = game.transitions(&drafts)?;
            let res = game.solve(&tenv, &tsys)?;
            if res.failed_goal.is_none() && game.covers_init(&res.z)? {
                self.stats.realizability_checks += 1;
                if game.cooperative(&tenv, &tsys)? {
                    return Ok(Some(drafts));
                }
            }
            if count == opts.max_modifications || past(opts.deadline) {
                break;
            }
            let w = game.attractor(&tenv, &tsys, &res.z)?;
            let tsys_nh = game.skill_relations(&drafts)?.1;
            let sets = Sets { game, tenv, tsys, tsys_nh, w, type_idx, cap: opts.candidate_cap };
            let order = if post_first { [Kind::Post, Kind::Pre] } else { [Kind::Pre, Kind::Post] };
            let mut changed = None;
            for kind in order {
                if sets.modify(kind, &mut drafts, &mut rng)? {
                    changed = Some(kind);
                    break;
                }
            }
            let Some(kind) = changed else { return Ok(None) };
            // env_repair alternates: after a successful edit the other kind goes first.
            post_first = kind == Kind::Pre;
            self.stats.modifications += 1;
            self.progress.event(&ProgressEvent::Modification { attempt, count: count + 1 });
        }
        Ok(None)
    }

    /// The skills in words and the repaired spec, checked by a cooperative
    /// synthesis when [`RepairOptions::verify`] asks for it.
    fn write_out(&mut self, best: &Solution) -> Result<Search, RepairError> {
        self.progress.event(&ProgressEvent::Verifying);
        let (skills, repaired) = finish(self.spec, self.ctx, &best.drafts)?;
        if !self.opts.verify {
            return Ok(Search::Done(skills, repaired));
        }
        self.stats.realizability_checks += 1;
        let solved = mend_synth::solve::<M>(
            &repaired,
            mend_synth::SynthOptions { cooperative: self.opts.cooperative, ..Default::default() },
            &mend_synth::bdd_options_for(&repaired),
        )?;
        if !solved.realizable {
            return Err(RepairError::Internal(
                "the spec with the new skills added is unrealizable although the repair game found it realizable"
                    .into(),
            ));
        }
        Ok(Search::Done(skills, repaired))
    }

    /// No attempt found a repair: a timeout if the deadline cut the
    /// attempts short, else the goal env_repair's game says is out of
    /// reach, and from where.
    fn explain_failure(&self, attempts: usize) -> Result<Search, RepairError> {
        if past(self.opts.deadline) && self.stats.successful_attempts == 0 && self.stats.attempts < attempts {
            return Err(RepairError::Timeout);
        }
        let game = &self.game;
        let empty: Drafts = vec![None; game.slots.len()];
        let (tenv0, tsys0) = game.transitions(&empty)?;
        let first = game.solve(&tenv0, &tsys0)?;
        // A goal the robot cannot force its way to from where it starts is
        // the reason a user can act on; the goal whose fixpoint happened to
        // fail last can be one the robot already stands in.
        let reason = match (self.unreachable_from_init(&tenv0, &tsys0)?, first.failed_goal) {
            (Some(reason), _) => reason,
            (None, Some(j)) => {
                let w = game.attractor(&tenv0, &tsys0, &first.z)?;
                let losing = game.m().and(&game.init, &game.m().not(&w)?)?;
                let from = if game.m().is_false(&losing) { game.init.clone() } else { losing };
                self.goal_unreachable(j, &from)?
            }
            (None, None) => {
                let losing = game.m().and(&game.init, &game.m().not(&first.z)?)?;
                Unrecoverable::InitialNotWinning { from_states: game.example_states(&losing, 5)? }
            }
        };
        Ok(Search::Unrecoverable(reason))
    }

    /// The first goal the robot cannot force its way to from the initial
    /// states, if there is one.
    fn unreachable_from_init(&self, tenv: &M::Bdd, tsys: &M::Bdd) -> Result<Option<Unrecoverable>, RepairError> {
        let game = &self.game;
        let m = game.m();
        for (j, goal) in game.goals.iter().enumerate() {
            let reach = game.attractor(tenv, tsys, goal)?;
            let stuck = m.and(&game.init, &m.not(&reach)?)?;
            if !m.is_false(&stuck) {
                return self.goal_unreachable(j, &stuck).map(Some);
            }
        }
        Ok(None)
    }

    /// System liveness goal `j` is out of reach from the states `from`.
    fn goal_unreachable(&self, j: usize, from: &M::Bdd) -> Result<Unrecoverable, RepairError> {
        let goal = self
            .spec
            .formulas(Section::SysLiveness)
            .nth(j)
            .map(|f| self.game.text(&f.formula))
            .unwrap_or_else(|| "TRUE".into());
        Ok(Unrecoverable::GoalUnreachable { goal_index: j, goal, from_states: self.game.example_states(from, 5)? })
    }
}
