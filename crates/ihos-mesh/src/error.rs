//! Reader errors: one line naming the file, the place and what is wrong.

use std::fmt;

/// Where in a file an error is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Location {
    /// A byte offset.
    Byte(usize),
    /// A 1-based line number.
    Line(usize),
    /// A 0-based cell index.
    Cell(usize),
}

impl fmt::Display for Location {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Location::Byte(b) => write!(f, "byte {b}"),
            Location::Line(l) => write!(f, "line {l}"),
            Location::Cell(c) => write!(f, "cell {c}"),
        }
    }
}

/// An error reading a file.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub struct ReadError {
    /// The file.
    pub path: String,
    /// Where in it, when known.
    pub location: Option<Location>,
    /// What is wrong.
    pub message: String,
    /// The kind of the I/O error, when the file could not be read at all (missing,
    /// unreadable) rather than read and refused.
    pub io: Option<std::io::ErrorKind>,
}

impl fmt::Display for ReadError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.location {
            Some(l) => write!(f, "{}: {l}: {}", self.path, self.message),
            None => write!(f, "{}: {}", self.path, self.message),
        }
    }
}

impl ReadError {
    /// An error at `location` of `path`.
    pub fn new(path: &str, location: Option<Location>, message: impl Into<String>) -> Self {
        Self {
            path: path.to_owned(),
            location,
            message: message.into(),
            io: None,
        }
    }

    /// `path` could not be read: `e` says why.
    pub fn io(path: &str, e: &std::io::Error) -> Self {
        Self {
            io: Some(e.kind()),
            ..Self::new(path, None, e.to_string())
        }
    }
}
