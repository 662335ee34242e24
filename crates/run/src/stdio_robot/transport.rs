//! The line transport under the protocol: one command out, one non-blank
//! reply line back, every line numbered, and a connection that is broken
//! for good after the first error that could pair a late reply with the
//! wrong command.

use std::io::{BufRead, Read, Write};

use super::protocol::{parse, Ack, Command};
use super::{StdioError, StdioRobot, MAX_LINE, QUOTE};

impl<R: BufRead, W: Write> StdioRobot<R, W> {
    pub(super) fn fail(&mut self, e: StdioError) -> StdioError {
        if self.broken.is_none() && !matches!(e, StdioError::Malformed { .. } | StdioError::Broken(_)) {
            self.broken = Some(e.to_string());
        }
        e
    }

    pub(super) fn send(&mut self, command: &Command<'_>, name: &str) -> Result<(), StdioError> {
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

    /// Sends `command` and returns the reply line.
    pub(super) fn request(&mut self, command: &Command<'_>, name: &str) -> Result<(u64, String), StdioError> {
        self.send(command, name)?;
        self.receive(&format!("the reply to `{name}`"))
    }

    /// The reply to `execute`/`stop`; `Ok(Err(reason))` when the robot refused.
    pub(super) fn acknowledge(&mut self, command: &Command<'_>, name: &str) -> Result<Result<(), String>, StdioError> {
        let (line, text) = self.request(command, name)?;
        let ack: Ack = parse(&text).map_err(|message| StdioError::Malformed {
            line,
            waiting: format!("the reply to `{name}`"),
            message: format!("expected {{\"ok\": true}} or {{\"ok\": false, \"error\": \"...\"}}: {message}"),
            quoted: quote(&text),
        })?;
        Ok(if ack.ok { Ok(()) } else { Err(ack.error.unwrap_or_else(|| "no reason given".into())) })
    }
}

/// The start of a line, for an error message.
pub(super) fn quote(text: &str) -> String {
    match text.char_indices().nth(QUOTE) {
        Some((i, _)) => format!("{}...", &text[..i]),
        None => text.to_string(),
    }
}
