//! Stop requests from signals. SIGINT (Ctrl-C), SIGTERM (what a batch scheduler sends at its
//! time limit) and SIGHUP (a closed terminal, or a scheduler) all stop a run after the current
//! block, and the exit code, 128 + the signal number, says which one came.
//!
//! signal-hook rather than ctrlc: ctrlc calls one handler for every termination signal and
//! cannot tell which arrived. signal-hook's iterator hands the signals to a thread of ours,
//! outside the signal handler, where printing the notice is safe.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicI32, Ordering};

/// The stop flag a run polls between blocks, set by the first stop signal.
pub struct Interrupt {
    stop: Arc<AtomicBool>,
    signal: Arc<AtomicI32>,
}

impl Interrupt {
    /// Listen for the stop signals that were not ignored when the process started (`nohup`
    /// ignores SIGHUP so that a job outlives its terminal; a handler would undo that). `notice`
    /// is printed on stderr when the first one arrives; later ones are ignored.
    pub fn listen(notice: String) -> std::io::Result<Self> {
        let it = Self {
            stop: Arc::new(AtomicBool::new(false)),
            signal: Arc::new(AtomicI32::new(0)),
        };
        it.install(notice)?;
        Ok(it)
    }

    #[cfg(unix)]
    fn install(&self, notice: String) -> std::io::Result<()> {
        use signal_hook::consts::{SIGHUP, SIGINT, SIGTERM};
        let wanted: Vec<i32> = [SIGINT, SIGTERM, SIGHUP]
            .into_iter()
            .filter(|&s| !ignored_at_start(s))
            .collect();
        let mut signals = signal_hook::iterator::Signals::new(&wanted)?;
        let (stop, signal) = (self.stop.clone(), self.signal.clone());
        std::thread::spawn(move || {
            for s in signals.forever() {
                if signal
                    .compare_exchange(0, s, Ordering::SeqCst, Ordering::SeqCst)
                    .is_ok()
                {
                    stop.store(true, Ordering::SeqCst);
                    // A closed terminal makes stderr fail; that must not end the thread.
                    use std::io::Write;
                    let _ = writeln!(std::io::stderr(), "{notice}");
                }
            }
        });
        Ok(())
    }

    /// Elsewhere Ctrl-C alone, without the notice.
    #[cfg(not(unix))]
    fn install(&self, _notice: String) -> std::io::Result<()> {
        use signal_hook::consts::SIGINT;
        self.signal.store(SIGINT, Ordering::SeqCst);
        signal_hook::flag::register(SIGINT, self.stop.clone()).map(drop)
    }

    /// The flag to poll.
    pub fn flag(&self) -> &AtomicBool {
        &self.stop
    }

    /// The exit code of a run that this interrupt stopped: 128 + the signal number.
    pub fn exit_code(&self) -> i32 {
        128 + self.signal.load(Ordering::SeqCst)
    }
}

/// Whether signal `sig` was ignored when the process started, from the `SigIgn` mask of
/// Linux's /proc/self/status (elsewhere: taken as not ignored).
#[cfg(unix)]
fn ignored_at_start(sig: i32) -> bool {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines()
                .find_map(|l| l.strip_prefix("SigIgn:"))
                .and_then(|mask| u64::from_str_radix(mask.trim(), 16).ok())
        })
        .is_some_and(|mask| (mask >> (sig - 1)) & 1 == 1)
}
