//! A progress bar on stderr for work that takes long: it appears only once the work has run for
//! a second (a quick diagnosis or campaign prints nothing), and only on a terminal (indicatif
//! hides it when stderr is a file or a pipe). Without the `progress` feature it counts and
//! draws nothing.

use std::time::{Duration, Instant};

/// How long work runs before its bar appears.
pub const PROGRESS_AFTER: Duration = Duration::from_secs(1);

/// Counts steps of a piece of work and draws a bar for it once it has run [`PROGRESS_AFTER`].
#[derive(Debug)]
pub struct Progress {
    start: Instant,
    total: usize,
    done: usize,
    message: &'static str,
    #[cfg(feature = "progress")]
    bar: Option<indicatif::ProgressBar>,
}

impl Progress {
    /// Work of `total` steps, labelled `message` (what a step does, e.g. "candidates fitted").
    pub fn new(total: usize, message: &'static str) -> Progress {
        Progress {
            start: Instant::now(),
            total,
            done: 0,
            message,
            #[cfg(feature = "progress")]
            bar: None,
        }
    }

    /// The work has `more` steps than first said (stages that find their work as they go).
    pub fn add(&mut self, more: usize) {
        self.total += more;
        #[cfg(feature = "progress")]
        if let Some(bar) = &self.bar {
            bar.set_length(self.total as u64);
        }
    }

    /// One step done.
    pub fn step(&mut self) {
        self.done += 1;
        #[cfg(feature = "progress")]
        {
            if self.bar.is_none() && self.start.elapsed() > PROGRESS_AFTER {
                let bar = indicatif::ProgressBar::new(self.total as u64)
                    .with_elapsed(self.start.elapsed());
                if let Ok(style) =
                    indicatif::ProgressStyle::with_template("{msg} {bar:40} {pos}/{len} {elapsed}")
                {
                    bar.set_style(style);
                }
                bar.set_message(self.message);
                self.bar = Some(bar);
            }
            if let Some(bar) = &self.bar {
                bar.set_position(self.done as u64);
            }
        }
    }

    /// Steps done so far, and the steps in all.
    pub fn counts(&self) -> (usize, usize) {
        (self.done, self.total)
    }

    /// The work is done: the bar, if drawn, is cleared.
    pub fn finish(&mut self) {
        #[cfg(feature = "progress")]
        if let Some(bar) = self.bar.take() {
            bar.finish_and_clear();
        }
        let _ = (self.start, self.message);
    }
}

impl Drop for Progress {
    fn drop(&mut self) {
        self.finish();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn steps_are_counted_against_a_total_that_can_grow() {
        let mut p = Progress::new(3, "steps");
        p.step();
        p.add(2);
        p.step();
        assert_eq!(p.counts(), (2, 5));
        p.finish();
        p.finish();
    }
}
