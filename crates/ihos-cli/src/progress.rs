//! [`Bar`]: the libraries' progress reports as a bar on stderr, drawn only on a terminal and
//! only for work that lasts.

use std::sync::Mutex;

use ihos_core::Progress;

/// A progress bar per piece of work reported (phase 1's cells, the exact renderer's rows).
#[derive(Default)]
pub struct Bar {
    bar: Mutex<Option<indicatif::ProgressBar>>,
}

impl Progress for Bar {
    fn start(&self, what: &'static str, total: u64) {
        let unit = match what {
            "phase 1" => "cells",
            "sweep" => "settings",
            "series" => "steps",
            _ => "rows",
        };
        let bar = indicatif::ProgressBar::new(total).with_message(what);
        let template = format!("{{msg}} [{{bar:30}}] {{pos}}/{{len}} {unit}, {{eta}} left");
        if let Ok(style) = indicatif::ProgressStyle::with_template(&template) {
            bar.set_style(style.progress_chars("=> "));
        }
        if let Ok(mut b) = self.bar.lock() {
            *b = Some(bar);
        }
    }

    fn advance(&self, n: u64) {
        if let Ok(b) = self.bar.lock() {
            if let Some(bar) = b.as_ref() {
                bar.inc(n);
            }
        }
    }

    fn finish(&self) {
        if let Ok(mut b) = self.bar.lock() {
            if let Some(bar) = b.take() {
                bar.finish_and_clear();
            }
        }
    }
}
