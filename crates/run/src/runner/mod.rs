//! Algorithm 1 of the paper: execute the strategy, check every observed step
//! against the environment assumptions, and on a violation stop, recover
//! (relax, repair, resynthesize) and go on from the current state with the
//! goal the robot was pursuing.
//!
//! [`run`] is the algorithm's loop, one method of `Loop` per phase: read
//! and ground the sensors, monitor the observed step, confirm a violation
//! on the next reading, recover, execute and advance the strategy, finish.
//! The watchdog (`watchdog.rs`) starts the wanted skill and judges its
//! progress, and ends a run in which nothing moves.

mod control;
mod recovery;
mod resume;
mod watchdog;

use crate::events::EventKind;
use crate::robot::{ReadingError, Robot, RobotError, SkillStatus};
use control::{
    advance_node, bits, changed_controllable, goals_met, initial_node, observed, synthesize, tracker, wanted, Control,
    Started,
};
use mend_logic::Spec;
use mend_recover::{AssumptionId, Monitor, Observation, RecoveryConfig, Scope, Triplet};
use mend_world::{Scenario, Skill};
use std::collections::BTreeMap;
use std::path::PathBuf;

pub use recovery::skill_from_record;
pub use watchdog::{expected_seconds, PROGRESS_MARGIN, PROGRESS_SLACK};

/// Why a run stopped without reaching one of its own ends ([`RunStatus`]).
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// The scenario does not compile to a spec.
    #[error("the scenario: {0}")]
    World(#[from] mend_world::WorldError),
    /// Synthesizing the strategy failed.
    #[error("synthesis: {0}")]
    Synth(#[from] mend_synth::SynthError),
    /// The scenario's spec has no strategy even before anything went wrong;
    /// the payload says why, as `mend synth --explain` does (empty when no
    /// explanation could be found).
    #[error("the scenario's spec is unrealizable: its task cannot be guaranteed even before anything goes wrong{}", if .0.is_empty() { String::new() } else { format!("\n{}", .0) })]
    Unrealizable(String),
    /// The first reading matches no initial node of the strategy; the
    /// payload lists its true inputs.
    #[error("no strategy node starts in the observed state {0}")]
    NoInitialNode(String),
    /// Recovery (relaxation, repair or resynthesis) failed.
    #[error("recovery: {0}")]
    Recovery(#[from] mend_recover::RecoveryError),
    /// Following the strategy's nodes failed.
    #[error("strategy: {0}")]
    Track(#[from] mend_recover::TrackError),
    /// Checking a step against the assumptions failed.
    #[error("monitor: {0}")]
    Monitor(#[from] mend_recover::MonitorError),
    /// The robot refused or broke.
    #[error("the robot: {0}")]
    Robot(#[from] crate::robot::RobotError),
    /// Without a first reading there is no state to start from.
    #[error("the first reading of the sensors failed: {0}")]
    FirstReading(crate::robot::ReadingError),
    /// Writing the repaired spec ([`RunOptions::spec_out`]) failed.
    #[error("writing the spec: {0}")]
    Write(#[from] crate::log::LogError),
    /// Anything else, said in words (a strategy that is wrong, a skill that
    /// keeps failing with no assumption against it, too many bad readings).
    #[error("{0}")]
    Other(String),
}

/// How a run goes: its limits, where the repaired spec goes, how recovery
/// and retries behave, and what it resumes from.
#[derive(Clone, Debug)]
pub struct RunOptions {
    /// Stop after this much robot time, seconds.
    pub until_time: f64,
    /// Stop after this many completed task cycles (every system goal met).
    pub cycles: Option<u64>,
    /// Written (atomically) after every recovery: the spec with every repair so far.
    pub spec_out: Option<PathBuf>,
    /// How recoveries relax, repair and resynthesize.
    pub recovery: RecoveryConfig,
    /// Restarts of a skill that failed before giving up on it.
    pub max_retries: u32,
    /// Consecutive failed readings tolerated before the run stops.
    pub max_bad_readings: u32,
    /// Go on from an earlier run: its last repaired spec and the skills its
    /// repairs added (instead of compiling the scenario afresh).
    pub resume: Option<Resume>,
    /// The folder the paths a log records are relative to (the log's own);
    /// a path outside it is recorded as it is given.
    pub log_dir: Option<PathBuf>,
    /// Seconds a skill may go without progress (no change of the
    /// controllable inputs) before it counts as failed; also how long the
    /// run may stand still before it ends [`RunStatus::Stalled`]. `None`:
    /// from the scenario, [`PROGRESS_MARGIN`] times each skill's
    /// [`expected_seconds`] plus [`PROGRESS_SLACK`].
    pub progress_timeout: Option<f64>,
}

/// What an earlier run leaves for the next one to go on from.
#[derive(Clone, Debug)]
pub struct Resume {
    /// The spec of the last committed recovery; `None` before the first,
    /// when the scenario is compiled again at the run's first state.
    pub spec: Option<Spec>,
    /// The skills the earlier run's committed repairs added to the
    /// scenario's.
    pub skills: Vec<Skill>,
    /// Where the log stopped: the step, strategy node, counts and clock
    /// the run goes on with.
    pub point: crate::log::ResumePoint,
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
            log_dir: None,
            progress_timeout: None,
        }
    }
}

/// How a run that did not fail ended.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum RunStatus {
    /// The requested cycles were completed.
    Done,
    /// The time limit was reached.
    TimeLimit,
    /// A violation no relaxation or repair could recover from; the payload
    /// says why.
    Unrecoverable(String),
    /// No input changed and no goal was met for longer than the slowest skill
    /// takes; the payload says where the strategy is and what it waits for.
    Stalled(String),
}

impl RunStatus {
    /// The status as the robot's `bye` and the log's `run_finished` spell it.
    pub fn name(&self) -> &'static str {
        match self {
            RunStatus::Done => "ok",
            RunStatus::TimeLimit => "timeout",
            RunStatus::Unrecoverable(_) => "unrecoverable",
            RunStatus::Stalled(_) => "stalled",
        }
    }

    /// The status of a run's result, `error` for a run that failed.
    pub fn of(result: &Result<RunSummary, RunError>) -> &'static str {
        result.as_ref().map_or("error", |s| s.status.name())
    }
}

/// What a finished run did.
#[derive(Clone, Debug)]
pub struct RunSummary {
    /// How it ended.
    pub status: RunStatus,
    /// Task cycles completed (every system goal met once per cycle).
    pub cycles: u64,
    /// Violations of the environment assumptions that set off a recovery.
    pub violations: usize,
    /// Wall time of each recovery, seconds.
    pub recovery_seconds: Vec<f64>,
    /// The spec at the end, with every repair of the run.
    pub spec: Spec,
}

/// Runs `scenario` on `robot` until a limit of `options` or an
/// unrecoverable violation, reporting every event to `emit` with the
/// robot's time.
pub fn run<R: Robot>(
    scenario: &Scenario,
    robot: &mut R,
    options: &RunOptions,
    emit: &mut dyn FnMut(f64, EventKind),
) -> Result<RunSummary, RunError> {
    // A resumed run's clock goes on from the log's last event, whatever
    // the robot's own clock says (a simulated world rebuilt from the log
    // is there already; a real robot's clock started anew).
    let offset = options.resume.as_ref().map_or(0.0, |r| (r.point.t - robot.now()).max(0.0));
    let mut shifted = |t: f64, kind: EventKind| emit(t + offset, kind);
    let mut run = match Loop::begin(scenario, robot, options, &mut shifted) {
        Ok(run) => run,
        Err(e) => {
            let now = robot.now();
            shifted(now, EventKind::RunFailed { reason: e.to_string() });
            shifted(now, EventKind::RunFinished { status: "error".into(), cycles: 0 });
            return Err(e);
        }
    };
    run.offset = offset;
    let status = match run.catch_up() {
        Ok(Some(status)) => Ok(status),
        Ok(None) => run.go_on(),
        Err(e) => Err(e),
    };
    match status {
        Ok(status) => Ok(run.finish(status)),
        // The log ends as every log does, saying how the run ended.
        Err(e) => {
            run.say(EventKind::RunFailed { reason: e.to_string() });
            run.close("error");
            Err(e)
        }
    }
}

/// The state of the first reading, tried as later ones are
/// ([`reading_failed`]).
fn first_reading<R: Robot>(
    robot: &mut R,
    options: &RunOptions,
    emit: &mut dyn FnMut(f64, EventKind),
) -> Result<mend_world::InputState, RunError> {
    let mut failed = 0;
    loop {
        match robot.inputs() {
            Ok(state) => return Ok(state),
            Err(e) => {
                reading_failed(e, &mut failed, options, robot.now(), emit).map_err(RunError::FirstReading)?;
                for event in robot.advance() {
                    emit(robot.now(), event);
                }
            }
        }
    }
}

/// The run's rule for a reading that failed: a dropout or a robot without
/// a reading this time is logged and counted, and read again until
/// [`RunOptions::max_bad_readings`] in a row have failed; a lost connection
/// gives up at once. `Err` (the reading's error) when the run must end.
fn reading_failed(
    e: ReadingError,
    in_a_row: &mut u32,
    options: &RunOptions,
    now: f64,
    emit: &mut dyn FnMut(f64, EventKind),
) -> Result<(), ReadingError> {
    if matches!(e, ReadingError::Lost(_)) {
        return Err(e);
    }
    *in_a_row += 1;
    emit(now, EventKind::ReadingSkipped { reason: e.to_string() });
    if *in_a_row > options.max_bad_readings {
        return Err(e);
    }
    Ok(())
}

/// The loop of one run between its steps: the strategy's state and what
/// the run has counted so far.
struct Loop<'a, R: Robot> {
    scenario: &'a Scenario,
    robot: &'a mut R,
    options: &'a RunOptions,
    emit: &'a mut dyn FnMut(f64, EventKind),
    c: Control,
    /// The scenario's skills and those repairs added, by name.
    skills: BTreeMap<String, Skill>,
    violations: usize,
    recovery_seconds: Vec<f64>,
    bad_readings: u32,
    /// What the sensors said last (the node's inputs lag behind while an
    /// admissible change waits for a skill's effect).
    last_reading: Vec<bool>,
    step: u64,
    /// Run time minus the robot's time (non-zero in a resumed run).
    offset: f64,
}

impl<'a, R: Robot> Loop<'a, R> {
    /// Reads and grounds the first state, compiles (or resumes) the spec
    /// from it and synthesizes the strategy to start with.
    fn begin(
        scenario: &'a Scenario,
        robot: &'a mut R,
        options: &'a RunOptions,
        emit: &'a mut dyn FnMut(f64, EventKind),
    ) -> Result<Self, RunError> {
        let first = first_reading(robot, options, emit)?;
        let skills: BTreeMap<String, Skill> = scenario.skills.iter().map(|s| (s.name.clone(), s.clone())).collect();
        if let Some(r) = &options.resume {
            return Loop::resumed(scenario, robot, options, emit, skills, r, &first);
        }
        let spec = mend_world::compile_at(scenario, &first)?.spec;
        let strategy = synthesize(&spec, &options.recovery)?;
        let x = bits(&spec, &first);
        let node = initial_node(&spec, &strategy, &x)?;
        let monitor = Monitor::new(&spec);
        let mut c = Control::new(spec, strategy, monitor, node, x)?;
        // Goals that already hold (often vacuously: `empty -> p_cup_t2` while the
        // cup is empty in t2) count only once they have failed and hold again.
        let y0 = tracker(&c).outputs(c.node)?;
        let x0 = c.x.clone();
        c.goals_holding = goals_met(&c, &y0, &x0, &y0).into_iter().collect();
        emit(robot.now(), observed(&c, 0));
        let last_reading = c.x.clone();
        Ok(Loop {
            scenario,
            robot,
            options,
            emit,
            c,
            skills,
            violations: 0,
            recovery_seconds: Vec::new(),
            bad_readings: 0,
            last_reading,
            step: 0,
            offset: 0.0,
        })
    }

    /// Holds the robot while the reading `x_next`, which violates an
    /// assumption, waits for the next one to confirm it: a skill that kept
    /// going would carry the robot on into what the violation is about,
    /// and the confirmed step would be judged from a state it left.
    fn hold(&mut self) {
        if matches!(self.robot.finished(), SkillStatus::Running(_)) {
            self.robot.stop();
            self.c.held = true;
        }
    }

    /// Reports `event` at the robot's current time.
    fn say(&mut self, event: EventKind) {
        let now = self.robot.now();
        (self.emit)(now, event);
    }

    /// Steps until a limit or an end of the run's own.
    fn go_on(&mut self) -> Result<RunStatus, RunError> {
        loop {
            if let Some(status) = self.limit_reached() {
                return Ok(status);
            }
            if let Some(status) = self.cycle()? {
                return Ok(status);
            }
        }
    }

    /// The end the run's limits set, once reached.
    fn limit_reached(&self) -> Option<RunStatus> {
        if self.robot.now() + self.offset >= self.options.until_time {
            return Some(RunStatus::TimeLimit);
        }
        if self.options.cycles.is_some_and(|n| self.c.cycles >= n) {
            return Some(RunStatus::Done);
        }
        None
    }

    /// One pass of the loop: execute what the strategy wants, read, and
    /// judge the reading. `Some` when the run ends.
    fn cycle(&mut self) -> Result<Option<RunStatus>, RunError> {
        if self.start_wanted_skill()? == Started::GaveUp {
            return self.recover_from_failing_skill();
        }
        if let Some(stalled) = self.stalled()? {
            return Ok(Some(stalled));
        }
        for e in self.robot.advance() {
            self.say(e);
        }
        let Some(x_next) = self.read()? else { return Ok(None) };
        let idle = wanted(&self.c)?.is_none();
        if x_next == self.c.x && self.c.pending.is_none() && !idle {
            // Nothing changed: only an idle robot moves on (the strategy
            // picks its next skill from the same state).
            return Ok(None);
        }
        if !self.confirmed(&x_next)? {
            return Ok(None);
        }
        let t = tracker(&self.c);
        let obs = self.c.monitor.observe(&t, self.c.node, &x_next, None)?;
        drop(t);
        self.monitor(obs, &x_next, idle)
    }

    /// The next reading as the spec's input bits; `None` for a reading that
    /// failed (logged, and counted towards [`RunOptions::max_bad_readings`]).
    fn read(&mut self) -> Result<Option<Vec<bool>>, RunError> {
        let reading = match self.robot.inputs() {
            Ok(r) => {
                self.bad_readings = 0;
                r
            }
            Err(e) => {
                let now = self.robot.now();
                return match reading_failed(e, &mut self.bad_readings, self.options, now, &mut *self.emit) {
                    Ok(()) => Ok(None),
                    Err(ReadingError::Lost(why)) => Err(RunError::Robot(RobotError(why))),
                    Err(e) => Err(RunError::Other(format!("{} readings in a row failed: {e}", self.bad_readings))),
                };
            }
        };
        let x_next = bits(&self.c.spec, &reading);
        self.last_reading.clone_from(&x_next);
        Ok(Some(x_next))
    }

    /// Whether the reading `x_next` is to be judged now. A change that
    /// violates an assumption waits for the next reading: judged if it
    /// repeats, ignored if it reverts, waiting again if it changed further.
    fn confirmed(&mut self, x_next: &[bool]) -> Result<bool, RunError> {
        if let Some(p) = self.c.pending.take() {
            if x_next == self.c.x {
                self.say(EventKind::ReadingSkipped { reason: "a one-step change reverted: ignored".into() });
                if std::mem::take(&mut self.c.held) {
                    // The skill held for the confirmation starts again.
                    self.c.started = None;
                }
                return Ok(false);
            }
            if p != x_next {
                // Still changing: judge the newest reading afresh.
                self.c.pending = Some(x_next.to_vec());
                return Ok(false);
            }
        } else if x_next != self.c.x {
            let t = tracker(&self.c);
            let obs = self.c.monitor.observe(&t, self.c.node, x_next, None)?;
            drop(t);
            if !obs.violated.is_empty() {
                self.c.pending = Some(x_next.to_vec());
                self.hold();
                return Ok(false);
            }
        }
        Ok(true)
    }

    /// Acts on the monitor's verdict on the step to `x_next`: advance the
    /// strategy, wait for a skill's effect, or recover from a violation.
    fn monitor(&mut self, obs: Observation, x_next: &[bool], idle: bool) -> Result<Option<RunStatus>, RunError> {
        match (obs.violated.is_empty(), obs.successor) {
            (true, Some(next)) => {
                self.advance(next, x_next)?;
                Ok(None)
            }
            (true, None) => {
                // An admissible change of uncontrollable inputs while a skill
                // is still on its way: the step completes when the skill's
                // effect shows; until then the strategy waits.
                if !changed_controllable(&self.c, x_next) && !idle {
                    return Ok(None);
                }
                let full = self.c.monitor.check_scope(&obs.triplet, Scope::Full)?;
                if full.is_empty() {
                    return Err(RunError::Other(
                        "the observed step leaves the strategy without violating any assumption: the strategy is wrong"
                            .into(),
                    ));
                }
                self.recover_counted(&obs.triplet, obs.rank, &full)
            }
            (false, _) => self.recover_counted(&obs.triplet, obs.rank, &obs.violated),
        }
    }

    /// Moves the strategy to node `next` on the inputs `x_next`, logging
    /// the step unless nothing visible changed.
    fn advance(&mut self, next: usize, x_next: &[bool]) -> Result<(), RunError> {
        let quiet = x_next == self.c.x && tracker(&self.c).outputs(next)? == tracker(&self.c).outputs(self.c.node)?;
        advance_node(&mut self.c, next, x_next)?;
        if !quiet {
            self.step += 1;
            let e = observed(&self.c, self.step);
            self.say(e);
        }
        Ok(())
    }

    /// The skill keeps failing without its effect: the inputs stay, which
    /// its skill assumption does not allow. That violation is recovered
    /// like any other (relaxing it lets the strategy choose another way).
    fn recover_from_failing_skill(&mut self) -> Result<Option<RunStatus>, RunError> {
        let t = tracker(&self.c);
        let triplet = t.triplet(self.c.node, &self.last_reading)?;
        let rank = t.rank(self.c.node)?;
        drop(t);
        let violated = self.c.monitor.check_scope(&triplet, Scope::Full)?;
        if violated.is_empty() {
            return Err(RunError::Other("a skill keeps failing and no assumption says it may not".into()));
        }
        self.recover_counted(&triplet, rank, &violated)
    }

    /// Counts the violation and recovers from it; `Some` when the run ends
    /// because there is no recovery.
    fn recover_counted(
        &mut self,
        triplet: &Triplet,
        rank: usize,
        violated: &[AssumptionId],
    ) -> Result<Option<RunStatus>, RunError> {
        self.violations += 1;
        match self.recover(triplet, rank, violated)? {
            Ok(seconds) => {
                self.recovery_seconds.push(seconds);
                Ok(None)
            }
            Err(reason) => Ok(Some(RunStatus::Unrecoverable(reason))),
        }
    }

    /// Stops the robot, takes a last reading for the log and says how the
    /// run ended (`status`, as `run_finished` names it).
    fn close(&mut self, status: &str) {
        self.robot.stop();
        for e in self.robot.advance() {
            (self.emit)(self.robot.now(), e);
        }
        (self.emit)(self.robot.now(), EventKind::RunFinished { status: status.into(), cycles: self.c.cycles });
    }

    /// Closes the run and sums it up.
    fn finish(mut self, status: RunStatus) -> RunSummary {
        self.close(status.name());
        RunSummary {
            status,
            cycles: self.c.cycles,
            violations: self.violations,
            recovery_seconds: self.recovery_seconds,
            spec: self.c.spec,
        }
    }
}
