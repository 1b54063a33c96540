//! Output helpers: the output transaction every command writes through ([`OutputPlan`] before
//! any work, [`Transaction`] during and after it; its promise is in [`transaction`]), standard
//! output, CSV building and number formatting.

mod cleanup;
mod transaction;

use std::io::Write as _;

use anyhow::Result;

pub use cleanup::{discard, finish, remove_unfinished_and_exit};
pub use transaction::{OutputPlan, OwnFiles, Transaction};

/// Standard output was closed by its reader (`steerfeel paper --json | head`): not an error;
/// the command ends quietly with exit code 0, as a pipeline expects.
#[derive(Debug)]
pub struct StdoutClosed;

impl std::error::Error for StdoutClosed {}

impl std::fmt::Display for StdoutClosed {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("standard output was closed")
    }
}

/// Writes to standard output, flushed; a closed pipe is [`StdoutClosed`], never a panic (which
/// `print!` would be); any other failure (a full disk: `> /dev/full`) is a [`WriteFailed`]
/// (exit code 3). Commands print after their [`Transaction::commit`], so the files of `--out`
/// are complete whatever becomes of standard output.
pub fn write_stdout(args: std::fmt::Arguments<'_>) -> Result<()> {
    let mut out = std::io::stdout().lock();
    out.write_fmt(args).and_then(|()| out.flush()).map_err(|e| {
        if e.kind() == std::io::ErrorKind::BrokenPipe {
            anyhow::Error::new(StdoutClosed)
        } else {
            anyhow::Error::new(WriteFailed(format!("standard output: cannot write: {e}")))
        }
    })
}

/// `print!` through [`write_stdout`]: `out!(...)?`.
macro_rules! out {
    ($($arg:tt)*) => {
        $crate::output::write_stdout(format_args!($($arg)*))
    };
}
pub(crate) use out;

/// An output that could not be written after the run (exit code 3): the disk filled, the folder
/// went away. Paths that cannot be written at all are refused before the run (exit code 2).
#[derive(Debug)]
pub struct WriteFailed(pub String);

impl std::error::Error for WriteFailed {}

impl std::fmt::Display for WriteFailed {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

/// A CSV document built in memory (header first), written atomically.
pub struct Csv {
    writer: csv::Writer<Vec<u8>>,
    numbers: steerfeel::NumberText,
}

impl Csv {
    /// A CSV with the given header row.
    pub fn new<S: AsRef<str>>(header: &[S]) -> Result<Self> {
        let mut writer = csv::Writer::from_writer(Vec::new());
        writer.write_record(header.iter().map(|s| s.as_ref()))?;
        Ok(Self {
            writer,
            numbers: steerfeel::NumberText::new(),
        })
    }

    /// Appends a row of numbers (shortest round-trip form, [`steerfeel::NumberText`]; `None` is
    /// an empty field), with no allocation per field.
    pub fn row(&mut self, values: impl IntoIterator<Item = Option<f64>>) -> Result<()> {
        for v in values {
            match v {
                Some(x) => self.writer.write_field(self.numbers.format(x))?,
                None => self.writer.write_field("")?,
            }
        }
        self.writer.write_record(None::<&[u8]>)?;
        Ok(())
    }

    /// Appends a row of text fields (quoted where CSV needs it).
    pub fn record<S: AsRef<str>>(&mut self, fields: impl IntoIterator<Item = S>) -> Result<()> {
        let fields: Vec<S> = fields.into_iter().collect();
        self.writer.write_record(fields.iter().map(|f| f.as_ref()))?;
        Ok(())
    }

    /// The document's bytes.
    pub fn into_bytes(self) -> Result<Vec<u8>> {
        self.writer.into_inner().map_err(|e| anyhow::anyhow!("csv: {e}"))
    }
}

/// `value` with `decimals` decimals where that stays short (below 1e6 in magnitude), else in
/// scientific notation with four significant digits: a table column of errors in per cent keeps
/// its width when one entry is a diverged run's 1e30 %.
pub fn fixed_or_scientific(value: f64, decimals: usize) -> String {
    if value.abs() < 1e6 {
        format!("{value:.decimals$}")
    } else {
        format!("{value:.3e}")
    }
}

#[cfg(test)]
mod tests {
    use super::fixed_or_scientific;

    #[test]
    fn a_diverged_runs_error_keeps_the_columns_width() {
        // A replayed torque that diverged gives an error of 1e33 %: 34 digits in fixed notation.
        assert_eq!(fixed_or_scientific(0.1544, 3), "0.154");
        assert_eq!(fixed_or_scientific(942923287460361711726132172161024.0, 3), "9.429e32");
        assert_eq!(fixed_or_scientific(-2.5e7, 1), "-2.500e7");
    }
}
