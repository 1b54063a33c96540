//! Output helpers: whole-or-nothing file writes, CSV building and number formatting.

use std::io::Write as _;
use std::path::Path;

use anyhow::{Context, Result};

use crate::BadInput;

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
/// `print!` would be).
pub fn write_stdout(args: std::fmt::Arguments<'_>) -> Result<()> {
    let mut out = std::io::stdout().lock();
    out.write_fmt(args).and_then(|()| out.flush()).map_err(|e| {
        if e.kind() == std::io::ErrorKind::BrokenPipe {
            anyhow::Error::new(StdoutClosed)
        } else {
            anyhow::Error::new(e).context("standard output")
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

/// The temporary files being written and the files the command has written so far, so that a
/// SIGINT or SIGTERM removes them ([`remove_unfinished_and_exit`]): no file of an unfinished command is
/// left, temporary ones included.
static UNFINISHED: std::sync::Mutex<Vec<std::path::PathBuf>> = std::sync::Mutex::new(Vec::new());

/// Runs `f` with the list locked. Every step that gives a file a name (creating a temporary
/// file, renaming it into place) runs under the lock together with its registration, and the
/// signal handler exits holding the lock: no name can appear after the handler's clean-up.
fn with_unfinished<T>(f: impl FnOnce(&mut Vec<std::path::PathBuf>) -> T) -> T {
    let mut list = UNFINISHED.lock().unwrap_or_else(|e| e.into_inner());
    f(&mut list)
}

fn deregister(paths: &[std::path::PathBuf]) {
    with_unfinished(|list| list.retain(|p| !paths.contains(p)));
}

/// Removes every file of the command that has not finished and exits with `code` (called on
/// SIGINT and SIGTERM): the temporary files and the files already written. It keeps the list
/// locked until the process has ended, so that the command makes no new file meanwhile.
pub fn remove_unfinished_and_exit(code: i32) -> ! {
    let list = UNFINISHED.lock().unwrap_or_else(|e| e.into_inner());
    for p in list.iter() {
        let _ = std::fs::remove_file(p);
    }
    eprintln!("steerfeel: interrupted; the outputs of the run were removed");
    std::process::exit(code)
}

/// The marker in every temporary file name: `.NAME.steerfeel-PID.tmp`.
const TEMP_MARK: &str = ".steerfeel-";

/// The temporary file beside `path` that this process writes first.
fn temp_path(path: &Path) -> Result<std::path::PathBuf> {
    let name = path
        .file_name()
        .with_context(|| format!("{}: not a file path", path.display()))?;
    Ok(parent_of(path).join(format!(
        ".{}{TEMP_MARK}{}.tmp",
        name.to_string_lossy(),
        std::process::id()
    )))
}

/// Removes from `dir` the temporary files of steerfeel runs that ended without cleaning up (a
/// SIGKILL, a power cut): `.NAME.steerfeel-PID.tmp` whose process no longer runs (on Linux, no
/// `/proc/PID`; elsewhere, older than a day).
pub fn remove_stale_temps(dir: &Path) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    let proc_fs = Path::new("/proc/self").exists();
    for entry in entries.flatten() {
        let name = entry.file_name().to_string_lossy().into_owned();
        let Some(pid) = name
            .strip_suffix(".tmp")
            .and_then(|n| n.rsplit_once(TEMP_MARK))
            .and_then(|(_, pid)| pid.parse::<u32>().ok())
        else {
            continue;
        };
        if !name.starts_with('.') || pid == std::process::id() {
            continue;
        }
        let stale = if proc_fs {
            !Path::new("/proc").join(pid.to_string()).exists()
        } else {
            entry
                .metadata()
                .and_then(|m| m.modified())
                .ok()
                .and_then(|t| t.elapsed().ok())
                .is_some_and(|age| age.as_secs() > 86_400)
        };
        if stale {
            let _ = std::fs::remove_file(entry.path());
        }
    }
}

/// The folder a file path is written into (`.` for a bare name).
fn parent_of(path: &Path) -> &Path {
    path.parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."))
}

/// Checks, before any work, that each output file of a command can be written and that no two
/// are the same file (`simulate --out a.svg --plot a.svg` would overwrite the CSV with the plot):
/// its folder exists and takes a new file (a probe file is created and removed), and the path is
/// not a folder. Input errors (exit code 2) naming the option and the path.
pub fn check_output_files(outputs: &[(&str, &Path)]) -> Result<()> {
    let mut seen: Vec<(&str, std::path::PathBuf)> = Vec::new();
    for &(option, path) in outputs {
        let bad = |why: String| BadInput(format!("{option} {}: {why}", path.display()));
        let name = path.file_name().ok_or_else(|| bad("not a file path".into()))?;
        if path.is_dir() {
            return Err(bad("is a folder, not a file".into()).into());
        }
        let dir = parent_of(path);
        if !dir.is_dir() {
            return Err(bad(format!("the folder {} does not exist", dir.display())).into());
        }
        remove_stale_temps(dir);
        probe(dir).map_err(|e| bad(format!("cannot be written ({e})")))?;
        let full = std::fs::canonicalize(dir)
            .unwrap_or_else(|_| dir.to_path_buf())
            .join(name);
        if let Some((other, _)) = seen.iter().find(|(_, p)| *p == full) {
            return Err(bad(format!("is also the file of {other}: each output needs its own path")).into());
        }
        seen.push((option, full));
    }
    Ok(())
}

/// Checks, before any work, that an output folder exists or can be created and takes new files:
/// an input error (exit code 2) naming the option and the path. The folder is created.
pub fn check_output_dir(option: &str, dir: &Path) -> Result<()> {
    let bad = |why: String| BadInput(format!("{option} {}: {why}", dir.display()));
    if dir.exists() && !dir.is_dir() {
        return Err(bad("is a file, not a folder".into()).into());
    }
    std::fs::create_dir_all(dir).map_err(|e| bad(format!("cannot be created ({e})")))?;
    remove_stale_temps(dir);
    probe(dir).map_err(|e| bad(format!("does not take new files ({e})")))?;
    Ok(())
}

/// Whether `dir` takes a new file: one is created and removed.
fn probe(dir: &Path) -> std::io::Result<()> {
    let probe = dir.join(format!(".steerfeel-probe.{}.tmp", std::process::id()));
    std::fs::File::create(&probe)?;
    let _ = std::fs::remove_file(&probe);
    Ok(())
}

/// Writes `bytes` to `path` whole or not at all: a temporary file beside it, then a rename.
/// A failure is a [`WriteFailed`] (exit code 3).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    write_all_atomic(&[(path, bytes)])
}

/// Writes several files as one: each to a temporary file beside it, and only when every one is
/// written, all renamed into place; on a failure no file of the set is left (temporary ones
/// included). A failure is a [`WriteFailed`] (exit code 3).
pub fn write_all_atomic(files: &[(&Path, &[u8])]) -> Result<()> {
    let mut temps = Vec::with_capacity(files.len());
    for &(path, _) in files {
        temps.push(temp_path(path)?);
    }
    let failed = |e: std::io::Error, path: &Path, temps: &[std::path::PathBuf]| {
        for t in temps {
            let _ = std::fs::remove_file(t);
        }
        deregister(temps);
        WriteFailed(format!("{}: cannot write: {e}", path.display()))
    };
    for (i, (&(path, bytes), tmp)) in files.iter().zip(&temps).enumerate() {
        let created = with_unfinished(|list| {
            list.push(tmp.clone());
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
            list.push(path.to_path_buf());
            std::fs::rename(tmp, path)
        });
        if let Err(e) = renamed {
            let finals: Vec<std::path::PathBuf> = files[..=i].iter().map(|(p, _)| p.to_path_buf()).collect();
            for done in &finals[..i] {
                let _ = std::fs::remove_file(done);
            }
            deregister(&finals);
            return Err(failed(e, path, &temps[i..]).into());
        }
    }
    // The files stay registered until the command ends ([`finish`]): a signal before then
    // removes every file of the run, not a subset.
    deregister(&temps);
    Ok(())
}

/// The command has failed: every file it wrote is removed, so none of a failed run is left.
pub fn discard() {
    with_unfinished(|list| {
        for p in list.drain(..) {
            let _ = std::fs::remove_file(p);
        }
    });
}

/// The command has finished: its files are complete and no signal removes them any more.
pub fn finish() {
    with_unfinished(|list| list.clear());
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

    /// Writes the document to `path` atomically.
    pub fn write_to(self, path: &Path) -> Result<()> {
        write_atomic(path, &self.into_bytes()?)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A run killed by SIGKILL leaves `.NAME.steerfeel-PID.tmp`; the next run into the folder
    /// removes it, but not the temporary files of a process that still runs (this one).
    #[test]
    fn the_next_run_removes_the_temporary_files_of_a_killed_one() {
        let dir = tempfile::tempdir().unwrap();
        let dead = dir.path().join(format!(".out.csv{TEMP_MARK}4294967295.tmp"));
        let alive = dir
            .path()
            .join(format!(".out.csv{TEMP_MARK}{}.tmp", std::process::id()));
        let other = dir.path().join(".keep.tmp");
        for f in [&dead, &alive, &other] {
            std::fs::write(f, b"x").unwrap();
        }
        check_output_files(&[("--out", &dir.path().join("out.csv"))]).unwrap();
        assert!(!dead.exists(), "the killed run's temporary file is removed");
        assert!(alive.exists() && other.exists(), "a live run's and a foreign file stay");
    }

    /// A set written together: all files or none, and no temporary file left either way.
    #[test]
    fn a_set_of_files_is_written_whole_or_not_at_all() {
        let dir = tempfile::tempdir().unwrap();
        let (a, b) = (dir.path().join("a.csv"), dir.path().join("b.txt"));
        write_all_atomic(&[(&a, b"1"), (&b, b"2")]).unwrap();
        assert_eq!(std::fs::read(&a).unwrap(), b"1");
        assert_eq!(std::fs::read(&b).unwrap(), b"2");
        let c = dir.path().join("c.csv");
        let e = write_all_atomic(&[(&c, b"3"), (&dir.path().join("missing/d.txt"), b"4")]).unwrap_err();
        assert!(e.downcast_ref::<WriteFailed>().is_some(), "{e}");
        assert!(!c.exists(), "the first file of a failed set is not left");
        let left: Vec<_> = std::fs::read_dir(dir.path())
            .unwrap()
            .flatten()
            .map(|e| e.file_name())
            .collect();
        assert_eq!(left.len(), 2, "only a.csv and b.txt: {left:?}");
    }
}
