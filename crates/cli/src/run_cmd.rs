//! `mend run SCENARIO`: the paper's Algorithm 1 on the simulated workspace,
//! printing a readable timeline, with an optional event log and report.

use clap::Args;
use mend_run::{Event, EventKind, EventLog, RunOptions, RunStatus, SimRobot, TimelineOptions};
use std::path::PathBuf;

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
    #[arg(long, conflicts_with = "cycles")]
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
}

/// Exit code 0: done; 2: unrecoverable; errors are 1 (through miette).
pub fn run(args: RunArgs) -> miette::Result<i32> {
    let resumed = match &args.resume {
        Some(log) => Some(resume_point(log)?),
        None => None,
    };
    let scenario_path = match (&args.scenario, &resumed) {
        (Some(p), _) => p.clone(),
        (None, Some((point, _))) => PathBuf::from(
            point
                .scenario_file
                .clone()
                .ok_or_else(|| miette::miette!("the log does not record its scenario file: name the scenario"))?,
        ),
        (None, None) => return Err(miette::miette!("name a scenario or a log to --resume")),
    };
    let scenario = mend_world::load(&scenario_path, None).map_err(|e| miette::miette!("{e}"))?;
    let mut sim_options = mend_sim::SimOptions::default();
    if let Some(seed) = args.seed {
        sim_options.seed = Some(seed);
    }
    let mut log = match (&args.log, &args.resume) {
        (Some(p), _) => Some(EventLog::create(p).map_err(|e| miette::miette!("{e}"))?),
        (None, Some(p)) => Some(EventLog::resume(p).map_err(|e| miette::miette!("{e}"))?),
        (None, None) => None,
    };
    let log_path = args.log.clone().or_else(|| args.resume.clone());
    let spec_out =
        args.spec_out.clone().or_else(|| log_path.as_ref().map(|l| l.with_extension("spec.structuredslugsplus")));
    // A resumed run's clock goes on from the log's last event.
    let t0 = resumed.as_ref().map_or(0.0, |(p, _)| p.t);
    let options = RunOptions {
        until_time: args.until_time.unwrap_or(scenario.simulator.max_time),
        cycles: args.cycles,
        spec_out,
        resume: resumed.map(|(_, r)| r),
        ..RunOptions::default()
    };
    let mut events: Vec<Event> = Vec::new();
    let mut log_error = None;
    let shown = TimelineOptions { steps: args.verbose, poses: false };
    // A robot on stdout owns it: the timeline moves to stderr.
    let to_stderr = args.robot == "stdio";
    let mut emit = |t: f64, kind: EventKind| {
        let e = Event::new(t + t0, kind);
        let line = mend_run::format_timeline_with(std::slice::from_ref(&e), shown);
        if to_stderr {
            eprint!("{line}");
        } else {
            print!("{line}");
        }
        if let Some(l) = log.as_mut() {
            if let Err(err) = l.write(&e) {
                log_error.get_or_insert(err);
            }
        }
        events.push(e);
    };
    if args.resume.is_none() {
        emit(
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
    let result = match args.robot.as_str() {
        "sim" => {
            let mut robot = SimRobot::new(&scenario, sim_options).map_err(|e| miette::miette!("the simulator: {e}"))?;
            if let Some(p) = robot.base_pose() {
                emit(0.0, p);
            }
            mend_run::run(&scenario, &mut robot, &options, &mut emit)
        }
        "stdio" => {
            let mut robot = mend_run::StdioRobot::stdio(&scenario);
            let r = mend_run::run(&scenario, &mut robot, &options, &mut emit);
            let _ = robot.bye(status_name(&r));
            r
        }
        other => {
            let Some(addr) = other.strip_prefix("tcp:") else {
                return Err(miette::miette!("--robot {other}: expected `sim`, `stdio` or `tcp:HOST:PORT`"));
            };
            let mut robot = mend_run::TcpRobot::connect(&scenario, addr, Some(std::time::Duration::from_secs(30)))
                .map_err(|e| miette::miette!("--robot {other}: {e}"))?;
            let r = mend_run::run(&scenario, &mut robot, &options, &mut emit);
            let _ = robot.bye(status_name(&r));
            r
        }
    };
    if let Some(e) = log_error {
        return Err(miette::miette!("writing the log: {e}"));
    }
    if let Some(path) = &args.report {
        let html = mend_run::render_report(&scenario, &events);
        mend_run::write_atomically(path, &html).map_err(|e| miette::miette!("{e}"))?;
        eprintln!("report written to {}", path.display());
    }
    let summary = result.map_err(|e| miette::miette!("{e}"))?;
    let secs: Vec<String> = summary.recovery_seconds.iter().map(|s| format!("{:.0} ms", s * 1e3)).collect();
    eprintln!(
        "{} violation(s), {} recovery(ies) [{}], {} task cycle(s)",
        summary.violations,
        summary.recovery_seconds.len(),
        secs.join(", "),
        summary.cycles
    );
    Ok(match summary.status {
        RunStatus::Done | RunStatus::TimeLimit => 0,
        RunStatus::Unrecoverable(_) => 2,
    })
}

/// What `--resume LOG` goes on from: the last spec written and the skills
/// the logged repairs added.
fn resume_point(log: &std::path::Path) -> miette::Result<(mend_run::ResumePoint, mend_run::Resume)> {
    let contents = mend_run::read_log(log).map_err(|e| miette::miette!("{e}"))?;
    if let Some(cut) = &contents.truncated {
        eprintln!("warning: {}: the last line was cut short ({cut}); resuming from the line before", log.display());
    }
    let point =
        mend_run::ResumePoint::from_events(&contents.events).map_err(|e| miette::miette!("{}: {e}", log.display()))?;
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
        crate::diag::load_spec(std::path::Path::new(&point.spec), None)?
    } else {
        return Err(miette::miette!(
            "{}: no recovery was logged, so there is no repaired spec: start the run again instead",
            log.display()
        ));
    };
    Ok((point, mend_run::Resume { spec, skills }))
}

fn status_name(r: &Result<mend_run::RunSummary, mend_run::RunError>) -> &'static str {
    match r {
        Ok(s) => match s.status {
            RunStatus::Done => "ok",
            RunStatus::TimeLimit => "timeout",
            RunStatus::Unrecoverable(_) => "unrecoverable",
        },
        Err(_) => "error",
    }
}
