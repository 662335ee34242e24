//! Errors of the abstraction: every one names the file, the line and the
//! entry it is about whenever those are known, so a person can fix a
//! scenario without guessing.

use std::fmt;

/// Where a piece of the scenario was written: the file, the 1-based line and
/// the entry (a dotted path such as `skills.move1`).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SourceRef {
    /// The file, as given to the loader.
    pub file: String,
    /// 1-based line.
    pub line: usize,
    /// The entry, a dotted path such as `skills.move1`.
    pub entry: String,
}

impl SourceRef {
    /// The place `entry` at `line` of `file`.
    pub fn new(file: impl Into<String>, line: usize, entry: impl Into<String>) -> Self {
        SourceRef { file: file.into(), line, entry: entry.into() }
    }
}

/// What went wrong, for programs that react to the class of an error.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ErrorKind {
    /// A file cannot be read.
    Io,
    /// TOML or JSON that does not parse, or does not have the expected shape.
    Syntax,
    /// A region (or location) that is not declared.
    UnknownRegion,
    /// An object that is not declared.
    UnknownObject,
    /// A user input, skill or proposition that is not declared.
    UnknownName,
    /// A name declared twice, or clashing with a generated proposition.
    Duplicate,
    /// A move skill between regions that do not touch.
    NotAdjacent,
    /// An object placed in two locations at once (or none where one is needed).
    TwoPlaces,
    /// A region of the wrong type for its use (e.g. a table in a move path).
    WrongType,
    /// A formula of the task that does not parse or uses a variable where
    /// its section forbids it.
    Formula,
    /// Anything else that makes the scenario inconsistent.
    Invalid,
}

/// An error in a scenario, an env_repair input folder or the spec generated
/// from them.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct WorldError {
    /// The class of the error.
    pub kind: ErrorKind,
    /// The file it is in, when known.
    pub file: Option<String>,
    /// The 1-based line, when known.
    pub line: Option<usize>,
    /// The entry it is about, when known.
    pub entry: Option<String>,
    /// What is wrong.
    pub message: String,
}

impl WorldError {
    /// An error with no place yet (see [`WorldError::in_file`] and the others).
    pub fn new(kind: ErrorKind, message: impl Into<String>) -> Self {
        WorldError { kind, file: None, line: None, entry: None, message: message.into() }
    }

    /// An error at a written piece of the scenario.
    pub fn at(kind: ErrorKind, src: &SourceRef, message: impl Into<String>) -> Self {
        WorldError {
            kind,
            file: Some(src.file.clone()),
            line: Some(src.line),
            entry: Some(src.entry.clone()),
            message: message.into(),
        }
    }

    /// At a source if there is one (model values built by programs have none).
    pub fn maybe_at(kind: ErrorKind, src: Option<&SourceRef>, message: impl Into<String>) -> Self {
        match src {
            Some(s) => Self::at(kind, s, message),
            None => Self::new(kind, message),
        }
    }

    /// The same error, in `file`.
    pub fn in_file(mut self, file: impl Into<String>) -> Self {
        self.file = Some(file.into());
        self
    }

    /// The same error, at `line`.
    pub fn with_line(mut self, line: usize) -> Self {
        self.line = Some(line);
        self
    }

    /// The same error, about `entry`.
    pub fn with_entry(mut self, entry: impl Into<String>) -> Self {
        self.entry = Some(entry.into());
        self
    }
}

impl fmt::Display for WorldError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match (&self.file, self.line) {
            (Some(file), Some(line)) => write!(f, "{file}:{line}: ")?,
            (Some(file), None) => write!(f, "{file}: ")?,
            (None, Some(line)) => write!(f, "line {line}: ")?,
            (None, None) => {}
        }
        if let Some(entry) = &self.entry {
            write!(f, "{entry}: ")?;
        }
        f.write_str(&self.message)
    }
}

impl std::error::Error for WorldError {}

/// 1-based line of a byte offset.
pub(crate) fn line_of(text: &str, offset: usize) -> usize {
    let end = offset.min(text.len());
    text.as_bytes()[..end].iter().filter(|b| **b == b'\n').count() + 1
}

/// The user's text `s` as a message quotes it: whole when it is of a
/// readable width, else cut around the `len` bytes at byte `at` (a
/// generated path or a formula can be a line of kilobytes, and messages
/// also go to logs).
pub(crate) fn quoted(s: &str, at: usize, len: usize) -> String {
    mend_logic::excerpt(s, at, len).text
}

/// "a, b and c" for lists of names in messages.
pub(crate) fn names_list<S: AsRef<str>>(names: &[S]) -> String {
    if names.is_empty() {
        return "none".into();
    }
    names.iter().map(|s| s.as_ref()).collect::<Vec<_>>().join(", ")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn display_names_file_line_and_entry() {
        let e = WorldError::at(ErrorKind::UnknownRegion, &SourceRef::new("f.toml", 7, "skills.move1"), "no region x9");
        assert_eq!(e.to_string(), "f.toml:7: skills.move1: no region x9");
        assert_eq!(WorldError::new(ErrorKind::Invalid, "bad").to_string(), "bad");
    }

    #[test]
    fn line_of_counts_newlines_before_the_offset() {
        assert_eq!(line_of("a\nb\nc", 0), 1);
        assert_eq!(line_of("a\nb\nc", 2), 2);
        assert_eq!(line_of("a\nb\nc", 100), 3);
    }
}
