//! The side panel (surfaces, method, numbers), the mouse over the view, the keyboard
//! shortcuts and the help overlay that lists them.

use std::time::Duration;

use ihos_core::DepthMode;
use ihos_core::shade::palette_color;
use ihos_scene::Surface;

use super::{App, Status};
use crate::worker::Quality;

/// Degrees of orbit per pixel dragged.
const DEGREES_PER_PIXEL: f64 = 0.4;

impl App {
    /// The side panel; returns whether a slider is being dragged.
    pub(super) fn panel(&mut self, ui: &mut egui::Ui) -> bool {
        let mut moving = false;
        let ds = self.config.data.dataset();
        let [lo, hi] = ds.field_range;
        ui.heading("ihos");
        ui.label(format!("{}: {} cells", ds.source, ds.cells.len()));
        ui.label(format!("field range [{lo:.4}, {hi:.4}]"));
        if let Some(series) = &self.config.series {
            ui.separator();
            ui.strong("Time");
            let (n, before) = (series.steps.len(), self.view.step);
            ui.horizontal(|ui| {
                let play = if self.view.playing { "Pause" } else { "Play" };
                if ui.button(play).on_hover_text("Space").clicked() {
                    self.view.playing = !self.view.playing;
                }
                ui.add(egui::Slider::new(&mut self.view.step, 0..=n - 1).text("step"));
            });
            let step = &series.steps[self.view.step];
            let file = step.spec.soln.as_ref().or(step.spec.file.as_ref());
            ui.label(format!(
                "t = {} (step {} of {n}{})",
                step.time,
                self.view.step + 1,
                file.and_then(|f| f.file_name())
                    .map_or(String::new(), |f| format!(", {}", f.to_string_lossy()))
            ));
            if self.view.step != before {
                self.view.stepped = std::time::Instant::now();
            }
        }
        ui.separator();
        ui.strong("Surfaces");
        let mut remove = None;
        let n = self.view.surfaces.len();
        for (k, s) in self.view.surfaces.iter_mut().enumerate() {
            ui.horizontal(|ui| {
                if let Some(by) = &s.color_by {
                    // Coloured by a second field (the scene's): its name instead of a colour.
                    ui.label(format!("by {}", by.field));
                } else {
                    let base = s.color.unwrap_or_else(|| palette_color(k));
                    let mut rgb = base.map(|c| (c * 255.0).round() as u8);
                    if ui.color_edit_button_srgb(&mut rgb).changed() {
                        s.color = Some(rgb.map(|c| f64::from(c) / 255.0));
                    }
                }
                let r = ui.add(
                    egui::Slider::new(&mut s.iso, lo..=hi)
                        .text(format!("iso {}", k + 1))
                        .max_decimals(6)
                        // An isovalue beyond the nodal range may still cross the polynomials.
                        .clamping(egui::SliderClamping::Never),
                );
                moving |= r.dragged();
                if n > 1
                    && ui
                        .small_button("x")
                        .on_hover_text("remove this surface")
                        .clicked()
                {
                    remove = Some(k);
                }
            });
            let r = ui.add(egui::Slider::new(&mut s.opacity, 0.05..=1.0).text("opacity"));
            moving |= r.dragged();
        }
        if let Some(k) = remove {
            self.view.surfaces.remove(k);
        }
        if n < ihos_core::MAX_SURFACES && ui.button("Add surface").clicked() {
            let iso = lo + (hi - lo) * (n as f64 + 1.0) / (n as f64 + 2.0);
            self.view.surfaces.push(Surface::plain(iso));
        }
        ui.separator();
        ui.strong("Method");
        let worker = self.worker.as_ref().map_or("", |w| w.backend.as_str());
        ui.label(format!("{} on {worker}", method_name(self.config.method)));
        let p = &mut self.view.params;
        ui.add(
            egui::Slider::new(&mut p.n_s, 8..=4096)
                .logarithmic(true)
                .text("n_s seeds"),
        );
        ui.add(egui::Slider::new(&mut p.s_q, 0.25..=4.0).text("s_q quad size"));
        ui.add(egui::Slider::new(&mut p.n_n2, 1..=10).text("n_N2 steps"));
        ui.checkbox(&mut p.ftle, "FTLE quad sizing");
        ui.horizontal(|ui| {
            ui.label("depth");
            ui.radio_value(&mut self.view.depth, DepthMode::Quad, "quad");
            ui.radio_value(&mut self.view.depth, DepthMode::Exact, "exact");
        });
        ui.checkbox(&mut self.view.refine, "refine when idle (exact renderer)");
        ui.horizontal(|ui| {
            if ui.button("Reset view (R)").clicked() {
                self.view.orbit = self.view.home;
            }
            if ui.button("Help (H)").clicked() {
                self.view.help = !self.view.help;
            }
        });
        ui.separator();
        ui.strong("Numbers");
        self.numbers(ui);
        moving
    }

    /// The measured numbers and the status line.
    pub(super) fn numbers(&self, ui: &mut egui::Ui) {
        if let Some(g) = &self.gfx {
            ui.label(format!("adapter: {}", g.context.describe()));
        }
        ui.label(format!(
            "UI {} fps, {}",
            self.frames.len(),
            frame_times(&self.work[self.work.len().saturating_sub(60)..])
        ));
        if let Some(s) = &self.shown {
            let r = &s.report;
            let ms = |d: Duration| d.as_secs_f64() * 1e3;
            ui.label(format!(
                "last picture: {:.0} ms ({:.1} per second)",
                ms(s.took),
                1.0 / s.took.as_secs_f64().max(1e-6)
            ));
            if let Some((_, l)) = self.latency {
                ui.label(format!("last change to picture: {:.0} ms", ms(l)));
            }
            ui.label(format!(
                "phase 1 {:.1} ms, phase 2 {:.1} ms",
                ms(r.timings.phase1),
                ms(r.timings.phase2)
            ));
            let hits = if s.counted {
                format!(", {} pixels hit", r.phase2.hits)
            } else {
                String::new()
            };
            ui.label(format!(
                "{} samples, {} active cells{hits}",
                r.phase1.samples, r.active_cells
            ));
        }
        ui.horizontal(|ui| match &self.status {
            Status::Working { what, fraction } => {
                ui.spinner();
                if *what == "exact reference" {
                    ui.label(format!("refining… {:.0} %", 100.0 * fraction));
                } else {
                    ui.label(format!("{what}… {:.0} %", 100.0 * fraction));
                }
            }
            Status::Failed(m) => {
                ui.colored_label(egui::Color32::LIGHT_RED, m);
            }
            Status::Idle => {
                let words = match self.shown.as_ref().map(|s| s.quality) {
                    Some(Quality::Exact) => "exact",
                    Some(Quality::Interactive) => "interactive (iHOS)",
                    None => "",
                };
                ui.label(words);
            }
        });
    }

    /// Orbit (left drag), pan (right or middle drag, or shift + left), zoom (wheel) over the
    /// view; returns whether the camera moves.
    pub(super) fn mouse(&mut self, ui: &egui::Ui, r: &egui::Response) -> bool {
        let d = r.drag_delta();
        let shift = ui.input(|i| i.modifiers.shift);
        let [_, _, _, h] = self.view_rect;
        let ppp = f64::from(ui.ctx().pixels_per_point());
        let mut moving = false;
        if r.dragged_by(egui::PointerButton::Primary) && !shift {
            self.view.orbit.rotate(
                -f64::from(d.x) * ppp * DEGREES_PER_PIXEL,
                f64::from(d.y) * ppp * DEGREES_PER_PIXEL,
            );
            moving = true;
        } else if r.dragged() {
            let h = f64::from(h.max(1));
            self.view
                .orbit
                .pan(-f64::from(d.x) * ppp / h, f64::from(d.y) * ppp / h);
            moving = true;
        }
        if r.hovered() {
            let scroll = ui.input(|i| i.smooth_scroll_delta.y);
            if scroll != 0.0 {
                self.view.orbit.zoom(1.002f64.powf(f64::from(scroll)));
                moving = true;
            }
        }
        moving
    }

    /// Keyboard shortcuts (when no text field has focus); returns (quit, screenshot).
    pub(super) fn keys(&mut self, ctx: &egui::Context) -> (bool, bool) {
        if ctx.egui_wants_keyboard_input() {
            return (false, false);
        }
        let [lo, hi] = self.config.data.dataset().field_range;
        let step = 0.01 * (hi - lo);
        ctx.input(|i| {
            if i.key_pressed(egui::Key::R) {
                self.view.orbit = self.view.home;
            }
            if i.key_pressed(egui::Key::H) || i.key_pressed(egui::Key::F1) {
                self.view.help = !self.view.help;
            }
            if i.key_pressed(egui::Key::E) {
                self.view.refine = !self.view.refine;
            }
            if let Some(series) = &self.config.series {
                let n = series.steps.len();
                if i.key_pressed(egui::Key::Space) {
                    self.view.playing = !self.view.playing;
                }
                if i.key_pressed(egui::Key::ArrowRight) {
                    self.view.step = (self.view.step + 1) % n;
                }
                if i.key_pressed(egui::Key::ArrowLeft) {
                    self.view.step = (self.view.step + n - 1) % n;
                }
            }
            let s = &mut self.view.surfaces[0];
            if i.key_pressed(egui::Key::ArrowUp) {
                s.iso = (s.iso + step).min(hi);
            }
            if i.key_pressed(egui::Key::ArrowDown) {
                s.iso = (s.iso - step).max(lo);
            }
            (
                i.key_pressed(egui::Key::Escape) || i.key_pressed(egui::Key::Q),
                i.key_pressed(egui::Key::S),
            )
        })
    }
}

/// The median and slowest of frame times, in words.
pub(super) fn frame_times(work: &[Duration]) -> String {
    let mut sorted = work.to_vec();
    sorted.sort();
    match (sorted.get(sorted.len() / 2), sorted.last()) {
        (Some(m), Some(x)) => format!(
            "frame {:.1} ms (slowest {:.1} ms)",
            m.as_secs_f64() * 1e3,
            x.as_secs_f64() * 1e3
        ),
        _ => "no frame yet".into(),
    }
}

/// The method's name in the panel.
pub(super) fn method_name(m: ihos_core::Method) -> &'static str {
    match m {
        ihos_core::Method::Ihos => "iHOS",
        ihos_core::Method::Exact => "exact ray casting",
        ihos_core::Method::Certified => "certified iHOS",
        ihos_core::Method::Linear => "linearised baseline",
    }
}

/// The controls, as the help overlay lists them.
pub const CONTROLS: [(&str, &str); 12] = [
    ("left drag", "orbit"),
    ("right or middle drag, shift + left drag", "pan"),
    ("wheel", "zoom"),
    ("R", "reset the view"),
    ("↑ / ↓", "first isovalue ± 1 % of the range"),
    ("E", "refinement by the exact renderer when idle, on / off"),
    ("Space", "a series: play / pause"),
    ("← / →", "a series: the previous / next step"),
    ("S", "screenshot (ihos-view-N.png)"),
    ("H or F1", "this help"),
    ("Esc or Q", "quit"),
    (
        "side panel",
        "isovalues, colours, opacity, method parameters",
    ),
];

/// The help overlay.
pub(super) fn help(ctx: &egui::Context, open: &mut bool) {
    egui::Window::new("Controls")
        .open(open)
        .collapsible(false)
        .resizable(false)
        .show(ctx, |ui| {
            egui::Grid::new("controls").striped(true).show(ui, |ui| {
                for (key, what) in CONTROLS {
                    ui.strong(key);
                    ui.label(what);
                    ui.end_row();
                }
            });
        });
}
