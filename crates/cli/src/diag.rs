//! Turns library errors into miette diagnostics that point into the file.

use crate::files;
use mend_world::{Scenario, WorldError};
use miette::{Diagnostic, NamedSource, SourceSpan};
use std::fmt;
use std::path::Path;

#[derive(Debug, thiserror::Error, Diagnostic)]
#[error("{message}")]
#[diagnostic(code(mend::parse))]
pub struct SourceError {
    message: String,
    #[source_code]
    src: NamedSource<String>,
    #[label("here")]
    span: SourceSpan,
}

/// A parse error shown with the offending line underlined, cut to a
/// readable width (blank lines before it keep miette's line number right);
/// the message also carries `file:line:column` for editors and scripts.
pub fn parse_error(e: &mend_logic::ParseError, bytes: &[u8]) -> miette::Report {
    let text = String::from_utf8_lossy(bytes);
    source_error(&e.file, &text, e.line, e.column, e.offset, e.len, &e.message)
}

/// An error at `len` bytes from `offset` (line `line`, column `column`) of
/// `text`, the file `file` given by path, shown as [`parse_error`] shows
/// a spec's.
pub fn source_error(
    file: &str,
    text: &str,
    line: usize,
    column: usize,
    offset: usize,
    len: usize,
    message: &str,
) -> miette::Report {
    let (src, span) = quoted(file, text.to_string(), line, offset, len);
    miette::Report::new(SourceError { message: format!("{file}:{line}:{column}: {message}"), src, span })
}

/// The source miette shows for `len` bytes at `offset` (on 1-based `line`)
/// of `text`: the whole text when that line is of a readable width, else
/// only the line cut around the span, after blank lines that keep its
/// number.
fn quoted(file: &str, text: String, line: usize, offset: usize, len: usize) -> (NamedSource<String>, SourceSpan) {
    let offset = offset.min(text.len());
    let len = len.min(text.len() - offset);
    let quote = mend_logic::excerpt(&text, offset, len);
    let line_start = text[..offset].rfind('\n').map_or(0, |i| i + 1);
    let line_end = text[offset..].find('\n').map_or(text.len(), |i| offset + i);
    if quote.text.len() == line_end - line_start {
        return (NamedSource::new(file, text), (offset, len).into());
    }
    let before = line.saturating_sub(1);
    (NamedSource::new(file, format!("{}{}", "\n".repeat(before), quote.text)), (before + quote.at, quote.len).into())
}

pub fn format_for(path: &Path, explicit: Option<mend_logic::Format>) -> miette::Result<mend_logic::Format> {
    if let Some(f) = explicit {
        return Ok(f);
    }
    mend_logic::detect_format(path).ok_or_else(|| {
        miette::miette!(
            "cannot tell the format of {} from its extension: expected .slugsin, .structuredslugs or .structuredslugsplus, or pass --format",
            path.display()
        )
    })
}

/// Reads and parses a spec, with diagnostics for every failure.
pub fn load_spec(path: &Path, explicit: Option<mend_logic::Format>) -> miette::Result<mend_logic::Spec> {
    let format = format_for(path, explicit)?;
    let bytes = files::read_bytes(path)?;
    mend_logic::parse_bytes(&path.display().to_string(), &bytes, format).map_err(|e| parse_error(&e, &bytes))
}

#[derive(Debug, thiserror::Error, Diagnostic)]
#[error("{message}")]
#[diagnostic(code(mend::scenario))]
struct ScenarioDiagnostic {
    message: String,
    #[source_code]
    src: NamedSource<String>,
    #[label("{label}")]
    span: SourceSpan,
    label: String,
}

/// A world error, with the offending line shown when the file is readable.
pub fn world_error(e: WorldError) -> miette::Report {
    let (Some(file), Some(line)) = (&e.file, e.line) else {
        return miette::Report::from_err(e);
    };
    let Ok(text) = std::fs::read_to_string(file) else {
        return miette::Report::from_err(e);
    };
    // Only a line the file has: a file changed since it was read, or
    // another file of that name, would show a line the error is not about.
    let Some(start) = line_start(&text, line) else {
        return miette::Report::from_err(e);
    };
    let len = text[start..].lines().next().map_or(0, str::len);
    // Cut to a readable width, as parse errors are (a generated scenario's
    // path skill can be a line of kilobytes).
    let (src, span) = quoted(file, text, line, start, len);
    miette::Report::new(ScenarioDiagnostic {
        message: e.to_string(),
        src,
        span,
        label: e.entry.clone().unwrap_or_else(|| "here".into()),
    })
}

/// Byte offset of 1-based `line` of `text`, if the text has it.
fn line_start(text: &str, line: usize) -> Option<usize> {
    if line == 0 {
        return None;
    }
    let start: usize = text.split_inclusive('\n').take(line - 1).map(str::len).sum();
    let lines = text.split_inclusive('\n').count();
    (line <= lines).then_some(start)
}

/// Loads a scenario (`*.toml`) or an env_repair `files.json`, with the
/// offending line shown on errors.
pub fn load_scenario(path: &Path, base_dir: Option<&Path>) -> miette::Result<Scenario> {
    mend_world::load(path, base_dir).map_err(world_error)
}

/// One message of a cause chain rebuilt by [`without_repeated_causes`].
#[derive(Debug)]
struct Cause {
    message: String,
    source: Option<Box<Cause>>,
}

impl fmt::Display for Cause {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.message)
    }
}

impl std::error::Error for Cause {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        self.source.as_deref().map(|c| c as &(dyn std::error::Error + 'static))
    }
}

impl Diagnostic for Cause {}

/// The report with every cause left out that the message before it already
/// quotes. Library errors say what failed and why in one message (a log
/// line needs both) and also keep the cause as their source, so the chain
/// would print the cause twice. Diagnostics that show a file keep their
/// form.
pub fn without_repeated_causes(report: miette::Report) -> miette::Report {
    if report.source_code().is_some() || report.labels().is_some() || report.help().is_some() {
        return report;
    }
    let mut messages: Vec<String> = Vec::new();
    for e in report.chain() {
        // A message may quote a robot's words: control characters other
        // than line breaks are spelled out (see `mend_run::printable`).
        let message: String =
            e.to_string().split('\n').map(|l| mend_run::printable(l).into_owned()).collect::<Vec<_>>().join("\n");
        if !messages.last().is_some_and(|before| before.contains(&message)) {
            messages.push(message);
        }
    }
    let chain = messages.into_iter().rev().fold(None, |source, message| Some(Box::new(Cause { message, source })));
    match chain {
        Some(top) => miette::Report::new(*top),
        None => report,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Debug, thiserror::Error)]
    #[error("connecting to the robot: {source}")]
    struct Quoting {
        source: std::io::Error,
    }

    fn messages(report: miette::Report) -> Vec<String> {
        without_repeated_causes(report).chain().map(|e| e.to_string()).collect()
    }

    #[test]
    fn a_cause_the_message_quotes_is_shown_once() {
        let io = std::io::Error::new(std::io::ErrorKind::ConnectionRefused, "refused");
        let report = miette::Report::from_err(Quoting { source: io }).wrap_err("--robot tcp:x");
        assert_eq!(messages(report), ["--robot tcp:x", "connecting to the robot: refused"]);
    }

    #[test]
    fn a_robot_s_words_cannot_drive_the_terminal() {
        let report = miette::Report::from_err(std::io::Error::other("refused: \u{1b}[2Jgone\rok"))
            .wrap_err("the robot refused to execute `move1`");
        let m = messages(report);
        assert_eq!(m[1], "refused: \\u{1b}[2Jgone\\rok");
    }

    #[test]
    fn only_lines_a_file_has_are_quoted() {
        assert_eq!(line_start("a\nbb\nc", 1), Some(0));
        assert_eq!(line_start("a\nbb\nc", 3), Some(5));
        assert_eq!(line_start("a\nbb\nc", 4), None);
        assert_eq!(line_start("a\n", 0), None);
        let e = WorldError::new(mend_world::ErrorKind::Invalid, "bad").in_file("Cargo.toml").with_line(100_000);
        assert!(world_error(e).source_code().is_none(), "no line 100000 in Cargo.toml");
    }

    #[test]
    fn a_new_cause_is_kept() {
        let report = miette::Report::from_err(std::io::Error::other("disk full")).wrap_err("writing out.json");
        assert_eq!(messages(report), ["writing out.json", "disk full"]);
    }
}
