//! Progress on a terminal for the steps that can take a while (loading,
//! the uncertainty, the upload): a step that is still running after a
//! second shows a bar (or a spinner, without a total) on stderr, and a line
//! with its time when it ends. Nothing is drawn where stderr is not a
//! terminal (pipes, files, CI), for a step that ends within the second, or
//! where the program did not ask for them (`show_on_terminal`).

use std::io::IsTerminal;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

/// How long a step runs before it shows.
const QUIET: Duration = Duration::from_secs(1);

/// Whether steps show on a terminal: only where the program asked
/// (the command line does); the library alone draws nothing.
static SHOWN: AtomicBool = AtomicBool::new(false);

/// Shows the steps that run long on stderr, where it is a terminal.
pub fn show_on_terminal() {
    SHOWN.store(true, Ordering::Relaxed);
}

pub struct Step {
    bar: ProgressBar,
    what: String,
    started: Instant,
}

impl Step {
    /// Starts `what` (a phrase: "loading x.trk"), of `total` units if known.
    pub fn start(what: &str, total: Option<u64>) -> Step {
        let style = match total {
            Some(_) => ProgressStyle::with_template("{msg} [{bar:30}] {percent:>3}% ({elapsed}, {eta} left)")
                .map(|s| s.progress_chars("#>.")),
            None => ProgressStyle::with_template("{msg} {spinner} ({elapsed})"),
        }
        .unwrap_or_else(|_| ProgressStyle::default_bar());
        let bar = ProgressBar::with_draw_target(total, ProgressDrawTarget::hidden()).with_style(style);
        bar.set_message(what.to_string());
        if SHOWN.load(Ordering::Relaxed) && std::io::stderr().is_terminal() {
            let shown = bar.clone();
            std::thread::spawn(move || {
                std::thread::sleep(QUIET);
                if !shown.is_finished() {
                    shown.set_draw_target(ProgressDrawTarget::stderr());
                    shown.enable_steady_tick(Duration::from_millis(200));
                }
            });
        }
        Step { bar, what: what.to_string(), started: Instant::now() }
    }

    /// `done` units are done.
    pub fn set(&self, done: u64) {
        self.bar.set_position(done);
    }

    /// Ends the step; where it showed, leaves a line with its time.
    pub fn finish(self) {
        let seconds = self.started.elapsed().as_secs_f64();
        self.bar.set_style(ProgressStyle::with_template("{msg}").unwrap_or_else(|_| ProgressStyle::default_bar()));
        self.bar.finish_with_message(format!("{}: {seconds:.1} s", self.what));
    }
}

impl Drop for Step {
    fn drop(&mut self) {
        // A step left unfinished (an error) leaves no bar behind.
        if !self.bar.is_finished() {
            self.bar.finish_and_clear();
        }
    }
}
