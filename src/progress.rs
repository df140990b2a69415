//! Progress bars for sweeps: on stderr, hidden when stderr is not a terminal, and shown only
//! once a sweep has run for more than a second (short sweeps stay quiet).
//!
//! A caller that is not a terminal (the Python package) installs a [`Hook`] on the thread that
//! runs the config ([`with_hook`]): every bar created on that thread then also reports its
//! label, position and length to it, and the runner reports each analysis as it starts.

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::cell::RefCell;
use std::sync::Arc;
use std::time::{Duration, Instant};

/// A progress callback: `(label, done, total)`; a bar's label is its analysis' name, an
/// analysis starting reports `("analyses[i] (\"name\", type)", i, count)`.
pub type Hook = Arc<dyn Fn(&str, u64, u64) + Send + Sync>;

thread_local! {
    static HOOK: RefCell<Option<Hook>> = const { RefCell::new(None) };
}

/// Runs `f` with `hook` receiving the progress of what `f` runs on this thread.
pub fn with_hook<R>(hook: Hook, f: impl FnOnce() -> R) -> R {
    let previous = HOOK.with(|h| h.replace(Some(hook)));
    let r = f();
    HOOK.with(|h| *h.borrow_mut() = previous);
    r
}

/// Reports `(label, done, total)` to this thread's hook, if any.
pub fn report(label: &str, done: u64, total: u64) {
    HOOK.with(|h| {
        if let Some(hook) = h.borrow().as_ref() {
            hook(label, done, total)
        }
    })
}

/// A progress bar that appears after [`Progress::DELAY`].
pub struct Progress {
    bar: ProgressBar,
    started: Instant,
    shown: bool,
    enabled: bool,
    hook: Option<(Hook, String, u64, u64)>,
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
        let hook = HOOK.with(|h| h.borrow().clone());
        Progress {
            bar,
            started: Instant::now(),
            shown: false,
            enabled,
            hook: hook.map(|h| (h, message.to_string(), 0, len)),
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
        if let Some((hook, label, pos, len)) = &mut self.hook {
            *pos += n;
            hook(label, *pos, *len);
        }
    }

    /// Removes the bar.
    pub fn finish(self) {
        self.bar.finish_and_clear();
    }
}
