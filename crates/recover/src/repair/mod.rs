//! Skill repair (Section IV-C of the paper): find new skills that make an
//! unrealizable (relaxed) spec realizable.
//!
//! The search is env_repair's, made deterministic and minimal:
//!
//! * one BDD manager for the whole repair ([`game`]): the spec is encoded
//!   once, with spare outputs for new skills; env_repair's game (the
//!   controllable predecessor with the "environment must have a legal move"
//!   conjunct, sequential Z update, early exit at the first unreachable
//!   goal) decides where to edit;
//! * Modify-Postconditions and the paper's Modify-Preconditions
//!   ([`modify`]), which moves a waypoint instead of adding a branch, so the
//!   new skill is deterministic;
//! * new skills start as copies of the chain of an existing skill that an
//!   edit touches and never replace it (env_repair's backup copies);
//! * several attempts (seeded `rand_chacha` choices over candidates listed
//!   in variable order, alternating the repair type and which modification
//!   goes first), each minimized ([`minimize`]); the answer is the attempt
//!   with the fewest new skills, then the fewest transitions;
//! * the answer is checked by resynthesizing the spec with the skills added
//!   (cooperative semantics), and a [`Feasibility`] hook may reject
//!   transitions, which become `[NOT_ALLOWED_REPAIR]` constraints for
//!   another round.
//!
//! Library code never prints: progress goes to a [`Progress`].

mod bridge;
pub mod context;
mod game;
mod minimize;
mod modify;
pub mod skills;

pub use context::{SkillContext, SkillType};
pub use skills::{CState, Shape};

use game::{Drafts, Game};
use mend_bdd::{BddManager, BddOptions, OxiddManager};
use mend_logic::{Formula, Origin, Section, Spec};
use mend_synth::SynthError;
use modify::{Kind, Sets};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::fmt;
use std::time::{Duration, Instant};

#[derive(Debug, thiserror::Error)]
pub enum RepairError {
    #[error(transparent)]
    Synth(#[from] SynthError),
    #[error(transparent)]
    Bdd(#[from] mend_bdd::BddError),
    #[error("skill context: {0}")]
    Context(String),
    #[error("repair constraint {section} `{text}`: {why}")]
    Constraint { section: Section, text: String, why: String },
    #[error("gave up: the time limit was reached before any repair was found")]
    Timeout,
    #[error("internal error: {0}")]
    Internal(String),
}

/// Settings. `Default` is what the recovery pipeline uses.
#[derive(Clone, Debug)]
pub struct RepairOptions {
    /// Controllable inputs and skill types; `None`: derived from the frame
    /// axioms ([`SkillContext::derive`]).
    pub context: Option<SkillContext>,
    /// Seed of the first attempt; attempt `k` uses `seed + k`.
    pub seed: u64,
    /// Independent attempts; the best minimized one wins.
    pub attempts: usize,
    /// Modifications per attempt (env_repair's `max_repair_cnt`).
    pub max_modifications: usize,
    /// New skills per type an attempt may create.
    pub max_new_skills: usize,
    /// Start each attempt with Modify-Postconditions (env_repair's `post_first`);
    /// odd rounds of attempts start with the other one.
    pub post_first: bool,
    /// The repair type tried first (env_repair's `mobile_repair`: `"mobile"`);
    /// `None`: the types in the context's order.
    pub prefer_type: Option<String>,
    /// Alternate the repair type between attempts (env_repair's `switch_repair`).
    pub switch_types: bool,
    /// Rounds of feasibility checking.
    pub max_feasibility_rounds: usize,
    /// Candidates listed per modification at most.
    pub candidate_cap: usize,
    /// BDD settings; `None`: sized for the spec ([`game_bdd_options`]).
    pub bdd: Option<BddOptions>,
    /// Check the answer by a full cooperative synthesis of the repaired
    /// spec. A caller that resynthesizes it anyway (the recovery pipeline)
    /// turns this off rather than pay for the same synthesis twice.
    pub verify: bool,
    /// Longest one-skill path tried breadth first before the attempts
    /// (0: none; see `bridge`).
    pub shortest_path_len: usize,
    /// Realizability checks the breadth-first search may spend.
    pub shortest_path_checks: usize,
    /// Start each check's least fixpoints from those of the game it adds
    /// skills to (sound, and several times faster; off only to compare).
    pub warm_start: bool,
    /// Stop starting attempts after this instant (the best found so far is
    /// returned; with none, [`RepairError::Timeout`]).
    pub deadline: Option<Instant>,
}

impl Default for RepairOptions {
    fn default() -> Self {
        RepairOptions {
            context: None,
            seed: 42,
            attempts: 8,
            max_modifications: 40,
            max_new_skills: 3,
            post_first: false,
            prefer_type: None,
            switch_types: true,
            max_feasibility_rounds: 10,
            candidate_cap: 4096,
            shortest_path_len: 3,
            shortest_path_checks: 600,
            warm_start: true,
            bdd: None,
            verify: true,
            deadline: None,
        }
    }
}

/// A state over the controllable inputs: `(name, value)` for each.
#[derive(Clone, Debug, PartialEq, Eq, serde::Serialize)]
pub struct State(pub Vec<(String, bool)>);

impl State {
    /// The inputs that are true.
    pub fn true_inputs(&self) -> Vec<&str> {
        self.0.iter().filter(|(_, v)| *v).map(|(n, _)| n.as_str()).collect()
    }
}

impl fmt::Display for State {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{{{}}}", self.true_inputs().join(", "))
    }
}

/// One transition of a new skill, in words and as states.
#[derive(Clone, Debug, PartialEq, Eq, serde::Serialize)]
pub struct Step {
    pub pre: State,
    pub post: State,
    /// `base: x2 -> x4`, `block: ee -> k0`.
    pub description: String,
}

/// A new skill, in env_repair's skill format plus a readable path.
#[derive(Clone, Debug, PartialEq, Eq, serde::Serialize)]
pub struct NewSkill {
    /// Its output variable in the repaired spec.
    pub name: String,
    /// `mobile`, `manipulation`, ... (the type of the skill it derives from).
    pub skill_type: String,
    /// The existing skill it was derived from.
    pub derived_from: String,
    /// `movebase`, `pickup`, `dropoff`, ...
    pub primitive: String,
    pub initial_preconditions: Vec<State>,
    /// Each waypoint and where the skill may go from it.
    pub intermediate_states: Vec<(State, Vec<State>)>,
    pub final_postconditions: Vec<State>,
    pub steps: Vec<Step>,
    #[serde(skip)]
    pub shape: Shape,
}

impl NewSkill {
    /// The path, one step per line: `base: x2 -> x4`.
    pub fn path(&self) -> Vec<&str> {
        self.steps.iter().map(|s| s.description.as_str()).collect()
    }

    pub fn num_transitions(&self) -> usize {
        self.steps.len()
    }
}

impl fmt::Display for NewSkill {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{} ({} {}, from {}): {}",
            self.name,
            self.skill_type,
            self.primitive,
            self.derived_from,
            self.path().join("; ")
        )
    }
}

#[derive(Clone, Debug, Default, PartialEq, Eq, serde::Serialize)]
pub struct RepairStats {
    pub attempts: usize,
    pub successful_attempts: usize,
    pub modifications: usize,
    pub realizability_checks: usize,
    pub feasibility_rounds: usize,
    pub rejected_transitions: usize,
    #[serde(skip)]
    pub elapsed: Duration,
    /// Time until the spec as given was known to be (un)realizable: the
    /// repair game's encoding and its first check.
    #[serde(skip)]
    pub first_check: Duration,
}

/// Why no skill can repair the spec (the paper's unrecoverable cases).
#[derive(Clone, Debug, PartialEq, Eq, serde::Serialize)]
pub enum Unrecoverable {
    /// The current state already violates hard safety constraints: no new
    /// skill can undo that.
    ViolatesSafety { formulas: Vec<String>, state: Vec<String> },
    /// No combination of edits found made this goal reachable.
    GoalUnreachable { goal_index: usize, goal: String, from_states: Vec<Vec<String>> },
    /// Every goal is reachable somewhere, but not from the initial states.
    InitialNotWinning { from_states: Vec<Vec<String>> },
}

impl fmt::Display for Unrecoverable {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let states =
            |s: &[Vec<String>]| s.iter().map(|x| format!("{{{}}}", x.join(", "))).collect::<Vec<_>>().join(", ");
        match self {
            Unrecoverable::ViolatesSafety { formulas, state } => write!(
                f,
                "the current state {{{}}} already violates the hard safety constraint(s) {}; no new skill can repair that",
                state.join(", "),
                formulas.iter().map(|s| format!("`{s}`")).collect::<Vec<_>>().join(", ")
            ),
            Unrecoverable::GoalUnreachable { goal_index, goal, from_states } => write!(
                f,
                "system liveness #{goal_index} `{goal}` stays unreachable (no new skill found for it) from {}",
                states(from_states)
            ),
            Unrecoverable::InitialNotWinning { from_states } => {
                write!(f, "no new skill found that wins from the initial state(s) {}", states(from_states))
            }
        }
    }
}

#[derive(Clone, Debug)]
pub enum RepairOutcome {
    /// The spec with the new skills added as outputs (realizable). No
    /// skills if the spec was realizable already.
    Repaired {
        skills: Vec<NewSkill>,
        spec: Box<Spec>,
        stats: RepairStats,
    },
    Unrecoverable {
        reason: Unrecoverable,
        stats: RepairStats,
    },
}

/// Accepts or rejects each transition of a proposed skill (the simulator
/// answers with a motion planner).
pub trait Feasibility {
    fn feasible(&mut self, skill: &NewSkill, step: &Step) -> bool;
}

/// Every transition is feasible.
pub struct AcceptAll;

impl Feasibility for AcceptAll {
    fn feasible(&mut self, _: &NewSkill, _: &Step) -> bool {
        true
    }
}

/// What repair is doing, for progress bars.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum ProgressEvent {
    Attempt {
        round: usize,
        attempt: usize,
        of: usize,
    },
    Modification {
        attempt: usize,
        count: usize,
    },
    Minimizing {
        attempt: usize,
    },
    Feasibility {
        round: usize,
        rejected: usize,
    },
    /// Trying one-skill paths of up to `max_len` transitions.
    ShortestPaths {
        max_len: usize,
    },
    Verifying,
}

pub trait Progress {
    fn event(&mut self, e: &ProgressEvent);
}

pub struct NoProgress;

impl Progress for NoProgress {
    fn event(&mut self, _: &ProgressEvent) {}
}

/// Repairs with the default oxidd backend.
pub fn repair(
    spec: &Spec,
    opts: &RepairOptions,
    feasibility: &mut dyn Feasibility,
    progress: &mut dyn Progress,
) -> Result<RepairOutcome, RepairError> {
    repair_with::<OxiddManager>(spec, opts, feasibility, progress)
}

/// Repairs on any BDD backend.
pub fn repair_with<M: BddManager>(
    spec: &Spec,
    opts: &RepairOptions,
    feasibility: &mut dyn Feasibility,
    progress: &mut dyn Progress,
) -> Result<RepairOutcome, RepairError> {
    let start = Instant::now();
    let ctx = match &opts.context {
        Some(c) => c.clone(),
        None => SkillContext::derive(spec)?,
    };
    let mut stats = RepairStats::default();
    let mut work = spec.clone();
    for round in 0..opts.max_feasibility_rounds.max(1) {
        stats.feasibility_rounds = round + 1;
        let out = search::<M>(&work, &ctx, opts, feasibility, progress, &mut stats, round)?;
        let (skills, repaired) = match out {
            Search::Done(skills, spec) => (skills, spec),
            Search::Unrecoverable(reason) => {
                stats.elapsed = start.elapsed();
                return Ok(RepairOutcome::Unrecoverable { reason, stats });
            }
        };
        let mut rejected = Vec::new();
        for s in &skills {
            for (step, (p, q)) in s.steps.iter().zip(path_order(&s.shape)) {
                if !feasibility.feasible(s, step) {
                    rejected.push(skills::forbid(&ctx, p, q));
                }
            }
        }
        progress.event(&ProgressEvent::Feasibility { round, rejected: rejected.len() });
        if rejected.is_empty() {
            stats.elapsed = start.elapsed();
            return Ok(RepairOutcome::Repaired { skills, spec: Box::new(repaired), stats });
        }
        stats.rejected_transitions += rejected.len();
        for f in rejected {
            work.push(
                Section::NotAllowedRepair,
                f,
                Origin::Generated("repair: physically infeasible transition".into()),
            );
        }
    }
    Err(RepairError::Internal(format!(
        "every proposed repair had infeasible transitions after {} rounds",
        opts.max_feasibility_rounds
    )))
}

enum Search {
    Done(Vec<NewSkill>, Spec),
    Unrecoverable(Unrecoverable),
}

/// The repair constraints of the spec, minus the lines that say which
/// symbols of a type stay: each repair type brings its own.
fn constraints(spec: &Spec, ctx: &SkillContext, s: Section) -> Result<Vec<Formula>, RepairError> {
    let type_sets: Vec<std::collections::BTreeSet<mend_logic::VarId>> =
        ctx.types.iter().map(|t| t.symbols.iter().copied().collect()).collect();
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
        // Outputs in a repair constraint (env_repair's `!skill0b`) only
        // froze backup copies; mend never edits existing skills.
        if !skills::inputs_only(spec, &f.formula, 1) {
            continue;
        }
        out.push(f.formula.clone());
    }
    Ok(out)
}

/// Hard safety lines over the current state only that every initial state
/// violates.
fn violated_now<M: BddManager>(game: &Game<M>, spec: &Spec) -> Result<Vec<String>, RepairError> {
    let m = game.m();
    let mut out = Vec::new();
    let mut memo = std::collections::HashMap::new();
    for sec in [Section::SysTransHard, Section::EnvTransHard] {
        for f in spec.lowered().formulas(sec) {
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

struct Solution {
    drafts: Drafts,
    skills: usize,
    transitions: usize,
    attempt: usize,
}

fn search<M: BddManager>(
    spec: &Spec,
    ctx: &SkillContext,
    opts: &RepairOptions,
    feasibility: &mut dyn Feasibility,
    progress: &mut dyn Progress,
    stats: &mut RepairStats,
    round: usize,
) -> Result<Search, RepairError> {
    let start = Instant::now();
    let cc = constraints(spec, ctx, Section::ChangeCons)?;
    let nar = constraints(spec, ctx, Section::NotAllowedRepair)?;
    let bdd = opts.bdd.clone().unwrap_or_else(|| game_bdd_options(spec));
    let mut game: Game<M> = Game::new(spec, ctx, opts.max_new_skills.max(1), &cc, &nar, &bdd)?;
    let empty: Drafts = vec![None; game.slots.len()];

    // A realizable spec needs no repair, whatever its current state: the
    // same answer a synthesis of the spec gives, so a caller may skip its
    // own realizability check and ask repair.
    stats.realizability_checks += 1;
    let realizable = if opts.warm_start { game.decide_floor()? } else { minimize::realizable(&mut game, &empty)? };
    if round == 0 {
        stats.first_check = start.elapsed();
    }
    if realizable {
        return Ok(Search::Done(Vec::new(), spec.clone()));
    }
    let bad = violated_now(&game, spec)?;
    if !bad.is_empty() {
        let state = game.example_states(&game.init.clone(), 1)?.into_iter().next().unwrap_or_default();
        return Ok(Search::Unrecoverable(Unrecoverable::ViolatesSafety { formulas: bad, state }));
    }

    let mut types: Vec<usize> = (0..ctx.types.len()).filter(|t| game.slots.iter().any(|s| s.type_idx == *t)).collect();
    if let Some(p) = opts.prefer_type.as_deref().and_then(|n| ctx.type_index(n)) {
        types.sort_by_key(|t| *t != p);
    }
    if types.is_empty() {
        return Err(RepairError::Context("no skill type has a skill to derive new skills from".into()));
    }
    let mut best: Option<Solution> = None;
    if opts.shortest_path_len > 0 {
        progress.event(&ProgressEvent::ShortestPaths { max_len: opts.shortest_path_len });
        let limits = bridge::Limits {
            max_len: opts.shortest_path_len,
            max_checks: opts.shortest_path_checks,
            max_starts: opts.candidate_cap,
        };
        let mut check = bridge::hook_check(feasibility, |template, shape| {
            let d = game::Draft { template, shape: shape.clone() };
            describe_skill(spec, ctx, "candidate", &d)
        });
        let found = bridge::shortest_paths(
            &mut game,
            &types,
            &limits,
            opts.warm_start,
            opts.max_new_skills,
            &mut check,
            &mut stats.realizability_checks,
        )?;
        if let Some(found) = found {
            let drafts = minimize::minimize(&mut game, found, &mut stats.realizability_checks)?;
            let skills = drafts.iter().flatten().count();
            let transitions = drafts.iter().flatten().map(|d| d.shape.num_transitions()).sum();
            stats.successful_attempts += 1;
            best = Some(Solution { drafts, skills, transitions, attempt: 0 });
        }
    }
    // A one-skill path is as small as the edit search gets (it only finds
    // one-skill answers with at least as many transitions). Several paths
    // are chosen greedily, one goal at a time, and in practice the edit
    // attempts did not beat them (Violation 3 of the paper), so the
    // attempts run only when the paths found nothing.
    let attempts = if best.is_some() { 0 } else { opts.attempts.max(1) };
    for attempt in 0..attempts {
        if opts.deadline.is_some_and(|d| Instant::now() > d) {
            break;
        }
        progress.event(&ProgressEvent::Attempt { round, attempt, of: attempts });
        stats.attempts += 1;
        let t = if opts.switch_types { types[attempt % types.len()] } else { types[0] };
        let flip = (attempt / if opts.switch_types { types.len() } else { 1 }) % 2 == 1;
        let seed = opts.seed.wrapping_add(attempt as u64);
        let Some(found) = run_attempt(&mut game, t, seed, opts.post_first ^ flip, opts, progress, stats, attempt)?
        else {
            continue;
        };
        // Transitions copied from an existing skill are not edits, so a
        // repair constraint added later (an infeasible transition) may
        // still hold in them: such an answer is not one.
        let mut broken = false;
        for d in found.iter().flatten() {
            broken |= game.breaks_nar(&d.shape)?;
        }
        if broken {
            continue;
        }
        progress.event(&ProgressEvent::Minimizing { attempt });
        let drafts = minimize::minimize(&mut game, found, &mut stats.realizability_checks)?;
        stats.successful_attempts += 1;
        let skills = drafts.iter().flatten().count();
        let transitions = drafts.iter().flatten().map(|d| d.shape.num_transitions()).sum();
        let better = best.as_ref().is_none_or(|b| (skills, transitions) < (b.skills, b.transitions));
        if better {
            best = Some(Solution { drafts, skills, transitions, attempt });
        }
    }
    let Some(best) = best else {
        if opts.deadline.is_some_and(|d| Instant::now() > d)
            && stats.successful_attempts == 0
            && stats.attempts < attempts
        {
            return Err(RepairError::Timeout);
        }
        // env_repair's game says which goal is out of reach, and from where.
        let (tenv0, tsys0) = game.transitions(&empty)?;
        let first = game.solve(&tenv0, &tsys0)?;
        let reason = match first.failed_goal {
            Some(j) => {
                let goal = spec
                    .formulas(Section::SysLiveness)
                    .nth(j)
                    .map(|f| game.text(&f.formula))
                    .unwrap_or_else(|| "TRUE".into());
                let w = game.attractor(&tenv0, &tsys0, &first.z)?;
                let losing = game.m().and(&game.init, &game.m().not(&w)?)?;
                let from = if game.m().is_false(&losing) { game.init.clone() } else { losing };
                Unrecoverable::GoalUnreachable { goal_index: j, goal, from_states: game.example_states(&from, 5)? }
            }
            None => unreachable_from_init(&game, spec, &tenv0, &tsys0, &first.z)?,
        };
        return Ok(Search::Unrecoverable(reason));
    };
    let _ = best.attempt;
    progress.event(&ProgressEvent::Verifying);
    let (skills, repaired) = finish(spec, ctx, &game, &best.drafts)?;
    if !opts.verify {
        return Ok(Search::Done(skills, repaired));
    }
    stats.realizability_checks += 1;
    let solved = mend_synth::solve::<M>(
        &repaired,
        mend_synth::SynthOptions { cooperative: true, ..Default::default() },
        &mend_synth::bdd_options_for(&repaired),
    )?;
    if !solved.realizable {
        return Err(RepairError::Internal(
            "the spec with the new skills added is unrealizable although the repair game found it realizable".into(),
        ));
    }
    Ok(Search::Done(skills, repaired))
}

/// BDD settings for the repair game: sized for the spec, with the apply
/// cache at most 2^18 entries. The game's one manager serves every check
/// of a repair, which a cache of 2^16 slowed down several times when
/// repair made hundreds of checks; now that it makes tens (the paper's
/// Violation 3: 51), initialising 2^20 entries cost more than it saved
/// (Violation 3's whole recovery: 88 ms with 2^20, 80 ms with 2^18).
pub fn game_bdd_options(spec: &Spec) -> BddOptions {
    let opts = mend_synth::bdd_options_for(spec);
    let entries = opts.apply_cache_capacity.min(1 << 18);
    opts.with_apply_cache(entries)
}

#[allow(clippy::too_many_arguments)]
fn run_attempt<M: BddManager>(
    game: &mut Game<M>,
    type_idx: usize,
    seed: u64,
    mut post_first: bool,
    opts: &RepairOptions,
    progress: &mut dyn Progress,
    stats: &mut RepairStats,
    attempt: usize,
) -> Result<Option<Drafts>, RepairError> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut drafts: Drafts = vec![None; game.slots.len()];
    for count in 0..=opts.max_modifications {
        let (tenv, tsys) = game.transitions(&drafts)?;
        let res = game.solve(&tenv, &tsys)?;
        if res.failed_goal.is_none() && game.covers_init(&res.z)? {
            stats.realizability_checks += 1;
            if game.cooperative(&tenv, &tsys)? {
                return Ok(Some(drafts));
            }
        }
        if count == opts.max_modifications || opts.deadline.is_some_and(|d| Instant::now() > d) {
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
        stats.modifications += 1;
        progress.event(&ProgressEvent::Modification { attempt, count: count + 1 });
    }
    Ok(None)
}

/// The repaired spec and the skills in words. A new skill is named after
/// the skill it derives from with the next free number (`place3` gives
/// `place4`, as in the paper), so names never collide with existing
/// outputs, including the new skills of earlier recoveries.
fn finish<M: BddManager>(
    spec: &Spec,
    ctx: &SkillContext,
    game: &Game<M>,
    drafts: &Drafts,
) -> Result<(Vec<NewSkill>, Spec), RepairError> {
    let mut names: Vec<String> = Vec::new();
    let ds: Vec<&game::Draft> = drafts.iter().flatten().collect();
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
    let _ = game;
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
fn describe_skill(spec: &Spec, ctx: &SkillContext, name: &str, d: &game::Draft) -> NewSkill {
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
fn path_order(shape: &Shape) -> Vec<(&CState, &CState)> {
    let mut out = Vec::new();
    let mut seen = std::collections::BTreeSet::new();
    let mut queue: std::collections::VecDeque<&CState> = shape.init.iter().collect();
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

/// Why the initial states lose when every goal is reachable somewhere: the
/// first goal the robot cannot force its way to from them.
fn unreachable_from_init<M: BddManager>(
    game: &Game<M>,
    spec: &Spec,
    tenv: &M::Bdd,
    tsys: &M::Bdd,
    z: &M::Bdd,
) -> Result<Unrecoverable, RepairError> {
    let m = game.m();
    for (j, goal) in game.goals.iter().enumerate() {
        let reach = game.attractor(tenv, tsys, goal)?;
        let stuck = m.and(&game.init, &m.not(&reach)?)?;
        if !m.is_false(&stuck) {
            let text = spec
                .formulas(Section::SysLiveness)
                .nth(j)
                .map(|f| game.text(&f.formula))
                .unwrap_or_else(|| "TRUE".into());
            return Ok(Unrecoverable::GoalUnreachable {
                goal_index: j,
                goal: text,
                from_states: game.example_states(&stuck, 5)?,
            });
        }
    }
    let losing = m.and(&game.init, &m.not(z)?)?;
    Ok(Unrecoverable::InitialNotWinning { from_states: game.example_states(&losing, 5)? })
}
