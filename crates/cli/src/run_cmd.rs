//! `mend run SCENARIO`: the paper's Algorithm 1 on the simulated workspace,
//! printing a readable timeline, with an optional event log and report.

use crate::diag;
use crate::files;
use clap::Args;
use mend_run::{
    Event, EventKind, EventLog, LogError, Resume, ResumePoint, RunError, RunOptions, RunStatus, RunSummary, SimRobot,
    TimelineOptions,
};
use mend_world::Scenario;
use miette::{IntoDiagnostic, WrapErr};
use std::path::{Path, PathBuf};

#[derive(Args)]
pub struct RunArgs {
    /// The scenario (`*.toml`); with `--resume`, the one recorded in the log by default.
    #[arg(required_unless_present = "resume")]
    pub scenario: Option<PathBuf>,
    /// Go on from the run logged in LOG (after a crash): its last repaired
    /// spec and the skills its repairs added; events are appended to LOG.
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
    /// Where the spec with every repair so far is written after each recovery
    /// (default: next to the log, `<log>.spec.structuredslugsplus`).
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
    /// Seconds a skill may go without progress before it counts as failed
    /// (retried, then a violation), and a run may stand still before it
    /// ends stalled (exit 3); default: from the scenario, three times each
    /// skill's duration at its `base_speed` and `arm_duration`, plus 5 s.
    #[arg(long, value_name = "SECONDS", value_parser = crate::numbers::seconds)]
    pub progress_timeout: Option<f64>,
}

/// Exit code 0: done; 2: unrecoverable; 3: stalled; errors are 1 (through miette).
pub fn run(args: RunArgs) -> miette::Result<i32> {
    let resumed = args.resume.as_deref().map(resume_point).transpose()?;
    let scenario_path = scenario_path(&args, resumed.as_ref().map(|(point, _)| point))?;
    let scenario = diag::load_scenario(&scenario_path, None)?;
    // A resumed run's clock goes on from the log's last event.
    let t0 = resumed.as_ref().map_or(0.0, |(p, _)| p.t);
    let options = run_options(&args, &scenario, resumed.map(|(_, r)| r));
    let mut outputs: Vec<(&str, &Path)> = Vec::new();
    outputs.extend(args.log.as_deref().map(|p| ("--log", p)));
    outputs.extend(args.report.as_deref().map(|p| ("--report", p)));
    outputs.extend(options.spec_out.as_deref().map(|p| ("--spec-out", p)));
    files::refuse_overwriting(&outputs, &[scenario_path.as_path()])?;
    let mut timeline = Timeline {
        log: open_log(&args)?,
        log_error: None,
        events: Vec::new(),
        shown: TimelineOptions { steps: args.verbose, poses: false },
        // A robot on stdout owns it: the timeline moves to stderr.
        to_stderr: args.robot == "stdio",
        printing: true,
        t0,
    };
    if args.resume.is_none() {
        timeline.emit(
            0.0,
            EventKind::RunStarted {
                scenario: scenario.name.clone(),
                scenario_file: Some(scenario_path.display().to_string()),
                spec: scenario_path.display().to_string(),
                seed: args.seed.unwrap_or(scenario.simulator.seed),
                format: mend_run::LOG_FORMAT,
            },
        );
    }
    let result = drive(&args, &scenario, &options, &mut |t, kind| timeline.emit(t, kind))?;
    if let Some(e) = timeline.log_error {
        return Err(miette::Report::from_err(e).wrap_err("writing the log"));
    }
    if let Some(path) = &args.report {
        let html = mend_run::render_report(&scenario, &timeline.events);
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
    match (&args.scenario, resumed) {
        (Some(p), _) => Ok(p.clone()),
        (None, Some(point)) => point
            .scenario_file
            .clone()
            .map(PathBuf::from)
            .ok_or_else(|| miette::miette!("the log does not record its scenario file: name the scenario")),
        (None, None) => Err(miette::miette!("name a scenario or a log to --resume")),
    }
}

/// A new log for `--log`, the resumed one (appended to) for `--resume`.
fn open_log(args: &RunArgs) -> miette::Result<Option<EventLog>> {
    let log = match (&args.log, &args.resume) {
        (Some(p), _) => Some(EventLog::create(p)),
        (None, Some(p)) => Some(EventLog::resume(p)),
        (None, None) => None,
    };
    log.transpose().into_diagnostic()
}

fn run_options(args: &RunArgs, scenario: &Scenario, resume: Option<Resume>) -> RunOptions {
    let log_path = args.log.as_ref().or(args.resume.as_ref());
    let spec_out = args.spec_out.clone().or_else(|| log_path.map(|l| l.with_extension("spec.structuredslugsplus")));
    RunOptions {
        until_time: args.until_time.unwrap_or(scenario.simulator.max_time),
        cycles: args.cycles,
        spec_out,
        resume,
        progress_timeout: args.progress_timeout,
        ..RunOptions::default()
    }
}

/// Where the run's events go: printed as the timeline, written to the log,
/// kept for the report.
struct Timeline {
    log: Option<EventLog>,
    /// The first failed log write; the run goes on and fails at its end.
    log_error: Option<LogError>,
    events: Vec<Event>,
    shown: TimelineOptions,
    to_stderr: bool,
    /// Whether the timeline's stream still takes writes.
    printing: bool,
    t0: f64,
}

impl Timeline {
    fn emit(&mut self, t: f64, kind: EventKind) {
        let e = Event::new(t + self.t0, kind);
        let line = mend_run::format_timeline_with(std::slice::from_ref(&e), self.shown);
        // A closed stdout (`mend run ... | head`) stops the printing, not
        // the run: the robot still gets its `bye` and the log its end.
        if self.printing {
            self.printing = crate::stdout::try_write(&line, self.to_stderr);
        }
        if let Some(l) = self.log.as_mut() {
            if let Err(err) = l.write(&e) {
                self.log_error.get_or_insert(err);
            }
        }
        self.events.push(e);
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
            let mut sim_options = mend_sim::SimOptions::default();
            if let Some(seed) = args.seed {
                sim_options.seed = Some(seed);
            }
            let mut robot = SimRobot::new(scenario, sim_options).into_diagnostic().wrap_err("the simulator")?;
            if let Some(p) = robot.base_pose() {
                emit(0.0, p);
            }
            Ok(mend_run::run(scenario, &mut robot, options, emit))
        }
        "stdio" => {
            let mut robot = mend_run::StdioRobot::stdio(scenario);
            let r = mend_run::run(scenario, &mut robot, options, emit);
            let _ = robot.bye(status_name(&r));
            Ok(r)
        }
        other => {
            let Some(addr) = other.strip_prefix("tcp:") else {
                return Err(miette::miette!("--robot {other}: expected `sim`, `stdio` or `tcp:HOST:PORT`"));
            };
            let mut robot = mend_run::TcpRobot::connect(scenario, addr, Some(std::time::Duration::from_secs(30)))
                .into_diagnostic()
                .wrap_err_with(|| format!("--robot {other}"))?;
            let r = mend_run::run(scenario, &mut robot, options, emit);
            let _ = robot.bye(status_name(&r));
            Ok(r)
        }
    }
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

/// What `--resume LOG` goes on from: the last spec written and the skills
/// the logged repairs added.
fn resume_point(log: &Path) -> miette::Result<(ResumePoint, Resume)> {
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
    if let Some(status) = &point.finished {
        return Err(miette::miette!("{}: that run finished ({status}); there is nothing to resume", log.display()));
    }
    let mut skills = Vec::new();
    for e in &contents.events {
        if let EventKind::Repair { new_skills, .. } = &e.kind {
            for r in new_skills {
                let skill = mend_run::skill_from_record(r).ok_or_else(|| {
                    miette::miette!("{}: new skill `{}` is logged without its definition", log.display(), r.name)
                })?;
                skills.push(skill);
            }
        }
    }
    let spec = if point.repaired {
        diag::load_spec(Path::new(&point.spec), None)?
    } else {
        return Err(miette::miette!(
            "{}: no recovery was logged, so there is no repaired spec: start the run again instead",
            log.display()
        ));
    };
    Ok((point, Resume { spec, skills }))
}

fn status_name(r: &Result<RunSummary, RunError>) -> &'static str {
    match r {
        Ok(s) => match s.status {
            RunStatus::Done => "ok",
            RunStatus::TimeLimit => "timeout",
            RunStatus::Unrecoverable(_) => "unrecoverable",
            RunStatus::Stalled(_) => "stalled",
        },
        Err(_) => "error",
    }
}
