//! `--script FILE`: one command a line, run in order by the viewer as if a user did it, for
//! tests and demos. Blank lines and `#` comments are skipped; a bad line is one error naming
//! the file and the line, before the window opens.
//!
//! | command | effect |
//! |---|---|
//! | `iso V` | the first surface's isovalue |
//! | `orbit DEG_X DEG_Y` | turn the camera about the up direction, then up |
//! | `zoom F` | move `F` times closer (`F` > 1 zooms in) |
//! | `refine on\|off` | refinement by the exact renderer when idle |
//! | `step I` | a series' step `I` (0-based) |
//! | `play N` | plays a series for `N` steps (as the Play button does), then pauses |
//! | `wait` | until the work for the current state is done (phase 1, the frame, and the refinement when on) |
//! | `screenshot PNG` | waits as `wait`, then writes the window's content |
//! | `lose-device` | destroys the window's GPU device, as a driver reset would: the viewer goes on with a new device and the CPU backend (for testing that fallback) |
//! | `limit-gpu-memory MIB` | makes the GPU backend's steps that allocate more than `MIB` MiB fail as on a device out of memory: the viewer goes on with the CPU backend (for testing that fallback) |
//! | `quit` | closes the viewer (also after the last line) |

use std::path::{Path, PathBuf};

/// One script command.
#[derive(Clone, Debug, PartialEq)]
pub enum Command {
    /// Set the first surface's isovalue.
    Iso(f64),
    /// Orbit by (degrees about up, degrees up).
    Orbit(f64, f64),
    /// Zoom by a factor.
    Zoom(f64),
    /// Refinement when idle on or off.
    Refine(bool),
    /// Show a series' step.
    Step(usize),
    /// Play a series for this many steps.
    Play(usize),
    /// Wait until the work for the current state is done.
    Wait,
    /// Wait, then write the window's content to this PNG.
    Screenshot(PathBuf),
    /// Destroy the window's GPU device.
    LoseDevice,
    /// Refuse the GPU backend's allocations of more than this many MiB.
    LimitGpuMemory(f64),
    /// Close the viewer.
    Quit,
}

/// A parsed script: the commands with their line numbers.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Script {
    /// `(line, command)` in order.
    pub commands: Vec<(usize, Command)>,
}

impl Script {
    /// Reads and parses `path`; relative screenshot paths stay relative to the working
    /// directory (as a shell user expects).
    ///
    /// # Errors
    /// `FILE: …` when it cannot be read, `FILE:LINE: …` for a bad line.
    pub fn read(path: &Path) -> Result<Self, String> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| format!("{}: cannot read the script: {e}", path.display()))?;
        Self::parse(&text).map_err(|(line, e)| format!("{}:{line}: {e}", path.display()))
    }

    /// Parses a script's text.
    ///
    /// # Errors
    /// The first bad line's number and what is wrong with it.
    pub fn parse(text: &str) -> Result<Self, (usize, String)> {
        let mut commands = Vec::new();
        for (k, raw) in text.lines().enumerate() {
            let line = raw.split('#').next().unwrap_or("").trim();
            if line.is_empty() {
                continue;
            }
            commands.push((k + 1, command(line).map_err(|e| (k + 1, e))?));
        }
        Ok(Self { commands })
    }
}

/// One line's command.
fn command(line: &str) -> Result<Command, String> {
    let mut words = line.split_whitespace();
    let name = words.next().unwrap_or("");
    let args: Vec<&str> = words.collect();
    let number = |s: &str| -> Result<f64, String> {
        s.parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
            .ok_or_else(|| format!("{name}: \"{s}\" is not a finite number"))
    };
    let count = |n: usize, usage: &str| -> Result<(), String> {
        if args.len() == n {
            Ok(())
        } else {
            Err(format!("expected `{usage}`"))
        }
    };
    Ok(match name {
        "iso" => {
            count(1, "iso V")?;
            Command::Iso(number(args[0])?)
        }
        "orbit" => {
            count(2, "orbit DEG_X DEG_Y")?;
            Command::Orbit(number(args[0])?, number(args[1])?)
        }
        "zoom" => {
            count(1, "zoom F")?;
            let f = number(args[0])?;
            if f <= 0.0 {
                return Err(format!("zoom {f}: expected a positive factor"));
            }
            Command::Zoom(f)
        }
        "refine" => {
            count(1, "refine on|off")?;
            match args[0] {
                "on" => Command::Refine(true),
                "off" => Command::Refine(false),
                other => return Err(format!("refine {other}: expected on or off")),
            }
        }
        "step" => {
            count(1, "step I")?;
            Command::Step(
                args[0]
                    .parse()
                    .map_err(|_| format!("step: \"{}\" is not a step index", args[0]))?,
            )
        }
        "play" => {
            count(1, "play N")?;
            Command::Play(
                args[0]
                    .parse()
                    .ok()
                    .filter(|&n| n > 0)
                    .ok_or_else(|| format!("play: \"{}\" is not a positive step count", args[0]))?,
            )
        }
        "wait" => {
            count(0, "wait")?;
            Command::Wait
        }
        "screenshot" => {
            count(1, "screenshot PNG")?;
            Command::Screenshot(PathBuf::from(args[0]))
        }
        "lose-device" => {
            count(0, "lose-device")?;
            Command::LoseDevice
        }
        "limit-gpu-memory" => {
            count(1, "limit-gpu-memory MIB")?;
            let mib = number(args[0])?;
            if mib < 0.0 {
                return Err(format!("limit-gpu-memory {mib}: expected MiB ≥ 0"));
            }
            Command::LimitGpuMemory(mib)
        }
        "quit" => {
            count(0, "quit")?;
            Command::Quit
        }
        other => {
            return Err(format!(
                "unknown command \"{other}\" (iso, orbit, zoom, refine, step, play, wait, screenshot, lose-device, limit-gpu-memory, quit)"
            ));
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scripts_parse_with_comments_and_line_numbers() {
        let s = Script::parse(
            "# a demo\niso 0.25\n\norbit 30 -10  # turn\nzoom 1.5\nrefine off\nwait\nscreenshot a.png\nstep 2\nlimit-gpu-memory 0.5\nquit\n",
        )
        .unwrap();
        assert_eq!(
            s.commands,
            vec![
                (2, Command::Iso(0.25)),
                (4, Command::Orbit(30.0, -10.0)),
                (5, Command::Zoom(1.5)),
                (6, Command::Refine(false)),
                (7, Command::Wait),
                (8, Command::Screenshot("a.png".into())),
                (9, Command::Step(2)),
                (10, Command::LimitGpuMemory(0.5)),
                (11, Command::Quit),
            ]
        );
    }

    #[test]
    fn bad_lines_are_named() {
        let cases = [
            ("iso\n", 1, "expected `iso V`"),
            ("wait\niso nan\n", 2, "not a finite number"),
            ("zoom -2\n", 1, "positive factor"),
            ("orbit 1\n", 1, "expected `orbit DEG_X DEG_Y`"),
            ("refine maybe\n", 1, "expected on or off"),
            ("step -1\n", 1, "not a step index"),
            ("play 0\n", 1, "not a positive step count"),
            ("limit-gpu-memory -1\n", 1, "expected MiB ≥ 0"),
            ("\n\nspin 3\n", 3, "unknown command \"spin\""),
        ];
        for (text, line, message) in cases {
            let (l, e) = Script::parse(text).unwrap_err();
            assert_eq!(l, line, "{text:?}");
            assert!(e.contains(message), "{text:?}: {e}");
        }
        let e = Script::read(Path::new("/nonexistent/demo.txt")).unwrap_err();
        assert!(e.starts_with("/nonexistent/demo.txt: cannot read"), "{e}");
    }
}
