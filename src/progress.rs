//! Progress on stderr: an indicatif bar as the libraries' [`tether_api::Observer`], which also
//! tells a long computation that SIGINT/SIGTERM arrived.

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

/// A progress bar on stderr with a template (see indicatif); drawing errors are ignored.
pub fn bar(template: &str) -> ProgressBar {
    let bar = ProgressBar::with_draw_target(None, ProgressDrawTarget::stderr());
    if let Ok(style) = ProgressStyle::with_template(template) {
        bar.set_style(style);
    }
    bar
}

/// An indicatif bar as an observer: position/length, the last line and the signal flag.
pub struct Bar(pub ProgressBar);

impl tether_api::Observer for Bar {
    fn progress(&self, done: u64, total: u64) {
        self.0.set_length(total);
        self.0.set_position(done);
    }

    fn message(&self, text: &str) {
        self.0.set_message(text.to_string());
    }

    fn cancelled(&self) -> bool {
        crate::output::cancelled()
    }
}

impl Drop for Bar {
    fn drop(&mut self) {
        self.0.finish_and_clear();
    }
}
