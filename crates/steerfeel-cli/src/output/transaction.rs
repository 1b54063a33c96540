//! The output transaction: a command's outputs planned and checked before any work
//! ([`OutputPlan::begin`]), written into staging beside their targets ([`Transaction::write`]) and
//! swapped in at the end ([`Transaction::commit`]).
//!
//! The promise, for every command that writes through it:
//!
//! - **before any work** (exit code 2): every output can be written (its folder exists or can be
//!   created, it takes new files, a file is not a folder and a folder is not a file), no two
//!   outputs are the same path, no output replaces an input (`simulate --table T.csv --out
//!   T.csv`, `scaling merge --out A A B`), a folder to be replaced holds only files of the
//!   command (never a user's notes), and no other steerfeel run writes the same output (a lock
//!   `.NAME.steerfeel.lock` beside it holds the writer's PID; the lock of a process that no
//!   longer runs is taken over);
//! - **during the work**: the files go into a staging folder `.NAME.steerfeel-PID.staging` beside
//!   the target folder (or a temporary file `.NAME.steerfeel-PID.tmp` beside a target file); the
//!   target is untouched;
//! - **at the end**: the staging is swapped in (on Linux one atomic exchange of the two folders),
//!   so the target holds the old complete result or the new complete one, never a mix and never
//!   a part; a failure of the swap puts the old result back (exit code 3);
//! - **on a failure or a signal** the staging, the temporary files and the locks are removed, and
//!   no folder is created (a new target appears only at the commit); a run killed outright
//!   (SIGKILL) leaves them, and the next run into the same place removes them
//!   ([`super::remove_leftovers`]).
//!
//! # Moving a command onto it
//!
//! ```text
//! // 1. Before any work: the inputs and the outputs.
//! let mut tx = OutputPlan::new()
//!     .input("--params", params_path)                      // each file or folder read
//!     .folder("--out", &dir, OwnFiles::new(&NAMES, &STEMS)) // replaced whole at the commit
//!     .begin()?;                                           // exit 2 on any refusal
//! // 2. The work; then every file, by its final path (under the folder), into the staging:
//! tx.write(&dir.join("torque.csv"), &bytes)?;               // exit 3 on a full disk
//! tx.write(&dir.join("ecu/emulation.toml"), &toml)?;       // subfolders are made as needed
//! plot::stage_figure(&fig, &dir, &mut tx)?;                 // STEM.svg and STEM.png
//! // 3. The swap, then standard output (a failed print leaves the committed files, exit 3).
//! tx.commit()?;
//! out!("{text}")?;
//! ```
//!
//! `OwnFiles` names every file the command may write into the folder in any of its runs
//! (`match`: `torque.csv`, `comparison.csv`, `ecu/emulation.toml`, `ecu/emulation.json`,
//! `ecu/steerfeel_emulation.h` and its figure stems); an existing folder holding anything
//! else is refused before any work. A command that adds files to a folder it also reads
//! (`scaling indices DIR`) plans it with [`OutputPlan::folder_update`]: the staging starts as
//! a copy (hard links) of the folder.

use std::io::Write as _;
use std::path::{Path, PathBuf};

use anyhow::Result;

use super::cleanup::{forget, remove_leftovers, steerfeel_runs, with_unfinished, Entry, LOCK_SUFFIX, TEMP_MARK};
use super::WriteFailed;
use crate::BadInput;

/// The files a command may write into its output folder in any of its runs: names (with `/`
/// for a subfolder, e.g. `ecu/emulation.toml`) and figure stems (each `STEM.svg` and
/// `STEM.png`). A folder to be replaced that holds anything else is refused before any work.
#[derive(Debug, Clone, Default)]
pub struct OwnFiles(Vec<String>);

impl OwnFiles {
    /// The names and the figures' `STEM.svg` and `STEM.png`.
    pub fn new(names: &[&str], figure_stems: &[&str]) -> Self {
        let mut all: Vec<String> = names.iter().map(|n| (*n).to_string()).collect();
        for stem in figure_stems {
            all.push(format!("{stem}.svg"));
            all.push(format!("{stem}.png"));
        }
        Self(all)
    }

    fn holds(&self, rel: &str) -> bool {
        self.0.iter().any(|n| n == rel)
    }

    fn holds_folder(&self, rel: &str) -> bool {
        self.0.iter().any(|n| n.starts_with(&format!("{rel}/")))
    }
}

/// How an output is replaced.
#[derive(Debug, Clone)]
enum Planned {
    /// A file; with `new_folder`, its folder may be missing and is created at the commit.
    File { new_folder: bool },
    /// A folder replaced whole by the run's files.
    Folder(OwnFiles),
    /// A folder whose other files are kept (the staging starts as a copy of it).
    Update(OwnFiles),
}

/// A command's inputs and outputs, declared before any work; [`OutputPlan::begin`] checks them
/// and starts the [`Transaction`].
#[derive(Debug, Default)]
pub struct OutputPlan {
    inputs: Vec<(&'static str, PathBuf)>,
    outputs: Vec<(&'static str, PathBuf, Planned)>,
}

impl OutputPlan {
    /// An empty plan.
    pub fn new() -> Self {
        Self::default()
    }

    /// A file or folder the command reads (given by `option`): no output may replace it.
    pub fn input(mut self, option: &'static str, path: &Path) -> Self {
        self.inputs.push((option, path.to_path_buf()));
        self
    }

    /// An input given by an optional `option` (`--params`, when given).
    pub fn input_if(self, option: &'static str, path: Option<&Path>) -> Self {
        match path {
            Some(p) => self.input(option, p),
            None => self,
        }
    }

    /// An output file (given by `option`); its folder must exist.
    pub fn file(mut self, option: &'static str, path: &Path) -> Self {
        self.outputs
            .push((option, path.to_path_buf(), Planned::File { new_folder: false }));
        self
    }

    /// An output file whose folder is created at the commit if missing (`simulate --plot-dir`).
    pub fn file_in_new_folder(mut self, option: &'static str, path: &Path) -> Self {
        self.outputs
            .push((option, path.to_path_buf(), Planned::File { new_folder: true }));
        self
    }

    /// An output folder replaced whole at the commit (created then if missing); `own` are the
    /// files the command may have written there before.
    pub fn folder(mut self, option: &'static str, dir: &Path, own: OwnFiles) -> Self {
        self.outputs.push((option, dir.to_path_buf(), Planned::Folder(own)));
        self
    }

    /// An output folder the command adds `own` files to, keeping its others (it may read them:
    /// an input inside it conflicts only when it is one of `own`).
    pub fn folder_update(mut self, option: &'static str, dir: &Path, own: OwnFiles) -> Self {
        self.outputs.push((option, dir.to_path_buf(), Planned::Update(own)));
        self
    }

    /// Checks the plan, takes the outputs' locks and makes their staging: an input error (exit
    /// code 2) naming the option and the path on any refusal. See the module's promise.
    pub fn begin(self) -> Result<Transaction> {
        let mut targets: Vec<Target> = Vec::with_capacity(self.outputs.len());
        let mut tx = Transaction {
            targets: Vec::new(),
            committed: false,
        };
        for (option, path, planned) in &self.outputs {
            let target = check_target(option, path, planned)?;
            if let Some(other) = targets
                .iter()
                .find(|t| t.full.starts_with(&target.full) || target.full.starts_with(&t.full))
            {
                return Err(BadInput(format!(
                    "{option} {}: is also the file of {}: each output needs its own path",
                    path.display(),
                    other.option
                ))
                .into());
            }
            targets.push(target);
        }
        for (input_option, input) in &self.inputs {
            let Ok(full) = std::fs::canonicalize(input) else {
                continue; // a missing input is the reader's error
            };
            if let Some(t) = targets.iter().find(|t| t.replaces(&full)) {
                return Err(BadInput(format!(
                    "{} {}: would replace the input {input_option} {}: write the outputs elsewhere",
                    t.option,
                    t.path.display(),
                    input.display()
                ))
                .into());
            }
        }
        for mut t in targets {
            remove_leftovers(&t.ancestor);
            t.lock()?;
            tx.targets.push(t);
            let t = tx.targets.last_mut().expect("just pushed");
            t.stage()?;
        }
        Ok(tx)
    }
}

/// One output of a running transaction.
#[derive(Debug)]
struct Target {
    option: &'static str,
    /// As given (for messages and [`Transaction::write`]).
    path: PathBuf,
    /// Absolute, through the canonical form of its nearest existing folder.
    full: PathBuf,
    /// The nearest existing folder at or above the target's folder: its staging, temporary
    /// file and lock are there.
    ancestor: PathBuf,
    planned: Planned,
    /// The temporary file or the staging folder.
    staged: PathBuf,
    lock: PathBuf,
    locked: bool,
    written: bool,
}

/// The name of `path`'s last component, or an input error.
fn last_name<'p>(option: &str, path: &'p Path) -> Result<&'p std::ffi::OsStr> {
    path.file_name()
        .ok_or_else(|| BadInput(format!("{option} {}: not a file or folder name", path.display())).into())
}

/// Checks one output before any work (see [`OutputPlan::begin`]).
fn check_target(option: &'static str, path: &Path, planned: &Planned) -> Result<Target> {
    let bad = |why: String| BadInput(format!("{option} {}: {why}", path.display()));
    // `.` and `a/..` name a folder through its canonical path.
    let resolved = if path.file_name().is_none() && path.exists() {
        std::fs::canonicalize(path).map_err(|e| bad(format!("cannot be resolved ({e})")))?
    } else {
        path.to_path_buf()
    };
    let name = last_name(option, &resolved)?.to_owned();
    let mut ancestor = resolved.parent().unwrap_or(Path::new("")).to_path_buf();
    let mut missing: Vec<std::ffi::OsString> = Vec::new();
    while !(ancestor.as_os_str().is_empty() || ancestor.is_dir()) {
        if ancestor.exists() {
            return Err(bad(format!("{} is a file, not a folder", ancestor.display())).into());
        }
        missing.push(last_name(option, &ancestor)?.to_owned());
        ancestor = ancestor.parent().unwrap_or(Path::new("")).to_path_buf();
    }
    if ancestor.as_os_str().is_empty() {
        ancestor = PathBuf::from(".");
    }
    let ancestor = std::fs::canonicalize(&ancestor).map_err(|e| bad(format!("cannot be resolved ({e})")))?;
    let mut full = ancestor.clone();
    full.extend(missing.iter().rev());
    full.push(&name);
    let name = name.to_string_lossy().into_owned();
    match planned {
        Planned::File { new_folder } => {
            if full.is_dir() {
                return Err(bad("is a folder, not a file".into()).into());
            }
            if !missing.is_empty() && !new_folder {
                let parent = path.parent().unwrap_or(Path::new("."));
                return Err(bad(format!("the folder {} does not exist", parent.display())).into());
            }
            if std::fs::metadata(&full).is_ok_and(|m| m.permissions().readonly()) {
                return Err(bad("is read-only".into()).into());
            }
        }
        Planned::Folder(own) | Planned::Update(own) => {
            if full.exists() && !full.is_dir() {
                return Err(bad("is a file, not a folder".into()).into());
            }
            if full.is_dir() {
                remove_leftovers(&full);
                probe(&full).map_err(|e| bad(format!("does not take new files ({e})")))?;
                if let Planned::Folder(_) = planned {
                    let mut foreign = Vec::new();
                    foreign_entries(&full, own, "", &mut foreign);
                    if !foreign.is_empty() {
                        foreign.truncate(5);
                        return Err(bad(format!(
                            "holds {}, which this command does not write: the folder is replaced whole by the run's \
                             files, so give a new or empty folder (or one of an earlier run of this command)",
                            foreign.join(", ")
                        ))
                        .into());
                    }
                }
            }
        }
    }
    let pid = std::process::id();
    let kind = if matches!(planned, Planned::File { .. }) {
        "tmp"
    } else {
        "staging"
    };
    let staged = ancestor.join(format!(".{name}{TEMP_MARK}{pid}.{kind}"));
    let lock_name: Vec<String> = missing
        .iter()
        .rev()
        .map(|m| m.to_string_lossy().into_owned())
        .chain(std::iter::once(name))
        .collect();
    let lock = ancestor.join(format!(".{}{LOCK_SUFFIX}", lock_name.join("+")));
    Ok(Target {
        option,
        path: path.to_path_buf(),
        full,
        ancestor,
        planned: planned.clone(),
        staged,
        lock,
        locked: false,
        written: false,
    })
}

/// Whether `dir` takes a new file: one is created and removed.
fn probe(dir: &Path) -> std::io::Result<()> {
    let probe = dir.join(format!(".steerfeel-probe.{}.tmp", std::process::id()));
    std::fs::File::create(&probe)?;
    let _ = std::fs::remove_file(&probe);
    Ok(())
}

/// The entries of `dir` (relative names, `prefix` before them) that are none of `own`: a
/// subfolder counts as own when some own name lies in it, and is looked into. Steerfeel's own
/// hidden names (a live run's temporary files) do not count.
fn foreign_entries(dir: &Path, own: &OwnFiles, prefix: &str, out: &mut Vec<String>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    let mut names: Vec<(String, bool)> = entries
        .flatten()
        .map(|e| {
            let is_dir = e.file_type().is_ok_and(|t| t.is_dir());
            (e.file_name().to_string_lossy().into_owned(), is_dir)
        })
        .collect();
    names.sort();
    for (name, is_dir) in names {
        if name.starts_with('.') && name.contains(TEMP_MARK) {
            continue;
        }
        let rel = format!("{prefix}{name}");
        if is_dir && own.holds_folder(&rel) {
            foreign_entries(&dir.join(&name), own, &format!("{rel}/"), out);
        } else if is_dir || !own.holds(&rel) {
            out.push(if is_dir { format!("{rel}/") } else { rel });
        }
    }
}

impl Target {
    /// Whether committing this output would replace the input at `input` (canonical).
    fn replaces(&self, input: &Path) -> bool {
        match &self.planned {
            Planned::File { .. } => input == self.full,
            Planned::Folder(_) => input.starts_with(&self.full),
            Planned::Update(own) => input
                .strip_prefix(&self.full)
                .is_ok_and(|rel| own.holds(&rel.to_string_lossy())),
        }
    }

    /// Takes the output's lock: `.NAME.steerfeel.lock` with this PID, created only if absent;
    /// the lock of a process that no longer runs is taken over, a live one's is refused.
    fn lock(&mut self) -> Result<()> {
        let bad = |why: String| BadInput(format!("{} {}: {why}", self.option, self.path.display()));
        for _ in 0..2 {
            let created = with_unfinished(|list| {
                let made = std::fs::OpenOptions::new()
                    .write(true)
                    .create_new(true)
                    .open(&self.lock)
                    .and_then(|mut f| writeln!(f, "{}", std::process::id()));
                if made.is_ok() {
                    list.push(Entry::Lock(self.lock.clone()));
                }
                made
            });
            match created {
                Ok(()) => {
                    self.locked = true;
                    return Ok(());
                }
                Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {
                    let holder = std::fs::read_to_string(&self.lock)
                        .ok()
                        .and_then(|t| t.trim().parse::<u32>().ok());
                    if let Some(pid) = holder.filter(|&pid| steerfeel_runs(pid) != Some(false)) {
                        return Err(bad(format!(
                            "another steerfeel run (PID {pid}) is writing it: wait for it to end (or remove {} \
                             if no such run is left)",
                            self.lock.display()
                        ))
                        .into());
                    }
                    let _ = std::fs::remove_file(&self.lock); // a dead run's: taken over
                }
                Err(e) => {
                    let why = match self.planned {
                        Planned::File { .. } => "cannot be written",
                        _ if self.full.is_dir() => "does not take new files",
                        _ => "cannot be created",
                    };
                    return Err(bad(format!("{why} ({e})")).into());
                }
            }
        }
        Err(bad(format!("its lock {} could not be taken", self.lock.display())).into())
    }

    /// Makes the staging folder (a copy of the target under [`OutputPlan::folder_update`]).
    fn stage(&mut self) -> Result<()> {
        if matches!(self.planned, Planned::File { .. }) {
            return Ok(());
        }
        let made = with_unfinished(|list| {
            let made = std::fs::create_dir(&self.staged);
            if made.is_ok() {
                list.push(Entry::Dir(self.staged.clone()));
            }
            made
        });
        let bad = |e: std::io::Error| {
            BadInput(format!(
                "{} {}: cannot be staged ({e})",
                self.option,
                self.path.display()
            ))
        };
        made.map_err(bad)?;
        if matches!(self.planned, Planned::Update(_)) && self.full.is_dir() {
            link_tree(&self.full, &self.staged).map_err(bad)?;
        }
        Ok(())
    }

    /// The file in the staging that `path` (a final path of this output) is written to.
    fn staged_path(&self, path: &Path) -> Option<PathBuf> {
        match self.planned {
            Planned::File { .. } => (path == self.path).then(|| self.staged.clone()),
            Planned::Folder(_) | Planned::Update(_) => {
                let rel = path.strip_prefix(&self.path).ok()?;
                (!rel.as_os_str().is_empty()).then(|| self.staged.join(rel))
            }
        }
    }
}

/// Copies the tree `from` into the folder `to` as hard links (a copy where the file system has
/// none); a file written later replaces its link, never the linked file.
fn link_tree(from: &Path, to: &Path) -> std::io::Result<()> {
    for entry in std::fs::read_dir(from)?.flatten() {
        let name = entry.file_name();
        if name.to_string_lossy().starts_with('.') && name.to_string_lossy().contains(TEMP_MARK) {
            continue;
        }
        let (src, dst) = (entry.path(), to.join(&name));
        if entry.file_type()?.is_dir() {
            std::fs::create_dir(&dst)?;
            link_tree(&src, &dst)?;
        } else if std::fs::hard_link(&src, &dst).is_err() {
            std::fs::copy(&src, &dst)?;
        }
    }
    Ok(())
}

/// A running output transaction: the outputs' staging, locks and what was written. Dropped
/// without [`Transaction::commit`] (a failed run), it removes its staging and releases its
/// locks, leaving every target as it was.
#[derive(Debug)]
pub struct Transaction {
    targets: Vec<Target>,
    committed: bool,
}

/// How to undo one step of a commit that failed part way.
enum Undo {
    /// Put the old file back from its hard-linked backup.
    RestoreFile { backup: PathBuf, path: PathBuf },
    /// Remove a new file that had no old one.
    RemoveFile(PathBuf),
    /// Swap a folder back (the old result is in `staged`).
    SwapBack { staged: PathBuf, path: PathBuf },
    /// Move a new folder that had no old one back to its staging.
    MoveBack { staged: PathBuf, path: PathBuf },
    /// Remove a folder the commit created (if still empty).
    RemoveDir(PathBuf),
}

impl Transaction {
    /// Writes `bytes` as the output file `path` (a planned file, or a file under a planned
    /// folder, by its final path) into the staging. A failure is a [`WriteFailed`] (exit
    /// code 3); the targets stay as they were.
    pub fn write(&mut self, path: &Path, bytes: &[u8]) -> Result<()> {
        let Some((i, staged)) = self
            .targets
            .iter()
            .enumerate()
            .find_map(|(i, t)| t.staged_path(path).map(|s| (i, s)))
        else {
            anyhow::bail!("internal error: {} is no output of the plan", path.display());
        };
        let is_file = matches!(self.targets[i].planned, Planned::File { .. });
        let written = with_unfinished(|list| -> std::io::Result<()> {
            if let Some(parent) = staged.parent() {
                std::fs::create_dir_all(parent)?;
            }
            if staged.exists() {
                std::fs::remove_file(&staged)?; // a hard link of the old result: replaced, not changed
            }
            let file = std::fs::File::create(&staged);
            if is_file && file.is_ok() {
                list.push(Entry::File(staged.clone()));
            }
            let mut file = file?;
            file.write_all(bytes)?;
            file.sync_all()
        });
        written.map_err(|e| WriteFailed(format!("{}: cannot write: {e}", path.display())))?;
        self.targets[i].written = true;
        Ok(())
    }

    /// Swaps every output's staging in: each target then holds the new complete result. A
    /// failure part way puts back what was swapped (the old results) and is a [`WriteFailed`]
    /// (exit code 3). The locks are released either way.
    pub fn commit(mut self) -> Result<()> {
        if let Some(t) = self
            .targets
            .iter()
            .find(|t| matches!(t.planned, Planned::File { .. }) && !t.written)
        {
            anyhow::bail!(
                "internal error: the output {} was planned but not written",
                t.path.display()
            );
        }
        let result = with_unfinished(|list| {
            let mut undo = Vec::new();
            for t in &self.targets {
                if let Err(e) = swap_in(t, &mut undo) {
                    for step in undo.into_iter().rev() {
                        step.run();
                    }
                    return Err(WriteFailed(format!("{}: cannot write: {e}", t.path.display())));
                }
            }
            // Now the old results: the backups of files and the swapped-out folders.
            for step in undo {
                match step {
                    Undo::RestoreFile { backup, .. } => {
                        let _ = std::fs::remove_file(backup);
                    }
                    Undo::SwapBack { staged, .. } => {
                        let _ = std::fs::remove_dir_all(staged);
                    }
                    _ => {}
                }
            }
            let staged: Vec<Entry> = self
                .targets
                .iter()
                .flat_map(|t| [Entry::File(t.staged.clone()), Entry::Dir(t.staged.clone())])
                .collect();
            forget(list, &staged);
            Ok(())
        });
        self.committed = result.is_ok();
        self.release();
        Ok(result?)
    }

    /// Removes the staging (unless committed) and releases the locks.
    fn release(&mut self) {
        with_unfinished(|list| {
            for t in &mut self.targets {
                if !self.committed {
                    let entry = if matches!(t.planned, Planned::File { .. }) {
                        Entry::File(t.staged.clone())
                    } else {
                        Entry::Dir(t.staged.clone())
                    };
                    let _ = std::fs::remove_file(&t.staged);
                    let _ = std::fs::remove_dir_all(&t.staged);
                    forget(list, &[entry]);
                }
                if t.locked {
                    let _ = std::fs::remove_file(&t.lock);
                    forget(list, &[Entry::Lock(t.lock.clone())]);
                    t.locked = false;
                }
            }
        });
    }
}

impl Drop for Transaction {
    fn drop(&mut self) {
        self.release();
    }
}

/// Puts one output's staging in place, recording how to undo it.
fn swap_in(t: &Target, undo: &mut Vec<Undo>) -> std::io::Result<()> {
    let pid = std::process::id();
    let name = t
        .full
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    if let Some(parent) = t.full.parent().filter(|p| !p.exists()) {
        let mut first = parent.to_path_buf();
        while let Some(up) = first.parent().filter(|p| !p.exists()) {
            first = up.to_path_buf();
        }
        std::fs::create_dir_all(parent)?;
        undo.push(Undo::RemoveDir(first));
    }
    match t.planned {
        Planned::File { .. } => {
            if t.full.exists() {
                let backup = t.ancestor.join(format!(".{name}{TEMP_MARK}{pid}.old"));
                let _ = std::fs::remove_file(&backup);
                std::fs::hard_link(&t.full, &backup)?;
                undo.push(Undo::RestoreFile {
                    backup,
                    path: t.full.clone(),
                });
            } else {
                undo.push(Undo::RemoveFile(t.full.clone()));
            }
            std::fs::rename(&t.staged, &t.full)
        }
        Planned::Folder(_) | Planned::Update(_) => {
            if t.full.exists() {
                exchange(
                    &t.staged,
                    &t.full,
                    &t.ancestor.join(format!(".{name}{TEMP_MARK}{pid}.old")),
                )?;
                undo.push(Undo::SwapBack {
                    staged: t.staged.clone(),
                    path: t.full.clone(),
                });
                Ok(())
            } else {
                std::fs::rename(&t.staged, &t.full)?;
                undo.push(Undo::MoveBack {
                    staged: t.staged.clone(),
                    path: t.full.clone(),
                });
                Ok(())
            }
        }
    }
}

impl Undo {
    fn run(self) {
        let _ = match self {
            Undo::RestoreFile { backup, path } => std::fs::rename(backup, path),
            Undo::RemoveFile(path) => std::fs::remove_file(path),
            Undo::SwapBack { staged, path } => exchange(&staged, &path, &staged.with_extension("back")),
            Undo::MoveBack { staged, path } => std::fs::rename(path, staged),
            Undo::RemoveDir(dir) => std::fs::remove_dir(dir),
        };
    }
}

/// Exchanges the folders `a` and `b`: one atomic `renameat2(RENAME_EXCHANGE)` on Linux, else
/// (or where the file system refuses it) `b` moved aside to `aside`, `a` into its place, and
/// the old `b` into `a`'s (a run killed between the two renames leaves `aside`, which the next
/// run puts back).
fn exchange(a: &Path, b: &Path, aside: &Path) -> std::io::Result<()> {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    {
        use nix::fcntl::{renameat2, RenameFlags, AT_FDCWD};
        match renameat2(AT_FDCWD, a, AT_FDCWD, b, RenameFlags::RENAME_EXCHANGE) {
            Ok(()) => return Ok(()),
            Err(nix::errno::Errno::EINVAL | nix::errno::Errno::ENOSYS) => {}
            Err(e) => return Err(e.into()),
        }
    }
    std::fs::rename(b, aside)?;
    if let Err(e) = std::fs::rename(a, b) {
        let _ = std::fs::rename(aside, b);
        return Err(e);
    }
    std::fs::rename(aside, a)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn names(dir: &Path) -> Vec<String> {
        let mut v: Vec<String> = std::fs::read_dir(dir)
            .map(|d| {
                d.flatten()
                    .map(|e| e.file_name().to_string_lossy().into_owned())
                    .collect()
            })
            .unwrap_or_default();
        v.sort();
        v
    }

    fn own() -> OwnFiles {
        OwnFiles::new(&["a.csv", "b.csv", "sub/c.csv"], &["fig"])
    }

    fn is_bad_input(e: &anyhow::Error) -> bool {
        e.downcast_ref::<BadInput>().is_some()
    }

    /// The target holds the old complete result or the new complete one: nothing appears before
    /// the commit, a commit replaces the folder whole, a failed run leaves the old one.
    #[test]
    fn a_folder_is_replaced_whole_at_the_commit_or_not_at_all() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("out");
        let mut tx = OutputPlan::new().folder("--out", &out, own()).begin().unwrap();
        tx.write(&out.join("a.csv"), b"1").unwrap();
        tx.write(&out.join("sub/c.csv"), b"3").unwrap();
        assert!(!out.exists(), "no folder before the commit");
        drop(tx);
        assert_eq!(names(dir.path()), Vec::<String>::new(), "a failed run leaves nothing");

        let mut tx = OutputPlan::new().folder("--out", &out, own()).begin().unwrap();
        tx.write(&out.join("a.csv"), b"1").unwrap();
        tx.write(&out.join("sub/c.csv"), b"3").unwrap();
        tx.commit().unwrap();
        assert_eq!(names(&out), ["a.csv", "sub"]);

        let mut tx = OutputPlan::new().folder("--out", &out, own()).begin().unwrap();
        tx.write(&out.join("b.csv"), b"2").unwrap();
        drop(tx);
        assert_eq!(names(&out), ["a.csv", "sub"], "the old result stays whole");

        let mut tx = OutputPlan::new().folder("--out", &out, own()).begin().unwrap();
        tx.write(&out.join("b.csv"), b"2").unwrap();
        tx.commit().unwrap();
        assert_eq!(names(&out), ["b.csv"], "the new result alone, no mix");
        assert_eq!(names(dir.path()), ["out"], "no staging, old result or lock left");
    }

    /// An update keeps the folder's other files and never writes through to the old ones.
    #[test]
    fn an_update_keeps_the_other_files_and_replaces_its_own() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("out");
        std::fs::create_dir(&out).unwrap();
        std::fs::write(out.join("points.csv"), b"kept").unwrap();
        std::fs::write(out.join("a.csv"), b"old").unwrap();
        let mut tx = OutputPlan::new()
            .input("DIR", &out)
            .folder_update("--out", &out, own())
            .begin()
            .unwrap();
        tx.write(&out.join("a.csv"), b"new").unwrap();
        assert_eq!(
            std::fs::read(out.join("a.csv")).unwrap(),
            b"old",
            "not through a hard link"
        );
        tx.commit().unwrap();
        assert_eq!(std::fs::read(out.join("a.csv")).unwrap(), b"new");
        assert_eq!(std::fs::read(out.join("points.csv")).unwrap(), b"kept");
        assert_eq!(names(dir.path()), ["out"]);
    }

    /// An output that is an input, a folder that holds a user's file, two outputs on one path, a
    /// missing folder: each an input error before any work.
    #[test]
    fn conflicts_are_refused_before_any_work() {
        let dir = tempfile::tempdir().unwrap();
        let table = dir.path().join("t.csv");
        std::fs::write(&table, b"t,T_em\n").unwrap();
        let e = OutputPlan::new()
            .input("--table", &table)
            .file("--out", &table)
            .begin()
            .unwrap_err();
        assert!(
            is_bad_input(&e) && e.to_string().contains("would replace the input --table"),
            "{e}"
        );

        let out = dir.path().join("out");
        std::fs::create_dir(&out).unwrap();
        std::fs::write(out.join("a.csv"), b"x").unwrap();
        let e = OutputPlan::new()
            .input("--points", &out.join("a.csv"))
            .folder("--out", &out, own())
            .begin()
            .unwrap_err();
        assert!(
            is_bad_input(&e) && e.to_string().contains("would replace the input --points"),
            "{e}"
        );
        let e = OutputPlan::new()
            .input("SHARD_DIR", &out)
            .folder("--out", &out, own())
            .begin()
            .unwrap_err();
        assert!(is_bad_input(&e), "{e}");

        std::fs::write(out.join("notes.txt"), b"mine").unwrap();
        let e = OutputPlan::new().folder("--out", &out, own()).begin().unwrap_err();
        assert!(is_bad_input(&e) && e.to_string().contains("holds notes.txt"), "{e}");

        let same = dir.path().join("same.svg");
        let e = OutputPlan::new()
            .file("--out", &same)
            .file("--plot", &same)
            .begin()
            .unwrap_err();
        assert!(e.to_string().contains("is also the file of --out"), "{e}");
        let e = OutputPlan::new()
            .file("--out", &dir.path().join("nowhere/x.csv"))
            .begin()
            .unwrap_err();
        assert!(e.to_string().contains("does not exist"), "{e}");
        assert_eq!(names(dir.path()), ["out", "t.csv"], "no lock or staging left");
    }

    /// A second writer of the same output is refused while the first holds it (here the same
    /// process: it runs); a dead writer's lock is taken over.
    #[test]
    fn a_second_writer_is_refused_and_a_dead_writers_lock_taken_over() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("out.csv");
        let first = OutputPlan::new().file("--out", &out).begin().unwrap();
        let e = OutputPlan::new().file("--out", &out).begin().unwrap_err();
        assert!(e.to_string().contains("another steerfeel run"), "{e}");
        drop(first);
        let lock = dir.path().join(".out.csv.steerfeel.lock");
        std::fs::write(&lock, b"4194303\n").unwrap();
        let mut tx = OutputPlan::new().file("--out", &out).begin().unwrap();
        tx.write(&out, b"1").unwrap();
        tx.commit().unwrap();
        assert_eq!(names(dir.path()), ["out.csv"]);
    }

    /// What a killed run left: its staging and temporary files are removed, an old result whose
    /// output is missing (killed between the two renames) is put back.
    #[test]
    fn a_killed_runs_leftovers_are_removed_or_put_back() {
        let dir = tempfile::tempdir().unwrap();
        let dead = 4_194_303;
        let staging = dir.path().join(format!(".out{TEMP_MARK}{dead}.staging"));
        std::fs::create_dir(&staging).unwrap();
        std::fs::write(staging.join("a.csv"), b"part").unwrap();
        let old = dir.path().join(format!(".kept{TEMP_MARK}{dead}.old"));
        std::fs::create_dir(&old).unwrap();
        std::fs::write(dir.path().join(format!(".x.csv{TEMP_MARK}{dead}.tmp")), b"part").unwrap();
        let alive = dir.path().join(format!(".y.csv{TEMP_MARK}{}.tmp", std::process::id()));
        std::fs::write(&alive, b"mine").unwrap();
        OutputPlan::new()
            .folder("--out", &dir.path().join("out"), own())
            .begin()
            .unwrap();
        let mut left = names(dir.path());
        left.retain(|n| n != &alive.file_name().unwrap().to_string_lossy().into_owned());
        assert_eq!(
            left,
            ["kept"],
            "staging and temporary file removed, the old result put back"
        );
    }

    /// Files whose folder is missing are created with it at the commit, not before.
    #[test]
    fn a_file_in_a_new_folder_appears_at_the_commit() {
        let dir = tempfile::tempdir().unwrap();
        let svg = dir.path().join("plots/a/trajectory.svg");
        let mut tx = OutputPlan::new()
            .file_in_new_folder("--plot-dir", &svg)
            .begin()
            .unwrap();
        tx.write(&svg, b"<svg/>").unwrap();
        assert!(!dir.path().join("plots").exists());
        tx.commit().unwrap();
        assert_eq!(std::fs::read(&svg).unwrap(), b"<svg/>");
        assert_eq!(names(dir.path()), ["plots"]);
    }
}
