//! Running a child `mend` with a time limit: the benchmarks run every case
//! in its own process, so that one huge fixpoint step cannot overrun the
//! limit (a deadline inside the solver is only checked between steps) and
//! every case starts with a fresh node store.

use miette::{IntoDiagnostic, WrapErr};
use std::io::Read;
use std::process::{Command, ExitStatus, Stdio};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, OnceLock};
use std::time::{Duration, Instant};

/// Set when mend is asked to stop (SIGTERM, SIGINT, SIGHUP) while it runs
/// children: the child is killed and mend exits, so that no `mend synth`
/// outlives the `mend bench` that started it (a child is a process of its
/// own, and a signal to the parent alone used to leave it running).
static STOP: OnceLock<Arc<AtomicBool>> = OnceLock::new();

/// Exit code after a stop signal (128 + SIGTERM, as a shell reports it).
const STOPPED_EXIT: i32 = 143;

/// The stop flag, its signal handlers installed on first use.
fn stop_flag() -> &'static Arc<AtomicBool> {
    STOP.get_or_init(|| {
        let flag = Arc::new(AtomicBool::new(false));
        for sig in [signal_hook::consts::SIGTERM, signal_hook::consts::SIGINT, signal_hook::consts::SIGHUP] {
            // Without the handler the signal still ends mend, only the
            // child may outlive it.
            let _ = signal_hook::flag::register(sig, Arc::clone(&flag));
        }
        flag
    })
}

/// Ends mend after a stop signal, once no child runs.
fn exit_if_stopped() {
    if stop_flag().load(Ordering::Relaxed) {
        eprintln!("stopped: a signal asked mend to end");
        std::process::exit(STOPPED_EXIT);
    }
}

/// What a child did.
pub struct Finished {
    /// `None` when it was killed at the limit.
    pub status: Option<ExitStatus>,
    pub stdout: String,
    pub stderr: String,
    pub seconds: f64,
}

impl Finished {
    /// Whether it exited with code 0.
    pub fn succeeded(&self) -> bool {
        self.status.is_some_and(|s| s.success())
    }

    /// The first non-empty line of its error output, for a table cell.
    pub fn first_error_line(&self) -> String {
        self.stderr.lines().map(str::trim).find(|l| !l.is_empty()).unwrap_or("no output").to_string()
    }
}

/// Runs `cmd` (stdin closed, output captured) and kills it after `limit`.
pub fn run(mut cmd: Command, limit: Duration) -> miette::Result<Finished> {
    cmd.stdin(Stdio::null()).stdout(Stdio::piped()).stderr(Stdio::piped());
    let what = format!("{:?}", cmd.get_program());
    exit_if_stopped();
    let stop = stop_flag();
    let start = Instant::now();
    let mut child = cmd.spawn().into_diagnostic().wrap_err_with(|| format!("cannot run {what}"))?;
    // Read both pipes while waiting: a child that writes more than a pipe
    // holds would otherwise block forever.
    let out = drain(child.stdout.take());
    let err = drain(child.stderr.take());
    let status = loop {
        if let Some(status) = child.try_wait().into_diagnostic().wrap_err_with(|| format!("waiting for {what}"))? {
            break Some(status);
        }
        let stopped = stop.load(Ordering::Relaxed);
        if stopped || start.elapsed() > limit {
            let _ = child.kill();
            let _ = child.wait();
            exit_if_stopped();
            break None;
        }
        std::thread::sleep(Duration::from_millis(2));
    };
    let seconds = start.elapsed().as_secs_f64();
    Ok(Finished { status, stdout: out.join().unwrap_or_default(), stderr: err.join().unwrap_or_default(), seconds })
}

/// Reads a pipe to its end on its own thread.
fn drain<R: Read + Send + 'static>(pipe: Option<R>) -> std::thread::JoinHandle<String> {
    std::thread::spawn(move || {
        let mut text = String::new();
        if let Some(mut p) = pipe {
            let _ = p.read_to_string(&mut text);
        }
        text
    })
}
