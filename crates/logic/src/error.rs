//! Errors of the parsers: always a position (file, 1-based line and column,
//! byte offset for diagnostics) and what was expected.

use std::path::PathBuf;

#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{file}:{line}:{column}: {message}")]
/// A spec that does not parse: where (file, line, column, byte span) and what
/// was expected instead.
pub struct ParseError {
    /// The file name as given (or `<input>` for in-memory text).
    pub file: String,
    /// 1-based line.
    pub line: usize,
    /// 1-based column, in characters.
    pub column: usize,
    /// Byte offset of the error in the text, for pointing at it.
    pub offset: usize,
    /// Length in bytes of the offending piece (at least 1 for display).
    pub len: usize,
    /// What is wrong and what was expected.
    pub message: String,
}

#[derive(Debug, thiserror::Error)]
/// Reading a spec file failed.
pub enum ReadError {
    #[error("cannot read {path}: {source}")]
    /// The file could not be read.
    Io {
        /// The file.
        path: PathBuf,
        #[source]
        /// Why it could not be read.
        source: std::io::Error,
    },
    #[error(transparent)]
    /// The file was read but does not parse.
    Parse(#[from] ParseError),
}

/// Maps a byte offset to a 1-based (line, column in characters).
pub fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let offset = offset.min(text.len());
    let before = &text[..floor_char_boundary(text, offset)];
    let line = before.matches('\n').count() + 1;
    let line_start = before.rfind('\n').map_or(0, |i| i + 1);
    let column = before[line_start..].chars().count() + 1;
    (line, column)
}

fn floor_char_boundary(s: &str, mut i: usize) -> usize {
    while i > 0 && !s.is_char_boundary(i) {
        i -= 1;
    }
    i
}

/// Decodes bytes as UTF-8, or says where the first invalid byte is.
pub fn decode_utf8(file: &str, bytes: &[u8]) -> Result<String, ParseError> {
    match std::str::from_utf8(bytes) {
        Ok(s) => Ok(s.to_string()),
        Err(e) => {
            let good = e.valid_up_to();
            // Everything before `good` is valid, so it can be used to place the error.
            let prefix = std::str::from_utf8(&bytes[..good]).unwrap_or_default();
            let (line, column) = line_col(prefix, good);
            Err(ParseError {
                file: file.to_string(),
                line,
                column,
                offset: good,
                len: 1,
                message: format!("invalid UTF-8 (byte 0x{:02x}): expected a text file in UTF-8", bytes[good]),
            })
        }
    }
}

/// Most characters of a line an error quotes: a generated spec can have
/// lines of megabytes, and a quote is for reading.
pub const QUOTE_WIDTH: usize = 120;

/// A piece of one line quoted in an error: at most [`QUOTE_WIDTH`]
/// characters around the offending part, with `…` where the line was cut.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Excerpt {
    /// The quoted text.
    pub text: String,
    /// Byte offset of the offending part in `text`.
    pub at: usize,
    /// Its length in bytes (at least 1 when `text` is not empty).
    pub len: usize,
}

/// The line of `text` holding byte `offset`, cut around the `len` bytes
/// from there (see [`Excerpt`]).
pub fn excerpt(text: &str, offset: usize, len: usize) -> Excerpt {
    let offset = floor_char_boundary(text, offset.min(text.len()));
    let start = text[..offset].rfind('\n').map_or(0, |i| i + 1);
    let end = text[offset..].find('\n').map_or(text.len(), |i| offset + i);
    let line = &text[start..end];
    let at = offset - start;
    let len = len.min(line.len() - at);
    if line.chars().count() <= QUOTE_WIDTH {
        return Excerpt { text: line.to_string(), at, len };
    }
    // The offending part, shortened if need be, with context on both sides.
    let shown = floor_char_boundary(&line[at..], len.min(QUOTE_WIDTH / 2));
    let context = (QUOTE_WIDTH - line[at..at + shown].chars().count()) / 2;
    let from = line[..at].char_indices().rev().nth(context.saturating_sub(1)).map_or(0, |(i, _)| i);
    let to = line[at + shown..].char_indices().nth(context).map_or(line.len(), |(i, _)| at + shown + i);
    let (lead, trail) = (if from > 0 { "…" } else { "" }, if to < line.len() { "…" } else { "" });
    Excerpt { text: format!("{lead}{}{trail}", &line[from..to]), at: lead.len() + at - from, len: shown }
}

impl ParseError {
    /// The offending piece of `text` (the text this error is about).
    pub fn excerpt(&self, text: &str) -> Excerpt {
        excerpt(text, self.offset, self.len)
    }
}
