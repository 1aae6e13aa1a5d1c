//! Progress bars for long runs (indicatif), hidden when not wanted.

use indicatif::{ProgressBar, ProgressStyle};

/// Resolution of a progress bar driven by a continuous quantity (time, parameter).
const TICKS: u64 = 1000;

/// A progress bar over a continuous range [start, end].
#[derive(Debug)]
pub struct RangeProgress {
    bar: ProgressBar,
    start: f64,
    span: f64,
}

impl RangeProgress {
    /// A bar labelled `label` (shown only when `visible`).
    pub fn new(visible: bool, label: &str, start: f64, end: f64) -> Self {
        let bar = if visible {
            ProgressBar::new(TICKS)
        } else {
            ProgressBar::hidden()
        };
        bar.set_style(
            ProgressStyle::with_template(
                "{prefix:>16} [{bar:40}] {percent:>3}% {msg} ({elapsed}, eta {eta})",
            )
            .unwrap_or_else(|_| ProgressStyle::default_bar())
            .progress_chars("=> "),
        );
        bar.set_prefix(label.to_string());
        Self {
            bar,
            start,
            span: end - start,
        }
    }

    /// Moves the bar to `value`, with a short message such as `t = 12.3`.
    pub fn update(&self, value: f64, message: impl FnOnce() -> String) {
        let fraction = ((value - self.start) / self.span).clamp(0.0, 1.0);
        self.bar.set_position((fraction * TICKS as f64) as u64);
        self.bar.set_message(message());
    }

    /// Removes the bar, leaving a final line.
    pub fn finish(&self, message: &str) {
        self.bar.finish_with_message(message.to_string());
    }
}

/// A counter of finished pieces whose total is not known in advance (the branches of an
/// atlas): a spinner with the count.
#[derive(Debug)]
pub struct CountProgress {
    bar: ProgressBar,
}

impl CountProgress {
    /// A counter labelled `label` (shown only when `visible`).
    pub fn new(visible: bool, label: &str) -> Self {
        let bar = if visible {
            ProgressBar::new_spinner()
        } else {
            ProgressBar::hidden()
        };
        bar.set_style(
            ProgressStyle::with_template("{prefix:>16} {spinner} {pos} {msg} ({elapsed})")
                .unwrap_or_else(|_| ProgressStyle::default_spinner()),
        );
        bar.set_prefix(label.to_string());
        Self { bar }
    }

    /// Sets the count to `count`, with a short message such as `branches, last 3-1`.
    pub fn update(&self, count: usize, message: impl FnOnce() -> String) {
        self.bar.set_position(count as u64);
        self.bar.set_message(message());
    }

    /// Removes the spinner, leaving a final line.
    pub fn finish(&self, message: &str) {
        self.bar.finish_with_message(message.to_string());
    }
}
