//! The progress bar of long runs: a [`steerfeel::Progress`] drawn with indicatif on stderr, only
//! when stderr is a terminal and `--quiet` is not given.

use std::io::IsTerminal as _;

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

/// Options that apply to every subcommand.
#[derive(Debug, Clone, Copy, Default, clap::Args)]
pub struct GlobalOptions {
    /// Never draw a progress bar (it is drawn only when stderr is a terminal anyway).
    #[arg(long, short = 'q', global = true)]
    pub quiet: bool,
}

/// A progress bar over the family members, with the refinement as its message.
pub struct Bar {
    bar: Option<ProgressBar>,
}

/// An indicatif bar on stderr with `template`, or none under `--quiet` or off a terminal.
fn terminal_bar(options: GlobalOptions, template: &str) -> Option<ProgressBar> {
    let show = !options.quiet && std::io::stderr().is_terminal();
    show.then(|| {
        let style = ProgressStyle::with_template(template)
            .unwrap_or_else(|_| ProgressStyle::default_bar())
            .progress_chars("=> ");
        ProgressBar::with_draw_target(Some(0), ProgressDrawTarget::stderr()).with_style(style)
    })
}

impl Bar {
    /// A bar on stderr, or a silent one under `--quiet` or when stderr is not a terminal.
    pub fn new(options: GlobalOptions) -> Self {
        Self {
            bar: terminal_bar(
                options,
                "{spinner} HWA family {pos}/{len} [{bar:20}] {elapsed} {wide_msg}",
            ),
        }
    }

    /// Removes the bar from the terminal.
    pub fn finish(&self) {
        if let Some(b) = &self.bar {
            b.finish_and_clear();
        }
    }
}

impl steerfeel::Progress for Bar {
    fn member_done(&self, done: usize, total: usize) {
        if let Some(b) = &self.bar {
            b.set_length(total as u64);
            b.set_position(done as u64);
            if done == total {
                b.set_message("refining the best amplitude");
            }
        }
    }

    fn refinement_evaluated(&self, amplitude: f64, error_pct: f64) {
        if let Some(b) = &self.bar {
            b.set_message(format!("refine: A {amplitude:.5} N m, {error_pct:.3} %"));
            b.tick();
        }
    }
}

impl Drop for Bar {
    fn drop(&mut self) {
        self.finish();
    }
}

/// A progress bar over the cost evaluations of a fit, with the current and best cost.
pub struct FitBar {
    bar: Option<ProgressBar>,
}

impl FitBar {
    /// A bar on stderr, or a silent one under `--quiet` or when stderr is not a terminal.
    pub fn new(options: GlobalOptions) -> Self {
        Self {
            bar: terminal_bar(options, "fit {pos}/{len} [{bar:20}] {elapsed} {wide_msg}"),
        }
    }
}

impl steerfeel::CalibrationProgress for FitBar {
    fn evaluated(&self, n: usize, max: usize, cost: f64, best: f64) {
        if let Some(b) = &self.bar {
            b.set_length(max as u64);
            b.set_position(n as u64);
            b.set_message(format!("cost {cost:.4e}, best {best:.4e}"));
        }
    }
}

impl Drop for FitBar {
    fn drop(&mut self) {
        if let Some(b) = &self.bar {
            b.finish_and_clear();
        }
    }
}

/// A progress bar over the points of a scaling study.
pub struct StudyBar {
    bar: Option<ProgressBar>,
}

impl StudyBar {
    /// A bar on stderr, or a silent one under `--quiet` or when stderr is not a terminal.
    pub fn new(options: GlobalOptions) -> Self {
        Self {
            bar: terminal_bar(
                options,
                "{spinner} scaling points {pos}/{len} [{bar:20}] {elapsed}, about {eta} left",
            ),
        }
    }

    /// Removes the bar from the terminal.
    pub fn finish(&self) {
        if let Some(b) = &self.bar {
            b.finish_and_clear();
        }
    }
}

impl steerfeel::scaling::StudyProgress for StudyBar {
    fn point_done(&self, done: usize, total: usize) {
        if let Some(b) = &self.bar {
            b.set_length(total as u64);
            b.set_position(done as u64);
        }
    }
}

impl Drop for StudyBar {
    fn drop(&mut self) {
        self.finish();
    }
}
