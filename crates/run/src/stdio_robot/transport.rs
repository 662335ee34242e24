//! The line transport under the protocol: one command out, one non-blank
//! reply line back, every line numbered, and a connection that is broken
//! for good after the first error that could pair a late reply with the
//! wrong command.

use std::cmp::Ordering;
use std::io::{BufRead, Read, Write};

use super::protocol::{parse, Ack, Command, Expect, Numbered, ReplyKind};
use super::{StdioError, StdioRobot, MAX_LINE, QUOTE};
use crate::events::EventKind;
use serde::Serialize;
use serde_json::Value;

/// Lines in a row that answer no command before the connection is given
/// up: a robot flooding stale lines must not keep mend reading forever.
const MAX_PASSED_OVER: u32 = 100;

/// Lines passed over that are logged one by one in a run.
const MAX_IGNORED_NOTES: u64 = 50;

impl<R: BufRead, W: Write> StdioRobot<R, W> {
    pub(super) fn fail(&mut self, e: StdioError) -> StdioError {
        if self.broken.is_none() && !matches!(e, StdioError::Malformed { .. } | StdioError::Broken(_)) {
            self.broken = Some(e.to_string());
        }
        e
    }

    pub(super) fn send(&mut self, command: &impl Serialize, name: &str) -> Result<(), StdioError> {
        if let Some(why) = &self.broken {
            return Err(StdioError::Broken(why.clone()));
        }
        let mut line = serde_json::to_string(command)
            .map_err(|e| StdioError::Io { doing: format!("encoding `{name}`"), source: e.into() })?;
        line.push('\n');
        if let Err(source) = self.writer.write_all(line.as_bytes()).and_then(|()| self.writer.flush()) {
            return Err(self.fail(StdioError::Io { doing: format!("sending `{name}` to the robot"), source }));
        }
        Ok(())
    }

    /// The next non-blank line, trimmed, with its number.
    pub(super) fn receive(&mut self, waiting: &str) -> Result<(u64, String), StdioError> {
        if let Some(why) = &self.broken {
            return Err(StdioError::Broken(why.clone()));
        }
        loop {
            let mut buf = Vec::new();
            let limit = MAX_LINE as u64 + 1;
            let read = (&mut self.reader).take(limit).read_until(b'\n', &mut buf);
            let waiting = waiting.to_string();
            match read {
                Err(source) => {
                    let e = match source.kind() {
                        std::io::ErrorKind::WouldBlock | std::io::ErrorKind::TimedOut => StdioError::Timeout {
                            seconds: self.reply_timeout.map_or(0.0, |d| d.as_secs_f64()),
                            waiting,
                        },
                        _ => StdioError::Io { doing: format!("reading {waiting}"), source },
                    };
                    return Err(self.fail(e));
                }
                Ok(0) => return Err(self.fail(StdioError::Closed { lines: self.lines, waiting })),
                Ok(_) => {}
            }
            if buf.last() != Some(&b'\n') {
                let line = self.lines + 1;
                let e = if buf.len() > MAX_LINE {
                    StdioError::TooLong { line, waiting }
                } else {
                    StdioError::CutShort { line, waiting }
                };
                return Err(self.fail(e));
            }
            self.lines += 1;
            let line = self.lines;
            let text = match String::from_utf8(buf) {
                Ok(t) => t,
                Err(e) => {
                    let quoted = quote(&String::from_utf8_lossy(e.as_bytes()));
                    return Err(StdioError::Malformed { line, waiting, message: "it is not UTF-8".into(), quoted });
                }
            };
            let text = text.trim();
            if !text.is_empty() {
                return Ok((line, text.to_string()));
            }
        }
    }

    /// Sends `command` with the next id and returns its reply: the line's
    /// number, its text and its JSON without the `id`. Lines that answer an
    /// earlier command (an older id, or, from a robot that echoes no ids, a
    /// reply of another kind) are logged and passed over.
    pub(super) fn request(
        &mut self,
        command: &Command<'_>,
        name: &str,
        expect: Expect,
    ) -> Result<(u64, String, Value), StdioError> {
        self.next_id += 1;
        let id = self.next_id;
        self.send(&Numbered { command, id }, name)?;
        let waiting = format!("the reply to `{name}`");
        let mut passed_over = 0;
        loop {
            let (line, text) = self.receive(&waiting)?;
            let malformed = |message: String| StdioError::Malformed {
                line,
                waiting: waiting.clone(),
                message,
                quoted: quote(&text),
            };
            let mut value: Value =
                serde_json::from_str(&text).map_err(|e| malformed(format!("it is not JSON: {e}")))?;
            let stale = match value.as_object_mut().and_then(|o| o.remove("id")) {
                Some(echoed) => {
                    let Some(n) = echoed.as_u64() else {
                        return Err(malformed(format!("`id` is {echoed}; it echoes the command's number")));
                    };
                    self.echoes_ids.get_or_insert(line);
                    match n.cmp(&id) {
                        Ordering::Equal => None,
                        Ordering::Less => Some(format!("it answers command {n}, which was answered already")),
                        Ordering::Greater => {
                            return Err(malformed(format!("it answers command {n}, which was not sent (this is {id})")))
                        }
                    }
                }
                None => {
                    if let Some(since) = self.echoes_ids {
                        return Err(malformed(format!(
                            "it has no `id`, which this robot echoes since its line {since}, so it cannot be \
                             matched to a command"
                        )));
                    }
                    let kind = ReplyKind::of(&value);
                    (!expect.fits(kind)).then(|| {
                        format!(
                            "{} cannot answer `{name}`: a late or repeated reply",
                            kind.map_or("?", ReplyKind::name)
                        )
                    })
                }
            };
            let Some(why) = stale else { return Ok((line, text, value)) };
            passed_over += 1;
            if passed_over > MAX_PASSED_OVER {
                // The reply may still come, but nothing says which line it
                // would be: the connection is given up.
                let e = StdioError::Unmatched { line, waiting, limit: MAX_PASSED_OVER, last: why };
                return Err(self.fail(e));
            }
            self.ignored(line, why);
        }
    }

    /// The reply to `execute`/`stop`; `Ok(Err(reason))` when the robot refused.
    pub(super) fn acknowledge(&mut self, command: &Command<'_>, name: &str) -> Result<Result<(), String>, StdioError> {
        let (line, text, value) = self.request(command, name, Expect::Ack)?;
        let ack: Ack = parse(&value).map_err(|message| StdioError::Malformed {
            line,
            waiting: format!("the reply to `{name}`"),
            message: format!("expected {{\"ok\": true}} or {{\"ok\": false, \"error\": \"...\"}}: {message}"),
            quoted: quote(&text),
        })?;
        Ok(if ack.ok { Ok(()) } else { Err(ack.error.unwrap_or_else(|| "no reason given".into())) })
    }

    /// Logs a line passed over, up to [`MAX_IGNORED_NOTES`] a run.
    fn ignored(&mut self, line: u64, why: String) {
        self.ignored_lines += 1;
        let reason = match self.ignored_lines {
            n if n < MAX_IGNORED_NOTES => why,
            MAX_IGNORED_NOTES => format!("{why}; further lines passed over are not logged"),
            _ => return,
        };
        self.pending.push(EventKind::ReplyIgnored { line, reason });
    }
}

/// The start of a line, for an error message.
pub(super) fn quote(text: &str) -> String {
    match text.char_indices().nth(QUOTE) {
        Some((i, _)) => format!("{}...", &text[..i]),
        None => text.to_string(),
    }
}
