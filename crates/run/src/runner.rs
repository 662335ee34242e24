//! Algorithm 1 of the paper: execute the strategy, check every observed step
//! against the environment assumptions, and on a violation stop, recover
//! (relax, repair, resynthesize) and go on from the current state with the
//! goal the robot was pursuing.

use crate::events::{EventKind, NewSkillRecord, SkillDefinition, ViolatedAssumption};
use crate::feasible::{world_state, RobotFeasibility};
use crate::robot::{Robot, SkillStatus};
use mend_logic::{Assignment, Entry, Formula, Origin, Section, Spec, SpecFormula, VarKind};
use mend_recover::repair::{NewSkill, NoProgress};
use mend_recover::{Monitor, Recovery, RecoveryConfig, RecoveryOutcome, Scope, StrategyTracker, Triplet};
use mend_synth::Strategy;
use mend_world::{InputState, Primitive, Scenario, Skill, Step};
use std::collections::{BTreeMap, BTreeSet};
use std::path::PathBuf;

#[derive(Debug, thiserror::Error)]
pub enum RunError {
    #[error("the scenario: {0}")]
    World(#[from] mend_world::WorldError),
    #[error("synthesis: {0}")]
    Synth(#[from] mend_synth::SynthError),
    #[error("the scenario's spec is unrealizable: its task cannot be guaranteed even before anything goes wrong")]
    Unrealizable,
    #[error("no strategy node starts in the observed state {0}")]
    NoInitialNode(String),
    #[error("recovery: {0}")]
    Recovery(#[from] mend_recover::RecoveryError),
    #[error("strategy: {0}")]
    Track(#[from] mend_recover::TrackError),
    #[error("monitor: {0}")]
    Monitor(#[from] mend_recover::MonitorError),
    #[error("the robot: {0}")]
    Robot(#[from] crate::robot::RobotError),
    #[error("the first reading of the sensors failed: {0}")]
    FirstReading(crate::robot::ReadingError),
    #[error("writing the spec: {0}")]
    Write(#[from] crate::log::LogError),
    #[error("{0}")]
    Other(String),
}

#[derive(Clone, Debug)]
pub struct RunOptions {
    /// Stop after this much robot time, seconds.
    pub until_time: f64,
    /// Stop after this many completed task cycles (every system goal met).
    pub cycles: Option<u64>,
    /// Written (atomically) after every recovery: the spec with every repair so far.
    pub spec_out: Option<PathBuf>,
    pub recovery: RecoveryConfig,
    /// Restarts of a skill that failed before giving up on it.
    pub max_retries: u32,
    /// Consecutive failed readings tolerated before the run stops.
    pub max_bad_readings: u32,
    /// Go on from an earlier run: its last repaired spec and the skills its
    /// repairs added (instead of compiling the scenario afresh).
    pub resume: Option<Resume>,
}

#[derive(Clone, Debug)]
pub struct Resume {
    pub spec: Spec,
    pub skills: Vec<Skill>,
}

impl Default for RunOptions {
    fn default() -> Self {
        RunOptions {
            until_time: 600.0,
            cycles: None,
            spec_out: None,
            recovery: RecoveryConfig::default(),
            max_retries: 2,
            max_bad_readings: 50,
            resume: None,
        }
    }
}

#[derive(Clone, Debug, PartialEq, Eq)]
pub enum RunStatus {
    /// The requested cycles were completed.
    Done,
    /// The time limit was reached.
    TimeLimit,
    Unrecoverable(String),
}

#[derive(Clone, Debug)]
pub struct RunSummary {
    pub status: RunStatus,
    pub cycles: u64,
    pub violations: usize,
    /// Wall time of each recovery, seconds.
    pub recovery_seconds: Vec<f64>,
    pub spec: Spec,
}

/// The state of the loop between steps.
struct Control {
    spec: Spec,
    strategy: Strategy,
    monitor: Monitor,
    node: usize,
    /// Inputs of the current node.
    x: Vec<bool>,
    /// Skill last started and whether the strategy still asks for it.
    started: Option<String>,
    retries: u32,
    /// A violating reading waits one more reading to be confirmed, so a one
    /// step flicker of a sensor does not set off a recovery.
    pending: Option<Vec<bool>>,
    goals_met: BTreeSet<String>,
    /// Goals that held on the last step: a goal that keeps holding (the
    /// robot waiting at its goal) is met once, not on every step.
    goals_holding: BTreeSet<String>,
    cycles: u64,
}

pub fn run<R: Robot>(
    scenario: &Scenario,
    robot: &mut R,
    options: &RunOptions,
    emit: &mut dyn FnMut(f64, EventKind),
) -> Result<RunSummary, RunError> {
    let first = robot.inputs().map_err(RunError::FirstReading)?;
    let mut skills: BTreeMap<String, Skill> = scenario.skills.iter().map(|s| (s.name.clone(), s.clone())).collect();
    let spec = match &options.resume {
        None => mend_world::compile_at(scenario, &first)?.spec,
        Some(r) => {
            skills.extend(r.skills.iter().map(|s| (s.name.clone(), s.clone())));
            starting_at(&r.spec, &first)
        }
    };
    let strategy = synthesize(&spec, &options.recovery)?;
    let x = bits(&spec, &first);
    let node = initial_node(&spec, &strategy, &x)?;
    let monitor = Monitor::new(&spec);
    let mut c = Control {
        spec,
        strategy,
        monitor,
        node,
        x,
        started: None,
        retries: 0,
        pending: None,
        goals_met: BTreeSet::new(),
        goals_holding: BTreeSet::new(),
        cycles: 0,
    };
    // Goals that already hold (often vacuously: `empty -> p_cup_t2` while the
    // cup is empty in t2) count only once they have failed and hold again.
    let y0 = tracker(&c)?.outputs(c.node)?;
    let x0 = c.x.clone();
    c.goals_holding = goals_met(&c, &y0, &x0, &y0).into_iter().collect();
    emit(robot.now(), observed(&c, 0));
    let mut violations = 0;
    let mut recovery_seconds = Vec::new();
    let mut bad_readings = 0;
    // What the sensors said last (the node's inputs lag behind while an
    // admissible change waits for a skill's effect).
    let mut last_reading = c.x.clone();
    let mut step = 0u64;
    let status = loop {
        if robot.now() >= options.until_time {
            break RunStatus::TimeLimit;
        }
        if options.cycles.is_some_and(|n| c.cycles >= n) {
            break RunStatus::Done;
        }
        if start_wanted_skill(&mut c, robot, &skills, options, emit)? == Started::GaveUp {
            // The skill keeps failing without its effect: the inputs stay,
            // which its skill assumption does not allow. That violation is
            // recovered like any other (relaxing it lets the strategy choose
            // another way).
            let t = tracker(&c)?;
            let triplet = t.triplet(c.node, &last_reading)?;
            let rank = t.rank(c.node)?;
            drop(t);
            let violated = c.monitor.check_scope(&triplet, Scope::Full)?;
            if violated.is_empty() {
                return Err(RunError::Other("a skill keeps failing and no assumption says it may not".into()));
            }
            violations += 1;
            match recover(&mut c, robot, scenario, &mut skills, options, &triplet, rank, &violated, emit)? {
                Ok(s) => recovery_seconds.push(s),
                Err(reason) => break RunStatus::Unrecoverable(reason),
            }
            continue;
        }
        for e in robot.advance() {
            emit(robot.now(), e);
        }
        let reading = match robot.inputs() {
            Ok(r) => {
                bad_readings = 0;
                r
            }
            Err(e) => {
                bad_readings += 1;
                emit(robot.now(), EventKind::ReadingSkipped { reason: e.to_string() });
                if bad_readings > options.max_bad_readings {
                    return Err(RunError::Other(format!("{bad_readings} readings in a row failed: {e}")));
                }
                continue;
            }
        };
        let x_next = bits(&c.spec, &reading);
        last_reading.clone_from(&x_next);
        let idle = wanted(&c)?.is_none();
        if x_next == c.x && c.pending.is_none() {
            // Nothing changed: only an idle robot moves on (the strategy
            // picks its next skill from the same state).
            if !idle {
                continue;
            }
        }
        if let Some(p) = c.pending.take() {
            if x_next == c.x {
                emit(robot.now(), EventKind::ReadingSkipped { reason: "a one-step change reverted: ignored".into() });
                continue;
            }
            if p != x_next {
                // Still changing: judge the newest reading afresh.
                c.pending = Some(x_next);
                continue;
            }
        } else if x_next != c.x {
            let t = tracker(&c)?;
            let obs = c.monitor.observe(&t, c.node, &x_next, None)?;
            if !obs.violated.is_empty() {
                c.pending = Some(x_next);
                continue;
            }
        }
        let t = tracker(&c)?;
        let obs = c.monitor.observe(&t, c.node, &x_next, None)?;
        drop(t);
        match (obs.violated.is_empty(), obs.successor) {
            (true, Some(next)) => {
                let quiet = x_next == c.x && tracker(&c)?.outputs(next)? == tracker(&c)?.outputs(c.node)?;
                advance_node(&mut c, next, &x_next)?;
                if !quiet {
                    step += 1;
                    emit(robot.now(), observed(&c, step));
                }
            }
            (true, None) => {
                // An admissible change of uncontrollable inputs while a skill
                // is still on its way: the step completes when the skill's
                // effect shows; until then the strategy waits.
                if !changed_controllable(&c, &x_next) && !idle {
                    continue;
                }
                let full = c.monitor.check_scope(&obs.triplet, Scope::Full)?;
                if full.is_empty() {
                    return Err(RunError::Other(
                        "the observed step leaves the strategy without violating any assumption: the strategy is wrong"
                            .into(),
                    ));
                }
                violations += 1;
                let seconds =
                    recover(&mut c, robot, scenario, &mut skills, options, &obs.triplet, obs.rank, &full, emit)?;
                match seconds {
                    Ok(s) => recovery_seconds.push(s),
                    Err(reason) => break RunStatus::Unrecoverable(reason),
                }
            }
            (false, _) => {
                violations += 1;
                let seconds = recover(
                    &mut c,
                    robot,
                    scenario,
                    &mut skills,
                    options,
                    &obs.triplet,
                    obs.rank,
                    &obs.violated,
                    emit,
                )?;
                match seconds {
                    Ok(s) => recovery_seconds.push(s),
                    Err(reason) => break RunStatus::Unrecoverable(reason),
                }
            }
        }
    };
    robot.stop();
    for e in robot.advance() {
        emit(robot.now(), e);
    }
    let name = match &status {
        RunStatus::Done => "ok",
        RunStatus::TimeLimit => "timeout",
        RunStatus::Unrecoverable(_) => "unrecoverable",
    };
    emit(robot.now(), EventKind::RunFinished { status: name.into(), cycles: c.cycles });
    Ok(RunSummary { status, cycles: c.cycles, violations, recovery_seconds, spec: c.spec })
}

/// `spec` with `[ENV_INIT]` the observed state (the robot may have moved
/// since the spec was written).
fn starting_at(spec: &Spec, state: &InputState) -> Spec {
    let mut spec = spec.clone();
    let lits: Vec<Entry> = spec
        .vars
        .of_kind(VarKind::Input)
        .into_iter()
        .map(|v| {
            let l = Formula::lit(v, 0);
            let formula = if state.is_true(spec.vars.name(v)) { l } else { Formula::not(l) };
            Entry::Formula(SpecFormula { formula, origin: Origin::Generated("the observed input state".into()) })
        })
        .collect();
    let entries = spec.entries_mut(Section::EnvInit);
    entries.retain(|e| matches!(e, Entry::Formula(f) if matches!(f.origin, Origin::RangeLimit { .. })));
    entries.insert(0, Entry::Comment("# the observed input state when the run resumed".into()));
    for (i, e) in lits.into_iter().enumerate() {
        entries.insert(i + 1, e);
    }
    spec
}

fn synthesize(spec: &Spec, config: &RecoveryConfig) -> Result<Strategy, RunError> {
    let mut solved = mend_recover::recovery::synthesize(spec, config)?;
    if !solved.realizable {
        return Err(RunError::Unrealizable);
    }
    Ok(solved.strategy()?)
}

/// The input state as the spec's input bits (declaration order).
fn bits(spec: &Spec, s: &InputState) -> Vec<bool> {
    spec.vars.of_kind(VarKind::Input).into_iter().map(|v| s.is_true(spec.vars.name(v))).collect()
}

fn names(spec: &Spec, kind: VarKind, values: &[bool]) -> Vec<String> {
    Triplet::true_names(&spec.vars, kind, values).into_iter().map(str::to_string).collect()
}

fn initial_node(spec: &Spec, strategy: &Strategy, x: &[bool]) -> Result<usize, RunError> {
    let t = StrategyTracker::new(&spec.vars, strategy)?;
    t.initial(x).ok_or_else(|| RunError::NoInitialNode(format!("{{{}}}", names(spec, VarKind::Input, x).join(", "))))
}

fn tracker(c: &Control) -> Result<StrategyTracker<'_>, RunError> {
    Ok(StrategyTracker::new(&c.spec.vars, &c.strategy)?)
}

fn observed(c: &Control, step: u64) -> EventKind {
    let outputs = tracker(c).and_then(|t| Ok(t.outputs(c.node)?)).unwrap_or_default();
    EventKind::StepObserved {
        step,
        inputs: names(&c.spec, VarKind::Input, &c.x),
        outputs: names(&c.spec, VarKind::Output, &outputs),
        node: Some(c.node as u64),
    }
}

/// The skill the current node asks for.
fn wanted(c: &Control) -> Result<Option<String>, RunError> {
    let y = tracker(c)?.outputs(c.node)?;
    Ok(names(&c.spec, VarKind::Output, &y).into_iter().next())
}

fn changed_controllable(c: &Control, x_next: &[bool]) -> bool {
    let inputs = c.spec.vars.of_kind(VarKind::Input);
    let ctrl = c.monitor.controllable();
    inputs.iter().zip(c.x.iter().zip(x_next)).any(|(v, (a, b))| a != b && ctrl.contains(*v))
}

fn advance_node(c: &mut Control, next: usize, x_next: &[bool]) -> Result<(), RunError> {
    let before = tracker(c)?.outputs(c.node)?;
    let after = tracker(c)?.outputs(next)?;
    let goals: BTreeSet<String> = goals_met(c, &before, x_next, &after).into_iter().collect();
    c.goals_met.extend(goals.difference(&c.goals_holding).cloned());
    c.goals_holding = goals;
    let all: BTreeSet<String> = goal_texts(&c.spec).into_iter().collect();
    if !all.is_empty() && all.is_subset(&c.goals_met) {
        c.cycles += 1;
        c.goals_met.clear();
    }
    c.node = next;
    c.x = x_next.to_vec();
    c.retries = 0;
    Ok(())
}

fn goal_texts(spec: &Spec) -> Vec<String> {
    spec.formulas(Section::SysLiveness)
        .map(|f| mend_logic::print::formula_to_structured(&f.formula, &spec.vars))
        .collect()
}

/// The system goals the step (x, y) -> (x', y') meets.
fn goals_met(c: &Control, y: &[bool], x_next: &[bool], y_next: &[bool]) -> Vec<String> {
    let vars = &c.spec.vars;
    let mut a = Assignment::new(vars.len());
    for (kind, now, next) in [(VarKind::Input, &c.x[..], x_next), (VarKind::Output, y, y_next)] {
        for (v, (p, q)) in vars.of_kind(kind).into_iter().zip(now.iter().zip(next)) {
            a.set_var(v, 0, *p);
            a.set_var(v, 1, *q);
        }
    }
    c.spec
        .formulas(Section::SysLiveness)
        .filter(|f| mend_logic::eval::eval(&f.formula, vars, &a))
        .map(|f| mend_logic::print::formula_to_structured(&f.formula, vars))
        .collect()
}

#[derive(Debug, PartialEq, Eq)]
enum Started {
    /// The wanted skill runs (or nothing is wanted).
    Fine,
    /// The wanted skill failed every retry.
    GaveUp,
}

fn start_wanted_skill<R: Robot>(
    c: &mut Control,
    robot: &mut R,
    skills: &BTreeMap<String, Skill>,
    options: &RunOptions,
    emit: &mut dyn FnMut(f64, EventKind),
) -> Result<Started, RunError> {
    let Some(want) = wanted(c)? else {
        c.started = None;
        return Ok(Started::Fine);
    };
    if c.pending.is_some() {
        // A violation may be on its way: act once it is confirmed or gone.
        return Ok(Started::Fine);
    }
    let status = robot.finished();
    if c.started.as_deref() == Some(want.as_str()) {
        // Asked for again at a new node: it goes on. A failed run of it is
        // restarted a few times (a base stopped half-way, a dropped grip).
        if let SkillStatus::Failed { .. } = status {
            if c.retries >= options.max_retries {
                return Ok(Started::GaveUp);
            }
            c.retries += 1;
            emit(robot.now(), EventKind::ReadingSkipped { reason: format!("retrying {want} ({})", c.retries) });
        } else {
            return Ok(Started::Fine);
        }
    } else if let SkillStatus::Running(_) = status {
        // The previous skill still finishes its motion (the step that
        // completed it was observed on the way).
        return Ok(Started::Fine);
    }
    let skill = skills
        .get(&want)
        .ok_or_else(|| RunError::Other(format!("the strategy asks for `{want}`, which no skill defines")))?;
    robot.execute(skill)?;
    c.started = Some(want);
    Ok(Started::Fine)
}

/// One recovery; `Ok(Err(reason))` when there is none.
#[allow(clippy::too_many_arguments)]
fn recover<R: Robot>(
    c: &mut Control,
    robot: &mut R,
    scenario: &Scenario,
    skills: &mut BTreeMap<String, Skill>,
    options: &RunOptions,
    triplet: &Triplet,
    rank: usize,
    violated: &[mend_recover::AssumptionId],
    emit: &mut dyn FnMut(f64, EventKind),
) -> Result<Result<f64, String>, RunError> {
    let interrupted = c.started.clone();
    robot.stop();
    let now = robot.now();
    emit(
        now,
        EventKind::Violation {
            x: names(&c.spec, VarKind::Input, &triplet.x),
            y: names(&c.spec, VarKind::Output, &triplet.y),
            x_next: names(&c.spec, VarKind::Input, &triplet.x_next),
            violated: violated
                .iter()
                .filter_map(|id| c.monitor.assumption(*id))
                .map(|a| ViolatedAssumption {
                    section: a.id.section.header().trim_matches(|c| c == '[' || c == ']').to_string(),
                    line: a.line,
                    text: a.text.clone(),
                    name: None,
                })
                .collect(),
            interrupted,
        },
    );
    let start = std::time::Instant::now();
    let recovery = Recovery::new(options.recovery.clone());
    let mut hook = RobotFeasibility { scenario, robot: &mut *robot, judged: Vec::new() };
    let r = recovery.recover(&c.spec, triplet, Some(rank), Some(violated), &mut hook, &mut NoProgress)?;
    let seconds = start.elapsed().as_secs_f64();
    let ms = |d: std::time::Duration| d.as_secs_f64() * 1e3;
    let relaxed = r
        .relaxation
        .relaxed
        .iter()
        .map(|x| mend_logic::print::formula_to_structured(&x.disjunct, &c.spec.vars))
        .collect();
    emit(now, EventKind::Relaxation { relaxed, ms: ms(r.timings.relax) });
    let realizable = matches!(r.outcome, RecoveryOutcome::Relaxed);
    emit(now, EventKind::Realizability { realizable, ms: ms(r.timings.realizability) });
    let timings = EventKind::RecoveryTimings {
        relax_ms: Some(ms(r.timings.relax)),
        realizability_ms: Some(ms(r.timings.realizability)),
        repair_ms: (!realizable).then(|| ms(r.timings.repair)),
        resynthesis_ms: r.strategy.as_ref().map(|_| ms(r.timings.resynthesis)),
        verify_ms: r.strategy.as_ref().map(|_| ms(r.timings.verify)),
    };
    let new = match &r.outcome {
        RecoveryOutcome::Unrecoverable { reason, .. } => {
            emit(now, timings);
            let reason = reason.to_string();
            emit(now, EventKind::Unrecoverable { reason: reason.clone() });
            return Ok(Err(reason));
        }
        RecoveryOutcome::Relaxed => Vec::new(),
        RecoveryOutcome::Repaired { skills: new, .. } => new.clone(),
    };
    let made: Vec<Skill> = new.iter().map(|s| world_skill(skills, s)).collect();
    if !new.is_empty() {
        let records = new.iter().zip(&made).map(|(n, w)| record(n, w)).collect();
        emit(now, EventKind::Repair { new_skills: records, ms: ms(r.timings.repair) });
    }
    let (Some(spec), Some(strategy)) = (r.spec, r.strategy) else {
        return Err(RunError::Other("recovery returned no spec".into()));
    };
    emit(now, EventKind::Resynthesis { ms: ms(r.timings.resynthesis), nodes: strategy.nodes.len() as u64 });
    emit(now, timings);
    for s in made {
        skills.insert(s.name.clone(), s);
    }
    if let Some(path) = &options.spec_out {
        let text = mend_logic::print(&spec, mend_logic::Format::StructuredSlugsPlus)
            .map_err(|e| RunError::Other(format!("printing the repaired spec: {e}")))?;
        crate::log::write_atomically(path, &text)?;
        emit(now, EventKind::SpecWritten { path: path.display().to_string() });
    }
    c.x = triplet.x_next.clone();
    c.node = initial_node(&spec, &strategy, &c.x)?;
    c.monitor = Monitor::new(&spec);
    c.spec = spec;
    c.strategy = strategy;
    c.started = None;
    c.retries = 0;
    c.pending = None;
    Ok(Ok(seconds))
}

fn record(s: &NewSkill, skill: &Skill) -> NewSkillRecord {
    NewSkillRecord {
        name: s.name.clone(),
        skill_type: s.skill_type.clone(),
        primitive: s.primitive.clone(),
        path: s.path().into_iter().map(str::to_string).collect(),
        derived_from: Some(s.derived_from.clone()),
        definition: Some(definition(skill)),
    }
}

fn definition(skill: &Skill) -> SkillDefinition {
    let map = |st: &mend_world::State| st.0.clone();
    SkillDefinition {
        primitive: skill.primitive.name().to_string(),
        skill_type: skill.kind.name().to_string(),
        initial: skill.initial.iter().map(map).collect(),
        steps: skill.steps.iter().map(|s| (map(&s.pre), s.posts.iter().map(map).collect())).collect(),
        finals: skill.finals.iter().map(map).collect(),
    }
}

/// The skill a logged definition describes (for `--resume`).
pub fn skill_from_record(r: &NewSkillRecord) -> Option<Skill> {
    let d = r.definition.as_ref()?;
    let state = |m: &std::collections::BTreeMap<String, bool>| mend_world::State(m.clone());
    let primitive = Primitive::from_name(&d.primitive)?;
    Some(Skill {
        name: r.name.clone(),
        kind: primitive.skill_type(),
        primitive,
        initial: d.initial.iter().map(state).collect(),
        steps: d
            .steps
            .iter()
            .map(|(pre, posts)| Step { pre: state(pre), posts: posts.iter().map(state).collect() })
            .collect(),
        finals: d.finals.iter().map(state).collect(),
        source: None,
    })
}

/// A new skill as the robot executes it: the primitive of the skill it
/// derives from (repair copies a skill of the same type), its transitions.
fn world_skill(skills: &BTreeMap<String, Skill>, s: &NewSkill) -> Skill {
    let base = skills.get(&s.derived_from);
    let primitive =
        base.map(|b| b.primitive).or_else(|| Primitive::from_name(&s.primitive)).unwrap_or(Primitive::MoveBase);
    let kind = base.map(|b| b.kind).unwrap_or_else(|| primitive.skill_type());
    let steps = s
        .intermediate_states
        .iter()
        .map(|(pre, posts)| Step { pre: world_state(pre), posts: posts.iter().map(world_state).collect() })
        .collect();
    Skill {
        name: s.name.clone(),
        kind,
        primitive,
        initial: s.initial_preconditions.iter().map(world_state).collect(),
        steps,
        finals: s.final_postconditions.iter().map(world_state).collect(),
        source: None,
    }
}
