//! The run folder's lock: an advisory lock (`flock`) on `run.lock`, which holds the pid and host
//! of its holder. The kernel drops the lock when the holder dies however it dies, so a lock
//! file whose lock can be taken is stale, and is taken over. The file itself stays (emptied):
//! removing it would let two runs lock two different files of the same name.

use std::fs::{File, TryLockError};
use std::io::{Read, Seek, Write};
use std::path::Path;

/// The lock's file name in a run folder.
pub const LOCK_FILE: &str = "run.lock";

/// A held lock on a run folder; released when dropped (or when the process ends).
pub struct FolderLock {
    file: File,
}

/// Why a folder could not be locked.
#[derive(Debug)]
pub enum LockError {
    /// Another process holds it: what its lock file says (`pid 123 on host h`).
    Held(String),
    Io(std::io::Error),
}

impl FolderLock {
    /// Lock `dir`; the second value is what a stale lock file said of its dead holder.
    pub fn take(dir: &Path) -> Result<(Self, Option<String>), LockError> {
        let mut file = std::fs::OpenOptions::new()
            .read(true)
            .write(true)
            .create(true)
            .truncate(false)
            .open(dir.join(LOCK_FILE))
            .map_err(LockError::Io)?;
        // A holder that has not written its line yet, or `dispersion status` testing the lock,
        // holds it for a moment only: a few tries before giving up.
        let mut tries = 0;
        loop {
            match file.try_lock() {
                Ok(()) => break,
                Err(TryLockError::WouldBlock) => {
                    let who = holder(&mut file);
                    tries += 1;
                    if !who.is_empty() || tries == 10 {
                        return Err(LockError::Held(who));
                    }
                    std::thread::sleep(std::time::Duration::from_millis(20));
                }
                Err(TryLockError::Error(e)) => return Err(LockError::Io(e)),
            }
        }
        let stale = Some(holder(&mut file)).filter(|h| !h.is_empty());
        let me = format!("pid {} on host {}", std::process::id(), host_name());
        // Not synced: the line is read by processes on this machine, and a crash frees the lock.
        file.set_len(0)
            .and_then(|()| file.rewind())
            .and_then(|()| writeln!(file, "{me}"))
            .map_err(LockError::Io)?;
        Ok((Self { file }, stale))
    }
}

impl Drop for FolderLock {
    fn drop(&mut self) {
        // Emptied: a lock file with a holder but no lock is what a killed run leaves.
        let _ = self.file.set_len(0);
    }
}

/// Who holds the lock of `dir`, if anyone does (the lock is only tested, not taken).
pub fn held_by(dir: &Path) -> Option<String> {
    let mut file = File::open(dir.join(LOCK_FILE)).ok()?;
    match file.try_lock_shared() {
        Err(TryLockError::WouldBlock) => Some(holder(&mut file)),
        _ => None,
    }
}

/// The holder a lock file names.
fn holder(file: &mut File) -> String {
    let mut text = String::new();
    let _ = file.rewind().and_then(|()| file.read_to_string(&mut text));
    text.trim().to_string()
}

/// This machine's host name (Linux), or `unknown`.
pub fn host_name() -> String {
    std::fs::read_to_string("/proc/sys/kernel/hostname")
        .map(|h| h.trim().to_string())
        .ok()
        .filter(|h| !h.is_empty())
        .unwrap_or_else(|| "unknown".into())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_held_lock_names_its_holder_and_a_dead_one_is_taken_over() {
        let dir = tempfile::tempdir().expect("tempdir");
        let (lock, stale) = FolderLock::take(dir.path()).expect("a fresh folder");
        assert_eq!(stale, None, "no earlier holder");
        // A second open file description conflicts with the first, as another process does.
        match FolderLock::take(dir.path()) {
            Err(LockError::Held(who)) => assert_eq!(
                who,
                format!("pid {} on host {}", std::process::id(), host_name()),
                "the holder's pid and host"
            ),
            _ => panic!("a held lock must be refused"),
        }
        drop(lock);
        let (_again, stale) = FolderLock::take(dir.path()).expect("released on drop");
        assert_eq!(stale, None, "a released lock is not stale");
        // What a killed holder leaves: its line, and no lock.
        drop(_again);
        std::fs::write(dir.path().join(LOCK_FILE), "pid 4242 on host gone\n").expect("write");
        let (_taken, stale) = FolderLock::take(dir.path()).expect("stale");
        assert_eq!(
            stale.as_deref(),
            Some("pid 4242 on host gone"),
            "taken over"
        );
    }
}
