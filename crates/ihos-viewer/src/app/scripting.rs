//! Running a `--script`: its commands applied to the view in order, its waits and
//! screenshots, and what it logs.

use std::path::Path;
use std::time::Duration;

use ihos_core::Projection;

use super::App;
use super::panel::frame_times;
use crate::script::Command;
use crate::worker::{Image, Quality};

impl App {
    /// Writes the window's content to `path` and prints the view's place in it and the
    /// `ihos render` flags that draw the same view (size, isovalues, camera) with the data,
    /// scene and method options of this run.
    pub(super) fn screenshot(&self, path: &Path, image: &Image) -> Result<(), String> {
        ihos_core::write_rgba_png(path, image.width, image.height, &image.pixels)
            .map_err(|e| format!("screenshot {e}"))?;
        let [x, y, w, h] = self.view_rect;
        let c = self.view.orbit.camera();
        let v = |p: [f64; 3]| format!("{},{},{}", p[0], p[1], p[2]);
        let projection = match c.projection {
            Projection::Perspective { fov_y } => format!("--fov {fov_y}"),
            Projection::Orthographic { height } => format!("--ortho {height}"),
        };
        let isos: Vec<String> = self
            .view
            .surfaces
            .iter()
            .map(|s| format!("--iso {}", s.iso))
            .collect();
        println!(
            "screenshot {}: {}x{} window, view at {x},{y} {w}x{h}; the same view: ihos render with this run's data, scene and method options and --size {w}x{h} {} --eye {} --target {} --up {} {projection}",
            path.display(),
            image.width,
            image.height,
            isos.join(" "),
            v(c.eye),
            v(c.target),
            v(c.up),
        );
        Ok(())
    }

    /// The picture on screen in one line: who drew it, its times and counts, how it reached
    /// the window.
    pub(super) fn summary(&self) -> String {
        let Some(s) = &self.shown else {
            return "no picture".into();
        };
        let ms = |d: Duration| d.as_secs_f64() * 1e3;
        let r = &s.report;
        let latency = match self.latency {
            Some((g, l)) if g == s.generation && s.quality == Quality::Interactive => {
                format!(", change to picture {:.0} ms", ms(l))
            }
            _ => String::new(),
        };
        let (quality, samples) = match s.quality {
            Quality::Interactive => ("interactive", format!("{} samples, ", r.phase1.samples)),
            Quality::Exact => ("exact", String::new()),
        };
        format!(
            "{quality} picture in {:.0} ms (phase 1 {:.1} ms, phase 2 {:.1} ms), {samples}{} active cells, {}{latency}",
            ms(s.took),
            ms(r.timings.phase1),
            ms(r.timings.phase2),
            r.active_cells,
            if s.counted {
                "read back and uploaded".to_owned()
            } else {
                // What the GPU backend has read back from the window's device so far.
                let read_backs = self.gfx.as_ref().map_or(0, |g| g.context.read_backs());
                format!("drawn on the window's device ({read_backs} read-backs from it so far)")
            },
        )
    }

    /// Runs the script's commands up to the next one that must wait; returns whether it quits.
    pub(super) fn step_script(&mut self, settled: bool) -> bool {
        let summary = self.summary();
        // A `play N` runs its steps before the next command.
        if self.view.play_left.is_some() {
            return false;
        }
        let Some(s) = &mut self.script else {
            return false;
        };
        while let Some((line, command)) = s.commands.get(s.next) {
            match command {
                Command::Iso(v) => self.view.surfaces[0].iso = *v,
                Command::Orbit(x, y) => self.view.orbit.rotate(*x, *y),
                Command::Zoom(f) => self.view.orbit.zoom(*f),
                Command::Refine(on) => self.view.refine = *on,
                Command::Step(i) => {
                    let n = self.config.series.as_ref().map_or(1, |s| s.steps.len());
                    if *i >= n {
                        // The next frame ends the run with this line (as a failed render does).
                        self.status = super::Status::Failed(format!(
                            "line {line}: step {i}: the data has {n} step{}",
                            if n == 1 { "" } else { "s" }
                        ));
                        return false;
                    }
                    self.view.step = *i;
                }
                Command::Play(n) => {
                    if self.config.series.is_none() {
                        self.status = super::Status::Failed(format!(
                            "line {line}: play: the data has one step"
                        ));
                        return false;
                    }
                    self.view.playing = true;
                    self.view.play_left = Some(*n);
                    self.view.stepped = std::time::Instant::now();
                }
                Command::LoseDevice => {
                    if let Some(gfx) = &self.gfx {
                        gfx.context.device.destroy();
                    }
                }
                Command::LimitGpuMemory(mib) => {
                    if let Some(gfx) = &self.gfx {
                        // The render thread's context is a clone of the window's: it shares
                        // the limit.
                        gfx.context
                            .limit_allocations((mib * 1024.0 * 1024.0) as u64);
                    }
                }
                Command::Wait if settled => {}
                Command::Wait | Command::Screenshot(_) => return false,
                Command::Quit => {
                    eprintln!(
                        "{}:{line}: quit; {}",
                        s.path.display(),
                        ui_numbers(&self.work)
                    );
                    return true;
                }
            }
            match command {
                Command::Wait => eprintln!("{}:{line}: wait: done; {summary}", s.path.display()),
                _ => eprintln!("{}:{line}: {}", s.path.display(), describe(command)),
            }
            s.next += 1;
            // A command that changed the view must be asked for before the next wait.
            if !matches!(command, Command::Wait) {
                return false;
            }
        }
        // The end of the script quits, once its last work is done.
        if settled {
            eprintln!("{}: done; {}", s.path.display(), ui_numbers(&self.work));
        }
        settled
    }
}

/// The window's numbers for a script's log.
fn ui_numbers(work: &[Duration]) -> String {
    format!(
        "the window drew {} frames, {} (its own work: panels, picture, present; renders run apart)",
        work.len(),
        frame_times(work)
    )
}

/// A script command as the log line says it.
fn describe(c: &Command) -> String {
    match c {
        Command::Iso(v) => format!("iso {v}"),
        Command::Orbit(x, y) => format!("orbit {x} {y}"),
        Command::Zoom(f) => format!("zoom {f}"),
        Command::Refine(on) => format!("refine {}", if *on { "on" } else { "off" }),
        Command::Step(i) => format!("step {i}"),
        Command::Play(n) => format!("play {n}"),
        Command::Wait => "wait".into(),
        Command::Screenshot(p) => format!("screenshot {}", p.display()),
        Command::LoseDevice => "lose-device".into(),
        Command::LimitGpuMemory(mib) => format!("limit-gpu-memory {mib}"),
        Command::Quit => "quit".into(),
    }
}
