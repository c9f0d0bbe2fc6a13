//! A run's history as one series of time steps: a `.pvd` collection (ParaView's, MFEM's
//! ParaView data collections), PyFR solutions named by a pattern (`--soln 'run-*.pyfrs'`,
//! or `'run-*.pyfrs'` alone), ordered by their times, or a Gmsh view written at several times
//! (a `.msh`'s `$NodeData` blocks of one name). Listing a series reads only each step's
//! time; a step's data is read when it is loaded ([`Series::load`]).

use std::path::{Path, PathBuf};

use ihos_mesh::Dataset;

use crate::SceneError;
use crate::file::DataSpec;

/// One step: its time and the data of that step alone.
#[derive(Clone, Debug, PartialEq)]
pub struct Step {
    /// The step's time (a `.pvd`'s `timestep`, a PyFR solution's `tcurr`).
    pub time: f64,
    /// Its data: one file (or a collection's step).
    pub spec: DataSpec,
}

/// The steps of a series, in time order.
#[derive(Clone, Debug, PartialEq)]
pub struct Series {
    /// The steps.
    pub steps: Vec<Step>,
}

/// Which steps to draw: `all`, a step's index, or the steps whose times lie in `T0:T1` (either
/// end may be left out).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum TimeSelection {
    /// Every step.
    All,
    /// Step `i` (0-based).
    Index(usize),
    /// The steps with `lo ≤ t ≤ hi`.
    Range(f64, f64),
}

impl std::str::FromStr for TimeSelection {
    type Err = String;

    /// `all`, an index (`3`) or a range of times (`0.1:0.3`, `:0.3`, `0.1:`).
    fn from_str(s: &str) -> Result<Self, String> {
        let bad = || format!("\"{s}\": expected all, a step index, or T0:T1");
        if s == "all" {
            return Ok(TimeSelection::All);
        }
        if let Some((lo, hi)) = s.split_once(':') {
            let end = |t: &str, default: f64| {
                if t.trim().is_empty() {
                    Ok(default)
                } else {
                    t.trim()
                        .parse::<f64>()
                        .ok()
                        .filter(|t| t.is_finite())
                        .ok_or_else(bad)
                }
            };
            let (lo, hi) = (end(lo, f64::NEG_INFINITY)?, end(hi, f64::INFINITY)?);
            return if lo <= hi {
                Ok(TimeSelection::Range(lo, hi))
            } else {
                Err(format!("\"{s}\": the range ends before it starts"))
            };
        }
        s.parse().map(TimeSelection::Index).map_err(|_| bad())
    }
}

/// Whether the last component of `p` is a pattern (`*` or `?`).
pub(crate) fn is_pattern(p: &Path) -> bool {
    p.file_name()
        .and_then(|n| n.to_str())
        .is_some_and(|n| n.contains(['*', '?']))
}

/// Whether `name` matches `pattern` (`*` any run of characters, `?` one character).
fn matches(pattern: &[char], name: &[char]) -> bool {
    match (pattern.split_first(), name.split_first()) {
        (None, None) => true,
        (Some(('*', rest)), _) => {
            matches(rest, name) || (!name.is_empty() && matches(pattern, &name[1..]))
        }
        (Some(('?', rest)), Some((_, tail))) => matches(rest, tail),
        (Some((c, rest)), Some((n, tail))) => c == n && matches(rest, tail),
        _ => false,
    }
}

/// The files of `pattern`'s folder whose names match its last component, sorted by name.
fn glob(pattern: &Path) -> Result<Vec<PathBuf>, SceneError> {
    let dir = pattern
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let want: Vec<char> = pattern
        .file_name()
        .and_then(|n| n.to_str())
        .unwrap_or("")
        .chars()
        .collect();
    let entries = std::fs::read_dir(dir)
        .map_err(|e| SceneError::Data(format!("{}: {e}", pattern.display())))?;
    let mut files: Vec<PathBuf> = entries
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| {
            p.file_name()
                .and_then(|n| n.to_str())
                .is_some_and(|n| matches(&want, &n.chars().collect::<Vec<_>>()))
        })
        .collect();
    files.sort();
    if files.is_empty() {
        return Err(SceneError::Data(format!(
            "{}: no file matches",
            pattern.display()
        )));
    }
    Ok(files)
}

impl Series {
    /// The steps of `spec`'s data: a `.pvd`'s time steps; PyFR solutions named by a pattern
    /// (in [`DataSpec::soln`] beside a `.pyfrm`, or as the file itself), in time order; a
    /// `.msh` view's `$NodeData` blocks; any other data is a series of one step at time 0.
    ///
    /// # Errors
    /// A collection that cannot be read, a pattern that matches nothing, a solution without a
    /// time, two solutions at the same time.
    pub fn open(spec: &DataSpec) -> Result<Series, SceneError> {
        let read = |source| SceneError::Read { source, hint: "" };
        let file = spec.file.as_deref();
        let ext = file
            .and_then(|f| f.extension())
            .and_then(|e| e.to_str())
            .unwrap_or("");
        let pattern = match (&spec.soln, file) {
            (Some(s), _) if is_pattern(s) => Some(s.clone()),
            (None, Some(f)) if is_pattern(f) => Some(f.to_path_buf()),
            _ => None,
        };
        let steps = if let Some(pattern) = pattern {
            let mut timed = Vec::new();
            for soln in glob(&pattern)? {
                timed.push((ihos_mesh::pyfr::time(&soln).map_err(read)?, soln));
            }
            timed.sort_by(|a, b| a.0.total_cmp(&b.0));
            if let Some(w) = timed.windows(2).find(|w| w[0].0 == w[1].0) {
                return Err(SceneError::Data(format!(
                    "{} and {}: two solutions at t = {}",
                    w[0].1.display(),
                    w[1].1.display(),
                    w[0].0
                )));
            }
            let mesh = match spec.soln {
                Some(_) => spec.file.clone(),
                None => Some(ihos_mesh::pyfr::find_mesh(&timed[0].1).map_err(read)?),
            };
            timed
                .into_iter()
                .map(|(time, soln)| Step {
                    time,
                    spec: DataSpec {
                        file: mesh.clone(),
                        soln: Some(soln),
                        step: None,
                        ..spec.clone()
                    },
                })
                .collect()
        } else if ext == "msh" {
            // A Gmsh view written at several times: its $NodeData blocks.
            let opts = ihos_mesh::vtu::ReadOptions {
                field: spec.field.clone(),
                ..ihos_mesh::vtu::ReadOptions::default()
            };
            let path = file.expect("a .msh file");
            ihos_mesh::gmsh::steps(path, &opts)
                .map_err(read)?
                .into_iter()
                .enumerate()
                .map(|(i, time)| Step {
                    time,
                    spec: DataSpec {
                        step: Some(i),
                        ..spec.clone()
                    },
                })
                .collect()
        } else if ext == "pvd" {
            let path = file.expect("a .pvd file");
            ihos_mesh::vtu::collection(path)
                .map_err(read)?
                .into_iter()
                .enumerate()
                .map(|(i, s)| Step {
                    time: s.time,
                    spec: DataSpec {
                        step: Some(i),
                        ..spec.clone()
                    },
                })
                .collect()
        } else {
            vec![Step {
                time: 0.0,
                spec: spec.clone(),
            }]
        };
        Ok(Series { steps })
    }

    /// The indices of the steps `selection` names, in time order.
    ///
    /// # Errors
    /// An index past the last step, a range holding no step (both name the steps there are).
    pub fn select(&self, selection: TimeSelection) -> Result<Vec<usize>, String> {
        let n = self.steps.len();
        let span = || {
            let (first, last) = (self.steps[0].time, self.steps[n - 1].time);
            format!("{n} steps, t = {first} … {last}")
        };
        let chosen: Vec<usize> = match selection {
            TimeSelection::All => (0..n).collect(),
            TimeSelection::Index(i) if i < n => vec![i],
            TimeSelection::Index(i) => return Err(format!("no step {i} ({})", span())),
            TimeSelection::Range(lo, hi) => {
                // Times as solvers write them (0.09999999999999999 for 0.1): a relative slack.
                let slack = |t: f64| 1e-9 * t.abs().max(1.0);
                (0..n)
                    .filter(|&i| {
                        let t = self.steps[i].time;
                        t >= lo - slack(lo) && t <= hi + slack(hi)
                    })
                    .collect()
            }
        };
        if chosen.is_empty() {
            return Err(format!("no step in that time range ({})", span()));
        }
        Ok(chosen)
    }

    /// Each step's time and data, the data read as the iterator reaches it.
    pub fn datasets(&self) -> impl Iterator<Item = (f64, Result<Dataset, SceneError>)> + '_ {
        (0..self.steps.len()).map(|i| (self.steps[i].time, self.load(i)))
    }

    /// Step `i`'s data, read now.
    ///
    /// # Errors
    /// As [`crate::data::load`].
    pub fn load(&self, i: usize) -> Result<Dataset, SceneError> {
        crate::data::load(&self.steps[i].spec)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn selections_parse_and_patterns_match() {
        assert_eq!("all".parse(), Ok(TimeSelection::All));
        assert_eq!("3".parse(), Ok(TimeSelection::Index(3)));
        assert_eq!("0.1:0.3".parse(), Ok(TimeSelection::Range(0.1, 0.3)));
        assert_eq!(
            ":0.3".parse(),
            Ok(TimeSelection::Range(f64::NEG_INFINITY, 0.3))
        );
        assert!(
            "0.3:0.1"
                .parse::<TimeSelection>()
                .unwrap_err()
                .contains("ends before")
        );
        assert!("x".parse::<TimeSelection>().unwrap_err().contains("T0:T1"));
        let m = |p: &str, n: &str| {
            matches(
                &p.chars().collect::<Vec<_>>(),
                &n.chars().collect::<Vec<_>>(),
            )
        };
        assert!(m("run-*.pyfrs", "run-0.10.pyfrs") && m("a?c", "abc") && m("*", ""));
        assert!(!m("run-*.pyfrs", "run-0.10.pyfrm") && !m("a?c", "ac"));
    }
}
