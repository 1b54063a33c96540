//! Output helpers: the output transaction every command writes through ([`OutputPlan`] before
//! any work, [`Transaction`] during and after it; its promise is in [`transaction`]), standard
//! output, CSV building and number formatting.

mod cleanup;
mod transaction;

use std::io::Write as _;
use std::path::Path;

use anyhow::{Context, Result};

pub use cleanup::{discard, finish, remove_unfinished_and_exit};
use cleanup::{forget, with_unfinished, Entry, TEMP_MARK};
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

/// The temporary file beside `path` that this process writes first.
fn temp_path(path: &Path) -> Result<std::path::PathBuf> {
    let name = path
        .file_name()
        .with_context(|| format!("{}: not a file path", path.display()))?;
    let dir = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    Ok(dir.join(format!(
        ".{}{TEMP_MARK}{}.tmp",
        name.to_string_lossy(),
        std::process::id()
    )))
}

/// Writes `bytes` to `path` whole or not at all: a temporary file beside it, then a rename.
/// A failure is a [`WriteFailed`] (exit code 3). The per-file path of the commands not yet on
/// the [`Transaction`] (`match`); a command's set of files goes through the transaction.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    write_all_atomic(&[(path, bytes)])
}

/// Writes several files as one: each to a temporary file beside it, and only when every one is
/// written, all renamed into place; on a failure no file of the set is left (temporary ones
/// included), and the files stay registered until the command ends ([`finish`]), so a signal
/// or a later failure removes them all. A failure is a [`WriteFailed`] (exit code 3).
fn write_all_atomic(files: &[(&Path, &[u8])]) -> Result<()> {
    let mut temps = Vec::with_capacity(files.len());
    for &(path, _) in files {
        temps.push(temp_path(path)?);
    }
    let failed = |e: std::io::Error, path: &Path, temps: &[std::path::PathBuf]| {
        for t in temps {
            let _ = std::fs::remove_file(t);
        }
        let entries: Vec<Entry> = temps.iter().cloned().map(Entry::File).collect();
        with_unfinished(|list| forget(list, &entries));
        WriteFailed(format!("{}: cannot write: {e}", path.display()))
    };
    for (i, (&(path, bytes), tmp)) in files.iter().zip(&temps).enumerate() {
        let created = with_unfinished(|list| {
            list.push(Entry::File(tmp.clone()));
            std::fs::File::create(tmp)
        });
        let result = created.and_then(|mut f| {
            f.write_all(bytes)?;
            f.sync_all()
        });
        if let Err(e) = result {
            return Err(failed(e, path, &temps[..=i]).into());
        }
    }
    for (i, (&(path, _), tmp)) in files.iter().zip(&temps).enumerate() {
        let renamed = with_unfinished(|list| {
            list.push(Entry::File(path.to_path_buf()));
            std::fs::rename(tmp, path)
        });
        if let Err(e) = renamed {
            let finals: Vec<Entry> = files[..=i].iter().map(|(p, _)| Entry::File(p.to_path_buf())).collect();
            for done in &files[..i] {
                let _ = std::fs::remove_file(done.0);
            }
            with_unfinished(|list| forget(list, &finals));
            return Err(failed(e, path, &temps[i..]).into());
        }
    }
    let entries: Vec<Entry> = temps.into_iter().map(Entry::File).collect();
    with_unfinished(|list| forget(list, &entries));
    Ok(())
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

    /// Writes the document to `path` atomically ([`write_atomic`]).
    pub fn write_to(self, path: &Path) -> Result<()> {
        write_atomic(path, &self.into_bytes()?)
    }
}
