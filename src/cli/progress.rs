//! A progress bar on standard error (indicatif), hidden when asked to be quiet.

use agvplan::experiments::pipeline::Progress;
use indicatif::{ProgressBar, ProgressStyle};

/// A progress bar with a template, or a hidden one.
pub struct Bar(ProgressBar);

impl Bar {
    /// A bar drawn with `template` when `shown`, else a hidden one.
    pub fn new(shown: bool, template: &str) -> Self {
        let bar = if shown {
            ProgressBar::new(0)
        } else {
            ProgressBar::hidden()
        };
        if let Ok(style) = ProgressStyle::with_template(template) {
            bar.set_style(style);
        }
        Bar(bar)
    }

    /// Starts counting to `total`.
    pub fn start_with(&self, total: usize) {
        self.0.set_length(total as u64);
    }

    /// Sets the position and the message.
    pub fn set(&self, position: usize, message: String) {
        self.0.set_position(position as u64);
        self.0.set_message(message);
    }

    /// Clears the bar.
    pub fn finish(&self) {
        self.0.finish_and_clear();
    }
}

impl Progress for Bar {
    fn start(&self, total: usize) {
        self.start_with(total);
    }
    fn advance(&self) {
        self.0.inc(1);
    }
}
