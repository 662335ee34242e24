//! The JSON-lines event log: writing one event per line, reading a log back,
//! writing the repaired spec atomically, and what a resumed run needs.
//!
//! # Resuming
//!
//! A run that crashed or was stopped is resumed from its log
//! ([`ResumePoint::from_events`]) and goes on as the same run. It needs:
//!
//! * the spec to go on with: that of the last committed recovery, else the
//!   scenario's (compiled again at the run's first logged state, so the
//!   strategy is the one the logged node numbers are of). Each recovery
//!   writes its own numbered spec file before it logs `spec_written`, and
//!   commits at its `repair` event (which follows `spec_written`), or at
//!   `spec_written` when relaxing was enough. A violation whose recovery
//!   did not commit ([`ResumePoint::cut`]) is recovered from again, so no
//!   skill is made twice and none is lost;
//! * the scenario file, its digest and the seed of `run_started`;
//! * the last `step_observed`: the state and strategy node the run was in
//!   (after a later committed recovery: the state it went on from, with no
//!   node), its number, and every logged state, on which the goals met and
//!   the cycles completed are counted again;
//! * the skill commands (`skill_started`, `skill_stopped`) and the
//!   disturbances logged, from which a simulated world is rebuilt
//!   (`SimRobot::resumed`);
//! * the run time `t` of the last event, so the run's clock and time limit
//!   go on, and the number of recoveries, so counts and spec numbers do.
//!
//! [`EventLog::resume`] reopens the log for appending after cutting off a
//! half-written last line, so the resumed log stays readable. Paths a log
//! records are relative to its folder (or absolute).

mod resume;

pub use resume::{CutRecovery, LastStep, ResumeError, ResumePoint};

use crate::events::{Event, EventKind};
use std::fs::{File, OpenOptions};
use std::io::{Read, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};

/// Why a log or a spec file could not be written or read.
#[derive(Debug, thiserror::Error)]
pub enum LogError {
    /// Opening, reading or replacing the file failed.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// What the system said.
        #[source]
        source: std::io::Error,
    },
    /// Writing an event to the log failed.
    #[error("cannot write event: {0}")]
    Write(#[source] std::io::Error),
    /// An event could not be encoded as JSON.
    #[error("cannot encode event: {0}")]
    Encode(#[source] serde_json::Error),
    /// Another run holds the log (two runs given the same `--log`).
    #[error("{}: another mend run is writing this log", path.display())]
    Locked {
        /// The log.
        path: PathBuf,
    },
}

/// Takes the exclusive lock on an open log, or says who holds it.
fn lock(file: &File, path: &Path) -> Result<(), LogError> {
    match file.try_lock() {
        Ok(()) => Ok(()),
        Err(std::fs::TryLockError::WouldBlock) => Err(LogError::Locked { path: path.into() }),
        Err(std::fs::TryLockError::Error(source)) => Err(LogError::Io { path: path.into(), source }),
    }
}

/// The length of the log's complete, readable lines from its start, and
/// whether a damaged line (one that is not an event, with lines after it)
/// ends them rather than an incomplete last line.
fn readable_prefix(bytes: &[u8]) -> (usize, bool) {
    let mut at = 0;
    while at < bytes.len() {
        let Some(n) = bytes[at..].iter().position(|&b| b == b'\n') else { return (at, false) };
        let line = String::from_utf8_lossy(&bytes[at..at + n]);
        let line = line.trim_end_matches('\r');
        if !line.trim().is_empty() && serde_json::from_str::<Event>(line).is_err() {
            return (at, true);
        }
        at += n + 1;
    }
    (at, false)
}

/// A line of a log that is not an event.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("line {line}: {message}")]
pub struct ParseError {
    /// 1-based.
    pub line: usize,
    /// Why it is not an event.
    pub message: String,
}

/// Writes events, one JSON object per line, flushing after each so a crash
/// loses at most the event being written.
pub struct EventLog<W: Write = File> {
    out: W,
    written: usize,
    /// Lines the log holds (those it had when reopened and those written).
    lines: usize,
    /// A crash test's fault: abort the process once the log holds this many
    /// lines ([`EventLog::abort_after`]).
    abort_at: Option<usize>,
}

impl EventLog<File> {
    /// Creates (or empties) the log file, locked for this run alone: a
    /// second run given the same `--log` fails before it writes (two runs
    /// interleaving their events corrupted the log).
    pub fn create(path: &Path) -> Result<Self, LogError> {
        let io = |source| LogError::Io { path: path.into(), source };
        let file = OpenOptions::new().write(true).create(true).truncate(false).open(path).map_err(io)?;
        lock(&file, path)?;
        file.set_len(0).map_err(io)?;
        Ok(EventLog::new(file))
    }

    /// Opens an existing log to append to, locked (see
    /// [`EventLog::create`]). What follows the readable events is cut off
    /// first, so that the next event starts on a line of its own and a
    /// reader reaches it: a last line a crash left incomplete, or
    /// everything from a damaged line on, which is kept beside the log as
    /// `<log>.damaged` (nothing is lost).
    pub fn resume(path: &Path) -> Result<Self, LogError> {
        let io = |source| LogError::Io { path: path.into(), source };
        let mut file = OpenOptions::new().read(true).write(true).open(path).map_err(io)?;
        lock(&file, path)?;
        let mut bytes = Vec::new();
        file.read_to_end(&mut bytes).map_err(io)?;
        let (keep, damaged) = readable_prefix(&bytes);
        if damaged {
            let mut backup = path.as_os_str().to_owned();
            backup.push(".damaged");
            crate::atomic::write_file_atomically(Path::new(&backup), &bytes).map_err(io)?;
        }
        file.set_len(keep as u64).map_err(io)?;
        file.seek(SeekFrom::End(0)).map_err(io)?;
        let mut log = EventLog::new(file);
        log.lines = bytes[..keep].iter().filter(|&&b| b == b'\n').count();
        Ok(log)
    }
}

impl<W: Write> EventLog<W> {
    /// A log writing to `out`, nothing written yet.
    pub fn new(out: W) -> Self {
        EventLog { out, written: 0, lines: 0, abort_at: None }
    }

    /// For crash tests: the process aborts (no destructor runs, nothing
    /// more is written) right after the line that makes the log `lines`
    /// lines long, as a `kill -9` there would leave it.
    pub fn abort_after(&mut self, lines: usize) {
        self.abort_at = Some(lines);
    }

    /// Writes one event as one line and flushes.
    pub fn write(&mut self, event: &Event) -> Result<(), LogError> {
        let mut line = serde_json::to_string(event).map_err(LogError::Encode)?;
        line.push('\n');
        // One write_all of the whole line: a crash leaves at most this line
        // incomplete, which the reader tolerates at the end of a log.
        self.out.write_all(line.as_bytes()).map_err(LogError::Write)?;
        self.out.flush().map_err(LogError::Write)?;
        self.written += 1;
        self.lines += 1;
        if self.abort_at == Some(self.lines) {
            std::process::abort();
        }
        Ok(())
    }

    /// Writes `Event { t, kind }`.
    pub fn emit(&mut self, t: f64, kind: EventKind) -> Result<(), LogError> {
        self.write(&Event::new(t, kind))
    }

    /// Events written through this writer.
    pub fn written(&self) -> usize {
        self.written
    }

    /// The writer, e.g. to read back what an in-memory log holds.
    pub fn into_inner(self) -> W {
        self.out
    }
}

/// The events of a log, and the incomplete last line if there was one.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct LogContents {
    /// Every complete event, in order.
    pub events: Vec<Event>,
    /// A last line without a newline that is not an event: the run was cut
    /// off while writing it. It is left out of `events`.
    pub truncated: Option<ParseError>,
    /// A line that is not an event, with lines after it: `events` are
    /// those before it (what follows cannot be trusted to continue them).
    pub damaged: Option<ParseError>,
}

/// Parses a log's text. Blank lines are skipped. Reading stops at the
/// first line that is not an event: a last line with no newline, which a
/// crash leaves behind ([`LogContents::truncated`]), or a damaged line
/// ([`LogContents::damaged`]); the events before it are kept.
pub fn parse_log(text: &str) -> LogContents {
    let mut out = LogContents::default();
    let ends_with_newline = text.ends_with('\n');
    let lines: Vec<&str> = text.split('\n').collect();
    // `split` yields an empty piece after a final newline; it is not a line.
    let count = if ends_with_newline { lines.len() - 1 } else { lines.len() };
    for (i, raw) in lines.iter().take(count).enumerate() {
        let line = raw.trim_end_matches('\r');
        if line.trim().is_empty() {
            continue;
        }
        match serde_json::from_str::<Event>(line) {
            Ok(e) => out.events.push(e),
            Err(e) => {
                let err = ParseError { line: i + 1, message: e.to_string() };
                if i + 1 == count && !ends_with_newline {
                    out.truncated = Some(err);
                } else {
                    out.damaged = Some(err);
                }
                break;
            }
        }
    }
    out
}

/// Reads and parses a log file.
pub fn read_log(path: &Path) -> Result<LogContents, LogError> {
    let text = std::fs::read_to_string(path).map_err(|source| LogError::Io { path: path.into(), source })?;
    Ok(parse_log(&text))
}

/// Writes `text` to `path` atomically ([`crate::atomic`]).
pub fn write_atomically(path: &Path, text: &str) -> Result<(), LogError> {
    crate::atomic::write_file_atomically(path, text.as_bytes())
        .map_err(|source| LogError::Io { path: path.into(), source })
}

/// Where a run's events are kept: the log, if there is one, and every
/// event in order (for the report). A failed log write does not stop the
/// run: the first one is kept for its end.
pub struct Recorder {
    log: Option<EventLog>,
    /// The first failed write of the log.
    pub log_error: Option<LogError>,
    /// Every event recorded, in order.
    pub events: Vec<Event>,
}

impl Recorder {
    /// Records into `log` (none: the events are only kept).
    pub fn new(log: Option<EventLog>) -> Self {
        Recorder { log, log_error: None, events: Vec::new() }
    }

    /// Writes `event` to the log and keeps it.
    pub fn record(&mut self, event: Event) {
        if let Some(l) = self.log.as_mut() {
            if let Err(err) = l.write(&event) {
                self.log_error.get_or_insert(err);
            }
        }
        self.events.push(event);
    }
}

/// `path` as a log in `log_dir` records it: relative to that folder when
/// it lies inside, else absolute.
pub fn recorded_path(path: &Path, log_dir: Option<&Path>) -> String {
    let absolute = std::path::absolute(path).unwrap_or_else(|_| path.to_path_buf());
    let inside = log_dir.and_then(|d| absolute.strip_prefix(d).ok());
    inside.unwrap_or(&absolute).display().to_string()
}

/// The FNV-1a digest (64 bits, hex) of a file's bytes, as `run_started`
/// records it for the scenario: enough to tell two scenario files apart,
/// not a defence against forgery.
pub fn content_hash(bytes: &[u8]) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    format!("{h:016x}")
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::events::{NewSkillRecord, ViolatedAssumption};

    fn tmp_dir(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("mend-run-log-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    pub(super) fn sample() -> Vec<Event> {
        vec![
            Event::new(
                0.0,
                EventKind::RunStarted {
                    scenario: "factory".into(),
                    scenario_file: Some("examples/factory.toml".into()),
                    spec: "run/factory.structuredslugsplus".into(),
                    seed: 1,
                    format: crate::events::LOG_FORMAT,
                    scenario_hash: None,
                },
            ),
            Event::new(
                0.1,
                EventKind::StepObserved {
                    step: 1,
                    inputs: vec!["p_base_x4".into(), "empty".into()],
                    outputs: vec![],
                    node: Some(7),
                },
            ),
            Event::new(0.2, EventKind::Pose { object: "base".into(), position: vec![-0.95, -0.05], region: None }),
            Event::new(
                14.0,
                EventKind::Violation {
                    x: vec!["p_stone_t0".into()],
                    y: vec!["pick3".into()],
                    x_next: vec!["p_stone_t3".into()],
                    violated: vec![ViolatedAssumption {
                        section: "ENV_TRANS_HARD".into(),
                        line: Some(57),
                        text: "p_stone_t0 -> p_stone_t0'".into(),
                        name: Some("Assumption 1 \"static\" <stone>".into()),
                    }],
                    interrupted: Some("pick3".into()),
                },
            ),
            Event::new(
                14.0,
                EventKind::Repair {
                    new_skills: vec![NewSkillRecord {
                        name: "place4".into(),
                        skill_type: "manipulation".into(),
                        primitive: "place".into(),
                        path: vec!["block: ee -> t0".into()],
                        derived_from: Some("place3".into()),
                        definition: None,
                    }],
                    ms: 12.25,
                },
            ),
            Event::new(14.0, EventKind::SpecWritten { path: "run/factory.1.structuredslugsplus".into() }),
            Event::new(20.0, EventKind::RunFinished { status: "ok".into(), cycles: 2 }),
        ]
    }

    #[test]
    fn events_round_trip_through_a_log_file() {
        let dir = tmp_dir("roundtrip");
        let path = dir.join("run.jsonl");
        let mut log = EventLog::create(&path).unwrap();
        for e in sample() {
            log.write(&e).unwrap();
        }
        assert_eq!(log.written(), sample().len());
        let text = std::fs::read_to_string(&path).unwrap();
        assert_eq!(text.lines().count(), sample().len(), "one event per line");
        let back = read_log(&path).unwrap();
        assert_eq!(back.events, sample());
        assert_eq!(back.truncated, None);
    }

    #[test]
    fn each_event_is_flushed_as_it_is_written() {
        // A writer that records what reached it through flush only.
        struct Sink {
            pending: Vec<u8>,
            flushed: Vec<u8>,
        }
        impl Write for Sink {
            fn write(&mut self, b: &[u8]) -> std::io::Result<usize> {
                self.pending.extend_from_slice(b);
                Ok(b.len())
            }
            fn flush(&mut self) -> std::io::Result<()> {
                self.flushed.append(&mut self.pending);
                Ok(())
            }
        }
        let mut log = EventLog::new(Sink { pending: vec![], flushed: vec![] });
        log.emit(1.0, EventKind::SkillFinished { skill: "a".into() }).unwrap();
        let sink = log.into_inner();
        assert!(sink.pending.is_empty());
        assert_eq!(
            String::from_utf8(sink.flushed).unwrap(),
            "{\"t\":1.0,\"event\":\"skill_finished\",\"skill\":\"a\"}\n"
        );
    }

    #[test]
    fn a_damaged_line_keeps_the_events_before_it_and_says_where_it_is() {
        let good = serde_json::to_string(&sample()[1]).unwrap();
        let text = format!("{good}\n\n{{\"t\":1,\"event\":\"nope\"}}\n{good}\n");
        let c = parse_log(&text);
        assert_eq!(c.events.len(), 1);
        let err = c.damaged.expect("the damaged line is reported");
        assert_eq!(err.line, 3);
        assert!(err.message.contains("nope"), "{}", err.message);
        // A bad last line that does end with a newline was written whole: damage, not a crash.
        let c = parse_log(&format!("{good}\nnot json\n"));
        assert_eq!((c.events.len(), c.damaged.map(|d| d.line), c.truncated), (1, Some(2), None));
    }

    #[test]
    fn resuming_a_damaged_log_keeps_the_damage_beside_it_and_appends_after_the_readable_part() {
        let good = serde_json::to_string(&sample()[1]).unwrap();
        let dir = tmp_dir("damaged");
        let path = dir.join("run.jsonl");
        let original = format!("{good}\n{{\"t\":\n{good}\n");
        std::fs::write(&path, &original).unwrap();
        let mut log = EventLog::resume(&path).expect("resumes");
        log.write(&sample()[1]).unwrap();
        drop(log);
        let c = read_log(&path).unwrap();
        assert_eq!((c.events.len(), c.damaged, c.truncated), (2, None, None));
        let backup = std::fs::read_to_string(dir.join("run.jsonl.damaged")).expect("the damaged log is kept");
        assert_eq!(backup, original);
    }

    #[test]
    fn two_runs_cannot_write_one_log() {
        let dir = tmp_dir("locked");
        let path = dir.join("run.jsonl");
        let mut first = EventLog::create(&path).expect("the first run");
        first.write(&sample()[1]).unwrap();
        let second = EventLog::create(&path);
        assert!(matches!(second, Err(LogError::Locked { .. })), "the second run is refused");
        assert!(matches!(EventLog::resume(&path), Err(LogError::Locked { .. })));
        assert_eq!(read_log(&path).unwrap().events.len(), 1, "the first run's log is untouched");
        drop(first);
        assert!(EventLog::resume(&path).is_ok(), "free again once the first run ends");
    }

    #[test]
    fn a_truncated_last_line_is_tolerated_and_reported() {
        let lines: Vec<String> = sample().iter().map(|e| serde_json::to_string(e).unwrap()).collect();
        let cut = &lines[3][..lines[3].len() / 2];
        let text = format!("{}\n{}\n{cut}", lines[0], lines[1]);
        let got = parse_log(&text);
        assert_eq!(got.events, sample()[..2].to_vec());
        assert_eq!(got.truncated.map(|t| t.line), Some(3));
        // A complete last event without its newline is kept.
        let got = parse_log(&format!("{}\n{}", lines[0], lines[1]));
        assert_eq!(got.events.len(), 2);
        assert_eq!(got.truncated, None);
        assert_eq!(parse_log(""), LogContents::default());
    }

    #[test]
    fn resuming_a_log_cuts_the_partial_line_and_appends() {
        let dir = tmp_dir("resume");
        let path = dir.join("run.jsonl");
        let first = serde_json::to_string(&sample()[0]).unwrap();
        std::fs::write(&path, format!("{first}\n{{\"t\":3,\"ev")).unwrap();
        let mut log = EventLog::resume(&path).unwrap();
        log.write(&sample()[1]).unwrap();
        drop(log);
        let got = read_log(&path).unwrap();
        assert_eq!(got.events, sample()[..2].to_vec());
        assert_eq!(got.truncated, None);
    }

    #[test]
    fn atomic_write_leaves_the_old_or_the_new_content() {
        let dir = tmp_dir("atomic");
        let path = dir.join("spec.structuredslugsplus");
        write_atomically(&path, "old\n").unwrap();
        write_atomically(&path, "new\n").unwrap();
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "new\n");
        let names: Vec<_> = std::fs::read_dir(&dir).unwrap().map(|e| e.unwrap().file_name()).collect();
        assert_eq!(names.len(), 1, "no temporary file left: {names:?}");
        // A failed write (the target is a folder, so the rename fails) keeps
        // what was there and removes the temporary file.
        let folder = dir.join("taken");
        std::fs::create_dir(&folder).unwrap();
        std::fs::write(folder.join("inside"), "x").unwrap();
        assert!(write_atomically(&folder, "new").is_err());
        assert_eq!(std::fs::read_to_string(folder.join("inside")).unwrap(), "x");
        let names: Vec<_> = std::fs::read_dir(&dir).unwrap().map(|e| e.unwrap().file_name()).collect();
        assert_eq!(names.len(), 2, "{names:?}");
        // A missing folder is an error naming the path.
        let e = write_atomically(&dir.join("no/such/spec"), "x").unwrap_err();
        assert!(e.to_string().contains("no/such/spec"), "{e}");
    }

    #[test]
    fn a_concurrent_reader_sees_only_whole_versions() {
        let dir = tmp_dir("atomic-race");
        let path = dir.join("spec");
        let (a, b) = ("a".repeat(1 << 16), "b".repeat(1 << 16));
        write_atomically(&path, &a).unwrap();
        let stop = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
        let reader = {
            let (path, stop, a, b) = (path.clone(), stop.clone(), a.clone(), b.clone());
            std::thread::spawn(move || {
                let mut reads = 0;
                while !stop.load(std::sync::atomic::Ordering::Relaxed) {
                    let got = std::fs::read_to_string(&path).unwrap();
                    assert!(got == a || got == b, "a partial spec of {} bytes", got.len());
                    reads += 1;
                }
                reads
            })
        };
        for i in 0..20 {
            write_atomically(&path, if i % 2 == 0 { &b } else { &a }).unwrap();
        }
        stop.store(true, std::sync::atomic::Ordering::Relaxed);
        assert!(reader.join().unwrap() > 0);
    }

    #[test]
    fn a_log_reopened_counts_its_lines_for_the_crash_hook() {
        let dir = tmp_dir("lines");
        let path = dir.join("run.jsonl");
        let lines: Vec<String> = sample()[..3].iter().map(|e| serde_json::to_string(e).unwrap()).collect();
        std::fs::write(&path, format!("{}\n{{\"t\":", lines.join("\n"))).unwrap();
        let log = EventLog::resume(&path).unwrap();
        assert_eq!((log.lines, log.written()), (3, 0), "the cut line is not counted");
    }

    #[test]
    fn the_digest_tells_files_apart() {
        assert_eq!(content_hash(b""), "cbf29ce484222325");
        assert_ne!(content_hash(b"max_time = 900.0"), content_hash(b"max_time = 901.0"));
    }
}
