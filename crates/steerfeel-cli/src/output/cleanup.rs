//! What a command has on disk that is not finished (staging folders, temporary files, backups,
//! locks), removed on a failure or a signal, and what a killed run left, removed by the next
//! run: the registry behind [`super::Transaction`] and [`super::write_all_atomic`].

use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// The marker in every name the outputs give: `.NAME.steerfeel-PID.KIND`.
pub(super) const TEMP_MARK: &str = ".steerfeel-";

/// The kinds of a run's own names beside an output: a temporary file (`tmp`), a staging
/// folder (`staging`), the old result kept until the new one is in place (`old`).
pub(super) const KINDS: [&str; 3] = ["tmp", "staging", "old"];

/// The lock beside an output: `.NAME.steerfeel.lock`, holding the writer's PID.
pub(super) const LOCK_SUFFIX: &str = ".steerfeel.lock";

/// One unfinished thing on disk.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(super) enum Entry {
    /// A file (a temporary one, or a file already renamed into place by a set not yet finished).
    File(PathBuf),
    /// A staging or old folder, removed with its contents.
    Dir(PathBuf),
    /// A writer's lock, removed when the command ends, however it ends.
    Lock(PathBuf),
}

impl Entry {
    fn remove(&self) {
        let _ = match self {
            Entry::File(p) | Entry::Lock(p) => std::fs::remove_file(p),
            Entry::Dir(p) => std::fs::remove_dir_all(p),
        };
    }
}

/// Everything unfinished of this command, so that a SIGINT or SIGTERM removes it
/// ([`remove_unfinished_and_exit`]).
static UNFINISHED: Mutex<Vec<Entry>> = Mutex::new(Vec::new());

/// Runs `f` with the list locked. Every step that gives a file a name (creating a temporary
/// file or a staging folder, renaming into place) runs under the lock together with its
/// registration, and the signal handler exits holding the lock: no name can appear after the
/// handler's clean-up.
pub(super) fn with_unfinished<T>(f: impl FnOnce(&mut Vec<Entry>) -> T) -> T {
    let mut list = UNFINISHED.lock().unwrap_or_else(|e| e.into_inner());
    f(&mut list)
}

/// Drops `entries` from the list (they are finished, or removed by the caller).
pub(super) fn forget(list: &mut Vec<Entry>, entries: &[Entry]) {
    list.retain(|e| !entries.contains(e));
}

/// Removes every unfinished thing of the command and exits with `code` (called on SIGINT and
/// SIGTERM). It keeps the list locked until the process has ended, so that the command makes
/// no new file meanwhile.
pub fn remove_unfinished_and_exit(code: i32) -> ! {
    let list = UNFINISHED.lock().unwrap_or_else(|e| e.into_inner());
    remove_all(&list);
    eprintln!("steerfeel: interrupted; the unfinished outputs of the run were removed");
    std::process::exit(code)
}

/// Locks last, so that no other run starts on a folder before its leftovers are gone.
fn remove_all(list: &[Entry]) {
    for e in list.iter().filter(|e| !matches!(e, Entry::Lock(_))) {
        e.remove();
    }
    for e in list.iter().filter(|e| matches!(e, Entry::Lock(_))) {
        e.remove();
    }
}

/// The command has failed: everything unfinished is removed (an output transaction not
/// committed, the files of a [`super::write_all_atomic`] set) and its locks released.
pub fn discard() {
    with_unfinished(|list| {
        remove_all(list);
        list.clear();
    });
}

/// The command has finished: its files are complete and no signal removes them any more; its
/// locks are released.
pub fn finish() {
    with_unfinished(|list| {
        for e in list.iter().filter(|e| matches!(e, Entry::Lock(_))) {
            e.remove();
        }
        list.clear();
    });
}

/// Whether process `pid` is a steerfeel run that still runs: on Linux, `/proc/PID` exists
/// and its command name starts with `steerfeel` (a PID reused by another program is no
/// writer); `None` where there is no `/proc`.
pub(super) fn steerfeel_runs(pid: u32) -> Option<bool> {
    if pid == std::process::id() {
        return Some(true);
    }
    if !Path::new("/proc/self").exists() {
        return None;
    }
    let comm = std::fs::read_to_string(Path::new("/proc").join(pid.to_string()).join("comm"));
    Some(comm.is_ok_and(|c| c.trim_end().starts_with("steerfeel")))
}

/// Whether a leftover of process `pid`, last changed at `modified`, is stale: its process no
/// longer runs (without `/proc`: older than a day).
fn stale(pid: u32, entry: &std::fs::DirEntry) -> bool {
    match steerfeel_runs(pid) {
        Some(runs) => !runs,
        None => entry
            .metadata()
            .and_then(|m| m.modified())
            .ok()
            .and_then(|t| t.elapsed().ok())
            .is_some_and(|age| age.as_secs() > 86_400),
    }
}

/// `.NAME.steerfeel-PID.KIND` as (NAME, PID, KIND).
pub(super) fn parse_leftover(file_name: &str) -> Option<(&str, u32, &str)> {
    let rest = file_name.strip_prefix('.')?;
    let (stem, kind) = rest.rsplit_once('.')?;
    let (name, pid) = stem.rsplit_once(TEMP_MARK)?;
    let pid = pid.parse::<u32>().ok()?;
    KINDS.contains(&kind).then_some((name, pid, kind))
}

/// Removes from `dir` what steerfeel runs that ended without cleaning up (a SIGKILL, a power
/// cut) left: temporary files, staging folders and old results whose process no longer runs.
/// An old result whose output is missing (a run killed between moving the old result aside
/// and the new one into place) is put back instead.
pub fn remove_leftovers(dir: &Path) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for entry in entries.flatten() {
        let file_name = entry.file_name().to_string_lossy().into_owned();
        let Some((name, pid, kind)) = parse_leftover(&file_name) else {
            continue;
        };
        if pid == std::process::id() || !stale(pid, &entry) {
            continue;
        }
        let output = dir.join(name);
        if kind == "old" && std::fs::symlink_metadata(&output).is_err() {
            let _ = std::fs::rename(entry.path(), &output);
        } else if entry.file_type().is_ok_and(|t| t.is_dir()) {
            let _ = std::fs::remove_dir_all(entry.path());
        } else {
            let _ = std::fs::remove_file(entry.path());
        }
    }
}
