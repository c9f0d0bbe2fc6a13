//! The text readers' line cursor (MFEM's files, Gmsh's `.msh`): blank lines (and comments,
//! where a format has them) dropped, each line kept with its 1-based number for messages.

use crate::error::{Location, ReadError};

/// The lines of a text file still to read.
pub(crate) struct Lines<'a> {
    /// The file's name in messages.
    pub name: &'a str,
    /// `(line number, trimmed text)`, blank lines left out.
    pub lines: Vec<(usize, &'a str)>,
    /// The next line's index in `lines`.
    pub pos: usize,
}

impl<'a> Lines<'a> {
    /// The lines of `text`, each cut at `comment` where the format has comments.
    pub fn new(name: &'a str, text: &'a str, comment: Option<char>) -> Self {
        let lines = text
            .lines()
            .enumerate()
            .map(|(i, l)| {
                let l = match comment {
                    Some(c) => l.split(c).next().unwrap_or(""),
                    None => l,
                };
                (i + 1, l.trim())
            })
            .filter(|(_, l)| !l.is_empty())
            .collect();
        Self {
            name,
            lines,
            pos: 0,
        }
    }

    /// The number of the next line (of the last, at the end).
    pub fn line_no(&self) -> usize {
        self.lines
            .get(self.pos)
            .or(self.lines.last())
            .map_or(1, |l| l.0)
    }

    /// An error at the next line.
    pub fn err(&self, m: impl Into<String>) -> ReadError {
        ReadError::new(self.name, Some(Location::Line(self.line_no())), m)
    }

    /// The next line, not taken.
    pub fn peek(&self) -> Option<&'a str> {
        self.lines.get(self.pos).map(|l| l.1)
    }

    /// The next line, taken; an error naming `what` at the end of the file.
    pub fn next(&mut self, what: &str) -> Result<&'a str, ReadError> {
        let l = self
            .peek()
            .ok_or_else(|| self.err(format!("the file ends before {what}")))?;
        self.pos += 1;
        Ok(l)
    }
}
