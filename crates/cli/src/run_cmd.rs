//! `mend run SCENARIO`: the paper's Algorithm 1 on the simulated workspace,
//! printing a readable timeline, with an optional event log and report.

use crate::diag;
use crate::files;
use clap::Args;
use mend_run::{
    Event, EventKind, EventLog, Recorder, Resume, ResumePoint, Robot, RunError, RunOptions, RunStatus, RunSummary,
    SimRobot, TimelineOptions,
};
use mend_world::Scenario;
use miette::{IntoDiagnostic, WrapErr};
use std::path::{Path, PathBuf};

#[derive(Args)]
pub struct RunArgs {
    /// The scenario (`*.toml`); with `--resume`, the one recorded in the log by default.
    #[arg(required_unless_present = "resume")]
    pub scenario: Option<PathBuf>,
    /// Go on with the run logged in LOG (after a crash) as the same run: its
    /// last recovery's spec and new skills, its step, node, counts and clock
    /// (time limit and `--cycles` count the whole run), the simulated world
    /// as the log left it; events are appended to LOG after a `resumed` one.
    #[arg(long, value_name = "LOG", conflicts_with = "log")]
    pub resume: Option<PathBuf>,
    /// Write every event as JSON lines (flushed per event).
    #[arg(long)]
    pub log: Option<PathBuf>,
    /// Write a self-contained HTML report of the run.
    #[arg(long)]
    pub report: Option<PathBuf>,
    /// Stop after this much simulated time, seconds (default: the scenario's `max_time`).
    #[arg(long, conflicts_with = "cycles", value_parser = crate::numbers::seconds)]
    pub until_time: Option<f64>,
    /// Stop after this many completed task cycles.
    #[arg(long)]
    pub cycles: Option<u64>,
    /// Where the spec with every repair so far is written after each recovery,
    /// numbered by recovery (default: next to the log,
    /// `<log>.spec.N.structuredslugsplus`).
    #[arg(long)]
    pub spec_out: Option<PathBuf>,
    /// Seed of the simulator's random choices (default: the scenario's).
    #[arg(long)]
    pub seed: Option<u64>,
    /// Also print every observed step.
    #[arg(long)]
    pub verbose: bool,
    /// Who executes the skills: `sim` (the simulator), `stdio` (a robot
    /// speaking JSON lines on mend's stdin/stdout; the timeline goes to
    /// stderr) or `tcp:HOST:PORT` (mend connects to a robot listening there).
    #[arg(long, default_value = "sim", value_name = "ROBOT")]
    pub robot: String,
    /// How long a robot on `stdio` or `tcp` may take to reply, seconds: a
    /// `read` waits for its sensors, so this must exceed their period. A
    /// reply that takes longer ends the run with an error.
    #[arg(long, default_value = "30", value_name = "SECONDS", value_parser = crate::numbers::seconds)]
    pub robot_timeout: f64,
    /// Seconds a skill may go without progress before it counts as failed
    /// (retried, then a violation), and a run may stand still before it
    /// ends stalled (exit 3); default: from the scenario, three times each
    /// skill's duration at its `base_speed` and `arm_duration`, plus 5 s.
    #[arg(long, value_name = "SECONDS", value_parser = crate::numbers::seconds)]
    pub progress_timeout: Option<f64>,
}

/// Exit code 0: done; 2: unrecoverable; 3: stalled; errors are 1 (through miette).
pub fn run(args: RunArgs) -> miette::Result<i32> {
    let point = args.resume.as_deref().map(resume_point).transpose()?;
    let scenario_path = scenario_path(&args, point.as_ref())?;
    let scenario = diag::load_scenario(&scenario_path, None)?;
    let scenario_hash = std::fs::read(&scenario_path).ok().map(|b| mend_run::content_hash(&b));
    let resumed = match (&args.resume, point) {
        (Some(log), Some(point)) => Some(resume_from(log, point, &scenario, &scenario_path, scenario_hash.as_deref())?),
        _ => None,
    };
    let options = run_options(&args, &scenario, resumed)?;
    let mut outputs: Vec<(&str, &Path)> = Vec::new();
    outputs.extend(args.log.as_deref().map(|p| ("--log", p)));
    outputs.extend(args.report.as_deref().map(|p| ("--report", p)));
    outputs.extend(options.spec_out.as_deref().map(|p| ("--spec-out", p)));
    files::refuse_overwriting(&outputs, &[scenario_path.as_path()])?;
    let mut timeline = Timeline {
        record: Recorder::new(open_log(&args)?),
        shown: TimelineOptions { steps: args.verbose, poses: false },
        // A robot on stdout owns it: the timeline moves to stderr.
        to_stderr: args.robot == "stdio",
        printing: true,
    };
    if args.resume.is_none() {
        let file = mend_run::recorded_path(&scenario_path, options.log_dir.as_deref());
        timeline.emit(
            0.0,
            EventKind::RunStarted {
                scenario: scenario.name.clone(),
                scenario_file: Some(file.clone()),
                spec: file,
                seed: args.seed.unwrap_or(scenario.simulator.seed),
                format: mend_run::LOG_FORMAT,
                scenario_hash,
            },
        );
    }
    let result = drive(&args, &scenario, &options, &mut |t, kind| timeline.emit(t, kind))?;
    if let Some(e) = timeline.record.log_error {
        return Err(miette::Report::from_err(e).wrap_err("writing the log"));
    }
    if let Some(path) = &args.report {
        let html = mend_run::render_report(&scenario, &timeline.record.events);
        mend_run::write_atomically(path, &html).into_diagnostic()?;
        eprintln!("report written to {}", path.display());
    }
    let summary = result.map_err(|e| crate::memory::library_error(e, "running"))?;
    print_summary(&summary);
    if let Some(note) = short_of_cycles(&args, &options, &summary) {
        eprintln!("{note}");
    }
    Ok(match summary.status {
        RunStatus::Done | RunStatus::TimeLimit => 0,
        RunStatus::Unrecoverable(_) => 2,
        RunStatus::Stalled(_) => 3,
    })
}

/// The scenario named, else the one the resumed log records.
fn scenario_path(args: &RunArgs, resumed: Option<&ResumePoint>) -> miette::Result<PathBuf> {
    match (&args.scenario, resumed, &args.resume) {
        (Some(p), _, _) => Ok(p.clone()),
        (None, Some(point), Some(log)) => point
            .scenario_file
            .as_deref()
            .map(|f| resolve(log, f))
            .ok_or_else(|| miette::miette!("the log does not record its scenario file: name the scenario")),
        _ => Err(miette::miette!("name a scenario or a log to --resume")),
    }
}

/// A path a log records, for reading: relative to the log's folder (as
/// mend records them), else, for logs of earlier versions, to the current
/// folder when the file is there.
fn resolve(log: &Path, recorded: &str) -> PathBuf {
    let path = Path::new(recorded);
    let beside = log.parent().unwrap_or(Path::new("")).join(path);
    if beside.exists() || !path.exists() {
        beside
    } else {
        path.to_path_buf()
    }
}

/// A new log for `--log`, the resumed one (appended to) for `--resume`.
/// `MEND_ABORT_AFTER_LINES=N` (for crash tests) aborts the run once the
/// log holds N lines.
fn open_log(args: &RunArgs) -> miette::Result<Option<EventLog>> {
    let log = match (&args.log, &args.resume) {
        (Some(p), _) => Some(EventLog::create(p)),
        (None, Some(p)) => Some(EventLog::resume(p)),
        (None, None) => None,
    };
    let mut log = log.transpose().into_diagnostic()?;
    let abort = std::env::var("MEND_ABORT_AFTER_LINES").ok().and_then(|v| v.parse::<usize>().ok());
    if let (Some(l), Some(n)) = (log.as_mut(), abort) {
        l.abort_after(n);
    }
    Ok(log)
}

fn run_options(args: &RunArgs, scenario: &Scenario, resume: Option<Resume>) -> miette::Result<RunOptions> {
    let log_path = args.log.as_ref().or(args.resume.as_ref());
    let absolute = |p: &Path| std::path::absolute(p).into_diagnostic().wrap_err_with(|| p.display().to_string());
    // Absolute, so the log can record the spec files relative to its folder.
    let folder = |l: &PathBuf| l.parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(Path::new(".")).to_path_buf();
    let log_dir = log_path.map(|l| absolute(&folder(l))).transpose()?;
    let spec_out = args.spec_out.clone().or_else(|| log_path.map(|l| l.with_extension("spec.structuredslugsplus")));
    Ok(RunOptions {
        until_time: args.until_time.unwrap_or(scenario.simulator.max_time),
        cycles: args.cycles,
        spec_out: spec_out.as_deref().map(absolute).transpose()?,
        resume,
        log_dir,
        progress_timeout: args.progress_timeout,
        ..RunOptions::default()
    })
}

/// Where the run's events go: printed as the timeline, written to the log,
/// kept for the report.
struct Timeline {
    record: Recorder,
    shown: TimelineOptions,
    to_stderr: bool,
    /// Whether the timeline's stream still takes writes.
    printing: bool,
}

impl Timeline {
    fn emit(&mut self, t: f64, kind: EventKind) {
        let e = Event::new(t, kind);
        let line = mend_run::format_timeline_with(std::slice::from_ref(&e), self.shown);
        // A closed stdout (`mend run ... | head`) stops the printing, not
        // the run: the robot still gets its `bye` and the log its end.
        if self.printing {
            self.printing = crate::stdout::try_write(&line, self.to_stderr);
        }
        self.record.record(e);
    }
}

/// Runs the scenario on the robot `--robot` names. The outer error is
/// connecting to the robot; the inner one is the run's own.
fn drive(
    args: &RunArgs,
    scenario: &Scenario,
    options: &RunOptions,
    emit: &mut dyn FnMut(f64, EventKind),
) -> miette::Result<Result<RunSummary, RunError>> {
    match args.robot.as_str() {
        "sim" => {
            let mut robot = sim_robot(args, scenario, options)?;
            if let Some(p) = robot.base_pose() {
                emit(robot.now(), p);
            }
            Ok(mend_run::run(scenario, &mut robot, options, emit))
        }
        "stdio" => {
            let mut robot = mend_run::StdioRobot::stdio(scenario, Some(reply_timeout(args)));
            let r = mend_run::run(scenario, &mut robot, options, emit);
            let _ = robot.bye(RunStatus::of(&r));
            Ok(r)
        }
        other => {
            let Some(addr) = other.strip_prefix("tcp:") else {
                return Err(miette::miette!("--robot {other}: expected `sim`, `stdio` or `tcp:HOST:PORT`"));
            };
            let mut robot = mend_run::TcpRobot::connect(scenario, addr, Some(reply_timeout(args)))
                .into_diagnostic()
                .wrap_err_with(|| format!("--robot {other}"))?;
            let r = mend_run::run(scenario, &mut robot, options, emit);
            let _ = robot.bye(RunStatus::of(&r));
            Ok(r)
        }
    }
}

fn reply_timeout(args: &RunArgs) -> std::time::Duration {
    std::time::Duration::from_secs_f64(args.robot_timeout)
}

/// What to say when `--cycles N` ended at the time limit before N cycles
/// (the scenario's `max_time` bounds every run).
fn short_of_cycles(args: &RunArgs, options: &RunOptions, summary: &RunSummary) -> Option<String> {
    let wanted = args.cycles?;
    if summary.status != RunStatus::TimeLimit || summary.cycles >= wanted {
        return None;
    }
    Some(format!(
        "note: stopped at the time limit, {} s of simulated time ([simulator] max_time), after {} of the {wanted} \
         cycles asked for; raise max_time in the scenario for more",
        options.until_time, summary.cycles
    ))
}

fn print_summary(summary: &RunSummary) {
    let secs: Vec<String> = summary.recovery_seconds.iter().map(|s| format!("{:.0} ms", s * 1e3)).collect();
    eprintln!(
        "{} violation(s), {} recovery(ies) [{}], {} task cycle(s)",
        summary.violations,
        summary.recovery_seconds.len(),
        secs.join(", "),
        summary.cycles
    );
}

/// Where the run logged in `log` stopped.
fn resume_point(log: &Path) -> miette::Result<ResumePoint> {
    let contents = mend_run::read_log(log).into_diagnostic()?;
    if let Some(cut) = &contents.truncated {
        eprintln!("warning: {}: the last line was cut short ({cut}); resuming from the line before", log.display());
    }
    if let Some(bad) = &contents.damaged {
        eprintln!(
            "warning: {}:{}: not an event ({}); resuming from the events before it (the whole log is kept as {}.damaged)",
            log.display(),
            bad.line,
            bad.message,
            log.display()
        );
    }
    let point =
        ResumePoint::from_events(&contents.events).into_diagnostic().wrap_err_with(|| log.display().to_string())?;
    // A run that ended on an error (the robot gone, a lost connection) is
    // what resuming is for; one that reached its own end is over.
    if let Some(status) = point.finished.as_deref().filter(|s| *s != "error") {
        return Err(miette::miette!("{}: that run finished ({status}); there is nothing to resume", log.display()));
    }
    Ok(point)
}

/// What `--resume LOG` goes on from: the scenario of the log (checked),
/// the spec of its last committed recovery and the skills its committed
/// repairs added.
fn resume_from(
    log: &Path,
    point: ResumePoint,
    scenario: &Scenario,
    scenario_path: &Path,
    hash: Option<&str>,
) -> miette::Result<Resume> {
    let differs = point.scenario != scenario.name
        || matches!((point.scenario_hash.as_deref(), hash), (Some(logged), Some(given)) if logged != given);
    if differs {
        return Err(miette::miette!(
            "{}: the scenario does not match the log: the log's run is of scenario `{}` ({}, digest {}), the \
             scenario given is `{}` ({}, digest {}); resume with the scenario the run was started with",
            log.display(),
            point.scenario,
            point.scenario_file.as_deref().unwrap_or("file not recorded"),
            point.scenario_hash.as_deref().unwrap_or("not recorded"),
            scenario.name,
            scenario_path.display(),
            hash.unwrap_or("unreadable")
        ));
    }
    let contents = mend_run::read_log(log).into_diagnostic()?;
    let committed: std::collections::BTreeSet<&str> = point.new_skills.iter().map(String::as_str).collect();
    let mut skills = Vec::new();
    for e in &contents.events {
        if let EventKind::Repair { new_skills, .. } = &e.kind {
            for r in new_skills.iter().filter(|r| committed.contains(r.name.as_str())) {
                let skill = mend_run::skill_from_record(r).ok_or_else(|| {
                    miette::miette!("{}: new skill `{}` is logged without its definition", log.display(), r.name)
                })?;
                skills.push(skill);
            }
        }
    }
    let spec = point.repaired.then(|| diag::load_spec(&resolve(log, &point.spec), None)).transpose()?;
    Ok(Resume { spec, skills, point })
}

/// The simulated robot: a new world, or for `--resume` the logged run's
/// world rebuilt from its log.
fn sim_robot(args: &RunArgs, scenario: &Scenario, options: &RunOptions) -> miette::Result<SimRobot> {
    let seed = args.seed.or(options.resume.as_ref().map(|r| r.point.seed));
    let sim_options = mend_sim::SimOptions { seed, ..Default::default() };
    match &options.resume {
        None => SimRobot::new(scenario, sim_options).into_diagnostic().wrap_err("the simulator"),
        Some(r) => {
            let p = &r.point;
            SimRobot::resumed(scenario, sim_options, &p.commands, &p.disturbances, p.t)
                .into_diagnostic()
                .wrap_err("rebuilding the simulated world from the log")
        }
    }
}
