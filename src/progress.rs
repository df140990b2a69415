//! Progress bars for sweeps: on stderr, hidden when stderr is not a terminal, and shown only
//! once a sweep has run for more than a second (short sweeps stay quiet).

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::time::{Duration, Instant};

/// A progress bar that appears after [`Progress::DELAY`].
pub struct Progress {
    bar: ProgressBar,
    started: Instant,
    shown: bool,
    enabled: bool,
}

impl Progress {
    /// How long a sweep runs before its bar appears.
    pub const DELAY: Duration = Duration::from_secs(1);

    /// A bar of `len` steps titled `message`; `enabled = false` never draws.
    pub fn new(len: u64, message: &str, enabled: bool) -> Self {
        let bar = ProgressBar::with_draw_target(Some(len), ProgressDrawTarget::hidden());
        if let Ok(style) =
            ProgressStyle::with_template("{msg:>12} [{bar:40}] {pos}/{len} ({elapsed}, eta {eta})")
        {
            bar.set_style(style.progress_chars("=> "));
        }
        bar.set_message(message.to_string());
        Progress {
            bar,
            started: Instant::now(),
            shown: false,
            enabled,
        }
    }

    /// Advances by `n` steps.
    pub fn inc(&mut self, n: u64) {
        if self.enabled && !self.shown && self.started.elapsed() > Self::DELAY {
            // stderr() is hidden automatically when stderr is not a terminal.
            self.bar.set_draw_target(ProgressDrawTarget::stderr());
            self.shown = true;
        }
        self.bar.inc(n);
    }

    /// Removes the bar.
    pub fn finish(self) {
        self.bar.finish_and_clear();
    }
}
