//! A progress bar on stderr when it is a terminal (indicatif), silent otherwise.

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::io::IsTerminal;

pub struct Progress {
    bar: Option<ProgressBar>,
    stage: String,
}

impl Progress {
    pub fn new() -> Self {
        let bar = std::io::stderr().is_terminal().then(|| {
            let b = ProgressBar::with_draw_target(Some(1), ProgressDrawTarget::stderr());
            b.set_style(
                ProgressStyle::with_template("{msg:>16} [{bar:40}] {pos}/{len} {elapsed}")
                    .unwrap_or_else(|_| ProgressStyle::default_bar())
                    .progress_chars("=> "),
            );
            b
        });
        Progress {
            bar,
            stage: String::new(),
        }
    }

    pub fn set(&mut self, stage: &str, i: usize, n: usize) {
        if let Some(b) = &self.bar {
            if stage != self.stage {
                self.stage = stage.to_string();
                b.set_message(stage.to_string());
                b.set_length(n as u64);
            }
            b.set_position(i as u64);
        }
    }

    pub fn finish(&self) {
        if let Some(b) = &self.bar {
            b.finish_and_clear();
        }
    }
}
